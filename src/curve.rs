//! Curve capability traits: one vocabulary for every curve type in batten, so that
//! measuring, flattening and fitting code is written once and runs on 2D and 3D curves.
//!
//! Every curve is parameterized over `t` in [0, 1]. A [`BSpline`] maps that interval
//! linearly onto its knot domain, as [`Segment::BSpline`] does.
//!
//! | trait | gives |
//! |---|---|
//! | [`ParamCurve`] | `eval`, `start`, `end`, `subsegment`, `subdivide` |
//! | [`ParamCurveDeriv`] | first and second derivatives with respect to `t` |
//! | [`ParamCurveArclen`] | arc length to an accuracy, and its inverse |
//! | [`ParamCurveNearest`] | the nearest point to a query, to an accuracy |
//! | [`ParamCurveBounds`] | an axis-aligned box containing the curve |
//! | [`ParamCurveFlatten`] | a polyline within a guaranteed tolerance |
//!
//! Implemented for [`CubicBez`], [`Bezier`], [`RationalBezier`], [`BSpline`] (any
//! [`Vector`] with homogeneous coordinates for the rational ones), [`Arc`] and [`Segment`].
//!
//! ```
//! use batten::curve::{ParamCurve, ParamCurveArclen, ParamCurveNearest};
//! use batten::{CubicBez, DVec2};
//!
//! // Generic over every curve with arc length and nearest point, in 2D or 3D.
//! fn share_before<C: ParamCurveArclen + ParamCurveNearest>(c: &C, q: C::Point) -> f64 {
//!     let t = c.nearest(q, 1e-12).t;
//!     c.subsegment(0.0, t).arclen(1e-12) / c.arclen(1e-12)
//! }
//!
//! let line_like = CubicBez::new(
//!     DVec2::new(0.0, 0.0),
//!     DVec2::new(1.0, 0.0),
//!     DVec2::new(2.0, 0.0),
//!     DVec2::new(3.0, 0.0),
//! );
//! let share = share_before(&line_like, DVec2::new(1.5, 4.0));
//! assert!((share - 0.5).abs() < 1e-12);
//! ```

use crate::bezier::{Bezier, CubicBez, RationalBezier};
use crate::bspline::BSpline;
use crate::measure;
use crate::path::{Arc, Segment};
use crate::vector::{DVec3, Homogeneous, Vector};

/// A curve parameterized over [0, 1].
pub trait ParamCurve: Sized {
    /// The point type (`DVec2`, `DVec3`, ...).
    type Point: Vector;

    /// The point at `t`.
    fn eval(&self, t: f64) -> Self::Point;

    /// The same curve over `[t0, t1]`, reparameterized to [0, 1]. `t0 > t1` gives it
    /// reversed. Polynomial curves and arcs extrapolate outside [0, 1]; rational curves and
    /// B-splines clamp `t0` and `t1` to [0, 1] (their weights and knots end there).
    #[must_use]
    fn subsegment(&self, t0: f64, t1: f64) -> Self;

    /// The pieces over `[0, t]` and `[t, 1]`.
    fn subdivide(&self, t: f64) -> (Self, Self) {
        (self.subsegment(0.0, t), self.subsegment(t, 1.0))
    }

    /// `eval(0)`.
    fn start(&self) -> Self::Point {
        self.eval(0.0)
    }

    /// `eval(1)`.
    fn end(&self) -> Self::Point {
        self.eval(1.0)
    }
}

/// A curve with first and second derivatives with respect to its parameter.
pub trait ParamCurveDeriv: ParamCurve {
    /// `P'(t)`.
    fn eval_derivative(&self, t: f64) -> Self::Point;
    /// `P''(t)`.
    fn eval_second_derivative(&self, t: f64) -> Self::Point;
}

/// A curve with an arc length.
///
/// `accuracy` is absolute, in units of length: the adaptive Gauss-Legendre rule's error
/// estimate (reliable for smooth speed; at a cusp the rule subdivides to its depth limit).
pub trait ParamCurveArclen: ParamCurveDeriv {
    /// The arc length between `t0` and `t1` (non-negative in either order).
    fn arclen_between(&self, t0: f64, t1: f64, accuracy: f64) -> f64 {
        measure::integrate(&|t| self.eval_derivative(t).length(), t0, t1, accuracy).abs()
    }

    /// The arc length over [0, 1].
    fn arclen(&self, accuracy: f64) -> f64 {
        self.arclen_between(0.0, 1.0, accuracy)
    }

