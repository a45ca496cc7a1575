"""Recorder read-back tests: the .rrd files are read with rerun's own reader
(``rerun.chunk.RrdReader``), no mocks of rerun."""

from __future__ import annotations

import os
import shutil
import subprocess

import numpy as np
import pytest

rr = pytest.importorskip("rerun")
from rerun.chunk import RrdReader  # noqa: E402

from multifric import scenes  # noqa: E402
from multifric.cli import main  # noqa: E402
from multifric.integrator import simulate  # noqa: E402
from multifric.recording import (  # noqa: E402
    RERUN_VERSION, TIMELINE, WORLD_FROM_GROUND, record_result, record_results)
from multifric.rotation import quat_to_C  # noqa: E402
from multifric.system import BODY_STATES  # noqa: E402

F32 = 4e-7  # relative float32 round-off allowance (eps = 1.2e-7, a few operations)


def read_rrd(path):
    """``{entity: {"t": ndarray s, column: list of rows}}`` plus ``{entity: {"static": ...}}``.

    Temporal chunks of one entity are concatenated and sorted by ``sim_time``.
    """
    import pyarrow as pa
    temporal, static = {}, {}
    for ch in RrdReader(path).store().stream():
        rb = ch.to_record_batch()
        ep = rb.schema.metadata[b"rerun:entity_path"].decode()
        names = [f.name for f in rb.schema if f.name != "rerun.controls.RowId"]
        if TIMELINE in names:
            d = temporal.setdefault(ep, {"t": []})
            ns = rb.column(TIMELINE).cast(pa.int64()).to_numpy()
            d["t"].append(ns)
            for n in names:
                if n != TIMELINE:
                    d.setdefault(n, []).append(rb.column(n).to_pylist())
        else:
            d = static.setdefault(ep, {})
            for n in names:
                d[n] = rb.column(n).to_pylist()
    out = {}
    for ep, d in temporal.items():
        ns = np.concatenate(d.pop("t"))
        order = np.argsort(ns, kind="stable")
        e = {"t_ns": ns[order], "t": ns[order] * 1e-9}
        for n, parts in d.items():
            rows = [r for p in parts for r in p]
            e[n] = [rows[i] for i in order]
        out[ep] = e
    return out, static


def single(rows):
    """Rows of one-instance batches -> ndarray (n, ...)."""
    return np.array([r[0] for r in rows], dtype=float)


@pytest.fixture(scope="module")
def sphere_rec(tmp_path_factory):
    res = simulate(scenes.build("sphere"), 1.0)
    path = tmp_path_factory.mktemp("rrd") / "sphere.rrd"
    record_result(res, path, rate=240.0)
    return res, path, read_rrd(path)


@pytest.fixture(scope="module")
def rattle_rec(tmp_path_factory):
    res = simulate(scenes.build("rattleback", law="rolling"), 0.5)
    path = tmp_path_factory.mktemp("rrd") / "rattle.rrd"
    record_result(res, path, rate=100.0)
    return res, path, read_rrd(path)


def test_pinned_version():
    assert rr.__version__ == RERUN_VERSION


EXPECTED = [
    "/world/body0", "/world/contact0", "/world/contact0/trace", "/world/contact0/normal_force",
    "/world/contact0/friction", "/world/contact0/slip_velocity", "/plots/q1_deg/body0",
    "/plots/delta_deg/body0", "/plots/energy_J/total", "/plots/energy_J/total_plus_dissipated",
    "/plots/v_slip_mps/contact0", "/plots/tau1_N/contact0", "/plots/cone_usage/contact0",
]
STATIC = ["/world", "/world/ground", "/world/body0/surface", "/world/body0/marker",
          "/world/body0/axes", "/info"]


