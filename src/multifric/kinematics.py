"""Contact kinematics, staged by what each stage depends on.

* position stage -- orientation only: C, the plane normal in the body frame,
  the contact point s (eqs 10-15) and the contact arm p = s - r_cm;
* velocity stage -- adds omega, v: sdot, the contact Jacobian J with
  ``v^{Bn} = J u`` (eqs 25-27), the slip velocity, and ``Jdot u`` (the R
  terms of eqs 37, 46-47).

Generalized speeds (eqs 16-17): ``u = (u1, u2, u3, u4, u5, u6)`` with
u1..u3 the body-frame measure numbers of the angular velocity (rad/s) and
u4..u6 the ground-frame (n1 up) measure numbers of the mass centre's
velocity (m/s).
"""

from __future__ import annotations

import math

import numpy as np

from . import _aot
from . import _kernel as _K
from .rotation import quat_from_euler123, quat_to_C

_EYE3 = np.eye(3)

__all__ = ["ContactKinematics", "contact_kinematics", "rolling_velocity", "C_from_q123_deg",
           "body_descriptor", "kin_from_row"]


class ContactKinematics:
    """Everything a law or the assembler needs about one contact at one state.

    Attributes
    ----------
    C : ndarray (3, 3)
        Direction cosines, eq. (7).
    n : ndarray (3,)
        Upward plane normal n1 in the body frame (``C[0]``).
    s, sdot : ndarray (3,)
        Contact point relative to S0 and its rate, body frame, m and m/s.
    p : ndarray (3,)
        Arm from the mass centre B0 to the contact point, body frame, m
        (the paper's ``(h + s1, s2, s3)``).
    J : ndarray (3, 6)
        Ground-frame velocity of the body point at the contact: ``v_c = J u``.
        ``X = -J^T`` (eq. 31) and the normal row of Y is ``J[0]`` (eqs 33-36).
    v_c : ndarray (3,)
        ``J u``, m/s: component 0 is the normal speed (0 on the constraint),
        components 1, 2 the slip velocity.
    bias : ndarray (3,)
        ``Jdot u + beta v_c``, m/s^2: minus the R entries (eqs 37, 46-47),
        plus a drift-damping term ``beta v_c`` that is zero on the constraint.
    """

    __slots__ = ("C", "n", "s", "sdot", "p", "J", "v_c", "bias", "height")

    def __repr__(self):
        return (f"ContactKinematics(s={np.round(self.s, 6)}, v_c={np.round(self.v_c, 9)}, "
                f"height={self.height:.6g})")


def body_descriptor(body) -> np.ndarray:
    """The body's row of the compiled kernel's ``bp`` array (see :mod:`multifric._kernel`).

    A body with a ``contact_formula`` gets :data:`~multifric._kernel.BODY_COMPILED`,
    the address of its compiled formula and its shape parameters
    (:func:`multifric.plugin.compiled_formula`); one without gets
    :data:`~multifric._kernel.BODY_GIVEN`.
    """
    from .plugin import NG, compiled_formula
    row = np.zeros(_K.BP_SIZE)
    info = compiled_formula(type(body)) if body.numeric() is not None else None
    if info is None:
        row[0] = _K.BODY_GIVEN
    else:
        g = np.asarray(body.shape_params(), dtype=float).ravel()
        if g.size > NG:
            raise ValueError(f"{type(body).__name__}.shape_params(): {g.size} values, "
                             f"at most {NG}")
        row[0] = _K.BODY_COMPILED
        row[_K.BP_ADDR] = float(info.address)  # < 2**53: exact in a double
        row[_K.BP_G:_K.BP_G + g.size] = g
    row[5] = body.mass
    row[6:15] = np.asarray(body.inertia, dtype=float).ravel()
    row[15:18] = body.r_cm
    return row


def kin_from_row(raw) -> ContactKinematics:
    """A :class:`ContactKinematics` viewing one kernel kinematics record."""
    k = ContactKinematics()
    C = raw[0:9].reshape(3, 3)
    k.C, k.n = C, raw[0:3]
    k.s, k.sdot, k.p = raw[9:12], raw[12:15], raw[15:18]
    J = np.empty((3, 6))
    J[:, :3] = raw[18:27].reshape(3, 3)
    J[:, 3:] = _EYE3
    k.J = J
    k.v_c, k.bias = raw[27:30], raw[30:33]
    k.height = float(raw[33])
    return k


def contact_kinematics(body, C, omega, v, beta: float = 0.0) -> ContactKinematics:
    """Position and velocity stages for ``body`` touching the plane.

    The numbers come from the compiled kernel (:func:`multifric._kernel.contact_kin_C`),
    the same code the right-hand side runs.

    Parameters
    ----------
    body : Body
    C : ndarray (3, 3)
    omega : ndarray (3,)
        Body-frame angular velocity, rad/s.
    v : ndarray (3,)
        Ground-frame mass-centre velocity, m/s.
    beta : float
        Drift-damping rate, 1/s.
    """
    C = np.asarray(C, dtype=float)
    raw = np.empty(_K.KIN_SIZE)
    raw[0:9] = C.ravel()
    wv = np.empty(6)
    wv[:3] = omega
    wv[3:] = v
    bp = body_descriptor(body)
    sp = np.zeros(6)
    if bp[0] == _K.BODY_GIVEN:
        n = C[0]
        w0, w1, w2 = float(wv[0]), float(wv[1]), float(wv[2])
        ndot = np.array([n[1] * w2 - n[2] * w1, n[2] * w0 - n[0] * w2, n[0] * w1 - n[1] * w0])
        s, sdot = body.contact_point(n, ndot)
        sp[:3], sp[3:] = s, sdot
    _aot.E.contact_kin_C(wv, 0, bp, float(beta), sp, raw)
    return kin_from_row(raw)


def C_from_q123_deg(q123_deg) -> np.ndarray:
    """Direction cosines of the body-fixed 1-2-3 angles given in degrees (eq. 8)."""
    q1, q2, q3 = (math.radians(float(x)) for x in q123_deg)
    return quat_to_C(quat_from_euler123(q1, q2, q3))


def rolling_velocity(body, C, omega) -> np.ndarray:
    """Mass-centre velocity (u4, u5, u6), m/s, that makes the contact point still.

    Solves the rolling constraints (25)-(27), ``v^{Bn} = 0``:
    ``v = -C (omega x p)``.

    Parameters
    ----------
    body : Body
    C : ndarray (3, 3)
        Orientation, eq. (7) (see :func:`C_from_q123_deg`).
    omega : array_like (3,)
        Body-frame angular velocity (u1, u2, u3), rad/s.

    Examples
    --------
    The sleeping top of sec. IV (the paper's printed u6 is garbled): with
    q = 0 the arm is p = (h - r) b1 = -0.015 b1 m, so
    u6 = -u2 (r - h) = -0.087 x 0.015 = -1.305e-3 m/s.

    >>> from multifric.bodies import Sphere
    >>> top = Sphere(radius=0.01, h=-0.005, mass=1, inertia=np.diag([5e-6, 7e-6, 7e-6]))
    >>> rolling_velocity(top, np.eye(3), [43.94, 0.087, 0.0]).round(7)
    array([ 0.      ,  0.      , -0.001305])
    """
    omega = np.asarray(omega, dtype=float)
    k = contact_kinematics(body, np.asarray(C, dtype=float), omega, np.zeros(3))
    return -k.v_c
