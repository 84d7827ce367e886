//! Segment counts of batten, kurbo and lyon flattening the benchmark's 1000 cubics, and the
//! largest deviation of the curve from each polyline ([`deviation`]); then circular and
//! elliptic arcs, rational quadratics and NURBS circles against the fewest chords that meet
//! the tolerance.
//! `benches/report.sh` prints these into BENCHMARKS.md.

use batten::curve::{ParamCurve, ParamCurveFlatten};
use batten::measure::flatten;
use batten::{Arc, BSpline, CubicBez, DVec2, DVec3, RationalBezier};
use std::f64::consts::{FRAC_1_SQRT_2, PI, TAU};

#[path = "../benches/inputs/flatten.rs"]
#[allow(dead_code)]
mod inputs;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The largest distance from the curve `c` to `poly`: the distance of `c(t)` to the
/// polyline (to every chord, exactly) at 16 samples per chord (at least 1001), then each
/// local maximum of the samples refined by a golden-section search between its two
/// neighbours, so that a bump of the distance between samples is measured at its top, not
/// where a sample happens to fall. (The other way, chord points to the curve, is what
/// tests/measures.rs checks with nearest points; `measure::nearest` can settle on another
/// branch of the curve for points this close to it, so it is not used here.)
fn deviation<C: ParamCurve>(c: &C, poly: &[C::Point]) -> f64 {
    let f = |t: f64| batten::measure::distance_to_polyline(c.eval(t), poly);
    let n = (16 * poly.len()).max(1000);
    let samples: Vec<f64> = (0..=n).map(|k| f(k as f64 / n as f64)).collect();
    let mut worst = samples.iter().copied().fold(0.0, f64::max);
    for k in 1..n {
        if samples[k] >= samples[k - 1] && samples[k] >= samples[k + 1] {
            // Golden-section search for the maximum on [t_{k-1}, t_{k+1}].
            let (mut a, mut b) = ((k - 1) as f64 / n as f64, (k + 1) as f64 / n as f64);
            let g = 0.5 * (5f64.sqrt() - 1.0);
            let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
            let (mut f1, mut f2) = (f(x1), f(x2));
            for _ in 0..40 {
                if f1 >= f2 {
                    (b, x2, f2) = (x2, x1, f1);
                    x1 = b - g * (b - a);
                    f1 = f(x1);
                } else {
                    (a, x1, f1) = (x1, x2, f2);
                    x2 = a + g * (b - a);
                    f2 = f(x2);
                }
            }
            worst = worst.max(f1).max(f2);
        }
    }
    worst
}

/// Chords of batten's flattening of `c` and their largest deviation / `tol` ([`deviation`]).
fn chords<C: ParamCurveFlatten>(c: &C, tol: f64) -> (usize, f64) {
    let mut poly = vec![c.eval(0.0)];
    flatten(c, tol, &mut poly);
    (poly.len() - 1, deviation(c, &poly) / tol)
}

fn main() {
    let mut r = Rng(0x2545_F491_4F6C_DD1D);
    let segs: Vec<[DVec2; 4]> = (0..1000)
        .map(|_| core::array::from_fn(|_| DVec2::new(r.next() * 100.0, r.next() * 100.0)))
        .collect();
    for tol in [0.1, 0.001] {
        let (mut nb, mut nk, mut nl) = (0usize, 0usize, 0usize);
        let (mut wb, mut wk, mut wl) = (0.0f64, 0.0f64, 0.0f64);
        let (mut over_b, mut over_k, mut over_l) = (0usize, 0usize, 0usize);
        for s in &segs {
            let c = CubicBez { points: *s };
            let mut poly = vec![s[0]];
            batten::measure::flatten_bezier(s, tol, &mut poly);
            nb += poly.len() - 1;
            let db = deviation(&c, &poly) / tol;
            wb = wb.max(db);
            over_b += (db > 1.0) as usize;

            let p = |v: DVec2| kurbo::Point::new(v.x, v.y);
            let mut path = kurbo::BezPath::new();
            path.move_to(p(s[0]));
            path.curve_to(p(s[1]), p(s[2]), p(s[3]));
            let mut kp = Vec::new();
            kurbo::flatten(path, tol, |el| match el {
                kurbo::PathEl::MoveTo(q) | kurbo::PathEl::LineTo(q) => {
                    kp.push(DVec2::new(q.x, q.y))
                }
                _ => {}
            });
            nk += kp.len() - 1;
            let dk = deviation(&c, &kp) / tol;
            wk = wk.max(dk);
            over_k += (dk > 1.0) as usize;

            let l = inputs::to_lyon(s);
            let mut lp = vec![s[0]];
            l.for_each_flattened(tol, &mut |seg: &lyon_geom::LineSegment<f64>| {
                lp.push(DVec2::new(seg.to.x, seg.to.y))
            });
            nl += lp.len() - 1;
            let dl = deviation(&c, &lp) / tol;
            wl = wl.max(dl);
            over_l += (dl > 1.0) as usize;
        }
        println!(
            "tol {tol}: segments batten {nb}, kurbo {nk}, lyon {nl}; worst deviation / tol: batten {wb:.6} ({over_b} of 1000 over), kurbo {wk:.6} ({over_k} over), lyon {wl:.6} ({over_l} over)"
        );
    }
    mix();
    arcs();
}

