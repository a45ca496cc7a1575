"""The contact engine's rows of ``multifric bench`` (issue 9; issue 10's impact scenes).

Three tables, each a list of records (dicts) and its markdown:

* :func:`islands` - seconds per right-hand side against the number of
  independent spheres rolling on one plane (1, 10, 100).  Each body is its
  own island (``_Model.rhs`` solves one small eq. 28 per body), so the cost
  per sphere should not grow with their number; the record at 100 carries
  ``per_sphere_ratio`` = (cost per sphere at 100) / (cost per sphere at 10),
  linear within 20 % when it lies in [0.8, 1.2];
* :func:`feet` - seconds per right-hand side of one stool on 1..8 sticking
  spherical feet (4+ feet are redundant: the SVD solve of a rank-deficient
  Schur matrix);
* :func:`scene_costs` - every scene of the contact-scene registry
  (:data:`multifric.contact.scenes.SCENES`, so a scene added there appears
  here without an edit) at its defaults and ``t_end``: nfev, steps, events,
  wall time of the whole :func:`~multifric.contact.simulate` call, energy
  drift and status.

Per-RHS timings are the least of 7 timings (the islands' three sizes
interleaved); scene wall times the median of ``repeats`` runs after one
warm-up.  They are numpy timings on a possibly shared machine: compare them
as ratios within one run.
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np

__all__ = ["islands", "feet", "scene_costs", "markdown", "run_contact_bench", "spheres_scene"]

N_SPHERES = (1, 10, 100)
N_FEET = tuple(range(1, 9))
QUICK_T_END = 0.2       # s: --quick runs each scene this long (or its t_end if shorter)


def spheres_scene(n: int):
    """``n`` spheres (r 0.1 m, 1 kg) rolling side by side on one ground plane, 0.5 m apart."""
    from . import CompositeBody, ContactScene, Coulomb, SpherePart
    sc = ContactScene(name=f"{n} spheres")
    sc.add_plane("ground")
    for i in range(n):
        b = CompositeBody([SpherePart(0.1, name="ball")], mass=1.0, inertia=(4e-3,) * 3,
                          name=f"s{i}")
        w = 3.0 + 0.01 * i
        sc.add(b, position=(0.1, 0.0, 0.5 * i), velocity=(0.0, 0.0, 0.1 * w),
               omega=(0.0, -w, 0.0), law=Coulomb(0.5, 0.4))   # rolls along n3: v + w x (-r n1) = 0

    return sc


def ready(sc):
    """(model, state) with the engine's own mode search done at t = 0."""
    from .engine import _event_at, _Model
    from .result import ContactResult
    from .system import Tolerances
    m = _Model(sc, Tolerances())
    y = sc.initial_state()
    res = ContactResult(sc)
    for b in range(sc.nb):
        y = _event_at(m, None, b, y, 0.0, res, cause=None, initial=True)
    return m, y


def _time_rhs(m, y, calls: int) -> float:
    t0 = time.perf_counter()
    for _ in range(calls):
        m.rhs(0.0, y)
    return (time.perf_counter() - t0) / calls


def per_rhs(sc, calls: int, repeats: int = 7) -> float:
    """Least seconds per ``_Model.rhs`` call over ``repeats`` timings, at the initial mode."""
    m, y = ready(sc)
    m.rhs(0.0, y)
    return min(_time_rhs(m, y, calls) for _ in range(max(repeats, 1)))


