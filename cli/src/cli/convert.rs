//! `batten convert`: read, clean up (snap, simplify, fit, enforce, flatten, fill), write.

use super::{CliError, display, format_of, level_of, progress, read_input, write_output};
use crate::{BasisArg, ConvertArgs, DxfVersionArg, FitTol};
use batten::clean::{EnforceStep, Pipeline};
use batten::continuity::EnforceOptions;
use batten::fit::FitOptions;
use batten::io::{self, Format, obj::CurveType};
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;

pub fn run(a: &ConvertArgs) -> Result<ExitCode, CliError> {
    for (name, v) in [
        (
            "--fit",
            a.fit.and_then(|f| match f {
                FitTol::Tol(t) => Some(t),
                FitTol::Auto => None,
            }),
        ),
        ("--simplify", a.simplify),
        ("--flatten", a.flatten),
        ("--snap", a.snap),
        ("--tolerance", Some(a.tolerance)),
    ] {
        if let Some(t) = v
            && !(t > 0.0 && t.is_finite())
        {
            return Err(CliError::usage(format!(
                "{name} needs a positive number, got {t}"
            )));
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
    let results: Vec<Result<Converted, CliError>> = jobs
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
    // input without a known extension), 1 when one failed for its content (with --strict,
    // also when enforcement left a joint below its level).
    let mut code = 0u8;
    for r in results {
        match r {
            Ok(c) => {
                if !a.quiet {
                    eprintln!("{}", c.report);
                }
                for u in &c.unenforced {
                    eprintln!("{u}");
                }
                if a.strict && !c.unenforced.is_empty() {
                    code = code.max(1);
                }
            }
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
) -> Result<Converted, CliError> {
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
    let report = pipeline(a)
        .run(&mut doc)
        .map_err(|e| CliError::input(&name, e.to_string()))?;
    notes.extend(report.notes());
    if to == Format::Svg && report.enforce.as_ref().is_some_and(|e| e.knots_set > 0) {
        notes.push(
            "enforce: SVG has no curve parameter: the knots that make joints next to lines \
             and arcs C1 are not written (OBJ keeps them)"
                .into(),
        );
    }
    let unenforced = report.enforce.map(|e| e.unenforceable).unwrap_or_default();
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
    opts.obj.fill = a.fill.then(|| a.tolerance.min(doc.size() * 1e-3));
    opts.dxf.version = match a.dxf_version {
        DxfVersionArg::R12 => io::dxf::Version::R12,
        DxfVersionArg::R2000 => io::dxf::Version::R2000,
    };
    opts.dxf.tolerance = a.tolerance;
    let (parts, warnings) =
        io::write_parts(&doc, to, &opts).map_err(|e| CliError::from_io(&display(out), &e))?;
    write_output(out, &parts, &a.inputs, a.force)?;
    for w in doc.warnings.iter().chain(&warnings) {
        notes.push(format!("warning: {w}"));
    }
    let mut report = format!("{name} -> {} ({} paths)", display(out), doc.paths.len());
    for n in notes {
        report.push_str(&format!("\n  {n}"));
    }
    let unenforced = unenforced
        .iter()
        .map(|u| {
            format!(
                "{name}: path {} subpath {} joint {} at [{}, {}, {}]: unenforceable: {}",
                u.path,
                u.subpath,
                u.joint,
                u.position.x,
                u.position.y,
                u.position.z,
                u.reason.describe()
            )
        })
        .collect();
    Ok(Converted { report, unenforced })
}

/// What converting one file printed: the report, and the joints enforcement could not
/// bring to its level (printed even with --quiet; an error with --strict).
struct Converted {
    report: String,
    unenforced: Vec<String>,
}

/// `--fit auto`: the tolerance in multiples of the largest noise measured.
const AUTO_NOISE_FACTOR: f64 = 2.0;

/// The clean-up steps of the arguments as the library's pipeline.
fn pipeline(a: &ConvertArgs) -> Pipeline {
    Pipeline::default()
        .with_snap(a.snap)
        .with_simplify(a.simplify)
        .with_fit(a.fit.map(|f| {
            let o = match f {
                FitTol::Tol(t) => FitOptions::default().with_tolerance(t),
                FitTol::Auto => FitOptions::default()
                    .with_tolerance(0.0)
                    .with_noise_factor(Some(AUTO_NOISE_FACTOR)),
            };
            o.with_corner_angle_deg(a.fit_corner_angle)
                .with_free_ends(a.fit_free_ends)
        }))
        .with_enforce(a.enforce.map(|level| {
            EnforceStep::new(level_of(level)).with_options(
                EnforceOptions::default()
                    .with_corner_angle_deg(a.corner_angle)
                    // A kinked polyline can only become smooth by bending its lines.
                    .with_bend_lines(true),
            )
        }))
        .with_flatten(a.flatten)
}
