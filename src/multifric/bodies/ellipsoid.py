"""Ellipsoidal surface, paper eqs (6) and (10)-(15): the rattleback's body."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError, check_finite, check_positive
from .base import Body

__all__ = ["Ellipsoid"]


class Ellipsoid(Body):
    """Body bounded by ``s1^2/a^2 + s2^2/b^2 + s3^2/c^2 = 1`` (eq. 6).

    Parameters
    ----------
    a, b, c : float
        Semi-diameters along b1, b2, b3, m, > 0.
    h : float
        Offset of the mass centre B0 from the ellipsoid centre S0 along
        ``-b1``, m (paper: contact arm ``(h + s1, s2, s3)``).  Default 0.
    mass : float
        M, kg.
    inertia : array_like, shape (3, 3), optional
        Central inertia matrix, kg m^2.  Default: the uniform solid ellipsoid's,
        ``M diag(b^2 + c^2, a^2 + c^2, a^2 + b^2) / 5`` (about its own centre: with
        ``h != 0`` give the inertia about the mass centre).

    Examples
    --------
    >>> rb = Ellipsoid(a=0.02, b=0.2, c=0.03, h=0.01, mass=1.0,
    ...                inertia=[[1.7e-3, 0, 0], [0, 2e-4, 2e-5], [0, 2e-5, 1.6e-3]])
    >>> rb
    Ellipsoid(a=0.02, b=0.2, c=0.03, h=0.01, mass=1, I=diag(0.0017, 0.0002, 0.0016) I23=2e-05)
    """

    kind = "ellipsoid"

    def __init__(self, a, b, c, h=0.0, mass=1.0, inertia=None):
        self.a = check_positive("a", a)
        self.b = check_positive("b", b)
        self.c = check_positive("c", c)
        self.h = float(check_finite("h", h))
        if not abs(self.h) < self.a:
            raise ParameterError("h", self.h, f"must satisfy |h| < a={self.a:g} m "
                                 "(the mass centre lies inside the body)")
        if inertia is None:  # uniform solid ellipsoid
            m = check_positive("mass", mass)
            inertia = np.diag(
                [m * (self.b**2 + self.c**2) / 5, m * (self.a**2 + self.c**2) / 5,
                 m * (self.a**2 + self.b**2) / 5]
            )
        super().__init__(mass, inertia, (-self.h, 0.0, 0.0))

    @staticmethod
    def contact_formula(g, n, ndot):
        """Eqs (12)-(15): ``s = lambda D n``, ``lambda = -1/sqrt(n.D.n)``,
        ``D = diag(a^2, b^2, c^2)`` (``g[0:3]``), and its time derivative."""
        A, B, Cc = g[0], g[1], g[2]
        n0, n1, n2 = n
        d0, d1, d2 = ndot
        m0, m1, m2 = A * n0, B * n1, Cc * n2
        k = math.sqrt(n0 * m0 + n1 * m1 + n2 * m2)
        ik = 1.0 / k
        md0, md1, md2 = A * d0, B * d1, Cc * d2
        kd = (n0 * md0 + n1 * md1 + n2 * md2) * ik
        f = kd * ik
        return ((-m0 * ik, -m1 * ik, -m2 * ik),
                ((-md0 + m0 * f) * ik, (-md1 + m1 * f) * ik, (-md2 + m2 * f) * ik))

    def shape_params(self):
        return (self.a**2, self.b**2, self.c**2)

    def shape(self) -> dict:
        return {"kind": "ellipsoid", "half_sizes": (self.a, self.b, self.c),
                "center": (self.h, 0.0, 0.0)}

    def params(self) -> dict:
        return {"a": self.a, "b": self.b, "c": self.c, "h": self.h, **super().params()}

    def __repr__(self):
        I = self.inertia
        off = f" I23={I[1, 2]:.4g}" if I[1, 2] else ""
        return (f"Ellipsoid(a={self.a:g}, b={self.b:g}, c={self.c:g}, h={self.h:g}, "
                f"mass={self.mass:g}, I=diag({I[0, 0]:.4g}, {I[1, 1]:.4g}, {I[2, 2]:.4g}){off})")
