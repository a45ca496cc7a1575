"""Friction during the restitution of a simultaneous impact of one body at several contacts
(``newton:E`` with E > 0): ``impacts.core.restitution_friction``.

Found by an adversarial review: a ball driven into a corner (ground and wall struck at the
same instant, zero gravity) left at exactly (1, 1, 0) m/s with no spin, whatever mu: the
restitution scaled the compression's impulses by (1 + e_n), and at the end of compression
both normal speeds are 0 and nothing slips, so the compression has no friction to scale;
but the ground's restitution impulse then makes the wall contact slide up the wall (and the
wall's makes the ground contact slide along the ground) while both still press, with no
friction at all.  Now each contact's restitution friction obeys Coulomb's law with its
known normal impulse ``e_n P_c,n``, against the slip after the restitution.

Closed form (ball of mass m = 1 kg, radius r = 0.1 m, I = 2/5 m r^2 = 0.004 kg m^2, at
(-1, -1, 0) m/s into the ground x = 0 (normal +x) and the wall y = -1 (normal +y), e_n = 1):
compression stops the ball (u_c = 0, impulse 1 N s on each normal, no friction needed), the
restitution adds 1 N s on each normal.  By the symmetry x <-> y the friction impulses are
``f`` along -y at the ground and along -x at the wall; they put no spin on the ball (their
moments about z cancel: r_g x (0, f, 0) + r_w x (f, 0, 0) = 0.1 f (-z + z)), so each
contact's slip after is ``1 + f`` m/s (the centre's speed along the wall).  Sticking needs
``f = -1``: inside the cone only if mu >= 1, then the ball stops (v+ = 0, all 1 J lost);
else it slides, ``f = -mu``, and leaves at ``(1 - mu, 1 - mu, 0)`` m/s with no spin,
losing ``1 - (1 - mu)^2`` J.

The answer differs from two impacts in a row (the wall 1e-9 m further: Stronge's law at the
ground, then at the wall, (0.918, 0.714) m/s and 9.18 rad/s for mu = 0.3): a simultaneous
impact of rigid bodies is a different problem from a sequence of impacts, and its answer
depends on the model (Poisson's ratios here); what must hold in both is Coulomb's law.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import minimize

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.bodycontact import add_body_contact
from multifric.contact.impacts.core import restitution_friction
from multifric.contact.system import jac


def _corner(off, mu=0.3):
    sc = ContactScene(gravity=(0, 0, 0))
    sc.add_plane("ground", (0, 0, 0), (1, 0, 0))
    sc.add_plane("wall", (0, -1 - off, 0), (0, 1, 0))
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="b")], name="ball"),
           position=(0.2, -0.8, 0), velocity=(-1, -1, 0), law=Coulomb(mu))
    res = mf.contact.simulate(sc, 0.3, impact_law="newton:1")
    assert res.status == "completed"
    return res


@pytest.mark.parametrize("mu", [0.0, 0.3, 0.6, 0.9, 1.2, 1.5])
def test_a_ball_into_a_corner_leaves_by_the_closed_form(mu):
    res = _corner(0.0, mu)
    imp = res.events_of("impact")
    assert len(imp) == 2 and {e.info["simultaneous"] for e in imp} == {2}
    _, _, v, w = res.body_state(0)
    # The compression's impulses are unique only up to a squeeze along the line joining
    # the two contact points (the 6 contact rows on the ball's 6 speeds have rank 5): any
    # normal N with friction f = 1 - N inside the cone stops the ball, so N is anywhere in
    # [1/(1 + mu), 1/(1 - mu)] N s (mu < 1).  The mode search takes N = 1, f = 0 here; the
    # closed form is written for the N it took: the restitution adds N at each normal and
    # the ball leaves at (1 - mu) N along x and y (mu < 1) or stops (mu >= 1).
    P = np.array([e.info["impulse"] for e in imp])           # (n, t1, t2), N s
    N = P[0, 0] / 2.0                                        # compression = restitution
    assert P[1, 0] == pytest.approx(P[0, 0], rel=1e-12)      # x <-> y symmetry
    s = max(1.0 - mu, 0.0) * N
    if mu < 1.0:
        assert 1.0 / (1.0 + mu) - 1e-12 <= N <= 1.0 / (1.0 - mu) + 1e-12
    # 1e-12 m/s and J: a few sweeps of 2 x 2 solves and one circle root, round-off only
    np.testing.assert_allclose(v[-1], [s, s, 0.0], atol=1e-12)
    np.testing.assert_allclose(w[-1], 0.0, atol=1e-10)      # rad/s: 25 (f_x - f_y) = 0
    assert res.E_diss[-1] == pytest.approx(1.0 - s * s, abs=1e-12)
    for Pk, e in zip(P, imp):
        assert math.hypot(Pk[1], Pk[2]) <= mu * Pk[0] * (1 + 1e-12)
        want = "none" if mu == 0.0 else ("slip" if mu < 1.0 else "stick")
        assert e.info["restitution"] == want


def test_two_impacts_in_a_row_are_a_different_problem():
    # the wall 1e-9 m further: Stronge at the ground, then at the wall.  Closed form: a
    # friction impulse F at either contact changes its own slip by F (the centre) + r^2 F / I
    # (the spin) = 3.5 F.  Ground: slip -1 m/s along y, friction +mu dp, sticks at
    # p1 = 1 / (3.5 mu) N s (< 2 N s, its whole normal impulse), v_y = -(1 - mu p1),
    # omega_z = -25 mu p1 rad/s.  Wall: slip v_x + r omega_z = 1 - 2.5 mu p1 along +x,
    # sticks at p2 = (1 - 2.5 mu p1) / (3.5 mu), v_x = 1 - mu p2, omega_z -= 25 mu p2,
    # and v_y changes sign (e_n = 1, no normal-tangential coupling for a ball)
    mu = 0.3
    seq = _corner(1e-9, mu)
    p1 = 1.0 / (3.5 * mu)
    p2 = (1.0 - 2.5 * mu * p1) / (3.5 * mu)
    v_ref = np.array([1.0 - mu * p2, 1.0 - mu * p1, 0.0])
    wz_ref = -25.0 * mu * (p1 + p2)
    _, _, v, w = seq.body_state(0)
    np.testing.assert_allclose(v[-1], v_ref, atol=1e-12)
    assert w[-1][2] == pytest.approx(wz_ref, abs=1e-10)
    E = 1.0 - 0.5 * v_ref @ v_ref - 0.5 * 0.004 * wz_ref ** 2
    assert seq.E_diss[-1] == pytest.approx(E, abs=1e-12)
    # 0.9184 / 0.7143 m/s, 0.1545 J, against the simultaneous impact's 0.7 / 0.7, 0.51 J
    assert abs(v_ref[0] - (1.0 - mu)) > 0.2


# -- the solver against an independent computation: least kinetic energy over the disks --

def _random_body(rng):
    m = rng.uniform(0.1, 5.0)
    a = rng.uniform(0.2, 1.0, 3)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    Iw = Q @ np.diag(m * 0.01 * a) @ Q.T
    Wi = np.zeros((6, 6))
    Wi[:3, :3] = np.eye(3) / m
    Wi[3:, 3:] = np.linalg.inv(Iw)
    return Wi


def _rows(rng, k):
    Gs = []
    for _ in range(k):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        t1 = np.cross(n, rng.normal(size=3))
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        r = rng.uniform(-0.3, 0.3, 3)
        Gs.append(np.column_stack([n, t1, t2]).T @ jac(r))
    return Gs


def _coulomb_holds(Gs, Wi, u_c, Rn, mu_s, mu_k, R, modes):
    """The conditions restitution_friction solves, checked on its answer (round-off)."""
    G = np.vstack(Gs)
    w = G @ (u_c + Wi @ G.T @ R.ravel())
    sw = 1.0 + np.abs(w).max()
    for i in range(len(Gs)):
        pt, wt = R[i, 1:], w[3 * i + 1:3 * i + 3]
        # normal: at least Poisson's, more only where the contact would be driven in
        assert R[i, 0] >= Rn[i]
        assert w[3 * i] >= -1e-10 * sw
        assert (R[i, 0] - Rn[i]) * w[3 * i] <= 1e-10 * sw * (1.0 + R[i, 0])
        assert math.hypot(*pt) <= mu_s[i] * R[i, 0] * (1 + 1e-12) + 1e-300
        if modes[i] == "stick":
            assert math.hypot(*wt) <= 1e-9 * sw
        elif modes[i] == "slip":
            assert math.hypot(*pt) == pytest.approx(mu_k[i] * R[i, 0], rel=1e-12)
            # opposite: pt . wt = -|pt| |wt| (unless it barely slips: on the circle and
            # at rest to round-off, the stick-slip boundary, where any direction holds)
            if math.hypot(*wt) > 1e-9 * sw:
                assert pt @ wt <= -(1 - 1e-9) * math.hypot(*pt) * math.hypot(*wt)
        else:
            assert not np.any(pt)
    return w


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 4), st.booleans())
def test_restitution_friction_is_the_least_kinetic_energy_over_the_cones(seed, k, rough_static):
    # Coulomb with known normal impulses, checked on the answer; with mu_s = mu_k and no
    # normal raised these are the KKT conditions of min T(u_c + W^-1 sum G_c^T R_c) over
    # |R_t,c| <= mu_c R_n,c (strictly convex in u), solved independently by SLSQP
    rng = np.random.default_rng(seed)
    Wi = _random_body(rng)
    W = np.linalg.inv(Wi)
    Gs = _rows(rng, k)
    G = np.vstack(Gs)
    # speeds of some impulses at the contacts (pressing normals): mostly leaving, some
    # contacts driven in by the others (then their normal impulse rises)
    lam = np.column_stack([rng.uniform(0.0, 2.0, k), rng.normal(size=(k, 2))]).ravel()
    u_c = Wi @ G.T @ lam
    Rn = rng.uniform(0.0, 2.0, k)
    mu_k = rng.uniform(0.05, 1.2, k)
    mu_s = mu_k * (rng.uniform(1.0, 2.0, k) if rough_static else 1.0)
    R, modes, sweeps = restitution_friction(Gs, Wi, u_c, Rn, mu_s, mu_k)
    assert sweeps <= 500 + 5000
    _coulomb_holds(Gs, Wi, u_c, Rn, mu_s, mu_k, R, modes)
    if rough_static or np.any(R[:, 0] > Rn):
        return

    def u_of(x):
        RR = np.column_stack([Rn, x.reshape(k, 2)])
        return u_c + Wi @ G.T @ RR.ravel()

    def T(x):
        u = u_of(x)
        return 0.5 * u @ W @ u
    cons = [{"type": "ineq", "fun": (lambda x, i=i: (mu_k[i] * Rn[i]) ** 2
                                     - x[2 * i] ** 2 - x[2 * i + 1] ** 2)} for i in range(k)]
    ref = minimize(T, np.zeros(2 * k), constraints=cons, method="SLSQP",
                   options={"ftol": 1e-15, "maxiter": 500})
    # the least energy is unique; SLSQP reaches it to ~1e-9 J of a ~1 J problem
    assert T(R[:, 1:].ravel()) <= T(ref.x) + 1e-9 * (1.0 + abs(T(ref.x)))


def test_a_restitution_that_would_cycle_with_mu_s_above_mu_k_is_solved_at_mu_k():
    # found by a review: a ball into a wedge of two planes, Coulomb(0.6, 0.3), e_n 0.5,
    # zero gravity; the stick test at mu_s made the sweeps cycle (stick, slide, stick...)
    # and after 1,000 sweeps a contact was reported sticking while it slid at 0.42 m/s
    ns = [np.array([-0.4793, 0.0597, 0.8756]), np.array([0.9929, 0.0613, 0.102])]
    ns = [n / np.linalg.norm(n) for n in ns]
    v0, w0, r = np.array([-0.1765, 1.1209, -0.7147]), np.array([0.4037, 0.4776, -0.081]), 0.3461
    sc = ContactScene(gravity=(0, 0, 0))
    for i, n in enumerate(ns):
        sc.add_plane(f"p{i}", -r * n, n)
    sc.add(CompositeBody([SpherePart(r, mass=0.0014, name="b")], name="ball"),
           position=-v0 * 0.05, velocity=v0, omega=w0, law=Coulomb(0.6, 0.3))
    import multifric.contact.impacts._body as B
    seen = []
    orig = B.restitution_friction

    def spy(*a, **kw):
        out = orig(*a, **kw)
        seen.append((a, out))
        return out
    B.restitution_friction = spy
    try:
        res = mf.contact.simulate(sc, 0.1, impact_law="newton:0.5")
    finally:
        B.restitution_friction = orig
    assert res.status == "completed" and len(seen) == 1
    (Gs, Wi, u_c, Rn, mu_s, mu_k), (R, modes, sweeps) = seen[0]
    assert 500 < sweeps < 500 + 5000                  # fell back to mu_k, and settled
    assert modes == ["slip", "slip"]
    _coulomb_holds(Gs, Wi, u_c, Rn, mu_s, mu_k, R, modes)


@pytest.mark.parametrize("mu", [0.1, 0.3, 2.0])
def test_a_restitution_friction_that_drives_a_contact_in_raises_its_normal_impulse(mu):
    # The corner's ball (m 1 kg, r 0.1 m) at rest on both planes but spinning at
    # omega_z = -10 rad/s, with a restitution normal impulse of 1 N s at the ground only.
    # The ground contact slips along +y at 1 m/s, so its friction -mu N s along y would
    # drive the ball into the wall at mu m/s: the wall's normal impulse rises to mu N s
    # (v_y = 0), and the wall contact, slipping along +x, takes -mu^2 N s.  Closed form:
    # v = (1 - mu^2, 0, 0), omega_z = -10 + 25 (mu - mu^2) (25 = r / I; the slips
    # -r omega_z along y and v_x + r omega_z along x stay > 0 for mu <= 0.3).  At mu = 2
    # both stick and the ball stops (a jam: its impulses are unique only up to a squeeze)
    m, r = 1.0, 0.1
    Wi = np.diag([1 / m] * 3 + [1 / (0.4 * m * r * r)] * 3)
    Gg = np.column_stack([[1, 0, 0], [0, 1, 0], [0, 0, 1]]).T @ jac(np.array([-r, 0, 0]))
    Gw = np.column_stack([[0, 1, 0], [0, 0, 1], [1, 0, 0]]).T @ jac(np.array([0, -r, 0]))
    u_c = np.array([0, 0, 0, 0, 0, -10.0])
    Rn = [1.0, 0.0]
    R, modes, sweeps = restitution_friction([Gg, Gw], Wi, u_c, Rn, [mu] * 2, [mu] * 2)
    w = _coulomb_holds([Gg, Gw], Wi, u_c, Rn, [mu] * 2, [mu] * 2, R, modes)
    u = u_c + Wi @ np.vstack([Gg, Gw]).T @ R.ravel()
    if mu < 1.0:
        assert modes == ["slip", "slip"]
        np.testing.assert_allclose(R, [[1.0, -mu, 0.0], [mu, 0.0, -mu * mu]], atol=1e-13)
        np.testing.assert_allclose(u, [1 - mu * mu, 0, 0, 0, 0, -10 + 25 * (mu - mu * mu)],
                                   atol=1e-12)
    else:
        assert modes == ["stick", "stick"]
        np.testing.assert_allclose(u, 0.0, atol=1e-11)
    assert w[3] == pytest.approx(0.0, abs=1e-12) and R[1, 0] > 0.0     # raised, not in


def test_restitution_friction_sticks_within_mu_s_and_slides_at_mu_k():
    # one contact at the centre of mass of a ball (no moment): the slip needs a friction
    # impulse of m |w_t| = 0.5 N s to stop; R_n = 1 N s
    Wi = np.diag([1.0] * 3 + [250.0] * 3)
    G = [np.eye(3, 6)]
    u_c = np.array([0.0, 0.5, 0.0, 0, 0, 0])
    R, modes, _ = restitution_friction(G, Wi, u_c, [1.0], [0.6], [0.4])
    assert modes == ["stick"] and R[0, 1:] == pytest.approx([-0.5, 0.0], abs=1e-15)
    R, modes, _ = restitution_friction(G, Wi, u_c, [1.0], [0.45], [0.4])
    assert modes == ["slip"] and R[0, 1:] == pytest.approx([-0.4, 0.0], abs=1e-15)
    R, modes, _ = restitution_friction(G, Wi, u_c, [0.0], [0.6], [0.4])
    assert modes == ["none"] and not np.any(R)


def test_an_island_impact_has_the_same_restitution_friction():
    # the corner's wall replaced by a free ball B of 1e6 kg: the impact is then an island's
    # (a body pair and a plane contact in one problem, impacts/pairs.py).  Its compression
    # picks another member of the squeeze family (N + f = 1 N s, see above): N = 7/9 N s
    # with friction 2/9 N s pushing A off both; the restitution then adds N at each contact
    # with friction mu N against the slip it makes, so A leaves at (1 - mu) N along x and y
    # (B's 1e-6 of A's mass moves it by ~1e-6 m/s)
    mu = 0.3
    sc = ContactScene(gravity=(0, 0, 0))
    sc.add_plane("ground", (0, 0, 0), (1, 0, 0))
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="a")], name="A"),
           position=(0.2, -0.8, 0), velocity=(-1, -1, 0), law=Coulomb(mu))
    sc.add(CompositeBody([SpherePart(0.05, mass=1e6, name="b")], name="B"),
           position=(0.1, -1.05, 0), law=Coulomb(mu))
    add_body_contact(sc, "A", "B", law=Coulomb(mu), impact="newton:1")
    res = mf.contact.simulate(sc, 0.3, impact_law="newton:1")
    assert res.status == "completed"
    imp = res.events_of("impact")
    assert len(imp) == 2
    info = imp[0].info
    assert info["restitution"] == {"A/a@ground": "slip", "A/a~B/b": "slip"}
    _, _, v, w = res.body_state(0)
    for name, axis in (("A/a@ground", 0), ("A/a~B/b", 1)):
        P = np.array(info["impulses"][name])
        N = P[0] / 2.0                                   # compression = restitution (e_n 1)
        assert 1.0 / (1.0 + mu) - 1e-9 <= N <= 1.0 / (1.0 - mu) + 1e-9
        assert math.hypot(P[1], P[2]) <= mu * P[0] * (1 + 1e-12)
        assert v[-1][axis] == pytest.approx((1.0 - mu) * N, abs=1e-5)
    np.testing.assert_allclose(w[-1], 0.0, atol=1e-4)


def test_a_ball_jammed_in_a_groove_without_gravity_rolls_on_along_it():
    # found by the review's random corner impacts (25 of 200 ended "inconsistent" at 081896a,
    # benchmarks/random_impacts/corner.py 0 200): a heavy
    # ball (380 kg, r 1.06 cm, mu 5) struck into a groove of two planes in zero gravity
    # sticks at both contacts; its one free motion is a rotation about the line through the
    # two contact points, which rolls its centre along the groove (n1 x n2).  The
    # acceleration-level check compared the 7e-17 round-off residual of that stuck mode
    # with 1e-8 of M 1e-12 (no gravity to scale it); the scale now has the body's |w|^2 r + |v| |w|
    ns = [np.array([-0.4347, -0.2491, 0.8654]), np.array([0.9003, -0.0966, 0.4245])]
    ns = [n / np.linalg.norm(n) for n in ns]
    v0, w0, r, m = (np.array([0.093, 0.3727, -0.335]), np.array([0.3114, -6.9324, -26.5543]),
                    0.0106, 379.704)
    sc = ContactScene(gravity=(0, 0, 0))
    for i, n in enumerate(ns):
        sc.add_plane(f"p{i}", -r * n, n)
    sc.add(CompositeBody([SpherePart(r, mass=m, name="b")], name="ball"),
           position=-v0 * 0.05, velocity=v0, omega=w0, law=Coulomb(5.0))
    res = mf.contact.simulate(sc, 0.1, impact_law="newton:0.1")
    assert res.status == "completed", res.message
    assert [e.kind for e in res.events] == ["impact", "impact", "stick", "stick"]
    x, q, v, wB = res.body_state(0)
    from multifric.rotation import quat_to_C
    w = quat_to_C(q[-1]) @ wB[-1]
    axis = np.cross(ns[0], ns[1])
    axis /= np.linalg.norm(axis)
    # rolling along the groove: the centre's velocity along n1 x n2, both contact points
    # at rest (1e-9 m/s: the integration's tolerance on the closed contacts' drift)
    assert np.linalg.norm(v[-1] - (v[-1] @ axis) * axis) <= 1e-9
    assert abs(v[-1] @ axis) > 0.1
    for n in ns:
        assert np.linalg.norm(v[-1] + np.cross(w, -r * n)) <= 1e-9
    assert res.E_diss[-1] > 0 and res.energy_drift <= 1e-9


def test_a_normal_impulse_raised_and_relaxed_to_zero_keeps_no_friction():
    # found by the review's random islands (2 of 200, benchmarks/random_impacts/island.py
    # 0 200, after the normal impulses could rise):
    # ball A struck onto the floor and onto a free ball B resting on it, zero gravity;
    # in the sweeps B's floor contact took a raised normal impulse with its friction, then
    # its normal fell back to Poisson's 0 and the friction stayed: |P_t| 3e-3 N s on
    # P_n = 0.  Every contact's impulse must stay in its cone
    sc = ContactScene(gravity=(0, 0, 0))
    sc.add_plane("floor", (0, 0, 0), (1, 0, 0))
    ra, rb = 0.2254838203161789, 0.18968295822528639
    v = np.array([-0.12015508561122289, 0.19379778477758602, 0.06767068101148133])
    cA = np.array([ra, -0.29999559436939355, 0.28475321883518934])
    sc.add(CompositeBody([SpherePart(ra, mass=4.772523414061704, name="a")], name="A"),
           position=cA - v * 0.05, velocity=v,
           omega=(2.210507925174067, -1.8892768405491869, 0.81686962126347), law=Coulomb(0.0))
    sc.add(CompositeBody([SpherePart(rb, mass=184.44240586805924, name="b")], name="B"),
           position=(rb, 0, 0), law=Coulomb(0.2))
    add_body_contact(sc, "A", "B", law=Coulomb(1.0, 0.5), impact="newton:0.9")
    res = mf.contact.simulate(sc, 0.1, impact_law="newton:0.9")
    assert res.status == "completed"
    mu = {"A/a@floor": 0.0, "B/b@floor": 0.2, "A/a~B/b": 1.0}
    hits = [e for e in res.events if "impulses" in e.info]
    assert hits
    for e in hits:
        for name, P in e.info["impulses"].items():
            assert P[0] >= 0.0
            assert math.hypot(P[1], P[2]) <= mu[name] * P[0] * (1 + 1e-9) + 1e-15, (name, P)


def test_an_island_impact_with_an_infinitely_rough_pair_is_solved():
    # found by the review's random islands (4 of 200 at 8c80002, benchmarks/random_impacts/
    # island.py 0 200): a ball struck onto the floor and onto
    # a free ball resting on it, the pair Coulomb(inf); the exhaustive velocity-level mode
    # search offered that contact a slip, whose friction column n - inf e made numpy's SVD
    # raise "did not converge".  An infinitely rough contact now only opens or sticks
    ra, rb, phi = 0.7445365404161061, 0.04127117581726328, 5.29184991311171
    d = 2 * math.sqrt(ra * rb)
    cA = np.array([ra, d * math.cos(phi), d * math.sin(phi)])
    v = np.array([-1.7522751810883979, -1.4402705890014624, -0.19698125637670907])
    sc = ContactScene(gravity=(0, 0, 0))
    sc.add_plane("floor", (0, 0, 0), (1, 0, 0))
    sc.add(CompositeBody([SpherePart(ra, mass=627.5680725749564, name="a")], name="A"),
           position=cA - v * 0.05, velocity=v,
           omega=(-8.505650601032938, -3.91754674845948, -9.316376106769908),
           law=Coulomb(1.0))
    sc.add(CompositeBody([SpherePart(rb, mass=478.31114454511857, name="b")], name="B"),
           position=(rb, 0, 0), law=Coulomb(0.2))
    add_body_contact(sc, "A", "B", law=Coulomb(math.inf), impact="newton:0.5")
    res = mf.contact.simulate(sc, 0.1, impact_law="newton:0.5")
    assert res.status == "completed", res.message
    mu = {"A/a@floor": 1.0, "B/b@floor": 0.2, "A/a~B/b": math.inf}
    hits = [e for e in res.events if "impulses" in e.info]
    assert hits
    for e in hits:
        assert e.info["energy_lost"] >= 0.0
        for name, P in e.info["impulses"].items():
            lim = mu[name] * P[0] if P[0] > 0.0 else 0.0          # (inf x 0: no friction)
            assert P[0] >= 0.0 and math.hypot(P[1], P[2]) <= lim * (1 + 1e-9) + 1e-15


def test_garwins_grip_in_a_simultaneous_impact_is_clipped_to_the_cone():
    # Ball A (1 kg, r 0.1 m, spinning at -20 rad/s about z) falls at 1 m/s onto ball B on the
    # floor, 2 cm off B's axis; the pair's law is Garwin's superball:0.2,1 with mu 0.5, and
    # A's blow drives B into the floor, so both contacts take one Poisson impact
    # (impacts/pairs.py).  The pair sticks through compression, so its restitution is
    # prescribed: e_n = 0.2 of the normal and e_t = 1 of the tangential compression impulse,
    # which would put the total 1.4 x outside the cone; Garwin's grip is clipped so that
    # the total lies on it (the mutation audit's survivor m17: nothing checked the clip).
    # (At +20 rad/s the grip stays inside the cone unclipped: 0.556 against 0.575 N s.)
    spin = -20.0
    sc = ContactScene()
    sc.add_plane("floor")
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="b")], name="B"), position=(0.1, 0, 0),
           law=Coulomb(0.5))
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="a")], name="A"),
           position=(0.1 + math.sqrt(0.2 ** 2 - 0.02 ** 2) + 0.001, 0.02, 0),
           velocity=(-1.0, 0, 0), omega=(0, 0, spin), law=Coulomb(0.5))
    add_body_contact(sc, "A", "B", law=Coulomb(0.5), impact="superball:0.2,1")
    res = mf.contact.simulate(sc, 0.05)
    assert res.status == "completed"
    e = res.events_of("impact", "A/a~B/b")[0]
    assert e.info["restitution"]["A/a~B/b"] == "fixed"
    P = e.info["impulses"]["A/a~B/b"]
    # on the cone (the clip is what binds), to round-off
    assert math.hypot(P[1], P[2]) == pytest.approx(0.5 * P[0], rel=1e-12)
    for name, Pk in e.info["impulses"].items():
        assert math.hypot(Pk[1], Pk[2]) <= 0.5 * Pk[0] * (1 + 1e-12)
    assert e.info["energy_lost"] >= 0.0
