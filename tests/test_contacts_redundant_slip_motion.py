"""A redundant body with slipping contacts: do its reported impulses move it? (strict xfail)

Found by a review (2026-12-17): when the minimum-norm forces of a redundant body leave a
cone, ``system.solve_body`` reports the largest-margin distribution instead; with a
slipping contact closed, that redistribution changes the friction (a slipping contact's
friction follows its own normal force) and so would change the motion, but the motion
stays the minimum-norm one.  An 8-foot stool landing while it slides and spins (e_n 0.8)
takes impulses whose sum differs from M dv by up to 0.015 N s (this file's first test at
8c80002), the motion being that of a pulling normal impulse at one foot.

Letting the largest-margin distribution set the motion (``udot = wQ + W^-1 X lam2`` in
``system.solve_body``, tried in commit 4119194 and reverted) makes this test pass but was
left out: that distribution does not tend to the
minimum-norm one as the margin tends to 0, so the motion jumps where the margin crosses 0
(a second review's scan of a sliding, spinning 4-foot stool), and the right-hand side, which solves without the margin, integrates
the minimum-norm motion anyway.  The fix is the admissible distribution nearest the
minimum-norm one (continuous, equal to it when it is admissible), used everywhere.

The invariant: at every impact instant the world impulses reported at the contacts sum to
the body's momentum change, and their moments about the centre of mass to its angular
momentum change (round-off, 1e-12 of the impulses).
"""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.rotation import quat_to_C


def _stool(k=8, rad=0.21445718587571894, ph=1.9081031794861627, mfoot=0.011125086977705196,
           mu=3.0, top=(0.21915112, 0.0, 0.0), mtop=0.020931701968297165):
    feet = [SpherePart(0.02 * rad, (0.0, rad * math.cos(ph + 2 * math.pi * j / k),
                                    rad * math.sin(ph + 2 * math.pi * j / k)),
                       mass=mfoot, name=f"f{j}") for j in range(k)]
    feet.append(SpherePart(0.05 * rad, top, mass=mtop, name="top"))
    body = CompositeBody(feet, name="stool")
    sc = ContactScene()
    sc.add_plane("ground")
    xc = 0.02 * rad + 0.05                 # feet 5 cm above the ground
    sc.add(body, position=(xc, 0, 0), velocity=(0, 2.66350281, 1.31412588),
           omega=(-3.945821710516491, 0, 0), law=Coulomb(mu))
    return sc, body


def _balance(sc, body, res):
    """Worst (linear, angular) impulse-momentum mismatch over the impact instants, N s."""
    pl = {p.name: p for p in sc.planes}
    feats = {f.name: f for f in body.features}
    worst, scale = [0.0, 0.0], 0.0
    hits = [e for e in res.events if "impulse" in e.info]    # (a touch-down at rest: none)
    times = sorted({e.t for e in hits})
    assert times
    for t in times:
        ev = [e for e in hits if e.t == t]
        rows = np.where(res.t == t)[0]
        y0, y1 = res.y[rows[0]], res.y[rows[-1]]
        R = quat_to_C(y0[3:7])
        H0 = R @ (body.inertia @ y0[10:13])
        H1 = R @ (body.inertia @ y1[10:13])
        F, T = np.zeros(3), np.zeros(3)
        for e in ev:
            P = np.array(e.info["impulse"])
            f = feats[e.contact.split("/")[1].split("@")[0]]
            p = pl[e.surface]
            Pw = p.B @ P
            F += Pw
            T += np.cross(R @ f.centre - f.radius * p.normal, Pw)
            scale = max(scale, float(np.abs(P).max()))
        worst[0] = max(worst[0], float(np.abs(body.mass * (y1[7:10] - y0[7:10]) - F).max()))
        worst[1] = max(worst[1], float(np.abs((H1 - H0) - T).max()))
    return worst, scale


@pytest.mark.parametrize("e_n", [0.0, 0.8])
def test_an_eight_foot_stool_landing_while_sliding_takes_the_impulses_it_reports(e_n):
    # holds today (no impact of this landing needs the redistribution since the
    # restitution has its own friction; at 8c80002 the e_n 0.8 one was 0.015 N s off)
    sc, body = _stool()
    res = mf.contact.simulate(sc, 0.12, impact_law=f"newton:{e_n}")
    assert res.status == "completed"
    (lin, ang), scale = _balance(sc, body, res)
    # round-off of the mode solve and the velocity update: 1e-12 of the largest impulse
    assert lin <= 1e-12 * scale and ang <= 1e-12 * scale * 0.25, (lin, ang, scale)
    for e in res.events_of("impact"):
        P = e.info["impulse"]
        assert P[0] >= 0.0 and math.hypot(P[1], P[2]) <= 3.0 * P[0] * (1 + 1e-12)


@pytest.mark.xfail(strict=True, reason="the minimum-norm motion with the largest-margin "
                   "impulses reported: see the module doc")
def test_a_spinning_four_foot_stool_landing_on_four_slipping_feet_takes_what_it_reports():
    # the second review's case: the stool scene's 4-foot body (legs 0.25 m, phi 20 deg),
    # Coulomb(0.9, 0.8), landing at 0.5 m/s while it slides at 2 m/s and spins at 7.6 rad/s
    # about the normal; the impulse problem with all four feet slipping along their slips:
    # its minimum-norm normal impulses leave a cone (one foot pulls, -1.2e-4 N s)
    from multifric.contact.scenes import stool as st
    from multifric.contact.system import BodyKin, ContactKin, SLIP, solve_body
    p = {k: q.default for k, q in st.params().items()}
    p.update(leg=0.25, nfeet=4, phi=20.0)
    body = st.make_body(p)
    sc = ContactScene()
    sc.add_plane("ground")
    sc.add(body, resting_on="ground", velocity=(-0.5, 2.0, 0), omega=(7.6, 0, 0),
           law=Coulomb(0.9, 0.8))
    bk = BodyKin(sc, 0, sc.initial_state())
    cks = {k: ContactKin(sc.pairs[k], bk) for k in range(len(sc.pairs))}
    closed = [(k, SLIP, cks[k].vt / np.linalg.norm(cks[k].vt))
              for k in range(len(sc.pairs)) if "foot" in sc.pairs[k].name]
    sol = solve_body(sc, 0, bk, cks, closed, "vel", want_margin=True)
    assert sol.redundant
    P = sum(sc.pairs[k].plane.B @ sol.tau[k] for k, _, _ in closed)
    assert min(sol.tau[k][0] for k, _, _ in closed) >= 0.0          # reported: pressing
    # the reported impulses move the body as it moves (round-off)
    assert np.abs(body.mass * (sol.udot[:3] - bk.u[:3]) - P).max() <= 1e-12
