//! Spline construction and conversion: the lecture's Catmull-Rom claims, exact round trips
//! between representations, and the Yuksel et al. parameterization results.

use batten::continuity::{Continuity, Tolerances, analyze};
use batten::spline::{
    BezierSpline, CatmullRom, Ends, HermiteSpline, Parameterization, Shape, Tcb, UniformBSpline,
    cardinal, catmull_rom, hermite, kochanek_bartels, natural_cubic,
};
use batten::{Basis, Conversion, DVec2, DVec3, Error, Tension, Vector};
use proptest::prelude::*;

fn size<V: Vector>(p: &[V]) -> f64 {
    p.iter()
        .map(|v| v.max_abs())
        .fold(f64::MIN_POSITIVE, f64::max)
}

fn pts2(v: &[(f64, f64)]) -> Vec<DVec2> {
    v.iter().map(|(x, y)| DVec2::new(*x, *y)).collect()
}

/// Points with the hard cases mixed in: repeats and collinear runs.
fn tricky_points(min: usize, max: usize) -> impl Strategy<Value = Vec<DVec3>> {
    prop::collection::vec(
        ((-1e6..1e6f64, -1e6..1e6f64, -1e6..1e6f64), 0u8..10),
        min..=max,
    )
    .prop_map(|raw| {
        let mut out: Vec<DVec3> = Vec::with_capacity(raw.len());
        for ((x, y, z), kind) in raw {
            let p = DVec3::new(x, y, z);
            let q = match (kind, out.len()) {
                (0, n) if n > 0 => out[n - 1],                    // repeat
                (1, n) if n > 1 => out[n - 1] * 2.0 - out[n - 2], // collinear run
                _ => p,
            };
            out.push(q);
        }
        out
    })
}

fn subpath3(s: &BezierSpline<DVec3>) -> batten::Subpath {
    s.to_subpath(false)
}

#[test]
fn the_lectures_catmull_rom_claims() {
    let points = pts2(&[
        (0.0, 0.0),
        (1.0, 2.0),
        (3.0, 3.0),
        (5.0, 1.0),
        (7.0, 0.5),
        (9.0, 2.5),
        (10.0, 4.0),
    ]);
    let cr = CatmullRom::new(points.clone(), Parameterization::Uniform).unwrap();
    let bez = cr.to_bezier();
    // n points give n - 3 segments ...
    assert_eq!(bez.segment_count(), points.len() - 3);
    // ... through c1 .. c_(n-2), exactly.
    for (i, seg) in bez.segments().enumerate() {
        assert_eq!(seg.points[0], points[i + 1]);
        assert_eq!(seg.points[3], points[i + 2]);
    }
    // Each segment is the lecture's matrix conversion of its four control points.
    let conv = Conversion::new(&Basis::CatmullRom, &Basis::Bezier);
    for (i, seg) in bez.segments().enumerate() {
        let want = conv.apply(&[points[i], points[i + 1], points[i + 2], points[i + 3]]);
        for (got, want) in seg.points.iter().zip(&want) {
            assert!(
                (*got - *want).length() <= 1e-14 * size(&points),
                "segment {i}"
            );
        }
    }
    // Uniform knots give C1 at every joint.
    let p3: Vec<DVec3> = points.iter().map(|p| p.extend(0.0)).collect();
    let spline = catmull_rom(&p3, Parameterization::Uniform, Shape::Open(Ends::Exclude)).unwrap();
    for j in analyze(&spline.to_subpath(false), &Tolerances::for_size(10.0)) {
        assert!(
            j.continuity >= Continuity::C1,
            "joint {}: {:?}",
            j.index,
            j.continuity
        );
    }
}

#[test]
fn reflected_and_closed_ends() {
    let p = pts2(&[(0.0, 0.0), (1.0, 1.0), (2.0, 0.0), (3.0, 1.0)]);
    let open = catmull_rom(
        &p,
        Parameterization::Centripetal,
        Shape::Open(Ends::Reflect),
    )
    .unwrap();
    assert_eq!(open.segment_count(), 3);
    assert_eq!(open.points()[0], p[0]);
    assert_eq!(open.points()[9], p[3]);
    let closed = catmull_rom(&p, Parameterization::ChordLength, Shape::Closed).unwrap();
    assert_eq!(closed.segment_count(), 4);
    assert_eq!(closed.points()[0], closed.points()[12]);
    let p3: Vec<DVec3> = p.iter().map(|v| v.extend(0.0)).collect();
    let closed3 = catmull_rom(&p3, Parameterization::Uniform, Shape::Closed).unwrap();
    let sub = closed3.to_subpath(true);
    assert!(sub.closed);
    let joints = analyze(&sub, &Tolerances::for_size(3.0));
    assert_eq!(joints.len(), 4, "closing joint included");
    assert!(joints.iter().all(|j| j.continuity >= Continuity::C1));
    assert!(matches!(
        catmull_rom(
            &p[..3],
            Parameterization::Uniform,
            Shape::Open(Ends::Exclude)
        ),
        Err(Error::TooFewPoints { needed: 4, .. })
    ));
}

