//! End to end: the built `batten` binary on the samples in `formats/`, every output read
//! back with the library.

use batten::io::{self, Document, Format};
use batten::{CurveKind, Segment};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_batten"));
    c.current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    c.env_remove("BATTEN_FAIL_WRITE_AFTER");
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn ok(args: &[&str]) -> Output {
    let o = run(args);
    assert!(
        o.status.success(),
        "batten {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Runs batten with a file's bytes on standard input.
fn with_stdin(args: &[&str], file: &str) -> Output {
    let mut child = bin()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    let bytes =
        std::fs::read(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(file)).unwrap();
    child.stdin.take().unwrap().write_all(&bytes).unwrap();
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A file's document in the model frame, in metres (glTF's unit), so that documents from
/// different formats compare.
fn read(p: &Path) -> Document {
    let mut d = io::read_file(p, None).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    d.to_unit(io::Unit::M);
    d
}

fn sample(rel: &str) -> Document {
    read(
        &Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .join("formats")
            .join(rel),
    )
}

fn no_temp_files(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.contains("batten-tmp"), "temporary file left: {n}");
    }
}

/// The largest distance between two documents' curves, sampled at 33 parameters per
/// segment (same structure expected).
fn max_diff(a: &Document, b: &Document) -> f64 {
    assert_eq!(a.paths.len(), b.paths.len());
    let mut worst = 0.0f64;
    for (p, q) in a.paths.iter().zip(&b.paths) {
        assert_eq!(p.subpaths.len(), q.subpaths.len());
        for (x, y) in p.subpaths.iter().zip(&q.subpaths) {
            assert_eq!(x.segments.len(), y.segments.len());
            for (u, v) in x.segments.iter().zip(&y.segments) {
                for k in 0..=32 {
                    let t = k as f64 / 32.0;
                    worst = worst.max((u.eval(t) - v.eval(t)).length());
                }
            }
        }
    }
    worst
}

#[test]
fn convert_between_every_pair_of_formats() {
    let d = scratch("pairs");
    for src in [
        "svg/smooth.svg",
        "obj/wave.obj",
        "gltf/wave.glb",
        "obj/polyline.obj",
    ] {
        let input = format!("formats/{src}");
        let original = sample(src);
        for to in ["svg", "obj", "gltf", "glb"] {
            let out = d.join(format!("out.{to}"));
            let o = ok(&["convert", &input, "-o", s(&out)]);
            assert!(stderr(&o).contains("-> "), "report: {}", stderr(&o));
            let back = read(&out);
            // glTF stores f32; the others are exact.
            let tol = if to.starts_with("gl") { 1e-5 } else { 1e-12 };
            let diff = max_diff(&original, &back);
            assert!(diff <= tol * 100.0, "{src} -> {to}: {diff}");
        }
        no_temp_files(&d);
    }
}

#[test]
fn svg_logo_to_obj_curves() {
    let d = scratch("logo");
    let out = d.join("logo.obj");
    ok(&["convert", "formats/svg/corners.svg", "-o", s(&out)]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("cstype bezier"), "{text}");
    assert!(max_diff(&sample("svg/corners.svg"), &read(&out)) < 1e-12);
}

#[test]
fn basis_chooses_the_obj_curve_type() {
    let d = scratch("basis");
    let original = sample("obj/wave.obj");
    for (basis, cstype, kind) in [
        ("bezier", "cstype bezier", CurveKind::Bezier),
        (
            "hermite",
            "cstype bmatrix",
            CurveKind::BasisMatrix {
                matrix: vec![],
                step: 0,
            },
        ),
        ("cardinal", "cstype cardinal", CurveKind::CatmullRom),
        ("taylor", "cstype taylor", CurveKind::Taylor),
        ("bspline", "cstype bspline", CurveKind::BSpline),
    ] {
        let out = d.join(format!("{basis}.obj"));
        ok(&[
            "convert",
            "formats/obj/wave.obj",
            "-o",
            s(&out),
            "--basis",
            basis,
        ]);
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.contains(cstype), "{basis}: {text}");
        let back = read(&out);
        assert_eq!(
            std::mem::discriminant(&back.paths[0].source.as_ref().unwrap().kind),
            std::mem::discriminant(&kind)
        );
        let b: usize = back.paths[0].segments().map(|s| s.pieces().len()).sum();
        let a = original.paths[0].segments().count();
        // A B-spline is one segment with one Bezier piece per knot span: same count here.
        assert_eq!(a, b, "{basis}");
        if basis == "bspline" {
            // The Catmull-Rom spline is C1: its minimal cubic B-spline has every interior
            // knot twice, not three times (the Bezier-knot form).
            let Some(batten::Segment::BSpline(sp)) = back.paths[0].segments().next() else {
                panic!("bspline: not read as a B-spline");
            };
            assert!(
                sp.knot_continuity().iter().all(|k| k.multiplicity == 2),
                "{:?}",
                sp.knots()
            );
        }
    }
    // Without --basis, the path's own type (cardinal) is kept.
    let out = d.join("same.obj");
    ok(&["convert", "formats/obj/wave.obj", "-o", s(&out)]);
    assert!(
        std::fs::read_to_string(&out)
            .unwrap()
            .contains("cstype cardinal")
    );
}

fn inspect_json(path: &str, extra: &[&str]) -> Value {
    let mut args = vec!["inspect", path, "--json"];
    args.extend(extra);
    let o = run(&args);
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)))
}

fn corners(v: &Value) -> usize {
    v["paths"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| p["joints"].as_array().unwrap().iter())
        .filter(|j| j["corner"] == true)
        .count()
}

