"""Surfaces of the world and convex parts of bodies (issue 9, points 1-3).

A :class:`Plane` is a fixed half-space boundary: a point ``o`` and a unit
outward normal ``n`` (the side the bodies live on).  A part is a smooth
convex solid fixed in a body; for contact with a plane only its *support
map* is needed: the body-frame point ``p_b(n_b)`` of the part that is
furthest along ``-n_b`` (the lowest point seen from the plane) and its
derivative ``D = dp_b/dn_b`` (3 x 3), which gives the rate at which the
contact point moves over the part's surface as the body turns.

A capsule (segment + radius) is represented by the two spheres at the ends
of its segment: the lowest point of a capsule is always the lowest point of
one end sphere (or of both, when the segment lies parallel to the plane; a
uniform line load is then statically equivalent to two end loads), so each
end sphere is one candidate contact (*feature*).

Conventions: body frame = principal or any body-fixed frame whose origin is
the body's mass centre; ``C`` maps body measure numbers to world ones
(``x_n = C @ x_b``), as in the rest of multifric (paper eq. 7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError, check_finite

__all__ = ["Plane", "SpherePart", "EllipsoidPart", "CapsulePart", "Feature", "TorusPart",
           "ConvexPart"]

_SIZE_MIN, _SIZE_MAX = 1e-6, 1e3  # m: "a part outside any sensible size"


def _check_size(name: str, value) -> float:
    a = check_finite(name, value)
    if a.shape != ():
        raise ParameterError(name, value, "must be a single length (m), not an array")
    v = float(a)
    if not (_SIZE_MIN <= v <= _SIZE_MAX):
        raise ParameterError(name, v, f"must be a length in [{_SIZE_MIN:g}, {_SIZE_MAX:g}] m")
    return v


def _vec3(name: str, value) -> np.ndarray:
    a = check_finite(name, value)
    if a.shape != (3,):
        raise ParameterError(name, value, "must be a 3-vector")
    return a.astype(float)


def tangent_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``t1, t2`` with ``(n, t1, t2)`` right-handed orthonormal.

    ``t1`` is the unit projection of n2 on the plane (of n3 when ``n`` is
    nearly n2): for the ground plane n = n1, t1 = n2 and t2 = n3 (the
    paper's tangents); for :meth:`Plane.incline`, t1 points downhill.
    """
    e = np.array([0.0, 1.0, 0.0]) if abs(n[1]) < 0.9 else np.array([0.0, 0.0, 1.0])
    t1 = e - n * (n @ e)
    t1 /= np.linalg.norm(t1)
    n0, n1, n2 = n
    a0, a1, a2 = t1
    # n x t1 written out: np.cross costs ~20x more on 3-vectors, same products and differences
    t2 = np.array([n1 * a2 - n2 * a1, n2 * a0 - n0 * a2, n0 * a1 - n1 * a0])
    return t1, t2


