//! One cubic Bezier fitted to a run of points: linear least squares for the control points
//! that are free, with each end held at a point, at a point and a tangent, or free; Newton
//! reparameterization of every point; acceptance by the distance of every point to the
//! curve (its nearest point, not the point at its first parameter).

use crate::bezier::CubicBez;
use crate::curve::ParamCurveNearest;
use crate::vector::{DVec3, Vector};

/// How one end of a fitted cubic is held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum End<V = DVec3> {
    /// The end point and the tangent there are fitted.
    Free,
    /// The curve ends at this point; the tangent there is fitted.
    Point(V),
    /// The curve ends at this point with this unit tangent, pointing into the curve (from
    /// the end point towards its handle); only the handle's length is fitted.
    Tangent(V, V),
}

impl<V: Vector> End<V> {
    fn point(self) -> Option<V> {
        match self {
            End::Free => None,
            End::Point(p) | End::Tangent(p, _) => Some(p),
        }
    }
}

/// A cubic fitted by [`fit_cubic`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubicFit<V = DVec3> {
    /// The control points, first to last.
    pub controls: [V; 4],
    /// The largest distance from a point to the curve: for each point, the distance to the
    /// nearest point found on the curve (Newton from its parameter, and the exact nearest
    /// point of [`crate::measure::nearest`] where that is over the tolerance), so at least
    /// the true distance and equal to it where Newton converged to the foot.
    pub max_error: f64,
}

/// Fits one cubic to `points`, in order, with its ends held as `start` and `end` say.
/// Returns the cubic when every point lies within `tolerance` of it, `None` when the
/// fitting found none. Parameters start from an arc length that noise along the curve
/// does not inflate (along the centroids of groups of points a tolerance long).
///
/// Control points stay near the points: within their bounding box grown by its diagonal.
pub fn fit_cubic<V: Vector>(
    points: &[V],
    start: End<V>,
    end: End<V>,
    tolerance: f64,
) -> Option<CubicFit<V>> {
    if V::DIM > 3 {
        return None;
    }
    if points.is_empty()
        || !(tolerance > 0.0 && tolerance.is_finite())
        || points.iter().any(|p| !p.is_finite_vec())
    {
        return None;
    }
    let s = super::shape::robust_arclength(points, tolerance);
    let mut f = Fitter::new(points, &s, tolerance);
    f.fit(0, points.len() - 1, 0, start, end, true)
}

/// Points fitted in a sample of at most this many (evenly spread by index) before every
/// point is checked: enough to place four control points, and it bounds the cost of each
/// trial fit on a dense scan.
const SAMPLE: usize = 256;
/// Least-squares and reparameterization rounds per trial.
const ROUNDS: usize = 10;

/// The fitting of cubics to ranges of one polyline, with scratch space reused across
/// trials.
pub(super) struct Fitter<'a, V> {
    pts: &'a [V],
    s: &'a [f64],
    tol: f64,
    idx: Vec<usize>,
    u: Vec<f64>,
}

/// Which control point an unknown moves, and along which direction.
#[derive(Clone, Copy)]
struct Col<V> {
    ctrl: usize,
    dir: V,
}

impl<'a, V: Vector> Fitter<'a, V> {
    pub(super) fn new(pts: &'a [V], s: &'a [f64], tol: f64) -> Self {
        Fitter {
            pts,
            s,
            tol,
            idx: Vec::with_capacity(SAMPLE),
            u: Vec::with_capacity(SAMPLE),
        }
    }

    /// The point `i`.
    pub(super) fn point(&self, i: usize) -> V {
        self.pts[i]
    }

    /// The tolerance.
    pub(super) fn tolerance(&self) -> f64 {
        self.tol
    }

    /// The arc length at point `i`.
    pub(super) fn arc(&self, i: usize) -> f64 {
        self.s[i]
    }

    /// The first point whose arc length is at least `x` (the number of points when none
    /// is).
    pub(super) fn first_at_or_after(&self, x: f64) -> usize {
        self.s.partition_point(|&v| v < x)
    }

