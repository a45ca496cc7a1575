"""Persistent body-body contact (issue 10, point 4): islands of bodies solved as one system.

A body pair (:mod:`bodycontact`) that touches without separating *closes*
like a plane contact: it carries a normal force ``tau1 >= 0`` and a friction
force under its own law (exact Coulomb: stick with three rows, slip with the
normal row and ``F_t = -mu_k tau1 e``), and it lifts off when ``tau1`` falls
through 0.  The bodies joined through closed body pairs form an **island**
whose generalised speeds ``u = (v_1, omega_1, ..., v_m, omega_m)`` (world
measure numbers) obey eq. 28 for the whole island:

    W u_dot = Q + X lam,      Y u_dot = R,

``W = diag(M_i E, I_w,i)``.  Every contact ``c`` (a plane contact of an
island body, or a body pair) has the relative contact-point velocity
``v_c = J_c u`` (3 x 6m: ``[E, -skew(r)]`` in the body's block; for a body
pair ``J_A`` minus ``J_B``, the force acting on A and its opposite on B) and
the acceleration ``a_c = J_c u_dot + b_c``.  For a plane contact ``b_c`` is
system.py's closed form; for a body pair it is the time derivative of
``v_c(q, u)`` at fixed ``u`` - the contact points move over both parts as
the bodies turn and the pair's normal turns - computed by a Richardson-
extrapolated central difference along ``q_dot`` (error ``O(delta^4)``,
displacement ``delta |q_dot| = 1e-3 (r_A + r_B)``: about 1e-12 of
``|v|^2 / r``).  The normal row uses ``d/dt (n . v_c)`` (the gap's second
derivative: ``n . v_c`` is the gap rate by the envelope theorem), so a
closed pair keeps its gap at zero to the integration tolerance.

The island is solved by the same SVD minimum-norm solution as one body
(:func:`system.solve_body`), and its mode by a bounded active-set search in
the order of :func:`system.find_mode` (negative ``tau1`` -> open; sticking
force out of its cone -> slip opposite to it, the slip direction iterated
until the relative tangential acceleration is along it; open candidate
accelerating in -> close).  Redundant island forces are reported as the
minimum-norm distribution while it lies in every cone, and else as the
distribution of largest common cone margin (``conic.max_margin``, as for one
body), on which sticking is then decided (:func:`solve_island` with
``conic=True``).

Impacts inside an island (a body pair or a plane contact of an island body
arriving with speed) are one impulse problem over every touching contact,
each with its friction and impact law (:mod:`impacts.pairs`, via
:func:`bodycontact.bb_impact_island`); its inelastic Coulomb step is
:func:`island_impulse`, this module's mode search at the velocity level.
An approach slower than ``v_rest`` (1e-3 m/s) is perfectly inelastic and
the pair closes (the Zeno guard of issue 10, point 3, for body pairs).

Keys: plane pair ``k`` is key ``k``; body pair ``j`` is key ``nc + j``
(``nc = len(scene.pairs)``), the index into the engine's phase array.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SimulationError
from .geometry import tangent_basis
from .conic import max_margin
from .result import ContactEvent
from .system import (OPEN, PHASE_NAMES, REG, SLIP, STICK, BodyKin, BodySolution, ContactKin,
                     active_set_step, cross, jac, norm, slip_axis, switch_kinds,
                     torque_elements)
from .world import BODY_STATES

__all__ = ["islands", "island_of", "island_view", "island_power", "island_events",
           "island_event", "bb_history", "V_REST", "stiff_slips"]

V_REST = 1e-3      # m/s: a body-pair approach below this closes the pair (Zeno guard)
#: rest_collapse on (False: the impacts' own velocities stand; benchmarks and a test compare)
REST_COLLAPSE = True


def _nc(model):
    return len(model.scene.pairs)


def _bbs(scene):
    return getattr(scene, "body_pairs", ())


def islands(model) -> dict:
    """{body: tuple of the island's bodies} for bodies joined by closed body pairs."""
    if not _bbs(model.scene):
        return {}                       # no body pairs: every body its own (issue 9's path)
    key = model.phase.tobytes()
    if getattr(model, "_isl_key", None) == key:
        return model._isl
    nc = _nc(model)
    parent = list(range(model.scene.nb))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i
    for p in _bbs(model.scene):
        if model.phase[nc + p.index] != OPEN:
            parent[find(p.a)] = find(p.b)
    groups = {}
    for b in range(model.scene.nb):
        groups.setdefault(find(b), []).append(b)
    out = {b: tuple(g) for g in groups.values() if len(g) > 1 for b in g}
    model._isl_key, model._isl = key, out
    return out


def event_names(scene, key) -> tuple:
    """``(contact, body, surface)`` names of a contact key for a :class:`ContactEvent`: a
    plane pair ``k < nc`` (its name, its body, the plane) or a body pair ``nc + j`` (its
    name, body A, body B)."""
    nc = len(scene.pairs)
    if key < nc:
        pr = scene.pairs[key]
        return pr.name, scene.bodies[pr.body].name, pr.plane.name
    bp = _bbs(scene)[key - nc]
    return bp.name, scene.bodies[bp.a].name, scene.bodies[bp.b].name


def _distinct_islands(model):
    """Each island's bodies (a sorted tuple) once (``islands`` maps every body to its own)."""
    return list(dict.fromkeys(islands(model).values()))


def island_of(model, b):
    return islands(model).get(b)


# ---------------------------------------------------------------- kinematics
class Row:
    """One contact of an island: Jacobian, frame, bias, velocity, law."""

    __slots__ = ("key", "J", "n", "t1", "t2", "B", "bias", "bias_n", "vc", "vt", "law", "name",
                 "gap", "F_on")

    def __init__(self, key, J, n, t1, t2, bias, bias_n, vc, law, name, gap):
        self.key, self.J, self.n, self.t1, self.t2 = key, J, n, t1, t2
        self.B = np.column_stack([n, t1, t2])
        self.bias, self.bias_n, self.vc = bias, bias_n, vc
        self.vt = vc - n * (n @ vc)
        self.law, self.name, self.gap = law, name, gap


def _bb_vrel(scene, p, y, wa, wb, lock=None):
    """(gap, n, r_A, r_B, relative contact velocity, branch) at state y with world spins
    wa, wb (``lock``: the closest points' branch held, bodycontact.bb_kin_branch)."""
    from .bodycontact import bb_kin_branch
    gap, n, ra, rb, branch = bb_kin_branch(scene, p, y, lock)
    oa, ob = BODY_STATES * p.a, BODY_STATES * p.b
    v = (y[oa + 7:oa + 10] + cross(wa, ra)) - (y[ob + 7:ob + 10] + cross(wb, rb))
    return gap, n, ra, rb, v, branch


def _advance(y, bodies, qdot, dt):
    """Positions and orientations moved by dt along their rates (``qdot``: body -> the
    quaternion's rate at ``y``, world spins held; :func:`_quat_rates`)."""
    y2 = y.copy()
    for b in bodies:
        o = BODY_STATES * b
        y2[o:o + 3] = y[o:o + 3] + dt * y[o + 7:o + 10]
        q2 = y[o + 3:o + 7] + dt * qdot[b]
        y2[o + 3:o + 7] = q2 / norm(q2)
    return y2


def _quat_rates(y, bks):
    """body -> quaternion rate at ``y`` of each body's world spin (``bks``: body ->
    :class:`BodyKin`), for :func:`_advance`; each body's once per state, not once per
    difference quotient of every pair."""
    from .engine import _quat_rate
    out = {}
    for b, bk in bks.items():
        o = BODY_STATES * b
        out[b] = _quat_rate(y[o + 3:o + 7], bk.R.T @ bk.w)
    return out


def bb_row(model, j, y, col, bks=None, qdot=None):
    """The :class:`Row` of body pair ``j`` at state ``y`` (``col``: body -> column block;
    ``bks``: body -> :class:`BodyKin` at ``y``, ``qdot``: :func:`_quat_rates`, both
    computed here when not given)."""
    scene = model.scene
    p = _bbs(scene)[j]
    if bks is None:
        bks = {b: BodyKin(scene, b, y) for b in (p.a, p.b)}
    if qdot is None:
        qdot = _quat_rates(y, bks)
    wa, wb = bks[p.a].w, bks[p.b].w
    # a closed capsule pair: its closest points continue the branch of the segment's start
    # (model.bb_lock, seam_locks; a C^2 continuation, where the true closest points are
    # only C^1 across a seam): at a seam the bias jumps (the cylinder's and the cap's
    # curvatures differ) and the forces with it.  Held, the segment's RHS and its events
    # are smooth up to ``bbseam``, SEAM_LAG past the seam, where the mode is checked on the
    # new branch (seam_mode_holds); a sphere sliding off a capsule's cylinder onto its cap
    # had its cone event fire at the jump, change nothing, and fire again (a ground draw:
    # "too many events").  Only the bias held (not the points and J) was not enough: the
    # steps' stages past the seam mixed two branches, 5.5e-11 m/s of normal speed.
    gap, n, ra, rb, v, branch = _bb_vrel(scene, p, y, wa, wb, model.bb_lock.get(j))
    # bias: d/dt v_c(q, u) at fixed u, Richardson on central differences along q_dot, on
    # the closest points' branch (a capsule's cylinder or end cap: across the seam the
    # contact velocity has a kink, and differences straddling it gave gap drifts of 1e-9 m)
    w = {p.a: wa, p.b: wb}
    L = p.fa.size + p.fb.size
    sp = max(norm(y[BODY_STATES * b + 7:BODY_STATES * b + 10])
             + norm(w[b]) * (L + norm(ra if b == p.a else rb))
             for b in (p.a, p.b))
    bias = np.zeros(3)
    bias_n = 0.0
    if sp > 0.0:
        h = 1e-3 * L / sp

        def f(dt):
            _, n2, _, _, v2, _ = _bb_vrel(scene, p, _advance(y, (p.a, p.b), qdot, dt),
                                          wa, wb, branch)
            return np.concatenate([v2, [n2 @ v2]])
        d1 = (f(h) - f(-h)) / (2 * h)
        d2 = (f(2 * h) - f(-2 * h)) / (4 * h)
        d = (4.0 * d1 - d2) / 3.0
        bias, bias_n = d[:3], float(d[3])
    J = np.zeros((3, 6 * len(col)))
    J[:, 6 * col[p.a]:6 * col[p.a] + 6] = jac(ra)
    J[:, 6 * col[p.b]:6 * col[p.b] + 6] = -jac(rb)
    t1, t2 = tangent_basis(n)
    if p.gate is not None:              # a feature sub-pair outside its domain: not touching
        from .bodycontact import touch_gap
        gap = touch_gap(scene, p, y, gap)
    return Row(_nc(model) + j, J, n, t1, t2, bias, bias_n, v, p.law, p.name, gap), (ra, rb)


def plane_row(model, k, ck, col, b):
    pair = model.scene.pairs[k]
    J = np.zeros((3, 6 * len(col)))
    J[:, 6 * col[b]:6 * col[b] + 6] = jac(ck.r)
    return Row(k, J, ck.n, pair.plane.t1, pair.plane.t2, ck.bias, float(ck.n @ ck.bias), ck.vc,
               pair.law, pair.name, ck.gap)


class IslandKin:
    """The bodies of an island at one state and the rows of its contacts."""

    def __init__(self, model, bodies, y, keys=None):
        scene = model.scene
        self.bodies = tuple(bodies)
        self.col = {b: i for i, b in enumerate(self.bodies)}
        self.bk = {b: BodyKin(scene, b, y) for b in self.bodies}
        self.cks = {}
        self.rows = {}
        self.levers = {}
        nc = _nc(model)
        for b in self.bodies:
            for k in model.body_pairs[b]:
                ck = ContactKin(scene.pairs[k], self.bk[b])
                self.cks[k] = ck
                if keys is None or k in keys:
                    self.rows[k] = plane_row(model, k, ck, self.col, b)
        qdot = None
        for p in _bbs(scene):
            if p.a in self.col and p.b in self.col and (keys is None or nc + p.index in keys):
                if qdot is None:
                    qdot = _quat_rates(y, self.bk)
                self.rows[nc + p.index], self.levers[nc + p.index] = bb_row(
                    model, p.index, y, self.col, self.bk, qdot)
        m = len(self.bodies)
        self.u = np.concatenate([self.bk[b].u for b in self.bodies])
        self.Winv = np.zeros((6 * m, 6 * m))
        self.wQ = np.zeros(6 * m)
        g = scene.gravity
        self.M = 0.0
        for b, i in self.col.items():
            bk = self.bk[b]
            self.Winv[6 * i:6 * i + 3, 6 * i:6 * i + 3] = np.eye(3) / bk.M
            self.Winv[6 * i + 3:6 * i + 6, 6 * i + 3:6 * i + 6] = bk.Iwinv
            self.wQ[6 * i:6 * i + 3] = g
            self.wQ[6 * i + 3:6 * i + 6] = bk.Iwinv @ -cross(bk.w, bk.Iw @ bk.w)
            self.M += bk.M
        self.scale = self.M * max(float(np.linalg.norm(g)), 1e-12)


class IslandSolution:
    __slots__ = ("udot", "closed", "tau", "F", "scale", "A", "lam", "offsets", "N", "margin")


def _fdir(row, phase, e):
    if phase == REG:
        sp = float(np.linalg.norm(row.vt))
        return row.n - row.law.mu_k * row.vt / (sp + row.law.eps_v)
    if row.law.mu_k == 0.0 or e is None:
        return row.n
    return row.n - row.law.mu_k * e


def solve_island(ik: IslandKin, closed, conic: bool = False) -> IslandSolution:
    """Eq. 28 for the whole island with the closed contacts ``[(key, phase, e)]`` (acc level).

    ``conic``: where the contacts are redundant and the minimum-norm forces leave a cone,
    report the distribution of largest common cone margin instead (``sol.margin``, in
    units of ``sol.scale``; a second-order-cone program, ~0.5 ms); False (the slip
    direction searches and the impulse problems, which need only ``u_dot``) keeps the
    minimum-norm forces and ``sol.margin = inf``."""
    sol = IslandSolution()
    sol.closed, sol.scale, sol.tau, sol.F = list(closed), ik.scale, {}, {}
    if not closed:
        sol.udot, sol.lam, sol.offsets, sol.A = ik.wQ.copy(), np.zeros(0), [], np.zeros((0, 0))
        sol.N, sol.margin = None, math.inf
        return sol
    cols, rows, rhs, offsets, off = [], [], [], [], 0
    for key, phase, e in closed:
        r = ik.rows[key]
        if phase == STICK:
            cols.append(r.J.T @ r.B)
            rows.append(r.B.T @ r.J)
            rhs.append(-np.array([r.bias_n, r.t1 @ r.bias, r.t2 @ r.bias]))
            offsets.append(off)
            off += 3
        else:
            f = _fdir(r, phase, e)
            cols.append((r.J.T @ f)[:, None])
            rows.append((r.n @ r.J)[None, :])
            rhs.append(np.array([-r.bias_n]))
            offsets.append(off)
            off += 1
    X, Y, R = np.hstack(cols), np.vstack(rows), np.concatenate(rhs)
    WX = ik.Winv @ X
    A = Y @ WX
    rhsA = R - Y @ ik.wQ
    for (key, phase, e), o in zip(closed, offsets):
        if phase in (SLIP, REG) and A[o, o] <= 0.0:
            raise SimulationError("painleve", f"Painleve case at contact {ik.rows[key].name}: "
                                  f"A_nn = {A[o, o]:.3g} <= 0 (no consistent normal force)")
    Uu, s, Vt = np.linalg.svd(A)
    rank = int(np.sum(s > s[0] * 1e-12)) if s.size else 0
    lam = Vt[:rank].T @ ((Uu.T @ rhsA)[:rank] / s[:rank])
    # one step of iterative refinement (as system.solve_body)
    lam -= Vt[:rank].T @ ((Uu.T @ (A @ lam - rhsA))[:rank] / s[:rank])
    res = A @ lam - rhsA
    if np.linalg.norm(res) > 1e-8 * (np.linalg.norm(rhsA) + ik.scale / ik.M):
        msg, jam = _inconsistent_message(ik, closed, offsets, A, s, res, rhsA)
        err = SimulationError("inconsistent", msg)
        err.painleve_at = jam           # (contact name, effective A_nn, own A_nn, key) or None
        err.bodies = ik.bodies          # the island (engine.simulate: a jam's impact)
        raise err
    sol.udot = ik.wQ + WX @ lam
    sol.lam, sol.offsets, sol.A = lam, offsets, A
    _set_forces(ik, sol, lam)
    # redundant contacts (a block on four feet, a block on a block): the forces solving
    # eq. 28 are lam + N z for every z with X N z = 0 (internal forces: no generalised
    # force, the same u_dot).  Where the minimum-norm distribution leaves a cone, the
    # distribution of largest common cone margin (conic.max_margin, as system.solve_body
    # for one body) is reported instead, and sticking is decided on it: the island can
    # stay in this mode iff that margin is >= 0.
    sol.N, sol.margin = None, math.inf
    if conic and lam.size > rank and min(_margin_of(ik.rows[k], ph, sol.tau[k])
                                         for k, ph, _ in closed) < 0.0:
        _, sx, Vx = np.linalg.svd(X)
        rx = int(np.sum(sx > sx[0] * 1e-12)) if sx.size else 0
        if rx < X.shape[1]:
            sol.N = Vx[rx:].T
            blocks = [(o, 3 if ph == STICK else 1, ik.rows[k].law.mu_s)
                      for (k, ph, e), o in zip(closed, offsets)]
            sol.margin, lam2 = max_margin(lam, sol.N, blocks, ik.scale)
            _set_forces(ik, sol, lam2)
    return sol


def _set_forces(ik, sol, lam):
    """``sol.tau`` (tau1, tau_t1, tau_t2; N) and ``sol.F`` (world, N) from the unknowns."""
    for (key, phase, e), o in zip(sol.closed, sol.offsets):
        r = ik.rows[key]
        if phase == STICK:
            t = lam[o:o + 3].copy()
        else:
            Fw = lam[o] * _fdir(r, phase, e)
            t = np.array([lam[o], Fw @ r.t1, Fw @ r.t2])
        sol.tau[key] = t
        sol.F[key] = r.B @ t


#: a slip's effective normal compliance at most this fraction of its own A_nn is the jam
JAM_RTOL = 1e-6


def _inconsistent_message(ik, closed, offsets, A, s, res, rhsA) -> tuple:
    """The located, numbered message of an island whose closed-contact system has no solution.

    Names each closed contact with its phase, the residual against the right-hand side,
    the extreme singular values of ``A = Y W^-1 X`` (1/kg) and, for each slipping contact,
    its effective normal compliance with the other contacts held, the Schur complement
    ``A_nn - A_no A_oo^+ A_on`` (1/kg): <= 0 is the Painleve-like case of the coupled
    system (the slip's friction makes the normal force unable to hold the gap shut,
    though the slipping row's own ``A_nn`` is positive).  Returns ``(message, jam)``,
    ``jam = (name, effective A_nn, own A_nn, key)`` of the first such frictional slip, or
    None.
    """
    jam = None
    names = ", ".join(f"{ik.rows[k].name} ({PHASE_NAMES[int(p)]})" for k, p, _ in closed)
    parts = [f"island {ik.bodies}: the closed contacts' constraints are inconsistent "
             f"(residual {np.linalg.norm(res):.3g} of {np.linalg.norm(rhsA):.3g} m/s^2; "
             f"contacts {names}; singular values of A {s[0]:.3g} .. {s[-1]:.3g} 1/kg)"]
    for (k, p, _), o in zip(closed, offsets):
        if p not in (SLIP, REG) or A.shape[0] == 1:
            parts.append(f"A_nn at {ik.rows[k].name} {A[o, o]:.3g}" if p in (SLIP, REG) else "")
            continue
        rest = [i for i in range(A.shape[0]) if i != o]
        a_eff = A[o, o] - A[o, rest] @ np.linalg.pinv(A[np.ix_(rest, rest)]) @ A[rest, o]
        # <= 0 to round-off (1e-6 of the row's own): the integration ends at the jam with
        # A_eff within ~1e-8 of A_nn on either side of 0 (-1.6e-8 or +2.4e-8 measured)
        jammed = a_eff <= JAM_RTOL * A[o, o]
        parts.append(f"at {ik.rows[k].name} (slip) A_nn {A[o, o]:.3g}, with the others held "
                     f"{a_eff:.3g} 1/kg" + (" <= 0: no consistent normal force" if jammed
                                            else ""))
        if jammed and ik.rows[k].law.mu_k > 0 and jam is None:
            jam = (ik.rows[k].name, float(a_eff), float(A[o, o]), k)
    return "; ".join(p for p in parts if p), jam


def contact_acc(ik, sol, key):
    r = ik.rows[key]
    return r.J @ sol.udot + r.bias


def normal_acc(ik, sol, key) -> float:
    """The gap's second derivative d/dt (n . v_c), m/s^2 (``n . a_c`` misses ``n_dot . v_c``)."""
    r = ik.rows[key]
    return float(r.n @ (r.J @ sol.udot)) + r.bias_n


def closed_forces_hold(ik, sol, ftol) -> bool:
    """Every closed contact of ``sol`` pushes (``tau1 >= -ftol``) and every sticking one is
    inside its mu_s cone (``mu_s tau1 - |tau_t| >= -ftol``); ``ftol`` N (or N s)."""
    for k, ph, _ in sol.closed:
        if sol.tau[k][0] < -ftol or (ph == STICK and _margin(ik, sol, k) < -ftol):
            return False
    return True


def _margin(ik, sol, key):
    ph = next(p for k, p, e in sol.closed if k == key)
    return _margin_of(ik.rows[key], ph, sol.tau[key])


def _margin_of(row, phase, t):
    """A closed contact's margin, N: ``mu_s tau1 - |tau_t|`` sticking (finite mu_s), else
    ``tau1``."""
    mu = row.law.mu_s
    if phase == STICK and math.isfinite(mu):
        return mu * t[0] - math.hypot(t[1], t[2])
    return t[0]


def initial_phase(row, tol):
    law = row.law
    if law.kind == "regularised":
        return REG, None
    if law.frictionless:
        return SLIP, None
    sp = float(np.linalg.norm(row.vt))
    if sp <= tol.v:
        return STICK, None
    return SLIP, row.vt / sp


def impulse_phase(row):
    """The first phase tried for a contact at an impact: stick (Coulomb, or a regularised
    law read as Coulomb with ``mu_s = mu_k`` at the impulse level), slip if frictionless."""
    if row.law.frictionless or row.law.mu_s == 0.0:
        return SLIP, None
    return STICK, None


def velocity_view(ik: IslandKin, u) -> IslandKin:
    """``ik`` at the velocity level: speeds ``u`` (6m,) before the impulse, no bias, no load.

    :func:`solve_island` on the view solves ``u+ = u + W^-1 X Lambda`` with the
    closed contacts' rows on ``u+`` (``B^T J u+ = 0`` sticking, ``n . J u+ = 0``
    slipping): the impulses ``Lambda`` (N s) of a perfectly inelastic Coulomb
    impact, as ``system.solve_body(level="vel")`` for one body.
    """
    import copy
    vk = copy.copy(ik)
    vk.u = np.asarray(u, float)
    vk.wQ = vk.u.copy()                 # "udot" of the view = u+
    vk.rows = {}
    vmax = 0.0
    for k, r in ik.rows.items():
        vc = r.J @ vk.u
        vmax = max(vmax, float(np.linalg.norm(vc)))
        vk.rows[k] = Row(k, r.J, r.n, r.t1, r.t2, np.zeros(3), 0.0, vc, r.law, r.name, r.gap)
    vk.scale = ik.M * (vmax + 1e-3)     # impulse scale (N s), as solve_body at "vel"
    return vk


def island_impulse(model, ik: IslandKin, u, cand):
    """The perfectly inelastic Coulomb impact of the island's contacts ``cand`` from speeds u.

    Returns ``(u+ (6m,), {key: P (3,) on (n, t1, t2), N s})``: every candidate
    ends open (``P = 0``, ``v_n+ >= 0``), sticking (``v+ = 0``, ``|P_t| <=
    mu_s P_n``) or slipping (``v_n+ = 0``, ``P_t = -mu_k P_n e``, ``e`` the unit
    post-impact slip), found by :func:`find_island_mode` at the velocity level.
    Its energy change ``P . (v- + v+)/2 = -1/2 P D P + P . v+ <= 0`` (``D`` the
    Delassus matrix; ``P . v+ = P_t . v_t+ <= 0``): it never gains energy.
    """
    vk = velocity_view(ik, u)
    # the search starts with the approaching contacts closed and the others open: a resting
    # contact takes an impulse only when the others drive it in (frictional impacts are not
    # unique - e.g. friction at a row of balls can wedge them into a frictional table -
    # and this picks the mode that closes no contact it does not need)
    phases = {k: impulse_phase(vk.rows[k]) if float(vk.rows[k].n @ vk.rows[k].vc) < -model.tol.v
              else (OPEN, None) for k in cand}
    try:
        _, sol = find_island_mode(model, vk, cand, phases, level="vel")
    except SimulationError as e:
        if e.status != "no consistent mode" or len(cand) > 6:
            raise
        sol = _vel_exhaustive(model, vk, cand)
    return sol.udot, {k: sol.tau[k] for k, _, _ in sol.closed}


#: a resting contact's margin (N, relative to the island's force scale) that the
#: all-sticking alternative of :func:`_prefer_rest` must keep: strictly inside its cone and
#: pushing, so that no lift or cone event fires at once
REST_MARGIN = 1e-6


def _prefer_rest(model, ik, cand, new, sol):
    """Rest over a slip from rest: ``(new, sol)``, or the mode with every resting contact
    sticking when that is consistent too.

    The active-set search stops at the first consistent mode, and with the body pairs it
    prefers open (a pair closes only when it must carry force) it can end with fewer
    contacts closed and one "slipping from rest" on its cone edge with no slip acceleration
    (a block resting on a block on an incline: one pair open, two slipping at 1e-15 m/s^2,
    their slip-stop event at once, "too many events" at t = 0).  When every contact at rest
    (no slip, no normal speed, a Coulomb law) can stick in one solve - all pushing and
    inside their cones by ``REST_MARGIN`` of the force scale, no open contact driven in -
    that mode is taken: static friction holds while it can (``system.find_mode``'s "most
    sticking").  Used at a run's start and at touch-downs, not at cone or slip-stop events
    (there the slip is the point)."""
    at_rest = _at_rest(model, ik, cand)
    if not any(new.get(k, (OPEN, None))[0] == SLIP for k in at_rest):
        return new, sol
    return _rest_mode(model, ik, cand, new) or (new, sol)


def _at_rest(model, ik, cand):
    """The candidates at rest: no slip, no normal speed, a Coulomb law with mu_s > 0."""
    tol = model.tol

    def resting(k):
        r = ik.rows[k]
        return (r.law.kind == "coulomb" and r.law.mu_s > 0.0 and not r.law.frictionless
                and float(np.linalg.norm(r.vt)) <= tol.v and abs(float(r.n @ r.vc)) <= tol.v)
    return [k for k in cand if resting(k)]


def _all_sticking(model, ik, cand, phases):
    """``(at_rest, phases, sol)``: the mode with every candidate at rest sticking (the
    others as in ``phases``) and its solve with the conic distribution, or None when it
    has no solve."""
    at_rest = _at_rest(model, ik, cand)
    alt = dict(phases)
    for k in at_rest:
        alt[k] = (STICK, None)
    closed = [(k, ph, e) for k, (ph, e) in sorted(alt.items()) if ph != OPEN]
    try:
        return at_rest, alt, solve_island(ik, closed, conic=True)
    except SimulationError:
        return None


def _rest_mode(model, ik, cand, phases, start=None):
    """``(phases, sol)`` with every candidate at rest sticking (the others as in
    ``phases``), when that mode is consistent with margin - every closed contact pushing
    and inside its cone (over every distribution of redundant forces), the resting ones
    by ``REST_MARGIN`` of the force scale, no open candidate driven into its surface -
    else None.  ``start``: :func:`_all_sticking`'s result, if already computed."""
    start = start or _all_sticking(model, ik, cand, phases)
    if start is None:
        return None
    at_rest, alt, s2 = start
    tol = model.tol
    if not closed_forces_hold(ik, s2, tol.force):
        return None
    if any(_margin(ik, s2, k) < REST_MARGIN * s2.scale for k in at_rest):
        return None
    atol = tol.acc * max(float(np.linalg.norm(model.scene.gravity)), 1.0)
    if any(alt.get(k, (OPEN, None))[0] == OPEN and normal_acc(ik, s2, k) < -atol for k in cand):
        return None
    return alt, s2


def _slip_at_margin(model, ik, cand, phases, start=None):
    """``(phases, sol)`` of the search started from the all-sticking mode with the contacts
    that limit it slipping, or None.

    Where every contact at rest cannot stick (the largest common cone margin ``s*`` of
    the all-sticking mode is below 0, e.g. a block on a block on an incline just past the
    upper block's friction angle), the contacts whose margin in that distribution is
    within 1e-6 of the force scale of the least start slipping opposite to their sticking
    force, all at once, and the active-set search runs from there with no contact
    preferred open and the onset directions solved jointly (``newton=True``).
    ``start``: :func:`_all_sticking`'s result, if already computed."""
    start = start or _all_sticking(model, ik, cand, phases)
    if start is None:
        return None
    at_rest, alt, s2 = start
    alt = dict(alt)
    marg = {k: _margin(ik, s2, k) for k in at_rest}
    if not marg or min(marg.values()) >= 0.0:
        return None
    lo = min(marg.values())
    for k, m in marg.items():
        t = s2.tau[k]
        r = ik.rows[k]
        Ft = r.t1 * t[1] + r.t2 * t[2]
        nf = float(np.linalg.norm(Ft))
        if m <= lo + 1e-6 * s2.scale and nf > 0.0 and t[0] > 0.0:
            alt[k] = (SLIP, -Ft / nf)
    try:
        return find_island_mode(model, ik, cand, alt, newton=True)
    except SimulationError:
        return None


def _from_rest(model, ik, cand, phases):
    """:func:`_rest_mode`, else :func:`_slip_at_margin`, on one all-sticking solve: the
    mode search from rest, used before the general search at a run's start with every
    candidate at rest and as its fallback at a start or touch-down where it finds none."""
    start = _all_sticking(model, ik, cand, phases)
    if start is None:
        return None
    return (_rest_mode(model, ik, cand, phases, start)
            or _slip_at_margin(model, ik, cand, phases, start))


def _onset_newton(model, ik, phases, iters=12):
    """``phases`` with the slip-from-rest directions solved jointly, or ``phases`` unchanged.

    Each contact ``k`` slipping from rest needs its relative tangential acceleration along
    its slip direction ``e_k(th_k) = cos th_k t1 + sin th_k t2``: the residuals
    ``sin(angle(e_k, a_t,k))`` of all of them are driven to 0 by Newton's method on the
    angles (forward-difference Jacobian, 1e-7 rad), and the result is kept only if every
    residual is below 1e-14 with ``e_k . a_t,k > 0``.  A start for the search's
    per-contact scans (:func:`_vel_slip_dirs`), which then skip every such contact; the
    plain iteration ``e <- a_t / |a_t|`` diverges from the fall line of two stacked
    blocks sliding (a repelling fixed point, its error x10 per pass), and the scans from
    the cone program's directions took 48,000 island solves."""
    tol = model.tol
    atol = tol.acc * max(float(np.linalg.norm(model.scene.gravity)), 1.0)
    onset = [k for k, (ph, e) in sorted(phases.items()) if ph == SLIP and e is not None
             and float(np.linalg.norm(ik.rows[k].vt)) <= tol.v]
    if not onset:
        return phases
    rows = [ik.rows[k] for k in onset]
    th = np.array([math.atan2(float(phases[k][1] @ r.t2), float(phases[k][1] @ r.t1))
                   for k, r in zip(onset, rows)])

    def state(th):
        cur = dict(phases)
        for k, r, a in zip(onset, rows, th):
            cur[k] = (SLIP, math.cos(a) * r.t1 + math.sin(a) * r.t2)
        sol = solve_island(ik, [(k, ph, e) for k, (ph, e) in sorted(cur.items()) if ph != OPEN])
        res, dots = np.zeros(len(onset)), np.zeros(len(onset))
        for i, (k, r) in enumerate(zip(onset, rows)):
            a = contact_acc(ik, sol, k)
            at = a - r.n * float(r.n @ a)
            na = float(np.linalg.norm(at))
            if na <= atol:
                return None
            e = cur[k][1]
            res[i] = float(r.n @ cross(e, at)) / na
            dots[i] = float(e @ at) / na
        return cur, res, dots

    try:
        for _ in range(iters):
            out = state(th)
            if out is None:
                return phases
            cur, res, dots = out
            if np.max(np.abs(res)) <= 1e-14:
                return cur if np.all(dots > 0.0) else phases
            J = np.empty((len(th), len(th)))
            for j in range(len(th)):
                tj = th.copy()
                tj[j] += 1e-7
                oj = state(tj)
                if oj is None:
                    return phases
                J[:, j] = (oj[1] - res) / 1e-7
            th = th - np.linalg.lstsq(J, res, rcond=None)[0]
    except (SimulationError, np.linalg.LinAlgError):
        return phases
    return phases


def _jam(model, ik, cand, y, t, res, err, isl, cause):
    """The state after the tangential impact that resolves the mode search's failure
    ``err`` (the Painleve paradox in an island: as engine.tangential_impact for one body);
    re-raises ``err`` where none applies."""
    from .engine import JAM_STATUSES
    if err.status not in JAM_STATUSES or (cause and cause[0] == "tangential"):
        raise err
    y2 = island_tangential_impact(model, ik, cand, y, t, res, err, isl)
    if y2 is None:
        raise err
    return y2


def _impulse_floor(ik, cand, tol) -> float:
    """N s: a tangential impact's normal impulse below this is none at all."""
    vmax = max(float(np.linalg.norm(ik.rows[k].vc)) for k in cand)
    return 1e-9 * ik.M * max(vmax, tol.v)


def island_tangential_impact(model, ik, cand, y, t, res, err, isl):
    """``y`` after a tangential impact of the island's closed contacts, or None.

    :func:`engine.tangential_impact` for an island: the perfectly inelastic Coulomb
    impulse of :func:`island_impulse` from the current speeds, every candidate started
    sticking (:func:`impulse_phase`; no contact approaches, so the impulse-free answer,
    every slip going on, is also a velocity-level solution, and the search must start
    where the impulse is).  None when no contact slips with friction or when no normal
    impulse results.  Logs ``tangential impact`` events (impulse N s on (n, t1, t2),
    energy lost J, the failure resolved); the loss goes to E_diss.
    """
    from .bodycontact import _impact_loss, _set_speeds
    scene, tol = model.scene, model.tol
    slipping = [k for k in cand if ik.rows[k].law.mu_k > 0
                and float(np.linalg.norm(ik.rows[k].vt)) > tol.v]
    if not slipping:
        return None
    vk = velocity_view(ik, ik.u)
    phases = {k: impulse_phase(vk.rows[k]) for k in cand}
    try:
        _, sol = find_island_mode(model, vk, cand, phases, level="vel")
    except SimulationError:
        return None
    imp = {k: sol.tau[k] for k, _, _ in sol.closed}
    pmin = _impulse_floor(ik, cand, tol)
    hit = [k for k in sorted(imp) if float(imp[k][0]) > pmin]
    if not hit:
        return None
    y0, y = y, _set_speeds(y, ik, sol.udot)
    dE = _impact_loss(scene, y0, y, "tangential impact")
    y[-1] += dE
    ends = {k: ph for k, ph, _ in sol.closed}
    for k in hit:
        nm, bd, sf = event_names(scene, k)
        res.events.append(ContactEvent(
            t, "tangential impact", nm, bd, sf,
            {"impulse": [float(x) for x in imp[k]], "through": PHASE_NAMES[ends[k]],
             "slip_speed": float(np.linalg.norm(ik.rows[k].vt)), "energy_lost": dE,
             "island": [scene.bodies[b].name for b in isl], "resolves": str(err)}))
    return y


#: a dynamic jam's sticking impulse may leave its cone by this much (relative to mu P_n):
#: the jam is located where the slip's normal compliance is <= JAM_RTOL (1e-6) of its own,
#: not at 0, and the impulse that stops the slip there lies on the cone's edge to that
#: order (heavy-ball draw 82: 5.2e-7); a larger excess is no jam's impulse: the stop stands
JAM_CONE_RTOL = 1e-5


def jam_impact(model, ik, cand, y, t, res, err, isl, key):
    """``y`` after the impact without collision that ends a dynamic jam at contact ``key``,
    or None.

    At a dynamic jam (a slip whose normal compliance ``A_eff`` falls to 0, the island's
    other closed contacts held) the normal force grows without bound and the slip can
    only end impulsively (Or & Rimon 2012).  With ``A_eff = 0`` any normal impulse of the
    slipping contact leaves its normal speed at 0, and the one that also brings its slip
    to rest is the perfectly inelastic all-sticking impulse (``B^T J u+ = 0`` at every
    candidate), whose friction lies on the cone's edge.  It is taken when every normal
    impulse pushes and every friction impulse lies in its cone to :data:`JAM_CONE_RTOL`;
    an excess is clipped to the cone and the residual slip (of the order of the jam's
    location tolerance, below ``v_dir``) removed at rest as at any stick onset
    (:func:`_zero_slip`, its energy to E_diss).  Logs a ``tangential impact`` event at
    ``key`` (impulse N s on (n, t1, t2), ``through`` stick, the cone excess clipped, the
    energy lost J).  The regular velocity-level search (:func:`island_tangential_impact`)
    gives nothing here: with no contact approaching, the impulse-free answer solves it.
    """
    from .bodycontact import _impact_loss, _set_speeds
    tol = model.tol
    vk = velocity_view(ik, ik.u)
    try:
        sol = solve_island(vk, [(k, STICK, None) for k in cand])
    except (SimulationError, np.linalg.LinAlgError):
        return None
    pmin = _impulse_floor(ik, cand, tol)
    P = {k: np.array(sol.tau[k], float) for k in cand}
    if float(P[key][0]) <= pmin or any(float(P[k][0]) < -pmin for k in cand):
        return None
    excess = 0.0
    for k in cand:
        mu = ik.rows[k].law.mu_s
        pt = math.hypot(P[k][1], P[k][2])
        if pt > mu * P[k][0]:
            excess = max(excess, pt / (mu * P[k][0]) - 1.0 if mu * P[k][0] > 0 else math.inf)
            if pt > 0:
                P[k][1:] *= mu * P[k][0] / pt
    if excess > JAM_CONE_RTOL:
        return None
    up = ik.u + ik.Winv @ sum(ik.rows[k].J.T @ (ik.rows[k].B @ P[k]) for k in cand)
    y0, y1 = y, _set_speeds(y, ik, up)
    dE = _impact_loss(model.scene, y0, y1, "tangential impact")
    y1[-1] += dE
    ik1 = IslandKin(model, isl, y1)         # (its own energy to E_diss)
    y1 = _zero_slip(model, ik1, list(cand), {k: STICK for k in cand}, y1)
    nm, bd, sf = event_names(model.scene, key)
    res.events.append(ContactEvent(
        t, "tangential impact", nm, bd, sf,
        {"impulse": [float(x) for x in P[key]], "through": "stick",
         "slip_speed": float(np.linalg.norm(ik.rows[key].vt)), "energy_lost": dE,
         "cone_excess_clipped": excess, "island": [model.scene.bodies[b].name for b in isl],
         "impulses": {ik.rows[k].name: [float(x) for x in P[k]] for k in cand},
         "resolves": "dynamic jam: " + str(err)}))
    return y1


def _vel_exhaustive(model, vk, cand, level="vel", budget=20.0):
    """The consistent mode by enumeration (the active-set search cycled).

    Every open / stick / slip assignment of the candidates (``3^n``, n <= 6), fewest
    closed contacts first, then most sticking; slip directions by :func:`_vel_slip_dirs`;
    kept when every closed contact pushes (``P_n >= 0``), sticks inside its cone, and
    no open candidate moves in - the conditions of :func:`system.mode_violations`.
    ``level="vel"`` (an impact; ``vk`` a :func:`velocity_view`): impulses and post-impact
    speeds.  ``level="acc"`` (persistent contact): forces and accelerations; a contact
    that slips with speed (``|v_t| > tol.v``) keeps its slip direction ``v_t/|v_t|``,
    one slipping from rest gets its onset direction by the same root search.
    ``budget`` (s, wall clock): the enumeration stops with ``no consistent mode``
    after it (a guard; 2 contacts take ~0.1 s).  Returns the :class:`IslandSolution`.
    """
    import itertools
    import time
    tol = model.tol
    vel = level == "vel"
    atol = tol.v if vel else tol.acc * max(float(np.linalg.norm(model.scene.gravity)), 1.0)
    t_end = time.monotonic() + budget
    painleve = None
    opts = []
    for k in cand:
        r = vk.rows[k]
        # a contact of infinite friction cannot slip (its friction -mu_k tau1 e would be
        # infinite: numpy's SVD of a matrix of infs "did not converge", 4 of 200 random
        # zero-g islands with a Coulomb(inf) contact)
        o = [(OPEN, None)] + ([(SLIP, None)] if math.isfinite(r.law.mu_k) else [])
        # a contact slipping with speed cannot stick at the acceleration level (a_t = 0
        # would hold its slip: a heavy-ball draw's ground contact 'stuck' at 1.64 m/s, the
        # sticking force then doing 0.013 J of work on the slip); at an impact it can
        if not (r.law.frictionless or r.law.mu_s == 0.0) and (
                vel or float(np.linalg.norm(r.vt)) <= tol.v):
            o.insert(1, (STICK, None))
        opts.append(o)
    combos = sorted(itertools.product(*opts),
                    key=lambda c: (sum(p != OPEN for p, _ in c), -sum(p == STICK for p, _ in c)))
    for combo in combos:
        if time.monotonic() > t_end:
            break
        phases = dict(zip(cand, combo))
        try:
            slipping = [k for k in cand if phases[k][0] == SLIP
                        and not (vk.rows[k].law.mu_k == 0.0)]
            if not vel:
                for k in list(slipping):
                    vt = vk.rows[k].vt
                    sp = float(np.linalg.norm(vt))
                    if sp > tol.v:            # slipping with speed: friction opposes v_t
                        phases[k] = (SLIP, vt / sp)
                        slipping.remove(k)
            onset = list(slipping)        # directions found below (from rest / impulse)
            if slipping:
                st = dict(phases)
                for k in slipping:
                    st[k] = (STICK, None)
                s0 = solve_island(vk, [(k, p, e) for k, (p, e) in sorted(st.items()) if p != OPEN])
                for k in slipping:
                    r = vk.rows[k]
                    t_ = s0.tau[k]
                    Ft = r.t1 * t_[1] + r.t2 * t_[2]
                    nf = float(np.linalg.norm(Ft))
                    phases[k] = (SLIP, -Ft / nf if nf > 0 else r.t1.copy())
                kind = "changed"
                for _ in range(5):
                    kind, out = _vel_slip_dirs(vk, phases, slipping, atol)
                    if kind != "changed":
                        break
                    phases = out
                if kind != "ok":      # friction can hold one, or the directions did not settle
                    continue
            closed = [(k, p, e) for k, (p, e) in sorted(phases.items()) if p != OPEN]
            sol = solve_island(vk, closed)
        except SimulationError as e:
            if e.status == "painleve":
                painleve = painleve or e
            continue
        ok = closed_forces_hold(vk, sol, tol.force * sol.scale)
        for k in cand:
            if phases[k][0] == OPEN and normal_acc(vk, sol, k) < -atol:
                ok = False
            elif ok and k in onset:
                # friction opposes the slip it leaves (the energy argument rests on it):
                # the contact's tangential v_t+ (velocity level) or a_t (onset from rest)
                # along +e; a contact sliding with speed has e = v_t/|v_t| by construction
                r = vk.rows[k]
                a = contact_acc(vk, sol, k)
                at = a - r.n * float(r.n @ a)
                if float(np.linalg.norm(at)) > atol and float(phases[k][1] @ at) < -atol:
                    ok = False
        if ok:
            return sol
    if painleve is not None and time.monotonic() <= t_end:
        raise painleve                # a slipping mode had A_nn <= 0 and none was consistent
    what = "impact" if vel else "contact"
    raise SimulationError("no consistent mode", f"island {vk.bodies}: no consistent {what} "
                          f"mode among the {len(combos)} open/stick/slip assignments"
                          + ("" if time.monotonic() <= t_end else f" (stopped after {budget} s)"))


def _vel_slip_dirs(ik, phases, slipping, atol, sweeps=30):
    """Post-impact slip directions of the slipping contacts ``slipping`` (velocity level).

    For contact ``k`` with the others held, the friction direction ``e(th) =
    cos th t1 + sin th t2`` must give a post-impact slip ``v_t+(th)`` along
    ``+e``: the roots of ``n . (e x v_t+)`` (73-point scan of the angle, then
    Brent to 1e-15 rad) with ``e . v_t+ >= 0``, the one nearest the current
    direction; a slip that vanishes (``|v_t+| <= atol``) is a root too.  The
    contacts are swept in turn until no direction moves by more than 1e-12
    rad.  Returns ``("ok", None)``, ``("changed", phases)`` or ``("stick", k)``
    (no direction opposes the slip: friction can hold the contact).
    """
    from scipy.optimize import brentq
    phases = dict(phases)
    moved_any = False

    def post_slip(k, th):
        r = ik.rows[k]
        e = math.cos(th) * r.t1 + math.sin(th) * r.t2
        ph = dict(phases)
        ph[k] = (SLIP, e)
        sol = solve_island(ik, [(kk, p, ee) for kk, (p, ee) in sorted(ph.items()) if p != OPEN])
        a = contact_acc(ik, sol, k)
        return e, a - r.n * float(r.n @ a)

    for _ in range(sweeps):
        moved = False
        for k in slipping:
            r = ik.rows[k]
            e0 = phases[k][1]
            th0 = math.atan2(float(e0 @ r.t2), float(e0 @ r.t1))
            try:
                e_, at0 = post_slip(k, th0)
            except SimulationError:           # no solve along the current direction: scan
                e_, at0 = None, None
            if at0 is not None:
                na0 = float(np.linalg.norm(at0))
                if na0 <= atol or (float(at0 @ e_) > 0 and
                                   float(np.linalg.norm(cross(e_, at0))) <= 1e-13 * na0):
                    continue                              # already consistent

            def f(th, k=k, r=r):
                try:
                    e, at = post_slip(k, th)
                except SimulationError:       # no consistent solve at this angle (Painleve-
                    return math.nan, math.nan, math.nan   # like or rank-deficient): skipped
                return float(r.n @ cross(e, at)), float(e @ at), float(np.linalg.norm(at))
            ths = th0 + np.linspace(-math.pi, math.pi, 73)
            vals = [f(t) for t in ths]
            best = None
            for i in range(len(ths) - 1):
                (c0, _, n0), (c1, _, _) = vals[i], vals[i + 1]
                th = None
                if n0 <= atol or c0 == 0.0:
                    th = ths[i]
                elif c0 * c1 < 0:
                    try:
                        th = brentq(lambda t: f(t)[0], ths[i], ths[i + 1], xtol=1e-15)
                    except ValueError:        # a NaN inside the bracket
                        th = None
                if th is None:
                    continue
                _, g, nn = f(th)
                if math.isnan(g):
                    continue
                if g >= -atol or nn <= atol:
                    score = math.cos(th - th0)
                    if best is None or score > best[0]:
                        best = (score, th)
            if best is None:
                return "stick", k
            th = best[1]
            if abs(math.remainder(th - th0, 2 * math.pi)) > 1e-12:
                phases[k] = (SLIP, math.cos(th) * r.t1 + math.sin(th) * r.t2)
                moved = moved_any = True
        if not moved:
            break
    return ("changed", phases) if moved_any else ("ok", None)


def find_island_mode(model, ik, cand, phases, prefer_open=(), level="acc", newton=False):
    """A consistent mode of the island (see the module doc); returns (phases, solution).

    ``level="vel"`` (an impact; ``ik`` a :func:`velocity_view`): the same search on
    post-impact speeds and impulses (N s), as :func:`system.find_mode` at the
    velocity level; the slip direction of every slipping contact is iterated
    until the post-impact slip is along it.

    ``newton=True`` (:func:`_slip_at_margin`): before each pass's per-contact direction
    scans, the onset directions are solved jointly by :func:`_onset_newton`.
    """
    tol = model.tol
    phases = dict(phases)
    for k in prefer_open:
        if k in phases:
            phases[k] = (OPEN, None)
    ftol = tol.force
    vel = level == "vel"
    atol = tol.v if vel else tol.acc * max(float(np.linalg.norm(model.scene.gravity)), 1.0)
    try:
        return _active_set(model, ik, cand, phases, prefer_open, vel, ftol, atol, newton)
    except SimulationError as e:
        # the active-set search cycled, or a candidate mode it tried had no solve (a
        # slipping contact with A_nn <= 0): enumerate the modes (<= 6 contacts), as the
        # impact does (island_impulse) and system.find_mode for one body
        if vel or len(cand) > 6 or e.status not in ("no consistent mode", "painleve",
                                                     "inconsistent"):
            raise
    sol = _vel_exhaustive(model, ik, cand, level="acc")
    return {k: (p, e) for k, p, e in sol.closed}, sol


def _active_set(model, ik, cand, phases, prefer_open, vel, ftol, atol, newton=False):
    """The bounded active-set search of :func:`find_island_mode`."""
    tol = model.tol
    seen = {}
    max_pass = 6 * len(cand) + 10
    for _ in range(max_pass):
        closed = [(k, ph, e) for k, (ph, e) in sorted(phases.items()) if ph != OPEN]
        sol = solve_island(ik, closed, conic=not vel)
        sc = sol.scale
        viol = None
        marg = {k: _margin(ik, sol, k) for k, ph, e in closed}
        if marg:
            kmin = min(marg, key=marg.get)
            if marg[kmin] < -ftol * sc:
                if sol.tau[kmin][0] < -ftol * sc:
                    viol = (min(marg, key=lambda k: sol.tau[k][0]), (OPEN, None))
                else:
                    t = sol.tau[kmin]
                    r = ik.rows[kmin]
                    Ft = r.t1 * t[1] + r.t2 * t[2]
                    viol = (kmin, (SLIP, -Ft / np.linalg.norm(Ft)))
        if viol is None:
            worst, wk = -atol, None
            for k in cand:
                if phases[k][0] == OPEN:
                    an = normal_acc(ik, sol, k)
                    if an < worst:
                        worst, wk = an, k
            if wk is not None:
                viol = (wk, impulse_phase(ik.rows[wk]) if vel else initial_phase(ik.rows[wk], tol))
        if viol is None:
            # slip directions, by roots on each contact's angle, contacts in turn
            # (_vel_slip_dirs).  Velocity level: each slipping contact's friction opposes its
            # post-impact slip.  Acceleration level: a contact slipping from rest slips along
            # the relative tangential acceleration (the fixed-point iteration e <- a_t/|a_t|
            # can wander off a repelling fixed point and cycle slip/stick).
            dirs = [k for k, ph, e in closed if ph == SLIP and e is not None
                    and (vel or float(np.linalg.norm(ik.rows[k].vt)) <= tol.v)]
            if dirs:
                if newton and not vel:
                    # (from _slip_at_margin only) the onset directions solved jointly
                    # first: the scans below then skip every contact they satisfy
                    phases = _onset_newton(model, ik, phases)
                kind, out = _vel_slip_dirs(ik, phases, dirs, atol)
                if kind == "stick":
                    viol = (out, (STICK, None))
                elif kind == "changed":
                    phases = out
                    continue
        step = active_set_step(phases, viol, sol, prefer_open, ftol * sc, seen)
        if step == "done":
            return phases, sol
        if step == "cycle":
            break
    raise SimulationError("no consistent mode", f"island {ik.bodies}: no consistent contact "
                          f"mode found in {max_pass} passes")


# ---------------------------------------------------------------- the engine's hooks
def _closed_of(model, ik, keys):
    out = []
    for k in keys:
        ph = model.phase[k]
        if ph == OPEN:
            continue
        e = None
        if ph == SLIP and ik.rows[k].law.mu_k > 0 and np.any(model.dref[k]):
            e = model.dref[k]
            vt = ik.rows[k].vt
            m = slip_axis(vt, e, model.v_dir)
            n = ik.rows[k].n
            m = m - n * float(n @ m)        # in today's tangent plane (a pair's normal turns)
            e = m / np.linalg.norm(m)
        out.append((k, int(ph), e))
    return out


def island_solve(model, bodies, y):
    """(IslandKin, IslandSolution) of an island in the current mode (cached per state)."""
    # model.bb_lock is replaced, never mutated (seam_locks): compared by identity first
    key = (bodies, y.tobytes(), model.phase.tobytes(), model.bb_lock)
    c = getattr(model, "_isl_cache", None)
    if c is not None and c[0] == key:
        return c[1]
    nc = _nc(model)
    keys = [k for b in bodies for k in model.body_pairs[b] if model.phase[k] != OPEN]
    keys += [nc + p.index for p in _bbs(model.scene)
             if model.phase[nc + p.index] != OPEN and p.a in bodies]
    ik = IslandKin(model, bodies, y, set(keys))
    out = (ik, solve_island(ik, _closed_of(model, ik, sorted(keys)), conic=True))
    model._isl_cache = (key, out)
    return out


def island_view(model, b, y, all_pairs=False):
    """``Model.solve``'s (bk, cks, BodySolution) for body ``b`` of an island."""
    bodies = island_of(model, b)
    ik, sol = island_solve(model, bodies, y)
    bk = ik.bk[b]
    ks = model.body_pairs[b] if all_pairs else [k for k in model.body_pairs[b]
                                               if model.phase[k] != OPEN]
    cks = {k: ik.cks[k] for k in ks}
    i = ik.col[b]
    closed = [(k, ph, e) for k, ph, e in sol.closed if k in model.body_pairs[b]]
    tau = {k: sol.tau[k] for k, _, _ in closed}
    F = {k: sol.F[k] for k, _, _ in closed}
    return bk, cks, BodySolution(sol.udot[6 * i:6 * i + 6], closed, np.zeros(0), [],
                                 np.zeros((0, 0)), None, sol.scale, tau, F)


def island_power(model, y) -> float:
    """Power dissipated at the closed body pairs, W (>= 0 for Coulomb friction)."""
    nc = _nc(model)
    P = 0.0
    for bodies in _distinct_islands(model):
        ik, sol = island_solve(model, bodies, y)
        for k, F in sol.F.items():
            if k >= nc:
                P -= float(F @ ik.rows[k].vc)
    return P


STIFF_RATE = 1e4   # 1/s: a slip direction relaxing faster than this is a stiff segment
# a slip-stop event below v_dir restarts the contact's mode search from stick (island_event);
# False gives the rule before (keep slipping along v_t/|v_t|), for benchmarks/pair_impact_runs.py
SLOW_STOP_FROM_REST = True


def stiff_slips(model, y) -> list:
    """The closed, slowly slipping island contacts whose slip direction is stiff.

    A Coulomb slip's friction direction follows ``v_t/|v_t|`` (below ``v_dir`` the
    engine's ``sign(v_t . d) v_t + v_dir^2/(|v_t| + v_dir) d``, system.slip_axis): a
    slip direction off its equilibrium by ``delta`` turns back at the rate
    ``lambda = a_f / max(|v_t|, v_dir)``, ``a_f = mu_k tau1 ||G_tt||`` the friction's
    tangential acceleration of the contact points (``G = B^T J W^-1 J^T B``, 1/kg;
    ``||G_tt||`` its tangential 2 x 2 block's 2-norm).
    An explicit integrator's step is then bounded by its stability, ``h ~ 6/lambda``,
    whatever the tolerance: a slow slip onset (a cone reached at a small rate, ``|v_t|``
    growing as ``c s^2``) costs ``~ a_f / (3 sqrt(c v_dir))`` DOP853 steps, which has no
    bound as ``c -> 0`` (a run of the pair-impact property: 792 steps of 2.5e-7 s).

    Returns ``[(key, bodies, v_sw)]``: each contact slipping at ``|v_t| < v_sw = a_f /
    STIFF_RATE`` (m/s), i.e. ``lambda > STIFF_RATE``, and not slowing down
    (``v_t . a_t >= 0``, or ``|v_t| <= v_dir``: an onset, a slip from rest); the engine
    integrates such a segment, past a budget of DOP853 steps, with a stiff method (LSODA)
    until every one of them reaches ``2 v_sw`` (engine.STIFF_STEPS, engine.STIFF_METHOD).
    """
    out = []
    groups = _distinct_islands(model)
    joined = {b for bodies in groups for b in bodies}
    # single bodies too (a body on its own, in any scene): a light spinning ellipsoid's
    # slow slip on the ground kept DOP853 at ~3e-7 s steps for its whole decay (71,000
    # RHS for 2 ms), a stool 1e-4 deg past its friction angle at ~1.5e-6 s (20,000
    # RHS for 2 ms); a body with torque elements at a contact (issue 11's RollingSpin)
    # by the engine's own solve (the islands' rows have no couples): _torque_body_slips
    single = [b for b in range(model.scene.nb) if b not in joined
              and any(model.phase[k] == SLIP for k in model.body_pairs[b])]
    couples = {b for b in single if any(any(torque_elements(model.scene.pairs[k].law))
                                        for k in model.body_pairs[b])}
    groups += [(b,) for b in single if b not in couples]
    for b in sorted(couples):
        out += _torque_body_slips(model, b, y)
    for bodies in groups:
        ik, sol = island_solve(model, bodies, y)
        for k, ph, e in sol.closed:
            r = ik.rows[k]
            if ph != SLIP or e is None or r.law.mu_k == 0.0:
                continue
            G = r.B.T @ r.J @ ik.Winv @ r.J.T @ r.B
            a_f = (r.law.mu_k * max(float(sol.tau[k][0]), 0.0)
                   * float(np.linalg.norm(G[1:, 1:], 2)))      # m/s^2
            v_sw = a_f / STIFF_RATE
            # a slip speeding up (or from rest): a slip slowing down reaches its stop (or
            # re-aims its held direction) in a few DOP853 steps of log(|v_t| / v_dir)
            a = contact_acc(ik, sol, k)
            sp = float(np.linalg.norm(r.vt))
            if sp < v_sw and (sp <= model.v_dir or float(r.vt @ a) >= 0.0):
                out.append((k, bodies, v_sw, _crawl_steps(model, r, a, a_f, sp, v_sw)))
    return out


def _torque_body_slips(model, b, y) -> list:
    """:func:`stiff_slips` of a single body with torque elements at a contact (rolling
    resistance, spin, Contensou): the same rule from the engine's own solve of the body,
    couples included - ``G = B^T J W^-1 J^T B`` of the contact, its friction's
    ``a_f = mu_k tau1 ||G_tt||`` and the contact point's acceleration ``J u_dot + bias``;
    the slip is the law's generalised one (``ContactKin.w``: ``v_t`` but for Contensou).
    A stool on RollingSpin feet 1e-4 deg past its friction angle crawled at ~7e-8 s
    steps (20,000 RHS for 1.5 ms) without it."""
    bk, cks, sol = model.solve(b, y)
    Winv = np.zeros((6, 6))
    Winv[:3, :3] = np.eye(3) / bk.M
    Winv[3:, 3:] = bk.Iwinv
    out = []
    for k, ph, e in model.closed_list(b):
        law = model.scene.pairs[k].law
        if ph != SLIP or e is None or law.mu_k == 0.0 or k not in sol.tau:
            continue
        ck = cks[k]
        J = jac(ck.r)
        G = ck.B.T @ J @ Winv @ J.T @ ck.B
        a_f = law.mu_k * max(float(sol.tau[k][0]), 0.0) * float(np.linalg.norm(G[1:, 1:], 2))
        v_sw = a_f / STIFF_RATE
        a = sol.udot[:3] + cross(sol.udot[3:], ck.r) + ck.bias
        sp = float(np.linalg.norm(ck.w))
        if sp < v_sw and (sp <= model.v_dir or float(ck.w @ a) >= 0.0):
            out.append((k, (b,), v_sw, _crawl_steps(model, ck, a, a_f, sp, v_sw)))
    return out


#: DOP853's stability bound on the negative real axis, h lambda (Hairer & Wanner: ~6)
DOP853_STABLE = 6.0


def _crawl_steps(model, r, a, a_f, sp, v_sw) -> float:
    """DOP853's steps at its stability limit (``h = DOP853_STABLE / lambda``, ``lambda =
    a_f / max(|v_t|, v_dir)``) until the slip reaches 2 v_sw at its present tangential
    acceleration ``a_s`` (m/s^2): below v_dir, ``(v_dir - |v_t|) / a_s`` s at steps of
    ``6 v_dir / a_f``; above it, ``integral dt / h = a_f / (6 a_s) ln(2 v_sw / max(|v_t|,
    v_dir))``.  ``inf`` for a slip without tangential acceleration (at a = 0 it stays
    stiff).  An estimate for the choice of method only (engine.STIFF_CRAWL)."""
    at = a - r.n * float(r.n @ a)
    a_s = float(np.linalg.norm(at))
    if a_s <= 0.0:
        return math.inf
    vd = model.v_dir
    n = 0.0
    if sp < vd:
        n += (vd - sp) / a_s * a_f / (DOP853_STABLE * vd)
    n += a_f / (DOP853_STABLE * a_s) * math.log(max(2.0 * v_sw / max(sp, vd), 1.0))
    return n


#: cosine of the slip's turn from its held direction at which the slip-stop event re-aims
#: it, for slips well above V_TURN (m/s; 100 v_dir); slower ones keep the plain stop
#: ``v_t . d = 0`` (a slip starting from rest starts across d at round-off speeds)
TURN_REAIM = 0.5
V_TURN = 1e-4
#: m/s: a slip already through its stop at a segment's start (its zero at the same instant
#: as another event, handled first: round-off can leave ``_slip_turn`` at -2e-16 m/s) would
#: never cross 0 while the friction held past the stop drives it on; its slip-stop event
#: then fires this far below its start value (engine's ``slipstop``; not the islands'
#: ``bbslipstop``, island_events)
SLIPSTOP_FLOOR = 1e-14


def _slip_turn(vt, d) -> float:
    """``v_t . d - TURN_REAIM |v_t|^2 / (|v_t| + V_TURN)`` (m/s): falls through 0 where a
    slip along d stops, or, fast, has turned by ~60 deg from d (a straight stop: exactly
    where ``v_t . d`` does)."""
    sp = float(np.linalg.norm(vt))
    return float(vt @ d) - TURN_REAIM * sp * sp / (sp + V_TURN)


def island_events(model, y, add):
    """Register the closed body pairs' events (lift-off, cone, slip stop) with ``add``."""
    nc = _nc(model)
    for bodies in _distinct_islands(model):
        ik0, _ = island_solve(model, bodies, y)
        for k, ph, e in _closed_of(model, ik0, [k for k in ik0.rows if k >= nc]):
            def sol_at(yy, bodies=bodies):
                return island_solve(model, bodies, yy)
            add(lambda t, yy, k=k, f=sol_at: f(yy)[1].tau[k][0] / f(yy)[1].scale, "bblift", k)
            mu = ik0.rows[k].law.mu_s
            if ph == STICK and math.isfinite(mu):
                add(lambda t, yy, k=k, f=sol_at, mu=mu:
                    (mu * f(yy)[1].tau[k][0] - math.hypot(*f(yy)[1].tau[k][1:])) / f(yy)[1].scale,
                    "bbcone", k)
            if ph == SLIP and e is not None:
                # the slip stops (v_t . d falls through 0) or turns by TURN_REAIM from d:
                # past 90 deg the held direction's sign(v_t . d) flips the friction, and a
                # slip turning onto that line at speed was held there in a sliding mode of
                # the discontinuous field, DOP853 crawling at 3e-13 s steps (a pair-impact
                # draw: > 60 s); the event re-aims d (island_event, a fast slip's stop)
                # (no floor as the single body's slipstop has, SLIPSTOP_FLOOR: an island's
                # slip restarted from rest can start at or below 0 and rise through it - the
                # ground draw of test_bodycontact_stick_start's slip-stop loop - and a floor
                # below the start value then never fires: LSODA and BDF crawled past 6,000 RHS)
                d = model.dref[k].copy()
                add(lambda t, yy, k=k, f=sol_at, d=d: _slip_turn(f(yy)[0].rows[k].vt, d),
                    "bbslipstop", k)


#: how far past a capsule's seam (in the segment parameter, -) the ``bbseam`` event ends a
#: segment: the state there is on the new branch beyond round-off (D'(0) ~ 1e-13 against
#: 1e-17), while the old branch's bias, used for ~1e-12 of the segment, costs ~3e-13 m/s
SEAM_LAG = 1e-12


def seam_locks(model, y):
    """``j -> branch`` at ``y`` of each closed capsule pair that has one: :func:`bb_row`
    continues that branch until the segment ends (set by the engine at every segment's
    start; at ``bbseam`` and ``bbgate`` the engine clears it, so that the mode is checked
    on the branches of the state there, the new ones).  A split pair's gated sub-pair leaves its
    domain where its branch changes (the inside points' sub-pair where a segment's closest
    point reaches its end): held, its force is smooth up to ``bbgate``, SEAM_LAG past,
    where the owner of the new domain takes the force over."""
    from .bodycontact import bb_kin_branch
    scene = model.scene
    nc = _nc(model)
    out = {}
    for p in _bbs(scene):
        if model.phase[nc + p.index] != OPEN:
            br = bb_kin_branch(scene, p, y)[4]
            if br is not None:
                out[p.index] = br
    return out


def seam_mode_holds(model, bodies, y) -> bool:
    """Does the island's current mode hold at ``y`` on the branches there (``bbseam``)?

    Every closed contact pushes (``tau1 >= -force tol``) and every sticking one is inside its
    cone (to the same tolerance, scaled as the mode search's).  Across a seam the bias, and
    with it the forces, jump: a sphere sliding off a capsule's cylinder onto its cap needed
    a pull (tau1 from +101 N to -44 N, a random ground draw), and the mode must change there.
    """
    isl = island_of(model, bodies[0])
    if isl is None:
        return True
    try:
        ik, sol = island_solve(model, isl, y)
    except SimulationError:
        return False
    return closed_forces_hold(ik, sol, model.tol.force * sol.scale)


def seam_events(model, y, add):
    """Register, for each closed capsule pair, the crossings of its closest points' seams.

    A capsule pair's bias is the second derivative of its gap on one branch (cylinder or
    end cap, :func:`bb_row`); where the closest point passes a segment end the RHS jumps,
    and DOP853 stepping over the jump left a normal-speed error of 2e-9 m/s on a
    Hypothesis draw (the gap then grew as ~2e-9 t, the normal force doing work on it).
    The event (``bbseam``) ends the segment ``SEAM_LAG`` past the seam; the next segment
    starts on the new branch.  Inside: a free parameter ``s`` crossing ``-SEAM_LAG`` or
    ``1 + SEAM_LAG``; at an end: the parameter of the continued line minimum (the branch
    with that end freed) crossing ``SEAM_LAG`` inside the segment.
    """
    from .bodycontact import bb_kin_branch
    scene = model.scene
    nc = _nc(model)
    for p in _bbs(scene):
        if model.phase[nc + p.index] == OPEN:
            continue
        if p.gate is not None:
            _gate_events(model, p, add)
            continue
        branch = bb_kin_branch(scene, p, y)[4]
        for i, (kind, s0) in enumerate(branch or ()):
            lock = branch if kind == "free" else branch[:i] + (("free", s0),) + branch[i + 1:]

            def s_of(yy, p=p, lock=lock, i=i):
                return bb_kin_branch(scene, p, yy, lock)[4][i][1]
            if kind == "free":
                add(lambda t, yy, f=s_of: f(yy) + SEAM_LAG, "bbseam", nc + p.index)
                add(lambda t, yy, f=s_of: 1.0 + SEAM_LAG - f(yy), "bbseam", nc + p.index)
            elif s0 == 0.0:
                add(lambda t, yy, f=s_of: SEAM_LAG - f(yy), "bbseam", nc + p.index)
            else:
                add(lambda t, yy, f=s_of: f(yy) - (1.0 - SEAM_LAG), "bbseam", nc + p.index)


def _gate_events(model, p, add):
    """A closed feature sub-pair of a split capsule pair (bodycontact.split_capsule_pair)
    leaving its domain: a domain parameter crossing ``-SEAM_LAG`` or ``1 + SEAM_LAG``, or
    (the interior sub-pair) the segments turning parallel.  The event (``bbgate``) opens it
    and the island's mode search closes the sub-pair that owns the configuration there (its
    closest points are the same pair of points at the boundary: the force passes on)."""
    from .bodycontact import PARALLEL_SIN2, _world, gate_params, segments_sin2
    scene = model.scene
    k = _nc(model) + p.index

    def ends(yy):
        return _world(scene, p.a, p.fa, yy)[1:3] + _world(scene, p.b, p.fb, yy)[1:3]

    def par(yy, i):
        g = gate_params(p, *ends(yy))
        return (-1.0, 0.0) if g is None else g[i]
    for i in range(1 if p.gate == "point" else 2):
        add(lambda t, yy, i=i: par(yy, i)[0] + SEAM_LAG, "bbgate", k)
        add(lambda t, yy, i=i: 1.0 + SEAM_LAG - par(yy, i)[0], "bbgate", k)
    if p.gate == "interior":            # (continuous, where par jumps to -1)
        add(lambda t, yy: segments_sin2(*ends(yy)) - PARALLEL_SIN2, "bbgate", k)


def _bb_touching(model, y, bodies=None):
    from .bodycontact import touch_gap
    out = []
    for p in _bbs(model.scene):
        if bodies is not None and p.a not in bodies and p.b not in bodies:
            continue
        if touch_gap(model.scene, p, y) <= model.tol.gap:
            out.append(p)
    return out


def has_island(model, b, y) -> bool:
    """Is body ``b`` joined to another through a closed or touching body pair?"""
    if island_of(model, b):
        return True
    return any(p.a == b or p.b == b for p in _bb_touching(model, y, {b}))


def _cause_of(scene, cause, b):
    """The part of an event's cause that belongs to body ``b`` (None if none)."""
    if cause is None:
        return None
    kind, i = cause
    if kind in ("margin", "mnmargin"):
        return cause if i == b else None
    if i < len(scene.pairs) and scene.pairs[i].body == b:
        return cause
    return None


def least_energy_impulse(model, ik, J, target, y):
    """``(y1, lam)``: the state after the least-energy impulse ``J^T lam`` on the island's
    bodies that changes the contact velocity rows ``J`` (m, 6 nb) by ``target`` (m/s or
    rad/s; least squares for redundant rows), and its multipliers (N s).  The kinetic
    energy it takes is added to E_diss (``y1[-1]``)."""
    from .bodycontact import _set_speeds
    from .engine import kinetic_energy
    lam = np.linalg.lstsq(J @ ik.Winv @ J.T, np.asarray(target, float), rcond=1e-12)[0]
    y1 = _set_speeds(y, ik, ik.u + ik.Winv @ (J.T @ lam))
    y1[-1] += kinetic_energy(model.scene, y) - kinetic_energy(model.scene, y1)
    return y1, lam


def _zero_slip(model, ik, zero, closed, y):
    """``y`` with the residual slip velocities of the contacts ``zero`` removed, in one
    least-energy impulse on the island that leaves their normal speeds and the other closed
    contacts' velocities (``closed``: ``{key: phase}``; normal rows, and tangential rows of
    sticking ones) as they are; the kinetic energy it takes (>= 0 to second order: the
    held speeds are ~0) is added to E_diss.

    A contact that starts sticking, or slipping again from rest along ``e``, is at rest to
    the event tolerances only: its residual ``v_t`` (1e-12 to 1e-9 m/s, what the slip left
    across its held direction) would stay while it sticks, the sticking force doing work on
    it (E_diss fell by 2e-10 of T in 5 ms on a Hypothesis draw), and it tilts a slip held
    along ``e`` by ``|v_t| / v_dir`` rad, which can turn the slip back across ``e`` at once
    (an unending slip-stop loop at one instant on a capsule pair on the ground)."""
    rows, target = [], []
    for k in zero:                      # the slip to zero, the normal speed unchanged
        r = ik.rows[k]
        rows += [r.t1 @ r.J, r.t2 @ r.J, r.n @ r.J]
        target += [-(r.t1 @ r.vc), -(r.t2 @ r.vc), 0.0]
    for k, ph in closed.items():
        if k in zero:
            continue
        r = ik.rows[k]
        rows.append(r.n @ r.J)
        target.append(0.0)
        if ph == STICK:
            rows += [r.t1 @ r.J, r.t2 @ r.J]
            target += [0.0, 0.0]
    return least_energy_impulse(model, ik, np.array(rows), target, y)[0]


def rest_collapse(model, y, t, res, bodies):
    """After an impact of the island around ``bodies`` arriving slower than ``V_REST``: the
    touching contacts it left separating slower than ``V_REST`` are closed at rest (their
    normal speeds set to 0 by one least-energy impulse, the other touching contacts'
    normal speeds held; the kinetic energy it takes goes to E_diss).  Returns the new state
    and logs a ``rest`` event per contact with its impulse (N s; it may pull, by at most
    the contact's effective mass times its speed).

    The body-pair Zeno guard at the velocity level.  A light ellipsoid squeezed between a
    heavy ball and the ground while it turns: each rest-speed impact's inelastic impulse
    (the LCP's one solution) lifted the other contact at 5e-7 to 5e-5 m/s, the island's
    accelerations brought it back within ~1e-6 s, and the two contacts traded impacts at a
    steady 2.5-2.7e-6 / 5.3-5.6e-7 m/s: 10,000 events in 1.3 ms (``too many events``).  Both stay
    closed now, and the mode search decides from the accelerations whether one opens."""
    if not REST_COLLAPSE:
        return y
    return close_at_rest(model, y, t, res, bodies, why="left separating slower than V_REST "
                         "by a rest-speed impact: closed at rest (body-pair Zeno guard)")


def close_at_rest(model, y, t, res, bodies, eligible=None, why=""):
    """The velocity-level Zeno guard shared by :func:`rest_collapse` and the single-body
    ``engine._rest_collapse_body``: the touching contacts of ``bodies`` (closed, or open
    within ``Tolerances.gap``) separating slower than ``V_REST`` - those in ``eligible``
    if given - get their normal speeds set to 0 by one least-energy impulse that holds the
    other touching contacts' normal speeds; its kinetic energy goes to E_diss.  Logs a
    ``rest`` event per contact (``v_sep`` m/s, ``impulse`` N s, ``why``); returns the state."""
    tol = model.tol
    ik = IslandKin(model, bodies, y)
    touch = [k for k, r in ik.rows.items() if model.phase[k] != OPEN or r.gap <= tol.gap]
    vn = {k: float(ik.rows[k].n @ ik.rows[k].vc) for k in touch}
    sep = [k for k in touch if tol.v < vn[k] < V_REST and (eligible is None or k in eligible)]
    if not sep:
        return y
    J = np.array([ik.rows[k].n @ ik.rows[k].J for k in touch])
    y1, lam = least_energy_impulse(model, ik, J, [-vn[k] if k in sep else 0.0 for k in touch],
                                   y)
    scene = model.scene
    for i, k in enumerate(touch):
        if k not in sep:
            continue
        name, body, surf = event_names(scene, k)
        res.events.append(ContactEvent(t, "rest", name, body, surf, {
            "v_sep": vn[k], "impulse": float(lam[i]), "why": why}))
    return y1


def island_event(model, law, y, t, res, cause=None, bodies=None, initial=False, event_at=None):
    """Resolve an event of the island around ``bodies``: impact, then the new mode; log events."""
    from .bodycontact import bb_impact_island
    scene, tol = model.scene, model.tol
    nc = _nc(model)
    bbs = _bbs(scene)
    # the island: bodies joined through closed or touching body pairs
    touching = {p.index for p in _bb_touching(model, y)}
    isl = set(bodies)
    grow = True
    while grow:
        grow = False
        for p in bbs:
            if (model.phase[nc + p.index] != OPEN or p.index in touching) and (
                    (p.a in isl) != (p.b in isl)):
                isl |= {p.a, p.b}
                grow = True
    isl = tuple(sorted(isl))
    if initial:
        done = model.__dict__.setdefault("_isl_initial", set())
        if set(isl) <= done:
            return y                    # resolved with another body of the island
        done |= set(isl)
    ik = IslandKin(model, isl, y)
    # ---- impact: something in the island arrives with speed
    appr = {k: float(r.n @ r.vc) for k, r in ik.rows.items()
            if (model.phase[k] != OPEN or r.gap <= tol.gap)}
    impact = bool(appr) and min(appr.values()) < -tol.v
    if impact:
        y = bb_impact_island(model, y, t, res, isl, [k for k in appr], law)
        if -min(appr.values()) < V_REST:
            y = rest_collapse(model, y, t, res, isl)
        ik = IslandKin(model, isl, y)
    cand = [k for k, r in ik.rows.items()
            if (model.phase[k] != OPEN or r.gap <= tol.gap) and float(r.n @ r.vc) <= tol.v]
    if cause and cause[0] == "bbgate":
        # a feature sub-pair left its domain: it opens, the owner there takes its force
        cand = [k for k in cand if k != cause[1]]
    if not any(k >= nc for k in cand):
        # no body pair holds: each body on its own (issue 9's mode search, same numbers).
        # Without an impact here, an event of one body's own contact (its plane contact's
        # lift, cone, slip stop, touch; its margin) leaves the others' modes as they are:
        # the bodies are independent at this instant.  Re-solving them too let two balls
        # touching side by side on a floor without gravity, their floor contacts at zero
        # force, close one's floor contact while the other's lifted, and the other's at
        # its lift-off in turn: "too many events" at the instant they separated
        own = [b for b in isl if _cause_of(scene, cause, b) is not None]
        if impact or initial or len(own) != 1:
            own = isl
        for b in own:
            for p in bbs:
                if b in (p.a, p.b) and model.phase[nc + p.index] != OPEN:
                    model.phase[nc + p.index] = OPEN
                    res.events.append(ContactEvent(t, "lift-off", p.name, scene.bodies[p.a].name,
                                                   scene.bodies[p.b].name, {}))
            y = event_at(model, law, b, y, t, res, cause=_cause_of(scene, cause, b),
                         initial=initial, island_ok=False)
        return y
    old = {k: int(model.phase[k]) for k in ik.rows}
    phases = {}
    for k in cand:
        ph = model.phase[k]
        r = ik.rows[k]
        if ph == OPEN or ph == STICK:
            phases[k] = initial_phase(r, tol)
        elif ph == SLIP and np.any(model.dref[k]):
            sp = float(np.linalg.norm(r.vt))
            phases[k] = (SLIP, r.vt / sp) if sp > tol.v else initial_phase(r, tol)
        else:
            phases[k] = (int(ph), None)
    prefer_open = []
    if cause and cause[0] in ("lift", "bblift"):
        prefer_open = [cause[1]]
    # a body pair closes only when it must carry force (touching side by side with no
    # force it stays open: no zero-force contact to lift off at once)
    prefer_open += [k for k in cand if k >= nc and model.phase[k] == OPEN]
    # so does a plane contact open before the event (a zero-force floor contact of a ball
    # touching the floor without gravity: closed here, it lifts off at once at the next
    # segment, and the island's other floor contact closes at that lift: "too many events")
    prefer_open += [k for k in cand if k < nc and model.phase[k] == OPEN]
    if cause and cause[0] in ("cone", "bbcone"):
        # the sticking force reached its cone: start that contact slipping opposite to it
        k = cause[1]
        cur = next((island_of(model, b) for b in isl if island_of(model, b)), None)
        if cur is not None:
            _, s0 = island_solve(model, cur, y)
            if k in s0.tau:
                t_ = s0.tau[k]
                r = ik.rows[k]
                Ft = r.t1 * t_[1] + r.t2 * t_[2]
                nf = float(np.linalg.norm(Ft))
                if nf > 0 and t_[0] > tol.force * s0.scale:
                    phases[k] = (SLIP, -Ft / nf)
    rest = None
    if cause and cause[0] in ("slipstop", "bbslipstop"):
        k = cause[1]
        sp = float(np.linalg.norm(ik.rows[k].vt))
        if sp > 100 * tol.v:
            model.dref[k] = ik.rows[k].vt / sp
            return y
        law_k = ik.rows[k].law
        if (SLOW_STOP_FROM_REST and k in phases and sp <= model.v_dir
                and not (law_k.frictionless or law_k.mu_s == 0.0)):
            # the slip's direction turned across its held d at a speed below v_dir, where
            # the friction is held along d (not -v_t/|v_t|): a slip there can circle at a
            # constant tiny speed, its friction at 90 deg to v_t, re-aimed every few ns for
            # ever (a run of the pair-impact property: 5e-8 m/s, an event every ~50 ns).
            # Coulomb's answer at ~0 speed is the mode from rest: stick if the cone holds
            # the contact, else the search's slip opposite to the sticking force
            phases[k] = (STICK, None)
            rest = k
    if cause and cause[0] == "jam":
        # dynamic jamming (engine.simulate: the integration cannot step past a frictional
        # slip whose normal compliance, the island's other closed contacts held, fell to 0,
        # its normal force growing without bound on the way): the jam ends in an impact
        # without collision (Or & Rimon 2012), the inelastic Coulomb impulse of a
        # tangential impact from the last integrated state; None of it: the stop stands
        y2 = island_tangential_impact(model, ik, cand, y, t, res, cause[2], isl)
        if y2 is None:
            y2 = jam_impact(model, ik, cand, y, t, res, cause[2], isl, cause[1])
        if y2 is None:
            raise cause[2]
        return island_event(model, law, y2, t, res, ("tangential", -1), bodies, initial,
                            event_at)
    at_start = initial or cause is None or cause[0] in ("touch", "bbtouch", "tangential")
    try:
        # a run's start with every candidate at rest: the all-sticking mode when it holds
        # with margin (static friction holds while it can), else the search from it with
        # the contacts that limit it slipping together, before the general search
        first, tried = None, initial and len(_at_rest(model, ik, cand)) == len(cand)
        if tried:
            first = _from_rest(model, ik, cand, phases)
        new, sol = first or find_island_mode(model, ik, cand, phases, prefer_open)
    except SimulationError as err:
        # the search found no mode, but at rest the all-sticking one may hold: the
        # active-set path closes the body pairs one at a time (prefer_open), and a block
        # on a block on an incline held by one or two pairs only slips and cycles
        rest_alt = None
        if at_start and err.status == "no consistent mode" and not tried:
            rest_alt = _from_rest(model, ik, cand, phases)
        if rest_alt is None:
            y2 = _jam(model, ik, cand, y, t, res, err, isl, cause)
            if initial:
                model._isl_initial -= set(isl)      # let the island's start be resolved again
            return island_event(model, law, y2, t, res, ("tangential", -1), bodies, initial,
                                event_at)
        new, sol = rest_alt
    if at_start:
        new, sol = _prefer_rest(model, ik, cand, new, sol)
    # contacts that start sticking (or slip again from rest): start them at rest
    zero = [k for k in ik.rows if k in new and new[k][0] == STICK and old[k] != STICK
            and ik.rows[k].law.mu_s > 0.0
            and 0.0 < float(np.linalg.norm(ik.rows[k].vt)) <= model.v_dir]
    if rest is not None and new.get(rest, (OPEN, None))[0] == SLIP:
        zero.append(rest)
    if zero:
        y = _zero_slip(model, ik, zero, {k: ph for k, (ph, _) in new.items() if ph != OPEN}, y)
    for k in ik.rows:
        ph, e = new.get(k, (OPEN, None))
        model.phase[k] = ph
        model.dref[k] = 0.0 if e is None else e
        if ph == SLIP and e is None and ik.rows[k].law.mu_k > 0:
            sp = float(np.linalg.norm(ik.rows[k].vt))
            if sp > 0:
                model.dref[k] = ik.rows[k].vt / sp
    for k in ik.rows:
        a, n = old[k], int(model.phase[k])
        if a == n and not initial:
            continue
        name, body, surf = event_names(scene, k)
        info = {"tau": sol.tau[k].tolist()} if n != OPEN and k in sol.tau else {}
        if n != OPEN:
            info["island"] = [scene.bodies[b].name for b in isl]
        kinds = switch_kinds(a, n, initial, ik.rows[k].law.mu_k)
        gid = bbs[k - nc].group if k >= nc else None
        if gid is not None and a != OPEN and n == OPEN:
            # a split capsule pair's sub-pair opening as another of the pair closes: the
            # same contact moving to the feature that owns it now (its force passes on)
            to = [bbs[j - nc].name for j in ik.rows if j >= nc and bbs[j - nc].group == gid
                  and old[j] == OPEN and model.phase[j] != OPEN]
            if to:
                info, kinds = {"to": to}, ["hand-over"]
        for kind in kinds:
            res.events.append(ContactEvent(t, kind, name, body, surf, info))
    return y


def bb_history(scene, segs):
    """(tau (N, nbb, 3) N, phase (N, nbb) str) of the body pairs over the stored samples."""
    from .engine import _Model
    bbs = _bbs(scene)
    nc = len(scene.pairs)
    m = _Model(scene, None)
    taus, phs = [], []
    for t, Y, phase, dref, dense, *_ in segs:   # (issue 11 adds the torque phases)
        m.phase, m.dref = phase, dref
        for yi in Y:
            tau = np.zeros((len(bbs), 3))
            for p in bbs:
                k = nc + p.index
                if phase[k] != OPEN:
                    _, sol = island_solve(m, island_of(m, p.a), yi)
                    tau[p.index] = sol.tau[k]
            taus.append(tau)
            phs.append([PHASE_NAMES[int(phase[nc + p.index])] for p in bbs])
    n = len(taus)
    return (np.array(taus, float).reshape(n, len(bbs), 3),
            np.array(phs, dtype=object).reshape(n, len(bbs)))
