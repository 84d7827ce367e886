//! DXF against ezdxf, an independent reader (PyPI, pinned in `.ci/run`; `tools/dxf_oracle.py`
//! asks it): every corpus file reads without panic, and where ezdxf reads the file the
//! curve entities match one to one (blocks expanded, OCS applied): ezdxf's exact points of
//! each curve lie on batten's within 1e-6 of the drawing size, and batten's curve lies on
//! ezdxf's flattening within that flattening's tolerance.

// `!(x <= bound)` also fails on NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod common;

use batten::io::{Document, dxf};
use batten::{DVec3, Segment};
use common::ezdxf::{compare, corpus_dxf_files, oracle, python};
use std::path::PathBuf;

/// Files where batten and ezdxf differ on purpose, with the reason (paths relative to
/// `$BATTEN_CORPUS/dxf/`).
const KNOWN: &[(&str, &str)] = &[
    (
        "mozman__ezdxf/examples_dxf/circle_radius_le_0.dxf",
        "CIRCLEs of radius 0 and -1: batten skips them with a warning (no curve has that \
         radius); ezdxf keeps them",
    ),
    (
        "mozman__ezdxf/integration_tests/data/mtext_text_frame.dxf",
        "the MTEXT's frame is an LWPOLYLINE in ENTITIES that the MTEXT's xdata points to; \
         ezdxf folds it into the MTEXT and does not list it, batten reads it as the curve it is",
    ),
    (
        "mozman__ezdxf/integration_tests/data/mtext_framed_columns.dxf",
        "the same, six MTEXT column frames",
    ),
];

fn corpus_files() -> Option<Vec<PathBuf>> {
    let mut files = corpus_dxf_files()?;
    // The team's own samples too.
    let ours = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("formats/dxf");
    for e in std::fs::read_dir(ours).ok()?.flatten() {
        if e.path().extension().is_some_and(|x| x == "dxf") {
            files.push(e.path());
        }
    }
    Some(files)
}

#[test]
#[ignore = "slow: ezdxf reads 173 corpus files (55 s in a debug build); CI runs it"]
fn every_corpus_file_reads_and_matches_ezdxf() {
    let Some(files) = corpus_files() else {
        common::corpus_missing("DXF corpus");
        return;
    };
    assert!(files.len() >= 174, "{} files", files.len());
    let mut docs = Vec::new();
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        docs.push(dxf::read(&bytes, &dxf::ReadOptions::default()));
    }
    let Some(py) = python() else { return };
    let answers = oracle(&py, &files);
    assert_eq!(answers.len(), files.len());
    let mut failures = Vec::new();
    let (mut compared, mut curves) = (0, 0);
    let base = PathBuf::from(std::env::var_os("BATTEN_CORPUS").unwrap()).join("dxf");
    for ((f, doc), a) in files.iter().zip(&docs).zip(&answers) {
        let name = f.strip_prefix(&base).unwrap_or(f).display().to_string();
        let known = KNOWN.iter().any(|(k, _)| *k == name);
        let verdict = match (doc, a.get("curves")) {
            (_, None) => Ok(0), // ezdxf cannot read it: nothing to compare with
            (Err(e), Some(_)) => Err(format!("batten: {e}; ezdxf reads it")),
            (Ok(d), Some(c)) => compare(d, c.as_array().unwrap(), 1e-6),
        };
        match (verdict, known) {
            (Ok(n), false) => {
                compared += usize::from(a.get("curves").is_some());
                curves += n;
            }
            (Ok(_), true) => failures.push(format!("{name}: listed in KNOWN but agrees")),
            (Err(e), false) => failures.push(format!("{name}: {e}")),
            (Err(_), true) => {}
        }
    }
    println!("{compared} files, {curves} curves agree with ezdxf");
    assert!(
        failures.is_empty(),
        "{} files:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

fn read_str(text: &str) -> Result<Document, batten::io::Error> {
    dxf::read(text.as_bytes(), &dxf::ReadOptions::default())
}

fn strict(text: &str) -> Result<Document, batten::io::Error> {
    dxf::read(
        text.as_bytes(),
        &dxf::ReadOptions::default().with_strict(true),
    )
}

fn meta<'a>(p: &'a batten::Path, k: &str) -> Option<&'a str> {
    p.metadata
        .iter()
        .find(|(m, _)| m == k)
        .map(|(_, v)| v.as_str())
}

