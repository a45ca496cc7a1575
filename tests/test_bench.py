"""The quick bench: its errors are the closed form's, its costs a plain run's, and it
writes a well-formed table (timings are never asserted)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import multifric as mf
from multifric.cli import main
from multifric.scenes import sphere_closed_form


def test_quick_bench_writes_table_json_and_plot(tmp_path, capsys):
    assert main(["bench", "sphere", "--quick", "--repeats", "1", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Pareto front" in out
    lines = (tmp_path / "bench.md").read_text().strip().splitlines()
    assert lines[0].startswith("| scene |") and set(lines[1]) <= set("|-:")
    ncol = lines[0].count("|")
    recs = json.loads((tmp_path / "bench.json").read_text())
    assert len(lines) == 2 + len(recs) and all(ln.count("|") == ncol for ln in lines)
    assert all(r["error"] >= 0 and r["nfev"] > 0 and r["wall_s"] > 0 for r in recs)
    assert (tmp_path / "bench.png").stat().st_size > 1000
    # the numbers: the reference is the closed form t*, error = |t - t*| / t* in %
    cf = sphere_closed_form(mf.scenes.build("sphere").params)
    v0 = float(np.linalg.norm(cf.slip_velocity0))
    k = v0 / cf.slip_duration
    for r in recs:
        assert r["reference"] == pytest.approx(cf.slip_duration, rel=1e-15)
        assert r["error"] == pytest.approx(100 * abs(r["value"] - r["reference"]) / r["reference"],
                                           rel=1e-12)
    # at tol 1e-9 the error is the law's own, eps_v (ln(|v0|/eps_v) - 1)/k late
    # (the solver's is ~1e-9 s, 1e-7 % of t*)
    e = recs[0]["params"]["eps_v"]
    law_err = 100 * e * (math.log(v0 / e) - 1.0) / k / cf.slip_duration
    tight = [r for r in recs if r["tol"] == 1e-9]
    assert tight and all(abs(r["error"] - law_err) < 1e-6 for r in tight)
    # each record's cost is that of the same plain run (nfev, steps, events counted by
    # the engine, not the bench); reduced and unified take the same steps (same
    # results to round-off); DOP853c and scipy's DOP853 the same nfev
    for r in recs[:3]:
        res = mf.simulate(mf.scenes.build("sphere", eps_v=e), 1.0, rtol=r["tol"], atol=r["tol"],
                          method=r["method"], formulation=r["formulation"])
        assert (r["nfev"], r["steps"], r["events"]) == (res.nfev, res.steps, len(res.events))
        assert r["value"] == pytest.approx(res.outputs["slip_duration"], abs=1e-12)
    by = {(r["method"], r["formulation"], r["tol"]): r for r in recs}
    for (m, f, tol), r in by.items():
        other = by.get(("DOP853c", "unified" if f == "reduced" else "reduced", tol))
        if m == "DOP853c" and other is not None:
            assert r["nfev"] == other["nfev"] and abs(r["value"] - other["value"]) < 1e-9
        twin = by.get(("DOP853c", f, tol))
        if m == "DOP853" and twin is not None:
            assert r["nfev"] == twin["nfev"]


def test_bench_rejects_unknown_scene(capsys):
    assert main(["bench", "no-such-scene"]) == 2
