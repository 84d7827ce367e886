//! Enforcement of C0, G1 and C1 at the joints of a subpath: which side of a joint moves,
//! how rigid segments (lines, arcs, rational curves) are made movable, and the report of
//! what was done and what could not be.

use super::{Continuity, JointReport, Tolerances, angle_between, classify, is_corner};
use crate::bezier::{Bezier, RationalBezier};
use crate::error::{Error, Result};
use crate::path::{Arc, Segment, Subpath};
use crate::vector::{DVec2, DVec3};

/// Settings for [`enforce`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct EnforceOptions {
    /// Joints whose tangents turn by more than this many degrees are intentional corners
    /// (see [`super::is_corner`]): they are made C0 but otherwise left as they are.
    /// Default 10.
    pub corner_angle_deg: f64,
    /// The tolerances that decide whether a joint already meets the level.
    pub tolerances: Tolerances,
    /// Lines at a smooth joint that needs work, where the other side can neither turn nor
    /// be made to (another line), become cubics (the same straight line, handles at its
    /// thirds) whose handles can turn, so that a kinked polyline can be made G1 or C1. Off
    /// by default: lines are rigid, as CAD data expects, and a joint of two lines is
    /// reported unenforceable.
    pub bend_lines: bool,
}

crate::options::setters!(EnforceOptions {
    with_corner_angle_deg => corner_angle_deg: f64,
    with_tolerances => tolerances: Tolerances,
    with_bend_lines => bend_lines: bool,
});

impl Default for EnforceOptions {
    fn default() -> Self {
        EnforceOptions {
            corner_angle_deg: 10.0,
            tolerances: Tolerances::default(),
            bend_lines: false,
        }
    }
}

/// Why a joint stays below the level after [`enforce`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub enum Reason {
    /// The ends are apart and neither can move (both sides arcs, rational segments or
    /// unclamped B-splines).
    Gap,
    /// A side has no tangent direction at the joint: it is a single point.
    NoDirection,
    /// Neither side can turn: two lines without `bend_lines`, or unclamped B-splines.
    Rigid,
    /// C1: the tangents agree but the speeds do not, neither side has a handle, and the
    /// knots cannot change (they are the subpath's own, or this is the joint that closes
    /// a loop).
    Speed,
    /// The handles cannot carry the level: a handle lies on its end point with nothing to
    /// give it a direction, or the common derivative C1 asks for is zero (the tangents are
    /// opposite, a cusp).
    Cusp,
}

impl Reason {
    /// A short description for reports.
    pub fn describe(&self) -> &'static str {
        match self {
            Reason::Gap => "the ends are apart and neither side can move",
            Reason::NoDirection => "a side is a single point and has no tangent",
            Reason::Rigid => "neither side can turn (lines or unclamped B-splines)",
            Reason::Speed => "the speeds differ and neither side nor the knots can change",
            Reason::Cusp => "the handles cannot meet (a cusp or a zero-length handle)",
        }
    }
}

/// A joint left below the level, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Unenforced {
    /// The joint's index in the result's [`Subpath::joints`] order.
    pub joint: usize,
    /// Why it could not be brought to the level.
    pub reason: Reason,
}

/// How [`enforce`] changed a segment's form before moving its handles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub enum Change {
    /// A quadratic (polynomial or rational) raised to a cubic: exact.
    Elevated,
    /// A line became the cubic on the same line (`bend_lines`): exact.
    LineBent,
    /// An arc became rational quadratic pieces of at most 90 degrees (the ones at a joint
    /// that needs work raised to rational cubics, which have a handle at each end): exact.
    ArcToRational,
    /// An arc was replaced by the arc through the same end points with the neighbour's
    /// tangent at the joint: still an arc (see [`enforce`] for when).
    ArcRefitted,
}

/// A segment whose form [`enforce`] changed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Converted {
    /// The segment's index in the result.
    pub segment: usize,
    /// What was done to it.
    pub change: Change,
}

/// What [`enforce`] did. Joint and segment indices refer to the result, which has more
/// segments than the input where an arc became rational pieces.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct EnforceReport {
    /// Joints that were changed.
    pub changed: Vec<usize>,
    /// Joints kept as intentional corners.
    pub corners: Vec<usize>,
    /// Joints below the level that are not corners, with the reason.
    pub unenforceable: Vec<Unenforced>,
    /// Segments whose form changed.
    pub converted: Vec<Converted>,
    /// The largest distance any point of the curve moved: the largest control point
    /// movement between a segment's exact form before (after the exact conversions) and
    /// after, which bounds the movement of the curve since every point is a convex
    /// combination of the control points; for a refitted arc, the largest distance at 65
    /// equally spaced parameters.
    pub max_displacement: f64,
    /// C1 only: whether knots were given to a subpath that had none, to make the speeds
    /// agree where a side has no handle of its own (no point moves).
    pub knots_set: bool,
}

