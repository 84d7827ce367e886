//! B-spline and NURBS kernels (`batten::bspline`): de Boor against the Bezier pieces and
//! against exact rational arithmetic, knot insertion and removal, derivatives against
//! finite differences of exact values, elevation, splitting, reversal, and the geomdl
//! oracle of the corpus (oracles.md section F).

mod common;

use batten::bspline::BSpline;
use batten::{DVec2, DVec3};
use num_rational::BigRational;
use num_traits::ToPrimitive;
use proptest::prelude::*;

/// A random knot vector for `n` control points of degree `p`: integer gaps of 1..=5
/// eighths with interior multiplicities 1..=p, clamped (ends repeated p + 1 times) or not.
fn knots(p: usize, n: usize, gaps: &[u8], clamped: bool) -> Vec<f64> {
    let interior = n - p - 1;
    let mut k: Vec<f64> = Vec::new();
    let mut x = 0.0;
    if clamped {
        k.extend(std::iter::repeat_n(0.0, p + 1));
    } else {
        for i in 0..=p {
            k.push(x);
            x += 0.125 * (1 + gaps[i % gaps.len()] % 5) as f64;
        }
        x = k[p];
    }
    let mut run = 0;
    for i in 0..interior {
        let g = gaps[(i + 3) % gaps.len()];
        // g % 3 == 0: repeat the previous interior knot (when that keeps multiplicity <= p).
        let repeat = g.is_multiple_of(3) && run > 0 && run < p;
        if repeat {
            run += 1;
        } else {
            x += 0.125 * (1 + g % 5) as f64;
            run = 1;
        }
        k.push(x);
    }
    x += 0.125 * (1 + gaps[0] % 5) as f64;
    if clamped {
        k.extend(std::iter::repeat_n(x, p + 1));
    } else {
        for i in 0..=p {
            k.push(x);
            x += 0.125 * (1 + gaps[(i + 1) % gaps.len()] % 5) as f64;
        }
    }
    k
}

prop_compose! {
    fn spline()(p in 1usize..=7, extra in 0usize..=8, clamped in any::<bool>(), rational in any::<bool>())
        (p in Just(p), n in Just(p + 1 + extra), clamped in Just(clamped), rational in Just(rational),
         gaps in prop::collection::vec(any::<u8>(), 16),
         coords in prop::collection::vec(-1_000_000i32..=1_000_000, 2 * (p + 1 + extra)),
         ws in prop::collection::vec(1u8..=16, p + 1 + extra))
        -> BSpline<DVec2>
    {
        // A fixed scatter keeps shrunk cases generic (no removable knots by coincidence).
        let pts: Vec<DVec2> = coords
            .chunks(2)
            .enumerate()
            .map(|(i, c)| DVec2::new(c[0] as f64 + ((i * 7919) % 1009) as f64, c[1] as f64 + ((i * 104_729) % 997) as f64))
            .collect();
        let weights = rational.then(|| ws.iter().map(|w| *w as f64 / 4.0).collect());
        BSpline::new(p, knots(p, n, &gaps, clamped), pts, weights).unwrap()
    }
}

fn size(c: &BSpline<DVec2>) -> f64 {
    c.hull_size().max(1.0)
}

fn q(x: f64) -> BigRational {
    BigRational::from_float(x).unwrap()
}

