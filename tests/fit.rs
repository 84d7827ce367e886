//! Curve fitting: the tolerance holds for every input point (checked here by exact nearest
//! points, not by the fitter's own bound), segment counts beside kurbo, hostile inputs.

mod common;

use batten::DVec3;
use batten::fit::{FitError, FitOptions, fit};
use common::{Rng, deviations};
use proptest::prelude::*;

fn noisy_wave(n: usize, noise: f64, seed: u64) -> Vec<DVec3> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            let y = 100.0 * (t * std::f64::consts::TAU * 3.0).sin()
                + 30.0 * (t * std::f64::consts::TAU * 7.0).cos();
            DVec3::new(
                t * 1000.0 + rng.range(-noise, noise),
                y + rng.range(-noise, noise),
                0.0,
            )
        })
        .collect()
}

fn check(points: &[DVec3], closed: bool, tol: f64) -> batten::fit::Fit {
    let f = fit(points, closed, &FitOptions::default().with_tolerance(tol)).unwrap();
    let segs = &f.subpath().segments;
    assert!(!segs.is_empty());
    // Continuous chain from the first point to the last (or back to the first).
    for w in segs.windows(2) {
        assert!(w[0].end() == w[1].start());
    }
    if f.subpath().closed {
        // A closed fit starts at its first corner (or the first point).
        assert_eq!(segs[segs.len() - 1].end(), segs[0].start());
        assert!(points.contains(&segs[0].start()));
    } else {
        assert_eq!(segs[0].start(), points[0]);
        assert_eq!(segs[segs.len() - 1].end(), points[points.len() - 1]);
    }
    let d = deviations(points, segs);
    let worst = d.iter().copied().fold(0.0, f64::max);
    // nearest() is accurate to about 1e-12 of the drawing; allow that much on top.
    assert!(worst <= tol * (1.0 + 1e-9), "worst {worst} > tol {tol}");
    assert!(f.max_error <= tol);
    // Control points stay near the input: within the input's bounding box grown by its
    // diagonal.
    let (lo, hi) = points
        .iter()
        .fold((points[0], points[0]), |(l, h), p| (l.min(*p), h.max(*p)));
    let grow = (hi - lo).length().max(tol);
    for s in segs {
        for c in s.control_points().unwrap() {
            assert!(
                c.cmpge(lo - grow).all() && c.cmple(hi + grow).all(),
                "control point {c} far from the input"
            );
        }
    }
    f
}

#[test]
#[ignore = "slow: kurbo's optimising fitter on 20,000 points (23 s in a debug build); CI runs it"]
fn twenty_thousand_noisy_points_within_tolerance_and_beside_kurbo() {
    let tol = 0.5;
    let pts = noisy_wave(20_000, 0.1, 0x1234567);
    let f = check(&pts, false, tol);
    let ours = f.subpath().segments.len();
    // kurbo's optimizing fitter on the same polyline at the same accuracy.
    let mut bp = kurbo::BezPath::new();
    bp.move_to((pts[0].x, pts[0].y));
    for p in &pts[1..] {
        bp.line_to((p.x, p.y));
    }
    let simp = kurbo::simplify::SimplifyBezPath::new(bp.elements().iter().copied());
    let k = kurbo::fit_to_bezpath_opt(&simp, tol);
    let theirs = k
        .elements()
        .iter()
        .filter(|e| !matches!(e, kurbo::PathEl::MoveTo(_)))
        .count();
    println!(
        "20000 noisy points, tol {tol}: batten {ours} segments (max error {:.4}), kurbo fit_to_bezpath_opt {theirs}",
        f.max_error
    );
    assert!(
        ours as f64 <= 1.5 * theirs as f64,
        "batten {ours} vs kurbo {theirs}"
    );
    // The curve is smooth: G1 at every joint (no corner found in a smooth wave).
    assert!(f.corners.is_empty(), "corners {:?}", f.corners);
    for w in f.subpath().segments.windows(2) {
        let a = w[0].tangent_direction(true, 1e-12).unwrap();
        let b = w[1].tangent_direction(false, 1e-12).unwrap();
        // Shared unit tangents; the angle is recomputed from rounded control points.
        assert!(a.angle_between(b) < 1e-6, "kink {}", a.angle_between(b));
    }
}

