//! Layer 4: the interchange model that every format reader produces and every writer takes.
//!
//! A [`Path`] is a named list of [`Subpath`]s; a subpath is a chain of [`Segment`]s, open
//! or closed, with optional knot values at its joints (a global parameter or a time, as OBJ
//! `parm` and glTF key times carry). The model is 3D (`DVec3`): 2D formats read with
//! `z = 0` and write back exactly.

use crate::bezier::{Bezier, RationalBezier};
use crate::bspline::BSpline;
use crate::error::{Error, Result, check_knots, check_points};
use crate::vector::{DVec3, Homogeneous, Vector};
use glam::DAffine3;

/// An elliptical arc in any plane, in centre parameterization:
/// `P(t) = center + u cos(theta) + v sin(theta)`, `theta = start + sweep * t`, `t` in [0, 1].
///
/// `u` and `v` are conjugate semi-diameters (for an SVG arc: the rotated x and y radii).
/// This form is exact under every affine transform, which maps `u` and `v` to conjugate
/// semi-diameters of the image ellipse.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Arc {
    /// The centre of the ellipse.
    pub center: DVec3,
    /// The semi-diameter at `theta = 0`.
    pub u: DVec3,
    /// The semi-diameter at `theta = pi / 2`.
    pub v: DVec3,
    /// The start angle in radians.
    pub start: f64,
    /// The signed sweep in radians (positive: from `u` towards `v`).
    pub sweep: f64,
}

/// The point at `t = 1/2` of the rational quadratic with control points `p` and weights
/// `w`: `(w0 p0 + 2 w1 p1 + w2 p2) / (w0 + 2 w1 + w2)`.
fn conic_middle(p: [DVec3; 3], w: [f64; 3]) -> DVec3 {
    (p[0] * w[0] + p[1] * (2.0 * w[1]) + p[2] * w[2]) / (w[0] + 2.0 * w[1] + w[2])
}

