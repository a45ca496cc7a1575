"""A run's output samples in compiled batch code (used by :func:`multifric.simulate`).

The integrator leaves a list of :class:`~multifric.result.Segment` objects,
each with dense interpolants.  :func:`dense_states` evaluates them at all
output times at once -- one compiled call per macro step of the compiled
solvers (one array call per step of scipy's) -- and :func:`sample_outputs`
evaluates the kernel's eq. (28) at every sample in one compiled loop per
segment: forces ``tau`` (eq. 22), the angles of eqs (8)-(9), the contact
point, the slip speed and the energy.  Nothing is done per sample in Python
(:func:`multifric.integrator._outputs_python`, the per-sample reference
loop, is kept for scenes whose bodies or laws have no compiled descriptor).
"""

from __future__ import annotations

import bisect
import math

import numpy as np
from numba import njit

from . import _aot
from . import _kernel as _K
from .errors import SimulationError
from .fastsolve import (CompiledDOP853, _MacroDense, _PiecewiseDense, dense_eval, dop_coeffs,
                        dop_horner)
from .stiff import CompiledRadau, radau_dense

__all__ = ["dense_states", "segment_index", "sample_outputs", "sample_run", "outputs_kernel",
           "cone_peak_on", "spin_reversal_on", "piece_at"]

_DEG = 180.0 / math.pi


# ---------------------------------------------------------------------------
KIND_DOP, KIND_RADAU = 0, 1


def _kind_buffers(solver, buf):
    """(kind, T, Y, K, have) of a compiled solver's buffers, or None."""
    if isinstance(solver, CompiledDOP853):
        return (KIND_DOP,) + tuple(buf)
    if isinstance(solver, CompiledRadau):
        T, Y, Q = buf
        return KIND_RADAU, T, Y, Q, _NO_HAVE
    return None


_NO_HAVE = np.zeros(1, dtype=np.bool_)


def _macro_states(dense, ts):
    """States (m, ny) of a :class:`~multifric.fastsolve._MacroDense` at sorted times."""
    solver, buf = dense.solver, dense.buf
    T = buf[0]
    i0, i1 = dense.i0, dense.i1
    if i1 - i0 == 1:
        idx = np.full(ts.size, i0, dtype=np.int64)
    else:   # as _MacroDense._one, for all times at once
        idx = np.searchsorted(T[i0:i1 + 1], ts, side="left").astype(np.int64) + (i0 - 1)
        np.clip(idx, i0, i1 - 1, out=idx)
    out = np.empty((ts.size, buf[1].shape[1]))
    kb = _kind_buffers(solver, buf)
    if kb is not None:
        nev = int(_aot.E.outputs_kernel(OP_DENSE, kb[0], ts, idx, 0, 0, *kb[1:],
                                        *solver._kargs, solver.kin, solver.x, out, *_NO_OUT,
                                        _NO_CONE, _NO_CNT))
        if nev:
            solver.system.nfev += abs(nev)
            if nev < 0:
                raise SimulationError("nan", "the dense output's extra stages failed")
    else:  # another MacroStepSolver: its own interpolant, one time at a time
        for j in range(ts.size):
            solver._interp(float(ts[j]), int(idx[j]), buf, out[j])
    return out


def _runs(keys):
    """Start indices of the runs of equal consecutive values of ``keys`` (plus the end)."""
    if keys.size == 0:
        return np.array([0])
    cut = np.flatnonzero(keys[1:] != keys[:-1]) + 1
    return np.concatenate(([0], cut, [keys.size]))


