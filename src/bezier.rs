//! Layer 3: Bezier curves of any degree, rational Bezier curves, and a fixed-size cubic for
//! the hot paths.
//!
//! Every algorithm here works for 2D and 3D points alike (see [`Vector`]). The kernels are
//! the classical ones, with their costs for a curve of degree `n`:
//!
//! - evaluation, subdivision, extrapolation: de Casteljau, `O(n^2)`, numerically stable at
//!   any degree (only convex combinations for `t` in [0, 1]);
//! - subsegments: blossoming, `O(n^3)`, exact end points for any `t0`, `t1`;
//! - Bernstein to monomial and back: forward differences and binomial ratios by recurrence,
//!   `O(n^2)`, no factorials. The change of basis itself is ill-conditioned (its condition
//!   number grows about like `3^n`), so at high degree the monomial form carries less
//!   information than the control points: convert only when you need the power form.
//!
//! Constructors reject empty control polygons and non-finite coordinates. Operations never
//! panic: a non-finite parameter, or an extrapolation so far that it overflows, gives
//! non-finite coordinates, which the caller can test with [`Vector::is_finite_vec`].

use crate::basis::{Basis, Conversion};
use crate::dd::Dd;
use crate::error::{Error, Result, check_points, finite_param};
use crate::vector::{CacheAligned, Homogeneous, Vector};

/// Points up to this count are evaluated in a stack buffer, without allocation.
const STACK_POINTS: usize = 16;

/// Evaluates the Bezier curve with control points `points` at `t` by de Casteljau's
/// algorithm, overwriting `points` with the last column of the triangle. Returns `None`
/// when `points` is empty.
///
/// For `t` outside [0, 1] this extrapolates the same polynomial.
#[inline]
pub fn de_casteljau<V: Vector>(points: &mut [V], t: f64) -> Option<V> {
    let n = points.len();
    for k in 1..n {
        for i in 0..n - k {
            points[i] = points[i].lerp_to(points[i + 1], t);
        }
    }
    points.first().copied()
}

/// Evaluates the blossom (polar form) of the curve: de Casteljau with parameter `us[k]` at
/// level `k`. With every `us[k] = t` it is the point `P(t)`. Needs `us.len() == degree`;
/// returns `None` otherwise or when `points` is empty.
pub fn blossom<V: Vector>(points: &[V], us: &[f64]) -> Option<V> {
    let n = points.len();
    if n == 0 || us.len() + 1 != n {
        return None;
    }
    let eval = |buf: &mut [V]| {
        for (k, &u) in us.iter().enumerate() {
            for i in 0..n - 1 - k {
                buf[i] = buf[i].lerp_to(buf[i + 1], u);
            }
        }
        buf[0]
    };
    if n <= STACK_POINTS {
        let mut buf = CacheAligned([V::ZERO; STACK_POINTS]);
        buf.0[..n].copy_from_slice(points);
        Some(eval(&mut buf.0[..n]))
    } else {
        Some(eval(&mut points.to_vec()))
    }
}

/// The binomial coefficients `C(n, 0..=n)` as f64, by the recurrence
/// `C(n, k+1) = C(n, k) (n - k) / (k + 1)`, no factorials. The recurrence runs in exact
/// 128-bit integers while they hold the values (up to about `n = 125`), so every coefficient
/// there is the correctly rounded f64 (exact up to `n = 56`, where all are below 2^53);
/// beyond, in f64, finite up to `n = 1029`.
pub fn binomials(n: usize) -> Vec<f64> {
    let mut c = Vec::with_capacity(n + 1);
    let mut exact: Option<u128> = Some(1);
    let mut approx = 1.0_f64;
    for k in 0..=n {
        c.push(exact.map_or(approx, |v| v as f64));
        let (num, den) = ((n - k) as u128, (k + 1) as u128);
        approx = match exact {
            Some(v) => v as f64 * num as f64 / den as f64,
            None => approx * num as f64 / den as f64,
        };
        // C(n, k) (n - k) is divisible by k + 1.
        exact = exact.and_then(|v| v.checked_mul(num)).map(|v| v / den);
    }
    c
}

