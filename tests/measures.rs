//! Arc length, nearest point, bounds and flattening, against dense sampling; and the path
//! model's transforms and reversal.

use batten::measure::{arc_length, bounds, flatten, flatten_bezier, nearest, parameter_at_length};
use batten::{Arc, Bezier, DVec2, DVec3, RationalBezier, Segment, Subpath, Vector};
use glam::DAffine3;
use proptest::prelude::*;

mod common;
use common::Rng;

#[test]
fn flattening_never_exceeds_its_tolerance_on_2000_random_cubics() {
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    let mut segments = 0usize;
    let mut worst_ratio: f64 = 0.0;
    for _ in 0..2000 {
        let p: Vec<DVec2> = (0..4)
            .map(|_| DVec2::new(rng.range(-100.0, 100.0), rng.range(-100.0, 100.0)))
            .collect();
        let tol = 200.0 * 10f64.powf(-rng.range(1.0, 3.5));
        let mut poly = vec![p[0]];
        flatten_bezier(&p, tol, &mut poly);
        segments += poly.len() - 1;
        assert_eq!(*poly.last().unwrap(), p[3]);
        let c = Bezier::from_slice(&p).unwrap();
        for k in 0..=400 {
            let q = c.eval(k as f64 / 400.0);
            let d = batten::measure::distance_to_polyline(q, &poly);
            worst_ratio = worst_ratio.max(d / tol);
            assert!(
                d <= tol * (1.0 + 1e-9),
                "deviation {d} > tolerance {tol} for {p:?}"
            );
        }
    }
    println!("2000 cubics: {segments} segments, worst deviation {worst_ratio:.3} x tolerance");
}

#[test]
fn flattening_3d_rational_and_arcs_stays_within_tolerance() {
    let mut rng = Rng(42);
    for _ in 0..200 {
        let p: Vec<DVec3> = (0..5)
            .map(|_| {
                DVec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                )
            })
            .collect();
        let w: Vec<f64> = (0..5).map(|_| rng.range(0.2, 3.0)).collect();
        let tol = 10f64.powf(-rng.range(1.0, 4.0));
        let segs = [
            Segment::bezier(p.clone()).unwrap(),
            Segment::Rational(RationalBezier::new(&p, &w).unwrap()),
            Segment::Arc(Arc {
                center: p[0],
                u: p[1],
                v: p[2],
                start: rng.range(-3.0, 3.0),
                sweep: rng.range(-7.0, 7.0),
            }),
        ];
        for s in &segs {
            let mut poly = vec![s.start()];
            flatten(s, tol, &mut poly);
            for k in 0..=300 {
                let q = s.eval(k as f64 / 300.0);
                let d = batten::measure::distance_to_polyline(q, &poly);
                assert!(d <= tol * (1.0 + 1e-9), "{s:?}: {d} > {tol}");
            }
        }
    }
}

#[test]
fn lengths_of_known_curves() {
    let line = Segment::line(DVec3::ZERO, DVec3::new(3.0, 4.0, 0.0)).unwrap();
    assert_eq!(arc_length(&line, 0.0, 1.0, 1e-12), 5.0);
    let quarter = Segment::Rational(
        RationalBezier::new(
            &[DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y],
            &[1.0, std::f64::consts::FRAC_1_SQRT_2, 1.0],
        )
        .unwrap(),
    );
    assert!((arc_length(&quarter, 0.0, 1.0, 1e-12) - std::f64::consts::FRAC_PI_2).abs() < 1e-11);
    let arc =
        Segment::Arc(Arc::in_xy([0.0, 0.0], [2.0, 2.0], 0.0, 0.0, std::f64::consts::PI).unwrap());
    assert!((arc_length(&arc, 0.0, 1.0, 1e-12) - 2.0 * std::f64::consts::PI).abs() < 1e-11);
    // A straight cubic with uneven handles: its length is the chord.
    let straight = Segment::bezier(vec![
        DVec3::ZERO,
        DVec3::new(0.1, 0.0, 0.0),
        DVec3::new(0.3, 0.0, 0.0),
        DVec3::X,
    ])
    .unwrap();
    assert!((arc_length(&straight, 0.0, 1.0, 1e-12) - 1.0).abs() < 1e-12);
}

