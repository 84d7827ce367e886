"""The Python bindings against independent oracles (scipy) and against the Rust API (the
`batten inspect --json` report of the same files)."""

import json
import os
import pathlib
import re
import subprocess
import warnings

import numpy as np
import pytest
import scipy.interpolate as si

import batten

ROOT = pathlib.Path(__file__).resolve().parents[2]
FORMATS = ROOT / "formats"
RNG = np.random.default_rng(20261216)


def test_readme_python_example_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "the README has a Python example"
    monkeypatch.chdir(ROOT)
    for code in blocks:
        code = code.replace("out.dxf", str(tmp_path / "out.dxf")).replace("out.obj", str(tmp_path / "out.obj"))
        exec(compile(code, "README.md", "exec"), {})


def bezier_at(seg, t):
    """scipy's Bernstein polynomial of one cubic Bezier segment (4, d) at t."""
    return si.BPoly(seg[:, None, :], [0.0, 1.0])(t)


@pytest.mark.parametrize("d", [2, 3])
def test_basis_conversion_agrees_with_scipy(d):
    t = np.linspace(0.0, 1.0, 17)
    segs = RNG.uniform(-10, 10, size=(50, 4, d))
    # Hermite (p0, t0, t1, p1 in the lecture's order p1, t1, t2, p2) to Bezier.
    bez = batten.convert_basis(segs, "hermite", "bezier")
    for g, b in zip(segs, bez):
        h = si.CubicHermiteSpline([0.0, 1.0], np.stack([g[0], g[3]]), np.stack([g[1], g[2]]))
        assert np.max(np.abs(bezier_at(b, t) - h(t))) < 1e-12
    # Catmull-Rom: the segment from c1 to c2 with tangents (c2 - c0) / 2, (c3 - c1) / 2.
    bez = batten.convert_basis(segs, "catmull_rom", "bezier")
    for g, b in zip(segs, bez):
        h = si.CubicHermiteSpline([0.0, 1.0], np.stack([g[1], g[2]]), np.stack([(g[2] - g[0]) / 2, (g[3] - g[1]) / 2]))
        assert np.max(np.abs(bezier_at(b, t) - h(t))) < 1e-12
    # Cardinal with tension s: tangents s (c2 - c0).
    bez = batten.convert_basis(segs, "cardinal", "bezier", tension=0.3)
    for g, b in zip(segs, bez):
        h = si.CubicHermiteSpline([0.0, 1.0], np.stack([g[1], g[2]]), np.stack([0.3 * (g[2] - g[0]), 0.3 * (g[3] - g[1])]))
        assert np.max(np.abs(bezier_at(b, t) - h(t))) < 1e-12
    # Uniform cubic B-spline: the span [3, 4] of scipy's BSpline on knots 0..7.
    bez = batten.convert_basis(segs, "bspline", "bezier")
    for g, b in zip(segs, bez):
        s = si.BSpline(np.arange(8.0), g, 3)
        assert np.max(np.abs(bezier_at(b, t) - s(3.0 + t))) < 1e-12
    # Monomial (t^3, t^2, t, 1) to Bezier.
    bez = batten.convert_basis(segs, "monomial", "bezier")
    for g, b in zip(segs, bez):
        mono = np.stack([np.polyval(g[:, k], t) for k in range(d)], axis=1)
        assert np.max(np.abs(bezier_at(b, t) - mono)) < 1e-11
    # And back: Bezier to each basis and back is the identity.
    for name in batten.BASES:
        there = batten.convert_basis(segs, "bezier", name)
        back = batten.convert_basis(there, name, "bezier")
        assert np.max(np.abs(back - segs)) < 1e-11, name


@pytest.mark.parametrize("d", [2, 3])
def test_bspline_evaluation_agrees_with_scipy(d):
    for degree in (1, 2, 3, 5):
        n = degree + 1 + 7
        inner = np.sort(RNG.uniform(0, 10, size=n - degree - 1))
        knots = np.concatenate([np.zeros(degree + 1), inner, np.full(degree + 1, 10.0)])
        ctrl = RNG.uniform(-5, 5, size=(n, d))
        u = np.linspace(0.0, 10.0, 1001)
        ours = batten.bspline_eval(degree, knots, ctrl, u)
        ref = si.BSpline(knots, ctrl, degree)(u)
        assert np.max(np.abs(ours - ref)) < 1e-12, degree
        # NURBS: scipy on the homogeneous points, projected.
        w = RNG.uniform(0.5, 2.0, size=n)
        ours = batten.bspline_eval(degree, knots, ctrl, u, weights=w)
        h = si.BSpline(knots, np.hstack([ctrl * w[:, None], w[:, None]]), degree)(u)
        assert np.max(np.abs(ours - h[:, :d] / h[:, d:])) < 1e-12, degree
        # Knot insertion keeps the curve; the Bezier pieces are its spans.
        k2, c2, w2 = batten.bspline_insert_knot(degree, knots, ctrl, 4.321, 1, weights=w)
        again = batten.bspline_eval(degree, k2, c2, u, weights=w2)
        assert np.max(np.abs(again - ours)) < 1e-11
        pieces = batten.bspline_to_bezier(degree, knots, ctrl)
        assert len(pieces) == len(np.unique(knots)) - 1


