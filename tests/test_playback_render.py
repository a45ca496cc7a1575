"""Rendered playback: recordings played in rerun 0.41's own native viewer (headless,
software Vulkan via Mesa's lavapipe) and the pictures checked.  Nothing is mocked:
the viewer process is real, started once for the module (``multifric.snapshot``).

What is checked, against independent computations where there are any:

* the rattleback's body colour covers >= 5 % of the 3-D view at t = 0 (the issue's
  acceptance figure) and >= 10 % of the view's central window at every time;
* the pose in the picture is the recorded pose: the long axis of the body's pixels
  points where a pinhole camera (eye and target of the stored blueprint, rerun's
  55 deg vertical field of view) projects the body's b2 axis, and the sphere's pixels
  are centred where its mass centre projects, with the projected radius;
* the pose changes between times (and a second picture at the same time is identical);
* the contact trace grows with time;
* each time-series plot has data drawn across it;
* the viewer reports no visualizer warnings or errors for any view.

Skipped (with the reason) only where the viewer cannot run at all: no ``rerun``
executable, or no Vulkan driver (``.ci/run`` installs ``mesa-vulkan-drivers``).
"""

from __future__ import annotations

import io
import math
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from multifric import scenes
from multifric.integrator import simulate
from multifric.recording import (
    BODY_COLORS, TRACE_COLOR, VIEWER_FOV_Y_DEG, frame_scene, sample_result)
from multifric.snapshot import HeadlessViewer, viewer_unavailable_reason

RATE = 240.0  # the recorder's default sample rate, Hz

SCENES = {
    # name: (law, t_end s, picture times s).  Rolling rattleback: q1 = 0, ~140, ~244 deg
    # at these times, so no two poses coincide (the outline repeats every 180 deg).
    "rattleback": ("rolling", 1.0, (0.0, 0.5, 1.0)),
    # sphere: slips until t* = 0.835 s, then rolls; it travels across the view
    "sphere": (None, 1.5, (0.0, 0.75, 1.5)),
}




def decode(png: bytes) -> np.ndarray:
    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def hsv(img):
    """Hue (deg), saturation, value (0-1) of an (h, w, 3) uint8 image."""
    a = img.astype(float) / 255.0
    mx, mn = a.max(-1), a.min(-1)
    d = mx - mn
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    h = np.zeros_like(mx)
    m = d > 1e-9
    ir = (mx == r) & m
    ig = (mx == g) & m & ~ir
    ib = m & ~ir & ~ig
    h[ir] = ((g - b)[ir] / d[ir]) % 6.0
    h[ig] = (b - r)[ig] / d[ig] + 2.0
    h[ib] = (r - g)[ib] / d[ib] + 4.0
    return 60.0 * h, np.where(mx > 0, d / np.maximum(mx, 1e-12), 0.0), mx


def hue_of(rgb):
    return float(hsv(np.array([[rgb]], dtype=np.uint8))[0][0, 0])


def mask(img, rgb, hue_tol=12.0, s_min=0.35, v_min=0.08):
    """Pixels of the hue of ``rgb``, saturated: lit and shaded parts of a surface of that
    colour (shading scales value, not hue), not the grey ground or the dark background."""
    h, s, v = hsv(img)
    dh = np.abs((h - hue_of(rgb) + 180.0) % 360.0 - 180.0)
    return (dh < hue_tol) & (s > s_min) & (v > v_min)


def project(points, fr, width, height):
    """Pinhole projection (pixels, y down) through the blueprint's eye: rerun's 3-D view
    camera at ``fr.eye`` looking at ``fr.target``, Z up, vertical field of view
    VIEWER_FOV_Y_DEG.  Written here independently of the viewer."""
    f = fr.target - fr.eye
    f = f / np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    d = np.atleast_2d(points) - fr.eye
    x, y, z = d @ r, d @ u, d @ f
    k = 0.5 * height / math.tan(math.radians(VIEWER_FOV_Y_DEG) / 2.0)
    return np.stack([0.5 * width + k * x / z, 0.5 * height - k * y / z], -1), k, z


