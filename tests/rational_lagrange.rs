//! Rational Bezier curves and Lagrange interpolation.

use batten::{Bezier, DVec2, DVec3, Error, Lagrange, RationalBezier, Vector};
use proptest::prelude::*;
use std::f64::consts::FRAC_1_SQRT_2;

fn quarter_circle() -> RationalBezier<DVec2> {
    // The quarter unit circle as a rational quadratic: weights 1, cos(45 deg), 1.
    RationalBezier::new(
        &[DVec2::X, DVec2::new(1.0, 1.0), DVec2::Y],
        &[1.0, FRAC_1_SQRT_2, 1.0],
    )
    .unwrap()
}

#[test]
fn a_rational_quadratic_is_an_exact_circle() {
    let c = quarter_circle();
    for k in 0..=64 {
        let t = k as f64 / 64.0;
        let p = c.eval(t);
        assert!(
            (p.length() - 1.0).abs() <= 2.0 * f64::EPSILON,
            "t={t}: |p| = {}",
            p.length()
        );
        // The tangent is perpendicular to the radius.
        let d = c.eval_derivative(t);
        assert!(d.dot(p).abs() <= 1e-15 * d.length(), "t={t}");
    }
    assert_eq!(c.eval(0.0), DVec2::X);
    assert_eq!(c.eval(1.0), DVec2::Y);
    // Its halves stay on the circle and have positive weights.
    let (l, r) = c.subdivide(0.5);
    assert!(l.weights().iter().chain(&r.weights()).all(|w| *w > 0.0));
    for k in 0..=16 {
        let t = k as f64 / 16.0;
        assert!((l.eval(t).length() - 1.0).abs() <= 4.0 * f64::EPSILON);
        assert!((r.eval(t) - c.eval(0.5 + 0.5 * t)).length() <= 4.0 * f64::EPSILON);
    }
    let e = c.elevate();
    assert_eq!(e.degree(), 3);
    assert!((e.eval(0.3) - c.eval(0.3)).length() <= 4.0 * f64::EPSILON);
    assert!(!c.is_polynomial());
}

#[test]
fn rational_derivative_matches_a_central_difference() {
    let c = RationalBezier::new(
        &[
            DVec3::ZERO,
            DVec3::new(1.0, 2.0, 0.5),
            DVec3::new(3.0, -1.0, 2.0),
            DVec3::new(4.0, 0.0, 0.0),
        ],
        &[1.0, 3.0, 0.5, 2.0],
    )
    .unwrap();
    let h = 1e-6;
    for k in 1..10 {
        let t = k as f64 / 10.0;
        let fd = (c.eval(t + h) - c.eval(t - h)) / (2.0 * h);
        assert!((c.eval_derivative(t) - fd).length() <= 1e-7, "t={t}");
    }
}

#[test]
fn equal_weights_give_the_polynomial_curve() {
    let pts = [
        DVec2::new(0.0, 0.0),
        DVec2::new(1.0, 3.0),
        DVec2::new(4.0, -2.0),
        DVec2::new(5.0, 1.0),
    ];
    let r = RationalBezier::new(&pts, &[2.5; 4]).unwrap();
    let b = Bezier::from_slice(&pts).unwrap();
    assert!(r.is_polynomial());
    for k in 0..=10 {
        let t = k as f64 / 10.0;
        assert!((r.eval(t) - b.eval(t)).length() <= 1e-14);
        assert!((r.eval_derivative(t) - b.eval_derivative(t)).length() <= 1e-13);
    }
    let back = r.points();
    for (a, b) in back.iter().zip(&pts) {
        assert!((*a - *b).length() <= 1e-15);
    }
}

#[test]
fn rational_constructor_rejects_bad_input() {
    let p = [DVec2::ZERO, DVec2::X];
    assert!(matches!(
        RationalBezier::new(&p, &[1.0]),
        Err(Error::LengthMismatch { .. })
    ));
    assert_eq!(
        RationalBezier::new(&p, &[1.0, 0.0]),
        Err(Error::NonPositiveWeight {
            index: 1,
            weight: 0.0
        })
    );
    assert!(matches!(
        RationalBezier::new(&p, &[-1.0, 1.0]),
        Err(Error::NonPositiveWeight { index: 0, .. })
    ));
    assert!(matches!(
        RationalBezier::new(&p, &[f64::NAN, 1.0]),
        Err(Error::NonFinite { index: 0, .. })
    ));
    assert!(matches!(
        RationalBezier::<DVec2>::new(&[], &[]),
        Err(Error::TooFewPoints { found: 0, .. })
    ));
    assert!(matches!(
        RationalBezier::new(&[DVec2::new(f64::INFINITY, 0.0)], &[1.0]),
        Err(Error::NonFinite { index: 0, .. })
    ));
}

#[test]
fn lagrange_reproduces_the_lectures_linear_and_quadratic_bases() {
    let l = Lagrange::new(&[0.0, 1.0, 3.0], &[DVec2::ZERO, DVec2::X, DVec2::Y]).unwrap();
    for i in 0..3 {
        for j in 0..3 {
            assert_eq!(l.basis(i, l.nodes()[j]), if i == j { 1.0 } else { 0.0 });
        }
    }
    // L_0^2(t) = (t - t1)(t - t2) / ((t0 - t1)(t0 - t2)) at t = 2: (1)(-1)/((-1)(-3)) = -1/3.
    assert!((l.basis(0, 2.0) + 1.0 / 3.0).abs() <= 1e-16);
    assert_eq!(l.basis(7, 2.0), 0.0);
    let lin = Lagrange::new(&[2.0, 4.0], &[DVec2::new(1.0, 1.0), DVec2::new(3.0, 5.0)]).unwrap();
    assert_eq!(lin.eval(3.0), DVec2::new(2.0, 3.0));
}

