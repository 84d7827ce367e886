//! What the fitter reads off a noisy polyline before fitting: an arc length that noise
//! along the curve does not inflate, and the corners, found at the scale of the tolerance.

use crate::vector::Vector;

/// The arc length of each point along the polyline of the centroids of consecutive groups
/// of points, each group reaching about `tol` from its first point: each point is projected
/// on the centroid polyline next to its group, and the result is made nondecreasing. On a
/// dense scan the polyline's own length grows with the noise (every step zigzags); this
/// one follows the curve, the noise of each centroid averaged over its group. A sparse
/// polyline (points farther apart than `tol`) is its own centroid polyline.
pub(super) fn robust_arclength<V: Vector>(pts: &[V], tol: f64) -> Vec<f64> {
    let n = pts.len();
    let mut s = vec![0.0; n];
    if n < 2 {
        return s;
    }
    // Groups [start, end) and their centroids.
    let mut groups: Vec<(usize, usize, V)> = Vec::new();
    let mut start = 0;
    let mut sum = V::ZERO;
    for i in 0..n {
        if i > start && pts[i].distance(pts[start]) >= tol {
            groups.push((start, i, sum / (i - start) as f64));
            start = i;
            sum = V::ZERO;
        }
        sum += pts[i];
    }
    groups.push((start, n, sum / (n - start) as f64));
    let c: Vec<V> = if groups.len() == 1 {
        vec![pts[0], pts[n - 1]]
    } else {
        groups.iter().map(|g| g.2).collect()
    };
    let mut cum = vec![0.0; c.len()];
    for k in 1..c.len() {
        cum[k] = cum[k - 1] + c[k].distance(c[k - 1]);
    }
    let last = c.len() - 2;
    // The arc length of q projected on centroid edge k (extrapolated past the polyline's
    // ends), and its distance.
    let project = |k: usize, q: V| {
        let d = c[k + 1] - c[k];
        let l = d.length();
        if !(l > 0.0) {
            return (cum[k], q.distance(c[k]));
        }
        let lo = if k == 0 { f64::NEG_INFINITY } else { 0.0 };
        let hi = if k == last { f64::INFINITY } else { l };
        let t = ((q - c[k]).dot(d) / l).clamp(lo, hi);
        (cum[k] + t, (c[k] + d * (t / l)).distance(q))
    };
    for (g, &(a, b, _)) in groups.iter().enumerate() {
        for i in a..b {
            let q = pts[i];
            let mut best = project(g.min(last), q);
            if g > 0 {
                let other = project((g - 1).min(last), q);
                if other.1 < best.1 {
                    best = other;
                }
            }
            s[i] = best.0;
        }
    }
    for i in 1..n {
        s[i] = s[i].max(s[i - 1]);
    }
    let s0 = s[0];
    s.iter_mut().for_each(|v| *v -= s0);
    s
}

/// How much more a corner may turn over two windows than over one, in radians (12
/// degrees). On the generated scans (tests/common/scan.rs, 29 seeds of every case) the
/// excess at polygon corners stays within 5.2 degrees at five points per sigma of length
/// or more, and within 15.7 at one point per sigma, where the turn's own noise is 4 to 10
/// degrees; at the 20 x 5 ellipse's ends at 1 % noise it is at least 17 degrees at five
/// points per sigma or more and at least 9.6 at one. Twelve degrees keeps every polygon
/// corner at five points per sigma and the ellipse's ends smooth there; at one point per
/// sigma the two overlap: over those seeds, 5 of 87 ellipse cases at 1 % find a corner at
/// an end by this test alone (none with the gap test of [`corners`] as well), and 1 of 783
/// polygon cases misses one.
pub(super) const MAX_SPREAD: f64 = 12.0 * core::f64::consts::PI / 180.0;

/// A corner found by [`corners`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Corner<V> {
    /// Index of the input point at the corner.
    pub index: usize,
    /// Where the two sides' lines, fitted over the window either side, meet: the corner's
    /// position with the noise of its one point averaged out.
    pub joint: V,
}