def test_bezier_kernels():
    ctrl = RNG.uniform(-1, 1, size=(6, 3))
    t = np.linspace(0, 1, 11)
    p = batten.bezier_eval(ctrl, t)
    assert np.max(np.abs(p - si.BPoly(ctrl[:, None, :], [0.0, 1.0])(t))) < 1e-13
    left, right = batten.bezier_subdivide(ctrl, 0.25)
    assert np.max(np.abs(batten.bezier_eval(left, t) - batten.bezier_eval(ctrl, 0.25 * t))) < 1e-13
    assert np.array_equal(left[-1], right[0])
    up = batten.bezier_elevate(ctrl, 9)
    assert up.shape == (10, 3)
    assert np.max(np.abs(batten.bezier_eval(up, t) - p)) < 1e-13
    poly = batten.flatten(ctrl[:4], 1e-3)
    assert np.array_equal(poly[0], ctrl[0]) and np.array_equal(poly[-1], ctrl[3])


def test_splines_through_points():
    pts = np.array([[0, 0], [1, 2], [3, 3], [5, 1], [7, 0.5]], dtype=float)
    for alpha in (0.0, 0.5, 1.0):
        segs = batten.catmull_rom(pts, alpha=alpha)
        assert segs.shape == (4, 4, 2)
        assert np.array_equal(segs[:, 0], pts[:-1]) and np.array_equal(segs[:, 3], pts[1:])
    nat = batten.natural_spline(pts, alpha=0.0)
    # Natural, uniform knots: C2 at the joints, against scipy's natural cubic spline.
    ref = si.CubicSpline(np.arange(5.0), pts, bc_type="natural")
    t = np.linspace(0, 1, 9)
    for i, s in enumerate(nat):
        assert np.max(np.abs(bezier_at(s, t) - ref(i + t))) < 1e-12


def test_fit_and_simplify():
    x = np.linspace(0, 100, 5000)
    pts = np.stack([x, 10 * np.sin(x / 10) + RNG.uniform(-0.1, 0.1, size=x.size)], axis=1)
    segs, corners, err = batten.fit(pts, 0.25)
    assert segs.ndim == 3 and segs.shape[1:] == (4, 2)
    assert err <= 0.25 and len(segs) < 30 and corners == []
    # Every point near the curve (dense samples of the pieces).
    t = np.linspace(0, 1, 400)
    curve = np.concatenate([bezier_at(s, t) for s in segs])
    from scipy.spatial import cKDTree

    assert np.max(cKDTree(curve).query(pts)[0]) < 0.25 + 0.02
    kept = batten.simplify(pts, 0.5)
    assert 2 <= len(kept) < len(pts)


def test_noise_measures_the_generated_noise_and_sets_the_fit_tolerance():
    # A circle of radius 10, 2000 points, Gaussian noise of sigma 0.01 in each coordinate.
    rng = np.random.default_rng(7)
    a = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    sigma = 0.01
    pts = np.stack([10 * np.cos(a), 10 * np.sin(a)], axis=1) + rng.normal(0, sigma, (a.size, 2))
    s, largest = batten.noise(pts, closed=True)
    assert abs(s / sigma - 1) < 0.15, s
    assert largest == pytest.approx(s * np.sqrt(2 * np.log(a.size)))
    assert batten.noise(pts[:4]) is None
    # With the noise factor the tolerance is twice the largest noise: a tolerance of 0 is
    # raised, and every point lies within it (dense samples of the pieces, scipy's tree).
    segs, corners, err = batten.fit(pts, 0.0, closed=True, noise_factor=2.0)
    assert corners == [] and len(segs) <= 5, (len(segs), corners)
    t = np.linspace(0, 1, 2000)
    curve = np.concatenate([bezier_at(q, t) for q in segs])
    from scipy.spatial import cKDTree

    assert np.max(cKDTree(curve).query(pts)[0]) <= 2 * largest * 1.001
    assert err <= 2 * largest * (1 + 1e-9)
    with pytest.raises(batten.BattenError):
        batten.fit(pts, 0.0, noise_factor=-1.0)


