"""`multifric sweep`'s bad input: one line, exit 2, before any run and before any write.

Each case goes through the real command line (``multifric.cli.main``) in an
empty working directory (the default ``--out`` is ``./sweep.parquet``), with
``multifric.sweep._execute`` -- where the cluster is started and the runs are
submitted -- replaced by a function that fails the test: so "no run started"
is checked, not assumed, and no Dask cluster is needed.  Only the unreachable
scheduler case lets ``_execute`` run (the connection is what it is about).

The CLI cases of the plot options and of ``--samples`` need ``cli.py`` to pass
them to :func:`multifric.sweep.sweep` (``plot=``, ``plot_output=``,
``plot_x=``, ``plot_y=``, ``samples=path``); until it does they are skipped,
and the same rules are tested through the Python API, which the CLI calls.
"""

import os

import pytest

pytest.importorskip("distributed")
pytest.importorskip("pandas")

from multifric import sweep as sw  # noqa: E402
from multifric.cli import build_parser, main  # noqa: E402
from multifric.errors import ParameterError  # noqa: E402

#: cli.py passes --plot/--plot-output/--plot-x/--plot-y and the --samples path to sweep()
CLI_PASSES_PLOT = any("--plot-x" in a.option_strings
                      for a in build_parser().commands["sweep"]._actions)
needs_cli = pytest.mark.skipif(not CLI_PASSES_PLOT, reason="cli.py does not pass the plot "
                               "options and the --samples path to multifric.sweep.sweep yet")


@pytest.fixture
def cwd(tmp_path, monkeypatch):
    """An empty working directory, and no run allowed to start."""
    monkeypatch.chdir(tmp_path)

    def no_run(*a, **k):
        raise AssertionError("a run was started")

    monkeypatch.setattr(sw, "_execute", no_run)
    return tmp_path


def refused(argv, capsys, *names):
    """``multifric sweep ARGV`` exits 2 with one line on stderr holding every name."""
    assert main(["sweep", *argv, "--quiet"]) == 2
    cap = capsys.readouterr()
    assert cap.err.startswith("multifric: error: ") and cap.err.count("\n") == 1, cap.err
    assert "Traceback" not in cap.err and cap.out == ""
    for n in names:
        assert n in cap.err, (n, cap.err)
    return cap.err


def listing(path):
    return sorted(os.listdir(path))


# ---- 1. --method -----------------------------------------------------------------------
def test_unknown_method_refused_before_any_run(cwd, capsys):
    err = refused(["sphere", "--grid", "u5=1:2:3", "--method", "nosuch"], capsys,
                  "method='nosuch'", "auto", "DOP853c", "Radau5c")
    assert "must be one of" in err
    assert listing(cwd) == []


def test_every_integrator_method_accepted(cwd):
    from multifric.integrator import METHODS
    for m in ["auto", *METHODS]:
        spec = sw._Spec("sphere", None, None, 1e-9, 1e-9, m, None, {}, [{"u5": 1.0}], ["u5"])
        sw._validate(spec)   # no error
    with pytest.raises(ParameterError) as e:
        sw.sweep("sphere", grid={"u5": [1.0, 2.0]}, method="dop853", out=None)
    assert e.value.name == "method"


# ---- 2. --seed -------------------------------------------------------------------------
def test_negative_seed_refused(cwd, capsys):
    refused(["sphere", "--lhs", "u5=1:2", "--n", "3", "--seed", "-1"], capsys,
            "seed=-1", "must be an integer >= 0")
    assert listing(cwd) == []
    for bad in (-1, 1.5, "3", True):
        with pytest.raises(ParameterError) as e:
            sw.latin_hypercube({"u5": (1, 2)}, 3, seed=bad)
        assert e.value.name == "seed"
    assert len(sw.latin_hypercube({"u5": (1, 2)}, 3, seed=0)) == 3


# ---- 3. --scheduler --------------------------------------------------------------------
@pytest.mark.parametrize("address", ["foo", "tcp://foo", "bar://host:1", "tcp://host:99999",
                                     "tcp://host:x"])
def test_malformed_scheduler_address_refused_without_connecting(cwd, capsys, address):
    refused(["sphere", "--grid", "u5=1:2:3", "--scheduler", address, "--timeout", "2"],
            capsys, f"scheduler={address!r}", "tcp://HOST:PORT")
    assert listing(cwd) == []


def test_unreachable_scheduler_one_line_nothing_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "o.parquet"
    refused(["sphere", "--grid", "u5=1:2:3", "--scheduler", "tcp://127.0.0.1:9",
             "--timeout", "1", "--out", str(out)], capsys,
            "scheduler='tcp://127.0.0.1:9'", "within 1 s")
    assert listing(tmp_path) == []


