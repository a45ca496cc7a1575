"""Two balls touching a floor without gravity, one striking the other (README "Not done"
until this test: "too many events" at the impact).

With no gravity the floor contacts carry no force, and the balls move as free bodies:
the closed forms are the central impact of two equal balls along their line of centres
(Newton's law, coefficient e: v_A+ = (1 - e) V / 2, v_B+ = (1 + e) V / 2, no spin, no
tangential impulse since the contact point has no tangential speed), then uniform motion
on the floor.  Spinning balls (a tangential slip at the pair) check what does not depend
on the impulse's split: about the floor's normal, total linear and angular momentum (no
external force or couple, the floor pushing with 0 N); about a floor tangent, the floor
pushing back (never pulling) where the pair's friction presses a ball into it; no energy
gain in either.

The two failures, both of the island's event logic at the instant the balls touch
(island.py ``island_event``): with e > 0 the balls separate, the island dissolves and each
ball's mode was searched again at every event of the other ball - one floor contact,
touching at 0 N, closed while the other lifted off, and the other closed at that lift-off
in turn; with e = 0 they move on touching, and the island's search closed the floor
contact of the ball whose contact had not lifted (a plane contact open before the event
closed again, and lifted at once).  Now a plane-contact event of one ball of a dissolved
island leaves the other's mode alone, and a contact open before an island event stays
open unless it must carry force (as the body pairs already did).
"""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.bodycontact import add_body_contact
from multifric.rotation import quat_to_C

R, M, V, X0 = 0.05, 1.0, 1.0, 0.15      # m, kg, m/s, m: A starts X0 - 2R = 5 cm from B
I = 0.4 * M * R * R                     # kg m^2, uniform solid ball
T_HIT = (X0 - 2 * R) / V                # s


def _run(spec, spin=0.0, mu_floor=0.3, mu_pair=0.1, T=0.3, axis=2):
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("ground")                                  # normal +x (the paper's n1)
    sc.add(CompositeBody([SpherePart(R, name="s")], mass=M, inertia=I * np.ones(3), name="B"),
           resting_on="ground", law=Coulomb(mu_floor))
    sc.add(CompositeBody([SpherePart(R, name="s")], mass=M, inertia=I * np.ones(3), name="A"),
           position=(0.0, -X0, 0.0), resting_on="ground", velocity=(0.0, V, 0.0),
           omega=-spin * V / R * np.eye(3)[axis], law=Coulomb(mu_floor))
    add_body_contact(sc, "A", "B", law=Coulomb(mu_pair), impact=spec)
    return sc, mf.contact.simulate(sc, T)


@pytest.mark.parametrize("e", [0.0, 0.3, 1.0])
def test_central_impact_of_two_balls_on_a_floor_without_gravity(e):
    sc, res = _run(f"newton:{e}")
    assert res.status == "completed", (res.status, res.message)
    assert res.nfev <= 400                                  # measured 113-147
    assert sum(ev.kind == "impact" for ev in res.events) == 1
    hit = next(ev for ev in res.events if ev.kind == "impact")
    assert hit.t == pytest.approx(T_HIT, rel=1e-9)
    vA, vB = (1 - e) * V / 2, (1 + e) * V / 2
    T = res.t[-1]
    for name, y0, v in (("A", -X0, vA), ("B", 0.0, vB)):
        x, q, vel, w = res.body_state(name)
        # uniform motion before and after the impact; the event is located to ~1e-12 s and
        # the motion integrated at rtol 1e-10: 1e-9 m asserted
        y_end = (y0 + V * T_HIT if name == "A" else 0.0) + v * (T - T_HIT)
        assert x[-1, 1] == pytest.approx(y_end, abs=1e-9)
        assert vel[-1] == pytest.approx([0.0, v, 0.0], abs=1e-12)
        assert np.abs(w[-1]).max() <= 1e-12                 # a central, frictionless-equivalent hit
        assert np.abs(x[:, 0] - R).max() <= 1e-12           # on the floor, never into it
    # the floor pushes with 0 N throughout (no gravity, nothing presses the balls down)
    assert np.abs(res.tau).max() <= 1e-12
    # kinetic energy lost = (1 - e^2) m V^2 / 4 (equal masses)
    assert res.E_diss[-1] == pytest.approx((1 - e * e) * M * V * V / 4, abs=1e-12)


def _momenta(sc, res):
    """Total linear momentum (N, 3), kg m/s, and angular momentum about the origin (N, 3),
    kg m^2/s (world)."""
    P = np.zeros((len(res.t), 3))
    L = np.zeros((len(res.t), 3))
    for b in sc.bodies:
        x, q, v, wB = res.body_state(b.name)
        C = np.array([quat_to_C(qi) for qi in q])
        w = np.einsum("nij,nj->ni", C, wB)
        P += b.mass * v
        L += b.mass * np.cross(x, v) + I * w                # isotropic inertia
    return P, L


def _spinning(e, spin, axis):
    """A spinning about ``axis`` strikes B (pair mu 0.5): the checks both spins share
    (completed, bounded cost, no energy gained); returns (res, P, L) of :func:`_momenta`."""
    sc, res = _run(f"newton:{e}", spin=spin, mu_pair=0.5, axis=axis)
    assert res.status == "completed", (res.status, res.message)
    assert res.nfev <= 1000
    assert res.E_diss[-1] >= -1e-12                         # friction and impact never add
    assert res.energy_drift <= 1e-10
    return (res,) + _momenta(sc, res)


@pytest.mark.parametrize("spin", [0.5, 2.0])
@pytest.mark.parametrize("e", [0.0, 1.0])
def test_ball_spinning_about_the_floor_normal_strikes_a_ball_without_gravity(e, spin):
    # A spins about the floor's normal (x): its surface at the pair moves along z, tangent
    # to the floor too, so the pair's friction impulse has no component into the floor and
    # the floor stays at 0 N: momenta are conserved
    res, P, L = _spinning(e, spin, axis=0)
    # no external force or couple: momenta constant to the integration's round-off
    assert np.abs(P - P[0]).max() <= 1e-9 * M * V
    assert np.abs(L - L[0]).max() <= 1e-9 * M * V * X0
    assert np.abs(res.tau).max() <= 1e-12


@pytest.mark.parametrize("spin", [0.5, 2.0])
@pytest.mark.parametrize("e", [0.0, 1.0])
def test_ball_spinning_about_the_floor_tangent_strikes_a_ball_without_gravity(e, spin):
    # A spins about z (tangent to the floor, normal to the line of centres): its surface at
    # the pair moves along the floor's normal, and the pair's friction presses one ball
    # into the floor, which pushes back with an impulse and its friction: the momentum
    # gained is the floor's total impulse, which lies in the floor's cone (the sum of the
    # two contacts' impulses, each in the same convex cone): +x, |along the floor| <=
    # mu_floor times it; nothing acts along z
    res, P, L = _spinning(e, spin, axis=2)
    dP = P - P[0]
    assert dP[-1, 0] > 0.01 * M * V                         # measured 0.07-0.47 kg m/s
    assert np.all(np.hypot(dP[:, 1], dP[:, 2]) <= 0.3 * dP[:, 0] + 1e-9 * M * V)
    assert np.abs(dP[:, 2]).max() <= 1e-9 * M * V
    assert np.all(res.tau[..., 0] >= -1e-12)
    for name in ("A", "B"):                                 # never into the floor
        assert res.body_state(name)[0][:, 0].min() >= R - 1e-9
