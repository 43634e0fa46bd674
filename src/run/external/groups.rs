//! The engines' process groups alive now. A second SIGINT or SIGTERM ends bridge at once
//! ([`crate::run::catch_signals`]); the engines, each in a process group of its own, do not
//! get the terminal's signal, so bridge kills these groups (and the processes below them:
//! mpirun's ranks) before it exits, and none is left running its chunk.

use std::sync::Mutex;

static GROUPS: Mutex<Vec<u32>> = Mutex::new(Vec::new());

/// An engine started, leading a process group of its own.
pub fn started(pid: u32) {
    if pid != 0 {
        GROUPS.lock().unwrap_or_else(|e| e.into_inner()).push(pid);
    }
}

/// An engine has ended and been reaped.
pub fn ended(pid: u32) {
    GROUPS
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .retain(|p| *p != pid);
}

/// SIGKILL to every engine still alive and everything below it.
pub fn kill_all() {
    let groups = std::mem::take(&mut *GROUPS.lock().unwrap_or_else(|e| e.into_inner()));
    for pid in groups {
        super::liggghts::kill_group_of(pid);
    }
}

#[cfg(test)]
mod tests {
    use std::os::unix::process::CommandExt;

    #[test]
    fn kill_all_ends_every_registered_group_and_what_is_below_it() {
        // A shell in a group of its own with a child of its own (as mpirun and a rank).
        let mut sh = std::process::Command::new("sh")
            .args(["-c", "sleep 300 & wait"])
            .process_group(0)
            .spawn()
            .unwrap();
        let pid = sh.id();
        let t0 = std::time::Instant::now();
        let below = loop {
            let d = super::super::liggghts::descendants(pid);
            if !d.is_empty() || t0.elapsed().as_secs() > 10 {
                break d;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        assert!(
            !below.is_empty(),
            "the shell's sleep did not start: {below:?}"
        );
        super::started(pid);
        super::kill_all();
        // SIGKILL: the shell ends by that signal, and its sleep is gone too.
        let status = sh.wait().unwrap();
        assert_eq!(
            std::os::unix::process::ExitStatusExt::signal(&status),
            Some(9)
        );
        for p in &below {
            let t0 = std::time::Instant::now();
            while std::path::Path::new(&format!("/proc/{p}")).exists()
                && std::fs::read_to_string(format!("/proc/{p}/stat"))
                    .is_ok_and(|s| !s.contains(") Z "))
            {
                assert!(t0.elapsed().as_secs() < 10, "process {p} is still running");
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
        }
        assert!(super::GROUPS.lock().unwrap().is_empty());
    }
}
