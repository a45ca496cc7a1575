"""The outcome of a contact-scene run: per-contact histories, named events, cost, energy."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from .world import BODY_STATES

__all__ = ["ContactEvent", "ContactResult"]


#: every kind of ContactEvent the engine logs (:meth:`ContactResult.events_of`)
EVENT_KINDS = ("lift-off", "touch-down", "impact", "tangential impact", "rest", "stick",
               "slip", "hand-over", "roll-stick", "roll-slip", "spin-stick", "spin-slip")


@dataclass
class ContactEvent:
    """A named event: ``kind`` in lift-off, touch-down, impact, stick, slip.

    ``contact`` is the pair's name ``body/part@plane``; ``info`` holds the
    event's numbers (tau at the event, impulse and energy lost at an impact).
    """

    t: float
    kind: str
    contact: str
    body: str
    surface: str
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        self.t = float(self.t)          # a plain float (reprs showed np.float64(...))

    def to_dict(self):
        """The event as a JSON-ready dict: ``t`` (s), ``kind``, ``contact``, ``body``,
        ``surface`` and the entries of ``info``."""
        return {"t": self.t, "kind": self.kind, "contact": self.contact, "body": self.body,
                "surface": self.surface, **{k: v for k, v in self.info.items()}}


class ContactResult:
    """Histories sampled at every accepted step (and both sides of every event).

    Attributes
    ----------
    t : ndarray (N,)                     s
    y : ndarray (N, 13 nb + 1)           states (layout in :mod:`contact.world`)
    gap : ndarray (N, nc)                m, per candidate pair
    tau : ndarray (N, nc, 3)             N, (tau1, tau_t1, tau_t2) on (n, t1, t2); 0 when open
    phase : ndarray (N, nc) of str       "open" | "stick" | "slip"
    closed : ndarray (N, nc) bool
    slip_speed : ndarray (N, nc)         m/s, |v_t| of the contact point (nan when open)
    torque : ndarray (N, nc, 3)          N m, world couple of the rolling-resistance, spin and
                                         Contensou torques at each contact (issue 11; 0 if none)
    E, E_diss : ndarray (N,)             J: mechanical energy and energy dissipated
    bb_pairs : list of str               body pairs' names ``A/part~B/part`` (issue 10)
    bb_tau : ndarray (N, nbb, 3)         N, body pairs' forces on body A, on the pair's own
                                         (n, t1, t2): n from B to A, t1, t2 from
                                         ``geometry.tangent_basis(n)``; 0 when open
    bb_phase : ndarray (N, nbb) of str   "open" | "stick" | "slip"
    contacts : list of str               plane contacts' names ``body/part@plane`` (the
                                         columns of gap, tau, phase; :meth:`k`)
    scene : ContactScene                 the scene run (outputs: ``scene.outputs(res)``)
    events : list of ContactEvent        kinds: lift-off, touch-down, impact, tangential
                                         impact, rest, stick, slip, hand-over, and the
                                         rolling / spin elements' roll-*, spin-* (issue 11)
    nfev, steps, n_events : int          RHS evaluations, accepted steps, events
    wall_s : float                       s, the whole ``simulate`` call: the event loop, the
                                         output samples (a force solve each, not in
                                         ``nfev``) and the recording
    timing : dict                        s: ``integration`` (the event loop, from the
                                         checks on), ``results``, ``recording``, ``total``
    status, message : str                how it ended ("completed", ...) and why
    t_final : float                      s, the last time reached
    """

    def __init__(self, scene):
        self.scene = scene
        self.timing = {}
        self.contacts = [p.name for p in scene.pairs]
        self.events: list[ContactEvent] = []
        self._segs = []

    def _add_segment(self, t, y, model, dense):
        self._segs.append((np.array(t), np.array(y).T.copy(), model.phase.copy(),
                           model.dref.copy(), dense,
                           (model.tphase.copy(), model.tdir.copy(), model.tsign.copy(),
                            model.tnear.copy())))

    def _finish(self, status, message, nfev, steps, wall, t_final):
        from .engine import _Model, energy
        from .system import PHASE_NAMES, OPEN
        from .world import ContactScene  # noqa: F401
        self.status, self.message = status, message
        self.nfev, self.steps, self.wall_s = int(nfev), int(steps), float(wall)
        self.n_events = len(self.events)
        sc = self.scene
        nc = len(sc.pairs)
        ts, ys, gaps, taus, phs, sls, Es = [], [], [], [], [], [], []
        tqs = []        # issue 11: world couple at each contact (rolling, spin, Contensou)
        m = _Model(sc, None)
        self._dense = []
        for t, Y, phase, dref, dense, tqst in self._segs:
            m.phase, m.dref = phase, dref
            m.tphase, m.tdir, m.tsign, m.tnear = tqst
            self._dense.append((t[0], t[-1], dense, phase, dref))
            for ti, yi in zip(t, Y):
                gap = np.zeros(nc)
                tau = np.zeros((nc, 3))
                sl = np.full(nc, np.nan)
                tq = np.zeros((nc, 3))
                for b in range(sc.nb):
                    bk, cks, sol = m.solve(b, yi, want_margin=True, all_pairs=True)
                    for k in m.body_pairs[b]:
                        gap[k] = cks[k].gap
                        if phase[k] != OPEN:
                            tau[k] = sol.tau[k]
                            sl[k] = float(np.linalg.norm(cks[k].vt))
                            if sol.T and k in sol.T:
                                tq[k] = sol.T[k]
                ts.append(ti)
                ys.append(yi)
                gaps.append(gap)
                taus.append(tau)
                sls.append(sl)
                tqs.append(tq)
                phs.append([PHASE_NAMES[int(p)] for p in phase[:nc]])
                Es.append(energy(sc, yi))
        self.t = np.array(ts, float)
        # (n samples, 13 nb + 1) even with none (a run stopped at its start event)
        self.y = np.array(ys, float).reshape(len(ts), BODY_STATES * sc.nb + 1)
        # (n samples, nc contacts) even with no contacts (reshape(-1, 0) is ambiguous)
        self.gap = np.array(gaps, float).reshape(len(ts), nc)
        self.tau = np.array(taus, float).reshape(len(ts), nc, 3)
        self.phase = np.array(phs, dtype=object).reshape(len(ts), nc)
        self.closed = self.phase != "open"
        self.slip_speed = np.array(sls, float).reshape(len(ts), nc)
        self.torque = np.array(tqs, float).reshape(len(ts), nc, 3)
        self.E = np.array(Es, float)
        self.E_diss = self.y[:, -1]
        self.t_final = float(t_final) if not self.t.size else float(self.t[-1])
        # issue 10: body pairs' forces (N, on (n, t1, t2), on body A) and phases per sample
        from .island import bb_history
        self.bb_tau, self.bb_phase = bb_history(sc, self._segs)
        self.bb_pairs = [p.name for p in getattr(sc, "body_pairs", ())]
        self._segs = None

    # ---- convenience -----------------------------------------------------
    def sol(self, t: float) -> np.ndarray:
        """State at time t (s) from the segments' dense output (the later segment at an event).

        Raises
        ------
        ParameterError
            If ``t`` is NaN or outside the run's span (as ``multifric.Result.sol``).
        """
        for t0, t1, dense, _, _ in reversed(self._dense):
            if t0 <= t <= t1 and dense is not None:
                return dense(t)
        from ..errors import ParameterError
        t0 = float(self.t[0]) if self.t.size else 0.0
        raise ParameterError("t", t, f"must lie within the run's span [{t0:g}, "
                             f"{self.t_final:g}] s")

    def body_state(self, body: int | str = 0):
        """(x (N,3), q (N,4), v (N,3), omega_B (N,3)) of one body."""
        names = [b.name for b in self.scene.bodies]
        from ..errors import ParameterError
        if isinstance(body, str):
            if body not in names:
                raise ParameterError("body", body, "no such body; bodies: " + ", ".join(names))
            body = names.index(body)
        if not (isinstance(body, (int, np.integer)) and 0 <= body < len(names)):
            raise ParameterError("body", body, f"must be a body name or an index in "
                                               f"[0, {len(names) - 1}]")
        o = BODY_STATES * body
        Y = self.y
        return Y[:, o:o + 3], Y[:, o + 3:o + 7], Y[:, o + 7:o + 10], Y[:, o + 10:o + 13]

    def k(self, contact: str) -> int:
        """Index of a contact by its name ``body/part@plane``."""
        if contact not in self.contacts:
            from ..errors import ParameterError
            raise ParameterError("contact", contact,
                                 "no such contact; contacts: " + ", ".join(self.contacts))
        return self.contacts.index(contact)

    def events_of(self, kind: str, contact: str = None):
        """The events of one ``kind`` (one of :data:`EVENT_KINDS`), in time order; only
        those of ``contact`` (``body/part@plane`` or a body pair's name) when given.

        A kind or contact that cannot occur (a typo) raises ParameterError instead of
        returning ``[]``."""
        if kind not in EVENT_KINDS:
            from ..errors import ParameterError
            raise ParameterError("kind", kind, "no such event kind; kinds: "
                                 + ", ".join(EVENT_KINDS))
        if contact is not None and contact not in self.contacts + list(
                getattr(self, "bb_pairs", None) or []):
            from ..errors import ParameterError
            raise ParameterError("contact", contact, "no such contact; contacts: "
                                 + ", ".join(self.contacts + list(self.bb_pairs or [])))
        return [e for e in self.events if e.kind == kind and (contact is None or e.contact == contact)]

    @property
    def energy(self) -> np.ndarray:
        """``E`` (J, per sample) under the paper engine's name (``Result.energy``)."""
        return self.E

    @property
    def energy_drift(self) -> float:
        """max |E + E_diss - (E + E_diss)(0)| / max(|E(0)|, max |E|, max kinetic energy), -."""
        tot = self.E + self.E_diss
        if not tot.size:        # no samples: a run stopped at its start event
            return 0.0
        # the largest kinetic energy too: a body falling from the origin has E = 0 throughout
        # (potential and kinetic cancel), and a drift relative to |E| alone would be round-off
        # over round-off
        ke = 0.0
        for b, body in enumerate(self.scene.bodies):
            o = BODY_STATES * b
            v, w = self.y[:, o + 7:o + 10], self.y[:, o + 10:o + 13]
            ke = ke + (0.5 * body.mass * np.einsum("ij,ij->i", v, v)
                       + 0.5 * np.einsum("ij,jk,ik->i", w, body.inertia, w))
        ref = max(abs(self.E[0]), float(np.max(np.abs(self.E))), float(np.max(ke)), 1e-300)
        return float(np.max(np.abs(tot - tot[0])) / ref)

    def summary(self) -> dict:
        """The run's figures as a JSON-ready dict: status, message, ``t_final`` (s), cost
        (``nfev``, ``steps``, ``n_events``, ``wall_s`` in s), ``energy_drift`` (relative),
        ``E_diss`` (J, friction's and impacts' dissipated work at the end) and the events."""
        return {"scene": self.scene.name, "status": self.status, "message": self.message,
                "t_final": self.t_final, "nfev": self.nfev, "steps": self.steps,
                "n_events": self.n_events, "wall_s": self.wall_s,
                "timing": dict(self.timing),
                "energy_drift": self.energy_drift,
                "E_diss": float(self.E_diss[-1]) if self.E_diss.size else 0.0,
                "events": [e.to_dict() for e in self.events]}

    def report(self) -> str:
        """A readable multi-line report: status, cost, energy balance, the first 40 events."""
        lines = [f"{self.scene.name}: {self.status} at t = {self.t_final:.6g} s"
                 + (f" ({self.message})" if self.message else ""),
                 f"  cost: nfev {self.nfev:,}  steps {self.steps:,}  events {self.n_events}  "
                 f"wall {self.wall_s:.3f} s",
                 (f"  energy: E + E_diss drift {self.energy_drift:.2e} (relative), "
                  f"E_diss {self.E_diss[-1]:.6g} J" if self.t.size
                  else "  no samples: the run stopped at its start")]
        for e in self.events[:40]:
            lines.append(f"  t = {e.t:.9f} s  {e.kind:<10} {e.contact}")
        if len(self.events) > 40:
            lines.append(f"  ... {len(self.events) - 40} more events")
        return "\n".join(lines)

    def to_json(self, path=None) -> str:
        """:meth:`summary` as JSON text; written atomically to ``path`` when given
        (replaced whole: a failed write leaves no partial file)."""
        s = json.dumps(self.summary(), indent=1, default=float)
        if path is not None:
            from ..io import atomic_write_text
            atomic_write_text(path, s + "\n")
        return s

    def __repr__(self):
        return (f"<ContactResult {self.scene.name!r} status={self.status!r} t={self.t_final:.6g} s "
                f"events={self.n_events} nfev={self.nfev} steps={self.steps} "
                f"wall={self.wall_s:.3g} s>")
