//! Layer 6: readers and writers, one module per format. They translate between a file and
//! the model in [`crate::path`]; no geometry algorithm lives here.

#[cfg(any(feature = "svg", feature = "obj", feature = "dxf"))]
mod decimal;
#[cfg(feature = "dxf")]
pub mod dxf;
pub mod frame;
#[cfg(feature = "gltf")]
pub mod gltf;
#[cfg(feature = "obj")]
pub mod obj;
#[cfg(feature = "svg")]
pub mod svg;

pub use frame::{Frame, Unit};

use crate::path::Path;
use core::fmt;

/// What a reader returns: the paths, and what it passed over or could not keep.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Document {
    /// The curves, in file order.
    pub paths: Vec<Path>,
    /// Statements skipped or not supported, with their line where there is one.
    pub warnings: Vec<Warning>,
    /// The unit, the page, and how the paths' coordinates map to the model frame.
    pub frame: Frame,
}

impl Document {
    /// The smallest box holding every curve (each segment's exact bounds, see
    /// [`crate::measure::bounds`]), or `None` when there is no segment.
    pub fn bounds(&self) -> Option<(glam::DVec3, glam::DVec3)> {
        let mut lo = glam::DVec3::splat(f64::INFINITY);
        let mut hi = glam::DVec3::splat(f64::NEG_INFINITY);
        for s in self.paths.iter().flat_map(Path::segments) {
            let (a, b) = crate::measure::bounds(s);
            lo = lo.min(a);
            hi = hi.max(b);
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }

    /// The diagonal of [`Document::bounds`], the scale that relative tolerances refer to;
    /// 1 when there is nothing, a single point, or a non-finite box.
    pub fn size(&self) -> f64 {
        match self.bounds() {
            Some((lo, hi)) => {
                let d = (hi - lo).length();
                if d.is_finite() && d > 0.0 { d } else { 1.0 }
            }
            None => 1.0,
        }
    }

    /// The number of segments over all paths.
    pub fn segment_count(&self) -> usize {
        self.paths.iter().map(|p| p.segments().count()).sum()
    }
}

/// Something a reader or writer passed over.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Warning {
    /// The 1-based line, where the warning is about one place in the file.
    pub line: Option<usize>,
    /// What was passed over and why.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{l}: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

/// Why reading or writing failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// The input breaks the format's rules at a place in the file.
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column (in characters of the line, counted in bytes).
        column: usize,
        /// What was expected, what was found, and which rule was broken.
        message: String,
    },
    /// A path cannot be written in the requested form.
    Unrepresentable {
        /// The index of the path in the document.
        path: usize,
        /// What is in the way.
        message: String,
    },
    /// A structured file (glTF) breaks a rule at an object named by its JSON path, such as
    /// `accessors[3].count` or `animations[0].samplers[1].output`.
    Invalid {
        /// The JSON path of the offending object (`""` for the file as a whole).
        json_path: String,
        /// What was expected, what was found, and which rule was broken.
        message: String,
    },
    /// Reading or writing the underlying stream failed.
    Io(std::io::Error),
    /// A curve kernel refused what the file describes (a knot vector, control points),
    /// at a place named like [`Error::Invalid`]'s JSON path or as `line N`; the kernel's
    /// error is the [`source`](std::error::Error::source).
    Curve {
        /// Where in the file.
        place: String,
        /// The kernel's error.
        source: crate::Error,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Syntax {
                line,
                column,
                message,
            } => write!(f, "{line}:{column}: {message}"),
            Error::Unrepresentable { path, message } => write!(f, "path {path}: {message}"),
            Error::Invalid { json_path, message } if json_path.is_empty() => write!(f, "{message}"),
            Error::Invalid { json_path, message } => write!(f, "{json_path}: {message}"),
            Error::Io(e) => write!(f, "{e}"),
            Error::Curve { place, source } => write!(f, "{place}: {source}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io(e) => Some(e),
            Error::Curve { source, .. } => Some(source),
            _ => None,
        }
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::Io(e)
    }
}

