"""Pictures of issue 11's torque laws: the tippe top with and without Contensou spin
friction (theta(t)) and Euler's disk settling under rolling resistance.

``python -m multifric.contact.spin_figures DIR`` writes ``tippe_top_contensou.png`` and
``eulers_disk.png`` (needs matplotlib) and prints each run's cost and numbers.
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np

__all__ = ["write_figures"]


def write_figures(out: str, disk_rtol: float = 1e-8) -> list:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import scenes, simulate
    from .scenes import eulers_disk, tippe_top
    os.makedirs(out, exist_ok=True)
    paths = []
    fig, ax = plt.subplots(figsize=(6, 3.4))
    for lab, kw, T in (("exact Coulomb, true sticking", {}, 2.5),
                       ("Coulomb-Contensou, r_c = 0.5 mm", dict(r_c=5e-4), 2.5)):
        sc = scenes.build("tippe-top", **kw)
        res = simulate(sc, T, rtol=1e-8, atol=1e-10)
        o = sc.outputs(res)
        print(f"tippe-top {lab}: {res.status}, nfev {res.nfev}, wall {res.wall_s:.1f} s, {o}")
        ax.plot(res.t, np.degrees(tippe_top.theta(res)), label=lab)
    ax.axhline(90.0, color="k", lw=0.5)
    ax.set(xlabel="t (s)", ylabel="theta (deg)", title="tippe top: tilt of the symmetry axis")
    ax.legend(fontsize=8)
    fig.tight_layout()
    p = os.path.join(out, "tippe_top_contensou.png")
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)

    sc = scenes.build("eulers-disk")
    res = simulate(sc, eulers_disk.T_END, rtol=disk_rtol, atol=disk_rtol * 1e-2)
    o = sc.outputs(res)
    print(f"eulers-disk: {res.status}, nfev {res.nfev}, steps {res.steps}, wall "
          f"{res.wall_s:.1f} s, {o}")
    al, Om = eulers_disk.state(res)
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.4))
    ax[0].plot(res.t, np.degrees(al), lw=0.8, label="simulated")
    if o["n_fit"] is not None:
        tt = np.linspace(0.0, o["t0_fit"], 400)
        ax[0].plot(tt, np.degrees(o["c_fit"] * (o["t0_fit"] - tt) ** o["n_fit"]), "--",
                   label=f"fit c (t0 - t)^n, n = {o['n_fit']:.3f} ({o['fit_range_deg'][0]:g}-"
                         f"{o['fit_range_deg'][1]:g} deg)")
        ax[0].plot(tt, np.degrees(o["c_predicted"] * (o["t0_fit"] - tt) ** 2), ":",
                   label="closed form, n = 2")
    ax[0].set(xlabel="t (s)", ylabel="alpha (deg)", title=f"Euler's disk: inclination ({res.status})")
    ax[0].legend(fontsize=7)
    ax[1].plot(res.t, Om, lw=0.8)
    ax[1].set(xlabel="t (s)", ylabel="Omega (rad/s)", title="precession rate")
    fig.tight_layout()
    p = os.path.join(out, "eulers_disk.png")
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
    return paths


if __name__ == "__main__":
    for p in write_figures(sys.argv[1] if len(sys.argv) > 1 else "docs/figures"):
        print(p)
