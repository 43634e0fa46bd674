//! Child runs `jobs` at a time, for the sweep and the study: a shared counter hands out the
//! next item to whichever worker is free; results come back in the items' order.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// `f` on every item with at most `jobs` at once (at least one); the results in item order.
pub fn each<T: Sync, R: Send>(items: &[T], jobs: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let results: Mutex<Vec<(usize, R)>> = Mutex::new(Vec::with_capacity(items.len()));
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1).min(items.len().max(1)) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(item) = items.get(i) else { break };
                let r = f(item);
                results
                    .lock()
                    .expect("no worker panics holding the lock")
                    .push((i, r));
            });
        }
    });
    let mut r = results.into_inner().expect("no worker panicked");
    r.sort_by_key(|x| x.0);
    r.into_iter().map(|x| x.1).collect()
}

/// A record of one child run in a sweep or a study: its status ("pending", "ran",
/// "failed") and the error of a failed run.
pub trait ChildRun {
    fn status(&self) -> &str;
    fn status_and_error(&mut self) -> (&mut String, &mut Option<String>);
}

/// Runs every pending record, `jobs` at a time: `run` gives a child's exit code and stderr;
/// each ends "ran", or "failed" with the last line of its stderr.
pub fn run_pending<T: ChildRun + Sync>(
    records: &mut [T],
    jobs: usize,
    run: impl Fn(&T) -> (i32, String) + Sync,
) {
    let todo: Vec<usize> = (0..records.len())
        .filter(|&k| records[k].status() == "pending")
        .collect();
    let shared: &[T] = records;
    let results = each(&todo, jobs, |&k| run(&shared[k]));
    for (k, (code, err)) in todo.into_iter().zip(results) {
        let (status, error) = records[k].status_and_error();
        *status = if code == 0 { "ran" } else { "failed" }.into();
        if code != 0 {
            *error = err.lines().last().map(String::from);
        }
    }
}

/// Runs a child `bridge` (`exe`) to its end: its exit code (-1 when it cannot start or is
/// killed by a signal) and its stderr, trimmed.
pub fn exit_and_stderr(cmd: &mut std::process::Command, exe: &std::path::Path) -> (i32, String) {
    match cmd.output() {
        Ok(out) => (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stderr).trim().to_string(),
        ),
        Err(e) => (-1, format!("cannot start {}: {e}", exe.display())),
    }
}

/// Solver threads for each of `jobs` child runs at a time: the cores shared among them.
pub fn threads_per_job(jobs: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (cores / jobs.max(1)).max(1)
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_item_once_in_order_whatever_the_job_count() {
        let items: Vec<u32> = (0..37).collect();
        for jobs in [0, 1, 3, 64] {
            let out = super::each(&items, jobs, |x| x * 2);
            assert_eq!(out, items.iter().map(|x| x * 2).collect::<Vec<_>>());
        }
    }
}
