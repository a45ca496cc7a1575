"""A part of your own for the contact engine: one class with a support function.

``RoundedEllipsoid`` is the Minkowski sum of an ellipsoid (semi-axes ``axes``, m) and a
sphere of radius ``rho`` (m): every point of the ellipsoid's surface pushed out by rho
along its normal, a smooth convex body with a flatter top than a plain ellipsoid of the
same size.  Its support function is the sum of the two:

    p(n) = -A^2 n / sqrt(n . A^2 n) - rho n,      D = dp/dn = -A^2/s + m m^T / s^3 - rho I

(``A^2 = diag(axes^2)``, ``m = A^2 n``, ``s = sqrt(n . m)``): that is all the engine needs
for plane contacts (``multifric.contact.ConvexPart``).  Give the body's mass and inertia
to ``CompositeBody`` (a Minkowski sum's inertia has no short closed form; here that of
the uniform ellipsoid of semi-axes ``axes + rho``, an approximation).

The run: the part released tilted on a rough floor rocks and rolls; the script prints
the run's cost and books, then checks the part against the engine's own ellipsoid
(``rho = 0``) and sphere (equal axes) on the same start.

Run:  python examples/custom_part.py [--rrd FILE]
"""
import argparse
import sys

import numpy as np

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, ConvexPart, Coulomb, EllipsoidPart
from multifric.contact import SpherePart


class RoundedEllipsoid(ConvexPart):
    """An ellipsoid of semi-axes ``axes`` (m) swollen by ``rho`` (m): plane contacts only."""

    def __init__(self, axes, rho, **kw):
        self.axes = np.asarray(axes, float)
        self.rho = float(rho)
        self.extent = float(self.axes.max() + self.rho)     # m, for views and drawing
        super().__init__(**kw)

    def support_local(self, n):
        A2 = self.axes ** 2
        m = A2 * n
        s = float(np.sqrt(n @ m))
        p = -m / s - self.rho * n
        D = -np.diag(A2) / s + np.outer(m, m) / s ** 3 - self.rho * np.eye(3)
        return p, D


def uniform_inertia(axes, mass):
    a, b, c = axes
    return mass / 5.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


def scene(part, mass=0.5, inertia_axes=None, tilt_deg=25.0, mu=0.6):
    """``part`` on the floor (normal n1, gravity -g n1), tilted about n3, spinning slowly."""
    sc = ContactScene(g=9.81, name=f"custom-part-{part.name}")
    sc.add_plane("floor")
    body = CompositeBody([part], mass=mass, inertia=uniform_inertia(inertia_axes, mass),
                         name="egg")
    th = np.radians(tilt_deg)
    C = np.array([[np.cos(th), -np.sin(th), 0.0], [np.sin(th), np.cos(th), 0.0],
                  [0.0, 0.0, 1.0]])
    sc.add(body, orientation=C, resting_on="floor", omega=(2.0, 0.0, 0.0), law=Coulomb(mu))
    return sc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rrd", help="write a recording of the run")
    a = ap.parse_args(argv)
    axes, rho = np.array([0.06, 0.04, 0.03]), 0.01
    part = RoundedEllipsoid(axes, rho, name="rounded")
    sc = scene(part, inertia_axes=axes + rho)
    res = mf.contact.simulate(sc, 2.0, record=a.rrd)
    print(res.report().splitlines()[0])
    print(f"  cost: nfev {res.nfev:,}, steps {res.steps:,}, events {res.n_events}, "
          f"wall {res.wall_s:.3f} s")
    print(f"  books: E + E_diss drift {res.energy_drift:.1e} (relative), "
          f"E_diss {res.E_diss[-1]:.4g} J, kinds {sorted({e.kind for e in res.events})}")
    # the same interface reproduces the built-in parts: the ellipsoid (the same formula
    # in the engine's own branch: bit for bit) and the sphere (the engine's closed-form
    # contact point c - r n, an independent path)
    for label, mine, ref, ax in (
            ("rho = 0 vs EllipsoidPart", RoundedEllipsoid(axes, 0.0, name="e"),
             EllipsoidPart(axes, name="e"), axes),
            ("equal axes vs SpherePart", RoundedEllipsoid([0.03] * 3, 0.02, name="s"),
             SpherePart(0.05, name="s"), np.full(3, 0.05))):
        r1 = mf.contact.simulate(scene(mine, inertia_axes=ax), 1.0)
        r2 = mf.contact.simulate(scene(ref, inertia_axes=ax), 1.0)
        d = float(np.max(np.abs(r1.y[-1] - r2.y[-1])))
        print(f"  {label}: final states differ by {d:.1e} (nfev {r1.nfev:,} / {r2.nfev:,})")
    if a.rrd:
        print(f"wrote {a.rrd}")
    return 0 if res.status == "completed" else 1


if __name__ == "__main__":
    sys.exit(main())
