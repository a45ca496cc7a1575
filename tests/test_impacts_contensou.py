"""Contensou friction at impacts (``system.IMPACT_CONTENSOU``): a spinning sphere dropped
onto a rough floor with ``RollingSpin(mu, mu, r_c=...)`` and the inelastic impact law.

Closed forms (uniform sphere, radius R, mass M, I = 2/5 M R^2; zero gravity, so the
normal impulse is P_n = M v_n exactly; the floor's normal n; generalised slip
w = (v_t, r_c omega_n) of the contact point, Leine & Glocker's Coulomb-Contensou law):

* the contact point's tangential speed changes by P_t (1/M + R^2/I) = 7/2 P_t / M and
  r_c omega_n by r_c^2 P_s / (r_c I) with the spin impulse P_s: with (P_t, P_s / r_c) =
  -mu P_n u, u = w+/|w+|, w+ = w- - mu P_n D u, D = diag(7/(2M), 7/(2M), r_c^2 / I).
  So u = (s + mu P_n D)^-1 w- with |u| = 1: one root in s = |w+| > 0 (brentq here),
  and no root (|(mu P_n D)^-1 w-| <= 1) means it sticks through (w+ = 0);
* pure spin (v_t = 0): omega_n+ = omega_n - mu M v_n r_c / I while that keeps its sign,
  else omega_n+ = 0 (sticks through).
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, RollingSpin, SpherePart
from multifric.contact import system as S
from multifric.rotation import quat_to_C

M, R, MU, RC = 0.2, 0.02, 0.4, 5e-3
I = 0.4 * M * R * R
VN = 0.5            # m/s, approach speed along -n (n = n1, the floor's normal)


def _drop(vt, wn, t_end=0.02, gap=1e-3):
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("floor")
    b = CompositeBody([SpherePart(R, name="ball")], mass=M, inertia=(I, I, I), name="s")
    sc.add(b, position=(R + gap, 0.0, 0.0), velocity=(-VN, vt[0], vt[1]),
           omega=(wn, 0.0, 0.0), law=RollingSpin(MU, MU, r_c=RC))
    res = mf.contact.simulate(sc, t_end)
    assert res.status == "completed", res.message
    return sc, res


def _closed_form(vt, wn):
    """Post-impact (v_t+ (2,), omega_n+) of the contact point, from the module doc."""
    Pn = M * VN
    # the contact point's tangential velocity: v_t - R (omega x n) terms: spin about n only
    # moves nothing tangentially, and the sphere starts without rolling spin
    w = np.array([vt[0], vt[1], RC * wn])
    D = np.array([3.5 / M, 3.5 / M, RC * RC / I])
    c = MU * Pn
    if np.linalg.norm(w / (c * D)) <= 1.0:
        return np.zeros(2), 0.0, True
    s = brentq(lambda s: np.linalg.norm(w / (s + c * D)) - 1.0, 0.0, np.linalg.norm(w),
               xtol=1e-16, rtol=1e-15)
    u = w / (s + c * D)
    wp = s * u
    return wp[:2], wp[2] / RC, False


def _after(sc, res):
    """Contact-point slip (2,) on (t2, t3) and omega_n just after the impact."""
    imp = res.events_of("impact")
    assert len(imp) == 1
    i = int(np.nonzero(res.t == imp[0].t)[0][-1])
    x, q, v, wB = res.body_state(0)
    w = quat_to_C(q[i]) @ wB[i]             # omega in the world frame, rad/s
    # the contact point r = -R n: v_c = v + omega x r; tangential part on (n2, n3)
    r = np.array([-R, 0.0, 0.0])
    vc = v[i] + np.cross(w, r)
    return vc[1:], w[0], imp[0]


@pytest.mark.parametrize("vt, wn", [((0.0, 0.0), 40.0), ((0.0, 0.0), 5.0),
                                    ((0.3, 0.0), 40.0), ((0.2, -0.1), -60.0),
                                    ((0.02, 0.01), 3.0)],
                         ids=["spin-slides", "spin-sticks", "slide-and-spin", "oblique",
                              "both-stick"])
def test_a_spinning_sphere_dropped_on_the_floor_matches_the_closed_form(vt, wn):
    sc, res = _drop(vt, wn)
    vt_plus, wn_plus, ev = _after(sc, res)
    vt_cf, wn_cf, sticks = _closed_form(vt, wn)
    assert ev.info["impulse"][0] == pytest.approx(M * VN, rel=1e-12)
    # the engine's slip direction is found by a root search (xtol 1e-14) and the impulses by
    # one linear solve: measured <= 8e-17 m/s and 7e-15 rad/s off the closed form (with
    # IMPACT_CONTENSOU off: 0.06 m/s and 6 rad/s)
    np.testing.assert_allclose(vt_plus, vt_cf, rtol=0, atol=1e-12)
    assert wn_plus == pytest.approx(wn_cf, abs=1e-10)
    if sticks:
        assert ev.info["through"] == "stick"
    else:
        assert ev.info["through"] == "slip"
    # friction only takes energy: what the impact lost >= the normal part M VN^2 / 2
    assert ev.info["energy_lost"] >= 0.5 * M * VN * VN * (1 - 1e-12)


def test_pure_spin_closed_form_and_the_plain_coulomb_impact_before():
    wn = 40.0
    drop = MU * M * VN * RC / I          # 6.25 rad/s of spin taken by the impact
    sc, res = _drop((0.0, 0.0), wn)
    _, wn_plus, _ = _after(sc, res)
    assert wn_plus == pytest.approx(wn - drop, abs=1e-9)
    # the law before 2026-12-17: plain Coulomb at impacts, the spin untouched
    try:
        S.IMPACT_CONTENSOU = False
        sc, res = _drop((0.0, 0.0), wn)
    finally:
        S.IMPACT_CONTENSOU = True
    _, wn_plain, _ = _after(sc, res)
    assert wn_plain == wn


def test_energy_lost_is_the_closed_forms():
    vt, wn = (0.2, -0.1), -60.0
    sc, res = _drop(vt, wn)
    ev = res.events_of("impact")[0]
    vt_cf, wn_cf, _ = _closed_form(vt, wn)
    # kinetic energy before and after from the closed form's velocities: the sphere's
    # centre takes P_t / M, its spin about the axes in the tangent plane (R n x P_t) / I
    Pt = (np.array(vt) - vt_cf) / 3.5 * M          # the tangential impulse, opposite the slip
    v0 = np.array([-VN, vt[0], vt[1]])
    v1 = np.array([0.0, vt[0] - Pt[0] / M, vt[1] - Pt[1] / M])
    w0 = np.array([wn, 0.0, 0.0])
    r = np.array([-R, 0.0, 0.0])
    dw = np.cross(r, np.array([0.0, -Pt[0], -Pt[1]])) / I
    w1 = np.array([wn_cf, 0.0, 0.0]) + dw
    T0 = 0.5 * M * v0 @ v0 + 0.5 * I * w0 @ w0
    T1 = 0.5 * M * v1 @ v1 + 0.5 * I * w1 @ w1
    assert ev.info["energy_lost"] == pytest.approx(T0 - T1, rel=1e-9)
    assert res.energy_drift <= 1e-12
