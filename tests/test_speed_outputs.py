"""Issue 13: output samples in compiled batch code, the timing split, the compile
notice, and the command line's one-line errors (no timed tests: speed is measured
by benchmarks/)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import multifric as mf
from multifric import _batch, integrator
from multifric._compile import CompileWatch
from multifric.cli import main

# (scene, build options, t_end, simulate options): every solver family whose dense
# output the batch code evaluates (compiled DOP853, compiled Radau IIA, scipy's
# DOP853 and the guarded LSODA) and laws with events (phase changes mid-run)
CASES = [
    ("rattleback", {"law": "rolling"}, 2.0, {"rtol": 1e-6, "atol": 1e-6}),
    ("sphere", {"eps_v": 1e-5}, 1.0, {"rtol": 1e-10, "atol": 1e-10}),
    ("sleeping-top", {"law": "classical"}, 0.5, {"rtol": 1e-8, "atol": 1e-8}),
    ("rattleback", {"law": "continuous", "eps_v": 1e-3}, 0.5, {"rtol": 1e-6, "atol": 1e-6,
                                                               "method": "Radau5c"}),
    ("sphere", {"eps_v": 1e-5}, 1.0, {"rtol": 1e-8, "atol": 1e-8, "method": "DOP853"}),
    ("sphere", {"eps_v": 1e-5}, 1.0, {"rtol": 1e-8, "atol": 1e-8, "method": "LSODAc"}),
]
NAMES = ["y", "q123", "delta", "xc", "tau", "phase", "vs", "energy"]


def _python_outputs(res, ts):
    """The per-sample Python evaluation (integrator._outputs_python) at times ts."""
    stub = mf.Result.__new__(mf.Result)
    stub.segments = res.segments

    class _Eng:
        segments = res.segments
    return integrator._outputs_python(None, res.system, _Eng, stub, ts, True)


@pytest.mark.parametrize("scene,ov,t_end,kw", CASES)
def test_batch_outputs_equal_per_sample_python(scene, ov, t_end, kw):
    res = mf.simulate(mf.scenes.build(scene, **ov), t_end, **kw)
    assert res.status == "completed"
    rng = np.random.default_rng(13)
    # random sample times, plus the ends and every event time (segment boundaries)
    ts = np.sort(np.concatenate((rng.uniform(0.0, res.t_final, 300), [0.0, res.t_final],
                                 [e.t for e in res.events])))
    assert integrator._compiled_outputs(res.system, res.segments)
    batch = integrator._outputs_batch(res.system, res.segments, ts)
    ref = _python_outputs(res, ts)
    for name, a, b in zip(NAMES, batch, ref):
        assert a.shape == b.shape, name
        if name == "phase":
            assert (a == b).all()
            continue
        assert np.array_equal(np.isnan(a), np.isnan(b)), name
        # the same operations in compiled code: equal to round-off.  1e-12 relative to
        # max(|value|, 1) (angles in degrees, forces in N, energy in J are all O(1-100))
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12, err_msg=name)
    # and the Result's own arrays are the batch values at its sample times
    np.testing.assert_array_equal(res.tau, integrator._outputs_batch(res.system, res.segments,
                                                                     res.t)[4])


@pytest.mark.parametrize("scene,ov,t_end,kw", CASES[:3])
def test_compiled_cone_peak_equals_scipy_bounded_search(scene, ov, t_end, kw, monkeypatch):
    """The compiled Brent search (cone_peak) is scipy's minimize_scalar(bounded),
    operation for operation: same peak, same rhs-evaluation count."""
    res = mf.simulate(mf.scenes.build(scene, **ov), t_end, **kw)
    monkeypatch.setattr(_batch, "cone_peak_on", lambda *a, **k: None)
    ref = mf.simulate(mf.scenes.build(scene, **ov), t_end, **kw)
    assert res.max_cone_ratio > 0
    assert res.max_cone_ratio == pytest.approx(ref.max_cone_ratio, rel=1e-12, abs=1e-15)
    assert res.nfev == ref.nfev


def test_sol_array_equals_scalar_calls():
    res = mf.simulate(mf.scenes.build("sphere", eps_v=1e-5), 1.0)
    ts = np.array([0.7, 0.0, 0.31, res.t_final, 0.31, 1e-3])   # unsorted, repeated
    Y = res.sol(ts)
    assert Y.shape == (res.y.shape[1], ts.size)
    for j, t in enumerate(ts):
        np.testing.assert_allclose(Y[:, j], res.sol(float(t)), rtol=1e-14, atol=1e-15)
    # and the samples: sol at the output times is the stored state
    np.testing.assert_allclose(res.sol(res.t).T, res.y, rtol=1e-14, atol=1e-15)


def test_timing_split_adds_up_and_is_in_the_summary(tmp_path):
    rrd = tmp_path / "run.rrd"
    res = mf.simulate(mf.scenes.build("sphere", eps_v=1e-5), 1.0, record=str(rrd))
    tm = res.timing
    assert set(tm) == {"setup", "integration", "results", "recording", "compile", "total"}
    assert all(v >= 0 for v in tm.values())
    assert tm["recording"] > 0 and rrd.exists()
    parts = tm["setup"] + tm["integration"] + tm["results"] + tm["recording"]
    # the parts are disjoint intervals inside the call: their sum cannot exceed it
    assert parts <= tm["total"] + 1e-9
    assert res.wall_s == pytest.approx(tm["total"] - tm["compile"], abs=1e-12)
    assert res.compiled_s == tm["compile"]
    d = json.loads(res.to_json())
    assert d["wall_s"] == res.wall_s and d["timing"] == tm and d["compiled_s"] == res.compiled_s
    assert "integration" in res.report() and "setup" in res.report()


def test_warm_run_is_not_marked_compiled():
    mf.simulate(mf.scenes.build("sphere"), 0.1)        # compiles or loads, if needed
    res = mf.simulate(mf.scenes.build("sphere"), 0.1)
    assert res.compiled_s == 0.0 and res.timing["compile"] == 0.0
    assert res.wall_s == res.timing["total"]


def test_compile_watch_times_compiles_and_announces_once(capsys, monkeypatch):
    """numba's compile events (fired only on a real compile, not a cache load) are
    timed and the notice is printed once, on stderr."""
    from numba import njit
    from numba.core import event as ev
    from multifric import _compile
    monkeypatch.setattr(_compile.WATCH, "announced", True)   # the global one stays quiet
    ns = {"__name__": "multifric._probe"}        # a function of a multifric module
    exec("def f(x):\n    return 2.0 * x + 1.0\n\ndef g(x):\n    return x * x\n", ns)
    watch = CompileWatch()
    ev.register("numba:compile", watch)
    try:
        assert njit(ns["f"])(1.0) == 3.0
        assert njit(ns["g"])(3.0) == 9.0
        assert njit(ns["f"])(2.0) == 5.0             # a new dispatcher: compiles again
    finally:
        ev.unregister("numba:compile", watch)
    assert watch.count == 3 and watch.total_s > 0
    err = capsys.readouterr().err
    assert err.count("multifric: compiling ") == 1
    # with the ahead-of-time kernel (multifric._aot) a compile can only be of a part it
    # does not hold (here the probe), and the notice says so
    from multifric import _aot
    part = "a part of the numba kernel" if _aot._load()[0] is not None else "the numba kernel"
    assert f"multifric: compiling {part}" in err, err
    # a function of another module is not ours: not counted
    other = CompileWatch()
    ev.register("numba:compile", other)
    try:
        njit(lambda x: x + 2.0)(1.0)
    finally:
        ev.unregister("numba:compile", other)
    assert other.count == 0 and not other.announced


@pytest.mark.slow
def test_cold_cache_run_is_marked_compiled(tmp_path):
    """A run on an empty numba cache says so once on stderr and reports the compile
    time apart from its cost (about 15-25 s: slow).  The just-in-time kernel
    (``MULTIFRIC_AOT=0``): the ahead-of-time one compiles nothing here."""
    out = tmp_path / "s.json"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), MULTIFRIC_AOT="0")
    p = subprocess.run([sys.executable, "-m", "multifric.cli", "run", "sphere", "--json",
                        str(out)], capture_output=True, text=True, env=env, timeout=900)
    assert p.returncode == 0, p.stderr
    assert p.stderr.count("compiling the numba kernel") == 1
    d = json.loads(out.read_text())
    assert d["compiled_s"] > 1.0 and d["timing"]["compile"] == d["compiled_s"]
    assert d["wall_s"] < d["timing"]["total"] - 1.0


# ---- command line ------------------------------------------------------------
def test_negative_eps_v_reaches_the_validator(capsys):
    assert main(["run", "sphere", "--eps-v", "-1e-3"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "multifric: error: eps_v=-0.001: must be > 0"
    assert err.count("\n") == 1


@pytest.mark.parametrize("argv", [
    ["run", "sphere", "--eps-v"],                 # missing value
    ["run", "sphere", "--eps-v", "abc"],          # not a number
    ["run"],                                      # missing positional
    ["nosuch"],                                   # unknown command
    ["run", "sphere", "--bogus", "1"],            # unknown option
    ["bench", "--repeats", "x"],                  # bad int
    [],                                           # no command
])
def test_argparse_errors_are_one_line_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as ex:
        main(argv)
    assert ex.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error:" in err and "usage:" not in err


@pytest.mark.parametrize("cmd", ["run", "bench", "list", "reproduce"])
def test_unknown_option_names_the_command_and_its_help(cmd, capsys):
    # the error comes from the command the option was given to, pointing at its --help
    argv = [cmd] + (["sphere"] if cmd in ("run", "bench") else []) + ["--bogus=1"]
    with pytest.raises(SystemExit) as ex:
        main(argv)
    assert ex.value.code == 2
    err = capsys.readouterr().err
    assert err == (f"multifric {cmd}: error: unrecognized arguments: --bogus=1 "
                   f"(see multifric {cmd} --help)\n")


def test_negative_numbers_in_all_notations_are_values(capsys):
    # -.5, -2 and -1E-2 are values; each reaches its parameter's check
    for opt, val, name in (("--mu-s", "-.5", "mu_s"), ("--t-end", "-2", "t_end"),
                           ("--eps-v", "-1E-2", "eps_v")):
        assert main(["run", "sphere", opt, val]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"multifric: error: {name}=") and err.count("\n") == 1
