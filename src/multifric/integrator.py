"""Event-driven integration of the unified system.

Each phase of every contact is integrated with one of scipy's adaptive
solvers (explicit DOP853 / RK45 / RK23, or stiff Radau / BDF / LSODA) driven
step by step.  After each accepted step every armed event function of every
contact is evaluated at the step's end and at ``event_substeps - 1``
interior points of the dense output (so a pair of roots inside one step --
a sign change and back -- is not missed).  The first crossing is located by
bisection on the dense output to ``event_tol`` seconds, the laws switch,
and the integration restarts from the state just past the crossing: the
paper's "integration boundary", here at the located event and not at the
next output step.  Three samples of an armed event function that turn toward
zero without changing sign (a possible shallow crossing and back between
samples) are refined by a bounded minimisation on the dense output, and the
closest misses are reported (``Result.near_misses``).  A contact switches at
most ``CHATTER_MAX`` times within ``CHATTER_WINDOW`` seconds (then it dwells in
its non-sticking phase for that long).

An event function is *armed* only once it has been seen strictly on the
side before its crossing (negative for direction +1, positive for -1).  A
function that sits at or past zero right after a restart -- the repeated
root that trips up generic event handling -- therefore cannot fire again
until it has really come back, so events are never duplicated.
"""

from __future__ import annotations

import math
import numbers
import os
import sys
import time
import warnings
from collections.abc import Mapping

import numpy as np
from numba import njit

from .errors import (ParameterError, SimulationError, check_finite, check_nonnegative,
                     check_positive, check_rtol)
from .laws.base import Phase
from .result import Event, Result, Segment
from .rotation import euler123_from_C, quat_to_C
from . import _aot, _batch
from ._compile import WATCH as _COMPILE_WATCH
from .fastsolve import CompiledDOP853, _guarded, turn_toward_zero
from .stiff import CompiledRadau
from .system import BODY_STATES, UnifiedSystem
from .scene import Scene

__all__ = ["simulate", "METHODS"]

#: the explicit methods, whose step size a stiff problem limits by stability
_EXPLICIT = ("DOP853", "RK45", "RK23", "DOP853c")


class _Methods(Mapping):
    """:data:`METHODS`: name -> solver class.  scipy's classes (and the guarded ones
    built on them) are imported on first look-up, so a run of the compiled solvers
    does not import ``scipy.integrate`` (~0.5 s of start-up, issue 13)."""

    _NAMES = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA", "DOP853c", "LSODAc",
              "Radauc", "BDFc", "Radau5c")

    def __init__(self):
        self._cls = {"DOP853c": CompiledDOP853, "Radau5c": CompiledRadau}

    def __getitem__(self, name):
        if name not in self._cls:
            if name not in self._NAMES:
                raise KeyError(name)
            import scipy.integrate
            if name.endswith("c"):      # LSODAc, Radauc, BDFc: scipy's, event-guarded
                self._cls[name] = _guarded(getattr(scipy.integrate, name[:-1]))
            else:
                self._cls[name] = getattr(scipy.integrate, name)
        return self._cls[name]

    def __iter__(self):
        return iter(self._NAMES)

    def __len__(self):
        return len(self._NAMES)


METHODS = _Methods()

_STATUS_OK = "completed"

#: Chatter bound (issue 15): a contact switches phase at most CHATTER_MAX times within
#: any CHATTER_WINDOW seconds.  The switch that reaches the bound starts a dwell: the
#: contact's law events stay disarmed for CHATTER_WINDOW s (its contact-lost event
#: stays armed) and it keeps a non-sticking phase -- a switch into sticking that would
#: reach the bound is not made.  For a force grazing the static cone just after a
#: breakaway that is Coulomb's answer: with mu_k <= mu_s a contact that has started to
#: slip stays slipping while the required force is at the cone (no friction above
#: mu_s tau1 is ever applied).
CHATTER_MAX = 8
CHATTER_WINDOW = 1e-6


def _debug_default() -> bool:
    return os.environ.get("MULTIFRIC_DEBUG", "0") not in ("", "0", "false", "no")


class _ContactLost:
    """Built-in event of every contact: the normal force tau1 falls through 0."""

    name = "contact_lost"
    direction = -1
    numeric = ("tau1",)  # compiled form (multifric.fastsolve)

    @staticmethod
    def fn(view):
        return view.tau[0]


#: eps_v (m/s) at and below which the continuous law goes to scipy's BDF under "auto":
#: the compiled Radau IIA's Newton iteration does not get past the law's kink at v = 0
#: (width eps_v) there - the sphere at eps_v = 1e-8 and 1e-9 ended "max steps" at t* after
#: 7.9 million RHS, the rattleback at 1e-9 at t = 1.3e-4 s - while BDF completes (the
#: sphere in 1,775 / 2,739 RHS, the rattleback in 1.67 million); at 1e-7 Radau5c completes
#: (37,483 RHS, 0.17 s; BDF 1,604 RHS, 0.21 s in the same run) and keeps it
#: (``benchmarks/stiff_and_rocking_checks.py``)
AUTO_BDF_EPS_V = 1e-8
#: eps_v (m/s) below which the two-phase law goes to Radau5c under "auto": below the
#: default atol (1e-10) the slip's last ~eps_v of speed is not resolved and the compiled
#: DOP853 stalled at the sphere's slip-to-roll instant at eps_v = 1e-12 (43 million RHS,
#: "max steps"); Radau5c: 3,222 RHS, t* to 4.6e-10 %.  (The rattleback was fine either
#: way: 50,231 RHS DOP853c, 446,227 Radau5c.)  The paper's tables use eps_v >= 1e-7
AUTO_RADAU_TWO_PHASE_EPS_V = 1e-11


