"""Persistent body-body contact (issue 10, point 4): closed body pairs carrying force in one
island with the bodies' plane contacts, against closed forms (island.py)."""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import (CapsulePart, CompositeBody, ContactScene, Coulomb, Plane,
                               SpherePart, frictionless)
from multifric.contact.bodycontact import add_body_contact, bb_kin

G = 9.81


def _ball(R, m, name):
    return CompositeBody([SpherePart(R, mass=m, name="s")], name=name)


def _drift(res, scale):
    """max |E + E_diss - (E + E_diss)(0)| / scale (scale: the moving bodies' energy, J)."""
    tot = res.E + res.E_diss
    return float(np.max(np.abs(tot - tot[0]))) / scale


def _closed_gap(res, sc, j=0):
    return max((abs(bb_kin(sc, sc.body_pairs[j], y)[0])
                for y, ph in zip(res.y, res.bb_phase[:, j]) if ph != "open"), default=0.0)


def test_sphere_resting_on_a_resting_sphere_static_forces_are_the_weights():
    sc = ContactScene()
    sc.add_plane("ground")
    R1, R2, m1, m2 = 0.1, 0.07, 2.0, 0.5
    sc.add(_ball(R1, m1, "low"), position=(R1, 0, 0), law=Coulomb(0.5))
    sc.add(_ball(R2, m2, "top"), position=(2 * R1 + R2, 0, 0), law=Coulomb(0.5))
    add_body_contact(sc, "low", "top", law=Coulomb(0.4))
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    assert [(e.kind, e.contact) for e in res.events] == [("stick", "low/s@ground"),
                                                        ("stick", "low/s~top/s")]
    k = res.k("low/s@ground")
    # the ground carries both weights, the pair the top ball's (round-off of 1e-12 relative)
    assert np.allclose(res.tau[:, k, 0], (m1 + m2) * G, rtol=1e-12)
    assert np.allclose(res.bb_tau[:, 0, 0], m2 * G, rtol=1e-12)
    assert np.abs(res.bb_tau[:, 0, 1:]).max() <= 1e-12 and np.abs(res.tau[:, k, 1:]).max() <= 1e-12
    assert np.abs(res.y[-1, :26] - res.y[0, :26]).max() <= 1e-12          # nothing moves
    assert _drift(res, m2 * G * R2) <= 1e-12


def test_two_spheres_side_by_side_pushed_together_on_an_incline_against_a_wall():
    # frictionless incline (alpha) and wall across it: the upper ball presses on the lower
    # with m_up g sin(alpha), the wall holds both, (m_lo + m_up) g sin(alpha); each ball on
    # the incline m g cos(alpha)
    a, R, m_lo, m_up = math.radians(25.0), 0.05, 1.0, 0.4
    n = np.array([math.cos(a), math.sin(a), 0.0])
    down = np.array([-math.sin(a), math.cos(a), 0.0])
    sc = ContactScene()
    sc.default_law = frictionless()
    sc.planes.append(Plane.incline("incline", a))
    sc.add_plane("wall", point=tuple(0.5 * down), normal=tuple(-down))
    c_lo = 0.5 * down - R * down + R * n
    sc.add(_ball(R, m_lo, "lo"), position=c_lo)
    sc.add(_ball(R, m_up, "up"), position=c_lo - 2 * R * down)
    add_body_contact(sc, "lo", "up")
    res = mf.contact.simulate(sc, 0.5)
    assert res.status == "completed"
    tau = res.tau[-1]
    assert tau[res.k("lo/s@wall"), 0] == pytest.approx((m_lo + m_up) * G * math.sin(a), rel=1e-12)
    assert tau[res.k("lo/s@incline"), 0] == pytest.approx(m_lo * G * math.cos(a), rel=1e-12)
    assert tau[res.k("up/s@incline"), 0] == pytest.approx(m_up * G * math.cos(a), rel=1e-12)
    assert res.bb_tau[-1, 0, 0] == pytest.approx(m_up * G * math.sin(a), rel=1e-12)
    assert np.abs(res.y[-1, :26] - res.y[0, :26]).max() <= 1e-12
    assert _drift(res, m_up * G * R) <= 1e-12


