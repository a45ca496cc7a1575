"""One body against fixed planes: the contact-frame Jacobians and the shared resolve logic."""

from __future__ import annotations

import copy

import numpy as np

from ..impact import InelasticCoulomb
from ..system import SLIP, STICK, cross, jac
from .core import (delta_T, inelastic_passes, restitution_friction, restitution_scale,
                   stronge)

__all__ = ["contact_G", "body_Winv", "resolve_body"]


def contact_G(ck) -> np.ndarray:
    """(3, 6): contact velocity on (n, t1, t2) from the body's (v, omega), world."""
    return ck.B.T @ jac(ck.r)


def body_Winv(bk) -> np.ndarray:
    """(6, 6) inverse mass matrix diag(E/M, I_w^-1) in world measure numbers."""
    Wi = np.zeros((6, 6))
    Wi[:3, :3] = np.eye(3) / bk.M
    Wi[3:, 3:] = bk.Iwinv
    return Wi


def with_u(bk, cks, u):
    """Copies of the body and contact kinematics at generalised speeds ``u`` (6,)."""
    b2 = copy.copy(bk)
    b2.u = np.array(u, float)
    b2.v = b2.u[:3]
    b2.w = b2.u[3:]
    b2.wB = bk.R.T @ b2.w
    out = {}
    for k, ck in cks.items():
        c2 = copy.copy(ck)
        c2.vc = b2.v + cross(b2.w, ck.r)
        c2.vt = c2.vc - ck.n * (ck.n @ c2.vc)
        out[k] = c2
    return b2, out


def _ke(bk, u):
    return 0.5 * bk.M * float(u[:3] @ u[:3]) + 0.5 * float(u[3:] @ np.linalg.solve(bk.Iwinv, u[3:]))


def resolve_body(law, scene, b, bk, cks, cand, tol, single):
    """Shared ``ImpactLaw.resolve`` of the restitution laws (see ``impacts/__init__``).

    ``single(K, v_minus, pair) -> (P, info)`` is the law's one-contact impulse.
    Sets ``law.info`` = {k: extra event info}.
    """
    approach = {k: float(cks[k].n @ cks[k].vc) for k in cand}
    vmax = -min(approach.values())
    law.info = {}
    e_n = law.e_n
    if vmax < law.v_rest or law.is_inelastic:
        # Zeno guard: below v_rest the contact closes (perfectly inelastic)
        u, ph, imp = InelasticCoulomb().resolve(scene, b, bk, cks, cand, tol)
        for k in imp:
            law.info[k] = {"law": law.spec, "closes": bool(vmax < law.v_rest and not law.is_inelastic),
                           "v_rest": law.v_rest}
        return u, ph, imp
    Wi = body_Winv(bk)

    def one_contact(k):
        G = contact_G(cks[k])
        K = G @ Wi @ G.T
        v = G @ bk.u
        pl = scene.pairs[k].law
        P, inf = single(K, v, pl)
        u = bk.u + Wi @ G.T @ P
        ph = STICK if inf.get("through") in ("stick", "grip", "slip-stick") else SLIP
        law.info[k] = {"law": law.spec, "through_detail": inf.get("through"),
                       "energy_check_J": delta_T(P, v, G @ u)}
        return u, {k: (ph, None)}, {k: P}
    if len(cand) == 1:
        return one_contact(cand[0])
    hitting = [k for k in cand if approach[k] < -tol.v]
    if len(hitting) == 1:
        # one contact strikes while the others only touch (a ball rolling on the floor into
        # a wall): the law's own one-contact impulse if it drives no touching contact in.
        # The simultaneous branch below would scale the friction impulse by 1 + e_n too
        # (a tangential restitution no law states: twice the Stronge impulse at e_n = 1)
        u1, ph1, imp1 = one_contact(hitting[0])
        _, c1 = with_u(bk, cks, u1)
        if all(float(c1[j].n @ c1[j].vc) >= -tol.v for j in cand if j != hitting[0]):
            return u1, ph1, imp1
        law.info = {}
    # several candidates of one body: compression = the inelastic Coulomb impact,
    # restitution = e_n times its normal impulses (Poisson; more where a contact would be
    # driven in) with their own Coulomb friction (core.restitution_friction), then
    # inelastic passes if needed
    u_c, ph, imp_c = InelasticCoulomb().resolve(scene, b, bk, cks, cand, tol)
    T0, Tc = _ke(bk, bk.u), _ke(bk, u_c)
    keys = list(imp_c)
    G = {k: contact_G(cks[k]) for k in keys}
    Rr, r_modes, sweeps = restitution_friction(
        [G[k] for k in keys], Wi, u_c, [e_n * float(imp_c[k][0]) for k in keys],
        [scene.pairs[k].law.mu_s for k in keys], [scene.pairs[k].law.mu_k for k in keys])
    Rr, r_modes = dict(zip(keys, Rr)), dict(zip(keys, r_modes))
    du = Wi @ sum((G[k].T @ Rr[k] for k in keys), np.zeros(6))
    # T(u_c + s du) <= T0: quadratic in s, take the largest s in [0, 1]
    bq = float(u_c[:3] @ du[:3]) * bk.M + float(u_c[3:] @ np.linalg.solve(bk.Iwinv, du[3:]))
    s = restitution_scale(T0, Tc, _ke(bk, du), bq)
    u = u_c + s * du
    imp = {k: imp_c[k] + s * Rr[k] for k in keys}

    def approaching(uu):
        _, c2 = with_u(bk, cks, uu)
        return min(float(c2[k].n @ c2[k].vc) for k in cand) < -tol.v

    def resolve(uu):
        b2, c2 = with_u(bk, cks, uu)
        uu, _, imp2 = InelasticCoulomb().resolve(scene, b, b2, c2, cand, tol)
        for k, P in imp2.items():
            imp[k] = imp.get(k, 0.0) + P
        return uu
    # a contact still approaching after 10 passes is left to the engine's next touch event
    u, passes, _ = inelastic_passes(u, approaching, resolve, 10)
    for k in imp:
        law.info[k] = {"law": law.spec, "simultaneous": len(imp), "restitution_scale": s,
                       "passes": passes, "restitution": r_modes.get(k, "none"),
                       "restitution_sweeps": sweeps}
    return u, ph, imp


def single_stronge(e_n):
    def f(K, v, pl):
        return stronge(K, v, e_n, pl.mu_s, pl.mu_k)
    return f
