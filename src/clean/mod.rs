//! Cleaning up drawings: Ramer-Douglas-Peucker simplification of polylines, and snapping
//! end points that nearly meet, chaining open subpaths into longer ones (and closing them);
//! [`Pipeline`] runs these with fitting, enforcement and flattening on a whole document.

mod pipeline;
pub use pipeline::{
    EnforceStep, EnforceSummary, JointRef, Pipeline, PipelineError, PipelineReport,
};

use crate::path::{Path, Segment, Subpath};
use glam::DVec3;
use std::collections::HashMap;

/// The polyline simplified by Ramer-Douglas-Peucker: a subset of the points, end points
/// kept, such that every dropped point lies within `tolerance` of the segment between the
/// kept points around it. Iterative (no recursion depth limit), `O(n log n)` typical.
pub fn simplify_points(points: &[DVec3], tolerance: f64) -> Vec<DVec3> {
    if points.len() <= 2 {
        return points.to_vec();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    let mut stack = vec![(0usize, points.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (p, q) = (points[a], points[b]);
        let d = q - p;
        let l2 = d.length_squared();
        let mut worst = (0.0f64, a);
        for (i, x) in points.iter().enumerate().take(b).skip(a + 1) {
            let dist = if l2 > 0.0 {
                let t = ((*x - p).dot(d) / l2).clamp(0.0, 1.0);
                (p + d * t).distance(*x)
            } else {
                p.distance(*x)
            };
            if dist > worst.0 {
                worst = (dist, i);
            }
        }
        if worst.0 > tolerance {
            keep[worst.1] = true;
            stack.push((a, worst.1));
            stack.push((worst.1, b));
        }
    }
    points
        .iter()
        .zip(keep)
        .filter_map(|(p, k)| k.then_some(*p))
        .collect()
}

/// A subpath of lines simplified with [`simplify_points`]; subpaths with curves are
/// returned unchanged. A closed polyline is split at the point farthest from its start, so
/// that both halves keep their shape. Knots are dropped when points are.
pub fn simplify_subpath(sub: &Subpath, tolerance: f64) -> Subpath {
    let Some(pts) = sub.polyline_points() else {
        return sub.clone();
    };
    let kept = if sub.closed && pts.len() > 3 {
        let far = (1..pts.len() - 1)
            .max_by(|&i, &j| pts[i].distance(pts[0]).total_cmp(&pts[j].distance(pts[0])))
            .unwrap_or(1);
        let mut a = simplify_points(&pts[..=far], tolerance);
        let b = simplify_points(&pts[far..], tolerance);
        a.pop();
        a.extend(b);
        a
    } else {
        simplify_points(&pts, tolerance)
    };
    if kept.len() == pts.len() {
        return sub.clone();
    }
    let segs = kept
        .windows(2)
        .map(|w| Segment::Line([w[0], w[1]]))
        .collect();
    Subpath::new(segs, sub.closed)
}

/// What [`snap`] did.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SnapReport {
    /// End points moved onto a shared position.
    pub moved: usize,
    /// The largest distance an end point moved.
    pub max_move: f64,
    /// Joints made by chaining two open subpaths.
    pub joined: usize,
    /// Subpaths closed because their chain returned to its start.
    pub closed: usize,
}

/// Snaps open subpaths' end points that lie within `tolerance` of each other onto their
/// mean, then chains open subpaths that meet end to end (reversing one where needed) into
/// single subpaths, across paths: a chain lands in the path of its first piece, and paths
/// left empty are removed. A chain that returns to its start is closed. Where three or more
/// ends meet (a junction) nothing is chained through. Moving an end point moves the next
/// control point with it, so tangent directions are kept. Chained subpaths lose their knots.
pub fn snap(paths: &mut Vec<Path>, tolerance: f64) -> SnapReport {
    let mut report = SnapReport::default();
    // Open subpaths and their two ends.
    let mut subs: Vec<(usize, usize)> = Vec::new();
    for (pi, p) in paths.iter().enumerate() {
        for (si, s) in p.subpaths.iter().enumerate() {
            if !s.closed && !s.segments.is_empty() {
                subs.push((pi, si));
            }
        }
    }
    let ends: Vec<DVec3> = subs
        .iter()
        .flat_map(|&(pi, si)| {
            let s = &paths[pi].subpaths[si];
            [
                s.segments[0].start(),
                s.segments[s.segments.len() - 1].end(),
            ]
        })
        .collect();
    if ends.is_empty() || !(tolerance >= 0.0) {
        return report;
    }
    // Cluster the ends: union-find over pairs closer than the tolerance, found through a
    // grid of cells one tolerance wide.
    let mut parent: Vec<usize> = (0..ends.len()).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let cell = tolerance.max(f64::MIN_POSITIVE);
    let key = |p: DVec3| {
        let k = (p / cell).floor();
        (k.x as i64, k.y as i64, k.z as i64)
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (i, p) in ends.iter().enumerate() {
        grid.entry(key(*p)).or_default().push(i);
    }
    for (i, p) in ends.iter().enumerate() {
        let (x, y, z) = key(*p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&(x + dx, y + dy, z + dz)) else {
                        continue;
                    };
                    for &j in list {
                        if j > i && ends[j].distance(*p) <= tolerance {
                            let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                            parent[a.max(b)] = a.min(b);
                        }
                    }
                }
            }
        }
    }
    let cluster: Vec<usize> = (0..ends.len()).map(|i| find(&mut parent, i)).collect();
    let mut sum: HashMap<usize, (DVec3, usize)> = HashMap::new();
    for (i, &c) in cluster.iter().enumerate() {
        let e = sum.entry(c).or_insert((DVec3::ZERO, 0));
        e.0 += ends[i];
        e.1 += 1;
    }
    // Move the ends onto their cluster's mean.
    for (k, &(pi, si)) in subs.iter().enumerate() {
        for (end, at_end) in [(2 * k, false), (2 * k + 1, true)] {
            let (s, n) = sum[&cluster[end]];
            if n < 2 {
                continue;
            }
            let target = s / n as f64;
            let d = target - ends[end];
            let sub = &mut paths[pi].subpaths[si];
            let idx = if at_end { sub.segments.len() - 1 } else { 0 };
            // Rigid segments (arcs, rational, unclamped B-splines) stay; their gap remains.
            if d != DVec3::ZERO && sub.segments[idx].move_end(at_end, target) {
                report.moved += 1;
                report.max_move = report.max_move.max(d.length());
            }
        }
    }
    // Chain through clusters where exactly two ends meet.
    let mut at: HashMap<usize, Vec<usize>> = HashMap::new();
    for (i, &c) in cluster.iter().enumerate() {
        at.entry(c).or_default().push(i);
    }
    // A piece is (subpath, reversed); it is entered at end 2k (2k + 1 when reversed) and
    // left at the other.
    let entry = |(k, rev): (usize, bool)| if rev { 2 * k + 1 } else { 2 * k };
    let exit = |(k, rev): (usize, bool)| if rev { 2 * k } else { 2 * k + 1 };
    let mut used = vec![false; subs.len()];
    let mut chains: Vec<(Subpath, usize)> = Vec::new();
    for start in 0..subs.len() {
        if used[start] {
            continue;
        }
        // Back to the head of the chain (or once round a loop).
        let mut head = (start, false);
        let mut steps = 0;
        while let Some((k, e)) = next_piece(&at, &cluster, entry(head)) {
            if k == start || used[k] || steps > subs.len() {
                break;
            }
            // k meets our entry with its end e: traversed forwards when e is its far end.
            head = (k, e % 2 == 0);
            steps += 1;
        }
        // Then forwards, taking every piece once.
        used[head.0] = true;
        let mut order = vec![head];
        let mut cur = head;
        while let Some((k, e)) = next_piece(&at, &cluster, exit(cur)) {
            if used[k] {
                break;
            }
            used[k] = true;
            cur = (k, e % 2 == 1);
            order.push(cur);
        }
        let mut segs = Vec::new();
        for &(k, rev) in &order {
            let (pi, si) = subs[k];
            let s = &paths[pi].subpaths[si];
            if rev {
                segs.extend(s.reversed().segments);
            } else {
                segs.extend(s.segments.iter().cloned());
            }
        }
        report.joined += order.len() - 1;
        let (first_end, last_end) = (entry(order[0]), exit(order[order.len() - 1]));
        let closed = cluster[first_end] == cluster[last_end] && at[&cluster[first_end]].len() == 2;
        if closed {
            report.closed += 1;
        }
        let mut sub = Subpath::new(segs, closed);
        if order.len() == 1 {
            let (pi, si) = subs[order[0].0];
            let orig = &paths[pi].subpaths[si];
            if let Some(k) = orig.knots() {
                let _ = sub.set_knots(Some(k.to_vec()));
            }
        }
        chains.push((sub, subs[order[0].0].0));
    }
    // Rebuild: closed subpaths stay where they were; chains go to their first piece's path.
    let mut new_subs: Vec<Vec<Subpath>> = paths
        .iter()
        .map(|p| {
            p.subpaths
                .iter()
                .filter(|s| s.closed || s.segments.is_empty())
                .cloned()
                .collect()
        })
        .collect();
    for (sub, pi) in chains {
        new_subs[pi].push(sub);
    }
    for (p, s) in paths.iter_mut().zip(new_subs) {
        p.subpaths = s;
    }
    paths.retain(|p| !p.subpaths.is_empty());
    report
}

/// The other open-subpath end in the same two-end cluster as `end`: (its subpath, its end
/// index). None at a free end or a junction.
fn next_piece(
    at: &HashMap<usize, Vec<usize>>,
    cluster: &[usize],
    end: usize,
) -> Option<(usize, usize)> {
    let members = &at[&cluster[end]];
    if members.len() != 2 {
        return None;
    }
    let other = if members[0] == end {
        members[1]
    } else {
        members[0]
    };
    (other / 2 != end / 2).then_some((other / 2, other))
}
