//! The OBJ reader and writer: the specification's examples, real polyline files, round
//! trips of every curve type, and malformed input.

mod common;

use batten::io::obj::{self, CurveType, WriteOptions};
use batten::io::{Document, Error};
use batten::{CurveKind, DVec3, Path, Segment, Vector};
use proptest::prelude::*;
use std::path::PathBuf;

fn corpus() -> Option<PathBuf> {
    let dir = PathBuf::from(std::env::var_os("BATTEN_CORPUS")?);
    dir.is_dir().then_some(dir)
}

fn read(text: &str) -> Document {
    obj::read(text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// The point at global parameter `t` of a path's first subpath.
fn at(path: &Path, t: f64) -> DVec3 {
    let sub = &path.subpaths[0];
    let k = sub.knots().unwrap();
    let i = (0..sub.segments.len()).rfind(|&i| k[i] <= t).unwrap_or(0);
    sub.segments[i].eval((t - k[i]) / (k[i + 1] - k[i]))
}

/// The point at global parameter `t` of whichever path of a document covers `t` (the
/// later one where two meet), for curves that a writer split at their gaps.
fn at_doc(doc: &Document, t: f64) -> DVec3 {
    let p = doc
        .paths
        .iter()
        .rfind(|p| {
            let (lo, hi) = knot_range(p);
            lo <= t && t <= hi
        })
        .unwrap_or(&doc.paths[0]);
    at(p, t)
}

fn knot_range(path: &Path) -> (f64, f64) {
    let k = path.subpaths[0].knots().unwrap();
    (k[0], k[k.len() - 1])
}

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).length() <= tol
}

#[test]
fn the_specifications_bezier_and_cardinal_examples() {
    let Some(dir) = corpus() else {
        common::corpus_missing("OBJ spec examples");
        return;
    };
    // 13 control points, 4 cubic segments over u in [0, 4]. Expected values by hand from
    // the Bezier formula: segment ends are control points 1, 4, 7, 10, 13; segment
    // midpoints are (b0 + 3 b1 + 3 b2 + b3) / 8.
    let doc =
        read(&std::fs::read_to_string(dir.join("obj/spec/ff-02-bezier-curve-13cp.obj")).unwrap());
    let p = &doc.paths[0];
    assert_eq!(p.source.as_ref().unwrap().kind, CurveKind::Bezier);
    let ends = [
        (-2.3, 1.95),
        (-1.53, -1.49),
        (0.07, 0.25),
        (1.62, -1.59),
        (2.9, 1.98),
    ];
    for (u, (x, y)) in ends.iter().enumerate() {
        assert!(
            close(at(p, u as f64), DVec3::new(*x, *y, 0.0), 1e-15),
            "u = {u}"
        );
    }
    let mids = [
        (-2.18125, -0.2125),
        (-0.745, -0.62),
        (0.85625, -0.67),
        (2.48875, -0.28875),
    ];
    for (s, (x, y)) in mids.iter().enumerate() {
        assert!(
            close(at(p, s as f64 + 0.5), DVec3::new(*x, *y, 0.0), 1e-14),
            "u = {s}.5"
        );
    }
    // Cardinal: 6 points, 3 segments over [0, 3] through points 2..5; midpoints by hand
    // from the Catmull-Rom weights at 1/2: (-c0 + 9 c1 + 9 c2 - c3) / 16.
    let doc =
        read(&std::fs::read_to_string(dir.join("obj/spec/sup-cardinal-curve-30.obj")).unwrap());
    let p = &doc.paths[0];
    assert_eq!(p.source.as_ref().unwrap().kind, CurveKind::CatmullRom);
    let through = [(0.94, 1.34), (-0.67, 0.82), (-0.77, -0.94), (1.03, -1.35)];
    for (u, (x, y)) in through.iter().enumerate() {
        assert!(
            close(at(p, u as f64), DVec3::new(*x, *y, 0.0), 1e-15),
            "u = {u}"
        );
    }
    let mids = [
        (0.039375, 1.19375),
        (-0.933125, -0.066875),
        (-0.00375, -1.2575),
    ];
    for (s, (x, y)) in mids.iter().enumerate() {
        assert!(
            close(at(p, s as f64 + 0.5), DVec3::new(*x, *y, 0.0), 1e-14),
            "u = {s}.5"
        );
    }
}

