//! Basis conversion and subdivision kernels. The peer comparisons (kurbo, lyon_geom) join
//! these groups with the benchmark issue; the copy floor is here from the start.

use batten::{Basis, Conversion, CubicBez, DVec2};
use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

/// Deterministic pseudo-random segments (xorshift), identical on every run.
fn segments(n: usize) -> Vec<[DVec2; 4]> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 1000.0
    };
    (0..n)
        .map(|_| core::array::from_fn(|_| DVec2::new(next(), next())))
        .collect()
}

fn batch_conversion(c: &mut Criterion) {
    let n = 1_000_000;
    let src = segments(n);
    let mut group = c.benchmark_group("batch conversion 1e6 DVec2");
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(20);
    let mut dst = vec![[DVec2::ZERO; 4]; n];
    group.bench_function("copy floor", |b| {
        b.iter(|| dst.copy_from_slice(black_box(&src)))
    });
    for (name, from) in [
        ("hermite to bezier", Basis::Hermite),
        ("catmull-rom to bezier", Basis::CatmullRom),
    ] {
        let conv = Conversion::new(&from, &Basis::Bezier);
        group.bench_function(format!("{name}, slice to slice"), |b| {
            b.iter(|| conv.apply_slice(black_box(&src), &mut dst))
        });
    }
    let conv = Conversion::new(&Basis::Bezier, &Basis::Monomial);
    group.bench_function("bezier to monomial, in place", |b| {
        b.iter_batched_ref(
            || src.clone(),
            |segs| conv.apply_in_place(segs),
            BatchSize::LargeInput,
        )
    });
    group.finish();
}

fn cubic_split(c: &mut Criterion) {
    let seg = segments(1)[0];
    let cubic = CubicBez { points: seg };
    c.bench_function("cubic subdivide at t", |b| {
        b.iter(|| black_box(&cubic).subdivide(black_box(0.37)))
    });
}

criterion_group!(benches, batch_conversion, cubic_split);
criterion_main!(benches);
