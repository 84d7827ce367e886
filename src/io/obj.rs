//! Wavefront OBJ: polylines (`l`) and free-form curves (`cstype [rat] bezier | bspline |
//! cardinal | taylor | bmatrix`), read and written exactly.
//!
//! The rules follow the OBJ specification (Wavefront, Advanced Visualizer appendix B1; a
//! text copy is in `shared/reference/obj_spec.txt`). Each curve becomes one [`Path`] of
//! Bezier (or rational Bezier) segments with the `parm` values as knots, and remembers its
//! original type in [`Path::source`] so that [`write()`] can give it back in the same form.
//!
//! Where the specification contradicts itself, batten follows the version that is
//! consistent with its own examples:
//! - cardinal curves of `K` control points have `K - 3` segments and `K - 2` parameter
//!   values (the specification's "K - n + 2" is one too many: its own example has 6
//!   points and 4 values);
//! - basis-matrix curves of degree `n` and step `s` have `(K - n - 1) / s + 1` segments and
//!   one parameter value more than that;
//! - `bmat` lists the matrix with the column index fastest, row `i` for control point `i`,
//!   column `j` for `t^j`. (The specification's Hermite example lists its rows in the
//!   order p0, p1, t0, t1, which does not fit its own step of 2; batten writes Hermite
//!   curves with rows p0, t0, p1, t1.)
//!
//! Faces and other mesh statements are skipped and counted in the warnings (tobj is the
//! crate for meshes); surfaces (`surf`, `trim`, `hole`, `scrv`, `sp`) are reported as
//! unsupported with their line.

use super::{Document, Error, Warning, fmt_f64};
use crate::basis::{Basis, Conversion};
use crate::bezier::{Bezier, RationalBezier};
use crate::path::{CurveKind, CurveSource, Path, Segment, Subpath};
use crate::vector::{DVec3, DVec4, Homogeneous, Vector};
use std::borrow::Cow;

/// The highest degree the specification allows.
pub const MAX_DEGREE: usize = 20;

/// How to read an OBJ file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Stop at the first statement that breaks a rule. By default (lenient) such a
    /// statement is passed over with a warning naming its line: a curve whose `curv`,
    /// `parm` or `end` breaks a rule is dropped whole, a vertex that does not parse keeps
    /// its index (so that later indices still mean what the file says) and every element
    /// that uses it is passed over too. Limits on the work (`MAX_CONTROL_POINTS`) are
    /// errors either way.
    pub strict: bool,
}

crate::options::setters!(ReadOptions {
    with_strict => strict: bool,
});

impl ReadOptions {
    /// Strict (`true`) or lenient reading.
    pub fn strict(strict: bool) -> Self {
        ReadOptions { strict }
    }
}

/// Reads an OBJ file's text, leniently (see [`ReadOptions`]).
pub fn read(text: &str) -> Result<Document, Error> {
    read_with(text, &ReadOptions::default())
}

/// Reads an OBJ file's text with options.
pub fn read_with(text: &str, opts: &ReadOptions) -> Result<Document, Error> {
    let reader = Reader {
        strict: opts.strict,
        ..Reader::default()
    };
    let mut doc = reader.run(text)?;
    read_frame(text, &mut doc);
    Ok(doc)
}

/// The comment that records the document frame (OBJ has no unit of its own):
/// `#batten:frame unit mm page 100 50`.
const FRAME_COMMENT: &str = "#batten:frame";

/// The frame from the comment [`to_string`] writes, looked for in the comments that open the
/// file. The coordinates are the model frame's; a comment that does not parse is warned
/// about and ignored.
fn read_frame(text: &str, doc: &mut Document) {
    for (i, line) in text.lines().enumerate() {
        if !line.starts_with('#') {
            break;
        }
        let Some(rest) = line.strip_prefix(FRAME_COMMENT) else {
            continue;
        };
        let words: Vec<&str> = rest.split_ascii_whitespace().collect();
        let mut frame = super::Frame::default();
        let mut ok = true;
        let mut k = 0;
        while k < words.len() && ok {
            match words[k] {
                "unit" => match words.get(k + 1).and_then(|u| super::Unit::from_symbol(u)) {
                    Some(u) => {
                        frame.unit = u;
                        k += 2;
                    }
                    None => ok = false,
                },
                "page" => {
                    let n = |j: usize| {
                        words
                            .get(k + j)
                            .and_then(|w| w.parse::<f64>().ok())
                            .filter(|x| *x > 0.0 && x.is_finite())
                    };
                    match (n(1), n(2)) {
                        (Some(w), Some(h)) => {
                            frame.page = Some(glam::DVec2::new(w, h));
                            k += 3;
                        }
                        _ => ok = false,
                    }
                }
                _ => ok = false,
            }
        }
        if ok {
            doc.frame = frame;
        } else {
            doc.warnings.push(Warning {
                line: Some(i + 1),
                message: format!(
                    "'{line}' is not 'unit U page W H' with a known unit and a positive page: the frame is ignored"
                ),
            });
        }
        return;
    }
}

/// Reads OBJ bytes, which must be UTF-8 (ASCII in practice), leniently.
pub fn read_bytes(bytes: &[u8]) -> Result<Document, Error> {
    read_bytes_with(bytes, &ReadOptions::default())
}

/// Reads OBJ bytes with options.
pub fn read_bytes_with(bytes: &[u8], opts: &ReadOptions) -> Result<Document, Error> {
    match std::str::from_utf8(bytes) {
        Ok(t) => read_with(t, opts),
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = good.iter().filter(|b| **b == b'\n').count() + 1;
            let column =
                good.len() - good.iter().rposition(|b| *b == b'\n').map_or(0, |p| p + 1) + 1;
            Err(Error::Syntax {
                line,
                column,
                message: "the file is not valid UTF-8".into(),
            })
        }
    }
}

/// The free-form curve types of `cstype`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Bezier,
    BSpline,
    Cardinal,
    Taylor,
    BMatrix,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Bezier => "bezier",
            Kind::BSpline => "bspline",
            Kind::Cardinal => "cardinal",
            Kind::Taylor => "taylor",
            Kind::BMatrix => "bmatrix",
        }
    }
}

/// One logical line: physical lines joined at trailing backslashes, comments removed.
struct Logical<'a> {
    text: Cow<'a, str>,
    /// (offset in `text`, physical line, byte offset of that piece in its physical line)
    pieces: Vec<(usize, usize, usize)>,
    line: usize,
}

impl Logical<'_> {
    /// The 1-based (line, column) of a byte offset in the logical text.
    fn position(&self, offset: usize) -> (usize, usize) {
        let mut at = (self.line, offset + 1);
        for &(start, line, base) in &self.pieces {
            if offset >= start {
                at = (line, offset - start + base + 1);
            }
        }
        at
    }
}

fn strip_comment(line: &str) -> &str {
    let line = line.strip_suffix('\r').unwrap_or(line);
    match line.find('#') {
        Some(i) => &line[..i],
        None => line,
    }
}

/// The logical lines of a text: physical lines joined at trailing backslashes, comments
/// removed. A `v` line without comment or continuation is parsed on the spot (the hot
/// path of large files) and handed over as a vertex instead.
enum Item<'a> {
    Line(Logical<'a>),
    Vertex(DVec4),
}

