//! Layer 3: B-splines and NURBS of any degree on any knot vector, as CAD tools store them
//! (degree, knots, control points, optional weights), with de Boor evaluation, Boehm knot
//! insertion, Tiller knot removal, conversion to and from Bezier pieces, degree elevation,
//! splitting and reversal.
//!
//! Conventions (Piegl and Tiller, *The NURBS Book*, 2nd ed., chapters 2-5): a curve of degree
//! `p` with `n` control points has `n + p + 1` knots `u_0 <= ... <= u_{n+p}`; it is defined
//! over the domain `[u_p, u_n]`. Knots may repeat up to `p + 1` times; the curve is
//! `C^(p-m)` at an interior knot of multiplicity `m` (`m = p + 1` is a break: the pieces
//! need not even meet). A *clamped* knot vector repeats its domain ends `p + 1` times, so
//! that the curve starts at the first control point and ends at the last. Rational curves
//! (NURBS) are evaluated in homogeneous coordinates `(w P, w)` and projected.
//!
//! ```
//! use batten::{BSpline, DVec2};
//!
//! // A quadratic B-spline with one interior knot: two Bezier pieces, C1 at u = 1.
//! let pts = [(0.0, 0.0), (1.0, 2.0), (3.0, 3.0), (4.0, 0.0)].map(|(x, y)| DVec2::new(x, y));
//! let curve = BSpline::new(2, vec![0.0, 0.0, 0.0, 1.0, 2.0, 2.0, 2.0], pts.to_vec(), None).unwrap();
//! assert_eq!(curve.eval(0.0), pts[0]);
//! assert_eq!(curve.eval(2.0), pts[3]);
//!
//! // Inserting a knot changes the control points, never the curve.
//! let refined = curve.insert_knot(0.5, 1).unwrap();
//! assert_eq!(refined.points().len(), 5);
//! assert!((refined.eval(0.7) - curve.eval(0.7)).length() < 1e-14);
//!
//! // Bezier pieces and back: the minimal knot vector comes back by knot removal.
//! let pieces = curve.bezier_pieces();
//! assert_eq!(pieces.len(), 2);
//! let back = BSpline::from_bezier(&pieces, &curve.breakpoints()).unwrap().remove_knots(1e-12);
//! assert_eq!(back.knots(), curve.knots());
//! ```
//!
//! Costs: evaluation O(p^2) after an O(log n) span search; insertion O(n) per knot (a new
//! control vector); conversion to Bezier pieces O(p^3) per piece (blossoms); knot removal
//! O(n) per knot removed. Numerically, de Boor's algorithm takes only convex combinations
//! inside the domain, so evaluation is as stable as de Casteljau's; knot removal divides by
//! the insertion ratios, which stays well conditioned because each point is solved from
//! the nearer end of the affected range.

use crate::bezier::{Bezier, RationalBezier};
use crate::error::{Error, Result, check_points};
use crate::vector::{CacheAligned, Homogeneous, Vector};

/// The highest degree a [`BSpline`] may have (a bound on the O(p^3) work per piece).
pub const MAX_DEGREE: usize = 64;

/// A B-spline or NURBS curve: degree, knot vector, control points and optional weights.
///
/// The fields are private so that the rules between them (knot count = points + degree +
/// 1, non-decreasing knots, positive weights) always hold; [`BSpline::new`] checks them.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BSpline<V> {
    degree: usize,
    knots: Vec<f64>,
    points: Vec<V>,
    weights: Option<Vec<f64>>,
}

/// The knot of an interior breakpoint and what its multiplicity makes of the curve there.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct KnotContinuity {
    /// The knot value.
    pub knot: f64,
    /// How many times it appears in the knot vector.
    pub multiplicity: usize,
    /// The order `k` of parametric continuity `C^k` that the multiplicity guarantees
    /// (`degree - multiplicity`); `None` for a break (multiplicity `degree + 1`).
    pub continuity: Option<usize>,
}

/// The span index `k` with `knots[k] <= u < knots[k + 1]`, restricted to the non-empty
/// spans of the domain `[knots[p], knots[n]]`; parameters outside the domain get the end
/// spans (so that evaluation extrapolates the end pieces).
fn find_span(knots: &[f64], p: usize, n: usize, u: f64) -> usize {
    let (lo, hi) = (knots[p], knots[n]);
    if !(u > lo) {
        let mut k = p;
        while knots[k + 1] <= knots[k] {
            k += 1;
        }
        return k;
    }
    if u >= hi {
        let mut k = n - 1;
        while knots[k + 1] <= knots[k] {
            k -= 1;
        }
        return k;
    }
    // The last k in [p, n) with knots[k] <= u. CAD knot vectors are near uniform, so guess
    // by interpolation and walk a few spans; otherwise binary search (O(log n)).
    let guess = p + (((u - lo) / (hi - lo)) * (n - p) as f64) as usize;
    let mut k = guess.clamp(p, n - 1);
    for _ in 0..4 {
        if knots[k] > u {
            k -= 1;
        } else if knots[k + 1] <= u {
            k += 1;
        } else {
            return k;
        }
    }
    p + knots[p + 1..n].partition_point(|&x| x <= u)
}

/// Small buffer for the de Boor triangle: on the stack up to degree 15.
const STACK: usize = 16;

/// The de Boor triangle on span `k` from `ctrl[k - p ..= k]`, with the parameter `u(r)` at
/// level `r` (1..=p): the same `u` at every level is de Boor's algorithm (the point), one
/// parameter per level the blossom.
fn triangle<W: Vector>(
    knots: &[f64],
    p: usize,
    ctrl: &[W],
    k: usize,
    u: impl Fn(usize) -> f64,
) -> W {
    let run = |d: &mut [W]| {
        d.copy_from_slice(&ctrl[k - p..=k]);
        for r in 1..=p {
            let u = u(r);
            for j in (r..=p).rev() {
                let lo = knots[j + k - p];
                let alpha = (u - lo) / (knots[j + 1 + k - r] - lo);
                d[j] = d[j - 1] * (1.0 - alpha) + d[j] * alpha;
            }
        }
        d[p]
    };
    if p < STACK {
        let mut buf = CacheAligned([W::ZERO; STACK]);
        run(&mut buf.0[..=p])
    } else {
        run(&mut vec![W::ZERO; p + 1])
    }
}

