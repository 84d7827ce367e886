//! The cubic flattener of [`super::flatten_cubic_planned`] for plane curves of 2 to
//! [`BATCH`] pieces in the 16-bin plan, written with AVX2 and FMA vectors (the compiler's own
//! vectors of the portable code spill and keep scalar loops for the last few pieces).
//!
//! - The plan: the chord densities of [`super::densities`] at the bins' midpoints, bit for
//!   bit, eight per instruction, and their running sums in registers.
//! - The cuts: where the sums reach `k / pieces` of the total, linearly within the bin (as
//!   [`super::Cuts`] places them), each cut's bin found by a binary search over the 16 sums,
//!   in single precision, eight cuts per instruction.
//! - The proof: [`super::chord_within`]'s bound, in the form of [`Kernel::group`] (the same
//!   quantities from fewer products, with fused multiply-adds), four chords per
//!   instruction; a chord it does not prove is [`halve`]d as in the portable code.
//! - Blocks ([`flatten_block`], for [`super::flatten_cubics`]): the checks and the plan of
//!   eight cubics at once, a cubic per lane, with the one-cubic code's operations in its
//!   order (so each cubic's vertices are [`super::flatten_bezier`]'s, bit for bit), then the
//!   cuts and the proof cubic by cubic.
//!
//! The tests below compare each part with the portable one. Its instructions per cubic,
//! beside lyon's, are in BENCHMARKS.md ("Flattening: where the instructions go").
//!
//! This is the build that a processor without AVX-512 runs, and it is slower than lyon
//! there. Session 34's machine was a 2-core AMD EPYC of family 25 (model 1: AVX2, no
//! AVX-512; a dependent chain of adds ran at 3.0 GHz), where `flatten_paired 300` read
//! batten / lyon 1.540x at tolerance 0.1 (120.7 against 79.0 us) and 1.332x at 0.001 (581.4
//! against 436.6, the batches of [`super::flatten_cubic_planned`]). Its split at 0.1, from
//! a temporary probe (medians of alternated variants in one process, 30 s): the whole 127.1
//! us; the blocks' checks and plans ([`Block::new`]) with the cuts 50.9; with the nodes
//! evaluated and emitted but no proof 86.4; with the proof, every group emitted as proven,
//! 121.4 (and in a run before, [`Block::new`] alone 25.2 of 116.5). So at about 3 GHz some
//! 75 cycles per cubic plan, 80 place the cuts, 105 evaluate and emit the nodes and 105
//! prove them, where lyon takes some 240 per cubic in all. Not faster there: the cuts and
//! the proof in one loop over each vector of eight cuts (1.235x the time); the next group's
//! nodes evaluated a group ahead (1.022x); the cuts stored in double precision for the
//! kernel (0.994x); the bins counted (fifteen independent compares) in place of the binary
//! search, with `t` not filled first: 0.969x in the probe, but as the real build, beside
//! the one before it (`flatten_paired 1000`, three runs each, alternated), 1.564x, 1.561x
//! and 1.493x against 1.461x, 1.621x and 1.518x: nothing measurable, so not kept. Nor the
//! AVX-512 build's design in AVX2 (a prototype: each cubic's nodes evaluated as its cuts
//! are placed and stored with their parameters, its start an entry of its own, the block's
//! chords proven four at a time over the whole stream, the vertices bit for bit these):
//! 1.175x the time with `S` stored per node, 1.17-1.19x with `S` from a table per cubic and
//! the coefficients broadcast from [`Block::power`], 1.266x with each chord's start rotated
//! in from the group before in place of an unaligned load (30 s each, alternated with this
//! build in one process).
//!
//! Where the instructions go at tolerance 0.1 (callgrind, `profile_kernels flatten 0.1`,
//! built with line tables and counted per instruction address, then the address ranges read
//! off the disassembly; session 34): 940 per cubic in [`flatten_block`], of them 175 in
//! [`Block::new`] (1398 per block of eight), 87 setting up each cubic (its power form
//! again, its plan, `t` filled), 133 placing the cuts (58 per vector of eight, 2.29 vectors
//! per cubic), 52 setting up the kernel, 252 proving the groups of four before the last (82
//! per group, 3.08 groups per cubic) and 55 emitting them (19 per group), 115 for the last
//! group with its emission, 28 for the groups not proven. At the 350 or so cycles per cubic
//! that the time above gives, that is 2.7 instructions per cycle, where lyon runs its 803
//! per cubic (16,056,340 for the 20,000 cubics of `profile_kernels flatten-lyon 0.1`) at
//! about 3.4. Matching lyon's time at this rate would need about 640 instructions per
//! cubic: the setup per cubic (about 170, 18 %) is where the fewest of them do the least.
//! More or fewer planned pieces do not close it (`PLAN_FACTOR` in the same kind of probe,
//! 40 s: 1.00 15,985 segments and 1.277x the time of 1.05, 1.02 14,981 and 1.051x, 1.08
//! 15,348 and 0.988x, 1.12 15,806 and 0.993x).
//!
//! At tolerance 0.001 (the batches of [`super::flatten_cubic_planned`], not this file) the
//! gap there is the rate, not the count: 5,074 instructions per cubic (callgrind,
//! `profile_kernels flatten 0.001`), 0.74x lyon's 6,855, but some 1,740 cycles per cubic
//! against lyon's 1,310 (the times above at 3.0 GHz), so about 2.9 instructions per cycle
//! against lyon's 5.2. Of batten's, about 1,004 per cubic are products or multiply-adds
//! (`vmul*`, `vfm*`, scalar ones among them; two pipes for them on this processor: at least
//! 500 cycles), 12 square roots and 19 divisions. Its split in the same kind of probe (40 s
//! each): of 689.6 us, the plans 105.5, the batches' arrays cleared ([`super::Batch`]'s 1.6
//! KB per cubic) 21.5 more, `Cuts::new` 47 more; in another run, of 600.8, the cuts placed
//! 67 more than the plans and `Cuts::new` (159.9 to 226.6), so the batches' nodes and
//! proofs take about 62 %. Not faster there: the batches' nodes proven by [`Kernel::group`]
//! in place of `Batch::flush`'s passes (the same vertices, bit for bit: 1.177x the time);
//! and the other way, the cubics of tolerance 0.1 through the batches in place of this file
//! (2.086x).

use super::{BATCH, END_WEIGHT_SPREAD, Node, PLAN_FACTOR, PLAN_SAMPLES, Power, halve, piece_count};
use crate::bezier::CubicBez;
use crate::vector::{DVec2, Vector};
use core::arch::x86_64::*;

/// The bins of the plan: the coarse table of [`super::plan`].
const BINS: usize = PLAN_SAMPLES / 2;

/// Eight f32 lanes from an array.
#[inline(always)]
fn load8(a: &[f32; 8]) -> __m256 {
    // SAFETY: `a` is 8 readable, initialized f32 (32 bytes); the load is unaligned.
    unsafe { _mm256_loadu_ps(a.as_ptr()) }
}

/// The lanes of a vector as an array.
#[inline(always)]
pub(super) fn lanes4(v: __m256d) -> [f64; 4] {
    let mut a = [0.0; 4];
    // SAFETY: `a` is 4 writable f64 (32 bytes); the store is unaligned.
    unsafe { _mm256_storeu_pd(a.as_mut_ptr(), v) };
    a
}

/// The lanes of an f32 vector as an array.
#[inline(always)]
fn lanes8(v: __m256) -> [f32; 8] {
    let mut a = [0.0; 8];
    // SAFETY: `a` is 8 writable f32 (32 bytes); the store is unaligned.
    unsafe { _mm256_storeu_ps(a.as_mut_ptr(), v) };
    a
}

/// `[v3, v0, v1, v2]`: each lane takes the one before it.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(super) fn rotate(v: __m256d) -> __m256d {
    _mm256_permute4x64_pd::<0b10_01_00_11>(v)
}

/// The lanes before each of `v`'s: `[p3, v0, v1, v2]` from `rotate(p)` and `v`.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(super) fn before(rotated_prev: __m256d, v: __m256d) -> __m256d {
    _mm256_blend_pd::<0b0001>(rotate(v), rotated_prev)
}