fn vertex_lists(path: &Path) -> Vec<Vec<DVec3>> {
    path.subpaths
        .iter()
        .map(|s| {
            let mut v = vec![s.segments[0].start()];
            v.extend(s.segments.iter().map(|g| g.end()));
            v
        })
        .collect()
}

#[test]
fn real_polyline_files() {
    let Some(dir) = corpus() else {
        common::corpus_missing("OBJ polyline files");
        return;
    };
    let load =
        |name: &str| read(&std::fs::read_to_string(dir.join("obj/polylines").join(name)).unwrap());
    let cube = [
        (-0.5, -0.5, 0.5),
        (-0.5, -0.5, -0.5),
        (-0.5, 0.5, -0.5),
        (-0.5, 0.5, 0.5),
        (0.5, -0.5, 0.5),
        (0.5, -0.5, -0.5),
        (0.5, 0.5, -0.5),
        (0.5, 0.5, 0.5),
    ]
    .map(|(x, y, z)| DVec3::new(x, y, z));
    let seqs = |ix: &[[usize; 4]]| -> Vec<Vec<DVec3>> {
        ix.iter()
            .map(|r| r.iter().map(|i| cube[i - 1]).collect())
            .collect()
    };
    let lines = [
        [4, 3, 2, 1],
        [2, 6, 5, 1],
        [3, 7, 6, 2],
        [8, 7, 3, 4],
        [5, 8, 4, 1],
        [6, 7, 8, 5],
    ];
    let doc = load("assimp-testline.obj");
    assert_eq!(doc.paths.len(), 1);
    assert_eq!(vertex_lists(&doc.paths[0]), seqs(&lines));
    // The mixed file has the same lines, plus points and faces that are counted.
    let doc = load("assimp-testmixed.obj");
    assert_eq!(vertex_lists(&doc.paths[0]), seqs(&lines));
    let w = doc
        .warnings
        .iter()
        .map(|w| w.message.clone())
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        w.contains("6 faces") && w.contains("6 point elements"),
        "{w}"
    );
    // Negative (relative) indices.
    let doc = load("tobj-lines.obj");
    let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
    assert_eq!(doc.paths[0].name.as_deref(), Some("Lines"));
    assert_eq!(
        vertex_lists(&doc.paths[0]),
        vec![vec![a, b], vec![b, c], vec![c, a]]
    );
    // Blender's wireframe export: twelve 2-point lines.
    let doc = load("trimesh-obj_wireframe.obj");
    let v = vertex_lists(&doc.paths[0]);
    assert_eq!(v.len(), 12);
    assert_eq!(
        v[0],
        vec![DVec3::new(-1.0, -1.0, -1.0), DVec3::new(-1.0, -1.0, 1.0)]
    );
    assert_eq!(
        v[11],
        vec![DVec3::new(1.0, -1.0, 1.0), DVec3::new(1.0, -1.0, -1.0)]
    );
    // A group name.
    let doc = load("tinyobjloader-line-prim.obj");
    assert_eq!(doc.paths[0].name.as_deref(), Some("g0"));
    let v = vertex_lists(&doc.paths[0]);
    assert_eq!(v.len(), 2);
    assert_eq!(v[1][3], DVec3::new(2.0, 2.0, 0.0));
}

fn sample(name: &str) -> Document {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("formats/obj")
        .join(name);
    read(&std::fs::read_to_string(p).unwrap())
}

#[test]
fn our_samples_read_as_documented() {
    let circle = sample("circle.obj");
    let c = &circle.paths[0];
    assert!(matches!(
        c.source.as_ref().unwrap().kind,
        CurveKind::BSpline
    ));
    assert!(c.source.as_ref().unwrap().rational);
    // One NURBS segment of four quadratic spans, kept as the file gives it.
    assert_eq!(c.subpaths[0].segments.len(), 1);
    assert_eq!(c.subpaths[0].segments[0].pieces().len(), 4);
    for k in 0..=100 {
        let p = at(c, k as f64 / 100.0);
        assert!((p.length() - 1.0).abs() <= 1e-15, "{p}");
    }
    let parabola = &sample("taylor.obj").paths[0];
    for k in 0..=10 {
        let t = k as f64 / 10.0;
        assert!(close(at(parabola, t), DVec3::new(t, t * t, 0.0), 1e-15));
    }
    let hermite = &sample("hermite.obj").paths[0];
    assert!(close(at(hermite, 1.0), DVec3::new(2.0, 0.0, 0.0), 0.0));
    let d = hermite.subpaths[0].segments[1].eval_derivative(0.0);
    assert!(
        close(d, DVec3::new(1.0, -1.0, 0.0), 1e-15),
        "tangent at p1: {d}"
    );
    let wave = &sample("wave.obj").paths[0];
    assert_eq!(wave.subpaths[0].segments.len(), 4);
    let bez = &sample("bezier.obj").paths[0];
    assert!(close(at(bez, 1.0), DVec3::new(3.0, 0.0, 0.0), 0.0));
    let poly = sample("polyline.obj");
    assert!(poly.paths[0].subpaths[0].closed);
    assert_eq!(
        poly.paths[1].metadata,
        vec![("group".to_string(), "zigzag".to_string())]
    );
}