/// The Bernstein polynomial `B_i^n(t) = C(n, i) t^i (1-t)^(n-i)`, computed by de Casteljau's
/// recurrence `B_i^n = (1-t) B_i^(n-1) + t B_(i-1)^(n-1)` (no binomial, no power). Zero for
/// `i > n`.
pub fn bernstein(n: usize, i: usize, t: f64) -> f64 {
    if i > n {
        return 0.0;
    }
    // Row k of the triangle, restricted to the entries that reach B_i^n.
    let mut row = vec![0.0; i + 1];
    row[0] = 1.0;
    let mt = 1.0 - t;
    for k in 1..=n {
        for j in (0..=i.min(k)).rev() {
            let left = if j > 0 { row[j - 1] } else { 0.0 };
            row[j] = mt * row[j] + t * left;
        }
    }
    row[i]
}

/// A Bezier curve of any degree: `n + 1` control points for degree `n`, at least one.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Bezier<V> {
    points: Vec<V>,
}

impl<V: Vector> Bezier<V> {
    /// A curve from its control points. Fails when `points` is empty or a coordinate is not
    /// finite.
    pub fn new(points: Vec<V>) -> Result<Self> {
        check_points("Bezier control point", &points, 1)?;
        Ok(Bezier { points })
    }

    /// A curve from a slice of control points (copied); see [`Bezier::new`].
    pub fn from_slice(points: &[V]) -> Result<Self> {
        Self::new(points.to_vec())
    }

    /// The control points.
    pub fn points(&self) -> &[V] {
        &self.points
    }

    /// The control points, for editing inside the crate (callers keep them finite).
    pub(crate) fn points_mut(&mut self) -> &mut [V] {
        &mut self.points
    }

    /// The control points, by value.
    pub fn into_points(self) -> Vec<V> {
        self.points
    }

    /// The degree, one less than the number of control points.
    pub fn degree(&self) -> usize {
        self.points.len() - 1
    }

    /// The first control point, `P(0)`.
    pub fn start(&self) -> V {
        self.points[0]
    }

    /// The last control point, `P(1)`.
    pub fn end(&self) -> V {
        self.points[self.points.len() - 1]
    }

    /// The point `P(t)`, by de Casteljau's algorithm; extrapolates for `t` outside [0, 1].
    /// Allocates nothing up to degree 15.
    pub fn eval(&self, t: f64) -> V {
        let n = self.points.len();
        if n <= STACK_POINTS {
            let mut buf = CacheAligned([V::ZERO; STACK_POINTS]);
            buf.0[..n].copy_from_slice(&self.points);
            de_casteljau(&mut buf.0[..n], t).unwrap_or(V::ZERO)
        } else {
            de_casteljau(&mut self.points.clone(), t).unwrap_or(V::ZERO)
        }
    }

    /// The whole de Casteljau triangle at `t`: row `k` holds the `n + 1 - k` points
    /// `b_i^k(t)`. Row 0 is the control polygon; the last row is the single point `P(t)`.
    pub fn de_casteljau_triangle(&self, t: f64) -> Vec<Vec<V>> {
        let mut rows = Vec::with_capacity(self.points.len());
        rows.push(self.points.clone());
        for k in 1..self.points.len() {
            let prev = &rows[k - 1];
            let row: Vec<V> = prev.windows(2).map(|w| w[0].lerp_to(w[1], t)).collect();
            rows.push(row);
        }
        rows
    }

    /// Splits at `t` into the curves over [0, t] and [t, 1], read off the two boundaries of
    /// the de Casteljau triangle: `left(u) = P(t u)`, `right(u) = P(t + (1 - t) u)`.
    ///
    /// For `t` outside [0, 1] the same construction extrapolates: `subdivide(2.0).0` is the
    /// curve over [0, 2].
    pub fn subdivide(&self, t: f64) -> (Self, Self) {
        let n = self.points.len();
        let mut work = self.points.clone();
        let mut left = Vec::with_capacity(n);
        let mut right = vec![V::ZERO; n];
        left.push(work[0]);
        right[n - 1] = work[n - 1];
        for k in 1..n {
            for i in 0..n - k {
                work[i] = work[i].lerp_to(work[i + 1], t);
            }
            left.push(work[0]);
            right[n - 1 - k] = work[n - 1 - k];
        }
        (Bezier { points: left }, Bezier { points: right })
    }

