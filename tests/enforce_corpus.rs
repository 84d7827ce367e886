//! Enforcement on real drawings: every SVG of the corpus (`$BATTEN_CORPUS/svg`,
//! `svg-structure`) that reads, and every sample in `formats/svg`, goes through the
//! pipeline `batten convert --enforce g1` runs, is written as SVG and read back; then
//! every joint is G1, a corner (the same rule `inspect` uses), or listed unenforceable
//! with a reason this test checks; the points the curves pass through stay; and the largest
//! movement per file is within the documented bound.

mod common;

use batten::clean::{EnforceStep, Pipeline};
use batten::continuity::{Continuity, EnforceOptions, Reason, Tolerances, analyze, is_corner};
use batten::io::{self, Format};
use batten::{Segment, Subpath};
use std::path::{Path, PathBuf};

fn svg_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            svg_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "svg") {
            out.push(p);
        }
    }
}

/// The length of a segment's control polygon (an arc's: of its exact rational pieces).
fn polygon(s: &Segment) -> f64 {
    let poly = |p: &[batten::DVec3]| p.windows(2).map(|w| w[0].distance(w[1])).sum::<f64>();
    match s {
        Segment::Arc(a) => a.to_rational().iter().map(|r| poly(&r.points())).sum(),
        s => s.control_points().map_or(0.0, |p| poly(&p)),
    }
}

/// The documented bound for one subpath (see `continuity::enforce`): at each joint that
/// needs work, kink x the longer neighbour's control polygon, plus a third of a polygon
/// where a cubic's handle lies on its end point there.
fn bound(sub: &Subpath, tol: &Tolerances, corner: f64) -> f64 {
    let mut b = 0.0f64;
    for j in analyze(sub, tol) {
        if j.continuity >= Continuity::G1 || is_corner(&j, corner) || j.angle_deg.is_nan() {
            continue;
        }
        for k in [j.incoming, j.outgoing] {
            let s = &sub.segments[k];
            let l = polygon(s);
            let zero_handle = match s {
                Segment::Bezier(bz) => {
                    let p = bz.points();
                    p.len() > 2 && (p[1] == p[0] || p[p.len() - 2] == p[p.len() - 1])
                }
                _ => false,
            };
            b = b.max(j.angle_deg.to_radians() * l + if zero_handle { l / 3.0 } else { 0.0 });
        }
    }
    b
}

#[test]
fn enforce_g1_then_require_g1_holds_on_real_drawings() {
    let mut files = Vec::new();
    match std::env::var_os("BATTEN_CORPUS").map(PathBuf::from) {
        Some(dir) if dir.is_dir() => {
            svg_files(&dir.join("svg"), &mut files);
            svg_files(&dir.join("svg-structure"), &mut files);
        }
        _ => common::corpus_missing("corpus SVG files (the samples still run)"),
    }
    let samples = files.len();
    svg_files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("formats/svg"),
        &mut files,
    );
    assert!(files.len() > samples + 5);
    let corner = 10.0;
    let step = EnforceStep {
        level: Continuity::G1,
        options: EnforceOptions {
            corner_angle_deg: corner,
            bend_lines: true,
            ..EnforceOptions::default()
        },
    };
    let pipeline = Pipeline {
        enforce: Some(step),
        ..Pipeline::default()
    };
    let (mut checked, mut needed, mut kept_arcs) = (0, 0, 0);
    let mut worst: Vec<(f64, f64, String)> = Vec::new();
    for f in &files {
        let Ok(mut doc) = io::read_file(f, Some(Format::Svg)) else {
            continue;
        };
        let tol = Tolerances::for_size(doc.size());
        let before = doc.clone();
        let report = pipeline.run(&mut doc).unwrap();
        let e = report.enforce.unwrap();
        kept_arcs += e.arcs_refitted;
        // Written as SVG and read back, as `inspect` sees the output (rational cubics as
        // cubics within the command's default --tolerance).
        let mut wo = io::WriteOptions::default();
        wo.svg.approximate = Some(1e-3);
        let (bytes, _) = io::write_bytes(&doc, Format::Svg, &wo).unwrap();
        let back = io::read_bytes(&bytes, Format::Svg, None, true).unwrap();
        let back_tol = Tolerances::for_size(back.size());
        for (pi, p) in back.paths.iter().enumerate() {
            for (si, s) in p.subpaths.iter().enumerate() {
                for j in analyze(s, &back_tol) {
                    if j.continuity >= Continuity::G1 || is_corner(&j, corner) {
                        continue;
                    }
                    // Not G1 and not a corner: it must be listed, with a true reason.
                    let listed = e
                        .unenforceable
                        .iter()
                        .find(|u| u.path == pi && u.subpath == si && u.joint == j.index);
                    let Some(u) = listed else {
                        panic!(
                            "{}: path {pi} subpath {si} joint {j:?} below G1, not listed",
                            f.display()
                        );
                    };
                    match u.reason {
                        Reason::NoDirection => assert!(j.angle_deg.is_nan()),
                        _ => panic!("{}: {u:?} in a drawing that bends lines", f.display()),
                    }
                }
            }
        }
        // The points the curves pass through stay: every input joint position is within
        // the linear tolerance of an output segment end.
        for (p0, p1) in before.paths.iter().zip(&doc.paths) {
            for (s0, s1) in p0.subpaths.iter().zip(&p1.subpaths) {
                let ends: Vec<_> = s1.segments.iter().map(Segment::end).collect();
                for s in &s0.segments {
                    let q = s.end();
                    assert!(
                        ends.iter().any(|e| e.distance(q) <= tol.linear),
                        "{}: {q} moved",
                        f.display()
                    );
                }
            }
        }
        // Movement within the bound, per path.
        for ((p0, moved), name) in before.paths.iter().zip(&e.max_movement).zip(0..) {
            let b = p0
                .subpaths
                .iter()
                .map(|s| bound(s, &tol, corner))
                .fold(0.0, f64::max);
            assert!(
                *moved <= b * (1.0 + 1e-9) + tol.linear,
                "{} path {name}: moved {moved} > bound {b}",
                f.display()
            );
            if *moved > 0.0 {
                needed += 1;
                worst.push((*moved, b, format!("{} path {name}", f.display())));
            }
        }
        checked += 1;
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    eprintln!(
        "{checked} drawings; {needed} paths moved, {kept_arcs} arcs refitted as arcs; largest movements (moved, bound):"
    );
    for (m, b, what) in worst.iter().take(8) {
        eprintln!("  {m:.3e} <= {b:.3e}  {what}");
    }
    assert!(
        checked >= files.len() / 2 && needed >= 3,
        "{checked} {needed}"
    );
}

