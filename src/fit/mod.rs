//! Fitting noisy polylines with smooth cubic Bezier splines within a tolerance, with as
//! few segments as the tolerance allows and corners only where the input turns.
//!
//! The steps, each in its own place:
//! - **Arc length that ignores noise** (`shape`): the parameter of every point is its
//!   position along the polyline of the centroids of groups of points a tolerance long,
//!   not along the polyline itself, whose length on a dense scan is mostly noise.
//! - **Corners at the scale of the tolerance, or of the noise where that is finer**
//!   (`shape`): directions are compared over windows either side of a point, each the
//!   difference of two centroids, so no single noisy point decides. The window is three
//!   tolerances, or sixteen sigmas of the noise where that is shorter (never under one
//!   tolerance); the noise is measured off the points' second differences. A tolerance set
//!   well above the noise thus keeps the corners that the noise leaves sharp (a hexagon
//!   whose sides are under four tolerances). A corner must turn by more than
//!   [`FitOptions::corner_angle_deg`] over one window and over two, and the turn must be
//!   concentrated at the point (the turn over one window at least 3/4 of the turn over
//!   two, and less than 12 degrees under it), which a bend of a radius above the windows
//!   is not, nor a round end of a radius of a few sigmas (the 20 x 5 ellipse at 1 %
//!   noise); and the lines of its two sides must meet at the points there (within four
//!   sigmas of the noise, or a quarter of the tolerance), not beyond them as a round end's
//!   do. A bend whose radius is well below the windows and the noise turns as sharply as
//!   a corner over every window the noise allows, and is one; the points that read as
//!   corners within half a window, or within a tolerance, of each other are one corner
//!   (a fillet or chamfer below the tolerance, traced by two points, is not two).
//! - **One cubic per piece** ([`fit_cubic`]): least squares for the free control points,
//!   Newton reparameterization of every point, and acceptance by each point's distance to
//!   its nearest point on the curve, not to the curve at its first parameter.
//! - **Few pieces** (`fit_run`): between corners, each piece is the longest that fits from
//!   where the last one ended, found by galloping and bisection over its end point; where
//!   pieces that fit stay fitting when shortened, this greedy covering uses the fewest.
//!   Every joint is held at a position and tangent read off the points around it (a cubic
//!   fitted over a window as long as the piece, or an eighth or a thirty-second of it where
//!   the curve changes within that: the shortest window is what finds an inflection's
//!   tangent where two arcs meet with a jump in curvature), both pieces share it, so the
//!   chain is G1 at every joint that is not a corner, and the next piece starts from a
//!   tangent of the data, not from the end of a fit stretched to its limit. Held joints
//!   make the greedy covering short of the fewest where a piece stretched to its limit
//!   leaves the next just short of a bend, so three repairs follow it: where the rest of a
//!   run does not fit one piece but is shorter than the piece before, the two are placed
//!   together (the last searched back from the run's end, the joint between the two
//!   limits); neighbours are merged where one cubic between their outer joints fits
//!   (across a loop's seam too, where the seam is not held at an input point); and a
//!   closed curve without corners, which has such a joint at its first point (no corner
//!   there), is tried from seams at eighths of its length too while it takes three to ten
//!   pieces, keeping the fewest (a greedy covering of a loop is within one piece of the
//!   fewest, depending on where it starts); on a loop of more than 4096 points the seams
//!   are tried on a sample of them, and at most three again on all.
//! - **Ends and corners**: kept at the input's points by default (drawings stay
//!   connected); with [`FitOptions::free_ends`] they are fitted too: an open end where its
//!   points lie, a corner where the lines fitted to its two sides meet. On noisy scans a
//!   curve forced through one noisy point needs a piece more than the tolerance asks.
//!
//! Every input point lies within the tolerance of the output: each piece is accepted only
//! when every one of its points is. Handles never leave a bounded neighbourhood of the
//! input: a piece's control points stay within its points' bounding box grown by its
//! diagonal (kurbo issue
//! #604 reported a control point 19 000 units away). Time is linear in the points times
//! the logarithm of the piece lengths: trial fits use a sample of at most 256 points, and
//! only the chosen piece is checked at every point (10^6 points in well under a second:
//! `cargo bench --bench fit`). Memory is linear: a few arrays of the points' size (three
//! laps of a closed curve without corners).

mod cubic;
mod shape;

pub use cubic::{CubicFit, End, fit_cubic};

use crate::bezier::CubicBez;
use crate::path::{Segment, Subpath};
use crate::vector::{DVec3, Vector};

