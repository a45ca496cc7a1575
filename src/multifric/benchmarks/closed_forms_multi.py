"""Textbook closed forms for ``tests/test_closed_forms_multi.py``: several contacts, several bodies.

Independent of multifric's engines: plain formulas (and one root search of a closed-form
function).  SI units; ``g`` is the magnitude of gravity; angles in rad.

* :func:`block_on_incline` - a rigid block on feet at ``+-b`` along the slope (mass centre
  ``h`` above the contact plane) on an incline: at rest, sliding or tipping, the normal forces
  of the front and back feet from the moment balance, and the tipping onset about the front
  feet;
* :func:`ball_in_corner` - a ball spinning in the corner of a floor and a wall, its spin
  driving it into the wall: both contacts slip, ``N_f = m g / (1 + mu1 mu2)``, ``N_w = mu1
  N_f``, the spin decays linearly;
* :func:`dumbbell_spin` - two equal balls on a rod lying on the floor spinning about the
  vertical through its mass centre: ``omega' = -2 mu (M g / 2) d / I_vert``;
* :func:`ball_on_ball` - a ball on a free ball on the ground, released off-centre at rest,
  either frictionless everywhere or rolling without slip everywhere: a two-degree-of-freedom
  Lagrangian with a conserved momentum, so ``phi_dot^2(phi)`` in closed form, the contact
  forces at any angle, and the separation angle (``N = 0``; frictionless: ``mu cos^3 phi - 3 cos
  phi + 2 cos phi0 = 0``, ``mu = m/(M + m)``);
* :func:`stack_on_incline` - a block A on a block B on an incline (friction mu1 between them,
  mu2 under B): which slides, and the accelerations;
* :func:`row_impact` - a struck row of touching balls of any masses (frictionless, Poisson
  restitution e): simultaneous (the rigid row) and sequential (pair by pair) answers;
* :func:`stun_cut_throw` - a non-spinning ball striking an equal ball at rest at a cut angle
  with ball-ball friction: the cut-induced throw of the object ball.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

__all__ = ["block_on_incline", "ball_in_corner", "dumbbell_spin", "ball_on_ball",
           "stack_on_incline", "row_impact", "stun_cut_throw"]


def block_on_incline(theta, mu_s, mu_k, g, M, b, h, I_lat) -> dict:
    """A rigid block released at rest on an incline of tilt ``theta``.

    Its feet touch the plane at ``+-b`` along the fall line from the mass centre, which is
    ``h`` above the contact plane; ``I_lat`` is its central inertia about the lateral
    (horizontal, in-plane) axis.  Forces are sums over the front (downhill) and back feet.

    Moments about the mass centre in the plane of the fall line and the normal: the friction
    ``F`` (up the slope, at the contact plane) pitches the block forward, so
    ``(N_front - N_back) b = F h``.

    * at rest iff ``tan(theta) <= mu_s`` and ``tan(theta) <= b/h`` (``N_back >= 0``):
      ``F = M g sin``, ``N_front/back = M g cos / 2 +- M g sin h / (2 b)``;
    * slides (``mu_s < tan(theta)``, ``b/h >= mu_k`` so the back feet keep touching):
      ``a = g (sin - mu_k cos)``, ``F = mu_k M g cos``, ``N = M g cos (1 +- mu_k h / b) / 2``;
    * tips about the front feet (``b/h < tan(theta)``, the front feet sticking): from rest the
      block turns forward at ``alpha = M g (h sin - b cos) / (I_lat + M (b^2 + h^2))``; the mass
      centre, behind and above the pivot, accelerates at ``alpha (h, b)`` (down the slope,
      away from the plane), so the front feet carry ``N = M (g cos + alpha b)`` and
      ``F = M (g sin - alpha h)`` (sticking needs ``F <= mu_s N``).
    """
    s, c = math.sin(theta), math.cos(theta)
    W = M * g
    out = {"tip_angle": math.atan2(b, h), "N_total": W * c}
    if math.tan(theta) <= min(mu_s, b / h):
        F = W * s
        out.update(regime="rest", acc=0.0, F=F, N_front=W * c / 2 + F * h / (2 * b),
                   N_back=W * c / 2 - F * h / (2 * b))
    elif math.tan(theta) <= b / h:
        if mu_k * h > b:
            raise ValueError("the sliding block would tip (mu_k h > b)")
        F = mu_k * W * c
        out.update(regime="slide", acc=g * (s - mu_k * c), F=F,
                   N_front=W * c / 2 + F * h / (2 * b), N_back=W * c / 2 - F * h / (2 * b))
    else:
        alpha = W * (h * s - b * c) / (I_lat + M * (b * b + h * h))
        N, F = M * (g * c + alpha * b), M * (g * s - alpha * h)
        out.update(regime="tip", alpha=alpha, N_front=N, N_back=0.0, F=F,
                   pivot_sticks=F <= mu_s * N)
    return out


def ball_in_corner(m, R, I, g, mu1, mu2, w0) -> dict:
    """A ball of radius ``R`` in the corner of a floor (friction ``mu1``) and a vertical wall
    (``mu2``), spinning at ``w0`` about the horizontal axis along the corner, the spin
    sliding its floor contact away from the wall (the floor's friction pushes it in).

    The centre stays put while both contacts slip: horizontal ``N_w = mu1 N_f``, vertical
    ``N_f + mu2 N_w = m g``; the torque ``R (mu1 N_f + mu2 N_w)`` brakes the spin:

        N_f = m g / (1 + mu1 mu2),  N_w = mu1 N_f,
        omega' = -R mu1 m g (1 + mu2) / ((1 + mu1 mu2) I),  t_stop = w0 / |omega'|,

    and all of ``1/2 I w0^2`` is dissipated.
    """
    Nf = m * g / (1 + mu1 * mu2)
    Nw = mu1 * Nf
    dec = R * (mu1 * Nf + mu2 * Nw) / I
    return {"N_floor": Nf, "N_wall": Nw, "F_floor": mu1 * Nf, "F_wall": mu2 * Nw,
            "spin_dec": dec, "t_stop": w0 / dec, "E_diss": 0.5 * I * w0 * w0}


def dumbbell_spin(M, I_vert, d, mu, g, w0) -> dict:
    """Two equal balls (centres ``+-d`` from the mass centre) on a rod lying on the floor, spinning
    about the vertical at ``w0``: each contact slips at ``omega d`` in opposite directions and
    carries ``M g / 2``; the two friction forces cancel (the centre stays put) and their
    moments about the horizontal axes cancel too, so ``omega' = -mu M g d / I_vert``."""
    dec = mu * M * g * d / I_vert
    return {"N_each": M * g / 2, "F_each": mu * M * g / 2, "spin_dec": dec,
            "t_stop": w0 / dec, "E_diss": 0.5 * I_vert * w0 * w0}


def ball_on_ball(M, R1, I1, m, R2, I2, phi0, g, rough) -> dict:
    """A ball (m, R2, I2) on a ball (M, R1, I1) lying on the ground, released at rest with the
    line of centres at ``phi0`` from the vertical.

    Planar, coordinates ``x`` (the lower centre, horizontal) and ``phi``; ``L = R1 + R2``.
    Frictionless everywhere (``rough=False``): no spins.  Rolling without slip everywhere
    (``rough=True``): ``omega1 = -x'/R1``, ``omega2 = (x' - L phi')/R2`` (both integrable).
    With ``k_i = I_i/(m_i R_i^2)`` (0 frictionless)

        T = 1/2 a11 x'^2 + a12 x' phi' + 1/2 a22 phi'^2,   V = m g L cos(phi),
        a11 = M (1 + k1) + m (1 + k2),  a12 = m L (cos(phi) - k2),  a22 = m L^2 (1 + k2).

    ``x`` is cyclic (the ground's forces do no work), so ``a11 x' + a12 phi' = 0`` and the
    energy gives ``phi'^2 = 2 m g L (cos phi0 - cos phi) / (a22 - a12^2 / a11)``.  The pair's
    normal force on the upper ball is ``N = m (x'' sin(phi) - L phi'^2 + g cos(phi))``; it
    leaves where ``N = 0`` (frictionless: ``mu cos^3 - 3 cos + 2 cos phi0 = 0``; ``M -> inf``:
    ``cos = 2/3 cos phi0`` and, rolling, ``10/17 cos phi0``).

    Returns ``phid2(phi)``, ``xdot(phi)``, ``forces(phi)`` (dict: pair normal ``N`` and
    tangential ``F`` on the upper ball along ``(cos phi, -sin phi)``, ground normal ``N_g``
    and horizontal ``F_g``, ``xdd``, ``phidd``) and the separation angle ``phi_sep``.
    """
    L = R1 + R2
    k1 = I1 / (M * R1 * R1) if rough else 0.0
    k2 = I2 / (m * R2 * R2) if rough else 0.0
    a11 = M * (1 + k1) + m * (1 + k2)
    a22 = m * L * L * (1 + k2)

    def a12(p):
        return m * L * (math.cos(p) - k2)

    def D(p):
        return a22 - a12(p) ** 2 / a11

    def phid2(p):
        return 2 * m * g * L * (math.cos(phi0) - math.cos(p)) / D(p)

    def acc(p):
        a12p = -m * L * math.sin(p)
        Dp = -2 * a12(p) * a12p / a11
        pd2 = phid2(p)
        pdd = 0.5 * (2 * m * g * L * math.sin(p) / D(p) - pd2 * Dp / D(p))
        xdd = -(a12(p) * pdd + a12p * pd2) / a11
        return pd2, pdd, xdd

    def forces(p):
        pd2, pdd, xdd = acc(p)
        s, c = math.sin(p), math.cos(p)
        a2 = np.array([xdd + L * c * pdd - L * s * pd2, -L * s * pdd - L * c * pd2])
        F2 = m * a2 + np.array([0.0, m * g])           # pair force on the upper ball (X, Y)
        Fg = M * np.array([xdd, 0.0]) + F2 + np.array([0.0, M * g])   # ground on the lower
        return {"N": float(F2 @ [s, c]), "F": float(F2 @ [c, -s]), "N_g": float(Fg[1]),
                "F_g": float(Fg[0]), "xdd": xdd, "phidd": pdd}

    def N(p):
        return forces(p)["N"]

    psep = brentq(N, phi0 + 1e-9, 0.5 * math.pi, xtol=1e-15, rtol=1e-15)

    def xdot(p):
        return -a12(p) * math.sqrt(phid2(p)) / a11

    return {"phid2": phid2, "xdot": xdot, "forces": forces, "phi_sep": psep, "L": L}


def stack_on_incline(theta, mA, mB, mu1s, mu1k, mu2s, mu2k, g) -> dict:
    """Block A resting on block B resting on an incline, released at rest: friction
    ``mu1`` between A and B, ``mu2`` between B and the incline.  Accelerations down the slope.

    * both at rest iff ``tan(theta) <= mu1s`` and ``tan(theta) <= mu2s``;
    * ``mu2s < tan``, and A can stick on B while B slides (A needs ``mA (g sin - a) =
      mu2k mA g cos <= mu1s mA g cos``): together at ``g (sin - mu2k cos)``;
    * otherwise A slides at ``aA = g (sin - mu1k cos)``; B stays iff ``tan <= mu2s`` and it
      can hold ``mB g sin + mu1k mA g cos <= mu2s (mA + mB) g cos``, else it slides too at
      ``aB = g (sin + (mu1k mA - mu2k (mA + mB)) cos / mB)``.
    """
    s, c = math.sin(theta), math.cos(theta)
    t = math.tan(theta)
    if t <= mu1s and t <= mu2s:
        return {"regime": "rest", "aA": 0.0, "aB": 0.0}
    if t > mu2s and mu2k <= mu1s:
        a = g * (s - mu2k * c)
        return {"regime": "together", "aA": a, "aB": a}
    aA = g * (s - mu1k * c)
    if t <= mu2s and mB * s + mu1k * mA * c <= mu2s * (mA + mB) * c:
        return {"regime": "top slides", "aA": aA, "aB": 0.0}
    aB = g * (s + (mu1k * mA - mu2k * (mA + mB)) * c / mB)
    return {"regime": "both slide", "aA": aA, "aB": aB}


def row_impact(masses, V, e, mode) -> np.ndarray:
    """Speeds after ball 1 (speed ``V``) strikes a touching row of balls at rest.

    Frictionless, one line, Poisson restitution ``e`` at every contact.
    ``mode="simultaneous"``: the row compresses as one rigid body to the common speed
    ``v_bar = m1 V / sum(m)`` (every compression impulse >= 0 for a row struck at one end) and
    restitution adds ``e`` times each impulse: ``v_i+ = v_i + (1 + e)(v_bar - v_i)``.
    ``mode="sequential"``: the most approaching touching pair takes the two-ball impulse
    ``(1 + e) m_red (v_i - v_j)``, repeated until no pair approaches.
    """
    m = np.asarray(masses, float)
    v = np.zeros(len(m))
    v[0] = V
    if mode == "simultaneous":
        vbar = float(m @ v) / float(m.sum())
        return v + (1 + e) * (vbar - v)
    for _ in range(10_000):
        appr = v[:-1] - v[1:]
        i = int(np.argmax(appr))
        if appr[i] <= 1e-15 * V:
            return v
        P = (1 + e) * appr[i] / (1 / m[i] + 1 / m[i + 1])
        v[i] -= P / m[i]
        v[i + 1] += P / m[i + 1]
    raise RuntimeError("sequential impacts did not end")


def stun_cut_throw(phi, mu, e, M, R, V) -> dict:
    """A non-spinning ball (speed ``V``) strikes an equal ball at rest, the line of centres at
    ``phi`` from its path; Coulomb friction ``mu`` between the balls, restitution ``e``.

    Spheres: normal and tangential impulses are uncoupled.  ``P_n = (1 + e) M V cos(phi) / 2``;
    the contact slips at ``c = V sin(phi)`` with tangential compliance ``K_t = 2/M + 2 R^2 / I
    = 7/M``; Stronge: it slides throughout if ``mu P_n <= c / K_t`` (``P_t = mu P_n``), else the
    slip stops part-way and stays stopped (``P_t = c / K_t = M V sin(phi) / 7``).  The object
    ball leaves at ``(P_n u + P_t t) / M`` (``u`` the line of centres, ``t`` the striker's
    tangential direction): thrown by ``atan(P_t / P_n) = atan(min(mu, 2 tan(phi) / (7 (1 +
    e))))`` off the line of centres.
    """
    Pn = (1 + e) * M * V * math.cos(phi) / 2
    Pstick = M * V * math.sin(phi) / 7
    sticks = Pstick <= mu * Pn
    Pt = Pstick if sticks else mu * Pn
    return {"P_n": Pn, "P_t": Pt, "sticks": sticks, "throw": math.atan2(Pt, Pn),
            "speed": math.hypot(Pn, Pt) / M}