/// De Boor's algorithm on span `k`: the point at `u` from `ctrl[k - p ..= k]`.
fn de_boor<W: Vector>(knots: &[f64], p: usize, ctrl: &[W], k: usize, u: f64) -> W {
    triangle(knots, p, ctrl, k, |_| u)
}

/// The blossom `b(us[0], ..., us[p-1])` of the polynomial on span `k`.
fn blossom<W: Vector>(knots: &[f64], p: usize, ctrl: &[W], k: usize, us: &[f64]) -> W {
    triangle(knots, p, ctrl, k, |r| us[r - 1])
}

/// Boehm's algorithm: inserts `u` once into the knot vector (span `k`, `u` already of
/// multiplicity `s`), returning the new control points.
fn boehm<W: Vector>(knots: &mut Vec<f64>, p: usize, ctrl: &[W], u: f64) -> Vec<W> {
    let n = ctrl.len();
    // Span in the full knot vector, counting copies of u to its left.
    let k = match knots.iter().rposition(|&x| x <= u) {
        Some(k) => k.min(knots.len() - 2),
        None => 0,
    };
    let s = knots[..=k].iter().rev().take_while(|&&x| x == u).count();
    let mut out = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let q = if i + p <= k {
            ctrl[i]
        } else if i + s > k {
            ctrl[i - 1]
        } else {
            let lo = knots[i];
            let alpha = (u - lo) / (knots[i + p] - lo);
            ctrl[i - 1] * (1.0 - alpha) + ctrl[i] * alpha
        };
        out.push(q);
    }
    knots.insert(k + 1, u);
    out
}

/// One removal of the knot at index `r` (its last copy; multiplicity `s`), if the curve
/// changes by at most `tol` (measured on the control points, which bounds the change of
/// the curve since the basis functions sum to one). Returns the new knots and points.
fn remove_once<W: Vector>(
    knots: &[f64],
    p: usize,
    ctrl: &[W],
    r: usize,
    s: usize,
    tol: f64,
    dist: impl Fn(W, W) -> f64,
) -> Option<(Vec<f64>, Vec<W>)> {
    let u = knots[r];
    if s > p || r < p + 1 {
        return None;
    }
    // The reduced knot vector: one copy of u fewer.
    let mut reduced = knots.to_vec();
    reduced.remove(r);
    let (first, last) = (r - p, r - s);
    if first == 0 || last + 1 >= ctrl.len() {
        return None;
    }
    // Equations i = first..=last: P[i] = a_i Q[i] + (1 - a_i) Q[i-1], with the unknowns
    // Q[first..last] and Q[first-1] = P[first-1], Q[last] = P[last+1].
    let alpha = |i: usize| (u - reduced[i]) / (reduced[i + p] - reduced[i]);
    let unknowns = last - first;
    // Solve each unknown from the side that divides by the larger ratio: the left pass
    // divides by alpha_i, the right by 1 - alpha_i (alpha_i falls from near 1 to near 0
    // across the range), and the equation left over is the check. Pick the split that
    // keeps the larger of the two amplification products smallest.
    let left = (0..=unknowns)
        .min_by(|&a, &b| {
            let amp = |l: usize| {
                let lp: f64 = (first..first + l).map(|i| 1.0 / alpha(i)).product();
                let rp: f64 = (first + l + 1..=last)
                    .map(|i| 1.0 / (1.0 - alpha(i)))
                    .product();
                lp.max(rp)
            };
            amp(a).total_cmp(&amp(b))
        })
        .unwrap_or(unknowns / 2);
    let mut q: Vec<W> = vec![W::ZERO; unknowns + 2]; // q[j] = Q[first - 1 + j]
    q[0] = ctrl[first - 1];
    q[unknowns + 1] = ctrl[last + 1];
    for j in 1..=left {
        let i = first - 1 + j;
        let a = alpha(i);
        q[j] = (ctrl[i] - q[j - 1] * (1.0 - a)) / a;
    }
    for j in (left + 1..=unknowns).rev() {
        // Equation i = first + j gives Q[i - 1] = q[j].
        let i = first + j;
        let a = alpha(i);
        q[j] = (ctrl[i] - q[j + 1] * a) / (1.0 - a);
    }
    // The one equation not used: i = first + left.
    let e = first + left;
    let a = alpha(e);
    let check = q[left + 1] * a + q[left] * (1.0 - a);
    if !(dist(check, ctrl[e]) <= tol) {
        return None;
    }
    let mut out = Vec::with_capacity(ctrl.len() - 1);
    out.extend_from_slice(&ctrl[..first]);
    out.extend_from_slice(&q[1..=unknowns]);
    out.extend_from_slice(&ctrl[last + 1..]);
    if !out.iter().all(|p| p.is_finite_vec()) {
        return None;
    }
    Some((reduced, out))
}

/// The control points of the derivative curve (degree `p - 1`, knots without the first and
/// last): `Q_i = p (P_{i+1} - P_i) / (u_{i+p+1} - u_{i+1})`, zero across a break.
fn derivative_ctrl<W: Vector>(knots: &[f64], p: usize, ctrl: &[W]) -> Vec<W> {
    (0..ctrl.len() - 1)
        .map(|i| {
            let h = knots[i + p + 1] - knots[i + 1];
            if h > 0.0 {
                (ctrl[i + 1] - ctrl[i]) * (p as f64 / h)
            } else {
                W::ZERO
            }
        })
        .collect()
}

/// Derivatives of orders `0..=order` of the polynomial spline at `u`.
fn poly_derivatives<W: Vector>(
    knots: &[f64],
    p: usize,
    ctrl: &[W],
    u: f64,
    order: usize,
) -> Vec<W> {
    let mut out = Vec::with_capacity(order + 1);
    let mut c = ctrl.to_vec();
    let mut deg = p;
    let mut kn = knots;
    for d in 0..=order {
        if d > 0 {
            if deg == 0 {
                out.push(W::ZERO);
                continue;
            }
            c = derivative_ctrl(kn, deg, &c);
            kn = &kn[1..kn.len() - 1];
            deg -= 1;
        }
        let k = find_span(kn, deg, c.len(), u);
        out.push(de_boor(kn, deg, &c, k, u));
    }
    out
}