/// de Boor in exact rational arithmetic (homogeneous for NURBS): the coordinates at `u`.
fn exact(c: &BSpline<DVec2>, u: &BigRational) -> [BigRational; 2] {
    let p = c.degree();
    let k: Vec<BigRational> = c.knots().iter().map(|x| q(*x)).collect();
    let n = c.points().len();
    let (lo, hi) = c.domain();
    let uf = u.to_f64().unwrap();
    let kf = c.knots();
    // The span, as the f64 code chooses it (the last non-empty span at the domain's end).
    let s = if uf >= hi {
        (p..n).rev().find(|&s| kf[s] < kf[s + 1]).unwrap()
    } else if uf <= lo {
        (p..n).find(|&s| kf[s] < kf[s + 1]).unwrap()
    } else {
        (p..n).rev().find(|&s| kf[s] <= uf).unwrap()
    };
    let w: Vec<BigRational> = match c.weights() {
        Some(w) => w.iter().map(|x| q(*x)).collect(),
        None => vec![BigRational::from_integer(1.into()); n],
    };
    let mut d: Vec<[BigRational; 3]> = (s - p..=s)
        .map(|i| {
            let pt = c.points()[i];
            [q(pt.x) * &w[i], q(pt.y) * &w[i], w[i].clone()]
        })
        .collect();
    for r in 1..=p {
        for j in (r..=p).rev() {
            let lo = &k[j + s - p];
            let alpha = (u - lo) / (&k[j + 1 + s - r] - lo);
            let one_minus = BigRational::from_integer(1.into()) - &alpha;
            let prev = d[j - 1].clone();
            for (a, b) in d[j].iter_mut().zip(prev.iter()) {
                *a = b * &one_minus + &*a * &alpha;
            }
        }
    }
    let [x, y, w] = d[p].clone();
    [x / &w, y / w]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn de_boor_agrees_with_the_bezier_pieces(c in spline()) {
        let pieces = c.rational_pieces();
        let b = c.breakpoints();
        prop_assert_eq!(pieces.len(), b.len() - 1);
        let tol = 1e-12 * size(&c);
        let (lo, hi) = c.domain();
        for i in 0..=40 {
            let u = lo + (hi - lo) * i as f64 / 40.0;
            let j = b.partition_point(|x| *x <= u).clamp(1, pieces.len()) - 1;
            let t = (u - b[j]) / (b[j + 1] - b[j]);
            let d = c.eval(u).distance(pieces[j].eval(t));
            prop_assert!(d <= tol, "u = {}: {} apart (tol {})", u, d, tol);
        }
    }

    #[test]
    fn de_boor_agrees_with_exact_arithmetic(c in spline(), at in prop::collection::vec(0u32..=64, 5)) {
        let (lo, hi) = c.domain();
        let tol = 1e-12 * size(&c);
        for a in at {
            let u = lo + (hi - lo) * a as f64 / 64.0; // exact in f64: dyadic knots
            let e = exact(&c, &q(u));
            let f = c.eval(u);
            let dx = (q(f.x) - &e[0]).to_f64().unwrap().abs();
            let dy = (q(f.y) - &e[1]).to_f64().unwrap().abs();
            prop_assert!(dx.max(dy) <= tol, "u = {}: off by {} (tol {})", u, dx.max(dy), tol);
        }
    }

    #[test]
    fn knot_insertion_leaves_the_curve(c in spline(), a in 1u32..64, times in 1usize..=3) {
        let (lo, hi) = c.domain();
        let u = lo + (hi - lo) * a as f64 / 64.0;
        let times = times.min(c.degree().saturating_sub(c.multiplicity(u)));
        prop_assume!(times > 0);
        let r = c.insert_knot(u, times).unwrap();
        prop_assert_eq!(r.points().len(), c.points().len() + times);
        prop_assert_eq!(r.multiplicity(u), c.multiplicity(u) + times);
        let tol = 1e-12 * size(&c);
        for i in 0..=40 {
            let v = lo + (hi - lo) * i as f64 / 40.0;
            prop_assert!(r.eval(v).distance(c.eval(v)) <= tol, "v = {}", v);
        }
        // Removing what was inserted gives the original back.
        let (back, removed) = r.remove_knot(u, times, tol);
        prop_assert_eq!(removed, times);
        prop_assert_eq!(back.knots(), c.knots());
        for (x, y) in back.points().iter().zip(c.points()) {
            prop_assert!(x.distance(*y) <= tol, "{} vs {}", x, y);
        }
    }

    #[test]
    fn to_bezier_and_knot_removal_give_the_original_back(c in spline()) {
        let c = c.clamped();
        let tol = removal_bound(c.degree()) * size(&c);
        let back = if c.is_rational() {
            BSpline::from_rational_pieces(&c.rational_pieces(), &c.breakpoints())
        } else {
            BSpline::from_bezier(&c.bezier_pieces(), &c.breakpoints())
        }
        .unwrap()
        .remove_knots(1e-9 * size(&c));
        prop_assert_eq!(back.knots(), c.knots());
        prop_assert_eq!(back.points().len(), c.points().len());
        // A NURBS curve's homogeneous coordinates are fixed up to one common factor: the
        // pieces start with the original's first weight, so the weights compare directly.
        for (x, y) in back.points().iter().zip(c.points()) {
            prop_assert!(x.distance(*y) <= tol, "{} vs {}", x, y);
        }
        if let (Some(a), Some(b)) = (back.weights(), c.weights()) {
            for (x, y) in a.iter().zip(b) {
                prop_assert!((x - y).abs() <= removal_bound(c.degree()) * y, "weight {} vs {}", x, y);
            }
        }
    }

    #[test]
    fn derivatives_agree_with_finite_differences_of_exact_values(c in spline(), which in 0usize..16, at in 1u32..8) {
        // Inside one span (derivatives of a spline are not continuous across its knots).
        let b = c.breakpoints();
        let j = which % (b.len() - 1);
        let (a0, a1) = (b[j], b[j + 1]);
        let u = a0 + (a1 - a0) * at as f64 / 8.0;
        let h = (a1 - a0) / 8.0 * 2f64.powi(-14);
        let d = c.derivatives(u, 2);
        let (f0, fp, fm) = (exact(&c, &q(u)), exact(&c, &q(u + h)), exact(&c, &q(u - h)));
        let qh = q(h);
        for axis in 0..2 {
            let d1 = ((&fp[axis] - &fm[axis]) / (q(2.0) * &qh)).to_f64().unwrap();
            let d2 = ((&fp[axis] - q(2.0) * &f0[axis] + &fm[axis]) / (&qh * &qh)).to_f64().unwrap();
            let (g1, g2) = (d[1].to_array()[axis], d[2].to_array()[axis]);
            // Central differences err by h^2/6 |f'''| and h^2/12 |f''''|: about 1e-9 of the
            // derivative's scale here (spans of >= 1/8, degree <= 7, weights 1/4..4).
            let s1 = size(&c) / (a1 - a0) * 1e3;
            let s2 = s1 / (a1 - a0) * 1e2;
            prop_assert!((d1 - g1).abs() <= 1e-7 * s1, "first derivative {} vs {} (axis {})", g1, d1, axis);
            prop_assert!((d2 - g2).abs() <= 1e-6 * s2, "second derivative {} vs {} (axis {})", g2, d2, axis);
        }
    }

    #[test]
    fn elevation_split_and_reversal_keep_the_curve(c in spline(), a in 1u32..64, by in 1usize..=2) {
        let (lo, hi) = c.domain();
        let tol = 1e-10 * size(&c);
        let e = c.elevate(by).unwrap();
        prop_assert_eq!(e.degree(), c.degree() + by);
        for k in c.knot_continuity() {
            // Continuity at each knot is kept.
            prop_assert_eq!(e.multiplicity(k.knot), (k.multiplicity + by).min(e.degree()));
        }
        let r = c.reversed();
        let u = lo + (hi - lo) * a as f64 / 64.0;
        let (left, right) = c.split_at(u).unwrap();
        for i in 0..=40 {
            let v = lo + (hi - lo) * i as f64 / 40.0;
            prop_assert!(e.eval(v).distance(c.eval(v)) <= tol, "elevated at {}", v);
            prop_assert!(r.eval(lo + hi - v).distance(c.eval(v)) <= tol, "reversed at {}", v);
            let part = if v <= u { &left } else { &right };
            prop_assert!(part.eval(v).distance(c.eval(v)) <= tol, "split at {}", v);
        }
    }
}