/// Brings every joint of `sub` to `level` (C0, G1 or C1), keeping corners that bend more
/// than `opts.corner_angle_deg`.
///
/// - C0: the two ends move to their midpoint, each carrying its handle along, or the
///   movable side moves onto a fixed one (arcs and rational segments do not move).
/// - G1: both handles turn onto the bisector of the two tangents, keeping their lengths;
///   against a side that cannot turn, the other aligns with it.
/// - C1 (with respect to the subpath's knots; one unit per segment when it has none):
///   where both sides have handles of their own, the common derivative `D` that moves the
///   two handles least in total, with the knot intervals respected (`D = (u (P - b_in) +
///   w (b_out - P)) / (u^2 + w^2)`, with `u = h_in / n_in`, `w = h_out / n_out`, `n` the
///   factor with `P' = n (P - b)`: the degree, times `w_1 / w_0` for a rational segment).
///   Where a side has none (a line, an arc, a rational quadratic, or one of those made
///   movable for G1), G1 is made first and the speeds are then matched by the knots: a
///   subpath without knots gets them, each outgoing interval scaled so that `|P'| / h`
///   agrees, and no point moves ([`EnforceReport::knots_set`]); an arc there first
///   becomes its exact rational pieces, the parameterization writers give it. Two lines
///   with `bend_lines` become cubics instead, whose handles slide along them (the lines
///   stay straight, and C1 holds without knots). Formats without a
///   parameter (SVG, DXF lines and arcs) keep the G1 result and drop the knots. When the
///   knots are the file's own, or at the joint that closes a loop, the handle (if any)
///   takes the other side's derivative, which changes its length; with no handle the
///   joint is reported ([`Reason::Speed`]). Intervals stay within 1e-12..1e12 of a unit.
///   When a pass sets knots or converts segments, another runs with the result as its
///   input (the knots as the subpath's own: a closed loop whose speeds do not close is
///   then brought up by its handles), until one changes nothing (four passes at most),
///   and the report's movement is the sum of the passes'.
///
/// Which side moves, in this order of preference:
/// 1. a side that has a handle: a Bezier curve of degree 2 or more (quadratics are raised
///    to cubics, exactly), a rational curve of degree 3 or more, a clamped B-spline;
/// 2. where neither has one, an arc whose other end is free (an open end of the subpath,
///    or a corner that stays a corner) is replaced by the arc
///    through the same end points that has the other side's tangent at the joint (both
///    arcs take the bisector when both qualify): the affine image, under the arc's own
///    `u`, `v`, of the circular arc through two points with a given tangent. It is taken
///    only for G1, in the arc's plane, when the sweep keeps its sign and when no sampled
///    point moves more than the turn (radians) times the arc's control polygon (below);
/// 3. otherwise arcs and rational quadratics become rational cubics (an arc first becomes
///    its exact rational quadratic pieces), whose handles turn;
/// 4. otherwise, with `bend_lines`, lines become cubics.
///
/// Movement (G1): every moved handle turns about its end point by at most the joint's kink
/// (half of it when both sides turn), keeping its length; the curve is a convex combination
/// of its control points (positive weights), so no point of a segment moves more than the
/// kink in radians times that segment's longest handle, which is at most the length `L` of
/// its control polygon (an arc's: of its exact rational pieces). A refitted arc is held to
/// the same `kink x L`. A handle lying on its end point (of a Bezier or rational segment
/// that moves) is first moved a third of the way towards the control point that gives its
/// direction (the tangent direction is kept), which moves the curve by up to a third of
/// the control polygon: without it, turning the other handle would turn that end too.
///
/// Points the curve passes through do not move, except by C0 snapping (a refitted arc's
/// end points agree to the rounding of its centre form). Joints that meet the level and
/// whose segments needed no preparation are left untouched, so enforcing twice changes
/// nothing. Fails for levels above C1 and for a NaN or negative corner angle.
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
    // A pass that converted segments (an arc made rational pieces, a quadratic raised to
    // a cubic) or set knots changes what the next one sees: the knots become the
    // subpath's own (a closed loop whose speeds do not close is then brought up by its
    // handles), converted segments have handles of their own, and a joint's kink can
    // read differently once its sides are rational (found by the fit_enforce fuzzer: a
    // loop of near-full arcs whose second enforcement converted four more). So passes
    // run until one changes nothing, at most ENFORCE_PASSES of them, and enforcing again
    // changes nothing.
    let mut report = enforce_once(sub, level, opts);
    let mut passes = 1;
    while (report.knots_set || !report.converted.is_empty()) && passes < ENFORCE_PASSES {
        let count = sub.segments.len();
        let next = enforce_once(sub, level, opts);
        passes += 1;
        let idle = next.changed.is_empty() && next.converted.is_empty() && !next.knots_set;
        report = combine(report, next, sub.segments.len() == count);
        if idle {
            break;
        }
    }
    Ok(report)
}

