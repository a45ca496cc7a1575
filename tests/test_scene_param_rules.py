"""Scene parameters outside their rules: one line naming the parameter as given, exit 2.

Every case runs the real command line (``multifric.cli.main``): exit status 2, exactly
one line on stderr, no traceback, and the line starts with ``NAME=VALUE:`` for the
parameter the user set (``--set NAME=VALUE``), never a body's or part's own name.
The boundary values of each rule are still accepted.
"""

from __future__ import annotations

import math
import re

import pytest

import multifric as mf
from multifric.cli import main
from multifric.contact import scenes as cs
from multifric.errors import ParameterError


def _sets(*items):
    out = []
    for it in items:
        out += ["--set", it]
    return out


def _one_line_error(capsys, argv):
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 2, (argv, out, err)
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("multifric: error: ")
    assert "Traceback" not in err
    return lines[0][len("multifric: error: "):]


# (scene, --set items, the message's start "NAME=VALUE:", words of the rule)
BAD = [
    # 1. magnitudes that broke the run's arithmetic (ZeroDivisionError, non-finite values)
    ("sphere", ["u5=1e300"], "u5=1e+300:", ["<= 10000 m/s"]),
    ("sphere", ["g=1e300"], "g=1e+300:", ["<= 10000 m/s^2"]),
    ("sphere", ["mu_s=1e300", "mu_k=1e300"], "mu_s=1e+300:", ["<= 100"]),
    ("sphere", ["r=1e300"], "r=1e+300:", ["<= 1000 m"]),
    ("sphere", ["u2=-1e6"], "u2=-1e+06:", [">= -100000 rad/s"]),
    ("sphere", ["q1=1e300"], "q1=1e+300:", ["<= 360 deg"]),
    ("sphere", ["eps_v=1e300"], "eps_v=1e+300:", ["<= 10000 m/s"]),
    ("sphere", ["r=1e-7"], "r=1e-07:", [">= 1e-06 m"]),
    # 2. lengths, radii, masses > 0
    ("ladder", ["L=0"], "L=0:", [">= 1e-06 m"]),
    ("ladder", ["w=-0.5"], "w=-0.5:", [">= 1e-06 m"]),
    ("superball", ["R=0"], "R=0:", [">= 1e-06 m"]),
    ("newtons-cradle", ["M=0"], "M=0:", ["> 0 kg"]),
    ("stool", ["m_foot=-0.1"], "m_foot=-0.1:", ["> 0 kg"]),
    ("hopping-sphere", ["I=0"], "I=0:", ["> 0 kg m^2"]),
    ("rolling-disk", ["R=-1"], "R=-1:", [">= 1e-06 m"]),
    # 3. switches, integers, signs, overlapping geometry
    ("tippe-top", ["law=2"], "law=2:", ["must be 0 or 1"]),
    ("hopping-sphere", ["rolling=0.5"], "rolling=0.5:", ["must be 0 or 1"]),
    ("superball", ["grip=0.5"], "grip=0.5:", ["must be 0 or 1"]),
    ("newtons-cradle", ["mode=2"], "mode=2:", ["must be 0 or 1"]),
    ("newtons-cradle", ["n=2.5"], "n=2.5:", ["whole number"]),
    ("stool", ["nfeet=2.5"], "nfeet=2.5:", ["whole number"]),
    ("billiards", ["d=-1"], "d=-1:", [">= 0 m", "'object' would lie behind 'striker'"]),
    ("billiards", ["d=-0.01"], "d=-0.01:", [">= 0 m", "overlapping by depth 0.01 m"]),
    ("newtons-cradle", ["d=-1"], "d=-1:", [">= 0 m", "'ball2' would lie behind 'ball1'"]),
    ("newtons-cradle", ["d=-0.005"], "d=-0.005:", ["'ball1' and 'ball2'", "depth 0.005 m"]),
    ("billiards", ["V=0"], "V=0:", ["> 0 m/s", "never hits"]),
    ("newtons-cradle", ["V=-1"], "V=-1:", ["> 0 m/s", "never hits"]),
    ("billiards", ["mu_k=0"], "mu_k=0:", ["> 0", "never roll"]),
    ("stool", ["ring=-1"], "ring=-1:", [">= 1e-06 m"]),
    ("stool", ["leg=0"], "leg=0:", ["leg + rf > 0.02 m"]),
    ("stool", ["alpha=-5"], "alpha=-5:", [">= 0 deg"]),
    ("incline-sphere", ["alpha=90"], "alpha=90:", ["< 90 deg"]),
    ("ladder", ["theta0=90"], "theta0=90:", ["< 90 deg"]),
    ("bouncing-ball", ["h0=0"], "h0=0:", [">= 1e-06 m"]),
    ("superball", ["h0=0"], "h0=0:", [">= 1e-06 m"]),
    ("superball", ["e_t=1.5"], "e_t=1.5:", ["<= 1"]),
    ("bouncing-ball", ["e_n=-0.1"], "e_n=-0.1:", [">= 0"]),
    ("tippe-top", ["theta0=3"], "theta0=3:", ["< 2.44843 rad", "peg"]),
    ("tippe-top", ["r_c=0.1"], "r_c=0.1:", ["<= 0.015 m"]),
    ("tippe-top", ["eps_v=0.1"], "eps_v=0.1:", ["not used with law=0"]),
    ("tippe-top", ["law=1", "r_c=1e-4"], "r_c=0.0001:", ["not used with law=1"]),
    ("hopping-sphere", ["rolling=1", "mu_s=0.3"], "mu_s=0.3:", ["not used with rolling=1"]),
    ("superball", ["mu_k=0.1"], "mu_k=0.1:", ["not used with grip=1"]),
    ("eulers-disk", ["rho=0.05"], "rho=0.05:", ["0 <= rho < R"]),
    ("eulers-disk", ["mu_r=1"], "mu_r=1:", ["0 <= mu_r <= R"]),
    ("eulers-disk", ["I11=0.01"], "I11=0.01:", ["I11 <= 2 I22"]),
    ("rolling-disk", ["rho=0.06"], "rho=0.06:", ["0 <= rho < R"]),
    ("rolling-disk", ["I11=1"], "I11=1:", ["I11 <= 2 I22"]),
    ("rolling-disk", ["Omega=0"], "Omega=0:", ["nonzero"]),
    ("sphere", ["h=1"], "h=1:", ["|h| < r"]),
    # 4. the parameter the user typed, not the body's (mass, radius, inertia, part 'left')
    ("sphere", ["M=-1"], "M=-1:", ["> 0 kg"]),
    ("sphere", ["I11=-1"], "I11=-1:", ["> 0 kg m^2"]),
    ("ladder", ["M=-1"], "M=-1:", ["> 0 kg"]),
    ("ladder", ["rho=0"], "rho=0:", [">= 1e-06 m"]),
    ("incline-sphere", ["r=0"], "r=0:", [">= 1e-06 m"]),
    ("eulers-disk", ["alpha_stop=-1"], "alpha_stop=-1:", ["0 < alpha_stop < alpha0"]),
    ("eulers-disk", ["alpha0=0.5"], "alpha0=0.5:", ["0 < alpha_stop < alpha0"]),
    ("eulers-disk", ["mu=-1"], "mu=-1:", [">= 0"]),
    ("sphere", ["mu_s=0.1"], "mu_s=0.1:", [">= mu_k=0.3"]),     # mu_k (0.3) not given
    ("stool", ["mu_k=0.6"], "mu_k=0.6:", ["<= mu_s = 0.5"]),
    ("rattleback", ["a=0.005"], "a=0.005:", ["|h| < a"]),        # h (0.01) not given
    ("hopping-sphere", ["r=0.04"], "r=0.04:", ["0 <= e < r"]),  # e (0.05) not given
]


