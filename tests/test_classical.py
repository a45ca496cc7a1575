"""The classical three-phase Kane-Levinson law (issue 3; paper sec. II, Fig. 3).

Acceptance points, with the tolerances the issue states:

* sphere (sec. V): slip duration vs the closed form within 1e-4 % for
  eps1 = 1e-6, eps2 = 2e-6 m/s, contact path within 1e-6 m;
* sleeping top (sec. IV, u2 = 0.087): delta(2 s) vs two-phase at
  eps_v = 1e-7 within 0.5 deg;
* rattleback, mu = 0.8: classical, two-phase and rolling q1(5 s) within 0.01 deg.

Runs use the suite's debug checks (conftest: friction inside mu_s tau1 while
sticking, mu_k tau1 otherwise), except the ``switch_at="steps"`` runs, which
by design hold a phase past its exit condition until the next grid instant.
"""

import math

import pytest

from multifric.errors import ParameterError
from multifric.integrator import simulate
from multifric.laws import REGISTRY, ClassicalKaneLevinson
from multifric.scenes import build, make_law, sphere_closed_form


def switches(res):
    return sum(1 for e in res.events if e.from_phase != e.to_phase)


# ---- parameters -------------------------------------------------------------
def test_registered_and_built_by_make_law():
    assert REGISTRY["classical"] is ClassicalKaneLevinson
    law = make_law("classical", mu_s=0.3, mu_k=0.2, eps_v=1e-5, eps1=1e-6, eps2=3e-6)
    assert law.params() == {"mu_s": 0.3, "mu_k": 0.2, "eps1": 1e-6, "eps2": 3e-6}
    assert law.switch_at == "events"


@pytest.mark.parametrize("kw, name", [
    (dict(mu_s=0.3, mu_k=0.4), "mu_k"),
    (dict(mu_s=-0.1), "mu_s"),
    (dict(mu_s=0.3, mu_k=-0.1), "mu_k"),
    (dict(mu_s=0.3, eps1=0.0), "eps1"),
    (dict(mu_s=0.3, eps1=-1e-6), "eps1"),
    (dict(mu_s=0.3, eps1=2e-6, eps2=2e-6), "eps1"),
    (dict(mu_s=0.3, eps1=3e-6, eps2=2e-6), "eps1"),
    (dict(mu_s=0.3, eps2=float("nan")), "eps2"),
    (dict(mu_s=0.3, switch_at="sometimes"), "switch_at"),
    (dict(mu_s=0.3, switch_at="steps", switch_step=0.0), "switch_step"),
])
def test_invalid_parameters_name_parameter_value_and_rule(kw, name):
    with pytest.raises(ParameterError) as ei:
        ClassicalKaneLevinson(**kw)
    assert ei.value.name == name
    assert str(ei.value).startswith(f"{name}=")
    assert "must" in str(ei.value)


def test_cli_rejects_bad_eps_before_running(capsys):
    from multifric.cli import main
    assert main(["run", "sphere", "--law", "classical", "--eps1", "3e-6", "--eps2", "2e-6"]) == 2
    err = capsys.readouterr().err
    assert "eps1=3e-06" in err and "eps2" in err


# ---- sphere, sec. V ---------------------------------------------------------
def test_sphere_slip_duration_and_path_match_closed_form():
    sc = build("sphere", law="classical", eps1=1e-6, eps2=2e-6)
    res = simulate(sc, 1.0, rtol=1e-10, atol=1e-10)
    assert res.status == "completed"
    out = res.outputs
    # slip -> stick exactly once, no transition (the sphere never breaks away)
    assert [(e.from_phase, e.to_phase) for e in res.events] == [("slip", "stick")]
    assert out["slip_duration_error_pct"] < 1e-4
    assert out["path_max_deviation_m"] < 1e-6
    # The remaining difference is eps1: the law sticks when |v| falls to
    # eps1, and the slip speed falls at mu_k g (1 + M r^2 / I) m/s^2, so it
    # sticks eps1 / that rate early (9.7e-8 s here, 1.16e-5 %).
    cf = sphere_closed_form(sc)
    rate = 0.3 * 9.81 * (1.0 + 1.0 / 0.4)
    early = cf.slip_duration - out["slip_duration"]
    assert early == pytest.approx(1e-6 / rate, rel=1e-3)
    # the stick projection removes the residual slip energy only
    assert res.energy_drift < 1e-8


