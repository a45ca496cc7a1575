"""Write a :class:`~multifric.contact.ContactResult` to a rerun ``.rrd`` recording (issue 9).

Written against ``rerun-sdk==0.41.0``, headless (a file sink), atomic (a
temporary name renamed when complete).  Same world convention as
:mod:`multifric.recording`: rerun's ``(X, Y, Z) = (n2, n3, n1)``, Z up, on
the duration timeline ``sim_time`` (s); poses sampled at ``rate`` Hz from
the segments' dense output, every sample's forces solved in the segment's
mode (the same solve the engine integrates).

Entity tree (``ROOT`` is ``""``, or ``/law/<label>`` per result of
:func:`record_contact_results`)::

    ROOT/world                              ViewCoordinates RIGHT_HAND_Z_UP (static)
    ROOT/world/plane/<plane>                every plane of the scene, any pose: a solid
                                            thin box with a grid (recording.draw_plane)
    ROOT/world/body/<body>                  Transform3D per sample (mass centre, body frame)
    ROOT/world/body/<body>/part/<part>      the part (static, body frame): chequered
                                            sphere/ellipsoid mesh or a capsule
    ROOT/world/body/<body>/axes             body axes b1 b2 b3
    ROOT/world/contact/<pair>               Points3D: the contact point while the
                                            contact is closed, NO instance while open
    ROOT/world/contact/<pair>/normal_force  Arrows3D tau1 n (closed only)
    ROOT/world/contact/<pair>/friction      Arrows3D tau_t1 t1 + tau_t2 t2 (closed only)
    ROOT/world/impulse/<pair>               Arrows3D: an impact's impulse at its contact
                                            point, shown for IMPULSE_SHOW s from the
                                            impact, then cleared (an empty batch)
    ROOT/plots/gap_m/<pair>                 Scalars: gap, m
    ROOT/plots/tau1_N/<pair>                Scalars: normal force, N (0 while open)
    ROOT/plots/energy_J/total, total_plus_dissipated
    ROOT/events                             TextLog: every event (impacts WARN)
    ROOT/info                               TextDocument: scene, status, cost, scales

``<pair>`` is the pair's name ``body/part@plane`` escaped as one entity-path
part.  Force arrows: per body, its largest normal force of the run (at least
its weight) is ``ARROW_REACH`` x its reach long (so it shows outside the body),
friction on the same scale; impulses so that the largest is ``ARROW_REACH`` x
the largest reach.
"""

from __future__ import annotations

import math
import os
import uuid

import numpy as np

from ..errors import ParameterError, check_positive
from ..io import atomic_path
from .geometry import tangent_basis

__all__ = ["record_contact", "record_contact_results", "log_contact_result", "IMPULSE_SHOW",
           "to_rr", "sample"]

TIMELINE = "sim_time"
#: s: how long an impact's impulse arrow stays drawn
IMPULSE_SHOW = 0.05
#: a body's largest normal force is this many times its reach long (out of the body)
ARROW_REACH = 2.0
_P = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])   # (n1,n2,n3) -> (X,Y,Z)
_COLORS = [(214, 160, 60), (70, 130, 200), (90, 170, 90), (200, 90, 160), (150, 110, 220)]
#: colours kept apart in hue from each other, the bodies (orange) and the body axes
#: (red, green, blue) so a picture tells them apart
NORMAL_COLOR, FRICTION_COLOR, POINT_COLOR = (0, 200, 255), (255, 120, 0), (230, 30, 30)
IMPULSE_COLOR = (230, 0, 230)


def to_rr(v):
    """World measure numbers (..., 3) on (n1, n2, n3) -> rerun's (X, Y, Z)."""
    return np.asarray(v, float) @ _P.T


def _xyzw(C):
    from .world import _quat_from_C
    w, x, y, z = _quat_from_C(C)
    return np.array([x, y, z, w])


