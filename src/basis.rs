//! Layer 2: cubic bases as 4x4 matrices, and exact conversion of a segment's geometry from
//! any basis to any other.
//!
//! The convention is the lecture's (`shared/seed/splines-lecture.txt`):
//!
//! ```text
//! P(t)^T = (t^3  t^2  t  1) . M . G
//! ```
//!
//! where `M` is the basis matrix and `G` holds the segment's four geometry rows (points or
//! tangent vectors). Matrices are stored row-major, as printed in the lecture.
//!
//! | basis | geometry rows `G` | matrix |
//! |---|---|---|
//! | [`Basis::Monomial`] | `(a3, a2, a1, a0)`, `P = a3 t^3 + a2 t^2 + a1 t + a0` | identity |
//! | [`Basis::Hermite`] | `(p1, t1, t2, p2)`: end points and end derivatives | [`HERMITE`] |
//! | [`Basis::Bezier`] | `(b0, b1, b2, b3)` | [`BEZIER`] `= H . T_BH` |
//! | [`Basis::CatmullRom`] | `(c0, c1, c2, c3)`: the segment runs from c1 to c2 | [`CATMULL_ROM`] `= H . T_CH` |
//! | [`Basis::Cardinal`] | as Catmull-Rom, tangents `s (c2 - c0)`, `s (c3 - c1)` | [`cardinal_matrix`] |
//! | [`Basis::BSpline`] | `(d0, d1, d2, d3)`: uniform cubic B-spline | [`BSPLINE`] |
//! | [`Basis::Custom`] | whatever the user's matrix means | given |
//!
//! Every built-in basis other than the monomial one is `H . T_X` for a change-of-basis
//! matrix `T_X` that maps its geometry to Hermite geometry. A conversion from basis X to
//! basis Y is `G_Y = M_Y^-1 . M_X . G_X`, which batten evaluates as `T_Y^-1 . T_X`: the same
//! matrix, with every inverse written out in closed form (exact rationals in the source), so
//! that nothing is inverted numerically at run time and the common conversions (Hermite to
//! Bezier, Catmull-Rom to Bezier) use the sparse matrices of the lecture directly.

use crate::error::{Error, Result};
use crate::vector::Vector;
use core::ops::Mul;

/// A 4x4 matrix of f64, row-major: `self.0[row][column]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Matrix4(pub [[f64; 4]; 4]);