def test_sphere_eps1_sets_the_error():
    """Error in t* scales with eps1: eps1 = 1e-4 m/s sticks 100x earlier."""
    sc = build("sphere", law="classical", eps1=1e-4, eps2=2e-4)
    res = simulate(sc, 1.0, rtol=1e-10, atol=1e-10)
    rate = 0.3 * 9.81 * 3.5
    cf = sphere_closed_form(sc)
    assert cf.slip_duration - res.outputs["slip_duration"] == pytest.approx(1e-4 / rate, rel=1e-3)


# ---- sleeping top, sec. IV --------------------------------------------------
def test_sleeping_top_delta_matches_two_phase():
    r = {}
    for law, ov in (("classical", {}), ("two-phase", {"eps_v": 1e-7})):
        r[law] = simulate(build("sleeping-top", law=law, **ov), 2.0, rtol=1e-8, atol=1e-8)
        assert r[law].status == "completed"
    dc, d2 = r["classical"].delta_deg[-1, 0], r["two-phase"].delta_deg[-1, 0]
    # measured: 114.8928 vs 114.8986 deg (rtol 1e-8), nfev ~9000 each, 2 switches each
    assert abs(dc - d2) < 0.5
    assert 113.0 < dc < 117.0  # the top turns over (Table 2: 114.59 at eps_v = 1e-7)
    assert [e.to_phase for e in r["classical"].events] == ["transition", "slip"]
    assert switches(r["classical"]) == switches(r["two-phase"]) == 2
    t_break = [res.events[0].t for res in r.values()]
    assert t_break[0] == pytest.approx(t_break[1], abs=1e-6)


# ---- rattleback, mu = 0.8: never slips ---------------------------------------
def test_rattleback_never_slips_same_q1_as_rolling_and_two_phase():
    q1 = {}
    for law in ("classical", "two-phase", "rolling"):
        res = simulate(build("rattleback", law=law), 5.0, rtol=1e-7, atol=1e-7)
        assert res.status == "completed"
        assert switches(res) == 0
        assert set(res.phase[:, 0]) == {"stick"}
        q1[law] = float(res.q1_deg[-1])
    # measured: 157.5726 deg for all three (Table 1 rolling: 157.57)
    assert max(q1.values()) - min(q1.values()) < 0.01
    assert q1["classical"] == pytest.approx(157.57, abs=0.05)


# ---- stick-slip ------------------------------------------------------------
def test_rattleback_low_mu_sticks_and_slips_repeatedly():
    """mu_s = 0.3, mu_k = 0.27: every phase of Fig. 3 occurs, many times."""
    res = simulate(build("rattleback", law="classical", mu_s=0.3, mu_k=0.27), 0.5,
                   rtol=1e-8, atol=1e-8)
    assert res.status == "completed"
    kinds = [(e.from_phase, e.to_phase) for e in res.events]
    # the cycle stick -> transition -> slip -> stick, nothing else
    assert set(kinds) <= {("stick", "transition"), ("transition", "slip"), ("slip", "stick"),
                          ("slip", "transition")}
    assert kinds.count(("stick", "transition")) >= 5
    assert kinds.count(("slip", "stick")) >= 5
    assert switches(res) >= 20  # measured: 30


# ---- switch_at="steps" (Ref. 6) ----------------------------------------------
def _steps_law(scene, h):
    p = scene.params
    return ClassicalKaneLevinson(p["mu_s"], p["mu_k"], p["eps1"], p["eps2"], switch_at="steps",
                                 switch_step=h)


def test_steps_switch_only_on_the_grid_and_result_depends_on_the_step():
    deltas = {}
    for h in (0.01, 0.002):
        sc = build("sleeping-top", law="classical")
        law = _steps_law(sc, h)
        sc.placements[0].law = law
        res = simulate(sc, 2.0, rtol=1e-8, atol=1e-8, max_step=law.max_step_hint, check=False)
        assert res.status == "completed"
        real = [e for e in res.events if e.from_phase != e.to_phase]
        assert [e.to_phase for e in real] == ["transition", "slip"]
        for e in real:  # on the grid, to the event tolerance
            k = round(e.t / h)
            assert abs(e.t - k * h) < 1e-9
        # one check per grid instant
        assert len(res.events) == pytest.approx(2.0 / h, abs=2)
        deltas[h] = float(res.delta_deg[-1, 0])
    ev = simulate(build("sleeping-top", law="classical"), 2.0, rtol=1e-8, atol=1e-8)
    # measured: 114.585 (h = 0.01), 114.499 (h = 0.002), 114.724 (h = 0.001),
    # 114.893 (events): the result depends on where breakaway falls on the grid
    d_ev = float(ev.delta_deg[-1, 0])
    assert abs(deltas[0.01] - deltas[0.002]) > 0.05
    assert min(abs(d - d_ev) for d in deltas.values()) > 0.1
    assert max(abs(d - d_ev) for d in deltas.values()) < 1.0


