//! The coarsest level solved exactly: the operator's Cholesky factor, once per pressure
//! solve (a few hundred cells at most).
//!
//! In the grid's x-fastest order the 7-point operator couples cells at most `band`
//! apart (nx ny, the z stride, where there is more than one plane), and its Cholesky
//! factor keeps that band: every entry of L further from the diagonal is exactly zero.
//! The factorisation and the solves skip those zeros, so they cost n band^2 and n band
//! instead of n^3 / 6 and n^2, and give the same numbers (each sum leaves out only
//! products that are zero, in the same order). Only the band is kept: n (band + 1)
//! numbers, 3,600 for the settling mesh's 225 coarsest cells instead of the 50,625 of the
//! whole matrix, which was allocated and zeroed every solve.

use super::stencil::Stencil;

pub struct Dense {
    n: usize,
    /// Largest distance from the diagonal of a nonzero of A (and so of L).
    band: usize,
    /// The band of L, row by row: entry (i, k), i - band <= k <= i, at
    /// [`Dense::at`]`(i, k)` (the entries outside the band are zero and not kept).
    l: Vec<f64>,
    /// Rows without equation (zero diagonal): their solution is 0.
    empty: Vec<bool>,
}

impl Dense {
    /// Index of entry (i, k) of the band, i - band <= k <= i.
    #[inline]
    fn at(&self, i: usize, k: usize) -> usize {
        i * (self.band + 1) + self.band + k - i
    }

    pub fn factor(a: &Stencil) -> Self {
        let n = a.cells();
        let s = [1, a.n[0], a.n[0] * a.n[1]];
        let empty: Vec<bool> = a.diag.iter().map(|&d| d <= 0.0).collect();
        let band = (0..3)
            .filter(|&ax| a.n[ax] > 1)
            .map(|ax| s[ax])
            .max()
            .unwrap_or(0);
        let mut d = Self {
            n,
            band,
            l: vec![0.0; n * (band + 1)],
            empty,
        };
        for c in 0..n {
            let cc = d.at(c, c);
            d.l[cc] = if d.empty[c] { 1.0 } else { a.diag[c] };
            for ax in 0..3 {
                let v = a.up[ax][c];
                if v != 0.0 && !d.empty[c] && !d.empty[c + s[ax]] {
                    let lower = d.at(c + s[ax], c);
                    d.l[lower] = -v;
                }
            }
        }
        d.cholesky();
        d
    }

    /// Row i of the band: entries (i, i - band) to (i, i), those before column 0 zero.
    #[inline]
    fn row(&self, i: usize) -> &[f64] {
        let w = self.band + 1;
        &self.l[i * w..(i + 1) * w]
    }

    /// In place: the band of A becomes that of L.
    fn cholesky(&mut self) {
        let (n, band, w) = (self.n, self.band, self.band + 1);
        for j in 0..n {
            // Row j's entries (j, k) for k from max(0, j - band) to j - 1 sit at the end
            // of its first `band` slots.
            let lo = band - j.min(band);
            let rj = &self.l[j * w..(j + 1) * w];
            let mut d = rj[band];
            for v in &rj[lo..band] {
                d -= v * v;
            }
            // The operator is diagonally dominant with a positive anchor, so d > 0 up to
            // round-off; guard the square root anyway.
            let d = d.max(f64::MIN_POSITIVE).sqrt();
            self.l[j * w + band] = d;
            for i in j + 1..(j + band + 1).min(n) {
                // (i, k) and (j, k) for k from max(0, i - band) to j - 1.
                let (split, rest) = self.l.split_at_mut(i * w);
                let rj = &split[j * w..(j + 1) * w];
                let ri = &mut rest[..w];
                let first = i.saturating_sub(band);
                let (oi, oj) = (band + first - i, band + first - j);
                let len = j - first;
                let mut v = ri[band + j - i];
                for (a, b) in ri[oi..oi + len].iter().zip(&rj[oj..oj + len]) {
                    v -= a * b;
                }
                ri[band + j - i] = v / d;
            }
        }
    }

    /// x = A^-1 b.
    pub fn solve(&self, b: &[f64], x: &mut [f64]) {
        let (n, band) = (self.n, self.band);
        for i in 0..n {
            let mut v = if self.empty[i] { 0.0 } else { b[i] };
            let first = i.saturating_sub(band);
            let r = self.row(i);
            for (l, xk) in r[band + first - i..band].iter().zip(&x[first..i]) {
                v -= l * xk;
            }
            x[i] = v / r[band];
        }
        for i in (0..n).rev() {
            let mut v = x[i];
            for k in i + 1..(i + band + 1).min(n) {
                v -= self.l[self.at(k, i)] * x[k];
            }
            x[i] = v / self.row(i)[band];
        }
    }
}