impl Arc {
    /// An arc in the XY plane from its centre, radii, x-axis rotation (radians), start angle
    /// and sweep, the parameters SVG's implementation notes call `cx, cy, rx, ry, phi,
    /// theta1, delta_theta`. Fails on non-finite values, and on a sweep whose end angle
    /// `start + sweep` is not finite (both near `f64::MAX`: the arc's end would be NaN).
    pub fn in_xy(
        center: [f64; 2],
        radii: [f64; 2],
        rotation: f64,
        start: f64,
        sweep: f64,
    ) -> Result<Arc> {
        let values = [
            center[0], center[1], radii[0], radii[1], rotation, start, sweep,
        ];
        if let Some(index) = values.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                what: "arc parameter",
                index,
            });
        }
        if !(start + sweep).is_finite() {
            return Err(Error::BadParameter {
                name: "sweep",
                value: sweep,
                expected: "an end angle start + sweep that is finite",
            });
        }
        let (s, c) = rotation.sin_cos();
        Ok(Arc {
            center: DVec3::new(center[0], center[1], 0.0),
            u: DVec3::new(c, s, 0.0) * radii[0],
            v: DVec3::new(-s, c, 0.0) * radii[1],
            start,
            sweep,
        })
    }

    /// The arc of an SVG `A` command from `from` to `to`, converted from endpoint to centre
    /// parameterization as the SVG implementation notes prescribe (SVG 1.1 appendix F.6.5),
    /// with out-of-range radii scaled up (F.6.6). `rotation` is in degrees. Returns `None`
    /// when the arc is not drawn as an arc: equal end points (no segment at all) or a zero
    /// radius (a straight line), or non-finite input; also (a straight line) when the radii
    /// are so large against the chord that the centre form cannot reproduce the end points
    /// to 1e-6 of the chord in f64.
    pub fn from_svg_endpoint(
        from: [f64; 2],
        radii: [f64; 2],
        rotation: f64,
        large_arc: bool,
        sweep: bool,
        to: [f64; 2],
    ) -> Option<Arc> {
        let (mut rx, mut ry) = (radii[0].abs(), radii[1].abs());
        let all = [from[0], from[1], to[0], to[1], rx, ry, rotation];
        if from == to || rx == 0.0 || ry == 0.0 || all.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let (sin, cos) = (rotation.rem_euclid(360.0)).to_radians().sin_cos();
        let (hx, hy) = ((from[0] - to[0]) / 2.0, (from[1] - to[1]) / 2.0);
        let x1 = cos * hx + sin * hy;
        let y1 = -sin * hx + cos * hy;
        let lambda = (x1 * x1) / (rx * rx) + (y1 * y1) / (ry * ry);
        if lambda > 1.0 {
            let s = lambda.sqrt();
            rx *= s;
            ry *= s;
        }
        let num = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1;
        let den = rx * rx * y1 * y1 + ry * ry * x1 * x1;
        let mut coef = (num / den).max(0.0).sqrt();
        if large_arc == sweep {
            coef = -coef;
        }
        let cx1 = coef * rx * y1 / ry;
        let cy1 = -coef * ry * x1 / rx;
        let cx = cos * cx1 - sin * cy1 + (from[0] + to[0]) / 2.0;
        let cy = sin * cx1 + cos * cy1 + (from[1] + to[1]) / 2.0;
        let angle =
            |ux: f64, uy: f64, vx: f64, vy: f64| (ux * vy - uy * vx).atan2(ux * vx + uy * vy);
        let (ux, uy) = ((x1 - cx1) / rx, (y1 - cy1) / ry);
        let (vx, vy) = ((-x1 - cx1) / rx, (-y1 - cy1) / ry);
        let start = angle(1.0, 0.0, ux, uy);
        let mut delta = angle(ux, uy, vx, vy);
        let tau = std::f64::consts::TAU;
        if !sweep && delta > 0.0 {
            delta -= tau;
        } else if sweep && delta < 0.0 {
            delta += tau;
        }
        let arc = Arc {
            center: DVec3::new(cx, cy, 0.0),
            u: DVec3::new(cos, sin, 0.0) * rx,
            v: DVec3::new(-sin, cos, 0.0) * ry,
            start,
            sweep: delta,
        };
        // Radii many orders of magnitude beyond the chord put the centre so far away that
        // f64 cannot bring the end points back from it: such an arc is, to the precision
        // of its end points, the straight line between them (its sagitta is below 1e-10 of
        // the chord when the end points are off by 1e-6 of it).
        let chord = ((from[0] - to[0]).powi(2) + (from[1] - to[1]).powi(2)).sqrt();
        let off = |p: DVec3, q: [f64; 2]| (p.x - q[0]).abs().max((p.y - q[1]).abs());
        if off(arc.eval(0.0), from).max(off(arc.eval(1.0), to)) > 1e-6 * chord {
            return None;
        }
        Some(arc)
    }

    /// The arc in SVG endpoint form, for an arc in a plane parallel to XY: radii and x-axis
    /// rotation (degrees) of its principal axes, and the large-arc and sweep flags. `None`
    /// when the arc does not lie in such a plane or is degenerate.
    pub fn to_svg_endpoint(&self) -> Option<([f64; 2], f64, bool, bool)> {
        if self.u.z != 0.0 || self.v.z != 0.0 || self.center.z.is_nan() {
            return None;
        }
        // Principal semi-axes of P = c + u cos t + v sin t: the singular values of [u v].
        let (a, b, c) = (
            self.u.length_squared(),
            self.u.dot(self.v),
            self.v.length_squared(),
        );
        let mean = (a + c) / 2.0;
        let d = (((a - c) / 2.0).powi(2) + b * b).sqrt();
        let (s1, s2) = ((mean + d).sqrt(), (mean - d).max(0.0).sqrt());
        if !(s2 > 0.0) {
            return None;
        }
        // Angle t0 at which |P - c| is largest: tan(2 t0) = 2b / (a - c).
        let t0 = 0.5 * (2.0 * b).atan2(a - c);
        let major = self.u * t0.cos() + self.v * t0.sin();
        let rotation = major.y.atan2(major.x).to_degrees();
        let orientation = self.u.x * self.v.y - self.u.y * self.v.x;
        let sweep = (self.sweep > 0.0) == (orientation > 0.0);
        let large = self.sweep.abs() > std::f64::consts::PI;
        Some(([s1, s2], rotation, large, sweep))
    }

    /// The same arc as exact rational quadratic Bezier pieces, each sweeping at most 90
    /// degrees: end points on the arc, the middle control point where the end tangents meet,
    /// with weight `cos(step / 2)`. Empty for a zero sweep.
    pub fn to_rational(&self) -> Vec<RationalBezier<DVec3>> {
        let n = (self.sweep.abs() / std::f64::consts::FRAC_PI_2)
            .ceil()
            .max(1.0) as usize;
        if self.sweep == 0.0 || !self.sweep.is_finite() {
            return Vec::new();
        }
        let step = self.sweep / n as f64;
        let w = (step / 2.0).cos();
        (0..n)
            .filter_map(|k| {
                let (t0, t1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
                let mid = self.start + step * (k as f64 + 0.5);
                let (s, c) = mid.sin_cos();
                let apex = self.center + (self.u * c + self.v * s) / w;
                let p0 = if k == 0 {
                    self.eval(0.0)
                } else {
                    self.eval(t0)
                };
                let p2 = if k + 1 == n {
                    self.eval(1.0)
                } else {
                    self.eval(t1)
                };
                RationalBezier::new(&[p0, apex, p2], &[1.0, w, 1.0]).ok()
            })
            .collect()
    }

    /// The elliptic (or circular) arc that a rational quadratic Bezier curve traces, when it
    /// is one: weights `(w0, w1, w2)` with `w1 / sqrt(w0 w2) < 1` (an ellipse; `= 1` is a
    /// parabola, `> 1` a hyperbola) and control points not collinear. `None` otherwise.
    ///
    /// In standard form (end weights 1, middle weight `w`) the curve is the affine image of a
    /// circular arc of sweep `2 acos(w)`, so with `M = (P0 + P2) / 2` the centre is
    /// `C = (M - w^2 P1) / (1 - w^2)`, `u = P0 - C`, and `v` follows from
    /// `P2 = C + u cos(s) + v sin(s)`. Exact up to rounding; the parameterization is not
    /// kept (an arc's angle is not the rational curve's parameter), only the point set and
    /// its direction.
    pub fn from_rational(r: &RationalBezier<DVec3>) -> Option<Arc> {
        if r.degree() != 2 {
            return None;
        }
        let h = r.homogeneous().points();
        let p = [0, 1, 2].map(|i| DVec3::project(h[i]));
        Arc::from_conic(p, [0, 1, 2].map(|i| DVec3::weight_of(h[i])))
    }

    /// The arc of the rational quadratic with control points `p` and weights `w` (see
    /// [`Arc::from_rational`]), without building the curve.
    pub(crate) fn from_conic(p: [DVec3; 3], w: [f64; 3]) -> Option<Arc> {
        let wm = w[1] / (w[0] * w[2]).sqrt();
        if !(wm > 0.0 && wm < 1.0) {
            return None;
        }
        let m = (p[0] + p[2]) * 0.5;
        let w2 = wm * wm;
        let center = (m - p[1] * w2) / (1.0 - w2);
        let sweep = 2.0 * wm.acos();
        let u = p[0] - center;
        let v = (p[2] - center - u * sweep.cos()) / sweep.sin();
        let arc = Arc {
            center,
            u,
            v,
            start: 0.0,
            sweep,
        };
        let ok = [center, u, v].iter().all(|x| x.is_finite())
            && u.cross(v).length() > 0.0
            && arc.eval(0.5).distance(conic_middle(p, w))
                <= 1e-9 * (p[0].abs().max(p[1].abs()).max(p[2].abs()).max_element()).max(1e-300);
        ok.then_some(arc)
    }

    fn angle(&self, t: f64) -> f64 {
        self.start + self.sweep * t
    }

    /// The point at `t`.
    pub fn eval(&self, t: f64) -> DVec3 {
        let (s, c) = self.angle(t).sin_cos();
        self.center + self.u * c + self.v * s
    }

    /// The derivative with respect to `t`.
    pub fn eval_derivative(&self, t: f64) -> DVec3 {
        let (s, c) = self.angle(t).sin_cos();
        (self.v * c - self.u * s) * self.sweep
    }

    /// The second derivative with respect to `t`.
    pub fn eval_second_derivative(&self, t: f64) -> DVec3 {
        let (s, c) = self.angle(t).sin_cos();
        (self.u * c + self.v * s) * (-self.sweep * self.sweep)
    }
}

