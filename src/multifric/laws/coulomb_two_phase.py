"""Two-phase law that converges to Coulomb friction as eps_v -> 0 (issue 15).

The paper's Fig. 4 law (:class:`~multifric.laws.two_phase.TwoPhase`) slips
with the continuous law ``-mu_k tau1 v/(|v| + eps_v)`` once the transition
term is dropped.  Near zero slip that is a viscous damper weaker than
``mu_k tau1``: a slip that should stop (the force needed to stop it is
``r mu_k tau1`` with ``1/2 < r < 1``) settles at a creep speed
``eps_v r/(1 - r) > eps_v`` instead, never meets the ``|v| < eps_v`` stick
test, and lets go at ``mu_k tau1`` instead of ``mu_s tau1``.  The error does
not vanish as ``eps_v -> 0``.  This law keeps the paper's ideas -- the
unified rows of eq. (28), exact sticking rows (38)-(47), the transition term
``eps_v v0`` of eq. (50) at breakaway with ``v0`` from eq. (49) -- and slips
with the kinetic law of eq. (2) once the transition term is dropped.
"""

from __future__ import annotations

from .base import (SLIP, STICK, TRANSITION, EventSpec, FrictionLaw, Phase, check_eps,
                   cone_margin, directed_rows, stick_rows)
from .classical import _TINY, slip_direction
from .continuous import continuous_factor
from .two_phase import breakaway_direction

__all__ = ["CoulombTwoPhase"]

#: Phase.mode of slow slip (|v| below eps_v, sticking impossible when it got there)
SLOW = "slow"


