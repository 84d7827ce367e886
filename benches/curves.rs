//! Curve kernels beside kurbo and lyon_geom on identical inputs: cubic split, batches of
//! splits, de Casteljau at higher degrees, evaluation, and flattening.

use batten::{Bezier, CubicBez, DVec2};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

/// Deterministic pseudo-random numbers in [0, 1) (xorshift64).
#[path = "inputs/flatten.rs"]
#[allow(dead_code)]
mod inputs;
use inputs::{Rng, cubics, to_lyon};

fn to_kurbo(c: &[DVec2; 4]) -> kurbo::CubicBez {
    let p = |v: DVec2| kurbo::Point::new(v.x, v.y);
    kurbo::CubicBez::new(p(c[0]), p(c[1]), p(c[2]), p(c[3]))
}

fn split(c: &mut Criterion) {
    let seg = cubics(1)[0];
    let (b, k, l) = (CubicBez { points: seg }, to_kurbo(&seg), to_lyon(&seg));
    let mut g = c.benchmark_group("cubic split at t");
    g.bench_function("batten subdivide(t)", |x| {
        x.iter(|| black_box(&b).subdivide(black_box(0.37)))
    });
    g.bench_function("lyon split(t)", |x| {
        x.iter(|| black_box(&l).split(black_box(0.37)))
    });
    g.bench_function("kurbo subsegment x2", |x| {
        x.iter(|| {
            use kurbo::ParamCurve;
            let k = black_box(&k);
            let t = black_box(0.37);
            (k.subsegment(0.0..t), k.subsegment(t..1.0))
        })
    });
    g.finish();
    let mut g = c.benchmark_group("cubic split at 0.5");
    g.bench_function("batten subdivide(0.5)", |x| {
        x.iter(|| black_box(&b).subdivide(black_box(0.5)))
    });
    g.bench_function("batten bisect", |x| x.iter(|| black_box(&b).bisect()));
    g.bench_function("lyon split(0.5)", |x| {
        x.iter(|| black_box(&l).split(black_box(0.5)))
    });
    g.bench_function("kurbo subdivide", |x| {
        x.iter(|| {
            use kurbo::ParamCurve;
            black_box(&k).subdivide()
        })
    });
    g.finish();

    let n = 1_000_000;
    let segs = cubics(n);
    let bs: Vec<CubicBez<DVec2>> = segs.iter().map(|s| CubicBez { points: *s }).collect();
    let ks: Vec<kurbo::CubicBez> = segs.iter().map(to_kurbo).collect();
    let ls: Vec<lyon_geom::CubicBezierSegment<f64>> = segs.iter().map(to_lyon).collect();
    let mut g = c.benchmark_group("split 1e6 cubics");
    g.throughput(Throughput::Elements(n as u64));
    g.sample_size(20);
    let mut out_b = vec![(bs[0], bs[0]); n];
    g.bench_function("batten", |x| {
        x.iter(|| {
            for (o, s) in out_b.iter_mut().zip(&bs) {
                *o = s.subdivide(0.37);
            }
        })
    });
    let mut out_l = vec![ls[0].split(0.5); n];
    g.bench_function("lyon", |x| {
        x.iter(|| {
            for (o, s) in out_l.iter_mut().zip(&ls) {
                *o = s.split(0.37);
            }
        })
    });
    let mut out_k = vec![(ks[0], ks[0]); n];
    g.bench_function("kurbo", |x| {
        x.iter(|| {
            use kurbo::ParamCurve;
            for (o, s) in out_k.iter_mut().zip(&ks) {
                *o = (s.subsegment(0.0..0.37), s.subsegment(0.37..1.0));
            }
        })
    });
    g.finish();
    black_box((&out_b, &out_l, &out_k));
}

fn de_casteljau(c: &mut Criterion) {
    let mut r = Rng(7);
    let mut g = c.benchmark_group("de Casteljau eval");
    for degree in [5usize, 7, 20] {
        let b = Bezier::new(
            (0..=degree)
                .map(|_| DVec2::new(r.next(), r.next()))
                .collect(),
        )
        .unwrap();
        g.bench_with_input(BenchmarkId::new("batten", degree), &b, |x, b| {
            x.iter(|| b.eval(black_box(0.37)))
        });
    }
    g.finish();
}