def choose_method(scene, method: str) -> str:
    """Resolve ``method="auto"``: the compiled Radau IIA (``"Radau5c"``,
    :mod:`multifric.stiff`) when a contact uses the continuous law with a small eps_v
    (stiff), scipy's ``"BDF"`` when that eps_v is at most :data:`AUTO_BDF_EPS_V`,
    Radau5c for the two-phase law below :data:`AUTO_RADAU_TWO_PHASE_EPS_V`, and the
    compiled DOP853 (``"DOP853c"``, :mod:`multifric.fastsolve`) otherwise."""
    if method != "auto":
        return method
    out = "DOP853c"
    for pl in scene.placements:
        if pl.law.name == "continuous" and pl.law.eps_v <= AUTO_BDF_EPS_V:
            return "BDF"
        if pl.law.name == "continuous" and pl.law.eps_v < 1e-3:
            # measured (eps_v = 1e-5 rattleback, equal q1 error ~1e-4 deg): 0.39 s
            # Radau5c at 1e-6 vs 2.1 s LSODAc at 1e-8 (scipy Radau: 15 s)
            out = "Radau5c"
        elif pl.law.name == "two-phase" and pl.law.eps_v < AUTO_RADAU_TWO_PHASE_EPS_V:
            out = "Radau5c"
    return out


def simulate(scene, t_end, *, rtol=1e-9, atol=1e-9, method="auto", t_eval=None,
             output_rate=200.0, max_step=math.inf, max_steps=2_000_000, event_tol=1e-12,
             event_substeps=4, project=False, check=None, progress=False, record=None,
             record_rate=240.0, beta=10.0, formulation="reduced") -> Result:
    """Integrate ``scene`` from t = 0 to ``t_end``.

    Parameters
    ----------
    scene : Scene
    t_end : float
        Final time, s, > 0.
    rtol, atol : float
        Solver tolerances: rtol in [2.2e-14, 0.1] (``errors.RTOL_RANGE``), atol > 0.
        atol applies to every state: quaternion
        (1), speeds (rad/s, m/s), positions (m) and dissipated energy (J).
    method : str
        ``"auto"`` (see :func:`choose_method`: the compiled ``"DOP853c"``, or
        ``"Radau5c"`` for the stiff continuous law); the compiled loops by name
        (``"DOP853c"``, ``"Radau5c"``); scipy's solvers guarded by the compiled
        event watch (``"LSODAc"``, ``"Radauc"``, ``"BDFc"``); or scipy's own:
        ``"DOP853"``, ``"RK45"``, ``"RK23"``, ``"Radau"``, ``"BDF"``, ``"LSODA"``
        (``multifric.METHODS`` lists them all).
    t_eval : array_like, optional
        Output times, s (within [0, t_end]).  Default: ``output_rate`` Hz.
    output_rate : float
        Output samples per second when ``t_eval`` is not given.
    max_step : float
        Largest step, s.
    max_steps : int
        Guard: the run stops with status ``"max steps"`` after this many steps.
    event_tol : float
        Width, s, to which each event time is bracketed.
    event_substeps : int
        Points per step at which event functions are sampled (>= 1).
    project : bool
        Project an initial state that violates the normal constraint (25) or,
        for a sticking start, the rolling constraints (26)-(27), instead of
        raising.
    check : bool, optional
        Debug checks at every output sample (no NaN, events in time order,
        friction inside the cone of its phase).  Default: the environment
        variable ``MULTIFRIC_DEBUG`` (the test suite sets it).  The chatter
        bound (:data:`CHATTER_MAX` switches within :data:`CHATTER_WINDOW` s)
        is checked whenever ``MULTIFRIC_DEBUG`` is set, even with
        ``check=False``, so no run in the suite escapes it.
    progress : bool
        Print progress lines to stderr about every 2 s of wall time.
    record : str or path, optional
        Write a rerun ``.rrd`` recording of the result there
        (see :mod:`multifric.recording`), sampled at ``record_rate`` Hz.
    beta : float
        Constraint drift damping, 1/s (see :class:`UnifiedSystem`).
    formulation : {"reduced", "unified"}
        Linear algebra per evaluation (see :class:`UnifiedSystem`): the Sec. VI
        reductions (default) or the full system (28).  Same results to round-off.

    Returns
    -------
    Result
        Also ``near_misses``: list of ``(t, contact, event name, value)``, each
        a place where an armed event function's samples turned toward zero and
        the refined minimum stayed on the pre-crossing side by ``value`` (in the
        function's unit: N for cone margins, m/s for speeds); and
        ``min_event_margin``, the one of those with the smallest value (None if
        none): how close the run came to an event it did not fire; and
        ``chatter_dwells``: ``(t, contact)`` where the chatter bound
        (:data:`CHATTER_MAX` switches within :data:`CHATTER_WINDOW` s) was
        reached and the contact's phase was held for CHATTER_WINDOW s.
    """
    call0 = time.perf_counter()
    compile0 = _COMPILE_WATCH.elapsed()
    if not isinstance(scene, Scene):    # the contact engine's scenes have their own
        raise ParameterError("scene", type(scene).__name__, "must be a multifric.Scene" + (
            " (a multifric.contact.ContactScene runs with multifric.contact.simulate)"
            if type(scene).__name__ == "ContactScene" else f", not {type(scene).__name__}"))
    t_end = check_positive("t_end", t_end)
    rtol = check_rtol("rtol", rtol)
    atol = check_positive("atol", atol)
    if record is not None:   # before the run: a mistyped path must not cost the run
        from .io import check_output_file, check_record_rate
        check_output_file(record, "record", suffix=".rrd")
        record_rate = check_record_rate(record_rate, t_end)
    if not scene.placements:
        raise ParameterError("scene", scene.name, "has no bodies: call scene.add(...) first")
    method = choose_method(scene, method)
    if method not in METHODS:
        raise ParameterError("method", method, f"must be one of {sorted(METHODS) + ['auto']}")
    max_step = float(max_step)
    if not max_step > 0:
        raise ParameterError("max_step", max_step, "must be > 0")
    for pl in scene.placements:  # a law may need a step cap (e.g. output-step switching)
        max_step = min(max_step, float(getattr(pl.law, "max_step_hint", math.inf)))
    for nm, v in (("max_steps", max_steps), ("event_substeps", event_substeps)):
        # an integer (2.5 was taken as 2; the contact engine refused it already)
        if not (isinstance(v, numbers.Integral) and not isinstance(v, bool) and v >= 1):
            raise ParameterError(nm, v, "must be an integer >= 1")
    event_tol = check_positive("event_tol", event_tol)
    if t_eval is not None:
        t_eval = check_finite("t_eval", t_eval).ravel()
        if t_eval.size == 0 or np.any(np.diff(t_eval) < 0) or t_eval[0] < 0 or t_eval[-1] > t_end:
            raise ParameterError("t_eval", t_eval, f"must be sorted and within [0, t_end={t_end:g}]")
    else:
        output_rate = check_positive("output_rate", output_rate)
    beta = check_nonnegative("beta", beta)
    debug = _debug_default()
    if check is None:
        check = debug

    system = UnifiedSystem(scene, beta=beta, formulation=formulation)
    y0, phases, E0_extra = _initial_state(scene, system, project)
    engine = _Engine(system, method, rtol, atol, max_step, int(max_steps), event_tol,
                     int(event_substeps), progress)
    setup_s = time.perf_counter() - call0
    engine.run(y0, phases, t_end)
    post0 = time.perf_counter()
    res = _build_result(scene, system, engine, t_end, t_eval, output_rate, method, rtol, atol,
                        E0_extra, check)
    # events that came close without firing (refined turns toward zero, Engine._scan)
    res.near_misses = list(engine.near_misses)
    res.min_event_margin = min(engine.near_misses, key=lambda r: r[3], default=None)
    res.chatter_dwells = list(engine.dwells)
    if check or debug:
        _check_chatter(res)
    if scene.outputs is not None and len(res.t) > 1:
        res._defer(lambda r: setattr(r, "outputs", scene.outputs(r)))
    if record is not None:   # the recording reads them: computed in the call
        res.finish()
        res.deferred_s = 0.0
    res.post_s = time.perf_counter() - post0
    _set_timing(res, call0, compile0, setup_s, engine.wall_s, res.post_s, 0.0)
    if record is not None:
        from .recording import record_result
        rec0 = time.perf_counter()
        record_result(res, record, rate=record_rate)
        _set_timing(res, call0, compile0, setup_s, engine.wall_s, res.post_s,
                    time.perf_counter() - rec0)
    return res


