"""The assembled unified system against the paper's equations as printed.

An independent, symbolic implementation of eqs (8), (12)-(15), (18)-(20),
(25)-(27), (30)-(47) and (50)-(54) -- the 1-2-3 angles, the ellipsoid's
contact point, the kinematic differential equations, W, X, Q, the rows of Y,
Z, R -- written with sympy straight from the text, lambdified, and compared
entry by entry with ``UnifiedSystem.assemble`` (quaternions, a contact
Jacobian, ``R = -Jdot u``) at random states.  The time derivatives of s and C
in eqs (37), (46), (47) are taken symbolically through q-dot of eqs (18)-(20).

The source text garbles two labels: eqs (34), (35) print "Y21", "Y31" for the
first row's u2, u3 coefficients; they are Y12 and Y13 here (the row is eq. 25).
"""

import math

import numpy as np
import pytest
import sympy as sp

import multifric as mf
from multifric.laws import Phase
from multifric.rotation import quat_from_euler123
from multifric.system import BODY_STATES, UnifiedSystem

q1, q2, q3 = sp.symbols("q1 q2 q3")
u = sp.symbols("u1:7")
a, b, c, h, M, g = sp.symbols("a b c h M g")
I11, I22, I33, I23 = sp.symbols("I11 I22 I33 I23")
mu_k, eps_v, v02, v03 = sp.symbols("mu_k eps_v v02 v03")

# eq. (8)
C = sp.Matrix([
    [sp.cos(q2) * sp.cos(q3), -sp.sin(q3) * sp.cos(q2), sp.sin(q2)],
    [sp.sin(q3) * sp.cos(q1) + sp.sin(q1) * sp.sin(q2) * sp.cos(q3),
     sp.cos(q1) * sp.cos(q3) - sp.sin(q1) * sp.sin(q2) * sp.sin(q3), -sp.sin(q1) * sp.cos(q2)],
    [sp.sin(q1) * sp.sin(q3) - sp.sin(q2) * sp.cos(q1) * sp.cos(q3),
     sp.sin(q1) * sp.cos(q3) + sp.sin(q2) * sp.sin(q3) * sp.cos(q1), sp.cos(q1) * sp.cos(q2)],
])
C11, C12, C13 = C[0, 0], C[0, 1], C[0, 2]
# eqs (12)-(15)
lam = -1 / sp.sqrt((a * C11) ** 2 + (b * C12) ** 2 + (c * C13) ** 2)
s1, s2, s3 = a**2 * C11 * lam, b**2 * C12 * lam, c**2 * C13 * lam
# eqs (18)-(20)
qd = [(u[0] * sp.cos(q3) - u[1] * sp.sin(q3)) / sp.cos(q2),
      u[0] * sp.sin(q3) + u[1] * sp.cos(q3),
      (-u[0] * sp.cos(q3) + u[1] * sp.sin(q3)) * sp.tan(q2) + u[2]]


def ddt(expr):
    return sum(sp.diff(expr, q) * d for q, d in zip((q1, q2, q3), qd))


sd1, sd2, sd3 = ddt(s1), ddt(s2), ddt(s3)
H = h + s1


def cd(i, j):
    return ddt(C[i - 1, j - 1])


def Ci(i, j):
    return C[i - 1, j - 1]


W = sp.Matrix([[I11, 0, 0, 0, 0, 0], [0, I22, I23, 0, 0, 0], [0, I23, I33, 0, 0, 0],
               [0, 0, 0, M, 0, 0], [0, 0, 0, 0, M, 0], [0, 0, 0, 0, 0, M]])      # eq. (30)
X = sp.Matrix([                                                                 # eq. (31)
    [s3 * Ci(1, 2) - s2 * Ci(1, 3), s3 * Ci(2, 2) - s2 * Ci(2, 3), s3 * Ci(3, 2) - s2 * Ci(3, 3)],
    [-s3 * Ci(1, 1) + H * Ci(1, 3), -s3 * Ci(2, 1) + H * Ci(2, 3), -s3 * Ci(3, 1) + H * Ci(3, 3)],
    [s2 * Ci(1, 1) - H * Ci(1, 2), s2 * Ci(2, 1) - H * Ci(2, 2), s2 * Ci(3, 1) - H * Ci(3, 2)],
    [-1, 0, 0], [0, -1, 0], [0, 0, -1]])
U1, U2, U3 = u[0], u[1], u[2]
Q = sp.Matrix([                                                                 # eq. (32)
    I22 * U2 * U3 + I23 * U3**2 - I23 * U2**2 - I33 * U2 * U3,
    -U1 * (I11 * U3 - I23 * U2 - I33 * U3),
    U1 * (I11 * U2 - I22 * U2 - I23 * U3),
    -M * g, 0, 0])


def Yrow(r):
    """Row r (1: normal eqs 33-36; 2, 3: sticking eqs 38-45) of the constraint (25)-(27)."""
    row = [s2 * Ci(r, 3) - s3 * Ci(r, 2), s3 * Ci(r, 1) - H * Ci(r, 3),
           -s2 * Ci(r, 1) + H * Ci(r, 2), 0, 0, 0]
    row[2 + r] = 1
    return row


def Rrow(r):
    """eqs (37), (46), (47)."""
    return ((Ci(r, 1) * sd2 + s2 * cd(r, 1) - Ci(r, 2) * sd1 - H * cd(r, 2)) * U3
            - (Ci(r, 3) * sd2 + s2 * cd(r, 3) - Ci(r, 2) * sd3 - s3 * cd(r, 2)) * U1
            - (Ci(r, 1) * sd3 + s3 * cd(r, 1) - Ci(r, 3) * sd1 - H * cd(r, 3)) * U2)