    /// The least-squares cubic for the points `first..=last` (a sample of them), with
    /// parameters measured from the arc length at `origin` (the point the curve starts
    /// near: `first`, or the end of the previous piece), and its largest distance to the
    /// sample. The sample and its parameters stay in `self.idx` and `self.u`.
    pub(super) fn least_squares(
        &mut self,
        first: usize,
        last: usize,
        origin: usize,
        start: End<V>,
        end: End<V>,
    ) -> Option<([V; 4], f64)> {
        let (pts, s, tol) = (self.pts, self.s, self.tol);
        let s0 = s[origin];
        let span = s[last] - s0;
        let param = |i: usize| {
            if span > 0.0 {
                ((s[i] - s0) / span).clamp(0.0, 1.0)
            } else if last == first {
                1.0
            } else {
                (i - first) as f64 / (last - first) as f64
            }
        };
        let m = last - first + 1;
        self.idx.clear();
        self.u.clear();
        if m <= SAMPLE {
            self.idx.extend(first..=last);
        } else {
            self.idx
                .extend((0..SAMPLE).map(|k| first + k * (m - 1) / (SAMPLE - 1)));
        }
        self.u.extend(self.idx.iter().map(|&i| param(i)));

        // The guess every unknown is measured from, and the unknowns.
        let p0 = start.point().unwrap_or(pts[first]);
        let p3 = end.point().unwrap_or(pts[last]);
        let chord = p0.distance(p3);
        let mut base = [p0, p0.lerp_to(p3, 1.0 / 3.0), p0.lerp_to(p3, 2.0 / 3.0), p3];
        let mut cols = [Col {
            ctrl: 0,
            dir: V::ZERO,
        }; 12];
        let mut n = 0;
        let axes: [V; 3] = core::array::from_fn(|i| V::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
        let axes = &axes[..V::DIM];
        for (e, (c_end, c_handle)) in [(start, (0, 1)), (end, (3, 2))] {
            match e {
                End::Free => {
                    for (ctrl, dir) in [c_end, c_handle]
                        .into_iter()
                        .flat_map(|c| axes.iter().map(move |&d| (c, d)))
                    {
                        cols[n] = Col { ctrl, dir };
                        n += 1;
                    }
                }
                End::Point(_) => {
                    for &dir in axes {
                        cols[n] = Col {
                            ctrl: c_handle,
                            dir,
                        };
                        n += 1;
                    }
                }
                End::Tangent(p, t) => {
                    base[c_handle] = p + t * (chord / 3.0);
                    cols[n] = Col {
                        ctrl: c_handle,
                        dir: t,
                    };
                    n += 1;
                }
            }
        }
        let cols = &cols[..n];
        // Control points stay within the points' bounding box (the sample's, and the held
        // ends) grown by its diagonal.
        let (mut lo_b, mut hi_b) = (p0.min_by_coord(p3), p0.max_by_coord(p3));
        for &i in &self.idx {
            lo_b = lo_b.min_by_coord(pts[i]);
            hi_b = hi_b.max_by_coord(pts[i]);
        }
        let grow = (hi_b - lo_b).length();
        let grow = V::from_fn(|_| grow);
        let (lo_b, hi_b) = (lo_b - grow, hi_b + grow);
        let inside = |p: &V| {
            p.is_finite_vec()
                && (0..V::DIM).all(|i| {
                    let x = p.coord(i);
                    x >= lo_b.coord(i) && x <= hi_b.coord(i)
                })
        };
        let bounded = |c: &[V; 4]| {
            c.iter().all(inside)
                && match start {
                    End::Tangent(p, t) => (c[1] - p).dot(t) >= 0.0,
                    _ => true,
                }
                && match end {
                    End::Tangent(p, t) => (c[2] - p).dot(t) >= 0.0,
                    _ => true,
                }
        };

        let mut best: Option<([V; 4], f64)> = None;
        let mut last_err = f64::INFINITY;
        for round in 0..ROUNDS {
            let Some(c) = solve(pts, &self.idx, &self.u, &base, cols) else {
                break;
            };
            if !bounded(&c) {
                break;
            }
            let mut err = 0.0f64;
            for (k, &i) in self.idx.iter().enumerate() {
                let (u, d) = newton(&c, pts[i], self.u[k], 2);
                self.u[k] = u;
                err = err.max(d);
            }
            if best.is_none_or(|b| err < b.1) {
                best = Some((c, err));
            }
            if err <= 0.5 * tol || (round >= 2 && err > 4.0 * tol) || err > 0.98 * last_err {
                break;
            }
            last_err = err;
        }
        best
    }

    /// Fits the points `first..=last` as [`Fitter::least_squares`] does and accepts the
    /// cubic when every point is within the tolerance. With `verify`, every point is
    /// checked; without it, only the sample, which is what a search for the longest piece
    /// needs before its result is verified once.
    pub(super) fn fit(
        &mut self,
        first: usize,
        last: usize,
        origin: usize,
        start: End<V>,
        end: End<V>,
        verify: bool,
    ) -> Option<CubicFit<V>> {
        let (pts, s, tol) = (self.pts, self.s, self.tol);
        let m = last - first + 1;
        let (c, err) = self.least_squares(first, last, origin, start, end)?;
        if err > 2.0 * tol {
            return None;
        }
        let exact = |p: V| CubicBez { points: c }.nearest(p, 0.0).distance;
        let mut max_error = 0.0f64;
        if !verify || m <= SAMPLE {
            // The sample is every point, or all that is asked: settle the points over the
            // tolerance by their exact nearest points.
            for (k, &i) in self.idx.iter().enumerate() {
                let mut d = CubicBez { points: c }.eval(self.u[k]).distance(pts[i]);
                if d > tol {
                    d = d.min(exact(pts[i]));
                    if d > tol {
                        return None;
                    }
                }
                max_error = max_error.max(d);
            }
            return Some(CubicFit {
                controls: c,
                max_error,
            });
        }
        // Every point: its parameter interpolated between the sample's by arc length, then
        // Newton, then the exact nearest point for any still over the tolerance. Every
        // eighth point first, so that a piece that fails is rejected early.
        let (idx, us) = (&self.idx, &self.u);
        let guess = |i: usize| {
            let k = idx.partition_point(|&j| j <= i).clamp(1, idx.len() - 1);
            let (a, b) = (idx[k - 1], idx[k]);
            let (sa, sb) = (s[a], s[b]);
            let f = if sb > sa {
                ((s[i] - sa) / (sb - sa)).clamp(0.0, 1.0)
            } else {
                (i - a) as f64 / (b - a).max(1) as f64
            };
            us[k - 1] + (us[k] - us[k - 1]) * f
        };
        for phase in 0..2 {
            for (i, &p) in pts.iter().enumerate().take(last + 1).skip(first) {
                if (i - first).is_multiple_of(8) != (phase == 0) {
                    continue;
                }
                // Within the tolerance at the guessed parameter already: that distance
                // bounds the true one. Otherwise Newton, then the exact nearest point.
                let u = guess(i);
                let mut d = CubicBez { points: c }.eval(u).distance(p);
                if d > tol {
                    d = newton(&c, p, u, 3).1;
                }
                if d > tol {
                    d = d.min(exact(p));
                    if d > tol {
                        return None;
                    }
                }
                max_error = max_error.max(d);
            }
        }
        Some(CubicFit {
            controls: c,
            max_error,
        })
    }
}

impl<V: Vector> Fitter<'_, V> {
    /// The cubic fitted to `first..=last` cut back at its free ends to the points it fits:
    /// to the nearest points of the first (last) points on it, so the curve does not run
    /// on past them. Every point near a cut end is checked again; if one moved beyond the
    /// tolerance, the cubic is returned uncut.
    pub(super) fn trim(
        &self,
        c: [V; 4],
        first: usize,
        last: usize,
        origin: usize,
        start_free: bool,
        end_free: bool,
    ) -> [V; 4] {
        const NEAR: usize = 256;
        if !(start_free || end_free) {
            return c;
        }
        let (pts, s) = (self.pts, self.s);
        let s0 = s[origin];
        let span = s[last] - s0;
        let param = |i: usize| {
            if span > 0.0 {
                ((s[i] - s0) / span).clamp(0.0, 1.0)
            } else {
                0.5
            }
        };
        let head = first..=last.min(first + NEAR);
        let tail = last.saturating_sub(NEAR).max(first)..=last;
        let foot = |i: usize| newton(&c, pts[i], param(i), 8).0;
        let a = if start_free {
            head.clone().map(foot).fold(1.0, f64::min)
        } else {
            0.0
        };
        let b = if end_free {
            tail.clone().map(foot).fold(0.0, f64::max)
        } else {
            1.0
        };
        if !(a < b) || (a == 0.0 && b == 1.0) {
            return c;
        }
        let cut = CubicBez { points: c }.subsegment(a, b).points;
        let ok = head.chain(tail).all(|i| {
            let u = ((foot(i) - a) / (b - a)).clamp(0.0, 1.0);
            newton(&cut, pts[i], u, 8).1 <= self.tol
        });
        if ok { cut } else { c }
    }
}

