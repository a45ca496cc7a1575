"""Body-body contact (issue 10, point 4): sphere, capsule and ellipsoid pairs; impacts.

A :class:`BodyPair` joins a sphere, capsule or ellipsoid part of body A and one
of body B.  With ``c_A, c_B`` the closest points of their cores (centre,
segment or the ellipsoid itself, :func:`bb_kin`: one geometry function per pair
of kinds, ``_CORES``) the gap is ``|c_A - c_B| - (r_A + r_B)``, the
normal ``n`` points from ``c_B`` to ``c_A``, the contact points are
``c_A - r_A n`` and ``c_B + r_B n``.  The engine watches every pair's gap (event ``bbtouch``);
at a touch-down with approach speed the pair's **island** - every body
joined to it through touching body pairs, with those bodies' closed or
touching plane contacts - is solved in one impulse problem, each contact
with its own friction law and impact law (:mod:`impacts.pairs`: one contact
- the law's Stronge or Garwin impulse; several - the Poisson-Coulomb
simultaneous impact; every normal impulse >= 0, inside its cone, kinetic
energy never increases).  When no contact of the island has friction it is
the frictionless LCP of :func:`impacts.core.poisson_simultaneous`
(Poisson's ``e_n`` per contact), or, with ``mode="sequential"``, pair by
pair (the most-approaching pair first, until none approaches; frictionless).
After the jump each body's plane contacts get their new mode from the
engine's mode search (e.g. a billiard ball starts sliding).

A capsule-capsule pair is five feature sub-pairs by default (:func:`split_capsule_pair`:
each end of one on the other's capsule, and the segments' inside points), so that two
parallel capsules touching along a line are two contacts; each configuration is owned
by one sub-pair (:func:`_gate_out`), and the force passes between them at the domain
boundaries (event ``bbgate``, logged ``hand-over``).

A pair that touches without separating *closes* and carries force under
its own friction law (``law=``): persistent contact, island.py.  Sphere-ellipsoid and
ellipsoid-capsule: the compiled root search of closest.py (over the segment for a
capsule); ellipsoid-ellipsoid: the support-function separation, by Newton on the
sphere of directions (bb_kin).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, SimulationError
from ..rotation import quat_to_C
from .impacts._body import body_Winv
from .impacts.core import normal_lcp, poisson_simultaneous
from .impacts.newton import check_coefficient
from .result import ContactEvent
from .system import OPEN, BodyKin, ContactKin, cross, norm
from .world import BODY_STATES

__all__ = ["BodyPair", "add_body_contact", "bb_kin", "group_of", "pair_gap", "pair_kin"]


@dataclass
class BodyPair:
    index: int
    a: int
    b: int
    fa: object
    fb: object
    e_n: float
    name: str
    law: object = None      # friction law of the pair, in persistent contact (island.py) and
    #                         at its impacts (impacts.pairs); add_body_contact sets it
    #                         (frictionless() when none is given)
    impact: object = None   # impact law of the pair (impacts.pairs); default newton:e_n
    gate: str = None        # a capsule pair's feature sub-pair (split_capsule_pair): None -
    #                         owns every configuration it meets; "point" - B's segment end
    #                         on A's segment, owns only A's inside; "interior" - the
    #                         segments' inside points, owns only both insides (_gate_out)
    group: str = None       # the capsule pair's name, shared by its sub-pairs

    def __repr__(self):
        imp = "" if self.impact is None else f", impact={self.impact!r}"
        gate = "" if self.gate is None else f", sub-pair {self.gate!r} of {self.group!r}"
        return f"BodyPair({self.name!r}, e_n={self.e_n:g}, law={self.law!r}{imp}{gate})"


@dataclass(frozen=True)
class Shape:
    """A body part seen by a body pair: a sphere (``p`` its centre) or a capsule (segment p-q).

    Points are body-frame, relative to the mass centre, m.
    """

    kind: str
    p: np.ndarray
    q: np.ndarray
    radius: float
    name: str
    axes: np.ndarray = None     # ellipsoid: semi-axes (m) along the columns of R (body frame)
    R: np.ndarray = None

    @property
    def size(self) -> float:
        """A length of the part (m): radius, or the largest semi-axis."""
        return self.radius if self.axes is None else float(np.max(self.axes))


def _world(scene, b, sh, y):
    o = BODY_STATES * b
    C = quat_to_C(y[o + 3:o + 7])
    x = y[o:o + 3]
    return x, x + C @ sh.p, x + C @ sh.q, C


# A segment parameter's *branch* (``lock``): ``("end", 0.0)`` / ``("end", 1.0)`` - the
# closest point is that end of the segment (a sphere there); ``("free", s)`` - it is
# inside, at ``s`` (the line's own closest point, continued past the ends).  The gap of
# a capsule is C^1 but not C^2 across an end (cylinder -> end cap): a difference quotient
# of the contact velocity straddling it (island.bb_row's bias) is wrong by O(1), so the
# bias is differenced with the branch of its base state held.
def _branch(s):
    return ("end", s) if s == 0.0 or s == 1.0 else ("free", s)


def _on_segment(P, A, B, lock=None):
    """Parameter ``s`` of P's closest point on segment AB (its branch held if ``lock``)."""
    d = B - A
    dd = float(d @ d)
    if dd == 0.0:
        return 0.0
    if lock is not None and lock[0] == "end":
        return lock[1]
    s = float((P - A) @ d) / dd
    return s if lock is not None else min(1.0, max(0.0, s))


