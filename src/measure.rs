//! Layer 4: measures on segments and subpaths: arc length (adaptive Gauss-Legendre) and
//! its inverse, nearest point, bounds, and flattening to polylines within a guaranteed
//! tolerance.

use crate::bezier::{Bezier, CubicBez, RationalBezier};
use crate::curve::{
    Nearest, ParamCurveArclen, ParamCurveBounds, ParamCurveDeriv, ParamCurveFlatten,
    ParamCurveNearest,
};
use crate::path::{Arc, Segment, Subpath};
use crate::vector::{DVec2, DVec3, Homogeneous, Vector};

#[cfg(target_arch = "x86_64")]
mod arc4;
#[cfg(target_arch = "x86_64")]
mod plane;
#[cfg(target_arch = "x86_64")]
mod stream;

/// Gauss-Legendre nodes and weights on [-1, 1], 8 points (Abramowitz and Stegun, Handbook
/// of Mathematical Functions, table 25.4).
const GL8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

fn gauss<F: Fn(f64) -> f64>(f: &F, a: f64, b: f64) -> f64 {
    let (m, h) = ((a + b) / 2.0, (b - a) / 2.0);
    GL8.iter()
        .map(|(x, w)| w * (f(m - h * x) + f(m + h * x)))
        .sum::<f64>()
        * h
}

/// `\int_a^b f`, adaptively: an interval is accepted when the 8-point rule on it and on its
/// two halves agree within a quarter of its share of `accuracy`, after at least four
/// halvings. At most 2^24 leaves.
pub(crate) fn integrate<F: Fn(f64) -> f64>(f: &F, a: f64, b: f64, accuracy: f64) -> f64 {
    fn go<F: Fn(f64) -> f64>(f: &F, a: f64, b: f64, whole: f64, acc: f64, depth: u32) -> f64 {
        let m = (a + b) / 2.0;
        let (l, r) = (gauss(f, a, m), gauss(f, m, b));
        // At least 16 leaves, so that a cusp (a kink in the speed) cannot hide between two
        // estimates that agree by chance; then a quarter of the share as margin.
        let settled = depth >= 4 && (l + r - whole).abs() <= acc / 4.0;
        if depth >= 24 || settled || (l + r).is_nan() || (l + r).is_infinite() {
            // The halves are the better estimate.
            return l + r;
        }
        go(f, a, m, l, acc / 2.0, depth + 1) + go(f, m, b, r, acc / 2.0, depth + 1)
    }
    let whole = gauss(f, a, b);
    go(f, a, b, whole, accuracy.max(f64::MIN_POSITIVE), 0)
}

/// The arc length of curve `c` between parameters `t0` and `t1`, to within about
/// `accuracy` (absolute, in units of length): [`ParamCurveArclen::arclen_between`].
pub fn arc_length<C: ParamCurveArclen>(c: &C, t0: f64, t1: f64, accuracy: f64) -> f64 {
    c.arclen_between(t0, t1, accuracy)
}

/// The parameter `t` in [0, 1] at which the arc length from 0 reaches `length` (clamped to
/// the curve's length), to within about `accuracy` in length:
/// [`ParamCurveArclen::inv_arclen`].
pub fn parameter_at_length<C: ParamCurveArclen>(c: &C, length: f64, accuracy: f64) -> f64 {
    c.inv_arclen(length, accuracy)
}

/// Newton steps on `L(t) - length` with bisection as a safeguard: the default of
/// [`ParamCurveArclen::inv_arclen`].
pub(crate) fn inverse_arclen<C: ParamCurveArclen>(c: &C, length: f64, accuracy: f64) -> f64 {
    let total = c.arclen_between(0.0, 1.0, accuracy / 4.0);
    if length.is_nan() || length <= 0.0 || total == 0.0 {
        return 0.0;
    }
    if length >= total {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut t = length / total;
    for _ in 0..100 {
        let f = c.arclen_between(0.0, t, accuracy / 4.0) - length;
        if f.abs() <= accuracy {
            return t;
        }
        if f > 0.0 {
            hi = t;
        } else {
            lo = t;
        }
        let speed = c.eval_derivative(t).length();
        let newton = t - f / speed;
        t = if speed > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            (lo + hi) / 2.0
        };
    }
    t
}

/// The point of curve `c` nearest to `q`, as `(t, distance)`, refined to the last bit
/// ([`ParamCurveNearest::nearest`] with accuracy 0).
///
/// Exact for lines. For curves: the distance is minimized over `16 (degree + 1)` samples
/// of a Bezier or rational piece (64 for arcs and cubics), then refined by Newton's method
/// on `(P(t) - q) . P'(t) = 0` around the best samples, and compared with both end points.
/// A minimum narrower than the sample spacing can be missed; refine by splitting the curve
/// where that matters.
pub fn nearest<C: ParamCurveNearest>(c: &C, q: C::Point) -> (f64, f64) {
    let n = c.nearest(q, 0.0);
    (n.t, n.distance)
}

/// The nearest point over `n + 1` equally spaced samples, each local minimum refined by
/// Newton steps: the default of [`ParamCurveNearest::nearest`].
pub(crate) fn nearest_sampled<C: ParamCurveDeriv>(
    c: &C,
    q: C::Point,
    n: usize,
    accuracy: f64,
) -> Nearest {
    let dist = |t: f64| c.eval(t).distance(q);
    let mut best = (0.0, dist(0.0));
    let samples: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let t = k as f64 / n as f64;
            (t, dist(t))
        })
        .collect();
    for w in 0..=n {
        let (t, d) = samples[w];
        if d < best.1 {
            best = (t, d);
        }
        // Refine around local minima of the samples.
        let left = if w > 0 {
            samples[w - 1].1
        } else {
            f64::INFINITY
        };
        let right = if w < n {
            samples[w + 1].1
        } else {
            f64::INFINITY
        };
        if d <= left && d <= right {
            // From the sample and from both sides of it: at a cusp the sample's own
            // condition (P - q) . P' = 0 holds with P' = 0, and Newton would stay there.
            let h = 1.0 / n as f64;
            let (lo, hi) = ((t - h).max(0.0), (t + h).min(1.0));
            for start in [t, t - 0.5 * h, t + 0.5 * h] {
                let r = newton_nearest(c, q, start.clamp(lo, hi), (lo, hi), accuracy);
                if r.1 < best.1 {
                    best = r;
                }
            }
        }
    }
    Nearest {
        t: best.0,
        distance: best.1,
    }
}

fn newton_nearest<C: ParamCurveDeriv>(
    c: &C,
    q: C::Point,
    t0: f64,
    (lo, hi): (f64, f64),
    accuracy: f64,
) -> (f64, f64) {
    let mut t = t0;
    for _ in 0..32 {
        let p = c.eval(t) - q;
        let d1 = c.eval_derivative(t);
        let d2 = c.eval_second_derivative(t);
        let g = p.dot(d1);
        let dg = d1.dot(d1) + p.dot(d2);
        if dg <= 0.0 || !dg.is_finite() {
            break;
        }
        let next = (t - g / dg).clamp(lo, hi);
        let step = (next - t).abs();
        t = next;
        if step <= 1e-15 || step * d1.length() <= accuracy {
            break;
        }
    }
    (t, c.eval(t).distance(q))
}

/// An axis-aligned box `(min, max)` containing the curve: [`ParamCurveBounds::bounds`]
/// (for a [`Segment`]: exact for lines, arcs and Bezier curves up to degree 3; the control
/// polygon's box for higher degrees and for rational curves).
pub fn bounds<C: ParamCurveBounds>(c: &C) -> (C::Point, C::Point) {
    c.bounds()
}

/// The box of a list of points (the origin's for an empty list).
pub(crate) fn points_bounds<V: Vector>(p: &[V]) -> (V, V) {
    let first = p.first().copied().unwrap_or(V::ZERO);
    p.iter().fold((first, first), |(lo, hi), q| {
        (lo.min_by_coord(*q), hi.max_by_coord(*q))
    })
}

/// The Bezier pieces of a B-spline segment with the segment-parameter interval each covers;
/// `None` for the other kinds.
fn spline_parts(s: &Segment) -> Option<Vec<(f64, f64, Segment)>> {
    if !matches!(s, Segment::BSpline(_)) {
        return None;
    }
    let t = s.piece_parameters();
    Some(
        s.pieces()
            .into_iter()
            .enumerate()
            .map(|(i, p)| (t[i], t[i + 1], p))
            .collect(),
    )
}

pub(crate) fn arc_bounds(a: &Arc) -> (DVec3, DVec3) {
    let (p0, p1) = (a.eval(0.0), a.eval(1.0));
    let (mut lo, mut hi) = (p0.min(p1), p0.max(p1));
    let (start, len) = if a.sweep >= 0.0 {
        (a.start, a.sweep)
    } else {
        (a.start + a.sweep, -a.sweep)
    };
    if !(start.is_finite() && len.is_finite()) {
        // No angle to search: the box of the whole ellipse.
        let r = a.u.abs() + a.v.abs();
        return (lo.min(a.center - r), hi.max(a.center + r));
    }
    // Angles far from zero (an arc read with a start of 1e20 rad) would make the search
    // below step by less than an ulp, for ever: reduce the start to [0, 2 pi) and the
    // length to at most one turn. At most three extremes per axis are then visited.
    let start = start.rem_euclid(std::f64::consts::TAU);
    let end = start + len.min(std::f64::consts::TAU);
    for axis in 0..3 {
        // x(theta) = c + u cos(theta) + v sin(theta) is extreme where tan(theta) = v / u.
        let theta0 = a.v.coord(axis).atan2(a.u.coord(axis));
        let pi = std::f64::consts::PI;
        let mut k = ((start - theta0) / pi).ceil();
        while theta0 + k * pi <= end && k.is_finite() {
            let th = theta0 + k * pi;
            if th >= start {
                let (s, c) = th.sin_cos();
                let p = a.center + a.u * c + a.v * s;
                lo = lo.min(p);
                hi = hi.max(p);
            }
            k += 1.0;
            if k > ((end - theta0) / pi).floor() + 1.0 {
                break;
            }
        }
    }
    (lo, hi)
}

/// The distance from `p` to the segment from `a` to `b`.
fn distance_to_chord<V: Vector>(p: V, a: V, b: V) -> f64 {
    let d = b - a;
    let l2 = d.length_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a.lerp_to(b, t))
}

/// The distance from `p` to the polyline through `poly`: to the nearest point of its
/// segments (to its point, for one point; infinite for none). Exact up to rounding: each
/// segment's nearest point is the projection of `p` clamped to it.
///
/// ```
/// use batten::{measure::distance_to_polyline, DVec2};
/// let l = [DVec2::new(0.0, 0.0), DVec2::new(4.0, 0.0), DVec2::new(4.0, 3.0)];
/// assert_eq!(distance_to_polyline(DVec2::new(2.0, 1.0), &l), 1.0); // above the first leg
/// assert_eq!(distance_to_polyline(DVec2::new(7.0, 7.0), &l), 5.0); // beyond the last end
/// assert_eq!(distance_to_polyline(DVec2::new(1.0, 1.0), &l[..1]), 2f64.sqrt());
/// ```
pub fn distance_to_polyline<V: Vector>(p: V, poly: &[V]) -> f64 {
    match poly {
        [] => f64::INFINITY,
        [a] => p.distance(*a),
        _ => poly
            .windows(2)
            .map(|w| distance_to_chord(p, w[0], w[1]))
            .fold(f64::INFINITY, f64::min),
    }
}

/// The largest distance of a control polygon's interior points from its chord: by the
/// convex hull property, no point of the curve is farther from the chord.
/// A deviation bound `f` of control points (given the points and the factor they were
/// divided by), computed on the points scaled to at most 1 where their magnitude is beyond
/// 1e100 or below 1e-100: the bounds square coordinates, and at 1e300 a square is infinite
/// and a quotient by it zero, so an unscaled bound can be finite and wrong (a chord of a
/// curve that bends by 1e293 was accepted at a tolerance of 1e288). The bound scales with
/// the points. Infinite only for points that are not finite.
fn finite_deviation<V: Vector>(p: &[V], f: impl Fn(&[V], f64) -> f64) -> f64 {
    let s = p.iter().fold(0.0f64, |m, q| m.max(q.max_abs()));
    if (1e-100..=1e100).contains(&s) || s == 0.0 {
        return f(p, 1.0);
    }
    if !s.is_finite() {
        return f64::INFINITY;
    }
    let scaled: Vec<V> = p.iter().map(|q| *q * (1.0 / s)).collect();
    f(&scaled, s) * s
}

fn hull_deviation<V: Vector>(p: &[V]) -> f64 {
    let (a, b) = (p[0], p[p.len() - 1]);
    p[1..p.len() - 1]
        .iter()
        .map(|q| distance_to_chord(*q, a, b))
        .fold(0.0, f64::max)
}

