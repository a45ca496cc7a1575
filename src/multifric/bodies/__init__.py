"""Bodies: the abstract :class:`Body` and its implementations.

To add a body, write one file with a :class:`Body` subclass and add it to
:data:`REGISTRY`.
"""

from .base import Body
from .ellipsoid import Ellipsoid
from .sphere import Sphere

#: name -> Body subclass
REGISTRY = {"ellipsoid": Ellipsoid, "sphere": Sphere}

__all__ = ["Body", "Ellipsoid", "Sphere", "REGISTRY"]