def _segment_params(P1, Q1, P2, Q2, lock=None):
    """Parameters ``(s, t)`` of the closest points of segments P1Q1 and P2Q2 (Ericson,
    Real-Time Collision Detection 5.1.9), or, with ``lock = (branch_s, branch_t)``, of the
    same branch continued (an end held, a free parameter the lines' own minimiser)."""
    d1, d2, r = Q1 - P1, Q2 - P2, P1 - P2
    a, e, f = float(d1 @ d1), float(d2 @ d2), float(d2 @ r)
    c = float(d1 @ r)
    if lock is not None:
        (ks, s), (kt, t) = lock
        fs, ft = ks == "free" and a > 0.0, kt == "free" and e > 0.0
        b = float(d1 @ d2)
        if fs and ft:
            den = a * e - b * b
            if den > 1e-14 * a * e:
                s = (b * f - c * e) / den
                return s, (b * s + f) / e
            ft = False
        if fs:
            return (b * t - c) / a, t
        if ft:
            return s, (b * s + f) / e
        return s, t
    if a == 0.0 and e == 0.0:
        return 0.0, 0.0
    if a == 0.0:
        return 0.0, min(1.0, max(0.0, f / e))
    if e == 0.0:
        return min(1.0, max(0.0, -c / a)), 0.0
    b = float(d1 @ d2)
    den = a * e - b * b
    s = min(1.0, max(0.0, (b * f - c * e) / den)) if den > 1e-14 * a * e else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t, s = 0.0, min(1.0, max(0.0, -c / a))
    elif t > 1.0:
        t, s = 1.0, min(1.0, max(0.0, (b - c) / a))
    return s, t


# ------------------------------------------------------------------ pair geometry
# Every part is a convex *core* swollen by its radius: a sphere is a point + r, a capsule a
# segment + r, an ellipsoid itself + 0.  A core function takes the world parts of A and B,
# (shape, P, Q, C) with P, Q the core's world points and C the body's world rotation, and
# returns (signed core distance m, unit normal n (3,) B -> A, core point of A, core point
# of B (world, m), branch); bb_kin subtracts the radii.  ``branch`` is None for a smooth
# pair, else a tuple of the branches of its segment parameters (_branch); a core called
# with ``lock=branch`` continues that branch (island.bb_row's bias).  _CORES maps an ordered pair of kinds to its
# function; the swapped order is handled once, in bb_kin, by flipping n and the points.

def _core_point_point(A, B, lock=None):
    """Sphere-sphere: the centres."""
    ca, cb = A[1], B[1]
    d = ca - cb
    dist = norm(d)
    return dist, d / dist, ca, cb, None


def _core_point_segment(A, B, lock=None):
    """Sphere-capsule: the centre's closest point on the capsule's segment."""
    s = _on_segment(A[1], B[1], B[2], None if lock is None else lock[0])
    ca, cb = A[1], B[1] + s * (B[2] - B[1])
    d = ca - cb
    dist = norm(d)
    return dist, d / dist, ca, cb, (_branch(s),)


def _core_segment_segment(A, B, lock=None):
    """Capsule-capsule: the closest points of the two segments."""
    s, t = _segment_params(A[1], A[2], B[1], B[2], lock)
    ca, cb = A[1] + s * (A[2] - A[1]), B[1] + t * (B[2] - B[1])
    d = ca - cb
    dist = norm(d)
    return dist, d / dist, ca, cb, (_branch(s), _branch(t))


def _core_ellipsoid_point(A, B, lock=None):
    """Ellipsoid-sphere: the sphere centre's closest point on the ellipsoid, by the compiled
    root search of closest.py; the distance is signed (< 0 with the centre inside)."""
    from .closest import ellipsoid_closest
    se, ce, Ce = A[0], A[1], A[3] @ A[0].R
    cs = B[1]
    x, lam, _ = ellipsoid_closest(Ce.T @ (cs - ce), se.axes)
    xw = ce + Ce @ x
    ne = Ce @ (x / se.axes**2)
    ne /= np.linalg.norm(ne)                 # outward normal at the closest point
    dist = float(ne @ (cs - xw))
    return dist, -ne, xw, cs, None


def _ellipsoid_M(W):
    """World ``M = C R diag(a^2) R^T C^T`` (m^2) of an ellipsoid part: ``h(n) = sqrt(n' M n)``."""
    Ce = W[3] @ W[0].R
    return (Ce * W[0].axes**2) @ Ce.T


#: Newton steps (rad) below which one more step ends the search (quadratic convergence:
#: the next step is ~1e-16 rad, the round-off of the tangential gradient)
_NEWTON_LAST = 1e-8


def _support_max(d, MA, MB, n):
    """Maximise ``f(n) = n.d - h_A(n) - h_B(n)`` over unit ``n`` by Newton on the sphere.

    ``h(n) = sqrt(n' M n)`` (``M`` None: a point, ``h = 0``); ``d`` (3,) m, ``n`` (3,) the
    start.  Returns ``(f m, n (3,), H (2, 2) m, T (3, 2))``: the maximum, its direction,
    the Riemannian Hessian ``-T'(H_A + H_B)T - f I`` in the tangent basis ``T`` at ``n``
    (``H_M = (M - M n n' M / h^2) / h``, the Hessian of ``h``).  Steps are capped at
    0.5 rad and halved until ``f`` does not decrease (beyond round-off), and where the
    Hessian is not negative definite (far from the maximum with ``f < 0``) the ``- f I``
    term is dropped: an ascent direction either way.  A start that fails in 100 steps is
    retried from the direction of ``d``.  Compiled
    (closest.py ``_support_newton``, numba ``cache=True``).
    """
    from .closest import _support_newton
    args = (d, MA, MA if MB is None else MB, MB is not None)
    f, n, H, T, steps = _support_newton(*args, np.ascontiguousarray(n, dtype=float),
                                        _NEWTON_LAST)
    if steps < 0:                   # a warm start far off (deep overlap): the centre line
        f, n, H, T, steps = _support_newton(*args, _unit_or_x(d), _NEWTON_LAST)
    if steps < 0:
        raise SimulationError("body contact", "the support-function Newton search did not "
                              "converge in 100 steps")
    return f, n, H, T


def _unit_or_x(v):
    nv = float(np.linalg.norm(v))
    return v / nv if nv > 0.0 else np.array([1.0, 0.0, 0.0])