/// Running sums of eight f32 lanes: pairs, then fours (within each half), then the first
/// half's total added to the second half.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn scan8(g: __m256) -> __m256 {
    let i = _mm256_castps_si256(g);
    let x = _mm256_add_ps(g, _mm256_castsi256_ps(_mm256_slli_si256::<4>(i)));
    let x = _mm256_add_ps(
        x,
        _mm256_castsi256_ps(_mm256_slli_si256::<8>(_mm256_castps_si256(x))),
    );
    // Lane 3 of the low half into every lane of the high half, zeros below.
    let low = _mm256_permute2f128_ps::<0x08>(x, x);
    _mm256_add_ps(x, _mm256_shuffle_ps::<0xFF>(low, low))
}

/// Entries `idx` (0 to 15) of the 16-entry table `lo` (entries 0-7), `hi` (8-15).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn lookup(lo: __m256, hi: __m256, idx: __m256i) -> __m256 {
    let a = _mm256_permutevar8x32_ps(lo, idx);
    let b = _mm256_permutevar8x32_ps(hi, idx);
    // Bit 3 of the index into the sign bit: the blend takes `hi` from 8 on.
    _mm256_blendv_ps(a, b, _mm256_castsi256_ps(_mm256_slli_epi32::<28>(idx)))
}

/// The chord density of [`super::densities`] at `t` (of the coarse plan, with its step-3
/// term), in each lane: `a` holds the lanes' derivative coefficients
/// `[a0x, a0y, a1x, a1y, a2x, a2y]` (`P' = a0 + a1 t + a2 t^2`, `P'' = a1 + 2 a2 t`, divided
/// by their largest coefficient) and `along` the step-3 term's scale and cap
/// ([`along_terms`]), with its operations in its order, so the same numbers whether the
/// lanes are one cubic's samples or eight cubics'.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn density(a: &[__m256; 6], along: [__m256; 2], t: __m256) -> __m256 {
    let [a0x, a0y, a1x, a1y, a2x, a2y] = *a;
    let two = _mm256_set1_ps(2.0);
    let d1 = |a0, a1, a2| {
        _mm256_add_ps(
            a0,
            _mm256_mul_ps(_mm256_add_ps(a1, _mm256_mul_ps(a2, t)), t),
        )
    };
    let d2 = |a1, a2| _mm256_add_ps(a1, _mm256_mul_ps(_mm256_mul_ps(two, a2), t));
    let (d1x, d1y) = (d1(a0x, a1x, a2x), d1(a0y, a1y, a2y));
    let (d2x, d2y) = (d2(a1x, a2x), d2(a1y, a2y));
    let s2 = _mm256_add_ps(_mm256_mul_ps(d1x, d1x), _mm256_mul_ps(d1y, d1y));
    let x = _mm256_sub_ps(_mm256_mul_ps(d1x, d2y), _mm256_mul_ps(d1y, d2x));
    let s2 = _mm256_max_ps(s2, _mm256_set1_ps(f32::MIN_POSITIVE));
    let r = _mm256_sqrt_ps(_mm256_sqrt_ps(_mm256_div_ps(_mm256_mul_ps(x, x), s2)));
    // super::along_density.
    let dt = _mm256_add_ps(_mm256_mul_ps(d1x, d2x), _mm256_mul_ps(d1y, d2y));
    let [kappa, cap] = along;
    let q = _mm256_div_ps(_mm256_andnot_ps(_mm256_set1_ps(-0.0), dt), s2);
    let q = _mm256_mul_ps(_mm256_min_ps(q, _mm256_set1_ps(1e30)), kappa);
    let bend = _mm256_mul_ps(_mm256_set1_ps(super::ALONG_BEND), r);
    _mm256_max_ps(r, _mm256_min_ps(_mm256_min_ps(q, cap), bend))
}

/// The step-3 term's cap of [`super::densities`] for the lanes' coefficients `a` (as
/// [`density`] takes them), with its scale `kappa`: `[kappa, cap]`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn along_terms(a: &[__m256; 6], kappa: __m256) -> [__m256; 2] {
    let [_, _, a1x, a1y, a2x, a2y] = *a;
    let two = _mm256_set1_ps(2.0);
    let size = |x, y| _mm256_add_ps(_mm256_mul_ps(x, x), _mm256_mul_ps(y, y));
    let (ex, ey) = (
        _mm256_add_ps(a1x, _mm256_mul_ps(two, a2x)),
        _mm256_add_ps(a1y, _mm256_mul_ps(two, a2y)),
    );
    let largest = _mm256_max_ps(size(a1x, a1y), size(ex, ey));
    [kappa, _mm256_sqrt_ps(_mm256_sqrt_ps(largest))]
}

/// [`density`] at the 16 samples of the plan (`super::SAMPLES_MIDDLE`) for the eight lanes'
/// coefficients `a`, two samples per vector of sixteen lanes: the same operations, lane by
/// lane, so the same numbers, but half the square roots and divisions, which take as long
/// on sixteen lanes as on eight on the processors this is for (on a 2-core AMD EPYC of
/// family 26, 1.25 ns per `vsqrtps` and 0.70 per `vdivps` either way, in a throwaway loop of
/// eight independent chains). One reciprocal for the two quotients, or a fourth root by
/// Newton's steps from the bits (products only) for the two square roots, took longer in
/// a probe alternating them over 125 blocks (7.56-7.70 us as written; one reciprocal
/// 7.70-7.94; one and two Newton steps 9.40-9.67 and 11.42-11.76).
#[inline]
#[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
fn densities_wide(a: &[__m256; 6], along: [__m256; 2]) -> [__m256; 16] {
    let wide = |v: __m256| {
        let d = _mm256_castps_pd(v);
        _mm512_castpd_ps(_mm512_insertf64x4::<1>(_mm512_castpd256_pd512(d), d))
    };
    let [a0x, a0y, a1x, a1y, a2x, a2y] = a.map(wide);
    let [kappa, cap] = along.map(wide);
    let (add, mul) = (_mm512_add_ps, _mm512_mul_ps);
    let two = _mm512_set1_ps(2.0);
    let mut g = [_mm256_setzero_ps(); 16];
    for j in 0..8 {
        // Samples j (lanes 0-7) and j + 8 (lanes 8-15).
        let t = wide(_mm256_set1_ps(super::SAMPLES_MIDDLE[j]));
        let high = _mm256_castps_pd(_mm256_set1_ps(super::SAMPLES_MIDDLE[j + 8]));
        let t = _mm512_castpd_ps(_mm512_insertf64x4::<1>(_mm512_castps_pd(t), high));
        let d1 = |a0, a1, a2| add(a0, mul(add(a1, mul(a2, t)), t));
        let d2 = |a1, a2| add(a1, mul(mul(two, a2), t));
        let (d1x, d1y) = (d1(a0x, a1x, a2x), d1(a0y, a1y, a2y));
        let (d2x, d2y) = (d2(a1x, a2x), d2(a1y, a2y));
        let s2 = add(mul(d1x, d1x), mul(d1y, d1y));
        let x = _mm512_sub_ps(mul(d1x, d2y), mul(d1y, d2x));
        let s2 = _mm512_max_ps(s2, _mm512_set1_ps(f32::MIN_POSITIVE));
        let r = _mm512_sqrt_ps(_mm512_sqrt_ps(_mm512_div_ps(mul(x, x), s2)));
        let dt = add(mul(d1x, d2x), mul(d1y, d2y));
        let q = _mm512_div_ps(_mm512_abs_ps(dt), s2);
        let q = mul(_mm512_min_ps(q, _mm512_set1_ps(1e30)), kappa);
        let bend = mul(_mm512_set1_ps(super::ALONG_BEND), r);
        let r = _mm512_max_ps(r, _mm512_min_ps(_mm512_min_ps(q, cap), bend));
        let r = _mm512_castps_pd(r);
        g[j] = _mm256_castpd_ps(_mm512_castpd512_pd256(r));
        g[j + 8] = _mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(r));
    }
    g
}