    /// Splits at several parameters, which must be finite and strictly increasing; returns
    /// `ts.len() + 1` pieces covering `[0, ts[0]]`, `[ts[0], ts[1]]`, ..., `[ts[last], 1]`.
    /// Parameters outside (0, 1) are allowed (the outer pieces then extrapolate).
    pub fn split_at(&self, ts: &[f64]) -> Result<Vec<Self>> {
        for (i, &t) in ts.iter().enumerate() {
            finite_param("split parameter", t)?;
            if i > 0 && t <= ts[i - 1] {
                return Err(Error::BadParameter {
                    name: "split parameter",
                    value: t,
                    expected: "parameters in strictly increasing order",
                });
            }
        }
        let mut pieces = Vec::with_capacity(ts.len() + 1);
        let mut prev = 0.0;
        for &t in ts {
            pieces.push(self.subsegment(prev, t));
            prev = t;
        }
        pieces.push(self.subsegment(prev, 1.0));
        Ok(pieces)
    }

    /// The same polynomial reparameterized over [t0, t1]: `Q(u) = P(t0 + (t1 - t0) u)`.
    ///
    /// Computed by blossoming, so `Q(0) = P(t0)` and `Q(1) = P(t1)` are de Casteljau's own
    /// values. `t0 > t1` gives the reversed piece; values outside [0, 1] extrapolate.
    #[must_use]
    pub fn subsegment(&self, t0: f64, t1: f64) -> Self {
        let n = self.degree();
        let mut us = vec![t0; n];
        let points = (0..=n)
            .map(|i| {
                if i > 0 {
                    us[n - i] = t1;
                }
                blossom(&self.points, &us).unwrap_or(V::ZERO)
            })
            .collect();
        Bezier { points }
    }

    /// Backwards subdivision: the curve whose [`subdivide`](Self::subdivide) at `t` has
    /// `left` as its left part. Rebuilds the de Casteljau triangle from its left edge, which
    /// is de Casteljau on `left` at `1 / t`. Fails for `t = 0` or non-finite `t`, or a bad
    /// polygon.
    pub fn from_left(left: &[V], t: f64) -> Result<Self> {
        check_points("left control point", left, 1)?;
        if !(t.is_finite() && t != 0.0) {
            return Err(Error::BadParameter {
                name: "t",
                value: t,
                expected: "a finite, non-zero split parameter",
            });
        }
        let curve = Bezier {
            points: left.to_vec(),
        };
        Ok(curve.subdivide(1.0 / t).0)
    }

    /// Backwards subdivision from the right part: the curve whose
    /// [`subdivide`](Self::subdivide) at `t` has `right` as its right part. Fails for
    /// `t = 1` or non-finite `t`, or a bad polygon.
    pub fn from_right(right: &[V], t: f64) -> Result<Self> {
        check_points("right control point", right, 1)?;
        if !(t.is_finite() && t != 1.0) {
            return Err(Error::BadParameter {
                name: "t",
                value: t,
                expected: "a finite split parameter other than 1",
            });
        }
        let curve = Bezier {
            points: right.to_vec(),
        };
        Ok(curve.subdivide(-t / (1.0 - t)).1)
    }

    /// The hodograph: the derivative curve `P'(t)`, of degree `n - 1`, with control vectors
    /// `n (b_(i+1) - b_i)`. A degree-0 curve has the zero curve (degree 0) as derivative.
    #[must_use]
    pub fn derivative(&self) -> Self {
        let n = self.degree();
        if n == 0 {
            return Bezier {
                points: vec![V::ZERO],
            };
        }
        let points = self
            .points
            .windows(2)
            .map(|w| (w[1] - w[0]) * n as f64)
            .collect();
        Bezier { points }
    }

    /// The derivative `P'(t)`.
    pub fn eval_derivative(&self, t: f64) -> V {
        self.derivative().eval(t)
    }

    /// The same curve at degree `n + 1` (exact up to rounding: every new point is a convex
    /// combination `i/(n+1) b_(i-1) + (1 - i/(n+1)) b_i`).
    #[must_use]
    pub fn elevate(&self) -> Self {
        let n1 = self.points.len(); // n + 1
        let mut points = Vec::with_capacity(n1 + 1);
        points.push(self.points[0]);
        for i in 1..n1 {
            let a = i as f64 / n1 as f64;
            points.push(self.points[i - 1] * a + self.points[i] * (1.0 - a));
        }
        points.push(self.points[n1 - 1]);
        Bezier { points }
    }