def _ball_on_heavy_ball(law, th0=0.2, M=1e8):
    # the lower ball (1e8 kg, rolling-law on the ground) barely moves: the upper one's
    # closed forms are those of a fixed sphere to O(m/M) = 3e-9
    sc = ContactScene()
    R1, R2, m = 0.1, 0.05, 0.3
    sc.add_plane("ground", point=(-R1, 0.0, 0.0))      # heavy centre at height 0: E stays small
    sc.add(_ball(R1, M, "low"), position=(0.0, 0.0, 0.0), law=Coulomb(math.inf))
    L = R1 + R2
    sc.add(_ball(R2, m, "top"), position=(L * math.cos(th0), L * math.sin(th0), 0.0))
    add_body_contact(sc, "low", "top", law=law)
    return sc, L, m


@pytest.mark.parametrize("law, ratio", [(frictionless(), 2 / 3), (Coulomb(math.inf), 10 / 17)])
def test_ball_leaves_a_stationary_ball_at_the_closed_form_angle(law, ratio):
    # released at rest th0 from the top: frictionless it slides and leaves at
    # cos th = 2/3 cos th0; rolling without slip (k = 2/5: T = 7/10 m v^2) at 10/17 cos th0
    th0 = 0.2
    sc, L, m = _ball_on_heavy_ball(law, th0)
    res = mf.contact.simulate(sc, 0.6)
    assert res.status == "completed"
    lo = res.events_of("lift-off", "low/s~top/s")
    assert len(lo) == 1
    i = int(np.searchsorted(res.t, lo[0].t))
    c = (res.y[i, 13] - res.y[i, 0]) / L
    # 1e-8: O(m/M) of the heavy ball plus the lift-off event's location (measured 2e-10)
    assert c == pytest.approx(ratio * math.cos(th0), abs=1e-8)
    assert _closed_gap(res, sc) <= 1e-9            # the closed pair keeps its gap at 0
    # the path on the sphere: speed^2 = 2 g L (cos th0 - cos th) / (1 or 7/5) at lift-off
    v = res.y[i, 13 + 7:13 + 10]
    k = 1.0 if law.frictionless else 7 / 5
    assert v @ v == pytest.approx(2 * G * L * (math.cos(th0) - c) / k, rel=1e-8)
    w = res.y[i, 13 + 10:13 + 13]
    if law.frictionless:                            # no friction: no spin at all
        assert np.abs(w).max() <= 1e-12
    else:                                           # rolling on the ball: |omega| R2 = |v|
        assert math.sqrt(w @ w) * 0.05 == pytest.approx(math.sqrt(v @ v), rel=1e-8)
    # E + E_diss constant to 1e-8 of the top ball's energy scale through the whole run
    # (the landing on the ground is an inelastic impact, booked in E_diss)
    assert _drift(res, m * G * L) <= 1e-8
    assert res.events_of("impact", "top/s@ground")


#: a ball launched along the top of a capsule lying on the ground (capsule radius rc and
#: half length Lc, ball radius R and mass m, speed V; m, m/s, kg)
RIDGE = dict(rc=0.05, Lc=0.5, R=0.03, m=0.2, V=0.5)


def _ridge(pair_law):
    """The ridge scene: the capsule held by its two end contacts (Coulomb(inf)), the ball
    on its top moving along it at V, their pair under ``pair_law``."""
    rc, Lc, R, m, V = (RIDGE[k] for k in ("rc", "Lc", "R", "m", "V"))
    sc = ContactScene()
    sc.add_plane("ground", point=(-rc, 0, 0))
    sc.add(CompositeBody([CapsulePart((0, -Lc, 0), (0, Lc, 0), rc, mass=10.0, name="c")],
                         name="cap"), position=(0, 0, 0), law=Coulomb(math.inf))
    sc.add(_ball(R, m, "ball"), position=(rc + R, -0.3, 0), velocity=(0, V, 0))
    add_body_contact(sc, "cap", "ball", law=pair_law)
    return sc