/// Whether the chord between `eval(t0)` and `eval(t1)` traces the curve between them within
/// `tol`: a point moving along the chord, never backward, stays within `tol` of the curve's
/// point at 400 samples in order (the Frechet distance of the piece and its chord, sampled).
/// Each sample admits the chord positions `s` in an interval (the chord's line cut by the
/// disk of radius `tol` around it); the point takes the least position it can.
///
/// The distance alone (each curve point within `tol` of some chord point) admits chords
/// that fold over turns of the curve: across an ellipse 93 x 1 at tolerance 9.9, one chord
/// from tip to tip is within 9.9 of 2.5 turns, though no polyline that follows the curve
/// skips a tip. Where the pieces' chords project forward (small convex pieces), both tests
/// agree.
fn chord_traces(eval: &dyn Fn(f64) -> DVec2, t0: f64, t1: f64, tol: f64) -> bool {
    let (a, b) = (eval(t0), eval(t1));
    let d = b - a;
    let dd = d.length_squared().max(f64::MIN_POSITIVE);
    let mut s = 0.0f64;
    (0..=400).all(|k| {
        let p = eval(t0 + (t1 - t0) * k as f64 / 400.0) - a;
        let along = p.dot(d) / dd;
        let across2 = (p.length_squared() - along * along * dd).max(0.0);
        let room = tol * tol - across2;
        if room < 0.0 {
            return false;
        }
        let half = (room / dd).sqrt();
        s = s.max(along - half);
        s <= (along + half).min(1.0)
    })
}

/// The fewest chords that trace a convex curve within `tol` ([`chord_traces`]),
/// independently of batten's flattener: greedily, each chord the longest (by bisection on
/// its end parameter) that traces its piece; greedy is optimal where a shorter piece of an
/// admissible chord's piece is admissible too, as on convex arcs and on the turns of a thin
/// ellipse.
fn fewest(eval: &dyn Fn(f64) -> DVec2, tol: f64) -> usize {
    let (mut t, mut n) = (0.0, 0);
    while t < 1.0 {
        n += 1;
        if chord_traces(eval, t, 1.0, tol) {
            break;
        }
        let (mut lo, mut hi) = (t, 1.0);
        for _ in 0..50 {
            let m = 0.5 * (lo + hi);
            if chord_traces(eval, t, m, tol) {
                lo = m
            } else {
                hi = m
            }
        }
        t = lo;
    }
    n
}

/// The standard NURBS circle: nine control points, weights 1 and 1/sqrt(2), knots at
/// quarter turns (Piegl and Tiller, The NURBS Book, example 7.2), stretched to `a` x `b`.
fn nurbs_ellipse(a: f64, b: f64) -> BSpline<DVec2> {
    let corners = [
        (1., 0.),
        (1., 1.),
        (0., 1.),
        (-1., 1.),
        (-1., 0.),
        (-1., -1.),
        (0., -1.),
        (1., -1.),
        (1., 0.),
    ];
    let points = corners
        .iter()
        .map(|&(x, y)| DVec2::new(x * a, y * b))
        .collect();
    let weights = (0..9)
        .map(|i| if i % 2 == 1 { FRAC_1_SQRT_2 } else { 1.0 })
        .collect();
    let knots = vec![0., 0., 0., 1., 1., 2., 2., 3., 3., 4., 4., 4.];
    BSpline::new(2, knots, points, Some(weights)).unwrap()
}

