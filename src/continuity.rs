//! Layer 4: continuity at the joints between segments: classification (C0, G1, C1, G2, C2)
//! from evaluated end points and derivatives with respect to the global parameter, and
//! enforcement of C0, G1 and C1 that keeps intentional corners.
//!
//! The classes follow OpenCASCADE's `GeomAbs_Shape` order. Each class here includes the
//! ones below it: a joint is reported `G2` only when it is also C1, and `C1` only when it is
//! also G1. The individual tests are in [`JointReport`] too, for a G2 joint that is not C1,
//! or a C1 joint whose derivatives vanish and whose directions differ (a cusp).

use crate::bezier::Bezier;
use crate::error::{Error, Result};
use crate::path::{Segment, Subpath};
use crate::vector::DVec3;

/// Continuity at a joint, ordered by strength.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Continuity {
    /// The ends do not meet.
    None,
    /// Positional: the ends meet.
    C0,
    /// Tangent directions agree.
    G1,
    /// First derivatives agree (with respect to the global parameter).
    C1,
    /// C1 and the curvature vectors agree.
    G2,
    /// Second derivatives agree too.
    C2,
}

impl Continuity {
    /// The name used in reports and on the command line: `none`, `C0`, `G1`, `C1`, `G2`, `C2`.
    pub fn name(&self) -> &'static str {
        match self {
            Continuity::None => "none",
            Continuity::C0 => "C0",
            Continuity::G1 => "G1",
            Continuity::C1 => "C1",
            Continuity::G2 => "G2",
            Continuity::C2 => "C2",
        }
    }
}

/// The tolerances that classify a joint, as in CAD kernels: a linear one for distances and
/// an angular one (radians) for directions. The angular tolerance also serves as the
/// relative tolerance for comparing derivative magnitudes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Largest gap between ends that still counts as meeting, in units of length.
    pub linear: f64,
    /// Largest angle between tangents (radians) that still counts as smooth; also the
    /// relative tolerance on derivative and curvature magnitudes.
    pub angular: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            linear: 1e-9,
            angular: 1e-9,
        }
    }
}

impl Tolerances {
    /// The defaults for a drawing of the given size (e.g. the diagonal of its bounds):
    /// linear `1e-9 * size` (at least `1e-12`), angular `1e-9` rad.
    pub fn for_size(size: f64) -> Tolerances {
        Tolerances {
            linear: (1e-9 * size).max(1e-12),
            angular: 1e-9,
        }
    }
}

/// What [`analyze`] finds at one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointReport {
    /// The joint's index in [`Subpath::joints`] order (the closing joint of a closed
    /// subpath last).
    pub index: usize,
    /// The incoming segment.
    pub incoming: usize,
    /// The outgoing segment.
    pub outgoing: usize,
    /// The midpoint of the two ends.
    pub position: DVec3,
    /// The distance between the two ends.
    pub gap: f64,
    /// The angle between the tangent directions, in degrees (0 when smooth); NaN when a
    /// side has no direction (a segment that is a single point).
    pub angle_deg: f64,
    /// `|D_out| / |D_in|`, the ratio of the speeds with respect to the global parameter
    /// (1 when C1); NaN when the incoming speed is zero.
    pub speed_ratio: f64,
    /// `|K_in - K_out|`, the difference of the curvature vectors; NaN where a derivative
    /// vanishes.
    pub curvature_difference: f64,
    /// The class.
    pub continuity: Continuity,
    /// The ends meet and the first derivatives agree. Where both derivatives vanish this
    /// holds while the tangent directions may still differ (a cusp): such a joint is C1
    /// as a parametric curve but classed C0, since it is not G1.
    pub c1: bool,
    /// Tangents and curvature vectors agree, whatever the derivative magnitudes.
    pub g2: bool,
    /// Second derivatives agree.
    pub c2: bool,
}

