"""Pluggable impact laws (issue 10): one file per law, a registry, a law per contact pair.

=============  ==============================  =========================================
spec           class                           law
=============  ==============================  =========================================
``inelastic``  :class:`~..impact.InelasticCoulomb`  perfectly inelastic, Coulomb impulse
                                               (issue 9's law, unchanged numbers)
``newton:E``   :class:`NewtonCoulomb`           restitution e_n = E, Stronge's energetic
                                               coefficient with incremental Coulomb impulse
``superball:E,T`` :class:`Superball`            Garwin's e_n = E and e_t = T
=============  ==============================  =========================================

``newton:0`` is the inelastic law (it delegates to :class:`InelasticCoulomb`,
so its numbers are today's).  A law is set for a whole scene
(``simulate(..., impact_law=...)`` or ``scene.impact_law``) or per contact
pair (:func:`set_impact`); with several candidate contacts of different laws
in one impact of one body, the law of the fastest-approaching contact
resolves it.  Body pairs carry their own law (``add_body_contact(...,
impact=...)``, ``set_impact(..., body=A, other=B)``); an impact of an island
(body pairs and the plane contacts of its bodies) applies each contact's own
law, with friction (:mod:`.pairs`).

Why Stronge's energetic coefficient: Newton's kinematic coefficient
(``v_n+ = -e v_n-``) and Poisson's impulse ratio both can *create* energy
when friction couples tangential and normal motion (an eccentric body
sliding and sticking during the impact; Kane's paradox), whereas the
energetic coefficient fixes the normal work of restitution to ``-e_n^2``
times that of compression, so the normal force never does net positive work
and Coulomb friction only dissipates: no combination of masses, offsets,
e_n, mu and approach velocity can gain energy (the Hypothesis property of
tests/properties/test_impact_properties.py checks it).  For a sphere (no
normal-tangential coupling) all three coefficients coincide.
"""

from __future__ import annotations

from ...errors import ParameterError
from ..impact import ImpactLaw, InelasticCoulomb
from .newton import NewtonCoulomb
from .superball import Superball

__all__ = ["IMPACT_LAWS", "make", "set_impact", "law_of_scene", "PerPair", "NewtonCoulomb",
           "Superball", "InelasticCoulomb"]

IMPACT_LAWS = {
    "inelastic": (lambda: InelasticCoulomb(), 0, "perfectly inelastic, Coulomb friction impulse"),
    "newton": (NewtonCoulomb, 1, "newton:E_N - restitution e_n (Stronge, energetic), Coulomb"),
    "superball": (Superball, 2, "superball:E_N,E_T - Garwin's normal and tangential restitution"),
}


def make(spec) -> ImpactLaw:
    """An impact law from a spec ``"newton:0.5"``, ``"superball:1,1"``, ``"inelastic"``."""
    if isinstance(spec, ImpactLaw) or hasattr(spec, "resolve"):
        return spec                     # a law object (any object with ImpactLaw.resolve)
    s = str(spec).strip()
    name, _, args = s.partition(":")
    if name not in IMPACT_LAWS:
        raise ParameterError("impact law", s, f"must be one of {', '.join(IMPACT_LAWS)} "
                             "(e.g. newton:0.5, superball:1,1)")
    factory, nargs, _ = IMPACT_LAWS[name]
    vals = [a for a in args.split(",") if a.strip()] if args else []
    if len(vals) != nargs:
        raise ParameterError("impact law", s, f"{name} takes {nargs} number(s) after ':'"
                             if nargs else f"{name} takes no arguments")
    try:
        nums = [float(v) for v in vals]
    except ValueError:
        raise ParameterError("impact law", s, "coefficients must be numbers") from None
    return factory(*nums)


def set_impact(scene, law, body: str = None, feature: str = None, plane: str = None,
               other: str = None) -> int:
    """Give impact ``law`` (an ImpactLaw or a spec) to every matching pair of ``scene``.

    With ``other``: the body pairs joining bodies ``body`` and ``other``
    (:func:`..bodycontact.add_body_contact`; their friction stays the pair's
    ``law``); none joins them -> a one-line ParameterError (the pair cannot touch).
    """
    law = make(law)
    if other is not None:
        names = [b.name for b in scene.bodies]
        hit = 0
        for p in getattr(scene, "body_pairs", ()):
            if {names[p.a], names[p.b]} == {body, other}:
                p.impact = law
                p.e_n = float(getattr(law, "e_n", 0.0))
                hit += 1
        if not hit:
            raise ParameterError("impact pair", f"{body}~{other}", "no body pair joins them "
                                 "(an impact law on a pair that cannot touch); body pairs: "
                                 + (", ".join(p.name for p in getattr(scene, "body_pairs", ()))
                                    or "none"))
        return hit
    laws = scene.__dict__.setdefault("impact_laws", {})
    hit = 0
    for p in scene.pairs:
        if ((body is None or scene.bodies[p.body].name == body)
                and (feature is None or p.feature.name == feature)
                and (plane is None or p.plane.name == plane)):
            laws[p.name] = law
            hit += 1
    if not hit:
        # name what was given (body='nosuch'), not a pattern of Nones ('nosuch/None@None')
        given = {k: v for k, v in (("body", body), ("feature", feature), ("plane", plane))
                 if v is not None}
        name = "/".join(given) if given else "impact pair"
        value = tuple(given.values()) if len(given) > 1 else next(iter(given.values()), None)
        raise ParameterError(name, value,
                             "matches no contact pair (an impact law on a pair that cannot "
                             "touch); pairs: " + ", ".join(p.name for p in scene.pairs))
    return hit


class PerPair(ImpactLaw):
    """Dispatch to the law of the fastest-approaching candidate contact."""

    name = "per-pair"

    def __init__(self, laws: dict, default: ImpactLaw):
        self.laws, self.default = laws, default
        self.info = {}

    def resolve(self, scene, b, bk, cks, cand, tol):
        k = min(cand, key=lambda k: float(cks[k].n @ cks[k].vc))
        law = self.laws.get(scene.pairs[k].name, self.default)
        out = law.resolve(scene, b, bk, cks, cand, tol)
        self.info = getattr(law, "info", {})
        return out


def law_of_scene(scene) -> ImpactLaw:
    """The impact law a scene asks for: per-pair laws, ``scene.impact_law``, or inelastic."""
    default = getattr(scene, "impact_law", None) or InelasticCoulomb()
    laws = getattr(scene, "impact_laws", None)
    return PerPair(laws, default) if laws else default
