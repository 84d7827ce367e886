//! SVG: paths, basic shapes and transforms read exactly in f64 (arcs stay arcs), and paths
//! written back as standalone documents.
//!
//! The library reads leniently by default: like an SVG renderer it keeps a path up to its
//! last good segment and reports the problem as a [`Warning`]. With
//! [`ReadOptions::strict`] the first problem is an [`Error::Syntax`] with the line and
//! column of the attribute and the byte offset inside it.

pub mod path_data;
pub mod transform;

use super::{Document, Error, Warning, fmt_f64};
use crate::path::{Arc, CurveKind, CurveSource, Path, Segment, Subpath};
use crate::vector::DVec3;
use glam::{DAffine2, DAffine3, DMat3, DVec2};
use path_data::{AbsSegment, PathError, absolutize, parse_raw};
use std::collections::HashSet;

/// How deep `<use>` references and element nesting may go before the reader stops with an
/// error (a reference cycle is reported as soon as it closes).
pub const MAX_DEPTH: usize = 64;

/// The most elements the reader visits, counting each `<use>` copy again: 2^22. References
/// to references of empty groups can multiply the work without adding any point.
pub const MAX_VISITS: usize = 1 << 22;

/// Settings for [`read()`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// Stop at the first problem instead of keeping what precedes it.
    pub strict: bool,
}

/// Reads an SVG document's paths and shapes, with transforms applied.
pub fn read(text: &str, opts: &ReadOptions) -> Result<Document, Error> {
    let xml = roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        Error::Syntax {
            line: p.row as usize,
            column: p.col as usize,
            message: format!("XML: {e}"),
        }
    })?;
    let root = xml.root_element();
    // The viewport that percentages refer to: the root's viewBox, else its width and
    // height, else 100 x 100.
    let vb: Vec<f64> = root
        .attribute("viewBox")
        .map(|v| {
            v.split([' ', ','])
                .filter(|t| !t.is_empty())
                .filter_map(|t| t.parse().ok())
                .collect()
        })
        .unwrap_or_default();
    let viewport = if vb.len() == 4 && vb[2] > 0.0 && vb[3] > 0.0 {
        DVec2::new(vb[2], vb[3])
    } else {
        let n = |a: &str| {
            root.attribute(a)
                .and_then(|v| v.trim_end_matches("px").parse::<f64>().ok())
                .filter(|x| *x > 0.0)
        };
        DVec2::new(n("width").unwrap_or(100.0), n("height").unwrap_or(100.0))
    };
    let mut r = Reader {
        xml: &xml,
        opts: *opts,
        doc: Document::default(),
        viewport,
        points: 0,
        visits: 0,
    };
    let mut visiting = HashSet::new();
    r.element(xml.root_element(), DAffine2::IDENTITY, 0, &mut visiting)?;
    Ok(r.doc)
}

struct Reader<'a, 'i> {
    xml: &'a roxmltree::Document<'i>,
    opts: ReadOptions,
    doc: Document,
    viewport: DVec2,
    /// Control points read so far (bounded by [`super::MAX_CONTROL_POINTS`]).
    points: usize,
    /// Elements visited so far, `<use>` copies included (bounded by [`MAX_VISITS`]).
    visits: usize,
}

/// Which viewport dimension a percentage refers to.
#[derive(Clone, Copy)]
enum Axis {
    X,
    Y,
    Diagonal,
}

impl<'a, 'i> Reader<'a, 'i> {
    fn at(&self, pos: usize) -> (usize, usize) {
        let p = self.xml.text_pos_at(pos);
        (p.row as usize, p.col as usize)
    }

    /// An error at the start of an element.
    fn error_at(&self, node: roxmltree::Node, message: String) -> Error {
        let (line, column) = self.at(node.range().start);
        Error::Syntax {
            line,
            column,
            message,
        }
    }

