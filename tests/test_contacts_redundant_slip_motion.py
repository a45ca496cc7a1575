"""A redundant body with slipping contacts moves as its reported forces say.

Found by a review (2026-12-17): when the minimum-norm forces of a redundant body leave a
cone, ``system.solve_body`` reports the largest-margin distribution instead; with a
slipping contact closed, that redistribution changes the friction (a slipping contact's
friction follows its own normal force) and so the motion, but the motion stayed the
minimum-norm one.  An 8-foot stool landing while sliding and spinning took impulses
whose sum differed from M dv by 0.0034-0.032 N s (up to 22 % of a foot's impulse), the
motion being that of a pulling normal impulse of -0.0045 N s.  Now the motion is that of
the reported forces (``system.REDISTRIBUTE_MOTION``).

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
    sc, body = _stool()
    res = mf.contact.simulate(sc, 0.12, impact_law=f"newton:{e_n}")
    assert res.status == "completed"
    (lin, ang), scale = _balance(sc, body, res)
    # round-off of the mode solve and the velocity update: 1e-12 of the largest impulse
    assert lin <= 1e-12 * scale and ang <= 1e-12 * scale * 0.25, (lin, ang, scale)
    for e in res.events_of("impact"):
        P = e.info["impulse"]
        assert P[0] >= 0.0 and math.hypot(P[1], P[2]) <= 3.0 * P[0] * (1 + 1e-12)