def inspect_report(path):
    exe = ROOT / "target" / "debug" / "batten"
    if not exe.exists():
        pytest.skip("target/debug/batten not built (cargo build)") if not os.environ.get("CI") else pytest.fail("CI: target/debug/batten missing")
    out = subprocess.run([str(exe), "inspect", "--json", str(path)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


SAMPLES = sorted(p for p in FORMATS.glob("*/*") if p.suffix in (".svg", ".obj", ".gltf", ".glb", ".dxf"))


def end_point(seg):
    if seg["kind"] == "arc":
        return seg["rational_pieces"][-1][0][-1]
    return seg["control_points"][-1]


@pytest.mark.parametrize("path", SAMPLES, ids=lambda p: p.name)
def test_every_sample_reads_as_the_rust_api_reads_it(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        doc = batten.read(path)
    doc.to_model()  # inspect reports in the model frame (y up)
    report = inspect_report(path)
    subs = [(i, j, s) for i, p in enumerate(doc.paths) for j, s in enumerate(p["subpaths"])]
    assert len(subs) == len(report["paths"])
    assert doc.unit == report["unit"]
    for (i, j, s), r in zip(subs, report["paths"]):
        assert (i, j) == (r["path"], r["subpath"])
        assert len(s["segments"]) == r["segments"]
        assert s["closed"] == r["closed"]
        for joint in r["joints"]:
            end = end_point(s["segments"][joint["index"]])
            assert np.max(np.abs(end - np.array(joint["position"]))) < 1e-9


def test_errors_carry_their_line_and_warnings_go_through_warnings():
    bad = b"v 0 0 0\nv 1 0 0\nl 1 nonsense\nl 1 2\n"
    with pytest.raises(batten.BattenError) as e:
        batten.read(bad, format="obj", strict=True)
    assert e.value.line == 3 and e.value.column is not None
    with pytest.warns(UserWarning, match=r"<bytes>:3: "):
        doc = batten.read(bad, format="obj")
    assert doc.segment_count() == 1
    with pytest.raises(batten.BattenError) as e:
        batten.read(FORMATS / "nothing-here.svg")
    assert e.value.file.endswith("nothing-here.svg")


def test_convert_and_analyze(tmp_path):
    out = tmp_path / "noisy.dxf"
    report = batten.convert(FORMATS / "obj" / "noisy.obj", out, fit=0.05, enforce="g1")
    assert report["fit"][0] >= 1 and report["segments"] >= 1
    back = batten.read(out)
    joints = back.analyze(0, 0)
    order = ["None", "C0", "G1", "C1", "G2", "C2"]
    assert all(order.index(j["continuity"]) >= order.index("G1") for j in joints)


def test_units_and_write_options(tmp_path):
    # A drawing in mm, converted to inches: the coordinates scale by exactly 1 / 25.4.
    doc = batten.read(FORMATS / "svg" / "drawing-mm.svg")
    doc.to_model()
    assert doc.unit == "mm"
    mm = doc.paths[0]["subpaths"][0]["segments"][0]
    doc.to_unit("in")
    assert doc.unit == "in"
    inch = doc.paths[0]["subpaths"][0]["segments"][0]
    key = "control_points" if "control_points" in mm else "center"
    assert np.max(np.abs(inch[key] * 25.4 - mm[key])) < 1e-12
    with pytest.raises(ValueError):
        doc.to_unit("furlong")
    # The OBJ basis and the DXF version reach the writers.
    src = FORMATS / "obj" / "bspline.obj"
    batten.convert(src, tmp_path / "b.obj", basis="bezier")
    assert "cstype bezier" in (tmp_path / "b.obj").read_text()
    batten.convert(src, tmp_path / "s.obj")
    assert "cstype bspline" in (tmp_path / "s.obj").read_text()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        batten.convert(src, tmp_path / "r12.dxf", dxf_version="r12", tolerance=1e-4)
    assert "AC1009" in (tmp_path / "r12.dxf").read_text()
    with pytest.raises(ValueError):
        batten.write(batten.read(src), tmp_path / "x.dxf", dxf_version="r14")