/// The pieces per unit of the densities' sum at `tolerance`, but for the root of the
/// plan's scale ([`Plan::root`]): [`PLAN_FACTOR`] over the bins and `sqrt(8 tol)`.
#[inline(always)]
fn count_scale(tolerance: f64) -> f64 {
    PLAN_FACTOR / (BINS as f64 * (8.0 * tolerance).sqrt())
}

/// The 16-bin plan of a plane cubic in vectors: the densities of the bins (`g`, bins 0-7
/// and 8-15), the sums before each bin (`cum`), and their total.
struct Plan {
    g: [__m256; 2],
    cum: [__m256; 2],
    total: f32,
    /// The root of the scale the densities are divided by (see [`super::densities`]).
    root: f64,
}

impl Plan {
    /// The plan of `pw` (`V::DIM == 2`), or `None` where its derivatives have no size or
    /// one whose inverse overflows. The densities are [`super::densities`]' at the
    /// midpoints of the bins, bit for bit; the sums are added pairwise, then in fours, then
    /// the halves.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn new<V: Vector>(pw: &Power<V>, tolerance: f64) -> Option<Plan> {
        let [_, c1, c2, c3] = pw.c;
        // P' = c1 + b t + c t^2, P'' = b + 2 c t, divided by their largest coefficient.
        let (b, c) = (c2 * 2.0, c3 * 3.0);
        let m = c1.max_abs().max(b.max_abs()).max(c.max_abs());
        let inv = 1.0 / m;
        if !(m > 0.0 && inv.is_finite()) {
            return None;
        }
        let f = |v: V, k: usize| _mm256_set1_ps((v.coord(k) * inv) as f32);
        let a = [f(c1, 0), f(c1, 1), f(b, 0), f(b, 1), f(c, 0), f(c, 1)];
        let kappa = _mm256_set1_ps(super::along_scale(tolerance, m.sqrt()));
        let along = along_terms(&a, kappa);
        let density = |t: __m256| density(&a, along, t);
        let samples = &super::SAMPLES_MIDDLE;
        let half = |i: usize| core::array::from_fn(|l| samples[8 * i + l]);
        let g = [density(load8(&half(0))), density(load8(&half(1)))];
        // Running sums: `incl` up to and including each bin, `cum` before it.
        let incl_lo = scan8(g[0]);
        let last_lo = _mm256_permutevar8x32_ps(incl_lo, _mm256_set1_epi32(7));
        let incl_hi = _mm256_add_ps(scan8(g[1]), last_lo);
        let shift = _mm256_setr_epi32(7, 0, 1, 2, 3, 4, 5, 6);
        let before =
            |incl, first| _mm256_blend_ps::<1>(_mm256_permutevar8x32_ps(incl, shift), first);
        Some(Plan {
            g,
            cum: [
                before(incl_lo, _mm256_setzero_ps()),
                before(incl_hi, last_lo),
            ],
            total: lanes8(incl_hi)[7],
            root: m.sqrt(),
        })
    }

    /// The plan's number of pieces at `tolerance` (a whole number, not clamped):
    /// [`PLAN_FACTOR`] times the densities' integral over `sqrt(8 tol)`, as
    /// [`super::plan`] counts them.
    #[inline(always)]
    fn pieces(&self, tolerance: f64) -> f64 {
        (self.total as f64 * (count_scale(tolerance) * self.root)).ceil()
    }

    /// Places the cuts of `pieces` pieces (2 to [`BATCH`]) and proves the chords of the
    /// cubic `pw` between them, ending exactly at `end`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn finish<V: Vector>(
        &self,
        pieces: usize,
        pw: &Power<V>,
        end: V,
        tolerance: f64,
        out: &mut Vec<V>,
    ) {
        let mut t = [0.0; BATCH + 8];
        self.cuts(pieces, &mut t);
        // Room for the whole last group of four.
        out.reserve(pieces + 3);
        let tb = |g: usize| {
            let four: &[f32; 4] = t[4 * g..4 * g + 4].try_into().unwrap_or(&[1.0; 4]);
            // SAFETY: `four` is 4 readable, initialized f32 (16 bytes); the load is
            // unaligned.
            _mm256_cvtps_pd(unsafe { _mm_loadu_ps(four.as_ptr()) })
        };
        Kernel::new(pw, end, tolerance).run(pw, tb, pieces, tolerance, out);
    }

    /// Writes to `t` the parameters of nodes 1 to `pieces` (`pieces <= BATCH`): node
    /// `k < pieces` where the sums reach `k / pieces` of the total, in the bin that a binary
    /// search over the sums finds, linearly within it and clamped to it; node `pieces` and
    /// the ones past it at 1. Nondecreasing, as the sums are.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn cuts(&self, pieces: usize, t: &mut [f32; BATCH + 8]) {
        let [cum_lo, cum_hi] = self.cum;
        let gap = _mm256_set1_ps(self.total / pieces as f32);
        let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
        let last = _mm256_set1_ps(pieces as f32);
        let lane = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
        t.fill(1.0);
        for (v, chunk) in t.chunks_exact_mut(8).take(pieces.div_ceil(8)).enumerate() {
            let k = _mm256_add_ps(_mm256_set1_ps((8 * v + 1) as f32), lane);
            let y = _mm256_mul_ps(k, gap);
            // The last bin whose sum before it is at most y (bin 0's is 0).
            let mut j = _mm256_setzero_si256();
            for step in [8, 4, 2, 1] {
                let cand = _mm256_add_epi32(j, _mm256_set1_epi32(step));
                let take = _mm256_cmp_ps::<_CMP_LE_OQ>(lookup(cum_lo, cum_hi, cand), y);
                j = _mm256_blendv_epi8(j, cand, _mm256_castps_si256(take));
            }
            let start = lookup(cum_lo, cum_hi, j);
            let width = lookup(self.g[0], self.g[1], j);
            // Clamped to the bin (0/0 in a bin of no density is NaN, which max turns into 0).
            let frac = _mm256_div_ps(_mm256_sub_ps(y, start), width);
            let frac = _mm256_min_ps(_mm256_max_ps(frac, zero), one);
            let cut = _mm256_add_ps(_mm256_cvtepi32_ps(j), frac);
            let cut = _mm256_mul_ps(cut, _mm256_set1_ps(1.0 / BINS as f32));
            let cut = _mm256_blendv_ps(cut, one, _mm256_cmp_ps::<_CMP_GE_OQ>(k, last));
            chunk.copy_from_slice(&lanes8(cut));
        }
    }
}

/// Flattens the plane cubic `pw` (`V::DIM == 2`), ending exactly at `end`, into `out` as
/// [`super::flatten_cubic_planned`] does, where its 16-bin plan has 2 to [`BATCH`] pieces;
/// otherwise writes nothing and leaves the plan in `cum` ([`Outcome`]). For the magnitudes
/// that [`super::flatten_cubic_body`] lets through (`[1e-100, 1e100]`).
#[target_feature(enable = "avx2,fma")]
pub(super) fn flatten<V: Vector>(
    pw: &Power<V>,
    end: V,
    tolerance: f64,
    cum: &mut [f64; PLAN_SAMPLES + 1],
    out: &mut Vec<V>,
) -> Outcome {
    debug_assert_eq!(V::DIM, 2);
    let Some(plan) = Plan::new(pw, tolerance) else {
        return Outcome::Refused;
    };
    let pieces = plan.pieces(tolerance);
    if !(pieces >= 2.0 && pieces <= BATCH as f64) {
        // The plan for the portable code: the sums, and the pieces as `plan` counts them.
        let (lo, hi) = (lanes8(plan.cum[0]), lanes8(plan.cum[1]));
        for (c, &x) in cum.iter_mut().zip(lo.iter().chain(&hi)) {
            *c = x as f64;
        }
        cum[BINS] = plan.total as f64;
        return Outcome::Planned(piece_count(pieces));
    }
    plan.finish(pieces as usize, pw, end, tolerance, out);
    Outcome::Done
}

