//! Enforcement on real drawings: every SVG of the corpus (`$BATTEN_CORPUS/svg`,
//! `svg-structure`) that reads, and every sample in `formats/svg`, goes through the
//! pipeline `batten convert --enforce g1` runs, is written as SVG and read back; then
//! every joint is G1, a corner (the same rule `inspect` uses), or listed unenforceable
//! with a reason this test checks; the points the curves pass through stay; and the largest
//! movement per file is within the documented bound.

mod common;

use batten::clean::{EnforceStep, EnforceSummary, Pipeline};
use batten::continuity::{Continuity, EnforceOptions, Reason, Tolerances, analyze, is_corner};
use batten::io::{self, Document, Format};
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

/// Every corpus SVG (loudly missing without the corpus) and every sample in `formats/svg`.
fn drawings() -> Vec<PathBuf> {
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
    files
}

/// The pipeline `batten convert --enforce LEVEL` runs (the command bends lines).
fn pipeline(level: Continuity, corner: f64) -> Pipeline {
    Pipeline::default().with_enforce(Some(
        EnforceStep::new(level).with_options(
            EnforceOptions::default()
                .with_corner_angle_deg(corner)
                .with_bend_lines(true),
        ),
    ))
}

/// Every joint of `back` below `level` that is not a corner is listed by the enforcement
/// summary, with a reason that holds (in these drawings only `NoDirection` can: lines bend).
fn below_level_are_listed(
    back: &Document,
    e: &EnforceSummary,
    level: Continuity,
    corner: f64,
    f: &Path,
) {
    let tol = Tolerances::for_size(back.size());
    for (pi, p) in back.paths.iter().enumerate() {
        for (si, s) in p.subpaths.iter().enumerate() {
            for j in analyze(s, &tol) {
                if j.continuity >= level || is_corner(&j, corner) {
                    continue;
                }
                let listed = e
                    .unenforceable
                    .iter()
                    .find(|u| u.path == pi && u.subpath == si && u.joint == j.index);
                match listed.map(|u| u.reason) {
                    Some(Reason::NoDirection) => assert!(j.angle_deg.is_nan()),
                    other => panic!(
                        "{}: path {pi} subpath {si} joint {j:?} below {} ({other:?})",
                        f.display(),
                        level.name()
                    ),
                }
            }
        }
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
            let l = common::polygon_length(s);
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
    let files = drawings();
    let corner = 10.0;
    let pipeline = pipeline(Continuity::G1, corner);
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
        let back = io::read_bytes(
            &bytes,
            Format::Svg,
            &io::ReadOptions::default().with_strict(true),
        )
        .unwrap();
        below_level_are_listed(&back, &e, Continuity::G1, corner, f);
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
    let files = drawings();
    let corner = 10.0;
    let pipeline = pipeline(Continuity::C1, corner);
    let (mut checked, mut with_knots) = (0, 0);
    for f in &files {
        let Ok(mut doc) = io::read_file(f, Some(Format::Svg)) else {
            continue;
        };
        doc.to_model();
        let e = pipeline.run(&mut doc).unwrap().enforce.unwrap();
        with_knots += e.knots_set;
        let (bytes, _) = io::write_bytes(&doc, Format::Obj, &io::WriteOptions::default()).unwrap();
        let back = io::read_bytes(
            &bytes,
            Format::Obj,
            &io::ReadOptions::default().with_strict(true),
        )
        .unwrap();
        below_level_are_listed(&back, &e, Continuity::C1, corner, f);
        checked += 1;
    }
    eprintln!("{checked} drawings through OBJ at C1; {with_knots} subpaths given knots");
    assert!(checked > 5 && with_knots >= 4);
}
