//! Fitting at the noise floor: generated scans of every family (tests/common/scan.rs), at
//! every noise level, density and tolerance of the grid, fitted with free ends as a scan
//! user would. For each: the segment count against the known minimum, the corners against
//! the shape's, and every point's distance to the output by exact nearest points. A second
//! test compares the count with a dynamic program over breakpoints on inputs of up to 500
//! points. Both print their tables (`--nocapture`); BENCHMARKS.md carries the first. A
//! third fits one closed scan from 62 starting points.
//!
//! The full grid runs in a release build (`.ci/run` does); a debug build runs the sparser
//! half of it.
//!
//! Every case must meet the segment floor. Where a shape's corners are not resolved at its
//! noise ([`corners_unresolved`]) a miss of the true corners is a listed shortfall: printed,
//! not failed; any other miss fails the test. The oracle test lists, the same way, the
//! cases at a tolerance its shape does not resolve.

mod common;

use batten::DVec3;
use batten::fit::{End, FitOptions, fit, fit_cubic, noise};
use common::deviations;
use common::scan::{SIZE, Scan, Shape, scan};

/// Noise standard deviations, as fractions of the shape's size.
const SIGMAS: [f64; 3] = [0.0005, 0.002, 0.01];
/// Points per sigma of arc length.
const DENSITIES: [f64; 3] = [1.0, 5.0, 20.0];
/// Tolerances, as multiples of the largest noise.
const FACTORS: [f64; 3] = [1.3, 2.0, 3.0];

struct Row {
    shape: Shape,
    sigma: f64,
    density: f64,
    factor: f64,
    points: usize,
    count: usize,
    corners_found: usize,
    corners_true: usize,
    corners_ok: bool,
    worst: f64,
    /// The noise sigma `batten::fit::noise` measured, over the true one.
    noise_ratio: f64,
}

fn options(sc: &Scan) -> FitOptions {
    FitOptions::default()
        .with_tolerance(sc.tolerance)
        .with_free_ends(true)
}

fn run(shape: Shape, sigma: f64, density: f64, factor: f64, seed: u64) -> Row {
    let sc = scan(shape, sigma, density, factor, seed);
    let f = fit(&sc.points, shape.closed(), &options(&sc)).unwrap();
    let segs = &f.subpath().segments;
    let d = deviations(&sc.points, segs);
    let worst = d.iter().copied().fold(0.0, f64::max) / sc.tolerance;
    // Each true corner has one found corner within the corner window (three tolerances)
    // and there are no others.
    let truth = shape.corners();
    let found: Vec<DVec3> = f.corners.iter().map(|&i| sc.points[i]).collect();
    let near = 3.0 * sc.tolerance + 3.0 * sc.sigma;
    let corners_ok = found.len() == truth.len()
        && truth
            .iter()
            .all(|c| found.iter().filter(|p| p.distance(*c) <= near).count() == 1);
    Row {
        shape,
        sigma,
        density,
        factor,
        points: sc.points.len(),
        count: segs.len(),
        corners_found: found.len(),
        corners_true: truth.len(),
        corners_ok,
        worst,
        noise_ratio: noise(&sc.points, shape.closed()).map_or(f64::NAN, |n| n.sigma) / sc.sigma,
    }
}

/// Whether a case may miss the true corners: every case must meet the segment floor.
/// An ellipse whose ends curve with a radius under four sigmas of the noise (the 20 x 5
/// ellipse at 1 %: radius 0.625, sigma 0.2), scanned at one point per sigma of length,
/// has a dozen points around each end, and the noise of the turns there (4 to 10 degrees)
/// can make an end look as sharp as a corner by every test of `fit::shape::corners` (no
/// case of 87 over seeds 1 to 29, but the grid's own seed at 1.3 times the noise). There
/// the points cannot tell the end from a corner: two lines meeting at it fit the 27 points
/// of a corner window to an rms of 0.19 (noise sigma 0.2), closer than a cubic fitted to
/// them freely (0.21). Its corners are printed, not checked. Denser scans of it, and
/// polygons at every density, are checked: no corner on the ellipse, every corner of a
/// polygon.
fn corners_unresolved(r: &Row) -> bool {
    r.shape.min_radius() < 4.0 * r.sigma * SIZE && r.density < 2.0
}

