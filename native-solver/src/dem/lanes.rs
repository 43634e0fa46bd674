//! Lanes for the contact kernel: the kernel, the contact laws and the rolling models are
//! written once over a [`Lane`], and run on one contact (`f64`) or on two side by side
//! ([`F2`]), so that the two chains of square roots and divisions overlap.
//!
//! Each lane of [`F2`] performs exactly the IEEE operations the `f64` code performs, in the
//! same order (no fused multiply-add, no reciprocal for a division), so a contact computed
//! in a lane is bit-identical to the same contact computed alone. Branches of the scalar
//! code become [`Lane::select`]s: both sides are computed and one kept; the kept side is
//! the same expression as before. [`V3`] mirrors nalgebra's `Vector3` arithmetic term by
//! term (`dot` = (x x' + y y') + z z', nalgebra's order; `cross` its formula).
//!
//! About 430 lines: [`F2`] twice, on SSE2 and as plain pairs for other targets, each a
//! whole [`Lane`].

use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::math::Vec3;

/// One contact's number (`f64`) or two contacts' ([`F2`]).
pub trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A comparison's result, lane by lane.
    type Mask: Copy;
    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// `f64::min` lane by lane (where one is NaN, the other).
    fn min(self, o: Self) -> Self;
    fn gt(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Whether the mask holds in every lane.
    fn all(m: Self::Mask) -> bool;
    /// `a` where `m` holds, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        f64::min(self, o)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn eq(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn or(a: bool, b: bool) -> bool {
        a || b
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
}

/// Two contacts' numbers, one per lane: SSE2's packed doubles (every x86_64 has them),
/// whose operations are the scalar IEEE ones lane by lane.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub struct F2(arch::__m128d);

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64 as arch;

// The SSE2 intrinsics are `unsafe fn`s on older compilers and safe where the target has
// SSE2 (every x86_64) on newer ones: hence the `unsafe` blocks, allowed when unneeded.
#[cfg(target_arch = "x86_64")]
#[allow(unused_unsafe)]
mod sse2 {
    use super::{arch::*, F2};
    use std::ops::{Add, Div, Mul, Neg, Sub};

    macro_rules! lanewise {
        ($trait:ident, $fn:ident, $op:ident) => {
            impl $trait for F2 {
                type Output = F2;
                #[inline(always)]
                fn $fn(self, o: F2) -> F2 {
                    F2(unsafe { $op(self.0, o.0) })
                }
            }
        };
    }
    lanewise!(Add, add, _mm_add_pd);
    lanewise!(Sub, sub, _mm_sub_pd);
    lanewise!(Mul, mul, _mm_mul_pd);
    lanewise!(Div, div, _mm_div_pd);

    impl Neg for F2 {
        type Output = F2;
        #[inline(always)]
        fn neg(self) -> F2 {
            // -x flips the sign bit, as the scalar negation does.
            F2(unsafe { _mm_xor_pd(self.0, _mm_set1_pd(-0.0)) })
        }
    }

