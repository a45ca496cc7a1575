"""Eq. 28 generalised to every closed contact of a body, and the mode search.

For body ``b`` with generalised speeds ``u = (v, omega)`` (mass-centre
velocity and angular velocity, both world measure numbers) the dynamics are

    W u_dot = Q + X lam,     Y u_dot = R                         (eq. 28)

with ``W = diag(M E, I_w)``, ``Q = (M g, -omega x I_w omega)`` and ``lam`` the
unknown force measure numbers of the closed contacts.  A contact ``k`` with
lever ``r_k`` (mass centre -> contact point) has the contact-point Jacobian
``J_k = [E, -skew(r_k)]`` and acceleration ``a_k = J_k u_dot + b_k`` with
``b_k = omega x (omega x r_k) + omega x p_rel``, ``p_rel`` the velocity of the
contact point over the part's surface (zero-curvature-free: exact for any
smooth convex part via its support map).

* sticking: 3 unknowns ``(tau1, tau_t1, tau_t2)`` on ``(n, t1, t2)``; rows
  ``B^T a_k = 0`` (no slip acceleration, no normal acceleration);
* slipping (exact Coulomb): 1 unknown ``tau1``; force ``tau1 (n - mu_k e)``,
  ``e`` the unit slip direction; row ``n . a_k = 0``;
* regularised: as slipping with ``e`` replaced by ``v_t/(|v_t| + eps_v)``;
* open: no unknown, no row.

A body touching only fixed planes is its own *island*: the RHS solves one
small system per body and the cost is linear in the number of bodies.
Bodies joined by closed body pairs are solved together as one island
(issue 10, island.py).  The Schur complement ``A = Y W^-1 X`` is solved by SVD: its minimum-
norm solution gives the unique accelerations even when the contacts are
redundant (``A`` singular; the forces then differ by ``N z``, ``N`` its null
space, and ``X N z = 0`` whenever the rows are redundant); the reported
force distribution is the minimum-norm one unless it leaves a cone, in which
case the distribution of largest cone margin (:func:`conic.max_margin`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError
from ..rotation import quat_to_C
from .conic import max_margin
from .world import BODY_STATES, ContactScene, Pair

__all__ = ["OPEN", "STICK", "SLIP", "REG", "PHASE_NAMES", "body_kin", "contact_kin",
           "solve_body", "find_mode", "active_set_mode", "exhaustive_mode", "mode_violations",
           "Tolerances"]

OPEN, STICK, SLIP, REG = 0, 1, 2, 3
PHASE_NAMES = {OPEN: "open", STICK: "stick", SLIP: "slip", REG: "slip"}


def switch_kinds(a: int, n: int, initial: bool, mu_k: float, touch_down: bool = True) -> list:
    """The named events of one contact going from phase ``a`` to ``n`` at an event.

    ``initial``: the run's first mode (each closed contact is named by its phase);
    ``mu_k``: the contact's kinetic coefficient (a frictionless touch-down into
    slip names no slip); ``touch_down``: name a closing contact ``touch-down``
    (False when the closing was an impact, already logged as one).  Shared by
    single bodies (engine.py) and islands (island.py).
    """
    kinds = []
    if initial:
        if n != OPEN:
            kinds.append(PHASE_NAMES[n])
    elif a == OPEN and n != OPEN:
        if touch_down:
            kinds.append("touch-down")
        if n == STICK or (n == SLIP and mu_k > 0):
            kinds.append(PHASE_NAMES[n])
    elif n == OPEN:
        kinds.append("lift-off")
    elif a == STICK and n == SLIP:
        kinds.append("slip")
    elif a in (SLIP, REG) and n == STICK:
        kinds.append("stick")
    return kinds


@dataclass
class Tolerances:
    """Thresholds of the event logic (absolute, SI units; forces relative to M|g|).

    gap : m        a contact with gap <= gap is a candidate at an event
    v : m/s        slip / approach speeds below this count as zero
    force : -      tau1, cone margins >= -force * scale count as >= 0
    acc : -        normal accelerations >= -acc * |g| count as >= 0
    v_impact : m/s approach speed above which a touch-down is an ``impact``
    v_dir : m/s    slip speed below which the slip direction is held at its onset
                   direction (engine.py)
    """

    gap: float = 1e-9
    v: float = 1e-8
    force: float = 1e-9
    acc: float = 1e-9
    v_impact: float = 1e-6
    v_dir: float = 1e-6


def cross(a, b):
    """a x b for 3-vectors (np.cross costs ~20x more on length-3 arrays)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def slip_axis(vt, e, v_dir):
    """The vector (m/s, not unit) along which a slip held along ``e`` is opposed.

    ``vt`` (3,) m/s: the slip velocity (the generalised slip of a Contensou law); ``e``
    (3,) unit: the slip's reference direction (its onset direction, re-aimed at each
    slip-stop event); ``v_dir`` m/s (``Tolerances.v_dir``).  Returns
    ``sign(v_t . e) v_t + b e`` with ``b = v_dir^2 / (|v_t| + v_dir)``: ``e`` at a stop
    (``v_t = 0``) and held there while ``|v_t| << v_dir``, so the field stays smooth
    through a zero of the slip up to the located stick event; off ``v_t/|v_t|`` by at
    most ``(v_dir/|v_t|)^2`` rad for a fast slip.  (Until 2026-12-17 ``b`` was ``v_dir``
    itself, off by ``v_dir/|v_t|`` rad: a slip that turns, as the tippe top's Contensou
    ball, came out ~1e-5 rad off Coulomb's direction, its peg touch-down 5e-7 s early.)
    """
    return (vt if vt @ e >= 0.0 else -vt) + (v_dir * v_dir / (norm(vt) + v_dir)) * e


