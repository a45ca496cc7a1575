"""Parameter sweeps on Dask: many runs, every finished row kept, a map of the result.

``multifric.sweep(scene, grid=..., samples=..., law=..., t_end=..., outputs=[...],
client=None, out="sweep.parquet")`` runs one simulation per parameter set on a
:mod:`dask.distributed` cluster and returns a :class:`pandas.DataFrame` with one
row per run: the parameters, the requested outputs, ``status``, ``message`` (the
error of a failed run), ``nfev``, ``steps``, ``n_events``, ``wall_s``.

How the runs are made
---------------------
* **Where.**  ``client=None`` and ``scheduler=None``: a ``LocalCluster`` of
  worker processes on this machine (one per core, one thread each, loopback
  only: 127.0.0.1, no dashboard), started and closed by the sweep.
  ``scheduler="tcp://HOST:PORT"`` or ``client=`` use an existing cluster
  unchanged (nothing registered on it, nothing restarted).
* **Batches.**  Runs are grouped into tasks of ``batch_size`` runs (default:
  about eight tasks per worker, at most 64 runs each, at most ~2000 tasks) so
  that the scheduler's per-task cost and the part file's write (a few ms
  each) are paid once per batch, not once per run.
* **Compiled kernel once per worker.**  The first batch a worker process
  executes makes one short warm-up run (t_end = 1 ms) per solver it needs,
  which loads the numba kernels from the on-disk cache; every later run in
  that process reuses them.  The warm-up is not counted in any row's wall time.
* **No lost results.**  With ``out`` given, each finished batch is written as
  one Parquet part file ``out/part-<hash>.parquet`` (temporary name, then
  rename), beside ``out/_sweep.json``, the sweep's spec.  A Ctrl-C, a crash
  or a killed worker loses only the batches in flight; running the same sweep
  again reads the finished rows and computes only the missing runs.  Tasks
  lost with a dead worker are re-run by Dask (``retries`` and the scheduler's
  ``allowed-failures``).  Rows are identified by ``run_id`` (a hash of
  scene, law, t_end, tolerances, method, outputs and parameters) and
  de-duplicated on write and read, so no run is counted twice.
* **Failures are rows.**  A run that raises, or whose scene cannot be built
  from its parameters, is a row with ``status`` ``"error"`` or ``"not run"``
  and the reason in ``message``; a run that stops early has the
  integrator's status (``"contact lost"``, ``"max steps"``, ...).  Only
  runs whose task Dask gave up on (``status="lost"``) or that were
  interrupted are not written, so that the next run of the sweep makes them.
* **Bad input first.**  Names, ranges, ``method``, the ``scheduler``
  address, the ``out`` and ``plot`` paths (:mod:`multifric.io`: a probe made and removed
  where they will be written) and the plot's options against the swept
  parameters are checked before a cluster starts and before anything is
  written: a one-line :class:`~multifric.errors.ParameterError`.

The engine (``multifric.simulate`` and everything it imports) never imports
dask, pandas, pyarrow or tqdm; only this module does, when a sweep runs.
"""

from __future__ import annotations

import hashlib
import inspect
import itertools
import json
import math
import os
import sys
import time
import types

import numpy as np

from .errors import ParameterError

__all__ = ["sweep", "latin_hypercube", "parse_range", "grid_runs", "read", "read_samples",
           "plot", "STANDARD_OUTPUTS", "SCENE_OUTPUTS", "RUN_OPTIONS", "DEFAULT_PLOT_OUTPUT"]

#: outputs every run has, name -> meaning (units)
STANDARD_OUTPUTS = {
    "q1_final_deg": "q1 of body 0 at the last sample, deg (eq. 8, unwrapped)",
    "delta_final_deg": "inclination delta = arccos(C11) of body 0 at the last sample, deg (eq. 9)",
    "q1dot_final": "spin rate q1-dot of body 0 at the last sample, rad/s (eq. 18)",
    "spin_sign_final": "sign of q1dot_final: +1, -1 (0 if |q1dot| < 1e-9 rad/s)",
    "t_final": "time reached, s",
    "n_events": "located events",
    "n_switches": "events that change a contact's phase",
    "energy_dissipated": "work done by friction, J",
}

#: the outputs each built-in scene adds (``multifric.scenes``); a name may be NaN
#: in a row where the run does not define it (e.g. no spin reversal)
SCENE_OUTPUTS = {
    "rattleback": ("q1_final_deg", "q1_max_deg", "t_q1_max", "spin_reversal_t",
                   "max_Ft_over_tau1"),
    "sleeping-top": ("delta_final_deg", "delta_max_deg", "n_switches"),
    "sphere": ("slip_duration", "slip_duration_exact", "slip_duration_error_pct",
               "path_max_deviation_m"),
}

#: run options that may be swept like scene parameters
RUN_OPTIONS = ("t_end", "rtol", "atol")

#: the output ``plot`` draws by default, by scene
DEFAULT_PLOT_OUTPUT = {"rattleback": "spin_sign_final", "sleeping-top": "delta_final_deg",
                       "sphere": "slip_duration"}

#: columns of every row besides parameters and outputs
COST_COLUMNS = ("status", "message", "nfev", "steps", "wall_s", "total_s", "worker")

SPEC_FILE = "_sweep.json"
_SPEC_VERSION = 1


# ---- building the list of runs ------------------------------------------------
def parse_range(name: str, text) -> list:
    """Values of one swept parameter from ``"LO:HI:N"`` (N evenly spaced values,
    ends included), ``"V1,V2,..."`` or ``"V"``.

    Raises
    ------
    ParameterError
        Malformed numbers, N < 1, N not an integer, LO > HI with N > 1 being
        allowed (descending) but NaN/inf not, or an empty text.
    """
    s = str(text).strip()
    rule = "must be LO:HI:N (N evenly spaced values), V1,V2,... or one value"
    if not s:
        raise ParameterError(name, text, "is empty: " + rule)
    if ":" in s:
        parts = s.split(":")
        if len(parts) != 3:
            raise ParameterError(name, text, rule)
        try:
            lo, hi = float(parts[0]), float(parts[1])
            n = float(parts[2])
        except ValueError:
            raise ParameterError(name, text, rule) from None
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ParameterError(name, text, "LO and HI must be finite")
        if n != int(n) or n < 1:
            raise ParameterError(name, text, "N must be an integer >= 1 (an empty range has no runs)")
        n = int(n)
        if n > 1 and lo == hi:
            raise ParameterError(name, text, f"LO = HI with N = {n} repeats one value")
        return [float(v) for v in np.linspace(lo, hi, n)] if n > 1 else [lo]
    try:
        vals = [float(v) for v in s.split(",")]
    except ValueError:
        raise ParameterError(name, text, rule) from None
    if not all(math.isfinite(v) for v in vals):
        raise ParameterError(name, text, "values must be finite")
    return vals


