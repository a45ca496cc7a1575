"""Write a :class:`~multifric.result.Result` to a rerun ``.rrd`` recording.

The recorder is headless: it opens a :class:`rerun.RecordingStream` with a
file sink, never a viewer, so it works in CI.  Open the file afterwards with
``multifric view FILE`` or ``rerun FILE``.  Written against, and pinned to,
``rerun-sdk==0.41.0`` (rerun's Python API changes between minor versions).

What is recorded
----------------
Poses are sampled from the integrator's dense output (``Result.sol``) at a
fixed rate (default 240 Hz) on the timeline ``sim_time`` (a duration
timeline, seconds), ``floor(rate * t_final) + 1`` samples at ``t = i / rate``;
they are *not* taken at every right-hand-side call.  Bulk data goes through
``send_columns`` (one call per entity), static geometry through ``log``.

World frame: rerun's world is right-handed and Z-up, with
``(X, Y, Z) = (n2, n3, n1)``: the paper's vertical n1 is rerun's Z, and
the ground plane ``n1 = 0`` is ``Z = 0``.  A body's frame is its own
``(b1, b2, b3)`` (no permutation), placed at its mass centre B0.

Entity tree (``ROOT`` is ``""`` for one result, ``/law/<name>`` for each
result of :func:`record_results`)::

    ROOT/world                          ViewCoordinates RIGHT_HAND_Z_UP (static)
    ROOT/world/ground                   the plane, a thin box (static)
    ROOT/world/body<i>                  Transform3D: translation (X, Y, Z) of B0, m;
                                        quaternion (x, y, z, w) of the body frame
    ROOT/world/body<i>/surface          drawn by ``Body.draw`` (static, body frame):
    ROOT/world/body<i>/marker             spin marker (meridians + a dot)
    ROOT/world/body<i>/axes               body axes b1 b2 b3 (red, green, blue)
    ROOT/world/contact<k>               Points3D: the contact point on the plane
    ROOT/world/contact<k>/trace         Points3D, one per sample; shown from t = 0
                                        to the time cursor (blueprint), i.e. the trace
    ROOT/world/contact<k>/normal_force  Arrows3D, tau1 n1 scaled by ``force_scale``
    ROOT/world/contact<k>/friction      Arrows3D, tau2 n2 + tau3 n3 scaled by
                                        ``force_scale / mu_k`` (mu_k finite, else
                                        ``force_scale``): a full kinetic cone reads L
    ROOT/world/contact<k>/slip_velocity Arrows3D, slip velocity scaled so its largest
                                        value over the run has length L
    ROOT/plots/q1_deg/body<i>           Scalars: q1 (eq. 8, unwrapped), deg
    ROOT/plots/delta_deg/body<i>        Scalars: wobble angle delta (eq. 9), deg
    ROOT/plots/energy_J/total           Scalars: total mechanical energy, J
    ROOT/plots/energy_J/total_plus_dissipated   E + E_diss (constant if exact), J
    ROOT/plots/v_slip_mps/contact<k>    Scalars: |v_slip|, m/s
    ROOT/plots/tau1_N/contact<k>        Scalars: normal force tau1, N
    ROOT/plots/cone_usage/contact<k>    Scalars: |F_t| / (mu_s tau1), - (mu_s taken
                                        as 1 where it is infinite or 0)
    ROOT/events                         TextLog: one entry per ``Result.events`` item,
                                        at its time, text ``str(event)``
    ROOT/info                           TextDocument (static): scene, law, status,
                                        arrow scales, the frame convention

``L`` is the body's largest half size (``Body.support_extent``) and
``force_scale = L / (M g)`` m/N, so the weight would be an arrow of length L.

The file is written to a temporary name beside ``path`` and renamed when
complete (:func:`multifric.io.atomic_path`), so an interrupted run never
leaves a truncated ``.rrd`` under the requested name.

Examples
--------
>>> from multifric import scenes, simulate                      # doctest: +SKIP
>>> res = simulate(scenes.build("sphere"), 1.0, record="s.rrd")  # doctest: +SKIP
>>> record_results({"rolling": r1, "continuous": r2}, "cmp.rrd")  # doctest: +SKIP
"""

