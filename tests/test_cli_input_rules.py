"""Bad input refused up front: output paths, tolerances, conflicting options, wrong scenes.

Found by a new user's review of the command line and the Python API: every case here
ended in a traceback (often after the whole run), a NaN status, a silently ignored or
overridden option, or an exit status 0.  The rule (README, "Command line"): one line on
stderr naming the parameter, its value and the rule it broke, exit status 2, before any
work starts and before anything is written.
"""

import os

import pytest

import multifric as mf
from multifric import cli
from multifric.errors import RTOL_RANGE, ParameterError, check_rtol
from multifric.io import check_output_dir, check_output_file

PROC = os.path.isdir("/proc") and os.path.exists("/proc/self")   # an unwritable folder (Linux)


def _refused(capsys, argv, *words):
    """Run the CLI; exit 2, one line on stderr containing ``words``, no traceback."""
    rc = cli.main(argv)
    out, err = capsys.readouterr()
    lines = [ln for ln in err.splitlines() if ln.strip() and "compiling the numba" not in ln]
    assert rc == 2, (rc, out, err)
    assert len(lines) == 1 and lines[0].startswith("multifric: error: "), err
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert "Traceback" not in err and "wrote" not in out
    return lines[0]


# ---- output paths: checked before the run, nothing written ------------------------------
@pytest.mark.skipif(not PROC, reason="needs /proc (an unwritable folder)")
@pytest.mark.parametrize("argv, opt", [
    (["run", "sphere", "--json", "/proc/x"], "--json"),
    (["run", "sphere", "--rrd", "/proc/x.rrd"], "--rrd"),
    (["run", "stool", "--json", "/proc/x"], "--json"),           # the contact engine's run
    (["compare", "sphere", "--md", "/proc/x"], "--md"),
    (["compare", "sphere", "--rrd", "/proc/x.rrd"], "--rrd"),
    (["reproduce", "table3", "--out", "/proc/x"], "--out"),
    (["bench", "sphere", "--quick", "--out", "/proc/x"], "--out"),
])
def test_an_unwritable_output_is_refused_before_the_run(capsys, argv, opt):
    _refused(capsys, argv, f"{opt}=", "/proc", "writable")


def test_a_directory_or_an_empty_name_is_not_a_file(capsys, tmp_path):
    _refused(capsys, ["run", "sphere", "--json", str(tmp_path)], "--json=", "directory")
    _refused(capsys, ["run", "sphere", "--json="], "--json=''", "empty")
    assert os.listdir(tmp_path) == []


def test_reproduce_into_an_existing_file_is_refused(capsys, tmp_path):
    f = tmp_path / "file"
    f.write_text("keep")
    _refused(capsys, ["reproduce", "table3", "--out", str(f)], "--out=", "existing file")
    assert f.read_text() == "keep"


def test_the_checks_leave_nothing_behind_and_accept_new_folders(tmp_path):
    # a file two folders down: the folders are made when it is written (atomic_path)
    p = tmp_path / "a" / "b" / "x.json"
    assert check_output_file(p, "--json") == str(p)
    assert check_output_dir(tmp_path / "new", "--out") == str(tmp_path / "new")
    assert os.listdir(tmp_path) == []       # no probe, no folder left
    with pytest.raises(ParameterError, match="is a file"):
        (tmp_path / "f").write_text("")
        check_output_file(tmp_path / "f" / "x.json", "--json")


def test_simulate_checks_its_record_path_first():
    with pytest.raises(ParameterError, match="record="):
        mf.simulate(mf.scenes.build("sphere"), 1.0, record="/proc/x.rrd" if PROC else "")


# a recording's size is known before the run: t_end 1e6 s at 240 Hz asked numpy for 25 GiB
# after 9 s of work (bouncing-ball) or 154 s (stool), a traceback and exit 1
@pytest.mark.parametrize("argv", [
    ["run", "bouncing-ball", "--t-end", "1e6"],           # the contact engine's run
    ["run", "sphere", "--t-end", "1e5"],                  # the paper engine's
    ["compare", "sphere", "--t-end", "1e5"],
    ["compare", "stool", "--t-end", "5000"],
])
def test_a_recording_too_long_to_hold_is_refused_before_the_run(capsys, tmp_path, argv):
    rrd = tmp_path / "x.rrd"
    _refused(capsys, argv + ["--rrd", str(rrd)], "t-end" if argv[0] == "compare" or
             argv[1] != "sphere" else "t_end", "at most 1,000,000", "240 Hz")
    assert not rrd.exists() and not list(tmp_path.iterdir())