/// The corners of the polyline at window length `w`.
///
/// Windows are counted in points: a half window holds as many points as the local density
/// (read off the arc length over a span of many points) puts in `w / 2`, and one at least.
/// The direction ahead of a point is the difference of the centroids of the two half
/// windows ahead of it (so the noise of single points is averaged; on a sparse polyline it
/// is the edge ahead); the direction back likewise. The turn at a point is the angle
/// between them. A point is a corner when
/// - its turn over `w` and its turn over `2w` both exceed `angle` (noise that turns the
///   short windows rarely turns the long ones), and
/// - the turn is concentrated there: the turn over `w` is at least 3/4 of the turn over
///   `2w`. On a smooth curve of radius `r` the turn over `w` is about `w / r` and over `2w`
///   twice that (ratio 1/2); at a corner between straight sides both are the corner's angle
///   (ratio 1), and between sides of curvature `k` the ratio passes 3/4 when the angle
///   exceeds `2 w k`;
/// - and the turn over `2w` exceeds the turn over `w` by at most [`MAX_SPREAD`]: at a
///   corner between straight sides the two are equal, while a round end smaller than the
///   windows but not below the noise (the 20 x 5 ellipse's ends, of radius three sigmas of
///   its noise at 1 %) keeps turning: about 25 degrees more over `2w` than over `w`, a
///   margin that the ratio above, relative to the turn, lets through at such large
///   turns;
/// - and the two sides' lines (through their windows' centroids, along their directions)
///   pass within `gap` of the centroid of the points at the point (a quarter of the half
///   window either side; the point alone on a sparse polyline). At a corner between
///   straight sides they meet there, within the noise of the lines and of that centroid;
///   at a round end they meet beyond it. The caller gives four sigmas of the noise, or a
///   quarter of the tolerance where that is more (a clean polyline's noise measures
///   nothing). On the generated scans (seeds 1 to 29) the polygons' corners pass within
///   2.8 sigmas, and no case of the ellipse at 1 % finds a corner with both tests; the
///   families grid's own seed at one point per sigma and 1.3 times the noise has an end
///   whose lines meet 2.1 sigmas from it, which passes (the families test lists it).
///
/// Of a run of neighbouring corner points (closer than `w / 2` in arc length, or than
/// `near`, the tolerance: a chamfer or fillet below it is one corner, not two) the one that
/// turns most is kept. Points whose windows reach past an open end are not corners. `s` is
/// the arc length ([`robust_arclength`]) of `pts`, with one more entry, the whole length,
/// for a closed polyline (whose last point is not repeated in `pts`). Linear time.
pub(super) fn corners<V: Vector>(
    pts: &[V],
    s: &[f64],
    closed: bool,
    w: f64,
    angle: f64,
    gap: f64,
    near: f64,
) -> Vec<Corner<V>> {
    let m = pts.len();
    if m < 3 || !(w > 0.0) {
        return Vec::new();
    }
    let total = if closed { s[m] } else { s[m - 1] };
    if !(total > 0.0) {
        return Vec::new();
    }
    // A closed polyline is read over three laps, the middle one scored.
    let laps = if closed { 3 } else { 1 };
    let len = laps * m;
    // Arc length and prefix sums of positions over the laps.
    let mut arcs = Vec::with_capacity(len);
    let mut pre = Vec::with_capacity(len + 1);
    pre.push(V::ZERO);
    for k in 0..len {
        arcs.push(s[k % m] + (k / m) as f64 * total);
        pre.push(pre[k] + pts[k % m]);
    }
    let arc = |k: usize| arcs[k];
    let centroid = |a: usize, b: usize| (pre[b] - pre[a]) / (b - a) as f64;
    let pos = |k: usize| pts[k % m];

    // Windows by count of points: the local density is read off the arc length over a
    // span of many points, so that the noise along the curve of single points (which makes
    // the arc length jump and stall) does not shape the windows.
    let mean = len as f64 / (arc(len - 1) - arc(0)).max(f64::MIN_POSITIVE);
    let span = ((4.0 * w * mean).ceil() as usize).clamp(2, len / 2 + 1);
    let range = if closed { m..2 * m } else { 0..m };
    let cos_angle = angle.cos();
    let mut cands: Vec<(usize, f64, V)> = Vec::new();
    for i in range {
        let (lo, hi) = (i.saturating_sub(span), (i + span).min(len - 1));
        let density = (hi - lo) as f64 / (arc(hi) - arc(lo)).max(f64::MIN_POSITIVE);
        let mut turn = [0.0f64; 2];
        let mut joint = pos(i);
        let mut apart = 0.0f64;
        let mut ok = true;
        for (scale, t) in turn.iter_mut().enumerate() {
            // Points in half a window (one at least, and at most all of them: at extreme
            // magnitudes the density can round to any count).
            let k = ((w * (1 + scale) as f64 / 2.0 * density).round() as usize).clamp(1, len);
            if i + 2 * k > len || i + 1 < 2 * k {
                ok = false;
                break;
            }
            // Halves [i, i + k) and [i + k, i + 2k) ahead, mirrored back: on a sparse
            // polyline (k = 1) the directions are its two edges at the point.
            let a = centroid(i + k, i + 2 * k) - centroid(i, i + k);
            let b = centroid(i + 1 - k, i + 1) - centroid(i + 1 - 2 * k, i + 1 - k);
            let (la, lb) = (a.length(), b.length());
            if !(la > 0.0 && lb > 0.0) {
                ok = false;
                break;
            }
            // The angle itself only where it can pass (acos is the dearest step here).
            let cos = (a.dot(b) / (la * lb)).clamp(-1.0, 1.0);
            if scale == 0 && cos >= cos_angle {
                ok = false;
                break;
            }
            *t = cos.acos();
            if scale == 0 {
                // The two sides' lines through their windows' centroids, and where they
                // pass nearest each other.
                joint = meet(centroid(i + 1 - 2 * k, i + 1), b, centroid(i, i + 2 * k), a)
                    .unwrap_or(pos(i));
                if joint.distance(pos(i)) > w {
                    joint = pos(i);
                }
                // How far the lines meet from the points at the corner: a quarter of the
                // half window either side (the point alone on a sparse polyline).
                let q = k / 4;
                apart = joint.distance(centroid(i - q, i + q + 1));
            }
        }
        if ok && turn[0] > angle && turn[1] > angle && turn[0] >= 0.75 * turn[1] {
            // A candidate that turns too much more over two windows, or whose sides meet
            // too far from it, is kept in its run (so that a corner's run is not split
            // where noise widens the gap) but cannot be the run's corner.
            let sharp = turn[1] - turn[0] <= MAX_SPREAD && apart <= gap;
            cands.push((i, if sharp { turn[0] } else { -1.0 }, joint));
        }
    }
    // Runs of neighbouring candidates: the sharp one that turns most; a run without a sharp
    // candidate is no corner.
    let apart_min = (w / 2.0).max(near);
    let mut groups: Vec<(usize, f64, V, f64, f64)> = Vec::new(); // (i, turn, joint, first arc, last arc)
    for (i, t, j) in cands {
        let a = arc(i);
        match groups.last_mut() {
            Some(g) if a - g.4 < apart_min => {
                if t > g.1 {
                    (g.0, g.1, g.2) = (i, t, j);
                }
                g.4 = a;
            }
            _ => groups.push((i, t, j, a, a)),
        }
    }
    if closed && groups.len() > 1 {
        let (first, last) = (groups[0], groups[groups.len() - 1]);
        if first.3 + total - last.4 < apart_min {
            groups.pop();
            if last.1 > first.1 {
                (groups[0].0, groups[0].1, groups[0].2) = (last.0, last.1, last.2);
            }
        }
    }
    let mut out: Vec<Corner<V>> = groups
        .into_iter()
        .filter(|g| g.1 >= 0.0)
        .map(|g| Corner {
            index: g.0 % m,
            joint: g.2,
        })
        .collect();
    out.sort_by_key(|c| c.index);
    out.dedup_by_key(|c| c.index);
    out
}

