"""Textbook closed forms with several contacts and several bodies (physics audit, round 2).

Situations the other tests do not cover (closed forms in
:mod:`multifric.benchmarks.closed_forms_multi`):

* a rigid block on four sphere feet on an incline: at rest (tan < mu_s) and sliding (a = g
  (sin - mu_k cos)) with the front / back normal forces of the moment balance; a tall one
  (b/h < mu_s) tips about its front feet before it can slide (threshold tan = b/h 0.01 deg
  either side, the pivot forces and the initial angular acceleration);
* a ball spinning in the corner of a floor and a wall (two slipping contacts that press each
  other): N_f = m g / (1 + mu1 mu2), N_w = mu1 N_f, linear spin-down;
* a dumbbell spinning about the vertical on the floor: linear spin-down, fixed centre;
* a ball on a *free* ball on the ground released off-centre, frictionless everywhere and
  rolling everywhere: forces, the path phi'^2(phi) and the separation angle from the
  two-degree-of-freedom Lagrangian (a conserved momentum);
* a block on a block on an incline (body pairs and plane contacts in one island): which
  slides first, mu1 against mu2, and the accelerations;
* a row of touching balls of unequal masses struck at one end (a heavy striker stops dead in
  the simultaneous law): simultaneous and sequential laws, e = 1 and 0.5;
* a stun cut shot with ball-ball friction on the cloth: the cut-induced throw.

Forces compared are those rigid-body dynamics determines: with several sticking (or
slipping) feet only sums over the feet of one side are (the engine reports minimum-norm or
largest-margin members of the family, README "Many contacts").

Tolerances: runs at the engine's default rtol 1e-10 / atol 1e-12.  Static and
constant-acceleration motions are polynomials DOP853 integrates to round-off, and forces
come from one linear solve at a state: 1e-9 relative leaves >= 3 digits over the measured
1e-16..1e-12.  Events on such motions are located to ~1e-12 s (1e-9 s asserted).  The
nonlinear motions (the balls' separation) carry the global integration error at rtol 1e-10
(measured <= 1e-10): 1e-8 asserted.  Two looser bounds are the engine's documented slip
direction (``system.slip_axis``, off by at most (v_dir/|v_t|)^2 rad; v_dir/|v_t| before
2026-12-17, when the spinning dumbbell's forces needed 1e-6) and the stacked blocks' drift
across the slope (1e-10 m).  Measured values are in
the docstrings or comments.

Two tests found real disagreements, diagnosed in their docstrings: the stun cut shot's
throw on the cloth (fixed in ``impacts/pairs.py::island_impact``: one striking contact
takes its law's one-contact impulse) and the stacked blocks at rest (fixed in
``island.py``: the conic distribution of redundant island forces, ``solve_island(...,
conic=True)``, and the all-sticking mode where the search finds none, ``_rest_mode``).
"""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.benchmarks import closed_forms_multi as cf
from multifric.contact import (CapsulePart, CompositeBody, ContactScene, Coulomb, Plane,
                               SpherePart, frictionless)
from multifric.contact.bodycontact import add_body_contact

G = 9.81


