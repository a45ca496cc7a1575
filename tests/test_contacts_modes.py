"""Consistent modes at a switch (issue 9, point 7): the active-set search, the exhaustive
enumeration it falls back on, and the independent consistency check, on instants where
several contacts switch at once."""

from __future__ import annotations

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import scenes as cs
from multifric.contact.system import (OPEN, SLIP, STICK, BodyKin, ContactKin, Tolerances,
                                      active_set_mode, exhaustive_mode, find_mode,
                                      initial_phase, mode_violations, solve_body)
from multifric.errors import SimulationError


def _instant(sc, y=None):
    y = sc.initial_state() if y is None else y
    bk = BodyKin(sc, 0, y)
    cks = {p.index: ContactKin(p, bk) for p in sc.pairs if p.body == 0}
    return bk, cks


def _both(sc, level="acc", y=None):
    tol = Tolerances()
    bk, cks = _instant(sc, y)
    cand = sorted(k for k in cks if cks[k].gap <= tol.gap)     # touching (the engine's rule)
    start = {k: initial_phase(sc.pairs[k], cks[k], tol) for k in cand}
    try:
        a = active_set_mode(sc, 0, bk, cks, cand, start, tol, level)
    except SimulationError:
        a = None
    e = exhaustive_mode(sc, 0, bk, cks, cand, start, tol, level)
    f = find_mode(sc, 0, bk, cks, cand, start, tol, level)
    return tol, bk, cks, cand, a, e, f


@pytest.mark.parametrize("nfeet", [3, 4])
def test_stool_at_rest_all_feet_stick_both_searches(nfeet):
    """Below the friction angle every foot sticks (4 feet: redundant, decided over every
    distribution); all-open or any foot slipping is rejected by the check."""
    sc = cs.build("stool", nfeet=nfeet, alpha=20.0)          # tan 20 deg = 0.36 < mu_s 0.5
    tol, bk, cks, cand, a, (pe, se), (pa, sa) = _both(sc)
    assert a is not None
    # the active-set search's own answer (find_mode falls back on the enumeration when
    # that answer fails the check, so pa alone would not test it)
    pact, sact = a
    assert {k: p[0] for k, p in pact.items()} == {k: STICK for k in cand}
    assert not mode_violations(sc, 0, bk, cks, cand, pact, sact, tol)
    assert {k: p[0] for k, p in pa.items()} == {k: STICK for k in cand}
    assert {k: p[0] for k, p in pe.items()} == {k: STICK for k in cand}
    assert not mode_violations(sc, 0, bk, cks, cand, pe, se, tol)
    np.testing.assert_allclose(se.udot, 0.0, atol=1e-12)      # at rest: no acceleration
    # the check is not a rubber stamp: every foot open falls into the incline
    ph_open = {k: (OPEN, None) for k in cand}
    s_open = solve_body(sc, 0, bk, cks, [], "acc", want_margin=True)
    v = mode_violations(sc, 0, bk, cks, cand, ph_open, s_open, tol)
    assert sorted(k for k, why in v) == cand and all("into its plane" in w for _, w in v)


@pytest.mark.parametrize("nfeet", [3, 4])
def test_stool_above_friction_angle_all_feet_slip_downhill(nfeet):
    """Above the friction angle all feet switch to slip at once; the onset directions of the
    coupled feet are solved together: all downhill (t1), and the mass centre accelerates at
    g (sin a - mu_k cos a) - the closed form."""
    a = 30.0                                                   # tan 30 = 0.577 > mu_s 0.5
    sc = cs.build("stool", nfeet=nfeet, alpha=a)
    tol, bk, cks, cand, act, (pe, se), (pa, sa) = _both(sc)
    assert act is not None
    pa2, _ = act
    assert {k: p[0] for k, p in pa2.items()} == {k: SLIP for k in cand}
    t1 = sc.planes[0].t1
    for ph in (pa, pe):
        assert all(ph[k][0] == SLIP for k in cand)
        for k in cand:
            np.testing.assert_allclose(ph[k][1], t1, atol=1e-6)
    acc = 9.81 * (math.sin(math.radians(a)) - 0.4 * math.cos(math.radians(a)))
    np.testing.assert_allclose(se.udot[:3], acc * t1, rtol=1e-9, atol=1e-9)
    assert not mode_violations(sc, 0, bk, cks, cand, pe, se, tol)
    # all sticking is rejected: outside the cone over every force distribution
    ph_st = {k: (STICK, None) for k in cand}
    s_st = solve_body(sc, 0, bk, cks, [(k, STICK, None) for k in cand], "acc", want_margin=True)
    assert any("cone" in w for _, w in mode_violations(sc, 0, bk, cks, cand, ph_st, s_st, tol))


