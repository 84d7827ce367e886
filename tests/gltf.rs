//! glTF reader and writer: the external corpus, hand-built CUBICSPLINE samplers checked
//! against the specification's Hermite formula, round trips, malformed files, and the files
//! that `.ci/run` hands to the Khronos validator.

mod common;

use batten::fill::fill_path;
use batten::io::Error;
use batten::io::gltf::{self, Layout, ReadOptions, WriteOptions};
use batten::{Arc, Bezier, CurveKind, CurveSource, DVec3, Path, Segment, Subpath};
use common::Rng;
use proptest::prelude::*;
use serde_json::{Value, json};
use std::path::PathBuf;

fn corpus() -> Option<PathBuf> {
    let dir = PathBuf::from(std::env::var_os("BATTEN_CORPUS")?);
    dir.is_dir().then_some(dir)
}

/// Where the validator's input goes; `.ci/run` validates every file in it.
fn validator_dir(kind: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(kind);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn vertices(s: &Subpath) -> Vec<DVec3> {
    let mut v = vec![s.segments[0].start()];
    v.extend(s.segments.iter().map(Segment::end));
    v
}

/// POSITION of the first primitive, decoded here from the JSON and the .bin with
/// serde_json and plain byte slicing (independently of the reader under test).
fn positions_by_hand(gltf: &std::path::Path) -> Vec<DVec3> {
    let j: Value = serde_json::from_slice(&std::fs::read(gltf).unwrap()).unwrap();
    let acc = &j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap() as usize];
    let view = &j["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    let buf = &j["buffers"][view["buffer"].as_u64().unwrap() as usize];
    let bin = std::fs::read(gltf.with_file_name(buf["uri"].as_str().unwrap())).unwrap();
    let start = view["byteOffset"].as_u64().unwrap_or(0) + acc["byteOffset"].as_u64().unwrap_or(0);
    let stride = view["byteStride"].as_u64().unwrap_or(12);
    (0..acc["count"].as_u64().unwrap())
        .map(|k| {
            let at = (start + k * stride) as usize;
            let f = |i: usize| {
                f32::from_le_bytes(bin[at + 4 * i..at + 4 * i + 4].try_into().unwrap()) as f64
            };
            DVec3::new(f(0), f(1), f(2))
        })
        .collect()
}

#[test]
fn asset_generator_line_modes_give_the_described_polylines() {
    let Some(dir) = corpus() else {
        common::corpus_missing("glTF corpus tests");
        return;
    };
    let dir = dir.join("gltf/Mesh_PrimitiveMode");
    // (model, closed subpaths expected, vertex index sequence) from the generator's README:
    // 01 Lines, 02 Line Loop, 03 Line Strip without indices; 08 Lines [0,3,3,2,2,1,1,0],
    // 09 Line Loop [0,3,2,1], 10 Line Strip [0,3,2,1,0] with unsigned int indices.
    let cases: [(u32, bool, Option<&[usize]>); 6] = [
        (1, true, None),
        (2, true, None),
        (3, false, None),
        (8, true, Some(&[0, 3, 2, 1, 0])),
        (9, true, Some(&[0, 3, 2, 1, 0])),
        (10, false, Some(&[0, 3, 2, 1, 0])),
    ];
    for (model, closed, seq) in cases {
        let file = dir.join(format!("Mesh_PrimitiveMode_{model:02}.gltf"));
        let v = positions_by_hand(&file);
        let doc = gltf::read_file(&file).unwrap();
        assert_eq!(doc.paths.len(), 1, "model {model}");
        let subs = &doc.paths[0].subpaths;
        assert_eq!(subs.len(), 1, "model {model}: one polyline");
        assert_eq!(subs[0].closed, closed, "model {model}");
        let got = vertices(&subs[0]);
        let want: Vec<DVec3> = match (model, seq) {
            // Unindexed LINES: vertex pairs (0,1), (2,3), ... chained where they meet.
            (1, _) => (0..v.len())
                .step_by(2)
                .map(|i| v[i])
                .chain([v[v.len() - 1]])
                .collect(),
            (2, _) => v.iter().copied().chain([v[0]]).collect(),
            (3, _) => v.clone(),
            (_, Some(s)) => s.iter().map(|&i| v[i]).collect(),
            _ => unreachable!(),
        };
        assert_eq!(got, want, "model {model}");
    }
    // The other modes carry no lines: no paths, and a warning that says what was skipped.
    for model in [0, 4, 5, 6, 7, 11, 12, 13, 14, 15] {
        let doc =
            gltf::read_file(&dir.join(format!("Mesh_PrimitiveMode_{model:02}.gltf"))).unwrap();
        assert!(doc.paths.is_empty(), "model {model}");
        assert!(
            doc.warnings
                .iter()
                .any(|w| w.message.contains("passed over")),
            "model {model}: {:?}",
            doc.warnings
        );
    }
}

#[test]
fn degenerate_primitives_give_clear_errors() {
    let Some(dir) = corpus() else {
        common::corpus_missing("glTF corpus tests");
        return;
    };
    let dir = dir.join("gltf/DegeneratePrimitives");
    for (file, needle) in [
        (
            "LineLoopFirstIndexOutOfRange.gltf",
            "index 0 is 99, but POSITION has 3 vertices",
        ),
        (
            "LineLoopOneIndex.gltf",
            "LINE_LOOP needs at least 2 vertices, found 1",
        ),
        (
            "LineStripOneIndex.gltf",
            "LINE_STRIP needs at least 2 vertices, found 1",
        ),
    ] {
        let strict = gltf::ReadOptions::default().with_strict(true);
        match gltf::read_file_with(&dir.join(file), &strict) {
            Err(Error::Invalid { json_path, message }) => {
                assert_eq!(json_path, "meshes[0].primitives[0].indices", "{file}");
                assert!(message.contains(needle), "{file}: {message}");
            }
            other => panic!("{file}: {other:?}"),
        }
        // Lenient (the default): the primitive is passed over with a warning naming it.
        let d = gltf::read_file(&dir.join(file)).unwrap();
        assert!(
            d.warnings.iter().any(
                |w| w.message.starts_with("meshes[0].primitives[0].indices: ")
                    && w.message.contains(needle)
            ),
            "{file}: {:?}",
            d.warnings
        );
    }
}

#[test]
fn every_corpus_file_loads_and_variants_agree() {
    let Some(dir) = corpus() else {
        common::corpus_missing("glTF corpus tests");
        return;
    };
    let mut files = Vec::new();
    let mut stack = vec![dir.join("gltf")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if matches!(p.extension().and_then(|x| x.to_str()), Some("gltf" | "glb")) {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 40, "{} files", files.len());
    let mut by_model: std::collections::BTreeMap<String, Vec<(PathBuf, batten::io::Document)>> =
        Default::default();
    for f in &files {
        let degenerate = f.to_string_lossy().contains("DegeneratePrimitives");
        let strict = gltf::ReadOptions::default().with_strict(true);
        match gltf::read_file_with(f, &strict) {
            Ok(doc) => {
                assert!(!degenerate, "{}", f.display());
                let model = f.file_stem().unwrap().to_string_lossy().into_owned();
                by_model.entry(model).or_default().push((f.clone(), doc));
            }
            Err(e) => assert!(degenerate, "{}: {e}", f.display()),
        }
    }
    // .gltf, embedded .gltf and .glb of one Khronos model read the same.
    for (model, docs) in &by_model {
        for (f, d) in &docs[1..] {
            assert_eq!(
                d.paths,
                docs[0].1.paths,
                "{model}: {} vs {}",
                f.display(),
                docs[0].0.display()
            );
        }
    }
    // MeshPrimitiveModes: one path per line mode, named after its mesh.
    let modes = &by_model["MeshPrimitiveModes"][0].1;
    let names: Vec<_> = modes
        .paths
        .iter()
        .map(|p| p.name.clone().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "mesh with LINES",
            "mesh with LINE_LOOP",
            "mesh with LINE_STRIP"
        ]
    );
    assert!(modes.paths[1].subpaths[0].closed && !modes.paths[2].subpaths[0].closed);
    // BoxAnimated: a LINEAR translation becomes a polyline with the key times as knots.
    let boxed = &by_model["BoxAnimated"][0].1;
    assert_eq!(boxed.paths.len(), 1);
    let s = &boxed.paths[0].subpaths[0];
    let j: Value = serde_json::from_slice(
        &std::fs::read(dir.join("gltf/khronos/BoxAnimated/glTF/BoxAnimated.gltf")).unwrap(),
    )
    .unwrap();
    let input =
        &j["accessors"][j["animations"][0]["samplers"][1]["input"].as_u64().unwrap() as usize];
    assert_eq!(
        s.knots().unwrap().len() as u64,
        input["count"].as_u64().unwrap()
    );
    assert_eq!(s.knots().unwrap()[0], input["min"][0].as_f64().unwrap());
    assert_eq!(
        *s.knots().unwrap().last().unwrap(),
        input["max"][0].as_f64().unwrap()
    );
}

/// A glTF document with one CUBICSPLINE translation sampler, the buffer embedded.
fn cubicspline_doc(times: &[f32], outputs: &[[f32; 3]]) -> Vec<u8> {
    animation_doc(times, outputs, "CUBICSPLINE", json!({}))
}

/// One translation animation of a node with these extras.
fn animation_doc(
    times: &[f32],
    outputs: &[[f32; 3]],
    interpolation: &str,
    extras: Value,
) -> Vec<u8> {
    let mut bin: Vec<u8> = times.iter().flat_map(|t| t.to_le_bytes()).collect();
    let toff = bin.len();
    bin.extend(outputs.iter().flatten().flat_map(|x| x.to_le_bytes()));
    use base64::Engine;
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let doc = json!({
        "asset": {"version": "2.0"},
        "nodes": [{"name": "mover", "extras": extras}],
        "animations": [{"name": "fly", "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
            "samplers": [{"input": 0, "output": 1, "interpolation": interpolation}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": times.len(), "type": "SCALAR"},
            {"bufferView": 1, "componentType": 5126, "count": outputs.len(), "type": "VEC3"}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": toff},
            {"buffer": 0, "byteOffset": toff, "byteLength": bin.len() - toff}],
        "buffers": [{"byteLength": bin.len(), "uri": uri}]
    });
    serde_json::to_vec(&doc).unwrap()
}

#[test]
fn cubicspline_sampler_matches_the_specification_formula() {
    // Uneven keys; (in-tangent, value, out-tangent) per key, tangents per second.
    let times = [0.0f32, 0.5, 2.0, 2.25];
    let mut rng = Rng(0x2545F4914F6CDD1D);
    let mut r = || rng.range(-10.0, 10.0) as f32;
    let outputs: Vec<[f32; 3]> = (0..12).map(|_| [r(), r(), r()]).collect();
    let doc = gltf::read(&cubicspline_doc(&times, &outputs), &ReadOptions::default()).unwrap();
    assert_eq!(doc.paths.len(), 1);
    let path = &doc.paths[0];
    assert_eq!(path.name.as_deref(), Some("fly/mover"));
    assert_eq!(path.source.as_ref().unwrap().kind, CurveKind::Hermite);
    let sub = &path.subpaths[0];
    assert_eq!(sub.segments.len(), 3);
    let knots: Vec<f64> = times.iter().map(|&t| t as f64).collect();
    assert_eq!(sub.knots().unwrap(), &knots[..]);
    let worst = hermite_worst(sub, &knots, &outputs);
    assert!(worst < 1e-12, "worst {worst}");
}

/// The largest distance between a subpath read from a CUBICSPLINE sampler and the glTF 2.0
/// specification's formula (Appendix C, "Interpolation", cubic spline) for its keys.
fn hermite_worst(sub: &batten::Subpath, knots: &[f64], outputs: &[[f32; 3]]) -> f64 {
    let v3 = |a: [f32; 3]| DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64);
    let mut worst = 0.0f64;
    for k in 0..knots.len() - 1 {
        let td = knots[k + 1] - knots[k];
        let (vk, bk) = (v3(outputs[3 * k + 1]), v3(outputs[3 * k + 2]));
        let (ak1, vk1) = (v3(outputs[3 * k + 3]), v3(outputs[3 * k + 4]));
        for i in 0..=16 {
            let t = i as f64 / 16.0;
            // glTF 2.0 specification, Appendix C "Interpolation", cubic spline.
            let (t2, t3) = (t * t, t * t * t);
            let spec = vk * (2.0 * t3 - 3.0 * t2 + 1.0)
                + bk * (td * (t3 - 2.0 * t2 + t))
                + vk1 * (-2.0 * t3 + 3.0 * t2)
                + ak1 * (td * (t3 - t2));
            worst = worst.max((sub.segments[k].eval(t) - spec).length());
        }
    }
    worst
}

/// magnum's test files have one accessor with `count: 0` beside good animations. Lenient
/// reading (the default) keeps the good CUBICSPLINE path, exactly as the specification's
/// formula gives it, with one warning naming `accessors[2].count`; strict reading refuses
/// the file there.
#[test]
fn a_count_zero_accessor_leaves_the_good_animations() {
    let times = [0.0f32, 0.5, 2.0, 2.25];
    let mut rng = Rng(0x9E3779B97F4A7C15);
    let mut r = || rng.range(-10.0, 10.0) as f32;
    let outputs: Vec<[f32; 3]> = (0..12).map(|_| [r(), r(), r()]).collect();
    let mut doc: Value = serde_json::from_slice(&cubicspline_doc(&times, &outputs)).unwrap();
    doc["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": "empty"}));
    doc["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({"componentType": 5126, "count": 0, "type": "VEC3"}));
    doc["animations"].as_array_mut().unwrap().push(json!({
        "name": "nothing",
        "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}],
        "samplers": [{"input": 0, "output": 2, "interpolation": "LINEAR"}]}));
    let bytes = serde_json::to_vec(&doc).unwrap();
    let strict = ReadOptions::default().with_strict(true);
    match gltf::read(&bytes, &strict) {
        Err(batten::io::Error::Invalid { json_path, .. }) => {
            assert_eq!(json_path, "accessors[2].count")
        }
        other => panic!("{other:?}"),
    }
    let d = gltf::read(&bytes, &ReadOptions::default()).unwrap();
    let named: Vec<_> = d
        .warnings
        .iter()
        .filter(|w| w.message.contains("accessors[2].count"))
        .collect();
    assert_eq!(named.len(), 1, "{:?}", d.warnings);
    assert_eq!(d.paths.len(), 1);
    let knots: Vec<f64> = times.iter().map(|&t| t as f64).collect();
    let worst = hermite_worst(&d.paths[0].subpaths[0], &knots, &outputs);
    assert!(worst < 1e-12, "worst {worst}");
}

fn random_path(seed: u64, closed: bool, knots: bool) -> Path {
    let mut rng = Rng(seed | 1);
    let n = 1 + (rng.unit() * 6.0) as usize;
    let mut p = DVec3::new(rng.unit(), rng.unit(), rng.unit()) * 100.0;
    let start = p;
    let mut segs = Vec::new();
    let q = |rng: &mut Rng| {
        DVec3::new(
            rng.range(-100.0, 100.0),
            rng.range(-100.0, 100.0),
            rng.range(-10.0, 10.0),
        )
    };
    for i in 0..n {
        let last = closed && i == n - 1;
        let end = if last { start } else { q(&mut rng) };
        let seg = match (rng.unit() * 3.0) as usize {
            0 => Segment::Line([p, end]),
            1 => Segment::Bezier(Bezier::new(vec![p, q(&mut rng), end]).unwrap()),
            _ => Segment::Bezier(Bezier::new(vec![p, q(&mut rng), q(&mut rng), end]).unwrap()),
        };
        segs.push(seg);
        p = end;
    }
    let sub = if knots {
        let mut k = vec![rng.range(-5.0, 5.0)];
        for _ in 0..n {
            let last = *k.last().unwrap();
            k.push(last + rng.range(0.1, 3.1));
        }
        Subpath::with_knots(segs, closed, k).unwrap()
    } else {
        Subpath::new(segs, closed)
    };
    let mut path = Path::new(vec![sub]);
    path.name = Some(format!("curve {seed}"));
    path.metadata.push(("layer".into(), "cuts".into()));
    path.source = Some(CurveSource {
        kind: CurveKind::CatmullRom,
        degree: 3,
        rational: false,
    });
    path
}

fn size_of(path: &Path) -> f64 {
    let pts: Vec<DVec3> = path
        .segments()
        .flat_map(|s| s.control_points().unwrap())
        .collect();
    // f32 rounds relative to each coordinate's magnitude: measure against the largest.
    pts.iter()
        .map(|p| p.abs().max_element())
        .fold(1.0, f64::max)
}

fn assert_same_curve(a: &Path, b: &Path) {
    assert_eq!(a.name, b.name);
    assert_eq!(a.source, b.source);
    let meta = |p: &Path| -> Vec<(String, String)> {
        p.metadata
            .iter()
            .filter(|(k, _)| !k.starts_with("gltf."))
            .cloned()
            .collect()
    };
    assert_eq!(meta(a), meta(b));
    assert_eq!(a.subpaths.len(), b.subpaths.len());
    let tol = 1e-6 * size_of(a);
    for (sa, sb) in a.subpaths.iter().zip(&b.subpaths) {
        assert_eq!(sa.closed, sb.closed);
        assert_eq!(sa.segments.len(), sb.segments.len());
        match (sa.knots(), sb.knots()) {
            (None, None) => {}
            (Some(ka), Some(kb)) => {
                let span = (ka[ka.len() - 1] - ka[0]).abs().max(1.0);
                for (x, y) in ka.iter().zip(kb) {
                    assert!(
                        (x - y).abs() <= 1e-6 * span.max(x.abs()),
                        "knots {ka:?} vs {kb:?}"
                    );
                }
            }
            other => panic!("knots differ: {other:?}"),
        }
        for (x, y) in sa.segments.iter().zip(&sb.segments) {
            let (px, py) = (x.control_points().unwrap(), y.control_points().unwrap());
            assert_eq!(px.len(), py.len(), "degree kept: {x:?} vs {y:?}");
            for (p, q) in px.iter().zip(&py) {
                assert!((*p - *q).length() <= tol, "{p} vs {q} (tol {tol})");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn bezier_and_hermite_splines_survive_glb(seed in any::<u64>(), closed in any::<bool>(), knots in any::<bool>(), layout in 0usize..3) {
        let mut path = random_path(seed, closed, knots);
        if seed % 4 == 0 {
            path.source = Some(CurveSource { kind: CurveKind::Hermite, degree: 3, rational: false });
        }
        let second = random_path(seed.wrapping_mul(31), !closed, !knots);
        let opts = WriteOptions::default().with_layout([Layout::Binary, Layout::Embedded, Layout::External { bin_uri: "b.bin".into() }][layout].clone());
        let paths = vec![path, second];
        let out = gltf::write(&paths, &batten::io::Frame::default(), &opts).unwrap();
        let back = match &out.bin {
            Some(bin) => {
                let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("gltf-rt-{seed}"));
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(dir.join("b.bin"), bin).unwrap();
                let opts = ReadOptions::default().with_base_dir(Some(dir.clone()));
                let d = gltf::read(&out.main, &opts).unwrap();
                std::fs::remove_dir_all(&dir).unwrap();
                d
            }
            None => gltf::read(&out.main, &ReadOptions::default()).unwrap(),
        };
        prop_assert_eq!(back.paths.len(), 2);
        for (a, b) in paths.iter().zip(&back.paths) {
            assert_same_curve(a, b);
        }
    }
}

#[test]
fn polylines_become_line_meshes_and_come_back() {
    let pts = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.5), DVec3::Y];
    let segs: Vec<Segment> = pts
        .windows(2)
        .map(|w| Segment::Line([w[0], w[1]]))
        .collect();
    let mut closed_segs = segs.clone();
    closed_segs.push(Segment::Line([pts[3], pts[0]]));
    let mut path = Path::new(vec![
        Subpath::new(segs, false),
        Subpath::new(closed_segs, true),
    ]);
    path.name = Some("outline".into());
    let out = gltf::write(
        &[path.clone()],
        &batten::io::Frame::default(),
        &WriteOptions::default(),
    )
    .unwrap();
    let j = json_of(&out.main);
    let modes: Vec<u64> = j["meshes"][0]["primitives"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["mode"].as_u64().unwrap())
        .collect();
    assert_eq!(modes, [3, 2], "LINE_STRIP then LINE_LOOP");
    let pos = &j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap() as usize];
    assert_eq!(pos["min"], json!([0.0, 0.0, 0.0]));
    assert_eq!(pos["max"], json!([1.0, 1.0, 0.5]));
    assert!(j.get("animations").is_none());
    let back = gltf::read(&out.main, &ReadOptions::default()).unwrap();
    assert_eq!(back.paths.len(), 1);
    assert_eq!(back.paths[0].subpaths, path.subpaths);
}

