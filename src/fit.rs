//! Fitting noisy polylines with smooth cubic Bezier splines within a tolerance: Schneider's
//! algorithm ("An Algorithm for Automatically Fitting Digitized Curves", Graphics Gems, 1990)
//! with its known weaknesses fixed.
//!
//! - End tangents come from a least-squares direction over the points within a window, not
//!   from the two nearest points (which follow the noise).
//! - Newton reparameterization runs on every attempt, clamped to `[0, 1]`, until the error
//!   stops improving.
//! - There is no limit on the number of points; the recursion is an explicit stack.
//! - Corners are found by angle at a scale above the noise, and kept.
//! - Every input point lies within the tolerance of the output: a segment is accepted only
//!   when every one of its points is within the tolerance of the curve at that point's own
//!   parameter (an upper bound on its distance to the curve); a run that cannot be fitted is
//!   split down to straight lines through its points, which meet the bound trivially.
//! - Handles never leave a bounded neighbourhood of the input: each handle is at most the
//!   arc length of the points it fits, so control points lie within that distance of the
//!   segment's end points (kurbo issue #604 reported a control point 19 000 units away).

use crate::path::{Segment, Subpath};
use glam::DVec3;

/// How to fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions {
    /// The largest distance allowed between an input point and the output curve.
    pub tolerance: f64,
    /// A point where the polyline turns by more than this (radians), measured between
    /// chords longer than the noise, is a corner: the curve passes through it without
    /// tangent continuity. Default 45 degrees.
    pub corner_angle: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            tolerance: 1e-3,
            corner_angle: 45f64.to_radians(),
        }
    }
}

/// The result of [`fit`].
#[derive(Clone, Debug)]
pub struct Fit {
    /// Cubic Bezier segments (lines for runs of two points), G1 except at corners.
    pub subpath: Subpath,
    /// The largest distance from an input point to the curve, bounded from above by the
    /// distance to the point at its fitted parameter. At most the tolerance.
    pub max_error: f64,
    /// Indices (into the input) of the points kept as corners.
    pub corners: Vec<usize>,
}

/// Why a polyline cannot be fitted.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum FitError {
    /// Fewer than two distinct points.
    TooFewPoints,
    /// A coordinate is NaN or infinite.
    NonFinite {
        /// Index of the point.
        index: usize,
    },
    /// The tolerance is not positive and finite.
    BadTolerance(f64),
}

impl core::fmt::Display for FitError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FitError::TooFewPoints => write!(f, "fitting needs at least two distinct points"),
            FitError::NonFinite { index } => write!(f, "point {index} is not finite"),
            FitError::BadTolerance(t) => write!(f, "tolerance {t} is not positive and finite"),
        }
    }
}

impl std::error::Error for FitError {}

/// Fits the points with a chain of cubic Bezier segments within `opts.tolerance`. With
/// `closed`, the chain returns to the first point, smoothly unless it is a corner.
pub fn fit(points: &[DVec3], closed: bool, opts: &FitOptions) -> Result<Fit, FitError> {
    let tol = opts.tolerance;
    if !(tol > 0.0 && tol.is_finite()) {
        return Err(FitError::BadTolerance(tol));
    }
    if let Some(index) = points.iter().position(|p| !p.is_finite()) {
        return Err(FitError::NonFinite { index });
    }
    // Drop exactly repeated points, remembering where each kept point came from.
    let eps = 0.0;
    let mut pts: Vec<DVec3> = Vec::with_capacity(points.len() + 1);
    let mut origin: Vec<usize> = Vec::with_capacity(points.len() + 1);
    for (i, p) in points.iter().enumerate() {
        if pts.last().is_none_or(|q| q.distance(*p) > eps) {
            pts.push(*p);
            origin.push(i);
        }
    }
    let mut closed = closed;
    // A polyline that ends where it starts is closed (three points that do are a fold,
    // not a loop).
    if pts.len() > 3 && pts[0].distance(pts[pts.len() - 1]) <= eps {
        pts.pop();
        origin.pop();
        closed = true;
    }
    if pts.len() < 2 {
        return Err(FitError::TooFewPoints);
    }
    if closed && pts.len() < 3 {
        closed = false;
    }
    if closed {
        pts.push(pts[0]);
        origin.push(origin[0]);
    }
    let n = pts.len();
    let scale = noise_scale(&pts, tol);
    // Corners by angle at a scale of several tolerances.
    let corners: Vec<usize> = corner_points(&pts, scale, closed, opts.corner_angle);
    // Runs between corners. A closed curve with corners starts at its first corner; one
    // without starts at point 0, with a shared tangent there.
    let mut segs: Vec<Segment> = Vec::new();
    let mut max_error = 0.0f64;
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut rotate = 0;
    if closed && !corners.is_empty() {
        rotate = corners[0];
    }
    // Work on a rotated copy for closed curves, so every run is a contiguous slice.
    let work: Vec<DVec3> = if closed {
        (0..n - 1)
            .map(|k| pts[(k + rotate) % (n - 1)])
            .chain([pts[rotate]])
            .collect()
    } else {
        pts.clone()
    };
    let mut cuts: Vec<usize> = vec![0];
    for &c in &corners {
        let k = if closed {
            (c + n - 1 - rotate) % (n - 1)
        } else {
            c
        };
        if k != 0 {
            cuts.push(k);
        }
    }
    cuts.sort_unstable();
    cuts.push(n - 1);
    cuts.dedup();
    for w in cuts.windows(2) {
        runs.push((w[0], w[1]));
    }
    let smooth_closed = closed && corners.is_empty();
    for &(a, b) in &runs {
        let t_start = if smooth_closed && a == 0 {
            center_tangent(&work, 0, scale, true)
        } else {
            direction(&work[a..=b], 0, 1, scale, false)
        };
        let t_end = if smooth_closed && b == n - 1 {
            center_tangent(&work, 0, scale, true).map(|t| -t)
        } else {
            direction(&work[a..=b], b - a, -1, scale, false)
        };
        let err = fit_run(&work[a..=b], t_start, t_end, tol, scale, &mut segs);
        max_error = max_error.max(err);
    }
    let corners = corners.iter().map(|&c| origin[c]).collect::<Vec<_>>();
    Ok(Fit {
        subpath: Subpath::new(segs, closed),
        max_error,
        corners,
    })
}

