#!/usr/bin/env python3
"""Reference data for the path module (crates/pathdyn-core/src/path/).

Writes crates/pathdyn-core/tests/data/spline/cubic_spline.json (scipy's
CubicSpline with its default not-a-knot ends: values, first and second
derivatives at points inside, at the knots and outside) and
crates/pathdyn-core/tests/data/spline/arc_length.json (arc lengths of spirals
and of a spline through points by scipy.integrate.quad, and points r(s) found
by brentq on that arc length).

Run from the repository root:  python3 scripts/gen_spline_reference.py
The tests only read the JSON; they never need Python.
"""
import json
import os

import numpy as np
import scipy
from scipy.integrate import quad
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

OUT = os.path.join("crates", "pathdyn-core", "tests", "data", "spline")
rng = np.random.default_rng(20261212)
# Tight but attainable: quad warns of roundoff below about this.
QUAD = dict(epsabs=1e-14, epsrel=1e-13, limit=500)


def exact(values):
    """Floats as their shortest round-trip decimal strings: serde_json's default
    float parser may be off by an ulp, Rust's str::parse::<f64> is exact."""
    return [repr(float(v)) for v in np.ravel(values)]


def spline_case(name, x, y):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    cs = CubicSpline(x, y)  # bc_type='not-a-knot' is the default
    span = x[-1] - x[0]
    inside = np.sort(rng.uniform(x[0], x[-1], 25))
    mids = 0.5 * (x[:-1] + x[1:])
    outside = [x[0] - 0.2 * span, x[0] - 1e-3 * span, x[0] - 1e-9 * span,
               x[-1] + 1e-9 * span, x[-1] + 1e-3 * span, x[-1] + 0.2 * span]
    xe = np.concatenate([inside, x, mids, outside])
    return {
        "name": name,
        "x": exact(x),
        "y": exact(y),
        "xe": exact(xe),
        "value": exact(cs(xe)),
        "d1": exact(cs(xe, 1)),
        "d2": exact(cs(xe, 2)),
    }


def spline_cases():
    cases = []
    cases.append(spline_case("two points", [0.5, 2.0], [1.0, -3.0]))
    cases.append(spline_case("three points uneven", [0.0, 0.3, 1.7], [1.0, 2.5, -0.5]))
    cases.append(spline_case("four points", [-1.0, 0.0, 0.5, 2.0], [0.0, 1.0, -1.0, 3.0]))
    x = np.cumsum(rng.uniform(0.1, 1.0, 10))
    cases.append(spline_case("ten points uneven sine", x, np.sin(x)))
    x = np.cumsum(rng.uniform(0.01, 0.5, 50))
    cases.append(spline_case("fifty points random", x, rng.normal(size=50)))
    x = np.array([0.0, 1e-3, 0.5, 0.501, 3.0, 10.0, 10.2])
    cases.append(spline_case("very uneven spacing", x, np.cos(x) + 0.1 * x**2))
    x = 1000.0 + np.linspace(0.0, 2.0, 9) ** 1.5
    cases.append(spline_case("offset knots", x, np.exp(-(x - 1000.0))))
    x = np.linspace(0.0, 1.0, 6)
    cases.append(spline_case("cubic data is reproduced", x, 2 * x**3 - x**2 + 0.5 * x - 1))
    return cases


def arc_length(speed, a, b, pieces):
    edges = np.linspace(a, b, pieces + 1)
    return float(sum(quad(speed, lo, hi, **QUAD)[0]
                     for lo, hi in zip(edges[:-1], edges[1:])))


def spiral_case(start, end_x, radius, turns, z):
    phi_end = 2 * np.pi * turns
    k = (end_x - start[0]) / phi_end

    def speed(phi):
        return np.hypot(k - radius * np.sin(phi), radius * np.cos(phi))

    def point(phi):
        return [start[0] + k * phi + radius * np.cos(phi), start[1] + radius * np.sin(phi), z]

    pieces = int(np.ceil(8 * turns))
    length = arc_length(speed, 0.0, phi_end, pieces)
    samples = []
    for frac in [0.0, 0.1234, 0.37, 0.5, 0.81, 0.999, 1.0]:
        s = frac * length
        if frac == 0.0:
            phi = 0.0
        elif frac == 1.0:
            phi = phi_end
        else:
            # S(phi) by quad from 0; brentq to the bottom of f64.
            def g(phi):
                whole = int(phi // (phi_end / pieces))
                base = arc_length(speed, 0.0, whole * phi_end / pieces, whole) if whole > 0 else 0.0
                rest = quad(speed, whole * phi_end / pieces, phi, **QUAD)[0]
                return base + rest - s
            phi = brentq(g, 0.0, phi_end, xtol=1e-15, rtol=8.9e-16, maxiter=200)
        samples.append({"s": repr(float(s)), "r": exact(point(phi))})
    return {"start": exact(start), "end_x": repr(end_x), "radius": repr(radius), "turns": repr(turns),
            "z": repr(z), "length": repr(length), "samples": samples}


def points_case(points):
    p = np.asarray(points, dtype=float)
    t = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    cs = CubicSpline(t, p)  # not-a-knot, per coordinate

    def speed(x):
        return float(np.linalg.norm(cs(x, 1)))

    knot_s = [0.0]
    for lo, hi in zip(t[:-1], t[1:]):
        knot_s.append(knot_s[-1] + quad(speed, lo, hi, **QUAD)[0])
    length = knot_s[-1]
    samples = []
    for frac in [0.05, 0.3, 0.55, 0.9]:
        s = frac * length
        k = int(np.searchsorted(knot_s, s) - 1)

        def g(x):
            return knot_s[k] + quad(speed, t[k], x, **QUAD)[0] - s
        x = brentq(g, t[k], t[k + 1], xtol=1e-15, rtol=8.9e-16, maxiter=200)
        samples.append({"s": repr(float(s)), "r": exact(cs(x))})
    return {"points": [exact(row) for row in p], "length": repr(float(length)), "knot_s": exact(knot_s),
            "samples": samples}


def main():
    os.makedirs(OUT, exist_ok=True)
    meta = {"generator": "scripts/gen_spline_reference.py", "scipy": scipy.__version__, "numpy": np.__version__}
    with open(os.path.join(OUT, "cubic_spline.json"), "w") as f:
        json.dump({"meta": meta, "cases": spline_cases()}, f, indent=1)
    spirals = [
        spiral_case([0.3, 0.0], 0.6, 0.1, 6.0, 0.2),   # the seed-like polishing spiral
        spiral_case([0.0, 0.1], 2.0, 0.1, 1.0, 0.0),   # centre faster than the circle (loop-free)
        spiral_case([0.5, -0.2], 0.2, 0.25, 2.5, 0.4),  # backwards, fractional turns
    ]
    pts = [
        points_case([[0.4, 0.0, 0.3], [0.5, 0.1, 0.32], [0.55, 0.25, 0.3], [0.5, 0.4, 0.25],
                     [0.35, 0.45, 0.3], [0.2, 0.35, 0.4]]),
        points_case([[0.0, 0.0, 0.0], [1.0, 0.5, 0.0], [2.0, 0.0, 0.3]]),
    ]
    with open(os.path.join(OUT, "arc_length.json"), "w") as f:
        json.dump({"meta": meta, "spirals": spirals, "points": pts}, f, indent=1)


if __name__ == "__main__":
    main()
