//! Layer 4: piecewise cubic splines. Construction through points (Catmull-Rom with any
//! parameterization, cardinal, Kochanek-Bartels, Hermite, natural C2 cubic) and exact
//! conversion between spline representations (Catmull-Rom control sequence, Bezier spline,
//! Hermite spline, uniform B-spline), non-uniform knots included.
//!
//! Every construction ends in a [`BezierSpline`]: `3k + 1` control points for `k` cubic
//! segments, with `k + 1` knots. Tangents are derivatives with respect to the global
//! parameter (the knots), so a spline with uneven knot spacing is C1 in that parameter.
//!
//! **Parameterization.** Chord-length and centripetal knots depend on the distances
//! between points, and distances are not affine invariant: scaling a drawing unevenly, or
//! shearing it, changes the knots and so the shape of the curve (as the lecture warns).
//! Uniform knots are affine invariant. Centripetal knots (`alpha = 1/2`) are the ones that
//! never give cusps or self-intersections inside a segment (Yuksel, Schaefer and Keyser,
//! "Parameterization and applications of Catmull-Rom curves", Computer-Aided Design 43(7),
//! 2011).
//!
//! **Repeated points.** A zero chord would give a zero knot interval and a division by
//! zero. Such intervals are replaced by the smallest positive interval of the sequence (or
//! by 1 when every point coincides), so the spline stays finite and passes through the
//! repeated point, with a short constant-speed-zero piece there.

use crate::basis::{Basis, Conversion, Tension};
use crate::bezier::CubicBez;
use crate::error::{Error, Result, check_knots, check_points};
use crate::linalg;
use crate::path::{Segment, Subpath};
use crate::vector::{DVec3, Vector};

/// How knots are spaced from the distances between consecutive points: interval
/// `|P_(i+1) - P_i|^alpha`.
///
/// Only [`Parameterization::Uniform`] is affine invariant: chord-length and centripetal
/// knots change when the points are scaled unevenly or sheared, and the curve's shape
/// changes with them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Parameterization {
    /// `alpha = 0`: every interval 1 (affine invariant).
    Uniform,
    /// `alpha = 1/2`: no cusps or self-intersections inside a segment.
    Centripetal,
    /// `alpha = 1`: intervals equal to the chord lengths.
    ChordLength,
    /// Any `alpha` in [0, 1].
    Alpha(f64),
}

impl Parameterization {
    /// The exponent `alpha`.
    pub fn alpha(&self) -> f64 {
        match self {
            Parameterization::Uniform => 0.0,
            Parameterization::Centripetal => 0.5,
            Parameterization::ChordLength => 1.0,
            Parameterization::Alpha(a) => *a,
        }
    }

    fn check(&self) -> Result<f64> {
        let a = self.alpha();
        if (0.0..=1.0).contains(&a) {
            Ok(a)
        } else {
            Err(Error::BadParameter {
                name: "alpha",
                value: a,
                expected: "a number in [0, 1]",
            })
        }
    }

    /// The knot intervals between consecutive points (and, when `closed`, from the last
    /// point back to the first). Zero chords are handled as the module docs say.
    pub fn intervals<V: Vector>(&self, points: &[V], closed: bool) -> Result<Vec<f64>> {
        let alpha = self.check()?;
        check_points("spline point", points, 1)?;
        let n = points.len();
        let count = if closed { n } else { n - 1 };
        let mut h: Vec<f64> = (0..count)
            .map(|i| {
                if alpha == 0.0 {
                    1.0
                } else {
                    points[(i + 1) % n].distance(points[i]).powf(alpha)
                }
            })
            .collect();
        let smallest = h
            .iter()
            .copied()
            .filter(|x| *x > 0.0 && x.is_finite())
            .fold(f64::INFINITY, f64::min);
        let fallback = if smallest.is_finite() { smallest } else { 1.0 };
        for x in &mut h {
            if !(*x > 0.0 && x.is_finite()) {
                *x = fallback;
            }
        }
        Ok(h)
    }

    /// Knots `t_0 = 0, t_(i+1) = t_i + interval_i` for an open sequence of points.
    pub fn knots<V: Vector>(&self, points: &[V]) -> Result<Vec<f64>> {
        Ok(cumulative(&self.intervals(points, false)?))
    }
}

