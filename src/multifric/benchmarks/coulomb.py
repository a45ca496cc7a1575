"""Exact-Coulomb reference: an event-driven integrator with no regularising speed.

Kept apart from the engine (like :mod:`multifric.benchmarks.sphere`): it
reuses only the contact kinematics (``J``, ``Jdot u``, ``v_c``: the compiled
kinematics helpers) and the mass matrix ``W``; the friction law, the linear
solve, the phases, the event handling and the time stepping are its own
(scipy's DOP853 stepped one step at a time, with its own event scan).

Coulomb's law at one contact (no eps):

* **stick** (``v = 0``): the contact force is whatever keeps ``v = 0``
  (``J udot = -Jdot u``, eqs 38-47); allowed while it is inside the static
  cone, ``|F_t| <= mu_s tau1`` (eq. 48).  When the required force leaves the
  cone the contact breaks away.
* **slip** (``v != 0``): ``F_t = -mu_k tau1 v/|v|`` exactly (eq. 2).  When
  the slip speed falls to zero the contact sticks if the sticking force is
  inside the cone, and slips on otherwise.
* **start** (leaving ``v = 0``): the slip direction is the Coulomb-consistent
  one -- a unit vector ``s`` such that slipping along ``s`` with friction
  ``-mu_k tau1 s`` accelerates the contact point along ``+s`` (the limit of
  the slip law as ``v -> 0``).  Of the consistent directions the one nearest
  eq. (49)'s ``v0`` (opposite the static force) is taken; where none has a
  clear acceleration (``mu_s = mu_k`` at a grazing exit) ``v0`` itself.  The
  friction keeps that fixed direction until ``|v|`` reaches ``v_go``, then is
  ``-mu_k tau1 v/|v|``.

Two numerical parameters remain, and the answer converges as both go to 0:
the solver tolerance and ``v_stop``, the slip speed taken as "has reached
zero" (the contact is then projected onto ``v = 0`` by the smallest
impulse; the time and impulse this neglects are O(v_stop / |a|) and
O(M v_stop)).  ``v_go = 10 v_stop``.

Single-contact scenes only (one body on the plane).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from .. import _kernel as _K
from ..errors import ParameterError, check_positive
from ..rotation import euler123_from_C, quat_to_C

__all__ = ["CoulombReference", "CoulombResult", "coulomb_reference"]

STICK, SLIP, START = "stick", "slip", "start"


@dataclass
class CoulombResult:
    """Samples and events of an exact-Coulomb run.

    Attributes
    ----------
    t : ndarray (n,)
        Sample times, s.
    y : ndarray (n, 12)
        States ``[q (4), u1..u6, x2, x3]`` (the engine's body layout).
    q1_deg : ndarray (n,)
        Spin angle q1 (body-fixed 1-2-3), deg, unwrapped.
    phase : list of str (n,)
        ``"stick"``, ``"start"`` or ``"slip"`` at each sample.
    v_slip : ndarray (n,)
        Slip speed |v|, m/s.
    tau : ndarray (n, 3)
        Applied contact force (tau1, tau2, tau3), N.
    tau_stick : ndarray (n, 3)
        The force that would keep the contact sticking at that state, N
        (the "required" friction).
    events : list of (t, from, to)
        Phase switches.
    event_y : list of ndarray (12,)
        State just after each switch (projected onto v = 0 for a stick).
    nfev : int
        Right-hand-side evaluations.
    status : str
        ``"completed"`` or the reason the run stopped.
    n_steps : int
        Accepted DOP853 steps (the mean step is ``t_end / n_steps``).
    """

    t: np.ndarray
    y: np.ndarray
    q1_deg: np.ndarray
    phase: list
    v_slip: np.ndarray
    tau: np.ndarray
    tau_stick: np.ndarray
    events: list = field(default_factory=list)
    event_y: list = field(default_factory=list)
    nfev: int = 0
    status: str = "completed"
    n_steps: int = 0

    @property
    def n_sticks(self) -> int:
        """Number of slip -> stick switches (stick-slip cycles)."""
        return sum(1 for e in self.events if e[2] == STICK)


class CoulombReference:
    """Event-driven exact-Coulomb integrator for a single-contact scene.

    Parameters
    ----------
    scene : Scene
        One body; its law supplies only ``mu_s`` and ``mu_k``.
    rtol, atol : float
        DOP853 tolerances (atol on every state: quaternion, rad/s, m/s, m).
    v_stop : float
        m/s, > 0: slip speed treated as zero (see the module docstring).
    beta : float
        Drift damping of the velocity constraints, 1/s (zero on the constraint).
    max_switches_per_instant : int
        A run stops with status ``"chatter"`` if more switches than this happen
        within ``1e-9`` s.
    substeps : int
        Event samples per step on the dense output (plus the refinement of
        sampled interior extrema).
    """

    def __init__(self, scene, rtol=1e-10, atol=1e-12, v_stop=1e-9, beta=10.0,
                 max_switches_per_instant=4, substeps=8):
        from ..system import UnifiedSystem
        if len(scene.placements) != 1:
            raise ParameterError("scene", scene.name, "the Coulomb reference takes one body "
                                 f"(has {len(scene.placements)})")
        self.rtol = check_positive("rtol", rtol)
        self.atol = check_positive("atol", atol)
        self.v_stop = check_positive("v_stop", v_stop)
        self.v_go = 10.0 * self.v_stop
        self.scene = scene
        law = scene.placements[0].law
        self.mu_s, self.mu_k = float(law.mu_s), float(law.mu_k)
        self.body = scene.placements[0].body
        self.sys = UnifiedSystem(scene, beta=beta)  # kinematics (J, Jdot u, v_c) only
        self.W = self.sys.W
        self.Wi = self.sys.W_inv
        self.I = np.asarray(self.body.inertia, float)
        self.M = float(self.body.mass)
        self.g = float(scene.g)
        self.max_switches = int(max_switches_per_instant)
        self.substeps = int(substeps)
        self.nfev = 0
        self.n_steps = 0
        if self.sys._py_bodies:
            raise ParameterError("scene", scene.name, "the Coulomb reference needs a body with "
                                 "a compiled contact formula (ellipsoid or sphere)")
        self._raw = np.empty(_K.KIN_SIZE)
        self._J = np.zeros((3, 6))
        self._J[:, 3:] = np.eye(3)

    # ---- mechanics ---------------------------------------------------------
    def _kin(self, y):
        """J (3, 6), bias = Jdot u + beta v_c (3,), v_c (3,) from the kinematics helpers."""
        raw = self._raw
        _K.contact_kin(np.ascontiguousarray(y, dtype=float), 0, self.sys._bp[0], self.sys.beta,
                       self.sys._sp[0], raw)
        J = self._J
        J[:, :3] = raw[_K.K_JW:_K.K_JW + 9].reshape(3, 3)
        return _Kin(J.copy(), raw[_K.K_VC:_K.K_VC + 3].copy(), raw[_K.K_BIAS:_K.K_BIAS + 3].copy())

    def _Q(self, y):
        """Q of eq. (32): (-omega x I omega, -M g, 0, 0)."""
        w0, w1, w2 = y[4], y[5], y[6]
        h = self.I @ y[4:7]
        return np.array([-(w1 * h[2] - w2 * h[1]), -(w2 * h[0] - w0 * h[2]),
                         -(w0 * h[1] - w1 * h[0]), -self.M * self.g, 0.0, 0.0])

    def _stick(self, y, kin=None):
        """(udot, F) with the contact held: W udot = Q + J^T F, J udot = -Jdot u."""
        kin = self._kin(y) if kin is None else kin
        J = kin.J
        A = np.zeros((9, 9))
        A[:6, :6] = self.W
        A[:6, 6:] = -J.T
        A[6:, :6] = J
        b = np.concatenate([self._Q(y), -kin.bias])
        x = np.linalg.solve(A, b)
        return x[:6], x[6:]

    def _slip(self, y, s, kin=None):
        """(udot, F) slipping with friction -mu_k tau1 s (s: unit (n2, n3) vector)."""
        kin = self._kin(y) if kin is None else kin
        J = kin.J
        d = np.array([1.0, -self.mu_k * s[0], -self.mu_k * s[1]])
        WiQ = self.Wi @ self._Q(y)
        WiJd = self.Wi @ (J.T @ d)
        G = float(J[0] @ WiJd)
        if not G > 0.0:
            raise _Stop("singular system")
        tau1 = (-kin.bias[0] - J[0] @ WiQ) / G
        return WiQ + WiJd * tau1, tau1 * d

    def _forces(self, y, phase, s):
        kin = self._kin(y)
        if phase == STICK:
            return self._stick(y, kin)
        if phase == SLIP:
            v = kin.v_c[1:]
            sp = math.hypot(v[0], v[1])
            s = v / sp if sp > 0 else np.zeros(2)
        return self._slip(y, s, kin)

    def _rhs(self, phase, s):
        def f(t, y):
            self.nfev += 1
            udot, _ = self._forces(y, phase, s)
            q, w = y[0:4], y[4:7]
            k = 10.0 * (1.0 - q @ q)
            dy = np.empty(12)
            dy[0] = 0.5 * (-q[1] * w[0] - q[2] * w[1] - q[3] * w[2]) + k * q[0]
            dy[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]) + k * q[1]
            dy[2] = 0.5 * (q[0] * w[1] - q[1] * w[2] + q[3] * w[0]) + k * q[2]
            dy[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]) + k * q[3]
            dy[4:10] = udot
            dy[10], dy[11] = y[8], y[9]
            return dy
        return f

    def _speed(self, y):
        v = self._kin(y).v_c
        return math.hypot(v[1], v[2])

    def stick_ratio(self, y):
        """|F_t*| / (mu_s tau1*) of the sticking force at ``y`` (dimensionless)."""
        _, F = self._stick(y)
        return math.hypot(F[1], F[2]) / (self.mu_s * F[0])

    def _margin(self, y):
        _, F = self._stick(y)
        return self.mu_s * F[0] - math.hypot(F[1], F[2])

    def project(self, y):
        """Remove the slip (and normal speed) by the smallest impulse (mass metric)."""
        kin = self._kin(y)
        J = kin.J
        u = y[4:10]
        lam = np.linalg.solve(J @ self.Wi @ J.T, J @ u)
        y = y.copy()
        y[4:10] = u - self.Wi @ J.T @ lam
        return y

    def start_direction(self, y):
        """Coulomb-consistent slip direction at ``v = 0`` (unit (n2, n3) vector).

        Roots of ``s x a_t(s) = 0`` with ``s . a_t(s) > 0`` on the unit circle
        (``a_t`` the tangential acceleration of the contact point when slipping
        along ``s``), nearest eq. (49)'s ``v0 = -F_t / |F_t|``.
        """
        kin = self._kin(y)
        _, F = self._stick(y, kin)
        n = math.hypot(F[1], F[2])
        v0 = np.array([-F[1], -F[2]]) / n if n > 0 else np.array([1.0, 0.0])
        th0 = math.atan2(v0[1], v0[0])

        def acc(th):
            s = np.array([math.cos(th), math.sin(th)])
            udot, _ = self._slip(y, s, kin)
            a = kin.J @ udot + kin.bias
            return s, a[1:]

        def cross(th):
            s, a = acc(th)
            return s[0] * a[1] - s[1] * a[0]

        ths = th0 + np.linspace(-math.pi, math.pi, 145)
        cs = [cross(t) for t in ths]
        best = None
        scale = self.g
        for i in range(len(ths) - 1):
            if cs[i] == 0.0 or cs[i] * cs[i + 1] < 0.0:
                r = ths[i] if cs[i] == 0.0 else brentq(cross, ths[i], ths[i + 1], xtol=1e-14)
                s, a = acc(r)
                if s @ a > 1e-9 * scale:
                    dist = abs(math.remainder(r - th0, 2 * math.pi))
                    if best is None or dist < best[0]:
                        best = (dist, s)
        if best is None:
            return v0
        return best[1]

    # ---- the run -----------------------------------------------------------
    def run(self, t_end, output_rate=200.0, t_eval=None) -> CoulombResult:
        """Integrate from the scene's initial state to ``t_end`` (s)."""
        t_end = check_positive("t_end", t_end)
        if t_eval is None:
            t_eval = np.linspace(0.0, t_end, int(round(t_end * output_rate)) + 1)
        t_eval = np.asarray(t_eval, float)
        y = self.scene.initial_state()[:12].astype(float)
        y[:4] /= np.linalg.norm(y[:4])
        if self._speed(y) <= self.v_stop:
            y = self.project(y)
            phase = STICK if self._margin(y) > 0 else START
        else:
            phase = SLIP
        s = self.start_direction(y) if phase == START else None
        t = 0.0
        ts, ys, phs, svals = [], [], [], []
        events, event_y = [], []
        status = "completed"
        recent = []
        while t < t_end:
            evs = self._events(phase, s)
            seg = self._segment(phase, s, t, y, t_end, evs)
            if isinstance(seg, str):
                status = seg
                break
            t1, pieces, hit = seg
            for tj in t_eval[(t_eval >= t) & (t_eval <= t1)]:
                if ts and tj <= ts[-1]:
                    continue
                ts.append(float(tj))
                ys.append(_eval_pieces(pieces, float(tj)))
                phs.append(phase)
                svals.append(s)
            if hit is None:
                break
            i, t, y = hit
            y = y.copy()
            y[:4] /= np.linalg.norm(y[:4])
            old = phase
            if phase == STICK:
                if i == 1:
                    status = "contact lost"
                    break
                phase, s = START, self.start_direction(y)
            elif phase == SLIP:
                if i == 1:
                    status = "contact lost"
                    break
                yp = self.project(y)
                if self._margin(yp) > 0.0:
                    phase, s, y = STICK, None, yp
                else:
                    phase, s = START, self.start_direction(yp)
            else:  # START
                if i == 1:
                    status = "contact lost"
                    break
                phase, s = SLIP, None
            events.append((t, old, phase))
            event_y.append(y.copy())
            recent = [x for x in recent if x > t - 1e-9] + [t]
            if len(recent) > self.max_switches:
                status = "chatter"
                break
        ts = np.array(ts)
        Y = np.array(ys)
        q1, vs, tau, taus = [], [], [], []
        for j in range(ts.size):
            q1.append(euler123_from_C(quat_to_C(Y[j, :4]))[0])
            kin = self._kin(Y[j])
            vs.append(math.hypot(kin.v_c[1], kin.v_c[2]))
            try:
                _, F = self._forces(Y[j], phs[j], svals[j])
            except _Stop:
                F = np.full(3, np.nan)
            tau.append(F)
            taus.append(self._stick(Y[j], kin)[1])
        q1 = np.degrees(np.unwrap(np.array(q1)))
        return CoulombResult(ts, Y, q1, phs, np.array(vs), np.array(tau), np.array(taus),
                             events, event_y, self.nfev, status, self.n_steps)

    def _segment(self, phase, s, t0, y0, t_end, evs):
        """Integrate one phase until an event; (t1, pieces, hit) or a failure string.

        Each accepted DOP853 step is scanned at ``substeps`` points of its dense
        output; a sign change is located by Brent's method, and a sampled
        interior extremum that approaches zero without crossing is refined by a
        bounded scalar search (a shallow exit between two samples is not lost).
        """
        from scipy.integrate import DOP853
        from scipy.optimize import minimize_scalar
        solver = DOP853(self._rhs(phase, s), t0, y0, t_end, rtol=self.rtol, atol=self.atol)
        pieces = []
        prev = [f(t0, y0) for f, _ in evs]
        m = self.substeps
        while solver.status == "running":
            msg = solver.step()
            self.n_steps += 1
            if solver.status == "failed":
                return f"solver failed: {msg}"
            ta, tb = solver.t_old, solver.t
            d = solver.dense_output()
            pieces.append((ta, tb, d))
            tj = [ta + (tb - ta) * j / m for j in range(1, m + 1)]
            vals = [[f(x, d(x)) for f, _ in evs] for x in tj]
            cands = []
            for e, (f, dirn) in enumerate(evs):
                g = [dirn * -prev[e]] + [dirn * -v[e] for v in vals]  # > 0: pre side
                tt = [ta] + tj
                if g[0] <= 0.0:  # not armed (at or past the crossing at the start)
                    continue
                root = None
                for j in range(1, len(g)):
                    if g[j] <= 0.0:
                        root = (tt[j - 1], tt[j])
                        break
                if root is None:
                    # interior minimum of g among the samples: refine it
                    j = int(np.argmin(g[1:-1])) + 1 if len(g) > 2 else None
                    if j is not None and g[j] < g[j - 1] and g[j] <= g[j + 1] and \
                            g[j] < 0.2 * max(g[0], g[-1]):
                        fun = lambda x: dirn * -f(x, d(x))  # noqa: E731
                        opt = minimize_scalar(fun, bounds=(tt[j - 1], tt[j + 1]),
                                              method="bounded", options={"xatol": 1e-12})
                        if opt.fun <= 0.0:
                            root = (tt[j - 1], float(opt.x))
                if root is not None:
                    fun = lambda x: dirn * -f(x, d(x))  # noqa: E731
                    lo, hi = root
                    if fun(hi) == 0.0:
                        r = hi
                    else:
                        r = brentq(fun, lo, hi, xtol=1e-14, rtol=4 * np.finfo(float).eps)
                        # the post side of the root
                        while fun(r) > 0.0 and r < hi:
                            r = min(hi, r + 1e-14 * max(1.0, abs(r)))
                    cands.append((r, e))
            if cands:
                r, e = min(cands)
                pieces[-1] = (ta, r, d)
                return r, pieces, (e, r, d(r))
            prev = vals[-1]
        return solver.t, pieces, None

    def _events(self, phase, s):
        def lost(t, y):
            _, F = self._forces(y, phase, s)
            return F[0]
        if phase == STICK:
            def ev(t, y):
                return self._margin(y)
            ev.direction = -1
        elif phase == SLIP:
            def ev(t, y):
                return self._speed(y) - self.v_stop
            ev.direction = -1
        else:
            def ev(t, y):
                return self._speed(y) - self.v_go
            ev.direction = +1
        return [(ev, ev.direction), (lost, -1)]


class _Kin:
    __slots__ = ("J", "v_c", "bias")

    def __init__(self, J, v_c, bias):
        self.J, self.v_c, self.bias = J, v_c, bias


class _Stop(Exception):
    pass


def _eval_pieces(pieces, t):
    for ta, tb, d in pieces:
        if t <= tb:
            return d(t)
    return pieces[-1][2](t)


def coulomb_reference(scene, t_end, **kw) -> CoulombResult:
    """``CoulombReference(scene, **kw).run(t_end)``."""
    out_kw = {k: kw.pop(k) for k in ("output_rate", "t_eval") if k in kw}
    return CoulombReference(scene, **kw).run(t_end, **out_kw)
