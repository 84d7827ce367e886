//! The curve traits on a cubic in 2D, Bezier curves in 3D, a NURBS and an arc: arc length
//! and nearest point through one generic function, checked against kurbo on the 2D cases
//! and against closed forms (circles) and planar copies (3D) elsewhere.

mod common;

use batten::curve::{
    ParamCurve, ParamCurveArclen, ParamCurveBounds, ParamCurveDeriv, ParamCurveFlatten,
    ParamCurveNearest,
};
use batten::path::{Arc, Segment};
use batten::{BSpline, Bezier, CubicBez, DVec2, DVec3, Vector};
use common::Rng;
use kurbo::{ParamCurveArclen as _, ParamCurveNearest as _, Shape as _};
use std::f64::consts::{FRAC_1_SQRT_2, PI, TAU};

const ACC: f64 = 1e-12;
const AGREE: f64 = 1e-9;

/// Arc length and nearest distances to `queries`, for any curve with the traits: the
/// function under test, written once for every type.
fn measured<C: ParamCurveArclen + ParamCurveNearest>(
    c: &C,
    queries: &[C::Point],
) -> (f64, Vec<f64>) {
    let len = c.arclen(ACC);
    let near = queries
        .iter()
        .map(|q| {
            let n = c.nearest(*q, ACC);
            // The parameter found is where the distance is.
            assert!((c.eval(n.t).distance(*q) - n.distance).abs() <= 1e-12 * (1.0 + n.distance));
            assert!((0.0..=1.0).contains(&n.t), "t = {}", n.t);
            n.distance
        })
        .collect();
    (len, near)
}

/// A point in `[0, scale)^2`.
fn point(rng: &mut Rng, scale: f64) -> DVec2 {
    DVec2::new(rng.range(0.0, scale), rng.range(0.0, scale))
}

fn kp(p: DVec2) -> kurbo::Point {
    kurbo::Point::new(p.x, p.y)
}

fn queries(rng: &mut Rng, n: usize) -> Vec<DVec2> {
    (0..n)
        .map(|_| point(rng, 14.0) - DVec2::splat(2.0))
        .collect()
}

#[test]
fn cubic_in_2d_agrees_with_kurbo() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for case in 0..200 {
        let c = CubicBez::new(
            point(&mut rng, 10.0),
            point(&mut rng, 10.0),
            point(&mut rng, 10.0),
            point(&mut rng, 10.0),
        );
        let k = kurbo::CubicBez::new(
            kp(c.points[0]),
            kp(c.points[1]),
            kp(c.points[2]),
            kp(c.points[3]),
        );
        let qs = queries(&mut rng, 8);
        let (len, near) = measured(&c, &qs);
        let klen = k.arclen(ACC);
        assert!(
            (len - klen).abs() <= AGREE,
            "case {case}: length {len} against kurbo {klen}"
        );
        for (q, d) in qs.iter().zip(&near) {
            let kd = k.nearest(kp(*q), ACC).distance_sq.sqrt();
            assert!(
                (d - kd).abs() <= AGREE,
                "case {case}, {q}: distance {d} against kurbo {kd}"
            );
        }
        // The inverse of the arc length, against kurbo's.
        let half = c.inv_arclen(len / 2.0, ACC);
        assert!((c.arclen_between(0.0, half, ACC) - len / 2.0).abs() <= 1e-9);
        assert!(
            (half - k.inv_arclen(klen / 2.0, ACC)).abs() <= 1e-6,
            "case {case}"
        );
    }
}

/// Maps the plane z = 0 onto a tilted plane through (1, 2, 3): a rigid motion, so lengths
/// and distances stay.
fn tilt(p: DVec3) -> DVec3 {
    let rot = glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 0.7);
    rot * p + DVec3::new(1.0, 2.0, 3.0)
}