fn cumulative(h: &[f64]) -> Vec<f64> {
    let mut t = Vec::with_capacity(h.len() + 1);
    let mut acc = 0.0;
    t.push(acc);
    for x in h {
        acc += x;
        t.push(acc);
    }
    t
}

/// A C0 chain of `k` cubic Bezier segments: `3k + 1` control points (segment `i` is
/// `points[3i..=3i + 3]`) and `k + 1` knots.
#[derive(Clone, Debug, PartialEq)]
pub struct BezierSpline<V> {
    points: Vec<V>,
    knots: Vec<f64>,
}

impl<V: Vector> BezierSpline<V> {
    /// A spline from `3k + 1` control points (k >= 1) and `k + 1` strictly increasing knots.
    pub fn new(points: Vec<V>, knots: Vec<f64>) -> Result<Self> {
        check_points("Bezier spline control point", &points, 4)?;
        if points.len() % 3 != 1 {
            return Err(Error::LengthMismatch {
                what: "Bezier spline control points (3k + 1)",
                expected: 3 * (points.len() / 3) + 1,
                found: points.len(),
            });
        }
        check_knots(&knots, points.len() / 3 + 1)?;
        Ok(BezierSpline { points, knots })
    }

    /// A spline with knots `0, 1, ..., k`.
    pub fn uniform(points: Vec<V>) -> Result<Self> {
        let k = points.len() / 3;
        Self::new(points, (0..=k).map(|i| i as f64).collect())
    }

    /// The control points.
    pub fn points(&self) -> &[V] {
        &self.points
    }

    /// The knots.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The number of cubic segments.
    pub fn segment_count(&self) -> usize {
        self.points.len() / 3
    }

    /// Segment `i` (`i < segment_count()`; `None` otherwise).
    pub fn segment(&self, i: usize) -> Option<CubicBez<V>> {
        let p = self.points.get(3 * i..3 * i + 4)?;
        Some(CubicBez::new(p[0], p[1], p[2], p[3]))
    }

    /// The segments in order.
    pub fn segments(&self) -> impl Iterator<Item = CubicBez<V>> + '_ {
        self.points
            .windows(4)
            .step_by(3)
            .map(|p| CubicBez::new(p[0], p[1], p[2], p[3]))
    }

    /// The knot interval of segment `i`.
    pub fn knot_interval(&self, i: usize) -> f64 {
        self.knots[i + 1] - self.knots[i]
    }

    /// The point at global parameter `t` (clamped to the knot range).
    pub fn eval(&self, t: f64) -> V {
        let (i, u) = self.locate(t);
        self.segment(i).map_or(V::ZERO, |s| s.eval(u))
    }

    /// The derivative with respect to the global parameter at `t`.
    pub fn eval_derivative(&self, t: f64) -> V {
        let (i, u) = self.locate(t);
        self.segment(i)
            .map_or(V::ZERO, |s| s.eval_derivative(u) / self.knot_interval(i))
    }

    /// The segment containing `t` and the local parameter in it.
    fn locate(&self, t: f64) -> (usize, f64) {
        let k = self.segment_count();
        let t = t.clamp(self.knots[0], self.knots[k]);
        let i = self.knots[1..k].partition_point(|x| *x <= t);
        (i, (t - self.knots[i]) / self.knot_interval(i))
    }

    /// The largest distance between corresponding control points, a bound on the distance
    /// between two splines with the same knots (convex hull property of the difference).
    pub fn max_control_distance(&self, other: &Self) -> f64 {
        self.points
            .iter()
            .zip(&other.points)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0, f64::max)
    }
}

impl BezierSpline<DVec3> {
    /// The spline as a subpath of cubic Bezier segments with its knots, marked closed or
    /// open as the caller says (a closed spline's last control point equals its first).
    pub fn to_subpath(&self, closed: bool) -> Subpath {
        let segments = self.segments().map(|c| Segment::Bezier(c.into())).collect();
        Subpath::with_knots(segments, closed, self.knots.clone())
            .unwrap_or_else(|_| unreachable!("knots checked at construction"))
    }
}

/// A Hermite spline: values with incoming and outgoing tangents (derivatives with respect
/// to the global parameter) at `n` knots; `n - 1` cubic segments.
#[derive(Clone, Debug, PartialEq)]
pub struct HermiteSpline<V> {
    values: Vec<V>,
    tangents_in: Vec<V>,
    tangents_out: Vec<V>,
    knots: Vec<f64>,
}

