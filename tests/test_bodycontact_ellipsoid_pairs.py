"""Ellipsoid-ellipsoid and ellipsoid-capsule body pairs: the support-function Newton search of
bb_kin against closed forms (axis-aligned parts, equal axes = the sphere formulas), an
independent constrained minimisation (SLSQP) on random poses, the smoothness the island's
Richardson bias needs, and whole runs checked against their invariants."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

import multifric as mf
from multifric.contact import (CapsulePart, CompositeBody, ContactScene, Coulomb, EllipsoidPart,
                               SpherePart)
from multifric.contact.bodycontact import BodyPair, _feature, add_body_contact, bb_kin
from multifric.rotation import quat_to_C

BS = 13                      # states per body
G = 9.81


def _rq(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def _scene(pa, pb, xb=(0.0, 0.0, 0.0)):
    """Two free bodies (zero gravity), A at the origin; their pair of parts 'p' (not added)."""
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))
    sc.add(CompositeBody([pa], name="A"))
    sc.add(CompositeBody([pb], name="B"), position=xb)
    a, fa = _feature(sc, "A", None)
    b, fb = _feature(sc, "B", None)
    return sc, BodyPair(0, a, b, fa, fb, 1.0, "A~B")


def _flip(sc, p):
    return BodyPair(0, p.b, p.a, p.fb, p.fa, 1.0, "B~A")


# ----------------------------------------------------------------- closed forms
@pytest.mark.parametrize("i", [0, 1, 2])
def test_axis_aligned_ellipsoids_gap_is_distance_minus_the_two_semi_axes(i):
    a, b = np.array([0.1, 0.2, 0.3]), np.array([0.05, 0.15, 0.25])
    for d in (0.9, 0.6, a[i] + b[i] + 1e-7):
        xb = np.zeros(3)
        xb[i] = d
        sc, p = _scene(EllipsoidPart(a, mass=1.0, name="p"), EllipsoidPart(b, mass=1.0, name="p"),
                       xb)
        y = sc.initial_state()
        gap, n, ra, rb = bb_kin(sc, p, y)
        e = np.eye(3)[i]
        # 1e-15: the gap d - a_i - b_i is exact up to the round-off of those sums
        assert gap == pytest.approx(d - a[i] - b[i], abs=1e-15)
        assert np.abs(n + e).max() <= 1e-15                 # B -> A is -e_i
        assert np.abs(ra - a[i] * e).max() <= 1e-15 and np.abs(rb + b[i] * e).max() <= 1e-15
        g2, n2, ra2, rb2 = bb_kin(sc, _flip(sc, p), y)      # the swapped order: n, levers flip
        # the search runs from B's side: the same to round-off
        assert g2 == pytest.approx(gap, abs=1e-15) and np.abs(n2 + n).max() <= 1e-15
        assert np.abs(ra2 - rb).max() <= 1e-15 and np.abs(rb2 - ra).max() <= 1e-15


@pytest.mark.parametrize("i", [0, 1, 2])
def test_axis_aligned_ellipsoid_and_capsule_across_an_axis(i):
    # the capsule's segment is normal to axis i, at distance d: gap = d - a_i - r
    a, r = np.array([0.1, 0.2, 0.3]), 0.03
    e, t = np.eye(3)[i], np.eye(3)[(i + 1) % 3]
    for d, (s0, s1) in ((0.5, (-0.2, 0.3)), (0.36, (-0.1, 0.05)), (0.4, (-0.4, -0.1))):
        P, Q = d * e + s0 * t, d * e + s1 * t
        sc, p = _scene(EllipsoidPart(a, mass=1.0, name="p"),
                       CapsulePart(P, Q, r, mass=1.0, name="p"), 0.5 * (P + Q))
        y = sc.initial_state()
        gap, n, ra, rb = bb_kin(sc, p, y)
        if s0 < 0 < s1:                                      # the segment crosses the axis
            assert gap == pytest.approx(d - a[i] - r, abs=1e-15)
            assert np.abs(n + e).max() <= 1e-15
            assert np.abs(ra - a[i] * e).max() <= 1e-15
            assert np.abs(rb - ((d - r) * e - 0.5 * (P + Q))).max() <= 1e-15
        else:                 # an end nearest: the sphere-ellipsoid root search (closest.py)
            sc2, p2 = _scene(EllipsoidPart(a, mass=1.0, name="p"),
                             SpherePart(r, mass=1.0, name="p"), Q)
            g2, n2, ra2, rb2 = bb_kin(sc2, p2, sc2.initial_state())
            # 1e-15: two converged searches of the same point (m)
            assert gap == pytest.approx(g2, abs=1e-15) and np.abs(n - n2).max() <= 1e-14
            assert np.abs(ra - ra2).max() <= 1e-15
            assert np.abs(rb - (rb2 + Q - 0.5 * (P + Q))).max() <= 1e-15


def test_equal_axes_give_the_sphere_closed_forms():
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(20):
        ra_, rb_ = rng.uniform(0.03, 0.2, 2)
        xb = rng.normal(size=3)
        xb *= rng.uniform(1.05, 3.0) * (ra_ + rb_) / np.linalg.norm(xb)
        P, Q = rng.normal(size=3) * 0.2, rng.normal(size=3) * 0.2
        RA, RB = quat_to_C(_rq(rng)), quat_to_C(_rq(rng))
        for pb_e, pb_s in ((EllipsoidPart([rb_] * 3, R=RB, mass=1.0, name="p"),
                            SpherePart(rb_, mass=1.0, name="p")),
                           (CapsulePart(P, Q, rb_, mass=1.0, name="p"),
                            CapsulePart(P, Q, rb_, mass=1.0, name="p"))):
            sc, p = _scene(EllipsoidPart([ra_] * 3, R=RA, mass=1.0, name="p"), pb_e, xb)
            sc2, p2 = _scene(SpherePart(ra_, mass=1.0, name="p"), pb_s, xb)
            y = sc.initial_state().copy()
            for o in (3, BS + 3):
                y[o:o + 4] = _rq(rng)
            if bb_kin(sc2, p2, y)[0] <= 0.0:
                continue
            k1, k2 = bb_kin(sc, p, y), bb_kin(sc2, p2, y)
            worst = max(worst, abs(k1[0] - k2[0]),
                        *(float(np.abs(u - v).max()) for u, v in zip(k1[1:], k2[1:])))
    # 1e-14 m (and in n): round-off of two different formulas for the same point
    assert worst <= 1e-14


# ------------------------------------------------------- independent minimisation
def _slsqp(cA, iA, cB, iB=None, seg=None, rng=None):
    """min |y_A - y_B|: y_A on the ellipsoid (y-c)' iA (y-c) = 1, y_B on the other ellipsoid
    or on the segment seg = (P, Q) (parameter s in [0, 1]); started from the best pair of a
    dense sampling of both surfaces; SLSQP (ftol 1e-16)."""
    u = rng.normal(size=(600, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    XA = cA + u @ np.linalg.cholesky(np.linalg.inv(iA)).T
    if seg is None:
        XB = cB + u @ np.linalg.cholesky(np.linalg.inv(iB)).T
        yB = lambda z: z[3:]                                       # noqa: E731
        JB = lambda z: np.eye(3)                                   # noqa: E731
    else:
        P, Q = seg
        s = np.linspace(0, 1, 600)
        XB = P + s[:, None] * (Q - P)
        yB = lambda z: P + z[3] * (Q - P)                          # noqa: E731
        JB = lambda z: (Q - P)[:, None]                            # noqa: E731
    D = np.linalg.norm(XA[:, None] - XB[None], axis=2)
    i, j = np.unravel_index(np.argmin(D), D.shape)
    z0 = np.concatenate([XA[i], XB[j] if seg is None else [s[j]]])
    nb = len(z0) - 3

    def fun(z):
        d = z[:3] - yB(z)
        return d @ d

    def jac(z):
        d = z[:3] - yB(z)
        return np.concatenate([2 * d, -2 * JB(z).T @ d])
    cons = [{"type": "eq", "fun": lambda z: (z[:3] - cA) @ iA @ (z[:3] - cA) - 1.0,
             "jac": lambda z: np.concatenate([2 * iA @ (z[:3] - cA), np.zeros(nb)])}]
    if seg is None:
        cons.append({"type": "eq", "fun": lambda z: (z[3:] - cB) @ iB @ (z[3:] - cB) - 1.0,
                     "jac": lambda z: np.concatenate([np.zeros(3), 2 * iB @ (z[3:] - cB)])})
    bounds = None if seg is None else [(None, None)] * 3 + [(0.0, 1.0)]
    r = minimize(fun, z0, jac=jac, constraints=cons, bounds=bounds, method="SLSQP",
                 options={"ftol": 1e-16, "maxiter": 1000})
    return math.sqrt(r.fun), r.x[:3], yB(r.x)


@pytest.mark.parametrize("kind", ["ellipsoid", "capsule"])
def test_random_poses_match_a_constrained_minimisation(kind):
    rng = np.random.default_rng(21 if kind == "ellipsoid" else 22)
    n_done, worst_g, worst_x, worst_kkt = 0, 0.0, 0.0, 0.0
    while n_done < 25:
        axA = rng.uniform(0.02, 0.3, 3)
        RA = quat_to_C(_rq(rng))
        xb = rng.normal(size=3)
        xb *= rng.uniform(0.35, 0.8) / np.linalg.norm(xb)
        if kind == "ellipsoid":
            pb = EllipsoidPart(rng.uniform(0.02, 0.3, 3), R=quat_to_C(_rq(rng)), mass=1.0,
                               name="p")
        else:
            pb = CapsulePart(rng.normal(size=3) * 0.15, rng.normal(size=3) * 0.15,
                             rng.uniform(0.01, 0.05), mass=1.0, name="p")
        sc, p = _scene(EllipsoidPart(axA, R=RA, mass=1.0, name="p"), pb, xb)
        y = sc.initial_state().copy()
        for o in (3, BS + 3):
            y[o:o + 4] = _rq(rng)
        gap, n, ra, rb = bb_kin(sc, p, y)
        if gap <= 1e-3:
            continue
        n_done += 1
        CA = quat_to_C(y[3:7]) @ RA
        iA = CA @ np.diag(axA**-2) @ CA.T
        xA, xB = y[0:3] + ra, y[BS:BS + 3] + rb
        CB = quat_to_C(y[BS + 3:BS + 7])
        if kind == "ellipsoid":
            CBe = CB @ pb.R
            iB = CBe @ np.diag(pb.axes**-2) @ CBe.T
            cB = y[BS:BS + 3] + CB @ (pb.centre - sc.bodies[1].com)
            dref, yA, yB = _slsqp(y[0:3], iA, cB, iB, rng=rng)
            core = xB
            # KKT at machine precision: x_B on its surface, n its outward normal there
            nB = iB @ (xB - cB)
            worst_kkt = max(worst_kkt, abs((xB - cB) @ nB - 1.0),
                            float(np.abs(nB / np.linalg.norm(nB) - n).max()))
        else:
            com = sc.bodies[1].com
            P, Q = y[BS:BS + 3] + CB @ (pb.a - com), y[BS:BS + 3] + CB @ (pb.b - com)
            dref, yA, yB = _slsqp(y[0:3], iA, None, seg=(P, Q), rng=rng)
            dref -= pb.radius
            core = xB - pb.radius * n
            yB = yB + pb.radius * n
            # the core point lies on the segment
            e = Q - P
            s = float((core - P) @ e) / float(e @ e)
            worst_kkt = max(worst_kkt, float(np.abs(P + min(1, max(0, s)) * e - core).max()))
        nA = iA @ (xA - y[0:3])
        worst_kkt = max(worst_kkt, abs((xA - y[0:3]) @ nA - 1.0),
                        float(np.abs(nA / np.linalg.norm(nA) + n).max()),
                        float(np.abs(xA - xB - gap * n).max()))
        worst_g = max(worst_g, abs(gap - dref))
        worst_x = max(worst_x, float(np.abs(xA - yA).max()), float(np.abs(xB - yB).max()))
        assert abs(gap - dref) <= 1e-9          # SLSQP: ftol 1e-16 on the squared distance
    # measured: gaps agree to ~3e-15 m, points to ~4e-10 m (SLSQP's points converge as the
    # square root of its objective's tolerance); the KKT conditions hold to round-off
    assert worst_x <= 1e-8 and worst_kkt <= 1e-13, (worst_g, worst_x, worst_kkt)


# ------------------------------------------------------------------ smoothness
def _moved(y, t, v, w):
    """State with each body translated by v t and turned by the constant world spin w (exact)."""
    y = y.copy()
    for b in (0, 1):
        o = BS * b
        y[o:o + 3] = y[o:o + 3] + v[b] * t
        q0 = y[o + 3:o + 7]
        r = Rotation.from_rotvec(w[b] * t) * Rotation.from_quat([q0[1], q0[2], q0[3], q0[0]])
        x, yq, z, s = r.as_quat()
        y[o + 3:o + 7] = (s, x, yq, z)
    return y


@pytest.mark.parametrize("kind", ["ellipsoid", "capsule"])
def test_gap_is_smooth_along_a_random_motion(kind):
    # the gap rate is n . (relative velocity of the contact points) (envelope theorem), and
    # the second difference converges as h^2 (no search noise): what island.py's
    # Richardson-extrapolated bias needs
    rng = np.random.default_rng(31 if kind == "ellipsoid" else 32)
    pb = (EllipsoidPart((0.04, 0.12, 0.07), R=quat_to_C(_rq(rng)), mass=1.0, name="p")
          if kind == "ellipsoid" else
          CapsulePart((0.0, -0.1, 0.02), (0.03, 0.12, 0.0), 0.03, mass=1.0, name="p"))
    sc, p = _scene(EllipsoidPart((0.08, 0.05, 0.15), R=quat_to_C(_rq(rng)), mass=1.0, name="p"),
                   pb, (0.3, 0.05, -0.02))
    y0 = sc.initial_state().copy()
    for o in (3, BS + 3):
        y0[o:o + 4] = _rq(rng)
    for _ in range(5):
        v, w = rng.normal(size=(2, 3)) * 0.5, rng.normal(size=(2, 3)) * 3.0
        g = lambda t: bb_kin(sc, p, _moved(y0, t, v, w))[0]        # noqa: E731
        gap, n, ra, rb = bb_kin(sc, p, y0)
        rate = n @ (v[0] + np.cross(w[0], ra) - v[1] - np.cross(w[1], rb))
        h = 1e-4
        d1 = (g(h) - g(-h)) / (2 * h)
        d1b = (g(2 * h) - g(-2 * h)) / (4 * h)
        # 1e-10 m/s: Richardson's O(h^4) truncation (measured <= 8e-11 at h = 3e-4 s, 3e-9
        # at h = 3e-3, so ~1e-12 here) plus round-off 1e-16 m / h = 1e-12 m/s
        assert (4 * d1 - d1b) / 3 == pytest.approx(rate, abs=1e-10)
        h = 1e-3
        d2 = [(g(k * h) - 2 * g(0.0) + g(-k * h)) / (k * h) ** 2 for k in (1, 2, 4)]
        # the O(h^2) truncation: the differences of successive second differences shrink
        # 4x (measured within 0.2 %; 2.5 % allowed); search noise of 1e-13 m would add
        # ~1e-7 m/s^2 to d2 at h = 1e-3 s, against differences r1 of ~1e-6
        r1, r2 = d2[1] - d2[0], d2[2] - d2[1]
        assert abs(r2 / r1 - 4.0) <= 0.1, (d2, r2 / r1)


# ------------------------------------------------------------------ whole runs
def _momenta(sc, y):
    """Total linear momentum (N s) and angular momentum about the origin (N m s)."""
    p, L = np.zeros(3), np.zeros(3)
    for b, bd in enumerate(sc.bodies):
        o = BS * b
        C = quat_to_C(y[o + 3:o + 7])
        p += bd.mass * y[o + 7:o + 10]
        L += np.cross(y[o:o + 3], bd.mass * y[o + 7:o + 10]) + C @ (bd.inertia @ y[o + 10:o + 13])
    return p, L


@pytest.mark.parametrize("kind", ["ellipsoid", "capsule"])
def test_free_bodies_frictional_impact_conserves_momentum(kind):
    # zero gravity: a spinning turned ellipsoid struck off-centre by a spinning ellipsoid
    # (capsule), Coulomb 0.4, e_n 0.6.  Through the impact: linear and angular momentum are
    # conserved, the impulse acts on A as m_A dv_A at its contact point (angular impulse
    # r_A x P), its normal part along n, inside the cone, and the energy lost goes to E_diss
    q = np.array([0.8, 0.3, -0.2, 0.4])
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))
    sc.add(CompositeBody([EllipsoidPart((0.12, 0.07, 0.05), R=quat_to_C(q), mass=2.0, name="e")],
                         name="A"), omega=(0.0, 2.0, -3.0))
    pb = (EllipsoidPart((0.04, 0.09, 0.06), mass=0.7, name="e") if kind == "ellipsoid" else
          CapsulePart((0, -0.08, 0.02), (0, 0.08, -0.02), 0.03, mass=0.7, name="c"))
    sc.add(CompositeBody([pb], name="B"), position=(0.5, 0.03, -0.02), velocity=(-1.0, 0.1, 0.0),
           omega=(1.0, 0.0, 4.0))
    add_body_contact(sc, "A", "B", law=Coulomb(0.4), e_n=0.6)
    res = mf.contact.simulate(sc, 0.5)
    assert res.status == "completed"
    hit = res.events_of("impact")
    assert len(hit) == 1 and len(res.events) == 1
    i = int(np.searchsorted(res.t, hit[0].t, side="left"))
    y0, y1 = res.y[i], res.y[i + 1]
    assert res.t[i] == res.t[i + 1] == hit[0].t                 # the jump's two samples
    gap, n, ra, rb = bb_kin(sc, sc.body_pairs[0], y0)
    assert abs(gap) <= 1e-12                                     # touching (event tolerance)
    (p0, L0), (p1, L1) = _momenta(sc, y0), _momenta(sc, y1)
    # round-off of the velocity update: 1e-15 of the momenta (~1 N s)
    assert np.abs(p1 - p0).max() <= 1e-15 and np.abs(L1 - L0).max() <= 1e-15
    P = sc.bodies[0].mass * (y1[7:10] - y0[7:10])                # the impulse on A, world
    CA = quat_to_C(y0[3:7])
    dH = CA @ (sc.bodies[0].inertia @ (y1[10:13] - y0[10:13]))
    Pn, Pt1, Pt2 = hit[0].info["impulse"]
    assert np.abs(dH - np.cross(ra, P)).max() <= 1e-14          # r_A x P, round-off
    assert P @ n == pytest.approx(Pn, rel=1e-13) and Pn > 0
    assert np.linalg.norm(P) == pytest.approx(math.hypot(Pn, Pt1, Pt2), rel=1e-13)
    assert math.hypot(Pt1, Pt2) <= 0.4 * Pn * (1 + 1e-12)        # inside the cone
    from multifric.contact.engine import kinetic_energy
    dT = kinetic_energy(sc, y0) - kinetic_energy(sc, y1)
    assert dT > 0 and res.E_diss[-1] == pytest.approx(dT, rel=1e-12)
    assert res.energy_drift <= 1e-12


def test_pancake_ellipsoid_dropped_on_a_resting_ellipsoid_settles_and_slips():
    # a flat ellipsoid (Coulomb 0.3 on the pair, e_n 0.3) dropped, tilted, on an ellipsoid
    # standing on the ground (Coulomb 0.5): six bounces shrinking by e_n, then the pair
    # closes (the Zeno guard) and the top rocks on it, stuck, then slipping.  Invariants:
    # E + E_diss constant, tau1 >= 0 and |F_t| <= mu tau1 while closed, the closed gap ~ 0
    q = np.array([0.995, 0.03, 0.05, -0.04])
    sc = ContactScene()
    sc.add_plane("ground")
    sc.add(CompositeBody([EllipsoidPart((0.06, 0.15, 0.1), mass=2.0, name="e")], name="low"),
           position=(0.06, 0, 0), law=Coulomb(0.5))
    sc.add(CompositeBody([EllipsoidPart((0.02, 0.08, 0.07), R=quat_to_C(q), mass=0.5, name="e")],
                         name="top"), position=(0.15, 0.01, 0.005), law=Coulomb(0.5))
    add_body_contact(sc, "low", "top", law=Coulomb(0.3), e_n=0.3)
    res = mf.contact.simulate(sc, 0.13)
    assert res.status == "completed"
    kinds = [(e.kind, e.contact) for e in res.events]
    imp = res.events_of("impact")
    v = [e.info["approach_speed"] for e in imp]
    # each rebound leaves at ~e_n of the approach; the next approach is a bit slower
    # (the low body has taken some of the energy): ratios 0.30-0.31, measured
    assert all(0.29 <= b / a <= 0.31 for a, b in zip(v, v[1:])), v
    # the rebounds go on while the approach is at least V_REST; the first slower one closes
    # the pair (6 or 7 impacts: the 6th arrives within 0.4 % of V_REST = 1e-3 m/s, 0.99e-3
    # before the restitution had its own friction, 1.0035e-3 since)
    from multifric.contact.island import V_REST
    assert min(v[:-1]) >= V_REST > v[-1] and 6 <= len(v) <= 7, v
    pair = "low/e~top/e"
    assert kinds == ([("stick", "low/e@ground")] + [("impact", pair)] * len(v)
                     + [("touch-down", pair), ("stick", pair), ("slip", pair)])
    closed = res.bb_phase[:, 0] != "open"
    assert closed.sum() > 100 and "stick" in set(res.bb_phase[:, 0])
    tau = res.bb_tau[closed, 0]
    assert tau[:, 0].min() >= 0.0                                      # measured >= 3.4 N
    # the cone: round-off of the island solve, 1e-12 N on ~5 N
    assert (np.hypot(tau[:, 1], tau[:, 2]) - 0.3 * tau[:, 0]).max() <= 1e-12
    gaps = [abs(bb_kin(sc, sc.body_pairs[0], y)[0]) for y in res.y[closed]]
    assert max(gaps) <= 1e-10                                          # measured 3e-12 m
    # E + E_diss: measured drift 6e-14 of the energy scale
    assert res.energy_drift <= 1e-11


def test_puck_sliding_along_a_capsule_rail_slips_then_sticks():
    # a flat ellipsoid (the puck, 0.5 kg) launched at 0.3 m/s along a capsule rail lying on
    # the ground, pair Coulomb 0.3: at the start the pair carries the puck's weight and
    # slip friction mu m g against the motion, the (static) rail's two end spheres hold
    # it with ground friction summing to -mu m g and normals summing to (m_r + m_p) g.
    # The friction pitches the puck (it rocks on its flat bottom); it sticks near
    # V / (mu g) = 0.102 s.  Invariants: cone, tau1 >= 0, closed gap, E + E_diss.
    rc, mp, mr, mu, V = 0.05, 0.5, 5.0, 0.3, 0.3
    sc = ContactScene()
    sc.add_plane("ground")
    sc.add(CompositeBody([CapsulePart((0, -0.3, 0), (0, 0.3, 0), rc, mass=mr, name="c")],
                         name="rail"), position=(rc, 0, 0), law=Coulomb(0.5))
    sc.add(CompositeBody([EllipsoidPart((0.02, 0.1, 0.1), mass=mp, name="e")], name="puck"),
           position=(2 * rc + 0.02, 0, 0), velocity=(0, V, 0))
    add_body_contact(sc, "rail", "puck", law=Coulomb(mu))
    res = mf.contact.simulate(sc, 0.15)
    assert res.status == "completed"
    kinds = [(e.kind, e.contact) for e in res.events]
    assert kinds == [("stick", "rail/c:a@ground"), ("stick", "rail/c:b@ground"),
                     ("slip", "rail/c~puck/e"), ("stick", "rail/c~puck/e")]
    t_stick = res.events[-1].t
    assert 0.9 * V / (mu * G) < t_stick < 1.1 * V / (mu * G)          # measured 0.1061 s
    # t = 0 forces: 1e-12 relative (round-off of the island solve)
    mg = mp * G
    assert res.bb_tau[0, 0] == pytest.approx([mg, mu * mg, 0.0], rel=1e-12, abs=1e-12)
    ka, kb = res.k("rail/c:a@ground"), res.k("rail/c:b@ground")
    tg = res.tau[0, ka] + res.tau[0, kb]
    assert tg[0] == pytest.approx((mr + mp) * G, rel=1e-12)
    assert tg[1] == pytest.approx(-mu * mg, rel=1e-12)
    closed = res.bb_phase[:, 0] != "open"
    assert closed.all()
    tau = res.bb_tau[:, 0]
    assert tau[:, 0].min() > 0.0                                       # measured >= 4.7 N
    assert (np.hypot(tau[:, 1], tau[:, 2]) - mu * tau[:, 0]).max() <= 1e-12
    assert max(abs(bb_kin(sc, sc.body_pairs[0], y)[0]) for y in res.y) <= 1e-11   # 1.2e-13 m
    # the puck's kinetic energy 1/2 m V^2 goes to friction, but for its rocking at the end
    assert 0.9 * 0.5 * mp * V**2 < res.E_diss[-1] < 0.5 * mp * V**2
    assert res.energy_drift <= 1e-12                                   # measured 1.4e-14


@pytest.mark.parametrize("kind", ["ellipsoid", "capsule"])
def test_thin_parts_and_overlaps_converge_within_sampled_bounds(kind):
    # semi-axes 5 mm - 0.3 m (aspect ratios to 60), centres 0-0.8 m apart (overlaps
    # included): every search converges (before the line search 121 of 1282 separated
    # ellipsoid pairs did not).  Bounds independent of the search: (1) the separation is
    # the maximum over directions of f(n), unique when positive: >= f on 4000 sampled
    # directions; (2) a sampled point of B (of the capsule's segment) inside A means
    # overlap: gap < 0 (< -r); (3) a positive gap is <= the distance of any two sampled
    # surface points; (4) KKT at the contact points when separated
    rng = np.random.default_rng(41 if kind == "ellipsoid" else 42)
    U = rng.normal(size=(4000, 3))
    U /= np.linalg.norm(U, axis=1)[:, None]
    worst_kkt, n_sep, n_in = 0.0, 0, 0
    for _ in range(200):
        axA = np.exp(rng.uniform(math.log(0.005), math.log(0.3), 3))
        RA = quat_to_C(_rq(rng))
        if kind == "ellipsoid":
            pb = EllipsoidPart(np.exp(rng.uniform(math.log(0.005), math.log(0.3), 3)),
                               R=quat_to_C(_rq(rng)), mass=1.0, name="p")
        else:
            pb = CapsulePart(rng.normal(size=3) * 0.2, rng.normal(size=3) * 0.2,
                             rng.uniform(0.002, 0.05), mass=1.0, name="p")
        xb = rng.normal(size=3)
        xb *= rng.uniform(0.0, 0.8) / np.linalg.norm(xb)
        sc, p = _scene(EllipsoidPart(axA, R=RA, mass=1.0, name="p"), pb, xb)
        y = sc.initial_state().copy()
        for o in (3, BS + 3):
            y[o:o + 4] = _rq(rng)
        gap, n, ra, rb = bb_kin(sc, p, y)
        CA = quat_to_C(y[3:7]) @ RA
        MA = CA @ np.diag(axA**2) @ CA.T
        iA = np.linalg.inv(MA)
        hA = np.sqrt(np.einsum("ij,jk,ik->i", U, MA, U))
        CB = quat_to_C(y[BS + 3:BS + 7])
        if kind == "ellipsoid":
            CBe = CB @ pb.R
            MB = CBe @ np.diag(pb.axes**2) @ CBe.T
            cB = y[BS:BS + 3] + CB @ (pb.centre - sc.bodies[1].com)
            f = U @ (y[0:3] - cB) - hA - np.sqrt(np.einsum("ij,jk,ik->i", U, MB, U))
            XB = cB + U @ np.linalg.cholesky(MB).T
            inner, r = XB, 0.0
        else:
            com = sc.bodies[1].com
            P, Q = y[BS:BS + 3] + CB @ (pb.a - com), y[BS:BS + 3] + CB @ (pb.b - com)
            r = pb.radius
            f = (U @ y[0:3] - np.maximum(U @ P, U @ Q) - hA) - r
            inner = P + np.linspace(0, 1, 2000)[:, None] * (Q - P)
            XB = inner[::20, None, :] + r * U[None, :40, :]
            XB = XB.reshape(-1, 3)
        if f.max() > 0.0:
            assert gap >= f.max() - 1e-15          # round-off of the sampled f
        dA = inner - y[0:3]
        if np.einsum("ij,jk,ik->i", dA, iA, dA).min() < 1.0:
            n_in += 1
            assert gap < -r
        if gap <= 0.0:
            continue
        n_sep += 1
        XA = y[0:3] + U[:1000] @ np.linalg.cholesky(MA).T
        XB = XB[:4000:4]
        dmin = float(np.sqrt(np.min(np.sum(XA**2, 1)[:, None] + np.sum(XB**2, 1)[None]
                                    - 2 * XA @ XB.T)))
        assert gap <= dmin + 1e-9                  # 1e-9: the expanded form's round-off
        xA, xB = y[0:3] + ra, y[BS:BS + 3] + rb
        nA = iA @ (xA - y[0:3])
        worst_kkt = max(worst_kkt, abs((xA - y[0:3]) @ nA - 1.0),
                        float(np.abs(nA / np.linalg.norm(nA) + n).max()),
                        float(np.abs(xA - xB - gap * n).max()) / axA.max())
    assert n_sep >= 100 and n_in >= 5, (n_sep, n_in)
    # measured 4.7e-13 over 3000 such poses (thin parts: the conditioning of M)
    assert worst_kkt <= 1e-11
