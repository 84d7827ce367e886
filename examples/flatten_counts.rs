//! Segment counts of batten, kurbo and lyon flattening the benchmark's 1000 cubics, and the
//! largest deviation each reaches (dense sampling). `benches/report.sh` prints these into
//! BENCHMARKS.md.

use batten::{CubicBez, DVec2};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn deviation(c: &CubicBez<DVec2>, poly: &[DVec2]) -> f64 {
    (0..=1000)
        .map(|k| {
            let p = c.eval(k as f64 / 1000.0);
            poly.windows(2)
                .map(|w| {
                    let d = w[1] - w[0];
                    let l2 = d.length_squared();
                    let t = if l2 > 0.0 {
                        ((p - w[0]).dot(d) / l2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    p.distance(w[0] + d * t)
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

fn main() {
    let mut r = Rng(0x2545_F491_4F6C_DD1D);
    let segs: Vec<[DVec2; 4]> = (0..1000)
        .map(|_| core::array::from_fn(|_| DVec2::new(r.next() * 100.0, r.next() * 100.0)))
        .collect();
    for tol in [0.1, 0.001] {
        let (mut nb, mut nk, mut nl) = (0usize, 0usize, 0usize);
        let (mut wb, mut wk, mut wl) = (0.0f64, 0.0f64, 0.0f64);
        let (mut over_k, mut over_l) = (0usize, 0usize);
        for s in &segs {
            let c = CubicBez { points: *s };
            let mut poly = vec![s[0]];
            batten::measure::flatten_bezier(s, tol, &mut poly);
            nb += poly.len() - 1;
            wb = wb.max(deviation(&c, &poly) / tol);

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

            let q = |v: DVec2| lyon_geom::point(v.x, v.y);
            let l = lyon_geom::CubicBezierSegment {
                from: q(s[0]),
                ctrl1: q(s[1]),
                ctrl2: q(s[2]),
                to: q(s[3]),
            };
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
            "tol {tol}: segments batten {nb}, kurbo {nk}, lyon {nl}; worst deviation / tol: batten {wb:.3}, kurbo {wk:.3} ({over_k} of 1000 over), lyon {wl:.3} ({over_l} over)"
        );
    }
}