/// The JSON of a GLB or glTF output.
fn json_of(bytes: &[u8]) -> Value {
    if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        serde_json::from_slice(&bytes[20..20 + len]).unwrap()
    } else {
        serde_json::from_slice(bytes).unwrap()
    }
}

#[test]
fn writer_layout_follows_the_rules() {
    let path = random_path(7, false, true);
    let out = gltf::write(
        &[path],
        &batten::io::Frame::default(),
        &WriteOptions::default(),
    )
    .unwrap();
    let b = &out.main;
    assert_eq!(&b[0..4], b"glTF");
    assert_eq!(
        u32::from_le_bytes(b[8..12].try_into().unwrap()) as usize,
        b.len()
    );
    assert_eq!(b.len() % 4, 0);
    let j = json_of(b);
    for v in j["bufferViews"].as_array().unwrap() {
        assert_eq!(v["byteOffset"].as_u64().unwrap_or(0) % 4, 0, "{v}");
    }
    // CUBICSPLINE output count is three times the input count.
    let s = &j["animations"][0]["samplers"][0];
    assert_eq!(s["interpolation"], "CUBICSPLINE");
    let count = |i: &Value| {
        j["accessors"][i.as_u64().unwrap() as usize]["count"]
            .as_u64()
            .unwrap()
    };
    assert_eq!(count(&s["output"]), 3 * count(&s["input"]));
    // The preview is there, and marked.
    let prims = j["meshes"][0]["primitives"].as_array().unwrap();
    assert_eq!(prims[0]["extras"]["batten"]["preview"], 0);
    // and reading with previews gives it as an extra polyline.
    let with = gltf::read(b, &ReadOptions::default().with_previews(true)).unwrap();
    let without = gltf::read(b, &ReadOptions::default()).unwrap();
    assert_eq!(with.paths.len(), without.paths.len() + 1);
}