#[test]
fn geomdl_oracle_through_the_bspline_type() {
    // oracles.md section F: geomdl test_curve.py (MIT), delta 1e-3. The corpus file states
    // the expectations; they are read from it where it is present.
    let pts = [
        (5.0, 5.0),
        (10.0, 10.0),
        (20.0, 15.0),
        (35.0, 15.0),
        (45.0, 10.0),
        (50.0, 5.0),
    ]
    .map(|(x, y)| DVec2::new(x, y));
    let knots = vec![0.0, 0.0, 0.0, 0.0, 0.33, 0.66, 1.0, 1.0, 1.0, 1.0];
    let c = BSpline::new(3, knots, pts.to_vec(), None).unwrap();
    let expected = [
        (0.0, 5.0, 5.0),
        (0.3, 18.617, 13.377),
        (0.5, 27.645, 14.691),
        (0.6, 32.143, 14.328),
        (1.0, 50.0, 5.0),
    ];
    if let Ok(dir) = std::env::var("BATTEN_CORPUS") {
        let text = std::fs::read_to_string(std::path::Path::new(&dir).join("oracles.md"))
            .expect("oracles.md in the corpus");
        for (u, x, y) in expected {
            if u > 0.0 && u < 1.0 {
                let line = format!("{u} → ({x}, {y})");
                assert!(text.contains(&line), "oracles.md no longer states {line}");
            }
        }
    } else {
        common::corpus_missing("oracles.md (the values are still checked)");
    }
    // Knot insertion at 0.3 and 0.6 must not move the curve.
    let refined = c.refine(&[0.3, 0.6]).unwrap();
    for (u, x, y) in expected {
        for curve in [&c, &refined] {
            let p = curve.eval(u);
            assert!(
                (p.x - x).abs() <= 1e-3 && (p.y - y).abs() <= 1e-3,
                "u = {u}: {p}"
            );
        }
    }
}

