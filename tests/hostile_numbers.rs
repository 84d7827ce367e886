//! NaN, infinities, 1e308, subnormals and -0.0 in every format: rejected with an error that
//! says where, or handled exactly. What each format does is documented in its
//! `formats/*/README.md` ("Hostile numbers").

use batten::continuity::{Continuity, EnforceOptions, enforce};
use batten::io::{self, Error, Format, gltf, obj, svg};
use batten::{BSpline, Bezier, DVec3, Path, RationalBezier, Segment, Subpath};

fn svg_doc(d: &str) -> String {
    format!("<svg xmlns=\"http://www.w3.org/2000/svg\"><path d=\"{d}\"/></svg>")
}

fn strict(text: &str) -> Result<io::Document, Error> {
    svg::read(text, &svg::ReadOptions::strict(true))
}

#[test]
fn svg_numbers() {
    // NaN and inf are not SVG numbers; 1e999 overflows f64: errors with a place.
    for d in ["M NaN 0", "M inf 0", "M 0 0 L 1e999 0", "M 0 0 L -1e400 1"] {
        match strict(&svg_doc(d)) {
            Err(Error::Syntax { line, column, .. }) => assert!(line == 1 && column > 1, "{d}"),
            other => panic!("{d}: {other:?}"),
        }
    }
    // 1e308 reads; relative steps that add up past f64 are an error, not an infinity.
    let big = strict(&svg_doc("M 1e308 0 L -1e308 1")).unwrap();
    assert_eq!(
        big.paths[0].subpaths[0].segments[0].end(),
        DVec3::new(-1e308, 1.0, 0.0)
    );
    assert!(strict(&svg_doc("M 1e308 0 l 1e308 0")).is_err());
    // Subnormals are kept bit for bit, and written back so; -0 reads as zero (the sign of
    // a zero is not promised to survive a write).
    let tiny = 5e-324_f64;
    let doc = strict(&svg_doc(&format!("M {tiny:e} -0 L 1 -0"))).unwrap();
    let s = doc.paths[0].subpaths[0].segments[0].start();
    assert_eq!(s.x.to_bits(), tiny.to_bits());
    assert_eq!(s.y, 0.0);
    let (text, _) = svg::to_string(&doc.paths, &doc.frame, &svg::WriteOptions::default()).unwrap();
    let back = strict(&text).unwrap();
    let t = back.paths[0].subpaths[0].segments[0].start();
    assert_eq!(t.x.to_bits(), s.x.to_bits(), "{text}");
    assert_eq!(t.y, 0.0);
}

#[test]
fn obj_numbers() {
    for (v, col) in [
        ("v nan 0 0", 3),
        ("v 0 inf 0", 5),
        ("v 0 0 -infinity", 7),
        ("v 1e999 0 0", 3),
    ] {
        match obj::read_with(&format!("{v}\n"), &obj::ReadOptions::strict(true)) {
            Err(Error::Syntax {
                line,
                column,
                message,
            }) => {
                assert_eq!((line, column), (1, col), "{v}: {message}");
            }
            other => panic!("{v}: {other:?}"),
        }
    }
    let doc = obj::read("v 1e308 -0 5e-324\nv -1e308 0 0\nl 1 2\n").unwrap();
    let s = &doc.paths[0].subpaths[0].segments[0];
    assert_eq!(s.start().x, 1e308);
    assert_eq!(s.start().y, 0.0);
    assert_eq!(s.start().z, 5e-324);
    let text = obj::to_string(&doc.paths, &doc.frame, &obj::WriteOptions::default()).unwrap();
    let back = obj::read(&text).unwrap();
    assert_eq!(back.paths[0].subpaths, doc.paths[0].subpaths);
    // A weight of zero or below in a rational curve is an error, NaN weights too.
    let e = obj::read_with(
        "v 0 0 0 nan\nv 1 0 0\ncstype rat bezier\ndeg 1\ncurv 0 1 1 2\nparm u 0 1\nend\n",
        &obj::ReadOptions::strict(true),
    );
    assert!(e.is_err());
}