def dense_at(dense, ts):
    """States (m, ny) of one dense output at the sorted times ``ts`` (s)."""
    ts = np.ascontiguousarray(ts, dtype=float)
    if isinstance(dense, _MacroDense):
        return _macro_states(dense, ts)
    if isinstance(dense, _PiecewiseDense):   # as its __call__, grouped by piece
        n = len(dense.pieces)
        pi = np.minimum(np.searchsorted(dense._ends, ts, side="left"), n - 1)
        parts = []
        r = _runs(pi)
        for a, b in zip(r[:-1], r[1:]):
            parts.append(dense_at(dense.pieces[pi[a]][2], ts[a:b]))
        return np.concatenate(parts, axis=0)
    # a scipy DenseOutput: vectorised in t, returns (ny, m)
    return np.asarray(dense(ts), dtype=float).T.copy()


def segment_index(segments, ts):
    """Index of the segment each time belongs to (as :meth:`Result._segment`)."""
    t1s = np.array([s.t1 for s in segments], dtype=float)
    if t1s.size > 1 and np.any(np.diff(t1s) < 0):   # not expected; the exact rule
        out = np.empty(ts.size, dtype=np.int64)
        for j, t in enumerate(ts):
            out[j] = next((i for i, s in enumerate(segments) if t < s.t1), len(segments) - 1)
        return out
    return np.minimum(np.searchsorted(t1s, ts, side="right"), len(segments) - 1).astype(np.int64)


def _segment_runs(segments, ts):
    """(:func:`segment_index`, :func:`_runs` of it as a list) for the sorted times ``ts``: the
    segments' first samples found by one search of ``ts`` for the segment ends
    (segment i >= 1 starts at the first time >= its predecessor's t1), not a search
    per time; the same indices."""
    t1s = [s.t1 for s in segments]
    m = ts.size
    if len(t1s) == 1 and m:
        return np.zeros(m, dtype=np.int64), [0, m]
    if m == 0 or any(b < a for a, b in zip(t1s, t1s[1:])):
        si = segment_index(segments, ts)
        return si, _runs(si).tolist()
    bounds = [0] + np.searchsorted(ts, t1s[:-1], side="left").tolist() + [m]
    si = np.empty(m, dtype=np.int64)
    runs = [0]
    for i, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])):
        if b > a:
            si[a:b] = i
            runs.append(b)
    return si, runs


def _piece_runs(pieces, tt):
    """``[(c, d, p)]``: the sorted times ``tt[c:d]`` fall in dense piece ``p`` of a
    segment (the first piece with ``t <= t_b``, else the last: as
    :meth:`Result._piece_in`); piece p >= 1 starts after the first time past its
    predecessor's end, found by one search of ``tt``."""
    m = tt.size
    if len(pieces) == 1:
        return [(0, m, 0)] if m else []
    bounds = [0] + np.searchsorted(tt, [pc[1] for pc in pieces[:-1]], side="right").tolist()
    bounds.append(m)
    return [(c, d, p) for p, (c, d) in enumerate(zip(bounds[:-1], bounds[1:])) if d > c]


def dense_states(segments, ts):
    """States (m, ny) at the sorted times ``ts`` and each time's segment index (m,).

    The same interpolant is chosen for each time as by :meth:`Result._segment`
    and :meth:`Result._piece_in` (the first segment with ``t < t1``, in it the
    first piece with ``t <= t_b``), and evaluated in batches.
    """
    ts = np.ascontiguousarray(ts, dtype=float)
    si = segment_index(segments, ts)
    parts = []
    r = _runs(si)
    for a, b in zip(r[:-1], r[1:]):
        seg = segments[si[a]]
        tt = ts[a:b]
        ends = np.array([pc[1] for pc in seg.pieces], dtype=float)
        pi = np.minimum(np.searchsorted(ends, tt, side="left"), len(seg.pieces) - 1)
        rr = _runs(pi)
        for c, d in zip(rr[:-1], rr[1:]):
            parts.append(dense_at(seg.pieces[pi[c]][2], tt[c:d]))
    Y = np.concatenate(parts, axis=0) if parts else np.empty((0, 0))
    return Y, si


