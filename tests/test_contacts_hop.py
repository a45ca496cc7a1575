"""hopping-sphere (issue 9): lift-off at the hand-computed instant, flight, impact, rolling."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import multifric as mf
from multifric.contact import scenes as cs
from multifric.rotation import quat_to_C

sys.path.insert(0, str(Path(__file__).parent / "hard"))
from test_hard_cases import _hop_hand_calculation  # noqa: E402


def test_rolling_hop_stops_at_hand_computed_normal_force_zero():
    # Infinite friction: tau1 -> 0 at the hand calculation's instant; no consistent
    # continuation exists (see hopping_sphere.py), so the run stops there, clearly.
    t_hand, th_lift = _hop_hand_calculation(45.0)
    sc = cs.build("hopping-sphere", rolling=1)
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "no consistent mode"
    # tau1 event located to ~1e-15 s on an rtol-1e-10 trajectory; 1e-7 s as in tests/hard
    assert abs(res.t_final - t_hand) <= 1e-7
    assert res.tau[-1, 0, 0] == pytest.approx(0.0, abs=1e-8)
    assert res.energy_drift <= 1e-8


def _rodrigues(w, t):
    th = np.linalg.norm(w) * t
    k = w / np.linalg.norm(w)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * K @ K


def test_hop_flight_and_impact_against_ballistics():
    sc = cs.build("hopping-sphere")          # mu_s = mu_k = 0.5
    p = sc.params
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    kinds = [e.kind for e in res.events]
    assert kinds[:5] == ["stick", "slip", "lift-off", "impact", "stick"]
    t_lo, t_im = res.events[2].t, res.events[3].t
    # the slip starts where the rolling friction leaves the cone, before the rolling hop
    t_hand, _ = _hop_hand_calculation(45.0)
    assert res.events[1].t < t_hand < t_lo
    # flight: the mass centre on the parabola, omega constant (isotropic inertia)
    y0 = res.sol(t_lo)
    x0, v0, wB0 = y0[0:3], y0[7:10], y0[10:13]
    C0 = quat_to_C(y0[3:7])
    w_n = C0 @ wB0
    g = np.array([-p["g"], 0.0, 0.0])
    for t in np.linspace(t_lo, t_im, 7)[1:-1]:
        y = res.sol(t)
        dt = t - t_lo
        np.testing.assert_allclose(y[0:3], x0 + v0 * dt + 0.5 * g * dt * dt, atol=1e-9)  # m
        np.testing.assert_allclose(quat_to_C(y[3:7]) @ y[10:13], w_n, atol=1e-8)        # rad/s
        np.testing.assert_allclose(quat_to_C(y[3:7]), _rodrigues(w_n, dt) @ C0, atol=1e-9)
    # touch-down time: first zero of the ballistic gap n1 . (x + C c_b) - r after lift-off

    def gap(t):
        dt = t - t_lo
        x = x0 + v0 * dt + 0.5 * g * dt * dt
        C = _rodrigues(w_n, dt) @ C0
        return (x + C @ np.array([p["e"], 0, 0]))[0] - p["r"]
    ts = np.linspace(t_lo + 1e-6, t_im + 0.01, 4000)
    gs = np.array([gap(t) for t in ts])
    i = int(np.nonzero(gs < 0)[0][0])
    t_cf = brentq(gap, ts[i - 1], ts[i], xtol=1e-15)
    assert abs(t_im - t_cf) <= 1e-8          # s: trajectory error ~1e-10 m / 2 m/s approach
    # the impact: inelastic (contact point at rest afterwards: it sticks through),
    # its impulse inside the cone, its loss = the kinetic energy jump, E + E_diss constant
    imp = res.events[3]
    assert imp.info["through"] == "stick"
    L = np.array(imp.info["impulse"])
    assert L[0] > 0 and math.hypot(L[1], L[2]) <= 0.5 * L[0] * (1 + 1e-9)
    j = int(np.nonzero(res.t == t_im)[0][-1])      # first sample after the jump
    ya, yb = res.y[j - 1], res.y[j]
    Ca = quat_to_C(yb[3:7])
    r = Ca @ np.array([p["e"], 0, 0]) - np.array([p["r"], 0, 0])   # mass centre -> contact
    vc = yb[7:10] + np.cross(Ca @ yb[10:13], r)
    np.testing.assert_allclose(vc, 0.0, atol=1e-9)
    # momentum balance: M dv = Lambda (world components of the impulse on (n, t1, t2))
    B = np.column_stack([[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    np.testing.assert_allclose(p["M"] * (yb[7:10] - ya[7:10]), B @ L, atol=1e-9)
    assert imp.info["energy_lost"] > 0
    assert res.E[j - 1] - res.E[j] == pytest.approx(imp.info["energy_lost"], rel=1e-9)
    assert res.energy_drift <= 1e-8
    # rolling again: closed and sticking after the impact (until a next hop, if any)
    after = (res.t > t_im) & (res.t < (res.events[5].t if len(res.events) > 5 else 2.0))
    assert np.all(res.phase[after, 0] == "stick")
    assert np.all(res.tau[after, 0, 0] >= 0)


def test_impact_law_interface_custom_law_and_energy_accounting():
    # A user law behind the ImpactLaw interface: normal impulse only (no friction
    # impulse).  A ball dropped with a horizontal speed keeps it through the impact and
    # loses exactly its normal kinetic energy M v_n^2 / 2, which goes into E_diss.
    from multifric.contact import (CompositeBody, ContactScene, Coulomb, ImpactLaw,
                                   SpherePart)
    from multifric.contact.system import SLIP, find_mode

    class NormalOnly(ImpactLaw):
        name = "normal-only"

        def resolve(self, scene, b, bk, cks, cand, tol):
            phases = {k: (SLIP, None) for k in cand}       # force along n only
            phases, sol = find_mode(scene, b, bk, cks, cand, phases, tol, level="vel")
            return sol.udot, phases, {k: sol.tau[k] for k, _, _ in sol.closed}

    sc = ContactScene()
    sc.add_plane("ground")
    ball = CompositeBody([SpherePart(0.1, name="ball")], mass=2.0, inertia=(8e-3,) * 3,
                         name="ball")
    h = 0.2
    sc.add(ball, position=(0.1 + h, 0.0, 0.0), velocity=(0.0, 1.0, 0.0),
           law=Coulomb(0.5, 0.4))
    res = mf.contact.simulate(sc, 0.3, impact_law=NormalOnly())
    assert res.status == "completed"
    imp = res.events_of("impact")[0]
    vn = math.sqrt(2 * 9.81 * h)
    assert imp.t == pytest.approx(vn / 9.81, rel=1e-9)             # free fall
    assert imp.info["approach_speed"] == pytest.approx(vn, rel=1e-9)
    assert imp.info["energy_lost"] == pytest.approx(0.5 * 2.0 * vn * vn, rel=1e-9)
    j = int(np.nonzero(res.t == imp.t)[0][-1])
    np.testing.assert_allclose(res.y[j, 7:10], [0.0, 1.0, 0.0], atol=1e-9)  # v_t kept
    assert res.energy_drift <= 1e-8
    # then it slides (friction -mu_k g) until it rolls: the Coulomb law still acts
    assert [e.kind for e in res.events][-1] == "stick"


def test_n_hops_counts_the_flights():
    """``n_hops``: one flight per lift-off and per rebound (it counted lift-offs only:
    1 for 12 flights).  Counted here from the event order alone: a flight is a lift-off,
    or an impact whose contact's next event at a later time is another landing."""
    from multifric.contact import scenes
    sc = scenes.build("hopping-sphere")
    for law, expected in ((None, 1), ("newton:0.5", 12)):
        res = mf.contact.simulate(sc, 1.0, impact_law=law)
        ev = res.events
        flights = 0
        for i, e in enumerate(ev):
            if e.kind == "lift-off":
                flights += 1
            elif e.kind in ("impact", "touch-down"):
                later = [x for x in ev[i + 1:] if x.t > e.t]
                flights += bool(later) and later[0].kind in ("impact", "touch-down")
        assert sc.outputs(res)["n_hops"] == flights == expected, law