fn eval(c: &mut Criterion) {
    let seg = cubics(1)[0];
    let (b, k, l) = (CubicBez { points: seg }, to_kurbo(&seg), to_lyon(&seg));
    let mut g = c.benchmark_group("cubic eval");
    g.bench_function("batten", |x| x.iter(|| black_box(&b).eval(black_box(0.37))));
    g.bench_function("kurbo", |x| {
        x.iter(|| {
            use kurbo::ParamCurve;
            black_box(&k).eval(black_box(0.37))
        })
    });
    g.bench_function("lyon", |x| x.iter(|| black_box(&l).sample(black_box(0.37))));
    g.finish();
}

fn flatten(c: &mut Criterion) {
    let segs = cubics(1000);
    for tol in [0.1, 0.001] {
        let mut g = c.benchmark_group(format!("flatten 1000 cubics tol {tol}"));
        g.throughput(Throughput::Elements(segs.len() as u64));
        // Each function timed for 15 s after 1 s of warm-up (criterion's defaults: 5 s after
        // 3): on this shared machine the load comes and goes in stretches of a fraction of a
        // second to about twenty (`examples/flatten_series`), and the report sets batten's
        // median beside lyon's, measured in the next window. A median over 5 s can fall in a
        // loaded stretch while the next one falls in a quiet one; over 15 s each is more
        // likely to be the machine's usual state, though not sure to be: in session 33's
        // report batten's window at tol 0.001 read 574 us where the alternated rounds of the
        // same run (`examples/flatten_paired`) read 391.5.
        g.warm_up_time(Duration::from_secs(1));
        g.measurement_time(Duration::from_secs(15));
        let mut out: Vec<DVec2> = Vec::with_capacity(1 << 20);
        // The batched call, as a drawing's cubics are flattened (the call per cubic below).
        g.bench_function("batten", |x| {
            x.iter(|| {
                out.clear();
                batten::measure::flatten_cubics(&segs, tol, &mut out, None);
                out.len()
            })
        });
        // lyon next to batten's batched call, the pair whose ratio the report follows: on a
        // shared machine the load drifts from one function's stretch to the next, so the two
        // stretches follow each other, not three apart.
        let ls: Vec<lyon_geom::CubicBezierSegment<f64>> = segs.iter().map(to_lyon).collect();
        let mut lout: Vec<lyon_geom::Point<f64>> = Vec::with_capacity(1 << 20);
        g.bench_function("lyon", |x| {
            x.iter(|| {
                lout.clear();
                for s in &ls {
                    s.for_each_flattened(tol, &mut |seg: &lyon_geom::LineSegment<f64>| {
                        lout.push(seg.to)
                    });
                }
                lout.len()
            })
        });
        g.bench_function("batten per cubic", |x| {
            x.iter(|| {
                out.clear();
                for s in &segs {
                    batten::measure::flatten_bezier(s, tol, &mut out);
                }
                out.len()
            })
        });
        let ks: Vec<kurbo::CubicBez> = segs.iter().map(to_kurbo).collect();
        let mut kout: Vec<kurbo::PathEl> = Vec::with_capacity(1 << 20);
        g.bench_function("kurbo", |x| {
            x.iter(|| {
                kout.clear();
                for s in &ks {
                    let mut path = kurbo::BezPath::new();
                    path.move_to(s.p0);
                    path.curve_to(s.p1, s.p2, s.p3);
                    kurbo::flatten(path, tol, |el| kout.push(el));
                }
                kout.len()
            })
        });
        g.finish();
    }
}

