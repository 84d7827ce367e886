//! Layer 1: one small trait over glam's f64 vectors, so that every kernel in batten is
//! written once and runs on 2D (`DVec2`), 3D (`DVec3`) and homogeneous (`DVec4`) points,
//! and on plain `f64` for scalar polynomials.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

pub use glam::{DVec2, DVec3, DVec4};

/// A stack buffer of points aligned to a 64-byte cache line. glam's f64 vectors are aligned
/// to 8 bytes only, so a buffer of them on the stack starts wherever the frame falls.
/// Unaligned, `Bezier::eval` at degree 5 took 12.5 to 13 ns in 5 of 16 processes of one
/// binary and 26 to 31 ns in the other 11, as the stack was placed (a probe timing 200,000
/// calls); aligned, 12.5 to 13.8 ns in all 16. Presumably (no hardware counters to tell)
/// a 16-byte `DVec2` across two lines slows de Casteljau's in-place steps, each storing a
/// point that the next level loads.
#[repr(C, align(64))]
pub(crate) struct CacheAligned<T>(pub(crate) T);

/// A point or vector in an affine space of `DIM` dimensions, with f64 coordinates.
///
/// Implemented for [`DVec2`], [`DVec3`], [`DVec4`] and `f64` (one dimension). The arithmetic operators are the
/// usual component-wise ones; the methods add what the curve kernels need beyond them.
pub trait Vector:
    Copy
    + Debug
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign<f64>
{
    /// The number of coordinates.
    const DIM: usize;
    /// The origin (every coordinate zero).
    const ZERO: Self;

    /// Coordinate `i` (0 = x). Returns NaN for `i >= DIM`, so that no index panics.
    fn coord(self, i: usize) -> f64;
    /// A vector built from `f(0), f(1), ..., f(DIM - 1)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// The dot product.
    fn dot(self, other: Self) -> f64;
    /// The component-wise minimum.
    #[must_use]
    fn min_by_coord(self, other: Self) -> Self;
    /// The component-wise maximum.
    #[must_use]
    fn max_by_coord(self, other: Self) -> Self;

    /// True when every coordinate is finite (neither NaN nor infinite).
    fn is_finite_vec(self) -> bool {
        (0..Self::DIM).all(|i| self.coord(i).is_finite())
    }
    /// The squared Euclidean length.
    fn length_squared(self) -> f64 {
        self.dot(self)
    }
    /// The Euclidean length.
    fn length(self) -> f64 {
        self.length_squared().sqrt()
    }
    /// The Euclidean distance to `other`.
    fn distance(self, other: Self) -> f64 {
        (self - other).length()
    }
    /// The largest absolute coordinate (the max norm).
    fn max_abs(self) -> f64 {
        (0..Self::DIM).fold(0.0, |m, i| f64::max(m, self.coord(i).abs()))
    }
    /// `(1 - t) * self + t * other`.
    ///
    /// This form returns `self` exactly at `t = 0` and `other` exactly at `t = 1`, which
    /// keeps the end points of subdivided curves bit-exact. It also extrapolates for `t`
    /// outside [0, 1].
    #[inline(always)]
    #[must_use]
    fn lerp_to(self, other: Self, t: f64) -> Self {
        self * (1.0 - t) + other * t
    }
}

macro_rules! impl_vector {
    ($t:ty, $dim:expr, [$($c:ident),+]) => {
        impl Vector for $t {
            const DIM: usize = $dim;
            const ZERO: Self = <$t>::ZERO;

            #[inline(always)]
            fn coord(self, i: usize) -> f64 {
                self.to_array().get(i).copied().unwrap_or(f64::NAN)
            }
            #[inline(always)]
            fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
                let mut i = 0;
                $(let $c = { let v = f(i); i += 1; v };)+
                let _ = i;
                <$t>::new($($c),+)
            }
            #[inline(always)]
            fn dot(self, other: Self) -> f64 {
                <$t>::dot(self, other)
            }
            #[inline(always)]
            fn min_by_coord(self, other: Self) -> Self {
                <$t>::min(self, other)
            }
            #[inline(always)]
            fn max_by_coord(self, other: Self) -> Self {
                <$t>::max(self, other)
            }
            #[inline(always)]
            fn is_finite_vec(self) -> bool {
                <$t>::is_finite(self)
            }
        }
    };
}