def test_steps_sphere_sticks_at_first_grid_instant_past_closed_form():
    """h = 0.01 s: the slip phase runs through v = 0 from t* = 0.83514 s (its
    friction chatters, which the adaptive solver pays for in tiny steps) until
    the check at t = 0.84 s finds |v| <= eps1.  The chatter's amplitude grows
    with the solver tolerance, so eps1 = 1e-4 m/s (at eps1 = 1e-6 and rtol
    1e-6 the 0.85 s check still sees |v| > eps1); measured: t = 0.84 s,
    error 0.58 %, ~22,000 nfev against ~700 with located events."""
    sc = build("sphere", law="classical")
    p = sc.params
    law = ClassicalKaneLevinson(p["mu_s"], p["mu_k"], 1e-4, 2e-4, switch_at="steps",
                                switch_step=0.01)
    sc.placements[0].law = law
    res = simulate(sc, 1.0, rtol=1e-6, atol=1e-6, max_step=law.max_step_hint, check=False)
    cf = sphere_closed_form(sc)
    t_stick = res.outputs["slip_duration"]
    assert t_stick == pytest.approx(math.ceil(cf.slip_duration / 0.01) * 0.01, abs=1e-9)
    assert res.outputs["slip_duration_error_pct"] == pytest.approx(0.582, abs=0.001)
    assert res.outputs["path_max_deviation_m"] < 1e-6


def test_compiled_descriptors_agree_with_python_rows():
    """The kernel descriptors (numeric_rows, EventSpec.numeric) and the Python
    rows/events give the same run (top: breakaway, transition, slip)."""
    class PythonOnly(ClassicalKaneLevinson):
        def numeric_rows(self, phase):
            return None

        def events(self, phase):
            from multifric.laws.base import EventSpec
            return tuple(EventSpec(e.name, e.fn, e.direction) for e in super().events(phase))

    out = []
    for cls in (ClassicalKaneLevinson, PythonOnly):
        sc = build("sleeping-top", law="classical")
        sc.placements[0].law = cls(0.01, 0.009, 1e-6, 2e-6)
        res = simulate(sc, 0.5, rtol=1e-8, atol=1e-8)
        assert len(res.events) == 2
        out.append((float(res.delta_deg[-1, 0]), [e.t for e in res.events]))
    assert out[0][0] == pytest.approx(out[1][0], abs=1e-6)
    assert out[0][1] == pytest.approx(out[1][1], abs=1e-9)


def test_slip_to_stick_goes_on_to_transition_when_sticking_is_impossible():
    """|v| <= eps1 with the sticking force outside the cone: item 1 of the
    logic applies at once, v0 opposite that force (eq. 49)."""
    from types import SimpleNamespace

    from multifric.laws.base import Phase

    law = ClassicalKaneLevinson(0.3, 0.27)
    outside = SimpleNamespace(stick_tau=lambda: (1.0, 0.3, -0.4), speed=5e-7)
    inside = SimpleNamespace(stick_tau=lambda: (1.0, 0.1, 0.1), speed=5e-7)
    ph = law.on_event(Phase("slip"), "stick", outside)
    assert ph.name == "transition"
    assert ph.v0 == pytest.approx((0.0, -0.6, 0.8))
    assert law.on_event(Phase("slip"), "stick", inside) == Phase("stick")
    # the same test at a start with |v| <= eps1
    assert law.initial_phase(outside).name == "transition"
    assert law.initial_phase(inside).name == "stick"
    assert law.initial_phase(SimpleNamespace(speed=1e-3)).name == "slip"


@pytest.mark.parametrize("ratio, phase", [(0.35, "stick"), (0.45, "transition")])
def test_a_contact_at_rest_sticks_while_its_force_is_inside_the_static_cone(ratio, phase):
    # Kane & Levinson's start (Ref. 6, Fig. 3): at rest (|v| <= eps1) the contact sticks iff
    # the sticking force lies in the mu_s cone; mu_k < |F_t| / tau1 < mu_s must stick (a
    # mutation audit: the cone taken with mu_k went unnoticed: no scene starts at rest with
    # a tangential load).  A view at rest whose sticking force has |F_t| = ratio tau1
    class View:
        speed = 0.0

        @staticmethod
        def stick_tau():
            return [2.0, 2.0 * ratio * 0.6, 2.0 * ratio * 0.8]    # N on (n, t1, t2)
    law = ClassicalKaneLevinson(0.4, 0.3)
    assert law.initial_phase(View()).name == phase
