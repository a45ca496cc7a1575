"""``superball``: normal and tangential restitution (Garwin 1969), Coulomb-limited."""

from __future__ import annotations

from ..impact import ImpactLaw
from ._body import resolve_body
from .core import garwin
from .newton import check_coefficient, check_v_rest

__all__ = ["Superball"]


class Superball(ImpactLaw):
    """Garwin's superball: ``v_n+ = -e_n v_n-`` and ``v_t+ = -e_t v_t-`` at the contact point.

    Parameters
    ----------
    e_n : float in [0, 1]
    e_t : float in [-1, 1]
        Tangential coefficient: 1 reverses the contact point's slip (an
        elastic grip, energy conserved for a sphere with e_n = 1), 0 leaves it
        rolling, -1 is a frictionless contact.
    v_rest : float
        m/s, the Zeno guard as in :class:`NewtonCoulomb`.

    The grip is accepted when the needed impulse is admissible (``P_n >= 0``,
    ``|P_t| <= mu_s P_n`` with the pair's ``mu_s``, no energy gained: eq. 1 of
    ``core``); otherwise the contact slides through the impact (Stronge's law
    with ``e_n`` and ``mu_k``).  With several contacts at once the
    simultaneous law of :class:`NewtonCoulomb` (``e_n`` only) is used.
    """

    name = "superball"

    def __init__(self, e_n: float = 1.0, e_t: float = 1.0, v_rest: float = 1e-3):
        self.e_n = check_coefficient("e_n", e_n)
        self.e_t = check_coefficient("e_t", e_t, -1.0, 1.0)
        self.v_rest = check_v_rest(v_rest)
        self.info = {}

    @property
    def is_inelastic(self) -> bool:
        return self.e_n == 0.0 and self.e_t == 0.0

    @property
    def spec(self) -> str:
        return f"superball:{self.e_n:g},{self.e_t:g}"

    def single(self, K, v, pl):
        return garwin(K, v, self.e_n, self.e_t, pl.mu_s, pl.mu_k)

    def resolve(self, scene, b, bk, cks, cand, tol):
        return resolve_body(self, scene, b, bk, cks, cand, tol, self.single)

    def __repr__(self):
        return f"Superball(e_n={self.e_n:g}, e_t={self.e_t:g}, v_rest={self.v_rest:g})"
