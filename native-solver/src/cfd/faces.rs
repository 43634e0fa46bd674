//! Face geometry of the staggered grid: a face's lattice coordinates, the cells on either
//! side of it, the faces of a row that lie between two cells (so that the row kernels walk
//! them by strides), and the mean of a cell quantity at a face.

use super::grid::Grid;

/// Lattice coordinates of face `f` normal to `a`.
#[inline]
pub(crate) fn face_coords(g: &Grid, a: usize, f: usize) -> [usize; 3] {
    let mut m = g.n;
    m[a] += 1;
    [f % m[0], (f / m[0]) % m[1], f / (m[0] * m[1])]
}

/// The cells below and above a face along its axis (None outside the grid).
#[inline]
pub(crate) fn face_cells(g: &Grid, a: usize, fc: [usize; 3]) -> (Option<usize>, Option<usize>) {
    let lo = (fc[a] > 0).then(|| {
        let mut c = fc;
        c[a] -= 1;
        g.idx(c)
    });
    let hi = (fc[a] < g.n[a]).then(|| g.idx(fc));
    (lo, hi)
}

/// The a-faces of one face row (y = j, z = k of the a-face lattice) that lie between two
/// cells: face i of `range` has the cell `base + i` above it and `base + i - below`
/// below it. None where the whole row lies on the boundary (j or k at an end across a).
#[derive(Debug)]
pub(crate) struct InnerFaces {
    range: std::ops::Range<usize>,
    base: usize,
    below: usize,
}

impl InnerFaces {
    /// The faces of the row that lie between two cells, the cell above the first of them
    /// and the distance to the cell below each: face `range.start + q` has the cells
    /// `above + q - below` and `above + q`.
    #[inline]
    pub fn run(this: Option<&Self>) -> (std::ops::Range<usize>, usize, usize) {
        match this {
            Some(c) => (c.range.clone(), c.base + c.range.start, c.below),
            None => (0..0, 0, 0),
        }
    }

    /// [`face_cells`] of face i of the row: from the strides inside `range`, else from
    /// the face's coordinates.
    #[inline]
    pub fn cells_of(
        this: Option<&Self>,
        g: &Grid,
        a: usize,
        fc: [usize; 3],
    ) -> (Option<usize>, Option<usize>) {
        match this {
            Some(c) if c.range.contains(&fc[0]) => {
                let hi = c.base + fc[0];
                (Some(hi - c.below), Some(hi))
            }
            _ => face_cells(g, a, fc),
        }
    }
}

#[inline]
pub(crate) fn inner_faces(g: &Grid, a: usize, j: usize, k: usize) -> Option<InnerFaces> {
    let n = g.n;
    let (range, inside) = match a {
        0 => (1..n[0], true),
        1 => (0..n[0], j > 0 && j < n[1]),
        _ => (0..n[0], k > 0 && k < n[2]),
    };
    (inside && !range.is_empty()).then(|| InnerFaces {
        range,
        base: n[0] * (j + n[1] * k),
        below: [1, n[0], n[0] * n[1]][a],
    })
}

#[inline]
pub(crate) fn face_mean(x: &[f64], lo: Option<usize>, hi: Option<usize>) -> f64 {
    match (lo, hi) {
        (Some(l), Some(r)) => 0.5 * (x[l] + x[r]),
        (Some(l), None) => x[l],
        (None, Some(r)) => x[r],
        (None, None) => 0.0,
    }
}