@pytest.mark.parametrize("fx", ["sphere_rec", "rattle_rec"])
def test_entity_paths_exist(fx, request):
    res, path, (temporal, static) = request.getfixturevalue(fx)
    for ep in EXPECTED:
        assert ep in temporal, ep
    for ep in STATIC:
        assert ep in static, ep
    surf = static["/world/body0/surface"]
    body = res.system.bodies[0]
    # the surface mesh lies on the body's ellipsoid and reaches its half size on every axis
    sh = body.shape()
    hs, c = np.asarray(sh["half_sizes"]), np.asarray(sh["center"])
    v = np.asarray(surf["Mesh3D:vertex_positions"][0], float).reshape(-1, 3)
    np.testing.assert_allclose(np.linalg.norm((v - c) / hs, axis=1), 1.0, atol=4 * F32)
    np.testing.assert_allclose(np.abs(v - c).max(axis=0), hs, rtol=F32)
    # outward unit normals: along the gradient of the ellipsoid's implicit function
    nrm = np.asarray(surf["Mesh3D:vertex_normals"][0], float).reshape(-1, 3)
    g = (v - c) / hs**2
    g /= np.linalg.norm(g, axis=1, keepdims=True)
    np.testing.assert_allclose(np.einsum("ij,ij->i", nrm, g), 1.0, atol=1e-5)
    # chequered: two shades of the body colour, each on half the cells
    cols = np.asarray(surf["Mesh3D:vertex_colors"][0], dtype=np.uint32)
    shades, counts = np.unique(cols, return_counts=True)
    assert shades.size == 2 and counts[0] == counts[1]


@pytest.mark.parametrize("fx,rate", [("sphere_rec", 240.0), ("rattle_rec", 100.0)])
def test_sample_count_is_rate_times_duration(fx, rate, request):
    res, path, (temporal, _) = request.getfixturevalue(fx)
    n = int(round(rate * res.t_final)) + 1
    for ep in EXPECTED:
        t = temporal[ep]["t"]
        assert t.size == n, (ep, t.size, n)
        # sim_time is a duration timeline stored in integer nanoseconds
        np.testing.assert_allclose(t, np.arange(n) / rate, atol=1.5e-9)


def _expected_poses(res, ts):
    ys = res.sol(ts).T
    sysm = res.system
    pos, R = [], []
    for y in ys:
        kin = sysm.kinematics(y)[0]
        pos.append([y[10], y[11], kin.height])
        R.append(WORLD_FROM_GROUND @ quat_to_C(y[0:4]))
    return np.array(pos), np.array(R)


def _quat_xyzw_to_R(q):
    x, y, z, w = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


@pytest.mark.parametrize("fx,rate", [("sphere_rec", 240.0), ("rattle_rec", 100.0)])
def test_poses_match_result(fx, rate, request):
    res, path, (temporal, _) = request.getfixturevalue(fx)
    b = temporal["/world/body0"]
    ts = np.arange(b["t"].size) / rate  # the recorder's sample times (checked above)
    pos_exp, R_exp = _expected_poses(res, ts)
    pos = single(b["Transform3D:translation"])
    q = single(b["Transform3D:quaternion"])
    scale = max(1.0, float(np.abs(pos_exp).max()))
    np.testing.assert_allclose(pos, pos_exp, rtol=0, atol=F32 * scale)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=F32)
    np.testing.assert_allclose(_quat_xyzw_to_R(q), R_exp, rtol=0, atol=2 * F32)
    # the contact point agrees with the Result's own samples where the grids meet
    xc = single(temporal["/world/contact0"]["Points3D:positions"])
    common = np.intersect1d(np.round(res.t, 9), np.round(ts, 9))
    assert common.size >= 5
    ir = np.searchsorted(np.round(res.t, 9), common)
    ik = np.searchsorted(np.round(ts, 9), common)
    np.testing.assert_allclose(xc[ik, :2], res.x_contact[ir, 0], rtol=0,
                               atol=F32 * max(1.0, float(np.abs(res.x_contact).max())))
    np.testing.assert_allclose(xc[:, 2], 0.0, atol=0)
    q1 = single(temporal["/plots/q1_deg/body0"]["Scalars:scalars"])
    np.testing.assert_allclose(q1[ik], res.q1_deg[ir], atol=1e-9)
    d = single(temporal["/plots/delta_deg/body0"]["Scalars:scalars"])
    np.testing.assert_allclose(d[ik], res.delta_deg[ir, 0], atol=1e-9)
    t1 = single(temporal["/plots/tau1_N/contact0"]["Scalars:scalars"])
    np.testing.assert_allclose(t1[ik], res.tau[ir, 0, 0], rtol=1e-9, atol=1e-12)


