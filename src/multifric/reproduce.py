"""Re-run the paper's Tables 1-3 and print ours beside the paper's values.

Each table is a list of rows; each row is one simulation.  ``run_table``
returns records (dicts) and ``markdown`` formats them.  The paper's
numbers are quoted verbatim; Table 1 prints q1 as negative, but the
equations as printed (eqs 8, 18-20, 30-47) give positive q1 with the same
magnitudes, so magnitudes are compared (see the README).
"""

from __future__ import annotations

import json
import math
import os
import time

from .integrator import simulate
from .io import atomic_write_text
from .scenes import SCENES, build

__all__ = ["TABLES", "run_table", "markdown", "reproduce"]

# (label, law, overrides, paper value, paper calls, paper minutes, solver options)
TABLES = {
    "table1": {
        "title": "Table 1 - rattleback: q1(5 s), deg (paper prints q1 < 0; magnitudes compared)",
        "scene": "rattleback",
        "quantity": "|q1(5 s)|, deg",
        "rows": [
            ("eps_v=1e-3", "continuous", {"eps_v": 1e-3}, 8.47, 287491, 16.8, {}),
            ("eps_v=1e-4", "continuous", {"eps_v": 1e-4}, 116.18, 1051651, 80.0, {}),
            ("eps_v=5e-5", "continuous", {"eps_v": 5e-5}, 134.81, 1707426, 99.5, {}),
            ("eps_v=1e-5", "continuous", {"eps_v": 1e-5}, 152.32, 6798331, 396.0, {}),
            ("Rolling", "rolling", {}, 157.57, 90491, 4.3, {}),
        ],
    },
    "table2": {
        "title": "Table 2 - sleeping top: inclination delta(2 s), deg (two-phase law)",
        "scene": "sleeping-top",
        "quantity": "delta(2 s), deg",
        "rows": [
            ("eps_v=1e-1", "two-phase", {"eps_v": 1e-1}, 127.33, 26491, None, {}),
            ("eps_v=1e-3", "two-phase", {"eps_v": 1e-3}, 118.89, 26838, None, {}),
            ("eps_v=1e-5", "two-phase", {"eps_v": 1e-5}, 114.67, 25936, None, {}),
            ("eps_v=1e-7", "two-phase", {"eps_v": 1e-7}, 114.59, 25996, None, {}),
        ],
    },
    "table3": {
        "title": "Table 3 - sphere: error in slip duration, % (two-phase law, closed form t*)",
        "scene": "sphere",
        "quantity": "slip-duration error, %",
        "rows": [
            (f"eps_v=1e-{k}", "two-phase", {"eps_v": 10.0 ** -k}, v, c, None, {})
            for k, v, c in [(1, 4.05, 6001), (2, 0.70, 6806), (3, 0.096, 6906), (4, 0.013, 6931),
                            (5, 0.0017, 6961), (6, 0.00022, 6971), (7, 0.00001, 6996)]
        ],
    },
}

#: tolerances used for every reproduction row (rtol = atol)
REPRO_TOL = {"rolling": 1e-10, "two-phase": 1e-10, "continuous": 1e-8, "classical": 1e-10}


def _value(table: str, res) -> float:
    if table == "table1":
        return abs(res.q1_deg[-1])
    if table == "table2":
        return float(res.delta_deg[-1, 0])
    return res.outputs.get("slip_duration_error_pct", math.nan)


def run_table(table: str, progress=None) -> list:
    """Run every row of ``table``; returns a list of records (dicts)."""
    spec = TABLES[table]
    scene_name = spec["scene"]
    t_end = SCENES[scene_name].t_end
    out = []
    for label, law, ov, paper, calls, minutes, opts in spec["rows"]:
        sc = build(scene_name, law=law, **ov)
        tol = REPRO_TOL[law]
        t0 = time.perf_counter()
        res = simulate(sc, t_end, rtol=tol, atol=tol, **opts)
        total = time.perf_counter() - t0
        ours = _value(table, res)
        rec = {
            "table": table, "row": label, "law": law, "scene": scene_name, "params": ov,
            "paper": paper, "ours": ours,
            "diff": (ours - paper) if math.isfinite(ours) else None,
            "paper_calls": calls, "paper_minutes": minutes,
            "nfev": res.nfev, "steps": res.steps, "events": res.n_events,
            "wall_s": res.waited_s, "total_s": total, "method": res.method, "rtol": tol,
            "status": res.status,
        }
        if table == "table3":
            rec["path_max_deviation_m"] = res.outputs.get("path_max_deviation_m")
        out.append(rec)
        if progress:
            progress(rec)
    return out


def markdown(table: str, records: list) -> str:
    """Format records of ``table`` as a markdown table."""
    spec = TABLES[table]
    lines = [f"### {spec['title']}", "",
             "| row | law | paper | ours | ours - paper | paper calls | nfev | steps | events | "
             "method | wall s | paper min |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|"]
    for r in records:
        d = "" if r["diff"] is None else f"{r['diff']:+.3g}"
        pm = "" if r["paper_minutes"] is None else f"{r['paper_minutes']:g}"
        lines.append(
            f"| {r['row']} | {r['law']} | {r['paper']:g} | {r['ours']:.6g} | {d} | "
            f"{r['paper_calls']:,} | {r['nfev']:,} | {r['steps']:,} | {r['events']} | "
            f"{r['method']} {r['rtol']:g} | {r['wall_s']:.3f} | {pm} |")
    return "\n".join(lines) + "\n"


def reproduce(tables=("table1", "table2", "table3"), out=None, progress=None) -> dict:
    """Run ``tables``; write ``DIR/tableN.md`` and ``DIR/reproduce.json`` if ``out``."""
    results = {}
    for tb in tables:
        results[tb] = run_table(tb, progress=progress)
    if out is not None:
        os.makedirs(out, exist_ok=True)
        for tb, recs in results.items():
            atomic_write_text(os.path.join(out, f"{tb}.md"), markdown(tb, recs))
        atomic_write_text(os.path.join(out, "reproduce.json"), json.dumps(results, indent=2) + "\n")
    return results
