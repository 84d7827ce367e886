//! The glTF reader: JSON through `gltf-json` (deserialization and index validation), every
//! byte range checked here before it is read.

use super::{EXTRAS_KEY, glb};
use crate::bezier::Bezier;
use crate::io::{Document, Error, Warning};
use crate::path::{CurveKind, CurveSource, Path, Segment, Subpath};
use glam::{DMat4, DQuat, DVec3};
use gltf_json as json;
use json::accessor::{ComponentType, Type};
use json::animation::{Interpolation, Property};
use json::mesh::{Mode, Semantic};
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

    /// The bytes of buffer `i`, exactly `byteLength` long.
    fn buffer(&mut self, i: usize) -> Result<std::rc::Rc<Vec<u8>>, Error> {
        if let Some(b) = &self.buffers[i] {
            return Ok(b.clone());
        }
        let jp = format!("buffers[{i}]");
        let buf = &self.root.buffers[i];
        let declared = buf.byte_length.0;
        let mut data = match &buf.uri {
            None => {
                if i != 0 {
                    return Err(invalid(
                        jp,
                        "only the first buffer may be the GLB BIN chunk (it has no uri)",
                    ));
                }
                self.bin
                    .ok_or_else(|| invalid(&jp, "no uri and no GLB BIN chunk to stand for it"))?
                    .to_vec()
            }
            Some(uri) if uri.starts_with("data:") => {
                let (head, payload) = uri
                    .split_once(',')
                    .ok_or_else(|| invalid(&jp, "data URI without a comma"))?;
                if !head.ends_with(";base64") {
                    return Err(invalid(&jp, "data URI is not base64-encoded"));
                }
                // Decoded size is at most 3/4 of the text: no allocation beyond the input.
                use base64::Engine;
                base64::engine::general_purpose::STANDARD
                    .decode(payload.trim_end())
                    .map_err(|e| invalid(&jp, format!("data URI: {e}")))?
            }
            Some(uri) => self.external(&jp, uri)?,
        };
        if (data.len() as u64) < declared {
            return Err(invalid(
                format!("{jp}.byteLength"),
                format!("is {declared}, but the data holds {} bytes", data.len()),
            ));
        }
        data.truncate(declared as usize);
        let rc = std::rc::Rc::new(data);
        self.buffers[i] = Some(rc.clone());
        Ok(rc)
    }

    fn external(&self, jp: &str, uri: &str) -> Result<Vec<u8>, Error> {
        let Some(dir) = &self.opts.base_dir else {
            return Err(invalid(
                jp,
                format!("external buffer {uri:?} and no directory to look it up in"),
            ));
        };
        let decoded = percent_decode(uri)
            .and_then(|b| String::from_utf8(b).ok())
            .ok_or_else(|| invalid(jp, format!("bad percent-encoding in uri {uri:?}")))?;
        let rel = std::path::Path::new(&decoded);
        // Only plain relative paths below the file's directory: a file from a stranger must
        // not make us read /etc/passwd or ../../secret.
        let plain = rel
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        if decoded.contains(':') || !plain {
            return Err(invalid(
                jp,
                format!("uri {uri:?}: only relative paths below the glTF file are read"),
            ));
        }
        read_limited(&dir.join(rel)).map_err(|e| match e {
            Error::Io(io) => invalid(jp, format!("cannot read {uri:?}: {io}")),
            other => other,
        })
    }

    /// Reads accessor `index` as `f64` components, checking its type and every byte range.
    fn floats(
        &mut self,
        index: usize,
        want: &[Type],
        jp: &str,
    ) -> Result<(Vec<f64>, usize), Error> {
        let acc = &self.root.accessors[index];
        let ajp = format!("accessors[{index}]");
        let (Checked::Valid(ty), Checked::Valid(ct)) = (&acc.type_, &acc.component_type) else {
            return Err(invalid(ajp, "invalid type or componentType"));
        };
        if !want.contains(ty) {
            return Err(invalid(
                format!("{ajp}.type"),
                format!("is {ty:?}; {jp} needs {want:?}"),
            ));
        }
        let comps = ty.multiplicity();
        let ct = ct.0;
        let normalized = acc.normalized;
        let raw = self.elements(index, comps, ct)?;
        let size = ct.size();
        let mut out = Vec::with_capacity(raw.len() / size);
        for c in raw.chunks_exact(size) {
            let v = match ct {
                ComponentType::F32 => f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64,
                ComponentType::U8 if normalized => c[0] as f64 / 255.0,
                ComponentType::I8 if normalized => (c[0] as i8 as f64 / 127.0).max(-1.0),
                ComponentType::U16 if normalized => {
                    u16::from_le_bytes([c[0], c[1]]) as f64 / 65535.0
                }
                ComponentType::I16 if normalized => {
                    (i16::from_le_bytes([c[0], c[1]]) as f64 / 32767.0).max(-1.0)
                }
                ComponentType::U8 => c[0] as f64,
                ComponentType::I8 => c[0] as i8 as f64,
                ComponentType::U16 => u16::from_le_bytes([c[0], c[1]]) as f64,
                ComponentType::I16 => i16::from_le_bytes([c[0], c[1]]) as f64,
                ComponentType::U32 => u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64,
            };
            if !v.is_finite() {
                let k = out.len();
                return Err(invalid(
                    ajp,
                    format!(
                        "element {} component {} is {v}: positions and times must be finite",
                        k / comps,
                        k % comps
                    ),
                ));
            }
            out.push(v);
        }
        Ok((out, comps))
    }

    /// Reads accessor `index` as indices (unsigned 8, 16 or 32 bits).
    fn indices(&mut self, index: usize) -> Result<Vec<u32>, Error> {
        let acc = &self.root.accessors[index];
        let ajp = format!("accessors[{index}]");
        let (Checked::Valid(ty), Checked::Valid(ct)) = (&acc.type_, &acc.component_type) else {
            return Err(invalid(ajp, "invalid type or componentType"));
        };
        let ct = ct.0;
        if *ty != Type::Scalar
            || !matches!(
                ct,
                ComponentType::U8 | ComponentType::U16 | ComponentType::U32
            )
        {
            return Err(invalid(
                ajp,
                format!("indices must be SCALAR unsigned integers, found {ty:?} {ct:?}"),
            ));
        }
        let raw = self.elements(index, 1, ct)?;
        Ok(match ct {
            ComponentType::U8 => raw.iter().map(|&b| b as u32).collect(),
            ComponentType::U16 => raw
                .chunks_exact(2)
                .map(|c| u16::from_le_bytes([c[0], c[1]]) as u32)
                .collect(),
            _ => raw
                .chunks_exact(4)
                .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        })
    }

    /// The bytes of every element of an accessor, tightly packed (stride removed), with
    /// sparse substitutions applied.
    fn elements(
        &mut self,
        index: usize,
        comps: usize,
        ct: ComponentType,
    ) -> Result<Vec<u8>, Error> {
        let acc = &self.root.accessors[index];
        let ajp = format!("accessors[{index}]");
        let count = acc.count.0;
        let elem = (comps * ct.size()) as u64;
        if count == 0 {
            return Err(invalid(format!("{ajp}.count"), "is 0; the minimum is 1"));
        }
        let mut out = match acc.buffer_view {
            None => {
                if count.saturating_mul(comps as u64) > MAX_ZERO_FILLED {
                    return Err(invalid(
                        format!("{ajp}.count"),
                        format!(
                            "is {count} with no bufferView: over the limit of {MAX_ZERO_FILLED} zero-filled components"
                        ),
                    ));
                }
                vec![0u8; (count * elem) as usize]
            }
            Some(view) => {
                let offset = acc.byte_offset.map_or(0, |o| o.0);
                self.view_range(view.value(), offset, count, elem, &ajp)?
            }
        };
        if let Some(sparse) = &acc.sparse {
            let sjp = format!("{ajp}.sparse");
            let n = sparse.count.0;
            if n > count {
                return Err(invalid(
                    format!("{sjp}.count"),
                    format!("is {n}, more than the accessor's {count} elements"),
                ));
            }
            let Checked::Valid(ict) = sparse.indices.component_type else {
                return Err(invalid(format!("{sjp}.indices.componentType"), "invalid"));
            };
            let isize_ = ict.0.size() as u64;
            let idx = self.view_range(
                sparse.indices.buffer_view.value(),
                sparse.indices.byte_offset.0,
                n,
                isize_,
                &format!("{sjp}.indices"),
            )?;
            let vals = self.view_range(
                sparse.values.buffer_view.value(),
                sparse.values.byte_offset.0,
                n,
                elem,
                &format!("{sjp}.values"),
            )?;
            let mut last = None;
            for (k, (i, v)) in idx
                .chunks_exact(isize_ as usize)
                .zip(vals.chunks_exact(elem as usize))
                .enumerate()
            {
                let i = match i.len() {
                    1 => i[0] as u64,
                    2 => u16::from_le_bytes([i[0], i[1]]) as u64,
                    _ => u32::from_le_bytes([i[0], i[1], i[2], i[3]]) as u64,
                };
                if i >= count || last.is_some_and(|l| i <= l) {
                    return Err(invalid(
                        format!("{sjp}.indices"),
                        format!(
                            "index {k} is {i}: sparse indices must increase strictly and stay below {count}"
                        ),
                    ));
                }
                last = Some(i);
                let at = (i * elem) as usize;
                out[at..at + elem as usize].copy_from_slice(v);
            }
        }
        Ok(out)
    }

    /// `count` elements of `elem` bytes from buffer view `view`, starting `offset` bytes in,
    /// at the view's stride; every range checked with overflow-free arithmetic.
    fn view_range(
        &mut self,
        view: usize,
        offset: u64,
        count: u64,
        elem: u64,
        jp: &str,
    ) -> Result<Vec<u8>, Error> {
        let vjp = format!("bufferViews[{view}]");
        let v = &self.root.buffer_views[view];
        let stride = v.byte_stride.map_or(elem, |s| s.0 as u64);
        if stride < elem {
            return Err(invalid(
                format!("{vjp}.byteStride"),
                format!("is {stride}, less than the {elem}-byte element of {jp}"),
            ));
        }
        let v_off = v.byte_offset.map_or(0, |o| o.0);
        let v_len = v.byte_length.0;
        let buffer_index = v.buffer.value();
        let need = (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(elem))
            .and_then(|x| x.checked_add(offset));
        match need {
            Some(n) if n <= v_len => {}
            _ => {
                return Err(invalid(
                    jp,
                    format!(
                        "{count} elements of {elem} bytes at stride {stride} from offset {offset} do not fit in {vjp} ({v_len} bytes)"
                    ),
                ));
            }
        }
        let buf = self.buffer(buffer_index)?;
        let end = v_off.checked_add(v_len).filter(|&e| e <= buf.len() as u64);
        if end.is_none() {
            return Err(invalid(
                vjp,
                format!(
                    "bytes {v_off}..{v_off}+{v_len} lie outside buffers[{buffer_index}] ({} bytes)",
                    buf.len()
                ),
            ));
        }
        let base = (v_off + offset) as usize;
        let (stride, elem) = (stride as usize, elem as usize);
        let mut out = Vec::with_capacity(count as usize * elem);
        for k in 0..count as usize {
            let at = base + k * stride;
            out.extend_from_slice(&buf[at..at + elem]);
        }
        Ok(out)
    }

    fn local_matrix(node: &json::scene::Node) -> DMat4 {
        if let Some(m) = node.matrix {
            DMat4::from_cols_array(&m.map(|x| x as f64))
        } else {
            let t = node.translation.unwrap_or([0.0; 3]).map(|x| x as f64);
            let r = node
                .rotation
                .map_or([0.0, 0.0, 0.0, 1.0], |q| q.0)
                .map(|x| x as f64);
            let s = node.scale.unwrap_or([1.0; 3]).map(|x| x as f64);
            DMat4::from_scale_rotation_translation(
                DVec3::from(s),
                DQuat::from_array(r).normalize(),
                DVec3::from(t),
            )
        }
    }

    /// Parent of every node, checking that no node has two parents.
    fn parents(&self) -> Result<Vec<Option<usize>>, Error> {
        let mut parent = vec![None; self.root.nodes.len()];
        for (i, n) in self.root.nodes.iter().enumerate() {
            for (k, c) in n.children.iter().flatten().enumerate() {
                let c = c.value();
                if parent[c].is_some() || c == i {
                    return Err(invalid(
                        format!("nodes[{i}].children[{k}]"),
                        format!(
                            "node {c} already has a parent: the node hierarchy must be a forest"
                        ),
                    ));
                }
                parent[c] = Some(i);
            }
        }
        Ok(parent)
    }

    /// The world matrix of every node (static pose), failing on a cycle.
    fn world_matrices(&self, parent: &[Option<usize>]) -> Result<Vec<DMat4>, Error> {
        let n = parent.len();
        let mut world: Vec<Option<DMat4>> = vec![None; n];
        for start in 0..n {
            let mut chain = vec![start];
            let mut cur = start;
            while let Some(p) = parent[cur] {
                if world[p].is_some() {
                    break;
                }
                if chain.len() > n {
                    return Err(invalid(
                        format!("nodes[{start}]"),
                        "the node hierarchy has a cycle",
                    ));
                }
                chain.push(p);
                cur = p;
            }
            for &c in chain.iter().rev() {
                if world[c].is_none() {
                    let base = parent[c].and_then(|p| world[p]).unwrap_or(DMat4::IDENTITY);
                    world[c] = Some(base * Self::local_matrix(&self.root.nodes[c]));
                }
            }
        }
        Ok(world
            .into_iter()
            .map(|m| m.unwrap_or(DMat4::IDENTITY))
            .collect())
    }

    /// The nodes drawn: those of the default scene (or the first), or every root node when
    /// there is no scene.
    fn drawn_nodes(&self, parent: &[Option<usize>]) -> Vec<usize> {
        let roots: Vec<usize> = match self.root.scene.map(|s| s.value()).or((!self
            .root
            .scenes
            .is_empty())
        .then_some(0))
        {
            Some(s) => self.root.scenes[s]
                .nodes
                .iter()
                .map(|n| n.value())
                .collect(),
            None => (0..parent.len()).filter(|&i| parent[i].is_none()).collect(),
        };
        let mut out = Vec::new();
        let mut seen = vec![false; parent.len()];
        let mut stack: Vec<usize> = roots.into_iter().rev().collect();
        while let Some(n) = stack.pop() {
            if std::mem::replace(&mut seen[n], true) {
                continue;
            }
            out.push(n);
            for c in self.root.nodes[n].children.iter().flatten().rev() {
                stack.push(c.value());
            }
        }
        out
    }

    fn meshes(&mut self) -> Result<(), Error> {
        let parent = self.parents()?;
        let world = self.world_matrices(&parent)?;
        for n in self.drawn_nodes(&parent) {
            let node = &self.root.nodes[n];
            let Some(mesh_index) = node.mesh.map(|m| m.value()) else {
                continue;
            };
            let mesh = &self.root.meshes[mesh_index];
            for (p, prim) in mesh.primitives.iter().enumerate() {
                let pjp = format!("meshes[{mesh_index}].primitives[{p}]");
                let Checked::Valid(mode) = prim.mode else {
                    return Err(invalid(format!("{pjp}.mode"), "invalid mode"));
                };
                if !matches!(mode, Mode::Lines | Mode::LineStrip | Mode::LineLoop) {
                    let skipped = self.skipped_modes.entry(format!("{mode:?}")).or_insert(0);
                    *skipped += 1;
                    continue;
                }
                let extras = batten_extras(&prim.extras);
                if !self.opts.previews
                    && extras.as_ref().is_some_and(|e| e.get("preview").is_some())
                {
                    continue;
                }
                match self.line_primitive(n, mesh_index, p, mode, world[n], extras) {
                    // Lenient: a primitive that breaks a rule is passed over.
                    Err(Error::Invalid { json_path, message }) if !self.opts.strict => {
                        self.warn(format!("{json_path}: {message}; {pjp} passed over"));
                    }
                    r => r?,
                }
            }
        }
        Ok(())
    }

    fn line_primitive(
        &mut self,
        node_index: usize,
        mesh_index: usize,
        p: usize,
        mode: Mode,
        world: DMat4,
        extras: Option<Value>,
    ) -> Result<(), Error> {
        let root = self.root;
        let prim = &root.meshes[mesh_index].primitives[p];
        let pjp = format!("meshes[{mesh_index}].primitives[{p}]");
        let Some(pos) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
            return Err(invalid(
                format!("{pjp}.attributes"),
                "no POSITION attribute",
            ));
        };
        let (coords, _) = self.floats(
            pos.value(),
            &[Type::Vec3],
            &format!("{pjp}.attributes.POSITION"),
        )?;
        let points: Vec<DVec3> = coords
            .chunks_exact(3)
            .map(|c| world.transform_point3(DVec3::new(c[0], c[1], c[2])))
            .collect();
        let indices: Vec<u32> = match prim.indices {
            Some(i) => {
                let idx = self.indices(i.value())?;
                if let Some((k, &bad)) = idx
                    .iter()
                    .enumerate()
                    .find(|(_, i)| **i as usize >= points.len())
                {
                    return Err(invalid(
                        format!("{pjp}.indices"),
                        format!(
                            "index {k} is {bad}, but POSITION has {} vertices",
                            points.len()
                        ),
                    ));
                }
                idx
            }
            None => (0..points.len() as u32).collect(),
        };
        let need = |n: usize, what: &str| -> Result<(), Error> {
            if indices.len() < n {
                Err(invalid(
                    format!(
                        "{pjp}.{}",
                        if prim.indices.is_some() {
                            "indices"
                        } else {
                            "attributes.POSITION"
                        }
                    ),
                    format!(
                        "{what} needs at least {n} vertices, found {}",
                        indices.len()
                    ),
                ))
            } else {
                Ok(())
            }
        };
        let line = |a: u32, b: u32| Segment::Line([points[a as usize], points[b as usize]]);
        let mut subpaths = Vec::new();
        match mode {
            Mode::LineStrip => {
                need(2, "LINE_STRIP")?;
                let segs = indices.windows(2).map(|w| line(w[0], w[1])).collect();
                subpaths.push(Subpath::new(segs, false));
            }
            Mode::LineLoop => {
                need(2, "LINE_LOOP")?;
                let mut segs: Vec<Segment> = indices.windows(2).map(|w| line(w[0], w[1])).collect();
                segs.push(line(indices[indices.len() - 1], indices[0]));
                subpaths.push(Subpath::new(segs, true));
            }
            _ => {
                need(2, "LINES")?;
                if indices.len() % 2 == 1 {
                    self.warn(format!(
                        "{pjp}: LINES with an odd vertex count; the last vertex is passed over"
                    ));
                }
                // Consecutive pairs that share a vertex (the same position: unindexed LINES
                // repeat it) chain into one polyline; a chain back to its start is closed.
                let at = |i: u32| points[i as usize];
                let mut chain: Vec<u32> = Vec::new();
                let flush = |chain: &mut Vec<u32>, subpaths: &mut Vec<Subpath>| {
                    if chain.len() >= 2 {
                        let closed = chain.len() > 2 && at(chain[0]) == at(chain[chain.len() - 1]);
                        let segs = chain.windows(2).map(|w| line(w[0], w[1])).collect();
                        subpaths.push(Subpath::new(segs, closed));
                    }
                    chain.clear();
                };
                for pair in indices.chunks_exact(2) {
                    let closed_chain =
                        chain.len() > 2 && at(chain[0]) == at(chain[chain.len() - 1]);
                    if chain.last().map(|&l| at(l)) != Some(at(pair[0])) || closed_chain {
                        flush(&mut chain, &mut subpaths);
                        chain.push(pair[0]);
                    }
                    chain.push(pair[1]);
                }
                flush(&mut chain, &mut subpaths);
            }
        }
        // A closed subpath that batten wrote as a LINE_STRIP (it does not end where it
        // starts, or has only two vertices) says so in extras.
        if extras
            .as_ref()
            .and_then(|e| e.get("closed"))
            .and_then(Value::as_bool)
            == Some(true)
        {
            subpaths.iter_mut().for_each(|s| s.closed = true);
        }
        if self.regroup(&extras, subpaths.clone()) {
            return Ok(());
        }
        let node = &root.nodes[node_index];
        let mesh = &root.meshes[mesh_index];
        let mut path = Path::new(subpaths);
        path.name = batten_name(&extras).or_else(|| {
            display_name(
                node.name.as_deref(),
                mesh.name.as_deref(),
                p,
                mesh.primitives.len(),
            )
        });
        describe(&mut path, &extras, POLYLINE);
        path.metadata
            .push(("gltf.node".into(), node_index.to_string()));
        path.metadata
            .push(("gltf.mesh".into(), mesh_index.to_string()));
        self.push_path(&extras, path);
        Ok(())
    }

    fn animations(&mut self) -> Result<(), Error> {
        let root = self.root;
        let parent = self.parents()?;
        let world = self.world_matrices(&parent)?;
        for (a, anim) in root.animations.iter().enumerate() {
            for c in 0..anim.channels.len() {
                match self.channel(a, c, &parent, &world) {
                    // Lenient: a channel that breaks a rule is passed over, the others read.
                    Err(Error::Invalid { json_path, message }) if !self.opts.strict => {
                        self.warn(format!(
                            "{json_path}: {message}; animations[{a}].channels[{c}] passed over"
                        ));
                    }
                    r => r?,
                }
            }
        }
        Ok(())
    }

    /// One animation channel (`animations[a].channels[c]`): a translation path, or
    /// nothing for other targets and single keys.
    fn channel(
        &mut self,
        a: usize,
        c: usize,
        parent: &[Option<usize>],
        world: &[DMat4],
    ) -> Result<(), Error> {
        let root = self.root;
        let anim = &root.animations[a];
        let ch = &anim.channels[c];
        let cjp = format!("animations[{a}].channels[{c}]");
        let Checked::Valid(prop) = ch.target.path else {
            return Err(invalid(format!("{cjp}.target.path"), "invalid path"));
        };
        if prop != Property::Translation {
            let skipped = self
                .skipped_channels
                .entry(format!("{prop:?}"))
                .or_insert(0);
            *skipped += 1;
            return Ok(());
        }
        let s = ch.sampler.value();
        let sjp = format!("animations[{a}].samplers[{s}]");
        let Some(sampler) = anim.samplers.get(s) else {
            return Err(invalid(
                format!("{cjp}.sampler"),
                format!("no sampler {s} in this animation"),
            ));
        };
        let Checked::Valid(interp) = sampler.interpolation else {
            return Err(invalid(
                format!("{sjp}.interpolation"),
                "invalid interpolation",
            ));
        };
        let (times, _) = self.floats(
            sampler.input.value(),
            &[Type::Scalar],
            &format!("{sjp}.input"),
        )?;
        let (values, _) = self.floats(
            sampler.output.value(),
            &[Type::Vec3],
            &format!("{sjp}.output"),
        )?;
        if let Some(k) = (1..times.len()).find(|&k| !(times[k] > times[k - 1])) {
            return Err(invalid(
                format!("{sjp}.input"),
                format!(
                    "key times must increase strictly: key {k} is {} after {}",
                    times[k],
                    times[k - 1]
                ),
            ));
        }
        let keys = times.len();
        let per_key = if interp == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        if values.len() / 3 != per_key * keys {
            return Err(invalid(
                format!("{sjp}.output"),
                format!(
                    "{} values for {keys} keys; {interp:?} needs {}",
                    values.len() / 3,
                    per_key * keys
                ),
            ));
        }
        let node_index = ch.target.node.value();
        if keys < 2 {
            self.warn(format!(
                "{cjp}: a single key is a point, not a path; passed over"
            ));
            return Ok(());
        }
        let to_world = parent[node_index].map_or(DMat4::IDENTITY, |p| world[p]);
        let v = |k: usize| {
            to_world.transform_point3(DVec3::new(
                values[3 * k],
                values[3 * k + 1],
                values[3 * k + 2],
            ))
        };
        let tv = |k: usize| {
            to_world.transform_vector3(DVec3::new(
                values[3 * k],
                values[3 * k + 1],
                values[3 * k + 2],
            ))
        };
        let mut segments = Vec::with_capacity(keys - 1);
        let extras = batten_extras(&root.nodes[node_index].extras);
        let degrees: Vec<u64> = extras
            .as_ref()
            .and_then(|e| e.get("degrees"))
            .and_then(|d| serde_json::from_value(d.clone()).ok())
            .filter(|d: &Vec<u64>| d.len() == keys - 1)
            .unwrap_or_default();
        for k in 0..keys - 1 {
            let seg = match interp {
                Interpolation::CubicSpline => {
                    let td = times[k + 1] - times[k];
                    // (in-tangent, value, out-tangent) per key; b_k = 3 (P1 - P0) / t_d.
                    let p0 = v(3 * k + 1);
                    let p3 = v(3 * (k + 1) + 1);
                    let p1 = p0 + tv(3 * k + 2) * (td / 3.0);
                    let p2 = p3 - tv(3 * (k + 1)) * (td / 3.0);
                    match degrees.get(k) {
                        Some(1) => Segment::Line([p0, p3]),
                        Some(2) => Segment::Bezier(
                            Bezier::new(vec![p0, (p1 * 3.0 - p0) * 0.5, p3])
                                .map_err(|e| invalid(&sjp, e.to_string()))?,
                        ),
                        _ => Segment::Bezier(
                            Bezier::new(vec![p0, p1, p2, p3])
                                .map_err(|e| invalid(&sjp, e.to_string()))?,
                        ),
                    }
                }
                _ => Segment::Line([v(k), v(k + 1)]),
            };
            segments.push(seg);
        }
        if interp == Interpolation::Step {
            self.warn(format!(
                "{cjp}: STEP interpolation jumps from key to key; read as the polyline through its keys"
            ));
        }
        let mut times: Vec<f64> = times.to_vec();
        if let Some(list) = extras.as_ref().and_then(|e| e.get("bsplines")) {
            self.restore_bsplines(list, &to_world, &mut segments, &mut times, &sjp);
        }
        let closed = extras
            .as_ref()
            .and_then(|e| e.get("closed"))
            .and_then(Value::as_bool)
            .unwrap_or(false);
        let uniform = extras
            .as_ref()
            .and_then(|e| e.get("uniform"))
            .and_then(Value::as_bool)
            .unwrap_or(false);
        let offset = extras
            .as_ref()
            .and_then(|e| e.get("time_offset"))
            .and_then(Value::as_f64)
            .unwrap_or(0.0);
        let mut sub = Subpath::new(segments, closed);
        if !uniform {
            let knots: Vec<f64> = times.iter().map(|t| t + offset).collect();
            sub.set_knots(Some(knots))
                .map_err(|e| invalid(format!("{sjp}.input"), format!("{e}")))?;
        }
        if self.regroup(&extras, vec![sub.clone()]) {
            return Ok(());
        }
        let mut path = Path::new(vec![sub]);
        let node_name = root.nodes[node_index].name.as_deref();
        path.name = batten_name(&extras).or_else(|| match (anim.name.as_deref(), node_name) {
            (Some(a), Some(n)) => Some(format!("{a}/{n}")),
            (a, n) => a.or(n).map(str::to_string),
        });
        let kind = if interp == Interpolation::CubicSpline {
            CurveSource {
                kind: CurveKind::Hermite,
                degree: 3,
                rational: false,
            }
        } else {
            POLYLINE
        };
        describe(&mut path, &extras, kind);
        path.metadata.push(("gltf.animation".into(), a.to_string()));
        path.metadata
            .push(("gltf.node".into(), node_index.to_string()));
        path.metadata.push((
            "gltf.interpolation".into(),
            format!("{interp:?}").to_uppercase(),
        ));
        self.push_path(&extras, path);
        Ok(())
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

/// The curve type batten recorded, as written by `write::source_to_json`.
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
