//! Malformed glTF and GLB files: each gives an error that names the offending object
//! (its JSON path) and says what is wrong. None panics.

use base64::Engine;
use batten::io::Error;
use batten::io::gltf::{self, ReadOptions};
use serde_json::{Value, json};

fn uri(bin: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bin)
    )
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A valid file: a LINE_STRIP of three points (accessor 0, view 0) and a CUBICSPLINE
/// translation with two keys (accessors 1 and 2, views 1 and 2).
fn base() -> (Value, Vec<u8>) {
    let mut bin = f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0]); // 36 bytes
    bin.extend(f32s(&[0.0, 1.0])); // 8 bytes at 36
    bin.extend(f32s(&[0.0; 18])); // 72 bytes at 44
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0, "name": "strip"}, {"name": "mover"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 3}]}],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}],
            "samplers": [{"input": 1, "output": 2, "interpolation": "CUBICSPLINE"}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5126, "count": 2, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5126, "count": 6, "type": "VEC3"}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 8},
            {"buffer": 0, "byteOffset": 44, "byteLength": 72}],
        "buffers": [{"byteLength": 116}]
    });
    (doc, bin)
}

fn encode(mut doc: Value, bin: &[u8]) -> Vec<u8> {
    if doc["buffers"][0].get("uri").is_none() {
        doc["buffers"][0]["uri"] = json!(uri(bin));
    }
    serde_json::to_vec(&doc).unwrap()
}

fn read(bytes: &[u8]) -> Result<batten::io::Document, Error> {
    gltf::read(bytes, &ReadOptions::default().with_strict(true))
}

/// Asserts an `Invalid` error at `path` whose message contains `needle`.
#[track_caller]
fn invalid(bytes: &[u8], path: &str, needle: &str) {
    match read(bytes) {
        Err(Error::Invalid { json_path, message }) => {
            assert_eq!(json_path, path, "message: {message}");
            assert!(message.contains(needle), "{json_path}: {message}");
        }
        other => panic!("expected an error at {path}: {other:?}"),
    }
}

fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let mut j = json.to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(((12 + 8 + j.len() + 8 + bin.len()) as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&j);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}

#[test]
fn the_base_file_is_valid() {
    let (doc, bin) = base();
    let d = read(&encode(doc.clone(), &bin)).unwrap();
    assert_eq!(d.paths.len(), 2);
    // and as GLB, with the buffer in the BIN chunk.
    let g = glb(&serde_json::to_vec(&doc).unwrap(), &bin);
    assert_eq!(read(&g).unwrap().paths, d.paths);
}

#[test]
fn glb_framing_errors() {
    let (doc, bin) = base();
    let good = glb(&serde_json::to_vec(&doc).unwrap(), &bin);
    invalid(&good[..8], "", "truncated GLB: 8 bytes");
    invalid(
        &good[..good.len() - 4],
        "",
        "truncated GLB: the header says",
    );
    let mut v1 = good.clone();
    v1[4] = 1;
    invalid(&v1, "", "GLB version 1");
    // A header length below the header's own size (the gltf crate's Glb::from_slice
    // underflows on this one).
    let mut short = good.clone();
    short[8..12].copy_from_slice(&4u32.to_le_bytes());
    invalid(&short, "", "leaves no room");
    let mut chunk = good.clone();
    chunk[12..16].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    invalid(&chunk, "", "claims 4294967280 bytes");
    let mut kind = good.clone();
    kind[16..20].copy_from_slice(b"BIN\0");
    invalid(&kind, "", "first GLB chunk must be JSON");
    // A GLB whose buffer 0 has no uri but the file has no BIN chunk.
    let mut j = serde_json::to_vec(&doc).unwrap();
    while j.len() % 4 != 0 {
        j.push(b' ');
    }
    let mut nobin = b"glTF".to_vec();
    nobin.extend(2u32.to_le_bytes());
    nobin.extend(((20 + j.len()) as u32).to_le_bytes());
    nobin.extend((j.len() as u32).to_le_bytes());
    nobin.extend(b"JSON");
    nobin.extend(&j);
    invalid(&nobin, "buffers[0]", "no GLB BIN chunk");
}

#[test]
fn json_errors_have_line_and_column() {
    match read(b"{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [ }") {
        Err(Error::Syntax { line, column, .. }) => assert_eq!((line, column), (3, 14)),
        other => panic!("{other:?}"),
    }
    assert!(matches!(read(b"[]"), Err(Error::Syntax { .. })));
    assert!(
        matches!(read(b"{}"), Err(Error::Syntax { .. })),
        "asset is required"
    );
    invalid(
        br#"{"asset": {"version": "1.0"}}"#,
        "asset.version",
        "reads glTF 2.x",
    );
    invalid(
        br#"{"asset": {"version": "2.0"}, "extensionsRequired": ["KHR_draco_mesh_compression"]}"#,
        "extensionsRequired[0]",
        "batten does not support it",
    );
}