def norm(a) -> float:
    """|a| of a 1-D float array: ``np.linalg.norm``'s own arithmetic (``sqrt(a . a)``),
    equal to it bit for bit, without its ~3 us of argument handling."""
    return math.sqrt(a.dot(a))


def skew(r):
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def jac(r):
    """Contact-point Jacobian [E, -skew(r)] (3 x 6): v_c = J (v, omega)."""
    r0, r1, r2 = r
    return np.array([[1.0, 0.0, 0.0, 0.0, r2, -r1],
                     [0.0, 1.0, 0.0, -r2, 0.0, r0],
                     [0.0, 0.0, 1.0, r1, -r0, 0.0]])


class BodyKin:
    """Kinematics of one body at one state (world measure numbers)."""

    __slots__ = ("x", "R", "v", "wB", "w", "Iw", "Iwinv", "M", "u")

    def __init__(self, scene: ContactScene, b: int, y: np.ndarray):
        o = BODY_STATES * b
        body = scene.bodies[b]
        self.x = y[o:o + 3]
        self.R = R = quat_to_C(y[o + 3:o + 7])
        self.v = y[o + 7:o + 10]
        self.wB = y[o + 10:o + 13]
        self.w = R @ self.wB
        self.Iw = R @ body.inertia @ R.T
        self.Iwinv = R @ body.inertia_inv @ R.T
        self.M = body.mass
        self.u = np.concatenate([self.v, self.w])


body_kin = BodyKin


class ContactKin:
    __slots__ = ("gap", "r", "P", "vc", "bias", "n", "B", "vt", "wn", "wt", "w")

    def __init__(self, pair: Pair, bk: BodyKin):
        pl = pair.plane
        n = pl.normal
        f = pair.feature
        w = bk.w
        if f.kind == "sphere":
            # p = c - rad n: the contact point moves over the sphere at rad (w x n)
            r = bk.R @ f.centre - f.radius * n
            prel = f.radius * cross(w, n)
        else:
            nb = bk.R.T @ n
            pb, D = f.support(nb)
            r = bk.R @ pb
            prel = bk.R @ (D @ -cross(bk.wB, nb))
        self.n = n
        self.B = pl.B
        self.r = r
        self.P = bk.x + r
        self.gap = float(n @ (self.P - pl.point))
        self.vc = bk.v + cross(w, r)
        self.bias = cross(w, cross(w, r)) + cross(w, prel)
        self.vt = self.vc - n * (n @ self.vc)
        # issue 11: spin omega.n, rolling angular velocity (tangential part of omega) and
        # the generalised slip w = v_t + r_c (omega.n) n of a Contensou law (w = v_t else)
        self.wn = float(n @ w)
        self.wt = w - self.wn * n
        rc = getattr(pair.law, "r_c", 0.0)
        self.w = self.vt + (rc * self.wn) * n if rc else self.vt


contact_kin = ContactKin


@dataclass
class BodySolution:
    """One body's solve in one mode: accelerations (or post-impact speeds) and forces."""

    udot: np.ndarray            # (6,) accelerations (acc level) or u+ (vel level)
    closed: list                # [(k, phase, e)]
    lam: np.ndarray             # (m,) minimum-norm unknowns
    offsets: list               # offset of each closed contact in lam
    A: np.ndarray
    N: np.ndarray               # null-space basis (m, k) or None
    scale: float
    tau: dict                   # k -> (3,) (tau1, tau_t1, tau_t2) of the reported distribution
    F: dict                     # k -> (3,) world force of the minimum-norm distribution
    margin: float = math.inf    # largest common cone margin (redundant bodies), / scale
    # issue 11 (torques at a contact, acceleration level only): world couple of the
    # rolling-resistance, spin and Contensou torques; the sticking torque elements'
    # unknowns (k -> rolling couple (3,) in the tangent plane, spin couple N m) and a
    # Contensou contact's sticking sigma = T_n / r_c (N)
    T: dict = None
    roll: dict = None
    spin: dict = None
    sigma: dict = None

    @property
    def redundant(self) -> bool:
        return self.N is not None


#: an impact of a Contensou contact (``RollingSpin(..., r_c > 0)``) carries the spin impulse:
#: sticking through it ends with v_t+ = 0 and omega_n+ = 0, (P_t, P_s / r_c) in the ball
#: mu_s P_n; sliding through it, (P_t, P_s / r_c) = -mu_k P_n w+/|w+| with w+ = (v_t+,
#: r_c omega_n+) (Leine & Glocker's law at the velocity level).  False: plain Coulomb at
#: impacts (the spin untouched), as before 2026-12-17
IMPACT_CONTENSOU = True


def impact_rc(law) -> float:
    """The Contensou radius ``r_c`` (m) a contact's impacts use: its law's with
    :data:`IMPACT_CONTENSOU`, else 0 (plain Coulomb at impacts)."""
    return torque_elements(law)[2] if IMPACT_CONTENSOU else 0.0


def _post_slip(sol, ck, rc):
    """The post-impact generalised slip ``w+ = v_t+ + r_c (n . omega+) n`` (m/s) of a
    contact: its tangential post-impact velocity, plus the spin part for ``rc > 0``."""
    a = contact_acc(sol, ck, "vel")
    n = ck.n
    w = a - n * (n @ a)
    return w + (rc * float(n @ sol.udot[3:])) * n if rc else w