fn for_each_line<'a>(
    text: &'a str,
    mut f: impl FnMut(Item<'a>) -> Result<(), Error>,
) -> Result<(), Error> {
    // A final newline ends the last line; it does not start an empty one.
    let body = text.strip_suffix('\n').unwrap_or(text);
    let mut pending: Option<Logical> = None;
    for (i, raw) in body.split('\n').enumerate() {
        let line_no = i + 1;
        if pending.is_none() && raw.starts_with("v ") && !raw.contains(['#', '\\']) {
            if let Some(v) = fast_vertex(raw) {
                f(Item::Vertex(v))?;
                continue;
            }
        }
        let body = strip_comment(raw);
        let trimmed = body.trim_end();
        let (content, continues) = match trimmed.strip_suffix('\\') {
            Some(c) => (c, true),
            None => (body, false),
        };
        let joined = match pending.take() {
            Some(mut p) => {
                let start = p.text.len() + 1;
                let mut s = p.text.into_owned();
                s.push(' ');
                s.push_str(content);
                p.pieces.push((start, line_no, 0));
                p.text = Cow::Owned(s);
                p
            }
            None => Logical {
                text: Cow::Borrowed(content),
                pieces: Vec::new(),
                line: line_no,
            },
        };
        if continues {
            pending = Some(joined);
        } else {
            f(Item::Line(joined))?;
        }
    }
    if let Some(p) = pending {
        let (line, column) = p.position(p.text.len());
        return Err(Error::Syntax {
            line,
            column,
            message: "a line continuation (trailing backslash) at the end of the file".into(),
        });
    }
    Ok(())
}

/// `v x y z [w]` with finite numbers, or `None` (the general path then reports the error).
fn fast_vertex(line: &str) -> Option<DVec4> {
    let mut it = line[2..].split_ascii_whitespace();
    let mut c = [0.0, 0.0, 0.0, 1.0];
    let mut n = 0;
    for tok in it.by_ref().take(4) {
        let x: f64 = tok.parse().ok()?;
        if !x.is_finite() {
            return None;
        }
        c[n] = x;
        n += 1;
    }
    (n >= 3 && it.next().is_none()).then(|| DVec4::from_array(c))
}

/// Whitespace-separated tokens with their byte offsets.
fn tokens(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let bytes = text.as_bytes();
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i >= bytes.len() {
            return None;
        }
        let start = i;
        while i < bytes.len() && !bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        Some((start, &text[start..i]))
    })
}

struct Curve {
    line: usize,
    column: usize,
    u0: f64,
    u1: f64,
    /// Resolved 0-based indices into `v` (or `vp` for `curv2`).
    indices: Vec<usize>,
    two_d: bool,
    parm: Option<(usize, Vec<f64>)>,
}

#[derive(Default)]
struct Reader {
    v: Vec<DVec4>,
    vp: Vec<DVec3>,
    vt: usize,
    vn: usize,
    faces: usize,
    points: usize,
    /// A bound on the control points of the curves built so far.
    curve_points: usize,
    object: Option<String>,
    group: Option<String>,
    polylines: Option<Path>,
    rational: bool,
    kind: Option<Kind>,
    degree: Option<usize>,
    bmat: Option<Vec<f64>>,
    step: Option<usize>,
    curve: Option<Curve>,
    in_surface: Option<usize>,
    doc: Document,
    /// Stop at the first problem.
    strict: bool,
    /// Lenient: a curve statement failed; its `parm` and `end` statements are passed over.
    skip_to_end: bool,
    /// The error is a limit on the work, never passed over.
    fatal: bool,
}

type Tok<'a> = (usize, &'a str);

impl Reader {
    fn run(mut self, text: &str) -> Result<Document, Error> {
        for_each_line(text, |item| match item {
            Item::Vertex(v) => {
                if self.in_surface.is_none() {
                    self.v.push(v);
                }
                Ok(())
            }
            Item::Line(l) => match self.statement(&l) {
                Err(Error::Syntax { line, message, .. }) if !self.strict && !self.fatal => {
                    self.pass_over(&l, line, message);
                    Ok(())
                }
                r => r,
            },
        })?;
        if let Some(c) = &self.curve {
            let message = "the curve has no 'end' statement before the end of the file";
            if self.strict {
                return Err(Error::Syntax {
                    line: c.line,
                    column: c.column,
                    message: message.into(),
                });
            }
            self.doc.warnings.push(Warning {
                line: Some(c.line),
                message: format!("{message}: passed over"),
            });
            self.curve = None;
        }
        self.flush_polylines();
        let mut counts = Vec::new();
        for (n, what) in [
            (self.faces, "faces (f, fo)"),
            (self.points, "point elements (p)"),
        ] {
            if n > 0 {
                counts.push(format!("{n} {what}"));
            }
        }
        if !counts.is_empty() {
            self.doc.warnings.push(Warning {
                line: None,
                message: format!(
                    "skipped {}: batten reads curves; use a mesh reader such as tobj for these",
                    counts.join(", ")
                ),
            });
        }
        Ok(self.doc)
    }

    fn err(l: &Logical, offset: usize, message: impl Into<String>) -> Error {
        let (line, column) = l.position(offset);
        Error::Syntax {
            line,
            column,
            message: message.into(),
        }
    }

    /// Lenient reading: the statement `l` broke a rule (`message`, at `line`); it is passed
    /// over with a warning, keeping vertex indices and dropping a curve it was part of.
    fn pass_over(&mut self, l: &Logical, line: usize, message: String) {
        let kw = tokens(&l.text).next().map_or("", |(_, k)| k);
        match kw {
            // The index stays taken: elements that use it fail (not finite) in turn.
            "v" => self.v.push(DVec4::splat(f64::NAN)),
            "vp" => self.vp.push(DVec3::splat(f64::NAN)),
            _ => {}
        }
        let in_curve = self.curve.is_some() || matches!(kw, "curv" | "curv2" | "parm");
        let what = if in_curve && kw != "end" {
            self.curve = None;
            self.skip_to_end = true;
            "the curve passed over"
        } else if kw == "end" {
            "the curve passed over"
        } else {
            "the statement passed over"
        };
        self.doc.warnings.push(Warning {
            line: Some(line),
            message: format!("{message}: {what}"),
        });
    }

