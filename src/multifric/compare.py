"""Friction laws side by side on one scene: outputs, error against a reference, cost.

``compare("sleeping-top", laws=["classical", "two-phase", "continuous", "rolling"])``
runs each law on the same scene (same parameters, tolerances and t_end) and
returns one record (dict) per run; :func:`markdown` and :func:`to_json`
format them.  The reference is either a tight two-phase run
(``"two-phase:1e-9"``, eps_v = 1e-9 m/s), exact Coulomb friction
(``"coulomb"``, :mod:`multifric.benchmarks.coulomb`) or, for the sphere of
sec. V, the closed form (``"closed-form"``).

Law specifications
------------------
``NAME[:VALUE[:VALUE]][:KEY=VALUE...]``, NAME from
:data:`multifric.laws.REGISTRY`.  Positional values are the law's speed
thresholds, m/s: ``two-phase:1e-7`` and ``continuous:1e-3`` set eps_v;
``classical:1e-4:2e-4`` sets eps1, eps2 (eps2 defaults to 2 eps1).
``KEY=VALUE`` sets any constructor parameter; ``classical:switch_step=0.01``
selects Ref. 6's switching at output steps of 0.01 s (``switch_at="steps"``).
A law that takes eps_v and is given none is run once per value of the
``eps_v`` argument (default: the scene's eps_v for two-phase, 1e-3 m/s for
the continuous law, whose equations are stiff for small eps_v).
"""

from __future__ import annotations

import inspect
import json
import math
import time

from .errors import MultifricError, ParameterError
from .integrator import simulate
from .io import atomic_write_text
from .laws import REGISTRY
from .result import _jsonable
from .scenes import SCENES, build, make_law, sphere_closed_form

__all__ = ["compare", "parse_law_spec", "markdown", "to_json", "write", "DEFAULT_LAWS",
           "QUANTITY"]

#: the laws :func:`compare` runs by default
DEFAULT_LAWS = ("classical", "two-phase", "continuous", "rolling")

#: eps_v of the continuous law when none is given, m/s
CONTINUOUS_EPS_V = 1e-3

#: positional values of a law spec, by law
_POSITIONAL = {"two-phase": ("eps_v",), "coulomb-two-phase": ("eps_v",), "continuous": ("eps_v",), "classical": ("eps1", "eps2")}

#: scene -> (key, label, unit) of the quantity compared against the reference
QUANTITY = {
    "rattleback": ("q1_deg", "q1(t_end)", "deg"),
    "sleeping-top": ("delta_deg", "delta(t_end)", "deg"),
    "sphere": ("slip_duration", "slip duration", "s"),
}


def parse_law_spec(spec: str):
    """``"two-phase:1e-7"`` -> ``("two-phase", {"eps_v": 1e-7})``.

    Raises
    ------
    ParameterError
        Unknown law, malformed value, or more positional values than the law has.
    """
    if not isinstance(spec, str) or not spec.strip():
        raise ParameterError("law", spec, f"must be a law name, one of {sorted(REGISTRY)}")
    parts = [p.strip() for p in spec.strip().split(":")]
    name, rest = parts[0], parts[1:]
    if name not in REGISTRY:
        raise ParameterError("law", name, f"must be one of {sorted(REGISTRY)} (in {spec!r})")
    pos = _POSITIONAL.get(name, ())
    params = {}
    n_pos = 0
    for tok in rest:
        if "=" in tok:
            k, v = (s.strip() for s in tok.split("=", 1))
        else:
            if n_pos >= len(pos):
                raise ParameterError("law", spec, f"{name} takes at most {len(pos)} positional "
                                     f"value(s) ({', '.join(pos) or 'none'}); use KEY=VALUE")
            k, v = pos[n_pos], tok
            n_pos += 1
        if k == "switch_at":
            params[k] = v
            continue
        try:
            params[k] = float(v)
        except ValueError:
            raise ParameterError(k, v, f"must be a number (in law spec {spec!r})") from None
    if name == "classical":
        if "eps1" in params and "eps2" not in params:
            params["eps2"] = 2.0 * params["eps1"]
        if "switch_step" in params:
            params.setdefault("switch_at", "steps")
    sig = inspect.signature(REGISTRY[name].__init__).parameters
    for k in params:
        if k not in sig:
            raise ParameterError(k, params[k], f"is not a parameter of the {name} law; "
                                 f"valid: {', '.join(p for p in sig if p != 'self')}")
    return name, params