def _set_timing(res, call0, compile0, setup_s, integration_s, results_s, recording_s):
    """Fill ``res.timing``, ``res.compiled_s`` and ``res.wall_s`` (the whole call, s,
    without the one-time numba compile time, which is reported in ``compiled_s``)."""
    total = time.perf_counter() - call0
    compiled = _COMPILE_WATCH.elapsed() - compile0
    res.timing = {"setup": setup_s, "integration": integration_s, "results": results_s,
                  "recording": recording_s, "compile": compiled, "total": total}
    res.compiled_s = compiled
    res.wall_s = max(total - compiled, 0.0)


# ---------------------------------------------------------------------------
def _initial_state(scene, system, project):
    """Validate the initial state against the constraints; choose the phases."""
    y = scene.initial_state()
    for i, pl in enumerate(scene.placements):
        q = y[BODY_STATES * i:BODY_STATES * i + 4]
        q /= math.sqrt(q.dot(q))    # np.linalg.norm's arithmetic (dot, sqrt), in place
    tol = lambda i: 1e-10 + 1e-8 * scene.speed_scale(i)  # noqa: E731  (m/s)
    kins = system.kinematics(y)
    for k, kin in enumerate(kins):
        vn = kin.v_c[0]
        # tol(k) >= 1e-10 (a speed scale is >= 0): below that it need not be computed
        if abs(vn) > 1e-10 and abs(vn) > tol(k):
            if not project:
                raise ParameterError(
                    "u4", float(y[BODY_STATES * k + 7]),
                    f"violates the normal contact constraint (25) of body {k}: the contact point "
                    f"moves at {vn:.3g} m/s along n1 (tolerance {tol(k):.1e}); leave u4 out to have "
                    f"it computed, or pass project=True")
            y = system.project_normal(y, k, kins)
        else:
            y = system.project_normal(y, k, kins)  # remove the last round-off
        # (kins is valid at the new y: project_normal reads only kins[k].J, which depends on
        # the configuration - a projection changes speeds only - and takes u from y itself)
    stick_all = [Phase("stick")] * system.nc
    y_views, shared = y, []   # the views at this y, made on a law's first read of one

    def views_at(k):
        if not shared:
            shared.extend(system.views(0.0, y_views, stick_all))
        return shared[k]
    phases = []
    extra = 0.0
    for k, law in enumerate(system.laws):
        view = _LazyView(views_at, k)
        ph = law.initial_phase(view)
        if ph.sticking and view.speed > 0.0:
            lim = max(law.stick_speed_tol(), tol(k))
            if view.speed > lim and not project:
                raise ParameterError(
                    "velocity", system.u(y, k)[3:].tolist(),
                    f"a sticking start of body {k} ({law.name} law) violates the rolling "
                    f"constraints (26)-(27): slip speed {view.speed:.3g} m/s > {lim:.1e}; leave "
                    f"u5, u6 out to have them computed, or pass project=True")
            y, dE = system.project_to_stick(y, k)
            extra += dE
        phases.append(ph)
    return y, phases, extra


class _LazyView:
    """The :class:`~multifric.system.ContactView` ``make(k)``, made on the first read
    of an attribute: a law whose initial phase does not look at the state (the
    continuous law) costs no solve of eq. (28) at t = 0 (issue 13)."""

    __slots__ = ("_make", "_k", "_view")

    def __init__(self, make, k):
        self._make, self._k, self._view = make, k, None

    def __getattr__(self, name):      # only for names that are not the slots above
        if self._view is None:
            self._view = self._make(self._k)
        return getattr(self._view, name)