/// How to fit.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct FitOptions {
    /// The largest distance allowed between an input point and the output curve.
    pub tolerance: f64,
    /// A point where the polyline turns by more than this many degrees, measured over
    /// windows of three tolerances either side (or sixteen sigmas of the noise, where
    /// that is shorter: see the module docs), is a corner: the curve turns there without
    /// tangent continuity. Default 45.
    pub corner_angle_deg: f64,
    /// Fit the end points of an open input and the positions of its corners instead of
    /// keeping them at input points. Default `false`: the output starts, ends and turns at
    /// input points, so a drawing stays connected. Set it for scans, where each point
    /// carries noise: a curve pinned at one noisy point deviates by that noise beside it.
    pub free_ends: bool,
    /// Set the tolerance of each polyline from its noise: `factor` times the largest noise
    /// [`noise`] measures off its points, or `tolerance` where that is larger (a floor for
    /// clean input, whose measured noise is the sagitta of its sampling). 2 suits scans
    /// (the CLI's `--fit auto`); the tolerance used is [`Fit::tolerance`]. Default `None`:
    /// `tolerance` as given.
    pub noise_factor: Option<f64>,
}

crate::options::setters!(FitOptions {
    with_tolerance => tolerance: f64,
    with_corner_angle_deg => corner_angle_deg: f64,
    with_free_ends => free_ends: bool,
    with_noise_factor => noise_factor: Option<f64>,
});

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            tolerance: 1e-3,
            corner_angle_deg: 45.0,
            free_ends: false,
            noise_factor: None,
        }
    }
}

/// The result of [`fit`].
#[derive(Clone, Debug)]
pub struct Fit<V = DVec3> {
    /// The cubic Bezier pieces in order, each starting where the one before ends, G1
    /// except at corners. A straight piece has its handles on its chord
    /// ([`Fit::is_straight`]).
    pub cubics: Vec<CubicBez<V>>,
    /// True when the chain returns to its start.
    pub closed: bool,
    /// The largest distance from an input point to its piece of the curve (to the nearest
    /// point found, see [`CubicFit::max_error`]). At most the tolerance.
    pub max_error: f64,
    /// Indices (into the input) of the points kept as corners.
    pub corners: Vec<usize>,
    /// The tolerance the fit met: [`FitOptions::tolerance`], or the one set from the
    /// noise with [`FitOptions::noise_factor`].
    pub tolerance: f64,
}

impl<V: Vector> Fit<V> {
    /// Whether piece `i` is a straight segment traced once: its handles on the chord,
    /// within it, in order (to 1e-12 of the chord). Such a piece is written as a line.
    /// False for an index out of range.
    pub fn is_straight(&self, i: usize) -> bool {
        self.cubics.get(i).is_some_and(|c| straight(&c.points))
    }
}

impl Fit<DVec3> {
    /// The chain as a subpath of the model: straight pieces as lines, the others as cubic
    /// Bezier segments.
    pub fn subpath(&self) -> Subpath {
        let segs = self
            .cubics
            .iter()
            .map(|c| {
                let p = c.points;
                if straight(&p) {
                    Segment::Line([p[0], p[3]])
                } else {
                    crate::Bezier::new(p.to_vec())
                        .map(Segment::Bezier)
                        .unwrap_or(Segment::Line([p[0], p[3]]))
                }
            })
            .collect();
        Subpath::new(segs, self.closed)
    }
}

/// Why a polyline cannot be fitted.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum FitError {
    /// Fewer than two distinct points.
    TooFewPoints,
    /// A coordinate is NaN or infinite.
    NonFinite {
        /// Index of the point.
        index: usize,
    },
    /// The tolerance is not positive and finite.
    BadTolerance(f64),
    /// The points have more than three coordinates.
    TooManyDimensions(usize),
    /// [`FitOptions::noise_factor`] is not positive and finite.
    BadNoiseFactor(f64),
    /// A tolerance was to be set from the noise, but the points show none (fewer than
    /// five, or points on a line at equal steps) and no tolerance was given.
    NoNoise,
}

impl core::fmt::Display for FitError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FitError::TooFewPoints => write!(f, "fitting needs at least two distinct points"),
            FitError::NonFinite { index } => write!(f, "point {index} is not finite"),
            FitError::BadTolerance(t) => write!(f, "tolerance {t} is not positive and finite"),
            FitError::TooManyDimensions(d) => {
                write!(f, "fitting takes points of 1 to 3 coordinates, not {d}")
            }
            FitError::BadNoiseFactor(k) => {
                write!(f, "noise factor {k} is not positive and finite")
            }
            FitError::NoNoise => write!(
                f,
                "the points show no noise to set a tolerance from (fewer than five, or \
                 exactly on a line): give a tolerance"
            ),
        }
    }
}

impl std::error::Error for FitError {}

