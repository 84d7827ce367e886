//! The glTF reader: JSON through `gltf-json` (deserialization and index validation), every
//! byte range checked here before it is read.

mod accessors;
mod animation;
mod scene;

use super::{EXTRAS_KEY, glb};
use crate::io::{Document, Error, Warning};
use crate::path::{CurveKind, CurveSource, Path, Segment, Subpath};
use glam::{DMat4, DVec3};
use gltf_json as json;
use json::validation::Checked;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The largest file [`read_file`] loads into memory (and the largest external buffer it
/// loads): 1 GiB.
pub const MAX_FILE_BYTES: u64 = crate::io::MAX_INPUT_BYTES;

/// The most components an accessor without a buffer view (all zeros, possibly with sparse
/// substitutions) may declare: 2^24. Such an accessor has no data to check its count
/// against, so its size is bounded here instead.
pub const MAX_ZERO_FILLED: u64 = 1 << 24;

/// How to read a glTF file.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Where external buffers (`"uri": "scene.bin"`) are looked up. `None`: external
    /// buffers are an error; embedded (`data:`) and GLB buffers need no directory.
    pub base_dir: Option<PathBuf>,
    /// Also return the flattened `LINE_STRIP` previews that batten writes beside each
    /// curve. Off by default: the curve itself is read from its animation.
    pub previews: bool,
    /// Stop at the first line primitive or animation channel that breaks a rule. By
    /// default (lenient) such an element is passed over with a warning naming its JSON
    /// path and the rest of the file is read. Rules of the file as a whole (the JSON, the
    /// version, references between objects) are errors either way.
    pub strict: bool,
}

crate::options::setters!(ReadOptions {
    with_base_dir => base_dir: Option<PathBuf>,
    with_previews => previews: bool,
    with_strict => strict: bool,
});

fn invalid(json_path: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Invalid {
        json_path: json_path.into(),
        message: message.into(),
    }
}

/// Reads a glTF file from disk (`.gltf` or `.glb`, told apart by content), with external
/// buffers looked up beside it, leniently.
pub fn read_file(path: &std::path::Path) -> Result<Document, Error> {
    read_file_with(path, &ReadOptions::default())
}

/// [`read_file`] with options; without a `base_dir`, external buffers are looked up beside
/// the file.
pub fn read_file_with(path: &std::path::Path, opts: &ReadOptions) -> Result<Document, Error> {
    let bytes = read_limited(path)?;
    let mut opts = opts.clone();
    if opts.base_dir.is_none() {
        opts.base_dir = Some(
            path.parent()
                .map(|p| p.to_path_buf())
                .unwrap_or_else(|| PathBuf::from(".")),
        );
    }
    read(&bytes, &opts)
}

fn read_limited(path: &std::path::Path) -> Result<Vec<u8>, Error> {
    let len = std::fs::metadata(path)?.len();
    if len > MAX_FILE_BYTES {
        return Err(invalid(
            "",
            format!(
                "{} is {len} bytes; files over {MAX_FILE_BYTES} bytes are not read into memory",
                path.display()
            ),
        ));
    }
    Ok(std::fs::read(path)?)
}

/// Reads glTF JSON text or a GLB file.
///
/// Returns line primitives (`LINES`, `LINE_STRIP`, `LINE_LOOP`) of the nodes in the
/// default scene as polylines in world space, and every animation channel that targets
/// `translation` as a timed path: `CUBICSPLINE` as exact cubic segments with the key times
/// as knots, `LINEAR` as a polyline with times, `STEP` as the polyline through its keys (with a
/// warning: the node jumps). Other primitives and channels are passed over with a warning.
pub fn read(bytes: &[u8], opts: &ReadOptions) -> Result<Document, Error> {
    let (json_bytes, bin) = if glb::is_glb(bytes) {
        glb::split(bytes)?
    } else {
        (bytes, None)
    };
    let root: json::Root = serde_json::from_slice(json_bytes).map_err(|e| Error::Syntax {
        line: e.line(),
        column: e.column(),
        message: format!("glTF JSON: {e}"),
    })?;
    check_indices(&root)?;
    if !root.asset.version.starts_with("2.") {
        return Err(invalid(
            "asset.version",
            format!(
                "version {:?}; this reader reads glTF 2.x",
                root.asset.version
            ),
        ));
    }
    let mut r = Reader {
        root: &root,
        bin,
        opts,
        buffers: vec![None; root.buffers.len()],
        doc: Document::default(),
        skipped_modes: BTreeMap::new(),
        skipped_channels: BTreeMap::new(),
        groups: Vec::new(),
        order: Vec::new(),
    };
    r.meshes()?;
    r.animations()?;
    for (mode, n) in std::mem::take(&mut r.skipped_modes) {
        r.warn(format!(
            "{n} {mode} primitive(s) passed over: batten reads line primitives"
        ));
    }
    for (prop, n) in std::mem::take(&mut r.skipped_channels) {
        r.warn(format!(
            "{n} {prop} animation channel(s) passed over: batten reads translation paths"
        ));
    }
    // Put the subpaths of regrouped paths back in their written order.
    for (p, order) in r.order.iter().enumerate() {
        if order.len() > 1 {
            let mut keyed: Vec<(u64, Subpath)> = order
                .iter()
                .copied()
                .zip(std::mem::take(&mut r.doc.paths[p].subpaths))
                .collect();
            keyed.sort_by_key(|(k, _)| *k);
            r.doc.paths[p].subpaths = keyed.into_iter().map(|(_, s)| s).collect();
        }
    }
    // A file batten wrote: paths back in their written order (meshes and animations are
    // read in two passes).
    if !r.groups.is_empty() && r.groups.len() == r.doc.paths.len() {
        let mut ids = vec![0u64; r.doc.paths.len()];
        for &(g, at) in &r.groups {
            ids[at] = g;
        }
        let mut keyed: Vec<(u64, Path)> = ids
            .into_iter()
            .zip(std::mem::take(&mut r.doc.paths))
            .collect();
        keyed.sort_by_key(|(g, _)| *g);
        r.doc.paths = keyed.into_iter().map(|(_, p)| p).collect();
    }
    // glTF's unit is the metre (glTF 2.0 section 3.4), y up: the model frame.
    r.doc.frame = crate::io::Frame::model(crate::io::Unit::M, None);
    Ok(r.doc)
}