def _fdir(pair, ck, phase, e, rc=0.0):
    if rc and e is not None and phase == SLIP:
        # Contensou (issue 11): e = e_t + e_s n over (v_t, r_c omega_n); force tau1 (n - mu e_t)
        return ck.n - pair.law.mu_k * (e - ck.n * float(ck.n @ e))
    if phase == REG:
        law = pair.law
        sp = float(np.linalg.norm(ck.vt))
        return ck.n - law.mu_k * ck.vt / (sp + law.eps_v)
    mu = pair.law.mu_k
    if mu == 0.0 or e is None:
        return ck.n
    return ck.n - mu * e


def torque_elements(law):
    """(mu_r, mu_d, r_c) of a law (m each; 0: off): rolling resistance, spin, Contensou."""
    return (getattr(law, "mu_r", 0.0), getattr(law, "mu_d", 0.0), getattr(law, "r_c", 0.0))


def solve_body(scene: ContactScene, b: int, bk: BodyKin, cks: dict, closed: list,
               level: str = "acc", want_margin: bool = False, tq: dict = None) -> BodySolution:
    """Solve eq. 28 for body ``b`` with the closed contacts ``closed`` = [(k, phase, e)].

    ``level="acc"``: accelerations and forces (N).  ``level="vel"``: an
    impact - post-impact speeds ``u+`` and impulses (N s) that bring every
    closed contact's normal speed to zero (and sticking contacts' slip).

    ``tq`` (issue 11, acceleration level only): k -> ``(roll_phase, roll_dir (3,),
    spin_phase, spin_sign)`` of the contact's torque elements (phase 0: none).  A
    slipping element adds its couple ``-mu_r tau1 roll_dir`` or ``-mu_d tau1 sign n``
    to the tau1 column; a sticking one adds unknowns (2 couple components in the
    tangent plane, or 1 along n) and the rows ``t . omega_dot = 0`` (``n . omega_dot
    = 0``).  A Contensou law (``r_c > 0``) couples the spin to the slip: sticking adds
    the unknown ``sigma = T_n / r_c`` and the row ``r_c n . omega_dot = 0``; slipping
    along ``e = e_t + e_s n`` gives ``tau1 (n - mu_k e_t)`` and ``-mu_k tau1 r_c e_s n``.
    """
    M = bk.M
    g = scene.gravity
    if level == "acc":
        wQ = np.concatenate([g, bk.Iwinv @ -cross(bk.w, bk.Iw @ bk.w)])
        scale = M * max(float(np.linalg.norm(g)), 1e-12)
    else:
        wQ = np.zeros(6)
        scale = M * max(float(np.linalg.norm(bk.v)) + 1e-3, 1e-12)
    if not closed:
        return BodySolution(wQ + (bk.u if level == "vel" else 0.0), [], np.zeros(0), [],
                            np.zeros((0, 0)), None, scale, {}, {})
    cols, rows, rhs, offsets = [], [], [], []
    off = 0
    acc = level == "acc"
    extra = []      # issue 11: sticking torque unknowns (k, kind, axis), after the forces
    tslip = {}      # issue 11: k -> couple per unit tau1 of the slipping torque parts
    for k, phase, e in closed:
        ck = cks[k]
        pair = scene.pairs[k]
        J = jac(ck.r)
        base = ck.bias if level == "acc" else J @ bk.u
        if acc:
            mu_r, mu_d, rc = torque_elements(pair.law)
        else:   # an impact: Contensou's spin impulse (IMPACT_CONTENSOU), no rolling/spin ones
            mu_r, mu_d, rc = 0.0, 0.0, impact_rc(pair.law)
        tc = None
        if mu_r or mu_d or rc:
            tc = np.zeros(3)
            rph, rdir, sph, ssign = tq.get(k, (0, None, 0, 0.0)) if tq else (0, None, 0, 0.0)
            if rph == SLIP:
                tc -= mu_r * rdir
            elif rph == STICK:
                extra += [(k, "roll", ck.B[:, 1]), (k, "roll", ck.B[:, 2])]
            if sph == SLIP:
                tc -= (mu_d * ssign) * ck.n
            elif sph == STICK:
                extra.append((k, "spin", ck.n))
            if rc:
                if phase == STICK:
                    extra.append((k, "sigma", rc * ck.n))
                elif phase == SLIP and e is not None:
                    tc -= (pair.law.mu_k * rc * float(ck.n @ e)) * ck.n
            tslip[k] = tc
        if phase == STICK:
            Xk = J.T @ ck.B
            if tc is not None:
                Xk[3:, 0] += tc
            cols.append(Xk)
            rows.append(ck.B.T @ J)
            rhs.append(-ck.B.T @ base)
            offsets.append(off)
            off += 3
        else:
            f = _fdir(pair, ck, phase, e, rc)
            xk = J.T @ f
            if tc is not None:
                xk[3:] += tc
            cols.append(xk[:, None])
            rows.append((ck.n @ J)[None, :])
            rhs.append(np.array([-ck.n @ base]))
            offsets.append(off)
            off += 1
    for k, kind, ax in extra:
        col = np.concatenate([np.zeros(3), ax])
        cols.append(col[:, None])
        rows.append(col[None, :])
        # acc: the rate held at 0; vel (a Contensou contact sticking through an impact): the
        # post-impact spin r_c n . omega+ = 0
        rhs.append(np.zeros(1) if acc else np.array([-float(col @ bk.u)]))
    X = np.hstack(cols)
    Y = np.vstack(rows)
    R = np.concatenate(rhs)
    WX = np.vstack([X[:3] / M, bk.Iwinv @ X[3:]])
    A = Y @ WX
    rhsA = R - Y @ wQ
    # Painleve: a slipping contact whose normal force would accelerate it into the plane
    for (k, phase, e), o in zip(closed, offsets):
        if phase in (SLIP, REG) and A[o, o] <= 0.0:
            raise SimulationError("painleve", f"Painleve case at contact {scene.pairs[k].name}: "
                                  f"A_nn = {A[o, o]:.3g} <= 0 (no consistent normal force)")
    Uu, s, Vt = np.linalg.svd(A)
    tol = s[0] * 1e-10 if s.size else 0.0
    rank = int(np.sum(s > tol))
    c = Uu.T @ rhsA
    lam = Vt[:rank].T @ (c[:rank] / s[:rank])
    res = A @ lam - rhsA
    # one step of iterative refinement: the round-off residual would otherwise
    # leave ~1e-14 m/s^2 of spurious acceleration in a body at rest
    lam -= Vt[:rank].T @ ((Uu.T @ res)[:rank] / s[:rank])
    res = A @ lam - rhsA
    rn, bound = float(np.linalg.norm(res)), 1e-8 * (np.linalg.norm(rhsA) + scale / M)
    if rn > bound and acc:
        # the bound's scale includes the body's own velocity-dependent accelerations
        # (|w|^2 r + |v| |w|; only here, off the RHS's path): with no gravity the force
        # scale is M 1e-12, and a ball jammed in a groove, rolling along it at 11 rad/s,
        # failed on a 7e-17 m/s^2 residual (25 of 200 random zero-g corner impacts,
        # benchmarks/random_impacts/corner.py 0 200 at 081896a);
        # relative, so a tiny gravity's inconsistent mode still fails
        wn = float(np.linalg.norm(bk.w))
        rho = max(float(np.linalg.norm(cks[k].r)) for k, _, _ in closed)
        bound += 1e-8 * (wn * wn * rho + float(np.linalg.norm(bk.v)) * wn)
    if rn > bound:
        raise SimulationError("inconsistent", f"body {scene.bodies[b].name!r}: the closed "
                              f"contacts' constraints are inconsistent (residual "
                              f"{np.linalg.norm(res):.3g})")
    udot = wQ + WX @ lam
    if level == "vel":
        udot = bk.u + udot
    N = Vt[rank:].T if rank < A.shape[1] else None
    tau, F = {}, {}
    for (k, phase, e), o in zip(closed, offsets):
        ck = cks[k]
        if phase == STICK:
            t = lam[o:o + 3].copy()
        else:
            f = _fdir(scene.pairs[k], ck, phase, e)
            Fw = lam[o] * f
            t = np.array([lam[o], Fw @ scene.pairs[k].plane.t1, Fw @ scene.pairs[k].plane.t2])
        tau[k] = t
        F[k] = ck.B @ t
    sol = BodySolution(udot, closed, lam, offsets, A, N, scale, tau, F)
    if tslip or extra:
        sol.T, sol.roll, sol.spin, sol.sigma = {}, {}, {}, {}
        for (k, phase, e), o in zip(closed, offsets):
            if k in tslip:
                sol.T[k] = lam[o] * tslip[k]
        for j, (k, kind, ax) in enumerate(extra):
            x = lam[off + j]
            sol.T[k] = sol.T.get(k, np.zeros(3)) + x * ax
            if kind == "roll":
                sol.roll[k] = sol.roll.get(k, np.zeros(3)) + x * ax
            elif kind == "spin":
                sol.spin[k] = x
            else:
                sol.sigma[k] = x
    if N is not None and want_margin:
        blocks = [(o, 3 if ph == STICK else 1, scene.pairs[k].law.mu_s)
                  for (k, ph, e), o in zip(closed, offsets)]
        mn = min(_margins(scene, sol, sol.tau).values()) / scale
        sol.margin, lam2 = max_margin(lam, N, blocks, scale)
        if mn < 0.0:
            # the minimum-norm forces leave a cone: report the largest-margin distribution
            for (k, phase, e), o in zip(closed, offsets):
                if phase == STICK:
                    sol.tau[k] = lam2[o:o + 3].copy()
                else:
                    f = _fdir(scene.pairs[k], cks[k], phase, e)
                    Fw = lam2[o] * f
                    sol.tau[k] = np.array([lam2[o], Fw @ scene.pairs[k].plane.t1,
                                           Fw @ scene.pairs[k].plane.t2])
    return sol