    /// The parameter at which the arc length from 0 reaches `length` (clamped to [0, 1]),
    /// to within about `accuracy` in length.
    fn inv_arclen(&self, length: f64, accuracy: f64) -> f64 {
        measure::inverse_arclen(self, length, accuracy)
    }
}

/// The result of [`ParamCurveNearest::nearest`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nearest {
    /// The parameter of the nearest point found.
    pub t: f64,
    /// Its distance from the query point.
    pub distance: f64,
}

/// A curve that finds its nearest point to a query point.
///
/// The distance is minimized over samples, then refined by Newton's method on
/// `(P(t) - q) . P'(t) = 0` around every local minimum of the samples until a step moves
/// the point by at most `accuracy` (or the parameter by at most 1e-15), and compared with
/// the end points. A minimum narrower than the sample spacing can be missed.
pub trait ParamCurveNearest: ParamCurveDeriv {
    /// The nearest point to `q`.
    fn nearest(&self, q: Self::Point, accuracy: f64) -> Nearest {
        measure::nearest_sampled(self, q, 64, accuracy)
    }
}

/// A curve with an axis-aligned bounding box.
pub trait ParamCurveBounds: ParamCurve {
    /// A box `(min, max)` containing the curve over [0, 1]; each type's docs say how tight.
    fn bounds(&self) -> (Self::Point, Self::Point);
}

/// A curve that flattens to a polyline with a guaranteed bound.
pub trait ParamCurveFlatten: ParamCurve {
    /// Appends the vertices of a polyline within `tolerance` of the curve, without its
    /// start point (so that curves of a chain append one after the other).
    fn flatten(&self, tolerance: f64, out: &mut Vec<Self::Point>);
}

// ---- cubic Bezier ----

impl<V: Vector> ParamCurve for CubicBez<V> {
    type Point = V;
    fn eval(&self, t: f64) -> V {
        CubicBez::eval(self, t)
    }
    fn subsegment(&self, t0: f64, t1: f64) -> Self {
        CubicBez::subsegment(self, t0, t1)
    }
    fn subdivide(&self, t: f64) -> (Self, Self) {
        CubicBez::subdivide(self, t)
    }
    fn start(&self) -> V {
        self.points[0]
    }
    fn end(&self) -> V {
        self.points[3]
    }
}

impl<V: Vector> ParamCurveDeriv for CubicBez<V> {
    fn eval_derivative(&self, t: f64) -> V {
        CubicBez::eval_derivative(self, t)
    }
    fn eval_second_derivative(&self, t: f64) -> V {
        CubicBez::eval_second_derivative(self, t)
    }
}

impl<V: Vector> ParamCurveArclen for CubicBez<V> {}

impl<V: Vector> ParamCurveNearest for CubicBez<V> {
    fn nearest(&self, q: V, accuracy: f64) -> Nearest {
        measure::nearest_sampled(self, q, 64, accuracy)
    }
}

impl<V: Vector> ParamCurveBounds for CubicBez<V> {
    /// The tight box (the extremes of each coordinate).
    fn bounds(&self) -> (V, V) {
        CubicBez::bounds(self)
    }
}

impl<V: Vector> ParamCurveFlatten for CubicBez<V> {
    fn flatten(&self, tolerance: f64, out: &mut Vec<V>) {
        measure::flatten_bezier(&self.points, tolerance, out);
    }
}

// ---- Bezier of any degree ----

impl<V: Vector> ParamCurve for Bezier<V> {
    type Point = V;
    fn eval(&self, t: f64) -> V {
        Bezier::eval(self, t)
    }
    fn subsegment(&self, t0: f64, t1: f64) -> Self {
        Bezier::subsegment(self, t0, t1)
    }
    fn subdivide(&self, t: f64) -> (Self, Self) {
        Bezier::subdivide(self, t)
    }
    fn start(&self) -> V {
        Bezier::start(self)
    }
    fn end(&self) -> V {
        Bezier::end(self)
    }
}

impl<V: Vector> ParamCurveDeriv for Bezier<V> {
    fn eval_derivative(&self, t: f64) -> V {
        Bezier::eval_derivative(self, t)
    }
    fn eval_second_derivative(&self, t: f64) -> V {
        if self.degree() < 2 {
            return V::ZERO;
        }
        self.derivative().eval_derivative(t)
    }
}