#[test]
fn bspline_matches_the_geomdl_oracle() {
    // oracles.md section F (geomdl test_curve.py, delta 1e-3).
    let text = "v 5 5 0\nv 10 10 0\nv 20 15 0\nv 35 15 0\nv 45 10 0\nv 50 5 0\ncstype bspline\ndeg 3\ncurv 0 1 1 2 3 4 5 6\nparm u 0 0 0 0 0.33 0.66 1 1 1 1\nend\n";
    let p = &read(text).paths[0];
    for (u, x, y) in [
        (0.0, 5.0, 5.0),
        (0.3, 18.617, 13.377),
        (0.5, 27.645, 14.691),
        (0.6, 32.143, 14.328),
        (1.0, 50.0, 5.0),
    ] {
        let q = at(p, u);
        assert!(
            (q.x - x).abs() <= 1e-3 && (q.y - y).abs() <= 1e-3,
            "u = {u}: {q}"
        );
    }
}

#[test]
fn cardinal_and_taylor_cross_check_with_the_basis_module() {
    for (file, ty) in [
        ("wave.obj", CurveType::Cardinal),
        ("taylor.obj", CurveType::Taylor),
    ] {
        let original = sample(file);
        let as_bezier =
            obj::to_string(&original.paths, &original.frame, &WriteOptions::default()).unwrap();
        let bezier_doc = read(&as_bezier);
        assert_eq!(
            bezier_doc.paths[0].source.as_ref().unwrap().kind,
            CurveKind::Bezier
        );
        let back = obj::to_string(
            &bezier_doc.paths,
            &bezier_doc.frame,
            &WriteOptions::default().with_curve_type(ty),
        )
        .unwrap();
        let src = std::fs::read_to_string(
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("formats/obj")
                .join(file),
        )
        .unwrap();
        let verts = |t: &str| -> Vec<DVec3> {
            t.lines()
                .filter(|l| l.starts_with("v "))
                .map(|l| {
                    let c: Vec<f64> = l
                        .split_whitespace()
                        .skip(1)
                        .map(|x| x.parse().unwrap())
                        .collect();
                    DVec3::new(c[0], c[1], c[2])
                })
                .collect()
        };
        let (a, b) = (verts(&src), verts(&back));
        assert_eq!(a.len(), b.len(), "{file}");
        for (p, q) in a.iter().zip(&b) {
            assert!(close(*p, *q, 1e-14 * 10.0), "{file}: {p} vs {q}");
        }
    }
}

#[test]
fn types_that_cannot_hold_a_curve_say_where() {
    let doc = sample("bezier.obj");
    match obj::to_string(
        &doc.paths,
        &doc.frame,
        &WriteOptions::default().with_curve_type(CurveType::Cardinal),
    ) {
        Err(Error::Unrepresentable { path: 0, message }) => {
            assert!(message.contains("joint 1"), "{message}")
        }
        other => panic!("{other:?}"),
    }
    // The sample is C1 in each segment's own parameter, so Hermite holds it exactly ...
    let text = obj::to_string(
        &doc.paths,
        &doc.frame,
        &WriteOptions::default().with_curve_type(CurveType::Hermite),
    )
    .unwrap();
    let p = &read(&text).paths[0];
    for k in 0..=20 {
        let t = k as f64 / 10.0;
        assert!(close(at(p, t), at(&doc.paths[0], t), 1e-12));
    }
    // ... but not a curve with a kink at its joint.
    let kinked = read(
        "v 0 0 0\nv 1 1 0\nv 2 1 0\nv 3 0 0\nv 3 -1 0\nv 4 -1 0\nv 5 0 0\ncstype bezier\ndeg 3\ncurv 0 2 1 2 3 4 5 6 7\nparm u 0 1 2\nend\n",
    );
    match obj::to_string(
        &kinked.paths,
        &kinked.frame,
        &WriteOptions::default().with_curve_type(CurveType::Hermite),
    ) {
        Err(Error::Unrepresentable { message, .. }) => {
            assert!(message.contains("joint 1"), "{message}")
        }
        other => panic!("{other:?}"),
    }
}

