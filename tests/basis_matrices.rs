//! The basis matrices, entry by entry, against the lecture (shared/seed/splines-lecture.txt)
//! and against inverses computed here in exact rational arithmetic.

use batten::basis::{self, Matrix4};
use batten::{Basis, Conversion, CustomBasis, DVec2, Error, T_BH, T_CH, Tension};
use num_rational::Rational64;
use num_traits::{ToPrimitive, Zero};

mod common;

type Q = Rational64;
type QMat = [[Q; 4]; 4];

fn q(n: i64, d: i64) -> Q {
    Q::new(n, d)
}

/// A matrix of integers over a common denominator, as the lecture prints them.
fn qmat(rows: [[i64; 4]; 4], den: i64) -> QMat {
    rows.map(|r| r.map(|x| q(x, den)))
}

fn qmul(a: &QMat, b: &QMat) -> QMat {
    core::array::from_fn(|i| {
        core::array::from_fn(|j| (0..4).fold(Q::zero(), |s, k| s + a[i][k] * b[k][j]))
    })
}

fn qidentity() -> QMat {
    core::array::from_fn(|i| core::array::from_fn(|j| q((i == j) as i64, 1)))
}

/// Exact inverse by Gauss-Jordan over the rationals.
fn qinverse(m: &QMat) -> QMat {
    let mut a = *m;
    let mut inv = qidentity();
    for col in 0..4 {
        let p = (col..4).find(|&r| !a[r][col].is_zero()).expect("singular");
        a.swap(col, p);
        inv.swap(col, p);
        let d = a[col][col];
        for j in 0..4 {
            a[col][j] /= d;
            inv[col][j] /= d;
        }
        for r in 0..4 {
            if r != col {
                let f = a[r][col];
                for j in 0..4 {
                    let (x, y) = (a[col][j], inv[col][j]);
                    a[r][j] -= f * x;
                    inv[r][j] -= f * y;
                }
            }
        }
    }
    inv
}

/// Each exact entry rounded to the nearest f64.
fn to_f64(m: &QMat) -> Matrix4 {
    Matrix4(m.map(|r| r.map(|x| x.to_f64().unwrap())))
}

/// Bit-for-bit equality with the exact matrix rounded entry by entry.
fn assert_exact(name: &str, got: &Matrix4, want: &QMat) {
    let want = to_f64(want);
    for i in 0..4 {
        for j in 0..4 {
            assert_eq!(
                got.0[i][j].to_bits(),
                want.0[i][j].to_bits(),
                "{name}[{i}][{j}]: got {}, want {}",
                got.0[i][j],
                want.0[i][j]
            );
        }
    }
}

// The lecture's printed matrices, typed from shared/seed/splines-lecture.txt.
fn lecture_h() -> QMat {
    qmat(
        [[2, 1, 1, -2], [-3, -2, -1, 3], [0, 1, 0, 0], [1, 0, 0, 0]],
        1,
    )
}
fn lecture_constraints() -> QMat {
    qmat([[0, 0, 0, 1], [0, 0, 1, 0], [3, 2, 1, 0], [1, 1, 1, 1]], 1)
}
fn lecture_t_bh() -> QMat {
    qmat(
        [[1, 0, 0, 0], [-3, 3, 0, 0], [0, 0, -3, 3], [0, 0, 0, 1]],
        1,
    )
}
fn lecture_b() -> QMat {
    qmat(
        [[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 3, 0, 0], [1, 0, 0, 0]],
        1,
    )
}
fn lecture_t_ch() -> QMat {
    qmat(
        [[0, 2, 0, 0], [-1, 0, 1, 0], [0, -1, 0, 1], [0, 0, 2, 0]],
        2,
    )
}
fn lecture_c() -> QMat {
    qmat(
        [[-1, 3, -3, 1], [2, -5, 4, -1], [-1, 0, 1, 0], [0, 2, 0, 0]],
        2,
    )
}
/// The uniform cubic B-spline matrix (standard; e.g. Foley et al., Computer Graphics:
/// Principles and Practice, 2nd ed., eq. 11.34).
fn bspline_m() -> QMat {
    qmat(
        [[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 0, 3, 0], [1, 4, 1, 0]],
        6,
    )
}

