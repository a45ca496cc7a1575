"""``multifric.compare`` and ``multifric compare`` (issue 3).

Tolerances are the issue's: sphere t* within 1e-4 % and path within 1e-6 m
of the closed form; top delta(2 s) classical vs two-phase (eps_v = 1e-7)
within 0.5 deg.  The stick-slip scene is the rattleback with mu_s = 0.3,
mu_k = 0.27 over 0.5 s (30 switches with the classical law).
"""

import json
import os
import shutil
import subprocess
import sys

import pytest

from multifric.cli import main
from multifric.compare import compare, markdown, parse_law_spec, to_json
from multifric.errors import ParameterError


# ---- law specs --------------------------------------------------------------
@pytest.mark.parametrize("spec, expect", [
    ("rolling", ("rolling", {})),
    ("two-phase:1e-9", ("two-phase", {"eps_v": 1e-9})),
    ("continuous:1e-3", ("continuous", {"eps_v": 1e-3})),
    ("classical:1e-4", ("classical", {"eps1": 1e-4, "eps2": 2e-4})),
    ("classical:1e-4:5e-4", ("classical", {"eps1": 1e-4, "eps2": 5e-4})),
    ("classical:switch_step=0.01", ("classical", {"switch_step": 0.01, "switch_at": "steps"})),
    (" two-phase : eps_v=1e-6 ", ("two-phase", {"eps_v": 1e-6})),
])
def test_parse_law_spec(spec, expect):
    assert parse_law_spec(spec) == expect


@pytest.mark.parametrize("spec, name", [
    ("coulomb", "law"), ("two-phase:abc", "eps_v"), ("rolling:1e-3", "law"),
    ("classical:1e-6:2e-6:3e-6", "law"), ("two-phase:eps1=1e-6", "eps1"),
])
def test_parse_law_spec_errors(spec, name):
    with pytest.raises(ParameterError) as ei:
        parse_law_spec(spec)
    assert ei.value.name == name


def test_closed_form_reference_only_for_the_sphere():
    with pytest.raises(ParameterError, match="reference"):
        compare("sleeping-top", laws=["classical"], reference="closed-form")


# ---- sphere: closed form ------------------------------------------------------
def test_compare_sphere_against_closed_form():
    recs = compare("sphere", laws=["classical", "two-phase", "continuous", "rolling"],
                   rtol=1e-10, atol=1e-10)
    by = {r["label"].split()[0] if not r["reference"] else "ref": r for r in recs}
    ref = recs[0]
    assert ref["reference"] and ref["law"] == "closed-form"
    assert ref["value"] == pytest.approx(0.8351366697774503, rel=1e-12)
    cl = by["classical"]
    # measured: t* 0.835136573 s, error 1.16e-5 %, path 4.5e-12 m, 1 switch, ~850 nfev
    assert cl["error_pct"] < 1e-4
    assert cl["path_max_deviation_m"] < 1e-6
    assert cl["n_switches"] == 1 and cl["nfev"] > 0 and cl["wall_s"] >= 0
    # two-phase at the scene's eps_v = 1e-5 (Table 3: 0.0017 %)
    assert by["two-phase"]["error_pct"] < 0.01
    # the continuous law never sticks: no slip duration, error unknown
    assert by["continuous"]["slip_duration"] is None and by["continuous"]["error"] is None
    # rolling cannot start a slipping sphere: reported, not raised
    assert by["rolling"]["status"] == "not run"
    assert "rolling constraints" in by["rolling"]["message"]
    md = markdown(recs)
    rows = [ln for ln in md.splitlines() if ln.startswith("|")]
    assert len(rows) == 2 + len(recs)  # header + rule + one line per record
    assert "not run" in md and "closed-form (reference)" in md


# ---- sleeping top --------------------------------------------------------------
def test_compare_sleeping_top_classical_vs_two_phase():
    recs = compare("sleeping-top", laws=["classical", "two-phase:1e-7"], reference="none")
    cl, tp = recs
    # measured (rtol 1e-8): 114.8928 vs 114.8986 deg; 2 switches each; nfev ~8,500 each
    assert abs(cl["delta_deg"] - tp["delta_deg"]) < 0.5
    assert cl["n_switches"] == tp["n_switches"] == 2
    assert cl["error"] is None
    for r in recs:
        assert r["status"] == "completed" and r["nfev"] > 1000 and r["steps"] > 0