# ---------------------------------------------------------------------------
# One compiled entry point for all output work, so that numba links and
# optimises the kernel (dense_eval, evaluate) into one library, not one per
# function (each compiled caller re-optimises its callees' code: that is most of
# the first-run compile time).
OP_DENSE, OP_SAMPLE, OP_CONE, OP_PIECE, OP_Q1DOT = 0, 1, 2, 3, 4
_SQRT_EPS = math.sqrt(2.2e-16)
_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _dense_into(kind, t, i, T, Y, K, have, bp, lp, sp, g, beta, qg, form, kin, x, out):
    """Internal step i's interpolant at t into out; rhs evaluations made (< 0: failed)."""
    if kind == KIND_RADAU:
        radau_dense(t, i, T, Y, K, out)
        return 0
    return dense_eval(t, i, T, Y, K, have, bp, lp, sp, g, beta, qg, form, kin, x, out)


@njit(cache=True, no_cfunc_wrapper=True)
def _dense_cached(kind, t, i, T, Y, K, have, bp, lp, sp, g, beta, qg, form, kin, x, out,
                  F, memo):
    """:func:`_dense_into`, with the interpolant's coefficients of a DOP853 step kept in
    F for the next time in the same step (``memo`` = [step of the last call, whether
    F holds its coefficients]): the first time in a step costs what _dense_into
    does, later ones only the Horner sum.  The same values as _dense_into."""
    if kind == KIND_DOP and i == memo[0]:
        if memo[1] == 0:
            dop_coeffs(i, T, Y, K, F)
            memo[1] = 1
        dop_horner(t, i, T, Y, F, out)
        return 0
    r = _dense_into(kind, t, i, T, Y, K, have, bp, lp, sp, g, beta, qg, form, kin, x, out)
    memo[0] = i
    memo[1] = 0
    return r


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _step_of(T, i0, i1, tq):
    """Internal step of time tq among steps [i0, i1): as ``_MacroDense._one``
    (searchsorted "left" on T[i0:i1+1], minus one, clipped), by bisection."""
    lo_i, hi_i = i0, i1 + 1
    while lo_i < hi_i:
        mid = (lo_i + hi_i) // 2
        if T[mid] < tq:
            lo_i = mid + 1
        else:
            hi_i = mid
    return min(max(lo_i - 1, i0), i1 - 1)


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _q1dot_of(y):
    """Spin rate q1-dot (eq. 18), rad/s, of body 0 at state y: the operations of
    :func:`multifric.scenes._q1dot`."""
    w, x, yy, z = y[0], y[1], y[2], y[3]
    n = 1.0 / math.sqrt(w * w + x * x + yy * yy + z * z)
    w *= n
    x *= n
    yy *= n
    z *= n
    c00, c01, c02 = 1 - 2 * (yy * yy + z * z), 2 * (x * yy - w * z), 2 * (x * z + w * yy)
    q2 = math.asin(min(1.0, max(-1.0, c02)))
    q3 = math.atan2(-c01, c00)
    return (y[4] * math.cos(q3) - y[5] * math.sin(q3)) / math.cos(q2)


