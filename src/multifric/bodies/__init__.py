"""Bodies: the abstract :class:`Body` and its implementations.

To add a body, write one file (in this package or your own) with a
:class:`Body` subclass that gives its contact point as a ``contact_formula``
(see :mod:`multifric.plugin`); built-in ones are also listed in :data:`REGISTRY`.
"""

from .base import Body
from .ellipsoid import Ellipsoid
from .sphere import Sphere
from .torus import Torus

#: name -> Body subclass
REGISTRY = {"ellipsoid": Ellipsoid, "sphere": Sphere, "torus": Torus}

__all__ = ["Body", "Ellipsoid", "Sphere", "Torus", "REGISTRY"]