from __future__ import annotations

import math
import os
import uuid
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError, SimulationError, check_positive
from .io import atomic_path

__all__ = [
    "TIMELINE",
    "WORLD_FROM_GROUND",
    "Samples",
    "sample_result",
    "record_result",
    "record_results",
    "log_result",
    "make_blueprint",
    "draw_shape",
    "entity_root",
    "RERUN_VERSION",
]

#: The timeline every temporal entity is logged on (a duration, seconds).
TIMELINE = "sim_time"

#: rerun world <- ground frame: ``(X, Y, Z) = (n2, n3, n1)`` (Z up, right-handed).
WORLD_FROM_GROUND = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])

#: The rerun-sdk version this module is written and tested against.
RERUN_VERSION = "0.41.0"

_BODY_COLORS = [(214, 160, 60), (90, 150, 220), (120, 190, 110), (200, 100, 160)]


@dataclass
class Samples:
    """A Result resampled at a fixed rate, in rerun's world frame.

    Attributes
    ----------
    t : ndarray (n,)
        Sample times ``i / rate``, s.
    y : ndarray (n, ny)
        States from the dense output.
    pos : ndarray (n, nb, 3)
        Mass-centre positions (X, Y, Z) = (x2, x3, height), m.
    R : ndarray (n, nb, 3, 3)
        Body-to-world rotation matrices ``WORLD_FROM_GROUND @ C``.
    quat_xyzw : ndarray (n, nb, 4)
        The same rotations as quaternions, scalar last (rerun's order).
    q1_deg, delta_deg : ndarray (n, nb)
        q1 (unwrapped) and delta, degrees.
    energy, E_diss : ndarray (n,)
        Mechanical energy and energy dissipated since t = 0, J.
    x_contact : ndarray (n, nc, 3)
        Contact points in the world frame (Z = 0), m.
    tau : ndarray (n, nc, 3)
        Contact force measure numbers (tau1, tau2, tau3), N (ground frame).
    v_slip : ndarray (n, nc, 3)
        Slip velocity of the contact point, world frame, m/s.
    cone : ndarray (n, nc)
        ``|F_t| / (mu_s tau1)``.
    """

    t: np.ndarray
    y: np.ndarray
    pos: np.ndarray
    R: np.ndarray
    quat_xyzw: np.ndarray
    q1_deg: np.ndarray
    delta_deg: np.ndarray
    energy: np.ndarray
    E_diss: np.ndarray
    x_contact: np.ndarray
    tau: np.ndarray
    v_slip: np.ndarray
    cone: np.ndarray


def sample_times(t_final: float, rate: float) -> np.ndarray:
    """``i / rate`` for ``i = 0 .. floor(rate * t_final)``, s."""
    n = int(math.floor(t_final * rate + 1e-9)) + 1
    return np.arange(n) / rate


def _dense_states(result, ts):
    """States (n, ny) and phases (list of tuples) at ``ts`` from the dense output.

    Same piece selection as :meth:`Result.sol` / :meth:`Result.phases_at`,
    but vectorised: the samples inside one piece are evaluated in one call.
    """
    from .laws.base import Phase
    segs = [s for s in result.segments if s.pieces]
    ny = result.y.shape[1]
    if not segs:  # nothing integrated: the initial state only
        ph = tuple(Phase(str(p)) for p in result.phase[0])
        return np.tile(result.y[0], (ts.size, 1)), [ph] * ts.size
    t1 = np.array([s.t1 for s in segs])
    si = np.minimum(np.searchsorted(t1, ts, side="right"), len(segs) - 1)
    Y = np.empty((ts.size, ny))
    phases = [None] * ts.size
    for s in np.unique(si):
        seg = segs[s]
        m = np.nonzero(si == s)[0]
        tb = np.array([pc[1] for pc in seg.pieces])
        pi = np.minimum(np.searchsorted(tb, ts[m], side="left"), len(seg.pieces) - 1)
        for p in np.unique(pi):
            mm = m[pi == p]
            Y[mm] = np.asarray(seg.pieces[p][2](ts[mm])).reshape(ny, -1).T
        for j in m:
            phases[j] = seg.phases
    return Y, phases