/// The Bezier control points of every non-empty span of the domain, with the spans.
fn pieces<W: Vector>(knots: &[f64], p: usize, ctrl: &[W]) -> Vec<(f64, f64, Vec<W>)> {
    let n = ctrl.len();
    let mut out = Vec::new();
    let mut us = vec![0.0; p];
    for k in p..n {
        let (a, b) = (knots[k], knots[k + 1]);
        if !(a < b) {
            continue;
        }
        let pts = (0..=p)
            .map(|i| {
                for (q, x) in us.iter_mut().enumerate() {
                    *x = if q < p - i { a } else { b };
                }
                blossom(knots, p, ctrl, k, &us)
            })
            .collect();
        out.push((a, b, pts));
    }
    out
}

/// The control points on `knots` (degree `p`, `n` points) whose Bezier pieces come nearest,
/// in the least-squares sense, to `target` (Bezier pieces over spans that refine those of
/// `knots`): each target control point is a blossom of the new curve, a row of at most
/// `p + 1` coefficients, and the banded system is solved by Givens QR, whose error grows
/// with the condition of the B-spline basis (about 2^p) rather than with the products of
/// ratios that knot removal divides by. `None` when a span is missing or the system is
/// rank deficient.
fn least_squares_points<W: Vector>(
    knots: &[f64],
    p: usize,
    n: usize,
    target: &[(f64, f64, Vec<W>)],
) -> Option<Vec<W>> {
    let w = p + 1;
    let mut r = vec![0.0f64; n * w]; // r[j * w + d]: column j + d of row j
    let mut rhs = vec![W::ZERO; n];
    let mut row = vec![0.0f64; w];
    let mut us = vec![0.0f64; p];
    let mut unit = vec![0.0f64; w];
    for (a, b, pts) in target {
        let k = find_span(knots, p, n, 0.5 * (a + b));
        if !(knots[k] <= *a && *b <= knots[k + 1]) {
            return None;
        }
        let c0 = k - p;
        for (i, target_point) in pts.iter().enumerate() {
            for (q, x) in us.iter_mut().enumerate() {
                *x = if q < p - i { *a } else { *b };
            }
            // The blossom is linear in the control points: its coefficients from unit ones.
            for (d, coef) in row.iter_mut().enumerate() {
                unit.iter_mut().for_each(|x| *x = 0.0);
                unit[d] = 1.0;
                *coef = blossom(&knots[c0..], p, &unit, p, &us);
            }
            let mut value = *target_point;
            // Rotate the row into R, column by column.
            for d in 0..w {
                let j = c0 + d;
                let c = row[d];
                if c == 0.0 {
                    continue;
                }
                let diag = r[j * w];
                let rho = diag.hypot(c);
                let (cs, sn) = (diag / rho, c / rho);
                for e in 0..w - d {
                    let (x, y) = (r[j * w + e], row[d + e]);
                    r[j * w + e] = cs * x + sn * y;
                    row[d + e] = cs * y - sn * x;
                }
                let (x, y) = (rhs[j], value);
                rhs[j] = x * cs + y * sn;
                value = y * cs - x * sn;
            }
        }
    }
    let mut x = vec![W::ZERO; n];
    for j in (0..n).rev() {
        let diag = r[j * w];
        if !(diag.abs() > 0.0) {
            return None;
        }
        let mut v = rhs[j];
        for d in 1..w.min(n - j) {
            v -= x[j + d] * r[j * w + d];
        }
        x[j] = v / diag;
    }
    x.iter().all(|q| q.is_finite_vec()).then_some(x)
}

/// Joins Bezier control polygons of one degree `p` over the breakpoints into a clamped
/// B-spline with every interior knot of multiplicity `p` (end points shared: the first
/// point of each piece is dropped).
fn compose<W: Vector>(polys: &[&[W]], p: usize, breaks: &[f64]) -> (Vec<f64>, Vec<W>) {
    let mut knots = vec![breaks[0]; p + 1];
    for b in &breaks[1..breaks.len() - 1] {
        knots.extend(std::iter::repeat_n(*b, p));
    }
    knots.extend(std::iter::repeat_n(breaks[breaks.len() - 1], p + 1));
    let mut ctrl = vec![polys[0][0]];
    for poly in polys {
        ctrl.extend_from_slice(&poly[1..]);
    }
    (knots, ctrl)
}