class CoulombTwoPhase(FrictionLaw):
    """Two-phase switching with kinetic slip: converges to Coulomb as eps_v -> 0.

    Phases (rows of eq. 28) and switches, each located as an event:

    ``stick``
        Rows of eqs (38)-(47).  Breakaway when the required friction leaves
        the static cone (eq. 48 fails): ``v0`` opposite that force (eq. 49)
        -> ``transition``.
    ``transition``
        The continuous law with the transition term, eq. (50):
        ``F_t = -mu_k tau1 (v + eps_v v0)/(|v| + eps_v)`` (at ``v = 0`` it is
        ``-mu_k tau1 v0``: full kinetic friction in the direction of impending
        motion).  ``|v|`` rising through ``eps_v`` drops the term -> ``slip``;
        ``min(eps_v - |v|, mu_k tau1* - |F_t*|)`` rising through 0 (the
        sticking force ``*`` inside the *kinetic* cone while ``|v| < eps_v``)
        -> ``stick``.  Fig. 4 tests the static cone here; a contact that has
        broken away and slips at ``0 < |v| < eps_v`` with a required force
        between ``mu_k tau1`` and ``mu_s tau1`` keeps accelerating under
        Coulomb's law (kinetic friction cannot hold it), so it may re-stick
        only once the force is inside the kinetic cone: the hysteresis
        ``(mu_s - mu_k) tau1`` of Coulomb's law itself, which also stops the
        breakaway <-> stick chatter of a force grazing ``mu_s tau1``.
    ``slip``
        Kinetic Coulomb friction, eq. (2): ``F_t = -mu_k tau1 v/|v|`` (not
        stiff; no creep).  ``|v|`` falling through ``eps_v`` tests sticking:
        if the sticking force at that state is inside the static cone
        -> ``stick`` (the residual slip ``<= eps_v`` removed by the smallest
        impulse, its energy booked as dissipated); otherwise -> slow slip.
    slow slip (``slip``, ``mode="slow"``)
        The same kinetic friction (exact Coulomb for ``v != 0``: the slip
        passes through or near zero and goes on, as Coulomb's does), watched
        by the Fig. 4 stick test ``min(eps_v - |v|, mu_s tau1* - |F_t*|)``
        rising through 0 (-> ``stick``) and by ``|v|`` rising through
        ``2 eps_v`` (-> ``slip``).  Re-forming ``v0`` here instead (eq. 49,
        with the transition term) was tried: where the slip's direction turns
        while it slows (2-D), ``|v + eps_v v0| < |v| + eps_v`` makes the
        transition friction weaker than ``mu_k tau1``, the speed climbs back
        through ``eps_v``, and the contact chattered slip <-> transition
        11,305 times at one instant (rattleback, mu_s = mu_k = 0.2).

    Every difference from exact Coulomb friction lasts while ``|v| < eps_v``,
    i.e. ``O(eps_v / |dv/dt|)`` seconds per switch, so the motion converges to
    Coulomb's as eps_v -> 0 (for mu_s > mu_k and mu_s = mu_k; see
    ``tests/test_stickslip.py`` and :mod:`multifric.benchmarks.coulomb`).

    Hysteresis: a contact that broke away re-sticks only through a stick
    test that needs the sticking force strictly back inside the cone (a
    crossing, not a touch); slow slip returns to ``slip`` only at ``2 eps_v``
    (the classical law's ``eps1 < eps2``), so ``slip`` re-tests sticking only
    after the speed has really risen and fallen again.  Both are armed only after their function is seen strictly on the
    pre-crossing side, so a force grazing ``mu_s tau1`` cannot flip the phase
    at one instant more than the engine's chatter bound allows.

    Parameters
    ----------
    mu_s, mu_k : float
        Static and kinetic coefficients, mu_s >= mu_k >= 0.
    eps_v : float, default 1e-6
        m/s, > 0: the slip speed of the stick test and the width of the
        transition term.
    """

    name = "coulomb-two-phase"
    phases = (STICK, TRANSITION, SLIP)

    def __init__(self, mu_s, mu_k=None, eps_v=1e-6):
        super().__init__(mu_s, mu_k)
        self.eps_v = check_eps("eps_v", eps_v)

    def initial_phase(self, view) -> Phase:
        if view.speed <= self.eps_v:
            tau = view.stick_tau()
            if cone_margin(self.mu_s, tau) > 0.0:
                return Phase(STICK)
            if view.speed <= 1e-12:  # at rest: leave along v0 (eq. 49)
                return Phase(TRANSITION, breakaway_direction(tau))
            return Phase(SLIP, mode=SLOW)
        return Phase(SLIP)

    def rows(self, phase, kin):
        if phase.sticking:
            return stick_rows(kin)
        if phase.name == TRANSITION:
            return directed_rows(self.mu_k, continuous_factor(kin.v_c, self.eps_v, phase.v0))
        return directed_rows(self.mu_k, slip_direction(kin.v_c))

    def numeric_rows(self, phase):
        """Compiled descriptors: stick rows; eq. (50) with ``a = b = 1, eps = eps_v``;
        ``v/|v|`` as ``a = b = 1, eps = 1e-300`` (as the classical law's slip)."""
        if phase.sticking:
            return ("stick",)
        if phase.name == TRANSITION:
            return ("directed", self.mu_k, 1.0, 1.0, self.eps_v, phase.v0)
        return ("directed", self.mu_k, 1.0, 1.0, _TINY, None)

    def events(self, phase):
        mu_s, eps = self.mu_s, self.eps_v
        if phase.sticking:
            return (EventSpec("breakaway", lambda v: cone_margin(mu_s, v.tau), -1,
                              ("cone", mu_s)),)

        def can_stick(v):
            return min(eps - v.speed, cone_margin(mu_s, v.stick_tau()))

        def can_restick(v):
            return min(eps - v.speed, cone_margin(mu_k, v.stick_tau()))
        if phase.name == TRANSITION:
            mu_k = self.mu_k
            return (EventSpec("stick", can_restick, +1, ("stick", eps, mu_k)),
                    EventSpec("drop_v0", lambda v: v.speed - eps, +1, ("speed", eps)))
        if phase.mode == SLOW:
            e2 = 2.0 * eps
            return (EventSpec("stick", can_stick, +1, ("stick", eps, mu_s)),
                    EventSpec("fast", lambda v: v.speed - e2, +1, ("speed", e2)))
        return (EventSpec("stop", lambda v: v.speed - eps, -1, ("speed", eps)),)

    def on_event(self, phase, name, view):
        if name == "breakaway":
            return Phase(TRANSITION, breakaway_direction(view.tau))
        if name == "drop_v0":
            return Phase(SLIP)
        if name == "stick":
            return Phase(STICK)
        if name == "fast":
            return Phase(SLIP)
        if name == "stop":
            if cone_margin(self.mu_s, view.stick_tau()) > 0.0:
                return Phase(STICK)
            return Phase(SLIP, mode=SLOW)
        return super().on_event(phase, name, view)

    def stick_speed_tol(self) -> float:
        return self.eps_v

    def params(self):
        return {**super().params(), "eps_v": self.eps_v}