/// One piece of a subpath, parameterized over [0, 1].
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum Segment {
    /// A straight line from the first point to the second.
    Line([DVec3; 2]),
    /// A Bezier curve of any degree.
    Bezier(Bezier<DVec3>),
    /// A rational Bezier curve (weights), e.g. an exact conic.
    Rational(RationalBezier<DVec3>),
    /// An elliptical arc.
    Arc(Arc),
    /// A B-spline or NURBS curve kept as the file gave it (degree, knots, weights, control
    /// points); the segment's parameter `t` in [0, 1] runs linearly over the spline's
    /// domain. Algorithms that need Bezier form use [`Segment::pieces`].
    BSpline(BSpline<DVec3>),
}

impl Segment {
    /// A Bezier segment from control points (checked, see [`Bezier::new`]).
    pub fn bezier(points: Vec<DVec3>) -> Result<Segment> {
        Ok(Segment::Bezier(Bezier::new(points)?))
    }

    /// A line segment (checked for finite end points).
    pub fn line(from: DVec3, to: DVec3) -> Result<Segment> {
        check_points("line end point", &[from, to], 2)?;
        Ok(Segment::Line([from, to]))
    }

    /// `P(0)`.
    pub fn start(&self) -> DVec3 {
        self.eval(0.0)
    }