def _core_ellipsoid_ellipsoid(A, B, lock=None):
    """Ellipsoid-ellipsoid: the support-function separation (see bb_kin), from the centre line."""
    MA, MB = _ellipsoid_M(A), _ellipsoid_M(B)
    d = A[1] - B[1]
    f, n, _, _ = _support_max(d, MA, MB, _unit_or_x(d))
    mA, mB = MA @ n, MB @ n
    return (f, n, A[1] - mA / math.sqrt(float(n @ mA)), B[1] + mB / math.sqrt(float(n @ mB)),
            None)


def _core_ellipsoid_segment(A, B, lock=None):
    """Ellipsoid-capsule: ``min over s in [0, 1]`` of the signed distance ``D(s)`` from the
    segment point ``c(s) = P + s e`` to the ellipsoid (the root search of closest.py, exact
    inside and outside).

    ``D`` is convex in ``s`` (the signed distance to a convex set is convex), with
    ``D'(s) = n_e.e`` (``n_e`` the outward normal at the closest point): a minimum at an
    end (``D'(0) >= 0`` or ``D'(1) <= 0``), else the root of ``D'`` by the Illinois
    regula falsi inside its sign bracket, to the resolution of ``s`` (~20 root searches).
    ``lock=(("free", s0),)``: the root of ``D'`` on the whole line, bracketed from ``s0``
    (the branch continued past an end); ``(("end", s),)``: that end.
    (The support-function search of :func:`_support_max` over ``s`` was faster but, with
    the segment deep inside the ellipsoid, where the maximum over directions is not
    concave, could end on a wrong local maximum.)
    """
    from .closest import ellipsoid_closest
    se, cA, Ce = A[0], A[1], A[3] @ A[0].R
    P, e = B[1], B[2] - B[1]

    def at(s):
        c = P + s * e
        x, lam, _ = ellipsoid_closest(Ce.T @ (c - cA), se.axes)
        xw = cA + Ce @ x
        ne = Ce @ (x / se.axes**2)
        ne /= np.linalg.norm(ne)
        return float(ne @ (c - xw)), ne, xw, c, float(ne @ e)

    if float(e @ e) == 0.0:
        r, s = at(0.0), 0.0
    elif lock is not None:
        kind, s = lock[0]
        if kind == "end":
            r = at(s)
        else:
            a, b = s - 1e-3, s + 1e-3
            ra, rb = at(a), at(b)
            for _ in range(60):         # D' is non-decreasing: widen to a sign bracket
                if ra[4] <= 0.0 <= rb[4]:
                    break
                if ra[4] > 0.0:
                    a, ra = a - 4.0 * (b - a), at(a - 4.0 * (b - a))
                else:
                    b, rb = b + 4.0 * (b - a), at(b + 4.0 * (b - a))
            else:
                raise SimulationError("body contact", "no root of the ellipsoid-capsule "
                                      "distance's slope near its branch")
            r, s = _illinois(at, a, ra, b, rb)
    else:
        r, s = at(0.0), 0.0
        if r[4] < 0.0:
            r1 = at(1.0)
            if r1[4] <= 0.0:
                r, s = r1, 1.0
            else:
                r, s = _illinois(at, 0.0, r, 1.0, r1)
    D, ne, xw, c, _ = r
    return D, -ne, xw, c, (_branch(s),)


def _illinois(at, a, ra, b, rb):
    """``(at(s), s)`` at the root of the slope ``at(s)[4]`` inside ``[a, b]`` (Illinois
    regula falsi; ``ra``, ``rb`` = ``at(a)``, ``at(b)``, slopes of opposite signs), to the
    resolution of ``s``."""
    ga, gb, side, s, r = ra[4], rb[4], 0, math.nan, ra
    for _ in range(200):
        s2 = (a * gb - b * ga) / (gb - ga)
        if not a < s2 < b:
            s2 = 0.5 * (a + b)
        if s2 == s:
            break
        s = s2
        r = at(s)
        if r[4] == 0.0:
            break
        if r[4] > 0.0:
            b, gb = s, r[4]
            if side == 1:
                ga *= 0.5
            side = 1
        else:
            a, ga = s, r[4]
            if side == -1:
                gb *= 0.5
            side = -1
        if b - a <= 2e-16 * max(1.0, abs(a)):
            break
    else:
        raise SimulationError("body contact", "the ellipsoid-capsule search did not "
                              "converge in 200 steps")
    return r, s


_CORES = {
    ("sphere", "sphere"): _core_point_point,
    ("sphere", "capsule"): _core_point_segment,
    ("capsule", "capsule"): _core_segment_segment,
    ("ellipsoid", "sphere"): _core_ellipsoid_point,
    ("ellipsoid", "ellipsoid"): _core_ellipsoid_ellipsoid,
    ("ellipsoid", "capsule"): _core_ellipsoid_segment,
}


def bb_kin(scene, pair: BodyPair, y):
    """(gap m, n (3,) B -> A, lever r_A (3,), lever r_B (3,)) of a body pair at state y.

    Each part is a convex core swollen by its radius (sphere: centre + r; capsule:
    segment + r; ellipsoid: itself + 0).  The pair's core function (``_CORES``, one per
    unordered pair of kinds; the swapped order flips ``n`` and the points) gives the
    cores' signed distance ``d``, ``n`` and their closest points ``c_A, c_B``; the gap is
    ``d - r_A - r_B``, the contact points ``c_A - r_A n`` and ``c_B + r_B n``, the levers
    those minus the mass centres.

    Closed forms: sphere-sphere (centres), sphere-capsule (the sphere centre's closest
    point on the capsule's segment), capsule-capsule (closest points of the two
    segments).  Sphere-ellipsoid: the centre's closest point on the ellipsoid (the
    compiled root search of closest.py).

    Ellipsoid-ellipsoid: the support-function separation of two convex sets (Boyd &
    Vandenberghe, *Convex Optimization*, 2004, sec. 8.2, the dual of the distance
    problem; for overlapping sets the same maximum is minus the penetration depth,
    Cameron & Culley, ICRA 1986)::

        d = max over |n| = 1 of  n.(c_A - c_B) - h_A(-n) - h_B(n),

    ``h`` the support function about the part's centre: ``h(n) = sqrt(n' M n)``,
    ``M = R diag(a^2) R'`` for an ellipsoid (world axes R, semi-axes a).  The maximiser
    is the normal ``n`` (B -> A) and the support points
    ``c_A - M_A n / h_A(n)``, ``c_B + M_B n / h_B(n)`` are the closest points; the
    objective is smooth and, for separated or nearly touching parts, has a negative
    definite Hessian on the sphere and a unique maximum, so Newton on the sphere of directions
    (:func:`_support_max`, started on the centre line) converges quadratically: it
    stops one step after a step below 1e-8 rad, i.e. at the round-off (~1e-16).

    Ellipsoid-capsule: the minimum over the segment's points of their signed distance
    to the ellipsoid (closest.py's root search; convex in the segment parameter,
    :func:`_core_ellipsoid_segment`).
    """
    return bb_kin_branch(scene, pair, y)[:4]


