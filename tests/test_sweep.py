"""Parameter sweeps on a real Dask LocalCluster (2 worker processes, loopback only).

Nothing is mocked: the workers are separate processes that load the compiled
kernels themselves; a killed worker is killed by its pid with SIGKILL; the
dataset is read back from the Parquet files on disk.  The runs are the
sphere of sec. V (~20 ms each) so the whole file takes well under 90 s, most of
it the workers' one-time kernel load.
"""

import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import multifric as mf
from multifric.cli import main
from multifric.errors import ParameterError

distributed = pytest.importorskip("distributed")
pd = pytest.importorskip("pandas")
from multifric import sweep as sw  # noqa: E402

#: 40 cheap sphere runs: slipping speed u5 (m/s) x kinetic coefficient mu_k
GRID = {"u5": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0], "mu_k": [0.26, 0.28, 0.3, 0.32, 0.33]}
COMPARED = ["status", "nfev", "steps", "n_events", "q1_final_deg", "delta_final_deg",
            "slip_duration", "slip_duration_error_pct", "path_max_deviation_m"]


@pytest.fixture(scope="module")
def client():
    import logging
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                       silence_logs=logging.ERROR)
    c = distributed.Client(cluster, set_as_default=False)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def reference():
    """The same 40 runs made one by one in this process with mf.simulate."""
    rows = {}
    for u5 in GRID["u5"]:
        for mu_k in GRID["mu_k"]:
            res = mf.simulate(mf.scenes.build("sphere", u5=u5, mu_k=mu_k), 1.0)
            out = {"status": res.status, "nfev": res.nfev, "steps": res.steps,
                   "n_events": res.n_events, "q1_final_deg": float(res.q1_deg[-1]),
                   "delta_final_deg": float(res.delta_deg[-1, 0])}
            for k in ("slip_duration", "slip_duration_error_pct", "path_max_deviation_m"):
                v = res.outputs.get(k)
                out[k] = math.nan if v is None else float(v)
            rows[(u5, mu_k)] = out
    return rows


def assert_rows_equal(df, reference):
    assert len(df) == len(reference)
    for r in df.to_dict("records"):
        ref = reference[(r["u5"], r["mu_k"])]
        for k in COMPARED:
            a, b = r[k], ref[k]
            # same compiled code, same inputs, deterministic algorithm: bit-identical
            # in a worker process and here, so compared exactly (NaN = "no stick")
            if isinstance(b, float) and math.isnan(b):
                assert math.isnan(a), (k, r)
            else:
                assert a == b, (k, a, b)


def part_files(path):
    return sorted(p for p in os.listdir(path) if p.startswith("part-"))


