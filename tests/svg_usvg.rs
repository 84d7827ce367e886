//! usvg 0.50 as a second oracle: for every SVG under the corpus, the geometry batten reads
//! (transforms applied) and the geometry usvg reads are sampled densely and must lie within
//! 1e-3 of the drawing size of each other, both ways. Files that legitimately differ are
//! listed below with the reason.

mod common;

use batten::DVec2;
use batten::io::Unit;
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

/// batten's geometry in the root's user space.
fn ours(text: &str) -> Option<Vec<Polyline>> {
    let doc = svg::read(text, &ReadOptions::default()).ok()?;
    Some(sampled(&doc))
}

/// batten's geometry through its frame: the model (y up, in the document's unit) in px,
/// then y down again (`page_height - y`), which is where usvg puts the viewport.
fn ours_in_frame(text: &str) -> Option<Vec<Polyline>> {
    let mut doc = svg::read(text, &ReadOptions::default()).ok()?;
    doc.to_unit(Unit::Px);
    let h = doc.frame.page.map_or(0.0, |p| p.y);
    let m = batten::io::frame::Frame {
        to_model: glam::DAffine2::from_mat2_translation(
            glam::DMat2::from_cols(DVec2::X, DVec2::NEG_Y),
            DVec2::new(0.0, h),
        ),
        ..doc.frame.clone()
    };
    let paths = m.model_paths(&doc.paths).into_owned();
    doc.paths = paths;
    Some(sampled(&doc))
}

fn sampled(doc: &batten::io::Document) -> Vec<Polyline> {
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
    out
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
            usvg::Node::Path(p) if p.is_visible() => {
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
    set.iter()
        .map(|poly| batten::measure::distance_to_polyline(p, poly))
        .fold(f64::INFINITY, f64::min)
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

/// Compares every file with usvg and fails naming the files that differ and are not in
/// `known`, or are in it and match.
fn compare(
    files: &[PathBuf],
    base: &FsPath,
    ours: fn(&str) -> Option<Vec<Polyline>>,
    known: &[(&str, &str)],
) {
    let mut failures = Vec::new();
    let mut compared = 0;
    for f in files {
        let rel = f
            .strip_prefix(base)
            .unwrap_or(f)
            .to_string_lossy()
            .to_string();
        let bytes = std::fs::read(f).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        let (a, b) = (ours(&text), theirs(&text));
        let known = known.iter().find(|(k, _)| *k == rel);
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
                } else if b.is_empty() {
                    Err(format!(
                        "usvg draws nothing, batten draws {} pieces",
                        a.len()
                    ))
                } else if a.is_empty() {
                    Err(format!(
                        "batten draws nothing, usvg draws {} pieces",
                        b.len()
                    ))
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
                "{k}: listed as differing but matches; remove it from the known list"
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

fn corpus_dir() -> Option<PathBuf> {
    std::env::var_os("BATTEN_CORPUS")
        .map(PathBuf::from)
        .filter(|d| d.is_dir())
}

#[test]
fn geometry_matches_usvg() {
    let Some(root) = corpus_dir() else {
        common::corpus_missing("usvg comparison");
        return;
    };
    let base = root.join("svg/resvg/crates");
    let files = svg_files(&root.join("svg"));
    assert!(files.len() >= 150);
    compare(&files, &base, ours, KNOWN);
}

/// Structure files where batten and usvg differ on purpose, with the reason. Paths are
/// relative to `$BATTEN_CORPUS/svg-structure/`.
const STRUCTURE_KNOWN: &[(&str, &str)] = &[
    (
        "structure/svg/background-color.svg",
        "usvg turns the root's CSS background-color into a rectangle over the viewport; \
         batten reads a page background as no geometry",
    ),
    (
        "structure/svg/background-color-with-viewbox.svg",
        "the same background rectangle",
    ),
    (
        "structure/svg/negative-size.svg",
        "usvg rejects a root of negative width and height; batten reads leniently: it warns \
         and takes the size from the viewBox (here 100 x 100), keeping the drawing",
    ),
    (
        "structure/svg/zero-size.svg",
        "the same for a width and height of 0",
    ),
];

/// resvg's tests of document structure (viewports, CSS, display, visibility, switch, use,
/// symbol, transform-origin): what usvg draws, batten draws, at the same place once its
/// frame is undone (x, page height - y, in px), and nothing else.
#[test]
fn structure_matches_usvg() {
    let Some(root) = corpus_dir() else {
        common::corpus_missing("usvg structure comparison");
        return;
    };
    let base = root.join("svg-structure");
    let files = svg_files(&base);
    assert!(files.len() >= 190, "{} files", files.len());
    compare(&files, &base, ours_in_frame, STRUCTURE_KNOWN);
}

/// What batten writes, usvg reads as the same drawing: each structure file read by batten
/// and written back (its paint, layers and frame with it), then drawn by usvg, lies on
/// batten's reading of the original and the other way round.
#[test]
fn usvg_reads_what_batten_writes() {
    let Some(root) = corpus_dir() else {
        common::corpus_missing("usvg reading batten's SVG");
        return;
    };
    let mut failures = Vec::new();
    let mut checked = 0;
    for f in svg_files(&root.join("svg-structure")) {
        let text = String::from_utf8_lossy(&std::fs::read(&f).unwrap()).into_owned();
        let Ok(doc) = svg::read(&text, &ReadOptions::default()) else {
            continue;
        };
        let (written, _) =
            svg::to_string(&doc.paths, &doc.frame, &svg::WriteOptions::default()).unwrap();
        let (Some(a), Some(b)) = (ours_in_frame(&text), theirs(&written)) else {
            failures.push(format!("{}: usvg rejects batten's output", f.display()));
            continue;
        };
        checked += 1;
        let size = a
            .iter()
            .flatten()
            .fold(DVec2::ZERO, |m, p| m.max(p.abs()))
            .max_element()
            .max(1.0);
        let (ab, ba) = (one_way(&a, &b), one_way(&b, &a));
        if !(ab <= 1e-3 * size && ba <= 1e-3 * size) {
            failures.push(format!("{}: {ab:.3} / {ba:.3}", f.display()));
        }
    }
    println!("checked {checked} files");
    assert!(checked >= 180, "{checked}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
