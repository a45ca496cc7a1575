"""``eulers-disk``: a rounded-edge disk (torus) settling under rolling resistance (issue 11).

The disk (centre circle R, tube rho, mass M, central moments I11 about its axis and
I22 about a diameter) starts in the steady motion "spinning in place" at inclination
alpha0 (angle between its plane and the ground): the centre at rest, the contact
point running round the rim at the precession rate Omega, from the steady-motion
relation of docs/rolling_disk.md with V = 0:

    omega_e = rho sin(a) cos(a) Omega / (R + rho sin(a)),
    Omega^2 = M g R / (sin(a) (I22 - I11 rho sin(a) / (R + rho sin(a)))).

Friction sticks (exact Coulomb, mu); rolling resistance mu_r (and optionally spin
friction mu_d) dissipates.  For small alpha, slowly (adiabatically) settling:
E = (3/2) M g R alpha + const, the rolling angular velocity is Omega alpha, the power
mu_r M g Omega alpha, hence (docs/eulers_disk.md)

    alpha = (mu_r^2 M g / (9 R I22)) (t0 - t)^2,      Omega ~ alpha^(-1/2),

a finite-time singularity with exponent 2 (Moffatt 2000's viscous air drag gives 1/3).
The run stops with status ``flat`` when alpha falls to alpha_stop: the torus lying
flat touches along a whole circle, a degenerate contact that is not handled.
"""

from __future__ import annotations

import math

import numpy as np

NAME = "eulers-disk"
DOC = "Euler's disk: a torus spinning in place settles under rolling resistance (stops 'flat')"
T_END = 10.0


def params():
    from . import Param
    from ...scenes import FRICTION, GRAVITY, LENGTH, MASS, MOMENT, Rule
    return {
        "g": Param(9.81, "m/s^2", "gravitational acceleration (-g n1)", GRAVITY),
        "M": Param(0.45, "kg", "mass", MASS),
        "R": Param(0.0375, "m", "radius of the torus' centre circle", LENGTH),
        "rho": Param(0.002, "m", "tube radius (rounded edge) [0 <= rho < R]"),
        "I11": Param(0.5 * 0.45 * 0.0375**2, "kg m^2", "moment about the axis (uniform disk "
                     "M R^2/2) [I11 <= 2 I22]", MOMENT),
        "I22": Param(0.25 * 0.45 * 0.0375**2, "kg m^2", "diametral moment (uniform disk M R^2/4)",
                     MOMENT),
        "alpha0": Param(20.0, "deg", "initial inclination of the disk's plane to the ground",
                        Rule(0.0, 90.0, lo_open=True, hi_open=True)),
        # the centre drifts into circular rolling as the disk settles: the needed
        # |F_t| / tau1 grows to 2.1 by alpha = 1 deg (measured), so mu = 3 keeps it sticking
        "mu": Param(3.0, "-", "Coulomb friction coefficient (mu_s = mu_k)", FRICTION),
        "mu_r": Param(1e-3, "m", "rolling-resistance length (couple bound mu_r tau1) "
                      "[0 <= mu_r <= R]"),
        "mu_d": Param(0.0, "m", "spin-friction length (couple bound mu_d tau1); 0: off "
                      "[0 <= mu_d <= R]"),
        "alpha_stop": Param(1.0, "deg", "inclination at which the run stops with status 'flat' "
                            "[0 < alpha_stop < alpha0]"),
    }


def check(p, given):
    """The rules joining parameters, naming the one the user set."""
    from ...errors import ParameterError
    from ...scenes import blame
    if not 0.0 <= p["rho"] < p["R"]:
        nm = "rho" if p["rho"] < 0 else blame(given, "rho", "R")
        raise ParameterError(nm, p[nm], f"must satisfy 0 <= rho < R (rho={p['rho']:g}, "
                             f"R={p['R']:g} m; R <= rho is no ring torus)")
    for k in ("mu_r", "mu_d"):
        if not 0.0 <= p[k] <= p["R"]:
            nm = k if p[k] < 0 else blame(given, k, "R")
            raise ParameterError(nm, p[nm], f"must satisfy 0 <= {k} <= R ({k}={p[k]:g}, "
                                 f"R={p['R']:g} m: the couple's arm lies in the contact "
                                 "patch, smaller than the disk)")
    if p["I11"] > 2.0 * p["I22"]:   # the triangle inequality I11 <= I22 + I33, I33 = I22
        nm = blame(given, "I11", "I22")
        raise ParameterError(nm, p[nm], f"must satisfy I11 <= 2 I22 (I11={p['I11']:g}, "
                             f"I22={p['I22']:g} kg m^2: the principal moments' triangle "
                             "inequality, I33 = I22)")
    if not 0.0 < p["alpha_stop"] < p["alpha0"]:
        nm = "alpha_stop" if p["alpha_stop"] <= 0 else blame(given, "alpha_stop", "alpha0")
        raise ParameterError(nm, p[nm], f"must satisfy 0 < alpha_stop < alpha0 (alpha_stop="
                             f"{p['alpha_stop']:g}, alpha0={p['alpha0']:g} deg)")