    /// The same curve elevated to `degree` (returned unchanged if already at or above it).
    #[must_use]
    pub fn elevate_to(&self, degree: usize) -> Self {
        let mut c = self.clone();
        while c.degree() < degree {
            c = c.elevate();
        }
        c
    }

    /// Degree reduction by one, least squares on the control points: the curve `Q` of
    /// degree `n - 1` whose elevation `E Q` is nearest to this control polygon (the normal
    /// equations `E^T E Q = E^T P` are tridiagonal). Returns `Q` and the largest distance
    /// between `E Q` and `P`, control point by control point, which bounds the distance
    /// between the two curves at every `t` in [0, 1] (convex hull property of the
    /// difference). Zero, up to rounding, when the curve was elevated from degree `n - 1`.
    ///
    /// Fails for a degree-0 curve.
    pub fn reduce(&self) -> Result<(Self, f64)> {
        let n = self.degree();
        if n == 0 {
            return Err(Error::TooFewPoints {
                what: "degree reduction",
                found: 1,
                needed: 2,
            });
        }
        let nf = n as f64;
        // E[i][i-1] = i/n, E[i][i] = 1 - i/n, for i in 0..=n, columns 0..n.
        let lo = |i: usize| i as f64 / nf; // E[i][i-1]
        let di = |i: usize| 1.0 - i as f64 / nf; // E[i][i]
        let m = n; // unknowns Q_0..Q_(n-1)
        let mut diag = vec![0.0; m];
        let mut upper = vec![0.0; m];
        let mut rhs = vec![V::ZERO; m];
        for j in 0..m {
            diag[j] = di(j) * di(j) + lo(j + 1) * lo(j + 1);
            if j + 1 < m {
                upper[j] = lo(j + 1) * di(j + 1);
            }
            rhs[j] = self.points[j] * di(j) + self.points[j + 1] * lo(j + 1);
        }
        // Thomas algorithm (the matrix is symmetric positive definite, so no pivoting).
        for j in 1..m {
            let f = upper[j - 1] / diag[j - 1];
            diag[j] -= f * upper[j - 1];
            let r = rhs[j - 1];
            rhs[j] -= r * f;
        }
        let mut q = vec![V::ZERO; m];
        q[m - 1] = rhs[m - 1] / diag[m - 1];
        for j in (0..m - 1).rev() {
            q[j] = (rhs[j] - q[j + 1] * upper[j]) / diag[j];
        }
        let reduced = Bezier { points: q };
        let elevated = reduced.elevate();
        let err = elevated
            .points
            .iter()
            .zip(&self.points)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0, f64::max);
        Ok((reduced, err))
    }

    /// The monomial (power) coefficients `a_0, ..., a_n` with `P(t) = sum a_j t^j`, lowest
    /// power first: `a_j = C(n, j) Delta^j b_0`, by forward differences.
    ///
    /// The differences are taken in double-double arithmetic, so each coefficient is the
    /// f64 nearest to its exact value (to within a few units in the last place); the error
    /// left is the one the f64 monomial form itself imposes, which grows like `3^n eps`
    /// relative to the control points (about 1e-10 at degree 15, 1e-3 at degree 30).
    pub fn to_monomial(&self) -> Vec<V> {
        let n = self.degree();
        let c = binomials(n);
        per_axis(&self.points, |col| {
            let mut e: Vec<Dd> = col.iter().map(|x| Dd::from(*x)).collect();
            for j in 1..=n {
                for i in (j..=n).rev() {
                    e[i] = e[i].sub(e[i - 1]);
                }
            }
            e.iter()
                .zip(&c)
                .map(|(d, cj)| d.mul_f64(*cj).to_f64())
                .collect()
        })
    }

    /// The curve with monomial coefficients `a_0, ..., a_n` (lowest power first): the
    /// inverse of [`to_monomial`](Self::to_monomial), undoing the scaling and the forward
    /// differences step by step in double-double arithmetic, so that each control point is
    /// within a few units in the last place of the exact image of the given coefficients.
    /// Fails on an empty or non-finite list.
    pub fn from_monomial(coeffs: &[V]) -> Result<Self> {
        check_points("monomial coefficient", coeffs, 1)?;
        let n = coeffs.len() - 1;
        let c = binomials(n);
        let points = per_axis(coeffs, |col| {
            let mut e: Vec<Dd> = col
                .iter()
                .zip(&c)
                .map(|(a, cj)| Dd::from(*a).div_f64(*cj))
                .collect();
            for j in (1..=n).rev() {
                for i in j..=n {
                    e[i] = e[i].add(e[i - 1]);
                }
            }
            e.iter().map(|d| d.to_f64()).collect()
        });
        Ok(Bezier { points })
    }

    /// The same curve traversed backwards: `Q(t) = P(1 - t)`.
    #[must_use]
    pub fn reversed(&self) -> Self {
        let mut points = self.points.clone();
        points.reverse();
        Bezier { points }
    }

    /// An axis-aligned box `(min, max)` containing the curve on [0, 1].
    ///
    /// Exact (the tight box) for degree <= 3, from the roots of the derivative in each
    /// coordinate. For higher degrees it is the box of the control polygon, which contains
    /// the curve (convex hull property) but may be larger.
    pub fn bounds(&self) -> (V, V) {
        if self.degree() <= 3 {
            let mut lo = self.start().min_by_coord(self.end());
            let mut hi = self.start().max_by_coord(self.end());
            let d = self.derivative();
            for axis in 0..V::DIM {
                for t in derivative_roots(&d.points, axis).into_iter().flatten() {
                    let p = self.eval(t);
                    lo = lo.min_by_coord(p);
                    hi = hi.max_by_coord(p);
                }
            }
            (lo, hi)
        } else {
            control_box(&self.points)
        }
    }

    /// The curve with every control point mapped by `f` (an affine map keeps the curve's
    /// image exact, Bezier curves being affine invariant). Non-finite results are the
    /// caller's to check.
    #[must_use]
    pub fn map_points(&self, f: impl FnMut(&V) -> V) -> Self {
        Bezier {
            points: self.points.iter().map(f).collect(),
        }
    }

    /// The four geometry rows of this curve in another cubic basis. Curves of degree below 3
    /// are elevated first; fails above degree 3.
    pub fn to_basis(&self, basis: &Basis) -> Result<[V; 4]> {
        Ok(CubicBez::try_from(&self.elevate_to(3))?.to_basis(basis))
    }
}

