//! The DXF writer: R2000 (AC1015, the default) and R12 (AC1009), with the sections, tables
//! and objects that a strict reader needs (the minimal content ezdxf's documentation lists
//! for each version: HEADER with `$ACADVER` and `$HANDSEED`, the nine tables with their
//! standard entries, the model and paper space blocks, the root dictionary with
//! `ACAD_GROUP`), handles and owners, and one layer per `layer` of the paths.
//!
//! Each subpath is cut into runs that one entity holds exactly: lines and circular arcs in
//! a plane z = const as an LWPOLYLINE with bulges (R12: a 2D POLYLINE), lines in space as a
//! 3D POLYLINE, a lone line as LINE, a lone circular arc as ARC or CIRCLE, an elliptic arc
//! as ELLIPSE, Bezier chains, rational Bezier curves and B-splines as SPLINE (knots,
//! weights and control points as they are). R12 has no ELLIPSE and no SPLINE: those
//! become polylines within the tolerance, and the writer says so in a warning.

use super::read::ocs;
use crate::bspline::BSpline;
use crate::io::{Error, Frame, Unit, Warning, fmt_f64};
use crate::path::{Arc, Path, Segment, Subpath};
use crate::vector::{DVec2, DVec3};
use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;

/// The DXF version to write.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Version {
    /// AutoCAD Release 12 (AC1009): no LWPOLYLINE, ELLIPSE, SPLINE, `$INSUNITS` or
    /// per-entity visibility; what needs them is written as POLYLINEs and layers.
    R12,
    /// AutoCAD 2000 (AC1015), read by every current CAD program.
    #[default]
    R2000,
}

impl Version {
    /// The `$ACADVER` value.
    pub fn acadver(self) -> &'static str {
        match self {
            Version::R12 => "AC1009",
            Version::R2000 => "AC1015",
        }
    }
}

/// Settings for [`to_string`] and [`write()`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct WriteOptions {
    /// The version (default R2000).
    pub version: Version,
    /// For R12 only: how far the polylines that stand for ellipses and splines may deviate
    /// from the curves, absolute, in the document's unit (default 1e-3). It is raised to
    /// 1e-9 of the drawing's size where it is smaller (with a warning), so that the work
    /// stays bounded: a full circle then takes at most about 70,000 chords.
    pub tolerance: f64,
}

crate::options::setters!(WriteOptions {
    with_version => version: Version,
    with_tolerance => tolerance: f64,
});

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            version: Version::R2000,
            tolerance: 1e-3,
        }
    }
}

impl WriteOptions {
    /// The default options for a version.
    pub fn version(version: Version) -> Self {
        WriteOptions {
            version,
            ..Self::default()
        }
    }
}

/// The smallest R12 flattening tolerance, relative to the drawing's size.
const TOLERANCE_FLOOR: f64 = 1e-9;

/// The most vertices the R12 polylines standing for curves (splines and ellipses) may have
/// in one document: 2^21 (about 100 MB of DXF). The writer estimates the count before it
/// flattens anything and fails past it.
pub const MAX_R12_VERTICES: usize = 1 << 21;

/// The comment that carries a unit DXF has no `$INSUNITS` code for (or any unit, in R12,
/// which has no `$INSUNITS`), read back by [`super::read()`]: `999` then
/// `batten:frame unit <symbol>`.
pub(crate) const FRAME_COMMENT: &str = "batten:frame unit ";

/// `$INSUNITS` of a unit: the reader's table read backwards; `None` for the units DXF has no
/// code for (px, pt, pc).
pub(crate) fn insunits(u: Unit) -> Option<i64> {
    (0..=19).find(|&c| super::read::unit_of(c) == Some(u))
}

/// Writes the paths as a DXF file into `out`, with the warnings of [`to_string`].
pub fn write(
    paths: &[Path],
    frame: &Frame,
    opts: &WriteOptions,
    out: &mut impl std::io::Write,
) -> Result<Vec<Warning>, Error> {
    let (text, warnings) = to_string(paths, frame, opts)?;
    out.write_all(text.as_bytes())?;
    Ok(warnings)
}