def _law_from(scene, name, params):
    """Build law ``name`` from the scene's parameters overridden by ``params``."""
    p = scene.params
    base = {"mu_s": p["mu_s"], "mu_k": p["mu_k"], "eps_v": p["eps_v"], "eps1": p["eps1"],
            "eps2": p["eps2"]}
    extra = {k: v for k, v in params.items() if k not in base}
    base.update({k: v for k, v in params.items() if k in base})
    law = make_law(name, **base)
    if extra:
        sig = inspect.signature(type(law).__init__).parameters
        kw = {k: v for k, v in base.items() if k in sig and v is not None}
        law = type(law)(**kw, **extra)
    return law


def _expand(laws, eps_v, scene_eps_v):
    """Law specs -> list of (name, params) runs, one per eps_v where it applies."""
    if isinstance(laws, str):
        laws = [s for s in laws.split(",") if s.strip()]
    if eps_v is not None:
        eps_v = [eps_v] if isinstance(eps_v, (int, float)) else list(eps_v)
        if not eps_v:
            eps_v = None
    runs = []
    for spec in laws:
        name, params = parse_law_spec(spec)
        if "eps_v" in _POSITIONAL.get(name, ()) and "eps_v" not in params:
            if eps_v is not None:
                values = eps_v
            else:
                values = [CONTINUOUS_EPS_V if name == "continuous" else scene_eps_v]
            for e in values:
                runs.append((name, {**params, "eps_v": float(e)}))
        else:
            runs.append((name, params))
    return runs


def _label(law) -> str:
    p = {k: v for k, v in law.params().items() if k not in ("mu_s", "mu_k")}
    if not p or not all(math.isfinite(v) for v in p.values()):
        return law.name
    return law.name + " " + " ".join(f"{k}={v:g}" for k, v in p.items())


def _switches(res) -> int:
    return sum(1 for e in res.events if e.from_phase != e.to_phase)


def _record(scene_name, label, law, res, total_s):
    key = QUANTITY[scene_name][0]
    out = _jsonable(dict(res.outputs))
    rec = {
        "scene": scene_name, "label": label, "law": law.name, "params": law.params(),
        "switch_at": getattr(law, "switch_at", "events"), "status": res.status,
        "message": res.message, "t_final": res.t_final,
        "q1_deg": float(res.q1_deg[-1]), "delta_deg": float(res.delta_deg[-1, 0]),
        "slip_duration": out.get("slip_duration") if scene_name == "sphere" else None,
        "path_max_deviation_m": out.get("path_max_deviation_m"),
        "outputs": out, "n_switches": _switches(res), "n_events": res.n_events,
        "n_sticks": sum(1 for e in res.events
                        if e.to_phase == "stick" and e.from_phase != "stick"),
        "nfev": res.nfev, "steps": res.steps, "wall_s": res.waited_s, "total_s": total_s,
        "method": res.method, "rtol": res.rtol, "atol": res.atol,
    }
    rec["value"] = rec[key]
    return rec


def _failed_record(scene_name, label, name, params, err):
    return {"scene": scene_name, "label": label, "law": name, "params": params,
            "switch_at": params.get("switch_at", "events"), "status": "not run",
            "message": str(err), "t_final": None, "q1_deg": None, "delta_deg": None,
            "slip_duration": None, "path_max_deviation_m": None, "outputs": {},
            "n_switches": None, "n_events": None, "nfev": None, "steps": None, "wall_s": None,
            "n_sticks": None, "total_s": None, "method": None, "rtol": None, "atol": None, "value": None}


