"""Impact laws: the velocity jump at a touch-down (issue 9, point 4).

An :class:`ImpactLaw` maps the pre-impact speeds of one body and its
contacts at the impact instant to post-impact speeds.  The one law here,
:class:`InelasticCoulomb`, is perfectly inelastic with a Coulomb friction
impulse: with impulses ``Lambda_k`` at the candidate contacts,

    u+ = u- + W^-1 sum_k J_k^T Lambda_k,
    v_n,k+ >= 0,  Lambda_n,k >= 0,  v_n,k+ Lambda_n,k = 0       (no rebound)
    either v_t,k+ = 0 and |Lambda_t,k| <= mu_s Lambda_n,k       (sticks through)
    or     Lambda_t,k = -mu_k Lambda_n,k v_t,k+/|v_t,k+|         (slides through)

solved by the same bounded mode search as the contact forces
(:func:`system.find_mode` at the velocity level, impulses in N s).  A pair
with the regularised law slides through an impact with ``mu_k`` (a
regularised law has no stick cone).  Its energy loss ``E- - E+ >= 0`` is
added to ``E_diss`` by the engine (a law that creates energy stops the run).
"""

from __future__ import annotations

import numpy as np

from . import system as _system
from .system import OPEN, SLIP, STICK, find_mode

__all__ = ["ImpactLaw", "InelasticCoulomb"]


class ImpactLaw:
    """Interface: ``resolve(...) -> (u_plus (6,), phases {k: (phase, e)}, impulses {k: (3,)})``."""

    name = "impact-law"

    def resolve(self, scene, b, bk, cks, cand, tol):
        """The velocity jump of body ``b`` at an impact.

        Parameters
        ----------
        scene : ContactScene
        b : int
            Body index.
        bk : list of int
            The body's pair indices.
        cks : dict
            Contact kinematics per pair index at the impact instant.
        cand : list of int
            Pairs closed or closing at the impact.
        tol : Tolerances

        Returns
        -------
        u_plus : ndarray (6,)
            Post-impact speeds (v in m/s, w in rad/s).
        phases : dict
            ``{k: (phase, e)}`` per candidate pair after the impact.
        impulses : dict
            ``{k: ndarray (3,)}`` impulse per pair, N s, on (n, t1, t2).
        """
        raise NotImplementedError


class InelasticCoulomb(ImpactLaw):
    """Perfectly inelastic impact with a Coulomb friction impulse (see module doc)."""

    name = "inelastic-coulomb"

    def resolve(self, scene, b, bk, cks, cand, tol):
        """See :meth:`ImpactLaw.resolve`; the mode search of the module doc."""
        phases = {}
        for k in cand:
            law = scene.pairs[k].law
            ck = cks[k]
            if law.kind == "coulomb" and law.mu_s > 0:
                phases[k] = (STICK, None)
            else:
                # a Contensou contact slides through along its generalised slip w (v_t and
                # r_c omega_n, system.IMPACT_CONTENSOU); w is v_t for any other law
                w = ck.w if _system.IMPACT_CONTENSOU else ck.vt
                sp = float(np.linalg.norm(w))
                e = w / sp if (sp > tol.v and law.mu_k > 0) else None
                phases[k] = (SLIP, e)
        phases, sol = find_mode(scene, b, bk, cks, cand, phases, tol, level="vel")
        imp = {k: sol.tau[k] for k, ph, e in sol.closed}
        return sol.udot, phases, imp