/// The most passes [`enforce`] makes.
const ENFORCE_PASSES: usize = 4;

/// The report of two passes of [`enforce`]: the corners and joints left below the level
/// are the second's (they describe the result); the joints changed and the conversions
/// are both passes' where the segments kept their indices (the second's alone otherwise);
/// the movements add up (each pass's is bounded by its own).
fn combine(first: EnforceReport, second: EnforceReport, same_segments: bool) -> EnforceReport {
    let mut merged = second.clone();
    if same_segments {
        merged.changed = first.changed;
        for j in &second.changed {
            if !merged.changed.contains(j) {
                merged.changed.push(*j);
            }
        }
        merged.changed.sort_unstable();
        merged.converted = first.converted;
        merged.converted.extend(second.converted.iter().copied());
    }
    merged.knots_set = first.knots_set || second.knots_set;
    merged.max_displacement = first.max_displacement + second.max_displacement;
    merged
}

/// One pass of [`enforce`], with its options checked.
fn enforce_once(sub: &mut Subpath, level: Continuity, opts: &EnforceOptions) -> EnforceReport {
    let mut report = EnforceReport::default();
    let tol = &opts.tolerances;
    // C0 first, at every joint, so that the directions the other levels classify are the
    // ones after snapping (a snapped line turns).
    let input_joints: Vec<(usize, usize)> = sub.joints().collect();
    let mut snapped = vec![false; input_joints.len()];
    let mut stuck = vec![false; input_joints.len()];
    let mut snap_moves = 0.0f64;
    for (index, &(i, j)) in input_joints.iter().enumerate() {
        let (pa, pb) = (sub.segments[i].end(), sub.segments[j].start());
        if !(pa.distance(pb) > tol.linear) {
            continue;
        }
        let target = match (
            sub.segments[i].end_is_movable(),
            sub.segments[j].end_is_movable(),
        ) {
            // Halves first: the sum of coordinates near f64::MAX overflows.
            (true, true) => Some(pa * 0.5 + pb * 0.5),
            (false, true) => Some(pa),
            (true, false) => Some(pb),
            (false, false) => None,
        };
        match target {
            Some(m) => {
                for (k, at_end, p) in [(i, true, pa), (j, false, pb)] {
                    if sub.segments[k].move_end(at_end, m) {
                        snap_moves = snap_moves.max(p.distance(m));
                    }
                }
                snapped[index] = true;
            }
            None => stuck[index] = true,
        }
    }
    let n = sub.segments.len();
    let mut refitted = vec![false; n];
    let mut arc_moves = vec![0.0f64; n];
    if level >= Continuity::G1 {
        refit_arcs(sub, level, opts, &mut refitted, &mut arc_moves);
    }
    let knots_free = level >= Continuity::C1 && sub.knots().is_none();
    let prepared = prepare(sub, level, opts, &refitted, &mut report);
    let n = sub.segments.len();
    // The input joints' indices in the result, where arcs became several pieces.
    let mut snapped_at = vec![false; n];
    let mut stuck_at = vec![false; n];
    for (index, &(i, _)) in input_joints.iter().enumerate() {
        // The joint after input segment i is the one after its last piece (the closing
        // joint too: the last piece of the last segment is the result's last).
        let at = prepared.last_piece[i];
        snapped_at[at] |= snapped[index];
        stuck_at[at] |= stuck[index];
    }
    let mut h: Vec<f64> = (0..n).map(|k| sub.knot_interval(k)).collect();
    let h0 = h.clone();
    let joints: Vec<(usize, usize)> = sub.joints().collect();
    let unenforced = |report: &mut EnforceReport, joint, reason| {
        report.unenforceable.push(Unenforced { joint, reason });
    };
    for (index, &(i, j)) in joints.iter().enumerate() {
        let at = |sub: &Subpath, h: &[f64]| {
            classify(&sub.segments[i], h[i], &sub.segments[j], h[j], tol)
        };
        let before = at(sub, &h);
        let mut changed = prepared.touched[i] || prepared.touched[j] || snapped_at[index];
        if stuck_at[index] {
            unenforced(&mut report, index, Reason::Gap);
        }
        if before.continuity >= level || stuck_at[index] {
            if changed {
                report.changed.push(index);
            }
            continue;
        }
        if level >= Continuity::G1 {
            // Kept to put back if the joint cannot reach the level: a joint left below it
            // is left as it was, so that enforcing again finds the same.
            let saved = (sub.segments[i].clone(), sub.segments[j].clone(), h[j]);
            let handles = (
                handle_of(&sub.segments[i], true).is_some(),
                handle_of(&sub.segments[j], false).is_some(),
            );
            let own = prepared.own[i] && prepared.own[j];
            if before.angle_deg.is_nan() {
                unenforced(&mut report, index, Reason::NoDirection);
            } else if is_corner(&before, opts.corner_angle_deg) {
                report.corners.push(index);
            } else if level >= Continuity::C1 && handles == (true, true) && own {
                // Both sides have handles of their own: the common derivative that moves
                // them least gives G1 and C1 at once.
                let _ = smooth_handles(sub, (h[i], h[j]), i, j, Continuity::C1);
            } else {
                // G1 first (directions), then C1 by the knots where a side had no handle
                // of its own and the knots are free, by the handles otherwise.
                if at(sub, &h).continuity < Continuity::G1 {
                    let _ = smooth_handles(sub, (h[i], h[j]), i, j, Continuity::G1);
                }
                let now = at(sub, &h);
                if level >= Continuity::C1 && now.continuity == Continuity::G1 {
                    let (si, sj) = (
                        sub.segments[i].eval_derivative(1.0).length(),
                        sub.segments[j].eval_derivative(0.0).length(),
                    );
                    let moving = |k: usize, sp: f64| sp > NOISE * extent(&sub.segments[k]);
                    // Knot intervals within 1e-12..1e12 of one unit, so that the knots
                    // stay finite and strictly increasing.
                    let interval = h[i] * sj / si;
                    let usable = interval.is_finite() && (1e-12..=1e12).contains(&interval);
                    if knots_free && j != 0 && j > i && moving(i, si) && moving(j, sj) && usable {
                        h[j] = interval;
                    } else {
                        let _ = smooth_handles(sub, (h[i], h[j]), i, j, Continuity::C1);
                    }
                }
            }
            let mut after = at(sub, &h);
            if after.continuity < level
                && level >= Continuity::C1
                && handles == (true, true)
                && !own
                && !is_corner(&before, opts.corner_angle_deg)
                && !before.angle_deg.is_nan()
            {
                // G1 and then the knots did not reach C1 (a side's speed is rounding noise):
                // the common derivative of both handles, as for handles of their own.
                sub.segments[i] = saved.0.clone();
                sub.segments[j] = saved.1.clone();
                h[j] = saved.2;
                let _ = smooth_handles(sub, (h[i], h[j]), i, j, Continuity::C1);
                after = at(sub, &h);
            }
            if after.continuity < level
                && !is_corner(&before, opts.corner_angle_deg)
                && !before.angle_deg.is_nan()
            {
                let reason = if handles != (false, false) {
                    Reason::Cusp
                } else if after.continuity >= Continuity::G1 {
                    Reason::Speed
                } else {
                    Reason::Rigid
                };
                unenforced(&mut report, index, reason);
                sub.segments[i] = saved.0.clone();
                sub.segments[j] = saved.1.clone();
                h[j] = saved.2;
            }
            // Changed when something differs from before this joint's work (setting a
            // handle to where it was is no change).
            changed = prepared.touched[i]
                || prepared.touched[j]
                || snapped_at[index]
                || sub.segments[i] != saved.0
                || sub.segments[j] != saved.1
                || h[j] != saved.2;
        }
        if changed {
            report.changed.push(index);
        }
    }
    if h != h0 {
        let mut k = vec![0.0];
        for x in &h {
            k.push(k[k.len() - 1] + x);
        }
        // Finite and increasing by construction (every interval in 1e-12..1e12).
        report.knots_set = sub.set_knots(Some(k)).is_ok();
        debug_assert!(report.knots_set, "knots from usable intervals");
    }
    report.max_displacement = prepared
        .reference
        .iter()
        .zip(&sub.segments)
        .map(|(a, b)| control_displacement(a, b))
        .chain(arc_moves)
        .fold(snap_moves, f64::max);
    report
}