def bb_kin_branch(scene, pair: BodyPair, y, lock=None):
    """:func:`bb_kin` and the branch of the pair's closest points: ``(gap, n, r_A, r_B,
    branch)``.  ``branch`` is None for a smooth pair (no capsule), else the branches of the
    capsule segments' parameters (an end or inside); with ``lock=branch`` (from another
    state) the same branch is continued, a C^2 function of the state where the plain gap
    is only C^1 (a capsule's cylinder meeting its end cap).  Used by island.bb_row."""
    sa, sb = pair.fa, pair.fb
    xa, Pa, Qa, Ca = _world(scene, pair.a, sa, y)
    xb, Pb, Qb, Cb = _world(scene, pair.b, sb, y)
    core = _CORES.get((sa.kind, sb.kind))
    if core is not None:
        dist, n, ca, cb, branch = core((sa, Pa, Qa, Ca), (sb, Pb, Qb, Cb), lock)
    else:
        dist, n, cb, ca, branch = _CORES[(sb.kind, sa.kind)]((sb, Pb, Qb, Cb),
                                                             (sa, Pa, Qa, Ca), lock)
        n = -n
    gap = dist - sa.radius - sb.radius
    if pair.gate is not None:           # a feature sub-pair: its gap grows outside its domain
        gap += _gate_out(pair, Pa, Qa, Pb, Qb)
    return gap, n, ca - sa.radius * n - xa, cb + sb.radius * n - xb, branch


#: m: what a gated sub-pair outside its domain adds to its gap in :func:`touch_gap` - more
#: than ``Tolerances.gap`` (1e-9 m), so it is never a candidate of a mode search there
GATE_OFF = 1e-8

#: the squared sine of the angle below which two segments count as parallel (1e-5 rad):
#: their lines' closest points run off to infinity, and no interior crossing exists
PARALLEL_SIN2 = 1e-10


def _out(s):
    """How far the parameter ``s`` lies outside [0, 1] (0 inside)."""
    return max(0.0, -s, s - 1.0)


def gate_params(pair, Pa, Qa, Pb, Qb):
    """The parameters that decide a gated sub-pair's domain (each inside [0, 1] there), with
    the segment lengths (m) they scale by, or None when the segments are parallel (the
    interior sub-pair then has no domain).

    ``"point"``: the projection ``s`` of B's end (``Pb``) on A's line; ``"interior"``: the
    parameters ``(s, t)`` of the closest points of the two lines (Ericson 5.1.8)."""
    d1 = Qa - Pa
    a = float(d1 @ d1)
    if pair.gate == "point":
        return ((float((Pb - Pa) @ d1) / a, math.sqrt(a)),)
    d2, r = Qb - Pb, Pa - Pb
    e, b = float(d2 @ d2), float(d1 @ d2)
    c, f = float(d1 @ r), float(d2 @ r)
    den = a * e - b * b
    if den <= PARALLEL_SIN2 * a * e:
        return None
    sl = (b * f - c * e) / den
    return (sl, math.sqrt(a)), ((b * sl + f) / e, math.sqrt(e))


def segments_sin2(Pa, Qa, Pb, Qb) -> float:
    """The squared sine of the angle between two segments (the interior sub-pair has a
    domain only above ``PARALLEL_SIN2``)."""
    d1, d2 = Qa - Pa, Qb - Pb
    a, e, b = float(d1 @ d1), float(d2 @ d2), float(d1 @ d2)
    return (a * e - b * b) / (a * e)


def _gate_out(pair, Pa, Qa, Pb, Qb):
    """How far (m) a gated sub-pair's feature lies outside its domain: 0 inside.

    A capsule pair split into features (:func:`split_capsule_pair`) has one sub-pair per
    kind of closest-point pair; each configuration is *owned* by one of them, the others
    being outside their domains: ``"point"`` (B's end on A's segment) owns only A's inside
    (an end of A against an end of B belongs to A's end sub-pair), ``"interior"`` only
    both insides.  Outside, the sub-pair's gap grows by this distance (continuous, for
    the touch event) and :func:`touch_gap` adds ``GATE_OFF``."""
    par = gate_params(pair, Pa, Qa, Pb, Qb)
    if par is None:
        return math.sqrt(float((Qa - Pa) @ (Qa - Pa))) + math.sqrt(float((Qb - Pb) @ (Qb - Pb)))
    return sum(L * _out(s) for s, L in par)


def gate_out(scene, pair: BodyPair, y) -> float:
    """:func:`_gate_out` of a pair at state ``y`` (m; 0 for a pair that is not gated)."""
    if pair.gate is None:
        return 0.0
    _, Pa, Qa, _ = _world(scene, pair.a, pair.fa, y)
    _, Pb, Qb, _ = _world(scene, pair.b, pair.fb, y)
    return _gate_out(pair, Pa, Qa, Pb, Qb)


