"""Textbook closed forms for ``tests/test_closed_forms_extra.py`` (kept apart from the engine).

Every function here is independent of multifric's engines: plain formulas (and, for the
rocking periods, a quadrature of the energy integral).  SI units throughout; ``g`` is the
magnitude of gravity.

* :func:`plane_fall_line` - the downhill unit vector of a plane of any pose under a gravity
  vector;
* :func:`sphere_on_incline` - a uniform sphere released on an incline: rolls iff
  ``tan(theta) <= 7/2 mu_s`` at ``5/7 g sin(theta)``, else slides at
  ``g (sin(theta) - mu_k cos(theta))`` while its spin grows at ``5 mu_k g cos(theta)/(2 r)``;
* :func:`sphere_thrown_up_incline` - thrown straight up the fall line without spin: slips
  (friction downhill) until ``t* = v0 / (g sin(theta) + 7/2 mu_k g cos(theta))``, then rolls
  (decelerating at ``5/7 g sin(theta)``, and back down);
* :func:`sphere_masse` - a sphere sliding with any spin on a horizontal plane: the slip
  keeps its direction, the centre moves on a parabola until ``t* = 2 |u0| / (7 mu g)``, then
  on a line at ``v_f = 5/7 v0 + 2/7 r omega0 x n``;
* :func:`cylinder_on_incline` - a body rolling on a circle of radius ``r`` (a capsule lying
  across the slope): rolls iff ``tan(theta) <= mu_s (1 + m r^2 / I)`` at
  ``g sin(theta) / (1 + I/(m r^2))``;
* :func:`sphere_in_groove` - a uniform sphere in a symmetric V-groove (two planes, each
  normal turned by ``beta`` from the groove's mid-plane normal, the groove's floor line
  inclined at ``alpha``): it rolls about the line through its two contact points, at
  distance ``d = r cos(beta)`` from its centre, so ``a = g sin(alpha) / (1 + 2 / (5
  cos^2 beta))``; sliding ``a = g (sin(alpha) - mu_k cos(alpha) / cos(beta))``; the rolling
  thresholds with and without a squeeze (see the function);
* :func:`rocking_period` - the exact period of a convex body rocking in a plane on a
  horizontal floor, rolling or frictionless, from the energy integral (any amplitude);
* :func:`top_steady_precession` - the slow steady precession of a heavy symmetric top whose
  tip slides on a frictionless floor (its mass centre at rest):
  ``m g l = Omega (I3 omega3 - I1 Omega cos(theta))``;
* :func:`ball_into_cushion` - a ball rolling into a vertical wall (contact at the centre's
  height): frictionless wall, or a rough one with Stronge's (= Poisson's = Newton's, for a
  sphere) restitution.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad

__all__ = ["plane_fall_line", "sphere_on_incline", "sphere_thrown_up_incline", "sphere_masse",
           "cylinder_on_incline", "sphere_in_groove", "rocking_period",
           "eccentric_sphere_rocking", "ellipsoid_rocking", "top_steady_precession",
           "ball_into_cushion"]


def plane_fall_line(normal, gravity) -> tuple[np.ndarray, float]:
    """(downhill unit vector, tilt theta in rad) of a plane of unit ``normal`` under ``gravity``."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    g = np.asarray(gravity, float)
    gt = g - (g @ n) * n
    theta = math.atan2(float(np.linalg.norm(gt)), float(-(g @ n)))
    return gt / np.linalg.norm(gt), theta


def sphere_on_incline(theta, mu_s, mu_k, g, M, r) -> dict:
    """Uniform sphere (I = 2/5 M r^2) released at rest on an incline of tilt ``theta`` (rad)."""
    s, c = math.sin(theta), math.cos(theta)
    rolls = math.tan(theta) <= 3.5 * mu_s
    if rolls:
        acc, fric = 5.0 / 7.0 * g * s, 2.0 / 7.0 * M * g * s
        alpha_dot, slip_rate = acc / r, 0.0
    else:
        acc, fric = g * (s - mu_k * c), mu_k * M * g * c
        alpha_dot = 2.5 * mu_k * g * c / r          # spin-up: torque r F over I = 2/5 M r^2
        slip_rate = g * s - 3.5 * mu_k * g * c      # d|v_slip|/dt = a - r alpha_dot
    return {"rolls": rolls, "acc": acc, "friction": fric, "normal": M * g * c,
            "alpha_dot": alpha_dot, "slip_rate": slip_rate,
            # friction work mu_k N int |v_slip| dt, |v_slip| = slip_rate t
            "E_diss": ((lambda t: 0.0) if rolls
                       else (lambda t: mu_k * M * g * c * 0.5 * slip_rate * t * t))}


