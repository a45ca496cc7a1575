"""``incline-sphere``: a uniform sphere released at rest on an incline of angle alpha.

Closed form (uniform sphere, I = 2/5 M r^2): it rolls iff
tan(alpha) <= (7/2) mu_s, with acceleration (5/7) g sin(alpha) and friction
(2/7) M g sin(alpha) up the slope; otherwise it slides with acceleration
g (sin(alpha) - mu_k cos(alpha)).  Normal force M g cos(alpha) either way.
"""

from __future__ import annotations

import math

import numpy as np

NAME = "incline-sphere"
DOC = "uniform sphere on an incline: rolls iff tan(alpha) <= 7/2 mu_s"
T_END = 1.0


def params():
    from . import Param
    from ...scenes import FRICTION, GRAVITY, LENGTH, MASS, Rule
    return {
        "g": Param(9.81, "m/s^2", "gravitational acceleration (-g n1)", GRAVITY),
        "M": Param(1.0, "kg", "mass", MASS),
        "r": Param(0.1, "m", "radius", Rule(LENGTH.lo, LENGTH.hi,
                                            meaning="the radius of part 'ball'")),
        "alpha": Param(20.0, "deg", "incline angle (normal turned from n1 towards n2)",
                       Rule(0.0, 90.0, hi_open=True, meaning="90: a wall, nothing rests on it")),
        "mu_s": Param(0.3, "-", "static friction coefficient", FRICTION),
        "mu_k": Param(0.25, "-", "kinetic friction coefficient, <= mu_s", FRICTION),
    }


def check(p, given):
    from . import check_mu
    check_mu(p, given)


def build(p):
    from .. import CompositeBody, ContactScene, Coulomb, Plane, SpherePart
    a = math.radians(p["alpha"])
    sc = ContactScene(g=p["g"], name=NAME)
    sc.planes.append(Plane.incline("incline", a))
    I = 0.4 * p["M"] * p["r"] ** 2
    body = CompositeBody([SpherePart(p["r"], name="ball")], mass=p["M"], inertia=(I, I, I),
                         name="sphere")
    sc.add(body, position=(0.0, 0.0, 0.0), resting_on="incline",
           law=Coulomb(p["mu_s"], p["mu_k"]))
    return sc


def closed_form(p) -> dict:
    a = math.radians(p["alpha"])
    g, M = p["g"], p["M"]
    rolls = math.tan(a) <= 3.5 * p["mu_s"]
    acc = 5.0 / 7.0 * g * math.sin(a) if rolls else g * (math.sin(a) - p["mu_k"] * math.cos(a))
    friction = 2.0 / 7.0 * M * g * math.sin(a) if rolls else p["mu_k"] * M * g * math.cos(a)
    return {"rolls": rolls, "acceleration": acc, "friction": friction,
            "normal": M * g * math.cos(a), "downhill": np.array([-math.sin(a), math.cos(a), 0.0])}


def outputs(res) -> dict:
    p = res.scene.params
    cf = closed_form(p)
    x, q, v, w = res.body_state(0)
    T = res.t[-1]
    d = float((x[-1] - x[0]) @ cf["downhill"])
    s = float(v[-1] @ cf["downhill"])
    d_cf, s_cf = 0.5 * cf["acceleration"] * T * T, cf["acceleration"] * T
    k = 0
    # alpha = 0 (flat ground): at rest, exact distance and speed 0, no relative error
    return {"rolls": bool(res.phase[-1, k] == "stick"), "rolls_exact": cf["rolls"],
            "distance": d, "distance_exact": d_cf,
            "distance_rel_err": abs(d - d_cf) / d_cf if d_cf else None,
            "speed": s, "speed_exact": s_cf,
            "speed_rel_err": abs(s - s_cf) / s_cf if s_cf else None,
            "friction": float(np.hypot(res.tau[-1, k, 1], res.tau[-1, k, 2])),
            "friction_exact": cf["friction"], "normal": float(res.tau[-1, k, 0]),
            "normal_exact": cf["normal"]}
