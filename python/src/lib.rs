//! `batten._batten`, the native half of the `batten` Python package: documents read and
//! written in every format, the clean-up pipeline, and the kernels (bases, Bezier,
//! B-splines, interpolation, fitting, flattening, continuity) on NumPy arrays.
//!
//! Points cross as float64 arrays of shape `(n, 2)` or `(n, 3)`; 2D points are computed in
//! the plane z = 0, which is exact (every kernel is affine), and come back with two columns.
//! Long calls release the GIL. The Python package (`python/batten/__init__.py`) adds the
//! Pythonic layer: paths or bytes in, warnings through `warnings`.

use batten::clean::{EnforceStep, Pipeline};
use batten::continuity::{self, Continuity, EnforceOptions, Tolerances};
use batten::curve::ParamCurveFlatten;
use batten::fit::{FitOptions, fit as fit_points};
use batten::io::{self, Document, Format};
use batten::spline::{self, Ends, Parameterization, Shape};
use batten::vector::Homogeneous;
use batten::{BSpline, Basis, Bezier, Conversion, DVec2, DVec3, Segment, Subpath, Tension};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(
    _batten,
    BattenError,
    PyException,
    "An error from batten: a file that breaks its format's rules (with `line` and `column`, or `json_path`), a curve a kernel refuses, or bad arguments."
);

/// A batten I/O error as a `BattenError` carrying its place.
fn io_err(py: Python<'_>, e: &io::Error, file: Option<&str>) -> PyErr {
    let text = match file {
        Some(f) => format!("{f}: {e}"),
        None => e.to_string(),
    };
    let err = BattenError::new_err(text);
    let v = err.value(py);
    let none = py.None();
    let (mut line, mut column, mut json_path) = (none.clone_ref(py), none.clone_ref(py), none);
    match e {
        io::Error::Syntax {
            line: l, column: c, ..
        } => {
            line = l
                .into_pyobject(py)
                .map(|x| x.into_any().unbind())
                .unwrap_or(line);
            column = c
                .into_pyobject(py)
                .map(|x| x.into_any().unbind())
                .unwrap_or(column);
        }
        io::Error::Invalid { json_path: p, .. } => {
            json_path = p
                .into_pyobject(py)
                .map(|x| x.into_any().unbind())
                .unwrap_or(json_path);
        }
        _ => {}
    }
    let _ = v.setattr("line", line);
    let _ = v.setattr("column", column);
    let _ = v.setattr("json_path", json_path);
    let _ = v.setattr("file", file);
    err
}

/// A NumPy array of points, `(n, d)`.
type Points<'py> = Bound<'py, PyArray2<f64>>;
/// A NumPy array of weights or knots.
type Values<'py> = Bound<'py, PyArray1<f64>>;

fn kernel_err(e: batten::Error) -> PyErr {
    BattenError::new_err(e.to_string())
}

// ---- arrays ----

/// Rows of an `(n, d)` array, d in {1, 2, 3}, as points (zeros beyond d).
fn points_of(a: &PyReadonlyArray2<'_, f64>) -> PyResult<(Vec<DVec3>, usize)> {
    let a = a.as_array();
    let d = a.ncols();
    if !(1..=3).contains(&d) {
        return Err(PyValueError::new_err(format!(
            "points must have 1 to 3 columns, not {d}"
        )));
    }
    let pts = a
        .rows()
        .into_iter()
        .map(|r| {
            DVec3::new(
                r[0],
                if d > 1 { r[1] } else { 0.0 },
                if d > 2 { r[2] } else { 0.0 },
            )
        })
        .collect();
    Ok((pts, d))
}

fn array_of<'py>(py: Python<'py>, pts: &[DVec3], d: usize) -> Bound<'py, PyArray2<f64>> {
    let mut a = Array2::<f64>::zeros((pts.len(), d));
    for (i, p) in pts.iter().enumerate() {
        for j in 0..d {
            a[[i, j]] = p[j];
        }
    }
    a.into_pyarray(py)
}

