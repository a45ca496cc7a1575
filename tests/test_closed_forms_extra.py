"""More textbook closed forms against both engines (physics audit, branch phys-audit).

Situations the other tests do not cover (closed forms in
:mod:`multifric.benchmarks.closed_forms_extra`):

* a uniform sphere on a plane tilted about a skew direction (not an axis): rolling at
  5/7 g sin(theta) down the fall line, sliding at g (sin - mu_k cos) with its spin growing at
  5 mu_k g cos / (2 r), and thrown up the slope: slip until the closed-form t*, then rolling;
* a sphere with side- and top-spin sliding on a horizontal plane (masse): a parabola, then
  a line at 5/7 v0 + 2/7 r omega0 x n, on the contact engine and on the paper's engine;
* a capsule lying across an incline (two end-sphere contacts, redundant when both stick):
  rolls iff tan(theta) <= mu_s (1 + m r^2/I), decided 0.01 deg either side;
* a sphere in a V-groove (two planes, redundant): rolls about the line of its contact
  points at g sin(alpha) / (1 + 2/(5 cos^2 beta)), frictionless and sliding forms, and the
  rolling threshold over every force distribution;
* rocking at large amplitude (0.3-0.4 rad), exact period from the energy integral: an
  eccentric sphere (weighted ball) and an oblate ellipsoid, rolling and frictionless, on
  both engines;
* a heavy symmetric top whose tip slides on a frictionless floor: steady precession, both
  engines;
* a ball dropped on a frictionless incline with restitution: impact times of the normal
  motion, the slide along the slope unchanged by the impacts;
* an oblique frictionless impact of two unequal free spheres with restitution;
* a ball rolling into a cushion (vertical wall): frictionless (rolls back at
  (2/7 - 5/7 e) v0) and rough (Stronge's sticking impulse 2/7 M v0);
* the bouncing ball with the Zeno guard off (v_rest = 0).

Tolerances: the engines integrate at rtol 1e-10 (contact) / 1e-11 (paper, set here);
motions with constant accelerations are polynomials that DOP853 integrates to round-off,
so 1e-9 relative leaves ~6 digits of margin over the measured 1e-16..1e-12; periods and
precession rates come from event-like root searches on dense output over ~2 periods of a
nonlinear motion, where the global integration error (measured 1e-12..1e-10) is the limit
and 1e-8 relative is asserted.  Two tests found real disagreements with the closed form,
diagnosed in their docstrings and since fixed: the rolling ball into a rough cushion
(``impacts/_body.py``: one striking contact takes the law's one-contact impulse) and the
bouncing ball without the Zeno guard (``engine._event_at``: a contact closing with a
normal speed below ``Tolerances.v`` has it removed).
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import multifric as mf
from multifric.benchmarks import closed_forms_extra as cf
from multifric.contact import (CapsulePart, CompositeBody, ContactScene, Coulomb, EllipsoidPart,
                               Plane, SpherePart)
from multifric.contact.bodycontact import add_body_contact
from multifric.contact.impacts import NewtonCoulomb, set_impact
from multifric.contact.system import Tolerances
from multifric.rotation import quat_to_C

G = 9.81


def _ball(R, M, name="ball"):
    I = 0.4 * M * R * R
    return CompositeBody([SpherePart(R, name="ball")], mass=M, inertia=(I, I, I), name=name)


def _world_omega(q, w):
    return np.array([quat_to_C(qq) @ ww for qq, ww in zip(q, w)])


# ------------------------------------------------------------- sphere on a skew plane
# normal turned by theta from n1 towards the horizontal direction (0, cos phi, sin phi):
# the fall line is not along any axis, nor is the plane's own tangent basis along it
PHI = math.radians(35.0)
R_S, M_S = 0.1, 1.0


def _skew_scene(theta, mu_s, mu_k, velocity=(0.0, 0.0, 0.0)):
    n = np.array([math.cos(theta), math.sin(theta) * math.cos(PHI),
                  math.sin(theta) * math.sin(PHI)])
    sc = ContactScene(g=G)
    sc.add_plane("tilted", (0.3, -0.2, 0.5), n)
    sc.add(_ball(R_S, M_S), position=(1.0, 0.1, 0.2), resting_on="tilted", velocity=velocity,
           law=Coulomb(mu_s, mu_k))
    return sc, n


@pytest.mark.parametrize("theta_deg, mu, rolls", [(25.0, 0.3, True), (40.0, 0.1, False)])
def test_sphere_on_skew_plane_rolls_or_slides_down_the_fall_line(theta_deg, mu, rolls):
    theta = math.radians(theta_deg)
    sc, n = _skew_scene(theta, mu, mu)
    down, th = cf.plane_fall_line(n, sc.gravity)
    assert th == pytest.approx(theta, abs=1e-15)
    c = cf.sphere_on_incline(theta, mu, mu, G, M_S, R_S)
    assert c["rolls"] is rolls
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    assert [e.kind for e in res.events] == ["stick" if rolls else "slip"]
    x, q, v, w = res.body_state(0)
    T = res.t[-1]
    d = x[-1] - x[0]
    # constant accelerations: round-off only (measured 3e-16 / 8e-16 relative)
    assert float(d @ down) == pytest.approx(0.5 * c["acc"] * T * T, rel=1e-9)
    assert np.linalg.norm(d - (d @ down) * down) <= 1e-12          # stays on the fall line
    assert float(v[-1] @ down) == pytest.approx(c["acc"] * T, rel=1e-9)
    # spin about n x down: rolling v/r, sliding 5 mu_k g cos / (2 r) t
    axis = np.cross(n, down)
    wW = _world_omega(q[-1:], w[-1:])[0]
    np.testing.assert_allclose(wW, c["alpha_dot"] * T * axis, rtol=0, atol=1e-9 * c["alpha_dot"])
    tau = res.tau[-1, 0]
    assert tau[0] == pytest.approx(c["normal"], rel=1e-9)
    assert math.hypot(tau[1], tau[2]) == pytest.approx(c["friction"], rel=1e-9)
    # friction work: 0 rolling (round-off of the stick rows, 7.5e-15 J measured), else
    # mu_k N * slip distance (1e-9 relative: the integrated E_diss at rtol 1e-10)
    if rolls:
        assert abs(res.E_diss[-1]) <= 1e-12
    else:
        assert res.E_diss[-1] == pytest.approx(c["E_diss"](T), rel=1e-9)
    assert res.energy_drift <= 1e-12


def test_sphere_thrown_up_a_skew_plane_slips_then_rolls_back():
    theta, mu, v0 = math.radians(25.0), 0.3, 2.0
    sc, n = _skew_scene(theta, mu, mu)
    down, _ = cf.plane_fall_line(n, sc.gravity)
    sc, n = _skew_scene(theta, mu, mu, velocity=-v0 * down)
    c = cf.sphere_thrown_up_incline(theta, mu, G, M_S, v0)
    res = mf.contact.simulate(sc, 1.5)
    assert res.status == "completed"
    assert [e.kind for e in res.events] == ["slip", "stick"]
    # the stick is an event on an exactly quadratic slip speed (measured 1e-16 s)
    assert res.events[1].t == pytest.approx(c["t_stick"], abs=1e-10)
    x, _, _, _ = res.body_state(0)
    s = (x - x[0]) @ (-down)
    # up, stop at ~0.74 s, roll back: the whole path within round-off (3e-16 m measured)
    np.testing.assert_allclose(s, c["s"](res.t), rtol=0, atol=1e-10)
    assert np.max(np.abs((x - x[0]) - np.outer(s, -down))) <= 1e-12
    assert res.E_diss[-1] == pytest.approx(c["E_diss"], rel=1e-9)
    assert np.ptp(res.E_diss[res.t > c["t_stick"]]) <= 1e-12   # no work once it rolls
    assert res.energy_drift <= 1e-12


# ------------------------------------------------------------- masse on a horizontal plane
MASSE = dict(R=0.03, M=0.17, mu=0.2, v0=np.array([0.0, 1.2, 0.5]),
             w0=np.array([7.0, 30.0, -45.0]),              # world rad/s: side, top and vertical spin
             q0=np.array([0.9, 0.2, -0.3, 0.25]) / np.linalg.norm([0.9, 0.2, -0.3, 0.25]))


def test_masse_parabola_then_line_contact_engine():
    p = MASSE
    C0 = quat_to_C(p["q0"])
    sc = ContactScene(g=G)
    sc.add_plane("cloth")
    sc.add(_ball(p["R"], p["M"], "cue"), position=(0.0, 0.2, -0.1), orientation=p["q0"],
           velocity=p["v0"], omega=C0.T @ p["w0"], resting_on="cloth", law=Coulomb(p["mu"], p["mu"]))
    c = cf.sphere_masse(p["v0"], p["w0"], (1.0, 0.0, 0.0), p["mu"], G, p["M"], p["R"])
    np.testing.assert_allclose(c["v_final"], c["v_final_5_7"], atol=1e-14)   # the two forms agree
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    assert [e.kind for e in res.events] == ["slip", "stick"]
    assert res.events[1].t == pytest.approx(c["t_stick"], abs=1e-10)        # measured 3e-12 s
    x, q, v, w = res.body_state(0)
    # the whole path: parabola then line (measured 1.5e-11 m: the slip held along its onset
    # direction is exact here, the direction does not turn)
    np.testing.assert_allclose(x, c["x"](res.t, x[0]), rtol=0, atol=1e-9)
    np.testing.assert_allclose(v[-1], c["v_final"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(_world_omega(q[-1:], w[-1:])[0], c["w_final"], rtol=0, atol=1e-7)
    assert res.E_diss[-1] == pytest.approx(c["E_diss"], rel=1e-9)
    assert res.energy_drift <= 1e-10


def test_masse_on_the_paper_engine_coulomb_two_phase():
    # CoulombTwoPhase converges to Coulomb: the stop is its |v| = eps_v crossing, eps_v /
    # (7/2 mu g) before t* (1.456e-9 s at eps_v 1e-8, measured to 3 digits)
    p = MASSE
    eps = 1e-8
    C0 = quat_to_C(p["q0"])
    ps = mf.Scene(g=G)
    ps.add(mf.bodies.Sphere(radius=p["R"], mass=p["M"]),
           law=mf.laws.CoulombTwoPhase(p["mu"], p["mu"], eps_v=eps), quaternion=p["q0"],
           omega=C0.T @ p["w0"], velocity=tuple(p["v0"]), position=(0.2, -0.1))
    c = cf.sphere_masse(p["v0"], p["w0"], (1.0, 0.0, 0.0), p["mu"], G, p["M"], p["R"])
    pr = mf.simulate(ps, 1.0, rtol=1e-11, atol=1e-12)
    assert pr.status == "completed"
    assert [e.kind for e in pr.events] == ["stop"]
    lag = eps / (3.5 * p["mu"] * G)
    assert pr.events[0].t == pytest.approx(c["t_stick"] - lag, abs=1e-11)
    tt = np.linspace(0.0, 1.0, 201)
    Y = pr.sol(tt)
    x_cf = c["x"](tt, (0.0, 0.2, -0.1))[:, 1:]
    # path: the lag times the speed change it misses, ~1e-9 m, plus integration
    np.testing.assert_allclose(Y[10:12].T, x_cf, rtol=0, atol=1e-8)
    np.testing.assert_allclose(Y[7:10, -1], c["v_final"], rtol=0, atol=1e-9)


# ------------------------------------------------------------- capsule across an incline
CAP = dict(r=0.05, M=1.0, L=0.3)
CAP["I_ax"] = 0.5 * CAP["M"] * CAP["r"] ** 2                    # given, not the capsule's own
CAP["I_tr"] = CAP["M"] * (CAP["L"] ** 2 / 12 + CAP["r"] ** 2 / 4)


def _capsule_run(theta, mu_s, mu_k, T=1.0):
    sc = ContactScene(g=G)
    sc.planes.append(Plane.incline("incline", theta))
    rod = CompositeBody([CapsulePart((0, 0, -CAP["L"] / 2), (0, 0, CAP["L"] / 2), CAP["r"],
                                     name="rod")],
                        mass=CAP["M"], inertia=(CAP["I_tr"], CAP["I_tr"], CAP["I_ax"]), name="rod")
    sc.add(rod, position=(0, 0, 0), resting_on="incline", law=Coulomb(mu_s, mu_k))
    return sc, mf.contact.simulate(sc, T)


MU_CAP = 0.2
TH_CAP = cf.cylinder_on_incline(0.1, MU_CAP, MU_CAP, G, CAP["M"], CAP["r"], CAP["I_ax"])["theta_c"]


@pytest.mark.parametrize("theta, mu_k, rolls", [
    (math.radians(20.0), MU_CAP, True),
    (TH_CAP - math.radians(0.01), MU_CAP, True),       # 0.01 deg below tan = 3 mu_s
    (TH_CAP + math.radians(0.01), 0.15, False),        # 0.01 deg above
])
def test_capsule_across_an_incline_rolls_iff_below_its_angle(theta, mu_k, rolls):
    sc, res = _capsule_run(theta, MU_CAP, mu_k)
    c = cf.cylinder_on_incline(theta, MU_CAP, mu_k, G, CAP["M"], CAP["r"], CAP["I_ax"])
    assert c["rolls"] is rolls
    assert res.status == "completed"
    assert [e.kind for e in res.events] == ["stick" if rolls else "slip"] * 2   # both end spheres
    pl = sc.planes[0]
    x, _, _, w = res.body_state(0)
    T = res.t[-1]
    # constant acceleration (measured <= 8e-16 relative)
    assert float((x[-1] - x[0]) @ pl.t1) == pytest.approx(0.5 * c["acc"] * T * T, rel=1e-9)
    assert abs(float((x[-1] - x[0]) @ pl.t2)) <= 1e-12          # no drift along its axis
    assert abs(w[-1, 0]) + abs(w[-1, 1]) <= 1e-9                 # turns about its axis only
    # total friction (split over the two ends) and normal force
    F = res.tau[-1, :, 1:].sum(0)
    assert np.linalg.norm(F) == pytest.approx(c["friction"], rel=1e-9)
    assert res.tau[-1, :, 0].sum() == pytest.approx(CAP["M"] * G * math.cos(theta), rel=1e-9)
    if rolls:
        assert abs(res.E_diss[-1]) <= 1e-12
    assert res.energy_drift <= 1e-12


# ------------------------------------------------------------- sphere in a V-groove
R_G, M_G, BETA = 0.1, 1.0, math.radians(50.0)


def _groove_run(alpha, mu_s, mu_k, T):
    u = np.array([math.cos(alpha), math.sin(alpha), 0.0])       # mid-plane normal
    s = np.array([-math.sin(alpha), math.cos(alpha), 0.0])      # down the groove
    w = np.array([0.0, 0.0, 1.0])
    sc = ContactScene(g=G)
    sc.add_plane("left", (0, 0, 0), math.cos(BETA) * u + math.sin(BETA) * w)
    sc.add_plane("right", (0, 0, 0), math.cos(BETA) * u - math.sin(BETA) * w)
    sc.add(_ball(R_G, M_G), position=(R_G / math.cos(BETA)) * u, law=Coulomb(mu_s, mu_k))
    return sc, mf.contact.simulate(sc, T), s


@pytest.mark.parametrize("alpha_deg, mu, regime", [(20.0, 1.0, "roll"), (20.0, 0.0, "frictionless"),
                                                   (50.0, 0.3, "slide")])
def test_sphere_in_a_v_groove(alpha_deg, mu, regime):
    alpha = math.radians(alpha_deg)
    c = cf.sphere_in_groove(alpha, BETA, mu, mu, G, M_G, R_G)
    sc, res, s = _groove_run(alpha, mu, mu, 0.5)
    assert res.status == "completed"
    assert [e.kind for e in res.events] == ["stick" if regime == "roll" else "slip"] * 2
    x, q, v, w = res.body_state(0)
    T = res.t[-1]
    acc = {"roll": c["acc_roll"], "frictionless": G * math.sin(alpha), "slide": c["acc_slide"]}[regime]
    # constant acceleration along the groove (measured <= 2.2e-16 relative)
    assert float((x[-1] - x[0]) @ s) == pytest.approx(0.5 * acc * T * T, rel=1e-9)
    assert np.linalg.norm((x[-1] - x[0]) - float((x[-1] - x[0]) @ s) * s) <= 1e-12
    wW = _world_omega(q[-1:], w[-1:])[0]
    spin = {"roll": acc * T / (R_G * math.cos(BETA)), "frictionless": 0.0,
            "slide": c["alpha_dot_slide"] * T}[regime]
    np.testing.assert_allclose(wW, [0.0, 0.0, spin], rtol=0, atol=1e-9 * max(1.0, spin))
    # the contact forces (indeterminate when both stick) must sum to M (a - g)
    Ftot = sum(sc.planes[k].B @ res.tau[-1, k] for k in range(2))
    np.testing.assert_allclose(Ftot, M_G * (acc * s - sc.gravity), rtol=0, atol=1e-9 * M_G * G)
    if regime != "roll":        # unique: N0 = M g cos(alpha) / (2 cos(beta)) each
        np.testing.assert_allclose(res.tau[-1, :, 0], c["N0"], rtol=1e-9)
    if regime == "slide":
        assert res.E_diss[-1] > 0
    else:
        assert abs(res.E_diss[-1]) <= 1e-12
    assert res.energy_drift <= 1e-12


def test_sphere_in_a_v_groove_rolls_up_to_the_any_distribution_threshold():
    # Rolling needs F = M (g sin a - a_roll)/2 along the groove at each contact.  With the
    # symmetric normal forces N0 (what elastic contacts would carry) it rolls iff F <= mu N0
    # (alpha_sym = 43.50 deg for mu = 0.3, beta = 50 deg); the engine decides sticking over
    # EVERY distribution of the rigid problem (README, conic.py), and a squeeze of the ball
    # between the planes raises both normal forces, so it rolls up to alpha_any = 45.45 deg.
    # Between the two both rolling and sliding are consistent rigid-body modes; the engine
    # takes rolling (its documented choice).  Decided 1e-3 rad either side of alpha_any.
    mu = 0.3
    c = cf.sphere_in_groove(0.5, BETA, mu, mu, G, M_G, R_G)
    assert math.degrees(c["alpha_sym"]) == pytest.approx(43.4953, abs=1e-3)
    assert math.degrees(c["alpha_any"]) == pytest.approx(45.4536, abs=1e-3)
    for alpha, kind in ((0.5 * (c["alpha_sym"] + c["alpha_any"]), "stick"),
                        (c["alpha_any"] - 1e-3, "stick"), (c["alpha_any"] + 1e-3, "slip")):
        _, res, _ = _groove_run(alpha, mu, mu, 0.05)
        assert res.status == "completed"
        assert [e.kind for e in res.events] == [kind] * 2, (math.degrees(alpha), res.events)


# ------------------------------------------------------------- rocking: exact periods
def _crossings(fn, ts):
    vals = np.array([fn(t) for t in ts])
    out = []
    for i in range(len(ts) - 1):
        if vals[i] == 0.0 or vals[i] * vals[i + 1] < 0:
            out.append(brentq(fn, ts[i], ts[i + 1], xtol=1e-14, rtol=1e-15))
    return np.array(out)


def _tilt(C):
    return math.atan2(C[1, 0], C[0, 0])           # rotation about n3 of b1 (up at rest)


def _period_of(ang, ts, T_cf):
    # released at +th0 at rest: zero crossings at (2k + 1) T / 4
    cr = _crossings(ang, ts)
    assert len(cr) >= 4
    k = np.arange(len(cr))
    return cr, np.max(np.abs(cr - (2 * k + 1) * T_cf / 4)) / T_cf


def _rock_contact(part, M, I, th0, mu):
    sc = ContactScene(g=G)
    sc.add_plane("ground")
    sc.add(CompositeBody([part], mass=M, inertia=I, name="rocker"), position=(0.0, 0.0, 0.0),
           orientation=(math.cos(th0 / 2), 0.0, 0.0, math.sin(th0 / 2)), resting_on="ground",
           law=Coulomb(mu, mu))
    return sc


def _rock_paper(body, law, th0):
    ps = mf.Scene(g=G)
    ps.add(body, law=law, q123_deg=(0.0, 0.0, math.degrees(th0)),
           velocity=None if isinstance(law, mf.laws.Rolling) else (None, 0.0, 0.0))
    return ps


# weighted ball: radius r, mass centre h below its centre, I about the mass centre
WB = dict(M=1.0, r=0.1, h=0.03, I=2e-3, th0=0.3)


@pytest.mark.parametrize("engine, rolling", [("contact", True), ("contact", False),
                                             ("paper", True), ("paper", False)])
def test_weighted_ball_rocks_with_the_exact_large_amplitude_period(engine, rolling):
    p = WB
    c = cf.eccentric_sphere_rocking(p["M"], p["r"], p["h"], p["I"], p["th0"], G, rolling)
    T_cf = c["period"]
    assert abs(T_cf / c["period_small"] - 1) > 1e-3     # amplitude 0.3 rad: really nonlinear
    if engine == "contact":
        sc = _rock_contact(SpherePart(p["r"], centre=(p["h"], 0, 0), name="ball"), p["M"],
                           (p["I"],) * 3, p["th0"], 10.0 if rolling else 0.0)
        res = mf.contact.simulate(sc, 2.1 * T_cf)
        assert res.status == "completed"
        assert [e.kind for e in res.events] == ["stick" if rolling else "slip"]
        ang = lambda t: _tilt(quat_to_C(res.sol(t)[3:7]))  # noqa: E731
        ts = res.t
        assert res.energy_drift <= 1e-10
    else:
        law = mf.laws.Rolling() if rolling else mf.laws.CoulombTwoPhase(0.0, 0.0)
        body = mf.bodies.Sphere(radius=p["r"], h=p["h"], mass=p["M"], inertia=np.eye(3) * p["I"])
        pr = mf.simulate(_rock_paper(body, law, p["th0"]), 2.1 * T_cf, rtol=1e-11, atol=1e-12)
        assert pr.status == "completed"
        ang = lambda t: _tilt(quat_to_C(pr.sol(t)[0:4]))  # noqa: E731
        ts = np.linspace(0.0, pr.t_final, 400)
    # measured <= 1e-10 relative (global error of ~2 periods of a nonlinear swing)
    _, err = _period_of(ang, ts, T_cf)
    assert err <= 1e-8, err


# oblate ellipsoid: vertical semi-axis a < horizontal b, rocking about its third axis
EL = dict(M=1.0, a=0.04, b=0.1, c=0.07, th0=0.4)


@pytest.mark.parametrize("rolling", [True, False])
def test_rocking_quadratures_reduce_to_the_small_amplitude_frequencies(rolling):
    # the helpers' check, no engine: at 1e-4 rad the energy integral gives the textbook
    # omega^2 = M g h / (I + M (r - h)^2) (or M g h / I), M g (b^2/a - a) / (I33 + M a^2)
    # (or / I33); the amplitude correction is O(th0^2) (measured 1.7e-9 .. 6e-8)
    c1 = cf.eccentric_sphere_rocking(WB["M"], WB["r"], WB["h"], WB["I"], 1e-4, G, rolling)
    EL_I33 = EL["M"] * (EL["a"] ** 2 + EL["b"] ** 2) / 5
    c2 = cf.ellipsoid_rocking(EL["M"], EL["a"], EL["b"], EL_I33, 1e-4, G, rolling)
    for c in (c1, c2):
        assert c["period"] == pytest.approx(c["period_small"], rel=2e-7)




@pytest.mark.parametrize("engine, rolling", [("contact", True), ("contact", False),
                                             ("paper", True), ("paper", False)])
def test_ellipsoid_rocks_with_the_exact_large_amplitude_period(engine, rolling):
    p = EL
    a, b, cc, M = p["a"], p["b"], p["c"], p["M"]
    I = np.diag([M * (b * b + cc * cc) / 5, M * (a * a + cc * cc) / 5, M * (a * a + b * b) / 5])
    c = cf.ellipsoid_rocking(M, a, b, I[2, 2], p["th0"], G, rolling)
    T_cf = c["period"]
    assert abs(T_cf / c["period_small"] - 1) > 1e-3
    if engine == "contact":
        sc = _rock_contact(EllipsoidPart((a, b, cc), name="ell"), M, I, p["th0"],
                           10.0 if rolling else 0.0)
        res = mf.contact.simulate(sc, 2.1 * T_cf)
        assert res.status == "completed"
        ang = lambda t: _tilt(quat_to_C(res.sol(t)[3:7]))  # noqa: E731
        ts = res.t
        assert res.energy_drift <= 1e-10
        if not rolling:        # no horizontal force: the mass centre stays on its vertical
            x, _, _, _ = res.body_state(0)
            assert np.max(np.abs(x[:, 1:])) <= 1e-12
    else:
        law = mf.laws.Rolling() if rolling else mf.laws.CoulombTwoPhase(0.0, 0.0)
        pr = mf.simulate(_rock_paper(mf.bodies.Ellipsoid(a, b, cc, 0.0, mass=M, inertia=I), law,
                                     p["th0"]), 2.1 * T_cf, rtol=1e-11, atol=1e-12)
        assert pr.status == "completed"
        ang = lambda t: _tilt(quat_to_C(pr.sol(t)[0:4]))  # noqa: E731
        ts = np.linspace(0.0, pr.t_final, 400)
    _, err = _period_of(ang, ts, T_cf)     # measured <= 3e-11 relative
    assert err <= 1e-8, err


# ------------------------------------------------------------- heavy top, frictionless floor
TOP = dict(M=0.2, rho=0.02, l=0.012, I3=3e-5, I1=4e-5, theta=math.radians(30.0), w3=200.0)


@pytest.mark.parametrize("engine", ["contact", "paper"])
def test_heavy_top_on_a_frictionless_floor_precesses_steadily(engine):
    p = TOP
    c = cf.top_steady_precession(p["M"], p["l"], p["I1"], p["I3"], p["theta"], p["w3"], G)
    Om, th = c["Omega"], p["theta"]
    C0 = np.array([[math.cos(th), -math.sin(th), 0.0], [math.sin(th), math.cos(th), 0.0],
                   [0.0, 0.0, 1.0]])              # b1 (the axis) tilted by theta towards n2
    wB = C0.T @ (Om * np.array([1.0, 0.0, 0.0]) + c["spin"] * C0[:, 0])
    T = 2 * math.pi / Om                            # one precession (1.56 s)
    if engine == "contact":
        # the tip: a sphere of radius rho whose centre is l below the mass centre on the axis
        sc = ContactScene(g=G)
        sc.add_plane("ground")
        top = CompositeBody([SpherePart(p["rho"], centre=(-p["l"], 0, 0), name="tip")],
                            mass=p["M"], inertia=(p["I3"], p["I1"], p["I1"]), name="top")
        sc.add(top, position=(0, 0, 0), orientation=C0, omega=wB, resting_on="ground",
               law=Coulomb(0.0, 0.0))
        res = mf.contact.simulate(sc, T)
        assert res.status == "completed"
        x, q, _, _ = res.body_state(0)
        ts, quats = res.t, q
        # N = M g throughout, the mass centre at rest (measured 2e-11 N relative, 2.9e-9 m)
        np.testing.assert_allclose(res.tau[:, 0, 0], c["normal"], rtol=1e-8)
        assert np.max(np.abs(x - x[0])) <= 1e-7
        assert res.energy_drift <= 1e-10
    else:
        # the paper's Sphere: the mass centre h = -l from the sphere's centre along -b1
        ps = mf.Scene(g=G)
        ps.add(mf.bodies.Sphere(radius=p["rho"], h=-p["l"], mass=p["M"],
                                inertia=np.diag([p["I3"], p["I1"], p["I1"]])),
               law=mf.laws.CoulombTwoPhase(0.0, 0.0),
               quaternion=(math.cos(th / 2), 0.0, 0.0, math.sin(th / 2)),
               omega=wB, velocity=(0.0, 0.0, 0.0))
        pr = mf.simulate(ps, T, rtol=1e-11, atol=1e-12)
        assert pr.status == "completed"
        ts = np.linspace(0.0, pr.t_final, 301)
        Y = pr.sol(ts)
        quats = Y[0:4].T
        assert np.max(np.abs(Y[7:10])) <= 1e-9        # mass centre at rest
    b1 = np.array([quat_to_C(qq)[:, 0] for qq in quats])
    tilt = np.arccos(np.clip(b1[:, 0], -1.0, 1.0))
    az = np.unwrap(np.arctan2(b1[:, 2], b1[:, 1]))
    # steady: tilt constant, azimuth Omega t (measured 3.4e-10 / 3.8e-9 rad over 3
    # precessions on the contact engine, 4e-11 / 4e-10 on the paper's; the bound covers the
    # integration error of a 200 rad/s spin over one precession)
    assert np.max(np.abs(tilt - th)) <= 1e-8
    assert np.max(np.abs(az - az[0] - Om * ts)) <= 1e-7


# ------------------------------------------------------------- bouncing on a frictionless incline
def test_ball_bouncing_down_a_frictionless_incline():
    # Normal motion = a bouncing ball under g cos(alpha); the slide along the slope is
    # s = 1/2 g sin(alpha) t^2 throughout (frictionless impacts leave v_t); no spin.
    alpha, e, h = math.radians(25.0), 0.6, 0.3
    R, M = 0.1, 1.0
    sc = ContactScene(g=G)
    pl = Plane.incline("incline", alpha)
    sc.planes.append(pl)
    sc.add(_ball(R, M), position=R * pl.normal + h * np.array([1.0, 0.0, 0.0]),
           law=Coulomb(0.0, 0.0))                    # dropped from h vertically above
    sc.impact_law = NewtonCoulomb(e, 1e-3)
    gn = G * math.cos(alpha)
    t0 = math.sqrt(2 * h * math.cos(alpha) / gn)
    V = gn * t0
    t_imp = [t0 + 2 * V * e * (1 - e**j) / ((1 - e) * gn) for j in range(40)]
    t_inf = t0 * (1 + 2 * e / (1 - e))
    J = math.ceil(math.log(1e-3 / V) / math.log(e))   # first approach below v_rest: closes
    res = mf.contact.simulate(sc, 1.5)
    assert res.status == "completed"
    imp = res.events_of("impact")
    assert len(imp) == J + 1
    for j, ev in enumerate(imp):
        # touch-downs on exact ballistic polynomials (measured 2.6e-11 s, 1e-10 m/s)
        assert abs(ev.t - t_imp[j]) <= 1e-9
        assert abs(ev.info["approach_speed"] - V * e**j) <= 1e-9
    rest = res.events_of("rest")
    assert len(rest) == 1 and 0 < t_inf - rest[0].t <= 2 * e * 1e-3 / (gn * (1 - e))
    x, _, _, w = res.body_state(0)
    np.testing.assert_allclose((x - x[0]) @ pl.t1, 0.5 * G * math.sin(alpha) * res.t**2,
                               rtol=0, atol=1e-10)
    assert np.max(np.abs((x - x[0]) @ pl.t2)) <= 1e-12
    assert np.max(np.abs(w)) <= 1e-12
    # every bit of the normal kinetic energy at the first impact is lost, nothing else
    assert res.E_diss[-1] == pytest.approx(0.5 * M * V * V, rel=1e-9)
    assert res.energy_drift <= 1e-12


# ------------------------------------------------------------- oblique impact, unequal spheres
def test_oblique_frictionless_impact_of_unequal_free_spheres():
    rA, rB, mA, mB, e = 0.05, 0.08, 0.3, 0.7, 0.6
    xA, xB = np.zeros(3), np.array([0.05, 0.6, -0.04])
    vA, vB = np.array([0.1, 1.5, 0.2]), np.array([-0.05, -0.3, 0.1])
    wA = np.array([1.0, -2.0, 3.0])
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))        # never touched
    sc.add(CompositeBody([SpherePart(rA, mass=mA, name="s")], name="A"), position=xA,
           velocity=vA, omega=wA)
    sc.add(CompositeBody([SpherePart(rB, mass=mB, name="s")], name="B"), position=xB, velocity=vB)
    add_body_contact(sc, "A", "B", e_n=e)
    d0, wrel, S = xB - xA, vB - vA, rA + rB
    a_, b_, c_ = wrel @ wrel, 2 * d0 @ wrel, d0 @ d0 - S * S
    tc = (-b_ - math.sqrt(b_ * b_ - 4 * a_ * c_)) / (2 * a_)
    n = (d0 + wrel * tc) / S
    vn = (vA - vB) @ n
    mred = 1.0 / (1 / mA + 1 / mB)
    P = (1 + e) * mred * vn
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    hit = res.events_of("impact")
    assert len(hit) == 1
    assert hit[0].t == pytest.approx(tc, abs=1e-12)
    assert hit[0].info["impulse"][0] == pytest.approx(P, rel=1e-12)
    # measured <= 1.8e-15 m/s
    np.testing.assert_allclose(res.body_state("A")[2][-1], vA - P / mA * n, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.body_state("B")[2][-1], vB + P / mB * n, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.body_state("A")[3][-1], wA, rtol=0, atol=1e-12)  # no torque
    assert res.E_diss[-1] == pytest.approx(0.5 * (1 - e * e) * mred * vn * vn, rel=1e-12)


# ------------------------------------------------------------- a ball rolling into a cushion
CUSH = dict(R=0.05, M=0.2, v0=1.0, mu=0.2, D=0.3)


def _cushion(e, mu_wall, floor=True):
    p = CUSH
    sc = ContactScene(g=G) if floor else ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("ground", (0, 0, 0), (1, 0, 0))
    sc.add_plane("wall", (0, p["D"], 0), (0, -1, 0))
    sc.add(_ball(p["R"], p["M"]), position=(p["R"] + (0.0 if floor else 1e-3), 0, 0),
           velocity=(0, p["v0"], 0), omega=(0, 0, p["v0"] / p["R"]),     # rolling along +n2
           law=Coulomb(p["mu"], p["mu"]))
    sc.set_law(Coulomb(mu_wall, mu_wall), plane="wall")
    set_impact(sc, f"newton:{e}", plane="wall")
    set_impact(sc, "newton:0", plane="ground")
    return sc


@pytest.mark.parametrize("e", [1.0, 0.5])
def test_ball_rolling_into_a_frictionless_cushion_rolls_back(e):
    p = CUSH
    c = cf.ball_into_cushion(p["v0"], e, 0.0, p["mu"], G, p["M"], p["R"])
    res = mf.contact.simulate(_cushion(e, 0.0), 1.0)
    assert res.status == "completed"
    assert [(ev.kind, ev.contact) for ev in res.events] == [
        ("stick", "ball/ball@ground"), ("impact", "ball/ball@wall"), ("slip", "ball/ball@ground"),
        ("stick", "ball/ball@ground")]
    t_hit = (p["D"] - p["R"]) / p["v0"]
    assert res.events[1].t == pytest.approx(t_hit, abs=1e-12)
    assert res.events[1].info["impulse"][0] == pytest.approx(c["P_n"], rel=1e-12)
    assert res.events[3].t == pytest.approx(t_hit + c["t_roll"], abs=1e-10)
    _, _, v, _ = res.body_state(0)
    np.testing.assert_allclose(v[-1], [0.0, c["v_final"], 0.0], rtol=0, atol=1e-12)
    # lost: the impact's (1 - e^2)/2 M v0^2 and the floor's slip; what is left rolls
    T0 = 0.7 * p["M"] * p["v0"] ** 2
    assert res.E_diss[-1] == pytest.approx(T0 - 0.7 * p["M"] * c["v_final"] ** 2, rel=1e-9)


@pytest.mark.parametrize("e", [1.0, 0.5])
def test_ball_in_flight_into_a_rough_wall_takes_stronges_sticking_impulse(e):
    # the reference for the next test: the same ball and spin, no gravity, 1 mm off the floor
    p = CUSH
    c = cf.ball_into_cushion(p["v0"], e, 0.3, p["mu"], G, p["M"], p["R"])
    assert c["sticks"]
    res = mf.contact.simulate(_cushion(e, 0.3, floor=False), 0.26)
    hit = res.events_of("impact")
    assert len(hit) == 1 and hit[0].contact == "ball/ball@wall"
    P = hit[0].info["impulse"]
    assert P[0] == pytest.approx(c["P_n"], rel=1e-12)
    # Stronge's slide is integrated at rtol 1e-13 with an event at v_t = 0 (measured 1e-15)
    assert math.hypot(P[1], P[2]) == pytest.approx(c["P_t"], rel=1e-9)


@pytest.mark.parametrize("e", [1.0, 0.5])
def test_ball_rolling_into_a_rough_cushion_takes_stronges_sticking_impulse(e):
    """Rolling at v0 into a wall with mu = 0.3 at the centre's height (a billiard cushion).

    The wall's contact point slides down at v0 (the rolling spin); the floor is touching but
    not driven in, so it takes no impulse (measured: none).  A sphere's contact is
    uncoupled, so Stronge, Poisson (Routh) and Newton agree: the slide stops during
    compression (after 0.19 of the 0.2 N s compression impulse) and the contact stays stuck
    (``K_tn = 0``): upward impulse ``v0 / K_t = 2/7 M v0``; the ball leaves the floor at 2/7
    v0 and lands ``2 P_t / (M g)`` later.  The same ball in flight gets exactly that (test
    above).  On the floor the candidates are two; ``impacts/_body.py::resolve_body`` took
    the "several contacts" branch (fixed: one striking contact that drives no touching one
    in takes the law's one-contact impulse): compression = the inelastic Coulomb impact (right:
    2/7 M v0), restitution = ``e_n`` times every compression impulse *including the
    friction part*, so a contact that stuck gets ``(1 + e_n)`` times its sticking impulse
    and leaves the wall slipping upward at ``e_n v0``: a tangential restitution ``e_t =
    e_n`` that no law here states, switched on by a contact that takes no impulse.
    """
    p = CUSH
    c = cf.ball_into_cushion(p["v0"], e, 0.3, p["mu"], G, p["M"], p["R"])
    res = mf.contact.simulate(_cushion(e, 0.3), 0.45)
    assert res.status == "completed"
    hit = [ev for ev in res.events_of("impact") if ev.contact == "ball/ball@wall"]
    assert len(hit) == 1
    P = hit[0].info["impulse"]
    assert P[0] == pytest.approx(c["P_n"], rel=1e-12)
    assert math.hypot(P[1], P[2]) == pytest.approx(c["P_t"], rel=1e-9)
    land = [ev for ev in res.events_of("impact") if ev.contact == "ball/ball@ground"]
    assert land and land[0].t == pytest.approx(hit[0].t + c["flight"], abs=1e-9)


# ------------------------------------------------------------- the Zeno point with the guard off
def _zeno_off(t_end):
    from multifric.contact import scenes as cs
    sc = cs.build("bouncing-ball", v_rest=0.0)          # 1 m, e_n = 0.5, guard off
    return sc, mf.contact.simulate(sc, t_end)


def test_bouncing_ball_without_the_zeno_guard_passes_the_accumulation_point():
    # With v_rest = 0 every impact is Newton's; once the approach speed is below
    # Tolerances.v_impact (1e-6 m/s) they are logged "touch-down" (still with e_n), and below
    # Tolerances.v (1e-8 m/s) the contact closes.  It must not stall at t_inf.
    sc, res = _zeno_off(1.5)
    from multifric.contact import scenes as cs
    c = cs.bouncing_ball.closed_form(sc.params)
    assert res.status == "completed"
    imp = res.events_of("impact")
    # impacts j = 0, 1, ... while the approach v0 e^j exceeds 1e-6 m/s: ceil(ln(1e-6/v0)/ln e)
    # = ceil(22.08) = 23
    assert len(imp) == math.ceil(math.log(1e-6 / c["v0"]) / math.log(0.5)) == 23
    e = 0.5
    for j, ev in enumerate(imp):
        tj = c["t0"] + 2 * (c["v0"] / G) * e * (1 - e**j) / (1 - e)
        assert abs(ev.t - tj) <= 1e-9                    # measured 2.2e-11 s
    assert res.events[-1].kind == "stick"
    # ends within 1e-8 s of t_inf (measured +6.4e-10 s: the last flights are at round-off
    # of the position, 1e-17 m, where x + v^2/2g is no longer kept)
    assert abs(res.events[-1].t - c["t_inf"]) <= 1e-8
    assert res.n_events <= 40
    assert res.E_diss[-1] == pytest.approx(sc.params["M"] * G * sc.params["h0"], rel=1e-8)


def test_bouncing_ball_without_the_zeno_guard_rests_on_the_ground():
    """Closed form: after t_inf the ball rests, gap 0, speed 0, E_diss = M g h0 for ever.

    The last Newton rebound (approach 1.58e-8 m/s > Tolerances.v, rebound 7.9e-9 m/s <
    Tolerances.v) leaves the contact a candidate, and the acceleration-level mode search of
    ``engine._event_at`` closes it (``stick``) without removing the normal speed
    (``_zero_slip_body`` removes only the tangential slip of a contact entering stick; the
    Zeno guard's inelastic impact would have zeroed it).  Sticking holds the normal
    *acceleration* at 0, so the ball moves up at 7.9e-9 m/s with the contact closed and
    ``tau1 = M g``; the gap grew linearly and nothing ever reopened or re-closed it
    (fixed: a contact closing with a normal speed has it removed by the least-energy
    impulse of ``engine._zero_slip_body``, its energy to E_diss).
    """
    sc, res = _zeno_off(20.0)
    assert res.status == "completed"
    k = 0
    assert res.phase[-1, k] == "stick"
    assert abs(res.gap[-1, k]) <= Tolerances().gap
    assert abs(res.y[-1, 7]) <= 1e-12                    # normal speed of a resting ball
    assert np.min(np.diff(res.E_diss)) >= -1e-12         # friction and impacts only dissipate
