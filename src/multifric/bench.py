"""``multifric bench``: speed against error for each scene, law, formulation and solver.

For every configuration a ladder of tolerances (rtol = atol) is run against
a tight reference (rtol = atol = 1e-12 for the rattleback; the closed form
of sec. V for the sphere), recording the error, RHS evaluations, steps,
events and the wall time of the whole :func:`~multifric.simulate` call
(``Result.waited_s``: setup, integration, output samples and the deferred
cone peak and scene outputs; median of
``repeats`` runs, after one warm-up run that also pays any one-time compile),
with the integration's share beside it.  Results go to a markdown
table, a JSON file and a log-log PNG of error against wall time (one curve
per law/solver/formulation); the Pareto front is printed.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import time

from .integrator import simulate
from .io import atomic_write_text
from .scenes import SCENES, build, sphere_closed_form

__all__ = ["CONFIGS", "run_bench", "markdown", "pareto", "plot", "main_bench"]

# scene -> list of (law, overrides, method, formulation)
CONFIGS = {
    "rattleback": [
        ("rolling", {}, "DOP853c", "reduced"),
        ("rolling", {}, "DOP853c", "unified"),
        ("rolling", {}, "DOP853", "reduced"),
        ("continuous", {"eps_v": 1e-5}, "Radau5c", "reduced"),
        ("continuous", {"eps_v": 1e-5}, "LSODAc", "reduced"),
    ],
    "sphere": [
        ("two-phase", {"eps_v": 1e-5}, "DOP853c", "reduced"),
        ("two-phase", {"eps_v": 1e-5}, "DOP853c", "unified"),
        ("two-phase", {"eps_v": 1e-5}, "DOP853", "reduced"),
    ],
}
LADDER = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
STIFF = ("Radau5c", "LSODAc")
STIFF_LADDER = (1e-5, 1e-6, 1e-7, 1e-8)   # the continuous law at eps_v = 1e-5: 0.3-2 s a run
QUICK_LADDER = (1e-5, 1e-7, 1e-9)
REF_TOL = 1e-12
#: pseudo-scene name of the contact engine's tables (multifric.contact.bench, issue 9)
CONTACTS = "contacts"


def _quantity(scene, res):
    if scene == "rattleback":
        return float(res.q1_deg[-1])
    return res.outputs.get("slip_duration") or math.nan


def _reference(scene, law, ov):
    """(value, how) of the tight reference."""
    sc = build(scene, law=law, **ov)
    if scene == "sphere":
        return sphere_closed_form(sc).slip_duration, "closed form"
    if law == "continuous":   # stiff: the compiled Radau IIA at 1e-10 (1e-12 is ~100k steps)
        res = simulate(sc, SCENES[scene].t_end, rtol=1e-10, atol=1e-10, method="Radau5c")
        return _quantity(scene, res), "Radau5c rtol=atol=1e-10"
    res = simulate(sc, SCENES[scene].t_end, rtol=REF_TOL, atol=REF_TOL, method="DOP853c")
    return _quantity(scene, res), f"rtol=atol={REF_TOL:g}"


def run_bench(scenes=("rattleback", "sphere"), quick=False, repeats=3, progress=None) -> list:
    """Run the bench; returns one record (dict) per configuration and tolerance."""
    ladder = QUICK_LADDER if quick else LADDER
    recs = []
    refs = {}
    for scene in scenes:
        for law, ov, method, form in CONFIGS[scene]:
            if quick and method in STIFF:
                continue
            key = (scene, law, tuple(sorted(ov.items())))
            if key not in refs:
                refs[key] = _reference(scene, law, ov)
            ref, how = refs[key]
            for tol in (STIFF_LADDER if method in STIFF else ladder):
                if method == "DOP853" and tol < 1e-8 and quick:
                    continue
                walls = []
                integ = []
                res = None
                for rep in range(repeats + 1):  # first run: warm-up
                    sc = build(scene, law=law, **ov)
                    res = simulate(sc, SCENES[scene].t_end, rtol=tol, atol=tol, method=method,
                                   formulation=form, check=False)
                    if rep:
                        walls.append(res.waited_s)   # the call + deferred outputs
                        integ.append(res.timing.get("integration", res.wall_s))
                val = _quantity(scene, res)
                err = abs(val - ref)
                unit = "deg"
                if scene == "sphere":
                    err, unit = 100.0 * err / ref, "%"
                r = {"scene": scene, "law": law, "params": ov, "method": method,
                     "formulation": form, "tol": tol, "value": val, "reference": ref,
                     "reference_kind": how, "error": err, "error_unit": unit,
                     "nfev": res.nfev, "steps": res.steps, "events": res.n_events,
                     "event_evals": res.n_event_evals, "wall_s": statistics.median(walls),
                     "integration_s": statistics.median(integ),
                     "repeats": repeats, "status": res.status}
                recs.append(r)
                if progress:
                    progress(r)
    return recs


def _label(r):
    p = ",".join(f"{k}={v:g}" for k, v in r["params"].items())
    return f"{r['law']}{'(' + p + ')' if p else ''} {r['method']} {r['formulation']}"


def markdown(recs) -> str:
    lines = ["| scene | law / solver / formulation | tol | error | nfev | steps | events | "
             "event evals | wall ms (median, whole call) | of which integration ms |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in recs:
        lines.append(f"| {r['scene']} | {_label(r)} | {r['tol']:.0e} | {r['error']:.3g} "
                     f"{r['error_unit']} | {r['nfev']:,} | {r['steps']:,} | {r['events']} | "
                     f"{r['event_evals']:,} | {1e3 * r['wall_s']:.2f} | "
                     f"{1e3 * r.get('integration_s', r['wall_s']):.2f} |")
    return "\n".join(lines) + "\n"


def pareto(recs) -> list:
    """Per scene, the records no other record beats in both error and wall time."""
    out = []
    for scene in dict.fromkeys(r["scene"] for r in recs):
        rs = [r for r in recs if r["scene"] == scene]
        for r in rs:
            if not any((o["error"] <= r["error"] and o["wall_s"] < r["wall_s"]) or
                       (o["error"] < r["error"] and o["wall_s"] <= r["wall_s"]) for o in rs):
                out.append(r)
    return sorted(out, key=lambda r: (r["scene"], r["wall_s"]))


def plot(recs, path):
    """Log-log error against wall time, one panel per scene, one curve per label."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scenes = list(dict.fromkeys(r["scene"] for r in recs))
    fig, axes = plt.subplots(1, len(scenes), figsize=(6 * len(scenes), 4.5), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        rs = [r for r in recs if r["scene"] == scene]
        for lab in dict.fromkeys(_label(r) for r in rs):
            pts = sorted((r["wall_s"], max(r["error"], 1e-16)) for r in rs if _label(r) == lab)
            ax.loglog([1e3 * p[0] for p in pts], [p[1] for p in pts], "o-", label=lab)
        ax.set_xlabel("wall time per simulate() call, ms (median)")
        ax.set_ylabel(f"error, {rs[0]['error_unit']}")
        ax.set_title(f"{scene}: error vs wall time")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main_bench(scenes, quick=False, out=None, repeats=3, stream=None) -> list:
    """Run, write ``DIR/bench.md``, ``bench.json``, ``bench.png``; print the Pareto front.

    ``"contacts"`` among ``scenes`` adds the contact engine's tables
    (:mod:`multifric.contact.bench`: cost per RHS against islands and feet, and
    every contact scene's cost), written to ``bench_contacts.md`` / ``.json``.
    """
    import sys
    stream = stream or sys.stdout
    t0 = time.perf_counter()

    def prog(r):
        print(f"  {r['scene']:<10} {_label(r):<45} tol {r['tol']:.0e}  err {r['error']:.3g} "
              f"{r['error_unit']}  nfev {r['nfev']:,}  {1e3 * r['wall_s']:.2f} ms",
              file=sys.stderr, flush=True)

    paper = [s for s in scenes if s != CONTACTS]
    recs = run_bench(paper, quick=quick, repeats=repeats, progress=prog) if paper else []
    md = markdown(recs) if recs else ""
    if recs:
        print(md, file=stream)
        print("Pareto front (no other run has both smaller error and less wall time):",
              file=stream)
        for r in pareto(recs):
            print(f"  {r['scene']:<10} {_label(r):<45} tol {r['tol']:.0e}  err {r['error']:.3g} "
                  f"{r['error_unit']}  {1e3 * r['wall_s']:.2f} ms", file=stream)
    crecs = []
    if CONTACTS in scenes:   # issue 9: the contact engine's cost tables (contact/bench.py)
        from .contact.bench import markdown as cmarkdown, run_contact_bench

        def cprog(r):
            print(f"  contacts {r['table']:<8} " + "  ".join(
                f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                for k, v in r.items() if k not in ("table", "event_kinds")),
                file=sys.stderr, flush=True)
        crecs = run_contact_bench(quick=quick, repeats=repeats, progress=cprog)
        cmd = cmarkdown(crecs)
        print(cmd, file=stream)
    if out:
        os.makedirs(out, exist_ok=True)
        if recs:
            atomic_write_text(os.path.join(out, "bench.md"), md)
            atomic_write_text(os.path.join(out, "bench.json"), json.dumps(recs, indent=2) + "\n")
            try:
                print(f"wrote {plot(recs, os.path.join(out, 'bench.png'))}", file=stream)
            except ImportError:
                print("matplotlib not installed: no plot", file=stream)
        if crecs:
            atomic_write_text(os.path.join(out, "bench_contacts.md"), cmd)
            atomic_write_text(os.path.join(out, "bench_contacts.json"),
                              json.dumps(crecs, indent=2) + "\n")
            print(f"wrote {os.path.join(out, 'bench_contacts.md')}", file=stream)
    print(f"bench wall time {time.perf_counter() - t0:.1f} s", file=stream)
    return recs + crecs
