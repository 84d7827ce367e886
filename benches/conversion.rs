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

/// B-splines (no Rust peer has them): conversion to Bezier pieces, knot insertion and
/// refinement, evaluation.
fn bsplines(c: &mut Criterion) {
    use batten::bspline::BSpline;
    let mut s: u64 = 11;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 100_000;
    let pts: Vec<DVec2> = (0..n)
        .map(|i| DVec2::new(i as f64 + next(), next() * 10.0))
        .collect();
    let weights: Vec<f64> = (0..n).map(|_| 0.5 + next()).collect();
    let cubic = BSpline::clamped_uniform(3, pts.clone(), None).unwrap();
    let nurbs = BSpline::clamped_uniform(3, pts.clone(), Some(weights)).unwrap();
    let quintic = BSpline::clamped_uniform(5, pts.clone(), None).unwrap();
    let mut group = c.benchmark_group("bspline 1e5 control points");
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(10);
    group.bench_function("cubic to bezier pieces", |b| {
        b.iter(|| cubic.bezier_pieces())
    });
    group.bench_function("cubic nurbs to rational pieces", |b| {
        b.iter(|| nurbs.rational_pieces())
    });
    group.bench_function("quintic to bezier pieces", |b| {
        b.iter(|| quintic.bezier_pieces())
    });
    let (lo, hi) = cubic.domain();
    group.bench_function("cubic insert one knot", |b| {
        b.iter(|| cubic.insert_knot(black_box(lo + (hi - lo) * 0.3712), 1))
    });
    group.finish();

    let mut group = c.benchmark_group("bspline eval 1e6 parameters");
    let m = 1_000_000;
    group.throughput(Throughput::Elements(m as u64));
    group.sample_size(10);
    let us: Vec<f64> = (0..m)
        .map(|i| lo + (hi - lo) * i as f64 / m as f64)
        .collect();
    group.bench_function("cubic", |b| {
        b.iter(|| {
            us.iter()
                .map(|u| cubic.eval(*u))
                .fold(DVec2::ZERO, |a, p| a + p)
        })
    });
    group.bench_function("cubic nurbs", |b| {
        b.iter(|| {
            us.iter()
                .map(|u| nurbs.eval(*u))
                .fold(DVec2::ZERO, |a, p| a + p)
        })
    });
    group.finish();

    let mut group = c.benchmark_group("bspline knot refinement");
    group.sample_size(10);
    let small = BSpline::clamped_uniform(3, pts[..1000].to_vec(), None).unwrap();
    let (a, z) = small.domain();
    let knots: Vec<f64> = (1..1000)
        .map(|i| a + (z - a) * (i as f64 + 0.5) / 1000.0)
        .collect();
    group.throughput(Throughput::Elements(knots.len() as u64));
    group.bench_function("1e3 knots into 1e3 control points", |b| {
        b.iter(|| small.refine(black_box(&knots)))
    });
    group.finish();
}

criterion_group!(benches, conversions, spline, bsplines);
criterion_main!(benches);