impl<V: Vector> ParamCurveArclen for Bezier<V> {
    fn arclen_between(&self, t0: f64, t1: f64, accuracy: f64) -> f64 {
        // The hodograph once, not a derivative per quadrature node.
        let d = self.derivative();
        measure::integrate(&|t| d.eval(t).length(), t0, t1, accuracy).abs()
    }
}

impl<V: Vector> ParamCurveNearest for Bezier<V> {
    fn nearest(&self, q: V, accuracy: f64) -> Nearest {
        measure::nearest_sampled(self, q, 16 * (self.degree() + 1), accuracy)
    }
}

impl<V: Vector> ParamCurveBounds for Bezier<V> {
    /// Tight up to degree 3; the control polygon's box above.
    fn bounds(&self) -> (V, V) {
        Bezier::bounds(self)
    }
}

impl<V: Vector> ParamCurveFlatten for Bezier<V> {
    fn flatten(&self, tolerance: f64, out: &mut Vec<V>) {
        measure::flatten_bezier(self.points(), tolerance, out);
    }
}

// ---- rational Bezier ----

impl<V: Homogeneous> ParamCurve for RationalBezier<V> {
    type Point = V;
    fn eval(&self, t: f64) -> V {
        RationalBezier::eval(self, t)
    }
    fn subsegment(&self, t0: f64, t1: f64) -> Self {
        RationalBezier::subsegment(self, t0, t1)
    }
    fn subdivide(&self, t: f64) -> (Self, Self) {
        RationalBezier::subdivide(self, t.clamp(0.0, 1.0))
    }
}

impl<V: Homogeneous> ParamCurveDeriv for RationalBezier<V> {
    fn eval_derivative(&self, t: f64) -> V {
        RationalBezier::eval_derivative(self, t)
    }
    fn eval_second_derivative(&self, t: f64) -> V {
        RationalBezier::eval_second_derivative(self, t)
    }
}

impl<V: Homogeneous> ParamCurveArclen for RationalBezier<V> {}

impl<V: Homogeneous> ParamCurveNearest for RationalBezier<V> {
    fn nearest(&self, q: V, accuracy: f64) -> Nearest {
        measure::nearest_sampled(self, q, 16 * (self.degree() + 1), accuracy)
    }
}

impl<V: Homogeneous> ParamCurveBounds for RationalBezier<V> {
    /// The control polygon's box (convex hull property: the weights are positive).
    fn bounds(&self) -> (V, V) {
        measure::points_bounds(&self.points())
    }
}

impl<V: Homogeneous> ParamCurveFlatten for RationalBezier<V> {
    /// Halves the curve until each piece's control polygon is within `tolerance` of its
    /// chord (convex hull property).
    fn flatten(&self, tolerance: f64, out: &mut Vec<V>) {
        measure::flatten_rational(self, tolerance, out);
    }
}

// ---- B-spline and NURBS ----

/// `t` in [0, 1] to the spline's knot parameter (the domain's end exactly at `t = 1`).
fn knot_parameter<V: Homogeneous>(b: &BSpline<V>, t: f64) -> f64 {
    let (lo, hi) = b.domain();
    if t == 1.0 { hi } else { lo + (hi - lo) * t }
}

/// The spline's Bezier pieces as `(t0, t1, piece)` over [0, 1]; rational pieces for NURBS.
fn spline_spans<V: Homogeneous>(b: &BSpline<V>) -> Vec<(f64, f64, Piece<V>)> {
    let (lo, hi) = b.domain();
    let breaks = b.breakpoints();
    let last = breaks.len() - 1;
    let t: Vec<f64> = breaks
        .iter()
        .enumerate()
        .map(|(i, u)| match i {
            0 => 0.0,
            i if i == last => 1.0,
            _ => (u - lo) / (hi - lo),
        })
        .collect();
    let pieces: Vec<Piece<V>> = if b.is_rational() {
        b.rational_pieces()
            .into_iter()
            .map(Piece::Rational)
            .collect()
    } else {
        b.bezier_pieces().into_iter().map(Piece::Bezier).collect()
    };
    pieces
        .into_iter()
        .enumerate()
        .map(|(i, p)| (t[i], t[i + 1], p))
        .collect()
}

/// A B-spline's Bezier piece, polynomial or rational.
enum Piece<V: Homogeneous> {
    Bezier(Bezier<V>),
    Rational(RationalBezier<V>),
}

