"""Uniform sphere, sec. V / Table 3, against the closed form."""

import numpy as np
import pytest

import multifric as mf

# eps_v -> the paper's error in the slip duration, % (Table 3).  For 1e-7 the
# paper prints 0.00001 %, below what its own law can reach: slipping ends
# when |v| falls to eps_v, and the law's |v|/(|v|+eps_v) factor lengthens the
# slip by eps_v (ln(|v0|/eps_v) - 1)/|v0| relative, 2.0e-5 % here; the issue
# sets 3e-5 %.
TABLE3 = [(1e-1, 4.05), (1e-2, 0.70), (1e-3, 0.096), (1e-4, 0.013), (1e-5, 0.0017),
          (1e-6, 0.00022), (1e-7, 3e-5)]


def run(eps_v, **kw):
    sc = mf.scenes.build("sphere", eps_v=eps_v)
    return mf.simulate(sc, 1.0, rtol=1e-10, atol=1e-10, **kw)


@pytest.fixture(scope="module")
def runs():
    return {e: run(e) for e, _ in TABLE3}


@pytest.mark.parametrize("eps_v,limit", TABLE3)
def test_slip_duration_error_at_most_papers(runs, eps_v, limit):
    out = runs[eps_v].outputs
    assert runs[eps_v].status == "completed"
    assert out["slip_duration_error_pct"] <= limit


def test_error_matches_the_laws_own_prediction(runs):
    # |v| obeys d|v|/dt = -k |v|/(|v|+eps_v) until |v| = eps_v, so the slip
    # lasts (|v0| - eps_v)/k + (eps_v/k) ln(|v0|/eps_v): the engine must hit
    # that to the event tolerance (1e-12 s) plus integration error.
    cf = mf.scenes.sphere_closed_form(mf.scenes.build("sphere").params)
    v0 = np.linalg.norm(cf.slip_velocity0)
    k = v0 / cf.slip_duration
    for eps_v, res in runs.items():
        pred = (v0 - eps_v) / k + eps_v / k * np.log(v0 / eps_v)
        assert abs(res.outputs["slip_duration"] - pred) < 1e-8


def test_contact_path_parabola_then_line(runs):
    cf = mf.scenes.sphere_closed_form(mf.scenes.build("sphere").params)
    # deviation shrinks in proportion to eps_v: deviation / eps_v is one constant
    consts = [runs[e].outputs["path_max_deviation_m"] / e for e in (1e-3, 1e-4, 1e-5, 1e-6)]
    assert max(consts) / min(consts) < 1.01
    # ~0.2386 s: the time lag of the slip's end times the speed change it misses
    assert 0.2 < consts[0] < 0.3
    # at eps_v = 1e-7 the path is the exact one to 1e-7 m, on the parabola and the line
    res = runs[1e-7]
    dev = np.linalg.norm(res.x_contact[:, 0] - cf.contact_path(res.t), axis=1)
    assert dev.max() < 1e-7
    after = res.t > cf.slip_duration + 1e-3
    vel = np.diff(res.x_contact[after, 0], axis=0) / np.diff(res.t[after])[:, None]
    assert np.allclose(vel, cf.centre_velocity(1.0), atol=1e-6)


def test_energy_accounting_while_slipping(runs):
    # friction dissipates: E + E_diss is constant and E_diss never decreases
    res = runs[1e-5]
    assert res.energy_drift < 1e-8
    assert np.all(np.diff(res.E_diss) >= -1e-12)
    # the closed form's kinetic-energy loss: 1/2 M (|v0|^2 - |v*|^2) + 1/2 I (...)
    cf = mf.scenes.sphere_closed_form(res.scene_params)
    assert res.E_diss[-1] > 0