/// Random curves of one type, as OBJ text.
fn curve_text(
    kind: usize,
    degree: usize,
    rational: bool,
    pts: &[(f64, f64, f64, f64)],
    segs: usize,
    mat: &[f64],
) -> String {
    let n = if kind == 1 { 3 } else { degree };
    let (count, name, extra, parm): (usize, &str, String, Vec<f64>) = match kind {
        0 => (
            segs * n + 1,
            "bezier",
            String::new(),
            (0..=segs).map(|i| i as f64 * 0.75).collect(),
        ),
        1 => (
            segs + 3,
            "cardinal",
            String::new(),
            (0..=segs)
                .map(|i| i as f64 + 0.5 * (i % 2) as f64)
                .collect(),
        ),
        2 => (
            segs * (n + 1),
            "taylor",
            String::new(),
            (0..=segs).map(|i| i as f64).collect(),
        ),
        3 => {
            let m: Vec<String> = mat[..(n + 1) * (n + 1)]
                .iter()
                .map(|x| x.to_string())
                .collect();
            (
                (segs - 1) * (n + 1) + n + 1,
                "bmatrix",
                format!("step {}\nbmat u {}\n", n + 1, m.join(" ")),
                (0..=segs).map(|i| i as f64).collect(),
            )
        }
        _ => {
            let count = segs + n;
            // Clamped knots with interior knots of multiplicity 1..=n mixed in.
            let mut x = vec![0.0; n + 1];
            let interior = count - n - 1;
            for i in 0..interior {
                x.push(1.0 + (i / n.min(2)) as f64);
            }
            let last = x[x.len() - 1] + 1.0;
            x.extend(std::iter::repeat_n(last, n + 1));
            (count, "bspline", String::new(), x)
        }
    };
    let mut t = String::new();
    for p in pts.iter().cycle().take(count) {
        if rational {
            t.push_str(&format!("v {} {} {} {}\n", p.0, p.1, p.2, p.3));
        } else {
            t.push_str(&format!("v {} {} {}\n", p.0, p.1, p.2));
        }
    }
    let idx: Vec<String> = (1..=count).map(|i| i.to_string()).collect();
    let (u0, u1) = if kind == 4 {
        (parm[n], parm[count])
    } else {
        (parm[0], parm[parm.len() - 1])
    };
    let rat = if rational { "rat " } else { "" };
    let parm: Vec<String> = parm.iter().map(|x| x.to_string()).collect();
    t.push_str(&format!(
        "cstype {rat}{name}\ndeg {n}\n{extra}curv {u0} {u1} {}\nparm u {}\nend\n",
        idx.join(" "),
        parm.join(" ")
    ));
    t
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn every_type_round_trips(
        kind in 0usize..5,
        degree in 1usize..=5,
        rational in any::<bool>(),
        segs in 1usize..5,
        pts in prop::collection::vec((-1e3..1e3f64, -1e3..1e3f64, -1e3..1e3f64, 0.5..2.0f64), 30),
        noise in prop::collection::vec(-0.2..0.2f64, 36),
    ) {
        // A well-conditioned basis matrix: identity plus small entries. Rational curves
        // take the Bernstein matrix in OBJ layout instead (row i: the coefficients of
        // B_i^n in 1, t, t^2, ...), whose positive basis keeps the weights positive.
        let n1 = degree + 1;
        let mat: Vec<f64> = if rational {
            let c = batten::bezier::binomials(degree);
            (0..n1 * n1).map(|k| {
                let (i, j) = (k / n1, k % n1);
                // B_i^n(t) = C(n,i) t^i (1-t)^(n-i): coefficient of t^j for j >= i.
                if j < i { 0.0 } else {
                    let m = j - i;
                    let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
                    c[i] * batten::bezier::binomials(degree - i)[m] * sign
                }
            }).chain(std::iter::repeat(0.0)).take(36).collect()
        } else {
            (0..36).map(|k| if k < n1 * n1 && k % (n1 + 1) == 0 { 1.0 + noise[k] } else { noise[k] }).collect()
        };
        let text = curve_text(kind, degree, rational, &pts, segs, &mat);
        let first = read(&text);
        let written = obj::to_string(&first.paths, &first.frame, &WriteOptions::default().with_curve_type(CurveType::Source)).unwrap();
        let second = read(&written);
        prop_assert_eq!(second.paths.len(), 1, "{}", written);
        let (a, b) = (&first.paths[0], &second.paths[0]);
        prop_assert_eq!(a.source.as_ref().map(|s| std::mem::discriminant(&s.kind)), b.source.as_ref().map(|s| std::mem::discriminant(&s.kind)));
        prop_assert_eq!(a.source.as_ref().unwrap().rational, b.source.as_ref().unwrap().rational);
        let (lo, hi) = knot_range(a);
        prop_assert_eq!((lo, hi), knot_range(b));
        let size = a.subpaths[0].segments.iter().flat_map(|s| s.control_points().unwrap()).map(|p| p.max_abs()).fold(1.0, f64::max);
        for k in 0..=40 {
            let t = lo + (hi - lo) * k as f64 / 40.0;
            let (p, q) = (at(a, t), at(b, t));
            prop_assert!((p - q).max_abs() <= 1e-12 * size, "t={t}: {p} vs {q}\n{text}\n{written}");
        }
        // Bezier, B-spline and Taylor can hold any curve: write each and compare.
        for ty in [CurveType::Bezier, CurveType::BSpline, CurveType::Taylor] {
            let w = obj::to_string(&first.paths, &first.frame, &WriteOptions::default().with_curve_type(ty.clone())).unwrap();
            let c = read(&w);
            for k in 0..=20 {
                let t = lo + (hi - lo) * k as f64 / 20.0;
                prop_assert!((at(a, t) - at_doc(&c, t)).max_abs() <= 1e-12 * size, "{ty:?} at {t}");
            }
        }
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let _ = obj::read_bytes(&bytes);
    }

    #[test]
    fn statement_soup_never_panics(lines in prop::collection::vec(prop::sample::select(vec![
        "v 1 2 3", "v 0 0 0 2", "vp 0.5", "l 1 2", "l -1 -2 -3", "cstype bezier", "cstype rat bspline", "cstype cardinal",
        "cstype taylor", "cstype bmatrix", "deg 1", "deg 3", "deg 2", "step 1", "step 2", "bmat u 1 0 0 1",
        "curv 0 1 1 2", "curv 0 1 1 2 3 4", "curv 0 2 1 2 3 4 5 6 7", "curv2 1 2", "parm u 0 1", "parm u 0 0 1 1",
        "parm u 0 1 2", "parm u 0 0 0 0 1 1 1 1", "end", "surf 0 1 0 1 1 2", "f 1 2 3", "o x", "g y", "\\", "# c",
    ]), 0..40)) {
        let text = lines.join("\n");
        if let Ok(doc) = obj::read(&text) {
            let _ = obj::to_string(&doc.paths, &doc.frame, &WriteOptions::default().with_curve_type(CurveType::Source));
        }
    }
}