#[test]
fn periodic_curves_close_smoothly() {
    let square =
        [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)].map(|(x, y)| DVec3::new(x, y, 1.0));
    for p in 1..=3 {
        let c = BSpline::periodic(p, &square, None).unwrap();
        assert!(c.is_closed(1e-12), "degree {p}");
        let (lo, hi) = c.domain();
        let (a, b) = (c.derivatives(lo, p - 1), c.derivatives(hi, p - 1));
        for k in 0..p {
            assert!((a[k] - b[k]).length() < 1e-12, "degree {p}, derivative {k}");
        }
    }
}

#[test]
fn knot_continuity_follows_multiplicity() {
    let pts: Vec<DVec2> = (0..8)
        .map(|i| DVec2::new(i as f64, ((i * 7) % 5) as f64))
        .collect();
    let knots = vec![0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 2.0, 3.0, 4.0, 4.0, 4.0, 4.0];
    let c = BSpline::new(3, knots, pts, None).unwrap();
    let k = c.knot_continuity();
    assert_eq!(
        k.iter().map(|k| k.knot).collect::<Vec<_>>(),
        vec![1.0, 2.0, 3.0]
    );
    assert_eq!(
        k.iter().map(|k| k.continuity).collect::<Vec<_>>(),
        vec![Some(2), Some(1), Some(2)]
    );
    // At u = 2 (C1) the second derivatives differ from the two sides.
    let (l, r) = (c.derivatives(2.0 - 1e-9, 2), c.derivatives(2.0, 2));
    assert!((l[1] - r[1]).length() < 1e-6);
    assert!((l[2] - r[2]).length() > 1e-3);
}

/// How close to-Bezier-then-knot-removal comes back, relative to the control polygon's
/// size: 1e-12 at every degree tested. (Before the control points were fitted by least
/// squares after the removal, degrees 6 and 7 reached 1.3e-12 and 3.6e-12: the removal's
/// divisions amplify the rounding of the Bezier points.)
fn removal_bound(_degree: usize) -> f64 {
    1e-12
}

/// The worst round-trip error per degree over 4000 deterministic cases, printed (run with
/// `--nocapture`) and held to [`removal_bound`].
#[test]
fn removal_error_by_degree() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut worst = [0.0f64; 8];
    for _ in 0..4000 {
        let c = spline().new_tree(&mut runner).unwrap().current().clamped();
        let back = if c.is_rational() {
            BSpline::from_rational_pieces(&c.rational_pieces(), &c.breakpoints())
        } else {
            BSpline::from_bezier(&c.bezier_pieces(), &c.breakpoints())
        }
        .unwrap()
        .remove_knots(1e-9 * size(&c));
        assert_eq!(back.knots(), c.knots(), "degree {}", c.degree());
        let e = back
            .points()
            .iter()
            .zip(c.points())
            .map(|(a, b)| a.distance(*b))
            .fold(0.0, f64::max)
            / size(&c);
        worst[c.degree()] = worst[c.degree()].max(e);
    }
    println!(
        "worst relative error of to-Bezier + knot removal, degrees 1..=7: {:?}",
        &worst[1..]
    );
    for (p, w) in worst.iter().enumerate().skip(1) {
        assert!(*w <= removal_bound(p), "degree {p}: {w:e}");
    }
}