class _Engine:
    """The event loop.  Fills ``segments``, ``events``, counters and status."""

    def __init__(self, system, method, rtol, atol, max_step, max_steps, event_tol, substeps,
                 progress):
        self.system = system
        self.cls = METHODS[method]
        self.method = method
        self.rtol, self.atol, self.max_step = rtol, atol, max_step
        self.max_steps, self.event_tol, self.substeps = max_steps, event_tol, substeps
        self.progress = progress
        self.segments = []
        self.events = []
        self.step_times = []
        self.steps = 0
        self.n_event_evals = 0
        self.status = _STATUS_OK
        self.message = ""
        self.wall_s = 0.0
        self.E_jump = []   # (t, contact, energy removed by a stick projection)
        self.near_misses = []   # (t, contact, event, closest pre-side value) of refined turns
        self.recent = {}        # contact -> times of its recent phase switches
        self.hold = {}          # contact -> time until which its law events stay disarmed
        self.dwells = []        # (t, contact): chatter bound reached, dwell started

    # event functions -------------------------------------------------------
    def _specs(self, phases):
        specs = []
        for k, law in enumerate(self.system.laws):
            for sp in law.events(phases[k]):
                specs.append((k, sp))
            specs.append((k, _ContactLost))
        return specs

    def _values(self, t, y, phases, specs):
        self.n_event_evals += 1
        views = self.system.views(t, y, phases)
        return [sp.fn(views[k]) for k, sp in specs], views

    @staticmethod
    def _pre(val, direction):
        return val < 0.0 if direction > 0 else val > 0.0

    @staticmethod
    def _post(val, direction):
        return val >= 0.0 if direction > 0 else val <= 0.0

    def _locate(self, dense, phases, k, sp, a, b):
        """Bisect [a, b] (pre at a, post at b) to width event_tol; returns (a, b).

        Plain bisection on the dense output: robust and always bracketed (about
        30 halvings from a 1e-3 s bracket to the default 1e-12 s)."""
        while b - a > self.event_tol * max(1.0, abs(b)):
            m = 0.5 * (a + b)
            vals, _ = self._values(m, dense(m), phases, [(k, sp)])
            if self._post(vals[0], sp.direction):
                b = m
            else:
                a = m
        return a, b

    def _refine_turn(self, dense, phases, k, sp, a, b):
        """Minimise the pre-side distance of event ``sp`` on [a, b] (a shallow turn
        toward zero seen in the samples, :func:`multifric.fastsolve.turn_toward_zero`).

        Returns the located bracket (a, b) if the function crosses to its post side
        inside, else None (and the closest approach is kept in ``near_misses``).
        """
        from ._minscalar import minimize_bounded   # scipy's bounded Brent, bit for bit

        def g(t):  # > 0 on the pre side
            v, _ = self._values(t, dense(t), phases, [(k, sp)])
            return -v[0] if sp.direction > 0 else v[0]

        xm, fm, _ = minimize_bounded(g, a, b, xatol=max(self.event_tol, 1e-12 * abs(b)))
        tm, gm = float(xm), float(fm)
        if gm <= 0.0:
            return self._locate(dense, phases, k, sp, a, tm)
        self.near_misses.append((tm, k, sp.name, gm))
        return None

    # the loop --------------------------------------------------------------
    def run(self, y, phases, t_end):
        sysm = self.system
        t = 0.0
        wall0 = time.perf_counter()
        last_print = wall0
        seg = None
        try:
            while t < t_end:
                phases = tuple(phases)
                seg = Segment(t, t_end, phases)
                self.segments.append(seg)
                fun = sysm.rhs_function(phases)
                specs = self._specs(phases)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    if hasattr(self.cls, "for_engine"):  # multifric.fastsolve
                        solver = self.cls.for_engine(sysm, phases, specs, fun, t, y, t_end,
                                                     self.rtol, self.atol, self.max_step,
                                                     self.substeps, self.max_steps - self.steps)
                    else:
                        solver = self.cls(fun, t, y, t_end, rtol=self.rtol, atol=self.atol,
                                          max_step=self.max_step)
                vals, views = self._values(t, y, phases, specs)
                if self._inconsistent(t, y, phases, views):
                    seg.t1 = t
                    return self._finish(wall0)
                armed = [self._pre(v, sp.direction) and self._may_arm(k, sp, t)
                         for v, (k, sp) in zip(vals, specs)]
                fired = None
                while True:
                    if self.steps >= self.max_steps:
                        self.status = "max steps"
                        self.message = f"stopped after max_steps={self.max_steps} steps at t={solver.t:.6g} s"
                        if self.method in _EXPLICIT and self.steps > 0:
                            self.message += (f"; mean step {solver.t / self.steps:.2g} s: if "
                                             "the problem is stiff, method='Radau5c' "
                                             "(--method Radau5c) takes far fewer steps")
                        seg.t1 = solver.t
                        return self._finish(wall0)
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        msg = solver.step()
                    if solver.status == "failed":
                        self.status = "solver failed"
                        self.message = f"{msg} at t={solver.t:.6g} s"
                        seg.t1 = solver.t
                        return self._finish(wall0)
                    self.steps += getattr(solver, "n_inner_last", 1)
                    self.n_event_evals += getattr(solver, "event_evals_last", 0)
                    t_old, t_new = solver.t_old, solver.t
                    if not np.all(np.isfinite(solver.y)):
                        self.status = "nan"
                        from .plugin import inertia_notes
                        self.message = (f"non-finite state at t={t_new:.6g} s"
                                        + inertia_notes(sysm.bodies))
                        seg.t1 = t_old
                        return self._finish(wall0)
                    dense = solver.dense_output()
                    self.step_times.append(t_new)
                    fired = self._scan(dense, t_old, t_new, solver.y, phases, specs, armed, vals)
                    if fired is not None:
                        break
                    seg.pieces.append((t_old, t_new, dense))
                    if self.progress and time.perf_counter() - last_print > 2.0:
                        last_print = time.perf_counter()
                        print(f"  t={t_new:.4f}/{t_end:g} s  steps={self.steps} nfev={sysm.nfev} "
                              f"events={len(self.events)}", file=sys.stderr, flush=True)
                    if solver.status == "finished":
                        seg.t1 = t_new
                        t = t_end
                        break
                if fired is None:
                    break
                t_ev, y_ev, hits, dense = fired
                seg.pieces.append((seg.pieces[-1][1] if seg.pieces else seg.t0, t_ev, dense))
                seg.t1 = t_ev
                phases, y, stop = self._fire(t_ev, y_ev, phases, hits)
                t = t_ev
                if stop:
                    return self._finish(wall0)
        except SimulationError as e:
            self.status = e.status
            tt = seg.pieces[-1][1] if (seg and seg.pieces) else (seg.t0 if seg else 0.0)
            self.message = f"{e} near t={tt:.6g} s"
            if e.status == "nan":   # say so if a body lies degenerate or its inertia is
                from .plugin import inertia_notes, pose_notes
                if seg and seg.pieces:
                    self.message += pose_notes(sysm.bodies, np.asarray(seg.pieces[-1][2](tt)))
                self.message += inertia_notes(sysm.bodies)
            if seg is not None:
                seg.t1 = tt
        except KeyboardInterrupt:
            self.status = "interrupted"
            tt = seg.pieces[-1][1] if (seg and seg.pieces) else (seg.t0 if seg else 0.0)
            self.message = f"interrupted at t={tt:.6g} s"
            if seg is not None:
                seg.t1 = tt
        return self._finish(wall0)

    def _inconsistent(self, t, y, phases, views):
        """At a segment start: end the run if a contact cannot hold (tau1 <= 0) or the
        normal force of a non-sticking contact is indeterminate (Painleve).

        The normal gain ``G = J_n W^-1 J^T d`` (d = the contact force per unit tau1,
        ``(1, -mu w2, -mu w3)`` for the law's directed rows) is the normal
        acceleration one newton of tau1 produces; for ``G <= 0`` eq. (28) has no
        solution with tau1 > 0 that depends continuously on the state (the
        Painleve paradox) and the run stops with status "singular system".
        """
        for k, view in enumerate(views):
            if not phases[k].sticking and self._painleve(t, k, phases, view):
                return True
            if view.tau[0] <= 0.0:
                self.events.append(Event(t, k, phases[k].name, "lost", "contact_lost"))
                self.status = "contact lost"
                self.message = (f"contact {k}: the normal force tau1 = {view.tau[0]:.6g} N <= 0 "
                                f"at t={t:.9g} s: the contact cannot hold (free flight is not "
                                f"modelled)")
                return True
        return False

    def _painleve(self, t, k, phases, view):
        """True (and the status set) if non-sticking contact k is a Painleve case."""
        sysm = self.system
        Y2, Z2, _ = sysm.laws[k].rows(phases[k], view.kin)
        if np.any(Y2) or not np.allclose(Z2[:, 1:], np.eye(2)):
            return False  # not a directed-friction row pair: no simple gain
        i = sysm.contact_body[k]
        cu = slice(6 * i, 6 * i + 6)
        J = view.kin.J
        Wi = sysm.W_inv[cu, cu]
        d = np.array([1.0, -Z2[0, 0], -Z2[1, 0]])
        G = float(J[0] @ Wi @ (J.T @ d))
        G0 = float(J[0] @ Wi @ J[0])
        if G <= 1e-9 * G0:
            self.status = "singular system"
            self.message = (f"contact {k} in phase {phases[k].name} at t={t:.9g} s: the "
                            f"normal gain J_n W^-1 J^T (n - mu w) = {G:.3g} <= 0 (Painleve "
                            f"paradox: no consistent tau1 >= 0); the unified system (28) is "
                            f"singular or inconsistent here")
            return True
        return False

    def _finish(self, wall0):
        self.wall_s = time.perf_counter() - wall0
        # drop empty trailing segments (a stop right after a restart)
        while len(self.segments) > 1 and not self.segments[-1].pieces:
            self.segments.pop()

    def _scan(self, dense, t_old, t_new, y_new, phases, specs, armed, vals):
        """Sample the step for sign changes; locate the first.  Updates vals/armed.

        Besides sign changes, three consecutive samples of an armed event function
        that turn toward zero (:func:`multifric.fastsolve.turn_toward_zero`) are
        refined on the dense output (:meth:`_refine_turn`), so a shallow crossing
        and back between two samples is located, not stepped over.
        """
        m = self.substeps
        prev_t = t_old
        prev = list(vals)
        hist = [(t_old, prev)]
        for j in range(1, m + 1):
            tj = t_new if j == m else t_old + (t_new - t_old) * j / m
            yj = y_new if j == m else dense(tj)
            cur, _ = self._values(tj, yj, phases, specs)
            located = []
            for e, (k, sp) in enumerate(specs):
                if not armed[e]:
                    continue
                if self._post(cur[e], sp.direction):
                    a, b = self._locate(dense, phases, k, sp, prev_t, tj)
                    located.append((b, e))
                elif len(hist) >= 2:
                    (t2, v2), (t1, v1) = hist[-2], hist[-1]
                    # the compiled test's Python source: the same float arithmetic, and
                    # no compiled entry point to build and load for a few calls a run
                    if turn_toward_zero.py_func(float(v2[e]), t2, float(v1[e]), t1,
                                                float(cur[e]), tj):
                        ab = self._refine_turn(dense, phases, k, sp, t2, tj)
                        if ab is not None:
                            located.append((ab[1], e))
            if located:
                located.sort()
                t_ev = located[0][0]
                # events whose bracket ends within event_tol of the first fire together
                together = [specs[e] for b, e in located if b <= t_ev + 2 * self.event_tol]
                return t_ev, dense(t_ev), together, dense
            for e, (k, sp) in enumerate(specs):
                if not armed[e] and self._pre(cur[e], sp.direction) and self._may_arm(k, sp, tj):
                    armed[e] = True
            prev_t, prev = tj, cur
            hist.append((tj, cur))
        vals[:] = prev
        return None

    def _may_arm(self, k, sp, t):
        """False while contact k dwells after reaching the chatter bound (law events)."""
        return sp is _ContactLost or t >= self.hold.get(k, -math.inf)

    def _admit(self, t, k, old, ph):
        """The phase contact k takes for a switch old -> ph at t, under the chatter bound.

        Books the switch; the one that reaches CHATTER_MAX within CHATTER_WINDOW
        starts a dwell, and is refused (old kept) if it would enter sticking.
        """
        if ph == old:
            return ph
        r = [x for x in self.recent.get(k, []) if x > t - CHATTER_WINDOW]
        if len(r) + 1 >= CHATTER_MAX:
            self.hold[k] = t + CHATTER_WINDOW
            self.dwells.append((t, k))
            self.recent[k] = []
            if ph.sticking and not old.sticking:
                return old
            return ph
        self.recent[k] = r + [t]
        return ph

    def _fire(self, t_ev, y_ev, phases, hits):
        sysm = self.system
        views = sysm.views(t_ev, y_ev, phases)
        new = list(phases)
        stop = False
        for k, sp in hits:
            if sp is _ContactLost:
                self.events.append(Event(t_ev, k, phases[k].name, "lost", "contact_lost"))
                self.status = "contact lost"
                self.message = (f"contact {k}: the normal force tau1 would have to become negative "
                                f"at t={t_ev:.9g} s (free flight is not modelled)")
                stop = True
                continue
            ph = self._admit(t_ev, k, phases[k],
                             sysm.laws[k].on_event(phases[k], sp.name, views[k]))
            self.events.append(Event(t_ev, k, phases[k].name, ph.name, sp.name))
            new[k] = ph
        y = y_ev.copy()
        for k in range(sysm.nc):
            qs = slice(BODY_STATES * sysm.contact_body[k], BODY_STATES * sysm.contact_body[k] + 4)
            y[qs] /= np.linalg.norm(y[qs])
        y = self._enter(t_ev, y, phases, new)
        # A phase just entered may already be past one of its own exits (e.g. the
        # sticking force at the projected state lies outside the cone): fire that
        # exit now rather than leave it unarmed.  Bounded, strict (a value exactly
        # at zero is not past it), only for contacts whose phase just changed and
        # only for condition-type events (EventSpec.condition).
        for _ in range(4):
            changed = [k for k in range(sysm.nc) if new[k] != phases[k]]
            if stop or not changed:
                break
            views = sysm.views(t_ev, y, tuple(new))
            nxt = list(new)
            for k in changed:
                for sp in sysm.laws[k].events(new[k]):
                    if not getattr(sp, "condition", True) or not self._may_arm(k, sp, t_ev):
                        continue
                    v = sp.fn(views[k])
                    if (v > 0.0) if sp.direction > 0 else (v < 0.0):
                        ph = self._admit(t_ev, k, new[k],
                                         sysm.laws[k].on_event(new[k], sp.name, views[k]))
                        self.events.append(Event(t_ev, k, new[k].name, ph.name, sp.name))
                        nxt[k] = ph
                        break
            phases, new = tuple(new), nxt
            y = self._enter(t_ev, y, phases, new)
        return tuple(new), y, stop

    def _enter(self, t, y, old, new):
        """Project away the slip of contacts entering stick; book the energy removed."""
        sysm = self.system
        for k in range(sysm.nc):
            if new[k].sticking and not old[k].sticking:
                y, dE = sysm.project_to_stick(y, k)
                y[sysm.E_diss_index(k)] += dE
                self.E_jump.append((t, k, dE))
        return y


