"""Two-phase law of Fig. 4: exact sticking + continuous law (eq. 5) otherwise."""

from __future__ import annotations

import math

from .base import (SLIP, STICK, TRANSITION, EventSpec, FrictionLaw, Phase, check_eps,
                   cone_margin, directed_rows, stick_rows)
from .continuous import continuous_factor

__all__ = ["TwoPhase"]


class TwoPhase(FrictionLaw):
    """Mitiguy & Banerjee's switching logic (Fig. 4, sec. II).

    Phases and switches, each located as an event on the dense output and
    followed by an integration restart (the paper's "integration boundary"):

    ``stick``
        Rows of eqs (38)-(47).  Breakaway when the required friction leaves
        the static cone, ``sqrt(tau2^2+tau3^2) = mu_s tau1`` (eq. 48):
        ``v0`` is formed from that force (eq. 49) -> ``transition``.
    ``transition``
        Continuous law with the transition term, eq. (50).  When ``|v|``
        rises through ``eps_v`` the term is dropped (``v0 = 0``) -> ``slip``.
    ``slip``
        Continuous law, ``v0 = 0``.

    From ``transition`` or ``slip`` the contact returns to ``stick`` when
    ``|v| < eps_v`` *and* the sticking force (the solve with sticking rows at
    the same state) lies inside the static cone: the event function is
    ``min(eps_v - |v|, mu_s tau1* - |F_t*|)`` rising through 0.  The paper's
    text prints this test as ``|F_f| > mu_s tau1``, a typesetting slip: the
    issue and the logic of sticking require "inside the cone".

    Choices the paper leaves open, made here:

    * While ``|v| < eps_v`` but sticking is impossible the contact stays in
      its phase (with ``v0`` if it still has one): it neither sticks nor
      re-forms ``v0``.
    * On entering ``stick`` the residual slip (``|v| <= eps_v``) is removed
      by the smallest impulse that does it (the mass-matrix projection onto
      the rolling constraint); the kinetic energy this removes is added to
      the dissipated energy, so ``E + E_diss`` stays constant.

    Parameters
    ----------
    mu_s, mu_k : float
        Static and kinetic coefficients, mu_s >= mu_k >= 0.
    eps_v : float
        m/s, > 0.
    """

    name = "two-phase"
    phases = (STICK, TRANSITION, SLIP)

    def __init__(self, mu_s, mu_k=None, eps_v=1e-5):
        super().__init__(mu_s, mu_k)
        self.eps_v = check_eps("eps_v", eps_v)

    # -- phases ------------------------------------------------------------
    def initial_phase(self, view) -> Phase:
        if view.speed <= self.eps_v:
            tau = view.stick_tau()
            if cone_margin(self.mu_s, tau) >= 0.0:
                return Phase(STICK)
            if view.speed <= 1e-12:
                return Phase(TRANSITION, breakaway_direction(tau))
        return Phase(SLIP)

    def rows(self, phase, kin):
        if phase.sticking:
            return stick_rows(kin)
        return directed_rows(self.mu_k, continuous_factor(kin.v_c, self.eps_v, phase.v0))

    def numeric_rows(self, phase):
        if phase.sticking:
            return ("stick",)
        return ("directed", self.mu_k, 1.0, 1.0, self.eps_v, phase.v0)

    def events(self, phase):
        mu_s, eps = self.mu_s, self.eps_v
        if phase.sticking:
            return (EventSpec("breakaway", lambda v: cone_margin(mu_s, v.tau), -1,
                              ("cone", mu_s)),)

        def can_stick(v):
            return min(eps - v.speed, cone_margin(mu_s, v.stick_tau()))

        ev = [EventSpec("stick", can_stick, +1, ("stick", eps, mu_s))]
        if phase.v0 is not None:
            ev.append(EventSpec("drop_v0", lambda v: v.speed - eps, +1, ("speed", eps)))
        return tuple(ev)

    def on_event(self, phase, name, view):
        if name == "breakaway":
            return Phase(TRANSITION, breakaway_direction(view.tau))
        if name == "drop_v0":
            return Phase(SLIP)
        if name == "stick":
            return Phase(STICK)
        return super().on_event(phase, name, view)

    def stick_speed_tol(self) -> float:
        return self.eps_v

    def params(self):
        return {**super().params(), "eps_v": self.eps_v}


def breakaway_direction(tau) -> tuple:
    """Unit vector v0 opposite the static friction force, eq. (49)."""
    n = math.hypot(tau[1], tau[2])
    if n == 0.0:
        return (0.0, 0.0, 0.0)
    return (0.0, -tau[1] / n, -tau[2] / n)