impl<V: Vector> HermiteSpline<V> {
    /// A spline from values, incoming and outgoing tangents and knots, all of length
    /// `n >= 2` (the first incoming and last outgoing tangent are kept but unused).
    pub fn new(
        values: Vec<V>,
        tangents_in: Vec<V>,
        tangents_out: Vec<V>,
        knots: Vec<f64>,
    ) -> Result<Self> {
        check_points("Hermite value", &values, 2)?;
        let n = values.len();
        for (what, t) in [
            ("incoming tangent", &tangents_in),
            ("outgoing tangent", &tangents_out),
        ] {
            if t.len() != n {
                return Err(Error::LengthMismatch {
                    what,
                    expected: n,
                    found: t.len(),
                });
            }
            check_points(what, t, n)?;
        }
        check_knots(&knots, n)?;
        Ok(HermiteSpline {
            values,
            tangents_in,
            tangents_out,
            knots,
        })
    }

    /// The values.
    pub fn values(&self) -> &[V] {
        &self.values
    }
    /// The incoming tangents.
    pub fn tangents_in(&self) -> &[V] {
        &self.tangents_in
    }
    /// The outgoing tangents.
    pub fn tangents_out(&self) -> &[V] {
        &self.tangents_out
    }
    /// The knots.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The Bezier spline: on `[t_i, t_(i+1)]` with `h = t_(i+1) - t_i`,
    /// `b1 = p_i + h out_i / 3` and `b2 = p_(i+1) - h in_(i+1) / 3`.
    pub fn to_bezier(&self) -> BezierSpline<V> {
        let n = self.values.len();
        let mut points = Vec::with_capacity(3 * (n - 1) + 1);
        for i in 0..n - 1 {
            let h = self.knots[i + 1] - self.knots[i];
            points.push(self.values[i]);
            points.push(self.values[i] + self.tangents_out[i] * (h / 3.0));
            points.push(self.values[i + 1] - self.tangents_in[i + 1] * (h / 3.0));
        }
        points.push(self.values[n - 1]);
        BezierSpline {
            points,
            knots: self.knots.clone(),
        }
    }

    /// The Hermite form of a Bezier spline: `out_i = 3 (b1 - b0) / h`,
    /// `in_(i+1) = 3 (b3 - b2) / h`. The first incoming tangent is set to the first outgoing
    /// one, the last outgoing to the last incoming.
    pub fn from_bezier(spline: &BezierSpline<V>) -> Self {
        let k = spline.segment_count();
        let mut values = Vec::with_capacity(k + 1);
        let mut tin = Vec::with_capacity(k + 1);
        let mut tout = Vec::with_capacity(k + 1);
        for (i, s) in spline.segments().enumerate() {
            let h = spline.knot_interval(i);
            let [b0, b1, b2, b3] = s.points;
            values.push(b0);
            tout.push((b1 - b0) * 3.0 / h);
            if i == 0 {
                tin.push(tout[0]);
            }
            tin.push((b3 - b2) * 3.0 / h);
        }
        values.push(spline.points[spline.points.len() - 1]);
        tout.push(tin[k]);
        HermiteSpline {
            values,
            tangents_in: tin,
            tangents_out: tout,
            knots: spline.knots.clone(),
        }
    }
}

/// The Catmull-Rom tangent at `p1` for knot intervals `h0` (from `p0`) and `h1` (to `p2`):
/// the derivative of the Barry-Goldman pyramid at `p1`,
/// `[h1^2 (p1 - p0) + h0^2 (p2 - p1)] / (h0 h1 (h0 + h1))`, which is `(p2 - p0) / (2h)` for
/// equal intervals.
pub fn catmull_rom_tangent<V: Vector>(p0: V, p1: V, p2: V, h0: f64, h1: f64) -> V {
    ((p1 - p0) * (h1 / h0) + (p2 - p1) * (h0 / h1)) / (h0 + h1)
}

/// How an open Catmull-Rom (or cardinal, Kochanek-Bartels) spline treats its end points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ends {
    /// The lecture's convention: the first and last points only steer the end tangents;
    /// `n` points give `n - 3` segments through `p_1 .. p_(n-2)`.
    Exclude,
    /// Phantom points `2 p_0 - p_1` and `2 p_(n-1) - p_(n-2)` are added, so the spline passes
    /// through every point: `n - 1` segments, with end tangents along the end chords.
    Reflect,
}