# ---------------------------------------------------------------------------
def _build_result(scene, system, engine, t_end, t_eval, output_rate, method, rtol, atol,
                  E0_extra, check):
    segs = engine.segments
    t_last = segs[-1].t1 if segs and segs[-1].pieces else 0.0
    if t_eval is None:
        n = max(2, int(round(t_last * output_rate)) + 1)
        ts = _linspace0(t_last, n) if t_last > 0 else np.array([0.0])
    else:
        ts = t_eval[t_eval <= t_last + 1e-15]
        if ts.size == 0:
            ts = np.array([0.0])
    nb, nc = system.nb, system.nc
    stub = Result.__new__(Result)
    stub.segments = segs
    have = bool(segs and segs[0].pieces)
    si = None   # each sample's segment (the compiled path has it)
    if have and _compiled_outputs(system, segs):
        res_y, q123, delta, xc, tau, phase, vs, energy, si = _outputs_batch(system, segs, ts)
    else:
        res_y, q123, delta, xc, tau, phase, vs, energy = _outputs_python(
            scene, system, engine, stub, ts, have)
    # q1 continuous in time (no wrapping jumps)
    if ts.size > 1:
        q123[:, :, 0] = _unwrap_deg(q123[:, :, 0])
    bodies = res_y[:, :BODY_STATES * nb].reshape(ts.size, nb, BODY_STATES)   # a view
    u = bodies[:, :, 4:10].copy()
    xcm = bodies[:, :, 10:12].copy()
    if nc == 1:   # the sum over one column is 0.0 + it: the same floats once E0_extra is added
        E_diss = res_y[:, BODY_STATES * nb] + E0_extra
    else:
        E_diss = res_y[:, BODY_STATES * nb:].sum(axis=1) + E0_extra
    res = Result(
        scene_name=scene.name, law_names=[law.name for law in system.laws],
        law_params=[law.params() for law in system.laws], method=method, rtol=rtol, atol=atol,
        t_end=t_end, t=ts, y=res_y, q123_deg=q123, delta_deg=delta, u=u, x_cm=xcm,
        x_contact=xc, tau=tau, phase=phase, v_slip=vs, energy=energy, E_diss=E_diss,
        events=list(engine.events), status=engine.status, message=engine.message,
        nfev=system.nfev, n_event_evals=engine.n_event_evals, steps=engine.steps,
        n_restarts=max(0, len(segs) - 1), wall_s=engine.wall_s, post_s=0.0,
        timing={"integration": engine.wall_s},
        max_cone_ratio=math.nan, segments=segs, system=system, scene_params=dict(scene.params),
    )

    def cone(r):
        # the refinement's dense-output evaluations are counted in nfev, as if made
        # here (Result.sol finishes the deferred work before any other evaluation)
        n0 = system.nfev
        r.max_cone_ratio = _max_cone_ratio(system, stub, engine, ts, tau, phase, si)
        r.nfev = r.nfev + (system.nfev - n0)   # (finish has already cleared the work)
    res._defer(cone)
    if check:
        _debug_checks(res, system)
    return res