def test_tripod_lands_flat_three_contacts_close_at_once_velocity_level():
    """Three feet touching down together (an impact): both searches close all three,
    equal impulses M v / 3 (symmetry), no speed left (perfectly inelastic)."""
    sc = cs.build("stool", nfeet=3, alpha=0.0)
    y = sc.initial_state()
    y[7:10] = (-1.0, 0.0, 0.0)                                 # falling at 1 m/s
    tol, bk, cks, cand, act, (pe, se), (pa, sa) = _both(sc, "vel", y)
    assert act is not None
    assert not mode_violations(sc, 0, bk, cks, cand, act[0], act[1], tol, "vel")
    M = sc.bodies[0].mass
    for ph, sol in (act, (pa, sa), (pe, se)):       # the active-set search's own answer too
        assert all(ph[k][0] != OPEN for k in cand)
        for k in cand:
            assert sol.tau[k][0] == pytest.approx(M / 3, rel=1e-9)
        np.testing.assert_allclose(sol.udot, 0.0, atol=1e-12)
    assert not mode_violations(sc, 0, bk, cks, cand, pe, se, tol, "vel")


def test_no_mode_exists_is_confirmed_by_enumeration():
    """The rolling hop (mu = inf) at N = 0: closing pulls, opening drives the contact point
    into the ground; the active-set search fails and the enumeration over every
    assignment confirms no consistent mode exists: a clear stop, not an event loop."""
    res = mf.contact.simulate(cs.build("hopping-sphere", rolling=1), 1.0)
    assert res.status == "no consistent mode"
    assert "exhaustive" in res.message and "assignments" in res.message
    assert len(res.events) <= 3


def test_three_feet_impact_where_active_set_fails_enumeration_finds_consistent_mode():
    """A toppling stool's instant (found by the Hypothesis property of tests/properties,
    state written out exactly): foot 3 strikes the incline at 0.12 m/s while feet 1 and 2
    touch with ~0 normal speed.  The active-set search cycles and gives up; find_mode's
    enumeration finds feet 1 and 3 slipping through the impact and foot 2 leaving.  Checked
    from the impulses and post-impact speeds themselves: no pull, friction on the kinetic
    cone, no closed contact approaching or separating, no open one approaching, no energy
    gained."""
    from multifric.contact.system import contact_acc, jac
    from multifric.contact.world import _quat_from_C
    p = dict(g=9.81, alpha=20.18506613880334, mu_s=0.9254307808766807,
             mu_k=0.8395979519001078, nfeet=3, phi=0.0)
    sc = cs.build("stool", **p)
    y = sc.initial_state()
    y[0:3] = [0.1335554261744321, 0.07268996218834645, 0.005967341879045102]
    y[3:7] = _quat_from_C(np.array([
        [0.9385829911454857, -0.345027512585002, -0.004240789053866264],
        [0.34505357371340634, 0.9385121020612572, 0.011535404291453185],
        [-5.074066167232161e-17, -0.012290233682345853, 0.9999244722257943]]))
    y[7:10] = [-0.16129186081514274, 0.32038615637160667, 0.07820171738462622]
    y[10:13] = [-0.09448255884402575, 0.2829160121762053, -0.16334163578760183]
    tol = Tolerances()
    bk, cks = _instant(sc, y)
    cand = [k for k in sorted(cks) if cks[k].gap <= tol.gap]
    assert cand == [1, 2, 3] and float(cks[3].n @ cks[3].vc) < -0.1
    start = {k: (STICK, None) for k in cand}
    with pytest.raises(SimulationError, match="no consistent contact mode"):
        active_set_mode(sc, 0, bk, cks, cand, start, tol, "vel")
    ph, sol = find_mode(sc, 0, bk, cks, cand, start, tol, "vel")
    assert not mode_violations(sc, 0, bk, cks, cand, ph, sol, tol, "vel")
    body = sc.bodies[0]
    u0, u1 = bk.u, sol.udot
    ke = [0.5 * body.mass * u[:3] @ u[:3] + 0.5 * u[3:] @ bk.Iw @ u[3:] for u in (u0, u1)]
    assert ke[1] <= ke[0]
    # the impulses account for the momentum change (an independent recomputation)
    P = sum(sol.F[k] for k in sol.F)
    np.testing.assert_allclose(body.mass * (u1[:3] - u0[:3]), P, atol=1e-12)
    for k in cand:
        vc = jac(cks[k].r) @ u1
        vn = float(cks[k].n @ vc)
        if ph[k][0] == OPEN:
            assert vn >= -tol.v
        else:
            t = sol.tau[k]
            assert t[0] >= 0.0 and abs(vn) <= 1e-12
            if ph[k][0] == SLIP:    # on the kinetic cone, opposing the slip it leaves
                assert math.hypot(t[1], t[2]) == pytest.approx(p["mu_k"] * t[0], rel=1e-9)
    assert sorted(k for k in cand if ph[k][0] != OPEN) == [1, 3]