fn reference_length(s: &Segment) -> f64 {
    let n = 100_000;
    let mut prev = s.eval(0.0);
    let mut total = 0.0;
    for k in 1..=n {
        let p = s.eval(k as f64 / n as f64);
        total += p.distance(prev);
        prev = p;
    }
    total
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn arc_length_matches_a_dense_polyline(p in prop::collection::vec((-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64), 3..6), accuracy_exp in 4.0..9.0f64) {
        let pts: Vec<DVec3> = p.iter().map(|(x, y, z)| DVec3::new(*x, *y, *z)).collect();
        let s = Segment::bezier(pts).unwrap();
        let accuracy = 10f64.powf(-accuracy_exp);
        let ours = arc_length(&s, 0.0, 1.0, accuracy);
        let reference = reference_length(&s);
        // The polyline of 1e5 chords is short of the true length by about L (h k)^2 / 24,
        // far below 1e-8 for these curves; allow that on top of the requested accuracy.
        prop_assert!((ours - reference).abs() <= accuracy + 1e-8 * reference, "{ours} vs {reference}");
        // And the inverse: the length up to t(s) is s.
        let half = ours / 2.0;
        let t = parameter_at_length(&s, half, 1e-9);
        prop_assert!((arc_length(&s, 0.0, t, 1e-12) - half).abs() <= 1e-8);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn nearest_point_beats_dense_sampling(p in prop::collection::vec((-10.0..10.0f64, -10.0..10.0f64), 2..6), q in (-15.0..15.0f64, -15.0..15.0f64)) {
        let pts: Vec<DVec3> = p.iter().map(|(x, y)| DVec3::new(*x, *y, 0.0)).collect();
        let s = Segment::bezier(pts).unwrap();
        let q = DVec3::new(q.0, q.1, 0.0);
        let (t, d) = nearest(&s, q);
        prop_assert!((0.0..=1.0).contains(&t));
        prop_assert!((s.eval(t).distance(q) - d).abs() <= 1e-12);
        let sampled = (0..=20_000).map(|k| s.eval(k as f64 / 20_000.0).distance(q)).fold(f64::INFINITY, f64::min);
        prop_assert!(d <= sampled + 1e-9, "{d} vs sampled {sampled}");
    }

    #[test]
    fn bounds_contain_and_touch_the_segment(c in (-5.0..5.0f64, -5.0..5.0f64), u in (-5.0..5.0f64, -5.0..5.0f64), v in (-5.0..5.0f64, -5.0..5.0f64), start in -7.0..7.0f64, sweep in -7.0..7.0f64) {
        let s = Segment::Arc(Arc {
            center: DVec3::new(c.0, c.1, 0.0),
            u: DVec3::new(u.0, u.1, 1.0),
            v: DVec3::new(v.0, v.1, -1.0),
            start,
            sweep,
        });
        let (lo, hi) = bounds(&s);
        let (mut slo, mut shi) = (s.start(), s.start());
        for k in 0..=4000 {
            let p = s.eval(k as f64 / 4000.0);
            prop_assert!(p.cmpge(lo - DVec3::splat(1e-12)).all() && p.cmple(hi + DVec3::splat(1e-12)).all());
            slo = slo.min(p);
            shi = shi.max(p);
        }
        prop_assert!((slo - lo).abs().max_element() <= 1e-5 && (shi - hi).abs().max_element() <= 1e-5);
    }
}

#[test]
fn transforms_and_reversal_keep_the_geometry() {
    let segs = vec![
        Segment::line(DVec3::ZERO, DVec3::X).unwrap(),
        Segment::bezier(vec![
            DVec3::X,
            DVec3::new(2.0, 1.0, 0.0),
            DVec3::new(3.0, 0.0, 1.0),
            DVec3::new(4.0, 1.0, 0.0),
        ])
        .unwrap(),
        Segment::Arc(Arc::in_xy([4.0, 2.0], [1.0, 0.5], 0.3, -1.2, 2.0).unwrap()),
        Segment::Rational(
            RationalBezier::new(&[DVec3::ZERO, DVec3::Y, DVec3::Z], &[1.0, 2.0, 0.5]).unwrap(),
        ),
    ];
    let sub = Subpath::with_knots(segs, false, vec![0.0, 0.5, 2.0, 2.5, 4.0]).unwrap();
    let m = DAffine3::from_scale_rotation_translation(
        DVec3::new(2.0, 0.5, 1.5),
        glam::DQuat::from_rotation_z(0.7),
        DVec3::new(1.0, -2.0, 3.0),
    ) * DAffine3::from_cols_array(&[
        1.0, 0.2, 0.0, 0.0, 1.0, 0.3, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
    ]);
    let moved = sub.transformed(&m);
    for (a, b) in sub.segments.iter().zip(&moved.segments) {
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            assert!(
                (m.transform_point3(a.eval(t)) - b.eval(t)).length() < 1e-12,
                "{a:?}"
            );
        }
    }
    let back = sub.reversed();
    assert_eq!(back.knots().unwrap(), &[0.0, 1.5, 2.0, 3.5, 4.0]);
    let n = sub.segments.len();
    for (i, s) in sub.segments.iter().enumerate() {
        let r = &back.segments[n - 1 - i];
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            assert!((s.eval(t) - r.eval(1.0 - t)).length() < 1e-12);
        }
    }
    assert_eq!(back.reversed(), sub);
    assert!(Subpath::with_knots(vec![], false, vec![0.0, 1.0]).is_err());
    assert!(
        Subpath::with_knots(sub.segments.clone(), false, vec![0.0, 1.0, 1.0, 2.0, 3.0]).is_err()
    );
}

