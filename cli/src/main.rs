//! The `batten` command: convert curves between SVG, OBJ and glTF and clean them up on the
//! way, inspect their joints, plot them.

// NaN-aware comparisons read as written: `!(x > 0.0)` also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "batten",
    version,
    about = "Move curves between SVG, Wavefront OBJ, glTF 2.0 and DXF without losing them, and clean them up on the way.",
    after_help = "Examples:\n  batten convert logo.svg -o logo.obj\n  batten convert scan.obj -o clean.svg --fit 0.05 --enforce g1\n  batten inspect part.obj --require g1\n  batten plot part.obj -o joints.svg\n\nExit codes: 0 success, 1 bad input or failed processing, 2 usage error."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Convert files between formats, optionally cleaning up the curves.
    #[command(after_help = "Examples:
  batten convert logo.svg -o logo.obj                 SVG paths to OBJ curves
  batten convert wave.obj -o wave.obj --basis bspline  rewrite as a B-spline
  batten convert a.svg b.svg --out-dir out --to glb   many files, in parallel
  batten convert scan.obj -o smooth.svg --fit 0.05    noisy polyline to a G1 spline
  batten convert part.obj -o fixed.obj --enforce g1 --corner-angle 15
  batten convert lines.obj -o joined.obj --snap 0.01 --simplify 0.001
  batten convert shape.svg -o shape.glb --fill        closed paths as triangles too
  cat a.svg | batten convert - --from svg -o - --to obj

Operations run in this order: snap, simplify, fit, enforce, flatten, fill.")]
    Convert(ConvertArgs),
    /// Report each path's segments, length, bounds and joints.
    #[command(after_help = "Examples:
  batten inspect part.obj                     a table per path
  batten inspect part.obj --json              one JSON object (schema in README.md)
  batten inspect part.obj --require g1        exit 1 and name every joint below G1
  batten inspect scan.svg --require c1 --corner-angle 20")]
    Inspect(InspectArgs),
    /// Draw the curves, their control polygons and their joints, coloured by continuity.
    #[command(after_help = "Examples:
  batten plot part.obj -o part.svg
  batten plot scan.obj --compare smooth.obj -o before-after.png

Joints: red none, orange C0, yellow G1, green C1, blue G2 or C2; corners (bending more
than --corner-angle) are squares. With --compare the other file is drawn in red beneath.")]
    Plot(PlotArgs),
}

/// A file format.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum FormatArg {
    /// SVG.
    Svg,
    /// Wavefront OBJ.
    Obj,
    /// glTF 2.0 JSON, buffer embedded.
    Gltf,
    /// Binary glTF.
    Glb,
    /// AutoCAD DXF (R2000 written by default; see --dxf-version).
    Dxf,
}

/// The DXF version to write.
#[derive(Clone, Copy, Debug, Default, ValueEnum)]
pub enum DxfVersionArg {
    /// AutoCAD Release 12 (AC1009): splines and ellipses become polylines within
    /// --tolerance.
    R12,
    /// AutoCAD 2000 (AC1015): every curve kept exactly.
    #[default]
    R2000,
}

/// A unit of length for `--units`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum UnitArg {
    /// Millimetres.
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
    /// Inches.
    In,
    /// Feet.
    Ft,
    /// Points (1/72 in).
    Pt,
    /// Picas (1/6 in).
    Pc,
    /// CSS pixels (1/96 in).
    Px,
}

impl UnitArg {
    /// The library's unit.
    pub fn unit(self) -> batten::io::Unit {
        use batten::io::Unit;
        match self {
            UnitArg::Mm => Unit::Mm,
            UnitArg::Cm => Unit::Cm,
            UnitArg::M => Unit::M,
            UnitArg::In => Unit::In,
            UnitArg::Ft => Unit::Ft,
            UnitArg::Pt => Unit::Pt,
            UnitArg::Pc => Unit::Pc,
            UnitArg::Px => Unit::Px,
        }
    }
}

/// The OBJ curve type to write.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum BasisArg {
    /// Bezier (`cstype bezier`).
    Bezier,
    /// Hermite (`cstype bmatrix`, step 2).
    Hermite,
    /// Catmull-Rom (`cstype cardinal`).
    Cardinal,
    /// Monomial (`cstype taylor`).
    Taylor,
    /// B-spline (`cstype bspline`).
    Bspline,
}

/// A continuity level to enforce or require.
/// `--fit`'s value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FitTol {
    /// This tolerance.
    Tol(f64),
    /// Twice the largest noise measured off each polyline (`batten::fit::noise`).
    Auto,
}

