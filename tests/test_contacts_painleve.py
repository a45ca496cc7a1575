"""The Painleve rod: a slip with no consistent force resolved by a tangential impact.

A uniform rod (a capsule of half-length l = 0.5 m, end radius rho = 1e-4 m, 1 kg) touches
the floor with its lower end at angle theta from the horizontal and slides with that end
leading (the contact's slip v_t = -V along the floor, its normal speed 0).  With friction
mu the contact's normal compliance along the slip is, for the ideal rod (rho -> 0,
I = m (2 l)^2 / 12 about the mass centre),

    A_nn = (1/m) (1 + 3 cos^2 theta - 3 mu sin theta cos theta)            (1/kg),

negative for mu > 4/3 inside an interval of theta (37.4 to 79.0 deg at mu = 2): there the
contact has no consistent normal force (free fall presses the end into the floor, and any
N > 0 presses it in harder), the classical paradox.  Rigid-body dynamics admits an impulse
without approach (Genot & Brogliato 1999, Stewart 1997): the sticking impulse

    P = -D^-1 v,   D = (1/m) 1 - [r]x I^-1 [r]x   (the contact's Delassus matrix, 1/kg),

whose cone ratio |P_t| / P_n = (1 + 3 cos^2) / (3 sin cos) <= mu holds exactly where
A_nn <= 0.  The closed forms here are computed from the rod's geometry (r, m, I) with
numpy, independently of the engine's contact kinematics and mode search.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CapsulePart, CompositeBody, ContactScene, Coulomb

L_HALF, RHO, MASS, G = 0.5, 1e-4, 1.0, 9.81


def rod(theta_deg, mu, V=1.0):
    sc = ContactScene(g=G, name="painleve-rod")
    sc.add_plane("floor", (0, 0, 0), (1, 0, 0))                 # n = x up, gravity -g x
    body = CompositeBody([CapsulePart((-L_HALF, 0, 0), (L_HALF, 0, 0), RHO, mass=MASS,
                                      name="rod")], name="rod")
    th = math.radians(theta_deg)
    d = np.array([math.sin(th), math.cos(th), 0.0])           # b1 (lower -> upper end), world
    C = np.column_stack([d, np.cross([0.0, 0.0, 1.0], d), [0.0, 0.0, 1.0]])
    sc.add(body, position=(RHO + L_HALF * math.sin(th), 0, 0), orientation=C,
           velocity=(0.0, -V, 0.0))                           # the lower end leads
    sc.set_law(Coulomb(mu, mu))
    return sc, body, C, d


def a_nn_ideal(theta_deg, mu):
    c, s = math.cos(math.radians(theta_deg)), math.sin(math.radians(theta_deg))
    return (1.0 + 3.0 * c * c - 3.0 * mu * s * c) / MASS


def delassus(body, C, d):
    """The lower contact's Delassus matrix (1/kg, world) and its lever r = p_GoC (m)."""
    r = -L_HALF * d - RHO * np.array([1.0, 0.0, 0.0])        # mass centre -> contact point
    Iw = C @ body.inertia @ C.T
    rx = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    return np.eye(3) / body.mass - rx @ np.linalg.solve(Iw, rx), r


@pytest.mark.parametrize("theta", [45.0, 60.0, 70.0])
def test_tangential_impact_equals_the_sticking_impulse(theta):
    mu, V = 2.0, 1.0
    assert a_nn_ideal(theta, mu) < 0            # inside the paradox
    sc, body, C, d = rod(theta, mu, V)
    res = mf.contact.simulate(sc, 0.3)
    assert res.status == "completed", res.message
    ti = res.events_of("tangential impact")
    assert len(ti) == 1 and ti[0].t == 0.0
    assert "Painleve" in ti[0].info["resolves"]
    D, r = delassus(body, C, d)
    v = np.array([0.0, -V, 0.0])                 # the contact's velocity before (world)
    P = -np.linalg.solve(D, v)                   # the sticking impulse (world, N s)
    P_n, P_t = P[0], P[1:]
    # the closed form's own claims: a push (P_n > 0) inside the cone, against the slip
    assert P_n > 0 and np.linalg.norm(P_t) <= mu * P_n and P_t @ v[1:] < 0
    assert math.isclose(np.linalg.norm(P_t) / P_n,
                        (1 + 3 * math.cos(math.radians(theta)) ** 2)
                        / (3 * math.sin(math.radians(theta)) * math.cos(math.radians(theta))),
                        rel_tol=1e-3)            # rho = 1e-4 of l: the ideal rod to ~1e-4
    imp = np.array(ti[0].info["impulse"])        # (n, t1, t2): |.| and P_n frame-free
    # 1e-9: the velocity-level solve is one 3x3 system at round-off (1e-15); the rest is
    # the end sphere's centre placed by the scene to ~1e-12 m
    assert abs(imp[0] - P_n) <= 1e-9 * np.linalg.norm(P)
    assert abs(np.linalg.norm(imp[1:]) - np.linalg.norm(P_t)) <= 1e-9 * np.linalg.norm(P)
    # energy lost: 1/2 v . D^-1 v, and E + E_diss conserved over the run after it
    assert math.isclose(ti[0].info["energy_lost"], 0.5 * v @ np.linalg.solve(D, v),
                        rel_tol=1e-9)
    assert res.energy_drift <= 1e-9
    assert ti[0].info["through"] == "stick"
    # after the impulse the contact sticks: its velocity is zero, the run goes on rolling
    x, q, vG, wB = res.body_state(0)
    w_world = C @ wB[0]
    v_c = vG[0] + np.cross(w_world, r)
    assert np.linalg.norm(v_c) <= 1e-9 * V
    assert [e.kind for e in res.events[:2]] == ["tangential impact", "stick"]