/// An upper bound of the distance between a cubic piece and its chord, exact in 2D where
/// the control points project inside the chord.
///
/// The offset of `P(t)` from the chord line is `e(t) = 3t(1-t) ((1-t) e1 + t e2)`, with `e1`,
/// `e2` the offsets of the inner control points; in 2D they are signed scalars and the
/// maximum of this cubic is found from the roots of its derivative. In 3D the norms give
/// `|e(t)| <= 3t(1-t) ((1-t)|e1| + t|e2|)`, maximized the same way. Where a control point
/// projects outside the chord, or the chord is degenerate, the convex-hull bound is used.
/// A bound at or below `limit` may be returned without the exact maximum.
fn cubic_deviation<V: Vector>(p: &[V; 4], limit: f64) -> f64 {
    let c = p[3] - p[0];
    let l2 = c.length_squared();
    if !(l2 > 0.0) {
        return hull_deviation(p);
    }
    let (a, b) = (p[1] - p[0], p[2] - p[0]);
    let (s1, s2) = (a.dot(c), b.dot(c));
    if s1 < 0.0 || s1 > l2 || s2 < 0.0 || s2 > l2 {
        return hull_deviation(p);
    }
    let (d1, d2) = if V::DIM == 2 {
        let l = l2.sqrt();
        let cross = |v: V| (v.coord(0) * c.coord(1) - v.coord(1) * c.coord(0)) / l;
        (cross(a), cross(b))
    } else {
        let perp = |v: V, s: f64| (v - c * (s / l2)).length();
        (perp(a, s1), perp(b, s2))
    };
    // |f(t)| <= 3t(1-t) max(|d1|, |d2|) <= 3/4 max(|d1|, |d2|): exact when d1 = d2, and
    // cheap; the exact maximum is computed only when this bound is not enough.
    let quick = 0.75 * d1.abs().max(d2.abs());
    if quick <= limit {
        return quick;
    }
    // f(t) = 3t(1-t)((1-t) d1 + t d2) = A t^3 + B t^2 + C t, with
    // A = 3 (d1 - d2) ... expanded: f = 3 d1 t - 6 d1 t^2 + 3 d1 t^3 + 3 d2 t^2 - 3 d2 t^3.
    let (ca, cb, cc) = (3.0 * (d1 - d2), 3.0 * (d2 - 2.0 * d1), 3.0 * d1);
    let f = |t: f64| ((ca * t + cb) * t + cc) * t;
    // f'(t) = 3A t^2 + 2B t + C.
    let (qa, qb, qc) = (3.0 * ca, 2.0 * cb, cc);
    let mut best = f(0.5).abs();
    let mut consider = |t: f64| {
        if t > 0.0 && t < 1.0 {
            best = best.max(f(t).abs());
        }
    };
    if qa.abs() < 1e-300 {
        if qb != 0.0 {
            consider(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let q = -0.5 * (qb + qb.signum() * disc.sqrt());
            consider(q / qa);
            if q != 0.0 {
                consider(qc / q);
            }
        }
    }
    // Guard against rounding in the bound itself.
    best * (1.0 + 1e-12)
}

/// Largest of `|w1(u) - w2(u)| / 2` over [0, 1], rounded up, where `w1 = u(1-u)(2-u)/6` and
/// `w2 = u(1-u)(1+u)/6` are the chord-error weights of the two ends (see
/// [`flatten_cubic_planned`]): the maximum of `u(1-u)(1-2u)/6` is `sqrt(3)/108 = 0.016037...`
/// at `u = (3 - sqrt(3))/6`.
const END_WEIGHT_SPREAD: f64 = 0.008_019;

/// The most samples of the plan's chord density per cubic (half as many are tried first).
const PLAN_SAMPLES: usize = 32;

/// The plan's pieces per unit of the density's integral over `sqrt(8 tol)`: 5 % more than
/// the integral, so that few planned pieces fail their proof.
const PLAN_FACTOR: f64 = 1.05;

/// [`PLAN_FACTOR`] of the fine table, whose bins take the larger density of their two
/// edges (an upper bound where the density is monotonic within a bin), which leaves less to
/// insure: on the flatten bench's cubics at tolerance 0.001, 140,816 segments (144,124 with
/// midpoints and 1.05) and about 10 % less time (1.94-1.98x lyon against 2.16-2.19x).
const FINE_FACTOR: f64 = 1.01;

/// A cubic in power form, `P(t) = c0 + t (c1 + t (c2 + t c3))`, with `P''(t) = s0 + t s1`.
#[derive(Clone, Copy)]
struct Power<V> {
    c: [V; 4],
    s: [V; 2],
}

impl<V: Vector> Power<V> {
    fn new(cb: &CubicBez<V>) -> Self {
        let [p0, p1, p2, p3] = cb.points;
        let c2 = (p0 - p1 * 2.0 + p2) * 3.0;
        let c3 = p3 - p0 + (p1 - p2) * 3.0;
        Power {
            c: [p0, (p1 - p0) * 3.0, c2, c3],
            s: [c2 * 2.0, c3 * 6.0],
        }
    }
    #[inline(always)]
    fn node(&self, t: f64) -> Node<V> {
        let c = &self.c;
        Node {
            t,
            p: c[0] + (c[1] + (c[2] + c[3] * t) * t) * t,
            s: self.s[0] + self.s[1] * t,
        }
    }
}

/// A knot of the flattener: parameter, point and second derivative.
#[derive(Clone, Copy)]
struct Node<V> {
    t: f64,
    p: V,
    s: V,
}

/// `|D|` times the bound of [`flatten_cubic_planned`] on the offset across the chord `D`
/// per unit `h^2`: from the signed offsets `x_a`, `x_b` of the second derivatives across
/// `D` in 2D, from their sizes otherwise.
#[inline(always)]
fn across_bound<V: Vector>(sa: V, sb: V, d: V, dd: f64) -> f64 {
    let (sum, diff) = if V::DIM == 2 {
        let cross = |v: V| v.coord(0) * d.coord(1) - v.coord(1) * d.coord(0);
        let (xa, xb) = (cross(sa), cross(sb));
        ((xa + xb).abs(), (xa - xb).abs())
    } else {
        let size = |v: V| {
            let s = v.dot(d);
            (v.length_squared() * dd - s * s).max(0.0).sqrt()
        };
        let (xa, xb) = (size(sa), size(sb));
        (xa + xb, (xa - xb).abs())
    };
    sum * 0.0625 + END_WEIGHT_SPREAD * diff
}

/// Whether the chord between two nodes is proven within `tolerance` of the cubic between
/// them, both ways (see [`flatten_cubic_planned`]).
#[inline(always)]
fn chord_within<V: Vector>(a: &Node<V>, b: &Node<V>, tolerance: f64) -> bool {
    let d = b.p - a.p;
    let dd = d.length_squared();
    let h2 = (b.t - a.t) * (b.t - a.t);
    let across = h2 * across_bound(a.s, b.s, d, dd);
    let along = h2 * a.s.dot(d).abs().max(b.s.dot(d).abs());
    // The right side a normal number: where it underflows, so does the left, and 0 <= 0
    // would prove a chord of a curve 1e-24 tall whose chord is 1e-153 long.
    let room = tolerance * tolerance * dd;
    room >= f64::MIN_POSITIVE && across * across <= room && along <= 2.0 * dd
}

/// [`chord_within`] for the chord of a plane cubic (`S = s0 + s1 t`, `s` holding
/// `[s0x, s0y, s1x, s1y]`) from `(t_a, x_a, y_a)` to `(t_b, x_b, y_b)`, in the form of the
/// plane kernel (`plane::Kernel::group`) and of [`Batch::flush`] in the plane: `S`'s
/// offsets across `D` at the ends from `u = s0 x D` and `w = s1 x D`
/// (`x_a + x_b = 2u + (t_a + t_b) w`, `x_a - x_b = -h w`, `S` being affine), `S . D` at the
/// ends from `s0 . D + t (s1 . D)`. The same quantities in fewer operations, with fused
/// multiply-adds where `FUSED` (one rounding each) and otherwise each product rounded. The
/// plane batches check step 3 by [`lean`] first; a chord left open there is decided here.
#[inline(always)]
fn plane_within<const FUSED: bool>(
    s: [f64; 4],
    (ta, ax, ay): (f64, f64, f64),
    (tb, bx, by): (f64, f64, f64),
    tol2: f64,
) -> bool {
    let fma = |a: f64, b: f64, c: f64| if FUSED { a.mul_add(b, c) } else { a * b + c };
    let [s0x, s0y, s1x, s1y] = s;
    let (dx, dy) = (bx - ax, by - ay);
    let dd = fma(dx, dx, dy * dy);
    let h = tb - ta;
    let h2 = h * h;
    let (u, w) = (fma(s0x, dy, -(s0y * dx)), fma(s1x, dy, -(s1y * dx)));
    let (p, q) = (fma(s0x, dx, s0y * dy), fma(s1x, dx, s1y * dy));
    let sum = fma(ta + tb, w, u + u).abs();
    let diff = (h * w).abs();
    let across = h2 * fma(sum, 0.0625, END_WEIGHT_SPREAD * diff);
    let (la, lb) = (fma(ta, q, p).abs(), fma(tb, q, p).abs());
    let along = h2 * if la >= lb { la } else { lb };
    // As in chord_within: the right side a normal number, not an underflow.
    let room = tol2 * dd;
    (room >= f64::MIN_POSITIVE) & (across * across <= room) & (along <= dd + dd)
}

/// The constant of the plane batches' quick check of step 3 of [`flatten_cubic_planned`],
/// `h^4 lean <= |D|^2` with `|D|^2` a normal number: `max |S|^2 / 3.99` over `[0, 1]`
/// (`S` is affine, so `|S|` is largest at an end).
///
/// Step 3 asks `h^2 M <= 2 |D|`, `M` the larger of `|S . D| / |D|` at the chord's ends, at
/// most `max |S|`. The quick check gives `h^2 max |S| <= 1.9975 |D|`, so
/// `h^2 |S . D| <= 1.9975 |D|^2` at both ends, and the full check as computed
/// ([`plane_within`]'s `along <= 2 dd`) holds too: its roundings are some `1e-15` of these
/// terms (`|s0|, |s1| <= 2 max |S|`, `t` in `[0, 1]`; relative, with `|D|^2` normal),
/// against a margin of `1.25e-3`. So a chord that passes the quick check and the check
/// across passes [`plane_within`], and one that fails it is decided by [`plane_within`]:
/// the chords emitted are the full check's. The quick check takes 2 products where the
/// full one takes 7.
#[inline(always)]
fn lean<V: Vector>(pw: &Power<V>) -> f64 {
    let [s0, s1] = pw.s;
    s0.length_squared().max((s0 + s1).length_squared()) / 3.99
}

/// Whether the chord between two nodes is proven with step 3 of [`flatten_cubic_planned`]
/// in its exact form: the offset across `D` within `tolerance` (step 2), and
/// `s(t) = (P(t) - P(t_a)) . D` nondecreasing over the piece, so that it runs from 0 to
/// `|D|^2` without leaving that range (step 4 then holds as stated). `s' = P' . D` is a
/// quadratic, checked at the ends and at its vertex. For cubics planned as one piece, where
/// step 3's bound, which [`chord_within`] keeps cheap, can fail on a curve that runs along
/// its chord: a straight cubic with uneven handles was cut in two.
#[inline(never)]
fn chord_monotone<V: Vector>(pw: &Power<V>, a: &Node<V>, b: &Node<V>, tolerance: f64) -> bool {
    let d = b.p - a.p;
    let dd = d.length_squared();
    let h2 = (b.t - a.t) * (b.t - a.t);
    let across = h2 * across_bound(a.s, b.s, d, dd);
    let room = tolerance * tolerance * dd;
    if !(room >= f64::MIN_POSITIVE && across * across <= room) {
        return false;
    }
    let [_, c1, c2, c3] = pw.c;
    let (qa, qb, qc) = (3.0 * c3.dot(d), 2.0 * c2.dot(d), c1.dot(d));
    let q = |t: f64| (qa * t + qb) * t + qc;
    if !(q(a.t) >= 0.0 && q(b.t) >= 0.0) {
        return false;
    }
    // A minimum inside only where the parabola opens upwards; a touch of zero there is
    // refused, so that rounding cannot hide a curve that backs up.
    let vertex = -qb / (2.0 * qa);
    !(qa > 0.0 && vertex > a.t && vertex < b.t) || q(vertex) > 0.0
}

/// Emits the cubic between two nodes: the chord when [`chord_within`] proves it, else the
/// two halves (up to three times), else `k` equal steps proven by the parametric bound
/// `|P(t) - L(t)| <= (h^2 / 8) max(|S_a|, |S_b|)` (`L` the chord at the same parameter),
/// which holds without any condition on the chord.
fn refine<V: Vector>(
    pw: &Power<V>,
    a: Node<V>,
    b: Node<V>,
    tolerance: f64,
    depth: u32,
    out: &mut Vec<V>,
) {
    if chord_within(&a, &b, tolerance) {
        out.push(b.p);
        return;
    }
    split(pw, a, b, tolerance, depth, out);
}

/// [`split`] for a planned piece whose chord is known not to be proven, with the common
/// case first: a piece a few percent over the bound (the median of the failed pieces of the
/// flatten bench's cubics is 1.05 times the tolerance), whose two halves are proven at once.
/// The chords are [`split`]'s (the whole piece alone where the parametric bound proves it),
/// but the halves are tried before its step count is known, with no square root or
/// division on the way: 5-10 % less time at tolerance 0.001 on those cubics, where 2.7 % of
/// the planned pieces failed then (0.5 % since the fine plan takes its bins' edge maxima),
/// and the same output there bit for bit. Two differences in the
/// last bit are possible: where that bound takes exactly two steps, [`split`] puts the
/// midpoint at `t_a + h / 2`, not `(t_a + t_b) / 2`, and the bound is compared squared here
/// and by its square root there.
#[inline(always)]
fn halve<V: Vector>(pw: &Power<V>, a: Node<V>, b: Node<V>, tolerance: f64, out: &mut Vec<V>) {
    let m = pw.node(0.5 * (a.t + b.t));
    if chord_within(&a, &m, tolerance) && chord_within(&m, &b, tolerance) {
        // Where the parametric bound proves the whole piece (one step in split), its chord
        // alone: `h^2 max|S| <= 8 tol`, squared, to keep square roots off this path (the
        // right side a normal number, as in chord_within).
        let (h2, bound) = ((b.t - a.t) * (b.t - a.t), 64.0 * tolerance * tolerance);
        let whole = h2 * h2 * a.s.length_squared().max(b.s.length_squared()) <= bound
            && bound >= f64::MIN_POSITIVE;
        if !whole {
            out.push(m.p);
        }
        out.push(b.p);
        return;
    }
    split(pw, a, b, tolerance, 0, out);
}

/// The number of equal steps of the parametric bound `(h^2 / 8) max(|S_a|, |S_b|)` that
/// keep the piece between two nodes within `tolerance` (1 to 65,536).
#[inline(always)]
fn parametric_steps<V: Vector>(a: &Node<V>, b: &Node<V>, tolerance: f64) -> usize {
    let m = a.s.length_squared().max(b.s.length_squared()).sqrt();
    ((b.t - a.t) * (m / (8.0 * tolerance)).sqrt())
        .ceil()
        .clamp(1.0, 65_536.0) as usize
}

/// [`refine`] for a piece whose chord is known not to be proven: its halves are refined,
/// unless the parametric bound proves two steps or one (at a tolerance near the size of
/// the bend, where the chord fails only because the curve runs back along it), or the
/// piece has been halved three times.
fn split<V: Vector>(
    pw: &Power<V>,
    a: Node<V>,
    b: Node<V>,
    tolerance: f64,
    depth: u32,
    out: &mut Vec<V>,
) {
    let h = b.t - a.t;
    let k = parametric_steps(&a, &b, tolerance);
    if depth < 3 && k > 2 {
        let m = pw.node(0.5 * (a.t + b.t));
        refine(pw, a, m, tolerance, depth + 1, out);
        refine(pw, m, b, tolerance, depth + 1, out);
        return;
    }
    for i in 1..k {
        out.push(pw.node(a.t + h * i as f64 / k as f64).p);
    }
    out.push(b.p);
}

/// The plan of [`flatten_cubic_planned`]: fills `cum` (`n + 1` entries) with the
/// cumulative chord density of `n` bins ([`densities`]: `sqrt(|P''_perp|)`, and at the
/// midpoints the pieces that step 3 needs besides), sampled at their midpoints (or,
/// with `EDGES`, the larger of the samples at their two edges), and returns the number of
/// pieces, [`PLAN_FACTOR`] (or [`FINE_FACTOR`]) times the density's integral over
/// `sqrt(8 tol)`, at least 1.
#[inline(always)]
fn plan<V: Vector, const EDGES: bool>(pw: &Power<V>, cum: &mut [f64], tolerance: f64) -> usize {
    let n = cum.len() - 1;
    debug_assert!(n == PLAN_SAMPLES || n == PLAN_SAMPLES / 2);
    let inv = 1.0 / n as f64;
    // The pieces per unit of integral, apart from the samples (off their chain).
    let factor = if EDGES { FINE_FACTOR } else { PLAN_FACTOR };
    let scale = inv * factor / (8.0 * tolerance).sqrt();
    // The densities first (independent: their square roots overlap), then their sums.
    let mut g = [0.0f64; PLAN_SAMPLES];
    let root = if EDGES {
        let (e, root) = densities::<V, { PLAN_SAMPLES + 1 }, false>(pw, &SAMPLES_EDGES, tolerance);
        for (j, g) in g[..n].iter_mut().enumerate() {
            *g = e[j].max(e[j + 1]) as f64;
        }
        root
    } else {
        let (e, root) = densities::<V, { PLAN_SAMPLES / 2 }, true>(pw, &SAMPLES_MIDDLE, tolerance);
        for (g, &e) in g[..n].iter_mut().zip(&e) {
            *g = e as f64;
        }
        root
    };
    let scale = scale * root;
    // The running sums in blocks of four (`n` is 16 or 32): the sums within each block are
    // independent of the others, so the chain of dependent additions is 3 + n / 4 long, not
    // n (5 % less time at tolerance 0.1 on the flatten bench's cubics).
    debug_assert_eq!(n % 4, 0);
    let mut within = [0.0f64; PLAN_SAMPLES];
    for (w, g) in within[..n].chunks_exact_mut(4).zip(g[..n].chunks_exact(4)) {
        w[0] = g[0];
        w[1] = w[0] + g[1];
        w[2] = w[1] + g[2];
        w[3] = w[2] + g[3];
    }
    cum[0] = 0.0;
    let mut base = 0.0;
    for (c, w) in cum[1..]
        .chunks_exact_mut(4)
        .zip(within[..n].chunks_exact(4))
    {
        for (c, &w) in c.iter_mut().zip(w) {
            *c = base + w;
        }
        base += w[3];
    }
    piece_count((cum[n] * scale).ceil())
}

/// A plan's piece count from the whole number `pieces`: 1 to 65,536, and 1 where it is not
/// finite.
#[inline(always)]
fn piece_count(pieces: f64) -> usize {
    let pieces = if pieces.is_finite() {
        pieces.clamp(1.0, 65_536.0)
    } else {
        1.0
    };
    whole_index(pieces)
}

/// The parameters of the plan's density samples: the midpoints of 16 bins, and the edges
/// of 32.
const SAMPLES_MIDDLE: [f32; PLAN_SAMPLES / 2] = samples::<{ PLAN_SAMPLES / 2 }>(0.5);
const SAMPLES_EDGES: [f32; PLAN_SAMPLES + 1] = samples::<{ PLAN_SAMPLES + 1 }>(0.0);

/// `M` parameters `(j + offset) / n`, `n` the bins of the table they sample (16 for
/// midpoints, 32 for edges).
const fn samples<const M: usize>(offset: f32) -> [f32; M] {
    let n = if offset > 0.0 { M } else { M - 1 };
    let mut s = [0.0; M];
    let mut j = 0;
    while j < M {
        s[j] = (j as f32 + offset) / n as f32;
        j += 1;
    }
    s
}

/// The plan's chord density `sqrt(|P' x P''| / |P'|)` at the parameters `ts`, divided by
/// the root of a scale, and that root: computed in single precision on the derivatives
/// divided by their largest coefficient (so of size 1 or less, whatever the curve's), eight
/// samples per vector instruction, with square roots and divisions of a quarter the cost of
/// double precision ones. The plan only places cuts, which the proof checks, so its
/// rounding decides no bound. In dimensions over 2, `|P' x P''|^2` is summed over the pairs
/// of coordinates.
///
/// With `ALONG` (the coarse plan), each sample is at least the density of the pieces that
/// step 3 of the proof needs there ([`along_density`]), up to [`ALONG_BEND`] times the
/// sample's own density. Without it, the plan ignored step 3, and the pieces where the
/// curve slows down as it bends (near a cusp: `P'` small, `P''` along it) failed the proof
/// and were halved and cut again: on the flatten bench's cubics at tolerance 0.1, 5 % less
/// time with it (47.6 against 50.3 us, the best of 10 alternated runs of 3000) for 0.7 %
/// more segments (15,042 against 14,941). The fine plan, for 65 pieces and more, does
/// without it (at tolerance 0.001 the term changes no vertex of those cubics).
#[inline(always)]
fn densities<V: Vector, const M: usize, const ALONG: bool>(
    pw: &Power<V>,
    ts: &[f32; M],
    tolerance: f64,
) -> ([f32; M], f64) {
    let [_, c1, c2, c3] = pw.c;
    // P' = c1 + b t + c t^2, P'' = b + 2 c t.
    let (b, c) = (c2 * 2.0, c3 * 3.0);
    let m = c1.max_abs().max(b.max_abs()).max(c.max_abs());
    let inv = 1.0 / m;
    // A derivative of no size (a point), or one whose inverse overflows: densities of 0.
    let (inv, root) = if m > 0.0 && inv.is_finite() {
        (inv, m.sqrt())
    } else {
        (0.0, 0.0)
    };
    const D: usize = 4;
    let dim = V::DIM.min(D);
    let coefficients = |v: V| -> [f32; D] {
        core::array::from_fn(|k| {
            if k < dim {
                (v.coord(k) * inv) as f32
            } else {
                0.0
            }
        })
    };
    let (a0, a1, a2) = (coefficients(c1), coefficients(b), coefficients(c));
    // The step-3 density's scale and cap: `P''` at the ends, `a1` and `a1 + 2 a2`.
    let (kappa, cap) = if ALONG {
        let size = |v: &[f32; D]| (0..dim).fold(0.0f32, |s, k| s + v[k] * v[k]);
        let end: [f32; D] = core::array::from_fn(|k| a1[k] + 2.0 * a2[k]);
        (
            along_scale(tolerance, root),
            size(&a1).max(size(&end)).sqrt().sqrt(),
        )
    } else {
        (0.0, 0.0)
    };
    let mut g = [0.0f32; M];
    for (g, &t) in g.iter_mut().zip(ts) {
        let d1: [f32; D] = core::array::from_fn(|k| a0[k] + (a1[k] + a2[k] * t) * t);
        let d2: [f32; D] = core::array::from_fn(|k| a1[k] + 2.0 * a2[k] * t);
        let (mut s2, mut x2, mut dt) = (0.0f32, 0.0f32, 0.0f32);
        for k in 0..dim {
            s2 += d1[k] * d1[k];
            dt += d1[k] * d2[k];
            for l in k + 1..dim {
                let x = d1[k] * d2[l] - d1[l] * d2[k];
                x2 += x * x;
            }
        }
        let s2 = s2.max(f32::MIN_POSITIVE);
        *g = (x2 / s2).sqrt().sqrt();
        if ALONG {
            *g = g.max(along_density(dt, s2, kappa, cap).min(ALONG_BEND * *g));
        }
    }
    (g, root)
}

/// The density of the pieces that step 3 of [`flatten_cubic_planned`] needs, in the units
/// of [`densities`]: a piece of width `h` has `|D|` about `h |P'|`, and step 3 asks
/// `h^2 |P'' . D| / |D| <= 2 |D|`, about `h <= 2 |P'|^2 / |P' . P''|`; planned with half
/// that width (chords are shorter than `h |P'|` where the curve bends), that is
/// `|P' . P''| / |P'|^2` pieces per unit of `t`, times `kappa = sqrt(8 tol) / root`
/// ([`along_scale`]) in the densities' units. Half the width took 3 % less time than the
/// estimate itself on the flatten bench's cubics at tolerance 0.1 (the best of 10
/// alternated runs of 3000: 47.6 against 49.1 us, before the cap of [`ALONG_BEND`]), for
/// 0.8 % more segments (15,044 against 14,930). Capped by `cap`, the root of the largest
/// `|P''|` in the same units (where `P'` vanishes, at a cusp, the term grows without bound;
/// the pieces there are cut by the parametric bound of step 5 anyway), so that no sample
/// exceeds the bound on the densities that [`coarse_limit`] relies on. `dt` is `P' . P''`
/// and `s2` `|P'|^2` (at least `f32::MIN_POSITIVE`), in single precision; no operation
/// makes a NaN (the quotient is clamped before the product).
#[inline(always)]
fn along_density(dt: f32, s2: f32, kappa: f32, cap: f32) -> f32 {
    ((dt.abs() / s2).min(1e30) * kappa).min(cap)
}

/// The most that [`along_density`] raises a sample of the coarse plan's densities, as a
/// multiple of the sample: where the curve runs straight (the density across is 0), step 3
/// fails only by its bound's looseness, which the exact form of [`chord_monotone`] settles
/// for a cubic planned as one piece; a straight cubic with uneven handles stays one chord.
/// On the flatten bench's cubics at 0.1, 8 took 1.8 % more time than no cap, 2 took 3.5 %
/// more (the best of 6 alternated runs of 3000: 49.1, 49.9 against 48.2 us).
const ALONG_BEND: f32 = 8.0;

/// The scale of [`along_density`] for a plan at `tolerance` whose densities are divided by
/// `root`: `sqrt(8 tol) / root`, at most `1e8` (so that its products stay finite).
#[inline(always)]
fn along_scale(tolerance: f64, root: f64) -> f32 {
    ((8.0 * tolerance).sqrt() / root).min(1e8) as f32
}

/// Flattens a cubic (quadratics come here elevated) in two steps, a plan and a proof.
///
/// **Plan.** A chord of parameter width `h` at `t` deviates by about `|S_perp(t)| h^2 / 8`
/// (`S = P''`, `S_perp` its part across the tangent), so the number of chords needed is about
/// `integral sqrt(|S_perp| / (8 tol)) dt`, and spreading the cut points evenly in that
/// integral puts them where the curve bends. The density is sampled at the midpoints of 16
/// bins, each sample raised to the pieces that step 3 below needs where the curve slows
/// down as it bends ([`along_density`]), and 5 % more pieces than the integral are taken. Where that plans more than 64
/// pieces, or where `1.05 sqrt(max |S| / (8 tol))`, a bound on the count, allows more, the
/// plan has 32 bins instead, each taking the larger density of its two edges, and 1 % more
/// pieces than that integral. The plan only places the cuts: the proof below does not rely
/// on it.
///
/// **Proof.** Every planned piece `[t_a, t_b]` (`h = t_b - t_a`, chord `D = P(t_b) - P(t_a)`)
/// is emitted as its chord only when a bound proves it within the tolerance; otherwise it
/// is halved (three times at most) and then cut into steps proven by the parametric bound
/// of step 5 (at once where that bound takes one step or two). The bound, for a polynomial
/// `P` whose second derivative `S` is affine in `t` (a cubic's):
///
/// 1. Let `g(t)` be the offset of `P(t) - P(t_a)` across `D` (a scalar in 2D, the part
///    perpendicular to `D` otherwise). `g(t_a) = g(t_b) = 0` and `g'' = S_perp` is affine,
///    so with `u = (t - t_a) / h`, `g = -h^2 (x_a w1(u) + x_b w2(u))` exactly, where `x_a`,
///    `x_b` are `S`'s offsets across `D` at the ends and `w1 = u(1-u)(2-u)/6`,
///    `w2 = u(1-u)(1+u)/6` are the solutions of `w'' = 1 - u` and `w'' = u` vanishing at 0
///    and 1 (in 3D the norm of an affine vector is convex, which makes this an upper bound
///    with `|x_a|`, `|x_b|`).
/// 2. Writing `x_a w1 + x_b w2 = (x_a + x_b)/2 (w1 + w2) + (x_a - x_b)/2 (w1 - w2)` with
///    `max (w1 + w2) = 1/8` and `max |w1 - w2| = sqrt(3)/108`:
///    `|g| <= h^2 (|x_a + x_b| / 16 + 0.008019 |x_a - x_b|)`. In 2D the signs count, so the
///    bound is tight at inflections too.
/// 3. Along `D`, `s(t) = (P(t) - P(t_a)) . D/|D|` differs from its linear part
///    `u |D|` by at most `h^2 u (1-u) M / 2` (the same argument, `M` the larger of
///    `|S . D/|D||` at the ends), so `s` stays within `[0, |D|]` when
///    `h^2 M <= 2 |D|`.
/// 4. Then every curve point projects onto the chord inside it, at the distance `|g|`; and
///    `s` runs continuously from 0 to `|D|`, so every chord point has a curve point with the
///    same projection, at the distance `|g|`. The Hausdorff distance both ways is at most
///    the bound of step 2; the check is `bound <= tol` with `|D| > 0` and step 3's
///    condition, all in products (no square roots). A cubic planned as one piece (straight,
///    or nearly) that fails step 3's bound gets step 3 in its exact form: `s` nondecreasing
///    ([`chord_monotone`]), so that a straight cubic with uneven handles is its chord.
/// 5. The parametric bound, for the steps a failing piece is cut into (cusps, where step 3
///    cannot hold): `|P(t) - L(t)| <= (h^2 / 8) max(|S_a|, |S_b|)` for `L` the chord at the
///    same parameter (the interpolation error of a linear interpolant), which holds both ways
///    without conditions.
///
/// The pieces are proven a [`Batch`] at a time: the cut points of the plan into an array,
/// the nodes evaluated over it, the chords checked over it, each pass free of branches. In
/// the plane, step 3 is checked there first by a quicker sufficient condition ([`lean`]),
/// and the few chords it leaves open by the full one, so that the chords proven are the
/// same. With AVX2 (and with the same code compiled for AVX-512 where the processor has
/// it: [`flatten_cubic_avx512`]), a plane cubic of at most [`BATCH`] pieces in the 16-bin
/// plan goes to [`plane::flatten`] instead: the same densities and the same bound, with the
/// cuts found by a binary search in single precision (so they can differ from the portable
/// ones in their last bits) and the chords proven in registers.
///
/// The tests check the result against exact measures, both ways, on random and on
/// adversarial cubics (cusps, loops, curves that double back along their chord). Magnitudes
/// beyond `[1e-100, 1e100]`, where the products overflow or underflow, go to the scaled
/// exact path ([`flatten_piece`]).
#[inline(always)]
fn flatten_cubic_planned<V: Vector>(cb: &CubicBez<V>, tolerance: f64, out: &mut Vec<V>) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        if has_avx512() {
            // SAFETY: the processor has AVX2, FMA, AVX-512F and AVX-512VL (detected just
            // above), the only features that `flatten_cubic_avx512` is compiled for.
            return unsafe { flatten_cubic_avx512(cb, tolerance, out) };
        }
        // SAFETY: the processor has AVX2 and FMA (detected just above), the only features
        // that `flatten_cubic_avx2` is compiled for.
        return unsafe { flatten_cubic_avx2(cb, tolerance, out) };
    }
    flatten_cubic_body::<V, false>(cb, tolerance, out)
}

