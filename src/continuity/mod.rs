//! Layer 4: continuity at the joints between segments: classification (C0, G1, C1, G2, C2)
//! from evaluated end points and derivatives with respect to the global parameter, and
//! enforcement of C0, G1 and C1 that keeps intentional corners.
//!
//! The classes follow OpenCASCADE's `GeomAbs_Shape` order. Each class here includes the
//! ones below it: a joint is reported `G2` only when it is also C1, and `C1` only when it is
//! also G1. The individual tests are in [`JointReport`] too, for a G2 joint that is not C1,
//! or a C1 joint whose derivatives vanish and whose directions differ (a cusp).

use crate::path::{Segment, Subpath};
use crate::vector::DVec3;

mod enforce;
pub use enforce::{Change, Converted, EnforceOptions, EnforceReport, Reason, Unenforced, enforce};

/// Continuity at a joint, ordered by strength.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub struct Tolerances {
    /// Largest gap between ends that still counts as meeting, in units of length.
    pub linear: f64,
    /// Largest angle between tangents (radians) that still counts as smooth; also the
    /// relative tolerance on derivative and curvature magnitudes.
    pub angular: f64,
}

crate::options::setters!(Tolerances {
    with_linear => linear: f64,
    with_angular => angular: f64,
});

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            linear: 1e-9,
            angular: 1e-9,
        }
    }
}

