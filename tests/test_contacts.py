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


@pytest.mark.parametrize("method", ["Radau", "BDF", "LSODA"])
def test_incline_sphere_slip_to_roll_by_an_implicit_method_counts_every_rhs(method,
                                                                           monkeypatch):
    """The same closed form by scipy's implicit methods: the stick at t* and ``nfev``
    equal to the RHS calls made, the finite-difference Jacobians' included
    (engine._fd_jacobian; scipy's ``sol.nfev`` omits them).  Measured: t* to 1.9e-15
    relative, 4,136 / 807 / 362 RHS."""
    calls = [0]
    rhs = _Model.rhs

    def counted(self, t, y):
        calls[0] += 1
        return rhs(self, t, y)
    monkeypatch.setattr(_Model, "rhs", counted)
    sc = cs.build("incline-sphere", alpha=10.0)
    p = sc.params
    a = math.radians(10.0)
    sc._init[0][10:13] = np.array([0.0, 0.0, -20.0])
    res = mf.contact.simulate(sc, 1.0, method=method)
    assert res.status == "completed"
    t_stick = 20.0 * p["r"] / (p["g"] * (3.5 * p["mu_k"] * math.cos(a) - math.sin(a)))
    assert [e.kind for e in res.events] == ["slip", "stick"]
    assert abs(res.events_of("stick")[0].t - t_stick) <= 1e-9 * t_stick
    assert res.nfev == calls[0]
    assert res.energy_drift <= 1e-10        # measured <= 7.1e-12 (BDF)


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


@pytest.mark.parametrize("nfeet", [3, 4])
def test_stool_just_past_its_friction_angle_creeps_off_at_bounded_cost(nfeet):
    """1e-4 deg past the friction angle, mu_k = mu_s: the stool slides at ~1.5e-6 m/s^2
    (closed form), its slip speed below v_sw = a_f / STIFF_RATE for the whole 2 s: a stiff
    slip direction (relaxing at a_f / |v_t|), which kept DOP853 at ~1.5e-6 s steps (20,000
    RHS for the first 1.97 ms).  A single body's slow slip now switches to LSODA
    as an island's does (island.stiff_slips), at once as its crawl would be long
    (engine.STIFF_CRAWL).  Measured: 212 / 214 RHS, the distance to 2.3e-10 / 5.1e-10 of
    the closed form (1,822 / 1,834 RHS after a DOP853 budget of engine.STIFF_STEPS)."""
    mu_s = 0.5
    alpha = math.degrees(math.atan(mu_s)) + 1e-4
    sc = cs.build("stool", alpha=alpha, nfeet=nfeet, mu_s=mu_s, mu_k=mu_s)
    res = mf.contact.simulate(sc, 2.0, max_nfev=20_000)
    assert res.status == "completed", res.message
    assert res.nfev <= 1000
    out = sc.outputs(res)
    assert out["distance_rel_err"] <= 1e-8        # LSODA at rtol 1e-10 on a 3e-6 m creep
    assert out["max_omega"] <= 1e-9               # translates, does not turn
    assert [e.kind for e in res.events] == ["slip"] * nfeet
    assert res.energy_drift <= 1e-8


@pytest.mark.parametrize("nfeet", [3, 4])
def test_stool_on_rolling_resistance_feet_creeps_off_at_bounded_cost(nfeet):
    """The same creep with RollingSpin feet (rolling resistance mu_r = 0.1 mm): a body
    with torque elements gets the stiff switch too, from the engine's own solve with its
    couples (island._torque_body_slips).  Before: DOP853 at ~7e-8 s steps, 20,000 RHS for
    the first 1.5-1.9 ms (and, with the switch alone, a rolling element slipping from rest
    fired its rollstop at its own start for ever: its floor, engine._make_events).
    Measured: 207 / 208 RHS for 2 s, the distance to 2.9e-6 / 5.3e-10 of the closed form
    (the 3-foot stool turns at ~1e-9 rad/s under the rolling couples, 4e-12 m off)."""
    import dataclasses
    from multifric.contact import RollingSpin
    mu_s = 0.5
    alpha = math.degrees(math.atan(mu_s)) + 1e-4
    sc = cs.build("stool", alpha=alpha, nfeet=nfeet, mu_s=mu_s, mu_k=mu_s)
    for i, p in enumerate(sc.pairs):
        sc.pairs[i] = dataclasses.replace(p, law=RollingSpin(mu_s, mu_s, mu_r=1e-4))
    res = mf.contact.simulate(sc, 2.0, max_nfev=20_000)
    assert res.status == "completed", res.message
    assert res.nfev <= 1000
    out = sc.outputs(res)
    # the closed form (rolling couples do not change the translation while the stool does
    # not turn): 1e-5 relative of a 3.8e-5 m creep is 4e-10 m.  The 4-foot set is redundant
    # and its slip onset is not unique to round-off: on an AMD EPYC (AVX2 kernels) its two
    # side feet start with loads 8e-5 apart (5.2582 / 5.2578 N) and slip directions ~3e-5
    # rad apart, and the stool turns (omega 7.4e-9 rad/s at 2 s, 2e-4 rad per m of slip):
    # 1.1e-4 of the closed form there, 5.3e-10 on the machine it was first measured on (3
    # feet: 6.2e-6 and 2.9e-6).  Plain Coulomb feet stay within 5e-10 on both (test above)
    assert out["distance_rel_err"] <= (1e-5 if nfeet == 3 else 1e-3)
    assert out["max_omega"] <= (1e-8 if nfeet == 3 else 5e-8)
    assert sorted(e.kind for e in res.events) == ["roll-slip"] * nfeet + ["slip"] * nfeet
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