@pytest.mark.parametrize("scene, sets, start, words", BAD,
                         ids=[f"{s} {' '.join(x)}" for s, x, _, _ in BAD])
def test_bad_scene_parameter_is_one_line_naming_it(capsys, scene, sets, start, words):
    msg = _one_line_error(capsys, ["run", scene, *_sets(*sets), "--t-end", "0.01"])
    assert msg.startswith(start), msg
    for w in words:
        assert w in msg, (w, msg)


def test_whole_inertia_matrix_rule_names_its_parameters(capsys):
    # positive definiteness joins I11..I23: the matrix, and which parameters make it
    msg = _one_line_error(capsys, ["run", "rattleback", "--set", "I23=1"])
    assert msg.startswith("inertia=[[") and "positive definite" in msg
    assert "I23=1" in msg and "I11=0.0017" in msg


def test_sphere_radius_not_positive_names_r(capsys):
    # the name typed, not the body's own "radius" (a reviewer's defect)
    msg = _one_line_error(capsys, ["run", "sphere", "--set", "r=0"])
    assert msg.startswith("r=0: must be >= 1e-06 m")


def test_mu_k_option_keeps_the_laws_words(capsys):
    msg = _one_line_error(capsys, ["run", "sphere", "--mu-k", "0.5"])
    assert msg.startswith("mu_k=0.5: must be <= mu_s=0.33")


