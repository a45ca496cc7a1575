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
