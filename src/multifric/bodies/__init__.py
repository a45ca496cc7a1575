"""Bodies: the abstract :class:`Body` and its implementations.

To add a body, write one file with a :class:`Body` subclass and pass its
instances to :meth:`multifric.Scene.add`; nothing needs registering.
:data:`REGISTRY` only names the built-in bodies (the engine, the scenes and
the CLI do not read it).
"""

from .base import Body
from .ellipsoid import Ellipsoid
from .sphere import Sphere

#: name -> built-in Body subclass (a name table; not an extension point)
REGISTRY = {"ellipsoid": Ellipsoid, "sphere": Sphere}

__all__ = ["Body", "Ellipsoid", "Sphere", "REGISTRY"]