/// Flattens up to eight plane cubics (`V::DIM == 2`) into `out`, one after the other, each
/// as [`super::flatten_bezier`] flattens it, bit for bit; after each, `out.len()` goes to
/// `ends` where that is given. For a tolerance of at least `1e-200`.
///
/// The checks of [`super::flatten_bezier`] and [`super::flatten_cubic_planned`] (finite
/// points, their magnitude, the bound on the count), the power form and the 16-bin plan are
/// computed for the eight cubics at once, a cubic per lane, with the operations of the
/// one-cubic code in its order ([`density`], and [`scan8`]'s order of additions): a
/// [`Block`]. The cuts and the proof are then [`Plan::finish`]'s, cubic by cubic. A cubic
/// that the plane path does not take (2 to [`BATCH`] planned pieces) goes where
/// [`super::flatten_bezier`] sends it ([`Block::other`]).
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(super) fn flatten_block<V: Vector>(
    cubics: &[[V; 4]],
    tolerance: f64,
    out: &mut Vec<V>,
    ends: &mut Option<&mut Vec<usize>>,
) {
    let block = Block::new::<V, false>(cubics, tolerance);
    for (c, cubic) in cubics.iter().enumerate() {
        if block.take >> c & 1 == 1 {
            let [p0, p1, p2, p3] = *cubic;
            let pw = Power::new(&CubicBez::new(p0, p1, p2, p3));
            // A whole number from 2 to BATCH (the lane is taken).
            let pieces = super::whole_index(block.pieces[c]);
            block.plan(c).finish(pieces, &pw, p3, tolerance, out);
        } else {
            block.other(c, cubic, tolerance, out);
        }
        if let Some(e) = ends.as_deref_mut() {
            e.push(out.len());
        }
    }
}

/// The checks and 16-bin plans of up to eight plane cubics ([`flatten_block`]), a cubic
/// per lane.
pub(super) struct Block {
    /// The cubics whose points are all finite.
    finite: u32,
    /// The cubics that the plane path takes: [`Half::ok`], and 2 to [`BATCH`] pieces.
    pub(super) take: u32,
    /// Each cubic's planned pieces, a whole number (from 2 to [`BATCH`] where taken).
    pub(super) pieces: [f64; 8],
    /// Each cubic's total density.
    totals: [f32; 8],
    /// Each cubic's densities of bins 0-7 and 8-15, and the sums before them.
    g: [[__m256; 8]; 2],
    cum: [[__m256; 8]; 2],
    /// The power forms of the two halves' cubics ([`Half::power`]).
    pub(super) power: [[[__m256d; 2]; 5]; 2],
}

impl Block {
    /// The block of `cubics` (1 to 8 plane cubics) at `tolerance` (at least `1e-200`).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn new<V: Vector, const WIDE: bool>(cubics: &[[V; 4]], tolerance: f64) -> Block {
        debug_assert!(V::DIM == 2 && (1..=8).contains(&cubics.len()) && tolerance >= 1e-200);
        let n = cubics.len();
        // Lane `l` holds cubic `l` (`x0 y0 x1 y1 x2 y2 x3 y3`); past the block's end, its
        // last cubic again. DVec2 points are read in place (a copy written coordinate by
        // coordinate and read back in vectors waits for its stores); other points copied.
        let mut xy = [[0.0; 8]; 8];
        let points = core::any::TypeId::of::<V>() == core::any::TypeId::of::<DVec2>();
        let rows: [&[f64; 8]; 8] = if points {
            core::array::from_fn(|l| {
                let c = &cubics[l.min(n - 1)];
                // SAFETY: `V` is DVec2 (checked just above), a `#[repr(C)]` pair of f64, so
                // the four points of a cubic are 8 initialized f64 in order.
                unsafe { &*(c as *const [V; 4]).cast::<[f64; 8]>() }
            })
        } else {
            for (l, row) in xy.iter_mut().enumerate() {
                let c = &cubics[l.min(n - 1)];
                *row = core::array::from_fn(|i| c[i / 2].coord(i % 2));
            }
            core::array::from_fn(|l| &xy[l])
        };
        let halves = [half(&rows[..4], tolerance), half(&rows[4..], tolerance)];
        let ok = (halves[0].ok | halves[1].ok << 4) & ((1 << n) - 1);
        let zero = _mm256_setzero_ps();
        let mut block = Block {
            finite: halves[0].finite | halves[1].finite << 4,
            take: 0,
            pieces: [0.0; 8],
            totals: [0.0; 8],
            g: [[zero; 8]; 2],
            cum: [[zero; 8]; 2],
            power: [halves[0].power, halves[1].power],
        };
        if ok == 0 {
            // None planned here (too many pieces for the coarse plan, at small tolerances).
            return block;
        }
        let join = |i: usize| _mm256_set_m128(halves[1].a[i], halves[0].a[i]);
        let a: [__m256; 6] = core::array::from_fn(join);
        // The step-3 term's scale, `super::along_scale` a lane at a time.
        let root8 = _mm256_set1_pd((8.0 * tolerance).sqrt());
        let kappa = |h: &Half| {
            _mm256_cvtpd_ps(_mm256_min_pd(
                _mm256_div_pd(root8, h.root),
                _mm256_set1_pd(1e8),
            ))
        };
        let along = along_terms(&a, _mm256_set_m128(kappa(&halves[1]), kappa(&halves[0])));
        // The densities of the 16 bins, a cubic per lane, and their running sums in the
        // order of `Plan::new`'s: `scan8` over bins 0-7, then over bins 8-15 plus bin 7's.
        let g: [__m256; 16] = if WIDE {
            // SAFETY: `WIDE` only from `flatten_block_avx512`, which runs only where the
            // processor has AVX-512F and AVX-512VL (and AVX2 and FMA).
            unsafe { densities_wide(&a, along) }
        } else {
            core::array::from_fn(|j| density(&a, along, _mm256_set1_ps(super::SAMPLES_MIDDLE[j])))
        };
        let scan = |g: &[__m256]| -> [__m256; 8] {
            let x: [__m256; 8] = core::array::from_fn(|i| {
                _mm256_add_ps(g[i], if i % 4 == 0 { zero } else { g[i - 1] })
            });
            let y: [__m256; 8] = core::array::from_fn(|i| {
                _mm256_add_ps(x[i], if i % 4 < 2 { zero } else { x[i - 2] })
            });
            core::array::from_fn(|i| _mm256_add_ps(y[i], if i < 4 { zero } else { y[3] }))
        };
        let lo = scan(&g[..8]);
        let hi = scan(&g[8..]).map(|v| _mm256_add_ps(v, lo[7]));
        // The sums before each bin: 0, then the sums up to the bin before.
        let before_lo: [__m256; 8] =
            core::array::from_fn(|j| if j == 0 { zero } else { lo[j - 1] });
        let before_hi: [__m256; 8] =
            core::array::from_fn(|j| if j == 0 { lo[7] } else { hi[j - 1] });
        // The pieces as `Plan::pieces` counts them, and which cubics the plane path takes.
        block.totals = lanes8(hi[7]);
        let mut take = 0u32;
        let scale = count_scale(tolerance);
        for (h, half) in halves.iter().enumerate() {
            let four: &[f32; 4] = block.totals[4 * h..4 * h + 4]
                .try_into()
                .unwrap_or(&[0.0; 4]);
            // SAFETY: `four` is 4 readable, initialized f32 (16 bytes); the load is
            // unaligned.
            let t = unsafe { _mm_loadu_ps(four.as_ptr()) };
            let p =
                _mm256_round_pd::<{ _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC }>(_mm256_mul_pd(
                    _mm256_cvtps_pd(t),
                    _mm256_mul_pd(_mm256_set1_pd(scale), half.root),
                ));
            let fits = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GE_OQ>(p, _mm256_set1_pd(2.0)),
                _mm256_cmp_pd::<_CMP_LE_OQ>(p, _mm256_set1_pd(BATCH as f64)),
            );
            take |= (_mm256_movemask_pd(fits) as u32) << (4 * h);
            block.pieces[4 * h..4 * h + 4].copy_from_slice(&lanes4(p));
        }
        block.take = take & ok;
        block.g = [transpose8(&g[..8]), transpose8(&g[8..])];
        block.cum = [transpose8(&before_lo), transpose8(&before_hi)];
        block
    }

    /// The plan of cubic `c` (taken), for [`Plan::finish`].
    #[inline(always)]
    fn plan(&self, c: usize) -> Plan {
        Plan {
            g: [self.g[0][c], self.g[1][c]],
            cum: [self.cum[0][c], self.cum[1][c]],
            total: self.totals[c],
            root: 0.0,
        }
    }

    /// Cubic `c`'s densities and the sums before its bins (bins 0-7, then 8-15), and its
    /// total: its plan, for [`super::stream`].
    #[inline(always)]
    pub(super) fn table(&self, c: usize) -> ([__m256; 2], [__m256; 2], f32) {
        let plan = self.plan(c);
        (plan.g, plan.cum, plan.total)
    }

    /// Flattens cubic `c` of the block (`cubic`), which the plane path does not take, as
    /// [`super::flatten_bezier`] flattens it: through [`super::flatten_cubic_planned`]
    /// where it checks nothing more.
    #[inline(always)]
    pub(super) fn other<V: Vector>(
        &self,
        c: usize,
        cubic: &[V; 4],
        tolerance: f64,
        out: &mut Vec<V>,
    ) {
        if self.finite >> c & 1 == 1 {
            let [p0, p1, p2, p3] = *cubic;
            super::flatten_cubic_planned(&CubicBez::new(p0, p1, p2, p3), tolerance, out);
        } else {
            super::flatten_bezier(cubic, tolerance, out);
        }
    }
}

