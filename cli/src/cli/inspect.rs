//! `batten inspect`: one entry per subpath (name, kind, closed, segments, degree, length,
//! bounds) with its joint table; `--json` prints the schema documented in README.md, and
//! `--require` turns it into a lint.

use super::{CliError, display, format_of, level_of, read_input};
use crate::InspectArgs;
use batten::continuity::{JointReport, Tolerances, analyze, is_corner};
use batten::io::{Document, Format};
use batten::{CurveKind, DVec3, Path, Segment, Subpath};
use serde_json::{Value, json};
use std::process::ExitCode;

pub fn run(a: &InspectArgs) -> Result<ExitCode, CliError> {
    if !(a.corner_angle >= 0.0) {
        return Err(CliError::usage("--corner-angle must be non-negative"));
    }
    let (mut doc, format) = read_input(&a.input, format_of(a.from), false)?;
    // Everything is reported in the model frame: y up, in the document's unit.
    doc.to_model();
    let name = display(&a.input);
    let report = report(&doc, format, &name, a.corner_angle);
    let text = if a.json {
        serde_json::to_string_pretty(&report).unwrap_or_default() + "\n"
    } else {
        table(&report)
    };
    super::print_stdout(&text)?;
    for w in &doc.warnings {
        eprintln!("{name}: warning: {w}");
    }
    let Some(level) = a.require.map(level_of) else {
        return Ok(ExitCode::SUCCESS);
    };
    let mut below = 0;
    for entry in report["paths"].as_array().into_iter().flatten() {
        for j in entry["joints"].as_array().into_iter().flatten() {
            let class = j["continuity"].as_str().unwrap_or("none");
            let rank = ["none", "C0", "G1", "C1", "G2", "C2"]
                .iter()
                .position(|c| *c == class)
                .unwrap_or(0);
            if rank < level as usize && !j["corner"].as_bool().unwrap_or(false) {
                below += 1;
                eprintln!(
                    "{name}: path {} subpath {} joint {} at {}: {class}, below {} (angle {:.4} deg, gap {:.3e})",
                    entry["path"],
                    entry["subpath"],
                    j["index"],
                    j["position"],
                    level.name(),
                    j["angle_deg"].as_f64().unwrap_or(f64::NAN),
                    j["gap"].as_f64().unwrap_or(f64::NAN),
                );
            }
        }
    }
    if below > 0 {
        eprintln!("{name}: {below} joint(s) below {}", level.name());
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

fn kind_name(p: &Path, s: &Subpath) -> &'static str {
    if s.segments
        .iter()
        .any(|x| matches!(x, Segment::BSpline(b) if b.is_rational()))
    {
        return "nurbs";
    }
    if s.segments.iter().any(|x| matches!(x, Segment::BSpline(_))) {
        return "bspline";
    }
    match p.source.as_ref().map(|s| &s.kind) {
        Some(CurveKind::Polyline) => "polyline",
        Some(CurveKind::Bezier) => "bezier",
        Some(CurveKind::CatmullRom) => "catmull-rom",
        Some(CurveKind::Taylor) => "taylor",
        Some(CurveKind::BasisMatrix { .. }) => "bmatrix",
        Some(CurveKind::BSpline) => "bspline",
        Some(CurveKind::Hermite) => "hermite",
        None if s.segments.iter().all(|x| matches!(x, Segment::Line(_))) => "polyline",
        None => "curve",
    }
}

fn degree(s: &Segment) -> usize {
    match s {
        Segment::Line(_) => 1,
        Segment::Bezier(b) => b.degree(),
        Segment::Rational(r) => r.degree(),
        Segment::Arc(_) => 2,
        Segment::BSpline(b) => b.degree(),
    }
}

/// The B-spline segments of a subpath: degree, knots, weights and the continuity at each
/// interior knot (guaranteed by its multiplicity, and measured).
fn bsplines(s: &Subpath, tol: &Tolerances, corner_angle: f64) -> Vec<Value> {
    s.segments
        .iter()
        .enumerate()
        .filter_map(|(i, seg)| match seg {
            Segment::BSpline(b) => {
                let measured = batten::continuity::analyze_knots(b, tol);
                let knots: Vec<Value> = b
                    .knot_continuity()
                    .iter()
                    .zip(&measured)
                    .map(|(k, j)| {
                        let mut v = joint(j, corner_angle);
                        v["knot"] = json!(k.knot);
                        v["multiplicity"] = json!(k.multiplicity);
                        v["guaranteed"] = json!(k.continuity.map(|c| format!("C{c}")));
                        v
                    })
                    .collect();
                Some(json!({
                    "segment": i,
                    "degree": b.degree(),
                    "rational": b.is_rational(),
                    "clamped": b.is_clamped(),
                    "control_points": b.points().len(),
                    "knot_count": b.knots().len(),
                    "domain": [b.domain().0, b.domain().1],
                    "knots": knots,
                }))
            }
            _ => None,
        })
        .collect()
}

fn v3(p: DVec3) -> Value {
    json!([p.x, p.y, p.z])
}

fn joint(j: &JointReport, corner_angle: f64) -> Value {
    json!({
        "index": j.index,
        "position": v3(j.position),
        "gap": j.gap,
        "angle_deg": j.angle_deg,
        "speed_ratio": j.speed_ratio,
        "continuity": j.continuity.name(),
        "corner": is_corner(j, corner_angle),
        "c1": j.c1,
        "g2": j.g2,
        "c2": j.c2,
    })
}

/// The report as one JSON value: `{file, format, paths: [...]}` with one entry per
/// subpath.
pub fn report(doc: &Document, format: Format, file: &str, corner_angle: f64) -> Value {
    let size = doc.size();
    let tol = Tolerances::for_size(size);
    let mut entries = Vec::new();
    for (pi, p) in doc.paths.iter().enumerate() {
        for (si, s) in p.subpaths.iter().enumerate() {
            let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
            for seg in &s.segments {
                let (a, b) = batten::measure::bounds(seg);
                lo = lo.min(a);
                hi = hi.max(b);
            }
            let bounds = if s.segments.is_empty() {
                Value::Null
            } else {
                json!([v3(lo), v3(hi)])
            };
            let joints: Vec<Value> = analyze(s, &tol)
                .iter()
                .map(|j| joint(j, corner_angle))
                .collect();
            entries.push(json!({
                "path": pi,
                "subpath": si,
                "name": p.name,
                "kind": kind_name(p, s),
                "layer": p.metadata.iter().find(|(k, _)| k == "layer").map(|(_, v)| v.clone()),
                "closed": s.closed,
                "segments": s.segments.len(),
                "degree": s.segments.iter().map(degree).max().unwrap_or(0),
                "length": s.length(1e-9 * size),
                "bounds": bounds,
                "joints": joints,
                "bsplines": bsplines(s, &tol, corner_angle),
            }));
        }
    }
    json!({
        "file": file,
        "format": format.extension(),
        "unit": match doc.frame.unit.symbol() {
            "" => "unitless",
            u => u,
        },
        "page": doc.frame.page.map(|p| json!([p.x, p.y])),
        "paths": entries,
    })
}

fn table(r: &Value) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} ({}), unit {}{}",
        r["file"].as_str().unwrap_or(""),
        r["format"].as_str().unwrap_or(""),
        r["unit"].as_str().unwrap_or("unitless"),
        match r["page"].as_array() {
            Some(p) if p.len() == 2 => format!(
                ", page {} x {}",
                p[0].as_f64().unwrap_or(f64::NAN),
                p[1].as_f64().unwrap_or(f64::NAN)
            ),
            _ => String::new(),
        }
    );
    for e in r["paths"].as_array().into_iter().flatten() {
        let name = e["name"].as_str().unwrap_or("(unnamed)");
        let layer = e["layer"]
            .as_str()
            .map(|l| format!(" on layer {l}"))
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "path {} subpath {} {name}{layer}: {}, {}, {} segments, degree {}, length {:.6}",
            e["path"],
            e["subpath"],
            e["kind"].as_str().unwrap_or(""),
            if e["closed"].as_bool() == Some(true) {
                "closed"
            } else {
                "open"
            },
            e["segments"],
            e["degree"],
            e["length"].as_f64().unwrap_or(f64::NAN),
        );
        if let Some(b) = e["bounds"].as_array() {
            let _ = writeln!(out, "  bounds {} .. {}", b[0], b[1]);
        }
        for b in e["bsplines"].as_array().into_iter().flatten() {
            let _ = writeln!(
                out,
                "  segment {}: {} of degree {}, {} control points, {} knots, domain {}",
                b["segment"],
                if b["rational"].as_bool() == Some(true) {
                    "NURBS"
                } else {
                    "B-spline"
                },
                b["degree"],
                b["control_points"],
                b["knot_count"],
                b["domain"],
            );
            for k in b["knots"].as_array().into_iter().flatten() {
                let _ = writeln!(
                    out,
                    "    knot {} (multiplicity {}): guaranteed {}, measured {}",
                    k["knot"],
                    k["multiplicity"],
                    k["guaranteed"].as_str().unwrap_or("none (a break)"),
                    k["continuity"].as_str().unwrap_or(""),
                );
            }
        }
        let joints = e["joints"].as_array().cloned().unwrap_or_default();
        if !joints.is_empty() {
            let _ = writeln!(
                out,
                "  {:>5}  {:<36} {:>10} {:>10} {:>10}  class",
                "joint", "position", "gap", "angle", "speed"
            );
            for j in joints {
                let _ = writeln!(
                    out,
                    "  {:>5}  {:<36} {:>10.3e} {:>10.4} {:>10.4}  {}{}",
                    j["index"].to_string(),
                    j["position"].to_string(),
                    j["gap"].as_f64().unwrap_or(f64::NAN),
                    j["angle_deg"].as_f64().unwrap_or(f64::NAN),
                    j["speed_ratio"].as_f64().unwrap_or(f64::NAN),
                    j["continuity"].as_str().unwrap_or(""),
                    if j["corner"].as_bool() == Some(true) {
                        " corner"
                    } else {
                        ""
                    },
                );
            }
        }
    }
    out
}
