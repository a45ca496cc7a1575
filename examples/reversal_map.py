"""The rattleback's reversal map: which initial spins u1 reverse, over the product of inertia I23.

Run:  python examples/reversal_map.py [--u1 N] [--i23 N] [--data FILE.parquet] [--png FILE]
                                      [--scheduler ADDRESS]

A sweep of the paper's rattleback (sec. III.C, two-phase law, t_end 5 s,
tolerances 1e-9) over the initial spin u1 (rad/s) and the central product of
inertia I23 (kg m^2), all other parameters the paper's: the same sweep as

    multifric sweep rattleback --grid u1=-6:6:25 --grid I23=-4e-5:4e-5:21

Draws two maps side by side into ``--png`` (default docs/reversal_map.png):
the sign of the final spin rate q1-dot (eq. 18) and the time of the first
spin reversal (blank: none within 5 s).  The default grid, 25 x 21 = 525 runs,
took 113 s on the 2 cores of the development machine while it was shared
(load average 9); the rows are kept in ``--data`` (default
results/reversal_map.parquet), so a second call only redraws.

Prints what the map shows: for |I23| >= 1.2e-5 kg m^2 every spin ends in the
direction the sign of I23 prefers (negative for I23 > 0, positive for
I23 < 0), whatever its initial sign; nearer I23 = 0 the reversal takes
longer than 5 s and most spins keep their initial sign.
"""

import argparse
import os
import sys

import multifric as mf
from multifric import sweep as sw


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--u1", type=int, default=25, help="u1 values in -6..6 rad/s (default 25)")
    ap.add_argument("--i23", type=int, default=21, help="I23 values in -4e-5..4e-5 kg m^2 (default 21)")
    ap.add_argument("--data", default=os.path.join("results", "reversal_map.parquet"),
                    help="the sweep's dataset (default results/reversal_map.parquet, ignored "
                    "by git)")
    ap.add_argument("--png", default=os.path.join("docs", "reversal_map.png"), help="the picture")
    ap.add_argument("--scheduler", default=None, help="a running Dask scheduler (default: local)")
    a = ap.parse_args()
    print(f"{a.u1 * a.i23} rattleback runs of 5 s (~30 s on 2 cores; a progress bar on a "
          f"terminal) ...", file=sys.stderr, flush=True)
    df = mf.sweep("rattleback", grid={"u1": f"-6:6:{a.u1}", "I23": f"-4e-5:4e-5:{a.i23}"},
                  out=a.data, scheduler=a.scheduler, overwrite=True)
    ok = df[df["status"] == "completed"]
    print(f"{len(df)} runs ({df.attrs['computed']} computed, {df.attrs['reused']} reused), "
          f"{len(ok)} completed, wall {df.attrs['elapsed_s']:.1f} s")
    print(f"cost: nfev {int(ok['nfev'].sum()):,}, steps {int(ok['steps'].sum()):,}, "
          f"integration {ok['wall_s'].sum():.1f} s, run total {ok['total_s'].sum():.1f} s")
    for sign, n in ok["spin_sign_final"].value_counts().sort_index().items():
        print(f"final spin sign {int(sign):+d}: {n} runs")
    print(f"reversed within 5 s: {int(ok['spin_reversal_t'].notna().sum())} runs")
    strong = ok["I23"].abs() >= 1.2e-5 - 1e-12
    for label, sel in (("I23 >= +1.2e-5", strong & (ok["I23"] > 0)),
                       ("I23 <= -1.2e-5", strong & (ok["I23"] < 0))):
        signs = sorted(set(ok.loc[sel, "spin_sign_final"].astype(int)))
        print(f"{label}: {int(sel.sum())} runs, final spin signs {signs}")
    weak = ok[~strong & (ok["u1"] != 0)]
    kept = int((weak["spin_sign_final"] == weak["u1"].apply(lambda v: 1.0 if v > 0 else -1.0)).sum())
    print(f"|I23| < 1.2e-5, u1 != 0: {kept} of {len(weak)} runs keep their initial spin sign")

    from matplotlib.figure import Figure
    fig = Figure(figsize=(11, 4.3), dpi=110)
    ax1, ax2 = fig.subplots(1, 2)
    sw.plot(df, "spin_sign_final", x="u1", y="I23", ax=ax1,
            title="sign of the final spin rate q1-dot (t = 5 s)")
    sw.plot(df, "spin_reversal_t", x="u1", y="I23", ax=ax2,
            title="first spin reversal, s (blank: none)")
    for ax in (ax1, ax2):
        ax.set_xlabel("initial spin u1, rad/s")
        ax.set_ylabel("product of inertia I23, kg m^2")
    fig.suptitle(f"rattleback (sec. III.C), two-phase law: {len(df)} runs")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.png)), exist_ok=True)
    fig.savefig(a.png)
    print(f"wrote {a.png}")


if __name__ == "__main__":   # required: Dask's worker processes are spawned
    main()