impl Matrix4 {
    /// The identity matrix.
    pub const IDENTITY: Matrix4 = Matrix4([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);

    /// The transpose.
    #[must_use]
    pub fn transpose(&self) -> Matrix4 {
        let m = &self.0;
        Matrix4(core::array::from_fn(|i| core::array::from_fn(|j| m[j][i])))
    }

    /// Every entry multiplied by `s`.
    #[must_use]
    pub fn scaled(&self, s: f64) -> Matrix4 {
        Matrix4(self.0.map(|row| row.map(|x| x * s)))
    }

    /// The row vector `r . M`.
    #[inline]
    pub fn row_times(&self, r: [f64; 4]) -> [f64; 4] {
        let m = &self.0;
        core::array::from_fn(|j| r[0] * m[0][j] + r[1] * m[1][j] + r[2] * m[2][j] + r[3] * m[3][j])
    }

    /// `M . G` for a geometry of four rows of points or vectors.
    #[inline(always)]
    pub fn apply<V: Vector>(&self, g: &[V; 4]) -> [V; 4] {
        let m = &self.0;
        core::array::from_fn(|i| g[0] * m[i][0] + g[1] * m[i][1] + g[2] * m[i][2] + g[3] * m[i][3])
    }

    /// The largest absolute difference between corresponding entries.
    pub fn max_abs_diff(&self, other: &Matrix4) -> f64 {
        let mut d: f64 = 0.0;
        for i in 0..4 {
            for j in 0..4 {
                d = d.max((self.0[i][j] - other.0[i][j]).abs());
            }
        }
        d
    }

    /// The inverse by Gauss-Jordan elimination with partial pivoting.
    ///
    /// Only for matrices given by a user ([`CustomBasis::new`]); the built-in bases carry
    /// closed-form inverses. Fails with [`Error::SingularBasis`] when a pivot is zero, not
    /// finite, or smaller than `1e-12` times the largest entry.
    pub fn inverse(&self) -> Result<Matrix4> {
        let mut a = self.0;
        let mut inv = Matrix4::IDENTITY.0;
        let scale = a
            .iter()
            .flatten()
            .fold(0.0_f64, |m, x| m.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        for col in 0..4 {
            let (p, pv) = (col..4)
                .map(|r| (r, a[r][col].abs()))
                .fold((col, -1.0), |best, c| if c.1 > best.1 { c } else { best });
            if !(pv.is_finite() && pv > 1e-12 * scale) {
                return Err(Error::SingularBasis { pivot: pv });
            }
            a.swap(col, p);
            inv.swap(col, p);
            let d = a[col][col];
            for j in 0..4 {
                a[col][j] /= d;
                inv[col][j] /= d;
            }
            for r in 0..4 {
                if r != col {
                    let f = a[r][col];
                    for j in 0..4 {
                        a[r][j] -= f * a[col][j];
                        inv[r][j] -= f * inv[col][j];
                    }
                }
            }
        }
        Ok(Matrix4(inv))
    }
}

impl Mul for Matrix4 {
    type Output = Matrix4;
    fn mul(self, rhs: Matrix4) -> Matrix4 {
        let (a, b) = (&self.0, &rhs.0);
        Matrix4(core::array::from_fn(|i| {
            core::array::from_fn(|j| {
                a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] + a[i][3] * b[3][j]
            })
        }))
    }
}

const THIRD: f64 = 1.0 / 3.0;
const TWO_THIRDS: f64 = 2.0 / 3.0;
const SIXTH: f64 = 1.0 / 6.0;

/// The Hermite basis matrix `H` for geometry `(p1, t1, t2, p2)`, as printed in the lecture.
pub const HERMITE: Matrix4 = Matrix4([
    [2.0, 1.0, 1.0, -2.0],
    [-3.0, -2.0, -1.0, 3.0],
    [0.0, 1.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0],
]);

/// `H^-1`: the lecture's constraint matrix, whose rows evaluate `P(0)`, `P'(0)`, `P'(1)`,
/// `P(1)` from monomial geometry `(a3, a2, a1, a0)`.
pub const HERMITE_INV: Matrix4 = Matrix4([
    [0.0, 0.0, 0.0, 1.0],
    [0.0, 0.0, 1.0, 0.0],
    [3.0, 2.0, 1.0, 0.0],
    [1.0, 1.0, 1.0, 1.0],
]);

/// `T_BH`: Bezier geometry `(b0, b1, b2, b3)` to Hermite geometry, `t1 = 3 (b1 - b0)`,
/// `t2 = 3 (b3 - b2)`.
pub const T_BH: Matrix4 = Matrix4([
    [1.0, 0.0, 0.0, 0.0],
    [-3.0, 3.0, 0.0, 0.0],
    [0.0, 0.0, -3.0, 3.0],
    [0.0, 0.0, 0.0, 1.0],
]);

/// `T_BH^-1`: Hermite geometry to Bezier, `b1 = p1 + t1 / 3`, `b2 = p2 - t2 / 3`.
pub const T_BH_INV: Matrix4 = Matrix4([
    [1.0, 0.0, 0.0, 0.0],
    [1.0, THIRD, 0.0, 0.0],
    [0.0, 0.0, -THIRD, 1.0],
    [0.0, 0.0, 0.0, 1.0],
]);

/// The Bezier basis matrix `B = H . T_BH`, as printed in the lecture.
pub const BEZIER: Matrix4 = Matrix4([
    [-1.0, 3.0, -3.0, 1.0],
    [3.0, -6.0, 3.0, 0.0],
    [-3.0, 3.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0],
]);

/// `B^-1`: monomial geometry `(a3, a2, a1, a0)` to Bezier control points.
pub const BEZIER_INV: Matrix4 = Matrix4([
    [0.0, 0.0, 0.0, 1.0],
    [0.0, 0.0, THIRD, 1.0],
    [0.0, THIRD, TWO_THIRDS, 1.0],
    [1.0, 1.0, 1.0, 1.0],
]);

/// `T_CH`: Catmull-Rom geometry `(c0, c1, c2, c3)` to Hermite, `t1 = (c2 - c0) / 2`,
/// `t2 = (c3 - c1) / 2`, as printed in the lecture.
pub const T_CH: Matrix4 = Matrix4([
    [0.0, 1.0, 0.0, 0.0],
    [-0.5, 0.0, 0.5, 0.0],
    [0.0, -0.5, 0.0, 0.5],
    [0.0, 0.0, 1.0, 0.0],
]);

/// `T_CH^-1`: Hermite geometry to Catmull-Rom, `c0 = p2 - 2 t1`, `c3 = p1 + 2 t2`.
pub const T_CH_INV: Matrix4 = Matrix4([
    [0.0, -2.0, 0.0, 1.0],
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
    [1.0, 0.0, 2.0, 0.0],
]);

/// The Catmull-Rom basis matrix `C = H . T_CH = 1/2 [[-1,3,-3,1],[2,-5,4,-1],[-1,0,1,0],[0,2,0,0]]`.
///
/// Its first column gives the basis function `C_0(t) = -1/2 t (1-t)^2`; the lecture prints
/// `+1/2 t (1-t)^2`, a sign slip (with it the four weights would not sum to 1).
pub const CATMULL_ROM: Matrix4 = Matrix4([
    [-0.5, 1.5, -1.5, 0.5],
    [1.0, -2.5, 2.0, -0.5],
    [-0.5, 0.0, 0.5, 0.0],
    [0.0, 1.0, 0.0, 0.0],
]);

/// `C^-1`: monomial geometry to Catmull-Rom control points.
pub const CATMULL_ROM_INV: Matrix4 = Matrix4([
    [1.0, 1.0, -1.0, 1.0],
    [0.0, 0.0, 0.0, 1.0],
    [1.0, 1.0, 1.0, 1.0],
    [6.0, 4.0, 2.0, 1.0],
]);

/// The uniform cubic B-spline basis matrix `1/6 [[-1,3,-3,1],[3,-6,3,0],[-3,0,3,0],[1,4,1,0]]`.
pub const BSPLINE: Matrix4 = Matrix4([
    [-SIXTH, 0.5, -0.5, SIXTH],
    [0.5, -1.0, 0.5, 0.0],
    [-0.5, 0.0, 0.5, 0.0],
    [SIXTH, TWO_THIRDS, SIXTH, 0.0],
]);

/// `S^-1`: monomial geometry to uniform B-spline control points.
pub const BSPLINE_INV: Matrix4 = Matrix4([
    [0.0, TWO_THIRDS, -1.0, 1.0],
    [0.0, -THIRD, 0.0, 1.0],
    [0.0, TWO_THIRDS, 1.0, 1.0],
    [6.0, 11.0 / 3.0, 2.0, 1.0],
]);

/// `T_SH`: uniform B-spline geometry to Hermite, `p1 = (d0 + 4 d1 + d2) / 6`,
/// `t1 = (d2 - d0) / 2`, `t2 = (d3 - d1) / 2`, `p2 = (d1 + 4 d2 + d3) / 6`.
pub const T_SH: Matrix4 = Matrix4([
    [SIXTH, TWO_THIRDS, SIXTH, 0.0],
    [-0.5, 0.0, 0.5, 0.0],
    [0.0, -0.5, 0.0, 0.5],
    [0.0, SIXTH, TWO_THIRDS, SIXTH],
]);

/// `T_SH^-1`: Hermite geometry to uniform B-spline control points.
pub const T_SH_INV: Matrix4 = Matrix4([
    [-1.0, -7.0 / 3.0, -TWO_THIRDS, 2.0],
    [2.0, TWO_THIRDS, THIRD, -1.0],
    [-1.0, -THIRD, -TWO_THIRDS, 2.0],
    [2.0, TWO_THIRDS, 7.0 / 3.0, -1.0],
]);

/// The cardinal change-of-basis matrix `T(s)`: tangents `t1 = s (c2 - c0)`,
/// `t2 = s (c3 - c1)`. `T(1/2)` is [`T_CH`].
pub fn t_cardinal(s: Tension) -> Matrix4 {
    let s = s.0;
    Matrix4([
        [0.0, 1.0, 0.0, 0.0],
        [-s, 0.0, s, 0.0],
        [0.0, -s, 0.0, s],
        [0.0, 0.0, 1.0, 0.0],
    ])
}

/// `T(s)^-1`, in closed form: `c0 = p2 - t1 / s`, `c3 = p1 + t2 / s`.
pub fn t_cardinal_inv(s: Tension) -> Matrix4 {
    let r = 1.0 / s.0;
    Matrix4([
        [0.0, -r, 0.0, 1.0],
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [1.0, 0.0, r, 0.0],
    ])
}

/// The cardinal basis matrix `H . T(s)`, in closed form. `s = 1/2` gives [`CATMULL_ROM`].
pub fn cardinal_matrix(s: Tension) -> Matrix4 {
    let s = s.0;
    Matrix4([
        [-s, 2.0 - s, s - 2.0, s],
        [2.0 * s, s - 3.0, 3.0 - 2.0 * s, -s],
        [-s, 0.0, s, 0.0],
        [0.0, 1.0, 0.0, 0.0],
    ])
}

/// The inverse of [`cardinal_matrix`], in closed form.
pub fn cardinal_matrix_inv(s: Tension) -> Matrix4 {
    // One rounding per entry: (s - 1) is exact for the tensions that matter, and each
    // quotient is correctly rounded.
    let s = s.0;
    Matrix4([
        [1.0, 1.0, (s - 1.0) / s, 1.0],
        [0.0, 0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0, 1.0],
        [3.0 / s, 2.0 / s, 1.0 / s, 1.0],
    ])
}

/// The tangent scale `s` of a cardinal spline: the tangent at a control point is `s` times
/// the difference of its neighbours.
///
/// `s = 1/2` is Catmull-Rom. Some texts call `s` the tension; others use `tau = 1 - 2 s`, so
/// that `tau = 0` is Catmull-Rom and `tau = 1` gives zero tangents. `s` must be finite and
/// non-zero: at `s = 0` the basis is singular (the outer points have no influence).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tension(f64);

impl Tension {
    /// The tangent scale of Catmull-Rom splines, 1/2.
    pub const CATMULL_ROM: Tension = Tension(0.5);