/// The angle between two unit vectors, accurate for small angles.
fn angle_between(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

fn curvature_vector(d: DVec3, a: DVec3) -> DVec3 {
    let s2 = d.length_squared();
    if s2 == 0.0 {
        return DVec3::NAN;
    }
    let t = d / s2.sqrt();
    (a - t * a.dot(t)) / s2
}

/// Classifies the joint where segment `a` (knot interval `ha`) ends and `b` (interval `hb`)
/// begins.
pub fn classify(a: &Segment, ha: f64, b: &Segment, hb: f64, tol: &Tolerances) -> JointReport {
    let (pa, pb) = (a.end(), b.start());
    let gap = pa.distance(pb);
    let (da_local, db_local) = (a.eval_derivative(1.0), b.eval_derivative(0.0));
    let (da, db) = (da_local / ha, db_local / hb);
    let (aa, ab) = (
        a.eval_second_derivative(1.0) / (ha * ha),
        b.eval_second_derivative(0.0) / (hb * hb),
    );
    let angle = match (
        a.tangent_direction(true, 0.0),
        b.tangent_direction(false, 0.0),
    ) {
        (Some(u), Some(v)) => angle_between(u, v),
        _ => f64::NAN,
    };
    let c0 = gap <= tol.linear;
    let g1 = c0 && angle <= tol.angular;
    let (sa, sb) = (da.length(), db.length());
    let c1 = c0 && (da - db).length() <= tol.angular * sa.max(sb);
    let (ka, kb) = (curvature_vector(da, aa), curvature_vector(db, ab));
    let kdiff = (ka - kb).length();
    // Absolute floor: a curvature difference whose sagitta over the local segment length is
    // within the linear tolerance.
    let local = da_local.length().min(db_local.length());
    let k_floor = if local > 0.0 {
        8.0 * tol.linear / (local * local)
    } else {
        0.0
    };
    let g2 = g1 && kdiff <= tol.angular * ka.length().max(kb.length()) + k_floor;
    let h = ha.min(hb);
    let a_floor = 2.0 * tol.linear / (h * h);
    let c2 = c1 && (aa - ab).length() <= tol.angular * aa.length().max(ab.length()) + a_floor;
    let continuity = if g1 && c1 && g2 && c2 {
        Continuity::C2
    } else if g1 && c1 && g2 {
        Continuity::G2
    } else if g1 && c1 {
        Continuity::C1
    } else if g1 {
        Continuity::G1
    } else if c0 {
        Continuity::C0
    } else {
        Continuity::None
    };
    JointReport {
        index: 0,
        incoming: 0,
        outgoing: 0,
        position: (pa + pb) * 0.5,
        gap,
        angle_deg: angle.to_degrees(),
        speed_ratio: sb / sa,
        curvature_difference: kdiff,
        continuity,
        c1,
        g2,
        c2,
    }
}

/// Classifies every joint of a subpath, the closing joint of a closed one included, with
/// derivatives taken with respect to the global parameter (the knots).
pub fn analyze(sub: &Subpath, tol: &Tolerances) -> Vec<JointReport> {
    sub.joints()
        .enumerate()
        .map(|(index, (i, j))| {
            let r = classify(
                &sub.segments[i],
                sub.knot_interval(i),
                &sub.segments[j],
                sub.knot_interval(j),
                tol,
            );
            JointReport {
                index,
                incoming: i,
                outgoing: j,
                ..r
            }
        })
        .collect()
}

/// Classifies the joints inside a B-spline: one report per interior breakpoint, between the
/// Bezier pieces that meet there, with derivatives taken with respect to the spline's own
/// parameter (the pieces' knot intervals), exactly as [`analyze`] does for a Bezier chain
/// with knots. `index` is the breakpoint's position among the interior ones (`incoming`
/// and `outgoing` the pieces). The measured class is at least what the knot's multiplicity
/// guarantees (see [`crate::bspline::BSpline::knot_continuity`]); it is higher where the
/// control points happen to make the curve smoother.
pub fn analyze_knots(b: &crate::bspline::BSpline<DVec3>, tol: &Tolerances) -> Vec<JointReport> {
    let seg = Segment::BSpline(b.clone());
    let pieces = seg.pieces();
    let breaks = b.breakpoints();
    (1..pieces.len())
        .map(|j| {
            let r = classify(
                &pieces[j - 1],
                breaks[j] - breaks[j - 1],
                &pieces[j],
                breaks[j + 1] - breaks[j],
                tol,
            );
            JointReport {
                index: j - 1,
                incoming: j - 1,
                outgoing: j,
                ..r
            }
        })
        .collect()
}

/// Settings for [`enforce`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnforceOptions {
    /// Joints whose tangents turn by more than this many degrees are intentional corners:
    /// they are made C0 but otherwise left as they are. Default 10.
    pub corner_angle_deg: f64,
    /// The tolerances that decide whether a joint already meets the level.
    pub tolerances: Tolerances,
    /// Lines next to a smooth joint that needs work become cubics (the same straight line,
    /// handles at its thirds) whose handles can turn, so that a kinked polyline can be made
    /// G1 or C1. Off by default: lines are rigid, as CAD data expects, and a joint of two
    /// lines is reported unenforceable.
    pub bend_lines: bool,
}

