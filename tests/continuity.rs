//! Joint analysis and enforcement on paths.

mod common;

use batten::continuity::{
    Continuity, EnforceOptions, Reason, Tolerances, Unenforced, analyze, enforce,
};
use batten::{Arc, DVec3, Error, RationalBezier, Segment, Subpath};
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

/// Joints of lines (second derivatives zero, where `classify` skips the curvature
/// computations) get the classes the definitions give: collinear lines of equal speed are
/// C2, of unequal speed G1 (not C1, so not G2 either), a kink C0; a line of zero length has
/// no curvature vector (NaN), so the joint after it is not G2; the same at coordinates
/// whose squares overflow (where the fast path is not taken).
#[test]
fn line_joints_get_the_classes_of_the_definitions() {
    let tol = Tolerances::default();
    let line = |a: DVec3, b: DVec3| Segment::Line([a, b]);
    let class = |segs: Vec<Segment>| {
        let r = analyze(&Subpath::new(segs, false), &tol)[0];
        (r.continuity, r.curvature_difference)
    };
    let (o, x, x3) = (v(0.0, 0.0), v(1.0, 0.0), v(3.0, 0.0));
    assert_eq!(
        class(vec![line(o, x), line(x, v(2.0, 0.0))]),
        (Continuity::C2, 0.0)
    );
    assert_eq!(class(vec![line(o, x), line(x, x3)]).0, Continuity::G1);
    assert_eq!(
        class(vec![line(o, x), line(x, v(1.0, 1.0))]).0,
        Continuity::C0
    );
    let (c, k) = class(vec![line(x, x), line(x, x3)]);
    assert!(c < Continuity::G2 && k.is_nan(), "{c:?} {k}");
    let big = 1e200;
    let far = |segs: Vec<Segment>| class(segs).0;
    assert_eq!(
        far(vec![line(o, x * big), line(x * big, x * 2.0 * big)]),
        Continuity::C2
    );
    assert_eq!(
        far(vec![line(o, x * big), line(x * big, x3 * big)]),
        Continuity::G1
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
    assert_eq!(
        r.unenforceable,
        vec![Unenforced {
            joint: 2,
            reason: Reason::Rigid
        }]
    );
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
        let opts = EnforceOptions::default().with_corner_angle_deg(corner);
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
            prop_assert_eq!(corner_now, j.continuity < level && j.angle_deg > corner);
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
    let opts = EnforceOptions::default().with_corner_angle_deg(f64::NAN);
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
    let opts = EnforceOptions::default().with_bend_lines(true);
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

/// The kind of one segment of a mixed chain.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Line,
    Circular,
    Elliptic,
    Quadratic,
    Cubic,
    Conic,
}

/// One segment of a mixed chain: its kind, a length scale, a sweep for arcs (degrees), a
/// weight for conics, free numbers for the other points, and the turn at its start:
/// 0 (already smooth), a small kink, or a corner.
type Piece = (Kind, f64, f64, f64, [f64; 4], u8, f64);

fn piece() -> impl Strategy<Value = Piece> {
    (
        prop_oneof![
            Just(Kind::Line),
            Just(Kind::Circular),
            Just(Kind::Elliptic),
            Just(Kind::Quadratic),
            Just(Kind::Cubic),
            Just(Kind::Conic),
        ],
        0.5..20.0f64,
        prop_oneof![-300.0..-10.0f64, 10.0..300.0f64],
        0.2..3.0f64,
        prop::array::uniform4(-1.0..1.0f64),
        0u8..8,
        0.01..5.0f64,
    )
}

fn rot(d: DVec3, deg: f64) -> DVec3 {
    let (s, c) = deg.to_radians().sin_cos();
    DVec3::new(d.x * c - d.y * s, d.x * s + d.y * c, 0.0)
}

fn left(d: DVec3) -> DVec3 {
    DVec3::new(-d.y, d.x, 0.0)
}

/// A chain of lines, circular and elliptic arcs (any sweep, sheared ellipses too),
/// quadratics, cubics and rational quadratics, C0 by construction, each segment starting
/// in the direction the previous one ended turned by its `turn`: 0, a kink below 5
/// degrees, or a corner of 40 to 120 degrees.
fn build(pieces: &[Piece]) -> Subpath {
    let mut p = v(0.0, 0.0);
    let mut dir = v(1.0, 0.0);
    let mut segs = Vec::new();
    for &(kind, len, sweep, w, f, turn_kind, kink) in pieces {
        let turn = match turn_kind {
            0 | 1 => 0.0,
            2 => 40.0 + kink * 16.0,
            3 => -kink,
            _ => kink,
        };
        let d = rot(dir, turn);
        let off = |a: f64, b: f64| p + d * (len * (0.5 + a.abs())) + left(d) * (len * b);
        let seg = match kind {
            Kind::Line => Segment::Line([p, p + d * len]),
            Kind::Circular | Kind::Elliptic => {
                // The tangent at the start is sweep * v: v along d for a positive sweep.
                // u is off d: perpendicular for a circle, any length and a shear along d
                // for an ellipse.
                let sgn = sweep.signum();
                let u = match kind {
                    Kind::Circular => left(d) * (-len * sgn),
                    _ => left(d) * (-len * (0.3 + f[0].abs()) * sgn) + d * (len * 0.5 * f[1]),
                };
                Segment::Arc(Arc {
                    center: p - u,
                    u,
                    v: d * (len * sgn),
                    start: 0.0,
                    sweep: sweep.to_radians(),
                })
            }
            Kind::Quadratic => {
                Segment::bezier(vec![p, p + d * len * 0.5, off(f[0], f[1])]).unwrap()
            }
            Kind::Cubic => {
                let h = if turn_kind == 1 { p } else { p + d * len * 0.4 };
                let p2 = if turn_kind == 1 {
                    p + d * len * 0.3
                } else {
                    off(f[0], f[1])
                };
                Segment::bezier(vec![p, h, p2, off(f[2], f[3]) + d * len]).unwrap()
            }
            Kind::Conic => Segment::Rational(
                RationalBezier::new(&[p, p + d * len * 0.5, off(f[0], f[1])], &[1.0, w, 1.0])
                    .unwrap(),
            ),
        };
        p = seg.end();
        dir = seg.tangent_direction(true, 0.0).unwrap();
        segs.push(seg);
    }
    Subpath::new(segs, false)
}

/// Whether `sub` passes through `points` in order (each within `eps`), starting at the
/// first: the on-curve points of the input are among the joints of the result.
fn passes_through(sub: &Subpath, points: &[DVec3], eps: f64) -> bool {
    let mut ends =
        std::iter::once(sub.segments[0].start()).chain(sub.segments.iter().map(|s| s.end()));
    points.iter().all(|q| ends.any(|e| e.distance(*q) <= eps))
        && sub.segments[0].start().distance(points[0]) <= eps
        && sub
            .segments
            .last()
            .unwrap()
            .end()
            .distance(points[points.len() - 1])
            <= eps
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn mixed_chains_reach_their_level_with_bounded_movement(
        pieces in prop::collection::vec(piece(), 2..7),
        c1 in any::<bool>(),
        bend_lines in any::<bool>(),
    ) {
        let level = if c1 { Continuity::C1 } else { Continuity::G1 };
        let sub = build(&pieces);
        let opts = EnforceOptions::default().with_bend_lines(bend_lines);
        let tol = opts.tolerances;
        let mut fixed = sub.clone();
        let report = enforce(&mut fixed, level, &opts).unwrap();
        // Every joint of the result meets the level, is a corner, or is a joint of two lines
        // that may not bend.
        for j in analyze(&fixed, &tol) {
            if j.continuity >= level {
                continue;
            }
            if report.corners.contains(&j.index) {
                prop_assert!(j.angle_deg > opts.corner_angle_deg, "{:?}", j);
                continue;
            }
            let why = report.unenforceable.iter().find(|u| u.joint == j.index);
            prop_assert_eq!(why.map(|u| u.reason), Some(Reason::Rigid), "joint {:?} {:?}", j, report);
            prop_assert!(!bend_lines);
            prop_assert!(matches!(fixed.segments[j.incoming], Segment::Line(_)));
            prop_assert!(matches!(fixed.segments[j.outgoing], Segment::Line(_)));
        }
        // The points the curve passes through stay (arcs to the rounding of their centre form).
        let size = sub.segments.iter().map(common::polygon_length).sum::<f64>();
        let mut on_curve = vec![sub.segments[0].start()];
        on_curve.extend(sub.segments.iter().map(Segment::end));
        prop_assert!(passes_through(&fixed, &on_curve, 1e-12 * size));
        // G1 movement: no more than the largest kink (radians) times the longest polygon,
        // plus a third of a polygon where a zero-length handle was given a length.
        if !c1 {
            let kinks = analyze(&sub, &tol);
            let worst = kinks
                .iter()
                .filter(|j| j.continuity < level && j.angle_deg <= opts.corner_angle_deg)
                .map(|j| j.angle_deg.to_radians())
                .fold(0.0, f64::max);
            let longest = sub.segments.iter().map(common::polygon_length).fold(0.0, f64::max);
            let zero_handles = pieces.iter().any(|p| p.5 == 1 && matches!(p.0, Kind::Cubic));
            let bound = worst * longest + if zero_handles { longest / 3.0 } else { 0.0 };
            prop_assert!(report.max_displacement <= bound * (1.0 + 1e-9) + 1e-12 * size,
                "moved {} > {} ({:?})", report.max_displacement, bound, report);
        }
        // Arcs stay arcs where the rule says: the last segment is an arc whose start joint
        // is a kink against a segment that cannot turn, and its far end is open. (A
        // circular arc of at most 120 degrees: the refit then moves it well within the
        // bound; an eccentric ellipse near a half turn may need more and is made rational.)
        let n = sub.segments.len();
        let last_kink = analyze(&sub, &tol).last().copied().unwrap();
        let circular = matches!(pieces[n - 1].0, Kind::Circular);
        if !c1
            && circular
            && matches!(sub.segments[n - 1], Segment::Arc(a) if a.sweep.abs() <= 120f64.to_radians())
            && matches!(sub.segments[n - 2], Segment::Line(_) | Segment::Arc(_))
            && last_kink.continuity < level
            && last_kink.angle_deg <= opts.corner_angle_deg
            && last_kink.angle_deg > 0.01
        {
            prop_assert!(matches!(fixed.segments.last(), Some(Segment::Arc(_))), "{:?}", report);
        }
        // Enforcing twice changes nothing.
        let mut again = fixed.clone();
        let second = enforce(&mut again, level, &opts).unwrap();
        prop_assert!(second.changed.is_empty(), "{:?}", second);
        prop_assert_eq!(again, fixed);
    }
}

/// A line, then an arc with a kink at their joint whose far end is open, or against a
/// second line.
fn line_then_arc(arc: Arc, kink_deg: f64, then_line: bool) -> Subpath {
    let start = arc.eval(0.0);
    let d = rot(arc.eval_derivative(0.0).normalize(), -kink_deg);
    let mut segs = vec![Segment::Line([start - d * 5.0, start]), Segment::Arc(arc)];
    if then_line {
        let e = arc.eval(1.0);
        segs.push(Segment::Line([
            e,
            e + arc.eval_derivative(1.0).normalize() * 4.0,
        ]));
    }
    Subpath::new(segs, false)
}

#[test]
fn arcs_with_a_free_end_are_refitted_as_arcs() {
    let circle = Arc {
        center: v(0.0, 0.0),
        u: v(3.0, 0.0),
        v: v(0.0, 3.0),
        start: -0.3,
        sweep: 90f64.to_radians(),
    };
    // An ellipse with semi-diameters that are not perpendicular, swept clockwise.
    let ellipse = Arc {
        center: v(1.0, 2.0),
        u: v(4.0, 1.0),
        v: v(0.5, 2.0),
        start: 0.4,
        sweep: -70f64.to_radians(),
    };
    for (arc, kink) in [(circle, 3.0), (ellipse, 2.0), (circle, -4.5)] {
        let sub = line_then_arc(arc, kink, false);
        let tol = Tolerances::default();
        assert!((analyze(&sub, &tol)[0].angle_deg - kink.abs()).abs() < 1e-9);
        let mut fixed = sub.clone();
        let r = enforce(&mut fixed, Continuity::G1, &EnforceOptions::default()).unwrap();
        let Segment::Arc(new) = fixed.segments[1] else {
            panic!("not an arc: {r:?}");
        };
        assert_eq!(r.converted.len(), 1, "{r:?}");
        assert_eq!(fixed.segments[0], sub.segments[0], "the line stays");
        assert!(analyze(&fixed, &tol)[0].continuity >= Continuity::G1);
        // Same end points, to the rounding of the centre form; in the same plane.
        let scale = 10.0;
        assert!(new.eval(0.0).distance(arc.eval(0.0)) < 1e-14 * scale);
        assert!(new.eval(1.0).distance(arc.eval(1.0)) < 1e-14 * scale);
        assert_eq!(new.eval(0.5).z, 0.0);
        assert_eq!(new.sweep.signum(), arc.sweep.signum());
        // Moved no more than the kink times the arc's control polygon, and measured.
        let moved = (0..=64)
            .map(|k| {
                arc.eval(k as f64 / 64.0)
                    .distance(new.eval(k as f64 / 64.0))
            })
            .fold(0.0, f64::max);
        assert!(moved > 0.0 && moved <= r.max_displacement * (1.0 + 1e-12));
        assert!(
            r.max_displacement
                <= kink.abs().to_radians() * common::polygon_length(&sub.segments[1])
        );
        // Idempotent.
        let mut again = fixed.clone();
        assert!(
            enforce(&mut again, Continuity::G1, &EnforceOptions::default())
                .unwrap()
                .changed
                .is_empty()
        );
        assert_eq!(again, fixed);
    }
}

#[test]
fn arcs_held_at_both_ends_become_rational_cubics_at_their_kinks() {
    let arc = Arc {
        center: v(0.0, 0.0),
        u: v(3.0, 0.0),
        v: v(0.0, 2.0),
        start: 0.0,
        sweep: 200f64.to_radians(),
    };
    let sub = line_then_arc(arc, 3.0, true);
    let tol = Tolerances::default();
    for level in [Continuity::G1, Continuity::C1] {
        let mut fixed = sub.clone();
        let r = enforce(&mut fixed, level, &EnforceOptions::default()).unwrap();
        // 200 degrees: three rational pieces; the first (at the kink) raised to a cubic.
        // For C1 the joints where a side has no handle of its own get their speeds from
        // the knots, which this subpath did not have: nothing else moves.
        assert_eq!(fixed.segments.len(), 5, "{r:?}");
        assert!(r.unenforceable.is_empty(), "{r:?}");
        let degrees: Vec<usize> = fixed.segments[1..4]
            .iter()
            .map(|s| match s {
                Segment::Rational(q) => q.degree(),
                s => panic!("{s:?}"),
            })
            .collect();
        assert_eq!(degrees, [3, 2, 2]);
        assert_eq!(r.knots_set, level == Continuity::C1);
        assert_eq!(fixed.segments[0], sub.segments[0]);
        assert_eq!(fixed.segments[4], sub.segments[2]);
        for j in analyze(&fixed, &tol) {
            assert!(j.continuity >= level, "{j:?}");
        }
        // The untouched middle piece is still on the ellipse.
        let mid = fixed.segments[2].eval(0.5);
        let (x, y) = (mid.x / 3.0, mid.y / 2.0);
        assert!((x * x + y * y - 1.0).abs() < 1e-12);
        assert!(r.max_displacement <= 3f64.to_radians() * common::polygon_length(&sub.segments[1]));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The documented rule for keeping arcs: a circular arc of at most 120 degrees after a
    /// line, kinked by up to 5 degrees and less than a quarter of its sweep (a larger kink
    /// the wrong way would flip the arc's sense, which the rule refuses), with its far end
    /// open, is refitted as an arc with
    /// the same end points, G1 at the joint, within the movement bound. (Elliptic arcs are
    /// refitted when the bound allows it, and otherwise made rational: both are accepted,
    /// and the result is G1 either way.)
    #[test]
    fn kinked_arcs_with_a_free_end_stay_arcs(
        radius in 0.1..100.0f64,
        sweep in prop_oneof![-120.0..-5.0f64, 5.0..120.0f64],
        start in -3.0..3.0f64,
        kink in prop_oneof![-1.0..-0.002f64, 0.002..1.0f64],
        shear in prop::option::of((0.2..3.0f64, -1.0..1.0f64)),
    ) {
        let kink = kink * (sweep.abs() / 4.0).min(5.0);
        let (a, b) = match shear {
            None => (v(radius, 0.0), v(0.0, radius)),
            Some((aspect, s)) => (v(radius, 0.0), v(radius * s, radius * aspect)),
        };
        let arc = Arc { center: v(1.0, -2.0), u: a, v: b, start, sweep: sweep.to_radians() };
        let sub = line_then_arc(arc, kink, false);
        let tol = Tolerances::for_size(radius * 4.0);
        let opts = EnforceOptions::default().with_tolerances(tol);
        let mut fixed = sub.clone();
        let r = enforce(&mut fixed, Continuity::G1, &opts).unwrap();
        prop_assert!(r.unenforceable.is_empty(), "{:?}", r);
        for j in analyze(&fixed, &tol) {
            prop_assert!(j.continuity >= Continuity::G1, "{:?}", j);
        }
        prop_assert_eq!(&fixed.segments[0], &sub.segments[0]);
        let last = fixed.segments.last().unwrap();
        prop_assert!(last.end().distance(arc.eval(1.0)) <= 1e-12 * radius * 4.0);
        match (&fixed.segments[1], shear) {
            (Segment::Arc(_), _) => {
                prop_assert_eq!(fixed.segments.len(), 2);
                prop_assert!(r.max_displacement <= kink.abs().to_radians() * common::polygon_length(&sub.segments[1]) * (1.0 + 1e-12));
            }
            (other, None) => prop_assert!(false, "a circular arc was not kept: {:?}", other),
            (Segment::Rational(_), Some(_)) => {}
            (other, Some(_)) => prop_assert!(false, "{:?}", other),
        }
    }
}

/// Knots cannot drift against the segments: after a segment is pushed through the public
/// field, the stale knots are not reported, and every interval is one unit.
#[test]
fn stale_knots_are_not_reported() {
    let p = |x: f64| DVec3::new(x, 0.0, 0.0);
    let segs = vec![
        Segment::line(p(0.0), p(1.0)).unwrap(),
        Segment::line(p(1.0), p(3.0)).unwrap(),
    ];
    let mut s = Subpath::with_knots(segs, false, vec![0.0, 1.0, 3.0]).unwrap();
    assert_eq!(s.knots(), Some(&[0.0, 1.0, 3.0][..]));
    assert_eq!(s.knot_interval(1), 2.0);
    s.segments.push(Segment::line(p(3.0), p(4.0)).unwrap());
    assert_eq!(s.knots(), None);
    assert_eq!(s.knot_interval(1), 1.0);
    assert_eq!(s.reversed().knots(), None);
    // Set again for the new segments, they are back.
    s.set_knots(Some(vec![0.0, 1.0, 3.0, 4.0])).unwrap();
    assert_eq!(s.knot_interval(2), 1.0);
    assert_eq!(s.reversed().knots(), Some(&[0.0, 1.0, 3.0, 4.0][..]));
}
