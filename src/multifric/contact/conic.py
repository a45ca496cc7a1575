"""Can redundant contacts all hold?  A small second-order-cone program (issue 9, point 6).

With more constraint rows than the body has freedoms, the contact forces
solving eq. 28 form an affine set ``lam = lam0 + N z`` (``N`` spans the null
space of the Schur matrix ``A = Y W^-1 X``).  The *largest common margin*

    s* = max_{z, s}  s   subject to, for every closed contact i,
         || tau_t,i(z) || <= mu_s,i tau1,i(z) - s      (sticking, mu_s finite)
         tau1,i(z) >= s                                 (slipping / frictionless / mu_s = inf)

decides the question over *all* force distributions: every contact can
stay closed (and the sticking ones can stick) iff ``s* >= 0``.  The margin is
the exact Lorentz cone (no polyhedral approximation), solved by Clarabel's
interior-point method; s is capped at ``s_cap`` so the program is bounded
when internal forces could grow without limit (a body wedged between walls).
Forces are scaled by ``scale`` (the body's weight) so the tolerances are
relative.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["max_margin"]


def max_margin(lam0: np.ndarray, N: np.ndarray, blocks, scale: float, s_cap: float = 10.0):
    """Largest common cone margin over ``lam = lam0 + N z``.

    Parameters
    ----------
    lam0 : ndarray (m,)
        A particular solution (the minimum-norm one), N or N s.
    N : ndarray (m, k)
        Null-space basis (k >= 1 columns).
    blocks : list of (offset, dim, mu)
        Per closed contact: where its unknowns start in ``lam``; ``dim`` 3
        (tau1, tau_t1, tau_t2) for sticking, 1 (tau1) otherwise; ``mu`` the
        static coefficient (``inf``: normal margin only).
    scale : float
        Force (or impulse) scale, N or N s.

    Returns
    -------
    s : float
        The margin in units of ``scale`` (the sign is what matters).
    lam : ndarray (m,)
        The distribution that attains it, N or N s.
    """
    import clarabel
    from scipy import sparse

    m, k = N.shape
    l0 = lam0 / scale
    rows_A, rows_b, cones = [], [], []
    # variables x = [z (k), s]
    nonneg_A, nonneg_b = [], []
    for off, dim, mu in blocks:
        if dim == 3 and math.isfinite(mu):
            # slack = (mu tau1 - s, tau_t1, tau_t2) in SOC(3); slack = b - A x
            a0 = np.concatenate([-mu * N[off], [1.0]])
            a1 = np.concatenate([-N[off + 1], [0.0]])
            a2 = np.concatenate([-N[off + 2], [0.0]])
            rows_A += [a0, a1, a2]
            rows_b += [mu * l0[off], l0[off + 1], l0[off + 2]]
            cones.append(clarabel.SecondOrderConeT(3))
        else:
            nonneg_A.append(np.concatenate([-N[off], [1.0]]))
            nonneg_b.append(l0[off])
    nonneg_A.append(np.concatenate([np.zeros(k), [1.0]]))   # s <= s_cap
    nonneg_b.append(s_cap)
    A = np.array(nonneg_A + rows_A)
    b = np.array(nonneg_b + rows_b)
    cones = [clarabel.NonnegativeConeT(len(nonneg_A))] + cones
    P = sparse.csc_matrix((k + 1, k + 1))
    q = np.zeros(k + 1)
    q[-1] = -1.0
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = 1e-11
    settings.tol_feas = 1e-11
    solver = clarabel.DefaultSolver(P, q, sparse.csc_matrix(A), b, cones, settings)
    sol = solver.solve()
    x = np.asarray(sol.x)
    z, s = x[:k], float(x[k])
    return s, (l0 + N @ z) * scale