def test_builder_checks_like_build():
    make = mf.scenes.Builder("sphere")
    with pytest.raises(ParameterError) as ei:
        make(M=-1.0)
    assert ei.value.name == "M" and str(ei.value).startswith("M=-1:")
    assert make(u5=1e4).placements[0].velocity[1] == 1e4


# ---- the boundaries stay valid ---------------------------------------------------
GOOD = [
    ("sphere", dict(g=1e4)), ("sphere", dict(u5=1e4, u2=-1e5)),
    ("sphere", dict(mu_s=100.0, mu_k=100.0)), ("sphere", dict(mu_s=0.0, mu_k=0.0)),
    ("sphere", dict(r=1e3, h=999.0)), ("sphere", dict(r=1e-6)), ("sphere", dict(M=1e6)),
    ("sphere", dict(q1=360.0, q2=-360.0)), ("sleeping-top", dict(h=-0.0099)),
    ("rattleback", dict(a=0.0101)), ("rattleback", dict(I11=1e12, I22=1e12, I33=1e12)),
    ("rolling-disk", dict(alpha=90.0)), ("rolling-disk", dict(rho=0.0)),
    ("rolling-disk", dict(I11=1.25e-4, I22=6.25e-5)),
    ("incline-sphere", dict(alpha=0.0)), ("incline-sphere", dict(alpha=89.9)),
    ("stool", dict(alpha=0.0, nfeet=1)), ("stool", dict(nfeet=8, ring=1e-6)),
    ("stool", dict(leg=1e-4)), ("ladder", dict(theta0=0.0)),
    ("ladder", dict(L=1e-6, rho=1e-6, w=1e-6)), ("ladder", dict(mu1=100.0, mu2=100.0)),
    ("hopping-sphere", dict(rolling=1)), ("hopping-sphere", dict(e=0.0)),
    ("hopping-sphere", dict(e=0.0999)), ("tippe-top", dict(law=1, eps_v=1e4)),
    ("tippe-top", dict(theta0=0.0)), ("tippe-top", dict(theta0=2.448)),
    ("tippe-top", dict(r_c=0.015)), ("bouncing-ball", dict(h0=1e-6, v_rest=0.0, e_n=1.0)),
    ("bouncing-ball", dict(e_n=0.0)), ("superball", dict(e_t=-1.0, e_n=0.0)),
    ("superball", dict(grip=0, mu_s=100.0, mu_k=0.0)), ("billiards", dict(d=0.0)),
    ("billiards", dict(V=1e4, mu_k=100.0, mu_bb=100.0)),
    ("newtons-cradle", dict(n=10, d=0.0, mode=1)), ("newtons-cradle", dict(n=2)),
    ("eulers-disk", dict(alpha_stop=19.99)), ("eulers-disk", dict(mu_r=0.0375, mu_d=0.0375)),
    ("eulers-disk", dict(rho=0.0)), ("eulers-disk", dict(alpha0=89.9)),
    ("eulers-disk", dict(I11=2 * 0.25 * 0.45 * 0.0375**2)),
]


