"""Uniform sphere, sec. V / Table 3, against the closed form."""

import math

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
    eps_v = 1e-5
    assert res.energy_drift < 1e-8
    assert np.all(np.diff(res.E_diss) >= -1e-12)
    # The closed form's kinetic-energy loss, from its own states: at t* the
    # centre moves at v* = centre_velocity(t*) and the sphere rolls, so its
    # horizontal spin is fixed by v* + w x (-r n1) = 0 (w2 = -v3/r, w3 = v2/r);
    # friction acts at the contact point, so w1 (about n1) is unchanged.
    cf = mf.scenes.sphere_closed_form(res.scene_params)
    M, I, r = cf.mass, cf.inertia, cf.radius
    w0 = np.asarray(cf.omega0, float)
    v_star = cf.centre_velocity(cf.slip_duration)
    w_star = np.array([w0[0], -v_star[1] / r, v_star[0] / r])
    ke_loss = (0.5 * M * (np.dot(cf.v0, cf.v0) - v_star @ v_star)
               + 0.5 * I * (w0 @ w0 - w_star @ w_star))
    # Both laws end in the same rolling state (friction's angular impulse about
    # the contact line is zero, and the entry-to-stick impulse is counted in
    # E_diss), so at t = 1 s > t* the dissipated energy is the closed form's to
    # the integration tolerance: rtol = 1e-10 on E ~ 30 J; measured 1.1e-11 J.
    assert res.t[-1] > cf.slip_duration
    assert abs(res.E_diss[-1] - ke_loss) < 1e-9 * ke_loss
    # While slipping, E_diss is a function of the slip speed alone,
    # mu_k M g (|v0|^2 - |v|^2) / (2 k), for both laws (dE/d|v| = mu_k M g |v| / k
    # whatever the factor |v|/(|v|+eps_v)).  At the time the continuous law has
    # slip speed v, the closed form's is v - eps_v ln(|v0|/v) (the law's slip
    # time, see test_error_matches_the_laws_own_prediction), so E_diss(t) lags
    # the closed form's by mu_k M g (v^2 - max(v - eps_v ln(|v0|/v), 0)^2) / (2 k):
    # its maximum over v is the bound (9.04e-6 J here).  The 200 Hz samples
    # must come within 1 % of it (measured: 3e-5 relative below it).
    v0 = np.linalg.norm(cf.slip_velocity0)
    k = v0 / cf.slip_duration
    ts = np.minimum(res.t, cf.slip_duration)
    E_cf = cf.mu_k * M * cf.g * (v0 * ts - 0.5 * k * ts**2)
    assert abs(E_cf[-1] - ke_loss) < 1e-12 * ke_loss          # the two closed forms agree
    v = np.geomspace(eps_v, v0, 200001)
    v_cf = np.maximum(v - eps_v * np.log(v0 / v), 0.0)
    bound = (cf.mu_k * M * cf.g * (v**2 - v_cf**2) / (2 * k)).max()
    lag = E_cf - res.E_diss
    # 1e-9 J: the integration error in E_diss (rtol 1e-10 on ~10 J)
    assert np.all(lag > -1e-9)
    assert 0.99 * bound < lag.max() <= bound + 1e-9


@pytest.mark.parametrize("over, exact", [({"mu_s": 0.0, "mu_k": 0.0}, math.inf),
                                         ({"u5": 0.0, "u2": 0.0}, 0.0)])
def test_closed_form_edge_cases_without_warnings(over, exact):
    # frictionless: it slides for ever (t* = inf); no initial slip: it rolls from the start
    # (t* = 0).  Both printed numpy divide warnings (0/0, x/0, 0 * inf) before
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = mf.simulate(mf.scenes.build("sphere", **over), 1.0)
        out = res.outputs
    assert res.status == "completed" and out["slip_duration_exact"] == exact
    assert out["path_max_deviation_m"] < 1e-12
