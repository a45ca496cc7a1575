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

import os as _os

# numba formats an error message (colorama set-up included) for every failed
# overload it tries while typing, even with its default "no_color" scheme; that
# is ~5 % of the first-run compile.  Off unless the user chose otherwise, and
# only if numba is not imported yet (set before it reads its configuration).
_os.environ.setdefault("NUMBA_DISABLE_ERROR_MESSAGE_HIGHLIGHTING", "1")

from . import bodies, laws  # noqa: E402
from .errors import MultifricError, ParameterError, SimulationError  # noqa: E402
from .kinematics import rolling_velocity  # noqa: E402
from .result import Event, Result
from .scene import Scene
from . import scenes  # noqa: E402  (needs the above)

__version__ = "0.1.0"


def __getattr__(name):
    # the engine (scipy.integrate, the compiled solvers) is imported on first use,
    # so commands that do not simulate (list, view) do not pay for it
    if name in ("simulate", "METHODS"):
        from . import integrator
        return getattr(integrator, name)
    if name == "simulate_many":   # issue 13: many runs of one scene (multifric.many)
        from .many import simulate_many
        return simulate_many
    if name == "contact":
        # issue 9's general contact engine (beside the paper's path); it imports
        # scipy.integrate, so it too is loaded on first use
        import importlib
        return importlib.import_module(".contact", __name__)
    if name in ("sweep", "latin_hypercube"):
        # only a sweep imports dask, pandas, pyarrow and tqdm (multifric.sweep)
        import importlib
        mod = importlib.import_module(".sweep", __name__)  # callable: mf.sweep(...)
        return mod if name == "sweep" else mod.latin_hypercube
    raise AttributeError(f"module 'multifric' has no attribute {name!r}")


def __dir__():
    # the lazily imported names too (tab completion, dir(mf))
    return sorted(set(globals()) | set(__all__))

__all__ = [
    "bodies", "laws", "scenes", "contact", "Scene", "simulate", "Result", "Event", "METHODS",
    "simulate_many",
    "rolling_velocity", "MultifricError", "ParameterError", "SimulationError",
    "sweep", "latin_hypercube",
]