/// A speed (in a segment's own parameter) below this fraction of the segment's extent is
/// rounding noise: the derivative of a handle that lies on its end point, computed from
/// coordinates that differ in their last bits.
const NOISE: f64 = 1e-9;

/// The length of a segment's control polygon (its chord for an arc), the scale of
/// [`NOISE`].
fn extent(s: &Segment) -> f64 {
    match s.control_points() {
        Some(p) => p.windows(2).map(|w| w[0].distance(w[1])).sum(),
        None => s.start().distance(s.end()),
    }
}

fn classify_at(sub: &Subpath, i: usize, j: usize, tol: &Tolerances) -> JointReport {
    classify(
        &sub.segments[i],
        sub.knot_interval(i),
        &sub.segments[j],
        sub.knot_interval(j),
        tol,
    )
}

/// Whether a joint needs smoothing work: below the level and not a corner.
fn needs_work(r: &JointReport, level: Continuity, corner_angle_deg: f64) -> bool {
    r.continuity < level && !r.angle_deg.is_nan() && !is_corner(r, corner_angle_deg)
}

/// Whether a segment end can turn once quadratics are raised: a Bezier curve of degree 2 or
/// more, a rational curve of degree 3 or more, a clamped B-spline with end handles.
fn can_turn(s: &Segment) -> bool {
    match s {
        Segment::Bezier(b) => b.degree() >= 2,
        Segment::Rational(r) => r.degree() >= 3,
        Segment::BSpline(b) => b.is_clamped() && b.degree() >= 2 && b.points().len() >= 4,
        _ => false,
    }
}