# ---- 4. --plot with more than two varying parameters ------------------------------------
THREE = ["sphere", "--grid", "u5=1:2:3", "--grid", "u2=0:1:2", "--grid", "u1=0,1"]


@needs_cli
def test_plot_of_three_varying_refused_before_any_run(cwd, capsys):
    err = refused(THREE + ["--plot", "p.png"], capsys, "plot='p.png'", "u5, u2, u1",
                  "--plot-x", "--plot-y", "multifric.sweep.plot(multifric.sweep.read(")
    assert "more than two parameters vary" in err
    assert listing(cwd) == []


def test_plot_of_three_varying_refused_python(cwd):
    grid = {"u5": "1:2:3", "u2": "0:1:2", "u1": [0.0, 1.0]}
    with pytest.raises(ParameterError) as e:
        sw.sweep("sphere", grid=grid, out=cwd / "o.parquet", plot=cwd / "p.png")
    assert e.value.name == "plot" and "plot_x=" in str(e.value)
    assert "multifric.sweep.plot(multifric.sweep.read(" in str(e.value)
    # a parameter given one value does not count; bad axes are refused as well
    for kw, name in ((dict(plot_x="u7"), "plot_x"), (dict(plot_x="u5", plot_y="u5"), "plot_y"),
                     (dict(plot_output="nosuch"), "plot_output")):
        with pytest.raises(ParameterError) as e:
            sw.sweep("sphere", grid=grid, out=cwd / "o.parquet", plot=cwd / "p.png", **kw)
        assert e.value.name == name
    with pytest.raises(ParameterError) as e:     # no parameter varies: nothing to draw
        sw.sweep("sphere", grid={"u5": [1.0]}, out=None, plot=cwd / "p.png")
    assert e.value.name == "plot"
    with pytest.raises(ParameterError) as e:     # the default output is not among outputs=
        sw.sweep("sphere", grid={"u5": [1.0, 2.0]}, outputs=["t_final"], out=None,
                 plot=cwd / "p.png")
    assert e.value.name == "plot_output" and "slip_duration" in str(e.value)
    assert listing(cwd) == []


@needs_cli
def test_plot_axes_options_choose_x_and_y(cwd, capsys):
    refused(THREE + ["--plot", "p.png", "--plot-x", "u7"], capsys, "plot_x='u7'", "u5, u2, u1")
    assert listing(cwd) == []


