//! `batten inspect`: one entry per subpath (name, kind, closed, segments, degree, length,
//! bounds) with its joint table; `--json` prints the schema documented in README.md, and
//! `--require` turns it into a lint.

use super::{CliError, display, format_of, level_of, read_input};
use crate::InspectArgs;
use batten::continuity::{Continuity, JointReport, Tolerances, is_corner, joint_reports};
use batten::io::{Document, Format};
use batten::{CurveKind, DVec3, Path, Segment, Subpath};
use serde_json::{Value, json};
use std::fmt::Write as _;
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
    let mut written = if a.summary {
        Ok(())
    } else {
        write_start(&mut out, &head, a.json)
    };
    let size = doc.size();
    let tol = Tolerances::for_size(size);
    if a.summary {
        drop(out);
        return summary(&doc, &head, &name, level, a, &tol);
    }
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

/// How many joints the summary lists in each of its rankings, and how many of the joints
/// below `--require`'s level it names.
const SUMMARY_LIST: usize = 10;

/// The `n` joints with the largest key, largest first (the earlier of equal keys first).
struct Top {
    n: usize,
    items: Vec<(f64, usize, usize, JointReport)>,
}

impl Top {
    fn new(n: usize) -> Top {
        Top {
            n,
            items: Vec::with_capacity(n + 1),
        }
    }

    fn offer(&mut self, key: f64, path: usize, subpath: usize, j: &JointReport) {
        if key.is_nan() || (self.items.len() == self.n && key <= self.items[self.n - 1].0) {
            return;
        }
        let at = self.items.partition_point(|e| e.0 >= key);
        self.items.insert(at, (key, path, subpath, *j));
        self.items.truncate(self.n);
    }
}

