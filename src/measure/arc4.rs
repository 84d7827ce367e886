//! The chords of an elliptic arc four at a time, with AVX2 and FMA: the sines and cosines of
//! their end angles computed each on its own ([`sin_cos4`]), where the portable code of
//! [`super::flatten_ellipse`] turns each from its neighbour's (a chain of dependent
//! operations from chord to chord), and [`super::Ellipse::chord_between`]'s test four
//! chords per instruction. A chord the test does not prove goes to
//! [`super::Ellipse::chord`], as in the portable code.

use super::plane::{before, lanes4 as lanes, rotate};
use super::{Ellipse, Spread, Vector, lower};
use core::arch::x86_64::*;

/// `pi / 2` in three parts (Cody and Waite's reduction): `P1` is `pi / 2` rounded to 33
/// bits (as is `P2`), so that `n P1` is exact for `|n| < 2^20`, and `P1 + P2 + P3` is
/// `pi / 2` to within 1e-37 (checked against 60 digits of pi; the split is fdlibm's
/// `pio2_1`, `pio2_2`, `pio2_2t`).
const P1: f64 = 1.570_796_326_734_125_614_166_259_765_625;
const P2: f64 = 6.077_100_506_303_966e-11;
const P3: f64 = 2.022_266_248_795_950_6e-21;

/// The series of [`super::small_sin_cos`]: `sin r = r sum SIN[k] x^k` (to `k = 8`) and
/// `cos r = sum COS[k] x^k` (to `k = 9`), `x = r^2`, `SIN[k] = (-1)^k / (2k + 1)!`,
/// `COS[k] = (-1)^k / (2k)!`.
const SIN: [f64; 10] = series(1);
const COS: [f64; 10] = series(0);

/// `(-1)^k / (2k + odd)!` for `k` in `0..10`.
const fn series(odd: usize) -> [f64; 10] {
    let mut f = [0.0; 10];
    let mut k = 0;
    while k < 10 {
        let mut fact = 1.0;
        let mut i = 2;
        while i <= 2 * k + odd {
            fact *= i as f64;
            i += 1;
        }
        f[k] = if k % 2 == 0 { 1.0 } else { -1.0 } / fact;
        k += 1;
    }
    f
}

/// Angles up to this size are reduced by [`sin_cos4`]; larger ones go to the library.
const REDUCED: f64 = 1e5;

/// The sines and cosines of four angles (each `|t| <= REDUCED`): `t` less the nearest
/// multiple `n pi / 2` (with fused multiply-adds, the three parts of `pi / 2`), whose
/// sine and cosine the series of [`super::small_sin_cos`] give (`|r| <= pi / 4`, within
/// their range),
/// then turned by the quarter turns `n mod 4`. Within a few units in the last place of the
/// library's, as the tests check.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn sin_cos4(t: __m256d) -> (__m256d, __m256d) {
    let n = _mm256_round_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(_mm256_mul_pd(
        t,
        _mm256_set1_pd(core::f64::consts::FRAC_2_PI),
    ));
    let r = _mm256_fnmadd_pd(n, _mm256_set1_pd(P1), t);
    let r = _mm256_fnmadd_pd(n, _mm256_set1_pd(P2), r);
    let r = _mm256_fnmadd_pd(n, _mm256_set1_pd(P3), r);
    // small_sin_cos's series, by Estrin's scheme with fused multiply-adds.
    let x = _mm256_mul_pd(r, r);
    let (x2, fma) = (_mm256_mul_pd(x, x), _mm256_fmadd_pd);
    let x4 = _mm256_mul_pd(x2, x2);
    let c = |k: usize, f: &[f64]| _mm256_set1_pd(f[k]);
    let pair = |k: usize, f: &[f64]| fma(c(k + 1, f), x, c(k, f));
    let series = |f: &[f64; 10], last: __m256d| {
        let low = fma(x2, pair(2, f), pair(0, f));
        let high = fma(x4, last, fma(x2, pair(6, f), pair(4, f)));
        fma(x4, high, low)
    };
    let sr = _mm256_mul_pd(r, series(&SIN, c(8, &SIN)));
    let cr = series(&COS, pair(8, &COS));
    // The quarter turns: bit 0 of n swaps sine and cosine, bit 1 negates the sine, bit 1 of
    // n + 1 the cosine.
    let q = _mm256_cvtepi32_epi64(_mm256_cvtpd_epi32(n));
    let bit = |v: __m256i, b: i32| {
        let m = _mm256_and_si256(v, _mm256_set1_epi64x(1 << b));
        _mm256_castsi256_pd(_mm256_cmpeq_epi64(m, _mm256_set1_epi64x(1 << b)))
    };
    let swap = bit(q, 0);
    let s = _mm256_blendv_pd(sr, cr, swap);
    let c = _mm256_blendv_pd(cr, sr, swap);
    let sign = _mm256_set1_pd(-0.0);
    let s = _mm256_xor_pd(s, _mm256_and_pd(bit(q, 1), sign));
    let q1 = _mm256_add_epi64(q, _mm256_set1_epi64x(1));
    let c = _mm256_xor_pd(c, _mm256_and_pd(bit(q1, 1), sign));
    (s, c)
}