def sample(res, ts):
    """States, contact points, forces and open/closed at the times ``ts`` (s).

    Returns
    -------
    dict with ``y`` (n, ny), ``P`` (n, nc, 3) contact points (world), ``tau``
    (n, nc, 3) on (n, t1, t2), ``closed`` (n, nc) bool, ``gap`` (n, nc).
    """
    from .engine import _Model
    from .system import OPEN
    sc = res.scene
    nc = len(sc.pairs)
    m = _Model(sc, None)
    n = len(ts)
    Y = np.zeros((n, res.y.shape[1]))
    P = np.zeros((n, nc, 3))
    tau = np.zeros((n, nc, 3))
    closed = np.zeros((n, nc), bool)
    gap = np.zeros((n, nc))
    segs = res._dense
    for i, t in enumerate(ts):
        seg = None
        for s in reversed(segs):          # the later segment at an event (as ContactResult.sol)
            if s[0] <= t <= s[1] and s[2] is not None:
                seg = s
                break
        if seg is None:
            seg = segs[-1] if t > segs[-1][1] else segs[0]
            t = min(max(t, seg[0]), seg[1])
        y = np.asarray(seg[2](t), float) if seg[2] is not None else res.y[-1]
        m.phase, m.dref = seg[3], seg[4]
        Y[i] = y
        for b in range(sc.nb):
            bk, cks, sol = m.solve(b, y, want_margin=True, all_pairs=True)
            for k in m.body_pairs[b]:
                P[i, k] = cks[k].P
                gap[i, k] = cks[k].gap
                if m.phase[k] != OPEN:
                    closed[i, k] = True
                    tau[i, k] = sol.tau[k]
    return {"y": Y, "P": P, "tau": tau, "closed": closed, "gap": gap}


def _reach(body) -> float:
    out = 0.0
    for f in body.features:
        ext = (f.radius if f.kind == "sphere" else f.extent if f.kind == "support"
               else float(np.max(f.axes)) + f.radius)   # (a torus: circle R + tube rho)
        out = max(out, float(np.linalg.norm(f.centre)) + ext)
    return out


def _draw_body(rec, path, body, color):
    import rerun as rr
    from ..recording import ellipsoid_mesh
    for part in body.parts:
        pp = f"{path}/part/{rr.escape_entity_path_part(part.name)}"
        kind = type(part).__name__
        if kind == "CapsulePart":
            a, b = part.a - body.com, part.b - body.com
            d = b - a
            L = float(np.linalg.norm(d))
            z = np.array([0.0, 0.0, 1.0])
            ax = np.cross(z, d / L) if L > 0 else np.zeros(3)
            s = float(np.linalg.norm(ax))
            if s < 1e-12:
                q = [0.0, 0.0, 0.0, 1.0] if (L == 0 or d[2] > 0) else [1.0, 0.0, 0.0, 0.0]
            else:
                ang = math.atan2(s, float(d[2]) / L)
                q = list(ax / s * math.sin(ang / 2)) + [math.cos(ang / 2)]
            rec.log(pp, rr.Capsules3D(lengths=[L], radii=[part.radius], translations=[a],
                                      quaternions=[q], colors=[color], fill_mode="solid"),
                    static=True)
        elif kind == "EllipsoidPart" and not np.allclose(part.R, np.eye(3)):
            rec.log(pp, rr.Ellipsoids3D(half_sizes=[part.axes], centers=[part.centre - body.com],
                                        quaternions=[_xyzw(part.R)], colors=[color],
                                        fill_mode="solid"), static=True)
        elif kind in ("EllipsoidPart", "SpherePart"):
            hs = part.axes if kind == "EllipsoidPart" else np.full(3, part.radius)
            pos, nrm, cols, tri = ellipsoid_mesh(hs, part.centre - body.com, color)
            rec.log(pp, rr.Mesh3D(vertex_positions=pos, vertex_normals=nrm, vertex_colors=cols,
                                  triangle_indices=tri), static=True)
        else:               # a torus, or any part with features: the hull of support points
            pos, nrm, tri = _support_mesh(part, body.com)
            rec.log(pp, rr.Mesh3D(vertex_positions=pos, vertex_normals=nrm,
                                  vertex_colors=np.tile(np.asarray(color, np.uint8),
                                                        (len(pos), 1)),
                                  triangle_indices=tri), static=True)
    L = _reach(body)
    rec.log(f"{path}/axes", rr.Arrows3D(origins=np.zeros((3, 3)), vectors=np.eye(3) * 0.3 * L,
                                        radii=[0.01 * L] * 3, colors=[(220, 40, 40), (40, 180, 40),
                                                                      (40, 80, 230)],
                                        labels=["b1", "b2", "b3"]), static=True)