/// An arc in the XY plane flattened to 2D points.
fn arcs() {
    let xy = |p: DVec3| DVec2::new(p.x, p.y);
    let mut rows = Vec::new();
    for (name, r, sweep) in [
        ("circle r 10", 10.0, TAU),
        ("arc r 5, 120 deg", 5.0, TAU / 3.0),
        ("circle r 1", 1.0, TAU),
    ] {
        for tol in [0.1, 0.02, 1e-4] {
            let arc = Arc {
                center: DVec3::ZERO,
                u: DVec3::X * r,
                v: DVec3::Y * r,
                start: 0.3,
                sweep,
            };
            let min = (sweep / (2.0 * (1.0 - tol / r).acos())).ceil() as usize;
            let (n, w) = chords(&arc, tol);
            rows.push((format!("{name}, Arc"), tol, n, min, w));
            if sweep < PI {
                let half = sweep / 2.0;
                let (p0, p2) = (arc.eval(0.0), arc.eval(1.0));
                let p1 = DVec3::new((0.3 + half).cos(), (0.3 + half).sin(), 0.0) * (r / half.cos());
                let conic = RationalBezier::new(&[xy(p0), xy(p1), xy(p2)], &[1.0, half.cos(), 1.0])
                    .unwrap();
                let (n, w) = chords(&conic, tol);
                rows.push((format!("{name}, rational quadratic"), tol, n, min, w));
            } else {
                let nurbs = nurbs_ellipse(r, r);
                let (n, w) = chords(&nurbs, tol);
                rows.push((format!("{name}, NURBS"), tol, n, min, w));
                let quarter = nurbs.rational_pieces()[0].clone();
                let min = (PI / 2.0 / (2.0 * (1.0 - tol / r).acos())).ceil() as usize;
                let (n, w) = chords(&quarter, tol);
                rows.push((format!("{name}, rational quarter"), tol, n, min, w));
            }
        }
    }
    for tol in [0.1, 0.01] {
        let arc = Arc {
            center: DVec3::ZERO,
            u: DVec3::X * 20.0,
            v: DVec3::Y * 5.0,
            start: 0.0,
            sweep: TAU,
        };
        let min = fewest(&|t| xy(arc.eval(t)), tol);
        let (n, w) = chords(&arc, tol);
        rows.push(("ellipse 20 x 5, Arc".to_string(), tol, n, min, w));
        let nurbs = nurbs_ellipse(20.0, 5.0);
        let (n, w) = chords(&nurbs, tol);
        rows.push(("ellipse 20 x 5, NURBS".to_string(), tol, n, min, w));
    }
    // A thin ellipse, at tolerances below and above its smaller radius (above it, a chord
    // of sweep near pi, tip to tip, is within the tolerance; a polyline that traces the
    // curve has a vertex near each of the 7 tips and at the end).
    for tol in [0.5, 9.9] {
        let arc = Arc {
            center: DVec3::ZERO,
            u: DVec3::X * 93.0,
            v: DVec3::Y,
            start: 0.0,
            sweep: 21.0,
        };
        let min = fewest(&|t| xy(arc.eval(t)), tol);
        let (n, w) = chords(&arc, tol);
        rows.push(("ellipse 93 x 1, 21 rad, Arc".to_string(), tol, n, min, w));
    }
    println!();
    println!("| curve | tol | batten chords | fewest chords | ratio | worst deviation / tol |");
    println!("|---|---|---|---|---|---|");
    for (name, tol, n, min, w) in rows {
        println!(
            "| {name} | {tol} | {n} | {min} | {:.2} | {w:.6} |",
            n as f64 / min as f64
        );
    }
}

/// Segment counts of the three on the mixed bench input (`flatten mix`), and batten's
/// worst deviation ([`deviation`]) on its cubics and on its arcs and conics.
fn mix() {
    let m = inputs::mix();
    for tol in [0.1, 0.001] {
        let (mut nb, mut nk, mut nl) = (0usize, 0usize, 0usize);
        let (mut worst, mut worst_cubic) = (0.0f64, 0.0f64);
        for s in &m.cubics {
            let mut poly = vec![s[0]];
            batten::measure::flatten_bezier(s, tol, &mut poly);
            nb += poly.len() - 1;
            worst_cubic = worst_cubic.max(deviation(&CubicBez { points: *s }, &poly) / tol);
        }
        for a in &m.batten_arcs {
            let (n, w) = chords(a, tol);
            nb += n;
            worst = worst.max(w);
        }
        for q in &m.conics {
            let (n, w) = chords(q, tol);
            nb += n;
            worst = worst.max(w);
        }
        for s in &m.cubics {
            let p = |v: DVec2| kurbo::Point::new(v.x, v.y);
            let mut path = kurbo::BezPath::new();
            path.move_to(p(s[0]));
            path.curve_to(p(s[1]), p(s[2]), p(s[3]));
            kurbo::flatten(path, tol, |el| {
                nk += matches!(el, kurbo::PathEl::LineTo(_)) as usize
            });
            let l = inputs::to_lyon(s);
            l.for_each_flattened(tol, &mut |_: &lyon_geom::LineSegment<f64>| nl += 1);
        }
        for &(c, rad, rot, start, sweep) in &m.arcs {
            use kurbo::Shape;
            let a = kurbo::Arc {
                center: kurbo::Point::new(c.x, c.y),
                radii: kurbo::Vec2::new(rad.x, rad.y),
                start_angle: start,
                sweep_angle: sweep,
                x_rotation: rot,
            };
            kurbo::flatten(a.path_elements(tol / 10.0), tol, |el| {
                nk += matches!(el, kurbo::PathEl::LineTo(_)) as usize
            });
            let l = lyon_geom::Arc {
                center: lyon_geom::point(c.x, c.y),
                radii: lyon_geom::vector(rad.x, rad.y),
                start_angle: lyon_geom::Angle::radians(start),
                sweep_angle: lyon_geom::Angle::radians(sweep),
                x_rotation: lyon_geom::Angle::radians(rot),
            };
            l.for_each_flattened(tol, &mut |_: &lyon_geom::LineSegment<f64>| nl += 1);
        }
        println!(
            "mix tol {tol} (500 cubics, 250 arcs, 250 conics): segments batten {nb}, kurbo {nk}, lyon {nl}; batten's worst deviation / tol on the cubics {worst_cubic:.6}, on the arcs and conics {worst:.6}"
        );
    }
}