/// Applies a scalar kernel to each coordinate column of a list of points and reassembles
/// the points from the columns it returns (each as long as the input).
fn per_axis<V: Vector>(points: &[V], mut kernel: impl FnMut(&[f64]) -> Vec<f64>) -> Vec<V> {
    let cols: Vec<Vec<f64>> = (0..V::DIM)
        .map(|axis| {
            let col: Vec<f64> = points.iter().map(|p| p.coord(axis)).collect();
            kernel(&col)
        })
        .collect();
    (0..points.len())
        .map(|i| V::from_fn(|axis| cols[axis][i]))
        .collect()
}

/// The box of a non-empty control polygon.
fn control_box<V: Vector>(points: &[V]) -> (V, V) {
    points
        .iter()
        .skip(1)
        .fold((points[0], points[0]), |(lo, hi), p| {
            (lo.min_by_coord(*p), hi.max_by_coord(*p))
        })
}

/// Roots in (0, 1) of one coordinate of a derivative curve of degree <= 2 (Bernstein
/// coefficients `d`).
fn derivative_roots<V: Vector>(d: &[V], axis: usize) -> [Option<f64>; 2] {
    let inside = |t: f64| (t > 0.0 && t < 1.0).then_some(t);
    match d.len() {
        2 => {
            let (a, b) = (d[0].coord(axis), d[1].coord(axis));
            if a == b {
                [None, None]
            } else {
                [inside(a / (a - b)), None]
            }
        }
        3 => {
            let (d0, d1, d2) = (d[0].coord(axis), d[1].coord(axis), d[2].coord(axis));
            // d(t) = A t^2 + B t + C
            let a = d0 - 2.0 * d1 + d2;
            let b = 2.0 * (d1 - d0);
            let c = d0;
            let scale = d0.abs().max(d1.abs()).max(d2.abs());
            if a.abs() <= 1e-12 * scale {
                if b == 0.0 {
                    [None, None]
                } else {
                    [inside(-c / b), None]
                }
            } else {
                let disc = b * b - 4.0 * a * c;
                if disc < 0.0 {
                    [None, None]
                } else {
                    // The stable form: no cancellation between -b and the root.
                    let q = -0.5 * (b + b.signum() * disc.sqrt());
                    let r1 = q / a;
                    let r2 = if q != 0.0 { c / q } else { r1 };
                    [inside(r1), inside(r2)]
                }
            }
        }
        _ => [None, None],
    }
}

