//! A writer that works on a thread of its own while the run goes on.
//!
//! Encoding outputs (vtkio's XML, the recording's JSON) on the thread that steps the solver
//! cost it a seventh to a quarter of its time. On more than one thread a [`Background`]
//! owns the writer's state `S` (the MCAP writer, or nothing for the VTK series) on a thread
//! of its own and runs the jobs handed to it, in order; the caller has copied the data out
//! of the solver into the job. At most `queued` jobs wait; the caller waits beyond that. On
//! one thread the jobs run at once, on the caller's thread (`--threads 1` keeps one core).
//!
//! Nothing is lost: [`Background::sync`] returns once every job handed over is done (a
//! checkpoint, the run's end), [`Background::finish`] hands the state back after the last
//! job, and dropping it (a run ended by an error or a panic) waits for the thread too. The
//! first failure is reported by the next call; the jobs after it are skipped, as a failed
//! write stops the writer when it runs here.

use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

/// One piece of work on the writer's state.
pub type Job<S> = Box<dyn FnOnce(&mut S) -> std::io::Result<()> + Send>;

enum Message<S> {
    Job(Job<S>),
    /// Answered once every job before it is done.
    Sync(SyncSender<()>),
}

struct Thread<S> {
    tx: Option<SyncSender<Message<S>>>,
    failed: Receiver<std::io::Error>,
    /// The failure received, reported by every later call.
    failure: Option<(std::io::ErrorKind, String)>,
    handle: Option<JoinHandle<S>>,
}

/// The thread: every job in order until the first failure, then only the answers.
fn serve<S>(mut state: S, rx: Receiver<Message<S>>, failed: SyncSender<std::io::Error>) -> S {
    let mut ok = true;
    for m in rx {
        match m {
            Message::Job(job) if ok => {
                if let Err(e) = job(&mut state) {
                    ok = false;
                    let _ = failed.try_send(e);
                }
            }
            Message::Job(_) => {}
            Message::Sync(done) => {
                let _ = done.send(());
            }
        }
    }
    state
}

impl<S> Thread<S> {
    fn failure(&mut self) -> std::io::Result<()> {
        if let Ok(e) = self.failed.try_recv() {
            self.failure = Some((e.kind(), e.to_string()));
        }
        match &self.failure {
            Some((kind, msg)) => Err(std::io::Error::new(*kind, msg.clone())),
            None => Ok(()),
        }
    }

    /// Lets the thread finish its jobs and takes the state back.
    fn join(&mut self, name: &str) -> std::io::Result<S> {
        drop(self.tx.take());
        let state = self
            .handle
            .take()
            .ok_or_else(|| std::io::Error::other(format!("{name}: the writing thread is gone")))?
            .join()
            .map_err(|_| std::io::Error::other(format!("{name}: the writing thread failed")))?;
        self.failure()?;
        Ok(state)
    }
}

impl<S> Drop for Thread<S> {
    fn drop(&mut self) {
        if let Some(h) = self.handle.take() {
            drop(self.tx.take());
            let _ = h.join();
        }
    }
}

enum Where<S> {
    Here(S),
    Thread(Thread<S>),
    /// Taken by [`Background::finish`], or a thread that could not start.
    Gone,
}

/// A writer's state and where its jobs run.
pub struct Background<S> {
    name: &'static str,
    at: Where<S>,
}

/// Whether a run has threads to spare for work off its stepping thread (more than one):
/// `--threads 1` keeps a run to one core.
pub fn spare_threads() -> bool {
    rayon::current_num_threads() > 1
}

