"""Frictional impacts of an island: body pairs and plane contacts in one impulse problem.

Issue 10, point 4 ("each pair with its friction and impact law").  At a
body-pair touch-down, or an impact inside an island (:mod:`..island`), every
contact touching at the instant - the body pairs and the plane contacts of
the island's bodies - takes its impulse ``P_c`` (N s, on ``(n, t1, t2)``,
acting on body A of a body pair and ``-P_c`` on B) from one problem in the
island's generalised speeds ``u`` (``6 m``, world ``(v, omega)`` per body):

    v_c = J_c u   (relative velocity of the two contact points, 3 rows),
    u+ = u- + W^-1 sum_c J_c^T B_c P_c,      D = G W^-1 G^T (Delassus).

Each contact uses its own friction law (a body pair's ``law=``, a plane
pair's law) and its own impact law (a body pair's ``impact=`` or ``e_n``; a
plane contact's scene law; ``simulate(impact_law=...)`` / ``--impact`` sets
every contact's).

**One contact** (the island touches at one point only, e.g. two free balls):
the law's own single-contact impulse on the pair's 3 x 3 compliance
``K = B^T J W^-1 J^T B`` - exactly the plane contacts' laws:

* ``newton:E`` - Stronge's incremental impulse with the energetic
  coefficient (:func:`.core.stronge`): slides (``dP_t/dp = -mu_k v_t/|v_t|``),
  sticks (``v_t = 0`` while ``|K_tt^-1 K_tn| <= mu_s``) or slides again; the
  normal work of restitution is ``-e_n^2`` times that of compression;
* ``superball:E,T`` - Garwin's ``v+ = (-e_n v_n-, -e_t v_t-)`` when
  admissible (``P_n >= 0``, ``|P_t| <= mu_s P_n``, no energy gained), else
  Stronge's sliding impact (:func:`.core.garwin`);
* ``inelastic`` - Stronge with ``e_n = 0``.

**Several contacts** (a ball hitting a ball that rests on the floor; a row
of balls): the Poisson-Coulomb simultaneous impact of the stool
(:func:`._body.resolve_body`), on the island's rows:

1. compression: the perfectly inelastic Coulomb impact of all candidates
   (:func:`..island.island_impulse`: open / stick / slip with friction
   opposite to the *post-impact* slip, the velocity-level mode search);
2. restitution: each contact adds ``e_n,c`` times its compression's normal
   impulse (Poisson), more only where it would be driven in (``w_n >= 0``
   after, complementary to the excess), with a friction impulse of its own by
   Coulomb's law with that normal impulse, against the slip *after* the
   restitution (:func:`.core.restitution_friction`: stick, or slide on the
   ``mu_k`` circle; a ball driven into a corner slides along each wall while
   the other pushes it off); a contact that stuck through compression and whose law has
   ``e_t`` adds ``e_n,c`` times its normal and ``e_t`` times its tangential
   compression impulse instead (Garwin's grip), reduced where the total would
   leave the ``mu_s`` cone; the whole restitution impulse is scaled by the
   largest ``s`` in [0, 1] that does not raise the kinetic energy above its
   pre-impact value;
3. inelastic passes (step 1 again) while any contact still approaches.

Why it cannot gain energy: step 1's change is ``-1/2 P D P + P . v+`` with
``v_n+ P_n = 0`` and ``P_t . v_t+ <= 0`` (Coulomb friction opposes the
post-impact slip), so ``<= 0``; step 2 is bounded by ``T(u-)`` by
construction; every step-3 pass is a step 1.  Every impulse is a sum of
cone members, so ``P_n >= 0`` and ``|P_t| <= mu_s P_n`` hold for the total
(the cone is convex).  With no friction anywhere this is
:func:`.core.poisson_simultaneous` (the frictionless LCP of the cradle,
which is what runs then, so those numbers are today's).
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import SimulationError
from ..impact import InelasticCoulomb
from .core import (delta_T, inelastic_passes, restitution_friction, restitution_scale,
                   stronge)

__all__ = ["pair_law", "plane_law", "coefficients", "frictional", "island_impact"]


def _resolve_law(law, scene, k):
    """The impact law the engine's ``law`` gives plane pair ``k`` (PerPair dispatch)."""
    laws = getattr(law, "laws", None)
    if laws is not None and hasattr(law, "default"):
        return laws.get(scene.pairs[k].name, law.default)
    return law


def pair_law(model, p):
    """The impact law of body pair ``p``: ``simulate(impact_law=...)`` if given, else its own."""
    over = getattr(model, "impact_override", None)
    if over is not None:
        return over
    return p.impact


def plane_law(model, law, k):
    return _resolve_law(law, model.scene, k)


def coefficients(il):
    """(e_n, e_t or None, v_rest m/s) of an impact law (inelastic: 0, None, 0)."""
    if isinstance(il, InelasticCoulomb) or not hasattr(il, "e_n"):
        return 0.0, None, 0.0
    return float(il.e_n), (float(il.e_t) if hasattr(il, "e_t") else None), float(il.v_rest)


def frictional(friction_laws) -> bool:
    """Can a contact with one of these friction laws carry a friction impulse?"""
    return any(not (fl.mu_s == 0.0 and fl.mu_k == 0.0) for fl in friction_laws)


def _single(il, K, v, fl):
    if hasattr(il, "single") and not getattr(il, "is_inelastic", False):
        return il.single(K, v, fl)
    return stronge(K, v, 0.0, fl.mu_s, fl.mu_k)


