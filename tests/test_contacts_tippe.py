"""tippe-top (issue 9): exact Coulomb rolls upright; the regularised law turns it over."""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import scenes as cs
from multifric.contact.scenes.tippe_top import theta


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
