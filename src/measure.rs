//! Layer 4: measures on segments and subpaths: arc length (adaptive Gauss-Legendre) and
//! its inverse, nearest point, bounds, and flattening to polylines within a guaranteed
//! tolerance.

use crate::bezier::Bezier;
use crate::path::{Arc, Segment, Subpath};
use crate::vector::{DVec3, Vector};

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
/// two halves agree within its share of `accuracy`. At most 2^24 leaves.
fn integrate<F: Fn(f64) -> f64>(f: &F, a: f64, b: f64, accuracy: f64) -> f64 {
    fn go<F: Fn(f64) -> f64>(f: &F, a: f64, b: f64, whole: f64, acc: f64, depth: u32) -> f64 {
        let m = (a + b) / 2.0;
        let (l, r) = (gauss(f, a, m), gauss(f, m, b));
        if depth >= 24 || (l + r - whole).abs() <= acc || (l + r).is_nan() || (l + r).is_infinite()
        {
            // Richardson-like: the halves are the better estimate.
            return l + r;
        }
        go(f, a, m, l, acc / 2.0, depth + 1) + go(f, m, b, r, acc / 2.0, depth + 1)
    }
    let whole = gauss(f, a, b);
    go(f, a, b, whole, accuracy.max(f64::MIN_POSITIVE), 0)
}

/// The arc length of segment `s` between parameters `t0` and `t1`, to within about
/// `accuracy` (absolute, in units of length): the error estimate of the adaptive rule,
/// which is reliable for smooth speed; at a cusp (zero speed) the rule subdivides until
/// its depth limit.
pub fn arc_length(s: &Segment, t0: f64, t1: f64, accuracy: f64) -> f64 {
    match s {
        Segment::Line([a, b]) => a.distance(*b) * (t1 - t0).abs(),
        Segment::Bezier(b) => {
            let d = b.derivative();
            integrate(&|t| d.eval(t).length(), t0, t1, accuracy).abs()
        }
        _ => integrate(&|t| s.eval_derivative(t).length(), t0, t1, accuracy).abs(),
    }
}

/// The parameter `t` in [0, 1] at which the arc length from 0 reaches `length` (clamped to
/// the segment's length), to within about `accuracy` in length. Newton steps on
/// `L(t) - length` with bisection as a safeguard.
pub fn parameter_at_length(s: &Segment, length: f64, accuracy: f64) -> f64 {
    let total = arc_length(s, 0.0, 1.0, accuracy / 4.0);
    if length.is_nan() || length <= 0.0 || total == 0.0 {
        return 0.0;
    }
    if length >= total {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut t = length / total;
    for _ in 0..100 {
        let f = arc_length(s, 0.0, t, accuracy / 4.0) - length;
        if f.abs() <= accuracy {
            return t;
        }
        if f > 0.0 {
            hi = t;
        } else {
            lo = t;
        }
        let speed = s.eval_derivative(t).length();
        let newton = t - f / speed;
        t = if speed > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            (lo + hi) / 2.0
        };
    }
    t
}

/// The point of segment `s` nearest to `q`, as `(t, distance)`.
///
/// Exact for lines. For curves: the distance is minimized over `16 (degree + 1)` samples
/// (64 for arcs), then refined by Newton's method on `(P(t) - q) . P'(t) = 0` around the
/// best samples, and compared with both end points. A minimum narrower than the sample
/// spacing can be missed; refine by splitting the segment where that matters.
pub fn nearest(s: &Segment, q: DVec3) -> (f64, f64) {
    if let Segment::Line([a, b]) = s {
        let d = *b - *a;
        let l2 = d.length_squared();
        let t = if l2 > 0.0 {
            ((q - *a).dot(d) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        return (t, a.lerp_to(*b, t).distance(q));
    }
    let n = match s {
        Segment::Bezier(b) => 16 * (b.degree() + 1),
        Segment::Rational(r) => 16 * (r.degree() + 1),
        _ => 64,
    };
    let dist = |t: f64| s.eval(t).distance(q);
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
            let r = newton_nearest(s, q, t, 1.0 / n as f64);
            if r.1 < best.1 {
                best = r;
            }
        }
    }
    best
}

fn newton_nearest(s: &Segment, q: DVec3, t0: f64, width: f64) -> (f64, f64) {
    let (lo, hi) = ((t0 - width).max(0.0), (t0 + width).min(1.0));
    let mut t = t0;
    for _ in 0..32 {
        let p = s.eval(t) - q;
        let d1 = s.eval_derivative(t);
        let d2 = s.eval_second_derivative(t);
        let g = p.dot(d1);
        let dg = d1.dot(d1) + p.dot(d2);
        if dg <= 0.0 || !dg.is_finite() {
            break;
        }
        let next = (t - g / dg).clamp(lo, hi);
        if (next - t).abs() <= 1e-15 {
            t = next;
            break;
        }
        t = next;
    }
    (t, s.eval(t).distance(q))
}

