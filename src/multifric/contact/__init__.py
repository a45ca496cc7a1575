"""Scenes of many bodies and contacts (issue 9): planes of any pose, composite bodies,
several contacts per body, lift-off, flight and impacts.

A general path *beside* the paper's specialised engine (issue 9, point 8):
the paper's three scenes keep their Sec. VI reductions and compiled kernel;
this package handles what they cannot - fixed planes of any pose, bodies
made of spheres, ellipsoids and capsules, several contacts per body opening
and closing, redundant contacts, impacts.

>>> import multifric as mf
>>> sc = mf.contact.scenes.build("incline-sphere", alpha=10.0)
>>> res = mf.contact.simulate(sc, 0.5)
>>> res.status, [e.kind for e in res.events]
('completed', ['stick'])
"""

from .body import CompositeBody
from .bodycontact import add_body_contact
from .engine import energy, simulate
from .friction import Coulomb, Regularised, frictionless, RollingSpin  # noqa: F401  (RollingSpin: issue 11)
from .geometry import (CapsulePart, ConvexPart, EllipsoidPart, Plane, SpherePart,  # noqa: F401
                       TorusPart)  # (TorusPart: issue 11)
from .impact import ImpactLaw, InelasticCoulomb
from .result import ContactEvent, ContactResult
from .system import Tolerances
from .world import ContactScene
from . import scenes  # noqa: E402

__all__ = ["CompositeBody", "add_body_contact", "simulate", "energy", "Coulomb", "Regularised", "frictionless",
           "CapsulePart", "ConvexPart", "EllipsoidPart", "Plane", "SpherePart", "ImpactLaw",
           "InelasticCoulomb", "ContactEvent", "ContactResult", "Tolerances", "ContactScene",
           "scenes"]
