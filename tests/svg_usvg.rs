//! usvg 0.50 as a second oracle: for every SVG under the corpus, the geometry batten reads
//! (transforms applied) and the geometry usvg reads are sampled densely and must lie within
//! 1e-3 of the drawing size of each other, both ways. Files that legitimately differ are
//! listed below with the reason.

mod common;

use batten::DVec2;
use batten::io::svg::{self, ReadOptions};
use std::path::{Path as FsPath, PathBuf};

/// Files where batten and usvg differ on purpose, with the reason. Paths are relative to
/// `$BATTEN_CORPUS/svg/resvg/crates/`.
const KNOWN: &[(&str, &str)] = &[
    (
        "resvg/tests/tests/shapes/path/M-L-M-Z.svg",
        "'M 180 30 Z' is a closed subpath of a single point: batten drops it (it has no extent \
         and the file's own test says it draws nothing), usvg keeps a zero-length segment",
    ),
    (
        "resvg/tests/tests/shapes/path/M-Z.svg",
        "the same: 'M 30 40 Z' alone",
    ),
];

type Polyline = Vec<DVec2>;

fn ours(text: &str) -> Option<Vec<Polyline>> {
    let doc = svg::read(text, &ReadOptions::default()).ok()?;
    let mut out = Vec::new();
    for p in &doc.paths {
        for s in p.segments() {
            let n = if s.control_points().is_some_and(|c| c.len() == 2) {
                2
            } else {
                65
            };
            out.push(
                (0..n)
                    .map(|k| s.eval(k as f64 / (n - 1) as f64).truncate())
                    .collect(),
            );
        }
    }
    Some(out)
}

fn theirs(text: &str) -> Option<Vec<Polyline>> {
    let tree = usvg::Tree::from_str(text, &usvg::Options::default()).ok()?;
    let mut out = Vec::new();
    collect(tree.root(), &mut out);
    Some(out)
}

fn collect(g: &usvg::Group, out: &mut Vec<Polyline>) {
    for node in g.children() {
        match node {
            usvg::Node::Group(g) => collect(g, out),
            usvg::Node::Path(p) => {
                let t = p.abs_transform();
                let map = |q: usvg::tiny_skia_path::Point| {
                    let (x, y) = (q.x as f64, q.y as f64);
                    DVec2::new(
                        t.sx as f64 * x + t.kx as f64 * y + t.tx as f64,
                        t.ky as f64 * x + t.sy as f64 * y + t.ty as f64,
                    )
                };
                let (mut at, mut start) = (DVec2::ZERO, DVec2::ZERO);
                for seg in p.data().segments() {
                    use usvg::tiny_skia_path::PathSegment as S;
                    let poly: Polyline = match seg {
                        S::MoveTo(q) => {
                            at = map(q);
                            start = at;
                            continue;
                        }
                        S::LineTo(q) => vec![at, map(q)],
                        S::QuadTo(a, q) => {
                            let (a, q) = (map(a), map(q));
                            (0..=64)
                                .map(|k| {
                                    let t = k as f64 / 64.0;
                                    at * (1.0 - t) * (1.0 - t) + a * 2.0 * t * (1.0 - t) + q * t * t
                                })
                                .collect()
                        }
                        S::CubicTo(a, b, q) => {
                            let (a, b, q) = (map(a), map(b), map(q));
                            (0..=64)
                                .map(|k| {
                                    let t = k as f64 / 64.0;
                                    let m = 1.0 - t;
                                    at * m * m * m
                                        + a * 3.0 * m * m * t
                                        + b * 3.0 * m * t * t
                                        + q * t * t * t
                                })
                                .collect()
                        }
                        S::Close => vec![at, start],
                    };
                    at = *poly.last().unwrap();
                    out.push(poly);
                }
            }
            _ => {}
        }
    }
}

fn distance_to(p: DVec2, set: &[Polyline]) -> f64 {
    let mut best = f64::INFINITY;
    for poly in set {
        for w in poly.windows(2) {
            let d = w[1] - w[0];
            let l2 = d.length_squared();
            let t = if l2 > 0.0 {
                ((p - w[0]).dot(d) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            best = best.min(p.distance(w[0] + d * t));
        }
        if poly.len() == 1 {
            best = best.min(p.distance(poly[0]));
        }
    }
    best
}

/// The largest distance from a point of `a` to the geometry of `b`.
fn one_way(a: &[Polyline], b: &[Polyline]) -> f64 {
    a.iter()
        .flatten()
        .map(|p| distance_to(*p, b))
        .fold(0.0, f64::max)
}

fn svg_files(dir: &FsPath) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "svg") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn geometry_matches_usvg() {
    let Some(root) = std::env::var_os("BATTEN_CORPUS")
        .map(PathBuf::from)
        .filter(|d| d.is_dir())
    else {
        common::corpus_missing("usvg comparison");
        return;
    };
    let base = root.join("svg/resvg/crates");
    let files = svg_files(&root.join("svg"));
    assert!(files.len() >= 150);
    let mut failures = Vec::new();
    let mut compared = 0;
    for f in &files {
        let rel = f
            .strip_prefix(&base)
            .unwrap_or(f)
            .to_string_lossy()
            .to_string();
        let text = std::fs::read_to_string(f).unwrap();
        let (a, b) = (ours(&text), theirs(&text));
        let known = KNOWN.iter().find(|(k, _)| *k == rel);
        let verdict = match (&a, &b) {
            (None, None) => Ok(()),
            (Some(a), Some(b)) => {
                let all: Vec<DVec2> = a.iter().chain(b.iter()).flatten().copied().collect();
                let lo = all
                    .iter()
                    .fold(DVec2::splat(f64::INFINITY), |m, p| m.min(*p));
                let hi = all
                    .iter()
                    .fold(DVec2::splat(f64::NEG_INFINITY), |m, p| m.max(*p));
                let size = (hi - lo).max_element().max(1.0);
                let (ab, ba) = (one_way(a, b), one_way(b, a));
                compared += 1;
                if ab <= 1e-3 * size && ba <= 1e-3 * size {
                    Ok(())
                } else {
                    Err(format!(
                        "batten->usvg {ab:.3}, usvg->batten {ba:.3}, size {size:.0}"
                    ))
                }
            }
            (Some(_), None) => Err("usvg rejects the file, batten reads it".into()),
            (None, Some(_)) => Err("batten rejects the file, usvg reads it".into()),
        };
        match (verdict, known) {
            (Ok(()), Some((k, _))) => failures.push(format!(
                "{k}: listed as differing but matches; remove it from KNOWN"
            )),
            (Err(e), None) => failures.push(format!("{rel}: {e}")),
            _ => {}
        }
    }
    println!("compared {compared} of {} files", files.len());
    assert!(
        failures.is_empty(),
        "{} files:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
