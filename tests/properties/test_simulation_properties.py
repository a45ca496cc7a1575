"""Properties of short simulations from random valid initial states.

Each property runs ``n_sim_examples()`` examples: 20 under the CI profile (a
fifth of the profile's count, at least 20), each a few simulations of 0.2 s.
Starts are valid by construction, not filtered: quaternions by Shoemake's
method, speeds halved until the body is pressed (``pressed_start``), slip
velocities drawn as slip (``slip_start``).  ``hypothesis.event`` labels say
what each example exercised; ``pytest --hypothesis-show-statistics`` shows them.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import Phase as HPhase
from hypothesis import assume, event, given, settings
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
    kw = dict(kw)
    kw.setdefault("rtol", 1e-10)
    kw.setdefault("atol", 1e-12)
    kw.setdefault("output_rate", 500.0)
    return mf.simulate(scene, t_end, **kw)


def _rolling_ratio(res):
    tau = res.tau[:, 0]
    return np.hypot(tau[:, 1], tau[:, 2]) / tau[:, 0]


def _pressed(body, q, w, v23=None, phase="stick"):
    """Whether the start is clearly pressed: tau1 > 0.05 M g at t = 0 (tau1 <= 0 is a loss
    of contact or a Painleve case, tested in tests/test_run_failures.py)."""
    velocity = None if v23 is None else (None, *v23)
    sysm, y = state(one_body_scene(body, Rolling(), q, w, velocity=velocity))
    try:
        _, _, tau = sysm.evaluate(y, [Phase(phase)])
    except mf.SimulationError:
        return False
    return tau[0] > 0.05 * body.mass * 9.81


def pressed_start(body, q, w, v23=None, phase="stick"):
    """(w, v23) scaled by the largest 2^-k (k <= 12) that makes the start pressed.

    Builds a valid example instead of discarding one: tau1 - M g (...) falls with the
    squared speeds (centripetal terms), so halving them ends on the ground.  Reports
    the halvings needed as a Hypothesis event.
    """
    w = np.asarray(w, float)
    v23 = None if v23 is None else np.asarray(v23, float)
    for k in range(13):
        s = 0.5**k
        wk, vk = s * w, (None if v23 is None else s * v23)
        if _pressed(body, q, wk, vk, phase):
            event(f"start: speeds halved {k} times" if k else "start: as drawn")
            return wk, vk
    assume(False)  # never seen: a start at rest on the plane is pressed
    return None


def slip_start(data, body, q, w, lo=0.05, hi=1.0):
    """Centre velocity (u5, u6) that gives the contact a drawn slip velocity.

    The slip |v| is drawn in [lo, hi] x the speed scale |w| L + 0.1 m/s along a drawn
    direction (v_c is linear in the speeds: v_c = v_cm + w x p), so the start really
    slips instead of sticking at a zero draw.
    """
    vS = float(np.linalg.norm(w)) * body.support_extent() + 0.1
    ang = data.draw(fl(0.0, 2 * math.pi))
    mag = data.draw(fl(lo, hi)) * vS
    sysm, y = state(one_body_scene(body, Rolling(), q, w, velocity=(None, 0.0, 0.0)))
    vc0 = sysm.kinematics(y)[0].v_c
    return [mag * math.cos(ang) - vc0[1], mag * math.sin(ang) - vc0[2]]


@st.composite
def rolling_start(draw, kind=None):
    body = draw(bodies(kind))
    q = draw(unit_quaternions())
    w = draw(omegas(body, scale=1.5))
    w, _ = pressed_start(body, q, w)
    return body, q, w


def _rolling_reference(body, q, w, t_end=T, **kw):
    """A rolling run that stays pressed for t_end, and its start: (res, w).

    When the drawn spin lifts the body off during the run, the spin is halved until it
    does not (at most 6 times; a body rolling slowly enough stays down)."""
    for k in range(7):
        res = _run(one_body_scene(body, Rolling(), q, w), t_end, **kw)
        if res.status == "completed" and np.all(res.tau[:, 0, 0] > 0.05 * body.mass * 9.81):
            event(f"rolling reference: spin halved {k} times" if k else
                  "rolling reference: as drawn")
            return res, w
        w = 0.5 * w
    assume(False)  # not seen in CI
    return None


@SIM
@given(data=st.data())
def test_rolling_and_frictionless_conserve_energy(data):
    body, q, w = data.draw(rolling_start())
    res, w = _rolling_reference(body, q, w)
    # rolling: the contact force does no work; relative drift < 1e-7 at rtol 1e-10
    # (observed ~1e-10; the margin covers 0.2 s of error accumulation).
    assert res.energy_drift < 1e-7
    assert np.max(res.v_slip[:, 0]) <= 1e-9 * (1 + np.linalg.norm(w) * body.support_extent())
    # frictionless (mu_k = 0, continuous law: F_t = 0): energy constant, nothing dissipated.
    vS = float(np.linalg.norm(w)) * body.support_extent() + 0.1
    v23 = [data.draw(fl(-1.0, 1.0)) * vS for _ in range(2)]
    w0, v23 = pressed_start(body, q, w, v23, "slip")
    res0 = _run(one_body_scene(body, Continuous(0.0, 1e-5), q, w0, velocity=(None, *v23)),
                method="DOP853")
    # frictionless, the body may hop off (no friction to hold it): the energy balance
    # holds up to the located lift-off all the same
    event(f"frictionless run: {res0.status}")
    assume(res0.status in ("completed", "contact lost") and res0.t.size > 3)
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
    v23 = slip_start(data, body, q, w)
    law = data.draw(st.sampled_from([TwoPhase(mu_s, mu_k, max(eps_v, 1e-6)),
                                     Continuous(mu_k, 1e-2)]))
    w, v23 = pressed_start(body, q, w, v23, "slip")
    # max_steps: a slip that decays to eps_v and then hovers just above it (the cone
    # forbids sticking) is stiff for the explicit solver -- one such 0.2 s run took
    # 570,000 steps and 40 s; it is cut off (status "max steps") and not counted.
    res = _run(one_body_scene(body, law, q, w, velocity=(None, *v23)), method="DOP853c",
               max_steps=20_000)
    event(f"{type(law).__name__}: {res.status}, {len(res.events)} events")
    assume(res.status in ("completed", "contact lost") and res.t.size > 3)
    E0 = abs(res.energy[0])
    event("effective: slipped and dissipated" if res.v_slip[0, 0] > 0.0 and res.E_diss[-1] > 0.0
          else "no dissipation to check")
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
    # rtol 1e-12: sticking, the slip speed is the integration error of the velocity
    # constraint, ~rtol x the speed scale (measured on a flat ellipsoid spinning at
    # 8.8 rad/s: 1.0e-9 m/s at rtol 1e-10, 1.1e-11 at 1e-12), and the no-creep check
    # below allows 1e-10 of the speed scale
    tol = dict(rtol=1e-12, atol=1e-14)
    ref, w = _rolling_reference(body, q, w, **tol)
    r = _rolling_ratio(ref)
    lo, hi = r[0], r.max()
    # a crossing of mu_s between the start's ratio and the run's maximum: needs the
    # required friction to rise by 2 % (almost every tumbling ellipsoid does)
    event("ratio rises > 2 %" if hi - lo > 0.02 * max(hi, 1e-3) and hi > 1e-3 else
          "ratio flat: no crossing to test")
    assume(hi - lo > 0.02 * max(hi, 1e-3) and hi > 1e-3)
    mu_s = lo + 0.5 * (hi - lo)
    mu_k = 0.9 * mu_s
    # Rolling with a finite mu_s only reports the cone exit; TwoPhase must break away there.
    rep = _run(one_body_scene(body, Rolling(mu_s), q, w), **tol)
    # with the debug checks on (conftest: friction inside its phase's cone at every sample)
    tp = _run(one_body_scene(body, TwoPhase(mu_s, mu_k, 1e-5), q, w), **tol)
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
    # before breakaway: stuck, no creep (|v| at the integration error: 1e-10 of the speed
    # scale at rtol 1e-12).
    before = tp.t < brk[0].t
    assert np.all(tp.phase[before, 0] == "stick")
    assert np.max(tp.v_slip[before, 0]) <= 1e-10 * (1 + np.linalg.norm(w) * body.support_extent())
    # and it was inside the cone the whole time before (the first crossing is the one found)
    assert np.all(r[ref.t < t_exit - 1e-9] <= mu_s * (1 + 1e-9))


@SIM
@given(data=st.data())
def test_laws_agree_when_nothing_slips(data):
    body, q, w = data.draw(rolling_start())
    ref, w = _rolling_reference(body, q, w)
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
    v23 = slip_start(data, body, q, w, 0.0, 0.5)
    psi = data.draw(fl(-math.pi, math.pi))
    law = TwoPhase(mu_s, mu_k, 1e-5)
    w, v23 = pressed_start(body, q, w, v23, "slip")
    vS = float(np.linalg.norm(w)) * body.support_extent() + 0.1   # the start's speed scale
    sc1 = one_body_scene(body, law, q, w, velocity=(None, *v23))
    _, y1 = state(sc1)
    y2, R = rotate_about_normal(y1, psi)
    sc2 = mf.Scene()
    sc2.add(body, law, quaternion=y2[0:4], omega=y2[4:7], velocity=tuple(y2[7:10]),
            position=tuple(y2[10:12]))
    r1, r2 = _run(sc1, method="DOP853c"), _run(sc2, method="DOP853c")
    event(f"run: {r1.status}, {len(r1.events)} events")
    assume(r1.status == "completed")
    assert r2.status == r1.status
    assert [e.kind for e in r2.events] == [e.kind for e in r1.events]
    # event times: solver error control is not rotation invariant (per-component atol), so
    # allow 1e-7 s; scalar outputs 1e-6 relative.  A grazing crossing -- the slip speed
    # hovering just above eps_v and reaching it at a rate of ~1e-6 m/s^2 -- fixes its time
    # only to (velocity error) / (rate).  The velocity error is the two runs' own global
    # integration error, not atol: it is measured as their slip-speed difference at the
    # last common sample before the event (at least atol = 1e-12 m/s), and such an event
    # is allowed 10 times that over the rate on top (measured: 1.0e-6 s at a rate of
    # 1.0e-6 m/s^2, a stick event; 1.9e-7 s at 8.3e-4 m/s^2 after a 0.11 s slip;
    # non-grazing events keep 1e-7 s).  A mislocated event is off by far more.
    for a, b in zip(r1.events, r2.events):
        i = max(int(np.searchsorted(r1.t, a.t)) - 1, 1)
        rate = abs(r1.v_slip[i, a.contact] - r1.v_slip[i - 1, a.contact]) / (r1.t[i] - r1.t[i - 1])
        j = min(i - 1, len(r2.t) - 1)
        dv = max(abs(r1.v_slip[j, a.contact] - r2.v_slip[j, a.contact]), 1e-12)
        assert abs(a.t - b.t) <= 1e-7 + 10 * dv / max(rate, 1e-300)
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
