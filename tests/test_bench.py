"""The quick bench runs and writes a well-formed table (timings are never asserted)."""

from __future__ import annotations

import json

from multifric.cli import main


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


def test_bench_rejects_unknown_scene(capsys):
    assert main(["bench", "no-such-scene"]) == 2
