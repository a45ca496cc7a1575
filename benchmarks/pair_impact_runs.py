"""Whole runs of random frictional body-pair impacts (issue 10): wall-time distribution.

Draws N cases from the whole-run Hypothesis property's own strategy
(``pair_case`` in tests/properties/test_pair_impact_properties.py: e_n in [0, 1],
e_n = 0 half the time, a 10 ms run after the first touch), reproducibly (Hypothesis
``seed``, generate phase only), runs each with ``multifric.contact.simulate`` under a
wall-clock limit, and prints the wall-time distribution (median, 95 %, max), the nfev
and event-count distributions, the status counts and the property's invariants
(E + E_diss drift <= 1e-9, every impulse in its cone).  The slowest draws are saved
as JSON (``--save``) so that they can be replayed (``--replay FILE``).

``--compare`` runs every draw twice in the same process, first with the two
post-impact fixes off - ``island.stiff_slips`` returning no contact (every segment by
DOP853) and ``island.SLOW_STOP_FROM_REST = False`` (a slip stop below v_dir keeps
slipping): the code paths of a476e40 - then on, and prints both distributions and the
largest difference of the final states.

Run:  python benchmarks/pair_impact_runs.py [N=200] [--seed 0] [--limit 60]
          [--save slow.json] [--top 10] [--replay slow.json] [--compare]
"""
import argparse
import json
import math
import signal
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "properties"))

import multifric as mf  # noqa: E402
from test_pair_impact_properties import GAP, _scene, pair_case  # noqa: E402


def draws(n, seed):
    """``n`` cases of the property's strategy, the same for the same seed."""
    from hypothesis import Phase, given, settings
    from hypothesis import seed as hseed
    out = []

    @hseed(seed)
    @settings(max_examples=n, phases=[Phase.generate], database=None, deadline=None)
    @given(pair_case())
    def collect(c):
        out.append(c)

    collect()
    return out


def to_json(c):
    return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in c.items()}


def from_json(d):
    return {k: (np.array(v) if isinstance(v, list) else v) for k, v in d.items()}


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout()


def run_one(c, limit):
    """One whole run: wall s, status, nfev, events, steps, whether the invariants hold and
    the final state."""
    sc = _scene(c)
    mu = {p.name: p.law.mu_s for p in sc.pairs} | {sc.body_pairs[0].name:
                                                   sc.body_pairs[0].law.mu_s}
    t0 = time.perf_counter()
    signal.setitimer(signal.ITIMER_REAL, limit)
    try:
        res = mf.contact.simulate(sc, GAP / c["U"] + 0.01)
    except _Timeout:
        return dict(wall=time.perf_counter() - t0, status="timeout", nfev=-1, events=-1,
                    steps=-1, ok=False, message=f"over {limit:g} s", y=None)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    wall = time.perf_counter() - t0
    ok = res.status in ("completed", "painleve") and res.energy_drift <= 1e-9
    scale_P = max(c["ma"], c["mb"]) * (c["U"] + float(np.linalg.norm(c["vt"])) + 1.0)
    for ev in res.events_of("impact"):
        for name, P in ev.info.get("impulses", {ev.contact: ev.info["impulse"]}).items():
            ok &= bool(P[0] >= -1e-12 * scale_P and math.hypot(P[1], P[2])
                       <= mu[name] * P[0] * (1 + 1e-9) + 1e-12 * scale_P)
    return dict(wall=wall, status=res.status, nfev=res.nfev, events=res.n_events,
                steps=res.steps, ok=bool(ok), message=res.message,
                y=res.y[-1] if res.y.size else None, t_final=res.t_final)