#[test]
fn enforce_then_require_passes_on_every_sample_with_corners_kept() {
    let d = scratch("enforce");
    let mut samples = Vec::new();
    for dir in ["svg", "obj", "gltf", "dxf"] {
        for e in std::fs::read_dir(
            Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
                .join("formats")
                .join(dir),
        )
        .unwrap()
        {
            let p = e.unwrap().path();
            if Format::from_path(&p).is_some() {
                samples.push(p);
            }
        }
    }
    samples.sort();
    assert!(samples.len() >= 12, "{samples:?}");
    let mut failed_before = 0;
    for p in &samples {
        let ext = p.extension().unwrap().to_str().unwrap();
        let out = d.join(format!(
            "{}.{ext}",
            p.file_stem().unwrap().to_str().unwrap()
        ));
        if !run(&["inspect", s(p), "--require", "g1"]).status.success() {
            failed_before += 1;
        }
        ok(&["convert", s(p), "-o", s(&out), "--enforce", "g1"]);
        let o = run(&["inspect", s(&out), "--require", "g1"]);
        assert!(o.status.success(), "{}: {}", p.display(), stderr(&o));
        assert_eq!(
            corners(&inspect_json(s(p), &[])),
            corners(&inspect_json(s(&out), &[])),
            "{}",
            p.display()
        );
    }
    // kinks.svg (at least) needed the enforcement.
    assert!(failed_before >= 1);
}

/// `icon-arcs.svg`: kinks between lines, circular and elliptic arcs and a cubic. After
/// `--enforce g1` every output format passes `--require g1` (glTF aside: its f32 storage
/// rounds directions by about 1e-7 rad, above the 1e-9 rad tolerance), the report counts
/// the arcs kept as arcs, and the corners stay.
#[test]
fn enforce_smooths_arcs_and_lines_and_says_what_it_did() {
    let d = scratch("icon");
    let icon = "formats/svg/icon-arcs.svg";
    let o = run(&["inspect", icon, "--require", "g1"]);
    assert_eq!(o.status.code(), Some(1));
    let named = stderr(&o).matches("below G1").count();
    assert!(named >= 8, "{}", stderr(&o));
    for ext in ["svg", "obj", "dxf"] {
        let out = d.join(format!("fixed.{ext}"));
        let o = ok(&["convert", icon, "-o", s(&out), "--enforce", "g1"]);
        let e = stderr(&o);
        assert!(e.contains("0 unenforceable"), "{e}");
        assert!(e.contains("2 arcs refitted as arcs"), "{e}");
        let o = run(&["inspect", s(&out), "--require", "g1"]);
        assert!(o.status.success(), "{ext}: {}", stderr(&o));
        assert_eq!(
            corners(&inspect_json(icon, &[])),
            corners(&inspect_json(s(&out), &[])),
            "{ext}"
        );
    }
    // C1: the speeds next to lines and arcs come from knots, which OBJ keeps.
    let out = d.join("c1.obj");
    let o = ok(&["convert", icon, "-o", s(&out), "--enforce", "c1"]);
    assert!(
        stderr(&o).contains("knots set on 4 subpaths"),
        "{}",
        stderr(&o)
    );
    let o = run(&["inspect", s(&out), "--require", "c1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = ok(&[
        "convert",
        icon,
        "-o",
        s(&d.join("c1.svg")),
        "--enforce",
        "c1",
    ]);
    assert!(
        stderr(&o).contains("SVG has no curve parameter"),
        "{}",
        stderr(&o)
    );
}