def _margins(scene, sol: BodySolution, tau: dict) -> dict:
    """Per closed contact: mu_s tau1 - |tau_t| (sticking) or tau1, N (or N s)."""
    out = {}
    sig = sol.sigma or {}
    for k, phase, e in sol.closed:
        t = tau[k]
        mu = scene.pairs[k].law.mu_s
        if phase == STICK and math.isfinite(mu):
            out[k] = mu * t[0] - (math.hypot(t[1], t[2], sig[k]) if k in sig
                                  else math.hypot(t[1], t[2]))
        else:
            out[k] = t[0]
    return out


def contact_acc(sol: BodySolution, ck: ContactKin, level: str) -> np.ndarray:
    """Acceleration (acc level) or post-impact velocity (vel level) of a contact point."""
    J = jac(ck.r)
    if level == "acc":
        return J @ sol.udot + ck.bias
    return J @ sol.udot


def initial_phase(pair: Pair, ck: ContactKin, tol: Tolerances):
    """Phase a newly closed contact starts in: stick if not slipping (and able to), else slip."""
    law = pair.law
    if law.kind == "regularised":
        return REG, None
    if law.frictionless:
        return SLIP, None
    sp = float(np.linalg.norm(ck.w))   # ck.w is v_t unless the law is Contensou's
    if sp <= tol.v:
        return STICK, None
    return SLIP, ck.w / sp