#[test]
fn index_and_range_errors() {
    let (doc, bin) = base();
    let mut d = doc.clone();
    d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(9);
    invalid(
        &encode(d, &bin),
        "meshes[0].primitives[0].attributes.POSITION",
        "refers to accessor 9, but there are 3",
    );

    let mut d = doc.clone();
    d["accessors"][0]["count"] = json!(4);
    invalid(
        &encode(d, &bin),
        "accessors[0]",
        "do not fit in bufferViews[0]",
    );

    let mut d = doc.clone();
    d["accessors"][0]["count"] = json!(u64::MAX / 2);
    invalid(&encode(d, &bin), "accessors[0]", "do not fit");

    let mut d = doc.clone();
    d["bufferViews"][2]["byteLength"] = json!(80);
    invalid(&encode(d, &bin), "bufferViews[2]", "lie outside buffers[0]");

    let mut d = doc.clone();
    d["buffers"][0]["byteLength"] = json!(200);
    invalid(
        &encode(d, &bin),
        "buffers[0].byteLength",
        "is 200, but the data holds 116 bytes",
    );

    let mut d = doc.clone();
    d["bufferViews"][0]["byteStride"] = json!(8);
    invalid(
        &encode(d, &bin),
        "bufferViews[0].byteStride",
        "less than the 12-byte element",
    );

    let mut d = doc.clone();
    d["accessors"][0]["count"] = json!(0);
    invalid(&encode(d, &bin), "accessors[0].count", "minimum is 1");

    let mut d = doc.clone();
    d["accessors"][0]["type"] = json!("VEC2");
    d["accessors"][0]["count"] = json!(4);
    invalid(&encode(d, &bin), "accessors[0].type", "needs [Vec3]");

    let mut d = doc.clone();
    d["accessors"][0]["bufferView"] = Value::Null;
    d["accessors"][0]["count"] = json!(1u64 << 40);
    invalid(&encode(d, &bin), "accessors[0].count", "zero-filled");

    let mut d = doc.clone();
    d["animations"][0]["channels"][0]["target"]["node"] = json!(7);
    invalid(
        &encode(d, &bin),
        "animations[0].channels[0].target.node",
        "",
    );
}