impl Default for EnforceOptions {
    fn default() -> Self {
        EnforceOptions {
            corner_angle_deg: 10.0,
            tolerances: Tolerances::default(),
            bend_lines: false,
        }
    }
}

/// What [`enforce`] did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EnforceReport {
    /// Joints (indices in [`Subpath::joints`] order) that were changed.
    pub changed: Vec<usize>,
    /// Joints kept as intentional corners.
    pub corners: Vec<usize>,
    /// Joints that could not be brought to the level because neither side can move: two
    /// lines, arcs or rational segments, or a segment that is a single point.
    pub unenforceable: Vec<usize>,
    /// The largest distance any control point moved.
    pub max_displacement: f64,
}

/// Whether a segment end has a handle that may move (the control point next to the end of
/// a polynomial Bezier of degree >= 3, after quadratics are elevated).
fn flexible(s: &Segment) -> bool {
    match s {
        Segment::Bezier(b) => b.degree() >= 3,
        // A clamped B-spline's second and last-but-one control points are its end handles
        // (distinct when it has at least four).
        Segment::BSpline(b) => b.is_clamped() && b.degree() >= 2 && b.points().len() >= 4,
        _ => false,
    }
}

/// The handle next to an end of a flexible segment (see [`effective_handle`]), and the
/// factor `n` with `P'(end) = n (end - handle)` in the segment's own parameter (sign taken
/// towards the direction of travel): the degree for a Bezier curve, `p (b - a) / (u_{p+1} -
/// a)` at the start of a clamped B-spline over `[a, b]` (and its mirror at the end).
fn handle_of(s: &Segment, at_end: bool) -> Option<(DVec3, f64)> {
    match s {
        Segment::Bezier(bz) if flexible(s) => {
            Some((effective_handle(bz, at_end)?, bz.degree() as f64))
        }
        Segment::BSpline(b) if flexible(s) => {
            let (pts, k, p) = (b.points(), b.knots(), b.degree());
            let (lo, hi) = b.domain();
            let n = pts.len();
            let (end, handle, span) = if at_end {
                (pts[n - 1], pts[n - 2], hi - k[n - 1])
            } else {
                (pts[0], pts[1], k[p + 1] - lo)
            };
            (handle != end && span > 0.0).then_some((handle, p as f64 * (hi - lo) / span))
        }
        _ => None,
    }
}

/// The derivative factor of a segment end for the C1 formula: as [`handle_of`], 1 for
/// segments without a handle.
fn derivative_factor(s: &Segment, at_end: bool) -> f64 {
    handle_of(s, at_end).map_or(1.0, |(_, n)| n)
}

/// The handle next to an end and the "effective" handle used for directions: for a
/// degenerate handle (on its end point), the point a third of the way towards the first
/// control point that differs from the end.
fn effective_handle(b: &Bezier<DVec3>, at_end: bool) -> Option<DVec3> {
    let p = b.points();
    let (end, handle) = if at_end {
        (p[p.len() - 1], p[p.len() - 2])
    } else {
        (p[0], p[1])
    };
    if handle != end {
        return Some(handle);
    }
    let far = if at_end {
        p.iter().rev().find(|q| **q != end)
    } else {
        p.iter().find(|q| **q != end)
    }?;
    Some(end + (*far - end) / 3.0)
}

fn set_handle(s: &mut Segment, at_end: bool, to: DVec3) {
    let pts = match s {
        Segment::Bezier(b) => b.points_mut(),
        Segment::BSpline(b) => b.points_mut(),
        _ => return,
    };
    let i = if at_end { pts.len() - 2 } else { 1 };
    pts[i] = to;
}

