//! Filling closed planar paths with triangles (even-odd rule, holes respected), through
//! spade's constrained Delaunay triangulation.
//!
//! spade panics when constraint edges cross in `add_constraint`, `add_constraint_edges` and
//! `bulk_load_cdt`; this module uses only `add_constraint_and_split`, which splits crossing
//! edges at their intersection, so self-intersecting outlines are filled by the even-odd rule
//! instead of failing.

use crate::path::Path;
use glam::DVec3;
use spade::handles::FixedVertexHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
use std::collections::VecDeque;

/// The most outline edges (after flattening) that [`fill_path`] triangulates: 2^20.
pub const MAX_EDGES: usize = 1 << 20;

/// A triangle mesh: positions and counter-clockwise triangles (seen against the plane's
/// normal, see [`fill_path`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// The total area of the triangles.
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize]);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }
}

/// Why a path could not be filled.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum FillError {
    /// The path has no closed subpath with an area.
    NothingToFill,
    /// The outline does not lie in one plane: the largest distance from the best plane.
    NotPlanar {
        /// Distance of the farthest point from the plane.
        deviation: f64,
    },
    /// A coordinate is not finite, or outside the range spade triangulates robustly.
    BadCoordinate(DVec3),
    /// More outline edges than [`MAX_EDGES`] after flattening, or more crossings between
    /// them than [`MAX_CROSSINGS`].
    TooLarge {
        /// The number of edges.
        edges: usize,
    },
    /// The triangulation could not be built.
    Triangulation(String),
}

impl core::fmt::Display for FillError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FillError::NothingToFill => write!(f, "no closed subpath with an area to fill"),
            FillError::NotPlanar { deviation } => write!(
                f,
                "the outline is not planar: a point lies {deviation:e} from the best plane"
            ),
            FillError::TooLarge { edges } => {
                write!(
                    f,
                    "{edges} outline edges: over {MAX_EDGES} edges or {MAX_CROSSINGS} crossings"
                )
            }
            FillError::Triangulation(why) => write!(f, "triangulation failed: {why}"),
            FillError::BadCoordinate(p) => {
                write!(
                    f,
                    "coordinate {p} cannot be triangulated (not finite or too large)"
                )
            }
        }
    }
}

impl std::error::Error for FillError {}