    /// `P(1)`.
    pub fn end(&self) -> DVec3 {
        self.eval(1.0)
    }

    /// The point at `t` (exact end points for lines and Bezier curves).
    pub fn eval(&self, t: f64) -> DVec3 {
        match self {
            Segment::Line([a, b]) => a.lerp_to(*b, t),
            Segment::Bezier(b) => b.eval(t),
            Segment::Rational(r) => r.eval(t),
            Segment::Arc(a) => a.eval(t),
            Segment::BSpline(b) => b.eval(spline_parameter(b, t)),
        }
    }

    /// The first derivative with respect to the segment's own parameter.
    pub fn eval_derivative(&self, t: f64) -> DVec3 {
        match self {
            Segment::Line([a, b]) => *b - *a,
            Segment::Bezier(b) => b.eval_derivative(t),
            Segment::Rational(r) => r.eval_derivative(t),
            Segment::Arc(a) => a.eval_derivative(t),
            Segment::BSpline(b) => {
                let (lo, hi) = b.domain();
                b.eval_derivative(spline_parameter(b, t)) * (hi - lo)
            }
        }
    }

    /// The second derivative with respect to the segment's own parameter (for rational
    /// curves by the quotient rule on the homogeneous derivatives).
    pub fn eval_second_derivative(&self, t: f64) -> DVec3 {
        match self {
            Segment::Line(_) => DVec3::ZERO,
            Segment::Bezier(b) => b.derivative().eval_derivative(t),
            Segment::Rational(r) => r.eval_second_derivative(t),
            Segment::Arc(a) => a.eval_second_derivative(t),
            Segment::BSpline(b) => {
                let (lo, hi) = b.domain();
                b.derivatives(spline_parameter(b, t), 2)[2] * ((hi - lo) * (hi - lo))
            }
        }
    }

    /// The control points of a polynomial or rational segment, or the end points of a line;
    /// `None` for an arc. For a B-spline these are its Bezier pieces' control points in
    /// order (the first and last are the curve's end points); its own control polygon is
    /// [`BSpline::points`].
    pub fn control_points(&self) -> Option<Vec<DVec3>> {
        match self {
            Segment::Line(p) => Some(p.to_vec()),
            Segment::Bezier(b) => Some(b.points().to_vec()),
            Segment::Rational(r) => Some(r.points()),
            Segment::Arc(_) => None,
            Segment::BSpline(b) => {
                let mut out = Vec::new();
                for (i, piece) in b.rational_pieces().iter().enumerate() {
                    let pts = piece.points();
                    out.extend_from_slice(if i == 0 { &pts } else { &pts[1..] });
                }
                Some(out)
            }
        }
    }