#[test]
fn gltf_numbers() {
    // Reading: NaN and infinities in accessors are errors (tests/gltf_malformed.rs checks
    // each with its JSON path). Writing: what f32 cannot hold is an error, not an infinity.
    let line = |p: DVec3| {
        Path::new(vec![Subpath::new(
            vec![Segment::Line([DVec3::ZERO, p])],
            false,
        )])
    };
    let e = gltf::write(
        &[line(DVec3::new(1e308, 0.0, 0.0))],
        &batten::io::Frame::default(),
        &gltf::WriteOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("does not fit in the f32"), "{e}");
    let curve = Path::new(vec![Subpath::new(
        vec![Segment::Bezier(
            Bezier::new(vec![DVec3::ZERO, DVec3::X * 1e39, DVec3::Y, DVec3::ONE]).unwrap(),
        )],
        false,
    )]);
    assert!(
        gltf::write(
            &[curve],
            &batten::io::Frame::default(),
            &gltf::WriteOptions::default()
        )
        .is_err()
    );
    // Subnormal f32 values survive (f32 subnormals are exact in f64); -0 is zero.
    let small = f32::from_bits(1) as f64;
    let p = line(DVec3::new(small, -0.0, 1.0));
    let out = gltf::write(
        std::slice::from_ref(&p),
        &batten::io::Frame::default(),
        &gltf::WriteOptions::default(),
    )
    .unwrap();
    let back = gltf::read(&out.main, &gltf::ReadOptions::default()).unwrap();
    let e = back.paths[0].subpaths[0].segments[0].end();
    assert_eq!(e.x, small);
    assert_eq!(e.y, 0.0);
    // Key times: equal in f32 is an error (glTF needs them to increase).
    let mut sub = Subpath::new(
        vec![
            Segment::Line([DVec3::ZERO, DVec3::X]),
            Segment::Line([DVec3::X, DVec3::Y]),
        ],
        false,
    );
    sub.set_knots(Some(vec![1.0, 1.0 + 1e-12, 2.0])).unwrap();
    let e = gltf::write(
        &[Path::new(vec![sub])],
        &batten::io::Frame::default(),
        &gltf::WriteOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("equal in f32"), "{e}");
}

#[test]
fn model_constructors_reject_non_finite_points() {
    assert!(Segment::line(DVec3::ZERO, DVec3::new(f64::NAN, 0.0, 0.0)).is_err());
    assert!(Segment::bezier(vec![DVec3::ZERO, DVec3::splat(f64::INFINITY), DVec3::ONE]).is_err());
    // A finite point whose weighted (homogeneous) form overflows: 1e308 times 8.
    let big = DVec3::new(1e308, 0.0, 0.0);
    let e = RationalBezier::new(&[DVec3::ZERO, big, DVec3::ONE], &[1.0, 8.0, 1.0]).unwrap_err();
    assert!(e.to_string().contains("weighted control point"), "{e}");
    assert!(RationalBezier::new(&[DVec3::ZERO, big, DVec3::ONE], &[1.0, 1.0, 1.0]).is_ok());
    let nurbs = |w: f64| {
        BSpline::new(
            2,
            vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
            vec![DVec3::ZERO, big, DVec3::ONE],
            Some(vec![1.0, w, 1.0]),
        )
    };
    let e = nurbs(8.0).unwrap_err();
    assert!(e.to_string().contains("weighted control point"), "{e}");
    assert!(nurbs(1.0).is_ok());
    // An arc whose angles are finite but whose end angle is not (start + sweep overflows):
    // its end would be NaN. Found by fuzz flatten, kept in its regressions.
    let e = batten::Arc::in_xy([0.0; 2], [1.0; 2], 0.0, -1.5e308, -1.5e308).unwrap_err();
    assert!(e.to_string().contains("start + sweep"), "{e}");
    let near = batten::Arc::in_xy([0.0; 2], [1.0; 2], 0.0, -1.5e308, 1.5e308).unwrap();
    assert!(near.eval(1.0).is_finite());
    // and every reader goes through the same checks: a NaN never enters a Document.
    for (bytes, f) in [
        (&b"v 0 0 0\nv NaN 0 0\nl 1 2\n"[..], Format::Obj),
        (
            &b"<svg xmlns=\"http://www.w3.org/2000/svg\"><rect width=\"NaN\" height=\"1\"/></svg>"
                [..],
            Format::Svg,
        ),
    ] {
        if let Ok(doc) = io::read_bytes(bytes, f, &io::ReadOptions::default()) {
            for p in &doc.paths {
                for s in p.segments() {
                    assert!(s.start().is_finite() && s.end().is_finite(), "{f:?}: {s:?}");
                }
            }
        }
    }
}