def test_ball_sliding_along_a_capsule_ridge_then_rolling():
    # a ball launched along the top of a capsule lying on the ground (held by its two
    # sticking end contacts): kinetic friction mu_k m g brings it to rolling after
    # t = 2 V / (7 mu g) at 5/7 V, exactly as on a plane; the capsule does not move
    R, m, V, mu = RIDGE["R"], RIDGE["m"], RIDGE["V"], 0.3
    sc = _ridge(Coulomb(mu))
    res = mf.contact.simulate(sc, 0.2)
    assert res.status == "completed"
    st = res.events_of("stick", "cap/c~ball/s")
    assert len(st) == 1 and st[0].t == pytest.approx(2 * V / (7 * mu * G), abs=1e-9)
    # while sliding: v = V - mu g t; tau1 = m g; the friction mu m g
    sl = res.bb_phase[:, 0] == "slip"
    assert np.allclose(res.y[sl, 13 + 8], V - mu * G * res.t[sl], rtol=0, atol=1e-9)
    assert np.allclose(res.bb_tau[sl, 0, 0], m * G, rtol=1e-9)
    assert np.allclose(np.hypot(res.bb_tau[sl, 0, 1], res.bb_tau[sl, 0, 2]), mu * m * G,
                       rtol=1e-9)
    assert res.y[-1, 13 + 8] == pytest.approx(5 / 7 * V, rel=1e-9)
    assert res.y[-1, 13 + 12] * R == pytest.approx(5 / 7 * V, rel=1e-9)   # rolls (spin n3)
    assert np.abs(res.y[:, 7:13]).max() <= 1e-12               # the capsule stays put
    assert _closed_gap(res, sc) <= 1e-9
    # sliding losses: E_diss = the kinetic energy lost, 1/2 m V^2 (1 - 5/7) ... to 1e-8
    assert _drift(res, 0.5 * m * V * V) <= 1e-8
    assert res.E_diss[-1] == pytest.approx(0.5 * m * V * V * (1 - 5 / 7), rel=1e-8)


def test_ball_dropped_on_a_resting_ball_bounces_then_closes_zeno_guard():
    # e_n = 0.5 between the balls; the lower one rests on the ground (inelastic plane row in
    # the island impulse), so the upper one rebounds at e times its approach speed: impact j
    # at t0 + 2 (v0/g) e (1 - e^j)/(1 - e); below V_REST = 1e-3 m/s the pair's impact is
    # inelastic and it closes: after J = ceil(ln(V_REST/v0)/ln e) + 1 impacts, then rest
    from multifric.contact.island import V_REST
    sc = ContactScene()
    sc.add_plane("ground")
    R1, R2, m1, m2, h0, e = 0.1, 0.05, 2.0, 0.5, 0.2, 0.5
    sc.add(_ball(R1, m1, "low"), position=(R1, 0, 0))
    sc.add(_ball(R2, m2, "top"), position=(2 * R1 + R2 + h0, 0, 0))
    add_body_contact(sc, "low", "top", e_n=e, law=Coulomb(0.3))
    res = mf.contact.simulate(sc, 1.0)
    assert res.status == "completed"
    imp = res.events_of("impact", "low/s~top/s")
    v0 = math.sqrt(2 * G * h0)
    J = math.ceil(math.log(V_REST / v0) / math.log(e)) + 1
    assert len(imp) == J
    t0 = v0 / G
    for j, ev in enumerate(imp[:8]):
        # event location (rtol 1e-10) accumulates over the bounces: measured <= 2.2e-10 s
        assert ev.t == pytest.approx(t0 + 2 * (v0 / G) * e * (1 - e**j) / (1 - e), abs=1e-9)
        assert ev.info["approach_speed"] == pytest.approx(v0 * e**j, abs=1e-9)   # m/s, likewise
    assert res.bb_phase[-1, 0] == "stick"
    assert res.bb_tau[-1, 0, 0] == pytest.approx(m2 * G, rel=1e-12)
    assert res.tau[-1, res.k("low/s@ground"), 0] == pytest.approx((m1 + m2) * G, rel=1e-12)
    # everything dissipated: E_diss = m2 g h0 (the rest position within ~1e-11 m)
    assert res.E_diss[-1] == pytest.approx(m2 * G * h0, rel=1e-9)
    assert _drift(res, m2 * G * h0) <= 1e-10


@pytest.mark.parametrize("argv, words", [
    (["billiards", "--set", "d=-0.01"], ["'striker'", "'object'", "depth 0.01 m"]),
    (["newtons-cradle", "--set", "d=-0.005"], ["'ball1'", "'ball2'", "depth 0.005 m"]),
    (["billiards", "--set", "e_n=1.5"], ["e_n", "[0, 1]"]),
    (["newtons-cradle", "--set", "e_n=-0.2"], ["e_n", "[0, 1]"]),
    (["superball", "--set", "e_t=1.5"], ["e_t", "[-1, 1]"]),
    (["hopping-sphere", "--impact", "superball:1,2"], ["e_t", "[-1, 1]"])])
