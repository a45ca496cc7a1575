"""Hypothesis strategies and helpers shared by the property tests.

Random valid bodies (ellipsoids and spheres, inertia with products of inertia
whose principal moments satisfy the triangle inequality, mass centre off the
surface centre), orientations, angular velocities, slip velocities and
friction parameters (mu_s >= mu_k >= 0, eps_v > 0).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, settings
from hypothesis import strategies as st

import multifric as mf
from multifric.bodies import Ellipsoid, Sphere
from multifric.errors import SimulationError
from multifric.laws.base import Phase
from multifric.rotation import quat_to_C
from multifric.system import BODY_STATES, UnifiedSystem

G = 9.81


def n_sim_examples(divisor=5, floor=20):
    """Example count for the (slower) simulation properties.

    A fifth of the profile's, at least 20: under the CI profile (25) that is 20
    examples per property, each a valid start by construction (no ``assume``
    discards them; see ``pressed_start`` in test_simulation_properties.py).
    """
    return max(floor, settings.default.max_examples // divisor)


def fl(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def unit_quaternions(draw):
    """A unit quaternion built from three uniform numbers (Shoemake's method:
    uniform over rotations), so no draw is rejected."""
    u1, u2, u3 = (draw(fl(0.0, 1.0)) for _ in range(3))
    a, b = math.sqrt(1.0 - u1), math.sqrt(u1)
    q = np.array([a * math.sin(2 * math.pi * u2), a * math.cos(2 * math.pi * u2),
                  b * math.sin(2 * math.pi * u3), b * math.cos(2 * math.pi * u3)])
    return q / np.linalg.norm(q)


@st.composite
def inertias(draw, mass, length):
    """Central inertia R diag(I1, I2, I3) R^T with |I1 - I2| < I3 < I1 + I2 (strict)."""
    i1 = draw(fl(0.2, 1.0))
    i2 = draw(fl(0.2, 1.0))
    f = draw(fl(0.05, 0.95))
    i3 = abs(i1 - i2) + f * (i1 + i2 - abs(i1 - i2))
    R = quat_to_C(draw(unit_quaternions()))
    I = R @ np.diag([i1, i2, i3]) @ R.T * (0.2 * mass * length**2)
    return 0.5 * (I + I.T)


@st.composite
def bodies(draw, kind=None):
    kind = kind or draw(st.sampled_from(["ellipsoid", "sphere"]))
    mass = draw(fl(0.1, 10.0))
    if kind == "ellipsoid":
        a, b, c = (draw(fl(0.02, 0.3)) for _ in range(3))
        h = draw(fl(-0.5, 0.5)) * a
        L = max(a, b, c)
        return Ellipsoid(a=a, b=b, c=c, h=h, mass=mass, inertia=draw(inertias(mass, L)))
    r = draw(fl(0.02, 1.0))
    h = draw(fl(-0.5, 0.5)) * r
    return Sphere(radius=r, h=h, mass=mass, inertia=draw(inertias(mass, r)))


@st.composite
def ill_conditioned_bodies(draw):
    """Bodies built to make eq. (28) badly conditioned, all still valid.

    Mass 1e-2 .. 1e2 kg; inertia scale 1e-2 .. 10 M L^2 with principal-moment
    ratio down to 1e-4 and the third moment within 1e-6 of either triangle
    bound (rod- and disc-like); ellipsoid semi-axes spread over two decades
    (near-degenerate: needles and pancakes); mass-centre offset up to 0.999 of
    the limit |h| < a (or r).  cond(A) of eq. (28) then spans ~1e1 .. 1e12: wide
    enough to stress the solves, small enough that eps cond(A) << 1 keeps the
    forward-error check meaningful.
    """
    kind = draw(st.sampled_from(["ellipsoid", "sphere"]))
    mass = 10.0 ** draw(fl(-2.0, 2.0))
    if kind == "ellipsoid":
        a, b, c = (0.3 * 10.0 ** draw(fl(-2.0, 0.0)) for _ in range(3))
        L = max(a, b, c)
        lim = a
    else:
        L = lim = 10.0 ** draw(fl(-2.0, 0.0))
    h = draw(fl(-0.999, 0.999)) * lim
    i1, i2 = 1.0, 10.0 ** draw(fl(-4.0, 0.0))
    f = draw(st.sampled_from([1e-6, 0.5, 1.0 - 1e-6]))
    i3 = abs(i1 - i2) + f * (i1 + i2 - abs(i1 - i2))
    R = quat_to_C(draw(unit_quaternions()))
    I = R @ np.diag([i1, i2, i3]) @ R.T * (10.0 ** draw(fl(-2.0, 1.0)) * mass * L**2)
    I = 0.5 * (I + I.T)
    if kind == "ellipsoid":
        return Ellipsoid(a=a, b=b, c=c, h=h, mass=mass, inertia=I)
    return Sphere(radius=L, h=h, mass=mass, inertia=I)


@st.composite
def omegas(draw, body, scale=2.0):
    """Body-frame angular velocity, |component| <= scale sqrt(g / L) rad/s."""
    w = math.sqrt(G / body.support_extent())
    return np.array([draw(fl(-scale, scale)) * w for _ in range(3)])


@st.composite
def friction(draw):
    mu_k = draw(fl(0.0, 1.0))
    mu_s = mu_k + draw(fl(0.0, 1.0))
    eps_v = 10.0 ** draw(fl(-7.0, -2.0))
    return mu_s, mu_k, eps_v


def one_body_scene(body, law, quaternion, omega, velocity=None, g=G):
    sc = mf.Scene(g=g)
    sc.add(body, law, quaternion=quaternion, omega=omega, velocity=velocity)
    return sc


def state(scene):
    """(UnifiedSystem, initial y) of a one-body scene, quaternion normalised."""
    sysm = UnifiedSystem(scene)
    y = scene.initial_state()
    y[:4] /= np.linalg.norm(y[:4])
    return sysm, y


def solve_or_reject(sysm, y, phases):
    """Kinematics, udot, tau, A, b; rejects the example if the solve fails."""
    kins = sysm.kinematics(y)
    try:
        udot, tau = sysm.solve(kins, phases, y)
    except SimulationError:
        assume(False)
    A, b = sysm.assemble(y, kins, phases)
    return kins, udot, tau, A, b


def flow_derivative(sysm, y, phases, f, h=1e-6):
    """d/dt f(y(t)) along the flow of the unified system, central difference."""
    dy = sysm.rhs(0.0, y, phases)
    return (np.asarray(f(y + h * dy)) - np.asarray(f(y - h * dy))) / (2 * h)


def contact_velocity(sysm):
    return lambda yy: sysm.kinematics(yy)[0].v_c


def accel_scale(body, omega):
    """A scale of accelerations at the contact, m/s^2: g + |omega|^2 L."""
    return G + float(omega @ omega) * body.support_extent()


def rotate_about_normal(y, psi):
    """The one-body state y rotated by psi about the plane normal n1."""
    c, s = math.cos(psi), math.sin(psi)
    R = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    qR = np.array([math.cos(psi / 2), math.sin(psi / 2), 0.0, 0.0])
    y2 = y.copy()
    y2[0:4] = _qmul(qR, y[0:4])
    y2[7:10] = R @ y[7:10]
    y2[10:12] = R[1:, 1:] @ y[10:12]
    return y2, R


def _qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw])


