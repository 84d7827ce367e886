//! The DXF writer: what batten writes (R2000 and R12, from every sample in `formats/` and
//! from a drawing of every entity kind) loads in ezdxf's strict `readfile`, its `audit()`
//! finds nothing to report or repair, and ezdxf's geometry of the file equals batten's
//! within 1e-9 of the drawing size. Files broken on purpose fail the same check. Round
//! trips: DXF -> DXF keeps splines, bulges and ellipses; SVG -> DXF -> SVG and
//! OBJ -> DXF -> OBJ give the same curves.

// `!(x <= bound)` also fails on NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod common;

use batten::io::{self, Document, Format, Frame, Unit, dxf};
use batten::{Arc, BSpline, Bezier, DVec3, Path, RationalBezier, Segment, Subpath};
use common::ezdxf::{compare, corpus_dxf_files, distance_to_segments, oracle_with, python};
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI, TAU};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A scratch folder under the target directory.
fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn path(subpaths: Vec<Subpath>, meta: &[(&str, &str)]) -> Path {
    let mut p = Path::new(subpaths);
    p.metadata = meta
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    p
}

fn arc(c: [f64; 2], r: [f64; 2], rot: f64, start: f64, sweep: f64) -> Arc {
    Arc::in_xy(c, r, rot, start, sweep).unwrap()
}

