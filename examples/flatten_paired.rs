//! Flattening the flatten benches' 1000 cubics, batten (`flatten_cubics`, batched) and
//! lyon_geom (`for_each_flattened`) timed in alternation, round by round: each round runs
//! one pass of each untimed (to warm its code and buffers after the other's), then times
//! the mean of four passes of each, in an order that alternates, so that a change of load
//! on a shared machine falls on both alike. Prints, per tolerance, the rounds, the median
//! time of a pass of each, the median and quartiles of the per-round ratio batten / lyon,
//! and the best round of each and their ratio. `benches/report.sh`
//! prints these into BENCHMARKS.md beside criterion's rows, which time each flattener in
//! its own stretch of seconds (15 s each in the 1000-cubic groups).

use batten::DVec2;
use std::hint::black_box;
use std::time::Instant;

#[path = "../benches/inputs/flatten.rs"]
#[allow(dead_code)]
mod inputs;

fn median(v: &mut [f64]) -> f64 {
    quantile(v, 0.5)
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// batten's pass, as the criterion bench writes it; a function of its own, not inlined,
/// as lyon's.
#[inline(never)]
fn batten_flatten(cubics: &[[DVec2; 4]], tol: f64, out: &mut Vec<DVec2>) -> usize {
    out.clear();
    batten::measure::flatten_cubics(cubics, tol, out, None);
    out.len()
}

/// lyon's pass, as the criterion bench writes it. Inlined into the timing closure (as
/// batten's was), the ratio batten / lyon at tol 0.1 read 0.845x against 0.900x with this
/// function, in two runs of 300 rounds one after the other: the same code, placed
/// differently.
#[inline(never)]
fn lyon_flatten(
    ls: &[lyon_geom::CubicBezierSegment<f64>],
    tol: f64,
    lout: &mut Vec<lyon_geom::Point<f64>>,
) -> usize {
    lout.clear();
    for s in ls {
        s.for_each_flattened(tol, &mut |seg: &lyon_geom::LineSegment<f64>| {
            lout.push(seg.to)
        });
    }
    lout.len()
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|r| r.parse().ok())
        .unwrap_or(2_000);
    let cubics = inputs::cubics(1000);
    let lyon: Vec<_> = cubics.iter().map(inputs::to_lyon).collect();
    let mut out: Vec<DVec2> = Vec::with_capacity(1 << 20);
    let mut lout: Vec<lyon_geom::Point<f64>> = Vec::with_capacity(1 << 20);
    for tol in [0.1, 0.001] {
        // One untimed pass, then the mean of four timed ones.
        let timed = |pass: &mut dyn FnMut()| {
            pass();
            let t = Instant::now();
            for _ in 0..4 {
                pass();
            }
            t.elapsed().as_secs_f64() / 4.0
        };
        let mut batten_pass = || {
            timed(&mut || {
                black_box(batten_flatten(black_box(&cubics), tol, &mut out));
            })
        };
        let mut lyon_pass = || {
            timed(&mut || {
                black_box(lyon_flatten(black_box(&lyon), tol, &mut lout));
            })
        };
        // Warm-up, as criterion's.
        for _ in 0..rounds / 10 {
            batten_pass();
            lyon_pass();
        }
        let (mut b, mut l, mut r) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..rounds {
            let (tb, tl) = if k % 2 == 0 {
                let tb = batten_pass();
                (tb, lyon_pass())
            } else {
                let tl = lyon_pass();
                (batten_pass(), tl)
            };
            b.push(tb);
            l.push(tl);
            r.push(tb / tl);
        }
        let (bb, bl) = (quantile(&mut b, 0.0), quantile(&mut l, 0.0));
        println!(
            "| {tol} | {rounds} | {:.1} | {:.1} | {:.3}x | {:.3}x to {:.3}x | {:.1} | {:.1} | {:.3}x |",
            median(&mut b) * 1e6,
            median(&mut l) * 1e6,
            median(&mut r),
            quantile(&mut r, 0.25),
            quantile(&mut r, 0.75),
            bb * 1e6,
            bl * 1e6,
            bb / bl,
        );
    }
}
