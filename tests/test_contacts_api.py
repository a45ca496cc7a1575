"""The paper's Python API and the contact engine (issue 9, Interfaces): ``Scene.add`` with a
full pose, ``mf.Scene(planes=...)`` routing to the contact engine, planes/parts/composites in
``mf.bodies``; and the bad-input list through the CLI (one line, exit 2, nothing written)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import multifric as mf
from multifric.cli import main
from multifric.errors import ParameterError


def _law():
    return mf.laws.TwoPhase(mu_s=0.33, mu_k=0.3, eps_v=1e-5)


def test_contact_geometry_reachable_from_mf_bodies():
    from multifric import contact
    for name in ("Plane", "SpherePart", "EllipsoidPart", "CapsulePart", "CompositeBody"):
        assert getattr(mf.bodies, name) is getattr(contact, name)
    with pytest.raises(AttributeError):
        mf.bodies.NoSuchThing  # noqa: B018


def test_paper_scene_add_full_position_rests_on_ground():
    """A 3-vector position whose height is the resting one gives exactly today's scene
    (2-vector call); the height of Sphere(r, h) at the identity pose is r - h (its
    mass centre lies h along -b1 = -n1 from the sphere centre at height r)."""
    top = mf.bodies.Sphere(radius=0.01, h=-0.005, mass=1.0,
                           inertia=np.diag([5e-6, 7e-6, 7e-6]))
    a, b = mf.Scene(), mf.Scene()
    a.add(top, _law(), omega=(43.94, 0.087, 0.0), position=(0.2, -0.1))
    b.add(top, _law(), omega=(43.94, 0.087, 0.0), position=(0.015, 0.2, -0.1))
    np.testing.assert_array_equal(a.initial_state(), b.initial_state())
    c = mf.Scene()
    c.add(top, _law(), omega=(43.94, 0.087, 0.0), position=(0.2, -0.1), resting_on="ground")
    np.testing.assert_array_equal(a.initial_state(), c.initial_state())
    # inside the ground: named body, surface and depth; project=True lifts it
    with pytest.raises(ParameterError) as e:
        mf.Scene().add(top, _law(), position=(0.012, 0.0, 0.0), name="top")
    msg = str(e.value)
    assert "\n" not in msg and "'top'" in msg and "'ground'" in msg and "0.003" in msg
    d = mf.Scene()
    d.add(top, _law(), omega=(43.94, 0.087, 0.0), position=(0.012, 0.2, -0.1), project=True)
    np.testing.assert_array_equal(a.initial_state(), d.initial_state())
    # above the ground: the paper's scene has no flight; the error names the route
    with pytest.raises(ParameterError) as e:
        mf.Scene().add(top, _law(), position=(0.5, 0.0, 0.0))
    assert "mf.Scene(planes=" in str(e.value)
    with pytest.raises(ParameterError) as e:
        mf.Scene().add(top, _law(), resting_on="wall")
    assert "mf.Scene(planes=" in str(e.value)
    with pytest.raises(ParameterError):
        mf.Scene().add(top, _law(), position=(0.0, 0.0, 0.0, 0.0))


def test_scene_with_planes_routes_to_contact_engine_free_fall_closed_form():
    """``mf.Scene(planes=...)`` is a ContactScene; a paper Sphere added 0.4 m above its resting
    height lands at sqrt(2 d / g) (free fall), then rests; the route takes the paper's body
    (a one-part composite with the same mass and inertia)."""
    sc = mf.Scene(planes=[("ground",), mf.bodies.Plane("wall", (0, -1, 0), (0, 1, 0))],
                  name="drop")
    assert isinstance(sc, mf.contact.ContactScene) and [p.name for p in sc.planes] == [
        "ground", "wall"]
    ball = mf.bodies.Sphere(radius=0.1, mass=2.0)
    sc.add(ball, position=(0.5, 0.0, 0.0), law=mf.contact.Coulomb(0.5))
    assert sc.bodies[0].mass == 2.0
    np.testing.assert_allclose(sc.bodies[0].inertia, ball.inertia, rtol=0, atol=0)
    res = mf.contact.simulate(sc, 0.5)
    t_hit = res.events_of("impact")[0].t
    # the touch-down event is located to ~1e-12 s; 1e-9 s is ample
    assert t_hit == pytest.approx(math.sqrt(2 * 0.4 / 9.81), abs=1e-9)
    assert res.events_of("impact")[0].surface == "ground"
    # resting_on a plane of the routed scene, an ellipsoid from the paper's API
    sc2 = mf.Scene(planes=[("floor", (0, 0, 0), (1, 0, 0))])
    sc2.add(mf.bodies.Ellipsoid(0.05, 0.1, 0.2, mass=1.0), resting_on="floor")
    assert sc2.initial_state()[0] == pytest.approx(0.05, abs=1e-15)
    with pytest.raises(ParameterError):
        mf.Scene(planes=[("tilted", (0, 0, 0), (0, 0, 0))])            # zero normal
    with pytest.raises(ParameterError):
        mf.Scene(planes=[("bad", (0, 0, 0), (math.nan, 1, 0))])        # NaN normal
    with pytest.raises(ParameterError):
        mf.Scene(planes=[("ground",)]).add(mf.bodies.Torus(1.0, 0.1), resting_on="ground")


@pytest.mark.parametrize("argv, words", [
    (["run", "incline-sphere", "--set", "alpha=nan"], ("alpha", "finite")),      # NaN normal
    (["run", "incline-sphere", "--set", "r=0"], ("'ball'", "radius")),            # part size
    (["run", "stool", "--set", "rf=1e9"], ("'foot0'", "radius")),                 # absurd size
    (["run", "ladder", "--set", "rho=-1"], ("radius",)),
    (["run", "stool", "--set", "nfeet=0"], ("nfeet",)),                           # no feet
    (["compare", "stool", "--set", "nfeet=0"], ("nfeet",)),
    (["run", "hopping-sphere", "--set", "e=0.2"], ("e=0.2", "0 <= e < r")),      # mass centre outside
])
def test_cli_bad_input_one_line_exit_2_nothing_written(tmp_path, capsys, argv, words):
    js, rrd = tmp_path / "x.json", tmp_path / "x.rrd"
    assert main([*argv, "--json", str(js), "--rrd", str(rrd)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("multifric: error:")
    for w in words:
        assert w in err[0]
    assert list(tmp_path.iterdir()) == []


def test_parts_and_body_pairs_have_readable_reprs():
    # they printed as <multifric.contact.geometry.SpherePart object at 0x...> and a
    # dataclass dump of internal arrays
    from multifric.contact import (CapsulePart, CompositeBody, ContactScene, Coulomb,
                                   EllipsoidPart, SpherePart, TorusPart)
    from multifric.contact.bodycontact import add_body_contact
    assert repr(SpherePart(0.1, (0, 0, 0.2), mass=1, name="a")) == \
        "SpherePart('a', radius=0.1 m, centre=(0, 0, 0.2) m, mass=1 kg)"
    assert repr(EllipsoidPart((0.1, 0.2, 0.3))) == \
        "EllipsoidPart('ellipsoid', axes=(0.1, 0.2, 0.3) m, centre=(0, 0, 0) m)"
    assert repr(CapsulePart((0, 0, 0), (0, 0, 1), 0.05)) == \
        "CapsulePart('capsule', a=(0, 0, 0) m, b=(0, 0, 1) m, radius=0.05 m)"
    assert repr(TorusPart(0.0375, 0.002)).startswith("TorusPart('torus', R=0.0375 m, rho=0.002 m")
    sc = ContactScene()
    sc.add_plane("ground")
    sc.add(CompositeBody([SpherePart(0.1, mass=1)], name="A"), position=(0.1, 0, 0))
    sc.add(CompositeBody([SpherePart(0.1, mass=1)], name="B"), position=(0.3, 0, 0))
    bp = add_body_contact(sc, "A", "B", law=Coulomb(0.3))
    assert repr(bp).startswith("BodyPair('A/sphere~B/sphere', e_n=1, law=Coulomb(mu_s=0.3")
    assert "array" not in repr(bp)


def test_an_impact_law_for_no_pair_names_what_was_given():
    from multifric.contact import scenes as cs
    from multifric.contact.impacts import set_impact
    sc = cs.build("stool")
    with pytest.raises(ParameterError, match=r"^body='nosuch': matches no contact pair"):
        set_impact(sc, "newton:0.5", body="nosuch")
    with pytest.raises(ParameterError, match=r"^body/plane=\('stool', 'wall'\): matches no"):
        set_impact(sc, "newton:0.5", body="stool", plane="wall")


def test_the_contact_results_dense_output_refuses_times_outside_the_run():
    from multifric.contact import scenes as cs
    res = mf.contact.simulate(cs.build("stool"), 0.5)
    j = len(res.t) // 2                          # a stored sample: the dense output there
    np.testing.assert_allclose(res.sol(res.t[j]), res.y[j], rtol=0, atol=1e-12)
    for t in (0.6, -0.1, math.nan):
        with pytest.raises(ParameterError, match=r"^t=.*must lie within the run's span \[0, 0.5\] s"):
            res.sol(t)


def test_the_contact_runs_wall_time_is_the_whole_call_with_its_split(tmp_path):
    # wall_s covers the event loop, the output samples (a force solve per sample) and the
    # recording, as the paper engine's does; before 2026-12-17 it stopped before the samples
    # (7-16 % low) and the recording (a ladder with record=: 0.13 s reported, 1.05 s waited)
    import time
    from multifric.contact import scenes as cs
    sc = cs.build("ladder")
    t0 = time.perf_counter()
    res = mf.contact.simulate(sc, 0.2, record=tmp_path / "ladder.rrd")
    outside = time.perf_counter() - t0
    tm = res.timing
    assert set(tm) == {"integration", "results", "recording", "total"}
    assert all(v > 0 for v in tm.values())
    assert res.wall_s == tm["total"]
    assert tm["total"] == pytest.approx(tm["integration"] + tm["results"] + tm["recording"],
                                        rel=1e-12)
    assert res.wall_s <= outside                      # inside the call, all of it
    assert res.summary()["timing"] == tm
