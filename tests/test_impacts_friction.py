"""Frictional body-pair impacts (issue 10, point 4: each pair with its friction and impact law).

Closed forms for two solid balls A (radius Ra, mass ma, I_a = 2/5 ma Ra^2) and B
meeting in free flight, friction mu between them.  The impulse P on A (-P on B) changes
the relative velocity of the contact points by

    dv_c = K_n P_n n + K_t P_t,   K_n = 1/ma + 1/mb,   K_t = K_n + Ra^2/I_a + Rb^2/I_b

(``(r x P) x r = R^2 P_t`` for a lever ``r = -/+ R n``): normal and tangential are
uncoupled, so with approach speed U and pre-impact slip c (tangential, vector):

* normal (every law here): ``P_n = (1 + e_n) U / K_n``;
* newton (Stronge, sliding ``dP_t/dp = -mu c/|c|``): the slip stops at ``p* = |c|/(mu K_t)``;
  ``P_n <= p*`` slides throughout, ``P_t = -mu P_n c/|c|``; else it sticks part-way and
  ends with no slip, ``P_t = -c/K_t``;
* superball (Garwin): the grip ``P_t = -(1 + e_t) c/K_t`` (slip reversed to ``-e_t c``)
  when ``(1 + e_t)|c|/K_t <= mu P_n``; else Stronge's as above.
"""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.bodycontact import add_body_contact
from multifric.rotation import quat_to_C


def _scene(Ra, ma, Rb, mb, V, wA, D, b, law, mu):
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))      # never touched (a result needs a pair)
    sc.add(CompositeBody([SpherePart(Ra, mass=ma, name="s")], name="A"),
           position=(0.0, 0.0, 0.0), velocity=(0.0, V, 0.0), omega=wA)
    sc.add(CompositeBody([SpherePart(Rb, mass=mb, name="s")], name="B"), position=(0.0, D, b))
    add_body_contact(sc, "A", "B", law=Coulomb(mu), impact=law)
    return sc


def _closed_form(Ra, ma, Rb, mb, V, wA, D, b, e_n, e_t, mu):
    """(t_hit, vA+, wA+, vB+, wB+, P world, regime) from the formulas of the module doc."""
    L = Ra + Rb
    yA = D - math.sqrt(L * L - b * b)
    n = np.array([0.0, yA - D, -b]) / L                # B -> A
    z = np.zeros(3)
    return (yA / V, *_pair_closed_form(ma, Ra, mb, Rb, np.array([0.0, V, 0.0]),
                                        np.array(wA, float), z, z, n, e_n, mu, e_t))


