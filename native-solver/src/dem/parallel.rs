//! Work over particles split into pieces for the threads.
//!
//! A [`Piece`] is the part of the per-particle (and per-pair) arrays that one range of
//! particles writes; it is cut in two with `split_at_mut`, recursively, and the halves run
//! under `rayon::join`. Every particle's result is computed the same way whatever the
//! pieces, so results never depend on the thread count. With one thread (or without the
//! `parallel` feature) the whole range is one piece: no splitting, no synchronisation.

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

/// Fewest particles worth a piece of their own (below this a piece costs less than the
/// synchronisation that would hand it to another thread).
#[cfg(feature = "parallel")]
const MIN_PIECE: usize = 256;

/// Pieces per thread: pieces are cut for equal work, so two are enough to even out what
/// the estimate misses (work stealing takes care of it) without many synchronisations.
#[cfg(feature = "parallel")]
const PIECES_PER_THREAD: usize = 2;

/// Runs `f` on pieces of `piece` and combines their results with `combine`.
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
            let depth = (PIECES_PER_THREAD * threads)
                .next_power_of_two()
                .trailing_zeros();
            return go(piece, depth, f, combine);
        }
    }
    let _ = combine;
    f(piece)
}

#[cfg(feature = "parallel")]
fn go<P, R, F, C>(piece: P, depth: u32, f: &F, combine: &C) -> R
where
    P: Piece,
    R: Send,
    F: Fn(P) -> R + Sync,
    C: Fn(R, R) -> R + Sync,
{
    let n = piece.len();
    if depth == 0 || n < 2 * MIN_PIECE {
        return f(piece);
    }
    let at = piece.middle().clamp(MIN_PIECE, n - MIN_PIECE);
    let (a, b) = piece.split(at);
    let (ra, rb) = rayon::join(
        || go(a, depth - 1, f, combine),
        || go(b, depth - 1, f, combine),
    );
    combine(ra, rb)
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

/// Per-particle output slices starting at particle `start`: the simplest piece.
pub struct Slices<'a, T> {
    pub start: usize,
    pub data: &'a mut [T],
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
