//! `batten convert`: read, clean up (snap, simplify, fit, enforce, flatten, fill), write.

use super::{
    CliError, display, drawing_size, format_of, level_of, progress, read_input, write_output,
};
use crate::{BasisArg, ConvertArgs, DxfVersionArg};
use batten::clean::{simplify_subpath, snap};
use batten::continuity::{EnforceOptions, Tolerances, enforce};
use batten::fit::{FitOptions, fit};
use batten::io::{self, Document, Format, obj::CurveType};
use batten::{CurveKind, CurveSource, Segment, Subpath};
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;

pub fn run(a: &ConvertArgs) -> Result<ExitCode, CliError> {
    for (name, v) in [
        ("--fit", a.fit),
        ("--simplify", a.simplify),
        ("--flatten", a.flatten),
        ("--snap", a.snap),
        ("--tolerance", Some(a.tolerance)),
    ] {
        if let Some(t) = v {
            if !(t > 0.0 && t.is_finite()) {
                return Err(CliError::usage(format!(
                    "{name} needs a positive number, got {t}"
                )));
            }
        }
    }
    if !(a.corner_angle >= 0.0 && a.fit_corner_angle >= 0.0) {
        return Err(CliError::usage("corner angles must be non-negative"));
    }
    // Pair every input with its output and the output's format.
    let jobs: Vec<(PathBuf, PathBuf, Format)> = if let Some(dir) = &a.out_dir {
        let to = format_of(a.to).ok_or_else(|| CliError::usage("--out-dir needs --to"))?;
        if !dir.is_dir() {
            return Err(CliError::usage(format!(
                "{}: not a directory",
                display(dir)
            )));
        }
        let mut seen = std::collections::HashSet::new();
        let mut jobs = Vec::new();
        for i in &a.inputs {
            if i.as_os_str() == "-" {
                return Err(CliError::usage("standard input needs -o, not --out-dir"));
            }
            let stem = i
                .file_stem()
                .ok_or_else(|| CliError::usage(format!("{}: no file name", display(i))))?;
            let out = dir.join(format!("{}.{}", stem.to_string_lossy(), to.extension()));
            if !seen.insert(out.clone()) {
                return Err(CliError::usage(format!(
                    "two inputs would both be written to {}",
                    display(&out)
                )));
            }
            jobs.push((i.clone(), out, to));
        }
        jobs
    } else {
        let out = a
            .output
            .clone()
            .ok_or_else(|| CliError::usage("give -o OUT, or --out-dir DIR with --to"))?;
        if a.inputs.len() != 1 {
            return Err(CliError::usage(
                "several inputs need --out-dir DIR --to FORMAT",
            ));
        }
        let to = format_of(a.to)
            .or_else(|| {
                (out.as_os_str() != "-")
                    .then(|| Format::from_path(&out))
                    .flatten()
            })
            .ok_or_else(|| {
                CliError::usage(format!(
                    "{}: unknown output format; use .svg, .obj, .gltf or .glb, or --to",
                    display(&out)
                ))
            })?;
        vec![(a.inputs[0].clone(), out, to)]
    };
    if a.fill && jobs.iter().any(|j| j.2 == Format::Svg) {
        return Err(CliError::usage(
            "--fill writes meshes: it needs glTF, GLB or OBJ output",
        ));
    }
    let bar = progress(jobs.len(), a.quiet);
    let results: Vec<Result<String, CliError>> = jobs
        .par_iter()
        .map(|(input, out, to)| {
            let r = convert_one(a, input, out, *to);
            if let Some(b) = &bar {
                b.inc(1);
            }
            r
        })
        .collect();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    // Exit 2 when a file failed for a usage reason (standard input without --from, an
    // input without a known extension), 1 when one failed for its content.
    let mut code = 0u8;
    for r in results {
        match r {
            Ok(report) if !a.quiet => eprintln!("{report}"),
            Ok(_) => {}
            Err(e) => {
                code = code.max(if e.usage { 2 } else { 1 });
                eprintln!("{e}");
            }
        }
    }
    Ok(ExitCode::from(code))
}

