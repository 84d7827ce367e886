//! Generated scans for the curve fitter: a known shape sampled densely along its arc length
//! and moved by Gaussian noise, with the tolerance a stated multiple of the largest noise
//! and the fewest cubics that can meet it. Used by tests/fit_families.rs and benches/fit.rs
//! (through `#[path]`), so it depends on nothing but batten.

#![allow(dead_code)]

use batten::DVec3;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// A shape to scan. Every shape is about 20 units across (its larger bounding-box side),
/// the `size` the noise is a fraction of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A straight line 20 long.
    Line,
    /// A circular arc of radius 10 sweeping this many degrees.
    Arc(f64),
    /// A circle of radius 10, closed.
    Circle,
    /// An ellipse 20 x 5, closed.
    Ellipse,
    /// A rectangle 20 x 10, closed.
    Rectangle,
    /// An equilateral triangle of side 20, closed.
    Triangle,
    /// A regular hexagon 20 across its corners, closed.
    Hexagon,
    /// Two quarter circles of radius 10 turning opposite ways.
    SCurve,
    /// An Archimedean spiral of one and a half turns, radius 2 to 10.
    Spiral,
}

impl Shape {
    /// Every family the tests and the table cover.
    pub const ALL: [Shape; 14] = [
        Shape::Line,
        Shape::Arc(30.0),
        Shape::Arc(60.0),
        Shape::Arc(90.0),
        Shape::Arc(120.0),
        Shape::Arc(170.0),
        Shape::Arc(180.0),
        Shape::Circle,
        Shape::Ellipse,
        Shape::Rectangle,
        Shape::Triangle,
        Shape::Hexagon,
        Shape::SCurve,
        Shape::Spiral,
    ];

    /// A short name for tables.
    pub fn name(self) -> String {
        match self {
            Shape::Line => "line".into(),
            Shape::Arc(180.0) => "semicircle".into(),
            Shape::Arc(d) => format!("arc {d}deg"),
            Shape::Circle => "circle".into(),
            Shape::Ellipse => "ellipse 20x5".into(),
            Shape::Rectangle => "rectangle".into(),
            Shape::Triangle => "triangle".into(),
            Shape::Hexagon => "hexagon".into(),
            Shape::SCurve => "S-curve".into(),
            Shape::Spiral => "spiral".into(),
        }
    }

    /// Whether the scan is a closed loop.
    pub fn closed(self) -> bool {
        matches!(
            self,
            Shape::Circle | Shape::Ellipse | Shape::Rectangle | Shape::Triangle | Shape::Hexagon
        )
    }

    /// The fewest cubics known to meet a tolerance above the noise: one per line, per arc
    /// of up to 90 degrees and per polygon side, four per circle or ellipse. For the spiral,
    /// one per 90 degrees of turning (a cubic meets a quarter of a circle of the spiral's
    /// smallest radius to 2.7e-4 of it, so this many always suffice; it is an upper bound
    /// on the minimum, not the minimum).
    pub fn known_min(self) -> usize {
        match self {
            Shape::Line => 1,
            Shape::Arc(d) => (d / 90.0 - 1e-9).ceil() as usize,
            Shape::Circle | Shape::Ellipse | Shape::Rectangle => 4,
            Shape::Triangle => 3,
            Shape::Hexagon => 6,
            Shape::SCurve => 2,
            Shape::Spiral => 6,
        }
    }

    /// The smallest radius of curvature of a smooth shape (infinite for a line; polygons
    /// have their corners instead).
    pub fn min_radius(self) -> f64 {
        match self {
            Shape::Line | Shape::Rectangle | Shape::Triangle | Shape::Hexagon => f64::INFINITY,
            Shape::Arc(_) | Shape::Circle | Shape::SCurve => 10.0,
            // b^2 / a at the ends of the major axis.
            Shape::Ellipse => 2.5 * 2.5 / 10.0,
            // At the inner end, r = 2 with dr/dtheta = 8 / (3 pi): (r^2 + r'^2)^1.5 /
            // (r^2 + 2 r'^2).
            Shape::Spiral => {
                let (r, d) = (2.0f64, 8.0 / (3.0 * PI));
                (r * r + d * d).powf(1.5) / (r * r + 2.0 * d * d)
            }
        }
    }

    /// The shortest side of a polygon (infinite for smooth shapes).
    pub fn min_side(self) -> f64 {
        match self {
            Shape::Rectangle | Shape::Hexagon => 10.0,
            Shape::Triangle => 20.0,
            _ => f64::INFINITY,
        }
    }

    /// The corners of the shape (none for smooth ones).
    pub fn corners(self) -> Vec<DVec3> {
        let v = |x: f64, y: f64| DVec3::new(x, y, 0.0);
        match self {
            Shape::Rectangle => vec![v(0.0, 0.0), v(20.0, 0.0), v(20.0, 10.0), v(0.0, 10.0)],
            Shape::Triangle => vec![v(0.0, 0.0), v(20.0, 0.0), v(10.0, 10.0 * 3f64.sqrt())],
            Shape::Hexagon => (0..6)
                .map(|k| {
                    let a = k as f64 * TAU / 6.0;
                    v(10.0 * a.cos(), 10.0 * a.sin())
                })
                .collect(),
            _ => Vec::new(),
        }
    }

