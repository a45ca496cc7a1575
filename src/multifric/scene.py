"""Compose bodies, their contacts with the ground plane, laws and initial states."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from .bodies.base import Body
from .errors import ParameterError, check_finite, check_positive
from .kinematics import contact_kinematics, rolling_velocity
from .laws.base import FrictionLaw
from .rotation import quat_from_euler123, quat_to_C

__all__ = ["Scene", "Placement"]


@dataclass
class Placement:
    """One body on the plane: its law and initial state (all SI units)."""

    body: Body
    law: FrictionLaw
    quaternion: np.ndarray      # (w, x, y, z)
    omega: np.ndarray           # u1..u3, rad/s, body frame
    velocity: np.ndarray        # u4..u6, m/s, ground frame (n1 up)
    position: np.ndarray        # x2, x3 of the mass centre, m
    velocity_given: tuple = (True, True, True)
    name: str = ""


@dataclass
class Scene:
    """A ground plane (normal n1, gravity -g n1) and the bodies resting on it.

    Parameters
    ----------
    g : float
        Gravitational acceleration, m/s^2, > 0.
    name : str
        Used in summaries and recordings.

    planes : sequence, optional
        Route to the general contact engine (issue 9, "model only what a scene
        needs"): ``mf.Scene(planes=[...], gravity=..., name=...)`` returns a
        :class:`multifric.contact.ContactScene` with those planes (each a
        ``mf.bodies.Plane`` or ``(name, point, normal)``), for scenes the
        paper's path cannot model (planes of any pose, several contacts,
        flight, composite bodies).  Without ``planes`` it is the paper's scene:
        one horizontal ground plane, each body on it at one point, the Sec. VI
        reductions and the compiled kernel.

    Examples
    --------
    >>> import multifric as mf
    >>> s = mf.Scene(g=9.81)
    >>> ball = mf.bodies.Sphere(radius=1.0, mass=1.0)
    >>> s.add(ball, law=mf.laws.TwoPhase(mu_s=0.33, mu_k=0.3, eps_v=1e-5),
    ...       omega=(0, -7, 0), velocity=(0, 5, 0))
    0
    """

    g: float = 9.81
    name: str = "custom"
    placements: list = field(default_factory=list)
    #: scene-specific outputs: ``outputs(result) -> dict`` (e.g. the sphere's slip duration)
    outputs: Optional[Callable] = None
    #: the parameters a built-in scene was made from (symbol -> value)
    params: dict = field(default_factory=dict)

    def __new__(cls, *args, planes=None, **kwargs):
        if planes is not None:   # issue 9: the contact engine models what this cannot
            from .contact import ContactScene
            if args:
                raise ParameterError("Scene(planes=...)", args,
                                     "takes keyword arguments only (gravity, g, name)")
            return ContactScene(planes=planes, **kwargs)
        return super().__new__(cls)

    def __post_init__(self):
        self.g = check_positive("g", self.g)

    def add(self, body: Body, law: FrictionLaw, q123_deg=(0.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0),
            velocity=None, position=(0.0, 0.0), quaternion=None, name: str = "",
            resting_on: str = None, project: bool = False) -> int:
        """Put ``body`` on the plane; returns its index.

        Parameters
        ----------
        body : Body
        law : FrictionLaw
            Friction law of its contact with the plane.
        q123_deg : 3 floats
            Body-fixed 1-2-3 angles q1, q2, q3 (eq. 8), degrees.
        omega : 3 floats
            u1, u2, u3: body-frame angular velocity, rad/s.
        velocity : None or 3 entries (float or None)
            u4, u5, u6: ground-frame velocity of the mass centre, m/s.  Each
            ``None`` entry (or all, with ``velocity=None``) is computed from
            the rolling constraints (25)-(27).
        position : 2 or 3 floats
            Horizontal position (n2, n3) of the mass centre, m; or the full
            position (n1, n2, n3), whose height n1 must be the one at which the
            body rests on the ground for its orientation (the paper's scene
            keeps every body on its plane; a body above it is in flight, which
            needs the contact engine, ``mf.Scene(planes=...)``).
        quaternion : 4 floats, optional
            Orientation (w, x, y, z) instead of ``q123_deg``.
        resting_on : str, optional
            ``"ground"`` (the only plane of this scene, and the default).  Given
            explicitly with a 3-vector position, the position's height n1 is replaced by
            the resting height (as ``ContactScene.add`` does).
        project : bool
            With a 3-vector position inside the ground: lift the body onto it
            instead of raising :class:`ParameterError`.
        """
        if not isinstance(body, Body):
            raise ParameterError("body", body, "must be a multifric.bodies.Body")
        if not isinstance(law, FrictionLaw):
            raise ParameterError("law", law, "must be a multifric.laws.FrictionLaw")
        if quaternion is not None:
            if any(float(a) != 0.0 for a in np.ravel(check_finite("q123_deg", q123_deg))):
                raise ParameterError("q123_deg", q123_deg, "conflicts with quaternion= (give "
                                     "the orientation once)")
            qt = check_finite("quaternion", quaternion)
            if qt.shape != (4,) or np.linalg.norm(qt) == 0:
                raise ParameterError("quaternion", qt, "must be 4 numbers, not all zero")
            qt = qt / np.linalg.norm(qt)
        else:
            q = check_finite("q123_deg", q123_deg)
            if q.shape != (3,):
                raise ParameterError("q123_deg", q, "must be 3 angles (degrees)")
            qt = quat_from_euler123(*np.radians(q))
        w = check_finite("omega", omega)
        if w.shape != (3,):
            raise ParameterError("omega", w, "must be 3 numbers (u1, u2, u3 in rad/s)")
        pos = check_finite("position", position)
        if pos.shape not in ((2,), (3,)):
            raise ParameterError("position", pos, "must be 2 numbers (n2, n3 in m) or 3 "
                                 "(n1, n2, n3 in m)")
        if resting_on not in (None, "ground"):
            raise ParameterError("resting_on", resting_on, "this scene's only plane is 'ground' "
                                 "(other planes: mf.Scene(planes=...), the contact engine)")
        C = quat_to_C(qt)
        body.check_pose(C[0])
        body.check_convex(C[0])          # issue 11: a formula's surface must be convex here
        if pos.shape == (3,):   # issue 9: a full position; its height must rest on the ground
            bname = name or f"body{len(self.placements)}"
            h = float(contact_kinematics(body, C, w, np.zeros(3)).height)
            if resting_on == "ground":      # as the contact engine's: the height is set
                pos = pos.astype(float).copy()
                pos[0] = h
            tol = 1e-9 * max(1.0, body.support_extent())
            if pos[0] < h - tol and not project:
                raise ParameterError(f"body {bname!r} position", pos.tolist(),
                                     f"puts it inside surface 'ground' by depth {h - pos[0]:.6g} m "
                                     f"(project=True lifts it onto the surface)")
            if pos[0] > h + tol:
                raise ParameterError(f"body {bname!r} position", pos.tolist(),
                                     f"is {pos[0] - h:.6g} m above surface 'ground': the paper's "
                                     f"scene keeps each body on its plane; a body in flight needs "
                                     f"the contact engine, mf.Scene(planes=[('ground',)])")
            pos = pos[1:]
        roll = rolling_velocity(body, C, w)
        if velocity is None:
            velocity = (None, None, None)
        if len(velocity) != 3:
            raise ParameterError("velocity", velocity, "must be 3 entries (u4, u5, u6 in m/s)")
        given = tuple(v is not None for v in velocity)
        v = np.array([roll[j] if velocity[j] is None else velocity[j] for j in range(3)], float)
        v = check_finite("velocity", v)
        if not given[0]:
            # u4 from the normal constraint (25) alone, keeping the given u5, u6
            k = contact_kinematics(body, C, w, v)
            v[0] -= k.v_c[0]
        self.placements.append(Placement(body, law, np.asarray(qt, float), w, v, pos, given,
                                         name or f"body{len(self.placements)}"))
        return len(self.placements) - 1

    def initial_state(self):
        """The state vector at t = 0 (layout of :mod:`multifric.system`)."""
        from .system import BODY_STATES
        y = np.zeros(BODY_STATES * len(self.placements) + len(self.placements))
        for i, pl in enumerate(self.placements):
            o = BODY_STATES * i
            y[o:o + 4] = pl.quaternion
            y[o + 4:o + 7] = pl.omega
            y[o + 7:o + 10] = pl.velocity
            y[o + 10:o + 12] = pl.position
        return y

    def speed_scale(self, i) -> float:
        """A velocity scale for body i, m/s, for constraint tolerances."""
        pl = self.placements[i]
        return float(np.linalg.norm(pl.velocity) + np.linalg.norm(pl.omega) * pl.body.support_extent())

    def __repr__(self):
        nb = len(self.placements)
        lines = [f"Scene({self.name!r}, g={self.g:g} m/s^2, {nb} bod{'y' if nb == 1 else 'ies'})"]
        def clean(x):  # no "-0" or 1e-19 round-off in the printout
            return 0.0 if abs(x) < 1e-12 else float(x)
        for pl in self.placements:
            q1, q2, q3 = (clean(a) for a in _q123_deg(pl.quaternion))
            u = [clean(round(x, 7)) for x in np.r_[pl.omega, pl.velocity]]
            lines.append(f"  {pl.name}: {pl.body!r} law={pl.law!r} q123=({q1:.4g}, {q2:.4g}, "
                         f"{q3:.4g}) deg u={u}")
        return "\n".join(lines)


def _q123_deg(qt):
    from .rotation import euler123_from_C
    return tuple(math.degrees(a) for a in euler123_from_C(quat_to_C(qt)))