def test_cli_bad_impact_input_one_line_exit_2(argv, words, capsys):
    from multifric.cli import main
    assert main(["run", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    for w in words:
        assert w in err


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_body_pair_bias_matches_the_gap_second_derivative_of_two_spheres(seed):
    # the island's finite-difference bias against the closed form for two spheres centred
    # at their mass centres: at zero accelerations the gap's second derivative is
    # (|d_dot|^2 - (n . d_dot)^2) / |d|, d = x_A - x_B (spins do not move the gap)
    from multifric.contact.engine import _Model
    from multifric.contact.island import bb_row
    from multifric.contact.system import Tolerances
    rng = np.random.default_rng(seed)
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))
    d = rng.normal(size=3)
    d *= 0.3 / np.linalg.norm(d)
    sc.add(_ball(0.1, 1.0, "A"), position=d, velocity=rng.normal(size=3),
           omega=rng.normal(size=3) * 5)
    sc.add(_ball(0.2, 2.0, "B"), position=(0, 0, 0), velocity=rng.normal(size=3),
           omega=rng.normal(size=3) * 5)
    add_body_contact(sc, "A", "B")
    y = sc.initial_state()
    row, _ = bb_row(_Model(sc, Tolerances()), 0, y, {0: 0, 1: 1})
    dd = y[7:10] - y[13 + 7:13 + 10]
    n = d / np.linalg.norm(d)
    want = (dd @ dd - (n @ dd) ** 2) / np.linalg.norm(d)
    # Richardson-extrapolated central differences: O(h^4) with h |q_dot| = 1e-3 (r_A + r_B)
    assert row.bias_n == pytest.approx(want, rel=1e-9)


@pytest.mark.slow
def test_ball_falling_on_a_ball_settles_rolls_slips_and_leaves_keeping_the_books():
    # the whole life of a pair: Zeno bounces (e_n 0.5) onto a ball resting on rough ground,
    # the pair closes, slips, sticks (rolls on the ball), slips again, lifts off at tau1 = 0,
    # and the ball lands.  Invariants: E + E_diss constant, E_diss never decreases, the pair's
    # normal force is >= 0 while closed and ~0 at the lift-off
    sc = ContactScene()
    sc.add_plane("ground")
    R1, R2, m1, m2, th0 = 0.1, 0.07, 2.0, 0.5, 0.05
    L = R1 + R2
    sc.add(_ball(R1, m1, "low"), position=(R1, 0, 0), law=Coulomb(0.5))
    sc.add(_ball(R2, m2, "top"), position=(R1 + L * math.cos(th0), L * math.sin(th0), 0.01),
           law=Coulomb(0.5))
    add_body_contact(sc, "low", "top", law=Coulomb(0.3), e_n=0.5)
    res = mf.contact.simulate(sc, 1.5)
    assert res.status == "completed"
    kinds = [e.kind for e in res.events if e.contact == "low/s~top/s"]
    assert "touch-down" in kinds and kinds[-3:] == ["stick", "slip", "lift-off"]
    assert res.events_of("impact", "top/s@ground")
    assert _drift(res, m2 * G * L) <= 1e-8                 # measured 4e-12
    # sticking contacts' power F . v_c with v_c at the integration tolerance: measured
    # -2.2e-12 J (2.7e-12 of m g L) over one rolling step
    assert np.all(np.diff(res.E_diss) >= -1e-10 * m2 * G * L)
    closed = res.bb_phase[:, 0] != "open"
    assert res.bb_tau[closed, 0, 0].min() >= -1e-9 * m2 * G
    lo = res.events_of("lift-off", "low/s~top/s")[0]
    i = int(np.searchsorted(res.t, lo.t, side="left"))
    assert res.bb_phase[i, 0] != "open" and res.t[i] == lo.t  # the last closed sample
    assert abs(res.bb_tau[i, 0, 0]) <= 1e-6 * m2 * G       # tau1 fell through 0 there
    assert _closed_gap(res, sc) <= 1e-9


