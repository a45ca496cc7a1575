"""Bounded scalar minimisation without importing scipy.optimize (start-up, issue 13).

:func:`minimize_bounded` is scipy's ``minimize_scalar(method="bounded")``
(``scipy.optimize._optimize._minimize_scalar_bounded``, Brent's method with
golden-section steps; scipy 1.17, BSD-3-Clause licence), operation for
operation, so it returns the same ``x`` and ``f(x)`` to the bit
(``tests/test_startup.py`` checks this against scipy).  The event engine
refines a shallow turn of an event function with it
(:meth:`multifric.integrator._Engine._refine_turn`); importing
``scipy.optimize`` for that costs about as much start-up as the whole
``scipy.integrate`` package (~0.5 s), more than the run itself.
"""

from __future__ import annotations

from math import sqrt

import numpy as np

__all__ = ["minimize_bounded"]


def minimize_bounded(func, a, b, xatol=1e-5, maxiter=500):
    """Minimise ``func`` on ``[a, b]``: ``(x, f(x), nfev)``.

    Parameters
    ----------
    func : callable
        ``func(x) -> float``.
    a, b : float
        The bounds, finite, ``a <= b``.
    xatol : float
        Absolute tolerance in ``x``.
    maxiter : int
        Most function evaluations.
    """
    if not (np.isfinite(a) and np.isfinite(b)):
        raise ValueError("Optimization bounds must be finite scalars.")
    if a > b:
        raise ValueError("The lower bound exceeds the upper bound.")
    maxfun = maxiter
    sqrt_eps = sqrt(2.2e-16)
    golden_mean = 0.5 * (3.0 - sqrt(5.0))
    fulc = a + golden_mean * (b - a)
    nfc, xf = fulc, fulc
    rat = e = 0.0
    x = xf
    fx = func(x)
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = sqrt_eps * np.abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while np.abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = 1
        if np.abs(e) > tol1:          # parabolic fit
            golden = 0
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = np.abs(q)
            r = e
            e = rat
            if ((np.abs(p) < np.abs(0.5 * q * r)) and (p > q * (a - xf))
                    and (p < q * (b - xf))):
                rat = (p + 0.0) / q
                x = xf + rat
                if ((x - a) < tol2) or ((b - x) < tol2):
                    si = np.sign(xm - xf) + ((xm - xf) == 0)
                    rat = tol1 * si
            else:
                golden = 1
        if golden:                    # golden-section step
            if xf >= xm:
                e = a - xf
            else:
                e = b - xf
            rat = golden_mean * e
        si = np.sign(rat) + (rat == 0)
        x = xf + si * np.maximum(np.abs(rat), tol1)
        fu = func(x)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if (fu <= fnfc) or (nfc == xf):
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif (fu <= ffulc) or (fulc == xf) or (fulc == nfc):
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = sqrt_eps * np.abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= maxfun:
            break
    return xf, fx, num
