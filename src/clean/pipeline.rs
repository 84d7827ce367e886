//! The clean-up steps of `batten convert` as one call on a [`Document`]: snap, simplify,
//! fit, enforce and flatten, in that order, with a report of what each did.

use super::{SnapReport, simplify_subpath, snap};
use crate::continuity::{Change, Continuity, EnforceOptions, Reason, Tolerances, enforce};
use crate::fit::{FitOptions, fit};
use crate::io::Document;
use crate::path::{CurveKind, CurveSource, Segment, Subpath};
use crate::vector::DVec3;
use core::fmt;

/// Which clean-up steps to run; `None` (the default) skips a step. The steps always run in
/// the order of the fields. Every length is in the document's coordinates as they are
/// when [`Pipeline::run`] is called (the command maps to the output's frame first).
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct Pipeline {
    /// Merge end points closer than this and chain open subpaths ([`snap`]).
    pub snap: Option<f64>,
    /// Simplify polylines within this distance ([`simplify_subpath`]).
    pub simplify: Option<f64>,
    /// Fit polylines with smooth cubic Bezier splines ([`fit`]).
    pub fit: Option<FitOptions>,
    /// Bring every joint to a level ([`enforce`]).
    pub enforce: Option<EnforceStep>,
    /// Turn curves into polylines deviating at most this much
    /// ([`Subpath::flatten_bounded`]).
    pub flatten: Option<f64>,
}

crate::options::setters!(Pipeline {
    with_snap => snap: Option<f64>,
    with_simplify => simplify: Option<f64>,
    with_fit => fit: Option<FitOptions>,
    with_enforce => enforce: Option<EnforceStep>,
    with_flatten => flatten: Option<f64>,
});

/// The settings of the enforcement step.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct EnforceStep {
    /// The level: C0, G1 or C1.
    pub level: Continuity,
    /// Corners and lines as in [`EnforceOptions`]; its `tolerances` are replaced by
    /// [`Tolerances::for_size`] of the document's size (the diagonal of its bounds), the
    /// tolerances `batten inspect` classifies with.
    pub options: EnforceOptions,
}

impl EnforceStep {
    /// Enforcement of `level` with the default options.
    pub fn new(level: Continuity) -> Self {
        EnforceStep {
            level,
            options: EnforceOptions::default(),
        }
    }
}

crate::options::setters!(EnforceStep {
    with_level => level: Continuity,
    with_options => options: EnforceOptions,
});

/// A joint the enforcement step left below its level.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct JointRef {
    /// The path's index in the document.
    pub path: usize,
    /// The subpath's index in the path.
    pub subpath: usize,
    /// The joint's index in the subpath (after enforcement).
    pub joint: usize,
    /// Where the joint is.
    pub position: DVec3,
    /// Why it stays below the level.
    pub reason: Reason,
}

/// What the enforcement step did, over the whole document.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct EnforceSummary {
    /// The level enforced.
    pub level: Option<Continuity>,
    /// Joints changed.
    pub changed: usize,
    /// Joints kept as corners.
    pub corners: usize,
    /// Arcs replaced by tangent arcs.
    pub arcs_refitted: usize,
    /// Segments whose form changed exactly (quadratics raised, lines bent, arcs made
    /// rational: counted per resulting segment).
    pub converted: usize,
    /// Subpaths that were given knots so that C1 holds without moving anything.
    pub knots_set: usize,
    /// Joints below the level that are not corners, with the reason.
    pub unenforceable: Vec<JointRef>,
    /// The largest movement of any point of each path (see
    /// [`crate::continuity::EnforceReport::max_displacement`]), one entry per path.
    pub max_movement: Vec<f64>,
}

/// What [`Pipeline::run`] did; `None` for a step that did not run.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PipelineReport {
    /// The snapping step.
    pub snap: Option<SnapReport>,
    /// The simplification: segments before and after.
    pub simplify: Option<[usize; 2]>,
    /// The fit: polylines fitted, and the cubic segments they became.
    pub fit: Option<[usize; 2]>,
    /// The smallest and largest tolerance the fits met, when they were set from the noise
    /// ([`FitOptions::noise_factor`]).
    pub fit_tolerance: Option<[f64; 2]>,
    /// The enforcement.
    pub enforce: Option<EnforceSummary>,
    /// The flattening: subpaths flattened.
    pub flatten: Option<usize>,
}

/// Why [`Pipeline::run`] stopped: a step refused a path (its options, or a curve it could
/// not process), with the place.
#[derive(Clone, Debug, PartialEq)]
pub struct PipelineError {
    /// The step: "enforce" or "flatten".
    pub step: &'static str,
    /// The path's index.
    pub path: usize,
    /// The subpath's index.
    pub subpath: usize,
    /// The kernel's error.
    pub error: crate::Error,
}

impl fmt::Display for PipelineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: path {} subpath {}: {}",
            self.step, self.path, self.subpath, self.error
        )
    }
}

impl std::error::Error for PipelineError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}

const BEZIER3: CurveSource = CurveSource {
    kind: CurveKind::Bezier,
    degree: 3,
    rational: false,
};