def sphere_thrown_up_incline(theta, mu_k, g, M, v0) -> dict:
    """Thrown up the fall line at ``v0`` without spin (the slip is v0 up the slope at t = 0).

    Friction ``mu_k M g cos(theta)`` acts downhill while it slips: the centre decelerates at
    ``a1 = g (sin + mu_k cos)`` and the slip at ``g sin + 7/2 mu_k g cos``.  From ``t*`` it
    rolls (assumed: ``tan(theta) <= 7/2 mu_s``) at ``-5/7 g sin`` along the up direction.
    ``s(t)`` is the distance travelled up the slope.
    """
    sn, cs = math.sin(theta), math.cos(theta)
    ts = v0 / (g * sn + 3.5 * mu_k * g * cs)
    a1 = g * (sn + mu_k * cs)
    vs = v0 - a1 * ts
    a2 = 5.0 / 7.0 * g * sn

    def s(t):
        t = np.asarray(t, float)
        tt = np.minimum(t, ts)
        return v0 * tt - 0.5 * a1 * tt * tt + np.where(
            t > ts, vs * (t - ts) - 0.5 * a2 * (t - ts) ** 2, 0.0)
    return {"t_stick": ts, "v_stick": vs, "s": s,
            "E_diss": mu_k * M * g * cs * 0.5 * v0 * ts}    # mu_k N * (slip distance v0 t*/2)


def sphere_masse(v0, w0, n, mu, g, M, r) -> dict:
    """Uniform sphere on a horizontal plane (unit normal ``n``, gravity ``-g n``), any spin.

    ``v0`` centre velocity (in the plane), ``w0`` world angular velocity.  The slip
    ``u = v + w x (-r n)`` keeps its direction ``e`` (it changes at ``-7/2 mu g e``), so the
    friction ``-mu M g e`` is constant: a parabola until ``t* = 2|u0|/(7 mu g)``, then a line.
    """
    v0, w0, n = (np.asarray(a, float) for a in (v0, w0, n))
    u0 = v0 + np.cross(w0, -r * n)
    e = u0 / np.linalg.norm(u0)
    ts = 2.0 * np.linalg.norm(u0) / (7.0 * mu * g)
    vf = v0 - mu * g * ts * e
    wf = (w0 @ n) * n + np.cross(n, vf) / r       # rolling: vf = r wf x n; spin about n kept

    def x(t, x0):
        t = np.asarray(t, float)[:, None]
        tt = np.minimum(t, ts)
        return (np.asarray(x0, float) + v0 * tt - 0.5 * mu * g * e * tt * tt
                + vf * np.maximum(t - ts, 0.0))
    return {"t_stick": ts, "v_final": vf, "w_final": wf, "slip_dir": e, "x": x,
            "v_final_5_7": 5.0 / 7.0 * v0 + 2.0 / 7.0 * r * np.cross(w0, n),
            "E_diss": mu * M * g * np.linalg.norm(u0) * ts / 2.0}


def cylinder_on_incline(theta, mu_s, mu_k, g, M, r, I_axis) -> dict:
    """A body rolling on a circle of radius r about its axis (moment I_axis), axis horizontal."""
    kap = I_axis / (M * r * r)
    rolls = math.tan(theta) <= mu_s * (1.0 + 1.0 / kap)
    acc = g * math.sin(theta) / (1.0 + kap) if rolls else g * (math.sin(theta) - mu_k * math.cos(theta))
    return {"rolls": rolls, "acc": acc, "theta_c": math.atan(mu_s * (1.0 + 1.0 / kap)),
            "friction": (M * g * math.sin(theta) * kap / (1 + kap) if rolls
                         else mu_k * M * g * math.cos(theta))}