#[test]
fn cubic_pieces_of_a_quadratic_is_its_exact_elevation() {
    // Regression: the error bound compared a quadratic's three control points with the
    // cubic's four, so it never fell below the tolerance and the pieces ran to 2^24.
    let q = batten::Segment::bezier(vec![
        DVec3::new(609651.0, 335743.0, -8000.0),
        DVec3::new(-484597.0, -321433.0, 6000.0),
        DVec3::new(-437004.1666666667, -253821.33333333337, 5500.0),
    ])
    .unwrap();
    let pieces = batten::measure::cubic_pieces(&q, 0.25);
    assert_eq!(pieces.len(), 1);
    let c = batten::CubicBez {
        points: pieces[0].1,
    };
    for k in 0..=16 {
        let t = k as f64 / 16.0;
        assert!(c.eval(t).distance(q.eval(t)) < 1e-9, "t = {t}");
    }
}

#[test]
fn bounded_flattening_refuses_work_beyond_its_cap() {
    use batten::{Segment, Subpath};
    // A cubic with one control point at 1e20 (or 1e308) would need ~1e11 chords at 0.01.
    for far in [1e20, 1e308] {
        let c = Segment::bezier(vec![
            DVec3::ZERO,
            DVec3::new(far, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
        ])
        .unwrap();
        let sub = Subpath::new(vec![c], false);
        let e = sub.flatten_bounded(0.01).unwrap_err();
        assert!(e.to_string().contains("2^24"), "{e}");
        // At a tolerance suited to the magnitude the estimate allows it.
        assert!(batten::measure::flatten_estimate(&sub.segments[0], far * 1e-9) < 1e6);
    }
    // An ordinary curve flattens as flatten does.
    let c = Segment::bezier(vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::ONE]).unwrap();
    let sub = Subpath::new(vec![c], false);
    assert_eq!(sub.flatten_bounded(1e-3).unwrap(), sub.flatten(1e-3));
    assert!(Subpath::new(vec![], false).flatten_bounded(0.0).is_err());
}