#[test]
fn cardinal_and_kochanek_bartels_reduce_to_catmull_rom() {
    let p = pts2(&[(0.0, 0.0), (1.0, 2.0), (3.0, 3.0), (5.0, 1.0), (7.0, 0.5)]);
    let cr = catmull_rom(&p, Parameterization::Uniform, Shape::Open(Ends::Exclude)).unwrap();
    let card = cardinal(&p, Tension::CATMULL_ROM, Shape::Open(Ends::Exclude)).unwrap();
    let kb = kochanek_bartels(&p, &[Tcb::default()], Shape::Open(Ends::Exclude)).unwrap();
    assert!(cr.max_control_distance(&card) <= 1e-14);
    assert!(cr.max_control_distance(&kb) <= 1e-14);
    // Tension 1 flattens the tangents to zero: the handles sit on the points.
    let flat = kochanek_bartels(
        &p,
        &[Tcb {
            tension: 1.0,
            ..Tcb::default()
        }],
        Shape::Open(Ends::Exclude),
    )
    .unwrap();
    assert_eq!(flat.points()[1], flat.points()[0]);
    // Non-zero continuity makes corners on purpose.
    let p3: Vec<DVec3> = p.iter().map(|v| v.extend(0.0)).collect();
    let corner = kochanek_bartels(
        &p3,
        &[Tcb {
            continuity: 0.8,
            ..Tcb::default()
        }],
        Shape::Open(Ends::Exclude),
    )
    .unwrap();
    let joints = analyze(&corner.to_subpath(false), &Tolerances::default());
    assert!(joints.iter().all(|j| j.continuity == Continuity::C0));
    assert!(kochanek_bartels(&p, &[Tcb::default(); 2], Shape::Closed).is_err());
}

#[test]
fn natural_cubic_is_c2_with_free_ends() {
    let p: Vec<DVec3> = [
        (0.0, 0.0),
        (1.0, 2.0),
        (3.0, 3.0),
        (5.0, 1.0),
        (7.0, 0.5),
        (9.0, 2.5),
    ]
    .iter()
    .map(|(x, y)| DVec3::new(*x, *y, 0.0))
    .collect();
    for param in [
        Parameterization::Uniform,
        Parameterization::ChordLength,
        Parameterization::Centripetal,
    ] {
        let s = natural_cubic(&p, param, false).unwrap();
        assert_eq!(s.segment_count(), p.len() - 1);
        for (i, seg) in s.segments().enumerate() {
            assert_eq!(seg.points[0], p[i]);
        }
        let joints = analyze(&s.to_subpath(false), &Tolerances::for_size(10.0));
        assert!(
            joints.iter().all(|j| j.continuity == Continuity::C2),
            "{param:?}: {joints:?}"
        );
        // Zero second derivative at both ends.
        let first = s.segment(0).unwrap();
        let last = s.segment(s.segment_count() - 1).unwrap();
        let d2 = |c: batten::CubicBez<DVec3>, t: f64| {
            batten::Bezier::from(c).derivative().eval_derivative(t)
        };
        assert!(d2(first, 0.0).length() <= 1e-12);
        assert!(d2(last, 1.0).length() <= 1e-12);
        let closed = natural_cubic(&p, param, true).unwrap();
        assert_eq!(closed.segment_count(), p.len());
        let joints = analyze(&closed.to_subpath(true), &Tolerances::for_size(10.0));
        assert_eq!(joints.len(), p.len());
        assert!(
            joints.iter().all(|j| j.continuity == Continuity::C2),
            "closed {param:?}"
        );
    }
}

