"""Recording contact scenes (issue 9; impulses for issue 10): the .rrd files are read back
with rerun's own reader (``rerun.chunk.RrdReader``), no mocks of rerun."""

from __future__ import annotations

import math

import numpy as np
import pytest

rr = pytest.importorskip("rerun")
from rerun.chunk import RrdReader  # noqa: E402

import multifric as mf  # noqa: E402
from multifric.cli import main  # noqa: E402
from multifric.contact import scenes as cs  # noqa: E402
from multifric.contact.recording import IMPULSE_SHOW, TIMELINE, record_contact, to_rr  # noqa: E402
from multifric.contact.world import BODY_STATES  # noqa: E402

F32 = 4e-7   # float32 storage: relative round-off of a few operations


def read_rrd(path):
    """``({entity: {"t": s, column: rows}}, {entity: {column: rows}})``; rows sorted by time."""
    import pyarrow as pa
    temporal, static = {}, {}
    for ch in RrdReader(str(path)).store().stream():
        rb = ch.to_record_batch()
        ep = rb.schema.metadata[b"rerun:entity_path"].decode()
        names = [f.name for f in rb.schema if f.name != "rerun.controls.RowId"]
        if TIMELINE in names:
            ns = rb.column(TIMELINE).cast(pa.int64()).to_numpy()
            cols = {n: rb.column(n).to_pylist() for n in names if n != TIMELINE}
            temporal.setdefault(ep, []).append((ns, cols))
        else:
            d = static.setdefault(ep, {})
            for n in names:
                d[n] = rb.column(n).to_pylist()
    out = {}
    for ep, chunks in temporal.items():
        ns = np.concatenate([c[0] for c in chunks])
        order = np.argsort(ns, kind="stable")
        e = {"t": ns[order] * 1e-9}
        for n in {n for c in chunks for n in c[1]}:      # a column absent from a chunk: None
            rows = [r for c in chunks for r in c[1].get(n, [None] * len(c[0]))]
            e[n] = [rows[i] for i in order]
        out[ep] = e
    return out, static


@pytest.fixture(scope="module")
def hop(tmp_path_factory):
    sc = cs.build("hopping-sphere")
    res = mf.contact.simulate(sc, 0.5)
    path = tmp_path_factory.mktemp("rrd") / "hop.rrd"
    record_contact(res, path, rate=200.0)
    return res, read_rrd(path)


def test_entities_planes_bodies_contacts_events(hop):
    res, (temporal, static) = hop
    pair = rr.escape_entity_path_part("sphere/ball@ground")
    assert "/world/plane/ground/surface" in static and "/world/plane/ground/grid" in static
    assert "/world/body/sphere" in temporal
    for sub in ("", "/normal_force", "/friction"):
        assert f"/world/contact/{pair}{sub}" in temporal
    assert f"/world/impulse/{pair}" in temporal
    texts = [r[0] for r in temporal["/events"]["TextLog:text"]]
    assert len(texts) == len(res.events)
    kinds = [e.kind for e in res.events]
    assert "impact" in kinds and "lift-off" in kinds
    for e, txt in zip(res.events, texts):
        assert e.kind in txt and e.contact in txt and e.surface in txt
    lv = [r[0] for r in temporal["/events"]["TextLog:level"]]
    assert lv == ["WARN" if k == "impact" else "INFO" for k in kinds]