    /// A tangent scale; fails for zero, NaN or infinite `s`.
    pub fn new(s: f64) -> Result<Tension> {
        if s.is_finite() && s != 0.0 {
            Ok(Tension(s))
        } else {
            Err(Error::BadParameter {
                name: "tension",
                value: s,
                expected: "a finite, non-zero tangent scale",
            })
        }
    }

    /// The tangent scale `s`.
    pub fn value(self) -> f64 {
        self.0
    }
}

/// A cubic basis given by the user as a matrix, with its inverse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CustomBasis {
    m: Matrix4,
    inv: Matrix4,
}

impl CustomBasis {
    /// A basis from its matrix (lecture convention, row-major); the inverse is computed once
    /// here by Gauss-Jordan elimination. Fails when an entry is not finite or the matrix is
    /// singular.
    pub fn new(m: Matrix4) -> Result<CustomBasis> {
        Self::check_finite(&m)?;
        let inv = m.inverse()?;
        Ok(CustomBasis { m, inv })
    }

    /// A basis from its matrix and an inverse known in closed form. Fails unless
    /// `m . inv` is the identity within `1e-12` per entry.
    pub fn with_inverse(m: Matrix4, inv: Matrix4) -> Result<CustomBasis> {
        Self::check_finite(&m)?;
        Self::check_finite(&inv)?;
        let err = (m * inv).max_abs_diff(&Matrix4::IDENTITY);
        if err.is_nan() || err > 1e-12 {
            return Err(Error::BadParameter {
                name: "inverse",
                value: err,
                expected: "m . inverse equal to the identity within 1e-12",
            });
        }
        Ok(CustomBasis { m, inv })
    }