/// [`flatten_cubic_planned`] compiled for AVX2 and FMA, which computes four pieces per vector
/// instruction in the plan and the batches: 9 % less time than the SSE2 build at tolerance
/// 0.1 and 11 % at 0.001 on the flatten bench's cubics (the best of 200 runs of each, in one
/// process). Plane cubics are evaluated and proven with fused multiply-adds, in
/// [`plane::flatten`] and in the batches (the same bound; 8.6 % fewer instructions per cubic
/// at 0.001 than unfused), so their vertices differ from the portable build's in the last
/// bits, as do the cuts of [`plane::flatten`]; in 3 or 4 coordinates the output is the
/// portable build's, bit for bit (the compiler fuses nothing that is not written fused).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn flatten_cubic_avx2<V: Vector>(cb: &CubicBez<V>, tolerance: f64, out: &mut Vec<V>) {
    flatten_cubic_body::<V, true>(cb, tolerance, out)
}

/// [`flatten_cubic_avx2`] compiled for AVX-512F and AVX-512VL as well, where the processor
/// has them: the same code, whose loops over a batch the compiler turns into vectors of
/// eight lanes, and whose AVX2 vectors it keeps in 32 registers, not 16. The vertices are
/// the AVX2 build's, bit for bit (the tests compare them): the operations are the same,
/// lane by lane, and nothing more is fused. On the flatten bench's cubics, on a 2-core AMD
/// EPYC with AVX-512 (family 26), 2.6 % less time than the AVX2 build at tolerance 0.1 and
/// 3.5 % at 0.001 (the best of 2000 runs, the two builds alternated six times); a kernel
/// written for vectors of eight lanes (sixteen cuts, eight chords per instruction) was no
/// faster than the AVX2 one there.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
fn flatten_cubic_avx512<V: Vector>(cb: &CubicBez<V>, tolerance: f64, out: &mut Vec<V>) {
    flatten_cubic_body::<V, true>(cb, tolerance, out)
}

/// Whether the processor has AVX-512F and AVX-512VL, for the builds of the flattener that
/// use them ([`flatten_cubic_avx512`], `plane::flatten_block_avx512`) where it also has
/// AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[inline]
fn has_avx512() -> bool {
    std::arch::is_x86_feature_detected!("avx512f")
        && std::arch::is_x86_feature_detected!("avx512vl")
        && std::arch::is_x86_feature_detected!("popcnt")
}

/// The largest `max |S|^2` for which the plan's count of pieces can fit the coarse table (at
/// most four per bin): the count is at most `upper = PLAN_FACTOR sqrt(max |S| / (8 tol))`
/// (see [`flatten_cubic_body`]), and `upper <= 64` where `max |S|^2` is at most
/// `(8 tol (64 / PLAN_FACTOR)^2)^2`, compared so without square roots (up to roundings: it
/// only chooses the table).
#[inline(always)]
fn coarse_limit(tolerance: f64) -> f64 {
    let per = (4 * PLAN_SAMPLES / 2) as f64 / PLAN_FACTOR;
    let limit = 8.0 * tolerance * per * per;
    limit * limit
}

/// The body of [`flatten_cubic_planned`]; with `AVX2` (only from [`flatten_cubic_avx2`]),
/// plane curves of few pieces go to [`plane::flatten`].
#[inline(always)]
fn flatten_cubic_body<V: Vector, const AVX2: bool>(
    cb: &CubicBez<V>,
    tolerance: f64,
    out: &mut Vec<V>,
) {
    let m = cb.points.iter().fold(0.0f64, |m, q| m.max(q.max_abs()));
    if !(1e-100..=1e100).contains(&m) || !(tolerance >= 1e-200) {
        // Squares of such magnitudes overflow or underflow: the scaled exact path.
        return flatten_cubic(cb, 0.0, 1.0, tolerance, out);
    }
    let pw = Power::new(cb);
    let mut cum = [0.0f64; PLAN_SAMPLES + 1];
    // More than four pieces per bin of the coarse table: the fine one places them better.
    // The plan takes at most `upper = PLAN_FACTOR sqrt(max |S| / (8 tol))` pieces (a
    // density sample is at most the root of the largest |S|, which S, affine, takes at an
    // end), so where `upper` allows more than the coarse table holds ([`coarse_limit`]),
    // the fine one is planned at once: 4 % less time at tolerance 0.001 on the flatten
    // bench's cubics, where nearly every cubic planned both.
    let coarse = PLAN_SAMPLES / 2;
    let s2_max = pw.s[0]
        .length_squared()
        .max((pw.s[0] + pw.s[1]).length_squared());
    let mut first = None;
    if s2_max <= coarse_limit(tolerance) {
        #[cfg(target_arch = "x86_64")]
        if AVX2 && V::DIM == 2 {
            // SAFETY: `AVX2` is true only in `flatten_cubic_avx2`, which runs only where the
            // processor has AVX2 and FMA, the features `plane::flatten` is compiled for.
            match unsafe { plane::flatten(&pw, cb.points[3], tolerance, &mut cum, out) } {
                plane::Outcome::Done => return,
                plane::Outcome::Planned(pieces) => first = Some(pieces),
                plane::Outcome::Refused => {}
            }
        }
        if first.is_none() {
            first = Some(plan::<V, false>(&pw, &mut cum[..=coarse], tolerance));
        }
    }
    let (n, pieces) = match first {
        Some(pieces) if pieces <= 4 * coarse => (coarse, pieces),
        _ => (PLAN_SAMPLES, plan::<V, true>(&pw, &mut cum, tolerance)),
    };
    if pieces == 1 {
        // A straight cubic, or nearly: its chord where the exact form of step 3 proves it.
        let a = Node {
            t: 0.0,
            p: cb.points[0],
            s: pw.s[0],
        };
        let b = Node {
            t: 1.0,
            p: cb.points[3],
            s: pw.s[0] + pw.s[1],
        };
        if chord_within(&a, &b, tolerance) || chord_monotone(&pw, &a, &b, tolerance) {
            return out.push(b.p);
        }
    }
    out.reserve(pieces);
    // A coordinate array per dimension, two for curves in the plane: less to clear.
    if V::DIM <= 2 {
        proofs::<V, 2, AVX2>(&pw, &cum[..=n], pieces, tolerance, cb, out);
    } else {
        proofs::<V, 4, AVX2>(&pw, &cum[..=n], pieces, tolerance, cb, out);
    }
}

/// [`prove`] with the table of `cum` (16 bins or 32) and a [`Batch`] of `R` coordinate
/// arrays; `FMA` where the build has fused multiply-adds ([`flatten_cubic_avx2`]'s).
#[inline(always)]
fn proofs<V: Vector, const R: usize, const FMA: bool>(
    pw: &Power<V>,
    cum: &[f64],
    pieces: usize,
    tolerance: f64,
    cb: &CubicBez<V>,
    out: &mut Vec<V>,
) {
    let mut batch = Batch::<R>::new(cb.points[0]);
    let end = cb.points[3];
    if cum.len() <= PLAN_SAMPLES / 2 + 1 {
        prove::<V, 4, 16, R, FMA>(pw, cum, pieces, tolerance, end, &mut batch, out);
    } else {
        prove::<V, 8, 32, R, FMA>(pw, cum, pieces, tolerance, end, &mut batch, out);
    }
}

/// Places the cuts of a plan ([`Cuts`]) a batch at a time, and proves each batch
/// ([`Batch::flush`]), the last one joined by the cubic's end point `end`.
#[inline(always)]
fn prove<V: Vector, const K: usize, const N: usize, const R: usize, const FMA: bool>(
    pw: &Power<V>,
    cum: &[f64],
    pieces: usize,
    tolerance: f64,
    end: V,
    batch: &mut Batch<R>,
    out: &mut Vec<V>,
) {
    let mut cuts = Cuts::<K, N>::new(cum, pieces);
    if N <= PLAN_SAMPLES / 2 && cuts.narrow {
        // One batch, no bin of more than `K` cuts: every bin written at its place at once.
        cuts.fill_once(&mut batch.t);
        batch.t[pieces] = 1.0;
        batch.len = pieces;
        return batch.flush::<V, FMA, false>(pw, tolerance, Some(end), out);
    }
    loop {
        let n = cuts.fill(&mut batch.t);
        if n < BATCH {
            // The last batch, which the end joins.
            batch.t[n + 1] = 1.0;
            batch.len = n + 1;
            return batch.flush::<V, FMA, false>(pw, tolerance, Some(end), out);
        }
        batch.len = n;
        batch.flush::<V, FMA, true>(pw, tolerance, None, out);
        // The cuts placed past the batch move to its start.
        for l in 0..SLACK {
            batch.t[1 + l] = batch.t[1 + BATCH + l];
        }
    }
}

/// Room in [`Batch::t`] past a batch, for the writes of [`Cuts::fill`].
const SLACK: usize = 8;

/// The cuts of a cubic's plan, bin by bin: the cuts of [`spread`], placed without a search.
///
/// `cum` holds the cumulative density at the ends of `n` bins of width `1 / n`, and cut `i`
/// (of `pieces`) lies where it reaches `i / pieces` of the total, linearly within its bin
/// and clamped to it (so the cuts never decrease). Bin `j` takes the cuts up to
/// `floor(pieces cum[j + 1] / total)` (the last bin all the rest), and its cuts are
/// `first_j + k step_j`, clamped to the bin: the counts, first cuts and steps are computed
/// once per curve, over all bins at once. The cuts of a bin are written `K` at a time
/// whatever their number (a fixed loop that the compiler computes four per vector
/// instruction), the writes past them overwritten by the next bin's, so a bin of up to `K`
/// cuts takes no branch that depends on the data, where [`Spread`] tests every cut against
/// its bin's end. `N` is the most bins (16 with `K = 4`, 32 with `K = 8`): the arrays sized
/// to it, so a curve of 16 bins clears and computes no more (3 % less time at tolerance 0.1
/// than with every curve's arrays sized for 32).
struct Cuts<const K: usize, const N: usize> {
    /// The number of bins, `N`.
    n: usize,
    /// The cuts of each bin not yet placed (all of them, but in a bin of more than `K`).
    count: [usize; N],
    /// Each bin's next cut and the step between its cuts, unclamped.
    first: [f64; N],
    step: [f64; N],
    /// The bin being placed.
    j: usize,
    /// Cuts already placed at the start of the batch (moved there from past its end).
    carry: usize,
    /// Whether [`Cuts::fill_once`] places all the cuts: a 16-bin table whose cuts fit one
    /// batch, no bin holding more than `K` of them.
    narrow: bool,
}

/// `x` as an index, exact for the whole numbers in `[0, 2^52)` (larger ones and negative
/// ones wrap, but stay below 2^52): adding `2^52` puts a whole number into the low bits of
/// the sum's mantissa. Two instructions, where `as usize` takes a dozen to saturate.
#[inline(always)]
fn whole_index(x: f64) -> usize {
    ((x + 4_503_599_627_370_496.0).to_bits() & ((1 << 52) - 1)) as usize
}

/// The lower (or upper) edges of `N` bins of `[0, 1]`: bin `j` spans `j / N` to `(j + 1) / N`,
/// the last one to 1 exactly.
const fn bin_edges<const N: usize>(upper: bool) -> [f64; N] {
    let width = 1.0 / N as f64;
    let mut e = [0.0; N];
    let mut j = 0;
    while j < N {
        e[j] = match (upper, j + 1 < N) {
            (false, _) => j as f64 * width,
            (true, true) => (j + 1) as f64 * width,
            (true, false) => 1.0,
        };
        j += 1;
    }
    e
}

impl<const K: usize, const N: usize> Cuts<K, N> {
    /// The bins' edges, constants: bin `j` spans `LO[j]..HI[j]`.
    const LO: [f64; N] = bin_edges::<N>(false);
    const HI: [f64; N] = bin_edges::<N>(true);

    /// The cuts of `pieces` pieces over the table `cum` of `N` bins (`N + 1` sums).
    #[inline(always)]
    fn new(cum: &[f64], pieces: usize) -> Self {
        debug_assert_eq!(cum.len(), N + 1);
        let n = N;
        let width = 1.0 / n as f64;
        let mut c = Cuts {
            n,
            count: [0; N],
            first: [0.0; N],
            step: [0.0; N],
            j: 0,
            carry: 0,
            narrow: false,
        };
        // One piece (no cut) needs no case of its own: every bin's count is 0.
        let total = cum[n];
        let (whole, per, gap) = (
            pieces as f64 - 1.0,
            pieces as f64 / total,
            total / pieces as f64,
        );
        // The index of the last cut in each bin: monotonic, as the sums are.
        let mut last = [whole; N];
        for (l, &s) in last[..n - 1].iter_mut().zip(&cum[1..n]) {
            let f = (s * per).floor();
            *l = if f < whole { f } else { whole };
        }
        let mut before = [0.0; N];
        before[1..n].copy_from_slice(&last[..n - 1]);
        for j in 0..n {
            let (lo, hi) = (cum[j], cum[j + 1]);
            let rate = if hi > lo { width / (hi - lo) } else { 0.0 };
            let next = before[j] + 1.0;
            c.first[j] = Self::LO[j] + (next * gap - lo) * rate;
            c.step[j] = gap * rate;
            c.count[j] = whole_index(last[j] - before[j]).min(pieces);
        }
        // The largest count without a branch per bin; the fine table (more than 64
        // pieces) never fits one batch, so it is not tested.
        let widest = c.count.iter().fold(0, |m, &k| m.max(k));
        c.narrow = N <= PLAN_SAMPLES / 2 && pieces <= BATCH && widest <= K;
        c
    }