impl_vector!(DVec2, 2, [x, y]);
impl_vector!(DVec3, 3, [x, y, z]);
impl_vector!(DVec4, 4, [x, y, z, w]);

/// Scalars are one-dimensional vectors: `Bezier<f64>` is a polynomial in Bernstein form.
impl Vector for f64 {
    const DIM: usize = 1;
    const ZERO: Self = 0.0;

    #[inline(always)]
    fn coord(self, i: usize) -> f64 {
        if i == 0 { self } else { f64::NAN }
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn dot(self, other: Self) -> f64 {
        self * other
    }
    #[inline(always)]
    fn min_by_coord(self, other: Self) -> Self {
        self.min(other)
    }
    #[inline(always)]
    fn max_by_coord(self, other: Self) -> Self {
        self.max(other)
    }
}

/// A point type with a homogeneous counterpart of one more dimension, used by rational
/// curves: the point `p` with weight `w` is the homogeneous point `(w * p, w)`.
pub trait Homogeneous: Vector {
    /// The homogeneous type (`DVec3` for `DVec2`, `DVec4` for `DVec3`).
    type H: Vector;
    /// `(w * self, w)`.
    fn homogenize(self, w: f64) -> Self::H;
    /// The first `DIM` coordinates of a homogeneous point (the weighted point `w * p`).
    fn weighted_part(h: Self::H) -> Self;
    /// The weight (last coordinate) of a homogeneous point.
    fn weight_of(h: Self::H) -> f64;
    /// The projection `h.xyz / h.w`, the point a homogeneous point stands for. Infinite or
    /// NaN when the weight is zero: callers that accept zero weights check it first.
    fn project(h: Self::H) -> Self;
}

impl Homogeneous for DVec2 {
    type H = DVec3;
    #[inline(always)]
    fn homogenize(self, w: f64) -> DVec3 {
        (self * w).extend(w)
    }
    #[inline(always)]
    fn weighted_part(h: DVec3) -> DVec2 {
        h.truncate()
    }
    #[inline(always)]
    fn weight_of(h: DVec3) -> f64 {
        h.z
    }
    #[inline(always)]
    fn project(h: DVec3) -> DVec2 {
        h.truncate() / h.z
    }
}

impl Homogeneous for DVec3 {
    type H = DVec4;
    #[inline(always)]
    fn homogenize(self, w: f64) -> DVec4 {
        (self * w).extend(w)
    }
    #[inline(always)]
    fn weighted_part(h: DVec4) -> DVec3 {
        h.truncate()
    }
    #[inline(always)]
    fn weight_of(h: DVec4) -> f64 {
        h.w
    }
    #[inline(always)]
    fn project(h: DVec4) -> DVec3 {
        h.truncate() / h.w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coords_and_from_fn_agree() {
        let v = DVec3::new(1.0, -2.0, 3.5);
        assert_eq!(DVec3::from_fn(|i| v.coord(i)), v);
        assert!(v.coord(3).is_nan());
        assert_eq!(v.max_abs(), 3.5);
        let h = DVec4::from_fn(|i| i as f64);
        assert_eq!(h, DVec4::new(0.0, 1.0, 2.0, 3.0));
    }

    #[test]
    fn lerp_is_exact_at_the_ends() {
        let a = DVec2::new(0.1, 0.7);
        let b = DVec2::new(1e6 / 3.0, -0.3);
        assert_eq!(a.lerp_to(b, 0.0), a);
        assert_eq!(a.lerp_to(b, 1.0), b);
        assert_eq!(a.lerp_to(b, 2.0), b * 2.0 - a);
    }

    #[test]
    fn homogeneous_round_trip() {
        let p = DVec2::new(3.0, -4.0);
        let h = p.homogenize(2.0);
        assert_eq!(h, DVec3::new(6.0, -8.0, 2.0));
        assert_eq!(DVec2::weight_of(h), 2.0);
        assert_eq!(DVec2::project(h), p);
        let q = DVec3::new(1.0, 2.0, 3.0);
        assert_eq!(DVec3::project(q.homogenize(0.5)), q);
    }

    #[test]
    fn finiteness() {
        assert!(DVec2::new(1.0, 2.0).is_finite_vec());
        assert!(!DVec2::new(f64::NAN, 2.0).is_finite_vec());
        assert!(!DVec3::new(1.0, f64::INFINITY, 0.0).is_finite_vec());
    }
}