#[test]
fn printed_matrices_entry_by_entry() {
    assert_exact("H", &basis::HERMITE, &lecture_h());
    assert_exact("T_BH", &T_BH, &lecture_t_bh());
    assert_exact("B", &basis::BEZIER, &lecture_b());
    assert_exact("T_CH", &T_CH, &lecture_t_ch());
    assert_exact("C", &basis::CATMULL_ROM, &lecture_c());
    assert_exact("S", &basis::BSPLINE, &bspline_m());
}

#[test]
fn h_is_the_inverse_of_the_constraint_matrix() {
    assert_eq!(qinverse(&lecture_constraints()), lecture_h());
    assert_eq!(qmul(&lecture_h(), &lecture_constraints()), qidentity());
    assert_exact("H^-1", &basis::HERMITE_INV, &lecture_constraints());
}

#[test]
fn b_and_c_are_h_times_the_change_of_basis() {
    assert_eq!(qmul(&lecture_h(), &lecture_t_bh()), lecture_b());
    assert_eq!(qmul(&lecture_h(), &lecture_t_ch()), lecture_c());
    // And in f64, where every product is exact (small integers and halves).
    assert_eq!(basis::HERMITE * T_BH, basis::BEZIER);
    assert_eq!(basis::HERMITE * T_CH, basis::CATMULL_ROM);
}

#[test]
fn closed_form_inverses_are_the_exact_inverses() {
    assert_exact("B^-1", &basis::BEZIER_INV, &qinverse(&lecture_b()));
    assert_exact("C^-1", &basis::CATMULL_ROM_INV, &qinverse(&lecture_c()));
    assert_exact("S^-1", &basis::BSPLINE_INV, &qinverse(&bspline_m()));
    assert_exact("T_BH^-1", &basis::T_BH_INV, &qinverse(&lecture_t_bh()));
    assert_exact("T_CH^-1", &basis::T_CH_INV, &qinverse(&lecture_t_ch()));
    let t_sh = qmul(&lecture_constraints(), &bspline_m());
    assert_exact("T_SH", &basis::T_SH, &t_sh);
    assert_exact("T_SH^-1", &basis::T_SH_INV, &qinverse(&t_sh));
}

#[test]
fn cardinal_matrices_are_exact_for_several_tensions() {
    // Tensions exactly representable in f64, so that the rational s is the f64 s.
    for (n, d) in [(1, 2), (3, 16), (-3, 4), (2, 1), (1, 8), (5, 2), (-7, 8)] {
        let s = q(n, d);
        let t: QMat = [
            [q(0, 1), q(1, 1), q(0, 1), q(0, 1)],
            [-s, q(0, 1), s, q(0, 1)],
            [q(0, 1), -s, q(0, 1), s],
            [q(0, 1), q(0, 1), q(1, 1), q(0, 1)],
        ];
        let m = qmul(&lecture_h(), &t);
        let tension = Tension::new(n as f64 / d as f64).unwrap();
        assert_exact("T(s)", &basis::t_cardinal(tension), &t);
        assert_exact("T(s)^-1", &basis::t_cardinal_inv(tension), &qinverse(&t));
        assert_exact("M(s)", &basis::cardinal_matrix(tension), &m);
        assert_exact(
            "M(s)^-1",
            &basis::cardinal_matrix_inv(tension),
            &qinverse(&m),
        );
    }
    // A tension that f64 cannot hold: within a few ulps of the exact inverse.
    let third = Tension::new(1.0 / 3.0).unwrap();
    let m = basis::cardinal_matrix(third);
    let id = m * basis::cardinal_matrix_inv(third);
    assert!(id.max_abs_diff(&Matrix4::IDENTITY) <= 4.0 * f64::EPSILON);
    assert_eq!(
        basis::cardinal_matrix(Tension::CATMULL_ROM),
        basis::CATMULL_ROM
    );
    assert_eq!(basis::t_cardinal(Tension::CATMULL_ROM), T_CH);
}