@njit(cache=True, no_cfunc_wrapper=True)
def _sample_one(j, y, bp, lp, sp, g, beta, form, kin, x, q123, delta, xc, tau, vs, energy):
    """Outputs of eq. (28) at state y into row j of the output arrays (one contact per
    body): see :func:`outputs_kernel`."""
    nb = bp.shape[0]
    ok = _K.evaluate(y, bp, lp, sp, g, beta, form, kin, x) == 0
    if ok:
        for i in range(nb):
            for c in range(9):
                if not math.isfinite(x[i, c]):
                    ok = False
    E = 0.0
    for i in range(nb):
        o = _K.BODY_STATES * i
        kn = kin[i]
        # eq. (8) inverse (rotation.euler123_from_C) and eq. (9)
        s2 = min(1.0, max(-1.0, kn[2]))
        q123[j, i, 0] = math.atan2(-kn[5], kn[8]) * _DEG
        q123[j, i, 1] = math.asin(s2) * _DEG
        q123[j, i, 2] = math.atan2(-kn[1], kn[0]) * _DEG
        delta[j, i] = math.acos(max(-1.0, min(1.0, kn[0]))) * _DEG
        px, py, pz = kn[_K.K_P], kn[_K.K_P + 1], kn[_K.K_P + 2]
        xc[j, i, 0] = y[o + 10] + (kn[3] * px + kn[4] * py + kn[5] * pz)
        xc[j, i, 1] = y[o + 11] + (kn[6] * px + kn[7] * py + kn[8] * pz)
        for c in range(3):
            tau[j, i, c] = x[i, 6 + c] if ok else np.nan
        vs[j, i] = math.hypot(kn[_K.K_VC + 1], kn[_K.K_VC + 2])
        # system.energy: 0.5 w.I.w + 0.5 M v.v + M g h
        w0, w1, w2 = 0.5 * y[o + 4], 0.5 * y[o + 5], 0.5 * y[o + 6]
        rot = 0.0
        for c in range(3):
            rot += (w0 * bp[i, 6 + c] + w1 * bp[i, 9 + c] + w2 * bp[i, 12 + c]) * y[o + 4 + c]
        hm = 0.5 * bp[i, 5]
        tr = hm * y[o + 7] * y[o + 7] + hm * y[o + 8] * y[o + 8] + hm * y[o + 9] * y[o + 9]
        E += rot + tr
        E += bp[i, 5] * g * kn[_K.K_H]
    energy[j] = E


