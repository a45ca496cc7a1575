"""Ellipsoidal surface, paper eqs (6) and (10)-(15): the rattleback's body."""

from __future__ import annotations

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
    inertia : array_like, shape (3, 3)
        Central inertia matrix, kg m^2.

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

    def contact_point(self, n, ndot):
        """Eqs (12)-(15), ``s = lambda D n`` with ``lambda = -1/sqrt(n.D.n)``,
        ``D = diag(a^2, b^2, c^2)``, and their time derivative; the formula is
        the compiled one of :func:`multifric._kernel._contact_point`."""
        return self._compiled_contact_point(n, ndot)

    def numeric(self):
        return 0.0, (self.a**2, self.b**2, self.c**2, 0.0)  # _kernel.BODY_ELLIPSOID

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
