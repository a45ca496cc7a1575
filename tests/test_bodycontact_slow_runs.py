"""Bounded cost after an e_n = 0 frictional body-pair impact (issue 10's known limit).

Two draws of the whole-run pair-impact property (tests/properties/
test_pair_impact_properties.py, its strategy run by benchmarks/pair_impact_runs.py) that
ran 12,519 RHS calls (11 s) and more than 60 s for 10 ms of simulated time:

* ``slow-onset`` (seed 0, draw 438): after the impact the pair reaches its cone and slips
  from rest, the slip speed growing as ~75 s^2 m/s^3.  The friction direction then relaxes
  at ``mu_k tau1 ||G_tt|| / max(|v_t|, v_dir)`` ~ 2e7 /s: DOP853 ran at its stability
  limit, 792 steps of 2.5e-7 s.  Now: 100 DOP853 steps, then LSODA until the slip is fast
  (``island.stiff_slips``).
* ``circling-stop`` (seed 1, draw 439): the pair's slip stops at ~1e-7 m/s, below v_dir,
  where the engine holds the friction along the slip's onset direction d.  The held
  friction turned the tiny slip by 90 deg, the slip-stop event re-aimed d, and again, every
  ~50 ns for ever.  Now a slip stop below v_dir restarts the contact from stick.

Checks: the run completes; Coulomb's conditions at every closed sample of the pair
(tau1 >= 0, sticking in the cone, slipping with ``|F_t| = mu tau1``), the closed pair's gap
at 0, nothing left approaching at the end, E + E_diss constant; and bounds on the cost
counters (nfev, events) - not on the wall time - that the old code exceeds severalfold.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import multifric as mf
from multifric.contact.bodycontact import bb_kin
from multifric.contact.engine import _StepBudget
from multifric.rotation import quat_to_C

from test_bodycontact_onset import GAP, _scene

# (on a floor?, Ra, Rb, ma, mb, Ia, Ib, mass-centre offset of A, qa, d (B -> A), U, vt,
#  wa, wb, vb, impact spec, mu pair, mu floor): the property's draws, exact floats
CASES = {
    "slow-onset": (
        True, 0.09999999999999999, 0.1, 3.32687615830111, 0.7249842156284759,
        (0.0125736331737507, 0.009502551296804437, 0.020175674211194247),
        (0.0027400134992481414, 0.002070771309353798, 0.004396630546731179),
        (-0.006101146338802634, 0.004494022162791885, -0.02047066555769597),
        (0.36065602283082215, -0.38071382634122664, 0.7373860330392468, -0.4257300246718792),
        (0.25364191388055785, -0.668430131328996, 0.6991902023444758), 0.3,
        (0.006315393861709786, 0.08968930300285884, 0.08345251950522338),
        (9.846658814570246, -12.678249547440004, 4.534784159054619e-163), (0.0, 0.0, -0.0),
        (0.0, 0.0, 0.0), "superball:0.0,7.171615664643725e-80", 1.103441690361693,
        0.18063153487315667),
    "circling-stop": (
        True, 0.052278452727551265, 0.07692017890541904, 0.5, 1.5,
        (0.00019661846941480826, 0.0003044033414065762, 0.00035350289189141126),
        (0.0012769699759642718, 0.0019769960000010243, 0.0022958808534386753),
        (6.2921169859854976e-198, -1.0776141123215246e-296, -3.0161044024253245e-198),
        (-0.4051646109167122, 0.8603195139262284, 3.519096211325244e-82, 0.30934119030359913),
        (0.4786127582320472, 0.7287871849460547, 0.4896928289406708), 0.625,
        (-0.035744258035098994, -0.06988611302381076, 0.1389437571584799),
        (-35.460736106970465, 32.25623496911682, 3.6312202271514494e-152), (0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0), "newton:0.0", 0.5, 3.6312202271514494e-152),
}
# measured on this code: slow-onset 795 RHS calls, 6 events; circling-stop 2,084 and 6
# (844 and 1,825 before system.slip_axis; 2,563-2,564 and 1,825-1,839 before the stiff
# segments took engine._fd_jacobian and went implicit at once for a long crawl,
# engine.STIFF_CRAWL).
# Before: 12,519 and (circling-stop) > 60 s, an event every ~50 ns (10,000 events in 0.5 ms)
NFEV_MAX = {"slow-onset": 5000, "circling-stop": 4000}
EVENTS_MAX = 20


@pytest.mark.parametrize("name", sorted(CASES))
def test_slow_post_impact_runs_end_in_bounded_cost_keeping_coulomb_and_the_books(name):
    c = CASES[name]
    sc = _scene(*c)
    mu = c[16]
    res = mf.contact.simulate(sc, GAP / c[10] + 0.01)
    assert res.status == "completed", res.message
    assert res.t_final == pytest.approx(GAP / c[10] + 0.01, rel=1e-15)
    assert res.nfev <= NFEV_MAX[name], res.nfev
    assert res.n_events <= EVENTS_MAX, [(e.t, e.kind) for e in res.events]
    pair = sc.body_pairs[0]
    assert res.events_of("impact", pair.name)
    tau, phase = res.bb_tau[:, 0], res.bb_phase[:, 0]
    scale = max(c[3], c[4]) * 10.0          # N: the forces here are 1-13 N
    closed = np.nonzero(phase != "open")[0]
    assert closed.size > 3
    for i in closed:
        t = tau[i]
        assert t[0] >= -1e-9 * scale        # tau1 >= 0 (the search's tol.force)
        if phase[i] == "stick":
            assert math.hypot(t[1], t[2]) <= mu * t[0] + 1e-9 * scale
        else:
            # 1e-9 relative (the onset tests measure 8e-16)
            assert abs(math.hypot(t[1], t[2]) - mu * t[0]) <= 1e-9 * mu * t[0] + 1e-12 * scale
        # closed: the gap stays at 0 to the integration tolerance (rtol 1e-10 of ~0.2 m)
        assert abs(bb_kin(sc, pair, res.y[i])[0]) <= 1e-9
    # nothing approaching at the end: the pair's and B's floor contact's normal speeds are
    # >= -1e-7 m/s (10x the engine's tol.v = 1e-8 m/s, margin for the recomputation)
    y = res.y[-1]
    gap, n, ra, rb = bb_kin(sc, pair, y)
    vel = []
    for b, r in ((pair.a, ra), (pair.b, rb)):
        _, q, v, wB = (a[-1] for a in res.body_state(b))
        vel.append(v + np.cross(quat_to_C(q) @ wB, r))
    assert gap > 1e-9 or float(n @ (vel[0] - vel[1])) >= -1e-7
    kB = res.k("B/s@ground")
    assert res.gap[-1, kB] > 1e-9 or abs(res.y[-1, 7]) <= 1e-7   # B's v_x (floor normal x)
    # E + E_diss constant (event location at rtol 1e-10; measured <= 3.2e-12)
    assert res.energy_drift <= 1e-9
    assert np.all(np.diff(res.E_diss) >= -1e-10 * float(np.max(res.E + res.E_diss)))


def test_circling_stop_sticks_where_the_slip_stops():
    # the slow stop's outcome: the pair sticks once (no slip re-aimed below v_dir), and the
    # slip speed at that stick is below v_dir = 1e-6 m/s
    c = CASES["circling-stop"]
    sc = _scene(*c)
    res = mf.contact.simulate(sc, GAP / c[10] + 0.01)
    pair = sc.body_pairs[0].name
    st = res.events_of("stick", pair)
    assert len(st) == 1
    i = int(np.searchsorted(res.t, st[0].t, side="left"))
    sl = res.bb_phase[:, 0] == "slip"
    assert sl[:i].any() and not sl[i + 1:].any()
    y = res.y[i]
    gap, n, ra, rb = bb_kin(sc, sc.body_pairs[0], y)
    vel = []
    for b, r in ((sc.body_pairs[0].a, ra), (sc.body_pairs[0].b, rb)):
        _, q, v, wB = (a[i] for a in res.body_state(b))
        vel.append(v + np.cross(quat_to_C(q) @ wB, r))
    vc = vel[0] - vel[1]
    assert float(np.linalg.norm(vc - n * (n @ vc))) <= 1e-6


def test_step_budget_event_ends_at_a_step_end_and_changes_nothing_before():
    # the budget event is evaluated at step ends only: with it, DOP853 takes the very same
    # steps (bit-identical states) and stops at the end of the n-th one
    def f(t, y):
        return np.array([y[1], -y[0] - 0.1 * y[1] * y[0] ** 2])

    ref = solve_ivp(f, (0.0, 20.0), [1.0, 0.0], method="DOP853", rtol=1e-10, atol=1e-12)
    n = 7
    assert len(ref.t) > n + 5
    got = solve_ivp(f, (0.0, 20.0), [1.0, 0.0], method="DOP853", rtol=1e-10, atol=1e-12,
                    events=[_StepBudget(n)])
    assert got.status == 1
    assert np.array_equal(got.t[:n + 1], ref.t[:n + 1])
    assert np.array_equal(got.y[:, :n + 1], ref.y[:, :n + 1])
    assert got.t_events[0][0] == ref.t[n]
    assert got.t[-1] == ref.t[n]
    free = solve_ivp(f, (0.0, 20.0), [1.0, 0.0], method="DOP853", rtol=1e-10, atol=1e-12,
                     events=[_StepBudget(10 ** 6)])
    assert free.status == 0 and np.array_equal(free.y, ref.y)


# seed 5, draw 450: a heavy eccentric ball A (1.1 kg) strikes a light ball B (0.1 kg) that
# sticks on the floor; A is left slipping on B.  The old code stopped "inconsistent" at the
# impact instant: a trial stage of DOP853's first step (too long a step) had no solution.
JAM = (True, 0.05464346518820669, 0.05787541383613949, 1.1, 0.1,
       (0.0009174727205144915, 0.001226995002511491, 0.00076575844118136),
       (9.356474312611483e-05, 0.00012513012066738712, 7.80927762142181e-05),
       (0.009736260227913813, -0.01278870638448116, 0.010293105029294168),
       (0.3457055790513516, 0.6191650902258645, 0.19035209154733337, -0.6788875642563521),
       (0.36970394167451937, -0.7339960161267396, -0.5697094380650531), 0.9,
       (0.0690041614309091, 0.11729074240389104, -0.10633460345295233),
       (33.31532151679603, -0.013368173397452665, -1e-05), (0.0, 0.0, -0.0), (0.0, 0.0, 0.0),
       "superball:0.0,-0.5704265035807196", 1.2785627215548745, 0.7701759400306547)


def test_coupled_painleve_jam_is_a_located_stop_after_the_real_trajectory(monkeypatch):
    # with the jam's impact off (engine.JAM_IMPACT; on by default, the next test): the
    # trajectory up to the jam and the located stop there
    import multifric.contact.engine as E
    monkeypatch.setattr(E, "JAM_IMPACT", False)
    sc = _scene(*JAM)
    mu, mu_p = JAM[16], JAM[17]
    res = mf.contact.simulate(sc, GAP / JAM[10] + 0.01)
    pair = sc.body_pairs[0].name
    t_imp = res.events_of("impact", pair)[0].t
    # the run integrates the slip on past the impact (the old stop was at t_imp itself)
    # until the coupled system jams: the slip's normal compliance with B's floor contact
    # held, A_nn - A_no A_oo^-1 A_on, falls to 0 (the slipping row's own A_nn is 12.9 1/kg)
    assert res.status == "painleve", res.message
    assert res.t_final - t_imp > 5e-4                     # measured 1.03e-3 s
    assert f"Painleve case at contact {pair}:" in res.message
    assert "B/s@ground (stick)" in res.message and "t = 0.0053" in res.message
    a_eff = float(res.message.split("A_nn = ")[1].split(" ")[0])
    own = float(res.message.split("own A_nn = ")[1].split(" ")[0])
    # reached to round-off: |A_eff| <= 1e-6 of the row's own (island.JAM_RTOL; measured
    # -1.6e-8 of 12.9, +3.1e-7 since the slip's 60-degree re-aim 1e-6 s before the jam,
    # +6.4e-9 since system.slip_axis)
    assert abs(a_eff) <= 1e-6 * own
    # on the way the forces grow without bound (tau1 ~ 1 / A_eff): dynamic jamming
    sl = res.bb_phase[:, 0] == "slip"
    tau1 = res.bb_tau[sl, 0, 0]
    assert tau1[0] < 2.0 and tau1[-1] > 1e6                # N (measured 0.95 -> 4.4e6)
    assert res.nfev <= 4000                                # measured 1,564
    # Coulomb up to the stop: the pair slips with |F_t| = mu tau1, B sticks in its cone
    t = res.bb_tau[sl, 0]
    assert np.allclose(np.hypot(t[:, 1], t[:, 2]), mu * t[:, 0], rtol=1e-9, atol=0)
    kB = res.k("B/s@ground")
    tf = res.tau[sl, kB]
    assert np.all(tf[:, 0] > 0)
    assert np.all(np.hypot(tf[:, 1], tf[:, 2]) <= mu_p * tf[:, 0] * (1 + 1e-12))
    assert res.energy_drift <= 1e-9                        # measured 3.8e-15


def _impact_without_collision_checks(res, mus, t_jam):
    """The jam's tangential impact(s) at ``t_jam``: normal impulses push, friction in its
    cone (mus: contact -> mu), kinetic energy lost, not gained; then Coulomb goes on."""
    tis = res.events_of("tangential impact")
    assert tis and all(e.t == tis[0].t for e in tis)
    # the jam's location is reproducible to round-off on one machine (1e-12 s), but the
    # 0.016 s of stiff island slip before it carry the machine's own round-off (numpy's SIMD
    # and BLAS kernels): heavy-ball draw 82 jams 3.1e-10 s later on an AMD EPYC (AVX2) than
    # on the machine it was measured on; 1e-8 s is 6e-7 of the time
    assert tis[0].t == pytest.approx(t_jam, abs=1e-8)
    for e in tis:
        P = e.info["impulse"]
        assert P[0] > 0.0
        assert math.hypot(P[1], P[2]) <= mus[e.contact] * P[0] * (1 + 1e-9)
        assert e.info["energy_lost"] >= 0.0
        assert e.info["through"] == "stick"
    assert res.status == "completed", res.message
    scale = float(np.max(np.abs(res.E) + res.E_diss))
    assert np.min(np.diff(res.E_diss)) >= -1e-10 * scale
    assert res.energy_drift <= 1e-9
    return tis


def test_a_dynamic_jam_ends_in_an_impact_without_collision():
    # the jam above (the slip's normal force growing as 1 / A_eff, 4.4e6 N at the stop)
    # ends impulsively (Or & Rimon 2012): the inelastic Coulomb impulse of a tangential
    # impact at the located jam, found here by the velocity-level search from sticking,
    # after which the pair sticks and the run goes on to its end (measured: impulses
    # 1.9e-3 and 2.3e-3 N s, 1.4e-5 J lost, 1,643 RHS, drift 3e-14)
    import multifric.contact.engine as E
    sc = _scene(*JAM)
    E.JAM_IMPACT = False
    try:
        stop = mf.contact.simulate(sc, GAP / JAM[10] + 0.01)
    finally:
        E.JAM_IMPACT = True
    assert stop.status == "painleve"
    res = mf.contact.simulate(sc, GAP / JAM[10] + 0.01)
    pair = sc.body_pairs[0].name
    mus = {pair: JAM[16], "B/s@ground": JAM[17]}
    tis = _impact_without_collision_checks(res, mus, stop.t_final)
    assert {e.contact for e in tis} == {pair, "B/s@ground"}
    # the trajectory up to the jam is the stopped run's, to the step
    n = len(stop.t)
    np.testing.assert_array_equal(res.t[:n - 1], stop.t[:n - 1])
    assert any(e.kind == "stick" and e.contact == pair and e.t >= tis[0].t
               for e in res.events)                        # the pair sticks after it
    assert res.nfev <= 4000                                # measured 1,643


def test_a_jam_the_search_leaves_without_impulse_takes_the_sticking_one():
    # heavy-ball draw 82 (ground_pair_search.py --kinds heavy-ball): a 5.83 kg ball slipping
    # on a 0.07 kg ellipsoid whose ground contact sticks jams at t = 0.01595 s; with no
    # contact approaching, the velocity-level search returns the impulse-free answer, so
    # the jam's impulse is the all-sticking one (island.jam_impact), on the pair's cone
    # edge to the jam's location tolerance (measured 5.2e-7 over, clipped; JAM_CONE_RTOL
    # 1e-5): the pair sticks, later slips and lifts off (measured 7,573 RHS, drift 1.1e-11)
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import ground_pair_search as g
    import multifric.contact.island as isl
    sc = g.start(g.heavy_ball_case(82))
    res = mf.contact.simulate(sc, 0.05)
    pair = sc.body_pairs[0].name
    mus = {pair: sc.body_pairs[0].law.mu_s}
    ti = res.events_of("tangential impact")
    assert len(ti) == 1 and ti[0].contact == pair
    assert 0.0 < ti[0].info["cone_excess_clipped"] <= isl.JAM_CONE_RTOL
    _impact_without_collision_checks(res, mus, 0.015951111281355)
    # the impulse is the all-sticking one from the state at the located jam, where the
    # slip's normal force grows as 1 / (t_jam - t): the momentum the force has transferred
    # by then, and so what is left for the impulse, depends on how close to t_jam the
    # location got.  Measured 1.2391 N s / 0.2727 J (7,573 RHS) on the machine of the
    # search, 1.1363 N s (6,265 RHS) on an AMD EPYC with AVX2 kernels, whose jam is
    # located 3.1e-10 s later; both through stick, in the cone, energy lost
    assert 1.0 <= ti[0].info["impulse"][0] <= 1.4
    assert 0.1 <= ti[0].info["energy_lost"] <= 0.4
    kinds = [e.kind for e in res.events if e.contact == pair and e.t > ti[0].t]
    assert "stick" in kinds and "lift-off" in kinds       # sticks, later slips and leaves
    assert res.nfev <= 15000                               # measured 7,573