impl<V: Homogeneous> ParamCurve for BSpline<V> {
    type Point = V;
    fn eval(&self, t: f64) -> V {
        BSpline::eval(self, knot_parameter(self, t))
    }
    fn subsegment(&self, t0: f64, t1: f64) -> Self {
        let (a, b) = (t0.clamp(0.0, 1.0), t1.clamp(0.0, 1.0));
        BSpline::subsegment(self, knot_parameter(self, a), knot_parameter(self, b))
    }
}

impl<V: Homogeneous> ParamCurveDeriv for BSpline<V> {
    fn eval_derivative(&self, t: f64) -> V {
        let (lo, hi) = self.domain();
        BSpline::eval_derivative(self, knot_parameter(self, t)) * (hi - lo)
    }
    fn eval_second_derivative(&self, t: f64) -> V {
        let (lo, hi) = self.domain();
        let d = self.derivatives(knot_parameter(self, t), 2);
        d.get(2).copied().unwrap_or(V::ZERO) * ((hi - lo) * (hi - lo))
    }
}

impl<V: Homogeneous> ParamCurveArclen for BSpline<V> {
    /// Summed over the knot spans, so that no quadrature node straddles a knot.
    fn arclen_between(&self, t0: f64, t1: f64, accuracy: f64) -> f64 {
        let (lo, hi) = (t0.min(t1), t0.max(t1));
        let spans = spline_spans(self);
        let n = spans.len() as f64;
        spans
            .iter()
            .filter(|(a, b, _)| *b > lo && *a < hi)
            .map(|(a, b, piece)| {
                let (x, y) = (((lo - a) / (b - a)).max(0.0), ((hi - a) / (b - a)).min(1.0));
                match piece {
                    Piece::Bezier(p) => p.arclen_between(x, y, accuracy / n),
                    Piece::Rational(p) => p.arclen_between(x, y, accuracy / n),
                }
            })
            .sum()
    }
}

impl<V: Homogeneous> ParamCurveNearest for BSpline<V> {
    /// The nearest over the Bezier pieces.
    fn nearest(&self, q: V, accuracy: f64) -> Nearest {
        let mut best = Nearest {
            t: 0.0,
            distance: f64::INFINITY,
        };
        for (a, b, piece) in spline_spans(self) {
            let r = match &piece {
                Piece::Bezier(p) => p.nearest(q, accuracy),
                Piece::Rational(p) => p.nearest(q, accuracy),
            };
            if r.distance < best.distance {
                best = Nearest {
                    t: a + (b - a) * r.t,
                    distance: r.distance,
                };
            }
        }
        best
    }
}

impl<V: Homogeneous> ParamCurveBounds for BSpline<V> {
    /// The union of the Bezier pieces' control polygon boxes.
    fn bounds(&self) -> (V, V) {
        BSpline::bounds(self)
    }
}

impl<V: Homogeneous> ParamCurveFlatten for BSpline<V> {
    fn flatten(&self, tolerance: f64, out: &mut Vec<V>) {
        // Runs of rational pieces together: arcs of one circle flatten as one arc.
        let mut run: Vec<RationalBezier<V>> = Vec::new();
        for (_, _, piece) in spline_spans(self) {
            match piece {
                Piece::Bezier(p) => {
                    measure::flatten_rational_chain(&run, tolerance, out);
                    run.clear();
                    p.flatten(tolerance, out);
                }
                Piece::Rational(p) => run.push(p),
            }
        }
        measure::flatten_rational_chain(&run, tolerance, out);
    }
}

// ---- elliptical arc ----

impl ParamCurve for Arc {
    type Point = DVec3;
    fn eval(&self, t: f64) -> DVec3 {
        Arc::eval(self, t)
    }
    fn subsegment(&self, t0: f64, t1: f64) -> Self {
        Arc {
            start: self.start + self.sweep * t0,
            sweep: self.sweep * (t1 - t0),
            ..*self
        }
    }
}

impl ParamCurveDeriv for Arc {
    fn eval_derivative(&self, t: f64) -> DVec3 {
        Arc::eval_derivative(self, t)
    }
    fn eval_second_derivative(&self, t: f64) -> DVec3 {
        Arc::eval_second_derivative(self, t)
    }
}

impl ParamCurveArclen for Arc {
    /// Exact for circular arcs (radius times angle); the quadrature otherwise.
    fn arclen_between(&self, t0: f64, t1: f64, accuracy: f64) -> f64 {
        let (r, cross) = (self.u.length(), self.u.dot(self.v));
        if self.v.length() == r && cross.abs() <= 1e-15 * r * r {
            return r * (self.sweep * (t1 - t0)).abs();
        }
        measure::integrate(&|t| self.eval_derivative(t).length(), t0, t1, accuracy).abs()
    }
}