    fn statement(&mut self, l: &Logical) -> Result<(), Error> {
        let text: &str = &l.text;
        let mut toks = tokens(text);
        let Some((kw_at, kw)) = toks.next() else {
            return Ok(());
        };
        if self.skip_to_end && matches!(kw, "parm" | "end") {
            self.skip_to_end = kw != "end";
            return Ok(());
        }
        let args: Vec<Tok> = toks.collect();
        if let Some(start) = self.in_surface {
            // Inside an unsupported surface: skip to its end.
            if kw == "end" {
                self.in_surface = None;
                self.doc.warnings.push(Warning {
                    line: Some(start),
                    message: "free-form surface (surf) not supported: skipped to its 'end'".into(),
                });
            }
            return Ok(());
        }
        match kw {
            "v" => {
                let c = self.floats(l, &args, 3, 4, "v x y z [w]")?;
                self.v.push(DVec4::new(
                    c[0],
                    c[1],
                    c[2],
                    c.get(3).copied().unwrap_or(1.0),
                ));
            }
            "vp" => {
                let c = self.floats(l, &args, 1, 3, "vp u [v] [w]")?;
                self.vp.push(DVec3::new(
                    c[0],
                    c.get(1).copied().unwrap_or(0.0),
                    c.get(2).copied().unwrap_or(1.0),
                ));
            }
            "vt" => self.vt += 1,
            "vn" => self.vn += 1,
            "f" | "fo" => self.faces += 1,
            "p" => self.points += 1,
            "l" => self.polyline(l, kw_at, &args)?,
            "o" => {
                self.flush_polylines();
                self.object = Some(name_of(&args));
            }
            "g" => {
                self.flush_polylines();
                self.group = Some(name_of(&args));
            }
            "cstype" => self.cstype(l, kw_at, &args)?,
            "deg" => {
                let (at, t) = *args
                    .first()
                    .ok_or_else(|| Self::err(l, kw_at, "deg needs a degree"))?;
                let d = parse_uint(t)
                    .ok_or_else(|| Self::err(l, at, format!("deg: '{t}' is not a whole number")))?;
                if d == 0 || d > MAX_DEGREE {
                    return Err(Self::err(
                        l,
                        at,
                        format!(
                            "degree {d}: must be 1 to {MAX_DEGREE} (the specification's maximum)"
                        ),
                    ));
                }
                self.degree = Some(d);
                self.bmat = None;
            }
            "bmat" => self.bmat(l, kw_at, &args)?,
            "step" => {
                let (at, t) = *args
                    .first()
                    .ok_or_else(|| Self::err(l, kw_at, "step needs a step size"))?;
                let s = parse_uint(t).filter(|s| *s > 0).ok_or_else(|| {
                    Self::err(l, at, format!("step: '{t}' is not a positive whole number"))
                })?;
                self.step = Some(s);
            }
            "curv" | "curv2" => self.curv(l, kw_at, kw == "curv2", &args)?,
            "parm" => self.parm(l, kw_at, &args)?,
            "end" => self.end(l, kw_at)?,
            "surf" => self.in_surface = Some(l.line),
            "trim" | "hole" | "scrv" | "sp" | "con" => self.doc.warnings.push(Warning {
                line: Some(l.line),
                message: format!(
                    "'{kw}' (surface trimming and connectivity) not supported: ignored"
                ),
            }),
            "s" | "usemtl" | "mtllib" | "lod" | "ctech" | "stech" | "bevel" | "c_interp"
            | "d_interp" | "maplib" | "usemap" | "shadow_obj" | "trace_obj" | "mg" | "call"
            | "csh" => {}
            other => self.doc.warnings.push(Warning {
                line: Some(l.line),
                message: format!("unknown statement '{other}': ignored"),
            }),
        }
        Ok(())
    }

    fn floats(
        &self,
        l: &Logical,
        args: &[Tok],
        min: usize,
        max: usize,
        form: &str,
    ) -> Result<Vec<f64>, Error> {
        if args.len() < min || args.len() > max {
            let at = args.get(max).or(args.last()).map_or(0, |a| a.0);
            return Err(Self::err(
                l,
                at,
                format!("expected '{form}', found {} numbers", args.len()),
            ));
        }
        args.iter().map(|&(at, t)| number(l, at, t)).collect()
    }

    fn index(
        &self,
        l: &Logical,
        at: usize,
        tok: &str,
        count: usize,
        what: &str,
    ) -> Result<usize, Error> {
        let head = tok.split('/').next().unwrap_or("");
        let i: i64 = head
            .parse()
            .map_err(|_| Self::err(l, at, format!("'{tok}' is not a vertex index")))?;
        let n = count as i64;
        let resolved = if i > 0 { i - 1 } else { n + i };
        if i == 0 || resolved < 0 || resolved >= n {
            return Err(Self::err(
                l,
                at,
                format!(
                    "{what} index {i} is out of range: {count} defined so far (indices are 1-based, negative ones count back from the last)"
                ),
            ));
        }
        Ok(resolved as usize)
    }

    fn polyline(&mut self, l: &Logical, kw_at: usize, args: &[Tok]) -> Result<(), Error> {
        if args.len() < 2 {
            return Err(Self::err(
                l,
                kw_at,
                format!(
                    "a line element needs at least 2 vertices, found {}",
                    args.len()
                ),
            ));
        }
        let idx = args
            .iter()
            .map(|&(at, t)| self.index(l, at, t, self.v.len(), "vertex"))
            .collect::<Result<Vec<_>, _>>()?;
        let pts: Vec<DVec3> = idx.iter().map(|i| self.v[*i].truncate()).collect();
        if let Some(k) = pts.iter().position(|p| !p.is_finite()) {
            return Err(Self::err(
                l,
                args[k].0,
                format!(
                    "vertex {} is not finite (a vertex that did not read)",
                    args[k].1
                ),
            ));
        }
        let segments = pts
            .windows(2)
            .map(|w| Segment::Line([w[0], w[1]]))
            .collect();
        let closed = idx.len() > 2 && idx[0] == idx[idx.len() - 1];
        let path = self.polylines.get_or_insert_with(|| Path {
            name: self.object.clone().or_else(|| self.group.clone()),
            metadata: self
                .group
                .iter()
                .map(|g| ("group".to_string(), g.clone()))
                .collect(),
            source: Some(CurveSource {
                kind: CurveKind::Polyline,
                degree: 1,
                rational: false,
            }),
            ..Path::default()
        });
        path.subpaths.push(Subpath::new(segments, closed));
        Ok(())
    }

    fn flush_polylines(&mut self) {
        if let Some(p) = self.polylines.take() {
            self.doc.paths.push(p);
        }
    }

    fn cstype(&mut self, l: &Logical, kw_at: usize, args: &[Tok]) -> Result<(), Error> {
        let (rational, rest) = match args.first() {
            Some((_, "rat")) => (true, &args[1..]),
            _ => (false, args),
        };
        let &(at, t) = rest.first().ok_or_else(|| {
            Self::err(
                l,
                kw_at,
                "cstype needs a type: bmatrix, bezier, bspline, cardinal or taylor",
            )
        })?;
        let kind = match t {
            "bezier" => Kind::Bezier,
            "bspline" => Kind::BSpline,
            "cardinal" => Kind::Cardinal,
            "taylor" => Kind::Taylor,
            "bmatrix" => Kind::BMatrix,
            other => {
                return Err(Self::err(
                    l,
                    at,
                    format!(
                        "unknown curve type '{other}': expected bmatrix, bezier, bspline, cardinal or taylor"
                    ),
                ));
            }
        };
        self.rational = rational;
        self.kind = Some(kind);
        Ok(())
    }

