//! The AVX-512 finish of a block of plane cubics (`plane::flatten_block_avx512`): the cuts
//! of all the block's planned cubics written into one stream of nodes, sixteen per
//! instruction, and the chords between the nodes proven eight per instruction over the
//! whole stream, each node's cubic looked up in vectors that hold a coefficient of each of
//! the block's eight cubics. No loop runs over one cubic's chords, so the branches that
//! end such loops (a cubic's count of pieces is not predictable) are gone, and the proven
//! points are compressed into the output eight at a time. The chords not proven are halved
//! eight at a time too ([`Halves`]), and chord by chord only where a half is not proven.
//!
//! The numbers are `plane::Plan::finish`'s, lane by lane: the same cuts (the binary
//! search of `Plan::cuts` over the 16 sums, in single precision), the same nodes (Horner's
//! rule with fused multiply-adds, the ends exactly the cubic's end points) and the same
//! bound (`Kernel::group`'s), so the vertices are the AVX2 build's, bit for bit (the test
//! `the_avx512_build_of_a_block_is_the_avx2_build_bit_for_bit` compares them).
//!
//! The groups not proven (213 halved at once and 17 chord by chord of 1905 on the flatten
//! bench's cubics at tolerance 0.1) and the branch on them take about 18 % of the time: a
//! probe that emits every group as proven took 47.0 us against 57.5 (alternated in one
//! process). Not faster, measured so or in two builds alternated: a first pass proving
//! every group without a branch (44-45 us alone) and a second writing the points again from
//! the first group not proven (10 us more: moving points 5, halves 4-5); proving each group
//! a step ahead of its branch; the halving out of line; plain stores for groups all proven;
//! more planned pieces (`PLAN_FACTOR` 1.10: 82 groups halved, 15,558 segments, the same
//! time as 1.05 within the noise).
//!
//! Of the 52 us that the flatten bench's cubics take at tolerance 0.1 (in one process,
//! alternated; session 32), `Block::new` takes 12-14, the cuts 13-14 (their binary search 5),
//! the proof of the groups 15-17 and the groups not proven about 9. Not faster either: the
//! bin of a cut found by counting the sums below it (15 compares) in place of the search;
//! the gap of each cubic divided ahead, or a product by reciprocal widths in place of the
//! division; the stream's length in a local; the groups not proven handled by a cold
//! function outside the loop, with the output reserved ahead so that the loop holds no call
//! (8 % slower). On a machine whose other tenant loads this core, the proof slowed most
//! in session 32's probe (16 to 40 us, where lyon slows by about 1.2x); in session 33's
//! (150 s, rounds split by batten / lyon at 0.95) every phase stretched alike: the block
//! path up to the proof 29.7 to 40.2 us, the proof with every group emitted as proven 20.1
//! to 27.8, the groups not proven 10.9 to 15.8, lyon 67.3 to 79.5.
//!
//! Session 33, in one process (a temporary probe, best of 20 passes per variant per round,
//! alternated for 60 and 90 s): every group emitted as proven with no branch 62.1 and
//! 45.3 us in the two runs, the branch taken on the groups not proven but those emitted as
//! proven 61.4 and 50.6, with [`Halves::new`] computed too 65.8 and 53.7, all 68.3 and
//! 55.3. So the branch's mispredictions cost from nothing to 5.3 us with the machine's
//! state, the halves 3.1-4.4, their emission and the chords halved one by one 1.6-2.5.
//! Not faster: the stream stored sixteen lanes at a time at aligned positions, each 64
//! bytes written whole by one store (the nodes gathered in registers first), so that
//! every load of the proof is forwarded from one store: 53.4 against 51.4 us; two vectors
//! of cuts for every cubic of at most 32 pieces, so that the loop over them always runs
//! twice (the flatten bench's cubics flatten to 8-15 segments or to 16-23 about equally
//! often: 535 and 438 of them): 64.8 against 58.8; the coarse plan from its bins' edges
//! (17 samples, each bin the larger of its two, as the fine plan does) with 1.05, 1.02,
//! 1.00 and 0.98 times the integral: 15,894, 15,512, 15,366 and 16,084 segments against
//! 15,042, and no less time.

