//! Property tests of the Bezier kernels: subdivision, subsegments, elevation and
//! reduction, extrapolation, backwards subdivision, hodograph, bounds, and the cubic type
//! against the any-degree type. Coordinates up to 1e6, 256 cases each.

use batten::{Bezier, CubicBez, DVec2, DVec3, Vector};
use proptest::prelude::*;

const COORD: f64 = 1e6;

fn coord() -> impl Strategy<Value = f64> {
    -COORD..=COORD
}

fn point3() -> impl Strategy<Value = DVec3> {
    (coord(), coord(), coord()).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn point2() -> impl Strategy<Value = DVec2> {
    (coord(), coord()).prop_map(|(x, y)| DVec2::new(x, y))
}

fn curve3(max_degree: usize) -> impl Strategy<Value = Bezier<DVec3>> {
    prop::collection::vec(point3(), 2..=max_degree + 1).prop_map(|p| Bezier::new(p).unwrap())
}

fn curve2(max_degree: usize) -> impl Strategy<Value = Bezier<DVec2>> {
    prop::collection::vec(point2(), 2..=max_degree + 1).prop_map(|p| Bezier::new(p).unwrap())
}

fn size<V: Vector>(c: &Bezier<V>) -> f64 {
    c.points()
        .iter()
        .map(|p| p.max_abs())
        .fold(f64::MIN_POSITIVE, f64::max)
}

/// The 33 parameters 0, 1/32, ..., 1.
fn params() -> impl Iterator<Item = f64> {
    (0..=32).map(|k| k as f64 / 32.0)
}

/// Horner evaluation of monomial coefficients (lowest power first).
fn horner<V: Vector>(a: &[V], t: f64) -> V {
    a.iter().rev().fold(V::ZERO, |acc, c| acc * t + *c)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn subdivision_reproduces_the_curve(c in curve3(10), t in 0.0..=1.0f64) {
        let (left, right) = c.subdivide(t);
        let s = size(&c);
        prop_assert_eq!(left.degree(), c.degree());
        prop_assert_eq!(left.end(), right.start());
        prop_assert_eq!(left.start(), c.start());
        prop_assert_eq!(right.end(), c.end());
        for u in params() {
            let e1 = (left.eval(u) - c.eval(t * u)).max_abs() / s;
            let e2 = (right.eval(u) - c.eval(t + (1.0 - t) * u)).max_abs() / s;
            prop_assert!(e1 <= 1e-12 && e2 <= 1e-12, "t={t} u={u}: {e1:e} {e2:e}");
        }
    }

    #[test]
    fn subdivision_works_in_2d_too(c in curve2(10), t in 0.0..=1.0f64) {
        let (left, right) = c.subdivide(t);
        let s = size(&c);
        for u in params() {
            prop_assert!((left.eval(u) - c.eval(t * u)).max_abs() <= 1e-12 * s);
            prop_assert!((right.eval(u) - c.eval(t + (1.0 - t) * u)).max_abs() <= 1e-12 * s);
        }
    }

    #[test]
    fn the_triangle_edges_are_the_two_halves(c in curve2(8), t in 0.0..=1.0f64) {
        let tri = c.de_casteljau_triangle(t);
        let (left, right) = c.subdivide(t);
        prop_assert_eq!(tri.len(), c.degree() + 1);
        prop_assert_eq!(tri[c.degree()][0], c.eval(t));
        let left_edge: Vec<DVec2> = tri.iter().map(|row| row[0]).collect();
        let right_edge: Vec<DVec2> = tri.iter().rev().map(|row| row[row.len() - 1]).collect();
        prop_assert_eq!(left_edge.as_slice(), left.points());
        prop_assert_eq!(right_edge.as_slice(), right.points());
    }

    #[test]
    fn subsegments_reparameterize(c in curve3(8), t0 in -0.5..=1.5f64, t1 in -0.5..=1.5f64) {
        let q = c.subsegment(t0, t1);
        let s = size(&c);
        for u in params() {
            let e = (q.eval(u) - c.eval(t0 + (t1 - t0) * u)).max_abs() / s;
            prop_assert!(e <= 1e-11, "[{t0}, {t1}] at {u}: {e:e}");
        }
    }

    #[test]
    fn splits_cover_the_curve(c in curve2(6), mut ts in prop::collection::vec(0.001..0.999f64, 0..6)) {
        ts.sort_by(f64::total_cmp);
        ts.dedup();
        let pieces = c.split_at(&ts).unwrap();
        prop_assert_eq!(pieces.len(), ts.len() + 1);
        let mut bounds = vec![0.0];
        bounds.extend(&ts);
        bounds.push(1.0);
        let s = size(&c);
        for (piece, w) in pieces.iter().zip(bounds.windows(2)) {
            for u in [0.0, 0.3, 0.5, 1.0] {
                let t = w[0] + (w[1] - w[0]) * u;
                prop_assert!((piece.eval(u) - c.eval(t)).max_abs() <= 1e-11 * s);
            }
        }
    }

    #[test]
    fn elevation_leaves_the_curve_unchanged(c in curve3(10), times in 1usize..4) {
        let e = c.elevate_to(c.degree() + times);
        prop_assert_eq!(e.degree(), c.degree() + times);
        let s = size(&c);
        for t in params() {
            prop_assert!((e.eval(t) - c.eval(t)).max_abs() <= 1e-12 * s);
        }
    }

    #[test]
    fn reduction_undoes_elevation(c in curve3(9)) {
        let (r, err) = c.elevate().reduce().unwrap();
        let s = size(&c);
        prop_assert_eq!(r.degree(), c.degree());
        prop_assert!(err <= 1e-11 * s, "error {err:e}");
        for (a, b) in r.points().iter().zip(c.points()) {
            prop_assert!((*a - *b).max_abs() <= 1e-11 * s);
        }
    }

    #[test]
    fn reduction_error_bounds_the_distance(c in curve2(8)) {
        let (r, err) = c.reduce().unwrap();
        for t in params() {
            let d = r.eval(t).distance(c.eval(t));
            prop_assert!(d <= err * (1.0 + 1e-12) + 1e-9, "t={t}: {d} > {err}");
        }
    }

    #[test]
    fn extrapolation_agrees_with_the_monomial_form(c in curve3(6), t in -2.0..=3.0f64) {
        let a = c.to_monomial();
        let s = size(&c) * t.abs().max(1.0).powi(c.degree() as i32) * 2f64.powi(c.degree() as i32);
        let e = (c.eval(t) - horner(&a, t)).max_abs() / s;
        prop_assert!(e <= 1e-12, "t={t}: {e:e}");
    }

    #[test]
    fn extrapolated_subdivision_extends_the_curve(c in curve2(5), t in 1.0..=2.0f64) {
        // The left part of a split beyond 1 is the curve over [0, t].
        let (left, _) = c.subdivide(t);
        let s = size(&c) * t.powi(c.degree() as i32) * 2f64.powi(c.degree() as i32);
        for u in params() {
            prop_assert!((left.eval(u) - c.eval(t * u)).max_abs() <= 1e-12 * s);
        }
    }

    #[test]
    fn backwards_subdivision_recovers_the_control_points(c in curve3(7), t in 0.25..=0.75f64) {
        // Rebuilding amplifies rounding by up to max(1/t, 1/(1-t))^n = 4^n here; the bound
        // is 1e-15 times that factor (at most 1.7e-11 for degree 7).
        let (left, right) = c.subdivide(t);
        let amp = (1.0 / t).max(1.0 / (1.0 - t)).powi(c.degree() as i32);
        let s = size(&c);
        let from_left = Bezier::from_left(left.points(), t).unwrap();
        let from_right = Bezier::from_right(right.points(), t).unwrap();
        for ((a, b), orig) in from_left.points().iter().zip(from_right.points()).zip(c.points()) {
            prop_assert!((*a - *orig).max_abs() <= 1e-15 * amp * s * 8.0, "left");
            prop_assert!((*b - *orig).max_abs() <= 1e-15 * amp * s * 8.0, "right");
        }
    }

    #[test]
    fn the_hodograph_is_the_derivative(c in curve3(8), t in 0.0..=1.0f64) {
        // Against the derivative of the monomial form.
        let a = c.to_monomial();
        let da: Vec<DVec3> = a.iter().enumerate().skip(1).map(|(j, v)| *v * j as f64).collect();
        let want = if da.is_empty() { DVec3::ZERO } else { horner(&da, t) };
        let s = size(&c) * (c.degree() as f64) * 2f64.powi(c.degree() as i32);
        prop_assert!((c.eval_derivative(t) - want).max_abs() <= 1e-12 * s);
    }

    #[test]
    fn monomial_round_trip_is_accurate_at_low_degree(c in curve3(10)) {
        // The inherent limit grows like 3^n * eps (see tests/high_precision.rs); to degree
        // 10 that is below 1e-10.
        let back = Bezier::from_monomial(&c.to_monomial()).unwrap();
        let s = size(&c);
        for (a, b) in back.points().iter().zip(c.points()) {
            prop_assert!((*a - *b).max_abs() <= 1e-10 * s);
        }
    }

    #[test]
    fn bounds_contain_the_curve_and_are_tight_to_cubics(c in curve2(6)) {
        let (lo, hi) = c.bounds();
        let mut slo = c.start();
        let mut shi = c.start();
        let s = size(&c);
        for k in 0..=2000 {
            let p = c.eval(k as f64 / 2000.0);
            prop_assert!(p.x >= lo.x - 1e-9 * s && p.y >= lo.y - 1e-9 * s);
            prop_assert!(p.x <= hi.x + 1e-9 * s && p.y <= hi.y + 1e-9 * s);
            slo = slo.min(p);
            shi = shi.max(p);
        }
        if c.degree() <= 3 {
            // Dense sampling gets within (1/2000)^2 of the true extremes, relative to size.
            prop_assert!((slo - lo).max_abs() <= 1e-5 * s, "{slo:?} vs {lo:?}");
            prop_assert!((shi - hi).max_abs() <= 1e-5 * s, "{shi:?} vs {hi:?}");
        }
    }

    #[test]
    fn cubic_type_agrees_with_any_degree(p in prop::array::uniform4(point3()), t in 0.0..=1.0f64, t0 in 0.0..=1.0f64, t1 in 0.0..=1.0f64) {
        let cubic = CubicBez { points: p };
        let any = Bezier::from(cubic);
        let s = size(&any);
        prop_assert!((cubic.eval(t) - any.eval(t)).max_abs() <= 1e-15 * s * 4.0);
        prop_assert!((cubic.eval_derivative(t) - any.eval_derivative(t)).max_abs() <= 1e-14 * s);
        let (l, r) = cubic.subdivide(t);
        let (al, ar) = any.subdivide(t);
        prop_assert_eq!(&l.points[..], al.points());
        prop_assert_eq!(&r.points[..], ar.points());
        // Bisection by midpoints: the halves of subdivide(0.5) up to rounding, meeting
        // exactly, with the ends kept.
        let (bl, br) = cubic.bisect();
        let (hl, hr) = cubic.subdivide(0.5);
        for (x, y) in bl.points.iter().chain(&br.points).zip(hl.points.iter().chain(&hr.points)) {
            prop_assert!((*x - *y).max_abs() <= 1e-15 * s * 4.0, "{x:?} vs {y:?}");
        }
        prop_assert_eq!(bl.points[3], br.points[0]);
        prop_assert_eq!((bl.points[0], br.points[3]), (p[0], p[3]));
        let q = cubic.subsegment(t0, t1);
        let aq = any.subsegment(t0, t1);
        for (a, b) in q.points.iter().zip(aq.points()) {
            prop_assert!((*a - *b).max_abs() <= 1e-14 * s);
        }
        let (lo, hi) = cubic.bounds();
        let (alo, ahi) = any.bounds();
        prop_assert!((lo - alo).max_abs() <= 1e-12 * s && (hi - ahi).max_abs() <= 1e-12 * s);
        prop_assert_eq!(CubicBez::try_from(&any).unwrap(), cubic);
        prop_assert_eq!(cubic.reversed().eval(1.0 - t), cubic.reversed().reversed().reversed().eval(1.0 - t));
        prop_assert!((cubic.reversed().eval(1.0 - t) - cubic.eval(t)).max_abs() <= 1e-15 * s * 4.0);
    }
}
