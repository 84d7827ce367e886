//! The OBJ writer: paths as `l` polylines or free-form curves of the chosen type.

use super::{CurveType, FRAME_COMMENT, HERMITE_BMAT, WriteOptions};
use crate::basis::{Basis, Conversion};
use crate::bezier::{Bezier, RationalBezier};
use crate::io::{Error, fmt_f64};
use crate::path::{CurveKind, Path, Segment, Subpath};
use crate::vector::{DVec3, DVec4, Homogeneous, Vector};

/// Writes the paths as OBJ text: polylines as `l`, curves as free-form curves of the chosen
/// type, names as `o` and groups as `g`.
///
/// The paths are written in the model frame (y up, in the document's unit); the unit and
/// the page, which OBJ has no statement for, go in a comment that [`read()`](super::read()) gives back.
pub fn write(
    paths: &[Path],
    frame: &crate::io::Frame,
    opts: &WriteOptions,
    out: &mut impl std::io::Write,
) -> Result<(), Error> {
    let text = to_string(paths, frame, opts)?;
    out.write_all(text.as_bytes())?;
    Ok(())
}

/// [`write()`] into a string.
pub fn to_string(
    paths: &[Path],
    frame: &crate::io::Frame,
    opts: &WriteOptions,
) -> Result<String, Error> {
    let mut w = Writer {
        text: String::from("# written by batten\n"),
        vertices: 0,
    };
    if frame.unit != crate::io::Unit::Unitless || frame.page.is_some() {
        w.text.push_str(FRAME_COMMENT);
        if frame.unit != crate::io::Unit::Unitless {
            w.text.push_str(&format!(" unit {}", frame.unit.symbol()));
        }
        if let Some(p) = frame.page {
            w.text
                .push_str(&format!(" page {} {}", fmt_f64(p.x), fmt_f64(p.y)));
        }
        w.text.push('\n');
    }
    let paths = &*frame.model_paths(paths);
    for (pi, path) in paths.iter().enumerate() {
        if let Some(name) = &path.name {
            w.text.push_str(&format!("o {}\n", one_word(name)));
        }
        if let Some((_, g)) = path.metadata.iter().find(|(k, _)| k == "group") {
            w.text.push_str(&format!("g {}\n", one_word(g)));
        }
        let ty = match &opts.curve_type {
            CurveType::Source => match path.source.as_ref().map(|s| &s.kind) {
                Some(CurveKind::CatmullRom) => CurveType::Cardinal,
                Some(CurveKind::Taylor) => CurveType::Taylor,
                Some(CurveKind::BSpline) => CurveType::BSpline,
                Some(CurveKind::Hermite) => CurveType::Hermite,
                Some(CurveKind::BasisMatrix { matrix, step }) if !matrix.is_empty() => {
                    CurveType::BasisMatrix {
                        matrix: matrix.clone(),
                        step: *step,
                    }
                }
                _ => CurveType::Bezier,
            },
            other => other.clone(),
        };
        let keep_rat = path.source.as_ref().is_some_and(|s| s.rational);
        for sub in &path.subpaths {
            if sub.segments.is_empty() {
                continue;
            }
            if sub.segments.iter().all(|s| matches!(s, Segment::Line(_))) {
                w.polyline(sub);
            } else {
                w.curve(sub, &ty, keep_rat, opts.relative_tolerance)
                    .map_err(|message| Error::Unrepresentable { path: pi, message })?;
            }
        }
    }
    #[cfg(feature = "fill")]
    if let Some(tol) = opts.fill {
        for p in paths {
            if let Ok(m) = crate::fill::fill_path(p, tol)
                && !m.triangles.is_empty()
            {
                let name = p.name.as_ref().map(|n| format!("{}_fill", one_word(n)));
                w.text.push_str(&mesh_to_string(&m, name.as_deref()));
            }
        }
    }
    Ok(w.text)
}

/// A name as one OBJ word that reads back as written: runs of whitespace and control
/// characters become `_`, and so do `#` (a comment to the end of the line) and `\` (a
/// trailing one continues the line).
fn one_word(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut gap = false;
    for c in s.chars() {
        if c.is_whitespace() || c.is_control() {
            gap = !out.is_empty();
            continue;
        }
        if gap {
            out.push('_');
            gap = false;
        }
        out.push(if c == '#' || c == '\\' { '_' } else { c });
    }
    out
}

struct Writer {
    text: String,
    vertices: usize,
}