def _quat_to_C_batch(q):
    """Rotation matrices (n, 3, 3) of quaternions (n, 4) ``(w, x, y, z)`` (normalised)."""
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


#: WORLD_FROM_GROUND as a quaternion (w, x, y, z): -120 deg about (1, 1, 1)/sqrt(3).
_Q_WORLD_FROM_GROUND = np.array([0.5, -0.5, -0.5, -0.5])


def _world_quat_xyzw(q):
    """Quaternions (n, 4) ``(w, x, y, z)`` of body->ground to body->world, ``(x, y, z, w)``."""
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    aw, ax, ay, az = _Q_WORLD_FROM_GROUND
    bw, bx, by, bz = q.T
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], -1)


def sample_result(result, rate: float = 240.0) -> Samples:
    """Resample ``result`` at ``rate`` Hz from its dense output.

    Parameters
    ----------
    result : Result
        Must carry its ``system`` and ``segments`` (every Result from
        :func:`multifric.simulate` does).
    rate : float
        Samples per second, Hz, > 0.

    Returns
    -------
    Samples
    """
    from .rotation import euler123_from_C
    from .system import BODY_STATES
    rate = check_positive("rate", rate)
    system = result.system
    if system is None:
        raise ParameterError("result", result, "has no system attached (was it loaded from JSON?)")
    ts = sample_times(result.t_final, rate)
    Y, phases = _dense_states(result, ts)
    n, nb, nc = ts.size, system.nb, system.nc
    P = WORLD_FROM_GROUND
    pos = np.zeros((n, nb, 3))
    C = np.empty((n, nb, 3, 3))
    quat = np.empty((n, nb, 4))
    for i in range(nb):
        o = BODY_STATES * i
        C[:, i] = _quat_to_C_batch(Y[:, o:o + 4])
        quat[:, i] = _world_quat_xyzw(Y[:, o:o + 4])
        pos[:, i, 0] = Y[:, o + 10]
        pos[:, i, 1] = Y[:, o + 11]
    R = P @ C
    first_contact = {}
    for k, i in enumerate(system.contact_body):
        first_contact.setdefault(i, k)
    xc = np.zeros((n, nc, 3))
    tau = np.full((n, nc, 3), np.nan)
    vs = np.zeros((n, nc, 3))
    energy = np.empty(n)
    q1 = np.empty((n, nb))
    for j in range(n):
        y = Y[j]
        try:
            kins, _, f = system.evaluate(y, phases[j])
        except SimulationError:
            kins, f = system.kinematics(y), np.full(3 * nc, np.nan)
        for k, i in enumerate(system.contact_body):
            kin = kins[k]
            pc = kin.C @ kin.p
            o = BODY_STATES * i
            xc[j, k, 0] = y[o + 10] + pc[1]
            xc[j, k, 1] = y[o + 11] + pc[2]
            tau[j, k] = f[3 * k:3 * k + 3]
            vs[j, k] = P @ kin.v_c
            vs[j, k, 2] = 0.0  # the normal component is zero on the constraint
        for i, k in first_contact.items():
            pos[j, i, 2] = kins[k].height
        for i in range(nb):
            q1[j, i] = euler123_from_C(C[j, i])[0]
        energy[j] = system.energy(y, kins)
    q1_deg = np.degrees(np.unwrap(q1, axis=0)) if n > 1 else np.degrees(q1)
    # q1 on the same branch as the Result's (which is unwrapped from its own t = 0)
    if result.q123_deg.size:
        shift = np.round((result.q123_deg[0, :, 0] - q1_deg[0]) / 360.0) * 360.0
        q1_deg = q1_deg + shift
    delta_deg = np.degrees(np.arccos(np.clip(C[:, :, 0, 0], -1.0, 1.0)))
    e0 = float(result.E_diss[0]) if result.E_diss.size else 0.0
    E_diss = Y[:, BODY_STATES * nb:].sum(axis=1) + e0
    cone = np.empty((n, nc))
    for k, law in enumerate(system.laws):
        mu = law.mu_s if (math.isfinite(law.mu_s) and law.mu_s > 0) else 1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            cone[:, k] = np.hypot(tau[:, k, 1], tau[:, k, 2]) / (mu * tau[:, k, 0])
    return Samples(t=ts, y=Y, pos=pos, R=R, quat_xyzw=quat, q1_deg=q1_deg,
                   delta_deg=delta_deg, energy=energy, E_diss=E_diss, x_contact=xc, tau=tau,
                   v_slip=vs, cone=cone)


