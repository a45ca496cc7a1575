"""The abstract :class:`FrictionLaw` and the phase data it hands the engine.

A law is an immutable parameter object (mu_s, mu_k, thresholds).  The phase
of one contact is a small immutable :class:`Phase` value that the law
creates and changes: the law supplies, for the phase it is given,

(a) its two rows of Y, Z, R of the unified system, eq. (28) -- the
    "law-specific rows" (sticking eqs 38-47, continuous eqs 50-54);
(b) the event functions whose sign change ends the phase;
(c) the new phase when one of them fires (the switch logic of Figs 3-4).

The engine owns everything else: W, X, Q, the normal-contact row (eqs 25,
33-37), the solve, and event location.  A new law is one new file with a
:class:`FrictionLaw` subclass plus an entry in ``multifric.laws.REGISTRY``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from ..errors import ParameterError, check_nonnegative, check_positive

__all__ = [
    "Phase",
    "EventSpec",
    "FrictionLaw",
    "stick_rows",
    "directed_rows",
    "STICK",
    "TRANSITION",
    "SLIP",
]

STICK = "stick"
TRANSITION = "transition"
SLIP = "slip"


@dataclass(frozen=True)
class Phase:
    """The friction phase of one contact.

    Attributes
    ----------
    name : str
        ``"stick"``, ``"transition"`` or ``"slip"``.
    v0 : tuple of 3 floats or None
        Unit vector (ground frame n1, n2, n3; n1 component 0) of impending
        motion, eq. (49): opposite the static friction force at breakaway.
        ``None`` where the law has no transition term.
    mode : str, default ""
        A law's private sub-state of the phase (same rows and name, other
        events), e.g. :class:`~multifric.laws.coulomb_two_phase.CoulombTwoPhase`'s
        slow slip ``"slow"``.  Not shown in results (they show ``name``).
    """

    name: str
    v0: Optional[tuple] = None
    mode: str = ""

    @property
    def sticking(self) -> bool:
        return self.name == STICK

    def __str__(self):
        return self.name


@dataclass(frozen=True)
class EventSpec:
    """An event function that ends a phase.

    Attributes
    ----------
    name : str
        Passed back to :meth:`FrictionLaw.on_event`.
    fn : callable
        ``fn(view) -> float`` where ``view`` is the engine's contact view
        (attributes ``v_t``, ``speed``, ``tau``, method ``stick_tau()``).
    direction : int
        +1: fires where fn goes from negative to positive; -1: from
        positive to negative.
    numeric : tuple, optional
        The same function as a compiled descriptor, so the compiled
        integrator (:mod:`multifric.fastsolve`) can watch it:
        ``("tau1",)``, ``("cone", mu)`` (:func:`cone_margin` of ``tau``),
        ``("speed", eps)`` (``speed - eps``) or ``("stick", eps, mu)``
        (``min(eps - speed, cone_margin(mu, stick_tau()))``).  ``None``:
        the event is evaluated in Python only (correct, slower).
    condition : bool, default True
        The sign of ``fn`` says whether the exit condition holds (post-crossing
        side: it holds).  Then a phase entered at a state already strictly past
        the crossing is left at once, at the switch time, instead of waiting
        for a crossing that will not come.  Set False for clock-like functions
        (e.g. a tick at output steps) whose sign means nothing between
        crossings.
    """

    name: str
    fn: Callable
    direction: int
    numeric: Optional[tuple] = None
    condition: bool = True


def stick_rows(kin):
    """Rows of Y, Z, R for a sticking (rolling) contact, eqs (38)-(47).

    The time derivative of the no-slip conditions (26)-(27):
    ``J_t udot = -(Jdot u)_t``.

    Parameters
    ----------
    kin : ContactKinematics
        ``kin.J`` (3, 6) contact Jacobian, ``kin.bias`` (3,) ``Jdot u``
        plus the engine's drift-damping term, m/s^2.

    Returns
    -------
    Y : ndarray (2, 6), Z : ndarray (2, 3), R : ndarray (2,)
    """
    return kin.J[1:3], np.zeros((2, 3)), -kin.bias[1:3]


def directed_rows(mu_k: float, w):
    """Rows for a friction force ``F_t = -mu_k tau1 w`` (eqs 50-54).

    Parameters
    ----------
    mu_k : float
        Kinetic friction coefficient.
    w : array_like, shape (3,)
        Ground-frame direction factor, e.g. ``(v + eps_v v0)/(|v| + eps_v)``
        for the continuous law (eq. 5); only components 2, 3 are used.

    Returns
    -------
    Y : ndarray (2, 6), Z : ndarray (2, 3), R : ndarray (2,)
        ``Z = [[mu_k w2, 1, 0], [mu_k w3, 0, 1]]`` (eqs 51-54).
    """
    Z = np.array([[mu_k * w[1], 1.0, 0.0], [mu_k * w[2], 0.0, 1.0]])
    return np.zeros((2, 6)), Z, np.zeros(2)


def cone_margin(mu, tau) -> float:
    """``mu tau1 - sqrt(tau2^2 + tau3^2)``, N: >= 0 inside the cone, eq. (48)."""
    return mu * tau[0] - math.hypot(tau[1], tau[2])


class FrictionLaw(ABC):
    """Coulomb friction at one contact, as rows of the unified system.

    Parameters
    ----------
    mu_s : float
        Static coefficient, >= mu_k.
    mu_k : float
        Kinetic coefficient, >= 0.
    """

    #: registry / CLI name
    name: str = "law"
    #: the phase names this law uses
    phases: tuple = ()

    def __init__(self, mu_s, mu_k=None):
        mu_s = check_nonnegative("mu_s", mu_s)
        mu_k = mu_s if mu_k is None else check_nonnegative("mu_k", mu_k)
        if mu_k > mu_s:
            raise ParameterError("mu_k", mu_k, f"must be <= mu_s={mu_s:g} (mu_s >= mu_k >= 0)")
        self.mu_s = mu_s
        self.mu_k = mu_k

    # ---- the three hooks -------------------------------------------------
    @abstractmethod
    def initial_phase(self, view) -> Phase:
        """Phase at the start of a run, from the initial contact view.

        ``view`` gives the attributes of a :class:`~multifric.system.ContactView`
        (``speed``, ``v_t``, ``tau``, ``kin``) but is a lazy proxy, made on the first
        read of one (a law that never reads it costs no solve of eq. (28) at t = 0):
        read its attributes rather than testing ``isinstance(view, ContactView)``.
        """

    @abstractmethod
    def rows(self, phase: Phase, kin):
        """``(Y (2, 6), Z (2, 3), R (2,))``: the law's two rows of eq. (28)."""

    def numeric_rows(self, phase: Phase):
        """The rows of :meth:`rows` as a compiled descriptor, or ``None``.

        ``("stick",)`` for :func:`stick_rows`; ``("directed", mu, a, b, eps,
        v0)`` for :func:`directed_rows` with ``w = (a v + eps v0) / (b |v| +
        eps)`` (the continuous law is ``a = b = 1``; a fixed direction ``v0``
        is ``a = b = 0, eps = 1``; ``v/|v|`` is ``a = b = 1, eps = 0``).
        ``None`` (the default) makes the engine call :meth:`rows` from
        Python at every evaluation: correct, only slower.
        """
        return None

    def events(self, phase: Phase) -> tuple:
        """Event functions that can end ``phase`` (tuple of :class:`EventSpec`)."""
        return ()

    def on_event(self, phase: Phase, name: str, view) -> Phase:
        """New phase after event ``name`` fired (may equal ``phase``: a report)."""
        raise NotImplementedError(f"{type(self).__name__} has no event {name!r}")

    # ---- shared surface --------------------------------------------------
    def cone_mu(self, phase: Phase) -> float:
        """Friction coefficient bounding |F_t|/tau1 in ``phase`` (checked in debug mode).

        ``inf`` for a phase the law lets exceed the cone on purpose (Rolling's
        sticking, which reports cone exits; the classical law's sticking under
        ``switch_at="steps"``, tested only at output steps).
        """
        return self.mu_s if phase.sticking else self.mu_k

    @property
    def max_step_hint(self) -> float:
        """Largest solver step, s, the law needs (``simulate`` honours it); inf: none."""
        return math.inf

    def stick_speed_tol(self) -> float:
        """Largest initial slip speed (m/s) that a sticking start may project away."""
        return 1e-9

    def params(self) -> dict:
        """The law's parameters as plain numbers."""
        return {"mu_s": self.mu_s, "mu_k": self.mu_k}

    def __repr__(self):
        inner = ", ".join(f"{k}={v:g}" for k, v in self.params().items())
        return f"{type(self).__name__}({inner})"

    def __eq__(self, other):
        return type(self) is type(other) and self.params() == other.params()

    def __hash__(self):
        return hash((type(self).__name__, tuple(self.params().items())))


def check_eps(name: str, value) -> float:
    """Validate a speed threshold (m/s): finite and > 0."""
    return check_positive(name, value)