#[test]
fn bezier_in_3d_agrees_with_kurbo_on_its_plane() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for case in 0..100 {
        let pts: Vec<DVec2> = (0..4).map(|_| point(&mut rng, 10.0)).collect();
        // The cubic raised to degree 5 (exactly the same curve), placed in 3D.
        let b3 = Bezier::new(pts.iter().map(|p| tilt(p.extend(0.0))).collect()).unwrap();
        let b = b3.elevate().elevate();
        assert_eq!(b.degree(), 5);
        let k = kurbo::CubicBez::new(kp(pts[0]), kp(pts[1]), kp(pts[2]), kp(pts[3]));
        let qs2 = queries(&mut rng, 6);
        let qs: Vec<DVec3> = qs2.iter().map(|q| tilt(q.extend(0.0))).collect();
        let (len, near) = measured(&b, &qs);
        assert!((len - k.arclen(ACC)).abs() <= AGREE, "case {case}: {len}");
        for (q, d) in qs2.iter().zip(&near) {
            let kd = k.nearest(kp(*q), ACC).distance_sq.sqrt();
            assert!(
                (d - kd).abs() <= AGREE,
                "case {case}: {d} against kurbo {kd}"
            );
        }
        // A query off the plane: the distance is the in-plane one and the height
        // combined (Pythagoras), the foot the same.
        let q2 = qs2[0];
        let h = 2.5;
        let normal = tilt(DVec3::Z) - tilt(DVec3::ZERO);
        let off = tilt(q2.extend(0.0)) + normal * h;
        let kd = k.nearest(kp(q2), ACC).distance_sq.sqrt();
        let d = b.nearest(off, ACC).distance;
        assert!((d - (kd * kd + h * h).sqrt()).abs() <= AGREE, "case {case}");
    }
}

/// A circle of radius `r` about `c` as a closed NURBS of degree 2: nine control points,
/// weights 1 and 1/sqrt(2), knots at quarter turns (the standard construction, Piegl and
/// Tiller, The NURBS Book, example 7.2).
fn nurbs_circle(c: DVec2, r: f64) -> BSpline<DVec2> {
    let corners = [
        (1.0, 0.0),
        (1.0, 1.0),
        (0.0, 1.0),
        (-1.0, 1.0),
        (-1.0, 0.0),
        (-1.0, -1.0),
        (0.0, -1.0),
        (1.0, -1.0),
        (1.0, 0.0),
    ];
    let points = corners
        .iter()
        .map(|&(x, y)| c + DVec2::new(x, y) * r)
        .collect();
    let weights = (0..9)
        .map(|i| if i % 2 == 1 { FRAC_1_SQRT_2 } else { 1.0 })
        .collect();
    let knots = vec![0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0, 4.0, 4.0, 4.0];
    BSpline::new(2, knots, points, Some(weights)).unwrap()
}

#[test]
fn nurbs_circle_and_ellipse_agree_with_kurbo() {
    let (c, r) = (DVec2::new(3.0, -1.0), 2.5);
    let circle = nurbs_circle(c, r);
    let mut rng = Rng(7);
    let qs = queries(&mut rng, 40);
    let (len, near) = measured(&circle, &qs);
    let kc = kurbo::Circle::new(kp(c), r);
    assert!((len - kc.perimeter(ACC)).abs() <= AGREE, "{len}");
    assert!((len - TAU * r).abs() <= AGREE);
    for (q, d) in qs.iter().zip(&near) {
        // The nearest point of a circle is along the ray from its centre.
        let exact = ((*q - c).length() - r).abs();
        assert!((d - exact).abs() <= AGREE, "{q}: {d} against {exact}");
    }
    // An ellipse: the circle scaled (NURBS are affine invariant), against kurbo's
    // ellipse perimeter.
    let (a, b) = (4.0, 1.5);
    let ellipse = nurbs_circle(DVec2::ZERO, 1.0).map_points(|p| DVec2::new(p.x * a, p.y * b));
    let ke = kurbo::Ellipse::new((0.0, 0.0), (a, b), 0.0);
    let len = ellipse.arclen(ACC);
    assert!(
        (len - ke.perimeter(ACC)).abs() <= AGREE,
        "{len} against {}",
        ke.perimeter(ACC)
    );
    // Half of it by parameter is half of it by length (the ellipse is symmetric).
    assert!((ellipse.arclen_between(0.0, 0.5, ACC) - len / 2.0).abs() <= AGREE);
}