def in_place(p, alpha):
    """(Omega, omega_e) rad/s of steady spinning in place at inclination ``alpha`` (rad)."""
    sa, ca = math.sin(alpha), math.cos(alpha)
    R, rho = p["R"], p["rho"]
    k = rho * sa / (R + rho * sa)
    den = sa * (p["I22"] - p["I11"] * k)
    if not den > 0:
        from ...errors import ParameterError
        raise ParameterError("I22", p["I22"], "too small for steady spinning in place "
                             "(needs I22 > I11 rho sin(alpha0) / (R + rho sin(alpha0)))")
    Omega = math.sqrt(p["M"] * p["g"] * R / den)
    return Omega, k * ca * Omega


def build(p):
    from .. import CompositeBody, ContactScene, RollingSpin, TorusPart
    sc = ContactScene(g=p["g"], name=NAME)
    sc.add_plane("ground")
    torus = TorusPart(p["R"], p["rho"], name="rim")
    body = CompositeBody([torus], mass=p["M"], inertia=(p["I11"], p["I22"], p["I22"]),
                         name="disk")
    a = math.radians(p["alpha0"])
    up, xh, yh = np.eye(3)
    e = math.cos(a) * up + math.sin(a) * xh                 # the disk's axis
    u = -math.cos(a) * xh + math.sin(a) * up                # in its plane, "up the disk"
    C = np.column_stack([e, u, np.cross(e, u)])             # body -> world (b1 = axis)
    Omega, we = in_place(p, a)
    w = Omega * up + (we - Omega * math.cos(a)) * e         # omega = Omega z + psi_dot e
    law = RollingSpin(p["mu"], p["mu"], mu_r=p["mu_r"], mu_d=p["mu_d"])
    sc.add(body, orientation=C, omega=C.T @ w, resting_on="ground", law=law)
    s_stop = math.sin(math.radians(p["alpha_stop"]))

    def flat(t, y):     # sin(inclination) - sin(alpha_stop): axis . up = cos(alpha)
        from ...rotation import quat_to_C
        return math.sqrt(max(0.0, 1.0 - quat_to_C(y[3:7])[0, 0] ** 2)) - s_stop
    sc.stop_when = [("flat", flat, f"inclination reached alpha_stop = {p['alpha_stop']:g} deg: "
                     "lying flat, a whole circle touches (a degenerate contact, not handled)")]
    return sc


def state(res):
    """alpha (rad), Omega (rad/s, precession about the vertical) at every sample."""
    from ...rotation import quat_to_C
    x, q, v, wB = res.body_state(0)
    al, Om = [], []
    for qi, wi in zip(q, wB):
        C = quat_to_C(qi)
        e = C[:, 0]
        w = C @ wi
        ca = e[0]
        sa2 = 1.0 - ca * ca
        al.append(math.asin(min(1.0, math.sqrt(max(sa2, 0.0)))))
        Om.append((w[0] - (w @ e) * ca) / sa2)
    return np.array(al), np.array(Om)


def predicted_c(p) -> float:
    """Prefactor c of alpha = c (t0 - t)^2, rad/s^2 (small alpha, adiabatic)."""
    return p["mu_r"] ** 2 * p["M"] * p["g"] / (9.0 * p["R"] * p["I22"])


def fit(res, lo_deg=2.0, hi_deg=8.0) -> dict:
    """Fit alpha = c (t0 - t)^n over lo_deg <= alpha <= hi_deg (least squares in log alpha)."""
    from scipy.optimize import least_squares
    al, Om = state(res)
    t = res.t
    m = (al >= math.radians(lo_deg)) & (al <= math.radians(hi_deg))
    tt, aa = t[m], al[m]
    if tt.size < 10:
        return {"n": None, "samples": int(tt.size)}
    t0g = t[-1] + 0.1 * (t[-1] - tt[0])

    def resid(x):
        lc, n, t0 = x
        return lc + n * np.log(np.maximum(t0 - tt, 1e-300)) - np.log(aa)
    sol = least_squares(resid, [math.log(aa[0] / (t0g - tt[0]) ** 2), 2.0, t0g],
                        bounds=([-np.inf, 0.0, tt[-1] + 1e-9], [np.inf, 10.0, np.inf]))
    lc, n, t0 = sol.x
    return {"n": float(n), "c": float(math.exp(lc)), "t0": float(t0),
            "fit_range_deg": (lo_deg, hi_deg), "fit_t": (float(tt[0]), float(tt[-1])),
            "samples": int(tt.size), "rms_log": float(np.sqrt(np.mean(sol.fun ** 2)))}


def outputs(res) -> dict:
    p = res.scene.params
    al, Om = state(res)
    f = fit(res)
    return {"status": res.status, "t_final": res.t_final,
            "alpha_final_deg": math.degrees(float(al[-1])), "Omega_0": float(Om[0]),
            "Omega_final": float(Om[-1]), "n_fit": f.get("n"), "c_fit": f.get("c"),
            "c_predicted": predicted_c(p), "t0_fit": f.get("t0"),
            "fit_range_deg": f.get("fit_range_deg"), "fit_t": f.get("fit_t")}
