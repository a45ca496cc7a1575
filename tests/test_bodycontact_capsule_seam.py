"""A ball sliding over a capsule's end cap: the cylinder-to-cap seam, against a closed form.

A capsule B (heavy, sticking on the ground on its two end spheres) lies along x; a ball
A (a sphere, an ellipsoid with equal semi-axes, or a crossed capsule: three of
bodycontact's core functions) rests on top of B's cylinder and slides, frictionless,
along the top line at v0 towards B's end.  The top line meets the end cap at the cap's
top point, so past the seam A's centre moves as a particle on a fixed sphere of radius
R = r_A + r_B, starting at the top with speed v0, and leaves it where

    cos(theta*) = (2 + v0^2 / (g R)) / 3

(energy and the normal force's vanishing; e.g. Meriam & Kraige, *Engineering Mechanics:
Dynamics*, the particle on a smooth sphere).  B's motion is O(m_A / m_B) = 1e-4 but it
sticks on the ground and the force on it stays in the vertical plane of its axis, so it
does not move at all here.

Across the seam the pair's gap is C^1, not C^2 (cylinder, then cap).  The closed pair's
bias (island.bb_row: a difference quotient of the contact velocity along the motion)
straddled it for ~1e-4 s and was wrong by O(1) there: the gap drifted to 2.6e-9 m (over
``Tolerances.gap``) and E_diss fell by 2.2e-9 J, the normal force doing work on the
drift.  It is now differenced on the closest points' branch of its base state
(``bodycontact.bb_kin_branch``), and the crossing of the seam, where that branch and so
the RHS jump, is an event (``island.seam_events``): gap <= 2.4e-12 m, E_diss never falls
by more than round-off; nfev 1,348 -> 894 (sphere; benchmarks/closed_pair_books.py).
"""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.bodycontact import add_body_contact, group_of, pair_gap
from multifric.contact.geometry import CapsulePart, EllipsoidPart
from multifric.contact.world import BODY_STATES

G, R_B, R_A, HALF, V0 = 9.81, 0.05, 0.03, 0.1, 0.5     # m/s^2, m, m, m, m/s


def _scene(kind, v0=V0, mu=0.0):
    sc = ContactScene(gravity=(0.0, 0.0, -G))
    sc.add_plane("ground", point=(0, 0, 0), normal=(0, 0, 1))
    cap = CapsulePart((-HALF, 0, 0), (HALF, 0, 0), R_B, mass=1e3, name="cap")
    sc.add(CompositeBody([cap], name="B"), position=(0, 0, R_B), law=Coulomb(1.0))
    if kind == "sphere":
        ball = SpherePart(R_A, mass=0.1, name="ball")
    elif kind == "ellipsoid":
        ball = EllipsoidPart([R_A] * 3, mass=0.1, name="ball")
    else:                                   # a capsule across B, touching with its middle
        ball = CapsulePart((0, -0.04, 0), (0, 0.04, 0), R_A, mass=0.1, name="ball")
    sc.add(CompositeBody([ball], name="A"), position=(HALF - 0.05, 0, 2 * R_B + R_A),
           velocity=(v0, 0, 0), law=Coulomb(1.0))
    # "capsule": split into features (the default), the seam is a hand-over from the
    # inside points' sub-pair to B's end's; "capsule-one": one contact, the seam a branch
    # change of the segment-segment core (bbseam)
    add_body_contact(sc, "A", "B", law=Coulomb(mu), impact="newton:0.0",
                     split=kind != "capsule-one")
    return sc


def _lift_off(sc, res):
    """The run completed and the pair (any sub-pair of a split one) lifted off once: when."""
    assert res.status == "completed", res.message
    names = {p.name for p in group_of(sc, sc.body_pairs[0])}
    lift = [e for e in res.events if e.kind == "lift-off" and e.contact in names]
    assert len(lift) == 1, [(e.t, e.kind, e.contact) for e in res.events]
    return lift[0].t


@pytest.mark.parametrize("kind", ["sphere", "ellipsoid", "capsule", "capsule-one"])
def test_a_ball_leaves_the_end_cap_where_a_particle_leaves_a_sphere(kind):
    sc = _scene(kind)
    res = mf.contact.simulate(sc, 0.25)
    pair = sc.body_pairs[0]
    # the crossed capsule is a split pair (its inside points, then B's end on A's
    # capsule past the seam: a "hand-over"); it leaves once, from whichever holds
    t_lift = _lift_off(sc, res)

    y = res.sol(t_lift)
    oa, ob = BODY_STATES * 1, BODY_STATES * 0
    d = y[oa:oa + 3] - (y[ob:ob + 3] + np.array([HALF, 0.0, 0.0]))   # cap centre -> A
    cos_theta = d[2] / float(np.linalg.norm(d))
    exact = (2.0 + V0**2 / (G * (R_A + R_B))) / 3.0
    # 1e-9: the located lift-off (event tolerance ~1e-12 s) and B's motion (none: it sticks);
    # measured 5e-12 to 2.4e-11, and 3e-11 to 9e-11 before the seam fix (the drift is in the gap)
    assert cos_theta == pytest.approx(exact, abs=1e-9)

    closed = res.t < t_lift
    gaps = np.array([pair_gap(sc, pair, yy) for yy in res.y[closed]])
    # 1e-10 m: a tenth of Tolerances.gap; measured <= 2.4e-12 (2.6e-9 before the seam fix)
    assert np.max(np.abs(gaps)) <= 1e-10
    # the pair is frictionless and B sticks: nothing dissipates until A lands, and E_diss
    # (the contact forces' work) never falls.  1e-11 J, 1e-9 of the energies (~0.01 J):
    # the normal force's work on the gap's round-off drift, measured <= 1.9e-12 J (the
    # seam's drift made it -2.2e-9 to -2.5e-9 J before)
    assert np.max(np.abs(res.E_diss[closed])) <= 1e-11
    assert np.all(np.diff(res.E_diss) >= -1e-11)
    assert res.energy_drift <= 1e-12


