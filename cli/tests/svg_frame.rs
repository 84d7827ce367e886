//! The document frame and what counts as drawn, through the library and the command:
//! units and y up from SVG to OBJ and glTF and back, `--units`, DTD entities, the CSS and
//! visibility rules, the `<switch>` language, and paint kept through clean-up.

use batten::io::{self, Document, Format, Unit, svg};
use batten::{DVec3, Path, Segment, Subpath};
use proptest::prelude::*;
use std::path::{Path as FsPath, PathBuf};
use std::process::Command;

fn sample() -> PathBuf {
    FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("formats/svg/drawing-mm.svg")
}

/// A fresh scratch directory for one test, under Cargo's per-target temporary directory
/// (`target/tmp`), emptied first: the system's temporary directory kept one per test run.
fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("svg-frame-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn convert(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_batten"))
        .arg("convert")
        .args(args)
        .arg("--force")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn read(p: &FsPath) -> Document {
    io::read_file(p, None).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The on-curve points (segment ends) of every path.
fn ends(d: &Document) -> Vec<DVec3> {
    d.paths
        .iter()
        .flat_map(|p| p.segments())
        .flat_map(|s| [s.start(), s.end()])
        .collect()
}

fn bounds(points: &[DVec3]) -> (DVec3, DVec3) {
    points.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

/// The largest distance from a sample of `a`'s curves to `b`'s curves (nearest point).
fn one_way(a: &Document, b: &Document) -> f64 {
    let mut worst = 0.0f64;
    for s in a.paths.iter().flat_map(|p| p.segments()) {
        for k in 0..=16 {
            let q = s.eval(k as f64 / 16.0);
            let d = b
                .paths
                .iter()
                .flat_map(|p| p.segments())
                .map(|t| batten::measure::nearest(t, q).1)
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
        }
    }
    worst
}

#[test]
fn a_millimetre_drawing_goes_to_obj_in_millimetres_y_up_and_back() {
    let d = scratch("mm");
    let obj = d.join("out.obj");
    convert(&[sample().to_str().unwrap(), "-o", obj.to_str().unwrap()]);
    let out = read(&obj);
    assert_eq!(out.frame.unit, Unit::Mm);
    assert_eq!(out.frame.page, Some(batten::DVec2::new(100.0, 50.0)));
    // Two drawn paths (the outline and the hole); the guide and the hidden layer are not.
    assert_eq!(out.paths.len(), 2);
    let (lo, hi) = bounds(&ends(&out));
    assert!(
        lo.x >= 0.0 && lo.y >= 0.0 && hi.x <= 100.0 && hi.y <= 50.0,
        "{lo} {hi}"
    );
    // The outline starts at the file's (20, 10): 10 mm right, 5 mm below the top.
    let start = out.paths[0].subpaths[0].segments[0].start();
    assert_eq!(start, DVec3::new(10.0, 45.0, 0.0));
    assert_eq!((lo.x, lo.y, hi.x, hi.y), (10.0, 5.0, 90.0, 45.0));

    // --units px: 96 px per inch, still y up.
    let px = d.join("px.obj");
    convert(&[
        sample().to_str().unwrap(),
        "-o",
        px.to_str().unwrap(),
        "--units",
        "px",
    ]);
    let p = read(&px);
    assert_eq!(p.frame.unit, Unit::Px);
    let page = p.frame.page.unwrap();
    // 96 / 25.4 = 480 / 127 px per mm.
    let k = 480.0 / 127.0;
    assert_eq!(page, batten::DVec2::new(100.0 * k, 50.0 * k));
    assert!((page.x - 377.952_755_905_511_8).abs() < 1e-12, "{page}");
    assert_eq!(
        p.paths[0].subpaths[0].segments[0].start(),
        DVec3::new(10.0 * k, 45.0 * k, 0.0)
    );

    // Back to SVG: the same drawing, within an ulp of the page size.
    let svg_back = d.join("back.svg");
    convert(&[obj.to_str().unwrap(), "-o", svg_back.to_str().unwrap()]);
    let text = std::fs::read_to_string(&svg_back).unwrap();
    assert!(
        text.contains("width=\"100mm\" height=\"50mm\" viewBox=\"0 0 100 50\""),
        "{text}"
    );
    let mut back = read(&svg_back);
    back.to_model();
    let mut original = read(&sample());
    original.to_model();
    let ulp = 100f64.next_up() - 100.0;
    // OBJ holds the circle as rational pieces, so the segments differ in number; the
    // subpaths start at the same points and the curves lie on each other.
    let starts = |d: &Document| -> Vec<DVec3> {
        d.paths
            .iter()
            .flat_map(|p| &p.subpaths)
            .map(|s| s.segments[0].start())
            .collect()
    };
    let (a, b) = (starts(&original), starts(&back));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!((*x - *y).abs().max_element() <= ulp, "{x} vs {y}");
    }
    // The distances come from nearest-point searches (a square root and a Newton step of
    // their own) on arcs that went through OBJ's rational form: 2 ulps (measured 1.03).
    let (ab, ba) = (one_way(&original, &back), one_way(&back, &original));
    assert!(
        ab <= 2.0 * ulp && ba <= 2.0 * ulp,
        "{ab:e} {ba:e} (ulp {ulp:e})"
    );
}

#[test]
fn gltf_is_in_metres() {
    let d = scratch("m");
    let glb = d.join("out.glb");
    convert(&[sample().to_str().unwrap(), "-o", glb.to_str().unwrap()]);
    let g = read(&glb);
    assert_eq!(g.frame.unit, Unit::M);
    let s = g.paths[0].subpaths[0].segments[0].start();
    // f32 in the file.
    assert!((s - DVec3::new(0.010, 0.045, 0.0)).length() < 1e-8, "{s}");
}

#[test]
fn inspect_prints_the_unit_and_page() {
    let o = Command::new(env!("CARGO_BIN_EXE_batten"))
        .args(["inspect", sample().to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["unit"], "mm");
    assert_eq!(v["page"], serde_json::json!([100.0, 50.0]));
    assert_eq!(
        v["paths"][0]["bounds"][0],
        serde_json::json!([10.0, 5.0, 0.0])
    );
}

#[test]
fn paint_and_layers_survive_clean_up_to_svg() {
    let d = scratch("paint");
    let out = d.join("fixed.svg");
    convert(&[
        sample().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--enforce",
        "g1",
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("width=\"100mm\" height=\"50mm\" viewBox=\"0 0 200 100\""));
    assert!(text.contains("stroke=\"#0000ff\""), "{text}");
    assert!(text.contains("stroke=\"red\""), "{text}");
    assert!(text.contains("inkscape:label=\"Cut\""), "{text}");
    let back = read(&out);
    let meta = |p: &Path, k: &str| {
        p.metadata
            .iter()
            .find(|(m, _)| m == k)
            .map(|(_, v)| v.clone())
    };
    assert_eq!(meta(&back.paths[0], "layer").as_deref(), Some("Cut"));
    assert_eq!(meta(&back.paths[0], "svg:fill").as_deref(), Some("none"));
    assert_eq!(meta(&back.paths[1], "svg:stroke").as_deref(), Some("red"));
}

#[test]
fn hidden_elements_are_kept_on_request_and_written_hidden() {
    let text = std::fs::read_to_string(sample()).unwrap();
    let opts = svg::ReadOptions::default().with_keep_hidden(true);
    let doc = svg::read(&text, &opts).unwrap();
    let hidden: Vec<(Option<&str>, &str)> = doc
        .paths
        .iter()
        .filter_map(|p| {
            p.metadata
                .iter()
                .find(|(k, _)| k == "svg:hidden")
                .map(|(_, v)| (p.name.as_deref(), v.as_str()))
        })
        .collect();
    assert_eq!(
        hidden,
        [
            (Some("note"), "display: none"),
            (Some("centre-line"), "display: none")
        ]
    );
    let (out, _) = svg::to_string(&doc.paths, &doc.frame, &svg::WriteOptions::default()).unwrap();
    assert_eq!(out.matches("display=\"none\"").count(), 2, "{out}");
    // Read back without keep_hidden: the two stay hidden.
    assert_eq!(
        svg::read(&out, &svg::ReadOptions::default())
            .unwrap()
            .paths
            .len(),
        2
    );
}

const NS: &str = "xmlns=\"http://www.w3.org/2000/svg\"";

fn names(text: &str, opts: &svg::ReadOptions) -> Vec<String> {
    svg::read(text, opts)
        .unwrap_or_else(|e| panic!("{e}: {text}"))
        .paths
        .iter()
        .map(|p| p.name.clone().unwrap_or_default())
        .collect()
}

#[test]
fn css_cascade_and_visibility() {
    let text = format!(
        r#"<svg {NS} viewBox="0 0 10 10">
  <style>
    rect {{ visibility: hidden }}
    .show {{ visibility: visible }}
    #b {{ display: none }}
    g > .c {{ display: inline }}
    [data-x="1"] {{ fill: none !important }}
    *.d {{ stroke: blue }}
  </style>
  <rect id="a" width="1" height="1"/>
  <rect id="b" class="show" width="1" height="1"/>
  <rect id="c" class="show" width="1" height="1" style="display: none"/>
  <g visibility="hidden"><rect id="e" class="show" width="1" height="1"/><path id="f" d="M0 0H1"/></g>
  <path id="g" data-x="1" d="M0 0H1" style="fill: red"/>
  <path id="h" data-x="1" class="d" d="M0 0H1" style="fill: red"/>
</svg>"#
    );
    // a: hidden by the type rule; b: display none by id (beats the class); c: display none
    // by its style attribute; e: visible again inside a hidden group, f: hidden with it;
    // g: fill none !important beats the style attribute and it has no stroke; h: has one.
    assert_eq!(names(&text, &svg::ReadOptions::default()), ["e", "h"]);
}

#[test]
fn switch_tests_the_language() {
    let text = format!(
        r#"<svg {NS}><switch>
  <path id="ru" systemLanguage="ru" d="M0 0H1"/>
  <path id="en" systemLanguage="en-GB, fr" d="M0 0H1"/>
  <path id="other" d="M0 0H1"/>
</switch></svg>"#
    );
    assert_eq!(names(&text, &svg::ReadOptions::default()), ["en"]);
    let ru = svg::ReadOptions::default().with_languages(vec!["ru".into()]);
    assert_eq!(names(&text, &ru), ["ru"]);
    let de = svg::ReadOptions::default().with_languages(vec!["de".into()]);
    assert_eq!(names(&text, &de), ["other"]);
}

#[test]
fn dtd_entities_read_and_entity_bombs_fail_fast() {
    // As Adobe Illustrator writes: entities for the namespace and the styles.
    let illustrator = r#"<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd" [
	<!ENTITY ns_svg "http://www.w3.org/2000/svg">
	<!ENTITY st0 "fill:none;stroke:#000000;">
	<!ENTITY hidden "display:none">
]>
<svg version="1.1" xmlns="&ns_svg;" width="72pt" height="36pt" viewBox="0 0 72 36">
<path id="drawn" style="&st0;" d="M0 0 L72 36"/>
<path id="guide" style="&hidden;" d="M0 36 L72 0"/>
</svg>"#;
    let doc = svg::read(illustrator, &svg::ReadOptions::default()).unwrap();
    assert_eq!(doc.paths.len(), 1);
    assert_eq!(doc.frame.unit, Unit::Pt);
    assert_eq!(doc.paths[0].name.as_deref(), Some("drawn"));

    let mut bomb = String::from("<?xml version=\"1.0\"?>\n<!DOCTYPE svg [\n<!ENTITY a \"lol\">\n");
    for i in 1..10 {
        let prev = if i == 1 {
            "a".to_string()
        } else {
            format!("a{}", i - 1)
        };
        bomb.push_str(&format!(
            "<!ENTITY a{i} \"{}\">\n",
            format!("&{prev};").repeat(10)
        ));
    }
    bomb.push_str(&format!("]>\n<svg {NS}><desc>&a9;</desc></svg>"));
    let started = std::time::Instant::now();
    let e = svg::read(&bomb, &svg::ReadOptions::default()).unwrap_err();
    assert!(started.elapsed().as_secs() < 5);
    match e {
        io::Error::Syntax { line, message, .. } => {
            // Somewhere in the DTD (lines 3 to 13), where the expansion runs away.
            assert!((3..=13).contains(&line), "{line}: {message}");
            assert!(message.contains("XML"), "{message}");
        }
        e => panic!("{e}"),
    }
    // External entities are never fetched: a reference to one is an error.
    let external = format!(
        "<?xml version=\"1.0\"?>\n<!DOCTYPE svg [\n<!ENTITY ext SYSTEM \"file:///etc/passwd\">\n]>\n<svg {NS}><desc>&ext;</desc></svg>"
    );
    assert!(svg::read(&external, &svg::ReadOptions::default()).is_err());
}

#[test]
fn nested_viewports_and_symbols() {
    let text = format!(
        r##"<svg {NS} width="200" height="100">
  <svg x="100" y="0" width="100" height="100" viewBox="0 0 10 10">
    <path id="inner" d="M0 0 L10 10"/>
  </svg>
  <symbol id="s" viewBox="0 0 1 1"><path id="unit" d="M0 0 L1 1"/></symbol>
  <use href="#s" x="10" y="10" width="20" height="20"/>
</svg>"##
    );
    let doc = svg::read(&text, &svg::ReadOptions::default()).unwrap();
    let seg = |i: usize| doc.paths[i].subpaths[0].segments[0].clone();
    assert_eq!(
        seg(0),
        Segment::Line([DVec3::new(100.0, 0.0, 0.0), DVec3::new(200.0, 100.0, 0.0)])
    );
    assert_eq!(
        seg(1),
        Segment::Line([DVec3::new(10.0, 10.0, 0.0), DVec3::new(30.0, 30.0, 0.0)])
    );
}

fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e6..1e6f64,
        any::<f64>().prop_filter("finite", |x| x.is_finite())
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// SVG to SVG through the frame of a millimetre drawing: the paths come back bit for
    /// bit and so does the frame.
    #[test]
    fn svg_to_svg_through_a_frame_is_bit_exact(pts in prop::collection::vec((coord(), coord()), 2..12), closed in any::<bool>()) {
        let src = format!(r#"<svg {NS} width="100mm" height="50mm" viewBox="-3 7 200 100" preserveAspectRatio="xMaxYMin slice"/>"#);
        let mut doc = svg::read(&src, &svg::ReadOptions::default()).unwrap();
        let p: Vec<DVec3> = pts.iter().map(|(x, y)| DVec3::new(*x, *y, 0.0)).collect();
        let mut segs: Vec<Segment> = p.windows(2).map(|w| Segment::Line([w[0], w[1]])).collect();
        if closed && p[p.len() - 1] != p[0] {
            segs.push(Segment::Line([p[p.len() - 1], p[0]]));
        }
        doc.paths.push(Path::new(vec![Subpath::new(segs, closed)]));
        let (bytes, _) = io::write_bytes(&doc, Format::Svg, &io::WriteOptions::default()).unwrap();
        let back = io::read_bytes(&bytes, Format::Svg, &io::ReadOptions::default().with_strict(true)).unwrap();
        prop_assert_eq!(&back.frame, &doc.frame);
        prop_assert_eq!(&back.paths[0].subpaths, &doc.paths[0].subpaths);
    }
}