#[test]
fn arcs_and_high_degree_segments_are_approximated_within_tolerance() {
    let arc = Arc::in_xy([1.0, 2.0], [30.0, 10.0], 0.4, 0.3, 4.5).unwrap();
    let quintic = Bezier::new(vec![
        DVec3::ZERO,
        DVec3::new(10.0, 30.0, 0.0),
        DVec3::new(20.0, -30.0, 5.0),
        DVec3::new(30.0, 30.0, 0.0),
        DVec3::new(40.0, -30.0, 0.0),
        DVec3::new(50.0, 0.0, 0.0),
    ])
    .unwrap();
    for (seg, tol) in [
        (Segment::Arc(arc), 1e-3),
        (Segment::Arc(arc), 1e-1),
        (Segment::Bezier(quintic.clone()), 1e-3),
        (Segment::Rational(arc.to_rational()[0].clone()), 1e-3),
    ] {
        let path = Path::new(vec![Subpath::new(vec![seg.clone()], false)]);
        let opts = WriteOptions::default().with_tolerance(tol);
        let back = gltf::read(
            &gltf::write(&[path], &batten::io::Frame::default(), &opts)
                .unwrap()
                .main,
            &ReadOptions::default(),
        )
        .unwrap();
        let sub = &back.paths[0].subpaths[0];
        assert!(sub.segments.len() > 1, "split into pieces");
        // Every point of the original is within tol (plus f32 rounding) of the cubics, and
        // the pieces follow the original's parameter through the knots.
        let k = sub.knots().unwrap();
        let mut worst = 0.0f64;
        for i in 0..=2000 {
            let t = i as f64 / 2000.0;
            let j = k.partition_point(|&x| x <= t).clamp(1, k.len() - 1) - 1;
            let s = (t - k[j]) / (k[j + 1] - k[j]);
            worst = worst.max((sub.segments[j].eval(s.clamp(0.0, 1.0)) - seg.eval(t)).length());
        }
        assert!(worst <= tol + 1e-4, "{seg:?} tol {tol}: worst {worst}");
    }
}