@dataclass(frozen=True)
class Plane:
    """A fixed plane: point ``point`` (m, world), unit normal ``normal``, a name.

    Bodies live on the side the normal points to; the gap of a point ``P`` is
    ``n . (P - o)``.

    Raises
    ------
    ParameterError
        If the normal is zero, NaN or not finite (it is normalised otherwise).
    """

    name: str
    point: np.ndarray
    normal: np.ndarray
    t1: np.ndarray = field(init=False, repr=False, compare=False)
    t2: np.ndarray = field(init=False, repr=False, compare=False)
    B: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        p = _vec3(f"plane {self.name!r} point", self.point)
        n = _vec3(f"plane {self.name!r} normal", self.normal)
        with np.errstate(over="ignore"):
            nn = float(np.linalg.norm(n))
        if nn == math.inf:                  # |n| of 1e300 overflows: scale it first
            n = n / float(abs(n).max())
            nn = float(np.linalg.norm(n))
        if not nn > 1e-12:
            raise ParameterError(f"plane {self.name!r} normal", n, "must be a non-zero vector")
        n = n / nn
        object.__setattr__(self, "point", p)
        object.__setattr__(self, "normal", n)
        t1, t2 = tangent_basis(n)
        object.__setattr__(self, "t1", t1)
        object.__setattr__(self, "t2", t2)
        object.__setattr__(self, "B", np.column_stack([n, t1, t2]))

    @classmethod
    def incline(cls, name: str, alpha: float, point=(0.0, 0.0, 0.0)) -> "Plane":
        """The ground plane (normal n1) turned by ``alpha`` (rad) about n3.

        Its normal is ``(cos alpha, sin alpha, 0)``; under gravity ``-g n1`` the
        downhill direction is ``(-sin alpha, cos alpha, 0)``, which is ``t1``.
        """
        a = float(alpha)
        return cls(name, np.asarray(point, float), np.array([math.cos(a), math.sin(a), 0.0]))

    def gap(self, P) -> float:
        """Signed distance of the world point ``P`` (m) from the plane."""
        return float(self.normal @ (np.asarray(P, float) - self.point))


@dataclass(frozen=True)
class Feature:
    """One candidate contact of a part: a sphere or an ellipsoid in the body.

    ``kind`` is ``"sphere"`` (``radius``) or ``"ellipsoid"`` (``axes`` in the
    part frame ``R`` relative to the body frame).  ``centre`` is body-frame,
    relative to the body's mass centre once the body is built.
    """

    name: str
    kind: str
    centre: np.ndarray
    radius: float = 0.0
    axes: np.ndarray = None
    R: np.ndarray = None
    #: kind "support" (a :class:`ConvexPart`): its ``support_local(n) -> (p, D)`` in the
    #: part frame R, relative to the centre; ``extent``: its largest radius, m
    fn: object = field(default=None, compare=False, repr=False)
    extent: float = 0.0

    def shifted(self, d: np.ndarray, prefix: str = "") -> "Feature":
        return Feature(prefix + self.name, self.kind, self.centre - d, self.radius, self.axes,
                       self.R, self.fn, self.extent)

    def support(self, n_b: np.ndarray):
        """Body-frame lowest point seen from a plane of body-frame normal ``n_b``.

        Returns
        -------
        p_b : ndarray (3,)
            Point of the feature furthest along ``-n_b``, m.
        D : ndarray (3, 3)
            ``dp_b / dn_b`` (for a sphere ``-radius * I``), m.
        """
        if self.kind == "sphere":
            return self.centre - self.radius * n_b, -self.radius * np.eye(3)
        if self.kind == "torus":
            return _torus_support(self, n_b)
        if self.kind == "support":      # a user's convex part, in its own frame R
            p, D = self.fn(self.R.T @ n_b)
            return self.centre + self.R @ p, self.R @ D @ self.R.T
        # ellipsoid x^T A^-2 x = 1 in the part frame; A2 = R diag(a^2) R^T
        A2 = (self.R * self.axes**2) @ self.R.T
        m = A2 @ n_b
        s = math.sqrt(float(n_b @ m))
        p = self.centre - m / s
        D = -A2 / s + np.outer(m, m) / s**3
        return p, D


#: a torus whose axis is within this sine of the plane normal lies flat (issue 11)
TORUS_FLAT_SINE = 1e-9


def _torus_support(f, n_b):
    """Lowest point of a torus (axis ``f.R[:, 0]``, centre circle ``f.axes[0]``, tube
    ``f.radius``): ``p = c - R_c u - rho n`` with ``u = P n/|P n|``, ``P = I - a a^T``;
    ``dp/dn = -R_c (P - u u^T)/|P n| - rho I``.  A torus lying flat (a whole circle
    touching: ``|P n| = sin(inclination) -> 0``) is a degenerate contact: SimulationError."""
    a = f.R[:, 0]
    m = n_b - a * float(a @ n_b)
    sn = float(np.linalg.norm(m))
    if sn <= TORUS_FLAT_SINE:
        from ..errors import SimulationError
        raise SimulationError("flat", f"torus {f.name!r} lies flat (inclination {sn:.3g} rad): "
                              "a whole circle touches, a degenerate contact that is not handled")
    u = m / sn
    Rc = float(f.axes[0])
    P = np.eye(3) - np.outer(a, a)
    return f.centre - Rc * u - f.radius * n_b, -Rc * (P - np.outer(u, u)) / sn - f.radius * np.eye(3)