def islands(quick=False, repeats=7) -> list:
    """Cost per RHS of 1, 10, 100 independent rolling spheres.

    The three sizes are timed interleaved (1, 10, 100, 1, 10, 100, ...) and
    each keeps its least time: on a shared machine, sequential medians put
    whatever load came and went on one size only (seen as 1.3-1.5x at 100).
    """
    calls = 100 if quick else 1000
    models = {n: ready(spheres_scene(n)) for n in N_SPHERES}
    best = {n: math.inf for n in N_SPHERES}
    for n, (m, y) in models.items():
        m.rhs(0.0, y)
    for _ in range(max(repeats, 1)):
        for n, (m, y) in models.items():
            best[n] = min(best[n], _time_rhs(m, y, max(2, calls // n)))
    recs = []
    for n, (m, y) in models.items():
        closed = int(sum(len(m.closed_list(b)) for b in range(m.scene.nb)))
        recs.append({"table": "islands", "n_spheres": n, "closed_contacts": closed,
                     "s_per_rhs": best[n], "s_per_sphere": best[n] / n})
    by = {r["n_spheres"]: r for r in recs}
    by[100]["per_sphere_ratio"] = by[100]["s_per_sphere"] / by[10]["s_per_sphere"]
    by[100]["linear_within_20pct"] = bool(0.8 <= by[100]["per_sphere_ratio"] <= 1.2)
    return recs


def feet(quick=False, repeats=7) -> list:
    from . import scenes as cs
    calls = 20 if quick else 200
    recs = []
    for nf in N_FEET:
        sc = cs.build("stool", nfeet=nf, alpha=10.0)
        m, y = ready(sc)
        sol = m.solve(0, y)[2]
        t = per_rhs(sc, calls, repeats)
        recs.append({"table": "feet", "n_feet": nf, "closed": len(m.closed_list(0)),
                     "sticking": sum(1 for _, ph, _ in m.closed_list(0) if ph == 1),
                     "redundant": bool(sol.redundant), "s_per_rhs": t})
    return recs


def scene_costs(quick=False, repeats=1, names=None) -> list:
    """One record per registered contact scene (defaults, its t_end; --quick: <= 0.2 s)."""
    from . import simulate
    from . import scenes as cs
    recs = []
    for name in (names or list(cs.SCENES)):
        sc = cs.build(name)
        T = min(sc.t_end, QUICK_T_END) if quick else sc.t_end
        walls, res = [], None
        for rep in range(repeats + 1):      # the first run warms up
            sc = cs.build(name)
            res = simulate(sc, T)
            if rep:
                walls.append(res.wall_s)
        kinds = {}
        for e in res.events:
            kinds[e.kind] = kinds.get(e.kind, 0) + 1
        recs.append({"table": "scenes", "scene": name, "t_end": T, "status": res.status,
                     "nfev": res.nfev, "steps": res.steps, "events": res.n_events,
                     "event_kinds": kinds, "wall_s": statistics.median(walls),
                     "energy_drift": res.energy_drift, "repeats": repeats})
    return recs


def markdown(recs) -> str:
    out = []
    isl = [r for r in recs if r["table"] == "islands"]
    if isl:
        out += ["Cost per RHS against the number of independent spheres on one plane "
                "(each its own island):", "",
                "| spheres | closed contacts | ms per RHS | us per sphere | per sphere vs at 10 |",
                "|---:|---:|---:|---:|---:|"]
        p10 = next((r["s_per_sphere"] for r in isl if r["n_spheres"] == 10), None)
        for r in isl:
            rat = f"{r['s_per_sphere'] / p10:.2f}" if p10 else "-"
            out.append(f"| {r['n_spheres']} | {r['closed_contacts']} | {1e3 * r['s_per_rhs']:.3f} "
                       f"| {1e6 * r['s_per_sphere']:.1f} | {rat} |")
        last = isl[-1]
        if "per_sphere_ratio" in last:
            out += ["", f"per-sphere cost at 100 / at 10 = {last['per_sphere_ratio']:.2f}: "
                        f"{'linear within 20 %' if last['linear_within_20pct'] else 'NOT linear within 20 %'}"]
        out.append("")
    ft = [r for r in recs if r["table"] == "feet"]
    if ft:
        out += ["Cost per RHS of one stool against its number of feet (alpha = 10 deg; "
                "the 1-foot stool topples, its foot slipping):", "",
                "| feet | closed | sticking | redundant | us per RHS | / 1 foot |",
                "|---:|---:|---:|---|---:|---:|"]
        t1 = ft[0]["s_per_rhs"]
        for r in ft:
            out.append(f"| {r['n_feet']} | {r['closed']} | {r['sticking']} | {'yes' if r['redundant'] else 'no'} "
                       f"| {1e6 * r['s_per_rhs']:.1f} | {r['s_per_rhs'] / t1:.2f} |")
        out.append("")
    sc = [r for r in recs if r["table"] == "scenes"]
    if sc:
        out += ["Contact scenes (defaults, rtol 1e-10, atol 1e-12; wall time of the whole "
                "simulate call):", "",
                "| scene | t_end s | status | nfev | steps | events | event kinds | wall s | "
                "E + E_diss drift |", "|---|---:|---|---:|---:|---:|---|---:|---:|"]
        for r in sc:
            kinds = ", ".join(f"{k} {v}" for k, v in r["event_kinds"].items()) or "-"
            out.append(f"| {r['scene']} | {r['t_end']:g} | {r['status']} | {r['nfev']:,} | "
                       f"{r['steps']:,} | {r['events']} | {kinds} | {r['wall_s']:.3f} | "
                       f"{r['energy_drift']:.1e} |")
        out.append("")
    return "\n".join(out)


def run_contact_bench(quick=False, repeats=3, progress=None) -> list:
    """All three tables (``repeats`` timed runs per scene, 5 medians per RHS point)."""
    recs = []
    for part in (islands(quick), feet(quick),
                 scene_costs(quick, repeats=1 if quick else repeats)):
        for r in part:
            if progress:
                progress(r)
        recs += part
    return recs