    fn bmat(&mut self, l: &Logical, kw_at: usize, args: &[Tok]) -> Result<(), Error> {
        let Some(&(at, dir)) = args.first() else {
            return Err(Self::err(
                l,
                kw_at,
                "bmat needs a direction (u or v) and a matrix",
            ));
        };
        if dir == "v" {
            self.doc.warnings.push(Warning {
                line: Some(l.line),
                message: "'bmat v' applies to surfaces only: ignored".into(),
            });
            return Ok(());
        }
        if dir != "u" {
            return Err(Self::err(
                l,
                at,
                format!("bmat: direction '{dir}' must be u or v"),
            ));
        }
        let Some(d) = self.degree else {
            return Err(Self::err(
                l,
                kw_at,
                "bmat before deg: the specification requires the degree first, to size the matrix",
            ));
        };
        let values = args[1..]
            .iter()
            .map(|&(at, t)| number(l, at, t))
            .collect::<Result<Vec<_>, _>>()?;
        if values.len() != (d + 1) * (d + 1) {
            return Err(Self::err(
                l,
                kw_at,
                format!(
                    "bmat u for degree {d} needs {} values, found {}",
                    (d + 1) * (d + 1),
                    values.len()
                ),
            ));
        }
        self.bmat = Some(values);
        Ok(())
    }

    fn curv(&mut self, l: &Logical, kw_at: usize, two_d: bool, args: &[Tok]) -> Result<(), Error> {
        if let Some(c) = &self.curve {
            return Err(Self::err(
                l,
                kw_at,
                format!(
                    "a new curve starts before the curve at line {} has its 'end'",
                    c.line
                ),
            ));
        }
        if self.kind.is_none() {
            return Err(Self::err(
                l,
                kw_at,
                "curv before cstype: the curve type is not known",
            ));
        }
        let (u_args, idx_args) = if two_d {
            (&args[..0], args)
        } else {
            (args.get(..2).unwrap_or(args), args.get(2..).unwrap_or(&[]))
        };
        let (u0, u1) = if two_d {
            (f64::NAN, f64::NAN)
        } else {
            if u_args.len() < 2 {
                return Err(Self::err(
                    l,
                    kw_at,
                    "curv needs 'u0 u1' and at least two control point indices",
                ));
            }
            let u0 = number(l, u_args[0].0, u_args[0].1)?;
            let u1 = number(l, u_args[1].0, u_args[1].1)?;
            if u1 <= u0 {
                return Err(Self::err(
                    l,
                    u_args[1].0,
                    format!("curv: the end parameter {u1} must be greater than the start {u0}"),
                ));
            }
            (u0, u1)
        };
        if idx_args.len() < 2 {
            return Err(Self::err(
                l,
                kw_at,
                format!(
                    "a curve needs at least 2 control points, found {}",
                    idx_args.len()
                ),
            ));
        }
        let (count, what) = if two_d {
            (self.vp.len(), "parameter vertex (vp)")
        } else {
            (self.v.len(), "vertex")
        };
        let indices = idx_args
            .iter()
            .map(|&(at, t)| self.index(l, at, t, count, what))
            .collect::<Result<Vec<_>, _>>()?;
        let (line, column) = l.position(kw_at);
        self.curve = Some(Curve {
            line,
            column,
            u0,
            u1,
            indices,
            two_d,
            parm: None,
        });
        Ok(())
    }

    fn parm(&mut self, l: &Logical, kw_at: usize, args: &[Tok]) -> Result<(), Error> {
        let Some(&(at, dir)) = args.first() else {
            return Err(Self::err(
                l,
                kw_at,
                "parm needs a direction (u or v) and values",
            ));
        };
        let Some(curve) = self.curve.as_mut() else {
            return Err(Self::err(
                l,
                kw_at,
                "parm outside a curve (no curv before it)",
            ));
        };
        match dir {
            "u" => {}
            "v" => {
                self.doc.warnings.push(Warning {
                    line: Some(l.line),
                    message: "'parm v' applies to surfaces only: ignored".into(),
                });
                return Ok(());
            }
            other => {
                return Err(Self::err(
                    l,
                    at,
                    format!("parm: direction '{other}' must be u or v"),
                ));
            }
        }
        let values = args[1..]
            .iter()
            .map(|&(at, t)| number(l, at, t))
            .collect::<Result<Vec<_>, _>>()?;
        let (line, _) = l.position(kw_at);
        curve.parm = Some((line, values));
        Ok(())
    }

    fn end(&mut self, l: &Logical, kw_at: usize) -> Result<(), Error> {
        let Some(curve) = self.curve.take() else {
            return Err(Self::err(l, kw_at, "'end' without a curve to end"));
        };
        // A curve becomes up to (degree + 1) Bezier points per control point (a B-spline
        // or a basis matrix of step 1, one segment per point): bound the total before
        // anything is built. Cardinal curves are cubic whatever `deg` says.
        let per_point = match self.kind {
            Some(Kind::Cardinal) => 4,
            _ => self.degree.unwrap_or(3).min(MAX_DEGREE) + 1,
        };
        self.curve_points = self
            .curve_points
            .saturating_add(curve.indices.len().saturating_mul(per_point));
        if self.curve_points > super::MAX_CONTROL_POINTS {
            self.fatal = true;
            return Err(Error::Syntax {
                line: curve.line,
                column: curve.column,
                message: format!(
                    "the curves so far would hold more than {} control points",
                    super::MAX_CONTROL_POINTS
                ),
            });
        }
        let path = self.build(&curve).map_err(|message| Error::Syntax {
            line: curve.line,
            column: curve.column,
            message,
        })?;
        self.flush_polylines();
        self.doc.paths.push(path);
        Ok(())
    }

    /// Builds the path of a finished curve; errors are the rule that was broken.
    fn build(&self, c: &Curve) -> Result<Path, String> {
        let kind = self.kind.ok_or("no cstype")?;
        let degree = if kind == Kind::Cardinal {
            3
        } else {
            self.degree
                .ok_or(format!("{} curve without deg", kind.name()))?
        };
        let (_, parm) = c
            .parm
            .clone()
            .ok_or(format!("{} curve without 'parm u'", kind.name()))?;
        let name = self.object.clone().or_else(|| self.group.clone());
        let mut metadata: Vec<(String, String)> = self
            .group
            .iter()
            .map(|g| ("group".to_string(), g.clone()))
            .collect();
        if c.two_d {
            metadata.push(("obj".into(), "curv2".into()));
        }
        let source_kind = match kind {
            Kind::Bezier => CurveKind::Bezier,
            Kind::Cardinal => CurveKind::CatmullRom,
            Kind::Taylor => CurveKind::Taylor,
            Kind::BMatrix => CurveKind::BasisMatrix {
                matrix: self.bmat.clone().unwrap_or_default(),
                step: self.step.unwrap_or(0),
            },
            Kind::BSpline => CurveKind::BSpline,
        };
        let points: Vec<DVec4> = c
            .indices
            .iter()
            .map(|&i| {
                if c.two_d {
                    let p = self.vp[i];
                    DVec4::new(p.x, p.y, 0.0, p.z)
                } else {
                    self.v[i]
                }
            })
            .collect();
        let spec = Spec {
            kind,
            degree,
            bmat: self.bmat.as_deref(),
            step: self.step,
            parm: &parm,
            u0: c.u0,
            u1: c.u1,
        };
        let segments = if kind == Kind::BSpline {
            let b = bspline(&points, degree, &parm, c.u0, c.u1, self.rational)?;
            let (lo, hi) = b.domain();
            (vec![Segment::BSpline(b)], vec![lo, hi])
        } else if self.rational {
            let h: Vec<DVec4> = points
                .iter()
                .map(|p| p.truncate().homogenize(p.w))
                .collect();
            if let Some(i) = points
                .iter()
                .position(|p| !(p.w > 0.0) && kind != Kind::Taylor)
            {
                return Err(format!(
                    "control point {} has weight {}: rational weights must be positive",
                    i + 1,
                    points[i].w
                ));
            }
            let (pieces, knots) = spec.pieces(&h)?;
            let segs = pieces
                .into_iter()
                .map(|b| {
                    RationalBezier::from_homogeneous(b)
                        .map(Segment::Rational)
                        .map_err(|e| format!("rational curve: {e}"))
                })
                .collect::<Result<Vec<_>, _>>()?;
            (segs, knots)
        } else {
            let p: Vec<DVec3> = points.iter().map(|p| p.truncate()).collect();
            let (pieces, knots) = spec.pieces(&p)?;
            (pieces.into_iter().map(Segment::Bezier).collect(), knots)
        };
        let (segs, knots) = segments;
        let sub = Subpath::with_knots(segs, false, knots)
            .map_err(|e| format!("parameter values: {e}"))?;
        Ok(Path {
            name,
            subpaths: vec![sub],
            metadata,
            source: Some(CurveSource {
                kind: source_kind,
                degree,
                rational: self.rational,
            }),
        })
    }
}

