//! `batten inspect`: one entry per subpath (name, kind, closed, segments, degree, length,
//! bounds) with its joint table; `--json` prints the schema documented in README.md, and
//! `--require` turns it into a lint.

use super::{CliError, display, format_of, level_of, read_input};
use crate::InspectArgs;
use batten::continuity::{Continuity, JointReport, Tolerances, is_corner, joint_reports};
use batten::io::{Document, Format};
use batten::{CurveKind, DVec3, Path, Segment, Subpath};
use serde_json::{Value, json};
use std::io::Write;
use std::process::ExitCode;

pub fn run(a: &InspectArgs) -> Result<ExitCode, CliError> {
    if !(a.corner_angle >= 0.0) {
        return Err(CliError::usage("--corner-angle must be non-negative"));
    }
    let (mut doc, format) = read_input(&a.input, format_of(a.from), false)?;
    // Everything is reported in the model frame: y up, in the document's unit.
    doc.to_model();
    let name = display(&a.input);
    let level = a.require.map(level_of);
    // One subpath's entry at a time, written as it is made: the memory is the document's
    // and one subpath's, not a value tree of every joint.
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let mut err = std::io::BufWriter::new(std::io::stderr().lock());
    let head = header(&doc, format, &name);
    let mut below = 0usize;
    let mut written = write_start(&mut out, &head, a.json);
    let size = doc.size();
    let tol = Tolerances::for_size(size);
    let mut first = true;
    for (pi, p) in doc.paths.iter().enumerate() {
        for (si, s) in p.subpaths.iter().enumerate() {
            let entry = entry(pi, p, si, s, &tol, size, a.corner_angle);
            let mut sink = Joints {
                out: &mut out,
                written,
                err: &mut err,
                name: &name,
                entry: &entry,
                level,
                corner_angle: a.corner_angle,
                below: 0,
            };
            let joints = joint_reports(s, &tol);
            if a.json {
                sink.json_entry(joints, first);
            } else {
                sink.table_entry(joints);
            }
            first = false;
            below += sink.below;
            written = sink.written;
        }
    }
    if written.is_ok() {
        written = write_end(&mut out, &head, a.json).and_then(|_| out.flush());
    }
    match written {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            return Err(CliError::input("-", e.to_string()));
        }
        _ => {}
    }
    for w in &doc.warnings {
        let _ = writeln!(err, "{name}: warning: {w}");
    }
    let Some(level) = level else {
        let _ = err.flush();
        return Ok(ExitCode::SUCCESS);
    };
    if below > 0 {
        let _ = writeln!(err, "{name}: {below} joint(s) below {}", level.name());
        let _ = err.flush();
        return Ok(ExitCode::from(1));
    }
    let _ = err.flush();
    Ok(ExitCode::SUCCESS)
}

/// Where one subpath's joints go as they are classified: its entry (JSON or table rows) to
/// `out`, and under `--require` each joint below the level that is not a corner to `err`.
struct Joints<'a, O: Write, E: Write> {
    out: &'a mut O,
    /// The state of `out`: after an error (a closed pipe) nothing more is written, while
    /// the joints are still checked.
    written: std::io::Result<()>,
    err: &'a mut E,
    name: &'a str,
    /// The entry's fields; its `joints` are streamed.
    entry: &'a Value,
    level: Option<Continuity>,
    corner_angle: f64,
    below: usize,
}

impl<O: Write, E: Write> Joints<'_, O, E> {
    fn write(&mut self, f: impl FnOnce(&mut O) -> std::io::Result<()>) {
        if self.written.is_ok() {
            self.written = f(self.out);
        }
    }

    /// Counts and reports the joint when it is below the required level.
    fn check(&mut self, j: &JointReport) {
        let Some(level) = self.level else {
            return;
        };
        if j.continuity < level && !is_corner(j, self.corner_angle) {
            self.below += 1;
            let _ = writeln!(
                self.err,
                "{}: path {} subpath {} joint {} at {}: {}, below {} (angle {:.4} deg, gap {:.3e})",
                self.name,
                self.entry["path"],
                self.entry["subpath"],
                j.index,
                position(j),
                j.continuity.name(),
                level.name(),
                j.angle_deg,
                j.gap,
            );
        }
    }

    /// The entry as the table's lines, the joint rows as they come.
    fn table_entry(&mut self, joints: impl Iterator<Item = JointReport>) {
        let text = table_entry(self.entry);
        self.write(|o| o.write_all(text.as_bytes()));
        for (k, j) in joints.enumerate() {
            self.check(&j);
            let corner = if is_corner(&j, self.corner_angle) {
                " corner"
            } else {
                ""
            };
            self.write(|o| {
                if k == 0 {
                    writeln!(
                        o,
                        "  {:>5}  {:<36} {:>10} {:>10} {:>10}  class",
                        "joint", "position", "gap", "angle", "speed"
                    )?;
                }
                writeln!(
                    o,
                    "  {:>5}  {:<36} {:>10.3e} {:>10.4} {:>10.4}  {}{corner}",
                    j.index.to_string(),
                    position(&j),
                    j.gap,
                    j.angle_deg,
                    j.speed_ratio,
                    j.continuity.name(),
                )
            });
        }
    }

    /// The entry in serde_json's pretty form at its depth in the report (the fields in
    /// sorted order, `joints` written one by one).
    fn json_entry(&mut self, joints: impl Iterator<Item = JointReport>, first: bool) {
        let entry = self.entry;
        let sep = if first { "\n" } else { ",\n" };
        self.write(|o| write!(o, "{sep}    {{"));
        let Some(fields) = entry.as_object() else {
            return;
        };
        let mut joints = Some(joints);
        for (n, (key, value)) in fields.iter().enumerate() {
            let sep = if n == 0 { "\n" } else { ",\n" };
            self.write(|o| write!(o, "{sep}      \"{key}\": "));
            match (key.as_str(), joints.take()) {
                ("joints", Some(joints)) => {
                    let mut any = false;
                    for j in joints {
                        self.check(&j);
                        let start = if any { ",\n" } else { "[\n" };
                        any = true;
                        let corner = is_corner(&j, self.corner_angle);
                        self.write(|o| {
                            o.write_all(start.as_bytes())?;
                            write_joint(o, &j, corner)
                        });
                    }
                    self.write(|o| o.write_all(if any { b"\n      ]" } else { b"[]" }));
                }
                (_, rest) => {
                    joints = rest;
                    let text = pretty_at(value, 3);
                    self.write(|o| o.write_all(text.as_bytes()));
                }
            }
        }
        self.write(|o| o.write_all(b"\n    }"));
    }
}