/// Fits the points with a chain of cubic Bezier segments within `opts.tolerance`. With
/// `closed`, the chain returns to where it starts: its first corner, or on a loop without
/// corners the first point or another point where that takes fewer pieces (a fitted
/// position with [`FitOptions::free_ends`]), smoothly unless it is a corner. The points
/// have one to three coordinates (`f64`, `DVec2`, `DVec3`).
pub fn fit<V: Vector>(points: &[V], closed: bool, opts: &FitOptions) -> Result<Fit<V>, FitError> {
    if V::DIM > 3 {
        return Err(FitError::TooManyDimensions(V::DIM));
    }
    if let Some(index) = points.iter().position(|p| !p.is_finite_vec()) {
        return Err(FitError::NonFinite { index });
    }
    let mut tol = opts.tolerance;
    if let Some(factor) = opts.noise_factor {
        if !(factor > 0.0 && factor.is_finite()) {
            return Err(FitError::BadNoiseFactor(factor));
        }
        let measured = noise(points, closed).map_or(0.0, |n| factor * n.largest);
        if !(measured > 0.0 || tol > 0.0) {
            return Err(FitError::NoNoise);
        }
        tol = tol.max(measured);
    }
    if !(tol > 0.0 && tol.is_finite()) {
        return Err(FitError::BadTolerance(tol));
    }
    // Drop exactly repeated points, remembering where each kept point came from.
    let mut pts: Vec<V> = Vec::with_capacity(points.len() + 1);
    let mut origin: Vec<usize> = Vec::with_capacity(points.len() + 1);
    for (i, p) in points.iter().enumerate() {
        if pts.last() != Some(p) {
            pts.push(*p);
            origin.push(i);
        }
    }
    let mut closed = closed;
    // A polyline that ends where it starts is closed (three points that do are a fold,
    // not a loop).
    if pts.len() > 3 && pts[0] == pts[pts.len() - 1] {
        pts.pop();
        origin.pop();
        closed = true;
    }
    if pts.len() < 2 {
        return Err(FitError::TooFewPoints);
    }
    if closed && pts.len() < 3 {
        closed = false;
    }
    let m = pts.len();
    // The arc length over the polyline as drawn (back to the start when closed).
    let mut ring = pts.clone();
    if closed {
        ring.push(pts[0]);
    }
    let s = shape::robust_arclength(&ring, tol);
    let total = s[s.len() - 1];
    // Corners need windows above the noise: three tolerances, or sixteen sigmas of the noise
    // measured off the points where that is less (a tolerance set well above the noise
    // would otherwise blur corners the noise leaves sharp), never under one tolerance.
    // None on a loop too short to hold four windows.
    let sigma = shape::noise_sigma(&pts, closed);
    let window = sigma.map_or(CORNER_WINDOW * tol, |sigma| {
        (NOISE_WINDOW * sigma).clamp(tol, CORNER_WINDOW * tol)
    });
    let corners = if closed && 4.0 * window > total {
        Vec::new()
    } else {
        // How far a corner's sides' lines may pass from its points (see shape::corners).
        let gap = sigma.map_or(0.0, |sigma| 4.0 * sigma).max(tol / 4.0);
        shape::corners(
            &pts,
            &s,
            closed,
            window,
            opts.corner_angle_deg.to_radians(),
            gap,
            tol,
        )
    };

    // The polyline to fit, with its arc length: a closed one starts at its first corner
    // (or at its first point) and repeats that point at the end.
    let rotate = if closed {
        corners.first().map_or(0, |c| c.index)
    } else {
        0
    };
    let (work, ws): (Vec<V>, Vec<f64>) = if closed {
        let w: Vec<V> = (0..=m).map(|k| pts[(k + rotate) % m]).collect();
        let a: Vec<f64> = (0..=m)
            .map(|k| {
                if k == m {
                    total
                } else {
                    let j = (k + rotate) % m;
                    s[j] - s[rotate] + if j < rotate { total } else { 0.0 }
                }
            })
            .collect();
        (w, a)
    } else {
        (pts.clone(), s)
    };
    let n = work.len();
    // Cuts at the corners, in work indices, with where each corner's joint goes.
    let held = |c: &shape::Corner<V>| {
        if opts.free_ends {
            c.joint
        } else {
            pts[c.index]
        }
    };
    let mut cuts: Vec<(usize, V)> = corners
        .iter()
        .map(|c| ((c.index + m - rotate) % m, held(c)))
        .collect();
    if closed && let Some(&(_, j)) = cuts.first() {
        cuts.push((n - 1, j));
    }
    let free_or = |p: V| {
        if opts.free_ends {
            End::Free
        } else {
            End::Point(p)
        }
    };
    let mut bounds: Vec<(usize, End<V>)> = Vec::with_capacity(cuts.len() + 2);
    if cuts.first().is_none_or(|c| c.0 != 0) {
        bounds.push((0, free_or(work[0])));
    }
    bounds.extend(cuts.iter().map(|&(k, j)| (k, End::Point(j))));
    if bounds.last().is_none_or(|b| b.0 != n - 1) {
        bounds.push((n - 1, free_or(work[n - 1])));
    }
    let mut pieces: Vec<[V; 4]> = Vec::new();
    let mut max_error = 0.0f64;
    if closed && corners.is_empty() {
        // A closed curve without corners (fit_loop). The seam is at the first point, or at
        // one of the others tried where that takes fewer pieces: the greedy covering of a
        // loop takes at most a piece more than the fewest (where pieces that fit still fit
        // when shortened), depending on where it starts; from one end of an ellipse at a
        // tolerance near its noise, each piece stops just short of the next end.
        let pin = |w: &[V], r: usize| (!opts.free_ends).then_some(w[r]);
        max_error = fit_loop(&work, &ws, 0, tol, pin(&work, 0), &mut pieces);
        if pieces.len() > 2 && pieces.len() <= 10 {
            // Other seams, at eighths of the length, while one might save a piece that
            // counts: a loop that is G1 everywhere takes two pieces at least, and past ten
            // one piece more is under a tenth. On a long loop they are tried on a sample
            // (every step-th point), and those that took fewer pieces there on all points.
            let step = m.div_ceil(SAMPLED_LOOP);
            let (dw, dws): (Vec<V>, Vec<f64>) = if step > 1 {
                let mut dw: Vec<V> = work[..m].iter().step_by(step).copied().collect();
                let mut dws: Vec<f64> = ws[..m].iter().step_by(step).copied().collect();
                dw.push(work[0]);
                dws.push(total);
                (dw, dws)
            } else {
                (Vec::new(), Vec::new())
            };
            let (dw, dws) = if step > 1 {
                (&dw[..], &dws[..])
            } else {
                (&work[..], &ws[..])
            };
            let dm = dw.len() - 1;
            let mut scratch = Vec::new();
            let base = if step > 1 {
                fit_loop(dw, dws, 0, tol, pin(dw, 0), &mut scratch);
                scratch.len()
            } else {
                pieces.len()
            };
            // Seams that took fewer pieces on the sample: (pieces, seam on all points).
            let mut better: Vec<(usize, usize)> = Vec::new();
            for q in 1..SEAMS {
                let r = dws
                    .partition_point(|&x| x < q as f64 * total / SEAMS as f64)
                    .min(dm - 1);
                scratch.clear();
                let e = fit_loop(dw, dws, r, tol, pin(dw, r), &mut scratch);
                if step == 1 && scratch.len() < pieces.len() {
                    (pieces, max_error) = (std::mem::take(&mut scratch), e);
                    if pieces.len() <= 2 {
                        break;
                    }
                } else if step > 1 && scratch.len() < base {
                    better.push((scratch.len(), r * step));
                }
            }
            // The fewest first; on all points a seam can take more than on the sample, so
            // up to three are tried.
            better.sort_by_key(|b| b.0);
            for &(_, r) in better.iter().take(3) {
                scratch.clear();
                let e = fit_loop(&work, &ws, r, tol, pin(&work, r), &mut scratch);
                if scratch.len() < pieces.len() {
                    (pieces, max_error) = (std::mem::take(&mut scratch), e);
                    break;
                }
            }
        }
    } else {
        let mut f = cubic::Fitter::new(&work, &ws, tol);
        for w in bounds.windows(2) {
            let ((a, start), (b, end)) = (w[0], w[1]);
            let run = Run { a, b, wa: a, wb: b };
            let e = fit_run(&mut f, run, Start::Held(start), end, &mut pieces);
            max_error = max_error.max(e);
        }
    }
    let cubics = pieces
        .into_iter()
        .filter(|c| !(c[0] == c[1] && c[1] == c[2] && c[2] == c[3]))
        .map(|points| CubicBez { points })
        .collect();
    let corners = corners.iter().map(|c| origin[c.index]).collect::<Vec<_>>();
    Ok(Fit {
        cubics,
        closed,
        max_error,
        corners,
        tolerance: tol,
    })
}

