"""The paper API's default central inertias (bodies built without ``inertia=``) against an
independent quadrature of the solid's second moments (a mutation audit: every scene passes
``inertia=``, so a wrong default, e.g. a torus's 5/8 r^2 written 3/4 r^2, went unnoticed).

Product rules exact for these integrands to round-off: Gauss-Legendre in the radial and
polar coordinates (polynomials) and the trapezoid rule in the angles (trigonometric
polynomials of low degree).
"""

import numpy as np
import pytest

import multifric as mf


def _gl(n, a, b):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (b - a) * x + 0.5 * (b + a), 0.5 * (b - a) * w


def _trap(n):
    return np.arange(n) * 2 * np.pi / n, np.full(n, 2 * np.pi / n)


def _moments(points, dV, mass):
    """Central inertia (3, 3) of a uniform solid sampled at points (N, 3) with volumes dV."""
    V = dV.sum()
    rho = mass / V
    c = (points * dV[:, None]).sum(0) / V
    p = points - c
    I = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            I[i, j] = rho * np.sum(dV * ((p * p).sum(1) * (i == j) - p[:, i] * p[:, j]))
    return I


@pytest.mark.parametrize("R, r", [(0.1, 0.05), (0.05, 0.01)])
def test_torus_default_inertia_is_the_solid_torus(R, r):
    # axis b1: points (s sin phi, (R + s cos phi) cos th, (R + s cos phi) sin th),
    # dV = s (R + s cos phi) ds dphi dth
    s, ws = _gl(12, 0.0, r)
    ph, wp = _trap(16)
    th, wt = _trap(16)
    S, P, T = np.meshgrid(s, ph, th, indexing="ij")
    W = (ws[:, None, None] * wp[None, :, None] * wt[None, None, :]) * S * (R + S * np.cos(P))
    pts = np.stack([S * np.sin(P), (R + S * np.cos(P)) * np.cos(T),
                    (R + S * np.cos(P)) * np.sin(T)], -1).reshape(-1, 3)
    I = _moments(pts, W.ravel(), 2.0)
    body = mf.bodies.Torus(R, rho=r, mass=2.0)
    np.testing.assert_allclose(body.inertia, I, rtol=1e-12, atol=1e-15 * I.max())


@pytest.mark.parametrize("abc", [(0.3, 0.2, 0.1), (0.05, 0.08, 0.02)])
def test_ellipsoid_default_inertia_is_the_solid_ellipsoid(abc):
    a, b, c = abc
    # (a u, b v, c w) over the unit ball: u = rho sin(t) cos(f), ...; dV = abc rho^2 sin t
    rho, wr = _gl(8, 0.0, 1.0)
    ct, wc = _gl(8, -1.0, 1.0)            # cos(t)
    f, wf = _trap(8)
    Rr, C, F = np.meshgrid(rho, ct, f, indexing="ij")
    St = np.sqrt(1 - C * C)
    W = (wr[:, None, None] * wc[None, :, None] * wf[None, None, :]) * Rr**2 * a * b * c
    pts = np.stack([a * Rr * St * np.cos(F), b * Rr * St * np.sin(F), c * Rr * C],
                   -1).reshape(-1, 3)
    I = _moments(pts, W.ravel(), 3.0)
    body = mf.bodies.Ellipsoid(a, b, c, mass=3.0)
    np.testing.assert_allclose(body.inertia, I, rtol=1e-12, atol=1e-15 * I.max())