/// A cubic Bezier segment with its four control points inline: the type of the hot paths
/// (no allocation anywhere).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CubicBez<V> {
    /// The control points `b0, b1, b2, b3`.
    pub points: [V; 4],
}

impl<V: Vector> CubicBez<V> {
    /// A cubic from its control points, unchecked: the caller vouches that the points are
    /// finite (operations on non-finite points give non-finite results, never a panic).
    #[inline]
    pub const fn new(p0: V, p1: V, p2: V, p3: V) -> Self {
        CubicBez {
            points: [p0, p1, p2, p3],
        }
    }

    /// A cubic from its control points, rejecting non-finite coordinates.
    pub fn checked(points: [V; 4]) -> Result<Self> {
        check_points("cubic control point", &points, 4)?;
        Ok(CubicBez { points })
    }

    /// A cubic from the geometry of a segment in any cubic basis.
    pub fn from_basis(g: &[V; 4], basis: &Basis) -> Self {
        CubicBez {
            points: Conversion::new(basis, &Basis::Bezier).apply(g),
        }
    }

    /// The geometry of this segment in another cubic basis.
    pub fn to_basis(&self, basis: &Basis) -> [V; 4] {
        Conversion::new(&Basis::Bezier, basis).apply(&self.points)
    }

    /// The point `P(t)`, by de Casteljau (extrapolates outside [0, 1]).
    #[inline]
    pub fn eval(&self, t: f64) -> V {
        let [p0, p1, p2, p3] = self.points;
        let a = p0.lerp_to(p1, t);
        let b = p1.lerp_to(p2, t);
        let c = p2.lerp_to(p3, t);
        let d = a.lerp_to(b, t);
        let e = b.lerp_to(c, t);
        d.lerp_to(e, t)
    }

    /// The derivative `P'(t)`.
    #[inline]
    pub fn eval_derivative(&self, t: f64) -> V {
        let [p0, p1, p2, p3] = self.points;
        let (d0, d1, d2) = ((p1 - p0) * 3.0, (p2 - p1) * 3.0, (p3 - p2) * 3.0);
        let a = d0.lerp_to(d1, t);
        let b = d1.lerp_to(d2, t);
        a.lerp_to(b, t)
    }

    /// The second derivative `P''(t)`.
    #[inline]
    pub fn eval_second_derivative(&self, t: f64) -> V {
        let [p0, p1, p2, p3] = self.points;
        let (a, b) = (p2 - p1 * 2.0 + p0, p3 - p2 * 2.0 + p1);
        a.lerp_to(b, t) * 6.0
    }

    /// Splits at `t` into the pieces over [0, t] and [t, 1]. For halves,
    /// [`bisect`](Self::bisect) is faster and rounds once per point.
    #[inline]
    pub fn subdivide(&self, t: f64) -> (Self, Self) {
        let [p0, p1, p2, p3] = self.points;
        let a = p0.lerp_to(p1, t);
        let b = p1.lerp_to(p2, t);
        let c = p2.lerp_to(p3, t);
        let d = a.lerp_to(b, t);
        let e = b.lerp_to(c, t);
        let m = d.lerp_to(e, t);
        (CubicBez::new(p0, a, d, m), CubicBez::new(m, e, c, p3))
    }

    /// Splits at `t = 1/2` into the halves over [0, 1/2] and [1/2, 1]. The same curves as
    /// `subdivide(0.5)` up to rounding, by midpoints `(a + b) * 0.5`: one rounding per point
    /// where the general step `a + (b - a) t` takes two, and one operation fewer.
    ///
    /// A method of its own rather than a test for `t == 0.5` inside
    /// [`subdivide`](Self::subdivide): that branch cost the general split 13 % (2.35
    /// against 2.07 ns per call, `python3 benches/ab.py` on `cubic split at t`, 6 rounds).
    #[inline]
    pub fn bisect(&self) -> (Self, Self) {
        let [p0, p1, p2, p3] = self.points;
        let mid = |a: V, b: V| (a + b) * 0.5;
        let (a, b, c) = (mid(p0, p1), mid(p1, p2), mid(p2, p3));
        let (d, e) = (mid(a, b), mid(b, c));
        let m = mid(d, e);
        (CubicBez::new(p0, a, d, m), CubicBez::new(m, e, c, p3))
    }

