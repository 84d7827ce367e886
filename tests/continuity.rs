//! Joint analysis and enforcement on paths.

use batten::continuity::{Continuity, EnforceOptions, Tolerances, analyze, enforce};
use batten::{Arc, DVec3, Error, Segment, Subpath};
use proptest::prelude::*;

fn v(x: f64, y: f64) -> DVec3 {
    DVec3::new(x, y, 0.0)
}

fn cubic(p: [DVec3; 4]) -> Segment {
    Segment::bezier(p.to_vec()).unwrap()
}

/// Two cubics meeting at (1, 0), the incoming handle `a` before it, the outgoing `b` after.
fn pair(a: DVec3, b: DVec3, knots: Option<Vec<f64>>) -> Subpath {
    let segs = vec![
        cubic([v(-2.0, 1.0), v(-1.0, 2.0), a, v(1.0, 0.0)]),
        cubic([v(1.0, 0.0), b, v(3.0, 3.0), v(4.0, 1.0)]),
    ];
    match knots {
        Some(k) => Subpath::with_knots(segs, false, k).unwrap(),
        None => Subpath::new(segs, false),
    }
}

#[test]
fn the_classes_are_ordered_by_strength() {
    use Continuity::*;
    assert!(None < C0 && C0 < G1 && G1 < C1 && C1 < G2 && G2 < C2);
    assert_eq!(
        [None, C0, G1, C1, G2, C2].map(|c| c.name()),
        ["none", "C0", "G1", "C1", "G2", "C2"]
    );
}

#[test]
fn joints_are_classified_from_derivatives_in_the_global_parameter() {
    let tol = Tolerances::default();
    // Collinear handles of equal length: C1.
    let j = analyze(&pair(v(0.0, 0.0), v(2.0, 0.0), None), &tol)[0];
    assert_eq!(j.continuity, Continuity::C1);
    assert_eq!((j.gap, j.angle_deg, j.speed_ratio), (0.0, 0.0, 1.0));
    assert_eq!(j.position, v(1.0, 0.0));
    // Collinear, the outgoing handle twice as long: G1 on uniform knots ...
    let j = analyze(&pair(v(0.0, 0.0), v(3.0, 0.0), None), &tol)[0];
    assert_eq!(j.continuity, Continuity::G1);
    assert_eq!(j.speed_ratio, 2.0);
    // ... and C1 when the outgoing segment has twice the parameter length.
    let j = analyze(
        &pair(v(0.0, 0.0), v(3.0, 0.0), Some(vec![0.0, 1.0, 3.0])),
        &tol,
    )[0];
    assert_eq!(j.continuity, Continuity::C1);
    assert_eq!(j.speed_ratio, 1.0);
    // A 30 degree kink: C0, and the angle is reported.
    let b = v(1.0 + 30f64.to_radians().cos(), 30f64.to_radians().sin());
    let j = analyze(&pair(v(0.0, 0.0), b, None), &tol)[0];
    assert_eq!(j.continuity, Continuity::C0);
    assert!((j.angle_deg - 30.0).abs() < 1e-12);
    // A gap: none.
    let mut gapped = pair(v(0.0, 0.0), v(2.0, 0.0), None);
    gapped.segments[1] = cubic([v(1.0, 1e-6), v(2.0, 0.0), v(3.0, 2.0), v(4.0, 1.0)]);
    let j = analyze(&gapped, &tol)[0];
    assert_eq!(j.continuity, Continuity::None);
    assert!((j.gap - 1e-6).abs() < 1e-18);
}

#[test]
fn degenerate_handles_use_the_next_distinct_point() {
    // The incoming handle sits on the joint: its direction comes from (-1, 0).
    let segs = vec![
        cubic([v(-2.0, 0.0), v(-1.0, 0.0), v(1.0, 0.0), v(1.0, 0.0)]),
        cubic([v(1.0, 0.0), v(2.0, 0.0), v(3.0, 1.0), v(4.0, 1.0)]),
    ];
    let j = analyze(&Subpath::new(segs, false), &Tolerances::default())[0];
    assert_eq!(j.angle_deg, 0.0);
    assert_eq!(j.continuity, Continuity::G1);
    assert!(!j.c1, "zero speed on one side only");
}

#[test]
fn closing_joints_count() {
    let square = |close_kink: bool| {
        let d = if close_kink { v(0.0, 0.5) } else { v(0.0, 0.0) };
        let segs = vec![
            cubic([v(0.0, 0.0), v(1.0, 0.0), v(2.0, 0.0), v(3.0, 0.0)]),
            cubic([v(3.0, 0.0), v(4.0, 0.0), v(-2.0, 0.0) + d, v(-1.0, 0.0)]),
            cubic([v(-1.0, 0.0), v(-0.5, 0.0), v(-0.5, 0.0), v(0.0, 0.0)]),
        ];
        Subpath::new(segs, true)
    };
    let r = analyze(&square(false), &Tolerances::default());
    assert_eq!(r.len(), 3);
    assert_eq!((r[2].incoming, r[2].outgoing), (2, 0));
    assert!(r[2].continuity >= Continuity::G1);
    let mut open = square(false);
    open.closed = false;
    assert_eq!(analyze(&open, &Tolerances::default()).len(), 2);
}