/// Fills the closed subpaths of a path by the even-odd rule: a point is inside when a ray
/// from it crosses the outlines an odd number of times, so a square inside a square is a
/// hole. Curves are flattened within `tolerance` first; open subpaths are passed over. All
/// closed subpaths must lie in one plane within `tolerance` (else [`FillError::NotPlanar`]).
/// Crossing outlines are split where they cross. Triangles are counter-clockwise about the
/// plane normal given by Newell's method on the outlines.
pub fn fill_path(path: &Path, tolerance: f64) -> Result<Mesh, FillError> {
    let loops: Vec<Vec<DVec3>> = path
        .subpaths
        .iter()
        .filter(|s| s.closed && !s.segments.is_empty())
        .map(|s| {
            let mut pts = s.flatten(tolerance);
            if pts.len() > 1 && pts[0] == pts[pts.len() - 1] {
                pts.pop();
            }
            pts
        })
        .filter(|l| l.len() >= 3)
        .collect();
    if let Some(p) = loops.iter().flatten().find(|p| !p.is_finite()) {
        return Err(FillError::BadCoordinate(*p));
    }
    // Newell's normal: robust for non-convex loops and sums over all loops.
    let mut normal = DVec3::ZERO;
    for l in &loops {
        for (i, a) in l.iter().enumerate() {
            let b = l[(i + 1) % l.len()];
            normal += DVec3::new(
                (a.y - b.y) * (a.z + b.z),
                (a.z - b.z) * (a.x + b.x),
                (a.x - b.x) * (a.y + b.y),
            );
        }
    }
    let Some(&origin) = loops.first().and_then(|l| l.first()) else {
        return Err(FillError::NothingToFill);
    };
    // Lobes of opposite orientation (a bow tie) cancel in Newell's sum: then take the plane
    // through the origin point, the point farthest from it, and the point farthest from
    // that line.
    let size = loops
        .iter()
        .flatten()
        .map(|p| (*p - origin).length())
        .fold(0.0, f64::max);
    if !(normal.length() > 1e-12 * size * size) {
        let far = loops
            .iter()
            .flatten()
            .max_by(|a, b| (**a - origin).length().total_cmp(&(**b - origin).length()))
            .copied()
            .unwrap_or(origin);
        normal = loops
            .iter()
            .flatten()
            .map(|p| (far - origin).cross(*p - origin))
            .max_by(|a, b| a.length().total_cmp(&b.length()))
            .unwrap_or(DVec3::ZERO);
        if !(normal.length() > 1e-12 * size * size) {
            return Err(FillError::NothingToFill);
        }
    }
    let normal = normal.normalize();
    let u = normal.any_orthonormal_vector();
    let v = normal.cross(u);
    let deviation = loops
        .iter()
        .flatten()
        .map(|p| (*p - origin).dot(normal).abs())
        .fold(0.0, f64::max);
    if deviation > tolerance {
        return Err(FillError::NotPlanar { deviation });
    }
    // The outline edges in plane coordinates, split where they cross each other, so that
    // the constraints handed to spade never cross.
    let mut pts2: Vec<[f64; 2]> = Vec::new();
    let mut orig3: Vec<DVec3> = Vec::new();
    let mut edges: Vec<[usize; 2]> = Vec::new();
    for l in &loops {
        let base = pts2.len();
        for p in l {
            let d = *p - origin;
            pts2.push([d.dot(u), d.dot(v)]);
            orig3.push(*p);
        }
        for i in 0..l.len() {
            edges.push([base + i, base + (i + 1) % l.len()]);
        }
    }
    if edges.len() > MAX_EDGES {
        return Err(FillError::TooLarge { edges: edges.len() });
    }
    let pieces =
        split_crossings(&pts2, &edges).ok_or(FillError::TooLarge { edges: edges.len() })?;
    // spade has known panics on hostile input (for example "Failed to locate position" on a
    // self-overlapping grid polygon, seen with 2.15.1); a panic there becomes an error here.
    let built = std::panic::catch_unwind(|| {
        let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
        let mut handle_of: Vec<Option<FixedVertexHandle>> = vec![None; pieces.points.len()];
        for (i, p) in pieces.points.iter().enumerate() {
            match cdt.insert(Point2::new(p[0], p[1])) {
                Ok(h) => handle_of[i] = Some(h),
                Err(_) => return Err(FillError::BadCoordinate(DVec3::new(p[0], p[1], 0.0))),
            }
        }
        let mut refused = 0usize;
        for [a, b] in &pieces.edges {
            let (Some(ha), Some(hb)) = (handle_of[*a], handle_of[*b]) else {
                continue;
            };
            if ha != hb
                && cdt.try_add_constraint(ha, hb).is_empty()
                && !cdt.exists_constraint(ha, hb)
            {
                refused += 1;
            }
        }
        Ok((cdt, handle_of, refused))
    });
    let (cdt, handle_of, refused) = match built {
        Ok(r) => r?,
        Err(_) => {
            return Err(FillError::Triangulation(
                "spade panicked on this outline".into(),
            ));
        }
    };
    if refused > 0 {
        return Err(FillError::Triangulation(format!(
            "{refused} outline piece(s) cross others where the crossing could not be resolved"
        )));
    }
    let mut original: Vec<Option<DVec3>> = vec![None; cdt.num_vertices()];
    for (i, h) in handle_of.iter().enumerate() {
        if let (Some(h), Some(p)) = (h, orig3.get(i)) {
            original[h.index()].get_or_insert(*p);
        }
    }
    // Even-odd by flooding from the hull: crossing a constraint edge flips inside/outside.
    let mut inside = vec![None::<bool>; cdt.num_all_faces()];
    let mut queue = VecDeque::new();
    for e in cdt.convex_hull() {
        for side in [e, e.rev()] {
            if let Some(f) = side.face().as_inner() {
                let parity = cdt.is_constraint_edge(side.as_undirected().fix());
                if inside[f.fix().index()].is_none() {
                    inside[f.fix().index()] = Some(parity);
                    queue.push_back(f.fix());
                }
            }
        }
    }
    while let Some(f) = queue.pop_front() {
        let here = inside[f.index()].unwrap_or(false);
        for e in cdt.face(f).adjacent_edges() {
            if let Some(g) = e.rev().face().as_inner() {
                let slot = &mut inside[g.fix().index()];
                if slot.is_none() {
                    *slot = Some(here ^ cdt.is_constraint_edge(e.as_undirected().fix()));
                    queue.push_back(g.fix());
                }
            }
        }
    }
    let mut mesh = Mesh::default();
    let mut map = vec![u32::MAX; cdt.num_vertices()];
    for f in cdt.inner_faces() {
        if inside[f.fix().index()] != Some(true) {
            continue;
        }
        let tri = f.vertices().map(|vh| {
            let i = vh.fix().index();
            if map[i] == u32::MAX {
                map[i] = mesh.positions.len() as u32;
                let p = vh.position();
                let lifted = origin + u * p.x + v * p.y;
                mesh.positions
                    .push(original.get(i).copied().flatten().unwrap_or(lifted));
            }
            map[i]
        });
        // spade's faces are counter-clockwise in (u, v), and u x v = normal.
        mesh.triangles.push(tri);
    }
    Ok(mesh)
}

