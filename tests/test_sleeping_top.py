"""Sleeping top, sec. IV / Table 2 and Fig. 9 (two-phase law)."""

import numpy as np
import pytest

import multifric as mf


def run(eps_v=1e-5, tol=1e-10, **ov):
    sc = mf.scenes.build("sleeping-top", eps_v=eps_v, **ov)
    return mf.simulate(sc, 2.0, rtol=tol, atol=tol)


@pytest.fixture(scope="module")
def table2():
    return {e: run(e) for e in (1e-3, 1e-5, 1e-7)}


@pytest.mark.parametrize("eps_v,paper,tol", [
    # delta(2 s) falls in a fast tumble (~300 deg/s): 0.5 deg is ~1.7 ms of
    # switching time; 1 deg for eps_v = 1e-3, where the law itself is coarse
    (1e-5, 114.67, 0.5), (1e-7, 114.59, 0.5), (1e-3, 118.89, 1.0)])
def test_delta_matches_table2(table2, eps_v, paper, tol):
    res = table2[eps_v]
    assert res.status == "completed"
    assert abs(res.delta_deg[-1, 0] - paper) < tol


def test_breaks_away_then_slips(table2):
    kinds = [e.kind for e in table2[1e-5].events]
    assert kinds[:2] == ["breakaway", "drop_v0"]


def test_converges_as_eps_v_and_tolerance_shrink(table2):
    # successive eps_v change delta(2 s) less and less
    d3, d5, d7 = (table2[e].delta_deg[-1, 0] for e in (1e-3, 1e-5, 1e-7))
    assert abs(d5 - d7) < abs(d3 - d5)
    assert abs(d5 - d7) < 0.3
    # and the answer at eps_v = 1e-7 is converged in the tolerance to 0.01 deg
    tight = run(1e-7, tol=1e-12)
    assert abs(tight.delta_deg[-1, 0] - d7) < 0.01


@pytest.fixture(scope="module")
def small_perturbations():
    return {u2: run(u2=u2) for u2 in (0.043, 0.022)}


def test_small_perturbations_never_slip_nor_turn_over(small_perturbations):
    for u2, res in small_perturbations.items():
        assert res.status == "completed"
        assert res.events == []                      # never leaves stick
        assert set(res.phase[:, 0]) == {"stick"}
        assert res.delta_deg[:, 0].max() < 30.0      # does not turn over


def test_halving_the_perturbation_halves_the_inclination(small_perturbations):
    # Fig. 9: the third curve's largest inclination is about half the second's
    m43 = small_perturbations[0.043].delta_deg[:, 0].max()
    m22 = small_perturbations[0.022].delta_deg[:, 0].max()
    assert 0.4 < m22 / m43 < 0.6