@pytest.mark.parametrize("engine", ["paper", "contact"])
def test_simulate_names_its_record_rate(engine, tmp_path):
    from multifric.contact import scenes as cs
    run = (lambda **kw: mf.simulate(mf.scenes.build("sphere"), 1.0, **kw)) if engine == "paper" \
        else (lambda **kw: mf.contact.simulate(cs.build("stool"), 1.0, **kw))
    for rate, rule in ((0, "must be > 0"), (-1.0, "must be > 0"),
                       (float("nan"), "must be finite"), (True, "must be a number")):
        with pytest.raises(ParameterError, match=r"^record_rate=.*: " + rule):
            run(record=str(tmp_path / "x.rrd"), record_rate=rate)
    with pytest.raises(ParameterError, match=r"^t_end=.*at most 1,000,000"):
        (mf.simulate(mf.scenes.build("sphere"), 1e5, record=str(tmp_path / "x.rrd"))
         if engine == "paper" else
         mf.contact.simulate(cs.build("stool"), 1e5, record=str(tmp_path / "x.rrd")))
    assert not list(tmp_path.iterdir())


# ---- tolerances --------------------------------------------------------------------------
@pytest.mark.parametrize("rtol", [0.5, 1e-30, float("nan")])
def test_rtol_outside_its_range_is_refused(capsys, rtol):
    _refused(capsys, ["run", "sphere", "--rtol", repr(rtol)], "rtol=")
    with pytest.raises(ParameterError, match="rtol="):
        mf.simulate(mf.scenes.build("sphere"), 1.0, rtol=rtol)


def test_rtol_range_ends_are_accepted_and_why_they_are_ends():
    lo, hi = RTOL_RANGE
    assert check_rtol("rtol", lo) == lo and check_rtol("rtol", hi) == hi
    # the upper end still runs to completion (the sphere at rtol 0.3 ended in NaN)
    assert mf.simulate(mf.scenes.build("sphere"), 1.0, rtol=hi).status == "completed"


def test_a_list_atol_is_one_line():
    with pytest.raises(ParameterError, match=r"atol=\[1, 2\]: must be a single number"):
        mf.simulate(mf.scenes.build("sphere"), 1.0, atol=[1, 2])


@pytest.mark.parametrize("argv, words", [
    (["compare", "sphere", "--t-end", "-1"], ("--t-end=-1",)),
    (["compare", "sphere", "--rtol", "nan"], ("--rtol=nan",)),
    (["compare", "stool", "--rtol", "1"], ("--rtol=1",)),
    (["compare", "nosuch"], ("scene='nosuch'", "stool")),     # both engines' scenes listed
])
def test_compare_checks_its_options_before_any_run(capsys, argv, words):
    _refused(capsys, argv, *words)


# ---- the same value given twice ----------------------------------------------------------
@pytest.mark.parametrize("argv, words", [
    (["run", "sphere", "--mu-k", "0.1", "--set", "mu_k=0.2"], ("--mu-k=0.1", "mu_k=0.2")),
    (["run", "sphere", "--set", "M=1", "--set", "M=2"], ("M a second time",)),
    (["run", "stool", "--mu-s", "0.3", "--set", "mu_s=0.4"], ("--mu-s=0.3",)),
])
def test_a_value_given_twice_is_refused(capsys, argv, words):
    _refused(capsys, argv, *words)


def test_an_orientation_given_twice_is_refused():
    sc = mf.Scene(g=9.81)
    with pytest.raises(ParameterError, match="q123_deg=.*conflicts with quaternion"):
        sc.add(mf.bodies.Sphere(radius=1.0, mass=1.0), mf.laws.TwoPhase(0.3, 0.3, 1e-5),
               q123_deg=(0, 10, 0), quaternion=(1, 0, 0, 0))


# ---- each engine's scenes go to its own simulate -----------------------------------------
def test_a_scene_given_to_the_other_engine_says_which_simulate_runs_it():
    with pytest.raises(ParameterError, match="multifric.contact.simulate"):
        mf.simulate(mf.scenes.build("stool"), 1.0)
    with pytest.raises(ParameterError, match="multifric.simulate"):
        mf.contact.simulate(mf.scenes.build("sphere"), 1.0)
    with pytest.raises(ParameterError, match="not int"):
        mf.simulate(3, 1.0)


def test_reprs_and_dir():
    r = repr(mf.scenes.build("stool"))
    assert r.startswith("ContactScene('stool', gravity=(") and "1 body," in r
    assert "5 plane contacts" in r and "0 body pairs" in r
    assert repr(mf.scenes.build("sphere")).startswith("Scene('sphere', g=9.81 m/s^2, 1 body)")
    for name in ("simulate", "sweep", "latin_hypercube", "simulate_many", "contact"):
        assert name in dir(mf)


def test_an_initial_state_beyond_double_range_ends_with_a_status():
    # a speed of 1e300 m/s (finite, but its squares overflow) raised ZeroDivisionError from
    # the compiled first-step estimate; now the run ends at t = 0 with status "nan"
    sc = mf.Scene(g=9.81)
    sc.add(mf.bodies.Sphere(radius=1.0, mass=1.0), mf.laws.TwoPhase(0.3, 0.3, 1e-5),
           velocity=(0.0, 1e300, 0.0))
    with pytest.warns(RuntimeWarning):         # numpy's overflow in the energy
        res = mf.simulate(sc, 1.0)
    assert res.status == "nan" and "first step" in res.message


