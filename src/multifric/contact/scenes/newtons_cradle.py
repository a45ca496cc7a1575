"""``newtons-cradle``: n equal balls in a row on a frictionless table, the first striking (issue 10).

Ball 1 moves at V towards balls 2..n, which touch each other.  Frictionless
ball-ball contacts with restitution e_n.  ``mode=0`` solves the touching
row as one simultaneous impact (Poisson LCP, bodycontact.py); ``mode=1``
resolves it pair by pair (sequential).  For e_n = 1 the simultaneous
law gives the rigid-row answer: compression brings all n balls to V/n, the
restitution doubles the impulses, so ball 1 leaves at ``(2/n - 1) V`` and
balls 2..n together at ``2V/n`` (n = 3: -V/3, 2V/3, 2V/3; n = 5: -3V/5 and
2V/5); sequential pairwise impacts pass the momentum along: balls 1..n-1 at
rest, ball n at V (the laboratory cradle).  Both conserve momentum and
energy (e_n = 1).
"""

from __future__ import annotations

NAME = "newtons-cradle"
DOC = "n balls in a row, the first strikes: simultaneous LCP vs sequential impacts"
T_END = 0.05


def params():
    from . import Param
    from ...scenes import FLAG, GRAVITY, LENGTH, MASS, RESTITUTION, SPEED, Rule
    return {
        "g": Param(9.81, "m/s^2", "gravitational acceleration (-g n1)", GRAVITY),
        "M": Param(0.1, "kg", "mass of each ball", MASS),
        "R": Param(0.02, "m", "radius of each ball", LENGTH),
        "n": Param(3, "-", "number of balls", Rule(2, 10, integer=True)),
        "V": Param(1.0, "m/s", "speed of ball 1 (n2), towards the others",
                   Rule(0.0, SPEED.hi, lo_open=True, meaning="V <= 0 never hits")),
        "d": Param(0.01, "m", "initial gap between ball 1 and ball 2",
                   Rule(0.0, LENGTH.hi, defer_nonpositive=True)),     # < 0: check()
        "e_n": Param(1.0, "-", "ball-ball restitution", RESTITUTION),
        "mode": Param(0, "-", "0: simultaneous (LCP); 1: sequential pairwise impacts",
                      Rule(choices=FLAG.choices, meaning="0: simultaneous; 1: sequential")),
    }


def check_gap(d, R, a, b):
    """The gap ``d`` between balls ``a`` and ``b`` (radius R, ``b`` ahead of ``a`` by
    ``2 R + d``) must be >= 0: they would overlap (the message names both and the
    depth), or ``b`` would lie behind ``a``.  The Rule of ``d`` leaves ``d < 0`` to this."""
    from ...errors import ParameterError
    if d >= 0:
        return
    depth = 2 * R - abs(2 * R + d)
    if depth > 0:
        raise ParameterError("d", d, f"must be >= 0 m: balls {a!r} and {b!r} would start "
                             f"overlapping by depth {depth:.6g} m")
    raise ParameterError("d", d, f"must be >= 0 m: ball {b!r} would lie behind {a!r}, "
                         "which moves away from it (no impact)")


def check(p, given):
    check_gap(p["d"], p["R"], "ball1", "ball2")


def build(p):
    from ...errors import ParameterError
    from .. import CompositeBody, ContactScene, SpherePart, frictionless
    from ..bodycontact import add_body_contact
    n = int(p["n"])
    if n != p["n"] or not 2 <= n <= 10:
        raise ParameterError("n", p["n"], "must be an integer in [2, 10]")
    if p["mode"] not in (0, 1):
        raise ParameterError("mode", p["mode"], "must be 0 (simultaneous) or 1 (sequential)")
    sc = ContactScene(g=p["g"], name=NAME)
    sc.add_plane("table", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    R = p["R"]
    for i in range(n):
        y0 = 0.0 if i == 0 else p["d"] + 2 * R * i
        body = CompositeBody([SpherePart(R, mass=p["M"], name="ball")], name=f"ball{i + 1}")
        sc.add(body, position=(R, y0, 0.0), velocity=(0.0, p["V"] if i == 0 else 0.0, 0.0),
               law=frictionless())
    for i in range(n - 1):
        add_body_contact(sc, f"ball{i + 1}", f"ball{i + 2}", e_n=p["e_n"])
    sc.bb_mode = "sequential" if p["mode"] else "simultaneous"
    return sc


def closed_form(p) -> list:
    """Speeds (n2) after the impact, e_n = 1."""
    n, V = int(p["n"]), p["V"]
    if p["mode"]:
        return [0.0] * (n - 1) + [V]
    return [(2.0 / n - 1.0) * V] + [2.0 * V / n] * (n - 1)


def outputs(res) -> dict:
    import numpy as np
    p = res.scene.params
    n = int(p["n"])
    v = np.array([res.body_state(i)[2][-1, 1] for i in range(n)])
    M = p["M"]
    out = {"speeds_after": v.tolist(),
           "momentum_error": float(abs(M * v.sum() - M * p["V"]) / (M * p["V"])),
           "n_impacts": len(res.events_of("impact")),
           "E_diss": float(res.E_diss[-1]), "energy_drift": res.energy_drift}
    if p["e_n"] == 1.0:
        out["speeds_max_err"] = float(np.max(np.abs(v - closed_form(p))))
    return out