def grid_runs(grid: dict) -> list:
    """The product of ``grid``'s value lists, as a list of ``{name: value}``.

    ``grid`` maps a name to a sequence of numbers or to a range text (see
    :func:`parse_range`).  The last name varies fastest.
    """
    if not isinstance(grid, dict) or not grid:
        raise ParameterError("grid", grid, "must be a non-empty dict name -> values")
    names, axes = [], []
    for k, v in grid.items():
        if isinstance(v, str):
            vals = parse_range(k, v)
        else:
            try:
                vals = [float(x) for x in np.atleast_1d(np.asarray(v, dtype=float))]
            except (TypeError, ValueError):
                raise ParameterError(k, v, "must be a sequence of numbers") from None
            if not vals:
                raise ParameterError(k, v, "is empty: a swept parameter needs at least one value")
            if not all(math.isfinite(x) for x in vals):
                raise ParameterError(k, v, "values must be finite")
        names.append(str(k))
        axes.append(vals)
    return [dict(zip(names, combo)) for combo in itertools.product(*axes)]


def _sample_runs(samples) -> list:
    """A table (DataFrame, dict of columns, or list of dicts) -> list of dicts."""
    if hasattr(samples, "to_dict") and hasattr(samples, "columns"):
        rows = samples.to_dict("records")
    elif isinstance(samples, dict):
        cols = {k: list(np.atleast_1d(v)) for k, v in samples.items()}
        lens = {len(v) for v in cols.values()}
        if len(lens) != 1:
            raise ParameterError("samples", {k: len(v) for k, v in cols.items()},
                                 "columns must have equal lengths")
        n = lens.pop()
        rows = [{k: cols[k][i] for k in cols} for i in range(n)]
    else:
        rows = list(samples)
    if not rows:
        raise ParameterError("samples", samples, "is empty: no runs")
    out = []
    names = list(rows[0])
    for k in names:
        # a file without a header row (or not a CSV at all) gives "names" like '{' or '0.5'
        if not (isinstance(k, str) and k.strip().isidentifier()):
            raise ParameterError("samples", k, "is not a parameter name: a samples table needs "
                                 "one column per parameter, named by a header row (e.g. u5,mu_k)")
    for i, r in enumerate(rows):
        if list(r) != names:
            raise ParameterError("samples", f"row {i}", f"must have the columns {names}")
        d = {}
        for k, v in r.items():
            try:
                d[str(k)] = float(v)
            except (TypeError, ValueError):
                raise ParameterError(str(k), v, f"must be a number (samples row {i})") from None
            if not math.isfinite(d[str(k)]):
                raise ParameterError(str(k), v, f"must be finite (samples row {i})")
        out.append(d)
    return out


def read_samples(path):
    """A samples table from a file: ``.parquet``, or CSV (any other name) whose
    first line is a header row of parameter names, then one row of numbers per run.

    Returns
    -------
    pandas.DataFrame
        Usable as ``sweep(..., samples=table)`` (``sweep(..., samples=path)``
        calls this).

    Raises
    ------
    ParameterError
        ``samples=<path>``: not a file, not readable as CSV/Parquet, no header
        row of parameter names, no rows, or a value that is not a finite number.
    """
    import pandas as pd
    name, shown = "samples", os.fspath(path)
    rule = ("must be a CSV file with a header row of parameter names (e.g. u5,mu_k) and one "
            "row of numbers per run, or a .parquet table")
    if not os.path.isfile(shown):
        raise ParameterError(name, shown, "does not exist or is not a file")
    parquet = shown.endswith(".parquet")
    try:
        df = pd.read_parquet(shown) if parquet else pd.read_csv(shown)
    except Exception as e:  # noqa: BLE001  (pandas' parsers raise many kinds; one line)
        why = " ".join(str(e).split()) or type(e).__name__
        raise ParameterError(name, shown, f"{rule}; it cannot be read as "
                             f"{'Parquet' if parquet else 'CSV'} ({why})") from None
    df.columns = [c.strip() if isinstance(c, str) else c for c in df.columns]
    bad = [c for c in df.columns if not (isinstance(c, str) and c.isidentifier())]
    if bad or not len(df.columns):
        raise ParameterError(name, shown, f"{rule}; its first line has {bad[0]!r}, not a "
                             "parameter name" if bad else rule)
    if not len(df):
        raise ParameterError(name, shown, "has a header row but no rows: no runs")
    try:
        _sample_runs(df)
    except ParameterError as e:
        raise ParameterError(name, shown, str(e)) from None
    return df


def latin_hypercube(ranges: dict, n: int, seed: int = 0):
    """A seeded Latin hypercube sample: ``n`` rows, one column per range.

    Each column's range [lo, hi] is cut into ``n`` equal strata and every
    stratum holds exactly one sample (uniform within it); the strata are
    paired across columns by independent random permutations.

    Parameters
    ----------
    ranges : dict
        name -> (lo, hi), or name -> ``"LO:HI"`` text.
    n : int
        Number of samples, >= 1.
    seed : int
        Seed of :class:`numpy.random.Generator` (PCG64), an integer >= 0: the
        same seed gives the same table.

    Returns
    -------
    pandas.DataFrame, shape (n, len(ranges))
        Usable as ``sweep(..., samples=table)``.
    """
    import pandas as pd
    if int(n) != n or n < 1:
        raise ParameterError("n", n, "must be an integer >= 1")
    if not isinstance(ranges, dict) or not ranges:
        raise ParameterError("ranges", ranges, "must be a non-empty dict name -> (lo, hi)")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError("seed", seed, "must be an integer >= 0")
    rng = np.random.default_rng(int(seed))
    n = int(n)
    cols = {}
    for k, r in ranges.items():
        given = r                       # named as given ("2:1", not ['2', '1'])
        if isinstance(r, str):
            parts = r.split(":")
            if len(parts) != 2:
                raise ParameterError(k, given, "must be LO:HI")
            r = parts
        try:
            lo, hi = (float(x) for x in r)
        except (TypeError, ValueError):
            raise ParameterError(k, given, "must be (lo, hi) numbers") from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or not hi > lo:
            raise ParameterError(k, given, "must be finite with hi > lo")
        u = (rng.permutation(n) + rng.random(n)) / n
        cols[str(k)] = lo + (hi - lo) * u
    return pd.DataFrame(cols)


