//! The glTF writer: polylines as `LINE_STRIP` / `LINE_LOOP` meshes, curves as nodes with a
//! `CUBICSPLINE` translation animation plus a flattened preview, JSON through `gltf-json`.

use super::{EXTRAS_KEY, glb};
use crate::io::{Error, Frame, Unit, Warning};
use crate::path::{CurveKind, CurveSource, Path, Segment, Subpath};
use glam::DVec3;
use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::validation::{Checked, USize64};
use json::{Index, Root};
use serde_json::{Value, json as js};
use std::collections::BTreeMap;

/// How the binary data travels.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Layout {
    /// One `.glb` file: JSON chunk and BIN chunk.
    Binary,
    /// One `.gltf` file with the buffer as a base64 `data:` URI.
    Embedded,
    /// A `.gltf` file that refers to a separate buffer file by this (relative) URI.
    External {
        /// The buffer's URI as written in the JSON, e.g. `"curves.bin"`.
        bin_uri: String,
    },
}

/// How to write glTF.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct WriteOptions {
    /// Container layout.
    pub layout: Layout,
    /// How far approximations may move the curve, in model units: arcs, rational and
    /// higher-degree segments become cubics within it, and previews are flattened within it.
    pub tolerance: f64,
    /// Write a flattened `LINE_STRIP` beside each animated curve, so that viewers show it.
    pub preview: bool,
    /// Also write each closed planar path as a `TRIANGLES` mesh (even-odd fill), see
    /// [`crate::fill`].
    pub fill: bool,
}

crate::options::setters!(WriteOptions {
    with_layout => layout: Layout,
    with_tolerance => tolerance: f64,
    with_preview => preview: bool,
    with_fill => fill: bool,
});

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            layout: Layout::Binary,
            tolerance: 1e-3,
            preview: true,
            fill: false,
        }
    }
}

/// What [`write()`] produces: the main file, and for [`Layout::External`] the buffer file.
#[derive(Clone, Debug)]
pub struct Output {
    /// The `.glb` bytes or the `.gltf` JSON text.
    pub main: Vec<u8>,
    /// The separate buffer, for [`Layout::External`] (none when there is no binary data).
    pub bin: Option<Vec<u8>>,
    /// What the writer changed to make the file possible (tolerances raised to what f32
    /// can hold at a path's magnitude).
    pub warnings: Vec<Warning>,
}

/// Writes the paths as glTF in memory.
///
/// A subpath made only of lines and without knots becomes a `LINE_STRIP` (`LINE_LOOP` when
/// closed) primitive. Every other subpath becomes a node whose `translation` is animated:
/// with `LINEAR` interpolation for polylines with knots, `CUBICSPLINE` otherwise. Cubic
/// segments are exact up to f32 rounding (`b_k = 3 (P1 - P0) / t_d`,
/// `a_(k+1) = 3 (P3 - P2) / t_d`), lines and quadratics are raised to cubics exactly, and
/// arcs, rational and higher-degree segments are split into cubics within
/// [`WriteOptions::tolerance`]. Key times are the subpath's knots, or one second per
/// segment. The original curve type, the segment degrees, names and metadata are kept in
/// `extras.batten` so that [`super::read`] gives back what was written.
///
/// glTF is in metres (glTF 2.0 section 3.4): the paths are mapped from `frame` to the model
/// frame in metres (a unitless document is taken as metres), and the tolerance is in
/// metres too.
pub fn write(paths: &[Path], frame: &Frame, opts: &WriteOptions) -> Result<Output, Error> {
    let (paths, _) = frame.paths_in(paths, Unit::M);
    let paths = &*paths;
    if !(opts.tolerance > 0.0 && opts.tolerance.is_finite()) {
        return Err(Error::Unrepresentable {
            path: 0,
            message: format!(
                "tolerance must be positive and finite, got {}",
                opts.tolerance
            ),
        });
    }
    let mut w = Writer {
        root: Root {
            asset: json::Asset {
                version: "2.0".into(),
                generator: Some(format!("batten {}", env!("CARGO_PKG_VERSION"))),
                ..Default::default()
            },
            ..Default::default()
        },
        bin: Vec::new(),
        channels: Vec::new(),
        samplers: Vec::new(),
        scene_nodes: Vec::new(),
        warnings: Vec::new(),
    };
    for (i, path) in paths.iter().enumerate() {
        // glTF stores f32: a tolerance below its resolution at the path's magnitude (2 ulp)
        // buys nothing and, far from the origin, unbounded work. Raise it, and say so.
        let size = path
            .segments()
            .map(|s| {
                let (a, b) = crate::measure::bounds(s);
                a.abs().max(b.abs()).max_element()
            })
            .fold(0.0f64, f64::max);
        let floor = size * f64::from(f32::EPSILON) * 2.0;
        if opts.tolerance < floor {
            w.warnings.push(Warning {
                line: None,
                message: format!(
                    "path {i}: tolerance {} is below f32 resolution at its magnitude {size:e}; {floor:e} used",
                    opts.tolerance
                ),
            });
            let raised = WriteOptions {
                tolerance: floor,
                ..opts.clone()
            };
            w.path(i, path, &raised)?;
        } else {
            w.path(i, path, opts)?;
        }
    }
    w.finish(opts)
}