def _ke(ik, u):
    T = 0.0
    for b, i in ik.col.items():
        bk = ik.bk[b]
        uu = u[6 * i:6 * i + 6]
        T += 0.5 * bk.M * float(uu[:3] @ uu[:3]) + 0.5 * float(uu[3:] @ bk.Iw @ uu[3:])
    return T


def _cross_W(ik, u1, u2):
    """``u1^T W u2`` (J) with ``W = diag(M E, I_w)`` per body."""
    c = 0.0
    for b, i in ik.col.items():
        bk = ik.bk[b]
        a, d = u1[6 * i:6 * i + 6], u2[6 * i:6 * i + 6]
        c += bk.M * float(a[:3] @ d[:3]) + float(a[3:] @ bk.Iw @ d[3:])
    return c


def island_impact(model, ik, laws, zeno_v):
    """Impulses of the island's touching contacts ``ik.rows`` (see the module doc).

    Parameters
    ----------
    ik : island.IslandKin
        The island at the impact instant (rows: the candidate contacts).
    laws : dict key -> ImpactLaw
    zeno_v : float
        m/s: the fastest approach below it makes the impact perfectly inelastic.

    Returns
    -------
    u_plus : ndarray (6 m,)
    P : dict key -> ndarray (3,) (n, t1, t2), N s
    info : dict ``{"law": ..., "passes": ..., "restitution_scale": ...}``
    """
    from ..island import island_impulse
    keys = sorted(ik.rows)
    u0 = ik.u
    vn = {k: float(ik.rows[k].n @ (ik.rows[k].J @ u0)) for k in keys}
    inelastic = -min(vn.values()) < zeno_v
    coef = {k: (coefficients(laws[k]) if not inelastic else (0.0, None, 0.0)) for k in keys}
    def one_contact(k):
        r = ik.rows[k]
        G = r.B.T @ r.J
        K = G @ ik.Winv @ G.T
        v = G @ u0
        il = laws[k] if not inelastic else InelasticCoulomb()
        P, inf = _single(il, K, v, r.law)
        up = u0 + ik.Winv @ G.T @ P
        return up, {k: P}, {"law": "single " + getattr(il, "spec", il.name),
                            "through_detail": inf.get("through"),
                            "energy_check_J": delta_T(P, v, G @ up)}
    if len(keys) == 1:
        return one_contact(keys[0])
    hitting = [k for k in keys if vn[k] < -model.tol.v]
    if len(hitting) == 1:
        # one contact strikes while the others only touch (a cut shot on the cloth): its
        # law's one-contact impulse if it drives no touching contact in, as for one body
        # (impacts/_body.py): the Poisson branch below scales the friction impulse by
        # 1 + e_n too, a tangential restitution no law states
        up, P1, inf1 = one_contact(hitting[0])
        if all(float(ik.rows[k].n @ (ik.rows[k].J @ up)) >= -model.tol.v
               for k in keys if k != hitting[0]):
            return up, {**{k: np.zeros(3) for k in keys}, **P1}, inf1
    G = {k: ik.rows[k].B.T @ ik.rows[k].J for k in keys}
    # 1. compression: the inelastic Coulomb impact of every candidate
    u_c, Pc = island_impulse(model, ik, u0, keys)
    T0, Tc = _ke(ik, u0), _ke(ik, u_c)
    # 2. restitution: e_n times the normal impulses with their own friction
    fixed = {}
    for i, k in enumerate(keys):
        P = Pc.get(k, np.zeros(3))
        e_n, e_t, _ = coef[k]
        pt = float(math.hypot(P[1], P[2]))
        w_c = G[k] @ u_c
        stuck = pt > 0.0 and float(math.hypot(w_c[1], w_c[2])) <= model.tol.v
        if e_t is not None and stuck:
            f = e_t
            mu = ik.rows[k].law.mu_s
            if math.isfinite(mu) and (1.0 + f) * pt > mu * (1.0 + e_n) * P[0]:
                f = mu * (1.0 + e_n) * P[0] / pt - 1.0      # >= e_n: on the cone
            fixed[i] = np.array([e_n * P[0], f * P[1], f * P[2]])
    Rm, r_modes, sweeps = restitution_friction(
        [G[k] for k in keys], ik.Winv, u_c,
        [coef[k][0] * float(Pc.get(k, np.zeros(3))[0]) for k in keys],
        [ik.rows[k].law.mu_s for k in keys], [ik.rows[k].law.mu_k for k in keys], fixed)
    R = {k: Rm[i] for i, k in enumerate(keys) if np.any(Rm[i])}
    s = 1.0
    up = u_c
    if R:
        du = ik.Winv @ sum((G[k].T @ R[k] for k in R), np.zeros_like(u0))
        s = restitution_scale(T0, Tc, _ke(ik, du), _cross_W(ik, u_c, du))  # u_c^T W du
        up = u_c + s * du
    P = {k: Pc.get(k, np.zeros(3)) + s * R.get(k, np.zeros(3)) for k in keys}

    # 3. inelastic passes while a contact approaches
    def approaching(uu):
        return min(float(ik.rows[k].n @ (ik.rows[k].J @ uu)) for k in keys) < -model.tol.v

    def resolve(uu):
        uu, P2 = island_impulse(model, ik, uu, keys)
        for k, p2 in P2.items():
            P[k] = P[k] + p2
        return uu
    up, passes, settled = inelastic_passes(up, approaching, resolve, 20)
    if not settled:
        raise SimulationError("impact", f"island {ik.bodies}: contacts still approach after "
                              f"{passes - 1} inelastic passes")
    return up, P, {"law": "simultaneous poisson-coulomb", "passes": passes,
                   "restitution_scale": s, "restitution_sweeps": sweeps,
                   "restitution": dict(zip(keys, r_modes))}