/// A drawing with every kind of curve the writer maps to its own entity.
fn every_kind() -> Document {
    let p = |x: f64, y: f64| DVec3::new(x, y, 0.0);
    let l = |a: DVec3, b: DVec3| Segment::Line([a, b]);
    // A slot: lines and half circles.
    let right = arc([10.0, 5.0], [5.0, 5.0], 0.0, -FRAC_PI_2, PI);
    let left = arc([0.0, 5.0], [5.0, 5.0], 0.0, FRAC_PI_2, PI);
    let slot = Subpath::new(
        vec![
            l(p(0.0, 0.0), p(10.0, 0.0)),
            Segment::Arc(right),
            l(p(10.0, 10.0), p(0.0, 10.0)),
            Segment::Arc(left),
        ],
        true,
    );
    let polyline_at_z = Subpath::new(
        vec![
            l(DVec3::new(0.0, 20.0, 2.5), DVec3::new(5.0, 22.0, 2.5)),
            l(DVec3::new(5.0, 22.0, 2.5), DVec3::new(9.0, 20.0, 2.5)),
        ],
        false,
    );
    let space = Subpath::new(
        vec![
            l(DVec3::new(0.0, 30.0, 0.0), DVec3::new(3.0, 31.0, 1.0)),
            l(DVec3::new(3.0, 31.0, 1.0), DVec3::new(6.0, 30.0, 4.0)),
        ],
        false,
    );
    let lone_line = Subpath::new(vec![l(DVec3::new(20.0, 0.0, 1.0), p(25.0, 3.0))], false);
    let lone_ccw = Subpath::new(
        vec![Segment::Arc(arc([30.0, 5.0], [3.0, 3.0], 0.0, 0.3, 2.0))],
        false,
    );
    let lone_cw = Subpath::new(
        vec![Segment::Arc(arc([40.0, 5.0], [3.0, 3.0], 0.0, 0.3, -2.0))],
        false,
    );
    let circle = Subpath::new(
        vec![Segment::Arc(arc([50.0, 5.0], [2.0, 2.0], 0.0, 0.0, TAU))],
        true,
    );
    // A circular arc in a tilted plane (an ARC with an extrusion).
    let n = DVec3::new(0.3, -0.4, 0.866).normalize();
    let u = n.cross(DVec3::X).normalize() * 4.0;
    let tilted = Subpath::new(
        vec![Segment::Arc(Arc {
            center: DVec3::new(60.0, 5.0, 1.0),
            u,
            v: n.cross(u),
            start: 0.2,
            sweep: 1.5,
        })],
        false,
    );
    // Elliptic arcs: rotated, sheared (axes not perpendicular), clockwise, whole.
    let rotated = arc([20.0, 20.0], [6.0, 2.0], 0.4, 0.5, 2.5);
    let sheared = Arc {
        center: DVec3::new(35.0, 20.0, 0.0),
        u: DVec3::new(5.0, 1.0, 0.0),
        v: DVec3::new(1.5, 2.0, 0.0),
        start: -0.7,
        sweep: 3.0,
    };
    let clockwise = arc([50.0, 20.0], [5.0, 2.0], -0.3, 1.0, -4.0);
    let whole = arc([65.0, 20.0], [5.0, 3.0], 0.2, 0.0, TAU);
    let ellipses: Vec<Subpath> = [rotated, sheared, clockwise, whole]
        .into_iter()
        .map(|a| Subpath::new(vec![Segment::Arc(a)], a.sweep.abs() == TAU))
        .collect();
    // A Bezier chain of a cubic and a quadratic (one SPLINE), a smooth chain whose knots
    // can go, a rational quarter circle, and a NURBS with uneven knots.
    let c1 = Bezier::new(vec![p(0.0, 40.0), p(2.0, 44.0), p(5.0, 44.0), p(7.0, 40.0)]).unwrap();
    let q = Bezier::new(vec![p(7.0, 40.0), p(8.0, 38.0), p(10.0, 40.0)]).unwrap();
    let chain = Subpath::new(vec![Segment::Bezier(c1), Segment::Bezier(q)], false);
    let smooth = Subpath::new(
        vec![
            Segment::Bezier(
                Bezier::new(vec![
                    p(20.0, 40.0),
                    p(21.0, 42.0),
                    p(23.0, 42.0),
                    p(24.0, 40.0),
                ])
                .unwrap(),
            ),
            Segment::Bezier(
                Bezier::new(vec![
                    p(24.0, 40.0),
                    p(25.0, 38.0),
                    p(27.0, 38.0),
                    p(28.0, 40.0),
                ])
                .unwrap(),
            ),
        ],
        false,
    );
    let quarter = RationalBezier::new(
        &[p(40.0, 40.0), p(40.0, 45.0), p(35.0, 45.0)],
        &[1.0, FRAC_1_SQRT_2, 1.0],
    )
    .unwrap();
    let nurbs = BSpline::new(
        3,
        vec![0.0, 0.0, 0.0, 0.0, 0.3, 1.1, 2.0, 2.0, 2.0, 2.0],
        vec![
            p(50.0, 40.0),
            p(52.0, 45.0),
            DVec3::new(55.0, 41.0, 1.0),
            p(57.0, 46.0),
            p(60.0, 40.0),
            p(62.0, 43.0),
        ],
        Some(vec![1.0, 2.0, 0.5, 1.0, 3.0, 1.0]),
    )
    .unwrap();
    let mut paths = vec![
        path(vec![slot], &[("layer", "Cut"), ("dxf:color", "1")]),
        path(
            vec![polyline_at_z, space, lone_line],
            &[("layer", "Ebene ü/1")],
        ),
        path(
            vec![lone_ccw, lone_cw, circle, tilted],
            &[("dxf:linetype", "DASHED")],
        ),
        path(ellipses, &[("layer", "Ellipses")]),
        path(
            vec![
                chain,
                smooth,
                Subpath::new(vec![Segment::Rational(quarter)], false),
                Subpath::new(vec![Segment::BSpline(nurbs)], false),
            ],
            &[("layer", "Splines")],
        ),
    ];
    // Hatches: a solid one with a hole (a polyline boundary with a bulge, an edge boundary
    // of a line, an elliptic arc and a spline), and one with a named pattern.
    let outer = Subpath::new(
        vec![
            l(p(0.0, 70.0), p(20.0, 70.0)),
            Segment::Arc(arc([20.0, 75.0], [5.0, 5.0], 0.0, -FRAC_PI_2, PI)),
            l(p(20.0, 80.0), p(0.0, 80.0)),
            l(p(0.0, 80.0), p(0.0, 70.0)),
        ],
        true,
    );
    let half = arc([5.0, 75.0], [3.0, 2.0], 0.0, 0.0, -PI);
    let hole = Subpath::new(
        vec![
            Segment::Arc(half),
            Segment::Bezier(
                Bezier::new(vec![p(2.0, 75.0), p(3.0, 77.0), p(6.0, 77.0), p(8.0, 75.0)]).unwrap(),
            ),
        ],
        true,
    );
    paths.push(path(
        vec![outer, hole],
        &[("layer", "Fill"), ("dxf:hatch", "SOLID")],
    ));
    paths.push(path(
        vec![Subpath::new(
            vec![Segment::Arc(arc([40.0, 75.0], [4.0, 4.0], 0.0, 0.0, -TAU))],
            true,
        )],
        &[("dxf:hatch", "ANSI31")],
    ));
    paths.push(path(
        vec![Subpath::new(vec![l(p(0.0, 60.0), p(10.0, 60.0))], false)],
        &[("layer", "Cut"), ("svg:hidden", "display")],
    ));
    Document {
        paths,
        warnings: Vec::new(),
        frame: Frame::model(Unit::Mm, None),
    }
}

