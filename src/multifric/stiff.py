"""A compiled stiff integrator for the unified system (method ``"Radau5c"``).

The continuous friction law with a small regularisation speed eps_v makes
the equations stiff: near sticking the friction force changes by mu tau1
over a slip speed of order eps_v (Jacobian eigenvalues of order -1e5 1/s
for the rattleback at eps_v = 1e-5).  scipy's stiff solvers (``"LSODAc"``,
``"Radauc"``, :mod:`multifric.fastsolve`) handle it but spend most of their
time in per-step Python.  This module runs the same Radau IIA method as
scipy's ``Radau`` in one numba loop that calls the kernel
(:mod:`multifric._kernel`) directly:

* **Method.**  The 3-stage Radau IIA collocation method of order 5 with
  simplified Newton iterations on the transformed system (one real and one
  complex linear system per iteration), the embedded order-3 error
  estimate filtered through ``(I / (gamma h) - J)^-1``, and the collocation
  polynomial as dense output: Hairer & Wanner, *Solving Ordinary
  Differential Equations II*, 2nd ed., Springer 1996, Sec. IV.8 (code
  ``radau5.f``).  Coefficients, Newton stopping rule, error estimate and
  step-size control (with Gustafsson's predictive factor) follow scipy's
  ``scipy/integrate/_ivp/radau.py``, which implements the same method, so
  the accepted steps are essentially scipy's ``Radau``'s.
* **Jacobian.**  Forward differences of the kernel's RHS (one evaluation
  per state, counted in ``nfev``) with the increment
  ``sqrt(eps * max(1e-5, |y_j|))`` of ``radau5.f``; as in scipy it is
  refreshed only when Newton converged slowly (more than 2 iterations at a
  rate above 1e-3) or failed to converge, and the LU factors are kept
  while the step size does not change.
* **Macro steps and events.**  As :class:`multifric.fastsolve.CompiledDOP853`:
  each ``step()`` runs internal steps until ``t_bound``, the buffer limit,
  the ``max_inner`` budget or a sign change of a guarded event function
  (checked at the step end and at ``event_substeps - 1`` interior points
  of every step on the collocation polynomial, which costs no RHS
  evaluation).  The step in which a sign change shows is handed back on its
  own by the next ``step()``, and the engine bisects it on
  :meth:`CompiledRadau.dense_output`.

A Newton iteration whose right-hand side fails (singular system,
non-finite derivative) counts as non-convergence (the step is halved); a
failure that persists for :data:`MAX_RHS_FAILS` tries in one step is
reported as the kernel's error.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _aot
from . import _kernel as _K
from .fastsolve import (ST_END, ST_EVENT, ST_FULL, ST_NAN, ST_SINGULAR, ST_SMALL,
                        MacroStepSolver, _any_turn, _event_values, _update_signs)

__all__ = ["CompiledRadau", "radau_run", "radau_dense"]

# Radau IIA (3 stages, order 5): Hairer & Wanner II, Sec. IV.8; values as in scipy's radau.py
S6 = 6.0 ** 0.5
C = np.array([(4.0 - S6) / 10.0, (4.0 + S6) / 10.0, 1.0])
E = np.array([-13.0 - 7.0 * S6, -13.0 + 7.0 * S6, -1.0]) / 3.0
# A = T diag(MU_REAL, MU_COMPLEX, conj) T^-1 (real form)
MU_REAL = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
MU_COMPLEX = (3.0 + 0.5 * (3.0 ** (1.0 / 3.0) - 3.0 ** (2.0 / 3.0))
              - 0.5j * (3.0 ** (5.0 / 6.0) + 3.0 ** (7.0 / 6.0)))
TM = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1.0, 1.0, 0.0]])
TI = np.array([
    [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
    [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
    [0.50287263494578682, -2.57192694985560522, 0.59603920482822492]])
# collocation polynomial: y(t0 + x h) = y0 + sum_k Q[:, k] x^(k+1), Q = Z^T P
P = np.array([
    [13.0 / 3.0 + 7.0 * S6 / 3.0, -23.0 / 3.0 - 22.0 * S6 / 3.0, 10.0 / 3.0 + 5.0 * S6],
    [13.0 / 3.0 - 7.0 * S6 / 3.0, -23.0 / 3.0 + 22.0 * S6 / 3.0, 10.0 / 3.0 - 5.0 * S6],
    [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0]])
NEWTON_MAXITER = 6
MIN_FACTOR, MAX_FACTOR = 0.2, 10.0
MAX_RHS_FAILS = 8
EPS = 2.220446049250313e-16

# persistent solver state, st[...]
S_T, S_H, S_HOLD, S_EOLD, S_SOL, S_CURJAC, S_LU, S_HLU, S_TSOL, S_HSOL = range(10)
ST_LEN = 10


# ---------------------------------------------------------------------------
@njit(cache=True, no_cfunc_wrapper=True)
def _lu(A, piv):
    """In-place LU with partial pivoting of the square A; False if singular."""
    n = A.shape[0]
    for k in range(n):
        p = k
        m = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > m:
                m = abs(A[i, k])
                p = i
        piv[k] = p
        if m == 0.0 or not math.isfinite(m):
            return False
        if p != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            A[i, k] *= inv
            lik = A[i, k]
            if lik != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= lik * A[k, j]
    return True


@njit(cache=True, no_cfunc_wrapper=True)
def _lu_solve(A, piv, b):
    """Solve in place for b with the factors of :func:`_lu`."""
    n = A.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(1, n):
        acc = b[i]
        for j in range(i):
            acc -= A[i, j] * b[j]
        b[i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= A[i, j] * b[j]
        b[i] = acc / A[i, i]


@njit(cache=True, no_cfunc_wrapper=True)
def _jacobian(y, f0, bp, lp, sp, g, beta, qg, form, J, kin, x, ys, fs):
    """Forward-difference Jacobian of the kernel's RHS at (y, f0) into J.

    Returns the kernel's error code (0 if every column was evaluated)."""
    n = y.shape[0]
    for j in range(n):
        ys[j] = y[j]
    for j in range(n):
        d = math.sqrt(2.220446049250313e-16 * max(1e-5, abs(y[j])))
        ys[j] = y[j] + d
        d = ys[j] - y[j]
        err = _K.rhs(ys, bp, lp, sp, g, beta, qg, form, fs, kin, x)
        ys[j] = y[j]
        if err:
            return err
        inv = 1.0 / d
        for i in range(n):
            J[i, j] = (fs[i] - f0[i]) * inv
    return 0


