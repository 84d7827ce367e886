//! Basis conversion in batches, beside the copy of the same bytes (the floor: no conversion
//! can touch less memory), and spline-level Catmull-Rom to Bezier. kurbo and lyon have no
//! basis conversion, so the floor is the peer here.

use batten::spline::{CatmullRom, Parameterization};
use batten::{Basis, Conversion, DVec2, DVec3, Vector};
use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

/// Deterministic pseudo-random segments (xorshift), identical on every run.
fn segments<V: Vector>(n: usize) -> Vec<[V; 4]> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 1000.0
    };
    (0..n)
        .map(|_| core::array::from_fn(|_| V::from_fn(|_| next())))
        .collect()
}

fn batch<V: Vector>(c: &mut Criterion, label: &str, n: usize) {
    let src: Vec<[V; 4]> = segments(n);
    let mut group = c.benchmark_group(format!("convert {label}"));
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(10);
    let mut dst = src.clone();
    group.bench_function("copy floor", |b| {
        b.iter(|| dst.copy_from_slice(black_box(&src)))
    });
    let h2b = Conversion::new(&Basis::Hermite, &Basis::Bezier);
    group.bench_function("hermite to bezier, slice to slice", |b| {
        b.iter(|| h2b.apply_slice(black_box(&src), &mut dst))
    });
    for (name, from, to) in [
        ("hermite to bezier, in place", Basis::Hermite, Basis::Bezier),
        (
            "catmull-rom to bezier, in place",
            Basis::CatmullRom,
            Basis::Bezier,
        ),
        (
            "bezier to monomial, in place",
            Basis::Bezier,
            Basis::Monomial,
        ),
    ] {
        let conv = Conversion::new(&from, &to);
        group.bench_function(name, |b| {
            b.iter_batched_ref(
                || src.clone(),
                |segs| conv.apply_in_place(segs),
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

fn conversions(c: &mut Criterion) {
    batch::<DVec2>(c, "1e6 DVec2", 1_000_000);
    batch::<DVec3>(c, "1e6 DVec3", 1_000_000);
    batch::<DVec2>(c, "1e7 DVec2", 10_000_000);
    batch::<DVec3>(c, "1e7 DVec3", 10_000_000);
}

fn spline(c: &mut Criterion) {
    let n = 1_000_000;
    let mut s: u64 = 7;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let pts: Vec<DVec2> = (0..n)
        .map(|i| DVec2::new(i as f64 + next(), next() * 10.0))
        .collect();
    let mut group = c.benchmark_group("catmull-rom spline to bezier, 1e6 points");
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(10);
    for (name, p) in [
        ("uniform", Parameterization::Uniform),
        ("centripetal", Parameterization::Centripetal),
    ] {
        let cr = CatmullRom::new(pts.clone(), p).unwrap();
        group.bench_function(name, |b| b.iter(|| cr.to_bezier()));
    }
    group.finish();
}

criterion_group!(benches, conversions, spline);
criterion_main!(benches);