def test_capsule_sliding_crosswise_along_a_capsule_ridge_then_rolling():
    # a capsule (axis n3, radius r, mass m) lying crosswise on the ridge of a capsule that lies
    # on the ground along n2, launched along n2 at V: the pair's kinetic friction mu m g acts
    # at the contact r below its centre, so v = V - mu g t and r w = kappa mu g t (spin about
    # its own axis, kappa = m r^2 / I_a); it rolls at t* = V / (mu g (1 + kappa)) with
    # v* = V kappa / (1 + kappa).  I_a = m_cyl r^2/2 + 2/5 m_sph r^2 (uniform density).
    rc, Lc, r, L, m, V, mu = 0.05, 0.5, 0.03, 0.08, 0.3, 0.5, 0.3
    sc = ContactScene()
    sc.add_plane("ground", point=(-rc, 0, 0))
    sc.add(CompositeBody([CapsulePart((0, -Lc, 0), (0, Lc, 0), rc, mass=10.0, name="c")],
                         name="cap"), position=(0, 0, 0), law=Coulomb(math.inf))
    sc.add(CompositeBody([CapsulePart((0, 0, -L), (0, 0, L), r, mass=m, name="c")],
                         name="top"), position=(rc + r, -0.3, 0), velocity=(0, V, 0))
    add_body_contact(sc, "cap", "top", law=Coulomb(mu))
    vcyl, vsph = math.pi * r * r * 2 * L, 4 / 3 * math.pi * r**3
    Ia = m * (vcyl * r * r / 2 + 0.4 * vsph * r * r) / (vcyl + vsph)
    assert sc.bodies[1].inertia[2, 2] == pytest.approx(Ia, rel=1e-12)     # mass properties
    kappa = m * r * r / Ia
    t_roll, v_roll = V / (mu * G * (1 + kappa)), V * kappa / (1 + kappa)
    res = mf.contact.simulate(sc, 0.2)
    assert res.status == "completed"
    # crossed capsules touch at their segments' inside points: the split pair's ":ab"
    # sub-pair carries it all (its ends' sub-pairs stay open)
    j = res.bb_pairs.index("cap/c~top/c:ab")
    assert np.all(np.delete(res.bb_phase, j, axis=1) == "open")
    st = res.events_of("stick", "cap/c~top/c:ab")
    # event location at rtol 1e-10: 1e-9 s (measured 2e-14 s)
    assert len(st) == 1 and st[0].t == pytest.approx(t_roll, abs=1e-9)
    sl = res.bb_phase[:, j] == "slip"
    o = 13
    assert sl.sum() > 5
    assert np.allclose(res.y[sl, o + 8], V - mu * G * res.t[sl], rtol=0, atol=1e-9)
    assert np.allclose(res.y[sl, o + 12] * r, kappa * mu * G * res.t[sl], rtol=0, atol=1e-9)
    assert np.allclose(res.bb_tau[sl, j, 0], m * G, rtol=1e-9)           # carries its weight
    assert np.allclose(np.hypot(res.bb_tau[sl, j, 1], res.bb_tau[sl, j, 2]), mu * m * G,
                       rtol=1e-9)
    # rolling afterwards: v* and r w = v*, the friction zero (1e-9 relative: integration)
    assert res.y[-1, o + 8] == pytest.approx(v_roll, rel=1e-9)
    assert res.y[-1, o + 12] * r == pytest.approx(v_roll, rel=1e-9)
    assert np.abs(res.y[:, 7:13]).max() <= 1e-12               # the lower capsule stays put
    assert _closed_gap(res, sc, j) <= 1e-9
    lost = 0.5 * m * V * V - 0.5 * m * v_roll**2 - 0.5 * Ia * (v_roll / r) ** 2
    assert res.E_diss[-1] == pytest.approx(lost, rel=1e-8)
    assert _drift(res, 0.5 * m * V * V) <= 1e-8


@pytest.mark.parametrize("eps_v", [0.02, 0.005])
def test_ball_sliding_along_a_capsule_ridge_under_the_regularised_law(eps_v):
    # the ridge run above with a body pair under the regularised law -mu tau1 v/(|v| +
    # eps_v) (a mutation audit: the island's regularised friction was never run).  The
    # contact's slip s = v_y - R w_z obeys ds/dt = -7/2 mu g s/(s + eps_v), so the time to
    # reach s is t(s) = ((V - s) + eps_v ln(V/s)) / (7/2 mu g); tau1 = m g
    from multifric.contact import Regularised
    R, m, V, mu = RIDGE["R"], RIDGE["m"], RIDGE["V"], 0.3
    res = mf.contact.simulate(_ridge(Regularised(mu, eps_v=eps_v)), 0.1)
    assert res.status == "completed"
    s = res.y[:, 13 + 8] - R * res.y[:, 13 + 12]
    use = s > 1e-3
    assert use.sum() > 10
    t_cf = ((V - s[use]) + eps_v * np.log(V / s[use])) / (3.5 * mu * G)
    # measured 1.4e-11 s (the integration's tolerance on a smooth slip); forces 4e-14
    assert np.max(np.abs(t_cf - res.t[use])) <= 1e-8
    assert np.allclose(res.bb_tau[use, 0, 0], m * G, rtol=1e-9)
    ft = np.hypot(res.bb_tau[use, 0, 1], res.bb_tau[use, 0, 2])
    assert np.allclose(ft, mu * m * G * s[use] / (s[use] + eps_v), rtol=1e-8)
    assert np.abs(res.y[:, 7:13]).max() <= 1e-12               # the capsule stays put