/// A joint's position as JSON (`[x,y,z]`, `null` for what is not finite).
fn position(j: &JointReport) -> String {
    serde_json::to_string(&v3(j.position)).unwrap_or_default()
}

/// One joint as serde_json's pretty form of [`joint`] at its depth (the keys sorted),
/// written directly: a value tree per joint was most of the time of `inspect` on big files.
fn write_joint(o: &mut impl Write, j: &JointReport, corner: bool) -> std::io::Result<()> {
    const IN: &str = "          ";
    let num = |x: f64| serde_json::to_string(&x).unwrap_or_default();
    writeln!(o, "        {{")?;
    writeln!(o, "{IN}\"angle_deg\": {},", num(j.angle_deg))?;
    writeln!(o, "{IN}\"c1\": {},", j.c1)?;
    writeln!(o, "{IN}\"c2\": {},", j.c2)?;
    writeln!(o, "{IN}\"continuity\": \"{}\",", j.continuity.name())?;
    writeln!(o, "{IN}\"corner\": {corner},")?;
    writeln!(o, "{IN}\"g2\": {},", j.g2)?;
    writeln!(o, "{IN}\"gap\": {},", num(j.gap))?;
    writeln!(o, "{IN}\"index\": {},", j.index)?;
    let p = j.position;
    writeln!(
        o,
        "{IN}\"position\": [\n{IN}  {},\n{IN}  {},\n{IN}  {}\n{IN}],",
        num(p.x),
        num(p.y),
        num(p.z)
    )?;
    writeln!(o, "{IN}\"speed_ratio\": {}", num(j.speed_ratio))?;
    write!(o, "        }}")
}

/// `value` as serde_json's pretty form, nested `depth` levels deep (two spaces a level), so
/// that the streamed document is byte for byte the one `to_string_pretty` would write.
fn pretty_at(value: &Value, depth: usize) -> String {
    let text = serde_json::to_string_pretty(value).unwrap_or_default();
    text.replace('\n', &format!("\n{}", "  ".repeat(depth)))
}

/// The fields of the report other than `paths`, in the order serde_json writes a map's keys
/// (sorted): `file`, `format`, `page` before `paths`, `unit` after.
fn write_start(out: &mut impl Write, head: &Value, json: bool) -> std::io::Result<()> {
    if !json {
        return out.write_all(table_header(head).as_bytes());
    }
    out.write_all(b"{\n")?;
    for key in ["file", "format", "page"] {
        writeln!(out, "  \"{key}\": {},", pretty_at(&head[key], 1))?;
    }
    out.write_all(b"  \"paths\": [")
}

fn write_end(out: &mut impl Write, head: &Value, json: bool) -> std::io::Result<()> {
    if !json {
        return Ok(());
    }
    // An empty array is `[]`; otherwise its closing bracket is on a line of its own.
    let close = if head["empty"].as_bool() == Some(true) {
        "]"
    } else {
        "\n  ]"
    };
    write!(
        out,
        "{close},\n  \"unit\": {}\n}}\n",
        pretty_at(&head["unit"], 1)
    )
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

/// The report's fields other than `paths` (and `empty`: whether there are no subpaths).
fn header(doc: &Document, format: Format, file: &str) -> Value {
    json!({
        "file": file,
        "format": format.extension(),
        "unit": match doc.frame.unit.symbol() {
            "" => "unitless",
            u => u,
        },
        "page": doc.frame.page.map(|p| json!([p.x, p.y])),
        "empty": doc.paths.iter().all(|p| p.subpaths.is_empty()),
    })
}

fn entry(
    pi: usize,
    p: &Path,
    si: usize,
    s: &Subpath,
    tol: &Tolerances,
    size: f64,
    corner_angle: f64,
) -> Value {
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
    json!({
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
        // Streamed by `Joints`, which writes them in this key's place.
        "joints": Value::Null,
        "bsplines": bsplines(s, tol, corner_angle),
    })
}

/// The table's first line: file, format, unit and page.
fn table_header(r: &Value) -> String {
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
    out
}

/// The table's lines for one subpath entry: its summary, B-spline knots and joints.
fn table_entry(e: &Value) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    {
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
    }
    out
}