@pytest.mark.parametrize("theta,mu", [(20.0, 2.0), (30.0, 2.0), (85.0, 2.0),
                                      (45.0, 1.2), (60.0, 1.2), (55.0, 4.0 / 3.0 - 0.05)])
def test_no_tangential_impact_outside_the_paradox(theta, mu):
    """A_nn > 0 along the slip (mu < 4/3 everywhere, or theta outside the interval): the
    slip starts with a finite normal force and no impulse."""
    assert a_nn_ideal(theta, mu) > 0
    sc, *_ = rod(theta, mu)
    res = mf.contact.simulate(sc, 0.3)
    assert res.status == "completed", res.message
    assert not res.events_of("tangential impact")
    assert res.events[0].kind == "slip" and res.events[0].t == 0.0
    assert res.tau[0, 0, 0] > 0                  # the lower end's tau1 (N) at the start
    assert res.energy_drift <= 1e-9


def test_the_paradox_interval_at_mu_2():
    """The impulse appears exactly on the closed form's interval of theta (mu = 2: A_nn
    changes sign at 37.4 and 79.0 deg), checked at 1 deg either side of each end."""
    ends = [th for th in np.arange(30.0, 85.0, 0.01)
            if a_nn_ideal(th, 2.0) * a_nn_ideal(th + 0.01, 2.0) <= 0]
    assert len(ends) == 2 and 37 < ends[0] < 38 and 78.5 < ends[1] < 79.5
    for th, inside in ((ends[0] - 1, False), (ends[0] + 1, True),
                       (ends[1] - 1, True), (ends[1] + 1, False)):
        sc, *_ = rod(th, 2.0)
        res = mf.contact.simulate(sc, 0.05)
        assert res.status == "completed", res.message
        assert bool(res.events_of("tangential impact")) == inside, th


def test_a_run_stopped_at_its_start_reports_cleanly():
    """A run that stops at its start event has no samples (before the tangential impact,
    the rod above did: status "painleve" at t = 0); its report, summary and energy drift
    used to raise IndexError on the empty histories."""
    from multifric.contact.result import ContactResult
    sc, *_ = rod(45.0, 2.0)
    res = ContactResult(sc)
    res._finish("painleve", "stopped at its start", 0, 0, 0.0, 0.0)
    assert res.y.shape == (0, 14) and res.E.shape == (0,)
    assert "no samples" in res.report()
    assert res.summary()["E_diss"] == 0.0 and res.energy_drift == 0.0


# ---- an island: a heavy ball slipping on a light ellipsoid that slips on the ground -----
# Draw 149 of `benchmarks/ground_pair_search.py --kinds heavy-ball` (the state as its
# `start` builds it): at t = 0.0206 s B's ground contact reaches zero force while it and
# the pair both slip, and none of the four open / slip assignments is consistent; the run
# used to stop there with "no consistent mode".

def _draw149():
    from multifric.contact import SpherePart
    from multifric.contact.bodycontact import add_body_contact
    from multifric.contact.geometry import EllipsoidPart
    sc = ContactScene(gravity=(0.0, 0.0, -9.81))
    sc.add_plane("ground", point=(0, 0, 0), normal=(0, 0, 1))
    mb, ma, ra = 0.08639050518736542, 4.757303574387732, 0.0706930732445943
    B = EllipsoidPart(np.array([0.07841748209412046, 0.06105792513486795,
                                0.0384006335034837]), name="pb", mass=mb)
    A = SpherePart(ra, name="pa", mass=ma)
    mu_g, mu = 0.3761645729391696, 0.9328549965487418
    sc.add(CompositeBody([B], mass=mb, inertia=np.diag(B.central_inertia()).copy(), name="B"),
           position=(0.0, 0.0, 0.06353835019621012), law=Coulomb(mu_g),
           orientation=(-0.23480172919185835, 0.8541064742021721, -0.195020491109557,
                        0.42111433927359304))
    sc.add(CompositeBody([A], mass=ma, inertia=np.diag(A.central_inertia()).copy(), name="A"),
           position=(0.00774659288561944, 0.027123301639579673, 0.19608246023026482),
           orientation=(-0.7248683701428232, -0.6193866935006407, 0.24873833356372163,
                        0.1704558925258182),
           velocity=(0, 0, -1.775690582863127),
           omega=(-1.218260845641811, -0.705943913909636, 2.3374953833306646),
           law=Coulomb(mu_g))
    add_body_contact(sc, "A", "B", law=Coulomb(mu), impact="newton:0.0")
    return sc, {"B/pb@ground": mu_g, "A/pa~B/pb": mu}


