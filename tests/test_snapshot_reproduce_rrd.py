"""``multifric snapshot`` on the sphere recording of ``multifric reproduce --out DIR``,
and the snapshot command's checks of ``--out`` and ``--viewer`` before any viewer starts.

``reproduce --out`` writes ``sphere.rrd`` with four runs (Fig. 11's eps_v values) under
``/law/<name>/``.  Its layout held the four 3-D views in ``Tabs``; rerun's viewer paints
only the active tab, so the screenshot of a 3-D view in another tab failed with
``View ViewId(...) not found (NotFound)``, exit 2 (files of 1-3 runs, a column of views,
were fine).  The recording now puts 4+ 3-D views in a grid, and the snapshot makes a
view in a tab the active one before its picture (files written before the change).

The rendered tests use the real headless viewer and are skipped, saying why, only where
it cannot run (no ``rerun`` executable or no Vulkan driver), as
``tests/test_playback_render.py``.
"""

from __future__ import annotations

import io
import os
import sys
import time
import uuid

import numpy as np
import pytest

from multifric import scenes
from multifric.integrator import simulate
from multifric.recording import BODY_COLORS, TRACE_COLOR, record_results
from multifric.snapshot import viewer_unavailable_reason

T_SCALE = 0.5   # of the paper's durations: the sphere runs to 0.5 s, still slipping
AT = 0.5        # s, the time of the reviewer's command




def _mask(img, rgb, hue_tol=12.0, s_min=0.35, v_min=0.08):
    """Pixels of the hue of ``rgb``, saturated (lit and shaded parts of a surface of
    that colour; not the grey ground or the dark background)."""
    a = img.astype(float) / 255.0
    mx, mn = a.max(-1), a.min(-1)
    d = mx - mn
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    safe = np.where(d > 1e-9, d, 1.0)
    h = np.where(mx == r, ((g - b) / safe) % 6.0,
                 np.where(mx == g, (b - r) / safe + 2.0, (r - g) / safe + 4.0)) * 60.0
    s = np.where(mx > 0, d / np.maximum(mx, 1e-12), 0.0)
    c = np.array(rgb, float) / 255.0
    cmx, cmn = c.max(), c.min()
    ch = (((c[1] - c[2]) / (cmx - cmn)) % 6.0 if cmx == c[0] else
          (c[2] - c[0]) / (cmx - cmn) + 2.0 if cmx == c[1] else
          (c[0] - c[1]) / (cmx - cmn) + 4.0) * 60.0
    dh = np.abs((h - ch + 180.0) % 360.0 - 180.0)
    return (dh < hue_tol) & (s > s_min) & (mx > v_min) & (d > 1e-9)


def _decode(path):
    from PIL import Image
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


@pytest.fixture(scope="module")
def sphere_runs():
    """The sphere runs of ``reproduce --out``: ``figures.run_figure_sims`` (the function
    ``write_figures`` runs them with), shortened by ``T_SCALE``."""
    from multifric.figures import run_figure_sims
    return run_figure_sims(T_SCALE, progress=lambda s: None)["sphere"]


@pytest.fixture(scope="module")
def reproduce_sphere_rrd(sphere_runs, tmp_path_factory):
    """``sphere.rrd`` written as ``figures.write_figures`` (``reproduce --out``) writes
    it: ``record_results(runs["sphere"], DIR/sphere.rrd, rate=240)``."""
    path = tmp_path_factory.mktemp("rep") / "sphere.rrd"
    record_results(sphere_runs, path, rate=240.0)
    return path


def _stored_layout(path):
    """(container kinds, 3-D view names) of the file's stored blueprint."""
    import warnings

    from rerun.chunk import RrdReader
    kinds, views3d = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = RrdReader(os.fspath(path))
        for ch in r.store(store=r.blueprints()[-1]).stream():
            rb = ch.to_record_batch()
            if "ContainerBlueprint:container_kind" in rb.schema.names:
                kinds += [v[0] for v in rb.column("ContainerBlueprint:container_kind")
                          .to_pylist() if v]
            if "ViewBlueprint:class_identifier" in rb.schema.names:
                for c, n in zip(rb.column("ViewBlueprint:class_identifier").to_pylist(),
                                rb.column("ViewBlueprint:display_name").to_pylist()):
                    if c and c[0] == "3D":
                        views3d.append(n[0])
    return kinds, sorted(views3d)