fn convert_one(
    a: &ConvertArgs,
    input: &std::path::Path,
    out: &std::path::Path,
    to: Format,
) -> Result<String, CliError> {
    let name = display(input);
    let (mut doc, _) = read_input(input, format_of(a.from), a.strict)?;
    let mut notes: Vec<String> = Vec::new();
    // Clean-up works in the output's coordinates: an SVG written back as SVG keeps its user
    // space (and comes back bit for bit); everything else is mapped to the model frame (y
    // up, the document's unit, or --units) first.
    if let Some(u) = a.units {
        let from = doc.frame.unit;
        doc.to_unit(u.unit());
        if from == io::Unit::Unitless {
            notes.push(format!(
                "units: the input has no unit; its numbers are read as {}",
                u.unit().symbol()
            ));
        }
    } else if to != Format::Svg {
        doc.to_model();
    }
    clean_up(a, &mut doc, &mut notes).map_err(|m| CliError::input(&name, m))?;
    let mut opts = io::WriteOptions::default();
    opts.svg.precision = a.precision;
    opts.svg.approximate = Some(a.tolerance);
    opts.obj.curve_type = match a.basis {
        None => CurveType::Source,
        Some(BasisArg::Bezier) => CurveType::Bezier,
        Some(BasisArg::Hermite) => CurveType::Hermite,
        Some(BasisArg::Cardinal) => CurveType::Cardinal,
        Some(BasisArg::Taylor) => CurveType::Taylor,
        Some(BasisArg::Bspline) => CurveType::BSpline,
    };
    // --tolerance is in the document's unit; glTF's writer works in metres.
    opts.gltf.tolerance = a.tolerance * doc.frame.unit.factor_to(io::Unit::M);
    opts.gltf.fill = a.fill;
    opts.dxf.version = match a.dxf_version {
        DxfVersionArg::R12 => io::dxf::Version::R12,
        DxfVersionArg::R2000 => io::dxf::Version::R2000,
    };
    opts.dxf.tolerance = a.tolerance;
    let (mut bytes, warnings) =
        io::write_bytes(&doc, to, &opts).map_err(|e| CliError::from_io(&display(out), &e))?;
    if a.fill && to == Format::Obj {
        let size = drawing_size(&doc);
        for p in &doc.paths {
            if let Ok(m) = batten::fill::fill_path(p, a.tolerance.min(size * 1e-3)) {
                if !m.triangles.is_empty() {
                    let name = p.name.as_ref().map(|n| format!("{n}_fill"));
                    bytes.extend(io::obj::mesh_to_string(&m, name.as_deref()).into_bytes());
                }
            }
        }
    }
    write_output(out, &bytes, &a.inputs, a.force)?;
    for w in doc.warnings.iter().chain(&warnings) {
        notes.push(format!("warning: {w}"));
    }
    let mut report = format!("{name} -> {} ({} paths)", display(out), doc.paths.len());
    for n in notes {
        report.push_str(&format!("\n  {n}"));
    }
    Ok(report)
}

const BEZIER3: CurveSource = CurveSource {
    kind: CurveKind::Bezier,
    degree: 3,
    rational: false,
};

/// The clean-up steps in their fixed order; notes say what each did.
fn clean_up(a: &ConvertArgs, doc: &mut Document, notes: &mut Vec<String>) -> Result<(), String> {
    if let Some(tol) = a.snap {
        let r = snap(&mut doc.paths, tol);
        notes.push(format!(
            "snap: {} ends moved (at most {:.3e}), {} joints made, {} subpaths closed",
            r.moved, r.max_move, r.joined, r.closed
        ));
    }
    if let Some(tol) = a.simplify {
        let before: usize = doc.paths.iter().map(|p| p.segments().count()).sum();
        for p in &mut doc.paths {
            for s in &mut p.subpaths {
                *s = simplify_subpath(s, tol);
            }
        }
        let after: usize = doc.paths.iter().map(|p| p.segments().count()).sum();
        notes.push(format!("simplify: {before} -> {after} segments"));
    }
    if let Some(tol) = a.fit {
        let opts = FitOptions {
            tolerance: tol,
            corner_angle: a.fit_corner_angle.to_radians(),
        };
        let (mut fitted, mut segs) = (0, 0);
        for p in &mut doc.paths {
            let mut changed = false;
            for s in &mut p.subpaths {
                if let Some(pts) = s.polyline_points() {
                    if let Ok(f) = fit(&pts, s.closed, &opts) {
                        segs += f.subpath.segments.len();
                        *s = f.subpath;
                        fitted += 1;
                        changed = true;
                    }
                }
            }
            if changed {
                p.source = Some(BEZIER3);
            }
        }
        notes.push(format!("fit: {fitted} polylines -> {segs} cubic segments"));
    }
    if let Some(level) = a.enforce {
        let opts = EnforceOptions {
            corner_angle_deg: a.corner_angle,
            tolerances: Tolerances::for_size(drawing_size(doc)),
            // A kinked polyline can only become smooth by bending its lines.
            bend_lines: true,
        };
        let (mut changed, mut corners) = (0, 0);
        for p in &mut doc.paths {
            let mut touched = false;
            for s in &mut p.subpaths {
                let r = enforce(s, level_of(level), &opts).map_err(|e| e.to_string())?;
                changed += r.changed.len();
                corners += r.corners.len();
                touched |= !r.changed.is_empty();
            }
            if touched
                && p.source
                    .as_ref()
                    .is_some_and(|s| s.kind != CurveKind::Polyline)
            {
                p.source = Some(BEZIER3);
            }
        }
        notes.push(format!(
            "enforce: {changed} joints changed, {corners} corners kept"
        ));
    }
    if let Some(tol) = a.flatten {
        for (pi, p) in doc.paths.iter_mut().enumerate() {
            for (si, s) in p.subpaths.iter_mut().enumerate() {
                if s.polyline_points().is_none() && !s.segments.is_empty() {
                    let pts = s
                        .flatten_bounded(tol)
                        .map_err(|e| format!("--flatten: path {pi} subpath {si}: {e}"))?;
                    let segs = pts
                        .windows(2)
                        .map(|w| Segment::Line([w[0], w[1]]))
                        .collect();
                    *s = Subpath::new(segs, s.closed);
                }
            }
            p.source = Some(CurveSource {
                kind: CurveKind::Polyline,
                degree: 1,
                rational: false,
            });
        }
    }
    Ok(())
}