@pytest.fixture(scope="module")
def played(tmp_path_factory):
    why = viewer_unavailable_reason()
    if why:
        pytest.skip(why)
    d = tmp_path_factory.mktemp("playback")
    out = {"wall": {}}
    t_all = time.perf_counter()
    runs = {}
    for name, (law, t_end, times) in SCENES.items():
        res = simulate(scenes.build(name, law=law), t_end, record=d / f"{name}.rrd",
                       record_rate=RATE)
        S = sample_result(res, RATE)
        runs[name] = (res, S, frame_scene(S, res.system.bodies), d / f"{name}.rrd", times)
    with HeadlessViewer() as v:
        out["wall"]["start"] = v.start_s
        for name, (res, S, fr, path, times) in runs.items():
            t0 = time.perf_counter()
            st = v.open(path)
            out["wall"][f"open {name}"] = time.perf_counter() - t0
            (v3,) = [x for x in st.views if x.view_class == "3D"]
            shots = {}
            for t in times:
                v.set_time(t)
                t0 = time.perf_counter()
                shots[t] = v.shot(v3.view_id)
                out["wall"][f"3-D {name} t={t:g}"] = time.perf_counter() - t0
            v.set_time(times[0])
            again = v.shot(v3.view_id)
            plots = {x.name: decode(v.shot(x.view_id, settle=0)) for x in st.views
                     if x.view_class == "TimeSeries"}
            reports = [(x.name, r.severity, r.summary) for x in v.views() for r in x.reports]
            out[name] = dict(res=res, S=S, frame=fr, times=times,
                             img={t: decode(p) for t, p in shots.items()},
                             same=(shots[times[0]] == again), plots=plots, reports=reports,
                             views=sorted((x.view_class, x.name) for x in st.views))
    out["wall"]["total"] = time.perf_counter() - t_all
    print("\nrender wall times, s: " + ", ".join(f"{k} {w:.2f}" for k, w in out["wall"].items()))
    return out


def test_layout_is_the_recordings_own(played):
    """Each file opens with its own stored layout: one 3-D view named for its scene,
    six plots and the event log."""
    for name in SCENES:
        views = played[name]["views"]
        assert ("3D", f"3-D {name}") in views, views
        assert sum(1 for c, _ in views if c == "TimeSeries") == 6
        assert ("TextLog", "events") in views


