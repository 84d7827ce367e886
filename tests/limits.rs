//! Every resource limit, fed just over its bound (and, where cheap, exactly at it): an
//! error that names the limit, never a crash.

use batten::io::{self, Error, gltf, obj, svg};
use batten::{DVec3, Path, Segment, Subpath};

/// The error of a strict read.
fn svg_err(text: &str) -> String {
    match svg::read(text, &svg::ReadOptions::strict(true)) {
        Err(e) => e.to_string(),
        Ok(d) => panic!("expected an error, read {} paths", d.paths.len()),
    }
}

/// A lenient read keeps the rest of the drawing and warns, naming the line.
fn svg_warns(text: &str, paths: usize, what: &str) {
    let d = svg::read(text, &svg::ReadOptions::default()).unwrap();
    assert_eq!(d.paths.len(), paths, "{what}");
    assert!(
        d.warnings
            .iter()
            .any(|w| w.message.contains(what) && w.line.is_some()),
        "{what}: {:?}",
        d.warnings
    );
}

const SVG: &str =
    r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">"#;

#[test]
fn svg_nesting_depth() {
    // MAX_DEPTH nested groups around a path read; one more is refused.
    let nest = |n: usize| {
        format!(
            "{SVG}{}<path d=\"M0 0 L1 1\"/>{}</svg>",
            "<g>".repeat(n),
            "</g>".repeat(n)
        )
    };
    // The root <svg> is depth 0: groups at 1..=n, the path at n + 1.
    let ok = svg::read(&nest(svg::MAX_DEPTH - 1), &svg::ReadOptions::default()).unwrap();
    assert_eq!(ok.paths.len(), 1);
    let e = svg_err(&nest(svg::MAX_DEPTH));
    assert!(e.contains("nested deeper than 64"), "{e}");
    // Lenient: the too deep part is skipped, a path beside it is kept.
    let beside = nest(svg::MAX_DEPTH).replace("</svg>", "<path d=\"M5 5 L6 6\"/></svg>");
    svg_warns(&beside, 1, "nested deeper than 64");
}

#[test]
fn svg_use_chains_and_cycles() {
    // A chain of <use> references, each to the previous group.
    let chain = |n: usize| {
        let mut s = format!("{SVG}<defs><g id=\"g0\"><path d=\"M0 0 L1 1\"/></g>");
        for i in 1..=n {
            s.push_str(&format!("<g id=\"g{i}\"><use href=\"#g{}\"/></g>", i - 1));
        }
        s.push_str(&format!("</defs><use href=\"#g{n}\"/></svg>"));
        s
    };
    assert_eq!(
        svg::read(&chain(20), &svg::ReadOptions::default())
            .unwrap()
            .paths
            .len(),
        1
    );
    let e = svg_err(&chain(40));
    assert!(e.contains("nested deeper than 64"), "{e}");
    // A cycle is reported when it closes.
    let e = svg_err(&format!(
        "{SVG}<g id=\"a\"><use href=\"#b\"/></g><g id=\"b\"><use href=\"#a\"/></g></svg>"
    ));
    assert!(e.contains("cycle"), "{e}");
    let e = svg_err(&format!("{SVG}<use id=\"u\" xlink:href=\"#u\"/></svg>"));
    assert!(e.contains("cycle"), "{e}");
    // Lenient: one cyclic, one dangling <use>; the drawing around them is kept.
    let p = "<path d=\"M0 0 L1 1\"/>";
    svg_warns(
        &format!("{SVG}{p}<g id=\"a\"><use href=\"#a\"/>{p}</g></svg>"),
        2,
        "cycle",
    );
    svg_warns(
        &format!("{SVG}{p}<use href=\"#nowhere\"/></svg>"),
        1,
        "unknown id",
    );
    svg_warns(&chain(40), 0, "nested deeper than 64");
}

/// `levels` groups, each using the previous one twice: 2^levels copies of group 0.
fn doubling(levels: usize, base: &str) -> String {
    let mut s = format!("{SVG}<defs><g id=\"g0\">{base}</g>");
    for i in 1..=levels {
        s.push_str(&format!(
            "<g id=\"g{i}\"><use href=\"#g{p}\"/><use href=\"#g{p}\"/></g>",
            p = i - 1
        ));
    }
    s.push_str(&format!("</defs><use href=\"#g{levels}\"/></svg>"));
    s
}