def _incline_frame(theta):
    """Body -> world for a body on Plane.incline(theta): b1 the normal, b2 downhill, b3 = n3."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ball(R, M, name, part="ball"):
    I = 0.4 * M * R * R
    return CompositeBody([SpherePart(R, name=part)], mass=M, inertia=(I, I, I), name=name)


# ------------------------------------------------------------- a block on four feet
BLK = dict(M=3.0, c=0.15, hf=0.25, rf=0.02, I=(0.05, 0.045, 0.04))    # I3: lateral axis
BLK["h"] = BLK["hf"] + BLK["rf"]                                       # 0.27 m
FRONT, BACK = ("fFL", "fFR"), ("fBL", "fBR")


def _block(theta, mu_s, mu_k, b, T):
    """Four sphere feet at (-hf, +-b, +-c) in the body frame (b2 downhill): F front, B back."""
    p = BLK
    sc = ContactScene(g=G)
    sc.planes.append(Plane.incline("incline", theta))
    feet = [SpherePart(p["rf"], (-p["hf"], sb * b, sz * p["c"]),
                       name=f"f{'F' if sb > 0 else 'B'}{'L' if sz > 0 else 'R'}")
            for sb in (1, -1) for sz in (1, -1)]
    sc.add(CompositeBody(feet, mass=p["M"], inertia=p["I"], name="block"),
           orientation=_incline_frame(theta), resting_on="incline", law=Coulomb(mu_s, mu_k))
    return sc, mf.contact.simulate(sc, T)


def _side(res, feet, i=-1):
    """(sum of normal forces, vector sum of (t1, t2) friction) over ``feet`` at sample i."""
    ks = [res.k(f"block/{f}@incline") for f in feet]
    return float(res.tau[i, ks, 0].sum()), res.tau[i, ks, 1:].sum(0)


@pytest.mark.parametrize("theta_deg, mu_s, mu_k, regime", [(20.0, 0.5, 0.5, "rest"),
                                                           (30.0, 0.5, 0.4, "slide")])
def test_block_on_four_feet_front_and_back_forces(theta_deg, mu_s, mu_k, regime):
    # b/h = 0.2/0.27 = 0.74 > mu_s: it slides (or rests), it cannot tip
    theta, b, p = math.radians(theta_deg), 0.2, BLK
    c = cf.block_on_incline(theta, mu_s, mu_k, G, p["M"], b, p["h"], p["I"][2])
    assert c["regime"] == regime
    sc, res = _block(theta, mu_s, mu_k, b, 0.5)
    assert res.status == "completed"
    kind = "stick" if regime == "rest" else "slip"
    # each foot sticks (slips) from the start; sliding, the mode search may start on three
    # slipping feet with the fourth touching at zero force (the four normal forces have a
    # one-parameter family), which re-closes at a round-off gap (-4e-18 m) a few ms later
    # as a touch-down without approach speed: the rigid-body answer either way
    assert {e.contact for e in res.events if e.kind == kind} == {
        f"block/{f}@incline" for f in FRONT + BACK}
    assert {e.kind for e in res.events} <= {kind, "touch-down"}
    pl = sc.planes[0]
    x, _, _, w = res.body_state(0)
    T = res.t[-1]
    d = x[-1] - x[0]
    if regime == "rest":
        assert np.linalg.norm(d) <= 1e-12                      # measured 9e-16 m
    else:                                                      # measured 2e-16 relative
        assert float(d @ pl.t1) == pytest.approx(0.5 * c["acc"] * T * T, rel=1e-9)
        assert abs(float(d @ pl.t2)) <= 1e-12
    assert np.max(np.abs(w)) <= 1e-9                           # does not turn
    for i in (0, -1):                                          # at the start and the end
        Nf, Ff = _side(res, FRONT, i)
        Nb, Fb = _side(res, BACK, i)
        # determined by the pitch balance (each foot's own share is not): measured <= 6e-15
        assert Nf == pytest.approx(c["N_front"], rel=1e-9)
        assert Nb == pytest.approx(c["N_back"], rel=1e-9)
        Ft = Ff + Fb                                           # up the slope: -t1
        np.testing.assert_allclose(Ft, [-c["F"], 0.0], rtol=0, atol=1e-9 * p["M"] * G)
    if regime == "rest":
        assert abs(res.E_diss[-1]) <= 1e-12
    assert res.energy_drift <= 1e-12


TIP = dict(b=0.1, mu_s=0.6, mu_k=0.5)      # b/h = 0.370 < mu_s: tips at 20.32 deg, not 30.96


@pytest.mark.parametrize("d_deg, regime", [(-0.01, "rest"), (0.01, "tip"), (0.5, "tip")])
def test_tall_block_tips_about_its_front_feet_before_it_slides(d_deg, regime):
    p, q = BLK, TIP
    th_tip = math.atan2(q["b"], p["h"])
    assert math.tan(th_tip) < q["mu_s"]                        # tipping comes first
    theta = th_tip + math.radians(d_deg)
    c = cf.block_on_incline(theta, q["mu_s"], q["mu_k"], G, p["M"], q["b"], p["h"], p["I"][2])
    assert c["regime"] == regime
    sc, res = _block(theta, q["mu_s"], q["mu_k"], q["b"], 0.05)
    assert res.status == "completed"
    Nf, Ff = _side(res, FRONT, 0)
    Nb, _ = _side(res, BACK, 0)
    x, _, _, w = res.body_state(0)
    if regime == "rest":
        assert [e.kind for e in res.events] == ["stick"] * 4
        assert np.max(np.abs(x - x[0])) <= 1e-12 and np.max(np.abs(w)) <= 1e-12
        # the back feet carry almost nothing (7.4e-3 N of 27.6 N): measured 1.6e-15 N off
        assert Nb == pytest.approx(c["N_back"], abs=1e-9 * p["M"] * G)
        assert Nf == pytest.approx(c["N_front"], rel=1e-9)
        return
    # the back feet open at once, the front ones stick (no slip): it pivots
    assert c["pivot_sticks"]
    assert [(e.kind, e.contact) for e in res.events] == [("stick", f"block/{f}@incline")
                                                         for f in FRONT]
    for f in BACK:
        k = res.k(f"block/{f}@incline")
        assert np.all(res.phase[:, k] == "open") and res.gap[-1, k] > 0
    # the pivot's forces at the start: one linear solve (measured <= 6e-16 relative)
    assert Nf == pytest.approx(c["N_front"], rel=1e-9)
    np.testing.assert_allclose(Ff, [-c["F"], 0.0], rtol=0, atol=1e-9 * p["M"] * G)
    # the initial angular acceleration about b3 (forward: + b1 x b2), from the dense output
    # at 1e-6 s (omega = alpha t + O(t^3) from rest: measured 4.6e-12 relative)
    t1 = 1e-6
    assert res.sol(t1)[12] / t1 == pytest.approx(c["alpha"], rel=1e-8)
    assert res.energy_drift <= 1e-10


# ------------------------------------------------------------- a ball spinning in a corner
COR = dict(R=0.1, m=2.0, w0=20.0, mu1=0.3, mu2=0.5)


def test_ball_spinning_in_a_corner_presses_into_the_wall_and_stops():
    p = COR
    I = 0.4 * p["m"] * p["R"] ** 2
    c = cf.ball_in_corner(p["m"], p["R"], I, G, p["mu1"], p["mu2"], p["w0"])
    sc = ContactScene(g=G)
    sc.add_plane("floor", (0, 0, 0), (1, 0, 0))
    sc.add_plane("wall", (0, 0, 0), (0, 1, 0))
    # omega = -w0 n3: the floor contact point moves away from the wall (+n2), the wall's down
    sc.add(_ball(p["R"], p["m"], "ball"), position=(p["R"], p["R"], 0), omega=(0, 0, -p["w0"]))
    sc.set_law(Coulomb(p["mu1"], p["mu1"]), plane="floor")
    sc.set_law(Coulomb(p["mu2"], p["mu2"]), plane="wall")
    res = mf.contact.simulate(sc, 2 * c["t_stop"])
    assert res.status == "completed"
    assert [(e.kind, e.surface) for e in res.events] == [("slip", "floor"), ("slip", "wall"),
                                                        ("stick", "floor"), ("stick", "wall")]
    # the stop: an event on a linear spin (measured 2e-16 s)
    assert res.events[2].t == pytest.approx(c["t_stop"], abs=1e-9)
    kf, kw = res.k("ball/ball@floor"), res.k("ball/ball@wall")
    # while both slip (unique forces; measured <= 4e-16 relative); the stop event's stick
    # side can fall a few 1e-16 s before t_stop (on an AMD EPYC with AVX2 kernels it does)
    sl = res.t < min(c["t_stop"], res.events[2].t)
    np.testing.assert_allclose(res.tau[sl, kf, 0], c["N_floor"], rtol=1e-9)
    np.testing.assert_allclose(res.tau[sl, kw, 0], c["N_wall"], rtol=1e-9)
    np.testing.assert_allclose(np.hypot(res.tau[sl, kf, 1], res.tau[sl, kf, 2]), c["F_floor"],
                               rtol=1e-9)
    np.testing.assert_allclose(np.hypot(res.tau[sl, kw, 1], res.tau[sl, kw, 2]), c["F_wall"],
                               rtol=1e-9)
    x, _, _, w = res.body_state(0)
    assert np.max(np.abs(x - x[0])) <= 1e-12                   # the centre stays (1e-16 m)
    np.testing.assert_allclose(w[sl, 2], -p["w0"] + c["spin_dec"] * res.t[sl], rtol=0,
                               atol=1e-9 * p["w0"])
    assert np.max(np.abs(w[-1])) <= 1e-12                      # at rest after the stop
    # after the stop the squeeze into the corner is indeterminate; the sum is not
    Ftot = sc.planes[0].B @ res.tau[-1, kf] + sc.planes[1].B @ res.tau[-1, kw]
    np.testing.assert_allclose(Ftot, -p["m"] * sc.gravity, rtol=0, atol=1e-9 * p["m"] * G)
    assert res.E_diss[-1] == pytest.approx(c["E_diss"], rel=1e-9)
    assert res.energy_drift <= 1e-12


# ------------------------------------------------------------- a dumbbell spinning on the floor
def test_dumbbell_spinning_about_the_vertical_stops_linearly():
    R, m, d, w0, mu = 0.05, 1.0, 0.2, 15.0, 0.3
    sc = ContactScene(g=G)
    sc.add_plane("floor")
    db = CompositeBody([SpherePart(R, (0, 0, -d), mass=m, name="a"),
                        SpherePart(R, (0, 0, d), mass=m, name="b")], name="dumbbell")
    sc.add(db, position=(R, 0, 0), omega=(w0, 0, 0), law=Coulomb(mu, mu))
    I_vert = db.inertia[0, 0]
    assert I_vert == pytest.approx(2 * (0.4 * m * R * R + m * d * d), rel=1e-14)
    c = cf.dumbbell_spin(2 * m, I_vert, d, mu, G, w0)
    res = mf.contact.simulate(sc, 1.2 * c["t_stop"])
    assert res.status == "completed"
    assert [e.kind for e in res.events] == ["slip", "slip", "stick", "stick"]
    # measured 2.0e-15 s (4.3e-12 s with the direction bias v_dir/|v_t| before 2026-12-17)
    assert res.events[2].t == pytest.approx(c["t_stop"], abs=1e-11)
    # the slip's samples (the stick event's stick side can fall a few 1e-15 s before t_stop)
    sl = res.t < min(c["t_stop"], res.events[2].t)
    x, _, _, w = res.body_state(0)
    np.testing.assert_allclose(w[sl, 0], w0 - c["spin_dec"] * res.t[sl], rtol=0, atol=1e-9 * w0)
    assert np.max(np.abs(w[sl, 1:])) <= 1e-9                   # no roll or pitch (1e-13)
    assert np.max(np.abs(x - x[0])) <= 1e-12                   # the friction forces cancel
    for part in ("a", "b"):
        k = res.k(f"dumbbell/{part}@floor")
        # the friction direction of a turning slip is off v_t/|v_t| by at most
        # (v_dir/|v_t|)^2 = 1e-13 rad (system.slip_axis), whose moment about the mass centre
        # shifts the split of the normal forces by ~R F (v_dir/|v_t|)^2 / d: measured 5.6e-14
        # relative (4.3e-8 with the former bias v_dir/|v_t|); 1e-10 leaves round-off room
        np.testing.assert_allclose(res.tau[sl, k, 0], c["N_each"], rtol=1e-10)
        Ft = np.hypot(res.tau[sl, k, 1], res.tau[sl, k, 2])
        np.testing.assert_allclose(Ft, c["F_each"], rtol=1e-10)
        np.testing.assert_allclose(Ft, mu * res.tau[sl, k, 0], rtol=1e-12)    # on the cone
    assert res.E_diss[-1] == pytest.approx(c["E_diss"], rel=1e-9)
    assert res.energy_drift <= 1e-12


# ------------------------------------------------------------- a ball on a free ball
STK = dict(R1=0.1, M=1.5, R2=0.06, m=0.5, phi0=0.3)


def _ball_on_ball(rough, T):
    p = STK
    law = Coulomb(math.inf) if rough else frictionless()
    L = p["R1"] + p["R2"]
    sc = ContactScene(g=G)
    sc.add_plane("ground")
    sc.add(_ball(p["R1"], p["M"], "low", "s"), position=(p["R1"], 0, 0), law=law)
    sc.add(_ball(p["R2"], p["m"], "top", "s"),
           position=(p["R1"] + L * math.cos(p["phi0"]), L * math.sin(p["phi0"]), 0), law=law)
    add_body_contact(sc, "low", "top", law=law)
    return sc, mf.contact.simulate(sc, T)


@pytest.mark.parametrize("rough", [False, True], ids=["frictionless", "rolling"])
def test_ball_on_a_free_ball_forces_path_and_separation_angle(rough):
    p = STK
    I1, I2 = 0.4 * p["M"] * p["R1"] ** 2, 0.4 * p["m"] * p["R2"] ** 2
    c = cf.ball_on_ball(p["M"], p["R1"], I1, p["m"], p["R2"], I2, p["phi0"], G, rough)
    L = c["L"]
    f0 = c["forces"](p["phi0"])
    if not rough:   # the textbook forms: N0 and the cubic mu cos^3 - 3 cos + 2 cos phi0 = 0
        M, m, ph = p["M"], p["m"], p["phi0"]
        assert f0["N"] == pytest.approx(M * m * G * math.cos(ph) / (M + m * math.sin(ph) ** 2),
                                        rel=1e-13)
        cs = math.cos(c["phi_sep"])
        assert m / (M + m) * cs ** 3 - 3 * cs + 2 * math.cos(ph) == pytest.approx(0, abs=1e-14)
    sc, res = _ball_on_ball(rough, c["phi_sep"] + 0.1 if rough else 0.25)
    assert res.status == "completed"
    lo = res.events_of("lift-off", "low/s~top/s")
    assert len(lo) == 1
    # the forces at the release: one solve (measured <= 3e-15 relative)
    kg = res.k("low/s@ground")
    assert res.bb_tau[0, 0, 0] == pytest.approx(f0["N"], rel=1e-9)
    assert math.hypot(*res.bb_tau[0, 0, 1:]) == pytest.approx(abs(f0["F"]), abs=1e-9 * p["m"] * G)
    assert res.tau[0, kg, 0] == pytest.approx(f0["N_g"], rel=1e-9)
    assert math.hypot(*res.tau[0, kg, 1:]) == pytest.approx(abs(f0["F_g"]), abs=1e-9 * p["M"] * G)
    # the path: phi'^2(phi) and the lower ball's speed at every sample while in contact
    # (nonlinear: the global error at rtol 1e-10, measured <= 3e-10 relative)
    yl, yt = res.y[:, 0:13], res.y[:, 13:26]
    before = (res.t > 0) & (res.t < lo[0].t)
    for i in np.flatnonzero(before):
        r = yt[i, :3] - yl[i, :3]
        phi = math.atan2(r[1], r[0])
        vr = yt[i, 7:10] - yl[i, 7:10]
        assert (vr @ vr) / L**2 == pytest.approx(c["phid2"](phi), rel=1e-8)
        assert yl[i, 8] == pytest.approx(c["xdot"](phi), rel=1e-8)
    # the separation: cos(phi) at the lift-off event (measured 1.0e-12 frictionless, 3.9e-12
    # rolling) and the lower ball's speed there (1.6e-10, 7.6e-11 relative)
    y = res.sol(lo[0].t)
    r = y[13:16] - y[0:3]
    assert r[0] / L == pytest.approx(math.cos(c["phi_sep"]), abs=1e-8)
    assert y[8] == pytest.approx(c["xdot"](c["phi_sep"]), rel=1e-8)
    if rough:       # rolling on the ground: omega1 R1 = x' about n3 (x along n2, up n1)
        assert y[12] * p["R1"] == pytest.approx(y[8], rel=1e-8)
    else:           # no friction: no spin at all
        assert np.max(np.abs(res.y[:, 10:13])) <= 1e-12           # measured 1.9e-15 rad/s
        assert np.max(np.abs(res.y[:, 23:26])) <= 1e-12
    assert res.energy_drift <= 1e-9


# ------------------------------------------------------------- a block on a block on an incline
SLED = dict(mA=1.0, mB=2.0, rf=0.02, hB=0.05, bB=0.2, cB=0.15, rr=0.015, zr=0.03, Lr=0.35,
            cR=0.12, ra=0.02, hA=0.04, bA=0.1)


def _stack_run(theta, mu1, mu2, T, **kw):
    """A (four sphere feet) on B's two capsule rails along the slope; B on four sphere feet.

    Each of A's feet on its rail is a sphere-capsule body pair (friction mu1); B's feet take
    mu2.  The rails are straight along the fall line, so A slides on them as on a plane."""
    p = SLED
    sc = ContactScene(g=G)
    sc.planes.append(Plane.incline("incline", theta))
    C = _incline_frame(theta)
    sgn = ((1, 1), (1, -1), (-1, 1), (-1, -1))
    nm = {(1, 1): "FL", (1, -1): "FR", (-1, 1): "BL", (-1, -1): "BR"}
    feet_B = [SpherePart(p["rf"], (-p["hB"], sb * p["bB"], sz * p["cB"]), name="f" + nm[sb, sz])
              for sb, sz in sgn]
    rails = [CapsulePart((p["zr"], -p["Lr"], sz * p["cR"]), (p["zr"], p["Lr"], sz * p["cR"]),
                         p["rr"], name="rail" + ("L" if sz > 0 else "R")) for sz in (1, -1)]
    sc.add(CompositeBody(feet_B + rails, mass=p["mB"], inertia=(0.03, 0.02, 0.03), name="sled"),
           orientation=C, resting_on="incline", law=Coulomb(mu2, mu2))
    feet_A = [SpherePart(p["ra"], (-p["hA"], sb * p["bA"], sz * p["cR"]), name="f" + nm[sb, sz])
              for sb, sz in sgn]
    xA = sc.initial_state()[:3] + C[:, 0] * (p["zr"] + p["rr"] + p["ra"] + p["hA"])
    sc.add(CompositeBody(feet_A, mass=p["mA"], inertia=(0.01, 0.006, 0.006), name="top"),
           position=xA, orientation=C, law=Coulomb(mu2, mu2))
    for f in nm.values():
        add_body_contact(sc, "sled", "top", part_a="rail" + f[1], part_b="f" + f,
                         law=Coulomb(mu1, mu1))
    return sc, mf.contact.simulate(sc, T, **kw)


def _assert_slides(sc, res, c, abs_along, across):
    """Each block's displacement down the slope is the closed form's 1/2 a T^2 (``c``:
    cf.stack_on_incline; rel 1e-9, abs ``abs_along`` m), and at most ``across`` m across it."""
    down = sc.planes[0].t1
    T = res.t[-1]
    for body, a in (("top", c["aA"]), ("sled", c["aB"])):
        x = res.body_state(body)[0]
        d = x[-1] - x[0]
        assert float(d @ down) == pytest.approx(0.5 * a * T * T, rel=1e-9, abs=abs_along)
        assert np.linalg.norm(d - float(d @ down) * down) <= across


@pytest.mark.parametrize("tan, mu1, mu2, regime", [
    (0.4, 0.3, 0.6, "top slides"),         # mu1 < tan < mu2: A slides off a resting B
    (0.4, 0.6, 0.3, "together"),           # mu2 < tan < mu1: B slides, carrying A
    (0.45, 0.3, 0.35, "both slide"),       # B cannot hold A's drag: both, A faster
])
def test_block_on_a_block_on_an_incline_which_slides(tan, mu1, mu2, regime):
    p = SLED
    theta = math.atan(tan)
    c = cf.stack_on_incline(theta, p["mA"], p["mB"], mu1, mu1, mu2, mu2, G)
    assert c["regime"] == regime
    sc, res = _stack_run(theta, mu1, mu2, 0.1)
    assert res.status == "completed"
    # measured 47, 257, 656 RHS (376, 417, 1,475 before the start's search from the
    # all-sticking mode with its limiting contacts slipping, island._slip_at_margin)
    assert res.nfev <= 800
    # constant accelerations (measured <= 1.2e-13 relative, 2e-17 m for the resting sled);
    # across the slope: a slip's onset direction comes from a root search on its angle
    # (island._vel_slip_dirs) and is held while slower than v_dir: measured 2e-12 m
    _assert_slides(sc, res, c, abs_along=1e-12, across=1e-10)
    # determined sums: A's weight across the pairs, both weights on the incline
    cs = math.cos(theta)
    assert res.bb_tau[-1, :, 0].sum() == pytest.approx(p["mA"] * G * cs, rel=1e-9)
    feet = [res.k(f"sled/f{f}@incline") for f in ("FL", "FR", "BL", "BR")]
    assert res.tau[-1, feet, 0].sum() == pytest.approx((p["mA"] + p["mB"]) * G * cs, rel=1e-9)
    if regime != "together":        # A slides on B: kinetic friction mu1 m_A g cos on the pairs
        fr = np.hypot(res.bb_tau[-1, :, 1], res.bb_tau[-1, :, 2]).sum()
        assert fr == pytest.approx(mu1 * p["mA"] * G * cs, rel=1e-9)
    assert res.energy_drift <= 1e-10


def test_block_on_a_block_just_past_its_friction_angle_creeps_off_at_the_closed_form_rate():
    """tan 0.3001 against mu1 = 0.3: A slides off the resting B at a = g cos(theta) (tan -
    mu1) = 9.4e-4 m/s^2, so its slip stays below a_f / STIFF_RATE (~3e-4 m/s) for ~0.3 s: a
    stiff slip the whole run (its direction relaxes at ~2e6 /s), integrated by LSODA.

    Measured: 186 RHS for 10 ms, 221 for 50 ms, 256 for 0.5 s (the displacement to 3.6e-10
    of the closed form), LSODA from the start (engine.STIFF_CRAWL; 1,806 and 1,913 RHS after
    a DOP853 budget of engine.STIFF_STEPS).  Before engine._fd_jacobian, scipy's
    finite-difference Jacobian stepped the resting bodies' velocities by ~1e-20 m/s, inside
    the RHS's round-off: Newton's iteration failed step after step at ~1e-6 s steps,
    112,510 RHS for 10 ms (375 s); max_nfev stops that here.
    """
    p = SLED
    theta = math.atan(0.3001)
    c = cf.stack_on_incline(theta, p["mA"], p["mB"], 0.3, 0.3, 0.6, 0.6, G)
    assert c["regime"] == "top slides"
    sc, res = _stack_run(theta, 0.3, 0.6, 0.05, max_nfev=6000)
    assert res.status == "completed", (res.status, res.nfev)
    assert res.nfev <= 1000                                     # measured 221
    # 1.2e-6 m of slide in 50 ms, measured 2.2e-16 m off (4.2e-14 m, 3.6e-10 relative, at
    # 0.5 s): within the integration's atol of 1e-12 m; across it measured 5e-15 m
    _assert_slides(sc, res, c, abs_along=1e-13, across=1e-12)
    cs = math.cos(theta)
    fr = np.hypot(res.bb_tau[-1, :, 1], res.bb_tau[-1, :, 2]).sum()
    assert fr == pytest.approx(0.3 * p["mA"] * G * cs, rel=1e-9)   # kinetic on the pairs
    assert res.energy_drift <= 1e-10


@pytest.mark.parametrize("tan", [0.05, 0.1, 0.2, 0.25, 0.28, 0.29])
def test_block_on_a_block_on_an_incline_rests_below_both_friction_angles(tan):
    """Closed form: at rest iff tan(theta) <= min(mu1, mu2) (mu1 = 0.3, mu2 = 0.6).

    Rest is a consistent rigid-body mode at every tan <= 0.3: with each contact's friction
    proportional to its normal force (ratio tan) the forces balance and lie in every cone.
    Measured (2 ms runs): tan 0.1 completes at rest (displacement 7e-21 m; it reports the
    degenerate mode below, which happens not to loop); tan 0.2 and 0.29 stop with
    ``status == "too many events"``, "more than 20 events at t = 0 s" (405 and 1,125 RHS;
    run for 50 ms, tan 0.29 instead chatters through ~4 slip-stop / cone events per 100 us at
    ~0.3 s of Python each: not done in 580 s; tan 0.05, 0.15, 0.25, 0.28 also stop at t = 0,
    tan 0 and 0.01 complete).

    Fixed for tan <= 0.25 (``island._prefer_rest``: when the search ends with a contact
    slipping from rest and every resting contact can stick, inside its cone by
    ``REST_MARGIN``, that mode is taken; tan 0 to 0.25 then rest for 50 ms in 17 RHS).

    Fixed at 0.28 and 0.29, where the minimum-norm forces leave a cone (0.351 > 0.3 at A's
    back pairs at 0.29): an island's solve reports, for redundant contacts whose
    minimum-norm forces leave a cone, the distribution of largest common cone margin
    (``island.solve_island(..., conic=True)``, ``conic.max_margin`` as for one body), and
    sticking is decided on it; where the active-set search finds no mode at a run's start
    or a touch-down, the all-sticking mode is taken when it holds (``island._rest_mode``:
    at 0.28 the search, closing the pairs one at a time, cycled).  Both then rest for
    50 ms in 17 RHS, every reported force inside its cone (checked below).  At a run's
    start with every candidate at rest the all-sticking mode is tried before the search
    (0.29: 0.1 s instead of 2.6-3.9 s of slip-direction scans).

    Cause of the old failure (island.py): the initial mode search (``island_event`` ->
    ``find_island_mode`` -> ``_active_set``) returned, e.g. at tan 0.2, A's back-right pair
    open (tau1 = 0 with no normal acceleration is allowed), front-left and front-right
    pairs *slipping from rest* with friction on their cone edge (ratio 0.300000) and a
    relative tangential acceleration of 2e-15 m/s^2 - a slip that never starts.  Its
    slip-stop event (``bbslipstop``, ``island._slip_turn``) fired at the segment start;
    ``SLOW_STOP_FROM_REST`` restarted that contact from stick with the other phases kept,
    and the three-contact distribution put it outside its cone again: slip, the same mode,
    the same event, until ``max_events_at_instant``.
    """
    p = SLED
    theta = math.atan(tan)
    assert cf.stack_on_incline(theta, p["mA"], p["mB"], 0.3, 0.3, 0.6, 0.6, G)["regime"] == "rest"
    sc, res = _stack_run(theta, 0.3, 0.6, 0.05)             # 50 ms at rest (README: 17 RHS)
    assert res.status == "completed", (res.status, res.message)
    assert res.nfev <= 50                                   # measured 17
    for body in ("top", "sled"):
        x = res.body_state(body)[0]
        assert np.max(np.abs(x - x[0])) <= 1e-12
    assert abs(res.E_diss[-1]) <= 1e-12
    # every reported force pushes and lies in its cone (mu1 0.3 at the pairs, mu2 0.6 on the
    # incline), at every sample: at 0.29 the minimum-norm forces would not (0.351 > 0.3);
    # 1e-9 of the weight is the engine's force tolerance (Tolerances.force)
    feet = [res.k(f"sled/f{f}@incline") for f in ("FL", "FR", "BL", "BR")]
    ftol = 1e-9 * (p["mA"] + p["mB"]) * G
    for tau, mu in ((res.bb_tau, 0.3), (res.tau[:, feet], 0.6)):
        assert np.all(tau[..., 0] > 0.0)
        assert np.all(np.hypot(tau[..., 1], tau[..., 2]) <= mu * tau[..., 0] + ftol)
    # and balance the weights (the sums are determined though the distribution is not)
    cs, sn = math.cos(theta), math.sin(theta)
    assert res.bb_tau[-1, :, 0].sum() == pytest.approx(p["mA"] * G * cs, rel=1e-9)
    assert np.hypot(res.bb_tau[-1, :, 1], res.bb_tau[-1, :, 2]).sum() == pytest.approx(
        p["mA"] * G * sn, rel=1e-9)
    assert res.tau[-1, feet, 0].sum() == pytest.approx((p["mA"] + p["mB"]) * G * cs, rel=1e-9)


def test_block_on_a_block_at_the_upper_blocks_friction_angle():
    """tan(theta) = mu1 = 0.3 exactly: the upper block is on the edge of sliding, and
    Coulomb's law admits both rest and a slide at a = g (sin - mu1 cos) = 0.

    Before: "no consistent mode" at t = 0 after ~60 s of search (and at 0.3001; the
    search, closing the pairs one at a time, cycles between partial slips).  Now
    ``island._slip_at_margin`` starts the contacts that limit the all-sticking mode (the
    four pairs, each at the same least margin) slipping together and finds the slide:
    every pair at the kinetic ratio 0.3, B's feet sticking, nothing moving, 17 RHS,
    0.1 s.  At a run's start with every contact at rest it is tried before the general
    search (a fallback of that search elsewhere, which then pays ~60 s first here);
    0.3001 slides for 10 ms in 112,510 RHS, 375 s (the slow start of a slip at ~1e-3
    m/s^2, not tested)."""
    p = SLED
    theta = math.atan(0.3)
    sc, res = _stack_run(theta, 0.3, 0.6, 0.01)
    assert res.status == "completed", (res.status, res.message)
    assert res.nfev <= 100                                  # measured 17
    for body in ("top", "sled"):
        x = res.body_state(body)[0]
        # a = g (sin - mu1 cos) is round-off here (~1e-16 m/s^2): ~1e-20 m in 10 ms
        assert np.max(np.abs(x - x[0])) <= 1e-12
    bb = res.bb_tau[-1]
    # the pairs slip at their kinetic ratio, and carry A's weight across the slope
    assert np.hypot(bb[:, 1], bb[:, 2]) == pytest.approx(0.3 * bb[:, 0], rel=1e-9)
    assert bb[:, 0].sum() == pytest.approx(p["mA"] * G * math.cos(theta), rel=1e-9)
    feet = [res.k(f"sled/f{f}@incline") for f in ("FL", "FR", "BL", "BR")]
    tau = res.tau[-1, feet]
    assert np.all(np.hypot(tau[:, 1], tau[:, 2]) <= 0.6 * tau[:, 0])


# ------------------------------------------------------------- a row of unequal balls struck
@pytest.mark.parametrize("mode", ["simultaneous", "sequential"])
@pytest.mark.parametrize("e", [1.0, 0.5])
@pytest.mark.parametrize("masses", [(2.0, 1.0, 1.0), (1.0, 1.0, 3.0), (3.0, 1.0, 2.0, 1.0)])
def test_row_of_unequal_balls_struck_at_one_end(masses, e, mode):
    # simultaneous, e = 1, (2, 1, 1): the row moves at V/2 at full compression, restitution
    # doubles that change: the striker stops dead, the two others leave together at V;
    # sequential: 2 -> 1 (V/3, 4V/3), 1 -> 1 (0, 4V/3), 2 -> 1 again (V/9, 4V/9)
    R, V, gap = 0.02, 1.0, 0.01
    want = cf.row_impact(masses, V, e, mode)
    if (masses, e) == ((2.0, 1.0, 1.0), 1.0):
        ref = [0.0, 1.0, 1.0] if mode == "simultaneous" else [1 / 9, 4 / 9, 4 / 3]
        np.testing.assert_allclose(want, ref, rtol=0, atol=1e-15)
    sc = ContactScene(g=G)
    sc.add_plane("table")
    for i, m in enumerate(masses):
        sc.add(CompositeBody([SpherePart(R, mass=m, name="ball")], name=f"ball{i + 1}"),
               position=(R, 0.0 if i == 0 else gap + 2 * R * i, 0.0),
               velocity=(0.0, V if i == 0 else 0.0, 0.0), law=frictionless())
    for i in range(len(masses) - 1):
        add_body_contact(sc, f"ball{i + 1}", f"ball{i + 2}", e_n=e)
    sc.bb_mode = mode
    res = mf.contact.simulate(sc, 0.05)
    assert res.status == "completed"
    hits = res.events_of("impact")
    assert len(hits) == len(masses) - 1 and all(h.t == pytest.approx(gap / V, abs=1e-12)
                                                for h in hits)
    v = np.array([res.body_state(i)[2][-1] for i in range(len(masses))])
    # measured <= 2.1e-15 m/s
    np.testing.assert_allclose(v[:, 1], want, rtol=0, atol=1e-12 * V)
    assert np.max(np.abs(v[:, [0, 2]])) <= 1e-12 * V           # along the row only
    m = np.asarray(masses)
    assert float(m @ v[:, 1]) == pytest.approx(m[0] * V, rel=1e-12)
    T0, T1 = 0.5 * m[0] * V * V, 0.5 * float(m @ want ** 2)
    assert res.E_diss[-1] == pytest.approx(T0 - T1, abs=1e-12 * T0)
    assert res.energy_drift <= 1e-12


# ------------------------------------------------------------- a stun cut shot: the throw
CUT = dict(R=0.028, M=0.17, V=1.0, mu_c=0.2, D=0.01, e=0.9, mu=0.06)


def _cut_shot(phi, floor=True):
    """Striker at V along n2, no spin, on a frictionless cloth (so it arrives at V without
    spin); object ball at rest, D + 2R cos(phi) ahead and 2R sin(phi) aside, on a cloth with
    mu_c.  ``floor=False``: no gravity, both 1 mm above the cloth (the same impact in flight)."""
    p = CUT
    R, M = p["R"], p["M"]
    lift = 0.0 if floor else 1e-3
    sc = ContactScene(g=G) if floor else ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("cloth")
    sc.add(_ball(R, M, "striker"), position=(R + lift, 0, 0), velocity=(0, p["V"], 0),
           law=frictionless())
    sc.add(_ball(R, M, "object"),
           position=(R + lift, p["D"] + 2 * R * math.cos(phi), 2 * R * math.sin(phi)),
           law=Coulomb(p["mu_c"], p["mu_c"]))
    add_body_contact(sc, "striker", "object", law=Coulomb(p["mu"]), impact=f"newton:{p['e']}")
    return sc


def _check_cut(phi, res, floor):
    p = CUT
    c = cf.stun_cut_throw(phi, p["mu"], p["e"], p["M"], p["R"], p["V"])
    hit = res.events_of("impact", "striker/ball~object/ball")
    assert len(hit) == 1 and hit[0].t == pytest.approx(p["D"] / p["V"], abs=1e-12)
    P = hit[0].info["impulse"]
    # Stronge's slide at rtol 1e-13 with its stick event (measured 1e-15 relative)
    assert P[0] == pytest.approx(c["P_n"], rel=1e-9)
    assert math.hypot(P[1], P[2]) == pytest.approx(c["P_t"], rel=1e-9)
    # the object ball just after: thrown by atan(P_t/P_n) off the line of centres u,
    # towards the striker's tangential direction t
    u = np.array([0.0, math.cos(phi), math.sin(phi)])
    t = np.array([0.0, math.sin(phi), -math.cos(phi)])
    i = int(np.searchsorted(res.t, hit[0].t, side="right")) - 1    # the sample just after
    assert res.t[i] == hit[0].t
    v = res.body_state("object")[2][i]
    assert math.atan2(v @ t, v @ u) == pytest.approx(c["throw"], abs=1e-9)
    assert np.linalg.norm(v) == pytest.approx(c["speed"], rel=1e-9)
    if floor:
        # it slides straight on (its spin about the vertical does not move the contact
        # point) and rolls at 5/7 of that speed along the throw line after 2 v/(7 mu_c g)
        x, _, vo, _ = res.body_state("object")
        st = res.events_of("stick", "object/ball@cloth")
        t_roll = hit[0].t + 2 * c["speed"] / (7 * p["mu_c"] * G)
        assert st and st[-1].t == pytest.approx(t_roll, abs=1e-9)
        d = x[-1] - x[0]
        assert math.atan2(d @ t, d @ u) == pytest.approx(c["throw"], abs=1e-9)
        assert np.linalg.norm(vo[-1]) == pytest.approx(5 / 7 * c["speed"], rel=1e-9)


def test_stun_cut_shot_throw_slides_throughout():
    # phi = 30 deg: tan(phi) = 0.577 > 7 mu (1 + e)/2 = 0.399: P_t = mu P_n, throw atan(mu) =
    # 3.434 deg; measured: impulses 1e-15, throw 8e-14 rad, rolling time 1e-16 s
    phi = math.radians(30.0)
    assert not cf.stun_cut_throw(phi, CUT["mu"], CUT["e"], CUT["M"], CUT["R"], CUT["V"])["sticks"]
    res = mf.contact.simulate(_cut_shot(phi), 0.3)
    assert res.status == "completed"
    _check_cut(phi, res, floor=True)


def test_stun_cut_shot_in_flight_sticks_part_way():
    # the reference for the next test: phi = 10 deg (sticks: 0.176 < 0.399) without gravity
    # and 1 mm above the cloth: the pair alone, Stronge's one-contact impulse
    # P_t = M V sin(phi)/7 (measured 1e-15 relative), throw 1.519 deg
    phi = math.radians(10.0)
    assert cf.stun_cut_throw(phi, CUT["mu"], CUT["e"], CUT["M"], CUT["R"], CUT["V"])["sticks"]
    res = mf.contact.simulate(_cut_shot(phi, floor=False), 0.05)
    assert res.status == "completed"
    _check_cut(phi, res, floor=False)


def test_stun_cut_shot_on_the_cloth_sticks_part_way_as_in_flight():
    """The same impact with both balls on the cloth (gravity on).

    The pair's impulse is horizontal (a stun shot: the contact point slips sideways at
    V sin(phi)), so neither cloth contact is driven in and none takes an impulse (the event
    logs ``[0, 0, 0]`` for both): the closed form is the pair alone, the test above.
    Measured: ``P_n`` = 0.1590465 N s (right), ``|P_t|`` = 0.0080126 N s = 1.9 x 0.0042172
    (Stronge's, and the engine's in flight), the object ball thrown 2.884 deg off the line of
    centres instead of 1.519 deg (it rolls on along 2.884 deg at 0.669 m/s instead of 0.668),
    and the striker's contact point leaves slipping backwards at ``e_n V sin(phi)`` - a
    tangential restitution e_t = e_n that no law here states.

    Cause (fixed: ``island_impact`` now takes the one-contact impulse when one contact
    strikes and it drives no touching contact in): ``impacts/pairs.py::island_impact``
    used the law's one-contact impulse only when the island had one touching contact
    (``len(keys) == 1``); here the two cloth contacts touch, so it ran the simultaneous
    Poisson-Coulomb law: compression = the inelastic
    Coulomb impact (friction ``c/K_t``, right), restitution = ``e_n`` times every
    compression impulse *friction included*, so a contact that stuck gets ``(1 + e_n)`` times
    its sticking impulse.  The first audit found the same for a single body (a ball rolling
    into a rough cushion beside the floor) and ``impacts/_body.py::resolve_body`` now takes
    the one-contact impulse when one contact strikes and it drives no touching contact in;
    ``island_impact`` has no such rule.  (A rolling striker, whose friction impulse presses
    the object into the cloth, does need the several-contacts law: the test of
    ``test_impacts_friction.py``.)
    """
    phi = math.radians(10.0)
    res = mf.contact.simulate(_cut_shot(phi), 0.3)
    assert res.status == "completed"
    _check_cut(phi, res, floor=True)