def _support_mesh(part, com, n=642):
    """(vertices (n, 3) m, normals (n, 3), triangles (m, 3)) of a part drawn as the convex
    hull of its features' support points over ``n`` directions (a Fibonacci sphere), body
    frame relative to the mass centre ``com``."""
    from scipy.spatial import ConvexHull
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    ph = np.pi * (1.0 + 5.0 ** 0.5) * k
    d = np.column_stack([np.sqrt(1.0 - z * z) * np.cos(ph), np.sqrt(1.0 - z * z) * np.sin(ph), z])
    pts, nrm = [], []
    for f in part.features():
        for u in d:
            try:
                p, _ = f.support(-u)            # the point furthest along u
            except Exception:                   # noqa: BLE001 (a degenerate direction)
                continue
            pts.append(p - com)
            nrm.append(u)
    pts, nrm = np.array(pts), np.array(nrm)
    hull = ConvexHull(pts)
    return pts.astype(np.float32), nrm.astype(np.float32), hull.simplices.astype(np.uint32)


def _tcol(ts):
    import rerun as rr
    return [rr.TimeColumn(TIMELINE, duration=np.asarray(ts, float))]


def log_contact_result(rec, res, root: str = "", rate: float = 240.0) -> dict:
    """Log ``res`` into an open stream under ``root``; returns the samples (:func:`sample`)."""
    import rerun as rr
    from ..recording import _nice_step, draw_plane
    from ..recording import sample_times
    from .world import BODY_STATES
    from ..rotation import quat_to_C
    sc = res.scene
    ts = sample_times(res.t_final, rate)
    S = sample(res, ts)
    w = f"{root}/world"
    esc = rr.escape_entity_path_part
    rec.log(w, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    L = max([_reach(b) for b in sc.bodies] or [1.0])
    # bodies ---------------------------------------------------------------
    centres = []
    for b, body in enumerate(sc.bodies):
        bp = f"{w}/body/{esc(body.name)}"
        _draw_body(rec, bp, body, _COLORS[b % len(_COLORS)])
        o = BODY_STATES * b
        x = S["y"][:, o:o + 3]
        q = np.array([_xyzw(_P @ quat_to_C(qq)) for qq in S["y"][:, o + 3:o + 7]])
        centres.append(x)
        rec.send_columns(bp, indexes=_tcol(ts), columns=rr.Transform3D.columns(
            translation=to_rr(x).astype(np.float32), quaternion=q.astype(np.float32)))
    # planes: squares about where the bodies go ----------------------------
    pts = np.concatenate([c.reshape(-1, 3) for c in centres]) if centres else np.zeros((1, 3))
    lo, hi = pts.min(0), pts.max(0)
    mid = 0.5 * (lo + hi)
    half = 0.5 * float(np.max(hi - lo)) + 2.0 * L
    for pl in sc.planes:
        c = mid - pl.normal * pl.gap(mid)       # the bodies' centre projected onto the plane
        draw_plane(rec, f"{w}/plane/{esc(pl.name)}", to_rr(c), to_rr(pl.normal), (half, half),
                   _nice_step(half / 3.0), 0.005 * half)
    # contacts: drawn only while closed ------------------------------------
    # per body: its largest normal force (at least its weight) is ARROW_REACH x its reach
    # long, so the arrow from a contact point pokes out of the body it pushes
    gn = float(np.linalg.norm(sc.gravity))
    fsb = []
    for b, body in enumerate(sc.bodies):
        ks = [p.index for p in sc.pairs if p.body == b]
        tm = max([body.mass * gn] + [float(np.max(S["tau"][:, k, 0])) for k in ks if S["tau"].size])
        fsb.append(ARROW_REACH * _reach(body) / tm if tm > 0 else 0.0)
    fs = min(fsb) if fsb else 0.0
    for k, pair in enumerate(sc.pairs):
        fs_k = fsb[pair.body]
        cp = f"{w}/contact/{esc(pair.name)}"
        on = S["closed"][:, k]
        lengths = on.astype(int)
        P = to_rr(S["P"][on, k])
        t_ = S["tau"][on, k]
        B = pair.plane.B
        Fn = to_rr(np.outer(t_[:, 0], B[:, 0]))
        Ft = to_rr(np.outer(t_[:, 1], B[:, 1]) + np.outer(t_[:, 2], B[:, 2]))
        rec.log(cp, rr.Points3D.from_fields(radii=[0.04 * L], colors=[POINT_COLOR]), static=True)
        rec.send_columns(cp, indexes=_tcol(ts), columns=rr.Points3D.columns(
            positions=P.astype(np.float32)).partition(lengths))
        for sub, F, col in (("normal_force", Fn, NORMAL_COLOR), ("friction", Ft, FRICTION_COLOR)):
            rec.log(f"{cp}/{sub}", rr.Arrows3D.from_fields(colors=[col], radii=[0.015 * L]),
                    static=True)
            rec.send_columns(f"{cp}/{sub}", indexes=_tcol(ts), columns=rr.Arrows3D.columns(
                origins=P.astype(np.float32), vectors=(F * fs_k).astype(np.float32)
            ).partition(lengths))
    # impacts: short-lived impulse arrows ---------------------------------
    imps = [e for e in res.events if e.kind in ("impact", "touch-down", "tangential impact")
            and e.info.get("impulse")]
    pmax = max([float(np.linalg.norm(e.info["impulse"])) for e in imps] or [0.0])
    ps = ARROW_REACH * L / pmax if pmax > 0 else 0.0
    names = {p.name: p for p in sc.pairs}
    bpairs = {p.name: p for p in getattr(sc, "body_pairs", ())}
    for e in imps:
        imp = np.asarray(e.info["impulse"], float)
        try:
            y = res.sol(e.t)
        except ValueError:
            continue
        if e.contact in names:
            pair = names[e.contact]
            from .system import BodyKin, ContactKin
            origin = ContactKin(pair, BodyKin(sc, pair.body, y)).P
            vec = pair.plane.B @ imp
        elif e.contact in bpairs:
            from .bodycontact import bb_kin
            bpp = bpairs[e.contact]
            _, n, rA, _ = bb_kin(sc, bpp, y)
            origin = y[BODY_STATES * bpp.a:BODY_STATES * bpp.a + 3] + rA
            # (normal, t1, t2) on the pair's basis at the impact (island.bb_row's): the
            # friction impulse of a frictional pair too, not its normal part only
            t1, t2 = tangent_basis(n)
            vec = imp[0] * n + imp[1] * t1 + imp[2] * t2
        else:
            continue
        ip = f"{w}/impulse/{esc(e.contact)}"
        rec.set_time(TIMELINE, duration=e.t)
        rec.log(ip, rr.Arrows3D(origins=[to_rr(origin)], vectors=[to_rr(vec) * ps],
                                colors=[IMPULSE_COLOR], radii=[0.03 * L]))
        rec.set_time(TIMELINE, duration=e.t + IMPULSE_SHOW)
        rec.log(ip, rr.Arrows3D(origins=np.zeros((0, 3)), vectors=np.zeros((0, 3))))
    rec.reset_time()
    # plots ---------------------------------------------------------------
    pl = f"{root}/plots"
    for k, pair in enumerate(sc.pairs):
        for sub, vals, unit in (("gap_m", S["gap"][:, k], "m"), ("tau1_N", S["tau"][:, k, 0], "N")):
            path = f"{pl}/{sub}/{esc(pair.name)}"
            rec.log(path, rr.SeriesLines(names=[f"{pair.name}, {unit}"]), static=True)
            rec.send_columns(path, indexes=_tcol(ts), columns=rr.Scalars.columns(scalars=vals))
    from .engine import energy
    E = np.array([energy(sc, y) for y in S["y"]])
    for sub, vals in (("total", E), ("total_plus_dissipated", E + S["y"][:, -1])):
        rec.log(f"{pl}/energy_J/{sub}", rr.SeriesLines(names=[sub]), static=True)
        rec.send_columns(f"{pl}/energy_J/{sub}", indexes=_tcol(ts),
                         columns=rr.Scalars.columns(scalars=vals))
    # events, info --------------------------------------------------------
    if res.events:
        rec.send_columns(f"{root}/events", indexes=_tcol([e.t for e in res.events]),
                         columns=rr.TextLog.columns(
                             text=[_event_text(e) for e in res.events],
                             level=["WARN" if e.kind == "impact" else "INFO" for e in res.events]))
    lines = [f"# {sc.name}", "", f"status: **{res.status}** {res.message}", "",
             f"t_final {res.t_final:g} s sampled at {rate:g} Hz ({ts.size} samples); "
             f"nfev {res.nfev:,}, steps {res.steps:,}, events {res.n_events}, wall "
             f"{res.wall_s:.3f} s; E + E_diss drift {res.energy_drift:.2e}", "",
             "World (X, Y, Z) = (n2, n3, n1), Z up.  Closed contacts: point red, normal force "
             "cyan, friction orange-red; open contacts are not drawn.  Impulses magenta, shown "
             f"{IMPULSE_SHOW:g} s from the impact.", "",
             "force arrows, m/N: " + ", ".join(f"{b.name} {f:.4g}" for b, f in zip(sc.bodies, fsb))
             + f"; impulse arrows {ps:.4g} m/(N s)"]
    rec.log(f"{root}/info", rr.TextDocument("\n".join(lines), media_type="text/markdown"),
            static=True)
    S["t"] = ts
    S["eye"], S["target"] = _eye(to_rr(mid), half, [to_rr(p.normal) for p in sc.planes])
    return S


def _event_text(e) -> str:
    s = f"t = {e.t:.9f} s  {e.kind}  {e.contact} (body {e.body}, surface {e.surface})"
    if "impulse" in e.info:
        s += f"  impulse {np.round(np.asarray(e.info['impulse'], float), 9).tolist()} N s"
    return s


def _eye(target, half, normals=()):
    """Eye and target: the paper recorder's fixed direction, mirrored in every plane the
    eye would be behind (a wall between the eye and the bodies would hide them)."""
    from ..recording import EYE_AZIMUTH_DEG, EYE_ELEVATION_DEG, VIEWER_FOV_Y_DEG
    az, el = np.radians(EYE_AZIMUTH_DEG), np.radians(EYE_ELEVATION_DEG)
    u = np.array([-np.sin(az) * np.cos(el), -np.cos(az) * np.cos(el), np.sin(el)])
    for n in normals:
        if u @ n < 0.0:
            u = u - 2.0 * (u @ n) * n
    dist = 0.8 * half / math.tan(math.radians(VIEWER_FOV_Y_DEG) / 2.0)
    return target + dist * u, target


def _blueprint(roots, names, samples):
    import rerun.blueprint as rrb
    views = []
    for r, nm, S in zip(roots, names, samples):
        eye = rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=S["eye"].tolist(),
                                look_target=S["target"].tolist(), eye_up=[0.0, 0.0, 1.0])
        views.append(rrb.Spatial3DView(origin=f"{r}/world", name=f"3-D {nm}", eye_controls=eye,
                                       line_grid=rrb.LineGrid3D(visible=False)))
    left = views[0] if len(views) == 1 else rrb.Vertical(*views)

    def ts(sub, title):
        return rrb.TimeSeriesView(origin="/", name=title,
                                  contents=[f"{r}/plots/{sub}/**" for r in roots])
    right = rrb.Vertical(ts("gap_m", "gap, m"), ts("tau1_N", "tau1, N"),
                         ts("energy_J", "energy, J"),
                         rrb.TextLogView(origin="/", name="events",
                                         contents=[f"{r}/events" for r in roots]))
    return rrb.Blueprint(rrb.Horizontal(left, right, column_shares=[3, 2]), collapse_panels=True)