impl<S: Send + 'static> Background<S> {
    /// `state` on a thread named `name` when the run has more than one thread, with at most
    /// `queued` jobs waiting.
    pub fn new(name: &'static str, state: S, queued: usize) -> Self {
        if !spare_threads() {
            return Self {
                name,
                at: Where::Here(state),
            };
        }
        let (tx, rx) = sync_channel(queued);
        let (fail_tx, failed) = sync_channel(1);
        let at = match std::thread::Builder::new()
            .name(name.into())
            .spawn(move || serve(state, rx, fail_tx))
        {
            Ok(handle) => Where::Thread(Thread {
                tx: Some(tx),
                failed,
                failure: None,
                handle: Some(handle),
            }),
            Err(_) => Where::Gone,
        };
        Self { name, at }
    }

    fn gone(&self) -> std::io::Error {
        std::io::Error::other(format!("{}: the writing thread did not start", self.name))
    }

    /// Runs `job`, now or on the thread; reports an earlier job's failure.
    pub fn run(&mut self, job: Job<S>) -> std::io::Result<()> {
        match &mut self.at {
            Where::Here(s) => job(s),
            Where::Gone => Err(self.gone()),
            Where::Thread(t) => {
                t.failure()?;
                let stopped =
                    || std::io::Error::other(format!("{}: the writing thread stopped", self.name));
                t.tx.as_ref()
                    .ok_or_else(stopped)?
                    .send(Message::Job(job))
                    .map_err(|_| stopped())
            }
        }
    }

    /// Returns once every job handed over is done.
    pub fn sync(&mut self) -> std::io::Result<()> {
        if let Where::Thread(t) = &mut self.at {
            let (done, wait) = sync_channel(1);
            if let Some(tx) = &t.tx {
                if tx.send(Message::Sync(done)).is_ok() {
                    let _ = wait.recv();
                }
            }
            t.failure()?;
        }
        Ok(())
    }

    /// The state after every job handed over.
    pub fn finish(mut self) -> std::io::Result<S> {
        match std::mem::replace(&mut self.at, Where::Gone) {
            Where::Here(s) => Ok(s),
            Where::Gone => Err(self.gone()),
            Where::Thread(mut t) => t.join(self.name),
        }
    }

    /// Whether jobs run on a thread of their own.
    pub fn threaded(&self) -> bool {
        matches!(self.at, Where::Thread(_))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on(threads: usize, f: impl FnOnce() + Send) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(f);
    }

    #[test]
    fn jobs_run_in_order_here_and_on_the_thread() {
        for threads in [1, 2] {
            on(threads, || {
                let mut b = Background::new("test", Vec::new(), 2);
                assert_eq!(b.threaded(), threads > 1);
                for k in 0..100 {
                    b.run(Box::new(move |v: &mut Vec<i32>| {
                        v.push(k);
                        Ok(())
                    }))
                    .unwrap();
                }
                b.sync().unwrap();
                assert_eq!(b.finish().unwrap(), (0..100).collect::<Vec<_>>());
            });
        }
    }

    #[test]
    fn a_failure_is_reported_by_every_later_call() {
        on(2, || {
            let mut b = Background::new("test", 0, 2);
            b.run(Box::new(|_: &mut i32| {
                Err(std::io::Error::other("disk full"))
            }))
            .unwrap();
            b.run(Box::new(|n: &mut i32| {
                *n += 1;
                Ok(())
            }))
            .ok();
            let e = b.sync().expect_err("the failure comes back");
            assert!(e.to_string().contains("disk full"), "{e}");
            let e = b.sync().expect_err("and again at every later call");
            assert!(e.to_string().contains("disk full"), "{e}");
            assert!(b.finish().is_err(), "finishing after a failure reports it");
        });
    }

    #[test]
    fn dropping_waits_for_the_jobs_handed_over() {
        on(2, || {
            let (tx, rx) = std::sync::mpsc::channel();
            let mut b = Background::new("test", (), 4);
            for k in 0..10 {
                let tx = tx.clone();
                b.run(Box::new(move |_: &mut ()| {
                    std::thread::sleep(std::time::Duration::from_millis(2));
                    tx.send(k).map_err(std::io::Error::other)
                }))
                .unwrap();
            }
            drop(b);
            drop(tx);
            assert_eq!(rx.iter().collect::<Vec<_>>(), (0..10).collect::<Vec<_>>());
        });
    }
}
