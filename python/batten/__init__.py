"""batten: curves between CAD, vector-graphics and 3D formats, exactly.

Arrays in, arrays out: points are float64 NumPy arrays of shape (n, 2) or (n, 3). The
kernels run natively and release the GIL.

    >>> import batten
    >>> doc = batten.read("formats/svg/corners.svg")
    >>> doc.clean(fit=0.05, enforce="g1")     # doctest: +SKIP
"""

from __future__ import annotations

import os
import warnings as _warnings
from typing import Optional, Tuple, Union

import numpy as np

from . import _batten
from ._batten import BattenError

Document = _batten.Document_

__all__ = [
    "BattenError",
    "Document",
    "read",
    "write",
    "convert",
    "convert_basis",
    "bezier_eval",
    "bezier_subdivide",
    "bezier_elevate",
    "bspline_eval",
    "bspline_insert_knot",
    "bspline_to_bezier",
    "catmull_rom",
    "natural_spline",
    "fit",
    "noise",
    "simplify",
    "flatten",
    "BASES",
]

#: The cubic bases :func:`convert_basis` knows.
BASES = ("monomial", "hermite", "bezier", "catmull_rom", "cardinal", "bspline")

PathLike = Union[str, "os.PathLike[str]"]


def _points(a, what="points", ndim=2):
    arr = np.ascontiguousarray(a, dtype=np.float64)
    if arr.ndim != ndim:
        raise ValueError(f"{what} must be a {ndim}-dimensional array, not shape {arr.shape}")
    return arr


def _warn(warns, source):
    for line, message in warns:
        where = f"{source}:{line}: " if line is not None else f"{source}: "
        _warnings.warn(where + message, UserWarning, stacklevel=3)


def read(source: Union[PathLike, bytes], format: Optional[str] = None, strict: bool = False) -> Document:
    """Reads a drawing from a path or from bytes (then `format` is needed: svg, obj, gltf,
    glb or dxf). Lenient by default: what breaks a rule is skipped and reported through
    :mod:`warnings` with its line; with ``strict`` it raises :class:`BattenError` with
    ``line`` and ``column`` (or ``json_path``)."""
    if isinstance(source, (bytes, bytearray, memoryview)):
        if format is None:
            raise ValueError("reading bytes needs a format: svg, obj, gltf, glb or dxf")
        doc = _batten.read_bytes(bytes(source), format, strict)
        _warn(doc.warnings, "<bytes>")
    else:
        path = os.fspath(source)
        doc = _batten.read_file(path, format, strict)
        _warn(doc.warnings, path)
    return doc


def write(doc: Document, path: PathLike, precision: Optional[int] = None, basis: Optional[str] = None,
          dxf_version: Optional[str] = None, tolerance: float = 1e-3, fill: bool = False) -> None:
    """Writes the document atomically, the format from the extension, with the options of
    ``batten convert``: `precision` (SVG decimals), `basis` (OBJ curve type: source,
    bezier, hermite, cardinal, taylor, bspline), `dxf_version` (r2000, r12), `tolerance`
    (approximations, in the document's unit), `fill` (meshes, OBJ and glTF). The writer's
    warnings (curves approximated, for instance) go through :mod:`warnings`."""
    p = os.fspath(path)
    _warn(_batten.write_file(doc, p, precision, basis, dxf_version, tolerance, fill), p)


_WRITE_OPTIONS = ("precision", "basis", "dxf_version", "tolerance", "fill")


def convert(src: PathLike, dst: PathLike, strict: bool = False, units: Optional[str] = None, **options) -> dict:
    """``batten convert`` from Python: reads `src` (strictly with `strict`), maps it to
    `units` (mm, cm, m, in, ft, pt, pc, px) or to the model frame (y up; an SVG written
    as SVG stays in its user space), runs the clean-up steps of :meth:`Document.clean`
    named in `options` (snap, simplify, fit, fit_corner_angle_deg, fit_free_ends,
    enforce, corner_angle_deg, flatten), writes `dst` with the options of :func:`write`
    named there, and returns the clean-up report with the read's warnings and the counts."""
    write_opts = {k: options.pop(k) for k in _WRITE_OPTIONS if k in options}
    doc = read(src, strict=strict)
    if units is not None:
        doc.to_unit(units)
    elif not (os.fspath(src).lower().endswith(".svg") and os.fspath(dst).lower().endswith(".svg")):
        doc.to_model()
    report = doc.clean(**options) if options else {}
    write(doc, dst, **write_opts)
    report["warnings"] = [m for _, m in doc.warnings]
    report["paths"] = len(doc.paths)
    report["segments"] = doc.segment_count()
    return report