Y = sp.Matrix([Yrow(1), Yrow(2), Yrow(3)])
R_stick = sp.Matrix([Rrow(1), Rrow(2), Rrow(3)])
# eqs (50)-(54): the slip velocity's n2, n3 components are rows 2, 3 of (26)-(27)
vB = [sum(Y[r, j] * u[j] for j in range(6)) for r in (1, 2)]
speed = sp.sqrt(vB[0] ** 2 + vB[1] ** 2)
Z21 = mu_k * (vB[0] + eps_v * v02) / (speed + eps_v)
Z31 = mu_k * (vB[1] + eps_v * v03) / (speed + eps_v)

ARGS = (q1, q2, q3, *u, a, b, c, h, M, g, I11, I22, I33, I23, mu_k, eps_v, v02, v03)
f_W, f_X, f_Q, f_Y, f_R = (sp.lambdify(ARGS, m, "numpy") for m in (W, X, Q, Y, R_stick))
f_Z = sp.lambdify(ARGS, sp.Matrix([Z21, Z31]), "numpy")


def random_case(rng):
    ax = rng.uniform(0.02, 0.3, 3)
    hh = rng.uniform(-0.5, 0.5) * ax[0]
    mass = rng.uniform(0.5, 3.0)
    d = rng.uniform(1e-4, 2e-3, 3)
    d[2] = rng.uniform(abs(d[0] - d[1]) + 1e-5, d[0] + d[1])  # triangle inequality
    # principal axes turned about b1 by th: b1 stays principal, I23 != 0 (as the rattleback)
    th = rng.uniform(-0.5, 0.5)
    Rt = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    I = np.zeros((3, 3))
    I[0, 0] = d[0]
    I[1:, 1:] = Rt @ np.diag(d[1:]) @ Rt.T
    q = rng.uniform(-1.2, 1.2, 3)
    uu = rng.normal(0, 3, 6)
    return ax, hh, mass, I, q, uu


def our_system(ax, hh, mass, I, q, uu, law):
    body = mf.bodies.Ellipsoid(a=ax[0], b=ax[1], c=ax[2], h=hh, mass=mass, inertia=I)
    sc = mf.Scene(g=9.81)
    sc.add(body, law, quaternion=quat_from_euler123(*q), omega=uu[:3], velocity=tuple(uu[3:]))
    sysm = UnifiedSystem(sc, beta=0.0, formulation="unified")
    y = np.zeros(BODY_STATES + 1)
    y[0:4] = quat_from_euler123(*q)
    y[4:10] = uu
    return sysm, y


@pytest.mark.parametrize("seed", range(12))
def test_matrices_equal_the_printed_equations(seed):
    rng = np.random.default_rng(seed)
    ax, hh, mass, I, q, uu = random_case(rng)
    v0 = rng.normal(size=2)
    v0 /= np.linalg.norm(v0)
    eps = 10.0 ** rng.uniform(-6, -1)
    args = (*q, *uu, *ax, hh, mass, 9.81, I[0, 0], I[1, 1], I[2, 2], I[1, 2], 0.4, eps, *v0)
    W_, X_, Q_, Y_, R_ = (np.array(f(*args), float).reshape(-1) for f in (f_W, f_X, f_Q, f_Y, f_R))
    W_, X_, Y_ = W_.reshape(6, 6), X_.reshape(6, 3), Y_.reshape(3, 6)
    scale = 1.0 + np.abs(np.r_[Q_, R_]).max()

    # sticking (Rolling): rows of eqs 33-47
    sysm, y = our_system(ax, hh, mass, I, q, uu, mf.laws.Rolling())
    A, bb = sysm.assemble(y, sysm.kinematics(y), (Phase("stick"),))
    np.testing.assert_allclose(A[:6, :6], W_, rtol=0, atol=1e-15)
    np.testing.assert_allclose(A[:6, 6:], X_, rtol=0, atol=1e-13)
    np.testing.assert_allclose(A[6:, :6], Y_, rtol=0, atol=1e-13)
    np.testing.assert_allclose(A[6:, 6:], 0.0, atol=0)
    np.testing.assert_allclose(bb, np.r_[Q_, R_], rtol=0, atol=1e-11 * scale)

    # transition (continuous law with v0): eqs 50-54, rows of Y zero, Z as printed
    law = mf.laws.TwoPhase(mu_s=0.5, mu_k=0.4, eps_v=eps)
    sysm, y = our_system(ax, hh, mass, I, q, uu, law)
    ph = Phase("transition", (0.0, v0[0], v0[1]))
    A, bb = sysm.assemble(y, sysm.kinematics(y), (ph,))
    Zc = np.array(f_Z(*args), float).reshape(2)
    np.testing.assert_allclose(A[7:, :6], 0.0, atol=0)
    np.testing.assert_allclose(A[7:, 6], Zc, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(A[7:, 7:], np.eye(2), atol=0)
    np.testing.assert_allclose(bb[7:], 0.0, atol=0)
    np.testing.assert_allclose(bb[6], R_[0], rtol=0, atol=1e-11 * scale)


def test_paper_initial_state_rolls():
    # eqs (25)-(27) as printed vanish at the paper's rattleback initial speeds
    args = (0.0, math.radians(0.5), math.radians(-0.5), 5, 0, 0, 0.0007415, -0.001956, 0.08693,
            0.02, 0.2, 0.03, 0.01, 1.0, 9.81, 1.7e-3, 2e-4, 1.6e-3, 2e-5, 0.8, 1e-5, 0, 0)
    Y_ = np.array(f_Y(*args), float).reshape(3, 6)
    v = Y_ @ np.array(args[3:9])
    # printed to 4 significant figures: the residual is that rounding, at most
    # half a unit in u6's last printed digit (5e-6 m/s)
    assert np.max(np.abs(v)) < 5e-6
