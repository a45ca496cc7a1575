"""The paper's Figs 6, 7, 9 and 11 as PNG pictures, plus one ``.rrd`` per scene.

``multifric reproduce --out DIR`` calls :func:`write_figures`.  matplotlib
is an optional dependency (extra ``figures``; it is only needed for these
pictures and the engine never imports it); it is imported lazily and used
through its object API (``matplotlib.figure.Figure`` with the Agg canvas),
so no global backend is touched and nothing needs a display.

Figures
-------
``fig6_rattleback_q1.png``
    Rattleback spin angle q1 (deg) against t (s): rolling law (the
    unified formulation's exact rolling equations, solid) and the continuous
    law alone with eps_v = 5e-5 m/s (dotted).  Both show the spin reversal.
``fig7_rattleback_delta.png``
    The same two runs: wobble angle delta (deg) against t (s).
``fig9_sleeping_top_delta.png``
    Sleeping top, two-phase law: inclination delta (deg) against t (s) for
    u2(0) = 0.087, 0.043, 0.022 rad/s; only the largest perturbation turns
    the top over.
``fig11_sphere_contact_path.png``
    Sphere, two-phase law: contact-point path on the plane (n2, n3 in m)
    for several eps_v against the exact closed form
    (:class:`multifric.benchmarks.SphereSlipToRoll`), and beside it the
    distance from the exact path against t, which shrinks with eps_v.

Recordings (one per scene, each run under its own ``/law/<name>`` tree, see
:func:`multifric.recording.record_results`): ``rattleback.rrd``
(``rolling``, ``continuous_eps5e-5``), ``sleeping-top.rrd``
(``u2_0.087`` ...), ``sphere.rrd`` (``eps_v_1e-1`` ...).

The continuous-law rattleback run (eps_v = 5e-5, rtol = atol = 1e-8) is the
costliest: with the default ``method="auto"`` (Radau5c) 2.6 s and 487,593
RHS evaluations on the loaded 2-core development machine, where scipy's
LSODA, used here before, took 23 s in the same session; the q1 and delta
curves of the two agree to 0.001 and 0.003 deg (Figs 6-7 unchanged).
"""

from __future__ import annotations

import os
import time

import numpy as np

__all__ = ["write_figures", "FIGURES", "run_figure_sims"]

#: file names written by :func:`write_figures`
FIGURES = ("fig6_rattleback_q1.png", "fig7_rattleback_delta.png", "fig9_sleeping_top_delta.png",
           "fig11_sphere_contact_path.png")

TOP_U2 = (0.087, 0.043, 0.022)          # rad/s, Fig. 9
SPHERE_EPS = (1e-1, 1e-2, 1e-3, 1e-5)   # m/s, Fig. 11
RATTLEBACK_EPS = 5e-5                   # m/s, Figs 6-7


def _sim(scene, t_end, progress, label, **opts):
    from .integrator import simulate
    t0 = time.perf_counter()
    res = simulate(scene, t_end, **opts)
    if progress:
        progress(f"  figure run {label:<28} {res.status:<10} nfev {res.nfev:>9,}  "
                 f"wall {time.perf_counter() - t0:7.3f} s")  # ms runs: 3 decimals
    return res


#: the scene whose figures go with each of the paper's tables (``reproduce TABLE --out``)
TABLE_SCENES = {"table1": "rattleback", "table2": "sleeping-top", "table3": "sphere"}


