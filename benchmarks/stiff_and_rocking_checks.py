"""The commands behind the README's figures of 2026-12-17 for runs that did not finish
before: the tippe top's rocking after it falls back off its peg (the single-body Zeno guard,
``engine._rest_collapse_body``), Contensou friction at the peg's impact
(``system.IMPACT_CONTENSOU``), a regularised slip with a small eps_v (``engine.REG_STIFF_EPS_V``)
and the paper engine's ``method="auto"`` at tiny eps_v (``integrator.choose_method``).

Run:  PYTHONPATH=src python benchmarks/stiff_and_rocking_checks.py [--full]

Each row runs today's code and, where there is one, the earlier behaviour switched back on
in the same process (the module flags), and prints status, RHS evaluations, events and the
whole call's wall time (s; the machine's load moves it by 2-5x).  Default: ~2-4 min.
``--full`` adds the slow rows: the tippe top's rocking resolved impact by impact (guard off,
~3 min), the compiled solvers that stall (``max_steps`` 200,000; ~1-2 min) and the
rattleback under BDF at eps_v = 1e-9 (~5 min).
"""

import math
import sys
import time

import numpy as np

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Regularised, SpherePart
from multifric.contact import engine as E
from multifric.contact import system as S
from multifric.contact.scenes import build as build_contact

FULL = "--full" in sys.argv[1:]


def _timed(f):
    t0 = time.perf_counter()
    r = f()
    return r, time.perf_counter() - t0


def tippe(t_end, guard=True, contensou=True):
    E.REST_COLLAPSE_BODY, S.IMPACT_CONTENSOU = guard, contensou
    try:
        return _timed(lambda: E.simulate(build_contact("tippe-top", r_c=5e-4), t_end,
                                         rtol=1e-8, atol=1e-8))
    finally:
        E.REST_COLLAPSE_BODY, S.IMPACT_CONTENSOU = True, True


def tippe_rows():
    print("## tippe-top --set r_c=5e-4, rtol = atol = 1e-8\n")
    print("| run | status | t_final s | RHS | events | wall s | notes |")
    print("|---|---|---:|---:|---:|---:|---|")
    r, w = tippe(10.0)
    rest = r.events_of("rest")
    kinds = {k: [e.t for e in r.events if e.kind == k] for k in ("lift-off", "stick")}
    print(f"| 10 s, today | {r.status} | {r.t_final:g} | {r.nfev:,} | {len(r.events)} | "
          f"{w:.1f} | rest {rest[0].t:.4f} s (impulse {rest[0].info['impulse']:.2g} N s), "
          f"last lift-off {kinds['lift-off'][-1]:.3f} s, stick {kinds['stick'][-1]:.3f} s |")
    for c in (False, True):
        r, w = tippe(1.5, contensou=c)
        imp = [e for e in r.events if e.kind == "impact"][0]
        print(f"| 1.5 s, Contensou impulses {'on' if c else 'off'} | {r.status} | "
              f"{r.t_final:g} | {r.nfev:,} | {len(r.events)} | {w:.1f} | peg impact at "
              f"{imp.t:.7f} s loses {imp.info['energy_lost']:.5g} J |")
    if FULL:
        t1 = 3.332
        on, w1 = tippe(t1)
        off, w2 = tippe(3.34, guard=False)
        print(f"| guard off, to 3.34 s | {off.status} | {off.t_final:.5f} | {off.nfev:,} | "
              f"{len(off.events):,} | {w2:.1f} | the rocking resolved impact by impact |")
        off, _ = tippe(t1, guard=False)
        ya, yb = on.y[-1], off.y[-1]
        print(f"| guard on vs off at {t1} s | | | {on.nfev:,} / {off.nfev:,} | "
              f"{len(on.events)} / {len(off.events):,} | {w1:.1f} | position "
              f"{np.abs(ya[0:3] - yb[0:3]).max():.2g} m, quaternion "
              f"{np.abs(ya[3:7] - yb[3:7]).max():.2g}, velocity "
              f"{np.abs(ya[7:10] - yb[7:10]).max():.2g} m/s, spin "
              f"{np.abs(ya[10:13] - yb[10:13]).max():.2g} rad/s |")
    print()