/// The control points minimizing the squared distances from the points to the curve at
/// their parameters, the unknowns being the coordinates `cols` add to `base`. A ridge of
/// 1e-10 of the diagonal keeps the unknowns that the points do not determine (few points,
/// or points all at one parameter) at the guess.
// Index loops over the small matrices read as the formulas do.
#[allow(clippy::needless_range_loop)]
fn solve<V: Vector>(
    pts: &[V],
    idx: &[usize],
    u: &[f64],
    base: &[V; 4],
    cols: &[Col<V>],
) -> Option<[V; 4]> {
    // The Gram matrix of the Bernstein basis over the parameters, and the moments of the
    // points.
    let mut g = [[0.0f64; 4]; 4];
    let mut r = [V::ZERO; 4];
    for (&i, &t) in idx.iter().zip(u) {
        let b = bernstein(t);
        for k in 0..4 {
            for l in k..4 {
                g[k][l] += b[k] * b[l];
            }
            r[k] += pts[i] * b[k];
        }
    }
    for k in 0..4 {
        for l in 0..k {
            g[k][l] = g[l][k];
        }
    }
    let n = cols.len();
    let mut a = [[0.0f64; 13]; 12];
    for (j, cj) in cols.iter().enumerate() {
        for (l, cl) in cols.iter().enumerate() {
            a[j][l] = g[cj.ctrl][cl.ctrl] * cj.dir.dot(cl.dir);
        }
        let mut rest = r[cj.ctrl];
        for (m, b) in base.iter().enumerate() {
            rest -= *b * g[cj.ctrl][m];
        }
        a[j][n] = cj.dir.dot(rest);
    }
    let trace: f64 = (0..n).map(|j| a[j][j]).sum();
    let ridge = 1e-10 * trace / n.max(1) as f64 + f64::MIN_POSITIVE;
    for (j, row) in a.iter_mut().enumerate().take(n) {
        row[j] += ridge;
    }
    let x = gauss(&mut a, n)?;
    let mut c = *base;
    for (cj, xj) in cols.iter().zip(x.iter()) {
        c[cj.ctrl] += cj.dir * *xj;
    }
    Some(c)
}