def test_arrows_absent_while_open(hop):
    """Between lift-off and the impact the contact is open: no point, no arrows; before and
    after it is closed: one point and one arrow each, the normal force along the plane's
    normal (rerun frame), its length the normal force times one scale for the whole run."""
    res, (temporal, _) = hop
    pair = rr.escape_entity_path_part("sphere/ball@ground")
    t_lift = res.events_of("lift-off")[0].t
    t_imp = res.events_of("impact")[0].t
    pts = temporal[f"/world/contact/{pair}"]
    nf = temporal[f"/world/contact/{pair}/normal_force"]
    fr = temporal[f"/world/contact/{pair}/friction"]
    t = pts["t"]
    flight = (t > t_lift + 1e-6) & (t < t_imp - 1e-6)
    ground = (t < t_lift - 1e-6) | (t > t_imp + 1e-6)
    assert flight.sum() > 20 and ground.sum() > 20
    for col, rows in ((pts, pts["Points3D:positions"]), (nf, nf["Arrows3D:vectors"]),
                      (fr, fr["Arrows3D:vectors"])):
        n = np.array([0 if r is None else len(r) for r in rows])
        assert np.all(n[flight] == 0) and np.all(n[ground] == 1)
    vec = np.array([nf["Arrows3D:vectors"][i][0] for i in np.nonzero(ground)[0]], float)
    up = to_rr([1.0, 0.0, 0.0])
    np.testing.assert_allclose(np.cross(vec, up), 0.0, atol=F32 * np.abs(vec).max())
    assert np.all(vec @ up > 0)
    # the contact point lies on the ground (rerun Z = n1 = 0)
    P = np.array([pts["Points3D:positions"][i][0] for i in np.nonzero(ground)[0]], float)
    np.testing.assert_allclose(P[:, 2], 0.0, atol=1e-7)
    # the impulse: drawn from the impact for IMPULSE_SHOW s, then cleared (empty)
    imp = temporal[f"/world/impulse/{pair}"]
    assert imp["t"] == pytest.approx([t_imp, t_imp + IMPULSE_SHOW], abs=1e-9)
    assert len(imp["Arrows3D:vectors"][0]) == 1 and len(imp["Arrows3D:vectors"][1]) == 0
    P_ev = np.asarray(res.events_of("impact")[0].info["impulse"], float)
    v = np.array(imp["Arrows3D:vectors"][0][0], float)
    B = res.scene.pairs[0].plane.B
    u = to_rr(B @ P_ev)
    np.testing.assert_allclose(v / np.linalg.norm(v), u / np.linalg.norm(u), atol=1e-6)


def test_incline_forces_match_closed_form(tmp_path):
    """A sphere rolling down an incline: normal force M g cos(alpha) along the incline's
    normal, friction (2/7) M g sin(alpha) up the slope, both constant - read back from the
    recorded arrows (one scale for both)."""
    a = 10.0
    res = mf.contact.simulate(cs.build("incline-sphere", alpha=a), 0.3)
    path = tmp_path / "inc.rrd"
    record_contact(res, path, rate=50.0)
    temporal, static = read_rrd(path)
    pair = rr.escape_entity_path_part(res.scene.pairs[0].name)
    nf = np.array([r[0] for r in temporal[f"/world/contact/{pair}/normal_force"]["Arrows3D:vectors"]])
    fr = np.array([r[0] for r in temporal[f"/world/contact/{pair}/friction"]["Arrows3D:vectors"]])
    al = math.radians(a)
    pl = res.scene.planes[0]
    np.testing.assert_allclose(nf / np.linalg.norm(nf, axis=1)[:, None],
                               np.tile(to_rr(pl.normal), (len(nf), 1)), atol=1e-6)
    ratio = np.linalg.norm(fr, axis=1) / np.linalg.norm(nf, axis=1)
    np.testing.assert_allclose(ratio, (2 / 7) * math.tan(al), rtol=1e-6)
    # friction points up the slope: against the downhill tangent t1
    assert np.all(fr @ to_rr(pl.t1) < 0)
    # the incline is drawn with its own pose: Transform3D takes Z onto its normal
    q = np.array(static[f"/world/plane/{rr.escape_entity_path_part(pl.name)}"]
                 ["Transform3D:quaternion"][0], float).reshape(4)
    x, y, z, w = q
    Rz = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    np.testing.assert_allclose(Rz, to_rr(pl.normal), atol=F32)


def test_cli_run_contact_scene_rrd(tmp_path, capsys):
    path = tmp_path / "bil.rrd"
    assert main(["run", "newtons-cradle", "--rrd", str(path)]) == 0
    assert f"wrote {path}" in capsys.readouterr().out
    temporal, _ = read_rrd(path)
    imps = [ep for ep in temporal if ep.startswith("/world/impulse/")]
    assert imps, "body-body impacts draw impulse arrows"
    for ep in imps:
        n = [len(r) for r in temporal[ep]["Arrows3D:vectors"]]
        assert n[0] == 1 and n[-1] == 0


