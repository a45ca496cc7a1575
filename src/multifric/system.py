"""The unified friction formulation, eq. (3)/(28): assembler and solver.

For ``nb`` bodies and ``nc`` contacts the unknowns are
``[udot (6 nb); F (3 nc)]`` with ``F_k = (tau1, tau2, tau3)`` the ground-frame
measure numbers of contact k's force (eq. 22, tau1 normal).  The matrix is

.. code-block:: text

    [ W  X ] [udot]   [Q]      W = blockdiag(I_i, M_i 1)          (eq. 30)
    [ Y  Z ] [ F  ] = [R]      X = -J^T per contact               (eq. 31)
                               Q = (-omega x I omega, -M g n1)     (eq. 32)

and each contact owns three rows of Y, Z, R: the normal-contact row
(eqs 33-37, the same in every phase) and two rows its law supplies for its
current phase (sticking eqs 38-47, continuous eqs 50-54).  Nothing else
changes between phases.

State vector ``y`` (shape ``(12 nb + nc,)``; there is no layout class, the
offsets below are used directly, ``BODY_STATES = 12``).  Body ``i`` owns
``y[12 i : 12 i + 12]``:

.. code-block:: text

    offset  0..3   orientation quaternion (w, x, y, z); C of eq. (7) = quat_to_C(q)
    offset  4..6   u1..u3: angular velocity, body-frame measure numbers, rad/s (eq. 16)
    offset  7..9   u4..u6: mass-centre velocity, ground frame (n1 up), m/s (eq. 17)
    offset 10..11  x2, x3: mass-centre horizontal position (n2, n3), m

followed by one number per contact ``k`` at ``y[12 nb + k]``
(:meth:`UnifiedSystem.E_diss_index`): the energy dissipated by friction so
far, J.  The mass centre's height is not a state: the contact constraint
fixes it from the orientation.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import SimulationError
from . import _aot
from . import _kernel as _K
from .kinematics import body_descriptor, kin_from_row


__all__ = ["UnifiedSystem", "BODY_STATES", "FORMULATIONS"]

BODY_STATES = 12  # quaternion 4, u 6, horizontal position 2


_FORMS = {"unified": _K.FORM_UNIFIED, "reduced": _K.FORM_REDUCED}
FORMULATIONS = tuple(_FORMS)


def _law_row(law, phase):
    """Kernel ``lp`` row of ``law`` in ``phase``, or None when it has no descriptor."""
    spec = law.numeric_rows(phase)
    if spec is None:
        return None
    row = np.zeros(_K.LP_SIZE)
    if spec[0] == "stick":
        row[0] = _K.ROWS_STICK
    elif spec[0] == "directed":
        _, mu, a, b, eps, v0 = spec
        row[0] = _K.ROWS_DIRECTED
        row[1:5] = mu, a, b, eps
        if v0 is not None:
            row[5], row[6] = v0[1], v0[2]
    elif spec[0] == "formula":  # the law's compiled slip_formula (multifric.plugin)
        from .plugin import NC, compiled_law_formula
        info = compiled_law_formula(type(law))
        c = np.asarray(spec[1], dtype=float).ravel()
        if info is None or c.size > NC:
            raise ValueError(f"{type(law).__name__}: a 'formula' row needs slip_formula and "
                             f"at most {NC} parameters")
        row[0] = _K.ROWS_FORMULA
        row[_K.LP_ADDR] = float(info.address)  # < 2**53: exact in a double
        row[_K.LP_C:_K.LP_C + c.size] = c
    else:
        raise ValueError(f"{type(law).__name__}.numeric_rows: unknown descriptor {spec[0]!r}")
    return row


class ContactView:
    """What a law's event function sees of one contact at one state (lazy)."""

    __slots__ = ("system", "y", "phases", "k", "kin", "tau", "v_t", "speed", "_stick_tau", "t",
                 "_raw")

    def __init__(self, system, t, y, phases, k, kins, tau, raw=None):
        self.system, self.t, self.y, self.phases, self.k = system, t, y, phases, k
        self.kin = kins[k]
        self.tau = tau[3 * k:3 * k + 3]
        v = self.kin.v_c
        self.v_t = np.array([0.0, v[1], v[2]])
        self.speed = math.hypot(v[1], v[2])
        self._stick_tau = None
        self._raw = raw

    def stick_tau(self):
        """Contact force (tau1, tau2, tau3), N, if this contact were sticking now."""
        if self._stick_tau is None:
            sysm = self.system
            if self._raw is not None:
                i = sysm.contact_body[self.k]
                x = np.empty(9)
                A = np.empty((9, 9))
                lp = np.zeros(_K.LP_SIZE)  # ROWS_STICK
                ok = _aot.E.solve_body(self.y, BODY_STATES * i, sysm._bp[i], lp, self._raw[i],
                                       sysm.g, sysm.form, x, A)
                if not ok:
                    raise SimulationError("singular system",
                                          "the sticking system (28) is singular")
                self._stick_tau = x[6:9]
            else:
                from .laws.base import Phase
                ph = list(self.phases)
                ph[self.k] = Phase("stick")
                _, tau = sysm.solve(sysm.kinematics(self.y), ph, self.y)
                self._stick_tau = tau[3 * self.k:3 * self.k + 3]
        return self._stick_tau


