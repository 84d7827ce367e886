//! Replays every input saved under `fuzz/regressions/<target>/` through the body of that
//! fuzz target (`fuzz/targets.rs`): crashes the fuzzers found stay fixed. `.ci/run` runs
//! these as ordinary tests; it does not fuzz (see fuzz/README.md).

#[path = "../fuzz/targets.rs"]
mod targets;

use std::path::Path;

fn replay(target: &str, body: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/regressions")
        .join(target);
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let p = e.unwrap().path();
        if p.file_name().is_some_and(|f| f == ".gitkeep") {
            continue;
        }
        let data = std::fs::read(&p).unwrap();
        eprintln!("{target}: {}", p.display());
        body(&data);
        n += 1;
    }
    eprintln!("{target}: {n} inputs replayed");
    assert!(
        n > 0,
        "{}: no input to replay (keep at least one seed)",
        dir.display()
    );
}

#[test]
fn svg_path_data() {
    replay("svg_path_data", targets::svg_path_data);
}

#[test]
fn svg_document() {
    replay("svg_document", targets::svg_document);
}

#[test]
fn dxf() {
    replay("dxf", targets::dxf);
}

#[test]
fn svg_css_dtd() {
    replay("svg_css_dtd", targets::svg_css_dtd);
}

#[test]
fn obj() {
    replay("obj", targets::obj);
}

#[test]
fn gltf_json() {
    replay("gltf_json", targets::gltf_json);
}

#[test]
fn glb() {
    replay("glb", targets::glb);
}

#[test]
fn roundtrip() {
    replay("roundtrip", targets::roundtrip);
}

#[test]
fn fit_enforce() {
    replay("fit_enforce", targets::fit_enforce);
}

#[test]
fn bspline() {
    replay("bspline", targets::bspline);
}

#[test]
fn flatten() {
    replay("flatten", targets::flatten);
}