@pytest.mark.parametrize("resolve", [True, False])
def test_an_island_without_a_consistent_mode_takes_a_tangential_impact(resolve, monkeypatch):
    from multifric.contact import engine
    if not resolve:
        monkeypatch.setattr(engine, "JAM_STATUSES", ())
    sc, mus = _draw149()
    res = mf.contact.simulate(sc, 0.05)
    if not resolve:     # the run as it was: stopped at the inconsistent instant
        assert res.status == "no consistent mode"
        assert abs(res.t_final - 0.02065) < 1e-5
        return
    assert res.status == "completed", res.message
    ti = res.events_of("tangential impact")
    assert {e.contact for e in ti} <= set(mus) and ti
    t_ev = ti[0].t
    assert all(e.t == t_ev for e in ti) and abs(t_ev - 0.02065) < 1e-5
    assert "no consistent contact mode" in ti[0].info["resolves"]
    for e in ti:        # each impulse pushes and lies in its cone (on it when slipping)
        P = np.array(e.info["impulse"])
        mu_k = mus[e.contact]
        assert P[0] > 0
        # 1e-9: the velocity-level solve's round-off on the cone (impulses ~1e-6 N s)
        assert np.hypot(P[1], P[2]) <= mu_k * P[0] * (1 + 1e-9)
        if e.info["through"] == "slip":
            assert math.isclose(np.hypot(P[1], P[2]), mu_k * P[0], rel_tol=1e-9)
    # momentum: the two bodies' linear momentum jumps by the ground's impulse alone (the
    # pair's impulses are internal), to round-off of the speeds (1e-12 of M |v|)
    at = np.flatnonzero(res.t == t_ev)
    i0, i1 = at[0], at[-1]
    mB, mA = sc.bodies[0].mass, sc.bodies[1].mass
    p = [mB * res.y[i, 7:10] + mA * res.y[i, 20:23] for i in (i0, i1)]
    ground = [e for e in ti if e.contact == "B/pb@ground"]
    Pg = sc.planes[0].B @ np.array(ground[0].info["impulse"]) if ground else np.zeros(3)
    assert np.linalg.norm(p[1] - p[0] - Pg) <= 1e-12 * mA * 1.8 + 1e-9 * np.linalg.norm(Pg)
    # the books: the loss went to E_diss, which never falls; E + E_diss is conserved
    assert ti[0].info["energy_lost"] >= 0.0
    # (E_diss is integrated with the state: a fall of 1e-10 of its scale is the
    # integration's own error at rtol 1e-10, the ground search's DIP flag; measured 7e-13)
    assert np.min(np.diff(res.E_diss)) >= -1e-10 * res.E_diss[-1]
    assert res.energy_drift <= 1e-9                        # measured 2.4e-12


@pytest.mark.parametrize("theta,V,w", [(36.0, 1.0, -2.0), (36.0, 2.0, -1.0), (35.0, 3.0, -1.0),
                                       (36.0, 1.0, -0.5)])
def test_a_rod_sliding_into_the_interval_sticks_before_the_jam(theta, V, w):
    """The rod turning (w < 0 raises theta) toward the interval's lower end (37.4 deg at
    mu = 2) while its end slides: the normal force, growing as 1/A_nn, brakes the slip,
    which stops before A_nn reaches 0 (README: within 2-15 ms; measured 1.8, 6.2, 15.1,
    3.5 ms) - no tangential impact, as Genot and Brogliato describe for most starts."""
    sc, body, C, d = rod(theta, 2.0, V)
    th = math.radians(theta)
    sc._init[0][10:13] = C.T @ np.array([0.0, 0.0, w])        # omega, body frame
    sc._init[0][7] = -w * L_HALF * math.cos(th)              # the end's normal speed 0
    res = mf.contact.simulate(sc, 0.3)
    assert res.status == "completed", res.message
    assert not res.events_of("tangential impact")
    kinds = [(e.kind, e.t) for e in res.events]
    assert kinds[0] == ("slip", 0.0) and kinds[1][0] == "stick"
    assert 1e-3 < kinds[1][1] < 16e-3
    k = res.t <= kinds[1][1]
    assert np.all(res.tau[k, 0, 0] > 0)                      # pushing all the way