#[test]
fn arcs_agree_with_kurbo_and_the_circle() {
    // A full ellipse turned by 0.3 rad, against kurbo's perimeter.
    let (a, b, rot) = (5.0, 2.0, 0.3);
    let full = Arc::in_xy([1.0, 2.0], [a, b], rot, 0.4, TAU).unwrap();
    let ke = kurbo::Ellipse::new((1.0, 2.0), (a, b), rot);
    let (len, _) = measured(&full, &[]);
    assert!((len - ke.perimeter(ACC)).abs() <= AGREE, "{len}");
    // The quadrature (not the circle's closed form) on a thin ellipse, a quarter at a
    // time: the quarters from an axis end are equal by symmetry.
    let quarter = Arc::in_xy([0.0, 0.0], [a, b], 0.0, 0.0, PI / 2.0).unwrap();
    assert!(
        (4.0 * quarter.arclen(ACC) - kurbo::Ellipse::new((0.0, 0.0), (a, b), 0.0).perimeter(ACC))
            .abs()
            <= 4.0 * AGREE
    );

    // Circular arcs: length r * sweep, nearest along the ray or at an end.
    let mut rng = Rng(11);
    for case in 0..50 {
        let r = 0.5 + 5.0 * rng.unit();
        let start = TAU * rng.unit();
        let sweep = (rng.unit() * 2.0 - 1.0) * 1.9 * PI;
        let c = DVec2::new(rng.unit(), rng.unit()) * 4.0;
        let arc = Arc::in_xy([c.x, c.y], [r, r], 0.0, start, sweep).unwrap();
        let qs: Vec<DVec3> = queries(&mut rng, 10)
            .iter()
            .map(|q| q.extend(0.0))
            .collect();
        let (len, near) = measured(&arc, &qs);
        assert!((len - r * sweep.abs()).abs() <= AGREE, "case {case}");
        let ka = kurbo::Arc::new(kp(c), (r, r), start, sweep, 0.0);
        // kurbo's arc perimeter goes through cubics at 0.1; within that, the same.
        assert!((len - ka.perimeter(ACC)).abs() <= 1e-2, "case {case}");
        for (q, d) in qs.iter().zip(&near) {
            let v = q.truncate() - c;
            let theta = v.y.atan2(v.x);
            // Inside the sweep: along the ray; else the nearer end.
            let along = ((theta - start) / sweep.signum()).rem_euclid(TAU) <= sweep.abs();
            let exact = if along && v.length() > 0.0 {
                (v.length() - r).abs()
            } else {
                arc.start().distance(*q).min(arc.end().distance(*q))
            };
            assert!(
                (d - exact).abs() <= AGREE,
                "case {case} {q}: {d} against {exact}"
            );
        }
    }
}

#[test]
fn subsegments_and_subdivision_are_the_same_curve() {
    fn check<C: ParamCurve + Clone>(c: &C, what: &str)
    where
        C::Point: Vector,
    {
        let (l, r) = c.subdivide(0.3);
        let s = c.subsegment(0.2, 0.7);
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            let e = |a: C::Point, b: C::Point| a.distance(b);
            assert!(e(l.eval(u), c.eval(0.3 * u)) < 1e-12, "{what} left at {u}");
            assert!(
                e(r.eval(u), c.eval(0.3 + 0.7 * u)) < 1e-12,
                "{what} right at {u}"
            );
            assert!(
                e(s.eval(u), c.eval(0.2 + 0.5 * u)) < 1e-12,
                "{what} sub at {u}"
            );
        }
        // Reversed by a decreasing range.
        let back = c.subsegment(1.0, 0.0);
        assert!(
            back.eval(0.25).distance(c.eval(0.75)) < 1e-12,
            "{what} reversed"
        );
    }
    let cubic = CubicBez::new(
        DVec2::ZERO,
        DVec2::new(1.0, 2.0),
        DVec2::new(3.0, -1.0),
        DVec2::X * 4.0,
    );
    check(&cubic, "cubic");
    check(&Bezier::from(cubic), "bezier");
    check(&nurbs_circle(DVec2::ZERO, 1.0), "nurbs");
    let arc = Arc::in_xy([0.0, 0.0], [2.0, 1.0], 0.2, 0.1, 4.0).unwrap();
    check(&arc, "arc");
    let rational = arc.to_rational().remove(0);
    check(&rational, "rational");
    check(&Segment::Arc(arc), "segment");
}