use super::plane::Block;
use super::{BATCH, Node, Power, halve};
use crate::bezier::CubicBez;
use crate::vector::DVec2;
use core::arch::x86_64::*;
use core::mem::MaybeUninit;

/// The most nodes in a stream: eight cubics of at most [`BATCH`] pieces, and room for the
/// writes past them (up to fifteen lanes from the last cubic's last node, then sixteen
/// lanes of filler).
const CAP: usize = 8 * BATCH + 32;

/// A node's code in the stream: its cubic (the block's lane) shifted by two, with these
/// bits. A cubic's start is not in the stream: its first node's chord starts there.
const FIRST: i32 = 1;
const END: i32 = 2;

/// The stream of a block: each node's parameter (in single precision, as the cuts are
/// computed) and code, `len` of them written.
struct Stream {
    t: MaybeUninit<[f32; CAP]>,
    code: MaybeUninit<[i32; CAP]>,
    len: usize,
}

/// The coefficients of the block's cubics, a cubic per lane: the power form
/// (`x = cx[0] + t (cx[1] + ...)`, whose second derivative is `s0 + s1 t` with
/// `s0 = 2 c2`, `s1 = 6 c3`) and the end points.
struct Tables {
    cx: [__m512d; 4],
    cy: [__m512d; 4],
    end: [__m512d; 2],
}

/// Flattens the block's cubics into `out`, each as
/// `plane::flatten_block` does, bit for bit; after each, `out.len()` goes to `ends` where
/// that is given. The planned cubics (`block.take`) go into the stream, which is proven
/// where a cubic that is not planned comes (which then goes to [`Block::other`]) and at the
/// end.
#[inline]
#[target_feature(enable = "avx512f,avx512vl,avx2,fma,popcnt")]
pub(super) fn finish(
    block: &Block,
    cubics: &[[DVec2; 4]],
    tolerance: f64,
    out: &mut Vec<DVec2>,
    ends: &mut Option<&mut Vec<usize>>,
) {
    let mut stream = Stream {
        t: MaybeUninit::uninit(),
        code: MaybeUninit::uninit(),
        len: 0,
    };
    let tables = Tables::new(block);
    for (c, cubic) in cubics.iter().enumerate() {
        if block.take >> c & 1 == 1 {
            stream.cuts(block, c);
            continue;
        }
        stream.prove(&tables, cubics, tolerance, out, ends);
        block.other(c, cubic, tolerance, out);
        if let Some(e) = ends.as_deref_mut() {
            e.push(out.len());
        }
    }
    stream.prove(&tables, cubics, tolerance, out, ends);
}

impl Tables {
    /// The tables of a block's cubics: the power forms of its two halves joined.
    #[inline]
    #[target_feature(enable = "avx512f,avx512vl,avx2,fma,popcnt")]
    fn new(block: &Block) -> Tables {
        let [lo, hi] = &block.power;
        let v = |i: usize, k: usize| {
            _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(lo[i][k]), hi[i][k])
        };
        Tables {
            cx: core::array::from_fn(|i| v(i, 0)),
            cy: core::array::from_fn(|i| v(i, 1)),
            end: [v(4, 0), v(4, 1)],
        }
    }
}