/// Whether a spline through points is open (with an end rule) or closed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Open, with the given end rule.
    Open(Ends),
    /// Closed: the last point joins the first, `n` points give `n` segments.
    Closed,
}

/// The points with their neighbours for a shape: returns the extended list, the index
/// range of points the spline passes through (inclusive start, exclusive end... as a
/// start index and a count of interpolated points), and whether the last interpolated
/// point repeats the first (closed).
fn extend<V: Vector>(points: &[V], shape: Shape) -> Result<(Vec<V>, usize)> {
    let n = points.len();
    match shape {
        Shape::Open(Ends::Exclude) => {
            check_points("spline point", points, 4)?;
            Ok((points.to_vec(), 1))
        }
        Shape::Open(Ends::Reflect) => {
            check_points("spline point", points, 2)?;
            let mut e = Vec::with_capacity(n + 2);
            e.push(points[0] * 2.0 - points[1]);
            e.extend_from_slice(points);
            e.push(points[n - 1] * 2.0 - points[n - 2]);
            Ok((e, 1))
        }
        Shape::Closed => {
            check_points("spline point", points, 3)?;
            let mut e = Vec::with_capacity(n + 3);
            e.push(points[n - 1]);
            e.extend_from_slice(points);
            e.push(points[0]);
            e.push(points[1]);
            Ok((e, 1))
        }
    }
}

/// A Catmull-Rom control sequence with one knot per control point. The spline runs from
/// `points[1]` to `points[n - 2]` (`n - 3` segments); the outer points steer the end
/// tangents. Tangents follow [`catmull_rom_tangent`], so uneven knots are allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct CatmullRom<V> {
    points: Vec<V>,
    knots: Vec<f64>,
}

impl<V: Vector> CatmullRom<V> {
    /// A control sequence of `n >= 4` points with knots from a parameterization.
    pub fn new(points: Vec<V>, param: Parameterization) -> Result<Self> {
        check_points("Catmull-Rom control point", &points, 4)?;
        let knots = param.knots(&points)?;
        Ok(CatmullRom { points, knots })
    }

    /// A control sequence with explicit knots (one per point, strictly increasing).
    pub fn with_knots(points: Vec<V>, knots: Vec<f64>) -> Result<Self> {
        check_points("Catmull-Rom control point", &points, 4)?;
        check_knots(&knots, points.len())?;
        Ok(CatmullRom { points, knots })
    }

    /// The control points.
    pub fn points(&self) -> &[V] {
        &self.points
    }

    /// The knots, one per control point.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The tangent at interior control point `i` (`1 <= i <= n - 2`).
    fn tangent(&self, i: usize) -> V {
        let (p, t) = (&self.points, &self.knots);
        catmull_rom_tangent(p[i - 1], p[i], p[i + 1], t[i] - t[i - 1], t[i + 1] - t[i])
    }

    /// The Hermite spline through `points[1..n-1]`, with knots `knots[1..n-1]`.
    pub fn to_hermite(&self) -> HermiteSpline<V> {
        let n = self.points.len();
        let tangents: Vec<V> = (1..n - 1).map(|i| self.tangent(i)).collect();
        HermiteSpline {
            values: self.points[1..n - 1].to_vec(),
            tangents_in: tangents.clone(),
            tangents_out: tangents,
            knots: self.knots[1..n - 1].to_vec(),
        }
    }

    /// The exact Bezier spline: `n - 3` segments with knots `knots[1..n-1]`. The Bezier
    /// form of [`to_hermite`](Self::to_hermite)'s spline, bit for bit, written straight
    /// into one array: each tangent computed once, no Hermite arrays in between.
    pub fn to_bezier(&self) -> BezierSpline<V> {
        let (p, t) = (&self.points, &self.knots);
        let n = p.len();
        let mut points = Vec::with_capacity(3 * (n - 3) + 1);
        let mut tangent = self.tangent(1);
        for i in 1..n - 2 {
            let next = self.tangent(i + 1);
            let h = t[i + 1] - t[i];
            points.push(p[i]);
            points.push(p[i] + tangent * (h / 3.0));
            points.push(p[i + 1] - next * (h / 3.0));
            tangent = next;
        }
        points.push(p[n - 2]);
        BezierSpline {
            points,
            knots: t[1..n - 1].to_vec(),
        }
    }

