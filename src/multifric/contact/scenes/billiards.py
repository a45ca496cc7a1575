"""``billiards``: a ball rolling at V strikes an equal ball at rest head-on (issue 10).

Uniform solid balls (radius R, mass M, k = 2/5) on a cloth of friction
mu_k (mu_s = mu_k); the ball-ball contact is frictionless with e_n = 1
(``mu_bb`` > 0 gives it Coulomb friction: the rolling striker's front point
moves down against the struck ball, so the impact throws the striker up and
presses the struck ball into the cloth; impacts/pairs.py).
Just after the impact the striker stops but keeps its spin V/R and the
struck ball slides at V without spin.  On the cloth the kinetic friction
``mu_k M g`` turns the slip ``c = v - R w`` into rolling: for the striker
``v = mu_k g t`` and ``R w = V - (5/2) mu_k g t``, for the struck ball
``v = V - mu_k g t`` and ``R w = (5/2) mu_k g t``; each rolls after
``t = 2 |c| / (7 mu_k g)`` with ``|c| = V``, the striker at 2V/7 and the
struck ball at 5V/7.
"""

from __future__ import annotations

import math

NAME = "billiards"
DOC = "rolling ball hits an equal ball head-on: 2V/7 and 5V/7 after 2V/(7 mu_k g)"
T_END = 0.5


def params():
    from . import Param
    from ...scenes import FRICTION, GRAVITY, LENGTH, MASS, RESTITUTION, SPEED, Rule
    return {
        "g": Param(9.81, "m/s^2", "gravitational acceleration (-g n1)", GRAVITY),
        "M": Param(0.17, "kg", "mass of each ball", MASS),
        "R": Param(0.028575, "m", "radius of each ball", LENGTH),
        "V": Param(1.0, "m/s", "striker's rolling speed (n2), towards the other ball",
                   Rule(0.0, SPEED.hi, lo_open=True, meaning="V <= 0 never hits")),
        "d": Param(0.05, "m", "initial gap between the balls",
                   Rule(0.0, LENGTH.hi, defer_nonpositive=True)),     # < 0: check()
        "mu_k": Param(0.2, "-", "ball-cloth friction (mu_s = mu_k)",
                      Rule(0.0, FRICTION.hi, lo_open=True,
                           meaning="0: the balls would never roll")),
        "e_n": Param(1.0, "-", "ball-ball restitution", RESTITUTION),
        "mu_bb": Param(0.0, "-", "ball-ball friction (mu_s = mu_k; 0: frictionless)", FRICTION),
    }


def check(p, given):
    from .newtons_cradle import check_gap
    check_gap(p["d"], p["R"], "striker", "object")


def build(p):
    from .. import CompositeBody, ContactScene, Coulomb, SpherePart
    from ..bodycontact import add_body_contact
    sc = ContactScene(g=p["g"], name=NAME)
    sc.add_plane("cloth", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    R, V = p["R"], p["V"]
    law = Coulomb(p["mu_k"], p["mu_k"])
    for name, y0, v in (("striker", 0.0, V), ("object", 2 * R + p["d"], 0.0)):
        body = CompositeBody([SpherePart(R, mass=p["M"], name="ball")], name=name)
        sc.add(body, position=(R, y0, 0.0), velocity=(0.0, v, 0.0), omega=(0.0, 0.0, v / R),
               law=law)
    add_body_contact(sc, "striker", "object", e_n=p["e_n"],
                     law=Coulomb(p["mu_bb"]) if p["mu_bb"] else None)
    return sc


def closed_form(p) -> dict:
    g, V, mu, d = p["g"], p["V"], p["mu_k"], p["d"]
    t_hit = d / V
    t_roll = 2 * V / (7 * mu * g)
    return {"t_hit": t_hit, "t_roll": t_hit + t_roll, "v_striker": 2 * V / 7,
            "v_object": 5 * V / 7, "w_striker_after": V / p["R"], "v_object_after": V}


def outputs(res) -> dict:
    p = res.scene.params
    cf = closed_form(p)
    out = {}
    hit = res.events_of("impact")
    if hit:
        out["t_hit"] = hit[0].t
        out["impulse"] = hit[0].info["impulse"][0]
    for name in ("striker", "object"):
        st = [e for e in res.events if e.kind == "stick" and e.body == name and e.t > 0]
        if st:
            out[f"t_roll_{name}"] = st[0].t
            out[f"t_roll_{name}_err_s"] = st[0].t - cf["t_roll"]
        x, _, v, w = res.body_state(name)
        out[f"v_final_{name}"] = float(v[-1, 1])
        key = "v_striker" if name == "striker" else "v_object"
        out[f"v_final_{name}_rel_err"] = abs(v[-1, 1] - cf[key]) / cf[key]
    out["energy_drift"] = res.energy_drift
    return out