def _linspace0(stop, n):
    """``np.linspace(0.0, stop, n)`` for n >= 2 and stop > 0: the same floats
    (``arange(n) * (stop / (n - 1))``, the last one ``stop``), without its generic
    set-up."""
    step = stop / (n - 1)
    if not step > 0.0:          # underflow: linspace's own special case
        return np.linspace(0.0, stop, n)
    y = np.arange(n, dtype=float)
    y *= step
    y[-1] = stop
    return y


@njit(cache=True)
def _unwrap_deg_into(q):
    """:func:`_unwrap_deg` in place, one compiled pass per column (body): numpy's
    operations on each element, in numpy's order.

    ``np.radians`` is ``x * (pi / 180)``, ``np.degrees`` ``x * (180 / pi)``; np.unwrap
    (period 2 pi, discont pi) corrects a step ``d`` with ``|d| < pi`` false by
    ``mod(d + pi, 2 pi) - pi - d`` (``mod`` is numpy's floored remainder: C fmod,
    plus 2 pi where negative, +0.0 where zero; ``pi`` where that is ``-pi`` and
    d > 0) and adds the running (cumulative) sum of the corrections, +0.0 where
    there is none, to every later sample."""
    if q.shape[0] == 0:         # no samples: nothing to unwrap (the caller has >= 1)
        return q
    rad = math.pi / 180.0
    deg = 180.0 / math.pi
    two_pi = 2 * math.pi
    for i in range(q.shape[1]):
        prev = q[0, i] * rad
        q[0, i] = prev * deg
        c = 0.0
        for j in range(1, q.shape[0]):
            p = q[j, i] * rad
            d = p - prev
            if not abs(d) < math.pi:
                a = d + math.pi
                mod = np.fmod(a, two_pi)
                if mod != 0.0:
                    if mod < 0.0:
                        mod += two_pi
                elif mod == 0.0:
                    mod = 0.0
                dm = mod - math.pi
                if dm == -math.pi and d > 0:
                    dm = math.pi
                c = c + (dm - d)
            else:
                c = c + 0.0
            prev = p
            q[j, i] = (p + c) * deg
    return q


