//! The glTF writer: polylines as `LINE_STRIP` / `LINE_LOOP` meshes, curves as nodes with a
//! `CUBICSPLINE` translation animation plus a flattened preview.
//!
//! The JSON is written as text while the paths are visited, one array of the root per
//! string, and the binary data goes into one buffer view per kind (vertex positions with
//! `byteStride` 12, animation keys, triangle indices) that every accessor of that kind
//! shares at its own `byteOffset`: the memory the writer holds beyond its output is one
//! path's, not a tree of objects per accessor.

use super::{EXTRAS_KEY, glb};
use crate::io::{Error, Frame, Unit, Warning};
use crate::path::{CurveKind, CurveSource, Path, Segment, Subpath};
use glam::DVec3;
use std::fmt::Write as _;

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
/// `extras.batten` so that [`super::read()`] gives back what was written.
///
/// glTF is in metres (glTF 2.0 section 3.4): the paths are mapped from `frame` to the model
/// frame in metres (a unitless document is taken as metres), and the tolerance is in
/// metres too.
pub fn write(paths: &[Path], frame: &Frame, opts: &WriteOptions) -> Result<Output, Error> {
    let p = write_parts(paths, frame, opts)?;
    Ok(Output {
        main: p.parts.concat(),
        bin: p.bin.map(|b| b.concat()),
        warnings: p.warnings,
    })
}