#[test]
#[ignore = "slow: 2^22 element visits (5 s in a debug build); CI runs it"]
fn svg_use_blow_up_of_empty_groups_is_bounded_by_visits() {
    // Each level doubles the visits (a <use> and its group per copy): 2^21 levels' worth of
    // copies stays under MAX_VISITS = 2^22 ...
    assert!(svg::read(&doubling(19, ""), &svg::ReadOptions::default()).is_ok());
    // ... and 2^22 copies do not.
    let e = svg_err(&doubling(22, ""));
    assert!(
        e.contains(&format!("more than {} elements visited", svg::MAX_VISITS)),
        "{e}"
    );
}

#[test]
#[ignore = "slow: a <use> blow-up to 16 million points (9 s in a debug build); CI runs it"]
fn svg_use_blow_up_is_bounded_by_control_points() {
    // A 1000-line path (2000 control points) copied 2^13 times is 16 384 000 points, under
    // MAX_CONTROL_POINTS = 16 777 216; 2^14 copies are over.
    let mut d = String::from("M0 0");
    for i in 0..1000 {
        d.push_str(&format!(" L{} {}", i + 1, i % 7));
    }
    let base = format!("<path d=\"{d}\"/>");
    let ok = svg::read(&doubling(13, &base), &svg::ReadOptions::default()).unwrap();
    assert_eq!(ok.paths.len(), 1 << 13);
    let e = svg_err(&doubling(14, &base));
    assert!(
        e.contains(&format!(
            "more than {} control points",
            io::MAX_CONTROL_POINTS
        )),
        "{e}"
    );
}

#[test]
fn obj_degree_index_and_curve_size() {
    let deg = |n: usize| {
        let mut s = String::new();
        for i in 0..=n {
            s.push_str(&format!("v {i} 0 0\n"));
        }
        s.push_str(&format!("cstype bezier\ndeg {n}\ncurv 0 1"));
        for i in 1..=n + 1 {
            s.push_str(&format!(" {i}"));
        }
        s.push_str("\nparm u 0 1\nend\n");
        s
    };
    assert!(strict_obj(&deg(obj::MAX_DEGREE)).is_ok());
    let e = strict_obj(&deg(obj::MAX_DEGREE + 1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("degree 21: must be 1 to 20"), "{e}");
    // Indices: one past the vertices, and one past u64.
    let e = strict_obj("v 0 0 0\nv 1 0 0\nl 1 3\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("index 3 is out of range: 2 defined"), "{e}");
    let e = strict_obj("v 0 0 0\nl 1 -2\n").unwrap_err().to_string();
    assert!(e.contains("out of range"), "{e}");
    let e = strict_obj("v 0 0 0\nl 1 18446744073709551616\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("2:5: '18446744073709551616' is not a vertex index"),
        "{e}"
    );
    // Curve size: a degree-20 B-spline bounds its Bezier form at 21 points per control
    // point; one control point more than MAX_CONTROL_POINTS / 21 is over it, refused
    // before anything is built.
    let n = io::MAX_CONTROL_POINTS / 21 + 1;
    let mut s = String::from("v 0 0 0\nv 1 1 0\ncstype bspline\ndeg 20\ncurv 0 1");
    for i in 0..n {
        s.push_str(if i % 2 == 0 { " 1" } else { " 2" });
    }
    s.push('\n');
    s.push_str("end\n");
    let e = strict_obj(&s).unwrap_err().to_string();
    assert!(
        e.contains(&format!(
            "more than {} control points",
            io::MAX_CONTROL_POINTS
        )),
        "{e}"
    );
}

fn gltf_with(accessor: serde_json::Value, bin_len: usize) -> Vec<u8> {
    use base64::Engine;
    let bin = vec![0u8; bin_len];
    serde_json::to_vec(&serde_json::json!({
        "asset": {"version": "2.0"},
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 3}]}],
        "accessors": [accessor],
        "bufferViews": [{"buffer": 0, "byteLength": bin_len}],
        "buffers": [{"byteLength": bin_len, "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bin))}]
    }))
    .unwrap()
}