/// Solves the `n` x `n` system in `a` (its right-hand side in column `n`) by Gaussian
/// elimination with partial pivoting.
#[allow(clippy::needless_range_loop)]
fn gauss(a: &mut [[f64; 13]; 12], n: usize) -> Option<[f64; 12]> {
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        a.swap(col, piv);
        let d = a[col][col];
        if !(d.abs() > 0.0) || !d.is_finite() {
            return None;
        }
        for row in col + 1..n {
            let f = a[row][col] / d;
            if f != 0.0 {
                for k in col..=n {
                    a[row][k] -= f * a[col][k];
                }
            }
        }
    }
    let mut x = [0.0f64; 12];
    for row in (0..n).rev() {
        let mut v = a[row][n];
        for k in row + 1..n {
            v -= a[row][k] * x[k];
        }
        x[row] = v / a[row][row];
    }
    x[..n].iter().all(|v| v.is_finite()).then_some(x)
}

fn bernstein(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t]
}

/// Newton steps on `(B(u) - q) . B'(u) = 0` from `u`, clamped to `[0, 1]`, each kept only
/// when it brings the curve nearer. Returns the parameter and its distance.
pub(super) fn newton<V: Vector>(c: &[V; 4], q: V, mut u: f64, steps: usize) -> (f64, f64) {
    let c = CubicBez { points: *c };
    let mut d = c.eval(u) - q;
    let mut dist = d.length();
    for _ in 0..steps {
        let d1 = c.eval_derivative(u);
        let f = d.dot(d1);
        let fp = d1.dot(d1) + d.dot(c.eval_second_derivative(u));
        if !(fp > 0.0) {
            break;
        }
        let v = (u - f / fp).clamp(0.0, 1.0);
        let dv = c.eval(v) - q;
        let lv = dv.length();
        if !(lv < dist) {
            break;
        }
        (u, d, dist) = (v, dv, lv);
    }
    (u, dist)
}