#: samples per second of a recording at most (the viewer's frames; 1e7 ran for minutes)
MAX_RATE = 1e4


def record_contact_results(results, path, rate: float = 240.0, *, blueprint: bool = True):
    """Record ``{label: ContactResult}`` into one ``.rrd``, each under ``/law/<label>``."""
    import rerun as rr
    from ..recording import entity_root
    if not isinstance(results, dict) or not results:
        raise ParameterError("results", type(results).__name__,
                             "must be a non-empty dict {label: ContactResult}")
    rate = check_positive("rate", rate)
    if rate > MAX_RATE:
        raise ParameterError("rate", rate, f"must be <= {MAX_RATE:g} samples per second")
    from ..io import check_output_file
    check_output_file(path, "path", suffix=".rrd")
    single = list(results) == [""]
    names = list(results)
    roots = [""] if single else [entity_root(n) for n in names]
    first = next(iter(results.values()))
    with atomic_path(path) as tmp:
        rec = rr.RecordingStream("multifric", recording_id=uuid.uuid4())
        rec.save(tmp)
        rec.send_recording_name(first.scene.name if single else
                                f"{first.scene.name}: " + " vs ".join(names))
        try:
            samples = [log_contact_result(rec, results[n], r, rate) for n, r in zip(names, roots)]
            if blueprint:
                rec.send_blueprint(_blueprint(roots, [first.scene.name] if single else names,
                                              samples), make_active=True, make_default=True)
            rec.flush()
        finally:
            rec.disconnect()
    return os.fspath(path)


def record_contact(res, path, rate: float = 240.0, *, blueprint: bool = True):
    """Record one :class:`ContactResult` into ``path`` (``.rrd``), entities at the root."""
    return record_contact_results({"": res}, path, rate, blueprint=blueprint)