fn cubics_array<'py>(
    py: Python<'py>,
    cubics: &[[DVec3; 4]],
    d: usize,
) -> Bound<'py, PyArray3<f64>> {
    let mut a = Array3::<f64>::zeros((cubics.len(), 4, d));
    for (i, c) in cubics.iter().enumerate() {
        for (k, p) in c.iter().enumerate() {
            for j in 0..d {
                a[[i, k, j]] = p[j];
            }
        }
    }
    a.into_pyarray(py)
}

fn basis_of(name: &str, tension: f64) -> PyResult<Basis> {
    Ok(match name {
        "monomial" => Basis::Monomial,
        "hermite" => Basis::Hermite,
        "bezier" => Basis::Bezier,
        "catmull_rom" => Basis::CatmullRom,
        "bspline" => Basis::BSpline,
        "cardinal" => Basis::Cardinal(Tension::new(tension).map_err(kernel_err)?),
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown basis '{other}': monomial, hermite, bezier, catmull_rom, cardinal or bspline"
            )));
        }
    })
}

// ---- kernels ----

/// Converts segments of shape `(n, 4, d)` from one cubic basis to another, exactly by the
/// basis matrices (`T_BH`, `T_CH` and the rest). `tension` is the cardinal tangent scale.
#[pyfunction]
#[pyo3(signature = (segments, src, dst, tension = 0.5))]
fn convert_basis<'py>(
    py: Python<'py>,
    segments: PyReadonlyArray3<'py, f64>,
    src: &str,
    dst: &str,
    tension: f64,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let conv = Conversion::new(&basis_of(src, tension)?, &basis_of(dst, tension)?);
    let a = segments.as_array();
    let (n, four, d) = a.dim();
    if four != 4 || !(1..=3).contains(&d) {
        return Err(PyValueError::new_err(format!(
            "segments must have shape (n, 4, d) with d from 1 to 3, not {:?}",
            a.dim()
        )));
    }
    let g: Vec<[DVec3; 4]> = (0..n)
        .map(|i| {
            std::array::from_fn(|k| {
                let c = |j: usize| if j < d { a[[i, k, j]] } else { 0.0 };
                DVec3::new(c(0), c(1), c(2))
            })
        })
        .collect();
    let out = py.detach(|| g.iter().map(|s| conv.apply(s)).collect::<Vec<_>>());
    Ok(cubics_array(py, &out, d))
}

fn bezier_of(ctrl: &PyReadonlyArray2<'_, f64>) -> PyResult<(Bezier<DVec3>, usize)> {
    let (pts, d) = points_of(ctrl)?;
    Ok((Bezier::new(pts).map_err(kernel_err)?, d))
}

/// The Bezier curve of control points `(m, d)` (any degree) at the parameters `t`, by de
/// Casteljau: an array `(len(t), d)`. Parameters outside [0, 1] extrapolate.
#[pyfunction]
fn bezier_eval<'py>(
    py: Python<'py>,
    ctrl: PyReadonlyArray2<'py, f64>,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (b, d) = bezier_of(&ctrl)?;
    let ts = t.as_array().to_vec();
    let out = py.detach(|| ts.iter().map(|&u| b.eval(u)).collect::<Vec<_>>());
    Ok(array_of(py, &out, d))
}

/// Splits a Bezier curve at `t`: the control points of the pieces over [0, t] and [t, 1].
#[pyfunction]
fn bezier_subdivide<'py>(
    py: Python<'py>,
    ctrl: PyReadonlyArray2<'py, f64>,
    t: f64,
) -> PyResult<(Points<'py>, Points<'py>)> {
    let (b, d) = bezier_of(&ctrl)?;
    let (l, r) = b.subdivide(t);
    Ok((array_of(py, l.points(), d), array_of(py, r.points(), d)))
}