/// Outline edges split at their crossings: points (the originals first) and edges.
struct Pieces {
    points: Vec<[f64; 2]>,
    edges: Vec<[usize; 2]>,
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// The most crossings between outline edges that [`fill_path`] resolves: 2^16. A scribble
/// of n edges can cross itself n^2 / 2 times; past this it is refused rather than
/// triangulated for minutes.
pub const MAX_CROSSINGS: usize = 1 << 16;

/// Splits every edge where another crosses it properly (interiors cross at one point).
/// Edges are sorted by their lowest x, and each is compared with those whose x-range
/// overlaps it: quadratic only when many edges overlap in x. `None` past
/// [`MAX_CROSSINGS`].
fn split_crossings(points: &[[f64; 2]], edges: &[[usize; 2]]) -> Option<Pieces> {
    let mut splits: Vec<Vec<(f64, usize)>> = vec![Vec::new(); edges.len()];
    let mut out_points = points.to_vec();
    let xr = |e: &[usize; 2]| {
        let (a, b) = (points[e[0]][0], points[e[1]][0]);
        (a.min(b), a.max(b))
    };
    let mut order: Vec<usize> = (0..edges.len()).collect();
    order.sort_by(|&i, &j| xr(&edges[i]).0.total_cmp(&xr(&edges[j]).0));
    for (k, &i) in order.iter().enumerate() {
        let (_, hi) = xr(&edges[i]);
        for &j in &order[k + 1..] {
            if xr(&edges[j]).0 > hi {
                break;
            }
            let [a, b] = edges[i].map(|x| points[x]);
            let [c, d] = edges[j].map(|x| points[x]);
            let (d1, d2) = (orient(a, b, c), orient(a, b, d));
            let (d3, d4) = (orient(c, d, a), orient(c, d, b));
            // Proper crossing only: touching at end points or collinear overlaps are left to
            // spade, which puts shared vertices and overlapping constraints together itself.
            if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
                let t = d3 / (d3 - d4);
                let s = d1 / (d1 - d2);
                let p = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
                let id = out_points.len();
                if id - points.len() >= MAX_CROSSINGS {
                    return None;
                }
                out_points.push(p);
                splits[i].push((t, id));
                splits[j].push((s, id));
            }
        }
    }
    let mut out_edges = Vec::with_capacity(edges.len());
    for (e, mut sp) in edges.iter().zip(splits) {
        sp.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut prev = e[0];
        for (_, id) in sp {
            out_edges.push([prev, id]);
            prev = id;
        }
        out_edges.push([prev, e[1]]);
    }
    Some(Pieces {
        points: out_points,
        edges: out_edges,
    })
}