@njit(cache=True, no_cfunc_wrapper=True)
def radau_dense(tq, i, T, Y, Q, out):
    """The collocation polynomial of internal step i at time tq, into out."""
    t0 = T[i]
    h = T[i + 1] - t0
    s = (tq - t0) / h if h != 0.0 else 0.0
    Qi = Q[i]
    y0 = Y[i]
    for r in range(out.shape[0]):
        out[r] = y0[r] + s * (Qi[r, 0] + s * (Qi[r, 1] + s * Qi[r, 2]))


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old):
    """scipy's radau.predict_factor (h_abs_old, error_norm_old < 0: unknown)."""
    if error_norm_old < 0.0 or h_abs_old < 0.0 or error_norm == 0.0:
        multiplier = 1.0
    else:
        multiplier = h_abs / h_abs_old * (error_norm_old / error_norm) ** 0.25
    if error_norm == 0.0:
        return np.inf
    return min(1.0, multiplier) * error_norm ** -0.25


@njit(cache=True, no_cfunc_wrapper=True)
def _newton(t, y, h, Z0, scale, tol, LUr, pr, LUc, pc, bp, lp, sp, g, beta, qg, form,
            Z, F, W, dW, fr, fc, ys, kin, x, cnt):
    """scipy's radau.solve_collocation_system; returns (converged, n_iter, rate, rhs_err).

    Z (3, n) holds the solution increments on return; rate < 0: not measured."""
    n = y.shape[0]
    m_real = MU_REAL / h
    m_complex = MU_COMPLEX / h
    for i in range(3):
        for r in range(n):
            W[i, r] = TI[i, 0] * Z0[0, r] + TI[i, 1] * Z0[1, r] + TI[i, 2] * Z0[2, r]
            Z[i, r] = Z0[i, r]
    dW_norm_old = -1.0
    rate = -1.0
    converged = False
    k = 0
    for k in range(NEWTON_MAXITER):
        for i in range(3):
            for r in range(n):
                ys[r] = y[r] + Z[i, r]
            err = _K.rhs(ys, bp, lp, sp, g, beta, qg, form, F[i], kin, x)
            cnt[0] += 1
            if err:
                return False, k + 1, rate, err
        for r in range(n):
            fr[r] = (TI[0, 0] * F[0, r] + TI[0, 1] * F[1, r] + TI[0, 2] * F[2, r]
                     - m_real * W[0, r])
            a = TI[1, 0] * F[0, r] + TI[1, 1] * F[1, r] + TI[1, 2] * F[2, r]
            b = TI[2, 0] * F[0, r] + TI[2, 1] * F[1, r] + TI[2, 2] * F[2, r]
            fc[r] = complex(a, b) - m_complex * complex(W[1, r], W[2, r])
        _lu_solve(LUr, pr, fr)
        _lu_solve(LUc, pc, fc)
        acc = 0.0
        for r in range(n):
            dW[0, r] = fr[r]
            dW[1, r] = fc[r].real
            dW[2, r] = fc[r].imag
            s = scale[r]
            acc += (dW[0, r] / s) ** 2 + (dW[1, r] / s) ** 2 + (dW[2, r] / s) ** 2
        dW_norm = math.sqrt(acc / (3 * n))
        if not math.isfinite(dW_norm):
            break
        if dW_norm_old >= 0.0:
            rate = dW_norm / dW_norm_old
        if rate >= 0.0 and (rate >= 1.0 or
                            rate ** (NEWTON_MAXITER - k) / (1.0 - rate) * dW_norm > tol):
            break
        for i in range(3):
            for r in range(n):
                W[i, r] += dW[i, r]
        for i in range(3):
            for r in range(n):
                Z[i, r] = TM[i, 0] * W[0, r] + TM[i, 1] * W[1, r] + TM[i, 2] * W[2, r]
        if dW_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dW_norm < tol):
            converged = True
            break
        dW_norm_old = dW_norm
    return converged, k + 1, rate, 0