#[test]
fn g2_without_c1_is_reported_by_its_flag() {
    // Two arcs of one circle with different sweeps per unit parameter: the curvature
    // vectors agree, the speeds do not.
    let a = Arc {
        center: DVec3::ZERO,
        u: DVec3::X,
        v: DVec3::Y,
        start: 0.0,
        sweep: 1.0,
    };
    let b = Arc {
        start: 1.0,
        sweep: 2.0,
        ..a
    };
    let j = analyze(
        &Subpath::new(vec![Segment::Arc(a), Segment::Arc(b)], false),
        &Tolerances::default(),
    )[0];
    assert!(j.g2 && !j.c1);
    assert_eq!(j.continuity, Continuity::G1);
    assert!((j.speed_ratio - 2.0).abs() < 1e-12);
}

#[test]
fn c0_snapping_moves_both_ends_to_the_midpoint() {
    let mut sub = pair(v(0.0, 0.0), v(2.0, 0.0), None);
    sub.segments[1] = cubic([v(1.0, 0.2), v(2.0, 0.2), v(3.0, 2.0), v(4.0, 1.0)]);
    let r = enforce(&mut sub, Continuity::C0, &EnforceOptions::default()).unwrap();
    assert_eq!(r.changed, vec![0]);
    assert!((r.max_displacement - 0.1).abs() < 1e-15);
    assert_eq!(sub.segments[0].end(), v(1.0, 0.1));
    assert_eq!(sub.segments[1].start(), v(1.0, 0.1));
    // The handles moved with their ends: the tangents are unchanged.
    assert_eq!(sub.segments[1].eval_derivative(0.0), v(3.0, 0.0));
}

#[test]
fn lines_stay_straight_and_curves_align_to_them() {
    let segs = vec![
        Segment::line(v(-1.0, 0.0), v(1.0, 0.0)).unwrap(),
        cubic([v(1.0, 0.0), v(2.0, 0.1), v(3.0, 0.9), v(4.0, 1.0)]),
        Segment::line(v(4.0, 1.0), v(5.0, 1.05)).unwrap(),
        Segment::line(v(5.0, 1.05), v(6.0, 1.0)).unwrap(),
    ];
    let mut sub = Subpath::new(segs, false);
    let r = enforce(&mut sub, Continuity::C1, &EnforceOptions::default()).unwrap();
    // Joint 0: the cubic's handle takes the line's derivative (C1). Joint 1: the cubic's
    // end handle takes the next line's derivative. Joint 2: two lines, a 5.7 degree kink,
    // below the corner angle: nothing can move.
    assert_eq!(r.unenforceable, vec![2]);
    assert!(r.corners.is_empty());
    assert_eq!(sub.segments[0], Segment::Line([v(-1.0, 0.0), v(1.0, 0.0)]));
    let after = analyze(&sub, &Tolerances::default());
    assert!(after[0].continuity >= Continuity::C1 && after[1].continuity >= Continuity::C1);
    assert!(enforce(&mut sub, Continuity::G2, &EnforceOptions::default()).is_err());
}

/// Random chains of cubics that are C0 by construction, with the hard cases mixed in:
/// zero-length handles, collinear runs and repeated points.
fn chain() -> impl Strategy<Value = (Subpath, bool)> {
    let pt =
        || (-1e3..1e3f64, -1e3..1e3f64, -1e3..1e3f64).prop_map(|(x, y, z)| DVec3::new(x, y, z));
    (
        prop::collection::vec((pt(), pt(), pt(), 0u8..8), 2..8),
        pt(),
        any::<bool>(),
        prop::option::of(prop::collection::vec(0.1..10.0f64, 8)),
    )
        .prop_map(|(raw, start, closed, gaps)| {
            let mut segs = Vec::new();
            let mut p = start;
            let n = raw.len();
            for (k, (h1, h2, end, kind)) in raw.into_iter().enumerate() {
                let end = if closed && k == n - 1 { start } else { end };
                let (mut b1, mut b2, mut e) = (h1, h2, end);
                match kind {
                    0 => b1 = p, // zero-length handle
                    1 => b2 = e, // zero-length handle at the end
                    2 => e = p,  // a segment that starts and ends at one point
                    3 if k > 0 => {
                        // Collinear with the previous handle (already G1).
                        let Segment::Bezier(prev) = &segs[k - 1] else {
                            unreachable!()
                        };
                        let q = prev.points()[2];
                        b1 = p + (p - q) * 0.7;
                    }
                    _ => {}
                }
                if closed && k == n - 1 {
                    e = start;
                }
                segs.push(cubic([p, b1, b2, e]));
                p = e;
            }
            let sub = match gaps {
                Some(g) => {
                    let mut k = vec![0.0];
                    for x in &g[..segs.len()] {
                        k.push(k[k.len() - 1] + x);
                    }
                    Subpath::with_knots(segs, closed, k).unwrap()
                }
                None => Subpath::new(segs, closed),
            };
            (sub, closed)
        })
}