/// Malformed files: each must fail at the given line with a message containing the text.
#[test]
fn malformed_files_are_rejected_with_their_rule() {
    let v4 = "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 3 0 0\n";
    let cases: Vec<(String, usize, &str)> = vec![
        ("v 1 2\n".into(), 1, "expected 'v x y z [w]'"),
        ("v 1 2 3 4 5\n".into(), 1, "found 5 numbers"),
        ("v 1 two 3\n".into(), 1, "'two' is not a number"),
        ("v nan 0 0\n".into(), 1, "not a finite number"),
        ("v inf 0 0\n".into(), 1, "not a finite number"),
        ("v 1e999 0 0\n".into(), 1, "not a finite number"),
        ("v 0 0 0\nl 1\n".into(), 2, "at least 2 vertices"),
        ("v 0 0 0\nl 1 2\n".into(), 2, "index 2 is out of range"),
        ("v 0 0 0\nl 1 0\n".into(), 2, "index 0 is out of range"),
        ("v 0 0 0\nl 1 -2\n".into(), 2, "index -2 is out of range"),
        ("v 0 0 0\nl 1 x\n".into(), 2, "not a vertex index"),
        ("cstype spline\n".into(), 1, "unknown curve type 'spline'"),
        ("cstype\n".into(), 1, "cstype needs a type"),
        ("deg 0\n".into(), 1, "degree 0: must be 1 to 20"),
        ("deg 21\n".into(), 1, "degree 21: must be 1 to 20"),
        ("deg -1\n".into(), 1, "not a whole number"),
        ("deg\n".into(), 1, "deg needs a degree"),
        ("step 0\n".into(), 1, "not a positive whole number"),
        ("bmat u 1 0 0 1\n".into(), 1, "bmat before deg"),
        ("deg 1\nbmat u 1 0 0\n".into(), 2, "needs 4 values, found 3"),
        ("deg 1\nbmat w 1 0 0 1\n".into(), 2, "must be u or v"),
        (
            format!("{v4}curv 0 1 1 2 3 4\nend\n"),
            5,
            "curv before cstype",
        ),
        (
            format!("{v4}cstype bezier\ndeg 3\ncurv 0 1 1 2 3\nparm u 0 1\nend\n"),
            7,
            "needs k*3 + 1",
        ),
        (
            format!("{v4}cstype bezier\ndeg 3\ncurv 0 1 1 2 3 4\nend\n"),
            7,
            "without 'parm u'",
        ),
        (
            format!("{v4}cstype bezier\ndeg 3\ncurv 0 1 1 2 3 4\nparm u 0 1 2\nend\n"),
            7,
            "needs 2 parameter values, found 3",
        ),
        (
            format!("{v4}cstype bezier\ndeg 1\ncurv 0 2 1 2 3\nparm u 0 1 1\nend\n"),
            7,
            "parm values must increase",
        ),
        (
            format!("{v4}cstype bezier\ndeg 3\ncurv 1 0 1 2 3 4\n"),
            7,
            "must be greater than the start",
        ),
        (
            format!("{v4}cstype bezier\ndeg 3\ncurv 0 5 1 2 3 4\nparm u 0 1\nend\n"),
            7,
            "outside the parameter values",
        ),
        (
            format!("{v4}cstype bezier\ndeg 3\ncurv 0 1 1 2 3 9\n"),
            7,
            "index 9 is out of range",
        ),
        (
            format!("{v4}cstype bezier\ndeg 3\ncurv 0 1 1 2 3 4\nparm u 0 1\n"),
            7,
            "no 'end'",
        ),
        (
            format!("{v4}cstype bezier\ndeg 3\ncurv 0 1 1 2 3 4\ncurv 0 1 1 2 3 4\n"),
            8,
            "before the curve at line 7",
        ),
        ("end\n".into(), 1, "'end' without a curve"),
        ("parm u 0 1\n".into(), 1, "parm outside a curve"),
        (
            format!("{v4}cstype cardinal\ncurv 0 1 1 2 3\nparm u 0 1\nend\n"),
            6,
            "at least 4",
        ),
        (
            format!("{v4}cstype cardinal\ncurv 0 1 1 2 3 4\nparm u 0 1 2\nend\n"),
            6,
            "needs 2 parameter values, found 3",
        ),
        (
            format!("{v4}cstype taylor\ndeg 2\ncurv 0 1 1 2 3 4\nparm u 0 1\nend\n"),
            7,
            "needs k*3",
        ),
        (
            format!("{v4}cstype bmatrix\ndeg 1\ncurv 0 1 1 2\nparm u 0 1\nend\n"),
            7,
            "without step",
        ),
        (
            format!("{v4}cstype bmatrix\ndeg 1\nstep 1\ncurv 0 1 1 2\nparm u 0 1\nend\n"),
            8,
            "without 'bmat u'",
        ),
        (
            format!("{v4}cstype bspline\ndeg 2\ncurv 0 1 1 2 3 4\nparm u 0 0 0 1 1 1\nend\n"),
            7,
            "needs 7 knots",
        ),
        (
            format!("{v4}cstype bspline\ndeg 1\ncurv 0 1 1 2 3 4\nparm u 0 0 1 0.5 1 1\nend\n"),
            7,
            "must not decrease",
        ),
        (
            format!("{v4}cstype bspline\ndeg 1\ncurv 0 1 1 2 3 4\nparm u 0 0 0.5 0.5 1 1\nend\n"),
            7,
            "multiplicity 2",
        ),
        (
            format!("{v4}cstype bspline\ndeg 1\ncurv -1 1 1 2 3 4\nparm u 0 0 0.3 0.6 1 1\nend\n"),
            7,
            "inside the knot range",
        ),
        ("v 0 0 0 \\\n".into(), 1, "continuation"),
        (
            "v 0 0 0 -1\nv 1 0 0 1\ncstype rat bezier\ndeg 1\ncurv 0 1 1 2\nparm u 0 1\nend\n"
                .into(),
            5,
            "weight -1",
        ),
    ];
    assert!(cases.len() >= 30);
    let strict = obj::ReadOptions::strict(true);
    for (text, line, needle) in &cases {
        // Lenient (the default): the same problem is a warning on the same line, and
        // nothing is kept that the file does not say; or, for a limit, the same error.
        match obj::read(text) {
            Ok(d) => assert!(
                d.warnings
                    .iter()
                    .any(|w| w.line == Some(*line) && w.message.contains(needle)),
                "{text:?}: lenient warnings {:?}",
                d.warnings
            ),
            Err(Error::Syntax { line: l, .. }) => assert_eq!(l, *line, "{text:?}"),
            Err(e) => panic!("{text:?}: {e}"),
        }
        match obj::read_with(text, &strict) {
            Err(Error::Syntax {
                line: l, message, ..
            }) => {
                assert_eq!(l, *line, "{text:?}: {message}");
                assert!(
                    message.contains(needle),
                    "{text:?}: '{message}' lacks '{needle}'"
                );
            }
            other => panic!("{text:?}: expected an error, got {other:?}"),
        }
    }
    // Columns point at the offending token, also across a continuation.
    match obj::read_with("v 0 0 0\nl 1 \\\n  7\n", &strict) {
        Err(Error::Syntax { line, column, .. }) => assert_eq!((line, column), (3, 3)),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        obj::read_bytes(b"v 0 0 0\nv \xff 1 2\n"),
        Err(Error::Syntax { line: 2, .. })
    ));
}

