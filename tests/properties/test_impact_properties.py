"""Hypothesis (issue 10): random impacts never gain energy, keep P_n >= 0 and P_t in the cone.

Random rigid bodies (mass, principal inertias obeying the triangle inequality,
orientation, contact offset) hit a plane with random approach velocities
and coefficients; the impulse of each law is applied to the body's
generalised speeds and the kinetic energy is recomputed from them (not from
the laws' own bookkeeping).
"""

import math

import numpy as np
from hypothesis import given, settings, strategies as st

from multifric.contact.impacts.core import garwin, poisson_simultaneous, stronge
from multifric.contact.system import jac

fl = st.floats


def _rot(a, b, c):
    ca, sa, cb, sb, cc, sc = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    Rz = np.array([[ca, -sa, 0], [sa, ca, 0], [0, 0, 1]])
    Ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    Rx = np.array([[1, 0, 0], [0, cc, -sc], [0, sc, cc]])
    return Rz @ Ry @ Rx


body = st.tuples(fl(0.05, 20.0),                                   # mass, kg
                 fl(0.05, 1.0), fl(0.05, 1.0), fl(0.0, 1.0),        # inertia shape
                 fl(-3.2, 3.2), fl(-1.5, 1.5), fl(-3.2, 3.2),       # orientation
                 st.tuples(fl(-0.3, -0.01), fl(-0.3, 0.3), fl(-0.3, 0.3)))  # lever to contact


def _body(b):
    m, a1, a2, s, r1, r2, r3, lever = b
    a3 = abs(a1 - a2) + s * (a1 + a2 - abs(a1 - a2))               # |a1-a2| <= a3 <= a1+a2
    a3 = max(a3, 1e-3)
    I = m * 0.01 * np.diag([a1, a2, a3])
    R = _rot(r1, r2, r3)
    Iw = R @ I @ R.T
    Wi = np.zeros((6, 6))
    Wi[:3, :3] = np.eye(3) / m
    Wi[3:, 3:] = np.linalg.inv(Iw)
    W = np.linalg.inv(Wi)
    G = jac(np.array(lever))                       # contact frame = world (n = n1)
    return W, Wi, G


def _T(W, u):
    return 0.5 * float(u @ W @ u)


speeds = st.tuples(fl(-5, 5), fl(-5, 5), fl(-5, 5), fl(-20, 20), fl(-20, 20), fl(-20, 20))


@settings(max_examples=150, deadline=None)
@given(body, speeds, fl(0.0, 1.0), fl(-1.0, 1.0), fl(0.0, 2.0), fl(0.0, 1.0))
def test_single_contact_laws_never_gain_energy(b, u, e_n, e_t, mu_s, kfrac):
    W, Wi, G = _body(b)
    u = np.array(u)
    v = G @ u
    if v[0] > -1e-3:                               # only approaching contacts impact
        u[0] += -1e-3 - v[0]
        v = G @ u
    K = G @ Wi @ G.T
    mu_k = kfrac * mu_s
    T0 = _T(W, u)
    for P, _ in (stronge(K, v, e_n, mu_s, mu_k), garwin(K, v, e_n, e_t, mu_s, mu_k)):
        up = u + Wi @ G.T @ P
        T1 = _T(W, up)
        # never gains energy: round-off of T (~1e-12 of T0) only
        assert T1 <= T0 * (1 + 1e-10) + 1e-14
        assert P[0] >= 0.0
        assert math.hypot(P[1], P[2]) <= mu_s * P[0] * (1 + 1e-9) + 1e-14 * abs(P[0])
        assert (G @ up)[0] >= -1e-9 * np.abs(v).max()   # leaves (or stays on) the plane


@settings(max_examples=100, deadline=None)
@given(st.lists(body, min_size=1, max_size=4), st.integers(1, 5), st.data())
def test_simultaneous_impacts_never_gain_energy(bodies, ncont, data):
    # one body with several frictionless contacts (random levers) hitting at once
    W, Wi, _ = _body(bodies[0])
    G = np.array([jac(np.array(bb[7]))[0] for bb in bodies for _ in range(1)][:ncont])
    u = np.array(data.draw(speeds))
    e = np.array([data.draw(fl(0.0, 1.0)) for _ in range(len(G))])
    vn = G @ u
    D = G @ Wi @ G.T
    P, _ = poisson_simultaneous(D, vn, e, tol_v=1e-12)
    up = u + Wi @ G.T @ P
    assert _T(W, up) <= _T(W, u) * (1 + 1e-10) + 1e-14
    assert P.min() >= 0.0
    assert (G @ up).min() >= -1e-9 * (np.abs(vn).max() + 1.0)