def touch_gap(scene, pair: BodyPair, y, gap=None) -> float:
    """The gap that decides whether a pair touches (candidates of impacts and mode
    searches, islands), m: :func:`bb_kin`'s (``gap`` when the caller has it), plus
    ``GATE_OFF`` for a gated sub-pair outside its domain."""
    g = bb_kin(scene, pair, y)[0] if gap is None else gap
    return g + GATE_OFF if gate_out(scene, pair, y) > 0.0 else g


def group_of(scene, pair) -> list:
    """The body pairs of one contact between two parts: a split capsule pair's five
    sub-pairs (by the pair, a sub-pair or the capsule pair's name), else ``[pair]``."""
    name = pair if isinstance(pair, str) else (pair.group or pair.name)
    out = [p for p in scene.body_pairs if (p.group or p.name) == name]
    if not out:
        raise ParameterError("body pair", name, "is not a body pair of the scene "
                             f"({', '.join(sorted({p.group or p.name for p in scene.body_pairs}))})")
    return out


def pair_kin(scene, pair, y):
    """:func:`bb_kin` of the parts of a body pair: ``(gap m, n, r_A, r_B)`` of the pair, or
    of a split capsule pair's sub-pair with the least gap (the one that owns the
    configuration; the others' gaps are larger outside their domains)."""
    return min((bb_kin(scene, p, y) for p in group_of(scene, pair)), key=lambda k: k[0])


def pair_gap(scene, pair, y) -> float:
    """The gap of the parts of a body pair (m): ``pair_kin(...)[0]``."""
    return pair_kin(scene, pair, y)[0]


def bb_event_gap(scene, pair: BodyPair, y, n0):
    """The gap, continued as ``-distance`` once the cores have passed each other (m).

    ``n0`` is the pair's normal at the segment start.  A plain gap turns
    positive again when one body passes through the other within a single
    integration step (nothing limits a free flight's step), so the event
    would be missed; past the plane through B's core normal to ``n0`` the
    function is ``-(gap + r_A + r_B) < 0``.  A glancing miss that crosses that
    plane gives one event with a positive gap, which the impact ignores.
    """
    gap, n = bb_kin(scene, pair, y)[:2]
    if float(n @ n0) > 0.0:
        return gap
    return -(gap + pair.fa.size + pair.fb.size)


def _feature(scene, body, part):
    from .geometry import CapsulePart, EllipsoidPart, SpherePart
    names = [b.name for b in scene.bodies]
    if body not in names:
        raise ParameterError("body", body, f"no such body; bodies: {', '.join(names)}")
    bi = names.index(body)
    bd = scene.bodies[bi]
    parts = [p for p in bd.parts if part is None or p.name == part]
    if len(parts) != 1 or not isinstance(parts[0], (SpherePart, CapsulePart, EllipsoidPart)):
        kinds = ", ".join(f"{p.name} ({type(p).__name__})" for p in bd.parts)
        raise ParameterError(f"body {body!r} part", part,
                             "must name one sphere, capsule or ellipsoid part of the body "
                             f"(its parts: {kinds})")
    pt = parts[0]
    if isinstance(pt, EllipsoidPart):
        c = pt.centre - bd.com
        return bi, Shape("ellipsoid", c, c, 0.0, pt.name, pt.axes.copy(), pt.R.copy())
    if isinstance(pt, SpherePart):
        c = pt.centre - bd.com
        return bi, Shape("sphere", c, c, pt.radius, pt.name)
    return bi, Shape("capsule", pt.a - bd.com, pt.b - bd.com, pt.radius, pt.name)


#: capsule-capsule pairs are split into feature sub-pairs by default (split_capsule_pair)
SPLIT_CAPSULES = True

#: the sub-pairs of a split capsule pair: (suffix, A's shape, B's shape, gate); "a0" is A's
#: segment end ``a`` (a sphere of A's radius there) on B's capsule, "b0" B's end ``a`` on
#: A's capsule, "ab" the two segments' inside points
_SPLIT = (("a0", "pa", "B", None), ("a1", "qa", "B", None),
          ("b0", "A", "pb", "point"), ("b1", "A", "qb", "point"), ("ab", "A", "B", "interior"))


def split_capsule_pair(a, fa, b, fb, name):
    """The five feature sub-pairs of a capsule pair, as ``(suffix, shape A, shape B, gate)``.

    Two segments' closest points are an end of one against the other segment, or an inside
    point of each (crossing segments).  A capsule pair is one contact at those points: for
    two parallel capsules touching along a line (a short capsule lying along a longer one)
    that is one point at a segment end, and the body supported there tips, rocks to the
    other end and back (a run of 2 ms took 14,768 RHS).  Split, each kind of closest-point
    pair is its own contact: A's two ends on B's capsule (spheres of A's radius on B), B's
    two ends on A's capsule, and the inside points; a line contact is then two contacts, at
    the ends of the overlap, each with its own force and friction.  Every configuration
    belongs to one sub-pair (:func:`_gate_out`); at the boundary of a domain two
    sub-pairs have the same closest points, and the force passes from one to the other
    (``bbgate``, island._gate_events)."""
    ends = {"pa": fa.p, "qa": fa.q, "pb": fb.p, "qb": fb.q}
    out = []
    for suf, sa, sb, gate in _SPLIT:
        A = fa if sa == "A" else Shape("sphere", ends[sa], ends[sa], fa.radius,
                                       f"{fa.name}.{suf}")
        B = fb if sb == "B" else Shape("sphere", ends[sb], ends[sb], fb.radius,
                                       f"{fb.name}.{suf}")
        out.append((suf, A, B, gate))
    return out