/// The paths as DXF text, in the model frame (y up, in the document's unit: `$INSUNITS`),
/// with what was approximated or could not be kept as warnings.
pub fn to_string(
    paths: &[Path],
    frame: &Frame,
    opts: &WriteOptions,
) -> Result<(String, Vec<Warning>), Error> {
    let paths = &*frame.model_paths(paths);
    let r12 = opts.version == Version::R12;
    let (lo, hi) = extents(paths);
    let size = if lo.x <= hi.x {
        (hi - lo)
            .max_element()
            .max(lo.abs().max_element())
            .max(hi.abs().max_element())
    } else {
        1.0
    };
    let mut w = Writer {
        r12,
        text: String::new(),
        next: 0x30,
        owner: String::new(),
        warnings: Vec::new(),
        tolerance: if opts.tolerance > 0.0 {
            opts.tolerance.max(size * TOLERANCE_FLOOR)
        } else {
            size * TOLERANCE_FLOOR
        },
        join: size * 1e-9,
        flattened: 0,
        vertices: 0,
        unhatched: 0,
        layers: Layers::new(r12),
        linetypes: BTreeMap::new(),
    };
    // Fixed handles for the tables and the space blocks; entities count up from 0x30.
    w.owner = "1F".into();
    let mut entities = String::new();
    for (pi, path) in paths.iter().enumerate() {
        let style = w.style(path);
        let hatch = path
            .metadata
            .iter()
            .find(|(k, _)| k == "dxf:hatch")
            .map(|(_, v)| v.as_str());
        if let Some(pattern) = hatch {
            if !r12 && w.hatch(path, pattern, &style) {
                entities.push_str(&std::mem::take(&mut w.text));
                continue;
            }
            w.unhatched += 1;
        }
        for sub in &path.subpaths {
            w.subpath(sub, &style)
                .map_err(|message| Error::Unrepresentable { path: pi, message })?;
        }
        entities.push_str(&std::mem::take(&mut w.text));
    }
    if w.unhatched > 0 {
        w.warnings.push(Warning {
            line: None,
            message: format!(
                "{} HATCH boundaries written as their curves only ({})",
                w.unhatched,
                if r12 {
                    "R12 hatches are not written"
                } else {
                    "a boundary outside one plane z = const, or a curve a boundary cannot hold"
                }
            ),
        });
    }
    if w.flattened > 0 {
        let tol = w.tolerance;
        let raised = if tol > opts.tolerance {
            format!(
                " (raised from {}: at least {TOLERANCE_FLOOR:e} of the drawing's size)",
                fmt_f64(opts.tolerance)
            )
        } else {
            String::new()
        };
        w.warnings.push(Warning {
            line: None,
            message: format!(
                "R12 has no SPLINE and no ELLIPSE: {} curves written as polylines within {}{raised}",
                w.flattened,
                fmt_f64(tol)
            ),
        });
    }
    let mut out = String::with_capacity(entities.len() + 8192);
    let unit_code = insunits(frame.unit);
    if frame.unit != Unit::Unitless && (r12 || unit_code.is_none()) {
        // Only batten reads this back; other programs see the numbers unitless.
        let _ = write!(out, "999\n{FRAME_COMMENT}{}\n", frame.unit.symbol());
        w.warnings.push(Warning {
            line: None,
            message: if r12 {
                format!(
                    "R12 has no $INSUNITS: the unit ({}) is kept in a comment only batten reads",
                    frame.unit.symbol()
                )
            } else {
                format!(
                    "DXF has no $INSUNITS code for {}: written unitless, the unit kept in a comment only batten reads",
                    frame.unit.symbol()
                )
            },
        });
    }
    // The tables take the last handles: the header's $HANDSEED comes after them.
    let mut tables = String::new();
    w.tables(&mut tables);
    w.header(&mut out, frame.unit, unit_code, lo, hi);
    out.push_str(&tables);
    w.blocks(&mut out);
    out.push_str("0\nSECTION\n2\nENTITIES\n");
    out.push_str(&entities);
    out.push_str("0\nENDSEC\n");
    if !r12 {
        w.objects(&mut out);
    }
    out.push_str("0\nEOF\n");
    Ok((out, w.warnings))
}

/// The bounding box of the paths (empty: lo > hi).
fn extents(paths: &[Path]) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for s in paths.iter().flat_map(|p| p.segments()) {
        let (a, b) = crate::measure::bounds(s);
        lo = lo.min(a);
        hi = hi.max(b);
    }
    (lo, hi)
}

/// A number in the shortest form that reads back as the same f64, with a decimal point
/// (some readers want one in a real group).
fn num(x: f64) -> String {
    let s = fmt_f64(x);
    if s.contains(['.', 'e', 'E', 'N', 'i']) {
        s
    } else {
        s + ".0"
    }
}

/// The layers used, by their written names: (colour, frozen, off).
struct Layers {
    r12: bool,
    map: BTreeMap<String, (i64, bool, bool)>,
    /// Source names to written names.
    names: BTreeMap<String, String>,
}

impl Layers {
    fn new(r12: bool) -> Self {
        let mut map = BTreeMap::new();
        map.insert("0".to_string(), (7, false, false));
        Layers {
            r12,
            map,
            names: BTreeMap::new(),
        }
    }

    /// The written name of a source layer name (cached).
    fn name(&mut self, source: &str) -> String {
        if let Some(n) = self.names.get(source) {
            return n.clone();
        }
        let n = table_name(source, self.r12);
        self.names.insert(source.to_string(), n.clone());
        n
    }
}