    /// The `K` cuts of bin `j` from `first` on, each clamped to the bin.
    #[inline(always)]
    fn lanes(&self, j: usize, first: f64) -> [f64; K] {
        let (step, lo, hi) = (self.step[j], Self::LO[j], Self::HI[j]);
        core::array::from_fn(|l| {
            let x = first + l as f64 * step;
            let x = if x > lo { x } else { lo };
            if x < hi { x } else { hi }
        })
    }

    /// Places all the cuts in `t[1..]`, where they fit in one batch and no bin has more than
    /// `K` ([`Cuts::narrow`]): each bin's `K` lanes written after the cuts of the bins before
    /// it, the lanes past its cuts overwritten by the next bins', with no branch.
    #[inline(always)]
    fn fill_once(&self, t: &mut [f64; BATCH + 1 + SLACK]) {
        const { assert!(K <= SLACK) };
        let mut at = 0;
        for j in 0..N {
            let lanes = self.lanes(j, self.first[j]);
            // At most `BATCH - 1` cuts in all, so `at` stays below `BATCH`.
            let i = 1 + (at & (BATCH - 1));
            t[i..i + K].copy_from_slice(&lanes);
            at += self.count[j];
        }
    }

    /// Places the next cuts in `t[1..]` (after the ones carried there) and returns how many
    /// of them are in `t[1..=BATCH]`, fewer than [`BATCH`] when all are out; the ones past
    /// it are carried.
    #[inline(always)]
    fn fill(&mut self, t: &mut [f64; BATCH + 1 + SLACK]) -> usize {
        // A write of `K` from below the batch's end fits in the slack.
        const { assert!(K <= SLACK) };
        let mut pos = self.carry;
        while pos < BATCH && self.j < self.n {
            let j = self.j.min(N - 1);
            let (first, step) = (self.first[j], self.step[j]);
            let lanes = self.lanes(j, first);
            if let Some(dst) = t.get_mut(1 + pos..1 + pos + K) {
                dst.copy_from_slice(&lanes);
            }
            let left = self.count[j];
            if left > K {
                self.count[j] = left - K;
                self.first[j] = first + K as f64 * step;
                pos += K;
            } else {
                self.j += 1;
                pos += left;
            }
        }
        self.carry = pos.saturating_sub(BATCH);
        pos.min(BATCH)
    }
}

/// Planned pieces proven at a time (see [`Batch`]): a batch whose pieces are all proven is
/// copied out at once, so the size follows how rarely a planned piece fails. 64 (0.5 % of
/// the planned pieces of the flatten bench's cubics fail at tolerance 0.001, 2.8 % at 0.1):
/// against 32, in one criterion run on a 2-core AMD EPYC, 5.7 % less time at 0.001 (367 us
/// against 396, lyon 348 in both), the same ratio to lyon at 0.1; 16 had taken 10-20 % more
/// time than 32 at 0.001. A power of two ([`Cuts::fill_once`] wraps its write position with
/// it).
const BATCH: usize = 64;

/// The planned nodes of a cubic, a batch at a time, a coordinate per array: the points are
/// evaluated in one pass over the parameters and the chords are checked in another (the
/// second derivatives recomputed from the parameters there), both without branches, so
/// that the compiler computes two pieces per vector instruction (four with AVX2). In the
/// plane, the check is [`chord_within`]'s bound in the form of the plane kernel
/// (`plane::Kernel::group`), fused where the build has FMA. Node 0 is the last node of
/// the previous batch (or the start). Small, since it is filled anew for every cubic.
struct Batch<const R: usize> {
    /// Nodes `1..=len` are waiting to be proven.
    len: usize,
    t: [f64; BATCH + 1 + SLACK],
    /// A coordinate per array: `R` of them (2 or 4), at least the points' dimension where
    /// that is 4 or less.
    p: [[f64; BATCH + 1]; R],
}

impl<const R: usize> Batch<R> {
    fn new<V: Vector>(start: V) -> Self {
        const { assert!(R >= 2) };
        let mut b = Batch {
            len: 0,
            t: [0.0; BATCH + 1 + SLACK],
            p: [[0.0; BATCH + 1]; R],
        };
        for k in 0..V::DIM.min(R) {
            b.p[k][0] = start.coord(k);
        }
        b
    }

    fn node<V: Vector>(&self, pw: &Power<V>, i: usize) -> Node<V> {
        let t = self.t[i];
        Node {
            t,
            p: V::from_fn(|k| self.p[k][i]),
            s: pw.s[0] + pw.s[1] * t,
        }
    }

    /// Evaluates the queued nodes (the last one at `end` where that is given: the cubic's
    /// end point, exactly), emits each chord that [`chord_within`] proves (and [`refine`]s
    /// the others), and keeps the last node as node 0. Points of more than four
    /// coordinates go node by node. `FULL` for a batch of [`BATCH`] nodes (so its loops have
    /// a fixed length).
    #[inline(always)]
    fn flush<V: Vector, const FMA: bool, const FULL: bool>(
        &mut self,
        pw: &Power<V>,
        tolerance: f64,
        end: Option<V>,
        out: &mut Vec<V>,
    ) {
        debug_assert!(!FULL || self.len == BATCH);
        let n = if FULL { BATCH } else { self.len };
        if n == 0 {
            return;
        }
        if V::DIM > R {
            let mut a = pw.node(self.t[0]);
            for i in 1..=n {
                let mut b = pw.node(self.t[i]);
                if let (Some(e), true) = (end, i == n) {
                    b.p = e;
                }
                refine(pw, a, b, tolerance, 0, out);
                a = b;
            }
            self.t[0] = self.t[n];
            self.len = 0;
            return;
        }
        // In the plane with FMA, the plane kernel's form: fused multiply-adds (one rounding).
        let fused = FMA && V::DIM == 2;
        let fma = |a: f64, b: f64, c: f64| if fused { a.mul_add(b, c) } else { a * b + c };
        let ts = &self.t[1..=n];
        for k in 0..V::DIM {
            let [c0, c1, c2, c3] = pw.c.map(|c| c.coord(k));
            for (p, &t) in self.p[k][1..=n].iter_mut().zip(ts) {
                // Unfused, the operations of `c0 + (c1 + (c2 + c3 t) t) t` in their order.
                *p = fma(fma(fma(c3, t, c2), t, c1), t, c0);
            }
            if let Some(e) = end {
                self.p[k][n] = e.coord(k);
            }
        }
        // Per chord, all ones where proven: masks, which a vector compare writes as is.
        let mut ok = [0u64; BATCH];
        // In the plane: S's coefficients as plane_within takes them.
        let [s0, s1] = pw.s;
        let s = [s0.coord(0), s0.coord(1), s1.coord(0), s1.coord(1)];
        let tol2 = tolerance * tolerance;
        if V::DIM == 2 {
            // chord_within's bound across in the plane kernel's form ([`plane_within`]), a
            // coordinate per array, and step 3 by the quick check of [`lean`].
            let (px, py) = (&self.p[0], &self.p[1]);
            let [s0x, s0y, s1x, s1y] = s;
            let lean = lean(pw);
            for (i, ok) in ok[..n].iter_mut().enumerate() {
                let (ta, tb) = (self.t[i], self.t[i + 1]);
                let (dx, dy) = (px[i + 1] - px[i], py[i + 1] - py[i]);
                let dd = fma(dx, dx, dy * dy);
                let h = tb - ta;
                let h2 = h * h;
                let (u, w) = (fma(s0x, dy, -(s0y * dx)), fma(s1x, dy, -(s1y * dx)));
                let sum = fma(ta + tb, w, u + u).abs();
                let diff = (h * w).abs();
                let across = h2 * fma(sum, 0.0625, END_WEIGHT_SPREAD * diff);
                let room = tol2 * dd;
                let quick = h2 * h2 * lean;
                let good = (room >= f64::MIN_POSITIVE)
                    & (across * across <= room)
                    & (quick <= dd)
                    & (dd >= f64::MIN_POSITIVE);
                *ok = (good as u64).wrapping_neg();
            }
        } else {
            // chord_within in 3 or 4 coordinates, a coordinate per array, in its order of
            // operations: the sizes of `S` across `D` by `sqrt(|S|^2 |D|^2 - (S . D)^2)`.
            let d = V::DIM.min(R);
            for (i, ok) in ok[..n].iter_mut().enumerate() {
                let (ta, tb) = (self.t[i], self.t[i + 1]);
                let mut sa = [0.0; 4];
                let mut sb = [0.0; 4];
                let mut dv = [0.0; 4];
                for k in 0..d {
                    sa[k] = s0.coord(k) + s1.coord(k) * ta;
                    sb[k] = s0.coord(k) + s1.coord(k) * tb;
                    dv[k] = self.p[k][i + 1] - self.p[k][i];
                }
                let dot = |u: &[f64; 4], v: &[f64; 4]| {
                    let mut x = u[0] * v[0];
                    for k in 1..d {
                        x += u[k] * v[k];
                    }
                    x
                };
                let dd = dot(&dv, &dv);
                let h2 = (tb - ta) * (tb - ta);
                let size = |v: &[f64; 4]| {
                    let s = dot(v, &dv);
                    (dot(v, v) * dd - s * s).max(0.0).sqrt()
                };
                let (xa, xb) = (size(&sa), size(&sb));
                let across = h2 * ((xa + xb) * 0.0625 + END_WEIGHT_SPREAD * (xa - xb).abs());
                let along = h2 * dot(&sa, &dv).abs().max(dot(&sb, &dv).abs());
                let room = tol2 * dd;
                let good =
                    (room >= f64::MIN_POSITIVE) & (across * across <= room) & (along <= 2.0 * dd);
                *ok = (good as u64).wrapping_neg();
            }
        }
        if ok[..n].iter().fold(u64::MAX, |a, &x| a & x) != 0 {
            // All the batch's points at once.
            self.emit::<V, FMA>(0, n, out);
        } else {
            // The runs of proven chords at once, and between them each chord left open: in
            // the plane, a chord not proven by the quick check is decided by the full one
            // (called here, not in a closure, so that it is inlined with the processor's
            // multiply-adds), and otherwise halved.
            let mut open = ok[..n]
                .iter()
                .enumerate()
                .fold(0u64, |m, (i, &x)| m | (!x & 1) << i);
            let end = |j: usize| (self.t[j], self.p[0][j], self.p[1][j]);
            let mut from = 0;
            while open != 0 {
                let i = open.trailing_zeros() as usize;
                open &= open - 1;
                self.emit::<V, FMA>(from, i, out);
                let b = self.node(pw, i + 1);
                if V::DIM == 2 && plane_within::<FMA>(s, end(i), end(i + 1), tol2) {
                    out.push(b.p);
                } else {
                    halve(pw, self.node(pw, i), b, tolerance, out);
                }
                from = i + 1;
            }
            self.emit::<V, FMA>(from, n, out);
        }
        self.keep_last(n)
    }

