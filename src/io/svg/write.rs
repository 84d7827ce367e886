//! The SVG writer: standalone documents, one `<path>` per path, in the document's frame.

use super::super::{Error, Frame, Unit, Warning, fmt_f64};
use crate::path::{Path, Segment};
use glam::{DAffine2, DMat2, DVec2};

/// Settings for [`write()`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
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

crate::options::setters!(WriteOptions {
    with_precision => precision: Option<usize>,
    with_relative => relative: bool,
    with_approximate => approximate: Option<f64>,
});

/// Writes a standalone SVG document, one `<path>` per path with its name as `id`, in the
/// document's frame:
/// - paths read from SVG ([`Frame::svg`] set) are written as they are, under the root's
///   own `width`, `height`, `viewBox` and `preserveAspectRatio`, so that they read back
///   bit for bit;
/// - other paths are mapped from the model (y up) to SVG (y down): with a page, `y' =
///   page height - y` under `viewBox="0 0 w h"` (the page's bottom-left corner stays at the
///   origin); without one, `y' = -y` (exact) under a `viewBox` of the bounds. `width` and
///   `height` carry the document's unit (metric units other than CSS's as `mm`, imperial
///   ones as `in`, with the `viewBox` keeping the model's numbers).
///
/// The paint read from SVG (`svg:fill`, `svg:stroke`, `svg:stroke-width`,
/// `svg:fill-rule` metadata) is written back, hidden paths (`svg:hidden`, and `dxf:hidden`
/// for DXF layers off or frozen) get `display="none"`, and Inkscape layers (`layer`) become layer groups. Returns the
/// warnings (3D curves projected to XY, approximations).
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

/// A paint as written: a `url(#id)` reference (a gradient or pattern, which the writer
/// does not write) becomes its fallback colour, or black, so that the path stays drawn.
fn paint(v: &str) -> &str {
    match v.trim().strip_prefix("url(") {
        Some(rest) => match rest.find(')').map(|e| rest[e + 1..].trim()) {
            Some(fallback) if !fallback.is_empty() => fallback,
            _ => "black",
        },
        None => v,
    }
}

/// Bounds of the paths in XY, `(0, 0)..(1, 1)` when there is nothing.
fn bounds_2d(paths: &[Path]) -> (DVec2, DVec2) {
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for s in paths.iter().flat_map(|p| p.segments()) {
        let (a, b) = crate::measure::bounds(s);
        lo = lo.min(a.truncate());
        hi = hi.max(b.truncate());
    }
    if !(lo.x <= hi.x && lo.y <= hi.y) {
        (lo, hi) = (DVec2::ZERO, DVec2::ONE);
    }
    (lo, hi)
}

/// `width` and `height` for a page of `size` in `unit`: the unit itself when CSS has it,
/// else millimetres or inches; `None` when unitless.
fn root_size(size: DVec2, unit: Unit) -> Option<(f64, f64, &'static str, f64)> {
    let css = match unit {
        Unit::Unitless => return None,
        u if u.is_css() => u,
        Unit::Ft | Unit::Yd | Unit::Mi | Unit::Mil | Unit::Microinch => Unit::In,
        _ => Unit::Mm,
    };
    let k = unit.factor_to(css);
    Some((size.x * k, size.y * k, css.symbol(), k))
}