impl Writer {
    fn vertex(&mut self, p: DVec3, w: Option<f64>) -> usize {
        self.vertices += 1;
        let mut line = format!("v {} {} {}", fmt_f64(p.x), fmt_f64(p.y), fmt_f64(p.z));
        if let Some(w) = w {
            line.push(' ');
            line.push_str(&fmt_f64(w));
        }
        line.push('\n');
        self.text.push_str(&line);
        self.vertices
    }

    /// `cstype [rat] bspline` with the curve's own degree, knots, weights and control
    /// points (weight 1 written for a polynomial curve when `rational`).
    fn bspline(&mut self, b: &crate::bspline::BSpline<DVec3>, rational: bool) {
        let rational = rational || b.is_rational();
        let idx: Vec<String> = b
            .points()
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let w = rational.then(|| b.weights().map_or(1.0, |w| w[i]));
                self.vertex(*p, w).to_string()
            })
            .collect();
        let (lo, hi) = b.domain();
        let parm: Vec<String> = b.knots().iter().map(|x| fmt_f64(*x)).collect();
        self.text.push_str(&format!(
            "cstype {}bspline\ndeg {}\ncurv {} {} {}\nparm u {}\nend\n",
            if rational { "rat " } else { "" },
            b.degree(),
            fmt_f64(lo),
            fmt_f64(hi),
            idx.join(" "),
            parm.join(" ")
        ));
    }

    fn polyline(&mut self, sub: &Subpath) {
        let first = self.vertex(sub.segments[0].start(), None);
        let mut idx = vec![first];
        let n = sub.segments.len();
        for (k, s) in sub.segments.iter().enumerate() {
            let e = s.end();
            if sub.closed && k + 1 == n && e == sub.segments[0].start() {
                idx.push(first);
            } else {
                idx.push(self.vertex(e, None));
            }
        }
        let list: Vec<String> = idx.iter().map(|i| i.to_string()).collect();
        self.text.push_str(&format!("l {}\n", list.join(" ")));
    }

    /// Writes one subpath of curves (split where consecutive segments do not meet).
    fn curve(
        &mut self,
        sub: &Subpath,
        ty: &CurveType,
        keep_rat: bool,
        tol: f64,
    ) -> Result<(), String> {
        // A B-spline written as a B-spline is written as it is: same degree, knots, weights
        // and control points.
        if let ([Segment::BSpline(b)], CurveType::BSpline) = (sub.segments.as_slice(), ty) {
            self.bspline(b, keep_rat);
            return Ok(());
        }
        // Homogeneous Bezier pieces with their parameter intervals.
        let mut pieces: Vec<(Bezier<DVec4>, f64, f64)> = Vec::new();
        for (i, s) in sub.segments.iter().enumerate() {
            let (a, b) = match sub.knots() {
                Some(k) => (k[i], k[i + 1]),
                None => (i as f64, i as f64 + 1.0),
            };
            let hs: Vec<(Bezier<DVec4>, f64, f64)> = match s {
                Segment::Line([p, q]) => vec![(homog(&[*p, *q]), 0.0, 1.0)],
                Segment::Bezier(bz) => vec![(homog(bz.points()), 0.0, 1.0)],
                Segment::Rational(r) => vec![(r.homogeneous().clone(), 0.0, 1.0)],
                Segment::Arc(arc) => {
                    let rs = arc.to_rational();
                    let m = rs.len().max(1) as f64;
                    rs.iter()
                        .enumerate()
                        .map(|(j, r)| (r.homogeneous().clone(), j as f64 / m, (j + 1) as f64 / m))
                        .collect()
                }
                Segment::BSpline(_) => {
                    let t = s.piece_parameters();
                    s.pieces()
                        .iter()
                        .enumerate()
                        .map(|(j, piece)| {
                            let h = match piece {
                                Segment::Rational(r) => r.homogeneous().clone(),
                                other => homog(&other.control_points().unwrap_or_default()),
                            };
                            (h, t[j], t[j + 1])
                        })
                        .collect()
                }
            };
            for (h, x, y) in hs {
                pieces.push((h, a + (b - a) * x, a + (b - a) * y));
            }
        }
        let rational = keep_rat
            || pieces
                .iter()
                .any(|(h, _, _)| h.points().iter().any(|p| p.w != 1.0));
        let degree = pieces
            .iter()
            .map(|(h, _, _)| h.degree())
            .max()
            .unwrap_or(1)
            .max(1);
        let degree = match ty {
            CurveType::Cardinal | CurveType::Hermite => {
                if degree > 3 {
                    return Err(format!(
                        "a degree-{degree} curve cannot be written as a cubic ({ty:?})"
                    ));
                }
                3
            }
            CurveType::BasisMatrix { matrix, .. } => {
                let m = (matrix.len() as f64).sqrt() as usize;
                if m * m != matrix.len() || m < 2 || m - 1 < degree {
                    return Err(format!(
                        "basis matrix of {} entries does not fit degree {degree}",
                        matrix.len()
                    ));
                }
                m - 1
            }
            _ => degree,
        };
        let size = pieces
            .iter()
            .flat_map(|(h, _, _)| h.points().iter().map(|p| p.max_abs()))
            .fold(1e-300, f64::max);
        let tol = tol * size;
        // Runs of pieces that meet, for the types whose segments share control points;
        // Taylor and non-overlapping basis-matrix segments need not meet.
        let shares = match ty {
            CurveType::Taylor => false,
            CurveType::BasisMatrix { step, .. } => *step < degree + 1,
            _ => true,
        };
        let mut start = 0;
        for i in 1..=pieces.len() {
            let breaks = i == pieces.len()
                || (shares && V3::end(&pieces[i - 1].0).distance(V3::start(&pieces[i].0)) > tol);
            if breaks {
                let run: Vec<(Bezier<DVec4>, f64, f64)> = pieces[start..i]
                    .iter()
                    .map(|(h, a, b)| (h.elevate_to(degree), *a, *b))
                    .collect();
                self.run(&run, ty, degree, rational, tol)?;
                start = i;
            }
        }
        Ok(())
    }

    fn run(
        &mut self,
        run: &[(Bezier<DVec4>, f64, f64)],
        ty: &CurveType,
        n: usize,
        rational: bool,
        tol: f64,
    ) -> Result<(), String> {
        let mut knots: Vec<f64> = vec![run[0].1];
        knots.extend(run.iter().map(|r| r.2));
        if *ty == CurveType::BSpline {
            // One B-spline through the pieces, with the knots the joints' continuity allows
            // removed (within the tolerance): the minimal knot vector.
            if let Some(b) = minimal_bspline(run, &knots, rational, tol) {
                self.bspline(&b, rational);
                return Ok(());
            }
        }
        let (name, ctrl, parm, extra): (&str, Vec<DVec4>, Vec<f64>, String) = match ty {
            CurveType::Source | CurveType::Bezier | CurveType::BSpline => {
                let mut c = vec![run[0].0.points()[0]];
                for (h, _, _) in run {
                    c.extend_from_slice(&h.points()[1..]);
                }
                if *ty == CurveType::BSpline {
                    let mut x = vec![knots[0]; n + 1];
                    for t in &knots[1..knots.len() - 1] {
                        x.extend(std::iter::repeat_n(*t, n));
                    }
                    x.extend(std::iter::repeat_n(knots[knots.len() - 1], n + 1));
                    ("bspline", c, x, String::new())
                } else {
                    ("bezier", c, knots.clone(), String::new())
                }
            }
            CurveType::Taylor => {
                let c = run.iter().flat_map(|(h, _, _)| h.to_monomial()).collect();
                ("taylor", c, knots.clone(), String::new())
            }
            CurveType::Cardinal => {
                let conv = Conversion::new(&Basis::Bezier, &Basis::CatmullRom);
                let segs: Vec<Vec<DVec4>> = run
                    .iter()
                    .map(|(h, _, _)| {
                        let p = h.points();
                        conv.apply(&[p[0], p[1], p[2], p[3]]).to_vec()
                    })
                    .collect();
                let c =
                    crate::basis::join_overlapping(&segs, 1, tol, "cardinal (Catmull-Rom) curve")
                        .map_err(|e| e.to_string())?;
                ("cardinal", c, knots.clone(), String::new())
            }
            CurveType::Hermite | CurveType::BasisMatrix { .. } => {
                let (matrix, step): (Vec<f64>, usize) = match ty {
                    CurveType::BasisMatrix { matrix, step } => (matrix.clone(), *step),
                    _ => (HERMITE_BMAT.to_vec(), 2),
                };
                if step == 0 || step > n + 1 {
                    return Err(format!("bmatrix step {step} must be 1 to {}", n + 1));
                }
                let segs: Vec<Vec<DVec4>> = run
                    .iter()
                    .map(|(h, _, _)| crate::basis::monomial_to_matrix(&h.to_monomial(), &matrix))
                    .collect::<Option<_>>()
                    .ok_or("the basis matrix is singular")?;
                let c = crate::basis::join_overlapping(
                    &segs,
                    step,
                    tol,
                    "curve with this basis matrix and step",
                )
                .map_err(|e| e.to_string())?;
                let rows: Vec<String> = matrix.iter().map(|x| fmt_f64(*x)).collect();
                (
                    "bmatrix",
                    c,
                    knots.clone(),
                    format!("step {step}\nbmat u {}\n", rows.join(" ")),
                )
            }
        };
        let mut idx = Vec::with_capacity(ctrl.len());
        for h in &ctrl {
            if rational {
                let w = h.w;
                if !(w > 0.0) && name != "taylor" {
                    return Err(format!(
                        "a rational control point has weight {w}: OBJ weights must be positive"
                    ));
                }
                let p = if w != 0.0 {
                    DVec3::project(*h)
                } else {
                    h.truncate()
                };
                idx.push(self.vertex(p, Some(w)));
            } else {
                idx.push(self.vertex(h.truncate(), None));
            }
        }
        let rat = if rational { "rat " } else { "" };
        let list: Vec<String> = idx.iter().map(|i| i.to_string()).collect();
        let parm_s: Vec<String> = parm.iter().map(|x| fmt_f64(*x)).collect();
        self.text.push_str(&format!(
            "cstype {rat}{name}\ndeg {n}\n{extra}curv {} {} {}\nparm u {}\nend\n",
            fmt_f64(knots[0]),
            fmt_f64(knots[knots.len() - 1]),
            list.join(" "),
            parm_s.join(" ")
        ));
        Ok(())
    }
}