    /// A problem in an attribute: an error when strict, else a warning.
    fn problem(
        &mut self,
        node: roxmltree::Node,
        attr: &str,
        e: Option<PathError>,
        what: &str,
    ) -> Result<(), Error> {
        let Some(e) = e else { return Ok(()) };
        // The place of the error itself: the value's start plus the offset inside it (exact
        // when the value has no entity references before that point).
        let range = node
            .attribute_node(attr)
            .map(|a| a.range_value())
            .unwrap_or(node.range());
        let (line, column) = self.at((range.start + e.offset).min(range.end));
        let message = format!("<{}> {attr}: {e} ({what})", node.tag_name().name());
        if self.opts.strict {
            Err(Error::Syntax {
                line,
                column,
                message,
            })
        } else {
            self.doc.warnings.push(Warning {
                line: Some(line),
                message: format!("{message}; kept up to there"),
            });
            Ok(())
        }
    }

    fn element(
        &mut self,
        node: roxmltree::Node<'a, 'i>,
        parent: DAffine2,
        depth: usize,
        visiting: &mut HashSet<roxmltree::NodeId>,
    ) -> Result<(), Error> {
        self.visits += 1;
        if self.visits > MAX_VISITS {
            return Err(self.error_at(
                node,
                format!("more than {MAX_VISITS} elements visited (through <use> copies?)"),
            ));
        }
        if depth > MAX_DEPTH {
            return Err(self.error_at(
                node,
                format!("elements or <use> references nested deeper than {MAX_DEPTH}"),
            ));
        }
        let name = node.tag_name().name();
        if name == "defs" || name == "symbol" {
            return Ok(()); // not drawn directly (a <use> draws a symbol's children)
        }
        let own = match node.attribute("transform") {
            Some(t) => match transform::parse_transform(t) {
                Ok(m) => m,
                Err(e) => {
                    // An invalid transform is ignored: the element is drawn untransformed.
                    self.problem(node, "transform", Some(e), "transform list ignored")?;
                    DAffine2::IDENTITY
                }
            },
            None => DAffine2::IDENTITY,
        };
        let m = parent * own;
        if m.matrix2.determinant() == 0.0 {
            return Ok(()); // a singular transform draws nothing
        }
        match name {
            "svg" | "g" | "a" | "switch" | "symbol" => {
                for child in node.children().filter(|c| c.is_element()) {
                    self.element(child, m, depth + 1, visiting)?;
                }
            }
            "use" => self.use_element(node, m, depth, visiting)?,
            "path" => {
                let d = node.attribute("d").unwrap_or("");
                let (raw, err) = parse_raw(d);
                self.problem(node, "d", err, "path data")?;
                let mut abs = absolutize(&raw);
                // Relative coordinates can add up past the range of f64.
                if let Some(i) = path_data::first_non_finite(&abs) {
                    abs.truncate(i);
                    let e = PathError {
                        offset: d.len(),
                        kind: path_data::PathErrorKind::NumberOutOfRange,
                    };
                    self.problem(
                        node,
                        "d",
                        Some(e),
                        "relative coordinates add up past the range of f64",
                    )?;
                }
                let subpaths = subpaths_from(&abs);
                self.push(node, subpaths, m, CurveKind::Bezier)?;
            }
            "rect" | "circle" | "ellipse" | "line" | "polyline" | "polygon" => {
                if let Some(subpaths) = self.shape(node, name)? {
                    self.push(node, subpaths, m, CurveKind::Bezier)?;
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn use_element(
        &mut self,
        node: roxmltree::Node<'a, 'i>,
        m: DAffine2,
        depth: usize,
        visiting: &mut HashSet<roxmltree::NodeId>,
    ) -> Result<(), Error> {
        let href = node
            .attribute("href")
            .or_else(|| node.attribute(("http://www.w3.org/1999/xlink", "href")));
        let Some(id) = href.and_then(|h| h.strip_prefix('#')) else {
            return Ok(());
        };
        let Some(target) = self
            .xml
            .descendants()
            .find(|n| n.attribute("id") == Some(id))
        else {
            self.doc.warnings.push(Warning {
                line: Some(self.at(node.range().start).0),
                message: format!("<use> of unknown id '{id}': skipped"),
            });
            return Ok(());
        };
        if !visiting.insert(target.id()) {
            return Err(self.error_at(node, format!("<use> reference cycle through '{id}'")));
        }
        let x = self.length(node, "x", Axis::X).unwrap_or(0.0);
        let y = self.length(node, "y", Axis::Y).unwrap_or(0.0);
        let m = m * DAffine2::from_translation(DVec2::new(x, y));
        let result = if target.tag_name().name() == "symbol" {
            target
                .children()
                .filter(|c| c.is_element())
                .try_for_each(|c| self.element(c, m, depth + 1, visiting))
        } else {
            self.element(target, m, depth + 1, visiting)
        };
        visiting.remove(&target.id());
        result
    }

    fn push(
        &mut self,
        node: roxmltree::Node,
        subpaths: Vec<Subpath>,
        m: DAffine2,
        kind: CurveKind,
    ) -> Result<(), Error> {
        if subpaths.is_empty() {
            return Ok(());
        }
        // `<use>` multiplies what it references: a few nested references to references
        // make billions of copies from a small file. The total is bounded.
        self.points += subpaths
            .iter()
            .flat_map(|s| &s.segments)
            .map(super::control_point_count)
            .sum::<usize>();
        if self.points > super::MAX_CONTROL_POINTS {
            return Err(self.error_at(
                node,
                format!(
                    "more than {} control points in the document (through <use> copies?)",
                    super::MAX_CONTROL_POINTS
                ),
            ));
        }
        let m3 = to_3d(m);
        let identity = m == DAffine2::IDENTITY;
        let subpaths = if identity {
            subpaths
        } else {
            subpaths.iter().map(|s| s.transformed(&m3)).collect()
        };
        let mut metadata = vec![(
            "svg:element".to_string(),
            node.tag_name().name().to_string(),
        )];
        if let Some(c) = node.attribute("class") {
            metadata.push(("class".into(), c.into()));
        }
        self.doc.paths.push(Path {
            name: node.attribute("id").map(str::to_string),
            subpaths,
            metadata,
            source: Some(CurveSource {
                kind,
                degree: 3,
                rational: false,
            }),
        });
        Ok(())
    }

    /// The basic shapes, by the SVG 2 rules. `None` when the shape is not rendered.
    /// A length attribute in user units: a number with an optional absolute unit (px, in,
    /// cm, mm, pt, pc; CSS: 1in = 96px), `em`/`ex` from the inherited `font-size` (default
    /// 16; ex = em / 2), or a percentage of the viewport (width for x, height for y, the
    /// normalized diagonal for radii). Other units: `None`.
    fn length(&self, node: roxmltree::Node, attr: &str, axis: Axis) -> Option<f64> {
        let s = node.attribute(attr)?.trim();
        // An SVG number (exponents included: "1e3px"), then the unit.
        let (x, used) = path_data::parse_number(s).ok()?;
        let unit = s[used..].trim();
        let font = || {
            node.ancestors()
                .find_map(|n| {
                    n.attribute("font-size")
                        .and_then(|f| f.trim_end_matches("px").parse::<f64>().ok())
                })
                .unwrap_or(16.0)
        };
        let vp = self.viewport;
        let k = match unit {
            "" | "px" => 1.0,
            "in" => 96.0,
            "cm" => 96.0 / 2.54,
            "mm" => 96.0 / 25.4,
            "pt" => 4.0 / 3.0,
            "pc" => 16.0,
            "em" => font(),
            "ex" => font() / 2.0,
            "%" => {
                let base = match axis {
                    Axis::X => vp.x,
                    Axis::Y => vp.y,
                    Axis::Diagonal => ((vp.x * vp.x + vp.y * vp.y) / 2.0).sqrt(),
                };
                base / 100.0
            }
            _ => return None,
        };
        Some(x * k).filter(|x| x.is_finite())
    }

    fn shape(&mut self, node: roxmltree::Node, name: &str) -> Result<Option<Vec<Subpath>>, Error> {
        // A length that is present but not a finite number in a known unit (NaN, inf, 1e999,
        // "3furlongs") counts as missing, as renderers do; say so.
        for a in [
            "x", "y", "width", "height", "rx", "ry", "cx", "cy", "r", "x1", "y1", "x2", "y2",
        ] {
            if node.attribute(a).is_some() && self.length(node, a, Axis::Diagonal).is_none() {
                let (line, _) = self.at(node.range().start);
                self.doc.warnings.push(Warning {
                    line: Some(line),
                    message: format!(
                        "<{name}> {a}={:?} is not a finite length; read as missing",
                        node.attribute(a).unwrap_or("")
                    ),
                });
            }
        }
        let num = |a: &str| {
            let axis = match a {
                "x" | "cx" | "x1" | "x2" | "width" | "rx" => Axis::X,
                "y" | "cy" | "y1" | "y2" | "height" | "ry" => Axis::Y,
                _ => Axis::Diagonal,
            };
            self.length(node, a, axis)
        };
        let v = |x: f64, y: f64| DVec3::new(x, y, 0.0);
        Ok(match name {
            "rect" => {
                let (x, y) = (num("x").unwrap_or(0.0), num("y").unwrap_or(0.0));
                let (w, h) = (num("width").unwrap_or(0.0), num("height").unwrap_or(0.0));
                if !(w > 0.0 && h > 0.0) {
                    return Ok(None);
                }
                // rx/ry: "auto" takes the other; both clamp to half the size.
                let (rx0, ry0) = (
                    num("rx").filter(|r| *r >= 0.0),
                    num("ry").filter(|r| *r >= 0.0),
                );
                let (rx, ry) = match (rx0, ry0) {
                    (Some(a), Some(b)) => (a, b),
                    (Some(a), None) => (a, a),
                    (None, Some(b)) => (b, b),
                    (None, None) => (0.0, 0.0),
                };
                let (rx, ry) = (rx.min(w / 2.0), ry.min(h / 2.0));
                let mut segs = Vec::new();
                if rx > 0.0 && ry > 0.0 {
                    let quarter = |cx: f64, cy: f64, start: f64| {
                        Segment::Arc(Arc {
                            center: v(cx, cy),
                            u: v(rx, 0.0),
                            v: v(0.0, ry),
                            start,
                            sweep: std::f64::consts::FRAC_PI_2,
                        })
                    };
                    use std::f64::consts::{FRAC_PI_2, PI};
                    segs.push(Segment::Line([v(x + rx, y), v(x + w - rx, y)]));
                    segs.push(quarter(x + w - rx, y + ry, -FRAC_PI_2));
                    segs.push(Segment::Line([v(x + w, y + ry), v(x + w, y + h - ry)]));
                    segs.push(quarter(x + w - rx, y + h - ry, 0.0));
                    segs.push(Segment::Line([v(x + w - rx, y + h), v(x + rx, y + h)]));
                    segs.push(quarter(x + rx, y + h - ry, FRAC_PI_2));
                    segs.push(Segment::Line([v(x, y + h - ry), v(x, y + ry)]));
                    segs.push(quarter(x + rx, y + ry, PI));
                    segs.retain(|s| !matches!(s, Segment::Line([a, b]) if a == b));
                } else {
                    let c = [v(x, y), v(x + w, y), v(x + w, y + h), v(x, y + h), v(x, y)];
                    segs.extend(c.windows(2).map(|p| Segment::Line([p[0], p[1]])));
                }
                Some(vec![Subpath::new(segs, true)])
            }
            "circle" | "ellipse" => {
                let (cx, cy) = (num("cx").unwrap_or(0.0), num("cy").unwrap_or(0.0));
                let (rx, ry) = if name == "circle" {
                    let r = num("r").unwrap_or(0.0);
                    (r, r)
                } else {
                    // Negative radii are invalid (SVG 2) and count as "auto", like absent ones.
                    let (a, b) = (
                        num("rx").filter(|r| *r >= 0.0),
                        num("ry").filter(|r| *r >= 0.0),
                    );
                    (a.or(b).unwrap_or(0.0), b.or(a).unwrap_or(0.0))
                };
                if !(rx > 0.0 && ry > 0.0) {
                    return Ok(None);
                }
                let arc = Arc {
                    center: v(cx, cy),
                    u: v(rx, 0.0),
                    v: v(0.0, ry),
                    start: 0.0,
                    sweep: std::f64::consts::TAU,
                };
                Some(vec![Subpath::new(vec![Segment::Arc(arc)], true)])
            }
            "line" => {
                let (a, b) = (
                    v(num("x1").unwrap_or(0.0), num("y1").unwrap_or(0.0)),
                    v(num("x2").unwrap_or(0.0), num("y2").unwrap_or(0.0)),
                );
                Some(vec![Subpath::new(vec![Segment::Line([a, b])], false)])
            }
            _ => {
                let (pts, err) = transform::parse_points(node.attribute("points").unwrap_or(""));
                self.problem(node, "points", err, "points list")?;
                if pts.len() < 2 {
                    return Ok(None);
                }
                let mut p: Vec<DVec3> = pts.iter().map(|q| q.extend(0.0)).collect();
                let closed = name == "polygon";
                if closed {
                    p.push(p[0]);
                }
                Some(vec![Subpath::new(
                    p.windows(2).map(|w| Segment::Line([w[0], w[1]])).collect(),
                    closed,
                )])
            }
        })
    }
}

fn to_3d(m: DAffine2) -> DAffine3 {
    let a = m.matrix2;
    DAffine3::from_mat3_translation(
        DMat3::from_cols(a.x_axis.extend(0.0), a.y_axis.extend(0.0), glam::DVec3::Z),
        m.translation.extend(0.0),
    )
}

/// The model's subpaths from absolute segments: lines, quadratic and cubic Bezier
/// segments, elliptical arcs (straight lines for zero radii, nothing for equal end points),
/// and a closing line where `Z` returns to a start the path is not at. Segments with
/// non-finite coordinates are left out (the reader truncates at them and reports it).
pub fn subpaths_from(segs: &[AbsSegment]) -> Vec<Subpath> {
    let v = |p: [f64; 2]| DVec3::new(p[0], p[1], 0.0);
    let mut out = Vec::new();
    let mut cur: Vec<Segment> = Vec::new();
    let (mut at, mut start) = ([0.0; 2], [0.0; 2]);
    let flush = |cur: &mut Vec<Segment>, out: &mut Vec<Subpath>, closed: bool| {
        if !cur.is_empty() {
            out.push(Subpath::new(std::mem::take(cur), closed));
        }
    };
    for s in segs {
        match *s {
            AbsSegment::MoveTo(p) => {
                flush(&mut cur, &mut out, false);
                at = p;
                start = p;
            }
            AbsSegment::LineTo(p) => {
                cur.push(Segment::Line([v(at), v(p)]));
                at = p;
            }
            AbsSegment::CubicTo(c1, c2, p) => {
                cur.extend(bez(vec![v(at), v(c1), v(c2), v(p)]));
                at = p;
            }
            AbsSegment::QuadTo(c, p) => {
                cur.extend(bez(vec![v(at), v(c), v(p)]));
                at = p;
            }
            AbsSegment::ArcTo {
                rx,
                ry,
                rotation,
                large_arc,
                sweep,
                to,
            } => {
                if at != to {
                    match Arc::from_svg_endpoint(at, [rx, ry], rotation, large_arc, sweep, to) {
                        Some(a) => cur.push(Segment::Arc(a)),
                        None => cur.push(Segment::Line([v(at), v(to)])),
                    }
                }
                at = to;
            }
            AbsSegment::ClosePath => {
                if at != start {
                    cur.push(Segment::Line([v(at), v(start)]));
                }
                if cur.is_empty() {
                    // "M x y Z": a closed subpath of one point, drawn as nothing.
                    continue;
                }
                flush(&mut cur, &mut out, true);
                at = start;
            }
        }
    }
    flush(&mut cur, &mut out, false);
    out
}

fn bez(points: Vec<DVec3>) -> Option<Segment> {
    Segment::bezier(points).ok()
}

/// Settings for [`write()`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WriteOptions {
    /// Decimal places for coordinates (at most 20; each moves by at most half a unit of
    /// the last place written); `None` (the default) writes the shortest form that reads
    /// back to the same f64.
    pub precision: Option<usize>,
    /// Relative commands (`l`, `c`, ...) instead of absolute ones. Relative coordinates
    /// are differences, so they read back exactly only where those differences are exact.
    pub relative: bool,
    /// What SVG cannot hold exactly (Bezier curves above degree 3, rational curves that are
    /// not elliptic arcs, B-splines with such pieces): `None` (the default) refuses them
    /// with an error; `Some(tol)` writes cubic pieces within the absolute tolerance `tol`
    /// and warns, naming the path and the largest deviation. What SVG holds exactly is
    /// always written exactly: B-spline pieces up to cubics, rational quadratics that are
    /// circular or elliptic arcs (as `A`), rational curves with equal weights.
    pub approximate: Option<f64>,
}

/// Writes a standalone SVG document: a `viewBox` from the bounds, one `<path>` per path
/// with its name as `id`. Returns the warnings (3D curves projected to XY).
pub fn write(
    paths: &[Path],
    opts: &WriteOptions,
    out: &mut impl std::io::Write,
) -> Result<Vec<Warning>, Error> {
    let (text, warnings) = to_string(paths, opts)?;
    out.write_all(text.as_bytes())?;
    Ok(warnings)
}

/// [`write()`] into a string.
pub fn to_string(paths: &[Path], opts: &WriteOptions) -> Result<(String, Vec<Warning>), Error> {
    let mut warnings = Vec::new();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for s in paths.iter().flat_map(|p| p.segments()) {
        let (a, b) = crate::measure::bounds(s);
        lo = lo.min(a.truncate());
        hi = hi.max(b.truncate());
    }
    if !(lo.x <= hi.x) {
        (lo, hi) = (DVec2::ZERO, DVec2::ONE);
    }
    let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
    let f = |x: f64| num(x, opts.precision);
    let mut body = String::new();
    for (pi, path) in paths.iter().enumerate() {
        if path.segments().any(has_z) {
            warnings.push(Warning {
                line: None,
                message: format!("path {pi}: 3D curve projected to XY (z dropped)"),
            });
        }
        let lowered = lower(path, pi, opts.approximate, &mut warnings)?;
        let d = path_data(&lowered, opts)
            .map_err(|message| Error::Unrepresentable { path: pi, message })?;
        let id = match &path.name {
            Some(n) => {
                let (text, replaced) = xml_attribute(n);
                if replaced > 0 {
                    warnings.push(Warning {
                        line: None,
                        message: format!(
                            "path {pi}: {replaced} character(s) of its name that XML 1.0 forbids replaced by U+FFFD in the id"
                        ),
                    });
                }
                format!(" id=\"{text}\"")
            }
            None => String::new(),
        };
        body.push_str(&format!("  <path{id} d=\"{d}\"/>\n"));
    }
    let text = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"{} {} {} {}\" fill=\"none\" stroke=\"black\" stroke-width=\"{}\">\n{body}</svg>\n",
        f(lo.x),
        f(lo.y),
        f(size.x),
        f(size.y),
        significant(size.x.max(size.y) / 500.0, 3),
    );
    Ok((text, warnings))
}

/// The path with every segment in a form SVG holds (see [`WriteOptions::approximate`]).
fn lower(
    path: &Path,
    pi: usize,
    approximate: Option<f64>,
    warnings: &mut Vec<Warning>,
) -> Result<Path, Error> {
    let simple = |s: &Segment| match s {
        Segment::Line(_) | Segment::Arc(_) => true,
        Segment::Bezier(b) => b.degree() <= 3,
        _ => false,
    };
    if path.segments().all(simple) {
        return Ok(path.clone());
    }
    let mut out = path.clone();
    let mut worst = 0.0f64;
    for sub in &mut out.subpaths {
        let mut segs = Vec::with_capacity(sub.segments.len());
        for seg in &sub.segments {
            if simple(seg) {
                segs.push(seg.clone());
                continue;
            }
            if let Some(exact) = crate::measure::exact_cubic_or_arc(seg) {
                segs.extend(exact);
                continue;
            }
            let Some(tol) = approximate else {
                let what = match seg {
                    Segment::Bezier(b) => format!("a Bezier segment of degree {}", b.degree()),
                    Segment::Rational(r) => format!(
                        "a rational segment of degree {} that is not an elliptic arc",
                        r.degree()
                    ),
                    _ => {
                        "a B-spline with pieces above degree 3 or rational pieces that are not arcs"
                            .to_string()
                    }
                };
                return Err(Error::Unrepresentable {
                    path: pi,
                    message: format!(
                        "{what} has no SVG command (SVG stops at cubics and elliptic arcs); give a tolerance to approximate it"
                    ),
                });
            };
            let (approx, dev) = crate::measure::cubic_or_arc(seg, tol);
            worst = worst.max(dev);
            segs.extend(approx);
        }
        // Segments changed in number: the knots no longer line up with them.
        let closed = sub.closed;
        *sub = crate::path::Subpath::new(segs, closed);
    }
    if worst > 0.0 {
        let name = path
            .name
            .as_deref()
            .map(|n| format!(" ({n})"))
            .unwrap_or_default();
        warnings.push(Warning {
            line: None,
            message: format!(
                "path {pi}{name}: curves SVG cannot hold approximated by cubics, largest deviation {worst:e}"
            ),
        });
    }
    Ok(out)
}

fn has_z(s: &Segment) -> bool {
    match s {
        Segment::Arc(a) => a.center.z != 0.0 || a.u.z != 0.0 || a.v.z != 0.0,
        _ => s
            .control_points()
            .is_some_and(|p| p.iter().any(|q| q.z != 0.0)),
    }
}

/// Text for an attribute value: `&`, `<`, `"` escaped; tab, line feed and carriage return
/// as character references (a parser would turn them into spaces); characters that XML 1.0
/// forbids even as references (other C0 controls, U+FFFE, U+FFFF) replaced by U+FFFD.
/// Returns the text and the number of characters replaced.
fn xml_attribute(s: &str) -> (String, usize) {
    let mut out = String::with_capacity(s.len());
    let mut replaced = 0;
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '"' => out.push_str("&quot;"),
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => {
                out.push('\u{FFFD}');
                replaced += 1;
            }
            c => out.push(c),
        }
    }
    (out, replaced)
}

