//! Parsing throughput: OBJ `v` and `curv` lines, batten beside tobj on the same text.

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

criterion_group!(benches, obj);
criterion_main!(benches);