# ---- the spec -----------------------------------------------------------------
def _scene_id(scene) -> str:
    if isinstance(scene, str):
        return scene
    mod = getattr(scene, "__module__", "?")
    return f"{mod}:{getattr(scene, '__qualname__', repr(scene))}"


def _hash(obj) -> str:
    return hashlib.sha1(json.dumps(obj, sort_keys=True, default=repr).encode()).hexdigest()[:16]


def _output_names(outputs):
    return [o if isinstance(o, str) else getattr(o, "__name__", repr(o)) for o in outputs]


class _Spec:
    """Everything that defines a sweep; picklable (sent to the workers)."""

    def __init__(self, scene, law, t_end, rtol, atol, method, outputs, fixed, runs, names):
        self.scene = scene                  # name or callable(**params) -> Scene
        self.law = law                      # law spec text or None
        self.t_end = t_end
        self.rtol, self.atol, self.method = rtol, atol, method
        self.outputs = outputs              # list of names / callables, or None (all)
        self.fixed = fixed                  # fixed scene overrides
        self.names = names                  # swept parameter names
        self.base = {"scene": _scene_id(scene), "law": law, "t_end": t_end, "rtol": rtol,
                     "atol": atol, "method": method, "fixed": fixed,
                     "outputs": None if outputs is None else _output_names(outputs)}
        self.runs = runs
        self.run_ids = [_hash({**self.base, "params": p}) for p in runs]
        self.sweep_hash = _hash({**self.base, "runs": sorted(self.run_ids)})

    def light(self):
        """A copy without the list of runs (what each task carries)."""
        c = object.__new__(_Spec)
        c.__dict__.update(self.__dict__, runs=[], run_ids=[])
        return c

    def document(self) -> dict:
        return {"multifric_sweep": _SPEC_VERSION, "sweep_hash": self.sweep_hash,
                **self.base, "parameters": self.names, "n_runs": len(self.runs)}


def _law_parts(law):
    """Law spec -> (name, scene-level overrides, law_options)."""
    if law is None:
        return None, {}, {}
    from .compare import parse_law_spec
    name, params = parse_law_spec(law)
    base = {k: v for k, v in params.items() if k in ("mu_s", "mu_k", "eps_v", "eps1", "eps2")}
    opts = {k: v for k, v in params.items() if k not in base}
    return name, base, opts


_BUILDERS = {}   # (scene, law, law options) -> scenes.Builder, per process


def _make_scene(spec, params):
    """Build the Scene of one run; returns (scene, t_end, rtol, atol)."""
    from .scenes import SCENES, Builder
    p = dict(params)
    opt = {k: p.pop(k) for k in RUN_OPTIONS if k in p}
    t_end = opt.get("t_end", spec.t_end)
    if isinstance(spec.scene, str):
        name, law_base, law_opts = _law_parts(spec.law)
        # one scenes.Builder per scene and law in this process: the body and law
        # objects are shared by runs that differ only in their initial state
        key = (spec.scene, name, repr(sorted((law_opts or {}).items())))
        make = _BUILDERS.get(key)
        if make is None:
            make = _BUILDERS[key] = Builder(spec.scene, law=name, law_options=law_opts or None)
        sc = make(**{**spec.fixed, **law_base, **p})
        if t_end is None:
            t_end = SCENES[spec.scene].t_end
    else:
        sc = spec.scene(**{**spec.fixed, **p})
        if t_end is None:
            raise ParameterError("t_end", None, "must be given for a scene function")
    return sc, t_end, opt.get("rtol", spec.rtol), opt.get("atol", spec.atol)


def _swept(spec, k):
    """A swept parameter's values for a message: ``"1..3 (3 values)"``."""
    vals = [r[k] for r in spec.runs if k in r]
    try:
        return f"{min(vals):g}..{max(vals):g} ({len(set(vals))} values)"
    except (TypeError, ValueError):
        return "(swept)"


def _validate(spec):
    """Names and values checked in-process before any run (one-line errors)."""
    from .scenes import SCENES
    names = set(spec.names) | set(spec.fixed)
    if isinstance(spec.scene, str):
        if spec.scene not in SCENES:
            raise ParameterError("scene", spec.scene, f"must be one of {', '.join(SCENES)}")
        valid = list(SCENES[spec.scene].params) + list(RUN_OPTIONS)
        for k in spec.names + list(spec.fixed):
            if k not in valid:
                raise ParameterError(k, _swept(spec, k) if k in spec.names else spec.fixed[k],
                                     f"is not a parameter of scene {spec.scene!r}; valid names: "
                                     f"{', '.join(valid)}")
        _, law_base, _ = _law_parts(spec.law)
        both = sorted(set(law_base) & names)
        if both:
            raise ParameterError(both[0], law_base[both[0]],
                                 f"is set both by the law spec {spec.law!r} and as a scene "
                                 f"parameter; give it in one place")
    elif callable(spec.scene):
        if spec.law is not None:
            raise ParameterError("law", spec.law, "applies to built-in scenes only; a scene "
                                 "function sets its own laws")
        try:
            sig = inspect.signature(spec.scene)
        except (TypeError, ValueError):
            sig = None
        if sig is not None:
            scene_names = [k for k in spec.names if k not in RUN_OPTIONS] + list(spec.fixed)
            try:
                sig.bind(**{k: 0.0 for k in scene_names})
            except TypeError as e:
                raise ParameterError("scene", _scene_id(spec.scene),
                                     f"does not take the swept parameters: {e}") from None
    else:
        raise ParameterError("scene", spec.scene, "must be a built-in scene name or a function "
                             "params -> Scene")
    if spec.t_end is not None:
        from .errors import check_positive
        check_positive("t_end", spec.t_end)
    from .errors import check_positive, check_rtol
    check_rtol("rtol", spec.rtol)
    check_positive("atol", spec.atol)
    # the integrator's own list (the names only: looking one up imports scipy)
    from .integrator import METHODS
    methods = ["auto"] + sorted(METHODS)
    if not isinstance(spec.method, str) or spec.method not in methods:
        raise ParameterError("method", spec.method, f"must be one of {', '.join(methods)}")
    if spec.outputs is not None:
        if not spec.outputs:
            raise ParameterError("outputs", spec.outputs, "is empty: name at least one output")
        known = set(STANDARD_OUTPUTS)
        if isinstance(spec.scene, str):
            known |= set(SCENE_OUTPUTS[spec.scene])
        for o in spec.outputs:
            if callable(o):
                continue
            if not isinstance(o, str):
                raise ParameterError("outputs", o, "must be output names or functions result -> number")
            if isinstance(spec.scene, str) and o not in known:
                raise ParameterError("outputs", o, f"is not an output of scene {spec.scene!r}; "
                                     f"valid: {', '.join(sorted(known))}")
    clash = sorted(set(spec.names) & (set(STANDARD_OUTPUTS) | set(COST_COLUMNS) | {"run_id", "run"}))
    if clash:
        raise ParameterError(clash[0], "(swept)", "clashes with an output column's name")
    # a built-in scene is built here with the fixed values only: a bad value common
    # to all runs (e.g. a negative radius in ``fixed``) is reported at once, while a
    # bad swept value is the row of its own run ("not run")
    if isinstance(spec.scene, str):
        _make_scene(spec, {})


