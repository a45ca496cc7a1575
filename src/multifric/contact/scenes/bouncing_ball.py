"""``bouncing-ball``: a sphere dropped from h0 onto the ground with restitution e_n (issue 10).

Closed forms (drop from rest, lowest point at height h0, g down):
first impact at ``t0 = sqrt(2 h0 / g)`` with approach speed ``v0 = g t0``;
impact j (j = 0, 1, ...) at approach speed ``v0 e^j``; apex k (after impact
k - 1) at height ``h0 e^(2k)``; impact times ``t_j = t0 + 2 (v0/g) e (1 - e^j)/(1 - e)``
accumulating at ``t_inf = t0 (1 + 2 e/(1 - e))``.

Zeno guard: the law closes the contact at the first impact whose approach
speed is below ``v_rest``; that is impact ``J = ceil(ln(v_rest/v0)/ln e)``
(so ``J + 1`` impact events, then ``rest``), and ``t_inf - t_J =
2 v0 e^(J+1) / (g (1 - e)) < 2 e v_rest / (g (1 - e))``.
"""

from __future__ import annotations

import math

NAME = "bouncing-ball"
DOC = "ball dropped with restitution e_n: apex heights h0 e^2k, accumulation time, rest"
T_END = 1.5


def params():
    from . import Param
    from ...scenes import FRICTION, GRAVITY, LENGTH, MASS, RESTITUTION, Rule
    return {
        "g": Param(9.81, "m/s^2", "gravitational acceleration (-g n1)", GRAVITY),
        "M": Param(1.0, "kg", "mass", MASS),
        "r": Param(0.1, "m", "radius (uniform solid sphere)", LENGTH),
        "h0": Param(1.0, "m", "drop height of the lowest point (> 0: it falls and bounces)",
                    LENGTH),
        "e_n": Param(0.5, "-", "coefficient of restitution", RESTITUTION),
        "v_rest": Param(1e-3, "m/s", "approach speed below which the contact closes (Zeno guard)",
                        Rule(0.0, 1e4)),
        "mu_s": Param(0.5, "-", "static friction coefficient", FRICTION),
        "mu_k": Param(0.5, "-", "kinetic friction coefficient, <= mu_s", FRICTION),
    }


def check(p, given):
    from . import check_mu
    check_mu(p, given)


def build(p):
    from .. import CompositeBody, ContactScene, Coulomb, SpherePart
    from ..impacts import NewtonCoulomb
    sc = ContactScene(g=p["g"], name=NAME)
    sc.add_plane("ground", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    r = p["r"]
    body = CompositeBody([SpherePart(r, mass=p["M"], name="ball")], name="ball")
    sc.add(body, position=(r + p["h0"], 0.0, 0.0), law=Coulomb(p["mu_s"], p["mu_k"]))
    sc.impact_law = NewtonCoulomb(p["e_n"], p["v_rest"])
    return sc


def closed_form(p) -> dict:
    """Impact times, approach speeds, apex heights, J, t_inf and the bound of the docstring."""
    g, h0, e, vr = p["g"], p["h0"], p["e_n"], p["v_rest"]
    t0 = math.sqrt(2 * h0 / g)
    v0 = g * t0
    if e <= 0:
        J = 0
    elif e >= 1:
        J = None
    else:
        J = max(0, math.ceil(math.log(vr / v0) / math.log(e))) if vr > 0 else None
    n = (J + 1) if J is not None else 30
    times = [t0 + 2 * (v0 / g) * e * (1 - e**j) / (1 - e) if e < 1 else t0 + 2 * t0 * j
             for j in range(n)]
    out = {"t0": t0, "v0": v0, "J": J, "impact_times": times,
           "approach_speeds": [v0 * e**j for j in range(n)],
           "apex_heights": [h0 * e**(2 * k) for k in range(1, n)]}
    if e < 1:
        out["t_inf"] = t0 * (1 + 2 * e / (1 - e))
        out["t_inf_bound"] = 2 * e * vr / (g * (1 - e))
    return out


def apex_heights(res, r):
    """Apex height (lowest point) of each flight after an impact, from the recorded states.

    In flight ``x + v^2/(2 g)`` is constant (ballistic); it is evaluated at the
    first sample after each impact.
    """
    import numpy as np
    sc = res.scene
    g = -sc.gravity[0]
    t_imp = [e.t for e in res.events if e.kind == "impact" and not e.info.get("closes")]
    out = []
    for ti in t_imp:
        i = int(np.searchsorted(res.t, ti, side="right"))
        if i >= len(res.t):
            break
        x, v = res.y[i, 0], res.y[i, 7]
        out.append(x - r + v * v / (2 * g))
    return out


def outputs(res) -> dict:
    p = res.scene.params
    cf = closed_form(p)
    imp = [e for e in res.events if e.kind == "impact"]
    out = {"n_impacts": len(imp), "n_events": res.n_events}
    ap = apex_heights(res, p["r"])
    if ap:
        n = min(10, len(ap))
        out["apex_max_rel_err_first10"] = max(abs(a - c) / c for a, c in
                                              zip(ap[:n], cf["apex_heights"][:n]))
    rest = [e for e in res.events if e.kind == "rest"]
    if rest:
        out["t_rest"] = rest[0].t
        if "t_inf" in cf:
            out["t_inf"] = cf["t_inf"]
            out["t_inf_minus_t_rest"] = cf["t_inf"] - rest[0].t
            out["t_inf_bound"] = cf["t_inf_bound"]
    if cf["J"] is not None:
        out["J_closed_form"] = cf["J"]
    out["E_diss"] = float(res.E_diss[-1])
    out["energy_drift"] = res.energy_drift
    return out