impl Tolerances {
    /// Tolerances of `linear` units of length and `angular` radians.
    pub fn new(linear: f64, angular: f64) -> Tolerances {
        Tolerances { linear, angular }
    }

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
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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

/// The angle between two nonzero vectors (of any lengths whose products stay finite),
/// accurate for small angles.
fn angle_between(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

fn curvature_vector(d: DVec3, a: DVec3) -> DVec3 {
    let s2 = d.length_squared();
    if s2 == 0.0 {
        return DVec3::NAN;
    }
    // (a - t (a . t)) / |d|^2 with t = d / |d|, without the square root, and with one
    // division.
    let inv = 1.0 / s2;
    (a - d * (a.dot(d) * inv)) * inv
}

/// Classifies the joint where segment `a` (knot interval `ha`) ends and `b` (interval `hb`)
/// begins.
pub fn classify(a: &Segment, ha: f64, b: &Segment, hb: f64, tol: &Tolerances) -> JointReport {
    report(a, ha, b, hb, tol, [0, 0, 0])
}

/// [`classify`], with the report's `index`, `incoming` and `outgoing` (so that a stream of
/// reports builds each once).
#[inline(always)]
fn report(
    a: &Segment,
    ha: f64,
    b: &Segment,
    hb: f64,
    tol: &Tolerances,
    [index, incoming, outgoing]: [usize; 3],
) -> JointReport {
    let ((pa, da_local, a2), (pb, db_local, b2)) = (end_jet(a, true), end_jet(b, false));
    let gap = pa.distance(pb);
    // Multiplied by the reciprocals: one division per interval instead of one per
    // coordinate.
    let (ia, ib) = (1.0 / ha, 1.0 / hb);
    let (da, db) = (da_local * ia, db_local * ib);
    let (aa, ab) = (a2 * (ia * ia), b2 * (ib * ib));
    // The derivative is the direction where it does not vanish: scaled only where its
    // products with the other side could overflow or underflow.
    let fine = |d: DVec3| (1e-150..=1e150).contains(&d.length_squared());
    let direction = |s: &Segment, d: DVec3, at_end: bool| {
        if fine(d) {
            Some(d)
        } else if d.length_squared() > 0.0 {
            Some(d.normalize())
        } else {
            s.tangent_direction(at_end, 0.0)
        }
    };
    let angle = if fine(da_local) && fine(db_local) {
        angle_between(da_local, db_local)
    } else {
        match (direction(a, da_local, true), direction(b, db_local, false)) {
            (Some(u), Some(v)) => angle_between(u, v),
            _ => f64::NAN,
        }
    };
    let c0 = gap <= tol.linear;
    let g1 = c0 && angle <= tol.angular;
    // Squared sizes where only a comparison or a ratio needs them (fewer square roots), of
    // the derivatives scaled down where their squares would overflow (else 10^200 and
    // 2 * 10^200 compare as infinities, equal).
    let (sa2, sb2) = (da.length_squared(), db.length_squared());
    let big = da.abs().max_element().max(db.abs().max_element());
    let (ua, ub) = if big > 1e150 {
        (da / big, db / big)
    } else {
        (da, db)
    };
    let (qa2, qb2) = (ua.length_squared(), ub.length_squared());
    let c1 = c0 && (ua - ub).length_squared() <= tol.angular * tol.angular * qa2.max(qb2);
    // Absolute floor: a curvature difference whose sagitta over the local segment length is
    // within the linear tolerance.
    let local2 = da_local.length_squared().min(db_local.length_squared());
    let k_floor = if local2 > 0.0 {
        8.0 * tol.linear / local2
    } else {
        0.0
    };
    let h = ha.min(hb);
    let a_floor = 2.0 * tol.linear / (h * h);
    let largest = |x: DVec3, y: DVec3| x.length_squared().max(y.length_squared()).sqrt();
    let moderate = |x: f64| (1e-300..=1e300).contains(&x);
    let (kdiff, g2, c2) =
        if a2 == DVec3::ZERO && b2 == DVec3::ZERO && moderate(sa2) && moderate(sb2) {
            // Both second derivatives vanish (lines) and the speeds are moderate: the curvature
            // vectors and their difference are zero, and the tests below reduce to these (the
            // same values).
            let zero = tol.angular * 0.0;
            (
                0.0,
                g1 && 0.0 <= zero + k_floor,
                c1 && 0.0 <= zero + a_floor,
            )
        } else {
            let (ka, kb) = (curvature_vector(da, aa), curvature_vector(db, ab));
            let kdiff = (ka - kb).length();
            let g2 = g1 && kdiff <= tol.angular * largest(ka, kb) + k_floor;
            let c2 = c1 && (aa - ab).length() <= tol.angular * largest(aa, ab) + a_floor;
            (kdiff, g2, c2)
        };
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
        index,
        incoming,
        outgoing,
        position: (pa + pb) * 0.5,
        gap,
        angle_deg: angle.to_degrees(),
        speed_ratio: (qb2 / qa2).sqrt(),
        curvature_difference: kdiff,
        continuity,
        c1,
        g2,
        c2,
    }
}

/// The point, first and second derivative of a segment at an end, in closed form for lines
/// and Bezier curves (`n (P1 - P0)` and `n (n - 1) (P2 - 2 P1 + P0)` at the start, mirrored
/// at the end), without the allocations of general evaluation; other segments evaluate.
#[inline]
fn end_jet(s: &Segment, at_end: bool) -> (DVec3, DVec3, DVec3) {
    let bezier = |p: &[DVec3]| {
        let n = p.len() - 1;
        let q = |i: usize| if at_end { p[n - i] } else { p[i] };
        let nf = n as f64;
        let d1 = (q(1) - q(0)) * if at_end { -nf } else { nf };
        let d2 = if n >= 2 {
            (q(2) - q(1) * 2.0 + q(0)) * (nf * (nf - 1.0))
        } else {
            DVec3::ZERO
        };
        (q(0), d1, d2)
    };
    match s {
        Segment::Line(p) => bezier(p),
        Segment::Bezier(b) if b.points().len() >= 2 => bezier(b.points()),
        _ => {
            let t = if at_end { 1.0 } else { 0.0 };
            let p = if at_end { s.end() } else { s.start() };
            (p, s.eval_derivative(t), s.eval_second_derivative(t))
        }
    }
}

/// Classifies every joint of a subpath, the closing joint of a closed one included, with
/// derivatives taken with respect to the global parameter (the knots).
pub fn analyze(sub: &Subpath, tol: &Tolerances) -> Vec<JointReport> {
    joint_reports(sub, tol).collect()
}

/// The reports of [`analyze`] one at a time, as they are computed: for callers that
/// summarize or write them out and need not hold them all (a subpath of 10^6 joints has
/// 88 MB of reports).
pub fn joint_reports<'a>(
    sub: &'a Subpath,
    tol: &'a Tolerances,
) -> impl Iterator<Item = JointReport> + 'a {
    sub.joints().enumerate().map(move |(index, (i, j))| {
        report(
            &sub.segments[i],
            sub.knot_interval(i),
            &sub.segments[j],
            sub.knot_interval(j),
            tol,
            [index, i, j],
        )
    })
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

/// Whether a joint is an intentional corner at `corner_angle_deg`: its tangents turn by
/// more than that many degrees. [`enforce()`] keeps such joints as they are and `batten
/// inspect --require` does not count them; both use this rule. A joint without a tangent
/// direction on one side (`angle_deg` NaN: a segment that is a single point) is not a corner.
pub fn is_corner(joint: &JointReport, corner_angle_deg: f64) -> bool {
    joint.angle_deg > corner_angle_deg
}
