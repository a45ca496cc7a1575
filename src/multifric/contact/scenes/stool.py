"""``stool``: a rigid stool on 3 or 4 spherical feet, released at rest on an incline.

The stool is a composite body - a flat ellipsoidal seat and ``nfeet``
spherical feet on a ring - whose mass and inertia are combined from the
parts (parallel-axis theorem).  With four feet the 12 sticking rows exceed
its 6 freedoms: the forces are statically indeterminate and whether the
feet can all stick is decided over every force distribution (conic.py).

Closed form: the friction each foot needs can be taken proportional to its
normal force, so it stays at rest iff tan(alpha) <= mu_s (slip speed 0 for
as long as it is run); otherwise, as long as it does not tip, it
translates down the slope with acceleration g (sin(alpha) - mu_k cos(alpha)).
"""

from __future__ import annotations

import math

import numpy as np

NAME = "stool"
DOC = "stool on 3 or 4 spherical feet on an incline: at rest iff tan(alpha) <= mu_s"
T_END = 10.0


#: half thickness of the seat (flat ellipsoid 0.3 x 0.3 x 0.02 m, semi-axes), m
SEAT_HALF = 0.02


def params():
    from . import Param
    from ...scenes import ANGLE, FRICTION, GRAVITY, LENGTH, MASS, Rule
    return {
        "g": Param(9.81, "m/s^2", "gravitational acceleration (-g n1)", GRAVITY),
        "alpha": Param(20.0, "deg", "incline angle",
                       Rule(0.0, 90.0, hi_open=True, meaning="90: a wall, nothing rests on it")),
        "mu_s": Param(0.5, "-", "static friction coefficient of every foot", FRICTION),
        "mu_k": Param(0.4, "-", "kinetic friction coefficient of every foot, <= mu_s", FRICTION),
        "nfeet": Param(4, "-", "number of feet (3 or 4 for a stool)",
                       Rule(1, 8, integer=True)),
        "ring": Param(0.25, "m", "radius of the ring of feet", LENGTH),
        "leg": Param(0.15, "m", "foot centre below the seat centre; leg + rf > 0.02 (the feet "
                     "reach below the seat)", Rule(-LENGTH.hi, LENGTH.hi)),
        "rf": Param(0.02, "m", "foot radius",
                    Rule(LENGTH.lo, LENGTH.hi, meaning="the radius of parts 'foot0', ...")),
        "m_seat": Param(2.0, "kg", "seat mass (flat ellipsoid 0.3 x 0.3 x 0.02 m)", MASS),
        "m_foot": Param(0.1, "kg", "mass of each foot", MASS),
        "phi": Param(0.0, "deg", "turn of the ring of feet about the seat normal", ANGLE),
    }


def check(p, given):
    from . import check_mu
    from ...errors import ParameterError
    from ...scenes import blame
    check_mu(p, given)
    if not p["leg"] + p["rf"] > SEAT_HALF:   # else the seat, not the feet, touches first
        nm = blame(given, "leg", "rf")
        raise ParameterError(nm, p[nm], f"must satisfy leg + rf > {SEAT_HALF:g} m (leg="
                             f"{p['leg']:g}, rf={p['rf']:g}: the feet must reach below the "
                             f"seat, {SEAT_HALF:g} m thick below its centre)")


def make_body(p, name="stool"):
    from .. import CompositeBody, EllipsoidPart, SpherePart
    from ...errors import ParameterError
    n = int(p["nfeet"])
    if n != p["nfeet"] or not 1 <= n <= 8:
        raise ParameterError("nfeet", p["nfeet"], "must be an integer from 1 to 8")
    parts = [EllipsoidPart((0.02, 0.3, 0.3), mass=p["m_seat"], name="seat")]
    for i in range(n):
        f = 2 * math.pi * i / n + math.radians(p["phi"])
        parts.append(SpherePart(p["rf"], (-p["leg"], p["ring"] * math.cos(f),
                                          p["ring"] * math.sin(f)),
                                mass=p["m_foot"], name=f"foot{i}"))
    return CompositeBody(parts, name=name)


def build(p):
    from .. import ContactScene, Coulomb, Plane
    a = math.radians(p["alpha"])
    sc = ContactScene(g=p["g"], name=NAME)
    sc.planes.append(Plane.incline("incline", a))
    C = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0],
                  [0.0, 0.0, 1.0]])
    sc.add(make_body(p), orientation=C, resting_on="incline", law=Coulomb(p["mu_s"], p["mu_k"]))
    return sc


def closed_form(p) -> dict:
    a = math.radians(p["alpha"])
    rest = math.tan(a) <= p["mu_s"]
    acc = 0.0 if rest else p["g"] * (math.sin(a) - p["mu_k"] * math.cos(a))
    return {"at_rest": rest, "acceleration": acc,
            "downhill": np.array([-math.sin(a), math.cos(a), 0.0])}


def outputs(res) -> dict:
    p = res.scene.params
    cf = closed_form(p)
    x, q, v, w = res.body_state(0)
    T = res.t[-1]
    feet = [k for k, c in enumerate(res.contacts) if "foot" in c]
    sl = res.slip_speed[:, feet]
    d = float((x[-1] - x[0]) @ cf["downhill"])
    out = {"at_rest_exact": cf["at_rest"], "max_slip_speed": float(np.nanmax(sl)),
           "distance": d, "distance_exact": 0.5 * cf["acceleration"] * T * T,
           "max_omega": float(np.max(np.abs(w)))}
    if not cf["at_rest"]:
        out["distance_rel_err"] = abs(d - out["distance_exact"]) / out["distance_exact"]
    return out