@njit(cache=True, no_cfunc_wrapper=True)
def outputs_kernel(op, kind, tq, idx, i0, i1, T, Y, K, have, bp, lp, sp, g, beta, qg, form,
                   kin, x, out, q123, delta, xc, tau, vs, energy, cone, cnt):
    """The output samples of a run, in one compiled function.

    ``op`` selects the work:

    OP_DENSE
        ``out[j]`` = the dense output of internal step ``idx[j]`` at ``tq[j]``
        (``kind`` KIND_DOP: DOP853's interpolant, ``K`` its stages, ``have``
        which steps have the extra ones; KIND_RADAU: the Radau IIA collocation
        polynomials, ``K`` is Q).  Returns the rhs evaluations made (the lazy
        extra stages), negative on failure.
    OP_SAMPLE
        Outputs of eq. (28) at every state row of ``out`` (m, ny), for the
        phases ``lp`` of all m samples: ``q123`` (m, nb, 3) the body-fixed
        1-2-3 angles of eq. (8), degrees (q1 wrapped); ``delta`` (m, nb)
        ``arccos(C11)`` of eq. (9), degrees; ``xc`` (m, nc, 2) the contact
        point on the plane, m; ``tau`` (m, nc, 3) the contact forces of eq.
        (22), N, NaN where eq. (28) is singular or not finite; ``vs`` (m, nc)
        the slip speed, m/s; ``energy`` (m,) kinetic + gravitational, J.
    OP_PIECE
        OP_DENSE and OP_SAMPLE in one pass over the sorted times ``tq`` of one
        dense piece (internal steps [i0, i1)): ``out[j]`` the state at ``tq[j]``
        and row j of the output arrays its outputs of eq. (28).  Returns the rhs
        evaluations of the dense output (negative on failure).
    OP_Q1DOT
        The spin reversal of body 0: the bisection of
        :func:`multifric.scenes._rattleback_outputs` (60 halvings of
        ``[lo, hi]`` = ``cone[:2]``, on the sign of q1-dot, eq. 18) on the dense
        output of steps [i0, i1); returns the midpoint of the last bracket.
        ``cnt[0]`` += rhs evaluations of the dense output.
    OP_CONE
        The largest ``|F_t| / (mu tau1)`` of contact ``k`` on ``[lo, hi]``
        (``cone = [lo, hi, xatol, k, mu]``) on the dense output of steps
        [i0, i1): scipy's ``minimize_scalar(method="bounded")`` (Brent's
        bounded search, ``_minimize_scalar_bounded``, maxiter 500) transcribed
        operation by operation, so it visits the same times and returns the
        same value as that call on the Python objective (0 where eq. 28 is
        singular).  ``cnt[0]`` += rhs evaluations of the dense output.
    """
    if op == OP_DENSE:
        nev = 0
        for j in range(tq.shape[0]):
            r = _dense_into(kind, tq[j], idx[j], T, Y, K, have, bp, lp, sp, g, beta, qg, form,
                            kin, x, out[j])
            if r < 0:
                return float(r - nev)
            nev += r
        return float(nev)
    if op == OP_SAMPLE:
        for j in range(out.shape[0]):
            _sample_one(j, out[j], bp, lp, sp, g, beta, form, kin, x, q123, delta, xc, tau,
                        vs, energy)
        return 0.0
    if op == OP_PIECE:
        nev = 0
        F = np.empty((7, Y.shape[1]))
        memo = np.array([-1, 0])
        for j in range(tq.shape[0]):
            r = _dense_cached(kind, tq[j], _step_of(T, i0, i1, tq[j]), T, Y, K, have, bp, lp,
                              sp, g, beta, qg, form, kin, x, out[j], F, memo)
            if r < 0:
                return float(r - nev)
            nev += r
            _sample_one(j, out[j], bp, lp, sp, g, beta, form, kin, x, q123, delta, xc, tau,
                        vs, energy)
        return float(nev)
    if op == OP_Q1DOT:
        ys = np.empty(Y.shape[1])
        F = np.empty((7, Y.shape[1]))
        memo = np.array([-1, 0])
        a, b = cone[0], cone[1]
        nev = _dense_cached(kind, a, _step_of(T, i0, i1, a), T, Y, K, have, bp, lp, sp, g,
                            beta, qg, form, kin, x, ys, F, memo)
        cnt[0] += abs(nev)
        if nev < 0:
            return np.nan
        fa = _q1dot_of(ys)
        for _ in range(60):
            m = 0.5 * (a + b)
            nev = _dense_cached(kind, m, _step_of(T, i0, i1, m), T, Y, K, have, bp, lp, sp, g,
                                beta, qg, form, kin, x, ys, F, memo)
            cnt[0] += abs(nev)
            if nev < 0:
                return np.nan
            fm = _q1dot_of(ys)
            if fm * fa > 0:
                a, fa = m, fm
            else:
                b = m
        return 0.5 * (a + b)
    # OP_CONE
    lo, hi, xatol, k, mu = cone[0], cone[1], cone[2], int(cone[3]), cone[4]
    ys = np.empty(Y.shape[1])
    F = np.empty((7, Y.shape[1]))
    memo = np.array([-1, 0])
    a, b = lo, hi
    fulc = a + _GOLDEN * (b - a)
    nfc, xf = fulc, fulc
    rat = 0.0
    e = 0.0
    xx = xf
    fx = 0.0
    ffulc = 0.0
    fnfc = 0.0
    xm = 0.0
    tol1 = 0.0
    tol2 = 0.0
    num = 0
    while True:
        # the objective -|F_t| / (mu tau1) at xx (one call site: inlined once)
        i = _step_of(T, i0, i1, xx)
        fval = -0.0
        nev = _dense_cached(kind, xx, i, T, Y, K, have, bp, lp, sp, g, beta, qg, form, kin, x,
                            ys, F, memo)
        cnt[0] += abs(nev)
        if nev >= 0 and _K.evaluate(ys, bp, lp, sp, g, beta, form, kin, x) == 0:
            good = True
            for r in range(x.shape[0]):
                for c in range(9):
                    if not math.isfinite(x[r, c]):
                        good = False
            if good:
                fval = -(math.hypot(x[k, 7], x[k, 8]) / (mu * x[k, 6]))
        num += 1
        if num == 1:
            fx = fval
            ffulc = fx
            fnfc = fx
        else:
            fu = fval
            if fu <= fx:
                if xx >= xf:
                    a = xf
                else:
                    b = xf
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = xf, fx
                xf, fx = xx, fu
            else:
                if xx < xf:
                    a = xx
                else:
                    b = xx
                if (fu <= fnfc) or (nfc == xf):
                    fulc, ffulc = nfc, fnfc
                    nfc, fnfc = xx, fu
                elif (fu <= ffulc) or (fulc == xf) or (fulc == nfc):
                    fulc, ffulc = xx, fu
        xm = 0.5 * (a + b)
        tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num > 1 and num >= 500:
            break
        if not (abs(xf - xm) > (tol2 - 0.5 * (b - a))):
            break
        golden = True
        if abs(e) > tol1:
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r = e
            e = rat
            if (abs(p) < abs(0.5 * q * r)) and (p > q * (a - xf)) and (p < q * (b - xf)):
                rat = (p + 0.0) / q
                xx = xf + rat
                if ((xx - a) < tol2) or ((b - xx) < tol2):
                    d = xm - xf
                    rat = tol1 * ((d > 0.0) - (d < 0.0) + (d == 0.0) * 1.0)
            else:
                golden = True
        if golden:
            if xf >= xm:
                e = a - xf
            else:
                e = b - xf
            rat = _GOLDEN * e
        xx = xf + ((rat > 0.0) - (rat < 0.0) + (rat == 0.0) * 1.0) * max(abs(rat), tol1)
    return -fx