/// The noise of a scan, measured off its points: what [`noise`] returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// The standard deviation of each coordinate's noise (for noise in a plane).
    pub sigma: f64,
    /// The largest distance by which noise of that deviation moves one of this many points,
    /// as expected: `sigma * sqrt(2 ln n)` (the mode of the largest of `n` draws of a
    /// Rayleigh distribution), the quantity a tolerance must exceed.
    pub largest: f64,
}

/// Estimates the noise of the points from their second differences (see the module docs
/// of `fit` for what it assumes): independent noise in each point, on a curve sampled
/// densely enough that its own bending between neighbouring points is below the noise.
/// On a clean polyline the result is its sagitta, on a sparse one the size of its turns:
/// it is a scale of noise only on scans. `None` for fewer than five points, or points
/// that are not finite.
///
/// `2.0 * largest` is a tolerance [`fit`] meets with the fewest segments on such scans
/// (the CLI's `--fit auto`). The estimate's relative error is about `1.4 / sqrt(n)`; the
/// families test holds it within three times that, plus a tenth, on every generated
/// family, noise and density (it measured 0.82 to 1.29 of the true sigma, the extremes on
/// the shortest scans). Noise that is not Gaussian is read as if it were: uniform noise
/// of half-width `a` has `sigma = a / sqrt(3)`, and its largest is overestimated.
pub fn noise<V: Vector>(points: &[V], closed: bool) -> Option<Noise> {
    if points.iter().any(|p| !p.is_finite_vec()) {
        return None;
    }
    let mut pts: Vec<V> = points.to_vec();
    pts.dedup();
    if closed && pts.len() > 1 && pts[0] == pts[pts.len() - 1] {
        pts.pop();
    }
    let sigma = shape::noise_sigma(&pts, closed)?;
    let n = pts.len() as f64;
    Some(Noise {
        sigma,
        largest: sigma * (2.0 * n.ln()).sqrt(),
    })
}