/// The chords of [`super::flatten_ellipse`] to the cuts of `cuts` (angles `start + dir x`
/// from the plan's), from `prev` (angle, (sine, cosine)) on, which ends at the last cut.
/// Each chord is [`Ellipse::chord_between`]'s: its end point where the test proves it,
/// else [`Ellipse::chord`]'s points.
#[target_feature(enable = "avx2,fma")]
pub(super) fn chords<V: Vector>(
    e: &Ellipse,
    mut cuts: Spread,
    dir: f64,
    prev: &mut (f64, (f64, f64)),
    out: &mut Vec<V>,
) {
    let a = e.a;
    let (uu, uv, vv) = e.gram;
    let (vuu, vuv, vvv) = (_mm256_set1_pd(uu), _mm256_set1_pd(uv), _mm256_set1_pd(vv));
    // T(s1, c1) . T(s2, c2), as `Ellipse::tangent_dot` computes it.
    let dot = |s1: __m256d, c1: __m256d, s2: __m256d, c2: __m256d| {
        let (mul, add, sub) = (_mm256_mul_pd, _mm256_add_pd, _mm256_sub_pd);
        add(
            sub(
                mul(mul(c1, c2), vvv),
                mul(add(mul(c1, s2), mul(s1, c2)), vuv),
            ),
            mul(mul(s1, s2), vuu),
        )
    };
    let (k, tol2) = (_mm256_set1_pd(e.k), _mm256_set1_pd(2.0 * e.tolerance));
    let (one, two, zero) = (
        _mm256_set1_pd(1.0),
        _mm256_set1_pd(2.0),
        _mm256_setzero_pd(),
    );
    let (start, vdir) = (_mm256_set1_pd(a.start), _mm256_set1_pd(dir));
    let mut buf = [0.0; 32];
    let splat =
        |(t, (s, c)): (f64, (f64, f64))| (_mm256_set1_pd(t), _mm256_set1_pd(s), _mm256_set1_pd(c));
    let (mut pt, mut ps, mut pc) = splat(*prev);
    loop {
        let n = cuts.fill(&mut buf);
        if n == 0 {
            break;
        }
        for (i, four) in buf[..n.next_multiple_of(4)].chunks_exact(4).enumerate() {
            let m = (n - 4 * i).min(4);
            // SAFETY: `four` is 4 readable, initialized f64 (32 bytes); unaligned load.
            let x = unsafe { _mm256_loadu_pd(four.as_ptr()) };
            // Nondecreasing along the arc as the cuts are (the rounding of `start + x` is
            // monotonic in `x`, and `dir` is 1 or -1).
            let t = _mm256_add_pd(start, _mm256_mul_pd(vdir, x));
            let big = _mm256_cmp_pd::<_CMP_NLE_UQ>(
                _mm256_andnot_pd(_mm256_set1_pd(-0.0), t),
                _mm256_set1_pd(REDUCED),
            );
            let (sb, cb) = if _mm256_movemask_pd(big) == 0 {
                sin_cos4(t)
            } else {
                let ts = lanes(t);
                let sc: [(f64, f64); 4] = core::array::from_fn(|l| ts[l].sin_cos());
                (
                    _mm256_setr_pd(sc[0].0, sc[1].0, sc[2].0, sc[3].0),
                    _mm256_setr_pd(sc[0].1, sc[1].1, sc[2].1, sc[3].1),
                )
            };
            let (ta, sa, ca) = (
                before(rotate(pt), t),
                before(rotate(ps), sb),
                before(rotate(pc), cb),
            );
            // chord_between's test.
            let (ex, ey) = (_mm256_add_pd(ca, cb), _mm256_add_pd(sa, sb));
            let (fx, fy) = (_mm256_sub_pd(cb, ca), _mm256_sub_pd(sb, sa));
            let square = |x, y| _mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y));
            let cos2 = _mm256_sqrt_pd(square(ex, ey));
            let tm = _mm256_sqrt_pd(_mm256_max_pd(dot(ey, ex, ey, ex), zero));
            let lhs = _mm256_mul_pd(_mm256_mul_pd(square(fx, fy), k), cos2);
            let rhs = _mm256_mul_pd(_mm256_mul_pd(tol2, tm), _mm256_add_pd(two, cos2));
            let ge0 = |v| _mm256_cmp_pd::<_CMP_GE_OQ>(v, zero);
            let ok = _mm256_and_pd(
                _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(cos2, one),
                    _mm256_cmp_pd::<_CMP_LE_OQ>(lhs, rhs),
                ),
                _mm256_and_pd(ge0(dot(sa, ca, ey, ex)), ge0(dot(sb, cb, ey, ex))),
            );
            let ok = _mm256_movemask_pd(ok);
            let (tas, tbs, ss, cs) = (lanes(ta), lanes(t), lanes(sb), lanes(cb));
            for l in 0..m {
                if ok >> l & 1 == 1 {
                    out.push(lower(a.center + a.u * cs[l] + a.v * ss[l]));
                } else {
                    e.chord(tas[l], tbs[l], 0, out);
                }
            }
            *prev = (tbs[m - 1], (ss[m - 1], cs[m - 1]));
            (pt, ps, pc) = splat(*prev);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{REDUCED, lanes, sin_cos4};
    use crate::measure::plane::tests::has_avx2;
    use crate::measure::tests::rng;
    use core::arch::x86_64::*;

    #[test]
    fn sin_cos4_is_within_a_few_ulp_of_the_library() {
        if !has_avx2() {
            return;
        }
        let mut s = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || rng(&mut s);
        let mut worst: f64 = 0.0;
        let half_pi = core::f64::consts::FRAC_PI_2;
        for i in 0..100_000 {
            let t: [f64; 4] = core::array::from_fn(|l| match (i, l) {
                (0, _) => [0.0, -0.0, REDUCED, -REDUCED][l],
                (1, _) => [half_pi, -half_pi, 3.0 * half_pi, 1e-300][l],
                _ => {
                    let scale = [1.0, 10.0, 1e3, REDUCED][(i + l) % 4];
                    (next() * 2.0 - 1.0) * scale
                }
            });
            // SAFETY: AVX2 and FMA are present (checked above); `t` is 4 f64.
            let (vs, vc) = unsafe { sin_cos4(_mm256_loadu_pd(t.as_ptr())) };
            let (vs, vc) = (lanes(vs), lanes(vc));
            for l in 0..4 {
                let (ls, lc) = t[l].sin_cos();
                worst = worst.max((vs[l] - ls).abs() / f64::EPSILON);
                worst = worst.max((vc[l] - lc).abs() / f64::EPSILON);
            }
        }
        // Absolute, in units of the last place of 1 (the reduction's error grows with t).
        assert!(worst <= 4.0, "sin_cos4 off by {worst} ulp");
    }
}
