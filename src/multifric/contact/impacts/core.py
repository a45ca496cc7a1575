"""Impulse-level mechanics of one impact, shared by every impact law (issue 10).

A contact ``c`` has contact-frame velocity ``v_c = G_c u`` (3 rows on
``(n, t1, t2)``, ``u`` the generalised speeds of the bodies involved, world
measure numbers ``(v, omega)`` per body) and receives an impulse ``P_c``
(N s, on ``(n, t1, t2)``): ``u+ = u- + W^-1 sum_c G_c^T P_c``.  For one
contact the velocity change is ``v+ = v- + K P`` with the (3 x 3, symmetric
positive definite) contact compliance ``K = G W^-1 G^T`` (the Delassus
matrix).  For any impulse the kinetic-energy change is exactly

    dT = P . (v- + v+) / 2                                          (1)

(T is quadratic in u), which is how every law below is checked.

* :func:`stronge` - Stronge's incremental impulse with the energetic
  coefficient of restitution (Stronge, *Impact Mechanics*, 2000, ch. 5): the
  normal impulse ``p`` is the independent variable, the contact slides
  (``dP_t/dp = -mu_k v_t/|v_t|``) or sticks (``v_t = 0`` held while the
  required ``|dP_t/dp| <= mu_s``), compression ends at ``v_n = 0`` with
  normal work ``W_c < 0``, restitution ends when the normal work of
  restitution is ``-e_n^2 W_c``.  Energy can only be lost: the normal work
  totals ``(1 - e_n^2) W_c <= 0`` and friction does non-positive work.
* :func:`garwin` - Garwin's (1969) "superball": ``v_n+ = -e_n v_n-``,
  ``v_t+ = -e_t v_t-`` in one algebraic step, accepted only when it is
  admissible (``P_n >= 0``, inside the ``mu_s`` cone, no energy gained);
  otherwise the contact cannot grip and the impact is Stronge's sliding one.
* :func:`restitution_friction` - the friction impulses of a simultaneous
  impact's restitution phase, whose normal impulses are known (Poisson's
  ``e_n`` times the compression's): Coulomb's law with known normal
  impulses, each contact sticking or sliding against its post-impact slip.
* :func:`normal_lcp` - the frictionless simultaneous-impact complementarity
  problem ``w = D P + v_n >= 0, P >= 0, w . P = 0`` (solved exactly as a
  non-negative least-squares problem).
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import SimulationError

__all__ = ["delta_T", "stronge", "garwin", "normal_lcp", "poisson_simultaneous",
           "restitution_friction"]


def delta_T(P, v_minus, v_plus) -> float:
    """Kinetic-energy change of impulse ``P`` (eq. 1), J."""
    return 0.5 * float(np.asarray(P) @ (np.asarray(v_minus) + np.asarray(v_plus)))


def _stick_rate(K):
    """Tangential impulse rate that keeps ``v_t = 0``: ``-K_tt^-1 K_tn`` (2,)."""
    return -np.linalg.solve(K[1:, 1:], K[1:, 0])


def _onset_dir(K, mu, d0):
    """Unit slip direction ``d`` at a slip start from rest: ``K_tn - mu K_tt d`` parallel to +d."""
    def f(th):
        d = np.array([math.cos(th), math.sin(th)])
        a = K[1:, 0] - mu * K[1:, 1:] @ d
        return d[0] * a[1] - d[1] * a[0], float(d @ a)
    ths = np.linspace(-math.pi, math.pi, 73)
    vals = [f(t) for t in ths]
    best = None
    from scipy.optimize import brentq
    for i in range(len(ths) - 1):
        (s0, _), (s1, _) = vals[i], vals[i + 1]
        if s0 == 0.0 or s0 * s1 < 0:
            th = ths[i] if s0 == 0.0 else brentq(lambda t: f(t)[0], ths[i], ths[i + 1], xtol=1e-15)
            if f(th)[1] > 0:
                d = np.array([math.cos(th), math.sin(th)])
                score = float(d @ d0) if d0 is not None else 0.0
                if best is None or score > best[0]:
                    best = (score, d)
    if best is None:
        # the tangential acceleration vanishes for every direction (isotropic K_tt):
        # slide along the sticking rate's direction
        s = _stick_rate(K)
        return s / np.linalg.norm(s)
    return best[1]


def stronge(K, v_minus, e_n: float, mu_s: float, mu_k: float, max_phases: int = 50,
            max_evals: int = 200_000):
    """Stronge's incremental impulse with the energetic coefficient ``e_n``.

    Parameters
    ----------
    K : ndarray (3, 3)
        Contact compliance on (n, t1, t2), 1/kg.
    v_minus : ndarray (3,)
        Pre-impact contact velocity on (n, t1, t2), m/s; ``v_minus[0] < 0``.
    e_n : float
        Energetic coefficient in [0, 1]: ``W_restitution = -e_n^2 W_compression``.
    mu_s, mu_k : float
        Friction coefficients (``inf`` never slides).
    max_phases, max_evals : int
        Bounds on the stick/slip phases and on the sliding phases' right-hand-side
        evaluations (a typical impact takes tens to a few thousand); beyond either,
        ``SimulationError`` instead of an unbounded run.

    Returns
    -------
    P : ndarray (3,)
        Impulse on (n, t1, t2), N s.
    info : dict
        ``through`` ("stick", "slip" or "slip-stick"), ``p_c`` (normal impulse
        at the end of compression, N s), ``W_c`` (normal work of compression, J).

    Notes
    -----
    Piecewise in the normal impulse ``p``: while sliding the tangential
    velocity obeys ``dv_t/dp = K_tn - mu_k K_tt v_t/|v_t|`` (integrated by
    DOP853 at rtol 1e-13; straight-line slip, as for a sphere, is a linear
    field and exact), while sticking ``dv_t/dp = 0`` and ``dv_n/dp`` is the
    Schur complement ``K_nn - K_nt K_tt^-1 K_tn``.  The normal work
    ``W(p) = int v_n dp`` is carried as a state.
    """
    from scipy.integrate import solve_ivp
    K = np.asarray(K, float)
    v0 = np.asarray(v_minus, float)
    if not v0[0] < 0:
        return np.zeros(3), {"through": "none", "p_c": 0.0, "W_c": 0.0}
    scale_v = float(np.linalg.norm(v0))
    vtol = 1e-13 * scale_v
    # state s = (P_t1, P_t2, v_n, v_t1, v_t2, W); independent variable p
    s = np.array([0.0, 0.0, v0[0], v0[1], v0[2], 0.0])
    p = 0.0
    W_c = None
    p_c = None
    phases = []
    rate_st = _stick_rate(K)
    k_stick = K[0, 0] + K[0, 1:] @ rate_st
    d_prev = None
    turned = False
    can_stick = math.isinf(mu_s) or np.linalg.norm(rate_st) <= mu_s * (1 + 1e-12)
    budget = [0]  # right-hand-side evaluations of all sliding phases of this impact
    for _ in range(max_phases):
        vt = s[3:5]
        spd = float(np.linalg.norm(vt))
        target = None if W_c is None else (1.0 - e_n**2) * W_c
        if spd <= vtol and (math.isinf(mu_s) or np.linalg.norm(rate_st) <= mu_s * (1 + 1e-12)):
            # ---- sticking: everything linear in p
            phases.append("stick")
            a = k_stick
            vn = s[2]
            if W_c is None:
                dp = -vn / a                       # to v_n = 0
                W = s[5] + vn * dp + 0.5 * a * dp**2
                s = np.array([*(s[:2] + rate_st * dp), 0.0, 0.0, 0.0, W])
                p += dp
                W_c, p_c = W, p
                if e_n == 0.0:
                    break
                continue
            # restitution: W(p + dp) = target; v_n = vn + a dp, W = s5 + vn dp + a dp^2/2
            need = target - s[5]                   # >= 0 ... (W decreases: target - W <= 0?)
            # W_c < 0 and target = (1 - e^2) W_c >= W_c: the work rises by -e^2 W_c >= 0
            disc = vn * vn + 2.0 * a * need
            dp = (-vn + math.sqrt(max(disc, 0.0))) / a
            s = np.array([*(s[:2] + rate_st * dp), vn + a * dp, 0.0, 0.0, target])
            p += dp
            break
        # ---- sliding
        if spd <= vtol:
            mu = mu_k
            d = _onset_dir(K, mu, d_prev)
            phases.append("slip")
        else:
            mu = mu_k
            d = vt / spd
            phases.append("slip")
        dref = d.copy()

        def rhs(pp, ss, mu=mu, d=d):
            # the slip direction, continued smoothly through v_t = 0 (as engine.py does):
            # the located stop event ends the phase there.  Only *near* 0: a slip that
            # has turned away from d while still fast is followed as it is (flipping it
            # there made the field discontinuous on the line v_t . d = 0, where a coupled
            # K held the slip at ~2e-6 |v-| and DOP853 took > 500,000 steps in place)
            vt_ = ss[3:5]
            budget[0] += 1
            if budget[0] > max_evals:
                raise SimulationError(
                    "impact", f"Stronge impact: sliding phase not ended within {max_evals:,} "
                    "evaluations (K, v- too ill-conditioned)")
            flip = vt_ @ d < 0.0 and math.hypot(vt_[0], vt_[1]) <= 1e3 * vtol
            m = (-vt_ if flip else vt_) + vtol * d
            e = m / math.hypot(m[0], m[1])
            dPt = -mu * e
            dv = K[:, 0] + K[:, 1:] @ dPt
            return np.array([dPt[0], dPt[1], dv[0], dv[1], dv[2], ss[2]])

        def ev_stop(pp, ss, dref=dref):
            return float(ss[3:5] @ dref)
        ev_stop.terminal, ev_stop.direction = True, -1
        evs = [ev_stop]
        if W_c is None:
            def ev_c(pp, ss):
                return ss[2]
            ev_c.terminal, ev_c.direction = True, 1
            evs.append(ev_c)
        else:
            def ev_r(pp, ss, target=target):
                return ss[5] - target
            ev_r.terminal, ev_r.direction = True, 1
            evs.append(ev_r)

        # a slip that has turned by more than 90 degrees near its stop (K_tt anisotropic or
        # K_tn coupling) can crawl at a small speed, its direction field singular at 0: once
        # it has turned, its speed falling to 1e-6 |v-| ends it as a stop where it can stick
        # (the impulse leaves that residual slip; issue 10).  Straight slips never turn.
        v_slow = 1e-6 * scale_v if (turned and can_stick) else 10.0 * vtol

        def ev_slow(pp, ss, v_slow=v_slow):
            return math.hypot(ss[3], ss[4]) - v_slow
        ev_slow.terminal, ev_slow.direction = True, -1
        evs.append(ev_slow)
        # a generous bound on the remaining impulse
        span = 10.0 * (abs(s[2]) + scale_v) / max(min(np.linalg.eigvalsh(K)), 1e-300) + 1e-300
        sol = solve_ivp(rhs, (p, p + span), s, method="DOP853", rtol=1e-13,
                        atol=1e-15 * np.array([span, span, scale_v, scale_v, scale_v,
                                               span * scale_v]), events=evs)
        if sol.status != 1:
            raise SimulationError("impact", "Stronge impact: no end of the sliding phase found")
        i = 0 if len(sol.t_events[0]) and (not len(sol.t_events[1])
                                           or sol.t_events[0][0] <= sol.t_events[1][0]) else 1
        slow = False
        if len(sol.t_events[2]) and (not len(sol.t_events[i])
                                     or sol.t_events[2][0] < sol.t_events[i][0]):
            p = float(sol.t_events[2][0])
            s = sol.y_events[2][0].copy()
            i, slow = 0, True                       # a stop
        else:
            p = float(sol.t_events[i][0])
            s = sol.y_events[i][0].copy()
        d_prev = d
        if i == 0:
            # tangential speed along the reference reached zero
            sp = float(np.linalg.norm(s[3:5]))
            if sp > 1e3 * vtol and not slow:  # the slip turned by > 90 degrees: re-reference
                turned = True
                continue
            s[3:5] = 0.0
            continue
        if W_c is None:
            s[2] = 0.0
            W_c, p_c = s[5], p
            if e_n == 0.0:
                break
            continue
        s[5] = target
        break
    else:
        raise SimulationError("impact", f"Stronge impact: more than {max_phases} phases")
    if s[2] < -vtol:
        raise SimulationError("impact", "Stronge impact ended approaching (v_n < 0)")
    P = np.array([p, s[0], s[1]])
    through = "stick" if set(phases) == {"stick"} else ("slip" if "stick" not in phases
                                                         else "slip-stick")
    return P, {"through": through, "p_c": p_c, "W_c": W_c}


def garwin(K, v_minus, e_n: float, e_t: float, mu_s: float, mu_k: float):
    """Garwin's superball: ``v+ = (-e_n v_n-, -e_t v_t-)`` when admissible, else Stronge.

    Returns ``(P (3,), info)`` with ``info["through"]`` "grip" (the algebraic
    law) or Stronge's phase name (the contact slid: the grip needed more than
    ``mu_s P_n``, or the algebraic law would have pulled or gained energy).
    """
    K = np.asarray(K, float)
    v0 = np.asarray(v_minus, float)
    vp = np.array([-e_n * v0[0], -e_t * v0[1], -e_t * v0[2]])
    P = np.linalg.solve(K, vp - v0)
    ok = (P[0] >= 0.0 and (math.isinf(mu_s) or math.hypot(P[1], P[2]) <= mu_s * P[0] * (1 + 1e-12))
          and delta_T(P, v0, vp) <= 1e-14 * float(v0 @ np.linalg.solve(K, v0)))
    if ok:
        return P, {"through": "grip"}
    return stronge(K, v0, e_n, mu_s, mu_k)


def normal_lcp(D, vn):
    """``P >= 0, w = D P + vn >= 0, P . w = 0`` for a symmetric PSD ``D`` (m x m).

    Solved as ``min 1/2 P D P + vn P, P >= 0`` = non-negative least squares
    ``min |S^1/2 U^T P + S^-1/2 U^T vn|`` (``D = U S U^T``; Lawson-Hanson
    active set, exact in finitely many steps).  Returns P (m,), N s.
    """
    from scipy.optimize import nnls
    D = np.asarray(D, float)
    vn = np.asarray(vn, float)
    s, U = np.linalg.eigh(D)
    # Nearly redundant contacts (levers 1e-8 m apart) give eigenvalues down to
    # round-off.  Dropping them would drop vn's component there too and leave a
    # contact approaching; instead they are floored at 1e-13 of the largest
    # (D + Delta with |Delta| <= 1e-13 |D|: w = D P + vn is off by at most
    # 1e-13 |D| |P|), and NNLS keeps P >= 0 out of the near-null directions.
    s_max = max(float(s.max()), 0.0) if s.size else 0.0
    if s_max <= 0.0:
        return np.zeros_like(vn)
    sc = np.maximum(s, s_max * 1e-13)
    A = (np.sqrt(sc)[:, None] * U.T)
    b = -(U.T @ vn) / np.sqrt(sc)
    P, _ = nnls(A, b, maxiter=50 * max(len(vn), 1))
    return P


def _disk_min(A, b, rho):
    """``argmin 1/2 x A x + b x`` over ``|x| <= rho`` for a 2 x 2 SPD ``A`` (on the circle).

    Called when the unconstrained minimiser ``-A^-1 b`` lies outside the disk: then
    ``x = -(A + lam E)^-1 b`` with the ``lam >= 0`` at which ``|x| = rho`` (Moré and
    Sorensen's secular equation ``1/|x(lam)| = 1/rho``, Newton's method from ``lam = 0``,
    which converges monotonically for it), solved for ``b / |b|`` so that nothing
    overflows.  ``A x + b = -lam x``: the slip ``A x + b`` is opposite to the impulse
    ``x``, which is Coulomb's sliding law.
    """
    nb = math.hypot(float(b[0]), float(b[1]))
    if not rho > 0.0 or nb == 0.0:
        return np.zeros(2)
    a, Q = np.linalg.eigh(A)
    a_max = float(a.max())
    if rho * a_max <= 1e-13 * nb:
        # lam ~ |b| / rho >> |A|: x = -rho b / |b| to a relative 1e-13 (the next term of
        # (A + lam E)^-1 b = b / lam - A b / lam^2 + ...)
        return -rho * np.asarray(b, float) / nb
    a = np.maximum(a, 1e-15 * a_max)
    c = Q.T @ (np.asarray(b, float) / nb)
    r = rho / nb                                  # |y| = r for y = x / |b|
    lam = 0.0
    for _ in range(200):
        d = a + lam
        y = c / d
        ny = math.hypot(float(y[0]), float(y[1]))
        # phi(lam) = 1/|y| - 1/r; phi' = sum(c^2 / d^3) / |y|^3
        dphi = float(np.sum(y * y / d)) / (ny * ny * ny)
        step = (1.0 / r - 1.0 / ny) / dphi           # Newton: -phi / phi'
        lam += step
        if abs(step) <= 1e-15 * max(lam, a_max):
            break
    return -nb * (Q @ (c / (a + lam)))


def restitution_friction(Gs, Winv, u_c, R_n, mu_s, mu_k, fixed=None,
                         max_sweeps: int = 5000, stick_sweeps: int = 500):
    """Restitution impulses of a simultaneous impact: Poisson's normals with their friction.

    The restitution adds to the state ``u_c`` at the end of compression at least the
    normal impulses ``R_n`` (Poisson: ``e_n`` times the compression's), more only where a
    contact would otherwise be driven in (``w_n >= 0`` after it, complementary to the
    excess ``x_n - R_n >= 0``: the friction of one wall can push a ball into the other),
    and friction by Coulomb's law with the normal impulse ``x_n`` it has, against the
    slip ``w_t`` *after* the restitution:

        w_t = 0 and |x_t| <= mu_s x_n      (sticks), or
        x_t = -mu_k x_n w_t / |w_t|        (slides).

    With ``mu_s = mu_k`` and no contact driven in, these are the optimality conditions
    of the least kinetic energy after the phase over ``|x_t,c| <= mu x_n,c`` (maximal
    dissipation with known normals, a strictly convex problem in the speeds).  Solved by
    projected block Gauss-Seidel: each contact in turn takes the least normal impulse
    ``>= R_n`` that leaves ``w_n >= 0``, then the exact minimiser of its 2 x 2 friction
    block given the others (stick if inside its ``mu_s`` disk, else the ``mu_k`` circle,
    :func:`_disk_min`).  With ``mu_s > mu_k`` the stick test can make the sweeps cycle
    (a contact sticks in one sweep and slides in the next); after ``stick_sweeps``
    without settling, the problem is solved again with ``mu_s = mu_k`` (a convex problem;
    its sliding contacts are Coulomb's for any ``mu_s >= mu_k``, and a contact that
    sticks there sticks inside ``mu_k`` <= ``mu_s``).

    Parameters
    ----------
    Gs : list of m arrays (3, n)
        Contact velocity rows ``(n, t1, t2)`` on the generalised speeds (n,), m/s per
        unit of u.
    Winv : ndarray (n, n)
        Inverse mass matrix.
    u_c : ndarray (n,)
        Generalised speeds at the end of compression.
    R_n : array (m,)
        Least restitution normal impulses, N s (>= 0).
    mu_s, mu_k : arrays (m,)
        Friction coefficients (``inf``: the contact sticks whatever it takes).
    fixed : dict index -> ndarray (3,), optional
        Contacts whose whole restitution impulse is prescribed (Garwin's ``e_t``
        grip); they enter the others' slip but are not solved.

    Returns
    -------
    R : ndarray (m, 3)
        Restitution impulses on ``(n, t1, t2)``, N s (``R[:, 0] >= R_n``).
    modes : list of m str
        ``"stick"``, ``"slip"`` (on the ``mu_k`` circle), ``"fixed"`` or ``"none"``
        (no normal impulse or no friction: no friction impulse).
    sweeps : int
        Gauss-Seidel sweeps taken in all (``stick_sweeps + max_sweeps + 1`` if they did
        not settle to 1e-13 of the largest impulse; the impulses are still inside
        their cones).
    """
    m = len(Gs)
    fixed = fixed or {}
    lo = np.asarray(R_n, float)
    mu_s = np.asarray(mu_s, float)
    mu_k = np.asarray(mu_k, float)
    G = np.vstack(Gs)                                   # (3 m, n)
    D = G @ Winv @ G.T                                  # (3 m, 3 m) Delassus
    w0 = G @ u_c                                        # (3 m,) contact velocities at u_c
    free = [i for i in range(m) if i not in fixed]
    rough = mu_s > 0.0

    def sweeps(ms, cap):
        R = np.zeros((m, 3))
        R[:, 0] = lo
        for i, P in fixed.items():
            R[i] = P
        w = w0 + D @ R.ravel()                          # contact velocities after
        modes = ["fixed" if i in fixed else "none" for i in range(m)]
        for sweep in range(1, cap + 1):
            moved = 0.0
            for i in free:
                k = 3 * i
                # normal: the least impulse >= lo that leaves w_n >= 0
                xn = max(lo[i], R[i, 0] - w[k] / D[k, k]) if D[k, k] > 0.0 else lo[i]
                d = xn - R[i, 0]
                if d:
                    w += D[:, k] * d
                    R[i, 0] = xn
                    moved = max(moved, abs(d))
                t = slice(k + 1, k + 3)
                if not (rough[i] and R[i, 0] > 0.0):
                    if np.any(R[i, 1:]):                # its normal fell back to 0: no friction
                        d = -R[i, 1:].copy()
                        w += D[:, t] @ d
                        R[i, 1:] = 0.0
                        moved = max(moved, float(np.max(np.abs(d))))
                    modes[i] = "none"
                    continue
                A = D[t, t]
                b = w[t] - A @ R[i, 1:]                 # slip without this friction
                ev, Q = np.linalg.eigh(A)               # SPD; floored against round-off
                x = -(Q @ ((Q.T @ b) / np.maximum(ev, 1e-15 * max(float(ev.max()), 1e-300))))
                modes[i] = "stick"                      # the stick impulse, if in its cone
                if not (math.hypot(x[0], x[1]) <= ms[i] * R[i, 0]):
                    x = _disk_min(A, b, mu_k[i] * R[i, 0])
                    modes[i] = "slip"
                d = x - R[i, 1:]
                if np.any(d):
                    w += D[:, t] @ d
                    R[i, 1:] = x
                    moved = max(moved, float(np.max(np.abs(d))))
            if moved <= 1e-13 * max(float(np.max(np.abs(R))), 1e-300):
                return R, modes, sweep, True
        return R, modes, cap, False

    R, modes, n1, ok = sweeps(mu_s, stick_sweeps)
    if ok:
        return R, modes, n1
    R, modes, n2, ok = sweeps(np.minimum(mu_s, mu_k), max_sweeps)
    return R, modes, n1 + n2 + (0 if ok else 1)


def restitution_scale(T0: float, Tc: float, a: float, bq: float) -> float:
    """Largest ``s`` in [0, 1] with ``T(u_c + s du) = Tc + s bq + s^2 a <= T0`` (J).

    The Poisson restitution ``du`` added to the compression's end state ``u_c``
    (kinetic energy ``Tc``) is scaled down only if in full (``s = 1``) it would end
    above the pre-impact energy ``T0``; ``a = T(du)``, ``bq = u_c^T W du``.
    """
    if Tc + bq + a > T0 and a > 0:
        return max(0.0, (-bq + math.sqrt(max(bq * bq + 4 * a * (T0 - Tc), 0.0))) / (2 * a))
    return 1.0


def inelastic_passes(u, approaching, resolve, max_passes: int):
    """Inelastic impacts after a restitution while a contact still approaches.

    ``approaching(u) -> bool``; ``resolve(u) -> u`` (one inelastic Coulomb impact,
    accumulating its impulses itself).  At most ``max_passes`` of them.
    Returns ``(u, passes, settled)``; ``passes`` counts the restitution's own pass
    too (1 when none was needed), ``settled`` is False if contacts still approach.
    """
    passes = 1
    while approaching(u):
        if passes > max_passes:
            return u, passes, False
        u = resolve(u)
        passes += 1
    return u, passes, True


def poisson_simultaneous(D, vn, e, tol_v: float, max_passes: int = 20):
    """Simultaneous frictionless impact of ``m`` contacts (Poisson restitution by LCP).

    1. Compression: the inelastic LCP ``P_c = normal_lcp(D, vn)`` (every
       contact ends with ``v_n >= 0``; ``T`` falls by ``1/2 P_c D P_c``).
    2. Restitution: the impulses ``e_c P_c,c`` are added (Poisson's law per
       contact); with one common ``e`` the energy after is exactly
       ``T(u_c) + e^2/2 P_c D P_c <= T(u-)``; with mixed ``e_c`` the restitution
       impulse is scaled down (by the largest factor in [0, 1]) if it would
       give back more than compression took.
    3. Any contact still approaching gets a further inelastic LCP pass
       (dissipative), until none approaches.

    Returns (P (m,), passes).
    """
    D = np.asarray(D, float)
    vn = np.asarray(vn, float)
    e = np.broadcast_to(np.asarray(e, float), vn.shape)
    Pc = normal_lcp(D, vn)
    lost = 0.5 * Pc @ D @ Pc
    Rr = e * Pc
    wc = D @ Pc + vn                    # >= 0, complementary to Pc
    gain = Rr @ wc + 0.5 * Rr @ D @ Rr  # T(u+) - T(u_c)
    if gain > lost:                     # mixed coefficients only: scale the restitution
        a, b = 0.5 * Rr @ D @ Rr, Rr @ wc
        sc = (-b + math.sqrt(b * b + 4 * a * lost)) / (2 * a)
        Rr = Rr * min(1.0, sc)
    P = Pc + Rr
    passes = 1
    for _ in range(max_passes):
        w = D @ P + vn
        if w.min() >= -tol_v:
            break
        P = P + normal_lcp(D, w)
        passes += 1
    return P, passes