/// Whether a rigid segment is curved and can be made to turn exactly (rule 3 of
/// [`enforce`]): an arc or a rational quadratic.
fn curved_rigid(s: &Segment) -> bool {
    matches!(s, Segment::Arc(_)) || matches!(s, Segment::Rational(r) if r.degree() == 2)
}

/// The joint at the start (`at_end = false`) or end of segment `k`, as (incoming segment,
/// outgoing segment), or `None` at an open end.
fn joint_at(sub: &Subpath, k: usize, at_end: bool) -> Option<(usize, usize)> {
    let n = sub.segments.len();
    let closing = sub.closed.then_some((n - 1, 0));
    if at_end {
        if k + 1 < n { Some((k, k + 1)) } else { closing }
    } else if k > 0 {
        Some((k - 1, k))
    } else {
        closing
    }
}

/// Rule 2 of [`enforce`]: arcs at joints whose other side is rigid are replaced by tangent
/// arcs where the arc's other end is free.
fn refit_arcs(
    sub: &mut Subpath,
    level: Continuity,
    opts: &EnforceOptions,
    refitted: &mut [bool],
    arc_moves: &mut [f64],
) {
    let tol = opts.tolerances;
    let joints: Vec<(usize, usize)> = sub.joints().collect();
    for &(i, j) in &joints {
        if i == j {
            continue;
        }
        let r = classify_at(sub, i, j, &tol);
        if !needs_work(&r, level, opts.corner_angle_deg) || r.gap > tol.linear {
            continue;
        }
        let (a, b) = (&sub.segments[i], &sub.segments[j]);
        if can_turn(a) || can_turn(b) {
            continue;
        }
        let free = |k: usize, at_end: bool| {
            !refitted[k]
                && matches!(sub.segments[k], Segment::Arc(_))
                && far_end_free(sub, k, at_end, opts)
        };
        let (fa, fb) = (free(i, true), free(j, false));
        if !fa && !fb {
            continue;
        }
        let (Some(da), Some(db)) = (
            a.tangent_direction(true, 0.0),
            b.tangent_direction(false, 0.0),
        ) else {
            continue;
        };
        // Both arcs take the bisector when both can; else one aligns with the other.
        let mut plans: Vec<Vec<(usize, bool, DVec3, DVec3)>> = Vec::new();
        if fa
            && fb
            && let Some(bis) = (da + db).try_normalize()
        {
            plans.push(vec![(i, true, da, bis), (j, false, db, bis)]);
        }
        if fb {
            plans.push(vec![(j, false, db, da)]);
        }
        if fa {
            plans.push(vec![(i, true, da, db)]);
        }
        for plan in plans {
            let saved: Vec<Segment> = plan.iter().map(|p| sub.segments[p.0].clone()).collect();
            let mut moves = Vec::new();
            let mut ok = true;
            for &(k, at_end, own, target) in &plan {
                let Segment::Arc(arc) = &sub.segments[k] else {
                    ok = false;
                    break;
                };
                match tangent_arc(arc, at_end, target, angle_between(own, target)) {
                    Some((new, moved)) => {
                        sub.segments[k] = Segment::Arc(new);
                        moves.push(moved);
                    }
                    None => {
                        ok = false;
                        break;
                    }
                }
            }
            // The far ends must stay what made them free.
            ok = ok
                && plan
                    .iter()
                    .all(|&(k, at_end, _, _)| far_end_free(sub, k, at_end, opts));
            if ok {
                for (&(k, ..), m) in plan.iter().zip(moves) {
                    refitted[k] = true;
                    arc_moves[k] = m;
                }
                break;
            }
            for (&(k, ..), old) in plan.iter().zip(saved) {
                sub.segments[k] = old;
            }
        }
    }
}

/// Whether the end of arc `k` away from the joint at its `at_end` side is free: an open
/// end, or a corner.
fn far_end_free(sub: &Subpath, k: usize, at_end: bool, opts: &EnforceOptions) -> bool {
    let Some((i, j)) = joint_at(sub, k, !at_end) else {
        return true;
    };
    if i == j {
        return false;
    }
    // (A neighbour with a handle there would take the refit's turn at the far end on top
    // of its own kink: the arc is made rational instead, which keeps each joint's
    // movement to its own kink.)
    let r = classify_at(sub, i, j, &opts.tolerances);
    is_corner(&r, opts.corner_angle_deg)
}