/// A coordinate: the shortest form that reads back to the same f64, or rounded to
/// `precision` decimal places (at most 20), so that it moves by at most half a unit of the
/// last place written.
fn num(x: f64, precision: Option<usize>) -> String {
    let x = if x == 0.0 { 0.0 } else { x }; // no "-0"
    match precision {
        None => fmt_f64(x),
        Some(p) => {
            let s = format!("{:.*}", p.min(20), x);
            let back: f64 = s.parse().unwrap_or(x);
            fmt_f64(if back == 0.0 { 0.0 } else { back })
        }
    }
}

/// A number rounded to `digits` significant digits (for the stroke width, which must not
/// round to zero on a small drawing).
fn significant(x: f64, digits: usize) -> String {
    let s = format!("{:.*e}", digits.clamp(1, 17) - 1, x);
    fmt_f64(s.parse().unwrap_or(x))
}

/// The `d` attribute of a path.
fn path_data(path: &Path, opts: &WriteOptions) -> Result<String, String> {
    let mut d = String::new();
    let mut last_cmd = 0u8;
    let mut at = DVec2::ZERO;
    let f = |x: f64| num(x, opts.precision);
    // Emits one command and moves `at` to the point a reader will reconstruct from the
    // text (the written numbers read back, added to the previous point for relative
    // commands), so that relative offsets never accumulate rounding from one command to the
    // next. Relative offsets that overflow fall back to the absolute command.
    let cmd = |d: &mut String, c: u8, args: &[f64], at: &mut DVec2, last: &mut u8| {
        let axis_of = |k: usize| match c.to_ascii_uppercase() {
            b'H' => Some(0),
            b'V' => Some(1),
            b'A' => (k >= 5).then(|| k - 5),
            _ => Some(k % 2),
        };
        let relative = opts.relative
            && args
                .iter()
                .enumerate()
                .all(|(k, a)| axis_of(k).is_none_or(|i| (a - at[i]).is_finite()));
        let c = if relative { c.to_ascii_lowercase() } else { c };
        if *last != c || c.eq_ignore_ascii_case(&b'M') {
            d.push(c as char);
        } else {
            d.push(' ');
        }
        let mut next = *at;
        for (k, a) in args.iter().enumerate() {
            if k > 0 {
                d.push(' ');
            }
            let axis = axis_of(k);
            let origin = match axis {
                Some(i) if relative => at[i],
                _ => 0.0,
            };
            let text = f(a - origin);
            if let Some(i) = axis {
                next[i] = origin + text.parse::<f64>().unwrap_or(a - origin);
            }
            d.push_str(&text);
        }
        *at = next;
        *last = c;
    };
    for sub in &path.subpaths {
        let Some(first) = sub.segments.first() else {
            continue;
        };
        let s = first.start().truncate();
        if !d.is_empty() {
            d.push(' ');
        }
        cmd(&mut d, b'M', &[s.x, s.y], &mut at, &mut last_cmd);
        let start = s;
        let start_read = at;
        let n = sub.segments.len();
        let scale = sub
            .segments
            .iter()
            .map(|g| match g {
                Segment::Arc(a) => a.center.abs().max_element() + a.u.length() + a.v.length(),
                g => g.start().abs().max(g.end().abs()).max_element(),
            })
            .fold(f64::MIN_POSITIVE, f64::max);
        for (k, seg) in sub.segments.iter().enumerate() {
            let closing = sub.closed && k + 1 == n;
            match seg {
                Segment::Line([_, b]) => {
                    let e = b.truncate();
                    // The closing line is Z when it ends at the start, also when that start
                    // was computed from an arc's centre form and differs in the last bits.
                    // Within rounding of the subpath's own scale: an arc's end points come
                    // from its centre form, off by a few ulps of its radius.
                    let near = |p: DVec2, q: DVec2| {
                        (p - q).abs().max_element() <= 64.0 * f64::EPSILON * scale
                    };
                    // Not when the line has no length: Z adds a closing line only across a
                    // gap, so "M p L p Z" (a dot) must keep its L.
                    if closing && near(e, start) && !near(at, start) {
                        continue;
                    }
                    if e.y == at.y && e.x != at.x {
                        cmd(&mut d, b'H', &[e.x], &mut at, &mut last_cmd);
                    } else if e.x == at.x && e.y != at.y {
                        cmd(&mut d, b'V', &[e.y], &mut at, &mut last_cmd);
                    } else {
                        cmd(&mut d, b'L', &[e.x, e.y], &mut at, &mut last_cmd);
                    }
                }
                Segment::Bezier(b) => {
                    let p: Vec<DVec2> = b.points().iter().map(|q| q.truncate()).collect();
                    let e = p[p.len() - 1];
                    match p.len() {
                        2 => cmd(&mut d, b'L', &[e.x, e.y], &mut at, &mut last_cmd),
                        3 => cmd(
                            &mut d,
                            b'Q',
                            &[p[1].x, p[1].y, e.x, e.y],
                            &mut at,
                            &mut last_cmd,
                        ),
                        4 => cmd(
                            &mut d,
                            b'C',
                            &[p[1].x, p[1].y, p[2].x, p[2].y, e.x, e.y],
                            &mut at,
                            &mut last_cmd,
                        ),
                        n => {
                            return Err(format!(
                                "a Bezier segment of degree {} has no SVG command (SVG stops at cubics)",
                                n - 1
                            ));
                        }
                    }
                }
                Segment::Arc(a) => {
                    let Some((r, rot, large, sweep)) = a.to_svg_endpoint() else {
                        return Err("an arc outside the XY plane has no SVG command".into());
                    };
                    let e = seg.end().truncate();
                    if (a.sweep.abs() - std::f64::consts::TAU).abs() < 1e-12
                        || a.sweep.abs() > std::f64::consts::TAU
                    {
                        // A full ellipse: two half arcs, since one A cannot end where it starts.
                        let mid = a.eval(0.5).truncate();
                        let fl = |b: bool| if b { 1.0 } else { 0.0 };
                        cmd(
                            &mut d,
                            b'A',
                            &[r[0], r[1], rot, 0.0, fl(sweep), mid.x, mid.y],
                            &mut at,
                            &mut last_cmd,
                        );
                        cmd(
                            &mut d,
                            b'A',
                            &[r[0], r[1], rot, 0.0, fl(sweep), e.x, e.y],
                            &mut at,
                            &mut last_cmd,
                        );
                    } else {
                        let fl = |b: bool| if b { 1.0 } else { 0.0 };
                        cmd(
                            &mut d,
                            b'A',
                            &[r[0], r[1], rot, fl(large), fl(sweep), e.x, e.y],
                            &mut at,
                            &mut last_cmd,
                        );
                    }
                }
                Segment::Rational(_) | Segment::BSpline(_) => {
                    return Err("a rational or B-spline segment has no SVG command".into());
                }
            }
        }
        if sub.closed {
            d.push('Z');
            at = start_read;
            last_cmd = b'Z';
        }
    }
    Ok(d)
}
