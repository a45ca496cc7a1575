"""Properties of short simulations from random valid initial states.

Fewer examples than the solve-level properties (a fifth of the profile's
count, at least 3): each example runs a few simulations of 0.1-0.3 s.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import Phase as HPhase
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import multifric as mf
from multifric.laws import ClassicalKaneLevinson, Continuous, Rolling, TwoPhase
from multifric.laws.base import Phase

from prop_helpers import (bodies, fl, friction, n_sim_examples, omegas, one_body_scene,
                          rotate_about_normal, state, unit_quaternions)


# no shrinking for the simulation properties: a shrink can take minutes; the failing
# example is printed as found.
SIM = settings(max_examples=n_sim_examples(),
               phases=[HPhase.explicit, HPhase.reuse, HPhase.generate])
T = 0.2


def _run(scene, t_end=T, **kw):
    kw.setdefault("rtol", 1e-10)
    kw.setdefault("atol", 1e-12)
    kw.setdefault("output_rate", 500.0)
    return mf.simulate(scene, t_end, **kw)


def _rolling_ratio(res):
    tau = res.tau[:, 0]
    return np.hypot(tau[:, 1], tau[:, 2]) / tau[:, 0]


@st.composite
def rolling_start(draw, kind=None):
    body = draw(bodies(kind))
    q = draw(unit_quaternions())
    w = draw(omegas(body, scale=1.5))
    return body, q, w


def _assume_pressed(body, q, w, velocity=None, phase="stick"):
    """Reject starts whose normal force is not clearly positive (tau1 <= 0 at t = 0 is a
    loss of contact or a Painleve case, tested in tests/test_run_failures.py)."""
    sysm, y = state(one_body_scene(body, Rolling(), q, w, velocity=velocity))
    try:
        _, _, tau = sysm.evaluate(y, [Phase(phase)])
    except mf.SimulationError:
        assume(False)
    assume(tau[0] > 0.05 * body.mass * 9.81)


def _rolling_reference(body, q, w, t_end=T):
    _assume_pressed(body, q, w)
    res = _run(one_body_scene(body, Rolling(), q, w), t_end)
    assume(res.status == "completed")          # contact lost: not a rolling case
    assume(np.all(res.tau[:, 0, 0] > 0.05 * body.mass * 9.81))
    return res


@SIM
@given(data=st.data())
def test_rolling_and_frictionless_conserve_energy(data):
    body, q, w = data.draw(rolling_start())
    res = _rolling_reference(body, q, w)
    # rolling: the contact force does no work; relative drift < 1e-7 at rtol 1e-10
    # (observed ~1e-10; the margin covers 0.2 s of error accumulation).
    assert res.energy_drift < 1e-7
    assert np.max(res.v_slip[:, 0]) <= 1e-9 * (1 + np.linalg.norm(w) * body.support_extent())
    # frictionless (mu_k = 0, continuous law: F_t = 0): energy constant, nothing dissipated.
    vS = float(np.linalg.norm(w)) * body.support_extent() + 0.1
    v23 = [data.draw(fl(-1.0, 1.0)) * vS for _ in range(2)]
    _assume_pressed(body, q, w, (None, *v23), "slip")
    res0 = _run(one_body_scene(body, Continuous(0.0, 1e-5), q, w, velocity=(None, *v23)),
                method="DOP853")
    assume(res0.status == "completed")
    e = res0.energy
    assert np.max(np.abs(e - e[0])) <= 1e-7 * abs(e[0])
    assert np.max(np.abs(res0.E_diss)) <= 1e-12 * abs(e[0])


@SIM
@given(data=st.data())
def test_slipping_energy_balance_and_monotone(data):
    body, q, w = data.draw(rolling_start())
    mu_s, mu_k, eps_v = data.draw(friction())
    mu_k = max(mu_k, 0.05)
    mu_s = max(mu_s, mu_k)
    vS = float(np.linalg.norm(w)) * body.support_extent() + 0.1
    v23 = [data.draw(fl(-1.0, 1.0)) * vS for _ in range(2)]
    law = data.draw(st.sampled_from([TwoPhase(mu_s, mu_k, max(eps_v, 1e-6)),
                                     Continuous(mu_k, 1e-2)]))
    _assume_pressed(body, q, w, (None, *v23), "slip")
    res = _run(one_body_scene(body, law, q, w, velocity=(None, *v23)), method="DOP853")
    assume(res.status in ("completed", "contact lost") and res.t.size > 3)
    E0 = abs(res.energy[0])
    # E + E_diss constant (dissipated work accounted, stick projections included): 1e-7.
    assert res.energy_drift < 1e-7
    # friction never does positive work: E_diss non-decreasing, E non-increasing
    # (sample-to-sample slack 1e-9 E0 for the solver's local error).
    assert np.min(np.diff(res.E_diss)) >= -1e-9 * E0
    assert np.max(np.diff(res.energy)) <= 1e-9 * E0


@SIM
@given(data=st.data())
def test_breakaway_fires_at_cone_crossing_and_no_creep_before(data):
    body, q, w = data.draw(rolling_start("ellipsoid"))
    ref = _rolling_reference(body, q, w)
    r = _rolling_ratio(ref)
    lo, hi = r[0], r.max()
    assume(hi - lo > 0.02 * max(hi, 1e-3) and hi > 1e-3)
    mu_s = lo + 0.5 * (hi - lo)
    mu_k = 0.9 * mu_s
    # Rolling with a finite mu_s only reports the cone exit; TwoPhase must break away there.
    rep = _run(one_body_scene(body, Rolling(mu_s), q, w))
    # check=False: after the breakaway the engine can re-stick at once and then stay stuck
    # outside the cone (the breakaway event is not re-armed after the stick projection);
    # that core bug is pinned by tests/hard/test_hard_cases.py::test_restick_outside_cone.
    tp = _run(one_body_scene(body, TwoPhase(mu_s, mu_k, 1e-5), q, w), check=False)
    exits = [e for e in rep.events if e.kind == "cone_exit"]
    assert exits, "the required friction crosses mu_s tau1 but no cone_exit was reported"
    t_exit = exits[0].t
    brk = [e for e in tp.events if e.kind == "breakaway"]
    assert brk and tp.events[0].kind == "breakaway"
    # same dynamics until then, located to event_tol = 1e-12 s: 1e-9 s covers the bracket
    # and the trajectories' 1e-10 relative difference.
    assert abs(brk[0].t - t_exit) <= 1e-9
    # at the crossing the required friction is exactly mu_s tau1 (1e-6 relative: the
    # bracket width times the ratio's rate).
    sysm, _ = state(one_body_scene(body, Rolling(), q, w))
    _, _, tau = sysm.evaluate(rep.sol(t_exit), [Phase("stick")])
    assert abs(math.hypot(tau[1], tau[2]) / tau[0] - mu_s) <= 1e-6 * mu_s
    # before breakaway: stuck, no creep (|v| at round-off: 1e-10 of the speed scale).
    before = tp.t < brk[0].t
    assert np.all(tp.phase[before, 0] == "stick")
    assert np.max(tp.v_slip[before, 0]) <= 1e-10 * (1 + np.linalg.norm(w) * body.support_extent())
    # and it was inside the cone the whole time before (the first crossing is the one found)
    assert np.all(r[ref.t < t_exit - 1e-9] <= mu_s * (1 + 1e-9))


@SIM
@given(data=st.data())
def test_laws_agree_when_nothing_slips(data):
    body, q, w = data.draw(rolling_start())
    ref = _rolling_reference(body, q, w)
    mu_s = 2.0 * _rolling_ratio(ref).max() + 0.1   # never near the cone
    laws = {"two-phase": TwoPhase(mu_s, 0.8 * mu_s, 1e-5),
            "classical": ClassicalKaneLevinson(mu_s, 0.8 * mu_s)}
    for name, law in laws.items():
        res = _run(one_body_scene(body, law, q, w))
        assert res.status == "completed", name
        assert res.events == [], name
        assert np.all(res.phase[:, 0] == "stick"), name
        # same rows, same solver: the body states agree to 1e-9 of their scale (observed
        # ~1e-14); E_diss is round-off power only (~1e-11 J), compared absolutely.
        scale = np.abs(ref.y[:, :12]).max(axis=0) + 1e-3
        assert np.max(np.abs(res.y[:, :12] - ref.y[:, :12]) / scale) <= 1e-9, name
        assert np.max(np.abs(res.E_diss - ref.E_diss)) <= 1e-9 * abs(ref.energy[0]), name


@SIM
@given(data=st.data())
def test_rotation_about_plane_normal_leaves_scalars_unchanged(data):
    body, q, w = data.draw(rolling_start())
    mu_s, mu_k, eps_v = data.draw(friction())
    mu_k = max(mu_k, 0.05)
    mu_s = max(mu_s, mu_k)
    vS = float(np.linalg.norm(w)) * body.support_extent() + 0.1
    v23 = [data.draw(fl(-0.5, 0.5)) * vS for _ in range(2)]
    psi = data.draw(fl(-math.pi, math.pi))
    law = TwoPhase(mu_s, mu_k, 1e-5)
    _assume_pressed(body, q, w, (None, *v23), "slip")
    sc1 = one_body_scene(body, law, q, w, velocity=(None, *v23))
    _, y1 = state(sc1)
    y2, R = rotate_about_normal(y1, psi)
    sc2 = mf.Scene()
    sc2.add(body, law, quaternion=y2[0:4], omega=y2[4:7], velocity=tuple(y2[7:10]),
            position=tuple(y2[10:12]))
    r1, r2 = _run(sc1, method="DOP853"), _run(sc2, method="DOP853")
    assume(r1.status == "completed")
    assert r2.status == r1.status
    assert [e.kind for e in r2.events] == [e.kind for e in r1.events]
    # event times: solver error control is not rotation invariant (per-component atol), so
    # allow 1e-7 s; scalar outputs 1e-6 relative.
    for a, b in zip(r1.events, r2.events):
        assert abs(a.t - b.t) <= 1e-7
    E = abs(r1.energy[0]) + 1e-9
    assert np.max(np.abs(r2.energy - r1.energy)) <= 1e-6 * E
    assert np.max(np.abs(r2.E_diss - r1.E_diss)) <= 1e-6 * E
    assert np.max(np.abs(r2.delta_deg - r1.delta_deg)) <= 1e-5   # degrees
    # forces are acceleration-level: after a return to sticking at event times that
    # differ by up to 1e-7 s, the two runs' forces differ by that time shift times
    # their rate (observed 2e-5 relative on a slipping sphere), so 1e-4 relative
    F = np.abs(r1.tau).max() + 1e-9
    assert np.max(np.abs(r2.tau[:, 0, 0] - r1.tau[:, 0, 0])) <= 1e-4 * F
    ft1 = np.hypot(r1.tau[:, 0, 1], r1.tau[:, 0, 2])
    ft2 = np.hypot(r2.tau[:, 0, 1], r2.tau[:, 0, 2])
    assert np.max(np.abs(ft2 - ft1)) <= 1e-4 * F
    assert np.max(np.abs(r2.v_slip - r1.v_slip)) <= 1e-6 * vS
    assert np.max(np.abs(r2.u[:, 0, :3] - r1.u[:, 0, :3])) <= 1e-6 * (np.abs(w).max() + 1)
    # the trajectory rotates: mass-centre velocity u4..u6 -> R u
    v1 = r1.u[:, 0, 3:] @ R.T
    assert np.max(np.abs(r2.u[:, 0, 3:] - v1)) <= 1e-6 * vS
