"""``tippe-top``: a ball with a peg (Leine & Glocker 2003 parameters).

m = 6e-3 kg, I1 = 7e-7 (symmetry axis b1), I2 = I3 = 8e-7 kg m^2; ball radius
15 mm whose centre is 3 mm above the mass centre along b1; peg sphere
5 mm at 16 mm above the mass centre; mu = 0.3; released with the axis
tilted theta0 = 0.1 rad from the vertical, spinning 180 rad/s about it,
the mass centre at rest (the contact point slips).

* ``law=0``: exact Coulomb with true sticking - the slip dies within a few
  hundredths of a second and the top then rolls, rising upright: it does
  not turn over (inversion needs sliding).  With ``r_c`` > 0 (issue 11) the
  contact has Leine & Glocker's Coulomb-Contensou spin friction: a spinning
  contact holds no tangential force, keeps sliding and the top inverts.
* ``law=1``: the regularised law -mu tau1 v/(|v| + eps_v): it keeps sliding
  and turns over onto its peg (the peg touches when 15 + 13 cos(theta) = 5 mm,
  theta = 140.3 deg), at a time that depends strongly on eps_v.
"""

from __future__ import annotations

import math

import numpy as np

NAME = "tippe-top"
DOC = "tippe top: exact Coulomb rolls upright; regularised law turns over onto its peg"
T_END = 10.0


#: ball and peg radii, their centres above the mass centre along b1, m (Leine & Glocker)
BALL_R, BALL_C, PEG_R, PEG_C = 0.015, 0.003, 0.005, 0.016
#: the tilt at which the peg touches the ground: 15 + 13 cos(theta) = 5 mm, 2.448 rad
THETA_PEG = math.acos((PEG_R - BALL_R) / (PEG_C - BALL_C))


def params():
    from . import Param
    from ...scenes import FLAG, FRICTION, GRAVITY, SPEED_SCALE, SPIN, Rule
    return {
        "g": Param(9.81, "m/s^2", "gravitational acceleration (-g n1)", GRAVITY),
        "mu": Param(0.3, "-", "friction coefficient (mu_s = mu_k)", FRICTION),
        # in rad, unlike the other scenes' angles (tests and figures use it so)
        "theta0": Param(0.1, "rad", "initial tilt of the symmetry axis from the vertical, in "
                        "RADIANS (not deg: 0.1 rad = 5.7 deg)",
                        Rule(0.0, THETA_PEG, hi_open=True,
                             meaning=f"{THETA_PEG:.4g} rad = {math.degrees(THETA_PEG):.4g} deg: "
                             "the peg touches the ground")),
        "spin": Param(180.0, "rad/s", "initial spin about the symmetry axis", SPIN),
        "law": Param(0.0, "-", "0: exact Coulomb with sticking; 1: regularised (eps_v)",
                     Rule(choices=FLAG.choices, meaning="0: exact Coulomb with sticking; "
                          "1: regularised (eps_v)")),
        "eps_v": Param(1e-2, "m/s", "regularised law's speed (law=1)", SPEED_SCALE),
        "r_c": Param(0.0, "m", "Contensou radius of spin friction with law=0 (issue 11; "
                     "Leine & Glocker: 5e-4; at most the ball radius); 0: pure Coulomb",
                     Rule(0.0, BALL_R)),
    }


def check(p, given):
    from . import check_unused
    check_unused(p, given, ("eps_v",), "law", 0.0, "exact Coulomb; eps_v is the regularised "
                 "law's, law=1")
    check_unused(p, given, ("r_c",), "law", 1.0, "the regularised law has no spin friction; "
                 "r_c is for law=0")


def build(p):
    from .. import CompositeBody, ContactScene, Coulomb, Regularised, SpherePart
    sc = ContactScene(g=p["g"], name=NAME)
    sc.add_plane("ground")
    b = CompositeBody([SpherePart(BALL_R, (BALL_C, 0.0, 0.0), name="ball"),
                       SpherePart(PEG_R, (PEG_C, 0.0, 0.0), name="peg")], mass=6e-3,
                      inertia=(7e-7, 8e-7, 8e-7), name="top")
    th = p["theta0"]
    c, s = math.cos(th), math.sin(th)
    C = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    law = Regularised(p["mu"], p["eps_v"]) if p["law"] else Coulomb(p["mu"], p["mu"])
    if p["r_c"] and not p["law"]:       # issue 11: Coulomb-Contensou spin friction
        from ..friction import RollingSpin
        law = RollingSpin(p["mu"], p["mu"], r_c=p["r_c"])
    sc.add(b, orientation=C, omega=(p["spin"], 0.0, 0.0), resting_on="ground", law=law)
    return sc


def theta(res) -> np.ndarray:
    """Tilt of the symmetry axis from the vertical, rad, at every sample."""
    from ...rotation import quat_to_C
    return np.array([math.acos(max(-1.0, min(1.0, quat_to_C(q)[0, 0])))
                     for q in res.body_state(0)[1]])


def outputs(res) -> dict:
    th = theta(res)
    out = {"theta_max_deg": math.degrees(float(th.max())),
           "theta_final_deg": math.degrees(float(th[-1]))}
    st = [e for e in res.events if e.kind == "stick"]
    out["t_stick"] = st[0].t if st else None
    i = np.nonzero(th > math.pi / 2)[0]
    if i.size and i[0] == 0:
        out["t_theta_90"] = 0.0         # released past 90 deg (theta0 > pi/2): no crossing
    elif i.size:
        from scipy.optimize import brentq
        from ...rotation import quat_to_C
        f = lambda t: quat_to_C(res.sol(t)[3:7])[0, 0]  # noqa: E731  cos(theta)
        out["t_theta_90"] = brentq(f, res.t[i[0] - 1], res.t[i[0]], xtol=1e-12)
    else:
        out["t_theta_90"] = None
    peg = [e for e in res.events if e.contact.startswith("top/peg") and e.kind in
           ("impact", "touch-down")]
    out["t_peg_touch"] = peg[0].t if peg else None
    return out