/// The 2D test spline lifted to 3D (z from a fixed scatter), as a path read from OBJ.
fn as_path(c: &BSpline<DVec2>) -> batten::Path {
    let pts: Vec<DVec3> = c
        .points()
        .iter()
        .enumerate()
        .map(|(i, p)| p.extend(((i * 31) % 17) as f64 * 1000.0 - 8000.0))
        .collect();
    let b = BSpline::new(
        c.degree(),
        c.knots().to_vec(),
        pts,
        c.weights().map(|w| w.to_vec()),
    )
    .unwrap();
    let (lo, hi) = b.domain();
    let sub = batten::Subpath::with_knots(vec![batten::Segment::BSpline(b)], false, vec![lo, hi])
        .unwrap();
    let mut path = batten::Path::new(vec![sub]);
    path.source = Some(batten::CurveSource {
        kind: batten::CurveKind::BSpline,
        degree: c.degree(),
        rational: c.is_rational(),
    });
    path
}

fn the_bspline(doc: &batten::io::Document) -> BSpline<DVec3> {
    assert_eq!(doc.paths.len(), 1);
    let segs = &doc.paths[0].subpaths[0].segments;
    assert_eq!(segs.len(), 1, "one B-spline segment");
    match &segs[0] {
        batten::Segment::BSpline(b) => b.clone(),
        other => panic!("not a B-spline: {other:?}"),
    }
}

