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
    ROOT/world/ground                   the plane's pose (static); below it ``surface``, a
                                        solid thin box sized to the motion, and ``grid``,
                                        lines on it (:func:`draw_plane`)
    ROOT/world/body<i>                  Transform3D: translation (X, Y, Z) of B0, m;
                                        quaternion (x, y, z, w) of the body frame
    ROOT/world/body<i>/surface          drawn by ``Body.draw`` (static, body frame):
                                          a solid chequered mesh (spin shows)
    ROOT/world/body<i>/marker             a dot off every axis
    ROOT/world/body<i>/axes               body axes b1 b2 b3 (red, green, blue)
    ROOT/world/contact<k>               Points3D: the contact point on the plane
    ROOT/world/contact<k>/trace         Points3D, one per sample; shown from t = 0
                                        to the time cursor (blueprint), i.e. the trace
    ROOT/world/contact<k>/normal_force  Arrows3D, tau1 n1 scaled by ``force_scale``
    ROOT/world/contact<k>/friction      Arrows3D, tau2 n2 + tau3 n3 scaled by
                                        ``force_scale / mu_k`` (mu_k finite, else
                                        ``force_scale``), shortened if needed so that
                                        the largest is at most L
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
``force_scale = L / max(M g, max tau1)`` m/N: the largest normal force of
the run (at least the weight) is an arrow of length L, so arrows stay
inside the framed view.

The stored blueprint (:func:`make_blueprint`) is made the active one and
opens the 3-D view framed by :func:`frame_scene`: from a fixed direction
(azimuth 30 deg, elevation 30 deg), at a distance set by the bodies' size
and the ground their mass centres cover, with rerun's own infinite grid off
(the plane carries its grid).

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
    "Frame",
    "frame_scene",
    "draw_plane",
    "draw_shape",
    "ellipsoid_mesh",
    "entity_root",
    "RERUN_VERSION",
]

#: The timeline every temporal entity is logged on (a duration, seconds).
TIMELINE = "sim_time"

#: rerun world <- ground frame: ``(X, Y, Z) = (n2, n3, n1)`` (Z up, right-handed).
WORLD_FROM_GROUND = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])

#: The rerun-sdk version this module is written and tested against.
RERUN_VERSION = "0.41.0"

#: Body colours (RGB), by body index; the chequer's dark cells are 0.55 x these.
BODY_COLORS = [(214, 160, 60), (90, 150, 220), (120, 190, 110), (200, 100, 160)]
_BODY_COLORS = BODY_COLORS
#: Colours of the other drawn things (RGB): each hue apart from the first body's orange.
CONTACT_COLOR = (230, 30, 30)
TRACE_COLOR = (200, 60, 220)
NORMAL_FORCE_COLOR = (60, 120, 235)
FRICTION_COLOR = (235, 50, 50)
SLIP_COLOR = (40, 200, 210)
GROUND_COLOR = (150, 150, 150)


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