/// The arc through the same end points as `a` whose tangent at its start (`at_end =
/// false`) or end is `d`, and the largest distance between the two at 65 parameters; `None`
/// when `d` is not in the arc's plane, the sweep would change sign or reach a full turn,
/// or a point would move more than `turn` times the length of the control polygon of the
/// arc's exact rational pieces.
fn tangent_arc(a: &Arc, at_end: bool, d: DVec3, turn: f64) -> Option<(Arc, f64)> {
    let new = if at_end {
        let rev = Arc {
            start: a.start + a.sweep,
            sweep: -a.sweep,
            ..*a
        };
        let r = tangent_arc_at_start(&rev, -d)?;
        Arc {
            start: r.start + r.sweep,
            sweep: -r.sweep,
            ..r
        }
    } else {
        tangent_arc_at_start(a, d)?
    };
    let polygon: f64 = a
        .to_rational()
        .iter()
        .map(|r| {
            r.points()
                .windows(2)
                .map(|w| w[0].distance(w[1]))
                .sum::<f64>()
        })
        .sum();
    let moved = (0..=64)
        .map(|k| {
            let t = k as f64 / 64.0;
            a.eval(t).distance(new.eval(t))
        })
        .fold(0.0, f64::max);
    let fine = [new.center, new.u, new.v].iter().all(|p| p.is_finite())
        && new.start.is_finite()
        && moved <= turn * polygon;
    fine.then_some((new, moved))
}

/// [`tangent_arc`] at the start, in the arc's circle space: with `M = [u v]` the arc is
/// `c + M (cos, sin)`, the image of a unit circle; the circular arc through the pre-images
/// `A`, `B` of the end points with the pre-image `t` of `d` as its tangent at `A` turns by
/// twice the angle from the chord to `t`, and its image under the same map is the result.
fn tangent_arc_at_start(a: &Arc, d: DVec3) -> Option<Arc> {
    let (u, v) = (a.u, a.v);
    let (g00, g01, g11) = (u.dot(u), u.dot(v), v.dot(v));
    let det = g00 * g11 - g01 * g01;
    if !(det > 0.0) {
        return None;
    }
    let (bu, bv) = (u.dot(d), v.dot(d));
    let t = DVec2::new((g11 * bu - g01 * bv) / det, (g00 * bv - g01 * bu) / det);
    if (d - (u * t.x + v * t.y)).length() > 1e-9 * d.length() {
        return None;
    }
    let t = t.try_normalize()?;
    let (s0, c0) = a.start.sin_cos();
    let (s1, c1) = (a.start + a.sweep).sin_cos();
    let (pa, pb) = (DVec2::new(c0, s0), DVec2::new(c1, s1));
    let chord = pb - pa;
    if chord.length() < 1e-9 {
        return None;
    }
    let phi = chord.perp_dot(t).atan2(chord.dot(t));
    let sweep = -2.0 * phi;
    if sweep == 0.0 || sweep.signum() != a.sweep.signum() {
        return None;
    }
    let radius = chord.length() / (2.0 * (sweep / 2.0).sin().abs());
    let centre = pa + t.perp() * (radius * sweep.signum());
    let r = pa - centre;
    Some(Arc {
        center: a.center + u * centre.x + v * centre.y,
        u: u * radius,
        v: v * radius,
        start: r.y.atan2(r.x),
        sweep,
    })
}

struct Prepared {
    /// The exact forms of the result's segments before any handle moved.
    reference: Vec<Segment>,
    /// The result's segments that had handles of their own in the input (not arcs made
    /// rational or lines bent).
    own: Vec<bool>,
    /// Per input segment, the index of its last piece in the result.
    last_piece: Vec<usize>,
    /// The result's segments that were converted or had a handle moved off its end point.
    touched: Vec<bool>,
}