/// `inspect --summary`: counts of the joints by class and of the corners, the joints that
/// bend most without being corners, the largest gaps, and under `--require` the number
/// below the level with the first few named; in O(1) memory beyond the document.
fn summary(
    doc: &Document,
    head: &Value,
    name: &str,
    level: Option<Continuity>,
    a: &InspectArgs,
    tol: &Tolerances,
) -> Result<ExitCode, CliError> {
    const CLASSES: [Continuity; 6] = [
        Continuity::None,
        Continuity::C0,
        Continuity::G1,
        Continuity::C1,
        Continuity::G2,
        Continuity::C2,
    ];
    let mut counts = [0usize; 6];
    let (mut subpaths, mut segments, mut corners) = (0usize, 0usize, 0usize);
    let mut angles = Top::new(SUMMARY_LIST);
    let mut gaps = Top::new(SUMMARY_LIST);
    let mut below = 0usize;
    let mut first_below = Vec::new();
    for (pi, p) in doc.paths.iter().enumerate() {
        for (si, s) in p.subpaths.iter().enumerate() {
            subpaths += 1;
            segments += s.segments.len();
            for j in joint_reports(s, tol) {
                let k = CLASSES.iter().position(|c| *c == j.continuity).unwrap_or(0);
                counts[k] += 1;
                if is_corner(&j, a.corner_angle) {
                    corners += 1;
                    continue;
                }
                angles.offer(j.angle_deg, pi, si, &j);
                if j.gap > 0.0 {
                    gaps.offer(j.gap, pi, si, &j);
                }
                if level.is_some_and(|l| j.continuity < l) {
                    below += 1;
                    if first_below.len() < SUMMARY_LIST {
                        first_below.push((pi, si, j));
                    }
                }
            }
        }
    }
    let listed = |items: &[(f64, usize, usize, JointReport)]| -> Vec<Value> {
        items
            .iter()
            .map(|(_, pi, si, j)| located(*pi, *si, j, a.corner_angle))
            .collect()
    };
    let joints: usize = counts.iter().sum();
    let text = if a.json {
        let mut v = json!({
            "file": head["file"],
            "format": head["format"],
            "unit": head["unit"],
            "page": head["page"],
            "paths": doc.paths.len(),
            "subpaths": subpaths,
            "segments": segments,
            "joints": joints,
            "corners": corners,
            "classes": CLASSES.iter().zip(counts).map(|(c, n)| (c.name().to_string(), json!(n))).collect::<serde_json::Map<_, _>>(),
            "largest_angles": listed(&angles.items),
            "largest_gaps": listed(&gaps.items),
        });
        if let Some(l) = level {
            v["below"] = json!({
                "level": l.name(),
                "count": below,
                "first": first_below.iter().map(|(pi, si, j)| located(*pi, *si, j, a.corner_angle)).collect::<Vec<_>>(),
            });
        }
        let mut t = serde_json::to_string_pretty(&v).unwrap_or_default();
        t.push('\n');
        t
    } else {
        let mut t = table_header(head);
        let _ = writeln!(
            t,
            "  {} paths, {subpaths} subpaths, {segments} segments, {joints} joints, {corners} corners (bending more than {} deg)",
            doc.paths.len(),
            a.corner_angle
        );
        let _ = writeln!(t, "  {:<6} {:>12}", "class", "joints");
        for (c, n) in CLASSES.iter().zip(counts) {
            let _ = writeln!(t, "  {:<6} {n:>12}", c.name());
        }
        for (title, top) in [
            ("largest angles at joints that are not corners", &angles),
            ("largest gaps at joints that are not corners", &gaps),
        ] {
            if !top.items.is_empty() {
                let _ = writeln!(t, "  {title}:");
            }
            for (_, pi, si, j) in &top.items {
                let _ = writeln!(t, "    {}", describe_joint(*pi, *si, j));
            }
        }
        t
    };
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            return Err(CliError::input("-", e.to_string()));
        }
        _ => {}
    }
    let mut err = std::io::stderr().lock();
    for w in &doc.warnings {
        let _ = writeln!(err, "{name}: warning: {w}");
    }
    let Some(level) = level else {
        return Ok(ExitCode::SUCCESS);
    };
    for (pi, si, j) in &first_below {
        let _ = writeln!(
            err,
            "{name}: {}, below {}",
            describe_joint(*pi, *si, j),
            level.name()
        );
    }
    if below > first_below.len() {
        let _ = writeln!(err, "{name}: ... and {} more", below - first_below.len());
    }
    if below > 0 {
        let _ = writeln!(err, "{name}: {below} joint(s) below {}", level.name());
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// A joint as `path P subpath S joint J at [x,y,z]: CLASS (angle A deg, gap G)`.
fn describe_joint(pi: usize, si: usize, j: &JointReport) -> String {
    let mut t = format!("path {pi} subpath {si} joint {} at ", j.index);
    position_into(&mut t, j.position);
    let _ = write!(t, ": {} (angle ", j.continuity.name());
    fixed(&mut t, j.angle_deg, 4);
    t.push_str(" deg, gap ");
    sci3(&mut t, j.gap);
    t.push(')');
    t
}

/// A joint's JSON record with the path and subpath it is in.
fn located(pi: usize, si: usize, j: &JointReport, corner_angle: f64) -> Value {
    let mut v = joint(j, corner_angle);
    v["path"] = json!(pi);
    v["subpath"] = json!(si);
    v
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
            let mut line = String::with_capacity(160);
            let _ = write!(
                line,
                "{}: path {} subpath {} joint {} at ",
                self.name, self.entry["path"], self.entry["subpath"], j.index,
            );
            position_into(&mut line, j.position);
            let _ = write!(
                line,
                ": {}, below {} (angle ",
                j.continuity.name(),
                level.name()
            );
            fixed(&mut line, j.angle_deg, 4);
            line.push_str(" deg, gap ");
            sci3(&mut line, j.gap);
            line.push_str(")\n");
            let _ = self.err.write_all(line.as_bytes());
        }
    }

    /// The entry as the table's lines, the joint rows as they come.
    fn table_entry(&mut self, joints: impl Iterator<Item = JointReport>) {
        let text = table_entry(self.entry);
        self.write(|o| o.write_all(text.as_bytes()));
        let mut row = String::with_capacity(128);
        let mut cell = String::with_capacity(64);
        for (k, j) in joints.enumerate() {
            self.check(&j);
            row.clear();
            if k == 0 {
                let _ = writeln!(
                    row,
                    "  {:>5}  {:<36} {:>10} {:>10} {:>10}  class",
                    "joint", "position", "gap", "angle", "speed"
                );
            }
            // "  {:>5}  {:<36} {:>10.3e} {:>10.4} {:>10.4}  {class}{corner}", without
            // the formatter's slow exact paths.
            cell.clear();
            let _ = write!(cell, "{}", j.index);
            row.push_str("  ");
            pad(&mut row, &cell, 5, true);
            row.push_str("  ");
            cell.clear();
            position_into(&mut cell, j.position);
            pad(&mut row, &cell, 36, false);
            for (x, exp) in [(j.gap, true), (j.angle_deg, false), (j.speed_ratio, false)] {
                cell.clear();
                if exp {
                    sci3(&mut cell, x);
                } else {
                    fixed(&mut cell, x, 4);
                }
                row.push(' ');
                pad(&mut row, &cell, 10, true);
            }
            row.push_str("  ");
            row.push_str(j.continuity.name());
            if is_corner(&j, self.corner_angle) {
                row.push_str(" corner");
            }
            row.push('\n');
            self.write(|o| o.write_all(row.as_bytes()));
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

/// A joint's position as JSON (`[x,y,z]`, `null` for what is not finite), as serde_json
/// writes it.
fn position_into(out: &mut String, p: DVec3) {
    out.push('[');
    for (k, x) in p.to_array().into_iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        out.push_str(&json_number(x));
    }
    out.push(']');
}

/// A number as serde_json writes it (`null` when it is not finite).
fn json_number(x: f64) -> String {
    serde_json::to_string(&x).unwrap_or_default()
}

/// `text` padded with spaces to `width`, on the left (`right`-aligned) or on the right.
fn pad(out: &mut String, text: &str, width: usize, right: bool) {
    let fill = width.saturating_sub(text.chars().count());
    if !right {
        out.push_str(text);
    }
    out.extend(std::iter::repeat_n(' ', fill));
    if right {
        out.push_str(text);
    }
}

/// `x` with `decimals` digits after the point, exactly as `{:.N}` writes it. Most values
/// take a fast path: where `|x| 10^N` is below 2^40 and its fraction is more than 2^-13 from
/// one half, rounding the computed product (error at most 2^-13) gives the integer that
/// rounding the exact value gives; the rest go to the formatter (whose exact path, Dragon4,
/// was most of the time of `--require` on big files).
fn fixed(out: &mut String, x: f64, decimals: u32) {
    let scale = 10f64.powi(decimals as i32);
    let y = x.abs() * scale;
    let near_tie = (y - y.floor() - 0.5).abs() <= 1.0 / 8192.0;
    if !(y < (1u64 << 40) as f64) || near_tie {
        let _ = write!(out, "{x:.*}", decimals as usize);
        return;
    }
    let r = y.round() as u64;
    let k = 10u64.pow(decimals);
    if x.is_sign_negative() {
        out.push('-');
    }
    let _ = write!(out, "{}", r / k);
    if decimals > 0 {
        let _ = write!(out, ".{:0width$}", r % k, width = decimals as usize);
    }
}

/// `x` as `{:.3e}` writes it, with a fast path for zero (the gap of every joint that
/// meets).
fn sci3(out: &mut String, x: f64) {
    if x == 0.0 && x.is_sign_positive() {
        out.push_str("0.000e0");
    } else {
        let _ = write!(out, "{x:.3e}");
    }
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
