"""Impact laws (issue 10): registry, bouncing ball (Zeno), superball (Garwin) vs closed forms."""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import scenes as cs
from multifric.contact.impacts import IMPACT_LAWS, NewtonCoulomb, Superball, make, set_impact
from multifric.contact.impacts._body import body_Winv, contact_G
from multifric.contact.impacts.core import stronge
from multifric.contact.system import BodyKin, ContactKin
from multifric.errors import ParameterError


# ---------------------------------------------------------------- registry, bad input
def test_registry_and_specs():
    assert set(IMPACT_LAWS) == {"inelastic", "newton", "superball"}
    assert make("newton:0.5").e_n == 0.5
    sb = make("superball:0.8,-0.5")
    assert (sb.e_n, sb.e_t) == (0.8, -0.5)
    assert type(make("inelastic")).__name__ == "InelasticCoulomb"


@pytest.mark.parametrize("spec, word", [("newton:1.5", "e_n"), ("newton:-0.1", "e_n"),
                                        ("superball:1,1.2", "e_t"), ("superball:2,0", "e_n"),
                                        ("newton", "takes 1"), ("bogus:1", "must be one of"),
                                        ("newton:x", "numbers"), ("newton:nan", "e_n")])
def test_bad_coefficients_one_line(spec, word):
    with pytest.raises(ParameterError) as ei:
        make(spec)
    msg = str(ei.value)
    assert word in msg and "\n" not in msg


def test_impact_law_on_a_pair_that_cannot_touch():
    sc = cs.build("bouncing-ball")
    with pytest.raises(ParameterError, match="cannot touch"):
        set_impact(sc, "newton:0.3", plane="wall")


def test_newton_zero_is_todays_inelastic_law_exactly():
    # e_n = 0 delegates to InelasticCoulomb: the hopping sphere's whole run is identical
    a = mf.contact.simulate(cs.build("hopping-sphere"), 0.6)
    b = mf.contact.simulate(cs.build("hopping-sphere"), 0.6, impact_law="newton:0")
    assert [e.kind for e in a.events] == [e.kind for e in b.events]
    assert np.array_equal(a.y, b.y)


def test_stronge_at_zero_restitution_matches_the_inelastic_mode_search():
    # an independent check of the incremental-impulse integration: the eccentric sphere's
    # touch-down (normal-tangential coupling K_nt != 0) with e_n = 0 against the
    # velocity-level mode search of issue 9
    res = mf.contact.simulate(cs.build("hopping-sphere"), 0.6)
    ev = [e for e in res.events if e.kind == "impact"][0]
    i = int(np.searchsorted(res.t, ev.t, side="left"))       # the pre-impact state
    sc = res.scene
    bk = BodyKin(sc, 0, res.y[i])
    ck = ContactKin(sc.pairs[0], bk)
    G = contact_G(ck)
    K = G @ body_Winv(bk) @ G.T
    assert abs(K[0, 1]) > 1e-3 * K[0, 0]                     # really coupled
    P, info = stronge(K, G @ bk.u, 0.0, 0.5, 0.5)
    # 1e-9 relative: the sliding phase is integrated at rtol 1e-13 with an event at v_t = 0
    assert np.allclose(P, ev.info["impulse"], rtol=1e-9, atol=1e-12 * abs(P[0]))