def test_rattleback_fills_the_view(played):
    """Acceptance: the rattleback at t = 0 fills >= 5 % of the 3-D view; it stays framed
    (>= 10 % of the central window, the middle half of each side) at every time."""
    p = played["rattleback"]
    for t in p["times"]:
        m = mask(p["img"][t], BODY_COLORS[0])
        H, W = m.shape
        centre = m[H // 4:3 * H // 4, W // 4:3 * W // 4].mean()
        print(f"rattleback t={t:g}: body {100 * m.mean():.1f} % of the 3-D view, "
              f"{100 * centre:.1f} % of its centre")
        if t == 0.0:
            assert m.mean() >= 0.05
        assert centre >= 0.10


def test_rattleback_pose_is_the_recorded_one(played):
    """The long axis of the body's pixels (their second moments) points along the
    projection of the body's b2 axis (the long one, b = 0.2 m) at each time, to 5 deg
    (measured: within 1 deg; the outline's axis is that of an ellipse seen in
    perspective, hence the allowance)."""
    p = played["rattleback"]
    res, S, fr = p["res"], p["S"], p["frame"]
    b2_len = res.system.bodies[0].shape()["half_sizes"][1]
    angles = []
    for t in p["times"]:
        m = mask(p["img"][t], BODY_COLORS[0])
        H, W = m.shape
        yy, xx = np.nonzero(m)
        X = np.stack([xx - xx.mean(), yy - yy.mean()])
        w, V = np.linalg.eigh(X @ X.T / X.shape[1])
        ang_img = math.degrees(math.atan2(V[1, 1], V[0, 1])) % 180.0
        i = int(round(t * RATE))
        c, b2 = S.pos[i, 0], S.R[i, 0][:, 1]
        (p0, p1), _, _ = project(np.stack([c - b2_len * b2, c + b2_len * b2]), fr, W, H)
        ang_pred = math.degrees(math.atan2(p1[1] - p0[1], p1[0] - p0[0])) % 180.0
        diff = abs((ang_img - ang_pred + 90.0) % 180.0 - 90.0)
        print(f"rattleback t={t:g}: image axis {ang_img:.1f} deg, projected b2 {ang_pred:.1f}")
        assert diff < 5.0
        angles.append(ang_img)
    # the pose changes: the axis turns between successive pictures by more than the
    # allowance above, as q1 does (the precondition that makes this test able to fail)
    q1 = [S.q1_deg[int(round(t * RATE)), 0] for t in p["times"]]
    for a, b, qa, qb in zip(angles, angles[1:], q1, q1[1:]):
        assert abs((qb - qa + 90.0) % 180.0 - 90.0) > 25.0
        assert abs((b - a + 90.0) % 180.0 - 90.0) > 10.0


def test_pictures_change_with_time_and_repeat_exactly(played):
    """Body pixels overlap less than 80 % (intersection over union) between the
    pictured times; a second picture at the same time is byte-identical."""
    for name in SCENES:
        p = played[name]
        assert p["same"], name
        ms = [mask(p["img"][t], BODY_COLORS[0]) for t in p["times"]]
        for a, b in zip(ms, ms[1:]):
            iou = (a & b).sum() / max(1, (a | b).sum())
            assert iou < 0.8, (name, iou)


def test_sphere_where_and_as_large_as_projected(played):
    """The sphere's pixels are centred on its projected mass centre (within 2.5 % of the
    view width; measured 1 %) and their area is that of the projected disc (radius
    within 15 %: the silhouette of a sphere off the optical axis is an ellipse a few
    per cent larger; measured +12 % near the edge, 0-4 % elsewhere)."""
    p = played["sphere"]
    S, fr = p["S"], p["frame"]
    r = p["res"].system.bodies[0].radius
    for t in p["times"]:
        m = mask(p["img"][t], BODY_COLORS[0])
        H, W = m.shape
        yy, xx = np.nonzero(m)
        c = S.pos[int(round(t * RATE)), 0]
        (uv,), k, _ = project(c, fr, W, H)
        dist = np.linalg.norm(c - fr.eye)
        r_pred = k * r / math.sqrt(dist**2 - r**2)
        r_img = math.sqrt(m.sum() / math.pi)
        print(f"sphere t={t:g}: centroid ({xx.mean():.0f}, {yy.mean():.0f}) px, projected "
              f"({uv[0]:.0f}, {uv[1]:.0f}); radius {r_img:.1f} px, projected {r_pred:.1f}")
        assert np.hypot(xx.mean() - uv[0], yy.mean() - uv[1]) < 0.025 * W
        assert abs(r_img / r_pred - 1.0) < 0.15


def test_contact_trace_grows(played):
    """The contact point's trace (shown from t = 0 to the cursor) covers more pixels at
    each later time.  The sphere's lies in open view behind it: >= 50 px more a step
    (measured 0 -> ~430 -> ~770).  The rattleback's lies mostly under the body, which
    hides all but its edges: strictly more (measured 0 -> ~55 -> ~95)."""
    for name, step in (("sphere", 50), ("rattleback", 1)):
        p = played[name]
        n = [int(mask(p["img"][t], TRACE_COLOR, hue_tol=20.0, s_min=0.4, v_min=0.3).sum())
             for t in p["times"]]
        print(f"{name}: trace pixels {n}")
        assert n[0] < 10, (name, n)  # t = 0: the trace is one point, under the contact dot
        assert all(b >= a + step for a, b in zip(n, n[1:])), (name, n)


def test_every_plot_has_data(played):
    """Each of the six time-series plots has coloured series pixels across >= 30 % of
    its width (an empty plot has none: no line, no legend; measured >= 47 %, the
    rest being the value axis and margins)."""
    for name in SCENES:
        plots = played[name]["plots"]
        assert len(plots) == 6
        for title, img in plots.items():
            h, s, v = hsv(img)
            cols = ((s > 0.3) & (v > 0.3)).any(axis=0).mean()
            assert cols >= 0.30, (name, title, cols)


def test_no_visualizer_reports(played):
    for name in SCENES:
        assert played[name]["reports"] == [], played[name]["reports"]


# ---- bad input: one line on stderr, exit 2, nothing written, within a stated time ----
@pytest.fixture(scope="module")
def small_rrd(tmp_path_factory):
    path = tmp_path_factory.mktemp("rrd") / "sphere.rrd"
    simulate(scenes.build("sphere"), 0.2, record=path, record_rate=50.0)
    return path


def _run_cli(args, capsys):
    from multifric.cli import main
    t0 = time.perf_counter()
    rc = main(args)
    wall = time.perf_counter() - t0
    cap = capsys.readouterr()
    return rc, cap.out, cap.err, wall


def _one_line_exit_2(rc, out, err, *words):
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("multifric: error: "), err
    assert "Traceback" not in err + out
    for w in words:
        assert w in lines[0], (w, lines[0])


@pytest.mark.parametrize("content,words", [
    (None, ["does not exist"]),
    (b"not an rrd file at all", ["not a readable rerun recording"]),
    ("truncated", ["not a readable rerun recording"]),
])
@pytest.mark.parametrize("cmd", ["snapshot", "view"])
def test_missing_or_corrupt_file(cmd, content, words, small_rrd, tmp_path, capsys):
    """Rejected by rerun's own file reader before any viewer starts: within 10 s
    (measured < 0.1 s once rerun is imported)."""
    path = tmp_path / "bad.rrd"
    if content == "truncated":
        path.write_bytes(small_rrd.read_bytes()[:1000])
    elif content is not None:
        path.write_bytes(content)
    out_dir = tmp_path / "pics"
    args = [cmd, str(path)] + (["--at", "0", "--out", str(out_dir)] if cmd == "snapshot" else [])
    rc, out, err, wall = _run_cli(args, capsys)
    _one_line_exit_2(rc, out, err, "file=", *words)
    assert not out_dir.exists()
    print(f"{cmd} {content!r}: rejected in {wall:.2f} s")
    assert wall < 10.0


@pytest.mark.parametrize("at,words", [
    ("0,0.5", ["--at=0.5", "outside the recording", "from 0 to 0.2 s"]),
    ("-0.1", ["--at=-0.1", "outside the recording"]),
    ("0,x", ["--at=", "comma-separated"]),
    ("nan", ["must be a finite time"]),
])
def test_time_outside_the_recording(at, words, small_rrd, tmp_path, capsys):
    out_dir = tmp_path / "pics"
    rc, out, err, wall = _run_cli(["snapshot", str(small_rrd), "--at", at, "--out",
                                   str(out_dir)], capsys)
    _one_line_exit_2(rc, out, err, *words)
    assert not out_dir.exists()
    assert wall < 10.0


@pytest.mark.parametrize("opts,words", [
    (["--size", "10x10"], ["--size="]),
    (["--size", "big"], ["--size="]),
    (["--max-size", "0"], ["--max-size=0"]),
    (["--timeout", "0"], ["--timeout=0"]),
    (["--timeout", "nan"], ["--timeout=nan"]),
])
def test_bad_snapshot_options(opts, words, small_rrd, tmp_path, capsys):
    out_dir = tmp_path / "pics"
    rc, out, err, wall = _run_cli(["snapshot", str(small_rrd), "--at", "0", "--out",
                                   str(out_dir)] + opts, capsys)
    _one_line_exit_2(rc, out, err, *words)
    assert not out_dir.exists()
    assert wall < 10.0


def test_unreachable_viewer(small_rrd, tmp_path, capsys):
    """--viewer URL where nothing listens: one line, exit 2, after --timeout 2 s (plus
    at most 10 s for the client's last attempt)."""
    from multifric.snapshot import free_port
    url = f"rerun+http://127.0.0.1:{free_port()}/proxy"
    out_dir = tmp_path / "pics"
    rc, out, err, wall = _run_cli(["snapshot", str(small_rrd), "--at", "0", "--out",
                                   str(out_dir), "--viewer", url, "--timeout", "2"], capsys)
    _one_line_exit_2(rc, out, err, url, "did not answer within 2 s")
    assert not out_dir.exists()
    print(f"unreachable viewer rejected in {wall:.1f} s")
    assert 2.0 <= wall < 12.0


def test_no_renderer(small_rrd, tmp_path, capsys, monkeypatch):
    """The real viewer with no Vulkan driver to find (the loader pointed at a missing
    manifest): it falls back to GL and exits at start (status 102 with llvmpipe's GL,
    which lacks R32Float); reported in one line naming the package, exit 2, well within
    the default 30 s timeout."""
    if shutil.which("rerun") is None:
        pytest.skip("rerun's viewer executable is not on PATH")
    missing = str(tmp_path / "no_such_icd.json")
    monkeypatch.setenv("VK_ICD_FILENAMES", missing)
    monkeypatch.setenv("VK_DRIVER_FILES", missing)
    out_dir = tmp_path / "pics"
    rc, out, err, wall = _run_cli(["snapshot", str(small_rrd), "--at", "0", "--out",
                                   str(out_dir)], capsys)
    _one_line_exit_2(rc, out, err, "viewer=", "exited at start", "mesa-vulkan-drivers")
    assert not out_dir.exists()
    print(f"no renderer reported in {wall:.1f} s")
    assert wall < 30.0


def _viewers_on(port: int) -> list:
    """Pids of live processes whose command line is a headless viewer on ``port``
    (read from /proc, independently of the pid HeadlessViewer holds)."""
    pids = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
            with open(f"/proc/{d}/status") as f:
                state = [ln for ln in f if ln.startswith("State:")][0].split()[1]
        except (OSError, IndexError):
            continue
        if state != "Z" and b"--headless" in argv and b"--port" in argv and \
                argv[argv.index(b"--port") + 1] == str(port).encode():
            pids.append(int(d))
    return pids


def _wait_gone(port: int, within: float) -> list:
    deadline = time.monotonic() + within
    while (left := _viewers_on(port)) and time.monotonic() < deadline:
        time.sleep(0.1)
    for pid in left:  # do not leave them behind for the next test
        os.kill(pid, signal.SIGKILL)
    return left


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_viewer_gone_after_close():
    """close() stops the viewer process itself, not only a launcher in front of it
    (the ``rerun`` on PATH is a Python wrapper whose child is the real viewer)."""
    why = viewer_unavailable_reason()
    if why:
        pytest.skip(why)
    with HeadlessViewer() as v:
        port = int(v.url.rsplit(":", 1)[1].split("/")[0])
        assert _viewers_on(port), "no viewer process found for the port it serves"
    left = _wait_gone(port, 10.0)  # kill + wait(10) already ran in close(); slack for load
    assert not left, f"viewer process(es) {left} outlived close()"


@pytest.mark.skipif(not sys.platform.startswith("linux") or shutil.which("setpriv") is None,
                    reason="parent-death cleanup needs Linux and util-linux's setpriv")
def test_viewer_dies_with_a_killed_parent():
    """A process killed outright (SIGKILL: no ``close()``, no ``with`` exit) must not
    leave its headless viewer running: the viewer runs under PR_SET_PDEATHSIG."""
    why = viewer_unavailable_reason()
    if why:
        pytest.skip(why)
    code = ("from multifric.snapshot import HeadlessViewer\n"
            "import time\n"
            "v = HeadlessViewer().start()\n"
            "print(v.url, flush=True)\n"
            "time.sleep(600)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        line = parent.stdout.readline()  # printed once the viewer has answered
        assert line.strip(), "the parent did not start a viewer"
        port = int(line.strip().rsplit(":", 1)[1].split("/")[0])
        assert _viewers_on(port)
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=10)
        left = _wait_gone(port, 10.0)  # the kernel signals at once; 10 s for a loaded box
        assert not left, f"viewer process(es) {left} outlived their SIGKILLed parent"
    finally:
        if parent.poll() is None:
            parent.kill()


def test_bad_rerun_cli_path_is_named(monkeypatch, tmp_path):
    """An override that is not an executable is an error naming the variable (falling
    back to the launcher on PATH would orphan the viewer again)."""
    from multifric.snapshot import ViewerUnavailable
    monkeypatch.setenv("RERUN_CLI_PATH", str(tmp_path / "no-such-rerun"))
    with pytest.raises(ViewerUnavailable, match="RERUN_CLI_PATH"):
        HeadlessViewer().start()
