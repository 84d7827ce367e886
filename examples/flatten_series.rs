//! The machine's load over time, as the flatten benches feel it: every 0.1 s (plus the
//! timing), the best of 50 alternated passes of batten's `flatten_cubics` and of lyon_geom's
//! `for_each_flattened` over the flatten benches' 1000 cubics at tolerance 0.1, printed as
//! `seconds batten_us lyon_us batten/lyon`. On a shared machine the rows show how long its
//! loaded and quiet stretches last and what each does to the two flatteners, which is what
//! the length of the criterion windows in `benches/curves.rs` is chosen against.
//!
//! The load is not this machine's own: with this example pinned to one of its two CPUs
//! (`taskset -c 0`, 5-8 s per run) and a throwaway loop on the other (AVX-512
//! multiply-adds, scalar integer work, a 1 MB or a 64 MB buffer streamed, stores,
//! `pause`), the runs read 0-100 % of their rows loaded (batten / lyon above 0.95), and the
//! runs between them with nothing on the other CPU 4-87 % (session 33).
//!
//! `cargo run --release --example flatten_series [SECONDS]` (default 60).

use batten::DVec2;
use std::hint::black_box;
use std::time::{Duration, Instant};

#[path = "../benches/inputs/flatten.rs"]
#[allow(dead_code)]
mod inputs;

/// batten's pass, as the criterion bench writes it, in a function of its own.
#[inline(never)]
fn batten_flatten(cubics: &[[DVec2; 4]], out: &mut Vec<DVec2>) -> usize {
    out.clear();
    batten::measure::flatten_cubics(cubics, 0.1, out, None);
    out.len()
}

/// lyon's pass, as the criterion bench writes it, in a function of its own (inlined into
/// the loop below, it took twice as long here: its code placed differently).
#[inline(never)]
fn lyon_flatten(
    ls: &[lyon_geom::CubicBezierSegment<f64>],
    lout: &mut Vec<lyon_geom::Point<f64>>,
) -> usize {
    lout.clear();
    for s in ls {
        s.for_each_flattened(0.1, &mut |seg: &lyon_geom::LineSegment<f64>| {
            lout.push(seg.to)
        });
    }
    lout.len()
}

fn main() {
    let secs: f64 = std::env::args()
        .nth(1)
        .map_or(60.0, |a| a.parse().expect("SECONDS: a number"));
    let cubics = inputs::cubics(1000);
    let ls: Vec<lyon_geom::CubicBezierSegment<f64>> = cubics.iter().map(inputs::to_lyon).collect();
    let mut out: Vec<DVec2> = Vec::with_capacity(1 << 20);
    let mut lout: Vec<lyon_geom::Point<f64>> = Vec::with_capacity(1 << 20);
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < secs {
        let (mut batten, mut lyon) = (f64::MAX, f64::MAX);
        for _ in 0..50 {
            let t = Instant::now();
            black_box(batten_flatten(black_box(&cubics), &mut out));
            batten = batten.min(t.elapsed().as_secs_f64());
            let t = Instant::now();
            black_box(lyon_flatten(black_box(&ls), &mut lout));
            lyon = lyon.min(t.elapsed().as_secs_f64());
        }
        println!(
            "{:.2} {:.1} {:.1} {:.3}",
            start.elapsed().as_secs_f64(),
            batten * 1e6,
            lyon * 1e6,
            batten / lyon
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}