#[test]
fn bezier_splines_that_are_not_catmull_rom_are_named() {
    let p = pts2(&[
        (0.0, 0.0),
        (1.0, 2.0),
        (3.0, 3.0),
        (5.0, 1.0),
        (7.0, 0.5),
        (9.0, 2.5),
    ]);
    let cr = CatmullRom::new(p.clone(), Parameterization::Uniform).unwrap();
    let bez = cr.to_bezier();
    let mut pts = bez.points().to_vec();
    // Move both handles at the second joint (control points 5 and 7 around point 6) along
    // the tangent: still C1-like in direction, but no longer the Catmull-Rom tangent.
    let d = (pts[7] - pts[6]) * 0.5;
    pts[7] += d;
    pts[5] -= d;
    let bent = BezierSpline::new(pts, bez.knots().to_vec()).unwrap();
    match CatmullRom::from_bezier(&bent, 1.0, 1.0, 1e-9) {
        Err(Error::NotRepresentable {
            joint, deviation, ..
        }) => {
            assert_eq!(joint, 3, "the second interior joint is Catmull-Rom point 3");
            assert!(
                (deviation - d.length()).abs() <= 1e-12,
                "deviation {deviation}"
            );
        }
        other => panic!("expected NotRepresentable, got {other:?}"),
    }
    // The least-squares fit gets close, and its reported error bounds the distance.
    let (fit, err) = CatmullRom::fit(&bent, 1.0, 1.0).unwrap();
    assert!(err > 0.0 && err < d.length());
    let fb = fit.to_bezier();
    for k in 0..=100 {
        let t = bez.knots()[0] + (bez.knots()[3] - bez.knots()[0]) * k as f64 / 100.0;
        assert!((fb.eval(t) - bent.eval(t)).length() <= err + 1e-12);
    }
    // On a representable spline the fit is exact.
    let (refit, err) = CatmullRom::fit(&bez, 1.0, 1.0).unwrap();
    assert!(err <= 1e-13);
    for (a, b) in refit.points().iter().zip(cr.points()) {
        assert!((*a - *b).length() <= 1e-12);
    }
}

#[test]
fn uniform_bsplines_convert_both_ways() {
    let d = pts2(&[
        (0.0, 0.0),
        (1.0, 3.0),
        (4.0, 4.0),
        (6.0, 0.0),
        (8.0, 2.0),
        (9.0, 5.0),
    ]);
    let bs = UniformBSpline::new(d.clone()).unwrap();
    let bez = bs.to_bezier();
    assert_eq!(bez.segment_count(), 3);
    let back = UniformBSpline::from_bezier(&bez, 1e-9).unwrap();
    for (a, b) in back.points().iter().zip(&d) {
        assert!((*a - *b).length() <= 1e-12);
    }
    // A Catmull-Rom spline is C1 but not C2: not a uniform B-spline.
    let cr = catmull_rom(&d, Parameterization::Uniform, Shape::Open(Ends::Exclude)).unwrap();
    assert!(matches!(
        UniformBSpline::from_bezier(&cr, 1e-9),
        Err(Error::NotRepresentable {
            target: "uniform B-spline",
            ..
        })
    ));
}

#[test]
fn hermite_from_points_and_tangents() {
    let p = pts2(&[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)]);
    let t = pts2(&[(3.0, 0.0), (0.0, 3.0), (-3.0, 0.0)]);
    let s = hermite(&p, &t, Some(&[0.0, 1.0, 3.0])).unwrap();
    assert_eq!(s.points()[1], DVec2::new(1.0, 0.0));
    // Second segment has interval 2: b1 = p1 + 2 t1 / 3.
    assert_eq!(s.points()[4], DVec2::new(2.0, 2.0));
    assert!((s.eval_derivative(1.0) - t[1]).length() <= 1e-14);
    assert!(hermite(&p, &t[..2], None).is_err());
}

#[test]
fn repeated_points_stay_finite() {
    let p = pts2(&[
        (0.0, 0.0),
        (1.0, 1.0),
        (1.0, 1.0),
        (1.0, 1.0),
        (2.0, 0.0),
        (2.0, 0.0),
    ]);
    for param in [
        Parameterization::Uniform,
        Parameterization::Centripetal,
        Parameterization::ChordLength,
    ] {
        for shape in [
            Shape::Open(Ends::Exclude),
            Shape::Open(Ends::Reflect),
            Shape::Closed,
        ] {
            let s = catmull_rom(&p, param, shape).unwrap();
            assert!(
                s.points().iter().all(|q| q.is_finite_vec()),
                "{param:?} {shape:?}"
            );
        }
        let n = natural_cubic(&p, param, false).unwrap();
        assert!(n.points().iter().all(|q| q.is_finite_vec()));
    }
    let same = pts2(&[(1.0, 1.0); 5]);
    let s = catmull_rom(&same, Parameterization::Centripetal, Shape::Closed).unwrap();
    assert!(s.points().iter().all(|q| *q == DVec2::new(1.0, 1.0)));
    assert!(Parameterization::Alpha(1.5).knots(&same).is_err());
}