/// Whether the cubic is a straight segment traced once (see [`Fit::is_straight`]).
fn straight<V: Vector>(c: &[V; 4]) -> bool {
    let d = c[3] - c[0];
    let l2 = d.length_squared();
    if !(l2 > 0.0) {
        return false;
    }
    let eps = 1e-12 * l2.sqrt();
    let along = |p: V| (p - c[0]).dot(d) / l2;
    let off = |p: V| (p - c[0] - d * along(p)).length();
    let (a, b) = (along(c[1]), along(c[2]));
    off(c[1]) <= eps
        && off(c[2]) <= eps
        && (0.0..=1.0).contains(&a)
        && (0.0..=1.0).contains(&b)
        && a <= b
}

/// How many seams a closed curve without corners is tried at (see [`fit`]).
const SEAMS: usize = 8;
/// Points of a loop above which its seams are tried on a sample of its points.
const SAMPLED_LOOP: usize = 4096;

/// Fits a closed curve without corners, `work` with its arc length `ws` (`m + 1` points,
/// the last the first again; `ws[m]` the whole length), with its seam at point `r` (held
/// at `pin` where given): three laps, the middle one fitted, so that the joint windows at
/// the seam see both sides. Returns the largest error.
fn fit_loop<V: Vector>(
    work: &[V],
    ws: &[f64],
    r: usize,
    tol: f64,
    pin: Option<V>,
    out: &mut Vec<[V; 4]>,
) -> f64 {
    let m = work.len() - 1;
    let total = ws[m];
    let at = |k: usize| (k + r) % m;
    let arc = |k: usize| {
        let j = at(k);
        ws[j] - ws[r] + if j < r { total } else { 0.0 }
    };
    let ext: Vec<V> = (0..=3 * m).map(|k| work[at(k)]).collect();
    let es: Vec<f64> = (0..=3 * m)
        .map(|k| arc(k % m) + (k / m) as f64 * total)
        .collect();
    let mut f = cubic::Fitter::new(&ext, &es, tol);
    let run = Run {
        a: m,
        b: 2 * m,
        wa: 0,
        wb: 3 * m,
    };
    fit_run(&mut f, run, Start::Seam(pin), End::Free, out)
}

/// The corner window, in tolerances: directions are measured over this length either side
/// of a point (and twice it, to tell a corner from a bend).
const CORNER_WINDOW: f64 = 3.0;
/// The corner window, in sigmas of the noise, where that is under [`CORNER_WINDOW`]
/// tolerances. Each half window spans eight sigmas (eight points on the sparsest scans,
/// one point per sigma), so its direction wavers by a few degrees, far below the default
/// corner angle; a bend must have a radius of a few windows to turn less than a corner
/// over both windows (the families test: twelve sigmas let the 20 x 5 ellipse's ends,
/// of radius sixteen sigmas at 0.2 % noise, pass for corners).
const NOISE_WINDOW: f64 = 16.0;

/// The points of a run between corners, `a..=b`, and the points its joint windows may
/// use, `wa..=wb` (beyond the run only around the seam of a closed curve).
#[derive(Clone, Copy)]
struct Run {
    a: usize,
    b: usize,
    wa: usize,
    wb: usize,
}

/// How a run starts.
#[derive(Clone, Copy)]
enum Start<V> {
    /// As the end says.
    Held(End<V>),
    /// At the seam of a closed curve without corners: a joint like every other (at this
    /// point when given), where the run also ends.
    Seam(Option<V>),
}