class TorusPart:
    """A solid torus (issue 11): centre circle of radius ``R`` (m) about ``axis`` (design
    frame, through ``centre``), tube radius ``rho`` (m), ``0 < rho < R`` (``rho = 0`` is
    a knife edge: allowed for the contact, not for a uniform mass).  A rounded-edge disk
    or coin (Euler's disk).  Uniform solid inertia: ``m (R^2 + 3/4 rho^2)`` about the
    axis, ``m (R^2/2 + 5/8 rho^2)`` about a diameter.
    """

    def __init__(self, R, rho, centre=(0.0, 0.0, 0.0), axis=(1.0, 0.0, 0.0), mass=None,
                 name="torus"):
        self.name = str(name)
        self.R = _check_size(f"part {name!r} R", R)
        rho = float(check_finite(f"part {name!r} rho", rho))
        if not 0.0 <= rho < self.R:
            raise ParameterError(f"part {name!r} rho", rho,
                                 f"must satisfy 0 <= rho < R = {self.R:g} m (R <= rho is no "
                                 "ring torus: the surface is not convex-edged)")
        self.rho = rho
        self.centre = _vec3(f"part {name!r} centre", centre)
        ax = _vec3(f"part {name!r} axis", axis)
        if not np.linalg.norm(ax) > 0:
            raise ParameterError(f"part {name!r} axis", axis, "must be a nonzero vector")
        a = ax / np.linalg.norm(ax)
        t = np.cross(a, [0.0, 1.0, 0.0] if abs(a[1]) < 0.9 else [0.0, 0.0, 1.0])
        t /= np.linalg.norm(t)
        self.rot = np.column_stack([a, t, np.cross(a, t)])
        self.mass = None if mass is None else _mass(name, mass)

    def __repr__(self):
        return (f"TorusPart({self.name!r}, R={self.R:g} m, rho={self.rho:g} m, centre="
                f"{_v(self.centre)} m, axis={_v(self.rot[:, 0])}{_m(self.mass)})")

    def features(self):
        return [Feature(self.name, "torus", self.centre, self.rho,
                        np.array([self.R, 0.0, 0.0]), self.rot)]

    def central_inertia(self) -> np.ndarray:
        R, r, m = self.R, self.rho, self.mass
        ia, idm = m * (R * R + 0.75 * r * r), m * (0.5 * R * R + 0.625 * r * r)
        a = self.rot[:, 0]
        return idm * np.eye(3) + (ia - idm) * np.outer(a, a)


