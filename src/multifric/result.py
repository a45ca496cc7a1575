"""The :class:`Result` of a run: trajectories, forces, phases, events and cost."""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

__all__ = ["Result", "Event", "Segment"]


@dataclass(frozen=True)
class Event:
    """A located event.

    Attributes
    ----------
    t : float
        Time, s (the first instant after the crossing, within ``event_tol``).
    contact : int
        Contact index.
    from_phase, to_phase : str
        Phase before and after (equal for a report such as ``cone_exit``).
    kind : str
        The law's event name (``breakaway``, ``drop_v0``, ``stick``, ...) or
        ``contact_lost``.
    """

    t: float
    contact: int
    from_phase: str
    to_phase: str
    kind: str

    def to_dict(self):
        """The event as a JSON-ready dict: ``t`` (s), ``contact``, ``from``, ``to``, ``kind``."""
        return {"t": self.t, "contact": self.contact, "from": self.from_phase,
                "to": self.to_phase, "kind": self.kind}

    def __str__(self):
        return f"t={self.t:.9f} s contact {self.contact}: {self.from_phase} -> {self.to_phase} ({self.kind})"


@dataclass
class Segment:
    """Integration between two restarts: one set of phases, many dense pieces."""

    t0: float
    t1: float
    phases: tuple
    pieces: list = field(default_factory=list)  # (ta, tb, dense_output)


class _Deferred:
    """A :class:`Result` field that may be computed after the ``simulate`` call.

    ``simulate`` leaves the refinement of the peak cone ratio and the scene
    outputs to :meth:`Result.finish`, which runs on the first read of any such
    field (``max_cone_ratio``, ``outputs``, ``nfev``, whose count includes the
    refinement's dense-output evaluations) or of :meth:`Result.sol`,
    :meth:`Result.summary`, :meth:`Result.report`.  The values are those an
    eager computation gives; the time is ``Result.deferred_s``.
    """

    def __init__(self, default_none=False):
        self.default_none = default_none

    def __set_name__(self, owner, name):
        self.name, self.slot = name, "_" + name

    def __get__(self, obj, owner=None):
        if obj is None:
            if self.default_none:
                return None      # the dataclass default (outputs: an empty dict)
            raise AttributeError(self.name)   # a dataclass field without a default
        d = obj.__dict__
        if d.get("_deferred") is not None:
            obj.finish()
        return d[self.slot]

    def __set__(self, obj, value):
        if value is None and self.default_none:
            value = {}
        obj.__dict__[self.slot] = value


