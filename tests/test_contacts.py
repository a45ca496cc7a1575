"""The general contact engine (issue 9) against closed forms: incline-sphere, stool."""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import scenes as cs
from multifric.contact.engine import _Model
from multifric.contact.system import STICK, Tolerances, _margins, solve_body

# Both scenes have piecewise-polynomial exact motions (constant accelerations),
# which DOP853 integrates to round-off; 1e-6 relative is the bar and
# leaves nine digits of margin.
REL = 1e-6


@pytest.mark.parametrize("alpha, rolls", [(10.0, True), (45.0, True), (46.5, False),
                                          (60.0, False)])
def test_incline_sphere_matches_closed_form(alpha, rolls):
    # mu_s = 0.3: rolls iff tan(alpha) <= 1.05, i.e. alpha <= 46.40 deg
    sc = cs.build("incline-sphere", alpha=alpha)
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    out = sc.outputs(res)
    assert out["rolls_exact"] is rolls
    assert out["rolls"] is rolls
    assert out["distance_rel_err"] <= REL
    assert out["speed_rel_err"] <= REL
    assert abs(out["friction"] - out["friction_exact"]) <= REL * out["friction_exact"]
    assert abs(out["normal"] - out["normal_exact"]) <= REL * out["normal_exact"]
    kinds = [e.kind for e in res.events]
    assert kinds == ["stick" if rolls else "slip"]     # decided at t = 0, no later switch
    assert res.energy_drift <= 1e-8
    if rolls:  # rolling: no energy dissipated (within round-off of the stick rows)
        assert abs(res.E_diss[-1]) <= 1e-9


def test_incline_sphere_threshold_decided_exactly():
    # either side of tan(alpha) = 7/2 mu_s by 1e-4 deg
    mu_s = 0.3
    a_c = math.degrees(math.atan(3.5 * mu_s))
    for da, rolls in ((-1e-4, True), (1e-4, False)):
        sc = cs.build("incline-sphere", alpha=a_c + da, mu_s=mu_s, mu_k=mu_s)
        res = mf.contact.simulate(sc, 0.2)
        assert (res.events[0].kind == "stick") is rolls


def test_incline_sphere_slip_to_roll_time():
    # Released with omega = -20 rad/s about n3 the contact point slips downhill at
    # vs0 = 20 r.  Friction -mu_k M g cos(a) (uphill) and gravity give the slip
    # speed the constant rate g sin(a) - (7/2) mu_k g cos(a) (uniform sphere:
    # 1 + M r^2 / I = 7/2), so it sticks at t* = vs0 / (g (7/2 mu_k cos a - sin a)).
    sc = cs.build("incline-sphere", alpha=10.0)
    p = sc.params
    a = math.radians(10.0)
    sc._init[0][10:13] = np.array([0.0, 0.0, -20.0])   # body-frame omega (b3 = n3)
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    t_stick = 20.0 * p["r"] / (p["g"] * (3.5 * p["mu_k"] * math.cos(a) - math.sin(a)))
    st = res.events_of("stick")
    assert [e.kind for e in res.events] == ["slip", "stick"]
    # event located on DOP853's dense output of an exactly quadratic motion
    assert abs(st[0].t - t_stick) <= 1e-9 * t_stick
    assert res.energy_drift <= 1e-8
    # energy lost = the closed form's friction work mu_k N * (slip distance vs0 t*/2)
    N = p["M"] * p["g"] * math.cos(a)
    assert res.E_diss[-1] == pytest.approx(p["mu_k"] * N * 10.0 * p["r"] * t_stick, rel=1e-8)


@pytest.mark.parametrize("nfeet", [3, 4])
def test_stool_stays_at_rest_below_friction_angle(nfeet):
    mu_s = 0.5
    alpha = math.degrees(math.atan(mu_s)) - 0.01      # 0.01 deg below the friction angle
    sc = cs.build("stool", alpha=alpha, nfeet=nfeet, mu_s=mu_s)
    res = mf.contact.simulate(sc, 10.0)
    assert res.status == "completed"
    out = sc.outputs(res)
    # "exactly 0": round-off only (the stick rows keep the slip acceleration at
    # ~1e-15 m/s^2; measured 5e-14 m/s after 10 s)
    assert out["max_slip_speed"] <= 1e-12
    assert abs(out["distance"]) <= 1e-12
    assert [e.kind for e in res.events] == ["stick"] * nfeet
    # every foot closed and sticking for the whole run, seat never touching
    feet = [k for k, c in enumerate(res.contacts) if "foot" in c]
    assert np.all(res.phase[:, feet] == "stick")
    seat = res.k("stool/seat@incline")
    assert np.all(res.phase[:, seat] == "open") and res.gap[:, seat].min() > 0.05
    assert res.energy_drift <= 1e-8