fn control_points(sub: &Subpath) -> Vec<DVec3> {
    sub.segments
        .iter()
        .flat_map(|s| s.control_points().unwrap())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn enforcement_meets_its_level_keeps_points_and_is_idempotent(
        (sub, _closed) in chain(),
        c1 in any::<bool>(),
        corner in 5.0..90.0f64,
    ) {
        let level = if c1 { Continuity::C1 } else { Continuity::G1 };
        let opts = EnforceOptions { corner_angle_deg: corner, ..EnforceOptions::default() };
        let mut fixed = sub.clone();
        let report = enforce(&mut fixed, level, &opts).unwrap();
        prop_assert!(report.unenforceable.is_empty(), "{:?}", report);
        // Every non-corner joint now meets the level.
        for j in analyze(&fixed, &opts.tolerances) {
            if !report.corners.contains(&j.index) {
                prop_assert!(j.continuity >= level, "joint {}: {:?}", j.index, j);
            }
        }
        // Corners are exactly the joints that bent more than the corner angle.
        for j in analyze(&sub, &opts.tolerances) {
            let corner_now = report.corners.contains(&j.index);
            prop_assert_eq!(corner_now, j.continuity < level && (j.angle_deg > corner || j.angle_deg.is_nan()));
        }
        // The points the curve passes through did not move.
        for (a, b) in sub.segments.iter().zip(&fixed.segments) {
            prop_assert_eq!(a.start(), b.start());
            prop_assert_eq!(a.end(), b.end());
        }
        // The report's displacement is the largest control point movement.
        let moved = control_points(&sub).iter().zip(control_points(&fixed)).map(|(a, b)| a.distance(b)).fold(0.0, f64::max);
        prop_assert_eq!(moved, report.max_displacement);
        // Enforcing twice changes nothing.
        let mut again = fixed.clone();
        let second = enforce(&mut again, level, &opts).unwrap();
        prop_assert!(second.changed.is_empty(), "{:?}", second);
        prop_assert_eq!(again, fixed);
    }
}

#[test]
fn bad_options_are_rejected() {
    let mut sub = pair(v(0.0, 0.0), v(2.0, 0.0), None);
    let opts = EnforceOptions {
        corner_angle_deg: f64::NAN,
        ..EnforceOptions::default()
    };
    assert!(matches!(
        enforce(&mut sub, Continuity::G1, &opts),
        Err(Error::BadParameter { .. })
    ));
}

#[test]
fn bend_lines_smooths_kinked_polylines_and_keeps_corners() {
    // A polyline with small kinks (3 and 6 degrees) and one 90-degree corner.
    let pts = [
        v(0.0, 0.0),
        v(10.0, 0.0),
        v(20.0, 10.0f64.to_radians().tan() * 10.0 * 0.3),
        v(30.0, 1.0),
        v(30.0, 20.0),
    ];
    let segs: Vec<Segment> = pts
        .windows(2)
        .map(|w| Segment::Line([w[0], w[1]]))
        .collect();
    let rigid = Subpath::new(segs.clone(), false);
    let mut a = rigid.clone();
    let r = enforce(&mut a, Continuity::G1, &EnforceOptions::default()).unwrap();
    assert_eq!(a, rigid, "lines are rigid by default");
    assert!(!r.unenforceable.is_empty());
    let mut b = rigid.clone();
    let opts = EnforceOptions {
        bend_lines: true,
        ..EnforceOptions::default()
    };
    let r = enforce(&mut b, Continuity::G1, &opts).unwrap();
    assert!(r.unenforceable.is_empty(), "{r:?}");
    assert_eq!(r.corners, [2], "{r:?}");
    let joints = analyze(&b, &Tolerances::default());
    for j in &joints {
        if j.index == 2 {
            assert!(
                (j.angle_deg - rigid_angle(&rigid, 2)).abs() < 1e-9,
                "corner kept"
            );
        } else {
            assert!(j.continuity >= Continuity::G1, "{j:?}");
        }
    }
    // The points the polyline passes through stay where they were.
    for (s, w) in b.segments.iter().zip(pts.windows(2)) {
        assert_eq!((s.start(), s.end()), (w[0], w[1]));
    }
    assert!(r.max_displacement > 0.0 && r.max_displacement < 10.0);
    // Enforcing again changes nothing.
    let again = b.clone();
    enforce(&mut b, Continuity::G1, &opts).unwrap();
    assert_eq!(b, again);
}

fn rigid_angle(s: &Subpath, joint: usize) -> f64 {
    analyze(s, &Tolerances::default())[joint].angle_deg
}
