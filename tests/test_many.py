"""Issue 13 item 6: many runs of one scene in one process (simulate_many,
scenes.Builder) give the results of single simulate calls."""

import json

import numpy as np
import pytest

import multifric as mf
from multifric import scenes

ARRAYS = ["t", "y", "q123_deg", "delta_deg", "u", "x_cm", "x_contact", "tau", "v_slip",
          "energy", "E_diss"]


def _same_run(a, b):
    """Two Results of the same configuration: every sample, count and output equal.

    Exact equality (not a tolerance): the batch runs the same operations on equal
    inputs, so any difference would be a different computation."""
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.phase == b.phase).all()
    assert [e.to_dict() for e in a.events] == [e.to_dict() for e in b.events]
    assert (a.nfev, a.steps, a.n_event_evals, a.status) == (b.nfev, b.steps, b.n_event_evals,
                                                            b.status)
    assert a.max_cone_ratio == b.max_cone_ratio
    assert json.dumps(a.outputs, default=float) == json.dumps(b.outputs, default=float)
    assert a.scene_params == b.scene_params


def test_sphere_batch_equals_single_calls():
    v0s = [2.0, 3.5, 5.0, 8.0]
    many = mf.simulate_many("sphere", [{"u5": v} for v in v0s], t_end=1.0, rtol=1e-10,
                            atol=1e-10)
    assert len(many) == len(v0s)
    for v, r in zip(v0s, many):
        one = mf.simulate(scenes.build("sphere", u5=v), 1.0, rtol=1e-10, atol=1e-10)
        _same_run(r, one)
        # and each run is the physics: the slip duration of the closed form (sec. V)
        # to 0.01 % (the two-phase law at eps_v = 1e-5 is 0.0015 % off, Table 3);
        # at v0 = 8 m/s rolling starts after t_end (t* = 1.03 s): no stick event
        cf = scenes.sphere_closed_form(r.scene_params)
        if cf.slip_duration < 1.0:
            assert r.outputs["slip_duration_error_pct"] < 1e-2
        else:
            assert r.outputs["slip_duration"] is None and not r.events


def test_rattleback_batch_over_physical_and_initial_parameters():
    """Runs differing in a physical parameter (mu_s: another law object) and in the
    initial spin (the same body and law objects) are each the single call."""
    ps = [{"u1": 5.0}, {"u1": -3.0}, {"mu_s": 0.5, "mu_k": 0.4}, {"u1": 4.0, "mu_k": 0.7}]
    many = mf.simulate_many("rattleback", ps, t_end=0.5, law="two-phase", rtol=1e-8, atol=1e-8)
    for p, r in zip(ps, many):
        _same_run(r, mf.simulate(scenes.build("rattleback", law="two-phase", **p), 0.5,
                                 rtol=1e-8, atol=1e-8))


def test_builder_scenes_equal_build_and_share_parts():
    make = scenes.Builder("rattleback", law="rolling")
    a, b, c = make(u1=5.0), make(u1=2.0, q2=1.0), make(mu_s=0.9)
    for sc, ov in ((a, {"u1": 5.0}), (b, {"u1": 2.0, "q2": 1.0}), (c, {"mu_s": 0.9})):
        ref = scenes.build("rattleback", law="rolling", **ov)
        np.testing.assert_array_equal(sc.initial_state(), ref.initial_state())
        assert sc.params == ref.params and sc.g == ref.g and sc.outputs is ref.outputs
        assert repr(sc.placements[0].law) == repr(ref.placements[0].law)
        assert sc.placements[0].velocity_given == ref.placements[0].velocity_given
    # initial-state changes share the body and law; a physical parameter does not
    assert a.placements[0].body is b.placements[0].body
    assert a.placements[0].law is b.placements[0].law
    assert c.placements[0].body is not a.placements[0].body
    # the rolling disk's state follows from its physical parameters: never shared wrongly
    disk = scenes.Builder("rolling-disk")
    d1, d2 = disk(Omega=3.0), disk(Omega=4.0)
    assert d1.params["omega_e"] != d2.params["omega_e"]
    np.testing.assert_array_equal(d2.initial_state(),
                                  scenes.build("rolling-disk", Omega=4.0).initial_state())


def test_keep_summary_is_the_summary():
    s = mf.simulate_many("sphere", [{"u5": 4.0}], keep="summary")[0]
    ref = mf.simulate(scenes.build("sphere", u5=4.0), scenes.SCENES["sphere"].t_end).summary()
    for k in ("wall_s", "timing", "deferred_s"):   # the cost of each call, not a result
        s.pop(k), ref.pop(k)
    assert s == ref


@pytest.mark.parametrize("args,kw,msg", [
    (("nosuch", [{}]), {}, "scene='nosuch': must be one of"),
    (("sphere", [{"u5": float("nan")}]), {}, "params[0]="),
    (("sphere", [{"u5": 1.0}, {"bogus": 1.0}]), {}, "bogus=1: is not a parameter"),
    (("sphere", {"u5": 1.0}), {}, "params="),
    (("sphere", [{}]), {"keep": "all"}, "keep='all'"),
    (("sphere", [{}]), {"t_end": -1.0}, "t_end=-1: must be > 0"),
])
def test_bad_input_is_one_line(args, kw, msg):
    with pytest.raises(mf.ParameterError) as ex:
        mf.simulate_many(*args, **kw)
    text = str(ex.value)
    assert msg in text and "\n" not in text


def test_scene_function():
    f = lambda v0: scenes.build("sphere", u5=v0)   # noqa: E731
    r = mf.simulate_many(f, [{"v0": 3.0}], t_end=1.0)[0]
    _same_run(r, mf.simulate(scenes.build("sphere", u5=3.0), 1.0))