# ---- stick-slip: switches against eps1, eps2, eps_v ------------------------------
def test_stick_slip_switch_counts_depend_on_eps():
    recs = compare("rattleback",
                   laws=["classical:1e-6", "classical:1e-4", "classical:1e-2", "two-phase"],
                   eps_v=[1e-5, 1e-3, 1e-2], reference="classical:1e-7", t_end=0.5,
                   mu_s=0.3, mu_k=0.27)
    assert all(r["status"] == "completed" for r in recs)
    labels = [r["label"] for r in recs]
    assert labels[0].startswith("classical eps1=1e-07") and recs[0]["reference"]
    assert len(recs) == 1 + 3 + 3
    sw = {r["label"]: r["n_switches"] for r in recs}
    q1 = {r["label"]: r["q1_deg"] for r in recs}
    c6, c4, c2 = "classical eps1=1e-06 eps2=2e-06", "classical eps1=0.0001 eps2=0.0002", \
        "classical eps1=0.01 eps2=0.02"
    # measured: 30, 30, 34 switches; q1(0.5 s) 98.2917, 98.2910, 99.3757 deg
    assert all(s >= 10 for s in sw.values())  # it really sticks and slips repeatedly
    assert abs(q1[c6] - q1[c4]) < 0.01 and sw[c6] == sw[c4]
    assert abs(q1[c2] - q1[c6]) > 0.3 and sw[c2] != sw[c6]
    # two-phase: measured 21 / 12 / 35 switches for eps_v = 1e-5 / 1e-3 / 1e-2
    tp = [r for r in recs if r["law"] == "two-phase"]
    assert len({r["n_switches"] for r in tp}) == 3
    assert abs(tp[0]["q1_deg"] - q1[c6]) < abs(tp[1]["q1_deg"] - q1[c6])
    md = markdown(recs)
    assert "switches" in md and "eps_v=0.001" in md


def test_steps_policy_through_compare():
    recs = compare("sleeping-top", laws=["classical", "classical:switch_step=0.01"],
                   reference="none")
    ev, st = recs
    assert st["switch_at"] == "steps" and ev["switch_at"] == "events"
    assert st["n_switches"] == 2 and st["n_events"] > 150  # one check per 0.01 s
    # measured: 114.585 vs 114.893 deg
    assert 0.1 < abs(st["delta_deg"] - ev["delta_deg"]) < 1.0
    assert "switch at steps" in markdown(recs)


# ---- CLI -------------------------------------------------------------------------
def test_cli_compare_sphere_writes_json_and_md(tmp_path, capsys):
    js, md = tmp_path / "out" / "s.json", tmp_path / "s.md"
    assert main(["compare", "sphere", "--json", str(js), "--md", str(md)]) == 0
    out = capsys.readouterr().out
    assert "| law | parameters |" in out and "classical" in out
    doc = json.loads(js.read_text())
    assert doc["scene"] == "sphere" and doc["reference"] == "closed-form"
    assert [r["law"] for r in doc["records"]] == ["closed-form", "classical", "two-phase",
                                                   "continuous", "rolling"]
    assert md.read_text().startswith("### sphere")
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".part")]


def test_cli_compare_errors_are_one_line(capsys):
    assert main(["compare", "sleeping-top", "--laws", "classical:1e-6:1e-7"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("multifric: error: eps1=") and "\n" not in err


def test_cli_compare_sleeping_top_subprocess(tmp_path):
    """As a user runs it after installing: the console script if present."""
    exe = shutil.which("multifric")
    cmd = [exe] if exe else [sys.executable, "-m", "multifric.cli"]
    js = tmp_path / "top.json"
    p = subprocess.run(cmd + ["compare", "sleeping-top", "--json", str(js)], capture_output=True,
                       text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "sleeping-top: laws compared" in p.stdout
    doc = json.loads(js.read_text())
    assert doc["reference"] == "two-phase:1e-9"
    recs = {r["law"]: r for r in doc["records"] if not r["reference"]}
    assert set(recs) == {"classical", "two-phase", "continuous", "rolling"}
    assert abs(recs["classical"]["error"]) < 0.5  # deg, vs two-phase eps_v = 1e-9


def test_to_json_roundtrip():
    recs = compare("sphere", laws=["classical"], t_end=0.5)
    doc = json.loads(to_json(recs))
    assert doc["records"][1]["slip_duration"] is None  # still slipping at 0.5 s
    assert doc["records"][1]["n_switches"] == 0
