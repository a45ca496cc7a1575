"""``superball``: a spinning ball with horizontal speed hitting the ground (Garwin 1969).

A uniform solid sphere (radius R, mass M, ``k = I/(M R^2) = 2/5``) is
dropped from height h0 (lowest point) with horizontal speed V (along n2) and
spin w (about n3; rolling would be V = R w).  It arrives with approach speed
``U = sqrt(2 g h0)`` and contact-point slip ``c = V - R w``.

With grip (``grip=1``: Garwin's infinite friction) the superball law gives
``U+ = e_n U`` and ``c+ = -e_t c``; the tangential impulse ``P_t = M (V+ - V)``
acts at ``-R n1`` so ``R w+ = R w - (V+ - V)/k``, hence

    V+   = ((1 - e_t k) V + (1 + e_t) k R w) / (1 + k)
    R w+ = ((1 + e_t) V + (k - e_t) R w) / (1 + k)

(e_t = 1, k = 2/5: V+ = (3 V + 4 R w)/7; e_t = 0: rolling at (V + k R w)/(1 + k)).
With finite friction (``grip=0``) the grip is kept iff ``|P_t| <= mu_s P_n``,
``P_n = M (1 + e_n) U``; otherwise the ball slides through the impact
(Stronge): ``V+ = V - mu_k s P_n/M``, ``R w+ = R w + mu_k s P_n/(k M)``, ``s = sign c``,
as long as the slip does not stop, i.e. ``|c| > (1 + 1/k) mu_k P_n / M``.
"""

from __future__ import annotations

import math

import numpy as np

NAME = "superball"
DOC = "spinning ball hits the ground with e_n and tangential restitution e_t (Garwin)"
T_END = 0.15


def params():
    from . import Param
    from ...scenes import FLAG, FRICTION, GRAVITY, LENGTH, MASS, RESTITUTION, SPEED, SPIN, Rule
    return {
        "g": Param(9.81, "m/s^2", "gravitational acceleration (-g n1)", GRAVITY),
        "M": Param(0.05, "kg", "mass", MASS),
        "R": Param(0.025, "m", "radius (uniform solid sphere)", LENGTH),
        "h0": Param(0.05, "m", "drop height of the lowest point (> 0: it falls and hits)",
                    LENGTH),
        "V": Param(1.0, "m/s", "horizontal speed (n2)", SPEED),
        "w": Param(20.0, "rad/s", "spin about n3 (rolling: V = R w)", SPIN),
        "e_n": Param(1.0, "-", "normal restitution", RESTITUTION),
        "e_t": Param(1.0, "-", "tangential restitution", Rule(-1.0, 1.0)),
        "grip": Param(1.0, "-", "1: infinite friction (Garwin); 0: Coulomb mu_s, mu_k",
                      Rule(choices=FLAG.choices, meaning="1: infinite friction (Garwin); "
                           "0: Coulomb mu_s, mu_k")),
        "mu_s": Param(0.3, "-", "static friction coefficient (grip=0)", FRICTION),
        "mu_k": Param(0.3, "-", "kinetic friction coefficient (grip=0), <= mu_s", FRICTION),
    }


def check(p, given):
    from . import check_mu, check_unused
    check_unused(p, given, ("mu_s", "mu_k"), "grip", 1.0,
                 "infinite friction; mu_s, mu_k are for grip=0")
    check_mu(p, given)


def build(p):
    from .. import CompositeBody, ContactScene, Coulomb, SpherePart
    from ..impacts import Superball
    sc = ContactScene(g=p["g"], name=NAME)
    sc.add_plane("ground", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    R = p["R"]
    body = CompositeBody([SpherePart(R, mass=p["M"], name="ball")], name="ball")
    law = Coulomb(math.inf, math.inf) if p["grip"] else Coulomb(p["mu_s"], p["mu_k"])
    sc.add(body, position=(R + p["h0"], 0.0, 0.0), velocity=(0.0, p["V"], 0.0),
           omega=(0.0, 0.0, p["w"]), law=law)
    sc.impact_law = Superball(p["e_n"], p["e_t"], v_rest=0.0)
    return sc


def closed_form(p) -> dict:
    """Post-impact (U+, V+, w+) and the branch ("grip" or "slide") of the docstring."""
    k = 0.4
    M, R, V, w = p["M"], p["R"], p["V"], p["w"]
    U = math.sqrt(2 * p["g"] * p["h0"])
    et, en = p["e_t"], p["e_n"]
    c = V - R * w
    Vg = ((1 - et * k) * V + (1 + et) * k * R * w) / (1 + k)
    Rwg = ((1 + et) * V + (k - et) * R * w) / (1 + k)
    Pn = M * (1 + en) * U
    Pt = M * (Vg - V)
    if p["grip"] or abs(Pt) <= p["mu_s"] * Pn:
        return {"branch": "grip", "U+": en * U, "V+": Vg, "w+": Rwg / R, "U": U}
    s = math.copysign(1.0, c)
    mu = p["mu_k"]
    if abs(c) <= (1 + 1 / k) * mu * Pn / M:
        return {"branch": "slide-stick", "U+": en * U, "V+": None, "w+": None, "U": U}
    return {"branch": "slide", "U+": en * U, "V+": V - mu * s * Pn / M,
            "w+": (R * w + mu * s * Pn / (k * M)) / R, "U": U}


def post_impact(res):
    """(U+, V+, w+) from the first recorded state after the first impact."""
    ev = [e for e in res.events if e.kind == "impact"]
    if not ev:
        return None
    i = int(np.searchsorted(res.t, ev[0].t, side="right")) - 1   # the segment's first state
    y = res.y[i]
    return y[7], y[8], y[12], ev[0]


def outputs(res) -> dict:
    p = res.scene.params
    cf = closed_form(p)
    out = {"branch": cf["branch"]}
    pi = post_impact(res)
    if pi is None:
        return out
    U, V, w, ev = pi
    out.update({"U+": float(U), "V+": float(V), "w+": float(w),
                "through": ev.info.get("through_detail"),
                "impulse_n": ev.info["impulse"][0], "impulse_t": ev.info["impulse"][1],
                "energy_lost": ev.info["energy_lost"]})
    for key, val in (("U+", U), ("V+", V), ("w+", w)):
        if cf[key] is not None:
            out[f"{key}_rel_err"] = abs(val - cf[key]) / max(abs(cf[key]), 1e-300)
    out["energy_drift"] = res.energy_drift
    return out