/// C1 on the same drawings, written as OBJ (which keeps the knots that C1 next to lines
/// and arcs needs) and read back: every joint is C1, a corner, or listed with its reason.
#[test]
fn enforce_c1_then_require_c1_holds_through_obj() {
    let mut files = Vec::new();
    if let Some(dir) = std::env::var_os("BATTEN_CORPUS").map(PathBuf::from) {
        if dir.is_dir() {
            svg_files(&dir.join("svg"), &mut files);
            svg_files(&dir.join("svg-structure"), &mut files);
        }
    }
    svg_files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("formats/svg"),
        &mut files,
    );
    let corner = 10.0;
    let pipeline = Pipeline {
        enforce: Some(EnforceStep {
            level: Continuity::C1,
            options: EnforceOptions {
                corner_angle_deg: corner,
                bend_lines: true,
                ..EnforceOptions::default()
            },
        }),
        ..Pipeline::default()
    };
    let (mut checked, mut with_knots) = (0, 0);
    for f in &files {
        let Ok(mut doc) = io::read_file(f, Some(Format::Svg)) else {
            continue;
        };
        doc.to_model();
        let e = pipeline.run(&mut doc).unwrap().enforce.unwrap();
        with_knots += e.knots_set;
        let (bytes, _) = io::write_bytes(&doc, Format::Obj, &io::WriteOptions::default()).unwrap();
        let back = io::read_bytes(&bytes, Format::Obj, None, true).unwrap();
        let tol = Tolerances::for_size(back.size());
        for (pi, p) in back.paths.iter().enumerate() {
            for (si, s) in p.subpaths.iter().enumerate() {
                for j in analyze(s, &tol) {
                    if j.continuity >= Continuity::C1 || is_corner(&j, corner) {
                        continue;
                    }
                    let listed = e
                        .unenforceable
                        .iter()
                        .find(|u| u.path == pi && u.subpath == si && u.joint == j.index);
                    match listed.map(|u| u.reason) {
                        Some(Reason::NoDirection) => assert!(j.angle_deg.is_nan()),
                        other => panic!(
                            "{}: path {pi} subpath {si} joint {j:?} below C1 ({other:?})",
                            f.display()
                        ),
                    }
                }
            }
        }
        checked += 1;
    }
    eprintln!("{checked} drawings through OBJ at C1; {with_knots} subpaths given knots");
    assert!(checked > 5 && with_knots >= 4);
}
