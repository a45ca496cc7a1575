"""The abstract :class:`Body`: mass, inertia, mass-centre offset, contact geometry.

A body is an immutable model (MuJoCo's model/state split): it holds
parameters only; the engine keeps the state.  A new body is one new file --
inside the package or in the user's own -- that subclasses :class:`Body`,
states its contact point as a formula (:attr:`Body.contact_formula`, with
:meth:`Body.shape_params`) and implements :meth:`Body.shape`.  multifric
compiles the formula once per machine (:mod:`multifric.plugin`) and the
compiled loops call it at the same cost as the built-in bodies, which come in
the same way.  Its instances go straight into
:meth:`multifric.Scene.add`; nothing needs registering.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..errors import ParameterError, check_finite, check_positive

__all__ = ["Body"]


class Body(ABC):
    """A rigid body whose smooth convex surface touches the ground plane.

    Parameters
    ----------
    mass : float
        M, kg, > 0.
    inertia : array_like, shape (3, 3)
        Central inertia matrix in the body frame b1, b2, b3, kg m^2
        (products of inertia allowed, e.g. the rattleback's I23).  Must be
        symmetric positive definite and its principal moments must satisfy
        the triangle inequality (any real mass distribution does).
    r_cm : array_like, shape (3,)
        Position of the mass centre B0 relative to the surface reference
        point S0, body frame, m.  The paper's ``h`` is ``r_cm = (-h, 0, 0)``:
        its contact arm is ``(h + s1, s2, s3)`` (eqs 25, 31).
    """

    #: name used in reprs and recordings
    kind: str = "body"

    def __init__(self, mass, inertia, r_cm):
        self.mass = check_positive("mass", mass)
        I = check_finite("inertia", inertia)
        if I.shape != (3, 3):
            raise ParameterError("inertia", I, f"must be a 3x3 matrix, got shape {I.shape}")
        if not np.allclose(I, I.T, rtol=1e-12, atol=1e-15 * max(1.0, np.abs(I).max())):
            raise ParameterError("inertia", I, "must be symmetric (I[i, j] == I[j, i])")
        ev = np.linalg.eigvalsh(I)
        if ev[0] <= 0.0:
            raise ParameterError("inertia", I, f"must be positive definite (eigenvalues {ev})")
        tol = 1e-12 * ev.sum()
        if ev[0] + ev[1] < ev[2] - tol:
            raise ParameterError(
                "inertia", I,
                f"principal moments {ev} violate the triangle inequality I_a + I_b >= I_c",
            )
        self.inertia = I.copy()
        self.inertia.setflags(write=False)
        r = check_finite("r_cm", r_cm)
        if r.shape != (3,):
            raise ParameterError("r_cm", r, "must be a 3-vector")
        self.r_cm = r.copy()
        self.r_cm.setflags(write=False)

    # -- position-level geometry ------------------------------------------
    #: The contact-point formula ``f(g, n, ndot) -> (s, sdot)`` (a staticmethod;
    #: see :mod:`multifric.plugin`): ``g`` is the float array of
    #: :meth:`shape_params` (length ``multifric.plugin.NG``, zero-padded),
    #: ``n``, ``ndot`` and the returned ``s``, ``sdot`` are 3-tuples of floats with
    #: the meaning of :meth:`contact_point`.  ``None``: the body overrides
    #: :meth:`contact_point` in Python instead, which is then called per
    #: evaluation (correct, not fast).
    contact_formula = None
    #: functions the formula calls (compiled with it), besides math and np
    formula_helpers = ()

    def shape_params(self) -> tuple:
        """The shape parameters ``g`` passed to :attr:`contact_formula` (at most NG floats)."""
        return ()

    def numeric(self):
        """``"formula"`` if the engine calls the compiled :attr:`contact_formula`, else ``None``.

        Overriding this to return ``None`` forces the Python :meth:`contact_point`
        path (as a body without a formula has).
        """
        return None if type(self).contact_formula is None else "formula"

    def contact_point(self, n, ndot):
        """Contact point on the surface and its rate (eqs 10-15 for the ellipsoid).

        Evaluates the compiled :attr:`contact_formula` (the very code the
        right-hand side runs).

        Parameters
        ----------
        n : ndarray, shape (3,)
            Unit upward normal of the ground plane in the body frame
            (``C[0, :]``, the first row of C).
        ndot : ndarray, shape (3,)
            Its time derivative in the body frame, 1/s (``n x omega``).

        Returns
        -------
        s : ndarray, shape (3,)
            Body-frame coordinates (m) of the surface point, relative to S0,
            whose outward normal is ``-n``: the lowest point.
        sdot : ndarray, shape (3,)
            ``ds/dt`` in the body frame, m/s (enters R, eqs 37, 46-47).
        """
        if type(self).contact_formula is None:
            raise NotImplementedError(f"{type(self).__name__} gives neither contact_formula "
                                      "nor contact_point")
        from .. import _aot
        from ..kinematics import body_descriptor
        bpi = body_descriptor(self)
        out = np.empty(6)
        _aot.E.contact_point_eval(bpi, float(n[0]), float(n[1]), float(n[2]), float(ndot[0]),
                                  float(ndot[1]), float(ndot[2]), out)
        return out[:3].copy(), out[3:].copy()

    def pose_note(self, n):
        """Why the plane normal ``n`` (body frame) is (nearly) a degenerate contact, or None.

        Appended to the message of a run that stops with non-finite values.
        """
        return None

    def check_pose(self, n):
        """Raise ParameterError if the plane normal ``n`` (body frame) is no valid contact.

        Called by :meth:`multifric.scene.Scene.add` for the initial pose; the
        default accepts every pose (a smooth strictly convex surface).
        """

    def check_convex(self, n):
        """Raise ParameterError if the surface is not convex at the contact of normal ``n``.

        Called by :meth:`multifric.scene.Scene.add` for the initial pose (issue 11).
        The rate of the contact point for a tangential ``ndot = t`` is ``sdot = D t``,
        ``D = ds/dn`` the inverse shape operator; a convex surface has ``t . D t <= 0``
        for every tangent (the contact point moves against the turn of the normal; a
        sphere: ``D = -r I``).  A positive eigenvalue of the symmetric part on the
        tangent plane (beyond 1e-9 of the body's size) is a saddle or a dent: the point
        the formula returns is then not the lowest one.  Non-finite rates (zero
        curvature, e.g. a superellipsoid's axis points) are left to ``check_pose``.
        """
        n = np.asarray(n, float)
        n = n / np.linalg.norm(n)
        e = np.eye(3)[int(np.argmin(np.abs(n)))]
        t1 = np.cross(n, e)
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        # a formula body: its compiled formula itself (the code the RHS runs); else Python
        cp = (Body.contact_point.__get__(self) if (type(self).contact_formula is not None
                                                    and self.numeric() is not None)
              else self.contact_point)
        d = [cp(n, t)[1] for t in (t1, t2)]
        Mt = np.array([[t1 @ d[0], t1 @ d[1]], [t2 @ d[0], t2 @ d[1]]])
        if not np.all(np.isfinite(Mt)):
            return
        lam = float(np.max(np.linalg.eigvalsh(0.5 * (Mt + Mt.T))))
        if lam > 1e-9 * max(self.support_extent(), 1e-12):
            raise ParameterError(f"body {type(self).__name__}", f"n={np.round(n, 6).tolist()}",
                                 f"surface is not convex at the initial contact (radius of "
                                 f"curvature {lam:.3g} m of the wrong sign): the formula's "
                                 "point is not the lowest point")

    @abstractmethod
    def shape(self) -> dict:
        """How to draw the surface: ``{"kind": ..., "half_sizes": (3,), "center": (3,)}``.

        ``center`` is S0 relative to the mass centre B0, body frame, m; the
        recorder draws an ellipsoid with the given half sizes there.
        """

    def draw(self, rec, entity: str, color=(214, 160, 60)) -> list:
        """Log this body's surface, a spin marker and its axes (static) for rerun.

        Everything is in the body frame (b1, b2, b3), origin at the mass
        centre B0; the recorder places ``entity`` with the body's pose.  The
        default (:func:`multifric.recording.draw_shape`) draws the ellipsoid
        of :meth:`shape` (a sphere when the half sizes are equal); a body
        with another surface overrides this method.

        Parameters
        ----------
        rec : rerun.RecordingStream
        entity : str
            Entity path of the body (its Transform3D is logged there).
        color : tuple of 3 ints
            RGB, 0-255.

        Returns
        -------
        list of str
            The entity paths logged.
        """
        from ..recording import draw_shape
        return draw_shape(self, rec, entity, color)

    def support_extent(self) -> float:
        """A length scale of the body, m (largest half size); used for tolerances."""
        return float(max(self.shape()["half_sizes"]))

    # -- invariants --------------------------------------------------------
    def params(self) -> dict:
        """The body's parameters as plain numbers (for summaries and JSON)."""
        return {"mass": self.mass, "inertia": self.inertia.tolist(), "r_cm": self.r_cm.tolist()}

    def __eq__(self, other):
        return type(self) is type(other) and self.params() == other.params()

    def __hash__(self):
        return hash((type(self).__name__, repr(self.params())))