#[test]
fn lagrange_rejects_bad_nodes() {
    let v = [DVec2::ZERO, DVec2::X, DVec2::Y];
    assert_eq!(
        Lagrange::new(&[0.0, 1.0, 0.0], &v),
        Err(Error::DuplicateNode {
            first: 0,
            second: 2,
            t: 0.0
        })
    );
    assert!(matches!(
        Lagrange::new(&[0.0, 1.0], &v),
        Err(Error::LengthMismatch { .. })
    ));
    assert!(matches!(
        Lagrange::new(&[0.0, f64::NAN, 2.0], &v),
        Err(Error::BadParameter { .. })
    ));
    assert!(matches!(
        Lagrange::<DVec2>::new(&[], &[]),
        Err(Error::TooFewPoints { .. })
    ));
    let one = Lagrange::new(&[5.0], &[DVec2::new(1.0, 2.0)]).unwrap();
    assert_eq!(one.eval(-3.0), DVec2::new(1.0, 2.0));
    assert_eq!(one.to_bezier().unwrap().points(), &[DVec2::new(1.0, 2.0)]);
    assert!(one.to_bezier_on(1.0, 1.0).is_err());
}

#[test]
fn high_degree_interpolation_overshoots_as_the_lecture_warns() {
    // Runge's example: 1 / (1 + 25 x^2) on 11 equispaced nodes in [-1, 1] (degree 10) swings
    // to about 1.9 near the ends, where the function itself stays below 0.04.
    let nodes: Vec<f64> = (0..=10).map(|i| -1.0 + 0.2 * i as f64).collect();
    let values: Vec<DVec2> = nodes
        .iter()
        .map(|x| DVec2::new(*x, 1.0 / (1.0 + 25.0 * x * x)))
        .collect();
    let l = Lagrange::new(&nodes, &values).unwrap();
    let peak = (0..=1000)
        .map(|k| l.eval(-1.0 + 0.002 * k as f64).y)
        .fold(f64::MIN, f64::max);
    assert!(peak > 1.5, "peak {peak}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn lagrange_interpolates_and_converts(
        raw in prop::collection::btree_set(-1000i32..1000, 1..9),
        seed in prop::collection::vec((-1e6..=1e6f64, -1e6..=1e6f64), 9),
    ) {
        let nodes: Vec<f64> = raw.iter().map(|k| *k as f64 / 100.0).collect();
        let values: Vec<DVec2> = seed[..nodes.len()].iter().map(|(x, y)| DVec2::new(*x, *y)).collect();
        let l = Lagrange::new(&nodes, &values).unwrap();
        for (t, p) in nodes.iter().zip(&values) {
            prop_assert_eq!(l.eval(*t), *p);
        }
        // The Bezier form over the node range and the barycentric form agree; both reproduce
        // the data. Tolerance: relative to the data, times the growth of the Lagrange basis
        // (Lebesgue constant) that evaluation between close nodes can reach.
        let b = l.to_bezier().unwrap();
        let s = values.iter().map(|v| v.max_abs()).fold(1.0, f64::max);
        let (lo, hi) = (nodes[0], nodes[nodes.len() - 1]);
        let lebesgue: f64 = (0..=50).map(|k| {
            let t = lo + (hi - lo) * k as f64 / 50.0;
            (0..nodes.len()).map(|i| l.basis(i, t).abs()).sum::<f64>()
        }).fold(1.0, f64::max);
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            let t = lo + (hi - lo) * u;
            let e = (b.eval(u) - l.eval(t)).max_abs();
            prop_assert!(e <= 1e-9 * s * lebesgue, "u={u}: {e:e}");
        }
        let a = l.to_monomial();
        let horner = |t: f64| a.iter().rev().fold(DVec2::ZERO, |acc, c| acc * t + *c);
        for (t, p) in nodes.iter().zip(&values) {
            prop_assert!((horner(*t) - *p).max_abs() <= 1e-8 * s * lebesgue);
        }
    }
}

#[test]
fn clustered_nodes_evaluate_stably() {
    // Found by the property test: eight nodes, four of them within 0.8 of each other and
    // one far out. The second barycentric form lost 2.5e4 (of values near 1.3e13) at
    // u = 0.1; the first form and the Bezier form agree with the product formula.
    let nodes: Vec<f64> = [-644, -22, 341, 451, 465, 489, 490, 557]
        .iter()
        .map(|k| *k as f64 / 100.0)
        .collect();
    let values: Vec<DVec2> = (0..8)
        .map(|i| DVec2::new(1e6 * (i as f64 * 0.7).sin(), -1e6 * (i as f64 * 1.3).cos()))
        .collect();
    let l = Lagrange::new(&nodes, &values).unwrap();
    let b = l.to_bezier().unwrap();
    // Interior parameters: at the ends t(u) rounds off the node, where the slope is huge.
    for k in 1..20 {
        let u = k as f64 / 20.0;
        let t = nodes[0] + (nodes[7] - nodes[0]) * u;
        let reference = (0..8).fold(DVec2::ZERO, |acc, i| acc + values[i] * l.basis(i, t));
        let scale = (0..8).map(|i| l.basis(i, t).abs()).sum::<f64>() * 1e6;
        assert!(
            (l.eval(t) - reference).max_abs() <= 1e-13 * scale,
            "barycentric at u={u}"
        );
        assert!(
            (b.eval(u) - reference).max_abs() <= 1e-13 * scale,
            "Bezier at u={u}"
        );
    }
}
