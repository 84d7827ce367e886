//! Exact-arithmetic references for the Bezier kernels.
//!
//! Every finite f64 is an integer multiple of 2^-1074, and so is every parameter `t`, so
//! de Casteljau's algorithm and the Bernstein/monomial conversions can be carried out
//! exactly in big integers with an implicit power-of-two scale. The f64 kernels are then
//! measured against those exact values.

use batten::{Bezier, DVec2, Vector};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use proptest::prelude::*;

mod common;

/// `x = m * 2^e` exactly, with integer `m`.
fn decompose(x: f64) -> (BigInt, i64) {
    if x == 0.0 {
        return (BigInt::zero(), 0);
    }
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { -1 } else { 1 };
    let exp = ((bits >> 52) & 0x7ff) as i64;
    let frac = bits & ((1u64 << 52) - 1);
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), exp - 1075)
    };
    (BigInt::from(m) * sign, e)
}

/// `x * 2^1074`, an exact integer for every finite f64.
fn scaled(x: f64) -> BigInt {
    let (m, e) = decompose(x);
    m << ((e + 1074) as usize)
}

/// The exact rational value of a finite f64.
fn rational(x: f64) -> BigRational {
    BigRational::from_integer(scaled(x)) / BigRational::from_integer(BigInt::one() << 1074usize)
}

/// Exact de Casteljau for one coordinate: returns the numerator `X` of `P(t) = X / 2^s`.
fn exact_de_casteljau(coords: &[f64], t: f64) -> BigRational {
    // t = T / 2^k with 0 <= t <= 1.
    let (tm, te) = decompose(t);
    let (tnum, k) = if te >= 0 {
        (tm << (te as usize), 0usize)
    } else {
        (tm, (-te) as usize)
    };
    let one = BigInt::one() << k;
    let mt = &one - &tnum;
    let mut v: Vec<BigInt> = coords.iter().map(|x| scaled(*x)).collect();
    let n = v.len();
    for level in 1..n {
        for i in 0..n - level {
            v[i] = &v[i] * &mt + &v[i + 1] * &tnum;
        }
    }
    let shift = 1074 + k * (n - 1);
    BigRational::new(v[0].clone(), BigInt::one() << shift)
}

fn rel(diff: &BigRational, size: f64) -> f64 {
    diff.abs().to_f64().unwrap() / size
}

fn coords(points: &[DVec2], axis: usize) -> Vec<f64> {
    points.iter().map(|p| p.coord(axis)).collect()
}