/// Files for the Khronos validator: `.ci/run` runs it over `gltf-valid` (no errors allowed)
/// and `gltf-invalid` (errors required, so that the check is known to bite). The broken file
/// has an input accessor one key short, so the output count no longer matches it.
#[test]
fn writes_files_for_the_validator() {
    let valid = validator_dir("gltf-valid");
    let mut paths: Vec<Path> = (0..6)
        .map(|i| random_path(100 + i, i % 2 == 0, i % 3 == 0))
        .collect();
    let arc = Arc::in_xy([0.0, 0.0], [5.0, 3.0], 0.0, 0.0, 6.0).unwrap();
    paths.push(Path::new(vec![Subpath::new(
        vec![Segment::Arc(arc)],
        false,
    )]));
    paths.push(square_with_hole());
    let lines: Vec<Segment> = (0..5)
        .map(|i| {
            Segment::Line([
                DVec3::new(i as f64, 0.0, 0.0),
                DVec3::new(i as f64 + 1.0, 1.0, 0.0),
            ])
        })
        .collect();
    paths.push(Path::new(vec![Subpath::new(lines, false)]));
    // The B-spline and NURBS samples (their splines go into extras).
    for f in ["bspline.obj", "nurbs.obj", "circle.obj", "quintic.obj"] {
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("formats/obj")
            .join(f);
        let doc = batten::io::obj::read(&std::fs::read_to_string(file).unwrap()).unwrap();
        paths.extend(doc.paths);
    }
    for (name, layout) in [
        ("all.glb", Layout::Binary),
        ("all-embedded.gltf", Layout::Embedded),
        (
            "all-external.gltf",
            Layout::External {
                bin_uri: "all-external.bin".into(),
            },
        ),
    ] {
        let opts = WriteOptions::default().with_layout(layout).with_fill(true);
        gltf::write_file(
            &valid.join(name),
            &paths,
            &batten::io::Frame::default(),
            &opts,
        )
        .unwrap();
    }
    gltf::write_file(
        &valid.join("empty.glb"),
        &[],
        &batten::io::Frame::default(),
        &WriteOptions::default(),
    )
    .unwrap();
    // One broken file: a CUBICSPLINE output accessor one key short.
    let invalid = validator_dir("gltf-invalid");
    let out = gltf::write(
        &paths[..1],
        &batten::io::Frame::default(),
        &WriteOptions::default().with_layout(Layout::Embedded),
    )
    .unwrap();
    let mut j = json_of(&out.main);
    let i = j["animations"][0]["samplers"][0]["input"].as_u64().unwrap() as usize;
    let c = j["accessors"][i]["count"].as_u64().unwrap();
    j["accessors"][i]["count"] = json!(c - 1);
    std::fs::write(
        invalid.join("short-output.gltf"),
        serde_json::to_vec(&j).unwrap(),
    )
    .unwrap();
    // ... which batten's reader refuses too.
    let strict = ReadOptions::default().with_strict(true);
    let e = gltf::read(&serde_json::to_vec(&j).unwrap(), &strict).unwrap_err();
    assert!(e.to_string().contains("needs"), "{e}");
}

