"""Event-driven integration with unilateral contacts (issue 9, points 4 and 7).

Between events the contact mode (which pairs are closed, sticking or
slipping) is fixed and the smooth ODE is integrated by scipy's DOP853 with
event functions:

=================  ===================================  ==============
event              function (crosses 0 downwards)       pairs
=================  ===================================  ==============
``lift-off``       tau1                                 closed
``slip``           mu_s tau1 - |tau_t|                  sticking
``stick``          v_t . d_ref (d_ref: slip direction   slipping
                   at the segment start)
``touch-down``     gap - min(gap_0, 0) + 1e-12 m        open
(redundant body)   smallest margin of the minimum-norm  closed
                   forces while they are admissible,
                   then the largest common cone margin
                   s* over all distributions (conic.py)
=================  ===================================  ==============

At an event the state is kept (or jumps at an impact, the ImpactLaw), and
:func:`system.find_mode` chooses the new consistent mode; the number of
events at one instant is bounded (``max_events_at_instant``).  An impact
arriving slower than ``island.V_REST`` that lifts another contact of the body
off its plane slower than ``V_REST`` closes that contact at rest
(:func:`_rest_collapse_body`, a ``rest`` event: the Zeno guard of a two-point
rocking sequence, whose limit has both contacts at rest).  Inside a
slipping segment the friction direction is continued smoothly through a
zero of the slip speed as the unit vector along
``sign(v_t . d_ref) v_t + v_dir^2/(|v_t| + v_dir) d_ref`` (:func:`system.slip_axis`)
so the integrator sees a smooth field up to the located ``stick`` event.  ``v_dir`` (``Tolerances.v_dir``,
1e-6 m/s) also keeps the slip direction at the onset direction d_ref while
the slip speed is far below it: without it, the direction's dynamics
(rate ~ mu g / |v_t|) make the first steps after a slip onset ~1e-11 s.
The direction is exact when the slip does not turn; otherwise it differs from
v_t/|v_t| by at most (v_dir/|v_t|)^2 rad (before 2026-12-17 the weight of d_ref was
v_dir itself, v_dir/|v_t| rad: the tippe top's Contensou inversion came out 1.9e-8 s
late at 90 deg and 5.0e-7 s early at its peg's touch-down, the spinning dumbbell's
normal forces 4.3e-8 off; now 1.1e-13 s and 6.3e-12 s from the v_dir -> 0 limit, and the
dumbbell's forces 5.6e-14 off its closed form).

The direction's rate ``mu_k tau1 ||G_tt|| / max(|v_t|, v_dir)`` stays: a slow slip
onset in an island (a body pair reaching its cone at a small rate) kept DOP853 at its
stability limit for thousands of steps.  Such a segment (:func:`island.stiff_slips`)
gets ``STIFF_STEPS`` DOP853 steps (a run within them is unchanged), then
``STIFF_METHOD`` (LSODA) until the slip is fast (at once if the slip would keep DOP853 at
its stability limit for more than ``STIFF_CRAWL`` steps); a single body switches too, in any scene
(scenes without body pairs did not, before 2026-12-17: a stool 1e-4 deg past its friction
angle crawled at ~1.5e-6 s steps), a body with torque elements at a contact too (its slips
from the engine's own solve, :func:`island._torque_body_slips`).  The implicit methods get their Jacobian
from :func:`_fd_jacobian` (steps a body at rest can feel, not scipy's ``sqrt(eps) atol``).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import ParameterError, SimulationError, check_positive, check_rtol
from .impact import InelasticCoulomb
from .impacts import law_of_scene, make as make_impact
from .bodycontact import _impact_loss, bb_event_gap, bb_impact, bb_kin, gate_out
from . import island as _isl    # issue 10: persistent body-body contact (islands)
from .result import ContactEvent, ContactResult
from .system import (cross, OPEN, PHASE_NAMES, REG, SLIP, STICK, BodyKin, ContactKin, Tolerances,
                     _margins, find_mode, initial_phase, slip_axis, solve_body, stick_dir, switch_kinds,
                     torque_elements)
from .world import BODY_STATES, ContactScene

__all__ = ["simulate"]

#: the scipy methods a smooth segment may use (``simulate(method=...)``)
SEGMENT_METHODS = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")


def _quat_rate(q, wB):
    w, x, y, z = q
    a, b, c = wB
    return 0.5 * np.array([-x * a - y * b - z * c, w * a + y * c - z * b,
                           w * b + z * a - x * c, w * c + x * b - y * a])


class _Model:
    """The scene, the current mode and the per-body pair lists."""

    def __init__(self, scene: ContactScene, tol: Tolerances):
        self.scene = scene
        self.tol = tol
        self.v_dir = tol.v_dir if tol is not None else Tolerances().v_dir
        nc = len(scene.pairs) + len(getattr(scene, "body_pairs", ()))   # + body pairs (island.py)
        self.phase = np.zeros(nc, int)
        self.dref = np.zeros((nc, 3))
        self.body_pairs = [[p.index for p in scene.pairs if p.body == b] for b in range(scene.nb)]
        # issue 11: phases of each contact's rolling-resistance and spin elements (0: none),
        # the rolling direction held at the slip onset and the spin's sign
        self.tphase = np.zeros((nc, 2), int)
        self.tdir = np.zeros((nc, 3))
        self.tsign = np.zeros(nc)
        # a slipping rolling element far from a stop follows omega_t/|omega_t| (no held
        # direction, no re-referencing events as omega_t turns); below W_NEAR it is
        # "near" a stop: direction held at tdir, as the Coulomb slip's (v_dir)
        self.tnear = np.zeros(nc, bool)
        self.has_tq = any(any(torque_elements(p.law)[:2]) for p in scene.pairs)
        # issue 10: the body pair whose touch fired again at the instant of its last
        # impact (a slow rebound, gap 0 to round-off): _make_events arms it lower
        self.bb_refire = set()
        self.has_bb = bool(getattr(scene, "body_pairs", ()))
        self.go_implicit = False    # the next segment by STIFF_METHOD (a stiff slip: simulate)
        self.no_crawl = False       # the next segment not by STIFF_CRAWL's rule (simulate)
        self.rhs_error = None       # (t, SimulationError) of the last inconsistent island RHS
        # closed capsule pairs' closest-point branches held over a segment (island.seam_locks)
        self.bb_lock = {}

    def tq(self, b, cks):
        """k -> (roll_phase, roll_dir, spin_phase, spin_sign) for solve_body (issue 11)."""
        if not self.has_tq:
            return None
        out = {}
        for k in self.body_pairs[b]:
            rph, sph = self.tphase[k]
            if not (rph or sph) or k not in cks:
                continue
            d = None
            if rph == SLIP:
                d0 = self.tdir[k]
                wt = cks[k].wt
                if self.tnear[k]:
                    m = (wt if wt @ d0 >= 0.0 else -wt) + self.v_dir * d0
                else:
                    m = wt
                nm = float(np.linalg.norm(m))
                d = m / nm if nm > 0 else d0
            out[k] = (int(rph), d, int(sph), float(self.tsign[k]))
        return out

    def closed_list(self, b):
        out = []
        for k in self.body_pairs[b]:
            ph = self.phase[k]
            if ph != OPEN:
                out.append((k, ph, self.dref[k] if ph == SLIP and self.scene.pairs[k].law.mu_k > 0
                            and np.any(self.dref[k]) else None))
        return out

    def kin(self, b, y, all_pairs=False):
        bk = BodyKin(self.scene, b, y)
        ks = self.body_pairs[b] if all_pairs else [k for k in self.body_pairs[b]
                                                   if self.phase[k] != OPEN]
        return bk, {k: ContactKin(self.scene.pairs[k], bk) for k in ks}

    def solve(self, b, y, want_margin=False, all_pairs=False):
        if _isl.island_of(self, b):     # joined to other bodies by closed body pairs
            return _isl.island_view(self, b, y, all_pairs)
        bk, cks = self.kin(b, y, all_pairs)
        closed = []
        for k, ph, e in self.closed_list(b):
            if ph == SLIP and e is not None:
                vt = cks[k].w      # v_t (the generalised slip of a Contensou law)
                m = slip_axis(vt, e, self.v_dir)
                e = m / np.linalg.norm(m)
            closed.append((k, ph, e))
        return bk, cks, solve_body(self.scene, b, bk, cks, closed, "acc", want_margin,
                                   tq=self.tq(b, cks))

    def rhs(self, t, y):
        if self.rhs_error is not None and not np.all(np.isfinite(y)):
            return np.full_like(y, math.nan)    # a later stage of a step already rejected
        dy = np.zeros_like(y)
        ediss = 0.0
        for b in range(self.scene.nb):
            o = BODY_STATES * b
            try:
                bk, cks, sol = self.solve(b, y)
            except SimulationError as e:
                if e.status != "inconsistent" or not _isl.island_of(self, b):
                    raise
                # an island's closed contacts with no solution at this state: at a trial
                # stage of a step (too long a step past a singular configuration) the NaN
                # makes DOP853 reject the step and shorten it; simulate reports the stop,
                # located, only if the integration cannot step on (issue 10)
                self.rhs_error = (float(t), e)
                return np.full_like(y, math.nan)
            dy[o:o + 3] = bk.v
            dy[o + 3:o + 7] = _quat_rate(y[o + 3:o + 7], bk.wB)
            dy[o + 7:o + 10] = sol.udot[:3]
            dy[o + 10:o + 13] = bk.R.T @ sol.udot[3:]
            for k, F in sol.F.items():
                ediss -= float(F @ cks[k].vc)
            for k, T in (sol.T or {}).items():   # issue 11: torques at the contacts
                ediss -= float(T @ bk.w)
        if _isl.islands(self):
            ediss += _isl.island_power(self, y)
        dy[-1] = ediss
        return dy


def kinetic_energy(scene: ContactScene, y: np.ndarray) -> float:
    """Kinetic energy of all bodies, J: sum of 1/2 m v.v + 1/2 w.I w (what an impact changes)."""
    T = 0.0
    for b, body in enumerate(scene.bodies):
        o = BODY_STATES * b
        v, w = y[o + 7:o + 10], y[o + 10:o + 13]
        T += 0.5 * body.mass * (v @ v) + 0.5 * w @ body.inertia @ w
    return float(T)


def energy(scene: ContactScene, y: np.ndarray) -> float:
    """Kinetic + gravitational energy, J (zero height at the world origin)."""
    E = 0.0
    for b, body in enumerate(scene.bodies):
        o = BODY_STATES * b
        v, w = y[o + 7:o + 10], y[o + 10:o + 13]
        E += 0.5 * body.mass * (v @ v) + 0.5 * w @ body.inertia @ w - body.mass * scene.gravity @ y[o:o + 3]
    return float(E)


def simulate(scene: ContactScene, t_end: float, rtol: float = 1e-10, atol: float = 1e-12,
             impact_law=None, tol: Tolerances = None, max_events: int = 10_000,
             max_events_at_instant: int = 20, method: str = "DOP853",
             max_step: float = math.inf, progress: bool = False, record=None,
             record_rate: float = 240.0, max_nfev: int = None) -> ContactResult:
    """Integrate a :class:`ContactScene` from 0 to ``t_end`` (s) with unilateral contacts.

    Parameters
    ----------
    scene : ContactScene
    t_end : float
        s, > 0.
    rtol, atol : float
        DOP853 tolerances: rtol in [2.2e-14, 0.1] (``errors.RTOL_RANGE``), atol > 0 (in
        each state's SI unit).
    impact_law : ImpactLaw or str, optional
        A law or a spec (``"newton:0.5"``, :mod:`contact.impacts`); default the
        scene's (per-pair laws, ``scene.impact_law``, else :class:`InelasticCoulomb`).
    tol : Tolerances, optional
        Event thresholds (gap, speeds, forces, impact speed).
    max_events, max_events_at_instant : int
        Bounds on the event count (in all, and at one instant), >= 1.
    method : str
        scipy's ``solve_ivp`` method of the smooth segments: ``"DOP853"`` (default;
        an island's slow slip switches to LSODA and BDF by itself), ``"RK45"``,
        ``"RK23"``, ``"Radau"``, ``"BDF"`` or ``"LSODA"``.
    max_step : float
        Largest step, s (> 0; default no bound).
    progress : bool
        Print ``t``, RHS evaluations and events to stderr every ~2 s of wall time.
    max_nfev : int, optional
        Guard: stop with status ``"max nfev"`` once the right-hand side has been
        evaluated this many times (the result keeps every step finished before, those of
        the interrupted segment too: linear between them in ``sol`` and a recording).
    record : str or path, optional
        Write a rerun ``.rrd`` recording of the result there after the run
        (:func:`contact.recording.record_contact`, sampled at ``record_rate`` Hz); the
        path is checked writable before the run (a mistyped path must not cost it).

    Returns
    -------
    ContactResult
        With ``status`` "completed", "painleve", "no consistent mode",
        "too many events" or "failed"; never raises for a physical stop.
    """
    if not isinstance(scene, ContactScene):
        raise ParameterError("scene", type(scene).__name__,
                             "must be a multifric.contact.ContactScene" + (
                                 " (a multifric.Scene runs with multifric.simulate)"
                                 if type(scene).__name__ == "Scene"
                                 else f", not {type(scene).__name__}"))
    if not (isinstance(t_end, numbers.Real) and not isinstance(t_end, bool)
            and math.isfinite(t_end) and t_end > 0):
        raise ParameterError("t_end", t_end, "must be a finite number > 0")
    t_end = float(t_end)
    if method not in SEGMENT_METHODS:
        raise ParameterError("method", method, "must be one of " + ", ".join(SEGMENT_METHODS))
    if not (isinstance(max_step, numbers.Real) and max_step > 0):   # (NaN fails > 0)
        raise ParameterError("max_step", max_step, "must be a number > 0 (s; inf: no bound)")
    for nm, v in (("max_events", max_events), ("max_events_at_instant", max_events_at_instant)):
        if not (isinstance(v, numbers.Integral) and not isinstance(v, bool) and v >= 1):
            raise ParameterError(nm, v, "must be an integer >= 1")
    if max_nfev is not None and not (isinstance(max_nfev, numbers.Integral)
                                     and not isinstance(max_nfev, bool) and max_nfev >= 1):
        raise ParameterError("max_nfev", max_nfev, "must be an integer >= 1 (or None)")
    if record is not None:
        from ..io import check_output_file, check_record_rate
        from .recording import MAX_RATE
        check_output_file(record, "record", suffix=".rrd")
        record_rate = check_record_rate(record_rate, t_end, max_rate=MAX_RATE)
    if tol is not None:
        if not isinstance(tol, Tolerances):
            raise ParameterError("tol", tol, "must be a multifric.contact.system.Tolerances")
        for f in dataclasses.fields(tol):
            v = getattr(tol, f.name)
            if not (isinstance(v, numbers.Real) and math.isfinite(v) and v > 0):
                raise ParameterError(f"tol.{f.name}", v, "must be a finite number > 0")
    rtol = check_rtol("rtol", rtol)
    atol = check_positive("atol", atol)
    if scene.nb == 0:
        raise ParameterError("scene", scene.name, "has no bodies")
    tol = tol or Tolerances()
    law = make_impact(impact_law) if impact_law is not None else law_of_scene(scene)  # issue 10
    model = _Model(scene, tol)
    model.impact_override = law if impact_law is not None else None  # issue 10: body pairs too
    y = scene.initial_state().astype(float)
    t = 0.0
    res = ContactResult(scene)
    wall0 = time.perf_counter()
    nfev = steps = 0
    status, message = "completed", ""
    n_at_instant, t_last = 0, -math.inf
    t_jam = -math.inf           # the last dynamic jam resolved by an impact (once an instant)
    log = None
    try:
        for b in range(scene.nb):
            y = _event_at(model, law, b, y, t, res, cause=None, initial=True)
        while t < t_end:
            if model.has_bb:
                model.bb_lock = _isl.seam_locks(model, y)
            events, meta = _make_events(model, y)
            meth = method
            via_crawl = False
            if method == "DOP853" and _regularised_stiff(model):
                meth = STIFF_METHOD     # a regularised slip with eps_v < REG_STIFF_EPS_V
            # (nothing slipping, nothing is stiff: stiff_slips flags slipping contacts only,
            # plane contacts and body pairs alike, whose phases are all in model.phase)
            if meth == "DOP853" and bool(np.any(model.phase == SLIP)):
                # issue 10: a slowly slipping island contact makes the slip direction stiff
                # (island.stiff_slips): DOP853 for at most STIFF_STEPS steps (runs within
                # them are unchanged), then STIFF_METHOD until each such slip reaches 2 v_sw
                # (a single body's too, in any scene, 2026-12-17)
                stiff = _isl.stiff_slips(model, y)
                crawl = max((c[3] for c in stiff), default=0.0)
                via_crawl = (bool(stiff) and not model.go_implicit and not model.no_crawl
                             and crawl > STIFF_CRAWL)
                if stiff and (model.go_implicit or via_crawl):
                    meth = STIFF_METHOD
                    for k, bodies, v_sw, _ in stiff:
                        fn = (lambda t, yy, k=k, bodies=bodies, v=2.0 * v_sw: float(
                            np.linalg.norm(_isl.island_solve(model, bodies, yy)[0].rows[k].vt))
                            - v)
                        fn.terminal, fn.direction = True, 1.0
                        events.append(fn)
                        meta.append(("stiffslip", k))
                elif stiff:
                    events.append(_StepBudget(STIFF_STEPS))
                    meta.append(("stiffbudget", -1))
            model.go_implicit = model.no_crawl = False
            fun, calls = model.rhs, None
            if progress or max_nfev is not None:
                fun = _Counted(model.rhs, res, nfev, t_end, progress, max_nfev)
            if meth != method or meth in _IMPLICIT:    # every RHS call counted (the
                calls = [0]         # Jacobians' too: sol.nfev omits them)

                budget = [(STIFF_CRAWL_CALLS if via_crawl else STIFF_FALLBACK_CALLS)
                          if meth != method else math.inf]

                def fun(t, yy, calls=calls, budget=budget, inner=fun):
                    calls[0] += 1
                    if calls[0] > budget[0]:
                        raise _Fallback()
                    return inner(t, yy)
            # the implicit methods' Jacobian by steps that the RHS's round-off cannot swamp
            # (_fd_jacobian; its RHS calls are counted by `fun`)
            jac = {}
            if meth in _IMPLICIT:
                jac["jac"] = _fd_jacobian(fun, atol)
                fun = jac["jac"].fun
            # the segment's accepted steps, kept if it is interrupted (max_nfev, an RHS
            # error): the run's finished work is not lost with its segment
            log = _StepLog()
            if meth in _IMPLICIT:
                events = [_at_step_ends(ev, log) for ev in events]
            try:
                # a trial stage of a step far too long for a stiff slip onset (after a
                # dynamic jam's impact: accelerations of 1e5 growing at ~1e6 /s) can
                # overflow: its inf/NaN make the solver reject the step, and numpy's
                # warnings about it (in the RHS and in solve_ivp) are no news to the user
                with np.errstate(over="ignore", invalid="ignore"):
                    sol = solve_ivp(fun, (t, t_end), y, method=meth, rtol=rtol, atol=atol,
                                    events=events + [log], dense_output=True,
                                    max_step=max_step, **jac)
            except _Fallback:
                nfev += calls[0]
                if via_crawl:
                    # LSODA from a slip's (re)start not getting on (a capsule pair's slip
                    # restarted from rest: the held direction's sign switch at v_t ~ 0):
                    # the segment again by the rule before STIFF_CRAWL, DOP853 first
                    model.no_crawl, model.rhs_error = True, None
                    continue
                # LSODA crawling (a heavy-ball draw: 3.5e-10 s per RHS call where BDF takes
                # the same slip onset in 6,800 calls): the segment again with the fallback
                meth, calls[0] = STIFF_FALLBACK, 0
                budget[0] = math.inf    # (the fallback's own calls are unbounded)
                model.rhs_error = None
                log = _StepLog()
                events = [_at_step_ends(ev.event, log) for ev in events]
                with np.errstate(over="ignore", invalid="ignore"):
                    sol = solve_ivp(fun, (t, t_end), y, method=meth, rtol=rtol, atol=atol,
                                    events=events + [log], dense_output=True,
                                    max_step=max_step, **jac)
            log = None
            nfev += sol.nfev if calls is None else calls[0]
            steps += max(len(sol.t) - 1, 0)
            res._add_segment(sol.t, sol.y, model, sol.sol)
            if sol.status == -1:
                if model.rhs_error is not None:     # the island has no solution ahead
                    te, e = model.rhs_error
                    status, where = e.status, ""
                    jam = getattr(e, "painleve_at", None)
                    if jam is not None:
                        # the coupled Painleve case: a frictional slip whose normal
                        # compliance, the island's other closed contacts held, fell to 0
                        # (its forces grew without bound on the way: dynamic jamming)
                        status = "painleve"
                        where = (f"Painleve case at contact {jam[0]}: A_nn = {jam[1]:.3g} "
                                 f"<= 0 (to 1e-6 of the row's own) with the island's other "
                                 f"closed contacts held (the row's own A_nn = {jam[2]:.3g} "
                                 f"1/kg): ")
                    message = (f"{where}{e} - at t = {te:.12g} s, {te - sol.t[-1]:.3g} s past "
                               f"the last step (t = {sol.t[-1]:.12g} s); the integration "
                               f"cannot step on ({sol.message})")
                    tj = float(sol.t[-1])
                    if (jam is not None and JAM_IMPACT and len(sol.t) > 1
                            and not tj - t_jam <= 1e-12 * max(1.0, abs(tj))):
                        # dynamic jamming: its impact without collision, once per instant
                        # (island.island_event, cause "jam"); the run goes on after it
                        t_jam = tj
                        e.args = (message,)         # what the impact resolves (its event)
                        try:
                            y = _isl.island_event(model, law, sol.y[:, -1].copy(), tj, res,
                                                  ("jam", jam[3], e), e.bodies,
                                                  event_at=_event_at)
                        except SimulationError:
                            break
                        t, model.rhs_error = tj, None
                        status, message = "completed", ""     # the run goes on
                        continue
                    break
                status, message = "failed", sol.message
                break
            model.rhs_error = None
            if sol.status == 0:
                t = t_end
                y = sol.y[:, -1]
                break
            # earliest terminal event
            best = None
            for i, te in enumerate(sol.t_events):
                if len(te) and (best is None or te[0] < best[1]):
                    best = (i, te[0], sol.y_events[i][0])
            i, t, y = best
            y = y.copy()
            if t - t_last <= 1e-12 * max(1.0, abs(t)):
                n_at_instant += 1
            else:
                n_at_instant = 1
            t_last = t
            if n_at_instant > max_events_at_instant:
                status = "too many events"
                message = f"more than {max_events_at_instant} events at t = {t:.12g} s"
                break
            if len(res.events) > max_events:
                status, message = "too many events", f"more than {max_events} events"
                break
            kind, k_or_b = meta[i]
            if kind == "stop":          # issue 11: a scene's stop condition (e.g. lying flat)
                status, message = scene.stop_when[k_or_b][0], scene.stop_when[k_or_b][2]
                break
            if kind == "stiffslip":     # the slip left the stiff range: back to `method`
                continue
            if kind == "stiffbudget":   # DOP853 at its stability limit: LSODA from here
                model.go_implicit = True
                continue
            if kind == "bbtouch":       # issue 10: body-body impact (bodycontact.py)
                model.bb_refire = {k_or_b} if n_at_instant > 1 else set()
                y = bb_impact(model, law, y, t, res, k_or_b, _event_at,
                              getattr(scene, "bb_mode", "simultaneous"))
                continue
            if kind == "bbseam":        # a closed capsule pair's closest point passed a
                # segment end: the forces jump with the bias; the same mode on the new
                # branch unless a contact would pull or leave its cone there (no lock: the
                # branches of y, SEAM_LAG past the seam; the next segment holds them)
                model.bb_lock = {}
                p = scene.body_pairs[k_or_b - len(scene.pairs)]
                if not _isl.seam_mode_holds(model, (p.a, p.b), y):
                    y = _isl.island_event(model, law, y, t, res, (kind, k_or_b), (p.a, p.b),
                                          event_at=_event_at)
                continue
            if kind == "bbgate" and model.phase[k_or_b] == OPEN:
                continue                # (opened by another event at this instant)
            if kind == "bbgate":        # the mode search on the new domain's branches
                model.bb_lock = {}
            if kind.startswith("bb"):   # a closed body pair's lift-off, cone or slip stop
                p = scene.body_pairs[k_or_b - len(scene.pairs)]
                y = _isl.island_event(model, law, y, t, res, (kind, k_or_b), (p.a, p.b),
                                      event_at=_event_at)
                continue
            b = scene.pairs[k_or_b].body if kind not in ("margin", "mnmargin") else k_or_b
            y = _event_at(model, law, b, y, t, res, cause=(kind, k_or_b))
    except SimulationError as e:
        status, message = e.status, str(e)
        if isinstance(e, _OverBudget):
            nfev = e.n
        if log is not None and len(log.t) > 1:
            # the interrupted segment's accepted steps (its dense output is lost with the
            # solver: linear between them)
            steps += len(log.t) - 1
            res._add_segment(log.t, np.array(log.y).T, model, log.dense())
    wall1 = time.perf_counter()
    res._finish(status, message, nfev, steps, wall1 - wall0, t)
    wall2 = time.perf_counter()
    if record is not None:
        from .recording import record_contact
        record_contact(res, record, rate=record_rate)
    wall3 = time.perf_counter()
    # the whole call, as the paper engine's Result.wall_s: the event loop, the output
    # samples (one force solve per sample, not counted in nfev) and the recording
    res.wall_s = wall3 - wall0
    res.timing = {"integration": wall1 - wall0, "results": wall2 - wall1,
                  "recording": wall3 - wall2, "total": wall3 - wall0}
    if progress:
        print(f"  done: {status} at t={res.t_final:.6g} s  nfev={nfev}  "
              f"events={len(res.events)}  wall={res.wall_s:.3g} s", file=sys.stderr, flush=True)
    return res


class _OverBudget(SimulationError):
    """The run's RHS evaluations reached ``max_nfev`` (``n``: the count so far)."""

    def __init__(self, n, t):
        super().__init__("max nfev", f"stopped after max_nfev={n} RHS evaluations in the "
                                     f"segment from t = {t:.6g} s (the steps before are "
                                     "kept)")
        self.n = n


class _Counted:
    """A right-hand side that counts its calls: prints the run's progress to stderr every
    ~2 s of wall time (``progress``) and raises :class:`_OverBudget` past ``limit``."""

    def __init__(self, f, res, nfev0, t_end, progress=False, limit=None):
        self.f, self.res, self.n, self.t_end = f, res, nfev0, t_end
        self.progress, self.limit = progress, limit
        self.t0 = None
        self.last = time.perf_counter()

    def __call__(self, t, y):
        if self.t0 is None:
            self.t0 = t                 # the segment's start
        self.n += 1
        if self.limit is not None and self.n > self.limit:
            raise _OverBudget(self.n - 1, self.t0)
        if self.progress and self.n % 64 == 0 and time.perf_counter() - self.last > 2.0:
            self.last = time.perf_counter()
            print(f"  t={t:.6g}/{self.t_end:g} s  nfev~{self.n}  events={len(self.res.events)}",
                  file=sys.stderr, flush=True)
        return self.f(t, y)


# issue 10: a segment whose island slips slowly (island.stiff_slips) runs STIFF_STEPS DOP853
# steps, then STIFF_METHOD.  LSODA (Adams / BDF, switching on detected stiffness): on the
# slowest property draw and on the ball-falling-on-a-ball test it took 2,826 and 2,904 RHS
# calls, Radau 4,300 and 13,190, BDF 2,482 and 3,808; it moved the final states by <= 4.6e-10
# (BDF 2.1e-9, Radau 1.9e-10).  (Measured with a 101-step budget, Jacobians counted.)
STIFF_METHOD = "LSODA"
STIFF_STEPS = 100
#: a stiff segment whose slip would keep DOP853 at its stability limit for more than this
#: many steps (island._crawl_steps: at the slip's present acceleration, until 2 v_sw) goes
#: to STIFF_METHOD at once, not after STIFF_STEPS DOP853 steps (2026-12-17; the heavy-ball
#: search 0-199: 34 % fewer RHS in all, its median 1,426 -> 1,086, max 13,694 -> 8,265;
#: the block creeping off a block at tan 0.3001, 0.5 s: 1,913 -> 256 RHS)
STIFF_CRAWL = 1000.0
#: RHS calls of a segment sent to STIFF_METHOD by STIFF_CRAWL after which it is redone by
#: the budget rule, DOP853 first (measured healthy ones: 200-1,300 calls)
STIFF_CRAWL_CALLS = 3_000
#: a STIFF_METHOD segment past this many RHS calls is redone with STIFF_FALLBACK (LSODA's
#: segments took <= ~3,000 on every measured case; one crawled at ~3.5e-10 s per call)
STIFF_FALLBACK_CALLS = 6_000
STIFF_FALLBACK = "BDF"

#: a closed contact under the regularised law (friction -mu tau1 v/(|v| + eps_v)) with
#: eps_v below this (m/s) makes its segment STIFF_METHOD's when the method is DOP853: near
#: v = 0 the friction's rate is ~mu g/eps_v, and DOP853 sat at its stability limit there.
#: A ball sliding at 2 m/s (Regularised(0.3, eps_v)): eps_v = 1e-4 took 74,516 RHS and
#: 37 s under DOP853, 839 RHS under LSODA; 1e-6 and below ended at max_nfev 200,000 near t*
#: (an adversarial review), now 801 (1e-6) and 2,478 (1e-9) RHS, 5/7 v0 to 3e-15.  At
#: 1e-3 LSODA also wins (807 against 7,988 RHS) but the threshold keeps today's runs of
#: eps_v >= 1e-3 (the tests' and the README's) as they are
#: (``benchmarks/stiff_and_rocking_checks.py``)
REG_STIFF_EPS_V = 1e-3


def _regularised_stiff(model) -> bool:
    """Whether a closed contact slips under the regularised law with eps_v < REG_STIFF_EPS_V."""
    scene = model.scene
    nc = len(scene.pairs)
    for k in np.nonzero(model.phase == REG)[0]:
        law = (scene.pairs[k].law if k < nc else scene.body_pairs[k - nc].law)
        if float(getattr(law, "eps_v", math.inf)) < REG_STIFF_EPS_V:
            return True
    return False


#: the stiff segments' Jacobian (:func:`_fd_jacobian`): scipy's own rule for its implicit
#: methods (``scipy.integrate._ivp.common.num_jac``: forward differences along the sign of
#: each component's rate, step factors adapted from call to call) with one change, the
#: step's floor: ``factor * max(|y_j|, JAC_SCALE, atol)`` (SI units of y_j: m, 1, m/s,
#: rad/s, J), where scipy's is ``factor * max(|y_j|, atol)``: ~1.5e-20 for the velocities
#: of a body at rest at atol 1e-12, inside the RHS's round-off (~1e-14 m/s^2).  That
#: Jacobian was noise, Newton's iteration failed step after step and held BDF/LSODA at
#: ~1e-6 s (the top block of the stack at tan 0.3001: 70,867 RHS for 3 ms, 168 s).  With
#: this one LSODA takes the rest of a 0.5 s run of it (after a DOP853 budget of
#: STIFF_STEPS) in 41 steps, 291 RHS calls (its 8
#: Jacobians included), the slide 2.4e-10 off the closed form (floors from 1e-8 to 1 gave
#: the same, measured).  LSODA's own Jacobian (ODEPACK's differences, steps scaled by its
#: error weights) had the same fault.  The adapted factors may shrink a step but not below
#: ``sqrt(eps) JAC_SCALE``: scipy's rule measures a difference against the RHS's value at
#: its row, and against a row at ~0 (a body at rest) every difference is "large" (shrunk
#: without that bound: 160 Jacobians in 292 steps on the same run).
JAC_SCALE = 1e-4
_IMPLICIT = ("Radau", "BDF", "LSODA")     # solve_ivp's methods that take a Jacobian
_SQRT_EPS = float(np.finfo(float).eps) ** 0.5
# num_jac's constants (scipy/integrate/_ivp/common.py): a difference below REJECT of the
# RHS's scale is retried with a 10x step; below SMALL (above BIG) the next call's factor
# grows (shrinks) tenfold; factors never fall below MIN_FACTOR
_EPS = float(np.finfo(float).eps)
_DIFF_REJECT, _DIFF_SMALL, _DIFF_BIG = _EPS ** 0.875, _EPS ** 0.75, _EPS ** 0.25
_MIN_FACTOR = 1e3 * _EPS
#: and never above MAX_FACTOR (not in num_jac): a column the RHS does not depend on grows
#: tenfold per call, and a stiff segment whose Newton iteration keeps failing calls for
#: hundreds of Jacobians: its steps overflowed to inf (a capsule pair's slip restarted from
#: rest, LSODA then BDF: 30,000 RHS for no progress)
_MAX_FACTOR = 1e-3


def _fd_jacobian(fun, atol=0.0):
    """``jac(t, y)``: d fun / d y, (n, n), by forward differences (scipy's ``num_jac``
    rule, the step's floor raised to JAC_SCALE and kept by the adapted factors: see
    there).

    A column whose step has no solution (NaN: an island's singular state ahead) is taken
    by the step to the other side.  ``jac.fun`` is ``fun`` remembering its last value:
    given to the solver with ``jac``, the Jacobian at the point the solver has just
    evaluated costs n RHS calls, not n + 1.
    """
    last = [None, None, None]       # t, y, fun(t, y) of the last call through jac.fun
    factor = [None]                 # (n,) step factors, kept from call to call
    floor = max(JAC_SCALE, float(atol))

    def remembered(t, y):
        f = fun(t, y)
        last[:] = [t, np.array(y, dtype=float), f]
        return f

    def jac(t, y):
        y = np.array(y, dtype=float)
        if last[0] == t and np.array_equal(last[1], y):
            f0 = last[2]
        else:
            f0 = fun(t, y)
        n = y.size
        if factor[0] is None or factor[0].size != n:
            factor[0] = np.full(n, _SQRT_EPS)
        fac = factor[0]
        y_scale = np.where(f0 >= 0.0, 1.0, -1.0) * np.maximum(np.abs(y), floor)
        # the adapted factors may shrink a step (a column's difference large against the
        # RHS: kept local), but not below the floor's: against a row whose value is ~0 (a
        # body at rest) every difference is "large", and the steps fell back to round-off
        h_min = _SQRT_EPS * floor
        J = np.empty((n, n))
        yy = y.copy()

        def diff(j, fj):
            """(h, f(y + h e_j) - f0, max |diff|, its scale) for the step fj * y_scale_j,
            at least h_min in size."""
            step = fj * y_scale[j]
            yy[j] = y[j] + math.copysign(max(abs(step), h_min), step)
            h = yy[j] - y[j]
            fn = fun(t, yy)
            yy[j] = y[j]
            d = fn - f0
            if not np.all(np.isfinite(d)):
                return h, d, math.nan, math.nan
            i = int(np.argmax(np.abs(d)))
            return h, d, abs(d[i]), max(abs(f0[i]), abs(fn[i]))

        for j in range(n):
            h, d, md, sc = diff(j, fac[j])
            if not math.isfinite(md):
                h, d, md, sc = diff(j, -fac[j])
            elif md < _DIFF_REJECT * sc:
                h2, d2, md2, sc2 = diff(j, 10.0 * fac[j])
                if math.isfinite(md2) and md * sc2 < md2 * sc:
                    fac[j] *= 10.0
                    h, d, md, sc = h2, d2, md2, sc2
            J[:, j] = d / h
            if md < _DIFF_SMALL * sc:
                fac[j] *= 10.0
            elif md > _DIFF_BIG * sc:
                fac[j] *= 0.1
            fac[j] = min(max(fac[j], _MIN_FACTOR), _MAX_FACTOR)
        return J
    jac.fun = remembered
    return jac


class _Fallback(Exception):
    """A stiff segment over its budget of RHS calls (engine.STIFF_FALLBACK_CALLS)."""


class _StepBudget:
    """A terminal event that ends a segment at the end of its ``n``-th accepted step.

    solve_ivp evaluates an event once at the segment start and once at each accepted
    step's end (and, in a root search, only the events that changed sign); after
    ``n`` steps it returns ``t_trip - t`` with ``t_trip`` that step's end: a sign change
    whose root is the step end itself.  Until then it is 1 (no event, no effect on the
    integration: a run within the budget is bit-identical to one without it).
    """

    terminal, direction = True, -1.0

    def __init__(self, n):
        self.n, self.calls, self.t_trip = int(n), 0, None

    def __call__(self, t, y):
        if self.t_trip is None:
            self.calls += 1
            if self.calls > self.n:     # call 1 is at the segment start, call n + 1 at step n
                self.t_trip = float(t)
            else:
                return 1.0
        return self.t_trip - float(t)


def _at_step_ends(event, log):
    """``event`` evaluated at a step's ends on the step's own states (``log``'s).

    solve_ivp detects a sign change from the event's values at the accepted steps, then
    root-searches it on the dense output, starting from its values there at the two ends.
    LSODA's interpolant does not return a step's state exactly at its ends, so an event
    at ~0 there (4.5e-16 against the step's own value of the other sign: a ground-pair
    draw) had no sign change for brentq ("f(a) and f(b) must have different signs").
    """
    def at(t, y):
        if log.t:
            if t == log.t[-1]:
                y = log.y[-1]
            elif len(log.t) > 1 and t == log.t[-2]:
                y = log.y[-2]
        return event(t, y)
    at.event = event
    at.terminal = getattr(event, "terminal", False)
    at.direction = getattr(event, "direction", 0.0)
    return at


class _StepLog:
    """A non-terminal event that never fires: it holds the segment's accepted steps.

    solve_ivp evaluates an event at the segment's start and at each accepted step's end,
    and in a root search only the events that changed sign (this one never does), so
    ``t``, ``y`` are the steps exactly; it changes nothing in the integration.
    """

    def __init__(self):
        self.t, self.y = [], []

    def __call__(self, t, y):
        self.t.append(float(t))
        self.y.append(np.array(y, dtype=float))
        return 1.0

    def dense(self):
        """``y(t)`` linear between the steps (s -> state), for the samples of a
        recording inside an interrupted segment."""
        T, Y = np.array(self.t), np.array(self.y)

        def at(t):
            i = min(max(int(np.searchsorted(T, t)), 1), len(T) - 1)
            w = (t - T[i - 1]) / (T[i] - T[i - 1]) if T[i] > T[i - 1] else 1.0
            return (1.0 - w) * Y[i - 1] + w * Y[i]
        return at


def _make_events(model: _Model, y):
    scene, tol = model.scene, model.tol
    cache = {}

    def solved(b, t, yy):
        key = (b, t, yy.tobytes())
        if key not in cache:
            if len(cache) > 64:
                cache.clear()
            cache[key] = model.solve(b, yy, want_margin=red[b])
        return cache[key]

    red, cheap = [], []
    lever = {}      # issue 11: |r| of each closed contact, m (scale of its couples)
    kin0 = {}
    for b in range(scene.nb):
        _, cks0, s0 = model.solve(b, y)
        kin0[b] = cks0
        lever.update({k: float(np.linalg.norm(c.r)) for k, c in cks0.items()})
        red.append(s0.redundant)
        # a redundant body whose minimum-norm forces are admissible watches their margin
        # (cheap); only once that fails does it watch the conic margin over all forces
        cheap.append(s0.redundant and bool(s0.closed)
                     and min(_margins(scene, s0, s0.tau).values()) > 1e-9 * s0.scale)
    events, meta = [], []

    def add(fn, kind, idx):
        fn.terminal = True
        fn.direction = -1.0
        events.append(fn)
        meta.append((kind, idx))

    for b in range(scene.nb):
        closed = model.closed_list(b)
        cks0 = kin0[b]
        if red[b] and cheap[b]:
            add(lambda t, yy, b=b: _min_margin(scene, model.solve(b, yy)[2]), "mnmargin", b)
        elif red[b]:
            add(lambda t, yy, b=b: solved(b, t, yy)[2].margin, "margin", b)
        for k, ph, e in closed:
            lw = scene.pairs[k].law
            if not red[b]:
                add(lambda t, yy, b=b, k=k: solved(b, t, yy)[2].tau[k][0] / solved(b, t, yy)[2].scale,
                    "lift", k)
                if ph == STICK and math.isfinite(lw.mu_s):
                    add(lambda t, yy, b=b, k=k, mu=lw.mu_s: _cone(solved(b, t, yy)[2], k, mu),
                        "cone", k)
            if ph == SLIP and e is not None:
                # the slip stops (w . d through 0) or, fast, turns ~60 deg from d
                # (island._slip_turn): past 90 deg sign(w . d) flips the held friction, and a
                # turning slip held on that line re-aimed every ~1e-7 s (a light spinning
                # ellipsoid on the ground: 446 re-aims in 0.5 ms, 71,000 RHS for 2 ms)
                # A slip already through its stop at the segment start (its zero at the same
                # instant as another event, handled first: round-off can leave it at -2e-16
                # m/s) would never cross 0, and the friction held past the stop drives it
                # on: island.SLIPSTOP_FLOOR (1e-14 m/s) below its start value it fires at once
                d = e.copy()
                f0 = _isl._slip_turn(cks0[k].w, d) if k in cks0 else 1.0
                floor = 0.0 if f0 > 0.0 else f0 - _isl.SLIPSTOP_FLOOR
                add(lambda t, yy, b=b, k=k, d=d, fl=floor:
                    _isl._slip_turn(solved(b, t, yy)[1][k].w, d) - fl, "slipstop", k)
            mu_r, mu_d, _ = torque_elements(lw)
            rph, sph = model.tphase[k]
            ell = max(mu_r, mu_d, lever.get(k, 0.0))
            if rph == STICK:        # issue 11: the rolling couple reaches mu_r tau1
                add(lambda t, yy, b=b, k=k, mu=mu_r, ell=ell:
                    _tmargin(solved(b, t, yy)[2], k, mu, "roll", ell, tol.force), "rollslip", k)
            elif rph == SLIP and model.tnear[k]:   # omega_t reverses along the held d
                d = model.tdir[k].copy()
                # a roll slipping from rest starts at omega_t . d = 0 exactly: the first
                # steps' round-off below 0 fired it at its own start for ever (a stool on
                # RollingSpin feet, its slip by LSODA: "too many events" at t = 0); as
                # slipstop's floor, 1e-14 rad/s below a start value <= 0
                f0 = float(cks0[k].wt @ d) if k in cks0 else 1.0
                floor = 0.0 if f0 > 0.0 else f0 - _isl.SLIPSTOP_FLOOR
                add(lambda t, yy, b=b, k=k, d=d, fl=floor:
                    float(solved(b, t, yy)[1][k].wt @ d) - fl, "rollstop", k)
            elif rph == SLIP:       # |omega_t| falls to W_NEAR: hold the direction
                add(lambda t, yy, b=b, k=k: float(np.linalg.norm(solved(b, t, yy)[1][k].wt))
                    - W_NEAR, "rollnear", k)
            if sph == STICK:
                add(lambda t, yy, b=b, k=k, mu=mu_d, ell=ell:
                    _tmargin(solved(b, t, yy)[2], k, mu, "spin", ell, tol.force), "spinslip", k)
            elif sph == SLIP:
                sg = float(model.tsign[k])
                add(lambda t, yy, b=b, k=k, sg=sg: solved(b, t, yy)[1][k].wn * sg, "spinstop", k)
        for k in model.body_pairs[b]:
            if model.phase[k] == OPEN:
                pair = scene.pairs[k]
                bk = BodyKin(scene, b, y)
                ck0 = ContactKin(pair, bk)
                g0 = ck0.gap
                floor = min(g0, 0.0) - 1e-12
                if g0 > 0.0:
                    floor = 0.0     # the touch-down at gap = 0 itself (issue 10: apex heights)
                elif float(ck0.n @ ck0.vc) > tol.v:
                    # separating (after a rebound, issue 10): a floor 1e-12 m below the last
                    # event's gap would let every bounce start 1e-12 m lower than the one
                    # before; a few ulps of the contact point's coordinates suffice to keep
                    # the event function positive at the segment start
                    ulp = float(np.abs(ck0.P).max()) + float(np.abs(pair.plane.point).max())
                    if ulp == 0.0:   # contact point and plane point at the origin: a floor
                        ulp = float(np.abs(bk.x).max()) or 1.0  # of 0 fires at once (issue 10);
                        # all at the origin: 1 m's ulps (1.8e-15 m)
                    floor = min(g0, 0.0) - 8 * np.finfo(float).eps * ulp
                add(lambda t, yy, b=b, pair=pair, floor=floor:
                    ContactKin(pair, BodyKin(scene, b, yy)).gap - floor, "touch", k)
    _isl.island_events(model, y, add)               # issue 10: closed body pairs
    _isl.seam_events(model, y, add)                 # a closed capsule pair's branch changes
    # issue 11: scene.stop_when = [(status, fn(t, y) -> float, message)]: the run stops
    # with that status where fn falls through zero
    for j, (_, fn, _) in enumerate(getattr(scene, "stop_when", ())):
        add(lambda t, yy, fn=fn: fn(t, yy), "stop", j)
    nc = len(scene.pairs)
    held = {p.group for p in getattr(scene, "body_pairs", ())     # split pairs in contact
            if p.group is not None and model.phase[nc + p.index] != OPEN}
    for p in getattr(scene, "body_pairs", ()):      # issue 10: body-body gaps
        if model.phase[nc + p.index] != OPEN:
            continue
        g0, n0 = bb_kin(scene, p, y)[:2]
        floor = 0.0 if g0 > 0.0 else g0 - 1e-12
        if p.group is not None and (p.group in held or gate_out(scene, p, y) > 0.0):
            # a split capsule pair's sub-pair outside its domain, or with another sub-pair
            # of its pair closed: its gap reaches the closed one's (~0) at a domain
            # boundary, tangentially or with a kink, where a root of the plain gap is
            # round-off; 1e-12 m below it the root lies inside its domain (a real second
            # contact, e.g. a line contact's other end coming down, is late by 1e-12 m)
            floor = min(g0, 0.0) - 1e-12
        if p.index in model.bb_refire and g0 <= tol.gap:
            # the touch fired again at the instant of the last one with the pair separating
            # (a slow rebound, gap 0 to round-off): with a floor of 0 the root search lands
            # on the segment start over and over ("too many events"); 1e-12 m below it
            floor = min(g0, 0.0) - 1e-12
        add(lambda t, yy, p=p, n0=n0, floor=floor: bb_event_gap(scene, p, yy, n0) - floor,
            "bbtouch", p.index)
    return events, meta


def _min_margin(scene, sol):
    m = _margins(scene, sol, sol.tau)
    return min(m.values()) / sol.scale if m else math.inf


def _cone(sol, k, mu):
    t = sol.tau[k]
    if sol.sigma and k in sol.sigma:    # Contensou (issue 11): the ball over (F_t, T_n / r_c)
        return (mu * t[0] - math.hypot(t[1], t[2], sol.sigma[k])) / sol.scale
    return (mu * t[0] - math.hypot(t[1], t[2])) / sol.scale


def _tmargin(sol, k, mu, which, ell, ftol):
    """(mu tau1 - |couple|) / (scale ell) of a sticking rolling or spin element (issue 11);
    ``ell`` (m) = max(mu_r, mu_d, |r|) keeps a tiny bound's margin at its physical size."""
    c = sol.roll.get(k, np.zeros(3)) if which == "roll" else sol.spin.get(k, 0.0)
    # + Tolerances.force: the switch fires where _torque_modes' own test fails
    return (mu * sol.tau[k][0] - float(np.linalg.norm(c))) / (sol.scale * ell) + ftol


def _event_at(model: _Model, law, b, y, t, res, cause, initial=False, island_ok=True):
    """Resolve an event of body ``b`` at ``(t, y)``: impact, then the new mode; record events."""
    scene, tol = model.scene, model.tol
    if island_ok and getattr(scene, "body_pairs", None) and _isl.has_island(model, b, y):
        # issue 10: b is joined to other bodies by closed or touching body pairs
        return _isl.island_event(model, law, y, t, res, cause, (b,), initial, _event_at)
    if cause and cause[0] == "mnmargin":
        # the minimum-norm forces left a cone: does any distribution still hold?
        _, _, s1 = model.solve(b, y, want_margin=True)
        if s1.margin > tol.force:
            return y          # yes: same mode, the next segment watches the conic margin
        cause = ("margin", b)
    bk, cks = model.kin(b, y, all_pairs=True)
    o = BODY_STATES * b
    body = scene.bodies[b]
    old = {k: int(model.phase[k]) for k in model.body_pairs[b]}
    cand = [k for k in model.body_pairs[b]
            if model.phase[k] != OPEN or cks[k].gap <= tol.gap]
    # ---- impact: a candidate approaching its plane
    approach = {k: float(cks[k].n @ cks[k].vc) for k in cand}
    vmin = min(approach.values()) if approach else 0.0
    impacted = set()
    if vmin < -tol.v:
        E0 = energy(scene, y)
        u_plus, ph_v, imp = law.resolve(scene, b, bk, cks, cand, tol)
        y[o + 7:o + 10] = u_plus[:3]
        y[o + 10:o + 13] = bk.R.T @ u_plus[3:]
        dE = E0 - energy(scene, y)
        if dE < -1e-9 * max(abs(E0), 1.0):
            raise SimulationError("impact", f"impact law {law.name} created energy {-dE:.3g} J")
        y[-1] += dE
        extra = getattr(law, "info", None) or {}   # issue 10: the law's own event details
        for k, (ph, e) in ph_v.items():
            if ph != OPEN and approach[k] < -tol.v:
                impacted.add(k)
                kind = "impact" if -approach[k] > tol.v_impact else "touch-down"
                info = {"approach_speed": -approach[k], "impulse": imp[k].tolist(),
                        "through": PHASE_NAMES[ph], "energy_lost": dE, **extra.get(k, {})}
                res.events.append(ContactEvent(t, kind, scene.pairs[k].name, body.name,
                                               scene.pairs[k].plane.name, info))
                if info.get("closes"):
                    res.events.append(ContactEvent(
                        t, "rest", scene.pairs[k].name, body.name, scene.pairs[k].plane.name,
                        {"approach_speed": -approach[k], "v_rest": info.get("v_rest"),
                         "why": "approach speed below v_rest: the contact closes (Zeno guard)"}))
        bk, cks = model.kin(b, y, all_pairs=True)
        if REST_COLLAPSE_BODY and -vmin < _isl.V_REST:
            rest_at = [k for k in cand if approach[k] >= -tol.v]
            if rest_at:
                y = _rest_collapse_body(model, b, y, t, res, rest_at)
                bk, cks = model.kin(b, y, all_pairs=True)
    # ---- candidates: touching and not separating (a contact leaving its plane with a
    # normal speed, e.g. after an impact elsewhere on the body, is open)
    cand = [k for k in model.body_pairs[b]
            if (model.phase[k] != OPEN or cks[k].gap <= tol.gap)
            and float(cks[k].n @ cks[k].vc) <= tol.v]
    # ---- a slip where friction is unbounded (mu_k = inf: rolling without slipping) has no
    # finite force; at an impact it sticks through, but a contact closed while slipping
    # with no approach speed would need an impulse with no normal part (outside every cone
    # but the infinite one, inf * 0): refused with the contact's name, not a NaN solve
    for k in cand:
        lw = scene.pairs[k].law
        if not (lw.kind == "coulomb" and math.isinf(lw.mu_k)):
            continue
        sp = float(np.linalg.norm(cks[k].w))
        if sp > tol.v:
            msg = (f"contact {scene.pairs[k].name!r} slips at {sp:.3g} m/s with mu = inf: "
                   f"unbounded friction has no force on a slip (start it without slip, "
                   f"e.g. add(..., rolling=True), or give a finite mu)")
            if initial:
                raise ParameterError("law", f"Coulomb(mu_s={lw.mu_s}, mu_k={lw.mu_k})", msg)
            raise SimulationError("infinite friction", msg)
    # ---- mode search at the acceleration level
    phases = {}
    for k in cand:
        ph = model.phase[k]
        if ph == OPEN or ph == STICK:
            phases[k] = initial_phase(scene.pairs[k], cks[k], tol)
        else:
            phases[k] = (int(ph), None if not np.any(model.dref[k]) else model.dref[k].copy())
            if ph == SLIP and phases[k][1] is not None:
                vt = cks[k].w
                sp = float(np.linalg.norm(vt))
                if sp > tol.v:
                    phases[k] = (SLIP, vt / sp)
                else:
                    phases[k] = initial_phase(scene.pairs[k], cks[k], tol)
    prefer_open = [cause[1]] if cause and cause[0] == "lift" else []
    if cause and cause[0] in ("lift", "margin"):
        prefer_open += [k for k in cand if model.phase[k] != OPEN and k not in prefer_open]
    if cause and cause[0] in ("cone", "margin"):
        # the sticking force reached its cone: start the contact(s) at the boundary
        # slipping, opposite to the force (the margin is falling through zero; at the
        # instant itself stick is only marginally consistent)
        _, _, s0 = model.solve(b, y, want_margin=True)
        marg = {k: _cone(s0, k, scene.pairs[k].law.mu_s)
                for k, ph, e in s0.closed if ph == STICK and math.isfinite(scene.pairs[k].law.mu_s)}
        if cause[0] == "cone":
            tight = [cause[1]]
        else:
            m0 = min(marg.values()) if marg else 0.0
            tight = [k for k, v in marg.items() if v <= m0 + 1e-6]
        for k in tight:
            t_ = s0.tau[k]
            e_ = stick_dir(scene, s0, k)
            if e_ is not None and t_[0] > tol.force * s0.scale:
                phases[k] = (SLIP, e_)
    rest = None
    if cause and cause[0] == "slipstop":
        k = cause[1]
        vt = cks[k].w
        sp = float(np.linalg.norm(vt))
        if sp > 100 * tol.v:   # the direction turned: re-reference, no phase change
            model.dref[k] = vt / sp
            return y
        lw = scene.pairs[k].law
        if (_isl.SLOW_STOP_FROM_REST and k in phases and sp <= model.v_dir
                and not (lw.frictionless or lw.mu_s == 0.0)):
            # as island_event's: below v_dir the friction is held along d, and a slip
            # there turned by 90 deg at each stop, re-aimed every ~3e-8 s for ever (a light
            # spinning ellipsoid on the ground at 1e-7 m/s: 46,000 RHS in 0.1 ms); Coulomb's
            # answer at ~0 speed is the mode from rest: stick if the cone holds, else slip
            phases[k] = (STICK, None)
            rest = k
    told = model.tphase.copy()
    if model.has_tq:
        r = _torque_cause(model, b, y, cks, cand, cause)
        if r == "rereferenced":
            return y
    try:
        new, sol = find_mode(scene, b, bk, cks, cand, phases, tol, "acc", prefer_open,
                             tq=model.tq(b, cks))
    except SimulationError as err:
        # the Painleve paradox: no consistent force at the acceleration level (a slip
        # with A_nn <= 0); resolved, where possible, by a tangential impact (once)
        if err.status not in JAM_STATUSES or (cause and cause[0] == "tangential"):
            raise
        y2 = tangential_impact(model, b, bk, cks, cand, y, t, res, err)
        if y2 is None:
            raise
        return _event_at(model, law, b, y2, t, res, cause=("tangential", b), initial=initial,
                         island_ok=False)
    if model.has_tq:
        new, sol = _torque_modes(model, b, bk, cks, cand, phases, new, sol, prefer_open)
    for k in model.body_pairs[b]:
        ph, e = new.get(k, (OPEN, None))
        model.phase[k] = ph
        model.dref[k] = 0.0 if e is None else e
        if ph == SLIP and e is None and scene.pairs[k].law.mu_k > 0:
            vt = cks[k].w
            sp = float(np.linalg.norm(vt))
            if sp > 0:
                model.dref[k] = vt / sp
    # ---- contacts that start sticking: start them at rest (no creep)
    zero = [k for k in model.body_pairs[b] if model.phase[k] == STICK and old[k] != STICK
            and scene.pairs[k].law.mu_s > 0.0
            and 0.0 < float(np.linalg.norm(cks[k].w)) <= model.v_dir]
    if rest is not None and model.phase[rest] == SLIP:    # slips again, from rest along e
        zero.append(rest)
    # ---- contacts that close with a normal speed left (below Tolerances.v, so they count
    # as touching): the closed rows hold a_n = 0, and that speed would stay as a drift off
    # (or into) the plane with the normal force working on it (a bounce with v_rest = 0
    # ending at 7.9e-9 m/s: the gap grew to 1.5e-7 m in 20 s, E_diss fell 1.4e-6 J)
    closing = [k for k in model.body_pairs[b] if model.phase[k] != OPEN and old[k] == OPEN
               and float(cks[k].n @ cks[k].vc) != 0.0]
    if zero or closing:
        y = _zero_slip_body(model, b, zero, y, closing)
    # ---- named events
    for k in model.body_pairs[b]:
        a, n = old[k], int(model.phase[k])
        if a == n and not initial:
            continue
        pair = scene.pairs[k]
        info = {}
        if n != OPEN:
            info["tau"] = sol.tau[k].tolist() if k in sol.tau else None
        kinds = switch_kinds(a, n, initial, pair.law.mu_k, touch_down=k not in impacted)
        for kind in kinds:
            res.events.append(ContactEvent(t, kind, pair.name, body.name, pair.plane.name, info))
    if model.has_tq:    # issue 11: the torque elements' phase changes
        for k in model.body_pairs[b]:
            pair = scene.pairs[k]
            for j, nm in ((0, "roll"), (1, "spin")):
                a, n = int(told[k, j]), int(model.tphase[k, j])
                if n and (a != n or initial):
                    res.events.append(ContactEvent(t, f"{nm}-{PHASE_NAMES[n]}", pair.name, body.name,
                                                   pair.plane.name, {}))
    return y


#: the single-body Zeno guard of :func:`_rest_collapse_body` on (False: the impact's own
#: velocities stand; a test compares)
REST_COLLAPSE_BODY = True


def _rest_collapse_body(model, b, y, t, res, rest_at):
    """After an impact of body ``b`` arriving slower than ``island.V_REST`` (1e-3 m/s): the
    contacts ``rest_at`` that were at rest on their planes (closed or touching, normal speed
    within ``Tolerances.v``) and that the impulse left separating slower than ``V_REST``
    are closed at rest (:func:`island.close_at_rest`, the islands' guard on the body alone:
    one least-energy normal impulse, its kinetic energy ``1/2 lam^T G lam >= 0`` to E_diss,
    a ``rest`` event per contact; the impulse may pull, by at most the contact's effective
    mass times its speed).

    A two-point rocking Zeno sequence.  The tippe top lying on its side after inverting
    (ball and peg on the ground, both slipping): each inelastic impact of the ball lifted
    the peg *faster* than the ball arrived (1.11x, the friction impulse's lever) and the
    peg's impact lifted the ball (0.75x); the approach speeds fell by only 0.84 per cycle,
    down to ~5e-8 m/s where the event tolerances held them, and the run ended ``too many
    events`` (10,000 events, 135,090 RHS, 176 s) at 3.338 s.  The limit of such a sequence
    has both contacts at rest; from there the mode search decides from the accelerations
    whether one opens.  Contacts that arrived with speed keep their own impact law's
    rebound (a bouncing body's ``v_rest``)."""
    return _isl.close_at_rest(model, y, t, res, (b,), eligible=rest_at,
                              why="left separating slower than V_REST by a rest-speed impact "
                                  "elsewhere on the body: closed at rest (Zeno guard)")


#: a dynamic jam (an island's slip whose normal compliance falls to 0 during a segment,
#: its normal force growing without bound) ends in an impact without collision, the
#: tangential impact of :func:`island.island_event` (cause "jam"), and the run goes on;
#: False: the run stops there with status "painleve" (the located stop of before)
JAM_IMPACT = True

#: mode-search failures a tangential impact may resolve (Painleve: a slip whose normal
#: compliance A_nn <= 0, or no open / stick / slip assignment consistent)
JAM_STATUSES = ("painleve", "no consistent mode")


def tangential_impact(model, b, bk, cks, cand, y, t, res, err):
    """``y`` after a tangential impact of body ``b`` at its closed contacts, or None.

    The Painleve paradox (Painleve 1895; Genot & Brogliato 1999; Stewart 1997): a
    contact slipping with friction whose normal compliance ``A_nn`` (1/kg) is <= 0 has
    no consistent force at the acceleration level.  Rigid-body dynamics then admits an
    impulse with no approach speed (an "impact without collision"): the perfectly
    inelastic Coulomb impact of :class:`InelasticCoulomb` at the velocity level, with
    every slipping candidate started sticking.  For the classical rod its sticking
    impulse ``P = -D^-1 v`` (``D`` the contact's 3x3 Delassus matrix, ``v`` the slip
    velocity) has ``P_n > 0`` and lies in the cone ``|P_t| <= mu P_n`` exactly when
    ``A_nn <= 0`` along the slip, so the impulse exists where the forces do not.  A
    sticking end loses ``1/2 v . D^-1 v >= 0`` J.

    Returns None (and the caller keeps ``err``) when no contact slips with friction, or
    when the velocity-level search gives no normal impulse (nothing to resolve).  The
    event ``tangential impact`` carries the impulse (N s on (n, t1, t2)), the phase it
    ends in, the energy lost (J) and the acceleration-level failure it resolved.
    """
    scene, tol = model.scene, model.tol
    slipping = [k for k in cand if scene.pairs[k].law.mu_k > 0
                and float(np.linalg.norm(cks[k].vt)) > tol.v]
    if not slipping:
        return None
    try:
        u_plus, ph_v, imp = InelasticCoulomb().resolve(scene, b, bk, cks, cand, tol)
    except SimulationError:
        return None
    body = scene.bodies[b]
    vmax = max(float(np.linalg.norm(cks[k].vc)) for k in cand)
    pmin = 1e-9 * body.mass * max(vmax, tol.v)       # N s: below it, no impulse at all
    hit = [k for k in imp if float(imp[k][0]) > pmin]
    if not hit:
        return None
    y0, y = y, y.copy()
    o = BODY_STATES * b
    y[o + 7:o + 10] = u_plus[:3]
    y[o + 10:o + 13] = bk.R.T @ u_plus[3:]
    dE = _impact_loss(scene, y0, y, "tangential impact")   # (only speeds change: kinetic)
    y[-1] += dE
    for k in hit:
        pair = scene.pairs[k]
        res.events.append(ContactEvent(t, "tangential impact", pair.name, body.name,
                                       pair.plane.name,
                                       {"impulse": imp[k].tolist(),
                                        "through": PHASE_NAMES[ph_v[k][0]],
                                        "slip_speed": float(np.linalg.norm(cks[k].vt)),
                                        "energy_lost": dE, "resolves": str(err)}))
    return y


def _zero_slip_body(model, b, zero, y, closing=()):
    """``y`` with the residual slip of body ``b``'s contacts ``zero`` removed, in one
    least-energy impulse on the body (:func:`island.least_energy_impulse`) that leaves
    their normal speeds and the other closed contacts' held velocities as they are; the
    kinetic energy it takes is added to E_diss.

    A contact enters stick at the located ``stick`` event with its slip zero only to the
    event tolerances: what the slip left across its held direction, up to ``Tolerances.v``
    (1e-8 m/s; 2e-9 to 9e-9 m/s on a ball thrown across an incline with spin).  Sticking
    holds ``a_t = 0``, so that residual would stay as a creep for as long as the contact
    sticks, the sticking force working on it.  The single-body counterpart of
    :func:`island._zero_slip` (the body as a one-body island), with the torque elements.

    Rows held (each with its velocity change 0): the normal speed of every closed contact;
    the slip of every other sticking contact; the angular rates of sticking rolling and
    spin elements (issue 11).  Rows zeroed: the slip ``v_t`` (m/s) of each contact in
    ``zero`` (and, for a Contensou law, its spin ``omega . n``, rad/s, part of its
    generalised slip ``w``), and the normal speed of each contact in ``closing`` (one that
    closes while still moving along its normal by less than ``Tolerances.v``).  Rows act
    on ``u = (v, omega)`` (world, m/s, rad/s)."""
    scene = model.scene
    ik = _isl.IslandKin(model, (b,), y, keys=set(model.body_pairs[b]))
    zeros3 = np.zeros(3)
    rows, target = [], []

    def ang(d):                         # d . omega
        return np.concatenate([zeros3, d])

    for k in model.body_pairs[b]:
        ph = int(model.phase[k])
        if ph == OPEN:
            continue
        r = ik.rows[k]
        rows.append(r.n @ r.J)
        target.append(-float(r.n @ r.vc) if k in closing else 0.0)
        rc = getattr(r.law, "r_c", 0.0)
        if k in zero:
            rows += [r.t1 @ r.J, r.t2 @ r.J]
            target += [-float(r.t1 @ r.vc), -float(r.t2 @ r.vc)]
            if rc:
                rows.append(ang(r.n))
                target.append(-ik.cks[k].wn)
        elif ph == STICK:
            rows += [r.t1 @ r.J, r.t2 @ r.J]
            target += [0.0, 0.0]
        if model.has_tq:
            if model.tphase[k, 0] == STICK:
                rows += [ang(r.t1), ang(r.t2)]
                target += [0.0, 0.0]
            if model.tphase[k, 1] == STICK and not (k in zero and rc):
                rows.append(ang(r.n))
                target.append(0.0)
    return _isl.least_energy_impulse(model, ik, np.array(rows), target, y)[0]


#: rad/s: a slipping rolling element below this angular speed holds its direction
W_NEAR = 1e-6


def _torque_init(model, k, ck):
    """Phases of contact k's rolling and spin elements when it closes (issue 11)."""
    mu_r, mu_d, _ = torque_elements(model.scene.pairs[k].law)
    wtol = model.tol.v          # rad/s: angular speeds below this count as zero
    if mu_r:
        sp = float(np.linalg.norm(ck.wt))
        model.tphase[k, 0] = STICK if sp <= wtol else SLIP
        model.tdir[k] = ck.wt / sp if sp > wtol else 0.0
        model.tnear[k] = sp <= W_NEAR
    if mu_d:
        model.tphase[k, 1] = STICK if abs(ck.wn) <= wtol else SLIP
        model.tsign[k] = math.copysign(1.0, ck.wn) if abs(ck.wn) > wtol else 0.0


def _torque_cause(model, b, y, cks, cand, cause):
    """Prepare the torque elements for an event: close new ones, handle their own events."""
    for k in cand:
        if model.phase[k] == OPEN and not model.tphase[k].any():
            _torque_init(model, k, cks[k])
    if not cause:
        return None
    kind, k = cause
    wtol = model.tol.v
    if kind == "rollnear":      # near a stop: hold the direction, watch its reversal
        sp = float(np.linalg.norm(cks[k].wt))
        model.tdir[k] = cks[k].wt / sp if sp > 0 else model.tdir[k]
        model.tnear[k] = True
        return "rereferenced"
    if kind == "rollstop":
        sp = float(np.linalg.norm(cks[k].wt))
        if sp > 100 * wtol:     # the rolling direction turned: re-reference
            model.tdir[k] = cks[k].wt / sp
            model.tnear[k] = sp <= W_NEAR
            return "rereferenced"
        model.tphase[k, 0] = STICK          # try sticking; _torque_modes checks the bound
    elif kind == "spinstop":
        model.tphase[k, 1] = STICK
    elif kind in ("rollslip", "spinslip"):
        # the sticking couple reached its bound: slip opposite it
        s0 = model.solve(b, y)[2]
        if kind == "rollslip":
            c = s0.roll.get(k, np.zeros(3))
            nc_ = float(np.linalg.norm(c))
            if nc_ > 0:
                model.tphase[k, 0] = SLIP
                model.tdir[k] = -c / nc_
                model.tnear[k] = True
        else:
            c = s0.spin.get(k, 0.0)
            if c != 0.0:
                model.tphase[k, 1] = SLIP
                model.tsign[k] = -math.copysign(1.0, c)
    return None


def _torque_modes(model, b, bk, cks, cand, phases, new, sol, prefer_open):
    """Force modes and torque-element phases consistent together (issue 11).

    A sticking element whose couple exceeds ``mu tau1`` slips opposite the couple;
    an element marked to slip (its event fired) takes that direction; the force mode
    is searched again after each change (at most 10 rounds)."""
    scene, tol = model.scene, model.tol
    for _ in range(10):
        changed = False
        for k in model.body_pairs[b]:
            if new.get(k, (OPEN,))[0] == OPEN:
                model.tphase[k] = 0
                continue
            if not model.tphase[k].any():
                _torque_init(model, k, cks[k])
                changed = changed or model.tphase[k].any()
            mu_r, mu_d, _ = torque_elements(scene.pairs[k].law)
            t1 = sol.tau[k][0]
            for j, mu in ((0, mu_r), (1, mu_d)):
                ph = model.tphase[k, j]
                if not mu or ph == SLIP:
                    continue
                c = (sol.roll or {}).get(k, np.zeros(3)) if j == 0 else np.array(
                    [(sol.spin or {}).get(k, 0.0)])
                nc_ = float(np.linalg.norm(c))
                # couple tolerance at the body's size (not mu's: a bound far below the
                # round-off of the couple would chatter between stick and slip)
                ell = max(mu_r, mu_d, float(np.linalg.norm(cks[k].r)))
                if ph == STICK and nc_ > mu * t1 + tol.force * sol.scale * ell:
                    model.tphase[k, j] = SLIP
                    if j == 0:
                        model.tdir[k] = -c / nc_ if nc_ > 0 else 0.0
                        model.tnear[k] = True
                    else:
                        model.tsign[k] = -math.copysign(1.0, c[0])
                    changed = True
        if not changed:
            return new, sol
        new, sol = find_mode(scene, b, bk, cks, cand, {k: new.get(k, phases.get(k))
                                                       for k in cand}, tol, "acc", prefer_open,
                             tq=model.tq(b, cks))
    raise SimulationError("no consistent mode", f"body {scene.bodies[b].name!r}: torque "
                          "elements' phases did not settle in 10 rounds")
