"""Contact engine: bad input as one-line ParameterErrors, the CLI hook, the Result."""

import json
import math

import numpy as np
import pytest

import multifric as mf
from multifric.cli import main
from multifric.contact import (CapsulePart, CompositeBody, ContactScene, Coulomb, EllipsoidPart,
                               Plane, SpherePart)
from multifric.errors import ParameterError


def _one_line(excinfo, *words):
    msg = str(excinfo.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


@pytest.mark.parametrize("normal", [(0.0, 0.0, 0.0), (math.nan, 1.0, 0.0), (math.inf, 0, 0)])
def test_bad_plane_normal(normal):
    with pytest.raises(ParameterError) as e:
        Plane("floor", (0, 0, 0), normal)
    _one_line(e, "floor", "normal")


def test_body_inside_surface_named_with_depth_and_project_lifts_it():
    sc = ContactScene()
    sc.add_plane("ground")
    ball = CompositeBody([SpherePart(0.1, name="ball")], mass=1.0, inertia=(4e-3,) * 3,
                         name="marble")
    with pytest.raises(ParameterError) as e:
        sc.add(ball, position=(0.07, 0.0, 0.0))
    _one_line(e, "marble", "ground", "0.03", "project=True")
    assert sc.nb == 0                                  # nothing half-added
    sc.add(ball, position=(0.07, 0.0, 0.0), project=True)
    x = sc.initial_state()[0:3]
    assert x[0] == pytest.approx(0.1, abs=1e-15)       # lifted onto the surface, gap 0
    res = mf.contact.simulate(sc, 0.1)
    assert res.status == "completed" and res.gap[:, 0].max() <= 1e-12


def test_composite_without_parts_and_insane_sizes():
    with pytest.raises(ParameterError) as e:
        CompositeBody([], mass=1.0, inertia=(1, 1, 1), name="ghost")
    _one_line(e, "ghost", "at least one part")
    for bad in (0.0, -1.0, 1e9, math.nan):
        with pytest.raises(ParameterError):
            SpherePart(bad)
    with pytest.raises(ParameterError) as e:
        CompositeBody([SpherePart(0.1)])                 # no masses anywhere
    _one_line(e, "mass")
    with pytest.raises(ParameterError):
        EllipsoidPart((0.1, 0.0, 0.1))
    with pytest.raises(ParameterError):
        CapsulePart((0, 0, 0), (0, 0, 1), -0.1)


def test_law_for_a_pair_that_does_not_exist():
    sc = mf.contact.scenes.build("stool")
    with pytest.raises(ParameterError) as e:
        sc.set_law(Coulomb(0.3), body="stool", feature="foot7", plane="incline")
    _one_line(e, "foot7", "no such contact pair")
    with pytest.raises(ParameterError):
        sc.set_law(Coulomb(0.3), plane="wall")
    assert sc.set_law(Coulomb(0.3), feature="foot0") == 1
    with pytest.raises(ParameterError):
        Coulomb(0.2, 0.3)                                 # mu_k > mu_s


def test_scene_parameters_checked():
    for kw in ({"alpha": math.nan}, {"nope": 1.0}, {"alpha": "x"}):
        with pytest.raises(ParameterError):
            mf.contact.scenes.build("incline-sphere", **kw)
    with pytest.raises(ParameterError):
        mf.contact.simulate(mf.contact.scenes.build("incline-sphere"), -1.0)


def test_cli_run_list_and_errors(tmp_path, capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in ("incline-sphere", "stool", "ladder", "hopping-sphere"):
        assert name in out
    js = tmp_path / "r.json"
    assert main(["run", "incline-sphere", "--set", "alpha=10", "--t-end", "0.5",
                 "--json", str(js)]) == 0
    d = json.loads(js.read_text())
    assert d["status"] == "completed" and d["events"][0]["kind"] == "stick"
    assert d["events"][0]["contact"] == "sphere/ball@incline"
    assert d["events"][0]["surface"] == "incline"
    assert d["outputs"]["distance_rel_err"] <= 1e-6
    assert d["nfev"] > 0 and d["wall_s"] > 0
    capsys.readouterr()
    bad = tmp_path / "bad.json"
    for argv in (["run", "stool", "--set", "nfeet=0", "--json", str(bad)],
                 ["run", "stool", "--law", "rolling"],
                 ["run", "ladder", "--set", "theta0=nan"],
                 ["run", "ladder", "--set", "bogus=1"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("multifric: error:")
    assert not bad.exists()                               # nothing written


def test_scenes_build_hook_and_paper_scenes_untouched():
    sc = mf.scenes.build("ladder", theta0=30.0)
    assert isinstance(sc, ContactScene)
    with pytest.raises(ParameterError):
        mf.scenes.build("ladder", law="rolling")
    assert not isinstance(mf.scenes.build("sphere"), ContactScene)


def test_result_histories_shapes_and_events_named():
    sc = mf.contact.scenes.build("hopping-sphere")
    res = mf.contact.simulate(sc, 0.4)
    n, nc = res.t.size, len(res.contacts)
    assert res.gap.shape == (n, nc) and res.tau.shape == (n, nc, 3)
    assert res.phase.shape == (n, nc) and res.closed.dtype == bool
    assert set(res.phase.ravel()) <= {"open", "stick", "slip"}
    assert np.all(res.tau[~res.closed] == 0)
    assert {e.kind for e in res.events} >= {"lift-off", "impact", "slip", "stick"}
    for e in res.events:
        assert e.contact == "sphere/ball@ground" and e.surface == "ground" and e.body == "sphere"
    s = res.summary()
    assert s["nfev"] == res.nfev and s["steps"] > 0 and s["n_events"] == len(res.events)
    assert "E_diss" in s and "wall_s" in s
    assert "nfev" in res.report()


def test_painleve_rod_is_resolved_by_a_tangential_impact():
    # A thin rod leaning at 45 deg on its lower end, sliding: the normal-acceleration
    # coefficient is (1/m)(1 + 3 cos^2 - 3 mu sin cos) for one sliding direction, so a
    # consistent normal force exists iff mu < (1 + 3 cos^2)/(3 sin cos) = 5/3 at 45 deg.
    # Beyond it the run used to stop "painleve" at t = 0; it now takes the sticking
    # impulse (tests/test_contacts_painleve.py checks its value) and goes on.
    def run(mu, v):
        sc = ContactScene()
        sc.add_plane("ground")
        rod = CompositeBody([CapsulePart((-0.5, 0, 0), (0.5, 0, 0), 0.002, mass=1.0,
                                         name="rod")], name="rod")
        c = math.cos(math.pi / 4)
        C = np.array([[c, -c, 0.0], [c, c, 0.0], [0.0, 0.0, 1.0]])   # b1 at 45 deg
        sc.add(rod, orientation=C, resting_on="ground", velocity=(0.0, v, 0.0),
               law=Coulomb(mu, mu))
        return mf.contact.simulate(sc, 0.01)
    runs = {(mu, v): run(mu, v) for mu in (1.5, 1.9) for v in (-1.0, 1.0)}
    assert all(r.status == "completed" for r in runs.values())
    hit = {key for key, r in runs.items() if r.events_of("tangential impact")}
    assert len(hit) == 1 and next(iter(hit))[0] == 1.9      # one direction, only past 5/3
    ev = runs[next(iter(hit))].events_of("tangential impact")[0]
    assert ev.t == 0.0 and "Painleve" in ev.info["resolves"] and "\n" not in ev.info["resolves"]