/// Reads `--fit`'s value: a number or `auto`.
fn parse_fit(s: &str) -> Result<FitTol, String> {
    if s.eq_ignore_ascii_case("auto") {
        return Ok(FitTol::Auto);
    }
    s.parse::<f64>()
        .map(FitTol::Tol)
        .map_err(|e| format!("{e}: give a tolerance or `auto`"))
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum LevelArg {
    /// The ends meet.
    C0,
    /// Tangent directions agree.
    G1,
    /// First derivatives agree.
    C1,
}

#[derive(Args)]
pub struct ConvertArgs {
    /// Input files (`-` for standard input, with --from).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output file (`-` for standard output, with --to); its extension picks the format.
    #[arg(short, long, conflicts_with = "out_dir")]
    pub output: Option<PathBuf>,
    /// Write each input to DIR/<name>.<ext of --to>.
    #[arg(long, value_name = "DIR", requires = "to")]
    pub out_dir: Option<PathBuf>,
    /// Input format (default: from the extension).
    #[arg(long)]
    pub from: Option<FormatArg>,
    /// Output format (default: from the output's extension).
    #[arg(long)]
    pub to: Option<FormatArg>,
    /// The OBJ curve type to write (default: each path's own type, else Bezier).
    #[arg(long)]
    pub basis: Option<BasisArg>,
    /// Rescale the output to this unit (SVG writes width and height in it). Without it the
    /// document's own unit is kept (an SVG's is the unit of its width; glTF is always in
    /// metres). A unitless document is relabelled, not scaled.
    #[arg(long)]
    pub units: Option<UnitArg>,
    /// The DXF version to write.
    #[arg(long, value_enum, default_value_t = DxfVersionArg::R2000)]
    pub dxf_version: DxfVersionArg,
    /// Enforce this continuity at the joints.
    #[arg(long)]
    pub enforce: Option<LevelArg>,
    /// Joints bending more than this (degrees) are intentional corners and kept.
    #[arg(long, default_value_t = 10.0, value_name = "DEG")]
    pub corner_angle: f64,
    /// Fit polylines with smooth cubic Bezier splines within TOL, or with `auto` within
    /// twice the largest noise measured off each polyline's points (for scans; a clean
    /// polyline is fitted to the sagitta of its sampling).
    #[arg(long, value_name = "TOL|auto", value_parser = parse_fit)]
    pub fit: Option<FitTol>,
    /// For --fit: a polyline turning by more than this (degrees) has a corner there.
    #[arg(long, default_value_t = 45.0, value_name = "DEG")]
    pub fit_corner_angle: f64,
    /// For --fit: fit the end points and corners too, instead of keeping them at input
    /// points (for noisy scans; a drawing's paths may then no longer meet exactly).
    #[arg(long)]
    pub fit_free_ends: bool,
    /// Simplify polylines (Ramer-Douglas-Peucker) within TOL.
    #[arg(long, value_name = "TOL")]
    pub simplify: Option<f64>,
    /// Turn curves into polylines within TOL.
    #[arg(long, value_name = "TOL")]
    pub flatten: Option<f64>,
    /// Merge end points closer than TOL and chain open paths together.
    #[arg(long, value_name = "TOL")]
    pub snap: Option<f64>,
    /// Also write closed planar paths as triangle meshes (glTF and OBJ).
    #[arg(long)]
    pub fill: bool,
    /// How far approximations may deviate (absolute, in the document's unit, or in SVG user
    /// units for SVG to SVG): glTF curve pieces and previews, curves SVG cannot hold
    /// (degree > 3, non-conic rational), and R12 DXF polylines for splines and ellipses.
    #[arg(long, default_value_t = 1e-3, value_name = "TOL")]
    pub tolerance: f64,
    /// Decimal places in SVG output (default: the shortest exact form); each coordinate moves
    /// by at most half a unit of the last place.
    #[arg(long, value_name = "N")]
    pub precision: Option<usize>,
    /// Stop at the first problem in the input (any format) instead of passing over what
    /// breaks a rule with a warning.
    #[arg(long)]
    pub strict: bool,
    /// Allow writing over an input file.
    #[arg(long)]
    pub force: bool,
    /// No progress bar and no per-file report.
    #[arg(short, long)]
    pub quiet: bool,
}

#[derive(Args)]
pub struct InspectArgs {
    /// The file (`-` for standard input, with --from).
    pub input: PathBuf,
    /// Input format (default: from the extension).
    #[arg(long)]
    pub from: Option<FormatArg>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Exit 1 and name every joint below this level that is not a corner (with
    /// --summary: count them and name the first ten).
    #[arg(long)]
    pub require: Option<LevelArg>,
    /// For big files: instead of every subpath and joint, the counts of joints by class
    /// and of corners, the ten largest angles and gaps at joints that are not corners.
    #[arg(long)]
    pub summary: bool,
    /// Joints bending more than this (degrees) are intentional corners.
    #[arg(long, default_value_t = 10.0, value_name = "DEG")]
    pub corner_angle: f64,
}

#[derive(Args)]
pub struct PlotArgs {
    /// The file to draw.
    pub input: PathBuf,
    /// A second file drawn beneath, in red (before/after).
    #[arg(long, value_name = "OTHER")]
    pub compare: Option<PathBuf>,
    /// The picture: .svg, or .png (rendered with resvg).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Input format (default: from the extension).
    #[arg(long)]
    pub from: Option<FormatArg>,
    /// Joints bending more than this (degrees) are drawn as corners.
    #[arg(long, default_value_t = 10.0, value_name = "DEG")]
    pub corner_angle: f64,
    /// Allow writing over an input file.
    #[arg(long)]
    pub force: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    cli::install_interrupt_handler();
    let result = match cli.command {
        Command::Convert(a) => cli::convert::run(&a),
        Command::Inspect(a) => cli::inspect::run(&a),
        Command::Plot(a) => cli::plot::run(&a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("{e}");
            e.exit_code()
        }
    }
}