/// The length below which the polyline's direction is noise: four tolerances, but no more
/// than a tenth of the whole length.
fn noise_scale(pts: &[DVec3], tol: f64) -> f64 {
    let total: f64 = pts.windows(2).map(|w| w[0].distance(w[1])).sum();
    (4.0 * tol).min(total / 10.0)
}

/// The direction from point `i` towards `step` (+1 ahead, -1 back): the least-squares
/// average of the chords to the points within `scale` (at least one point), normalized.
fn direction(pts: &[DVec3], i: usize, step: isize, scale: f64, wrap: bool) -> Option<DVec3> {
    let n = pts.len() as isize;
    let m = if wrap { n - 1 } else { n };
    let p = pts[i];
    let mut sum = DVec3::ZERO;
    let mut j = i as isize;
    for k in 0..m {
        j += step;
        if wrap {
            j = j.rem_euclid(m);
        } else if j < 0 || j >= n {
            break;
        }
        let d = pts[j as usize] - p;
        sum += d;
        if d.length() > scale || k >= 64 {
            break;
        }
    }
    let l = sum.length();
    (l > 0.0).then(|| sum / l)
}

/// The points where the polyline turns by more than `angle` between its mean directions
/// back and ahead over an arc length of `scale` (the mean of the chords from the point to
/// every point within that arc length). Points whose back or ahead window is shorter than
/// `scale` (near an open end) are not corners. Linear time: prefix sums of arc length and
/// positions, and two moving window ends.
fn corner_points(pts: &[DVec3], scale: f64, closed: bool, angle: f64) -> Vec<usize> {
    // For a closed curve, three laps of its distinct points, read in the middle lap.
    let m = if closed { pts.len() - 1 } else { pts.len() };
    let laps = if closed { 3 } else { 1 };
    let ext: Vec<DVec3> = (0..laps * m).map(|k| pts[k % m]).collect();
    let len = ext.len();
    let mut arc = vec![0.0; len];
    let mut sum = vec![DVec3::ZERO; len + 1];
    for k in 0..len {
        if k > 0 {
            arc[k] = arc[k - 1] + ext[k].distance(ext[k - 1]);
        }
        sum[k + 1] = sum[k] + ext[k];
    }
    let range = if closed {
        m..2 * m
    } else {
        1..m.saturating_sub(1)
    };
    let mut out = Vec::new();
    let (mut ahead, mut back) = (range.start, 0usize);
    for i in range {
        ahead = ahead.max(i);
        while ahead + 1 < len && arc[ahead] - arc[i] < scale {
            ahead += 1;
        }
        while back + 1 < i && arc[i] - arc[back + 1] >= scale {
            back += 1;
        }
        if arc[ahead] - arc[i] < scale || arc[i] - arc[back] < scale {
            continue;
        }
        let a = (sum[ahead + 1] - sum[i + 1]) - ext[i] * (ahead - i) as f64;
        let b = (sum[i] - sum[back]) - ext[i] * (i - back) as f64;
        if a.length() > 0.0 && b.length() > 0.0 && (-b).angle_between(a) > angle {
            out.push(i % m);
        }
    }
    out.sort_unstable();
    out
}