impl Stream {
    /// Appends the nodes of cubic `c` of the block (planned, 2 to [`BATCH`] pieces) but
    /// its start: the cuts of `Plan::cuts`, then its end (parameter 1), sixteen at a time.
    /// The first is marked [`FIRST`] (its chord starts at the cubic's start), the end
    /// [`END`].
    #[inline]
    #[target_feature(enable = "avx512f,avx512vl,avx2,fma,popcnt")]
    fn cuts(&mut self, block: &Block, c: usize) {
        let (g, cum, total) = block.table(c);
        let join = |h: [__m256; 2]| {
            _mm512_castpd_ps(_mm512_insertf64x4::<1>(
                _mm512_castpd256_pd512(_mm256_castps_pd(h[0])),
                _mm256_castps_pd(h[1]),
            ))
        };
        let (g, cum) = (join(g), join(cum));
        // A whole number from 2 to BATCH (the lane is taken).
        let pieces = super::whole_index(block.pieces[c]);
        let gap = _mm512_set1_ps(total / pieces as f32);
        let (zero, one) = (_mm512_setzero_ps(), _mm512_set1_ps(1.0));
        let last = _mm512_set1_ps(pieces as f32);
        // Node k (1 to pieces) in lane k - 1.
        let lane = _mm512_setr_ps(
            1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0,
        );
        let cubic = _mm512_set1_epi32((c as i32) << 2);
        let t = self.t.as_mut_ptr().cast::<f32>();
        let code = self.code.as_mut_ptr().cast::<i32>();
        for v in 0..pieces.div_ceil(16) {
            let k = _mm512_add_ps(_mm512_set1_ps((16 * v) as f32), lane);
            let y = _mm512_mul_ps(k, gap);
            // The last bin whose sum before it is at most y (bin 0's is 0).
            let mut j = _mm512_setzero_si512();
            for step in [8, 4, 2, 1] {
                let cand = _mm512_add_epi32(j, _mm512_set1_epi32(step));
                let take = _mm512_cmp_ps_mask::<_CMP_LE_OQ>(_mm512_permutexvar_ps(cand, cum), y);
                j = _mm512_mask_mov_epi32(j, take, cand);
            }
            let start = _mm512_permutexvar_ps(j, cum);
            let width = _mm512_permutexvar_ps(j, g);
            // Clamped to the bin (0/0 in a bin of no density is NaN, which max turns into 0).
            let frac = _mm512_div_ps(_mm512_sub_ps(y, start), width);
            let frac = _mm512_min_ps(_mm512_max_ps(frac, zero), one);
            let cut = _mm512_add_ps(_mm512_cvtepi32_ps(j), frac);
            let cut = _mm512_mul_ps(cut, _mm512_set1_ps(1.0 / 16.0));
            let at_end = _mm512_cmp_ps_mask::<_CMP_GE_OQ>(k, last);
            let cut = _mm512_mask_mov_ps(cut, at_end, one);
            // Node 1, in lane 0 of the first vector.
            let first = if v == 0 { 1 } else { 0 };
            let end = _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(k, last);
            let kind = _mm512_mask_mov_epi32(cubic, end, _mm512_set1_epi32((c as i32) << 2 | END));
            let kind =
                _mm512_mask_mov_epi32(kind, first, _mm512_set1_epi32((c as i32) << 2 | FIRST));
            let at = self.len + 16 * v;
            debug_assert!(at + 16 <= CAP);
            // SAFETY: `at + 16 <= CAP`: at most 7 cubics of at most `BATCH` nodes come
            // before this one's, whose writes end within 15 lanes past its nodes, and `CAP`
            // leaves room for 32 lanes past 8 cubics' nodes. The stores are unaligned.
            unsafe {
                _mm512_storeu_ps(t.add(at), cut);
                _mm512_storeu_si512(code.add(at).cast(), kind);
            }
        }
        self.len += pieces;
    }

