"""Classical three-phase Coulomb friction of Kane & Levinson (Ref. 6, Fig. 3, sec. II).

The phases are those of the paper's summary of Ref. 6 (sec. II, items 1-3),
written inside the unified formulation of eq. (28): the unknowns never
change, only the law's two rows of Y, Z, R do.
"""

from __future__ import annotations

import math

from ..errors import ParameterError, check_positive
from .base import (SLIP, STICK, TRANSITION, EventSpec, FrictionLaw, Phase, check_eps,
                   cone_margin, directed_rows, stick_rows)
from .continuous import continuous_factor
from .two_phase import breakaway_direction

__all__ = ["ClassicalKaneLevinson", "SWITCH_POLICIES", "STEP_CHECK", "slip_direction"]

#: accepted values of ``switch_at``
SWITCH_POLICIES = ("events", "steps")
_TINY = 1e-300
#: event name of the grid tick of ``switch_at="steps"``
STEP_CHECK = "step_check"


def slip_direction(v_t) -> tuple:
    """``v / |v|`` of eq. (2), ground frame (n1 component 0), dimensionless.

    Singular at ``v = 0``: there the direction is undefined and ``(0, 0, 0)``
    (no friction) is returned, so that a trial stage of the solver that lands
    exactly on ``v = 0`` does not divide by zero.  The ``eps1`` switch to
    sticking keeps a run of the law away from that point.
    """
    speed = math.hypot(v_t[1], v_t[2])
    if speed == 0.0:
        return (0.0, 0.0, 0.0)
    return (0.0, v_t[1] / speed, v_t[2] / speed)