/// The tangent through point `i` from the points on both sides (ahead minus back).
fn center_tangent(pts: &[DVec3], i: usize, scale: f64, wrap: bool) -> Option<DVec3> {
    let a = direction(pts, i, 1, scale, wrap)?;
    let b = direction(pts, i, -1, scale, wrap)?;
    let t = a - b;
    let l = t.length();
    (l > 0.0).then(|| t / l)
}

fn bez(p: &[DVec3; 4], t: f64) -> DVec3 {
    let s = 1.0 - t;
    p[0] * (s * s * s) + p[1] * (3.0 * s * s * t) + p[2] * (3.0 * s * t * t) + p[3] * (t * t * t)
}

fn bez_d1(p: &[DVec3; 4], t: f64) -> DVec3 {
    let s = 1.0 - t;
    (p[1] - p[0]) * (3.0 * s * s) + (p[2] - p[1]) * (6.0 * s * t) + (p[3] - p[2]) * (3.0 * t * t)
}

fn bez_d2(p: &[DVec3; 4], t: f64) -> DVec3 {
    (p[2] - p[1] * 2.0 + p[0]) * (6.0 * (1.0 - t)) + (p[3] - p[2] * 2.0 + p[1]) * (6.0 * t)
}

/// Fits one run between corners; returns the largest error of its points.
fn fit_run(
    pts: &[DVec3],
    t_start: Option<DVec3>,
    t_end: Option<DVec3>,
    tol: f64,
    scale: f64,
    out: &mut Vec<Segment>,
) -> f64 {
    let chord = |a: usize, b: usize| pts[b] - pts[a];
    let fallback_t = |a: usize, b: usize| {
        let c = chord(a, b);
        let l = c.length();
        if l > 0.0 { c / l } else { DVec3::X }
    };
    let t0 = t_start.unwrap_or_else(|| fallback_t(0, pts.len() - 1));
    let t1 = t_end.unwrap_or_else(|| -fallback_t(0, pts.len() - 1));
    // (first, last, tangent at first pointing in, tangent at last pointing back)
    let mut stack = vec![(0usize, pts.len() - 1, t0, t1)];
    let mut pieces: Vec<(usize, Segment, f64)> = Vec::new();
    while let Some((a, b, ta, tb)) = stack.pop() {
        let run = &pts[a..=b];
        if run.len() == 2 {
            // Two points: the cubic through both with the run's end tangents (G1 with its
            // neighbours), or the line when those tangents lie along the chord.
            let (p, q) = (run[0], run[1]);
            let c = q - p;
            let l = c.length();
            let straight = ta.dot(c) >= l * (1.0 - 1e-12) && -tb.dot(c) >= l * (1.0 - 1e-12);
            let seg = if straight {
                Segment::Line([p, q])
            } else {
                match crate::Bezier::new(vec![p, p + ta * (l / 3.0), q + tb * (l / 3.0), q]) {
                    Ok(b) => Segment::Bezier(b),
                    Err(_) => Segment::Line([p, q]),
                }
            };
            pieces.push((a, seg, 0.0));
            continue;
        }
        let (curve, err, worst) = fit_cubic(run, ta, tb, tol);
        if err <= tol {
            pieces.push((
                a,
                Segment::Bezier(
                    crate::Bezier::new(curve.to_vec()).unwrap_or_else(|_| line_bezier(run)),
                ),
                err,
            ));
            continue;
        }
        // Split at the worst point (Schneider), with a shared tangent there for G1; a worst
        // point near an end of a long run that is far off would peel one point at a time,
        // so such a run is halved instead.
        let len = b - a;
        let at = a + worst;
        let split = if err > 4.0 * tol && (at < a + len / 8 || at > b - len / 8) {
            a + len / 2
        } else {
            at.clamp(a + 1, b - 1)
        };
        let tm = center_tangent(pts, split, scale, false)
            .unwrap_or_else(|| fallback_t(split - 1, split + 1));
        stack.push((split, b, tm, tb));
        stack.push((a, split, ta, -tm));
    }
    pieces.sort_by_key(|(a, _, _)| *a);
    let mut worst = 0.0f64;
    for (_, s, e) in pieces {
        worst = worst.max(e);
        out.push(s);
    }
    worst
}

fn line_bezier(run: &[DVec3]) -> crate::Bezier<DVec3> {
    let (p, q) = (run[0], run[run.len() - 1]);
    crate::Bezier::new(vec![p, p.lerp(q, 1.0 / 3.0), p.lerp(q, 2.0 / 3.0), q]).expect("finite")
}