def draw_shape(body, rec, entity: str, color=(214, 160, 60)) -> list:
    """Default :meth:`Body.draw <multifric.bodies.base.Body.draw>`: the surface of ``body.shape()``.

    Logs (static, body frame, origin at the mass centre B0):
    ``entity/surface`` an ellipsoid with ``shape()["half_sizes"]`` centred at
    ``shape()["center"]`` (S0 relative to B0, m); ``entity/marker`` two
    meridians (b1-b2 plane red, b1-b3 plane blue) and ``entity/marker/dot``
    a dot off every axis, so spin is visible on a symmetric body;
    ``entity/axes`` the body axes b1, b2, b3 as red, green, blue arrows.

    Returns
    -------
    list of str
        The entity paths logged.
    """
    import rerun as rr
    sh = body.shape()
    hs = np.asarray(sh["half_sizes"], float)
    c = np.asarray(sh["center"], float)
    rec.log(f"{entity}/surface", rr.Ellipsoids3D(
        half_sizes=[hs], centers=[c], colors=[(*color, 200)],
        fill_mode="TransparentFillMajorWireframe", line_radii=[0.004 * hs.max()]), static=True)
    # spin marker: two meridians (b1-b2 and b1-b3 planes) and a dot off every axis
    th = np.linspace(0.0, 2.0 * np.pi, 97)
    k = 1.01
    m12 = np.stack([hs[0] * np.cos(th), hs[1] * np.sin(th), 0 * th], -1) * k + c
    m13 = np.stack([hs[0] * np.cos(th), 0 * th, hs[2] * np.sin(th)], -1) * k + c
    d = np.ones(3) / np.sqrt(3.0)
    dot = c + d / np.sqrt(np.sum((d / hs) ** 2)) * k
    rec.log(f"{entity}/marker", rr.LineStrips3D(
        [m12, m13], colors=[(170, 30, 30), (30, 30, 170)], radii=[0.006 * hs.max()]),
        static=True)
    rec.log(f"{entity}/marker/dot", rr.Points3D([dot], radii=[0.06 * hs.max()],
                                                colors=[(20, 20, 20)]), static=True)
    rec.log(f"{entity}/axes", rr.Arrows3D(
        origins=np.zeros((3, 3)), vectors=np.diag(1.3 * (np.abs(c) + hs)),
        colors=[(220, 40, 40), (40, 180, 40), (40, 80, 230)], labels=["b1", "b2", "b3"]),
        static=True)
    return [f"{entity}/surface", f"{entity}/marker", f"{entity}/axes"]


# ---------------------------------------------------------------------------
def entity_root(name: str = None) -> str:
    """Entity-path prefix of one result: ``""``, or ``/law/<name>`` (escaped)."""
    if name is None or name == "":
        return ""
    import rerun as rr
    return "/law/" + rr.escape_entity_path_part(str(name))


def _time(ts):
    import rerun as rr
    return [rr.TimeColumn(TIMELINE, duration=np.asarray(ts, float))]


def _arrows(rec, path, ts, origins, vectors, color):
    import rerun as rr
    rec.log(path, rr.Arrows3D.from_fields(colors=[color]), static=True)
    rec.send_columns(path, indexes=_time(ts),
                     columns=rr.Arrows3D.columns(origins=origins.astype(np.float32),
                                                 vectors=vectors.astype(np.float32)))