impl<V: Homogeneous> BSpline<V> {
    /// A B-spline (weights `None`) or NURBS curve (weights `Some`, one per control point).
    ///
    /// Fails, naming the rule, unless: `1 <= degree <= MAX_DEGREE`; at least `degree + 1`
    /// control points; `points + degree + 1` knots, finite and non-decreasing, none repeated
    /// more than `degree + 1` times, with a non-empty domain `knots[degree] <
    /// knots[points]`; finite points; finite positive weights, and finite points times
    /// their weights.
    pub fn new(
        degree: usize,
        knots: Vec<f64>,
        points: Vec<V>,
        weights: Option<Vec<f64>>,
    ) -> Result<Self> {
        if degree == 0 || degree > MAX_DEGREE {
            return Err(Error::BadParameter {
                name: "degree",
                value: degree as f64,
                expected: "a degree from 1 to 64",
            });
        }
        check_points("B-spline control point", &points, degree + 1)?;
        let n = points.len();
        if knots.len() != n + degree + 1 {
            return Err(Error::LengthMismatch {
                what: "B-spline knots (control points + degree + 1)",
                expected: n + degree + 1,
                found: knots.len(),
            });
        }
        if let Some(index) = knots.iter().position(|k| !k.is_finite()) {
            return Err(Error::NonFinite {
                what: "knot",
                index,
            });
        }
        if let Some(i) = knots.windows(2).position(|w| w[1] < w[0]) {
            return Err(Error::BadKnotVector {
                index: i + 1,
                value: knots[i + 1],
                rule: "knots must not decrease",
            });
        }
        let mut i = 0;
        while i < knots.len() {
            let m = knots[i..].iter().take_while(|&&x| x == knots[i]).count();
            if m > degree + 1 {
                return Err(Error::BadKnotVector {
                    index: i,
                    value: knots[i],
                    rule: "a knot may repeat at most degree + 1 times",
                });
            }
            i += m;
        }
        if !(knots[degree] < knots[n]) {
            return Err(Error::BadKnotVector {
                index: degree,
                value: knots[degree],
                rule: "the domain [knots[degree], knots[points]] is empty",
            });
        }
        if let Some(w) = &weights {
            if w.len() != n {
                return Err(Error::LengthMismatch {
                    what: "B-spline weights",
                    expected: n,
                    found: w.len(),
                });
            }
            if let Some(index) = w.iter().position(|x| !x.is_finite()) {
                return Err(Error::NonFinite {
                    what: "weight",
                    index,
                });
            }
            if let Some(index) = w.iter().position(|x| !(*x > 0.0)) {
                return Err(Error::NonPositiveWeight {
                    index,
                    weight: w[index],
                });
            }
            // A point near f64::MAX times a weight above one overflows.
            if let Some(index) = points
                .iter()
                .zip(w)
                .position(|(p, w)| !p.homogenize(*w).is_finite_vec())
            {
                return Err(Error::NonFinite {
                    what: "weighted control point (point times weight)",
                    index,
                });
            }
        }
        Ok(BSpline {
            degree,
            knots,
            points,
            weights,
        })
    }

    /// A closed periodic curve through the wrapped control polygon `points` (the first
    /// `degree` points repeated at the end) on uniform knots `0, 1, 2, ...`: the curve is
    /// `C^(degree-1)` everywhere, its closing joint included. Weights as in [`BSpline::new`].
    pub fn periodic(degree: usize, points: &[V], weights: Option<&[f64]>) -> Result<Self> {
        if points.len() < degree + 1 || degree == 0 {
            return Err(Error::TooFewPoints {
                what: "periodic B-spline control point",
                found: points.len(),
                needed: degree.max(1) + 1,
            });
        }
        let mut pts = points.to_vec();
        pts.extend_from_slice(&points[..degree]);
        let weights = weights.map(|w| {
            let mut v = w.to_vec();
            v.extend_from_slice(&w[..degree.min(w.len())]);
            v
        });
        let knots = (0..pts.len() + degree + 1).map(|i| i as f64).collect();
        BSpline::new(degree, knots, pts, weights)
    }

    /// A uniform clamped B-spline: knots `0` (`degree + 1` times), `1, 2, ...`, and the last
    /// value `degree + 1` times.
    pub fn clamped_uniform(
        degree: usize,
        points: Vec<V>,
        weights: Option<Vec<f64>>,
    ) -> Result<Self> {
        let n = points.len();
        let inner = n.saturating_sub(degree + 1);
        let mut knots = vec![0.0; degree + 1];
        knots.extend((1..=inner).map(|i| i as f64));
        knots.extend(std::iter::repeat_n((inner + 1) as f64, degree + 1));
        BSpline::new(degree, knots, points, weights)
    }

    /// The degree `p`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The knot vector (`points + degree + 1` values).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The control points, as given (not multiplied by the weights).
    pub fn points(&self) -> &[V] {
        &self.points
    }

    /// The control points, for editing inside the crate (callers keep them finite).
    pub(crate) fn points_mut(&mut self) -> &mut [V] {
        &mut self.points
    }

    /// The weights of a NURBS curve; `None` for a polynomial B-spline.
    pub fn weights(&self) -> Option<&[f64]> {
        self.weights.as_deref()
    }

    /// True for a NURBS curve (one with weights, even if they are all equal).
    pub fn is_rational(&self) -> bool {
        self.weights.is_some()
    }