#[test]
fn index_buffers() {
    let (doc, mut bin) = base();
    bin.extend([0u8, 1, 5, 0]); // u8 indices at 116
    let mut d = doc.clone();
    d["buffers"][0]["byteLength"] = json!(120);
    d["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({"buffer": 0, "byteOffset": 116, "byteLength": 4}));
    d["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({"bufferView": 3, "componentType": 5121, "count": 3, "type": "SCALAR"}));
    d["meshes"][0]["primitives"][0]["indices"] = json!(3);
    invalid(
        &encode(d.clone(), &bin),
        "meshes[0].primitives[0].indices",
        "index 2 is 5, but POSITION has 3 vertices",
    );
    d["accessors"][3]["componentType"] = json!(5126);
    d["accessors"][3]["count"] = json!(1);
    invalid(&encode(d, &bin), "accessors[3]", "unsigned integers");
}

#[test]
fn animation_errors() {
    let (doc, bin) = base();
    // Wrong CUBICSPLINE count: 6 outputs for 2 keys is right; 3 keys needs 9.
    let mut d = doc.clone();
    d["accessors"][2]["count"] = json!(5);
    invalid(
        &encode(d, &bin),
        "animations[0].samplers[0].output",
        "5 values for 2 keys; CubicSpline needs 6",
    );
    let mut d = doc.clone();
    d["animations"][0]["samplers"][0]["interpolation"] = json!("LINEAR");
    invalid(
        &encode(d, &bin),
        "animations[0].samplers[0].output",
        "Linear needs 2",
    );

    // Decreasing and equal times.
    for (times, what) in [([1.0f32, 0.5], "0.5 after 1"), ([1.0, 1.0], "1 after 1")] {
        let mut b = bin.clone();
        b[36..44].copy_from_slice(&f32s(&times));
        invalid(
            &encode(doc.clone(), &b),
            "animations[0].samplers[0].input",
            what,
        );
    }
    // NaN and infinity.
    let mut b = bin.clone();
    b[48..52].copy_from_slice(&f32::NAN.to_le_bytes());
    invalid(&encode(doc.clone(), &b), "accessors[2]", "is NaN");
    let mut b = bin.clone();
    b[40..44].copy_from_slice(&f32::INFINITY.to_le_bytes());
    invalid(&encode(doc.clone(), &b), "accessors[1]", "is inf");
    let mut b = bin.clone();
    b[0..4].copy_from_slice(&f32::NEG_INFINITY.to_le_bytes());
    invalid(&encode(doc.clone(), &b), "accessors[0]", "is -inf");

    // Sparse indices that do not increase.
    let mut b = bin.clone();
    b.extend([1u8, 0, 0, 0]);
    b.extend(f32s(&[5.0, 5.0, 5.0, 6.0, 6.0, 6.0]));
    let mut d = doc.clone();
    d["buffers"][0]["byteLength"] = json!(b.len());
    d["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({"buffer": 0, "byteOffset": 116, "byteLength": 2}));
    d["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({"buffer": 0, "byteOffset": 120, "byteLength": 24}));
    d["accessors"][0]["sparse"] = json!({"count": 2, "indices": {"bufferView": 3, "componentType": 5121}, "values": {"bufferView": 4}});
    invalid(
        &encode(d, &b),
        "accessors[0].sparse.indices",
        "must increase strictly",
    );
}

#[test]
fn buffer_uri_errors() {
    let (doc, bin) = base();
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!("data:application/octet-stream,AAAA");
    invalid(&encode(d, &bin), "buffers[0]", "not base64");
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,@@@@");
    invalid(&encode(d, &bin), "buffers[0]", "data URI");
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!("scene.bin");
    invalid(&encode(d, &bin), "buffers[0]", "no directory");
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!("../../etc/passwd");
    let mut opts = ReadOptions::default()
        .with_base_dir(Some(std::env::temp_dir()))
        .with_strict(true);
    let bytes = encode(d, &bin);
    match gltf::read(&bytes, &opts) {
        Err(Error::Invalid { json_path, message }) => {
            assert_eq!(json_path, "buffers[0]");
            assert!(message.contains("only relative paths below"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    // Lenient: nothing that needs the buffer is read, and each element says why.
    opts.strict = false;
    let d = gltf::read(&bytes, &opts).unwrap();
    assert!(d.paths.is_empty());
    assert_eq!(d.warnings.len(), 2, "{:?}", d.warnings);
    assert!(
        d.warnings
            .iter()
            .all(|w| w.message.starts_with("buffers[0]: ") && w.message.contains("only relative"))
    );
}

#[test]
fn node_hierarchy_errors() {
    let (doc, bin) = base();
    let mut d = doc.clone();
    d["nodes"][0]["children"] = json!([0]);
    invalid(&encode(d, &bin), "nodes[0].children[0]", "forest");
    let mut d = doc.clone();
    d["nodes"][0]["children"] = json!([1]);
    d["nodes"][1]["children"] = json!([0]);
    let e = read(&encode(d, &bin)).unwrap_err();
    assert!(
        e.to_string().contains("forest") || e.to_string().contains("cycle"),
        "{e}"
    );
}

#[test]
fn arbitrary_bytes_never_panic() {
    let (doc, bin) = base();
    let good = glb(&serde_json::to_vec(&doc).unwrap(), &bin);
    let text = encode(doc, &bin);
    let mut s = 0x9E3779B97F4A7C15u64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    for _ in 0..3000 {
        for src in [&good, &text] {
            let mut b = src.clone();
            for _ in 0..1 + next() % 4 {
                let i = (next() as usize) % b.len();
                b[i] = next() as u8;
            }
            let cut = (next() as usize) % (b.len() + 1);
            let _ = read(&b);
            let _ = read(&b[..cut]);
        }
    }
}

/// The class of magnum's test files: one animation whose accessor has `count: 0` among
/// good ones. Lenient (the default) reads every valid path with one warning naming
/// `accessors[N].count`; strict refuses the file at that accessor.
#[test]
fn a_count_zero_accessor_passes_over_its_channel_only() {
    let (mut doc, mut bin) = base();
    // A second animation: keys 0 and 2 on accessor 3, an empty output (accessor 4).
    bin.extend(f32s(&[0.0, 2.0])); // 8 bytes at 116
    doc["buffers"][0]["byteLength"] = json!(124);
    doc["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({"buffer": 0, "byteOffset": 116, "byteLength": 8}));
    let acc = doc["accessors"].as_array_mut().unwrap();
    acc.push(json!({"bufferView": 3, "componentType": 5126, "count": 2, "type": "SCALAR"}));
    acc.push(json!({"componentType": 5126, "count": 0, "type": "VEC3"}));
    doc["animations"].as_array_mut().unwrap().push(json!({
        "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}],
        "samplers": [{"input": 3, "output": 4, "interpolation": "LINEAR"}]}));
    let bytes = encode(doc, &bin);
    invalid(&bytes, "accessors[4].count", "is 0");
    let d = gltf::read(&bytes, &ReadOptions::default()).unwrap();
    let named: Vec<_> = d
        .warnings
        .iter()
        .filter(|w| w.message.contains("accessors[4].count"))
        .collect();
    assert_eq!(named.len(), 1, "{:?}", d.warnings);
    assert!(
        named[0]
            .message
            .contains("animations[1].channels[0] passed over")
    );
    // The line strip and the good CUBICSPLINE animation are kept: two keys, one cubic
    // whose end points are the keys' values (all zero here) and whose knots are the times.
    assert_eq!(d.paths.len(), 2, "{:?}", d.paths);
    let anim = d
        .paths
        .iter()
        .find(|p| {
            p.metadata
                .iter()
                .any(|(k, v)| k == "gltf.animation" && v == "0")
        })
        .unwrap();
    assert_eq!(anim.subpaths[0].segments.len(), 1);
    assert_eq!(anim.subpaths[0].knots(), Some(&[0.0, 1.0][..]));
}