/// Every sample in `formats/` that batten reads, by name.
fn samples() -> Vec<(String, Document)> {
    let mut out = Vec::new();
    for dir in ["svg", "obj", "gltf", "dxf"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("formats").join(dir))
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| Format::from_path(p).is_some())
            .collect();
        files.sort();
        for f in files {
            let doc = io::read_file(&f, None).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            let name = format!(
                "{}-{}",
                f.file_stem().unwrap().to_string_lossy(),
                f.extension().unwrap().to_string_lossy()
            );
            out.push((name, doc));
        }
    }
    assert!(out.len() >= 20, "{} samples", out.len());
    out
}

fn dxf_bytes(doc: &Document, version: dxf::Version) -> (Vec<u8>, Vec<io::Warning>) {
    let mut opts = io::WriteOptions::default();
    opts.dxf.version = version;
    io::write_bytes(doc, Format::Dxf, &opts).unwrap()
}

fn strict_read(bytes: &[u8]) -> Result<Document, io::Error> {
    dxf::read(bytes, &dxf::ReadOptions::default().with_strict(true))
}

/// ezdxf's verdict on files batten wrote, one per file: `Err` says what it found.
fn ezdxf_check(py: &str, files: &[PathBuf]) -> Vec<Result<(), String>> {
    let answers = oracle_with(py, &["--audit"], files);
    assert_eq!(answers.len(), files.len());
    files
        .iter()
        .zip(answers)
        .map(|(f, a)| {
            if let Some(e) = a.get("error") {
                return Err(format!("ezdxf cannot read it: {e}"));
            }
            let audit = &a["audit"];
            let found: Vec<String> = ["errors", "fixes"]
                .iter()
                .flat_map(|k| audit[*k].as_array().cloned().unwrap_or_default())
                .map(|v| v.to_string())
                .collect();
            if !found.is_empty() {
                return Err(format!("audit: {}", found.join("; ")));
            }
            let ours = strict_read(&std::fs::read(f).unwrap())
                .map_err(|e| format!("batten cannot read it back: {e}"))?;
            compare(&ours, a["curves"].as_array().unwrap(), 1e-9).map(|_| ())
        })
        .collect()
}

/// The corpus's DXF files that batten reads, by a name made of their path.
fn corpus_dxf() -> Vec<(String, Document)> {
    let Some(files) = corpus_dxf_files() else {
        common::corpus_missing("DXF corpus");
        return Vec::new();
    };
    let base = PathBuf::from(std::env::var_os("BATTEN_CORPUS").unwrap()).join("dxf");
    files
        .iter()
        .filter_map(|f| {
            let doc = dxf::read(&std::fs::read(f).ok()?, &dxf::ReadOptions::default()).ok()?;
            let name = f
                .strip_prefix(&base)
                .unwrap()
                .to_string_lossy()
                .replace('/', "__");
            Some((name, doc))
        })
        .collect()
}

