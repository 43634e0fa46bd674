//! A second thread for the two-thread passes that waits for the next pass spinning.
//!
//! A DEM step is three short passes (drift, pairs, gather), 30-100 microseconds each on a
//! few thousand particles, with serial work between them (insertion, the neighbour
//! rebuild's sort). Rayon's idle worker yields a few dozen times and then sleeps, so after
//! a gap of some 50 microseconds the next pass pays a wake-up (a system call, then the
//! scheduler), and on a virtual machine that costs as much as a piece of the pass. This
//! thread instead spins for [`SPIN`] after each job before it parks, as OpenMP's active
//! wait policy does; the pass's caller runs the other half itself.
//!
//! One process-wide helper; a caller that finds it busy (another pool, another test) runs
//! both halves through `rayon::join` instead. A job is a closure on the caller's stack:
//! the caller does not return before the helper has finished it, or before it has taken
//! the job back untouched (then it runs it itself), so the borrow outlives its use. A
//! panic in the job is caught on the helper and raised again on the caller.

use std::any::Any;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, OnceLock, TryLockError};
use std::thread::Thread;
use std::time::{Duration, Instant};

/// How long the helper spins for the next job before it parks.
const SPIN: Duration = Duration::from_micros(300);

/// A job: the caller's closure with its lifetime erased (see the module doc).
struct Job(*const (dyn Fn() + Sync));

// The closure is Sync and outlives the job (module doc): the helper may call it.
unsafe impl Send for Job {}

struct Helper {
    /// Held by the caller of a pass for the whole pass: one caller at a time.
    user: Mutex<()>,
    /// The posted job, until the helper (or the caller, taking it back) takes it.
    job: Mutex<Option<Job>>,
    /// Jobs posted, and jobs finished (a job is finished once taken and run, or found
    /// taken back).
    posted: AtomicU64,
    finished: AtomicU64,
    /// The helper is parked, or about to: a caller posting a job unparks it.
    parked: AtomicBool,
    /// A panic of the last job, for its caller.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
    thread: Thread,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The helper, started on first use (None if the thread cannot be started).
fn helper() -> Option<&'static Helper> {
    static HELPER: OnceLock<Option<&'static Helper>> = OnceLock::new();
    *HELPER.get_or_init(|| {
        let (tx, rx) = std::sync::mpsc::channel::<&'static Helper>();
        let spawned = std::thread::Builder::new()
            .name("dem-helper".into())
            .spawn(move || {
                if let Ok(h) = rx.recv() {
                    h.serve();
                }
            });
        let thread = spawned.ok()?.thread().clone();
        let h: &'static Helper = Box::leak(Box::new(Helper {
            user: Mutex::new(()),
            job: Mutex::new(None),
            posted: AtomicU64::new(0),
            finished: AtomicU64::new(0),
            parked: AtomicBool::new(false),
            panic: Mutex::new(None),
            thread,
        }));
        tx.send(h).ok()?;
        Some(h)
    })
}

impl Helper {
    /// The helper's loop: wait for a job (spinning, then parked), run it, say so.
    fn serve(&self) {
        let mut seen = 0;
        loop {
            self.wait_for(seen);
            seen = self.posted.load(Ordering::SeqCst);
            if let Some(Job(f)) = lock(&self.job).take() {
                // Safety: the caller waits for `finished` before its closure goes away.
                let f = unsafe { &*f };
                if let Err(p) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
                    *lock(&self.panic) = Some(p);
                }
            }
            self.finished.store(seen, Ordering::SeqCst);
        }
    }

    /// Returns once more than `seen` jobs have been posted.
    fn wait_for(&self, seen: u64) {
        let start = Instant::now();
        let mut spins = 0u32;
        while self.posted.load(Ordering::SeqCst) == seen {
            spins = spins.wrapping_add(1);
            if !spins.is_multiple_of(64) || start.elapsed() < SPIN {
                std::hint::spin_loop();
                continue;
            }
            self.parked.store(true, Ordering::SeqCst);
            if self.posted.load(Ordering::SeqCst) == seen {
                std::thread::park();
            }
            self.parked.store(false, Ordering::SeqCst);
        }
    }
}

/// Runs `a` here and `b` on the helper thread, and returns when both are done; through
/// `rayon::join` when the helper is busy or could not be started.
pub fn join<A: FnOnce() + Send, B: Fn() + Sync>(a: A, b: B) {
    let Some(h) = helper() else {
        rayon::join(a, &b);
        return;
    };
    // A lock poisoned by a panic in an earlier pass is still the helper's only lock.
    let _user = match h.user.try_lock() {
        Ok(g) => g,
        Err(TryLockError::Poisoned(e)) => e.into_inner(),
        Err(TryLockError::WouldBlock) => {
            rayon::join(a, &b);
            return;
        }
    };
    let erased: &(dyn Fn() + Sync) = &b;
    // Safety (lifetime erasure): `Wait` below does not let this function return, nor
    // unwind, before the helper is done with the job or the job is taken back.
    let job: *const (dyn Fn() + Sync + 'static) = unsafe { std::mem::transmute(erased) };
    *lock(&h.job) = Some(Job(job));
    let ticket = h.posted.fetch_add(1, Ordering::SeqCst) + 1;
    if h.parked.load(Ordering::SeqCst) {
        h.thread.unpark();
    }
    let wait = Wait { h, ticket, b: &b };
    a();
    drop(wait);
    if let Some(p) = lock(&h.panic).take() {
        std::panic::resume_unwind(p);
    }
}

/// Waits, when dropped (also while unwinding), until the helper has finished job
/// `ticket`; if the helper has not taken it yet, takes it back and runs it here.
struct Wait<'a, B: Fn()> {
    h: &'a Helper,
    ticket: u64,
    b: &'a B,
}

impl<B: Fn()> Drop for Wait<'_, B> {
    fn drop(&mut self) {
        if lock(&self.h.job).take().is_some() {
            if !std::thread::panicking() {
                (self.b)();
            }
            return;
        }
        while self.h.finished.load(Ordering::SeqCst) < self.ticket {
            std::hint::spin_loop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::join;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn both_halves_run_once_per_join_from_many_callers_at_once() {
        // Four callers at once: one has the helper, the others go through rayon::join.
        let (a, b) = (AtomicUsize::new(0), AtomicUsize::new(0));
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| {
                    for _ in 0..2000 {
                        join(
                            || {
                                a.fetch_add(1, Ordering::Relaxed);
                            },
                            || {
                                b.fetch_add(1, Ordering::Relaxed);
                            },
                        );
                    }
                });
            }
        });
        assert_eq!(a.load(Ordering::Relaxed), 8000);
        assert_eq!(b.load(Ordering::Relaxed), 8000);
    }

    #[test]
    fn a_panic_in_either_half_reaches_the_caller_and_the_helper_serves_on() {
        for in_b in [false, true] {
            let r = std::panic::catch_unwind(|| {
                join(|| assert!(in_b, "in a"), || assert!(!in_b, "in b"))
            });
            assert!(r.is_err());
        }
        let n = AtomicUsize::new(0);
        join(
            || {
                n.fetch_add(1, Ordering::Relaxed);
            },
            || {
                n.fetch_add(1, Ordering::Relaxed);
            },
        );
        assert_eq!(n.load(Ordering::Relaxed), 2);
    }
}