# ---- one run, one batch (executed on the workers) --------------------------------
_WARM = {}   # method -> warm-up seconds, per worker process


def _warm_up(spec, scene, method):
    """Load the compiled kernels of ``method`` in this process (one short run)."""
    from .integrator import choose_method, simulate
    m = choose_method(scene, method)
    if m in _WARM:
        return 0.0
    t0 = time.perf_counter()
    try:
        simulate(scene, 1e-3, rtol=1e-6, atol=1e-6, method=m)
    except Exception:  # the real run reports any problem
        pass
    _WARM[m] = time.perf_counter() - t0
    return _WARM[m]


def _finite(x):
    """An output value as a float (NaN for None, NaN or infinity); other types as they are."""
    if x is None:
        return float("nan")
    try:
        v = float(x)
    except (TypeError, ValueError):
        return x
    return v if math.isfinite(v) else float("nan")


def _standard(res) -> dict:
    q = res.q123_deg[-1, 0]
    u1, u2 = res.u[-1, 0, 0], res.u[-1, 0, 1]
    q2, q3 = math.radians(q[1]), math.radians(q[2])
    q1dot = (u1 * math.cos(q3) - u2 * math.sin(q3)) / math.cos(q2)  # eq. (18)
    return {"q1_final_deg": float(q[0]), "delta_final_deg": float(res.delta_deg[-1, 0]),
            "q1dot_final": float(q1dot),
            "spin_sign_final": 0.0 if abs(q1dot) < 1e-9 else math.copysign(1.0, q1dot),
            "t_final": res.t_final, "n_events": res.n_events,
            "n_switches": sum(1 for e in res.events if e.from_phase != e.to_phase),
            "energy_dissipated": float(res.E_diss[-1])}


def _select(spec, all_out, res):
    if spec.outputs is None:
        return {k: _finite(v) for k, v in all_out.items()}
    out = {}
    for o in spec.outputs:
        if callable(o):
            v = o(res)
            if isinstance(v, dict):
                out.update({k: _finite(x) for k, x in v.items()})
            else:
                out[_output_names([o])[0]] = _finite(v)
        else:
            out[o] = _finite(all_out.get(o, float("nan")))
    return out


def run_one(spec, params, run_id="", index=-1) -> dict:
    """One run of the sweep ``spec`` with ``params``, as a row (dict).

    Never raises for a problem of the run itself: a scene that cannot be
    built is ``status="not run"``, an exception during the run
    ``status="error"``, both with the message.
    """
    from .integrator import simulate
    row = {"run_id": run_id, "run": index, **params}
    t0 = time.perf_counter()
    row.update(status="completed", message="", nfev=-1, steps=-1, wall_s=float("nan"))
    try:
        sc, t_end, rtol, atol = _make_scene(spec, params)
    except Exception as e:   # noqa: BLE001  (the row carries it)
        row.update(status="not run", message=f"{type(e).__name__}: {e}")
    else:
        _warm_up(spec, sc, spec.method)
        t0 = time.perf_counter()
        try:
            res = simulate(sc, t_end, rtol=rtol, atol=atol, method=spec.method)
        except Exception as e:   # noqa: BLE001
            row.update(status="error", message=f"{type(e).__name__}: {e}")
        else:
            all_out = _standard(res)
            all_out.update(res.outputs or {})
            try:
                row.update(_select(spec, all_out, res))
            except Exception as e:   # noqa: BLE001  (a user's output function failed)
                row.update(status="error", message=f"output: {type(e).__name__}: {e}")
            else:
                row.update(status=res.status, message=res.message or "")
            row.update(nfev=int(res.nfev), steps=int(res.steps), wall_s=float(res.wall_s))
    row["total_s"] = time.perf_counter() - t0
    row["worker"] = f"{os.uname().nodename}:{os.getpid()}"
    return row


def _run_batch(spec, items):
    """A task: ``items`` = [(index, run_id, params), ...] -> list of rows."""
    return [run_one(spec, p, rid, i) for i, rid, p in items]


# ---- the dataset on disk ----------------------------------------------------------
def _is_dataset(path) -> bool:
    return os.path.isdir(path) and os.path.isfile(os.path.join(path, SPEC_FILE))


def read(path):
    """All rows of a sweep dataset (every part file), de-duplicated by run_id.

    Returns
    -------
    pandas.DataFrame
        Sorted by ``run``; ``attrs["spec"]`` is the spec file's content.
    """
    import pandas as pd
    import pyarrow.parquet as pq
    if not _is_dataset(path):
        raise ParameterError("path", str(path), f"is not a multifric sweep dataset (no {SPEC_FILE})")
    with open(os.path.join(path, SPEC_FILE)) as f:
        doc = json.load(f)
    parts = sorted(p for p in os.listdir(path) if p.startswith("part-") and p.endswith(".parquet"))
    frames = [pq.read_table(os.path.join(path, p)).to_pandas() for p in parts]
    frames = [f for f in frames if len(f)]
    df = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame({"run_id": []})
    if len(df):
        df = df.drop_duplicates("run_id", keep="first").sort_values("run").reset_index(drop=True)
    df.attrs["spec"] = doc
    return df