class UnifiedSystem:
    """Assemble and solve eq. (28) for a :class:`~multifric.scene.Scene`.

    The arithmetic is the compiled kernel :mod:`multifric._kernel`; this class
    packs the scene into its flat arrays (bodies and laws describe themselves
    with :meth:`~multifric.bodies.Body.numeric` and
    :meth:`~multifric.laws.FrictionLaw.numeric_rows`; those that do not are
    called from Python for their contact point or rows).

    Parameters
    ----------
    scene : Scene
    beta : float, default 10
        Drift damping of the velocity constraints, 1/s: rows read
        ``J udot = -Jdot u - beta J u``, so round-off in ``J u`` decays
        instead of accumulating.  On the constraint the term is zero.
    quat_gain : float, default 10
        Pull of the quaternion back to the unit sphere, 1/s.
    formulation : {"reduced", "unified"}
        ``"unified"``: the full system (28), 9 unknowns per contact.
        ``"reduced"`` (default): Sec. VI -- slipping contacts with tau2, tau3
        eliminated (eqs 55-57, 7 unknowns), sticking contacts by Kane's
        method (3 x 3 in u1..u3).  Same results to round-off.

    Attributes
    ----------
    W_inv : ndarray (6 nb, 6 nb), read-only
        Inverse of the mass matrix W of eq. (28), 1/kg and 1/(kg m^2) blocks.
        Remembered by value and shared by every system built from an equal W
        (a sweep builds the same one per run): read it, copy it to modify it.
    """

    def __init__(self, scene, beta: float = 10.0, quat_gain: float = 10.0,
                 formulation: str = "reduced"):
        if formulation not in _FORMS:
            from .errors import ParameterError
            raise ParameterError("formulation", formulation, f"must be one of {FORMULATIONS}")
        self.scene = scene
        self.bodies = [pl.body for pl in scene.placements]
        self.laws = [pl.law for pl in scene.placements]
        self.contact_body = list(range(len(self.bodies)))  # one ground contact per body
        self.nb = len(self.bodies)
        self.nc = len(self.laws)
        self.nu = 6 * self.nb
        self.n = self.nu + 3 * self.nc
        self.ny = BODY_STATES * self.nb + self.nc
        self.g = float(scene.g)
        self.beta = float(beta)
        self.quat_gain = float(quat_gain)
        self.formulation = formulation
        self.form = _FORMS[formulation]
        W = np.zeros((self.nu, self.nu))
        for i, b in enumerate(self.bodies):
            W[6 * i:6 * i + 3, 6 * i:6 * i + 3] = b.inertia
            for c in range(6 * i + 3, 6 * i + 6):   # M 1 (the zeros are W's)
                W[c, c] = b.mass
        self.W = W
        self.W_inv = _inverse(W)
        self.nfev = 0
        self._bp = np.array([body_descriptor(b) for b in self.bodies]).reshape(self.nb, _K.BP_SIZE)
        self._py_bodies = [i for i in range(self.nb) if self._bp[i, 0] == _K.BODY_GIVEN]
        self._sp = np.zeros((self.nb, 6))
        self._kin = np.zeros((self.nb, _K.KIN_SIZE))
        self._x = np.zeros((self.nb, 9))
        self._lp_cache = {}

    # ---- state access ----------------------------------------------------
    def body_slice(self, i):
        return slice(BODY_STATES * i, BODY_STATES * (i + 1))

    def u(self, y, i):
        o = BODY_STATES * i
        return y[o + 4:o + 10]

    def E_diss_index(self, k):
        return BODY_STATES * self.nb + k

    # ---- kernel plumbing -------------------------------------------------
    def law_rows_array(self, phases):
        """``(lp, python_contacts)``: the kernel's law rows for ``phases`` (cached)."""
        key = tuple(phases)
        hit = self._lp_cache.get(key)
        if hit is None:
            lp = np.zeros((self.nc, _K.LP_SIZE))
            py = []
            for k, law in enumerate(self.laws):
                row = _law_row(law, key[k])
                if row is None:
                    lp[k, 0] = _K.ROWS_GIVEN
                    py.append(k)
                else:
                    lp[k] = row
            hit = (lp, tuple(py))
            if len(self._lp_cache) > 256:
                self._lp_cache.clear()
            self._lp_cache[key] = hit
        return hit

    def _python_contact_points(self, y):
        """Contact points of bodies without a compiled formula, into self._sp."""
        nd = np.empty(6)
        for i in self._py_bodies:
            _K.normal_rate(y, BODY_STATES * i, nd)
            s, sdot = self.bodies[i].contact_point(nd[:3].copy(), nd[3:].copy())
            self._sp[i, :3] = s
            self._sp[i, 3:] = sdot

    def _python_rows(self, lp, py, phases, kin):
        """Rows of laws without a descriptor, evaluated in Python, into a copy of lp."""
        lp = lp.copy()
        for k in py:
            i = self.contact_body[k]
            Y, Z, R = self.laws[k].rows(phases[k], kin_from_row(kin[i]))
            lp[k, 7:19] = np.asarray(Y, dtype=float).ravel()
            lp[k, 19:25] = np.asarray(Z, dtype=float).ravel()
            lp[k, 25:27] = R
        return lp

    def _raise(self, err, phases):
        if err > 0:
            raise SimulationError(
                "singular system",
                f"the unified system (28) is singular in phases {[str(p) for p in phases]}")
        raise SimulationError("nan", "the unified system (28) gave non-finite values")

    def evaluate_raw(self, y, phases, kin=None, x=None):
        """Kernel arrays ``(kin (nb, KIN_SIZE), x (nb, 9))`` at ``y``: x = [udot; tau]."""
        kin = np.empty((self.nb, _K.KIN_SIZE)) if kin is None else kin
        x = np.empty((self.nb, 9)) if x is None else x
        lp, py = self.law_rows_array(phases)
        if self._py_bodies:
            self._python_contact_points(y)
        if py:
            _K.kin_all(y, self._bp, self._sp, self.beta, kin)
            lp = self._python_rows(lp, py, phases, kin)
            err = _K.solve_all(y, self._bp, lp, kin, self.g, self.form, x)
        else:
            err = _aot.E.evaluate(y, self._bp, lp, self._sp, self.g, self.beta, self.form, kin, x)
        if err:
            self._raise(err, phases)
        if not np.isfinite(x).all():
            self._raise(-1, phases)
        return kin, x

    # ---- stages ----------------------------------------------------------
    def kinematics(self, y):
        """Position and velocity stages for every contact: list of ContactKinematics."""
        kin = np.empty((self.nb, _K.KIN_SIZE))
        if self._py_bodies:
            self._python_contact_points(y)
        # the kinematics stage of the kernel's evaluate (its solve, with sticking rows, is
        # not used: kin does not depend on lp): one compiled entry point shared with
        # evaluate_raw instead of a second one to compile and load (issue 13)
        _aot.E.evaluate(np.asarray(y, dtype=float), self._bp, np.zeros((self.nb, _K.LP_SIZE)),
                        self._sp, self.g, self.beta, self.form, kin, np.empty((self.nb, 9)))
        return [kin_from_row(kin[i]) for i in self.contact_body]

    def assemble(self, y, kins, phases):
        """The matrix and right side of eq. (28): ``A (n, n), b (n,)``.

        Unknowns ordered ``[udot (6 nb); F (3 nc)]`` as documented above.
        """
        n, nu = self.n, self.nu
        A = np.zeros((n, n))
        b = np.zeros(n)
        raw = np.array([_kin_row(kn) for kn in kins]).reshape(self.nc, _K.KIN_SIZE)
        lp, py = self.law_rows_array(phases)
        if py:
            lp = self._python_rows(lp, py, phases, raw)
        Ab = np.empty((9, 9))
        bb = np.empty(9)
        y = np.asarray(y, dtype=float)
        for k, i in enumerate(self.contact_body):
            _K.assemble_body(y, BODY_STATES * i, self._bp[i], lp[k], raw[k], self.g, Ab, bb)
            cu = slice(6 * i, 6 * i + 6)
            r0 = nu + 3 * k
            cf = slice(r0, r0 + 3)
            A[cu, cu] = Ab[:6, :6]
            A[cu, cf] = Ab[:6, 6:]
            A[cf, cu] = Ab[6:, :6]
            A[cf, cf] = Ab[6:, 6:]
            b[cu] = bb[:6]
            b[cf] = bb[6:]
        return A, b

    def solve(self, kins, phases, y):
        """Solve eq. (28) (in this system's formulation): ``udot (6 nb,)``, ``tau (3 nc,)``."""
        raw = np.array([_kin_row(kn) for kn in kins]).reshape(self.nc, _K.KIN_SIZE)
        lp, py = self.law_rows_array(phases)
        if py:
            lp = self._python_rows(lp, py, phases, raw)
        x = np.empty((self.nb, 9))
        err = _K.solve_all(np.asarray(y, dtype=float), self._bp, lp, raw, self.g, self.form, x)
        if err:
            self._raise(err, phases)
        if not np.isfinite(x).all():
            self._raise(-1, phases)
        return x[:, :6].ravel(), x[:, 6:].ravel()

    def evaluate(self, y, phases):
        """Kinematics, accelerations and forces at state ``y``."""
        kin, x = self.evaluate_raw(np.asarray(y, dtype=float), phases)
        return [kin_from_row(kin[i]) for i in self.contact_body], x[:, :6].ravel(), x[:, 6:].ravel()

    def rhs(self, t, y, phases):
        """State derivative (the integrator's right-hand side)."""
        self.nfev += 1
        dy = np.empty(self.ny)
        lp, py = self.law_rows_array(phases)
        if py or self._py_bodies:
            kin, x = self.evaluate_raw(y, phases, self._kin, self._x)
            err = _K.finish_rhs(y, kin, x, self.quat_gain, dy)
        else:
            # contiguous: scipy's Radau and BDF difference the Jacobian on strided columns
            err = _aot.E.rhs(np.ascontiguousarray(y, dtype=float), self._bp, lp, self._sp,
                             self.g, self.beta, self.quat_gain, self.form, dy, self._kin,
                             self._x)
        if err:
            self._raise(err, phases)
        return dy

    def rhs_function(self, phases):
        """A fast ``f(t, y) -> dy`` for fixed phases (counts nfev like :meth:`rhs`)."""
        lp, py = self.law_rows_array(phases)
        if py or self._py_bodies:
            return lambda t, y: self.rhs(t, y, phases)
        bp, sp, g, beta, qg, form = self._bp, self._sp, self.g, self.beta, self.quat_gain, self.form
        kin, x, ny, krhs = self._kin, self._x, self.ny, _aot.E.rhs
        ascontig = np.ascontiguousarray

        def f(t, y):
            self.nfev += 1
            dy = np.empty(ny)
            # contiguous (a no-op but for scipy's Radau/BDF Jacobian columns), so that the
            # ahead-of-time kernel's one signature takes every call (multifric._aot)
            err = krhs(ascontig(y, dtype=float), bp, lp, sp, g, beta, qg, form, dy, kin, x)
            if err:
                self._raise(err, phases)
            return dy
        return f

    # ---- derived quantities ----------------------------------------------
    def energy(self, y, kins=None):
        """Total mechanical energy (kinetic + gravitational), J."""
        if kins is None:
            kins = self.kinematics(y)
        E = 0.0
        for k, i in enumerate(self.contact_body):
            body = self.bodies[i]
            o = BODY_STATES * i
            w = y[o + 4:o + 7]
            v = y[o + 7:o + 10]
            E += 0.5 * w @ body.inertia @ w + 0.5 * body.mass * v @ v
            E += body.mass * self.g * kins[k].height
        return E

    def views(self, t, y, phases):
        y = np.asarray(y, dtype=float)
        kin, x = self.evaluate_raw(y, phases)
        kins = [kin_from_row(kin[i]) for i in self.contact_body]
        tau = x[:, 6:].ravel()
        return [ContactView(self, t, y, phases, k, kins, tau, kin) for k in range(self.nc)]

    def project_to_stick(self, y, k):
        """Remove contact k's slip by the smallest impulse (mass-matrix metric).

        Returns the projected state and the kinetic energy removed, J.
        """
        kins = self.kinematics(y)
        i = self.contact_body[k]
        cu = slice(6 * i, 6 * i + 6)
        J = kins[k].J
        Wi = self.W_inv[cu, cu]
        u = y[BODY_STATES * i + 4:BODY_STATES * i + 10]
        r = J @ u
        G = J @ Wi @ J.T
        lam = np.linalg.solve(G, r)
        du = -Wi @ J.T @ lam
        y2 = y.copy()
        y2[BODY_STATES * i + 4:BODY_STATES * i + 10] = u + du
        dE = 0.5 * float(r @ lam)
        return y2, dE

    def project_normal(self, y, k, kins=None):
        """Remove contact k's normal speed only (for ``project=True`` starts).

        ``kins``: :meth:`kinematics` at ``y`` if the caller has it (not recomputed)."""
        if kins is None:
            kins = self.kinematics(y)
        i = self.contact_body[k]
        cu = slice(6 * i, 6 * i + 6)
        J = kins[k].J[:1]
        Wi = self.W_inv[cu, cu]
        u = y[BODY_STATES * i + 4:BODY_STATES * i + 10]
        lam = np.linalg.solve(J @ Wi @ J.T, J @ u)
        y2 = y.copy()
        y2[BODY_STATES * i + 4:BODY_STATES * i + 10] = u - Wi @ J.T @ lam
        return y2


_INV_CACHE = {}


def _inverse(W):
    """``np.linalg.inv(W)``, remembered by the bytes of W (the mass matrix of a
    scene's bodies; a sweep builds the same one for every run).  A read-only
    array: systems built from equal matrices share it."""
    key = (W.shape, W.tobytes())
    Wi = _INV_CACHE.get(key)
    if Wi is None:
        Wi = np.linalg.inv(W)
        Wi.setflags(write=False)
        if len(_INV_CACHE) > 64:
            _INV_CACHE.clear()
        _INV_CACHE[key] = Wi
    return Wi


def _kin_row(kn) -> np.ndarray:
    """Pack a :class:`ContactKinematics` into a kernel kinematics record."""
    raw = np.empty(_K.KIN_SIZE)
    raw[0:9] = np.asarray(kn.C).ravel()
    raw[9:12], raw[12:15], raw[15:18] = kn.s, kn.sdot, kn.p
    raw[18:27] = np.asarray(kn.J)[:, :3].ravel()
    raw[27:30], raw[30:33] = kn.v_c, kn.bias
    raw[33] = kn.height
    return raw