/// Brings every joint of `sub` to `level` (C0, G1 or C1), keeping corners that bend more
/// than `opts.corner_angle_deg`.
///
/// - C0: the two ends move to their midpoint, each carrying its handle along, or the
///   movable side moves onto a fixed one (arcs and rational segments do not move).
/// - G1: both handles turn onto the bisector of the two tangents, keeping their lengths;
///   against a side that cannot turn (a line, an arc), the other aligns with it.
/// - C1: the common derivative `D` that moves the two handles least in total, with the
///   knot intervals respected (`D = (u (P - b_in) + w (b_out - P)) / (u^2 + w^2)`, with
///   `u = h_in / n_in`, `w = h_out / n_out`).
///
/// Points the curve passes through do not move, except by C0 snapping. Segments next to a
/// smooth joint that needs work are first prepared so that each joint has handles of its
/// own: quadratics are elevated to cubics (exactly), and a handle lying on its end point
/// moves a third of the way towards the control point that gives its direction (the
/// tangent direction is kept). Joints that meet the level and whose segments needed no
/// preparation are left untouched, so enforcing twice changes nothing. Fails for levels
/// above C1.
pub fn enforce(
    sub: &mut Subpath,
    level: Continuity,
    opts: &EnforceOptions,
) -> Result<EnforceReport> {
    if level > Continuity::C1 {
        return Err(Error::BadParameter {
            name: "continuity level",
            value: level as u8 as f64,
            expected: "C0, G1 or C1 (G2 and C2 are reported, not enforced)",
        });
    }
    if opts.corner_angle_deg.is_nan() || opts.corner_angle_deg < 0.0 {
        return Err(Error::BadParameter {
            name: "corner angle",
            value: opts.corner_angle_deg,
            expected: "an angle in degrees >= 0",
        });
    }
    let tol = &opts.tolerances;
    let mut report = EnforceReport::default();
    let joints: Vec<(usize, usize)> = sub.joints().collect();
    let classify_at = |sub: &Subpath, i: usize, j: usize| {
        classify(
            &sub.segments[i],
            sub.knot_interval(i),
            &sub.segments[j],
            sub.knot_interval(j),
            tol,
        )
    };
    // Prepare the segments next to every smooth joint that needs work, so that each handle
    // belongs to one joint: quadratics become cubics, and handles lying on their end points
    // move a third of the way towards the point that gives their direction (the tangent
    // directions stay as they were). Without this, moving a segment's far handle would turn
    // the tangent at its other end.
    let original = sub.segments.clone();
    let mut prepared = vec![false; sub.segments.len()];
    if level >= Continuity::G1 {
        for &(i, j) in &joints {
            let r = classify_at(sub, i, j);
            if r.continuity < level && r.angle_deg <= opts.corner_angle_deg {
                for k in [i, j] {
                    prepared[k] |= prepare(&mut sub.segments[k], opts.bend_lines);
                }
            }
        }
    }
    for (index, &(i, j)) in joints.iter().enumerate() {
        let before = classify_at(sub, i, j);
        let mut changed = prepared[i] || prepared[j];
        if before.continuity >= level {
            if changed {
                report.changed.push(index);
            }
            continue;
        }
        // C0.
        if before.gap > tol.linear {
            let (pa, pb) = (sub.segments[i].end(), sub.segments[j].start());
            let target = match (
                sub.segments[i].end_is_movable(),
                sub.segments[j].end_is_movable(),
            ) {
                (true, true) => Some((pa + pb) * 0.5),
                (false, true) => Some(pa),
                (true, false) => Some(pb),
                (false, false) => None,
            };
            let Some(m) = target else {
                report.unenforceable.push(index);
                continue;
            };
            sub.segments[i].move_end(true, m);
            sub.segments[j].move_end(false, m);
            changed = true;
        }
        if level >= Continuity::G1 {
            let bends = before.angle_deg;
            if bends > opts.corner_angle_deg || bends.is_nan() {
                report.corners.push(index);
            } else {
                if smooth(sub, i, j, level) {
                    changed = true;
                } else if classify_at(sub, i, j).continuity < level {
                    report.unenforceable.push(index);
                }
            }
        }
        if changed {
            report.changed.push(index);
        }
    }
    report.max_displacement = max_displacement(&original, &sub.segments);
    Ok(report)
}

