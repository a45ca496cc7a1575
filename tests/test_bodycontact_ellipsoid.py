"""Sphere-ellipsoid body pairs (issue 10, point 4): the compiled closest-point root search
against an independent constrained minimisation, an off-axis impact and a resting sphere."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, EllipsoidPart, SpherePart
from multifric.contact.bodycontact import add_body_contact, bb_kin
from multifric.contact.closest import ellipsoid_closest
from multifric.errors import ParameterError
from multifric.rotation import quat_to_C


def _slsqp_closest(c, ax, R=np.eye(3), centre=np.zeros(3)):
    """Independent: min |y - c|^2 subject to the ellipsoid equation (SLSQP), world frame."""
    A2inv = R @ np.diag(1 / ax**2) @ R.T

    def con(y):
        d = y - centre
        return d @ A2inv @ d - 1.0
    y0 = centre + (c - centre) / math.sqrt(con(c) + 1.0)          # radial projection
    r = minimize(lambda y: (y - c) @ (y - c), y0, jac=lambda y: 2 * (y - c), method="SLSQP",
                 constraints=[{"type": "eq", "fun": con,
                               "jac": lambda y: 2 * A2inv @ (y - centre)}],
                 options={"ftol": 1e-16, "maxiter": 500})
    # SLSQP stops on the objective, flat to first order along the surface at the minimum:
    # its point is good to ~sqrt(ftol) only (1.8e-10 of the largest axis on one sample with
    # scipy 1.17.1).  Polished by Newton's method on the KKT conditions of the same problem,
    # 2 (y - c) + 2 lam A2inv (y - centre) = 0 and con(y) = 0 (in y and lam together: the
    # engine's search is a scalar root in its multiplier instead)
    y = r.x.copy()
    lam = -float((y - c) @ (A2inv @ (y - centre))) / float((A2inv @ (y - centre)) @ (A2inv @ (y - centre)))
    for _ in range(8):
        g = A2inv @ (y - centre)
        F = np.concatenate([2 * (y - c) + 2 * lam * g, [con(y)]])
        K = np.zeros((4, 4))
        K[:3, :3] = 2 * np.eye(3) + 2 * lam * A2inv
        K[:3, 3] = 2 * g
        K[3, :3] = 2 * g
        step = np.linalg.solve(K, -F)
        y, lam = y + step[:3], lam + step[3]
    nrm = A2inv @ (y - centre)
    return y, nrm / np.linalg.norm(nrm)


def test_closest_point_and_normal_match_a_constrained_minimisation():
    rng = np.random.default_rng(7)
    n = 0
    while n < 30:
        ax = rng.uniform(0.02, 0.3, 3)
        c = rng.normal(size=3) * 0.4
        if np.sum((c / ax) ** 2) < 1.05:
            continue
        n += 1
        x, lam, it = ellipsoid_closest(c, ax)
        y, nrm = _slsqp_closest(c, ax)
        # 1e-12 of the largest axis (the polished KKT point: measured 1.5e-15 relative)
        assert np.abs(x - y).max() <= 1e-12 * ax.max()
        # the normal at x is along c - x (the root's condition) and along SLSQP's one
        d = (c - x) / np.linalg.norm(c - x)
        assert np.abs(d - nrm).max() <= 1e-8 and lam > 0 and it <= 100
        assert abs(np.sum((x / ax) ** 2) - 1.0) <= 1e-14      # on the surface


def test_sphere_hits_a_free_ellipsoid_off_axis():
    # zero gravity, the sphere moving along -n1 strikes a turned ellipsoid off its axes:
    # frictionless Poisson impact P = (1 + e) v_n / K, K = 1/m_E + 1/m_S + |I_E^-1/2 (r x n)|^2,
    # with the contact point and normal found independently (SLSQP) at the impact state
    ax, mE, mS, rs, e = np.array([0.15, 0.08, 0.05]), 2.0, 0.5, 0.04, 0.7
    R = quat_to_C(np.array([0.9, 0.2, -0.3, 0.25]) / np.linalg.norm([0.9, 0.2, -0.3, 0.25]))
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))
    sc.add(CompositeBody([EllipsoidPart(ax, R=R, mass=mE, name="e")], name="E"), position=(0, 0, 0))
    sc.add(CompositeBody([SpherePart(rs, mass=mS, name="s")], name="S"), position=(0.5, 0.05, 0.02),
           velocity=(-1.0, 0.0, 0.0))
    add_body_contact(sc, "E", "S", e_n=e)
    res = mf.contact.simulate(sc, 0.6)
    assert res.status == "completed"
    hit = res.events_of("impact")
    assert len(hit) == 1
    i = int(np.searchsorted(res.t, hit[0].t, side="left"))      # the pre-impact sample
    y = res.y[i]
    cs = y[13:16]
    p, n = _slsqp_closest(cs, ax, R, y[0:3])
    assert np.linalg.norm(cs - p) - rs == pytest.approx(0.0, abs=1e-9)    # touching
    rE = p - y[0:3]
    IEinv = np.linalg.inv(R @ np.diag(mE / 5 * np.array([ax[1]**2 + ax[2]**2, ax[0]**2 + ax[2]**2,
                                                         ax[0]**2 + ax[1]**2])) @ R.T)
    vn = n @ (y[20:23] - y[7:10])                   # E is at rest before the hit
    K = 1 / mE + 1 / mS + np.cross(rE, n) @ IEinv @ np.cross(rE, n)
    P = -(1 + e) * vn / K
    # 1e-8: the contact point from SLSQP (~1e-11 m) through the lever
    assert hit[0].info["impulse"][0] == pytest.approx(P, rel=1e-8)
    yf = res.y[-1]
    assert np.allclose(yf[20:23], y[20:23] + P * n / mS, atol=1e-8)
    assert np.allclose(yf[7:10], -P * n / mE, atol=1e-8)
    assert np.allclose(mE * yf[7:10] + mS * yf[20:23], mS * y[20:23], atol=1e-14)   # momentum
    assert res.E_diss[-1] == pytest.approx(0.5 * (1 - e * e) * vn * vn / K, rel=1e-8)
    assert res.energy_drift <= 1e-12


def test_sphere_resting_on_an_ellipsoid_on_the_ground():
    sc = ContactScene()
    sc.add_plane("ground", point=(-0.05, 0, 0))
    mE, mS = 2.0, 0.5
    sc.add(CompositeBody([EllipsoidPart((0.05, 0.15, 0.08), mass=mE, name="e")], name="E"),
           position=(0, 0, 0), law=Coulomb(0.5))
    sc.add(CompositeBody([SpherePart(0.04, mass=mS, name="s")], name="S"), position=(0.09, 0, 0),
           law=Coulomb(0.5))
    add_body_contact(sc, "E", "S", law=Coulomb(0.5))
    res = mf.contact.simulate(sc, 0.5)
    assert res.status == "completed"
    assert np.allclose(res.tau[:, res.k("E/e@ground"), 0], (mE + mS) * 9.81, rtol=1e-12)
    assert np.allclose(res.bb_tau[:, 0, 0], mS * 9.81, rtol=1e-12)
    assert np.abs(res.y[-1] - res.y[0]).max() <= 1e-12


def test_ellipsoid_pairs_touch_or_overlap_and_a_torus_part_cannot_touch():
    # ellipsoid-ellipsoid pairs are accepted (bb_kin's support-function search,
    # test_bodycontact_ellipsoid_pairs.py); overlapping starts and parts with no pair
    # geometry (a torus) are one-line errors
    from multifric.contact import TorusPart
    sc = ContactScene()
    sc.add_plane("ground", point=(-1, 0, 0))
    sc.add(CompositeBody([EllipsoidPart((0.1, 0.2, 0.3), mass=1.0, name="e")], name="A"))
    sc.add(CompositeBody([EllipsoidPart((0.1, 0.2, 0.3), mass=1.0, name="e")], name="B"),
           position=(0, 0, 2.0))
    sc.add(CompositeBody([SpherePart(0.05, mass=1.0, name="s")], name="C"), position=(0.12, 0, 0))
    sc.add(CompositeBody([EllipsoidPart((0.1, 0.2, 0.3), mass=1.0, name="e")], name="D"),
           position=(0.15, 0, 0))
    sc.add(CompositeBody([TorusPart(0.1, 0.02, axis=(0, 0, 1), mass=1.0, name="t")], name="T"),
           position=(0, 0, -2.0))
    p = add_body_contact(sc, "A", "B")
    assert bb_kin(sc, p, sc.initial_state())[0] == pytest.approx(2.0 - 0.6, abs=1e-15)
    with pytest.raises(ParameterError, match="must name one sphere, capsule or ellipsoid part") as ei:
        add_body_contact(sc, "A", "T")
    assert "\n" not in str(ei.value)
    with pytest.raises(ParameterError, match=r"'A' and 'C' start overlapping by depth 0.03 m"):
        add_body_contact(sc, "A", "C")
    # depth 0.2 - 0.15 along x (the tips' curvature radii, >= 0.8 m, exceed it)
    with pytest.raises(ParameterError, match=r"'A' and 'D' start overlapping by depth 0.05 m"):
        add_body_contact(sc, "A", "D")
