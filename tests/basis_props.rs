//! Property tests of basis conversion: every ordered pair of bases round-trips, and the
//! converted geometry describes the same curve. Coordinates up to 1e6, 256 cases each.

use batten::basis::Matrix4;
use batten::{Basis, Conversion, DVec2, DVec3, Error, Vector};
use proptest::prelude::*;

mod common;
use common::bases;

const COORD: f64 = 1e6;
const REL: f64 = 1e-12;

fn coord() -> impl Strategy<Value = f64> {
    -COORD..=COORD
}

fn geometry3() -> impl Strategy<Value = [DVec3; 4]> {
    prop::array::uniform4((coord(), coord(), coord()).prop_map(|(x, y, z)| DVec3::new(x, y, z)))
}

fn geometry2() -> impl Strategy<Value = [DVec2; 4]> {
    prop::array::uniform4((coord(), coord()).prop_map(|(x, y)| DVec2::new(x, y)))
}

fn size<V: Vector>(g: &[V]) -> f64 {
    g.iter()
        .map(|p| p.max_abs())
        .fold(f64::MIN_POSITIVE, f64::max)
}

fn max_diff<V: Vector>(a: &[V], b: &[V]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).max_abs())
        .fold(0.0, f64::max)
}

/// Checks one pair: A -> B -> A returns the geometry, and both describe the same points.
fn check_pair<V: Vector>(g: &[V; 4], a: &Basis, b: &Basis) -> Result<(), TestCaseError> {
    let there = Conversion::new(a, b).apply(g);
    let back = Conversion::new(b, a).apply(&there);
    let s = size(g);
    let rt = max_diff(g, &back) / s;
    prop_assert!(
        rt <= REL,
        "{} -> {} -> {}: relative error {rt:e}",
        a.name(),
        b.name(),
        a.name()
    );
    for k in 0..=32 {
        let t = k as f64 / 32.0;
        let (p, q) = (a.eval(g, t), b.eval(&there, t));
        let e = (p - q).max_abs() / s;
        prop_assert!(e <= REL, "{} vs {} at t = {t}: {e:e}", a.name(), b.name());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn every_pair_round_trips_in_3d(g in geometry3()) {
        let all = bases();
        for a in &all {
            for b in &all {
                check_pair(&g, a, b)?;
            }
        }
    }

    #[test]
    fn every_pair_round_trips_in_2d(g in geometry2()) {
        let all = bases();
        for a in &all {
            for b in &all {
                check_pair(&g, a, b)?;
            }
        }
    }

    #[test]
    fn batch_forms_agree_with_one_at_a_time(segs in prop::collection::vec(geometry2(), 0..40)) {
        let conv = Conversion::new(&Basis::CatmullRom, &Basis::Bezier);
        let one: Vec<[DVec2; 4]> = segs.iter().map(|g| conv.apply(g)).collect();
        let mut dst = vec![[DVec2::ZERO; 4]; segs.len()];
        conv.apply_slice(&segs, &mut dst).unwrap();
        prop_assert_eq!(&dst, &one);
        let mut in_place = segs.clone();
        conv.apply_in_place(&mut in_place);
        prop_assert_eq!(&in_place, &one);
    }

    #[test]
    fn end_conditions_hold_after_conversion(g in geometry3()) {
        // Hermite geometry read back from any basis gives P(0), P'(0), P'(1), P(1).
        for b in bases() {
            let h = Conversion::new(&b, &Basis::Hermite).apply(&g);
            let s = size(&g).max(size(&h));
            let want = [b.eval(&g, 0.0), b.eval_derivative(&g, 0.0), b.eval_derivative(&g, 1.0), b.eval(&g, 1.0)];
            prop_assert!(max_diff(&h, &want) <= REL * s, "{}", b.name());
        }
    }
}

#[test]
fn slices_of_different_lengths_are_an_error() {
    let conv = Conversion::new(&Basis::Hermite, &Basis::Bezier);
    let src = vec![[DVec2::ZERO; 4]; 3];
    let mut dst = vec![[DVec2::ZERO; 4]; 2];
    assert_eq!(
        conv.apply_slice(&src, &mut dst),
        Err(Error::LengthMismatch {
            what: "destination segments",
            expected: 3,
            found: 2
        })
    );
}

#[test]
fn conversion_matrices_compose() {
    // X -> Y -> Z equals X -> Z, for every triple, to a few ulps of the entries' size.
    let all = bases();
    for a in &all {
        for b in &all {
            for c in &all {
                let two = *Conversion::new(b, c).matrix() * *Conversion::new(a, b).matrix();
                let one = *Conversion::new(a, c).matrix();
                let scale = entries_max(&one).max(1.0) * entries_max(&two).max(1.0);
                assert!(
                    one.max_abs_diff(&two) <= 1e-13 * scale,
                    "{} -> {} -> {}",
                    a.name(),
                    b.name(),
                    c.name()
                );
            }
        }
    }
}

fn entries_max(m: &Matrix4) -> f64 {
    m.0.iter().flatten().fold(0.0, |a, x| a.max(x.abs()))
}