/// Fits the run's points with as few cubics as the greedy search finds, G1 where they
/// meet. Each piece is the longest that fits from the last joint; its end is a joint held
/// at a position and tangent read off the points around it ([`joint`]), so the next piece
/// starts from a tangent of the data, not from the end of a fit stretched to its limit.
/// Then neighbours are merged where one cubic between their outer joints fits (see
/// [`merge`]). Returns the largest error.
fn fit_run<V: Vector>(
    f: &mut cubic::Fitter<V>,
    run: Run,
    start: Start<V>,
    end: End<V>,
    out: &mut Vec<[V; 4]>,
) -> f64 {
    // A seam held at a point stays a joint: merged across, the chain would start at
    // another joint, which need not be an input point.
    let free_seam = matches!(start, Start::Seam(None));
    let mut pieces = Vec::new();
    greedy(f, run, start, end, &mut pieces);
    merge(f, &mut pieces, free_seam.then_some(run.b - run.a));
    let mut worst = 0.0f64;
    for p in &pieces {
        worst = worst.max(p.error);
        let free = |e: End<V>| e == End::Free;
        out.push(f.trim(p.controls, p.lo, p.hi, p.origin, free(p.start), free(p.end)));
    }
    worst
}

/// A piece of a run as fitted: its points `lo..=hi`, the point its parameters count from,
/// how it starts and ends, its cubic and that cubic's largest error.
#[derive(Clone, Copy)]
struct Piece<V> {
    lo: usize,
    hi: usize,
    origin: usize,
    start: End<V>,
    end: End<V>,
    controls: [V; 4],
    error: f64,
}

/// Joins neighbouring pieces where one cubic from the first's start to the second's end,
/// held as they are, fits all their points: the greedy covering ends each piece as far as
/// it reaches, which can leave the next just short of a bend it would have taken whole (a
/// seam at one end of an ellipse: the first piece stops before the other end, and the
/// rest take two pieces where one suffices). With `lap` (the points of a closed curve's
/// lap, the seam being a joint like every other), the last piece and the first are tried
/// once across the seam too, unless the seam is held at a point (the default: the output
/// starts at input points); the chain then starts where the last piece did.
fn merge<V: Vector>(f: &mut cubic::Fitter<V>, pieces: &mut Vec<Piece<V>>, lap: Option<usize>) {
    let join = |f: &mut cubic::Fitter<V>, p: &Piece<V>, q: &Piece<V>, shift: usize| {
        let hi = q.hi + shift;
        f.fit(p.lo, hi, p.origin, p.start, q.end, true)
            .map(|c| Piece {
                lo: p.lo,
                hi,
                origin: p.origin,
                start: p.start,
                end: q.end,
                controls: c.controls,
                error: c.max_error,
            })
    };
    let pairs = |f: &mut cubic::Fitter<V>, pieces: &mut Vec<Piece<V>>| {
        let mut k = 0;
        while k + 1 < pieces.len() {
            match join(f, &pieces[k], &pieces[k + 1], 0) {
                Some(joined) => {
                    pieces[k] = joined;
                    pieces.remove(k + 1);
                }
                None => k += 1,
            }
        }
    };
    pairs(f, pieces);
    if let Some(m) = lap
        && pieces.len() > 2
    {
        // The first piece's points, one lap on, follow the last piece's; the joined
        // piece is moved back a lap (the points repeat), to lead the chain.
        let (last, first) = (pieces[pieces.len() - 1], pieces[0]);
        if let Some(mut joined) = join(f, &last, &first, m) {
            joined.lo -= m;
            joined.hi -= m;
            joined.origin -= m;
            pieces.pop();
            pieces[0] = joined;
            pairs(f, pieces);
        }
    }
}

