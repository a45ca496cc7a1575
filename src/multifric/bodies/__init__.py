"""Bodies: the abstract :class:`Body` and its implementations.

To add a body, write one file (in this package or your own) with a
:class:`Body` subclass that gives its contact point as a ``contact_formula``
(see :mod:`multifric.plugin`) and pass its instances to
:meth:`multifric.Scene.add`; nothing needs registering.  :data:`REGISTRY`
only names the built-in bodies (the engine and the CLI do not read it).
"""

from .base import Body
from .ellipsoid import Ellipsoid
from .sphere import Sphere
from .torus import Torus

#: name -> built-in Body subclass (a name table; not an extension point)
REGISTRY = {"ellipsoid": Ellipsoid, "sphere": Sphere, "torus": Torus}

#: the contact engine's geometry (issue 9), reachable here too; loaded on first use
#: (multifric.contact imports scipy.integrate)
_CONTACT = {"Plane": "geometry", "SpherePart": "geometry", "EllipsoidPart": "geometry",
            "CapsulePart": "geometry", "CompositeBody": "body"}


def __getattr__(name):
    if name in _CONTACT:
        import importlib
        return getattr(importlib.import_module(f"..contact.{_CONTACT[name]}", __name__), name)
    raise AttributeError(f"module 'multifric.bodies' has no attribute {name!r}")


__all__ = ["Body", "Ellipsoid", "Sphere", "Torus", "REGISTRY", *_CONTACT]