/// A name valid in a DXF table: R12 names are upper case letters, digits, `$`, `-` and `_`
/// (31 at most); later versions forbid `<>/\":;?*|=`` ` and a few more, and control
/// characters.
fn table_name(source: &str, r12: bool) -> String {
    let n: String = if r12 {
        source
            .chars()
            .map(|c| {
                let c = c.to_ascii_uppercase();
                if c.is_ascii_alphanumeric() || "$-_".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .take(31)
            .collect()
    } else {
        source
            .chars()
            .map(|c| {
                if c.is_control() || "<>/\\\":;?*|=`,".contains(c) {
                    '_'
                } else {
                    c
                }
            })
            .take(255)
            .collect()
    };
    let n = n.trim();
    if n.is_empty() {
        "0".into()
    } else {
        n.to_string()
    }
}

/// How a path's entities are drawn.
struct Style {
    layer: String,
    color: Option<i64>,
    linetype: Option<String>,
    invisible: bool,
}

struct Writer {
    r12: bool,
    /// The entities of the path being written.
    text: String,
    /// The next free handle.
    next: u64,
    /// The model space's block record (R2000 owner of every entity).
    owner: String,
    warnings: Vec<Warning>,
    /// For R12 polylines standing for curves.
    tolerance: f64,
    /// Segments whose ends are this close are written as one entity.
    join: f64,
    /// Curves flattened for R12, and their vertices.
    flattened: usize,
    vertices: usize,
    /// HATCH boundaries written as curves.
    unhatched: usize,
    layers: Layers,
    /// Linetypes named by the paths, by their written names.
    linetypes: BTreeMap<String, ()>,
}

/// A run of segments that one entity holds.
enum Run<'a> {
    /// Lines and circular arcs in the plane z = const, each with its bulge.
    Flat(Vec<(DVec2, f64)>, f64, bool),
    /// Lines in space (3D polyline vertices).
    Space(Vec<DVec3>, bool),
    /// One arc.
    Arc(&'a Arc),
    /// Polynomial Bezier segments that meet end to end.
    Beziers(Vec<&'a Segment>),
    /// A rational Bezier segment or a B-spline.
    Spline(&'a Segment),
}

impl Writer {
    fn handle(&mut self) -> String {
        let h = format!("{:X}", self.next);
        self.next += 1;
        h
    }

    fn tag(&mut self, code: i32, value: &str) {
        let _ = write!(self.text, "{code}\n{value}\n");
    }

    fn int(&mut self, code: i32, value: i64) {
        let _ = write!(self.text, "{code}\n{value}\n");
    }

    fn real(&mut self, code: i32, x: f64) {
        let _ = write!(self.text, "{code}\n{}\n", num(x));
    }

    fn point(&mut self, code: i32, p: DVec3) {
        self.real(code, p.x);
        self.real(code + 10, p.y);
        self.real(code + 20, p.z);
    }

    fn style(&mut self, path: &Path) -> Style {
        let meta = |k: &str| {
            path.metadata
                .iter()
                .find(|(key, _)| key == k)
                .map(|(_, v)| v.as_str())
        };
        let mut layer = self.layers.name(meta("layer").unwrap_or("0"));
        let hidden = meta("dxf:hidden");
        let invisible =
            meta("svg:hidden").is_some() || hidden.is_some_and(|h| !h.starts_with("layer"));
        if self.r12 && invisible {
            // R12 has no per-entity visibility: the entity goes on a layer that is off.
            layer = self.layers.name(&format!("{layer}-HIDDEN"));
            self.layers
                .map
                .entry(layer.clone())
                .or_insert((7, false, true))
                .2 = true;
        }
        let entry = self
            .layers
            .map
            .entry(layer.clone())
            .or_insert((7, false, false));
        if let Some(c) = meta("dxf:layer-color").and_then(|c| c.trim().parse::<i64>().ok())
            && (1..=255).contains(&c)
        {
            entry.0 = c;
        }
        match hidden {
            Some("layer frozen") => entry.1 = true,
            Some("layer off") => entry.2 = true,
            _ => {}
        }
        let color = meta("dxf:color")
            .and_then(|c| c.trim().parse::<i64>().ok())
            .filter(|c| (0..=256).contains(c));
        let linetype = meta("dxf:linetype")
            .map(|l| table_name(l, self.r12))
            .filter(|l| !l.eq_ignore_ascii_case("BYLAYER"));
        if let Some(l) = &linetype
            && !["BYBLOCK", "CONTINUOUS"]
                .iter()
                .any(|s| l.eq_ignore_ascii_case(s))
        {
            self.linetypes.insert(l.clone(), ());
        }
        Style {
            layer,
            color,
            linetype,
            invisible: invisible && !self.r12,
        }
    }

    /// The groups every entity starts with.
    fn head(&mut self, kind: &str, style: &Style, subclass: &str) -> String {
        let h = self.handle();
        self.tag(0, kind);
        self.tag(5, &h);
        if !self.r12 {
            let owner = self.owner.clone();
            self.tag(330, &owner);
            self.tag(100, "AcDbEntity");
        }
        let layer = escape(&style.layer, self.r12);
        self.tag(8, &layer);
        if let Some(l) = &style.linetype {
            let l = escape(l, self.r12);
            self.tag(6, &l);
        }
        if let Some(c) = style.color {
            self.int(62, c);
        }
        if style.invisible {
            self.int(60, 1);
        }
        if !self.r12 && !subclass.is_empty() {
            self.tag(100, subclass);
        }
        h
    }

    fn subpath(&mut self, sub: &Subpath, style: &Style) -> Result<(), String> {
        let runs = self.runs(sub);
        for run in runs {
            match run {
                Run::Flat(v, z, closed) => self.flat(&v, z, closed, style),
                Run::Space(v, closed) => self.space(&v, closed, style),
                Run::Arc(a) => self.arc(a, style)?,
                Run::Beziers(segs) => self.beziers(&segs, style)?,
                Run::Spline(s) => self.spline_segment(s, style)?,
            }
        }
        Ok(())
    }

    /// Cuts a subpath into runs.
    fn runs<'a>(&self, sub: &'a Subpath) -> Vec<Run<'a>> {
        let segs = &sub.segments;
        let mut out = Vec::new();
        let mut k = 0;
        let meets = |a: &Segment, b: &Segment| a.end().distance(b.start()) <= self.join;
        while k < segs.len() {
            let s = &segs[k];
            if flat_piece(s).is_some() {
                // The longest run of lines and flat circular arcs at one z that meet.
                let z = s.start().z;
                let mut end = k + 1;
                while end < segs.len()
                    && flat_piece(&segs[end]).is_some()
                    && segs[end].start().z == z
                    && meets(&segs[end - 1], &segs[end])
                {
                    end += 1;
                }
                let whole = k == 0 && end == segs.len();
                let closed = whole && sub.closed && meets(&segs[end - 1], &segs[0]);
                let full = |a: &Arc| bulge_sweep(a).is_some_and(|b| b.abs() >= TAU);
                if end - k == 1 && (!closed || matches!(s, Segment::Arc(a) if full(a))) {
                    // A lone line is a LINE; a lone counter-clockwise (or full) circular
                    // arc an ARC (a CIRCLE); a clockwise one stays a polyline with a
                    // negative bulge, which keeps its direction.
                    match s {
                        Segment::Arc(a) if bulge_sweep(a).is_some_and(|b| b > 0.0) || full(a) => {
                            out.push(Run::Arc(a));
                            k = end;
                            continue;
                        }
                        Segment::Line([a, b]) => {
                            out.push(Run::Space(vec![*a, *b], false));
                            k = end;
                            continue;
                        }
                        _ => {}
                    }
                }
                let mut v = bulge_vertices(&segs[k..end]);
                if !closed {
                    v.push((segs[end - 1].end().truncate(), 0.0));
                }
                out.push(Run::Flat(v, z, closed));
                k = end;
                continue;
            }
            match s {
                Segment::Line(_) => {
                    let mut end = k + 1;
                    while end < segs.len()
                        && matches!(segs[end], Segment::Line(_))
                        && flat_piece(&segs[end]).is_none()
                        && meets(&segs[end - 1], &segs[end])
                    {
                        end += 1;
                    }
                    let whole = k == 0 && end == segs.len();
                    let closed = whole && sub.closed && meets(&segs[end - 1], &segs[0]);
                    let mut v: Vec<DVec3> = segs[k..end].iter().map(Segment::start).collect();
                    if !closed {
                        v.push(segs[end - 1].end());
                    }
                    out.push(Run::Space(v, closed));
                    k = end;
                }
                Segment::Arc(a) => {
                    out.push(Run::Arc(a));
                    k += 1;
                }
                Segment::Bezier(_) => {
                    let mut end = k + 1;
                    while end < segs.len()
                        && matches!(segs[end], Segment::Bezier(_))
                        && meets(&segs[end - 1], &segs[end])
                    {
                        end += 1;
                    }
                    out.push(Run::Beziers(segs[k..end].iter().collect()));
                    k = end;
                }
                Segment::Rational(_) | Segment::BSpline(_) => {
                    out.push(Run::Spline(s));
                    k += 1;
                }
            }
        }
        out
    }

    /// LWPOLYLINE (R12: 2D POLYLINE) of vertices with bulges at elevation `z`.
    fn flat(&mut self, v: &[(DVec2, f64)], z: f64, closed: bool, style: &Style) {
        if v.len() == 2 && !closed && v[0].1 == 0.0 {
            return self.line(v[0].0.extend(z), v[1].0.extend(z), style);
        }
        if self.r12 {
            return self.polyline2d(v, z, closed, style);
        }
        self.head("LWPOLYLINE", style, "AcDbPolyline");
        self.int(90, v.len() as i64);
        self.int(70, i64::from(closed));
        if z != 0.0 {
            self.real(38, z);
        }
        for (p, b) in v {
            self.real(10, p.x);
            self.real(20, p.y);
            if *b != 0.0 {
                self.real(42, *b);
            }
        }
    }

    fn line(&mut self, a: DVec3, b: DVec3, style: &Style) {
        self.head("LINE", style, "AcDbLine");
        self.point(10, a);
        self.point(11, b);
    }

    /// LINE, or a 3D POLYLINE with its VERTEX and SEQEND entities.
    fn space(&mut self, v: &[DVec3], closed: bool, style: &Style) {
        if v.len() == 2 && !closed {
            return self.line(v[0], v[1], style);
        }
        let h = self.head("POLYLINE", style, "AcDb3dPolyline");
        self.int(66, 1);
        self.point(10, DVec3::ZERO);
        self.int(70, 8 | i64::from(closed));
        let owner = std::mem::replace(&mut self.owner, h);
        for p in v {
            self.head("VERTEX", style, "AcDbVertex");
            if !self.r12 {
                self.tag(100, "AcDb3dPolylineVertex");
            }
            self.point(10, *p);
            self.int(70, 32);
        }
        self.head("SEQEND", style, "");
        self.owner = owner;
    }

    /// An R12 2D POLYLINE of vertices with bulges, with its VERTEX and SEQEND entities.
    fn polyline2d(&mut self, v: &[(DVec2, f64)], z: f64, closed: bool, style: &Style) {
        self.head("POLYLINE", style, "");
        self.int(66, 1);
        self.point(10, DVec3::new(0.0, 0.0, z));
        self.int(70, i64::from(closed));
        for (p, b) in v {
            self.head("VERTEX", style, "");
            self.point(10, p.extend(z));
            if *b != 0.0 {
                self.real(42, *b);
            }
        }
        self.head("SEQEND", style, "");
    }

    /// A polyline standing for a curve (R12), within the tolerance.
    fn flattened(&mut self, segs: &[Segment], style: &Style) -> Result<(), String> {
        let estimate: f64 = segs
            .iter()
            .map(|s| crate::measure::flatten_estimate(s, self.tolerance))
            .sum();
        if !(self.vertices as f64 + estimate <= MAX_R12_VERTICES as f64) {
            return Err(format!(
                "the R12 polylines for the curves would need more than {MAX_R12_VERTICES} vertices within {}: raise the tolerance, or write R2000, which keeps the curves",
                fmt_f64(self.tolerance)
            ));
        }
        let sub = Subpath::new(segs.to_vec(), false);
        let pts = sub
            .flatten_bounded(self.tolerance)
            .map_err(|e| format!("cannot write this curve as an R12 polyline: {e}"))?;
        self.flattened += 1;
        self.vertices += pts.len();
        let z = pts[0].z;
        if pts.iter().all(|p| p.z == z) {
            let v: Vec<(DVec2, f64)> = pts.iter().map(|p| (p.truncate(), 0.0)).collect();
            self.polyline2d(&v, z, false, style);
        } else {
            self.space(&pts, false, style);
        }
        Ok(())
    }

    /// ARC or CIRCLE for a circular arc, ELLIPSE for an elliptic one (R12: a polyline).
    fn arc(&mut self, a: &Arc, style: &Style) -> Result<(), String> {
        // Counter-clockwise about the normal: flip v for a negative sweep.
        let (v, start, sweep) = if a.sweep < 0.0 {
            (-a.v, -a.start, -a.sweep)
        } else {
            (a.v, a.start, a.sweep)
        };
        let (ru, rv) = (a.u.length(), v.length());
        let circular = (ru - rv).abs() <= 1e-12 * ru && a.u.dot(v).abs() <= 1e-12 * ru * rv;
        let normal = a.u.cross(v).normalize_or_zero();
        if normal == DVec3::ZERO {
            return Err("an arc with a degenerate ellipse (its axes are parallel)".into());
        }
        if circular {
            let o = ocs(normal);
            let inv = o.inverse();
            let c = inv.transform_point3(a.center);
            let ux = inv.transform_vector3(a.u);
            let phi = ux.y.atan2(ux.x);
            let full = sweep >= TAU;
            self.head(if full { "CIRCLE" } else { "ARC" }, style, "AcDbCircle");
            self.point(10, c);
            self.real(40, ru);
            if normal != DVec3::Z {
                self.point(210, normal);
            }
            if !full {
                if !self.r12 {
                    self.tag(100, "AcDbArc");
                }
                let s = (phi + start).to_degrees().rem_euclid(360.0);
                self.real(50, s);
                self.real(51, (s + sweep.to_degrees()).rem_euclid(360.0));
            }
            return Ok(());
        }
        if self.r12 {
            return self.flattened(&[Segment::Arc(*a)], style);
        }
        // Principal axes: the parameter shift t0 with tan(2 t0) = 2 u.v / (u.u - v.v) makes
        // the semi-diameters perpendicular.
        let t0 = 0.5 * (2.0 * a.u.dot(v)).atan2(a.u.dot(a.u) - v.dot(v));
        let (s0, c0) = t0.sin_cos();
        let (mut major, mut minor) = (a.u * c0 + v * s0, v * c0 - a.u * s0);
        let mut start = start - t0;
        if minor.length() > major.length() {
            (major, minor) = (minor, -major);
            start -= PI / 2.0;
        }
        // With a clockwise sweep the extrusion would point down; the arc is written the
        // other way round instead (the same points), since many programs draw an ELLIPSE
        // as if its extrusion were +Z.
        let mut normal = major.cross(minor).normalize();
        let (mut s, mut e) = (start, start + sweep);
        if normal.z < 0.0 && normal.x == 0.0 && normal.y == 0.0 {
            normal = DVec3::Z;
            minor = -minor;
            (s, e) = (-e, -s);
        }
        self.head("ELLIPSE", style, "AcDbEllipse");
        self.point(10, a.center);
        self.point(11, major);
        self.point(210, normal);
        self.real(40, (minor.length() / major.length()).min(1.0));
        if sweep >= TAU {
            self.real(41, 0.0);
            self.real(42, TAU);
        } else {
            self.real(41, s.rem_euclid(TAU));
            let e = e.rem_euclid(TAU);
            self.real(42, if e == s.rem_euclid(TAU) { e + TAU } else { e });
        }
        Ok(())
    }

    /// A HATCH (R2000) of the path's subpaths as boundary paths: polyline paths where they
    /// hold lines and circular arcs, edge paths (lines, circular and elliptic arcs,
    /// splines) otherwise, all in one plane z = const. `false`, with nothing written, when
    /// the boundaries do not fit a HATCH.
    fn hatch(&mut self, path: &Path, pattern: &str, style: &Style) -> bool {
        let Some(z) = path.segments().next().map(|s| s.start().z) else {
            return false;
        };
        let flat = |s: &Segment| match s {
            Segment::Line([a, b]) => a.z == z && b.z == z,
            Segment::Arc(a) => a.center.z == z && a.u.z == 0.0 && a.v.z == 0.0,
            _ => s
                .control_points()
                .or_else(|| match s {
                    Segment::BSpline(b) => Some(b.points().to_vec()),
                    _ => None,
                })
                .is_some_and(|p| p.iter().all(|q| q.z == z)),
        };
        if !path.segments().all(flat) || path.subpaths.iter().any(|s| s.segments.is_empty()) {
            return false;
        }
        let mut body = String::new();
        for sub in &path.subpaths {
            if !hatch_path(&mut body, sub, self.join) {
                return false;
            }
        }
        let solid = pattern.eq_ignore_ascii_case("SOLID");
        self.head("HATCH", style, "AcDbHatch");
        self.point(10, DVec3::new(0.0, 0.0, z));
        self.point(210, DVec3::Z);
        self.tag(
            2,
            &escape(if pattern.is_empty() { "SOLID" } else { pattern }, false),
        );
        self.int(70, i64::from(solid || pattern.is_empty()));
        self.int(71, 0);
        self.int(91, path.subpaths.len() as i64);
        self.text.push_str(&body);
        self.int(75, 0);
        self.int(76, 1);
        if !(solid || pattern.is_empty()) {
            // The pattern's lines are not known here: its name, angle 0, scale 1.
            self.real(52, 0.0);
            self.real(41, 1.0);
            self.int(77, 0);
            self.int(78, 0);
        }
        self.int(98, 0);
        true
    }

    /// One SPLINE for a chain of polynomial Bezier segments: the clamped B-spline with every
    /// interior knot of multiplicity `degree`, then as few knots as the curve allows.
    fn beziers(&mut self, segs: &[&Segment], style: &Style) -> Result<(), String> {
        if self.r12 {
            let owned: Vec<Segment> = segs.iter().map(|s| (*s).clone()).collect();
            return self.flattened(&owned, style);
        }
        let pieces: Vec<_> = segs
            .iter()
            .filter_map(|s| match s {
                Segment::Bezier(b) => Some(b.clone()),
                _ => None,
            })
            .collect();
        let breaks: Vec<f64> = (0..=pieces.len()).map(|i| i as f64).collect();
        let b = match BSpline::from_bezier(&pieces, &breaks) {
            Ok(b) => b,
            // The pieces meet within the drawing's tolerance but not within the chain's
            // own (a small chain far from the rest): one SPLINE per piece.
            Err(_) if pieces.len() > 1 => {
                for s in segs {
                    self.beziers(std::slice::from_ref(s), style)?;
                }
                return Ok(());
            }
            Err(e) => return Err(e.to_string()),
        };
        let size = b.hull_size();
        let b = if pieces.len() > 1 {
            b.remove_knots(1e-13 * size)
        } else {
            b
        };
        self.spline(&b, style);
        Ok(())
    }

    fn spline_segment(&mut self, s: &Segment, style: &Style) -> Result<(), String> {
        if self.r12 {
            return self.flattened(std::slice::from_ref(s), style);
        }
        match s {
            Segment::BSpline(b) => self.spline(b, style),
            Segment::Rational(r) => {
                let b = BSpline::from_rational_pieces(std::slice::from_ref(r), &[0.0, 1.0])
                    .map_err(|e| e.to_string())?;
                self.spline(&b, style);
            }
            _ => unreachable!("runs put only rational curves and B-splines here"),
        }
        Ok(())
    }

    /// SPLINE (R2000): degree, knots, weights and control points as they are.
    fn spline(&mut self, b: &BSpline<DVec3>, style: &Style) {
        let pts = b.points();
        let planar = pts.iter().all(|p| p.z == pts[0].z);
        self.head("SPLINE", style, "AcDbSpline");
        if planar {
            self.point(210, DVec3::Z);
        }
        let rational = b.weights().is_some();
        self.int(70, i64::from(planar) * 8 + i64::from(rational) * 4);
        self.int(71, b.degree() as i64);
        self.int(72, b.knots().len() as i64);
        self.int(73, pts.len() as i64);
        self.int(74, 0);
        self.real(42, 1e-10);
        self.real(43, 1e-10);
        for k in b.knots() {
            self.real(40, *k);
        }
        if let Some(w) = b.weights() {
            for x in w {
                self.real(41, *x);
            }
        }
        for p in pts {
            self.point(10, *p);
        }
    }

    fn header(&self, out: &mut String, unit: Unit, code: Option<i64>, lo: DVec3, hi: DVec3) {
        let (lo, hi) = if lo.x <= hi.x {
            (lo, hi)
        } else {
            (DVec3::splat(1e20), DVec3::splat(-1e20))
        };
        out.push_str("0\nSECTION\n2\nHEADER\n");
        let _ = write!(
            out,
            "9\n$ACADVER\n1\n{}\n",
            if self.r12 { "AC1009" } else { "AC1015" }
        );
        if !self.r12 {
            out.push_str("9\n$ACADMAINTVER\n70\n6\n");
        }
        out.push_str("9\n$DWGCODEPAGE\n3\nANSI_1252\n");
        out.push_str("9\n$INSBASE\n10\n0.0\n20\n0.0\n30\n0.0\n");
        for (name, p) in [("$EXTMIN", lo), ("$EXTMAX", hi)] {
            let _ = write!(
                out,
                "9\n{name}\n10\n{}\n20\n{}\n30\n{}\n",
                num(p.x),
                num(p.y),
                num(p.z)
            );
        }
        if self.r12 {
            out.push_str("9\n$HANDLING\n70\n1\n");
        }
        let _ = write!(out, "9\n$HANDSEED\n5\n{:X}\n", self.next);
        if !self.r12 {
            let imperial = matches!(
                unit,
                Unit::In | Unit::Ft | Unit::Yd | Unit::Mi | Unit::Mil | Unit::Microinch
            );
            let _ = write!(
                out,
                "9\n$MEASUREMENT\n70\n{}\n9\n$INSUNITS\n70\n{}\n",
                u8::from(!imperial),
                code.unwrap_or(0)
            );
        }
        out.push_str("0\nENDSEC\n");
        if !self.r12 {
            out.push_str("0\nSECTION\n2\nCLASSES\n0\nENDSEC\n");
        }
    }

    fn tables(&mut self, out: &mut String) {
        let r12 = self.r12;
        // A table: its handle and entries (each entry's groups after its handle and owner).
        let table = |out: &mut String, name: &str, h: &str, entries: &[(&str, String)]| {
            let _ = write!(out, "0\nTABLE\n2\n{name}\n");
            if !r12 {
                let _ = write!(out, "5\n{h}\n330\n0\n100\nAcDbSymbolTable\n");
            }
            let _ = write!(out, "70\n{}\n", entries.len());
            if name == "DIMSTYLE" && !r12 {
                out.push_str("100\nAcDbDimStyleTable\n");
            }
            for (eh, body) in entries {
                let code = if name == "DIMSTYLE" { 105 } else { 5 };
                let _ = write!(out, "0\n{name}\n{code}\n{eh}\n");
                if !r12 {
                    let sub = match name {
                        "VPORT" => "AcDbViewportTableRecord",
                        "LTYPE" => "AcDbLinetypeTableRecord",
                        "LAYER" => "AcDbLayerTableRecord",
                        "STYLE" => "AcDbTextStyleTableRecord",
                        "APPID" => "AcDbRegAppTableRecord",
                        "DIMSTYLE" => "AcDbDimStyleTableRecord",
                        _ => "AcDbBlockTableRecord",
                    };
                    let _ = write!(out, "330\n{h}\n100\nAcDbSymbolTableRecord\n100\n{sub}\n");
                }
                out.push_str(body);
            }
            out.push_str("0\nENDTAB\n");
        };
        out.push_str("0\nSECTION\n2\nTABLES\n");
        table(
            out,
            "VPORT",
            "8",
            &[(
                "20",
                "2\n*Active\n70\n0\n10\n0.0\n20\n0.0\n11\n1.0\n21\n1.0\n12\n0.0\n22\n0.0\n40\n1.0\n41\n1.0\n".into(),
            )],
        );
        let continuous = |name: &str| format!("2\n{name}\n70\n0\n3\n\n72\n65\n73\n0\n40\n0.0\n");
        let mut lt = vec![
            ("21", continuous("ByBlock")),
            ("22", continuous("ByLayer")),
            ("23", continuous("Continuous")),
        ];
        // Named linetypes: their patterns are not known here, so they are solid.
        let names: Vec<String> = self.linetypes.keys().cloned().collect();
        let handles: Vec<String> = (0..names.len()).map(|_| self.handle()).collect();
        for (n, h) in names.iter().zip(&handles) {
            lt.push((h.as_str(), continuous(n)));
        }
        if !names.is_empty() {
            self.warnings.push(Warning {
                line: None,
                message: format!(
                    "linetype patterns are not kept: {} written as solid lines under their names",
                    names.join(", ")
                ),
            });
        }
        table(out, "LTYPE", "5", &lt);
        let layers: Vec<(String, (i64, bool, bool))> = self
            .layers
            .map
            .iter()
            .map(|(k, v)| (k.clone(), *v))
            .collect();
        let lh: Vec<String> = layers.iter().map(|_| self.handle()).collect();
        let entries: Vec<(&str, String)> = layers
            .iter()
            .zip(&lh)
            .map(|((name, (color, frozen, off)), h)| {
                (
                    h.as_str(),
                    format!(
                        "2\n{}\n70\n{}\n62\n{}\n6\nContinuous\n",
                        escape(name, r12),
                        i64::from(*frozen),
                        if *off { -color } else { *color }
                    ),
                )
            })
            .collect();
        table(out, "LAYER", "2", &entries);
        table(
            out,
            "STYLE",
            "3",
            &[(
                "24",
                "2\nStandard\n70\n0\n40\n0.0\n41\n1.0\n50\n0.0\n71\n0\n42\n2.5\n3\ntxt\n4\n\n"
                    .into(),
            )],
        );
        table(out, "VIEW", "6", &[]);
        table(out, "UCS", "7", &[]);
        table(out, "APPID", "9", &[("25", "2\nACAD\n70\n0\n".into())]);
        table(
            out,
            "DIMSTYLE",
            "A",
            &[("26", "2\nStandard\n70\n0\n".into())],
        );
        if !r12 {
            table(
                out,
                "BLOCK_RECORD",
                "1",
                &[
                    ("1F", "2\n*Model_Space\n".into()),
                    ("1B", "2\n*Paper_Space\n".into()),
                ],
            );
        }
        out.push_str("0\nENDSEC\n");
    }

    fn blocks(&self, out: &mut String) {
        out.push_str("0\nSECTION\n2\nBLOCKS\n");
        for (name, record, begin, end) in [
            ("Model_Space", "1F", "1C", "1D"),
            ("Paper_Space", "1B", "1E", "27"),
        ] {
            let name = if self.r12 {
                format!("${}", name.to_uppercase())
            } else {
                format!("*{name}")
            };
            let _ = write!(out, "0\nBLOCK\n5\n{begin}\n");
            if !self.r12 {
                let _ = write!(out, "330\n{record}\n100\nAcDbEntity\n");
            }
            if name.contains("Paper") && !self.r12 {
                out.push_str("67\n1\n");
            }
            out.push_str("8\n0\n");
            if !self.r12 {
                out.push_str("100\nAcDbBlockBegin\n");
            }
            let _ = write!(
                out,
                "2\n{name}\n70\n0\n10\n0.0\n20\n0.0\n30\n0.0\n3\n{name}\n1\n\n0\nENDBLK\n5\n{end}\n"
            );
            if !self.r12 {
                let _ = write!(out, "330\n{record}\n100\nAcDbEntity\n");
                if name.contains("Paper") {
                    out.push_str("67\n1\n");
                }
            }
            out.push_str("8\n0\n");
            if !self.r12 {
                out.push_str("100\nAcDbBlockEnd\n");
            }
        }
        out.push_str("0\nENDSEC\n");
    }

    fn objects(&self, out: &mut String) {
        // The root dictionary (owner 0) with its one required entry, ACAD_GROUP.
        out.push_str(
            "0\nSECTION\n2\nOBJECTS\n\
             0\nDICTIONARY\n5\nC\n330\n0\n100\nAcDbDictionary\n281\n1\n3\nACAD_GROUP\n350\nD\n\
             0\nDICTIONARY\n5\nD\n330\nC\n100\nAcDbDictionary\n281\n1\n\
             0\nENDSEC\n",
        );
    }
}

/// A name in the file's text encoding: R2000 text is ANSI_1252 with non-ASCII characters
/// as `\U+XXXX` (characters beyond the Basic Multilingual Plane as `_`); R12 names are
/// ASCII already.
fn escape(s: &str, r12: bool) -> String {
    if r12 || s.is_ascii() {
        return s.to_string();
    }
    let mut out = String::new();
    for c in s.chars() {
        match u32::from(c) {
            x if x < 0x80 => out.push(c),
            x if x <= 0xFFFF => {
                let _ = write!(out, "\\U+{x:04X}");
            }
            _ => out.push('_'),
        }
    }
    out
}

/// One HATCH boundary path into `out` (ends closer than `join` meet); `false` for a
/// segment a boundary cannot hold.
fn hatch_path(out: &mut String, sub: &Subpath, join: f64) -> bool {
    let t = |out: &mut String, code: i32, v: &str| {
        let _ = write!(out, "{code}\n{v}\n");
    };
    let segs = &sub.segments;
    if segs.iter().all(|s| flat_piece(s).is_some()) {
        let mut v = bulge_vertices(segs);
        let last = segs[segs.len() - 1].end().truncate();
        if last.distance(v[0].0) > join {
            // An open boundary: closed by a line.
            v.push((last, 0.0));
        }
        let bulges = v.iter().any(|(_, b)| *b != 0.0);
        t(out, 92, "2");
        t(out, 72, if bulges { "1" } else { "0" });
        t(out, 73, "1");
        t(out, 93, &v.len().to_string());
        for (p, b) in &v {
            t(out, 10, &num(p.x));
            t(out, 20, &num(p.y));
            if bulges {
                t(out, 42, &num(*b));
            }
        }
        t(out, 97, "0");
        return true;
    }
    t(out, 92, "1");
    t(out, 93, &segs.len().to_string());
    for s in segs {
        match s {
            Segment::Line([a, b]) => {
                t(out, 72, "1");
                for (c, p) in [(10, a), (11, b)] {
                    t(out, c, &num(p.x));
                    t(out, c + 10, &num(p.y));
                }
            }
            Segment::Arc(a) => {
                let Some((major, ratio, start, sweep)) = flat_ellipse(a) else {
                    return false;
                };
                let circle = (ratio - 1.0).abs() <= 1e-12;
                t(out, 72, if circle { "2" } else { "3" });
                t(out, 10, &num(a.center.x));
                t(out, 20, &num(a.center.y));
                // A circle's angles count from +X, an ellipse's from its major axis.
                let phi = if circle { major.y.atan2(major.x) } else { 0.0 };
                if circle {
                    t(out, 40, &num(major.length()));
                } else {
                    t(out, 11, &num(major.x));
                    t(out, 21, &num(major.y));
                    t(out, 40, &num(ratio));
                }
                // Clockwise edges store 360 - angle (the reader takes their complements).
                let (s0, sw) = ((phi + start).to_degrees(), sweep.to_degrees());
                let (a0, ccw) = if sw >= 0.0 { (s0, true) } else { (-s0, false) };
                let a0 = a0.rem_euclid(360.0);
                t(out, 50, &num(a0));
                t(out, 51, &num(a0 + sw.abs()));
                t(out, 73, if ccw { "1" } else { "0" });
            }
            _ => {
                let b = match s {
                    Segment::BSpline(b) => b.clone(),
                    Segment::Bezier(b) => {
                        match BSpline::from_bezier(std::slice::from_ref(b), &[0.0, 1.0]) {
                            Ok(b) => b,
                            Err(_) => return false,
                        }
                    }
                    Segment::Rational(r) => {
                        match BSpline::from_rational_pieces(std::slice::from_ref(r), &[0.0, 1.0]) {
                            Ok(b) => b,
                            Err(_) => return false,
                        }
                    }
                    _ => return false,
                };
                t(out, 72, "4");
                t(out, 94, &b.degree().to_string());
                t(out, 73, if b.weights().is_some() { "1" } else { "0" });
                t(out, 74, "0");
                t(out, 95, &b.knots().len().to_string());
                t(out, 96, &b.points().len().to_string());
                for k in b.knots() {
                    t(out, 40, &num(*k));
                }
                for (i, p) in b.points().iter().enumerate() {
                    t(out, 10, &num(p.x));
                    t(out, 20, &num(p.y));
                    if let Some(w) = b.weights() {
                        t(out, 42, &num(w[i]));
                    }
                }
            }
        }
    }
    t(out, 97, "0");
    true
}

/// An arc in a plane z = const as (major axis, ratio, start, signed sweep) in the frame
/// where the minor axis is +Z x major (counter-clockwise seen from +Z); `None` for an arc
/// out of such a plane or with parallel axes.
fn flat_ellipse(a: &Arc) -> Option<(DVec3, f64, f64, f64)> {
    if a.u.z != 0.0 || a.v.z != 0.0 || a.u.cross(a.v).z == 0.0 {
        return None;
    }
    let (u, v) = (a.u, a.v);
    let t0 = 0.5 * (2.0 * u.dot(v)).atan2(u.dot(u) - v.dot(v));
    let (s0, c0) = t0.sin_cos();
    let (mut major, mut minor) = (u * c0 + v * s0, v * c0 - u * s0);
    let mut start = a.start - t0;
    if minor.length() > major.length() {
        (major, minor) = (minor, -major);
        start -= PI / 2.0;
    }
    let mut sweep = a.sweep;
    if major.cross(minor).z < 0.0 {
        // The mirrored frame: t -> -t.
        start = -start;
        sweep = -sweep;
    }
    Some((major, minor.length() / major.length(), start, sweep))
}

/// The vertices with bulges of a run of flat segments (each [`flat_piece`]), the last end
/// left out. A vertex comes from a line's exact end where there is one: an arc's ends are
/// computed, and round.
fn bulge_vertices(segs: &[Segment]) -> Vec<(DVec2, f64)> {
    let mut v = Vec::with_capacity(segs.len() + 1);
    for (j, s) in segs.iter().enumerate() {
        let Some((p, bulges)) = flat_piece(s) else {
            continue;
        };
        let a = match (s, j.checked_sub(1).map(|i| &segs[i])) {
            (Segment::Line([a, _]), _) => *a,
            (_, Some(Segment::Line([_, b]))) => *b,
            _ => s.start(),
        };
        match bulges {
            Bulge::One(b) => v.push((a.truncate(), b)),
            Bulge::Two(b) => {
                v.push((a.truncate(), b));
                v.push((p.truncate(), b));
            }
        }
    }
    v
}

/// How a flat segment enters a polyline: one vertex with a bulge, or two for an arc of a
/// full turn (two halves).
enum Bulge {
    One(f64),
    Two(f64),
}

/// Whether a segment can be a piece of an LWPOLYLINE (a line, or a circular arc in a plane
/// z = const), with the arc's half-way point (for a full turn) and its bulge.
fn flat_piece(s: &Segment) -> Option<(DVec3, Bulge)> {
    match s {
        Segment::Line([a, b]) => (a.z == b.z && a != b).then_some((*b, Bulge::One(0.0))),
        Segment::Arc(a) => {
            let sweep = bulge_sweep(a)?;
            if sweep.abs() < TAU {
                Some((a.eval(1.0), Bulge::One((sweep / 4.0).tan())))
            } else if sweep.abs() == TAU {
                Some((a.eval(0.5), Bulge::Two((sweep / 8.0).tan())))
            } else {
                None
            }
        }
        _ => None,
    }
}

/// The signed sweep of a circular arc in a plane z = const (positive counter-clockwise
/// seen from +Z); `None` for other arcs.
fn bulge_sweep(a: &Arc) -> Option<f64> {
    let (ru, rv) = (a.u.length(), a.v.length());
    let circular = a.u.z == 0.0
        && a.v.z == 0.0
        && ru > 0.0
        && (ru - rv).abs() <= 1e-12 * ru
        && a.u.dot(a.v).abs() <= 1e-12 * ru * rv;
    if !circular || !a.sweep.is_finite() {
        return None;
    }
    let turn = a.u.cross(a.v).z.signum();
    Some(a.sweep * turn)
}