/// The same Bezier curve at degree `degree` (exact elevation).
#[pyfunction]
fn bezier_elevate<'py>(
    py: Python<'py>,
    ctrl: PyReadonlyArray2<'py, f64>,
    degree: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (b, d) = bezier_of(&ctrl)?;
    if degree < b.degree() || degree > 64 {
        return Err(PyValueError::new_err(format!(
            "cannot elevate degree {} to {degree}",
            b.degree()
        )));
    }
    Ok(array_of(py, b.elevate_to(degree).points(), d))
}

fn bspline_of(
    degree: usize,
    knots: &PyReadonlyArray1<'_, f64>,
    ctrl: &PyReadonlyArray2<'_, f64>,
    weights: &Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<(BSpline<DVec3>, usize)> {
    let (pts, d) = points_of(ctrl)?;
    let w = weights.as_ref().map(|w| w.as_array().to_vec());
    let b = BSpline::new(degree, knots.as_array().to_vec(), pts, w).map_err(kernel_err)?;
    Ok((b, d))
}

/// `u` evaluated on the spline, flattened row by row into `d` columns.
fn eval_flat<V: Homogeneous>(b: &BSpline<V>, us: &[f64], d: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(us.len() * d);
    for &x in us {
        let p = b.eval(x);
        out.extend((0..d).map(|j| p.coord(j)));
    }
    out
}

/// A B-spline or NURBS curve (degree, knots, control points `(n, d)`, optional weights) at
/// the knot parameters `u` (de Boor), as `(len(u), d)`. Parameters are clamped to the
/// domain `[knots[degree], knots[n]]`. 2D curves are evaluated in 2D.
#[pyfunction]
#[pyo3(signature = (degree, knots, ctrl, u, weights = None))]
fn bspline_eval<'py>(
    py: Python<'py>,
    degree: usize,
    knots: PyReadonlyArray1<'py, f64>,
    ctrl: PyReadonlyArray2<'py, f64>,
    u: PyReadonlyArray1<'py, f64>,
    weights: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (pts, d) = points_of(&ctrl)?;
    let w = weights.as_ref().map(|w| w.as_array().to_vec());
    let k = knots.as_array().to_vec();
    let us = u.as_array();
    let us: std::borrow::Cow<'_, [f64]> = match us.as_slice() {
        Some(s) => s.into(),
        None => us.to_vec().into(),
    };
    let flat = if d == 2 {
        let pts2: Vec<DVec2> = pts.iter().map(|p| p.truncate()).collect();
        let b = BSpline::new(degree, k, pts2, w).map_err(kernel_err)?;
        py.detach(|| eval_flat(&b, &us, d))
    } else {
        let b = BSpline::new(degree, k, pts, w).map_err(kernel_err)?;
        py.detach(|| eval_flat(&b, &us, d))
    };
    let n = flat.len() / d;
    Array2::from_shape_vec((n, d), flat)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| BattenError::new_err(e.to_string()))
}

/// Inserts knot `u` `times` times (Boehm): `(knots, ctrl, weights)` of the same curve.
#[pyfunction]
#[pyo3(signature = (degree, knots, ctrl, u, times = 1, weights = None))]
fn bspline_insert_knot<'py>(
    py: Python<'py>,
    degree: usize,
    knots: PyReadonlyArray1<'py, f64>,
    ctrl: PyReadonlyArray2<'py, f64>,
    u: f64,
    times: usize,
    weights: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<(Values<'py>, Points<'py>, Option<Values<'py>>)> {
    let (b, d) = bspline_of(degree, &knots, &ctrl, &weights)?;
    let c = b.insert_knot(u, times).map_err(kernel_err)?;
    Ok((
        Array1::from(c.knots().to_vec()).into_pyarray(py),
        array_of(py, c.points(), d),
        c.weights()
            .map(|w| Array1::from(w.to_vec()).into_pyarray(py)),
    ))
}

