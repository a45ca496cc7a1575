"""Islands that start at rest or touching: the cost and outcome the README quotes.

1. A block on a block on an incline (tests/test_closed_forms_multi.py's ``_stack_run``:
   four feet on the slope, four sphere-on-rail pairs, mu1 between the blocks, mu2 on the
   slope): the rest cases (tan 0.05-0.29 < mu1 = 0.3 < mu2 = 0.6, 50 ms), the friction
   angle (tan 0.3 = mu1, 10 ms), just past it (tan 0.3001: a stiff slip from rest at
   9.4e-4 m/s^2, 10 ms and 0.5 s) and the three sliding regimes (100 ms).
2. Two balls touching a floor without gravity, one striking the other
   (tests/test_bodycontact_floor_zero_g.py's ``_run``, 0.3 s) at e = 0, 0.3, 1.

Printed per run: status, nfev, events, the whole ``simulate`` call's wall time (s).
(tan 0.3001 took 112,510 RHS, 375 s, for 10 ms before engine._fd_jacobian, 2026-12-17.)

Run:  PYTHONPATH=src python benchmarks/island_start_cases.py
"""
import math
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from test_bodycontact_floor_zero_g import _run as zero_g_run      # noqa: E402
from test_closed_forms_multi import _stack_run                     # noqa: E402


def _line(label, res, wall):
    print(f"{label:52s} {res.status:16s} nfev {res.nfev:>7,}  events {len(res.events):>3}  "
          f"{wall:7.2f} s", flush=True)


def _timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0


def main(argv):
    print("1. block on a block on an incline (mu1 0.3 between, mu2 0.6 on the slope)")
    cases = [(tan, 0.3, 0.6, 0.05, "rest") for tan in (0.05, 0.1, 0.2, 0.25, 0.28, 0.29)]
    cases += [(0.3, 0.3, 0.6, 0.01, "friction angle")]
    cases += [(0.3001, 0.3, 0.6, 0.01, "just past it"), (0.3001, 0.3, 0.6, 0.5, "just past it")]
    cases += [(0.4, 0.3, 0.6, 0.1, "top slides"), (0.4, 0.6, 0.3, 0.1, "together"),
              (0.45, 0.3, 0.35, 0.1, "both slide")]
    for tan, mu1, mu2, T, what in cases:
        (sc, res), wall = _timed(_stack_run, math.atan(tan), mu1, mu2, T)
        _line(f"  tan {tan:g} mu {mu1:g}/{mu2:g}, {T * 1e3:g} ms ({what})", res, wall)
    print("2. two balls on a floor without gravity, one striking the other")
    for e in (0.0, 0.3, 1.0):
        (sc, res), wall = _timed(zero_g_run, f"newton:{e}")
        _line(f"  e = {e:g}", res, wall)


if __name__ == "__main__":
    main(sys.argv[1:])