CASES = [
    # (label, Ra, ma, Rb, mb, V, wA, b, law, mu)
    ("head-on, slides throughout", 0.05, 0.3, 0.05, 0.3, 1.0, (30.0, 0.0, -20.0), 0.0,
     "newton:0.9", 0.05),
    ("head-on, sticks part-way", 0.05, 0.3, 0.05, 0.3, 1.0, (30.0, 0.0, -20.0), 0.0,
     "newton:0.9", 0.8),
    ("oblique, slides throughout", 0.05, 0.3, 0.04, 0.2, 1.5, (0.0, 40.0, 25.0), 0.03,
     "newton:0.6", 0.03),
    ("oblique, sticks part-way", 0.05, 0.3, 0.04, 0.2, 1.5, (0.0, 40.0, 25.0), 0.03,
     "newton:0.6", 1.5),
    ("oblique superball grip e_t = 0.7", 0.05, 0.3, 0.04, 0.2, 1.5, (10.0, 40.0, 25.0), 0.03,
     "superball:0.8,0.7", 2.0),
    ("head-on superball, no grip: slides", 0.05, 0.3, 0.05, 0.3, 1.0, (30.0, 0.0, -20.0), 0.0,
     "superball:0.8,0.5", 0.05),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_frictional_sphere_sphere_impact_against_the_closed_form(case):
    label, Ra, ma, Rb, mb, V, wA, b, law, mu = case
    D = 0.3
    name, _, args = law.partition(":")
    nums = [float(x) for x in args.split(",")]
    e_n, e_t = nums[0], (nums[1] if name == "superball" else None)
    t_hit, vA, wA1, vB, wB, P, regime = _closed_form(Ra, ma, Rb, mb, V, wA, D, b, e_n, e_t, mu)
    sc = _scene(Ra, ma, Rb, mb, V, wA, D, b, law, mu)
    res = mf.contact.simulate(sc, 0.4)
    assert res.status == "completed"
    hit = res.events_of("impact")
    assert len(hit) == 1
    assert hit[0].t == pytest.approx(t_hit, abs=1e-12)      # event location: measured ~1e-17 s
    assert hit[0].info["through_detail"] == regime
    # post-impact speeds and spins, world frame: 1e-9 relative to the largest component (the
    # event's location error moves the normal by ~1e-12; Stronge's DOP853 slide at rtol 1e-13)
    for body, v_cf, w_cf in (("A", vA, wA1), ("B", vB, wB)):
        _, q, v, wB_ = res.body_state(body)
        w = quat_to_C(q[-1]) @ wB_[-1]
        assert np.max(np.abs(v[-1] - v_cf)) <= 1e-9 * np.max(np.abs(v_cf))
        assert np.max(np.abs(w - w_cf)) <= 1e-9 * np.max(np.abs(w_cf))
    # the logged impulse (n, t1, t2), N s: normal and tangential parts as the closed form
    Pl = np.array(hit[0].info["impulse"])
    assert Pl[0] == pytest.approx(P[0], rel=1e-9)
    assert math.hypot(Pl[1], Pl[2]) == pytest.approx(P[1], rel=1e-9)
    assert math.hypot(Pl[1], Pl[2]) <= mu * Pl[0] * (1 + 1e-12)             # in the cone
    # momentum of the pair: conserved to round-off (no plane contact takes part)
    mom = ma * res.body_state("A")[2][-1] + mb * res.body_state("B")[2][-1]
    assert np.max(np.abs(mom - np.array([0.0, ma * V, 0.0]))) <= 1e-12 * ma * V
    # energy: lost exactly as the closed form says, booked in E_diss; never gained
    T0 = 0.5 * ma * V * V + 0.5 * 0.4 * ma * Ra**2 * float(np.dot(wA, wA))
    T1 = (0.5 * ma * vA @ vA + 0.5 * 0.4 * ma * Ra**2 * wA1 @ wA1
          + 0.5 * mb * vB @ vB + 0.5 * 0.4 * mb * Rb**2 * wB @ wB)
    assert res.E_diss[-1] == pytest.approx(T0 - T1, rel=1e-9, abs=1e-12 * T0)
    assert res.E_diss[-1] >= 0.0 and res.energy_drift <= 1e-12


@pytest.mark.parametrize("e_n, mu", [(1.0, 0.06), (0.5, 0.1)])
def test_billiards_with_ball_ball_friction_throws_the_striker_up(e_n, mu):
    # A rolling striker's front point moves down at V relative to the struck ball, so the
    # ball-ball friction (sliding throughout, mu P_n) lifts the striker off the cloth and
    # presses the struck ball into it: three contacts in one impact (Poisson-Coulomb).
    # Compression: the struck ball's cloth impulse N = mu P_n (its vertical speed -> 0), the
    # cloth friction mu_c N against its slide; the line of centres' relative speed -> 0 gives
    #   P_n = (1 + e_n) M V / (2 - mu mu_c)   (restitution: (1 + e_n) x compression)
    # striker: v = (mu P_n / M, V - P_n / M), R w = V - R^2 mu P_n / I;
    # struck ball: v = (0, (P_n - mu_c mu P_n) / M), w = R (mu_c - 1) mu P_n / I;
    # the striker lands after 2 mu P_n / (M g).
    from multifric.contact import scenes as cs
    sc = cs.build("billiards", e_n=e_n, mu_bb=mu)
    p = sc.params
    M, R, V, mc, g = p["M"], p["R"], p["V"], p["mu_k"], p["g"]
    I = 0.4 * M * R * R
    Pn = (1 + e_n) * M * V / (2 - mu * mc)
    f = mu * Pn
    res = mf.contact.simulate(sc, sc.t_end)
    assert res.status == "completed"
    hit = res.events_of("impact", "striker/ball~object/ball")
    assert len(hit) == 1
    th = hit[0].t
    P = np.array(hit[0].info["impulse"])
    assert P[0] == pytest.approx(Pn, rel=1e-12)                 # round-off of the mode solve
    assert math.hypot(P[1], P[2]) == pytest.approx(f, rel=1e-12)
    imp = hit[0].info["impulses"]
    assert imp["object/ball@cloth"][0] == pytest.approx(f, rel=1e-12)
    assert math.hypot(*imp["object/ball@cloth"][1:]) == pytest.approx(mc * f, rel=1e-12)
    assert imp["striker/ball@cloth"] == [0.0, 0.0, 0.0]          # lifted off: open
    # restitution adds e_n x the pair's compression normal impulse, whose friction (sliding,
    # mu) presses the struck ball into the cloth again; the cloth's (inelastic plane law,
    # Poisson's 0) rises just enough to hold it (impacts.core.restitution_friction), with
    # its own sliding friction, so no inelastic pass follows (until 2026-12-17 a second
    # pass did it): the totals are still (1 + e_n) x compression
    assert hit[0].info["restitution_scale"] == 1.0 and hit[0].info["passes"] == 1
    assert hit[0].info["restitution"] == {"striker/ball~object/ball": "slip",
                                          "object/ball@cloth": "slip",
                                          "striker/ball@cloth": "none"}
    i = int(np.searchsorted(res.t, th, side="right")) - 1
    o = 13
    for got, want in ((res.y[i, 7], f / M), (res.y[i, 8], V - Pn / M),
                      (res.y[i, 12], V / R - R * f / I), (res.y[i, o + 7], 0.0),
                      (res.y[i, o + 8], (Pn - mc * f) / M),
                      (res.y[i, o + 12], R * (mc - 1) * f / I)):
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12 * V / R)
    # the hop: lands after 2 mu P_n/(M g) (event location at rtol 1e-10: 1e-9 s)
    land = res.events_of("impact", "striker/ball@cloth")
    assert land and land[0].t - th == pytest.approx(2 * f / (M * g), abs=1e-9)
    T0 = 0.5 * M * V * V + 0.5 * I * (V / R) ** 2
    T1 = (0.5 * M * ((f / M) ** 2 + (V - Pn / M) ** 2) + 0.5 * I * (V / R - R * f / I) ** 2
          + 0.5 * M * ((Pn - mc * f) / M) ** 2 + 0.5 * I * (R * (mc - 1) * f / I) ** 2)
    assert hit[0].info["energy_lost"] == pytest.approx(T0 - T1, rel=1e-9)
    assert T0 - T1 >= 0 and res.energy_drift <= 1e-12