#[test]
#[ignore = "slow: ezdxf audits 388 files (80 s in a debug build); CI runs it"]
fn what_batten_writes_passes_ezdxf_audit_and_agrees_with_it() {
    let mut docs = samples();
    docs.push(("every-kind".into(), every_kind()));
    docs.extend(corpus_dxf());
    let dir = scratch("dxf-write");
    let mut files = Vec::new();
    for (name, doc) in &docs {
        for (v, tag) in [(dxf::Version::R2000, "r2000"), (dxf::Version::R12, "r12")] {
            let (bytes, _) = dxf_bytes(doc, v);
            let f = dir.join(format!("{name}-{tag}.dxf"));
            std::fs::write(&f, bytes).unwrap();
            files.push(f);
        }
    }
    let Some(py) = python() else { return };
    let verdicts = ezdxf_check(&py, &files);
    let failures: Vec<String> = files
        .iter()
        .zip(&verdicts)
        .filter_map(|(f, v)| v.as_ref().err().map(|e| format!("{}: {e}", f.display())))
        .collect();
    println!(
        "{} files written by batten (R2000 and R12) pass ezdxf's readfile and audit",
        files.len() - failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn files_broken_on_purpose_fail_the_check() {
    let (bytes, _) = dxf_bytes(&every_kind(), dxf::Version::R2000);
    let text = String::from_utf8(bytes).unwrap();
    let entities = text.find("ENTITIES").unwrap();
    let (head, body) = text.split_at(entities);
    // An entity with a linetype no table defines, and two entities with one handle.
    let linetype = format!(
        "{head}{}",
        body.replacen("8\nCut\n", "8\nCut\n6\nDOTTED\n", 1)
    );
    let handle = format!("{head}{}", body.replacen("5\n31\n", "5\n30\n", 1));
    assert_ne!(linetype, text);
    assert_ne!(handle, text);
    let dir = scratch("dxf-broken");
    let files: Vec<PathBuf> = [("linetype", linetype), ("handle", handle)]
        .into_iter()
        .map(|(n, t)| {
            let f = dir.join(format!("{n}.dxf"));
            std::fs::write(&f, t).unwrap();
            f
        })
        .collect();
    let Some(py) = python() else { return };
    for (f, v) in files.iter().zip(ezdxf_check(&py, &files)) {
        assert!(v.is_err(), "{} passes the check", f.display());
        println!("{}: {}", f.display(), v.unwrap_err());
    }
}

/// The size of a document's model-frame drawing.
fn size(doc: &Document) -> f64 {
    let (lo, hi) = doc
        .paths
        .iter()
        .flat_map(|p| p.segments())
        .map(batten::measure::bounds)
        .fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(l, h), (a, b)| (l.min(a), h.max(b)),
        );
    (hi - lo).max_element().max(1e-300)
}

/// Every point of each document's curves (17 per segment) lies within `tol` of the other
/// document's curves.
fn same_curves(a: &Document, b: &Document, tol: f64) -> Result<(), String> {
    for (x, y, which) in [(a, b, "first"), (b, a, "second")] {
        let theirs: Vec<(&Segment, DVec3, DVec3)> = y
            .paths
            .iter()
            .flat_map(|p| p.segments())
            .map(|s| {
                let (lo, hi) = batten::measure::bounds(s);
                (s, lo - DVec3::splat(tol), hi + DVec3::splat(tol))
            })
            .collect();
        for (pi, s) in x.paths.iter().flat_map(|p| p.segments()).enumerate() {
            for k in 0..=16 {
                let q = s.eval(k as f64 / 16.0);
                let near: Vec<&Segment> = theirs
                    .iter()
                    .filter(|(_, lo, hi)| q.cmpge(*lo).all() && q.cmple(*hi).all())
                    .map(|(s, _, _)| *s)
                    .collect();
                let d = distance_to_segments(q, &near);
                if !(d <= tol) {
                    return Err(format!(
                        "segment {pi} of the {which}: its point {q} is {d:e} from the other's curves (tolerance {tol:e})"
                    ));
                }
            }
        }
    }
    Ok(())
}

fn model(mut d: Document) -> Document {
    d.to_model();
    d
}

#[test]
fn svg_and_obj_through_dxf_come_back_as_the_same_curves() {
    let mut checked = 0;
    for (name, doc) in samples() {
        let format = if name.ends_with("-svg") {
            Format::Svg
        } else if name.ends_with("-obj") {
            Format::Obj
        } else {
            continue;
        };
        let (bytes, _) = dxf_bytes(&doc, dxf::Version::R2000);
        let via = strict_read(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(via.frame.unit, doc.frame.unit, "{name}");
        let (back, _) = io::write_bytes(&via, format, &io::WriteOptions::default()).unwrap();
        let back = io::read_bytes(&back, format, &io::ReadOptions::default()).unwrap();
        let (a, b) = (model(doc), model(back));
        let tol = 1e-9 * size(&a);
        same_curves(&a, &b, tol).unwrap_or_else(|e| panic!("{name}: {e}"));
        // Hidden paths stay hidden.
        let hidden = |d: &Document| {
            d.paths
                .iter()
                .filter(|p| p.metadata.iter().any(|(k, _)| k.ends_with(":hidden")))
                .count()
        };
        assert_eq!(hidden(&a), hidden(&b), "{name}");
        checked += 1;
    }
    assert!(checked >= 15, "{checked}");
    println!("{checked} SVG and OBJ samples come back through DXF within 1e-9 of their size");
}

/// The segments of a document in file order.
fn dxf_segments(d: &Document) -> Vec<&Segment> {
    d.paths.iter().flat_map(|p| p.segments()).collect()
}

/// DXF -> DXF: each SPLINE keeps its degree, knots, weights and control points, each bulge
/// arc and ELLIPSE its curve, within 1e-12 of the drawing size (knots: of their range).
fn same_dxf_segments(a: &Document, b: &Document) -> Result<usize, String> {
    let (x, y) = (dxf_segments(a), dxf_segments(b));
    let size = size(a);
    let tol = 1e-12 * size;
    let mut reversed = 0;
    let mut k = 0;
    for (i, s) in x.iter().enumerate() {
        let Some(t) = y.get(k) else {
            return Err(format!("segment {i} is missing"));
        };
        k += 1;
        match (s, t) {
            (Segment::BSpline(p), Segment::BSpline(q)) => {
                if p.degree() != q.degree() || p.knots().len() != q.knots().len() {
                    return Err(format!("spline {i}: degree or knot count differ"));
                }
                let span = (p.knots()[p.knots().len() - 1] - p.knots()[0]).abs();
                for (u, v) in p.knots().iter().zip(q.knots()) {
                    if !((u - v).abs() <= 1e-12 * span) {
                        return Err(format!("spline {i}: knot {u} became {v}"));
                    }
                }
                if p.weights() != q.weights() {
                    return Err(format!("spline {i}: weights differ"));
                }
                for (u, v) in p.points().iter().zip(q.points()) {
                    if !(u.distance(*v) <= tol) {
                        return Err(format!("spline {i}: control point {u} became {v}"));
                    }
                }
            }
            (Segment::Line(p), Segment::Line(q)) => {
                if !(p[0].distance(q[0]) <= tol && p[1].distance(q[1]) <= tol) {
                    return Err(format!("line {i}: {p:?} became {q:?}"));
                }
            }
            (Segment::Arc(p), Segment::Arc(q)) => {
                // A full circle in a closed polyline comes back as two halves.
                let halves = (p.sweep.abs() - TAU).abs() < 1e-12
                    && (q.sweep.abs() - PI).abs() < 1e-9
                    && matches!(y.get(k), Some(Segment::Arc(_)));
                if halves {
                    k += 1;
                    continue;
                }
                // A whole circle or ellipse: the same centre, axes and plane (a CIRCLE
                // starts where its OCS says, and turns counter-clockwise).
                let full = |a: &Arc| (a.sweep.abs() - TAU).abs() < 1e-12;
                if full(p) && full(q) {
                    let n = |a: &Arc| a.u.cross(a.v).normalize();
                    let r = |a: &Arc| {
                        (
                            a.u.length().max(a.v.length()),
                            a.u.length().min(a.v.length()),
                        )
                    };
                    let ok = p.center.distance(q.center) <= tol
                        && (r(p).0 - r(q).0).abs() <= tol
                        && (r(p).1 - r(q).1).abs() <= tol
                        && n(p).cross(n(q)).length() <= 1e-12;
                    if !ok {
                        return Err(format!("closed arc {i}: {p:?} became {q:?}"));
                    }
                    continue;
                }
                let same = (0..=8).all(|j| {
                    let t = j as f64 / 8.0;
                    p.eval(t).distance(q.eval(t)) <= tol
                });
                let back = (0..=8).all(|j| {
                    let t = j as f64 / 8.0;
                    p.eval(t).distance(q.eval(1.0 - t)) <= tol
                });
                if back && !same {
                    reversed += 1;
                } else if !same {
                    return Err(format!("arc {i}: {p:?} became {q:?}"));
                }
            }
            _ => return Err(format!("segment {i}: {s:?} became {t:?}")),
        }
    }
    if k != y.len() {
        return Err(format!("{} segments became {}", x.len(), y.len()));
    }
    Ok(reversed)
}

#[test]
fn dxf_to_dxf_keeps_splines_bulges_and_ellipses() {
    let mut files = vec![root().join("formats/dxf/plate.dxf")];
    match corpus_dxf_files() {
        Some(c) => files.extend(c),
        None => common::corpus_missing("DXF corpus"),
    }
    let (mut n, mut segments, mut reversed) = (0, 0, 0);
    let mut failures = Vec::new();
    for f in &files {
        let Ok(doc) = dxf::read(&std::fs::read(f).unwrap(), &dxf::ReadOptions::default()) else {
            continue;
        };
        let (bytes, _) = dxf_bytes(&doc, dxf::Version::R2000);
        let back = match strict_read(&bytes) {
            Ok(b) => b,
            Err(e) => {
                failures.push(format!("{}: written file does not read: {e}", f.display()));
                continue;
            }
        };
        match same_dxf_segments(&doc, &back) {
            Ok(r) => {
                n += 1;
                segments += dxf_segments(&doc).len();
                reversed += r;
            }
            Err(e) => failures.push(format!("{}: {e}", f.display())),
        }
        assert_eq!(back.frame.unit, doc.frame.unit, "{}", f.display());
    }
    println!(
        "{n} DXF files written and read back: {segments} segments kept ({reversed} clockwise ellipses written the other way round)"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_kind_is_written_as_its_own_entity() {
    let (bytes, warnings) = dxf_bytes(&every_kind(), dxf::Version::R2000);
    let text = String::from_utf8(bytes).unwrap();
    let entities = &text[text.find("ENTITIES\n").unwrap() + 9..];
    let kinds: Vec<&str> = entities
        .split('\n')
        .collect::<Vec<_>>()
        .chunks(2)
        .filter(|g| g[0] == "0")
        .map(|g| g[1])
        .filter(|k| !["VERTEX", "SEQEND", "ENDSEC"].contains(k))
        .take_while(|k| *k != "EOF" && *k != "SECTION")
        .collect();
    assert_eq!(
        kinds,
        [
            "LWPOLYLINE", // the slot, closed, with two bulges
            "LWPOLYLINE", // at z = 2.5
            "POLYLINE",   // in space
            "LINE",
            "ARC",        // counter-clockwise
            "LWPOLYLINE", // clockwise: a negative bulge keeps the direction
            "CIRCLE",
            "ARC", // tilted: an extrusion
            "ELLIPSE",
            "ELLIPSE",
            "ELLIPSE",
            "ELLIPSE",
            "SPLINE", // cubic + quadratic
            "SPLINE", // smooth chain
            "SPLINE", // rational
            "SPLINE", // NURBS
            "HATCH",
            "HATCH",
            "LINE", // hidden
        ]
    );
    // The non-ASCII layer name is escaped for R2000's code page and read back.
    assert!(text.contains("8\nEbene \\U+00FC_1\n"), "layer name");
    let back = strict_read(text.as_bytes()).unwrap();
    assert!(back.paths.iter().any(|p| {
        p.metadata
            .iter()
            .any(|(k, v)| k == "layer" && v == "Ebene ü_1")
    }));
    // The hidden line is invisible (group 60), and read back as hidden.
    let hidden = back.paths.last().unwrap();
    assert!(
        hidden
            .metadata
            .iter()
            .any(|(k, v)| k == "dxf:hidden" && v == "invisible")
    );
    // The linetype is named (its pattern is not known): said.
    assert!(
        warnings.iter().any(|w| w.message.contains("DASHED")),
        "{warnings:?}"
    );
    // The chain of a cubic and a quadratic is one cubic SPLINE with a triple knot; the
    // smooth chain loses its interior knot to as few as the curve needs.
    let splines: Vec<&BSpline<DVec3>> = back
        .paths
        .iter()
        .flat_map(|p| p.segments())
        .filter_map(|s| match s {
            Segment::BSpline(b) => Some(b),
            _ => None,
        })
        .collect();
    assert_eq!(splines[0].degree(), 3);
    assert_eq!(splines[0].multiplicity(1.0), 3);
    assert!(splines[1].knots().len() < 12, "{:?}", splines[1].knots());
    assert_eq!(
        splines[2].weights().map(|w| w.len()),
        Some(3),
        "the rational quarter circle keeps its weights"
    );
    // The writer's own reading agrees with the drawing within 1e-9 of its size.
    let a = every_kind();
    same_curves(&a, &back, 1e-9 * size(&a)).unwrap();
}

#[test]
fn r12_gets_polylines_within_the_tolerance_and_keeps_the_unit() {
    let a = every_kind();
    let mut opts = io::WriteOptions::default();
    opts.dxf.version = dxf::Version::R12;
    opts.dxf.tolerance = 1e-4;
    let (bytes, warnings) = io::write_bytes(&a, Format::Dxf, &opts).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    for absent in [
        "0\nLWPOLYLINE\n",
        "0\nSPLINE\n",
        "0\nELLIPSE\n",
        "AcDb",
        "$INSUNITS",
    ] {
        assert!(!text.contains(absent), "R12 has no {absent}");
    }
    assert!(
        warnings
            .iter()
            .any(|w| w.message.contains("as polylines within 0.0001")),
        "{warnings:?}"
    );
    let back = strict_read(text.as_bytes()).unwrap();
    assert_eq!(back.frame.unit, Unit::Mm);
    // Within the tolerance (and the rounding of the points).
    same_curves(&a, &back, 1e-4 + 1e-9 * size(&a)).unwrap();
    // R12 has no per-entity visibility: the hidden line is on a layer that is off.
    assert!(
        text.contains("2\nCUT-HIDDEN\n70\n0\n62\n-7\n"),
        "hidden layer"
    );
}

/// A Bezier chain whose pieces meet within the drawing's tolerance (1e-9 of a 1e6 drawing)
/// but not within their own (1e-9 of a chain of size 1): written as one SPLINE per piece,
/// not refused.
#[test]
fn a_chain_with_a_gap_below_the_drawing_tolerance_is_written_piece_by_piece() {
    let p = |x: f64, y: f64| DVec3::new(x, y, 0.0);
    let a = Bezier::new(vec![p(0.0, 0.0), p(0.3, 0.5), p(0.6, 0.5), p(1.0, 0.0)]).unwrap();
    let b = Bezier::new(vec![p(1.0, 1e-7), p(1.3, -0.5), p(1.6, -0.5), p(2.0, 0.0)]).unwrap();
    let doc = Document {
        paths: vec![
            path(
                vec![Subpath::new(
                    vec![Segment::Bezier(a), Segment::Bezier(b)],
                    false,
                )],
                &[],
            ),
            path(
                vec![Subpath::new(
                    vec![Segment::Line([p(0.0, 0.0), p(1e6, 0.0)])],
                    false,
                )],
                &[],
            ),
        ],
        warnings: Vec::new(),
        frame: Frame::model(Unit::Mm, None),
    };
    let (bytes, _) = dxf_bytes(&doc, dxf::Version::R2000);
    let back = strict_read(&bytes).unwrap();
    assert_eq!(back.paths.len(), 3, "two SPLINEs and the LINE");
    same_curves(&doc, &back, 1e-12 * size(&doc)).unwrap();
}
