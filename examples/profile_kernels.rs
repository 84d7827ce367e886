//! Fixed workloads for instruction-count profiles (`valgrind --tool=callgrind`), one per
//! argument: split-batten, split-lyon, split-kurbo (1e6 cubic splits), svg-batten,
//! svg-svgtypes (1 MB of path data), flatten (1000 cubics of [0, 100]^2 through
//! `flatten_cubics`, in `flatten_all`, 20 times, tolerance 0.001, or the one given after
//! it), flatten-lyon (the same with lyon_geom's `for_each_flattened`), flatten-mix (the arcs
//! and conics of the flatten mix bench, 5 times, tolerance 0.001 or the one given after
//! it). Counts are repeatable where timings are not.

use batten::{CubicBez, DVec2};
use std::hint::black_box;

#[path = "../benches/inputs/flatten.rs"]
#[allow(dead_code)]
mod inputs;

fn main() {
    let mut s: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let which = std::env::args().nth(1).unwrap_or_default();
    let tolerance = std::env::args()
        .nth(2)
        .and_then(|t| t.parse().ok())
        .unwrap_or(0.001);
    let cubics: Vec<[DVec2; 4]> = (0..1000)
        .map(|_| core::array::from_fn(|_| DVec2::new(next(), next())))
        .collect();
    let mut d = String::from("M10 10");
    while d.len() < 1_000_000 {
        d.push_str(&format!(
            " C{:.3} {:.3} {:.3} {:.3} {:.3} {:.3} l{:.3},{:.3} A20 30 0 0 1 {:.3} {:.3}",
            next() * 99.0,
            next() * 99.0,
            next() * 99.0,
            next() * 99.0,
            next() * 99.0,
            next() * 99.0,
            next() - 0.5,
            next() - 0.5,
            next() * 99.0,
            next() * 99.0
        ));
    }
    let mut acc = 0.0;
    match which.as_str() {
        "split-batten" => {
            for _ in 0..1000 {
                for c in &cubics {
                    let (a, b) = black_box(CubicBez { points: *c }).subdivide(black_box(0.37));
                    acc += a.points[3].x + b.points[1].y;
                }
            }
        }
        "split-lyon" => {
            for _ in 0..1000 {
                for c in &cubics {
                    let l = inputs::to_lyon(c);
                    let (a, b) = black_box(l).split(black_box(0.37));
                    acc += a.to.x + b.ctrl1.y;
                }
            }
        }
        "split-kurbo" => {
            use kurbo::ParamCurve;
            for _ in 0..1000 {
                for c in &cubics {
                    let p = |v: DVec2| kurbo::Point::new(v.x, v.y);
                    let k = kurbo::CubicBez::new(p(c[0]), p(c[1]), p(c[2]), p(c[3]));
                    let (a, b) = black_box(k).subdivide();
                    acc += a.p3.x + b.p1.y;
                }
            }
        }
        "flatten" => {
            let big: Vec<[DVec2; 4]> = cubics.iter().map(|c| c.map(|p| p * 100.0)).collect();
            let mut out = Vec::with_capacity(1 << 20);
            for _ in 0..20 {
                out.clear();
                flatten_all(&big, tolerance, &mut out);
                acc += out.len() as f64;
            }
        }
        "flatten-lyon" => {
            let big: Vec<[DVec2; 4]> = cubics.iter().map(|c| c.map(|p| p * 100.0)).collect();
            let mut out: Vec<lyon_geom::Point<f64>> = Vec::with_capacity(1 << 21);
            for _ in 0..20 {
                out.clear();
                for c in &big {
                    let l = inputs::to_lyon(c);
                    l.for_each_flattened(tolerance, &mut |s: &lyon_geom::LineSegment<f64>| {
                        out.push(s.to)
                    });
                }
                acc += out.len() as f64;
            }
        }
        "flatten-mix" => {
            let mix = inputs::mix();
            for _ in 0..5 {
                acc += flatten_mix(&mix, tolerance) as f64;
            }
        }
        "svg-batten" => acc += batten::io::svg::path_data::parse_raw(black_box(&d)).0.len() as f64,
        "svg-svgtypes" => {
            acc += svgtypes::PathParser::from(black_box(d.as_str()))
                .filter(|s| s.is_ok())
                .count() as f64
        }
        _ => eprintln!(
            "usage: profile_kernels split-batten|split-lyon|split-kurbo|svg-batten|svg-svgtypes|flatten|flatten-lyon|flatten-mix"
        ),
    }
    println!("{acc}");
}

/// The arcs and conics of the mix, flattened (a function of its own, so that a profile can
/// count it alone: `--toggle-collect='*flatten_mix*'`).
#[inline(never)]
fn flatten_mix(mix: &inputs::Mix, tolerance: f64) -> usize {
    let mut out = Vec::with_capacity(1 << 20);
    let mut out3 = Vec::with_capacity(1 << 20);
    for a in &mix.batten_arcs {
        batten::measure::flatten(a, tolerance, &mut out3);
    }
    for q in &mix.conics {
        batten::measure::flatten(q, tolerance, &mut out);
    }
    out.len() + out3.len()
}

/// The batten side of the flatten workload, a function of its own so that callgrind can
/// count it (`--toggle-collect='*flatten_all*'`) whatever is inlined into it.
#[inline(never)]
fn flatten_all(cubics: &[[DVec2; 4]], tolerance: f64, out: &mut Vec<DVec2>) {
    batten::measure::flatten_cubics(cubics, tolerance, out, None);
}