/// [`flatten_block`] compiled for AVX-512F and AVX-512VL as well (see
/// `super::flatten_cubic_avx512`), its planned cubics finished in one stream
/// ([`super::stream::finish`]): the same vertices, bit for bit.
#[target_feature(enable = "avx512f,avx512vl,avx2,fma,popcnt")]
pub(super) fn flatten_block_avx512<V: Vector>(
    cubics: &[[V; 4]],
    tolerance: f64,
    out: &mut Vec<V>,
    ends: &mut Option<&mut Vec<usize>>,
) {
    let points = (out as &mut dyn core::any::Any).downcast_mut::<Vec<DVec2>>();
    match points {
        Some(points) => {
            // SAFETY: `V` is DVec2 (`out` is a Vec<DVec2>), so the slices are the same.
            let cubics: &[[DVec2; 4]] =
                unsafe { core::slice::from_raw_parts(cubics.as_ptr().cast(), cubics.len()) };
            let block = Block::new::<DVec2, true>(cubics, tolerance);
            super::stream::finish(&block, cubics, tolerance, points, ends)
        }
        None => flatten_block(cubics, tolerance, out, ends),
    }
}

/// Four cubics of a block ([`flatten_block`]), a cubic per lane, in double precision.
struct Half {
    /// The lanes whose points are all finite.
    finite: u32,
    /// The lanes whose cubic the plane path takes, before the count of its pieces: finite
    /// points of magnitude 1e-100 to 1e100, the bound on the count (`upper`) at most 64,
    /// and derivatives of a size with a finite inverse.
    ok: u32,
    /// The derivative coefficients over their largest, in single precision (as
    /// [`density`] takes them).
    a: [__m128; 6],
    /// The root of the largest coefficient.
    root: __m256d,
    /// [`Power::new`]'s coefficients `c` (`[x, y]` each) and the end points, as the
    /// AVX-512 finish looks them up ([`super::stream`]).
    pub(super) power: [[__m256d; 2]; 5],
}

/// The checks, power form and plan coefficients of four cubics, a row of `xy` each
/// (`x0 y0 x1 y1 x2 y2 x3 y3`), with the one-cubic code's operations in its order:
/// [`super::flatten_bezier`]'s finiteness check, [`super::flatten_cubic_body`]'s magnitude
/// and `upper`, [`Power::new`], [`Plan::new`]'s scale.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn half(xy: &[&[f64; 8]], tolerance: f64) -> Half {
    debug_assert_eq!(xy.len(), 4);
    // The rows' halves (`x0 y0 x1 y1`, `x2 y2 x3 y3`) transposed, four by four: a coordinate
    // of a control point per vector.
    let row = |l: usize, i: usize| {
        let four: &[f64; 4] = xy[l][4 * i..4 * i + 4].try_into().unwrap_or(&[0.0; 4]);
        // SAFETY: `four` is 4 readable, initialized f64 (32 bytes); the load is unaligned.
        unsafe { _mm256_loadu_pd(four.as_ptr()) }
    };
    let quarter = |i: usize| {
        let (a, b, c, d) = (row(0, i), row(1, i), row(2, i), row(3, i));
        let (ab_lo, ab_hi) = (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b));
        let (cd_lo, cd_hi) = (_mm256_unpacklo_pd(c, d), _mm256_unpackhi_pd(c, d));
        [
            _mm256_permute2f128_pd::<0x20>(ab_lo, cd_lo),
            _mm256_permute2f128_pd::<0x20>(ab_hi, cd_hi),
            _mm256_permute2f128_pd::<0x31>(ab_lo, cd_lo),
            _mm256_permute2f128_pd::<0x31>(ab_hi, cd_hi),
        ]
    };
    let [x0, y0, x1, y1] = quarter(0);
    let [x2, y2, x3, y3] = quarter(1);
    let p = [[x0, y0], [x1, y1], [x2, y2], [x3, y3]];
    let sign = _mm256_set1_pd(-0.0);
    let abs = |v: __m256d| _mm256_andnot_pd(sign, v);
    let all = |f: &dyn Fn(__m256d) -> __m256d, vs: &[__m256d]| {
        vs.iter()
            .skip(1)
            .fold(f(vs[0]), |m, &v| _mm256_max_pd(m, f(v)))
    };
    let coords: [__m256d; 8] = core::array::from_fn(|i| p[i / 2][i % 2]);
    let finite = coords
        .iter()
        .fold(_mm256_castsi256_pd(_mm256_set1_epi64x(-1)), |m, &v| {
            _mm256_and_pd(
                m,
                _mm256_cmp_pd::<_CMP_LT_OQ>(abs(v), _mm256_set1_pd(f64::INFINITY)),
            )
        });
    let m = all(&abs, &coords);
    let sized = _mm256_and_pd(
        _mm256_cmp_pd::<_CMP_GE_OQ>(m, _mm256_set1_pd(1e-100)),
        _mm256_cmp_pd::<_CMP_LE_OQ>(m, _mm256_set1_pd(1e100)),
    );
    // Power::new, a coordinate at a time.
    let (three, two) = (_mm256_set1_pd(3.0), _mm256_set1_pd(2.0));
    let (sub, add, mul) = (_mm256_sub_pd, _mm256_add_pd, _mm256_mul_pd);
    let c1: [__m256d; 2] = core::array::from_fn(|d| mul(sub(p[1][d], p[0][d]), three));
    let c2: [__m256d; 2] =
        core::array::from_fn(|d| mul(add(sub(p[0][d], mul(p[1][d], two)), p[2][d]), three));
    let c3: [__m256d; 2] =
        core::array::from_fn(|d| add(sub(p[3][d], p[0][d]), mul(sub(p[1][d], p[2][d]), three)));
    let s0 = c2.map(|v| mul(v, two));
    let s1 = c3.map(|v| mul(v, _mm256_set1_pd(6.0)));
    // flatten_cubic_body's choice of the coarse plan (`coarse_limit`).
    let square = |v: [__m256d; 2]| add(mul(v[0], v[0]), mul(v[1], v[1]));
    let s2_max = _mm256_max_pd(square(s0), square([add(s0[0], s1[0]), add(s0[1], s1[1])]));
    let coarse =
        _mm256_cmp_pd::<_CMP_LE_OQ>(s2_max, _mm256_set1_pd(super::coarse_limit(tolerance)));
    // Plan::new's scale: the derivatives' largest coefficient and its inverse.
    let b = c2.map(|v| mul(v, two));
    let c = c3.map(|v| mul(v, three));
    let m = all(&abs, &[c1[0], c1[1], b[0], b[1], c[0], c[1]]);
    let inv = _mm256_div_pd(_mm256_set1_pd(1.0), m);
    let scaled = _mm256_and_pd(
        _mm256_cmp_pd::<_CMP_GT_OQ>(m, _mm256_setzero_pd()),
        _mm256_cmp_pd::<_CMP_LT_OQ>(inv, _mm256_set1_pd(f64::INFINITY)),
    );
    let ok = _mm256_and_pd(_mm256_and_pd(finite, sized), _mm256_and_pd(coarse, scaled));
    let f = |v: __m256d| _mm256_cvtpd_ps(mul(v, inv));
    Half {
        finite: _mm256_movemask_pd(finite) as u32,
        ok: _mm256_movemask_pd(ok) as u32,
        a: [f(c1[0]), f(c1[1]), f(b[0]), f(b[1]), f(c[0]), f(c[1])],
        root: _mm256_sqrt_pd(m),
        power: [p[0], c1, c2, c3, p[3]],
    }
}

