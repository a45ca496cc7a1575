"""Rattleback, sec. III.C / Table 1: rolling and two-phase runs, continuous-law rows."""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.kinematics import C_from_q123_deg, rolling_velocity

PAPER_ROLLING_Q1 = 157.57  # Table 1, "Rolling" (printed as -157.57; see README on the sign)


def test_rolling_helper_reproduces_paper_initial_speeds():
    sc = mf.scenes.build("rattleback", law="rolling")
    body = sc.placements[0].body
    v = rolling_velocity(body, C_from_q123_deg((0.0, 0.5, -0.5)), (5.0, 0.0, 0.0))
    # the paper prints u4..u6 to 4 significant figures (sec. III.C)
    for ours, paper in zip(v, (0.0007415, -0.001956, 0.08693)):
        assert float(f"{ours:.4g}") == paper


@pytest.fixture(scope="module", params=["rolling", "two-phase"])
def rolling_run(request):
    sc = mf.scenes.build("rattleback", law=request.param)
    return mf.simulate(sc, 5.0, rtol=1e-10, atol=1e-10)


def test_q1_matches_table1(rolling_run):
    res = rolling_run
    assert res.status == "completed"
    # Table 1 prints 157.57; 0.01 deg is the tolerance (half a unit
    # in the last printed digit is 0.005 deg, the rest allows for the paper's
    # 1e-7 tolerance)
    assert abs(abs(res.q1_deg[-1]) - PAPER_ROLLING_Q1) < 0.01


def test_spin_reverses_and_never_slips(rolling_run):
    res = rolling_run
    out = res.outputs
    # q1 rises to about +390 deg near t ~ 2.8 s, then falls back
    assert 385.0 < out["q1_max_deg"] < 395.0
    assert 2.6 < out["t_q1_max"] < 3.0
    assert out["spin_reversal_t"] is not None and 2.0 < out["spin_reversal_t"] < 3.0
    # no breakaway: the largest |F_t|/tau1 stays below mu_s = 0.8
    assert out["max_Ft_over_tau1"] < 0.8
    assert not [e for e in res.events if e.kind in ("breakaway", "cone_exit")]
    assert set(res.phase[:, 0]) == {"stick"}


def test_energy_conserved_while_rolling(rolling_run):
    # rolling friction does no work: E(t) constant to 1e-9 relative at rtol=atol=1e-10
    assert rolling_run.energy_drift < 1e-9
    assert abs(rolling_run.E_diss[-1]) < 1e-9 * rolling_run.energy[0]


def test_q1_is_continuous(rolling_run):
    # unwrapped: no jump larger than the largest spin rate (~6 rad/s) x sample spacing
    d = np.abs(np.diff(rolling_run.q1_deg))
    assert d.max() < math.degrees(6.0 * np.diff(rolling_run.t).max())


def test_quaternion_stays_unit(rolling_run):
    n = np.linalg.norm(rolling_run.y[:, 0:4], axis=1)
    assert np.max(np.abs(n - 1.0)) < 1e-9


# Table 1 continuous-law rows: |q1(5 s)| within 0.02 deg of the paper.  These four
# 5-s runs are the suite's only ones (tests/test_stiff.py relies on them for Radau5c).
TABLE1_CONTINUOUS = [(1e-3, 8.47), (1e-4, 116.18), (5e-5, 134.81), (1e-5, 152.32)]


@pytest.mark.parametrize("eps_v,paper", TABLE1_CONTINUOUS)
def test_continuous_law_rows(eps_v, paper):
    sc = mf.scenes.build("rattleback", law="continuous", eps_v=eps_v)
    res = mf.simulate(sc, 5.0, rtol=1e-8, atol=1e-8)  # method "auto"
    assert res.status == "completed"
    # stiff for eps_v < 1e-3: auto picks the stiff solver there
    assert res.method == ("Radau5c" if eps_v < 1e-3 else "DOP853c")
    assert abs(abs(res.q1_deg[-1]) - paper) < 0.02
    # both compiled loops macro-step: without events, the engine sees one piece per
    # many internal steps (Radau5c and DOP853c alike)
    assert res.steps > 10 * len(res.segments[0].pieces)


def test_a_run_that_never_sticks_has_no_cone_ratio():
    # the continuous law has no stick phase: its cone ratio is not 0 (friction acts all
    # along), it is undefined; the rolling law sticks throughout and has one
    res = mf.simulate(mf.scenes.build("rattleback", law="continuous", eps_v=1e-3), 0.2)
    assert res.outputs["max_Ft_over_tau1"] is None
    assert "never sticking" in res.report()
    res = mf.simulate(mf.scenes.build("rattleback", law="rolling"), 0.2)
    assert 0.0 < res.outputs["max_Ft_over_tau1"] < res.system.laws[0].mu_s