# ---- ladder -------------------------------------------------------------------------
def _ladder_theta(y):
    from multifric.rotation import quat_to_C
    return math.acos(quat_to_C(y[3:7])[0, 0])


@pytest.mark.parametrize("theta0, rho", [(20.0, 0.05), (40.0, 0.0)])
def test_ladder_frictionless_leaves_wall_at_two_thirds_cos_theta0(theta0, rho):
    # closed form: cos(theta) = (2/3) cos(theta0) at wall release, whatever rho and inertia
    sc = cs.build("ladder", mu1=0.0, mu2=0.0, theta0=theta0, rho=max(rho, 1e-3))
    res = mf.contact.simulate(sc, 1.5)
    assert res.status == "completed"
    out = sc.outputs(res)
    lo = [e for e in res.events if e.kind == "lift-off"]
    assert {e.contact for e in lo} == {"ladder/left:b@wall", "ladder/right:b@wall"}
    assert len({e.t for e in lo}) == 1                # both tips at one instant
    # event located to ~1e-15 s on an rtol-1e-10 trajectory
    assert abs(out["cos_theta_release"] - out["cos_theta_release_exact"]) <= 1e-6
    # the wall forces fall to zero at the release and the feet stay on the floor
    k = res.k("ladder/left:b@wall")
    i = np.searchsorted(res.t, lo[0].t)
    assert res.tau[:i, k, 0].min() >= -1e-9
    assert res.energy_drift <= 1e-8
    # no friction: no energy lost until the tips hit the floor (an inelastic impact)
    imp = res.events_of("impact")
    t_imp = imp[0].t if imp else math.inf
    before = res.t < t_imp
    assert np.max(np.abs(res.E_diss[before])) <= 1e-9


def test_ladder_wall_release_time_matches_quadrature():
    # theta-dot^2 = k (cos theta0 - cos theta), k = M g L / (I + M L^2 / 4) (energy, the
    # mass centre on a circle of radius L/2); t = int dtheta / theta-dot
    from scipy.integrate import quad
    sc = cs.build("ladder", mu1=0.0, mu2=0.0, theta0=20.0)
    p = sc.params
    body = sc.bodies[0]
    I3 = body.inertia[2, 2]                     # about the axis normal to the ladder's plane
    kk = p["M"] * p["g"] * p["L"] / (I3 + p["M"] * p["L"] ** 2 / 4)
    th0 = math.radians(20.0)
    th1 = math.acos(2.0 / 3.0 * math.cos(th0))
    # substitute theta = th0 + s^2 to remove the 1/sqrt singularity at th0
    f = lambda s: 2 * s / math.sqrt(kk * (math.cos(th0) - math.cos(th0 + s * s)))  # noqa: E731
    t_cf = quad(f, 1e-300, math.sqrt(th1 - th0), epsabs=1e-13, epsrel=1e-13)[0]
    res = mf.contact.simulate(sc, 1.0)
    lo = res.events_of("lift-off")
    assert abs(lo[0].t - t_cf) <= 1e-7 * t_cf