/// The transpose of eight rows of eight f32 lanes: lane `j` of row `i` to lane `i` of row
/// `j` (pairs, then fours, then halves).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn transpose8(r: &[__m256]) -> [__m256; 8] {
    debug_assert_eq!(r.len(), 8);
    let t: [__m256; 8] = core::array::from_fn(|i| {
        let (a, b) = (r[i / 2 * 2], r[i / 2 * 2 + 1]);
        if i % 2 == 0 {
            _mm256_unpacklo_ps(a, b)
        } else {
            _mm256_unpackhi_ps(a, b)
        }
    });
    // Rows 0-3 (then 4-7) of columns k and k + 4 in u[k] (u[k + 4]).
    let u: [__m256; 8] = core::array::from_fn(|i| {
        let (q, k) = (i / 4, i % 4);
        let (a, b) = (t[4 * q + k / 2], t[4 * q + 2 + k / 2]);
        if k % 2 == 0 {
            _mm256_shuffle_ps::<0x44>(a, b)
        } else {
            _mm256_shuffle_ps::<0xEE>(a, b)
        }
    });
    core::array::from_fn(|j| {
        let (k, high) = (j % 4, j >= 4);
        if high {
            _mm256_permute2f128_ps::<0x31>(u[k], u[4 + k])
        } else {
            _mm256_permute2f128_ps::<0x20>(u[k], u[4 + k])
        }
    })
}

/// Appends the points `(xs[i], ys[i])` to `out`, four at a time: two vector loads, an
/// interleave and two vector stores, where building the points one by one took about
/// twice the instructions (see the batches' [`super::Batch::flush`]).
///
/// # Safety
///
/// The processor must have AVX2. Not compiled for it itself, so that it inlines into its
/// caller, which is.
#[inline(always)]
pub(super) unsafe fn append(xs: &[f64], ys: &[f64], out: &mut Vec<DVec2>) {
    let n = xs.len().min(ys.len());
    out.reserve(n);
    let len = out.len();
    let spare = &mut out.spare_capacity_mut()[..n];
    let dst = spare.as_mut_ptr().cast::<f64>();
    let mut i = 0;
    while i + 4 <= n {
        // SAFETY: the processor has AVX2 (the caller's promise). The loads read
        // `xs[i..i + 4]` and `ys[i..i + 4]`, in bounds as `i + 4 <= n`; the stores write
        // `spare[i..i + 4]`, in bounds too, whose points are `#[repr(C)]` pairs of f64
        // (glam's DVec2), so 8 f64 from `dst + 2 i`.
        unsafe {
            let x = _mm256_loadu_pd(xs.as_ptr().add(i));
            let y = _mm256_loadu_pd(ys.as_ptr().add(i));
            let (lo, hi) = (_mm256_unpacklo_pd(x, y), _mm256_unpackhi_pd(x, y));
            _mm256_storeu_pd(dst.add(2 * i), _mm256_permute2f128_pd::<0x20>(lo, hi));
            _mm256_storeu_pd(dst.add(2 * i + 4), _mm256_permute2f128_pd::<0x31>(lo, hi));
        }
        i += 4;
    }
    for (slot, (&x, &y)) in spare.iter_mut().zip(xs.iter().zip(ys)).skip(i) {
        slot.write(DVec2::new(x, y));
    }
    // SAFETY: the `n` points past `len` are written (the capacity reserved above).
    unsafe { out.set_len(len + n) };
}

/// What [`flatten`] did.
pub(super) enum Outcome {
    /// The curve is flattened.
    Done,
    /// Only planned: `cum[..=16]` holds the 16-bin plan's sums, for this many pieces.
    Planned(usize),
    /// Nothing: the derivatives have no size, or one whose inverse overflows.
    Refused,
}

/// The chords of a plane cubic, four at a time: its coefficients and the bound's constants
/// in vectors, and the last node proven (in lane 3 of `rotate`d vectors), where the next
/// group's first chord starts.
struct Kernel {
    cx: [__m256d; 4],
    cy: [__m256d; 4],
    s: [__m256d; 4],
    end: [__m256d; 2],
    room: __m256d,
    prev: [__m256d; 3],
}