/// A mix of 500 cubics, 250 elliptic arcs and 250 elliptic arcs as rational quadratics
/// (for the peers, which have no rational curves: the same arcs as their arc types).
fn flatten_mix(c: &mut Criterion) {
    let mix = inputs::mix();
    let (segs, arcs, barcs, conics) = (&mix.cubics, &mix.arcs, &mix.batten_arcs, &mix.conics);
    for tol in [0.1, 0.001] {
        let mut g = c.benchmark_group(format!("flatten mix tol {tol}"));
        g.throughput(Throughput::Elements(1000));
        let mut out: Vec<DVec2> = Vec::with_capacity(1 << 20);
        let mut out3: Vec<batten::DVec3> = Vec::with_capacity(1 << 20);
        g.bench_function("batten", |x| {
            x.iter(|| {
                out.clear();
                out3.clear();
                batten::measure::flatten_cubics(segs, tol, &mut out, None);
                for a in barcs {
                    batten::measure::flatten(a, tol, &mut out3);
                }
                for q in conics {
                    batten::measure::flatten(q, tol, &mut out);
                }
                out.len() + out3.len()
            })
        });
        let kurbo_arc = |&(c, rad, rot, start, sweep): &inputs::ArcParams| kurbo::Arc {
            center: kurbo::Point::new(c.x, c.y),
            radii: kurbo::Vec2::new(rad.x, rad.y),
            start_angle: start,
            sweep_angle: sweep,
            x_rotation: rot,
        };
        let (ks, ka): (Vec<kurbo::CubicBez>, Vec<kurbo::Arc>) = (
            segs.iter().map(to_kurbo).collect(),
            arcs.iter().map(kurbo_arc).collect(),
        );
        let mut kout: Vec<kurbo::PathEl> = Vec::with_capacity(1 << 20);
        g.bench_function("kurbo", |x| {
            x.iter(|| {
                use kurbo::Shape;
                kout.clear();
                for s in &ks {
                    let mut path = kurbo::BezPath::new();
                    path.move_to(s.p0);
                    path.curve_to(s.p1, s.p2, s.p3);
                    kurbo::flatten(path, tol, |el| kout.push(el));
                }
                for a in &ka {
                    // kurbo flattens an arc through its cubic approximation at tol / 10.
                    kurbo::flatten(a.path_elements(tol / 10.0), tol, |el| kout.push(el));
                }
                kout.len()
            })
        });
        let lyon_arc =
            |&(c, rad, rot, start, sweep): &(DVec2, DVec2, f64, f64, f64)| lyon_geom::Arc {
                center: lyon_geom::point(c.x, c.y),
                radii: lyon_geom::vector(rad.x, rad.y),
                start_angle: lyon_geom::Angle::radians(start),
                sweep_angle: lyon_geom::Angle::radians(sweep),
                x_rotation: lyon_geom::Angle::radians(rot),
            };
        let (ls, la): (
            Vec<lyon_geom::CubicBezierSegment<f64>>,
            Vec<lyon_geom::Arc<f64>>,
        ) = (
            segs.iter().map(to_lyon).collect(),
            arcs.iter().map(lyon_arc).collect(),
        );
        let mut lout: Vec<lyon_geom::Point<f64>> = Vec::with_capacity(1 << 20);
        g.bench_function("lyon", |x| {
            x.iter(|| {
                lout.clear();
                for s in &ls {
                    s.for_each_flattened(tol, &mut |seg: &lyon_geom::LineSegment<f64>| {
                        lout.push(seg.to)
                    });
                }
                for a in &la {
                    a.for_each_flattened(tol, &mut |seg: &lyon_geom::LineSegment<f64>| {
                        lout.push(seg.to)
                    });
                }
                lout.len()
            })
        });
        g.finish();
    }
}

/// Joint analysis (`continuity::analyze`) of a 10^6-joint polyline and cubic chain.
fn analyze(c: &mut Criterion) {
    use batten::{DVec3, Segment, Subpath, continuity};
    let n = 1_000_000;
    let pts: Vec<DVec3> = (0..=n)
        .map(|i| {
            let t = i as f64 * 0.001;
            DVec3::new(t, (t * 3.0).sin(), 0.0)
        })
        .collect();
    let poly = Subpath::new(
        pts.windows(2)
            .map(|w| Segment::Line([w[0], w[1]]))
            .collect(),
        false,
    );
    let cubic = Subpath::new(
        pts.windows(2)
            .map(|w| {
                let p = vec![w[0], w[0].lerp(w[1], 0.3), w[0].lerp(w[1], 0.7), w[1]];
                Segment::Bezier(Bezier::new(p).unwrap())
            })
            .collect(),
        false,
    );
    let tol = continuity::Tolerances::default();
    let mut g = c.benchmark_group("analyze 1e6 joints");
    g.throughput(Throughput::Elements(n as u64 - 1));
    g.sample_size(10);
    // Streamed (what `batten inspect` does: count the classes, keep nothing per joint) and
    // collected into a Vec of reports.
    let classes = |s: &Subpath| {
        let mut count = [0usize; 6];
        for r in continuity::joint_reports(s, &tol) {
            count[r.continuity as usize] += 1;
        }
        count
    };
    g.bench_function("batten polyline", |x| x.iter(|| classes(&poly)));
    g.bench_function("batten cubic chain", |x| x.iter(|| classes(&cubic)));
    g.bench_function("batten polyline, collected", |x| {
        x.iter(|| continuity::analyze(&poly, &tol).len())
    });
    g.finish();
}

criterion_group!(
    benches,
    split,
    de_casteljau,
    eval,
    flatten,
    flatten_mix,
    analyze
);
criterion_main!(benches);