    /// Appends the ends of chords `from..to` (nodes `from + 1..=to`), proven: in the plane
    /// with FMA, four at a time by [`plane::append`].
    #[inline(always)]
    fn emit<V: Vector, const FMA: bool>(&self, from: usize, to: usize, out: &mut Vec<V>) {
        if from >= to {
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if let (true, Some(o)) = (
            FMA,
            (out as &mut dyn core::any::Any).downcast_mut::<Vec<DVec2>>(),
        ) {
            // SAFETY: FMA is true only in the batches of flatten_cubic_avx2 (and of
            // flatten_cubic_avx512), which run only where the processor has AVX2 and FMA.
            return unsafe {
                plane::append(&self.p[0][from + 1..=to], &self.p[1][from + 1..=to], o)
            };
        }
        out.extend((from + 1..=to).map(|i| V::from_fn(|k| self.p[k][i])));
    }

    /// Makes node `n`, the batch's last, node 0 of the next batch, and empties the batch.
    #[inline(always)]
    fn keep_last(&mut self, n: usize) {
        self.t[0] = self.t[n];
        for k in 0..R {
            self.p[k][0] = self.p[k][n];
        }
        self.len = 0;
    }
}

/// A point of a cubic with its parameter and derivative, so that neighbouring pieces share
/// the evaluation at their common end.
#[derive(Clone, Copy)]
struct Knot<V> {
    t: f64,
    p: V,
    d: V,
}

fn knot<V: Vector>(c: &CubicBez<V>, t: f64) -> Knot<V> {
    let p = match t {
        0.0 => c.points[0],
        1.0 => c.points[3],
        _ => c.eval(t),
    };
    Knot {
        t,
        p,
        d: c.eval_derivative(t),
    }
}

/// Emits the piece between two knots as a chord if its exact offset bound allows, or cuts it
/// into `ceil(sqrt(deviation / tolerance))` equal steps. The piece's control points are the
/// end points and `p +- d h / 3` (the Hermite form), so no subdivision is computed.
fn flatten_piece<V: Vector>(
    c: &CubicBez<V>,
    a: Knot<V>,
    b: Knot<V>,
    tolerance: f64,
    depth: u32,
    out: &mut Vec<V>,
) {
    let h = b.t - a.t;
    let piece = [a.p, a.p + a.d * (h / 3.0), b.p - b.d * (h / 3.0), b.p];
    let dev = finite_deviation(&piece, |p, scale| {
        <&[V; 4]>::try_from(p).map_or(f64::INFINITY, |p| cubic_deviation(p, tolerance / scale))
    });
    let tolerance = tolerance.max(rounding(&piece));
    if dev <= tolerance || depth >= 24 || h <= 1e-15 || !dev.is_finite() {
        out.push(b.p);
        return;
    }
    let k = ((dev / tolerance).sqrt().ceil() as usize).clamp(2, 1 << 12);
    let mut prev = a;
    for i in 1..=k {
        let next = if i == k {
            b
        } else {
            knot(c, a.t + h * i as f64 / k as f64)
        };
        flatten_piece(c, prev, next, tolerance, depth + 1, out);
        prev = next;
    }
}

/// 8 ulps of the largest coordinate of `points`: a deviation within it is the rounding of
/// the points themselves (evaluated to about 2^-52 of their size), which subdividing does
/// not shrink. A tolerance below it would chase that noise to the depth limit (a straight
/// quadratic 1e-236 wide at 1e-253 ran out of memory at 4 GB of points, and a straight
/// quartic as well; a straight rational quadratic at 1e-200 took 100,979 chords, estimated
/// at 1); nothing closer is representable there, so the flatteners that measure pieces
/// stop at it.
fn rounding<V: Vector>(points: &[V]) -> f64 {
    8.0 * f64::EPSILON * points.iter().fold(0.0f64, |m, q| m.max(q.max_abs()))
}

fn flatten_cubic<V: Vector>(c: &CubicBez<V>, t0: f64, t1: f64, tolerance: f64, out: &mut Vec<V>) {
    flatten_piece(c, knot(c, t0), knot(c, t1), tolerance, 0, out);
}

/// The cubic of a quadratic `a, b, c` (degree elevation: `a`, `a/3 + 2b/3`, `c/3 + 2b/3`,
/// `c`, computed as [`Vector::lerp_to`]), as [`flatten_bezier`] flattens it and
/// [`flatten_estimate`] counts it: exact but for the rounding of the two inner points,
/// which a tolerance below that rounding sees (a straight quadratic then bends by that
/// rounding).
fn elevated<V: Vector>(a: V, b: V, c: V) -> [V; 4] {
    [a, a.lerp_to(b, 2.0 / 3.0), c.lerp_to(b, 2.0 / 3.0), c]
}

/// [`flatten_cubic_planned`], where a cubic of more than two coordinates lies in a plane
/// of its first two (all its control points share the others, as the 3D points of a 2D
/// drawing do) through the plane cubic of those two: the same chords as the plane curve's,
/// the other coordinates the start's. The distances are the plane curve's, and its
/// flattener is the faster one (its proof four chords per instruction, the 3D one chord by
/// chord).
fn flatten_cubic_or_plane<V: Vector>(p: [V; 4], tolerance: f64, out: &mut Vec<V>) {
    if !in_plane(&p) {
        return flatten_cubic_planned(&CubicBez::new(p[0], p[1], p[2], p[3]), tolerance, out);
    }
    thread_local! {
        /// The plane curve's vertices, kept from call to call.
        static PLANE: core::cell::RefCell<Vec<DVec2>> = const { core::cell::RefCell::new(Vec::new()) };
    }
    let q = p.map(|v| DVec2::new(v.coord(0), v.coord(1)));
    PLANE.with_borrow_mut(|plane| {
        plane.clear();
        flatten_cubic_planned(&CubicBez::new(q[0], q[1], q[2], q[3]), tolerance, plane);
        out.extend(plane.iter().map(|&w| lift(w, p[0])));
    });
}

/// Whether the cubic `p` lies in a plane of its first two coordinates: all its control
/// points share the others (as the 3D points of a 2D drawing do). False in 2D.
fn in_plane<V: Vector>(p: &[V; 4]) -> bool {
    V::DIM > 2 && (2..V::DIM).all(|k| p[1..].iter().all(|q| q.coord(k) == p[0].coord(k)))
}

/// The point of the plane of `start` (its coordinates past the first two) at `w`.
#[inline(always)]
fn lift<V: Vector>(w: DVec2, start: V) -> V {
    V::from_fn(|k| match k {
        0 => w.x,
        1 => w.y,
        _ => start.coord(k),
    })
}

/// Appends to `out` the vertices of a polyline that stays within `tolerance` of the Bezier
/// curve with control points `points` (the first vertex, `points[0]`, is not appended).
///
/// The bound is proven, not estimated, and holds both ways (every curve point near the
/// polyline and every polyline point near the curve). Cubics (and quadratics, elevated
/// exactly) are planned from their curvature and each chord is emitted only when a bound
/// derived from the second derivative at its ends proves it (see the module's
/// `flatten_cubic_planned` for the proof); the count is close to the fewest chords.
/// Other degrees are cut until the control polygon is within `tolerance` of its chord
/// (convex hull property), `k = ceil(sqrt(deviation / tolerance))` equal parameter steps at
/// a time. Non-finite input, or a tolerance that is not positive, appends the end point
/// only.
///
/// The work is not bounded: it grows with the number of chords, about the square root of
/// the curve's size over the tolerance ([`flatten_estimate`]), so a tolerance of 1e-115
/// on a curve 1e304 wide does not return. For untrusted input, check the estimate first,
/// as [`Subpath::flatten_bounded`] does. A tolerance below the rounding of the curve's own
/// points (about 2^-52 of their magnitude) holds only up to that rounding: no vertex is
/// representable closer, and the path for extreme magnitudes stops there (8 ulps of a
/// piece's largest coordinate) rather than subdivide rounding noise.
pub fn flatten_bezier<V: Vector>(points: &[V], tolerance: f64, out: &mut Vec<V>) {
    let Some(&last) = points.last() else {
        return;
    };
    if tolerance.is_nan() || tolerance <= 0.0 || !points.iter().all(|p| p.is_finite_vec()) {
        out.push(last);
        return;
    }
    match *points {
        [_, b] => return out.push(b),
        [a, b, c] => return flatten_cubic_or_plane(elevated(a, b, c), tolerance, out),
        [a, b, c, d] => return flatten_cubic_or_plane([a, b, c, d], tolerance, out),
        _ => {}
    }
    let Ok(curve) = Bezier::from_slice(points) else {
        out.push(last);
        return;
    };
    // Work list of (t0, t1, depth), processed left to right.
    let mut stack: Vec<(f64, f64, u32)> = vec![(0.0, 1.0, 0)];
    while let Some((t0, t1, depth)) = stack.pop() {
        let piece = curve.subsegment(t0, t1);
        let dev = finite_deviation(piece.points(), |p, _| hull_deviation(p));
        let tolerance = tolerance.max(rounding(piece.points()));
        if dev <= tolerance || depth >= 40 || t1 - t0 <= 1e-15 || !dev.is_finite() {
            out.push(if t1 == 1.0 { last } else { piece.end() });
            continue;
        }
        let k = ((dev / tolerance).sqrt().ceil() as usize).clamp(2, 64);
        for i in (0..k).rev() {
            let a = t0 + (t1 - t0) * i as f64 / k as f64;
            let b = if i + 1 == k {
                t1
            } else {
                t0 + (t1 - t0) * (i + 1) as f64 / k as f64
            };
            stack.push((a, b, depth + 1));
        }
    }
}

/// Flattens many cubics into one buffer: appends to `out` the vertices of each cubic of
/// `cubics` (control points in order) as [`flatten_bezier`] does, bit for bit and with its
/// guarantee, one cubic after the other, each without its start. For a chain of cubics,
/// each starting where the one before ends (a path), that is the path's polyline after its
/// first point. Where `ends` is given, `out.len()` is pushed to it after each cubic, so
/// that cubic `i`'s vertices are `out[ends[i - 1]..ends[i]]` (from the length before the
/// call for the first).
///
/// Faster than [`flatten_bezier`] cubic by cubic for plane points on x86-64 processors with
/// AVX2: the checks and the plan of eight cubics are computed at once, a cubic per vector
/// lane (see BENCHMARKS.md for the rows that time both).
///
/// ```
/// use batten::DVec2;
/// use batten::measure::flatten_cubics;
/// let s = [DVec2::new(0.0, 0.0), DVec2::new(0.0, 10.0), DVec2::new(10.0, 10.0), DVec2::new(10.0, 0.0)];
/// let t = [s[3], DVec2::new(10.0, -10.0), DVec2::new(20.0, -10.0), DVec2::new(20.0, 0.0)];
/// let (mut out, mut ends) = (vec![s[0]], Vec::new());
/// flatten_cubics(&[s, t], 0.01, &mut out, Some(&mut ends));
/// assert_eq!(ends.len(), 2);
/// assert_eq!(out[ends[0] - 1], s[3]);
/// assert_eq!(*out.last().unwrap(), t[3]);
/// ```
pub fn flatten_cubics<V: Vector>(
    cubics: &[[V; 4]],
    tolerance: f64,
    out: &mut Vec<V>,
    mut ends: Option<&mut Vec<usize>>,
) {
    #[cfg(target_arch = "x86_64")]
    if tolerance >= 1e-200
        && std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("fma")
    {
        let wide = has_avx512();
        if V::DIM == 2 {
            for block in cubics.chunks(8) {
                // SAFETY: the processor has AVX2 and FMA (detected just above), the only
                // features that `plane::flatten_block` is compiled for, and AVX-512F and
                // AVX-512VL besides where `wide` (the rest of `flatten_block_avx512`'s);
                // the block holds 1 to 8 plane cubics and the tolerance is at least
                // 1e-200, as they require.
                unsafe {
                    if wide {
                        plane::flatten_block_avx512(block, tolerance, out, &mut ends)
                    } else {
                        plane::flatten_block(block, tolerance, out, &mut ends)
                    }
                };
            }
            return;
        }
        // More coordinates: blocks in a plane of the first two as their plane cubics, as
        // flatten_cubic_or_plane flattens each (the other coordinates each cubic's start's).
        let (mut q, mut plane, mut at) = (Vec::with_capacity(8), Vec::new(), Vec::with_capacity(8));
        for block in cubics.chunks(8) {
            if !block.iter().all(in_plane) {
                one_by_one(block, tolerance, out, ends.as_deref_mut());
                continue;
            }
            q.clear();
            q.extend(
                block
                    .iter()
                    .map(|c| c.map(|v| DVec2::new(v.coord(0), v.coord(1)))),
            );
            plane.clear();
            at.clear();
            // SAFETY: as above; `q` holds 1 to 8 plane cubics.
            unsafe {
                if wide {
                    plane::flatten_block_avx512(&q, tolerance, &mut plane, &mut Some(&mut at))
                } else {
                    plane::flatten_block(&q, tolerance, &mut plane, &mut Some(&mut at))
                }
            };
            let mut from = 0;
            for (c, &to) in block.iter().zip(&at) {
                out.extend(plane[from..to].iter().map(|&w| lift(w, c[0])));
                from = to;
                if let Some(e) = ends.as_deref_mut() {
                    e.push(out.len());
                }
            }
        }
        return;
    }
    one_by_one(cubics, tolerance, out, ends);
}

/// [`flatten_cubics`] by [`flatten_bezier`], cubic by cubic.
fn one_by_one<V: Vector>(
    cubics: &[[V; 4]],
    tolerance: f64,
    out: &mut Vec<V>,
    mut ends: Option<&mut Vec<usize>>,
) {
    for c in cubics {
        flatten_bezier(c, tolerance, out);
        if let Some(e) = ends.as_deref_mut() {
            e.push(out.len());
        }
    }
}

/// Appends the vertices of a polyline within `tolerance` of curve `c` (not its start):
/// [`ParamCurveFlatten::flatten`]. Bezier curves use [`flatten_bezier`]; rational curves
/// are halved until their control polygons are flat (the convex hull bound holds for
/// positive weights); B-splines flatten their Bezier pieces; arcs take equal angle steps
/// with the chord error bounded by `sigma (1 - cos(step / 2))`, `sigma` the largest
/// stretch of the ellipse.
pub fn flatten<C: ParamCurveFlatten>(c: &C, tolerance: f64, out: &mut Vec<C::Point>) {
    c.flatten(tolerance, out);
}

/// Flattens an elliptic arc within `tolerance`, with the fewest chords for circles and
/// within a few per cent of the fewest for ellipses.
///
/// A circle of radius `r` takes equal angle steps, the largest with `r (1 - cos(step / 2))
/// <= tolerance`. For an ellipse `E(theta) = C + u cos(theta) + v sin(theta)`, the chord
/// from `theta_m - h` to `theta_m + h` is the affine image of a circle's chord, and distances
/// to a line scale by one factor under an affine map, so the arc point farthest from the
/// chord is the image of the circle's, at `theta_m`, at the distance
/// `(1 - cos h) |u x v| / |T(theta_m)|` (`T = -u sin + v cos`, the tangent, parallel to the
/// chord). Where both end tangents point forward along the chord, the arc (convex, turning
/// by less than pi for a sweep under pi) projects onto the chord inside it, so that distance
/// is the Hausdorff distance both ways. Where one points backward (the arc passes that end
/// before it turns to the other, around a sharp end of a thin ellipse), the points beyond
/// that end lie within `back` of it along the chord and within that distance across, so
/// the Hausdorff distance is at most `sqrt(back^2 + distance^2)` (`Ellipse::proven`). The
/// chords are planned from the half-angle `h` with `1 - cos h = tolerance |T| / |u x v|`
/// (at most pi/4, or pi/2 where the tolerance is near the bend) and each is checked
/// against these conditions (`flatten_ellipse`).
pub(crate) fn flatten_arc<V: Vector>(a: &Arc, tolerance: f64, out: &mut Vec<V>) {
    // Semi-diameters whose squares or their products overflow or underflow (the gram
    // determinant is a fourth power): the arc at the origin scaled by a power of two (exact)
    // to size 1, and its points scaled back. Before, radii of 1e103 gave a stretch `sigma`
    // of infinity, taken for a circle, and 2^20 chords of an arc of sweep 1e-149 (the fuzz
    // target `flatten` found it).
    let scale = arc_scale(a);
    if scale != 1.0 {
        let unit = Arc {
            center: DVec3::ZERO,
            u: a.u * scale,
            v: a.v * scale,
            ..*a
        };
        let mut points: Vec<DVec3> = Vec::new();
        flatten_arc_sized(&unit, tolerance * scale, &mut points);
        let n = points.len();
        out.extend(points.iter().enumerate().map(|(i, &p)| {
            lower::<V>(if i + 1 == n {
                a.eval(1.0)
            } else {
                a.center + p / scale
            })
        }));
        return;
    }
    flatten_arc_sized(a, tolerance, out)
}

/// The power of two that brings an arc's semi-diameters to size 1 where the fourth power of
/// their size overflows or underflows (outside `[1e-60, 1e60]`), else 1.
fn arc_scale(a: &Arc) -> f64 {
    let m = a.u.abs().max_element().max(a.v.abs().max_element());
    if m.is_finite() && m > 0.0 && !(1e-60..=1e60).contains(&m) {
        2f64.powi(-(m.log2().round() as i32))
    } else {
        1.0
    }
}

/// The largest stretch of the ellipse `u cos + v sin` (the larger singular value of
/// `[u v]`), from the Gram matrix of `u` and `v`.
fn stretch(u: DVec3, v: DVec3) -> f64 {
    let (uu, uv, vv) = (u.dot(u), u.dot(v), v.dot(v));
    let tr = uu + vv;
    let det = (uu * vv - uv * uv).max(0.0);
    (tr / 2.0 + ((tr * tr / 4.0 - det).max(0.0)).sqrt()).sqrt()
}

/// [`flatten_arc`] for semi-diameters of a size whose fourth powers are normal numbers.
fn flatten_arc_sized<V: Vector>(a: &Arc, tolerance: f64, out: &mut Vec<V>) {
    let (uu, uv, vv) = (a.u.dot(a.u), a.u.dot(a.v), a.v.dot(a.v));
    let det = (uu * vv - uv * uv).max(0.0);
    let sigma = stretch(a.u, a.v);
    let k = det.sqrt();
    let circle = sigma - k / sigma <= 1e-9 * sigma;
    let usable = tolerance > 0.0 && sigma > tolerance && a.sweep.is_finite() && k.is_finite();
    if usable && !circle && k > 0.0 {
        #[cfg(target_arch = "x86_64")]
        let vector = std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma");
        #[cfg(not(target_arch = "x86_64"))]
        let vector = false;
        return flatten_ellipse(a, tolerance, k, sigma, vector, out);
    }
    let n = if usable {
        ((a.sweep.abs() / circle_step(tolerance, sigma)).ceil() as usize).clamp(1, 1 << 20)
    } else {
        1
    };
    for i in 1..=n {
        out.push(lower(if i == n {
            a.eval(1.0)
        } else {
            a.eval(i as f64 / n as f64)
        }));
    }
}

/// The first `V::DIM` coordinates of a point: an arc's points for a flattener's output of
/// fewer dimensions (the arcs of rational curves of two coordinates lie in z = 0).
#[inline(always)]
fn lower<V: Vector>(p: DVec3) -> V {
    V::from_fn(|k| p.coord(k))
}

/// The chords of [`flatten_arc`] on a non-circular ellipse (`k = |u x v| > 0`, `sigma` the
/// largest stretch), planned and then proven, as for cubics.
///
/// **Plan.** The half-angle the tolerance allows at `theta` is `h` with
/// `1 - cos h = tol |T| / k`; the chords per radian, `1 / (2h)`, are summed over bins (twice
/// as many as chords at the mean tangent length, at least 4 and at most 64 per pi; `|T|^2` is a
/// sinusoid in `2 theta`, stepped by rotation, so the bins take no trigonometric call, kept
/// above its least value `(k / sigma)^2`), and 1 % more chords than the sum are spread
/// evenly in it. `h` is at most pi/4 by a series, or, where the tolerance allows more
/// somewhere (`1 - cos h` over 0.29), up to pi/2 exactly.
///
/// **Near the bend** (`1 - cos h` over 0.1 somewhere: the tolerance over a tenth of the
/// smaller radius, about), a plan from the chords centred at each angle does not see the
/// chords that pass a sharp end and come back within the tolerance, and its cuts near the
/// ends fail; there, where it plans at most 256 chords, each chord is instead the longest
/// proven one from the end of the one before ([`Ellipse::greedy`]): 14 chords for radii
/// 93 and 1 over 21 radians at tolerance 0.5, the fewest a greedy search by sampling
/// finds, where the plan and its refinement took 44 before.
///
/// **Proof.** Each chord is emitted only when the exact conditions hold (the distance
/// `(1 - cos h) k / |T(theta_m)|` within the tolerance, both end tangents forward along the
/// chord or the arc past the backward one within the tolerance of it; see [`flatten_arc`]);
/// otherwise it is cut in two, where the arc turns back along it if it does
/// ([`Ellipse::turning`]) or else at its middle, up to 8 times, and then into equal steps
/// proven by the circle bound `sigma (1 - cos(step / 2)) <= tol`. The chords do not depend
/// on each other, so their checks overlap in the processor. Each needs the sine and cosine
/// of its end angle (its start's is its neighbour's end): turned from the neighbour's
/// ([`turn`]), from the library at every 64th; see [`Ellipse::chord_between`]. With
/// `vector` (only where the processor has AVX2 and FMA), [`arc4::chords`] computes them
/// instead, four chords at a time, each sine and cosine on its own: 27 % less time on the
/// flatten mix's arcs and conics at tolerance 0.1, 43 % at 0.001, with the same chords.
fn flatten_ellipse<V: Vector>(
    a: &Arc,
    tolerance: f64,
    k: f64,
    sigma: f64,
    vector: bool,
    out: &mut Vec<V>,
) {
    use std::f64::consts::{FRAC_PI_4, PI};
    const BINS_PER_PI: f64 = 64.0;
    let dir = a.sweep.signum();
    let sweep = a.sweep.abs();
    let (uu, uv, vv) = (a.u.dot(a.u), a.u.dot(a.v), a.v.dot(a.v));
    // A little under the tolerance, so that the exact checks pass at once.
    let aim = tolerance * (1.0 - 1e-4);
    // The half-angle allowed where the tangent has squared length l2: 2 asin(sqrt(r / 2))
    // with r = aim |T| / k, at most pi / 4, by its series sqrt(2 r) (1 + r / 12 + 3 r^2 / 160):
    // below the exact value, by less than 2e-4 of it up to r = 0.293 where the exact one
    // reaches pi / 4 (a plan needs no more), and without a branch.
    let aim_k = aim / k;
    const WIDE: f64 = 0.29;
    const NEAR: f64 = 0.1;
    let half = |l2: f64| {
        let r = l2.max(0.0).sqrt() * aim_k;
        ((2.0 * r).sqrt() * (1.0 + r * (1.0 / 12.0 + r * (3.0 / 160.0)))).min(FRAC_PI_4)
    };
    // Twice as many bins as chords at the mean tangent, at least 4 and at most 64 per pi.
    let guess = sweep / (2.0 * half((uu + vv) * 0.5));
    let bins = ((guess * 2.0).min(sweep / PI * BINS_PER_PI).ceil() as usize).clamp(4, 1 << 12);
    let w = sweep / bins as f64;
    // |T(theta)|^2 = (uu + vv) / 2 + (vv - uu) / 2 cos 2 theta - uv sin 2 theta, with
    // (cos, sin) of 2 theta at the bins' midpoints stepped by a rotation of 2 w.
    let (mean, amp_c) = ((uu + vv) * 0.5, (vv - uu) * 0.5);
    let (mut s2, mut c2) = (2.0 * (a.start + dir * 0.5 * w)).sin_cos();
    let (sr, cr) = (2.0 * dir * w).sin_cos();
    // On the stack for up to a full turn at the most bins per pi.
    let mut stack = [0.0; 2 * BINS_PER_PI as usize + 1];
    let mut heap = Vec::new();
    let cum: &mut [f64] = if bins < stack.len() {
        &mut stack[..=bins]
    } else {
        heap.resize(bins + 1, 0.0);
        &mut heap
    };
    // The squared tangent lengths first (a chain of rotations), then the chords per bin
    // (independent: their square roots and divisions overlap), then their sums.
    // Not below the least squared tangent length (the smaller stretch squared): in an
    // ellipse thinner than about 1e8 to 1, the sinusoid's terms round at the size of the
    // larger one, and near its sharp ends it came out as a fraction of the smaller one's
    // square or as 0, which planned 2^20 chords for an arc that takes 1 (the fuzz target
    // `flatten` found it: radii 4.7e-10 and 2.3e-23).
    let least = (k / sigma) * (k / sigma);
    let mut most = least;
    for l2 in &mut cum[1..] {
        *l2 = (mean + amp_c * c2 - uv * s2).max(least);
        most = most.max(*l2);
        (s2, c2) = (s2 * cr + c2 * sr, c2 * cr - s2 * sr);
    }
    // The largest `1 - cos h` the tolerance allows (where the tangent is longest).
    let reach = most.sqrt() * aim_k;
    if reach <= WIDE {
        for x in &mut cum[1..] {
            *x = w / (2.0 * half(*x));
        }
    } else {
        // A tolerance near the bend somewhere: half-angles to pi / 2 (a chord of sweep pi
        // turns by pi, the most the proof allows), exactly where the series is capped.
        for x in &mut cum[1..] {
            let r = x.sqrt() * aim_k;
            let h = if r <= WIDE {
                half(*x)
            } else {
                (1.0 - r.min(1.0)).acos()
            };
            *x = w / (2.0 * h);
        }
    }
    for j in 1..=bins {
        cum[j] += cum[j - 1];
    }
    let total = cum[bins];
    let chords = (total * 1.01).ceil();
    let chords = if chords.is_finite() {
        chords.clamp(1.0, (1u64 << 20) as f64) as usize
    } else {
        1
    };
    let e = Ellipse {
        a,
        tolerance,
        k,
        sigma,
        gram: (uu, uv, vv),
    };
    let mut prev = (a.start, a.start.sin_cos());
    if reach > NEAR && chords <= 256 {
        // Few chords, at a tolerance near the bend: each the longest proven one.
        let prev = e.greedy(a.start, dir, sweep / chords as f64, 2 * chords + 8, out);
        return end_chord(&e, prev, out);
    }
    #[cfg(target_arch = "x86_64")]
    if vector {
        // SAFETY: `vector` is true only where the processor has AVX2 and FMA (detected by
        // flatten_arc), the only features that `arc4::chords` is compiled for.
        unsafe { arc4::chords(&e, Spread::new(cum, chords, w), dir, &mut prev, out) };
        return end_chord(&e, prev, out);
    }
    let _ = vector;
    let mut turned = 0;
    spread(cum, chords, w, |x| {
        let t = a.start + dir * x;
        let t = if dir > 0.0 {
            t.max(prev.0)
        } else {
            t.min(prev.0)
        };
        // Every 64th cut from the library's sine and cosine, the others turned from their
        // neighbour's, which bounds the drift of their angles (see `turn`).
        turned = (turned + 1) % 64;
        let next = (
            t,
            if turned == 0 {
                t.sin_cos()
            } else {
                turn(prev, t)
            },
        );
        e.chord_between(prev, next, out);
        prev = next;
    });
    end_chord(&e, prev, out);
}

/// The last chord of [`flatten_ellipse`], from `prev` to the arc's end, which ends at the
/// end as `a.eval(1.0)` gives it, also where its chord was cut into pieces.
fn end_chord<V: Vector>(e: &Ellipse, prev: (f64, (f64, f64)), out: &mut Vec<V>) {
    let a = e.a;
    let end = a.start + a.sweep;
    let (se, ce) = end.sin_cos();
    e.chord_between(prev, (end, (se, ce)), out);
    *out.last_mut().expect("a chord pushes its end") = lower(a.center + a.u * ce + a.v * se);
}

/// The sine and cosine of `t` from those of a nearby angle `t0`: `(s0, c0)` turned by
/// `d = t - t0` (its sine and cosine by [`small_sin_cos`]) and scaled back onto the unit
/// circle by one Newton step for `1 / sqrt(s^2 + c^2)` from 1, which leaves the length
/// within a few units in the last place of 1 however many turns follow. The angle itself
/// drifts by about an ulp per turn; the flattener's chords are proven from the sines and
/// cosines they are given (their points lie on the ellipse at those angles), so a drift
/// moves a vertex along the curve, and [`flatten_ellipse`] takes every 64th angle from the
/// library to keep it below 1e-13. Steps over 0.8 (or not finite) go to the library: about
/// 50 operations where `sin_cos` takes about 150 instructions.
#[inline(always)]
fn turn((t0, (s0, c0)): (f64, (f64, f64)), t: f64) -> (f64, f64) {
    let d = t - t0;
    if !(d.abs() <= 0.8) {
        return t.sin_cos();
    }
    let (sd, cd) = small_sin_cos(d);
    let (s, c) = (s0 * cd + c0 * sd, c0 * cd - s0 * sd);
    let f = 1.5 - 0.5 * (s * s + c * c);
    (s * f, c * f)
}

/// The sine and cosine of `|d| <= 0.8` by their Taylor series, to the terms in `d^17` and
/// `d^18`: the first term left out is below 1e-17 of the result there (`0.8^19 / 19!` for
/// the sine, `0.8^20 / 20!` for the cosine), so the error is that of the rounding, an ulp
/// or two.
#[inline(always)]
fn small_sin_cos(d: f64) -> (f64, f64) {
    let x = d * d;
    // 1 / n! for n = 2..=18 (F[n - 2]).
    const F: [f64; 17] = {
        let mut f = [0.0; 17];
        let mut acc = 1.0;
        let mut n = 2;
        while n <= 18 {
            acc /= n as f64;
            f[n - 2] = acc;
            n += 1;
        }
        f
    };
    let sin_poly = |k: usize| if k.is_multiple_of(2) { 1.0 } else { -1.0 } * F[2 * k - 1];
    let cos_poly = |k: usize| if k.is_multiple_of(2) { 1.0 } else { -1.0 } * F[2 * k - 2];
    // sin d = d (1 - x/3! + x^2/5! - ... + x^8/17!), cos d = 1 - x/2! + ... + x^9/18!, by
    // Estrin's scheme: pairs of terms, then pairs of pairs, so that the longest chain of
    // dependent operations is 9 long where Horner's rule made it 20 (the sine and cosine of
    // the turns that follow each other in `flatten_ellipse`, one chain: 7 % less time on
    // the flatten mix's arcs and conics at tolerance 0.1).
    let (x2, x4) = (x * x, x * x * (x * x));
    let pair = |p: &dyn Fn(usize) -> f64, k: usize| p(k) + p(k + 1) * x;
    let s = (1.0 + sin_poly(1) * x + x2 * pair(&sin_poly, 2))
        + x4 * (pair(&sin_poly, 4) + x2 * pair(&sin_poly, 6) + x4 * sin_poly(8));
    let c = (1.0 + cos_poly(1) * x + x2 * pair(&cos_poly, 2))
        + x4 * (pair(&cos_poly, 4) + x2 * pair(&cos_poly, 6) + x4 * pair(&cos_poly, 8));
    (d * s, c)
}

/// The cuts of a plan: `cum` holds the cumulative density at the ends of bins of width
/// `width` (in the plan's parameter), and `pieces` pieces take equal shares of its total.
/// Cut `i` (for `i` in `1..pieces`, in order) lies where the density reaches `i / pieces` of
/// the total, linearly within its bin; `cut` gets its position from the plan's start. Bin
/// `j` takes the targets in `(cum[j], cum[j + 1]]` (the last bin all the rest), so one pass
/// over the bins places every cut.
fn spread(cum: &[f64], pieces: usize, width: f64, mut cut: impl FnMut(f64)) {
    let mut cuts = Spread::new(cum, pieces, width);
    let mut buf = [0.0; 32];
    loop {
        let n = cuts.fill(&mut buf);
        if n == 0 {
            break;
        }
        buf[..n].iter().for_each(|&x| cut(x));
    }
}

/// The cuts of [`spread`], a buffer at a time. A cut is clamped to its bin's end, computed
/// as the next bin's start is, so that the cuts never decrease: within a bin each rounded
/// step is monotonic, and a bin's cuts are at most its end, the next bin's at least it.
struct Spread<'a> {
    cum: &'a [f64],
    pieces: usize,
    width: f64,
    step: f64,
    /// The next cut.
    i: usize,
    /// The bin it is looked for in.
    j: usize,
}