/// The rules of one curve: everything needed to cut its control points into Bezier pieces.
struct Spec<'a> {
    kind: Kind,
    degree: usize,
    bmat: Option<&'a [f64]>,
    step: Option<usize>,
    parm: &'a [f64],
    u0: f64,
    u1: f64,
}

impl Spec<'_> {
    /// The Bezier pieces over the evaluation range and their knots.
    fn pieces<V: Vector>(&self, p: &[V]) -> Result<(Vec<Bezier<V>>, Vec<f64>), String> {
        let n = self.degree;
        let k_pts = p.len();
        // Segments and the control points each uses.
        let (segments, stride, width) = match self.kind {
            Kind::Bezier => {
                if k_pts < n + 1 || (k_pts - 1) % n != 0 {
                    return Err(format!(
                        "bezier curve of degree {n} with {k_pts} control points: needs k*{n} + 1"
                    ));
                }
                ((k_pts - 1) / n, n, n + 1)
            }
            Kind::Cardinal => {
                if k_pts < 4 {
                    return Err(format!(
                        "cardinal curve with {k_pts} control points: needs at least 4"
                    ));
                }
                (k_pts - 3, 1, 4)
            }
            Kind::Taylor => {
                if k_pts % (n + 1) != 0 {
                    return Err(format!(
                        "taylor curve of degree {n} with {k_pts} coefficients: needs k*{}",
                        n + 1
                    ));
                }
                (k_pts / (n + 1), n + 1, n + 1)
            }
            Kind::BMatrix => {
                let s = self.step.ok_or("bmatrix curve without step")?;
                if self.bmat.is_none() {
                    return Err("bmatrix curve without 'bmat u'".into());
                }
                if k_pts < n + 1 || (k_pts - n - 1) % s != 0 {
                    return Err(format!(
                        "bmatrix curve of degree {n} and step {s} with {k_pts} control points: needs (k - 1)*{s} + {}",
                        n + 1
                    ));
                }
                ((k_pts - n - 1) / s + 1, s, n + 1)
            }
            Kind::BSpline => return Err("bspline curves are read by `bspline`".into()),
        };
        if self.parm.len() != segments + 1 {
            return Err(format!(
                "{} curve with {segments} segments needs {} parameter values, found {}",
                self.kind.name(),
                segments + 1,
                self.parm.len()
            ));
        }
        if let Some(i) = self.parm.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!(
                "parm values must increase: {} is followed by {}",
                self.parm[i],
                self.parm[i + 1]
            ));
        }
        let cr = Conversion::new(&Basis::CatmullRom, &Basis::Bezier);
        let mut pieces = Vec::with_capacity(segments);
        for s in 0..segments {
            let g = &p[s * stride..s * stride + width];
            let b = match self.kind {
                Kind::Bezier => Bezier::from_slice(g),
                Kind::Cardinal => Bezier::from_slice(&cr.apply(&[g[0], g[1], g[2], g[3]])),
                Kind::Taylor => Bezier::from_monomial(g),
                _ => Bezier::from_monomial(&crate::basis::matrix_to_monomial(
                    g,
                    self.bmat.unwrap_or(&[]),
                )),
            }
            .map_err(|e| format!("segment {s}: {e}"))?;
            pieces.push(b);
        }
        clip(pieces, self.parm, self.u0, self.u1)
    }
}

/// Keeps the parts of the pieces (over `knots[i]..knots[i+1]`) inside `[u0, u1]`.
fn clip<V: Vector>(
    pieces: Vec<Bezier<V>>,
    knots: &[f64],
    u0: f64,
    u1: f64,
) -> Result<(Vec<Bezier<V>>, Vec<f64>), String> {
    if u0.is_nan() {
        return Ok((pieces, knots.to_vec()));
    }
    let (lo, hi) = (knots[0], knots[knots.len() - 1]);
    if u0 < lo || u1 > hi {
        return Err(format!(
            "curv range [{u0}, {u1}] lies outside the parameter values [{lo}, {hi}]"
        ));
    }
    let mut out = Vec::new();
    let mut out_knots = Vec::new();
    for (i, b) in pieces.into_iter().enumerate() {
        let (a, c) = (knots[i], knots[i + 1]);
        let (s, e) = (a.max(u0), c.min(u1));
        if s >= e {
            continue;
        }
        if out_knots.is_empty() {
            out_knots.push(s);
        }
        out_knots.push(e);
        out.push(if s == a && e == c {
            b
        } else {
            b.subsegment((s - a) / (c - a), (e - a) / (c - a))
        });
    }
    Ok((out, out_knots))
}

