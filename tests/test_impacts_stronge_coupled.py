"""Stronge's impact on coupled compliances K (a body with its mass centre off the
contact normal): the sliding phase must end, in bounded cost, without gaining energy.

The two (K, v-, e_n, mu) below are random draws of a sphere whose mass centre is offset
by up to half its radius striking another sphere (found by a review: each ran for more
than 150 s before the fix, DOP853 stepping in place on the line v_t . d = 0 where the
friction direction used to flip).  Every check is an invariant of a Coulomb impact.
"""
import time

import numpy as np
import pytest

from multifric.contact.impacts.core import stronge
from multifric.errors import SimulationError

CASES = [
    ([[6.990737907439169, -7.636215624676163, -3.5886678309640145],
      [-7.636215624676162, 25.970367162520944, -0.15984367565113436],
      [-3.588667830964014, -0.15984367565113528, 22.2885474498198]],
     [-1.0, -0.3772018800297797, 0.5289558583311347], 0.6826056790059821, 1.19012854200483),
    ([[1.6501345855578289, -0.22217686366371361, 0.8858256783403908],
      [-0.2221768636637136, 5.543487811555716, 0.19426223455644293],
      [0.8858256783403907, 0.19426223455644284, 6.7112650646773595]],
     [-1.0, 0.009174482449033301, -0.025044924021480362], 0.4098728906445529,
     0.24238945586007343),
]


@pytest.mark.parametrize("K, v_minus, e_n, mu", CASES)
def test_coupled_slide_ends_without_gaining_energy(K, v_minus, e_n, mu):
    K, v0 = np.array(K), np.array(v_minus)
    t0 = time.perf_counter()
    P, info = stronge(K, v0, e_n, mu, mu, max_evals=20_000)  # a normal impact: < 2,000
    wall = time.perf_counter() - t0
    assert wall < 30.0, wall  # not a timing test: a hang would be minutes (was > 150 s)
    v1 = v0 + K @ P
    # kinetic energy change of the impulse P on the compliance K: P.(v- + v+)/2 <= 0
    # (1e-12 of the pre-impact scale 1/2 v-.K^-1 v-: round-off of the DOP853 phases)
    dT = 0.5 * P @ (v0 + v1)
    T0 = 0.5 * v0 @ np.linalg.solve(K, v0)
    assert dT <= 1e-12 * T0, (dT, T0)
    assert P[0] > 0.0
    assert np.hypot(P[1], P[2]) <= mu * P[0] * (1 + 1e-9)  # inside the cone (DOP853 rtol)
    assert v1[0] >= -1e-12  # no longer approaching
    # the energetic coefficient: total normal work (1 - e^2) W_c, W_c < 0 (compression)
    assert info["W_c"] < 0.0
    # ended sticking: the slide stops at 1e-6 |v-| where it can stick (the stated residual)
    assert info["through"] == "slip-stick"
    assert np.hypot(v1[1], v1[2]) <= 1e-6 * np.linalg.norm(v0) * (1 + 1e-9)


def test_evaluation_budget_is_an_error_not_a_hang():
    K, v0, e_n, mu = CASES[0]
    with pytest.raises(SimulationError, match="evaluations"):
        stronge(np.array(K), np.array(v0), e_n, mu, mu, max_evals=10)
