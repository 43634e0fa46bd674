//! The coarsest level solved exactly: the operator as a dense matrix, factored by
//! Cholesky once per pressure solve (a few hundred cells at most).
//!
//! In the grid's x-fastest order the 7-point operator couples cells at most `band`
//! apart (nx ny, the z stride, where there is more than one plane), and its Cholesky
//! factor keeps that band: every entry of L further from the diagonal is exactly zero.
//! The factorisation and the solves skip those zeros, so they cost n band^2 and n band
//! instead of n^3 / 6 and n^2, and give the same numbers (each sum leaves out only
//! products that are zero, in the same order).

use super::stencil::Stencil;

pub struct Dense {
    n: usize,
    /// Largest distance from the diagonal of a nonzero of A (and so of L).
    band: usize,
    /// Lower triangle of L, row-major n x n.
    l: Vec<f64>,
    /// Rows without equation (zero diagonal): their solution is 0.
    empty: Vec<bool>,
}

impl Dense {
    pub fn factor(a: &Stencil) -> Self {
        let n = a.cells();
        let s = [1, a.n[0], a.n[0] * a.n[1]];
        let mut m = vec![0.0; n * n];
        let empty: Vec<bool> = a.diag.iter().map(|&d| d <= 0.0).collect();
        let band = (0..3)
            .filter(|&ax| a.n[ax] > 1)
            .map(|ax| s[ax])
            .max()
            .unwrap_or(0);
        for c in 0..n {
            m[c * n + c] = if empty[c] { 1.0 } else { a.diag[c] };
            for ax in 0..3 {
                let v = a.up[ax][c];
                if v != 0.0 && !empty[c] && !empty[c + s[ax]] {
                    m[(c + s[ax]) * n + c] = -v;
                    m[c * n + c + s[ax]] = -v;
                }
            }
        }
        // In place: m becomes L (lower triangle).
        for j in 0..n {
            let mut d = m[j * n + j];
            for k in j.saturating_sub(band)..j {
                d -= m[j * n + k] * m[j * n + k];
            }
            // The operator is diagonally dominant with a positive anchor, so d > 0 up to
            // round-off; guard the square root anyway.
            let d = d.max(f64::MIN_POSITIVE).sqrt();
            m[j * n + j] = d;
            for i in j + 1..(j + band + 1).min(n) {
                let mut v = m[i * n + j];
                for k in i.saturating_sub(band)..j {
                    v -= m[i * n + k] * m[j * n + k];
                }
                m[i * n + j] = v / d;
            }
        }
        Self {
            n,
            band,
            l: m,
            empty,
        }
    }

    /// x = A^-1 b.
    pub fn solve(&self, b: &[f64], x: &mut [f64]) {
        let (n, l, band) = (self.n, &self.l, self.band);
        for i in 0..n {
            let mut v = if self.empty[i] { 0.0 } else { b[i] };
            for k in i.saturating_sub(band)..i {
                v -= l[i * n + k] * x[k];
            }
            x[i] = v / l[i * n + i];
        }
        for i in (0..n).rev() {
            let mut v = x[i];
            for k in i + 1..(i + band + 1).min(n) {
                v -= l[k * n + i] * x[k];
            }
            x[i] = v / l[i * n + i];
        }
    }
}
