//! Every OBJ file of the corpus and of `formats/obj/` converts to SVG and back to OBJ with
//! the command (exit 0); rational quadratics that are arcs come out as SVG `A` commands;
//! what SVG cannot hold is approximated within `--tolerance`, measured here independently
//! of the approximation (dense samples of each curve against a fine polyline of the other).

use batten::io::{obj, svg};
use batten::{DVec3, Path};
use std::path::PathBuf;
use std::process::Command;

fn obj_files() -> Vec<PathBuf> {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let mut files: Vec<PathBuf> = Vec::new();
    let mut dirs = vec![root.join("formats/obj")];
    match std::env::var_os("BATTEN_CORPUS").map(PathBuf::from) {
        Some(c) if c.join("obj").is_dir() => {
            dirs.push(c.join("obj/spec"));
            dirs.push(c.join("obj/polylines"));
        }
        _ if std::env::var_os("CI").is_some() => panic!("CI: BATTEN_CORPUS/obj is missing"),
        _ => eprintln!("BATTEN_CORPUS is not set: the corpus OBJ files are skipped"),
    }
    for d in dirs {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "obj") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_batten"))
        .args(args)
        .output()
        .unwrap()
}

/// SVG is 2D: curves are compared in XY (the writer drops z with a warning).
fn xy(p: DVec3) -> DVec3 {
    DVec3::new(p.x, p.y, 0.0)
}

/// Points along every segment of the paths: 400 per Bezier piece (pieces of B-splines).
fn samples(paths: &[Path]) -> Vec<DVec3> {
    let mut out = Vec::new();
    for s in paths.iter().flat_map(|p| p.segments()) {
        for piece in s.pieces() {
            out.extend((0..=400).map(|k| xy(piece.eval(k as f64 / 400.0))));
        }
    }
    out
}

/// Fine polylines of the paths (flattened to `tol`).
fn polylines(paths: &[Path], tol: f64) -> Vec<Vec<DVec3>> {
    paths
        .iter()
        .flat_map(|p| {
            p.subpaths
                .iter()
                .map(|s| s.flatten(tol).into_iter().map(xy).collect())
        })
        .collect()
}

fn distance_to(polys: &[Vec<DVec3>], q: DVec3) -> f64 {
    let mut best = f64::INFINITY;
    for poly in polys {
        for w in poly.windows(2) {
            let (a, b) = (w[0], w[1]);
            let d = b - a;
            let t = if d.length_squared() > 0.0 {
                ((q - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            best = best.min((a + d * t).distance(q));
        }
        if poly.len() == 1 {
            best = best.min(poly[0].distance(q));
        }
    }
    best
}

#[test]
#[ignore = "slow: every corpus OBJ through the command (14 s in a debug build); CI runs it"]
fn every_obj_converts_to_svg_and_back_within_the_tolerance() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("obj-to-svg");
    std::fs::create_dir_all(&dir).unwrap();
    let tol = 1e-3;
    let mut approximated = 0;
    for file in obj_files() {
        let stem = file.file_stem().unwrap().to_string_lossy().to_string();
        let svg_out = dir.join(format!("{stem}.svg"));
        let obj_out = dir.join(format!("{stem}.back.obj"));
        let f = file.to_str().unwrap();
        let o = run(&[
            "convert",
            f,
            "-o",
            svg_out.to_str().unwrap(),
            "--force",
            "--tolerance",
            "1e-3",
        ]);
        assert!(
            o.status.success(),
            "{f}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let report =
            String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
        let o = run(&[
            "convert",
            svg_out.to_str().unwrap(),
            "-o",
            obj_out.to_str().unwrap(),
            "--force",
        ]);
        assert!(
            o.status.success(),
            "{f} back: {}",
            String::from_utf8_lossy(&o.stderr)
        );

        let original = obj::read(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let text = std::fs::read_to_string(&svg_out).unwrap();
        let mut written = svg::read(&text, &svg::ReadOptions::default()).unwrap();
        written.to_model();
        let back = obj::read(&std::fs::read_to_string(&obj_out).unwrap()).unwrap();
        let size = samples(&original.paths)
            .iter()
            .fold(1e-300f64, |m, p| m.max(p.abs().max_element()));
        let slack = 1e-9 * size;
        // Both ways: every sample of one within the tolerance of the other.
        for (from, to, what) in [
            (&original.paths, &written.paths, "OBJ -> SVG"),
            (&written.paths, &original.paths, "SVG -> OBJ"),
            (&original.paths, &back.paths, "OBJ -> SVG -> OBJ"),
        ] {
            let polys = polylines(to, 1e-7 * size);
            let worst = samples(from)
                .into_iter()
                .map(|q| distance_to(&polys, q))
                .fold(0.0, f64::max);
            assert!(worst <= tol + slack, "{f}: {what} deviates {worst:e}");
        }
        if report.contains("approximated by cubics") {
            approximated += 1;
        }
        if stem == "circle" {
            // A NURBS circle of rational quadratics: four SVG arcs, no cubics.
            let d = text.split(" d=\"").nth(1).unwrap();
            assert_eq!(d.matches('A').count(), 1, "{d}");
            assert!(!d.contains('C') && !d.contains('c'), "{d}");
            assert_eq!(written.paths[0].segments().count(), 4);
        }
    }
    // nurbs.obj and quintic.obj cannot be held exactly by SVG.
    assert!(approximated >= 2, "{approximated}");
}