/// The midpoint of the shortest segment between the lines `p + s a` and `q + t b`, or
/// `None` when they are nearly parallel.
fn meet<V: Vector>(p: V, a: V, q: V, b: V) -> Option<V> {
    let (a, b) = (a / a.length(), b / b.length());
    let c = a.dot(b);
    let den = 1.0 - c * c;
    if !(den > 1e-6) {
        return None;
    }
    let r = q - p;
    let s = (r.dot(a) - c * r.dot(b)) / den;
    let t = (c * r.dot(a) - r.dot(b)) / den;
    Some((p + a * s).lerp_to(q + b * t, 0.5))
}

/// The standard deviation of the noise of each coordinate of the points, estimated from
/// their second differences `d = p[i-1] - 2 p[i] + p[i+1]`.
///
/// Independent noise of deviation `sigma` in each coordinate gives each coordinate of `d`
/// a variance of `6 sigma^2`, while a smooth curve sampled with spacing `h` adds only about
/// `h^2 / r` (radius `r`), which on a scan dense enough to fit is far below the noise. For
/// noise in a plane, `|d|^2 / (6 sigma^2)` is chi-squared with two degrees of freedom,
/// whose median is `2 ln 2`; the median (not the mean) of `|d|^2` makes the estimate blind
/// to the few points at corners. On a clean polyline the estimate is its sagitta, and on a
/// sparse polygon the size of its turns: both large, so they leave the corner windows at
/// their tolerance-based width. Fewer than five points give `None`.
pub(super) fn noise_sigma<V: Vector>(pts: &[V], closed: bool) -> Option<f64> {
    let n = pts.len();
    if n < 5 {
        return None;
    }
    let second = |a: V, b: V, c: V| (a + c - b * 2.0).length_squared();
    let mut d: Vec<f64> = pts.windows(3).map(|w| second(w[0], w[1], w[2])).collect();
    if closed {
        d.push(second(pts[n - 2], pts[n - 1], pts[0]));
        d.push(second(pts[n - 1], pts[0], pts[1]));
    }
    let mid = d.len() / 2;
    let (_, median, _) = d.select_nth_unstable_by(mid, f64::total_cmp);
    let sigma = (*median / (6.0 * 2.0 * core::f64::consts::LN_2)).sqrt();
    sigma.is_finite().then_some(sigma)
}