/// Writes the paths to a file: `.glb` as [`Layout::Binary`]; `.gltf` with
/// [`Layout::Embedded`] when `opts.layout` asks for it, otherwise with its buffer beside it
/// as `<stem>.bin`. The file is written in place; the command line writes atomically.
pub fn write_file(
    file: &std::path::Path,
    paths: &[Path],
    frame: &Frame,
    opts: &WriteOptions,
) -> Result<(), Error> {
    let ext = file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let mut opts = opts.clone();
    let bin_path = if ext.as_deref() == Some("glb") {
        opts.layout = Layout::Binary;
        None
    } else if opts.layout == Layout::Embedded {
        None
    } else {
        let bin = file.with_extension("bin");
        let name = bin
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| Error::Unrepresentable {
                path: 0,
                message: format!("{} has no usable file name for its buffer", file.display()),
            })?
            .to_string();
        opts.layout = Layout::External {
            bin_uri: name.replace('%', "%25").replace(' ', "%20"),
        };
        Some(bin)
    };
    let out = write(paths, frame, &opts)?;
    if let (Some(p), Some(b)) = (bin_path, &out.bin) {
        std::fs::write(p, b)?;
    }
    std::fs::write(file, &out.main)?;
    Ok(())
}

struct Writer {
    root: Root,
    bin: Vec<u8>,
    channels: Vec<json::animation::Channel>,
    samplers: Vec<json::animation::Sampler>,
    scene_nodes: Vec<Index<json::scene::Node>>,
    warnings: Vec<Warning>,
}

fn unrepresentable(path: usize, message: String) -> Error {
    Error::Unrepresentable { path, message }
}

fn to_f32(x: f64, path: usize, what: &str) -> Result<f32, Error> {
    let y = x as f32;
    if y.is_finite() {
        Ok(y)
    } else {
        Err(unrepresentable(
            path,
            format!("{what} {x} does not fit in the f32 that glTF stores"),
        ))
    }
}

fn extras(v: Value) -> json::Extras {
    serde_json::value::to_raw_value(&js!({ EXTRAS_KEY: v })).ok()
}