    /// Proves and emits the chords between the nodes of the stream, eight at a time, and
    /// empties it. A node's chord runs from the node before it, a cubic's first node's
    /// ([`FIRST`]) from the cubic's start. The proven chords go out in runs ([`emit`]); a
    /// chord not proven is [`halve`]d, as in `Kernel::group`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512vl,avx2,fma,popcnt")]
    fn prove(
        &mut self,
        tables: &Tables,
        cubics: &[[DVec2; 4]],
        tolerance: f64,
        out: &mut Vec<DVec2>,
        ends: &mut Option<&mut Vec<usize>>,
    ) {
        let len = self.len;
        if len == 0 {
            return;
        }
        self.len = 0;
        let t = self.t.as_mut_ptr().cast::<f32>();
        let code = self.code.as_mut_ptr().cast::<i32>();
        // SAFETY: `len + 16 <= CAP` (see `cuts`); the stores are unaligned. Filler past the
        // nodes, so that every lane of the last group of eight is written.
        unsafe {
            _mm512_storeu_ps(t.add(len), _mm512_set1_ps(1.0));
            _mm512_storeu_si512(code.add(len).cast(), _mm512_set1_epi32(FIRST));
        }
        let (add, sub, mul, fma) = (_mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd, _mm512_fmadd_pd);
        let abs = |v: __m512d| _mm512_abs_pd(v);
        let room = _mm512_set1_pd(tolerance * tolerance);
        let zero = _mm512_setzero_pd();
        let (mut prev_t, mut prev_x, mut prev_y) = (zero, zero, zero);
        for g in 0..len.div_ceil(8) {
            // SAFETY: lanes `8 g` to `8 g + 7` are below `len + 16`, all written (the cuts,
            // then the filler); the loads are unaligned.
            let (tb, kind) = unsafe {
                (
                    _mm512_cvtps_pd(_mm256_loadu_ps(t.add(8 * g))),
                    _mm256_loadu_si256(code.add(8 * g).cast()),
                )
            };
            let idx = _mm512_cvtepi32_epi64(_mm256_srli_epi32::<2>(kind));
            let first = _mm256_test_epi32_mask(kind, _mm256_set1_epi32(FIRST));
            let end = _mm256_test_epi32_mask(kind, _mm256_set1_epi32(END));
            let valid = u8::MAX >> (8 - (len - 8 * g).min(8));
            let look = |v: __m512d| _mm512_permutexvar_pd(idx, v);
            let cx = tables.cx.map(look);
            let cy = tables.cy.map(look);
            let horner = |c: &[__m512d; 4]| fma(fma(fma(c[3], tb, c[2]), tb, c[1]), tb, c[0]);
            let pbx = _mm512_mask_mov_pd(horner(&cx), end, look(tables.end[0]));
            let pby = _mm512_mask_mov_pd(horner(&cy), end, look(tables.end[1]));
            // The node before each: the previous group's last, then this group's.
            let before = |prev: __m512d, v: __m512d| {
                _mm512_castsi512_pd(_mm512_alignr_epi64::<7>(
                    _mm512_castpd_si512(v),
                    _mm512_castpd_si512(prev),
                ))
            };
            // A cubic's first chord from its start: parameter 0, point `c0`.
            let ta = _mm512_mask_mov_pd(before(prev_t, tb), first, zero);
            let pax = _mm512_mask_mov_pd(before(prev_x, pbx), first, cx[0]);
            let pay = _mm512_mask_mov_pd(before(prev_y, pby), first, cy[0]);
            (prev_t, prev_x, prev_y) = (tb, pbx, pby);
            // S = s0 + s1 t, s0 = 2 c2 and s1 = 6 c3 as Power::new computes them, lane by
            // lane (four products where looking them up took four permutations: 1 % less
            // time at tolerance 0.1 on the flatten bench's cubics).
            let (two, six) = (_mm512_set1_pd(2.0), _mm512_set1_pd(6.0));
            let (s0x, s0y) = (mul(cx[2], two), mul(cy[2], two));
            let (s1x, s1y) = (mul(cx[3], six), mul(cy[3], six));
            let (dx, dy) = (sub(pbx, pax), sub(pby, pay));
            let dd = fma(dx, dx, mul(dy, dy));
            let h = sub(tb, ta);
            let h2 = mul(h, h);
            let cross = |sx, sy| _mm512_fmsub_pd(sx, dy, mul(sy, dx));
            let dot = |sx, sy| fma(sx, dx, mul(sy, dy));
            let (u, w) = (cross(s0x, s0y), cross(s1x, s1y));
            let (p, q) = (dot(s0x, s0y), dot(s1x, s1y));
            let sum = abs(fma(add(ta, tb), w, add(u, u)));
            let diff = abs(mul(h, w));
            let across = mul(
                h2,
                fma(
                    sum,
                    _mm512_set1_pd(0.0625),
                    mul(_mm512_set1_pd(super::END_WEIGHT_SPREAD), diff),
                ),
            );
            let along = mul(h2, _mm512_max_pd(abs(fma(ta, q, p)), abs(fma(tb, q, p))));
            let room = mul(room, dd);
            let good = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(room, _mm512_set1_pd(f64::MIN_POSITIVE))
                & _mm512_cmp_pd_mask::<_CMP_LE_OQ>(mul(across, across), room)
                & _mm512_cmp_pd_mask::<_CMP_LE_OQ>(along, add(dd, dd));
            let (ends_here, mut fails) = (valid & end, valid & !good);
            let run = |mask: u8, out: &mut Vec<DVec2>, ends: &mut Option<&mut Vec<usize>>| {
                emit(mask, pbx, pby, out);
                if let Some(e) = ends.as_deref_mut() {
                    let mut left = ends_here & mask;
                    let base = out.len() - mask.count_ones() as usize;
                    while left != 0 {
                        let l = left.trailing_zeros();
                        left &= left - 1;
                        e.push(base + (mask & (u8::MAX >> (7 - l))).count_ones() as usize);
                    }
                }
            };
            if fails == 0 {
                taken(0);
                run(valid, out, ends);
                continue;
            }
            // The chords not proven, halved as `halve` halves them, every lane at once: where
            // both halves of each are proven, the group goes out in one piece.
            let halves = Halves::new(
                &cx,
                &cy,
                [s0x, s0y, s1x, s1y],
                (ta, pax, pay),
                (tb, pbx, pby),
                tolerance,
            );
            if fails & !halves.proven == 0 {
                taken(1);
                halves.emit(fails & !halves.whole, valid, ends_here, out, ends);
                continue;
            }
            // The runs of proven chords, and between them each chord not proven, halved.
            taken(2);
            let lanes = |v: __m512d| {
                let mut a = [0.0; 8];
                // SAFETY: `a` is 8 writable f64 (64 bytes); the store is unaligned.
                unsafe { _mm512_storeu_pd(a.as_mut_ptr(), v) };
                a
            };
            let (tas, tbs, xas, yas, xbs, ybs) = (
                lanes(ta),
                lanes(tb),
                lanes(pax),
                lanes(pay),
                lanes(pbx),
                lanes(pby),
            );
            let mut cubic = [0i32; 8];
            // SAFETY: `cubic` is 8 writable i32 (32 bytes); the store is unaligned.
            unsafe { _mm256_storeu_si256(cubic.as_mut_ptr().cast(), _mm256_srli_epi32::<2>(kind)) };
            let mut left = valid;
            while fails != 0 {
                let l = fails.trailing_zeros() as usize;
                fails &= fails - 1;
                let below = (1u8 << l) - 1;
                run(left & below, out, ends);
                left &= !below & !(1 << l);
                let [p0, p1, p2, p3] = cubics[cubic[l] as usize];
                let pw = Power::new(&CubicBez::new(p0, p1, p2, p3));
                let node = |t: f64, x: f64, y: f64| Node {
                    t,
                    p: DVec2::new(x, y),
                    s: pw.s[0] + pw.s[1] * t,
                };
                let (a, b) = (node(tas[l], xas[l], yas[l]), node(tbs[l], xbs[l], ybs[l]));
                halve(&pw, a, b, tolerance, out);
                if let (true, Some(e)) = (ends_here >> l & 1 == 1, ends.as_deref_mut()) {
                    e.push(out.len());
                }
            }
            run(left, out, ends);
        }
    }
}

