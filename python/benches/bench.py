"""Benchmarks of the Python bindings beside the same jobs in scipy and geomdl
(`python python/benches/bench.py`; `bash benches/report.sh` runs it with BATTEN_PY set and
puts its lines in BENCHMARKS.md). Each figure is the best of several wall-time runs, and
the B-spline evaluation's median too, on one machine, in one run of this script."""

import time

import numpy as np
import scipy.interpolate as si

import batten


def timings(f, runs):
    out = []
    for _ in range(runs):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return out


def best(f, runs=5):
    return min(timings(f, runs))


def median(f, runs=15):
    """The median, the statistic criterion reports for the Rust rows."""
    return float(np.median(timings(f, runs)))


def clamped_uniform_knots(n, degree):
    # As BSpline::clamped_uniform: the ends repeated degree + 1 times, unit spans between.
    inner = np.arange(1.0, n - degree)
    return np.concatenate([np.zeros(degree + 1), inner, np.full(degree + 1, float(n - degree))])


def main():
    rng = np.random.default_rng(1)
    n, degree, m = 100_000, 3, 1_000_000
    ctrl = np.stack([np.arange(n) + rng.uniform(size=n), rng.uniform(size=n) * 10.0], axis=1)
    knots = clamped_uniform_knots(n, degree)
    lo, hi = knots[degree], knots[n]
    u = lo + (hi - lo) * np.arange(m) / m
    ours = best(lambda: batten.bspline_eval(degree, knots, ctrl, u), runs=15)
    mid = median(lambda: batten.bspline_eval(degree, knots, ctrl, u))
    print(f"bspline eval 1e6 parameters, cubic, 1e5 control points: batten {ours * 1e3:.1f} ms"
          f" (best of 15), median {mid * 1e3:.1f} ms")
    spl = si.BSpline(knots, ctrl, degree)
    sc = best(lambda: spl(u))
    print(f"  scipy BSpline: {sc * 1e3:.1f} ms ({sc / ours:.2f}x batten)")
    w = 0.5 + rng.uniform(size=n)
    ours_w = best(lambda: batten.bspline_eval(degree, knots, ctrl, u, weights=w))
    print(f"  batten NURBS: {ours_w * 1e3:.1f} ms")
    try:
        from geomdl import BSpline as GB

        crv = GB.Curve()
        crv.degree = degree
        crv.ctrlpts = ctrl.tolist()
        crv.knotvector = (knots / knots[-1]).tolist()
        k = 1_000
        uu = (u[:: m // k] / knots[-1]).tolist()
        g = best(lambda: crv.evaluate_list(uu), runs=1)
        print(f"  geomdl evaluate_list of {k} parameters: {g * 1e3:.1f} ms, {g / k * 1e9:.0f} ns each;"
              f" at that rate 1e6 take {g / k * m:.1f} s ({g / k * m / ours:.0f}x batten)")
        # geomdl's time grows with the control points; a small curve too, to be fair to it.
        small = ctrl[:100]
        ks = clamped_uniform_knots(100, degree)
        crv.ctrlpts = small.tolist()
        crv.knotvector = (ks / ks[-1]).tolist()
        us = ks[degree] + (ks[100] - ks[degree]) * np.arange(m) / m
        ours_s = best(lambda: batten.bspline_eval(degree, ks, small, us), runs=15)
        k = 10_000
        g = best(lambda: crv.evaluate_list((us[:: m // k] / ks[-1]).tolist()), runs=3)
        print(f"  100 control points: batten {ours_s * 1e3:.1f} ms for 1e6; geomdl {g / k * 1e6:.2f} us each,"
              f" 1e6 at that rate {g / k * m:.1f} s ({g / k * m / ours_s:.0f}x batten)")
    except ImportError:
        print("  geomdl not installed")
    wave = noisy_wave(1_000_000)
    f = best(lambda: batten.fit(wave, 0.5), runs=5)
    segs = batten.fit(wave, 0.5)[0]
    print(f"fit 1e6 points (the noisy wave of benches/fit.rs, tolerance 0.5): batten {f * 1e3:.0f} ms,"
          f" {len(segs)} segments")


def noisy_wave(n):
    """The points of benches/fit.rs's noisy_wave, bit for bit (its xorshift noise)."""
    mask = (1 << 64) - 1
    s = 0x1234567
    noise = np.empty(2 * n)
    for i in range(2 * n):
        s ^= (s << 13) & mask
        s ^= s >> 7
        s ^= (s << 17) & mask
        noise[i] = (s >> 11) / float(1 << 53) * 0.2 - 0.1
    t = np.arange(n) / (n - 1)
    y = 100.0 * np.sin(t * 2 * np.pi * 3.0) + 30.0 * np.cos(t * 2 * np.pi * 7.0)
    return np.stack([t * 1000.0 + noise[0::2], y + noise[1::2]], axis=1)

if __name__ == "__main__":
    main()
