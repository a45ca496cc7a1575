"""Orientation helpers: unit quaternions and the paper's body-fixed 1-2-3 angles.

Conventions (paper eq. 7): ``C[i, j] = n_i . b_j``, so a vector's body-frame
measure numbers ``x_b`` map to the ground frame as ``x_n = C @ x_b``.  The
orientation is stored as a unit quaternion ``(w, x, y, z)`` of the same
rotation, which has no singularity; the angles q1, q2, q3 of eq. (8) are only
an output.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "quat_to_C",
    "quat_from_euler123",
    "euler123_from_C",
    "quat_derivative",
    "skew",
]


def skew(v) -> np.ndarray:
    """Cross-product matrix: ``skew(a) @ b == np.cross(a, b)``."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def quat_to_C(q) -> np.ndarray:
    """Direction-cosine matrix C (eq. 7) of the quaternion ``q = (w, x, y, z)``.

    ``q`` is normalised first, so a slightly off-unit state still gives an
    orthogonal C.

    Returns
    -------
    ndarray, shape (3, 3)
    """
    w, x, y, z = q
    n = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
    w *= n
    x *= n
    y *= n
    z *= n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _qmul_t(a, b):
    """Quaternion product ``a b`` as a tuple (the components' float arithmetic)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def _qmul(a, b):
    """Quaternion product ``a b`` of two (4,) quaternions (w, x, y, z), as a (4,) array."""
    return np.array(_qmul_t(a, b))


def quat_from_euler123(q1: float, q2: float, q3: float) -> np.ndarray:
    """Quaternion of the body-fixed 1-2-3 rotation sequence of eq. (8).

    Parameters
    ----------
    q1, q2, q3 : float
        Angles in radians: first about b1, then b2, then b3.
    """
    h1, h2, h3 = 0.5 * q1, 0.5 * q2, 0.5 * q3
    qa = (math.cos(h1), math.sin(h1), 0.0, 0.0)
    qb = (math.cos(h2), 0.0, math.sin(h2), 0.0)
    qc = (math.cos(h3), 0.0, 0.0, math.sin(h3))
    # the inner product as floats, not an array (numpy's float64 scalars would give
    # the same values, slower)
    return _qmul(_qmul_t(qa, qb), qc)


def euler123_from_C(C) -> tuple[float, float, float]:
    """Angles (q1, q2, q3) in radians, inverse of eq. (8), q2 in [-pi/2, pi/2]."""
    s2 = min(1.0, max(-1.0, C[0, 2]))
    q2 = math.asin(s2)
    q1 = math.atan2(-C[1, 2], C[2, 2])
    q3 = math.atan2(-C[0, 1], C[0, 0])
    return q1, q2, q3


def quat_derivative(q, omega_b, gain: float) -> np.ndarray:
    """Quaternion rate for body-frame angular velocity ``omega_b`` (rad/s).

    ``qdot = q (x) (0, omega) / 2 + gain (1 - |q|^2) q``.  The second term
    is zero on the unit sphere and pulls the state back to it, so the norm
    does not drift over long runs (``gain`` in 1/s).
    """
    w, x, y, z = q
    p, r, s = omega_b
    k = gain * (1.0 - (w * w + x * x + y * y + z * z))
    return np.array(
        [
            0.5 * (-x * p - y * r - z * s) + k * w,
            0.5 * (w * p + y * s - z * r) + k * x,
            0.5 * (w * r - x * s + z * p) + k * y,
            0.5 * (w * s + x * r - y * p) + k * z,
        ]
    )