    /// The Catmull-Rom control sequence of a Bezier spline, where one exists: the joints
    /// become the interior control points, and the two outer points are solved from the end
    /// tangents, given the knot intervals `first` (before the first joint) and `last` (after
    /// the last one).
    ///
    /// Fails with [`Error::NotRepresentable`] when a joint's handles are not C1 in the
    /// global parameter or an interior tangent differs from the Catmull-Rom tangent of its
    /// neighbours by more than `tol` (measured as the distance a handle would move).
    pub fn from_bezier(spline: &BezierSpline<V>, first: f64, last: f64, tol: f64) -> Result<Self> {
        for (name, h) in [("first interval", first), ("last interval", last)] {
            if !(h > 0.0 && h.is_finite()) {
                return Err(Error::BadParameter {
                    name,
                    value: h,
                    expected: "a positive knot interval",
                });
            }
        }
        let herm = HermiteSpline::from_bezier(spline);
        let v = &herm.values;
        let k = v.len() - 1;
        let kt = &herm.knots;
        let h = |i: usize| kt[i + 1] - kt[i];
        // C1 at every interior joint, and the Catmull-Rom tangent there.
        for j in 1..k {
            let jump =
                (herm.tangents_in[j] - herm.tangents_out[j]).length() * h(j - 1).min(h(j)) / 3.0;
            let want = catmull_rom_tangent(v[j - 1], v[j], v[j + 1], h(j - 1), h(j));
            let off = (herm.tangents_out[j] - want).length() * h(j - 1).min(h(j)) / 3.0;
            let deviation = jump.max(off);
            if deviation.is_nan() || deviation > tol {
                return Err(Error::NotRepresentable {
                    target: "Catmull-Rom spline",
                    joint: j + 1,
                    deviation,
                });
            }
        }
        // Outer points from the end tangents.
        let (h0, h1) = (first, h(0));
        let m1 = herm.tangents_out[0];
        let p0 = v[0] - (m1 * (h0 * h1 * (h0 + h1)) - (v[1] - v[0]) * (h0 * h0)) / (h1 * h1);
        let (ha, hb) = (h(k - 1), last);
        let mk = herm.tangents_in[k];
        let pn = v[k] + (mk * (ha * hb * (ha + hb)) - (v[k] - v[k - 1]) * (hb * hb)) / (ha * ha);
        let mut points = Vec::with_capacity(k + 3);
        points.push(p0);
        points.extend_from_slice(v);
        points.push(pn);
        let mut knots = Vec::with_capacity(k + 3);
        knots.push(kt[0] - first);
        knots.extend_from_slice(kt);
        knots.push(kt[k] + last);
        check_points("Catmull-Rom control point", &points, 4)?;
        Ok(CatmullRom { points, knots })
    }

    /// The least-squares Catmull-Rom approximation of any Bezier spline with the same
    /// knots (and outer intervals `first`, `last`): the control sequence whose Bezier
    /// control points are nearest, in the sum of squares, to the given ones. Returns it with
    /// the largest control-point distance, which bounds the distance between the curves.
    pub fn fit(spline: &BezierSpline<V>, first: f64, last: f64) -> Result<(Self, f64)> {
        for (name, h) in [("first interval", first), ("last interval", last)] {
            if !(h > 0.0 && h.is_finite()) {
                return Err(Error::BadParameter {
                    name,
                    value: h,
                    expected: "a positive knot interval",
                });
            }
        }
        let k = spline.segment_count();
        let n = k + 3;
        let mut knots = Vec::with_capacity(n);
        knots.push(spline.knots[0] - first);
        knots.extend_from_slice(&spline.knots);
        knots.push(spline.knots[k] + last);
        // Tangent at CR point j as coefficients on (P_(j-1), P_j, P_(j+1)).
        let tangent_coeffs = |j: usize| {
            let (l, r) = (knots[j] - knots[j - 1], knots[j + 1] - knots[j]);
            let a = r / (l * (l + r));
            let c = l / (r * (l + r));
            [-a, a - c, c]
        };
        // Rows: (first unknown index, three coefficients) for each Bezier control point.
        let mut rows: Vec<(usize, [f64; 3])> = Vec::with_capacity(3 * k + 1);
        for i in 0..k {
            let h = spline.knot_interval(i) / 3.0;
            rows.push((i + 1, [1.0, 0.0, 0.0]));
            let m = tangent_coeffs(i + 1);
            rows.push((i, [h * m[0], 1.0 + h * m[1], h * m[2]]));
            let m = tangent_coeffs(i + 2);
            rows.push((i + 1, [-h * m[0], 1.0 - h * m[1], -h * m[2]]));
        }
        rows.push((k + 1, [1.0, 0.0, 0.0]));
        let w = 2;
        let mut band = vec![vec![0.0; w + 1]; n];
        let mut rhs = vec![V::ZERO; n];
        for ((start, c), b) in rows.iter().zip(&spline.points) {
            for a in 0..3 {
                let i = start + a;
                if i >= n {
                    continue;
                }
                rhs[i] += *b * c[a];
                for d in a..3 {
                    if start + d < n {
                        band[i][d - a] += c[a] * c[d];
                    }
                }
            }
        }
        if !linalg::banded_spd(&band, w, &mut rhs) {
            return Err(Error::BadParameter {
                name: "knots",
                value: f64::NAN,
                expected: "knots for which the least-squares system is positive definite",
            });
        }
        check_points("fitted Catmull-Rom point", &rhs, 4)?;
        let cr = CatmullRom { points: rhs, knots };
        let err = cr.to_bezier().max_control_distance(spline);
        Ok((cr, err))
    }
}