class ConvexPart:
    """Interface of a user's own smooth convex part (plane contacts): one new class.

    Subclass it and implement :meth:`support_local`; set :attr:`extent`.  The engine
    calls nothing else: the contact point of a plane with (part-frame) normal ``n`` is the
    surface point furthest along ``-n``, and its rate follows from ``D = dp/dn`` (the
    contact kinematics of ``system.ContactKin``, as for the built-in ellipsoid and torus).

    Parameters
    ----------
    centre : array_like (3,)
        The part's reference point in the body (design) frame, m.
    R : array_like (3, 3), optional
        The part frame's axes (columns) in the design frame; default identity.
    mass : float, optional
        kg, only when the body's mass and inertia are combined from its parts (then
        :meth:`central_inertia` must be given too); else give ``CompositeBody(mass=,
        inertia=)``.
    name : str

    Body-body contact needs a closed form per pair of kinds and is not offered for these
    parts (``add_body_contact`` refuses them); drawing in a recording uses the convex hull
    of support points.
    """

    #: largest distance of the surface from ``centre``, m (views and drawing); set it
    extent: float = 0.0

    def __init__(self, centre=(0.0, 0.0, 0.0), R=None, mass=None, name="convex"):
        self.name = str(name)
        self.centre = _vec3(f"part {name!r} centre", centre)
        self.R = _rot(f"part {name!r} R", R)
        self.mass = None if mass is None else _mass(name, mass)
        ext = float(self.extent)
        if not (math.isfinite(ext) and _SIZE_MIN <= ext <= _SIZE_MAX):
            raise ParameterError(f"part {name!r} extent", self.extent,
                                 f"must be a length in [{_SIZE_MIN:g}, {_SIZE_MAX:g}] m "
                                 "(set the class or instance attribute)")
        n = np.array([0.6, 0.0, 0.8])          # the interface's shapes, checked once
        try:
            p, D = self.support_local(n)
            p, D = np.asarray(p, float), np.asarray(D, float)
        except Exception as e:          # noqa: BLE001 (any failure of the user's code)
            raise ParameterError(f"part {name!r} support_local", type(self).__name__,
                                 f"must return (p (3,), D (3, 3)); it raised {e!r}") from None
        if p.shape != (3,) or D.shape != (3, 3) or not (np.all(np.isfinite(p))
                                                      and np.all(np.isfinite(D))):
            raise ParameterError(f"part {name!r} support_local", type(self).__name__,
                                 f"must return finite (p (3,), D (3, 3)); gave shapes "
                                 f"{p.shape}, {D.shape}")

    def support_local(self, n):
        """The surface point furthest along ``-n`` and its derivative, part frame.

        Parameters
        ----------
        n : ndarray (3,)
            Unit plane normal in the part frame.

        Returns
        -------
        p : ndarray (3,)
            The point, relative to ``centre``, m.
        D : ndarray (3, 3)
            ``dp/dn``, m (symmetric negative semi-definite for a convex part: ``-r I``
            for a sphere of radius r).
        """
        raise NotImplementedError

    def features(self):
        return [Feature(self.name, "support", self.centre, 0.0, None, self.R,
                        self.support_local, float(self.extent))]

    def central_inertia(self) -> np.ndarray:
        """Central inertia (kg m^2, design axes) when the body is combined from parts."""
        raise ParameterError(f"part {self.name!r}", type(self).__name__,
                             "gives no central_inertia(): pass mass= and inertia= to "
                             "CompositeBody, or implement central_inertia")


def _rot(name, R):
    if R is None:
        return np.eye(3)
    R = check_finite(name, R)
    if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
        raise ParameterError(name, R, "must be a proper rotation matrix (3 x 3, R^T R = I)")
    return R


class SpherePart:
    """A solid sphere of ``radius`` (m) centred at ``centre`` (body/design frame, m).

    ``mass`` (kg) is used only when the body's mass and inertia are combined
    from its parts (uniform solid: I = 2/5 m r^2).
    """

    def __init__(self, radius, centre=(0.0, 0.0, 0.0), mass=None, name="sphere"):
        self.name = str(name)
        self.radius = _check_size(f"part {name!r} radius", radius)
        self.centre = _vec3(f"part {name!r} centre", centre)
        self.mass = None if mass is None else _mass(name, mass)

    def __repr__(self):
        return (f"SpherePart({self.name!r}, radius={self.radius:g} m, centre={_v(self.centre)} m"
                f"{_m(self.mass)})")

    def features(self):
        return [Feature(self.name, "sphere", self.centre, self.radius)]

    def central_inertia(self) -> np.ndarray:
        return 0.4 * self.mass * self.radius**2 * np.eye(3)