/// An axis-aligned box `(min, max)` containing the segment: exact for lines, arcs and
/// Bezier curves up to degree 3; the control polygon's box for higher degrees and for
/// rational curves.
pub fn bounds(s: &Segment) -> (DVec3, DVec3) {
    match s {
        Segment::Line([a, b]) => (a.min(*b), a.max(*b)),
        Segment::Bezier(b) => b.bounds(),
        Segment::Rational(r) => {
            let p = r.points();
            p.iter()
                .fold((p[0], p[0]), |(lo, hi), q| (lo.min(*q), hi.max(*q)))
        }
        Segment::Arc(a) => arc_bounds(a),
    }
}

fn arc_bounds(a: &Arc) -> (DVec3, DVec3) {
    let (p0, p1) = (a.eval(0.0), a.eval(1.0));
    let (mut lo, mut hi) = (p0.min(p1), p0.max(p1));
    let (start, end) = if a.sweep >= 0.0 {
        (a.start, a.start + a.sweep)
    } else {
        (a.start + a.sweep, a.start)
    };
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

/// The largest distance of a control polygon's interior points from its chord: by the
/// convex hull property, no point of the curve is farther from the chord.
fn hull_deviation<V: Vector>(p: &[V]) -> f64 {
    let (a, b) = (p[0], p[p.len() - 1]);
    p[1..p.len() - 1]
        .iter()
        .map(|q| distance_to_chord(*q, a, b))
        .fold(0.0, f64::max)
}

/// Appends to `out` the vertices of a polyline that stays within `tolerance` of the Bezier
/// curve with control points `points` (the first vertex, `points[0]`, is not appended).
///
/// The bound is guaranteed, not estimated: a piece is emitted as a chord only when every
/// control point of the piece lies within `tolerance` of that chord, and the piece lies in
/// the convex hull of its control points. Pieces that are not flat enough are cut into `k`
/// equal parameter steps, `k = ceil(sqrt(deviation / tolerance))` (deviation shrinks with the
/// square of the step). Non-finite input, or a tolerance that is not positive, appends the
/// end point only.
pub fn flatten_bezier<V: Vector>(points: &[V], tolerance: f64, out: &mut Vec<V>) {
    let Some(&last) = points.last() else {
        return;
    };
    if tolerance.is_nan() || tolerance <= 0.0 || !points.iter().all(|p| p.is_finite_vec()) {
        out.push(last);
        return;
    }
    let Ok(curve) = Bezier::from_slice(points) else {
        out.push(last);
        return;
    };
    // Work list of (t0, t1, depth), processed left to right.
    let mut stack: Vec<(f64, f64, u32)> = vec![(0.0, 1.0, 0)];
    while let Some((t0, t1, depth)) = stack.pop() {
        let piece = curve.subsegment(t0, t1);
        let dev = hull_deviation(piece.points());
        if dev <= tolerance || depth >= 40 || t1 - t0 <= 1e-15 {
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

/// Appends the vertices of a polyline within `tolerance` of segment `s` (not its start).
/// Bezier and rational segments use [`flatten_bezier`] (the convex hull bound holds for
/// positive weights); arcs take equal angle steps with the chord error bounded by
/// `sigma (1 - cos(step / 2))`, `sigma` the largest stretch of the ellipse.
pub fn flatten(s: &Segment, tolerance: f64, out: &mut Vec<DVec3>) {
    match s {
        Segment::Line([_, b]) => out.push(*b),
        Segment::Bezier(b) => flatten_bezier(b.points(), tolerance, out),
        Segment::Rational(r) => {
            // Flatten the rational curve by its own hull: subdivide the homogeneous curve.
            flatten_rational(r, tolerance, out);
        }
        Segment::Arc(a) => {
            let (uu, uv, vv) = (a.u.dot(a.u), a.u.dot(a.v), a.v.dot(a.v));
            let tr = uu + vv;
            let det = uu * vv - uv * uv;
            let sigma = (tr / 2.0 + ((tr * tr / 4.0 - det).max(0.0)).sqrt()).sqrt();
            let n = if tolerance > 0.0 && sigma > tolerance {
                // Largest step with sigma (1 - cos(step / 2)) <= tolerance.
                let step = 2.0 * (1.0 - tolerance / sigma).acos();
                ((a.sweep.abs() / step).ceil() as usize).clamp(1, 1 << 20)
            } else {
                1
            };
            for k in 1..=n {
                out.push(if k == n {
                    a.eval(1.0)
                } else {
                    a.eval(k as f64 / n as f64)
                });
            }
        }
    }
}

fn flatten_rational(
    r: &crate::bezier::RationalBezier<DVec3>,
    tolerance: f64,
    out: &mut Vec<DVec3>,
) {
    let mut stack = vec![(r.clone(), 0u32)];
    while let Some((piece, depth)) = stack.pop() {
        let pts = piece.points();
        let dev = hull_deviation(&pts);
        if tolerance.is_nan()
            || tolerance <= 0.0
            || dev <= tolerance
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

impl Subpath {
    /// The polyline through the subpath within `tolerance`, starting at the first segment's
    /// start (see [`flatten`]). Empty for a subpath without segments.
    pub fn flatten(&self, tolerance: f64) -> Vec<DVec3> {
        let mut out = Vec::new();
        if let Some(first) = self.segments.first() {
            out.push(first.start());
        }
        for s in &self.segments {
            flatten(s, tolerance, &mut out);
        }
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