@pytest.mark.parametrize("nfeet", [3, 4])
def test_stool_slides_above_friction_angle(nfeet):
    mu_s = 0.5
    alpha = math.degrees(math.atan(mu_s)) + 0.01
    sc = cs.build("stool", alpha=alpha, nfeet=nfeet, mu_s=mu_s, mu_k=0.4)
    res = mf.contact.simulate(sc, 2.0)
    assert res.status == "completed"
    out = sc.outputs(res)
    assert out["distance_rel_err"] <= REL
    assert out["max_omega"] <= 1e-9          # translates, does not turn
    assert [e.kind for e in res.events] == ["slip"] * nfeet
    assert res.energy_drift <= 1e-8


def test_four_feet_stick_decided_over_all_distributions():
    # Near the friction angle the minimum-norm force distribution of the redundant
    # four-foot stool leaves a cone (the tangential forces are spread evenly, the
    # normal ones are not), yet a distribution inside every cone exists: the conic
    # program must find it, and the engine must keep the stool at rest.
    mu_s = 0.5
    sc = cs.build("stool", alpha=math.degrees(math.atan(mu_s)) - 0.01, nfeet=4, mu_s=mu_s)
    m = _Model(sc, Tolerances())
    y = sc.initial_state()
    bk, cks = m.kin(0, y, all_pairs=True)
    closed = [(k, STICK, None) for k in m.body_pairs[0] if "foot" in sc.pairs[k].name]
    s0 = solve_body(sc, 0, bk, cks, closed, "acc", want_margin=False)
    assert s0.redundant
    assert min(_margins(sc, s0, s0.tau).values()) < -0.01 * s0.scale   # min-norm leaves a cone
    s1 = solve_body(sc, 0, bk, cks, closed, "acc", want_margin=True)
    assert s1.margin > 0                                                # but all can stick
    marg = _margins(sc, s1, s1.tau)
    assert min(marg.values()) >= -1e-9 * s1.scale                       # reported forces in cones
    # the two distributions give the same accelerations (unique), and the reported one
    # balances the weight exactly
    np.testing.assert_allclose(s0.udot, s1.udot, atol=1e-12)
    Ftot = sum(cks[k].B @ s1.tau[k] for k, _, _ in closed)
    np.testing.assert_allclose(Ftot, -bk.M * sc.gravity, rtol=1e-8, atol=1e-9)
    # above the friction angle no distribution holds
    sc2 = cs.build("stool", alpha=math.degrees(math.atan(mu_s)) + 0.01, nfeet=4, mu_s=mu_s)
    m2 = _Model(sc2, Tolerances())
    bk2, cks2 = m2.kin(0, sc2.initial_state(), all_pairs=True)
    s2 = solve_body(sc2, 0, bk2, cks2, closed, "acc", want_margin=True)
    assert s2.margin < 0


def test_composite_mass_and_inertia_from_parts():
    # two equal spheres 2d apart: I about the axis through both = 2 (2/5 m r^2);
    # transverse = 2 (2/5 m r^2 + m d^2) (parallel-axis theorem)
    m, r, d = 0.3, 0.05, 0.2
    from multifric.contact import CompositeBody, SpherePart
    b = CompositeBody([SpherePart(r, (0, 0, -d), mass=m, name="a"),
                       SpherePart(r, (0, 0, d + 0.0), mass=m, name="b")])
    assert b.mass == pytest.approx(2 * m)
    np.testing.assert_allclose(b.com, 0.0, atol=1e-15)
    np.testing.assert_allclose(np.diag(b.inertia), [2 * (0.4 * m * r * r + m * d * d)] * 2
                               + [2 * 0.4 * m * r * r], rtol=1e-14)
    # a capsule's inertia against its numerical integral over the solid
    from multifric.contact import CapsulePart
    cap = CapsulePart((0, 0, -0.1), (0, 0, 0.1), 0.05, mass=1.0)
    rng = np.random.default_rng(0)
    P = rng.uniform([-0.05, -0.05, -0.15], [0.05, 0.05, 0.15], size=(400_000, 3))
    zc = np.clip(P[:, 2], -0.1, 0.1)
    inside = P[:, 0] ** 2 + P[:, 1] ** 2 + (P[:, 2] - zc) ** 2 <= 0.05**2
    Q = P[inside]
    I_mc = np.array([np.mean(Q[:, 1] ** 2 + Q[:, 2] ** 2), np.mean(Q[:, 0] ** 2 + Q[:, 2] ** 2),
                     np.mean(Q[:, 0] ** 2 + Q[:, 1] ** 2)])
    # Monte-Carlo with 2.6e5 points inside: ~0.5 % statistical error
    np.testing.assert_allclose(np.diag(cap.central_inertia()), I_mc, rtol=0.01)