def test_impact_law_on_a_body_pair_that_cannot_touch_is_one_line():
    from multifric.contact.impacts import set_impact
    from multifric.errors import ParameterError
    sc = _scene(0.05, 0.3, 0.05, 0.3, 1.0, (0.0, 0.0, 0.0), 0.3, 0.0, "newton:1", 0.2)
    sc.add(CompositeBody([SpherePart(0.05, mass=0.3, name="s")], name="C"),
           position=(0.0, 1.0, 0.0))
    assert set_impact(sc, "superball:0.5,0.2", body="B", other="A") == 1
    assert sc.body_pairs[0].impact.spec == "superball:0.5,0.2" and sc.body_pairs[0].e_n == 0.5
    for other in ("C", "nobody"):
        with pytest.raises(ParameterError, match="cannot touch") as ei:
            set_impact(sc, "newton:0.5", body="A", other=other)
        assert "\n" not in str(ei.value) and "A/s~B/s" in str(ei.value)
    with pytest.raises(ParameterError, match="e_t"):
        add_body_contact(sc, "A", "C", impact="superball:1,2")


def test_cli_impact_spec_reaches_the_body_pair(capsys):
    # --impact sets every contact's impact law, body pairs included: billiards with
    # newton:0.5 between the balls gives the struck ball (1 + e) V / 2 (equal masses)
    from multifric.cli import main
    assert main(["run", "billiards", "--impact", "newton:0.5", "--t-end", "0.06"]) == 0
    out = capsys.readouterr().out
    assert "  impulse: 0.1275\n" in out          # (1 + 0.5) M V / 2 with M = 0.17 kg, V = 1 m/s
    from multifric.contact import scenes as cs
    sc = cs.build("billiards")
    res = mf.contact.simulate(sc, 0.06, impact_law="newton:0.5")
    hit = res.events_of("impact")[0]
    assert hit.info["impulse"][0] == pytest.approx(0.17 * 1.5 / 2, rel=1e-12)
    assert main(["run", "billiards", "--impact", "newton:2"]) == 2
    assert main(["run", "billiards", "--set", "e_n=0.5", "--t-end", "0.06"]) == 0


