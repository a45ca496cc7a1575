"""``newton``: restitution ``e_n`` with a Coulomb friction impulse (Stronge's energetic law)."""

from __future__ import annotations

import math

from ...errors import ParameterError, check_finite
from ..impact import ImpactLaw
from ._body import resolve_body
from .core import stronge

__all__ = ["NewtonCoulomb"]


def check_coefficient(name, value, lo=0.0, hi=1.0) -> float:
    v = float(check_finite(name, value))
    if not lo <= v <= hi:
        raise ParameterError(name, v, f"must be in [{lo:g}, {hi:g}]")
    return v


def check_v_rest(value) -> float:
    """The Zeno threshold ``v_rest`` (m/s): finite and >= 0."""
    v = float(check_finite("v_rest", value))
    if not v >= 0:
        raise ParameterError("v_rest", v, "must be >= 0 (m/s)")
    return v


class NewtonCoulomb(ImpactLaw):
    """Restitution ``e_n`` (energetic, Stronge) with Coulomb friction through the impact.

    Parameters
    ----------
    e_n : float
        Energetic coefficient of restitution in [0, 1]: the normal work of
        restitution is ``-e_n^2`` times that of compression.  For a contact
        whose compliance couples no tangential impulse into the normal
        direction (a sphere: ``K_nt = 0``) it equals Newton's kinematic
        ``v_n+ = -e_n v_n-`` and Poisson's ``P = (1 + e_n) P_c``.
    v_rest : float
        m/s (default 1e-3).  An impact whose approach speed is below
        ``v_rest`` closes the contact (perfectly inelastic; logged as a
        ``rest`` event): the Zeno guard of a bouncing body.
    Friction: the pair's ``mu_s`` (stick test) and ``mu_k`` (slide).
    """

    name = "newton"

    def __init__(self, e_n: float, v_rest: float = 1e-3):
        self.e_n = check_coefficient("e_n", e_n)
        self.v_rest = check_v_rest(v_rest)
        self.info = {}

    @property
    def is_inelastic(self) -> bool:
        return self.e_n == 0.0

    @property
    def spec(self) -> str:
        return f"newton:{self.e_n:g}"

    def single(self, K, v, pl):
        return stronge(K, v, self.e_n, pl.mu_s, pl.mu_k)

    def resolve(self, scene, b, bk, cks, cand, tol):
        return resolve_body(self, scene, b, bk, cks, cand, tol, self.single)

    def __repr__(self):
        return f"NewtonCoulomb(e_n={self.e_n:g}, v_rest={self.v_rest:g})"