struct Reader<'a> {
    root: &'a json::Root,
    bin: Option<&'a [u8]>,
    opts: &'a ReadOptions,
    buffers: Vec<Option<std::rc::Rc<Vec<u8>>>>,
    doc: Document,
    skipped_modes: BTreeMap<String, usize>,
    skipped_channels: BTreeMap<String, usize>,
    /// Paths that batten wrote as several primitives or channels (one per subpath), by the
    /// `extras.batten.path` id: where they are in `doc.paths`, and each subpath's position.
    groups: Vec<(u64, usize)>,
    order: Vec<Vec<u64>>,
}

/// The batten record in an object's `extras`, if there is one.
fn batten_extras(extras: &json::Extras) -> Option<Value> {
    let raw = extras.as_ref()?;
    let mut v: Value = serde_json::from_str(raw.get()).ok()?;
    v.get_mut(EXTRAS_KEY).map(Value::take)
}

fn percent_decode(s: &str) -> Option<Vec<u8>> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Some(out)
}

impl<'a> Reader<'a> {
    fn warn(&mut self, message: String) {
        self.doc.warnings.push(Warning {
            line: None,
            message,
        });
    }

    /// Puts back the B-splines that batten's writer recorded in a node's extras
    /// (`bsplines`: segment, piece range, degree, knots, points, weights) in place of the
    /// cubic pieces that approximate them, merging the pieces' key times. An entry that does
    /// not fit the animation (wrong range, a B-spline the checked constructor refuses, or one
    /// whose ends are not where the pieces' are) is passed over with a warning and the
    /// pieces are kept.
    fn restore_bsplines(
        &mut self,
        list: &Value,
        to_world: &DMat4,
        segments: &mut Vec<Segment>,
        times: &mut Vec<f64>,
        sjp: &str,
    ) {
        let Some(list) = list.as_array() else {
            return;
        };
        // Last first, so that earlier piece ranges stay valid.
        let mut entries: Vec<(usize, usize, crate::bspline::BSpline<DVec3>)> = Vec::new();
        for (k, e) in list.iter().enumerate() {
            let range = e
                .get("pieces")
                .and_then(|r| serde_json::from_value::<[usize; 2]>(r.clone()).ok());
            let degree = e.get("degree").and_then(Value::as_u64);
            let knots = e
                .get("knots")
                .and_then(|r| serde_json::from_value::<Vec<f64>>(r.clone()).ok());
            let points = e
                .get("points")
                .and_then(|r| serde_json::from_value::<Vec<[f64; 3]>>(r.clone()).ok());
            let weights = e
                .get("weights")
                .and_then(|r| serde_json::from_value::<Option<Vec<f64>>>(r.clone()).ok());
            let why = match (range, degree, knots, points, weights) {
                (Some([first, count]), Some(p), Some(knots), Some(points), Some(weights))
                    if count > 0
                        && first
                            .checked_add(count)
                            .is_some_and(|e| e <= segments.len()) =>
                {
                    let pts = points
                        .iter()
                        .map(|a| to_world.transform_point3(DVec3::from_array(*a)))
                        .collect();
                    match crate::bspline::BSpline::new(p as usize, knots, pts, weights) {
                        Ok(b) => {
                            let size = b.hull_size().max(f64::MIN_POSITIVE);
                            let (lo, hi) = b.domain();
                            let (s, t) =
                                (segments[first].start(), segments[first + count - 1].end());
                            // The pieces are f32 approximations of the B-spline.
                            if b.eval(lo).distance(s) <= 1e-5 * size
                                && b.eval(hi).distance(t) <= 1e-5 * size
                            {
                                entries.push((first, count, b));
                                continue;
                            }
                            "its ends are not where the animation's pieces are".to_string()
                        }
                        Err(e) => e.to_string(),
                    }
                }
                _ => {
                    "its piece range, degree, knots, points or weights are missing or out of range"
                        .to_string()
                }
            };
            self.warn(format!("{sjp}: extras bsplines[{k}] passed over: {why}"));
        }
        entries.sort_by_key(|e| std::cmp::Reverse(e.0));
        let mut last_start = usize::MAX;
        for (first, count, b) in entries {
            if first + count > last_start {
                continue; // overlapping ranges: keep the later one
            }
            last_start = first;
            segments.splice(first..first + count, [Segment::BSpline(b)]);
            times.drain(first + 1..first + count);
        }
    }