fn square(lo: f64, hi: f64, ccw: bool) -> Subpath {
    let mut c = [
        DVec3::new(lo, lo, 0.0),
        DVec3::new(hi, lo, 0.0),
        DVec3::new(hi, hi, 0.0),
        DVec3::new(lo, hi, 0.0),
    ];
    if !ccw {
        c.reverse();
    }
    let segs = (0..4)
        .map(|i| Segment::Line([c[i], c[(i + 1) % 4]]))
        .collect();
    Subpath::new(segs, true)
}

fn square_with_hole() -> Path {
    let mut p = Path::new(vec![square(0.0, 10.0, true), square(3.0, 7.0, true)]);
    p.name = Some("frame".into());
    p
}

#[test]
fn fill_square_with_square_hole_has_area_84() {
    for hole_ccw in [true, false] {
        let p = Path::new(vec![square(0.0, 10.0, true), square(3.0, 7.0, hole_ccw)]);
        let m = fill_path(&p, 1e-9).unwrap();
        assert!((m.area() - 84.0).abs() < 1e-9, "area {}", m.area());
        // No triangle inside the hole: every centroid is outside (3, 7)^2.
        for t in &m.triangles {
            let c = t.iter().map(|&i| m.positions[i as usize]).sum::<DVec3>() / 3.0;
            assert!(!(c.x > 3.0 && c.x < 7.0 && c.y > 3.0 && c.y < 7.0), "{c}");
        }
    }
    // Tilted into 3D, the same area.
    let rot = glam::DAffine3::from_rotation_x(0.7) * glam::DAffine3::from_rotation_z(0.3);
    let m = fill_path(&square_with_hole().transformed(&rot), 1e-9).unwrap();
    assert!((m.area() - 84.0).abs() < 1e-9);
}