def _write_part(path, rows):
    """One batch -> ``path/part-<hash of its run ids>.parquet``, atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    from .io import atomic_path
    ids = sorted(r["run_id"] for r in rows)
    target = os.path.join(path, f"part-{_hash(ids)}.parquet")
    if os.path.exists(target):
        return target
    # straight from the row dicts (~3 ms a part here, against ~19 ms through pandas):
    # the driver writes every part, so this bounds the batches per second it can take
    # (from_pylist takes its columns from the first row: give every row all keys;
    # a scene output a run does not define, e.g. no slip end, is NaN)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    nan = float("nan")
    table = pa.Table.from_pylist([{k: r.get(k, nan) for k in keys} for r in rows])
    with atomic_path(target) as tmp:
        pq.write_table(table, tmp)
    return target


def _frame(rows, pd):
    df = pd.DataFrame(rows)
    for c in df.columns:
        if c in ("run_id", "status", "message", "worker"):
            df[c] = df[c].astype(str)
        elif df[c].dtype == object:
            try:
                df[c] = df[c].astype(float)
            except (TypeError, ValueError):
                pass
    return df


def _prepare_out(out, spec, resume, overwrite):
    """Check ``out`` against the spec (reading only).

    Returns ``(done, commit)``: the finished rows of this sweep found there
    (run_id -> row) and a function that, called once the cluster is up,
    removes a replaced sweep (``overwrite``) and writes the spec file.
    """
    if out is None:
        return {}, lambda: None
    out = os.fspath(out)
    if resume and overwrite:
        raise ParameterError("overwrite", True, "cannot be combined with resume")
    if os.path.exists(out) and not _is_dataset(out):
        raise ParameterError("out", out, f"exists and is not a multifric sweep dataset (no "
                             f"{SPEC_FILE} inside); choose another path")
    doc = spec.document()
    replace = False
    done = {}
    if _is_dataset(out):
        with open(os.path.join(out, SPEC_FILE)) as f:
            try:
                old = json.load(f)
            except json.JSONDecodeError:
                old = {}
        same = old.get("sweep_hash") == spec.sweep_hash
        if not same and not (resume or overwrite):
            diff = [k for k in doc if k != "sweep_hash" and old.get(k) != doc[k]]
            raise ParameterError("out", out, "holds a different sweep (differs in: "
                                 f"{', '.join(diff) or 'runs'}); pass resume=True (--resume) to "
                                 "keep its matching rows or overwrite=True (--overwrite) to replace it")
        replace = overwrite and not same
        if not replace:
            wanted = set(spec.run_ids)
            done = {r["run_id"]: r for r in read(out).to_dict("records") if r["run_id"] in wanted}

    def commit():
        from .io import atomic_write_text
        if replace:
            for p in os.listdir(out):
                if p.startswith("part-") or p.startswith(".part-") or p == SPEC_FILE:
                    os.remove(os.path.join(out, p))
        os.makedirs(out, exist_ok=True)
        atomic_write_text(os.path.join(out, SPEC_FILE), json.dumps(doc, indent=2) + "\n")

    return done, commit


def _check_scheduler(address):
    """A scheduler address Dask can parse: ``tcp://HOST:PORT`` (or another of its
    schemes), checked before any connection is tried."""
    if not isinstance(address, str):
        return   # e.g. a Cluster object: distributed.Client takes it as it is
    rule = "must be a Dask scheduler address tcp://HOST:PORT"
    if not address.strip() or address != address.strip():
        raise ParameterError("scheduler", address, rule)
    from distributed.comm import registry
    from distributed.comm.addressing import parse_address
    try:
        scheme, loc = parse_address(address)
        backend = registry.get_backend(scheme)
    except ValueError as e:
        raise ParameterError("scheduler", address, f"{rule} ({e})") from None
    if scheme == "inproc":
        raise ParameterError("scheduler", address, f"{rule} (an in-process address cannot be "
                             "reached from here; pass client= instead)")
    try:
        host, port = backend.get_address_host_port(loc)
    except NotImplementedError:    # a scheme without HOST:PORT (e.g. ucx): Dask decides
        return
    except ValueError as e:
        raise ParameterError("scheduler", address, f"{rule} ({e})") from None
    if not host or any(c.isspace() for c in host) or not 0 < port < 65536:
        raise ParameterError("scheduler", address, f"{rule} (a host name and a port 1..65535)")


def _check_plot(spec, path, output, x, y, out):
    """The plot's options against the sweep, before any run: returns the output drawn."""
    if path is None:
        for k, v in (("plot_output", output), ("plot_x", x), ("plot_y", y)):
            if v is not None:
                raise ParameterError(k, v, "applies only with plot= (--plot FILE.png), "
                                     "which is not given: nothing would be drawn")
        return None
    scene_name = spec.scene if isinstance(spec.scene, str) else None
    # the columns a row can have: the outputs asked for (all named ones by default)
    # and the cost columns; a function's outputs are known only after the runs
    if spec.outputs is None:
        named = set(STANDARD_OUTPUTS) | set(SCENE_OUTPUTS.get(scene_name, ()))
        complete = scene_name is not None
    else:
        named = {o for o in spec.outputs if isinstance(o, str)}
        complete = len(named) == len(spec.outputs)
    named |= {"nfev", "steps", "wall_s", "total_s"}
    if output is None:
        output = DEFAULT_PLOT_OUTPUT.get(scene_name)
        if output is None:
            raise ParameterError("plot_output", None, "must be given (--plot-output NAME) for a "
                                 "scene function: there is no default output to draw")
        if output not in named:
            raise ParameterError("plot_output", None, f"must be given (--plot-output NAME): the "
                                 f"default {output!r} is not among the outputs; choose one of "
                                 f"{', '.join(sorted(named))}")
    elif not isinstance(output, str) or (complete and output not in named):
        raise ParameterError("plot_output", output, "must be an output of the sweep: "
                             f"{', '.join(sorted(named))}")
    for k, v in (("plot_x", x), ("plot_y", y)):
        if v is not None and v not in spec.names:
            raise ParameterError(k, v, f"must be a swept parameter: {', '.join(spec.names)}")
    if x is not None and x == y:
        raise ParameterError("plot_y", y, "must differ from plot_x")
    varying = [k for k in spec.names if len({r[k] for r in spec.runs}) > 1]
    if x is None and y is None:
        if not varying:
            raise ParameterError("plot", os.fspath(path), "no swept parameter takes more than one "
                                 "value: nothing to plot")
        if len(varying) > 2:
            raise ParameterError("plot", os.fspath(path), _MORE_THAN_TWO.format(
                names=", ".join(varying), read=f"multifric.sweep.read({os.fspath(out)!r})"
                if out is not None else "df"))
    from .io import check_output_file
    check_output_file(path, "plot")
    if out is not None and os.path.abspath(os.fspath(path)) == os.path.abspath(os.fspath(out)):
        raise ParameterError("plot", os.fspath(path), "is the path of the dataset (out)")
    return output


_MORE_THAN_TWO = ("more than two parameters vary ({names}): choose the axes with --plot-x NAME "
                  "--plot-y NAME (Python: plot_x=, plot_y=; the others are averaged over), sweep "
                  "at most two, or draw from the saved rows: multifric.sweep.plot({read}, "
                  "x=NAME, y=NAME)")


