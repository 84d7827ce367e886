//! The OBJ reader: statements to curves, each cut into Bezier pieces by its type's rules.

use super::lex::*;
use super::{FRAME_COMMENT, MAX_DEGREE};

/// Reads an OBJ text: its statements, then the frame comment.
pub(super) fn read_text(text: &str, strict: bool) -> Result<Document, Error> {
    let reader = Reader {
        strict,
        ..Reader::default()
    };
    let mut doc = reader.run(text)?;
    read_frame(text, &mut doc);
    Ok(doc)
}
use crate::basis::{Basis, Conversion};
use crate::bezier::{Bezier, RationalBezier};
use crate::io::{Document, Error, Warning};
use crate::path::{CurveKind, CurveSource, Path, Segment, Subpath};
use crate::vector::{DVec3, DVec4, Homogeneous, Vector};

/// The frame from the comment [`super::to_string`] writes, looked for in the comments that
/// open the file. The coordinates are the model frame's; a comment that does not parse is
/// warned about and ignored.
fn read_frame(text: &str, doc: &mut Document) {
    for (i, line) in text.lines().enumerate() {
        if !line.starts_with('#') {
            break;
        }
        let Some(rest) = line.strip_prefix(FRAME_COMMENT) else {
            continue;
        };
        let words: Vec<&str> = rest.split_ascii_whitespace().collect();
        let mut frame = crate::io::Frame::default();
        let mut ok = true;
        let mut k = 0;
        while k < words.len() && ok {
            match words[k] {
                "unit" => match words
                    .get(k + 1)
                    .and_then(|u| crate::io::Unit::from_symbol(u))
                {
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
        let i = match fast_index(tok.as_bytes()) {
            Some(i) => i,
            None => tok
                .split('/')
                .next()
                .unwrap_or("")
                .parse::<i64>()
                .map_err(|_| Self::err(l, at, format!("'{tok}' is not a vertex index")))?,
        };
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
        if self.curve_points > crate::io::MAX_CONTROL_POINTS {
            self.fatal = true;
            return Err(Error::Syntax {
                line: curve.line,
                column: curve.column,
                message: format!(
                    "the curves so far would hold more than {} control points",
                    crate::io::MAX_CONTROL_POINTS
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
                if k_pts < n + 1 || !(k_pts - 1).is_multiple_of(n) {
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
                if !k_pts.is_multiple_of(n + 1) {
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
                if k_pts < n + 1 || !(k_pts - n - 1).is_multiple_of(s) {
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

/// The whole number that opens an index token (`i`, `i/j`, `i//k`), as `str::parse::<i64>`
/// reads the part before the first '/': an optional sign and 1 to 18 digits (which cannot
/// overflow), or `None` for anything else, which the caller parses in full.
#[inline(always)]
fn fast_index(b: &[u8]) -> Option<i64> {
    let negative = b.first() == Some(&b'-');
    let start = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    let mut v: i64 = 0;
    let mut k = start;
    while let Some(&c @ b'0'..=b'9') = b.get(k) {
        if k - start == 18 {
            return None;
        }
        v = v * 10 + i64::from(c - b'0');
        k += 1;
    }
    (k > start && matches!(b.get(k), None | Some(b'/'))).then_some(if negative { -v } else { v })
}

fn parse_uint(t: &str) -> Option<usize> {
    t.parse::<usize>().ok()
}

/// A finite number, or an error at its place.
fn number(l: &Logical, at: usize, t: &str) -> Result<f64, Error> {
    // Most coordinates take the exact fast path: no exponent, up to 19 digits.
    if let Some(x) = crate::io::decimal::fast(t.as_bytes()) {
        return Ok(x);
    }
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