/// The B-spline of a `cstype [rat] bspline` curve as the file gives it, checked against
/// the specification's conditions (knots = points + degree + 1, non-decreasing, multiplicity
/// at most `degree + 1` at the ends and `degree` inside, the `curv` range inside the knots'
/// domain), cut to the `curv` range where that is smaller than the domain.
fn bspline(
    points: &[DVec4],
    n: usize,
    x: &[f64],
    u0: f64,
    u1: f64,
    rational: bool,
) -> Result<crate::bspline::BSpline<DVec3>, String> {
    let k = points.len();
    if k < n + 1 {
        return Err(format!(
            "bspline curve of degree {n} with {k} control points: needs at least {}",
            n + 1
        ));
    }
    if x.len() != k + n + 1 {
        return Err(format!(
            "bspline curve of degree {n} with {k} control points needs {} knots (points + degree + 1), found {}",
            k + n + 1,
            x.len()
        ));
    }
    if let Some(i) = x.windows(2).position(|w| w[1] < w[0]) {
        return Err(format!(
            "bspline knots must not decrease: {} is followed by {}",
            x[i],
            x[i + 1]
        ));
    }
    // Multiplicity at most n + 1 at the ends and n inside (specification conditions 2-4).
    let mut i = 0;
    while i < x.len() {
        let m = x[i..].iter().take_while(|v| **v == x[i]).count();
        let end = i == 0 || i + m == x.len();
        if m > n + 1 || (!end && m > n) {
            return Err(format!(
                "bspline knot {} has multiplicity {m}: at most {} allowed {}",
                x[i],
                if end { n + 1 } else { n },
                if end { "at an end" } else { "inside" }
            ));
        }
        i += m;
    }
    let (lo, hi) = (x[n], x[k]);
    if !(u0.is_nan() || u0 >= lo && u1 <= hi) {
        return Err(format!(
            "curv range [{u0}, {u1}] must lie inside the knot range [{lo}, {hi}] (specification condition 5)"
        ));
    }
    if let Some(i) = points.iter().position(|p| rational && !(p.w > 0.0)) {
        return Err(format!(
            "control point {} has weight {}: rational weights must be positive",
            i + 1,
            points[i].w
        ));
    }
    let pts = points.iter().map(|p| p.truncate()).collect();
    let weights = rational.then(|| points.iter().map(|p| p.w).collect());
    let mut b = crate::bspline::BSpline::new(n, x.to_vec(), pts, weights)
        .map_err(|e| format!("bspline curve: {e}"))?;
    if !u0.is_nan() {
        if u1 < hi {
            b = b.split_at(u1).map_err(|e| format!("curv range: {e}"))?.0;
        }
        if u0 > lo {
            b = b.split_at(u0).map_err(|e| format!("curv range: {e}"))?.1;
        }
    }
    Ok(b)
}

fn name_of(args: &[Tok]) -> String {
    args.iter().map(|(_, t)| *t).collect::<Vec<_>>().join(" ")
}

fn parse_uint(t: &str) -> Option<usize> {
    t.parse::<usize>().ok()
}

/// A finite number, or an error at its place.
fn number(l: &Logical, at: usize, t: &str) -> Result<f64, Error> {
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(Reader::err(
            l,
            at,
            format!("'{t}' is not a finite number: NaN and infinities are rejected"),
        )),
        Err(_) => Err(Reader::err(l, at, format!("'{t}' is not a number"))),
    }
}

/// The curve type [`write()`] produces.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum CurveType {
    /// Each path's own type from [`Path::source`] (Bezier where there is none).
    Source,
    /// `cstype bezier` (the default).
    #[default]
    Bezier,
    /// `cstype cardinal`: only where the path is exactly a Catmull-Rom spline; otherwise an
    /// error names the joint.
    Cardinal,
    /// `cstype taylor`: monomial coefficients per segment.
    Taylor,
    /// `cstype bmatrix` with the Hermite matrix (rows p0, t0, p1, t1) and step 2: only where
    /// the path is C1 in each segment's own parameter.
    Hermite,
    /// `cstype bmatrix` with any matrix in OBJ layout and a step.
    BasisMatrix {
        /// `(n + 1)^2` entries, column index fastest (row = control point, column = power).
        matrix: Vec<f64>,
        /// The step.
        step: usize,
    },
    /// `cstype bspline`: a B-spline segment as it is (its degree, knots, weights and
    /// control points); other curves as one B-spline through their pieces with the minimal
    /// knot vector (knots removed where the joints' continuity allows, within the
    /// tolerance).
    BSpline,
}

/// The OBJ Hermite basis matrix (rows p0, t0, p1, t1; columns 1, t, t^2, t^3).
pub const HERMITE_BMAT: [f64; 16] = [
    1.0, 0.0, -3.0, 2.0, //
    0.0, 1.0, -2.0, 1.0, //
    0.0, 0.0, 3.0, -2.0, //
    0.0, 0.0, -1.0, 1.0,
];

/// Settings for [`write()`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct WriteOptions {
    /// The curve type.
    pub curve_type: CurveType,
    /// Relative tolerance (times the path's size, not a distance) for deciding that
    /// control points shared by neighbouring segments agree, for the types that share
    /// them. Default 1e-9.
    pub relative_tolerance: f64,
    /// Also write each closed planar path as a triangle mesh (`v` and `f` under `o
    /// NAME_fill`, even-odd fill, see [`crate::fill`]), its curves flattened within this
    /// distance. Default `None`: curves only.
    #[cfg(feature = "fill")]
    pub fill: Option<f64>,
}

crate::options::setters!(WriteOptions {
    with_curve_type => curve_type: CurveType,
    with_relative_tolerance => relative_tolerance: f64,
    #[cfg(feature = "fill")]
    with_fill => fill: Option<f64>,
});

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            curve_type: CurveType::Bezier,
            relative_tolerance: 1e-9,
            #[cfg(feature = "fill")]
            fill: None,
        }
    }
}

/// Writes the paths as OBJ text: polylines as `l`, curves as free-form curves of the chosen
/// type, names as `o` and groups as `g`.
///
/// The paths are written in the model frame (y up, in the document's unit); the unit and
/// the page, which OBJ has no statement for, go in a comment that [`read()`] gives back.
pub fn write(
    paths: &[Path],
    frame: &super::Frame,
    opts: &WriteOptions,
    out: &mut impl std::io::Write,
) -> Result<(), Error> {
    let text = to_string(paths, frame, opts)?;
    out.write_all(text.as_bytes())?;
    Ok(())
}

/// [`write()`] into a string.
pub fn to_string(
    paths: &[Path],
    frame: &super::Frame,
    opts: &WriteOptions,
) -> Result<String, Error> {
    let mut w = Writer {
        text: String::from("# written by batten\n"),
        vertices: 0,
    };
    if frame.unit != super::Unit::Unitless || frame.page.is_some() {
        w.text.push_str(FRAME_COMMENT);
        if frame.unit != super::Unit::Unitless {
            w.text.push_str(&format!(" unit {}", frame.unit.symbol()));
        }
        if let Some(p) = frame.page {
            w.text
                .push_str(&format!(" page {} {}", fmt_f64(p.x), fmt_f64(p.y)));
        }
        w.text.push('\n');
    }
    let paths = &*frame.model_paths(paths);
    for (pi, path) in paths.iter().enumerate() {
        if let Some(name) = &path.name {
            w.text.push_str(&format!("o {}\n", one_word(name)));
        }
        if let Some((_, g)) = path.metadata.iter().find(|(k, _)| k == "group") {
            w.text.push_str(&format!("g {}\n", one_word(g)));
        }
        let ty = match &opts.curve_type {
            CurveType::Source => match path.source.as_ref().map(|s| &s.kind) {
                Some(CurveKind::CatmullRom) => CurveType::Cardinal,
                Some(CurveKind::Taylor) => CurveType::Taylor,
                Some(CurveKind::BSpline) => CurveType::BSpline,
                Some(CurveKind::Hermite) => CurveType::Hermite,
                Some(CurveKind::BasisMatrix { matrix, step }) if !matrix.is_empty() => {
                    CurveType::BasisMatrix {
                        matrix: matrix.clone(),
                        step: *step,
                    }
                }
                _ => CurveType::Bezier,
            },
            other => other.clone(),
        };
        let keep_rat = path.source.as_ref().is_some_and(|s| s.rational);
        for sub in &path.subpaths {
            if sub.segments.is_empty() {
                continue;
            }
            if sub.segments.iter().all(|s| matches!(s, Segment::Line(_))) {
                w.polyline(sub);
            } else {
                w.curve(sub, &ty, keep_rat, opts.relative_tolerance)
                    .map_err(|message| Error::Unrepresentable { path: pi, message })?;
            }
        }
    }
    #[cfg(feature = "fill")]
    if let Some(tol) = opts.fill {
        for p in paths {
            if let Ok(m) = crate::fill::fill_path(p, tol) {
                if !m.triangles.is_empty() {
                    let name = p.name.as_ref().map(|n| format!("{}_fill", one_word(n)));
                    w.text.push_str(&mesh_to_string(&m, name.as_deref()));
                }
            }
        }
    }
    Ok(w.text)
}

