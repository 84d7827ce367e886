"""ezdxf as an independent DXF reader for batten's tests (tests/dxf.rs).

For each DXF file named on the command line, prints one JSON line:
  {"file": ..., "curves": [{"type": "LINE", "on": [[x, y, z], ...], "poly": [...]}, ...]}
or {"file": ..., "error": "..."} when ezdxf cannot read it.

The curves are the model space's curve entities in file order (LINE, LWPOLYLINE, POLYLINE
that is not a mesh, ARC, CIRCLE, ELLIPSE, SPLINE, HATCH), INSERTs exploded
into their blocks' entities recursively (ezdxf's virtual_entities, which apply the block
transform). "on" holds points exactly on the curve (ends, and 33 parameters of each arc,
ellipse and spline, from ezdxf's construction tools: a SPLINE of fit points only is
interpolated as ezdxf does, as a cubic with chord-length knots); "poly" is ezdxf's flattening of the
curve within 1e-4 of the curve's own size, for the check in the other direction.

With --audit (for files batten wrote) the file must load with ezdxf's strict readfile (no
recovery), and the line also holds "audit": {"errors": [...], "fixes": [...]}, what
ezdxf's auditor found and repaired.

Usage: python3 tools/dxf_oracle.py [--audit] FILE...
"""

import json
import math
import sys

import ezdxf
from ezdxf import path as ezpath
from ezdxf import recover

CURVES = {"LINE", "LWPOLYLINE", "POLYLINE", "ARC", "CIRCLE", "ELLIPSE", "SPLINE", "HATCH"}


def size_of(points):
    lo = [min(v[i] for v in points) for i in range(3)]
    hi = [max(v[i] for v in points) for i in range(3)]
    return max(max(h - l for h, l in zip(hi, lo)), 1e-300)


def xyz(v):
    return [v.x, v.y, v.z]


def pieces(entity):
    """(exact points, flattening) of one entity; polylines through their LINE and ARC
    pieces."""
    kind = entity.dxftype()
    if kind == "LINE":
        pts = [entity.dxf.start, entity.dxf.end]
        return pts, pts
    if kind in ("LWPOLYLINE", "POLYLINE"):
        on, poly = [], []
        for piece in entity.virtual_entities():
            a, b = pieces(piece)
            on += a
            poly += b
        return on, poly
    if kind in ("ARC", "CIRCLE"):
        if kind == "ARC":
            on = list(entity.vertices(entity.angles(33)))
        else:
            on = list(entity.vertices([i * 360.0 / 32 for i in range(33)]))
    elif kind == "ELLIPSE":
        on = list(entity.vertices(entity.params(33)))
    elif kind == "SPLINE":
        on = list(entity.construction_tool().approximate(32))
    else:
        return [], []
    d = 1e-4 * size_of(on)
    return on, list(entity.flattening(d))


def hatch_pieces(hatch):
    """Exact points of a HATCH's boundary paths (edges by ezdxf's construction tools, in
    the OCS at the hatch's elevation), and the same at 400 parameters per curved piece."""
    from ezdxf.entities.boundary_paths import (
        ArcEdge, EllipseEdge, LineEdge, PolylinePath, SplineEdge)
    from ezdxf.math import (BSpline, ConstructionArc, ConstructionEllipse, Vec3,
                            bulge_to_arc)
    ocs = hatch.ocs()
    z = hatch.dxf.elevation.z
    on, poly = [], []

    def wcs(points):
        return [ocs.to_wcs(Vec3(p.x, p.y, z)) for p in points]

    def arc(center, radius, a, b, n):
        return list(ConstructionArc(center, radius, a, b).vertices(
            [a + (((b - a) % 360.0) or 360.0) * i / (n - 1) for i in range(n)]))

    for path in hatch.paths:
        if isinstance(path, PolylinePath):
            v = path.vertices
            for i in range(len(v)):
                p, q = v[i], v[(i + 1) % len(v)]
                if p[2] == 0:
                    pts = [Vec3(p[0], p[1]), Vec3(q[0], q[1])]
                    on += wcs(pts)
                    poly += wcs(pts)
                else:
                    c, a, b, r = bulge_to_arc((p[0], p[1]), (q[0], q[1]), p[2])
                    a, b = math.degrees(a), math.degrees(b)
                    on += wcs(arc(c, r, a, b, 33))
                    poly += wcs(arc(c, r, a, b, 400))
            continue
        for e in path.edges:
            if isinstance(e, LineEdge):
                pts = [Vec3(e.start), Vec3(e.end)]
                on += wcs(pts)
                poly += wcs(pts)
            elif isinstance(e, ArcEdge):
                on += wcs(arc(e.center, e.radius, e.start_angle, e.end_angle, 33))
                poly += wcs(arc(e.center, e.radius, e.start_angle, e.end_angle, 400))
            elif isinstance(e, EllipseEdge):
                el = ConstructionEllipse(center=Vec3(e.center), major_axis=Vec3(e.major_axis),
                                         ratio=e.ratio,
                                         start_param=math.radians(e.start_angle),
                                         end_param=math.radians(e.end_angle))
                on += wcs(el.vertices(el.params(33)))
                poly += wcs(el.vertices(el.params(400)))
            elif isinstance(e, SplineEdge):
                s = BSpline(e.control_points, order=e.degree + 1, knots=e.knot_values,
                            weights=e.weights or None)
                on += wcs(s.approximate(32))
                poly += wcs(s.approximate(400))
    return on, poly


def curves(entities, out, depth=0):
    for e in entities:
        kind = e.dxftype()
        if kind == "INSERT":
            if depth < 64:
                try:
                    # A MINSERT array: one INSERT per copy.
                    for copy in e.multi_insert():
                        curves(copy.virtual_entities(), out, depth + 1)
                except Exception as err:  # an unknown block, a singular transform
                    out.append({"type": "INSERT", "error": str(err)})
            continue
        if kind not in CURVES:
            continue
        if kind == "POLYLINE" and (e.is_poly_face_mesh or e.is_polygon_mesh):
            continue
        try:
            on, poly = hatch_pieces(e) if kind == "HATCH" else pieces(e)
            out.append({"type": kind, "on": [xyz(v) for v in on], "poly": [xyz(v) for v in poly]})
        except Exception as err:
            out.append({"type": kind, "error": str(err)})


def main():
    args = sys.argv[1:]
    audit = bool(args) and args[0] == "--audit"
    for name in args[1:] if audit else args:
        try:
            line = {"file": name}
            if audit:
                doc = ezdxf.readfile(name)
                auditor = doc.audit()
                line["audit"] = {
                    "errors": [f"{e.code}: {e.message}" for e in auditor.errors],
                    "fixes": [f"{e.code}: {e.message}" for e in auditor.fixes],
                }
            else:
                try:
                    doc = ezdxf.readfile(name)
                except ezdxf.DXFStructureError:
                    doc, _ = recover.readfile(name)
            out = []
            curves(doc.modelspace(), out)
            line["curves"] = out
            print(json.dumps(line))
        except Exception as err:
            print(json.dumps({"file": name, "error": f"{type(err).__name__}: {err}"}))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