/// The halves of eight chords, each as [`halve`] computes them: the midpoint
/// (`pw.node((t_a + t_b) / 2)`) and [`super::chord_within`] on both halves, with their
/// operations in their order (no multiply-add fused), and the parametric bound on the
/// whole chord.
struct Halves {
    /// The midpoints.
    x: __m512d,
    y: __m512d,
    /// The chords' ends.
    bx: __m512d,
    by: __m512d,
    /// The lanes whose two halves [`super::chord_within`] proves.
    proven: u8,
    /// The lanes whose whole piece the parametric bound proves (its midpoint then left out).
    whole: u8,
}

impl Halves {
    /// The halves of the chords from `a` to `b` (parameters and points, a chord per lane)
    /// of the cubics whose power forms are `cx`, `cy` (the lanes' coefficients) with second
    /// derivative `s0 + s1 t` (`s`: `[s0x, s0y, s1x, s1y]`).
    #[inline]
    #[target_feature(enable = "avx512f,avx512vl,avx2,fma,popcnt")]
    fn new(
        cx: &[__m512d; 4],
        cy: &[__m512d; 4],
        s: [__m512d; 4],
        (ta, ax, ay): (__m512d, __m512d, __m512d),
        (tb, bx, by): (__m512d, __m512d, __m512d),
        tolerance: f64,
    ) -> Halves {
        let (add, sub, mul) = (_mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd);
        let abs = |v: __m512d| _mm512_abs_pd(v);
        let [s0x, s0y, s1x, s1y] = s;
        // Node::s: `s0 + s1 t`; Power::node: `c0 + (c1 + (c2 + c3 t) t) t`.
        let second = |t: __m512d| (add(s0x, mul(s1x, t)), add(s0y, mul(s1y, t)));
        let horner =
            |c: &[__m512d; 4], t| add(c[0], mul(add(c[1], mul(add(c[2], mul(c[3], t)), t)), t));
        let tm = mul(_mm512_set1_pd(0.5), add(ta, tb));
        let (mx, my) = (horner(cx, tm), horner(cy, tm));
        let (sa, sm, sb) = (second(ta), second(tm), second(tb));
        let tol2 = _mm512_set1_pd(tolerance * tolerance);
        // chord_within, in its order of operations.
        let within =
            |(ta, ax, ay, sa): (__m512d, __m512d, __m512d, (__m512d, __m512d)),
             (tb, bx, by, sb): (__m512d, __m512d, __m512d, (__m512d, __m512d))| {
                let (dx, dy) = (sub(bx, ax), sub(by, ay));
                let dd = add(mul(dx, dx), mul(dy, dy));
                let h = sub(tb, ta);
                let h2 = mul(h, h);
                let cross = |(sx, sy): (__m512d, __m512d)| sub(mul(sx, dy), mul(sy, dx));
                let dot = |(sx, sy): (__m512d, __m512d)| add(mul(sx, dx), mul(sy, dy));
                let (xa, xb) = (cross(sa), cross(sb));
                let bound = add(
                    mul(abs(add(xa, xb)), _mm512_set1_pd(0.0625)),
                    mul(_mm512_set1_pd(super::END_WEIGHT_SPREAD), abs(sub(xa, xb))),
                );
                let across = mul(h2, bound);
                let along = mul(h2, _mm512_max_pd(abs(dot(sa)), abs(dot(sb))));
                let room = mul(tol2, dd);
                _mm512_cmp_pd_mask::<_CMP_GE_OQ>(room, _mm512_set1_pd(f64::MIN_POSITIVE))
                    & _mm512_cmp_pd_mask::<_CMP_LE_OQ>(mul(across, across), room)
                    & _mm512_cmp_pd_mask::<_CMP_LE_OQ>(along, mul(_mm512_set1_pd(2.0), dd))
            };
        let proven =
            within((ta, ax, ay, sa), (tm, mx, my, sm)) & within((tm, mx, my, sm), (tb, bx, by, sb));
        let h = sub(tb, ta);
        let h2 = mul(h, h);
        let size = |(sx, sy): (__m512d, __m512d)| add(mul(sx, sx), mul(sy, sy));
        let bound = 64.0 * tolerance * tolerance;
        let whole = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(
            mul(mul(h2, h2), _mm512_max_pd(size(sa), size(sb))),
            _mm512_set1_pd(bound),
        ) & if bound >= f64::MIN_POSITIVE {
            u8::MAX
        } else {
            0
        };
        Halves {
            x: mx,
            y: my,
            bx,
            by,
            proven,
            whole,
        }
    }

