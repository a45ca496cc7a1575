"""Event location, restarts and guards of the event-driven integrator."""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.laws import EventSpec, Rolling


class ProbeLaw(Rolling):
    """Rolling contact with extra clock events, to test location and arming."""

    name = "probe"

    def __init__(self, specs):
        super().__init__()
        self._specs = specs

    def events(self, phase):
        return tuple(self._specs)

    def on_event(self, phase, name, view):
        return phase


def rolling_sphere(law, w=(0.0, -2.0, 0.0)):
    sc = mf.Scene(g=9.81, name="probe")
    sc.add(mf.bodies.Sphere(radius=0.1, mass=1.0), law=law, omega=w)
    return sc


def test_every_root_found_once_at_its_time():
    om = 7.0
    spec_up = EventSpec("up", lambda v: math.sin(om * v.t), +1)
    spec_dn = EventSpec("down", lambda v: math.sin(om * v.t), -1)
    res = mf.simulate(rolling_sphere(ProbeLaw([spec_up, spec_dn])), 3.0, rtol=1e-9, atol=1e-9,
                      max_step=0.05)
    # sin(7t) = 0 at t = k pi/7: t = 0 itself is a root at the start and must
    # not fire (it is not a crossing seen from the pre side)
    want = [k * math.pi / om for k in range(1, int(3.0 * om / math.pi) + 1)]
    got = [e.t for e in res.events]
    assert len(got) == len(want)
    kinds = [e.kind for e in res.events]
    assert kinds == ["down" if k % 2 else "up" for k in range(1, len(want) + 1)]
    # located to event_tol = 1e-12 s (relative to max(1, t))
    assert np.max(np.abs(np.array(got) - want)) < 3e-12


def test_two_roots_inside_one_step_are_both_found():
    # g > 0 only on (0.5, 0.5 + w): with max_step 0.2 the window lies inside
    # one step; the interior samples (event_substeps=8) catch it
    w = 0.01
    g = lambda v: -(v.t - 0.5) * (v.t - 0.5 - w)  # noqa: E731
    specs = [EventSpec("in", g, +1), EventSpec("out", g, -1)]
    res = mf.simulate(rolling_sphere(ProbeLaw(specs)), 1.0, max_step=0.2, event_substeps=32)
    assert [e.kind for e in res.events] == ["in", "out"]
    assert abs(res.events[0].t - 0.5) < 1e-11 and abs(res.events[1].t - 0.5 - w) < 1e-11


def test_event_at_restart_is_not_duplicated():
    # two functions with the same root: both fire together at one restart, once
    f = lambda v: v.t - 0.25  # noqa: E731
    specs = [EventSpec("a", f, +1), EventSpec("b", f, +1)]
    res = mf.simulate(rolling_sphere(ProbeLaw(specs)), 0.5)
    assert sorted(e.kind for e in res.events) == ["a", "b"]
    assert all(abs(e.t - 0.25) < 1e-11 for e in res.events)


def test_max_steps_guard_returns_partial_result():
    res = mf.simulate(mf.scenes.build("sleeping-top"), 2.0, max_steps=50)
    assert res.status == "max steps"
    assert res.steps == 50
    assert 0.0 < res.t_final < 2.0
    assert "max_steps=50" in res.message


def test_sphere_spinning_about_vertical_stays_put():
    sc = rolling_sphere(Rolling(), w=(3.0, 0.0, 0.0))
    res = mf.simulate(sc, 2.0)
    assert np.max(np.abs(res.x_contact)) < 1e-12
    assert abs(res.u[-1, 0, 0] - 3.0) < 1e-12


def test_dense_output_matches_samples():
    res = mf.simulate(mf.scenes.build("sphere"), 1.0)
    j = len(res.t) // 3
    assert np.allclose(res.sol(res.t[j]), res.y[j], rtol=0, atol=1e-14)


@pytest.mark.parametrize("t", [6.0, -1.0, math.nan, [0.2, 1.5]])
def test_dense_output_refuses_times_outside_the_run(t):
    # the last step's polynomial extrapolated 5 s gave u1 = 7279 rad/s and |q| = 2.2e8
    res = mf.simulate(mf.scenes.build("sphere"), 1.0)
    with pytest.raises(mf.ParameterError, match=r"^t=.*must lie within the run's span \[0, 1\] s"):
        res.sol(t)
    np.testing.assert_allclose(res.sol([0.0, 1.0]).T, res.y[[0, -1]], rtol=0, atol=1e-14)


def test_result_reports_cost():
    # The cost the compiled DOP853c reports is scipy's DOP853's for the same run:
    # same coefficients and step control, so the same accepted steps (43) and,
    # on the sphere (one event, no Python event functions), the same RHS count
    # (805) -- counted independently, by scipy's own solver object.
    sc = lambda: mf.scenes.build("sphere")  # noqa: E731
    res = mf.simulate(sc(), 1.0, method="DOP853c")
    ref = mf.simulate(sc(), 1.0, method="DOP853")
    assert res.steps == ref.steps
    assert res.nfev == ref.nfev
    assert res.n_events == len(res.events) == len(ref.events) == 1
    s = res.summary()
    assert (s["nfev"], s["steps"], s["n_events"], s["n_event_evals"], s["wall_s"]) == \
        (res.nfev, res.steps, 1, res.n_event_evals, res.wall_s)
    assert f"nfev={res.nfev} steps={res.steps}" in repr(res)