impl Pipeline {
    /// Runs the steps on `doc` in order. Paths whose curves changed kind have their
    /// `source` updated (fitted and enforced curves become cubic Bezier, flattened ones
    /// polylines), so that writers that follow the source write what is there.
    pub fn run(&self, doc: &mut Document) -> Result<PipelineReport, PipelineError> {
        let mut report = PipelineReport::default();
        if let Some(tol) = self.snap {
            report.snap = Some(snap(&mut doc.paths, tol));
        }
        if let Some(tol) = self.simplify {
            let before = doc.segment_count();
            for p in &mut doc.paths {
                for s in &mut p.subpaths {
                    *s = simplify_subpath(s, tol);
                }
            }
            report.simplify = Some([before, doc.segment_count()]);
        }
        if let Some(opts) = &self.fit {
            let (mut fitted, mut segs) = (0, 0);
            let mut tols = [f64::INFINITY, 0.0f64];
            for p in &mut doc.paths {
                let mut changed = false;
                for s in &mut p.subpaths {
                    if let Some(pts) = s.polyline_points()
                        && let Ok(f) = fit(&pts, s.closed, opts)
                    {
                        let sub = f.subpath();
                        segs += sub.segments.len();
                        tols = [tols[0].min(f.tolerance), tols[1].max(f.tolerance)];
                        *s = sub;
                        fitted += 1;
                        changed = true;
                    }
                }
                if changed {
                    p.source = Some(BEZIER3);
                }
            }
            report.fit = Some([fitted, segs]);
            if opts.noise_factor.is_some() && fitted > 0 {
                report.fit_tolerance = Some(tols);
            }
        }
        if let Some(step) = &self.enforce {
            report.enforce = Some(enforce_document(doc, step)?);
        }
        if let Some(tol) = self.flatten {
            let mut count = 0;
            for (pi, p) in doc.paths.iter_mut().enumerate() {
                for (si, s) in p.subpaths.iter_mut().enumerate() {
                    if s.polyline_points().is_none() && !s.segments.is_empty() {
                        let pts = s.flatten_bounded(tol).map_err(|error| PipelineError {
                            step: "flatten",
                            path: pi,
                            subpath: si,
                            error,
                        })?;
                        let segs = pts
                            .windows(2)
                            .map(|w| Segment::Line([w[0], w[1]]))
                            .collect();
                        *s = Subpath::new(segs, s.closed);
                        count += 1;
                    }
                }
                p.source = Some(CurveSource {
                    kind: CurveKind::Polyline,
                    degree: 1,
                    rational: false,
                });
            }
            report.flatten = Some(count);
        }
        Ok(report)
    }
}

fn enforce_document(
    doc: &mut Document,
    step: &EnforceStep,
) -> Result<EnforceSummary, PipelineError> {
    let opts = EnforceOptions {
        tolerances: Tolerances::for_size(doc.size()),
        ..step.options
    };
    let mut sum = EnforceSummary {
        level: Some(step.level),
        ..EnforceSummary::default()
    };
    for (pi, p) in doc.paths.iter_mut().enumerate() {
        let mut touched = false;
        let mut moved = 0.0f64;
        for (si, s) in p.subpaths.iter_mut().enumerate() {
            let r = enforce(s, step.level, &opts).map_err(|error| PipelineError {
                step: "enforce",
                path: pi,
                subpath: si,
                error,
            })?;
            sum.changed += r.changed.len();
            sum.corners += r.corners.len();
            for c in &r.converted {
                match c.change {
                    Change::ArcRefitted => sum.arcs_refitted += 1,
                    _ => sum.converted += 1,
                }
            }
            let joints: Vec<(usize, usize)> = s.joints().collect();
            for u in &r.unenforceable {
                let (i, j) = joints[u.joint];
                sum.unenforceable.push(JointRef {
                    path: pi,
                    subpath: si,
                    joint: u.joint,
                    position: (s.segments[i].end() + s.segments[j].start()) * 0.5,
                    reason: u.reason,
                });
            }
            moved = moved.max(r.max_displacement);
            sum.knots_set += usize::from(r.knots_set);
            touched |= !r.changed.is_empty();
        }
        sum.max_movement.push(moved);
        if touched
            && p.source
                .as_ref()
                .is_some_and(|s| s.kind != CurveKind::Polyline)
        {
            p.source = Some(BEZIER3);
        }
    }
    Ok(sum)
}

impl PipelineReport {
    /// One line per step that ran, as `batten convert` prints them.
    pub fn notes(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(r) = &self.snap {
            out.push(format!(
                "snap: {} ends moved (at most {:.3e}), {} joints made, {} subpaths closed",
                r.moved, r.max_move, r.joined, r.closed
            ));
        }
        if let Some([before, after]) = self.simplify {
            out.push(format!("simplify: {before} -> {after} segments"));
        }
        if let Some([fitted, segs]) = self.fit {
            let mut line = format!("fit: {fitted} polylines -> {segs} cubic segments");
            if let Some([lo, hi]) = self.fit_tolerance {
                if lo == hi {
                    line += &format!(" (tolerance {lo:.3e} from the noise)");
                } else {
                    line += &format!(" (tolerances {lo:.3e} to {hi:.3e} from the noise)");
                }
            }
            out.push(line);
        }
        if let Some(e) = &self.enforce {
            let (worst, at) =
                e.max_movement
                    .iter()
                    .enumerate()
                    .fold(
                        (0.0f64, 0),
                        |(m, k), (i, x)| if *x > m { (*x, i) } else { (m, k) },
                    );
            let mut line = format!(
                "enforce: {} joints changed, {} corners kept, {} unenforceable",
                e.changed,
                e.corners,
                e.unenforceable.len()
            );
            if e.arcs_refitted + e.converted > 0 {
                line.push_str(&format!(
                    "; {} arcs refitted as arcs, {} segments converted exactly",
                    e.arcs_refitted, e.converted
                ));
            }
            if e.knots_set > 0 {
                line.push_str(&format!("; knots set on {} subpaths for C1", e.knots_set));
            }
            if worst > 0.0 {
                line.push_str(&format!("; largest movement {worst:.3e} (path {at})"));
            }
            out.push(line);
        }
        if let Some(n) = self.flatten {
            out.push(format!("flatten: {n} subpaths -> polylines"));
        }
        out
    }
}