def run_figure_sims(t_scale: float = 1.0, progress=None, scenes=None) -> dict:
    """Run every simulation the figures need.

    Parameters
    ----------
    t_scale : float
        Fraction of each scene's paper duration to simulate (1 for the
        figures; small for a smoke test).
    progress : callable(str), optional
    scenes : iterable of str, optional
        Only these of ``"rattleback"``, ``"sleeping-top"``, ``"sphere"`` (default all).

    Returns
    -------
    dict
        ``{"rattleback": {name: Result}, "sleeping-top": {...}, "sphere": {...}}``.
    """
    from .scenes import SCENES, build
    T = {k: v.t_end * t_scale for k, v in SCENES.items()}
    want = set(scenes) if scenes is not None else {"rattleback", "sleeping-top", "sphere"}
    out = {}
    if "rattleback" in want:
        out["rattleback"] = _rattleback_sims(T, progress)
    if "sleeping-top" in want:
        out["sleeping-top"] = {f"u2_{u2:g}": _sim(
            build("sleeping-top", u2=u2), T["sleeping-top"], progress, f"sleeping-top u2={u2:g}",
            rtol=1e-10, atol=1e-10) for u2 in TOP_U2}
    if "sphere" in want:
        out["sphere"] = {f"eps_v_{e:.0e}": _sim(
            build("sphere", eps_v=e), T["sphere"], progress, f"sphere eps_v={e:g}",
            rtol=1e-10, atol=1e-10) for e in SPHERE_EPS}
    return out


def _rattleback_sims(T, progress):
    from .scenes import build
    out = {"rattleback": {}}
    out["rattleback"]["rolling"] = _sim(build("rattleback", law="rolling"), T["rattleback"],
                                        progress, "rattleback rolling", rtol=1e-10, atol=1e-10)
    out["rattleback"]["continuous_eps5e-5"] = _sim(
        build("rattleback", law="continuous", eps_v=RATTLEBACK_EPS), T["rattleback"], progress,
        "rattleback continuous 5e-5", rtol=1e-8, atol=1e-8)  # method "auto": Radau5c
    return out["rattleback"]


def _figure(w=6.4, h=4.2):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(w, h), dpi=120, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path):
    from .io import atomic_path
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    return path


def _fig6_7(runs, out):
    paths = []
    style = {"rolling": dict(ls="-", color="k", label="rolling (unified formulation)"),
             "continuous_eps5e-5": dict(ls=":", color="tab:red", lw=2,
                                        label=r"continuous law only, $\epsilon_v$ = 5e-5 m/s")}
    for name, qty, ylabel, title in (
            (FIGURES[0], "q1", r"spin angle $q_1$ (deg)",
             "Fig. 6: rattleback spin angle (spin reversal)"),
            (FIGURES[1], "delta", r"wobble angle $\delta$ (deg)",
             "Fig. 7: rattleback wobble angle")):
        fig = _figure()
        ax = fig.add_subplot()
        for key, res in runs.items():
            y = res.q1_deg if qty == "q1" else res.delta_deg[:, 0]
            ax.plot(res.t, y, **style.get(key, {"label": key}))
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend()
        paths.append(_save(fig, os.path.join(out, name)))
    return paths


def _fig9(runs, out):
    fig = _figure()
    ax = fig.add_subplot()
    for (key, res), ls in zip(runs.items(), ("-", "--", ":")):
        u2 = key.split("_", 1)[1]
        ax.plot(res.t, res.delta_deg[:, 0], ls=ls, lw=1.6, label=f"$u_2(0)$ = {u2} rad/s")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(r"inclination angle $\delta$ (deg)")
    ax.set_title("Fig. 9: sleeping top, effect of the disturbance $u_2(0)$")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    # the two smaller disturbances, magnified: the top stays up
    ins = ax.inset_axes([0.45, 0.42, 0.52, 0.33])
    for (key, res), ls, c in zip(list(runs.items())[1:], ("--", ":"), ("tab:orange", "tab:green")):
        ins.plot(res.t, res.delta_deg[:, 0], ls=ls, color=c, lw=1.4)
    ins.set_title(r"smaller $u_2(0)$, magnified", fontsize=8)
    ins.set_ylabel(r"$\delta$ (deg)", fontsize=8)
    ins.tick_params(labelsize=7)
    ins.grid(alpha=0.3)
    return [_save(fig, os.path.join(out, FIGURES[2]))]