    fn check_finite(m: &Matrix4) -> Result<()> {
        match m.0.iter().flatten().position(|x| !x.is_finite()) {
            Some(index) => Err(Error::NonFinite {
                what: "basis matrix entry",
                index,
            }),
            None => Ok(()),
        }
    }

    /// The matrix.
    pub fn matrix(&self) -> Matrix4 {
        self.m
    }

    /// The inverse matrix.
    pub fn inverse(&self) -> Matrix4 {
        self.inv
    }
}

/// A cubic basis: how the four geometry rows of a segment are read.
// The custom variant carries two matrices (256 bytes). A basis is named once per conversion,
// not stored per segment, so staying `Copy` is worth more than a small enum.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Basis {
    /// The power (Taylor) basis; geometry `(a3, a2, a1, a0)`, highest power first.
    Monomial,
    /// Hermite: `(p1, t1, t2, p2)`, end points and derivatives with respect to `t`.
    Hermite,
    /// Cubic Bezier: `(b0, b1, b2, b3)`.
    Bezier,
    /// Catmull-Rom: `(c0, c1, c2, c3)`, the segment from `c1` to `c2`.
    CatmullRom,
    /// Cardinal spline with tangent scale `s` (see [`Tension`]).
    Cardinal(Tension),
    /// Uniform cubic B-spline: `(d0, d1, d2, d3)`.
    BSpline,
    /// A matrix given by the user.
    Custom(CustomBasis),
}