#[test]
fn continuation_comments_and_unknown_statements() {
    let doc = read(
        "# header\nv 0 0 0 # trailing\nv 1 \\\n 0 0\nl 1 \\\n2\nfrobnicate 3\nsurf 0 1 0 1 1 2\nparm u 0 1\nend\n",
    );
    assert_eq!(doc.paths.len(), 1);
    assert_eq!(
        vertex_lists(&doc.paths[0]),
        vec![vec![DVec3::ZERO, DVec3::X]]
    );
    let w: Vec<String> = doc.warnings.iter().map(|w| w.to_string()).collect();
    assert!(
        w.iter()
            .any(|m| m.starts_with("7: unknown statement 'frobnicate'")),
        "{w:?}"
    );
    assert!(w.iter().any(|m| m.contains("surf")), "{w:?}");
    let _ = Segment::line(DVec3::ZERO, DVec3::X);
}

/// A bad curve among good ones: lenient reading (the default) keeps the good curves and
/// polylines as the file says them, with one warning naming the bad curve's line; a bad
/// vertex keeps its index, and the element that uses it is passed over too. Strict reading
/// stops at the first problem.
#[test]
fn a_bad_curve_among_good_ones_is_passed_over_alone() {
    let text = "v 0 0 0\nv 1 1 0\nv 2 0 0\nv 3 x 0\nv 4 0 0\n\
                cstype bezier\ndeg 2\ncurv 0 1 1 2 3\nparm u 0 1\nend\n\
                curv 0 1 1 2\nparm u 0 1\nend\n\
                curv 0 1 3 4 5\nparm u 0 1\nend\n\
                l 1 3 5\nl 2 4\n";
    let strict = obj::read_with(text, &obj::ReadOptions::strict(true));
    assert!(
        matches!(strict, Err(Error::Syntax { line: 4, .. })),
        "{strict:?}"
    );
    let d = obj::read(text).unwrap();
    let lines: Vec<Option<usize>> = d.warnings.iter().map(|w| w.line).collect();
    // Line 4: the vertex; 11: the curve with 2 points for degree 2; 14: the curve that
    // uses vertex 4; 18: the polyline that uses it.
    assert_eq!(
        lines,
        [Some(4), Some(11), Some(14), Some(18)],
        "{:?}",
        d.warnings
    );
    // Kept: the first curve (vertices 1 2 3) and the polyline 1 3 5, exactly.
    assert_eq!(d.paths.len(), 2, "{:?}", d.paths);
    let c = &d.paths[0].subpaths[0].segments[0];
    assert_eq!(
        c.control_points().unwrap(),
        [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0)
        ]
    );
    assert_eq!(
        d.paths[1].subpaths[0].polyline_points().unwrap(),
        [
            DVec3::ZERO,
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(4.0, 0.0, 0.0)
        ]
    );
}