def test_ladder_friction_angle_with_end_spheres():
    # at rest iff theta0 <= theta_c with the exact condition for end spheres of radius rho
    # (ladder.py); checked 0.01 deg either side.  The thin limit rho -> 0 gives
    # tan(theta_c) = 2 mu1 / (1 - mu1 mu2).
    from multifric.contact.scenes import ladder
    base = dict(mu1=0.3, mu2=0.2)
    p = cs.build("ladder", **base).params
    th_c = ladder.critical_angle(p)
    thin = math.degrees(math.atan(2 * 0.3 / (1 - 0.06)))
    assert ladder.critical_angle(dict(p, rho=1e-12)) == pytest.approx(thin, abs=1e-9)
    assert th_c - thin > 0.1                           # rho = 0.05 m of L = 4 m matters
    sc = cs.build("ladder", theta0=th_c - 0.01, **base)
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    assert [e.kind for e in res.events] == ["stick"] * 4
    assert np.nanmax(res.slip_speed) <= 1e-12          # round-off: at rest for 1 s
    # the four sticking contacts are redundant; the reported forces are in their cones
    ks = [res.k(c) for c in ("ladder/left:a@floor", "ladder/left:b@wall")]
    for k, mu in zip(ks, (0.3, 0.2)):
        t = res.tau[:, k]
        assert np.all(np.hypot(t[:, 1], t[:, 2]) <= mu * t[:, 0] * (1 + 1e-9))
    sc = cs.build("ladder", theta0=th_c + 0.01, **base)
    res = mf.contact.simulate(sc, 2e-4)
    assert res.status == "completed"
    assert [e.kind for e in res.events] == ["slip"] * 4
    # initial angular acceleration against statics-with-inertia: both ends slipping at the
    # limit, from rest (theta-dot = 0): unknowns N1, N2, theta-ddot (omega3 = -theta-dot)
    #   M hG'' = N1 + mu2 N2 - M g,  hG'' = -(L/2) sin(th) theta''
    #   M yG'' = N2 - mu1 N1,        yG'' =  (L/2) cos(th) theta''
    #   -I3 theta'' = (rho + L c/2) mu1 N1 - (L s/2) N1 + (L c/2) N2 + (rho + L s/2) mu2 N2
    M, g, L, rho = p["M"], p["g"], p["L"], p["rho"]
    m1, m2 = 0.3, 0.2
    th = math.radians(th_c + 0.01)
    c, s_ = math.cos(th), math.sin(th)
    I3 = sc.bodies[0].inertia[2, 2]
    A = np.array([[1.0, m2, M * L / 2 * s_],
                  [-m1, 1.0, -M * L / 2 * c],
                  [(rho + L * c / 2) * m1 - L * s_ / 2, L * c / 2 + (rho + L * s_ / 2) * m2, I3]])
    N1, N2, thdd = np.linalg.solve(A, [M * g, 0.0, 0.0])
    assert thdd > 0 and N1 > 0 and N2 > 0
    w3 = res.body_state(0)[3][-1, 2]             # body b3 = n3
    # theta-ddot ~ -omega3(T)/T up to O(T * theta-dddot / theta-ddot), ~1e-4 at T = 2e-4 s
    assert -w3 / res.t[-1] == pytest.approx(thdd, rel=1e-3)


# ---- cross-check with the paper's sphere (sec. V closed form) ------------------------
def test_paper_sphere_slip_time_on_general_engine():
    from multifric.benchmarks.sphere import SphereSlipToRoll
    from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
    from multifric.scenes import sphere_closed_form
    p = mf.scenes.build("sphere").params          # the paper's Table 3 scene
    cf = sphere_closed_form(p)
    assert isinstance(cf, SphereSlipToRoll)
    sc = ContactScene(g=p["g"])
    sc.add_plane("ground")
    body = CompositeBody([SpherePart(p["r"], name="ball")], mass=p["M"],
                         inertia=(p["I11"], p["I22"], p["I33"]), name="sphere")
    sc.add(body, position=(p["r"], 0.0, 0.0), velocity=(p["u4"], p["u5"], p["u6"]),
           omega=(p["u1"], p["u2"], p["u3"]), law=Coulomb(p["mu_s"], p["mu_k"]))
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    assert [e.kind for e in res.events] == ["slip", "stick"]
    t_stick = res.events[1].t
    # exactly linear slip decay: located to round-off (the paper's two-phase law is ~0.03 %)
    assert abs(t_stick - cf.slip_duration) <= 1e-9 * cf.slip_duration
    x = res.body_state(0)[0]
    dev = np.linalg.norm(x[:, 1:] - cf.contact_path(res.t), axis=1)
    assert dev.max() <= 1e-9                     # m, the contact path of sec. V
    assert res.energy_drift <= 1e-8