impl ParamCurveNearest for Arc {}

impl ParamCurveBounds for Arc {
    /// The tight box (the ellipse's extremes within the sweep).
    fn bounds(&self) -> (DVec3, DVec3) {
        measure::arc_bounds(self)
    }
}

impl ParamCurveFlatten for Arc {
    /// Equal angle steps, each chord within `sigma (1 - cos(step / 2))` of the arc, `sigma`
    /// the ellipse's largest stretch.
    fn flatten(&self, tolerance: f64, out: &mut Vec<DVec3>) {
        measure::flatten_arc(self, tolerance, out);
    }
}

// ---- the model's segment ----

impl ParamCurve for Segment {
    type Point = DVec3;
    fn eval(&self, t: f64) -> DVec3 {
        Segment::eval(self, t)
    }
    fn subsegment(&self, t0: f64, t1: f64) -> Self {
        match self {
            Segment::Line([a, b]) => Segment::Line([a.lerp_to(*b, t0), a.lerp_to(*b, t1)]),
            Segment::Bezier(b) => Segment::Bezier(b.subsegment(t0, t1)),
            Segment::Rational(r) => Segment::Rational(r.subsegment(t0, t1)),
            Segment::Arc(a) => Segment::Arc(ParamCurve::subsegment(a, t0, t1)),
            Segment::BSpline(b) => Segment::BSpline(ParamCurve::subsegment(b, t0, t1)),
        }
    }
}

impl ParamCurveDeriv for Segment {
    fn eval_derivative(&self, t: f64) -> DVec3 {
        Segment::eval_derivative(self, t)
    }
    fn eval_second_derivative(&self, t: f64) -> DVec3 {
        Segment::eval_second_derivative(self, t)
    }
}

impl ParamCurveArclen for Segment {
    fn arclen_between(&self, t0: f64, t1: f64, accuracy: f64) -> f64 {
        match self {
            Segment::Line([a, b]) => a.distance(*b) * (t1 - t0).abs(),
            Segment::Bezier(b) => b.arclen_between(t0, t1, accuracy),
            Segment::Rational(r) => r.arclen_between(t0, t1, accuracy),
            Segment::Arc(a) => a.arclen_between(t0, t1, accuracy),
            Segment::BSpline(b) => b.arclen_between(t0, t1, accuracy),
        }
    }
}

impl ParamCurveNearest for Segment {
    /// Exact for lines; see the trait for the curves.
    fn nearest(&self, q: DVec3, accuracy: f64) -> Nearest {
        match self {
            Segment::Line([a, b]) => {
                let d = *b - *a;
                let l2 = d.length_squared();
                let t = if l2 > 0.0 {
                    ((q - *a).dot(d) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                Nearest {
                    t,
                    distance: a.lerp_to(*b, t).distance(q),
                }
            }
            Segment::Bezier(b) => b.nearest(q, accuracy),
            Segment::Rational(r) => r.nearest(q, accuracy),
            Segment::Arc(a) => a.nearest(q, accuracy),
            Segment::BSpline(b) => b.nearest(q, accuracy),
        }
    }
}

impl ParamCurveBounds for Segment {
    /// See each kind's impl: tight for lines, arcs and Bezier curves up to degree 3.
    fn bounds(&self) -> (DVec3, DVec3) {
        match self {
            Segment::Line([a, b]) => (a.min(*b), a.max(*b)),
            Segment::Bezier(b) => ParamCurveBounds::bounds(b),
            Segment::Rational(r) => ParamCurveBounds::bounds(r),
            Segment::Arc(a) => ParamCurveBounds::bounds(a),
            Segment::BSpline(b) => ParamCurveBounds::bounds(b),
        }
    }
}

impl ParamCurveFlatten for Segment {
    fn flatten(&self, tolerance: f64, out: &mut Vec<DVec3>) {
        match self {
            Segment::Line([_, b]) => out.push(*b),
            Segment::Bezier(b) => ParamCurveFlatten::flatten(b, tolerance, out),
            Segment::Rational(r) => ParamCurveFlatten::flatten(r, tolerance, out),
            Segment::Arc(a) => ParamCurveFlatten::flatten(a, tolerance, out),
            Segment::BSpline(b) => ParamCurveFlatten::flatten(b, tolerance, out),
        }
    }
}