    /// The blossom `P(u1, u2, u3)`.
    #[inline]
    pub fn blossom(&self, u1: f64, u2: f64, u3: f64) -> V {
        let [p0, p1, p2, p3] = self.points;
        let a = p0.lerp_to(p1, u1);
        let b = p1.lerp_to(p2, u1);
        let c = p2.lerp_to(p3, u1);
        let d = a.lerp_to(b, u2);
        let e = b.lerp_to(c, u2);
        d.lerp_to(e, u3)
    }

    /// The piece over [t0, t1], reparameterized to [0, 1], by blossoming.
    #[inline]
    #[must_use]
    pub fn subsegment(&self, t0: f64, t1: f64) -> Self {
        CubicBez::new(
            self.blossom(t0, t0, t0),
            self.blossom(t0, t0, t1),
            self.blossom(t0, t1, t1),
            self.blossom(t1, t1, t1),
        )
    }

    /// The tight axis-aligned box `(min, max)` of the curve on [0, 1].
    pub fn bounds(&self) -> (V, V) {
        let [p0, p1, p2, p3] = self.points;
        let d = [(p1 - p0) * 3.0, (p2 - p1) * 3.0, (p3 - p2) * 3.0];
        let mut lo = p0.min_by_coord(p3);
        let mut hi = p0.max_by_coord(p3);
        for axis in 0..V::DIM {
            for t in derivative_roots(&d, axis).into_iter().flatten() {
                let p = self.eval(t);
                lo = lo.min_by_coord(p);
                hi = hi.max_by_coord(p);
            }
        }
        (lo, hi)
    }

    /// The same curve traversed backwards.
    #[must_use]
    pub fn reversed(&self) -> Self {
        let [p0, p1, p2, p3] = self.points;
        CubicBez::new(p3, p2, p1, p0)
    }
}

impl<V: Vector> From<CubicBez<V>> for Bezier<V> {
    fn from(c: CubicBez<V>) -> Self {
        Bezier {
            points: c.points.to_vec(),
        }
    }
}

impl<V: Vector> TryFrom<&Bezier<V>> for CubicBez<V> {
    type Error = Error;
    /// Fails unless the curve has degree 3.
    fn try_from(b: &Bezier<V>) -> Result<Self> {
        match b.points() {
            &[p0, p1, p2, p3] => Ok(CubicBez::new(p0, p1, p2, p3)),
            other => Err(Error::LengthMismatch {
                what: "cubic control points",
                expected: 4,
                found: other.len(),
            }),
        }
    }
}

/// A rational Bezier curve: control points with positive weights, evaluated in homogeneous
/// coordinates `(w p, w)` and projected. Exact for conics (circles, ellipses) at degree 2.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(bound(serialize = "V::H: serde::Serialize")))]
pub struct RationalBezier<V: Homogeneous> {
    homogeneous: Bezier<V::H>,
}

impl<V: Homogeneous> RationalBezier<V> {
    /// A curve from control points and weights of the same length. Fails when the list is
    /// empty, the lengths differ, a value is not finite, a weight is not positive, or a
    /// point times its weight is not finite.
    pub fn new(points: &[V], weights: &[f64]) -> Result<Self> {
        check_points("rational control point", points, 1)?;
        if points.len() != weights.len() {
            return Err(Error::LengthMismatch {
                what: "weights",
                expected: points.len(),
                found: weights.len(),
            });
        }
        if let Some(index) = weights.iter().position(|w| !w.is_finite()) {
            return Err(Error::NonFinite {
                what: "weight",
                index,
            });
        }
        if let Some(index) = weights.iter().position(|w| *w <= 0.0) {
            return Err(Error::NonPositiveWeight {
                index,
                weight: weights[index],
            });
        }
        let h: Vec<V::H> = points
            .iter()
            .zip(weights)
            .map(|(p, w)| p.homogenize(*w))
            .collect();
        // A point near f64::MAX times a weight above one overflows.
        check_points("weighted control point (point times weight)", &h, 1)?;
        Ok(RationalBezier {
            homogeneous: Bezier { points: h },
        })
    }