/// Makes each joint that needs work movable on the sides [`enforce`] chooses, with exact
/// conversions (rules 1, 3 and 4), then moves handles lying on their end points. Replaces
/// `sub`'s segments (and knots) with the result.
fn prepare(
    sub: &mut Subpath,
    level: Continuity,
    opts: &EnforceOptions,
    refitted: &[bool],
    report: &mut EnforceReport,
) -> Prepared {
    let n = sub.segments.len();
    // Per segment: whether the joint at its start / end needs a handle on this side.
    let (mut at_start, mut at_end) = (vec![false; n], vec![false; n]);
    let mut bend = vec![false; n];
    let mut split = vec![false; n];
    if level >= Continuity::G1 {
        for (i, j) in sub.joints().collect::<Vec<_>>() {
            let r = classify_at(sub, i, j, &opts.tolerances);
            if !needs_work(&r, level, opts.corner_angle_deg) {
                continue;
            }
            let (a, b) = (&sub.segments[i], &sub.segments[j]);
            if can_turn(a) || can_turn(b) {
                // Rule 1: the sides with handles move (quadratics are raised below).
                at_end[i] |= can_turn(a);
                at_start[j] |= can_turn(b);
            } else if r.continuity >= Continuity::G1
                && (curved_rigid(a) || curved_rigid(b) || !opts.bend_lines)
            {
                // C1 only, neither side has a handle: the knots make the speeds agree
                // (see `enforce`). Two lines that may bend become cubics below instead,
                // whose handles slide along them (C1 in any format, the lines straight).
            } else if curved_rigid(a) || curved_rigid(b) {
                at_end[i] |= curved_rigid(a);
                at_start[j] |= curved_rigid(b);
            } else if opts.bend_lines {
                for k in [i, j] {
                    if matches!(sub.segments[k], Segment::Line(_)) {
                        bend[k] = true;
                    }
                }
            }
            if level >= Continuity::C1 {
                // An arc at a C1 joint becomes its rational pieces, the form every writer
                // with a parameter gives it, so that the speeds matched are the ones
                // written (an arc's angle is not a rational parameter).
                for k in [i, j] {
                    split[k] |= matches!(sub.segments[k], Segment::Arc(_));
                }
            }
        }
    }
    let mut out: Vec<Segment> = Vec::with_capacity(n);
    let mut intervals: Vec<f64> = Vec::with_capacity(n);
    let mut touched: Vec<bool> = Vec::with_capacity(n);
    let mut own: Vec<bool> = Vec::with_capacity(n);
    // Per result segment: whether its start and its end need a handle of their own, and
    // whether it is the last piece of its input segment.
    let mut flags: Vec<(bool, bool, bool)> = Vec::with_capacity(n);
    for (k, seg) in sub.segments.iter().enumerate() {
        let h = sub.knot_interval(k);
        let work = at_start[k] || at_end[k];
        let mut push = |s: Segment, h: f64, change: Option<Change>, first: bool, last: bool| {
            flags.push((
                first && (at_start[k] || bend[k]),
                last && (at_end[k] || bend[k]),
                last,
            ));
            if let Some(change) = change {
                report.converted.push(Converted {
                    segment: out.len(),
                    change,
                });
            }
            touched.push(change.is_some());
            own.push(can_turn(seg) || change == Some(Change::LineBent));
            out.push(s);
            intervals.push(h);
        };
        match seg {
            Segment::Arc(a) if work || split[k] => {
                let pieces = a.to_rational();
                let m = pieces.len();
                for (q, p) in pieces.into_iter().enumerate() {
                    let p = if (q == 0 && at_start[k]) || (q + 1 == m && at_end[k]) {
                        p.elevate()
                    } else {
                        p
                    };
                    push(
                        Segment::Rational(p),
                        h / m as f64,
                        Some(Change::ArcToRational),
                        q == 0,
                        q + 1 == m,
                    );
                }
                if m == 0 {
                    push(seg.clone(), h, None, true, true);
                }
            }
            Segment::Rational(r) if work && r.degree() == 2 => {
                let s = Segment::Rational(r.elevate());
                push(s, h, Some(Change::Elevated), true, true);
            }
            Segment::Bezier(b) if work && b.degree() == 2 => {
                let s = Segment::Bezier(b.elevate());
                push(s, h, Some(Change::Elevated), true, true);
            }
            Segment::Line([p, q]) if bend[k] && p != q => {
                let d = (*q - *p) / 3.0;
                let c = Bezier::new(vec![*p, *p + d, *q - d, *q]).expect("finite line");
                push(Segment::Bezier(c), h, Some(Change::LineBent), true, true);
            }
            _ => {
                let change = refitted[k].then_some(Change::ArcRefitted);
                push(seg.clone(), h, change, true, true);
            }
        }
    }
    let reference = out.clone();
    let mut last_piece = Vec::with_capacity(n);
    for (k, f) in flags.iter().enumerate() {
        if f.2 {
            last_piece.push(k);
        }
    }
    // Handles on their end points: moved a third of the way towards the control point
    // that gives their direction, so that each joint has a handle of its own. Both ends of
    // a segment that moves: with a handle on its end point, the tangent there comes from
    // the other handle, which the work at the other end turns.
    for (k, s) in out.iter_mut().enumerate() {
        if !(flags[k].0 || flags[k].1) {
            continue;
        }
        match s {
            Segment::Bezier(b) if b.degree() >= 3 => {
                for e in [false, true] {
                    if let Some(h) = effective_handle(b.points(), e) {
                        let pts = b.points_mut();
                        let i = if e { pts.len() - 2 } else { 1 };
                        touched[k] |= pts[i] != h;
                        pts[i] = h;
                    }
                }
            }
            Segment::Rational(r) if r.degree() >= 3 => {
                let (mut p, w) = (r.points(), r.weights());
                let mut moved = false;
                for e in [false, true] {
                    if let Some(h) = effective_handle(&p, e) {
                        let i = if e { p.len() - 2 } else { 1 };
                        moved |= p[i] != h;
                        p[i] = h;
                    }
                }
                if moved && let Ok(new) = RationalBezier::new(&p, &w) {
                    *r = new;
                    touched[k] = true;
                }
            }
            _ => {}
        }
    }
    let knots = sub.knots().map(|k0| {
        let mut k = vec![k0[0]];
        for h in &intervals {
            k.push(k[k.len() - 1] + h);
        }
        k
    });
    sub.segments = out;
    if sub.set_knots(knots).is_err() {
        // Pieces too short for the knots' resolution: one unit per segment instead.
        let _ = sub.set_knots(None);
    }
    Prepared {
        reference,
        own,
        touched,
        last_piece,
    }
}