def add_body_contact(scene, body_a: str, body_b: str, part_a: str = None, part_b: str = None,
                     e_n: float = 1.0, law=None, impact=None, split: bool = None) -> BodyPair:
    """Let a sphere, capsule or ellipsoid part of ``body_a`` touch one of ``body_b``.

    Every pair of those kinds can touch (:func:`bb_kin`: closed forms for sphere and
    capsule pairs, a root search for sphere-ellipsoid and (along the segment)
    ellipsoid-capsule, the support-function Newton search for ellipsoid-ellipsoid).

    Parameters
    ----------
    e_n : float
        Restitution of the pair's impacts, in [0, 1] (the law ``newton:e_n``,
        with ``v_rest`` = island.V_REST).
    law : contact.Coulomb | contact.Regularised, optional
        Friction of the pair, in persistent contact (touching without
        separating: island.py) and in its impacts (impacts/pairs.py); default
        frictionless.
    impact : ImpactLaw or spec, optional
        The pair's impact law (``"newton:0.5"``, ``"superball:1,0.5"``,
        ``"inelastic"``); overrides ``e_n``.
    split : bool, optional
        Capsule-capsule pairs only (ignored for other kinds): the pair as five feature sub-pairs
        (:func:`split_capsule_pair`: a line contact between parallel capsules is then
        two contacts), named ``<pair>:a0``, ``:a1``, ``:b0``, ``:b1``, ``:ab`` in
        ``scene.body_pairs`` and the results; default ``SPLIT_CAPSULES`` (True).
        The first sub-pair is returned.

    Raises ParameterError (one line) for unknown bodies or parts, ``e_n`` outside
    [0, 1], the same body twice, a law that is not a friction law, or bodies
    that start overlapping (naming both and the depth).
    """
    from .friction import Coulomb, Regularised, frictionless
    if law is None:
        law = frictionless()
    elif not isinstance(law, (Coulomb, Regularised)):
        raise ParameterError("body pair law", law, "must be a contact.Coulomb or "
                             "contact.Regularised")
    if body_a == body_b:
        raise ParameterError("body pair", (body_a, body_b), "must join two different bodies")
    a, fa = _feature(scene, body_a, part_a)
    b, fb = _feature(scene, body_b, part_b)
    if (fa.kind, fb.kind) not in _CORES and (fb.kind, fa.kind) not in _CORES:
        raise ParameterError("body pair", f"{body_a}/{fa.name}~{body_b}/{fb.name}",
                             f"cannot touch: no contact geometry for {fa.kind}-{fb.kind} "
                             f"({', '.join('-'.join(k) for k in _CORES)})")
    from .impacts import NewtonCoulomb, make
    from .island import V_REST
    e = check_coefficient("e_n", e_n)
    il = NewtonCoulomb(e, V_REST) if impact is None else make(impact)
    e = float(getattr(il, "e_n", 0.0))
    pairs = scene.__dict__.setdefault("body_pairs", [])
    name = f"{body_a}/{fa.name}~{body_b}/{fb.name}"
    same = {f"{body_a}/{fa.name}~{body_b}/{fb.name}", f"{body_b}/{fb.name}~{body_a}/{fa.name}"}
    if any((p.group or p.name) in same for p in pairs):
        raise ParameterError("body pair", name, "is declared already (each pair once)")
    if split is None:
        split = SPLIT_CAPSULES
    if (split and fa.kind == fb.kind == "capsule" and float(np.ptp(fa.q - fa.p)) > 0.0
            and float(np.ptp(fb.q - fb.p)) > 0.0):
        new = [BodyPair(len(pairs) + i, a, b, A, B, e, f"{name}:{suf}", law, il, gate, name)
               for i, (suf, A, B, gate) in enumerate(split_capsule_pair(a, fa, b, fb, name))]
    else:
        new = [BodyPair(len(pairs), a, b, fa, fb, e, name, law, il)]
    y0 = scene.initial_state()
    gap = min(bb_kin(scene, p, y0)[0] for p in new)
    if gap < -1e-12:
        raise ParameterError("body pair", name, f"bodies {body_a!r} and {body_b!r} start "
                             f"overlapping by depth {-gap:.6g} m")
    pairs.extend(new)
    return new[0]


def _rows(scene, y, model, island, bbs, tol, law=None):
    """Normal rows (m, 6 nb_island) of the island's body pairs and plane contacts, with e
    (each contact's impact law's e_n: impacts.pairs)."""
    from .impacts.pairs import coefficients, pair_law, plane_law
    col = {b: i for i, b in enumerate(island)}
    rows, es, names = [], [], []
    for p in bbs:
        gap, n, ra, rb = bb_kin(scene, p, y)
        g = np.zeros(6 * len(island))
        ia, ib = 6 * col[p.a], 6 * col[p.b]
        g[ia:ia + 3], g[ia + 3:ia + 6] = n, cross(ra, n)
        g[ib:ib + 3], g[ib + 3:ib + 6] = -n, -cross(rb, n)
        rows.append(g)
        es.append(coefficients(pair_law(model, p))[0])
        names.append(("bb", p))
    for b in island:
        bk = BodyKin(scene, b, y)
        for k in model.body_pairs[b]:
            ck = ContactKin(scene.pairs[k], bk)
            if model.phase[k] != OPEN or ck.gap <= tol.gap:
                g = np.zeros(6 * len(island))
                i = 6 * col[b]
                g[i:i + 3], g[i + 3:i + 6] = ck.n, cross(ck.r, ck.n)
                rows.append(g)
                es.append(coefficients(plane_law(model, law, k))[0] if law is not None else 0.0)
                names.append(("plane", k))
    return np.array(rows), np.array(es), names