    /// The point at `t` in `[0, 1]` along the shape (not by arc length).
    pub fn at(self, t: f64) -> DVec3 {
        let v = |x: f64, y: f64| DVec3::new(x, y, 0.0);
        let polygon = |c: &[DVec3], t: f64| {
            let n = c.len() as f64;
            let k = ((t * n).floor() as usize).min(c.len() - 1);
            let f = t * n - k as f64;
            c[k].lerp(c[(k + 1) % c.len()], f)
        };
        match self {
            Shape::Line => v(20.0 * t, 0.0),
            Shape::Arc(d) => {
                let a = t * d.to_radians();
                v(10.0 * a.cos(), 10.0 * a.sin())
            }
            Shape::Circle => v(10.0 * (t * TAU).cos(), 10.0 * (t * TAU).sin()),
            Shape::Ellipse => v(10.0 * (t * TAU).cos(), 2.5 * (t * TAU).sin()),
            Shape::Rectangle | Shape::Triangle | Shape::Hexagon => polygon(&self.corners(), t),
            Shape::SCurve => {
                if t < 0.5 {
                    let a = PI + 2.0 * t * FRAC_PI_2;
                    v(10.0 + 10.0 * a.cos(), 10.0 * a.sin())
                } else {
                    let a = FRAC_PI_2 - (2.0 * t - 1.0) * FRAC_PI_2;
                    v(10.0 + 10.0 * a.cos(), -20.0 + 10.0 * a.sin())
                }
            }
            Shape::Spiral => {
                let a = t * 3.0 * PI;
                let r = 2.0 + 8.0 * t;
                v(r * a.cos(), r * a.sin())
            }
        }
    }

    /// Points every `step` of arc length along the shape (the last one before a closed
    /// shape's start), exactly on it.
    pub fn sample(self, step: f64) -> Vec<DVec3> {
        // A table of the shape at fine steps of t, its arc length, then points at equal
        // arc length by interpolating t (so each point is on the shape, not on a chord).
        const N: usize = 1 << 16;
        let table: Vec<DVec3> = (0..=N).map(|k| self.at(k as f64 / N as f64)).collect();
        let mut len = vec![0.0; N + 1];
        for k in 1..=N {
            len[k] = len[k - 1] + table[k].distance(table[k - 1]);
        }
        let total = len[N];
        let count = if self.closed() {
            (total / step).round().max(3.0) as usize
        } else {
            (total / step).round().max(1.0) as usize + 1
        };
        let div = if self.closed() { count } else { count - 1 } as f64;
        let mut out = Vec::with_capacity(count);
        let mut k = 0;
        for i in 0..count {
            let target = total * i as f64 / div;
            while k + 1 < N && len[k + 1] < target {
                k += 1;
            }
            let f =
                ((target - len[k]) / (len[k + 1] - len[k]).max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            out.push(self.at((k as f64 + f) / N as f64));
        }
        out
    }
}

/// A generated scan.
#[derive(Clone, Debug)]
pub struct Scan {
    /// The shape scanned.
    pub shape: Shape,
    /// The noisy points.
    pub points: Vec<DVec3>,
    /// The noise's standard deviation (per coordinate).
    pub sigma: f64,
    /// The largest noise vector's length.
    pub max_noise: f64,
    /// The tolerance to fit with: `factor` times `max_noise`.
    pub tolerance: f64,
}

/// The size every shape has (its larger bounding-box side).
pub const SIZE: f64 = 20.0;

/// Scans `shape` with noise of standard deviation `sigma_frac * SIZE` per coordinate,
/// `density` points per sigma of arc length, and the tolerance `factor` times the largest
/// noise vector drawn. Deterministic in `seed`.
pub fn scan(shape: Shape, sigma_frac: f64, density: f64, factor: f64, seed: u64) -> Scan {
    let sigma = sigma_frac * SIZE;
    let mut points = shape.sample(sigma / density);
    let mut rng = Gauss::new(seed);
    let mut max_noise = 0.0f64;
    for p in &mut points {
        let n = DVec3::new(rng.next() * sigma, rng.next() * sigma, 0.0);
        max_noise = max_noise.max(n.length());
        *p += n;
    }
    Scan {
        shape,
        points,
        sigma,
        max_noise,
        tolerance: factor * max_noise,
    }
}

/// Standard normal deviates (Box-Muller over xorshift64).
struct Gauss {
    state: u64,
    spare: Option<f64>,
}

impl Gauss {
    fn new(seed: u64) -> Self {
        Gauss {
            state: seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1,
            spare: None,
        }
    }

    fn unit(&mut self) -> f64 {
        self.state ^= self.state << 13;
        self.state ^= self.state >> 7;
        self.state ^= self.state << 17;
        ((self.state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn next(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u, v) = (self.unit(), self.unit());
        let r = (-2.0 * u.ln()).sqrt();
        self.spare = Some(r * (TAU * v).sin());
        r * (TAU * v).cos()
    }
}
