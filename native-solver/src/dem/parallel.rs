//! Work over particles split into pieces for the threads.
//!
//! A [`Piece`] is the part of the per-particle (and per-pair) arrays that one range of
//! particles writes; it is cut in two with `split_at_mut`, recursively, into up to
//! [`PIECES_PER_THREAD`] pieces per thread of about equal work. The threads then take the
//! pieces one at a time (the first free piece, whoever asks): one `rayon::join` per pass on
//! two threads, whatever the number of pieces, and a thread that finishes early takes the
//! next piece instead of waiting (a thread that never starts costs nothing: the others
//! take its pieces). On two threads one takes pieces from the front and the other from the
//! back until they meet, so each works on about the same particles in every pass and
//! their data stays in its core's cache; on more, all take from a shared counter. Every
//! particle's result is computed the same way whatever the pieces and whoever runs them,
//! so results never depend on the thread count.
//! With one thread (or without the `parallel` feature) the whole range is one piece: no
//! splitting, no synchronisation.
//!
//! (The previous version ran the pieces as a tree of `rayon::join`s, depth 2 on two
//! threads: three joins per pass, each a chance for a thread to fall asleep and be woken.)

#[cfg(feature = "parallel")]
use std::sync::atomic::{AtomicUsize, Ordering};
#[cfg(feature = "parallel")]
use std::sync::Mutex;

/// Part of the per-particle work that can be cut in two.
#[allow(clippy::len_without_is_empty)] // an empty piece is never cut
pub trait Piece: Send + Sized {
    /// Particles in this piece.
    fn len(&self) -> usize;
    /// The first `at` particles and the rest.
    fn split(self, at: usize) -> (Self, Self);
    /// Where to cut for two halves of equal work (particles: half of them).
    fn middle(&self) -> usize {
        self.len() / 2
    }
}

/// Fewest particles worth a piece of their own (a piece of 128 particles is a few
/// microseconds of contact work; handing it out is one atomic increment and one
/// uncontended lock).
#[cfg(feature = "parallel")]
const MIN_PIECE: usize = 128;

/// Pieces per thread: pieces are cut for equal work, and the threads take them as they
/// become free, so a thread waits at the end of a pass for at most the piece another is
/// finishing (1/16 of the pass on two threads), not for what the estimate of work missed.
#[cfg(feature = "parallel")]
pub const PIECES_PER_THREAD: usize = 8;

/// Most pieces of a pass (a fixed array: nothing is allocated per pass).
#[cfg(feature = "parallel")]
const MAX_PIECES: usize = 32;

/// Runs `f` on pieces of `piece` and combines their results with `combine`, in piece
/// order (left to right).
pub fn run<P, R, F, C>(piece: P, f: &F, combine: &C) -> R
where
    P: Piece,
    R: Send,
    F: Fn(P) -> R + Sync,
    C: Fn(R, R) -> R + Sync,
{
    #[cfg(feature = "parallel")]
    {
        let threads = rayon::current_num_threads();
        if threads > 1 {
            return Pieces::cut(piece, threads).run(threads, f, combine);
        }
    }
    let _ = combine;
    f(piece)
}

/// The pieces of one pass, taken by the threads in order from a shared counter.
#[cfg(feature = "parallel")]
struct Pieces<P, R> {
    count: usize,
    next: AtomicUsize,
    pieces: [Mutex<Option<P>>; MAX_PIECES],
    results: [Mutex<Option<R>>; MAX_PIECES],
}

/// The value in `m` (a lock is never poisoned here: a panic in a piece ends the pass).
#[cfg(feature = "parallel")]
fn take<T>(m: &Mutex<Option<T>>) -> Option<T> {
    m.lock().unwrap_or_else(|e| e.into_inner()).take()
}

#[cfg(feature = "parallel")]
impl<P: Piece, R: Send> Pieces<P, R> {
    /// `piece` cut for `threads` threads: halves of equal work, recursively, as long as
    /// both halves keep [`MIN_PIECE`] particles, into at most
    /// `PIECES_PER_THREAD * threads` (a power of two) pieces.
    fn cut(piece: P, threads: usize) -> Self {
        let want = (PIECES_PER_THREAD * threads)
            .next_power_of_two()
            .min(MAX_PIECES);
        let mut s = Pieces {
            count: 0,
            next: AtomicUsize::new(0),
            pieces: std::array::from_fn(|_| Mutex::new(None)),
            results: std::array::from_fn(|_| Mutex::new(None)),
        };
        s.halve(piece, want.trailing_zeros());
        s
    }