impl<'a> Spread<'a> {
    fn new(cum: &'a [f64], pieces: usize, width: f64) -> Spread<'a> {
        Spread {
            cum,
            pieces,
            width,
            step: cum[cum.len() - 1] / pieces as f64,
            i: 1,
            j: 0,
        }
    }

    /// Writes the next cuts to `buf` and returns how many (0 when all are out).
    #[inline(always)]
    fn fill(&mut self, buf: &mut [f64]) -> usize {
        let bins = self.cum.len() - 1;
        let mut n = 0;
        while self.j < bins && self.i < self.pieces {
            let j = self.j;
            let (lo, hi) = (self.cum[j], self.cum[j + 1]);
            let rate = if hi > lo { self.width / (hi - lo) } else { 0.0 };
            let last = j + 1 == bins;
            let end = if last { f64::INFINITY } else { hi };
            let (start, stop) = (j as f64 * self.width, (j + 1) as f64 * self.width);
            let room = (buf.len() - n).min(self.pieces - self.i);
            // The cut's index as a float, counted exactly (below 2^53).
            let mut index = self.i as f64;
            let mut k = 0;
            for slot in &mut buf[n..n + room] {
                let target = index * self.step;
                if target > end {
                    break;
                }
                let x = start + (target - lo) * rate;
                *slot = if x < stop { x } else { stop };
                index += 1.0;
                k += 1;
            }
            n += k;
            self.i += k;
            if n == buf.len() {
                break;
            }
            self.j += 1;
        }
        n
    }
}

/// An ellipse being flattened by [`flatten_ellipse`]: the arc, the tolerance, `k = |u x v|`,
/// the largest stretch `sigma` and the products `(u.u, u.v, v.v)`.
struct Ellipse<'a> {
    a: &'a Arc,
    tolerance: f64,
    k: f64,
    sigma: f64,
    gram: (f64, f64, f64),
}

impl Ellipse<'_> {
    /// Whether the chord between the angles with sines and cosines `(sa, ca)` and
    /// `(sb, cb)` (a half-angle `h` apart), of midpoint angle `(sm, cm)` and
    /// `sin^2(h / 2) = sq2`, is within the tolerance: the distance `2 sin^2(h / 2) k /
    /// |T(theta_m)|` across, and both end tangents forward along the chord or, where one
    /// is backward, the arc past that end within the tolerance of it (for sweeps under pi,
    /// which [`Ellipse::provable`] checks).
    #[inline(always)]
    fn proven(
        &self,
        (sm, cm): (f64, f64),
        sq2: f64,
        (sa, ca): (f64, f64),
        (sb, cb): (f64, f64),
    ) -> bool {
        let mid = (sm, cm);
        let tm = self.tangent_dot(mid, mid).max(0.0).sqrt();
        let across = 2.0 * sq2 * self.k;
        if !(across <= self.tolerance * tm) {
            return false;
        }
        let (forward_a, forward_b) = (
            self.tangent_dot((sa, ca), mid) >= 0.0,
            self.tangent_dot((sb, cb), mid) >= 0.0,
        );
        if forward_a && forward_b {
            return true;
        }
        if forward_a == forward_b {
            return false;
        }
        // One end backward (the other is then forward: the tangent turns by less than pi):
        // the arc passes that end before it turns to the other, by `back` along the chord at
        // most, within the distance `across / tm` of its line, so within
        // `sqrt(back^2 + (across / tm)^2)` of that end. Along `D = B - A`, the arc's points
        // less the centre are `(u . D) cos + (v . D) sin`, a sinusoid of amplitude
        // `R |D| = |(u . D, v . D)|`, whose least value is passed at A's side by
        // `back |D| = R |D| + (A - c) . D` and whose greatest at B's by `R |D| - (B - c) . D`.
        let (ud, vd) = self.along_chord((sa, ca), (sb, cb));
        let dd = (cb - ca) * ud + (sb - sa) * vd;
        let r = (ud * ud + vd * vd).sqrt();
        let back = if forward_b {
            r + (ca * ud + sa * vd)
        } else {
            r - (cb * ud + sb * vd)
        };
        // With the rounding of the difference of `r` and a term of its size.
        let back = back.max(0.0) + 4.0 * f64::EPSILON * r;
        let tol2 = self.tolerance * self.tolerance;
        let d2 = (across / tm) * (across / tm);
        dd > 0.0 && back * back <= (tol2 - d2) * dd
    }

    /// Whether both end tangents point forward along the tangent at `mid` (which may be
    /// scaled by any positive factor).
    #[inline(always)]
    fn ends_forward(&self, mid: (f64, f64), a: (f64, f64), b: (f64, f64)) -> bool {
        self.tangent_dot(a, mid) >= 0.0 && self.tangent_dot(b, mid) >= 0.0
    }

    /// `(u . D, v . D)` for the chord `D` from the angle with sine and cosine `(sa, ca)` to
    /// the one with `(sb, cb)`, from the products of `u` and `v`.
    #[inline(always)]
    fn along_chord(&self, (sa, ca): (f64, f64), (sb, cb): (f64, f64)) -> (f64, f64) {
        let (uu, uv, vv) = self.gram;
        let (dc, ds) = (cb - ca, sb - sa);
        (uu * dc + uv * ds, uv * dc + vv * ds)
    }

    /// `T(s1, c1) . T(s2, c2)` from the products of `u` and `v`, where `T(s, c) = v c - u s`.
    #[inline(always)]
    fn tangent_dot(&self, (s1, c1): (f64, f64), (s2, c2): (f64, f64)) -> f64 {
        let (uu, uv, vv) = self.gram;
        c1 * c2 * vv - (c1 * s2 + s1 * c2) * uv + s1 * s2 * uu
    }

    /// Emits the chord between two angles given with their sines and cosines, its end
    /// point from them, when it is proven; else [`Ellipse::chord`] halves it.
    ///
    /// The test is [`Ellipse::proven`]'s, without its divisions and with one square root
    /// fewer: with `e = (c_a + c_b, s_a + s_b)` and `f = (c_b - c_a, s_b - s_a)`,
    /// `|e| = 2 cos h` and `|f| = 2 sin h` (`h` the half-angle), the midpoint direction is
    /// `e / |e|`, and `sin^2(h / 2) = sin^2 h / (2 (1 + cos h)) = |f|^2 / (4 (2 + |e|))`
    /// (no cancellation for small `h`). The distance `2 sin^2(h / 2) k / |T_m|` is within
    /// the tolerance when `|f|^2 k |e| <= 2 tol |T(e)| (2 + |e|)`, `T(e)` the tangent at
    /// the midpoint scaled by `|e|` (computed from the products of `u` and `v`, as
    /// [`Ellipse::ends_forward`] computes the signs of the end tangents along it).
    /// Half-angles over 60 degrees (`|e| <= 1`) go to [`Ellipse::chord`] too, so the chord
    /// takes no trigonometric call beyond its end's.
    fn chord_between<V: Vector>(
        &self,
        (ta, (sa, ca)): (f64, (f64, f64)),
        (tb, (sb, cb)): (f64, (f64, f64)),
        out: &mut Vec<V>,
    ) {
        let (ex, ey) = (ca + cb, sa + sb);
        let (fx, fy) = (cb - ca, sb - sa);
        let cos2 = (ex * ex + ey * ey).sqrt();
        let mid = (ey, ex);
        let tm = self.tangent_dot(mid, mid).max(0.0).sqrt();
        if cos2 > 1.0
            && (fx * fx + fy * fy) * self.k * cos2 <= 2.0 * self.tolerance * tm * (2.0 + cos2)
            && self.ends_forward(mid, (sa, ca), (sb, cb))
        {
            let a = self.a;
            return out.push(lower(a.center + a.u * cb + a.v * sb));
        }
        self.chord(ta, tb, 0, out);
    }

    /// Emits the chord from angle `ta` to `tb` (its end point) if it is proven within
    /// the tolerance, else its halves (up to 8 times), else equal steps by the circle
    /// bound.
    fn chord<V: Vector>(&self, ta: f64, tb: f64, depth: u32, out: &mut Vec<V>) {
        let a = self.a;
        if let Some((sb, cb)) = self.provable(ta, tb) {
            return out.push(lower(a.center + a.u * cb + a.v * sb));
        }
        let h = 0.5 * (tb - ta);
        if depth < 8 && h.abs() > 0.0 {
            let m = self.turning(ta, tb).unwrap_or(ta + h);
            self.chord(ta, m, depth + 1, out);
            self.chord(m, tb, depth + 1, out);
            return;
        }
        let step = circle_step(self.tolerance, self.sigma);
        let n = ((2.0 * h.abs() / step).ceil() as usize).clamp(1, 1 << 20);
        for s in 1..=n {
            let (st, ct) = (ta + (tb - ta) * s as f64 / n as f64).sin_cos();
            out.push(lower(a.center + a.u * ct + a.v * st));
        }
    }

    /// The sine and cosine of `tb` (from those of the midpoint angle and the half-angle,
    /// as the proof takes them) where the chord from angle `ta` to `tb` is proven
    /// ([`Ellipse::proven`]; sweeps under pi, where the arc turns by less than pi).
    fn provable(&self, ta: f64, tb: f64) -> Option<(f64, f64)> {
        let h = 0.5 * (tb - ta);
        if !(h.abs() < std::f64::consts::FRAC_PI_2) {
            return None;
        }
        let (sm, cm) = (ta + h).sin_cos();
        let (sq, cq) = (0.5 * h).sin_cos();
        // sin h, cos h; the angle sum and difference give theta_m + h and theta_m - h.
        let (sh, ch) = (2.0 * sq * cq, 1.0 - 2.0 * sq * sq);
        let (sb, cb) = (sm * ch + cm * sh, cm * ch - sm * sh);
        let (sa, ca) = (sm * ch - cm * sh, cm * ch + sm * sh);
        self.proven((sm, cm), sq * sq, (sa, ca), (sb, cb))
            .then_some((sb, cb))
    }

    /// The chords of the arc from angle `t` on, each about the longest proven one from the
    /// end of the one before (a sweep of at most pi), for at most `most` chords; returns
    /// the angle and its sine and cosine where it stopped (the end, or where no chord was
    /// proven or `most` were emitted), for [`end_chord`]. Each search starts from the sweep
    /// before (the first from `guess`), doubles or halves it to a bracket and narrows that
    /// to a thousandth of it: about 11 proofs per chord (55 for the 5 chords of radii 93
    /// and 1 over 6.2 radians at tolerance 0.5, 2.4 us where the plan took 0.9 us for 13;
    /// 5.5 us by bisection over the half turn), and a chord is emitted only where proven.
    ///
    /// For plans of tolerances near the bend ([`flatten_ellipse`]), where a chord around
    /// a sharp end of a thin ellipse can pass it and come back within the tolerance, which
    /// a plan from the chords centred at each angle does not see: an ellipse of radii 93
    /// and 1 over 21 radians takes 19 planned and refined chords at tolerance 0.5 where 14
    /// suffice (`examples/flatten_counts.rs`).
    fn greedy<V: Vector>(
        &self,
        mut t: f64,
        dir: f64,
        mut guess: f64,
        most: usize,
        out: &mut Vec<V>,
    ) -> (f64, (f64, f64)) {
        let a = self.a;
        let end = a.start + a.sweep;
        let mut last = t.sin_cos();
        for _ in 0..most {
            if self.provable(t, end).is_some() {
                break;
            }
            let limit = (end - t).abs().min(std::f64::consts::PI * (1.0 - 1e-9));
            let at = |x: f64| t + dir * x;
            // `lo` proven (or 0), `hi` not (or the limit).
            let (mut lo, mut hi, mut found) = (0.0, limit, None);
            let first = guess.min(limit);
            if let Some(sc) = self.provable(t, at(first)) {
                (lo, found) = (first, Some(sc));
                while lo < limit {
                    let x = (2.0 * lo).min(limit);
                    match self.provable(t, at(x)) {
                        Some(sc) => (lo, found) = (x, Some(sc)),
                        None => {
                            hi = x;
                            break;
                        }
                    }
                }
            } else {
                hi = first;
                for _ in 0..60 {
                    let x = 0.5 * hi;
                    if let Some(sc) = self.provable(t, at(x)) {
                        (lo, found) = (x, Some(sc));
                        break;
                    }
                    hi = x;
                }
            }
            // No chord proven at any length tried: the rest to end_chord's refinement.
            let Some(mut proven) = found else { break };
            while hi - lo > 1e-3 * hi {
                let m = 0.5 * (lo + hi);
                match self.provable(t, at(m)) {
                    Some(sc) => (lo, proven) = (m, sc),
                    None => hi = m,
                }
            }
            let (s, c) = proven;
            out.push(lower(a.center + a.u * c + a.v * s));
            (t, last, guess) = (at(lo), (s, c), lo);
        }
        (t, last)
    }

    /// The angle strictly between `ta` and `tb` where the arc turns back along its chord
    /// (its tangent across the chord), if there is one: where the arc passes an end of
    /// its chord before turning to the other (a chord over a sharp end of a thin ellipse),
    /// the two pieces it cuts have no such end. The arc along `D` is
    /// `(u . D) cos + (v . D) sin` (less the centre's), stationary where
    /// `tan theta = (v . D) / (u . D)`, every pi.
    fn turning(&self, ta: f64, tb: f64) -> Option<f64> {
        use std::f64::consts::PI;
        let (ud, vd) = self.along_chord(ta.sin_cos(), tb.sin_cos());
        let theta = vd.atan2(ud);
        let (lo, hi) = (ta.min(tb), ta.max(tb));
        let t = theta + ((lo - theta) / PI).ceil() * PI;
        let margin = 1e-6 * (hi - lo);
        (t > lo + margin && t < hi - margin).then_some(t)
    }
}

/// The largest angle step whose chord stays within `tolerance` of an ellipse of largest
/// stretch `sigma`: `sigma (1 - cos(step / 2)) <= tolerance`. Below `tolerance / sigma =
/// 1e-6` by the equal `4 asin(sqrt(tolerance / (2 sigma)))` (`1 - cos x = 2 sin^2(x / 2)`),
/// where `1 - tolerance / sigma` loses the ratio's digits: it rounds to 1 below 1.1e-16,
/// which made the step 0 and an arc of radius 1e-238 at 1e-303 take 2^20 chords (the fuzz
/// target `flatten` found it).
fn circle_step(tolerance: f64, sigma: f64) -> f64 {
    let x = tolerance / sigma;
    if x < 1e-6 {
        4.0 * (0.5 * x).sqrt().asin()
    } else {
        2.0 * (1.0 - x).acos()
    }
}

/// The elliptic arc a rational quadratic traces (see [`Arc::from_rational`]), for points of
/// up to three coordinates.
fn conic_arc<V: Homogeneous>(r: &RationalBezier<V>) -> Option<Arc> {
    if r.degree() != 2 || V::DIM > 3 {
        return None;
    }
    let h = r.homogeneous().points();
    let lift = |i: usize| {
        let p = V::project(h[i]);
        DVec3::from_fn(|k| if k < V::DIM { p.coord(k) } else { 0.0 })
    };
    let w = [0, 1, 2].map(|i| V::weight_of(h[i]));
    Arc::from_conic([lift(0), lift(1), lift(2)], w)
}