#[test]
fn fill_self_intersecting_and_bad_outlines_never_panic() {
    // A bow tie: two triangles of area 1 each, by the even-odd rule.
    let c = [
        DVec3::ZERO,
        DVec3::new(2.0, 2.0, 0.0),
        DVec3::new(2.0, 0.0, 0.0),
        DVec3::new(0.0, 2.0, 0.0),
    ];
    let segs = (0..4)
        .map(|i| Segment::Line([c[i], c[(i + 1) % 4]]))
        .collect();
    let m = fill_path(&Path::new(vec![Subpath::new(segs, true)]), 1e-9).unwrap();
    assert!((m.area() - 2.0).abs() < 1e-9, "{}", m.area());
    // A pentagram: the even-odd rule leaves the centre pentagon empty.
    let star: Vec<DVec3> = (0..5)
        .map(|i| {
            let a = std::f64::consts::TAU * (2 * i) as f64 / 5.0;
            DVec3::new(a.cos(), a.sin(), 0.0)
        })
        .collect();
    let segs = (0..5)
        .map(|i| Segment::Line([star[i], star[(i + 1) % 5]]))
        .collect();
    let m = fill_path(&Path::new(vec![Subpath::new(segs, true)]), 1e-9).unwrap();
    // Five points of the star: total star area minus the inner pentagon (closed form).
    let r_in = (std::f64::consts::PI * 2.0 / 5.0).cos() / (std::f64::consts::PI / 5.0).cos();
    let tips = {
        // Each tip is a triangle: base = side of the inner pentagon, apex at radius 1.
        let side = 2.0 * r_in * (std::f64::consts::PI / 5.0).sin();
        let apothem = r_in * (std::f64::consts::PI / 5.0).cos();
        5.0 * 0.5 * side * (1.0 - apothem)
    };
    assert!(
        (m.area() - tips).abs() < 1e-9,
        "area {} vs tips {tips}",
        m.area()
    );
    // Not planar.
    let c = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 1.0), DVec3::Y];
    let segs = (0..4)
        .map(|i| Segment::Line([c[i], c[(i + 1) % 4]]))
        .collect();
    let e = fill_path(&Path::new(vec![Subpath::new(segs, true)]), 1e-6).unwrap_err();
    assert!(e.to_string().contains("not planar"), "{e}");
    // Nothing closed.
    assert!(fill_path(&Path::new(vec![]), 1e-6).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random closed polygons (self-intersecting, repeated and collinear points) fill or fail
    /// with an error; a filled area never exceeds the bounding box.
    #[test]
    fn fill_random_polygons(pts in prop::collection::vec((0i32..8, 0i32..8), 3..14), scale in prop::sample::select(vec![1e-6, 1.0, 1e6])) {
        let c: Vec<DVec3> = pts.iter().map(|&(x, y)| DVec3::new(x as f64, y as f64, 0.0) * scale).collect();
        let segs = (0..c.len()).map(|i| Segment::Line([c[i], c[(i + 1) % c.len()]])).collect();
        if let Ok(m) = fill_path(&Path::new(vec![Subpath::new(segs, true)]), 1e-9 * scale) {
            prop_assert!(m.area() <= 49.0 * scale * scale * (1.0 + 1e-9));
            for t in &m.triangles {
                for &i in t {
                    prop_assert!((i as usize) < m.positions.len());
                }
            }
        }
    }
}

