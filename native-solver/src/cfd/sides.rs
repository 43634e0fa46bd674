//! Which neighbour rows a grid row has, as a constant for the row kernels.
//!
//! A 7-point kernel over an x-row reads the rows at -y, +y, -z and +z; on the grid's faces
//! some are missing. Rather than test each neighbour at every cell, a row's kernel is
//! instantiated for its [`Sides`] (16 cases, [`on_sides`]): each is a loop without tests,
//! adding the terms that exist in the order the generic per-cell code adds them, so the
//! sums are the same to the bit.

/// Which of a row's -y, +y, -z, +z neighbour rows exist: bits 0 to 3. The row kernels
/// (the multigrid's `Raw` kernels, the pressure operator's `apply_row`) take it as a constant
/// ([`on_sides`]), so each of the 16 cases is a loop without tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sides(pub u8);

impl Sides {
    #[inline]
    pub fn of(y: usize, z: usize, ny: usize, nz: usize) -> Self {
        let bit = |b: bool, k: u8| (b as u8) << k;
        Sides(bit(y > 0, 0) | bit(y + 1 < ny, 1) | bit(z > 0, 2) | bit(z + 1 < nz, 3))
    }
}

/// `m` values of `v` from index `at`: the row kernels take every array as a slice of the
/// cells they compute, all of one length, so their loops have no bounds checks.
#[inline(always)]
pub fn span<T>(v: &[T], at: usize, m: usize) -> &[T] {
    &v[at..at + m]
}

/// `$f::<S>($args)` with the constant S = `$sides`.0, for each of the 16 [`Sides`].
macro_rules! on_sides {
    ($sides:expr, $f:ident($($arg:expr),* $(,)?)) => {
        match $sides.0 {
            0 => $f::<0>($($arg),*),
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            7 => $f::<7>($($arg),*),
            8 => $f::<8>($($arg),*),
            9 => $f::<9>($($arg),*),
            10 => $f::<10>($($arg),*),
            11 => $f::<11>($($arg),*),
            12 => $f::<12>($($arg),*),
            13 => $f::<13>($($arg),*),
            14 => $f::<14>($($arg),*),
            _ => $f::<15>($($arg),*),
        }
    };
}
pub(crate) use on_sides;