/// The Bezier pieces of a B-spline or NURBS curve, one per knot span: a list of
/// `(control points, weights or None)`.
#[pyfunction]
#[pyo3(signature = (degree, knots, ctrl, weights = None))]
fn bspline_to_bezier<'py>(
    py: Python<'py>,
    degree: usize,
    knots: PyReadonlyArray1<'py, f64>,
    ctrl: PyReadonlyArray2<'py, f64>,
    weights: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Vec<(Points<'py>, Option<Values<'py>>)>> {
    let (b, d) = bspline_of(degree, &knots, &ctrl, &weights)?;
    Ok(if b.is_rational() {
        b.rational_pieces()
            .iter()
            .map(|r| {
                (
                    array_of(py, &r.points(), d),
                    Some(Array1::from(r.weights()).into_pyarray(py)),
                )
            })
            .collect()
    } else {
        b.bezier_pieces()
            .iter()
            .map(|p| (array_of(py, p.points(), d), None))
            .collect()
    })
}

fn parameterization(alpha: f64) -> Parameterization {
    Parameterization::Alpha(alpha)
}

/// A Catmull-Rom spline through `points` (`alpha` 0 uniform, 0.5 centripetal, 1 chord
/// length), as cubic Bezier segments `(n, 4, d)`; open ends reflect.
#[pyfunction]
#[pyo3(signature = (points, alpha = 0.5, closed = false))]
fn catmull_rom<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    alpha: f64,
    closed: bool,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let (pts, d) = points_of(&points)?;
    let shape = if closed {
        Shape::Closed
    } else {
        Shape::Open(Ends::Reflect)
    };
    let s = spline::catmull_rom(&pts, parameterization(alpha), shape).map_err(kernel_err)?;
    let cubics: Vec<[DVec3; 4]> = s.segments().map(|c| c.points).collect();
    Ok(cubics_array(py, &cubics, d))
}

/// The natural C2 cubic spline through `points` (knots by `alpha` as in
/// [`catmull_rom`]), as Bezier segments `(n, 4, d)`.
#[pyfunction]
#[pyo3(signature = (points, alpha = 0.5, closed = false))]
fn natural_spline<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    alpha: f64,
    closed: bool,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let (pts, d) = points_of(&points)?;
    let s = spline::natural_cubic(&pts, parameterization(alpha), closed).map_err(kernel_err)?;
    let cubics: Vec<[DVec3; 4]> = s.segments().map(|c| c.points).collect();
    Ok(cubics_array(py, &cubics, d))
}

/// The noise of a polyline `(n, d)` measured from its second differences (see
/// `batten::fit::noise`): `(sigma, largest)`, or `None` for fewer than 5 distinct points.
#[pyfunction]
#[pyo3(signature = (points, closed = false))]
fn noise<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    closed: bool,
) -> PyResult<Option<(f64, f64)>> {
    let (pts, _) = points_of(&points)?;
    Ok(py
        .detach(|| batten::fit::noise(&pts, closed))
        .map(|n| (n.sigma, n.largest)))
}

/// Fits a noisy polyline `(n, d)` with G1 cubic Bezier segments within `tolerance` (raised
/// to `noise_factor` times the largest measured noise when that is given):
/// `(segments (k, 4, d), indices of the corners, largest error)`.
#[pyfunction]
#[pyo3(signature = (points, tolerance, corner_angle_deg = 45.0, closed = false, free_ends = false, noise_factor = None))]
#[allow(clippy::too_many_arguments)]
fn fit<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    tolerance: f64,
    corner_angle_deg: f64,
    closed: bool,
    free_ends: bool,
    noise_factor: Option<f64>,
) -> PyResult<(Bound<'py, PyArray3<f64>>, Vec<usize>, f64)> {
    let (pts, d) = points_of(&points)?;
    let opts = FitOptions::default()
        .with_tolerance(tolerance)
        .with_corner_angle_deg(corner_angle_deg)
        .with_free_ends(free_ends)
        .with_noise_factor(noise_factor);
    let f = py
        .detach(|| fit_points(&pts, closed, &opts))
        .map_err(|e| BattenError::new_err(e.to_string()))?;
    let cubics: Vec<[DVec3; 4]> = f.cubics.iter().map(|c| c.points).collect();
    Ok((cubics_array(py, &cubics, d), f.corners, f.max_error))
}