    fn halve(&mut self, piece: P, depth: u32) {
        let n = piece.len();
        if depth == 0 || n < 2 * MIN_PIECE {
            *self.pieces[self.count]
                .get_mut()
                .unwrap_or_else(|e| e.into_inner()) = Some(piece);
            self.count += 1;
            return;
        }
        let at = piece.middle().clamp(MIN_PIECE, n - MIN_PIECE);
        let (a, b) = piece.split(at);
        self.halve(a, depth - 1);
        self.halve(b, depth - 1);
    }

    /// Runs every piece on up to `threads` threads; the results combined in piece order.
    fn run<F, C>(self, threads: usize, f: &F, combine: &C) -> R
    where
        F: Fn(P) -> R + Sync,
        C: Fn(R, R) -> R,
    {
        let team = threads.min(self.count);
        self.team(team, f);
        let mut results = self.results.into_iter().take(self.count).map(|m| {
            m.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every piece ran")
        });
        let first = results.next().expect("a pass has a piece");
        results.fold(first, combine)
    }

    /// `threads` threads taking pieces: this one and `threads - 1` others (rayon::join,
    /// recursively: one join on two threads). On two threads this one takes pieces from
    /// the front and the other from the back, so that each keeps to its end of the
    /// particles from one pass to the next (their data stays in its core's cache).
    fn team<F: Fn(P) -> R + Sync>(&self, threads: usize, f: &F) {
        if threads == 2 {
            rayon::join(|| self.take_from_front(f), || self.take_from_back(f));
        } else {
            self.front_team(threads, f);
        }
    }

    /// `threads` threads all taking pieces from the front.
    fn front_team<F: Fn(P) -> R + Sync>(&self, threads: usize, f: &F) {
        if threads <= 1 {
            self.take_from_front(f);
            return;
        }
        let other = threads / 2;
        rayon::join(
            || self.front_team(threads - other, f),
            || self.front_team(other, f),
        );
    }

    /// Takes the next free piece from the front and runs it, until none is left.
    fn take_from_front<F: Fn(P) -> R>(&self, f: &F) {
        loop {
            let k = self.next.fetch_add(1, Ordering::Relaxed);
            if k >= self.count || !self.run_piece(k, f) {
                return;
            }
        }
    }

    /// Takes pieces from the back, until it meets one the front has taken.
    fn take_from_back<F: Fn(P) -> R>(&self, f: &F) {
        for k in (0..self.count).rev() {
            if !self.run_piece(k, f) {
                return;
            }
        }
    }

    /// Runs piece `k` if no thread has taken it yet (false if one has).
    fn run_piece<F: Fn(P) -> R>(&self, k: usize, f: &F) -> bool {
        let Some(piece) = take(&self.pieces[k]) else {
            return false;
        };
        let r = f(piece);
        *self.results[k].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
        true
    }
}

/// True when [`run`] would run its piece whole, on this thread (one thread, or no
/// `parallel` feature): a caller may then take a serial path that gives the same results.
pub fn serial() -> bool {
    #[cfg(feature = "parallel")]
    {
        if rayon::current_num_threads() > 1 {
            return false;
        }
    }
    true
}

/// Runs `f` on pieces of `piece`; no result.
pub fn for_each<P: Piece, F: Fn(P) + Sync>(piece: P, f: &F) {
    run(piece, f, &|(), ()| ());
}

/// An array that the pieces of a pass write at scattered positions (a transpose: a pair's
/// results in the column order of the lists), each position written by one piece only.
pub struct Scatter<'a, T> {
    ptr: *mut T,
    len: usize,
    _data: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: the pieces on other threads only write through `write`, whose callers promise
// that no two pieces write the same position and that no one reads the array during the
// pass; the borrow of the whole array lasts as long as the `Scatter`.
unsafe impl<T: Send> Sync for Scatter<'_, T> {}
unsafe impl<T: Send> Send for Scatter<'_, T> {}

impl<'a, T> Scatter<'a, T> {
    pub fn new(data: &'a mut [T]) -> Self {
        Scatter {
            ptr: data.as_mut_ptr(),
            len: data.len(),
            _data: std::marker::PhantomData,
        }
    }

    /// Writes `v` at `at` (checked against the length: a wrong position panics).
    ///
    /// # Safety
    /// No other piece of the pass writes position `at`.
    #[inline(always)]
    pub unsafe fn write(&self, at: usize, v: T) {
        assert!(at < self.len, "scatter position {at} of {}", self.len);
        // SAFETY: in bounds (just checked), and no other piece writes here (the caller).
        unsafe { self.ptr.add(at).write(v) }
    }
}

