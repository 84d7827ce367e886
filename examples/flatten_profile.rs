//! Flattens the benchmark's 1000 cubics 20 times at tolerance 0.001, for profiling with
//! `valgrind --tool=callgrind target/release/examples/flatten_profile`.
use batten::DVec2;
fn main() {
    let mut s: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let segs: Vec<[DVec2; 4]> = (0..1000)
        .map(|_| core::array::from_fn(|_| DVec2::new(next() * 100.0, next() * 100.0)))
        .collect();
    let mut out = Vec::with_capacity(1 << 20);
    let mut n = 0;
    for _ in 0..20 {
        out.clear();
        for s in &segs {
            batten::measure::flatten_bezier(s, 0.001, &mut out);
        }
        n += out.len();
    }
    println!("{n}");
}
