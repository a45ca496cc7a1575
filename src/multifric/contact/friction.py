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

__all__ = ["Coulomb", "Regularised", "frictionless", "RollingSpin"]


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


class RollingSpin(Coulomb):
    """Exact Coulomb friction plus rolling resistance and spin (drilling) friction (issue 11).

    Each torque element has, like the Coulomb force, a sticking and a slipping phase:

    * rolling resistance: a couple ``T_r`` in the tangent plane; sticking, the rolling
      angular velocity ``omega_t = omega - (omega.n) n`` stays zero and ``|T_r| <= mu_r
      tau1``; rolling, ``T_r = -mu_r tau1 omega_t/|omega_t|``;
    * spin friction: a couple ``T_n n``; sticking ``omega.n = 0`` and ``|T_n| <= mu_d
      tau1``; spinning ``T_n = -mu_d tau1 sign(omega.n)``;
    * Contensou (``r_c > 0``, instead of ``mu_d``): spin and slip share one Coulomb law
      (Leine & Glocker 2003, the elliptic approximation of the contact disk): the
      generalised slip ``w = (v_t, r_c omega.n)`` and the generalised force ``(F_t,
      T_n / r_c)`` lie in the ball ``|.| <= mu tau1``; slipping, ``(F_t, T_n / r_c) = -mu_k
      tau1 w/|w|``, so a spinning contact cannot hold a tangential force
      (``F_t = -mu_k tau1 v_t / sqrt(|v_t|^2 + r_c^2 omega_n^2)``); sticking, ``w = 0``.
      The spin torque bound is ``mu tau1 r_c``.

    Parameters
    ----------
    mu_s, mu_k : float
        Coulomb coefficients (as :class:`Coulomb`; finite).
    mu_r : float, default 0
        Rolling-resistance length, m (couple bound mu_r tau1); 0: off.
    mu_d : float, default 0
        Spin-friction length, m (couple bound mu_d tau1); 0: off.
    r_c : float, default 0
        Contensou radius, m (spin couple bound mu tau1 r_c, coupled to the slip); 0: off.

    Torque elements act at the acceleration level only: an impact gives them no
    impulse (bounded by ``mu_r P_n``; neglected).
    """

    def __init__(self, mu_s: float, mu_k: float = None, mu_r: float = 0.0, mu_d: float = 0.0,
                 r_c: float = 0.0):
        super().__init__(mu_s, mu_k)
        if not math.isfinite(self.mu_s):
            raise ParameterError("mu_s", self.mu_s, "must be finite with rolling or spin friction")
        vals = {}
        for nm, v in (("mu_r", mu_r), ("mu_d", mu_d), ("r_c", r_c)):
            v = float(check_finite(nm, v))
            if not v >= 0:
                raise ParameterError(nm, v, "must be >= 0 (m)")
            vals[nm] = v
        if vals["mu_d"] and vals["r_c"]:
            raise ParameterError("r_c", vals["r_c"], "spin friction is either mu_d (uncoupled) "
                                 "or r_c (Contensou, coupled to the slip), not both")
        if vals["r_c"] and self.mu_s == 0.0:
            raise ParameterError("r_c", vals["r_c"], "needs mu_s > 0 (the Contensou bound is "
                                 "mu tau1 r_c)")
        self.mu_r, self.mu_d, self.r_c = vals["mu_r"], vals["mu_d"], vals["r_c"]

    def __repr__(self):
        return (f"RollingSpin(mu_s={self.mu_s:g}, mu_k={self.mu_k:g}, mu_r={self.mu_r:g}, "
                f"mu_d={self.mu_d:g}, r_c={self.r_c:g})")