/// Ramer-Douglas-Peucker simplification of a polyline `(n, d)` within `tolerance`.
#[pyfunction]
fn simplify<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    tolerance: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (pts, d) = points_of(&points)?;
    let out = py.detach(|| batten::clean::simplify_points(&pts, tolerance));
    Ok(array_of(py, &out, d))
}

/// A polyline within `tolerance` of the Bezier curve `ctrl` (any degree), start included.
#[pyfunction]
fn flatten<'py>(
    py: Python<'py>,
    ctrl: PyReadonlyArray2<'py, f64>,
    tolerance: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (b, d) = bezier_of(&ctrl)?;
    let mut out = vec![b.start()];
    b.flatten(tolerance, &mut out);
    Ok(array_of(py, &out, d))
}

// ---- the model ----

/// A document read from a file: its paths (each a list of subpaths of segments), its unit,
/// and the warnings of a lenient read.
#[pyclass(module = "batten._batten")]
struct Document_ {
    doc: Document,
}

fn level_of(name: &str) -> PyResult<Continuity> {
    Ok(match name.to_ascii_lowercase().as_str() {
        "c0" => Continuity::C0,
        "g1" => Continuity::G1,
        "c1" => Continuity::C1,
        other => {
            return Err(PyValueError::new_err(format!(
                "enforce takes c0, g1 or c1, not '{other}'"
            )));
        }
    })
}

fn segment_dict<'py>(py: Python<'py>, s: &Segment) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let pts = |p: &[DVec3]| array_of(py, p, 3);
    match s {
        Segment::Line(p) => {
            d.set_item("kind", "line")?;
            d.set_item("degree", 1)?;
            d.set_item("control_points", pts(p))?;
        }
        Segment::Bezier(b) => {
            d.set_item("kind", "bezier")?;
            d.set_item("degree", b.degree())?;
            d.set_item("control_points", pts(b.points()))?;
        }
        Segment::Rational(r) => {
            d.set_item("kind", "rational")?;
            d.set_item("degree", r.degree())?;
            d.set_item("control_points", pts(&r.points()))?;
            d.set_item("weights", Array1::from(r.weights()).into_pyarray(py))?;
        }
        Segment::Arc(a) => {
            d.set_item("kind", "arc")?;
            d.set_item("center", pts(&[a.center]))?;
            d.set_item("u", pts(&[a.u]))?;
            d.set_item("v", pts(&[a.v]))?;
            d.set_item("start_angle", a.start)?;
            d.set_item("sweep", a.sweep)?;
            let (r, w): (Vec<_>, Vec<_>) = a
                .to_rational()
                .iter()
                .map(|r| (r.points(), r.weights()))
                .unzip();
            d.set_item(
                "rational_pieces",
                r.iter()
                    .zip(&w)
                    .map(|(p, w)| (pts(p), Array1::from(w.clone()).into_pyarray(py)))
                    .collect::<Vec<_>>(),
            )?;
        }
        Segment::BSpline(b) => {
            d.set_item("kind", "bspline")?;
            d.set_item("degree", b.degree())?;
            d.set_item("control_points", pts(b.points()))?;
            d.set_item("knots", Array1::from(b.knots().to_vec()).into_pyarray(py))?;
            if let Some(w) = b.weights() {
                d.set_item("weights", Array1::from(w.to_vec()).into_pyarray(py))?;
            }
        }
    }
    Ok(d)
}