impl Basis {
    /// A short lowercase name, as used in messages and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Basis::Monomial => "monomial",
            Basis::Hermite => "hermite",
            Basis::Bezier => "bezier",
            Basis::CatmullRom => "catmull-rom",
            Basis::Cardinal(_) => "cardinal",
            Basis::BSpline => "bspline",
            Basis::Custom(_) => "custom",
        }
    }

    /// The basis matrix `M`.
    pub fn matrix(&self) -> Matrix4 {
        match self {
            Basis::Monomial => Matrix4::IDENTITY,
            Basis::Hermite => HERMITE,
            Basis::Bezier => BEZIER,
            Basis::CatmullRom => CATMULL_ROM,
            Basis::Cardinal(s) => cardinal_matrix(*s),
            Basis::BSpline => BSPLINE,
            Basis::Custom(c) => c.m,
        }
    }

    /// `M^-1`, in closed form for every built-in basis.
    pub fn inverse_matrix(&self) -> Matrix4 {
        match self {
            Basis::Monomial => Matrix4::IDENTITY,
            Basis::Hermite => HERMITE_INV,
            Basis::Bezier => BEZIER_INV,
            Basis::CatmullRom => CATMULL_ROM_INV,
            Basis::Cardinal(s) => cardinal_matrix_inv(*s),
            Basis::BSpline => BSPLINE_INV,
            Basis::Custom(c) => c.inv,
        }
    }

    /// `T_X` with `M = H . T_X`: this basis's geometry to Hermite geometry.
    pub fn to_hermite(&self) -> Matrix4 {
        match self {
            Basis::Monomial => HERMITE_INV,
            Basis::Hermite => Matrix4::IDENTITY,
            Basis::Bezier => T_BH,
            Basis::CatmullRom => T_CH,
            Basis::Cardinal(s) => t_cardinal(*s),
            Basis::BSpline => T_SH,
            Basis::Custom(c) => HERMITE_INV * c.m,
        }
    }

    /// `T_X^-1`: Hermite geometry to this basis's geometry.
    pub fn from_hermite(&self) -> Matrix4 {
        match self {
            Basis::Monomial => HERMITE,
            Basis::Hermite => Matrix4::IDENTITY,
            Basis::Bezier => T_BH_INV,
            Basis::CatmullRom => T_CH_INV,
            Basis::Cardinal(s) => t_cardinal_inv(*s),
            Basis::BSpline => T_SH_INV,
            Basis::Custom(c) => c.inv * HERMITE,
        }
    }

    /// The four basis functions at `t`: `(t^3 t^2 t 1) . M`.
    pub fn weights(&self, t: f64) -> [f64; 4] {
        self.matrix().row_times([t * t * t, t * t, t, 1.0])
    }

    /// The derivatives of the four basis functions at `t`: `(3t^2 2t 1 0) . M`.
    pub fn derivative_weights(&self, t: f64) -> [f64; 4] {
        self.matrix().row_times([3.0 * t * t, 2.0 * t, 1.0, 0.0])
    }

    /// The point `P(t)` of a segment with geometry `g` in this basis.
    pub fn eval<V: Vector>(&self, g: &[V; 4], t: f64) -> V {
        let w = self.weights(t);
        g[0] * w[0] + g[1] * w[1] + g[2] * w[2] + g[3] * w[3]
    }

    /// The derivative `P'(t)` of a segment with geometry `g` in this basis.
    pub fn eval_derivative<V: Vector>(&self, g: &[V; 4], t: f64) -> V {
        let w = self.derivative_weights(t);
        g[0] * w[0] + g[1] * w[1] + g[2] * w[2] + g[3] * w[3]
    }
}

/// A change of basis for cubic segments: the matrix `M_to^-1 . M_from`, built once and then
/// applied to any number of segments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conversion {
    m: Matrix4,
}

