"""CPU seconds per right-hand side of body-pair islands (the contact engine's dearest RHS).

Run:  PYTHONPATH=src python benchmarks/island_rhs_cost.py [N]        (N repeats, default 3)

From a checkout's root: ``tests/`` and ``benchmarks/`` of the current directory are
imported, so the same file run from another checkout (``git worktree``) times that
checkout's code - compare two commits by running it in both, alternately, and compare the
ratios (absolute times drift 2-5x with the shared machines' load).

Cases: the stacked blocks of ``tests/test_closed_forms_multi.py`` (four corner pairs
between two boxes, island solve and Richardson bias per pair) sliding 0.5 s at
tan 0.5 and both sliding at tan 0.45; heavy-ball draws 92 and 7 of
``ground_pair_search.py`` (a ball on an ellipsoid on the ground).  Each: one warm-up,
then the least process CPU time of N runs; nfev is exact, so ms per RHS compares runs.
"""

import math
import os
import sys
import time

sys.path.insert(0, os.path.join(os.getcwd(), "tests"))
sys.path.insert(0, os.path.join(os.getcwd(), "benchmarks"))

import multifric as mf                                     # noqa: E402
import ground_pair_search as g                             # noqa: E402
from test_closed_forms_multi import _stack_run             # noqa: E402

CASES = {
    "stacked blocks, tan 0.5, 0.5 s": lambda: _stack_run(math.atan(0.5), 0.3, 0.6, 0.5)[1],
    "stacked blocks, tan 0.45, both slide": lambda: _stack_run(math.atan(0.45), 0.3, 0.35, 0.3)[1],
    "heavy-ball draw 92, 50 ms": lambda: mf.contact.simulate(g.start(g.heavy_ball_case(92)), 0.05),
    "heavy-ball draw 7, 50 ms": lambda: mf.contact.simulate(g.start(g.heavy_ball_case(7)), 0.05),
}


def main(n=3):
    for name, run in CASES.items():
        run()
        best = math.inf
        for _ in range(n):
            t0 = time.process_time()
            res = run()
            best = min(best, time.process_time() - t0)
        print(f"{name:40s} nfev {res.nfev:6,d}  cpu {best:7.3f} s  "
              f"{best / res.nfev * 1e3:6.3f} ms/RHS", flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