# ---- the cluster --------------------------------------------------------------------
class _Cluster:
    """Context: the client to use, and whatever we started (closed on exit)."""

    def __init__(self, client, scheduler, workers, timeout):
        self.client_given, self.scheduler, self.workers, self.timeout = (
            client, scheduler, workers, timeout)
        self.cluster = self.client = None

    def __enter__(self):
        if self.client_given is not None:
            self.client = self.client_given
            return self.client
        from distributed import Client, LocalCluster
        if self.scheduler:
            try:
                self.client = Client(self.scheduler, timeout=self.timeout, set_as_default=False)
            except (OSError, TimeoutError) as e:
                raise ParameterError("scheduler", self.scheduler,
                                     f"no Dask scheduler answered within {self.timeout:g} s "
                                     f"({type(e).__name__})") from None
            except ValueError as e:   # an address _check_scheduler let through
                raise ParameterError("scheduler", self.scheduler, "is not an address Dask can "
                                     f"connect to ({' '.join(str(e).split())})") from None
            return self.client
        import logging
        n = self.workers or os.cpu_count() or 1
        # loopback only; the scheduler's HTTP endpoint (the dashboard, if bokeh is
        # installed) on 127.0.0.1 at a free port; a task may outlive 5 worker deaths
        self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                    host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                    silence_logs=logging.ERROR,
                                    scheduler_kwargs={"allowed_failures": 5})
        self.client = Client(self.cluster, set_as_default=False)
        return self.client

    def __exit__(self, *exc):
        if self.client_given is None:
            if self.client is not None:
                self.client.close()
            if self.cluster is not None:
                self.cluster.close()
        return False


def _n_workers(client):
    try:
        return max(1, len(client.scheduler_info(n_workers=-1)["workers"]))
    except TypeError:
        return max(1, len(client.scheduler_info()["workers"]))


# ---- the sweep ----------------------------------------------------------------------
def sweep(scene, grid=None, samples=None, law=None, t_end=None, outputs=None, client=None,
          out="sweep.parquet", *, scheduler=None, workers=None, rtol=1e-9, atol=1e-9,
          method="auto", fixed=None, batch_size=None, retries=3, resume=False,
          overwrite=False, progress=None, on_batch=None, max_batches=None, timeout=10.0,
          plot=None, plot_output=None, plot_x=None, plot_y=None):
    """Run ``scene`` once per parameter set on a Dask cluster; one row per run.

    Parameters
    ----------
    scene : str or callable
        A built-in scene name (``"rattleback"``, ``"sleeping-top"``,
        ``"sphere"``), parameters by the paper's symbol (see
        :func:`multifric.scenes.build`), or a function ``f(**params) ->
        Scene`` (sent to the workers by cloudpickle: a function of an
        importable module, or one defined in the calling script).
    grid : dict, optional
        name -> values (sequence) or range text ``"LO:HI:N"`` / ``"V1,V2"``;
        the sweep is the product of the lists (last name fastest).
    samples : table or path, optional
        A DataFrame (e.g. :func:`latin_hypercube`), dict of columns or list of
        dicts, or the path of a CSV file with a header row of parameter names
        (or of a ``.parquet`` table; :func:`read_samples`): one run per row.
        Give ``grid`` or ``samples``.
    law : str, optional
        A law spec as in ``multifric compare`` (``"continuous:1e-3"``,
        ``"classical:1e-4"``); default the scene's (two-phase).
    t_end : float, optional
        Final time, s; default the paper's for built-in scenes.
    outputs : list, optional
        Output names (:data:`STANDARD_OUTPUTS` and the scene's,
        :data:`SCENE_OUTPUTS`) or functions ``result -> number | dict``;
        default all named outputs.
    client : distributed.Client, optional
        Use this cluster (unchanged).
    out : str or path or None
        Parquet dataset directory the rows are written to as they finish;
        ``None``: keep them in memory only.
    scheduler : str, optional
        Address of a running scheduler, ``"tcp://HOST:PORT"``.
    workers : int, optional
        Worker processes of the embedded LocalCluster; default one per core.
    rtol, atol, method : float, float, str
        Solver options of every run (:func:`multifric.simulate`); ``t_end``,
        ``rtol`` and ``atol`` may also be swept as grid/sample columns.
    fixed : dict, optional
        Scene parameters held fixed for every run (by symbol).
    batch_size : int, optional
        Runs per Dask task (and per part file); default ``ceil(missing / (8
        workers))`` capped at 64, but at least ``ceil(missing / 2000)``.
    retries : int
        Dask re-runs of a task whose worker raised outside a run (infrastructure).
    resume, overwrite : bool
        What to do when ``out`` holds a *different* sweep: keep its rows whose
        run ids are in this sweep and compute the rest (``resume``), or delete
        it (``overwrite``).  The *same* sweep always resumes.
    progress : bool, optional
        A tqdm bar on stderr (runs done, failures, rate); default: when stderr
        is a terminal.
    on_batch : callable, optional
        Called after each batch is written as ``on_batch(info)``, ``info`` a
        dict with ``done``, ``total``, ``failed``, ``computed``, ``batches``,
        ``rows`` (the batch's rows); an exception it raises (e.g.
        KeyboardInterrupt) stops the sweep, keeping every row written.
    max_batches : int, optional
        Stop after this many batches (the rest stays missing; rerun to resume).
    timeout : float
        Seconds to wait for ``scheduler`` to answer.
    plot : str or path, optional
        Draw :func:`plot` of the rows into this PNG once the runs are done
        (``attrs["plot"]``: the path, or None when no row came back).
    plot_output, plot_x, plot_y : str, optional
        Its output column and axes (:func:`plot`'s ``output``, ``x``, ``y``);
        only with ``plot``.  Without ``plot_x``/``plot_y`` at most two
        parameters may vary.

    Returns
    -------
    pandas.DataFrame
        One row per run, in sweep order: ``run_id``, ``run`` (index), the
        parameters, the outputs, ``status``, ``message``, ``nfev``, ``steps``,
        ``wall_s`` (integration, s), ``total_s`` (build + run + outputs, s),
        ``worker``.  ``attrs``: ``computed`` (runs made by this call),
        ``reused`` (rows read from ``out``), ``lost``, ``complete``,
        ``elapsed_s``, ``batch_size``, ``n_workers``, ``parameters``.

    Raises
    ------
    ParameterError
        Unknown parameter or output name, empty or malformed range, an
        unknown ``method``, a malformed ``scheduler`` address or an
        unreachable scheduler (after ``timeout`` s), ``out`` holding a
        different sweep without ``resume``/``overwrite``, an ``out`` or
        ``plot`` path that cannot be written, plot options that do not fit
        the sweep.  All before any run starts and before anything is written.
    """
    import pandas as pd
    t_start = time.perf_counter()
    if (grid is None) == (samples is None):
        raise ParameterError("grid", grid, "give exactly one of grid= and samples=")
    if isinstance(samples, (str, os.PathLike)):
        samples = read_samples(samples)
    runs = grid_runs(grid) if grid is not None else _sample_runs(samples)
    names = list(runs[0])
    fixed = {str(k): float(v) for k, v in (fixed or {}).items()}
    both = sorted(set(fixed) & set(names))
    if both:
        raise ParameterError(both[0], fixed[both[0]], "is both swept and fixed")
    if outputs is not None and isinstance(outputs, str):
        outputs = [outputs]
    spec = _Spec(scene, law, None if t_end is None else float(t_end), float(rtol), float(atol),
                 method, None if outputs is None else list(outputs), fixed, runs, names)
    if len(set(spec.run_ids)) != len(runs):
        raise ParameterError("grid" if grid is not None else "samples", "(duplicates)",
                             "lists the same parameter set twice")
    _validate(spec)
    if batch_size is not None and (int(batch_size) != batch_size or batch_size < 1):
        raise ParameterError("batch_size", batch_size, "must be an integer >= 1")
    if max_batches is not None and (int(max_batches) != max_batches or max_batches < 1):
        raise ParameterError("max_batches", max_batches, "must be an integer >= 1")
    if workers is not None and (int(workers) != workers or workers < 1):
        raise ParameterError("workers", workers, "must be an integer >= 1")
    from .errors import check_positive
    timeout = check_positive("timeout", timeout)
    if sum(x is not None for x in (client, scheduler, workers)) > 1:
        raise ParameterError("client/scheduler/workers", (client, scheduler, workers),
                             "give at most one: an existing cluster (client or scheduler) or the "
                             "worker count of the embedded one")
    if scheduler is not None:
        _check_scheduler(scheduler)
    plot_output = _check_plot(spec, plot, plot_output, plot_x, plot_y, out)
    done, commit = _prepare_out(out, spec, resume, overwrite)
    if out is not None:
        from .io import check_output_dir
        check_output_dir(out, "out")
    n_reused = len(done)
    todo = [(i, rid, p) for i, (rid, p) in enumerate(zip(spec.run_ids, runs)) if rid not in done]
    state = {"computed": 0, "failed": sum(1 for r in done.values() if r["status"] != "completed"),
             "batches": 0, "lost": {}, "n_workers": 0, "batch_size": 0}
    complete = True
    if todo:
        complete = _execute(spec, todo, done, state, out, client, scheduler, workers, timeout,
                            batch_size, retries, progress, on_batch, max_batches, len(runs),
                            commit)
    else:
        commit()
    rows = [done[rid] if rid in done else state["lost"].get(rid) for rid in spec.run_ids]
    rows = [r for r in rows if r is not None]
    df = _frame(rows, pd) if rows else pd.DataFrame({"run_id": []})
    if len(df):
        front = ["run_id", "run"] + names
        rest = [c for c in df.columns if c not in front and c not in COST_COLUMNS]
        df = df[front + rest + [c for c in COST_COLUMNS if c in df.columns]]
        df = df.sort_values("run").reset_index(drop=True)
    df.attrs.update(computed=state["computed"], reused=n_reused, lost=len(state["lost"]),
                    complete=complete and not state["lost"], parameters=names,
                    scene=_scene_id(scene), elapsed_s=time.perf_counter() - t_start,
                    batch_size=state["batch_size"], n_workers=state["n_workers"],
                    sweep_hash=spec.sweep_hash, scheduler_address=state.get("address"),
                    plot=None)
    if plot is not None and len(df):
        _draw(df, plot, plot_output, plot_x, plot_y)
        df.attrs["plot"] = os.fspath(plot)
    return df