/// The greedy covering of [`fit_run`]: each piece the longest that fits from the last
/// joint, in order.
fn greedy<V: Vector>(
    f: &mut cubic::Fitter<V>,
    run: Run,
    start: Start<V>,
    end: End<V>,
    out: &mut Vec<Piece<V>>,
) {
    let Run { a, b, wa, wb } = run;
    let (mut st, end) = match start {
        Start::Held(e) => (e, end),
        Start::Seam(pin) => {
            // The seam's window: as long as a first piece from it with a free start.
            let len = longest(f, a, b - 1, b - a, |f, j, verify| {
                f.fit(a, j, a, End::Free, End::Free, verify)
                    .map(|c| (c, End::<V>::Free))
            })
            .map_or(f.arc(b) - f.arc(a), |(j, _, _)| f.arc(j) - f.arc(a));
            let total = f.arc(b) - f.arc(a);
            let half = (len / 2.0)
                .min(total / 8.0)
                .max(CORNER_WINDOW * f.tolerance());
            match joint(f, a, half, wa, wb) {
                Some((p, t)) => {
                    let p = pin.unwrap_or(p);
                    (End::Tangent(p, t), End::Tangent(p, -t))
                }
                None => {
                    let p = pin.unwrap_or(f.point(a));
                    (End::Point(p), End::Point(p))
                }
            }
        }
    };
    let mut i = a;
    let mut guess = b - a;
    loop {
        // The points of this piece: a..=j for the first, i+1..=j after (point i belongs to
        // the piece before, whose end it lies near).
        let lo = if i == a { a } else { i + 1 };
        if let Some(c) = f.fit(lo, b, i, st, end, true) {
            out.push(Piece {
                lo,
                hi: b,
                origin: i,
                start: st,
                end,
                controls: c.controls,
                error: c.max_error,
            });
            return;
        }
        let from = st;
        let found = if b > i + 1 {
            longest(f, i, b - 1, guess, |f, j, verify| {
                // The joint read off a window as long as the piece, or, where the curve
                // changes within that (an inflection, a bend of another radius), off one
                // an eighth or a thirty-second as long (the families test: at 1.3 times the
                // noise, an S-curve's two arcs took three pieces without the shortest).
                let len = f.arc(j) - f.arc(i);
                at_joint(f, j, len, (wa, wb), |f, p, t| {
                    f.fit(lo, j, i, from, End::Tangent(p, -t), verify)
                        .map(|c| (c, End::Tangent(p, t)))
                })
            })
        } else {
            None
        };
        // Where this piece leaves less than itself to cover and the rest does not fit one
        // piece, the run may still end in two: the last as long as fits back from the end,
        // the one before up to it. The greedy piece, stretched to its limit, can leave the
        // last a stub that cannot turn from its joint's tangent to the run's end.
        if let Some((next, _, next_st)) = found
            && next < b
            && b - next <= next - i
            && f.fit(next + 1, b, next, next_st, end, false).is_none()
            && let Some(two) = finish_in_two(f, run, i, lo, from, end, next)
        {
            out.extend(two);
            return;
        }
        let (next, c, next_st) = match found {
            Some(x) => x,
            None => {
                // Not even the next point fits from here with this start (a tangent it
                // cannot follow): a straight piece to it, and a corner there.
                let p = match st {
                    End::Free => f.point(i),
                    End::Point(p) | End::Tangent(p, _) => p,
                };
                let j = (i + 1).min(b);
                let q = if j == b {
                    match end {
                        End::Point(q) | End::Tangent(q, _) => q,
                        End::Free => f.point(b),
                    }
                } else {
                    f.point(j)
                };
                let controls = [p, p.lerp_to(q, 1.0 / 3.0), p.lerp_to(q, 2.0 / 3.0), q];
                if j == b {
                    out.push(Piece {
                        lo,
                        hi: b,
                        origin: i,
                        start: st,
                        end: End::Point(q),
                        controls,
                        error: 0.0,
                    });
                    return;
                }
                let c = cubic::CubicFit {
                    controls,
                    max_error: 0.0,
                };
                (j, c, End::Point(q))
            }
        };
        out.push(Piece {
            lo,
            hi: next,
            origin: i,
            start: st,
            // The end it was fitted to: the joint's tangent points back along it.
            end: match next_st {
                End::Tangent(p, t) => End::Tangent(p, -t),
                other => other,
            },
            controls: c.controls,
            error: c.max_error,
        });
        guess = next - i;
        i = next;
        st = next_st;
    }
}

/// The first success of `try_fit` at the joint at point `j` of a piece `len` long, read
/// off windows (within `wa..=wb`) of half-lengths as long as the piece, an eighth and a
/// thirty-second of it, in that order, none under [`CORNER_WINDOW`] tolerances (the same
/// half-length is not tried twice). `try_fit` gets the joint's position and unit tangent.
fn at_joint<V: Vector, T>(
    f: &mut cubic::Fitter<V>,
    j: usize,
    len: f64,
    (wa, wb): (usize, usize),
    mut try_fit: impl FnMut(&mut cubic::Fitter<V>, V, V) -> Option<T>,
) -> Option<T> {
    let least = CORNER_WINDOW * f.tolerance();
    let wide = (len / 2.0).max(least);
    let narrow = (len / 8.0).max(least);
    let narrower = (len / 32.0).max(least);
    let k = 1 + usize::from(narrow < wide) + usize::from(narrower < narrow);
    for half in [wide, narrow, narrower].into_iter().take(k) {
        let Some((p, t)) = joint(f, j, half, wa, wb) else {
            continue;
        };
        if let Some(x) = try_fit(f, p, t) {
            return Some(x);
        }
    }
    None
}