def compare(scene_name, laws=DEFAULT_LAWS, eps_v=None, reference=None, t_end=None, rtol=1e-8,
            atol=1e-8, method="auto", progress=None, results=None, **overrides) -> list:
    """Run several friction laws on one scene and compare them.

    Parameters
    ----------
    scene_name : str
        A scene of :data:`SCENES` (``"rattleback"``, ``"sleeping-top"``, ``"sphere"``,
        ``"rolling-disk"``); the contact engine's scenes compare through
        ``multifric.contact.compare.compare_contact`` (``multifric compare`` takes both).
    laws : sequence of str or str
        Law specifications (module docstring), or one comma-separated string.
    eps_v : float or sequence of float, optional
        eps_v values, m/s, for the laws that take one and whose spec gives
        none (two-phase, continuous): one run per value.
    reference : str, optional
        ``"closed-form"`` (sphere only: t* and the contact path of sec. V),
        ``"coulomb"`` (exact Coulomb friction, no eps: the event-driven
        integrator of :mod:`multifric.benchmarks.coulomb` at the fixed
        tolerances :data:`COULOMB_REF`; the scene's mu_s, mu_k),
        a law spec such as ``"two-phase:1e-9"``, or ``"none"``.  Default:
        the closed form for the sphere, ``"two-phase:1e-9"`` otherwise.
    t_end : float, optional
        Final time, s; default the paper's (rattleback 5, top 2, sphere 1).
    rtol, atol : float
        Solver tolerances for every run (the reference included).
    method : str
        Solver (:func:`~multifric.integrator.simulate`).
    progress : callable, optional
        Called with each record as it is made.
    results : dict, optional
        If given, filled with label -> :class:`~multifric.result.Result`
        (for recordings).
    **overrides
        Scene parameters by the paper's symbol (``mu_s=0.3, u2=0.043``).

    Returns
    -------
    list of dict
        The reference first (``"reference": True``), then one record per
        run: ``label``, ``law``, ``params``, ``status``, ``q1_deg``,
        ``delta_deg`` (deg, at the last sample), ``slip_duration`` (s,
        sphere), ``path_max_deviation_m`` (sphere, vs the closed form),
        ``value`` (the scene's compared quantity, :data:`QUANTITY`),
        ``error`` (value - reference value, same unit), ``error_pct``,
        ``n_switches`` (events that change the phase), ``n_events``,
        ``nfev``, ``steps``, ``wall_s`` (integration, s), ``outputs`` (all
        scene outputs).  A law that cannot start the scene (e.g. rolling
        on the slipping sphere) gets ``status="not run"`` and the reason in
        ``message``.
    """
    if scene_name not in SCENES:
        raise ParameterError("scene", scene_name, f"must be one of {', '.join(SCENES)}")
    t_end = SCENES[scene_name].t_end if t_end is None else float(t_end)
    if reference is None:
        reference = "closed-form" if scene_name == "sphere" else "two-phase:1e-9"
    probe = build(scene_name, law="rolling", **overrides)  # validates the overrides
    runs = _expand(laws, eps_v, probe.params["eps_v"])
    for name, params in runs:  # every law's parameters are checked before any run
        _law_from(probe, name, params)
    records = []
    qkey = QUANTITY[scene_name][0]

    def run(name, params, is_ref=False):
        sc = build(scene_name, law="rolling", **overrides)
        law = _law_from(sc, name, params)
        sc.placements[0].law = law
        label = _label(law)
        kw = {}  # simulate caps the step at law.max_step_hint; cone_mu relaxes the check
        t0 = time.perf_counter()
        try:
            res = simulate(sc, t_end, rtol=rtol, atol=atol, method=method, **kw)
        except ParameterError as e:
            rec = _failed_record(scene_name, label, name, law.params(), e)
        else:
            rec = _record(scene_name, label, law, res, time.perf_counter() - t0)
            if results is not None:
                key, j = label, 2
                while key in results:
                    key, j = f"{label} #{j}", j + 1
                results[key] = res
        rec["reference"] = is_ref
        return rec

    ref_value = None
    if reference in ("none", "", None):
        pass
    elif reference == "coulomb":
        rec = _coulomb_record(scene_name, probe, t_end)
        ref_value = rec["value"]
        records.append(rec)
    elif reference == "closed-form":
        if scene_name != "sphere":
            raise ParameterError("reference", reference,
                                 "a closed form exists only for the sphere (sec. V); use "
                                 "e.g. 'two-phase:1e-9'")
        cf = sphere_closed_form(probe)
        ref_value = cf.slip_duration
        rec = _failed_record(scene_name, "closed form (sec. V)", "closed-form", {}, "")
        rec.update(status="exact", value=ref_value, slip_duration=ref_value,
                   path_max_deviation_m=0.0, reference=True)
        records.append(rec)
    else:
        name, params = parse_law_spec(reference)
        rec = run(name, params, is_ref=True)
        if rec["status"] != "completed":
            raise MultifricError(f"reference run {reference!r} did not complete: "
                                 f"{rec['status']} {rec['message']}")
        ref_value = rec["value"]
        records.append(rec)
    if records and progress:
        progress(records[0])
    for name, params in runs:
        rec = run(name, params)
        records.append(rec)
        if progress:
            progress(rec)
    for rec in records:
        v = rec["value"]
        if ref_value is None or v is None:
            rec["error"] = rec["error_pct"] = None
        else:
            rec["error"] = v - ref_value
            rec["error_pct"] = 100.0 * abs(v - ref_value) / abs(ref_value) if ref_value else None
    for rec in records:
        rec["reference_spec"] = reference
        rec["quantity"] = qkey
    return records


#: tolerances of ``reference="coulomb"`` (fixed, not the compared runs': converged to
#: 1e-6 deg in q1(5 s) on the mu_s = 0.25 rattleback, see tests/test_stickslip.py)
COULOMB_REF = {"rtol": 1e-10, "atol": 1e-12, "v_stop": 1e-9}