# ---------------------------------------------------------------- bouncing ball
def test_bouncing_ball_apexes_impacts_and_rest():
    sc = cs.build("bouncing-ball")                           # 1 m drop, e_n = 0.5
    res = mf.contact.simulate(sc, sc.t_end)
    assert res.status == "completed"
    cf = cs.bouncing_ball.closed_form(sc.params)
    ap = cs.bouncing_ball.apex_heights(res, sc.params["r"])
    # issue 10: the first 10 apex heights h0 e^(2k) to 1e-9 relative (measured 2.1e-10 at
    # the 10th, 3.8e-6 m high, 8e-16 m: touch-down events located to round-off on an
    # exact ballistic polynomial)
    assert len(ap) >= 10
    for a, c in zip(ap[:10], cf["apex_heights"][:10]):
        assert abs(a - c) <= 1e-9 * c
    imp = res.events_of("impact")
    J = cf["J"]
    assert J == 13                                           # ceil(ln(1e-3/4.43)/ln 0.5)
    assert len(imp) == J + 1                                 # bounded: J bounces + closure
    for e, t, v in zip(imp, cf["impact_times"], cf["approach_speeds"]):
        assert abs(e.t - t) <= 1e-9                          # s
        assert abs(e.info["approach_speed"] - v) <= 1e-9 * v
        assert e.info["impulse"][0] >= 0
    rest = res.events_of("rest")
    assert len(rest) == 1 and rest[0].t == imp[-1].t
    assert rest[0].info["approach_speed"] < sc.params["v_rest"]
    # the last bounce is within the stated bound of the accumulation time
    assert 0 < cf["t_inf"] - rest[0].t <= cf["t_inf_bound"]
    assert res.n_events <= J + 3                             # impacts, rest, stick
    # energy: impact losses are in E_diss (E + E_diss constant), all of M g h0 is lost
    assert res.energy_drift <= 1e-12
    assert res.E_diss[-1] == pytest.approx(sc.params["M"] * 9.81 * 1.0, rel=1e-12)
    x, _, v, _ = res.body_state(0)
    assert abs(x[-1, 0] - sc.params["r"]) <= 1e-12 and abs(v[-1]).max() <= 1e-12


def test_bouncing_ball_elastic_keeps_bouncing_and_energy():
    sc = cs.build("bouncing-ball", e_n=1.0, h0=0.2)
    res = mf.contact.simulate(sc, 2.0)
    cf = cs.bouncing_ball.closed_form(sc.params)
    imp = res.events_of("impact")
    assert len(imp) == 5                                     # t0 = 0.2019, period 0.4038 s
    for e, t in zip(imp, cf["impact_times"]):
        assert abs(e.t - t) <= 1e-9
    assert res.E_diss[-1] == pytest.approx(0.0, abs=1e-12)
    assert res.energy_drift <= 1e-12


# ---------------------------------------------------------------- superball (Garwin)
@pytest.mark.parametrize("kw, branch", [
    ({}, "grip"),                                            # e_t = 1: V+ = (3V + 4Rw)/7
    ({"e_t": 0.0}, "grip"),                                  # leaves rolling
    ({"e_t": 0.0, "grip": 0.0}, "grip"),                     # mu = 0.3 suffices
    ({"e_t": 1.0, "grip": 0.0, "mu_s": 0.1, "mu_k": 0.1, "w": -80.0}, "slide"),
    ({"e_n": 0.7, "e_t": -1.0}, "grip"),                     # e_t = -1: frictionless
    ({"e_n": 0.6, "e_t": 0.5, "V": -0.5, "w": 60.0}, "grip"),
])
def test_superball_post_impact_against_closed_form(kw, branch):
    sc = cs.build("superball", **kw)
    res = mf.contact.simulate(sc, sc.t_end)
    cf = cs.superball.closed_form(sc.params)
    assert cf["branch"] == branch
    U, V, w, ev = cs.superball.post_impact(res)
    # 1e-9 relative (measured <= 5e-15: one algebraic impulse / one exact linear slide)
    assert U == pytest.approx(cf["U+"], rel=1e-9)
    assert V == pytest.approx(cf["V+"], rel=1e-9, abs=1e-12)
    assert w == pytest.approx(cf["w+"], rel=1e-9, abs=1e-12)
    assert ev.info["impulse"][0] > 0
    assert ev.info["energy_lost"] >= -1e-15
    assert res.energy_drift <= 1e-12


def test_superball_elastic_conserves_energy_and_spin_reverses_slip():
    p = cs.build("superball").params
    sc = cs.build("superball")
    res = mf.contact.simulate(sc, sc.t_end)
    U, V, w, ev = cs.superball.post_impact(res)
    c0 = p["V"] - p["R"] * p["w"]
    assert (V - p["R"] * w) == pytest.approx(-c0, rel=1e-12)   # e_t = 1: slip reversed
    assert abs(ev.info["energy_lost"]) <= 1e-15                  # e_n = e_t = 1
    assert res.E_diss[-1] == pytest.approx(0.0, abs=1e-15)