/// A name as one OBJ word that reads back as written: runs of whitespace and control
/// characters become `_`, and so do `#` (a comment to the end of the line) and `\` (a
/// trailing one continues the line).
fn one_word(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut gap = false;
    for c in s.chars() {
        if c.is_whitespace() || c.is_control() {
            gap = !out.is_empty();
            continue;
        }
        if gap {
            out.push('_');
            gap = false;
        }
        out.push(if c == '#' || c == '\\' { '_' } else { c });
    }
    out
}

struct Writer {
    text: String,
    vertices: usize,
}

impl Writer {
    fn vertex(&mut self, p: DVec3, w: Option<f64>) -> usize {
        self.vertices += 1;
        let mut line = format!("v {} {} {}", fmt_f64(p.x), fmt_f64(p.y), fmt_f64(p.z));
        if let Some(w) = w {
            line.push(' ');
            line.push_str(&fmt_f64(w));
        }
        line.push('\n');
        self.text.push_str(&line);
        self.vertices
    }

    /// `cstype [rat] bspline` with the curve's own degree, knots, weights and control
    /// points (weight 1 written for a polynomial curve when `rational`).
    fn bspline(&mut self, b: &crate::bspline::BSpline<DVec3>, rational: bool) {
        let rational = rational || b.is_rational();
        let idx: Vec<String> = b
            .points()
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let w = rational.then(|| b.weights().map_or(1.0, |w| w[i]));
                self.vertex(*p, w).to_string()
            })
            .collect();
        let (lo, hi) = b.domain();
        let parm: Vec<String> = b.knots().iter().map(|x| fmt_f64(*x)).collect();
        self.text.push_str(&format!(
            "cstype {}bspline\ndeg {}\ncurv {} {} {}\nparm u {}\nend\n",
            if rational { "rat " } else { "" },
            b.degree(),
            fmt_f64(lo),
            fmt_f64(hi),
            idx.join(" "),
            parm.join(" ")
        ));
    }

    fn polyline(&mut self, sub: &Subpath) {
        let first = self.vertex(sub.segments[0].start(), None);
        let mut idx = vec![first];
        let n = sub.segments.len();
        for (k, s) in sub.segments.iter().enumerate() {
            let e = s.end();
            if sub.closed && k + 1 == n && e == sub.segments[0].start() {
                idx.push(first);
            } else {
                idx.push(self.vertex(e, None));
            }
        }
        let list: Vec<String> = idx.iter().map(|i| i.to_string()).collect();
        self.text.push_str(&format!("l {}\n", list.join(" ")));
    }

    /// Writes one subpath of curves (split where consecutive segments do not meet).
    fn curve(
        &mut self,
        sub: &Subpath,
        ty: &CurveType,
        keep_rat: bool,
        tol: f64,
    ) -> Result<(), String> {
        // A B-spline written as a B-spline is written as it is: same degree, knots, weights
        // and control points.
        if let ([Segment::BSpline(b)], CurveType::BSpline) = (sub.segments.as_slice(), ty) {
            self.bspline(b, keep_rat);
            return Ok(());
        }
        // Homogeneous Bezier pieces with their parameter intervals.
        let mut pieces: Vec<(Bezier<DVec4>, f64, f64)> = Vec::new();
        for (i, s) in sub.segments.iter().enumerate() {
            let (a, b) = match sub.knots() {
                Some(k) => (k[i], k[i + 1]),
                None => (i as f64, i as f64 + 1.0),
            };
            let hs: Vec<(Bezier<DVec4>, f64, f64)> = match s {
                Segment::Line([p, q]) => vec![(homog(&[*p, *q]), 0.0, 1.0)],
                Segment::Bezier(bz) => vec![(homog(bz.points()), 0.0, 1.0)],
                Segment::Rational(r) => vec![(r.homogeneous().clone(), 0.0, 1.0)],
                Segment::Arc(arc) => {
                    let rs = arc.to_rational();
                    let m = rs.len().max(1) as f64;
                    rs.iter()
                        .enumerate()
                        .map(|(j, r)| (r.homogeneous().clone(), j as f64 / m, (j + 1) as f64 / m))
                        .collect()
                }
                Segment::BSpline(_) => {
                    let t = s.piece_parameters();
                    s.pieces()
                        .iter()
                        .enumerate()
                        .map(|(j, piece)| {
                            let h = match piece {
                                Segment::Rational(r) => r.homogeneous().clone(),
                                other => homog(&other.control_points().unwrap_or_default()),
                            };
                            (h, t[j], t[j + 1])
                        })
                        .collect()
                }
            };
            for (h, x, y) in hs {
                pieces.push((h, a + (b - a) * x, a + (b - a) * y));
            }
        }
        let rational = keep_rat
            || pieces
                .iter()
                .any(|(h, _, _)| h.points().iter().any(|p| p.w != 1.0));
        let degree = pieces
            .iter()
            .map(|(h, _, _)| h.degree())
            .max()
            .unwrap_or(1)
            .max(1);
        let degree = match ty {
            CurveType::Cardinal | CurveType::Hermite => {
                if degree > 3 {
                    return Err(format!(
                        "a degree-{degree} curve cannot be written as a cubic ({ty:?})"
                    ));
                }
                3
            }
            CurveType::BasisMatrix { matrix, .. } => {
                let m = (matrix.len() as f64).sqrt() as usize;
                if m * m != matrix.len() || m < 2 || m - 1 < degree {
                    return Err(format!(
                        "basis matrix of {} entries does not fit degree {degree}",
                        matrix.len()
                    ));
                }
                m - 1
            }
            _ => degree,
        };
        let size = pieces
            .iter()
            .flat_map(|(h, _, _)| h.points().iter().map(|p| p.max_abs()))
            .fold(1e-300, f64::max);
        let tol = tol * size;
        // Runs of pieces that meet, for the types whose segments share control points;
        // Taylor and non-overlapping basis-matrix segments need not meet.
        let shares = match ty {
            CurveType::Taylor => false,
            CurveType::BasisMatrix { step, .. } => *step < degree + 1,
            _ => true,
        };
        let mut start = 0;
        for i in 1..=pieces.len() {
            let breaks = i == pieces.len()
                || (shares && V3::end(&pieces[i - 1].0).distance(V3::start(&pieces[i].0)) > tol);
            if breaks {
                let run: Vec<(Bezier<DVec4>, f64, f64)> = pieces[start..i]
                    .iter()
                    .map(|(h, a, b)| (h.elevate_to(degree), *a, *b))
                    .collect();
                self.run(&run, ty, degree, rational, tol)?;
                start = i;
            }
        }
        Ok(())
    }

    fn run(
        &mut self,
        run: &[(Bezier<DVec4>, f64, f64)],
        ty: &CurveType,
        n: usize,
        rational: bool,
        tol: f64,
    ) -> Result<(), String> {
        let mut knots: Vec<f64> = vec![run[0].1];
        knots.extend(run.iter().map(|r| r.2));
        if *ty == CurveType::BSpline {
            // One B-spline through the pieces, with the knots the joints' continuity allows
            // removed (within the tolerance): the minimal knot vector.
            if let Some(b) = minimal_bspline(run, &knots, rational, tol) {
                self.bspline(&b, rational);
                return Ok(());
            }
        }
        let (name, ctrl, parm, extra): (&str, Vec<DVec4>, Vec<f64>, String) = match ty {
            CurveType::Source | CurveType::Bezier | CurveType::BSpline => {
                let mut c = vec![run[0].0.points()[0]];
                for (h, _, _) in run {
                    c.extend_from_slice(&h.points()[1..]);
                }
                if *ty == CurveType::BSpline {
                    let mut x = vec![knots[0]; n + 1];
                    for t in &knots[1..knots.len() - 1] {
                        x.extend(std::iter::repeat_n(*t, n));
                    }
                    x.extend(std::iter::repeat_n(knots[knots.len() - 1], n + 1));
                    ("bspline", c, x, String::new())
                } else {
                    ("bezier", c, knots.clone(), String::new())
                }
            }
            CurveType::Taylor => {
                let c = run.iter().flat_map(|(h, _, _)| h.to_monomial()).collect();
                ("taylor", c, knots.clone(), String::new())
            }
            CurveType::Cardinal => {
                let conv = Conversion::new(&Basis::Bezier, &Basis::CatmullRom);
                let segs: Vec<Vec<DVec4>> = run
                    .iter()
                    .map(|(h, _, _)| {
                        let p = h.points();
                        conv.apply(&[p[0], p[1], p[2], p[3]]).to_vec()
                    })
                    .collect();
                let c =
                    crate::basis::join_overlapping(&segs, 1, tol, "cardinal (Catmull-Rom) curve")
                        .map_err(|e| e.to_string())?;
                ("cardinal", c, knots.clone(), String::new())
            }
            CurveType::Hermite | CurveType::BasisMatrix { .. } => {
                let (matrix, step): (Vec<f64>, usize) = match ty {
                    CurveType::BasisMatrix { matrix, step } => (matrix.clone(), *step),
                    _ => (HERMITE_BMAT.to_vec(), 2),
                };
                if step == 0 || step > n + 1 {
                    return Err(format!("bmatrix step {step} must be 1 to {}", n + 1));
                }
                let segs: Vec<Vec<DVec4>> = run
                    .iter()
                    .map(|(h, _, _)| crate::basis::monomial_to_matrix(&h.to_monomial(), &matrix))
                    .collect::<Option<_>>()
                    .ok_or("the basis matrix is singular")?;
                let c = crate::basis::join_overlapping(
                    &segs,
                    step,
                    tol,
                    "curve with this basis matrix and step",
                )
                .map_err(|e| e.to_string())?;
                let rows: Vec<String> = matrix.iter().map(|x| fmt_f64(*x)).collect();
                (
                    "bmatrix",
                    c,
                    knots.clone(),
                    format!("step {step}\nbmat u {}\n", rows.join(" ")),
                )
            }
        };
        let mut idx = Vec::with_capacity(ctrl.len());
        for h in &ctrl {
            if rational {
                let w = h.w;
                if !(w > 0.0) && name != "taylor" {
                    return Err(format!(
                        "a rational control point has weight {w}: OBJ weights must be positive"
                    ));
                }
                let p = if w != 0.0 {
                    DVec3::project(*h)
                } else {
                    h.truncate()
                };
                idx.push(self.vertex(p, Some(w)));
            } else {
                idx.push(self.vertex(h.truncate(), None));
            }
        }
        let rat = if rational { "rat " } else { "" };
        let list: Vec<String> = idx.iter().map(|i| i.to_string()).collect();
        let parm_s: Vec<String> = parm.iter().map(|x| fmt_f64(*x)).collect();
        self.text.push_str(&format!(
            "cstype {rat}{name}\ndeg {n}\n{extra}curv {} {} {}\nparm u {}\nend\n",
            fmt_f64(knots[0]),
            fmt_f64(knots[knots.len() - 1]),
            list.join(" "),
            parm_s.join(" ")
        ));
        Ok(())
    }
}