#[test]
fn samples_in_formats_read_back_as_their_sources() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("formats");
    let obj =
        |f: &str| batten::io::obj::read(&std::fs::read_to_string(root.join(f)).unwrap()).unwrap();
    let wave = gltf::read_file(&root.join("gltf/wave.glb")).unwrap();
    let src = obj("obj/wave.obj");
    assert_eq!(wave.paths.len(), src.paths.len());
    for (a, b) in src.paths.iter().zip(&wave.paths) {
        assert_same_curve(a, b);
    }
    let poly = gltf::read_file(&root.join("gltf/polyline.gltf")).unwrap();
    let src = obj("obj/polyline.obj");
    // Small integers survive f32 exactly.
    let subs = |d: &batten::io::Document| -> Vec<Subpath> {
        d.paths.iter().flat_map(|p| p.subpaths.clone()).collect()
    };
    assert_eq!(subs(&poly), subs(&src));
    let smooth = gltf::read_file(&root.join("gltf/smooth.gltf")).unwrap();
    let mut src = batten::io::svg::read(
        &std::fs::read_to_string(root.join("svg/smooth.svg")).unwrap(),
        &Default::default(),
    )
    .unwrap();
    // glTF is in metres, y up: the SVG's px, y down, mapped.
    src.to_unit(batten::io::Unit::M);
    assert_eq!(smooth.paths.len(), src.paths.len());
    for (a, b) in src.paths.iter().zip(&smooth.paths) {
        assert_same_curve(a, b);
    }
}