def test_reproduce_sphere_layout_has_no_tabs(sphere_runs, reproduce_sphere_rrd):
    """No viewer needed: four runs, four 3-D views, none of them in a Tabs container
    (rerun's ContainerKind: 1 Tabs, 2 Horizontal, 3 Vertical, 4 Grid)."""
    assert len(sphere_runs) == 4
    kinds, views3d = _stored_layout(reproduce_sphere_rrd)
    assert views3d == sorted(f"3-D {nm}" for nm in sphere_runs)
    assert 1 not in kinds, kinds
    assert kinds.count(4) == 2, kinds   # the 3-D views' grid and the plots' grid


def test_snapshot_of_reproduce_sphere_rrd(reproduce_sphere_rrd, tmp_path, capsys):
    """The reviewer's command, through the CLI with its own headless viewer: exit 0, a
    picture of each of the four 3-D views and one of the whole viewer, each showing the
    sphere (its colour on >= 1 % of the view; measured 11.8 %) and the contact trace
    (>= 30 px; measured ~220 px a view at 0.5 s), the whole viewer showing the sphere
    in each quarter of the 3-D grid (the four views painted side by side; measured
    ~10 % of each)."""
    why = viewer_unavailable_reason()
    if why:
        pytest.skip(why)
    from multifric.cli import main
    out_dir = tmp_path / "s"
    t0 = time.perf_counter()
    rc = main(["snapshot", str(reproduce_sphere_rrd), "--at", f"{AT:g}", "--out",
               str(out_dir)])
    wall = time.perf_counter() - t0
    cap = capsys.readouterr()
    print(cap.out)
    assert rc == 0, cap.err
    assert "Traceback" not in cap.err and "viewer error" not in cap.err, cap.err
    files = sorted(os.listdir(out_dir))
    shots3d = [f for f in files if f.startswith("sphere_3d-")]
    assert len(shots3d) == 4 and f"sphere_viewer_t{AT:g}.png" in files, files
    sizes = set()
    for f in shots3d:
        img = _decode(out_dir / f)
        sizes.add(img.shape)
        body = _mask(img, BODY_COLORS[0]).mean()
        trace = int(_mask(img, TRACE_COLOR, hue_tol=20.0, s_min=0.4, v_min=0.3).sum())
        print(f"{f}: {img.shape[1]}x{img.shape[0]} px, sphere {100 * body:.1f} %, "
              f"trace {trace} px")
        assert img.shape[0] >= 200 and img.shape[1] >= 200
        assert img.std() > 10.0            # not a blank picture
        assert body >= 0.01, f
        assert trace >= 30, f
    # one grid: four views of one size (to a pixel's rounding; measured 377-378 x 333)
    hs, ws = [h for h, _, _ in sizes], [w for _, w, _ in sizes]
    assert max(hs) - min(hs) <= 2 and max(ws) - min(ws) <= 2, sizes
    whole = _decode(out_dir / f"sphere_viewer_t{AT:g}.png")
    H, W = whole.shape[:2]
    m = _mask(whole, BODY_COLORS[0])
    # the 3-D grid takes the left 3/5 of the window below the top bar
    left = m[:, : int(0.6 * W)]
    hh, ww = left.shape
    quarters = [left[:hh // 2, :ww // 2], left[:hh // 2, ww // 2:],
                left[hh // 2:, :ww // 2], left[hh // 2:, ww // 2:]]
    fr = [q.mean() for q in quarters]
    print(f"whole viewer {W}x{H} px: sphere in the grid's quarters "
          + ", ".join(f"{100 * x:.1f} %" for x in fr) + f"; command {wall:.1f} s")
    assert all(x >= 0.01 for x in fr), fr


def test_snapshot_of_a_tabbed_layout(sphere_runs, tmp_path):
    """A file written before the fix (its four 3-D views in Tabs, as ``reproduce --out``
    wrote ``sphere.rrd``): every 3-D view is made the active tab before its picture, so
    each is taken (each picture shows the sphere) instead of ``View ... not found``."""
    why = viewer_unavailable_reason()
    if why:
        pytest.skip(why)
    import rerun as rr
    import rerun.blueprint as rrb

    from multifric.recording import entity_root, log_result
    from multifric.snapshot import snapshot
    path = tmp_path / "tabbed.rrd"
    rec = rr.RecordingStream("multifric", recording_id=uuid.uuid4())
    rec.save(os.fspath(path))
    try:
        roots = [entity_root(nm) for nm in sphere_runs]
        for nm, root in zip(sphere_runs, roots):
            log_result(rec, sphere_runs[nm], root, 60.0, label=nm)
        rec.send_blueprint(rrb.Blueprint(rrb.Horizontal(
            rrb.Tabs(*[rrb.Spatial3DView(origin=f"{r}/world", name=f"3-D {nm}")
                       for nm, r in zip(sphere_runs, roots)]),
            rrb.TimeSeriesView(origin="/", name="plots"))), make_active=True,
            make_default=True)
        rec.flush()
    finally:
        rec.disconnect()
    assert 1 in _stored_layout(path)[0]     # Tabs, as before the fix
    rep = snapshot(path, [AT], tmp_path / "pics", max_size=400)
    shots3d = [f for f in rep["files"] if "_3d-" in os.path.basename(f)]
    assert len(shots3d) == 4, rep["files"]
    for f in shots3d:
        body = _mask(_decode(f), BODY_COLORS[0]).mean()
        print(f"{os.path.basename(f)}: sphere {100 * body:.1f} %")
        assert body >= 0.01, f


# ---- --out and --viewer: one line, exit 2, before any viewer starts -----------------
@pytest.fixture(scope="module")
def small_rrd(tmp_path_factory):
    path = tmp_path_factory.mktemp("rrd") / "sphere.rrd"
    simulate(scenes.build("sphere"), 0.6, record=path, record_rate=50.0)
    return path


def _cli_one_line_exit_2(args, capsys, *words):
    from multifric.cli import main
    t0 = time.perf_counter()
    rc = main(args)
    wall = time.perf_counter() - t0
    cap = capsys.readouterr()
    assert rc == 2, (rc, cap.out, cap.err)
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("multifric: error: "), cap.err
    assert "Traceback" not in cap.err + cap.out and "error: viewer=" not in lines[0], lines[0]
    for w in words:
        assert w in lines[0], (w, lines[0])
    print(f"{lines[0]}  ({wall:.2f} s)")
    # before any viewer: rejected in well under the 30 s a viewer call could take
    # (measured < 0.1 s once rerun is imported)
    assert wall < 10.0
    return lines[0]


@pytest.mark.skipif(not sys.platform.startswith("linux") or not os.path.isdir("/proc"),
                    reason="/proc is Linux's")
def test_out_in_proc_is_rejected(small_rrd, capsys):
    """``--out /proc/x``: /proc takes no new directory, not even from root (whom
    ``os.access`` would let pass)."""
    _cli_one_line_exit_2(["snapshot", str(small_rrd), "--at", "0.5", "--out", "/proc/x"],
                         capsys, "--out='/proc/x'", "parent must be a writable directory")
    assert not os.path.exists("/proc/x")


@pytest.mark.parametrize("case,words", [
    ("file", ["must be a directory", "existing file"]),
    ("under_file", ["cannot be created", "is a file, not a directory"]),
])
def test_out_that_cannot_be_a_directory(case, words, small_rrd, tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    out = f if case == "file" else f / "pics"
    _cli_one_line_exit_2(["snapshot", str(small_rrd), "--at", "0.5", "--out", str(out)],
                         capsys, f"--out='{out}'", *words)
    assert f.read_text() == "x"


def test_out_not_created_when_a_later_check_fails(small_rrd, tmp_path, capsys):
    """A good --out is only tried (a directory made and removed in its parent), not
    created, when the command then stops on a bad --viewer."""
    out = tmp_path / "new" / "pics"
    _cli_one_line_exit_2(["snapshot", str(small_rrd), "--at", "0.5", "--out", str(out),
                          "--viewer", "foo"], capsys, "--viewer='foo'")
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("url", [
    "foo",
    "http://127.0.0.1:9876/proxy",             # not a rerun scheme
    "rerun+http://127.0.0.1:99999/proxy",      # port out of range
    "rerun+http://127.0.0.1:9876/",            # path is not /proxy
    "rerun+http://:9876/proxy",                # no host
])
def test_bad_viewer_url_at_once(url, small_rrd, tmp_path, capsys):
    """``--viewer foo`` waited the whole 30 s start timeout before "Invalid URI"; its
    form is checked first now."""
    out_dir = tmp_path / "pics"
    _cli_one_line_exit_2(["snapshot", str(small_rrd), "--at", "0.5", "--out", str(out_dir),
                          "--viewer", url], capsys, f"--viewer='{url}'",
                         "rerun+http://HOST:PORT/proxy")
    assert not out_dir.exists()


def test_viewer_url_forms_accepted():
    from multifric.snapshot import check_viewer_url
    for url in ("rerun+http://127.0.0.1:9876/proxy", "rerun+https://example.org/proxy",
                "rerun://localhost:9877/proxy", "rerun+http://[::1]:9876/proxy"):
        assert check_viewer_url(url) == url
