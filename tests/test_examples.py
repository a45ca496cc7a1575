"""The examples run (shortened where they take arguments) and say what they claim."""

import subprocess
import sys
from pathlib import Path

import pytest

EX = Path(__file__).resolve().parents[1] / "examples"


def run(name, *args):
    p = subprocess.run([sys.executable, str(EX / name), *args], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_custom_scene():
    out = run("custom_scene.py", "0.5")
    assert "ball rolls from t = 0.130" in out     # slip-to-roll of the ball
    e0, e1 = out.split("energy + dissipated: ")[1].split(" J")[0].split(" -> ")
    assert abs(float(e0) - float(e1)) < 1e-8      # E + E_diss constant (J)


def test_compare_laws():
    out = run("compare_laws.py")
    assert "sleeping-top" in out and "sphere" in out and "classical" in out


def test_sleeping_top_variants():
    out = run("sleeping_top_variants.py")
    rows = [ln.split() for ln in out.splitlines()[1:] if ln.strip()]
    # all four v0 choices agree within 0.3 deg at eps_v = 1e-5 (README claim)
    d = [float(r[3] if r[1] == "fig4" else r[2]) for r in rows if r[0] == "1e-05"]
    assert len(d) == 4 and max(d) - min(d) < 0.3


@pytest.mark.parametrize("name", sorted(p.name for p in EX.glob("*.py")))
def test_every_example_has_a_docstring_with_run_line(name):
    text = (EX / name).read_text()
    assert text.startswith('"""') and "Run" in text.split('"""')[1]
