"""multifric: rigid bodies on rough planes under Coulomb friction.

An implementation of Mitiguy & Banerjee, "Efficient Simulation of Motions
Involving Coulomb Friction" (J. Guidance, Control, and Dynamics, 1999):
the unified friction formulation (eq. 3/28), the continuous friction law
(eq. 5) and the two-phase switching logic (Fig. 4), with the classical
three-phase Kane-Levinson law for comparison.

>>> import multifric as mf
>>> scene = mf.scenes.build("sphere", eps_v=1e-5)
>>> res = mf.simulate(scene, t_end=1.0)
>>> res.status
'completed'
"""

from . import bodies, laws
from .errors import MultifricError, ParameterError, SimulationError
from .integrator import METHODS, simulate
from .kinematics import rolling_velocity
from .result import Event, Result
from .scene import Scene
from . import scenes  # noqa: E402  (needs the above)

__version__ = "0.1.0"

__all__ = [
    "bodies", "laws", "scenes", "Scene", "simulate", "Result", "Event", "METHODS",
    "rolling_velocity", "MultifricError", "ParameterError", "SimulationError",
    "sweep", "latin_hypercube",
]


def __getattr__(name):
    # lazy: only a sweep imports dask, pandas, pyarrow and tqdm (multifric.sweep)
    if name in ("sweep", "latin_hypercube"):
        import importlib
        mod = importlib.import_module(".sweep", __name__)  # callable: mf.sweep(...)
        return mod if name == "sweep" else mod.latin_hypercube
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
