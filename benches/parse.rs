//! Parsing throughput: OBJ `v` and `curv` lines beside tobj, SVG path data beside svgtypes
//! and kurbo (every parser storing its segments in a `Vec`), and DXF beside the `dxf` crate,
//! on the same input.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::io::Cursor;

/// About `bytes` of OBJ text: vertices in runs of 1000 with one cubic Bezier curve over
/// each run (333 segments), deterministic.
fn obj_text(bytes: usize) -> String {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0
    };
    let mut out = String::with_capacity(bytes + 4096);
    let mut v = 0usize;
    while out.len() < bytes {
        let first = v + 1;
        for _ in 0..1000 {
            out.push_str(&format!("v {:.6} {:.6} {:.6}\n", next(), next(), next()));
            v += 1;
        }
        let idx: Vec<String> = (first..first + 1000).map(|i| i.to_string()).collect();
        let parm: Vec<String> = (0..=333).map(|i| i.to_string()).collect();
        out.push_str(&format!(
            "cstype bezier\ndeg 3\ncurv 0 333 {}\nparm u {}\nend\n",
            idx.join(" "),
            parm.join(" ")
        ));
    }
    out
}

fn obj(c: &mut Criterion) {
    let text = obj_text(50_000_000);
    let only_v: String = text
        .lines()
        .filter(|l| l.starts_with("v "))
        .flat_map(|l| [l, "\n"])
        .collect();
    let mut group = c.benchmark_group("obj read 50 MB");
    group.sample_size(10);
    group.throughput(Throughput::Bytes(text.len() as u64));
    group.bench_function("batten, v and curv lines", |b| {
        b.iter(|| batten::io::obj::read(black_box(&text)).map(|d| d.paths.len()))
    });
    group.throughput(Throughput::Bytes(only_v.len() as u64));
    group.bench_function("batten, v lines", |b| {
        b.iter(|| batten::io::obj::read(black_box(&only_v)).map(|d| d.paths.len()))
    });
    group.bench_function("tobj, v lines", |b| {
        b.iter(|| {
            let mut r = Cursor::new(black_box(only_v.as_bytes()));
            tobj::load_obj_buf(&mut r, &tobj::LoadOptions::default(), |_| {
                Ok((Vec::new(), Default::default()))
            })
            .map(|(m, _)| m.len())
        })
    });
    group.finish();
}

/// About `bytes` of path data with every command, relative and absolute, arcs included,
/// in compact and spaced forms.
fn path_data(bytes: usize) -> String {
    let mut s: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut out = String::with_capacity(bytes + 256);
    out.push_str("M10 10");
    while out.len() < bytes {
        let n = |r: &mut dyn FnMut() -> f64| format!("{:.3}", r() * 200.0 - 100.0);
        let k = (next() * 9.0) as usize;
        let piece = match k {
            0 => format!(" L{} {}", n(&mut next), n(&mut next)),
            1 => format!(" l{},{}", n(&mut next), n(&mut next)),
            2 => format!(" H{} v{}", n(&mut next), n(&mut next)),
            3 => format!(
                " C{} {} {} {} {} {}",
                n(&mut next),
                n(&mut next),
                n(&mut next),
                n(&mut next),
                n(&mut next),
                n(&mut next)
            ),
            4 => format!(
                " s{} {} {} {}",
                n(&mut next),
                n(&mut next),
                n(&mut next),
                n(&mut next)
            ),
            5 => format!(
                " Q{} {} {} {}",
                n(&mut next),
                n(&mut next),
                n(&mut next),
                n(&mut next)
            ),
            6 => format!(" t{} {}", n(&mut next), n(&mut next)),
            7 => format!(
                " A{:.1} {:.1} {:.0} {}{} {} {}",
                next() * 50.0 + 1.0,
                next() * 50.0 + 1.0,
                next() * 90.0,
                (next() > 0.5) as u8,
                (next() > 0.5) as u8,
                n(&mut next),
                n(&mut next)
            ),
            _ => " Z m5 5".to_string(),
        };
        out.push_str(&piece);
    }
    out
}

fn svg(c: &mut Criterion) {
    let d = path_data(10_000_000);
    let mut group = c.benchmark_group("svg path data 10 MB");
    group.sample_size(10);
    group.throughput(Throughput::Bytes(d.len() as u64));
    // Every parser stores what it reads: batten its `RawPath` (a byte per segment for the
    // command and flags, 8 per number), svgtypes its segments in a `Vec` (56 bytes each,
    // the size of its largest variant), kurbo its `BezPath` elements.
    group.bench_function("batten, raw segments", |b| {
        b.iter(|| batten::io::svg::path_data::parse_raw(black_box(&d)).0.len())
    });
    group.bench_function("batten, absolute segments", |b| {
        b.iter(|| {
            let (raw, _) = batten::io::svg::path_data::parse_raw(black_box(&d));
            batten::io::svg::path_data::absolutize(&raw).len()
        })
    });
    group.bench_function("svgtypes PathParser", |b| {
        b.iter(|| {
            svgtypes::PathParser::from(black_box(d.as_str()))
                .filter_map(Result::ok)
                .collect::<Vec<_>>()
                .len()
        })
    });
    group.bench_function("svgtypes SimplifyingPathParser", |b| {
        b.iter(|| {
            svgtypes::SimplifyingPathParser::from(black_box(d.as_str()))
                .filter_map(Result::ok)
                .collect::<Vec<_>>()
                .len()
        })
    });
    group.bench_function("kurbo BezPath::from_svg", |b| {
        b.iter(|| kurbo::BezPath::from_svg(black_box(&d)).map(|p| p.elements().len()))
    });
    group.finish();
}

/// The largest DXF files of the corpus (`$BATTEN_CORPUS/dxf`), read whole: batten's reader
/// (group codes, blocks, entities to the model) and its group-code tokenizer alone, beside
/// the `dxf` crate's `Drawing::load`.
fn dxf(c: &mut Criterion) {
    let Some(root) = std::env::var_os("BATTEN_CORPUS").map(std::path::PathBuf::from) else {
        eprintln!("!!! BATTEN_CORPUS is not set: the DXF benchmarks are skipped");
        return;
    };
    for rel in [
        "gdsestimating__dxf-parser/samples/data/api-cw750-details.dxf",
        "mozman__ezdxf/examples/edgeminer/3_us_main.dxf",
    ] {
        let Ok(bytes) = std::fs::read(root.join("dxf").join(rel)) else {
            eprintln!("!!! {rel} is missing: skipped");
            continue;
        };
        let name = rel.rsplit('/').next().unwrap_or(rel);
        let mut group = c.benchmark_group(format!("dxf read {name}"));
        group.sample_size(20);
        group.throughput(Throughput::Bytes(bytes.len() as u64));
        group.bench_function("batten", |b| {
            b.iter(|| {
                batten::io::dxf::read(black_box(&bytes), &Default::default()).map(|d| d.paths.len())
            })
        });
        group.bench_function("dxf crate Drawing::load", |b| {
            b.iter(|| {
                dxf::Drawing::load(&mut Cursor::new(black_box(&bytes[..])))
                    .map(|d| d.entities().count())
            })
        });
        group.finish();
    }
}

criterion_group!(benches, obj, svg, dxf);
criterion_main!(benches);