#[test]
#[ignore = "slow: 2^24 zero-filled components (7 s in a debug build); CI runs it"]
fn gltf_accessor_against_its_buffer_and_zero_filled_size() {
    let strict = gltf::ReadOptions::default().with_strict(true);
    let read = |b: &[u8]| gltf::read(b, &strict);
    // 10 VEC3 floats need 120 bytes: exactly fits, one more element does not.
    let acc = |count: u64| serde_json::json!({"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3"});
    assert!(read(&gltf_with(acc(10), 120)).is_ok());
    let e = read(&gltf_with(acc(11), 120)).unwrap_err().to_string();
    assert!(
        e.contains("do not fit in bufferViews[0] (120 bytes)"),
        "{e}"
    );
    // count x stride overflowing u64.
    let e = read(&gltf_with(acc(u64::MAX), 120))
        .unwrap_err()
        .to_string();
    assert!(e.contains("do not fit"), "{e}");
    // Zero-filled (no buffer view): MAX_ZERO_FILLED components at most.
    let zero =
        |count: u64| serde_json::json!({"componentType": 5126, "count": count, "type": "VEC3"});
    let at = gltf::MAX_ZERO_FILLED / 3;
    assert!(read(&gltf_with(zero(at), 4)).is_ok());
    let e = read(&gltf_with(zero(at + 1), 4)).unwrap_err().to_string();
    assert!(e.contains("zero-filled"), "{e}");
}

#[test]
fn file_size_for_in_memory_reads() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("limits-size");
    std::fs::create_dir_all(&dir).unwrap();
    // A sparse file one byte over the limit: nothing is read into memory.
    for name in ["big.obj", "big.glb"] {
        let p = dir.join(name);
        let f = std::fs::File::create(&p).unwrap();
        f.set_len(io::MAX_INPUT_BYTES + 1).unwrap();
        drop(f);
        let e = io::read_file(&p, None).unwrap_err().to_string();
        assert!(
            e.contains(&format!("at most {} are read", io::MAX_INPUT_BYTES)),
            "{e}"
        );
        if name.ends_with("glb") {
            let e = gltf::read_file(&p).unwrap_err().to_string();
            assert!(e.contains("not read into memory"), "{e}");
        }
        std::fs::remove_file(&p).unwrap();
    }
    // The command says the same: cli/tests/cli.rs.
}

fn zigzag(n_edges: usize, f: impl Fn(usize) -> DVec3) -> Subpath {
    let pts: Vec<DVec3> = (0..=n_edges).map(f).collect();
    let mut segs: Vec<Segment> = pts
        .windows(2)
        .map(|w| Segment::Line([w[0], w[1]]))
        .collect();
    segs.push(Segment::Line([pts[n_edges], pts[0]]));
    Subpath::new(segs, true)
}

#[test]
#[ignore = "slow: 65,536 fill crossings (3 s in a debug build); CI runs it"]
fn fill_crossings_and_edges() {
    // Comb A: 256 near-vertical edges over x in [0, 128], y between 0 and 10, closed along
    // y = 0. Comb B: `m` near-horizontal edges over x in [-1, 129], y rising from 2 to 8,
    // closed along x = -1. Every A edge crosses every B edge, and no closing edge crosses.
    let a = zigzag(256, |i| {
        DVec3::new(i as f64 * 0.5, if i % 2 == 0 { 0.0 } else { 10.0 }, 0.0)
    });
    let b = |m: usize| {
        zigzag(m, move |j| {
            DVec3::new(
                if j % 2 == 0 { -1.0 } else { 129.0 },
                2.0 + 6.0 * j as f64 / m as f64,
                0.0,
            )
        })
    };
    let at_limit = Path::new(vec![a.clone(), b(256)]);
    assert_eq!(256 * 256, batten::fill::MAX_CROSSINGS);
    assert!(batten::fill::fill_path(&at_limit, 1e-9).is_ok());
    let over = Path::new(vec![a, b(258)]);
    let e = batten::fill::fill_path(&over, 1e-9)
        .unwrap_err()
        .to_string();
    assert!(e.contains("65536 crossings"), "{e}");
    // Edges: MAX_EDGES + 1 after flattening.
    let n = batten::fill::MAX_EDGES;
    let ring = zigzag(n, |i| {
        let t = std::f64::consts::TAU * i as f64 / (n + 1) as f64;
        DVec3::new(t.cos(), t.sin(), 0.0)
    });
    assert_eq!(ring.segments.len(), n + 1);
    let e = batten::fill::fill_path(&Path::new(vec![ring]), 1e-9)
        .unwrap_err()
        .to_string();
    assert!(e.contains(&format!("{} outline edges", n + 1)), "{e}");
}

#[test]
fn io_error_kinds_for_limits() {
    // Limit errors are ordinary errors: Syntax with a place where the format has lines.
    let e = svg::read(&doubling(22, ""), &svg::ReadOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Syntax { .. }));
}

fn strict_obj(text: &str) -> Result<batten::io::Document, batten::io::Error> {
    obj::read_with(text, &obj::ReadOptions::strict(true))
}
