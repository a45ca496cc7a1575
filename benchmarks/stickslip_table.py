"""Issue 15's acceptance table: every law against the exact-Coulomb reference.

Run:  python benchmarks/stickslip_table.py [--t-end 5] [--out FILE.md] [--convergence]

The rattleback of Table 1 with low friction, mu_s = 0.25 / mu_k = 0.2 and
mu_s = mu_k = 0.2, 5 s.  For each friction pair: the exact-Coulomb reference
(:class:`multifric.benchmarks.coulomb.CoulombReference`, rtol 1e-10,
v_stop 1e-9 m/s), then every cell of the acceptance --

* ``coulomb-two-phase`` at eps_v = 1e-5, 1e-6, 1e-7,
* the classical law at eps1 = 1e-5, 1e-6, 1e-7 (eps2 = 2 eps1) with
  ``eps_t = eps1/10`` (the transition follows the slip), and as Ref. 6
  prints it (fixed direction v0 up to eps2),

each at rtol = atol = 1e-9 (``simulate``'s default) and 1e-10 -- and the
paper's Fig. 4 law (``two-phase``) at eps_v = 1e-5, 1e-6, 1e-7 (rtol 1e-9)
with its error.  Columns: q1(t_end), error against the reference, stick
count (slip -> stick switches; the reference's beside it), nfev, the most
phase switches of the contact within ``CHATTER_WINDOW`` s, and whether the
cell meets issue 15's target (|error| <= 0.005 deg and the same stick
count).  The README's stick-slip table is this script's output.

``--convergence`` prints instead the reference's convergence in its step
size: the reference at rtol 1e-8 ... 1e-11 (mean step ``t_end / n_steps``)
and at v_stop 1e-8 ... 1e-10, q1 and its difference from the finest run.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

import multifric as mf
from multifric.benchmarks.coulomb import CoulombReference
from multifric.integrator import CHATTER_WINDOW
from multifric.laws import ClassicalKaneLevinson, CoulombTwoPhase, TwoPhase
from multifric.scenes import build

PAIRS = ((0.25, 0.2), (0.2, 0.2))
EPS = (1e-5, 1e-6, 1e-7)
RTOLS = (1e-9, 1e-10)
TARGET_DEG = 0.005      # issue 15's acceptance target


def scene(mu_s, mu_k, law=None):
    sc = build("rattleback", law="rolling", mu_s=mu_s, mu_k=mu_k)
    sc.placements[0].law = law if law is not None else ClassicalKaneLevinson(mu_s, mu_k)
    return sc


def sticks(res):
    return sum(1 for e in res.events if e.to_phase == "stick" and e.from_phase != "stick")


def max_switches(res):
    """Most phase switches of contact 0 within CHATTER_WINDOW s."""
    ts = np.array([e.t for e in res.events if e.from_phase != e.to_phase])
    if ts.size == 0:
        return 0
    return int((np.searchsorted(ts, ts + CHATTER_WINDOW) - np.arange(ts.size)).max())


def cells(mu_s, mu_k):
    for eps in EPS:
        for rtol in RTOLS:
            yield "coulomb-two-phase", f"eps_v={eps:g}", rtol, CoulombTwoPhase(mu_s, mu_k, eps)
    for eps in EPS:
        for rtol in RTOLS:
            yield ("classical eps_t=eps1/10", f"eps1={eps:g}", rtol,
                   ClassicalKaneLevinson(mu_s, mu_k, eps, 2 * eps, eps_t=eps / 10))
    for eps in EPS:
        for rtol in RTOLS:
            yield ("classical (Ref. 6, fixed v0)", f"eps1={eps:g}", rtol,
                   ClassicalKaneLevinson(mu_s, mu_k, eps, 2 * eps))
    for eps in EPS:
        yield "two-phase (Fig. 4)", f"eps_v={eps:g}", 1e-9, TwoPhase(mu_s, mu_k, eps)


def table(mu_s, mu_k, t_end, out):
    t0 = time.perf_counter()
    ref = CoulombReference(scene(mu_s, mu_k), rtol=1e-10, atol=1e-12, v_stop=1e-9).run(t_end)
    q_ref = ref.q1_deg[-1]
    out(f"\n### mu_s = {mu_s:g}, mu_k = {mu_k:g}: q1({t_end:g} s), deg\n")
    out(f"Coulomb reference (rtol 1e-10, v_stop 1e-9 m/s): q1 = {q_ref:.6f} deg, "
        f"{ref.n_sticks} sticks, nfev {ref.nfev:,}, {ref.n_steps:,} steps, "
        f"{time.perf_counter() - t0:.0f} s\n")
    out("| law | eps | rtol | q1 | error | sticks | nfev | max switches / 1 us | target |")
    out("|---|---|---:|---:|---:|---:|---:|---:|---|")
    n_bad = 0
    for name, eps, rtol, law in cells(mu_s, mu_k):
        res = mf.simulate(scene(mu_s, mu_k, law), t_end, rtol=rtol, atol=rtol)
        err = res.q1_deg[-1] - q_ref
        ok = res.status == "completed" and abs(err) <= TARGET_DEG and sticks(res) == ref.n_sticks
        paper = name.startswith(("two-phase", "classical (Ref. 6"))   # known misses
        if not ok and name.startswith(("coulomb-two-phase", "classical eps_t")):
            n_bad += 1
        out(f"| {name} | {eps} | {rtol:g} | {res.q1_deg[-1]:.6f} | {err:+.2e} | "
            f"{sticks(res)} / {ref.n_sticks} | {res.nfev:,} | {max_switches(res)} | "
            f"{'met' if ok else ('not met (expected)' if paper else 'NOT MET')} |")
    return n_bad


def convergence(mu_s, mu_k, t_end, out):
    out(f"\n### Reference convergence, mu_s = {mu_s:g}, mu_k = {mu_k:g}: q1({t_end:g} s)\n")
    out("| rtol | v_stop, m/s | steps | mean step, s | q1, deg | minus finest | sticks | nfev |")
    out("|---:|---:|---:|---:|---:|---:|---:|---:|")
    runs = [(r, 1e-9) for r in (1e-8, 1e-9, 1e-10, 1e-11)] + [(1e-10, 1e-8), (1e-10, 1e-10)]
    res = {k: CoulombReference(scene(mu_s, mu_k), rtol=k[0], atol=k[0] * 1e-2,
                               v_stop=k[1]).run(t_end) for k in runs}
    fin = res[(1e-11, 1e-9)].q1_deg[-1]
    for (rtol, vs), r in res.items():
        out(f"| {rtol:g} | {vs:g} | {r.n_steps:,} | {t_end / r.n_steps:.2e} | "
            f"{r.q1_deg[-1]:.7f} | {r.q1_deg[-1] - fin:+.1e} | {r.n_sticks} | {r.nfev:,} |")


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--out", default=None, help="also write the tables to this markdown file")
    ap.add_argument("--convergence", action="store_true",
                    help="only the reference's convergence in rtol (step size) and v_stop")
    a = ap.parse_args(argv)
    lines = []

    def out(s):
        print(s, flush=True)
        lines.append(s)
    n_bad = 0
    for mu_s, mu_k in PAIRS:
        if a.convergence:
            convergence(mu_s, mu_k, a.t_end, out)
        else:
            n_bad += table(mu_s, mu_k, a.t_end, out)
    if a.out:
        with open(a.out, "w") as f:
            f.write("\n".join(lines) + "\n")
    return 1 if n_bad else 0


if __name__ == "__main__":
    sys.exit(main())
