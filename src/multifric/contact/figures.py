"""Compact pictures of the contact scenes (issue 9): angle and contact forces against time.

``python -m multifric.contact.figures DIR`` writes ``contact_ladder.png`` and
``contact_tippe_top.png`` (needs matplotlib, the ``figures`` extra).
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np

__all__ = ["write_figures"]


def write_figures(out: str) -> list:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import scenes, simulate
    from .scenes import ladder, tippe_top
    os.makedirs(out, exist_ok=True)
    paths = []
    # ladder: frictionless and with friction, angle and the four normal forces
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.2))
    for lab, kw, ls in (("frictionless", dict(mu1=0.0, mu2=0.0, theta0=20.0), "-"),
                        ("mu1 = 0.3, mu2 = 0.2", dict(theta0=40.0), "--")):
        sc = scenes.build("ladder", **kw)
        res = simulate(sc, 1.5)
        th = np.degrees(ladder.theta_of(res))
        ax[0].plot(res.t, th, ls, label=lab)
        for c, col in (("ladder/left:a@floor", "C0"), ("ladder/left:b@wall", "C3"),
                       ("ladder/left:b@floor", "C2")):
            ax[1].plot(res.t, res.tau[:, res.k(c), 0], ls, color=col,
                       label=f"{c.split('/')[1]} ({lab})" if ls == "-" else None)
    ax[0].axhline(math.degrees(math.acos(2 / 3 * math.cos(math.radians(20)))), color="k", lw=0.5)
    ax[0].set(xlabel="t (s)", ylabel="theta (deg)", title="ladder: rail angle")
    ax[0].legend(fontsize=7)
    ax[1].set(xlabel="t (s)", ylabel="tau1 (N)", title="normal forces, left rail (dashed: friction)", ylim=(-1, 80))
    ax[1].legend(fontsize=6)
    fig.tight_layout()
    p = os.path.join(out, "contact_ladder.png")
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
    # tippe top: exact Coulomb vs the regularised law
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.2))
    for lab, kw, T in (("exact Coulomb", {}, 2.5), ("regularised, eps_v = 0.1", dict(law=1, eps_v=0.1), 2.5)):
        sc = scenes.build("tippe-top", **kw)
        res = simulate(sc, T, rtol=1e-8, atol=1e-10)
        ax[0].plot(res.t, np.degrees(tippe_top.theta(res)), label=lab)
        for c in ("top/ball@ground", "top/peg@ground"):
            ax[1].plot(res.t, res.tau[:, res.k(c), 0] * 1e3, label=f"{c.split('/')[1].split('@')[0]} ({lab})")
    ax[0].set(xlabel="t (s)", ylabel="theta (deg)", title="tippe top: tilt of the axis")
    ax[0].legend(fontsize=7)
    ax[1].set(xlabel="t (s)", ylabel="tau1 (mN)", title="normal forces")
    ax[1].legend(fontsize=6)
    fig.tight_layout()
    p = os.path.join(out, "contact_tippe_top.png")
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
    return paths


if __name__ == "__main__":
    for p in write_figures(sys.argv[1] if len(sys.argv) > 1 else "."):
        print(f"wrote {p}")
