"""The contact engine's Python API: bad input is refused in one line naming the parameter,
its value and the rule; good input it used to mishandle works (a new-user review)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.system import Tolerances
from multifric.errors import ParameterError


def ball_scene(**kw):
    sc = ContactScene(**kw)
    sc.add_plane("ground")
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="s")], name="b"),
           position=(0.1, 0, 0), velocity=(0, 0.5, 0), law=Coulomb(0.3))
    return sc


def refused(fn, *words):
    with pytest.raises(ParameterError) as e:
        fn()
    msg = str(e.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg
    return msg


def test_a_plane_added_through_a_placed_body_is_refused():
    sc = ball_scene()
    # the wall at y = 0.05 cuts the ball of radius 0.1 centred at y = 0 by 0.05 m
    refused(lambda: sc.add_plane("wall", point=(0, 0.05, 0), normal=(0, -1, 0)),
            "plane 'wall'", "part 's' of body 'b'", "depth 0.05 m")
    assert [p.name for p in sc.planes] == ["ground"]
    sc.add_plane("wall", point=(0, 0.3, 0), normal=(0, -1, 0))     # clear of it: accepted


def test_the_law_given_to_add_covers_planes_added_later():
    sc = ball_scene()
    sc.add_plane("wall", point=(0, 0.3, 0), normal=(0, -1, 0))
    assert all(p.law.mu_s == 0.3 for p in sc.pairs)            # not the default 0.5
    res = mf.contact.simulate(sc, 0.8)                         # rolls into the wall
    assert res.status == "completed" and res.events_of("impact", "b/s@wall")


def test_a_paper_law_or_a_string_is_refused_by_add():
    sc = ContactScene()
    sc.add_plane("ground")
    body = CompositeBody([SpherePart(0.1, mass=1.0, name="s")], name="b")
    for law in (mf.laws.TwoPhase(mu_s=0.3, mu_k=0.2, eps_v=1e-5), "coulomb"):
        refused(lambda: sc.add(body, position=(0.1, 0, 0), law=law),
                "body 'b' law", "contact.Coulomb")


@pytest.mark.parametrize("g", [math.nan, math.inf, -9.81])
def test_gravity_g_must_be_finite_and_not_negative(g):
    refused(lambda: ContactScene(g=g), "g=")


@pytest.mark.parametrize("tol,words", [
    (Tolerances(gap=-1.0), ("tol.gap", "> 0")),
    (Tolerances(v=math.nan), ("tol.v", "finite")),
    ("x", ("tol=", "Tolerances")),
])
def test_tolerances_are_checked(tol, words):
    refused(lambda: mf.contact.simulate(ball_scene(), 0.1, tol=tol), *words)


@pytest.mark.parametrize("kw,words", [
    ({"method": "RK99"}, ("method='RK99'", "DOP853, RK45")),
    ({"method": "DOP853c"}, ("method='DOP853c'",)),
    ({"max_step": 0.0}, ("max_step=0", "> 0")),
    ({"max_step": math.nan}, ("max_step=nan",)),
    ({"max_events": 0}, ("max_events=0", "integer >= 1")),
    ({"max_events": 2.5}, ("max_events=2.5",)),
    ({"max_events_at_instant": -1}, ("max_events_at_instant=-1",)),
])
def test_solver_options_are_checked(kw, words):
    refused(lambda: mf.contact.simulate(ball_scene(), 0.1, **kw), *words)


def test_numpy_scalars_are_times():
    a = mf.contact.simulate(ball_scene(), np.float32(0.5))
    b = mf.contact.simulate(ball_scene(), 0.5)
    assert a.t_final == b.t_final == 0.5 and a.nfev == b.nfev
    assert mf.contact.simulate(ball_scene(), np.int64(1)).t_final == 1.0
    refused(lambda: mf.contact.simulate(ball_scene(), True), "t_end=True")


def test_result_look_ups_name_what_exists():
    res = mf.contact.simulate(ball_scene(), 0.1)
    refused(lambda: res.k("nope"), "contact='nope'", "b/s@ground")
    refused(lambda: res.body_state("nope"), "body='nope'", "bodies: b")
    for i in (-1, 5):
        refused(lambda: res.body_state(i), f"body={i}", "[0, 0]")
    x, q, v, w = res.body_state(0)
    assert np.allclose(x[0], (0.1, 0, 0))


def test_the_scene_repr_counts_bodies():
    sc = ball_scene()
    assert "1 body," in repr(sc)
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="s")], name="c"), position=(0.1, 1, 0))
    assert "2 bodies," in repr(sc) and "bodys" not in repr(sc)
    assert "0 bodies," in repr(ContactScene())


def test_recording_from_python_checks_its_inputs_first(tmp_path):
    from multifric.contact.recording import record_contact, record_contact_results
    res = mf.contact.simulate(ball_scene(), 0.1)
    refused(lambda: record_contact(res, "/proc/x.rrd"), "path=")
    refused(lambda: record_contact(res, tmp_path), "path=")               # a directory
    refused(lambda: record_contact(res, tmp_path / "a.rrd", rate=1e7), "rate=1e+07", "<= 10000")
    refused(lambda: record_contact_results([res], tmp_path / "a.rrd"), "results='list'", "dict")
    assert not list(tmp_path.iterdir())                                  # nothing half-written
    out = record_contact(res, tmp_path / "a.rrd")
    assert (tmp_path / "a.rrd").stat().st_size > 0 and out.endswith("a.rrd")


def test_parts_composites_planes_and_pairs_are_checked():
    from multifric.contact import Plane, add_body_contact
    refused(lambda: SpherePart([0.1, 0.2]), "radius=[0.1, 0.2]", "single length")
    refused(lambda: CompositeBody(SpherePart(0.1, mass=1.0)), "parts='SpherePart'", "a list")
    refused(lambda: CompositeBody([1, 2]), "parts=['int', 'int']", "must be parts")
    refused(lambda: CompositeBody([SpherePart(0.1, name="s")], mass=1.0, inertia=(1, 1, 1),
                                  com=(0, 0)), "com=(0, 0)", "3-vector")
    n = Plane("p", (0, 0, 0), (1e300, 1e300, 0)).normal      # overflowed to 0 before
    assert np.allclose(n, [2 ** -0.5, 2 ** -0.5, 0]) and np.isclose(np.linalg.norm(n), 1)
    sc = ContactScene()
    sc.add_plane("ground")
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="s")], name="A"), position=(0.1, 0, 0))
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="s"),
                          SpherePart(0.1, mass=1.0, name="t", centre=(0, 0.3, 0))], name="B"),
           position=(0.1, 0.5, 0))
    add_body_contact(sc, "A", "B", part_b="s")
    refused(lambda: add_body_contact(sc, "A", "B", part_b="s"), "declared already")
    refused(lambda: add_body_contact(sc, "B", "A", part_a="s"), "declared already")
    refused(lambda: add_body_contact(sc, "A", "B"), "its parts: s (SpherePart), t (SpherePart)")
    assert len(sc.body_pairs) == 1


def test_reprs_give_units_and_cost():
    res = mf.contact.simulate(ball_scene(), 0.1)
    r = repr(res)
    assert "t=0.1 s" in r and "steps=" in r and "wall=" in r and "nfev=" in r
    assert "np.float64" not in repr(res.events[0]) and isinstance(res.events[0].t, float)


def test_simulate_records_and_reports_progress(tmp_path, capsys):
    """contact.simulate takes record= (checked before the run, written after) and
    progress= as mf.simulate does."""
    refused(lambda: mf.contact.simulate(ball_scene(), 0.1, record="/proc/x.rrd"), "record=")
    refused(lambda: mf.contact.simulate(ball_scene(), 0.1, record=tmp_path / "a.rrd",
                                        record_rate=1e7), "record_rate=")
    assert not list(tmp_path.iterdir())
    res = mf.contact.simulate(ball_scene(), 0.3, record=tmp_path / "a.rrd", progress=True)
    assert res.status == "completed" and (tmp_path / "a.rrd").stat().st_size > 0
    err = capsys.readouterr().err
    assert "done: completed at t=0.3 s" in err and f"nfev={res.nfev}" in err
    plain = mf.contact.simulate(ball_scene(), 0.3)
    assert plain.nfev == res.nfev and np.array_equal(plain.y, res.y)   # same run


def test_events_of_refuses_a_kind_or_contact_that_cannot_occur():
    res = mf.contact.simulate(ball_scene(), 0.1)
    refused(lambda: res.events_of("liftoff"), "kind='liftoff'", "lift-off")
    refused(lambda: res.events_of("stick", "b/s@wall"), "contact='b/s@wall'", "b/s@ground")
    assert res.events_of("lift-off") == [] and res.events_of("slip", "b/s@ground")


def test_the_two_engines_share_resting_on_and_energy():
    """resting_on="ground" with a full position sets its height in the paper engine's
    Scene.add too (it raised "inside surface 'ground'"); ContactResult.energy is E."""
    s = mf.Scene()
    s.add(mf.bodies.Sphere(radius=0.1, mass=1.0), mf.laws.Rolling(), position=(0, 0.2, 0),
          resting_on="ground")
    res = mf.simulate(s, 0.1)
    assert res.status == "completed"
    s2 = mf.Scene()
    refused(lambda: s2.add(mf.bodies.Sphere(radius=0.1, mass=1.0), mf.laws.Rolling(),
                           position=(0, 0.2, 0)), "inside surface 'ground' by depth 0.1 m")
    r = mf.contact.simulate(ball_scene(), 0.1)
    assert r.energy is r.E


def test_rolling_start_sets_the_velocity_of_no_slip():
    """add(resting_on=, rolling=True): the contact point starts at rest, so a spinning
    ellipsoid set down starts rolling (sticking at t = 0, no impact, no energy lost at
    the start) instead of with an impact; checked against v = -omega x r by hand."""
    from multifric.contact import EllipsoidPart

    def egg(rolling):
        sc = ContactScene()
        sc.add_plane("ground")
        th = np.radians(20.0)
        C = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
        body = CompositeBody([EllipsoidPart((0.06, 0.04, 0.03), name="e", mass=0.5)], name="egg")
        sc.add(body, orientation=C, resting_on="ground", omega=(0.0, 0.0, 3.0),
               law=Coulomb(0.8), rolling=rolling)
        return sc
    sc = egg(True)
    res = mf.contact.simulate(sc, 0.2)
    assert res.status == "completed"
    assert not res.events_of("impact") and res.events[0].kind == "stick"
    assert res.events[0].t == 0.0 and res.slip_speed[0, 0] <= 1e-12
    assert res.E_diss[-1] <= 1e-9 and res.energy_drift <= 1e-9   # rolling: no dissipation
    plain = mf.contact.simulate(egg(False), 0.2)
    # without it the contact point rises and lands with an impact (README: 7 ms later,
    # 2.7 mJ lost; measured 6.957 ms, 2.661 mJ)
    imp = plain.events_of("impact")
    assert imp and 6e-3 < imp[0].t < 8e-3
    assert 2.5e-3 < plain.E_diss[-1] < 2.9e-3
    refused(lambda: ContactScene().add(CompositeBody([SpherePart(0.1, mass=1.0, name="s")]),
                                       rolling=True), "rolling=True", "resting_on")


def test_max_nfev_inside_the_first_segment_keeps_its_steps():
    """A four-legged stool 1e-4 deg past its friction angle (mu_s = mu_k = 0.5) creeps off
    at ~1.5e-6 m/s^2; by RK45 (no switch to a stiff method: only DOP853 runs have it) its
    one segment crawls at the stability limit (a slow slip's direction is stiff).
    Stopped inside it by max_nfev, the run keeps the segment's accepted steps (before:
    an empty result, and the scene's outputs raised IndexError): those of a longer run,
    step for step, with the closed-form creep distance."""
    from multifric.contact import scenes
    alpha = math.degrees(math.atan(0.5)) + 1e-4
    sc = scenes.build("stool", alpha=alpha, nfeet=4, mu_s=0.5, mu_k=0.5)
    short = mf.contact.simulate(sc, 2.0, method="RK45", max_nfev=500)
    longer = mf.contact.simulate(sc, 2.0, method="RK45", max_nfev=1000)
    for res, n in ((short, 500), (longer, 1000)):
        assert res.status == "max nfev" and res.nfev == n
        assert "the steps before are kept" in res.message
    n = len(short.t)
    assert n > 20 and short.steps == n - 1                  # measured 64 samples
    assert np.array_equal(short.t, longer.t[:n]) and np.array_equal(short.y, longer.y[:n])
    out = sc.outputs(short)
    # 7.1e-14 m of creep in the first 86 us, measured 2.2e-18 m off (RK45 at atol 1e-12 m
    # on positions ~0.1 m)
    assert abs(out["distance"] - out["distance_exact"]) <= 1e-17 + 1e-5 * out["distance_exact"]
    t = 0.5 * (short.t[10] + short.t[11])     # between two kept steps: linear in between
    assert np.allclose(short.sol(t), 0.5 * (short.y[10] + short.y[11]), rtol=0, atol=1e-15)


def test_max_nfev_bounds_a_run_and_keeps_what_was_finished():
    from multifric.contact import scenes
    sc = scenes.build("hopping-sphere")
    full = mf.contact.simulate(sc, 1.0)
    res = mf.contact.simulate(sc, 1.0, max_nfev=600)
    assert full.status == "completed" and full.nfev > 600
    assert res.status == "max nfev" and res.nfev == 600
    assert "max_nfev=600" in res.message and "\n" not in res.message
    assert 0.0 < res.t_final < 1.0
    # what it kept is the full run's, sample for sample
    n = len(res.t)
    assert n > 0 and np.array_equal(res.t, full.t[:n]) and np.array_equal(res.y, full.y[:n])
    refused(lambda: mf.contact.simulate(sc, 1.0, max_nfev=0), "max_nfev=0")


def test_a_slip_under_infinite_friction_is_refused_in_one_line():
    # Coulomb(inf) (rolling without slipping) on a ball started sliding at 2 m/s: the slip's
    # friction direction times mu = inf made a NaN matrix and numpy's "SVD did not converge"
    # (found by an adversarial review); started rolling, the same law runs
    import multifric as mf
    from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart

    def scene(**kw):
        sc = ContactScene()
        sc.add_plane("ground", (0, 0, 0), (1, 0, 0))
        sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="b")], name="ball"),
               position=(0, 0, 0), resting_on="ground", law=Coulomb(float("inf")), **kw)
        return sc
    with pytest.raises(ParameterError, match=r"ball/b@ground.*slips at 2 m/s with mu = inf"):
        mf.contact.simulate(scene(velocity=(0, 2, 0)), 0.2)
    res = mf.contact.simulate(scene(omega=(0, 0, -20), rolling=True), 0.2)
    assert res.status == "completed"
    np.testing.assert_allclose(res.body_state(0)[2][-1], [0, -2.0, 0], atol=1e-12)
