"""Issue 13 item 1: the compiled result building (fused samples, the spin-reversal
bisection, the cone peak over several dense pieces, the closed-form comparison)
gives the values of the Python path it replaces."""

import numpy as np
import pytest

import multifric as mf
from multifric import _batch, integrator, scenes
from multifric.benchmarks.sphere import SphereSlipToRoll


@pytest.fixture(scope="module")
def rolling():
    # 811 steps in 4 dense pieces: cone-peak brackets fall across a piece boundary
    return mf.simulate(scenes.build("rattleback", law="rolling"), 5.0, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("scene,ov,t_end,kw", [
    ("rattleback", {"law": "rolling"}, 5.0, {"rtol": 1e-5, "atol": 1e-5}),
    ("sphere", {"eps_v": 1e-5}, 1.0, {"rtol": 1e-10, "atol": 1e-10}),
    ("rattleback", {"law": "continuous", "eps_v": 1e-3}, 0.5, {"rtol": 1e-6, "atol": 1e-6,
                                                               "method": "Radau5c"}),
    ("sphere", {"eps_v": 1e-5}, 1.0, {"rtol": 1e-8, "atol": 1e-8, "method": "DOP853"}),
])
def test_fused_samples_equal_the_two_pass_compiled_path(scene, ov, t_end, kw):
    """One compiled pass per piece (dense output, then eq. 28 at the sample) equals
    the dense states of all samples first, then eq. 28 on them: exactly (the same
    floating-point operations on the same inputs)."""
    res = mf.simulate(scenes.build(scene, **ov), t_end, **kw)
    sysm, segs, ts = res.system, res.segments, res.t
    Y, si = _batch.dense_states(segs, ts)
    m, nb = ts.size, sysm.nb
    ref = [np.empty((m, nb, 3)), np.empty((m, nb)), np.empty((m, nb, 2)), np.empty((m, nb, 3)),
           np.empty((m, nb)), np.empty(m)]
    r = _batch._runs(si)
    for a, b in zip(r[:-1], r[1:]):
        lp = sysm.law_rows_array(segs[si[a]].phases)[0]
        _batch.sample_outputs(Y[a:b], sysm._bp, lp, sysm._sp, sysm.g, sysm.beta, sysm.form,
                              *(x[a:b] for x in ref))
    got = integrator._outputs_batch(sysm, segs, ts)
    np.testing.assert_array_equal(got[0], Y)
    for a, b in zip((got[1], got[2], got[3], got[4], got[6], got[7]), ref):
        np.testing.assert_array_equal(a, b)
    assert got[5].tolist() == [[ph.name for ph in segs[i].phases] for i in si]


def test_compiled_spin_reversal_equals_python_bisection(rolling, monkeypatch):
    fast = rolling.outputs["spin_reversal_t"]
    monkeypatch.setattr(_batch, "spin_reversal_on", lambda *a: None)
    slow = scenes._rattleback_outputs(rolling)["spin_reversal_t"]
    # 60 halvings of the same bracket on the same q1-dot values: the same float
    # (a libm difference in one ulp of asin/atan2 could move it by ~1e-16 s)
    assert fast == pytest.approx(slow, rel=0, abs=1e-15)
    # and it is a root of q1-dot (eq. 18) on the dense output: the sign changes
    # across it
    assert scenes._q1dot(rolling, fast - 1e-9) * scenes._q1dot(rolling, fast + 1e-9) < 0


def test_cone_peak_across_dense_pieces_equals_scipy(rolling, monkeypatch):
    """The compiled bounded search on steps joined from two dense pieces equals
    scipy's minimize_scalar on the Python objective, with the same rhs count."""
    seg = rolling.segments[0]
    assert len(seg.pieces) > 1
    b = seg.pieces[0][1]                       # a piece boundary
    mu = rolling.system.laws[0].mu_s if np.isfinite(rolling.system.laws[0].mu_s) else 1.0
    assert _batch.cone_peak_on(seg, b - 4e-3, b + 4e-3, 0, mu) is not None
    res = mf.simulate(scenes.build("rattleback", law="rolling"), 5.0, rtol=1e-5, atol=1e-5)
    monkeypatch.setattr(_batch, "cone_peak_on", lambda *a, **k: None)
    ref = mf.simulate(scenes.build("rattleback", law="rolling"), 5.0, rtol=1e-5, atol=1e-5)
    # Brent's search operation for operation (the existing single-piece test's bound)
    assert res.max_cone_ratio == pytest.approx(ref.max_cone_ratio, rel=1e-12, abs=1e-15)
    assert res.nfev == ref.nfev


def test_sphere_closed_form_cached_equals_numpy_cross():
    cf = scenes.sphere_closed_form(scenes.build("sphere", u5=3.0, u1=0.5, u3=-1.0))
    w = np.asarray(cf.omega0, float)
    v = (np.array([0.0, *cf.v0]) + np.cross(w, np.array([-cf.radius, 0.0, 0.0])))[1:]
    np.testing.assert_array_equal(cf.slip_velocity0, v)
    k = cf.mu_k * cf.g * (1.0 + cf.mass * cf.radius**2 / cf.inertia)
    assert cf.slip_duration == float(np.linalg.norm(v) / k)
    # the cached value cannot be changed through the public property
    cf.slip_velocity0[0] = 99.0
    np.testing.assert_array_equal(cf.slip_velocity0, v)
    # closed form (sec. V): the path is continuous at t* and a line after it
    ts = cf.slip_duration
    x = cf.contact_path(np.array([ts - 1e-9, ts, ts + 1e-9]))
    assert np.allclose(x[0], x[1], atol=1e-8) and np.allclose(x[2], x[1], atol=1e-8)
    assert isinstance(cf, SphereSlipToRoll)


# ---- the derived quantities left until first read ---------------------------------
def _run_rolling():
    # Table 1's rolling row: its cone-peak refinement adds dense-output evaluations
    return mf.simulate(scenes.build("rattleback", law="rolling"), 5.0, rtol=1e-10, atol=1e-10)


def test_deferred_values_equal_eager_whatever_is_read_first(monkeypatch):
    lazy_nfev_first = _run_rolling()
    before = lazy_nfev_first.__dict__["_nfev"]       # the call's count, refinement not run
    assert lazy_nfev_first.deferred_s is None
    n1 = lazy_nfev_first.nfev
    assert lazy_nfev_first.deferred_s > 0
    lazy_sol_first = _run_rolling()
    lazy_sol_first.sol(2.5)                          # a dense evaluation before anything
    lazy_cone_first = _run_rolling()
    cone = lazy_cone_first.max_cone_ratio
    # eager: the deferred work run inside the call, in the same order (as before issue 13)
    monkeypatch.setattr(mf.Result, "_defer", lambda self, work: work(self))
    eager = _run_rolling()
    assert n1 > before                               # the refinement's evaluations count
    assert n1 == lazy_sol_first.nfev == lazy_cone_first.nfev == eager.nfev
    assert cone == lazy_nfev_first.max_cone_ratio == lazy_sol_first.max_cone_ratio \
        == eager.max_cone_ratio
    for r in (lazy_nfev_first, lazy_sol_first, lazy_cone_first):
        assert r.outputs == eager.outputs
        assert r.summary()["outputs"] == eager.summary()["outputs"]
    # and the peak is the refined one: at least every sampled ratio (1e-12: round-off)
    r = np.hypot(eager.tau[:, 0, 1], eager.tau[:, 0, 2]) / eager.tau[:, 0, 0]
    assert eager.max_cone_ratio >= r.max() * (1 - 1e-12)


def test_deferred_time_is_reported_apart_from_the_call(tmp_path):
    res = mf.simulate(scenes.build("sphere", eps_v=1e-5), 1.0)
    wall, tm = res.wall_s, dict(res.timing)
    d = res.summary()                          # reads the outputs: finishes the work
    assert res.deferred_s is not None and d["deferred_s"] == res.deferred_s
    assert res.wall_s == wall and res.timing == tm      # the call's own split unchanged
    assert "after the call" in res.report()
    # a recording reads everything: then nothing is left for later
    rec = mf.simulate(scenes.build("sphere", eps_v=1e-5), 1.0, record=str(tmp_path / "r.rrd"))
    assert rec.deferred_s == 0.0 and rec.__dict__["_deferred"] is None


def test_copy_of_a_result_carries_the_finished_values():
    import copy
    res = mf.simulate(scenes.build("sphere", eps_v=1e-5), 1.0)
    c = copy.copy(res)                      # __getstate__ finishes the deferred work
    assert res.deferred_s is not None and c.__dict__["_deferred"] is None
    assert c.max_cone_ratio == res.max_cone_ratio and c.nfev == res.nfev
    assert c.outputs == res.outputs


# ---- numpy's small-array set-up avoided, the same floats -------------------------
def test_unwrap_and_linspace_shortcuts_equal_numpy():
    """integrator._unwrap_deg (compiled) is np.degrees(np.unwrap(np.radians(q), axis=0))
    and _linspace0 is np.linspace(0, stop, n), bit for bit (signs of zeros included;
    NaN where numpy has NaN), on wrapped angle series with jumps, exact multiples of
    45 and 90 deg (the boundary cases of np.unwrap's floored remainder), NaN, inf
    and -0.0."""
    rng = np.random.default_rng(13)
    for trial in range(3000):
        m, nb = int(rng.integers(2, 300)), int(rng.integers(1, 3))
        q = rng.uniform(-180.0, 180.0, (m, nb)) * rng.choice([0.01, 1.0, 3.0])
        if trial % 7 == 0:
            q[rng.integers(0, m)] = np.nan
        if trial % 5 == 0:
            q = np.round(q / 90.0) * 90.0
        if trial % 3 == 0:
            q = np.round(q / 45.0) * 45.0
        if trial % 11 == 0:
            q[:] = -0.0
        if trial % 17 == 0:
            q[rng.integers(0, m)] = np.inf
        with np.errstate(invalid="ignore"):
            ref = np.degrees(np.unwrap(np.radians(q), axis=0))
        q0 = q.copy()
        got = integrator._unwrap_deg(q)
        assert np.array_equal(q, q0, equal_nan=True)    # the input is not changed
        assert np.array_equal(ref, got, equal_nan=True), trial
        num = ~np.isnan(ref)
        assert np.array_equal(np.signbit(ref[num]), np.signbit(got[num])), trial
    for trial in range(600):
        stop = float(rng.uniform(1e-3, 10.0)) * 10.0 ** int(rng.integers(-3, 3))
        n = int(rng.integers(2, 5000))
        assert np.array_equal(integrator._linspace0(stop, n), np.linspace(0.0, stop, n))


def test_gradient_shortcut_equals_numpy():
    """scenes._gradient (the spin-reversal search's q1-dot samples) is np.gradient(f, x)
    bit for bit: on linspace times (non-uniform spacing in floats), exactly uniform
    times (numpy's scalar-spacing branch), random sorted times, with NaN."""
    from multifric.scenes import _gradient
    rng = np.random.default_rng(31)
    for trial in range(900):
        n = int(rng.integers(2, 1200))
        if trial % 3 == 0:
            x = np.linspace(0.0, float(rng.uniform(0.1, 10.0)), n)
        elif trial % 3 == 1:
            x = np.arange(n) * 0.25
        else:
            x = np.sort(rng.uniform(0.0, 5.0, n))
        f = rng.normal(size=n)
        if trial % 13 == 0:
            f[rng.integers(0, n)] = np.nan
        assert np.array_equal(_gradient(f, x), np.gradient(f, x), equal_nan=True), trial


def test_segment_runs_equal_segment_index_and_runs():
    """_batch._segment_runs (one search for the segment ends) gives segment_index's
    indices and their runs, with empty segments, times on segment ends, times past
    the last end, one segment and no times."""
    from multifric.result import Segment
    rng = np.random.default_rng(7)
    for trial in range(1500):
        n, m = int(rng.integers(1, 8)), int(rng.integers(0, 60))
        grid = np.array([0.0, 0.1, 0.2, 0.25, 0.5, 0.7, 1.0])
        t1 = np.sort(rng.choice(grid, n) if trial % 2 else rng.uniform(0.0, 1.0, n))
        segs = [Segment(0.0, float(t), ()) for t in t1]
        ts = np.sort(rng.choice(np.r_[t1, rng.uniform(0.0, 1.1, m)], m)) if m else np.empty(0)
        si0 = _batch.segment_index(segs, ts)
        si, r = _batch._segment_runs(segs, ts)
        assert si.dtype == si0.dtype and np.array_equal(si, si0), trial
        assert np.array_equal(r, _batch._runs(si0)), trial


def test_compiled_cone_samples_equal_numpy():
    """integrator._cone_samples (the sampled cone ratios' maximum and the five
    highest candidates the refinement starts from) equals the numpy expressions it
    replaced: ratios with zero, negative, NaN and inf forces, ties (rounded and
    constant forces), one and two samples."""
    rng = np.random.default_rng(5)

    def numpy_way(fk, mu):
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.hypot(fk[:, 1], fk[:, 2]) / (mu * fk[:, 0])
        r = np.where(np.isfinite(r), r, 0.0)
        rmax = r.max()
        if len(r) < 3:
            return float(rmax), []
        inner = np.nonzero((r[1:-1] >= r[:-2]) & (r[1:-1] >= r[2:]))[0] + 1
        cand = np.union1d(inner, [j for j in (0, len(r) - 1) if r[j] == rmax]).astype(np.int64)
        return float(rmax), cand[np.argsort(-r[cand], kind="stable")[:5]].tolist()

    for trial in range(4000):
        n = int(rng.integers(1, 200))
        f = rng.normal(size=(n, 3))
        if trial % 3 == 0:
            f = np.round(f, 1)
        if trial % 4 == 0:
            f[:, 0] = np.abs(f[:, 0])
        if trial % 7 == 0:
            f[rng.integers(0, n), 0] = 0.0
        if trial % 11 == 0:
            f[rng.integers(0, n)] = np.nan
        if trial % 13 == 0:
            f[:, 1:] = 0.0
        if trial % 17 == 0:
            f[:] = f[0]
        if trial % 19 == 0:
            f[rng.integers(0, n), 1] = np.inf
        mu = float(rng.choice([0.3, 1.0, 0.25]))
        top = np.empty(6, dtype=np.int64)
        rmax = integrator._cone_samples(f, mu, np.empty(n), np.empty(n, dtype=np.int64), top)
        assert (rmax, top[:top[5]].tolist()) == numpy_way(f, mu), trial
