"""Sec. VI reductions agree with the full unified solve (eq. 28) on random states."""

from __future__ import annotations

import numpy as np
import pytest

import multifric as mf
from multifric.bodies import Ellipsoid, Sphere
from multifric.laws import Continuous, Rolling, TwoPhase
from multifric.laws.base import Phase
from multifric.system import UnifiedSystem

RNG = np.random.default_rng(6)


def _random_scene(rng, law):
    if rng.random() < 0.7:
        a, b, c = rng.uniform(0.02, 0.3, 3)
        body = Ellipsoid(a=a, b=b, c=c, h=rng.uniform(-0.5, 0.5) * a, mass=rng.uniform(0.1, 5),
                         inertia=[[2e-3, 0, 0], [0, 3e-4, 4e-5], [0, 4e-5, 2.2e-3]])
    else:
        r = rng.uniform(0.02, 1.0)
        body = Sphere(radius=r, h=rng.uniform(-0.5, 0.5) * r, mass=rng.uniform(0.1, 5))
    q = rng.normal(size=4)
    sc = mf.Scene(g=9.81)
    sc.add(body, law, quaternion=q / np.linalg.norm(q), omega=rng.normal(size=3) * 5,
           velocity=(None, *rng.normal(size=2)))
    return sc


PHASES = [("rolling", Rolling(), Phase("stick")),
          ("continuous", Continuous(0.6, 1e-3), Phase("slip")),
          ("transition", TwoPhase(0.5, 0.4, 1e-4), Phase("transition", (0.0, 0.6, -0.8))),
          ("two-phase slip", TwoPhase(0.5, 0.4, 1e-4), Phase("slip"))]


@pytest.mark.parametrize("name,law,phase", PHASES, ids=[p[0] for p in PHASES])
def test_reduced_matches_unified_on_random_states(name, law, phase):
    for _ in range(40):
        sc = _random_scene(RNG, law)
        y = sc.initial_state()
        y[:4] /= np.linalg.norm(y[:4])
        full = UnifiedSystem(sc, formulation="unified")
        red = UnifiedSystem(sc, formulation="reduced")
        _, ud_f, tau_f = full.evaluate(y, [phase])
        _, ud_r, tau_r = red.evaluate(y, [phase])
        xf, xr = np.r_[ud_f, tau_f], np.r_[ud_r, tau_r]
        assert np.max(np.abs(xr - xf)) <= 1e-12 * np.max(np.abs(xf))
        np.testing.assert_allclose(red.rhs(0.0, y, [phase]), full.rhs(0.0, y, [phase]),
                                   rtol=1e-12, atol=1e-12 * np.max(np.abs(xf)))
        # and the unified solve is eq. (28) as assembled
        A, b = full.assemble(y, full.kinematics(y), [phase])
        np.testing.assert_allclose(A @ xf, b, rtol=0, atol=1e-10 * np.max(np.abs(b)))


def test_formulation_is_selectable_in_simulate():
    sc = mf.scenes.build("sphere", eps_v=1e-3)
    a = mf.simulate(sc, 1.0, formulation="unified")
    b = mf.simulate(sc, 1.0, formulation="reduced")
    assert a.outputs["slip_duration"] == pytest.approx(b.outputs["slip_duration"], rel=1e-9)
    with pytest.raises(mf.ParameterError):
        mf.simulate(sc, 1.0, formulation="nine-by-nine")