class ClassicalKaneLevinson(FrictionLaw):
    """Kane & Levinson's three-phase switching logic (Ref. 6; Fig. 3, sec. II).

    Phases (rows of eq. 28):

    ``stick``
        Rolling rows, eqs (38)-(47); tau1, tau2, tau3 are solved for.  When
        ``sqrt(tau2^2 + tau3^2) >= mu_s tau1`` (eq. 48 fails) the unit vector
        ``v0`` opposite the static friction force is formed (eq. 49)
        -> ``transition``.
    ``transition``
        ``F_f = -mu_k tau1 v0`` (fixed direction).  When ``|v| > eps2``
        -> ``slip``.  With ``eps_t`` given (not Ref. 6; see below):
        ``F_f = -mu_k tau1 (v + eps_t v0)/(|v| + eps_t)``.
    ``slip``
        ``F_f = -mu_k tau1 v/|v|`` (eq. 2).  When ``|v| <= eps1``
        -> ``stick``.

    Choices the paper leaves open, made here:

    * On ``|v| <= eps1`` the law switches to sticking and, in the same
      instant, applies item 1 of the logic: if the sticking force at that
      state is already outside the static cone it goes on to ``transition``
      with ``v0`` from that force (no time is spent sticking with a force the
      cone does not allow).
    * On entering ``stick`` the engine removes the residual slip
      (``|v| <= eps1``) by the smallest impulse and books its kinetic energy
      as dissipated (see :class:`~multifric.laws.two_phase.TwoPhase`).  A
      slip-to-stick switch therefore happens ``~ eps1 / |dv/dt|`` seconds
      before the exact rolling instant.
    * A run starting with ``|v| <= eps1`` starts sticking (or in transition
      if sticking is impossible); otherwise it starts slipping.

    The transition's fixed direction and the Coulomb limit (``eps_t``):
    a contact leaving ``v = 0`` under Coulomb's law slips in the direction
    ``s`` its friction ``-mu_k tau1 s`` makes it accelerate in (the
    Coulomb-consistent direction), which is not eq. (49)'s ``v0`` in general
    (the contact's inverse mass is anisotropic).  Ref. 6's transition keeps
    ``v0`` until ``|v| = eps2``, so for that time the friction is at a finite
    angle to the slip: an error ``O(eps2)`` in the motion, with a large
    constant where the breakaway is grazing (``mu_s = mu_k``: the required
    force leaves the cone with zero excess, the slip grows like ``t^2`` and
    the transition lasts ``~ sqrt(eps2 / jerk)``).  Measured on the
    rattleback, ``mu_s = mu_k = 0.2``, 5 s: q1 off the exact-Coulomb
    reference by ``-1350 deg/(m/s) x eps2``, independent of ``eps1``.
    ``eps_t`` (m/s, ``0 < eps_t``) keeps the three phases, ``eps1 < eps2``
    and ``v0`` at ``v = 0``, but lets the transition friction follow the
    slip once ``|v| >> eps_t`` with the transition term of eq. (50)
    (Fig. 4's own device), so the error is ``O(eps_t)``; ``eps_t = eps1/10``
    meets 0.005 deg at every ``eps1`` there.  ``eps_t=None`` (the default)
    is Ref. 6's fixed direction, so every existing result is unchanged.
    Limitation: like Ref. 6's, the transition has no stick test; if the
    required force comes back inside the kinetic cone (``r mu_k tau1``,
    ``r < 1``) before ``|v| > eps2``, eq. (50)'s friction (``|w| < 1``) lets
    the contact creep at ``~ eps_t r/(1 - r)`` until the force leaves again
    (the Fig. 4 creep, below ``eps2`` for ``r < eps2/(eps2 + eps_t)``), where the
    fixed direction overshoots through ``v = 0`` to ``eps2`` and re-sticks.
    Not met in the issue 15 scenes (every stick count equals the
    reference's).

    Switching policies (``switch_at``):

    ``"events"`` (default)
        Every switch is located as an event on the dense output to the
        integrator's ``event_tol`` and followed by a restart.
    ``"steps"``
        Ref. 6's behaviour: the tests are made only at the user's output
        steps ``t_k = k switch_step``; a phase persists until the first grid
        instant at which its exit condition holds, so results depend on the
        step (sec. II: "switching ... occur[s] only at user-specified
        integration time steps").  Between grid instants a sticking contact
        may need more than ``mu_s tau1`` and a slipping one may pass through
        ``v = 0`` (its friction then chatters); the debug cone check allows
        the first (:meth:`cone_mu`).  Implemented within the event contract
        as a grid tick event (see :meth:`events`); ``simulate`` caps the step
        at :attr:`max_step_hint` so no tick is stepped over.
        Every grid instant is an integration restart (and an event in
        ``Result.events``, kind ``step_check``, phase unchanged when no
        switch is due).

    Parameters
    ----------
    mu_s, mu_k : float
        Static and kinetic coefficients, ``mu_s >= mu_k >= 0``.
    eps1 : float, default 1e-6
        Slip -> stick speed, m/s, ``0 < eps1 < eps2``.
    eps2 : float, default 2e-6
        Transition -> slip speed, m/s.
    switch_at : {"events", "steps"}
    switch_step : float, default 0.01
        Grid step of ``switch_at="steps"``, s (> 0); ignored otherwise.
    eps_t : float or None, default None
        Width of the transition term, m/s, ``0 < eps_t < eps2``; None: Ref. 6's
        fixed direction ``v0`` throughout the transition.

    Raises
    ------
    ParameterError
        Naming the parameter, its value and the rule it broke.
    """

    name = "classical"
    phases = (STICK, TRANSITION, SLIP)

    def __init__(self, mu_s, mu_k=None, eps1=1e-6, eps2=2e-6, switch_at="events",
                 switch_step=0.01, eps_t=None):
        super().__init__(mu_s, mu_k)
        self.eps1 = check_eps("eps1", eps1)
        self.eps2 = check_eps("eps2", eps2)
        if not self.eps1 < self.eps2:
            raise ParameterError("eps1", self.eps1,
                                 f"must be < eps2={self.eps2:g} m/s (0 < eps1 < eps2)")
        if switch_at not in SWITCH_POLICIES:
            raise ParameterError("switch_at", switch_at, f"must be one of {SWITCH_POLICIES}")
        self.switch_at = switch_at
        self.switch_step = check_positive("switch_step", switch_step)
        self.eps_t = None if eps_t is None else check_eps("eps_t", eps_t)
        if self.eps_t is not None and not self.eps_t < self.eps2:
            raise ParameterError("eps_t", self.eps_t, f"must be < eps2={self.eps2:g} m/s")

    # -- phases ------------------------------------------------------------
    def initial_phase(self, view) -> Phase:
        if view.speed <= self.eps1:
            tau = view.stick_tau()
            if cone_margin(self.mu_s, tau) > 0.0:
                return Phase(STICK)
            return Phase(TRANSITION, breakaway_direction(tau))
        return Phase(SLIP)

    def rows(self, phase, kin):
        if phase.sticking:
            return stick_rows(kin)
        if phase.name == TRANSITION:
            if self.eps_t is not None:
                return directed_rows(self.mu_k, continuous_factor(kin.v_c, self.eps_t, phase.v0))
            return directed_rows(self.mu_k, phase.v0)
        return directed_rows(self.mu_k, slip_direction(kin.v_c))

    def numeric_rows(self, phase):
        """Compiled descriptors of :meth:`rows` (see :meth:`FrictionLaw.numeric_rows`).

        Transition: ``w = v0`` is ``a = b = 0, eps = 1``.  Slip: ``w = v/|v|``
        is ``a = b = 1`` with ``eps = 1e-300`` instead of 0, so ``v = 0``
        gives ``w = 0`` as :func:`slip_direction` does (for any ``|v|`` above
        1e-284 m/s the result is ``v/|v|`` to the last bit).
        """
        if phase.sticking:
            return ("stick",)
        if phase.name == TRANSITION:
            if self.eps_t is not None:
                return ("directed", self.mu_k, 1.0, 1.0, self.eps_t, phase.v0)
            return ("directed", self.mu_k, 0.0, 0.0, 1.0, phase.v0)
        return ("directed", self.mu_k, 1.0, 1.0, _TINY, None)

    def _conditions(self, phase):
        """(event name, margin fn >= 0 when the switch is due) for ``phase``."""
        mu_s, e1, e2 = self.mu_s, self.eps1, self.eps2
        if phase.sticking:
            return "breakaway", lambda v: -cone_margin(mu_s, v.tau)
        if phase.name == TRANSITION:
            return "slip", lambda v: v.speed - e2
        return "stick", lambda v: e1 - v.speed

    def events(self, phase):
        """The one exit event of ``phase``.

        ``switch_at="events"``: the margin itself -- breakaway as
        ``cone_margin`` falls through 0, ``|v|`` rising through ``eps2``,
        ``|v|`` falling through ``eps1`` -- located on the dense output.

        ``switch_at="steps"``: a grid tick ``g = phi - 1/2`` with
        ``phi = frac(t / switch_step)``, firing as ``g`` jumps down through 0
        at every grid instant ``t_k = k switch_step`` (``g > 0`` in the
        second half of each interval arms it; the engine's bisection lands
        on ``t_k`` to ``event_tol``).  :meth:`on_event` then tests the
        phase's exit condition on the state at ``t_k`` and either switches or
        keeps the phase (a report event ``step_check``; the engine restarts
        there either way).  The samples must straddle every ``t_k``: the
        solver's step must stay below ``2 switch_step`` with the engine's
        default 4 event samples per step (:attr:`max_step_hint` is
        ``switch_step``).
        """
        name, cond = self._conditions(phase)
        if self.switch_at == "events":
            if phase.sticking:
                mu_s = self.mu_s
                return (EventSpec(name, lambda v: cone_margin(mu_s, v.tau), -1, ("cone", mu_s)),)
            if phase.name == TRANSITION:
                e2 = self.eps2
                return (EventSpec(name, cond, +1, ("speed", e2)),)
            e1 = self.eps1  # |v| <= eps1 as speed - eps1 falling through 0
            return (EventSpec(name, lambda v: v.speed - e1, -1, ("speed", e1)),)
        h = self.switch_step

        def tick(v):
            x = v.t / h
            return (x - math.floor(x)) - 0.5

        return (EventSpec(STEP_CHECK, tick, -1, condition=False),)

    @property
    def max_step_hint(self) -> float:
        """Largest solver step, s, for ``switch_at="steps"`` (inf otherwise)."""
        return self.switch_step if self.switch_at == "steps" else math.inf

    def cone_mu(self, phase):
        # under switch_at="steps" a sticking phase may need more than mu_s tau1
        # until the next output step: that is the policy, not an error
        if phase.sticking and self.switch_at == "steps":
            return math.inf
        return super().cone_mu(phase)

    def on_event(self, phase, name, view):
        if name == STEP_CHECK:
            name, cond = self._conditions(phase)
            if cond(view) < 0.0:
                return phase  # condition false at this grid instant: keep the phase
        if name == "breakaway":
            return Phase(TRANSITION, breakaway_direction(view.tau))
        if name == "slip":
            return Phase(SLIP)
        if name == "stick":
            tau = view.stick_tau()
            if cone_margin(self.mu_s, tau) > 0.0:
                return Phase(STICK)
            return Phase(TRANSITION, breakaway_direction(tau))
        return super().on_event(phase, name, view)

    def stick_speed_tol(self) -> float:
        return self.eps1

    def params(self):
        p = {**super().params(), "eps1": self.eps1, "eps2": self.eps2}
        if self.switch_at == "steps":
            p["switch_step"] = self.switch_step
        if self.eps_t is not None:
            p["eps_t"] = self.eps_t
        return p

    def __repr__(self):
        inner = ", ".join(f"{k}={v:g}" for k, v in self.params().items())
        return f"{type(self).__name__}({inner}, switch_at={self.switch_at!r})"

    def __eq__(self, other):
        return super().__eq__(other) and self.switch_at == other.switch_at

    def __hash__(self):
        return hash((super().__hash__(), self.switch_at))