/// Flattens a chain of rational pieces (the pieces of a NURBS curve, in order), taking
/// consecutive pieces that are arcs of one ellipse as one arc ([`flatten_arc`]), so that a
/// NURBS circle gets the fewest chords of the whole circle rather than of each quarter;
/// the other pieces by [`flatten_rational`]. Each run ends exactly at its last control
/// point.
pub(crate) fn flatten_rational_chain<V: Homogeneous>(
    pieces: &[RationalBezier<V>],
    tolerance: f64,
    out: &mut Vec<V>,
) {
    let mut i = 0;
    while i < pieces.len() {
        let Some(mut arc) = conic_arc(&pieces[i]) else {
            flatten_rational(&pieces[i], tolerance, out);
            i += 1;
            continue;
        };
        let mut j = i + 1;
        while let Some(next) = pieces.get(j).and_then(conic_arc) {
            if !continues(&arc, &next) {
                break;
            }
            arc.sweep += next.sweep;
            j += 1;
        }
        flatten_arc_to(&arc, &pieces[j - 1], tolerance, out);
        i = j;
    }
}

/// Flattens `arc`, the arc of a run of rational pieces whose last is `last`, ending
/// exactly at `last`'s end point.
fn flatten_arc_to<V: Homogeneous>(
    arc: &Arc,
    last: &RationalBezier<V>,
    tolerance: f64,
    out: &mut Vec<V>,
) {
    let start = out.len();
    flatten_arc(arc, tolerance, out);
    let end = last.homogeneous().points();
    if let (true, Some(&end)) = (out.len() > start, end.last()) {
        *out.last_mut().expect("pushed above") = V::project(end);
    }
}

/// Whether `b` continues `a` on the same ellipse in the same direction, so that `a`
/// extended by `b`'s sweep traces both: equal centres; `b`'s semi-diameters the rotation of
/// `a`'s by one angle `phi` (`u_b = u_a cos phi + v_a sin phi`, `v_b = -u_a sin phi +
/// v_a cos phi`, which makes `b`'s angle `psi` the angle `phi + psi` of `a`); and `b`
/// starting where `a` ends; all to 1e-9 of the ellipse's size.
fn continues(a: &Arc, b: &Arc) -> bool {
    let eps = 1e-9 * a.u.length().max(a.v.length());
    let (uu, uv, vv) = (a.u.dot(a.u), a.u.dot(a.v), a.v.dot(a.v));
    let det = uu * vv - uv * uv;
    if !(det > 0.0) {
        return false;
    }
    // b.u in the basis (a.u, a.v), by the normal equations.
    let (x, y) = (a.u.dot(b.u), a.v.dot(b.u));
    let (c, s) = ((vv * x - uv * y) / det, (uu * y - uv * x) / det);
    a.center.distance(b.center) <= eps
        && b.u.distance(a.u * c + a.v * s) <= eps
        && b.v.distance(a.v * c - a.u * s) <= eps
        && a.sweep * b.sweep > 0.0
        && a.eval(1.0).distance(b.eval(0.0)) <= eps
        && (a.sweep + b.sweep).abs() <= 2.0 * std::f64::consts::TAU
}

/// Flattens a rational curve: an elliptic rational quadratic as its arc
/// ([`flatten_rational_chain`]); otherwise halves it until every piece's control polygon is
/// within `tolerance` of its chord.
pub(crate) fn flatten_rational<V: Homogeneous>(
    r: &RationalBezier<V>,
    tolerance: f64,
    out: &mut Vec<V>,
) {
    if let Some(arc) = conic_arc(r) {
        return flatten_arc_to(&arc, r, tolerance, out);
    }
    let mut stack = vec![(r.clone(), 0u32)];
    while let Some((piece, depth)) = stack.pop() {
        let pts = piece.points();
        let dev = hull_deviation(&pts);
        if tolerance.is_nan()
            || tolerance <= 0.0
            || dev <= tolerance.max(rounding(&pts))
            || depth >= 40
            || !dev.is_finite()
        {
            out.push(pts[pts.len() - 1]);
            continue;
        }
        let (a, b) = piece.subdivide(0.5);
        stack.push((b, depth + 1));
        stack.push((a, depth + 1));
    }
}

/// The most segments [`Subpath::flatten_bounded`] produces for one subpath: 2^24.
pub const MAX_FLATTEN_SEGMENTS: f64 = 16_777_216.0;

/// About how many chords flattening `s` within `tolerance` takes: for each Bezier piece of
/// degree `n`, `sqrt(n (n - 1) max|D2| / (8 tol))` with `D2` the second differences of the
/// control points (the count that uniform subdivision needs), summed over the pieces; arcs
/// by their chord rule. Infinite where the control points are not finite. The flattener
/// usually takes fewer chords, but not always: a cubic that runs back along a chord at a
/// tolerance near the size of its bend, or a curve of degree 4 or 5 (cut by its control
/// polygon's hull), can take more. The fuzz target `flatten` checks at most twice the
/// estimate plus two (a quartic took 64 chords where the estimate was 51).
pub fn flatten_estimate(s: &Segment, tolerance: f64) -> f64 {
    // Subnormal tolerances as they are: raised to the smallest normal number, a curve
    // 1e-304 wide at 3e-322 was estimated at 123 chords and took 2.4 million (the fuzz
    // target `flatten` found it). Not positive (or NaN): the smallest normal number.
    let tol = if tolerance > 0.0 {
        tolerance
    } else {
        f64::MIN_POSITIVE
    };
    match s {
        Segment::Line(_) => 1.0,
        Segment::Arc(a) => {
            // The ellipse's largest stretch as the flattener takes it (the longer
            // semi-diameter can be shorter), on its scaled semi-diameters: squared as they
            // were, radii of 1e-170 underflowed to 0, and arcs that take 2^20 chords were
            // estimated at 1 (the fuzz target `flatten` found both).
            let scale = arc_scale(a);
            let r = stretch(a.u * scale, a.v * scale) / scale;
            if r <= tol {
                1.0
            } else {
                (a.sweep.abs() / circle_step(tol, r)).ceil().max(1.0)
            }
        }
        _ => s
            .pieces()
            .iter()
            .map(|piece| {
                let mut pts = piece.control_points().unwrap_or_default();
                // A quadratic as the cubic that flatten_bezier flattens: at a tolerance
                // below the rounding of its elevation, a straight quadratic (no second
                // difference) takes the chords of that rounding (the fuzz target `flatten`
                // found one estimated at 1 chord that took 4,096, and ones that take
                // billions).
                if let (Segment::Bezier(_), &[a, b, c]) = (piece, &pts[..]) {
                    pts = elevated(a, b, c).to_vec();
                }
                let n = pts.len().saturating_sub(1) as f64;
                // A quarter of the second differences, each coordinate's magnitude (no
                // overflow near the f64 limit): |D2| <= 4 sqrt(3) q.
                let q = pts
                    .windows(3)
                    .map(|w| (w[0] * 0.25 - w[1] * 0.5 + w[2] * 0.25).abs().max_element())
                    .fold(0.0, f64::max);
                if !q.is_finite() || pts.iter().any(|p| !p.is_finite()) {
                    return f64::INFINITY;
                }
                // The factors apart, so that a subnormal tolerance does not overflow them.
                ((n * (n - 1.0) * 3f64.sqrt() / 2.0).sqrt() * (q / tol).sqrt())
                    .ceil()
                    .max(1.0)
            })
            .sum(),
    }
}

impl Subpath {
    /// [`Subpath::flatten`] with its work bounded: fails, before flattening anything, when
    /// [`flatten_estimate`] says the polyline would need more than [`MAX_FLATTEN_SEGMENTS`]
    /// segments (a tolerance far below the data's magnitude, or coordinates near the f64
    /// limit), or when the tolerance is not positive and finite.
    pub fn flatten_bounded(&self, tolerance: f64) -> crate::Result<Vec<DVec3>> {
        let total: f64 = self
            .segments
            .iter()
            .map(|s| flatten_estimate(s, tolerance))
            .sum();
        if !(tolerance > 0.0 && tolerance.is_finite() && total <= MAX_FLATTEN_SEGMENTS) {
            return Err(crate::Error::BadParameter {
                name: "flattening tolerance",
                value: tolerance,
                expected: "a positive tolerance that needs at most 2^24 segments at the data's magnitude",
            });
        }
        Ok(self.flatten(tolerance))
    }

    /// The polyline through the subpath within `tolerance`, starting at the first segment's
    /// start (see [`flatten`]). Empty for a subpath without segments.
    pub fn flatten(&self, tolerance: f64) -> Vec<DVec3> {
        let mut out = Vec::new();
        if let Some(first) = self.segments.first() {
            out.push(first.start());
        }
        // Runs of cubics go to flatten_cubics together (the same vertices, bit for bit).
        let mut run: Vec<[DVec3; 4]> = Vec::new();
        for s in &self.segments {
            if let Segment::Bezier(b) = s
                && let &[p0, p1, p2, p3] = b.points()
            {
                run.push([p0, p1, p2, p3]);
                continue;
            }
            flatten_cubics(&run, tolerance, &mut out, None);
            run.clear();
            flatten(s, tolerance, &mut out);
        }
        flatten_cubics(&run, tolerance, &mut out, None);
        out
    }

    /// The arc length of the whole subpath, to within about `accuracy`.
    pub fn length(&self, accuracy: f64) -> f64 {
        let n = self.segments.len().max(1) as f64;
        self.segments
            .iter()
            .map(|s| arc_length(s, 0.0, 1.0, accuracy / n))
            .sum()
    }
}

/// The segment as cubic Bezier pieces within `tolerance`, each with the parameter interval
/// `[a, b]` of the segment it covers: the cubic Hermite interpolant of the segment's ends and
/// end derivatives over that interval, halved until it fits. For polynomial segments the
/// deviation is bounded exactly (the control points of the difference, after degree
/// elevation, bound it); for arcs and rational segments it is measured at 65 parameters and
/// a piece is accepted at half the tolerance. At most 2^24 pieces (depth 24). A tolerance
/// below 8 ulps of the segment's largest coordinate is raised to that.
pub fn cubic_pieces(seg: &Segment, tolerance: f64) -> Vec<((f64, f64), [DVec3; 4])> {
    if let Some(parts) = spline_parts(seg) {
        return parts
            .iter()
            .flat_map(|(a, b, piece)| {
                cubic_pieces(piece, tolerance)
                    .into_iter()
                    .map(move |((x, y), c)| ((a + (b - a) * x, a + (b - a) * y), c))
            })
            .collect();
    }
    // Below the f64 resolution at the segment's magnitude a tolerance cannot be met (and
    // would subdivide to the depth limit): raise it to a few ulps of the coordinates.
    let (lo, hi) = bounds(seg);
    let tolerance = tolerance.max(lo.abs().max(hi.abs()).max_element() * 8.0 * f64::EPSILON);
    let mut stack = vec![(0.0f64, 1.0f64, 0u32)];
    let mut pieces = Vec::new();
    while let Some((a, b, depth)) = stack.pop() {
        let h = b - a;
        let p0 = seg.eval(a);
        let p3 = seg.eval(b);
        let c = [
            p0,
            p0 + seg.eval_derivative(a) * (h / 3.0),
            p3 - seg.eval_derivative(b) * (h / 3.0),
            p3,
        ];
        let err = match seg {
            Segment::Bezier(bz) => {
                // Both at one degree (quadratics and lines raised to cubics), so that the
                // control points of the difference bound it.
                let sub = bz.subsegment(a, b).elevate_to(bz.degree().max(3));
                match Bezier::new(c.to_vec()).map(|cb| cb.elevate_to(sub.degree())) {
                    Ok(cb) => sub
                        .points()
                        .iter()
                        .zip(cb.points())
                        .map(|(p, q)| (*p - *q).length())
                        .fold(0.0, f64::max),
                    Err(_) => f64::INFINITY,
                }
            }
            _ => {
                let cb = CubicBez { points: c };
                (0..=64)
                    .map(|k| {
                        let t = k as f64 / 64.0;
                        (seg.eval(a + h * t) - cb.eval(t)).length() * 2.0
                    })
                    .fold(0.0, f64::max)
            }
        };
        if err <= tolerance || depth >= 24 || !err.is_finite() {
            pieces.push(((a, b), c));
        } else {
            let m = 0.5 * (a + b);
            stack.push((m, b, depth + 1));
            stack.push((a, m, depth + 1));
        }
    }
    pieces
}

/// The segment as segments that SVG path data can hold (lines, Bezier curves up to cubics,
/// elliptic arcs), with the largest deviation of the result from the segment (0 when the
/// conversion is exact up to rounding).
///
/// Exact: lines, Bezier curves up to degree 3 and arcs as they are; rational curves whose
/// weights are all equal as Bezier curves; rational quadratics that are elliptic or
/// circular arcs (see [`Arc::from_rational`]) as arcs; B-splines piece by piece. The rest
/// (Bezier curves above degree 3, other rational curves) become cubic pieces within
/// `tolerance` ([`cubic_pieces`]), and the deviation returned is measured at 33 parameters of
/// each piece.
pub fn cubic_or_arc(seg: &Segment, tolerance: f64) -> (Vec<Segment>, f64) {
    match exact_cubic_or_arc(seg) {
        Some(exact) => (exact, 0.0),
        None if matches!(seg, Segment::BSpline(_)) => {
            let mut out = Vec::new();
            let mut dev = 0.0f64;
            for piece in seg.pieces() {
                let (s, d) = cubic_or_arc(&piece, tolerance);
                out.extend(s);
                dev = dev.max(d);
            }
            (out, dev)
        }
        None => approximate(seg, tolerance),
    }
}

/// The exact part of [`cubic_or_arc`]: the segment as lines, Bezier curves up to cubics and
/// elliptic arcs, or `None` when that needs an approximation.
pub fn exact_cubic_or_arc(seg: &Segment) -> Option<Vec<Segment>> {
    match seg {
        Segment::Line(_) | Segment::Arc(_) => Some(vec![seg.clone()]),
        Segment::Bezier(b) if b.degree() <= 3 => Some(vec![seg.clone()]),
        Segment::Bezier(_) => None,
        Segment::Rational(r) if r.is_polynomial() && r.degree() <= 3 => Bezier::new(r.points())
            .ok()
            .map(|b| vec![Segment::Bezier(b)]),
        Segment::Rational(r) => Arc::from_rational(r).map(|a| vec![Segment::Arc(a)]),
        Segment::BSpline(_) => {
            let mut out = Vec::new();
            for piece in seg.pieces() {
                out.extend(exact_cubic_or_arc(&piece)?);
            }
            Some(out)
        }
    }
}

fn approximate(seg: &Segment, tolerance: f64) -> (Vec<Segment>, f64) {
    let mut dev = 0.0f64;
    let mut out = Vec::new();
    for ((a, b), c) in cubic_pieces(seg, tolerance) {
        let cb = CubicBez { points: c };
        for k in 0..=32 {
            let t = k as f64 / 32.0;
            dev = dev.max(seg.eval(a + (b - a) * t).distance(cb.eval(t)));
        }
        if let Ok(b) = Bezier::new(c.to_vec()) {
            out.push(Segment::Bezier(b));
        }
    }
    (out, dev)
}

#[cfg(test)]
mod tests {
    use super::{BATCH, Cuts, SLACK, small_sin_cos, turn};
    use crate::vector::DVec2;

    /// xorshift64 in [0, 1).
    /// Makes the random cubic `p` one of the flattener's hard shapes: near a cusp (`kind`
    /// 1: the inner points swapped over), or straight with the handles uneven or backwards
    /// (2, drawing two numbers from `s`); other kinds leave it as it is.
    pub(super) fn reshape<V: super::Vector>(p: &mut [V; 4], kind: usize, s: &mut u64) {
        match kind {
            1 => p[2] = p[1] + (p[1] - p[0]) * 1e-3,
            2 => {
                let d = p[3] - p[0];
                p[1] = p[0] + d * (rng(s) * 3.0 - 1.0);
                p[2] = p[0] + d * (rng(s) * 3.0 - 1.0);
            }
            _ => {}
        }
    }

    pub(super) fn rng(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn small_sin_cos_is_within_rounding_of_the_library() {
        let mut state = 0x9E37_79B9_7F4A_7C15;
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            // Both ends of the range and tiny angles too.
            let d = match i {
                0 => 0.8,
                1 => -0.8,
                2 => 0.0,
                3 => 1e-300,
                _ => (rng(&mut state) * 2.0 - 1.0) * 0.8 * rng(&mut state).powi(i % 4),
            };
            let (s, c) = small_sin_cos(d);
            let (ls, lc) = d.sin_cos();
            worst = worst.max((s - ls).abs() / f64::EPSILON.max(ls.abs() * f64::EPSILON));
            worst = worst.max((c - lc).abs() / f64::EPSILON);
        }
        // In units of the last place: the library's own error is under one.
        assert!(worst <= 2.0, "small_sin_cos off by {worst} ulp");
    }

    #[test]
    fn cuts_placed_in_one_pass_are_the_cuts_placed_bin_by_bin() {
        let mut state = 0x5DEE_CE66_D1CE_4E5B;
        let (mut narrow, mut wide) = (0, 0);
        for round in 0..20_000 {
            // Densities of 16 bins, some of them zero (straight stretches), some spiky.
            let mut cum = [0.0f64; 17];
            for j in 0..16 {
                let g = match round % 4 {
                    0 => rng(&mut state),
                    1 if rng(&mut state) < 0.3 => 0.0,
                    2 => rng(&mut state).powi(6),
                    _ => 0.1 + rng(&mut state),
                };
                cum[j + 1] = cum[j] + g;
            }
            let pieces = 1 + (rng(&mut state) * 40.0) as usize;
            let cuts = Cuts::<4, 16>::new(&cum, pieces);
            if !cuts.narrow {
                wide += 1;
                continue;
            }
            narrow += 1;
            let mut once = [f64::NAN; BATCH + 1 + SLACK];
            cuts.fill_once(&mut once);
            let mut by_bin = [f64::NAN; BATCH + 1 + SLACK];
            let mut general = Cuts::<4, 16>::new(&cum, pieces);
            let n = general.fill(&mut by_bin);
            assert_eq!(n, pieces - 1, "cuts of {pieces} pieces over {cum:?}");
            for i in 1..pieces {
                assert_eq!(
                    once[i].to_bits(),
                    by_bin[i].to_bits(),
                    "cut {i} of {pieces}"
                );
                assert!(
                    i == 1 || once[i] >= once[i - 1],
                    "cuts out of order: {once:?}"
                );
            }
        }
        // Both kinds of plan came up, the one-pass kind most often.
        assert!(
            narrow > 10_000 && wide > 1_000,
            "{narrow} narrow, {wide} wide"
        );
    }

