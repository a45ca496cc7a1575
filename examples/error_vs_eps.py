"""The continuous law's error over eps_v and the solver tolerance, for the sphere and the rattleback, with cost.

Run:  python examples/error_vs_eps.py [--eps 1e-2,1e-3,1e-4,1e-5] [--tol 1e-6,1e-8,1e-10]
                                      [--png FILE] [--data DIR] [--scheduler ADDRESS]

Two sweeps of the continuous friction law (eq. 5) over eps_v (m/s) x the
solver tolerance (rtol = atol), given as a table of samples:

* the sphere of sec. V, error = the largest distance, m, between the
  simulated contact path and the closed form's (sec. V, ``path_max_deviation_m``);
* the rattleback of sec. III.C, error = |q1(5 s) - q1_ref| in degrees, the
  reference a two-phase run with eps_v = 1e-9 m/s at tolerance 1e-10 (the
  reference of ``multifric compare``), made here in-process.

Prints one markdown table per scene (error, nfev, steps, wall time of the
integration) and draws error and cost (nfev) against eps_v, one line per
tolerance, into ``--png`` (default docs/error_vs_eps.png).  The rows are
kept in ``--data`` (results/error_vs_eps_sphere.parquet, ..._rattleback.parquet), so
a second call only redraws.  The defaults, 12 runs per scene, took 62 s on
the 2 shared cores of the development machine (the rattleback at small eps_v
and tolerance 1e-10: 5-10 s a run).

What it shows (measured): the error is the law's, not the solver's.  The
sphere's path error is 0.239 s x eps_v at every tolerance (2.4e-6 m at
eps_v = 1e-5); the rattleback's q1(5 s) is off by 5.3 deg at eps_v = 1e-5 and
by 41-149 deg above (1e-4 .. 1e-2; the creep changes when the spin reverses), the same
to 0.001 deg at tolerances 1e-6..1e-10, while tolerance 1e-10 costs 2.6-4.9x
the evaluations of 1e-6 (sphere: 1.2-2.4x).
"""

import argparse
import os
import sys

import multifric as mf


def table(df, err, unit):
    lines = [f"| eps_v m/s | tol | error {unit} | nfev | steps | wall s | status |",
             "|---:|---:|---:|---:|---:|---:|---|"]
    for r in df.sort_values(["eps_v", "rtol"], ascending=[False, False]).to_dict("records"):
        lines.append(f"| {r['eps_v']:.0e} | {r['rtol']:.0e} | {r[err]:.3e} | {int(r['nfev']):,} | "
                     f"{int(r['steps']):,} | {r['wall_s']:.3f} | {r['status']} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--eps", default="1e-2,1e-3,1e-4,1e-5", help="eps_v values, m/s")
    ap.add_argument("--tol", default="1e-6,1e-8,1e-10", help="tolerances (rtol = atol)")
    ap.add_argument("--png", default=os.path.join("docs", "error_vs_eps.png"))
    ap.add_argument("--data", default="results", help="directory of the sweeps' datasets "
                    "(default results/, ignored by git)")
    ap.add_argument("--scheduler", default=None, help="a running Dask scheduler (default: local)")
    a = ap.parse_args()
    eps = [float(x) for x in a.eps.split(",")]
    tol = [float(x) for x in a.tol.split(",")]
    samples = [{"eps_v": e, "rtol": t, "atol": t} for e in eps for t in tol]

    sys.stdout.reconfigure(line_buffering=True)    # each table as it is done, in a pipe too
    ref = mf.simulate(mf.scenes.build("rattleback", eps_v=1e-9), 5.0, rtol=1e-10, atol=1e-10)
    q1_ref = float(ref.q1_deg[-1])
    print(f"rattleback reference (two-phase, eps_v=1e-9, tol 1e-10): q1(5 s) = {q1_ref:.6f} deg, "
          f"nfev {ref.nfev:,}, wall {ref.wall_s:.3f} s")

    results = {}
    for scene in ("sphere", "rattleback"):
        print(f"{scene}: {len(samples)} runs of the continuous law (the rattleback's: ~20-40 s "
              f"on 2 cores) ...", file=sys.stderr, flush=True)
        df = mf.sweep(scene, samples=samples, law="continuous", scheduler=a.scheduler,
                      out=os.path.join(a.data, f"error_vs_eps_{scene}.parquet"), overwrite=True)
        if scene == "rattleback":
            df["q1_error_deg"] = (df["q1_final_deg"] - q1_ref).abs()
            err, unit = "q1_error_deg", "deg"
        else:
            err, unit = "path_max_deviation_m", "m"
        results[scene] = (df, err, unit)
        print(f"\n### {scene}, continuous law: error vs eps_v and tolerance "
              f"({df.attrs['elapsed_s']:.1f} s on {df.attrs['n_workers']} workers)\n")
        print(table(df, err, unit))

    from matplotlib.figure import Figure
    fig = Figure(figsize=(10, 7), dpi=110)
    axes = fig.subplots(2, 2, sharex=True)
    styles = ["o-", "s--", "^:", "v-."]
    for j, (scene, (df, err, unit)) in enumerate(results.items()):
        for k, t in enumerate(tol):
            d = df[(df["rtol"] == t) & (df["status"] == "completed")].sort_values("eps_v")
            axes[0, j].loglog(d["eps_v"], d[err], styles[k % 4], label=f"tol {t:.0e}", mfc="none")
            axes[1, j].loglog(d["eps_v"], d["nfev"], styles[k % 4], label=f"tol {t:.0e}", mfc="none")
        axes[0, j].set_ylabel(f"error, {unit}")
        axes[0, j].set_title(f"{scene}: " + ("contact path vs closed form" if scene == "sphere"
                                             else "q1(5 s) vs two-phase eps_v=1e-9"))
        axes[1, j].set_ylabel("cost: RHS evaluations (nfev)")
        axes[1, j].set_xlabel("eps_v, m/s")
        axes[0, j].legend()
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.png)), exist_ok=True)
    fig.savefig(a.png)
    print(f"\nwrote {a.png}")


if __name__ == "__main__":   # required: Dask's worker processes are spawned
    main()