#[test]
fn corners_are_kept() {
    // An L with noise-free legs, and a square loop.
    let mut pts: Vec<DVec3> = (0..=50).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
    pts.extend((1..=50).map(|i| DVec3::new(50.0, i as f64, 0.0)));
    let f = check(&pts, false, 0.01);
    assert_eq!(f.corners, [50]);
    assert!(
        f.subpath()
            .segments
            .iter()
            .any(|s| s.end() == DVec3::new(50.0, 0.0, 0.0))
    );
    let mut sq = Vec::new();
    for (a, b) in [
        ((0.0, 0.0), (1.0, 0.0)),
        ((1.0, 0.0), (1.0, 1.0)),
        ((1.0, 1.0), (0.0, 1.0)),
        ((0.0, 1.0), (0.0, 0.0)),
    ] {
        for k in 0..20 {
            let t = k as f64 / 20.0;
            sq.push(DVec3::new(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t, 0.0) * 10.0);
        }
    }
    let f = check(&sq, true, 0.01);
    assert_eq!(f.corners.len(), 4, "{:?}", f.corners);
}

#[test]
fn a_corner_rounded_below_the_tolerance_is_one_corner() {
    // A 10 x 5 rectangle traced every 0.01, its corners rounded with radius 0.005 (one
    // point on each arc), fitted at 0.01. The loop starts beside a rounded corner, whose two
    // points (0.007 apart, more than half the corner window) each read as a corner: one
    // corner, not two with a stub between them.
    let (w, h, r, step): (f64, f64, f64, f64) = (10.0, 5.0, 0.005, 0.01);
    let mut pts = Vec::new();
    let sides = [
        ((r, 0.0), (w - r, 0.0), (w - r, r, -90.0f64)),
        ((w, r), (w, h - r), (w - r, h - r, 0.0)),
        ((w - r, h), (r, h), (r, h - r, 90.0)),
        ((0.0, h - r), (0.0, r), (r, r, 180.0)),
    ];
    for ((x0, y0), (x1, y1), (cx, cy, a)) in sides {
        let n = ((x1 - x0).hypot(y1 - y0) / step).ceil() as usize;
        for i in 0..n {
            let t = i as f64 / n as f64;
            pts.push(DVec3::new(x0 + (x1 - x0) * t, y0 + (y1 - y0) * t, 0.0));
        }
        let a = a.to_radians();
        pts.push(DVec3::new(cx + r * a.cos(), cy + r * a.sin(), 0.0));
    }
    let f = check(&pts, true, 0.01);
    assert_eq!(f.corners.len(), 4, "{:?}", f.corners);
    assert_eq!(f.cubics.len(), 4);
}

#[test]
fn smooth_closed_loop_is_g1_at_the_seam() {
    let pts: Vec<DVec3> = (0..400)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / 400.0;
            DVec3::new(30.0 * a.cos(), 20.0 * a.sin(), 0.0)
        })
        .collect();
    let f = check(&pts, true, 0.01);
    assert!(f.corners.is_empty());
    let segs = &f.subpath().segments;
    let a = segs[segs.len() - 1].tangent_direction(true, 1e-12).unwrap();
    let b = segs[0].tangent_direction(false, 1e-12).unwrap();
    assert!(a.angle_between(b) < 1e-9);
}

/// A closed fit without corners keeps its seam at an input point (by default the output
/// starts at input points): found by `random_walks`, a loop of seven points whose last
/// piece merged with its first across the seam, so that the chain started at a joint
/// 3.5e-5 from the nearest point (`check` asserts the start is one of the points).
#[test]
fn a_closed_loop_merged_across_its_seam_still_starts_at_an_input_point() {
    let steps = [(0, -3), (0, 1), (0, 1), (0, -2), (1, -2), (-3, -1)];
    let mut pts = vec![DVec3::ZERO];
    for (dx, dy) in steps {
        let last = pts[pts.len() - 1];
        pts.push(last + DVec3::new(dx as f64, dy as f64, 0.0) * 1e-3);
    }
    let f = check(&pts, true, 2e-3);
    assert!(f.corners.is_empty());
}