fn subpath_dict<'py>(py: Python<'py>, s: &Subpath) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("closed", s.closed)?;
    d.set_item(
        "knots",
        s.knots().map(|k| Array1::from(k.to_vec()).into_pyarray(py)),
    )?;
    let segs = PyList::empty(py);
    for seg in &s.segments {
        segs.append(segment_dict(py, seg)?)?;
    }
    d.set_item("segments", segs)?;
    Ok(d)
}

fn json_to_py(py: Python<'_>, v: &serde_json::Value) -> PyResult<Py<PyAny>> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => py.None(),
        J::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        J::Number(n) => match n.as_i64() {
            Some(i) => i.into_pyobject(py)?.into_any().unbind(),
            None => n
                .as_f64()
                .unwrap_or(f64::NAN)
                .into_pyobject(py)?
                .into_any()
                .unbind(),
        },
        J::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        J::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any().unbind()
        }
        J::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any().unbind()
        }
    })
}

#[pymethods]
impl Document_ {
    /// The paths as dictionaries: `name`, `metadata` (dict), `subpaths`, each subpath with
    /// `closed`, `knots` and `segments` (`kind`, `degree`, `control_points` (m, 3),
    /// `weights`, `knots`; arcs their centre, semi-diameters and angles).
    #[getter]
    fn paths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for p in &self.doc.paths {
            let d = PyDict::new(py);
            d.set_item("name", p.name.as_deref())?;
            let meta = PyDict::new(py);
            for (k, v) in &p.metadata {
                meta.set_item(k, v)?;
            }
            d.set_item("metadata", meta)?;
            let subs = PyList::empty(py);
            for s in &p.subpaths {
                subs.append(subpath_dict(py, s)?)?;
            }
            d.set_item("subpaths", subs)?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// The unit of the coordinates, lower case (`"mm"`, `"in"`, `"px"`, ..., or
    /// `"unitless"`).
    #[getter]
    fn unit(&self) -> String {
        format!("{:?}", self.doc.frame.unit).to_lowercase()
    }

    /// The warnings of a lenient read, as `(line or None, message)`.
    #[getter]
    fn warnings(&self) -> Vec<(Option<usize>, String)> {
        self.doc
            .warnings
            .iter()
            .map(|w| (w.line, w.message.clone()))
            .collect()
    }

    /// The number of segments over all paths.
    fn segment_count(&self) -> usize {
        self.doc.segment_count()
    }

    /// The diagonal of the bounds: the scale relative tolerances refer to.
    fn size(&self) -> f64 {
        self.doc.size()
    }

    /// Maps the coordinates to the model frame (y up) in `unit` (mm, cm, m, in, ft, pt,
    /// pc, px), exactly scaled; a unitless document is read as being in it.
    // The name is the Rust API's `Document::to_unit`, which changes the document in place.
    #[allow(clippy::wrong_self_convention)]
    fn to_unit(&mut self, unit: &str) -> PyResult<()> {
        self.doc.to_unit(unit_of(unit)?);
        Ok(())
    }

    /// Maps the coordinates to the model frame (y up, in the document's unit).
    // The name is the Rust API's `Document::to_model`, which changes the document in place.
    #[allow(clippy::wrong_self_convention)]
    fn to_model(&mut self) {
        self.doc.to_model();
    }

    /// Runs the clean-up pipeline (the steps of `batten convert`): snap, simplify, fit,
    /// enforce ("c0", "g1", "c1"), flatten; returns its report as a dict.
    #[pyo3(signature = (snap = None, simplify = None, fit = None, fit_corner_angle_deg = 45.0, fit_free_ends = false, enforce = None, corner_angle_deg = 10.0, flatten = None))]
    #[allow(clippy::too_many_arguments)]
    fn clean<'py>(
        &mut self,
        py: Python<'py>,
        snap: Option<f64>,
        simplify: Option<f64>,
        fit: Option<f64>,
        fit_corner_angle_deg: f64,
        fit_free_ends: bool,
        enforce: Option<&str>,
        corner_angle_deg: f64,
        flatten: Option<f64>,
    ) -> PyResult<Py<PyAny>> {
        let level = enforce.map(level_of).transpose()?;
        let pipeline = Pipeline::default()
            .with_snap(snap)
            .with_simplify(simplify)
            .with_fit(fit.map(|t| {
                FitOptions::default()
                    .with_tolerance(t)
                    .with_corner_angle_deg(fit_corner_angle_deg)
                    .with_free_ends(fit_free_ends)
            }))
            .with_enforce(level.map(|l| {
                EnforceStep::new(l).with_options(
                    EnforceOptions::default()
                        .with_corner_angle_deg(corner_angle_deg)
                        .with_bend_lines(true),
                )
            }))
            .with_flatten(flatten);
        let doc = &mut self.doc;
        let report = py
            .detach(|| pipeline.run(doc))
            .map_err(|e| BattenError::new_err(e.to_string()))?;
        let v = serde_json::to_value(&report).map_err(|e| BattenError::new_err(e.to_string()))?;
        json_to_py(py, &v)
    }