/// The B-spline through homogeneous Bezier pieces (all of one degree, meeting) over the
/// breakpoints, with every removable knot removed within `tol`.
fn minimal_bspline(
    run: &[(Bezier<DVec4>, f64, f64)],
    breaks: &[f64],
    rational: bool,
    tol: f64,
) -> Option<crate::bspline::BSpline<DVec3>> {
    use crate::bspline::BSpline;
    let b = if rational {
        let rs: Vec<RationalBezier<DVec3>> = run
            .iter()
            .map(|(h, _, _)| RationalBezier::from_homogeneous(h.clone()))
            .collect::<Result<_, _>>()
            .ok()?;
        BSpline::from_rational_pieces(&rs, breaks).ok()?
    } else {
        let bs: Vec<Bezier<DVec3>> = run
            .iter()
            .map(|(h, _, _)| Bezier::new(h.points().iter().map(|p| p.truncate()).collect()))
            .collect::<Result<_, _>>()
            .ok()?;
        BSpline::from_bezier(&bs, breaks).ok()?
    };
    Some(b.remove_knots(tol))
}

/// Helpers on homogeneous pieces.
struct V3;
impl V3 {
    fn start(h: &Bezier<DVec4>) -> DVec3 {
        DVec3::project(h.start())
    }
    fn end(h: &Bezier<DVec4>) -> DVec3 {
        DVec3::project(h.end())
    }
}

fn homog(p: &[DVec3]) -> Bezier<DVec4> {
    Bezier::from_slice(&p.iter().map(|q| q.homogenize(1.0)).collect::<Vec<_>>())
        .unwrap_or_else(|_| Bezier::from_slice(&[DVec4::W]).unwrap_or_else(|_| unreachable!()))
}

/// A triangle mesh as OBJ `v` and `f` lines under `o name`, with relative (negative)
/// indices, so that it can follow any OBJ text (e.g. [`to_string`]'s) unchanged.
#[cfg(feature = "fill")]
pub fn mesh_to_string(mesh: &crate::fill::Mesh, name: Option<&str>) -> String {
    let mut s = String::new();
    if let Some(n) = name {
        s.push_str(&format!("o {n}\n"));
    }
    for p in &mesh.positions {
        s.push_str(&format!(
            "v {} {} {}\n",
            fmt_f64(p.x),
            fmt_f64(p.y),
            fmt_f64(p.z)
        ));
    }
    let n = mesh.positions.len() as i64;
    for t in &mesh.triangles {
        let r = |i: u32| i as i64 - n;
        s.push_str(&format!("f {} {} {}\n", r(t[0]), r(t[1]), r(t[2])));
    }
    s
}