/// A straight quadratic (no second difference) at a tolerance below the rounding of its
/// elevation to a cubic, which is the curve the flattener works on. The estimate counts
/// that cubic, so `flatten_bounded` refuses a case that took billions of chords (4 GB of
/// points) where the quadratic was estimated at one; and where the points are evaluated
/// to less than the tolerance (1e-236 wide at 1e-253), the flattener stops at their
/// rounding instead of subdividing it to the depth limit (4 GB as well, estimated at 11).
#[test]
fn a_straight_quadratic_below_its_rounding_is_flattened_as_estimated() {
    let quad = |v: f64, d: f64| {
        vec![
            DVec3::new(v, 0.3 * v, 0.0),
            DVec3::new(v + d, 0.3 * v + 3.0 * d, 0.0),
            DVec3::new(v + 2.0 * d, 0.3 * v + 6.0 * d, 0.0),
        ]
    };
    let refused = Segment::bezier(quad(7.3, 0.37)).unwrap();
    assert!(batten::measure::flatten_estimate(&refused, 1e-200) > (1u64 << 24) as f64);
    assert!(
        Subpath::new(vec![refused], false)
            .flatten_bounded(1e-200)
            .is_err()
    );
    for (v, d, tol) in [
        (1.0, 0.1, 1e-17),
        (7.3, 0.37, 1e-15),
        (3.8e-236, 1.1e-237, 1e-253),
        (3.8e-236, 1.1e-237, 1e-255),
        (3.8e236, 1.1e235, 1e210),
    ] {
        let p = quad(v, d);
        let estimate = batten::measure::flatten_estimate(&Segment::bezier(p.clone()).unwrap(), tol);
        assert!(estimate <= 1e6, "{v} {d} {tol}: estimate {estimate}");
        let mut out = vec![p[0]];
        flatten_bezier(&p, tol, &mut out);
        let chords = (out.len() - 1) as f64;
        assert!(
            chords <= 2.0 * estimate + 2.0,
            "{v} {d} {tol}: {chords} chords, estimated {estimate}"
        );
        assert_eq!(*out.last().unwrap(), p[2]);
    }
    // Straight quartics and quintics 1e-236 wide at 1e-253 (the subdividing flattener of
    // higher degrees ran out of memory there too, estimated at 16 and 20 chords).
    for n in [5, 6] {
        let p: Vec<DVec2> = (0..n)
            .map(|i| {
                DVec2::new(
                    3.8e-236 + i as f64 * 1.1e-237,
                    1.14e-236 + i as f64 * 3.3e-237,
                )
            })
            .collect();
        let lifted = p.iter().map(|q| q.extend(0.0)).collect();
        let estimate = batten::measure::flatten_estimate(&Segment::bezier(lifted).unwrap(), 1e-253);
        let mut out = vec![p[0]];
        flatten_bezier(&p, 1e-253, &mut out);
        let chords = (out.len() - 1) as f64;
        assert!(
            chords <= 2.0 * estimate + 2.0,
            "degree {}: {chords} chords, estimated {estimate}",
            n - 1
        );
    }
    // A straight rational quadratic at 1e-200 took 100,979 chords, estimated at 1.
    let p = quad(7.3, 0.37);
    let r = RationalBezier::new(&p, &[1.0, 2.0, 1.0]).unwrap();
    let estimate = batten::measure::flatten_estimate(&Segment::Rational(r.clone()), 1e-200);
    let mut out = vec![p[0]];
    flatten(&r, 1e-200, &mut out);
    let chords = (out.len() - 1) as f64;
    assert!(
        chords <= 2.0 * estimate + 2.0,
        "rational: {chords} chords, estimated {estimate}"
    );
}

