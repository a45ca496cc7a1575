"""``multifric compare`` / ``run --json`` for the contact engine's scenes (issue 9)."""

from __future__ import annotations

import json
import math

import pytest

from multifric.cli import main


def test_compare_incline_laws_against_closed_forms(tmp_path, capsys):
    """Coulomb rolls (x = 5/14 g sin(a) t^2), frictionless slides (x = 1/2 g sin(a) t^2),
    the regularised law creeps (its slip error falls ~10x per decade of eps_v)."""
    js = tmp_path / "c.json"
    a, T, g = 30.0, 0.5, 9.81
    assert main(["compare", "incline-sphere", "--laws", "coulomb,frictionless,regularised",
                 "--eps-v", "1e-2", "1e-3", "--set", f"alpha={a}", "--t-end", str(T),
                 "--rtol", "1e-10", "--atol", "1e-12", "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "| coulomb |" in out and "| frictionless |" in out
    recs = {r["law"]: r for r in json.loads(js.read_text())["records"]}
    assert list(recs) == ["coulomb", "frictionless", "regularised:0.01", "regularised:0.001"]
    s = math.sin(math.radians(a))
    # rtol 1e-10 on a smooth run: 1e-9 relative is ample
    assert recs["coulomb"]["outputs"]["distance"] == pytest.approx(5 / 14 * g * s * T**2, rel=1e-9)
    assert recs["frictionless"]["outputs"]["distance"] == pytest.approx(0.5 * g * s * T**2,
                                                                        rel=1e-9)
    e2 = recs["regularised:0.01"]["outputs"]["distance"] - recs["coulomb"]["outputs"]["distance"]
    e3 = recs["regularised:0.001"]["outputs"]["distance"] - recs["coulomb"]["outputs"]["distance"]
    assert e2 > 0 and e3 > 0 and 7 < e2 / e3 < 13      # ~linear in eps_v
    for r in recs.values():
        assert r["status"] == "completed" and r["nfev"] > 0 and r["energy_drift"] < 1e-8
        for ev in r["first_events"]:
            assert ev["contact"] == "sphere/ball@incline" and ev["surface"] == "incline"


def test_compare_tippe_top_coulomb_vs_regularised(tmp_path, capsys):
    """Exact Coulomb sticks within a few hundredths of a second and stays low; the
    regularised law (eps_v = 0.1) passes 90 deg at the README table's 1.3032393 s."""
    rrd = tmp_path / "tt.rrd"
    assert main(["compare", "tippe-top", "--laws", "coulomb,regularised:0.1", "--t-end", "1.4",
                 "--rrd", str(rrd)]) == 0
    out = capsys.readouterr().out
    row = {ln.split("|")[1].strip(): ln for ln in out.splitlines() if ln.startswith("| ")}
    assert "coulomb" in row and "regularised:0.1" in row
    assert f"wrote {rrd}" in out and rrd.stat().st_size > 10_000
    from multifric.contact.compare import compare_contact
    recs = compare_contact("tippe-top", laws=["coulomb", "regularised:0.1"], t_end=1.4,
                           rtol=1e-8, atol=1e-10)
    c, r = recs
    assert 0 < c["outputs"]["t_stick"] < 0.05 and c["outputs"]["theta_max_deg"] <= 5.73
    # rtol 1e-8 vs the table's two tolerances (agreeing to 3e-10 s): 1e-6 s is ample
    assert r["outputs"]["t_theta_90"] == pytest.approx(1.3032393, abs=1e-6)


def test_run_json_events_name_contact_and_surface(tmp_path, capsys):
    js = tmp_path / "hop.json"
    assert main(["run", "hopping-sphere", "--json", str(js)]) == 0
    d = json.loads(js.read_text())
    kinds = [e["kind"] for e in d["events"]]
    assert "lift-off" in kinds and "impact" in kinds
    for e in d["events"]:
        assert e["contact"] == "sphere/ball@ground" and e["surface"] == "ground"
        assert e["body"] == "sphere"


@pytest.mark.parametrize("argv, word", [
    (["--laws", "two-phase"], "--laws"),
    (["--laws", "regularised:-1"], "eps_v"),
    (["--reference", "coulomb"], "--reference"),
    (["--method", "Radau5c"], "--method"),
    (["--set", "nosuch=1"], "nosuch"),
])
def test_compare_contact_bad_input_one_line_exit_2_nothing_written(tmp_path, capsys, argv, word):
    js, rrd = tmp_path / "x.json", tmp_path / "x.rrd"
    assert main(["compare", "incline-sphere", *argv, "--json", str(js), "--rrd", str(rrd)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0]
    assert not js.exists() and not rrd.exists() and list(tmp_path.iterdir()) == []
