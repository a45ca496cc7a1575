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

__all__ = ["Body", "Ellipsoid", "Sphere", "Torus", "REGISTRY"]