/// An arc whose start angle is far from zero (1e20 rad, as a file can give): its bounds
/// are found (the extreme-angle search once stepped by less than an ulp, for ever) and
/// hold its points.
#[test]
fn arc_bounds_with_a_start_far_from_zero() {
    for start in [1e20, -3e17, 1e300] {
        let a = batten::Arc {
            center: batten::DVec3::new(1.0, 2.0, 0.0),
            u: batten::DVec3::new(3.0, 0.0, 0.0),
            v: batten::DVec3::new(0.0, 1.0, 0.0),
            start,
            sweep: 2.5,
        };
        let s = batten::Segment::Arc(a);
        let (lo, hi) = batten::measure::bounds(&s);
        for k in 0..=64 {
            let p = s.eval(k as f64 / 64.0);
            assert!(
                p.cmpge(lo - 1e-12).all() && p.cmple(hi + 1e-12).all(),
                "{start}: {p} outside {lo} .. {hi}"
            );
        }
    }
}

/// Control points near the top of the f64 range: the deviation bounds overflow at their
/// own magnitude (squares of 1e300), and an infinite bound never met the tolerance, so the
/// flattener subdivided for ever. Scaled, the bound is finite: the polyline is short and
/// within the tolerance, for cubics and for higher degrees.
#[test]
fn flattening_at_1e300_terminates_within_its_tolerance() {
    let p = |x: f64, y: f64| DVec2::new(x, y);
    for pts in [
        vec![p(0.0, 0.0), p(1e300, 1.0), p(2.0, 3e299), p(4e299, 5.0)],
        vec![
            p(0.0, 0.0),
            p(1e300, 1.0),
            p(2.0, 3e299),
            p(-4e299, 5.0),
            p(3e299, 3e299),
        ],
    ] {
        let tol = 1e288;
        let mut out = vec![pts[0]];
        flatten_bezier(&pts, tol, &mut out);
        // No more chords than uniform subdivision provably needs.
        let seg =
            Segment::Bezier(Bezier::new(pts.iter().map(|v| v.extend(0.0)).collect()).unwrap());
        let uniform = batten::measure::flatten_estimate(&seg, tol);
        assert!(
            (out.len() - 1) as f64 <= uniform,
            "{} chords, uniform {uniform}",
            out.len() - 1
        );
        let curve = Bezier::new(pts.clone()).unwrap();
        // Distances measured at a scale where their squares do not overflow.
        let s = 1e-290;
        let scaled: Vec<DVec2> = out.iter().map(|v| *v * s).collect();
        for k in 0..=16 {
            let q = curve.eval(k as f64 / 16.0);
            let d = batten::measure::distance_to_polyline(q * s, &scaled) / s;
            assert!(d <= tol * (1.0 + 1e-9), "degree {}: {d:e}", pts.len() - 1);
        }
    }
}