def test_a_many_body_result_repr_gives_every_body():
    sc = mf.Scene(g=9.81)
    for v in (0.5, 2.0):
        sc.add(mf.bodies.Sphere(radius=1.0, mass=1.0), mf.laws.TwoPhase(0.3, 0.3, 1e-5),
               velocity=(0.0, v, 0.0))
    res = mf.simulate(sc, 0.2)
    r = repr(res)
    q1 = ", ".join(f"{v:.6g}" for v in res.q123_deg[-1, :, 0])
    assert f"q1=[{q1}] deg" in r and r.count("delta=[") == 1


# ---- options the chosen law does not take: refused, not silently dropped ------------------
@pytest.mark.parametrize("argv, words", [
    (["run", "rattleback", "--law", "rolling", "--eps-v", "1e-3"],
     ("--eps-v=0.001", "not a parameter of the rolling law", "--law continuous")),
    (["run", "sphere", "--law", "two-phase", "--eps1", "1e-3", "--eps2", "1e-2"],
     ("--eps1=0.001", "two-phase law", "--law classical")),
    (["run", "sphere", "--law", "two-phase", "--switch-step", "0.01"],     # named as typed,
     ("--switch-step=0.01", "two-phase law")),                             # not switch_at=
    (["run", "sphere", "--law", "classical", "--eps-v", "1e-3"], ("--eps-v", "classical law")),
    (["compare", "sphere", "--laws", ""], ("--laws=''", "one or more laws")),
    (["compare", "sphere", "--laws", "rolling,"], ("--laws='rolling,'",)),
    (["compare", "stool", "--laws", ""], ("--laws=''", "coulomb")),
])
def test_an_option_the_law_does_not_use_is_refused(capsys, argv, words):
    _refused(capsys, argv, *words)


def test_the_law_options_a_law_takes_still_run(capsys):
    assert cli.main(["run", "sphere", "--law", "classical", "--eps1", "1e-6", "--eps2", "2e-6",
                     "--t-end", "0.05"]) == 0
    assert cli.main(["run", "sphere", "--law", "continuous", "--eps-v", "1e-3",
                     "--t-end", "0.05"]) == 0


# ---- a quoted number or a bool for a number: named, not converted -------------------------
@pytest.mark.parametrize("make, name", [
    (lambda: mf.bodies.Sphere(radius=True, mass=1.0), "radius=True"),
    (lambda: mf.laws.TwoPhase(mu_s="0.3", mu_k=0.3, eps_v=1e-5), "mu_s='0.3'"),
    (lambda: mf.simulate(mf.scenes.build("sphere"), t_end="1"), "t_end='1'"),
    (lambda: mf.scenes.build("sphere", u1=True), "u1=True"),
    (lambda: mf.scenes.build("sphere", u1="2"), "u1='2'"),
])
def test_strings_and_bools_are_not_numbers(make, name):
    with pytest.raises(ParameterError, match=r"^" + name.replace("(", r"\(") + ": must be a number"):
        make()


# ---- found by an adversarial review (2026-12-17) -----------------------------------------
@pytest.mark.parametrize("argv", [["run", "sphere", "--t-end", "0.1"],
                                  ["run", "stool", "--t-end", "0.01"]])
def test_a_recording_must_be_named_rrd(capsys, tmp_path, argv):
    # --rrd x.json wrote a rerun recording under a JSON name, beside the JSON summary
    line = _refused(capsys, argv + ["--rrd", str(tmp_path / "x.json")], "--rrd", ".rrd")
    assert "x.json" in line
    assert not (tmp_path / "x.json").exists()
    with pytest.raises(ParameterError, match="record"):
        mf.simulate(mf.scenes.build("sphere"), 0.1, record=str(tmp_path / "y.json"))


def test_tippe_top_released_past_90_degrees_reports_its_outputs(capsys):
    # theta0 in (pi/2, 2.448) is allowed; its outputs' brentq for the 90-degree crossing had
    # no sign change (the first sample is past it): a traceback after the run, exit 1
    rc = cli.main(["run", "tippe-top", "--set", "theta0=1.6", "--t-end", "0.02"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert "t_theta_90: 0" in out and "Traceback" not in err


@pytest.mark.parametrize("kw", [{"max_steps": 2.5}, {"max_steps": True},
                                {"event_substeps": 1.5}])
def test_integer_options_of_simulate_refuse_non_integers(kw):
    # 2.5 steps was taken as 2 (the contact engine refused max_nfev=2.5 already)
    name = next(iter(kw))
    with pytest.raises(ParameterError, match=f"{name}.*integer"):
        mf.simulate(mf.scenes.build("sphere"), 0.1, **kw)


def test_a_capsule_of_zero_length_is_refused():
    from multifric.contact import CapsulePart
    # two end spheres at one point: two contacts, each impact logged twice
    with pytest.raises(ParameterError, match="SpherePart"):
        CapsulePart((0.1, 0, 0), (0.1, 0, 0), 0.05)