def _pair_closed_form(ma, Ra, mb, Rb, vA, wA, vB, wB, n, e_n, mu, e_t=None):
    """The module doc's closed forms for balls A, B moving (n: B -> A; newton law, or
    superball with ``e_t``): (vA+, wA+, vB+, wB+, (P_n, |P_t|), regime)."""
    rA, rB = -Ra * n, Rb * n
    IA, IB = 0.4 * ma * Ra**2, 0.4 * mb * Rb**2
    vc = (vA + np.cross(wA, rA)) - (vB + np.cross(wB, rB))
    U = -float(n @ vc)
    c = vc - n * (n @ vc)
    Kn = 1 / ma + 1 / mb
    Kt = Kn + Ra**2 / IA + Rb**2 / IB
    Pn = (1 + e_n) * U / Kn
    sc_ = float(np.linalg.norm(c))
    if e_t is not None and (1 + e_t) * sc_ / Kt <= mu * Pn:
        Pt, regime = -(1 + e_t) * c / Kt, "grip"
    elif Pn <= sc_ / (mu * Kt):
        Pt, regime = -mu * Pn * c / sc_, "slip"
    else:
        Pt, regime = -c / Kt, "slip-stick"
    P = Pn * n + Pt
    return (vA + P / ma, wA + np.cross(rA, P) / IA, vB - P / mb, wB - np.cross(rB, P) / IB,
            (Pn, float(np.linalg.norm(Pt))), regime)