def bb_impact(model, law, y, t, res, k0, event_at, mode="simultaneous"):
    """Resolve a body-pair touch-down at (t, y); returns the new state."""
    scene, tol = model.scene, model.tol
    pairs = scene.body_pairs
    if touch_gap(scene, pairs[k0], y) > tol.gap:
        return y                             # a glancing miss (bb_event_gap): re-armed
    touching = [p for p in pairs if touch_gap(scene, p, y) <= tol.gap]
    island, bbs, grow = {pairs[k0].a, pairs[k0].b}, [pairs[k0]], True
    while grow:
        grow = False
        for p in touching:
            if p not in bbs and (p.a in island or p.b in island):
                bbs.append(p)
                island |= {p.a, p.b}
                grow = True
    island = sorted(island)
    G, es, names = _rows(scene, y, model, island, bbs, tol, law)
    u = np.concatenate([y[BODY_STATES * b + 7:BODY_STATES * b + 10] for b in island for _ in (0,)])
    U, Wi = [], np.zeros((6 * len(island), 6 * len(island)))
    for i, b in enumerate(island):
        bk = BodyKin(scene, b, y)
        U.append(bk.u)
        Wi[6 * i:6 * i + 6, 6 * i:6 * i + 6] = body_Winv(bk)
    u = np.concatenate(U)
    vn = G @ u
    nbb = len(bbs)
    from .island import V_REST, island_event
    if vn[:nbb].min() >= -tol.v:
        # a graze: nothing approaches; the island's mode search closes the pair if the
        # bodies accelerate into each other (persistent contact, island.py)
        return island_event(model, law, y, t, res, bodies=island, event_at=event_at)
    nc = len(scene.pairs)
    keys = [nc + p.index if kind == "bb" else p for kind, p in names]
    from .island import rest_collapse
    slow = -float(vn.min()) < V_REST            # a rest-speed impact (Zeno guard)
    if mode == "sequential" and _frictional(model, keys):
        # issue 10: pair by pair, each with its friction and impact law
        y = sequential_frictional_impact(model, law, y, t, res, island, keys)
        if slow:
            y = rest_collapse(model, y, t, res, island)
        return island_event(model, law, y, t, res, bodies=island, event_at=event_at)
    if mode == "simultaneous" and _frictional(model, keys):
        # issue 10: each contact with its friction and impact law (impacts/pairs.py)
        y = frictional_island_impact(model, law, y, t, res, island, keys)
        if slow:
            y = rest_collapse(model, y, t, res, island)
        return island_event(model, law, y, t, res, bodies=island, event_at=event_at)
    # Zeno guard: an impact arriving slower than V_REST is perfectly inelastic (then closes)
    if -vn[:nbb].min() < V_REST:
        es = np.zeros_like(es)
    D = G @ Wi @ G.T
    if mode == "simultaneous":
        P, passes = poisson_simultaneous(D, vn, es, tol.v)
    elif mode == "sequential":
        P = np.zeros(len(vn))
        passes = 0
        for _ in range(100 * nbb):
            w = D @ P + vn
            j = int(np.argmin(w[:nbb]))
            if w[j] >= -tol.v:
                break
            P[j] += -(1.0 + es[j]) * w[j] / D[j, j]
            passes += 1
        w = D @ P + vn
        if w.min() < -tol.v:                  # plane contacts driven in: an inelastic pass
            P = P + normal_lcp(D, w)
    else:
        raise ParameterError("mode", mode, "must be 'simultaneous' or 'sequential'")
    up = u + Wi @ G.T @ P
    y0, y = y, y.copy()
    for i, b in enumerate(island):
        o = BODY_STATES * b
        bk = BodyKin(scene, b, y)
        y[o + 7:o + 10] = up[6 * i:6 * i + 3]
        y[o + 10:o + 13] = bk.R.T @ up[6 * i + 3:6 * i + 6]
    dE = _impact_loss(scene, y0, y, "body-body impact")
    y[-1] += dE
    if slow:
        y = rest_collapse(model, y, t, res, island)
    plane_imp = {scene.pairs[nm[1]].name: float(P[i]) for i, nm in enumerate(names)
                 if nm[0] == "plane" and P[i] > 0}
    for i, (kind, p) in enumerate(names[:nbb]):
        if P[i] <= 0:
            continue
        res.events.append(ContactEvent(
            t, "impact", p.name, scene.bodies[p.a].name, scene.bodies[p.b].name,
            {"approach_speed": -float(vn[i]), "impulse": [float(P[i]), 0.0, 0.0],
             "energy_lost": dE, "law": f"{mode} poisson e_n={es[i]:g} (frictionless)",
             "island": [scene.bodies[b].name for b in island], "passes": passes,
             "plane_impulses": plane_imp}))
    return island_event(model, law, y, t, res, bodies=island, event_at=event_at)


def _impact_loss(scene, y0, y1, what: str) -> float:
    """Kinetic energy lost by an impact from state ``y0`` to ``y1``, J (>= 0).

    Only speeds change at an impact, so the loss is T(y0) - T(y1); a gain above
    round-off (1e-10 of T(y0): the impulse solves and the velocity update are
    ~1e-15 relative) is a bug in an impact law and raises.  (The potential energy
    is left out: with its arbitrary datum it would widen the check with height.)
    """
    from .engine import kinetic_energy
    T0 = kinetic_energy(scene, y0)
    dT = T0 - kinetic_energy(scene, y1)
    if dT < -1e-10 * T0:
        raise SimulationError("impact", f"{what} created energy {-dT:.3g} J")
    return dT


def _frictional(model, keys) -> bool:
    """Can a friction impulse act at any of the contacts ``keys`` (plane k, body pair nc + j)?"""
    from .impacts.pairs import frictional
    nc = len(model.scene.pairs)
    return frictional(model.scene.body_pairs[k - nc].law if k >= nc else model.scene.pairs[k].law
                      for k in keys)


def _set_speeds(y, ik, up):
    y = y.copy()
    for i, b in enumerate(ik.bodies):
        o = BODY_STATES * b
        y[o + 7:o + 10] = up[6 * i:6 * i + 3]
        y[o + 10:o + 13] = ik.bk[b].R.T @ up[6 * i + 3:6 * i + 6]
    return y