/// A kernel's refusal reaches the caller typed, with the place and the kernel error as its
/// source: key times made equal by a huge `time_offset` (1 + 1e300 == 2 + 1e300) are not
/// knots.
#[test]
fn a_kernel_error_keeps_its_source() {
    use std::error::Error as _;
    let times: [f32; 3] = [0.0, 1.0, 2.0];
    let outputs: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]];
    let extras = json!({"batten": {"time_offset": 1e300}});
    let bytes = animation_doc(&times, &outputs, "LINEAR", extras);
    let opts = batten::io::gltf::ReadOptions::default().with_strict(true);
    let err = batten::io::gltf::read(&bytes, &opts).unwrap_err();
    let batten::io::Error::Curve { place, source } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(place, "animations[0].samplers[0].input");
    assert!(
        matches!(source, batten::Error::BadParameter { name: "knot", .. }),
        "{source:?}"
    );
    assert!(err.source().is_some());
    assert!(
        err.to_string()
            .starts_with("animations[0].samplers[0].input: "),
        "{err}"
    );
}

/// Subpaths keep their order when a curve (an animated node) comes before a polyline (a
/// line primitive, written in the path's mesh after the path's nodes): both record their
/// subpath index. Found by the roundtrip fuzzer (fuzz/regressions/roundtrip).
#[test]
fn a_curve_then_a_polyline_come_back_in_order() {
    let p = |x: f64, y: f64| DVec3::new(x, y, 0.0);
    let curve = Subpath::new(
        vec![Segment::Bezier(
            Bezier::new(vec![p(0.0, 0.0), p(1.0, 1.0), p(2.0, 0.0)]).unwrap(),
        )],
        false,
    );
    let lines = Subpath::new(
        vec![
            Segment::Line([p(5.0, 0.0), p(6.0, 1.0)]),
            Segment::Line([p(6.0, 1.0), p(7.0, 0.0)]),
        ],
        false,
    );
    let path = Path::new(vec![curve.clone(), lines.clone(), curve.clone()]);
    for layout in [Layout::Binary, Layout::Embedded] {
        let out = gltf::write(
            std::slice::from_ref(&path),
            &batten::io::Frame::default(),
            &WriteOptions::default().with_layout(layout.clone()),
        )
        .unwrap();
        let back = gltf::read(&out.main, &ReadOptions::default().with_strict(true)).unwrap();
        assert_eq!(back.paths.len(), 1, "{layout:?}");
        let subs = &back.paths[0].subpaths;
        assert_eq!(subs.len(), 3, "{layout:?}");
        assert_eq!(subs[1].segments, lines.segments, "{layout:?}");
        for k in [0, 2] {
            let (a, b) = (&subs[k].segments[0], &curve.segments[0]);
            assert!(
                (a.start() - b.start()).length() < 1e-6 && (a.end() - b.end()).length() < 1e-6,
                "{layout:?}: subpath {k}"
            );
        }
    }
}