    /// The chords of an ellipse four at a time (`arc4::chords`, with AVX2 and FMA) are the
    /// portable code's: as many, at the same angles but for the roundings of their sines and
    /// cosines (a few units in the last place of the ellipse's size and centre), on arcs of every
    /// sweep, start (beyond `arc4`'s reduction too), size and eccentricity, at tolerances
    /// from coarse to fine.
    #[test]
    fn ellipse_chords_four_at_a_time_are_the_portable_ones() {
        use crate::path::Arc;
        if !super::plane::tests::has_avx2() {
            return;
        }
        let mut s = 61u64;
        let mut checked = 0;
        for i in 0..3000 {
            let r = 10f64.powf(rng(&mut s) * 8.0 - 4.0);
            let ratio = 10f64.powf(rng(&mut s) * 3.0);
            let turn = rng(&mut s) * std::f64::consts::TAU;
            let start = match i % 7 {
                0 => 2e5 + rng(&mut s),
                1 => -1e6 * rng(&mut s),
                _ => (rng(&mut s) - 0.5) * 20.0,
            };
            let sweep = (rng(&mut s) - 0.5) * 4.0 * std::f64::consts::PI;
            let Ok(a) = Arc::in_xy([1.0, -2.0], [r, r / ratio], turn, start, sweep) else {
                continue;
            };
            let tolerance = r * 10f64.powf(-1.0 - rng(&mut s) * 5.0);
            let (uu, uv, vv) = (a.u.dot(a.u), a.u.dot(a.v), a.v.dot(a.v));
            let tr = uu + vv;
            let det = (uu * vv - uv * uv).max(0.0);
            let sigma = (tr / 2.0 + ((tr * tr / 4.0 - det).max(0.0)).sqrt()).sqrt();
            let k = det.sqrt();
            if !(k > 0.0 && sigma > tolerance && sigma - k / sigma > 1e-9 * sigma) {
                continue;
            }
            let (mut four, mut portable) = (Vec::<DVec2>::new(), Vec::<DVec2>::new());
            super::flatten_ellipse(&a, tolerance, k, sigma, true, &mut four);
            super::flatten_ellipse(&a, tolerance, k, sigma, false, &mut portable);
            assert_eq!(four.len(), portable.len(), "arc {i}: {a:?} at {tolerance}");
            for (p, q) in four.iter().zip(&portable) {
                // Within a few ulp of the centre's coordinates and the arc's size.
                assert!(
                    p.distance(*q) <= 1e-12 * (r + 3.0),
                    "arc {i}: {p} against {q}"
                );
            }
            checked += 1;
        }
        assert!(checked > 2000, "{checked} arcs checked");
    }

    #[test]
    fn turned_angles_stay_on_the_circle_and_drift_below_1e_13() {
        let mut state = 0x2545_F491_4F6C_DD1D;
        let mut worst_len: f64 = 0.0;
        let mut worst_angle: f64 = 0.0;
        for _ in 0..2_000 {
            let mut t = (rng(&mut state) - 0.5) * 40.0;
            let mut sc = t.sin_cos();
            // 63 turns, as between two of flatten_ellipse's library calls.
            for _ in 0..63 {
                let next = t + (rng(&mut state) - 0.5) * 1.6;
                sc = turn((t, sc), next);
                t = next;
            }
            let (s, c) = sc;
            worst_len = worst_len.max(((s * s + c * c).sqrt() - 1.0).abs());
            let (ls, lc) = t.sin_cos();
            // The angle between (c, s) and the library's direction at t.
            worst_angle = worst_angle.max((s * lc - c * ls).abs());
        }
        assert!(worst_len <= 8.0 * f64::EPSILON, "length off by {worst_len}");
        assert!(worst_angle <= 1e-13, "angle drifted by {worst_angle}");
        println!("length within {worst_len:e} of 1, angle within {worst_angle:e}");
    }

    #[test]
    fn a_cubic_in_a_plane_of_3d_flattens_as_the_plane_cubic() {
        let mut s = 11u64;
        let (mut two, mut three) = (Vec::new(), Vec::new());
        for i in 0..3000 {
            let p: [crate::vector::DVec2; 4] = core::array::from_fn(|_| {
                crate::vector::DVec2::new(rng(&mut s) * 100.0, rng(&mut s) * 100.0)
            });
            let z = rng(&mut s) * 20.0 - 10.0;
            let tolerance = [0.1, 0.01, 0.3][i % 3];
            two.clear();
            three.clear();
            super::flatten_bezier(&p, tolerance, &mut two);
            let p3 = p.map(|q| q.extend(z));
            super::flatten_bezier(&p3, tolerance, &mut three);
            assert_eq!(two.len(), three.len(), "cubic {i}");
            for (a, b) in two.iter().zip(&three) {
                assert_eq!(
                    (a.x.to_bits(), a.y.to_bits()),
                    (b.x.to_bits(), b.y.to_bits())
                );
                assert_eq!(b.z, z);
            }
        }
    }

    /// The AVX-512 build of the one-cubic flattener gives the AVX2 build's vertices, bit
    /// for bit, in the plane and in space, from one piece to thousands, through the plane
    /// path, the batches, the halved pieces and the scaled exact path.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx512_build_is_the_avx2_build_bit_for_bit() {
        use crate::vector::{DVec2, DVec3};
        if !super::plane::tests::has_avx2() || !super::has_avx512() {
            eprintln!("no AVX-512 here: its build of the flattener is not used, and not tested");
            return;
        }
        let mut s = 0x5EED_0026u64;
        let (mut vertices, mut most) = (0, 0);
        for run in 0..3000usize {
            let size = 10f64.powi((run % 13) as i32 - 6) * if run % 97 == 5 { 1e110 } else { 1.0 };
            let tolerance = size * 10f64.powf(-8.0 * rng(&mut s));
            let mut p: [DVec3; 4] = core::array::from_fn(|_| {
                DVec3::new(rng(&mut s) - 0.5, rng(&mut s) - 0.5, rng(&mut s) - 0.5) * size
            });
            reshape(&mut p, run % 4, &mut s);
            fn both<V: super::Vector>(p: [V; 4], tolerance: f64) -> (Vec<V>, Vec<V>) {
                let cb = crate::bezier::CubicBez::new(p[0], p[1], p[2], p[3]);
                let (mut wide, mut narrow) = (Vec::new(), Vec::new());
                // SAFETY: AVX2, FMA, AVX-512F and AVX-512VL are present (checked above).
                unsafe {
                    super::flatten_cubic_avx512(&cb, tolerance, &mut wide);
                    super::flatten_cubic_avx2(&cb, tolerance, &mut narrow);
                }
                (wide, narrow)
            }
            let (wide, narrow) = both(p.map(|v| DVec2::new(v.x, v.y)), tolerance);
            let bits = |v: &DVec2| (v.x.to_bits(), v.y.to_bits());
            assert!(
                wide.iter().map(bits).eq(narrow.iter().map(bits)),
                "run {run}, plane"
            );
            vertices += wide.len();
            most = most.max(wide.len());
            let (wide, narrow) = both(p, tolerance);
            let bits = |v: &DVec3| (v.x.to_bits(), v.y.to_bits(), v.z.to_bits());
            assert!(
                wide.iter().map(bits).eq(narrow.iter().map(bits)),
                "run {run}, space"
            );
            vertices += wide.len();
        }
        assert!(
            vertices > 200_000 && most > 1000,
            "{vertices} vertices, {most} at most"
        );
    }

    #[test]
    fn flatten_cubics_is_flatten_bezier_cubic_by_cubic() {
        use crate::vector::{DVec2, DVec3};
        let mut s = 23u64;
        for run in 0..400 {
            let len = 1 + run % 21;
            let size = 10f64.powi((run % 9) as i32 - 4);
            let tolerance = size * 10f64.powf(-4.0 * rng(&mut s));
            let two: Vec<[DVec2; 4]> = (0..len)
                .map(|i| {
                    let mut p: [DVec2; 4] = core::array::from_fn(|_| {
                        DVec2::new(rng(&mut s) - 0.5, rng(&mut s) - 0.5) * size
                    });
                    if (run + i) % 53 == 7 {
                        p[2].x = f64::NAN;
                    }
                    p
                })
                .collect();
            // In a plane of z (a whole block out of it now and then, or one cubic).
            let z = rng(&mut s) * size;
            let three: Vec<[DVec3; 4]> = two
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let mut q = p.map(|v| v.extend(z));
                    if run % 5 == 3 && i == len / 2 {
                        q[1].z += size * 0.1;
                    }
                    q
                })
                .collect();
            fn check<V: super::Vector>(cubics: &[[V; 4]], tolerance: f64, what: &str) {
                let (mut got, mut ends) = (vec![cubics[0][0]], vec![]);
                super::flatten_cubics(cubics, tolerance, &mut got, Some(&mut ends));
                let (mut want, mut want_ends) = (vec![cubics[0][0]], vec![]);
                for c in cubics {
                    super::flatten_bezier(c, tolerance, &mut want);
                    want_ends.push(want.len());
                }
                assert_eq!(ends, want_ends, "{what}");
                let bits = |v: &V| {
                    (0..V::DIM)
                        .map(|k| v.coord(k).to_bits())
                        .collect::<Vec<_>>()
                };
                assert!(
                    got.iter().zip(&want).all(|(g, w)| bits(g) == bits(w)),
                    "{what}: vertices differ"
                );
            }
            check(&two, tolerance, &format!("run {run}, 2D"));
            check(&three, tolerance, &format!("run {run}, 3D"));
        }
    }

    #[test]
    fn a_subpath_flattens_its_cubics_as_each_segment_does() {
        use super::{Segment, Subpath};
        use crate::bezier::{Bezier, RationalBezier};
        use crate::vector::DVec3;
        let mut s = 29u64;
        for n in 0..200 {
            let mut at = DVec3::new(0.0, 0.0, 2.5);
            let mut segments = Vec::new();
            for i in 0..1 + n % 30 {
                let mut next =
                    || at + DVec3::new(rng(&mut s) * 20.0 - 10.0, rng(&mut s) * 20.0 - 10.0, 0.0);
                let (a, b, c) = (next(), next(), next());
                segments.push(match (n + i) % 6 {
                    0 => Segment::Line([at, a]),
                    1 => Segment::Bezier(Bezier::new(vec![at, a, b]).expect("3 points")),
                    2 => Segment::Rational(
                        RationalBezier::new(&[at, a, b], &[1.0, 0.7, 1.0]).expect("3 points"),
                    ),
                    _ => Segment::Bezier(Bezier::new(vec![at, a, b, c]).expect("4 points")),
                });
                at = segments.last().map_or(at, Segment::end);
            }
            let sub = Subpath::new(segments, false);
            let tolerance = [0.1, 0.003, 1.0][n % 3];
            let mut want = vec![sub.segments[0].start()];
            for seg in &sub.segments {
                super::flatten(seg, tolerance, &mut want);
            }
            let got = sub.flatten(tolerance);
            assert_eq!(got.len(), want.len(), "subpath {n}");
            assert!(
                got.iter()
                    .zip(&want)
                    .all(|(g, w)| g.to_array().map(f64::to_bits) == w.to_array().map(f64::to_bits))
            );
        }
    }

    /// The cubic's point at `t` as the kernel evaluates it: Horner's rule with fused
    /// multiply-adds.
    pub(super) fn fused_point(pw: &super::Power<DVec2>, t: f64) -> DVec2 {
        let [c0, c1, c2, c3] = pw.c;
        let horner = |k: usize| {
            let c = |v: DVec2| v.to_array()[k];
            c(c3).mul_add(t, c(c2)).mul_add(t, c(c1)).mul_add(t, c(c0))
        };
        DVec2::new(horner(0), horner(1))
    }

    /// The kernel's bound on the chord from `(ta, a)` to `(tb, b)`, chord by chord: the
    /// full check of the plane kernel and of the plane batches with FMA.
    pub(super) fn fused_chord_within(
        pw: &super::Power<DVec2>,
        (ta, a): (f64, DVec2),
        (tb, b): (f64, DVec2),
        tol: f64,
    ) -> bool {
        let [s0, s1] = pw.s;
        let s = [s0.x, s0.y, s1.x, s1.y];
        super::plane_within::<true>(s, (ta, a.x, a.y), (tb, b.x, b.y), tol * tol)
    }

    /// The batches' quick check of step 3 ([`super::lean`]) is a sufficient condition for
    /// the full one as computed, fused and not: chords of random cubics (spread, near a
    /// cusp, straight with uneven handles), of every width, at sizes from 1e-60 to 1e60,
    /// with the check across out of the way (a tolerance that makes the room as large as it
    /// gets). Both outcomes of the quick check occur, and chords near its limit are among
    /// those tried.
    #[test]
    fn the_quick_check_along_the_chord_implies_the_full_one() {
        use super::{CubicBez, Power, lean, plane_within};
        let mut s = 0x5DEE_CE66_D1CE_4E5Bu64;
        let (mut quick, mut open, mut near) = (0, 0, 0);
        for i in 0..20_000 {
            let size = 10f64.powi((i % 13) * 10 - 60);
            let mut p: [DVec2; 4] =
                core::array::from_fn(|_| DVec2::new(rng(&mut s) - 0.5, rng(&mut s) - 0.5) * size);
            reshape(&mut p, (i % 3) as usize, &mut s);
            let pw = Power::new(&CubicBez::new(p[0], p[1], p[2], p[3]));
            let k = lean(&pw);
            let sv = [pw.s[0].x, pw.s[0].y, pw.s[1].x, pw.s[1].y];
            let ta = rng(&mut s);
            let tb = (ta + rng(&mut s).powi(4)).min(1.0);
            let (a, b) = (fused_point(&pw, ta), fused_point(&pw, tb));
            let (dx, dy) = (b.x - a.x, b.y - a.y);
            let dd = dx.mul_add(dx, dy * dy);
            let h2 = (tb - ta) * (tb - ta);
            let q = h2 * h2 * k;
            if !(dd >= f64::MIN_POSITIVE) {
                continue;
            }
            // The room `tol2 dd` about f64::MAX / 4, so that only step 3 can fail.
            let tol2 = f64::MAX / 4.0 / dd;
            if q <= dd {
                quick += 1;
                near += usize::from(q > 0.5 * dd);
                let (ea, eb) = ((ta, a.x, a.y), (tb, b.x, b.y));
                assert!(
                    plane_within::<true>(sv, ea, eb, tol2)
                        && plane_within::<false>(sv, ea, eb, tol2),
                    "cubic {i}: {p:?}, chord {ta} to {tb}"
                );
            } else {
                open += 1;
            }
        }
        assert!(
            quick > 5000 && open > 2000 && near > 500,
            "{quick} {open} {near}"
        );
    }

    /// The portable flattener (what machines without AVX2 and FMA run, which this one does
    /// not otherwise) stays within its tolerance, in 2D and 3D, with about the chords of the
    /// vector one.
    #[test]
    fn the_portable_flattener_stays_within_its_tolerance() {
        use super::{CubicBez, distance_to_polyline, flatten_cubic_body};
        use crate::vector::DVec3;
        let mut s = 43u64;
        let (mut portable, mut vector) = (0, 0);
        for i in 0..1500 {
            let p: [DVec3; 4] = core::array::from_fn(|_| {
                DVec3::new(
                    rng(&mut s),
                    rng(&mut s),
                    if i % 2 == 0 { 0.0 } else { rng(&mut s) },
                ) * 100.0
            });
            let tolerance = 10f64.powf(-3.0 * rng(&mut s));
            let c = CubicBez::new(p[0], p[1], p[2], p[3]);
            let mut out = vec![p[0]];
            flatten_cubic_body::<DVec3, false>(&c, tolerance, &mut out);
            let q = p.map(|v| v.truncate());
            let mut plane = vec![q[0]];
            flatten_cubic_body::<DVec2, false>(
                &CubicBez::new(q[0], q[1], q[2], q[3]),
                tolerance,
                &mut plane,
            );
            let lifted: Vec<DVec3> = plane.iter().map(|v| v.extend(0.0)).collect();
            let flat = |v: DVec3| v.truncate().extend(0.0);
            for (poly, flat_only) in [(&out, false), (&lifted, true)] {
                let at = |v: DVec3| if flat_only { flat(v) } else { v };
                assert_eq!(poly.last(), Some(&at(p[3])), "cubic {i}");
                for k in 0..=400 {
                    let d = distance_to_polyline(at(c.eval(k as f64 / 400.0)), poly);
                    assert!(
                        d <= tolerance * (1.0 + 1e-9),
                        "cubic {i}: {d} over {tolerance}"
                    );
                }
            }
            portable += plane.len() - 1;
            let mut fast = vec![q[0]];
            super::flatten_bezier(&q, tolerance, &mut fast);
            vector += fast.len() - 1;
        }
        assert!(
            (portable as f64 - vector as f64).abs() <= 0.01 * vector as f64,
            "{portable} chords against {vector}"
        );
    }

    /// 3000 random cubics (sizes 1e-3 to 1e3) with random nodes through [`super::Batch`]'s
    /// flush, against the chords that `within` proves (and `halve`s the others) on the nodes
    /// that `point` evaluates, chord by chord, bit for bit.
    fn batch_matches<V: super::Vector, const R: usize, const FMA: bool>(
        seed: u64,
        random: impl Fn(&mut u64) -> V,
        point: impl Fn(&super::Power<V>, f64) -> V,
        within: impl Fn(&super::Power<V>, &super::Node<V>, &super::Node<V>, f64) -> bool,
    ) {
        use super::{Batch, Node, Power, halve};
        use crate::bezier::CubicBez;
        let mut s = seed;
        let (mut chords, mut failed) = (0, 0);
        for i in 0..3000 {
            let size = 10f64.powi((i % 7) as i32 - 3);
            let p: [V; 4] = core::array::from_fn(|_| random(&mut s) * size);
            let pw = Power::new(&CubicBez::new(p[0], p[1], p[2], p[3]));
            let tolerance = size * 10f64.powi(-((i % 5) as i32) - 1);
            let n = 1 + i % BATCH;
            let mut t: Vec<f64> = (1..n).map(|_| rng(&mut s)).collect();
            t.sort_by(f64::total_cmp);
            t.push(1.0);
            let mut batch = Batch::<R>::new(p[0]);
            batch.t[1..=n].copy_from_slice(&t);
            batch.len = n;
            let mut got = Vec::new();
            batch.flush::<V, FMA, false>(&pw, tolerance, Some(p[3]), &mut got);
            let mut want = Vec::new();
            let node = |t: f64, p: V| Node {
                t,
                p,
                s: pw.s[0] + pw.s[1] * t,
            };
            let mut a = node(0.0, p[0]);
            for (k, &tb) in t.iter().enumerate() {
                let b = node(tb, if k + 1 == n { p[3] } else { point(&pw, tb) });
                chords += 1;
                if within(&pw, &a, &b, tolerance) {
                    want.push(b.p);
                } else {
                    failed += 1;
                    halve(&pw, a, b, tolerance, &mut want);
                }
                a = b;
            }
            assert_eq!(got, want, "cubic {i}, {n} nodes");
        }
        assert!(
            failed > 1000 && chords - failed > 10_000,
            "{failed} of {chords} failed"
        );
    }

    #[test]
    fn batched_plane_proofs_with_fma_emit_what_the_kernel_form_proves() {
        batch_matches::<DVec2, 2, true>(
            41,
            |s| DVec2::new(rng(s), rng(s)),
            fused_point,
            |pw, a, b, tol| fused_chord_within(pw, (a.t, a.p), (b.t, b.p), tol),
        );
    }

    #[test]
    fn batched_3d_proofs_emit_what_chord_within_proves() {
        use crate::vector::DVec3;
        batch_matches::<DVec3, 4, false>(
            5,
            |s| DVec3::new(rng(s), rng(s), rng(s)),
            |pw, t| pw.node(t).p,
            |_, a, b, tol| super::chord_within(a, b, tol),
        );
    }
}