/// The B-spline through homogeneous Bezier pieces (all of one degree, meeting) over the
/// breakpoints, with every removable knot removed within `tol`.
fn minimal_bspline(
    run: &[(Bezier<DVec4>, f64, f64)],
    breaks: &[f64],
    rational: bool,
    tol: f64,
) -> Option<crate::bspline::BSpline<DVec3>> {
    use crate::bspline::BSpline;
    let b = if rational {
        let rs: Vec<RationalBezier<DVec3>> = run
            .iter()
            .map(|(h, _, _)| RationalBezier::from_homogeneous(h.clone()))
            .collect::<Result<_, _>>()
            .ok()?;
        BSpline::from_rational_pieces(&rs, breaks).ok()?
    } else {
        let bs: Vec<Bezier<DVec3>> = run
            .iter()
            .map(|(h, _, _)| Bezier::new(h.points().iter().map(|p| p.truncate()).collect()))
            .collect::<Result<_, _>>()
            .ok()?;
        BSpline::from_bezier(&bs, breaks).ok()?
    };
    Some(b.remove_knots(tol))
}

/// Helpers on homogeneous pieces.
struct V3;
impl V3 {
    fn start(h: &Bezier<DVec4>) -> DVec3 {
        DVec3::project(h.start())
    }
    fn end(h: &Bezier<DVec4>) -> DVec3 {
        DVec3::project(h.end())
    }
}

fn homog(p: &[DVec3]) -> Bezier<DVec4> {
    Bezier::from_slice(&p.iter().map(|q| q.homogenize(1.0)).collect::<Vec<_>>())
        .unwrap_or_else(|_| Bezier::from_slice(&[DVec4::W]).unwrap_or_else(|_| unreachable!()))
}

/// A triangle mesh as OBJ `v` and `f` lines under `o name`, with relative (negative)
/// indices, so that it can follow any OBJ text (e.g. [`to_string`]'s) unchanged.
#[cfg(feature = "fill")]
pub fn mesh_to_string(mesh: &crate::fill::Mesh, name: Option<&str>) -> String {
    let mut s = String::new();
    if let Some(n) = name {
        s.push_str(&format!("o {n}\n"));
    }
    for p in &mesh.positions {
        s.push_str(&format!(
            "v {} {} {}\n",
            fmt_f64(p.x),
            fmt_f64(p.y),
            fmt_f64(p.z)
        ));
    }
    let n = mesh.positions.len() as i64;
    for t in &mesh.triangles {
        let r = |i: u32| i as i64 - n;
        s.push_str(&format!("f {} {} {}\n", r(t[0]), r(t[1]), r(t[2])));
    }
    s
}
