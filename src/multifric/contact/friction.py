"""Friction laws of one contact pair (issue 9, points 2 and 4).

* :class:`Coulomb` - exact Coulomb friction with true sticking: a sticking
  contact has three rows (zero contact-point acceleration) and any force in
  the cone ``|F_t| <= mu_s tau1``; a slipping one has its normal row only and
  ``F_t = -mu_k tau1 v/|v|``.  ``mu_s = inf`` never slips (the paper's
  "rolling" law).  ``mu_s = mu_k = 0`` is frictionless.
* :class:`Regularised` - the continuous law ``F_t = -mu_k tau1 v/(|v| + eps_v)``
  (paper eq. 5 with the speed ``eps_v``): never sticks, normal row only.
"""

from __future__ import annotations

import math

from ..errors import ParameterError, check_finite

__all__ = ["Coulomb", "Regularised", "frictionless"]


class Coulomb:
    """Exact Coulomb friction with static ``mu_s`` and kinetic ``mu_k <= mu_s``."""

    kind = "coulomb"

    def __init__(self, mu_s: float, mu_k: float = None):
        mu_s = float(check_finite("mu_s", mu_s)) if mu_s != math.inf else math.inf
        mu_k = mu_s if mu_k is None else mu_k
        mu_k = float(check_finite("mu_k", mu_k)) if mu_k != math.inf else math.inf
        if not mu_s >= 0:
            raise ParameterError("mu_s", mu_s, "must be >= 0")
        if not mu_k >= 0:
            raise ParameterError("mu_k", mu_k, "must be >= 0")
        if mu_k > mu_s:
            raise ParameterError("mu_k", mu_k, f"must be <= mu_s = {mu_s:g}")
        self.mu_s, self.mu_k = mu_s, mu_k

    @property
    def frictionless(self) -> bool:
        return self.mu_s == 0.0

    def __repr__(self):
        return f"Coulomb(mu_s={self.mu_s:g}, mu_k={self.mu_k:g})"


class Regularised:
    """Continuous friction ``-mu_k tau1 v / (|v| + eps_v)`` (paper eq. 5 form)."""

    kind = "regularised"
    frictionless = False

    def __init__(self, mu_k: float, eps_v: float):
        self.mu_k = float(check_finite("mu_k", mu_k))
        self.eps_v = float(check_finite("eps_v", eps_v))
        if not self.mu_k >= 0:
            raise ParameterError("mu_k", self.mu_k, "must be >= 0")
        if not self.eps_v > 0:
            raise ParameterError("eps_v", self.eps_v, "must be > 0")
        self.mu_s = self.mu_k

    def __repr__(self):
        return f"Regularised(mu_k={self.mu_k:g}, eps_v={self.eps_v:g})"


def frictionless() -> Coulomb:
    """A contact with no tangential force."""
    return Coulomb(0.0, 0.0)