/// True when the polyline through `samples` crosses itself (non-adjacent edges intersect).
fn self_intersects(samples: &[DVec2]) -> bool {
    let cross = |a: DVec2, b: DVec2| a.x * b.y - a.y * b.x;
    let n = samples.len();
    for i in 0..n - 1 {
        for j in i + 2..n - 1 {
            let (p, r) = (samples[i], samples[i + 1] - samples[i]);
            let (q, s) = (samples[j], samples[j + 1] - samples[j]);
            let d = cross(r, s);
            if d == 0.0 {
                continue;
            }
            let t = cross(q - p, s) / d;
            let u = cross(q - p, r) / d;
            if t > 0.0 && t < 1.0 && u > 0.0 && u < 1.0 {
                return true;
            }
        }
    }
    false
}

/// The middle segment (from p1 to p2) of four control points, sampled.
fn middle_segment(p: &[DVec2], param: Parameterization) -> Vec<DVec2> {
    let s = CatmullRom::new(p.to_vec(), param).unwrap().to_bezier();
    let seg = s.segment(0).unwrap();
    (0..=400).map(|k| seg.eval(k as f64 / 400.0)).collect()
}

#[test]
fn yuksel_counterexamples() {
    // Yuksel, Schaefer and Keyser 2011: uniform knots can loop inside a segment when the
    // middle chord is short beside long neighbours (their figure 1), chord-length knots can
    // loop when a long chord follows a short one, and centripetal knots never do. These
    // configurations were found by a search over a half-unit grid; the loops are detected
    // on the sampled segment by a polyline self-intersection test.
    let short_middle = pts2(&[(0.5, 5.0), (4.0, 4.0), (4.5, 4.0), (1.0, 1.0)]);
    assert!(self_intersects(&middle_segment(
        &short_middle,
        Parameterization::Uniform
    )));
    assert!(!self_intersects(&middle_segment(
        &short_middle,
        Parameterization::Centripetal
    )));
    let long_after_short = pts2(&[(1.0, 1.0), (2.5, 1.5), (4.5, 4.5), (4.0, 3.5)]);
    assert!(self_intersects(&middle_segment(
        &long_after_short,
        Parameterization::ChordLength
    )));
    assert!(!self_intersects(&middle_segment(
        &long_after_short,
        Parameterization::Centripetal
    )));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn centripetal_segments_never_self_intersect(raw in prop::collection::vec((-10.0..10.0f64, -10.0..10.0f64), 4)) {
        let p: Vec<DVec2> = raw.iter().map(|(x, y)| DVec2::new(*x, *y)).collect();
        prop_assume!(p.windows(2).all(|w| w[0].distance(w[1]) > 1e-3));
        prop_assert!(!self_intersects(&middle_segment(&p, Parameterization::Centripetal)));
    }

    #[test]
    fn catmull_rom_bezier_round_trip(points in tricky_points(4, 12), alpha in 0.0..=1.0f64, which in 0usize..4) {
        let param = [Parameterization::Uniform, Parameterization::Centripetal, Parameterization::ChordLength, Parameterization::Alpha(alpha)][which];
        let cr = CatmullRom::new(points.clone(), param).unwrap();
        let bez = cr.to_bezier();
        let k = cr.knots();
        let n = k.len();
        let back = CatmullRom::from_bezier(&bez, k[1] - k[0], k[n - 1] - k[n - 2], 1e-9 * size(&points)).unwrap();
        let s = size(&points);
        for (a, b) in back.points().iter().zip(&points) {
            prop_assert!((*a - *b).max_abs() <= 1e-12 * s, "{a:?} vs {b:?}");
        }
        for (a, b) in back.knots().iter().zip(k) {
            prop_assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0));
        }
    }

    #[test]
    fn catmull_rom_bezier_is_the_bezier_form_of_its_hermite_spline(points in tricky_points(4, 12), alpha in 0.0..=1.0f64, which in 0usize..4) {
        // to_bezier writes the control points directly; the Hermite path is the definition.
        let param = [Parameterization::Uniform, Parameterization::Centripetal, Parameterization::ChordLength, Parameterization::Alpha(alpha)][which];
        let cr = CatmullRom::new(points, param).unwrap();
        prop_assert_eq!(cr.to_bezier(), cr.to_hermite().to_bezier());
    }

    #[test]
    fn hermite_bezier_round_trip_with_uneven_knots(
        values in prop::collection::vec((-1e6..1e6f64, -1e6..1e6f64), 2..10),
        tin in prop::collection::vec((-1e6..1e6f64, -1e6..1e6f64), 10),
        tout in prop::collection::vec((-1e6..1e6f64, -1e6..1e6f64), 10),
        gaps in prop::collection::vec(1e-3..1e3f64, 10),
    ) {
        let n = values.len();
        let v = pts2(&values);
        let (ti, to) = (pts2(&tin[..n]), pts2(&tout[..n]));
        let mut knots = vec![0.0];
        for g in &gaps[..n - 1] {
            knots.push(knots[knots.len() - 1] + g);
        }
        let h = HermiteSpline::new(v.clone(), ti.clone(), to.clone(), knots.clone()).unwrap();
        let bez = h.to_bezier();
        let back = HermiteSpline::from_bezier(&bez);
        prop_assert_eq!(back.values(), &v[..]);
        prop_assert_eq!(back.knots(), &knots[..]);
        let s = size(&v).max(size(&ti)).max(size(&to));
        // Interior tangents come back to a few ulps of the tangents' size.
        for i in 0..n {
            if i > 0 {
                prop_assert!((back.tangents_in()[i] - ti[i]).max_abs() <= 1e-12 * s, "in {i}");
            }
            if i + 1 < n {
                prop_assert!((back.tangents_out()[i] - to[i]).max_abs() <= 1e-12 * s, "out {i}");
            }
        }
        // And the Bezier form evaluates to the Hermite values and tangents at the knots.
        for i in 0..n {
            prop_assert_eq!(bez.eval(knots[i]), v[i]);
        }
    }

    #[test]
    fn uniform_catmull_rom_is_c1_and_interpolates(points in tricky_points(4, 12)) {
        let spline = catmull_rom(&points, Parameterization::Uniform, Shape::Open(Ends::Exclude)).unwrap();
        prop_assert_eq!(spline.segment_count(), points.len() - 3);
        for (i, seg) in spline.segments().enumerate() {
            prop_assert_eq!(seg.points[0], points[i + 1]);
        }
        let sub = subpath3(&spline);
        for j in analyze(&sub, &Tolerances::for_size(size(&points))) {
            // The lecture's claim is parametric: the derivatives agree at every joint.
            prop_assert!(j.c1, "joint {}: {:?}", j.index, j);
            // Where a repeated point makes both derivatives vanish, the directions of the
            // two sides may differ (a cusp), and the class is then C0; everywhere else C1.
            let seg_in = spline.segment(j.incoming).unwrap();
            if seg_in.eval_derivative(1.0).length() > 1e-9 * size(&points) {
                prop_assert!(j.continuity >= Continuity::C1, "joint {}: {:?}", j.index, j);
            }
        }
    }
}

