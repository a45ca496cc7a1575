"""Stick-slip on the low-friction rattleback: the laws against exact Coulomb friction.

Run:  python examples/stickslip_coulomb.py  [T_END] [--out DIR]

The rattleback of Table 1 with mu_s = 0.25, mu_k = 0.2 sticks and slips
about 35 times in 5 s.  This runs the exact-Coulomb reference
(:mod:`multifric.benchmarks.coulomb`), the paper's Fig. 4 law (``two-phase``),
the Coulomb-converging two-phase law (``coulomb-two-phase``) and the
classical law, prints q1(T_END), the error against the reference, the number
of sticks and nfev, and with ``--out DIR`` draws ``stickslip_divergence.png``
(slip speed, required vs applied friction and the q1 error near the first divergence,
t ~ 0.2477 s) and ``stickslip_q1.png`` (q1 over the whole run).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

import multifric as mf
from multifric.benchmarks.coulomb import CoulombReference
from multifric.laws import ClassicalKaneLevinson, CoulombTwoPhase, TwoPhase
from multifric.scenes import build

MU_S, MU_K = 0.25, 0.2


def scene(law):
    sc = build("rattleback", law="rolling", mu_s=MU_S, mu_k=MU_K)
    sc.placements[0].law = law
    return sc


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("t_end", nargs="?", type=float, default=5.0)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    t_eval = np.linspace(0.0, a.t_end, int(a.t_end * 2000) + 1)
    # each line as it is computed, also into a pipe or a log (not at the end)
    sys.stdout.reconfigure(line_buffering=True)
    print("the exact Coulomb reference (event-driven, rtol 1e-10; ~5-15 s), then three "
          "laws ...", file=sys.stderr, flush=True)
    ref = CoulombReference(scene(ClassicalKaneLevinson(MU_S, MU_K)), rtol=1e-10, atol=1e-12,
                           v_stop=1e-9).run(a.t_end, t_eval=t_eval)
    laws = {"two-phase (Fig. 4), eps_v=1e-5": TwoPhase(MU_S, MU_K, 1e-5),
            "coulomb-two-phase, eps_v=1e-5": CoulombTwoPhase(MU_S, MU_K, 1e-5),
            "classical, eps1=1e-5": ClassicalKaneLevinson(MU_S, MU_K, 1e-5, 2e-5)}
    runs = {}
    print(f"{'law':34s} {'q1(t_end) deg':>14s} {'error deg':>11s} {'sticks':>6s} {'nfev':>9s}")
    print(f"{'Coulomb (exact reference)':34s} {ref.q1_deg[-1]:14.6f} {'':>11s} "
          f"{ref.n_sticks:6d} {ref.nfev:9d}")
    for name, law in laws.items():
        res = mf.simulate(scene(law), a.t_end, rtol=1e-9, atol=1e-9, t_eval=t_eval)
        runs[name] = res
        st = sum(1 for e in res.events if e.to_phase == "stick" and e.from_phase != "stick")
        print(f"{name:34s} {res.q1_deg[-1]:14.6f} {res.q1_deg[-1] - ref.q1_deg[-1]:+11.2e} "
              f"{st:6d} {res.nfev:9d}")
    if a.out:
        plot(Path(a.out), ref, runs)


def plot(out, ref, runs):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out.mkdir(parents=True, exist_ok=True)
    colors = {"two-phase": "C3", "coulomb-two-phase": "C0", "classical": "C2"}

    def col(name):
        return colors[name.split(" ")[0].split(",")[0]]

    win = (ref.t > 0.235) & (ref.t < 0.262)
    fig, ax = plt.subplots(3, 1, figsize=(7.5, 8.5), sharex=True)
    ax[0].semilogy(ref.t[win], np.maximum(ref.v_slip[win], 1e-9), "k-", lw=2.5, alpha=0.4,
                   label="Coulomb (exact)")
    for name, res in runs.items():
        w = (res.t > 0.235) & (res.t < 0.262)
        ax[0].semilogy(res.t[w], np.maximum(res.v_slip[w, 0], 1e-9), color=col(name), lw=1,
                       label=name)
    ax[0].axhline(1e-5, color="gray", ls=":", lw=0.8)
    ax[0].set_ylabel("slip speed |v|, m/s")
    ax[0].legend(fontsize=7, loc="lower left")

    def ratio(F):
        return np.hypot(F[..., 1], F[..., 2]) / (MU_S * F[..., 0])
    ax[1].plot(ref.t[win], ratio(ref.tau_stick[win]), "k--", lw=1, label="Coulomb: required")
    ax[1].plot(ref.t[win], ratio(ref.tau[win]), "k-", lw=2.5, alpha=0.4,
               label="Coulomb: applied")
    for name, res in runs.items():
        w = (res.t > 0.235) & (res.t < 0.262)
        ax[1].plot(res.t[w], ratio(res.tau[w, 0]), color=col(name), lw=1,
                   label=f"{name.split(',')[0]}: applied")
    ax[1].axhline(1.0, color="gray", ls=":", lw=0.8)
    ax[1].axhline(MU_K / MU_S, color="gray", ls=":", lw=0.8)
    ax[1].set_ylabel("|F_t| / (mu_s tau1)")
    ax[1].set_ylim(0, 1.6)
    ax[1].legend(fontsize=7, loc="upper right")
    for name, res in runs.items():
        w = (res.t > 0.235) & (res.t < 0.262)
        qr = np.interp(res.t[w], ref.t, ref.q1_deg)
        ax[2].plot(res.t[w], res.q1_deg[w] - qr, color=col(name), lw=1, label=name)
    ax[2].set_ylabel("q1 - q1(Coulomb), deg")
    ax[2].set_xlabel("t, s")
    fig.suptitle("Rattleback, mu_s = 0.25, mu_k = 0.2: first divergence (t ~ 0.2477 s)\n"
                 "Coulomb sticks at 0.76 mu_s tau1; the Fig. 4 law creeps", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "stickslip_divergence.png", dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    ax.plot(ref.t, ref.q1_deg, "k-", lw=3, alpha=0.35, label="Coulomb (exact)")
    for name, res in runs.items():
        ax.plot(res.t, res.q1_deg[:, 0] if res.q1_deg.ndim > 1 else res.q1_deg,
                color=col(name), lw=1, label=name)
    ax.set_xlabel("t, s")
    ax.set_ylabel("q1, deg")
    ax.legend(fontsize=7)
    ax.set_title("q1 over the run: the Fig. 4 law ends 12.9 deg off", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "stickslip_q1.png", dpi=110)
    plt.close(fig)
    print(f"wrote {out / 'stickslip_divergence.png'}, {out / 'stickslip_q1.png'}")


if __name__ == "__main__":
    main()