#[test]
fn awkward_inputs() {
    let p = |x: f64, y: f64| DVec3::new(x, y, 0.0);
    // Two points: one segment.
    assert_eq!(
        check(&[p(0.0, 0.0), p(3.0, 4.0)], false, 0.1)
            .subpath()
            .segments
            .len(),
        1
    );
    // Duplicates everywhere.
    let dup = [
        p(0.0, 0.0),
        p(0.0, 0.0),
        p(1.0, 1.0),
        p(1.0, 1.0),
        p(1.0, 1.0),
        p(2.0, 0.0),
        p(2.0, 0.0),
    ];
    check(&dup, false, 0.01);
    // Collinear run.
    let line: Vec<DVec3> = (0..100)
        .map(|i| p(i as f64 * 0.5, i as f64 * 0.25))
        .collect();
    assert_eq!(check(&line, false, 1e-6).subpath().segments.len(), 1);
    // Three folded points (kurbo's fitting hung on these, see issue 9).
    check(&[p(0.0, 0.0), p(10.0, 0.0), p(0.0, 0.0)], false, 0.1);
    check(&[p(0.0, 0.0), p(10.0, 0.0), p(0.1, 0.0)], false, 0.1);
    // A spike.
    let mut spike: Vec<DVec3> = (0..50).map(|i| p(i as f64, 0.0)).collect();
    spike.push(p(50.0, 100.0));
    spike.extend((51..100).map(|i| p(i as f64, 0.0)));
    check(&spike, false, 0.01);
    // Closed by repeating the first point.
    let mut tri = vec![p(0.0, 0.0), p(5.0, 0.0), p(2.0, 4.0), p(0.0, 0.0)];
    let f = check(&tri, false, 0.01);
    assert!(f.subpath().closed);
    tri.pop();
    check(&tri, true, 0.01);
    // Errors.
    let o = FitOptions::default();
    assert_eq!(
        fit(&[p(1.0, 1.0)], false, &o).unwrap_err(),
        FitError::TooFewPoints
    );
    assert_eq!(
        fit(&[p(1.0, 1.0); 5], true, &o).unwrap_err(),
        FitError::TooFewPoints
    );
    assert_eq!(
        fit(&[p(0.0, 0.0), p(f64::NAN, 0.0)], false, &o).unwrap_err(),
        FitError::NonFinite { index: 1 }
    );
    let bad = o.with_tolerance(0.0);
    assert!(matches!(
        fit(&[p(0.0, 0.0), p(1.0, 0.0)], false, &bad),
        Err(FitError::BadTolerance(_))
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random walks with repeats, folds and every scale meet the tolerance.
    #[test]
    fn random_walks(steps in prop::collection::vec((-3i32..=3, -3i32..=3, 0u8..4), 2..200), scale in prop::sample::select(vec![1e-3, 1.0, 1e4]), tol in prop::sample::select(vec![1e-3, 0.1, 2.0]), closed in any::<bool>()) {
        let mut p = DVec3::ZERO;
        let mut pts = vec![p];
        for (dx, dy, rep) in steps {
            p += DVec3::new(dx as f64, dy as f64, 0.0) * scale;
            for _ in 0..=rep / 3 {
                pts.push(p);
            }
        }
        match fit(&pts, closed, &FitOptions::default().with_tolerance(tol * scale)) {
            Ok(_) => { check(&pts, closed, tol * scale); }
            Err(FitError::TooFewPoints) => prop_assert!(pts.iter().all(|q| *q == pts[0]) || closed),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

/// The fitter is generic: the same points in 2D, in 3D at z = 0 and rotated rigidly into
/// a tilted plane give the same pieces (the rotated ones within rounding), each within
/// the tolerance by the 2D cubic's own nearest points.
#[test]
fn fits_in_2d_and_3d_alike() {
    use batten::DVec2;
    use batten::curve::ParamCurveNearest;
    let pts3 = noisy_wave(2_000, 1.0, 5);
    let pts2: Vec<DVec2> = pts3.iter().map(|p| p.truncate()).collect();
    let opts = FitOptions::default().with_tolerance(1.5);
    let f2 = fit(&pts2, false, &opts).unwrap();
    let f3 = fit(&pts3, false, &opts).unwrap();
    assert_eq!(f2.cubics.len(), f3.cubics.len());
    for (a, b) in f2.cubics.iter().zip(&f3.cubics) {
        for (p, q) in a.points.iter().zip(&b.points) {
            assert!(
                p.extend(0.0).distance(*q) <= 1e-9 * (1.0 + q.length()),
                "{p} {q}"
            );
        }
    }
    for p in &pts2 {
        let d = f2
            .cubics
            .iter()
            .map(|c| c.nearest(*p, 0.0).distance)
            .fold(f64::INFINITY, f64::min);
        assert!(d <= opts.tolerance * (1.0 + 1e-9), "{p}: {d}");
    }
    let rot = glam::DQuat::from_axis_angle(DVec3::new(0.3, -1.0, 0.6).normalize(), 1.1);
    let tilted: Vec<DVec3> = pts3.iter().map(|p| rot * *p).collect();
    let ft = fit(&tilted, false, &opts).unwrap();
    assert_eq!(ft.cubics.len(), f3.cubics.len());
    assert_eq!(ft.corners, f3.corners);
    // Four coordinates are refused, not fitted.
    let four: Vec<batten::DVec4> = pts3.iter().map(|p| p.extend(0.0)).collect();
    assert_eq!(
        fit(&four, false, &opts).unwrap_err(),
        FitError::TooManyDimensions(4)
    );
}