fn same_spline(a: &BSpline<DVec3>, b: &BSpline<DVec3>) -> Result<(), TestCaseError> {
    prop_assert_eq!(a.degree(), b.degree());
    prop_assert_eq!(a.knots(), b.knots());
    prop_assert_eq!(a.points().len(), b.points().len());
    let size = a.hull_size().max(1.0);
    for (x, y) in a.points().iter().zip(b.points()) {
        prop_assert!(x.distance(*y) <= 1e-12 * size, "{} vs {}", x, y);
    }
    match (a.weights(), b.weights()) {
        (None, None) => {}
        (Some(u), Some(v)) => {
            for (x, y) in u.iter().zip(v) {
                prop_assert!((x - y).abs() <= 1e-12 * x.abs(), "weight {} vs {}", x, y);
            }
        }
        _ => prop_assert!(false, "rational in one, not in the other"),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn obj_to_obj_keeps_the_spline(c in spline()) {
        use batten::io::obj;
        let path = as_path(&c);
        let text = obj::to_string(std::slice::from_ref(&path), &batten::io::Frame::default(), &obj::WriteOptions::default().with_curve_type(obj::CurveType::Source)).unwrap();
        let cstype = if c.is_rational() { "cstype rat bspline" } else { "cstype bspline" };
        prop_assert!(text.contains(cstype), "{}", text);
        let doc = obj::read(&text).unwrap();
        let kind = &doc.paths[0].source.as_ref().unwrap().kind;
        prop_assert_eq!(kind, &batten::CurveKind::BSpline);
        let batten::Segment::BSpline(original) = &path.subpaths[0].segments[0] else { unreachable!() };
        same_spline(original, &the_bspline(&doc))?;
    }

    #[test]
    fn obj_to_gltf_to_obj_keeps_the_spline(c in spline()) {
        use batten::io::{gltf, obj};
        let path = as_path(&c);
        let out = gltf::write(std::slice::from_ref(&path), &batten::io::Frame::default(), &gltf::WriteOptions::default()).unwrap();
        let doc = gltf::read(&out.main, &gltf::ReadOptions::default()).unwrap();
        let batten::Segment::BSpline(original) = &path.subpaths[0].segments[0] else { unreachable!() };
        let back = the_bspline(&doc);
        same_spline(original, &back)?;
        let text = obj::to_string(&doc.paths, &doc.frame, &obj::WriteOptions::default().with_curve_type(obj::CurveType::Source)).unwrap();
        same_spline(original, &the_bspline(&obj::read(&text).unwrap()))?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The rational Bezier pieces' exact second derivative (quotient rule) agrees with the
    /// B-spline's, scaled by the span length (inside each span and at its start: at its end
    /// de Boor takes the next span, where derivatives may jump).
    #[test]
    fn rational_piece_derivatives_agree_with_de_boor(c in spline(), at in 0u32..8) {
        let b = c.breakpoints();
        let pieces = c.rational_pieces();
        let t = at as f64 / 8.0;
        for (j, piece) in pieces.iter().enumerate() {
            let h = b[j + 1] - b[j];
            let d = c.derivatives(b[j] + h * t, 2);
            // Relative to the derivative's own size (weights of 1/4..4 make it up to ~100x
            // the polygon's size over the span).
            let (e1, e2) = ((piece.eval_derivative(t) / h - d[1]).length(), (piece.eval_second_derivative(t) / (h * h) - d[2]).length());
            let s1 = size(&c) / h;
            prop_assert!(e1 <= 1e-11 * d[1].length().max(s1), "first: {} of {}", e1, d[1].length());
            prop_assert!(e2 <= 1e-10 * d[2].length().max(s1 / h), "second: {} of {}", e2, d[2].length());
        }
    }
}

/// A clamped B-spline next to a Bezier curve with a 5-degree kink, and a closed B-spline
/// kinked at its closure: enforcement moves the B-spline's end handles (its second and
/// last-but-one control points) and keeps it a B-spline with the same knots.
#[test]
fn enforcement_moves_bspline_handles_and_keeps_the_spline() {
    use batten::continuity::{Continuity, EnforceOptions, Tolerances, analyze, enforce};
    use batten::{Segment, Subpath};
    let pts: Vec<DVec3> = [
        (0.0, 0.0),
        (1.0, 2.0),
        (3.0, 3.0),
        (5.0, 1.0),
        (7.0, 2.0),
        (8.0, 0.0),
    ]
    .iter()
    .map(|&(x, y)| DVec3::new(x, y, 0.0))
    .collect();
    let knots = vec![0.0, 0.0, 0.0, 0.0, 1.0, 3.0, 4.0, 4.0, 4.0, 4.0];
    let b = BSpline::new(3, knots.clone(), pts.clone(), None).unwrap();
    // The outgoing Bezier leaves the end at 5 degrees off the spline's end tangent.
    let end = pts[5];
    let dir = (pts[5] - pts[4]).normalize();
    let turned = DVec3::new(
        dir.x * 5f64.to_radians().cos() - dir.y * 5f64.to_radians().sin(),
        dir.x * 5f64.to_radians().sin() + dir.y * 5f64.to_radians().cos(),
        0.0,
    );
    let next = Segment::bezier(vec![
        end,
        end + turned,
        end + turned * 2.0 + DVec3::Y,
        end + DVec3::new(3.0, 1.0, 0.0),
    ])
    .unwrap();
    for level in [Continuity::G1, Continuity::C1] {
        let mut sub = Subpath::with_knots(
            vec![Segment::BSpline(b.clone()), next.clone()],
            false,
            vec![0.0, 4.0, 5.0],
        )
        .unwrap();
        let tol = Tolerances::for_size(10.0);
        assert!(analyze(&sub, &tol)[0].continuity < Continuity::G1);
        let report = enforce(
            &mut sub,
            level,
            &EnforceOptions::default().with_tolerances(tol),
        )
        .unwrap();
        assert!(report.unenforceable.is_empty(), "{report:?}");
        assert!(
            analyze(&sub, &tol)[0].continuity >= level,
            "{level:?}: {:?}",
            analyze(&sub, &tol)
        );
        let Segment::BSpline(after) = &sub.segments[0] else {
            panic!("no longer a B-spline")
        };
        assert_eq!(after.knots(), &knots[..]);
        assert_eq!(after.points()[5], pts[5], "end points stay");
        assert_eq!(&after.points()[..4], &pts[..4], "only the end handle moves");
    }
    // Closed: a periodic-looking loop whose closure is kinked.
    let ring: Vec<DVec3> = [
        (0.0, 0.0),
        (2.0, -1.0),
        (4.0, 1.0),
        (3.0, 4.0),
        (-1.6, 0.95),
        (0.0, 0.0),
    ]
    .iter()
    .map(|&(x, y)| DVec3::new(x, y, 0.0))
    .collect();
    let loop_ = BSpline::new(3, knots.clone(), ring, None).unwrap();
    let mut sub = Subpath::new(vec![Segment::BSpline(loop_)], true);
    let tol = Tolerances::for_size(5.0);
    let before = analyze(&sub, &tol)[0];
    assert!(
        before.continuity < Continuity::G1 && before.angle_deg < 10.0,
        "{before:?}"
    );
    enforce(
        &mut sub,
        Continuity::G1,
        &EnforceOptions::default().with_tolerances(tol),
    )
    .unwrap();
    assert!(analyze(&sub, &tol)[0].continuity >= Continuity::G1);
    assert!(matches!(sub.segments[0], Segment::BSpline(_)));
}
