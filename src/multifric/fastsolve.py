"""A compiled DOP853 integration loop for the unified system (method ``"DOP853c"``).

scipy's ``DOP853`` spends ~10 us of Python per stage around a right-hand
side that now costs well under 1 us (:mod:`multifric._kernel`), and the
event loop adds ~4 Python event evaluations per step.  This module runs the
same Dormand-Prince 8(5,3) method -- scipy's coefficients, error norm and
step-size control, so the accepted steps match scipy's -- in one numba loop
that calls the kernel directly, and guards the laws' event functions in
compiled code:

* Each ``step()`` of :class:`CompiledDOP853` is a *macro step*: as many
  internal steps as run without any event function changing sign (checked
  at the step end and at ``event_substeps - 1`` interior points of each
  step, on the cubic Hermite interpolant of the step's end values and
  slopes, which costs no right-hand-side evaluation).  The step in which a
  sign change shows is returned on its own by the next ``step()``, so the
  engine's own scan and bisection (on the 7th-order dense output) see it
  exactly as with scipy.
* A step whose event samples turn toward zero without changing sign
  (:func:`turn_toward_zero`) is handed back the same way, so the engine can
  refine the extremum on the dense output (a shallow crossing and back
  between two samples is not stepped over).
* Dense output is lazy: the three extra stages of DOP853's interpolant are
  computed (and counted in ``nfev``) only for the internal steps where the
  solution is actually sampled.

This needs every armed event to carry a compiled descriptor
(:attr:`multifric.laws.EventSpec.numeric`) and the scene to have compiled
body and law descriptors; otherwise each macro step is one internal step,
still compiled, and the engine evaluates events in Python as usual.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _aot
from . import _kernel as _K
from .errors import SimulationError

__all__ = ["CompiledDOP853", "MacroStepSolver", "event_descriptor", "EV_TAU1", "EV_CONE",
           "EV_SPEED", "EV_STICK"]


def _scipy_dop853_coefficients():
    """scipy's ``scipy.integrate._ivp.dop853_coefficients`` module, read from its file
    without importing the ``scipy.integrate`` package (whose import costs ~0.5 s of a
    run's start-up, issue 13, and which a run of the compiled solvers does not need);
    the ordinary import if the file is not where scipy keeps it."""
    import importlib.util
    import os
    spec = importlib.util.find_spec("scipy")        # scipy itself only: cheap
    for d in spec.submodule_search_locations or ():
        path = os.path.join(d, "integrate", "_ivp", "dop853_coefficients.py")
        if os.path.isfile(path):
            fspec = importlib.util.spec_from_file_location("_multifric_dop853_coefficients", path)
            mod = importlib.util.module_from_spec(fspec)
            fspec.loader.exec_module(mod)
            return mod
    from scipy.integrate._ivp import dop853_coefficients
    return dop853_coefficients


_dc = _scipy_dop853_coefficients()
_A = np.ascontiguousarray(_dc.A, dtype=np.float64)
_C = np.ascontiguousarray(_dc.C, dtype=np.float64)
_B = np.ascontiguousarray(_dc.B, dtype=np.float64)
_E3 = np.ascontiguousarray(_dc.E3, dtype=np.float64)
_E5 = np.ascontiguousarray(_dc.E5, dtype=np.float64)
_D = np.ascontiguousarray(_dc.D, dtype=np.float64)
NS = 12          # stages
NX = 16          # stages incl. FSAL and the 3 dense-output stages
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
ERR_EXP = -1.0 / 8.0

# compiled event descriptors: rows [contact, type, p1, p2, direction]
EV_TAU1, EV_CONE, EV_SPEED, EV_STICK = 0.0, 1.0, 2.0, 3.0
_EV_TYPES = {"tau1": EV_TAU1, "cone": EV_CONE, "speed": EV_SPEED, "stick": EV_STICK}

# status codes of dop_run
ST_END, ST_EVENT, ST_FULL, ST_SMALL, ST_SINGULAR, ST_NAN = 0, 1, 2, 3, 4, 5


def event_descriptor(k, spec):
    """Compiled row for event ``spec`` of contact ``k``, or None.

    ``spec.numeric`` is ``("tau1",)`` (tau1), ``("cone", mu)`` (mu tau1 -
    |F_t|), ``("speed", eps)`` (|v| - eps) or ``("stick", eps, mu)``
    (min(eps - |v|, cone margin of the sticking force)).
    """
    num = getattr(spec, "numeric", None)
    if num is None or num[0] not in _EV_TYPES:
        return None
    p = list(num[1:]) + [0.0, 0.0]
    return [float(k), _EV_TYPES[num[0]], float(p[0]), float(p[1]), float(spec.direction)]


# ---------------------------------------------------------------------------
@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _f(t, y, bp, lp, sp, g, beta, qg, form, out, kin, x):
    return _K.rhs(y, bp, lp, sp, g, beta, qg, form, out, kin, x)


@njit(cache=True, no_cfunc_wrapper=True)
def _event_values(y, bp, lp, kin, x, g, form, ev, vals, A, xs):
    """Event values at a state whose kin and x (solve) are already computed."""
    lps = np.zeros(_K.LP_SIZE)
    for e in range(ev.shape[0]):
        k = int(ev[e, 0])
        typ = ev[e, 1]
        if typ == 0.0:
            vals[e] = x[k, 6]
        elif typ == 1.0:
            vals[e] = ev[e, 2] * x[k, 6] - math.hypot(x[k, 7], x[k, 8])
        else:
            v1, v2 = kin[k, _K.K_VC + 1], kin[k, _K.K_VC + 2]
            speed = math.sqrt(v1 * v1 + v2 * v2)
            if typ == 2.0:
                vals[e] = speed - ev[e, 2]
            else:
                if not _K.solve_body(y, _K.BODY_STATES * k, bp[k], lps, kin[k], g, form, xs, A):
                    return False
                m = ev[e, 3] * xs[6] - math.hypot(xs[7], xs[8])
                vals[e] = min(ev[e, 2] - speed, m)
    return True


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _sgn(v):
    return (v > 0.0) - (v < 0.0)


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _update_signs(vals, evsign):
    """Store the signs of ``vals`` in ``evsign``; True if any of them changed."""
    changed = False
    for e in range(vals.shape[0]):
        sg = _sgn(vals[e])
        if sg != evsign[e]:
            evsign[e] = sg
            changed = True
    return changed


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def turn_toward_zero(v2, t2, v1, t1, v0, t0):
    """True if three samples (oldest first) of an event function turn toward 0.

    All three of one sign, the middle one smallest in magnitude, and the
    parabola through ``|v|`` at the three times has its vertex at or below
    half the middle sample: the samples cannot rule out a shallow crossing
    and back between them (issue 15: cone exits of 0.02-0.06 % lasting under
    1 ms were stepped over).  NaN samples (no history yet) give False.
    """
    if not (v2 * v1 > 0.0 and v1 * v0 > 0.0):
        return False
    a2, a1, a0 = abs(v2), abs(v1), abs(v0)
    if not (a1 < a2 and a1 <= a0):
        return False
    if not (t2 < t1 < t0):
        return False
    d1 = (a1 - a2) / (t1 - t2)
    c = ((a0 - a1) / (t0 - t1) - d1) / (t0 - t2)
    if c <= 0.0:
        return False
    ts = 0.5 * (t1 + t2) - d1 / (2.0 * c)
    vert = a2 + d1 * (ts - t2) + c * (ts - t2) * (ts - t1)
    return vert <= 0.5 * a1


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _any_turn(pv2, pt2, pv1, pt1, vals, tc):
    """turn_toward_zero for every event; shifts the history (pv2 <- pv1 <- vals)."""
    hit = False
    for e in range(vals.shape[0]):
        if turn_toward_zero(pv2[e], pt2[e], pv1[e], pt1[e], vals[e], tc):
            hit = True
        pv2[e], pt2[e] = pv1[e], pt1[e]
        pv1[e], pt1[e] = vals[e], tc
    return hit


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _stage_state(s, y0, h, Ki, ys):
    """ys = y0 + h sum_j A[s, j] K_j: the state at which DOP853 stage s is evaluated."""
    for r in range(y0.shape[0]):
        acc = 0.0
        for j in range(s):
            acc += _A[s, j] * Ki[j, r]
        ys[r] = y0[r] + h * acc


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def initial_step(t0, y0, f0, t_bound, max_step, rtol, atol, bp, lp, sp, g, beta, qg, form,
                 kin, x, order):
    """scipy's select_initial_step for an error estimator of ``order`` (DOP853: 7,
    Radau IIA: 3); returns (h, err)."""
    n = y0.shape[0]
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0, 0
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        sc = atol + abs(y0[i]) * rtol
        d0 += (y0[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    y1 = np.empty(n)
    for i in range(n):
        y1[i] = y0[i] + h0 * f0[i]
    f1 = np.empty(n)
    err = _f(t0 + h0, y1, bp, lp, sp, g, beta, qg, form, f1, kin, x)
    if err:
        return 0.0, err
    d2 = 0.0
    for i in range(n):
        sc = atol + abs(y0[i]) * rtol
        d2 += ((f1[i] - f0[i]) / sc) ** 2
    d2 = math.sqrt(d2 / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    return min(100.0 * h0, h1, interval, max_step), 0


@njit(cache=True, no_cfunc_wrapper=True)
def start(t0, y0, f0, t_bound, max_step, rtol, atol, bp, lp, sp, g, beta, qg, form, kin, x,
          order, ev, evsign, signs):
    """The start of a compiled solver in one compiled call (one entry point to compile
    and load instead of three): ``f0`` = the slope at ``y0`` (:func:`_f`), the first
    step (:func:`initial_step`, skipped if the slope failed) and, with ``signs``, the
    event signs at ``y0`` (:func:`init_signs`, skipped if either failed).

    Returns ``(err_f, h, err_h, signs_ok)``: the kernel status of the slope and of the
    first step's trial evaluation (0 = fine), the step, and whether the signs were set.
    """
    err_f = _f(t0, y0, bp, lp, sp, g, beta, qg, form, f0, kin, x)
    if err_f:
        return err_f, 0.0, 0, False
    h, err_h = initial_step(t0, y0, f0, t_bound, max_step, rtol, atol, bp, lp, sp, g, beta,
                            qg, form, kin, x, order)
    if err_h or not signs:
        return 0, h, err_h, False
    return 0, h, 0, init_signs(y0, bp, lp, sp, g, beta, form, ev, evsign, kin, x)


@njit(cache=True, no_cfunc_wrapper=True)
def dop_run(st, y, f, t_end, rtol, atol, max_step, bp, lp, sp, g, beta, qg, form,
            ev, evsign, nsub, guard, T, Y, K, cnt, kin, x, have, dense_guard):
    """Integrate from (st[0], y, f) with step guess st[1] until t_end, a sign change of
    an event (``guard``), or the buffers (capacity len(T) - 1) are full.

    Step i is stored as T[i], T[i+1], Y[i] (start state), K[i, :13] (stages and
    the end slope); the end state is Y[i+1].  ``cnt`` += [rhs evals, event evals].
    Returns (status, steps); st[0], st[1] and y, f, evsign are updated in place.

    Interior event samples use the cubic Hermite interpolant of the step's end
    values and slopes, or -- with ``dense_guard``, set when a slip-speed event
    (|v| against eps_v) is watched -- the 7th-order dense output (three more
    rhs evaluations per step, marked in ``have``): a slip speed of order
    eps_v = 1e-7 m/s is far below the cubic's interpolation error, and the
    cubic missed returns to sticking that the dense output finds.
    """
    n = y.shape[0]
    cap = T.shape[0] - 1
    ne = ev.shape[0]
    t = st[0]
    h_abs = st[1]
    ys = np.empty(n)
    yn = np.empty(n)
    fn = np.empty(n)
    kin2 = np.empty_like(kin)
    x2 = np.empty_like(x)
    vals = np.empty(ne)
    A9 = np.empty((9, 9))
    xs = np.empty(9)
    pv1 = np.full(ne, np.nan)   # event-sample history for turn_toward_zero
    pv2 = np.full(ne, np.nan)
    pt1 = np.zeros(ne)
    pt2 = np.zeros(ne)
    T[0] = t
    for i in range(n):
        Y[0, i] = y[i]
    nsteps = 0
    while nsteps < cap:
        if t >= t_end:
            st[0], st[1] = t, h_abs
            return ST_END, nsteps
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        rejected = False
        Ki = K[nsteps]
        while True:
            if h_abs < min_step:
                st[0], st[1] = t, h_abs
                return ST_SMALL, nsteps
            t_new = t + h_abs
            if t_new > t_end:
                t_new = t_end
            h = t_new - t
            h_abs = abs(h)
            for i in range(n):
                Ki[0, i] = f[i]
            for s in range(1, NS):
                _stage_state(s, y, h, Ki, ys)
                err = _f(t + _C[s] * h, ys, bp, lp, sp, g, beta, qg, form, Ki[s], kin, x)
                cnt[0] += 1
                if err:
                    st[0], st[1] = t, h_abs
                    return ST_SINGULAR if err > 0 else ST_NAN, nsteps
            for i in range(n):
                acc = 0.0
                for j in range(NS):
                    acc += _B[j] * Ki[j, i]
                yn[i] = y[i] + h * acc
            err = _f(t + h, yn, bp, lp, sp, g, beta, qg, form, Ki[NS], kin, x)
            cnt[0] += 1
            if err:
                st[0], st[1] = t, h_abs
                return ST_SINGULAR if err > 0 else ST_NAN, nsteps
            e5 = 0.0
            e3 = 0.0
            for i in range(n):
                sc = atol + max(abs(y[i]), abs(yn[i])) * rtol
                a5 = 0.0
                a3 = 0.0
                for j in range(NS + 1):
                    a5 += Ki[j, i] * _E5[j]
                    a3 += Ki[j, i] * _E3[j]
                e5 += (a5 / sc) ** 2
                e3 += (a3 / sc) ** 2
            if e5 == 0.0 and e3 == 0.0:
                enorm = 0.0
            else:
                enorm = h_abs * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if enorm < 1.0:
                if enorm == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * enorm ** ERR_EXP)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            h_abs *= max(MIN_FACTOR, SAFETY * enorm ** ERR_EXP)
            rejected = True
        for i in range(n):
            fn[i] = Ki[NS, i]
        nsteps += 1
        T[nsteps] = t_new
        for i in range(n):
            Y[nsteps, i] = yn[i]
        changed = False
        if guard and ne > 0:
            # interior samples on the cubic Hermite interpolant, then the end
            for jj in range(1, nsub + 1):
                if jj < nsub:
                    th = jj / nsub
                    if dense_guard:
                        nev = dense_eval(t + th * h, nsteps - 1, T, Y, K, have, bp, lp, sp, g,
                                         beta, qg, form, kin2, x2, ys)
                        cnt[0] += abs(nev)
                        if nev < 0:
                            st[0], st[1] = t, h_abs
                            return ST_NAN, nsteps - 1
                    else:
                        h00 = (1 + 2 * th) * (1 - th) ** 2
                        h10 = th * (1 - th) ** 2
                        h01 = th * th * (3 - 2 * th)
                        h11 = th * th * (th - 1)
                        for i in range(n):
                            ys[i] = h00 * y[i] + h10 * h * f[i] + h01 * yn[i] + h11 * h * fn[i]
                    err = _K.evaluate(ys, bp, lp, sp, g, beta, form, kin2, x2)
                    cnt[1] += 1
                    if err:
                        changed = True
                        break
                    ok = _event_values(ys, bp, lp, kin2, x2, g, form, ev, vals, A9, xs)
                else:
                    ok = _event_values(yn, bp, lp, kin, x, g, form, ev, vals, A9, xs)
                if not ok:
                    changed = True
                    break
                if _update_signs(vals, evsign):
                    changed = True
                    break
                if _any_turn(pv2, pt2, pv1, pt1, vals, t + (jj / nsub) * h):
                    changed = True   # a possible shallow crossing: the engine refines it
                    break
        t = t_new
        for i in range(n):
            y[i] = yn[i]
            f[i] = fn[i]
        if changed:
            st[0], st[1] = t, h_abs
            return ST_EVENT, nsteps
        if not guard:
            break
    st[0], st[1] = t, h_abs
    return (ST_END if t >= t_end else ST_FULL), nsteps


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def init_signs(y, bp, lp, sp, g, beta, form, ev, evsign, kin, x):
    """Signs of the event functions at y; False if the system is singular there."""
    if _K.evaluate(y, bp, lp, sp, g, beta, form, kin, x):
        return False
    vals = np.empty(ev.shape[0])
    if not _event_values(y, bp, lp, kin, x, g, form, ev, vals, np.empty((9, 9)), np.empty(9)):
        return False
    for e in range(ev.shape[0]):
        evsign[e] = _sgn(vals[e])
    return True


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def dop_coeffs(i, T, Y, K, F):
    """F (7, n): the coefficients of DOP853's interpolant of step i (its extra stages
    already in K): scipy's Dop853DenseOutput.  Shared by :func:`dense_eval` and the
    batched samples of :mod:`multifric._batch`, which reuse them within a step."""
    h = T[i + 1] - T[i]
    Ki = K[i]
    y0 = Y[i]
    y1 = Y[i + 1]
    for r in range(y0.shape[0]):
        dlt = y1[r] - y0[r]
        F3 = 0.0
        F4 = 0.0
        F5 = 0.0
        F6 = 0.0
        for j in range(NX):
            kj = Ki[j, r]
            F3 += _D[0, j] * kj
            F4 += _D[1, j] * kj
            F5 += _D[2, j] * kj
            F6 += _D[3, j] * kj
        F[0, r] = dlt
        F[1, r] = h * Ki[0, r] - dlt
        F[2, r] = 2 * dlt - h * (Ki[NS, r] + Ki[0, r])
        F[3, r] = F3 * h
        F[4, r] = F4 * h
        F[5, r] = F5 * h
        F[6, r] = F6 * h


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def dop_horner(tq, i, T, Y, F, out):
    """DOP853's interpolant of step i at tq into out from its coefficients F
    (:func:`dop_coeffs`): Horner in x and (1 - x) from the highest term, as scipy's
    Dop853DenseOutput."""
    t0 = T[i]
    h = T[i + 1] - t0
    y0 = Y[i]
    xx = (tq - t0) / h if h != 0.0 else 0.0
    for r in range(out.shape[0]):
        v = F[6, r] * xx
        v = (v + F[5, r]) * (1 - xx)
        v = (v + F[4, r]) * xx
        v = (v + F[3, r]) * (1 - xx)
        v = (v + F[2, r]) * xx
        v = (v + F[1, r]) * (1 - xx)
        v = (v + F[0, r]) * xx
        out[r] = v + y0[r]


@njit(cache=True, no_cfunc_wrapper=True)
def dense_eval(tq, i, T, Y, K, have, bp, lp, sp, g, beta, qg, form, kin, x, out):
    """DOP853 7th-order interpolant of step i at tq into out; returns rhs evals made."""
    n = out.shape[0]
    t0 = T[i]
    h = T[i + 1] - t0
    Ki = K[i]
    y0 = Y[i]
    nev = 0
    if not have[i]:
        ys = np.empty(n)
        for s in range(NS + 1, NX):
            _stage_state(s, y0, h, Ki, ys)
            err = _f(t0 + _C[s] * h, ys, bp, lp, sp, g, beta, qg, form, Ki[s], kin, x)
            nev += 1
            if err:
                return -nev
        have[i] = True
    F = np.empty((7, n))
    dop_coeffs(i, T, Y, K, F)
    dop_horner(tq, i, T, Y, F, out)
    return nev


# ---------------------------------------------------------------------------
class _MacroDense:
    """Dense output over internal steps [i0, i1) of one buffer set.

    Each time is located among the internal steps by bisection and evaluated
    on that step's interpolant (:meth:`MacroStepSolver._interp`).
    """

    def __init__(self, solver, buf, i0, i1):
        self.solver, self.buf, self.i0, self.i1 = solver, buf, i0, i1
        T = buf[0]
        self.t_min, self.t_max = T[i0], T[i1]
        self.t_old, self.t = self.t_min, self.t_max

    def _one(self, tq):
        T, Y = self.buf[0], self.buf[1]
        i0, i1 = self.i0, self.i1
        if i1 - i0 == 1:
            i = i0
        else:
            i = int(np.searchsorted(T[i0:i1 + 1], tq, side="left")) + i0 - 1
            i = min(max(i, i0), i1 - 1)
        out = np.empty(Y.shape[1])
        self.solver._interp(tq, i, self.buf, out)
        return out

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        if t.ndim == 0:
            return self._one(float(t))
        return np.stack([self._one(float(tt)) for tt in t], axis=1)


class MacroStepSolver:
    """Python driver of a compiled macro-step loop, in the style of scipy's ``OdeSolver``.

    The engine-facing interface is that of :class:`CompiledDOP853` and
    :class:`multifric.stiff.CompiledRadau`.  Each ``step()`` runs the compiled
    loop for as many internal steps as it takes (see the module docstring);
    the step in which an event function changes sign is handed back on its
    own by the next ``step()``.

    This class does the bookkeeping: the descriptor arrays, event rows and
    signs, the live state (``yl``, ``fl``, ``st``) of the compiled loop, the
    buffers' capacity, the counters and the dense output.  A subclass
    implements the method through private hooks.

    Attributes
    ----------
    _fallback : callable
        scipy's solver class, used (on the Python ``fun``) where the scene has
        a body or law without compiled descriptors.

    Notes
    -----
    The hooks are

    ``_setup()``
        Method-specific initial state, called once ``yl`` and ``fl`` hold the
        initial state and slope; must set ``st``, whose ``st[0]`` is the
        loop's current time.
    ``_alloc(cap, n)``
        Buffers for ``cap`` internal steps of ``n`` states: a tuple starting
        with ``T`` (cap + 1,) and ``Y`` (cap + 1, n).
    ``_run(buf)``
        Run the compiled loop into ``buf``; returns its (status, steps).
    ``_outcome(status, ns, ev_evals, end)``
        The end status of a macro step of ``ns`` internal steps that stopped
        with loop ``status`` (``end`` if nothing went wrong), or None if the
        step failed; raises for a kernel error that cannot be handed back.
    ``_interp(tq, i, buf, out)``
        Internal step ``i``'s interpolant at ``tq``, into ``out``.
    """

    CAP0, CAP_MAX = 64, 8192
    _fallback = None

    @classmethod
    def for_engine(cls, system, phases, specs, fun, t0, y0, t_bound, rtol, atol, max_step,
                   substeps, max_inner=None):
        """The compiled solver, or scipy's ``_fallback`` solver on ``fun`` where the
        scene has a body or law without compiled descriptors."""
        _, py = system.law_rows_array(phases)
        if py or system._py_bodies:
            return cls._fallback(fun, t0, y0, t_bound, rtol=rtol, atol=atol, max_step=max_step)
        return cls(system, phases, specs, t0, y0, t_bound, rtol, atol, max_step, substeps,
                   max_inner)

    def __init__(self, system, phases, specs, t0, y0, t_bound, rtol, atol, max_step, substeps,
                 max_inner=None):
        self.system = system
        self.phases = phases
        self.budget = np.inf if max_inner is None else int(max_inner)  # internal steps left
        lp, py = system.law_rows_array(phases)
        if py or system._py_bodies:
            raise ValueError(f"{type(self).__name__} needs compiled body and law descriptors")
        self.bp, self.lp, self.sp = system._bp, lp, system._sp
        self.g, self.beta, self.qg, self.form = system.g, system.beta, system.quat_gain, system.form
        self._kargs = (self.bp, self.lp, self.sp, self.g, self.beta, self.qg, self.form)
        self.kin = np.empty((system.nb, _K.KIN_SIZE))
        self.x = np.empty((system.nb, 9))
        rows = [event_descriptor(k, sp) for k, sp in specs]
        self.guard = all(r is not None for r in rows)
        self.ev = np.array([r for r in rows if r is not None], dtype=float).reshape(-1, 5)
        if not self.guard:
            self.ev = np.zeros((0, 5))
        self.evsign = np.zeros(len(self.ev), dtype=np.int64)
        self.nsub = int(substeps)
        self.rtol, self.atol, self.max_step = float(rtol), float(atol), float(max_step)
        self.t_bound = float(t_bound)
        self.t = self.t_old = float(t0)
        self.y = np.array(y0, dtype=float)
        self.yl = self.y.copy()            # the live state of the compiled loop
        self.fl = np.empty_like(self.y)
        self.cnt = np.zeros(2, dtype=np.int64)
        signs = self.guard and len(self.ev) > 0
        try:
            err, self._h0, self._h0_err, signs_ok = _aot.E.start(
                self.t, self.yl, self.fl, self.t_bound, self.max_step, self.rtol, self.atol,
                *self._kargs, self.kin, self.x, self._ORDER, self.ev, self.evsign, signs)
        except (ZeroDivisionError, OverflowError) as e:   # e.g. an initial speed of 1e300
            raise SimulationError("nan", f"the first step's size could not be estimated "
                                  f"({e}): the initial state is beyond the range of double "
                                  f"precision for this system") from None
        system.nfev += 1
        if err:
            system._raise(err, phases)
        self._setup()
        self.status = "running" if self.t < self.t_bound else "finished"
        self.n_inner_last = 0
        self.event_evals_last = 0
        self._pending = None
        self._dense = None
        self._cap = self.CAP0 if self.guard else 1
        if signs:
            if not signs_ok:      # init_signs at y0 (in start): singular there
                system._raise(1, phases)
            self.event_evals_last = 1

    def dense_output(self):
        """Dense output of the last macro step."""
        return self._dense

    def step(self):
        """One macro step (see the module docstring); None, or a message on failure."""
        if self._pending is not None:   # the step with a sign change, alone
            buf, i, end_status = self._pending
            self._pending = None
            self._emit(buf, i, i + 1, end_status)
            return None
        cap = int(max(1, min(self._cap, self.budget)))
        buf = self._alloc(cap, self.y.size)
        self.cnt[:] = 0
        status, ns = self._run(buf)
        self.system.nfev += int(self.cnt[0])
        ev_evals = int(self.cnt[1])
        if self.guard:
            self._cap = min(2 * cap, self.CAP_MAX)
        end = self._outcome(status, ns, ev_evals,
                            "finished" if self.st[0] >= self.t_bound else "running")
        if end is None:
            self.status = "failed"
            self.n_inner_last = 0
            self.event_evals_last = ev_evals
            return "Required step size is less than spacing between numbers."
        if status == ST_EVENT and ns > 1:
            self._pending = (buf, ns - 1, end)
            self._emit(buf, 0, ns - 1, "running")
        else:
            self._emit(buf, 0, ns, end)
        self.event_evals_last = ev_evals
        return None

    def _emit(self, buf, i0, i1, status):
        T, Y = buf[0], buf[1]
        self.t_old, self.t = float(T[i0]), float(T[i1])
        self.y = Y[i1].copy()
        self.n_inner_last = i1 - i0
        self.budget -= i1 - i0
        self.event_evals_last = 0
        self._dense = _MacroDense(self, buf, i0, i1)
        self.status = status

    def _loop_args(self, T, Y, X):
        """The leading arguments of :func:`dop_run` and ``stiff.radau_run``, up to x."""
        return (self.st, self.yl, self.fl, self.t_bound, self.rtol, self.atol, self.max_step,
                *self._kargs, self.ev, self.evsign, self.nsub, self.guard, T, Y, X, self.cnt,
                self.kin, self.x)

    def _raise_status(self, status):
        """Raise the kernel error of loop status ST_SINGULAR or ST_NAN."""
        self.system._raise(1 if status == ST_SINGULAR else -1, self.phases)


class CompiledDOP853(MacroStepSolver):
    """scipy-``OdeSolver``-like driver of :func:`dop_run` (see the module docstring).

    Build with :meth:`for_engine`; the engine calls ``step()``, reads ``t``,
    ``t_old``, ``y``, ``status`` and ``dense_output()`` as for scipy's solvers,
    plus ``n_inner_last`` (internal steps in the last macro step) and
    ``event_evals_last``.
    """

    _ORDER = 7      # of the error estimator, for initial_step

    @staticmethod
    def _fallback(*args, **kwargs):
        from scipy.integrate import DOP853   # only where needed (start-up, issue 13)
        return DOP853(*args, **kwargs)

    def _setup(self):
        # slip-speed events need the 7th-order interpolant (see dop_run)
        self.dense_guard = bool(np.any(self.ev[:, 1] >= EV_SPEED)) if len(self.ev) else False
        h, err = self._h0, self._h0_err      # initial_step, computed in start()
        self.system.nfev += 1
        if err:
            self.system._raise(err, self.phases)
        self.st = np.array([self.t, h])

    def _alloc(self, cap, n):
        return (np.empty(cap + 1), np.empty((cap + 1, n)), np.empty((cap, NX, n)),
                np.zeros(cap, dtype=np.bool_))

    def _run(self, buf):
        T, Y, K, have = buf
        return _aot.E.dop_run(*self._loop_args(T, Y, K), have, self.dense_guard)

    def _outcome(self, status, ns, ev_evals, end):
        if status in (ST_SINGULAR, ST_NAN):
            self._raise_status(status)
        if status == ST_SMALL and ns == 0:
            return None
        return end

    def _interp(self, tq, i, buf, out):
        T, Y, K, have = buf
        nev = _aot.E.dense_eval(tq, i, T, Y, K, have, *self._kargs, self.kin, self.x, out)
        if nev:
            self.system.nfev += abs(nev)
            if nev < 0:
                raise SimulationError("nan", "the dense output's extra stages failed")


# ---------------------------------------------------------------------------
@njit(cache=True, no_cfunc_wrapper=True)
def _signs_changed(y, bp, lp, sp, g, beta, form, ev, evsign, kin, x):
    """1 if an event function's sign at y differs from evsign (updated), 0 if not,
    -1 if the system is singular at y."""
    if _K.evaluate(y, bp, lp, sp, g, beta, form, kin, x):
        return -1
    vals = np.empty(ev.shape[0])
    if not _event_values(y, bp, lp, kin, x, g, form, ev, vals, np.empty((9, 9)), np.empty(9)):
        return -1
    return 1 if _update_signs(vals, evsign) else 0


class _PiecewiseDense:
    """Dense output over consecutive scipy dense outputs."""

    def __init__(self, pieces):
        self.pieces = pieces
        self.t_min, self.t_max = pieces[0][0], pieces[-1][1]
        self._ends = np.array([p[1] for p in pieces])

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        if t.ndim == 0:
            i = min(int(np.searchsorted(self._ends, float(t), side="left")), len(self.pieces) - 1)
            return self.pieces[i][2](float(t))
        return np.stack([self(float(tt)) for tt in t], axis=1)


class GuardedScipy:
    """A scipy solver (stiff ones: ``"LSODAc"``, ``"Radauc"``, ``"BDFc"``) driven in
    macro steps like :class:`CompiledDOP853`: its RHS is the compiled kernel and the
    laws' event functions are watched by compiled code at ``event_substeps`` points
    of every step (on the solver's own dense output), so the engine's Python event
    scan runs only on the steps where a sign changes."""

    base = None  # scipy OdeSolver class
    CAP = 4096

    @classmethod
    def for_engine(cls, system, phases, specs, fun, t0, y0, t_bound, rtol, atol, max_step,
                   substeps, max_inner=None):
        inner = cls.base(fun, t0, y0, t_bound, rtol=rtol, atol=atol, max_step=max_step)
        _, py = system.law_rows_array(phases)
        rows = [event_descriptor(k, sp) for k, sp in specs]
        if py or system._py_bodies or any(r is None for r in rows):
            return inner
        return cls(system, phases, inner, np.array(rows, dtype=float).reshape(-1, 5),
                   substeps, max_inner)

    def __init__(self, system, phases, inner, ev, substeps, max_inner):
        self.system, self.phases, self.inner, self.ev = system, phases, inner, ev
        self.lp, _ = system.law_rows_array(phases)
        self.kin = np.empty((system.nb, _K.KIN_SIZE))
        self.x = np.empty((system.nb, 9))
        self.nsub = int(substeps)
        self.budget = np.inf if max_inner is None else int(max_inner)
        self.evsign = np.zeros(len(ev), dtype=np.int64)
        self.t = self.t_old = inner.t
        self.y = inner.y.copy()
        self.status = inner.status
        self._pending = None
        self._dense = None
        self.n_inner_last = 0
        self.event_evals_last = 1
        if self._check(self.y) < 0:
            system._raise(1, phases)

    def _check(self, y):
        s = self.system
        return _aot.E._signs_changed(np.ascontiguousarray(y, dtype=float), s._bp, self.lp,
                                     s._sp, s.g, s.beta, s.form, self.ev, self.evsign, self.kin,
                                     self.x)

    def dense_output(self):
        return self._dense

    def _emit(self, pieces, status):
        self.t_old, self.t = pieces[0][0], pieces[-1][1]
        self.y = pieces[-1][3]
        self._dense = _PiecewiseDense(pieces)
        self.n_inner_last = len(pieces)
        self.budget -= len(pieces)
        self.status = status

    def step(self):
        if self._pending is not None:
            pc, status = self._pending
            self._pending = None
            self._emit([pc], status)
            self.event_evals_last = 0
            return None
        inner = self.inner
        pieces = []
        evals = 0
        cap = int(max(1, min(self.CAP, self.budget)))
        msg = None
        changed = False
        while len(pieces) < cap and inner.status == "running":
            msg = inner.step()
            if inner.status == "failed":
                break
            d = inner.dense_output()
            ta, tb = inner.t_old, inner.t
            pc = (ta, tb, d, inner.y.copy())
            for j in range(1, self.nsub + 1):
                yj = inner.y if j == self.nsub else d(ta + (tb - ta) * j / self.nsub)
                evals += 1
                c = self._check(yj)
                if c != 0:
                    changed = True
                    break
            if changed:
                if pieces:
                    self._pending = (pc, inner.status)
                    self._emit(pieces, "running")
                else:
                    self._emit([pc], inner.status)
                break
            pieces.append(pc)
        self.event_evals_last = evals
        if inner.status == "failed" and not pieces and not changed:
            self.status = "failed"
            self.n_inner_last = 0
            return msg
        if not changed:
            self._emit(pieces, inner.status if inner.status != "failed" else "running")
        return None


def _guarded(cls):
    return type(f"Guarded{cls.__name__}", (GuardedScipy,), {"base": cls})
