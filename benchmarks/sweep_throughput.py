"""Sweep throughput: runs per second with 1 and 2 Dask workers, overhead per run.

Run:  python benchmarks/sweep_throughput.py [--sphere N] [--rattleback N] [--repeats K] [--out DIR]

For a sphere sweep (u5 x mu_k, ~20 ms a run) and a rattleback sweep (u1 x I23,
~75 ms a run) it measures

* in-process: the same runs one after another in this process
  (``multifric.sweep.run_one``, kernels already loaded) -> runs/s of one core;
* a LocalCluster (loopback) of 1 and of 2 worker processes, kernels loaded in
  every worker before the clock starts (``client.run``): the whole
  ``multifric.sweep`` call (Parquet part files written as batches finish)
  -> runs/s, the speed-up of 2 workers over 1, and the overhead per run,
  ``elapsed * workers / runs - in-process seconds per run`` (scheduling,
  serialisation, the Parquet writes, idle tail), and the same against the
  runs' own time measured inside the workers (``total_s``), which is less
  sensitive to other load on the machine;
* the same with one run per task (``batch_size=1``) -> what batching saves.

It prints a markdown table and the machine's load (``uptime``) before and
after; every figure is the fastest of ``--repeats`` (default 3) timings.
Timings on a shared machine are noisy: compare only ratios measured in the
same run, on an idle machine (an estimated 5 minutes there).  ``--out DIR`` also writes sweep_throughput.md/.json there.
"""

import argparse
import json
import logging
import os
import subprocess
import tempfile
import time


def uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "uptime unavailable: " + str(os.getloadavg())


def grids(n_sphere, n_rb):
    import numpy as np
    k = max(2, int(round(np.sqrt(n_sphere))))
    sphere = {"u5": list(np.linspace(1.0, 8.0, k)), "mu_k": list(np.linspace(0.2, 0.33, max(1, n_sphere // k)))}
    k = max(2, int(round(np.sqrt(n_rb))))
    rb = {"u1": list(np.linspace(-6.0, 6.0, k)), "I23": list(np.linspace(-4e-5, 4e-5, max(1, n_rb // k)))}
    return {"sphere": sphere, "rattleback": rb}


def warm(scene_name):
    """Load the kernels a scene's runs need in this process; seconds taken."""
    import multifric as mf
    from multifric.sweep import _warm_up
    t0 = time.perf_counter()
    _warm_up(None, mf.scenes.build(scene_name), "auto")
    return time.perf_counter() - t0


def in_process(scene, grid, repeats):
    from multifric.sweep import _Spec, grid_runs, run_one
    runs = grid_runs(grid)
    spec = _Spec(scene, None, None, 1e-9, 1e-9, "auto", None, {}, runs, list(grid))
    warm(scene)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        rows = [run_one(spec.light(), p) for p in runs]
        best = min(best, time.perf_counter() - t0)
        assert all(r["status"] == "completed" for r in rows), [r["message"] for r in rows]
    return len(runs), best


def on_cluster(scene, grid, n_workers, batch_size, repeats):
    import distributed
    import multifric as mf
    with distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                  silence_logs=logging.ERROR) as cluster, \
            distributed.Client(cluster, set_as_default=False) as client:
        load = client.run(warm, scene)           # kernel load, once per worker
        best = None
        for _ in range(repeats):                 # the fastest of `repeats` sweeps
            with tempfile.TemporaryDirectory() as d:
                t0 = time.perf_counter()
                df = mf.sweep(scene, grid=grid, client=client, out=os.path.join(d, "b.parquet"),
                              batch_size=batch_size, progress=False)
                el = time.perf_counter() - t0
            assert df.attrs["complete"] and (df["status"] == "completed").all()
            if best is None or el < best[1]:
                best = (len(df), el, df.attrs["batch_size"], max(load.values()),
                        float(df["total_s"].sum()))
        return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sphere", type=int, default=400, help="sphere runs (default 400)")
    ap.add_argument("--rattleback", type=int, default=120, help="rattleback runs (default 120)")
    ap.add_argument("--repeats", type=int, default=3, help="best of this many (default 3)")
    ap.add_argument("--out", default=None, help="write sweep_throughput.md/.json here")
    a = ap.parse_args()
    before = uptime()
    print(f"load before: {before}", flush=True)
    recs = []
    for scene, grid in grids(a.sphere, a.rattleback).items():
        n, el0 = in_process(scene, grid, a.repeats)
        base = {"scene": scene, "runs": n, "in_process_s_per_run": el0 / n,
                "in_process_runs_per_s": n / el0}
        print(f"{scene}: in-process {n / el0:.1f} runs/s", flush=True)
        for nw, bs in ((1, None), (2, None), (2, 1)):
            n, el, used_bs, load_s, inner = on_cluster(scene, grid, nw, bs, a.repeats)
            r = dict(base, workers=nw, batch_size=used_bs, elapsed_s=el, runs_per_s=n / el,
                     overhead_s_per_run=el * nw / n - el0 / n,
                     worker_s_per_run=inner / n,
                     overhead_vs_worker_s_per_run=(el * nw - inner) / n, kernel_load_s=load_s)
            recs.append(r)
            print(f"  {nw} worker(s), {used_bs} run(s)/task: {n / el:.1f} runs/s "
                  f"(overhead {1e3 * r['overhead_s_per_run']:.2f} ms/run vs in-process, "
                  f"{1e3 * r['overhead_vs_worker_s_per_run']:.2f} ms/run vs the runs' own time "
                  f"in the workers; kernel load {load_s:.1f} s/worker)", flush=True)
    after = uptime()
    lines = [f"load before: `{before}`", f"load after: `{after}`", "",
             "| scene | runs | workers | runs/task | runs/s | in-process runs/s | "
             "speed-up vs 1 worker | overhead ms/run vs in-process | "
             "overhead ms/run vs in-worker run time | kernel load s/worker |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in recs:
        one = next(x for x in recs if x["scene"] == r["scene"] and x["workers"] == 1)
        r["speedup_vs_1"] = r["runs_per_s"] / one["runs_per_s"]
        lines.append(f"| {r['scene']} | {r['runs']} | {r['workers']} | {r['batch_size']} | "
                     f"{r['runs_per_s']:.1f} | {r['in_process_runs_per_s']:.1f} | "
                     f"{r['speedup_vs_1']:.2f} | {1e3 * r['overhead_s_per_run']:.2f} | "
                     f"{1e3 * r['overhead_vs_worker_s_per_run']:.2f} | {r['kernel_load_s']:.1f} |")
    text = "\n".join(lines) + "\n"
    print()
    print(text)
    if a.out:
        os.makedirs(a.out, exist_ok=True)
        with open(os.path.join(a.out, "sweep_throughput.md"), "w") as f:
            f.write(text)
        with open(os.path.join(a.out, "sweep_throughput.json"), "w") as f:
            json.dump({"load_before": before, "load_after": after, "records": recs}, f, indent=2)


if __name__ == "__main__":   # required: Dask's worker processes are spawned
    main()