# ---- an ellipsoid part: the paper's rattleback on both engines ------------------------
def test_rattleback_ellipsoid_part_agrees_with_paper_engine():
    # The general support-map kinematics of an ellipsoid part (curvature terms from
    # dp/dn) against the paper's specialised kernel: rolling law = Coulomb(inf) here.
    from multifric.contact import CompositeBody, ContactScene, Coulomb, EllipsoidPart
    from multifric.rotation import quat_to_C
    ps = mf.scenes.build("rattleback", law="rolling")
    p = ps.params
    pl = ps.placements[0]
    T = 0.3
    ref = mf.simulate(ps, T, rtol=1e-11, atol=1e-12)
    assert ref.status == "completed"
    I = np.array([[p["I11"], 0, 0], [0, p["I22"], p["I23"]], [0, p["I23"], p["I33"]]])
    body = CompositeBody([EllipsoidPart((p["a"], p["b"], p["c"]), (p["h"], 0, 0), name="shell")],
                         mass=p["M"], inertia=I, name="rattleback")
    sc = ContactScene(g=p["g"])
    sc.add_plane("ground")
    sc.add(body, orientation=pl.quaternion, velocity=pl.velocity, omega=pl.omega,
           resting_on="ground", law=Coulomb(math.inf, math.inf))
    res = mf.contact.simulate(sc, T, rtol=1e-11, atol=1e-13)
    assert res.status == "completed" and [e.kind for e in res.events] == ["stick"]
    y_ref = ref.sol(T)
    y = res.sol(T)
    np.testing.assert_allclose(quat_to_C(y[3:7]), quat_to_C(y_ref[0:4]), atol=1e-8)
    np.testing.assert_allclose(y[10:13], y_ref[4:7], rtol=1e-7, atol=1e-8)   # rad/s, body
    np.testing.assert_allclose(y[7:10], y_ref[7:10], atol=1e-9)              # m/s
    np.testing.assert_allclose(y[1:3] - sc.initial_state()[1:3],
                               y_ref[10:12] - ref.sol(0.0)[10:12], atol=1e-9)   # m (x2, x3)
    # the normal force of both
    assert res.tau[-1, 0, 0] == pytest.approx(ref.tau[-1, 0, 0], rel=1e-7)
    assert res.energy_drift <= 1e-8


@pytest.mark.parametrize("eps_v", [1e-4, 1e-6, 1e-9])
def test_a_regularised_slip_with_a_small_eps_v_finishes(eps_v):
    # a ball sliding at 2 m/s under -mu tau1 v/(|v| + eps_v): near v = 0 the friction's rate
    # is ~mu g / eps_v and DOP853 sat at its stability limit (1e-4: 74,516 RHS; 1e-6 and
    # below: max_nfev 200,000 near t*, an adversarial review).  Such segments go to LSODA
    # (engine.REG_STIFF_EPS_V): measured 839 / 801 / 2,478 RHS, 5/7 v0 to 3e-15
    from multifric.contact import CompositeBody, ContactScene, Regularised, SpherePart
    sc = ContactScene()
    sc.add_plane("ground", (0, 0, 0), (1, 0, 0))
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="b")], name="ball"),
           position=(0, 0, 0), resting_on="ground", velocity=(0, 2, 0),
           law=Regularised(0.3, eps_v=eps_v))
    res = mf.contact.simulate(sc, 0.5, max_nfev=20_000)
    assert res.status == "completed"
    assert res.nfev <= 5_000
    v = res.body_state(0)[2][-1]
    # rolling at 5/7 v0 after t* = 2 v0 / (7 mu g) = 0.194 s; the regularised law creeps at
    # ~eps_v there, so 5/7 v0 to 1e-9 + eps_v
    assert abs(v[1] - 2.0 * 5 / 7) <= 1e-9 + eps_v
    assert res.energy_drift <= 1e-9


@pytest.mark.parametrize("rel, outside", [(1e-7, True), (-1e-7, False)])
def test_the_consistency_check_flags_a_stick_force_just_outside_its_cone(rel, outside):
    # mode_violations, the independent check of every mode found: a 3-foot stool with tan
    # alpha = mu_s (1 + rel) asked to stick needs |F_t| = mu_s tau1 (1 + rel) at its feet,
    # 1e-7 of the force scale outside (inside) the cone; the check's tolerance is 1e-9 of
    # it (Tolerances.force).  A mutation audit loosened it 1000x unnoticed: the active-set
    # search decides by its own margin, so no run could see it
    from multifric.contact.system import mode_violations
    mu_s = 0.5
    alpha = math.degrees(math.atan(mu_s * (1 + rel)))
    sc = cs.build("stool", alpha=alpha, nfeet=3, mu_s=mu_s)
    m = _Model(sc, Tolerances())
    y = sc.initial_state()
    bk, cks = m.kin(0, y, all_pairs=True)
    feet = [k for k in m.body_pairs[0] if "foot" in sc.pairs[k].name]
    phases = {k: (STICK, None) for k in feet}
    sol = solve_body(sc, 0, bk, cks, [(k, STICK, None) for k in feet], "acc",
                     want_margin=True)
    viol = mode_violations(sc, 0, bk, cks, feet, phases, sol, Tolerances(), "acc")
    flagged = [k for k, why in viol if why == "outside its cone"]
    assert bool(flagged) == outside
    if outside:
        assert sorted(flagged) == sorted(feet)         # each foot at the same ratio