def stick_dir(scene, sol: BodySolution, k):
    """Unit slip direction opposite a sticking contact's tangential force (with a
    Contensou law: opposite (F_t, sigma) in the space of e_t + e_s n), or None."""
    t = sol.tau[k]
    pl = scene.pairs[k].plane
    G = pl.t1 * t[1] + pl.t2 * t[2]
    if sol.sigma and k in sol.sigma:
        G = G + sol.sigma[k] * pl.normal
    nf = float(np.linalg.norm(G))
    return -G / nf if nf > 0 else None


def _onset_contacts(scene, cks, phases, tol, level):
    out = []
    for k, (ph, e) in sorted(phases.items()):
        if ph != SLIP or e is None:
            continue
        if level == "acc" and float(np.linalg.norm(cks[k].vt)) > tol.v:
            continue
        if level == "acc" and getattr(scene.pairs[k].law, "r_c", 0.0):
            continue    # issue 11: a Contensou onset keeps the direction opposite its force
        out.append(k)
    return out


def _refine_directions(scene, b, bk, cks, phases, tol, level, atol, tq=None):
    """Slip directions consistent with the motion they cause, or None if already so.

    For every slipping contact with no slip speed yet (slip onset, or any slipping
    contact of an impact) the unit direction ``e_k`` must equal the direction of
    the tangential acceleration (post-impact velocity) it produces.  Solved for
    all such contacts at once by ``scipy.optimize.root`` on their angles in the
    tangent planes.  Returns ("stick", k) when a contact's motion reverses
    (the contact should stick), ("dirs", {k: (SLIP, e)}) when directions changed.
    """
    ks = _onset_contacts(scene, cks, phases, tol, level)
    if not ks:
        return None
    T = {k: (scene.pairs[k].plane.t1, scene.pairs[k].plane.t2) for k in ks}
    # an impact's Contensou contacts (IMPACT_CONTENSOU): e on the unit sphere of the
    # generalised slip w = (v_t, r_c omega_n) (e = e_t + e_s n), two unknowns (a, b) in the
    # chart e = (e0 + a u1 + b u2) / |...| around the start e0 (u1, u2 orthonormal, across
    # e0): no pole, where angles would be singular (a fast spin: e0 near n)
    rcs = {k: (impact_rc(scene.pairs[k].law) if level == "vel" else 0.0) for k in ks}
    slots, pos, chart = {}, 0, {}
    for k in ks:
        slots[k] = pos
        pos += 2 if rcs[k] else 1
        if rcs[k]:
            e0 = phases[k][1] / float(np.linalg.norm(phases[k][1]))
            a = T[k][0] if abs(float(T[k][0] @ e0)) < 0.9 else T[k][1]
            u1 = a - e0 * float(a @ e0)
            u1 = u1 / float(np.linalg.norm(u1))
            chart[k] = (e0, u1, cross(e0, u1))

    def dirs(th):
        out = {}
        for k in ks:
            if rcs[k]:
                e0, u1, u2 = chart[k]
                e = e0 + th[slots[k]] * u1 + th[slots[k] + 1] * u2
                out[k] = e / float(np.linalg.norm(e))
            else:
                t = th[slots[k]]
                out[k] = T[k][0] * math.cos(t) + T[k][1] * math.sin(t)
        return out

    def motion(th):
        ph = dict(phases)
        for k, e in dirs(th).items():
            ph[k] = (SLIP, e)
        closed = [(k, p, e) for k, (p, e) in sorted(ph.items()) if p != OPEN]
        sol = solve_body(scene, b, bk, cks, closed, level, tq=tq)
        out = {}
        for k in ks:
            if rcs[k]:      # the post-impact generalised slip w+
                out[k] = _post_slip(sol, cks[k], rcs[k])
            else:
                a = contact_acc(sol, cks[k], level)
                out[k] = a - cks[k].n * (cks[k].n @ a)
        return out

    def resid(th):
        m = motion(th)
        d = dirs(th)
        r = []
        for k in ks:
            at = m[k]
            n = cks[k].n
            if rcs[k]:
                # w+ along e: its part across e, on the chart's two directions
                _, u1, u2 = chart[k]
                across = at - d[k] * float(d[k] @ at)
                r += [float(u1 @ across), float(u2 @ across)]
            else:
                # sine of the angle from e_k to a_t (scaled by |a_t|: smooth at a_t -> 0)
                r.append(float(cross(d[k], at) @ n))
        return np.array(r)

    th0 = np.zeros(pos)
    for k in ks:
        if not rcs[k]:
            e = phases[k][1]
            th0[slots[k]] = math.atan2(e @ T[k][1], e @ T[k][0])
    m0 = motion(th0)
    d0 = dirs(th0)
    lim = atol if level == "acc" else tol.v
    ok = all(float(np.linalg.norm(m0[k])) <= lim
             or float(np.linalg.norm(cross(d0[k], m0[k] / np.linalg.norm(m0[k])))) <= 1e-12
             and float(d0[k] @ m0[k]) > 0 for k in ks)
    if ok:
        return None
    from scipy.optimize import root
    sol = root(resid, th0, method="hybr", options={"xtol": 1e-14})
    th = sol.x
    m = motion(th)
    d = dirs(th)
    for k in ks:
        if float(np.linalg.norm(m[k])) > lim and float(d[k] @ m[k]) < 0.0:
            if level == "vel":
                return "stick", k
            th[slots[k]] += math.pi     # the root on the wrong branch: turn round (acc only)
    if not sol.success and np.max(np.abs(resid(th))) > 1e-9 * (1.0 + lim):
        raise SimulationError("no consistent mode",
                              f"body {scene.bodies[b].name!r}: slip directions at slip onset "
                              f"not found ({sol.message})")
    return "dirs", {k: (SLIP, e) for k, e in dirs(th).items()}