def test_rendered_hop_shows_force_only_while_closed_and_impulse_briefly(tmp_path):
    """The hop's recording played in rerun's real viewer (headless, as
    tests/test_playback_render.py): the normal-force arrow's cyan is in the picture while
    the contact is closed and absent in flight; the impulse's magenta appears just after
    the impact and is gone once IMPULSE_SHOW has passed."""
    import io
    import shutil
    from multifric.contact.recording import IMPULSE_COLOR, NORMAL_COLOR
    from multifric.snapshot import HeadlessViewer, vulkan_driver_present
    if shutil.which("rerun") is None or not vulkan_driver_present():
        pytest.skip("rerun's viewer or a Vulkan driver is not available")
    from PIL import Image
    res = mf.contact.simulate(cs.build("hopping-sphere"), 0.5)
    path = tmp_path / "hop.rrd"
    record_contact(res, path)
    t_lift, t_imp = res.events_of("lift-off")[0].t, res.events_of("impact")[0].t

    def count(png, rgb):
        img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
        return int(np.sum(np.all(np.abs(img - np.array(rgb)) < 40, axis=-1)))
    with HeadlessViewer() as v:
        st = v.open(path)
        (v3,) = [x for x in st.views if x.view_class == "3D"]
        shots = {}
        # t = 0: the largest normal force of the run (the spinning eccentric sphere presses
        # 11x its weight), drawn 2x the body's reach long
        for t in (0.0, 0.5 * (t_lift + t_imp), t_imp + 0.4 * IMPULSE_SHOW,
                  t_imp + 3 * IMPULSE_SHOW):
            v.set_time(t)
            shots[t] = v.shot(v3.view_id)
    ground, flight, just_after, later = shots.values()
    # thresholds: an arrow drawn is hundreds of pixels at the default 1280 x 800 window;
    # shading moves colours by less than 40 per channel near the arrow's lit side
    assert count(ground, NORMAL_COLOR) > 50 and count(flight, NORMAL_COLOR) == 0
    assert count(just_after, IMPULSE_COLOR) > 20 and count(later, IMPULSE_COLOR) == 0
    assert count(ground, IMPULSE_COLOR) == 0


def test_frictional_pair_impulse_arrow_carries_its_friction(tmp_path):
    """Billiards with ball-ball friction (mu_bb): the recorded impulse arrow of the pair
    leans off the line of centres by atan(|P_t| / P_n) of the event's impulse, not along
    the normal only (the line of centres from the solution, independently of the
    pair's tangent basis)."""
    res = mf.contact.simulate(cs.build("billiards", mu_bb=0.06), 0.05)
    path = tmp_path / "bil.rrd"
    record_contact(res, path, rate=200.0)
    temporal, _ = read_rrd(path)
    (sc, bp) = res.scene, res.scene.body_pairs[0]
    evs = [e for e in res.events if e.contact == bp.name and e.info.get("impulse")]
    assert evs, "the balls collide"
    P = np.asarray(evs[0].info["impulse"], float)
    assert np.hypot(P[1], P[2]) > 1e-3 * P[0], "the pair's friction acts at the impact"
    arrow = np.array(temporal[f"/world/impulse/{rr.escape_entity_path_part(bp.name)}"]
                     ["Arrows3D:vectors"][0][0], float)
    y = res.sol(evs[0].t)
    o_a, o_b = BODY_STATES * bp.a, BODY_STATES * bp.b
    line = to_rr(y[o_a:o_a + 3] - y[o_b:o_b + 3])
    cosang = abs(arrow @ line) / (np.linalg.norm(arrow) * np.linalg.norm(line))
    # float32 arrows in the file: ~1e-7 relative
    assert math.degrees(math.acos(min(cosang, 1.0))) == pytest.approx(
        math.degrees(math.atan2(np.hypot(P[1], P[2]), P[0])), abs=1e-4)