/// The curve type as batten records it in `extras` (read back by `read::source_from_json`).
pub(crate) fn source_to_json(s: &CurveSource) -> Value {
    let mut v = js!({ "degree": s.degree, "rational": s.rational });
    let kind = match &s.kind {
        CurveKind::Polyline => "polyline",
        CurveKind::Bezier => "bezier",
        CurveKind::CatmullRom => "catmull-rom",
        CurveKind::Taylor => "taylor",
        CurveKind::Hermite => "hermite",
        CurveKind::BasisMatrix { matrix, step } => {
            v["matrix"] = js!(matrix);
            v["step"] = js!(step);
            "bmatrix"
        }
        CurveKind::BSpline => "bspline",
    };
    v["kind"] = js!(kind);
    v
}

/// One cubic piece of the animation: control points, its share of the key interval, and
/// the degree it had (1, 2 or 3; 3 for approximations).
struct Piece {
    points: [DVec3; 4],
    degree: u64,
    /// The local parameter interval `[a, b]` of the source segment it covers.
    span: (f64, f64),
    segment: usize,
}

fn cubic_from(points: &[DVec3]) -> [DVec3; 4] {
    match points.len() {
        2 => {
            let d = (points[1] - points[0]) / 3.0;
            [points[0], points[0] + d, points[1] - d, points[1]]
        }
        3 => [
            points[0],
            points[0] + (points[1] - points[0]) * (2.0 / 3.0),
            points[2] + (points[1] - points[2]) * (2.0 / 3.0),
            points[2],
        ],
        _ => [points[0], points[1], points[2], points[3]],
    }
}

fn pieces_of(sub: &Subpath, tol: f64) -> Vec<Piece> {
    let mut out = Vec::new();
    for (i, seg) in sub.segments.iter().enumerate() {
        let whole = |points: [DVec3; 4], degree| Piece {
            points,
            degree,
            span: (0.0, 1.0),
            segment: i,
        };
        match seg {
            Segment::Line(p) => out.push(whole(cubic_from(p), 1)),
            Segment::Bezier(b) if b.degree() <= 3 => {
                out.push(whole(cubic_from(b.points()), b.degree().max(1) as u64))
            }
            _ => out.extend(crate::measure::cubic_pieces(seg, tol).into_iter().map(
                |(span, points)| Piece {
                    points,
                    degree: 3,
                    span,
                    segment: i,
                },
            )),
        }
    }
    out
}

impl Writer {
    /// Appends data to the buffer on a 4-byte boundary and makes a view of it.
    fn view(
        &mut self,
        bytes: &[u8],
        target: Option<json::buffer::Target>,
    ) -> Index<json::buffer::View> {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.root.push(json::buffer::View {
            buffer: Index::new(0),
            byte_length: USize64(bytes.len() as u64),
            byte_offset: Some(USize64(offset as u64)),
            byte_stride: None,
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: None,
        })
    }

