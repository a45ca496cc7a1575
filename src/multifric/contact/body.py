"""Composite rigid bodies: a union of convex parts (issue 9, point 3).

The body frame has its origin at the mass centre.  Parts are given in a
*design frame*; when mass and inertia are combined from the parts
(``mass=None``) the mass centre is the parts' mass-weighted centre and the
inertia follows by the parallel-axis theorem
``I = sum_k [I_k + m_k (|d_k|^2 E - d_k d_k^T)]``, ``d_k`` the part centre
relative to the mass centre.  When ``mass`` and ``inertia`` are given they
are taken as the body's, about ``com`` (design frame, default the origin).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError, check_finite

__all__ = ["CompositeBody"]


class CompositeBody:
    """A rigid body whose surface is the union of ``parts``.

    Parameters
    ----------
    parts : list of SpherePart | EllipsoidPart | CapsulePart | TorusPart | ConvexPart
        At least one (a :class:`~multifric.contact.geometry.ConvexPart` subclass is a
        user's own smooth convex part, plane contacts only).
    mass : float, optional
        kg.  If omitted every part must carry its ``mass`` and both mass and
        inertia are combined from the parts.
    inertia : array_like (3, 3) or (3,), optional
        Central inertia in the body (= design) axes, kg m^2; required with ``mass``.
    com : array_like (3,), optional
        Mass centre in the design frame (only with a given ``mass``), m.
    name : str

    Attributes
    ----------
    features : list of Feature
        Candidate contacts, centres relative to the mass centre (body frame).
    com : ndarray (3,)
        Mass centre in the design frame, m.
    """

    def __init__(self, parts, mass=None, inertia=None, com=None, name="body"):
        self.name = str(name)
        def is_part(p):     # the parts' interface: name, mass, centre, central_inertia, features
            return all(hasattr(p, a) for a in ("name", "mass", "centre", "central_inertia",
                                                "features"))
        if is_part(parts):
            raise ParameterError(f"body {self.name!r} parts", type(parts).__name__,
                                 "must be a list of parts (e.g. [SpherePart(...)])")
        parts = list(parts or [])
        if not parts:
            raise ParameterError(f"body {self.name!r} parts", parts, "must list at least one part")
        bad = [type(p).__name__ for p in parts if not is_part(p)]
        if bad:
            raise ParameterError(f"body {self.name!r} parts", bad,
                                 "must be parts (SpherePart, EllipsoidPart, CapsulePart, "
                                 "TorusPart)")
        names = [p.name for p in parts]
        if len(set(names)) != len(names):
            raise ParameterError(f"body {self.name!r} parts", names, "part names must be unique")
        self.parts = parts
        if mass is None:
            if inertia is not None or com is not None:
                raise ParameterError(f"body {self.name!r} inertia", inertia,
                                     "is given only together with mass")
            missing = [p.name for p in parts if p.mass is None]
            if missing:
                raise ParameterError(f"body {self.name!r} mass", None,
                                     f"must be given, or every part needs a mass (missing: "
                                     f"{', '.join(missing)})")
            m = np.array([p.mass for p in parts])
            c = np.array([p.centre for p in parts])
            self.mass = float(m.sum())
            self.com = (m[:, None] * c).sum(0) / self.mass
            I = np.zeros((3, 3))
            for p in parts:
                d = p.centre - self.com
                I += p.central_inertia() + p.mass * (d @ d * np.eye(3) - np.outer(d, d))
            self.inertia = I
        else:
            mv = float(check_finite(f"body {self.name!r} mass", mass))
            if not mv > 0:
                raise ParameterError(f"body {self.name!r} mass", mv, "must be > 0")
            if inertia is None:
                raise ParameterError(f"body {self.name!r} inertia", None, "must be given with mass")
            I = check_finite(f"body {self.name!r} inertia", inertia)
            if I.shape == (3,):
                I = np.diag(I)
            if I.shape != (3, 3) or not np.allclose(I, I.T, atol=1e-15 + 1e-12 * abs(I).max()):
                raise ParameterError(f"body {self.name!r} inertia", I, "must be a symmetric 3 x 3 "
                                     "matrix or 3 principal moments")
            ev = np.linalg.eigvalsh(I)
            if not ev[0] > 0 or ev[2] > ev[0] + ev[1] + 1e-12 * ev[2]:
                raise ParameterError(f"body {self.name!r} inertia", I, "must be positive definite "
                                     "and satisfy the triangle inequality")
            self.mass = mv
            self.inertia = I.astype(float)
            self.com = np.zeros(3) if com is None else check_finite(f"body {self.name!r} com", com)
            if self.com.shape != (3,):
                raise ParameterError(f"body {self.name!r} com", com,
                                     "must be a 3-vector (m, design frame)")
        self.inertia_inv = np.linalg.inv(self.inertia)
        self.features = [f.shifted(self.com) for p in parts for f in p.features()]

    def __repr__(self):
        return (f"CompositeBody({self.name!r}, {len(self.parts)} parts, "
                f"{len(self.features)} candidate contacts, mass {self.mass:g} kg)")


def from_paper_body(body, name: str = "body") -> CompositeBody:
    """A body of the paper's API as a one-part :class:`CompositeBody` (same mass, inertia, pose).

    ``Sphere(radius, h)`` -> a :class:`SpherePart` and ``Ellipsoid(a, b, c, h)`` -> an
    :class:`EllipsoidPart`, each centred at ``(h, 0, 0)`` from the mass centre (the
    paper's h: the mass centre lies ``h`` along ``-b1`` from the surface's centre).
    Other bodies (a torus, user bodies with their own contact formula) have no
    part type here: :class:`ParameterError`.
    """
    from ..bodies import Ellipsoid, Sphere
    from .geometry import EllipsoidPart, SpherePart
    if isinstance(body, Sphere):
        part = SpherePart(body.radius, (body.h, 0.0, 0.0), name="sphere")
    elif isinstance(body, Ellipsoid):
        part = EllipsoidPart((body.a, body.b, body.c), (body.h, 0.0, 0.0), name="ellipsoid")
    else:
        raise ParameterError("body", body, "must be a multifric.contact.CompositeBody, or a "
                             "multifric.bodies.Sphere / Ellipsoid (made a one-part composite)")
    return CompositeBody([part], mass=body.mass, inertia=np.asarray(body.inertia, float),
                         com=np.zeros(3), name=name)