# dummies for the arguments an op does not use
_NO_OUT = (np.empty((0, 0, 3)), np.empty((0, 0)), np.empty((0, 0, 2)), np.empty((0, 0, 3)),
           np.empty((0, 0)), np.empty(0))
_NO_CONE = np.zeros(5)
_NO_CNT = np.zeros(1, dtype=np.int64)
_NO_T = np.empty(0)
_NO_IDX = np.empty(0, dtype=np.int64)
_NO_Y = np.empty((0, 0))
_NO_K = np.empty((0, 0, 0))


def sample_outputs(Y, bp, lp, sp, g, beta, form, q123, delta, xc, tau, vs, energy):
    """Outputs of eq. (28) at every state row of ``Y`` (m, ny) into the arrays given
    (see :func:`outputs_kernel`, ``OP_SAMPLE``); one body, one contact each."""
    nb = bp.shape[0]
    kin = np.empty((nb, _K.KIN_SIZE))
    x = np.empty((nb, 9))
    _aot.E.outputs_kernel(OP_SAMPLE, KIND_DOP, _NO_T, _NO_IDX, 0, 0, _NO_T, _NO_Y, _NO_K,
                          _NO_HAVE, bp, lp, sp, g, beta, 0.0, form, kin, x, Y, q123, delta, xc,
                          tau, vs, energy, _NO_CONE, _NO_CNT)


def _compiled_piece(dense):
    """(kind, T, Y, K, have) buffers of a compiled solver's dense piece, or None."""
    if not isinstance(dense, _MacroDense):
        return None
    return _kind_buffers(dense.solver, dense.buf)


