"""Closest point of an ellipsoid to a point: a compiled root search (issue 10, point 4).

For the ellipsoid ``sum_i (x_i / a_i)^2 = 1`` (its own frame, semi-axes
``a_i``, m) and a point ``c``, the closest surface point satisfies
``c - x = lam A^-2 x`` (the offset is along the surface normal), i.e.

    x_i = a_i^2 c_i / (a_i^2 + lam),
    f(lam) = sum_i (a_i c_i / (a_i^2 + lam))^2 - 1 = 0,

with ``lam > -min a_i^2`` (``lam > 0`` outside, ``< 0`` inside).  ``f`` is
convex and decreasing there, so Newton's method started at ``lam = 0`` never
overshoots after the first step and converges monotonically; a bisection
step guards the bracket ``(-min a_i^2, inf)``.  The root is taken to a
relative change of ``1e-15`` (typically 5-8 iterations).  Compiled with
numba (``cache=True``: compiled once per machine).

A point exactly on an axis inside the ellipsoid (``c_i = 0`` for the
smallest axis, the non-unique medial case) returns the ``lam`` root of the
remaining terms, one of the closest points.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["ellipsoid_closest"]


@njit(cache=True)
def _closest(c0, c1, c2, a0, a1, a2):
    a = (a0 * a0, a1 * a1, a2 * a2)
    cc = (c0, c1, c2)
    lo = -min(a[0], min(a[1], a[2]))
    lam = 0.0
    hi = math.inf
    it = 0
    for it in range(100):
        f = -1.0
        df = 0.0
        for i in range(3):
            d = a[i] + lam
            q = math.sqrt(a[i]) * cc[i] / d
            f += q * q
            df -= 2.0 * q * q / d
        if f > 0.0:
            lo = max(lo, lam) if lam > lo else lo
        else:
            hi = min(hi, lam)
        if df == 0.0:
            break
        new = lam - f / df
        if not (new > lo and new < hi):       # outside the bracket: bisect
            new = 0.5 * (lo + hi) if math.isfinite(hi) else lam + 2.0 * (abs(lam) + 1e-300)
        if abs(new - lam) <= 1e-15 * (abs(new) + a[0] + a[1] + a[2]):
            lam = new
            break
        lam = new
    x0 = a[0] * c0 / (a[0] + lam)
    x1 = a[1] * c1 / (a[1] + lam)
    x2 = a[2] * c2 / (a[2] + lam)
    return x0, x1, x2, lam, it + 1


def ellipsoid_closest(c, axes):
    """Closest point of the ellipsoid of semi-axes ``axes`` to ``c`` (both in its frame).

    Parameters
    ----------
    c : array_like (3,)
        The point, ellipsoid frame, m.
    axes : array_like (3,)
        Semi-axes, m, > 0.

    Returns
    -------
    x : ndarray (3,)
        The closest surface point, m.
    lam : float
        The multiplier (m^2): > 0 outside, < 0 inside.
    iterations : int
    """
    x0, x1, x2, lam, it = _closest(float(c[0]), float(c[1]), float(c[2]),
                                   float(axes[0]), float(axes[1]), float(axes[2]))
    return np.array([x0, x1, x2]), lam, it


@njit(cache=True)
def _support_f(d, MA, MB, two, n):
    """``f(n) = n.d - sqrt(n' MA n) [- sqrt(n' MB n)]`` (m)."""
    f = n[0] * d[0] + n[1] * d[1] + n[2] * d[2]
    for k in range(2 if two else 1):
        M = MA if k == 0 else MB
        h2 = 0.0
        for r in range(3):
            h2 += n[r] * (M[r, 0] * n[0] + M[r, 1] * n[1] + M[r, 2] * n[2])
        f -= math.sqrt(h2)
    return f


@njit(cache=True)
def _support_newton(d, MA, MB, two, n0, last_step):
    """Compiled :func:`bodycontact._support_max` (the method is described there).

    Returns ``(f, n (3,), H (2, 2), T (3, 2), steps)``; ``steps = -1`` when 100 steps
    did not converge.
    """
    n = n0.copy()
    T = np.empty((3, 2))
    H = np.empty((2, 2))
    grad = np.empty(3)
    H3 = np.empty((3, 3))
    m = np.empty(3)
    last = False
    for it in range(100):
        # tangent basis at n (any orthonormal pair: the result does not depend on it)
        i = 0
        if abs(n[1]) < abs(n[i]):
            i = 1
        if abs(n[2]) < abs(n[i]):
            i = 2
        e0, e1, e2 = 0.0, 0.0, 0.0
        if i == 0:
            e0 = 1.0
        elif i == 1:
            e1 = 1.0
        else:
            e2 = 1.0
        a0 = n[1] * e2 - n[2] * e1
        a1 = n[2] * e0 - n[0] * e2
        a2 = n[0] * e1 - n[1] * e0
        na = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        T[0, 0], T[1, 0], T[2, 0] = a0 / na, a1 / na, a2 / na
        T[0, 1] = n[1] * T[2, 0] - n[2] * T[1, 0]
        T[1, 1] = n[2] * T[0, 0] - n[0] * T[2, 0]
        T[2, 1] = n[0] * T[1, 0] - n[1] * T[0, 0]
        for r in range(3):
            grad[r] = d[r]
            for c in range(3):
                H3[r, c] = 0.0
        for k in range(2 if two else 1):
            M = MA if k == 0 else MB
            for r in range(3):
                m[r] = M[r, 0] * n[0] + M[r, 1] * n[1] + M[r, 2] * n[2]
            h2 = n[0] * m[0] + n[1] * m[1] + n[2] * m[2]
            h = math.sqrt(h2)
            for r in range(3):
                grad[r] -= m[r] / h
                for c in range(3):
                    H3[r, c] += (M[r, c] - m[r] * m[c] / h2) / h
        f = n[0] * grad[0] + n[1] * grad[1] + n[2] * grad[2]
        for a in range(2):
            for b in range(2):
                s = 0.0
                for r in range(3):
                    for c in range(3):
                        s += T[r, a] * H3[r, c] * T[c, b]
                H[a, b] = -s - (f if a == b else 0.0)
        if last:
            return f, n, H, T, it
        h00, h01, h10, h11 = H[0, 0], H[0, 1], H[1, 0], H[1, 1]
        if not (h00 < 0.0 and h00 * h11 - h01 * h10 > 0.0):
            fm = max(f, 0.0)
            h00 += f - fm
            h11 += f - fm
        g0 = T[0, 0] * grad[0] + T[1, 0] * grad[1] + T[2, 0] * grad[2]
        g1 = T[0, 1] * grad[0] + T[1, 1] * grad[1] + T[2, 1] * grad[2]
        det = h00 * h11 - h01 * h10
        dn0 = -(h11 * g0 - h01 * g1) / det
        dn1 = -(-h10 * g0 + h00 * g1) / det
        step = math.sqrt(dn0 * dn0 + dn1 * dn1)
        if step > 0.5:
            dn0 *= 0.5 / step
            dn1 *= 0.5 / step
            step = 0.5
        # backtracking: accept the first halving that does not decrease f beyond its
        # round-off (a Newton step near the maximum is accepted whole)
        tol = 4e-16 * (abs(d[0]) + abs(d[1]) + abs(d[2]) + abs(f) + math.sqrt(
            MA[0, 0] + MA[1, 1] + MA[2, 2]) + math.sqrt(MB[0, 0] + MB[1, 1] + MB[2, 2]))
        for ls in range(40):
            for r in range(3):
                m[r] = n[r] + T[r, 0] * dn0 + T[r, 1] * dn1
            nn = math.sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2])
            for r in range(3):
                m[r] /= nn
            if _support_f(d, MA, MB, two, m) >= f - tol:
                break
            dn0 *= 0.5
            dn1 *= 0.5
            step *= 0.5
        for r in range(3):
            n[r] = m[r]
        last = step <= last_step
    return math.nan, n, H, T, -1