#: candidate contacts up to which a failed active-set search falls back on the
#: exhaustive one (3^n modes at most: 729 solves for 6 contacts)
EXHAUSTIVE_MAX = 6


def find_mode(scene: ContactScene, b: int, bk: BodyKin, cks: dict, cand: list, phases: dict,
              tol: Tolerances, level: str = "acc", prefer_open=(), tq: dict = None):
    """A consistent contact mode for body ``b`` at one instant (issue 9, point 7).

    First the bounded active-set search (:func:`active_set_mode`, fast, in
    the spirit of Pfeiffer & Glocker); its answer is verified by
    :func:`mode_violations` (every condition of a consistent mode, checked
    independently of how the mode was found).  If it finds no mode, or a
    mode that fails the check, and the body has at most
    :data:`EXHAUSTIVE_MAX` candidate contacts, :func:`exhaustive_mode`
    enumerates every assignment open / stick / slip of the candidates (the
    complementarity problem solved by enumeration, exact for the small
    contact counts of one body) and returns the first consistent one in a
    fixed order (fewest closed contacts changed from ``phases``, then most
    sticking).  No consistent mode at all raises
    ``SimulationError("no consistent mode")``; a Painleve case
    (a slipping contact with ``A_nn <= 0``) stays ``SimulationError("painleve")``.
    """
    try:
        ph, sol = active_set_mode(scene, b, bk, cks, cand, phases, tol, level, prefer_open, tq)
        if not mode_violations(scene, b, bk, cks, cand, ph, sol, tol, level):
            return ph, sol
        failure = SimulationError("no consistent mode", f"body {scene.bodies[b].name!r}: the "
                                  f"active-set mode fails the consistency check")
    except SimulationError as e:
        if e.status != "no consistent mode":
            raise
        failure = e
    if len(cand) > EXHAUSTIVE_MAX:
        raise failure
    return exhaustive_mode(scene, b, bk, cks, cand, phases, tol, level, prefer_open, tq)


def mode_violations(scene, b, bk, cks, cand, phases, sol, tol, level="acc") -> list:
    """Every way the mode ``phases`` (k -> (phase, e)) with its solve ``sol`` is inconsistent.

    Conditions (forces at ``level="acc"``, impulses and post-impact speeds at
    ``"vel"``; tolerances ``tol.force`` x scale, ``tol.acc`` x |g| or ``tol.v``):

    * a closed contact pulls: ``tau1 < 0`` (for redundant contacts, over every
      admissible distribution: the conic margin ``sol.margin``);
    * a sticking contact's force leaves its ``mu_s`` cone (likewise);
    * an open candidate accelerates (moves, at an impact) into its plane;
    * a sticking contact slips (its tangential acceleration / post-impact slip is
      not zero: the rows say it is, checked on the solve's accelerations);
    * a slipping contact at slip onset slides against its friction direction.

    Returns a list of ``(k, reason)``; empty when the mode is consistent.
    """
    out = []
    sc = sol.scale
    ftol = tol.force
    atol = tol.acc * max(float(np.linalg.norm(scene.gravity)), 1.0) if level == "acc" else tol.v
    redundant_ok = sol.redundant and sol.margin >= -ftol
    marg = _margins(scene, sol, sol.tau)
    for k, ph, e in sol.closed:
        t = sol.tau[k]
        if not redundant_ok:
            if t[0] < -ftol * sc:
                out.append((k, "pulls"))
            elif ph == STICK and marg[k] < -ftol * sc:
                out.append((k, "outside its cone"))
        a = contact_acc(sol, cks[k], level)
        an = float(cks[k].n @ a)
        if abs(an) > 1e3 * atol + 1e-9 * float(np.linalg.norm(a)):
            out.append((k, "closed but leaves or enters its plane"))
        at = a - cks[k].n * an
        if ph == STICK and float(np.linalg.norm(at)) > 1e3 * atol:
            out.append((k, "sticks but slips"))
        if ph == SLIP and e is not None and (level == "vel" or float(np.linalg.norm(cks[k].vt))
                                             <= tol.v):
            rc = impact_rc(scene.pairs[k].law) if level == "vel" else 0.0
            if rc:
                at = _post_slip(sol, cks[k], rc)   # with the spin part, r_c omega_n+ n
            if float(np.linalg.norm(at)) > atol and float(at @ e) < 0.0:
                out.append((k, "slides against its friction"))
    for k in cand:
        if phases.get(k, (OPEN, None))[0] == OPEN:
            an = float(cks[k].n @ contact_acc(sol, cks[k], level))
            if an < -atol:
                out.append((k, "open but moves into its plane"))
    return out


