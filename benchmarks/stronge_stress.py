"""Stronge's impact on random coupled compliances (issue 10): does every impact end, in
bounded cost, without gaining energy?

K is that of a sphere whose mass centre is offset by up to half its radius (random
inertia, random orientation) striking a centred sphere; the tangential approach speed
spans 0.003..2 of the normal one, e_n in [0, 1], mu in [0, 1.5].  Each call gets a
wall-clock limit; calls that exceed it, calls that hit ``stronge``'s evaluation budget
(a SimulationError), energy gains (> 1e-12 of T) and the slowest call are counted.

Run:  python benchmarks/stronge_stress.py [SECONDS=60] [SEED=0] [LIMIT_S=5]
(The two draws that hung before the slide's fix are tests/test_impacts_stronge_coupled.py.)
"""
import signal
import sys
import time

import numpy as np
from scipy.spatial.transform import Rotation

from multifric.contact.impacts.core import stronge
from multifric.errors import SimulationError


def skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def body_K(rng, m, R, off):
    """Compliance (n, t1, t2) = (x, y, z) of a sphere's contact point at -R x, 1/kg."""
    i1, i2 = rng.uniform(0.3, 1, 2)
    f = rng.uniform(0.1, 0.9)
    i3 = abs(i1 - i2) + f * (i1 + i2 - abs(i1 - i2))      # triangle inequality holds
    Q = Rotation.random(random_state=rng).as_matrix()
    I = Q @ np.diag([i1, i2, i3]) @ Q.T * 0.4 * m * R * R
    S = skew(-R * np.array([1.0, 0.0, 0.0]) - off)        # lever: mass centre -> contact
    return np.eye(3) / m + S @ np.linalg.inv(I) @ S.T


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout()


def main(seconds=60.0, seed=0, limit=5.0):
    rng = np.random.default_rng(seed)
    signal.signal(signal.SIGALRM, _alarm)
    n = slow = budget = gains = 0
    worst = 0.0
    t_end = time.monotonic() + seconds
    while time.monotonic() < t_end:
        m1, m2 = rng.uniform(0.1, 5, 2)
        R1, R2 = rng.uniform(0.03, 0.1, 2)
        o = rng.normal(size=3)
        o *= rng.uniform(0, 0.5) * R1 / np.linalg.norm(o)
        K = body_K(rng, m1, R1, o) + body_K(rng, m2, R2, np.zeros(3))
        v = np.array([-1.0, *rng.normal(size=2) * rng.choice([0.003, 0.03, 0.3, 2.0])])
        mu, e = rng.uniform(0.0, 1.5), rng.uniform(0, 1)
        t0 = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, limit)
        try:
            P, _ = stronge(K, v, e, mu, mu)
        except _Timeout:
            slow += 1
            continue
        except SimulationError:
            budget += 1
            continue
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        worst = max(worst, time.perf_counter() - t0)
        n += 1
        vp = v + K @ P
        if 0.5 * P @ (v + vp) > 1e-12 * 0.5 * v @ np.linalg.solve(K, v):
            gains += 1
    total = n + slow + budget
    print(f"{total:,} impacts in {seconds:g} s (seed {seed}): {n:,} ended, slowest "
          f"{worst:.3f} s; over {limit:g} s: {slow}; evaluation budget hit: {budget}; "
          f"energy gains: {gains}")


if __name__ == "__main__":
    a = sys.argv[1:]
    main(float(a[0]) if a else 60.0, int(a[1]) if len(a) > 1 else 0,
         float(a[2]) if len(a) > 2 else 5.0)