@njit(cache=True)
def _cone_samples(f, mu, r, cand, top):
    """The sampled cone ratios of one contact, for :func:`_max_cone_ratio`.

    ``f`` (n, 3): its forces (tau1, tau2, tau3), N, at the sticking samples; ``mu``:
    mu_s; ``r``, ``cand`` (n,): scratch.  ``r = hypot(tau2, tau3) / (mu tau1)`` (0
    where not finite), as numpy computes it element by element.  Returns max r and,
    for n >= 3, writes into ``top[:top[5]]`` the sample indices of the (at most
    five) highest candidates: the interior local maxima (``r[j] >= r[j-1]`` and
    ``r[j] >= r[j+1]``) and an end sample equal to the maximum, highest first,
    among equal values the earliest first (numpy's stable argsort of -r over the
    candidates in index order).  ``top[5] = 0`` for n < 3."""
    n = f.shape[0]
    for j in range(n):
        den = mu * f[j, 0]
        v = math.hypot(f[j, 1], f[j, 2]) / den if den != 0.0 else math.inf   # inf: not finite
        r[j] = v if math.isfinite(v) else 0.0
    rmax = r[0]
    for j in range(1, n):
        if r[j] > rmax:
            rmax = r[j]
    top[5] = 0
    if n < 3:
        return rmax
    nc = 0
    if r[0] == rmax:
        cand[nc] = 0
        nc += 1
    for j in range(1, n - 1):
        if r[j] >= r[j - 1] and r[j] >= r[j + 1]:
            cand[nc] = j
            nc += 1
    if r[n - 1] == rmax:
        cand[nc] = n - 1
        nc += 1
    npk = min(5, nc)
    for p in range(npk):
        b = -1
        for c in range(nc):
            if cand[c] >= 0 and (b < 0 or -r[cand[c]] < -r[cand[b]]):
                b = c
        top[p] = cand[b]
        cand[b] = -1      # taken
    top[5] = npk
    return rmax


def _unwrap_deg(q):
    """``np.degrees(np.unwrap(np.radians(q), axis=0))`` for q (m, nb), degrees: the
    same floats (NaN aside, whose sign bit may differ), computed by
    :func:`_unwrap_deg_into` on a copy (one compiled pass, not numpy's generic
    set-up and a dozen array operations: issue 13)."""
    return _aot.E._unwrap_deg_into(np.array(q, dtype=float, order="C"))


def _compiled_outputs(system, segs) -> bool:
    """True if every sample can be evaluated by the compiled batch code
    (:mod:`multifric._batch`): compiled body and law descriptors in every segment,
    one contact per body."""
    if system._py_bodies or system.nc != system.nb or system.contact_body != list(range(system.nb)):
        return False
    return all(not system.law_rows_array(seg.phases)[1] for seg in segs)


def _outputs_batch(system, segs, ts):
    """The output arrays at times ``ts`` in compiled batch code: one compiled call per
    dense piece of a compiled solver (its dense output and eq. 28 together), see
    :func:`multifric._batch.sample_run`."""
    nb, nc = system.nb, system.nc
    m = ts.size
    res_y = np.empty((m, system.ny))
    q123 = np.empty((m, nb, 3))
    delta = np.empty((m, nb))
    xc = np.empty((m, nc, 2))
    tau = np.empty((m, nc, 3))
    vs = np.empty((m, nc))
    energy = np.empty(m)
    si = _batch.sample_run(system, segs, np.ascontiguousarray(ts, dtype=float),
                           (res_y, q123, delta, xc, tau, vs, energy))
    # phase names: one object row per segment, repeated over its samples
    names = np.empty((len(segs), nc), dtype=object)
    for i, seg in enumerate(segs):
        names[i] = [ph.name for ph in seg.phases]
    phase = names[si]
    return res_y, q123, delta, xc, tau, phase, vs, energy, si


def _outputs_python(scene, system, engine, stub, ts, have):
    """The output arrays at times ``ts``, one sample at a time in Python: for scenes
    whose bodies or laws have no compiled descriptor, and the reference the batch
    code is tested against."""
    segs = engine.segments
    nb, nc, ny = system.nb, system.nc, system.ny
    res_y = np.empty((ts.size, ny))
    q123 = np.empty((ts.size, nb, 3))
    delta = np.empty((ts.size, nb))
    xc = np.empty((ts.size, nc, 2))
    tau = np.empty((ts.size, nc, 3))
    phase = np.empty((ts.size, nc), dtype=object)
    vs = np.empty((ts.size, nc))
    energy = np.empty(ts.size)
    for j, tt in enumerate(ts):
        if have:
            seg = stub._segment(tt)
            y = stub._piece(tt)(tt)
            phs = seg.phases
        else:  # nothing integrated: the initial state only
            y = _initial_y(engine, scene, system)
            phs = segs[0].phases if segs else tuple(Phase("stick") for _ in range(nc))
        res_y[j] = y
        try:
            kins, udot, f = system.evaluate(y, phs)
        except SimulationError:
            kins, f = system.kinematics(y), np.full(3 * nc, np.nan)
        for i in range(nb):
            C = quat_to_C(y[BODY_STATES * i:BODY_STATES * i + 4])
            q123[j, i] = np.degrees(euler123_from_C(C))
            delta[j, i] = math.degrees(math.acos(max(-1.0, min(1.0, C[0, 0]))))
        for k in range(nc):
            i = system.contact_body[k]
            kin = kins[k]
            pc = kin.C @ kin.p
            xc[j, k] = y[BODY_STATES * i + 10:BODY_STATES * i + 12] + pc[1:]
            tau[j, k] = f[3 * k:3 * k + 3]
            phase[j, k] = phs[k].name
            vs[j, k] = math.hypot(kin.v_c[1], kin.v_c[2])
        energy[j] = system.energy(y, kins)
    return res_y, q123, delta, xc, tau, phase, vs, energy