fn size(points: &[DVec2]) -> f64 {
    points
        .iter()
        .map(|p| p.max_abs())
        .fold(f64::MIN_POSITIVE, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Degree 60: finite, and within 2 n eps of the exact value relative to the largest
    /// control point (the a priori bound for de Casteljau is about n eps times the sum of
    /// |b_i| B_i(t), which is at most n eps max |b_i|).
    #[test]
    fn de_casteljau_at_degree_60_matches_exact_arithmetic(
        points in prop::collection::vec((-1e6..=1e6f64, -1e6..=1e6f64).prop_map(|(x, y)| DVec2::new(x, y)), 61),
        t in 0.0..=1.0f64,
    ) {
        let c = Bezier::new(points.clone()).unwrap();
        let p = c.eval(t);
        prop_assert!(p.is_finite_vec());
        let s = size(&points);
        for axis in 0..2 {
            let exact = exact_de_casteljau(&coords(&points, axis), t);
            let err = rel(&(rational(p.coord(axis)) - exact), s);
            prop_assert!(err <= 2.0 * 60.0 * f64::EPSILON, "axis {axis} t={t}: {err:e}");
        }
    }

    /// Bernstein -> monomial -> Bernstein, degrees 1..=30: the error is within twice
    /// the floor that the f64 monomial form imposes (the exact monomial
    /// coefficients, rounded to f64 and converted back exactly), and below 1e-9 relative
    /// wherever that floor allows it (degree <= 15 here).
    #[test]
    fn monomial_round_trip_is_near_the_f64_floor(
        degree in 1usize..=30,
        seed in prop::collection::vec(-1e6..=1e6f64, 31),
    ) {
        let points: Vec<DVec2> = (0..=degree).map(|i| DVec2::new(seed[i], seed[30 - i])).collect();
        let (ours, floor) = round_trip_errors(&points);
        prop_assert!(ours <= 2.0 * floor + 4.0 * f64::EPSILON, "degree {degree}: ours {ours:e}, floor {floor:e}");
        if degree <= 15 {
            prop_assert!(ours <= 1e-9, "degree {degree}: {ours:e}");
        }
    }
}

/// (our relative round-trip error, the floor's relative error), max over both axes.
fn round_trip_errors(points: &[DVec2]) -> (f64, f64) {
    let n = points.len() - 1;
    let s = size(points);
    let c = Bezier::new(points.to_vec()).unwrap();
    let back = Bezier::from_monomial(&c.to_monomial()).unwrap();
    let ours = points
        .iter()
        .zip(back.points())
        .map(|(a, b)| (*a - *b).max_abs())
        .fold(0.0, f64::max)
        / s;
    let binom = |n: usize, k: usize| -> BigInt {
        (0..k).fold(BigInt::one(), |acc, i| {
            acc * BigInt::from(n - i) / BigInt::from(i + 1)
        })
    };
    let mut floor: f64 = 0.0;
    for axis in 0..2 {
        let b: Vec<BigInt> = coords(points, axis).iter().map(|x| scaled(*x)).collect();
        // Exact forward differences, then a_j = C(n, j) Delta^j b_0, rounded to f64.
        let mut d = b.clone();
        let mut a = Vec::with_capacity(n + 1);
        for j in 0..=n {
            let aj = BigRational::new(&d[0] * binom(n, j), BigInt::one() << 1074usize);
            a.push(rational(aj.to_f64().unwrap()));
            for i in 0..n - j {
                d[i] = &d[i + 1] - &d[i];
            }
        }
        // Exact back conversion of the rounded coefficients.
        for (i, bi) in b.iter().enumerate() {
            let mut v = BigRational::zero();
            for (j, aj) in a.iter().enumerate().take(i + 1) {
                v += aj * BigRational::new(binom(i, j), binom(n, j));
            }
            let exact_b = BigRational::new(bi.clone(), BigInt::one() << 1074usize);
            floor = floor.max(rel(&(v - exact_b), s));
        }
    }
    (ours, floor)
}

/// Prints the measured errors per degree (run with `--nocapture`); asserts that the floor
/// itself exceeds 1e-9 at degree 30, i.e. that no algorithm returning f64 monomial
/// coefficients can round-trip random degree-30 data to 1e-9.
#[test]
fn the_f64_floor_grows_like_three_to_the_n() {
    let mut rng = common::Rng(0x2545_F491_4F6C_DD1D);
    let mut next = || rng.range(-1e6, 1e6);
    let mut floor_at_30: f64 = 0.0;
    for n in [5usize, 10, 15, 20, 25, 30] {
        let (mut ours, mut floor) = (0.0f64, 0.0f64);
        for _ in 0..8 {
            let pts: Vec<DVec2> = (0..=n).map(|_| DVec2::new(next(), next())).collect();
            let (o, f) = round_trip_errors(&pts);
            ours = ours.max(o);
            floor = floor.max(f);
        }
        println!(
            "degree {n:2}: round trip {ours:.2e}, f64 floor {floor:.2e}, 3^n eps {:.2e}",
            3f64.powi(n as i32) * f64::EPSILON
        );
        if n == 30 {
            floor_at_30 = floor;
        }
    }
    assert!(floor_at_30 > 1e-9, "floor at degree 30: {floor_at_30:e}");
}

/// Prints the largest de Casteljau error met at degree 60 over 64 fixed curves and
/// parameters (run with `--nocapture`), and holds it to the same bound as the property.
#[test]
fn de_casteljau_degree_60_worst_case_is_reported() {
    let mut rng = common::Rng(0x9E37_79B9_7F4A_7C15);
    let mut next = || rng.unit();
    let mut worst: f64 = 0.0;
    for _ in 0..64 {
        let pts: Vec<DVec2> = (0..=60)
            .map(|_| DVec2::new(next() * 2e6 - 1e6, next() * 2e6 - 1e6))
            .collect();
        let t = next();
        let p = Bezier::new(pts.clone()).unwrap().eval(t);
        for axis in 0..2 {
            let exact = exact_de_casteljau(&coords(&pts, axis), t);
            worst = worst.max(rel(&(rational(p.coord(axis)) - exact), size(&pts)));
        }
    }
    println!(
        "degree 60: worst relative error {worst:.2e} ({:.2} eps)",
        worst / f64::EPSILON
    );
    assert!(worst <= 2.0 * 60.0 * f64::EPSILON);
}