/// The run's points from `i` (the piece's first being `lo`, its start `from`) to its end
/// covered by two pieces, if they can be, where one from `i` reaches `reach` and the rest
/// does not fit one. The last piece's start is searched down from the end as [`longest`]
/// searches up, from half the greedy piece's length (a stub may not fit where a longer
/// piece does: it cannot turn from its joint's tangent to the end's). Between the lowest
/// start that fits and `reach`, both pieces fit where a piece fits when shortened; the
/// joint goes halfway, so that neither piece is a stub at its limit, or at the lowest
/// start where the halfway joint fails.
fn finish_in_two<V: Vector>(
    f: &mut cubic::Fitter<V>,
    run: Run,
    i: usize,
    lo: usize,
    from: End<V>,
    end: End<V>,
    reach: usize,
) -> Option<[Piece<V>; 2]> {
    let Run { b, wa, wb, .. } = run;
    // The last piece from joint j, with the joint.
    let last = |f: &mut cubic::Fitter<V>, j: usize, verify: bool| {
        let len = f.arc(b) - f.arc(j);
        at_joint(f, j, len, (wa, wb), |f, p, t| {
            f.fit(j + 1, b, j, End::Tangent(p, t), end, verify)
                .map(|c| (c, (p, t)))
        })
    };
    let pair = |f: &mut cubic::Fitter<V>, j: usize, c: CubicFit<V>, (p, t): (V, V)| {
        let first = f.fit(lo, j, i, from, End::Tangent(p, -t), true)?;
        Some([
            Piece {
                lo,
                hi: j,
                origin: i,
                start: from,
                end: End::Tangent(p, -t),
                controls: first.controls,
                error: first.max_error,
            },
            Piece {
                lo: j + 1,
                hi: b,
                origin: j,
                start: End::Tangent(p, t),
                end,
                controls: c.controls,
                error: c.max_error,
            },
        ])
    };
    // Distances back from the end: the joint at b - d.
    let guess = ((reach - i) / 2).max(1);
    let (d, c, at) = longest(f, 0, b - i - 1, guess, |f, d, verify| {
        last(f, b - d, verify)
    })?;
    let lowest = b - d;
    let mid = lowest + reach.saturating_sub(lowest) / 2;
    if mid > lowest
        && let Some(two) = last(f, mid, true).and_then(|(c, at)| pair(f, mid, c, at))
    {
        return Some(two);
    }
    pair(f, lowest, c, at)
}

/// The largest `j` in `i + 1..=top` for which `trial` accepts the piece ending there,
/// with what it returned: galloping up from `i + guess`, halving down, then bisecting (to
/// within 1/64 of the piece), the trials on the sample of the points, the winner checked
/// at every point (and the search continued below it if that fails).
fn longest<V: Vector, T>(
    f: &mut cubic::Fitter<V>,
    i: usize,
    top: usize,
    guess: usize,
    mut trial: impl FnMut(&mut cubic::Fitter<V>, usize, bool) -> Option<(CubicFit<V>, T)>,
) -> Option<(usize, CubicFit<V>, T)> {
    if top <= i {
        return None;
    }
    let (mut ok_at, mut bad_at) = (i, top + 1);
    let mut j = (i + guess).clamp(i + 1, top);
    while trial(f, j, false).is_some() {
        ok_at = j;
        if j == top {
            break;
        }
        j = (i + 2 * (j - i)).min(top);
    }
    if ok_at < j {
        bad_at = j;
    }
    loop {
        while ok_at == i {
            let j = i + (bad_at - i) / 2;
            if j == i {
                break;
            }
            if trial(f, j, false).is_some() {
                ok_at = j;
            } else {
                bad_at = j;
            }
        }
        while ok_at > i && bad_at - ok_at > 1 && bad_at - ok_at > (ok_at - i) / 64 {
            let mid = ok_at + (bad_at - ok_at) / 2;
            if trial(f, mid, false).is_some() {
                ok_at = mid;
            } else {
                bad_at = mid;
            }
        }
        if ok_at == i {
            return None;
        }
        if let Some((c, t)) = trial(f, ok_at, true) {
            return Some((ok_at, c, t));
        }
        bad_at = ok_at;
        ok_at = i;
    }
}

/// The joint at point `j`: where a cubic fitted freely to the points within arc length
/// `half` of it (two points each side at least, within `wa..=wb`) passes nearest the
/// point, and its unit tangent there. The point is inside that fit, where a least-squares
/// curve is best determined, so position and tangent average the noise of the whole
/// window.
fn joint<V: Vector>(
    f: &mut cubic::Fitter<V>,
    j: usize,
    half: f64,
    wa: usize,
    wb: usize,
) -> Option<(V, V)> {
    let sj = f.arc(j);
    let mut lo = f.first_at_or_after(sj - half).clamp(wa, j);
    let mut hi = f
        .first_at_or_after(sj + half + f64::MIN_POSITIVE)
        .saturating_sub(1);
    hi = hi.clamp(j, wb);
    lo = lo.min(j.saturating_sub(2).max(wa));
    hi = hi.max((j + 2).min(wb));
    if hi <= lo + 1 {
        return None;
    }
    let (c, _) = f.least_squares(lo, hi, lo, End::Free, End::Free)?;
    let (s0, s1) = (f.arc(lo), f.arc(hi));
    let u0 = if s1 > s0 {
        (sj - s0) / (s1 - s0)
    } else {
        (j - lo) as f64 / (hi - lo) as f64
    };
    let (u, _) = cubic::newton(&c, f.point(j), u0, 8);
    let c = CubicBez { points: c };
    let d = c.eval_derivative(u);
    let l = d.length();
    (l > 0.0 && l.is_finite()).then(|| (c.eval(u), d / l))
}