/// The largest distance between corresponding control points of two forms of a segment
/// with the same kind and degree (0 for arcs, which are measured when refitted).
fn control_displacement(a: &Segment, b: &Segment) -> f64 {
    match (a.control_points(), b.control_points()) {
        (Some(p), Some(q)) if p.len() == q.len() => p
            .iter()
            .zip(&q)
            .map(|(x, y)| x.distance(*y))
            .fold(0.0, f64::max),
        _ => 0.0,
    }
}

/// The handle next to an end of a segment that can turn, and the factor `n` with `P'(end)
/// = n (end - handle)` in the segment's own parameter (sign taken towards the direction of
/// travel): the degree for a Bezier curve, the degree times `w_1 / w_0` (or `w_{n-1} /
/// w_n`) for a rational one, `p (b - a) / (u_{p+1} - a)` at the start of a clamped
/// B-spline over `[a, b]` (and its mirror at the end).
fn handle_of(s: &Segment, at_end: bool) -> Option<(DVec3, f64)> {
    if !can_turn(s) {
        return None;
    }
    match s {
        Segment::Bezier(bz) if bz.degree() >= 3 => {
            Some((effective_handle(bz.points(), at_end)?, bz.degree() as f64))
        }
        Segment::Rational(r) => {
            let (p, w) = (r.points(), r.weights());
            let n = p.len();
            let (end, handle, ratio) = if at_end {
                (p[n - 1], p[n - 2], w[n - 2] / w[n - 1])
            } else {
                (p[0], p[1], w[1] / w[0])
            };
            (handle != end).then_some((handle, r.degree() as f64 * ratio))
        }
        Segment::BSpline(b) => {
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
fn effective_handle(p: &[DVec3], at_end: bool) -> Option<DVec3> {
    let (end, handle) = if at_end {
        (p[p.len() - 1], p[p.len() - 2])
    } else {
        (p[0], p[1])
    };
    // On its end point to rounding (a rational's projected points differ in the last bits).
    let eps = NOISE * p.windows(2).map(|w| w[0].distance(w[1])).sum::<f64>();
    if handle.distance(end) > eps {
        return Some(handle);
    }
    let far = if at_end {
        p.iter().rev().find(|q| q.distance(end) > eps)
    } else {
        p.iter().find(|q| q.distance(end) > eps)
    }?;
    Some(end + (*far - end) / 3.0)
}

fn set_handle(s: &mut Segment, at_end: bool, to: DVec3) {
    let pts = match s {
        Segment::Bezier(b) => b.points_mut(),
        Segment::BSpline(b) => b.points_mut(),
        Segment::Rational(r) => {
            let (mut p, w) = (r.points(), r.weights());
            let i = if at_end { p.len() - 2 } else { 1 };
            p[i] = to;
            if let Ok(new) = RationalBezier::new(&p, &w) {
                *r = new;
            }
            return;
        }
        _ => return,
    };
    let i = if at_end { pts.len() - 2 } else { 1 };
    pts[i] = to;
}

/// Aligns (G1) or equalizes (C1) the handles at joint (i, j). `None` when neither side
/// can move or no direction is defined.
fn smooth_handles(
    sub: &mut Subpath,
    (ha, hb): (f64, f64),
    i: usize,
    j: usize,
    level: Continuity,
) -> Option<()> {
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
                // A fixed side with no speed (a handle on its end point) cannot be matched
                // without collapsing the other handle.
                if da.length() * ha <= NOISE * extent(a) {
                    return None;
                }
                (None, Some(p + da * w))
            } else {
                (None, Some(p + dir * (qb - p).length()))
            }
        }
        (Some(qa), None) => {
            let db = b.eval_derivative(0.0) / hb;
            let dir = b.tangent_direction(false, 0.0)?;
            if level >= Continuity::C1 {
                if db.length() * hb <= NOISE * extent(b) {
                    return None;
                }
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