def sample_run(system, segs, ts, out):
    """The output samples of a run at the sorted times ``ts`` into ``out``.

    ``out`` = (y (m, ny), q123, delta, xc, tau, vs, energy) as in
    :func:`outputs_kernel` (OP_SAMPLE); returns each time's segment index (m,).
    Each time is evaluated on the interpolant :meth:`Result._segment` and
    :meth:`Result._piece_in` choose (as :func:`dense_states`), with the phases
    of its segment: one compiled call (OP_PIECE: dense output and eq. 28) per
    compiled dense piece, a batched dense call and one OP_SAMPLE call for any
    other piece.  One body per contact.
    """
    Ys, q123, delta, xc, tau, vs, energy = out
    si, r = _segment_runs(segs, ts)
    for a, b in zip(r[:-1], r[1:]):
        seg = segs[si[a]]
        lp = system.law_rows_array(seg.phases)[0]
        tt = ts[a:b]
        pcs = seg.pieces
        for c, d, p in _piece_runs(pcs, tt):
            dense = pcs[p][2]
            lo, hi = a + c, a + d
            kb = _compiled_piece(dense)
            if kb is not None:
                solver = dense.solver
                nev = int(_aot.E.outputs_kernel(
                    OP_PIECE, kb[0], tt[c:d], _NO_IDX, dense.i0, dense.i1, *kb[1:],
                    *solver._kargs, solver.kin, solver.x, Ys[lo:hi], q123[lo:hi], delta[lo:hi],
                    xc[lo:hi], tau[lo:hi], vs[lo:hi], energy[lo:hi], _NO_CONE, _NO_CNT))
                if nev:
                    system.nfev += abs(nev)
                    if nev < 0:
                        raise SimulationError("nan", "the dense output's extra stages failed")
            else:
                Ys[lo:hi] = dense_at(dense, tt[c:d])
                sample_outputs(Ys[lo:hi], system._bp, lp, system._sp, system.g, system.beta,
                               system.form, q123[lo:hi], delta[lo:hi], xc[lo:hi], tau[lo:hi],
                               vs[lo:hi], energy[lo:hi])
    return si


def piece_at(segs, t):
    """(segment, dense piece) of time t: :meth:`Result._segment`, :meth:`Result._piece_in`."""
    seg = next((s for s in segs if t < s.t1), segs[-1])
    dense = next((pc[2] for pc in seg.pieces if t <= pc[1]), seg.pieces[-1][2])
    return seg, dense


def spin_reversal_on(res, a, b):
    """The spin-reversal bisection of :func:`multifric.scenes._rattleback_outputs` on
    [a, b] in compiled code (OP_Q1DOT), if [a, b] lies in one compiled dense piece;
    else None (the caller then bisects in Python).  Same operations, same value."""
    segs = res.segments
    if not segs or not segs[0].pieces:
        return None
    seg, dense = piece_at(segs, a)
    if piece_at(segs, b)[1] is not dense:
        return None   # the rule is monotone in t: one piece at both ends, one for all
    kb = _compiled_piece(dense)
    if kb is None:
        return None
    solver = dense.solver
    cnt = np.zeros(1, dtype=np.int64)
    cone = np.array([a, b, 0.0, 0.0, 0.0])
    val = _aot.E.outputs_kernel(OP_Q1DOT, kb[0], _NO_T, _NO_IDX, dense.i0, dense.i1, *kb[1:],
                                *solver._kargs, solver.kin, solver.x, _NO_Y, *_NO_OUT, cone, cnt)
    solver.system.nfev += int(cnt[0])
    return None if math.isnan(val) else float(val)


def _no_write_back():
    """The ``write_back`` of :func:`_steps_of_pieces` when it hands out the pieces'
    own buffers: nothing to store."""