    /// The segment as segments without B-splines: a B-spline becomes its Bezier pieces
    /// (rational pieces for a NURBS curve), one per non-empty knot span in order, meeting at
    /// the parameters of [`Segment::piece_parameters`]; every other kind is itself.
    pub fn pieces(&self) -> Vec<Segment> {
        match self {
            Segment::BSpline(b) if b.is_rational() => b
                .rational_pieces()
                .into_iter()
                .map(Segment::Rational)
                .collect(),
            Segment::BSpline(b) => b.bezier_pieces().into_iter().map(Segment::Bezier).collect(),
            other => vec![other.clone()],
        }
    }

    /// The segment parameters (in [0, 1]) at which the pieces of [`Segment::pieces`] meet,
    /// both ends included: `[0, 1]` for every kind but a B-spline.
    pub fn piece_parameters(&self) -> Vec<f64> {
        match self {
            Segment::BSpline(b) => {
                let (lo, hi) = b.domain();
                let n = b.breakpoints();
                let last = n.len() - 1;
                n.iter()
                    .enumerate()
                    .map(|(i, u)| match i {
                        0 => 0.0,
                        i if i == last => 1.0,
                        _ => (u - lo) / (hi - lo),
                    })
                    .collect()
            }
            _ => vec![0.0, 1.0],
        }
    }

    /// The unit tangent direction at the start (`at_end = false`) or the end, pointing
    /// along the direction of travel. Where the derivative vanishes (a handle on its end
    /// point), the direction to the first control point that differs from the end point is
    /// used, as for the limit of the tangent. `None` for a segment that is a single point.
    pub fn tangent_direction(&self, at_end: bool, tol: f64) -> Option<DVec3> {
        let t = if at_end { 1.0 } else { 0.0 };
        let d = self.eval_derivative(t);
        if d.length() > tol {
            return Some(d.normalize());
        }
        let pts = self.control_points()?;
        let (end, others): (DVec3, Box<dyn Iterator<Item = &DVec3>>) = if at_end {
            (pts[pts.len() - 1], Box::new(pts.iter().rev().skip(1)))
        } else {
            (pts[0], Box::new(pts.iter().skip(1)))
        };
        others
            .map(|p| *p - end)
            .find(|d| d.length() > tol)
            .map(|d| {
                if at_end {
                    -d.normalize()
                } else {
                    d.normalize()
                }
            })
    }

    /// Whether [`Segment::move_end`] can move this segment's ends: lines, Bezier curves and
    /// clamped B-splines can; arcs, rational segments and unclamped B-splines are rigid.
    pub fn end_is_movable(&self) -> bool {
        match self {
            Segment::Line(_) | Segment::Bezier(_) => true,
            Segment::BSpline(b) => b.is_clamped(),
            Segment::Rational(_) | Segment::Arc(_) => false,
        }
    }

    /// Moves the start (`at_end = false`) or the end to `to`, moving the neighbouring
    /// control point by the same offset so that the tangent direction is kept. Rigid
    /// segments (see [`Segment::end_is_movable`]) stay as they are; returns whether the
    /// segment moved.
    pub fn move_end(&mut self, at_end: bool, to: DVec3) -> bool {
        let shift = |pts: &mut [DVec3]| {
            let n = pts.len();
            let e = if at_end { n - 1 } else { 0 };
            let delta = to - pts[e];
            pts[e] = to;
            if n > 2 {
                pts[if at_end { n - 2 } else { 1 }] += delta;
            }
        };
        match self {
            Segment::Line(p) => p[usize::from(at_end)] = to,
            Segment::Bezier(b) => shift(b.points_mut()),
            Segment::BSpline(b) if b.is_clamped() => shift(b.points_mut()),
            _ => return false,
        }
        true
    }

    /// The segment traversed backwards.
    #[must_use]
    pub fn reversed(&self) -> Segment {
        match self {
            Segment::Line([a, b]) => Segment::Line([*b, *a]),
            Segment::Bezier(b) => Segment::Bezier(b.reversed()),
            Segment::Rational(r) => Segment::Rational(r.reversed()),
            Segment::Arc(a) => Segment::Arc(Arc {
                start: a.start + a.sweep,
                sweep: -a.sweep,
                ..*a
            }),
            Segment::BSpline(b) => Segment::BSpline(b.reversed()),
        }
    }