@njit(cache=True, no_cfunc_wrapper=True)
def _factor(J, h, LUr, pr, LUc, pc):
    """LU factors of MU_REAL / h - J and MU_COMPLEX / h - J; False if singular."""
    n = J.shape[0]
    mr = MU_REAL / h
    mc = MU_COMPLEX / h
    for i in range(n):
        for j in range(n):
            LUr[i, j] = -J[i, j]
            LUc[i, j] = -J[i, j]
        LUr[i, i] += mr
        LUc[i, i] += mc
    return _lu(LUr, pr) and _lu(LUc, pc)


@njit(cache=True, no_cfunc_wrapper=True)
def radau_run(st, y, f, t_end, rtol, atol, max_step, bp, lp, sp, g, beta, qg, form,
              ev, evsign, nsub, guard, T, Y, Q, cnt, kin, x, J, LUr, pr, LUc, pc, Qp, yp):
    """Integrate from (st[S_T], y, f) until t_end, a sign change of an event
    (``guard``), or the buffers (capacity len(T) - 1) are full.

    ``st`` (see ``S_*``), J, the LU factors and the last step's polynomial
    (Qp, yp) persist between calls.  Step i is stored as T[i], T[i+1], Y[i]
    (start state) and Q[i] (its collocation polynomial); the end state is
    Y[i+1].  ``cnt`` += [rhs evals, event evals].  Returns (status, steps);
    st, y, f, evsign and the persistent arrays are updated in place.
    """
    n = y.shape[0]
    cap = T.shape[0] - 1
    ne = ev.shape[0]
    t = st[S_T]
    newton_tol = max(10.0 * EPS / rtol, min(0.03, rtol ** 0.5))
    Z0 = np.empty((3, n))
    Z = np.empty((3, n))
    F = np.empty((3, n))
    W = np.empty((3, n))
    dW = np.empty((3, n))
    fr = np.empty(n)
    fc = np.empty(n, dtype=np.complex128)
    ys = np.empty(n)
    fs = np.empty(n)
    yn = np.empty(n)
    fn = np.empty(n)
    scale = np.empty(n)
    err_v = np.empty(n)
    ze = np.empty(n)
    kin2 = np.empty_like(kin)
    x2 = np.empty_like(x)
    vals = np.empty(ne)
    A9 = np.empty((9, 9))
    xs = np.empty(9)
    pv1 = np.full(ne, np.nan)   # event-sample history for fastsolve.turn_toward_zero
    pv2 = np.full(ne, np.nan)
    pt1 = np.zeros(ne)
    pt2 = np.zeros(ne)
    T[0] = t
    for i in range(n):
        Y[0, i] = y[i]
    nsteps = 0
    status = int(ST_FULL)
    while nsteps < cap:
        if t >= t_end:
            break
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        h_prop = st[S_H]
        if h_prop > max_step:
            h_abs, h_abs_old, error_norm_old = max_step, -1.0, -1.0
        elif h_prop < min_step:
            h_abs, h_abs_old, error_norm_old = min_step, -1.0, -1.0
        else:
            h_abs, h_abs_old, error_norm_old = h_prop, st[S_HOLD], st[S_EOLD]
        rejected = False
        fails = 0
        rerr = 0
        n_iter = 0
        rate = -1.0
        h = h_abs
        t_new = t
        error_norm = 0.0
        safety = 0.9
        while True:
            if h_abs < min_step:
                status = int(ST_SMALL)
                break
            t_new = t + h_abs
            if t_new > t_end:
                t_new = t_end
            h = t_new - t
            h_abs = abs(h)
            if st[S_SOL] > 0.0:
                for i in range(3):
                    _extrap(t + h * C[i], st[S_TSOL], st[S_HSOL], yp, Qp, ys)
                    for r in range(n):
                        Z0[i, r] = ys[r] - y[r]
            else:
                for i in range(3):
                    for r in range(n):
                        Z0[i, r] = 0.0
            for r in range(n):
                scale[r] = atol + abs(y[r]) * rtol
            converged = False
            while not converged:
                if st[S_LU] == 0.0 or st[S_HLU] != h:
                    if not _factor(J, h, LUr, pr, LUc, pc):
                        st[S_LU] = 0.0
                        break
                    st[S_LU] = 1.0
                    st[S_HLU] = h
                converged, n_iter, rate, rerr = _newton(
                    t, y, h, Z0, scale, newton_tol, LUr, pr, LUc, pc, bp, lp, sp, g, beta, qg,
                    form, Z, F, W, dW, fr, fc, ys, kin2, x2, cnt)
                if rerr:
                    fails += 1
                if not converged:
                    if st[S_CURJAC] > 0.0:
                        break
                    err = _jacobian(y, f, bp, lp, sp, g, beta, qg, form, J, kin2, x2, ys, fs)
                    cnt[0] += n
                    if err:
                        rerr = err
                        fails = MAX_RHS_FAILS + 1
                        break
                    st[S_CURJAC] = 1.0
                    st[S_LU] = 0.0
            if fails > MAX_RHS_FAILS:
                status = int(ST_SINGULAR) if rerr > 0 else int(ST_NAN)
                break
            if not converged:
                h_abs *= 0.5
                st[S_LU] = 0.0
                continue
            for r in range(n):
                yn[r] = y[r] + Z[2, r]
                ze[r] = (Z[0, r] * E[0] + Z[1, r] * E[1] + Z[2, r] * E[2]) / h
                err_v[r] = f[r] + ze[r]
            _lu_solve(LUr, pr, err_v)
            error_norm = _wrms(err_v, y, yn, rtol, atol)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            if rejected and error_norm > 1.0:
                for r in range(n):
                    ys[r] = y[r] + err_v[r]
                e2 = _K.rhs(ys, bp, lp, sp, g, beta, qg, form, fs, kin2, x2)
                cnt[0] += 1
                if e2:
                    error_norm = np.inf
                else:
                    for r in range(n):
                        err_v[r] = fs[r] + ze[r]
                    _lu_solve(LUr, pr, err_v)
                    error_norm = _wrms(err_v, y, yn, rtol, atol)
            if error_norm > 1.0 or not math.isfinite(error_norm):
                factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
                h_abs *= max(MIN_FACTOR, safety * factor)
                st[S_LU] = 0.0
                rejected = True
            else:
                status = -1   # accepted
                break
        if status != -1:
            break
        status = int(ST_FULL)
        recompute_jac = n_iter > 2 and rate > 1e-3
        factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
        factor = min(MAX_FACTOR, safety * factor)
        if not recompute_jac and factor < 1.2:
            factor = 1.0
        else:
            st[S_LU] = 0.0
        err = _K.rhs(yn, bp, lp, sp, g, beta, qg, form, fn, kin, x)
        cnt[0] += 1
        if err:
            status = int(ST_SINGULAR) if err > 0 else int(ST_NAN)
            break
        # the step's polynomial, for the buffers and the next step's Newton guess
        Qi = Q[nsteps]
        for r in range(n):
            for kk in range(3):
                v = Z[0, r] * P[0, kk] + Z[1, r] * P[1, kk] + Z[2, r] * P[2, kk]
                Qi[r, kk] = v
                Qp[r, kk] = v
            yp[r] = y[r]
        st[S_SOL], st[S_TSOL], st[S_HSOL] = 1.0, t, h
        if recompute_jac:
            err = _jacobian(yn, fn, bp, lp, sp, g, beta, qg, form, J, kin2, x2, ys, fs)
            cnt[0] += n
            st[S_CURJAC] = 1.0
            if err:   # keep the old Jacobian; the next failure is reported then
                st[S_CURJAC] = 0.0
        else:
            st[S_CURJAC] = 0.0
        st[S_HOLD] = h_prop
        st[S_EOLD] = error_norm
        st[S_H] = h_abs * factor
        nsteps += 1
        T[nsteps] = t_new
        for i in range(n):
            Y[nsteps, i] = yn[i]
        changed = False
        if guard and ne > 0:
            for jj in range(1, nsub + 1):
                if jj < nsub:
                    radau_dense(t + (jj / nsub) * h, nsteps - 1, T, Y, Q, ys)
                    e2 = _K.evaluate(ys, bp, lp, sp, g, beta, form, kin2, x2)
                    cnt[1] += 1
                    if e2:
                        changed = True
                        break
                    ok = _event_values(ys, bp, lp, kin2, x2, g, form, ev, vals, A9, xs)
                else:
                    cnt[1] += 1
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
        for r in range(n):
            y[r] = yn[r]
            f[r] = fn[r]
        if changed:
            status = int(ST_EVENT)
            break
        if not guard:
            break
    st[S_T] = t
    if status == ST_FULL and t >= t_end:
        status = int(ST_END)
    return status, nsteps


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _extrap(tq, t0, h, y0, Q, out):
    """The previous step's collocation polynomial at tq (extrapolated)."""
    s = (tq - t0) / h
    for r in range(out.shape[0]):
        out[r] = y0[r] + s * (Q[r, 0] + s * (Q[r, 1] + s * Q[r, 2]))