def _scalars(rec, path, ts, values, name, color=None):
    import rerun as rr
    rec.log(path, rr.SeriesLines(names=[name], colors=None if color is None else [color]),
            static=True)
    rec.send_columns(path, indexes=_time(ts), columns=rr.Scalars.columns(scalars=values))


def log_result(rec, result, root: str = "", rate: float = 240.0, label: str = None) -> Samples:
    """Log ``result`` into an open recording stream under entity prefix ``root``.

    Parameters
    ----------
    rec : rerun.RecordingStream
    result : Result
    root : str
        Entity-path prefix (``""`` or e.g. ``"/law/rolling"``, see :func:`entity_root`).
    rate : float
        Sample rate, Hz.
    label : str, optional
        Name shown in the plot legends (default: the law names).

    Returns
    -------
    Samples
        What was logged.
    """
    import rerun as rr
    S = sample_result(result, rate)
    system = result.system
    ts = S.t
    label = label or ",".join(result.law_names)
    w = f"{root}/world"
    rec.log(w, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    # bodies -----------------------------------------------------------------
    L_body = []
    for i, body in enumerate(system.bodies):
        bp = f"{w}/body{i}"
        draw = getattr(body, "draw", None)
        col = _BODY_COLORS[i % len(_BODY_COLORS)]
        if draw is not None:
            draw(rec, bp, color=col)
        else:
            draw_shape(body, rec, bp, col)
        L_body.append(body.support_extent())
        rec.send_columns(bp, indexes=_time(ts), columns=rr.Transform3D.columns(
            translation=S.pos[:, i].astype(np.float32),
            quaternion=S.quat_xyzw[:, i].astype(np.float32)))
    # ground --------------------------------------------------------------
    xy = S.x_contact[:, :, :2].reshape(-1, 2)
    if system.nb:
        xy = np.vstack([xy, S.pos[:, :, :2].reshape(-1, 2)])
    Lmax = max(L_body) if L_body else 1.0
    lo, hi = np.nanmin(xy, axis=0), np.nanmax(xy, axis=0)
    centre = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo) + 2.0 * Lmax
    thick = 0.005 * Lmax
    rec.log(f"{w}/ground", rr.Boxes3D(
        half_sizes=[[half[0], half[1], thick]], centers=[[centre[0], centre[1], -thick]],
        colors=[(150, 150, 150, 110)], fill_mode="solid"), static=True)

    # contacts --------------------------------------------------------------
    scales = []
    for k, i in enumerate(system.contact_body):
        body, law = system.bodies[i], system.laws[k]
        L = body.support_extent()
        cp = f"{w}/contact{k}"
        xc = S.x_contact[:, k]
        rec.log(cp, rr.Points3D.from_fields(radii=[0.04 * L], colors=[(230, 40, 40)]), static=True)
        rec.send_columns(cp, indexes=_time(ts), columns=rr.Points3D.columns(
            positions=xc.astype(np.float32)))
        rec.log(f"{cp}/trace", rr.Points3D.from_fields(radii=[0.012 * L], colors=[(230, 120, 40)]),
                static=True)
        rec.send_columns(f"{cp}/trace", indexes=_time(ts), columns=rr.Points3D.columns(
            positions=xc.astype(np.float32)))
        f_scale = L / (body.mass * system.g)
        mu = law.mu_k if (math.isfinite(law.mu_k) and law.mu_k > 0) else 1.0
        ft_scale = f_scale / mu
        tau = np.nan_to_num(S.tau[:, k])
        normal = np.zeros((ts.size, 3))
        normal[:, 2] = tau[:, 0] * f_scale
        fric = np.zeros((ts.size, 3))
        fric[:, 0] = tau[:, 1] * ft_scale
        fric[:, 1] = tau[:, 2] * ft_scale
        vmax = float(np.max(np.linalg.norm(S.v_slip[:, k], axis=1))) if ts.size else 0.0
        v_scale = L / vmax if vmax > 0 else 0.0
        _arrows(rec, f"{cp}/normal_force", ts, xc, normal, (60, 120, 230))
        _arrows(rec, f"{cp}/friction", ts, xc, fric, (230, 60, 60))
        _arrows(rec, f"{cp}/slip_velocity", ts, xc, S.v_slip[:, k] * v_scale, (240, 200, 40))
        scales.append((k, f_scale, ft_scale, v_scale))

    # plots -----------------------------------------------------------------
    pl = f"{root}/plots"
    for i in range(system.nb):
        _scalars(rec, f"{pl}/q1_deg/body{i}", ts, S.q1_deg[:, i], f"q1 body{i} [{label}], deg")
        _scalars(rec, f"{pl}/delta_deg/body{i}", ts, S.delta_deg[:, i],
                 f"delta body{i} [{label}], deg")
    _scalars(rec, f"{pl}/energy_J/total", ts, S.energy, f"E [{label}], J")
    _scalars(rec, f"{pl}/energy_J/total_plus_dissipated", ts, S.energy + S.E_diss,
             f"E + E_diss [{label}], J")
    for k in range(system.nc):
        _scalars(rec, f"{pl}/v_slip_mps/contact{k}", ts,
                 np.linalg.norm(S.v_slip[:, k], axis=1), f"|v_slip| c{k} [{label}], m/s")
        _scalars(rec, f"{pl}/tau1_N/contact{k}", ts, S.tau[:, k, 0], f"tau1 c{k} [{label}], N")
        _scalars(rec, f"{pl}/cone_usage/contact{k}", ts, S.cone[:, k],
                 f"|F_t|/(mu_s tau1) c{k} [{label}]")

    # events ----------------------------------------------------------------
    if result.events:
        ev = result.events
        rec.send_columns(f"{root}/events", indexes=_time([e.t for e in ev]),
                         columns=rr.TextLog.columns(
                             text=[str(e) for e in ev],
                             level=["WARN" if e.kind == "contact_lost" else "INFO" for e in ev]))

    # info ------------------------------------------------------------------
    lines = [f"# {result.scene_name} — law {label}", "",
             f"status: **{result.status}** {result.message}", "",
             f"t_final {result.t_final:g} s, sampled at {rate:g} Hz ({ts.size} samples) on "
             f"timeline `{TIMELINE}`; method {result.method} rtol={result.rtol:g} "
             f"atol={result.atol:g}", "",
             "World frame: (X, Y, Z) = (n2, n3, n1), Z up; body axes b1 b2 b3 = red, green, blue.",
             ""]
    for k, fs, fts, vs in scales:
        lines.append(f"contact {k}: normal force {fs:.4g} m/N, friction {fts:.4g} m/N, "
                     f"slip velocity {vs:.4g} s (arrow length per unit)")
    lines += ["", f"{len(result.events)} events (see `{root}/events`)"]
    rec.log(f"{root}/info", rr.TextDocument("\n".join(lines), media_type="text/markdown"),
            static=True)
    return S