/// Vertex coordinates in every form the reader meets: the exact fast path (signs, points
/// without digits on one side, leading zeros) and the full parser (exponents, 20-digit
/// mantissas), with tabs, carriage returns, a trailing comment and a continuation around
/// them. Each reads as `str::parse` reads its text, exactly; `nan` and a fifth
/// coordinate are passed over with a warning, as before.
#[test]
fn vertex_coordinates_read_as_the_standard_parser_reads_them() {
    let coords = [
        "0",
        "-0",
        "+1",
        "-12.5",
        ".5",
        "-.25",
        "5.",
        "007.250",
        "1e3",
        "-2.5E-3",
        "+1e+2",
        "0.1000000000000000055511",
        "12345678901234567890",
        "9007199254740993",
        "0.30000000000000004",
        "-179.999999",
        "0.3",
        "-2.7",
        "123.456",
        "1.1",
    ];
    let mut text = String::new();
    let mut expected = Vec::new();
    for (i, w) in coords.windows(3).enumerate() {
        let sep = ["\t", " ", "  \t "][i % 3];
        let end = ["", "\r", " # note", ""][i % 4];
        if i % 5 == 4 {
            text.push_str(&format!("v {} {} \\\n {}{end}\n", w[0], w[1], w[2]));
        } else {
            text.push_str(&format!("v {}{sep}{}{sep}{}{end}\n", w[0], w[1], w[2]));
        }
        expected.push([0, 1, 2].map(|k| w[k].parse::<f64>().unwrap()));
    }
    let n = expected.len();
    text.push_str("v nan 0 0\nv 1 2 3 4 5\n");
    let idx: Vec<String> = (1..=n).map(|i| i.to_string()).collect();
    text.push_str(&format!("l {}\n", idx.join(" ")));
    let doc = read(&text);
    let got = vertex_lists(&doc.paths[0]);
    assert_eq!(got.len(), 1);
    assert_eq!(got[0].len(), n);
    for (p, e) in got[0].iter().zip(&expected) {
        // Exactly equal (-0 reads as 0 further on, as it did before the fast path).
        assert_eq!(p.to_array(), *e, "{p} against {e:?}");
    }
    let w: Vec<String> = doc.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0].contains("'nan' is not a finite number"), "{w:?}");
}

