//! Hostile input: any f64 bit pattern as a coordinate, weight or parameter, and empty or
//! short lists. Constructors must return errors, and every operation on what they accept
//! must return (possibly non-finite) values, never panic.

use batten::{
    Basis, Bezier, Conversion, CubicBez, CustomBasis, DVec2, DVec3, Lagrange, Matrix4,
    RationalBezier, Tension, Vector,
};
use proptest::prelude::*;

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>().prop_map(f64::from_bits),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(-0.0),
        Just(1e308),
        Just(f64::MIN_POSITIVE / 8.0),
        -2.0..2.0f64,
    ]
}

fn any_point() -> impl Strategy<Value = DVec2> {
    (any_f64(), any_f64()).prop_map(|(x, y)| DVec2::new(x, y))
}

fn exercise(c: &Bezier<DVec2>, t: f64, u: f64) {
    let _ = c.eval(t);
    let _ = c.de_casteljau_triangle(t);
    let _ = c.subdivide(t);
    let _ = c.subsegment(t, u);
    let _ = c.split_at(&[t, u]);
    let _ = Bezier::from_left(c.points(), t);
    let _ = Bezier::from_right(c.points(), t);
    let _ = c.derivative();
    let _ = c.eval_derivative(t);
    let _ = c.elevate();
    let _ = c.reduce();
    let m = c.to_monomial();
    let _ = Bezier::from_monomial(&m);
    let _ = c.bounds();
    let _ = c.reversed();
    let _ = c.to_basis(&Basis::CatmullRom);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn bezier_never_panics(points in prop::collection::vec(any_point(), 0..8), t in any_f64(), u in any_f64()) {
        match Bezier::new(points.clone()) {
            Ok(c) => {
                prop_assert!(points.iter().all(|p| p.is_finite_vec()) && !points.is_empty());
                exercise(&c, t, u);
            }
            Err(_) => prop_assert!(points.is_empty() || points.iter().any(|p| !p.is_finite_vec())),
        }
        // The same on finite points with hostile parameters only.
        let finite: Vec<DVec2> = points.iter().map(|p| DVec2::new(p.x.clamp(-1e300, 1e300), p.y.clamp(-1e300, 1e300))).filter(|p| p.is_finite_vec()).collect();
        if let Ok(c) = Bezier::new(finite) {
            exercise(&c, t, u);
        }
    }

    #[test]
    fn cubic_rational_and_bases_never_panic(p in prop::array::uniform4(any_point()), w in prop::array::uniform4(any_f64()), t in any_f64(), s in any_f64()) {
        let cubic = CubicBez { points: p };
        let _ = (cubic.eval(t), cubic.eval_derivative(t), cubic.subdivide(t), cubic.subsegment(t, s), cubic.bounds());
        let _ = CubicBez::checked(p);
        if let Ok(r) = RationalBezier::new(&p, &w) {
            let _ = (r.eval(t), r.eval_derivative(t), r.subdivide(t), r.elevate(), r.points());
        }
        if let Ok(tension) = Tension::new(s) {
            let b = Basis::Cardinal(tension);
            let _ = Conversion::new(&b, &Basis::Bezier).apply(&p);
            let _ = b.eval(&p, t);
        }
        let m = Matrix4([[w[0], w[1], w[2], w[3]], [t, s, 1.0, 0.0], [0.0, 1.0, w[3], w[2]], [1.0, 0.0, 0.0, s]]);
        if let Ok(custom) = CustomBasis::new(m) {
            let _ = Conversion::new(&Basis::Custom(custom), &Basis::Hermite).apply(&p);
        }
    }

    #[test]
    fn lagrange_never_panics(nodes in prop::collection::vec(any_f64(), 0..6), values in prop::collection::vec(any_f64(), 0..6), t in any_f64()) {
        let values: Vec<DVec3> = values.iter().map(|v| DVec3::splat(*v)).collect();
        if let Ok(l) = Lagrange::new(&nodes, &values) {
            let _ = (l.eval(t), l.basis(0, t), l.to_monomial(), l.to_bezier(), l.to_bezier_on(t, 1.0));
        }
    }
}

#[test]
fn empty_and_short_inputs_are_errors() {
    assert!(Bezier::<DVec2>::new(vec![]).is_err());
    assert!(Bezier::<DVec2>::from_monomial(&[]).is_err());
    assert!(Bezier::<DVec2>::from_left(&[], 0.5).is_err());
    assert!(Bezier::<DVec2>::from_right(&[], 0.5).is_err());
    let point = Bezier::new(vec![DVec2::new(1.0, 2.0)]).unwrap();
    assert!(point.reduce().is_err());
    assert_eq!(point.eval(0.7), DVec2::new(1.0, 2.0));
    assert_eq!(point.derivative().points(), &[DVec2::ZERO]);
    assert!(Bezier::from_left(point.points(), 0.0).is_err());
    assert!(Bezier::from_right(point.points(), 1.0).is_err());
    assert!(point.split_at(&[0.5, 0.5]).is_err());
    assert!(point.split_at(&[f64::NAN]).is_err());
    // Degree 4 has no cubic basis form.
    let quartic = Bezier::new(vec![DVec2::ZERO; 5]).unwrap();
    assert!(quartic.to_basis(&Basis::Bezier).is_err());
    assert!(CubicBez::try_from(&quartic).is_err());
    assert!(CubicBez::checked([DVec2::ZERO, DVec2::NAN, DVec2::ZERO, DVec2::ZERO]).is_err());
}