#[test]
fn svg_lengths() {
    // Exponents are part of a length's number ("1e1" is 10, not 1 in unit "e1").
    let doc = strict(
        "<svg xmlns=\"http://www.w3.org/2000/svg\"><rect width=\"1e1\" height=\"2E0px\"/></svg>",
    )
    .unwrap();
    let s = &doc.paths[0].subpaths[0];
    assert_eq!(s.segments[1].start(), DVec3::new(10.0, 0.0, 0.0));
    assert_eq!(s.segments[2].start(), DVec3::new(10.0, 2.0, 0.0));
    // NaN, infinities and overflowing lengths count as missing, with a warning each.
    let doc = strict("<svg xmlns=\"http://www.w3.org/2000/svg\"><rect width=\"NaN\" height=\"1\"/><circle r=\"1e999\"/><rect width=\"1\" height=\"inf\"/></svg>").unwrap();
    assert!(doc.paths.is_empty());
    assert_eq!(doc.warnings.len(), 3, "{:?}", doc.warnings);
    assert!(
        doc.warnings
            .iter()
            .all(|w| w.message.contains("is not a finite length"))
    );
}

/// Snapping two ends near `f64::MAX` meets them at their midpoint without overflowing
/// (their sum is beyond `f64::MAX`).
#[test]
fn c0_snaps_ends_near_the_largest_f64() {
    let v = |x: f64, y: f64| DVec3::new(x, y, 0.0);
    let mut s = Subpath::new(
        vec![
            Segment::Line([v(0.0, 0.0), v(1.7e308, 0.0)]),
            Segment::Line([v(1.6e308, 0.0), v(1.6e308, 1.0)]),
        ],
        false,
    );
    let report = enforce(&mut s, Continuity::C0, &EnforceOptions::default()).unwrap();
    assert!(report.unenforceable.is_empty(), "{report:?}");
    let (a, b) = (s.segments[0].end(), s.segments[1].start());
    assert_eq!(a, b);
    assert!(
        (a.x - 1.65e308).abs() <= 1e-15 * 1.65e308 && a.y == 0.0,
        "{a}"
    );
}

#[test]
fn a_spike_whose_chord_squares_underflow_flattens_within_tolerance() {
    // A quadratic 1.65e-24 tall over a chord 2.6e-153 long (found by the fuzz target
    // `flatten`): the chord test compares squares, and tol^2 |D|^2 = 1.6e-361 underflowed
    // to 0, as did the left side, so 0 <= 0 proved the one chord, 4e-25 off the curve.
    use batten::DVec2;
    let p = [
        DVec2::new(6.013474640337267e-154, 6.013470016999068e-154),
        DVec2::new(6.149016149123864e-154, 1.6543614230946747e-24),
        DVec2::new(3.1633852991942185e-153, 6.013470016999068e-154),
    ];
    let tol = 1.6543614230946747e-28;
    let mut out = vec![p[0]];
    batten::measure::flatten_bezier(&p, tol, &mut out);
    let curve = Bezier::from_slice(&p).unwrap();
    for i in 0..=1000 {
        let q = curve.eval(i as f64 / 1000.0);
        let d = batten::measure::distance_to_polyline(q, &out);
        assert!(
            d <= tol * (1.0 + 1e-9),
            "sample {i}: {d:e} from the polyline"
        );
    }
}
