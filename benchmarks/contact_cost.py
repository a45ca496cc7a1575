"""Seconds per right-hand side of the general contact engine (issue 9).

Run:  python benchmarks/contact_cost.py [--quick]

(1) against the number of independent spheres rolling on one plane (1, 10,
100): each body is its own island, so the cost should grow linearly;
(2) against the number of feet of one composite (a stool on 1-8 spherical
feet, all closed and sticking on an incline; 4+ feet are redundant).
Each point: the mode is set by the engine's own mode search at t = 0, then
``_Model.rhs`` is called repeatedly from Python; median of 5 repeats.
The numbers are Python/numpy (no numba yet): compare them as ratios.
"""

import math
import statistics
import sys
import time

import numpy as np

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.engine import _event_at, _Model
from multifric.contact.result import ContactResult
from multifric.contact.system import Tolerances


def _ready(sc):
    m = _Model(sc, Tolerances())
    y = sc.initial_state()
    res = ContactResult(sc)
    for b in range(sc.nb):
        y = _event_at(m, None, b, y, 0.0, res, cause=None, initial=True)
    return m, y


def per_rhs(sc, calls):
    m, y = _ready(sc)
    m.rhs(0.0, y)
    ts = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(calls):
            m.rhs(0.0, y)
        ts.append((time.perf_counter() - t0) / calls)
    return statistics.median(ts)


def spheres(n):
    sc = ContactScene(name=f"{n} spheres")
    sc.add_plane("ground")
    for i in range(n):
        b = CompositeBody([SpherePart(0.1, name="ball")], mass=1.0, inertia=(4e-3,) * 3,
                          name=f"s{i}")
        w = 3.0 + 0.01 * i
        sc.add(b, position=(0.1, 0.0, 0.5 * i), velocity=(0.0, 0.0, 0.1 * w),
               omega=(w, 0.0, 0.0), law=Coulomb(0.5, 0.4))    # rolling along n3
    return sc


def main(quick=False):
    calls = 20 if quick else 200
    print("cost per RHS vs number of independent spheres (each rolling, one sticking contact)")
    base = None
    rows = []
    for n in (1, 10, 100):
        t = per_rhs(spheres(n), max(2, calls // n))
        base = base or t
        rows.append((n, t))
        print(f"  {n:>4} spheres: {t * 1e3:8.3f} ms per RHS   {t / n * 1e6:8.1f} us per sphere"
              f"   ratio to 1 sphere x n: {t / (base * n):.2f}")
    print("cost per RHS vs number of feet of one stool (all sticking, alpha = 10 deg)")
    for nf in range(1, 9):
        sc = mf.contact.scenes.build("stool", nfeet=nf, alpha=10.0)
        t = per_rhs(sc, calls)
        print(f"  {nf} feet: {t * 1e6:8.1f} us per RHS")
    return rows


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
