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

State vector layout (``StateLayout``): per body 12 numbers
``[quaternion (w, x, y, z), u1..u6, x2, x3]`` (x2, x3 the mass centre's
horizontal position, m), then per contact one number, the energy dissipated
by friction so far (J).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import SimulationError
from .kinematics import contact_kinematics
from .rotation import quat_derivative, quat_to_C

__all__ = ["UnifiedSystem", "BODY_STATES"]

BODY_STATES = 12  # quaternion 4, u 6, horizontal position 2


class ContactView:
    """What a law's event function sees of one contact at one state (lazy)."""

    __slots__ = ("system", "y", "phases", "k", "kin", "tau", "v_t", "speed", "_stick_tau", "t")

    def __init__(self, system, t, y, phases, k, kins, tau):
        self.system, self.t, self.y, self.phases, self.k = system, t, y, phases, k
        self.kin = kins[k]
        self.tau = tau[3 * k:3 * k + 3]
        v = self.kin.v_c
        self.v_t = np.array([0.0, v[1], v[2]])
        self.speed = math.hypot(v[1], v[2])
        self._stick_tau = None

    def stick_tau(self):
        """Contact force (tau1, tau2, tau3), N, if this contact were sticking now."""
        if self._stick_tau is None:
            from .laws.base import Phase
            ph = list(self.phases)
            ph[self.k] = Phase("stick")
            _, tau = self.system.solve(self.system.kinematics(self.y), ph, self.y)
            self._stick_tau = tau[3 * self.k:3 * self.k + 3]
        return self._stick_tau


class UnifiedSystem:
    """Assemble and solve eq. (28) for a :class:`~multifric.scene.Scene`.

    Parameters
    ----------
    scene : Scene
    beta : float, default 10
        Drift damping of the velocity constraints, 1/s: rows read
        ``J udot = -Jdot u - beta J u``, so round-off in ``J u`` decays
        instead of accumulating.  On the constraint the term is zero.
    quat_gain : float, default 10
        Pull of the quaternion back to the unit sphere, 1/s.
    """

    def __init__(self, scene, beta: float = 10.0, quat_gain: float = 10.0):
        self.scene = scene
        self.bodies = [pl.body for pl in scene.placements]
        self.laws = [pl.law for pl in scene.placements]
        self.contact_body = list(range(len(self.bodies)))  # one ground contact per body
        self.nb = len(self.bodies)
        self.nc = len(self.laws)
        self.nu = 6 * self.nb
        self.n = self.nu + 3 * self.nc
        self.ny = BODY_STATES * self.nb + self.nc
        self.g = scene.g
        self.beta = beta
        self.quat_gain = quat_gain
        W = np.zeros((self.nu, self.nu))
        for i, b in enumerate(self.bodies):
            W[6 * i:6 * i + 3, 6 * i:6 * i + 3] = b.inertia
            W[6 * i + 3:6 * i + 6, 6 * i + 3:6 * i + 6] = np.eye(3) * b.mass
        self.W = W
        self.W_inv = np.linalg.inv(W)
        self.nfev = 0

    # ---- state access ----------------------------------------------------
    def body_slice(self, i):
        return slice(BODY_STATES * i, BODY_STATES * (i + 1))

    def u(self, y, i):
        o = BODY_STATES * i
        return y[o + 4:o + 10]

    def E_diss_index(self, k):
        return BODY_STATES * self.nb + k

    # ---- stages ----------------------------------------------------------
    def kinematics(self, y):
        """Position and velocity stages for every contact: list of ContactKinematics."""
        kins = []
        for k, i in enumerate(self.contact_body):
            o = BODY_STATES * i
            C = quat_to_C(y[o:o + 4])
            kins.append(contact_kinematics(self.bodies[i], C, y[o + 4:o + 7], y[o + 7:o + 10],
                                           self.beta))
        return kins

    def assemble(self, y, kins, phases):
        """The matrix and right side of eq. (28): ``A (n, n), b (n,)``."""
        n, nu = self.n, self.nu
        A = np.zeros((n, n))
        b = np.zeros(n)
        A[:nu, :nu] = self.W
        for i, body in enumerate(self.bodies):
            o = BODY_STATES * i
            w0, w1, w2 = y[o + 4], y[o + 5], y[o + 6]
            h0, h1, h2 = body.inertia @ y[o + 4:o + 7]
            b[6 * i] = w2 * h1 - w1 * h2       # Q = -omega x I omega, eq. (32)
            b[6 * i + 1] = w0 * h2 - w2 * h0
            b[6 * i + 2] = w1 * h0 - w0 * h1
            b[6 * i + 3] = -body.mass * self.g
        for k, i in enumerate(self.contact_body):
            kin = kins[k]
            r0 = nu + 3 * k
            cu = slice(6 * i, 6 * i + 6)
            A[cu, r0:r0 + 3] = -kin.J.T          # X, eq. (31)
            A[r0, cu] = kin.J[0]                 # normal row of Y, eqs (33)-(36)
            b[r0] = -kin.bias[0]                 # R1, eq. (37)
            Y2, Z2, R2 = self.laws[k].rows(phases[k], kin)
            A[r0 + 1:r0 + 3, cu] = Y2
            A[r0 + 1:r0 + 3, r0:r0 + 3] = Z2
            b[r0 + 1:r0 + 3] = R2
        return A, b

    def solve(self, kins, phases, y):
        """Solve eq. (28): returns ``udot (6 nb,)`` and ``tau (3 nc,)``."""
        A, b = self.assemble(y, kins, phases)
        try:
            x = np.linalg.solve(A, b)
        except np.linalg.LinAlgError:
            raise SimulationError(
                "singular system",
                f"the unified system (28) is singular in phases {[str(p) for p in phases]}",
            ) from None
        if not np.all(np.isfinite(x)):
            raise SimulationError("nan", "the unified system (28) gave non-finite values")
        return x[:self.nu], x[self.nu:]

    def evaluate(self, y, phases):
        """Kinematics, accelerations and forces at state ``y``."""
        kins = self.kinematics(y)
        udot, tau = self.solve(kins, phases, y)
        return kins, udot, tau

    def rhs(self, t, y, phases):
        """State derivative (the integrator's right-hand side)."""
        self.nfev += 1
        kins, udot, tau = self.evaluate(y, phases)
        dy = np.empty_like(y)
        for i in range(self.nb):
            o = BODY_STATES * i
            dy[o:o + 4] = quat_derivative(y[o:o + 4], y[o + 4:o + 7], self.quat_gain)
            dy[o + 4:o + 10] = udot[6 * i:6 * i + 6]
            dy[o + 10] = y[o + 8]
            dy[o + 11] = y[o + 9]
        for k in range(self.nc):
            F = tau[3 * k:3 * k + 3]
            v = kins[k].v_c
            dy[self.E_diss_index(k)] = -(F[1] * v[1] + F[2] * v[2])  # friction power, W
        return dy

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
        kins, udot, tau = self.evaluate(y, phases)
        return [ContactView(self, t, y, phases, k, kins, tau) for k in range(self.nc)]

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

    def project_normal(self, y, k):
        """Remove contact k's normal speed only (for ``project=True`` starts)."""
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