def sphere_in_groove(alpha, beta, mu_s, mu_k, g, M, r) -> dict:
    """Uniform sphere in a symmetric V-groove: floor line at ``alpha``, half-opening ``beta``.

    Each plane's normal makes the angle ``beta`` with the groove's mid-plane normal, so each
    carries ``N0 = M g cos(alpha) / (2 cos(beta))`` without a squeeze.  Rolling needs the
    friction ``F = M (g sin(alpha) - a) / 2`` along the groove at each contact.

    Thresholds (both for mu_s): ``alpha_sym`` - with the symmetric forces N0 (the forces an
    elastic contact model would give), rolls iff ``F <= mu_s N0``; ``alpha_any`` - the rigid
    problem is indeterminate (a squeeze along the line of the contact points changes the
    normal forces and adds transverse friction, ``lambda sin(beta)`` and ``lambda
    cos(beta)``): some distribution is inside both cones iff ``F sqrt(1 - k^2) <= mu_s N0``,
    ``k = mu_s tan(beta) < 1`` (maximising ``mu_s (N0 + lambda sin b) - sqrt(F^2 + lambda^2
    cos^2 b)`` over lambda); for ``k >= 1`` (a self-locking wedge) always.
    """
    cb = math.cos(beta)
    acc = g * math.sin(alpha) / (1.0 + 2.0 / (5.0 * cb * cb))
    c = 1.0 - 1.0 / (1.0 + 2.0 / (5.0 * cb * cb))      # F = M g sin(alpha) c / 2
    k = mu_s * math.tan(beta)
    a_sym = math.atan(mu_s / (c * cb))
    a_any = math.atan(mu_s / (c * cb * math.sqrt(1.0 - k * k))) if k < 1 else math.pi / 2
    N0 = M * g * math.cos(alpha) / (2.0 * cb)
    d = r * cb
    I = 0.4 * M * r * r
    return {"acc_roll": acc, "acc_slide": g * (math.sin(alpha) - mu_k * math.cos(alpha) / cb),
            "alpha_dot_slide": 2.0 * mu_k * N0 * d / I, "N0": N0,
            "alpha_sym": a_sym, "alpha_any": a_any, "k": k}


def rocking_period(I_eff, dV, th0) -> float:
    """Period of a symmetric oscillation ``-th0 .. th0`` with energy ``1/2 I_eff(th) thdot^2 + V(th)``.

    ``dV(th) = V(th0) - V(th) > 0`` inside.  ``T = 4 int_0^th0 sqrt(I_eff / (2 dV)) dth``,
    with ``th = th0 sin(phi)`` to remove the end-point singularity (the integrand is then
    smooth).  scipy ``quad`` to 1e-13 relative.
    """
    def f(p):
        if p >= 0.5 * math.pi:
            p = 0.5 * math.pi - 1e-12
        th = th0 * math.sin(p)
        return th0 * math.cos(p) * math.sqrt(I_eff(th) / (2.0 * dV(th)))
    val, _ = quad(f, 0.0, 0.5 * math.pi, epsabs=0.0, epsrel=1e-13, limit=200)
    return 4.0 * val


def eccentric_sphere_rocking(M, r, h, I, th0, g, rolling=True) -> dict:
    """Sphere of radius r, mass centre h below its centre, moment I about the mass centre.

    Rolling: ``I_eff = I + M |CP|^2``, ``|CP|^2 = r^2 + h^2 - 2 r h cos(th)``; frictionless: the
    mass centre moves only vertically (``y = r - h cos th``), ``I_eff = I + M h^2 sin^2 th``.
    ``V = M g (r - h cos th)``.  Small amplitude: ``omega^2 = M g h / (I + M (r - h)^2)``
    (rolling), ``M g h / I`` (frictionless).
    """
    dV = lambda th: 2.0 * M * g * h * math.sin((th0 - th) / 2) * math.sin((th0 + th) / 2)  # noqa: E731
    if rolling:
        I_eff = lambda th: I + M * (r * r + h * h - 2 * r * h * math.cos(th))  # noqa: E731
        w2 = M * g * h / (I + M * (r - h) ** 2)
    else:
        I_eff = lambda th: I + M * h * h * math.sin(th) ** 2  # noqa: E731
        w2 = M * g * h / I
    return {"period": rocking_period(I_eff, dV, th0), "period_small": 2 * math.pi / math.sqrt(w2)}


