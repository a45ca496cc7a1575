"""Continuous friction law alone, eq. (5), no sticking phase."""

from __future__ import annotations

import math

from .base import SLIP, FrictionLaw, Phase, check_eps, check_nonnegative, directed_rows

__all__ = ["Continuous", "continuous_factor"]


def continuous_factor(v_t, eps_v, v0=None):
    """``(v + eps_v v0) / (|v| + eps_v)`` of eq. (5), ground frame, dimensionless.

    Its norm never exceeds 1, so ``|F_t| <= mu_k tau1`` always.
    """
    speed = math.sqrt(v_t[1] * v_t[1] + v_t[2] * v_t[2])
    d = 1.0 / (speed + eps_v)
    if v0 is None:
        return (0.0, v_t[1] * d, v_t[2] * d)
    return (0.0, (v_t[1] + eps_v * v0[1]) * d, (v_t[2] + eps_v * v0[2]) * d)


class Continuous(FrictionLaw):
    """``F_f = -mu_k |N| v / (|v| + eps_v)`` throughout (eq. 5 with v0 = 0).

    The paper's "continuous law only" (Table 1): sticking is approximated
    by slipping at speeds of order eps_v, which makes the equations stiff
    for small eps_v (use a stiff ``method``; ``method="auto"`` does).

    Parameters
    ----------
    mu_k : float
        Kinetic coefficient (mu_s defaults to it and is unused).
    eps_v : float
        Regularising speed, m/s, > 0.
    """

    name = "continuous"
    phases = (SLIP,)

    def __init__(self, mu_k, eps_v, mu_s=None):
        # validate mu_k under its own name first (mu_s defaults to it)
        mu_k = check_nonnegative("mu_k", mu_k)
        super().__init__(mu_k if mu_s is None else mu_s, mu_k)
        self.eps_v = check_eps("eps_v", eps_v)

    def initial_phase(self, view) -> Phase:
        return Phase(SLIP)

    def rows(self, phase, kin):
        return directed_rows(self.mu_k, continuous_factor(kin.v_c, self.eps_v))

    def numeric_rows(self, phase):
        return ("directed", self.mu_k, 1.0, 1.0, self.eps_v, None)

    def params(self):
        return {**super().params(), "eps_v": self.eps_v}