def test_phase_changes_logged_as_text(sphere_rec):
    res, path, (temporal, _) = sphere_rec
    assert res.events, "the sphere scene sticks once"
    ev = temporal["/events"]
    texts = [r[0] for r in ev["TextLog:text"]]
    assert texts == [str(e) for e in res.events]
    np.testing.assert_allclose(ev["t"], [e.t for e in res.events], atol=1.5e-9)
    assert [r[0] for r in ev["TextLog:level"]] == ["INFO"] * len(res.events)


def test_no_events_no_entries(rattle_rec):
    res, path, (temporal, _) = rattle_rec
    assert len(res.events) == 0 and "/events" not in temporal


def test_record_results_one_tree_per_law(tmp_path):
    r1 = simulate(scenes.build("sphere", eps_v=1e-1), 0.3)
    r2 = simulate(scenes.build("sphere", eps_v=1e-3), 0.3)
    path = tmp_path / "cmp.rrd"
    record_results({"eps big": r1, "eps_small": r2}, path, rate=50.0)
    temporal, static = read_rrd(path)
    for root in ("/law/eps\\ big", "/law/eps_small"):
        assert f"{root}/world/body0" in temporal, sorted(temporal)
        assert temporal[f"{root}/plots/q1_deg/body0"]["t"].size == 16
        assert f"{root}/world/ground" in static
    assert not any(k.startswith("/world") for k in temporal)


def test_simulate_record_kwarg_and_atomic_write(tmp_path, monkeypatch):
    path = tmp_path / "s.rrd"
    res = simulate(scenes.build("sphere"), 0.1, record=path, record_rate=60.0)
    temporal, _ = read_rrd(path)
    assert temporal["/world/body0"]["t"].size == 7
    # an interrupted recording leaves neither the file nor a temporary
    import multifric.recording as recmod

    def boom(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(recmod, "log_result", boom)
    bad = tmp_path / "bad.rrd"
    with pytest.raises(KeyboardInterrupt):
        record_result(res, bad)
    assert not bad.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".part")] == []


def test_cli_run_rrd_verifies(tmp_path, capsys):
    path = tmp_path / "r.rrd"
    assert main(["run", "rattleback", "--law", "rolling", "--t-end", "0.2", "--rrd",
                 str(path)]) == 0
    assert path.exists()
    exe = shutil.which("rerun")
    if exe is None:
        pytest.skip("rerun CLI not on PATH")
    p = subprocess.run([exe, "rrd", "verify", str(path)], capture_output=True, text=True,
                       timeout=60)
    assert p.returncode == 0, p.stdout + p.stderr