/// Formats a number so that it reads back as the same f64, in the shortest form: plain
/// digits for ordinary magnitudes, an exponent for very large or small ones.
#[allow(dead_code)] // not every format is built
pub(crate) fn fmt_f64(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The most control points a reader returns for one document: 2^24 (about 400 MB of
/// points). Readers whose output can outgrow their input (SVG `<use>`, OBJ B-splines
/// converted to Bezier pieces) fail with an error past it.
pub const MAX_CONTROL_POINTS: usize = 1 << 24;

/// How many control points a segment holds (lines 2, arcs 3 as a rational quadratic).
#[allow(dead_code)] // not every format is built
pub(crate) fn control_point_count(s: &crate::path::Segment) -> usize {
    use crate::path::Segment;
    match s {
        Segment::Line(_) => 2,
        Segment::Bezier(b) => b.degree() + 1,
        Segment::Rational(r) => r.degree() + 1,
        Segment::Arc(_) => 3,
        Segment::BSpline(b) => b.points().len(),
    }
}

/// The file formats batten reads and writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum Format {
    /// SVG 1.1 / 2 (`.svg`).
    Svg,
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// glTF 2.0 JSON (`.gltf`).
    Gltf,
    /// Binary glTF 2.0 (`.glb`).
    Glb,
    /// AutoCAD DXF, ASCII or binary (`.dxf`).
    Dxf,
}

impl Format {
    /// The format a name (`svg`, `obj`, `gltf`, `glb`, `dxf`, any case) or file extension stands
    /// for.
    pub fn from_name(name: &str) -> Option<Format> {
        match name.to_ascii_lowercase().as_str() {
            "svg" => Some(Format::Svg),
            "obj" => Some(Format::Obj),
            "gltf" => Some(Format::Gltf),
            "glb" => Some(Format::Glb),
            "dxf" => Some(Format::Dxf),
            _ => None,
        }
    }

    /// The format of a file, from its extension.
    pub fn from_path(path: &std::path::Path) -> Option<Format> {
        Format::from_name(path.extension()?.to_str()?)
    }

    /// The usual extension, without the dot.
    pub fn extension(&self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Obj => "obj",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
            Format::Dxf => "dxf",
        }
    }
}

/// The largest input [`read_bytes`] and [`read_file`] accept: 1 GiB (as glTF's
/// `gltf::MAX_FILE_BYTES`).
pub const MAX_INPUT_BYTES: u64 = 1 << 30;

/// The error for a format this build of the library was compiled without.
#[allow(dead_code)]
fn not_built(format: Format) -> Error {
    Error::Unrepresentable {
        path: 0,
        message: format!(
            "batten was built without the `{}` feature",
            match format {
                Format::Glb => "gltf",
                f => f.extension(),
            }
        ),
    }
}

/// Reads a document in the given format with `opts` ([`ReadOptions`]). Every format
/// follows one policy: lenient by default (an element that breaks a rule is passed over
/// with a warning naming its line or JSON path, the rest is read), and with
/// [`ReadOptions::strict`] the first problem is an error.
pub fn read_bytes(bytes: &[u8], format: Format, opts: &ReadOptions) -> Result<Document, Error> {
    let strict = opts.strict;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(Error::Invalid {
            json_path: String::new(),
            message: format!(
                "input of {} bytes; at most {MAX_INPUT_BYTES} are read",
                bytes.len()
            ),
        });
    }
    #[allow(unreachable_patterns)]
    match format {
        #[cfg(feature = "svg")]
        Format::Svg => {
            let text = std::str::from_utf8(bytes).map_err(|e| Error::Syntax {
                line: 1 + bytes[..e.valid_up_to()]
                    .iter()
                    .filter(|&&b| b == b'\n')
                    .count(),
                column: 1 + bytes[..e.valid_up_to()]
                    .iter()
                    .rev()
                    .take_while(|&&b| b != b'\n')
                    .count(),
                message: "SVG text is not UTF-8".into(),
            })?;
            svg::read(
                text,
                &opts.svg.clone().with_strict(strict || opts.svg.strict),
            )
        }
        #[cfg(feature = "obj")]
        Format::Obj => obj::read_bytes_with(bytes, &obj::ReadOptions::strict(strict)),
        #[cfg(feature = "dxf")]
        Format::Dxf => dxf::read(
            bytes,
            &opts.dxf.clone().with_strict(strict || opts.dxf.strict),
        ),
        #[cfg(feature = "gltf")]
        Format::Gltf | Format::Glb => gltf::read(
            bytes,
            &opts
                .gltf
                .clone()
                .with_strict(strict || opts.gltf.strict)
                .with_base_dir(opts.base_dir.clone().or_else(|| opts.gltf.base_dir.clone())),
        ),
        _ => {
            let _ = strict;
            Err(not_built(format))
        }
    }
}