/// One cubic through the run's end points with the given end tangent directions: chord
/// length parameters, least-squares handle lengths (Schneider's 2x2 system), Newton
/// reparameterization until the error stops improving. Returns the curve, its error (the
/// largest distance of a point to the curve at its parameter) and the index of the worst
/// point.
fn fit_cubic(run: &[DVec3], ta: DVec3, tb: DVec3, tol: f64) -> ([DVec3; 4], f64, usize) {
    let n = run.len();
    let mut u = Vec::with_capacity(n);
    u.push(0.0);
    for w in run.windows(2) {
        let last = *u.last().unwrap_or(&0.0);
        u.push(last + w[0].distance(w[1]));
    }
    let length = u[n - 1];
    if length > 0.0 {
        u.iter_mut().for_each(|x| *x /= length);
    }
    let (p0, p3) = (run[0], run[n - 1]);
    // A long run is first tried on every 8th point: when even that is far off, split at
    // once without the full least squares (the decision to split needs no guarantee; the
    // acceptance below always measures every point).
    if n > 256 {
        let sub: Vec<DVec3> = run.iter().step_by(8).copied().collect();
        let su: Vec<f64> = u.iter().step_by(8).copied().collect();
        let curve = handles(&sub, &su, p0, p3, ta, tb, length);
        let (err, worst) = max_error(&sub, &su, &curve);
        if err > 4.0 * tol {
            return (curve, err, worst * 8);
        }
    }
    let mut best: Option<([DVec3; 4], f64, usize)> = None;
    for _ in 0..12 {
        let curve = handles(run, &u, p0, p3, ta, tb, length);
        let (err, worst) = max_error(run, &u, &curve);
        let improved = best.as_ref().is_none_or(|b| err < b.1 * 0.99);
        if best.as_ref().is_none_or(|b| err < b.1) {
            best = Some((curve, err, worst));
        }
        // Far off: reparameterizing will not rescue it; split instead (Schneider's own
        // heuristic, with his factor of 4 on the tolerance).
        if !improved || err == 0.0 || err <= tol || err > 4.0 * tol {
            break;
        }
        // Newton step on (B(u) - p) . B'(u) = 0 for every interior point.
        for i in 1..n - 1 {
            let d = bez(&curve, u[i]) - run[i];
            let d1 = bez_d1(&curve, u[i]);
            let d2 = bez_d2(&curve, u[i]);
            let num = d.dot(d1);
            let den = d1.dot(d1) + d.dot(d2);
            if den.abs() > 1e-300 {
                u[i] = (u[i] - num / den).clamp(0.0, 1.0);
            }
        }
    }
    best.unwrap_or(([p0, p0, p3, p3], f64::INFINITY, n / 2))
}

fn handles(
    run: &[DVec3],
    u: &[f64],
    p0: DVec3,
    p3: DVec3,
    ta: DVec3,
    tb: DVec3,
    length: f64,
) -> [DVec3; 4] {
    // Least squares for P1 = p0 + a1 ta, P2 = p3 + a2 tb (Schneider's normal equations).
    let (mut c00, mut c01, mut c11, mut x0, mut x1) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (p, &t) in run.iter().zip(u) {
        let s = 1.0 - t;
        let b1 = 3.0 * s * s * t;
        let b2 = 3.0 * s * t * t;
        let a1 = ta * b1;
        let a2 = tb * b2;
        c00 += a1.dot(a1);
        c01 += a1.dot(a2);
        c11 += a2.dot(a2);
        let rest = *p - (p0 * (s * s * s + b1) + p3 * (b2 + t * t * t));
        x0 += a1.dot(rest);
        x1 += a2.dot(rest);
    }
    let det = c00 * c11 - c01 * c01;
    let chord = p0.distance(p3);
    let (mut al, mut ar) = if det.abs() > 1e-12 * (c00 * c11).max(1e-300) {
        ((x0 * c11 - x1 * c01) / det, (c00 * x1 - c01 * x0) / det)
    } else {
        (chord / 3.0, chord / 3.0)
    };
    // Bounded handles: positive, and no longer than the arc length of the points they fit
    // (the least-squares solution of an ill-conditioned run can be huge).
    let cap = length.max(chord);
    let floor = 1e-6 * cap;
    if !(al > floor && al <= cap && ar > floor && ar <= cap) {
        al = chord / 3.0;
        ar = chord / 3.0;
        if !(al > floor) {
            al = cap / 3.0;
            ar = cap / 3.0;
        }
    }
    [p0, p0 + ta * al, p3 + tb * ar, p3]
}

fn max_error(run: &[DVec3], u: &[f64], curve: &[DVec3; 4]) -> (f64, usize) {
    let mut worst = (0.0, run.len() / 2);
    for (i, (p, &t)) in run.iter().zip(u).enumerate() {
        let e = bez(curve, t).distance(*p);
        if e > worst.0 {
            worst = (e, i);
        }
    }
    worst
}