def test_cli_view_says_what_to_run(tmp_path, capsys, sphere_rec):
    _, path, _ = sphere_rec
    assert main(["view", str(path), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert f"rerun {path}" in out
    assert main(["view", str(tmp_path / "missing.rrd")]) == 2


def test_cli_view_without_display_points_to_snapshot(sphere_rec, capsys, monkeypatch):
    """No display: nothing is started; the message gives the command for a machine with
    one and the snapshot command (with times inside the recording) for pictures here."""
    import sys
    if not sys.platform.startswith("linux"):
        pytest.skip("the no-display rule is Linux's (DISPLAY / WAYLAND_DISPLAY)")
    res, path, _ = sphere_rec
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    rc = main(["view", str(path)])
    out = capsys.readouterr().out
    assert rc == 1
    assert f"rerun {path}" in out
    assert f"multifric snapshot {path} --at 0,{0.5 * res.t_final:g},{res.t_final:g}" in out


def test_rate_must_be_positive(sphere_rec, tmp_path):
    from multifric.errors import ParameterError
    res, _, _ = sphere_rec
    with pytest.raises(ParameterError):
        record_result(res, tmp_path / "x.rrd", rate=0.0)


def test_figures_smoke(tmp_path):
    pytest.importorskip("matplotlib")
    from multifric.figures import FIGURES, write_figures
    paths = write_figures(tmp_path, t_scale=0.02, progress=lambda s: None)
    names = sorted(os.path.basename(p) for p in paths)
    assert names == sorted(list(FIGURES) + ["rattleback.rrd", "sleeping-top.rrd", "sphere.rrd"])
    for p in paths:
        assert os.path.getsize(p) > 1000
    with open(os.path.join(tmp_path, FIGURES[0]), "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_blueprint_3d_view_beside_plots(rattle_rec):
    """The stored default blueprint: a 3-D view of /world, six time-series plots, a text log."""
    _, path, _ = rattle_rec
    r = RrdReader(path)
    assert len(r.blueprints()) == 1
    kinds, origins = [], []
    for ch in r.store(store=r.blueprints()[0]).stream():
        rb = ch.to_record_batch()
        if "ViewBlueprint:class_identifier" in rb.schema.names:
            kinds += [v[0] for v in rb.column("ViewBlueprint:class_identifier").to_pylist()]
            origins += [v[0] for v in rb.column("ViewBlueprint:space_origin").to_pylist()]
    assert sorted(kinds) == ["3D", "TextLog"] + ["TimeSeries"] * 6
    assert origins[kinds.index("3D")] == "/world"


def test_cli_compare_rrd_one_tree_per_law(tmp_path, capsys):
    path = tmp_path / "cmp.rrd"
    rc = main(["compare", "sphere", "--laws", "two-phase,classical", "--t-end", "0.2",
               "--rrd", str(path)])
    assert rc == 0
    temporal, static = read_rrd(path)
    roots = sorted({k.split("/world")[0] for k in temporal if "/world/body0" in k})
    assert len(roots) == 2 and all(r.startswith("/law/") for r in roots)
    for r in roots:
        # 240 Hz x 0.2 s + 1 samples of each law's pose and plots
        assert temporal[f"{r}/plots/q1_deg/body0"]["t"].size == 49


@pytest.mark.parametrize("normal", [(0.0, 0.0, 1.0), (0.0, 0.6, 0.8), (1.0, 0.0, 0.0),
                                    (0.0, 0.0, -1.0)])
def test_draw_plane_any_pose(tmp_path, normal):
    """A plane of any pose: its Transform3D takes the box's top-face normal (Z) onto the
    given normal and its origin onto the given point; the top face lies in the plane."""
    from multifric.recording import draw_plane
    path = tmp_path / "plane.rrd"
    rec = rr.RecordingStream("multifric-test")
    rec.save(path)
    centre = np.array([0.3, -0.2, 0.1])
    draw_plane(rec, "/plane", centre, normal, (2.0, 1.0), 0.5, 0.01)
    rec.flush()
    rec.disconnect()
    _, static = read_rrd(path)
    q = np.array(static["/plane"]["Transform3D:quaternion"][0], float).reshape(4)
    t = np.array(static["/plane"]["Transform3D:translation"][0], float).reshape(3)
    R = _quat_xyzw_to_R(q[None])[0]
    n = np.asarray(normal) / np.linalg.norm(normal)
    np.testing.assert_allclose(R @ [0.0, 0.0, 1.0], n, atol=F32)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=F32)
    np.testing.assert_allclose(t, centre, rtol=F32)
    box = static["/plane/surface"]
    hz = np.array(box["Boxes3D:half_sizes"][0][0], float)
    cz = np.array(box["Boxes3D:centers"][0][0], float)
    assert cz[2] + hz[2] == pytest.approx(0.0, abs=1e-9)  # top face in the plane
    np.testing.assert_allclose(hz[:2], [2.0, 1.0], rtol=F32)
    # grid lines every 0.5 m across the 4 m x 2 m face: 9 + 5 lines
    assert len(static["/plane/grid"]["LineStrips3D:strips"][0]) == 9 + 5