def convert_basis(segments, src: str, dst: str, tension: float = 0.5) -> np.ndarray:
    """Converts cubic segments of shape (n, 4, d) between bases (see :data:`BASES`) with
    the basis matrices; `tension` is the cardinal tangent scale (0.5: Catmull-Rom)."""
    return _batten.convert_basis(_points(segments, "segments", 3), src, dst, tension)


def bezier_eval(ctrl, t) -> np.ndarray:
    """The Bezier curve of control points (m, d), any degree, at the parameters `t`."""
    return _batten.bezier_eval(_points(ctrl, "control points"), np.ascontiguousarray(t, dtype=np.float64).ravel())


def bspline_eval(degree: int, knots, ctrl, u, weights=None) -> np.ndarray:
    """A B-spline (or NURBS, with `weights`) at the knot parameters `u`: (len(u), d)."""
    k, c, w = _knots_ctrl_weights(knots, ctrl, weights)
    return _batten.bspline_eval(degree, k, c, np.ascontiguousarray(u, dtype=np.float64).ravel(), w)


def catmull_rom(points, alpha: float = 0.5, closed: bool = False) -> np.ndarray:
    """The Catmull-Rom spline through `points` as Bezier segments (n, 4, d): `alpha` 0
    uniform, 0.5 centripetal, 1 chord length."""
    return _batten.catmull_rom(_points(points), alpha, closed)


def natural_spline(points, alpha: float = 0.5, closed: bool = False) -> np.ndarray:
    """The natural C2 cubic spline through `points` as Bezier segments (n, 4, d)."""
    return _batten.natural_spline(_points(points), alpha, closed)


def fit(
    points,
    tolerance: float,
    corner_angle_deg: float = 45.0,
    closed: bool = False,
    free_ends: bool = False,
    noise_factor: Optional[float] = None,
):
    """Fits a noisy polyline with G1 cubic Bezier segments, every point within
    `tolerance` (raised to `noise_factor` times the largest noise :func:`noise` measures,
    when given; 2 is what `batten convert --fit auto` uses): returns (segments (k, 4, d),
    corner indices, largest error)."""
    return _batten.fit(_points(points), tolerance, corner_angle_deg, closed, free_ends, noise_factor)


def noise(points, closed: bool = False) -> Optional[Tuple[float, float]]:
    """The noise of a polyline measured from its second differences (median, so corners do
    not count): `(sigma, largest)`, sigma per coordinate and largest = sigma sqrt(2 ln n),
    the distance a tolerance must exceed; None for fewer than 5 distinct points."""
    return _batten.noise(_points(points), closed)


def bezier_subdivide(ctrl, t: float):
    """Splits a Bezier curve at `t`: the control points over [0, t] and over [t, 1]."""
    return _batten.bezier_subdivide(_points(ctrl, "control points"), t)


def bezier_elevate(ctrl, degree: int) -> np.ndarray:
    """The same Bezier curve at a higher `degree` (exact)."""
    return _batten.bezier_elevate(_points(ctrl, "control points"), degree)


def _knots_ctrl_weights(knots, ctrl, weights):
    w = None if weights is None else np.ascontiguousarray(weights, dtype=np.float64)
    return np.ascontiguousarray(knots, dtype=np.float64), _points(ctrl, "control points"), w


def bspline_insert_knot(degree: int, knots, ctrl, u: float, times: int = 1, weights=None):
    """Inserts knot `u` `times` times (Boehm): (knots, control points, weights or None)."""
    k, c, w = _knots_ctrl_weights(knots, ctrl, weights)
    return _batten.bspline_insert_knot(degree, k, c, u, times, w)


def bspline_to_bezier(degree: int, knots, ctrl, weights=None):
    """The Bezier pieces of a B-spline or NURBS, one per knot span: a list of
    (control points, weights or None)."""
    k, c, w = _knots_ctrl_weights(knots, ctrl, weights)
    return _batten.bspline_to_bezier(degree, k, c, w)


def simplify(points, tolerance: float) -> np.ndarray:
    """Ramer-Douglas-Peucker: the polyline's vertices kept within `tolerance`."""
    return _batten.simplify(_points(points), tolerance)


def flatten(ctrl, tolerance: float) -> np.ndarray:
    """A polyline within `tolerance` of the Bezier curve `ctrl` (its start included)."""
    return _batten.flatten(_points(ctrl, "control points"), tolerance)