    /// An f32 accessor of `SCALAR` or `VEC3` elements with exact min and max.
    fn accessor(
        &mut self,
        data: &[f32],
        ty: Type,
        target: Option<json::buffer::Target>,
    ) -> Index<json::Accessor> {
        let comps = ty.multiplicity();
        let mut min = vec![f32::INFINITY; comps];
        let mut max = vec![f32::NEG_INFINITY; comps];
        for e in data.chunks_exact(comps) {
            for k in 0..comps {
                min[k] = min[k].min(e[k]);
                max[k] = max[k].max(e[k]);
            }
        }
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64((data.len() / comps) as u64),
            component_type: Checked::Valid(GenericComponentType(ComponentType::F32)),
            extensions: None,
            extras: None,
            type_: Checked::Valid(ty),
            min: Some(js!(min)),
            max: Some(js!(max)),
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    fn positions(&mut self, pts: &[DVec3], path: usize) -> Result<Index<json::Accessor>, Error> {
        let mut data = Vec::with_capacity(pts.len() * 3);
        for p in pts {
            for x in p.to_array() {
                data.push(to_f32(x, path, "coordinate")?);
            }
        }
        Ok(self.accessor(&data, Type::Vec3, Some(json::buffer::Target::ArrayBuffer)))
    }

    fn mesh_node(
        &mut self,
        name: Option<String>,
        primitives: Vec<json::mesh::Primitive>,
    ) -> Index<json::scene::Node> {
        let mesh = self.root.push(json::Mesh {
            extensions: None,
            extras: None,
            name: name.clone(),
            primitives,
            weights: None,
        });
        let node = self.root.push(json::scene::Node {
            mesh: Some(mesh),
            name,
            ..Default::default()
        });
        self.scene_nodes.push(node);
        node
    }

    /// A primitive of the given mode over one POSITION accessor.
    fn primitive(
        &mut self,
        pos: Index<json::Accessor>,
        mode: json::mesh::Mode,
        extras: json::Extras,
    ) -> json::mesh::Primitive {
        let mut attributes = BTreeMap::new();
        attributes.insert(Checked::Valid(json::mesh::Semantic::Positions), pos);
        json::mesh::Primitive {
            attributes,
            extensions: None,
            extras,
            indices: None,
            material: None,
            mode: Checked::Valid(mode),
            targets: None,
        }
    }

    fn path(&mut self, pi: usize, path: &Path, opts: &WriteOptions) -> Result<(), Error> {
        let mut base = js!({ "path": pi });
        if let Some(n) = &path.name {
            base["name"] = js!(n);
        }
        let meta: Vec<[&str; 2]> = path
            .metadata
            .iter()
            .filter(|(k, _)| !k.starts_with("gltf."))
            .map(|(k, v)| [k.as_str(), v.as_str()])
            .collect();
        if !meta.is_empty() {
            base["metadata"] = js!(meta);
        }
        let mut lines = Vec::new();
        for (si, sub) in path.subpaths.iter().enumerate() {
            if sub.segments.is_empty() {
                continue;
            }
            let mut e = base.clone();
            e["subpath"] = js!(si);
            let all_lines = sub.segments.iter().all(|s| {
                matches!(s, Segment::Line(_)) || matches!(s, Segment::Bezier(b) if b.degree() == 1)
            });
            if all_lines && sub.knots().is_none() {
                let mut pts: Vec<DVec3> = Vec::with_capacity(sub.segments.len() + 1);
                pts.push(sub.segments[0].start());
                pts.extend(sub.segments.iter().map(Segment::end));
                let mode = if sub.closed && pts.len() > 2 && pts[0] == pts[pts.len() - 1] {
                    pts.pop();
                    json::mesh::Mode::LineLoop
                } else {
                    json::mesh::Mode::LineStrip
                };
                if sub.closed && mode == json::mesh::Mode::LineStrip {
                    e["closed"] = js!(true);
                }
                if let Some(s) = &path.source {
                    e["source"] = source_to_json(s);
                }
                let pos = self.positions(&pts, pi)?;
                lines.push(self.primitive(pos, mode, extras(e)));
            } else {
                self.animated(pi, sub, e, path, opts)?;
            }
        }
        if !lines.is_empty() {
            self.mesh_node(path.name.clone(), lines);
        }
        if opts.fill {
            if let Some(mesh) = crate::fill::fill_path(path, opts.tolerance)
                .ok()
                .filter(|m| !m.triangles.is_empty())
            {
                let pos = self.positions(&mesh.positions, pi)?;
                let idx: Vec<u8> = mesh
                    .triangles
                    .iter()
                    .flatten()
                    .flat_map(|i| i.to_le_bytes())
                    .collect();
                let view = self.view(&idx, Some(json::buffer::Target::ElementArrayBuffer));
                let indices = self.root.push(json::Accessor {
                    buffer_view: Some(view),
                    byte_offset: None,
                    count: USize64((mesh.triangles.len() * 3) as u64),
                    component_type: Checked::Valid(GenericComponentType(ComponentType::U32)),
                    extensions: None,
                    extras: None,
                    type_: Checked::Valid(Type::Scalar),
                    min: None,
                    max: None,
                    name: None,
                    normalized: false,
                    sparse: None,
                });
                let mut prim = self.primitive(
                    pos,
                    json::mesh::Mode::Triangles,
                    extras(js!({ "fill": pi })),
                );
                prim.indices = Some(indices);
                let name = path.name.as_ref().map(|n| format!("{n} fill"));
                self.mesh_node(name, vec![prim]);
            }
        }
        Ok(())
    }

    /// A subpath as an animated node (and its preview).
    fn animated(
        &mut self,
        pi: usize,
        sub: &Subpath,
        mut e: Value,
        path: &Path,
        opts: &WriteOptions,
    ) -> Result<(), Error> {
        let n = sub.segments.len();
        let mut knots: Vec<f64> = match sub.knots() {
            Some(k) => k.to_vec(),
            None => (0..=n).map(|i| i as f64).collect(),
        };
        if knots[0] < 0.0 {
            // glTF key times may not be negative: shift, and remember by how much.
            let k0 = knots[0];
            e["time_offset"] = js!(k0);
            knots.iter_mut().for_each(|k| *k -= k0);
        }
        if sub.closed {
            e["closed"] = js!(true);
        }
        if let Some(s) = &path.source {
            e["source"] = source_to_json(s);
        }
        let polyline = sub.polyline_points();
        let all_lines = polyline.is_some();
        let pieces = if all_lines {
            Vec::new()
        } else {
            pieces_of(sub, opts.tolerance)
        };
        if sub.knots().is_none() && (all_lines || pieces.len() == n) {
            e["uniform"] = js!(true);
        }
        // B-splines keep their degree, knots, weights and control points in extras, with
        // the range of animation pieces that approximate them, so that a reader gives back
        // the same B-spline.
        let splines: Vec<Value> = sub
            .segments
            .iter()
            .enumerate()
            .filter_map(|(i, seg)| match seg {
                Segment::BSpline(b) => {
                    let first = pieces.iter().position(|p| p.segment == i)?;
                    let count = pieces.iter().filter(|p| p.segment == i).count();
                    Some(js!({
                        "segment": i,
                        "pieces": [first, count],
                        "degree": b.degree(),
                        "knots": b.knots(),
                        "points": b.points().iter().map(|p| p.to_array()).collect::<Vec<_>>(),
                        "weights": b.weights(),
                    }))
                }
                _ => None,
            })
            .collect();
        if !splines.is_empty() {
            e["bsplines"] = js!(splines);
        }
        // Key times in f32, as a reader will see them; tangents are scaled by these
        // rounded intervals so that `P1 - P0 = b t_d / 3` holds for the stored numbers.
        let key_times: Vec<f64> = if all_lines {
            knots.clone()
        } else {
            let t_of = |seg: usize, s: f64| knots[seg] + (knots[seg + 1] - knots[seg]) * s;
            std::iter::once(t_of(pieces[0].segment, pieces[0].span.0))
                .chain(pieces.iter().map(|p| t_of(p.segment, p.span.1)))
                .collect()
        };
        let mut t32 = Vec::with_capacity(key_times.len());
        for (k, &t) in key_times.iter().enumerate() {
            let v = to_f32(t, pi, "key time")?;
            if k > 0 && !(v > t32[k - 1]) {
                return Err(unrepresentable(
                    pi,
                    format!(
                        "key times {} and {t} are equal in f32: glTF needs them strictly increasing",
                        key_times[k - 1]
                    ),
                ));
            }
            t32.push(v);
        }
        let (values, interpolation) = if let Some(pts) = polyline {
            (pts, json::animation::Interpolation::Linear)
        } else {
            e["degrees"] = js!(pieces.iter().map(|p| p.degree).collect::<Vec<_>>());
            let mut values = Vec::with_capacity(3 * t32.len());
            for (k, p) in pieces.iter().enumerate() {
                let td = t32[k + 1] as f64 - t32[k] as f64;
                if k == 0 {
                    values.push(DVec3::ZERO);
                    values.push(p.points[0]);
                }
                // out-tangent of key k, in-tangent and value of key k + 1.
                values.push((p.points[1] - p.points[0]) * (3.0 / td));
                values.push((p.points[3] - p.points[2]) * (3.0 / td));
                values.push(p.points[3]);
            }
            values.push(DVec3::ZERO);
            (values, json::animation::Interpolation::CubicSpline)
        };
        let mut v32 = Vec::with_capacity(values.len() * 3);
        for p in &values {
            for x in p.to_array() {
                v32.push(to_f32(x, pi, "coordinate or tangent")?);
            }
        }
        let input = self.accessor(&t32, Type::Scalar, None);
        let output = self.accessor(&v32, Type::Vec3, None);
        let node = self.root.push(json::scene::Node {
            name: path.name.clone(),
            extras: extras(e),
            ..Default::default()
        });
        self.scene_nodes.push(node);
        let sampler = Index::new(self.samplers.len() as u32);
        self.samplers.push(json::animation::Sampler {
            extensions: None,
            extras: None,
            input,
            interpolation: Checked::Valid(interpolation),
            output,
        });
        self.channels.push(json::animation::Channel {
            sampler,
            target: json::animation::Target {
                extensions: None,
                extras: None,
                node,
                path: Checked::Valid(json::animation::Property::Translation),
            },
            extensions: None,
            extras: None,
        });
        if opts.preview {
            let pts = sub.flatten(opts.tolerance);
            if pts.len() >= 2 {
                let pos = self.positions(&pts, pi)?;
                let prim = self.primitive(
                    pos,
                    json::mesh::Mode::LineStrip,
                    extras(js!({ "preview": pi })),
                );
                let name = path.name.as_ref().map(|n| format!("{n} preview"));
                self.mesh_node(name, vec![prim]);
            }
        }
        Ok(())
    }

    fn finish(mut self, opts: &WriteOptions) -> Result<Output, Error> {
        if !self.channels.is_empty() {
            self.root.push(json::Animation {
                extensions: None,
                extras: None,
                channels: std::mem::take(&mut self.channels),
                name: Some("batten".into()),
                samplers: std::mem::take(&mut self.samplers),
            });
        }
        if !self.scene_nodes.is_empty() {
            let scene = self.root.push(json::Scene {
                extensions: None,
                extras: None,
                name: None,
                nodes: std::mem::take(&mut self.scene_nodes),
            });
            self.root.scene = Some(scene);
        }
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let has_data = !self.bin.is_empty();
        if has_data {
            let uri = match &opts.layout {
                Layout::Binary => None,
                Layout::Embedded => {
                    use base64::Engine;
                    Some(format!(
                        "data:application/octet-stream;base64,{}",
                        base64::engine::general_purpose::STANDARD.encode(&self.bin)
                    ))
                }
                Layout::External { bin_uri } => Some(bin_uri.clone()),
            };
            self.root.push(json::Buffer {
                byte_length: USize64(self.bin.len() as u64),
                name: None,
                uri,
                extensions: None,
                extras: None,
            });
        }
        let text = json::serialize::to_vec(&self.root).map_err(|e| Error::Unrepresentable {
            path: 0,
            message: format!("glTF JSON: {e}"),
        })?;
        Ok(match opts.layout {
            Layout::Binary => Output {
                main: glb::join(&text, has_data.then_some(&self.bin[..]))?,
                bin: None,
                warnings: std::mem::take(&mut self.warnings),
            },
            Layout::Embedded => Output {
                main: text,
                bin: None,
                warnings: std::mem::take(&mut self.warnings),
            },
            Layout::External { .. } => Output {
                main: text,
                bin: has_data.then_some(self.bin),
                warnings: std::mem::take(&mut self.warnings),
            },
        })
    }
}