@pytest.mark.parametrize("method", ["RK45", "Radau", "LSODA", "BDF"])
def test_other_methods_agree_on_the_sphere(method):
    res = mf.simulate(mf.scenes.build("sphere", eps_v=1e-5), 1.0, rtol=1e-9, atol=1e-9,
                      method=method)
    # every solver finds the same slip-to-roll time: the law's own error
    # (1.5e-3 %) plus the solver's (loose-ish for BDF/LSODA at 1e-9)
    assert res.outputs["slip_duration_error_pct"] < 0.01


def test_state_names_label_sol():
    # two bodies: 2 x 12 states + one E_diss per contact = 26 entries, each labelled
    sc = mf.Scene(g=9.81)
    sc.add(mf.bodies.Sphere(radius=1.0, mass=1.0), mf.laws.TwoPhase(0.3, 0.3, 1e-5),
           velocity=(0.0, 0.5, 0.0), name="a")
    sc.add(mf.bodies.Sphere(radius=1.0, mass=1.0), mf.laws.TwoPhase(0.3, 0.3, 1e-5),
           velocity=(0.0, 2.0, 0.0), name="b")
    res = mf.simulate(sc, 0.1)
    names = res.state_names
    y0 = res.sol(0.0)
    assert len(names) == y0.size == 26
    assert y0[names.index("b.u5 (m/s)")] == pytest.approx(2.0)
    assert y0[names.index("a.u5 (m/s)")] == pytest.approx(0.5)
    assert names[-2:] == ["E_diss[a contact] (J)", "E_diss[b contact] (J)"]


# ---- method="auto" for tiny eps_v (an adversarial review: runs that never finished) ----
@pytest.mark.parametrize("law, eps_v, method", [
    ("continuous", 1e-3, "DOP853c"), ("continuous", 1e-5, "Radau5c"),
    ("continuous", 1e-7, "Radau5c"), ("continuous", 1e-8, "BDF"), ("continuous", 1e-9, "BDF"),
    ("two-phase", 1e-7, "DOP853c"), ("two-phase", 1e-11, "DOP853c"),
    ("two-phase", 1e-12, "Radau5c")])
def test_auto_picks_a_method_that_finishes(law, eps_v, method):
    from multifric.integrator import choose_method
    assert choose_method(mf.scenes.build("sphere", law=law, eps_v=eps_v), "auto") == method


@pytest.mark.parametrize("law, eps_v", [("two-phase", 1e-12), ("continuous", 1e-9)])
def test_tiny_eps_v_sphere_runs_finish_under_auto(law, eps_v):
    # DOP853c (two-phase 1e-12: 43 million RHS) and Radau5c (continuous 1e-9: 7.9 million)
    # ended "max steps" at the slip-to-roll instant t* = 2 v0 / (7 mu g); now 3,222 and
    # 2,739 RHS.  The two-phase law's slip duration is the closed form's to 1e-8 %
    res = mf.simulate(mf.scenes.build("sphere", law=law, eps_v=eps_v), 1.0, rtol=1e-10,
                      atol=1e-10)
    assert res.status == "completed" and res.nfev < 20_000
    out = res.outputs
    if law == "two-phase":
        assert abs(out["slip_duration_error_pct"]) < 1e-8
    # rolling after t*: the contact path has no drift beyond the integration's (m)
    assert out["path_max_deviation_m"] < 1e-8


@pytest.mark.parametrize("scene", ["sphere", "rattleback"])
@pytest.mark.parametrize("method", ["RK45", "DOP853", "LSODA"])
def test_nfev_equals_an_independent_count_of_the_kernel_calls(monkeypatch, scene, method):
    # Result.nfev against the calls of the compiled right-hand side counted from outside (a
    # mutation audit: nfev - 1 went unnoticed, every other test bounds it or reads it back)
    import multifric.system as S
    calls = [0]
    orig = S._aot.E.rhs

    def counted(*a):
        calls[0] += 1
        return orig(*a)
    monkeypatch.setattr(S._aot.E, "rhs", counted)
    res = mf.simulate(mf.scenes.build(scene), 0.5, method=method)
    assert res.status == "completed" and res.nfev > 100
    assert res.nfev == calls[0]


def test_the_compiled_dop853_counts_as_scipys():
    # DOP853c is scipy's DOP853 step for step (README, Performance): on the sphere, whose
    # events are located on the dense output alike, the same steps and the same nfev
    a = mf.simulate(mf.scenes.build("sphere"), 1.0, method="DOP853")
    b = mf.simulate(mf.scenes.build("sphere"), 1.0, method="DOP853c")
    assert (a.steps, a.nfev) == (b.steps, b.nfev)
