"""A scene of many bodies and fixed planes: the candidate contact pairs.

State layout (one place): body ``b`` occupies ``y[13 b : 13 b + 13]`` =
``[x (3, world, m), q (4, unit quaternion w,x,y,z, body -> world),
v (3, world, m/s), omega (3, body-frame measure numbers, rad/s)]``; the last
entry ``y[13 nb]`` is the energy dissipated so far, ``E_diss`` (J).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_finite, check_nonnegative
from ..rotation import quat_to_C
from .body import CompositeBody
from .friction import Coulomb, Regularised
from .geometry import Feature, Plane

__all__ = ["ContactScene", "Pair", "BODY_STATES"]

BODY_STATES = 13
X, Q, V, W = 0, 3, 7, 10   # offsets inside a body's block


@dataclass
class Pair:
    """A candidate contact: feature ``feature`` of body ``body`` against plane ``plane``."""

    index: int
    body: int
    feature: Feature
    plane: Plane
    law: object
    name: str


def _quat_from_C(C):
    C = np.asarray(C, float)
    tr = np.trace(C)
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [0.25 * s, (C[2, 1] - C[1, 2]) / s, (C[0, 2] - C[2, 0]) / s, (C[1, 0] - C[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(C)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + C[i, i] - C[j, j] - C[k, k])
        q = [0.0] * 4
        q[0] = (C[k, j] - C[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (C[j, i] + C[i, j]) / s
        q[1 + k] = (C[k, i] + C[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q)


def _lowest(pl: Plane, body: CompositeBody, x, C) -> tuple:
    """``(gap m, feature name, r (3,) m)``: the body's lowest point seen from plane ``pl``,
    mass centre at ``x`` (world, m) and orientation ``C`` (body -> world); ``r`` from the
    mass centre to that point, world (the first feature on a tie, as ``min`` takes it)."""
    best = None
    for f in body.features:
        r = C @ f.support(C.T @ pl.normal)[0]
        g = pl.gap(x + r)
        if best is None or g < best[0]:
            best = (g, f.name, r)
    return best


class ContactScene:
    """Fixed planes, gravity and composite bodies with initial poses.

    Parameters
    ----------
    gravity : array_like (3,), optional
        m/s^2, world; default ``(-g, 0, 0)`` (-g n1, as in the paper).
    g : float
        Used only for the default gravity.
    name : str
    planes : sequence, optional
        Planes to add at once: each a :class:`Plane`, or a ``(name, point, normal)``
        tuple (what ``mf.Scene(planes=...)`` passes on).
    """

    def __init__(self, gravity=None, g: float = 9.81, name: str = "contact-scene", planes=None):
        self.name = name
        if gravity is None:
            g = check_nonnegative("g", g)       # the default gravity -g n1: g >= 0, finite
        self.gravity = (np.array([-float(g), 0.0, 0.0]) if gravity is None
                        else check_finite("gravity", gravity).astype(float))
        if self.gravity.shape != (3,):
            raise ParameterError("gravity", gravity, "must be a 3-vector (m/s^2)")
        self.planes: list[Plane] = []
        self.bodies: list[CompositeBody] = []
        self._init: list[np.ndarray] = []
        self._laws: list = []           # the law given to add() for each body (or None)
        self.pairs: list[Pair] = []
        for pl in planes or ():
            if isinstance(pl, Plane):
                self.add_plane(pl)
            elif isinstance(pl, (tuple, list)) and 1 <= len(pl) <= 3:
                self.add_plane(*pl)
            else:
                raise ParameterError("planes", pl, "each must be a Plane or (name, point, normal)")
        self.default_law = Coulomb(0.5, 0.5)
        self.params: dict = {}
        self.outputs = None

    def __repr__(self):
        def n(k, what):
            return f"{k} {what}" if k == 1 else f"{k} " + ("bodies" if what == "body"
                                                           else what + "s")
        g = ", ".join(f"{x:g}" for x in self.gravity)
        nbb = len(getattr(self, "body_pairs", ()))
        lines = [f"ContactScene({self.name!r}, gravity=({g}) m/s^2, {n(self.nb, 'body')}, "
                 f"{n(len(self.planes), 'plane')}, {n(len(self.pairs), 'plane contact')}, "
                 f"{n(nbb, 'body pair')})"]
        for b in self.bodies:
            lines.append(f"  {b.name}: {len(b.parts)} part(s), mass {b.mass:g} kg")
        return "\n".join(lines)

    # ---- building ---------------------------------------------------------
    def add_plane(self, name: str, point=(0.0, 0.0, 0.0), normal=(1.0, 0.0, 0.0)) -> Plane:
        """Add a fixed plane (a point and a normal, normalised); returns it."""
        pname = name.name if isinstance(name, Plane) else name
        if any(p.name == pname for p in self.planes):
            raise ParameterError("plane", pname, "a plane of this name already exists")
        pl = name if isinstance(name, Plane) else Plane(str(name), point, normal)
        for b, body in enumerate(self.bodies):     # a plane through a body already placed
            x, q = self._init[b][:3], self._init[b][3:7]
            gmin, fname, _ = _lowest(pl, body, x, quat_to_C(q))
            if gmin < -1e-12:
                raise ParameterError(f"plane {pl.name!r}", f"point={pl.point.tolist()}",
                                     f"puts part {fname!r} of body {body.name!r} inside it by "
                                     f"depth {-gmin:.6g} m (move the plane or the body)")
        self.planes.append(pl)
        self._rebuild_pairs()
        return pl

    def add(self, body: CompositeBody, position=None, orientation=None, velocity=(0.0, 0.0, 0.0),
            omega=(0.0, 0.0, 0.0), resting_on: str = None, project: bool = False, law=None,
            rolling: bool = False):
        """Add a body with its initial pose and speeds.

        Parameters
        ----------
        body : CompositeBody, or a body of the paper's API (``mf.bodies.Sphere``,
            ``mf.bodies.Ellipsoid``: made a one-part composite, :func:`body.from_paper_body`)
        position : array_like (3,)
            Mass-centre position, world, m.  With ``resting_on`` its component
            along that plane's normal is replaced so that the body's lowest
            feature just touches the plane.
        orientation : array_like (4,) quaternion (w, x, y, z) or (3, 3) matrix C
            Body -> world; default identity.  A quaternion is normalised (any non-zero
            length is accepted: ``(2, 0, 0, 0)`` is the identity).
        velocity : array_like (3,)
            Mass-centre velocity, world, m/s.
        omega : array_like (3,)
            Angular velocity, body-frame measure numbers (paper's u1..u3), rad/s.
        resting_on : str, optional
            Name of a plane to rest the body on.
        rolling : bool
            With ``resting_on``: set the mass-centre velocity so that the resting contact
            point does not move, ``v = -omega x r`` (r from the mass centre to that point,
            world), as the paper engine's rolling constraint does; ``velocity`` must then
            be left at zero.  Without it a spinning body set down moves its contact point
            and starts with an impact or a slip.
        project : bool
            Lift a body that penetrates a plane out along that plane's normal
            instead of raising :class:`ParameterError`.
        law : Coulomb | Regularised, optional
            Law of every pair of this body, with the planes added later too (default:
            the scene's ``default_law``, ``Coulomb(0.5, 0.5)``; :meth:`set_law` changes
            single pairs).
        """
        if not isinstance(body, CompositeBody):
            from .body import from_paper_body
            body = from_paper_body(body, f"body{len(self.bodies)}")
        if any(b.name == body.name for b in self.bodies):
            raise ParameterError("body", body.name, "a body of this name already exists")
        if law is not None and not isinstance(law, (Coulomb, Regularised)):
            raise ParameterError(f"body {body.name!r} law", law,
                                 "must be a contact.Coulomb or contact.Regularised (the paper "
                                 "engine's laws, e.g. mf.laws.TwoPhase, run with mf.simulate)")
        if orientation is None:
            q = np.array([1.0, 0.0, 0.0, 0.0])
        else:
            o = check_finite(f"body {body.name!r} orientation", orientation)
            if o.shape == (3, 3):
                if not np.allclose(o.T @ o, np.eye(3), atol=1e-9) or np.linalg.det(o) < 0:
                    raise ParameterError(f"body {body.name!r} orientation", o,
                                         "must be a proper rotation matrix")
                q = _quat_from_C(o)
            elif o.shape == (4,) and np.linalg.norm(o) > 1e-12:
                q = o / np.linalg.norm(o)
            else:
                raise ParameterError(f"body {body.name!r} orientation", o,
                                     "must be a non-zero quaternion (4,) or a 3 x 3 matrix")
        x = np.zeros(3) if position is None else check_finite(f"body {body.name!r} position",
                                                               position).astype(float)
        if x.shape != (3,):
            raise ParameterError(f"body {body.name!r} position", position, "must be a 3-vector (m)")
        v = check_finite(f"body {body.name!r} velocity", velocity).astype(float)
        w = check_finite(f"body {body.name!r} omega", omega).astype(float)
        if v.shape != (3,) or w.shape != (3,):
            raise ParameterError(f"body {body.name!r} velocity/omega", (velocity, omega),
                                 "must be 3-vectors")
        C = quat_to_C(q)
        if rolling and resting_on is None:
            raise ParameterError(f"body {body.name!r} rolling", rolling,
                                 "needs resting_on= (the plane it rolls on)")
        if rolling and np.any(v != 0.0):
            raise ParameterError(f"body {body.name!r} velocity", velocity,
                                 "is set by rolling=True (leave it at zero)")
        if resting_on is not None:
            pl = self.plane(resting_on)
            gmin, _, r = _lowest(pl, body, x, C)
            x = x - gmin * pl.normal
            if rolling:         # the lowest feature's point stays put: v = -(C w) x r
                v = -np.cross(C @ w, r)
        for pl in self.planes:  # a body inside a surface
            for _ in range(3):
                gmin, fname, _ = _lowest(pl, body, x, C)
                if gmin >= -1e-12:
                    break
                if not project:
                    raise ParameterError(
                        f"body {body.name!r} position", x,
                        f"puts its part {fname!r} inside surface {pl.name!r} by depth "
                        f"{-gmin:.6g} m (project=True lifts it onto the surface)")
                x = x - gmin * pl.normal
        self.bodies.append(body)
        self._init.append(np.concatenate([x, q, v, w]))
        self._laws.append(law)
        self._rebuild_pairs(law, len(self.bodies) - 1)
        return body

    def plane(self, name: str) -> Plane:
        """The plane called ``name``; ParameterError (listing the planes) if none is."""
        for p in self.planes:
            if p.name == name:
                return p
        raise ParameterError("plane", name,
                             f"no such plane; planes: {', '.join(p.name for p in self.planes)}")

    def _rebuild_pairs(self, law=None, body_index=None):
        old = {(p.body, p.feature.name, p.plane.name): p.law for p in self.pairs}
        pairs = []
        for b, body in enumerate(self.bodies):
            for f in body.features:
                for pl in self.planes:
                    key = (b, f.name, pl.name)
                    lw = old.get(key)
                    if lw is None:      # a new pair: the body's own law from add(), if any
                        own = self._laws[b] if b < len(self._laws) else None
                        lw = own if own is not None else self.default_law
                    pairs.append(Pair(len(pairs), b, f, pl, lw, f"{body.name}/{f.name}@{pl.name}"))
        self.pairs = pairs

    def set_law(self, law, body: str = None, feature: str = None, plane: str = None):
        """Give ``law`` to every pair matching (body, feature, plane) names (None: any).

        Raises ParameterError when no pair matches.
        """
        if not isinstance(law, (Coulomb, Regularised)):
            raise ParameterError("law", law, "must be a contact.Coulomb or contact.Regularised")
        hit = 0
        for p in self.pairs:
            if ((body is None or self.bodies[p.body].name == body)
                    and (feature is None or p.feature.name == feature)
                    and (plane is None or p.plane.name == plane)):
                p.law = law
                hit += 1
        if not hit:
            raise ParameterError("law pair", f"{body}/{feature}@{plane}",
                                 "no such contact pair; pairs: "
                                 + ", ".join(p.name for p in self.pairs))
        return hit

    def pair(self, name: str) -> Pair:
        """The contact pair called ``name`` (``body/part@plane``); ParameterError if none is."""
        for p in self.pairs:
            if p.name == name:
                return p
        raise ParameterError("pair", name, "no such contact pair")

    def initial_state(self) -> np.ndarray:
        """The initial state, shape (13 nb + 1,): per body x (3, world, m), q (4, unit
        quaternion body -> world), v (3, world, m/s), omega (3, body frame, rad/s), as in the
        module docstring's layout, then E_diss = 0 (J)."""
        return np.concatenate(self._init + [np.zeros(1)])

    @property
    def nb(self) -> int:
        return len(self.bodies)