def _steps_of_pieces(dense_list, lo=-math.inf, hi=math.inf):
    """One step range over consecutive compiled dense pieces of one solver.

    Returns ``(kind, T, Y, K, have, i0, i1, solver, write_back)`` such that the
    steps [i0, i1) of (T, Y, K, have) are the pieces' steps in order and a time
    finds the same step as :meth:`Result._piece_in` and ``_MacroDense._one``
    would (the first piece with ``t <= t_end``, in it the step bisection): the
    pieces' own buffers if they share one and are adjacent, else copies joined
    where one piece ends at the time and state the next starts from
    (``write_back()`` then stores the extra DOP853 stages computed on the copy in
    the pieces' buffers, as an evaluation on them would have).  None if the
    pieces are not compiled or not so joined.  A copy holds only the steps that
    times in [lo, hi] can fall in.
    """
    d0 = dense_list[0]
    kb = _compiled_piece(d0)
    if kb is None:
        return None
    solver = d0.solver
    if len(dense_list) == 1:    # one piece: its own buffers
        return (*kb, d0.i0, d0.i1, solver, _no_write_back)
    for d in dense_list[1:]:
        if not isinstance(d, _MacroDense) or d.solver is not solver:
            return None
    if all(d.buf is d0.buf for d in dense_list) and all(
            a.i1 == b.i0 for a, b in zip(dense_list[:-1], dense_list[1:])):
        return (*kb, d0.i0, dense_list[-1].i1, solver, _no_write_back)
    for a, b in zip(dense_list[:-1], dense_list[1:]):
        # np.array_equal of two rows of one shape: all elements ==
        if not (a.buf[0][a.i1] == b.buf[0][b.i0]
                and (a.buf[1][a.i1] == b.buf[1][b.i0]).all()):
            return None
    kind = kb[0]
    # steps [s0, s1) of each piece: a time t in [lo, hi] falls in one of them, and in
    # the same one as in the whole piece (T[s0] < lo unless s0 = i0; T[s1] >= hi
    # unless s1 = i1)
    rng = []
    for d in dense_list:
        Td = d.buf[0][d.i0:d.i1 + 1]
        s0 = max(d.i0, int(Td.searchsorted(lo, side="left")) + d.i0 - 1)
        s1 = min(d.i1, int(Td.searchsorted(hi, side="left")) + d.i0)
        rng.append((d, s0, max(s1, s0 + 1)))
    # the steps of the first and last pieces outside [lo, hi] are cut; a piece in
    # between is whole (its times all lie in [lo, hi])
    T = np.concatenate([rng[0][0].buf[0][rng[0][1]:rng[0][1] + 1]]
                       + [d.buf[0][a + 1:b + 1] for d, a, b in rng])
    Y = np.concatenate([rng[0][0].buf[1][rng[0][1]:rng[0][1] + 1]]
                       + [d.buf[1][a + 1:b + 1] for d, a, b in rng])
    K = np.concatenate([d.buf[2][a:b] for d, a, b in rng])
    if kind == KIND_DOP:
        have = np.concatenate([d.buf[3][a:b] for d, a, b in rng])
    else:
        have = _NO_HAVE

    def write_back():
        if kind != KIND_DOP:
            return
        o = 0
        for d, a, b in rng:
            d.buf[2][a:b] = K[o:o + b - a]
            d.buf[3][a:b] = have[o:o + b - a]
            o += b - a
    return kind, T, Y, K, have, 0, T.size - 1, solver, write_back


def cone_peak_on(seg, lo, hi, k, mu, xatol=1e-9):
    """:func:`cone_peak` on segment ``seg`` if [lo, hi] lies in compiled dense pieces of
    one solver (see :func:`_steps_of_pieces`), else None (the caller then uses scipy on
    the Python objective)."""
    if not seg.pieces:
        return None
    ends = [pc[1] for pc in seg.pieces]     # sorted: bisect_left = searchsorted "left"
    pa = min(bisect.bisect_left(ends, lo), len(ends) - 1)
    pb = min(bisect.bisect_left(ends, hi), len(ends) - 1)
    st = _steps_of_pieces([pc[2] for pc in seg.pieces[pa:pb + 1]], lo, hi)
    if st is None:
        return None
    kind, T, Y, K, have, i0, i1, solver, write_back = st
    cnt = np.zeros(1, dtype=np.int64)
    cone = np.array([lo, hi, xatol, k, mu], dtype=float)
    val = _aot.E.outputs_kernel(OP_CONE, kind, _NO_T, _NO_IDX, i0, i1, T, Y, K, have,
                                *solver._kargs, solver.kin, solver.x, _NO_Y, *_NO_OUT, cone, cnt)
    write_back()
    solver.system.nfev += int(cnt[0])
    return float(val)