/// A joint next to a segment of no length cannot be made G1: `convert` names it on
/// standard error (also with --quiet) and exits 1 with --strict, 0 without.
#[test]
fn unenforceable_joints_are_named_and_fail_strict() {
    let d = scratch("unenforceable");
    let input = d.join("dot.obj");
    std::fs::write(&input, "v 0 0 0\nv 1 0 0\nv 1 0 0\nv 2 0.05 0\nl 1 2 3 4\n").unwrap();
    let out = d.join("out.obj");
    let args = [
        "convert",
        s(&input),
        "-o",
        s(&out),
        "--enforce",
        "g1",
        "-q",
        "--force",
    ];
    let o = run(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains(
            "path 0 subpath 0 joint 0 at [1, 0, 0]: unenforceable: a side is a single point"
        ),
        "{e}"
    );
    assert!(e.contains("joint 1 at [1, 0, 0]"), "{e}");
    let mut strict = args.to_vec();
    strict.push("--strict");
    assert_eq!(run(&strict).status.code(), Some(1));
    // inspect agrees: those joints are below G1 and are not corners.
    let o = run(&["inspect", s(&out), "--require", "g1"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("2 joint(s) below G1"), "{}", stderr(&o));
}

#[test]
fn require_names_every_joint_below_the_level() {
    let o = run(&["inspect", "formats/svg/kinks.svg", "--require", "g1"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    // The file's (120, 30) and (200, 100) on a page 120 high, in the model frame (y up).
    assert!(
        e.contains("joint 0 at [120.0,90.0,0.0]: C0, below G1"),
        "{e}"
    );
    assert!(
        e.contains("joint 1 at [200.0,20.0,0.0]: C0, below G1"),
        "{e}"
    );
    assert!(e.contains("2 joint(s) below G1"), "{e}");
    // The 90-degree corner is not named; with a corner angle of 100 it is.
    assert!(!e.contains("joint 2"));
    let o = run(&[
        "inspect",
        "formats/svg/kinks.svg",
        "--require",
        "g1",
        "--corner-angle",
        "100",
    ]);
    assert!(stderr(&o).contains("joint 2 at"), "{}", stderr(&o));
    // C0 holds everywhere; C1 does not (wave.obj is C1, so it passes).
    assert!(
        run(&["inspect", "formats/svg/kinks.svg", "--require", "c0"])
            .status
            .success()
    );
    assert!(
        run(&["inspect", "formats/obj/wave.obj", "--require", "c1"])
            .status
            .success()
    );
    assert_eq!(
        run(&["inspect", "formats/svg/kinks.svg", "--require", "c1"])
            .status
            .code(),
        Some(1)
    );
    // enforce c0, c1 and the corner angle.
    let d = scratch("levels");
    let out = d.join("c1.svg");
    ok(&[
        "convert",
        "formats/svg/kinks.svg",
        "-o",
        s(&out),
        "--enforce",
        "c1",
        "--corner-angle",
        "20",
    ]);
    assert!(
        run(&[
            "inspect",
            s(&out),
            "--require",
            "c1",
            "--corner-angle",
            "20"
        ])
        .status
        .success()
    );
    let out0 = d.join("c0.svg");
    ok(&[
        "convert",
        "formats/svg/kinks.svg",
        "-o",
        s(&out0),
        "--enforce",
        "c0",
    ]);
    assert!(
        max_diff(&sample("svg/kinks.svg"), &read(&out0)) == 0.0,
        "C0 already holds: unchanged"
    );
}

/// A minimal JSON Schema check (type, enum, required, properties, items): enough for the
/// schema in schema/inspect.schema.json.
fn check_schema(v: &Value, schema: &Value, at: &str) {
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        let ok = types.iter().any(|t| match *t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "string" => v.is_string(),
            "number" => v.is_number(),
            "integer" => v.is_u64() || v.is_i64(),
            "boolean" => v.is_boolean(),
            "null" => v.is_null(),
            _ => false,
        });
        assert!(ok, "{at}: {v} is not {types:?}");
    }
    if let Some(e) = schema.get("enum") {
        assert!(e.as_array().unwrap().contains(v), "{at}: {v} not in {e}");
    }
    if let Some(r) = schema.get("required") {
        for k in r.as_array().unwrap() {
            assert!(v.get(k.as_str().unwrap()).is_some(), "{at}: missing {k}");
        }
    }
    if let (Some(props), Some(obj)) = (schema.get("properties"), v.as_object()) {
        for (k, sub) in props.as_object().unwrap() {
            if let Some(x) = obj.get(k) {
                check_schema(x, sub, &format!("{at}.{k}"));
            }
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), v.as_array()) {
        for (i, x) in arr.iter().enumerate() {
            check_schema(x, items, &format!("{at}[{i}]"));
        }
    }
}

/// A JSON schema of `schema/`.
fn load_schema(name: &str) -> Value {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("schema");
    serde_json::from_str(&std::fs::read_to_string(dir.join(name)).unwrap()).unwrap()
}

#[test]
fn inspect_json_follows_its_schema() {
    let schema: Value = load_schema("inspect.schema.json");
    // The checker bites: a wrong type fails.
    let bad = serde_json::json!({"file": 1, "format": "svg", "paths": []});
    assert!(std::panic::catch_unwind(|| check_schema(&bad, &schema, "$")).is_err());
    for f in [
        "formats/svg/kinks.svg",
        "formats/obj/wave.obj",
        "formats/obj/circle.obj",
        "formats/gltf/polyline.gltf",
        "formats/svg/arcs.svg",
    ] {
        let v = inspect_json(f, &[]);
        check_schema(&v, &schema, "$");
        assert_eq!(v["file"], f);
        assert!(!v["paths"].as_array().unwrap().is_empty(), "{f}");
    }
    // Values against the library: the square of polyline.obj is closed, 4 segments, length 4.
    let v = inspect_json("formats/obj/polyline.obj", &[]);
    let sq = &v["paths"][0];
    assert_eq!(sq["closed"], true);
    assert_eq!(sq["degree"], 1);
    let doc = sample("obj/polyline.obj");
    let s0 = &doc.paths[0].subpaths[0];
    assert_eq!(sq["segments"], s0.segments.len());
    assert!((sq["length"].as_f64().unwrap() - s0.length(1e-12)).abs() < 1e-9);
    assert_eq!(
        sq["joints"].as_array().unwrap().len(),
        s0.segments.len(),
        "closing joint included"
    );
    // The table form names every path.
    let t = String::from_utf8(ok(&["inspect", "formats/obj/polyline.obj"]).stdout).unwrap();
    assert!(
        t.contains("path 0 subpath 0") && t.contains("closed"),
        "{t}"
    );
    // --from with standard input.
    let o = with_stdin(
        &["inspect", "-", "--from", "obj", "--json"],
        "formats/obj/wave.obj",
    );
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["file"], "-");
    assert_eq!(v["paths"][0]["kind"], "catmull-rom");
}

