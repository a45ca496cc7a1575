"""Repeated stick-slip converging to Coulomb friction (issue 15).

Reference: the exact-Coulomb event-driven integrator of
:mod:`multifric.benchmarks.coulomb` (no eps; its own phases, events and time
stepping; only the contact kinematics are shared with the engine).  Its
convergence is shown here (tolerance and v_stop), it is checked against the
sphere's closed form, and the laws are compared with it on the rattleback of
Table 1 with low friction (mu_s = 0.25, mu_k = 0.2, and mu_s = mu_k = 0.2).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import multifric as mf
from multifric.benchmarks.coulomb import CoulombReference
from multifric.compare import compare
from multifric.laws import ClassicalKaneLevinson, CoulombTwoPhase, TwoPhase
from multifric.scenes import build, sphere_closed_form


def _scene(mu_s, mu_k, law=None, **kw):
    sc = build("rattleback", law="rolling", mu_s=mu_s, mu_k=mu_k, **kw)
    sc.placements[0].law = law if law is not None else ClassicalKaneLevinson(mu_s, mu_k)
    return sc


@functools.lru_cache(maxsize=None)
def _ref(mu_s, mu_k, t_end, rtol=1e-10, v_stop=1e-9):
    return CoulombReference(_scene(mu_s, mu_k), rtol=rtol, atol=rtol * 1e-2,
                            v_stop=v_stop).run(t_end)


def _run(law, mu_s, mu_k, t_end, rtol=1e-9):
    res = mf.simulate(_scene(mu_s, mu_k, law), t_end, rtol=rtol, atol=rtol)
    assert res.status == "completed"
    return res


def _sticks(res):
    return sum(1 for e in res.events if e.to_phase == "stick" and e.from_phase != "stick")


# ---- the reference itself ---------------------------------------------------------------
def test_coulomb_reference_matches_sphere_closed_form():
    # sec. V: a uniform sphere released slipping rolls from t* on (closed form)
    sc = build("sphere", law="classical")
    cf = sphere_closed_form(sc)
    ref = CoulombReference(sc, rtol=1e-11, atol=1e-13, v_stop=1e-10).run(1.0)
    sticks = [e[0] for e in ref.events if e[2] == "stick"]
    assert ref.status == "completed" and len(sticks) == 1
    # v_stop = 1e-10 m/s at a deceleration mu_k g (1 + M r^2/I) = 10.3 m/s^2: the
    # stop is declared 1e-11 s early; integration error ~1e-11 s
    assert abs(sticks[0] - cf.slip_duration) <= 1e-9
    j = ref.t <= sticks[0]
    assert np.allclose(ref.v_slip[~j], 0.0, atol=1e-9)   # rolls on afterwards


def test_coulomb_reference_converges_in_tolerance_and_v_stop():
    # the low-friction rattleback: six stick-slip cycles in 0.5 s, one in 0.3 s
    a = _ref(0.25, 0.2, 0.5)
    b = _ref(0.25, 0.2, 0.3, rtol=1e-11)
    c = _ref(0.25, 0.2, 0.5, v_stop=1e-8)
    assert a.status == b.status == c.status == "completed"
    assert a.n_sticks == c.n_sticks == 6 and b.n_sticks == 1
    # the error is O(rtol) and O(v_stop / |a|): observed differences < 2e-7 deg
    j = int(np.argmin(np.abs(a.t - 0.3)))
    assert abs(a.q1_deg[j] - b.q1_deg[-1]) <= 1e-5
    assert abs(a.q1_deg[-1] - c.q1_deg[-1]) <= 1e-5
    ta = [e[0] for e in a.events[:len(b.events)]]
    tb = [e[0] for e in b.events]
    assert np.max(np.abs(np.array(ta) - np.array(tb))) <= 1e-6


def test_first_divergence_coulomb_sticks_inside_cone():
    # issue 15: at t ~ 0.2477 s the Coulomb contact sticks with the required force at
    # 0.76 mu_s tau1; the paper's law creeps there (slip speed bottoming out at
    # ~18.5 eps_v) and does not stick; the new law and the classical law stick.
    ref = _ref(0.25, 0.2, 0.5)
    i = [n for n, e in enumerate(ref.events) if e[2] == "stick"][0]
    t_st = ref.events[i][0]
    assert 0.2475 < t_st < 0.2479
    ratio = CoulombReference(_scene(0.25, 0.2)).stick_ratio(ref.event_y[i])
    assert 0.74 < ratio < 0.78
    for law in (CoulombTwoPhase(0.25, 0.2, 1e-5), ClassicalKaneLevinson(0.25, 0.2, 1e-5, 2e-5)):
        res = _run(law, 0.25, 0.2, 0.3)
        st = [e.t for e in res.events if e.to_phase == "stick" and e.from_phase != "stick"]
        assert st and abs(st[0] - t_st) <= 1e-4   # O(eps / |a|) early, a ~ 1 m/s^2
    paper = mf.simulate(_scene(0.25, 0.2, TwoPhase(0.25, 0.2, 1e-5)), 0.3, rtol=1e-9, atol=1e-9,
                        t_eval=np.linspace(0.0, 0.3, 3001))
    assert not any(e.to_phase == "stick" and abs(e.t - t_st) < 1e-3 for e in paper.events)
    vs = paper.v_slip[(paper.t > 0.245) & (paper.t < 0.25), 0]
    assert vs.min() > 5e-5       # creeping, not stopping (issue: 1.85e-4 m/s)


@pytest.mark.parametrize("mu_s,mu_k,t_end", [(0.25, 0.2, 0.5), (0.2, 0.2, 0.3)])
def test_new_law_agrees_with_coulomb_short(mu_s, mu_k, t_end):
    # default-tier guard against creep: 6 cycles in 0.5 s at mu_s > mu_k; mu_s = mu_k
    ref = _ref(mu_s, mu_k, t_end)
    assert ref.n_sticks >= 1
    for law in (CoulombTwoPhase(mu_s, mu_k, 1e-5), CoulombTwoPhase(mu_s, mu_k, 1e-6),
                ClassicalKaneLevinson(mu_s, mu_k, 1e-6, 2e-6)):
        res = _run(law, mu_s, mu_k, t_end)
        assert _sticks(res) == ref.n_sticks
        # observed <= 2e-6 deg; 1e-4 deg leaves room for the O(eps) switch offsets
        assert abs(res.q1_deg[-1] - ref.q1_deg[-1]) <= 1e-4, law


def test_compare_prints_coulomb_reference_and_errors():
    recs = compare("rattleback", laws=["coulomb-two-phase:1e-6", "two-phase:1e-5",
                                       "classical:1e-5:eps_t=1e-6"],
                   reference="coulomb", t_end=0.5, rtol=1e-9, atol=1e-9, mu_s=0.25, mu_k=0.2)
    assert recs[0]["reference"] and recs[0]["law"] == "coulomb"
    assert abs(recs[0]["value"] - _ref(0.25, 0.2, 0.5).q1_deg[-1]) <= 1e-9  # same run
    assert abs(recs[1]["error"]) <= 1e-4          # the new law
    assert abs(recs[2]["error"]) >= 0.1           # the paper's law creeps (observed -0.24 deg)
    assert recs[1]["n_sticks"] == recs[0]["n_sticks"] == 6
    # the classical law with the following transition, from a spec (eps2 = 2 eps1)
    assert recs[3]["params"]["eps_t"] == 1e-6 and recs[3]["params"]["eps2"] == 2e-5
    assert abs(recs[3]["error"]) <= 1e-4 and recs[3]["n_sticks"] == 6


# ---- the classical law's transition at a grazing breakaway (mu_s = mu_k) ---------------
def _classical_err(e1, e2, eps_t=None, t_end=0.3):
    ref = _ref(0.2, 0.2, t_end)
    res = _run(ClassicalKaneLevinson(0.2, 0.2, e1, e2, eps_t=eps_t), 0.2, 0.2, t_end,
               rtol=1e-10)
    assert _sticks(res) == ref.n_sticks
    return res.q1_deg[-1] - ref.q1_deg[-1]


def test_classical_fixed_v0_error_is_O_eps2_and_eps_t_removes_it():
    # Diagnosis of the classical law's miss at mu_s = mu_k (issue 15): Ref. 6's
    # transition keeps eq. 49's fixed v0 up to eps2 while the slip grows along another
    # direction (the contact's inverse mass is anisotropic), and at a grazing breakaway
    # the transition lasts ~ sqrt(eps2 / jerk).  The error is O(eps2), independent of
    # eps1.  eps2 is amplified here (1e-4, 2e-4) so that 0.3 s shows it above the
    # integration error (~1e-6 deg).
    a = _classical_err(1e-5, 1e-4)
    b = _classical_err(1e-5, 2e-4)
    c = _classical_err(1e-6, 1e-4)
    assert abs(a) >= 1e-4                     # observed -3.31e-4 deg
    assert 1.8 <= b / a <= 2.6                # ~ linear in eps2 (observed 2.26)
    assert abs(c / a - 1.0) <= 0.02           # not eps1 (observed 0.1 %)
    # the transition friction following the slip (eps_t = 1e-6 m/s): observed -2.4e-6 deg
    d = _classical_err(1e-5, 2e-4, eps_t=1e-6)
    assert abs(d) <= 0.05 * abs(b)


# ---- the acceptance runs (5 s) ----------------------------------------------------------
# "classical" is Ref. 6's law (fixed v0 in the transition, eps2 = 2 eps1); "classical-t"
# the same law with eps_t = eps1/10 (the transition friction follows the slip).  The full
# table (q1, error, sticks, nfev for every cell and the paper's law) is
# benchmarks/stickslip_table.py.
_SLOW_CASES = [(law, eps, rtol) for law in ("coulomb-two-phase", "classical-t", "classical")
               for eps in (1e-5, 1e-6, 1e-7) for rtol in (1e-9, 1e-10)]
# measured q1(5 s) errors of Ref. 6's fixed-v0 classical law against the Coulomb
# reference (127.703461 deg at mu_s = mu_k = 0.2): -0.0238 deg at eps1 = 1e-5 (the O(eps2)
# transition error above: -1350 deg/(m/s) x eps2), -0.0022 / +0.0007 at 1e-6 / 1e-7.
# With eps_t = eps1/10: -0.0032 deg at eps1 = 1e-5, <= 3e-5 deg at 1e-6 and 1e-7.
_XFAIL = {("classical", 1e-5, 0.2)}


def _law(name, mu_s, mu_k, eps):
    if name == "classical":
        return ClassicalKaneLevinson(mu_s, mu_k, eps, 2 * eps)
    if name == "classical-t":
        return ClassicalKaneLevinson(mu_s, mu_k, eps, 2 * eps, eps_t=eps / 10)
    return CoulombTwoPhase(mu_s, mu_k, eps)


@pytest.mark.slow
@pytest.mark.parametrize("mu_s,mu_k", [(0.25, 0.2), (0.2, 0.2)])
@pytest.mark.parametrize("name,eps,rtol", _SLOW_CASES)
def test_laws_converge_to_coulomb_5s(mu_s, mu_k, name, eps, rtol, request):
    if (name, eps, mu_s) in _XFAIL:
        request.applymarker(pytest.mark.xfail(strict=True, reason="Ref. 6's fixed v0, eps1="
                                              "1e-5 at mu_s = mu_k: -0.024 deg (see _XFAIL)"))
    ref = _ref(mu_s, mu_k, 5.0)
    assert ref.status == "completed"
    res = _run(_law(name, mu_s, mu_k, eps), mu_s, mu_k, 5.0, rtol=rtol)
    assert _sticks(res) == ref.n_sticks          # same number of stick-slip cycles
    assert abs(res.q1_deg[-1] - ref.q1_deg[-1]) <= 0.005   # issue 15's target, deg


@pytest.mark.slow
@pytest.mark.parametrize("mu_s,mu_k", [(0.25, 0.2), (0.2, 0.2)])
def test_new_law_cheaper_than_paper_law_5s(mu_s, mu_k):
    new = _run(CoulombTwoPhase(mu_s, mu_k, 1e-6), mu_s, mu_k, 5.0)
    paper = _run(TwoPhase(mu_s, mu_k, 1e-6), mu_s, mu_k, 5.0)
    # observed 69,818 vs 1,330,160 (mu_s = 0.25) and 290,527 vs 4,184,870 (mu_s = mu_k)
    assert new.nfev < paper.nfev / 5
    ref = _ref(mu_s, mu_k, 5.0)
    # the paper's law creeps: observed -12.9 deg (mu_s = 0.25), -0.20 deg (mu_s = mu_k)
    assert abs(paper.q1_deg[-1] - ref.q1_deg[-1]) > (5.0 if mu_s > mu_k else 0.1)


# ---- property ---------------------------------------------------------------------------
@settings(max_examples=3, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(mu_s=st.floats(0.15, 0.3), ratio=st.sampled_from([1.0, 0.95, 0.8, 0.7]),
       u1=st.floats(3.0, 6.0), eps=st.sampled_from([1e-5, 1e-6]))
def test_property_laws_agree_with_coulomb(mu_s, ratio, u1, eps):
    mu_k = mu_s * ratio
    t_end = 0.3
    sc = _scene(mu_s, mu_k, u1=u1)
    ref = CoulombReference(sc, rtol=1e-10, atol=1e-12, v_stop=1e-9).run(t_end)
    assert ref.status == "completed"
    for law in (CoulombTwoPhase(mu_s, mu_k, eps), ClassicalKaneLevinson(mu_s, mu_k, eps, 2 * eps),
                ClassicalKaneLevinson(mu_s, mu_k, eps, 2 * eps, eps_t=eps / 10)):
        res = mf.simulate(_scene(mu_s, mu_k, law, u1=u1), t_end, rtol=1e-10, atol=1e-10)
        assert res.status == "completed"
        assert _sticks(res) == ref.n_sticks
        # each switch is O(eps / |a|) s early (|a| >~ 0.5 m/s^2) at spin rates <~ 6 rad/s;
        # observed <~ 1 deg per (m/s) of eps per switch (7e-5 deg for 105 switches at
        # eps = 1e-5, 5 s): 10x that, plus 1e-5 deg of integration error
        tol = 1e-5 + 10.0 * eps * max(1, len(ref.events))
        assert abs(res.q1_deg[-1] - ref.q1_deg[-1]) <= tol, (law, res.q1_deg[-1], ref.q1_deg[-1])


def test_example_script_reports_reference_and_errors():
    import subprocess
    import sys
    from pathlib import Path
    ex = Path(__file__).resolve().parents[1] / "examples" / "stickslip_coulomb.py"
    p = subprocess.run([sys.executable, str(ex), "0.3"], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    rows = {ln[:34].strip(): ln[34:].split() for ln in p.stdout.splitlines()[1:]}
    ref = float(rows["Coulomb (exact reference)"][0])
    assert abs(ref - _ref(0.25, 0.2, 0.3).q1_deg[-1]) <= 1e-6      # the same reference
    assert abs(float(rows["coulomb-two-phase, eps_v=1e-5"][1])) <= 1e-4
    assert abs(float(rows["two-phase (Fig. 4), eps_v=1e-5"][1])) >= 1e-3  # creeps


# ---- shallow crossings (issue 15, item 3) -------------------------------------------------
def _probe_sphere(specs):
    from multifric.laws import Rolling

    class Probe(Rolling):
        name = "probe"

        def events(self, phase):
            return tuple(specs)

        def on_event(self, phase, name, view):
            return phase

    sc = mf.Scene(g=9.81, name="probe")
    sc.add(mf.bodies.Sphere(radius=0.1, mass=1.0), law=Probe(), omega=(0.0, -2.0, 0.0))
    return sc


def test_shallow_crossing_between_samples_is_located():
    # g > 0 only for |t - c| < 1e-3 s, inside one step of up to 0.2 s sampled at 4
    # points: no sample sees it positive; the turn of the samples toward 0 is refined
    from multifric.laws import EventSpec
    c, d = 0.5123, 1e-6
    g = lambda v: d - (v.t - c) ** 2  # noqa: E731
    res = mf.simulate(_probe_sphere([EventSpec("in", g, +1), EventSpec("out", g, -1)]), 1.0,
                      max_step=0.2)
    assert [e.kind for e in res.events] == ["in", "out"]
    assert abs(res.events[0].t - (c - 1e-3)) < 1e-10    # located to event_tol
    assert abs(res.events[1].t - (c + 1e-3)) < 1e-10


def test_near_miss_is_reported():
    # the same dip stopping 1e-6 short of zero: no event, the closest approach reported
    from multifric.laws import EventSpec
    c, d = 0.5123, 1e-6
    g = lambda v: -d - (v.t - c) ** 2  # noqa: E731
    res = mf.simulate(_probe_sphere([EventSpec("in", g, +1)]), 1.0, max_step=0.2)
    assert res.events == []
    t, k, name, val = res.min_event_margin
    assert name == "in" and k == 0
    assert abs(t - c) < 1e-4 and abs(val - d) < 1e-9   # minimum d at c (xatol-limited t)


@pytest.mark.parametrize("ratio, sticks", [(0.25, True), (0.35, False), (0.45, False)])
def test_coulomb_two_phase_resticks_from_its_transition_only_inside_the_kinetic_cone(
        ratio, sticks):
    # CoulombTwoPhase (issue 15): a contact that has broken away (transition) sticks again
    # at |v| < eps_v only if the sticking force lies in the mu_k cone: with mu_k < |F_t| /
    # tau1 < mu_s it must go on slipping (no friction above mu_k tau1 once slipping: the
    # law's Coulomb limit).  A mutation audit took that cone with mu_s unnoticed.  Both the
    # Python event function and its compiled descriptor are checked
    from multifric.laws import CoulombTwoPhase
    from multifric.laws.base import TRANSITION, Phase, cone_margin

    class View:
        speed = 0.0

        @staticmethod
        def stick_tau():
            return [2.0, 2.0 * ratio * 0.6, 2.0 * ratio * 0.8]    # N on (n, t1, t2)
    law = CoulombTwoPhase(0.4, 0.3, eps_v=1e-5)
    spec = {e.name: e for e in law.events(Phase(TRANSITION, (0.0, 1.0, 0.0)))}["stick"]
    assert (spec.fn(View()) > 0) == sticks
    kind, eps, mu = spec.numeric
    assert (kind, eps, mu) == ("stick", 1e-5, 0.3)
    assert min(eps - View.speed, cone_margin(mu, View.stick_tau())) == spec.fn(View())