def _closed_options(pair, ck, tol, level):
    """Closed phases a candidate may take: [(phase, e)] (e None: to be found at onset)."""
    law = pair.law
    if law.kind == "regularised":
        return [(REG, None)]
    if law.frictionless:
        return [(SLIP, None)]
    sp = float(np.linalg.norm(ck.vt))
    opts = []
    if level == "vel" or sp <= tol.v:
        opts.append((STICK, None))
    if math.isfinite(law.mu_s) or level == "vel" and math.isfinite(law.mu_k):
        opts.append((SLIP, ck.vt / sp if (level == "acc" and sp > tol.v) else None))
    return opts


def exhaustive_mode(scene, b, bk, cks, cand, phases, tol, level="acc", prefer_open=(),
                    tq=None):
    """The consistent mode by enumeration over every candidate's open / stick / slip.

    Each assignment is solved (eq. 28 at ``level``); slip onset directions
    start opposite to the force the contact needs while sticking and are then
    solved for together (:func:`_refine_directions`); the assignment is kept
    when :func:`mode_violations` finds nothing.  Order: fewest changes from
    ``phases`` (contacts named in ``prefer_open`` counted as open), then most
    contacts closed, then most sticking - the same preferences as the
    active-set search.  Cost: at most ``3^n`` solves, ``n <= EXHAUSTIVE_MAX``.
    """
    import itertools
    cand = sorted(cand)
    prev = {k: (OPEN if k in prefer_open else phases.get(k, (OPEN, None))[0]) for k in cand}
    options = []
    for k in cand:
        options.append([(OPEN, None)] + _closed_options(scene.pairs[k], cks[k], tol, level))
    combos = list(itertools.product(*options))

    def key(combo):
        changed = sum(1 for k, (ph, _) in zip(cand, combo)
                      if (ph == OPEN) != (prev[k] == OPEN) or (ph != OPEN and ph != prev[k]
                                                              and prev[k] != OPEN))
        nclosed = sum(1 for ph, _ in combo if ph != OPEN)
        nstick = sum(1 for ph, _ in combo if ph == STICK)
        return (changed, -nclosed, -nstick)

    painleve = None
    for combo in sorted(combos, key=key):
        ph = {k: c for k, c in zip(cand, combo)}
        try:
            onset = [k for k, (p_, e) in ph.items() if p_ == SLIP and e is None
                     and scene.pairs[k].law.mu_k > 0]
            if onset:
                # start each onset direction opposite to the force it needs when sticking
                ph_st = dict(ph)
                for k in onset:
                    ph_st[k] = (STICK, None)
                closed = [(k, p_, e) for k, (p_, e) in sorted(ph_st.items()) if p_ != OPEN]
                s0 = solve_body(scene, b, bk, cks, closed, level, want_margin=False, tq=tq)
                for k in onset:
                    e_ = stick_dir(scene, s0, k)   # with a Contensou law: (F_t, sigma)
                    ph[k] = (SLIP, e_ if e_ is not None else scene.pairs[k].plane.t1.copy())
                atol = (tol.acc * max(float(np.linalg.norm(scene.gravity)), 1.0)
                        if level == "acc" else tol.v)
                r = _refine_directions(scene, b, bk, cks, ph, tol, level, atol, tq)
                if r is not None:
                    if r[0] == "stick":
                        continue
                    ph.update(r[1])
            closed = [(k, p_, e) for k, (p_, e) in sorted(ph.items()) if p_ != OPEN]
            sol = solve_body(scene, b, bk, cks, closed, level, want_margin=True, tq=tq)
        except SimulationError as e:
            if e.status == "painleve":
                painleve = painleve or e
            continue
        if mode_violations(scene, b, bk, cks, cand, ph, sol, tol, level):
            continue
        # marginal at the instant is not enough where the event says the margin is falling:
        # a contact whose tau1 just fell to 0 (prefer_open) stays closed only with tau1 > 0,
        # one whose stick force just reached its cone (given SLIP at onset) sticks only
        # strictly inside it - else the next segment would stop at once on the same event
        marg = _margins(scene, sol, sol.tau)
        if not sol.redundant and any(
                (k in prefer_open and ph[k][0] != OPEN and sol.tau[k][0] <= tol.force * sol.scale)
                or (ph[k][0] == STICK and phases.get(k, (OPEN, None))[0] == SLIP
                    and marg[k] <= tol.force * sol.scale) for k in cand):
            continue
        if sol.redundant and sol.margin <= tol.force and any(
                k in prefer_open and ph[k][0] != OPEN for k in cand):
            continue
        return ph, sol
    if painleve is not None:
        raise painleve
    raise SimulationError("no consistent mode",
                          f"body {scene.bodies[b].name!r}: no consistent contact mode among all "
                          f"{len(combos)} open/stick/slip assignments of its {len(cand)} "
                          f"candidate contacts at level {level!r} (exhaustive search)")