impl Kernel {
    /// The kernel of `pw`, ending at `end`, at its start.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn new<V: Vector>(pw: &Power<V>, end: V, tolerance: f64) -> Kernel {
        let splat = |v: V, k: usize| _mm256_set1_pd(v.coord(k));
        let c = pw.c;
        Kernel {
            cx: core::array::from_fn(|i| splat(c[i], 0)),
            cy: core::array::from_fn(|i| splat(c[i], 1)),
            s: [
                splat(pw.s[0], 0),
                splat(pw.s[0], 1),
                splat(pw.s[1], 0),
                splat(pw.s[1], 1),
            ],
            end: [splat(end, 0), splat(end, 1)],
            room: _mm256_set1_pd(tolerance * tolerance),
            prev: [
                rotate(_mm256_setzero_pd()),
                rotate(splat(c[0], 0)),
                rotate(splat(c[0], 1)),
            ],
        }
    }

    /// Proves and emits the chords to nodes `1..=nodes` from the start, whose parameters
    /// `tb(g)` gives four at a time (group `g`: nodes `4g + 1` to `4g + 4`); node `nodes` is
    /// the end point, exactly, and lanes past it are ignored. The nodes are evaluated by
    /// Horner's rule with fused multiply-adds, and each chord is proven by
    /// [`super::chord_within`]'s bound in the form of [`Kernel::group`]; a chord not proven
    /// is [`halve`]d.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn run<V: Vector>(
        mut self,
        pw: &Power<V>,
        tb: impl Fn(usize) -> __m256d,
        nodes: usize,
        tolerance: f64,
        out: &mut Vec<V>,
    ) {
        debug_assert!(nodes >= 1);
        let groups = nodes.div_ceil(4);
        for g in 0..groups - 1 {
            self.group::<V, false>(pw, tb(g), 4, tolerance, out);
        }
        let last = nodes - 4 * (groups - 1);
        self.group::<V, true>(pw, tb(groups - 1), last, tolerance, out);
    }

    /// The chords to four nodes at parameters `tb` (`lanes` of them in the `LAST` group,
    /// whose node `lanes` is the end point; four in the others).
    ///
    /// The bound is [`super::plane_within`]'s, fused, in its order of operations, four
    /// chords at a time (`tests::fused_chord_within` is it chord by chord). Step 3 is checked
    /// in full here, not by the quick check of [`super::lean`] first as in the batches: on
    /// the flatten bench's cubics, the quick check leaves about 8 % of the chords to the full
    /// one at tolerance 0.1 (where the plans of 2 to [`BATCH`] pieces that come here are
    /// made), against 0.5 % at 0.001, and here that cost 4.7 % more time than it saved.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn group<V: Vector, const LAST: bool>(
        &mut self,
        pw: &Power<V>,
        tb: __m256d,
        lanes: usize,
        tolerance: f64,
        out: &mut Vec<V>,
    ) {
        let (add, sub, mul, fma) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, _mm256_fmadd_pd);
        let sign = _mm256_set1_pd(-0.0);
        let abs = |v: __m256d| _mm256_andnot_pd(sign, v);
        let horner = |c: &[__m256d; 4]| fma(fma(fma(c[3], tb, c[2]), tb, c[1]), tb, c[0]);
        let (mut pbx, mut pby) = (horner(&self.cx), horner(&self.cy));
        let valid = if LAST { (1u32 << lanes) - 1 } else { 0b1111 };
        if LAST {
            let index = _mm256_setr_pd(1.0, 2.0, 3.0, 4.0);
            let at_end = _mm256_cmp_pd::<_CMP_EQ_OQ>(index, _mm256_set1_pd(lanes as f64));
            pbx = _mm256_blendv_pd(pbx, self.end[0], at_end);
            pby = _mm256_blendv_pd(pby, self.end[1], at_end);
        }
        let [prev_t, prev_x, prev_y] = self.prev;
        let ta = before(prev_t, tb);
        let (pax, pay) = (before(prev_x, pbx), before(prev_y, pby));
        self.prev = [rotate(tb), rotate(pbx), rotate(pby)];
        let [s0x, s0y, s1x, s1y] = self.s;
        let (dx, dy) = (sub(pbx, pax), sub(pby, pay));
        let dd = fma(dx, dx, mul(dy, dy));
        let h = sub(tb, ta);
        let h2 = mul(h, h);
        let cross = |sx, sy| _mm256_fmsub_pd(sx, dy, mul(sy, dx));
        let dot = |sx, sy| fma(sx, dx, mul(sy, dy));
        let (u, w) = (cross(s0x, s0y), cross(s1x, s1y));
        let (p, q) = (dot(s0x, s0y), dot(s1x, s1y));
        let sum = abs(fma(add(ta, tb), w, add(u, u)));
        let diff = abs(mul(h, w));
        let across = mul(
            h2,
            fma(
                sum,
                _mm256_set1_pd(0.0625),
                mul(_mm256_set1_pd(END_WEIGHT_SPREAD), diff),
            ),
        );
        let along = mul(h2, _mm256_max_pd(abs(fma(ta, q, p)), abs(fma(tb, q, p))));
        let room = mul(self.room, dd);
        let good = _mm256_and_pd(
            _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GE_OQ>(room, _mm256_set1_pd(f64::MIN_POSITIVE)),
                _mm256_cmp_pd::<_CMP_LE_OQ>(mul(across, across), room),
            ),
            _mm256_cmp_pd::<_CMP_LE_OQ>(along, add(dd, dd)),
        );
        let good = _mm256_movemask_pd(good) as u32;
        let (xs, ys) = (lanes4(pbx), lanes4(pby));
        let point = |l: usize| V::from_fn(|k| if k == 0 { xs[l] } else { ys[l] });
        if good & valid == valid {
            // All four points, a copy of fixed size; the ones past the end (only in the
            // last group) are cut off again.
            out.extend_from_slice(&[point(0), point(1), point(2), point(3)]);
            if LAST && valid != 0b1111 {
                out.truncate(out.len() + lanes - 4);
            }
            return;
        }
        // A chord not proven: the group chord by chord.
        let (tas, tbs, xas, yas) = (lanes4(ta), lanes4(tb), lanes4(pax), lanes4(pay));
        let node = |t: f64, p: V| Node {
            t,
            p,
            s: pw.s[0] + pw.s[1] * t,
        };
        for l in 0..lanes {
            if good >> l & 1 == 1 {
                out.push(point(l));
            } else {
                let a = node(tas[l], V::from_fn(|k| if k == 0 { xas[l] } else { yas[l] }));
                halve(pw, a, node(tbs[l], point(l)), tolerance, out);
            }
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::{BATCH, BINS, Kernel, Plan, flatten_block};
    use crate::bezier::CubicBez;
    use crate::measure::tests::{fused_chord_within, fused_point, reshape, rng};
    use crate::measure::{Node, Power, SAMPLES_MIDDLE, chord_within, densities, halve};
    use crate::vector::DVec2;

    /// Random control points in a square of side `size`: spread (`kind` 0 or more than 2),
    /// near a cusp (1: the inner points swapped over), or straight with the handles uneven
    /// or backwards (2).
    fn shape(s: &mut u64, size: f64, kind: usize) -> [DVec2; 4] {
        let mut p = [DVec2::ZERO; 4];
        for q in &mut p {
            *q = DVec2::new(rng(s) - 0.5, rng(s) - 0.5) * size;
        }
        reshape(&mut p, kind, s);
        p
    }

    /// Random plane cubics of every shape the flattener meets: spread points, points close
    /// together (cusps, loops), collinear points (straight, doubling back), at sizes from
    /// 1e-6 to 1e6.
    fn cubics(n: usize) -> Vec<Power<DVec2>> {
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        (0..n)
            .map(|i| {
                let size = 10f64.powi((i % 13) as i32 - 6);
                let p = shape(&mut s, size, i % 5);
                Power::new(&CubicBez::new(p[0], p[1], p[2], p[3]))
            })
            .collect()
    }

    /// Whether the processor has AVX2 and FMA, which the vector paths of `measure` need
    /// (they are not used, and not tested, without them).
    pub(in crate::measure) fn has_avx2() -> bool {
        let yes = std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma");
        if !yes {
            eprintln!("no AVX2 and FMA here: the vector paths are not used, and not tested");
        }
        yes
    }

    #[test]
    fn plan_densities_are_the_portable_ones_bit_for_bit() {
        if !has_avx2() {
            return;
        }
        let mut along = 0;
        for (i, pw) in cubics(5000).iter().enumerate() {
            // Tolerances from 1 to 1e-6 of the cubic's size.
            let tolerance = pw.c[1].length().max(1e-300) * 10f64.powi(-((i % 7) as i32));
            // SAFETY: AVX2 is present (checked above).
            let Some(plan) = (unsafe { Plan::new(pw, tolerance) }) else {
                continue;
            };
            let (lo, hi) = (super::lanes8(plan.g[0]), super::lanes8(plan.g[1]));
            let (portable, root) = densities::<_, 16, true>(pw, &SAMPLES_MIDDLE, tolerance);
            for (j, (&a, &b)) in lo.iter().chain(&hi).zip(&portable).enumerate() {
                assert_eq!(a.to_bits(), b.to_bits(), "bin {j}: {a} against {b}");
            }
            assert_eq!(plan.root, root);
            // The samples where the step-3 term decides.
            let (across, _) = densities::<_, 16, false>(pw, &SAMPLES_MIDDLE, tolerance);
            along += portable.iter().zip(&across).filter(|(a, b)| a != b).count();
        }
        assert!(along > 1000, "{along} samples decided by the step-3 term");
    }

    #[test]
    fn cuts_are_the_piecewise_linear_inverse_of_the_sums() {
        if !has_avx2() {
            return;
        }
        let mut checked = 0;
        for (i, pw) in cubics(5000).iter().enumerate() {
            // SAFETY: AVX2 is present (checked above).
            let Some(plan) = (unsafe { Plan::new(pw, 1.0) }) else {
                continue;
            };
            let g: Vec<f64> = (super::lanes8(plan.g[0]).iter())
                .chain(&super::lanes8(plan.g[1]))
                .map(|&x| x as f64)
                .collect();
            let total: f64 = g.iter().sum();
            if !(total > 0.0 && total.is_finite()) {
                continue;
            }
            let pieces = 2 + i % (BATCH - 1);
            // SAFETY: AVX2 is present (checked above).
            let mut t = [0.0; BATCH + 8];
            unsafe { plan.cuts(pieces, &mut t) };
            for k in 1..pieces {
                // The exact inverse, in double precision: the bin where the running sum
                // passes k / pieces of the total, linearly within it.
                let y = k as f64 * total / pieces as f64;
                let (mut j, mut before) = (0, 0.0);
                while j + 1 < BINS && before + g[j] <= y {
                    before += g[j];
                    j += 1;
                }
                let exact = (j as f64 + ((y - before) / g[j]).clamp(0.0, 1.0)) / BINS as f64;
                let got = t[k - 1] as f64;
                assert!(
                    (got - exact).abs() <= 1e-5,
                    "cubic {i}, cut {k} of {pieces}: {got} against {exact}"
                );
                assert!(
                    k == 1 || t[k - 1] >= t[k - 2],
                    "cubic {i}: cuts out of order"
                );
                checked += 1;
            }
            assert!(
                t[pieces - 1..].iter().all(|&x| x == 1.0),
                "cubic {i}: {t:?}"
            );
        }
        assert!(checked > 50_000, "{checked} cuts checked");
    }

    #[test]
    fn kernel_emits_the_chords_that_chord_within_proves() {
        if !has_avx2() {
            return;
        }
        let mut s = 7u64;
        let (mut chords, mut failed, mut agree) = (0, 0, 0);
        for (i, pw) in cubics(4000).iter().enumerate() {
            let end = pw.c.iter().fold(DVec2::ZERO, |a, &c| a + c) + DVec2::new(1e-9, 0.0);
            let nodes = 1 + i % BATCH;
            // Nodes at random parameters, in order, the last at 1.
            let mut t: Vec<f32> = (1..nodes).map(|_| rng(&mut s) as f32).collect();
            t.sort_by(f32::total_cmp);
            t.resize(BATCH + 8, 1.0);
            let tolerance = 10f64.powi((i % 9) as i32 - 8) * pw.c[1].length().max(1e-300);
            let mut got = Vec::new();
            let tb = |g: usize| {
                let four: [f64; 4] = core::array::from_fn(|l| t[4 * g + l] as f64);
                // SAFETY: AVX2 is present (checked above); `four` is 4 readable f64.
                unsafe { core::arch::x86_64::_mm256_loadu_pd(four.as_ptr()) }
            };
            // SAFETY: AVX2 is present (checked above).
            unsafe { Kernel::new(pw, end, tolerance).run(pw, tb, nodes, tolerance, &mut got) };
            // The same nodes, chord by chord, through the bound in the kernel's form, which
            // proves what the portable one proves.
            let mut want = Vec::new();
            let node = |t: f64, p: DVec2| Node {
                t,
                p,
                s: pw.s[0] + pw.s[1] * t,
            };
            let mut a = node(0.0, pw.c[0]);
            for k in 1..=nodes {
                let tb = t[k - 1] as f64;
                let b = node(tb, if k == nodes { end } else { fused_point(pw, tb) });
                chords += 1;
                let fused = fused_chord_within(pw, (a.t, a.p), (b.t, b.p), tolerance);
                agree += usize::from(fused == chord_within(&a, &b, tolerance));
                if fused {
                    want.push(b.p);
                } else {
                    failed += 1;
                    halve(pw, a, b, tolerance, &mut want);
                }
                a = b;
            }
            assert_eq!(
                got.len(),
                want.len(),
                "cubic {i}, {nodes} nodes at tol {tolerance}"
            );
            for (g, w) in got.iter().zip(&want) {
                assert_eq!(
                    (g.x.to_bits(), g.y.to_bits()),
                    (w.x.to_bits(), w.y.to_bits())
                );
            }
        }
        // Both ways of the kernel are taken: chords proven and chords halved.
        assert!(
            failed > 1000 && chords - failed > 10_000,
            "{failed} of {chords} failed"
        );
        // The kernel's form of the bound decides as chord_within does but for roundings.
        assert!(chords - agree <= chords / 1000, "{agree} of {chords} agree");
    }

    /// Blocks of 1 to 8 plane cubics as control points, of the shapes of `cubics`, each
    /// block of one size with one tolerance, from 1e-6 to 1 of that size; some cubics that
    /// the plane path refuses (a NaN, an infinity, a point), and some blocks beyond its
    /// magnitudes (1e110 and 1e-110 times, their tolerance too).
    fn blocks(n: usize) -> Vec<(Vec<[DVec2; 4]>, f64)> {
        let mut s = 0x0123_4567_89AB_CDEFu64;
        (0..n)
            .map(|b| {
                let size = 10f64.powi((b % 13) as i32 - 6);
                let k = match b % 11 {
                    3 => 1e110,
                    7 => 1e-110,
                    _ => 1.0,
                };
                let cubics = (0..1 + b % 8)
                    .map(|i| {
                        let mut p = shape(&mut s, size, (b + i) % 7);
                        match (b * 8 + i) % 97 {
                            3 => p[1].x = f64::NAN,
                            5 => p[2].y = f64::INFINITY,
                            13 => p = [p[0]; 4],
                            _ => {}
                        }
                        p.map(|q| q * k)
                    })
                    .collect();
                (cubics, size * 10f64.powf(-6.0 * rng(&mut s)) * k)
            })
            .collect()
    }

    #[test]
    fn the_avx512_build_of_a_block_is_the_avx2_build_bit_for_bit() {
        if !has_avx2() || !crate::measure::has_avx512() {
            eprintln!("no AVX-512 here: its build of the blocks is not used, and not tested");
            return;
        }
        let mut vertices = 0;
        for (b, (block, tolerance)) in blocks(1300).iter().enumerate() {
            let (mut wide, mut wide_ends) = (vec![DVec2::ZERO], vec![]);
            let (mut narrow, mut narrow_ends) = (vec![DVec2::ZERO], vec![]);
            // SAFETY: AVX2, FMA, AVX-512F and AVX-512VL are present (checked above); 1 to 8
            // plane cubics, tolerance at least 1e-200.
            unsafe {
                super::flatten_block_avx512(
                    block,
                    *tolerance,
                    &mut wide,
                    &mut Some(&mut wide_ends),
                );
                flatten_block(block, *tolerance, &mut narrow, &mut Some(&mut narrow_ends));
            }
            assert_eq!(wide_ends, narrow_ends, "block {b}");
            let bits = |v: &DVec2| (v.x.to_bits(), v.y.to_bits());
            assert!(
                wide.iter().map(bits).eq(narrow.iter().map(bits)),
                "block {b}: the builds differ"
            );
            vertices += wide.len();
        }
        assert!(vertices > 100_000, "{vertices} vertices compared");
        // Every way of the stream's proof is taken: groups all proven, groups whose chords
        // not proven are halved at once, and groups taken chord by chord.
        let taken = crate::measure::stream::TAKEN.with(|t| t.get());
        assert!(taken.iter().all(|&n| n > 100), "{taken:?}");
    }

    #[test]
    fn a_block_flattens_each_cubic_as_flatten_bezier_does() {
        if !has_avx2() {
            return;
        }
        let (mut planned, mut others) = (0, 0);
        for (b, (block, tolerance)) in blocks(1300).iter().enumerate() {
            let tolerance = *tolerance;
            let (mut got, mut ends) = (vec![DVec2::ZERO], vec![]);
            // SAFETY: AVX2 is present (checked above); 1 to 8 plane cubics, tolerance
            // at least 1e-200.
            unsafe { flatten_block(block, tolerance, &mut got, &mut Some(&mut ends)) };
            let mut want = vec![DVec2::ZERO];
            let mut want_ends = vec![];
            for c in block {
                crate::measure::flatten_bezier(c, tolerance, &mut want);
                want_ends.push(want.len());
                let pw = Power::new(&CubicBez::new(c[0], c[1], c[2], c[3]));
                // SAFETY: AVX2 is present (checked above).
                let plan = unsafe { Plan::new(&pw, tolerance) };
                match plan.map(|p| p.pieces(tolerance)) {
                    Some(k) if (2.0..=BATCH as f64).contains(&k) => planned += 1,
                    _ => others += 1,
                }
            }
            assert_eq!(ends, want_ends, "block {b}");
            assert_eq!(got.len(), want.len());
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!(
                    g.x.to_bits() == w.x.to_bits() && g.y.to_bits() == w.y.to_bits(),
                    "block {b}, vertex {k}: {g} against {w}"
                );
            }
        }
        // Both ways are taken: the block's plan, and flatten_bezier.
        assert!(
            planned > 1000 && others > 1000,
            "{planned} planned, {others} not"
        );
    }
}