def regularised_ball(eps_v, threshold=None):
    sc = ContactScene()
    sc.add_plane("ground", (0, 0, 0), (1, 0, 0))
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="b")], name="ball"),
           position=(0, 0, 0), resting_on="ground", velocity=(0, 2, 0),
           law=Regularised(0.3, eps_v=eps_v))
    old = E.REG_STIFF_EPS_V
    E.REG_STIFF_EPS_V = old if threshold is None else threshold
    try:
        return _timed(lambda: E.simulate(sc, 0.5, max_nfev=200_000))
    finally:
        E.REG_STIFF_EPS_V = old


def regularised_rows():
    print("## a ball sliding at 2 m/s under Regularised(0.3, eps_v), 0.5 s (defaults)\n")
    print("| eps_v m/s | segments | status | RHS | wall s | v_y - 5/7 v0 (m/s) |")
    print("|---:|---|---|---:|---:|---:|")
    # (eps_v, switch threshold: None today's REG_STIFF_EPS_V, 0 off = before 2026-12-17,
    # 1e-2 to show LSODA at 1e-3 too)
    cases = [(1e-3, None), (1e-3, 1e-2), (1e-4, None), (1e-6, None), (1e-9, None)]
    if FULL:
        cases[3:3] = [(1e-4, 0.0), (1e-6, 0.0)]
    for eps, thr in cases:
        r, w = regularised_ball(eps, thr)
        v = r.body_state(0)[2][-1]
        how = "LSODA" if eps < (E.REG_STIFF_EPS_V if thr is None else thr) else "DOP853"
        print(f"| {eps:g} | {how} | {r.status} | {r.nfev:,} | {w:.2f} | "
              f"{abs(v[1] - 2 * 5 / 7):.2g} |")
    print()


def paper(scene, law, eps_v, method):
    sc = mf.scenes.build(scene, law=law, eps_v=eps_v)
    t_end = mf.scenes.SCENES[scene].t_end
    return _timed(lambda: mf.simulate(sc, t_end, rtol=1e-10, atol=1e-10, method=method,
                                      max_steps=200_000))


def auto_rows():
    from multifric.integrator import choose_method
    print("## the paper engine at tiny eps_v, rtol = atol = 1e-10 (max_steps 200,000)\n")
    print("| scene | law | eps_v | method | auto picks | status | t s | RHS | wall s |")
    print("|---|---|---:|---|---|---|---:|---:|---:|")
    cases = [("sphere", "continuous", 1e-7, "Radau5c"), ("sphere", "continuous", 1e-7, "BDF"),
             ("sphere", "continuous", 1e-8, "BDF"), ("sphere", "continuous", 1e-9, "BDF"),
             ("sphere", "two-phase", 1e-12, "Radau5c"),
             ("rattleback", "two-phase", 1e-12, "DOP853c"),
             ("rattleback", "two-phase", 1e-12, "Radau5c")]
    if FULL:
        cases += [("sphere", "continuous", 1e-8, "Radau5c"),
                  ("sphere", "continuous", 1e-9, "Radau5c"),
                  ("rattleback", "continuous", 1e-9, "Radau5c"),
                  ("sphere", "two-phase", 1e-12, "DOP853c"),
                  ("rattleback", "continuous", 1e-9, "BDF")]
    for scene, law, eps, m in cases:
        picks = choose_method(mf.scenes.build(scene, law=law, eps_v=eps), "auto")
        r, w = paper(scene, law, eps, m)
        print(f"| {scene} | {law} | {eps:g} | {m} | {picks} | {r.status} | {r.t[-1]:.6g} | "
              f"{r.nfev:,} | {w:.2f} |")
    print()


if __name__ == "__main__":
    tippe_rows()
    regularised_rows()
    auto_rows()
