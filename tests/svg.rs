//! The SVG reader and writer: the corpus's path-data, number and transform tables, the
//! grammar's traps, malformed input, round trips, and every corpus file loading.

mod common;

use batten::io::Error;
use batten::io::svg::path_data::{
    AbsSegment, PathErrorKind, RawPath, RawSegment, absolutize, parse_number, parse_raw,
};
use batten::io::svg::transform::parse_transform;
use batten::io::svg::{self, ReadOptions, WriteOptions};
use batten::{Arc, DVec3, Path, Segment, Subpath};
use proptest::prelude::*;
use std::path::PathBuf;

fn corpus() -> Option<PathBuf> {
    let dir = PathBuf::from(std::env::var_os("BATTEN_CORPUS")?);
    dir.is_dir().then_some(dir)
}

fn cases() -> Option<String> {
    let Some(dir) = corpus() else {
        common::corpus_missing("svg/cases.md tests");
        return None;
    };
    Some(std::fs::read_to_string(dir.join("svg/cases.md")).expect("svg/cases.md"))
}

/// The table rows of one section: cells with the surrounding backticks and quotes removed.
fn rows(text: &str, heading: &str) -> Vec<Vec<String>> {
    let section = text
        .split("\n## ")
        .find(|s| s.starts_with(heading))
        .unwrap_or_else(|| panic!("section {heading}"));
    section
        .lines()
        .filter(|l| {
            l.starts_with("| ")
                && !l.starts_with("| test")
                && !l.starts_with("| input")
                && !l.starts_with("|---")
        })
        .map(|l| {
            l.trim()
                .trim_matches('|')
                .split(" | ")
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

fn unquote(cell: &str) -> String {
    let c = cell.trim().trim_matches('`');
    let c = c
        .strip_prefix('"')
        .and_then(|c| c.strip_suffix('"'))
        .unwrap_or(c);
    c.replace("\\t", "\t").replace("\\n", "\n")
}

/// svgtypes' Debug form of our raw segments, normalized the way the table writes them.
fn normalize(s: &str) -> String {
    s.replace(", }", " }")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn svgtypes_raw_segment_table() {
    let Some(text) = cases() else { return };
    let table = rows(&text, "1.");
    assert!(table.len() >= 20);
    for row in &table {
        let (name, input, expected) = (&row[0], unquote(&row[1]), &row[2]);
        let (segs, _) = parse_raw(&input);
        let got = segs
            .iter()
            .map(|s| format!("{s:?}"))
            .collect::<Vec<_>>()
            .join("; ");
        let want = if expected.starts_with("(nothing") {
            String::new()
        } else {
            normalize(expected)
        };
        assert_eq!(normalize(&got), want, "{name}: {input:?}");
    }
}

fn simple_form(s: &AbsSegment) -> String {
    match *s {
        AbsSegment::MoveTo(p) => format!("MoveTo {{ x: {:?}, y: {:?} }}", p[0], p[1]),
        AbsSegment::LineTo(p) => format!("LineTo {{ x: {:?}, y: {:?} }}", p[0], p[1]),
        AbsSegment::CubicTo(a, b, p) => format!(
            "CurveTo {{ x1: {:?}, y1: {:?}, x2: {:?}, y2: {:?}, x: {:?}, y: {:?} }}",
            a[0], a[1], b[0], b[1], p[0], p[1]
        ),
        AbsSegment::QuadTo(a, p) => format!(
            "Quadratic {{ x1: {:?}, y1: {:?}, x: {:?}, y: {:?} }}",
            a[0], a[1], p[0], p[1]
        ),
        AbsSegment::ArcTo { .. } => "ArcTo".into(),
        AbsSegment::ClosePath => "ClosePath".into(),
    }
}

#[test]
fn svgtypes_simplified_segment_table() {
    let Some(text) = cases() else { return };
    let table = rows(&text, "2.");
    let mut checked = 0;
    for row in &table {
        let (name, input, expected) = (&row[0], unquote(&row[1]), &row[2]);
        let abs = absolutize(&parse_raw(&input).0);
        if name == "arc_to" {
            // svgtypes turns the arc into exactly 2 cubics through kurbo; batten keeps the
            // arc. Its end points and the cubics' end points agree.
            assert!(matches!(
                abs[1],
                AbsSegment::ArcTo {
                    to: [150.0, 100.0],
                    ..
                }
            ));
            let subs = svg::subpaths_from(&abs);
            let Segment::Arc(a) = &subs[0].segments[0] else {
                panic!("{name}: {subs:?}")
            };
            assert!((a.eval(0.0) - DVec3::new(30.0, 40.0, 0.0)).length() < 1e-12);
            assert!((a.eval(1.0) - DVec3::new(150.0, 100.0, 0.0)).length() < 1e-12);
            checked += 1;
            continue;
        }
        let got = abs.iter().map(simple_form).collect::<Vec<_>>().join("; ");
        assert_eq!(normalize(&got), normalize(expected), "{name}: {input:?}");
        checked += 1;
    }
    assert_eq!(checked, table.len());
}

#[test]
fn svgtypes_number_table() {
    let Some(text) = cases() else { return };
    let table = rows(&text, "3.");
    assert!(table.len() >= 30);
    for row in &table {
        let input = unquote(&row[0]);
        match parse_number(&input) {
            Ok((x, _)) => {
                let want: f64 = row[1]
                    .parse()
                    .unwrap_or_else(|_| panic!("{input:?}: expected error '{}', got {x}", row[1]));
                assert_eq!(x, want, "{input:?}");
            }
            Err(e) => assert!(
                row[1].starts_with("error"),
                "{input:?}: unexpected error {e}"
            ),
        }
    }
}

#[test]
fn svgtypes_transform_table() {
    let Some(text) = cases() else { return };
    let table = rows(&text, "4.");
    assert!(table.len() >= 13);
    for row in &table {
        let input = unquote(&row[0]);
        match parse_transform(&input) {
            Ok(m) => {
                let [a, b, c, d, e, f] = m.to_cols_array();
                let got = format!("matrix({a} {b} {c} {d} {e} {f})");
                assert_eq!(got, unquote(&row[1]), "{input:?}");
            }
            Err(e) => assert!(
                row[1].starts_with("error"),
                "{input:?}: unexpected error {e}"
            ),
        }
    }
}

fn model(d: &str) -> Vec<Subpath> {
    svg::subpaths_from(&absolutize(&parse_raw(d).0))
}

fn v(x: f64, y: f64) -> DVec3 {
    DVec3::new(x, y, 0.0)
}

#[test]
fn kurbo_lyon_and_svgpathtools_rows() {
    // cases.md section 6 (kurbo svg.rs tests).
    let s = model("m10 10 100 0 0 100 -100 0z");
    assert_eq!(s[0].segments.len(), 4);
    assert!(s[0].closed);
    assert_eq!(
        model("M3.5 8a.5.5 0 01.5-.5h8a.5.5 0 010 1H4a.5.5 0 01-.5-.5z")[0]
            .segments
            .len(),
        5,
        "three arcs and two lines; kurbo's 6 counts the closepath element, which here \
         returns to where the path already is, so batten adds no closing line"
    );
    let scaled = model("M 100 100 A 25 25 0 1 0 -25 25 z");
    assert_eq!(
        scaled[0].segments.len(),
        2,
        "arc (radii scaled up) and the closing line"
    );
    let Segment::Arc(a) = &scaled[0].segments[0] else {
        panic!()
    };
    assert!((a.eval(1.0) - v(-25.0, 25.0)).length() < 1e-9);
    let r = model("M 100 100 h 25 a 25 25 0 1 0 -25 25 z");
    let length = r[0].length(1e-9);
    assert_eq!(length.round(), 168.0, "perimeter (kurbo regression #51)");
    assert_eq!(
        parse_raw("L10 10 100 0 0 100").1.unwrap().kind,
        PathErrorKind::ExpectedMoveTo
    );
    let t = model("M 0 0 L 1e-123 -4E+5");
    assert_eq!(
        t[0].segments[0],
        Segment::Line([v(0.0, 0.0), v(1e-123, -4e5)])
    );
    // Section 7 (lyon_extra parser tests).
    assert!(parse_raw("").0.is_empty() && parse_raw("").1.is_none());
    assert!(parse_raw(" ").0.is_empty() && parse_raw(" ").1.is_none());
    assert_eq!(
        format!("{:?}", parse_raw("M 0.6.5").0),
        "[MoveTo { abs: true, x: 0.6, y: 0.5 }]"
    );
    assert!(parse_raw("M 1e-2 -1E3").1.is_none());
    assert_eq!(parse_raw("x 0 0 0").1.unwrap().offset, 0);
    let e = parse_raw("\n M 0 \n0 1 x 1 1 1").1.unwrap();
    // Line 2, column 4 in lyon's 0-based count. lyon calls it a bad command; here the
    // implicit lineto "1" still needs its y, so a number is what is missing at the 'x'.
    assert_eq!((e.offset, e.kind), (11, PathErrorKind::ExpectedNumber));
    for bad in [
        "M 0 --1",
        "M 0 1ee2",
        "M 0 1e--1",
        "M 0 *2",
        "M 0 e",
        "M 0 1e",
    ] {
        assert!(parse_raw(bad).1.is_some(), "{bad}");
    }
    // The SVG grammar allows '+' (lyon rejects it: cases.md notes the conflict).
    assert_eq!(
        format!("{:?}", parse_raw("M 0 +1").0),
        "[MoveTo { abs: true, x: 0.0, y: 1.0 }]"
    );
    // A command after Z starts at the subpath start (SVG 2 path grammar, 9.3.3); lyon
    // stops there instead.
    let z = model("M 0 0 Z L 1 1 2 2 L 3 3 Z M 4 4");
    assert_eq!(z[0].segments[0], Segment::Line([v(0.0, 0.0), v(1.0, 1.0)]));
    for ok in [
        "M 1e-9 0",
        "M -1e-9 0",
        "M -1e11 0",
        "M 1.e-9 1.4e-4z",
        "M 1.6e-9 1.4e-4 z",
        "M0 1.6e-9L0 1.4e-4",
    ] {
        assert!(parse_raw(ok).1.is_none(), "{ok}");
    }
    assert!(parse_raw("0 0M").1.is_some());
    // Section 8 (svgpathtools test_parsing.py).
    let s = model("M 100 100 L 300 100 L 200 300 z");
    assert_eq!(
        s[0].segments,
        vec![
            Segment::Line([v(100.0, 100.0), v(300.0, 100.0)]),
            Segment::Line([v(300.0, 100.0), v(200.0, 300.0)]),
            Segment::Line([v(200.0, 300.0), v(100.0, 100.0)])
        ]
    );
    assert!(s[0].closed);
    let s = model("M 0 0 L 50 20 M 100 100 L 300 100 L 200 300 z");
    assert_eq!(s.len(), 2);
    assert_eq!(
        s[1].segments[2],
        Segment::Line([v(200.0, 300.0), v(100.0, 100.0)])
    );
    let s = model("M100,200 C100,100 250,100 250,200 S400,300 400,200");
    assert_eq!(
        s[0].segments[1],
        Segment::bezier(vec![
            v(250.0, 200.0),
            v(250.0, 300.0),
            v(400.0, 300.0),
            v(400.0, 200.0)
        ])
        .unwrap()
    );
    let s = model("M200,300 Q400,50 600,300 T1000,300");
    assert_eq!(
        s[0].segments[1],
        Segment::bezier(vec![v(600.0, 300.0), v(800.0, 550.0), v(1000.0, 300.0)]).unwrap()
    );
    let s = model("M300,200 h-150 a150,150 0 1,0 150,-150 z");
    let Segment::Arc(a) = &s[0].segments[1] else {
        panic!()
    };
    assert!(
        (a.eval(0.0) - v(150.0, 200.0)).length() < 1e-9
            && (a.eval(1.0) - v(300.0, 50.0)).length() < 1e-9
    );
    assert!(
        a.sweep < 0.0 && a.sweep.abs() > std::f64::consts::PI,
        "large arc, sweep flag 0"
    );
    assert_eq!(
        s[0].segments[2],
        Segment::Line([s[0].segments[1].end(), v(300.0, 200.0)])
    );
    let s = model("M 0 0 L 50 20 m 50 80 L 300 100 L 200 300 z");
    assert_eq!(s[1].segments[0].start(), v(100.0, 100.0));
    let s = model("M100,200 s 150,-100 150,0");
    assert_eq!(
        s[0].segments[0],
        Segment::bezier(vec![
            v(100.0, 200.0),
            v(100.0, 200.0),
            v(250.0, 100.0),
            v(250.0, 200.0)
        ])
        .unwrap()
    );
    let s = model("M100,200 t 150,0");
    assert_eq!(
        s[0].segments[0],
        Segment::bezier(vec![v(100.0, 200.0), v(100.0, 200.0), v(250.0, 200.0)]).unwrap()
    );
    assert_eq!(
        model("M100,200c10-5,20-10,30-20"),
        model("M 100 200 c 10 -5 20 -10 30 -20")
    );
    let s = model("M-3.4e38 3.4E+38L-3.4E-38,3.4e-38");
    assert_eq!(
        s[0].segments[0],
        Segment::Line([v(-3.4e38, 3.4e38), v(-3.4e-38, 3.4e-38)])
    );
    let (segs, err) = parse_raw("M 100 100 L 200 200 Z 100 200");
    assert_eq!(segs.len(), 3);
    assert_eq!(err.unwrap().kind, PathErrorKind::NumberAfterClosePath);
    let s = model("M  100 250    S  200 200   200 250     300 300   300 250");
    assert_eq!(
        s[0].segments[1],
        Segment::bezier(vec![
            v(200.0, 250.0),
            v(200.0, 300.0),
            v(300.0, 300.0),
            v(300.0, 250.0)
        ])
        .unwrap()
    );
}

#[test]
fn arcs_convert_to_centre_form_as_svgpathtools_says() {
    // oracles.md section C: Arc(start 0, radii 100+50j, rotation 0, large, sweep, end 100+50j).
    for (large, sweep, c, theta, delta) in [
        (false, false, (100.0, 0.0), 180.0, -90.0),
        (true, false, (0.0, 50.0), -90.0, -270.0),
        (false, true, (0.0, 50.0), -90.0, 90.0),
        (true, true, (100.0, 0.0), 180.0, 270.0),
    ] {
        let a = Arc::from_svg_endpoint([0.0, 0.0], [100.0, 50.0], 0.0, large, sweep, [100.0, 50.0])
            .unwrap();
        assert!(
            (a.center - v(c.0, c.1)).length() < 1e-9,
            "{large} {sweep}: {:?}",
            a.center
        );
        let start = a.start.to_degrees();
        assert!(
            ((start - theta).rem_euclid(360.0)).min((theta - start).rem_euclid(360.0)) < 1e-9,
            "{start}"
        );
        assert!((a.sweep.to_degrees() - delta).abs() < 1e-9);
        let (r, rot, l, s) = a.to_svg_endpoint().unwrap();
        assert!((r[0] - 100.0).abs() < 1e-9 && (r[1] - 50.0).abs() < 1e-9 && rot.abs() < 1e-9);
        assert_eq!((l, s), (large, sweep));
    }
    assert!(
        Arc::from_svg_endpoint([1.0, 1.0], [5.0, 5.0], 0.0, false, false, [1.0, 1.0]).is_none()
    );
    assert!(
        Arc::from_svg_endpoint([0.0, 0.0], [0.0, 5.0], 0.0, false, false, [1.0, 1.0]).is_none()
    );
}

const DOC: &str = r##"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">
  <defs><path id="tick" d="M0 0 V5"/></defs>
  <g transform="translate(10 20)">
    <g transform="scale(2)"><path id="wave" class="c" d="M0 0 C 1 2 3 2 4 0"/></g>
    <rect id="r" x="1" y="2" width="10" height="4" rx="1"/>
    <circle id="c" cx="5" cy="5" r="2"/>
    <ellipse id="e" cx="5" cy="5" rx="3"/>
    <line id="l" x1="0" y1="0" x2="3" y2="4"/>
    <polyline id="pl" points="0,0 1,1 2,0"/>
    <polygon id="pg" points="0 0 1 1 2 0"/>
    <use xlink:href="#tick" x="100"/>
  </g>
</svg>"##;

#[test]
fn documents_apply_transforms_shapes_ids_and_use() {
    let doc = svg::read(DOC, &ReadOptions::default()).unwrap();
    let by = |id: &str| {
        doc.paths
            .iter()
            .find(|p| p.name.as_deref() == Some(id))
            .unwrap_or_else(|| panic!("{id}"))
    };
    let wave = &by("wave").subpaths[0].segments[0];
    assert_eq!(wave.start(), v(10.0, 20.0));
    assert_eq!(wave.end(), v(18.0, 20.0));
    assert!(by("wave").metadata.contains(&("class".into(), "c".into())));
    // rect with rx only: ry = rx; four lines and four quarter arcs, closed.
    let r = &by("r").subpaths[0];
    assert!(r.closed && r.segments.len() == 8);
    assert_eq!(r.segments[0].start(), v(12.0, 22.0));
    let c = &by("c").subpaths[0];
    assert!(matches!(c.segments[0], Segment::Arc(_)));
    assert!((c.segments[0].eval(0.25) - v(15.0, 27.0)).length() < 1e-12);
    // ellipse with rx only: ry = rx ("auto").
    assert!((by("e").subpaths[0].segments[0].eval(0.25) - v(15.0, 28.0)).length() < 1e-12);
    assert_eq!(
        by("l").subpaths[0].segments[0],
        Segment::Line([v(10.0, 20.0), v(13.0, 24.0)])
    );
    assert!(!by("pl").subpaths[0].closed && by("pg").subpaths[0].closed);
    assert_eq!(by("pg").subpaths[0].segments.len(), 3);
    // The <use> draws the defs path, moved by x and the group's transform; defs alone draws nothing.
    let ticks: Vec<&Path> = doc
        .paths
        .iter()
        .filter(|p| p.name.as_deref() == Some("tick"))
        .collect();
    assert_eq!(ticks.len(), 1);
    assert_eq!(
        ticks[0].subpaths[0].segments[0],
        Segment::Line([v(110.0, 20.0), v(110.0, 25.0)])
    );
}

/// Malformed documents and path data: (document, strict error line, message fragment).
#[test]
fn malformed_input_is_rejected_with_kind_and_position() {
    let strict = ReadOptions::strict(true);
    let path =
        |d: &str| format!("<svg xmlns=\"http://www.w3.org/2000/svg\">\n<path d=\"{d}\"/>\n</svg>");
    let bad_paths: Vec<(&str, usize, PathErrorKind)> = vec![
        ("L 1 1", 0, PathErrorKind::ExpectedMoveTo),
        ("10 10", 0, PathErrorKind::ExpectedMoveTo),
        ("M", 1, PathErrorKind::ExpectedNumber),
        ("M 1", 3, PathErrorKind::ExpectedNumber),
        ("M 1 1 L", 7, PathErrorKind::ExpectedNumber),
        ("M 1 1 L 2", 9, PathErrorKind::ExpectedNumber),
        ("M 1 1 C 1 2 3 4 5", 17, PathErrorKind::ExpectedNumber),
        ("M 1 1 Q 1 2 3", 13, PathErrorKind::ExpectedNumber),
        ("M 1 1 A 1 1 0 2 0 5 5", 14, PathErrorKind::ExpectedFlag),
        ("M 1 1 A 1 1 0 0 5 5 5", 16, PathErrorKind::ExpectedFlag),
        ("M 1 1 A 1 1 0 0", 15, PathErrorKind::ExpectedFlag),
        ("M 1 1 X 2 2", 6, PathErrorKind::UnexpectedChar('X')),
        ("M 1 1 L 2 2 Z 3", 14, PathErrorKind::NumberAfterClosePath),
        ("M 1 1 L 2 # 2", 10, PathErrorKind::ExpectedNumber),
        ("M 1 1 L 2 2 # 2", 12, PathErrorKind::UnexpectedChar('#')),
        ("M 1e999 0", 2, PathErrorKind::NumberOutOfRange),
        ("M 0 -1e309", 4, PathErrorKind::NumberOutOfRange),
        ("M 0 .", 4, PathErrorKind::ExpectedNumber),
        ("M 0 -", 4, PathErrorKind::ExpectedNumber),
        ("M 0 +", 4, PathErrorKind::ExpectedNumber),
        ("M 0 0 L 1 1,", 12, PathErrorKind::ExpectedNumber),
        ("M 0 0, L 1 1", 7, PathErrorKind::ExpectedNumber),
        ("M ,0 0", 2, PathErrorKind::ExpectedNumber),
        ("M 0 0 L 1 1 ,, 2 2", 13, PathErrorKind::UnexpectedChar(',')),
        ("M 0 0 H", 7, PathErrorKind::ExpectedNumber),
        ("M 0 0 V x", 8, PathErrorKind::ExpectedNumber),
        ("M 0 0 S 1 1 2", 13, PathErrorKind::ExpectedNumber),
        ("M 0 0 T 1", 9, PathErrorKind::ExpectedNumber),
        ("M 0 0 e 1 1", 6, PathErrorKind::UnexpectedChar('e')),
        ("M 0 0 L 1 1 L 2 2 L", 19, PathErrorKind::ExpectedNumber),
        ("M 0 0 a 1 1 0 01", 16, PathErrorKind::ExpectedNumber),
    ];
    for (d, offset, kind) in &bad_paths {
        let (_, err) = parse_raw(d);
        let e = err.unwrap_or_else(|| panic!("{d:?} should fail"));
        assert_eq!((e.offset, e.kind), (*offset, *kind), "{d:?}");
        // In a document: strict mode errors at the attribute's line, lenient mode warns.
        match svg::read(&path(d), &strict) {
            Err(Error::Syntax {
                line: 2, message, ..
            }) => assert!(message.contains(&format!("offset {offset}")), "{message}"),
            other => panic!("{d:?}: {other:?}"),
        }
        let lenient = svg::read(&path(d), &ReadOptions::default()).unwrap();
        assert_eq!(lenient.warnings.len(), 1, "{d:?}");
    }
    // Documents that are broken as XML or by reference.
    let bad_docs: Vec<(&str, usize, &str)> = vec![
        ("<svg", 1, "XML"),
        ("<svg><path d='M0 0'></svg>", 1, "XML"),
        ("", 1, "XML"),
        (
            "<svg xmlns='http://www.w3.org/2000/svg'>\n<g transform='rotate(a)'/></svg>",
            2,
            "transform",
        ),
        (
            "<svg xmlns='http://www.w3.org/2000/svg'>\n<g transform='scale(1,2,3,4,5,6,7)'/></svg>",
            2,
            "transform",
        ),
        (
            "<svg xmlns='http://www.w3.org/2000/svg'>\n<polyline points='0 0 1 1 2'/></svg>",
            2,
            "points",
        ),
        (
            "<svg xmlns='http://www.w3.org/2000/svg' xmlns:x='http://www.w3.org/1999/xlink'>\n<g id='a'><use x:href='#a'/></g></svg>",
            2,
            "cycle",
        ),
        (
            "<svg xmlns='http://www.w3.org/2000/svg'>\n<g id='a'>\n<use href='#b'/></g><g id='b'><use href='#a'/></g></svg>",
            3,
            "cycle",
        ),
        (
            "<svg xmlns='http://www.w3.org/2000/svg'>\n<path d='M 0 0 L 1 nope'/></svg>",
            2,
            "offset 10",
        ),
        (
            "<svg xmlns='http://www.w3.org/2000/svg'><path\n d='M 0 0 Q 1'/></svg>",
            2,
            "path data",
        ),
    ];
    for (doc, line, needle) in &bad_docs {
        match svg::read(doc, &strict) {
            Err(Error::Syntax {
                line: l, message, ..
            }) => {
                assert_eq!(l, *line, "{doc:?}: {message}");
                assert!(
                    message.contains(needle),
                    "{doc:?}: '{message}' lacks '{needle}'"
                );
            }
            other => panic!("{doc:?}: {other:?}"),
        }
    }
    assert!(bad_paths.len() + bad_docs.len() >= 40);
    // Relative coordinates that add up past f64: an error in strict mode, truncated otherwise.
    assert!(matches!(
        svg::read(&path("m 1e308 0 l 1e308 0"), &strict),
        Err(Error::Syntax { line: 2, .. })
    ));
    let doc = svg::read(
        &path("M 0 0 L 1 0 m 1e308 0 l 1e308 0 l 1 1"),
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(doc.paths[0].subpaths.len(), 1);
    assert_eq!(doc.warnings.len(), 1);
    // Lenient mode keeps the path up to the last good segment.
    let doc = svg::read(&path("M 0 0 L 1 1 L 2"), &ReadOptions::default()).unwrap();
    assert_eq!(
        doc.paths[0].subpaths[0].segments,
        vec![Segment::Line([v(0.0, 0.0), v(1.0, 1.0)])]
    );
}

fn finite_coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e6..1e6f64,
        (-1000i32..1000).prop_map(f64::from),
        any::<f64>().prop_filter("finite", |x| x.is_finite())
    ]
}

fn random_path() -> impl Strategy<Value = Path> {
    random_path_with(finite_coord)
}

fn random_path_with<S: Strategy<Value = f64>>(coord: fn() -> S) -> impl Strategy<Value = Path> {
    let pt = move || (coord(), coord()).prop_map(|(x, y)| v(x, y));
    prop::collection::vec(
        (
            pt(),
            prop::collection::vec((0u8..3, pt(), pt(), pt()), 1..6),
            any::<bool>(),
        ),
        1..4,
    )
    .prop_map(move |subs| {
        let subpaths = subs
            .into_iter()
            .map(|(start, segs, closed)| {
                let mut at = start;
                let mut out = Vec::new();
                for (kind, a, b, c) in segs {
                    let s = match kind {
                        0 => Segment::Line([at, c]),
                        1 => Segment::bezier(vec![at, a, c]).unwrap(),
                        _ => Segment::bezier(vec![at, a, b, c]).unwrap(),
                    };
                    at = c;
                    out.push(s);
                }
                if closed && at != start {
                    out.push(Segment::Line([at, start]));
                }
                Subpath::new(out, closed)
            })
            .collect();
        Path {
            name: Some("p".into()),
            subpaths,
            ..Path::default()
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn written_paths_read_back_bit_for_bit(p in random_path()) {
        let (text, warnings) = svg::to_string(std::slice::from_ref(&p), &svg::user_space(), &WriteOptions::default()).unwrap();
        prop_assert!(warnings.is_empty());
        let doc = svg::read(&text, &ReadOptions::strict(true)).unwrap();
        prop_assert_eq!(doc.paths.len(), 1);
        let back = &doc.paths[0];
        prop_assert_eq!(back.name.as_deref(), Some("p"));
        prop_assert_eq!(&back.subpaths, &p.subpaths, "{}", text);
    }

    #[test]
    // Relative output is exact only where differences are: over ordinary drawing magnitudes.
    // (Extreme magnitudes are covered by extreme_relative_output_stays_finite.)
    fn relative_and_rounded_output_stays_close(p in random_path_with(|| -1e6..1e6f64)) {
        for opts in [WriteOptions::default().with_relative(true), WriteOptions::default().with_precision(Some(12))] {
            let (text, _) = svg::to_string(std::slice::from_ref(&p), &svg::user_space(), &opts).unwrap();
            let doc = svg::read(&text, &ReadOptions::strict(true)).unwrap();
            let size = p.segments().flat_map(|s| s.control_points().unwrap()).map(|q| q.abs().max_element()).fold(1.0, f64::max);
            for (a, b) in p.segments().zip(doc.paths[0].segments()) {
                for (x, y) in a.control_points().unwrap().iter().zip(b.control_points().unwrap()) {
                    prop_assert!((*x - y).abs().max_element() <= 1e-9 * size, "{opts:?}: {x} vs {y}");
                }
            }
        }
    }

    #[test]
    fn extreme_relative_output_stays_finite(p in random_path()) {
        let (text, _) = svg::to_string(std::slice::from_ref(&p), &svg::user_space(), &WriteOptions::default().with_relative(true)).unwrap();
        prop_assert!(!text.contains("inf") && !text.contains("NaN"), "{}", text);
        let doc = svg::read(&text, &ReadOptions::strict(true)).unwrap();
        prop_assert!(doc.paths[0].segments().all(|s| s.control_points().unwrap().iter().all(|q| q.is_finite())));
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let s = String::from_utf8_lossy(&bytes);
        let _ = parse_raw(&s);
        let _ = parse_transform(&s);
        let _ = svg::read(&s, &ReadOptions::default());
        let _ = svg::read(&format!("<svg><path d=\"{}\"/></svg>", s.replace(['"', '<', '&'], " ")), &ReadOptions::default());
    }

    #[test]
    fn mutated_valid_paths_never_panic(cut in 0usize..200, insert in any::<char>(), at in 0usize..200) {
        let base = "M10-20A5.5.3-4 010-.1 C 1 2 3 4 5 6 S 7 8 9 10 Q 1 1 2 2 T 3 3 H 4 V 5 Z l 1 1 z M0.6.5 a1 1 0 00.5.5";
        let mut s: String = base.chars().take(cut.min(base.len())).collect();
        let pos = at.min(s.len());
        let pos = (0..=pos).rev().find(|i| s.is_char_boundary(*i)).unwrap_or(0);
        s.insert(pos, insert);
        let (raw, _) = parse_raw(&s);
        // The stored form holds exactly the segments it gives back: rebuilt from them it is
        // the same (an error drops the numbers of the segment it cut short).
        prop_assert_eq!(raw.iter().collect::<RawPath>(), raw.clone());
        prop_assert_eq!(raw.iter().len(), raw.len());
        let subs = svg::subpaths_from(&absolutize(&raw));
        let path = Path { subpaths: subs, ..Path::default() };
        let _ = svg::to_string(&[path], &batten::io::Frame::default(), &WriteOptions::default());
    }
}

/// Each kind of segment, its flags and its numbers come back from the stored form as
/// written, and a segment cut short by an error leaves nothing behind.
#[test]
fn raw_paths_store_every_kind_of_segment() {
    let (raw, err) =
        parse_raw("M1 2 a3 4 5 01 6 7 A8 9 10 1 0 11 12 h13 V14 c1 2 3 4 5 6 z C1 2 3");
    assert_eq!(err.unwrap().kind, PathErrorKind::ExpectedNumber);
    use RawSegment::*;
    let want = [
        MoveTo {
            abs: true,
            x: 1.0,
            y: 2.0,
        },
        EllipticalArc {
            abs: false,
            rx: 3.0,
            ry: 4.0,
            x_axis_rotation: 5.0,
            large_arc: false,
            sweep: true,
            x: 6.0,
            y: 7.0,
        },
        EllipticalArc {
            abs: true,
            rx: 8.0,
            ry: 9.0,
            x_axis_rotation: 10.0,
            large_arc: true,
            sweep: false,
            x: 11.0,
            y: 12.0,
        },
        HorizontalLineTo {
            abs: false,
            x: 13.0,
        },
        VerticalLineTo { abs: true, y: 14.0 },
        CurveTo {
            abs: false,
            x1: 1.0,
            y1: 2.0,
            x2: 3.0,
            y2: 4.0,
            x: 5.0,
            y: 6.0,
        },
        ClosePath { abs: false },
    ];
    assert_eq!(raw.iter().collect::<Vec<_>>(), want);
    assert_eq!(raw, want.into_iter().collect::<RawPath>());
    let mut more = raw.clone();
    more.push(SmoothQuadratic {
        abs: true,
        x: 15.0,
        y: 16.0,
    });
    assert_eq!(
        more.iter().last(),
        Some(SmoothQuadratic {
            abs: true,
            x: 15.0,
            y: 16.0
        })
    );
    assert_eq!((more.len(), raw.iter().len()), (8, 7));
}

#[test]
fn every_corpus_svg_loads_without_panic() {
    let Some(dir) = corpus() else {
        common::corpus_missing("corpus SVG files");
        return;
    };
    let mut files = Vec::new();
    let mut stack = vec![dir.join("svg")];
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
    assert!(files.len() >= 150, "{} files", files.len());
    let mut read = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        if let Ok(doc) = svg::read(&text, &ReadOptions::default()) {
            read += 1;
            let _ = svg::to_string(&doc.paths, &doc.frame, &WriteOptions::default());
        }
    }
    // The corpus holds a few documents that are not well-formed XML on purpose.
    assert!(
        read * 10 >= files.len() * 9,
        "{read} of {} files read",
        files.len()
    );
}

#[test]
fn strict_errors_point_into_the_attribute() {
    let doc = "<svg xmlns='http://www.w3.org/2000/svg'>\n  <path d='M 0 0\n    L 1 nope'/>\n</svg>";
    match svg::read(doc, &ReadOptions::strict(true)) {
        Err(Error::Syntax { line, column, .. }) => assert_eq!((line, column), (3, 9)),
        other => panic!("{other:?}"),
    }
}

fn sample(name: &str) -> batten::io::Document {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("formats/svg")
        .join(name);
    svg::read(
        &std::fs::read_to_string(p).unwrap(),
        &ReadOptions::strict(true),
    )
    .unwrap()
}

#[test]
fn our_samples_read_as_documented() {
    use batten::continuity::{Continuity, EnforceOptions, Tolerances, analyze};
    let tol = Tolerances::for_size(200.0);
    let smooth = sample("smooth.svg");
    let joints = analyze(&smooth.paths[0].subpaths[0], &tol);
    assert_eq!(joints.len(), 2);
    assert!(
        joints.iter().all(|j| j.continuity >= Continuity::C1),
        "{joints:?}"
    );
    let corners = sample("corners.svg");
    let sub = &corners.paths[0].subpaths[0];
    assert!(sub.closed);
    let joints = analyze(sub, &tol);
    let corner_count = joints
        .iter()
        .filter(|j| j.angle_deg > EnforceOptions::default().corner_angle_deg)
        .count();
    assert_eq!(corner_count, 3, "{joints:?}");
    assert!(
        joints.iter().any(|j| j.continuity >= Continuity::C1),
        "the Q/T joint"
    );
    let arcs = sample("arcs.svg");
    assert!(
        arcs.paths[0]
            .segments()
            .all(|s| matches!(s, Segment::Arc(_)))
    );
    assert_eq!(arcs.paths.len(), 3);
    let t = sample("transforms.svg");
    let petals: Vec<&Path> = t
        .paths
        .iter()
        .filter(|p| p.name.as_deref() == Some("petal"))
        .collect();
    assert_eq!(petals.len(), 4);
    // Petal 1 is rotated 90 degrees about (100, 100): its tip (40, 0) lands at (100, 140).
    let tip = petals[1].subpaths[0].segments[0].end();
    assert!((tip - v(100.0, 140.0)).length() < 1e-12, "{tip}");
    // Each sample writes and reads back.
    for doc in [&smooth, &corners, &arcs, &t] {
        let (text, _) = svg::to_string(&doc.paths, &doc.frame, &WriteOptions::default()).unwrap();
        let back = svg::read(&text, &ReadOptions::strict(true)).unwrap();
        assert_eq!(back.paths.len(), doc.paths.len());
        // The same point sets (a full circle comes back as two half arcs).
        for (a, b) in doc.paths.iter().zip(&back.paths) {
            for x in a.segments() {
                for k in 0..=8 {
                    let q = x.eval(k as f64 / 8.0);
                    let d = b
                        .segments()
                        .map(|y| batten::measure::nearest(y, q).1)
                        .fold(f64::INFINITY, f64::min);
                    assert!(d < 1e-9, "{x:?}: {d}");
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The scanner's fast decimal path gives the same f64 as the standard library's
    /// correctly rounded parser.
    #[test]
    fn numbers_are_correctly_rounded(
        x in any::<f64>().prop_filter("finite", |x| x.is_finite()),
        int in "[0-9]{0,20}",
        frac in "[0-9]{0,20}",
        exp in -30i32..30,
        form in 0u8..4,
    ) {
        let text = match form {
            0 => format!("{x}"),
            1 => format!("{x:e}"),
            2 => format!("{int}.{frac}1"),
            _ => format!("{int}1.{frac}e{exp}"),
        };
        let want: f64 = text.parse().unwrap();
        let (got, used) = parse_number(&text).unwrap();
        prop_assert_eq!(used, text.len(), "{}", text);
        prop_assert_eq!(got.to_bits(), want.to_bits(), "{}", text);
    }
}

/// A bad path among good ones: lenient reading (the default) keeps the good paths whole and
/// what precedes the error in the bad one, with one warning on its line; strict stops there.
#[test]
fn a_bad_path_among_good_ones_is_kept_up_to_its_error() {
    let text = "<svg xmlns='http://www.w3.org/2000/svg'>\n\
                <path d='M 0 0 L 10 0'/>\n\
                <path d='M 0 5 L 10 5 L 3 # 4'/>\n\
                <path d='M 0 9 C 1 1 2 2 3 3'/>\n</svg>";
    let strict = ReadOptions::default().with_strict(true);
    assert!(matches!(
        svg::read(text, &strict),
        Err(Error::Syntax { line: 3, .. })
    ));
    let d = svg::read(text, &ReadOptions::default()).unwrap();
    assert_eq!(d.paths.len(), 3);
    assert_eq!(d.warnings.len(), 1, "{:?}", d.warnings);
    assert_eq!(d.warnings[0].line, Some(3));
    // The bad path keeps its first line, exactly as written.
    let kept = &d.paths[1].subpaths[0].segments;
    assert_eq!(kept.len(), 1);
    assert_eq!(
        kept[0],
        Segment::Line([DVec3::new(0.0, 5.0, 0.0), DVec3::new(10.0, 5.0, 0.0)])
    );
    assert_eq!(d.paths[2].subpaths[0].segments.len(), 1);
}
