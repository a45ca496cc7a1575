"""Bad input gets a clear error before integration starts (issue 5, item 2).

Every case asserts the exception type (ParameterError, a ValueError) and that
the message names the parameter, the value and the rule.  The CLI turns them
into one line on stderr and exit status 2.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import multifric as mf
from multifric.bodies import Ellipsoid, Sphere
from multifric.cli import main
from multifric.errors import ParameterError
from multifric.laws import Continuous, Rolling, TwoPhase
from multifric.scenes import build

try:
    from multifric.laws.classical import ClassicalKaneLevinson
except ImportError:  # pragma: no cover
    ClassicalKaneLevinson = None

NAN, INF = float("nan"), float("inf")
I3 = np.eye(3)


def _sphere_scene(**add):
    sc = mf.Scene()
    sc.add(Sphere(1.0), Rolling(), **add)
    return sc


# (id, callable, parameter name, value text, rule text)
CASES = [
    ("mass=0", lambda: Sphere(1, mass=0), "mass", "0", "must be > 0"),
    ("mass<0", lambda: Sphere(1, mass=-1, inertia=I3), "mass", "-1", "must be > 0"),
    ("mass nan", lambda: Sphere(1, mass=NAN, inertia=I3), "mass", "nan", "finite"),
    ("mass text", lambda: Sphere(1, mass="x", inertia=I3), "mass", "'x'", "number"),
    ("inertia not symmetric", lambda: Sphere(1, inertia=[[1, .1, 0], [0, 1, 0], [0, 0, 1]]),
     "inertia", "0.1", "symmetric"),
    ("inertia not PD", lambda: Sphere(1, inertia=np.diag([1, 1, -1.])), "inertia", "-1",
     "positive definite"),
    ("inertia zero", lambda: Sphere(1, inertia=np.zeros((3, 3))), "inertia", "0",
     "positive definite"),
    ("inertia triangle", lambda: Sphere(1, inertia=np.diag([1, 1, 3.])), "inertia", "3",
     "triangle inequality"),
    ("inertia triangle with products",
     lambda: Ellipsoid(1, 1, 1, inertia=[[1, 0, 0], [0, 2, 0.9], [0, 0.9, 2]]),
     "inertia", "0.9", "triangle inequality"),
    ("inertia shape", lambda: Sphere(1, inertia=np.eye(2)), "inertia", "[[1", "3x3"),
    ("inertia nan", lambda: Sphere(1, inertia=np.diag([1, NAN, 1])), "inertia", "nan", "finite"),
    ("radius=0", lambda: Sphere(0), "radius", "0", "must be > 0"),
    ("radius<0", lambda: Sphere(-1), "radius", "-1", "must be > 0"),
    ("a=0", lambda: Ellipsoid(0, 1, 1), "a", "0", "must be > 0"),
    ("b<0", lambda: Ellipsoid(1, -1, 1), "b", "-1", "must be > 0"),
    ("c=inf", lambda: Ellipsoid(1, 1, INF), "c", "inf", "finite"),
    ("h nan", lambda: Sphere(1, h=NAN), "h", "nan", "finite"),
    ("h outside sphere", lambda: Sphere(1, h=2.0), "h", "2", "|h| < radius"),
    ("h outside ellipsoid", lambda: Ellipsoid(0.02, 0.2, 0.03, h=-0.05), "h", "-0.05", "|h| < a"),
    ("mu_k > mu_s", lambda: TwoPhase(0.3, 0.5), "mu_k", "0.5", "must be <= mu_s=0.3"),
    ("mu_s < 0", lambda: TwoPhase(-0.1), "mu_s", "-0.1", "must be >= 0"),
    ("mu_k < 0", lambda: TwoPhase(0.3, -0.1), "mu_k", "-0.1", "must be >= 0"),
    ("mu_k < 0 continuous", lambda: Continuous(-0.1, 1e-5), "mu_k", "-0.1", "must be >= 0"),
    ("mu_s nan", lambda: TwoPhase(NAN), "mu_s", "nan", "finite"),
    ("mu_s inf two-phase", lambda: TwoPhase(INF, 0.3), "mu_s", "inf", "finite"),
    ("mu_s < 0 rolling", lambda: Rolling(-1), "mu_s", "-1", "must be >= 0"),
    ("eps_v=0", lambda: TwoPhase(0.3, 0.3, 0), "eps_v", "0", "must be > 0"),
    ("eps_v<0", lambda: Continuous(0.3, -1e-5), "eps_v", "-1e-05", "must be > 0"),
    ("eps_v nan", lambda: Continuous(0.3, NAN), "eps_v", "nan", "finite"),
    ("g=0", lambda: mf.Scene(g=0), "g", "0", "must be > 0"),
    ("omega nan", lambda: _sphere_scene(omega=(NAN, 0, 0)), "omega", "nan", "finite"),
    ("velocity inf", lambda: _sphere_scene(velocity=(0, INF, 0)), "velocity", "inf", "finite"),
    ("position nan", lambda: _sphere_scene(position=(NAN, 0)), "position", "nan", "finite"),
    ("angles nan", lambda: _sphere_scene(q123_deg=(NAN, 0, 0)), "q123_deg", "nan", "finite"),
    ("quaternion zero", lambda: _sphere_scene(quaternion=(0, 0, 0, 0)), "quaternion", "0.",
     "not all zero"),
    ("quaternion nan", lambda: _sphere_scene(quaternion=(1, NAN, 0, 0)), "quaternion", "nan",
     "finite"),
    ("velocity length", lambda: _sphere_scene(velocity=(0, 0)), "velocity", "(0, 0)", "3 entries"),
    ("body type", lambda: mf.Scene().add("ball", Rolling()), "body", "'ball'", "Body"),
    ("law type", lambda: mf.Scene().add(Sphere(1), 0.3), "law", "0.3", "FrictionLaw"),
    ("rtol=0", lambda: mf.simulate(build("sphere"), 1.0, rtol=0), "rtol", "0",
     "must be in [2.2e-14, 0.1]"),
    ("atol<0", lambda: mf.simulate(build("sphere"), 1.0, atol=-1), "atol", "-1", "must be > 0"),
    ("rtol nan", lambda: mf.simulate(build("sphere"), 1.0, rtol=NAN), "rtol", "nan", "finite"),
    ("t_end=0", lambda: mf.simulate(build("sphere"), 0), "t_end", "0", "must be > 0"),
    ("t_end<0", lambda: mf.simulate(build("sphere"), -1), "t_end", "-1", "must be > 0"),
    ("t_end inf", lambda: mf.simulate(build("sphere"), INF), "t_end", "inf", "finite"),
    ("t_end nan", lambda: mf.simulate(build("sphere"), NAN), "t_end", "nan", "finite"),
    ("max_step=0", lambda: mf.simulate(build("sphere"), 1.0, max_step=0), "max_step", "0", "> 0"),
    ("method", lambda: mf.simulate(build("sphere"), 1.0, method="Euler"), "method", "'Euler'",
     "must be one of"),
    ("empty scene", lambda: mf.simulate(mf.Scene(), 1.0), "scene", "'custom'", "no bodies"),
    ("t_eval outside", lambda: mf.simulate(build("sphere"), 1.0, t_eval=[0, 2]), "t_eval", "2",
     "within [0, t_end=1]"),
    ("normal constraint (25)", lambda: mf.simulate(build("sphere", u4=0.1), 1.0), "u4", "0.1",
     "normal contact constraint (25)"),
    ("rolling constraint (26)-(27)",
     lambda: mf.simulate(build("rattleback", law="rolling", u5=0.01), 1.0), "velocity", "0.01",
     "rolling constraints (26)-(27)"),
    ("unknown scene", lambda: build("cube"), "scene", "'cube'",
     "must be one of rattleback, sleeping-top, sphere"),
    ("unknown scene parameter", lambda: build("sphere", foo=1), "foo", "1",
     "valid names: g, M, mu_s"),
    ("scene parameter nan", lambda: build("sphere", u2=NAN), "u2", "nan", "finite"),
    ("scene parameter inf", lambda: build("sphere", M=INF), "M", "inf", "finite"),
    ("scene parameter text", lambda: build("sphere", mu_s="abc"), "mu_s", "'abc'", "number"),
    ("unknown law", lambda: build("sphere", law="magic"), "law", "'magic'",
     "must be one of ['classical', 'continuous', 'coulomb-two-phase', 'rolling', 'two-phase']"
     if ClassicalKaneLevinson else "must be one of"),
    ("scene inertia not PD", lambda: build("rattleback", I23=1.0), "inertia", "1.",
     "positive definite"),
]

if ClassicalKaneLevinson is not None:
    CASES += [
        ("eps1 >= eps2", lambda: ClassicalKaneLevinson(0.3, 0.3, eps1=2e-6, eps2=1e-6), "eps1",
         "2e-06", "must be < eps2=1e-06"),
        ("eps1 = eps2", lambda: ClassicalKaneLevinson(0.3, 0.3, eps1=1e-6, eps2=1e-6), "eps1",
         "1e-06", "must be < eps2"),
        ("eps1 <= 0", lambda: ClassicalKaneLevinson(0.3, 0.3, eps1=0.0), "eps1", "0", "> 0"),
        ("eps_t >= eps2", lambda: ClassicalKaneLevinson(0.3, 0.3, 1e-6, 2e-6, eps_t=2e-6),
         "eps_t", "2e-06", "must be < eps2=2e-06"),
        ("eps_t <= 0", lambda: ClassicalKaneLevinson(0.3, 0.3, eps_t=-1e-7), "eps_t", "-1e-07",
         "> 0"),
    ]


@pytest.mark.parametrize("make, name, value, rule", [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_input_names_parameter_value_and_rule(make, name, value, rule):
    with pytest.raises(ParameterError) as ei:
        make()
    e = ei.value
    assert isinstance(e, ValueError)
    msg = str(e)
    assert e.name == name
    assert msg.startswith(f"{name}=")
    assert value in msg.split(":", 1)[0], msg          # the value, printed after name=
    assert rule in msg, msg
    assert "\n" not in msg                            # one line (the CLI prints it as is)


def test_bad_input_raised_before_integration(monkeypatch):
    """Validation happens before the first right-hand-side evaluation.

    The counter wraps the right-hand side the integrator really calls (``rhs_function``'s
    closure, called by scipy's DOP853; ``UnifiedSystem.rhs`` itself is never called, so a
    counter there saw 0 calls even for a whole run), and a valid run is the control."""
    from multifric.system import UnifiedSystem
    calls = []
    orig = UnifiedSystem.rhs_function

    def rhs_function(self, phases):
        f = orig(self, phases)
        return lambda t, y: calls.append(1) or f(t, y)
    monkeypatch.setattr(UnifiedSystem, "rhs_function", rhs_function)
    with pytest.raises(ParameterError):
        mf.simulate(build("sphere", u4=0.1), 1.0, method="DOP853")
    with pytest.raises(ParameterError):
        mf.simulate(build("sphere"), -1.0, method="DOP853")
    assert len(calls) == 0
    res = mf.simulate(build("sphere"), 0.1, method="DOP853")     # the control: it counts
    assert res.status == "completed" and len(calls) > 0


def test_project_true_projects_normal_violation():
    res = mf.simulate(build("sphere", u4=0.1), 0.05, project=True)
    assert res.status == "completed"
    # after projection the normal speed of the contact point is 0 (round-off, 1e-12 m/s)
    sysm = res.system
    vn = sysm.kinematics(res.y[0])[0].v_c[0]
    assert abs(vn) <= 1e-12


def test_project_true_projects_sticking_start_onto_rolling():
    res = mf.simulate(build("rattleback", law="rolling", u5=0.01), 0.05, project=True)
    assert res.status == "completed"
    assert res.phase[0, 0] == "stick"
    assert res.v_slip[0, 0] <= 1e-12                  # m/s: rolling after projection
    # the kinetic energy removed by the projection is booked as dissipated: E + E_diss const.
    assert res.E_diss[0] > 0.0
    assert res.energy_drift < 1e-8


# ---- the command line ----------------------------------------------------------------
CLI_CASES = [
    (["run", "cube"], "scene='cube': must be one of rattleback, sleeping-top, sphere"),
    (["run", "sphere", "--set", "foo=1"],
     "foo=1: is not a parameter of scene 'sphere'; valid names: g, M, mu_s, mu_k, eps_v"),
    (["run", "sphere", "--set", "mu_s"], "--set='mu_s': must be NAME=VALUE"),
    (["run", "sphere", "--set", "mu_s=abc"], "mu_s='abc': must be a number"),
    (["run", "sphere", "--set", "u2=nan"], "u2=nan: must be finite"),
    (["run", "sphere", "--law", "magic"], "law='magic': must be one of"),
    (["run", "sphere", "--t-end", "-1"], "t_end=-1: must be > 0"),
    (["run", "sphere", "--rtol", "0"], "rtol=0: must be in [2.2e-14, 0.1]"),
    (["run", "sphere", "--mu-k", "0.5"], "mu_k=0.5: must be <= mu_s=0.33"),
    (["run", "sphere", "--eps-v", "0"], "eps_v=0: must be > 0"),
    (["run", "sphere", "--set", "u4=0.1"], "u4=0.1: violates the normal contact constraint"),
    (["run", "rattleback", "--set", "I23=1"], "inertia=[[1.7e-03, 0.0e+00"),
    (["run", "sphere", "--method", "Euler"], "method='Euler': must be one of"),
]


@pytest.mark.parametrize("argv, text", CLI_CASES, ids=[" ".join(a) for a, _ in CLI_CASES])
def test_cli_one_line_exit_2(argv, text, capsys):
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("multifric: error: ")
    assert text in lines[0], lines[0]
    assert "Traceback" not in err


def test_cli_subprocess_no_traceback():
    p = subprocess.run([sys.executable, "-m", "multifric.cli", "run", "sphere", "--set",
                        "r=-1"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    # the paper's r as the user typed it (it read "radius=-1", the body's own name, before)
    assert p.stderr.strip() == ("multifric: error: r=-1: must be >= 1e-06 m "
                                "(allowed: r in [1e-06, 1000] m)")
    assert "Traceback" not in p.stderr


def test_cli_project_flag(capsys):
    rc = main(["run", "sphere", "--set", "u4=0.1", "--project", "--t-end", "0.05"])
    out, err = capsys.readouterr()
    assert rc == 0
    assert "status      completed" in out


@pytest.mark.parametrize("beta", [NAN, -1.0])
def test_beta_validated(beta):
    with pytest.raises(ParameterError, match="beta"):
        mf.simulate(build("sphere"), 0.01, beta=beta)