/// Vertex indices in every form: plain, signed, relative, with texture and normal parts,
/// leading zeros; and the ones that are not indices (zero, trailing text, more digits than
/// an i64 holds), each element passed over with its warning.
#[test]
fn vertex_indices_in_every_form() {
    let mut text = String::from("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\n");
    text.push_str("l 1 +2 -1 3/1 4//2 0002/7/7\n");
    for bad in ["-0", "1a", "99999999999999999999", "5", "-5", "/1", "+"] {
        text.push_str(&format!("l 1 {bad}\n"));
    }
    let doc = read(&text);
    let x = |v: f64| DVec3::new(v, 0.0, 0.0);
    assert_eq!(
        vertex_lists(&doc.paths[0]),
        vec![vec![x(0.0), x(1.0), x(3.0), x(2.0), x(3.0), x(1.0)]]
    );
    let w: Vec<String> = doc.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(w.len(), 7, "{w:?}");
    for (k, m) in w.iter().enumerate() {
        assert!(m.starts_with(&format!("{}:", 6 + k)), "{w:?}");
    }
    assert!(w[0].contains("index 0 is out of range"), "{w:?}");
    assert!(w[1].contains("'1a' is not a vertex index"), "{w:?}");
    assert!(w[2].contains("is not a vertex index"), "{w:?}");
    assert!(w[3].contains("index 5 is out of range"), "{w:?}");
}