@pytest.mark.parametrize("kind", ["sphere", "ellipsoid"])
def test_a_held_branch_continues_the_cylinder_past_the_end(kind):
    """``bb_kin_branch`` with the cylinder's branch held, at a point past B's end: the
    distance to B's axis line (the cylinder continued), where the plain gap is the
    distance to the end point (the cap); both against the closed forms."""
    from multifric.contact.bodycontact import bb_kin_branch
    sc = _scene(kind)
    pair = sc.body_pairs[0]
    y = sc.initial_state().astype(float)
    oa = BODY_STATES * 1
    gap0, _, _, _, branch = bb_kin_branch(sc, pair, y)
    assert branch[0][0] == "free" and abs(gap0) < 1e-12      # on the cylinder's top line
    y[oa] += 0.05 + 0.02                        # A's centre 0.02 m past B's end, x
    y[oa + 2] += 0.01                           # and 0.01 m higher
    rise, past = R_B + R_A + 0.01, 0.02         # A's centre above B's axis, past its end
    gap, *_, b2 = bb_kin_branch(sc, pair, y)
    assert b2[0] == ("end", 1.0)
    assert gap == pytest.approx(math.hypot(rise, past) - R_A - R_B, abs=1e-12)
    held = bb_kin_branch(sc, pair, y, lock=branch)[0]
    assert held == pytest.approx(rise - R_A - R_B, abs=1e-12)



@pytest.mark.parametrize("mu", [0.0, 0.1])
@pytest.mark.parametrize("kind", ["sphere", "ellipsoid", "capsule", "capsule-one"])
def test_a_fast_ball_leaves_at_the_seam(kind, mu):
    """Faster than sqrt(g R), the ball cannot follow the cap at all: it leaves at the seam.

    A slides along B's top line (N = m g there, the friction mu m g slowing it), reaching
    the seam 0.05 m on at ``t* = (v0 - sqrt(v0^2 - 2 mu g d)) / (mu g)`` (``d / v0``
    frictionless) with ``v* = v0 - mu g t*``; at v0 = 2 m/s ``v*^2 / (g R) = 4.97-5.1 > 1``,
    so on the cap's top the normal force would have to be ``m (g - v*^2 / R) < 0``: the
    pair opens exactly where the cylinder ends, and A's parabola (curvature g / v*^2 <
    1 / R) stays clear of the cap after.  Across the seam the pair's force jumps from m g
    to a pull.  Before, that jump was met first by the other events of the island - B's
    ground contacts' lift and cone functions jump with it, and the pair's own lift - handled
    on the cylinder's side of the seam, changing nothing, and met again at once: "too many
    events" at the seam (7,158-7,566 RHS; a random ground draw, a sphere sliding off a
    capsule, found it).  The RHS now holds the cylinder's branch until ``bbseam`` (the split
    crossed capsule: its inside points' sub-pair's until ``bbgate``; ``island.seam_locks``),
    where the mode is checked on the cap's branch (``island.seam_mode_holds``): 49-139 RHS."""
    v0, d = 2.0, 0.05
    sc = _scene(kind, v0, mu)
    res = mf.contact.simulate(sc, 0.04)
    pair = sc.body_pairs[0]
    # the split crossed capsule leaves from its inside points' sub-pair, at the edge of
    # its domain (bbgate), before B's end could take the force over
    t_lift = _lift_off(sc, res)
    t_seam = d / v0 if mu == 0.0 else (v0 - math.sqrt(v0**2 - 2 * mu * G * d)) / (mu * G)
    # 1e-9 s: the seam event lies SEAM_LAG (1e-12) of the segment parameter past the seam
    # (2.5e-14 s here); the rest is the located event's tolerance.  B sticks: it does not move
    assert t_lift == pytest.approx(t_seam, abs=1e-9)
    after = res.t > t_lift + 1e-6
    gaps = np.array([min(pair_gap(sc, p, yy) for p in group_of(sc, pair)) for yy in res.y[after]])
    assert gaps.size and np.all(gaps > 0.0)
    # E_diss never falls (friction's work only; 1e-11 J as above), E + E_diss holds
    assert np.all(np.diff(res.E_diss) >= -1e-11) and res.energy_drift <= 1e-12