def _plot_views(roots, nb, nc):
    import rerun.blueprint as rrb

    def view(sub, name):
        return rrb.TimeSeriesView(origin="/", name=name,
                                  contents=[f"{r}/plots/{sub}/**" for r in roots])
    return [view("q1_deg", "q1, deg"), view("delta_deg", "delta, deg"),
            view("energy_J", "energy, J"), view("v_slip_mps", "|v_slip|, m/s"),
            view("tau1_N", "tau1, N"), view("cone_usage", "|F_t| / (mu_s tau1)")]


def make_blueprint(roots=("",), nc: int = 1, names=None):
    """The default layout: 3-D view(s) beside the time-series plots.

    Parameters
    ----------
    roots : sequence of str
        Entity prefixes of the results in the file.
    nc : int
        Contacts per result (one trace override each).
    names : sequence of str, optional
        View titles, one per root.

    Returns
    -------
    rerun.blueprint.Blueprint
    """
    import rerun.blueprint as rrb
    names = list(names) if names is not None else [r.rsplit("/", 1)[-1] or "3-D" for r in roots]
    trail = rrb.VisibleTimeRanges(rrb.VisibleTimeRange(
        TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
        end=rrb.TimeRangeBoundary.cursor_relative()))
    views3d = []
    for r, nm in zip(roots, names):
        ov = {f"{r}/world/contact{k}/trace": trail for k in range(nc)}
        views3d.append(rrb.Spatial3DView(origin=f"{r}/world", name=f"3-D {nm}".strip(),
                                         overrides=ov))
    left = views3d[0] if len(views3d) == 1 else (
        rrb.Vertical(*views3d) if len(views3d) <= 3 else rrb.Tabs(*views3d))
    plots = rrb.Grid(*_plot_views(roots, 1, nc), grid_columns=2)
    logs = rrb.TextLogView(origin="/", name="events",
                           contents=[f"{r}/events" for r in roots])
    right = rrb.Vertical(plots, logs, row_shares=[4, 1])
    return rrb.Blueprint(rrb.Horizontal(left, right, column_shares=[3, 2]), collapse_panels=True)