    /// The joints of subpath `subpath` of path `path`: dicts with `index`, `position`,
    /// `gap`, `angle_deg`, `speed_ratio`, `curvature_difference` and `continuity` (one of
    /// "none", "C0", "G1", "C1", "G2", "C2", in that order).
    #[pyo3(signature = (path = 0, subpath = 0))]
    fn analyze<'py>(&self, py: Python<'py>, path: usize, subpath: usize) -> PyResult<Py<PyAny>> {
        let s = self
            .doc
            .paths
            .get(path)
            .and_then(|p| p.subpaths.get(subpath))
            .ok_or_else(|| PyValueError::new_err(format!("no subpath {subpath} of path {path}")))?;
        let joints = continuity::analyze(s, &Tolerances::for_size(self.doc.size()));
        let v = serde_json::to_value(&joints).map_err(|e| BattenError::new_err(e.to_string()))?;
        json_to_py(py, &v)
    }
}

fn format_of(name: Option<&str>, path: Option<&std::path::Path>) -> PyResult<Format> {
    let f = match name {
        Some(n) => Format::from_path(std::path::Path::new(&format!(
            "x.{}",
            n.trim_start_matches('.')
        ))),
        None => path.and_then(Format::from_path),
    };
    f.ok_or_else(|| PyValueError::new_err("unknown format: svg, obj, gltf, glb or dxf"))
}

/// Reads a file (the format from its extension unless `format` names it).
#[pyfunction]
#[pyo3(signature = (path, format = None, strict = false))]
fn read_file(
    py: Python<'_>,
    path: &str,
    format: Option<&str>,
    strict: bool,
) -> PyResult<Document_> {
    let p = std::path::Path::new(path);
    let f = format_of(format, Some(p))?;
    let opts = io::ReadOptions::default().with_strict(strict);
    let doc = py
        .detach(|| io::read_file_with(p, Some(f), &opts))
        .map_err(|e| io_err(py, &e, Some(path)))?;
    Ok(Document_ { doc })
}

/// Reads a file's bytes in the named format.
#[pyfunction]
#[pyo3(signature = (data, format, strict = false))]
fn read_bytes(py: Python<'_>, data: &[u8], format: &str, strict: bool) -> PyResult<Document_> {
    let f = format_of(Some(format), None)?;
    let opts = io::ReadOptions::default().with_strict(strict);
    let doc = py
        .detach(|| io::read_bytes(data, f, &opts))
        .map_err(|e| io_err(py, &e, None))?;
    Ok(Document_ { doc })
}

fn unit_of(name: &str) -> PyResult<io::Unit> {
    use io::Unit;
    [
        Unit::Mm,
        Unit::Cm,
        Unit::M,
        Unit::In,
        Unit::Ft,
        Unit::Pt,
        Unit::Pc,
        Unit::Px,
    ]
    .into_iter()
    .find(|u| u.symbol() == name)
    .ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown unit '{name}': mm, cm, m, in, ft, pt, pc or px"
        ))
    })
}

