"""Many runs of one scene in one process: :func:`simulate_many` (issue 13, item 6).

The unit of a sweep's worker: one built-in scene, a list of parameter sets
(initial conditions, physical parameters), the same solver options.  What a
loop of ``simulate(scenes.build(name, **p), t_end)`` repeats per run is the
scene building: here one :class:`multifric.scenes.Builder` makes the body
and law objects once per set of physical parameters (a sweep over initial
conditions builds one body and one law for all its runs).  Each run is then
exactly :func:`multifric.simulate` on a scene equal to ``build``'s, so the
results are identical to single calls (tested in ``tests/test_many.py``); the
per-run packing (``UnifiedSystem``) and result building are those of
``simulate`` (the output samples in compiled code, :mod:`multifric._batch`).
``keep="summary"`` drops each run's samples and solver buffers.
"""

from __future__ import annotations

import math

from .errors import ParameterError

__all__ = ["simulate_many"]


def simulate_many(scene, params, t_end=None, *, law=None, law_options=None, keep="result",
                  **options):
    """Run one built-in scene once for each parameter set in ``params``.

    Parameters
    ----------
    scene : str or callable
        A built-in scene's name (:data:`multifric.scenes.SCENES`, built by
        :class:`multifric.scenes.Builder`), or a function ``f(**p) -> Scene``
        called once per run.
    params : iterable of dict
        One dict of overrides per run, by the paper's symbols (as
        ``scenes.build(scene, **p)``), e.g. ``[{"u5": 2.0}, {"u5": 2.5}]``.
    t_end : float, optional
        Final time, s (> 0); default the built-in scene's ``t_end``.
    law, law_options : optional
        The friction law of every run (as :func:`multifric.scenes.build`).
    keep : {"result", "summary"}
        Return each run's :class:`~multifric.Result`, or only its JSON-ready
        ``summary()`` (a dict, without the samples and dense outputs: a batch
        of many runs then keeps no solver buffers in memory).
    **options
        Solver options of every run (:func:`multifric.simulate`: ``rtol``,
        ``atol``, ``method``, ``output_rate``, ``t_eval``, ...).

    Returns
    -------
    list
        One Result (or summary dict) per parameter set, in order.

    Raises
    ------
    ParameterError
        A bad scene name, parameter or option: one line naming it (a bad value
        in ``params[i]`` says which run).

    Examples
    --------
    >>> import multifric as mf
    >>> rs = mf.simulate_many("sphere", [{"u5": 4.0}, {"u5": 6.0}], t_end=1.0)
    >>> [r.status for r in rs]
    ['completed', 'completed']
    """
    from .integrator import simulate
    from .scenes import SCENES, Builder
    if keep not in ("result", "summary"):
        raise ParameterError("keep", keep, "must be 'result' or 'summary'")
    if isinstance(scene, str):
        if scene not in SCENES:
            raise ParameterError("scene", scene, f"must be one of {', '.join(SCENES)} "
                                 "(simulate_many takes the paper's built-in scenes)")
        make = Builder(scene, law=law, law_options=law_options)
        if t_end is None:
            t_end = SCENES[scene].t_end
    elif callable(scene):
        if law is not None or law_options:
            raise ParameterError("law", law, "applies to built-in scenes only; a scene "
                                 "function sets its own laws")
        if t_end is None:
            raise ParameterError("t_end", None, "must be given for a scene function")
        make = scene
    else:
        raise ParameterError("scene", scene, "must be a built-in scene's name or a function "
                             "f(**params) -> Scene")
    if isinstance(params, dict):
        raise ParameterError("params", params, "must be a list of dicts (one per run)")
    params = list(params)
    t_end = float(t_end)
    if not (math.isfinite(t_end) and t_end > 0):
        raise ParameterError("t_end", t_end, "must be > 0")
    out = []
    for i, p in enumerate(params):
        if not isinstance(p, dict):
            raise ParameterError(f"params[{i}]", p, "must be a dict of parameter overrides")
        try:
            sc = make(**p)
        except ParameterError as e:
            raise ParameterError(f"params[{i}]", p, str(e)) from None
        res = simulate(sc, t_end, **options)
        out.append(res if keep == "result" else res.summary())
    return out