def test_superball_slide_then_stick_ends_rolling():
    # mu too small for the e_t = 1 grip, large enough to stop the slip: Stronge's law
    # sticks part-way, the contact point leaves with zero slip
    sc = cs.build("superball", grip=0.0, mu_s=0.3, mu_k=0.3, w=-20.0)
    res = mf.contact.simulate(sc, sc.t_end)
    assert cs.superball.closed_form(sc.params)["branch"] == "slide-stick"
    U, V, w, ev = cs.superball.post_impact(res)
    assert ev.info["through_detail"] == "slip-stick"
    assert abs(V - sc.params["R"] * w) <= 1e-12                 # rolls off the ground
    Pn, Pt = ev.info["impulse"][:2]
    assert abs(Pt) <= 0.3 * Pn * (1 + 1e-12)
    # momentum: the tangential impulse is the change of M V
    assert Pt == pytest.approx(sc.params["M"] * (V - sc.params["V"]), rel=1e-12)


# ---------------------------------------------------------------- hopping sphere, CLI
def test_hopping_sphere_with_restitution_keeps_the_books():
    # issue 10 scene list: hopping-sphere with restitution (eccentric: K_nt != 0)
    res = mf.contact.simulate(cs.build("hopping-sphere"), 1.0, impact_law="newton:0.5")
    assert res.status == "completed"
    imp = res.events_of("impact")
    assert len(imp) >= 3
    for e in imp:
        Pn, Pt1, Pt2 = e.info["impulse"]
        assert Pn > 0 and math.hypot(Pt1, Pt2) <= 0.5 * Pn * (1 + 1e-9)
        assert e.info["energy_lost"] >= 0
    # E + E_diss constant through every bounce (impact losses in E_diss); 1e-9: the
    # rtol-1e-10 trajectory of the slipping eccentric sphere between bounces
    assert res.energy_drift <= 1e-9


def test_cli_impact_option(capsys):
    from multifric.cli import main
    assert main(["run", "hopping-sphere", "--impact", "newton:0.5", "--t-end", "0.4"]) == 0
    assert "impact" in capsys.readouterr().out
    assert main(["run", "hopping-sphere", "--impact", "newton:1.5"]) == 2
    err = capsys.readouterr().err
    assert "e_n" in err and err.count("\n") == 1
    assert main(["run", "bouncing-ball", "--impact", "newton:0.8"]) == 2   # use --set e_n=
    assert main(["run", "sphere", "--impact", "newton:0.5"]) == 2
    assert main(["run", "bouncing-ball", "--set", "e_n=0.8", "--t-end", "0.5"]) == 0


def test_tripod_landing_flat_three_feet_at_once():
    # issue 10 point 2: several contacts of one body touching down at one instant are solved
    # together (inelastic Coulomb compression + Poisson restitution e_n P_c): dropped flat
    # it must rebound at e_n U without turning, equal impulses M (1 + e_n) U / 3 per foot
    from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
    sc = ContactScene()
    sc.add_plane("ground")
    feet = [SpherePart(0.02, (0.0, 0.2 * math.cos(a), 0.2 * math.sin(a)), mass=0.5, name=f"f{i}")
            for i, a in enumerate((0.3, 0.3 + 2 * math.pi / 3, 0.3 + 4 * math.pi / 3))]
    h = 0.1
    sc.add(CompositeBody(feet, name="tripod"), position=(0.02 + h, 0.0, 0.0),
           law=Coulomb(0.5, 0.5))
    sc.impact_law = NewtonCoulomb(0.5)
    res = mf.contact.simulate(sc, 0.2)
    imp = res.events_of("impact")
    assert len(imp) == 3 and len({e.t for e in imp}) == 1
    U = math.sqrt(2 * 9.81 * h)
    i = int(np.searchsorted(res.t, imp[0].t, side="right")) - 1
    assert res.y[i, 7] == pytest.approx(0.5 * U, rel=1e-9)
    assert np.abs(res.y[i, 10:13]).max() <= 1e-9
    for e in imp:
        assert e.info["simultaneous"] == 3
        assert e.info["impulse"][0] == pytest.approx(1.5 * (1 + 0.5) * U / 3, rel=1e-9)
    assert res.energy_drift <= 1e-12
