"""``multifric compare`` for the contact engine's scenes (issue 9): friction laws side by side.

A law spec replaces the law of **every** contact pair of the scene, keeping
each pair's own coefficients:

* ``coulomb`` - exact Coulomb with true sticking, ``Coulomb(mu_s, mu_k)``;
* ``regularised:EPS`` (or ``continuous:EPS``) - ``-mu_k tau1 v/(|v| + EPS)``,
  EPS in m/s (a bare ``regularised`` takes each ``eps_v`` given, default 1e-2);
* ``frictionless`` - ``mu = 0``.

Each record holds the law, status, the scene's own outputs (its closed-form
comparisons where it has one, e.g. the tippe top's turn-over times), the
events by kind and the cost (nfev, steps, events, wall time, E + E_diss drift).
Body-body pairs (issue 10's impact scenes) keep their own laws.
"""

from __future__ import annotations

import json
import math

from ..errors import ParameterError
from ..io import atomic_write_text

__all__ = ["DEFAULT_LAWS", "parse_spec", "compare_contact", "markdown", "write"]

DEFAULT_LAWS = ("coulomb", "regularised:1e-1", "regularised:1e-2")


def parse_spec(spec: str, eps_v=None):
    """``[(label, make(pair_law) -> law)]`` for one spec (a bare regularised: one per eps_v)."""
    from .friction import Coulomb, Regularised, frictionless
    s = str(spec).strip()
    name, _, val = s.partition(":")
    name = name.strip().lower()
    if name == "coulomb" and not val:
        return [("coulomb", lambda lw: Coulomb(lw.mu_s, lw.mu_k))]
    if name == "frictionless" and not val:
        return [("frictionless", lambda lw: frictionless())]
    if name in ("regularised", "regularized", "continuous"):
        if val:
            try:
                eps = [float(val)]
            except ValueError:
                raise ParameterError("--laws", spec, "regularised:EPS needs a number EPS, m/s")
        else:
            eps = list(eps_v) if eps_v else [1e-2]
        out = []
        for e in eps:
            if not (math.isfinite(e) and e > 0):
                raise ParameterError("--laws", spec, f"eps_v = {e!r} must be a finite number > 0")
            out.append((f"regularised:{e:g}", lambda lw, e=e: Regularised(lw.mu_k, e)))
        return out
    raise ParameterError("--laws", spec, "contact scenes take coulomb | regularised:EPS | "
                                         "frictionless")


def compare_contact(scene_name, laws=DEFAULT_LAWS, eps_v=None, t_end=None, rtol=1e-10,
                    atol=1e-12, overrides=None, progress=None, results=None) -> list:
    """Run the contact scene once per law; returns one record per run.

    ``results`` (a dict), when given, receives ``{label: ContactResult}``.
    """
    from . import scenes as cs
    from . import simulate
    specs = [x for spec in laws for x in parse_spec(spec, eps_v)]    # all errors first
    if not specs:
        raise ParameterError("--laws", laws, "must name at least one law")
    recs = []
    for label, make in specs:
        sc = cs.build(scene_name, **(overrides or {}))
        for p in sc.pairs:
            p.law = make(p.law)
        T = t_end if t_end is not None else sc.t_end
        res = simulate(sc, T, rtol=rtol, atol=atol)
        outs = sc.outputs(res)
        kinds = {}
        for e in res.events:
            kinds[e.kind] = kinds.get(e.kind, 0) + 1
        rec = {"scene": scene_name, "law": label, "status": res.status, "message": res.message,
               "t_end": T, "rtol": rtol, "atol": atol, "nfev": res.nfev, "steps": res.steps,
               "events": res.n_events, "event_kinds": kinds, "wall_s": res.wall_s,
               "energy_drift": res.energy_drift,
               "outputs": {k: (float(v) if isinstance(v, (int, float)) and not isinstance(v, bool)
                               else v) for k, v in outs.items()
                           if v is None or isinstance(v, (int, float, str))},
               "first_events": [e.to_dict() for e in res.events[:20]]}
        recs.append(rec)
        if results is not None:
            results[label] = res
        if progress:
            progress(rec)
    return recs


def _fmt(v):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return f"{v:.9g}"
    return str(v)


def markdown(recs) -> str:
    if not recs:
        return ""
    keys = list(dict.fromkeys(k for r in recs for k in r["outputs"]))
    r0 = recs[0]
    head = ["law", "status"] + keys + ["events", "nfev", "steps", "wall s", "E + E_diss drift"]
    lines = [f"### {r0['scene']}: laws compared (contact engine; t_end {r0['t_end']:g} s, "
             f"rtol={r0['rtol']:g} atol={r0['atol']:g})", "",
             "| " + " | ".join(head) + " |", "|" + "|".join(["---"] * 2 + ["---:"] * (len(head) - 2)) + "|"]
    for r in recs:
        ev = ", ".join(f"{k} {v}" for k, v in r["event_kinds"].items()) or "-"
        row = [r["law"], r["status"]] + [_fmt(r["outputs"].get(k)) for k in keys] + [
            ev, f"{r['nfev']:,}", f"{r['steps']:,}", f"{r['wall_s']:.3f}", f"{r['energy_drift']:.1e}"]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def write(recs, json_path=None, md_path=None):
    out = []
    if json_path:
        atomic_write_text(json_path, json.dumps({"scene": recs[0]["scene"] if recs else None,
                                                 "records": recs}, indent=2, default=float) + "\n")
        out.append(json_path)
    if md_path:
        atomic_write_text(md_path, markdown(recs))
        out.append(md_path)
    return out
