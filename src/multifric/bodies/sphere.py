"""Spherical surface with its own closed-form contact point ``s = -r n``.

Used by the uniform sphere of sec. V and by the sleeping top of sec. IV,
whose rounded tip is a sphere (a = b = c) with the mass centre off its centre.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError, check_finite, check_positive
from .base import Body

__all__ = ["Sphere"]


class Sphere(Body):
    """Body whose surface is a sphere of radius ``radius`` centred at S0.

    Parameters
    ----------
    radius : float
        r, m, > 0.
    h : float
        Offset of the mass centre B0 from the sphere centre along ``-b1``, m
        (the paper's h; the sleeping top has h = -0.005 m, i.e. B0 above S0).
    mass : float
        M, kg.
    inertia : array_like, shape (3, 3), optional
        Central inertia, kg m^2.  Default: uniform solid sphere, 2/5 M r^2.
    """

    kind = "sphere"

    def __init__(self, radius, h=0.0, mass=1.0, inertia=None):
        self.radius = check_positive("radius", radius)
        self.h = float(check_finite("h", h))
        if not abs(self.h) < self.radius:
            raise ParameterError("h", self.h, f"must satisfy |h| < radius={self.radius:g} m "
                                 "(the mass centre lies inside the body)")
        if inertia is None:
            m = check_positive("mass", mass)
            inertia = np.eye(3) * (0.4 * m * self.radius**2)
        super().__init__(mass, inertia, (-self.h, 0.0, 0.0))

    @staticmethod
    def contact_formula(g, n, ndot):
        """``s = -r n``, ``sdot = -r ndot`` (r = ``g[0]``)."""
        r = g[0]
        return (-r * n[0], -r * n[1], -r * n[2]), (-r * ndot[0], -r * ndot[1], -r * ndot[2])

    def shape_params(self):
        return (self.radius,)

    def shape(self) -> dict:
        r = self.radius
        return {"kind": "sphere", "half_sizes": (r, r, r), "center": (self.h, 0.0, 0.0)}

    def params(self) -> dict:
        return {"radius": self.radius, "h": self.h, **super().params()}

    def __repr__(self):
        I = self.inertia
        return (f"Sphere(radius={self.radius:g}, h={self.h:g}, mass={self.mass:g}, "
                f"I=diag({I[0, 0]:.4g}, {I[1, 1]:.4g}, {I[2, 2]:.4g}))")