    /// The position of a subpath within the path batten wrote it from.
    fn order_key(&self, extras: &Option<Value>) -> u64 {
        extras
            .as_ref()
            .and_then(|e| e.get("subpath"))
            .and_then(Value::as_u64)
            .unwrap_or(u64::MAX)
    }

    /// Appends the subpaths to the path they were written from, if batten wrote them as
    /// part of a path already read; false otherwise.
    fn regroup(&mut self, extras: &Option<Value>, subs: Vec<Subpath>) -> bool {
        let group = extras
            .as_ref()
            .and_then(|e| e.get("path"))
            .and_then(Value::as_u64);
        let Some(&(_, at)) = group.and_then(|g| self.groups.iter().find(|(id, _)| *id == g)) else {
            return false;
        };
        let key = self.order_key(extras);
        for s in subs {
            self.doc.paths[at].subpaths.push(s);
            self.order[at].push(key);
        }
        true
    }

    fn push_path(&mut self, extras: &Option<Value>, path: Path) {
        if let Some(g) = extras
            .as_ref()
            .and_then(|e| e.get("path"))
            .and_then(Value::as_u64)
        {
            self.groups.push((g, self.doc.paths.len()));
        }
        self.order
            .push(vec![self.order_key(extras); path.subpaths.len()]);
        self.doc.paths.push(path);
    }
}
fn display_name(node: Option<&str>, mesh: Option<&str>, p: usize, prims: usize) -> Option<String> {
    let base = match (node, mesh) {
        (Some(n), Some(m)) if n != m => Some(format!("{n}/{m}")),
        (n, m) => n.or(m).map(str::to_string),
    }?;
    Some(if prims > 1 {
        format!("{base}#{p}")
    } else {
        base
    })
}

const POLYLINE: CurveSource = CurveSource {
    kind: CurveKind::Polyline,
    degree: 1,
    rational: false,
};

/// The source kind (batten's record, else `default`) and the recorded metadata.
fn describe(path: &mut Path, extras: &Option<Value>, default: CurveSource) {
    path.source = Some(match extras {
        Some(e) if e.get("source").is_some() => source_from_json(&e["source"]),
        _ => default,
    });
    if let Some(e) = extras {
        apply_metadata(path, e);
    }
}

fn batten_name(extras: &Option<Value>) -> Option<String> {
    extras.as_ref()?.get("name")?.as_str().map(str::to_string)
}

fn apply_metadata(path: &mut Path, e: &Value) {
    if let Some(m) = e.get("metadata").and_then(Value::as_array) {
        for kv in m {
            if let (Some(k), Some(v)) = (
                kv.get(0).and_then(Value::as_str),
                kv.get(1).and_then(Value::as_str),
            ) {
                path.metadata.push((k.to_string(), v.to_string()));
            }
        }
    }
}

/// The curve type batten recorded, as written by `write::source_json`.
pub(crate) fn source_from_json(v: &Value) -> CurveSource {
    let degree = v.get("degree").and_then(Value::as_u64).unwrap_or(3) as usize;
    let rational = v.get("rational").and_then(Value::as_bool).unwrap_or(false);
    let floats = |key: &str| -> Vec<f64> {
        v.get(key)
            .and_then(Value::as_array)
            .map(|a| a.iter().filter_map(Value::as_f64).collect())
            .unwrap_or_default()
    };
    let kind = match v.get("kind").and_then(Value::as_str).unwrap_or("") {
        "polyline" => CurveKind::Polyline,
        "catmull-rom" => CurveKind::CatmullRom,
        "taylor" => CurveKind::Taylor,
        "hermite" => CurveKind::Hermite,
        "bmatrix" => CurveKind::BasisMatrix {
            matrix: floats("matrix"),
            step: v.get("step").and_then(Value::as_u64).unwrap_or(1) as usize,
        },
        "bspline" => CurveKind::BSpline,
        _ => CurveKind::Bezier,
    };
    CurveSource {
        kind,
        degree,
        rational,
    }
}

