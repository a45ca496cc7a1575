"""``hopping-sphere``: the eccentric sphere of tests/hard, going on after lift-off.

A sphere of radius r whose mass centre sits e from its centre, released
rolling (mass centre at the bottom) at spin omega0 about a horizontal axis.
Rolling without slip (``rolling=1``: infinite friction, the hard-case
hand calculation's assumption) the normal force falls to zero at the
hand-computed instant (energy + Lagrange; tests/hard/test_hard_cases.py)
while the rolling still needs a finite friction force: neither staying
closed (tau1 < 0) nor lifting (the contact point would accelerate into the
ground once the friction force is gone) is consistent, so the run stops
there with status "no consistent mode".  With finite friction (default
mu = 0.5) the contact slips first - the friction needed for rolling leaves
the shrinking cone - then lifts off; the sphere flies (mass centre on a
parabola, isotropic inertia: angular velocity constant), touches down with
an approach speed (a perfectly inelastic impact with a Coulomb friction
impulse) and rolls again.
"""

from __future__ import annotations

import math

import numpy as np

NAME = "hopping-sphere"
DOC = "eccentric sphere: lift-off, flight, touch-down impact, rolling again"
T_END = 1.0


def params():
    from . import Param
    from ...scenes import FLAG, FRICTION, GRAVITY, LENGTH, MASS, MOMENT, SPIN, Rule
    return {
        "g": Param(9.81, "m/s^2", "gravitational acceleration (-g n1)", GRAVITY),
        "M": Param(1.0, "kg", "mass", MASS),
        "r": Param(0.1, "m", "radius", LENGTH),
        "e": Param(0.05, "m", "mass centre offset from the sphere's centre [0 <= e < r]"),
        "I": Param(2e-3, "kg m^2", "central moment (isotropic)", MOMENT),
        "omega0": Param(45.0, "rad/s", "initial spin about n3 (rolling, mass centre at the "
                        "bottom)", SPIN),
        "rolling": Param(0.0, "-", "1: infinite friction (never slips; stops at N = 0); "
                         "0: Coulomb",
                         Rule(choices=FLAG.choices,
                              meaning="1: infinite friction; 0: Coulomb mu_s, mu_k")),
        "mu_s": Param(0.5, "-", "static friction coefficient (rolling=0)", FRICTION),
        "mu_k": Param(0.4, "-", "kinetic friction coefficient (rolling=0), <= mu_s", FRICTION),
    }


def check(p, given):
    from . import check_mu, check_unused
    from ...errors import ParameterError
    from ...scenes import blame
    r, e = p["r"], p["e"]
    if not 0.0 <= e < r:
        # the mass centre of a body bounded by this sphere lies inside it
        nm = "e" if e < 0 else blame(given, "e", "r")
        raise ParameterError(nm, p[nm], f"must satisfy 0 <= e < r (e={e:g}, r={r:g} m: mass "
                             "centre inside the sphere)")
    check_unused(p, given, ("mu_s", "mu_k"), "rolling", 1.0,
                 "infinite friction; mu_s, mu_k are for rolling=0")
    check_mu(p, given)


def build(p):
    from .. import CompositeBody, ContactScene, Coulomb, SpherePart
    sc = ContactScene(g=p["g"], name=NAME)
    sc.add_plane("ground", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    r, e = p["r"], p["e"]
    body = CompositeBody([SpherePart(r, (e, 0.0, 0.0), name="ball")], mass=p["M"],
                         inertia=(p["I"],) * 3, name="sphere")
    law = Coulomb(math.inf, math.inf) if p["rolling"] else Coulomb(p["mu_s"], p["mu_k"])
    w = p["omega0"]
    sc.add(body, position=(r - e, 0.0, 0.0), velocity=(0.0, w * (r - e), 0.0),
           omega=(0.0, 0.0, w), law=law)
    return sc


def outputs(res) -> dict:
    ev = res.events
    out = {}
    lo = [e for e in ev if e.kind == "lift-off"]
    im = [e for e in ev if e.kind in ("impact", "touch-down")]
    if lo:
        out["t_lift_off"] = lo[0].t
    if im:
        out["t_touch_down"] = im[0].t
        out["impact_energy_lost"] = im[0].info.get("energy_lost")
        out["approach_speed"] = im[0].info.get("approach_speed")
    # flights: each lift-off starts one, and so does each impact the ball rebounds from
    # (its contact open in the sample just after the impact)
    def rebounds(e):
        at = np.flatnonzero(res.t == e.t)
        return bool(at.size) and res.phase[at[-1], res.k(e.contact)] == "open"
    out["n_hops"] = len(lo) + sum(rebounds(e) for e in im)
    out["E_diss"] = float(res.E_diss[-1])
    return out