/// The Catmull-Rom spline through `points` with the given parameterization and shape.
///
/// Open with [`Ends::Exclude`] it is exactly [`CatmullRom::to_bezier`] (n - 3 segments);
/// with [`Ends::Reflect`] it passes through every point; closed it has `n` segments and
/// its last control point equals its first.
pub fn catmull_rom<V: Vector>(
    points: &[V],
    param: Parameterization,
    shape: Shape,
) -> Result<BezierSpline<V>> {
    let (ext, _) = extend(points, shape)?;
    let knots = param.knots(&ext)?;
    Ok(CatmullRom { points: ext, knots }.to_bezier())
}

/// The uniform cardinal spline with tangent scale `s` (tangent `s (p_(i+1) - p_(i-1))`;
/// `s = 1/2` is Catmull-Rom), with knots `0, 1, 2, ...`.
pub fn cardinal<V: Vector>(points: &[V], s: Tension, shape: Shape) -> Result<BezierSpline<V>> {
    let (ext, _) = extend(points, shape)?;
    let n = ext.len();
    let tangents: Vec<V> = (1..n - 1)
        .map(|i| (ext[i + 1] - ext[i - 1]) * s.value())
        .collect();
    let knots: Vec<f64> = (0..n - 2).map(|i| i as f64).collect();
    let h = HermiteSpline {
        values: ext[1..n - 1].to_vec(),
        tangents_in: tangents.clone(),
        tangents_out: tangents,
        knots,
    };
    Ok(h.to_bezier())
}

/// Kochanek-Bartels parameters at one point: tension, continuity and bias (all 0 gives
/// Catmull-Rom).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tcb {
    /// Tension: 1 gives zero tangents, -1 doubles them.
    pub tension: f64,
    /// Continuity: 0 keeps the incoming and outgoing tangents equal; otherwise a corner.
    pub continuity: f64,
    /// Bias: positive leans the tangent towards the incoming chord.
    pub bias: f64,
}

/// The Kochanek-Bartels spline (Kochanek and Bartels, "Interpolating splines with local
/// tension, continuity, and bias control", SIGGRAPH 1984) on uniform knots. `tcb` gives the
/// parameters per point of `points`, or one entry for all. With continuity non-zero the
/// incoming and outgoing tangents differ: the spline is then only C0 there, on purpose.
pub fn kochanek_bartels<V: Vector>(
    points: &[V],
    tcb: &[Tcb],
    shape: Shape,
) -> Result<BezierSpline<V>> {
    if tcb.len() != 1 && tcb.len() != points.len() {
        return Err(Error::LengthMismatch {
            what: "Kochanek-Bartels parameters",
            expected: points.len(),
            found: tcb.len(),
        });
    }
    for (i, p) in tcb.iter().enumerate() {
        for v in [p.tension, p.continuity, p.bias] {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: "Kochanek-Bartels parameter",
                    index: i,
                });
            }
        }
    }
    let (ext, first) = extend(points, shape)?;
    let n = ext.len();
    let param_of = |i: usize| {
        // ext index i corresponds to points index i - first (wrapping when closed).
        let m = points.len() as isize;
        let j = (i as isize - first as isize).rem_euclid(m) as usize;
        if tcb.len() == 1 { tcb[0] } else { tcb[j] }
    };
    let mut tin = Vec::with_capacity(n - 2);
    let mut tout = Vec::with_capacity(n - 2);
    for i in 1..n - 1 {
        let Tcb {
            tension: t,
            continuity: c,
            bias: b,
        } = param_of(i);
        let (a, d) = (ext[i] - ext[i - 1], ext[i + 1] - ext[i]);
        tout.push(
            a * ((1.0 - t) * (1.0 + b) * (1.0 + c) / 2.0)
                + d * ((1.0 - t) * (1.0 - b) * (1.0 - c) / 2.0),
        );
        tin.push(
            a * ((1.0 - t) * (1.0 + b) * (1.0 - c) / 2.0)
                + d * ((1.0 - t) * (1.0 - b) * (1.0 + c) / 2.0),
        );
    }
    let h = HermiteSpline {
        values: ext[1..n - 1].to_vec(),
        tangents_in: tin,
        tangents_out: tout,
        knots: (0..n - 2).map(|i| i as f64).collect(),
    };
    Ok(h.to_bezier())
}