def _coulomb_record(scene_name, probe, t_end):
    """The exact-Coulomb reference (:mod:`multifric.benchmarks.coulomb`) as a record."""
    import numpy as np

    from .benchmarks.coulomb import CoulombReference
    law = make_law("classical", mu_s=probe.params["mu_s"], mu_k=probe.params["mu_k"])
    probe.placements[0].law = law
    t0 = time.perf_counter()
    ref = CoulombReference(probe, **COULOMB_REF).run(t_end)
    wall = time.perf_counter() - t0
    if ref.status != "completed":
        raise MultifricError(f"Coulomb reference did not complete: {ref.status}")
    from .rotation import quat_to_C
    C = quat_to_C(ref.y[-1, :4])
    delta = math.degrees(math.acos(max(-1.0, min(1.0, C[0, 0]))))
    sticks = [e[0] for e in ref.events if e[2] == "stick"]
    slip_dur = sticks[0] if sticks else None
    rec = _failed_record(scene_name, "Coulomb (exact, event-driven)", "coulomb",
                         {"mu_s": law.mu_s, "mu_k": law.mu_k, **COULOMB_REF}, "")
    rec.update(status="completed", t_final=float(ref.t[-1]), q1_deg=float(ref.q1_deg[-1]),
               delta_deg=delta, slip_duration=slip_dur, n_switches=len(ref.events),
               n_events=len(ref.events), nfev=ref.nfev, steps=None, wall_s=wall, total_s=wall,
               rtol=COULOMB_REF["rtol"], atol=COULOMB_REF["atol"], reference=True,
               n_sticks=ref.n_sticks, v_slip_max=float(np.max(ref.v_slip)))
    rec["value"] = rec[QUANTITY[scene_name][0]]
    return rec


# ---- formatting -------------------------------------------------------------
def _f(x, fmt):
    return "" if x is None else format(x, fmt)


def markdown(records, title=None) -> str:
    """The records of :func:`compare` as one markdown table."""
    if not records:
        return ""
    scene = records[0]["scene"]
    key, qlabel, unit = QUANTITY[scene]
    ref = records[0].get("reference_spec")
    # the laws' tolerances (a Coulomb reference runs at its own, COULOMB_REF: said apart)
    rt = next((r for r in records if r.get("rtol") and not r.get("reference")), {})
    rr = next((r for r in records if r.get("rtol") and r.get("reference")), None)
    at_ref = ("" if rr is None or (rr["rtol"], rr["atol"]) == (rt.get("rtol"), rt.get("atol"))
              else f" at rtol={_f(rr['rtol'], 'g')} atol={_f(rr['atol'], 'g')}")
    title = title or (f"### {scene}: laws compared (reference {ref}{at_ref}; "
                      f"rtol={_f(rt.get('rtol'), 'g')} atol={_f(rt.get('atol'), 'g')})")
    sphere = scene == "sphere"
    head = ["law", "parameters", "status", "q1 deg", "delta deg"]
    if sphere:
        head += ["slip duration s", "path dev m"]
    head += [f"{qlabel} error {unit}", "error %", "switches", "sticks", "nfev", "steps",
             "wall s"]
    lines = [title, "", "| " + " | ".join(head) + " |",
             "|" + "|".join(["---"] * 3 + ["---:"] * (len(head) - 3)) + "|"]
    for r in records:
        p = {k: v for k, v in (r.get("params") or {}).items()}
        ptxt = ", ".join(f"{k}={v:g}" for k, v in p.items() if isinstance(v, (int, float)))
        if r.get("switch_at") == "steps":
            ptxt += ", switch at steps"
        name = r["law"] + (" (reference)" if r.get("reference") else "")
        status = r["status"]
        if status == "not run":
            msg = r["message"]
            status = "not run: " + (msg if len(msg) <= 100 else msg[:97] + "...")
        row = [name, ptxt, status, _f(r["q1_deg"], ".6f"), _f(r["delta_deg"], ".6f")]
        if sphere:
            row += [_f(r["slip_duration"], ".9f"), _f(r["path_max_deviation_m"], ".2e")]
        err = "" if r.get("reference") else _f(r.get("error"), "+.3e")
        errp = "" if r.get("reference") else _f(r.get("error_pct"), ".2e")
        row += [err, errp, _f(r["n_switches"], "d"), _f(r.get("n_sticks"), "d"),
                _f(r["nfev"], ","), _f(r["steps"], ","),
                _f(r["wall_s"], ".3f")]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def to_json(records) -> str:
    """The records as a JSON document ``{"scene", "reference", "records"}``."""
    doc = {"scene": records[0]["scene"] if records else None,
           "reference": records[0].get("reference_spec") if records else None,
           "records": _jsonable(records)}
    return json.dumps(doc, indent=2) + "\n"


def write(records, json_path=None, md_path=None):
    """Write the table (markdown) and/or records (JSON), each atomically."""
    written = []
    if json_path:
        atomic_write_text(json_path, to_json(records))
        written.append(str(json_path))
    if md_path:
        atomic_write_text(md_path, markdown(records))
        written.append(str(md_path))
    return written
