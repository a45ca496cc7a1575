"""Seconds per ``bb_kin`` call for each kind of body pair (the pair geometry of bodycontact.py).

Run:  python benchmarks/bodypair_geometry.py [--quick]

Two free bodies in random orientations (fixed seed, the same poses for every
pair kind); each pair kind is called once first (numba's compile or cache
load), then ``bb_kin`` over the poses; median of 5 repeats.  Also the support
searches per call and their Newton steps, and the point-ellipsoid root searches
per call (ellipsoid-capsule: one per segment point tried).  Timings are noisy on
a shared machine: compare the ratios printed in one run.
"""

import statistics
import sys
import time

import numpy as np

import multifric.contact.bodycontact as bc
import multifric.contact.closest as cl
from multifric.contact import CapsulePart, CompositeBody, ContactScene, EllipsoidPart, SpherePart


def _pair(pa, pb, xb):
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))
    sc.add(CompositeBody([pa], name="A"))
    sc.add(CompositeBody([pb], name="B"), position=xb)
    a, fa = bc._feature(sc, "A", None)
    b, fb = bc._feature(sc, "B", None)
    return sc, bc.BodyPair(0, a, b, fa, fb, 1.0, "A~B")


def main(quick=False):
    n = 50 if quick else 300
    rng = np.random.default_rng(4)
    kinds = {
        "sphere-capsule": (SpherePart(0.05, mass=1.0), CapsulePart((0, -.1, 0), (0, .1, 0), 0.03,
                                                                   mass=1.0)),
        "sphere-ellipsoid": (EllipsoidPart((0.08, 0.05, 0.15), mass=1.0),
                             SpherePart(0.05, mass=1.0)),
        "ellipsoid-ellipsoid": (EllipsoidPart((0.08, 0.05, 0.15), mass=1.0),
                                EllipsoidPart((0.04, 0.12, 0.07), mass=1.0)),
        "ellipsoid-capsule": (EllipsoidPart((0.08, 0.05, 0.15), mass=1.0),
                              CapsulePart((0, -.1, .02), (.03, .12, 0), 0.03, mass=1.0)),
    }
    quats = rng.normal(size=(n, 2, 4))
    orig, orig_root = cl._support_newton, cl.ellipsoid_closest
    steps, roots = [], []

    def counted(*a):
        r = orig(*a)
        steps.append(r[4])
        return r

    def counted_root(*a):
        roots.append(1)
        return orig_root(*a)
    rows = []
    for name, (pa, pb) in kinds.items():
        sc, p = _pair(pa, pb, (0.3, 0.05, -0.02))
        ys = []
        for q in quats:
            y = sc.initial_state().copy()
            y[3:7], y[16:20] = q[0] / np.linalg.norm(q[0]), q[1] / np.linalg.norm(q[1])
            ys.append(y)
        bc.bb_kin(sc, p, ys[0])
        ts = []
        for _ in range(5):
            t = time.perf_counter()
            for y in ys:
                bc.bb_kin(sc, p, y)
            ts.append((time.perf_counter() - t) / n)
        steps.clear()
        roots.clear()
        cl._support_newton, cl.ellipsoid_closest = counted, counted_root
        for y in ys:
            bc.bb_kin(sc, p, y)
        cl._support_newton, cl.ellipsoid_closest = orig, orig_root
        rows.append((name, statistics.median(ts), len(steps) / n,
                     float(np.mean(steps)) if steps else 0.0, len(roots) / n))
    base = rows[0][1]
    print("| pair | s / call | ratio to sphere-capsule | support searches / call | "
          "Newton steps / search | closest-point root searches / call |")
    print("|---|---|---|---|---|---|")
    for name, t, s, k, nr in rows:
        print(f"| {name} | {t:.3g} | {t / base:.2f} | {s:.2f} | {k:.2f} | {nr:.2f} |")
    return rows


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