def _open(path, blueprint, name):
    import rerun as rr
    rec = rr.RecordingStream("multifric", recording_id=uuid.uuid4())
    rec.save(path, default_blueprint=blueprint)
    rec.send_recording_name(name)
    return rec


def record_results(results, path, rate: float = 240.0, *, blueprint: bool = True):
    """Record several results into one ``.rrd``, each under ``/law/<name>/...``.

    Used by ``multifric compare --rrd``: one file, one entity tree per law
    (``/law/rolling/world/...``, ``/law/continuous/plots/...``); the
    blueprint shows one 3-D view per law and overlays every law on each
    plot.

    Parameters
    ----------
    results : dict of str -> Result, or sequence of Result
        A sequence is keyed by each result's law name (suffixed ``_2``,
        ``_3``, ... on repeats).
    path : str or path
        Output file (``.rrd``); written atomically.
    rate : float
        Pose sample rate, Hz.
    blueprint : bool
        Store the default layout in the file.

    Returns
    -------
    str
        ``path``.
    """
    if not isinstance(results, dict):
        d = {}
        for r in results:
            key = ",".join(r.law_names)
            base, j = key, 2
            while key in d:
                key, j = f"{base}_{j}", j + 1
            d[key] = r
        results = d
    if not results:
        raise ParameterError("results", results, "is empty: nothing to record")
    rate = check_positive("rate", rate)
    names = list(results)
    roots = [entity_root(nm) for nm in names]
    nc = max(r.system.nc for r in results.values())
    bp = make_blueprint(roots, nc, names) if blueprint else None
    first = next(iter(results.values()))
    title = f"{first.scene_name}: " + " vs ".join(names)
    with atomic_path(path) as tmp:
        rec = _open(tmp, bp, title)
        try:
            for nm, root in zip(names, roots):
                log_result(rec, results[nm], root, rate, label=nm)
            rec.flush()
        finally:
            rec.disconnect()
    return os.fspath(path)


def record_result(result, path, rate: float = 240.0, *, blueprint: bool = True):
    """Record one result into ``path`` (``.rrd``), entities at the root.

    Parameters
    ----------
    result : Result
    path : str or path
        Output file; written to a temporary name and renamed when complete.
    rate : float
        Pose sample rate, Hz (default 240).
    blueprint : bool
        Store the default layout (3-D view beside the plots) in the file.

    Returns
    -------
    str
        ``path``.
    """
    rate = check_positive("rate", rate)
    bp = make_blueprint(("",), result.system.nc,
                        [result.scene_name]) if blueprint else None
    with atomic_path(path) as tmp:
        rec = _open(tmp, bp, f"{result.scene_name} ({','.join(result.law_names)})")
        try:
            log_result(rec, result, "", rate)
            rec.flush()
        finally:
            rec.disconnect()
    return os.fspath(path)