    impl super::Lane for F2 {
        /// All ones in a lane where the comparison holds.
        type Mask = F2;
        #[inline(always)]
        fn splat(x: f64) -> Self {
            F2(unsafe { _mm_set1_pd(x) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            F2(unsafe { _mm_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            F2(unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            // f64::min as compiled for x86: minpd(o, self), and o where self is NaN.
            unsafe {
                let m = _mm_min_pd(o.0, self.0);
                let nan = _mm_cmpunord_pd(self.0, self.0);
                F2(_mm_or_pd(_mm_and_pd(nan, o.0), _mm_andnot_pd(nan, m)))
            }
        }
        #[inline(always)]
        fn gt(self, o: Self) -> F2 {
            F2(unsafe { _mm_cmpgt_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn eq(self, o: Self) -> F2 {
            F2(unsafe { _mm_cmpeq_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn or(a: F2, b: F2) -> F2 {
            F2(unsafe { _mm_or_pd(a.0, b.0) })
        }
        #[inline(always)]
        fn all(m: F2) -> bool {
            unsafe { _mm_movemask_pd(m.0) == 3 }
        }
        #[inline(always)]
        fn select(m: F2, a: Self, b: Self) -> Self {
            F2(unsafe { _mm_or_pd(_mm_and_pd(m.0, a.0), _mm_andnot_pd(m.0, b.0)) })
        }
    }

    impl F2 {
        /// The lanes of two numbers.
        #[inline(always)]
        pub fn pack(a: f64, b: f64) -> Self {
            F2(unsafe { _mm_setr_pd(a, b) })
        }
        /// Both lanes.
        #[inline(always)]
        pub fn lanes(self) -> [f64; 2] {
            let mut out = [0.0; 2];
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
    }
}

/// Two contacts' numbers, one per lane (plain pairs where SSE2 is not there).
#[cfg(not(target_arch = "x86_64"))]
#[derive(Clone, Copy, Debug)]
pub struct F2([f64; 2]);

#[cfg(not(target_arch = "x86_64"))]
mod plain {
    use super::F2;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    impl F2 {
        #[inline(always)]
        fn map(self, f: impl Fn(f64) -> f64) -> Self {
            F2([f(self.0[0]), f(self.0[1])])
        }
        #[inline(always)]
        fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
            F2([f(self.0[0], o.0[0]), f(self.0[1], o.0[1])])
        }
        #[inline(always)]
        fn test(self, o: Self, f: impl Fn(f64, f64) -> bool) -> [bool; 2] {
            [f(self.0[0], o.0[0]), f(self.0[1], o.0[1])]
        }
        /// The lanes of two numbers.
        #[inline(always)]
        pub fn pack(a: f64, b: f64) -> Self {
            F2([a, b])
        }
        /// Both lanes.
        #[inline(always)]
        pub fn lanes(self) -> [f64; 2] {
            self.0
        }
    }

    macro_rules! lanewise {
        ($trait:ident, $fn:ident, $op:tt) => {
            impl $trait for F2 {
                type Output = F2;
                #[inline(always)]
                fn $fn(self, o: F2) -> F2 {
                    self.zip(o, |a, b| a $op b)
                }
            }
        };
    }
    lanewise!(Add, add, +);
    lanewise!(Sub, sub, -);
    lanewise!(Mul, mul, *);
    lanewise!(Div, div, /);

    impl Neg for F2 {
        type Output = F2;
        #[inline(always)]
        fn neg(self) -> F2 {
            self.map(|a| -a)
        }
    }

    impl super::Lane for F2 {
        type Mask = [bool; 2];
        #[inline(always)]
        fn splat(x: f64) -> Self {
            F2([x, x])
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            self.map(f64::sqrt)
        }
        #[inline(always)]
        fn abs(self) -> Self {
            self.map(f64::abs)
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            self.zip(o, f64::min)
        }
        #[inline(always)]
        fn gt(self, o: Self) -> [bool; 2] {
            self.test(o, |a, b| a > b)
        }
        #[inline(always)]
        fn eq(self, o: Self) -> [bool; 2] {
            self.test(o, |a, b| a == b)
        }
        #[inline(always)]
        fn or(a: [bool; 2], b: [bool; 2]) -> [bool; 2] {
            [a[0] || b[0], a[1] || b[1]]
        }
        #[inline(always)]
        fn all(m: [bool; 2]) -> bool {
            m[0] && m[1]
        }
        #[inline(always)]
        fn select(m: [bool; 2], a: Self, b: Self) -> Self {
            F2([
                if m[0] { a.0[0] } else { b.0[0] },
                if m[1] { a.0[1] } else { b.0[1] },
            ])
        }
    }
}

/// A vector of lanes, with nalgebra's arithmetic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<S> {
    pub x: S,
    pub y: S,
    pub z: S,
}

impl<S: Lane> V3<S> {
    #[inline(always)]
    pub fn zeros() -> Self {
        let z = S::splat(0.0);
        V3 { x: z, y: z, z }
    }
    #[inline(always)]
    pub fn dot(&self, o: &Self) -> S {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn norm(&self) -> S {
        // nalgebra: sqrt(0 + dot(v, v)); 0 + x = x for the x >= 0 of a sum of squares.
        self.dot(self).sqrt()
    }
    #[inline(always)]
    pub fn cross(&self, b: &Self) -> Self {
        V3 {
            x: self.y * b.z - self.z * b.y,
            y: self.z * b.x - self.x * b.z,
            z: self.x * b.y - self.y * b.x,
        }
    }
    /// s v, component by component.
    #[inline(always)]
    pub fn scale(&self, s: S) -> Self {
        V3 {
            x: s * self.x,
            y: s * self.y,
            z: s * self.z,
        }
    }
    #[inline(always)]
    pub fn select(m: S::Mask, a: Self, b: Self) -> Self {
        V3 {
            x: S::select(m, a.x, b.x),
            y: S::select(m, a.y, b.y),
            z: S::select(m, a.z, b.z),
        }
    }
}

impl<S: Lane> Add for V3<S> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl<S: Lane> Sub for V3<S> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl From<Vec3> for V3<f64> {
    #[inline(always)]
    fn from(v: Vec3) -> Self {
        V3 {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<V3<f64>> for Vec3 {
    #[inline(always)]
    fn from(v: V3<f64>) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

impl V3<F2> {
    /// The lanes of two vectors.
    #[inline(always)]
    pub fn pack(a: &Vec3, b: &Vec3) -> Self {
        V3 {
            x: F2::pack(a.x, b.x),
            y: F2::pack(a.y, b.y),
            z: F2::pack(a.z, b.z),
        }
    }
    /// The two vectors.
    #[inline(always)]
    pub fn lanes(&self) -> [Vec3; 2] {
        let (x, y, z) = (self.x.lanes(), self.y.lanes(), self.z.lanes());
        [Vec3::new(x[0], y[0], z[0]), Vec3::new(x[1], y[1], z[1])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// V3's arithmetic is nalgebra's, to the bit.
    #[test]
    fn v3_matches_nalgebra() {
        let a = Vec3::new(0.1, -2.3e-3, 7.7);
        let b = Vec3::new(-1.0 / 3.0, 5.5e4, 2.0f64.sqrt());
        let (va, vb) = (V3::from(a), V3::from(b));
        assert_eq!(va.dot(&vb).to_bits(), a.dot(&b).to_bits());
        assert_eq!(va.norm().to_bits(), a.norm().to_bits());
        assert_eq!(Vec3::from(va.cross(&vb)), a.cross(&b));
        assert_eq!(Vec3::from(va.scale(0.3)), 0.3 * a);
        assert_eq!(Vec3::from(va - vb), a - b);
        let two = V3::pack(&a, &b);
        assert_eq!(two.norm().lanes()[1].to_bits(), b.norm().to_bits());
        assert_eq!(two.lanes(), [a, b]);
        // Lanes: the scalar operations, NaN and signs included.
        let (x, y) = (F2::pack(-0.0, f64::NAN), F2::pack(3.0, 2.0));
        assert_eq!((-x).lanes()[0].to_bits(), 0.0f64.to_bits());
        assert_eq!(x.abs().lanes()[0].to_bits(), 0.0f64.to_bits());
        assert_eq!(x.min(y).lanes()[1], 2.0f64.min(f64::NAN));
        assert_eq!(y.min(x).lanes()[1], 2.0);
        assert!(!F2::all(x.gt(y)) && !F2::all(y.eq(y.sqrt())));
    }
}