def test_plot_drawn_after_the_runs_on_the_chosen_axes(tmp_path, monkeypatch):
    """The plumbing of plot=, plot_x=, plot_y= (the runs faked: no cluster)."""
    def fake_execute(spec, todo, done, state, out, *a):
        for i, rid, p in todo:
            done[rid] = {"run_id": rid, "run": i, **p, "slip_duration": p["u5"] + p["u2"],
                         "status": "completed", "message": ""}
        return True

    monkeypatch.setattr(sw, "_execute", fake_execute)
    png = tmp_path / "p.png"
    df = sw.sweep("sphere", grid={"u5": "1:2:3", "u2": "0:1:2", "u1": [0.0, 1.0]}, out=None,
                  plot=png, plot_x="u5", plot_y="u2")
    assert len(df) == 12 and df.attrs["plot"] == os.fspath(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(os.listdir(tmp_path)) == ["p.png"]    # no temporary file left


def test_plot_function_says_how_to_choose_axes():
    import pandas as pd
    df = pd.DataFrame({"u5": [1.0, 2.0] * 4, "u2": [0.0, 0.0, 1.0, 1.0] * 2,
                       "u1": [0.0] * 4 + [1.0] * 4, "slip_duration": [0.5] * 8,
                       "status": ["completed"] * 8})
    df.attrs.update(parameters=["u5", "u2", "u1"], scene="sphere")
    with pytest.raises(ParameterError) as e:
        sw.plot(df)
    assert "plot(df, x=NAME, y=NAME)" in str(e.value)


# ---- 5. --samples that is not CSV -------------------------------------------------------
@needs_cli
@pytest.mark.parametrize("text", ['{\n  "u5": 1.0\n}\n', '[{"u5": 1.0}, {"u5": 2.0}]\n',
                                  "1.0,0.3\n2.0,0.4\n", ""])
def test_samples_file_not_csv_refused(cwd, capsys, text):
    (cwd / "a.json").write_text(text)
    refused(["sphere", "--samples", "a.json"], capsys, "samples='a.json'",
            "CSV file with a header row of parameter names")
    assert listing(cwd) == ["a.json"]


def test_samples_file_rules_python(cwd):
    (cwd / "a.json").write_text('{\n  "u5": 1.0\n}\n')
    (cwd / "nohead.csv").write_text("1.0,0.3\n2.0,0.4\n")
    (cwd / "bad.csv").write_text("u5,mu_k\n1.0,0.3\n2.0,x\n")
    (cwd / "empty.csv").write_text("u5,mu_k\n")
    (cwd / "ok.csv").write_text("u5, mu_k\n1.0,0.3\n2.0,0.4\n")
    for f, words in (("a.json", "header row of parameter names"),
                     ("nohead.csv", "header row of parameter names"),
                     ("bad.csv", "mu_k='x': must be a number (samples row 1)"),
                     ("empty.csv", "no rows"), ("nosuch.csv", "does not exist")):
        with pytest.raises(ParameterError) as e:
            sw.sweep("sphere", samples=f, out=cwd / "o.parquet")
        assert e.value.name == "samples" and e.value.value == f and words in str(e.value)
        assert "\n" not in str(e.value)
    t = sw.read_samples("ok.csv")
    assert list(t.columns) == ["u5", "mu_k"] and len(t) == 2
    # a table with no header row, given in Python, says so too
    with pytest.raises(ParameterError) as e:
        sw.sweep("sphere", samples=[{"{": float("nan")}], out=None)
    assert "header row" in str(e.value)
    assert "o.parquet" not in listing(cwd)


# ---- 6. --plot-output without --plot ------------------------------------------------------
@needs_cli
@pytest.mark.parametrize("opt", ["--plot-output", "--plot-x", "--plot-y"])
def test_plot_option_without_plot_refused(cwd, capsys, opt):
    refused(["sphere", "--grid", "u5=1:2:3", opt, "nosuch"], capsys,
            f"{opt[2:].replace('-', '_')}='nosuch'", "--plot FILE.png")
    assert listing(cwd) == []


def test_plot_option_without_plot_refused_python(cwd):
    for k in ("plot_output", "plot_x", "plot_y"):
        with pytest.raises(ParameterError) as e:
            sw.sweep("sphere", grid={"u5": [1.0, 2.0]}, out=cwd / "o.parquet", **{k: "u5"})
        assert e.value.name == k and "only with plot=" in str(e.value)
    assert listing(cwd) == []


# ---- 7. unwritable --out / --plot ---------------------------------------------------------
@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc")
def test_out_under_proc_refused_before_any_run(cwd, capsys):
    refused(["sphere", "--grid", "u5=1:2:3", "--out", "/proc/x"], capsys,
            "out='/proc/x'", "/proc is not writable")
    assert not os.path.exists("/proc/x") and listing(cwd) == []


def test_out_under_a_file_refused(cwd, capsys):
    (cwd / "f").write_text("")
    refused(["sphere", "--grid", "u5=1:2:3", "--out", "f/sub/o.parquet"], capsys,
            "out='f/sub/o.parquet'", "not a directory")
    assert listing(cwd) == ["f"]


@needs_cli
@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc")
def test_plot_under_proc_refused_before_any_run(cwd, capsys):
    refused(["sphere", "--grid", "u5=1:2:3", "--plot", "/proc/x.png"], capsys,
            "plot='/proc/x.png'", "/proc is not writable")
    assert listing(cwd) == []


@needs_cli
def test_plot_path_a_directory_refused(cwd, capsys):
    (cwd / "d").mkdir()
    refused(["sphere", "--grid", "u5=1:2:3", "--plot", "d"], capsys, "plot='d'",
            "existing directory")
    assert listing(cwd) == ["d"] and listing(cwd / "d") == []


def test_unwritable_paths_refused_python(cwd):
    (cwd / "d").mkdir()
    cases = [dict(plot=cwd / "d"), dict(plot=cwd / "o.parquet")]
    if os.path.isdir("/proc/self"):
        cases += [dict(plot="/proc/x.png"), dict(out="/proc/x")]
    for kw in cases:
        kw = {"out": cwd / "o.parquet", **kw}
        with pytest.raises(ParameterError) as e:
            sw.sweep("sphere", grid={"u5": [1.0, 2.0]}, **kw)
        assert e.value.name in kw and "\n" not in str(e.value)
    assert listing(cwd) == ["d"] and listing(cwd / "d") == []


def test_writable_paths_accepted_and_left_untouched(tmp_path, monkeypatch):
    """Missing parents are fine (made when the sweep writes); the checks leave nothing."""
    seen = []
    monkeypatch.setattr(sw, "_execute", lambda *a: seen.append(a) or True)
    sw.sweep("sphere", grid={"u5": [1.0, 2.0]}, out=tmp_path / "a" / "b" / "o.parquet",
             plot=tmp_path / "c" / "p.png")
    assert len(seen) == 1 and listing(tmp_path) == []