#[test]
fn derivatives_bounds_and_flattening_through_the_traits() {
    // Derivatives against central differences, generic; off the knots, where a NURBS
    // curve's second derivative jumps.
    fn deriv<C: ParamCurveDeriv>(c: &C, what: &str) {
        let h = 1e-5;
        for k in 0..10 {
            let t = (k as f64 + 0.37) / 10.0;
            let d1 = (c.eval(t + h) - c.eval(t - h)) / (2.0 * h);
            let d2 = (c.eval(t + h) - c.eval(t) * 2.0 + c.eval(t - h)) / (h * h);
            let scale = 1.0 + c.eval_derivative(t).length();
            assert!(
                (d1 - c.eval_derivative(t)).length() < 1e-6 * scale,
                "{what} d1 at {t}"
            );
            assert!(
                (d2 - c.eval_second_derivative(t)).length()
                    < 1e-3 * (1.0 + c.eval_second_derivative(t).length()),
                "{what} d2 at {t}"
            );
        }
    }
    // Flattening within the tolerance (every vertex on the curve's side, every chord
    // midpoint near it) and bounds containing samples, generic.
    fn flat_and_bounded<C: ParamCurveFlatten + ParamCurveBounds + ParamCurveNearest>(
        c: &C,
        what: &str,
    ) {
        let tol = 1e-3;
        let mut out = vec![c.start()];
        c.flatten(tol, &mut out);
        assert!(out.len() > 2, "{what}");
        for w in out.windows(2) {
            let mid = w[0].lerp_to(w[1], 0.5);
            assert!(c.nearest(mid, 0.0).distance <= tol * (1.0 + 1e-9), "{what}");
        }
        let (lo, hi) = c.bounds();
        for k in 0..=100 {
            let p = c.eval(k as f64 / 100.0);
            for i in 0..C::Point::DIM {
                assert!(
                    p.coord(i) >= lo.coord(i) - 1e-12 && p.coord(i) <= hi.coord(i) + 1e-12,
                    "{what}"
                );
            }
        }
    }
    let cubic = CubicBez::new(
        DVec2::ZERO,
        DVec2::new(1.0, 2.0),
        DVec2::new(3.0, -1.0),
        DVec2::X * 4.0,
    );
    let circle = nurbs_circle(DVec2::new(1.0, 1.0), 2.0);
    let arc = Arc::in_xy([0.0, 0.0], [2.0, 1.0], 0.2, 0.1, 4.0).unwrap();
    let b3 = Bezier::new(vec![
        DVec3::ZERO,
        DVec3::new(1.0, 2.0, 3.0),
        DVec3::new(2.0, -1.0, 0.5),
        DVec3::X,
    ])
    .unwrap();
    deriv(&cubic, "cubic");
    deriv(&circle, "nurbs");
    deriv(&arc, "arc");
    deriv(&b3, "bezier");
    flat_and_bounded(&cubic, "cubic");
    flat_and_bounded(&circle, "nurbs");
    flat_and_bounded(&arc, "arc");
    flat_and_bounded(&b3, "bezier");
    flat_and_bounded(&arc.to_rational().remove(0), "rational");
    flat_and_bounded(&Segment::Arc(arc), "segment");
}