@pytest.mark.parametrize("mu", [0.05, 0.8])
def test_sequential_frictional_row_each_pair_with_its_law(mu):
    # bb_mode = "sequential" with friction: a spinning ball A strikes B, which touches C
    # (all free, equal, e_n = 1).  Pair by pair: A-B takes the two-ball closed form (A's
    # normal speed -> 0, B leaves at V spinning from the friction impulse), then B-C the
    # same closed form from B's new state (B's contact point slips at C by its new spin):
    # C leaves at V; no pair approaches after that.
    R, m, V, e_n, D = 0.05, 0.3, 1.0, 1.0, 0.3
    wA = np.array([30.0, 0.0, -20.0])
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))
    sc.add(CompositeBody([SpherePart(R, mass=m, name="s")], name="A"),
           position=(0.0, 0.0, 0.0), velocity=(0.0, V, 0.0), omega=wA)
    sc.add(CompositeBody([SpherePart(R, mass=m, name="s")], name="B"), position=(0.0, D, 0.0))
    sc.add(CompositeBody([SpherePart(R, mass=m, name="s")], name="C"),
           position=(0.0, D + 2 * R, 0.0))
    add_body_contact(sc, "A", "B", law=Coulomb(mu), impact=f"newton:{e_n}")
    add_body_contact(sc, "B", "C", law=Coulomb(mu), impact=f"newton:{e_n}")
    sc.bb_mode = "sequential"
    n = np.array([0.0, -1.0, 0.0])                     # B -> A and C -> B
    z = np.zeros(3)
    vA1, wA1, vB1, wB1, P1, reg1 = _pair_closed_form(m, R, m, R, np.array([0.0, V, 0.0]), wA,
                                                     z, z, n, e_n, mu)
    vB2, wB2, vC2, wC2, P2, reg2 = _pair_closed_form(m, R, m, R, vB1, wB1, z, z, n, e_n, mu)
    res = mf.contact.simulate(sc, 0.3)
    assert res.status == "completed", res.message
    hits = res.events_of("impact")
    assert [h.contact for h in hits] == ["A/s~B/s", "B/s~C/s"]
    assert hits[0].t == hits[1].t == pytest.approx((D - 2 * R) / V, abs=1e-12)
    for h, P, reg in ((hits[0], P1, reg1), (hits[1], P2, reg2)):
        Pl = np.array(h.info["impulse"])
        assert h.info["through_detail"] == reg
        # 1e-9 relative: Stronge's DOP853 slide at rtol 1e-13 (as the two-ball cases above)
        assert Pl[0] == pytest.approx(P[0], rel=1e-9)
        assert math.hypot(Pl[1], Pl[2]) == pytest.approx(P[1], rel=1e-9, abs=1e-12 * m * V)
        assert math.hypot(Pl[1], Pl[2]) <= mu * Pl[0] * (1 + 1e-12)
    for body, v_cf, w_cf in (("A", vA1, wA1), ("B", vB2, wB2), ("C", vC2, wC2)):
        _, q, v, wB_ = res.body_state(body)
        w = quat_to_C(q[-1]) @ wB_[-1]
        assert np.max(np.abs(v[-1] - v_cf)) <= 1e-9 * V
        assert np.max(np.abs(w - w_cf)) <= 1e-9 * V / R
    mom = sum(m * res.body_state(b)[2][-1] for b in "ABC")
    assert np.max(np.abs(mom - np.array([0.0, m * V, 0.0]))) <= 1e-12 * m * V
    assert res.energy_drift <= 1e-12


def test_impact_energy_check_is_on_kinetic_energy():
    """The impact's energy check compares kinetic energy only: a gain of 1e-8 of T is
    caught even in a scene far above its height datum (total energy ~1e4 T there, which
    the former total-energy check with a 1 J floor let through), and a loss is returned
    as the E_diss increment."""
    from multifric.contact import scenes as cs
    from multifric.contact.bodycontact import _impact_loss
    from multifric.contact.engine import kinetic_energy, energy
    from multifric.contact.world import BODY_STATES
    from multifric.errors import SimulationError
    sc = cs.build("billiards")
    y0 = np.zeros(BODY_STATES * len(sc.bodies) + 1)
    for b in range(len(sc.bodies)):
        o = BODY_STATES * b
        y0[o + 0] = 100.0                 # 100 m up along -gravity (x; the datum is arbitrary)
        y0[o + 3] = 1.0                   # unit quaternion
    y0[8] = 1.0                           # the striker at 1 m/s along the cloth
    T0 = kinetic_energy(sc, y0)
    assert energy(sc, y0) > 1e3 * T0      # potential energy dominates the total
    gain = y0.copy()
    gain[7:10] *= math.sqrt(1 + 1e-8)
    with pytest.raises(SimulationError, match="created energy"):
        _impact_loss(sc, y0, gain, "test impact")
    loss = y0.copy()
    loss[7:10] *= 0.5
    assert _impact_loss(sc, y0, loss, "test impact") == pytest.approx(0.75 * T0, rel=1e-14)