@njit(cache=True, no_cfunc_wrapper=True)
def _wrms(e, y, yn, rtol, atol):
    acc = 0.0
    for r in range(e.shape[0]):
        sc = atol + max(abs(y[r]), abs(yn[r])) * rtol
        acc += (e[r] / sc) ** 2
    return math.sqrt(acc / e.shape[0])


# ---------------------------------------------------------------------------
class CompiledRadau(MacroStepSolver):
    """scipy-``OdeSolver``-like driver of :func:`radau_run` (see the module docstring).

    Build with :meth:`for_engine`; the engine calls ``step()``, reads ``t``,
    ``t_old``, ``y``, ``status`` and ``dense_output()`` (the collocation
    polynomials) as for scipy's solvers, plus ``n_inner_last`` (internal steps
    in the last macro step) and ``event_evals_last``.
    """

    _ORDER = 3      # of the error estimator, for initial_step

    @staticmethod
    def _fallback(*args, **kwargs):
        from scipy.integrate import Radau    # only where needed (start-up, issue 13)
        return Radau(*args, **kwargs)

    def _setup(self):
        n = self.y.size
        h, err = self._h0, self._h0_err      # initial_step, computed in fastsolve.start()
        self.system.nfev += 1
        if err:
            self.system._raise(err, self.phases)
        self.J = np.empty((n, n))
        err = _aot.E._jacobian(self.yl, self.fl, *self._kargs, self.J, self.kin, self.x,
                               np.empty(n), np.empty(n))
        self.system.nfev += n
        if err:
            self.system._raise(err, self.phases)
        self.LUr = np.empty((n, n))
        self.pr = np.empty(n, dtype=np.int64)
        self.LUc = np.empty((n, n), dtype=np.complex128)
        self.pc = np.empty(n, dtype=np.int64)
        self.Qp = np.empty((n, 3))
        self.yp = np.empty(n)
        self.st = np.zeros(ST_LEN)     # st[S_T] is st[0], the loop's time
        self.st[S_T], self.st[S_H], self.st[S_HOLD], self.st[S_EOLD] = self.t, h, -1.0, -1.0
        self.st[S_CURJAC] = 1.0

    def _alloc(self, cap, n):
        return np.empty(cap + 1), np.empty((cap + 1, n)), np.empty((cap, n, 3))

    def _run(self, buf):
        return _aot.E.radau_run(*self._loop_args(*buf), self.J, self.LUr, self.pr, self.LUc,
                                self.pc, self.Qp, self.yp)

    def _outcome(self, status, ns, ev_evals, end):
        if ns == 0:
            self.event_evals_last = ev_evals
            if status in (ST_SINGULAR, ST_NAN):
                self._raise_status(status)
            return None
        if status in (ST_SINGULAR, ST_NAN, ST_SMALL):
            return "running"   # hand back the steps made; the failure recurs next step()
        return end

    def _interp(self, tq, i, buf, out):
        T, Y, Q = buf
        _aot.E.radau_dense(tq, i, T, Y, Q, out)