def _fig11(runs, out):
    from .scenes import sphere_closed_form
    fig = _figure(11.0, 4.4)
    ax, ax2 = fig.subplots(1, 2)
    first = next(iter(runs.values()))
    cf = sphere_closed_form(first.scene_params)
    tt = np.linspace(0.0, first.t_final, 400)
    ex = cf.contact_path(tt)
    ax.plot(ex[:, 0], ex[:, 1], "k-", lw=2.5, alpha=0.6, label="exact (closed form)")
    styles = (":", "--", "-.", (0, (1, 3)))
    for (key, res), ls in zip(runs.items(), styles):
        e = key.split("_", 2)[2]
        xc = res.x_contact[:, 0]
        ax.plot(xc[:, 0], xc[:, 1], ls=ls, lw=1.4, label=rf"$\epsilon_v$ = {float(e):g} m/s")
        dev = np.linalg.norm(xc - cf.contact_path(res.t), axis=1)
        ax2.semilogy(res.t[1:], np.maximum(dev[1:], 1e-16), ls=ls, lw=1.4,
                     label=rf"$\epsilon_v$ = {float(e):g} m/s")
    ts = cf.slip_duration
    xs = cf.contact_path(ts)
    ax.plot([xs[0]], [xs[1]], "ko", ms=4, label=f"slip ends, t* = {ts:.4f} s")
    ax.set_xlabel(r"contact point along $n_2$ (m)")
    ax.set_ylabel(r"contact point along $n_3$ (m)")
    ax.set_title("Fig. 11: sphere contact-point path")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax2.axvline(ts, color="k", lw=0.8, ls="--")
    ax2.set_xlabel("time t (s)")
    ax2.set_ylabel("distance from the exact path (m)")
    ax2.set_title(r"convergence as $\epsilon_v$ shrinks")
    ax2.grid(alpha=0.3, which="both")
    ax2.legend(fontsize=8)
    return [_save(fig, os.path.join(out, FIGURES[3]))]


def write_figures(out, *, t_scale: float = 1.0, rrd: bool = True, rate: float = 240.0,
                  progress=None, runs=None, scenes=None) -> list:
    """Write the four PNG figures (and one ``.rrd`` per scene) into ``out``.

    Parameters
    ----------
    out : str or path
        Output directory (created).
    t_scale : float
        Fraction of the paper's durations to simulate (1 = the paper's
        figures; e.g. 0.05 for a quick smoke test).
    rrd : bool
        Also write ``rattleback.rrd``, ``sleeping-top.rrd``, ``sphere.rrd``.
    rate : float
        Recording sample rate, Hz.
    progress : callable(str), optional
        Called with one line per simulation (default: print to stderr).
    runs : dict, optional
        Results from :func:`run_figure_sims`, to draw without re-running.
    scenes : iterable of str, optional
        Only these scenes' figures and recordings (default all three;
        ``reproduce table3 --out`` writes the sphere's, :data:`TABLE_SCENES`).

    Returns
    -------
    list of str
        Paths written.

    Raises
    ------
    ImportError
        If matplotlib is not installed (``pip install multifric[figures]``).
    """
    try:
        import matplotlib  # noqa: F401
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("the figures need matplotlib: pip install 'multifric[figures]'") from e
    if progress is None:
        import sys

        def progress(s):
            print(s, file=sys.stderr, flush=True)
    out = os.fspath(out)
    os.makedirs(out, exist_ok=True)
    if runs is None:
        runs = run_figure_sims(t_scale, progress, scenes)
    paths = []
    if "rattleback" in runs:
        paths += _fig6_7(runs["rattleback"], out)
    if "sleeping-top" in runs:
        paths += _fig9(runs["sleeping-top"], out)
    if "sphere" in runs:
        paths += _fig11(runs["sphere"], out)
    if rrd:
        from .recording import record_results
        for scene, rs in runs.items():
            paths.append(record_results(rs, os.path.join(out, f"{scene}.rrd"), rate=rate))
    return paths