class EllipsoidPart:
    """A solid ellipsoid of semi-axes ``axes`` (m) along the columns of ``R``."""

    def __init__(self, axes, centre=(0.0, 0.0, 0.0), R=None, mass=None, name="ellipsoid"):
        self.name = str(name)
        ax = _vec3(f"part {name!r} axes", axes)
        self.axes = np.array([_check_size(f"part {name!r} axes", a) for a in ax])
        self.centre = _vec3(f"part {name!r} centre", centre)
        self.R = _rot(f"part {name!r} R", R)
        self.mass = None if mass is None else _mass(name, mass)

    def __repr__(self):
        return (f"EllipsoidPart({self.name!r}, axes={_v(self.axes)} m, centre="
                f"{_v(self.centre)} m{_m(self.mass)})")

    def features(self):
        return [Feature(self.name, "ellipsoid", self.centre, 0.0, self.axes, self.R)]

    def central_inertia(self) -> np.ndarray:
        a, b, c = self.axes
        d = self.mass / 5.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
        return (self.R * d) @ self.R.T


class CapsulePart:
    """A capsule: the segment ``a``-``b`` (body/design frame, m) swept by a ball of ``radius``.

    Its two candidate contacts are the end spheres ``NAME:a`` and ``NAME:b``.
    """

    def __init__(self, a, b, radius, mass=None, name="capsule"):
        self.name = str(name)
        self.a = _vec3(f"part {name!r} a", a)
        self.b = _vec3(f"part {name!r} b", b)
        self.radius = _check_size(f"part {name!r} radius", radius)
        L = float(np.linalg.norm(self.b - self.a))
        if L > _SIZE_MAX:
            raise ParameterError(f"part {name!r} length", L, f"must be <= {_SIZE_MAX:g} m")
        if L == 0.0:
            # its two end spheres would be two contacts at one point (each impact logged
            # twice, the pair's forces split between them): a ball is a SpherePart
            raise ParameterError(f"part {name!r} length |b - a|", L,
                                 "must be > 0 m (a = b is a ball: use SpherePart)")
        self.mass = None if mass is None else _mass(name, mass)

    def __repr__(self):
        return (f"CapsulePart({self.name!r}, a={_v(self.a)} m, b={_v(self.b)} m, radius="
                f"{self.radius:g} m{_m(self.mass)})")

    @property
    def centre(self):
        return 0.5 * (self.a + self.b)

    def features(self):
        return [Feature(f"{self.name}:a", "sphere", self.a, self.radius),
                Feature(f"{self.name}:b", "sphere", self.b, self.radius)]

    def central_inertia(self) -> np.ndarray:
        """Uniform solid capsule (cylinder + two hemispheres), axis along b - a."""
        r = self.radius
        L = float(np.linalg.norm(self.b - self.a))
        vc, vs = math.pi * r * r * L, 4.0 / 3.0 * math.pi * r**3
        rho = self.mass / (vc + vs)
        mc, ms = rho * vc, rho * vs
        I_ax = mc * r * r / 2 + ms * 2 * r * r / 5
        # hemisphere pair about a transverse axis through the capsule centre:
        # 2/5 ms r^2 + ms (L^2/4 + 3 L r / 8)  (parallel-axis on each hemisphere)
        I_tr = mc * (L * L / 12 + r * r / 4) + ms * (2 * r * r / 5 + L * L / 4 + 3 * L * r / 8)
        if L == 0.0:
            return I_ax * np.eye(3)
        e = (self.b - self.a) / L
        return I_tr * np.eye(3) + (I_ax - I_tr) * np.outer(e, e)


def _v(x) -> str:
    """A 3-vector for a repr: ``(0.1, 0, 0)``."""
    return "(" + ", ".join(f"{float(c):g}" for c in x) + ")"


def _m(mass) -> str:
    return "" if mass is None else f", mass={mass:g} kg"


def _mass(name, m) -> float:
    v = float(check_finite(f"part {name!r} mass", m))
    if not v > 0:
        raise ParameterError(f"part {name!r} mass", v, "must be > 0")
    return v