    /// Appends the midpoints of the lanes of `mid` and the chords' ends of the lanes of
    /// `emit_mask`, lane by lane (a lane's midpoint before its end), and pushes to `ends` the
    /// length after the end of each lane of `end`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512vl,avx2,fma,popcnt")]
    fn emit(
        &self,
        mid: u8,
        emit_mask: u8,
        end: u8,
        out: &mut Vec<DVec2>,
        ends: &mut Option<&mut Vec<usize>>,
    ) {
        // Slot 2 l for lane l's midpoint, 2 l + 1 for its point.
        let spread = |m: u8| {
            let x = m as u32;
            let x = (x | x << 4) & 0x0F0F;
            let x = (x | x << 2) & 0x3333;
            (x | x << 1) & 0x5555
        };
        let slots = spread(mid) | spread(emit_mask) << 1;
        let (lo, hi) = (
            _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11),
            _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15),
        );
        let base = out.len();
        emit(
            slots as u8,
            _mm512_permutex2var_pd(self.x, lo, self.bx),
            _mm512_permutex2var_pd(self.y, lo, self.by),
            out,
        );
        emit(
            (slots >> 8) as u8,
            _mm512_permutex2var_pd(self.x, hi, self.bx),
            _mm512_permutex2var_pd(self.y, hi, self.by),
            out,
        );
        if let Some(e) = ends.as_deref_mut() {
            let mut left = end & emit_mask;
            while left != 0 {
                let l = left.trailing_zeros();
                left &= left - 1;
                e.push(base + (slots & (u32::MAX >> (30 - 2 * l))).count_ones() as usize);
            }
        }
    }
}

