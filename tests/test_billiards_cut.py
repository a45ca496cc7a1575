"""The oblique billiards shot (issue 10): examples/billiards_cut.py run and checked against
the closed form computed here (independently of the example's own)."""

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

EX = Path(__file__).resolve().parents[1] / "examples" / "billiards_cut.py"


@pytest.mark.parametrize("phi", [30.0, 60.0])
def test_cut_shot_ninety_degree_rule_and_final_rolling(phi):
    p = subprocess.run([sys.executable, str(EX), str(phi)], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    out = p.stdout
    V, mu, g, d = 1.0, 0.2, 9.81, 0.05          # the example's defaults
    c, s = math.cos(math.radians(phi)), math.sin(math.radians(phi))
    # frictionless equal balls, e = 1: the paths leave at 90 degrees (printed to 1e-12 deg;
    # measured 0)
    ang = float(re.search(r"paths after the hit = ([\d.]+) deg", out).group(1))
    assert abs(ang - 90.0) <= 1e-9
    assert float(re.search(r"post-impact velocity error = (\S+) m/s", out).group(1)) <= 1e-12
    # both slips are V cos(phi) long and straight: rolling at d/V + 2 V cos(phi)/(7 mu g)
    t_roll = d / V + 2 * V * c / (7 * mu * g)
    ts = [float(x) for x in re.findall(r"rolls from t = ([\d.]+) s", out)]
    assert len(ts) == 2 and all(abs(t - t_roll) <= 1e-9 for t in ts)
    # final velocities (n2, n3): object 5/7 V cos(phi) n; striker 5/7 V sin(phi) t + 2/7 V n2
    fin = re.findall(r"(striker|object): .*final velocity \((\S+), (\S+)\) m/s", out)
    got = {nm: (float(a), float(b)) for nm, a, b in fin}
    want = {"object": (5 / 7 * V * c * c, 5 / 7 * V * c * s),
            "striker": (5 / 7 * V * s * s + 2 / 7 * V, -5 / 7 * V * s * c)}
    for nm in want:
        # 1e-9 relative to V (measured <= 5e-11: the striker's slip direction is held along
        # d_ref near its stops, system.slip_axis)
        assert got[nm][0] == pytest.approx(want[nm][0], abs=1e-9 * V)
        assert got[nm][1] == pytest.approx(want[nm][1], abs=1e-9 * V)
    # sliding losses booked in E_diss: E + E_diss constant
    assert float(re.search(r"energy drift \(E \+ E_diss\) = (\S+)", out).group(1)) <= 1e-10
