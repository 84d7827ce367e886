//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod scan;

use batten::basis;
use batten::{Basis, CustomBasis, Tension};

/// Every kind of basis, with two cardinal tensions and a user matrix whose inverse is
/// computed numerically (the Bezier matrix transposed, rows swapped, times H).
pub fn bases() -> Vec<Basis> {
    let mut m = basis::BEZIER.transpose();
    m.0.swap(0, 3);
    let custom = CustomBasis::new(m * basis::HERMITE).unwrap();
    vec![
        Basis::Monomial,
        Basis::Hermite,
        Basis::Bezier,
        Basis::CatmullRom,
        Basis::Cardinal(Tension::new(0.3).unwrap()),
        Basis::Cardinal(Tension::new(-1.25).unwrap()),
        Basis::BSpline,
        Basis::Custom(custom),
    ]
}

/// A xorshift64 generator: deterministic data for tests that print measurements.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// The length of a segment's control polygon (an arc's: of its exact rational pieces), the
/// `L` of the movement bound of `continuity::enforce`.
pub fn polygon_length(s: &batten::Segment) -> f64 {
    let poly = |p: &[batten::DVec3]| p.windows(2).map(|w| w[0].distance(w[1])).sum::<f64>();
    match s {
        batten::Segment::Arc(a) => a.to_rational().iter().map(|r| poly(&r.points())).sum(),
        s => s.control_points().map_or(0.0, |p| poly(&p)),
    }
}

/// Says loudly that a corpus test found no corpus: in CI (`CI` set, as `.ci/run` runs)
/// that is a failure, since CI always has `../shared/corpus`; elsewhere the test is
/// skipped with this line on standard error.
pub fn corpus_missing(what: &str) {
    let msg = format!("BATTEN_CORPUS is not set or is not a directory: {what}");
    if std::env::var_os("CI").is_some_and(|v| !v.is_empty()) {
        panic!("{msg} (CI must have the corpus)");
    }
    eprintln!("{msg} skipped");
}
pub mod ezdxf;

/// The distance from every point to the nearest of the segments, by exact nearest points
/// (independent of the fitter's own error): candidate segments nearest first by bounding
/// box, stopping when the next box is farther than the best distance found.
pub fn deviations(points: &[batten::DVec3], segs: &[batten::Segment]) -> Vec<f64> {
    use batten::measure::{bounds, nearest};
    let boxes: Vec<(batten::DVec3, batten::DVec3)> = segs.iter().map(bounds).collect();
    let mut order: Vec<(f64, usize)> = Vec::with_capacity(segs.len());
    points
        .iter()
        .map(|p| {
            order.clear();
            order.extend(
                boxes
                    .iter()
                    .map(|b| (p.clamp(b.0, b.1) - *p).length())
                    .zip(0..),
            );
            order.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut best = f64::INFINITY;
            for &(d, i) in &order {
                if d > best {
                    break;
                }
                best = best.min(nearest(&segs[i], *p).1);
            }
            best
        })
        .collect()
}