/// [`write()`] into a string.
pub fn to_string(
    paths: &[Path],
    frame: &Frame,
    opts: &WriteOptions,
) -> Result<(String, Vec<Warning>), Error> {
    let mut warnings = Vec::new();
    let f = |x: f64| num(x, opts.precision);
    let mapped;
    let (paths, root, same_space): (&[Path], String, bool) = match &frame.svg {
        Some(svg) => {
            let mut root = String::new();
            for (k, v) in &svg.attributes {
                root.push_str(&format!(" {k}=\"{}\"", xml_attribute(v).0));
            }
            (paths, root, true)
        }
        None => {
            let model = frame.model_paths(paths);
            let (m, view_box, size) = match frame.page {
                Some(page) if page.x > 0.0 && page.y > 0.0 && page.is_finite() => (
                    DAffine2::from_mat2_translation(
                        DMat2::from_cols(DVec2::X, DVec2::NEG_Y),
                        DVec2::new(0.0, page.y),
                    ),
                    [0.0, 0.0, page.x, page.y],
                    page,
                ),
                _ => {
                    let (lo, hi) = bounds_2d(&model);
                    let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
                    (
                        DAffine2::from_mat2(DMat2::from_cols(DVec2::X, DVec2::NEG_Y)),
                        [lo.x, -hi.y, size.x, size.y],
                        size,
                    )
                }
            };
            let m3 = super::super::frame::to_3d(m);
            mapped = model.iter().map(|p| p.transformed(&m3)).collect::<Vec<_>>();
            let mut root = String::new();
            let mut k = 1.0;
            if let Some((w, h, u, to_css)) = root_size(size, frame.unit) {
                root.push_str(&format!(
                    " width=\"{}{u}\" height=\"{}{u}\"",
                    fmt_f64(w),
                    fmt_f64(h)
                ));
                k = to_css;
            }
            if frame.page.is_none() {
                // No page: the viewBox is the bounds, and where its bottom-left corner sits
                // in the model is recorded (in the unit of width and height), so that reading
                // back does not move the drawing.
                root.push_str(&format!(
                    " xmlns:batten=\"{}\" batten:origin=\"{} {}\"",
                    super::BATTEN_NS,
                    fmt_f64(view_box[0] * k),
                    fmt_f64(-(view_box[1] + view_box[3]) * k)
                ));
                if frame.unit == Unit::Unitless {
                    root.push_str(" batten:unit=\"unitless\"");
                }
            }
            root.push_str(&format!(
                " viewBox=\"{} {} {} {}\"",
                f(view_box[0]),
                f(view_box[1]),
                f(view_box[2]),
                f(view_box[3])
            ));
            (&mapped[..], root, false)
        }
    };
    let (lo, hi) = bounds_2d(paths);
    let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
    let mut body = String::new();
    let mut layer: Option<&str> = None;
    let mut layers = false;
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
        let mut attrs = match &path.name {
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
        let meta = |k: &str| {
            path.metadata
                .iter()
                .find(|(m, _)| m == k)
                .map(|(_, v)| v.as_str())
        };
        for (k, attr) in [
            ("svg:fill", "fill"),
            ("svg:stroke", "stroke"),
            ("svg:stroke-width", "stroke-width"),
            ("svg:fill-rule", "fill-rule"),
        ] {
            // A stroke width is a length in the user space it was read in.
            if attr == "stroke-width" && !same_space {
                continue;
            }
            if let Some(v) = meta(k) {
                attrs.push_str(&format!(" {attr}=\"{}\"", xml_attribute(paint(v)).0));
            }
        }
        // Hidden in its source: an SVG element not drawn, a DXF entity on a layer off or
        // frozen.
        if meta("svg:hidden").is_some() || meta("dxf:hidden").is_some() {
            attrs.push_str(" display=\"none\"");
        }
        let this_layer = meta("layer");
        if this_layer != layer {
            if layer.is_some() {
                body.push_str("  </g>\n");
            }
            if let Some(l) = this_layer {
                layers = true;
                let label = xml_attribute(l).0;
                body.push_str(&format!(
                    "  <g inkscape:groupmode=\"layer\" inkscape:label=\"{label}\">\n"
                ));
            }
            layer = this_layer;
        }
        let indent = if layer.is_some() { "    " } else { "  " };
        body.push_str(&format!("{indent}<path{attrs} d=\"{d}\"/>\n"));
    }
    if layer.is_some() {
        body.push_str("  </g>\n");
    }
    let inkscape = if layers {
        " xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\""
    } else {
        ""
    };
    let text = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\"{inkscape}{root} fill=\"none\" stroke=\"black\" stroke-width=\"{}\">\n{body}</svg>\n",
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
                    let mut e = seg.end().truncate();
                    // The closing arc ends where the subpath started: its end computed from
                    // the centre form is a few ulps off, which a reader would take for a
                    // gap and close with a line of no length.
                    if closing && (e - start).abs().max_element() <= 64.0 * f64::EPSILON * scale {
                        e = start;
                    }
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
