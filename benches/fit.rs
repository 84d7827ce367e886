//! Fitting a 20 000-point noisy polyline within 0.5 units, beside kurbo's fitters on the
//! same points at the same accuracy (`fit_to_bezpath_opt`, the optimizing one the fit issue
//! names, and the faster `fit_to_bezpath`); and fitting 10^6 points: the same wave, and a
//! generated spiral scan (tests/common/scan.rs) with free ends at 2x its noise.

#[path = "../tests/common/scan.rs"]
mod scan;

use batten::DVec3;
use batten::fit::{FitOptions, fit};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

/// The curve of tests/fit.rs: two sine waves over 1000 units, uniform noise of +-0.1.
fn noisy_wave(n: usize) -> Vec<DVec3> {
    // (The same noise sequence at any n.)
    let mut s = 0x1234567u64;
    let mut r = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 0.2 - 0.1
    };
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            let y = 100.0 * (t * std::f64::consts::TAU * 3.0).sin()
                + 30.0 * (t * std::f64::consts::TAU * 7.0).cos();
            DVec3::new(t * 1000.0 + r(), y + r(), 0.0)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let pts = noisy_wave(20_000);
    let tol = 0.5;
    let mut bp = kurbo::BezPath::new();
    bp.move_to((pts[0].x, pts[0].y));
    for p in &pts[1..] {
        bp.line_to((p.x, p.y));
    }
    let opts = FitOptions::default().with_tolerance(tol);
    let mut g = c.benchmark_group("fit 20000 noisy points");
    g.bench_function("batten", |b| {
        b.iter(|| fit(black_box(&pts), false, &opts).unwrap())
    });
    g.bench_function("kurbo fit_to_bezpath", |b| {
        b.iter(|| {
            let s =
                kurbo::simplify::SimplifyBezPath::new(black_box(&bp).elements().iter().copied());
            kurbo::fit_to_bezpath(&s, tol)
        })
    });
    // About ten seconds per call: the fewest samples criterion allows.
    g.sample_size(10).measurement_time(Duration::from_secs(1));
    g.bench_function("kurbo fit_to_bezpath_opt", |b| {
        b.iter(|| {
            let s =
                kurbo::simplify::SimplifyBezPath::new(black_box(&bp).elements().iter().copied());
            kurbo::fit_to_bezpath_opt(&s, tol)
        })
    });
    g.finish();

    let mut g = c.benchmark_group("fit 1000000 points");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    let wave = noisy_wave(1_000_000);
    g.bench_function("batten noisy wave", |b| {
        b.iter(|| fit(black_box(&wave), false, &opts).unwrap())
    });
    // The spiral is about 100 long: a density that gives 10^6 points at noise 0.2 %.
    let sigma = 0.002 * scan::SIZE;
    let length = scan::Shape::Spiral.sample(0.01).len() as f64 * 0.01;
    let spiral = scan::scan(scan::Shape::Spiral, 0.002, 1e6 * sigma / length, 2.0, 7);
    let sopts = FitOptions::default()
        .with_tolerance(spiral.tolerance)
        .with_free_ends(true);
    g.bench_function(
        format!("batten spiral scan {} points", spiral.points.len()),
        |b| b.iter(|| fit(black_box(&spiral.points), false, &sopts).unwrap()),
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