/// The Hermite spline through `points` with the given tangents (derivatives with respect to
/// the knots), as a Bezier spline. Knots default to `0, 1, 2, ...`.
pub fn hermite<V: Vector>(
    points: &[V],
    tangents: &[V],
    knots: Option<&[f64]>,
) -> Result<BezierSpline<V>> {
    let knots = match knots {
        Some(k) => k.to_vec(),
        None => (0..points.len()).map(|i| i as f64).collect(),
    };
    let h = HermiteSpline::new(points.to_vec(), tangents.to_vec(), tangents.to_vec(), knots)?;
    Ok(h.to_bezier())
}

/// The natural cubic spline: C2 through every point, with zero second derivative at the
/// ends (open) or periodic (closed), knots from `param`. Solves one tridiagonal system
/// (cyclic when closed) for the tangents, `O(n)`.
pub fn natural_cubic<V: Vector>(
    points: &[V],
    param: Parameterization,
    closed: bool,
) -> Result<BezierSpline<V>> {
    interpolating_cubic(points, param, closed, None)
}

/// The clamped cubic spline: C2 through every point (at least 2) with the given first
/// derivatives (with respect to the knots from `param`) at the first and last point. The
/// same `O(n)` tridiagonal system as [`natural_cubic`], its end rows fixing the tangents.
pub fn clamped_cubic<V: Vector>(
    points: &[V],
    param: Parameterization,
    start_tangent: V,
    end_tangent: V,
) -> Result<BezierSpline<V>> {
    check_points("spline end tangent", &[start_tangent, end_tangent], 2)?;
    interpolating_cubic(points, param, false, Some((start_tangent, end_tangent)))
}

/// [`natural_cubic`], or with the end tangents `ends` given (open only).
fn interpolating_cubic<V: Vector>(
    points: &[V],
    param: Parameterization,
    closed: bool,
    ends: Option<(V, V)>,
) -> Result<BezierSpline<V>> {
    check_points("spline point", points, if closed { 3 } else { 2 })?;
    let n = points.len();
    let h = param.intervals(points, closed)?;
    // Values and knots of the interpolated sequence (closed: the first point again at the end).
    let mut values = points.to_vec();
    if closed {
        values.push(points[0]);
    }
    let knots = cumulative(&h);
    let m = values.len();
    let delta = |i: usize| values[i + 1] - values[i];
    // Unknown tangents: one per point (closed: n unknowns, the last value shares the first's).
    let count = if closed { n } else { m };
    let (mut sub, mut diag, mut sup) = (vec![0.0; count], vec![0.0; count], vec![0.0; count]);
    let mut rhs = vec![V::ZERO; count];
    for i in 0..count {
        // Intervals left (into point i) and right (out of it).
        let left = if i > 0 {
            Some(i - 1)
        } else if closed {
            Some(n - 1)
        } else {
            None
        };
        let right = if i < m - 1 && (closed || i < count - 1) {
            Some(i)
        } else {
            None
        };
        if let Some(l) = left {
            sub[i] = 1.0 / h[l];
            diag[i] += 2.0 / h[l];
            rhs[i] += delta(l) * (3.0 / (h[l] * h[l]));
        }
        if let Some(r) = right {
            sup[i] = 1.0 / h[r];
            diag[i] += 2.0 / h[r];
            rhs[i] += delta(r) * (3.0 / (h[r] * h[r]));
        }
    }
    if let Some((d0, d1)) = ends {
        // Clamped ends: the first and last unknowns are the given tangents.
        (sub[0], diag[0], sup[0], rhs[0]) = (0.0, 1.0, 0.0, d0);
        let l = count - 1;
        (sub[l], diag[l], sup[l], rhs[l]) = (0.0, 1.0, 0.0, d1);
    }
    let solved = if closed {
        linalg::cyclic_tridiagonal(&sub, &diag, &sup, &mut rhs)
    } else {
        linalg::tridiagonal(&sub, &diag, &sup, &mut rhs)
    };
    if !solved {
        return Err(Error::BadParameter {
            name: "points",
            value: f64::NAN,
            expected: "a solvable natural spline system",
        });
    }
    let mut tangents = rhs;
    if closed {
        tangents.push(tangents[0]);
    }
    let h = HermiteSpline {
        values,
        tangents_in: tangents.clone(),
        tangents_out: tangents,
        knots,
    };
    Ok(h.to_bezier())
}