# ---- the engine stays free of the sweep's dependencies ------------------------------
def test_engine_does_not_import_dask_pandas():
    code = ("import sys, multifric\n"
            "multifric.simulate(multifric.scenes.build('sphere'), 0.01)\n"
            "print(sorted(m for m in ('dask', 'distributed', 'pandas', 'pyarrow', 'tqdm') "
            "if m in sys.modules))\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"
    assert callable(mf.sweep) and mf.latin_hypercube is sw.latin_hypercube


# ---- building the runs (no cluster) ---------------------------------------------------
def test_ranges_and_grid():
    assert sw.parse_range("u1", "-6:6:25")[12] == 0.0 and len(sw.parse_range("u1", "-6:6:25")) == 25
    assert sw.parse_range("u1", "1,2.5") == [1.0, 2.5]
    runs = sw.grid_runs({"a": "0:1:3", "b": [5, 6]})
    assert len(runs) == 6 and runs[1] == {"a": 0.0, "b": 6.0}   # last name fastest
    for bad in ("", "1:2:0", "1:2", "1:x:3", "1:2:2.5", "a,b", "1:inf:3", "3:3:4"):
        with pytest.raises(ParameterError):
            sw.parse_range("u1", bad)
    with pytest.raises(ParameterError):
        sw.grid_runs({"u1": []})


def test_latin_hypercube_strata():
    n = 17
    t = sw.latin_hypercube({"u1": (-6, 6), "I23": "-4e-5:4e-5"}, n, seed=3)
    assert t.shape == (n, 2)
    for col, (lo, hi) in (("u1", (-6, 6)), ("I23", (-4e-5, 4e-5))):
        strata = np.floor((t[col].to_numpy() - lo) / (hi - lo) * n).astype(int)
        assert sorted(strata) == list(range(n))    # one sample in each of the n strata
    assert t.equals(sw.latin_hypercube({"u1": (-6, 6), "I23": "-4e-5:4e-5"}, n, seed=3))
    assert not t.equals(sw.latin_hypercube({"u1": (-6, 6), "I23": "-4e-5:4e-5"}, n, seed=4))


# ---- acceptance: a cluster sweep gives the in-process rows ---------------------------
def test_sweep_matches_in_process_runs(client, reference, tmp_path):
    out = tmp_path / "s.parquet"
    df = mf.sweep("sphere", grid=GRID, client=client, out=out, batch_size=4, progress=False)
    assert df.attrs["computed"] == 40 and df.attrs["complete"]
    assert df["run_id"].is_unique and list(df["run"]) == list(range(40))
    assert_rows_equal(df, reference)
    # the rows came from both worker processes, not from this one
    assert len(set(df["worker"])) == 2 and f":{os.getpid()}" not in " ".join(df["worker"])
    # on disk: one part file per batch, the spec beside them, same rows read back
    assert len(part_files(out)) == 10
    spec = json.loads((out / "_sweep.json").read_text())
    assert spec["scene"] == "sphere" and spec["n_runs"] == 40 and spec["parameters"] == ["u5", "mu_k"]
    back = sw.read(out)
    assert_rows_equal(back, reference)
    # the scene outputs the sweep documents are the ones the scene computes
    res = mf.simulate(mf.scenes.build("sphere"), 1.0)
    assert set(res.outputs) <= set(sw.SCENE_OUTPUTS["sphere"]) <= set(df.columns)
    # rerun: everything is read back, nothing computed
    again = mf.sweep("sphere", grid=GRID, client=client, out=out, progress=False)
    assert again.attrs["computed"] == 0 and again.attrs["reused"] == 40
    assert_rows_equal(again, reference)


def test_failed_runs_are_rows(client):
    def scene(r, u5):          # a scene function; raises for one value
        if u5 > 4:
            raise RuntimeError("no such ball")
        return mf.scenes.build("sphere", r=r, u5=u5)

    # a scene that cannot be built is "not run"; a run that raises is "error";
    # a run whose own value is bad (t_end < 0) does not stop the others
    df = mf.sweep(scene, grid={"r": [1.0, -1.0], "u5": [3.0, 5.0], "t_end": [0.5, -1.0]},
                  t_end=1.0, client=client, out=None, progress=False)
    st = dict(zip(zip(df["r"], df["u5"], df["t_end"]), df["status"]))
    assert st == {(1.0, 3.0, 0.5): "completed", (1.0, 3.0, -1.0): "error",
                  (1.0, 5.0, 0.5): "not run", (1.0, 5.0, -1.0): "not run",
                  (-1.0, 3.0, 0.5): "not run", (-1.0, 3.0, -1.0): "not run",
                  (-1.0, 5.0, 0.5): "not run", (-1.0, 5.0, -1.0): "not run"}
    msg = df.set_index(["r", "u5", "t_end"])["message"]
    assert "no such ball" in msg[(1.0, 5.0, 0.5)] and "r=-1" in msg[(-1.0, 3.0, 0.5)]
    assert "t_end" in msg[(1.0, 3.0, -1.0)]
    assert df.loc[df["status"] == "completed", "nfev"].iloc[0] > 0
    assert df.loc[df["status"] == "completed", "t_final"].iloc[0] == 0.5


# ---- acceptance: a worker killed mid-sweep -------------------------------------------
def test_killed_worker_loses_no_row(client, reference, tmp_path):
    killed = {}

    def kill_one(info):
        if killed:
            return
        proc = client.processing()
        busy = [w for w, keys in proc.items() if keys]
        assert busy, "no worker had a task in flight: the kill would test nothing"
        pids = client.run(os.getpid)
        killed["pid"], killed["tasks"] = pids[busy[0]], list(proc[busy[0]])
        os.kill(killed["pid"], signal.SIGKILL)

    out = tmp_path / "k.parquet"
    df = mf.sweep("sphere", grid=GRID, client=client, out=out, batch_size=2, progress=False,
                  on_batch=kill_one)
    assert killed["tasks"]
    with pytest.raises(ProcessLookupError):
        os.kill(killed["pid"], 0)                  # it really died
    assert df.attrs["complete"] and df.attrs["lost"] == 0
    assert df["run_id"].is_unique and len(df) == 40
    assert_rows_equal(df, reference)
    back = sw.read(out)
    assert len(back) == 40 and back["run_id"].is_unique
    rows_on_disk = sum(len(pd.read_parquet(out / p)) for p in part_files(out))
    assert rows_on_disk == 40                      # no run written twice


# ---- acceptance: interrupted, then resumed ---------------------------------------------
def test_interrupted_sweep_resumes_with_only_the_rest(client, reference, tmp_path):
    out = tmp_path / "r.parquet"
    seen = []

    def stop_after_3(info):
        seen.append(len(info["rows"]))
        if info["batches"] == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        mf.sweep("sphere", grid=GRID, client=client, out=out, batch_size=4, progress=False,
                 on_batch=stop_after_3)
    assert seen == [4, 4, 4]
    kept = sw.read(out)
    assert len(kept) == 12 and len(part_files(out)) == 3

    made = []
    df = mf.sweep("sphere", grid=GRID, client=client, out=out, batch_size=4, progress=False,
                  on_batch=lambda info: made.extend(info["rows"]))
    assert len(made) == 28                          # runs made by the rerun: only the rest
    assert not set(r["run_id"] for r in made) & set(kept["run_id"])
    assert df.attrs["computed"] == 28 and df.attrs["reused"] == 12
    assert_rows_equal(df, reference)

    # max_batches stops early too; the rest comes on the next call
    out2 = tmp_path / "m.parquet"
    part = mf.sweep("sphere", grid=GRID, client=client, out=out2, batch_size=8,
                    max_batches=2, progress=False)
    assert not part.attrs["complete"] and part.attrs["computed"] == 16 and len(part) == 16
    rest = mf.sweep("sphere", grid=GRID, client=client, out=out2, batch_size=8, progress=False)
    assert rest.attrs["computed"] == 24 and len(rest) == 40


# ---- bad input -----------------------------------------------------------------------
def test_bad_input_one_line_errors(tmp_path, capsys):
    cases = [
        (dict(grid={"u7": [1.0]}), "u7"),                       # unknown parameter
        (dict(grid={"u5": []}), "u5"),                          # empty list
        (dict(grid={"u5": "1:2:0"}), "u5"),                     # empty range
        (dict(grid={"u5": "1:2"}), "u5"),                       # malformed range
        (dict(grid={"u5": [1.0]}, outputs=["spin"]), "outputs"),  # unknown output
        (dict(grid={"u5": [1.0]}, samples=[{"u5": 1.0}]), "grid"),
    ]
    for kw, name in cases:
        with pytest.raises(ParameterError) as e:
            mf.sweep("sphere", out=None, **kw)
        assert e.value.name == name and "\n" not in str(e.value)
    with pytest.raises(ParameterError):
        mf.sweep("cube", grid={"u5": [1.0]}, out=None)

    for argv in (["sweep", "sphere", "--grid", "u7=1:2:3"],
                 ["sweep", "sphere", "--grid", "u5=1:2:0"],
                 ["sweep", "sphere", "--grid", "u5=1:x:3"],
                 ["sweep", "sphere", "--grid", "u5"],
                 ["sweep", "sphere"],
                 ["sweep", "sphere", "--grid", "u5=1:2:3", "--out", str(tmp_path)]):
        assert main(argv + ["--quiet"]) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("multifric: error: ") and err.count("\n") == 1, err


def test_unreachable_scheduler_fails_within_timeout(capsys):
    t0 = time.perf_counter()
    with pytest.raises(ParameterError) as e:
        mf.sweep("sphere", grid={"u5": [1.0]}, scheduler="tcp://127.0.0.1:9", timeout=2.0,
                 out=None)
    # timeout 2 s, plus up to 5 s for Dask to give up its last connection attempt
    # on a loaded machine
    assert time.perf_counter() - t0 < 7.0
    assert e.value.name == "scheduler" and "within 2 s" in str(e.value)
    assert main(["sweep", "sphere", "--grid", "u5=1", "--scheduler", "tcp://127.0.0.1:9",
                 "--timeout", "1", "--out", "unused.parquet"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert not os.path.exists("unused.parquet")


def test_existing_output_with_another_spec(client, tmp_path, capsys):
    out = tmp_path / "o.parquet"
    g1 = {"u5": [1.0, 2.0]}
    g2 = {"u5": [1.0, 2.0, 3.0]}
    mf.sweep("sphere", grid=g1, client=client, out=out, progress=False)
    before = sorted(os.listdir(out))
    with pytest.raises(ParameterError) as e:
        mf.sweep("sphere", grid=g2, client=client, out=out, progress=False)
    assert e.value.name == "out" and sorted(os.listdir(out)) == before   # untouched
    argv = ["sweep", "sphere", "--grid", "u5=1,2,3", "--scheduler",
            client.scheduler.address, "--out", str(out), "--quiet"]
    assert main(argv) == 2
    assert capsys.readouterr().err.count("\n") == 1
    # --resume keeps the two matching rows and makes the third
    df = mf.sweep("sphere", grid=g2, client=client, out=out, resume=True, progress=False)
    assert df.attrs["reused"] == 2 and df.attrs["computed"] == 1 and len(df) == 3
    # --overwrite replaces it (CLI, with a plot)
    png = tmp_path / "o.png"
    assert main(["sweep", "sphere", "--grid", "u5=4,5", "--scheduler", client.scheduler.address,
                 "--out", str(out), "--overwrite", "--plot", str(png), "--quiet"]) == 0
    assert "2 runs: 2 computed" in capsys.readouterr().out
    back = sw.read(out)
    assert sorted(back["u5"]) == [4.0, 5.0]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ---- the embedded default -----------------------------------------------------------
def test_embedded_local_cluster_started_and_closed(tmp_path):
    df = mf.sweep("sphere", grid={"u5": [1.0, 2.0]}, workers=1, out=tmp_path / "e.parquet",
                  progress=False)
    assert df.attrs["scheduler_address"].startswith("tcp://127.0.0.1:")   # loopback only
    assert df.attrs["n_workers"] == 1 and (df["status"] == "completed").all()
    pid = int(df["worker"].iloc[0].rsplit(":", 1)[1])
    assert pid != os.getpid()
    for _ in range(50):   # the worker process is gone once the sweep returns (closed)
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        pytest.fail(f"worker process {pid} still running after the sweep")


# ---- the example runs (a 3 x 2 grid on the test cluster) ------------------------------
def test_reversal_map_example(client, tmp_path):
    ex = os.path.join(os.path.dirname(__file__), os.pardir, "examples", "reversal_map.py")
    png = tmp_path / "map.png"
    p = subprocess.run([sys.executable, ex, "--u1", "3", "--i23", "2", "--png", str(png),
                        "--data", str(tmp_path / "map.parquet"),
                        "--scheduler", client.scheduler.address],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "6 runs (6 computed, 0 reused), 6 completed" in p.stdout
    # the grid's I23 = -4e-5 and +4e-5 rows: the spin ends against the sign of I23
    # (the map's claim), for all three initial spins -6, 0, 6 rad/s
    assert "I23 >= +1.2e-5: 3 runs, final spin signs [-1]" in p.stdout
    assert "I23 <= -1.2e-5: 3 runs, final spin signs [1]" in p.stdout
    assert png.read_bytes()[:4] == b"\x89PNG"


# ---- Ctrl-C at the command line ---------------------------------------------------------
def test_ctrl_c_keeps_finished_rows(client, tmp_path):
    # 80 rattleback runs of 3 s: long enough that the sweep is still running when the first
    # part file appears (30 runs of 1 s could finish before the signal on a fast machine).
    # The child gets SIGINT's default disposition: a test run started in the background
    # by a shell without job control (a CI runner, `pytest ... &`) has SIGINT ignored, a
    # child would inherit that, Python then installs no KeyboardInterrupt handler, and
    # the sweep ran to the end in all 3 attempts (2026-12-17; blamed on load before).
    # On a loaded machine the driver can be starved while the worker computes, then write
    # every part at once and exit before the signal: such an attempt proves nothing and is
    # repeated (at most 3; the Ctrl-C path must be met by one of them)
    grid = ["--grid", "u1=2:6:40", "--grid", "I23=1e-5,2e-5"]
    for attempt in range(3):
        out = tmp_path / f"c{attempt}.parquet"
        cmd = [sys.executable, "-m", "multifric.cli", "sweep", "rattleback", *grid,
               "--t-end", "3", "--out", str(out), "--scheduler", client.scheduler.address,
               "--batch-size", "1", "--quiet"]
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        t0 = time.time()
        while not (out.is_dir() and part_files(out)) and time.time() - t0 < 120:
            time.sleep(0.01)
        p.send_signal(signal.SIGINT)                      # what Ctrl-C sends
        _, err = p.communicate(timeout=60)
        if p.returncode == 0 and len(sw.read(out)) == 80:
            continue                                      # finished before the signal
        break
    assert p.returncode == 130 and "multifric: interrupted" in err, (attempt, err)
    kept = sw.read(out)
    assert 1 <= len(kept) < 80 and (kept["status"] == "completed").all()
    df = mf.sweep("rattleback", grid={"u1": "2:6:40", "I23": [1e-5, 2e-5]}, t_end=3.0,
                  client=client, out=out, progress=False)
    assert df.attrs["reused"] == len(kept) and df.attrs["computed"] == 80 - len(kept)
    assert len(df) == 80 and df["run_id"].is_unique