/// The Hausdorff distance both ways between a cubic and its flattening, on the cases where
/// a chord test can be fooled: cusps, loops, inflections, curves that double back along
/// their own chord (all control points on one line, out of order), near-straight curves,
/// quadratics and 3D curves, at tolerances from 1e-6 (1e-3 for the random ones) to 10 of a
/// curve of size 100.
#[test]
fn flattening_is_within_tolerance_both_ways_on_hard_cubics() {
    fn check<V: Vector>(p: [V; 4], tol: f64, name: &str) {
        let mut poly = vec![p[0]];
        flatten_bezier(&p, tol, &mut poly);
        assert_eq!(*poly.last().unwrap(), p[3], "{name}");
        let c = batten::CubicBez::new(p[0], p[1], p[2], p[3]);
        let n = 2000;
        for k in 0..=n {
            let q = c.eval(k as f64 / n as f64);
            let d = batten::measure::distance_to_polyline(q, &poly);
            assert!(
                d <= tol * (1.0 + 1e-9),
                "{name}: curve point {d} > {tol} away"
            );
        }
        // Every chord point near the curve: exact nearest points at three places per chord.
        for w in poly.windows(2) {
            for k in 1..4 {
                let q = w[0].lerp_to(w[1], k as f64 / 4.0);
                let (_, d) = nearest(&c, q);
                assert!(
                    d <= tol * (1.0 + 1e-9),
                    "{name}: chord point {d} > {tol} away"
                );
            }
        }
    }
    let v = |x: f64, y: f64| DVec2::new(x, y);
    let cases: Vec<(&str, [DVec2; 4])> = vec![
        (
            "cusp",
            [v(0.0, 0.0), v(100.0, 100.0), v(0.0, 100.0), v(100.0, 0.0)],
        ),
        (
            "loop",
            [v(0.0, 0.0), v(150.0, 100.0), v(-50.0, 100.0), v(100.0, 0.0)],
        ),
        (
            "inflection",
            [v(0.0, 0.0), v(50.0, 80.0), v(50.0, -80.0), v(100.0, 0.0)],
        ),
        (
            "back along the chord",
            [v(0.0, 0.0), v(100.0, 0.0), v(-50.0, 0.0), v(30.0, 0.0)],
        ),
        (
            "turn back on itself",
            [v(0.0, 0.0), v(100.0, 0.0), v(100.0, 0.0), v(0.0, 0.0)],
        ),
        (
            "near straight",
            [v(0.0, 0.0), v(33.0, 1e-3), v(66.0, -1e-3), v(100.0, 0.0)],
        ),
        ("point", [v(5.0, 5.0); 4]),
        (
            "one handle",
            [v(0.0, 0.0), v(0.0, 0.0), v(100.0, 50.0), v(100.0, 0.0)],
        ),
    ];
    for tol in [10.0, 1.0, 0.1, 1e-3, 1e-6] {
        for (name, p) in &cases {
            check(*p, tol, name);
        }
        if tol < 1e-4 {
            continue;
        }
        let mut rng = Rng(7);
        for _ in 0..20 {
            let p: [DVec3; 4] = core::array::from_fn(|_| {
                DVec3::new(
                    rng.range(0.0, 100.0),
                    rng.range(0.0, 100.0),
                    rng.range(0.0, 100.0),
                )
            });
            check(p, tol, "3D");
            let q = [
                p[0],
                p[0].lerp(p[1], 2.0 / 3.0),
                p[2].lerp(p[1], 2.0 / 3.0),
                p[2],
            ];
            check(q, tol, "quadratic");
        }
    }
}