/// The largest distance between corresponding control points of two versions of the same
/// segments (a quadratic compared in its elevated form where it became a cubic).
fn max_displacement(before: &[Segment], after: &[Segment]) -> f64 {
    let mut d = 0.0_f64;
    for (a, b) in before.iter().zip(after) {
        let a = match (a, b) {
            (Segment::Bezier(x), Segment::Bezier(y)) if x.degree() < y.degree() => {
                Segment::Bezier(x.elevate_to(y.degree()))
            }
            (Segment::Line([p, q]), Segment::Bezier(y)) => match Bezier::new(vec![*p, *q]) {
                Ok(x) => Segment::Bezier(x.elevate_to(y.degree())),
                Err(_) => a.clone(),
            },
            _ => a.clone(),
        };
        if let (Some(p), Some(q)) = (a.control_points(), b.control_points()) {
            for (x, y) in p.iter().zip(&q) {
                d = d.max(x.distance(*y));
            }
        }
    }
    d
}

/// Elevates a quadratic (and with `bend_lines` a line) to a cubic and moves degenerate end
/// handles off their end points (see [`enforce`]); returns whether anything changed.
fn prepare(s: &mut Segment, bend_lines: bool) -> bool {
    if let (Segment::Line([a, b]), true) = (&*s, bend_lines) {
        let (a, b) = (*a, *b);
        if a == b {
            return false;
        }
        let d = (b - a) / 3.0;
        *s = Segment::Bezier(Bezier::new(vec![a, a + d, b - d, b]).expect("finite line"));
        return true;
    }
    let Segment::Bezier(b) = s else {
        return false;
    };
    let mut changed = false;
    if b.degree() == 2 {
        *b = b.elevate();
        changed = true;
    }
    if b.degree() < 3 {
        return changed;
    }
    for at_end in [false, true] {
        if let Some(h) = effective_handle(b, at_end) {
            let pts = b.points_mut();
            let i = if at_end { pts.len() - 2 } else { 1 };
            changed |= pts[i] != h;
            pts[i] = h;
        }
    }
    changed
}

/// Aligns (G1) or equalizes (C1) the handles at joint (i, j).
/// Returns false when neither side can move or no direction is defined.
fn smooth(sub: &mut Subpath, i: usize, j: usize, level: Continuity) -> bool {
    smooth_handles(sub, i, j, level).is_some()
}

fn smooth_handles(sub: &mut Subpath, i: usize, j: usize, level: Continuity) -> Option<()> {
    let (ha, hb) = (sub.knot_interval(i), sub.knot_interval(j));
    let a = &sub.segments[i];
    let b = &sub.segments[j];
    let p = a.end();
    let hand_a = handle_of(a, true).map(|h| h.0);
    let hand_b = handle_of(b, false).map(|h| h.0);
    let (na, nb) = (derivative_factor(a, true), derivative_factor(b, false));
    let (u, w) = (ha / na, hb / nb);
    let (new_a, new_b) = match (hand_a, hand_b) {
        (Some(qa), Some(qb)) => {
            if level >= Continuity::C1 {
                let d = ((p - qa) * u + (qb - p) * w) / (u * u + w * w);
                if d.length() == 0.0 {
                    return None;
                }
                (Some(p - d * u), Some(p + d * w))
            } else {
                let (la, lb) = ((p - qa).length(), (qb - p).length());
                let dir = ((p - qa) / la + (qb - p) / lb).try_normalize()?;
                (Some(p - dir * la), Some(p + dir * lb))
            }
        }
        (None, Some(qb)) => {
            // Align with the fixed incoming side.
            let da = a.eval_derivative(1.0) / ha;
            let dir = a.tangent_direction(true, 0.0)?;
            if level >= Continuity::C1 {
                (None, Some(p + da * w))
            } else {
                (None, Some(p + dir * (qb - p).length()))
            }
        }
        (Some(qa), None) => {
            let db = b.eval_derivative(0.0) / hb;
            let dir = b.tangent_direction(false, 0.0)?;
            if level >= Continuity::C1 {
                (Some(p - db * u), None)
            } else {
                (Some(p - dir * (p - qa).length()), None)
            }
        }
        (None, None) => return None,
    };
    if let Some(q) = new_a {
        set_handle(&mut sub.segments[i], true, q);
    }
    if let Some(q) = new_b {
        set_handle(&mut sub.segments[j], false, q);
    }
    Some(())
}
