"""ezdxf as an independent DXF reader for batten's tests (tests/dxf.rs).

For each DXF file named on the command line, prints one JSON line:
  {"file": ..., "curves": [{"type": "LINE", "on": [[x, y, z], ...], "poly": [...]}, ...]}
or {"file": ..., "error": "..."} when ezdxf cannot read it.

The curves are the model space's curve entities in file order (LINE, LWPOLYLINE, POLYLINE
that is not a mesh, ARC, CIRCLE, ELLIPSE, SPLINE with control points), INSERTs exploded
into their blocks' entities recursively (ezdxf's virtual_entities, which apply the block
transform). "on" holds points exactly on the curve (ends, and 33 parameters of each arc,
ellipse and spline, from ezdxf's construction tools); "poly" is ezdxf's flattening of the
curve within 1e-4 of the curve's own size, for the check in the other direction.
Usage: python3 tools/dxf_oracle.py FILE...
"""

import json
import sys

import ezdxf
from ezdxf import path as ezpath
from ezdxf import recover

CURVES = {"LINE", "LWPOLYLINE", "POLYLINE", "ARC", "CIRCLE", "ELLIPSE", "SPLINE"}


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
        if kind == "SPLINE" and e.dxf.n_control_points == 0 and not e.control_points:
            continue
        try:
            on, poly = pieces(e)
            out.append({"type": kind, "on": [xyz(v) for v in on], "poly": [xyz(v) for v in poly]})
        except Exception as err:
            out.append({"type": kind, "error": str(err)})


def main():
    for name in sys.argv[1:]:
        try:
            try:
                doc = ezdxf.readfile(name)
            except ezdxf.DXFStructureError:
                doc, _ = recover.readfile(name)
            out = []
            curves(doc.modelspace(), out)
            print(json.dumps({"file": name, "curves": out}))
        except Exception as err:
            print(json.dumps({"file": name, "error": f"{type(err).__name__}: {err}"}))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
