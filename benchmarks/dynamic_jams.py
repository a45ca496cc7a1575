"""The README's dynamic-jam figures (engine.JAM_IMPACT, island.jam_impact).

Run:  PYTHONPATH=src python benchmarks/dynamic_jams.py        (~15 s)

Two jams, each run with the jam's impact off (the located stop of before) and on: the
coupled Painleve jam of tests/test_bodycontact_slow_runs.py (JAM) and heavy-ball draw 82
of ground_pair_search.py.  Prints status, RHS, the stop's time and its normal force, and
each tangential impact's impulse (N s on n, t1, t2), energy lost, clipped cone excess.
"""

import os
import sys

import numpy as np

import multifric as mf
import multifric.contact.engine as E

sys.path.insert(0, os.path.join(os.path.dirname(__file__), os.pardir, "tests"))
sys.path.insert(0, os.path.dirname(__file__))
import ground_pair_search as g                                      # noqa: E402
from test_bodycontact_onset import GAP                              # noqa: E402
from test_bodycontact_slow_runs import JAM, _scene                  # noqa: E402


def report(name, make, t_end):
    for on in (False, True):
        E.JAM_IMPACT = on
        sc = make()
        res = mf.contact.simulate(sc, t_end)
        line = (f"  {name}, jam impact {'on ' if on else 'off'}: {res.status}, {res.nfev:,} RHS, "
                f"t_final {res.t_final:.6g} s, drift {res.energy_drift:.2g}")
        if not on and res.bb_tau.size:
            sl = res.bb_phase[:, 0] == "slip"
            line += f", pair's normal force at the stop {res.bb_tau[sl, 0, 0][-1]:.3g} N"
        print(line)
        for e in res.events_of("tangential impact"):
            P = e.info["impulse"]
            print(f"    tangential impact at {e.contact}, t = {e.t:.9g} s: P = "
                  f"({P[0]:.4g}, {P[1]:.4g}, {P[2]:.4g}) N s, |P_t| / P_n "
                  f"{np.hypot(P[1], P[2]) / P[0]:.6g}, lost {e.info['energy_lost']:.4g} J, "
                  f"cone excess clipped {e.info.get('cone_excess_clipped', 0.0):.2g}")
    E.JAM_IMPACT = True


if __name__ == "__main__":
    report("slow-runs JAM", lambda: _scene(*JAM), GAP / JAM[10] + 0.01)
    report("heavy-ball draw 82", lambda: g.start(g.heavy_ball_case(82)), 0.05)