def _initial_y(engine, scene, system):
    y = scene.initial_state()
    return y


def _max_cone_ratio(system, stub, engine, ts, tau, phase, si=None):
    """Largest |F_t| / (mu_s tau1) while sticking (mu_s taken as 1 where it is 0 or inf).

    The largest value over the output samples and the solver's step ends is
    refined by a bounded scalar search on the dense output around it, so the
    report is the true peak (to 1e-9 s in time), not a sampled one.  ``si``
    (optional): each sample's segment index, from which the samples in "stick"
    are found per segment instead of per sample (the same ones: ``phase`` holds
    the segment's phase names).
    """
    mus = []
    for law in system.laws:
        mu = law.mu_s
        mus.append(mu if (math.isfinite(mu) and mu > 0) else 1.0)

    def ratio(seg, t, k):
        try:
            _, _, f = system.evaluate(stub._piece_in(seg, t)(t), seg.phases)
        except SimulationError:
            return 0.0
        return math.hypot(f[3 * k + 1], f[3 * k + 2]) / (mus[k] * f[3 * k])

    best = 0.0
    segs = stub.segments if (stub.segments and stub.segments[0].pieces) else []
    for k in range(system.nc):
        if si is not None:
            stick = [seg.phases[k].name == "stick" for seg in stub.segments]
            if not any(stick):
                continue
            m = None if all(stick) else np.array(stick)[si]   # None: every sample
        else:
            m = phase[:, k] == "stick"
        if m is None:
            tk, fk = ts, tau[:, k]
        else:
            if not m.any():
                continue
            tk, fk = ts[m], tau[m, k]
        # the sampled ratios' maximum and the five highest local maxima (compiled)
        top = np.empty(6, dtype=np.int64)
        rmax = _aot.E._cone_samples(np.ascontiguousarray(fk), float(mus[k]), np.empty(len(tk)),
                                    np.empty(len(tk), dtype=np.int64), top)
        best = max(best, rmax)
        if not segs or len(tk) < 3:
            continue
        # refine the five highest sampled local maxima on the dense output
        for j in top[:top[5]].tolist():
            seg = stub._segment(tk[j])
            if not seg.phases[k].sticking:
                continue
            lo = max(seg.t0, tk[max(j - 1, 0)])
            hi = min(seg.t1, tk[min(j + 1, len(tk) - 1)])
            if hi <= lo:
                continue
            peak = None
            if system.nc == system.nb and not system._py_bodies:
                # compiled: same search, same value (a piece of a compiled solver)
                peak = _batch.cone_peak_on(seg, lo, hi, k, mus[k])
            if peak is None:
                from scipy.optimize import minimize_scalar   # only here (start-up, issue 13)
                opt = minimize_scalar(lambda t: -ratio(seg, t, k), bounds=(lo, hi),
                                      method="bounded", options={"xatol": 1e-9})
                peak = -float(opt.fun)
            best = max(best, peak)
    return best


def _check_chatter(res):
    """MULTIFRIC_DEBUG: no contact switches more than CHATTER_MAX times in CHATTER_WINDOW s."""
    by = {}
    for e in res.events:
        if e.from_phase != e.to_phase:
            by.setdefault(e.contact, []).append(e.t)
    for k, ts in by.items():
        ts = np.asarray(ts)
        n = np.searchsorted(ts, ts + CHATTER_WINDOW, side="left") - np.arange(ts.size)
        if ts.size and n.max() > CHATTER_MAX:
            j = int(np.argmax(n))
            raise AssertionError(f"debug check: contact {k} switched {int(n[j])} times in "
                                 f"{CHATTER_WINDOW:g} s from t={ts[j]:.12g} s (bound {CHATTER_MAX})")


def _debug_checks(res, system):
    """MULTIFRIC_DEBUG: no NaN, events in time order, friction inside its cone."""
    if res.status in ("completed", "contact lost", "max steps") and not np.all(np.isfinite(res.y)):
        raise AssertionError("debug check: NaN in the state samples")
    ts = [e.t for e in res.events]
    if any(b < a for a, b in zip(ts, ts[1:])):
        raise AssertionError(f"debug check: events out of time order: {ts}")
    for k, law in enumerate(system.laws):
        # vectorised over the samples, one phase name at a time (same test as a loop)
        f = res.tau[:, k, :]
        with np.errstate(invalid="ignore"):
            has = np.all(np.isfinite(f), axis=1) & (f[:, 0] > 0.0)
        ft = np.hypot(f[:, 1], f[:, 2])
        for ph in np.unique(res.phase[:, k][has].astype(str)):
            mu = law.cone_mu(Phase(ph))
            if not math.isfinite(mu):
                continue
            m = has & (res.phase[:, k] == ph)
            lim = mu * np.maximum(f[:, 0], 0.0) * (1 + 1e-6) + 1e-9 * (1 + np.abs(f[:, 0]))
            bad = np.flatnonzero(m & (ft > lim))
            if bad.size:
                j = int(bad[0])
                raise AssertionError(
                    f"debug check: contact {k} at t={res.t[j]:.9g} s in phase {ph}: "
                    f"|F_t|={ft[j]:.6g} N > mu tau1 = {mu * f[j, 0]:.6g} N")