/// Runs the cases on two threads, in order.
fn run_all(cases: &[(Shape, f64, f64, f64)]) -> Vec<Row> {
    let half = cases.len().div_ceil(2);
    std::thread::scope(|s| {
        let parts: Vec<_> = cases
            .chunks(half.max(1))
            .enumerate()
            .map(|(k, part)| {
                s.spawn(move || {
                    part.iter()
                        .enumerate()
                        .map(|(i, &(sh, sg, de, fa))| {
                            run(sh, sg, de, fa, (k * half + i) as u64 + 1)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        parts.into_iter().flat_map(|p| p.join().unwrap()).collect()
    })
}

#[test]
#[ignore = "slow: the grid of generated scans (about a minute in release); CI runs it in release"]
fn families_meet_the_fewest_segments_the_true_corners_and_the_tolerance() {
    let full = !cfg!(debug_assertions);
    let mut cases = Vec::new();
    for shape in Shape::ALL {
        for sigma in SIGMAS {
            for density in DENSITIES {
                // A debug build leaves out the densest scans (hundreds of thousands of
                // points).
                if !full && (density > 5.0 || sigma < 0.002) {
                    continue;
                }
                for factor in FACTORS {
                    cases.push((shape, sigma, density, factor));
                }
            }
        }
    }
    let rows = run_all(&cases);
    println!(
        "| shape | sigma % | pts/sigma | tol/noise | points | segments | min | corners | worst/tol |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut failures = Vec::new();
    let mut shortfalls = 0;
    for r in &rows {
        let min = r.shape.known_min();
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {}/{} | {:.3} |",
            r.shape.name(),
            r.sigma * 100.0,
            r.density,
            r.factor,
            r.points,
            r.count,
            min,
            r.corners_found,
            r.corners_true,
            r.worst
        );
        let what = format!(
            "{} sigma {} density {} factor {}",
            r.shape.name(),
            r.sigma,
            r.density,
            r.factor
        );
        if r.count as f64 > 1.25 * min as f64 {
            failures.push(format!("{what}: {} segments, minimum {min}", r.count));
        }
        if !r.corners_ok && corners_unresolved(r) {
            shortfalls += 1;
            println!("  shortfall: corners at a tolerance the shape does not resolve");
        } else if !r.corners_ok {
            failures.push(format!(
                "{what}: {} corners found, {} true",
                r.corners_found, r.corners_true
            ));
        }
        // The noise measured off the points is the generator's, within three standard
        // errors of the estimate (the median of n exponential draws has a relative error
        // of 2.9 / sqrt(n), its square root half that) and a tenth for the bias of
        // neighbouring differences sharing points.
        let bound = 0.1 + 3.0 * 1.44 / (r.points as f64).sqrt();
        if (r.noise_ratio - 1.0).abs() > bound {
            failures.push(format!(
                "{what}: noise measured at {} of the true",
                r.noise_ratio
            ));
        }
        // nearest() is accurate to about 1e-12 of the drawing.
        if r.worst > 1.0 + 1e-9 {
            failures.push(format!("{what}: a point at {} tolerances", r.worst));
        }
    }
    // The summary: per family, over the grid.
    println!();
    println!("{} cases, {shortfalls} listed shortfalls", rows.len());
    println!(
        "| shape | known min | segments (worst) | segments (mean) | corners right | worst distance / tol | noise measured / true |"
    );
    println!("|---|---|---|---|---|---|---|");
    for shape in Shape::ALL {
        let mine: Vec<&Row> = rows.iter().filter(|r| r.shape == shape).collect();
        let worst = mine.iter().map(|r| r.count).max().unwrap_or(0);
        let mean = mine.iter().map(|r| r.count as f64).sum::<f64>() / mine.len() as f64;
        let right = mine.iter().filter(|r| r.corners_ok).count();
        let dev = mine.iter().map(|r| r.worst).fold(0.0, f64::max);
        let lo = mine
            .iter()
            .map(|r| r.noise_ratio)
            .fold(f64::INFINITY, f64::min);
        let hi = mine.iter().map(|r| r.noise_ratio).fold(0.0, f64::max);
        println!(
            "| {} | {} | {} | {:.2} | {}/{} | {:.3} | {lo:.2} to {hi:.2} |",
            shape.name(),
            shape.known_min(),
            worst,
            mean,
            right,
            mine.len(),
            dev
        );
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The fewest pieces covering the points in order when every piece is a cubic fitted
/// freely (ends and tangents its own, no continuity with its neighbours) by
/// [`fit_cubic`], the routine `fit` uses: a dynamic program over every pair of breakpoints.
/// A chain that is G1 at its joints cannot use fewer, so this bounds what `fit` can reach.
fn fewest_free_pieces(points: &[DVec3], tol: f64) -> usize {
    let n = points.len();
    // best[k]: fewest pieces covering points[..k].
    let mut best = vec![usize::MAX; n + 1];
    best[0] = 0;
    for k in 1..=n {
        for i in 0..k {
            if best[i] == usize::MAX || best[i] + 1 >= best[k] {
                continue;
            }
            if fit_cubic(&points[i..k], End::Free, End::Free, tol).is_some() {
                best[k] = best[i] + 1;
            }
        }
    }
    best[n]
}

#[test]
#[ignore = "slow: a quadratic number of fits per input; CI runs it in release"]
fn counts_within_a_tenth_of_the_dynamic_programming_oracle() {
    let full = !cfg!(debug_assertions);
    println!("| shape | sigma % | tol/noise | points | segments | oracle |");
    println!("|---|---|---|---|---|---|");
    let mut failures = Vec::new();
    let mut seed = 1000;
    for shape in Shape::ALL {
        for (sigma, density) in [(0.01, 1.0), (0.005, 1.0), (0.01, 2.0)] {
            for factor in FACTORS {
                seed += 1;
                let sc = scan(shape, sigma, density, factor, seed);
                if sc.points.len() > 500 || (!full && sc.points.len() > 150) {
                    continue;
                }
                let f = fit(&sc.points, shape.closed(), &options(&sc)).unwrap();
                // The oracle between the corners fit found (a closed input without
                // corners is cut at its first point, as fit cuts it).
                let mut cuts = f.corners.clone();
                let pts = &sc.points;
                let oracle = if cuts.is_empty() {
                    let mut ring = pts.clone();
                    if shape.closed() {
                        ring.push(pts[0]);
                    }
                    let free = fewest_free_pieces(&ring, sc.tolerance);
                    // A loop that is G1 at its seam too is two pieces at least: one cubic
                    // whose end meets its start with the same tangent direction has
                    // P1 - P0 and P3 - P2 pointing the same way from P0 = P3, so P1 and P2
                    // lie on one line through P0 with P0 between them, and the curve
                    // P0 + 3t(1-t)((1-t)(P1 - P0) + t(P2 - P0)) stays on that line.
                    if shape.closed() { free.max(2) } else { free }
                } else {
                    let m = pts.len();
                    let mut total = 0;
                    let runs: Vec<(usize, usize)> = if shape.closed() {
                        cuts.push(cuts[0] + m);
                        cuts.windows(2).map(|w| (w[0], w[1])).collect()
                    } else {
                        let mut c = vec![0];
                        c.extend(&cuts);
                        c.push(m - 1);
                        c.windows(2).map(|w| (w[0], w[1])).collect()
                    };
                    for (a, b) in runs {
                        let run: Vec<DVec3> = (a..=b).map(|k| pts[k % m]).collect();
                        total += fewest_free_pieces(&run, sc.tolerance);
                    }
                    total
                };
                let count = f.subpath().segments.len();
                println!(
                    "| {} | {} | {} | {} | {} | {} |",
                    shape.name(),
                    sigma * 100.0,
                    factor,
                    pts.len(),
                    count,
                    oracle
                );
                let corners_unresolved = shape.min_radius() < 1.5 * sc.tolerance
                    || shape.min_side() < 4.0 * sc.tolerance;
                if count as f64 > 1.1 * oracle as f64 && corners_unresolved {
                    println!("  shortfall: at a tolerance the shape does not resolve");
                } else if count as f64 > 1.1 * oracle as f64 {
                    failures.push(format!(
                        "{} sigma {sigma} factor {factor}: {count} segments, oracle {oracle}",
                        shape.name()
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `FitOptions::noise_factor` (the CLI's `--fit auto`) on every family at 0.2 % noise and
/// five points per sigma: the tolerance it sets lies in the grid's range (1.3 to 3 times
/// the largest noise drawn), the count meets the floor, the corners are the shape's and
/// every point is within the tolerance set.
#[test]
fn a_tolerance_from_the_measured_noise_fits_every_family() {
    let mut failures = Vec::new();
    for (k, shape) in Shape::ALL.into_iter().enumerate() {
        let sc = scan(shape, 0.002, 5.0, 2.0, 500 + k as u64);
        let opts = FitOptions::default()
            .with_tolerance(0.0)
            .with_noise_factor(Some(2.0))
            .with_free_ends(true);
        let f = fit(&sc.points, shape.closed(), &opts).unwrap();
        let segs = &f.subpath().segments;
        let worst = deviations(&sc.points, segs).into_iter().fold(0.0, f64::max);
        let factor = f.tolerance / sc.max_noise;
        println!(
            "{}: tolerance {:.4} ({factor:.2} x the largest noise), {} segments (min {}), {} corners, worst {:.3} tol",
            shape.name(),
            f.tolerance,
            segs.len(),
            shape.known_min(),
            f.corners.len(),
            worst / f.tolerance
        );
        if !(1.3..=3.0).contains(&factor) {
            failures.push(format!("{}: tolerance {factor} x the noise", shape.name()));
        }
        if segs.len() as f64 > 1.25 * shape.known_min() as f64 {
            failures.push(format!("{}: {} segments", shape.name(), segs.len()));
        }
        if f.corners.len() != shape.corners().len() {
            failures.push(format!("{}: {} corners", shape.name(), f.corners.len()));
        }
        if worst > f.tolerance * (1.0 + 1e-9) {
            failures.push(format!("{}: a point at {worst}", shape.name()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Where a closed scan starts does not decide its count: the 20 x 5 ellipse at 0.5 % noise,
/// one point per sigma, tolerance 1.3 times the largest noise (the oracle test's case, 2
/// pieces at the fewest), started at each of 62 points spread around it. From one end of
/// the ellipse the greedy covering alone takes 3 (each piece stops short of the next end):
/// 15 of the 62 took 2 before `fit` tried other seams and merged neighbours, 59 after.
#[test]
fn a_closed_scan_takes_the_fewest_pieces_from_almost_any_start() {
    let sc = scan(Shape::Ellipse, 0.005, 1.0, 1.3, 1076);
    let n = sc.points.len();
    let mut counts = std::collections::BTreeMap::new();
    for start in (0..n).step_by(n / 60) {
        let mut p = sc.points.clone();
        p.rotate_left(start);
        let f = fit(&p, true, &options(&sc)).unwrap();
        let worst = deviations(&p, &f.subpath().segments)
            .into_iter()
            .fold(0.0, f64::max);
        assert!(
            worst <= sc.tolerance * (1.0 + 1e-9),
            "start {start}: {worst}"
        );
        *counts.entry(f.subpath().segments.len()).or_insert(0usize) += 1;
    }
    println!("pieces: starts {counts:?}");
    let two = counts.get(&2).copied().unwrap_or(0);
    let total: usize = counts.values().sum();
    assert!(counts.keys().all(|&k| k <= 3), "{counts:?}");
    assert!(
        two * 10 >= total * 9,
        "2 pieces from {two} of {total} starts: {counts:?}"
    );
}