#[cfg(test)]
thread_local! {
    /// The groups of eight chords that [`Stream::prove`] emitted all proven (0), through
    /// [`Halves`] (1), and chord by chord (2), on this thread: for the tests, which check
    /// that they take every way.
    pub(super) static TAKEN: core::cell::Cell<[usize; 3]> = const { core::cell::Cell::new([0; 3]) };
}

/// Counts a group's way in `TAKEN` (in the tests; nothing otherwise).
#[inline(always)]
fn taken(_way: usize) {
    #[cfg(test)]
    TAKEN.with(|t| {
        let mut n = t.get();
        n[_way] += 1;
        t.set(n);
    });
}

/// Appends to `out` the points `(x, y)` of the lanes of `mask`, in order: the lanes
/// compressed together, interleaved into points, stored eight points at a time (the ones
/// past the mask's are written to spare capacity and not kept).
#[inline]
#[target_feature(enable = "avx512f,avx512vl,avx2,fma,popcnt")]
fn emit(mask: u8, x: __m512d, y: __m512d, out: &mut Vec<DVec2>) {
    out.reserve(8);
    let (xs, ys) = (
        _mm512_maskz_compress_pd(mask, x),
        _mm512_maskz_compress_pd(mask, y),
    );
    let (lo, hi) = (
        _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11),
        _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15),
    );
    let len = out.len();
    let dst = out.spare_capacity_mut().as_mut_ptr().cast::<f64>();
    // SAFETY: 8 points (16 f64) of spare capacity are reserved above, and DVec2 is a
    // `#[repr(C)]` pair of f64; the stores are unaligned. The first `mask.count_ones()`
    // points are the lanes', written.
    unsafe {
        _mm512_storeu_pd(dst, _mm512_permutex2var_pd(xs, lo, ys));
        _mm512_storeu_pd(dst.add(8), _mm512_permutex2var_pd(xs, hi, ys));
        out.set_len(len + mask.count_ones() as usize);
    }
}
