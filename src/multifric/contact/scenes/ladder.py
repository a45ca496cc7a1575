"""``ladder``: a two-rail ladder released at rest against a wall.

One rigid composite of two capsule rails (length ``L`` between the centres
of their end spheres, radius ``rho``, ``w`` apart); the end spheres are the
contacts: two feet on the floor (plane ``floor``, normal n1), two tips
against the wall (plane ``wall``, normal n2).  ``theta0`` is the rails'
angle from the vertical.

Closed forms:

* frictionless (mu1 = mu2 = 0): the end centres slide on two lines offset
  by rho, so the mass centre moves on a circle of radius L/2 and, whatever
  the inertia, the tips leave the wall when cos(theta) = (2/3) cos(theta0);
* with friction mu1 (floor), mu2 (wall) it stays at rest iff theta0 <=
  theta_c, where - taking moments about the foot's contact point with both
  contacts at the limit, F1 = mu1 N1, F2 = mu2 N2, N2 = F1, N1 + F2 = M g -

      L sin(theta_c) (1 - mu1 mu2) - 2 mu1 L cos(theta_c) = 2 mu1 rho (1 + mu2),

  which tends to tan(theta_c) = 2 mu1 / (1 - mu1 mu2) as rho -> 0.
At rest its four sticking contacts (12 rows, 6 freedoms) are statically
indeterminate: the redundancy case decided by the conic program.
"""

from __future__ import annotations

import math

import numpy as np

NAME = "ladder"
DOC = "two-rail ladder against a wall: wall release at cos(theta) = 2/3 cos(theta0)"
T_END = 1.5


def params():
    from . import Param
    from ...scenes import FRICTION, GRAVITY, LENGTH, MASS, Rule
    return {
        "g": Param(9.81, "m/s^2", "gravitational acceleration (-g n1)", GRAVITY),
        "M": Param(10.0, "kg", "ladder mass (two uniform capsule rails)", MASS),
        "L": Param(4.0, "m", "rail length between the end-sphere centres", LENGTH),
        "w": Param(0.5, "m", "distance between the rails", LENGTH),
        "rho": Param(0.05, "m", "radius of the rails' end spheres",
                     Rule(LENGTH.lo, LENGTH.hi, meaning="the radius of the rails' end spheres")),
        "theta0": Param(35.0, "deg", "initial angle of the rails from the vertical",
                        Rule(0.0, 90.0, hi_open=True, meaning="90: lying on the floor")),
        "mu1": Param(0.3, "-", "floor friction coefficient (static = kinetic)", FRICTION),
        "mu2": Param(0.2, "-", "wall friction coefficient (static = kinetic)", FRICTION),
    }


def build(p):
    from .. import CapsulePart, CompositeBody, ContactScene, Coulomb, frictionless
    sc = ContactScene(g=p["g"], name=NAME)
    sc.add_plane("floor", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    sc.add_plane("wall", (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    L, w, rho = p["L"], p["w"], p["rho"]
    rails = [CapsulePart((0.0, 0.0, z), (L, 0.0, z), rho, mass=p["M"] / 2, name=nm)
             for nm, z in (("left", -w / 2), ("right", w / 2))]
    body = CompositeBody(rails, name="ladder")
    th = math.radians(p["theta0"])
    c, s = math.cos(th), math.sin(th)
    C = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])   # b1: foot -> tip
    x = np.array([rho + 0.5 * L * c, rho + 0.5 * L * s, 0.0])
    sc.add(body, position=x, orientation=C)
    for pl, mu in (("floor", p["mu1"]), ("wall", p["mu2"])):
        sc.set_law(Coulomb(mu, mu) if mu > 0 else frictionless(), plane=pl)
    return sc


def critical_angle(p) -> float:
    """theta_c (deg): at rest iff theta0 <= theta_c (see the module doc)."""
    m1, m2, L, rho = p["mu1"], p["mu2"], p["L"], p["rho"]
    A, B, Cc = 1.0 - m1 * m2, 2.0 * m1, 2.0 * m1 * rho * (1.0 + m2) / L
    s = Cc / math.hypot(A, B)
    if s >= 1.0:   # A sin(theta) - B cos(theta) < Cc at every angle: it never slips
        return 90.0
    return math.degrees(math.atan2(B, A) + math.asin(s))


def theta_of(res) -> np.ndarray:
    """Rail angle from the vertical, rad, at every sample."""
    from ...rotation import quat_to_C
    return np.array([math.acos(max(-1.0, min(1.0, quat_to_C(q)[0, 0])))
                     for q in res.body_state(0)[1]])


def outputs(res) -> dict:
    p = res.scene.params
    out = {"theta_c_deg": critical_angle(p), "at_rest_exact": p["theta0"] <= critical_angle(p)}
    lo = [e for e in res.events if e.kind == "lift-off" and e.surface == "wall"]
    if lo:
        from ...rotation import quat_to_C
        y = res.sol(lo[0].t)
        out["t_wall_release"] = lo[0].t
        out["cos_theta_release"] = float(quat_to_C(y[3:7])[0, 0])
        out["cos_theta_release_exact"] = 2.0 / 3.0 * math.cos(math.radians(p["theta0"]))
    th = theta_of(res)
    out["theta_final_deg"] = math.degrees(th[-1])
    out["max_slip_speed"] = float(np.nanmax(res.slip_speed)) if np.any(res.closed) else 0.0
    return out