/// Per-particle output slices starting at particle `start`: the simplest piece.
pub struct Slices<'a, T> {
    pub start: usize,
    pub data: &'a mut [T],
}

impl<'a, T> Slices<'a, T> {
    /// The whole array, from particle 0.
    pub fn whole(data: &'a mut [T]) -> Self {
        Slices { start: 0, data }
    }
}

impl<T: Send> Piece for Slices<'_, T> {
    fn len(&self) -> usize {
        self.data.len()
    }
    fn split(self, at: usize) -> (Self, Self) {
        let (a, b) = self.data.split_at_mut(at);
        (
            Slices {
                start: self.start,
                data: a,
            },
            Slices {
                start: self.start + at,
                data: b,
            },
        )
    }
}

/// Per-particle output rows of `width` entries each, starting at particle `start`.
pub struct Rows<'a, T> {
    pub start: usize,
    pub width: usize,
    pub data: &'a mut [T],
}

impl<T: Send> Piece for Rows<'_, T> {
    fn len(&self) -> usize {
        self.data.len() / self.width.max(1)
    }
    fn split(self, at: usize) -> (Self, Self) {
        let (a, b) = self.data.split_at_mut(at * self.width);
        (
            Rows {
                start: self.start,
                width: self.width,
                data: a,
            },
            Rows {
                start: self.start + at,
                width: self.width,
                data: b,
            },
        )
    }
}

/// The entries of particles `start..end` in an array indexed through offsets `row` (pair
/// arrays: the entries of particle i are `row[i]..row[i + 1]`); `data` holds exactly those.
pub struct Csr<'a, T> {
    pub start: usize,
    pub end: usize,
    pub row: &'a [u32],
    pub data: &'a mut [T],
}

impl<'a, T> Csr<'a, T> {
    /// Every particle's entries: `row` (one more than the particles) over `data`.
    pub fn whole(row: &'a [u32], data: &'a mut [T]) -> Self {
        Csr {
            start: 0,
            end: row.len() - 1,
            row,
            data,
        }
    }
}

impl<T> Csr<'_, T> {
    /// The entries of particle i (an absolute index within this piece).
    pub fn of(&mut self, i: usize) -> &mut [T] {
        let base = self.row[self.start] as usize;
        &mut self.data[self.row[i] as usize - base..self.row[i + 1] as usize - base]
    }
    /// Position in `data` of the entries of particle i.
    pub fn base(&self) -> usize {
        self.row[self.start] as usize
    }
}

/// The work of a particle in entries of a CSR array (a particle costs about as much as
/// two pair tests beyond its pairs).
const PARTICLE_WORK: u64 = 2;

impl<T: Send> Piece for Csr<'_, T> {
    fn len(&self) -> usize {
        self.end - self.start
    }
    /// Cut where particles and their entries are half done.
    fn middle(&self) -> usize {
        let work = |i: usize| self.row[i] as u64 + PARTICLE_WORK * i as u64;
        let half = (work(self.start) + work(self.end)) / 2;
        let (mut lo, mut hi) = (self.start, self.end);
        while lo < hi {
            let m = (lo + hi) / 2;
            if work(m) < half {
                lo = m + 1;
            } else {
                hi = m;
            }
        }
        lo - self.start
    }
    fn split(self, at: usize) -> (Self, Self) {
        let mid = self.start + at;
        let (a, b) = self
            .data
            .split_at_mut((self.row[mid] - self.row[self.start]) as usize);
        (
            Csr {
                start: self.start,
                end: mid,
                row: self.row,
                data: a,
            },
            Csr {
                start: mid,
                end: self.end,
                row: self.row,
                data: b,
            },
        )
    }
}

/// Two pieces over the same particles, cut together.
impl<P: Piece, Q: Piece> Piece for (P, Q) {
    fn len(&self) -> usize {
        self.0.len()
    }
    fn middle(&self) -> usize {
        self.0.middle()
    }
    fn split(self, at: usize) -> (Self, Self) {
        let (a0, b0) = self.0.split(at);
        let (a1, b1) = self.1.split(at);
        ((a0, a1), (b0, b1))
    }
}

/// A piece that may be absent (an optional array): absent halves stay absent.
impl<P: Piece> Piece for Option<P> {
    fn len(&self) -> usize {
        self.as_ref().map_or(0, |p| p.len())
    }
    fn middle(&self) -> usize {
        self.as_ref().map_or(0, |p| p.middle())
    }
    fn split(self, at: usize) -> (Self, Self) {
        match self {
            Some(p) => {
                let (a, b) = p.split(at);
                (Some(a), Some(b))
            }
            None => (None, None),
        }
    }
}