    /// The segment under an affine transform (exact for every kind: Bezier and rational
    /// curves are affine invariant, arcs keep conjugate semi-diameters).
    #[must_use]
    pub fn transformed(&self, m: &DAffine3) -> Segment {
        let p = |v: &DVec3| m.transform_point3(*v);
        match self {
            Segment::Line([a, b]) => Segment::Line([p(a), p(b)]),
            Segment::Bezier(b) => Segment::Bezier(b.map_points(p)),
            Segment::Rational(r) => Segment::Rational(r.map_points(p)),
            Segment::Arc(a) => Segment::Arc(Arc {
                center: p(&a.center),
                u: m.transform_vector3(a.u),
                v: m.transform_vector3(a.v),
                ..*a
            }),
            Segment::BSpline(b) => Segment::BSpline(b.map_points(p)),
        }
    }
}

/// The B-spline parameter for the segment parameter `t` (exact at the ends).
fn spline_parameter(b: &BSpline<DVec3>, t: f64) -> f64 {
    let (lo, hi) = b.domain();
    if t == 1.0 { hi } else { lo + (hi - lo) * t }
}

/// A chain of segments, open or closed, with optional knots at the joints.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Subpath {
    /// The segments, each starting where the previous one ends (within the drawing's
    /// tolerance: [`crate::continuity`] measures the gaps).
    pub segments: Vec<Segment>,
    /// True when the end of the last segment joins the start of the first. Readers add an
    /// explicit closing line where a format closes with a straight gap (SVG `Z`).
    pub closed: bool,
    /// Knot values: `segments.len() + 1` strictly increasing numbers, segment `i` running
    /// over `[knots[i], knots[i + 1]]` of a global parameter or time. `None`: one unit of
    /// parameter per segment. Private, because they must match the segments: knots left
    /// behind by a change to the segments (a push, a removal) are ignored, see
    /// [`Subpath::knots`].
    knots: Option<Vec<f64>>,
}

impl Subpath {
    /// A subpath with one unit of parameter per segment.
    pub fn new(segments: Vec<Segment>, closed: bool) -> Subpath {
        Subpath {
            segments,
            closed,
            knots: None,
        }
    }

    /// A subpath with knot values; fails unless there are `segments.len() + 1` finite,
    /// strictly increasing knots.
    pub fn with_knots(segments: Vec<Segment>, closed: bool, knots: Vec<f64>) -> Result<Subpath> {
        check_knots(&knots, segments.len() + 1)?;
        Ok(Subpath {
            segments,
            closed,
            knots: Some(knots),
        })
    }

    /// The vertices of a polyline: every segment is a [`Segment::Line`] (and there is at
    /// least one); `None` otherwise. The first segment's start, then every segment's end.
    pub fn polyline_points(&self) -> Option<Vec<DVec3>> {
        let first = self.segments.first()?;
        if !self.segments.iter().all(|s| matches!(s, Segment::Line(_))) {
            return None;
        }
        let mut pts = Vec::with_capacity(self.segments.len() + 1);
        pts.push(first.start());
        pts.extend(self.segments.iter().map(Segment::end));
        Some(pts)
    }

    /// The knots, if any were given and they still match the segments (one more knot
    /// than segments). Knots that no longer match, because segments were pushed or
    /// removed through the public `segments` field since they were set, are not returned:
    /// the subpath then has one unit of parameter per segment, never a knot vector shifted
    /// against its segments.
    pub fn knots(&self) -> Option<&[f64]> {
        self.knots
            .as_deref()
            .filter(|k| k.len() == self.segments.len() + 1)
    }

    /// Replaces the knots (checked as in [`Subpath::with_knots`]); `None` removes them.
    pub fn set_knots(&mut self, knots: Option<Vec<f64>>) -> Result<()> {
        if let Some(k) = &knots {
            check_knots(k, self.segments.len() + 1)?;
        }
        self.knots = knots;
        Ok(())
    }

