"""tippe-top (issue 9): exact Coulomb rolls upright; the regularised law turns it over."""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import scenes as cs
from multifric.contact.scenes.tippe_top import theta
from multifric.contact.system import Tolerances


def _exact(T):
    sc = cs.build("tippe-top")
    res = mf.contact.simulate(sc, T, rtol=1e-8, atol=1e-10)
    assert res.status == "completed"
    return sc, res


def test_tippe_top_exact_coulomb_sticks_and_stays_upright_1s():
    sc, res = _exact(1.0)
    out = sc.outputs(res)
    # the slip dies within a few hundredths of a second (Leine & Glocker): measured 0.036 s
    assert [e.kind for e in res.events] == ["slip", "stick"]
    assert 0.0 < out["t_stick"] < 0.05
    th = theta(res)
    after = res.t > out["t_stick"]
    assert np.all(th[after] < sc.params["theta0"])             # rises, never turns over
    assert np.all(res.phase[after, res.k("top/ball@ground")] == "stick")
    assert np.all(res.phase[:, res.k("top/peg@ground")] == "open")
    assert res.energy_drift <= 1e-8
    # sticking dissipates nothing: E_diss is what the slip phase took
    i = int(np.searchsorted(res.t, out["t_stick"]))
    assert np.ptp(res.E_diss[i + 1:]) <= 1e-9 * res.E[0]


@pytest.mark.slow
def test_tippe_top_exact_coulomb_upright_for_10s():
    sc, res = _exact(10.0)
    th = theta(res)
    out = sc.outputs(res)
    assert np.all(th[res.t > out["t_stick"]] < sc.params["theta0"])
    assert res.energy_drift <= 1e-8


@pytest.mark.slow
# all three rows of the README's table; the peg touches at 1.85, 1.42 and 2.77 s.
# 1e-3 is the stiffest (~155k RHS at rtol 1e-10, ~1.5 min idle)
@pytest.mark.parametrize("eps_v, T", [(1e-1, 2.5), (1e-2, 2.0), (1e-3, 3.0)])
def test_tippe_top_regularised_turns_over_onto_peg_converged(eps_v, T):
    outs = []
    for rtol in (1e-8, 1e-10):
        sc = cs.build("tippe-top", law=1, eps_v=eps_v)
        res = mf.contact.simulate(sc, T, rtol=rtol, atol=rtol * 1e-2)
        assert res.status == "completed"
        assert res.energy_drift <= 1e-8
        outs.append(sc.outputs(res))
    for o in outs:
        assert o["t_theta_90"] is not None and o["t_peg_touch"] is not None
        assert o["t_theta_90"] < o["t_peg_touch"]
    # converged in tolerance: the two tolerances agree to 1e-5 relative (measured: at most
    # 3e-8 relative over the three rows; 1e-5 is the README table's stated agreement)
    for key in ("t_theta_90", "t_peg_touch"):
        assert outs[0][key] == pytest.approx(outs[1][key], rel=1e-5)


# ---- issue 11: Coulomb-Contensou spin friction (r_c = 5e-4 m, Leine & Glocker 2003)
def _contensou(T, rtol):
    sc = cs.build("tippe-top", r_c=5e-4)
    res = mf.contact.simulate(sc, T, rtol=rtol, atol=rtol * 1e-2)
    assert res.status == "completed"
    return sc, res


def test_tippe_top_with_contensou_spin_friction_turns_over_onto_its_peg():
    # with the spin the contact cannot hold a tangential force (F_t = -mu tau1 v_t /
    # sqrt(v_t^2 + r_c^2 omega_n^2)): it keeps sliding, and the sliding inverts the top
    sc, res = _contensou(1.5, 1e-8)
    out = sc.outputs(res)
    assert out["t_stick"] is None                        # never sticks (it spins)
    assert out["t_theta_90"] == pytest.approx(1.02722, abs=1e-4)   # measured 1.0272191
    assert out["t_peg_touch"] == pytest.approx(1.43210, abs=1e-4)  # measured 1.4320979
    assert res.events_of("lift-off", "top/ball@ground")[0].t == out["t_peg_touch"]
    # the spin couple sits on the Contensou ball: |T_n| = mu tau1 r_c |w_s|/|w| <= mu tau1 r_c
    k = res.k("top/ball@ground")
    on = res.t < out["t_peg_touch"]
    Tn = np.abs(res.torque[on, k, 0])
    assert np.all(Tn <= 0.3 * res.tau[on, k, 0] * 5e-4 * (1 + 1e-12))
    assert np.all(Tn > 0.0)
    assert res.energy_drift <= 1e-8                      # E + E_diss (spin work counted)


@pytest.mark.slow
def test_tippe_top_contensou_inversion_converged_in_tolerance():
    outs = []
    for rtol in (1e-8, 1e-10):
        sc, res = _contensou(2.5, rtol)
        assert res.energy_drift <= 1e-8
        outs.append(sc.outputs(res))
    # measured: theta = 90 deg at 1.0272191 s (agreement 1e-9 s), peg at 1.4320979 s
    # (agreement 4e-8 s); 1e-6 relative leaves a factor ~20 of margin
    for key in ("t_theta_90", "t_peg_touch"):
        assert outs[0][key] == pytest.approx(outs[1][key], rel=1e-6)
    assert outs[1]["theta_max_deg"] > 175.0               # spinning on its peg, nearly inverted
    # and converged in the held direction's v_dir (Coulomb's direction as v_dir -> 0): the
    # default 1e-6 m/s against 1e-10 at rtol 1e-10, measured 1.1e-13 s and 6.3e-12 s (with
    # the former weight v_dir of d_ref, system.slip_axis: 1.9e-8 s and 5.0e-7 s)
    sc = cs.build("tippe-top", r_c=5e-4)
    res = mf.contact.simulate(sc, 2.5, rtol=1e-10, atol=1e-12, tol=Tolerances(v_dir=1e-10))
    lim = sc.outputs(res)
    for key in ("t_theta_90", "t_peg_touch"):
        assert outs[1][key] == pytest.approx(lim[key], abs=1e-9)
