//! Inputs shared by the flattening benches (`benches/curves.rs`) and
//! `examples/flatten_counts.rs`, so that the counts in BENCHMARKS.md are of the curves the
//! benches time.

use batten::{Arc, DVec2, RationalBezier};
use std::f64::consts::PI;

/// xorshift64: the same sequence on every machine.
pub struct Rng(pub u64);
impl Rng {
    /// The next number in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A cubic as lyon_geom's segment type.
pub fn to_lyon(c: &[DVec2; 4]) -> lyon_geom::CubicBezierSegment<f64> {
    let p = |v: DVec2| lyon_geom::point(v.x, v.y);
    lyon_geom::CubicBezierSegment {
        from: p(c[0]),
        ctrl1: p(c[1]),
        ctrl2: p(c[2]),
        to: p(c[3]),
    }
}

/// `n` cubics with control points in a 100 x 100 square.
pub fn cubics(n: usize) -> Vec<[DVec2; 4]> {
    let mut r = Rng(0x2545_F491_4F6C_DD1D);
    (0..n)
        .map(|_| core::array::from_fn(|_| DVec2::new(r.next() * 100.0, r.next() * 100.0)))
        .collect()
}

/// An ellipse arc as `(center, radii, rotation, start, sweep)`, the form kurbo's and
/// lyon's arcs take.
pub type ArcParams = (DVec2, DVec2, f64, f64, f64);

/// The mixed flattening input: 500 cubics, 250 elliptic arcs and 250 elliptic arcs (sweeps
/// under pi) that batten gets as rational quadratics; `arcs` holds all 500 arcs' parameters
/// for the peers, which have no rational curves.
pub struct Mix {
    pub cubics: Vec<[DVec2; 4]>,
    pub arcs: Vec<ArcParams>,
    pub batten_arcs: Vec<Arc>,
    pub conics: Vec<RationalBezier<DVec2>>,
}

/// The mix of [`Mix`], the same on every run.
pub fn mix() -> Mix {
    let mut r = Rng(0x9E37_79B9_7F4A_7C15);
    // (center, radii, rotation, start, sweep) of each arc, sweeps under pi for the conics.
    let arcs: Vec<ArcParams> = (0..500)
        .map(|i| {
            let center = DVec2::new(r.next() * 100.0, r.next() * 100.0);
            let radii = DVec2::new(5.0 + r.next() * 45.0, 5.0 + r.next() * 45.0);
            let sweep = if i < 250 {
                (r.next() - 0.5) * 4.0 * PI
            } else {
                0.2 + r.next() * 2.6
            };
            (center, radii, r.next() * PI, r.next() * 2.0 * PI, sweep)
        })
        .collect();
    let batten_arcs: Vec<Arc> = arcs[..250]
        .iter()
        .map(|&(c, rad, rot, start, sweep)| {
            Arc::in_xy([c.x, c.y], [rad.x, rad.y], rot, start, sweep).unwrap()
        })
        .collect();
    let conics: Vec<RationalBezier<DVec2>> = arcs[250..]
        .iter()
        .map(|&(c, rad, rot, start, sweep)| {
            let (x, y) = (
                DVec2::new(rot.cos(), rot.sin()) * rad.x,
                DVec2::new(-rot.sin(), rot.cos()) * rad.y,
            );
            let at = |a: f64| c + x * a.cos() + y * a.sin();
            let h = sweep / 2.0;
            let mid = c + (x * (start + h).cos() + y * (start + h).sin()) / h.cos();
            RationalBezier::new(&[at(start), mid, at(start + sweep)], &[1.0, h.cos(), 1.0]).unwrap()
        })
        .collect();
    Mix {
        cubics: cubics(500),
        arcs,
        batten_arcs,
        conics,
    }
}