/// Arcs of ellipses up to 1000:1 in 3D, flattened within tolerance both ways (curve
/// samples to the polyline, chord points to the arc by exact nearest points), and circles,
/// rational quadratics and NURBS circles with the fewest chords: `ceil(sweep / (2 acos(1 -
/// tol / r)))`.
#[test]
fn arcs_flatten_within_tolerance_with_the_fewest_chords() {
    use std::f64::consts::{FRAC_1_SQRT_2, TAU};
    let mut rng = Rng(99);
    for _ in 0..60 {
        let r = rng.range(0.5, 50.0);
        let ratio = 10f64.powf(rng.range(0.0, 3.0));
        let axis = DVec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        let u = axis.normalize() * r;
        let v = axis
            .any_orthonormal_vector()
            .lerp(u.normalize(), rng.range(-0.5, 0.5));
        let arc = Arc {
            center: DVec3::new(rng.range(-9.0, 9.0), 0.0, 3.0),
            u,
            v: v.normalize() * (r / ratio),
            start: rng.range(-4.0, 4.0),
            sweep: rng.range(-TAU, TAU),
        };
        let tol = r * 10f64.powf(-rng.range(1.0, 4.0));
        let mut poly = vec![arc.eval(0.0)];
        flatten(&arc, tol, &mut poly);
        for k in 0..=4000 {
            let d = batten::measure::distance_to_polyline(arc.eval(k as f64 / 4000.0), &poly);
            assert!(
                d <= tol * (1.0 + 1e-9),
                "{arc:?} at {tol}: curve point {d} away"
            );
        }
        for w in poly.windows(2) {
            let q = w[0].lerp(w[1], 0.5);
            let (_, mut d) = nearest(&arc, q);
            if d > tol {
                // `nearest` samples 64 points and can miss the minimum at the sharp end of
                // a thin ellipse; any curve point's distance bounds the true one from above.
                let dense = (0..=100_000).map(|k| arc.eval(k as f64 / 1e5).distance(q));
                d = dense.fold(d, f64::min);
            }
            assert!(
                d <= tol * (1.0 + 1e-9),
                "{arc:?} at {tol}: chord midpoint {d} away"
            );
        }
    }
    let fewest = |sweep: f64, r: f64, tol: f64| (sweep / (2.0 * (1.0 - tol / r).acos())).ceil();
    for (r, tol) in [(1.0, 0.02), (1.0, 1e-4), (10.0, 0.1), (3.0, 1e-3)] {
        let circle = Arc {
            center: DVec3::ZERO,
            u: DVec3::X * r,
            v: DVec3::Y * r,
            start: 0.0,
            sweep: TAU,
        };
        let mut poly = Vec::new();
        flatten(&circle, tol, &mut poly);
        assert_eq!(
            poly.len() as f64,
            fewest(TAU, r, tol),
            "circle {r} at {tol}"
        );
        // The NURBS circle (Piegl and Tiller, example 7.2) as a whole, and one quarter.
        let corners = [
            (1., 0.),
            (1., 1.),
            (0., 1.),
            (-1., 1.),
            (-1., 0.),
            (-1., -1.),
        ];
        let corners = [&corners[..], &[(0., -1.), (1., -1.), (1., 0.)]].concat();
        let points: Vec<DVec2> = corners.iter().map(|&(x, y)| DVec2::new(x, y) * r).collect();
        let weights: Vec<f64> = (0..9)
            .map(|i| if i % 2 == 1 { FRAC_1_SQRT_2 } else { 1.0 })
            .collect();
        let knots = vec![0., 0., 0., 1., 1., 2., 2., 3., 3., 4., 4., 4.];
        let nurbs = batten::BSpline::new(2, knots, points.clone(), Some(weights.clone())).unwrap();
        let mut poly = Vec::new();
        flatten(&nurbs, tol, &mut poly);
        assert_eq!(
            poly.len() as f64,
            fewest(TAU, r, tol),
            "NURBS circle {r} at {tol}"
        );
        assert_eq!(*poly.last().unwrap(), points[8]);
        let quarter = RationalBezier::new(&points[..3], &weights[..3]).unwrap();
        let mut poly = Vec::new();
        flatten(&quarter, tol, &mut poly);
        assert_eq!(
            poly.len() as f64,
            fewest(TAU / 4.0, r, tol),
            "quarter {r} at {tol}"
        );
        assert_eq!(*poly.last().unwrap(), points[2]);
    }
}