#[test]
fn the_plate_sample_reads_as_drawn() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let doc = dxf::read(
        &std::fs::read(root.join("formats/dxf/plate.dxf")).unwrap(),
        &dxf::ReadOptions::default(),
    )
    .unwrap();
    assert!(doc.warnings.is_empty(), "{:?}", doc.warnings);
    assert_eq!(doc.frame.unit, batten::io::Unit::Mm);
    assert_eq!(doc.paths.len(), 7);
    // The bulge tan(22.5 deg) from (80, 20) to (70, 30): a quarter circle about (70, 20).
    let Segment::Arc(a) = &doc.paths[0].subpaths[0].segments[2] else {
        panic!("{:?}", doc.paths[0].subpaths[0].segments[2])
    };
    assert!((a.center - DVec3::new(70.0, 20.0, 0.0)).length() < 1e-12);
    assert!((a.u.length() - 10.0).abs() < 1e-12);
    assert!((a.sweep - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert!(doc.paths[0].subpaths[0].closed);
    // The NURBS quarter circle is kept as it is written.
    let Segment::BSpline(b) = &doc.paths[3].subpaths[0].segments[0] else {
        panic!()
    };
    assert_eq!(b.degree(), 2);
    assert_eq!(b.knots(), &[0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    assert_eq!(b.weights().unwrap()[1], std::f64::consts::FRAC_1_SQRT_2);
    // The MINSERT's two holes, 60 mm apart, on the INSERT's layer.
    for (i, x) in [(4, 10.0), (5, 70.0)] {
        let Segment::Arc(h) = &doc.paths[i].subpaths[0].segments[0] else {
            panic!()
        };
        assert_eq!(h.center, DVec3::new(x, 10.0, 0.0));
        assert_eq!(meta(&doc.paths[i], "layer"), Some("Cut"));
    }
    // The construction line is on a layer that is off: kept, and marked.
    assert_eq!(meta(&doc.paths[6], "dxf:hidden"), Some("layer off"));
    assert_eq!(meta(&doc.paths[1], "dxf:handle"), Some("A2"));
}

const HEAD: &str = "0\nSECTION\n2\nENTITIES\n";
const TAIL: &str = "0\nENDSEC\n0\nEOF\n";

#[test]
fn ocs_extrusion_minus_z_mirrors_x() {
    let t = format!("{HEAD}0\nCIRCLE\n10\n5\n20\n1\n30\n0\n40\n1\n210\n0\n220\n0\n230\n-1\n{TAIL}");
    let d = read_str(&t).unwrap();
    let Segment::Arc(a) = &d.paths[0].subpaths[0].segments[0] else {
        panic!()
    };
    // The arbitrary axis algorithm: N = -Z gives Ax = Wy x N = (-1, 0, 0).
    assert_eq!(a.center, DVec3::new(-5.0, 1.0, 0.0));
}

/// Malformed inputs: each is an error (strict) or a warning naming the line (lenient),
/// never a panic; lenient keeps the rest of the drawing.
#[test]
fn malformed_inputs_are_errors_or_warnings_with_their_line() {
    let line = "0\nLINE\n10\n0\n20\n0\n11\n1\n21\n1\n";
    let cases: Vec<(&str, String)> = vec![
        (
            "a code that is not a number",
            format!("{HEAD}x\nLINE\n{TAIL}"),
        ),
        ("a truncated pair", format!("{HEAD}{line}0\n")),
        (
            "a line without its end",
            format!("{HEAD}0\nLINE\n10\n0\n20\n0\n{line}{TAIL}"),
        ),
        (
            "a coordinate that is not a number",
            format!("{HEAD}0\nLINE\n10\nabc\n20\n0\n11\n1\n21\n1\n{line}{TAIL}"),
        ),
        (
            "NaN",
            format!("{HEAD}0\nCIRCLE\n10\nnan\n20\n0\n40\n1\n{line}{TAIL}"),
        ),
        (
            "inf",
            format!("{HEAD}0\nCIRCLE\n10\n0\n20\n0\n40\ninf\n{line}{TAIL}"),
        ),
        (
            "a negative radius",
            format!("{HEAD}0\nCIRCLE\n10\n0\n20\n0\n40\n-1\n{line}{TAIL}"),
        ),
        (
            "an arc without angles",
            format!("{HEAD}0\nARC\n10\n0\n20\n0\n40\n1\n{line}{TAIL}"),
        ),
        (
            "an ellipse without a major axis",
            format!("{HEAD}0\nELLIPSE\n10\n0\n20\n0\n40\n0.5\n{line}{TAIL}"),
        ),
        (
            "an ellipse of ratio 0",
            format!("{HEAD}0\nELLIPSE\n10\n0\n20\n0\n11\n1\n21\n0\n40\n0\n{line}{TAIL}"),
        ),
        (
            "decreasing knots",
            format!(
                "{HEAD}0\nSPLINE\n71\n1\n40\n1\n40\n0\n40\n2\n40\n3\n10\n0\n20\n0\n10\n1\n20\n1\n{line}{TAIL}"
            ),
        ),
        (
            "too few knots",
            format!(
                "{HEAD}0\nSPLINE\n71\n1\n40\n0\n40\n1\n10\n0\n20\n0\n10\n1\n20\n1\n{line}{TAIL}"
            ),
        ),
        (
            "a weight of zero",
            format!(
                "{HEAD}0\nSPLINE\n70\n4\n71\n1\n40\n0\n40\n0\n40\n1\n40\n1\n41\n0\n41\n1\n10\n0\n20\n0\n10\n1\n20\n1\n{line}{TAIL}"
            ),
        ),
        (
            "weights that disagree with the points",
            format!(
                "{HEAD}0\nSPLINE\n70\n4\n71\n1\n40\n0\n40\n0\n40\n1\n40\n1\n41\n2\n10\n0\n20\n0\n10\n1\n20\n1\n{line}{TAIL}"
            ),
        ),
        (
            "a degree of zero",
            format!("{HEAD}0\nSPLINE\n71\n0\n40\n0\n40\n1\n10\n0\n20\n0\n{line}{TAIL}"),
        ),
        (
            "a spline of one fit point, repeated",
            format!("{HEAD}0\nSPLINE\n71\n3\n74\n2\n11\n1\n21\n1\n11\n1\n21\n1\n{line}{TAIL}"),
        ),
        (
            "a fit point that is not a number",
            format!("{HEAD}0\nSPLINE\n71\n3\n74\n2\n11\nx\n21\n0\n11\n1\n21\n1\n{line}{TAIL}"),
        ),
        (
            "an LWPOLYLINE vertex count that disagrees",
            format!("{HEAD}0\nLWPOLYLINE\n90\n5\n10\n0\n20\n0\n10\n1\n20\n0\n{line}{TAIL}"),
        ),
        (
            "a SPLINE knot count that disagrees",
            format!(
                "{HEAD}0\nSPLINE\n71\n1\n72\n5\n73\n2\n40\n0\n40\n0\n40\n1\n40\n1\n10\n0\n20\n0\n10\n1\n20\n1\n{line}{TAIL}"
            ),
        ),
        (
            "a SPLINE control point count that disagrees",
            format!(
                "{HEAD}0\nSPLINE\n71\n1\n72\n4\n73\n7\n40\n0\n40\n0\n40\n1\n40\n1\n10\n0\n20\n0\n10\n1\n20\n1\n{line}{TAIL}"
            ),
        ),
        (
            "a hatch spline edge whose counts disagree",
            format!(
                "{HEAD}0\nHATCH\n2\nSOLID\n91\n1\n92\n1\n93\n1\n72\n4\n94\n1\n73\n0\n74\n0\n95\n9\n96\n2\n40\n0\n40\n0\n40\n1\n40\n1\n10\n0\n20\n0\n10\n1\n20\n1\n{line}{TAIL}"
            ),
        ),
        (
            "a hatch polyline path with fewer vertices than it says",
            format!(
                "{HEAD}0\nHATCH\n2\nSOLID\n91\n1\n92\n2\n72\n0\n73\n1\n93\n4\n10\n0\n20\n0\n10\n1\n20\n0\n10\n1\n20\n1\n97\n0\n{line}{TAIL}"
            ),
        ),
        (
            "an insert scaled by zero",
            format!(
                "0\nSECTION\n2\nBLOCKS\n0\nBLOCK\n2\nB\n10\n0\n20\n0\n{line}0\nENDBLK\n0\nENDSEC\n{HEAD}0\nINSERT\n2\nB\n10\n0\n20\n0\n41\n0\n{line}{TAIL}"
            ),
        ),
        (
            "a MINSERT of zero columns",
            format!(
                "0\nSECTION\n2\nBLOCKS\n0\nBLOCK\n2\nB\n10\n0\n20\n0\n{line}0\nENDBLK\n0\nENDSEC\n{HEAD}0\nINSERT\n2\nB\n10\n0\n20\n0\n70\n0\n71\n2\n{line}{TAIL}"
            ),
        ),
        (
            "an ellipse ratio that is not a number",
            format!("{HEAD}0\nELLIPSE\n10\n0\n20\n0\n11\n1\n21\n0\n40\nnan\n{line}{TAIL}"),
        ),
        (
            "a file cut inside an entity",
            format!("{HEAD}{line}0\nLINE\n10\n0\n20"),
        ),
        (
            "an unknown block",
            format!("{HEAD}0\nINSERT\n2\nnowhere\n10\n0\n20\n0\n{line}{TAIL}"),
        ),
        (
            "an insert without a name",
            format!("{HEAD}0\nINSERT\n10\n0\n20\n0\n{line}{TAIL}"),
        ),
        (
            "a block inserted into itself",
            format!(
                "0\nSECTION\n2\nBLOCKS\n0\nBLOCK\n2\nB\n10\n0\n20\n0\n0\nINSERT\n2\nB\n10\n1\n20\n0\n0\nENDBLK\n0\nENDSEC\n{HEAD}0\nINSERT\n2\nB\n10\n0\n20\n0\n{line}{TAIL}"
            ),
        ),
        (
            "a block without ENDBLK",
            format!(
                "0\nSECTION\n2\nBLOCKS\n0\nBLOCK\n2\nB\n10\n0\n20\n0\n0\nENDSEC\n{HEAD}{line}{TAIL}"
            ),
        ),
        (
            "a section without ENDSEC",
            format!("{HEAD}{line}0\nSECTION\n2\nOBJECTS\n{TAIL}"),
        ),
        (
            "a group outside any section",
            format!("0\nLINE\n{HEAD}{line}{TAIL}"),
        ),
        (
            "an $INSUNITS that is no unit",
            format!("0\nSECTION\n2\nHEADER\n9\n$INSUNITS\n70\n99\n0\nENDSEC\n{HEAD}{line}{TAIL}"),
        ),
        (
            "an $INSUNITS that is not an integer",
            format!("0\nSECTION\n2\nHEADER\n9\n$INSUNITS\n70\nmm\n0\nENDSEC\n{HEAD}{line}{TAIL}"),
        ),
        (
            "a vertex that is not two numbers",
            format!("{HEAD}0\nLWPOLYLINE\n90\n2\n10\n0\n20\nx\n10\n1\n20\n1\n{line}{TAIL}"),
        ),
        (
            "a polyface mesh",
            format!("{HEAD}0\nPOLYLINE\n70\n64\n0\nVERTEX\n10\n0\n20\n0\n0\nSEQEND\n{line}{TAIL}"),
        ),
        (
            "a vertex without a point",
            format!(
                "{HEAD}0\nPOLYLINE\n70\n0\n0\nVERTEX\n10\n0\n0\nVERTEX\n10\n1\n20\n1\n0\nVERTEX\n10\n2\n20\n0\n0\nSEQEND\n{line}{TAIL}"
            ),
        ),
        (
            "a zero extrusion",
            format!("{HEAD}0\nCIRCLE\n10\n0\n20\n0\n40\n1\n210\n0\n220\n0\n230\n0\n{line}{TAIL}"),
        ),
        (
            "a hatch path without its type",
            format!("{HEAD}0\nHATCH\n2\nSOLID\n91\n1\n93\n1\n{line}{TAIL}"),
        ),
        (
            "a hatch edge of an unknown type",
            format!("{HEAD}0\nHATCH\n2\nSOLID\n91\n1\n92\n1\n93\n1\n72\n9\n{line}{TAIL}"),
        ),
        (
            "a hatch spline edge with decreasing knots",
            format!(
                "{HEAD}0\nHATCH\n2\nSOLID\n91\n1\n92\n1\n93\n1\n72\n4\n94\n1\n73\n0\n74\n0\n95\n4\n96\n2\n40\n1\n40\n0\n40\n1\n40\n1\n10\n0\n20\n0\n10\n1\n20\n1\n{line}{TAIL}"
            ),
        ),
    ];
    for (what, text) in &cases {
        // Strict: an error, with a line inside the file.
        let lines = text.lines().count();
        match strict(text) {
            Err(batten::io::Error::Syntax { line, .. }) => {
                assert!(
                    (1..=lines).contains(&line),
                    "{what}: line {line} of {lines}"
                )
            }
            Err(e) => panic!("{what}: {e}"),
            Ok(d) => panic!(
                "{what}: strict reading accepted it ({} paths)",
                d.paths.len()
            ),
        }
        // Lenient: either the same error (the file cannot be read at all) or a warning
        // with its line, and the good LINE kept.
        if let Ok(d) = read_str(text) {
            assert!(
                d.warnings
                    .iter()
                    .any(|w| w.line.is_some_and(|l| l <= lines)),
                "{what}: no warning with a line: {:?}",
                d.warnings
            );
            assert!(!d.paths.is_empty(), "{what}: the good LINE was lost");
        }
    }
    assert!(cases.len() >= 41, "{}", cases.len());
}

#[test]
#[ignore = "slow: expands 2^20 block references (6 s in a debug build); CI runs it"]
fn arrays_and_nesting_are_bounded() {
    // A MINSERT of 10^5 x 10^4 copies: refused before any is made.
    let t = format!(
        "0\nSECTION\n2\nBLOCKS\n0\nBLOCK\n2\nB\n10\n0\n20\n0\n0\nLINE\n10\n0\n20\n0\n11\n1\n21\n1\n0\nENDBLK\n0\nENDSEC\n{HEAD}0\nINSERT\n2\nB\n10\n0\n20\n0\n70\n100000\n71\n10000\n44\n1\n45\n1\n{TAIL}"
    );
    let started = std::time::Instant::now();
    let e = read_str(&t).unwrap_err().to_string();
    assert!(e.contains("block references"), "{e}");
    assert!(started.elapsed().as_secs() < 2);
    // 30 levels of blocks, each inserting the previous one twice: 2^30 copies, refused.
    let mut blocks = String::from(
        "0\nSECTION\n2\nBLOCKS\n0\nBLOCK\n2\nB0\n10\n0\n20\n0\n0\nLINE\n10\n0\n20\n0\n11\n1\n21\n1\n0\nENDBLK\n",
    );
    for i in 1..=30 {
        blocks.push_str(&format!(
            "0\nBLOCK\n2\nB{i}\n10\n0\n20\n0\n0\nINSERT\n2\nB{p}\n10\n0\n20\n0\n0\nINSERT\n2\nB{p}\n10\n1\n20\n0\n0\nENDBLK\n",
            p = i - 1
        ));
    }
    let t = format!("{blocks}0\nENDSEC\n{HEAD}0\nINSERT\n2\nB30\n10\n0\n20\n0\n{TAIL}");
    let started = std::time::Instant::now();
    assert!(read_str(&t).is_err());
    assert!(started.elapsed().as_secs() < 10);
}

#[test]
fn dxf_to_svg_keeps_units_layers_and_what_is_hidden() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let doc = batten::io::read_file(&root.join("formats/dxf/plate.dxf"), None).unwrap();
    let (bytes, _) = batten::io::write_bytes(
        &doc,
        batten::io::Format::Svg,
        &batten::io::WriteOptions::default(),
    )
    .unwrap();
    let text = String::from_utf8(bytes).unwrap();
    assert!(text.contains("width=\"80mm\" height=\"35mm\""), "{text}");
    assert!(text.contains("inkscape:label=\"Cut\""), "{text}");
    assert_eq!(text.matches("display=\"none\"").count(), 1, "{text}");
    // Back in the model frame: the same curves where they were (y up, mm).
    let mut back = batten::io::svg::read(&text, &Default::default()).unwrap();
    assert_eq!(back.paths.len(), 6); // the hidden construction line is not drawn
    back.to_model();
    assert_eq!(back.frame.unit, batten::io::Unit::Mm);
    let start = back.paths[0].subpaths[0].segments[0].start();
    assert!(start.abs().max_element() < 1e-12, "{start}");
    let Segment::Arc(h) = &back.paths[5].subpaths[0].segments[0] else {
        panic!()
    };
    assert!((h.center - DVec3::new(70.0, 10.0, 0.0)).length() < 1e-12);
}

/// SPLINEs given by fit points only: batten's interpolation (a cubic through the points
/// with chord-length knots; natural ends, or the end tangents at unit speed) agrees with
/// ezdxf's within 1e-9 of the size; a closed one is periodic: through every fit point and
/// C2 where it closes.
#[test]
fn fit_point_splines_are_interpolated_as_cad_programs_do() {
    let fit = "11\n0\n21\n0\n31\n0\n11\n3\n21\n4\n31\n0\n11\n7\n21\n3\n31\n0\n11\n8\n21\n-2\n31\n0\n11\n12\n21\n0\n31\n0\n";
    // An R2000 header: ezdxf reads the end tangents of R2000 files only.
    let text = format!(
        "0\nSECTION\n2\nHEADER\n9\n$ACADVER\n1\nAC1015\n0\nENDSEC\n{HEAD}0\nSPLINE\n100\nAcDbEntity\n8\n0\n100\nAcDbSpline\n70\n1032\n71\n3\n74\n5\n{fit}\
         0\nSPLINE\n100\nAcDbEntity\n8\n0\n100\nAcDbSpline\n70\n1032\n71\n3\n74\n5\n12\n0\n22\n1\n32\n0\n13\n1\n23\n-1\n33\n0\n{fit}\
         0\nSPLINE\n100\nAcDbEntity\n8\n0\n100\nAcDbSpline\n70\n8\n71\n3\n74\n2\n11\n0\n21\n5\n31\n0\n11\n4\n21\n8\n31\n0\n{TAIL}"
    );
    let d = strict(&text).unwrap();
    assert_eq!(d.paths.len(), 3);
    for p in &d.paths {
        let Segment::BSpline(b) = &p.subpaths[0].segments[0] else {
            panic!("{:?}", p.subpaths[0].segments[0])
        };
        assert_eq!(b.degree(), 3);
        assert!(b.weights().is_none());
    }
    let Segment::BSpline(b) = &d.paths[0].subpaths[0].segments[0] else {
        unreachable!()
    };
    // Simple interior knots (the curve is C2), at the chord lengths.
    assert_eq!(b.knots().len(), 5 + 6, "{:?}", b.knots());
    assert!((b.knots()[4] - 5.0).abs() < 1e-12, "{:?}", b.knots());
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let f = dir.join("fit-point-splines.dxf");
    std::fs::write(&f, &text).unwrap();
    if let Some(py) = python() {
        let a = oracle(&py, &[f]);
        compare(&d, a[0]["curves"].as_array().unwrap(), 1e-9).unwrap();
    }
    // Closed (70 bit 1): periodic through the five points.
    let closed = format!("{HEAD}0\nSPLINE\n70\n1033\n71\n3\n74\n5\n{fit}{TAIL}");
    let d = strict(&closed).unwrap();
    assert!(d.paths[0].subpaths[0].closed);
    let Segment::BSpline(b) = &d.paths[0].subpaths[0].segments[0] else {
        unreachable!()
    };
    let (lo, hi) = b.domain();
    let start = b.derivatives(lo, 2);
    let end = b.derivatives(hi, 2);
    for k in 0..3 {
        assert!(
            (start[k] - end[k]).length() < 1e-9 * (1.0 + start[k].length()),
            "derivative {k}: {} vs {}",
            start[k],
            end[k]
        );
    }
    for q in [[0.0, 0.0], [3.0, 4.0], [7.0, 3.0], [8.0, -2.0], [12.0, 0.0]] {
        let q = DVec3::new(q[0], q[1], 0.0);
        let seg = &d.paths[0].subpaths[0].segments[0];
        assert!(batten::measure::nearest(seg, q).1 < 1e-9, "{q}");
    }
}
