//! Simplification and snapping.

use batten::clean::{simplify_points, simplify_subpath, snap};
use batten::{Bezier, DVec3, Path, Segment, Subpath};
use proptest::prelude::*;

fn p(x: f64, y: f64) -> DVec3 {
    DVec3::new(x, y, 0.0)
}

fn polyline(pts: &[DVec3], closed: bool) -> Subpath {
    Subpath::new(
        pts.windows(2)
            .map(|w| Segment::Line([w[0], w[1]]))
            .collect(),
        closed,
    )
}

fn dist_to_segment(x: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d = b - a;
    let t = if d.length_squared() > 0.0 {
        ((x - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t).distance(x)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Every dropped point is within the tolerance of the kept polyline around it, the kept
    /// points are a subsequence with both ends, and simplifying again changes nothing.
    #[test]
    fn rdp_bound(raw in prop::collection::vec((-50i32..50, -50i32..50), 2..120), tol in 0.0f64..20.0) {
        let pts: Vec<DVec3> = raw.iter().map(|&(x, y)| p(x as f64, y as f64)).collect();
        let kept = simplify_points(&pts, tol);
        prop_assert_eq!(kept[0], pts[0]);
        prop_assert_eq!(kept[kept.len() - 1], pts[pts.len() - 1]);
        // Subsequence: walk both.
        let mut k = 0;
        let mut idx = Vec::new();
        for (i, q) in pts.iter().enumerate() {
            if k < kept.len() && *q == kept[k] && (k > 0 || i == 0) {
                idx.push(i);
                k += 1;
            }
        }
        prop_assert_eq!(k, kept.len());
        for w in idx.windows(2) {
            for x in &pts[w[0]..=w[1]] {
                prop_assert!(dist_to_segment(*x, pts[w[0]], pts[w[1]]) <= tol + 1e-9);
            }
        }
        prop_assert_eq!(simplify_points(&kept, tol), kept.clone());
    }
}

#[test]
fn closed_polylines_keep_their_shape() {
    let sq: Vec<DVec3> = vec![
        p(0.0, 0.0),
        p(5.0, 0.01),
        p(10.0, 0.0),
        p(10.0, 10.0),
        p(0.0, 10.0),
        p(0.0, 0.0),
    ];
    let s = simplify_subpath(&polyline(&sq, true), 0.1);
    assert!(s.closed);
    let mut v = vec![s.segments[0].start()];
    v.extend(s.segments.iter().map(Segment::end));
    assert_eq!(
        v,
        [
            p(0.0, 0.0),
            p(10.0, 0.0),
            p(10.0, 10.0),
            p(0.0, 10.0),
            p(0.0, 0.0)
        ]
    );
    // Curves are left alone.
    let curve = Subpath::new(
        vec![Segment::Bezier(
            Bezier::new(vec![p(0.0, 0.0), p(1.0, 1.0), p(2.0, 0.0)]).unwrap(),
        )],
        false,
    );
    assert_eq!(simplify_subpath(&curve, 10.0), curve);
}

#[test]
fn snap_chains_pieces_across_paths_and_closes_loops() {
    // A square drawn as four separate lines in four paths, ends off by up to 0.01, one
    // reversed.
    let lines = [
        (p(0.0, 0.0), p(10.0, 0.0)),
        (p(10.005, 0.0), p(10.0, 10.0)),
        (p(0.0, 10.0), p(10.0, 10.008)), // reversed
        (p(0.0, 10.0), p(0.0, 0.004)),
    ];
    let mut paths: Vec<Path> = lines
        .iter()
        .map(|&(a, b)| Path::new(vec![polyline(&[a, b], false)]))
        .collect();
    let r = snap(&mut paths, 0.01);
    assert_eq!(paths.len(), 1);
    assert_eq!(paths[0].subpaths.len(), 1);
    let s = &paths[0].subpaths[0];
    assert!(s.closed);
    assert_eq!(s.segments.len(), 4);
    for w in s.segments.windows(2) {
        assert_eq!(w[0].end(), w[1].start());
    }
    assert_eq!(s.segments[3].end(), s.segments[0].start());
    assert_eq!((r.joined, r.closed), (3, 1));
    assert!(r.max_move <= 0.01 && r.moved >= 3, "{r:?}");
    // Nothing within tolerance: unchanged.
    let mut apart: Vec<Path> = lines
        .iter()
        .map(|&(a, b)| Path::new(vec![polyline(&[a, b], false)]))
        .collect();
    let r = snap(&mut apart, 1e-6);
    assert_eq!(
        r.joined, 1,
        "only the two lines sharing (0, 10) exactly join: {r:?}"
    );
    assert_eq!(apart.len(), 3);
}

#[test]
fn junctions_are_not_chained_through_and_handles_follow() {
    // Three lines meeting at one point: no chain.
    let o = p(0.0, 0.0);
    let mut paths = vec![Path::new(vec![
        polyline(&[o, p(1.0, 0.0)], false),
        polyline(&[o, p(0.0, 1.0)], false),
        polyline(&[p(-1.0, 0.0), p(0.001, 0.0)], false),
    ])];
    let r = snap(&mut paths, 0.01);
    assert_eq!(r.joined, 0);
    assert_eq!(paths[0].subpaths.len(), 3);
    for s in &paths[0].subpaths {
        let ends = [s.segments[0].start(), s.segments[0].end()];
        assert!(
            ends.contains(&DVec3::new(0.001 / 3.0, 0.0, 0.0)),
            "all three moved onto the mean: {ends:?}"
        );
    }
    // A Bezier end moved: its handle moves with it, so the tangent is unchanged.
    let b = Bezier::new(vec![p(0.0, 0.0), p(1.0, 1.0), p(2.0, 1.0), p(3.0, 0.0)]).unwrap();
    let mut paths = vec![Path::new(vec![
        Subpath::new(vec![Segment::Bezier(b.clone())], false),
        polyline(&[p(3.002, 0.0), p(5.0, 0.0)], false),
    ])];
    snap(&mut paths, 0.01);
    let s = &paths[0].subpaths[0];
    assert_eq!(s.segments.len(), 2);
    let pts = s.segments[0].control_points().unwrap();
    assert_eq!(pts[3], p(3.001, 0.0));
    assert!(((pts[3] - pts[2]) - (b.points()[3] - b.points()[2])).length() < 1e-12);
}