/// Thin ellipses (10:1 to 1000:1) at tolerances from a fifth of their smaller radius to
/// five times it, where a chord around a sharp end can pass it and come back: within the
/// tolerance both ways, with at most 1.1 times the chords of a greedy search by sampling:
/// each chord the longest that traces its piece within the tolerance (a point moving
/// forward along the chord stays within it of the arc's point at 400 samples in order; the
/// distance alone would admit a chord from tip to tip over several turns once the
/// tolerance passes the smaller radius). Greedy is optimal where a shorter piece of an
/// admissible chord's piece is admissible too, as here.
#[test]
fn thin_ellipses_near_their_smaller_radius_take_the_fewest_chords() {
    // Whether the chord traces its piece within `tol` (a point moving forward along it stays
    // within `tol` of the arc's point at each of 400 samples in order): each sample admits
    // the chord positions in an interval, and the point takes the least it can.
    let traces = |arc: &Arc, t0: f64, t1: f64, tol: f64| {
        let (a, b) = (arc.eval(t0), arc.eval(t1));
        let d = b - a;
        let dd = d.length_squared().max(f64::MIN_POSITIVE);
        let mut s = 0.0f64;
        (0..=400).all(|k| {
            let p = arc.eval(t0 + (t1 - t0) * k as f64 / 400.0) - a;
            let along = p.dot(d) / dd;
            let room = tol * tol - (p.length_squared() - along * along * dd).max(0.0);
            let half = (room.max(0.0) / dd).sqrt();
            s = s.max(along - half);
            room >= 0.0 && s <= (along + half).min(1.0)
        })
    };
    let fewest = |arc: &Arc, tol: f64| {
        let (mut t, mut n) = (0.0, 0);
        while t < 1.0 {
            n += 1;
            if traces(arc, t, 1.0, tol) {
                break;
            }
            let (mut lo, mut hi) = (t, 1.0);
            for _ in 0..40 {
                let m = 0.5 * (lo + hi);
                if traces(arc, t, m, tol) {
                    lo = m
                } else {
                    hi = m
                }
            }
            t = lo;
        }
        n
    };
    let mut rng = Rng(17);
    for i in 0..24 {
        let a = rng.range(5.0, 100.0);
        let b = a / 10f64.powf(rng.range(1.0, 3.0));
        let rotation = rng.range(-3.0, 3.0);
        let sweep = rng.range(2.0, 20.0) * if i % 2 == 0 { 1.0 } else { -1.0 };
        let arc = Arc::in_xy([1.0, -2.0], [a, b], rotation, rng.range(-4.0, 4.0), sweep).unwrap();
        let tol = b * 10f64.powf(rng.range(-0.7, 0.7));
        let mut poly = vec![arc.eval(0.0)];
        flatten(&arc, tol, &mut poly);
        for k in 0..=20_000 {
            let d = batten::measure::distance_to_polyline(arc.eval(k as f64 / 20_000.0), &poly);
            assert!(
                d <= tol * (1.0 + 1e-9),
                "{arc:?} at {tol}: curve point {d} away"
            );
        }
        for w in poly.windows(2) {
            for f in [0.25, 0.5, 0.75] {
                let q = w[0].lerp(w[1], f);
                // The nearest of 20,000 samples, then a golden-section search beside it.
                let dist = |t: f64| arc.eval(t).distance(q);
                let k = (0..=20_000)
                    .min_by(|&i, &j| dist(i as f64 / 2e4).total_cmp(&dist(j as f64 / 2e4)))
                    .unwrap_or(0) as f64;
                let (mut lo, mut hi) = ((k - 1.0).max(0.0) / 2e4, (k + 1.0).min(2e4) / 2e4);
                for _ in 0..100 {
                    let (m1, m2) = (lo + (hi - lo) * 0.382, lo + (hi - lo) * 0.618);
                    if dist(m1) < dist(m2) {
                        hi = m2
                    } else {
                        lo = m1
                    }
                }
                let d = dist(lo).min(dist(k / 2e4));
                assert!(
                    d <= tol * (1.0 + 1e-9),
                    "{arc:?} at {tol}: chord point {d} away"
                );
            }
        }
        let (n, min) = (poly.len() - 1, fewest(&arc, tol));
        assert!(
            n as f64 <= 1.1 * min as f64,
            "{arc:?} at {tol}: {n} chords, {min} suffice"
        );
    }
}

/// A straight cubic, evenly or unevenly parameterized, plans one piece (no density across
/// its tangent) and comes out as its chord; a cubic that is a point, as its end.
#[test]
fn straight_cubics_and_points_flatten_to_one_chord() {
    let v = |x: f64, y: f64| DVec2::new(x, y);
    let straight = [
        [v(0.0, 0.0), v(10.0, 0.0), v(20.0, 0.0), v(100.0, 0.0)],
        [v(0.0, 0.0), v(90.0, 90.0), v(95.0, 95.0), v(100.0, 100.0)],
        [v(5.0, 5.0); 4],
    ];
    for p in straight {
        for tol in [10.0, 0.1, 1e-6] {
            let mut out = Vec::new();
            flatten_bezier(&p, tol, &mut out);
            assert_eq!(out, vec![p[3]], "{p:?} at {tol}");
        }
    }
}