/// Required extensions that change nothing this reader reads (materials, textures,
/// lights); KHR_mesh_quantization's integer positions are read as its specification says.
const HARMLESS_EXTENSIONS: [&str; 4] = [
    "KHR_materials_",
    "KHR_texture_",
    "KHR_lights_punctual",
    "KHR_mesh_quantization",
];

/// Checks every index the reader follows, so that no lookup can fail afterwards.
///
/// Done here rather than by gltf-json's `Validate`: in gltf-json 1.4.1 that validation
/// itself indexes out of bounds (and panics) on a POSITION attribute that names a missing
/// accessor.
fn check_indices(root: &json::Root) -> Result<(), Error> {
    let check = |i: usize, len: usize, what: &str, jp: String| -> Result<(), Error> {
        if i < len {
            Ok(())
        } else {
            Err(invalid(
                jp,
                format!("refers to {what} {i}, but there are {len}"),
            ))
        }
    };
    for (k, e) in root.extensions_required.iter().enumerate() {
        if !HARMLESS_EXTENSIONS.iter().any(|h| e.starts_with(h)) {
            return Err(invalid(
                format!("extensionsRequired[{k}]"),
                format!("{e:?} is required, and batten does not support it"),
            ));
        }
    }
    let (na, nv, nb, nn, nm) = (
        root.accessors.len(),
        root.buffer_views.len(),
        root.buffers.len(),
        root.nodes.len(),
        root.meshes.len(),
    );
    if let Some(s) = root.scene {
        check(s.value(), root.scenes.len(), "scene", "scene".into())?;
    }
    for (i, s) in root.scenes.iter().enumerate() {
        for (k, n) in s.nodes.iter().enumerate() {
            check(n.value(), nn, "node", format!("scenes[{i}].nodes[{k}]"))?;
        }
    }
    for (i, n) in root.nodes.iter().enumerate() {
        for (k, c) in n.children.iter().flatten().enumerate() {
            check(c.value(), nn, "node", format!("nodes[{i}].children[{k}]"))?;
        }
        if let Some(m) = n.mesh {
            check(m.value(), nm, "mesh", format!("nodes[{i}].mesh"))?;
        }
    }
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let pjp = format!("meshes[{m}].primitives[{p}]");
            for (sem, a) in &prim.attributes {
                let name = match sem {
                    Checked::Valid(s) => s.to_string(),
                    Checked::Invalid => "?".into(),
                };
                check(
                    a.value(),
                    na,
                    "accessor",
                    format!("{pjp}.attributes.{name}"),
                )?;
            }
            if let Some(a) = prim.indices {
                check(a.value(), na, "accessor", format!("{pjp}.indices"))?;
            }
        }
    }
    for (a, anim) in root.animations.iter().enumerate() {
        for (c, ch) in anim.channels.iter().enumerate() {
            let cjp = format!("animations[{a}].channels[{c}]");
            check(
                ch.sampler.value(),
                anim.samplers.len(),
                "sampler",
                format!("{cjp}.sampler"),
            )?;
            check(
                ch.target.node.value(),
                nn,
                "node",
                format!("{cjp}.target.node"),
            )?;
        }
        for (s, sm) in anim.samplers.iter().enumerate() {
            let sjp = format!("animations[{a}].samplers[{s}]");
            check(sm.input.value(), na, "accessor", format!("{sjp}.input"))?;
            check(sm.output.value(), na, "accessor", format!("{sjp}.output"))?;
        }
    }
    for (i, acc) in root.accessors.iter().enumerate() {
        if let Some(v) = acc.buffer_view {
            check(
                v.value(),
                nv,
                "bufferView",
                format!("accessors[{i}].bufferView"),
            )?;
        }
        if let Some(sp) = &acc.sparse {
            let v = sp.indices.buffer_view.value();
            check(
                v,
                nv,
                "bufferView",
                format!("accessors[{i}].sparse.indices.bufferView"),
            )?;
            let v = sp.values.buffer_view.value();
            check(
                v,
                nv,
                "bufferView",
                format!("accessors[{i}].sparse.values.bufferView"),
            )?;
        }
    }
    for (i, v) in root.buffer_views.iter().enumerate() {
        check(
            v.buffer.value(),
            nb,
            "buffer",
            format!("bufferViews[{i}].buffer"),
        )?;
    }
    Ok(())
}