#[test]
fn every_basis_factors_through_hermite() {
    let all = common::bases();
    for b in &all {
        let checks = [
            (
                "H . T - M",
                (basis::HERMITE * b.to_hermite()).max_abs_diff(&b.matrix()),
            ),
            (
                "T^-1 . T - I",
                (b.from_hermite() * b.to_hermite()).max_abs_diff(&Matrix4::IDENTITY),
            ),
            (
                "M^-1 . M - I",
                (b.inverse_matrix() * b.matrix()).max_abs_diff(&Matrix4::IDENTITY),
            ),
            (
                "M . M^-1 - I",
                (b.matrix() * b.inverse_matrix()).max_abs_diff(&Matrix4::IDENTITY),
            ),
        ];
        // Closed forms: a few ulps. A user matrix's inverse is computed by elimination, so
        // its accuracy follows the matrix's condition number (about 1e3 for this one).
        let bound = match b {
            Basis::Custom(_) => 1e-12,
            _ => 16.0 * f64::EPSILON,
        };
        for (what, d) in checks {
            assert!(d <= bound, "{}: {what} = {d:e}", b.name());
        }
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-14
}

#[test]
fn hermite_basis_functions_have_the_lecture_properties() {
    let h = Basis::Hermite;
    let [v0, v1] = [h.weights(0.0), h.weights(1.0)];
    let [d0, d1] = [h.derivative_weights(0.0), h.derivative_weights(1.0)];
    // H0 interpolates from 1 to 0, H3 from 0 to 1; both have zero slope at the ends.
    assert_eq!((v0[0], v1[0], v0[3], v1[3]), (1.0, 0.0, 0.0, 1.0));
    assert_eq!((d0[0], d1[0], d0[3], d1[3]), (0.0, 0.0, 0.0, 0.0));
    // H1 and H2 are zero at both ends: no contribution to position.
    assert_eq!((v0[1], v1[1], v0[2], v1[2]), (0.0, 0.0, 0.0, 0.0));
    // H1 has slope 1 at t = 0, H2 slope 1 at t = 1, and each slope 0 at the other end.
    assert_eq!((d0[1], d1[2], d1[1], d0[2]), (1.0, 1.0, 0.0, 0.0));
    // The closed forms the lecture prints.
    for k in 0..=20 {
        let t = k as f64 / 20.0;
        let w = h.weights(t);
        assert!(close(w[0], (1.0 - t).powi(2) * (1.0 + 2.0 * t)));
        assert!(close(w[1], t * (1.0 - t).powi(2)));
        assert!(close(w[2], t * t * (t - 1.0)));
        assert!(close(w[3], (3.0 - 2.0 * t) * t * t));
    }
}

#[test]
fn bernstein_properties() {
    for n in 0..=30usize {
        let c = batten::bezier::binomials(n);
        for k in 0..=40 {
            let t = k as f64 / 40.0;
            let b: Vec<f64> = (0..=n)
                .map(|i| batten::bezier::bernstein(n, i, t))
                .collect();
            let sum: f64 = b.iter().sum();
            assert!((sum - 1.0).abs() <= 1e-14, "n={n} t={t}: sum {sum}");
            for i in 0..=n {
                assert!(b[i] >= 0.0, "B_{i}^{n}({t}) < 0");
                let mirror = batten::bezier::bernstein(n, n - i, 1.0 - t);
                assert!((b[i] - mirror).abs() <= 1e-15, "symmetry n={n} i={i} t={t}");
                let direct = c[i] * t.powi(i as i32) * (1.0 - t).powi((n - i) as i32);
                assert!(
                    (b[i] - direct).abs() <= 1e-13 * direct.max(1e-3),
                    "n={n} i={i}"
                );
            }
        }
    }
    // The cubic basis matrix gives the same four functions.
    for k in 0..=20 {
        let t = k as f64 / 20.0;
        let w = Basis::Bezier.weights(t);
        let mt = 1.0 - t;
        let want = [mt * mt * mt, 3.0 * t * mt * mt, 3.0 * t * t * mt, t * t * t];
        for i in 0..4 {
            assert!(close(w[i], want[i]), "B_{i}^3({t})");
        }
    }
}

#[test]
fn binomials_are_exact_where_f64_can_hold_them() {
    // C(56, 28) = 7648690600760440 < 2^53; every row up to 56 must be exact integers that
    // satisfy Pascal's rule exactly.
    let mut prev = batten::bezier::binomials(0);
    for n in 1..=56 {
        let row = batten::bezier::binomials(n);
        assert_eq!(row.len(), n + 1);
        for k in 1..n {
            assert_eq!(row[k], prev[k - 1] + prev[k], "C({n}, {k})");
        }
        assert_eq!((row[0], row[n]), (1.0, 1.0));
        prev = row;
    }
    assert!(
        batten::bezier::binomials(1000)
            .iter()
            .all(|c| c.is_finite())
    );
}

#[test]
fn catmull_rom_basis_functions_and_the_lectures_sign_slip() {
    let c = Basis::CatmullRom;
    for k in 0..=20 {
        let t = k as f64 / 20.0;
        let w = c.weights(t);
        // The matrix gives C0 = -1/2 t (1-t)^2 ...
        assert!(close(w[0], -0.5 * t * (1.0 - t).powi(2)), "C0({t})");
        // ... and the other three as printed.
        assert!(close(w[1], 0.5 * (t - 1.0) * (3.0 * t * t - 2.0 * t - 2.0)));
        assert!(close(w[2], -0.5 * t * (3.0 * t * t - 4.0 * t - 1.0)));
        assert!(close(w[3], 0.5 * t * t * (t - 1.0)));
        assert!(
            close(w.iter().sum::<f64>(), 1.0),
            "partition of unity at {t}"
        );
    }
    // With the printed C0 = +1/2 t (1-t)^2 the weights would not sum to one.
    let t = 0.5;
    let w = c.weights(t);
    let printed_c0 = 0.5 * t * (1.0 - t).powi(2);
    assert!((printed_c0 + w[1] + w[2] + w[3] - 1.0).abs() > 0.1);
    // End conditions: P(0) = c1, P(1) = c2, P'(0) = (c2 - c0)/2, P'(1) = (c3 - c1)/2.
    assert_eq!(c.weights(0.0), [0.0, 1.0, 0.0, 0.0]);
    assert_eq!(c.weights(1.0), [0.0, 0.0, 1.0, 0.0]);
    assert_eq!(c.derivative_weights(0.0), [-0.5, 0.0, 0.5, 0.0]);
    assert_eq!(c.derivative_weights(1.0), [0.0, -0.5, 0.0, 0.5]);
}

#[test]
fn common_conversions_use_the_lectures_sparse_matrices() {
    assert_eq!(
        *Conversion::new(&Basis::Hermite, &Basis::Bezier).matrix(),
        basis::T_BH_INV
    );
    assert_eq!(
        *Conversion::new(&Basis::Bezier, &Basis::Hermite).matrix(),
        T_BH
    );
    assert_eq!(
        *Conversion::new(&Basis::CatmullRom, &Basis::Hermite).matrix(),
        T_CH
    );
    // Catmull-Rom to Bezier: b1 = c1 + (c2 - c0)/6, b2 = c2 - (c3 - c1)/6, exactly rounded.
    let want = qmul(&qinverse(&lecture_t_bh()), &lecture_t_ch());
    assert_exact(
        "CR->B",
        Conversion::new(&Basis::CatmullRom, &Basis::Bezier).matrix(),
        &want,
    );
    assert_eq!(
        *Conversion::new(&Basis::BSpline, &Basis::BSpline).matrix(),
        Matrix4::IDENTITY
    );
}

#[test]
fn bad_tensions_and_custom_matrices_are_rejected() {
    for s in [0.0, -0.0, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(Tension::new(s), Err(Error::BadParameter { .. })),
            "{s}"
        );
    }
    let singular = Matrix4([
        [1.0, 2.0, 3.0, 4.0],
        [2.0, 4.0, 6.0, 8.0],
        [0.0; 4],
        [1.0; 4],
    ]);
    assert!(matches!(
        CustomBasis::new(singular),
        Err(Error::SingularBasis { .. })
    ));
    let mut nan = basis::BEZIER;
    nan.0[2][1] = f64::NAN;
    assert!(matches!(
        CustomBasis::new(nan),
        Err(Error::NonFinite { index: 9, .. })
    ));
    assert!(CustomBasis::with_inverse(basis::BEZIER, basis::BEZIER_INV).is_ok());
    assert!(CustomBasis::with_inverse(basis::BEZIER, basis::HERMITE_INV).is_err());
}

#[test]
fn a_custom_basis_converts_like_the_built_in_one() {
    let custom = Basis::Custom(CustomBasis::new(basis::HERMITE).unwrap());
    let g = [
        DVec2::new(1.0, 2.0),
        DVec2::new(-3.0, 0.5),
        DVec2::new(4.0, 4.0),
        DVec2::new(7.0, -1.0),
    ];
    let a = Conversion::new(&custom, &Basis::Bezier).apply(&g);
    let b = Conversion::new(&Basis::Hermite, &Basis::Bezier).apply(&g);
    for i in 0..4 {
        assert!((a[i] - b[i]).length() <= 1e-14, "row {i}");
    }
}