def _draw(df, path, output, x, y):
    """:func:`plot` of a sweep's rows into ``path`` (options checked by :func:`_check_plot`)."""
    # a column no completed run defined (e.g. every run failed) is drawn blank
    drawn = df if output in df.columns else df.assign(**{output: float("nan")})
    drawn.attrs = dict(df.attrs)
    plot(drawn, output=output, x=x, y=y, path=path)


def _execute(spec, todo, done, state, out, client, scheduler, workers, timeout, batch_size,
             retries, progress, on_batch, max_batches, total, commit):
    """Submit the missing runs in batches; write each as it completes."""
    from distributed import as_completed
    with _Cluster(client, scheduler, workers, timeout) as cl:
        nw = _n_workers(cl)
        state["address"] = cl.scheduler.address
        commit()   # the spec is written only once there is a cluster to run on
        # default: ~8 tasks per worker (balance), at most 64 runs a task (a lost task
        # costs little), and at most ~2000 part files (the driver writes each one)
        bs = int(batch_size) if batch_size else max(1, min(64, math.ceil(len(todo) / (8 * nw))),
                                                    math.ceil(len(todo) / 2000))
        state["n_workers"], state["batch_size"] = nw, bs
        batches = [todo[k:k + bs] for k in range(0, len(todo), bs)]
        futures = {}
        light = spec.light()
        nonce = os.urandom(4).hex()
        for b in batches:
            # unique per call: a batch cancelled by an interrupted call is not confused
            # with the same batch resubmitted by the next (rows are de-duplicated by run_id)
            key = f"multifric-batch-{_hash([rid for _, rid, _ in b])}-{nonce}"
            f = cl.submit(_run_batch, light, b, key=key, pure=False, retries=retries)
            futures[f] = b
        bar = _bar(progress, total, len(done), state["failed"])
        restore = _catch_sigint(state)
        try:
            for fut in _completed(as_completed(list(futures), loop=cl.loop), state):
                batch = futures.pop(fut)
                try:
                    rows = fut.result()
                except Exception as e:   # noqa: BLE001  (Dask gave up on the task)
                    for i, rid, p in batch:
                        state["lost"][rid] = {"run_id": rid, "run": i, **p, "status": "lost",
                                              "message": f"{type(e).__name__}: {e}"}
                    state["failed"] += len(batch)
                    if bar is not None:
                        bar.update(len(batch))
                    continue
                keep = [r for r in rows if r["status"] != "interrupted" and r["run_id"] not in done]
                for r in rows:
                    if r["status"] == "interrupted":
                        state["lost"][r["run_id"]] = r
                if keep and out is not None:
                    _write_part(os.fspath(out), keep)
                for r in keep:
                    done[r["run_id"]] = r
                nfail = sum(1 for r in rows if r["status"] != "completed")
                state["failed"] += nfail
                state["computed"] += len(rows)
                state["batches"] += 1
                if bar is not None:
                    bar.update(len(rows))
                    bar.set_postfix(failed=state["failed"], refresh=False)
                if on_batch is not None:
                    on_batch({"done": len(done), "total": total, "failed": state["failed"],
                              "computed": state["computed"], "batches": state["batches"],
                              "rows": rows})
                if max_batches is not None and state["batches"] >= max_batches:
                    return False
            return True
        finally:
            restore()
            if futures:
                cl.cancel(list(futures))
            if bar is not None:
                bar.close()