def frictional_island_impact(model, law, y, t, res, island, keys):
    """The island's touching contacts ``keys`` in one frictional impulse problem.

    Each contact with its own friction law and impact law
    (:func:`impacts.pairs.island_impact`: one contact - the law's own
    Stronge / Garwin impulse; several - the Poisson-Coulomb simultaneous
    impact).  Returns the new state; logs ``impact`` events whose
    ``impulse`` is (normal, t1, t2) in N s; the energy lost goes to E_diss.
    """
    from .impacts.pairs import island_impact, pair_law, plane_law
    from .island import V_REST, IslandKin, event_names
    scene, tol = model.scene, model.tol
    nc = len(scene.pairs)
    ik = IslandKin(model, island, y, set(keys))
    laws = {k: pair_law(model, scene.body_pairs[k - nc]) if k >= nc else plane_law(model, law, k)
            for k in ik.rows}
    vn = {k: float(r.n @ r.vc) for k, r in ik.rows.items()}
    kmin = min(vn, key=vn.get)
    zeno = V_REST if kmin >= nc else float(getattr(laws[kmin], "v_rest", 0.0))
    up, P, info = island_impact(model, ik, laws, zeno)
    y0, y = y, _set_speeds(y, ik, up)
    dE = _impact_loss(scene, y0, y, "island impact")
    y[-1] += dE
    for k in sorted(P):
        Pk = P[k]
        if Pk[0] <= 0 or vn[k] >= -tol.v:
            continue
        nm, bd, sf = event_names(scene, k)
        spec = getattr(laws[k], "spec", getattr(laws[k], "name", "?"))
        fr = scene.body_pairs[k - nc].law if k >= nc else scene.pairs[k].law
        res.events.append(ContactEvent(
            t, "impact" if -vn[k] > tol.v_impact else "touch-down", nm, bd, sf,
            {"approach_speed": -vn[k], "impulse": [float(x) for x in Pk],
             "energy_lost": dE, "law": f"{spec}, mu_s={fr.mu_s:g} mu_k={fr.mu_k:g} "
                                       f"({info['law']})",
             "island": [scene.bodies[b].name for b in island],
             "impulses": {event_names(scene, j)[0]: [float(x) for x in P[j]] for j in sorted(P)},
             **{kk: ({event_names(scene, j)[0]: m for j, m in v.items()}
                     if kk == "restitution" else v)
                for kk, v in info.items() if kk != "law"}}))
    return y


def sequential_frictional_impact(model, law, y, t, res, island, keys):
    """``bb_mode = "sequential"`` with friction: one body pair at a time.

    The most approaching body pair among ``keys`` takes its own law's single-contact
    impulse on its 3 x 3 compliance ``K = B^T J W^-1 J^T B`` (Stronge / Garwin,
    :func:`frictional_island_impact` with that pair alone), until no pair approaches;
    plane contacts then driven in take one simultaneous frictional impact of the
    touching contacts (and the pair wave repeats, at most ``100 n`` pair impacts).
    Each step never gains energy and stays in its cone, so the sequence does not.
    Returns the new state.
    """
    from .island import IslandKin
    nc = len(model.scene.pairs)
    tol = model.tol
    bb = [k for k in keys if k >= nc]
    for _ in range(100 * max(len(bb), 1)):
        ik = IslandKin(model, island, y, set(keys))
        vn = {k: float(r.n @ r.vc) for k, r in ik.rows.items()}
        kb = min(bb, key=lambda k: vn[k]) if bb else None
        if kb is not None and vn[kb] < -tol.v:
            y = frictional_island_impact(model, law, y, t, res, island, [kb])
            continue
        if min(vn.values()) < -tol.v:        # a plane contact driven in by the wave
            y = frictional_island_impact(model, law, y, t, res, island, list(keys))
            continue
        return y
    raise SimulationError("impact", f"island {island}: sequential impacts did not end "
                          f"in {100 * max(len(bb), 1)} pair impacts")


def bb_impact_island(model, y, t, res, island, keys, law=None):
    """Simultaneous impact of an island's touching contacts (island.py).

    ``keys``: plane pairs ``k`` and body pairs ``nc + j`` that are closed or
    touching.  With friction at any of them: :func:`frictional_island_impact`.
    Else the frictionless Poisson LCP: restitution ``e_n`` of each contact's
    impact law (a body pair's, a plane pair's from ``law``), all 0 when the
    fastest approach is below V_REST.  Returns the new state; logs ``impact`` events.
    """
    from .impacts.pairs import coefficients, pair_law, plane_law
    from .island import V_REST, IslandKin, event_names
    scene, tol = model.scene, model.tol
    nc = len(scene.pairs)
    if _frictional(model, keys):
        return frictional_island_impact(model, law, y, t, res, island, keys)
    ik = IslandKin(model, island, y, set(keys))
    ks = sorted(ik.rows)
    G = np.array([ik.rows[k].n @ ik.rows[k].J for k in ks])
    vn = G @ ik.u
    es = np.array([coefficients(pair_law(model, scene.body_pairs[k - nc]))[0] if k >= nc
                   else (coefficients(plane_law(model, law, k))[0] if law is not None else 0.0)
                   for k in ks])
    if -vn.min() < V_REST:               # Zeno guard (see bb_impact)
        es = np.zeros_like(es)
    D = G @ ik.Winv @ G.T
    P, passes = poisson_simultaneous(D, vn, es, tol.v)
    up = ik.u + ik.Winv @ G.T @ P
    y0, y = y, _set_speeds(y, ik, up)
    dE = _impact_loss(scene, y0, y, "island impact")
    y[-1] += dE
    for i, k in enumerate(ks):
        if P[i] <= 0 or vn[i] >= -tol.v:
            continue
        nm, bd, sf = event_names(scene, k)
        res.events.append(ContactEvent(
            t, "impact" if -vn[i] > tol.v_impact else "touch-down", nm, bd, sf,
            {"approach_speed": -float(vn[i]), "impulse": [float(P[i]), 0.0, 0.0],
             "energy_lost": dE, "law": f"island poisson e={es[i]:g} (frictionless)",
             "island": [scene.bodies[b].name for b in island], "passes": passes}))
    return y