/// Reads a file, the format chosen by its extension (or by `format` when given).
pub fn read_file(path: &std::path::Path, format: Option<Format>) -> Result<Document, Error> {
    read_file_with(path, format, &ReadOptions::default())
}

/// [`read_file`] with options; the base directory for external resources is the file's
/// own unless `opts.base_dir` names one.
pub fn read_file_with(
    path: &std::path::Path,
    format: Option<Format>,
    opts: &ReadOptions,
) -> Result<Document, Error> {
    let format = format
        .or_else(|| Format::from_path(path))
        .ok_or_else(|| Error::Invalid {
            json_path: String::new(),
            message: format!(
                "{}: unknown format; name it .svg, .obj, .gltf, .glb or .dxf",
                path.display()
            ),
        })?;
    let len = std::fs::metadata(path)?.len();
    if len > MAX_INPUT_BYTES {
        return Err(Error::Invalid {
            json_path: String::new(),
            message: format!("{len} bytes; at most {MAX_INPUT_BYTES} are read"),
        });
    }
    let bytes = std::fs::read(path)?;
    let mut opts = opts.clone();
    if opts.base_dir.is_none() {
        opts.base_dir = path.parent().map(|d| d.to_path_buf());
    }
    read_bytes(&bytes, format, &opts)
}

/// How [`read_bytes`] and [`read_file_with`] read each format: lenient by default (what
/// breaks a rule is skipped with a warning), strict on request, one policy for every
/// format.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Fail on the first thing that breaks a rule, with its place, instead of skipping it
    /// with a warning. Applies to every format (a per-format `strict` below makes that
    /// format strict too).
    pub strict: bool,
    /// Where a glTF file's external buffers are looked up (none by default: only
    /// embedded data is read; `gltf.base_dir` when this is `None`). [`read_file_with`]
    /// uses the file's directory.
    pub base_dir: Option<std::path::PathBuf>,
    /// For SVG: languages for `<switch>`, hidden elements.
    #[cfg(feature = "svg")]
    pub svg: svg::ReadOptions,
    /// For DXF: paper space.
    #[cfg(feature = "dxf")]
    pub dxf: dxf::ReadOptions,
    /// For glTF: previews.
    #[cfg(feature = "gltf")]
    pub gltf: gltf::ReadOptions,
}

crate::options::setters!(ReadOptions {
    with_strict => strict: bool,
    with_base_dir => base_dir: Option<std::path::PathBuf>,
    #[cfg(feature = "svg")]
    with_svg => svg: svg::ReadOptions,
    #[cfg(feature = "dxf")]
    with_dxf => dxf: dxf::ReadOptions,
    #[cfg(feature = "gltf")]
    with_gltf => gltf: gltf::ReadOptions,
});

/// How [`write_bytes`] writes each format.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct WriteOptions {
    /// For SVG.
    #[cfg(feature = "svg")]
    pub svg: svg::WriteOptions,
    /// For OBJ.
    #[cfg(feature = "obj")]
    pub obj: obj::WriteOptions,
    /// For glTF and GLB (the layout is chosen by the format: GLB binary, glTF with its
    /// buffer embedded, so that one file holds everything).
    #[cfg(feature = "gltf")]
    pub gltf: gltf::WriteOptions,
    /// For DXF.
    #[cfg(feature = "dxf")]
    pub dxf: dxf::WriteOptions,
}

crate::options::setters!(WriteOptions {
    #[cfg(feature = "svg")]
    with_svg => svg: svg::WriteOptions,
    #[cfg(feature = "obj")]
    with_obj => obj: obj::WriteOptions,
    #[cfg(feature = "gltf")]
    with_gltf => gltf: gltf::WriteOptions,
    #[cfg(feature = "dxf")]
    with_dxf => dxf: dxf::WriteOptions,
});