def active_set_step(phases: dict, viol, sol, prefer_open, fmin: float, seen: dict) -> str:
    """One step of the active-set mode search, shared by a body (:func:`active_set_mode`)
    and an island (``island.find_island_mode``).

    ``viol``: ``(k, new phase)`` of the first violated condition, or None; with none,
    a closed contact named in ``prefer_open`` whose normal force is within ``fmin`` (N)
    of 0 is opened (the event asked for it).  Updates ``phases`` in place.  Returns
    ``"done"`` (``phases`` are consistent), ``"cycle"`` (a phase change seen for the
    third time from the same modes: the search is cycling) or ``"next"``.
    """
    if viol is None:
        for k in prefer_open:
            if phases.get(k, (OPEN,))[0] != OPEN and abs(sol.tau[k][0]) <= fmin:
                viol = (k, (OPEN, None))
                break
    if viol is None:
        return "done"
    k, new = viol
    if new[0] != phases[k][0]:   # a phase change (not a direction refinement)
        key = (k, new[0], tuple(sorted((kk, p[0]) for kk, p in phases.items())))
        seen[key] = seen.get(key, 0) + 1
        if seen[key] > 2:
            return "cycle"
    phases[k] = new
    return "next"


def active_set_mode(scene: ContactScene, b: int, bk: BodyKin, cks: dict, cand: list,
                    phases: dict, tol: Tolerances, level: str = "acc", prefer_open=(),
                    tq: dict = None):
    """A consistent contact mode by a bounded active-set search (the fast path of find_mode).

    A bounded active-set search over the candidate contacts ``cand`` (each a
    closed contact or an open one touching with no separating speed), in the
    spirit of Pfeiffer & Glocker's event-driven scheme: starting from
    ``phases`` (k -> (phase, e)), each pass solves eq. 28, then repairs the
    worst violation of, in this order, (i) a closed contact with ``tau1 < 0``
    over every admissible force distribution -> open; (ii) a sticking
    contact whose required force leaves the ``mu_s`` cone (over every
    distribution, by :func:`conic.max_margin` when the contacts are
    redundant) -> slip, starting in the direction opposite to that force and
    refined until the slip acceleration is along it; (iii) an open contact
    accelerating into its plane -> closed.  Closed contacts carrying no force
    (``|tau1| <= force tolerance``) listed in ``prefer_open`` are opened when
    that stays consistent.  Never more than ``6 len(cand) + 10`` passes; no
    consistent mode (or a cycle) raises ``SimulationError("no consistent
    mode")``.  At the velocity level (``level="vel"``: an impact) the same
    search gives the impulses.

    Returns
    -------
    phases : dict k -> (phase, e)    for every candidate (OPEN included)
    sol : BodySolution
    """
    phases = dict(phases)
    for k in prefer_open:
        if k in phases:
            phases[k] = (OPEN, None)
    seen = {}
    ftol = tol.force
    atol = tol.acc * max(float(np.linalg.norm(scene.gravity)), 1.0) if level == "acc" else tol.v
    max_pass = 6 * len(cand) + 10
    for it in range(max_pass):
        closed = [(k, ph, e) for k, (ph, e) in sorted(phases.items()) if ph != OPEN]
        sol = solve_body(scene, b, bk, cks, closed, level, want_margin=True, tq=tq)
        sc = sol.scale
        viol = None
        marg = _margins(scene, sol, sol.tau)
        if marg:
            kmin = min(marg, key=marg.get)
            redundant_ok = sol.redundant and sol.margin >= -ftol
            if marg[kmin] < -ftol * sc and not redundant_ok:
                t = sol.tau[kmin]
                if t[0] < -ftol * sc:
                    # open the contact with the most negative tau1
                    kn = min(marg, key=lambda k: sol.tau[k][0])
                    viol = (kn, (OPEN, None))
                else:
                    viol = (kmin, (SLIP, stick_dir(scene, sol, kmin)))
        if viol is None:
            # open candidates moving/accelerating into their plane -> close
            worst, wk = -atol, None
            for k in cand:
                if phases[k][0] == OPEN:
                    an = float(cks[k].n @ contact_acc(sol, cks[k], level))
                    if an < worst:
                        worst, wk = an, k
            if wk is not None:
                viol = (wk, initial_phase(scene.pairs[wk], cks[wk], tol)
                        if level == "acc" else (STICK if scene.pairs[wk].law.mu_s > 0
                                                and scene.pairs[wk].law.kind == "coulomb"
                                                else SLIP, None))
        if viol is None:
            # slip directions: onset (acc) or post-impact (vel) must agree with the motion;
            # the directions are coupled through the body, so all of them are solved
            # together (Newton-type root finding on their angles in the tangent planes)
            res_dir = _refine_directions(scene, b, bk, cks, phases, tol, level, atol, tq)
            if res_dir is not None:
                kind, payload = res_dir
                if kind == "stick":
                    viol = (payload, (STICK, None))
                else:
                    phases.update(payload)
                    closed = [(k, ph, e) for k, (ph, e) in sorted(phases.items()) if ph != OPEN]
                    sol = solve_body(scene, b, bk, cks, closed, level, want_margin=True, tq=tq)
                    marg = _margins(scene, sol, sol.tau)
                    if marg and min(marg.values()) < -ftol * sc and not (
                            sol.redundant and sol.margin >= -ftol):
                        continue
        step = active_set_step(phases, viol, sol, prefer_open, ftol * sc, seen)
        if step == "done":
            return phases, sol
        if step == "cycle":
            break
    raise SimulationError("no consistent mode",
                          f"body {scene.bodies[b].name!r}: no consistent contact mode found in "
                          f"{max_pass} passes at the velocity/acceleration level {level!r} "
                          f"(Painleve-like or jammed configuration)")
