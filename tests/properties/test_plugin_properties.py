"""Properties of plugged-in contact formulas: random superellipsoids (exponents 2-8) and tori.

The contact point of the compiled formula lies on the surface, its outward
normal is opposite the plane normal n, and its rate matches a finite
difference of s along n(t).  Rolling conserves energy.  Small example budgets.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import multifric as mf

_EX = Path(__file__).resolve().parents[2] / "examples" / "custom_body.py"
_spec = importlib.util.spec_from_file_location("custom_body", _EX)
cb = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cb)

fl = st.floats
unit3 = st.tuples(fl(-1, 1), fl(-1, 1), fl(-1, 1)).map(np.array).filter(
    lambda v: np.linalg.norm(v) > 0.1).map(lambda v: v / np.linalg.norm(v))
vec3 = st.tuples(fl(-5, 5), fl(-5, 5), fl(-5, 5)).map(np.array)


def _fd_rate(body, n, nd, h=1e-6):
    """Central difference of s along n(t) = (n + t nd)/|n + t nd| (|n|' = 0 at t = 0)."""
    def s(t):
        m = n + t * nd
        return body.contact_point(m / np.linalg.norm(m), nd)[0]
    return (s(h) - s(-h)) / (2 * h)


@settings(max_examples=30)
@given(a=fl(0.01, 0.3), b=fl(0.01, 0.3), c=fl(0.01, 0.3), p=fl(2.0, 8.0), q=fl(2.0, 8.0),
       n=unit3, w=vec3)
def test_superellipsoid_contact_point(a, b, c, p, q, n, w):
    # away from the axis points, where exponents > 2 make the curvature 0 (sdot unbounded)
    assume(np.min(np.abs(n)) > 0.05)
    body = cb.Superellipsoid(a, b, c, p, q, mass=1.0, inertia=np.eye(3) * 1e-3)
    nd = np.cross(n, w)
    s, sd = body.contact_point(n, nd)
    rho = (abs(s[1] / b) ** p + abs(s[2] / c) ** p) ** (1 / p)
    assert abs(rho ** q + abs(s[0] / a) ** q - 1.0) < 1e-12          # on the surface
    # outward normal grad F / |grad F| = -n
    gF = np.array([q * abs(s[0] / a) ** (q - 1) * np.sign(s[0]) / a,
                   q * rho ** (q - p) * abs(s[1] / b) ** (p - 1) * np.sign(s[1]) / b,
                   q * rho ** (q - p) * abs(s[2] / c) ** (p - 1) * np.sign(s[2]) / c])
    np.testing.assert_allclose(gF / np.linalg.norm(gF), -n, rtol=0, atol=1e-10)
    # sdot: central difference, O(h^2) + round-off 1e-16 |s| / h ~ 1e-11 m/s
    fd = _fd_rate(body, n, nd)
    assert np.linalg.norm(sd - fd) <= 1e-5 * np.linalg.norm(sd) + 1e-8


@settings(max_examples=30)
@given(R=fl(0.01, 0.2), frac=fl(0.0, 0.9), n=unit3, w=vec3)
def test_torus_contact_point(R, frac, n, w):
    assume(math.hypot(n[1], n[2]) > 0.05)  # not lying flat (degenerate: a circle touches)
    rho = frac * R
    body = mf.bodies.Torus(R=R, rho=rho)
    nd = np.cross(n, w)
    s, sd = body.contact_point(n, nd)
    r = math.hypot(s[1], s[2])
    assert abs(math.hypot(r - R, s[0]) - rho) < 1e-12 * R               # on the surface
    # lowest point: -n.s is the support function R sigma + rho
    assert abs(-n @ s - (R * math.hypot(n[1], n[2]) + rho)) < 1e-12 * R
    if rho > 1e-3 * R:  # outward tube normal (s - centre-circle point)/rho = -n
        cc = np.array([0.0, R * s[1] / r, R * s[2] / r])
        np.testing.assert_allclose((s - cc) / rho, -n, rtol=0, atol=1e-9)
    fd = _fd_rate(body, n, nd)
    assert np.linalg.norm(sd - fd) <= 1e-5 * np.linalg.norm(sd) + 1e-8


@settings(max_examples=4)
@given(q=fl(2.0, 8.0), tilt=fl(15.0, 35.0), spin=fl(25.0, 40.0))
def test_superellipsoid_top_rolling_conserves_energy(q, tilt, spin):
    body = cb.top(p=2.0, q=q)
    sc = mf.Scene()
    sc.add(body, law=mf.laws.Rolling(), q123_deg=(0.0, tilt, 0.0), omega=(spin, 0.0, 1.0))
    res = mf.simulate(sc, t_end=0.3, rtol=1e-10, atol=1e-10)
    assert res.status == "completed"
    e = res.energy
    assert np.max(np.abs(e - e[0])) < 1e-8 * abs(e[0])  # rolling does no work (rtol 1e-10)


@settings(max_examples=4)
@given(alpha=fl(30.0, 85.0), Omega=fl(1.0, 5.0), frac=fl(0.0, 0.5))
def test_torus_rolling_conserves_energy(alpha, Omega, frac):
    sc = mf.scenes.build("rolling-disk", alpha=alpha, Omega=Omega, rho=frac * 0.05)
    res = mf.simulate(sc, t_end=1.0, rtol=1e-11, atol=1e-11)
    assert res.status == "completed"
    assert res.outputs["energy_max_rel_drift"] < 1e-9
