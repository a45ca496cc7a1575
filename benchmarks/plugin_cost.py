"""Seconds per right-hand side of bodies that plug in (multifric.plugin) vs the built-in ellipsoid.

Run:  python benchmarks/plugin_cost.py

The rattleback's state and inertia on the rolling law (sticking rows,
reduced formulation) with four surfaces: the built-in ``Ellipsoid``, the
``Superellipsoid`` of examples/custom_body.py (a body written outside the
package) with exponents 2, 2 (the same surface) and 4, 3, and the built-in
``Torus``; and the paper's sphere slipping under the built-in ``Continuous``
law and under the ``Stribeck`` law of examples/custom_law.py.  Each is timed
as ``_kernel.rhs`` in a compiled loop (no Python overhead): the minimum CPU
time (``time.process_time``, which machine load inflates less than wall time)
of 9 repeats of 100,000 calls, interleaved; the ratio to the built-in is the
number to read.
"""

import importlib.util
import sys
import time
from pathlib import Path

import numpy as np

import multifric as mf
from multifric.laws import Phase
from multifric.system import UnifiedSystem

# the same compiled RHS loop as benchmarks/rhs_cost.py (one copy)
sys.path.insert(0, str(Path(__file__).resolve().parent))
from rhs_cost import loop  # noqa: E402

_EX = Path(__file__).resolve().parents[1] / "examples"


def _example(name):
    spec = importlib.util.spec_from_file_location(name, _EX / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _args(body, q123=(0.0, 0.5, -0.5), omega=(5.0, 0.0, 0.0), law=None, velocity=None):
    sc = mf.Scene()
    sc.add(body, law=law or mf.laws.Rolling(), q123_deg=q123, omega=omega, velocity=velocity)
    sysm = UnifiedSystem(sc, formulation="reduced")
    y = sc.initial_state()
    lp, py = sysm.law_rows_array((Phase("stick" if law is None else "slip"),))
    assert not py and not sysm._py_bodies  # all compiled
    return (y, sysm._bp, lp, sysm._sp, sysm.g, sysm.beta, sysm.quat_gain, sysm.form,
            np.empty(sysm.ny), np.empty_like(sysm._kin), np.empty_like(sysm._x))


def main(n=100_000, reps=9):
    cb = _example("custom_body")
    cl = _example("custom_law")
    ball = mf.bodies.Sphere(radius=1.0, mass=1.0)
    slip = {"omega": (0.0, -7.0, 0.0), "velocity": (0.0, 5.0, 0.0), "q123": (0.0, 0.0, 0.0)}
    I = [[1.7e-3, 0, 0], [0, 2e-4, 2e-5], [0, 2e-5, 1.6e-3]]
    cases = {
        "Ellipsoid (built-in)": _args(mf.bodies.Ellipsoid(0.02, 0.2, 0.03, 0.01, 1.0, I)),
        "Superellipsoid p=q=2 (examples/)": _args(
            cb.Superellipsoid(0.02, 0.2, 0.03, 2.0, 2.0, 0.01, 1.0, I)),
        "Superellipsoid p=4, q=3 (examples/)": _args(
            cb.Superellipsoid(0.02, 0.2, 0.03, 4.0, 3.0, 0.01, 1.0, I)),
    }
    if hasattr(mf.bodies, "Torus"):
        cases["Torus (built-in)"] = _args(mf.bodies.Torus(R=0.05, rho=0.005, mass=0.1),
                                          q123=(0.0, 0.0, 70.0), omega=(0.0, 0.0, 0.0))
    cases["sphere slipping, Continuous (built-in)"] = _args(
        ball, law=mf.laws.Continuous(mu_k=0.3, eps_v=1e-3), **slip)
    cases["sphere slipping, Stribeck (examples/)"] = _args(
        ball, law=cl.Stribeck(mu_s=0.4, mu_k=0.3, v_s=0.5, eps_v=1e-3), **slip)
    ref = {k: "Ellipsoid (built-in)" for k in cases}
    for k in ("sphere slipping, Continuous (built-in)", "sphere slipping, Stribeck (examples/)"):
        ref[k] = "sphere slipping, Continuous (built-in)"
    for a in cases.values():
        loop(10, *a)
    ts = {k: [] for k in cases}
    for _ in range(reps):
        for k, a in cases.items():
            t0 = time.process_time()
            loop(n, *a)
            ts[k].append((time.process_time() - t0) / n)
    print("| case | compiled loop µs/RHS (min CPU) | / built-in |")
    print("|---|---:|---:|")
    for k in cases:
        m = min(ts[k])
        print(f"| {k} | {1e6 * m:.3f} | {m / min(ts[ref[k]]):.2f} |")


if __name__ == "__main__":
    main()