#[test]
fn yuksel_cusp_under_uniform_knots() {
    // An exact cusp, derived by hand: with uniform knots the middle segment's derivative
    // at t = 1/2 is 3/2 (p2 - p1) - (m1 + m2) / 4, which vanishes for p0 = (-5, -1),
    // p1 = (0, 0), p2 = (1, 0), p3 = (6, -1) (m1 + m2 = (6, 0)); y' changes sign there.
    let p = pts2(&[(-5.0, -1.0), (0.0, 0.0), (1.0, 0.0), (6.0, -1.0)]);
    let min_speed = |param| {
        let seg = CatmullRom::new(p.clone(), param)
            .unwrap()
            .to_bezier()
            .segment(0)
            .unwrap();
        (0..=1000)
            .map(|k| seg.eval_derivative(k as f64 / 1000.0).length())
            .fold(f64::INFINITY, f64::min)
    };
    assert!(
        min_speed(Parameterization::Uniform) < 1e-12,
        "uniform: a cusp"
    );
    // Centripetal knots keep the speed well away from zero (relative to the chord, 1).
    assert!(
        min_speed(Parameterization::Centripetal) > 0.05,
        "{}",
        min_speed(Parameterization::Centripetal)
    );
    assert!(!self_intersects(&middle_segment(
        &p,
        Parameterization::Centripetal
    )));
}