@pytest.mark.parametrize("scene, kw", GOOD, ids=[f"{s} {kw}" for s, kw in GOOD])
def test_boundary_values_are_accepted(scene, kw):
    sc = (cs.build if scene in cs.SCENES else mf.scenes.build)(scene, **kw)
    assert all(sc.params[k] == v for k, v in kw.items())


@pytest.mark.parametrize("argv", [
    ["run", "sphere", "--set", "g=1e4", "--set", "u5=1e4", "--set", "mu_s=100",
     "--set", "mu_k=100", "--t-end", "0.01"],
    ["run", "tippe-top", "--set", "law=1", "--t-end", "0.01"],
    ["run", "hopping-sphere", "--set", "rolling=0", "--set", "mu_s=0.5", "--t-end", "0.01"],
    ["run", "billiards", "--set", "d=0", "--t-end", "0.01"],
    ["run", "ladder", "--set", "mu1=100", "--set", "mu2=100", "--t-end", "0.01"],
    ["run", "stool", "--set", "nfeet=3", "--set", "alpha=0", "--t-end", "0.01"],
])
def test_boundary_runs_complete(capsys, argv):
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert "Traceback" not in err and "error" not in err


def test_flat_incline_reports_no_relative_error(capsys):
    # alpha = 0: the exact distance is 0 (was a 0/0 in the outputs)
    assert main(["run", "incline-sphere", "--set", "alpha=0", "--t-end", "0.05"]) == 0
    out, err = capsys.readouterr()
    assert "distance_rel_err: None" in out and "Warning" not in err


def test_ladder_critical_angle_when_it_never_slips():
    # the limit relation has no root (rho comparable to L): at rest at any angle
    p = {k: v.default for k, v in cs.ladder.params().items()}
    p.update(L=0.01, rho=0.05)
    assert cs.ladder.critical_angle(p) == 90.0
    assert cs.ladder.critical_angle({**p, "L": 4.0}) < 90.0


# ---- multifric list ----------------------------------------------------------------
ROW = re.compile(r"^    (\S+)(\s+)= (\S+)(\s+)(\S)")


def test_list_columns_aligned_and_rules_shown(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    blocks = [b for b in out.split("\n\n") if b.startswith(("sphere", "eulers-disk",
                                                              "hopping-sphere", "tippe-top"))]
    assert len(blocks) == 4
    for b in blocks:
        rows = [ROW.match(line) for line in b.splitlines()[1:]]
        assert all(rows), b
        assert len({m.start(2) + len(m.group(2)) for m in rows}) == 1, b    # the "=" column
        assert len({m.start(5) for m in rows}) == 1, b                      # the unit column
    assert "alpha_stop = 1 " in out and "rolling = 0 " in out
    assert "[0 or 1]" in out and "[0 < g <= 10000]" in out


def test_list_tippe_top_theta0_says_rad_and_rolling_disk_header(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.strip().startswith("theta0")
                and "tilt of the symmetry axis" in x)
    assert " rad " in line and "RADIANS" in line and "deg" in line
    head = next(x for x in out.splitlines() if x.startswith("rolling-disk"))
    assert "sec. issue" not in head and "issue 11, not in the paper" in head
    assert math.isclose(cs.tippe_top.THETA_PEG, math.acos(-10 / 13))