/// Writes a document in the given format into one file's bytes, with the warnings the
/// writer gave. Each writer maps the paths from the document's frame to its format's: SVG
/// y down (the file's own coordinates when the document came from SVG), OBJ the model
/// frame, glTF the model frame in metres.
pub fn write_bytes(
    doc: &Document,
    format: Format,
    opts: &WriteOptions,
) -> Result<(Vec<u8>, Vec<Warning>), Error> {
    let (parts, warnings) = write_parts(doc, format, opts)?;
    let bytes = if parts.len() == 1 {
        parts.into_iter().next().unwrap_or_default()
    } else {
        parts.concat()
    };
    Ok((bytes, warnings))
}

/// [`write_bytes`] as consecutive parts: concatenated, they are its bytes. glTF's writer
/// gives its JSON arrays and binary data in the blocks it wrote them in, so that a caller
/// that writes them one after another to a file or a stream never holds a second copy of a
/// large file; the other formats give one part.
#[allow(unreachable_code)] // built without any format, every arm returns an error
pub fn write_parts(
    doc: &Document,
    format: Format,
    opts: &WriteOptions,
) -> Result<(Vec<Vec<u8>>, Vec<Warning>), Error> {
    let (paths, frame) = (&doc.paths[..], &doc.frame);
    #[allow(unreachable_patterns)]
    Ok(match format {
        #[cfg(feature = "svg")]
        Format::Svg => {
            let (text, warnings) = svg::to_string(paths, frame, &opts.svg)?;
            (vec![text.into_bytes()], warnings)
        }
        #[cfg(feature = "obj")]
        Format::Obj => (
            vec![obj::to_string(paths, frame, &opts.obj)?.into_bytes()],
            Vec::new(),
        ),
        #[cfg(feature = "dxf")]
        Format::Dxf => {
            let (text, warnings) = dxf::to_string(paths, frame, &opts.dxf)?;
            (vec![text.into_bytes()], warnings)
        }
        #[cfg(feature = "gltf")]
        Format::Gltf | Format::Glb => {
            let mut o = opts.gltf.clone();
            o.layout = if format == Format::Glb {
                gltf::Layout::Binary
            } else {
                gltf::Layout::Embedded
            };
            let out = gltf::write_parts(paths, frame, &o)?;
            (out.parts, out.warnings)
        }
        _ => {
            let _ = (paths, frame, opts);
            return Err(not_built(format));
        }
    })
}

/// Writes a document to a file in the format its extension names (glTF with its buffer
/// embedded), atomically (see [`write_atomic`]): an existing file is replaced only by a
/// complete new one.
#[cfg(any(feature = "svg", feature = "obj", feature = "gltf", feature = "dxf"))]
pub fn write_file(
    path: &std::path::Path,
    doc: &Document,
    opts: &WriteOptions,
) -> Result<Vec<Warning>, Error> {
    let format = Format::from_path(path).ok_or_else(|| Error::Unrepresentable {
        path: 0,
        message: format!(
            "{}: unknown format; name it .svg, .obj, .gltf, .glb or .dxf",
            path.display()
        ),
    })?;
    let (parts, warnings) = write_parts(doc, format, opts)?;
    write_atomic(path, |f, _| {
        parts
            .iter()
            .try_for_each(|p| std::io::Write::write_all(f, p))
    })?;
    Ok(warnings)
}

/// Writes a file atomically: `write` fills a new temporary file beside `path` (created by
/// `tempfile` with a random name and `O_EXCL`, so nothing planted at a guessable name,
/// a symlink included, is followed), which is flushed to disk and renamed over `path`,
/// and the directory is synced after the rename. An existing `path` is replaced only by a
/// complete new file; if `write` or any step fails, the temporary file is removed and
/// `path` is left as it was. `write` is given the open file and its path (for a caller
/// that must clean up on a signal).
#[cfg(any(feature = "svg", feature = "obj", feature = "gltf", feature = "dxf"))]
pub fn write_atomic(
    path: &std::path::Path,
    write: impl FnOnce(&mut std::fs::File, &std::path::Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{}.", name.as_deref().unwrap_or("out")))
        .suffix(".batten-tmp")
        .tempfile_in(dir)?;
    let tmp_path = tmp.path().to_path_buf();
    write(tmp.as_file_mut(), &tmp_path)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    // The rename is durable once the directory is (on Unix; elsewhere opening a directory
    // fails and the rename stands as the file system keeps it).
    #[cfg(unix)]
    std::fs::File::open(dir)?.sync_all()?;
    Ok(())
}