def ellipsoid_mesh(half_sizes, center=(0.0, 0.0, 0.0), color=(214, 160, 60), n_lat=24,
                   n_lon=48, bands=4, sectors=8, dark=0.55):
    """A triangle mesh of an ellipsoid, chequered so that its rotation shows.

    The surface ``center + half_sizes * d`` with ``d = (cos th, sin th cos ph,
    sin th sin ph)``: polar angle ``th`` from the b1 axis, azimuth ``ph``
    about it.  ``bands`` x ``sectors`` cells (a beach ball) alternate between
    ``color`` and ``dark * color``; each cell has its own vertices, so the
    colour boundary is sharp.  Winding is counter-clockwise seen from outside.

    Parameters
    ----------
    half_sizes : array_like (3,)
        Half sizes along b1, b2, b3, m.
    center : array_like (3,)
        Centre of the ellipsoid relative to the entity origin, m.
    color : tuple of 3 ints
        RGB of the light cells, 0-255.
    n_lat, n_lon : int
        Cells in polar angle and azimuth (multiples of ``bands``, ``sectors``).

    Returns
    -------
    positions : ndarray (4 n_lat n_lon, 3), float32
    normals : ndarray (same), float32
        Unit outward normals (gradient of the ellipsoid's implicit function).
    colors : ndarray (4 n_lat n_lon, 3), uint8
    triangles : ndarray (2 n_lat n_lon, 3), uint32
    """
    hs = np.asarray(half_sizes, float)
    c = np.asarray(center, float)
    th = np.linspace(0.0, np.pi, n_lat + 1)
    ph = np.linspace(0.0, 2.0 * np.pi, n_lon + 1)
    i, j = np.meshgrid(np.arange(n_lat), np.arange(n_lon), indexing="ij")
    i, j = i.ravel(), j.ravel()
    # corners of each cell in CCW order seen from outside: (i,j) (i+1,j) (i+1,j+1) (i,j+1)
    ti = np.stack([th[i], th[i + 1], th[i + 1], th[i]], 1)
    pj = np.stack([ph[j], ph[j], ph[j + 1], ph[j + 1]], 1)
    d = np.stack([np.cos(ti), np.sin(ti) * np.cos(pj), np.sin(ti) * np.sin(pj)], -1)
    pos = (c + hs * d).reshape(-1, 3)
    nrm = (d / hs).reshape(-1, 3)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    light = ((i * bands // n_lat) + (j * sectors // n_lon)) % 2 == 0
    base = np.asarray(color, float)
    cell = np.where(light[:, None], base, dark * base)
    cols = np.repeat(np.round(cell).astype(np.uint8), 4, axis=0)
    k = 4 * np.arange(i.size)
    tri = np.concatenate([np.stack([k, k + 1, k + 2], 1), np.stack([k, k + 2, k + 3], 1)])
    return (pos.astype(np.float32), nrm.astype(np.float32), cols, tri.astype(np.uint32))


def draw_shape(body, rec, entity: str, color=(214, 160, 60)) -> list:
    """Default :meth:`Body.draw <multifric.bodies.base.Body.draw>`: the surface of ``body.shape()``.

    Logs (static, body frame, origin at the mass centre B0):
    ``entity/surface`` a solid, shaded ellipsoid mesh with
    ``shape()["half_sizes"]`` centred at ``shape()["center"]`` (S0 relative
    to B0, m), chequered in ``color`` and a darker shade of it (4 bands about
    b1 x 8 sectors, :func:`ellipsoid_mesh`), so spin and rolling show on a
    symmetric body; ``entity/marker`` a black dot on the surface off every
    axis (it tells apart poses the chequer repeats); ``entity/axes`` the body
    axes b1, b2, b3 as red, green, blue arrows.

    Returns
    -------
    list of str
        The entity paths logged.
    """
    import rerun as rr
    sh = body.shape()
    hs = np.asarray(sh["half_sizes"], float)
    c = np.asarray(sh["center"], float)
    pos, nrm, cols, tri = ellipsoid_mesh(hs, c, color)
    rec.log(f"{entity}/surface", rr.Mesh3D(vertex_positions=pos, vertex_normals=nrm,
                                           vertex_colors=cols, triangle_indices=tri), static=True)
    d = np.ones(3) / np.sqrt(3.0)
    dot = c + d / np.sqrt(np.sum((d / hs) ** 2))
    rec.log(f"{entity}/marker", rr.Points3D([dot], radii=[0.08 * hs.min() + 0.02 * hs.max()],
                                            colors=[(20, 20, 20)]), static=True)
    rec.log(f"{entity}/axes", rr.Arrows3D(
        origins=np.zeros((3, 3)), vectors=np.diag(1.3 * (np.abs(c) + hs)),
        radii=[0.01 * hs.max()] * 3,
        colors=[(220, 40, 40), (40, 180, 40), (40, 80, 230)], labels=["b1", "b2", "b3"]),
        static=True)
    return [f"{entity}/surface", f"{entity}/marker", f"{entity}/axes"]


# ---------------------------------------------------------------------------
#: Vertical field of view of rerun 0.41's 3-D view camera, deg (its default eye).
VIEWER_FOV_Y_DEG = 55.0

#: Direction from the look target to the eye, world frame: azimuth 30 deg off -Y
#: towards -X, elevation 30 deg.  Every scene is looked at from here.
EYE_AZIMUTH_DEG, EYE_ELEVATION_DEG = 30.0, 30.0


@dataclass
class Frame:
    """Where the 3-D view looks, and the ground it draws (world frame, m).

    Attributes
    ----------
    target : ndarray (3,)
        Look target: the centre of the box the mass centres cover, at their
        mean height.
    radius : float
        Half size of what is framed, m: ``1.05 L`` plus half the diagonal of
        the box the mass centres cover, ``L`` the farthest any body's surface
        reaches from its mass centre (a spinning body sweeps a disc of radius
        L; its contact point stays inside it).
    eye : ndarray (3,)
        Eye position, ``target + D u`` with ``D = radius / tan(fov_y / 2)``
        and ``u`` the fixed viewing direction.
    ground_centre, ground_half : ndarray (2,)
        The drawn plane's centre and half extents in (X, Y): the box of the
        mass centres and contact points plus ``1.5 L`` on every side.
    grid_step : float
        Spacing of the lines drawn on the plane, m (1, 2 or 5 x 10^k).
    L : float
        Largest body half size, m.
    """

    target: np.ndarray
    radius: float
    eye: np.ndarray
    ground_centre: np.ndarray
    ground_half: np.ndarray
    grid_step: float
    L: float


def _nice_step(x):
    """The largest of 1, 2, 5 x 10^k not above ``x`` (> 0)."""
    e = 10.0 ** math.floor(math.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * e <= x:
            return m * e
    return e


def frame_scene(samples: Samples, bodies) -> Frame:
    """Frame the 3-D view on the bodies and the ground they cover.

    Parameters
    ----------
    samples : Samples
        The recorded samples (mass centres and contact points over the run).
    bodies : sequence of Body
        Their ``support_extent()`` (largest half size) sets the body scale L.

    Returns
    -------
    Frame
    """
    # L: the farthest a body's surface reaches from its mass centre
    L = max([b.support_extent() + float(np.linalg.norm(b.shape()["center"])) for b in bodies]
            or [1.0])

    def box(p):
        p = p.reshape(-1, 2)
        p = p[np.all(np.isfinite(p), axis=1)]
        return (p.min(axis=0), p.max(axis=0)) if p.size else (np.zeros(2), np.zeros(2))
    # what the bodies cover: discs of radius L about the mass-centre path (the contact
    # points lie inside them); the plane also spans every contact point
    clo, chi = box(samples.pos[:, :, :2])
    xlo, xhi = box(samples.x_contact[:, :, :2])
    lo, hi = np.minimum(clo, xlo), np.maximum(chi, xhi)
    centre = 0.5 * (clo + chi)
    radius = 1.05 * L + 0.5 * float(np.hypot(*(chi - clo)))
    z = samples.pos[:, :, 2]
    zt = float(np.mean(z[np.isfinite(z)])) if np.isfinite(z).any() else 0.0
    target = np.array([centre[0], centre[1], zt])
    az, el = np.radians(EYE_AZIMUTH_DEG), np.radians(EYE_ELEVATION_DEG)
    u = np.array([-np.sin(az) * np.cos(el), -np.cos(az) * np.cos(el), np.sin(el)])
    dist = radius / math.tan(math.radians(VIEWER_FOV_Y_DEG) / 2.0)
    gc = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo) + 1.5 * L
    return Frame(target=target, radius=radius, eye=target + dist * u, ground_centre=gc,
                 ground_half=half, grid_step=_nice_step(max(half) / 3.0), L=L)


def draw_plane(rec, entity, centre, normal, half, step, thick, color=(150, 150, 150)):
    """A solid plane (a thin box) with lines every ``step`` on its top face.

    Parameters
    ----------
    centre : array_like (3,)
        A point of the plane (the box's top face lies in the plane), m, world.
    normal : array_like (3,)
        The plane's outward normal, world (need not be vertical).
    half : array_like (2,)
        Half extents along the plane's two in-plane axes, m.
    step : float
        Grid spacing, m.
    thick : float
        Half thickness of the box, m.
    """
    import rerun as rr
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    # the rotation taking world Z to n (about Z x n), as a quaternion (x, y, z, w)
    z = np.array([0.0, 0.0, 1.0])
    ax = np.cross(z, n)
    s, cth = np.linalg.norm(ax), float(n @ z)
    if s < 1e-12:
        q = np.array([0.0, 0.0, 0.0, 1.0]) if cth > 0 else np.array([1.0, 0.0, 0.0, 0.0])
    else:
        ang = math.atan2(s, cth)
        q = np.concatenate([ax / s * math.sin(ang / 2), [math.cos(ang / 2)]])
    rec.log(entity, rr.Transform3D(translation=np.asarray(centre, float), quaternion=q),
            static=True)
    hx, hy = float(half[0]), float(half[1])
    rec.log(f"{entity}/surface", rr.Boxes3D(
        half_sizes=[[hx, hy, thick]], centers=[[0.0, 0.0, -thick]], colors=[color],
        fill_mode="solid"), static=True)
    xs = np.arange(math.ceil(-hx / step), math.floor(hx / step) + 1) * step
    ys = np.arange(math.ceil(-hy / step), math.floor(hy / step) + 1) * step
    lift = 0.4 * thick
    lines = [[[x, -hy, lift], [x, hy, lift]] for x in xs] + \
            [[[-hx, y, lift], [hx, y, lift]] for y in ys]
    rec.log(f"{entity}/grid", rr.LineStrips3D(np.asarray(lines, np.float32),
                                              radii=rr.Radius.ui_points(1.0),
                                              colors=[(95, 95, 95)]), static=True)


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


def _arrows(rec, path, ts, origins, vectors, color, radius=None):
    import rerun as rr
    rec.log(path, rr.Arrows3D.from_fields(colors=[color],
                                          radii=None if radius is None else [radius]),
            static=True)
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
    fr = frame_scene(S, system.bodies)
    thick = 0.005 * fr.L
    draw_plane(rec, f"{w}/ground", [fr.ground_centre[0], fr.ground_centre[1], 0.0],
               [0.0, 0.0, 1.0], fr.ground_half, fr.grid_step, thick, GROUND_COLOR)

    # contacts --------------------------------------------------------------
    scales = []
    for k, i in enumerate(system.contact_body):
        body, law = system.bodies[i], system.laws[k]
        L = body.support_extent()
        cp = f"{w}/contact{k}"
        xc = S.x_contact[:, k]
        rec.log(cp, rr.Points3D.from_fields(radii=[0.05 * L], colors=[CONTACT_COLOR]),
                static=True)
        rec.send_columns(cp, indexes=_time(ts), columns=rr.Points3D.columns(
            positions=xc.astype(np.float32)))
        # the trace: 1.5 screen points wide at any zoom
        rec.log(f"{cp}/trace", rr.Points3D.from_fields(radii=rr.Radius.ui_points(1.5),
                                                       colors=[TRACE_COLOR]), static=True)
        rec.send_columns(f"{cp}/trace", indexes=_time(ts), columns=rr.Points3D.columns(
            positions=xc.astype(np.float32)))
        tau = np.nan_to_num(S.tau[:, k])
        # the largest normal force of the run (at least the weight) is an arrow of length L
        tmax = max(body.mass * system.g, float(np.max(np.abs(tau[:, 0]))) if ts.size else 0.0)
        f_scale = L / tmax if tmax > 0 else 0.0
        mu = law.mu_k if (math.isfinite(law.mu_k) and law.mu_k > 0) else 1.0
        ftmax = float(np.max(np.hypot(tau[:, 1], tau[:, 2]))) if ts.size else 0.0
        # friction: a full kinetic cone (mu_k tau1) reads as long as tau1, but never beyond L
        ft_scale = f_scale / mu
        if ftmax * ft_scale > L:
            ft_scale = L / ftmax
        normal = np.zeros((ts.size, 3))
        normal[:, 2] = tau[:, 0] * f_scale
        fric = np.zeros((ts.size, 3))
        fric[:, 0] = tau[:, 1] * ft_scale
        fric[:, 1] = tau[:, 2] * ft_scale
        vmax = float(np.max(np.linalg.norm(S.v_slip[:, k], axis=1))) if ts.size else 0.0
        v_scale = L / vmax if vmax > 0 else 0.0
        r_arrow = 0.02 * L
        _arrows(rec, f"{cp}/normal_force", ts, xc, normal, NORMAL_FORCE_COLOR, r_arrow)
        _arrows(rec, f"{cp}/friction", ts, xc, fric, FRICTION_COLOR, r_arrow)
        _arrows(rec, f"{cp}/slip_velocity", ts, xc, S.v_slip[:, k] * v_scale, SLIP_COLOR,
                r_arrow)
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
             "",
             "Contact point red, its trace magenta; normal force blue, friction red, slip "
             "velocity cyan (arrows from the contact point).  The largest normal force of the "
             "run (at least the weight) is drawn as long as the body's largest half size L; "
             "friction so that a full kinetic cone mu_k tau1 is as long as tau1 (shorter if "
             "that would exceed L); the largest slip velocity is L long.", ""]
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


def make_blueprint(roots=("",), nc: int = 1, names=None, frames=None):
    """The default layout: 3-D view(s) beside the time-series plots.

    One 3-D view per root, all shown at once (one above the other up to three, in
    a grid of two columns beyond), so every one is painted and can be pictured.

    Parameters
    ----------
    roots : sequence of str
        Entity prefixes of the results in the file.
    nc : int
        Contacts per result (one trace override each).
    names : sequence of str, optional
        View titles, one per root.
    frames : sequence of Frame, optional
        One per root (:func:`frame_scene`): each 3-D view opens with its eye
        at ``Frame.eye`` looking at ``Frame.target`` (orbit camera, Z up).
        Without, rerun frames the whole scene itself.

    Returns
    -------
    rerun.blueprint.Blueprint
    """
    import rerun.blueprint as rrb
    names = list(names) if names is not None else [r.rsplit("/", 1)[-1] or "3-D" for r in roots]
    frames = list(frames) if frames is not None else [None] * len(roots)
    trail = rrb.VisibleTimeRanges(rrb.VisibleTimeRange(
        TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
        end=rrb.TimeRangeBoundary.cursor_relative()))
    views3d = []
    for r, nm, fr in zip(roots, names, frames):
        ov = {f"{r}/world/contact{k}/trace": trail for k in range(nc)}
        eye = None if fr is None else rrb.EyeControls3D(
            kind=rrb.Eye3DKind.Orbital, position=fr.eye.tolist(),
            look_target=fr.target.tolist(), eye_up=[0.0, 0.0, 1.0])
        views3d.append(rrb.Spatial3DView(origin=f"{r}/world", name=f"3-D {nm}".strip(),
                                         overrides=ov, eye_controls=eye,
                                         line_grid=rrb.LineGrid3D(visible=False)))
    # Every 3-D view on screen at once: one, a column of up to three, a two-column grid
    # beyond.  Not rrb.Tabs: the viewer paints only the active tab, so a view in any
    # other tab has no picture (a screenshot of it fails, "View ... not found"; the
    # sphere's four runs of `reproduce --out` were written so) and the whole-viewer
    # picture showed one run of several.
    left = views3d[0] if len(views3d) == 1 else (
        rrb.Vertical(*views3d) if len(views3d) <= 3 else rrb.Grid(*views3d, grid_columns=2))
    plots = rrb.Grid(*_plot_views(roots, 1, nc), grid_columns=2)
    logs = rrb.TextLogView(origin="/", name="events",
                           contents=[f"{r}/events" for r in roots])
    right = rrb.Vertical(plots, logs, row_shares=[4, 1])
    return rrb.Blueprint(rrb.Horizontal(left, right, column_shares=[3, 2]), collapse_panels=True)


def _open(path, name):
    import rerun as rr
    rec = rr.RecordingStream("multifric", recording_id=uuid.uuid4())
    rec.save(path)
    rec.send_recording_name(name)
    return rec


def _send_blueprint(rec, blueprint):
    """Store ``blueprint`` as the recording's active and default layout.

    Active, not only default: every multifric file has the application id
    ``multifric``, and rerun keeps one active blueprint per application, so a
    default-only blueprint would leave a second file shown with the first
    file's views and camera.
    """
    if blueprint is not None:
        rec.send_blueprint(blueprint, make_active=True, make_default=True)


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
    first = next(iter(results.values()))
    title = f"{first.scene_name}: " + " vs ".join(names)
    with atomic_path(path) as tmp:
        rec = _open(tmp, title)
        try:
            frames = []
            for nm, root in zip(names, roots):
                S = log_result(rec, results[nm], root, rate, label=nm)
                frames.append(frame_scene(S, results[nm].system.bodies))
            if blueprint:
                _send_blueprint(rec, make_blueprint(roots, nc, names, frames))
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
    with atomic_path(path) as tmp:
        rec = _open(tmp, f"{result.scene_name} ({','.join(result.law_names)})")
        try:
            S = log_result(rec, result, "", rate)
            if blueprint:
                _send_blueprint(rec, make_blueprint(("",), result.system.nc, [result.scene_name],
                                                    [frame_scene(S, result.system.bodies)]))
            rec.flush()
        finally:
            rec.disconnect()
    return os.fspath(path)