    /// The parameter domain `[knots[p], knots[n]]`.
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[self.degree], self.knots[self.points.len()])
    }

    /// True when both ends of the knot vector repeat `degree + 1` times, so that the curve
    /// starts at the first control point and ends at the last.
    pub fn is_clamped(&self) -> bool {
        let (p, k) = (self.degree, &self.knots);
        let m = k.len();
        k[..=p].iter().all(|x| *x == k[0]) && k[m - p - 1..].iter().all(|x| *x == k[m - 1])
    }

    /// How many times `u` appears in the knot vector.
    pub fn multiplicity(&self, u: f64) -> usize {
        self.knots.iter().filter(|x| **x == u).count()
    }

    /// The distinct knots of the domain, its ends included: the parameters where the
    /// Bezier pieces of [`BSpline::bezier_pieces`] meet.
    pub fn breakpoints(&self) -> Vec<f64> {
        let (lo, hi) = self.domain();
        let mut out: Vec<f64> = Vec::new();
        for &k in &self.knots {
            if k >= lo && k <= hi && out.last() != Some(&k) {
                out.push(k);
            }
        }
        out
    }

    /// The interior breakpoints with their multiplicity and the continuity it guarantees.
    pub fn knot_continuity(&self) -> Vec<KnotContinuity> {
        let b = self.breakpoints();
        b[1..b.len() - 1]
            .iter()
            .map(|&knot| {
                let multiplicity = self.multiplicity(knot);
                KnotContinuity {
                    knot,
                    multiplicity,
                    continuity: self.degree.checked_sub(multiplicity),
                }
            })
            .collect()
    }

    /// The control points in homogeneous form `(w P, w)` (weight 1 when polynomial).
    pub fn homogeneous_points(&self) -> Vec<V::H> {
        match &self.weights {
            Some(w) => self
                .points
                .iter()
                .zip(w)
                .map(|(p, w)| p.homogenize(*w))
                .collect(),
            None => self.points.iter().map(|p| p.homogenize(1.0)).collect(),
        }
    }

    fn from_homogeneous(degree: usize, knots: Vec<f64>, h: Vec<V::H>) -> Result<Self> {
        let weights = h.iter().map(|q| V::weight_of(*q)).collect();
        let points = h.iter().map(|q| V::project(*q)).collect();
        BSpline::new(degree, knots, points, Some(weights))
    }

    fn span(&self, u: f64) -> usize {
        find_span(&self.knots, self.degree, self.points.len(), u)
    }

    /// The point at `u`, by de Boor's algorithm (in homogeneous coordinates for NURBS).
    /// Outside the domain the end pieces are extrapolated.
    pub fn eval(&self, u: f64) -> V {
        let k = self.span(u);
        match &self.weights {
            None => de_boor(&self.knots, self.degree, &self.points, k, u),
            Some(w) => {
                let p = self.degree;
                let pad = k - p;
                let window = |h: &mut [V::H]| {
                    for (j, q) in h.iter_mut().enumerate() {
                        *q = self.points[pad + j].homogenize(w[pad + j]);
                    }
                    // de_boor reads ctrl[k - p ..= k]; pass the window with a shifted span.
                    V::project(de_boor(&self.knots[pad..], p, h, p, u))
                };
                if p < STACK {
                    let mut buf = CacheAligned([V::H::ZERO; STACK]);
                    window(&mut buf.0[..=p])
                } else {
                    window(&mut vec![V::H::ZERO; p + 1])
                }
            }
        }
    }

    /// The derivatives of orders `0..=order` at `u` (index 0 is the point). Polynomial
    /// curves differentiate their control polygon (`order` de Boor runs); NURBS apply the
    /// quotient rule `C^(k) = (A^(k) - sum_{i=1..k} binom(k, i) w^(i) C^(k-i)) / w` to the
    /// homogeneous derivatives.
    pub fn derivatives(&self, u: f64, order: usize) -> Vec<V> {
        match &self.weights {
            None => poly_derivatives(&self.knots, self.degree, &self.points, u, order),
            Some(_) => {
                let h = poly_derivatives(
                    &self.knots,
                    self.degree,
                    &self.homogeneous_points(),
                    u,
                    order,
                );
                let w0 = V::weight_of(h[0]);
                let mut c: Vec<V> = Vec::with_capacity(order + 1);
                for k in 0..=order {
                    let mut v = V::weighted_part(h[k]);
                    let mut binom = 1.0;
                    for i in 1..=k {
                        binom = binom * (k + 1 - i) as f64 / i as f64;
                        v -= c[k - i] * (binom * V::weight_of(h[i]));
                    }
                    c.push(v / w0);
                }
                c
            }
        }
    }

    /// The first derivative at `u`.
    pub fn eval_derivative(&self, u: f64) -> V {
        self.derivatives(u, 1)[1]
    }

    /// This curve's kind (polynomial or NURBS) at degree `p` with new knots and homogeneous
    /// points.
    fn rebuild_at(&self, p: usize, knots: Vec<f64>, h: Vec<V::H>) -> Result<Self> {
        if self.weights.is_some() {
            Self::from_homogeneous(p, knots, h)
        } else {
            BSpline::new(
                p,
                knots,
                h.into_iter().map(V::weighted_part).collect(),
                None,
            )
        }
    }

    fn rebuild(&self, knots: Vec<f64>, h: Vec<V::H>) -> Result<Self> {
        self.rebuild_at(self.degree, knots, h)
    }

    fn check_inside(&self, u: f64) -> Result<()> {
        let (lo, hi) = self.domain();
        if u.is_finite() && u >= lo && u <= hi {
            Ok(())
        } else {
            Err(Error::BadParameter {
                name: "knot",
                value: u,
                expected: "a parameter inside the domain",
            })
        }
    }

    /// Inserts the knot `u` (inside the domain) `times` times by Boehm's algorithm; the curve
    /// is unchanged. Fails when `u` is outside the domain or would repeat more than
    /// `degree` times (`degree + 1` at the domain's ends).
    pub fn insert_knot(&self, u: f64, times: usize) -> Result<Self> {
        self.check_inside(u)?;
        let (lo, hi) = self.domain();
        let limit = if u == lo || u == hi {
            self.degree + 1
        } else {
            self.degree
        };
        if self.multiplicity(u) + times > limit {
            return Err(Error::BadParameter {
                name: "knot multiplicity",
                value: (self.multiplicity(u) + times) as f64,
                expected: "at most the degree inside the domain",
            });
        }
        let mut knots = self.knots.clone();
        let mut h = self.homogeneous_points();
        for _ in 0..times {
            h = boehm(&mut knots, self.degree, &h, u);
        }
        self.rebuild(knots, h)
    }

    /// Inserts every knot of `new_knots` (each inside the domain, multiplicities kept within
    /// the limits of [`BSpline::insert_knot`]): knot refinement, one Boehm step per knot in
    /// homogeneous coordinates, O(n) each.
    pub fn refine(&self, new_knots: &[f64]) -> Result<Self> {
        let (lo, hi) = self.domain();
        let mut knots = self.knots.clone();
        let mut h = self.homogeneous_points();
        for &u in new_knots {
            self.check_inside(u)?;
            let limit = if u == lo || u == hi {
                self.degree + 1
            } else {
                self.degree
            };
            let m = knots.iter().filter(|x| **x == u).count();
            if m + 1 > limit {
                return Err(Error::BadParameter {
                    name: "knot multiplicity",
                    value: (m + 1) as f64,
                    expected: "at most the degree inside the domain",
                });
            }
            h = boehm(&mut knots, self.degree, &h, u);
        }
        self.rebuild(knots, h)
    }

    /// The same curve on a clamped knot vector over the same domain (knots outside the
    /// domain dropped, its ends repeated `degree + 1` times).
    #[must_use]
    pub fn clamped(&self) -> Self {
        let left = self.clamp_left();
        left.reversed().clamp_left().reversed()
    }

    fn clamp_left(&self) -> Self {
        let p = self.degree;
        let (lo, _) = self.domain();
        let s = self.multiplicity(lo);
        let mut c = if s < p {
            self.insert_knot(lo, p - s).unwrap_or_else(|_| self.clone())
        } else {
            self.clone()
        };
        let r = c.knots.iter().rposition(|x| *x == lo).unwrap_or(p);
        let f = (r + 1).saturating_sub(p).max(1);
        let mut knots = vec![lo];
        knots.extend_from_slice(&c.knots[f..]);
        c.points.drain(..f - 1);
        if let Some(w) = &mut c.weights {
            w.drain(..f - 1);
        }
        c.knots = knots;
        c
    }

    /// The curve traversed backwards over the same domain `[a, b]`: knots mirrored (`u ->
    /// a + b - u`), control points and weights reversed, so `reversed().eval(u) ==
    /// eval(a + b - u)`.
    #[must_use]
    pub fn reversed(&self) -> Self {
        let (a, b) = self.domain();
        BSpline {
            degree: self.degree,
            knots: self.knots.iter().rev().map(|x| a + b - x).collect(),
            points: self.points.iter().rev().copied().collect(),
            weights: self
                .weights
                .as_ref()
                .map(|w| w.iter().rev().copied().collect()),
        }
    }

    /// The curve with every control point mapped by `f` (weights and knots kept): exact
    /// for affine maps, under which B-splines and NURBS are invariant.
    #[must_use]
    pub fn map_points(&self, f: impl FnMut(&V) -> V) -> Self {
        BSpline {
            points: self.points.iter().map(f).collect(),
            ..self.clone()
        }
    }

    /// The curve over the knot parameters `[u0, u1]` (clamped to the domain), clamped at
    /// both new ends, on the domain `[u0, u1]`; `u0 > u1` gives it reversed. Where the
    /// interval is empty (or not a number) the result is the point at `u0` as a constant
    /// curve of the same degree on the domain [0, 1].
    #[must_use]
    pub fn subsegment(&self, u0: f64, u1: f64) -> Self {
        if u0 > u1 {
            return self.subsegment(u1, u0).reversed();
        }
        let (lo, hi) = self.domain();
        let (a, b) = (u0.clamp(lo, hi), u1.clamp(lo, hi));
        if !(a < b) {
            let p = self.degree;
            let q = self.eval(if a.is_nan() { lo } else { a });
            let mut knots = vec![0.0; p + 1];
            knots.extend(std::iter::repeat_n(1.0, p + 1));
            return BSpline {
                degree: p,
                knots,
                points: vec![q; p + 1],
                weights: None,
            };
        }
        let mut c = self.clone();
        if a > lo
            && let Ok((_, right)) = c.split_at(a)
        {
            c = right;
        }
        if b < hi
            && let Ok((left, _)) = c.split_at(b)
        {
            c = left;
        }
        c
    }

    /// Splits at `u` strictly inside the domain into two clamped-at-`u` curves whose
    /// domains are `[lo, u]` and `[u, hi]`.
    pub fn split_at(&self, u: f64) -> Result<(Self, Self)> {
        let (lo, hi) = self.domain();
        if !(u > lo && u < hi) {
            return Err(Error::BadParameter {
                name: "split parameter",
                value: u,
                expected: "a parameter strictly inside the domain",
            });
        }
        let p = self.degree;
        let s = self.multiplicity(u);
        let c = if s < p {
            self.insert_knot(u, p - s)?
        } else {
            self.clone()
        };
        let r = c.knots.iter().rposition(|x| *x == u).unwrap_or(p);
        let w = |range: std::ops::Range<usize>| c.weights.as_ref().map(|w| w[range].to_vec());
        let n = c.points.len();
        let (left, right) = if s > p {
            // A break: the left piece ends at point r - p - 1, the right starts at r - p.
            let at = r - p;
            (
                BSpline::new(p, c.knots[..=r].to_vec(), c.points[..at].to_vec(), w(0..at))?,
                BSpline::new(p, c.knots[at..].to_vec(), c.points[at..].to_vec(), w(at..n))?,
            )
        } else {
            // u repeats p times (indices r - p + 1 ..= r): the curve passes through point
            // r - p there.
            let at = r - p;
            let mut lk: Vec<f64> = c.knots[..=at].to_vec();
            lk.extend(std::iter::repeat_n(u, p + 1));
            let mut rk = vec![u; p + 1];
            rk.extend_from_slice(&c.knots[r + 1..]);
            (
                BSpline::new(p, lk, c.points[..=at].to_vec(), w(0..at + 1))?,
                BSpline::new(p, rk, c.points[at..].to_vec(), w(at..n))?,
            )
        };
        Ok((left, right))
    }

    /// The Bezier pieces of a polynomial B-spline, one per non-empty span of the domain
    /// (see [`BSpline::breakpoints`]); for a NURBS curve the weights are ignored (use
    /// [`BSpline::rational_pieces`]).
    pub fn bezier_pieces(&self) -> Vec<Bezier<V>> {
        pieces(&self.knots, self.degree, &self.points)
            .into_iter()
            .filter_map(|(_, _, pts)| Bezier::new(pts).ok())
            .collect()
    }

    /// The rational Bezier pieces, one per non-empty span of the domain (weight 1 for a
    /// polynomial curve).
    pub fn rational_pieces(&self) -> Vec<RationalBezier<V>> {
        pieces(&self.knots, self.degree, &self.homogeneous_points())
            .into_iter()
            .filter_map(|(_, _, pts)| {
                Bezier::new(pts)
                    .ok()
                    .and_then(|b| RationalBezier::from_homogeneous(b).ok())
            })
            .collect()
    }

    /// A clamped B-spline from Bezier pieces of any degrees (raised to the highest) over the
    /// breakpoints `breaks` (`pieces + 1` increasing values), every interior knot of
    /// multiplicity `degree`. Consecutive pieces must meet (the first point of each is
    /// dropped). Call [`BSpline::remove_knots`] to get the minimal knot vector.
    pub fn from_bezier(pieces: &[Bezier<V>], breaks: &[f64]) -> Result<Self> {
        let p = pieces.iter().map(Bezier::degree).max().unwrap_or(0).max(1);
        let elevated: Vec<Bezier<V>> = pieces.iter().map(|b| b.elevate_to(p)).collect();
        Self::check_breaks(pieces.len(), breaks)?;
        let polys: Vec<&[V]> = elevated.iter().map(|b| b.points()).collect();
        Self::check_meet(polys.windows(2).map(|w| (w[0][p], w[1][0])), &polys)?;
        let (knots, ctrl) = compose(&polys, p, breaks);
        BSpline::new(p, knots, ctrl, None)
    }

    /// A clamped NURBS curve from rational Bezier pieces, as [`BSpline::from_bezier`]; the
    /// homogeneous end points of consecutive pieces must agree (scale a piece's weights to
    /// make them so).
    pub fn from_rational_pieces(pieces: &[RationalBezier<V>], breaks: &[f64]) -> Result<Self> {
        let p = pieces
            .iter()
            .map(RationalBezier::degree)
            .max()
            .unwrap_or(0)
            .max(1);
        Self::check_breaks(pieces.len(), breaks)?;
        let mut polys: Vec<Vec<V::H>> = Vec::with_capacity(pieces.len());
        for piece in pieces {
            let mut h = piece.homogeneous().elevate_to(p).into_points();
            // Scale so that the piece starts with the previous piece's end weight.
            if let Some(prev) = polys.last() {
                let (w_end, w_start) = (V::weight_of(prev[p]), V::weight_of(h[0]));
                let f = w_end / w_start;
                for q in &mut h {
                    *q *= f;
                }
            }
            polys.push(h);
        }
        let refs: Vec<&[V::H]> = polys.iter().map(|v| v.as_slice()).collect();
        let projected: Vec<Vec<V>> = polys
            .iter()
            .map(|h| h.iter().map(|q| V::project(*q)).collect())
            .collect();
        let prefs: Vec<&[V]> = projected.iter().map(|v| v.as_slice()).collect();
        Self::check_meet(prefs.windows(2).map(|w| (w[0][p], w[1][0])), &prefs)?;
        let (knots, ctrl) = compose(&refs, p, breaks);
        Self::from_homogeneous(p, knots, ctrl)
    }

    /// Consecutive pieces must meet to within 1e-9 of the control points' magnitude.
    fn check_meet(ends: impl Iterator<Item = (V, V)>, polys: &[&[V]]) -> Result<()> {
        let size = polys
            .iter()
            .flat_map(|p| p.iter())
            .fold(f64::MIN_POSITIVE, |a, q| a.max(q.max_abs()));
        for (joint, (a, b)) in ends.enumerate() {
            let deviation = a.distance(b);
            if !(deviation <= 1e-9 * size) {
                return Err(Error::NotRepresentable {
                    target: "B-spline (the pieces do not meet)",
                    joint: joint + 1,
                    deviation,
                });
            }
        }
        Ok(())
    }

    fn check_breaks(pieces: usize, breaks: &[f64]) -> Result<()> {
        if pieces == 0 {
            return Err(Error::TooFewPoints {
                what: "Bezier pieces of a B-spline",
                found: 0,
                needed: 1,
            });
        }
        crate::error::check_knots(breaks, pieces + 1)
    }

    /// Tries to remove the knot `u` up to `times` times, each removal only if it moves the
    /// curve by at most `tolerance` (Tiller's algorithm, one copy at a time). Returns the
    /// curve and the number of copies removed.
    pub fn remove_knot(&self, u: f64, times: usize, tolerance: f64) -> (Self, usize) {
        let (lo, hi) = self.domain();
        if !(u > lo && u < hi) {
            return (self.clone(), 0);
        }
        let p = self.degree;
        let h = self.homogeneous_points();
        // In homogeneous space a change (dA, dw) of (wP, w) moves P by at most
        // (|dA| + |P|max |dw|) / w_min (after Piegl and Tiller, eq. 5.30).
        let (wmin, pmax) = match &self.weights {
            Some(w) => (
                w.iter().fold(f64::INFINITY, |a, b| a.min(*b)),
                self.points.iter().fold(0.0f64, |a, q| a.max(q.length())),
            ),
            None => (1.0, 0.0),
        };
        let dist = |a: V::H, b: V::H| {
            let d = a - b;
            (V::weighted_part(d).length() + pmax * V::weight_of(d).abs()) / wmin
        };
        let mut h = h;
        let mut knots = self.knots.clone();
        let mut removed = 0;
        while removed < times {
            let Some(r) = knots.iter().rposition(|x| *x == u) else {
                break;
            };
            let s = knots.iter().filter(|x| **x == u).count();
            match remove_once(&knots, p, &h, r, s, tolerance, dist) {
                Some((k, c)) => {
                    knots = k;
                    h = c;
                    removed += 1;
                }
                None => break,
            }
        }
        if removed == 0 {
            return (self.clone(), 0);
        }
        match self.rebuild(knots, h) {
            Ok(c) => (c, removed),
            Err(_) => (self.clone(), 0),
        }
    }

    /// Removes every interior knot as often as the curve allows within `tolerance` (each
    /// removal checked against it; the errors of successive removals add up, so the
    /// result is within `tolerance` times the number removed). A B-spline built by
    /// [`BSpline::from_bezier`] from pieces that join with `C^k` continuity gets back its
    /// minimal knot vector.
    #[must_use]
    pub fn remove_knots(&self, tolerance: f64) -> Self {
        let mut c = self.clone();
        let b = self.breakpoints();
        for &u in &b[1..b.len() - 1] {
            let m = c.multiplicity(u);
            c = c.remove_knot(u, m, tolerance).0;
        }
        if c.knots.len() == self.knots.len() {
            return c;
        }
        // Knot removal decides the knots; the control points for them are then fitted to the
        // original pieces by least squares, which is better conditioned than the removal's
        // chain of divisions (measured in tests/bspline.rs: removal_error_by_degree).
        let target = pieces(&self.knots, self.degree, &self.homogeneous_points());
        match least_squares_points(&c.knots, c.degree, c.points.len(), &target)
            .and_then(|h| c.rebuild(c.knots.clone(), h).ok())
        {
            Some(fitted) => fitted,
            None => c,
        }
    }

    /// The same curve at degree `degree + by`: decomposed into Bezier pieces, each elevated,
    /// and recomposed with each interior knot's multiplicity raised by `by` (so the
    /// continuity at every knot is kept). The result is clamped.
    pub fn elevate(&self, by: usize) -> Result<Self> {
        if by == 0 {
            return Ok(self.clone());
        }
        let p = self.degree + by;
        if p > MAX_DEGREE {
            return Err(Error::BadParameter {
                name: "degree",
                value: p as f64,
                expected: "a degree from 1 to 64",
            });
        }
        let breaks = self.breakpoints();
        let polys: Vec<Vec<V::H>> = pieces(&self.knots, self.degree, &self.homogeneous_points())
            .into_iter()
            .map(|(_, _, pts)| Bezier::new(pts).map(|b| b.elevate_to(p).into_points()))
            .collect::<Result<_>>()?;
        let refs: Vec<&[V::H]> = polys.iter().map(|v| v.as_slice()).collect();
        let (knots, ctrl) = compose(&refs, p, &breaks);
        let full = self.rebuild_at(p, knots, ctrl)?;
        // Each interior knot had multiplicity m (continuity C^(p0 - m)); keep it at m + by.
        let mut c = full;
        let tol = 1e-9 * self.hull_size().max(f64::MIN_POSITIVE);
        for &u in &breaks[1..breaks.len() - 1] {
            let keep = (self.multiplicity(u) + by).min(p);
            let now = c.multiplicity(u);
            if now > keep {
                c = c.remove_knot(u, now - keep, tol).0;
            }
        }
        Ok(c)
    }

    /// The largest coordinate magnitude of the control points (the curve's scale).
    pub fn hull_size(&self) -> f64 {
        self.points.iter().fold(0.0, |a, q| a.max(q.max_abs()))
    }

    /// The bounding box of the control polygon, which contains the curve over its domain
    /// (convex hull property; weights are positive). See [`BSpline::bounds`] for a tighter
    /// box.
    pub fn hull_bounds(&self) -> (V, V) {
        let first = self.points[0];
        self.points.iter().fold((first, first), |(lo, hi), q| {
            (lo.min_by_coord(*q), hi.max_by_coord(*q))
        })
    }

    /// A bounding box of the curve over its domain: the union of its Bezier pieces' control
    /// polygon boxes (tighter than [`BSpline::hull_bounds`]).
    pub fn bounds(&self) -> (V, V) {
        let mut out: Option<(V, V)> = None;
        for (_, _, pts) in pieces(&self.knots, self.degree, &self.homogeneous_points()) {
            for h in pts {
                let q = V::project(h);
                out = Some(match out {
                    None => (q, q),
                    Some((lo, hi)) => (lo.min_by_coord(q), hi.max_by_coord(q)),
                });
            }
        }
        out.unwrap_or_else(|| self.hull_bounds())
    }

    /// True when the curve's start and end points coincide within `tolerance`.
    pub fn is_closed(&self, tolerance: f64) -> bool {
        let (lo, hi) = self.domain();
        self.eval(lo).distance(self.eval(hi)) <= tolerance
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vector::{DVec2, DVec3};

    fn geomdl() -> BSpline<DVec2> {
        let pts = [
            (5.0, 5.0),
            (10.0, 10.0),
            (20.0, 15.0),
            (35.0, 15.0),
            (45.0, 10.0),
            (50.0, 5.0),
        ]
        .map(|(x, y)| DVec2::new(x, y));
        BSpline::new(
            3,
            vec![0.0, 0.0, 0.0, 0.0, 0.33, 0.66, 1.0, 1.0, 1.0, 1.0],
            pts.to_vec(),
            None,
        )
        .unwrap()
    }

    #[test]
    fn spans_cover_the_domain() {
        let c = geomdl();
        assert_eq!(c.span(0.0), 3);
        assert_eq!(c.span(0.33), 4);
        assert_eq!(c.span(0.5), 4);
        assert_eq!(c.span(1.0), 5);
        assert_eq!(c.span(2.0), 5);
    }

    #[test]
    fn split_pieces_meet() {
        let c = geomdl();
        let (a, b) = c.split_at(0.5).unwrap();
        assert_eq!(a.domain(), (0.0, 0.5));
        assert_eq!(b.domain(), (0.5, 1.0));
        for u in [0.0, 0.1, 0.3, 0.5] {
            assert!((a.eval(u) - c.eval(u)).length() < 1e-12);
        }
        for u in [0.5, 0.7, 1.0] {
            assert!((b.eval(u) - c.eval(u)).length() < 1e-12);
        }
    }

    #[test]
    fn clamping_keeps_the_curve() {
        let pts: Vec<DVec3> = (0..7)
            .map(|i| DVec3::new(i as f64, (i * i % 5) as f64, 0.0))
            .collect();
        let c = BSpline::new(3, (0..11).map(|i| i as f64).collect(), pts, None).unwrap();
        assert!(!c.is_clamped());
        let k = c.clamped();
        assert!(k.is_clamped());
        assert_eq!(k.domain(), c.domain());
        for i in 0..=20 {
            let u = 3.0 + 4.0 * i as f64 / 20.0;
            assert!((k.eval(u) - c.eval(u)).length() < 1e-12, "{u}");
        }
    }

    #[test]
    fn bad_knots_are_named() {
        let pts = vec![DVec2::ZERO, DVec2::X, DVec2::Y];
        let e = BSpline::new(1, vec![0.0, 1.0, 0.5, 2.0, 3.0], pts.clone(), None).unwrap_err();
        assert!(matches!(e, Error::BadKnotVector { index: 2, .. }), "{e}");
        let e = BSpline::new(1, vec![0.0, 1.0, 2.0], pts.clone(), None).unwrap_err();
        assert!(matches!(e, Error::LengthMismatch { .. }), "{e}");
        let e = BSpline::new(
            1,
            vec![0.0, 0.0, 0.5, 1.0, 1.0],
            pts.clone(),
            Some(vec![1.0, 0.0, 1.0]),
        )
        .unwrap_err();
        assert!(
            matches!(e, Error::NonPositiveWeight { index: 1, .. }),
            "{e}"
        );
        let e = BSpline::new(1, vec![1.0; 5], pts, None).unwrap_err();
        assert!(matches!(e, Error::BadKnotVector { .. }), "{e}");
    }
}
