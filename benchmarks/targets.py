"""Measure issue 6's speed targets (medians of repeats, warm) and print a markdown table.

Run:  python benchmarks/targets.py [repeats] [--cpu]

``--cpu`` measures the same split on this thread's CPU clock instead of the wall
clock (``Result.timing`` and ``Result.deferred_s`` are read from
``time.perf_counter`` in :mod:`multifric.integrator` and :mod:`multifric.result`,
which are pointed at ``time.thread_time`` for the runs): on a shared machine the
time a call spends descheduled then counts in no part, so the ratio whole /
integration is what the work costs.

Each row: the configuration, its error against a reference, nfev, and the
median wall time of the whole ``simulate()`` call (``Result.wall_s``: setup,
integration, output samples) over ``repeats`` warm runs (one untimed run first
pays any numba compilation), with the integration alone
(``Result.timing["integration"]``) and the ratio whole / integration beside it
(issue 13: <= 1.3 for the rolling rattleback and the sphere), the lower and
upper quartiles and the median of the per-call ratios (their spread on a shared
machine; the median pairs each call's whole time with its own integration), and
the median ratio with the work the call defers (``Result.deferred_s``: the
cone-peak refinement and the scene outputs, computed when first read).  The
README's performance table is this script's output.
"""

import statistics
import subprocess
import sys
import time

import multifric as mf

Q1_ROLLING_REF = 157.5726362439   # DOP853c rtol = atol = 1e-12 (multifric bench reference)
Q1_CONT_REF = 152.3145            # Radau5c / LSODAc tightest runs agree to 1e-4 deg


def timed(make, t_end, repeats, **kw):
    """(last Result, median whole call s, median integration s, (lower, upper) quartile
    of the per-call ratios whole / integration)."""
    mf.simulate(make(), t_end, **kw)  # warm-up (compilation)
    runs = [mf.simulate(make(), t_end, **kw) for _ in range(repeats)]
    ratios = sorted(r.wall_s / r.timing["integration"] for r in runs)
    q = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else ratios * 3   # q1, median, q3
    # what a reader of every field waits for: the call and the work it defers
    # (Result.deferred_s: cone-peak refinement, scene outputs), timed after the runs
    later = statistics.median((r.wall_s + r.finish().deferred_s) / r.timing["integration"]
                              for r in runs)
    return (runs[-1], statistics.median(r.wall_s for r in runs),
            statistics.median(r.timing["integration"] for r in runs), (q[0], q[1], q[-1], later))


def main(repeats=3):
    rows = []
    res, w, wi, sp = timed(lambda: mf.scenes.build("rattleback", law="rolling"), 5.0, repeats,
                           rtol=1e-5, atol=1e-5)
    rows.append(("rolling rattleback 5 s, DOP853c tol 1e-5", "<0.01 deg, <=25 ms, <=15,000 calls",
                 f"{abs(res.q1_deg[-1] - Q1_ROLLING_REF):.4f} deg", res.nfev, w, wi, sp))
    for tol in (1e-6, 1e-7):
        res, w, wi, sp = timed(lambda: mf.scenes.build("rattleback", law="continuous", eps_v=1e-5),
                               5.0, repeats, rtol=tol, atol=tol)
        rows.append((f"continuous eps_v=1e-5 rattleback, {res.method} tol {tol:g}",
                     "<0.05 deg, <=0.5 s", f"{abs(res.q1_deg[-1] - Q1_CONT_REF):.4f} deg",
                     res.nfev, w, wi, sp))
    worst = 0.0
    for k in range(1, 8):
        res, w, wi, sp = timed(lambda: mf.scenes.build("sphere", eps_v=10.0 ** -k), 1.0,
                               repeats, rtol=1e-10, atol=1e-10)
        worst = max(worst, w)
        rows.append((f"sphere eps_v=1e-{k}, DOP853c tol 1e-10", "<=5 ms",
                     f"{res.outputs['slip_duration_error_pct']:.3g} %", res.nfev, w, wi, sp))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "multifric.cli", "reproduce"], check=True,
                   capture_output=True)
    rows.append(("multifric reproduce (all rows, whole command)", "<=30 s", "", "",
                 time.perf_counter() - t0, None, None))
    print("| configuration | target | error | nfev | whole call (median) | integration | "
          "whole / integration | per-call ratio: quartiles (median) | with the deferred work |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    fmt = lambda w: f"{1e3 * w:.1f} ms" if w < 1 else f"{w:.2f} s"  # noqa: E731
    for name, target, err, nfev, w, wi, spread in rows:
        nf = f"{nfev:,}" if nfev != "" else ""
        integ = "" if wi is None else fmt(wi)
        ratio = "" if wi is None else f"{w / wi:.2f}"
        sp = "" if spread is None else f"{spread[0]:.2f}-{spread[2]:.2f} ({spread[1]:.2f})"
        later = "" if spread is None else f"{spread[3]:.2f}"
        print(f"| {name} | {target} | {err} | {nf} | {fmt(w)} | {integ} | {ratio} | {sp} | "
              f"{later} |")


def cpu_clock():
    """Make multifric.integrator's timing (the call's split) and multifric.result's
    (``Result.deferred_s``) read this thread's CPU clock."""
    import types
    from multifric import integrator, result
    integrator.time = types.SimpleNamespace(perf_counter=time.thread_time)
    result.time = types.SimpleNamespace(perf_counter=time.thread_time)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--cpu"]
    if "--cpu" in sys.argv[1:]:
        cpu_clock()
        print("(CPU time of this thread: time.thread_time)")
    main(int(args[0]) if args else 3)