/// The distance from `q` to the subpath (its nearest point over all segments).
fn distance_to(sub: &batten::path::Subpath, q: batten::DVec3) -> f64 {
    sub.segments
        .iter()
        .map(|s| batten::measure::nearest(s, q).1)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn fit_auto_sets_the_tolerance_from_the_noise() {
    let d = scratch("fit-auto");
    let out = d.join("auto.svg");
    let o = ok(&[
        "convert",
        "formats/obj/noisy.obj",
        "-o",
        s(&out),
        "--fit",
        "auto",
    ]);
    // The report names the tolerance; noisy.obj carries noise of +-0.02 in each
    // coordinate (formats/obj/README.md), so the largest is 0.028 and the tolerance lies
    // above it and well under the quick start's 0.05 x 3.
    let err = stderr(&o);
    let tol: f64 = err
        .split("(tolerance ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no tolerance in {err}"));
    assert!((0.028..0.15).contains(&tol), "{tol}");
    let input = sample("obj/noisy.obj");
    let sub = read(&out).paths[0].subpaths[0].clone();
    assert!(sub.segments.len() <= 5, "{} segments", sub.segments.len());
    for q in input.paths[0].subpaths[0]
        .segments
        .iter()
        .map(Segment::start)
    {
        let d = distance_to(&sub, q);
        assert!(d <= tol * (1.0 + 1e-9), "{q}: {d}");
    }
    // Anything else than a number or `auto` is a usage error naming both.
    let o = run(&[
        "convert",
        "formats/obj/noisy.obj",
        "-o",
        s(&out),
        "--fit",
        "autumn",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`auto`"), "{}", stderr(&o));
}

#[test]
fn fit_turns_a_noisy_polyline_into_a_smooth_spline() {
    let d = scratch("fit");
    let out = d.join("smooth.svg");
    let o = ok(&[
        "convert",
        "formats/obj/noisy.obj",
        "-o",
        s(&out),
        "--fit",
        "0.05",
    ]);
    assert!(stderr(&o).contains("fit: 1 polylines ->"), "{}", stderr(&o));
    let input = sample("obj/noisy.obj");
    let back = read(&out);
    let sub = &back.paths[0].subpaths[0];
    assert!(sub.segments.len() < 40, "{} segments", sub.segments.len());
    assert!(
        sub.segments
            .iter()
            .all(|s| matches!(s, Segment::Bezier(b) if b.degree() == 3))
    );
    // Every input point within 0.05 of the curve (nearest point over all segments).
    for q in input.paths[0].subpaths[0]
        .segments
        .iter()
        .map(Segment::start)
    {
        let d = distance_to(sub, q);
        assert!(d <= 0.05 + 1e-9, "{q}: {d}");
    }
    // G1: the fitted file passes the lint.
    assert!(
        run(&["inspect", s(&out), "--require", "g1"])
            .status
            .success()
    );
    // --fit-free-ends: the ends are fitted too; every point still within 0.05, the curve
    // G1, and its ends within 0.05 of the polyline's (cut back to the points it fits).
    let free = d.join("free.svg");
    ok(&[
        "convert",
        "formats/obj/noisy.obj",
        "-o",
        s(&free),
        "--fit",
        "0.05",
        "--fit-free-ends",
    ]);
    let fsub = read(&free).paths[0].subpaths[0].clone();
    let pts: Vec<_> = input.paths[0].subpaths[0]
        .segments
        .iter()
        .map(Segment::start)
        .collect();
    let nearest = |q: batten::DVec3| {
        fsub.segments
            .iter()
            .map(|s| batten::measure::nearest(s, q).1)
            .fold(f64::INFINITY, f64::min)
    };
    for q in &pts {
        assert!(nearest(*q) <= 0.05 + 1e-9, "{q}: {}", nearest(*q));
    }
    let (first, last) = (
        fsub.segments[0].start(),
        fsub.segments[fsub.segments.len() - 1].end(),
    );
    assert!(
        first.distance(pts[0]) <= 0.05 + 1e-9,
        "{first} vs {}",
        pts[0]
    );
    let end = input.paths[0].subpaths[0].segments.last().unwrap().end();
    assert!(last.distance(end) <= 0.05 + 1e-9, "{last} vs {end}");
    assert!(
        run(&["inspect", s(&free), "--require", "g1"])
            .status
            .success()
    );
    // The fit corner angle: the square of polyline.obj keeps its 90-degree corners at the
    // default 45 (four straight pieces), and is rounded into one smooth loop at 100.
    let sq = d.join("sq.obj");
    ok(&[
        "convert",
        "formats/obj/polyline.obj",
        "-o",
        s(&sq),
        "--fit",
        "0.001",
    ]);
    assert!(
        read(&sq).paths[0].subpaths[0]
            .segments
            .iter()
            .all(|s| matches!(s, Segment::Line(_)))
    );
    let round = d.join("round.obj");
    ok(&[
        "convert",
        "formats/obj/polyline.obj",
        "-o",
        s(&round),
        "--fit",
        "0.001",
        "--fit-corner-angle",
        "100",
    ]);
    let r = read(&round);
    assert!(
        r.paths[0].subpaths[0]
            .segments
            .iter()
            .all(|s| matches!(s, Segment::Bezier(_)))
    );
    assert!(
        run(&["inspect", s(&round), "--require", "g1"])
            .status
            .success()
    );
}

#[test]
fn simplify_flatten_snap_fill_precision_tolerance() {
    let d = scratch("ops");
    // simplify: the noisy scan loses points, stays within the tolerance of the original.
    let out = d.join("simple.obj");
    let o = ok(&[
        "convert",
        "formats/obj/noisy.obj",
        "-o",
        s(&out),
        "--simplify",
        "0.05",
    ]);
    assert!(stderr(&o).contains("simplify: 399 ->"), "{}", stderr(&o));
    let n = read(&out).paths[0].segments().count();
    assert!(n < 100, "{n}");
    // flatten: curves become polylines.
    let out = d.join("flat.obj");
    ok(&[
        "convert",
        "formats/svg/smooth.svg",
        "-o",
        s(&out),
        "--flatten",
        "0.01",
    ]);
    let back = read(&out);
    assert!(
        back.paths[0]
            .segments()
            .all(|s| matches!(s, Segment::Line(_)))
    );
    assert!(std::fs::read_to_string(&out).unwrap().contains("\nl "));
    // snap: four loose lines become one closed square.
    let loose = d.join("loose.obj");
    std::fs::write(&loose, "v 0 0 0\nv 10 0 0\nv 10.004 0 0\nv 10 10 0\nv 10 10 0\nv 0 10 0\nv 0 10.003 0\nv 0 0 0\no a\nl 1 2\no b\nl 3 4\no c\nl 6 5\no d\nl 7 8\n").unwrap();
    let out = d.join("snapped.obj");
    let o = ok(&["convert", s(&loose), "-o", s(&out), "--snap", "0.01"]);
    assert!(
        stderr(&o).contains("3 joints made, 1 subpaths closed"),
        "{}",
        stderr(&o)
    );
    let back = read(&out);
    assert_eq!(back.paths.len(), 1);
    assert!(back.paths[0].subpaths[0].closed);
    // fill: OBJ faces and glTF triangles; SVG refuses (usage error).
    let out = d.join("filled.obj");
    ok(&[
        "convert",
        s(&out.with_file_name("snapped.obj")),
        "-o",
        s(&out),
        "--fill",
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        text.lines().filter(|l| l.starts_with("f ")).count(),
        2,
        "{text}"
    );
    let glb = d.join("filled.glb");
    ok(&[
        "convert",
        s(&d.join("snapped.obj")),
        "-o",
        s(&glb),
        "--fill",
    ]);
    let bytes = std::fs::read(&glb).unwrap();
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let j: Value = serde_json::from_slice(&bytes[20..20 + len]).unwrap();
    let fills: Vec<&Value> = j["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|m| m["primitives"].as_array().unwrap())
        .filter(|p| p["extras"]["batten"].get("fill").is_some())
        .collect();
    assert_eq!(fills.len(), 1);
    // TRIANGLES is mode 4, the default, which glTF writers leave out.
    assert!(fills[0].get("mode").is_none_or(|m| m == 4), "{}", fills[0]);
    assert!(fills[0].get("indices").is_some());
    let o = run(&[
        "convert",
        "formats/svg/smooth.svg",
        "-o",
        s(&d.join("x.svg")),
        "--fill",
    ]);
    assert_eq!(o.status.code(), Some(2));
    // precision: SVG numbers rounded to 2 decimals.
    let out = d.join("p.svg");
    ok(&[
        "convert",
        "formats/obj/wave.obj",
        "-o",
        s(&out),
        "--precision",
        "2",
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    let d_attr = text
        .split(" d=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    for num in d_attr
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter(|t| t.contains('.'))
    {
        assert!(
            num.split('.').nth(1).unwrap().len() <= 2,
            "{num} in {d_attr}"
        );
    }
    // tolerance: a looser one gives fewer pieces for an arc in glTF.
    let count = |tol: &str| {
        let out = d.join(format!("arc{tol}.glb"));
        ok(&[
            "convert",
            "formats/svg/arcs.svg",
            "-o",
            s(&out),
            "--tolerance",
            tol,
        ]);
        read(&out)
            .paths
            .iter()
            .map(|p| p.segments().count())
            .sum::<usize>()
    };
    assert!(count("0.5") < count("0.0001"));
}

#[test]
fn strict_quiet_stdin_stdout_out_dir() {
    let d = scratch("modes");
    let bad = d.join("bad.svg");
    std::fs::write(
        &bad,
        "<svg xmlns=\"http://www.w3.org/2000/svg\">\n<path d=\"M 0 0 L 10 10 L 5 x\"/>\n</svg>\n",
    )
    .unwrap();
    // Lenient keeps what precedes the error; strict stops with file:line:col.
    let o = ok(&["convert", s(&bad), "-o", s(&d.join("lenient.obj"))]);
    assert!(stderr(&o).contains("warning"), "{}", stderr(&o));
    let o = run(&[
        "convert",
        s(&bad),
        "-o",
        s(&d.join("strict.obj")),
        "--strict",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.starts_with(&format!("{}:2:", s(&bad))), "{e}");
    assert!(!d.join("strict.obj").exists());
    // Quiet: nothing on stderr.
    let o = ok(&[
        "convert",
        "formats/obj/wave.obj",
        "-o",
        s(&d.join("q.svg")),
        "--quiet",
    ]);
    assert!(o.stderr.is_empty());
    // Standard input to standard output.
    let o = with_stdin(
        &[
            "convert", "-", "--from", "obj", "-o", "-", "--to", "svg", "-q",
        ],
        "formats/obj/wave.obj",
    );
    assert!(o.status.success());
    let mut doc = io::read_bytes(
        &o.stdout,
        Format::Svg,
        &io::ReadOptions::default().with_strict(true),
    )
    .unwrap();
    doc.to_unit(io::Unit::M);
    assert!(max_diff(&sample("obj/wave.obj"), &doc) < 1e-12);
    // Standard input without --from is a usage error.
    assert_eq!(
        run(&["convert", "-", "-o", s(&d.join("x.svg"))])
            .status
            .code(),
        Some(2)
    );
    // --out-dir with --to.
    let outdir = d.join("many");
    std::fs::create_dir_all(&outdir).unwrap();
    ok(&[
        "convert",
        "formats/obj/wave.obj",
        "formats/svg/smooth.svg",
        "formats/obj/bezier.obj",
        "--out-dir",
        s(&outdir),
        "--to",
        "glb",
    ]);
    for n in ["wave.glb", "smooth.glb", "bezier.glb"] {
        assert!(!read(&outdir.join(n)).paths.is_empty(), "{n}");
    }
    // Usage errors: exit 2.
    for args in [
        vec!["convert", "formats/obj/wave.obj"],
        vec![
            "convert",
            "formats/obj/wave.obj",
            "formats/obj/bezier.obj",
            "-o",
            "x.svg",
        ],
        vec!["convert", "formats/obj/wave.obj", "-o", "x.unknown"],
        vec![
            "convert",
            "formats/obj/wave.obj",
            "-o",
            "x.svg",
            "--fit",
            "-1",
        ],
        vec![
            "convert",
            "formats/obj/wave.obj",
            "-o",
            "x.svg",
            "--basis",
            "nurbs",
        ],
        vec!["inspect"],
        vec!["plot", "formats/obj/wave.obj"],
        vec!["frobnicate"],
    ] {
        assert_eq!(run(&args).status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn a_failing_file_does_not_stop_the_batch() {
    let d = scratch("batch");
    let broken = d.join("broken.obj");
    std::fs::write(
        &broken,
        "v 0 0 0\nv 1 1 1\ncstype bezier\ndeg 3\ncurv 0 1 1 2\nend\n",
    )
    .unwrap();
    let outdir = d.join("out");
    std::fs::create_dir_all(&outdir).unwrap();
    let o = run(&[
        "convert",
        "formats/obj/wave.obj",
        s(&broken),
        "formats/obj/bezier.obj",
        "--out-dir",
        s(&outdir),
        "--to",
        "svg",
        "--strict",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains(&format!("{}:5:", s(&broken))),
        "file and line named: {e}"
    );
    // Lenient (the default): the broken curve is passed over with a warning naming its
    // line, and the file converts.
    let lenient = d.join("lenient");
    std::fs::create_dir_all(&lenient).unwrap();
    let o = run(&[
        "convert",
        s(&broken),
        "--out-dir",
        s(&lenient),
        "--to",
        "svg",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: 5: "), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the curve passed over"),
        "{}",
        stderr(&o)
    );
    assert!(outdir.join("wave.svg").exists() && outdir.join("bezier.svg").exists());
    assert!(!outdir.join("broken.svg").exists(), "no partial output");
    no_temp_files(&outdir);
}

#[test]
fn outputs_are_atomic_and_inputs_protected() {
    let d = scratch("atomic");
    let out = d.join("wave.svg");
    ok(&["convert", "formats/obj/wave.obj", "-o", s(&out)]);
    let before = std::fs::read(&out).unwrap();
    // A failure half-way through writing the new file leaves the old one byte for byte.
    // (The hook exists in debug builds only, which `cargo test` makes.)
    let o = bin()
        .args(["convert", "formats/obj/bezier.obj", "-o", s(&out)])
        .env("BATTEN_FAIL_WRITE_AFTER", "40")
        .output()
        .unwrap();
    if cfg!(debug_assertions) {
        assert_eq!(o.status.code(), Some(1));
        assert!(stderr(&o).contains("injected failure"), "{}", stderr(&o));
        assert_eq!(std::fs::read(&out).unwrap(), before);
    } else {
        // A release binary ignores the variable and writes.
        assert!(o.status.success(), "{}", stderr(&o));
        ok(&["convert", "formats/obj/wave.obj", "-o", s(&out)]);
    }
    no_temp_files(&d);
    // The input is never written over, unless --force.
    let copy = d.join("copy.obj");
    std::fs::copy(
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("formats/obj/wave.obj"),
        &copy,
    )
    .unwrap();
    let original = std::fs::read(&copy).unwrap();
    let o = run(&["convert", s(&copy), "-o", s(&copy), "--basis", "bezier"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("refusing to write over it"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(&copy).unwrap(), original);
    // Also through another name for the same file.
    let alias = d.join(".").join("copy.obj");
    assert_eq!(
        run(&["convert", s(&copy), "-o", s(&alias)]).status.code(),
        Some(1)
    );
    ok(&[
        "convert",
        s(&copy),
        "-o",
        s(&copy),
        "--basis",
        "bezier",
        "--force",
    ]);
    assert!(
        std::fs::read_to_string(&copy)
            .unwrap()
            .contains("cstype bezier")
    );
}

#[test]
fn plot_svg_png_and_compare() {
    let d = scratch("plot");
    let out = d.join("k.svg");
    ok(&["plot", "formats/svg/kinks.svg", "-o", s(&out)]);
    let text = std::fs::read_to_string(&out).unwrap();
    // Joints coloured by class: two C0 kinks (orange circles), one corner (square).
    assert_eq!(text.matches("fill=\"#ff7f0e\"").count(), 2, "{text}");
    assert_eq!(
        text.matches("<rect").count(),
        2,
        "background and one corner"
    );
    assert!(text.contains("stroke-dasharray"), "control polygons");
    // The picture is an SVG batten can read.
    assert!(
        !io::read_bytes(
            text.as_bytes(),
            Format::Svg,
            &io::ReadOptions::default().with_strict(true)
        )
        .unwrap()
        .paths
        .is_empty()
    );
    // After enforcement the kinks are G1 (yellow); corners stay squares at --corner-angle 10.
    let fixed = d.join("fixed.svg");
    ok(&[
        "convert",
        "formats/svg/kinks.svg",
        "-o",
        s(&fixed),
        "--enforce",
        "g1",
    ]);
    let out2 = d.join("fixed-plot.svg");
    ok(&[
        "plot",
        s(&fixed),
        "-o",
        s(&out2),
        "--compare",
        "formats/svg/kinks.svg",
    ]);
    let text = std::fs::read_to_string(&out2).unwrap();
    assert_eq!(text.matches("fill=\"#e6c200\"").count(), 2, "{text}");
    assert!(text.contains("opacity=\"0.6\""), "comparison layer");
    // --corner-angle 100: the 90-degree joint is drawn as a joint, not a corner.
    let out3 = d.join("wide.svg");
    ok(&[
        "plot",
        "formats/svg/kinks.svg",
        "-o",
        s(&out3),
        "--corner-angle",
        "100",
    ]);
    assert_eq!(
        std::fs::read_to_string(&out3)
            .unwrap()
            .matches("<rect")
            .count(),
        1
    );
    // PNG.
    let png = d.join("k.png");
    ok(&["plot", "formats/obj/wave.obj", "-o", s(&png)]);
    let b = std::fs::read(&png).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
    no_temp_files(&d);
}

#[test]
fn help_shows_examples_for_every_subcommand() {
    for sub in ["convert", "inspect", "plot"] {
        let o = ok(&[sub, "--help"]);
        let t = String::from_utf8(o.stdout).unwrap();
        assert!(
            t.contains("Examples:") && t.contains(&format!("batten {sub} ")),
            "{sub}: {t}"
        );
    }
    let t = String::from_utf8(ok(&["--help"]).stdout).unwrap();
    assert!(t.contains("Exit codes"));
}

#[test]
fn an_interrupted_write_leaves_the_old_output_and_no_temp_file() {
    if !cfg!(debug_assertions) {
        eprintln!("skipped: the pause before the rename exists in debug builds only");
        return;
    }
    let d = scratch("interrupt");
    let out = d.join("wave.svg");
    ok(&["convert", "formats/obj/wave.obj", "-o", s(&out)]);
    let before = std::fs::read(&out).unwrap();
    let child = bin()
        .args(["convert", "formats/obj/bezier.obj", "-o", s(&out)])
        .env("BATTEN_PAUSE_BEFORE_RENAME_MS", "20000")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the temporary file is complete and the command waits to rename it.
    let started = std::time::Instant::now();
    let tmp_exists = || {
        std::fs::read_dir(&d).unwrap().any(|e| {
            e.unwrap()
                .file_name()
                .to_string_lossy()
                .contains("batten-tmp")
        })
    };
    while !tmp_exists() {
        assert!(
            started.elapsed().as_secs() < 20,
            "no temporary file appeared"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::thread::sleep(std::time::Duration::from_millis(100));
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(&out).unwrap(),
        before,
        "old output byte for byte"
    );
    no_temp_files(&d);
}

#[test]
fn inspect_names_a_bspline_with_its_knots() {
    let v = inspect_json("formats/obj/bspline.obj", &[]);
    let e = &v["paths"][0];
    assert_eq!(e["kind"], "bspline");
    let b = &e["bsplines"][0];
    assert_eq!(b["degree"], 3);
    assert_eq!(b["knot_count"], 10);
    assert_eq!(b["control_points"], 6);
    assert_eq!(b["clamped"], true);
    let knots = b["knots"].as_array().unwrap();
    assert_eq!(knots.len(), 2);
    for (k, at) in knots.iter().zip([1.0, 3.0]) {
        assert_eq!(k["knot"], at);
        assert_eq!(k["multiplicity"], 1);
        assert_eq!(k["guaranteed"], "C2");
        assert_eq!(k["continuity"], "C2");
    }
    let v = inspect_json("formats/obj/nurbs.obj", &[]);
    let b = &v["paths"][0]["bsplines"][0];
    assert_eq!(v["paths"][0]["kind"], "nurbs");
    assert_eq!(b["rational"], true);
    assert_eq!(b["knots"][1]["multiplicity"], 2);
    assert_eq!(b["knots"][1]["guaranteed"], "C1");
    // The table names it too.
    let out = bin()
        .args(["inspect", "formats/obj/nurbs.obj"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("NURBS of degree 3, 7 control points, 11 knots"),
        "{text}"
    );
    assert!(
        text.contains("knot 2.0 (multiplicity 2): guaranteed C1"),
        "{text}"
    );
}

#[test]
fn flatten_at_a_hopeless_tolerance_fails_fast_with_a_message() {
    let d = scratch("hopeless");
    let input = d.join("far.svg");
    std::fs::write(
        &input,
        "<svg xmlns=\"http://www.w3.org/2000/svg\"><path d=\"M0 0C1e308 0 0 1 1 1\"/></svg>",
    )
    .unwrap();
    let start = std::time::Instant::now();
    let o = run(&[
        "convert",
        s(&input),
        "-o",
        s(&d.join("out.obj")),
        "--flatten",
        "0.01",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("flatten: path 0 subpath 0") && err.contains("2^24"),
        "{err}"
    );
    assert!(start.elapsed().as_secs_f64() < 5.0);
}

/// `convert` to DXF: `--to dxf` with `--out-dir`, `-o x.dxf`, and `--dxf-version r12`; an
/// Inkscape-style drawing in mm comes out upright in mm, and R12 says what it flattened.
#[test]
fn convert_writes_dxf_r2000_and_r12() {
    let d = scratch("dxf");
    let input = "formats/svg/drawing-mm.svg";
    ok(&["convert", input, "--to", "dxf", "--out-dir", s(&d)]);
    let out = d.join("drawing-mm.dxf");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("$ACADVER\n1\nAC1015\n"));
    assert!(text.contains("$INSUNITS\n70\n4\n"), "mm");
    let v = inspect_json(s(&out), &[]);
    assert_eq!(v["unit"], "mm");
    // The drawing's first path starts at (10, 45) mm, y up (SVG y = 5 from the top of 50).
    let doc = io::read_file(&out, None).unwrap();
    let start = doc.paths[0].subpaths[0].segments[0].start();
    assert!(
        (start - batten::DVec3::new(10.0, 45.0, 0.0)).length() < 1e-12,
        "{start}"
    );
    let r12 = d.join("r12.dxf");
    let o = ok(&["convert", input, "-o", s(&r12), "--dxf-version", "r12"]);
    assert!(std::fs::read_to_string(&r12).unwrap().contains("AC1009"));
    assert!(
        stderr(&o).contains("R12 has no $INSUNITS"),
        "{}",
        stderr(&o)
    );
    assert_eq!(io::read_file(&r12, None).unwrap().frame.unit, io::Unit::Mm);
    no_temp_files(&d);
}

/// The class of inputs that once ran for minutes: one coordinate of 1e20 (also 1e300 and a
/// subnormal) in an OBJ rational Bezier curve, an OBJ trimming curve, an SVG cubic and an
/// SVG arc. Each converts to every output format, plain and with --flatten, --fit,
/// --enforce and R12 DXF, ending with exit 0 or 1 (and a message for 1). A run that takes
/// over 10 s is killed and fails the test; the slowest run is printed.
#[test]
#[ignore = "slow: 240 runs of the command (11 s in a debug build); CI runs it"]
fn hostile_magnitudes_convert_with_bounded_work() {
    let d = scratch("hostile");
    let mut inputs = Vec::new();
    for x in ["99999999999999999999", "1e300", "5e-324"] {
        let files = [
            (
                "rat.obj",
                format!(
                    "v 0 0 0 1\nv {x} 1 0 0.7\nv 2 0 0 1\ncstype rat bezier\ndeg 2\ncurv 0 1 1 2 3\nparm u 0 1\nend\n"
                ),
            ),
            (
                "trim.obj",
                format!(
                    "vp 0 0\nvp {x} 1\nvp 1 1\ncstype bezier\ndeg 2\ncurv2 1 2 3\nparm u 0 1\nend\nv 0 0 0\nv 1 0 0\nl 1 2\n"
                ),
            ),
            (
                "cubic.svg",
                format!(
                    "<svg xmlns='http://www.w3.org/2000/svg'><path d='M0 0 C {x} 1 2 3 4 5 L 7 8'/></svg>"
                ),
            ),
            (
                "arc.svg",
                format!(
                    "<svg xmlns='http://www.w3.org/2000/svg'><path d='M0 0 A {x} 5 0 1 1 4 5 L 0 9'/></svg>"
                ),
            ),
        ];
        for (name, text) in files {
            let f = d.join(format!("{x}-{name}"));
            std::fs::write(&f, text).unwrap();
            inputs.push(f);
        }
    }
    let mut slowest = (std::time::Duration::ZERO, String::new());
    for f in &inputs {
        for out in ["svg", "obj", "glb", "dxf"] {
            for opts in [
                &[][..],
                &["--flatten", "0.01"],
                &["--fit", "0.01"],
                &["--enforce", "g1"],
                &["--dxf-version", "r12"],
            ] {
                let o = d.join(format!("out.{out}"));
                let mut args = vec!["convert", s(f), "-o", s(&o), "--force", "-q"];
                args.extend_from_slice(opts);
                let start = std::time::Instant::now();
                let mut child = bin()
                    .args(&args)
                    .stderr(std::process::Stdio::piped())
                    .spawn()
                    .unwrap();
                let status = loop {
                    if let Some(st) = child.try_wait().unwrap() {
                        break st;
                    }
                    if start.elapsed() > std::time::Duration::from_secs(10) {
                        child.kill().unwrap();
                        panic!("{args:?} ran over 10 s");
                    }
                    std::thread::sleep(std::time::Duration::from_millis(5));
                };
                let took = start.elapsed();
                let mut err = String::new();
                std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
                match status.code() {
                    Some(0) => {}
                    Some(1) => {
                        assert!(!err.trim().is_empty(), "{args:?}: exit 1 without a message")
                    }
                    c => panic!("{args:?}: exit {c:?}: {err}"),
                }
                if took > slowest.0 {
                    slowest = (took, format!("{args:?}"));
                }
            }
        }
    }
    println!(
        "{} runs; the slowest took {:?}: {}",
        inputs.len() * 20,
        slowest.0,
        slowest.1
    );
}

/// An input over `io::MAX_INPUT_BYTES` is refused by name, before it is read.
#[test]
fn inputs_over_the_limit_are_refused_by_name() {
    let d = scratch("big");
    let p = d.join("big.svg");
    std::fs::File::create(&p)
        .unwrap()
        .set_len(io::MAX_INPUT_BYTES + 1)
        .unwrap();
    let o = run(&["inspect", s(&p)]);
    std::fs::remove_file(&p).unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("big.svg: 1073741825 bytes"),
        "{}",
        stderr(&o)
    );
}

/// Outputs go through a temporary file with a random name created with `O_EXCL`: links
/// planted beside the output, at the old guessable names and at the output itself, are not
/// written through.
#[cfg(unix)]
#[test]
fn planted_symlinks_are_not_followed() {
    let d = scratch("symlinks");
    let victim = d.join("victim.txt");
    std::fs::write(&victim, b"keep me").unwrap();
    let out = d.join("out.svg");
    // The names the command used before it used tempfile, for the next few process ids.
    let me = std::process::id();
    for pid in me..me + 200 {
        for k in 0..2 {
            let name = d.join(format!(".out.svg.{pid}-{k}.batten-tmp"));
            std::os::unix::fs::symlink(&victim, name).unwrap();
        }
    }
    ok(&["convert", "formats/obj/wave.obj", "-o", s(&out)]);
    assert_eq!(std::fs::read(&victim).unwrap(), b"keep me");
    assert!(std::fs::read_to_string(&out).unwrap().contains("<path"));
    // The output itself a link: replaced by the new file, the link's target untouched.
    std::fs::remove_file(&out).unwrap();
    std::os::unix::fs::symlink(&victim, &out).unwrap();
    ok(&["convert", "formats/obj/wave.obj", "-o", s(&out)]);
    assert_eq!(std::fs::read(&victim).unwrap(), b"keep me");
    assert!(
        !std::fs::symlink_metadata(&out)
            .unwrap()
            .file_type()
            .is_symlink()
    );
}

/// `inspect --summary` counts what the full report lists: subpaths, segments, joints by
/// class, corners; its largest angle and gap are the full report's largest among joints
/// that are not corners; under `--require` it counts the joints the full run names.
#[test]
fn inspect_summary_counts_what_the_full_report_lists() {
    let schema: Value = load_schema("inspect-summary.schema.json");
    let mut listed_some = false;
    for f in [
        "formats/svg/kinks.svg",
        "formats/svg/arcs.svg",
        "formats/obj/wave.obj",
        "formats/obj/noisy.obj",
        "formats/obj/circle.obj",
        "formats/dxf/plate.dxf",
        "formats/svg/corners.svg",
        "formats/svg/drawing-mm.svg",
        "formats/obj/nurbs.obj",
    ] {
        let full = inspect_json(f, &[]);
        let sum = inspect_json(f, &["--summary", "--require", "g1"]);
        check_schema(&sum, &schema, "$");
        let entries = full["paths"].as_array().unwrap();
        assert_eq!(sum["subpaths"], entries.len(), "{f}");
        let segments: u64 = entries
            .iter()
            .map(|e| e["segments"].as_u64().unwrap())
            .sum();
        assert_eq!(sum["segments"], segments, "{f}");
        let joints: Vec<&Value> = entries
            .iter()
            .flat_map(|e| e["joints"].as_array().unwrap())
            .collect();
        assert_eq!(sum["joints"], joints.len(), "{f}");
        for class in ["none", "C0", "G1", "C1", "G2", "C2"] {
            let n = joints.iter().filter(|j| j["continuity"] == class).count();
            assert_eq!(sum["classes"][class], n, "{f} {class}");
        }
        let smooth: Vec<&&Value> = joints.iter().filter(|j| j["corner"] == false).collect();
        assert_eq!(sum["corners"], joints.len() - smooth.len(), "{f}");
        let max_angle = smooth
            .iter()
            .map(|j| j["angle_deg"].as_f64().unwrap())
            .fold(f64::NEG_INFINITY, f64::max);
        let angles = sum["largest_angles"].as_array().unwrap();
        assert_eq!(angles.len(), smooth.len().min(10), "{f}");
        if let Some(top) = angles.first() {
            assert_eq!(top["angle_deg"].as_f64().unwrap(), max_angle, "{f}");
            let e = &entries
                .iter()
                .find(|e| e["path"] == top["path"] && e["subpath"] == top["subpath"])
                .unwrap();
            let mut top = top.clone();
            let o = top.as_object_mut().unwrap();
            o.remove("path");
            o.remove("subpath");
            assert!(e["joints"].as_array().unwrap().contains(&top), "{f}: {top}");
            listed_some = true;
        }
        let max_gap = smooth
            .iter()
            .map(|j| j["gap"].as_f64().unwrap())
            .fold(0.0, f64::max);
        match sum["largest_gaps"].as_array().unwrap().first() {
            Some(g) => assert_eq!(g["gap"].as_f64().unwrap(), max_gap, "{f}"),
            None => assert_eq!(max_gap, 0.0, "{f}"),
        }
        // The full run names each joint below G1 on a line of its own.
        let o = run(&["inspect", f, "--require", "g1"]);
        let named = String::from_utf8_lossy(&o.stderr)
            .lines()
            .filter(|l| l.contains(", below G1 ("))
            .count();
        assert_eq!(sum["below"]["count"], named, "{f}");
        assert_eq!(
            sum["below"]["first"].as_array().unwrap().len(),
            named.min(10),
            "{f}"
        );
        let s = run(&["inspect", f, "--summary", "--require", "g1"]);
        assert_eq!(s.status.code(), o.status.code(), "{f}");
    }
    assert!(listed_some);
}
