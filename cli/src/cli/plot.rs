//! `batten plot`: an SVG (or PNG, through resvg) of the curves, their control polygons and
//! their joints coloured by continuity class, corners marked; with `--compare`, a second
//! file beneath.

use super::{CliError, display, format_of, read_input, write_output};
use crate::PlotArgs;
use batten::continuity::{Continuity, Tolerances, analyze};
use batten::io::{Document, Format};
use batten::{DVec3, Segment};
use std::fmt::Write as _;
use std::process::ExitCode;

pub fn run(a: &PlotArgs) -> Result<ExitCode, CliError> {
    let (doc, format) = read_input(&a.input, format_of(a.from), false)?;
    let other = match &a.compare {
        Some(p) => Some(read_input(p, None, false)?),
        None => None,
    };
    let svg = picture(&doc, format, other.as_ref().map(|(d, _)| d), a.corner_angle);
    let out = display(&a.output);
    let png = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    let bytes = if png {
        render_png(&svg).map_err(|m| CliError::input(&out, m))?
    } else {
        svg.into_bytes()
    };
    let mut inputs = vec![a.input.clone()];
    inputs.extend(a.compare.clone());
    write_output(&a.output, &[bytes], &inputs, a.force)?;
    Ok(ExitCode::SUCCESS)
}

/// The colour of a joint's class.
fn colour(c: Continuity) -> &'static str {
    match c {
        Continuity::None => "#d62728",
        Continuity::C0 => "#ff7f0e",
        Continuity::G1 => "#e6c200",
        Continuity::C1 => "#2ca02c",
        Continuity::G2 | Continuity::C2 => "#1f77b4",
    }
}

/// Model to picture coordinates: x as is, y flipped for the y-up formats (OBJ, glTF) so
/// that drawings appear upright; SVG is y-down already.
fn project(p: DVec3, flip: bool) -> (f64, f64) {
    (p.x, if flip { -p.y } else { p.y })
}

fn draw(out: &mut String, doc: &Document, flip: bool, stroke: &str, tol: f64, unit: f64) {
    for p in &doc.paths {
        for s in &p.subpaths {
            let pts = s.flatten(tol);
            if pts.len() < 2 {
                continue;
            }
            let mut d = String::new();
            for (i, q) in pts.iter().enumerate() {
                let (x, y) = project(*q, flip);
                let _ = write!(d, "{}{x:.6} {y:.6}", if i == 0 { "M" } else { " L" });
            }
            let _ = writeln!(
                out,
                r#"<path d="{d}" fill="none" stroke="{stroke}" stroke-width="{w}"/>"#,
                w = 1.5 * unit
            );
        }
    }
}

/// The picture as SVG text.
pub fn picture(
    doc: &Document,
    format: Format,
    other: Option<&Document>,
    corner_angle: f64,
) -> String {
    let flip = format != Format::Svg;
    let size = doc.size();
    let mut lo = (f64::INFINITY, f64::INFINITY);
    let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut grow = |d: &Document| {
        for p in &d.paths {
            for s in p.segments() {
                for q in s.control_points().unwrap_or_default() {
                    let (x, y) = project(q, flip);
                    lo = (lo.0.min(x), lo.1.min(y));
                    hi = (hi.0.max(x), hi.1.max(y));
                }
            }
        }
    };
    grow(doc);
    if let Some(o) = other {
        grow(o);
    }
    if !(lo.0.is_finite() && hi.0.is_finite()) {
        lo = (0.0, 0.0);
        hi = (1.0, 1.0);
    }
    let span = (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-300);
    let margin = 0.05 * span;
    // One "unit" is a thousandth of the picture: stroke widths and marks scale with it.
    let unit = span / 1000.0;
    let (w, h) = (hi.0 - lo.0 + 2.0 * margin, hi.1 - lo.1 + 2.0 * margin);
    let px = 1000.0;
    let (pw, ph) = if w >= h {
        (px, px * h / w)
    } else {
        (px * w / h, px)
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{pw:.0}" height="{ph:.0}" viewBox="{} {} {w} {h}">"#,
        lo.0 - margin,
        lo.1 - margin
    );
    let _ = writeln!(
        out,
        r#"<rect x="{}" y="{}" width="{w}" height="{h}" fill="white"/>"#,
        lo.0 - margin,
        lo.1 - margin
    );
    let tol = size * 1e-4;
    if let Some(o) = other {
        let _ = writeln!(out, r#"<g opacity="0.6">"#);
        draw(&mut out, o, flip, "#d62728", tol, unit);
        let _ = writeln!(out, "</g>");
    }
    // Control polygons.
    for p in &doc.paths {
        for s in p.segments() {
            if matches!(s, Segment::Line(_)) {
                continue;
            }
            let Some(cp) = s.control_points() else {
                continue;
            };
            let pts: Vec<String> = cp
                .iter()
                .map(|q| {
                    let (x, y) = project(*q, flip);
                    format!("{x:.6},{y:.6}")
                })
                .collect();
            let _ = writeln!(
                out,
                r##"<polyline points="{}" fill="none" stroke="#999" stroke-width="{}" stroke-dasharray="{} {}"/>"##,
                pts.join(" "),
                0.7 * unit,
                4.0 * unit,
                3.0 * unit
            );
            for q in &cp[1..cp.len() - 1] {
                let (x, y) = project(*q, flip);
                let _ = writeln!(
                    out,
                    r##"<circle cx="{x:.6}" cy="{y:.6}" r="{}" fill="#999"/>"##,
                    2.5 * unit
                );
            }
        }
    }
    draw(&mut out, doc, flip, "black", tol, unit);
    // Joints, and open ends.
    let tols = Tolerances::for_size(size);
    for p in &doc.paths {
        for s in &p.subpaths {
            for j in analyze(s, &tols) {
                let (x, y) = project(j.position, flip);
                let c = colour(j.continuity);
                if batten::continuity::is_corner(&j, corner_angle) {
                    let r = 6.0 * unit;
                    let _ = writeln!(
                        out,
                        r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="{c}" stroke-width="{}"><title>corner {:.2} deg</title></rect>"#,
                        x - r,
                        y - r,
                        2.0 * r,
                        2.0 * r,
                        1.5 * unit,
                        j.angle_deg
                    );
                } else {
                    let _ = writeln!(
                        out,
                        r#"<circle cx="{x:.6}" cy="{y:.6}" r="{}" fill="{c}"><title>{} angle {:.4} deg</title></circle>"#,
                        5.0 * unit,
                        j.continuity.name(),
                        j.angle_deg
                    );
                }
            }
        }
    }
    out.push_str("</svg>\n");
    out
}

fn render_png(svg: &str) -> Result<Vec<u8>, String> {
    let tree = resvg::usvg::Tree::from_str(svg, &resvg::usvg::Options::default())
        .map_err(|e| format!("cannot render the picture: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width().max(1), size.height().max(1))
        .ok_or("cannot allocate the picture")?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| format!("cannot encode PNG: {e}"))
}
