"""The command line: run --json fields, list, reproduce, error handling."""

import json
import subprocess
import sys

import pytest


FIELDS = ["scene", "law", "parameters", "t_end", "q1_deg", "q2_deg", "q3_deg", "delta_deg",
          "u", "events", "status", "nfev", "steps", "wall_s", "energy_initial",
          "energy_final", "max_cone_ratio", "outputs"]


def cli(*args):
    return subprocess.run([sys.executable, "-m", "multifric.cli", *args],
                          capture_output=True, text=True, timeout=600)


def test_run_rattleback_rolling_json(tmp_path):
    out = tmp_path / "out.json"
    p = cli("run", "rattleback", "--law", "rolling", "--json", str(out))
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    for f in FIELDS:
        assert f in d, f
    assert d["status"] == "completed" and d["law"] == "rolling"
    assert abs(abs(d["q1_deg"]) - 157.57) < 0.01
    assert len(d["u"]) == 6 and d["events"] == []
    assert abs(d["energy_final"] - d["energy_initial"]) < 1e-9 * d["energy_initial"]
    assert 0 < d["max_cone_ratio"] < 1
    assert "q1" in p.stdout and "nfev" in p.stdout


def test_sphere_json_has_slip_duration(tmp_path):
    out = tmp_path / "s.json"
    p = cli("run", "sphere", "--json", str(out))
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert abs(d["outputs"]["slip_duration"] - 0.83512) < 1e-4
    assert d["events"][0]["from"] == "slip" and d["events"][0]["to"] == "stick"


def test_list_shows_parameters_with_units():
    p = cli("list")
    assert p.returncode == 0
    for s in ("rattleback", "sleeping-top", "sphere", "I23", "kg m^2", "eps_v", "m/s"):
        assert s in p.stdout


# Bad input (one line, exit 2, no traceback) is tested once, in tests/test_bad_input.py:
# every case in-process through cli.main, and one through a real subprocess.


def test_reproduce_one_table_writes_only_its_figures(tmp_path):
    # table3 is the sphere's: its Fig. 11 and recording, not the rattleback's and top's
    # runs and figures too (they were all written, a new-user review)
    pytest.importorskip("matplotlib")
    p = cli("reproduce", "table3", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert sorted(f.name for f in tmp_path.iterdir()) == [
        "fig11_sphere_contact_path.png", "reproduce.json", "sphere.rrd", "table3.md"]


def test_reproduce_table3_writes_markdown(tmp_path):
    p = cli("reproduce", "table3", "--out", str(tmp_path), "--no-figures")
    assert p.returncode == 0, p.stderr
    md = (tmp_path / "table3.md").read_text()
    assert "| eps_v=1e-1 | two-phase | 4.05 |" in md
    d = json.loads((tmp_path / "reproduce.json").read_text())
    for rec in d["table3"]:
        assert rec["ours"] <= max(rec["paper"], 3e-5)