def _catch_sigint(state):
    """Remember a Ctrl-C even if its KeyboardInterrupt is swallowed.

    Python ignores an exception raised inside a finalizer (``__del__``), and
    Dask's futures release themselves in one: a Ctrl-C landing there would be
    lost and the sweep would go on.  While the sweep waits, SIGINT also sets
    ``state["sigint"]``, which :func:`_completed` turns into a
    KeyboardInterrupt within 50 ms.  Returns the function restoring the
    previous handler.
    """
    import signal
    import threading
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        return lambda: None

    def handler(signum, frame):
        state["sigint"] = True
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
    return lambda: signal.signal(signal.SIGINT, signal.default_int_handler)


def _completed(ac, state):
    """Futures of ``ac`` (a distributed.as_completed) as they finish; checks for Ctrl-C."""
    while ac.count():
        if state.get("sigint"):
            raise KeyboardInterrupt
        ready = ac.next_batch(block=False)
        if not ready:
            time.sleep(0.05)
        yield from ready
    if state.get("sigint"):
        raise KeyboardInterrupt


def _bar(progress, total, initial, failed):
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    import shutil
    from tqdm import tqdm
    # the size explicitly: tqdm hides its bar on a terminal that reports 0 x 0
    # (e.g. a pty without a size, as under `script`)
    size = shutil.get_terminal_size((100, 20))
    bar = tqdm(total=total, initial=initial, unit="run", file=sys.stderr, desc="sweep",
               smoothing=0.1, ncols=min(size.columns, 120), nrows=max(size.lines, 2))
    bar.set_postfix(failed=failed)
    return bar


# ---- pictures ----------------------------------------------------------------------
def plot(df, output=None, x=None, y=None, path=None, title=None, ax=None):
    """A heat map of ``output`` over two swept parameters, or a line over one.

    Parameters
    ----------
    df : pandas.DataFrame
        A sweep's rows (from :func:`sweep` or :func:`read`).
    output : str, optional
        Column to draw; default :data:`DEFAULT_PLOT_OUTPUT` of the scene.
    x, y : str, optional
        Parameters on the axes; default the swept parameters in order
        (at most two may vary unless x and y are given; other varying
        parameters are averaged over).
    path : str or path, optional
        Write a PNG there (atomically); otherwise return the figure.
    title : str, optional
    ax : matplotlib.axes.Axes, optional
        Draw into this axes (e.g. one panel of a larger figure).

    Returns
    -------
    matplotlib.figure.Figure
    """
    params = list(df.attrs.get("parameters") or df.attrs.get("spec", {}).get("parameters") or [])
    scene = df.attrs.get("scene") or df.attrs.get("spec", {}).get("scene")
    output = output or DEFAULT_PLOT_OUTPUT.get(scene)
    if output is None or output not in df.columns:
        raise ParameterError("output", output, f"must be a column of the sweep: "
                             f"{', '.join(c for c in df.columns if c not in params)}")
    varying = [p for p in params if df[p].nunique() > 1]
    axes = [a for a in (x, y) if a is not None] or varying[:2]
    for a in axes:
        if a not in df.columns:
            raise ParameterError("x/y", a, f"must be a parameter of the sweep: {', '.join(params)}")
    if not axes:
        raise ParameterError("grid", params, "no parameter varies: nothing to plot")
    if x is not None and x == y:
        raise ParameterError("y", y, "must differ from x")
    if x is None and y is None and len(varying) > 2:
        raise ParameterError("plot", varying, "more than two parameters vary: choose the axes, "
                             "plot(df, x=NAME, y=NAME) (the others are averaged over)")
    ok = df[df["status"] == "completed"]
    if ax is not None:
        fig = ax.figure
    elif path is not None:   # no pyplot, no backend switch: a figure only for the file
        from matplotlib.figure import Figure
        fig = Figure(figsize=(6.4, 4.8), dpi=120)
        ax = fig.add_subplot()
    else:
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=120)
    if len(axes) == 1:
        s = ok.groupby(axes[0])[output].mean()
        ax.plot(s.index, s.values, "o-")
        ax.set_xlabel(axes[0])
        ax.set_ylabel(output)
    else:
        # every cell of the grid, blank (NaN) where the run failed or has no value
        full = df.assign(**{output: df[output].where(df["status"] == "completed")})
        tab = full.pivot_table(index=axes[1], columns=axes[0], values=output, aggfunc="mean",
                               dropna=False)
        xs, ys = tab.columns.to_numpy(float), tab.index.to_numpy(float)
        vals = tab.to_numpy(float)
        if output.startswith("spin_sign"):
            cmap, vmin, vmax = "coolwarm", -1, 1
        else:
            cmap, vmin, vmax = "viridis", None, None
        m = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(vals), cmap=cmap,
                          vmin=vmin, vmax=vmax, shading="flat")
        fig.colorbar(m, ax=ax, label=output)
        ax.set_xlabel(axes[0])
        ax.set_ylabel(axes[1])
        nfail = int((df["status"] != "completed").sum())
        if nfail:
            ax.text(0.01, 0.01, f"{nfail} run(s) not completed (blank)", transform=ax.transAxes,
                    fontsize=8)
    ax.set_title(title or f"{scene}: {output} ({len(ok)} of {len(df)} runs completed)")
    if path is not None:
        from .io import atomic_path
        fig.tight_layout()
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png")
    return fig


def _edges(c):
    """Cell edges around sorted centres c (n,) -> (n+1,)."""
    if c.size == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


# ``multifric.sweep`` is both this module and the function: calling the module
# calls :func:`sweep` (importing the submodule rebinds the package attribute).
class _CallableModule(types.ModuleType):
    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