    /// A curve from homogeneous control points `(w p, w)`. Fails when a value is not finite
    /// or a weight is not positive.
    pub fn from_homogeneous(h: Bezier<V::H>) -> Result<Self> {
        check_points("homogeneous control point", &h.points, 1)?;
        if let Some(index) = h.points.iter().position(|p| V::weight_of(*p) <= 0.0) {
            return Err(Error::NonPositiveWeight {
                index,
                weight: V::weight_of(h.points[index]),
            });
        }
        Ok(RationalBezier { homogeneous: h })
    }

    /// The degree.
    pub fn degree(&self) -> usize {
        self.homogeneous.degree()
    }

    /// The control points (projected from the homogeneous ones).
    pub fn points(&self) -> Vec<V> {
        self.homogeneous
            .points
            .iter()
            .map(|h| V::project(*h))
            .collect()
    }

    /// The weights.
    pub fn weights(&self) -> Vec<f64> {
        self.homogeneous
            .points
            .iter()
            .map(|h| V::weight_of(*h))
            .collect()
    }

    /// The homogeneous (polynomial) curve `(w(t) P(t), w(t))`.
    pub fn homogeneous(&self) -> &Bezier<V::H> {
        &self.homogeneous
    }

    /// The point `P(t)`. For `t` in [0, 1] the weight is positive; far outside it may reach
    /// zero, and the point is then not finite.
    pub fn eval(&self, t: f64) -> V {
        V::project(self.homogeneous.eval(t))
    }

    /// The derivative `P'(t) = (A'(t) - P(t) w'(t)) / w(t)`, with `A = w P`.
    pub fn eval_derivative(&self, t: f64) -> V {
        let h = self.homogeneous.eval(t);
        let dh = self.homogeneous.eval_derivative(t);
        let w = V::weight_of(h);
        (V::weighted_part(dh) - V::project(h) * V::weight_of(dh)) / w
    }

    /// The second derivative `P'' = (A'' - 2 w' P' - w'' P) / w`, with `A = w P`.
    pub fn eval_second_derivative(&self, t: f64) -> V {
        let h = self.homogeneous.eval(t);
        let d1 = self.homogeneous.derivative();
        let dh = d1.eval(t);
        let ddh = if d1.degree() >= 1 {
            d1.eval_derivative(t)
        } else {
            V::H::ZERO
        };
        let w = V::weight_of(h);
        let p = V::project(h);
        let p1 = (V::weighted_part(dh) - p * V::weight_of(dh)) / w;
        (V::weighted_part(ddh) - p1 * (2.0 * V::weight_of(dh)) - p * V::weight_of(ddh)) / w
    }

    /// Splits at `t`; both pieces keep positive weights for `t` in [0, 1].
    pub fn subdivide(&self, t: f64) -> (Self, Self) {
        let (a, b) = self.homogeneous.subdivide(t);
        (
            RationalBezier { homogeneous: a },
            RationalBezier { homogeneous: b },
        )
    }

    /// The piece over `[t0, t1]` reparameterized to [0, 1] (blossoming the homogeneous
    /// curve), with `t0` and `t1` clamped to [0, 1] so that the weights stay positive;
    /// `t0 > t1` gives the piece reversed.
    #[must_use]
    pub fn subsegment(&self, t0: f64, t1: f64) -> Self {
        RationalBezier {
            homogeneous: self
                .homogeneous
                .subsegment(t0.clamp(0.0, 1.0), t1.clamp(0.0, 1.0)),
        }
    }

    /// The same curve at one degree higher.
    #[must_use]
    pub fn elevate(&self) -> Self {
        RationalBezier {
            homogeneous: self.homogeneous.elevate(),
        }
    }

    /// The curve with every control point mapped by `f` and the weights kept: exact for
    /// affine maps (rational Bezier curves are affine invariant).
    #[must_use]
    pub fn map_points(&self, mut f: impl FnMut(&V) -> V) -> Self {
        let h = self.homogeneous.points.iter().map(|h| {
            let w = V::weight_of(*h);
            f(&V::project(*h)).homogenize(w)
        });
        RationalBezier {
            homogeneous: Bezier {
                points: h.collect(),
            },
        }
    }

    /// The same curve traversed backwards.
    #[must_use]
    pub fn reversed(&self) -> Self {
        RationalBezier {
            homogeneous: self.homogeneous.reversed(),
        }
    }

    /// True when every weight is the same, so that the curve is an ordinary polynomial
    /// Bezier curve.
    pub fn is_polynomial(&self) -> bool {
        let w = self.weights();
        w.iter().all(|x| *x == w[0])
    }
}
