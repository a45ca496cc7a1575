"""Closed-form slip-to-roll motion of a uniform sphere on a rough plane (sec. V).

Kept apart from the engine (Drake's ``multibody/benchmarks`` style) and used
by tests and ``multifric reproduce``.  While slipping, kinetic Coulomb
friction ``-mu_k M g e`` (e the constant unit slip direction) decelerates
the centre and spins the sphere up; the slip speed falls linearly at the
rate ``mu_k g (1 + M r^2 / I)`` until rolling starts at

    t* = |v_slip(0)| / (mu_k g (1 + M r^2 / I)),

after which the centre moves on a straight line at constant velocity.
The contact point is always directly below the centre, so its path is the
parabola ``x0 + v0 t - mu_k g e t^2 / 2`` followed by that line.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import math

import numpy as np

__all__ = ["SphereSlipToRoll"]


@dataclass(frozen=True)
class SphereSlipToRoll:
    """Exact solution for a uniform sphere (h = 0) released slipping.

    Parameters
    ----------
    g : float
        m/s^2.
    mu_k : float
        Kinetic friction coefficient.
    radius : float
        r, m.
    mass : float
        M, kg.
    inertia : float
        Central moment of inertia I, kg m^2 (0.4 M r^2 when uniform).
    v0 : array_like (2,)
        Initial centre velocity (n2, n3), m/s.
    omega0 : array_like (3,)
        Initial angular velocity in the ground frame (n1, n2, n3), rad/s.
    x0 : array_like (2,)
        Initial centre position (n2, n3), m.
    """

    g: float
    mu_k: float
    radius: float
    mass: float
    inertia: float
    v0: tuple
    omega0: tuple
    x0: tuple = (0.0, 0.0)

    # computed once per instance (the fields are frozen): contact_path and the scene
    # outputs use them several times per run
    @cached_property
    def _slip_velocity0(self) -> np.ndarray:
        a0, a1, a2 = (float(c) for c in self.omega0)
        b0, b1, b2 = -float(self.radius), 0.0, 0.0  # centre -> contact, ground frame
        # omega x p, as numpy.cross computes it (a1 b2 - a2 b1, ...): the same floats
        wxp = (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)
        v = np.array([0.0, *self.v0], dtype=float) + np.array(wxp)
        v = v[1:]
        v.setflags(write=False)
        return v

    @property
    def slip_velocity0(self) -> np.ndarray:
        """Initial slip velocity of the contact point (n2, n3), m/s."""
        return self._slip_velocity0.copy()

    @cached_property
    def _slip_speed0(self):
        """|slip_velocity0| (np.linalg.norm), m/s."""
        return np.linalg.norm(self._slip_velocity0)

    @property
    def direction(self) -> np.ndarray:
        """Unit initial slip direction (n2, n3); zero when the sphere starts rolling."""
        if self._slip_speed0 == 0.0:
            return np.zeros(2)
        return self._slip_velocity0 / self._slip_speed0

    @cached_property
    def slip_duration(self) -> float:
        """t*, s: 0 for a sphere that starts rolling, inf without friction (mu_k = 0)."""
        k = self.mu_k * self.g * (1.0 + self.mass * self.radius**2 / self.inertia)
        if self._slip_speed0 == 0.0:
            return 0.0
        if k == 0.0:
            return math.inf
        return float(self._slip_speed0 / k)

    def centre_velocity(self, t):
        """Centre velocity (n2, n3) at time(s) t, m/s; shape (..., 2)."""
        t = np.minimum(np.asarray(t, float), self.slip_duration)
        return np.asarray(self.v0, float) - self.mu_k * self.g * np.multiply.outer(t, self.direction)

    def contact_path(self, t):
        """Contact-point position (n2, n3) on the plane at time(s) t, m; shape (..., 2)."""
        t = np.asarray(t, float)
        ts = self.slip_duration
        a = -self.mu_k * self.g * self.direction
        v0 = np.asarray(self.v0, float)
        x0 = np.asarray(self.x0, float)
        tt = np.minimum(t, ts)
        x = x0 + np.multiply.outer(tt, v0) + 0.5 * np.multiply.outer(tt**2, a)
        if math.isinf(ts):          # no friction: it slides for ever, no rolling phase
            return x
        vs = v0 + a * ts
        return x + np.multiply.outer(np.maximum(t - ts, 0.0), vs)
