"""Body-body impacts (issue 10): billiards and Newton's cradle against closed forms."""

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, SpherePart
from multifric.contact import scenes as cs
from multifric.contact.bodycontact import add_body_contact
from multifric.errors import ParameterError


def test_billiards_head_on_stun_and_follow_to_rolling():
    sc = cs.build("billiards")
    res = mf.contact.simulate(sc, sc.t_end)
    assert res.status == "completed"
    p, cf = sc.params, cs.billiards.closed_form(sc.params)
    hit = res.events_of("impact")
    assert len(hit) == 1 and hit[0].t == pytest.approx(cf["t_hit"], abs=1e-12)
    # just after the impact: the striker stops and keeps its spin, the struck ball slides
    i = int(np.searchsorted(res.t, hit[0].t, side="right")) - 1
    o = 13
    assert abs(res.y[i, 8]) <= 1e-12                                 # striker v = 0
    assert res.y[i, 12] == pytest.approx(cf["w_striker_after"], rel=1e-12)
    assert res.y[i, o + 8] == pytest.approx(cf["v_object_after"], rel=1e-12)
    assert abs(res.y[i, o + 12]) <= 1e-12                            # no spin
    assert hit[0].info["impulse"][0] == pytest.approx(p["M"] * p["V"], rel=1e-12)
    # each ends rolling: 2V/7 and 5V/7, at 2 V/(7 mu_k g) after the hit (1e-9 s; measured 1e-16)
    out = sc.outputs(res)
    assert abs(out["t_roll_striker_err_s"]) <= 1e-9
    assert abs(out["t_roll_object_err_s"]) <= 1e-9
    assert out["v_final_striker_rel_err"] <= 1e-9
    assert out["v_final_object_rel_err"] <= 1e-9
    for name in ("striker", "object"):
        _, _, v, w = res.body_state(name)
        assert v[-1, 1] == pytest.approx(p["R"] * w[-1, 2], rel=1e-12)   # rolling
    assert res.energy_drift <= 1e-12                 # sliding losses counted in E_diss


@pytest.mark.parametrize("n", [3, 5])
@pytest.mark.parametrize("mode", [0, 1])
def test_newtons_cradle_momentum_energy_and_the_two_laws(n, mode):
    sc = cs.build("newtons-cradle", n=n, mode=mode)
    res = mf.contact.simulate(sc, sc.t_end)
    assert res.status == "completed"
    out = sc.outputs(res)
    assert out["momentum_error"] <= 1e-12
    # e_n = 1: energy conserved, never increased (E_diss >= -round-off)
    assert res.energy_drift <= 1e-12 and out["E_diss"] >= -1e-15
    # simultaneous: (2/n - 1) V, 2V/n ...; sequential: 0 ... 0, V
    assert out["speeds_max_err"] <= 1e-12
    imp = res.events_of("impact")
    assert all(e.info["impulse"][0] > 0 for e in imp)


def test_cradle_inelastic_moves_together_and_dissipates():
    sc = cs.build("newtons-cradle", e_n=0.0)
    res = mf.contact.simulate(sc, sc.t_end)
    v = sc.outputs(res)["speeds_after"]
    assert np.allclose(v, [1 / 3] * 3, atol=1e-12)
    assert res.E_diss[-1] == pytest.approx(0.5 * 0.1 * 1.0 * (1 - 1 / 3), rel=1e-12)
    assert res.energy_drift <= 1e-12


def _two_balls(y1):
    sc = ContactScene()
    sc.add_plane("ground")
    for nm, y in (("a", 0.0), ("b", y1)):
        sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="s")], name=nm),
               position=(0.1, y, 0.0))
    return sc


def test_overlapping_bodies_named_with_depth():
    sc = _two_balls(0.15)
    with pytest.raises(ParameterError) as ei:
        add_body_contact(sc, "a", "b")
    msg = str(ei.value)
    assert "'a'" in msg and "'b'" in msg and "0.05" in msg and "\n" not in msg


@pytest.mark.parametrize("args, word", [(("a", "a"), "different"), (("a", "zz"), "no such body"),
                                        (("a", "b", "s", "nope"), "sphere, capsule or ellipsoid part")])
def test_bad_body_pairs(args, word):
    with pytest.raises(ParameterError, match=word):
        add_body_contact(_two_balls(0.5), *args)


def test_bad_pair_restitution():
    with pytest.raises(ParameterError, match="e_n"):
        add_body_contact(_two_balls(0.5), "a", "b", e_n=1.1)


def _free(parts_a, parts_b, pos_b, V, e_n=1.0):
    from multifric.contact import CapsulePart  # noqa: F401
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))      # never touched (a result needs a pair)
    sc.add(CompositeBody(parts_a, name="A"), position=(0.0, 0.0, 0.0), velocity=(0.0, V, 0.0))
    sc.add(CompositeBody(parts_b, name="B"), position=pos_b)
    add_body_contact(sc, "A", "B", e_n=e_n)
    return sc


@pytest.mark.parametrize("kind", ["sphere-capsule", "capsule-capsule"])
@pytest.mark.parametrize("e_n", [1.0, 0.4])
def test_capsule_pairs_off_centre_impact(kind, e_n):
    # A moves along n2 at V and strikes B off B's (or A's) centre by h along a capsule axis:
    # K = 1/mA + 1/mB + h^2/I_tr (the transverse moment of the struck capsule), P = (1+e) V/K
    from multifric.contact import CapsulePart
    V, D, h, r = 1.0, 0.5, 0.07, 0.05
    cap_z = CapsulePart((0, 0, -0.2), (0, 0, 0.2), r, mass=2.0, name="c")
    if kind == "sphere-capsule":
        # the sphere hits the capsule B at h from its centre: B turns
        sc = _free([SpherePart(r, mass=1.0, name="s")], [cap_z], (0.0, D, -h), V, e_n)
        I_tr = sc.bodies[1].inertia[0, 0]
        mA, mB = 1.0, 2.0
    else:
        cap_x = CapsulePart((-0.2, 0, 0), (0.2, 0, 0), r, mass=1.5, name="c")
        sc = _free([cap_z], [cap_x], (0.0, D, h), V, e_n)
        I_tr = sc.bodies[0].inertia[0, 0]
        mA, mB = 2.0, 1.5
    K = 1 / mA + 1 / mB + h * h / I_tr
    P = (1 + e_n) * V / K
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    hit = res.events_of("impact")
    assert len(hit) == 1
    assert hit[0].t == pytest.approx((D - 2 * r) / V, abs=1e-12)
    assert hit[0].info["impulse"][0] == pytest.approx(P, rel=1e-12)
    vA, vB = res.body_state("A")[2][-1], res.body_state("B")[2][-1]
    assert vA[1] == pytest.approx(V - P / mA, rel=1e-12)
    assert vB[1] == pytest.approx(P / mB, rel=1e-12)
    assert mA * vA[1] + mB * vB[1] == pytest.approx(mA * V, rel=1e-12)     # momentum
    wt = res.body_state("B" if kind == "sphere-capsule" else "A")[3][-1]
    assert np.linalg.norm(wt) == pytest.approx(P * h / I_tr, rel=1e-9)     # angular impulse
    if e_n == 1.0:
        assert res.energy_drift <= 1e-12 and abs(res.E_diss[-1]) <= 1e-12
    else:
        assert res.E_diss[-1] > 0 and res.energy_drift <= 1e-12
