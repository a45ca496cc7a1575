"""Torus / rounded-edge disk: the rolling coin and Euler's disk.

The surface is the tube of radius ``rho`` around the circle of radius ``R``
centred at S0 in the plane normal to the symmetry axis b1 (``rho = 0``: a
thin disk's sharp edge).  Its contact point comes in through the one plug-in
route of :mod:`multifric.plugin` (a compiled formula).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError, check_finite, check_positive
from .base import Body

__all__ = ["Torus"]


class Torus(Body):
    """Torus of centre-circle radius ``R`` and tube radius ``rho``, axis b1.

    Parameters
    ----------
    R : float
        Radius of the centre circle of the tube, m, > 0.
    rho : float
        Tube radius, m, 0 <= rho < R (rho = 0: the knife edge of a thin disk).
    mass : float
        M, kg.
    inertia : array_like, shape (3, 3), optional
        Central inertia, kg m^2.  Default: the uniform solid torus,
        ``I11 = M (R^2 + 3/4 rho^2)``, ``I22 = I33 = M (R^2/2 + 5/8 rho^2)``
        (a coin is ``diag(M R^2/2, M R^2/4, M R^2/4)``: pass it).
    h : float
        Offset of the mass centre from S0 along -b1, m (default 0).

    Notes
    -----
    With ``n`` the plane's upward normal in the body frame and
    ``sigma = sqrt(n2^2 + n3^2)`` (the sine of the inclination of the axis
    b1 to the vertical), the lowest point is
    ``s = (-rho n1, -(R/sigma + rho) n2, -(R/sigma + rho) n3)``: the lowest
    point of the centre circle, then ``rho`` straight down.  Only the outer
    half of the tube (convex) ever touches the plane.  ``sigma = 0`` is the
    disk lying flat, a whole circle touching: a degenerate contact this
    point-contact model does not handle; the formula then returns NaN and the
    run stops (status ``"nan"`` or ``"solver failed"``), and
    :meth:`Scene.add <multifric.scene.Scene.add>` refuses such an initial pose
    with a ParameterError (:meth:`check_pose`).
    """

    kind = "torus"

    def __init__(self, R, rho=0.0, mass=1.0, inertia=None, h=0.0):
        self.R = check_positive("R", R)
        self.rho = float(check_finite("rho", rho))
        if not 0.0 <= self.rho < self.R:
            raise ParameterError("rho", self.rho, f"must satisfy 0 <= rho < R={self.R:g} m "
                                 "(R <= rho is not a ring torus)")
        self.h = float(check_finite("h", h))
        if not abs(self.h) < self.R + self.rho:
            raise ParameterError("h", self.h, "must lie inside the body")
        if inertia is None:
            m = check_positive("mass", mass)
            R2, r2 = self.R**2, self.rho**2
            inertia = np.diag([m * (R2 + 0.75 * r2), m * (0.5 * R2 + 0.625 * r2),
                               m * (0.5 * R2 + 0.625 * r2)])
        super().__init__(mass, inertia, (-self.h, 0.0, 0.0))

    def shape_params(self):
        return (self.R, self.rho)

    @staticmethod
    def contact_formula(g, n, ndot):
        R, rho = g[0], g[1]
        n1, n2, n3 = n
        d1, d2, d3 = ndot
        sig2 = n2 * n2 + n3 * n3
        if sig2 < 1e-24:  # lying flat: a whole circle touches (degenerate)
            nan = math.nan
            return (nan, nan, nan), (nan, nan, nan)
        sig = math.sqrt(sig2)
        k = R / sig + rho
        f = R * (n2 * d2 + n3 * d3) / (sig2 * sig)  # R sigma_dot / sigma^2
        return ((-rho * n1, -k * n2, -k * n3),
                (-rho * d1, -k * d2 + f * n2, -k * d3 + f * n3))

    def check_pose(self, n):
        """ParameterError if the plane normal ``n`` (body frame) lays the disk flat."""
        if math.hypot(float(n[1]), float(n[2])) < 1e-9:
            raise ParameterError("orientation", tuple(np.round(n, 12)),
                                 "lays the torus flat (axis b1 vertical: a whole circle "
                                 "touches, a degenerate contact)")

    def pose_note(self, n):
        sig = math.hypot(float(n[1]), float(n[2]))
        if sig < 0.02:
            return (f"the torus is {math.degrees(math.asin(min(1.0, sig))):.3g} deg from lying "
                    "flat, where a whole circle touches: a degenerate contact, not modelled")
        return None

    def shape(self) -> dict:
        r = self.R + self.rho
        return {"kind": "torus", "half_sizes": (max(self.rho, 1e-3 * r), r, r),
                "center": (self.h, 0.0, 0.0)}

    def support_extent(self) -> float:
        return self.R + self.rho

    def params(self) -> dict:
        return {"R": self.R, "rho": self.rho, "h": self.h, **super().params()}

    def __repr__(self):
        I = self.inertia
        return (f"Torus(R={self.R:g}, rho={self.rho:g}, h={self.h:g}, mass={self.mass:g}, "
                f"I=diag({I[0, 0]:.4g}, {I[1, 1]:.4g}, {I[2, 2]:.4g}))")