def ellipsoid_rocking(M, a, b, I33, th0, g, rolling=True) -> dict:
    """Ellipsoid with semi-axes a (vertical at rest) < b (horizontal), rocking about its third axis.

    Height of the centre ``y(th) = sqrt(a^2 cos^2 + b^2 sin^2)`` (the support function), the
    contact point ``y'(th)`` beside it: rolling ``I_eff = I33 + M (y^2 + y'^2)``, frictionless
    ``I33 + M y'^2``; ``V = M g y``.  Small amplitude: ``omega^2 = M g (b^2/a - a) / (I33 + M
    a^2)`` (rolling: radius of curvature b^2/a at the bottom), ``M g (b^2/a - a) / I33``.
    """
    y = lambda th: math.sqrt(a * a * math.cos(th) ** 2 + b * b * math.sin(th) ** 2)  # noqa: E731
    yp = lambda th: (b * b - a * a) * math.sin(th) * math.cos(th) / y(th)  # noqa: E731
    dV = lambda th: (M * g * (b * b - a * a) * math.sin(th0 - th) * math.sin(th0 + th)  # noqa: E731
                     / (y(th0) + y(th)))
    if rolling:
        I_eff = lambda th: I33 + M * (y(th) ** 2 + yp(th) ** 2)  # noqa: E731
        w2 = M * g * (b * b / a - a) / (I33 + M * a * a)
    else:
        I_eff = lambda th: I33 + M * yp(th) ** 2  # noqa: E731
        w2 = M * g * (b * b / a - a) / I33
    return {"period": rocking_period(I_eff, dV, th0), "period_small": 2 * math.pi / math.sqrt(w2)}


def top_steady_precession(M, l, I1, I3, theta, omega3, g) -> dict:
    """Slow steady precession of a symmetric top, tip sliding on a frictionless floor.

    The floor pushes only vertically, so the mass centre can stay at rest with ``N = M g``;
    about it the torque ``M g l sin(theta)`` (l: mass centre to the tip's contact, along the
    axis) turns ``L = I3 omega3 b + I1 Omega (n - cos(theta) b)`` at ``Omega``:
    ``I1 cos(theta) Omega^2 - I3 omega3 Omega + M g l = 0`` (I1 about the mass centre, not the
    tip: the tip moves).  Returns the slow root and the spin relative to the precessing frame.
    """
    disc = (I3 * omega3) ** 2 - 4.0 * I1 * math.cos(theta) * M * g * l
    Om = (I3 * omega3 - math.sqrt(disc)) / (2.0 * I1 * math.cos(theta))
    return {"Omega": Om, "spin": omega3 - Om * math.cos(theta), "normal": M * g,
            "Omega_fast": (I3 * omega3 + math.sqrt(disc)) / (2.0 * I1 * math.cos(theta))}


def ball_into_cushion(v0, e, mu_wall, mu_floor, g, M, r) -> dict:
    """A uniform ball rolling at v0 into a vertical wall (contact at the centre's height).

    Frictionless wall: ``v -> -e v0``, spin kept, so the floor contact slips at ``(1+e) v0``:
    rolls again after ``2 (1+e) v0 / (7 mu_floor g)`` at ``(2/7 - 5/7 e) v0`` (e = 1: -3/7 v0).

    Rough wall: the wall's contact point slides down at ``c = v0`` (the rolling spin); the
    normal impulse is ``(1+e) M v0`` (a sphere: normal and tangential uncoupled,
    ``K_n = 1/M``, ``K_t = 1/M + r^2/I = 7/(2M)``); Coulomb friction stops the slide after the
    normal impulse ``c/(mu K_t)``; if that is within the impact the contact sticks and stays
    stuck (``K_tn = 0``), so the upward impulse is ``c / K_t = 2/7 M v0`` (Stronge, Poisson and
    Newton agree for a sphere), else ``mu (1+e) M v0``.  The floor is not driven in: the ball
    leaves it at ``P_t / M`` and lands after ``2 P_t / (M g)``.
    """
    out = {"v_after": -e * v0, "t_roll": 2.0 * (1 + e) * v0 / (7.0 * mu_floor * g),
           "v_final": (2.0 / 7.0 - 5.0 / 7.0 * e) * v0, "P_n": (1 + e) * M * v0}
    if mu_wall > 0:
        Kt = 3.5 / M
        p_stop = v0 / (mu_wall * Kt)
        P_t = v0 / Kt if p_stop <= (1 + e) * M * v0 else mu_wall * (1 + e) * M * v0
        out.update({"P_t": P_t, "sticks": p_stop <= (1 + e) * M * v0,
                    "v_up": P_t / M, "flight": 2.0 * P_t / (M * g)})
    return out