/// A uniform cubic B-spline control sequence: `n >= 4` points, `n - 3` segments on knots
/// `0, 1, ..., n - 3`.
#[derive(Clone, Debug, PartialEq)]
pub struct UniformBSpline<V> {
    points: Vec<V>,
}

impl<V: Vector> UniformBSpline<V> {
    /// A control sequence of at least 4 finite points.
    pub fn new(points: Vec<V>) -> Result<Self> {
        check_points("B-spline control point", &points, 4)?;
        Ok(UniformBSpline { points })
    }

    /// The control points.
    pub fn points(&self) -> &[V] {
        &self.points
    }

    /// The exact Bezier spline, segment by segment through the basis matrices.
    pub fn to_bezier(&self) -> BezierSpline<V> {
        let conv = Conversion::new(&Basis::BSpline, &Basis::Bezier);
        let k = self.points.len() - 3;
        let mut points = Vec::with_capacity(3 * k + 1);
        for (i, w) in self.points.windows(4).enumerate() {
            let b = conv.apply(&[w[0], w[1], w[2], w[3]]);
            if i == 0 {
                points.push(b[0]);
            }
            points.extend_from_slice(&b[1..]);
        }
        BezierSpline {
            points,
            knots: (0..=k).map(|i| i as f64).collect(),
        }
    }

    /// The B-spline control sequence of a Bezier spline, where one exists: the knots must
    /// be evenly spaced and the spline C2. Fails with [`Error::NotRepresentable`] naming the
    /// first segment (as a control point index) whose control points differ from the
    /// B-spline's by more than `tol`.
    pub fn from_bezier(spline: &BezierSpline<V>, tol: f64) -> Result<Self> {
        let h0 = spline.knot_interval(0);
        for i in 1..spline.segment_count() {
            let h = spline.knot_interval(i);
            if (h - h0).abs() > 1e-12 * h0.abs().max(h.abs()) {
                return Err(Error::BadParameter {
                    name: "knot interval",
                    value: h,
                    expected: "evenly spaced knots (a uniform B-spline)",
                });
            }
        }
        let to_bs = Conversion::new(&Basis::Bezier, &Basis::BSpline);
        let first = spline
            .segment(0)
            .map(|s| to_bs.apply(&s.points))
            .unwrap_or([V::ZERO; 4]);
        let mut d = first.to_vec();
        let from_bs = Conversion::new(&Basis::BSpline, &Basis::Bezier);
        for (i, seg) in spline.segments().enumerate().skip(1) {
            // The new point from the segment's end: b3 = (d1 + 4 d2 + d3) / 6.
            let next = seg.points[3] * 6.0 - d[i + 1] - d[i + 2] * 4.0;
            d.push(next);
            let b = from_bs.apply(&[d[i], d[i + 1], d[i + 2], d[i + 3]]);
            let deviation = b
                .iter()
                .zip(&seg.points)
                .map(|(x, y)| x.distance(*y))
                .fold(0.0, f64::max);
            if deviation.is_nan() || deviation > tol {
                return Err(Error::NotRepresentable {
                    target: "uniform B-spline",
                    joint: i + 3,
                    deviation,
                });
            }
        }
        Self::new(d)
    }
}