/// Writes the document (atomically); the format from the extension. `precision`: SVG
/// decimals; `basis`: the OBJ curve type (source, bezier, hermite, cardinal, taylor,
/// bspline); `dxf_version`: r2000 or r12; `tolerance`: how far approximations may move a
/// curve, in the document's unit (curves SVG cannot hold, glTF pieces and previews, R12
/// polylines); `fill`: meshes of closed planar paths (OBJ, glTF). Returns the writer's
/// warnings as `(line or None, message)`.
#[pyfunction]
#[pyo3(signature = (doc, path, precision = None, basis = None, dxf_version = None, tolerance = 1e-3, fill = false))]
#[allow(clippy::too_many_arguments)]
fn write_file(
    py: Python<'_>,
    doc: &Document_,
    path: &str,
    precision: Option<usize>,
    basis: Option<&str>,
    dxf_version: Option<&str>,
    tolerance: f64,
    fill: bool,
) -> PyResult<Vec<(Option<usize>, String)>> {
    use io::obj::CurveType;
    let mut opts = io::WriteOptions::default();
    opts.svg = opts
        .svg
        .with_precision(precision)
        .with_approximate(Some(tolerance));
    opts.obj = opts.obj.with_curve_type(match basis.unwrap_or("source") {
        "source" => CurveType::Source,
        "bezier" => CurveType::Bezier,
        "hermite" => CurveType::Hermite,
        "cardinal" => CurveType::Cardinal,
        "taylor" => CurveType::Taylor,
        "bspline" => CurveType::BSpline,
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown OBJ basis '{other}': source, bezier, hermite, cardinal, taylor or bspline"
            )));
        }
    });
    opts.obj = opts
        .obj
        .with_fill(fill.then(|| tolerance.min(doc.doc.size() * 1e-3)));
    opts.gltf = opts
        .gltf
        .with_tolerance(tolerance * doc.doc.frame.unit.factor_to(io::Unit::M))
        .with_fill(fill);
    opts.dxf =
        opts.dxf
            .with_tolerance(tolerance)
            .with_version(match dxf_version.unwrap_or("r2000") {
                "r2000" => io::dxf::Version::R2000,
                "r12" => io::dxf::Version::R12,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "unknown DXF version '{other}': r2000 or r12"
                    )));
                }
            });
    let w = py
        .detach(|| io::write_file(std::path::Path::new(path), &doc.doc, &opts))
        .map_err(|e| io_err(py, &e, Some(path)))?;
    Ok(w.into_iter().map(|w| (w.line, w.message)).collect())
}

/// The native module.
#[pymodule]
fn _batten(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("BattenError", m.py().get_type::<BattenError>())?;
    m.add_class::<Document_>()?;
    for f in [
        wrap_pyfunction!(convert_basis, m)?,
        wrap_pyfunction!(bezier_eval, m)?,
        wrap_pyfunction!(bezier_subdivide, m)?,
        wrap_pyfunction!(bezier_elevate, m)?,
        wrap_pyfunction!(bspline_eval, m)?,
        wrap_pyfunction!(bspline_insert_knot, m)?,
        wrap_pyfunction!(bspline_to_bezier, m)?,
        wrap_pyfunction!(catmull_rom, m)?,
        wrap_pyfunction!(natural_spline, m)?,
        wrap_pyfunction!(fit, m)?,
        wrap_pyfunction!(noise, m)?,
        wrap_pyfunction!(simplify, m)?,
        wrap_pyfunction!(flatten, m)?,
        wrap_pyfunction!(read_file, m)?,
        wrap_pyfunction!(read_bytes, m)?,
        wrap_pyfunction!(write_file, m)?,
    ] {
        m.add_function(f)?;
    }
    Ok(())
}
