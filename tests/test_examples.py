"""The examples run (shortened where they take arguments) and print what they claim:
each printed number is checked against a closed form or the README's statement."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from multifric.benchmarks.sphere import SphereSlipToRoll
from multifric.scenes import build, sphere_closed_form

EX = Path(__file__).resolve().parents[1] / "examples"


def run(name, *args):
    p = subprocess.run([sys.executable, str(EX / name), *args], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_custom_scene():
    out = run("custom_scene.py", "0.5")
    # The ball (uniform sphere, h = 0) on its own contact is sec. V's problem: its
    # slip ends at the closed form's t* lengthened by the continuous law's own
    # eps_v (ln(|v0|/eps_v) - 1)/k (see tests/test_sphere.py); the example
    # prints the time to 1e-6 s, the tolerance.
    cf = SphereSlipToRoll(g=9.81, mu_k=0.25, radius=0.05, mass=0.2, inertia=0.4 * 0.2 * 0.05**2,
                          v0=(0.5, 0.0), omega0=(0.0, -20.0, 0.0))
    v0 = float(np.linalg.norm(cf.slip_velocity0))
    k, eps_v = v0 / cf.slip_duration, 1e-6
    pred = cf.slip_duration + eps_v * (math.log(v0 / eps_v) - 1.0) / k
    t_roll = float(out.split("ball rolls from t = ")[1].split(" s")[0])
    assert abs(t_roll - pred) <= 1e-6
    e0, e1 = out.split("energy + dissipated: ")[1].split(" J")[0].split(" -> ")
    assert abs(float(e0) - float(e1)) < 1e-8      # E + E_diss constant (J)


def _tables(out):
    """The example's markdown tables: {scene: [ {column: cell} per row ]}."""
    tables, scene, head = {}, None, None
    for ln in out.splitlines():
        if ln.startswith("### "):
            scene, head = ln[4:].split(":")[0], None
            tables[scene] = []
        elif ln.startswith("|") and scene is not None:
            cells = [c.strip() for c in ln.strip().strip("|").split("|")]
            if head is None:
                head = cells
            elif not set(ln) <= set("|-: "):
                tables[scene].append(dict(zip(head, cells)))
    return tables


def test_compare_laws():
    t = _tables(run("compare_laws.py"))
    # sphere: each law's slip-duration error is its own, predicted in closed form:
    # the classical law sticks at |v| = eps1, eps1/k early; the continuous factor
    # makes two-phase late by eps_v (ln(|v0|/eps_v) - 1)/k.  The table prints
    # 4 significant digits (tolerance 1e-3 relative, plus 1e-9 s of solver error).
    cf = sphere_closed_form(build("sphere").params)
    v0 = float(np.linalg.norm(cf.slip_velocity0))
    k = v0 / cf.slip_duration
    rows = t["sphere"]
    assert float(rows[0]["slip duration s"]) == pytest.approx(cf.slip_duration, abs=1e-9)
    checked = 0
    for r in rows[1:]:
        p = dict(kv.split("=") for kv in r["parameters"].split(", "))
        if r["law"] == "classical":
            pred = -float(p["eps1"]) / k
        else:
            e = float(p["eps_v"])
            pred = e * (math.log(v0 / e) - 1.0) / k
        assert float(r["slip duration error s"]) == pytest.approx(pred, rel=1e-3, abs=1e-9)
        assert int(r["switches"]) == 1
        checked += 1
    assert checked == 5
    # sleeping top (README "Comparing laws"): the classical law and two-phase at
    # eps_v = 1e-7 agree within 0.01 deg in delta(2 s) (measured 0.006 deg); Ref. 6's
    # switching at 0.01 s steps moves delta(2 s) by 0.2-0.4 deg (measured 0.31).
    top = {(r["law"], r["parameters"]): r for r in t["sleeping-top"]}
    d = {key: float(r["delta deg"]) for key, r in top.items()}
    cl = next(v for (law, p), v in d.items() if law == "classical" and "switch" not in p)
    cl_step = next(v for (law, p), v in d.items() if law == "classical" and "switch" in p)
    tp7 = next(v for (law, p), v in d.items() if law == "two-phase" and "eps_v=1e-07" in p)
    assert abs(cl - tp7) < 0.01
    assert 0.2 < abs(cl_step - cl) < 0.4


def test_sleeping_top_variants():
    out = run("sleeping_top_variants.py")
    rows = [ln.split() for ln in out.splitlines()[1:] if ln.strip()]
    # all four v0 choices agree within 0.3 deg at eps_v = 1e-5 (README claim)
    d = [float(r[3] if r[1] == "fig4" else r[2]) for r in rows if r[0] == "1e-05"]
    assert len(d) == 4 and max(d) - min(d) < 0.3


def test_capsule_line_contact():
    out = run("capsule_line_contact.py")
    V, mu, g, r, h, m = 0.5, 0.2, 9.81, 0.05, 0.1, 1.0

    def val(label):         # the numbers printed on the line that starts with label
        line = next(x for x in out.splitlines() if x.startswith(label))
        return [float(w) for w in line.replace(",", " ").split() if _num(w)]

    stop, stop_cf = val("stop time")
    dist, dist_cf = val("distance")
    # the printed closed forms are the formulas, and the run matches them (event location
    # at rtol 1e-10: 1e-9 s; a quadratic's integration: 1e-9 m at the printed digits)
    assert stop_cf == pytest.approx(V / (mu * g), abs=1e-9) and abs(stop - stop_cf) <= 1e-9
    assert dist_cf == pytest.approx(V * V / (2 * mu * g), abs=1e-9) and abs(dist - dist_cf) <= 1e-9
    fr = mu * m * g * r / (2 * h)
    rear, rear_cf = val("rear force")
    front, front_cf = val("front force")
    assert rear_cf == pytest.approx(m * g / 2 - fr, abs=1e-6) and abs(rear - rear_cf) <= 1e-6
    assert front_cf == pytest.approx(m * g / 2 + fr, abs=1e-6) and abs(front - front_cf) <= 1e-6
    a0, a1, cf = val("end forces at rest")
    assert abs(a0 - m * g / 2) <= 1e-6 and abs(a1 - m * g / 2) <= 1e-6
    p = subprocess.run([sys.executable, str(EX / "capsule_line_contact.py"), "-1"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "V=-1.0" in p.stderr


def _num(w):
    try:
        float(w)
        return True
    except ValueError:
        return False