impl Conversion {
    /// The conversion from basis `from` to basis `to`, composed as `T_to^-1 . T_from`
    /// (equal to `M_to^-1 . M_from`, but exact where both are sparse).
    pub fn new(from: &Basis, to: &Basis) -> Conversion {
        let m = match (from, to) {
            (a, b) if a == b => Matrix4::IDENTITY,
            (Basis::Monomial, b) => b.inverse_matrix(),
            (a, Basis::Monomial) => a.matrix(),
            (a, b) => b.from_hermite() * a.to_hermite(),
        };
        Conversion { m }
    }

    /// The 4x4 matrix that maps source geometry to target geometry.
    pub fn matrix(&self) -> &Matrix4 {
        &self.m
    }

    /// Converts one segment's geometry.
    #[inline(always)]
    pub fn apply<V: Vector>(&self, g: &[V; 4]) -> [V; 4] {
        self.m.apply(g)
    }

    /// Converts every segment of `src` into the same place of `dst`. Allocates nothing.
    /// Fails if the slices differ in length.
    pub fn apply_slice<V: Vector>(&self, src: &[[V; 4]], dst: &mut [[V; 4]]) -> Result<()> {
        if src.len() != dst.len() {
            return Err(Error::LengthMismatch {
                what: "destination segments",
                expected: src.len(),
                found: dst.len(),
            });
        }
        let m = self.m;
        for (d, s) in dst.iter_mut().zip(src) {
            *d = m.apply(s);
        }
        Ok(())
    }

    /// Converts every segment in place. Allocates nothing, and touches each cache line once.
    pub fn apply_in_place<V: Vector>(&self, segments: &mut [[V; 4]]) {
        let m = self.m;
        for g in segments {
            *g = m.apply(g);
        }
    }
}

/// Converts one segment's geometry from basis `from` to basis `to`.
pub fn convert<V: Vector>(g: &[V; 4], from: &Basis, to: &Basis) -> [V; 4] {
    Conversion::new(from, to).apply(g)
}

/// Basis matrices of any degree in OBJ layout (`(n + 1)^2` entries, row `i` = control point,
/// column `j` = power `t^j` ascending, column index fastest), as `cstype bmatrix` gives them.
///
/// The monomial coefficients of one segment from its control points:
/// `a_j = sum_i M[i][j] p_i`.
pub fn matrix_to_monomial<V: Vector>(points: &[V], matrix: &[f64]) -> Vec<V> {
    let n = points.len();
    (0..n)
        .map(|j| (0..n).fold(V::ZERO, |acc, i| acc + points[i] * matrix[i * n + j]))
        .collect()
}

/// The control points of one segment from its monomial coefficients, for a basis matrix in
/// OBJ layout (see [`matrix_to_monomial`]): solves `M^T p = a` by Gaussian elimination with
/// partial pivoting. `None` when the matrix is singular or the sizes disagree.
pub fn monomial_to_matrix<V: Vector>(coeffs: &[V], matrix: &[f64]) -> Option<Vec<V>> {
    let n = coeffs.len();
    if matrix.len() != n * n {
        return None;
    }
    let mt: Vec<f64> = (0..n)
        .flat_map(|j| (0..n).map(move |i| (i, j)))
        .map(|(i, j)| matrix[i * n + j])
        .collect();
    let mut p = coeffs.to_vec();
    crate::linalg::dense(&mt, n, &mut p).then_some(p)
}

/// Joins the control polygons of segments that share control points, as cardinal
/// (Catmull-Rom, `step` 1) and basis-matrix curves (`step` below the polygon size) do:
/// segment `s` uses points `s * step ..` of the result. A point that two segments share
/// must agree within `tolerance`; otherwise the error names the segment (the joint) and the
/// distance. Returns the joined points.
pub fn join_overlapping<V: Vector>(
    segments: &[Vec<V>],
    step: usize,
    tolerance: f64,
    target: &'static str,
) -> Result<Vec<V>> {
    let mut out: Vec<V> = Vec::new();
    for (s, g) in segments.iter().enumerate() {
        let base = s * step;
        for (i, q) in g.iter().enumerate() {
            let at = base + i;
            if at < out.len() {
                let deviation = out[at].distance(*q);
                if !(deviation <= tolerance) {
                    return Err(Error::NotRepresentable {
                        target,
                        joint: s,
                        deviation,
                    });
                }
            } else {
                out.push(*q);
            }
        }
    }
    Ok(out)
}
