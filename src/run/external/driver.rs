//! The stock `liggghts` binary as a child process, driven over its stdin.
//!
//! std::process with two reader threads (stdout, stderr) feeding one channel: the driver
//! sends one command batch at a time and waits for the marker line it ends with, so a plain
//! blocking design is enough and needs no async runtime (tokio would add a dependency and a
//! runtime for what are two pipes and a timeout). The readers drain both pipes all the time,
//! so LIGGGHTS never blocks on a full pipe. Any line starting with `ERROR`, the child's exit,
//! or silence longer than the timeout ends the wait with an error; dropping the driver kills
//! the child's process group (LIGGGHTS runs in a group of its own) and reaps the child, so
//! none is left behind. Being its own group, LIGGGHTS does not get the terminal's Ctrl-C:
//! bridge stops it after the current chunk and writes its outputs.

use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Stdio};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use super::liggghts::tail_lines;

enum Line {
    Out(String),
    Err(String),
    Closed,
}

pub struct Driver {
    child: Child,
    stdin: Option<ChildStdin>,
    lines: Receiver<Line>,
    open_pipes: usize,
    log: PathBuf,
    /// The longest silence tolerated while LIGGGHTS works.
    pub timeout: Duration,
    /// Recent screen lines, for error messages.
    recent: Vec<String>,
}

/// How long LIGGGHTS may stay silent: `$BRIDGE_EXTERNAL_TIMEOUT` seconds, default 60.
pub fn default_timeout() -> Duration {
    let secs = std::env::var("BRIDGE_EXTERNAL_TIMEOUT")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|s| *s > 0.0)
        .unwrap_or(60.0);
    Duration::from_secs_f64(secs)
}

impl Driver {
    /// Starts `exe` in `dir` on `ranks` MPI ranks (under `mpirun` for more than one, hosts
    /// from `hostfile`; rank 0 reads the commands), under `stdbuf -oL` when available so
    /// that an aborting LIGGGHTS still shows its ERROR line, logging to `log`.
    pub fn start(
        exe: &Path,
        dir: &Path,
        log: &Path,
        ranks: usize,
        hostfile: Option<&Path>,
    ) -> Result<Self, String> {
        let mut cmd = match super::liggghts::find_on_path("stdbuf") {
            Some(stdbuf) => {
                let mut c = super::mpi::command(&stdbuf, ranks, hostfile, &[]);
                c.arg("-oL").arg("-eL").arg(exe);
                c
            }
            None => super::mpi::command(exe, ranks, hostfile, &[]),
        };
        let mut child = cmd
            .arg("-echo")
            .arg("log")
            .arg("-log")
            .arg(log)
            .current_dir(dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .process_group(0)
            .spawn()
            .map_err(|e| format!("cannot start LIGGGHTS ({}): {e}", exe.display()))?;
        let (tx, rx) = channel();
        let out = child.stdout.take().expect("piped stdout");
        let err = child.stderr.take().expect("piped stderr");
        let tx2 = tx.clone();
        std::thread::spawn(move || {
            for l in BufReader::new(out).lines().map_while(Result::ok) {
                if tx.send(Line::Out(l)).is_err() {
                    return;
                }
            }
            let _ = tx.send(Line::Closed);
        });
        std::thread::spawn(move || {
            for l in BufReader::new(err).lines().map_while(Result::ok) {
                if tx2.send(Line::Err(l)).is_err() {
                    return;
                }
            }
            let _ = tx2.send(Line::Closed);
        });
        Ok(Self {
            stdin: child.stdin.take(),
            child,
            lines: rx,
            open_pipes: 2,
            log: log.to_path_buf(),
            timeout: default_timeout(),
            recent: Vec::new(),
        })
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The error text: what went wrong, then LIGGGHTS' last lines.
    fn fail(&mut self, what: String) -> String {
        // Give an aborting LIGGGHTS a moment to finish its log.
        let until = Instant::now() + Duration::from_millis(300);
        while let Some(left) = until.checked_duration_since(Instant::now()) {
            match self.lines.recv_timeout(left) {
                Ok(Line::Out(l)) | Ok(Line::Err(l)) => self.remember(l),
                _ => break,
            }
        }
        let hang = super::mpi::hang_note(self.child.id());
        self.kill();
        let mut tail = tail_lines(&self.log, 6);
        if tail.is_empty() {
            tail = self.recent.join("\n");
        }
        let rank = super::mpi::rank_note(self.recent.iter().map(String::as_str))
            .map(|n| format!(" ({n})"))
            .unwrap_or_default();
        format!(
            "LIGGGHTS {what}{hang}{rank}; last lines of {}:\n{tail}",
            self.log.display()
        )
    }

    fn remember(&mut self, l: String) {
        self.recent.push(l);
        if self.recent.len() > 12 {
            self.recent.remove(0);
        }
    }

    /// Sends commands and waits until LIGGGHTS prints `marker` as a line of its own.
    pub fn command(&mut self, commands: &str, marker: &str) -> Result<(), String> {
        self.command_output(commands, marker).map(|_| ())
    }

    /// [`Driver::command`], returning the lines LIGGGHTS printed before the marker.
    pub fn command_output(&mut self, commands: &str, marker: &str) -> Result<Vec<String>, String> {
        let text = format!("{commands}\nprint \"{marker}\"\n");
        let sent = match self.stdin.as_mut() {
            Some(s) => s.write_all(text.as_bytes()).and_then(|_| s.flush()),
            None => Err(std::io::Error::other("stdin closed")),
        };
        if let Err(e) = sent {
            let status = self.child.try_wait().ok().flatten();
            return Err(self.fail(format!(
                "stopped taking commands ({e}{})",
                status.map(|s| format!(", {s}")).unwrap_or_default()
            )));
        }
        let mut last = Instant::now();
        let mut printed = Vec::new();
        loop {
            let left = self.timeout.saturating_sub(last.elapsed());
            match self.lines.recv_timeout(left) {
                Ok(Line::Out(l)) | Ok(Line::Err(l)) => {
                    last = Instant::now();
                    if l.trim() == marker {
                        return Ok(printed);
                    }
                    let error = l.trim_start().starts_with("ERROR");
                    printed.push(l.clone());
                    self.remember(l.clone());
                    if error {
                        return Err(self.fail(format!("reported an error: {}", l.trim())));
                    }
                }
                Ok(Line::Closed) => {
                    self.open_pipes -= 1;
                    if self.open_pipes == 0 {
                        let status = self.child.wait().ok();
                        return Err(self.fail(format!(
                            "exited unexpectedly ({})",
                            status
                                .map(|s| s.to_string())
                                .unwrap_or_else(|| "unknown status".into())
                        )));
                    }
                }
                Err(RecvTimeoutError::Timeout) => {
                    return Err(self.fail(format!(
                        "was silent for {:.0} s (timeout; set BRIDGE_EXTERNAL_TIMEOUT to change it) and was stopped",
                        self.timeout.as_secs_f64()
                    )));
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(self.fail("closed its output".into()));
                }
            }
        }
    }

    /// Ends LIGGGHTS normally (`quit`), killing it if it does not exit within 5 s.
    pub fn finish(mut self) {
        if let Some(mut s) = self.stdin.take() {
            let _ = s.write_all(b"quit\n");
        }
        super::liggghts::wait_or_kill(&mut self.child, 5);
    }

    /// Kills LIGGGHTS and whatever it started (its own process group: mpirun's ranks too).
    fn kill(&mut self) {
        self.stdin.take();
        super::liggghts::kill_group(&mut self.child);
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        self.kill();
    }
}