def q(a, p):
    return float(np.percentile(a, p)) if len(a) else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="?", type=int, default=200, help="number of draws")
    ap.add_argument("--seed", type=int, default=0, help="Hypothesis seed of the draws")
    ap.add_argument("--limit", type=float, default=60.0, help="wall-clock limit a run, s")
    ap.add_argument("--save", help="write the slowest draws (and their costs) as JSON")
    ap.add_argument("--top", type=int, default=10, help="how many slow draws to save/print")
    ap.add_argument("--replay", help="run the draws of a --save file instead")
    ap.add_argument("--compare", action="store_true",
                    help="each draw with the stiff-slip switch off, then on")
    a = ap.parse_args()
    signal.signal(signal.SIGALRM, _alarm)
    if a.replay:
        cases = [from_json(d["case"]) for d in json.loads(Path(a.replay).read_text())]
    else:
        cases = draws(a.n, a.seed)
    mf.contact.simulate(_scene(cases[0]), 1e-4)            # warm-up (imports, caches)
    import multifric.contact.island as isl
    on = isl.stiff_slips
    modes = [("off", lambda model, y: []), ("on", on)] if a.compare else [("on", on)]
    rows = {m: [] for m, _ in modes}
    for i, c in enumerate(cases):
        for m, fn in modes:
            isl.stiff_slips = fn
            isl.SLOW_STOP_FROM_REST = m == "on"
            r = run_one(c, a.limit)
            r["i"] = i
            rows[m].append(r)
            if r["wall"] > 2.0 or not r["ok"]:
                print(f"  draw {i} [{m}]: {r['wall']:.2f} s, {r['status']}, nfev {r['nfev']:,}, "
                      f"events {r['events']}, {c['spec']}, ok={r['ok']}", flush=True)
    isl.stiff_slips, isl.SLOW_STOP_FROM_REST = on, True
    src = f"replay of {a.replay}" if a.replay else f"seed {a.seed}"
    for m, _ in modes:
        report(rows[m], f"{len(cases)} runs ({src}, limit {a.limit:g} s), fixes {m}")
    if a.compare:
        dy, diff = 0.0, 0
        for r0, r1 in zip(rows["off"], rows["on"]):
            if r0["y"] is not None and r1["y"] is not None and r0["t_final"] == r1["t_final"]:
                d = float(np.max(np.abs(r0["y"] - r1["y"])))
                dy = max(dy, d)
                diff += d > 0
        print(f"final states: {diff} of {len(cases)} runs differ, max |dy| {dy:.2e} "
              f"(SI units of the state)")
    if a.save:
        slow = sorted(rows[modes[0][0]], key=lambda r: -r["wall"])[:a.top]
        Path(a.save).write_text(json.dumps(
            [dict(cost={k: v for k, v in r.items() if k != "y"}, case=to_json(cases[r["i"]]))
             for r in slow], indent=1, default=float))


def report(rows, title):
    w = np.array([r["wall"] for r in rows])
    nf = np.array([r["nfev"] for r in rows if r["nfev"] >= 0])
    ne = np.array([r["events"] for r in rows if r["events"] >= 0])
    st = {}
    for r in rows:
        st[r["status"]] = st.get(r["status"], 0) + 1
    print(title + f", total {w.sum():.1f} s wall")
    print(f"  wall s: median {q(w, 50):.3f}  95% {q(w, 95):.3f}  max {w.max():.3f}  "
          f"(> 2 s: {int((w > 2).sum())}, > 5 s: {int((w > 5).sum())})")
    print(f"  nfev:   median {q(nf, 50):,.0f}  95% {q(nf, 95):,.0f}  max {nf.max():,}")
    print(f"  events: median {q(ne, 50):,.0f}  95% {q(ne, 95):,.0f}  max {ne.max():,}")
    print(f"  status: {st};  invariants hold: {sum(r['ok'] for r in rows)}/{len(rows)}")
    for r in [r for r in rows if r["status"] not in ("completed", "painleve")]:
        print(f"  draw {r['i']} {r['status']}: {r['message'][:300]}")
    slow = sorted(rows, key=lambda r: -r["wall"])[:5]
    print("  slowest: " + ", ".join(f"#{r['i']} {r['wall']:.2f} s nfev {r['nfev']:,}"
                                    for r in slow))


if __name__ == "__main__":
    main()