/// [`write()`] without joining its output: the main file as consecutive parts (concatenated
/// they are [`Output::main`]), so that a caller writing to a file or a stream never holds a
/// second copy of it.
pub(crate) fn write_parts(
    paths: &[Path],
    frame: &Frame,
    opts: &WriteOptions,
) -> Result<Parts, Error> {
    if !(opts.tolerance > 0.0 && opts.tolerance.is_finite()) {
        return Err(Error::Unrepresentable {
            path: 0,
            message: format!(
                "tolerance must be positive and finite, got {}",
                opts.tolerance
            ),
        });
    }
    // Each path is mapped to metres on its own when it is visited: the document is not
    // copied whole.
    let map = frame.map_to(Unit::M);
    let mut w = Writer::default();
    for (i, path) in paths.iter().enumerate() {
        let mapped: Vec<Subpath>;
        let subpaths = match &map {
            Some(m) => {
                mapped = path.subpaths.iter().map(|s| s.transformed(m)).collect();
                &mapped[..]
            }
            None => &path.subpaths[..],
        };
        // glTF stores f32: a tolerance below its resolution at the path's magnitude (2 ulp)
        // buys nothing and, far from the origin, unbounded work. Raise it, and say so.
        let size = subpaths
            .iter()
            .flat_map(|s| &s.segments)
            .map(|s| {
                let (a, b) = crate::measure::bounds(s);
                a.abs().max(b.abs()).max_element()
            })
            .fold(0.0f64, f64::max);
        let floor = size * f64::from(f32::EPSILON) * 2.0;
        let tolerance = if opts.tolerance < floor {
            w.warnings.push(Warning {
                line: None,
                message: format!(
                    "path {i}: tolerance {} is below f32 resolution at its magnitude {size:e}; {floor:e} used",
                    opts.tolerance
                ),
            });
            floor
        } else {
            opts.tolerance
        };
        w.path(i, path, subpaths, tolerance, opts)?;
    }
    w.finish(&opts.layout)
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
    let out = write_parts(paths, frame, &opts)?;
    let write_all = |file: &std::path::Path, parts: &[Vec<u8>]| -> std::io::Result<()> {
        let mut f = std::io::BufWriter::new(std::fs::File::create(file)?);
        parts
            .iter()
            .try_for_each(|p| std::io::Write::write_all(&mut f, p))?;
        std::io::Write::flush(&mut f)
    };
    if let (Some(p), Some(b)) = (bin_path, &out.bin) {
        write_all(&p, b)?;
    }
    write_all(file, &out.parts)?;
    Ok(())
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

/// A JSON string literal (RFC 8259 section 7): quotes, backslashes and control characters
/// escaped, everything else as it is.
fn json_str(out: &mut impl std::fmt::Write, s: &str) {
    let _ = out.write_char('"');
    let mut rest = s;
    while let Some(i) = rest.find(|c: char| c == '"' || c == '\\' || c < ' ') {
        let _ = out.write_str(&rest[..i]);
        let _ = match rest.as_bytes()[i] {
            b'"' => out.write_str("\\\""),
            b'\\' => out.write_str("\\\\"),
            b'\n' => out.write_str("\\n"),
            b'\r' => out.write_str("\\r"),
            b'\t' => out.write_str("\\t"),
            c => write!(out, "\\u{c:04x}"),
        };
        rest = &rest[i + 1..];
    }
    let _ = out.write_str(rest);
    let _ = out.write_char('"');
}

/// A finite f64 as a JSON number: the shortest decimal that reads back as the same f64.
fn json_f64(out: &mut impl std::fmt::Write, x: f64) {
    debug_assert!(x.is_finite());
    let _ = write!(out, "{x:?}");
}

/// A list of finite f64 as a JSON array.
fn json_f64s(out: &mut impl std::fmt::Write, xs: impl IntoIterator<Item = f64>) {
    let _ = out.write_char('[');
    for (k, x) in xs.into_iter().enumerate() {
        if k > 0 {
            let _ = out.write_char(',');
        }
        json_f64(out, x);
    }
    let _ = out.write_char(']');
}

/// The curve type as batten records it in `extras`, as the members `"source":{..}` (read
/// back by `read::source_from_json`).
fn source_json(out: &mut String, s: &CurveSource) {
    out.push_str("\"source\":{");
    let kind = match &s.kind {
        CurveKind::Polyline => "polyline",
        CurveKind::Bezier => "bezier",
        CurveKind::CatmullRom => "catmull-rom",
        CurveKind::Taylor => "taylor",
        CurveKind::Hermite => "hermite",
        CurveKind::BasisMatrix { matrix, step } => {
            out.push_str("\"matrix\":");
            json_f64s(out, matrix.iter().copied());
            let _ = write!(out, ",\"step\":{step},");
            "bmatrix"
        }
        CurveKind::BSpline => "bspline",
    };
    let _ = write!(
        out,
        "\"degree\":{},\"rational\":{},\"kind\":\"{kind}\"}}",
        s.degree, s.rational
    );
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

/// Bytes kept as a list of blocks of at most [`Chunks::BLOCK`] bytes instead of one growing
/// buffer: nothing is copied as it grows, and blocks of this size come from the memory the
/// allocator already holds (freed by the reader) rather than from new mappings.
#[derive(Default)]
struct Chunks {
    blocks: Vec<Vec<u8>>,
    len: usize,
}

impl Chunks {
    const BLOCK: usize = 64 << 10;

    fn extend(&mut self, mut bytes: &[u8]) {
        self.len += bytes.len();
        while !bytes.is_empty() {
            match self.blocks.last_mut() {
                Some(b) if b.len() < Self::BLOCK => {
                    let n = bytes.len().min(Self::BLOCK - b.len());
                    b.extend_from_slice(&bytes[..n]);
                    bytes = &bytes[n..];
                }
                _ => self.blocks.push(Vec::with_capacity(Self::BLOCK)),
            }
        }
    }

    fn push_str(&mut self, s: &str) {
        self.extend(s.as_bytes());
    }

    fn push(&mut self, c: char) {
        self.extend(c.encode_utf8(&mut [0; 4]).as_bytes());
    }

    /// Zeros up to a 4-byte boundary.
    fn pad(&mut self) {
        self.extend(&[0; 3][..glb::pad(self.len)]);
    }
}

impl std::fmt::Write for Chunks {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.extend(s.as_bytes());
        Ok(())
    }
}

/// The elements of one array of the glTF root as JSON text, comma separated.
#[derive(Default)]
struct Array {
    text: Chunks,
    len: u32,
}

impl Array {
    /// Starts the next element: its index, and where to write it.
    fn next(&mut self) -> (u32, &mut Chunks) {
        if self.len > 0 {
            self.text.extend(b",");
        }
        self.len += 1;
        (self.len - 1, &mut self.text)
    }
}

/// What a buffer view holds; each kind is one view.
#[derive(Clone, Copy)]
enum Kind {
    /// Vertex positions (`ARRAY_BUFFER`, `VEC3` f32, stride 12).
    Positions = 0,
    /// Animation key times and values (no target).
    Animation = 1,
    /// Triangle indices (`ELEMENT_ARRAY_BUFFER`, u32).
    Indices = 2,
}

/// GL constants of glTF 2.0 (section 5, `bufferView.target`, `accessor.componentType`,
/// `primitive.mode`).
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const LINE_LOOP: u32 = 2;
const LINE_STRIP: u32 = 3;
const TRIANGLES: u32 = 4;

#[derive(Default)]
struct Writer {
    /// The binary data of each [`Kind`], in the order of the kinds.
    bins: [Chunks; 3],
    /// The buffer view of each kind, numbered in the order of first use.
    views: [Option<u32>; 3],
    /// The bytes of one accessor, before they join their kind's data.
    scratch: Vec<u8>,
    accessors: Array,
    meshes: Array,
    nodes: Array,
    samplers: Array,
    channels: Array,
    warnings: Vec<Warning>,
}

/// What every subpath of one path records in its extras: `"path":i`, the name and the
/// metadata, as JSON members.
fn path_members(pi: usize, path: &Path) -> String {
    let mut s = format!("\"path\":{pi}");
    if let Some(n) = &path.name {
        s.push_str(",\"name\":");
        json_str(&mut s, n);
    }
    let mut meta = path
        .metadata
        .iter()
        .filter(|(k, _)| !k.starts_with("gltf."))
        .peekable();
    if meta.peek().is_some() {
        s.push_str(",\"metadata\":[");
        for (k, (key, value)) in meta.enumerate() {
            if k > 0 {
                s.push(',');
            }
            s.push('[');
            json_str(&mut s, key);
            s.push(',');
            json_str(&mut s, value);
            s.push(']');
        }
        s.push(']');
    }
    s
}

impl Writer {
    /// The buffer view of a kind (numbered when first used) and where the next data of
    /// that kind starts in it.
    fn view(&mut self, kind: Kind) -> (u32, usize) {
        let k = kind as usize;
        let used = self.views.iter().flatten().count() as u32;
        let view = *self.views[k].get_or_insert(used);
        (view, self.bins[k].len)
    }

    /// An accessor over data of a kind just appended from byte `offset` of its view.
    #[allow(clippy::too_many_arguments)]
    fn accessor(
        &mut self,
        view: u32,
        offset: usize,
        count: usize,
        component: u32,
        ty: &str,
        min: &[f32],
        max: &[f32],
    ) -> u32 {
        let (index, out) = self.accessors.next();
        let _ = write!(
            out,
            "{{\"bufferView\":{view},\"byteOffset\":{offset},\"count\":{count},\
             \"componentType\":{component},\"type\":\"{ty}\""
        );
        if !min.is_empty() {
            // The shortest decimals that read back as the same f32.
            for (key, xs) in [(",\"min\":[", min), ("],\"max\":[", max)] {
                out.push_str(key);
                for (k, x) in xs.iter().enumerate() {
                    let _ = write!(out, "{}{x:?}", if k > 0 { "," } else { "" });
                }
            }
            out.push(']');
        }
        out.push('}');
        index
    }

    /// A `VEC3` f32 accessor of a kind over the points, with exact min and max.
    fn vec3s(&mut self, kind: Kind, pts: &[DVec3], path: usize, what: &str) -> Result<u32, Error> {
        let (view, offset) = self.view(kind);
        let bytes = &mut self.scratch;
        bytes.clear();
        bytes.reserve(pts.len() * 12);
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for p in pts {
            for (k, x) in p.to_array().into_iter().enumerate() {
                let y = to_f32(x, path, what)?;
                min[k] = min[k].min(y);
                max[k] = max[k].max(y);
                bytes.extend_from_slice(&y.to_le_bytes());
            }
        }
        self.bins[kind as usize].extend(bytes);
        Ok(self.accessor(view, offset, pts.len(), FLOAT, "VEC3", &min, &max))
    }

    /// A `SCALAR` f32 accessor of animation key times, with exact min and max.
    fn times(&mut self, times: &[f32]) -> u32 {
        let (view, offset) = self.view(Kind::Animation);
        let bytes = &mut self.scratch;
        bytes.clear();
        let (mut min, mut max) = (f32::INFINITY, f32::NEG_INFINITY);
        for &t in times {
            min = min.min(t);
            max = max.max(t);
            bytes.extend_from_slice(&t.to_le_bytes());
        }
        self.bins[Kind::Animation as usize].extend(bytes);
        self.accessor(view, offset, times.len(), FLOAT, "SCALAR", &[min], &[max])
    }

    /// A mesh of the given primitives (JSON text, comma separated) and its node.
    fn mesh_node(&mut self, name: Option<&str>, primitives: &str) {
        let (mesh, out) = self.meshes.next();
        out.push('{');
        if let Some(n) = name {
            out.push_str("\"name\":");
            json_str(out, n);
            out.push(',');
        }
        out.push_str("\"primitives\":[");
        out.push_str(primitives);
        out.push_str("]}");
        let (_, out) = self.nodes.next();
        let _ = write!(out, "{{\"mesh\":{mesh}");
        if let Some(n) = name {
            out.push_str(",\"name\":");
            json_str(out, n);
        }
        out.push('}');
    }

    fn path(
        &mut self,
        pi: usize,
        path: &Path,
        subpaths: &[Subpath],
        tolerance: f64,
        opts: &WriteOptions,
    ) -> Result<(), Error> {
        let base = path_members(pi, path);
        let mut source = String::new();
        if let Some(s) = &path.source {
            source.push(',');
            source_json(&mut source, s);
        }
        let mut lines = String::new();
        for (si, sub) in subpaths.iter().enumerate() {
            if sub.segments.is_empty() {
                continue;
            }
            let all_lines = sub.segments.iter().all(|s| {
                matches!(s, Segment::Line(_)) || matches!(s, Segment::Bezier(b) if b.degree() == 1)
            });
            if !(all_lines && sub.knots().is_none()) {
                self.animated(pi, si, sub, &base, &source, path, tolerance, opts)?;
                continue;
            }
            let mut pts: Vec<DVec3> = Vec::with_capacity(sub.segments.len() + 1);
            pts.push(sub.segments[0].start());
            pts.extend(sub.segments.iter().map(Segment::end));
            let mode = if sub.closed && pts.len() > 2 && pts[0] == pts[pts.len() - 1] {
                pts.pop();
                LINE_LOOP
            } else {
                LINE_STRIP
            };
            let pos = self.vec3s(Kind::Positions, &pts, pi, "coordinate")?;
            if !lines.is_empty() {
                lines.push(',');
            }
            let _ = write!(
                lines,
                "{{\"attributes\":{{\"POSITION\":{pos}}},\"extras\":{{\"{EXTRAS_KEY}\":{{{base},\"subpath\":{si}"
            );
            if sub.closed && mode == LINE_STRIP {
                lines.push_str(",\"closed\":true");
            }
            lines.push_str(&source);
            let _ = write!(lines, "}}}},\"mode\":{mode}}}");
        }
        if !lines.is_empty() {
            self.mesh_node(path.name.as_deref(), &lines);
        }
        if opts.fill {
            self.fill(pi, path, subpaths, tolerance)?;
        }
        Ok(())
    }

    /// The even-odd fill of a closed planar path as a `TRIANGLES` mesh.
    fn fill(
        &mut self,
        pi: usize,
        path: &Path,
        subpaths: &[Subpath],
        tolerance: f64,
    ) -> Result<(), Error> {
        let mapped = Path {
            subpaths: subpaths.to_vec(),
            ..Path::default()
        };
        let Some(mesh) = crate::fill::fill_path(&mapped, tolerance)
            .ok()
            .filter(|m| !m.triangles.is_empty())
        else {
            return Ok(());
        };
        let pos = self.vec3s(Kind::Positions, &mesh.positions, pi, "coordinate")?;
        let (view, offset) = self.view(Kind::Indices);
        let bin = &mut self.bins[Kind::Indices as usize];
        for i in mesh.triangles.iter().flatten() {
            bin.extend(&i.to_le_bytes());
        }
        let indices = self.accessor(
            view,
            offset,
            mesh.triangles.len() * 3,
            UNSIGNED_INT,
            "SCALAR",
            &[],
            &[],
        );
        let prim = format!(
            "{{\"attributes\":{{\"POSITION\":{pos}}},\"extras\":{{\"{EXTRAS_KEY}\":{{\"fill\":{pi}}}}},\
             \"indices\":{indices},\"mode\":{TRIANGLES}}}"
        );
        let name = path.name.as_ref().map(|n| format!("{n} fill"));
        self.mesh_node(name.as_deref(), &prim);
        Ok(())
    }

    /// A subpath as an animated node (and its preview).
    #[allow(clippy::too_many_arguments)]
    fn animated(
        &mut self,
        pi: usize,
        si: usize,
        sub: &Subpath,
        base: &str,
        source: &str,
        path: &Path,
        tolerance: f64,
        opts: &WriteOptions,
    ) -> Result<(), Error> {
        let n = sub.segments.len();
        let mut e = String::with_capacity(base.len() + source.len() + 64);
        let _ = write!(e, "{base},\"subpath\":{si}");
        let mut knots: Vec<f64> = match sub.knots() {
            Some(k) => k.to_vec(),
            None => (0..=n).map(|i| i as f64).collect(),
        };
        if knots[0] < 0.0 {
            // glTF key times may not be negative: shift, and remember by how much.
            let k0 = knots[0];
            e.push_str(",\"time_offset\":");
            json_f64(&mut e, k0);
            knots.iter_mut().for_each(|k| *k -= k0);
        }
        if sub.closed {
            e.push_str(",\"closed\":true");
        }
        e.push_str(source);
        let polyline = sub.polyline_points();
        let all_lines = polyline.is_some();
        let pieces = if all_lines {
            Vec::new()
        } else {
            pieces_of(sub, tolerance)
        };
        if sub.knots().is_none() && (all_lines || pieces.len() == n) {
            e.push_str(",\"uniform\":true");
        }
        // B-splines keep their degree, knots, weights and control points in extras, with
        // the range of animation pieces that approximate them, so that a reader gives back
        // the same B-spline.
        let mut splines = 0;
        for (i, seg) in sub.segments.iter().enumerate() {
            let Segment::BSpline(b) = seg else { continue };
            let Some(first) = pieces.iter().position(|p| p.segment == i) else {
                continue;
            };
            let count = pieces.iter().filter(|p| p.segment == i).count();
            e.push_str(if splines == 0 { ",\"bsplines\":[" } else { "," });
            splines += 1;
            let _ = write!(
                e,
                "{{\"segment\":{i},\"pieces\":[{first},{count}],\"degree\":{},\"knots\":",
                b.degree()
            );
            json_f64s(&mut e, b.knots().iter().copied());
            e.push_str(",\"points\":[");
            for (k, p) in b.points().iter().enumerate() {
                if k > 0 {
                    e.push(',');
                }
                json_f64s(&mut e, p.to_array());
            }
            e.push_str("],\"weights\":");
            match b.weights() {
                Some(w) => json_f64s(&mut e, w.iter().copied()),
                None => e.push_str("null"),
            }
            e.push('}');
        }
        if splines > 0 {
            e.push(']');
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
            (pts, "LINEAR")
        } else {
            e.push_str(",\"degrees\":[");
            for (k, p) in pieces.iter().enumerate() {
                let _ = write!(e, "{}{}", if k > 0 { "," } else { "" }, p.degree);
            }
            e.push(']');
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
            (values, "CUBICSPLINE")
        };
        let input = self.times(&t32);
        let output = self.vec3s(Kind::Animation, &values, pi, "coordinate or tangent")?;
        let (node, out) = self.nodes.next();
        out.push('{');
        if let Some(name) = &path.name {
            out.push_str("\"name\":");
            json_str(out, name);
            out.push(',');
        }
        let _ = write!(out, "\"extras\":{{\"{EXTRAS_KEY}\":{{{e}}}}}}}");
        let (sampler, out) = self.samplers.next();
        let _ = write!(
            out,
            "{{\"input\":{input},\"interpolation\":\"{interpolation}\",\"output\":{output}}}"
        );
        let (_, out) = self.channels.next();
        let _ = write!(
            out,
            "{{\"sampler\":{sampler},\"target\":{{\"node\":{node},\"path\":\"translation\"}}}}"
        );
        if opts.preview {
            let pts = sub.flatten(tolerance);
            if pts.len() >= 2 {
                let pos = self.vec3s(Kind::Positions, &pts, pi, "coordinate")?;
                let prim = format!(
                    "{{\"attributes\":{{\"POSITION\":{pos}}},\"extras\":{{\"{EXTRAS_KEY}\":{{\"preview\":{pi}}}}},\"mode\":{LINE_STRIP}}}"
                );
                let name = path.name.as_ref().map(|n| format!("{n} preview"));
                self.mesh_node(name.as_deref(), &prim);
            }
        }
        Ok(())
    }

    /// The file as consecutive parts, laid out as `layout` asks: the JSON text (the GLB
    /// header before it), then for [`Layout::Binary`] the BIN chunk, each array's text and
    /// each kind's data as the blocks it was written in.
    fn finish(self, layout: &Layout) -> Result<Parts, Error> {
        let Writer {
            mut bins,
            views,
            accessors,
            meshes,
            nodes,
            samplers,
            channels,
            warnings,
            ..
        } = self;
        // The views in their numbering, each on a 4-byte boundary of the one buffer.
        let mut order: Vec<(u32, usize)> = views
            .iter()
            .enumerate()
            .filter_map(|(k, v)| v.map(|v| (v, k)))
            .collect();
        order.sort_unstable();
        let mut view_text = String::new();
        let mut bin = Vec::new();
        let mut bin_len = 0usize;
        for (i, &(_, k)) in order.iter().enumerate() {
            let mut b = std::mem::take(&mut bins[k]);
            let _ = write!(
                view_text,
                "{}{{\"buffer\":0,\"byteLength\":{},\"byteOffset\":{bin_len}",
                if i > 0 { "," } else { "" },
                b.len
            );
            if k == Kind::Positions as usize {
                let _ = write!(view_text, ",\"byteStride\":12,\"target\":{ARRAY_BUFFER}");
            } else if k == Kind::Indices as usize {
                let _ = write!(view_text, ",\"target\":{ELEMENT_ARRAY_BUFFER}");
            }
            view_text.push('}');
            b.pad();
            bin_len += b.len;
            bin.extend(b.blocks);
        }
        let mut json = Json::default();
        json.text(format!(
            "{{\"asset\":{{\"generator\":\"batten {}\",\"version\":\"2.0\"}}",
            env!("CARGO_PKG_VERSION")
        ));
        if channels.len > 0 {
            json.text(",\"animations\":[{\"channels\":[".into());
            json.chunks(channels.text);
            json.text("],\"name\":\"batten\",\"samplers\":[".into());
            json.chunks(samplers.text);
            json.text("]}]".into());
        }
        json.array("accessors", accessors);
        let mut external = None;
        if bin_len > 0 {
            let mut t =
                format!(",\"bufferViews\":[{view_text}],\"buffers\":[{{\"byteLength\":{bin_len}");
            match layout {
                Layout::Binary => {}
                Layout::Embedded => {
                    use base64::Engine;
                    t.reserve(bin_len.div_ceil(3) * 4 + 64);
                    t.push_str(",\"uri\":\"data:application/octet-stream;base64,");
                    let data = std::mem::take(&mut bin).concat();
                    base64::engine::general_purpose::STANDARD.encode_string(data, &mut t);
                    t.push('"');
                }
                Layout::External { bin_uri } => {
                    t.push_str(",\"uri\":");
                    json_str(&mut t, bin_uri);
                    external = Some(std::mem::take(&mut bin));
                }
            }
            t.push_str("}]");
            json.text(t);
        }
        json.array("meshes", meshes);
        let scene_nodes = nodes.len;
        json.array("nodes", nodes);
        let mut t = String::new();
        if scene_nodes > 0 {
            t.push_str(",\"scene\":0,\"scenes\":[{\"nodes\":[");
            for i in 0..scene_nodes {
                let _ = write!(t, "{}{i}", if i > 0 { "," } else { "" });
            }
            t.push_str("]}]");
        }
        t.push('}');
        json.text(t);
        let mut parts = Vec::with_capacity(json.parts.len() + bin.len() + 4);
        if *layout == Layout::Binary {
            let pad = glb::pad(json.len);
            let bin_chunk = if bin_len > 0 { 8 + bin_len } else { 0 };
            parts.push(glb::header(20 + json.len + pad + bin_chunk, json.len + pad)?.to_vec());
            parts.extend(json.parts);
            parts.push(vec![b' '; pad]);
            if bin_len > 0 {
                parts.push(glb::chunk_header(bin_len, glb::BIN).to_vec());
                parts.extend(bin);
            }
        } else {
            parts.extend(json.parts);
        }
        Ok(Parts {
            parts,
            bin: external,
            warnings,
        })
    }
}

/// The JSON text of the file as the parts it is made of, and its length.
#[derive(Default)]
struct Json {
    parts: Vec<Vec<u8>>,
    len: usize,
}

impl Json {
    fn text(&mut self, s: String) {
        self.len += s.len();
        self.parts.push(s.into_bytes());
    }

    fn chunks(&mut self, c: Chunks) {
        self.len += c.len;
        self.parts.extend(c.blocks);
    }

    /// One array of the glTF root, `,"key":[..]`, unless it is empty.
    fn array(&mut self, key: &str, a: Array) {
        if a.len > 0 {
            self.text(format!(",\"{key}\":["));
            self.chunks(a.text);
            self.text("]".into());
        }
    }
}

/// What [`Writer::finish`] gives: the main file as consecutive parts, the separate buffer
/// of [`Layout::External`] (as parts too), and the warnings.
pub(crate) struct Parts {
    pub(crate) parts: Vec<Vec<u8>>,
    pub(crate) bin: Option<Vec<Vec<u8>>>,
    pub(crate) warnings: Vec<Warning>,
}