    /// The parameter length of segment `i`: `knots[i + 1] - knots[i]`, or 1 without knots.
    pub fn knot_interval(&self, i: usize) -> f64 {
        match self.knots() {
            Some(k) if i + 1 < k.len() => k[i + 1] - k[i],
            _ => 1.0,
        }
    }

    /// The joints as pairs `(incoming segment, outgoing segment)`: `(i, i + 1)` between
    /// neighbours, and for a closed subpath the closing joint `(n - 1, 0)` last.
    pub fn joints(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let n = self.segments.len();
        let closing = (self.closed && n > 0).then_some((n - 1, 0));
        (0..n.saturating_sub(1)).map(|i| (i, i + 1)).chain(closing)
    }

    /// The subpath traversed backwards (segments reversed and in reverse order; knots
    /// mirrored so that intervals keep their lengths).
    #[must_use]
    pub fn reversed(&self) -> Subpath {
        let segments = self.segments.iter().rev().map(Segment::reversed).collect();
        let knots = self.knots().map(|k| {
            let (a, b) = (k[0], k[k.len() - 1]);
            k.iter().rev().map(|x| a + b - x).collect()
        });
        Subpath {
            segments,
            closed: self.closed,
            knots,
        }
    }

    /// The subpath under an affine transform.
    #[must_use]
    pub fn transformed(&self, m: &DAffine3) -> Subpath {
        Subpath {
            segments: self.segments.iter().map(|s| s.transformed(m)).collect(),
            closed: self.closed,
            knots: self.knots.clone(),
        }
    }
}

/// How a curve was represented where it came from, so that a writer can give it back in
/// the same form. The geometry itself is always in the subpaths.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum CurveKind {
    /// Straight lines between points.
    Polyline,
    /// Bezier segments.
    Bezier,
    /// A Catmull-Rom (OBJ `cardinal`) control sequence.
    CatmullRom,
    /// Monomial (OBJ `taylor`) coefficients.
    Taylor,
    /// A basis matrix in OBJ layout (`(n + 1)^2` entries, row = control point, column =
    /// power of `t` ascending) with its step.
    BasisMatrix {
        /// The matrix entries, column index fastest.
        matrix: Vec<f64>,
        /// How many control points each segment advances.
        step: usize,
    },
    /// A B-spline or NURBS curve (its degree, knots and weights are in the
    /// [`Segment::BSpline`] segments themselves).
    BSpline,
    /// Hermite segments (values and tangents), as glTF CUBICSPLINE samplers carry them.
    Hermite,
}

/// The original representation of a path's curve: its kind, degree and whether it was
/// rational.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CurveSource {
    /// The kind.
    pub kind: CurveKind,
    /// The polynomial degree.
    pub degree: usize,
    /// True for rational curves (weights).
    pub rational: bool,
}

/// A named curve with its subpaths and free-form metadata, as read from a file.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Path {
    /// The name: an SVG id, an OBJ object or group name, a glTF node name.
    pub name: Option<String>,
    /// The subpaths.
    pub subpaths: Vec<Subpath>,
    /// Free-form key/value pairs that writers may keep (e.g. an OBJ group, an SVG class).
    pub metadata: Vec<(String, String)>,
    /// How the curve was represented in its source file, when a reader knows.
    pub source: Option<CurveSource>,
}

impl Path {
    /// An unnamed path with the given subpaths.
    pub fn new(subpaths: Vec<Subpath>) -> Path {
        Path {
            subpaths,
            ..Path::default()
        }
    }

    /// Every segment of every subpath, in order.
    pub fn segments(&self) -> impl Iterator<Item = &Segment> {
        self.subpaths.iter().flat_map(|s| s.segments.iter())
    }

    /// The path under an affine transform.
    #[must_use]
    pub fn transformed(&self, m: &DAffine3) -> Path {
        Path {
            subpaths: self.subpaths.iter().map(|s| s.transformed(m)).collect(),
            ..self.clone()
        }
    }

    /// The path traversed backwards: subpaths in reverse order, each reversed.
    #[must_use]
    pub fn reversed(&self) -> Path {
        Path {
            subpaths: self.subpaths.iter().rev().map(Subpath::reversed).collect(),
            ..self.clone()
        }
    }
}