@dataclass
class Result:
    """Everything one run produced.  Arrays are sampled at ``t``.

    Attributes
    ----------
    t : ndarray (n,)
        Output times, s.
    y : ndarray (n, ny)
        States (layout in :mod:`multifric.system`).
    q123_deg : ndarray (n, nb, 3)
        Body-fixed 1-2-3 angles of eq. (8), degrees; q1 unwrapped (continuous).
    delta_deg : ndarray (n, nb)
        Wobble / inclination angle ``arccos(C11)`` of eq. (9), degrees.
    u : ndarray (n, nb, 6)
        Generalized speeds u1..u6 (rad/s, m/s).
    x_cm : ndarray (n, nb, 2)
        Horizontal position (n2, n3) of each mass centre, m.
    x_contact : ndarray (n, nc, 2)
        Horizontal position of each contact point on the plane, m.
    tau : ndarray (n, nc, 3)
        Contact force measure numbers (tau1 normal, tau2, tau3), N (eq. 22).
    phase : ndarray (n, nc) of str
        Phase of each contact.
    v_slip : ndarray (n, nc)
        Slip speed |v^{Bn}| of each contact, m/s.
    energy : ndarray (n,)
        Total mechanical energy, J.
    E_diss : ndarray (n,)
        Energy dissipated by friction since t = 0 (all contacts), J.
    events : list of Event
    status : str
        ``completed`` or why the run stopped (``contact lost``, ``singular
        system``, ``max steps``, ``nan``, ``interrupted``, ``solver failed``).
    nfev : int
        Right-hand-side evaluations (each one assembles and solves eq. 28),
        including those of finite-difference Jacobians, of the output samples'
        dense output and of the peak cone ratio's refinement (reading it
        completes the deferred work, see ``deferred_s``).
    n_event_evals : int
        Event-function evaluations (a solve each where the function needs
        forces).
    steps : int
        Accepted integration steps.
    wall_s : float
        Wall time of the whole :func:`~multifric.simulate` call, s (setup,
        integration, results, recording), without any one-time numba
        compilation (that is ``compiled_s``).
    post_s : float
        Wall time of building the output samples (``timing["results"]``), s.
    max_cone_ratio : float
        Largest ``|F_t| / (mu_s tau1)`` while sticking, refined on the dense
        output (deferred: see ``deferred_s``).
    outputs : dict
        The scene's outputs (``Scene.outputs``; deferred: see ``deferred_s``).
    deferred_s : float or None
        Wall time, s, of the derived quantities that ``simulate`` leaves until
        they are first read: the refinement of ``max_cone_ratio`` and the
        scene ``outputs`` (:meth:`finish`; triggered by reading
        ``max_cone_ratio``, ``outputs``, ``nfev``, or by :meth:`sol`,
        :meth:`summary`, :meth:`report`).  None until then; not part of
        ``wall_s`` or ``timing`` (the call), paid by the first reader.
    timing : dict
        The split of the call, s: ``setup`` (checks, packing the scene, the
        initial state), ``integration`` (the event loop), ``results`` (the
        output samples; the cone-ratio refinement and scene outputs are in
        ``deferred_s``, unless a recording needed them), ``recording`` (the
        ``.rrd`` file, 0 without one), ``compile`` (numba compiling the kernel
        during this call: a cold cache) and ``total`` (all of it, compile
        included).
    compiled_s : float
        One-time numba compile time inside this call, s (0 on a warm cache).
        A run with ``compiled_s > 0`` is not representative of the run's cost;
        ``wall_s`` excludes it.
    near_misses : list of (t, contact, event name, value)
        Places where an armed event function's samples turned toward zero and
        the refined minimum on the dense output stayed on the pre-crossing side,
        by ``value`` (the function's unit: N for cone margins, m/s for speeds).
    min_event_margin : tuple or None
        The near miss with the smallest ``value``: how close the run came to an
        event it did not fire (None if there was none).
    chatter_dwells : list of (t, contact)
        Where a contact reached the chatter bound (``integrator.CHATTER_MAX``
        switches within ``integrator.CHATTER_WINDOW`` s) and its phase was held.
    """

    scene_name: str
    law_names: list
    law_params: list
    method: str
    rtol: float
    atol: float
    t_end: float
    t: np.ndarray
    y: np.ndarray
    q123_deg: np.ndarray
    delta_deg: np.ndarray
    u: np.ndarray
    x_cm: np.ndarray
    x_contact: np.ndarray
    tau: np.ndarray
    phase: np.ndarray
    v_slip: np.ndarray
    energy: np.ndarray
    E_diss: np.ndarray
    events: list
    status: str
    message: str
    nfev: int = _Deferred()
    n_event_evals: int
    steps: int
    n_restarts: int
    wall_s: float
    post_s: float
    max_cone_ratio: float = _Deferred()
    segments: list = field(repr=False, default_factory=list)
    system: object = field(repr=False, default=None)
    outputs: dict = _Deferred(default_none=True)
    scene_params: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)
    compiled_s: float = 0.0
    near_misses: list = field(repr=False, default_factory=list)
    min_event_margin: object = None
    chatter_dwells: list = field(repr=False, default_factory=list)
    deferred_s: Optional[float] = None

    def _defer(self, work):
        """Leave ``work(result)`` to :meth:`finish` (after any work deferred before)."""
        prev = self.__dict__.get("_deferred")
        if prev is None:
            self.__dict__["_deferred"] = work
        else:
            def both(r):
                prev(r)
                work(r)
            self.__dict__["_deferred"] = both

    def __getstate__(self):
        # pickling or copying a Result carries the finished values, not the closure
        self.finish()
        return self.__dict__

    def finish(self):
        """Compute the deferred derived quantities now (``max_cone_ratio``, the scene
        ``outputs`` and their rhs evaluations in ``nfev``); their time is
        ``deferred_s``.  Runs once; later calls do nothing."""
        work = self.__dict__.get("_deferred")
        if work is None:
            return self
        self.__dict__["_deferred"] = None
        t0 = time.perf_counter()
        work(self)
        self.deferred_s = time.perf_counter() - t0
        return self

    @property
    def waited_s(self):
        """Wall time (s) a user who reads the outputs waits for: ``wall_s`` (the whole
        ``simulate`` call) plus ``deferred_s`` (the cone peak and scene outputs computed
        on first read).  Finishes the deferred work if it has not run yet."""
        self.finish()
        return self.wall_s + (self.deferred_s or 0.0)

    # ---- single-body conveniences ----------------------------------------
    @property
    def q1_deg(self):
        """q1 of body 0 (degrees, unwrapped)."""
        return self.q123_deg[:, 0, 0]

    @property
    def q2_deg(self):
        return self.q123_deg[:, 0, 1]

    @property
    def q3_deg(self):
        return self.q123_deg[:, 0, 2]

    @property
    def t_final(self) -> float:
        return float(self.t[-1])

    @property
    def n_events(self) -> int:
        return len(self.events)

    def sol(self, t):
        """Dense state at time(s) ``t`` (s) from the integrator's interpolants.

        Returns ndarray (ny,) for scalar t, (ny, m) for an array, ``ny = 12 nb + nc``:
        body ``i`` owns ``y[12 i : 12 i + 12]`` - quaternion (w, x, y, z) ``0..3``,
        u1..u3 (rad/s, body frame) ``4..6``, u4..u6 (m/s, ground frame, n1 up)
        ``7..9``, the mass centre's x2, x3 (m) ``10..11`` - then the energy dissipated
        at each contact, J (:mod:`multifric.system`; ``Result.state_names`` labels them).

        Raises
        ------
        ParameterError
            If a time is NaN or outside the run's span ``[t[0], t_final]`` (the
            interpolants do not extrapolate: a polynomial past its step is not the motion).
        """
        from .errors import ParameterError
        ta = np.asarray(t, dtype=float)
        t0, t1 = float(self.t[0]), self.t_final
        bad = ~((ta >= t0) & (ta <= t1))        # NaN fails both comparisons
        if np.any(bad):
            v = float(ta) if ta.ndim == 0 else float(ta[bad].ravel()[0])
            raise ParameterError("t", v, f"must lie within the run's span [{t0:g}, {t1:g}] s")
        self.finish()   # before any dense evaluation: nfev counts as if eager
        if np.ndim(t) == 0:
            tt = float(t)
            dense = self._piece(tt)
            one = getattr(dense, "_one", None)   # multifric.fastsolve._MacroDense
            return one(tt) if one is not None else np.array(dense(tt), dtype=float)
        ts = np.atleast_1d(np.asarray(t, float)).ravel()
        order = np.argsort(ts, kind="stable")
        from ._batch import dense_states
        Y, _ = dense_states(self.segments, ts[order])   # batched, in time order
        out = np.empty((self.y.shape[1], ts.size))
        out[:, order] = Y.T
        return out[:, 0] if np.ndim(t) == 0 else out

    @property
    def state_names(self) -> list:
        """Labels of :meth:`sol`'s entries, e.g. ``"ball.u5 (m/s)"``, ``"E_diss[ball] (J)"``."""
        names = []
        sysm = self.system
        nb = self.q123_deg.shape[1]
        bodies = ([pl.name for pl in sysm.scene.placements] if sysm is not None
                  else [f"body{i}" for i in range(nb)])
        for b in bodies:
            names += [f"{b}.q{c}" for c in "wxyz"]
            names += [f"{b}.u{i} (rad/s)" for i in (1, 2, 3)]
            names += [f"{b}.u{i} (m/s)" for i in (4, 5, 6)]
            names += [f"{b}.x2 (m)", f"{b}.x3 (m)"]
        ny = self.y.shape[1]
        cb = list(sysm.contact_body) if sysm is not None else list(range(ny - len(names)))
        names += [f"E_diss[{bodies[b]} contact] (J)" for b in cb]
        return names

    def phases_at(self, t):
        """Phases (tuple of Phase) in force at time t."""
        return self._segment(t).phases

    def _segment(self, t):
        for seg in self.segments:
            if t < seg.t1:
                return seg
        return self.segments[-1]

    def _piece(self, t):
        return self._piece_in(self._segment(t), t)

    def _piece_in(self, seg, t):
        """The dense interpolant of segment ``seg`` covering time t."""
        for pc in seg.pieces:
            if t <= pc[1]:
                return pc[2]
        return seg.pieces[-1][2]

    # ---- reporting --------------------------------------------------------
    @property
    def energy_drift(self) -> float:
        """max |E(t) + E_diss(t) - E(0)| / |E(0)| over the samples."""
        e = self.energy + self.E_diss
        return float(np.max(np.abs(e - e[0])) / max(abs(e[0]), 1e-300))

    def summary(self) -> dict:
        """A JSON-ready summary (the CLI's ``--json`` content)."""
        self.finish()
        q = self.q123_deg[-1, 0]
        d = {
            "scene": self.scene_name,
            "law": self.law_names[0] if len(self.law_names) == 1 else self.law_names,
            "parameters": {**self.scene_params, **(self.law_params[0] if self.law_params else {})},
            "method": self.method,
            "rtol": self.rtol,
            "atol": self.atol,
            "t_end": self.t_end,
            "t_final": self.t_final,
            "q1_deg": float(q[0]),
            "q2_deg": float(q[1]),
            "q3_deg": float(q[2]),
            "delta_deg": float(self.delta_deg[-1, 0]),
            "u": self.u[-1, 0].tolist(),
            "events": [e.to_dict() for e in self.events],
            "status": self.status,
            "message": self.message,
            "nfev": self.nfev,
            "n_event_evals": self.n_event_evals,
            "steps": self.steps,
            "n_events": self.n_events,
            "wall_s": self.wall_s,
            "timing": dict(self.timing),
            "deferred_s": self.deferred_s,
            "compiled_s": self.compiled_s,
            "energy_initial": float(self.energy[0]),
            "energy_final": float(self.energy[-1]),
            "energy_dissipated": float(self.E_diss[-1]),
            "max_cone_ratio": self.max_cone_ratio,
            "near_misses": len(self.near_misses),
            "min_event_margin": (None if self.min_event_margin is None
                                 else _jsonable(list(self.min_event_margin))),
            "chatter_dwells": len(self.chatter_dwells),
            "outputs": _jsonable(self.outputs),
        }
        return d

    def to_json(self, path=None, **kw) -> str:
        """:meth:`summary` as JSON text; written atomically to ``path`` when given.

        Parameters
        ----------
        path : str or path-like, optional
            File to write (replaced whole: a failed write leaves no partial file).
        **kw
            Passed to :func:`json.dumps` (``indent=2`` is set).

        Returns
        -------
        str
            The JSON text.
        """
        s = json.dumps(self.summary(), indent=2, **kw)
        if path is not None:
            from .io import atomic_write_text
            atomic_write_text(path, s + "\n")
        return s

    def __repr__(self):
        nb = self.q123_deg.shape[1]
        if nb == 1:
            ang = (f"q1={self.q123_deg[-1, 0, 0]:.6g} deg "
                   f"delta={self.delta_deg[-1, 0]:.6g} deg")
        else:   # every body's, in scene order
            ang = ("q1=[" + ", ".join(f"{v:.6g}" for v in self.q123_deg[-1, :, 0]) + "] deg "
                   "delta=[" + ", ".join(f"{v:.6g}" for v in self.delta_deg[-1, :]) + "] deg")
        return (f"<Result {self.scene_name} law={','.join(self.law_names)} status={self.status!r} "
                f"t={self.t_final:g} s {ang} "
                f"events={self.n_events} nfev={self.nfev} steps={self.steps} wall={self.wall_s:.3g} s>")

    def report(self) -> str:
        """A readable multi-line summary."""
        s = self.summary()
        lines = [
            f"scene       {s['scene']}   law {s['law']}   method {s['method']} rtol={s['rtol']:g} atol={s['atol']:g}",
            f"status      {s['status']}" + (f" ({s['message']})" if s['message'] else ""),
            f"t           {s['t_final']:.6g} / {s['t_end']:g} s",
            f"q1 q2 q3    {s['q1_deg']:.6f}  {s['q2_deg']:.6f}  {s['q3_deg']:.6f} deg",
            f"delta       {s['delta_deg']:.6f} deg",
            f"u           {np.array2string(np.array(s['u']), precision=6)}",
            f"energy      {s['energy_initial']:.12g} -> {s['energy_final']:.12g} J "
            f"(dissipated {s['energy_dissipated']:.6g} J, drift {self.energy_drift:.2e})",
            (f"cone        max |F_t|/(mu_s tau1) while sticking = {self.max_cone_ratio:.6g}"
             if any(getattr(ph, "name", None) == "stick" for seg in self.segments
                    for ph in seg.phases)
             else "cone        never sticking (no stick phase: no cone ratio)"),
            f"cost        nfev={s['nfev']} steps={s['steps']} events={s['n_events']} "
            f"event evals={s['n_event_evals']} wall={s['wall_s']:.4f} s",
        ]
        tm = self.timing
        if "total" in tm:
            lines.append(f"time        setup {tm['setup']:.4f} + integration {tm['integration']:.4f} "
                         f"+ results {tm['results']:.4f} + recording {tm['recording']:.4f} s"
                         + (f" (+ {tm['compile']:.1f} s one-time numba compile, not the run's "
                            f"cost)" if tm.get("compile", 0.0) > 0 else "")
                         + (f"; after the call {self.deferred_s:.4f} s cone peak and scene "
                            f"outputs" if self.deferred_s else ""))
        for k, v in self.outputs.items():
            lines.append(f"{k:<11} {v}")
        if self.events:
            lines.append("events:")
            shown = self.events if len(self.events) <= 20 else self.events[:10] + self.events[-10:]
            for e in shown:
                lines.append(f"  {e}")
            if len(self.events) > 20:
                lines.append(f"  ... {len(self.events) - 20} more")
        return "\n".join(lines)


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
