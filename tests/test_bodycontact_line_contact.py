"""Parallel capsules touching along a line: a split capsule pair's two end contacts.

A capsule pair used to be one contact at the closest points of the two segments; for
parallel segments those are not unique, and the rule placed the point at a segment end.
A short capsule U lying along a longer one L was then held at one end only: it tipped,
the point jumped to the other end, and a 2 ms slide took 14,768 RHS and 15.5 s
(``python benchmarks/closed_pair_books.py``, part 4).  The pair is now five feature
sub-pairs (``bodycontact.split_capsule_pair``): U's two ends on L's capsule, L's two ends
on U's capsule, and the segments' inside points; a line contact is two of them, at the
ends of the overlap, each with its own force.  Each scene below against its closed form:

1. *Sliding along the line* (U at V on L, pair friction mu, L sticking on the ground):
   U decelerates at mu g and stops at ``t* = V / (mu g)`` after ``V^2 / (2 mu g)``; the
   friction acts r below U's axis, so the end forces differ by the pitch moment
   balance: ``N_rear, N_front = m g / 2 -+ mu m g r / (2 h)`` (h U's half-length), and
   ``m g / 2`` each once it sticks.
2. *Dropped flat* (e_n = 0): both ends land at once and U rests on two contacts of
   ``m g / 2`` each.
3. *Overhanging L's end* (U's centre d beyond it, at rest): U's rear end on L would have
   to pull, so only L's end on U's capsule holds, as a pivot at rest: angular
   acceleration ``alpha = m g d / (I + m (d^2 + r^2))`` about the contact, normal force
   ``m (g - alpha d)`` and friction ``m alpha r`` (r: the contact below U's axis).
"""

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb
from multifric.contact.bodycontact import add_body_contact, group_of
from multifric.contact.geometry import CapsulePart

G, R, H, M = 9.81, 0.05, 0.1, 1.0      # m/s^2; U's radius, half-length (m), mass (kg)
PAIR = "U/up~L/lo"


def _scene(x_u, z_u, v_u=(0.0, 0.0, 0.0), mu=0.8):
    """L (radius R, half-length 0.2 m, 5 kg) resting on the ground along x, sticking (mu
    0.8); U (radius R, half-length H, mass M) parallel to it at (x_u, 0, z_u)."""
    sc = ContactScene(gravity=(0.0, 0.0, -G))
    sc.add_plane("ground", point=(0, 0, 0), normal=(0, 0, 1))
    sc.add(CompositeBody([CapsulePart((-0.2, 0, 0), (0.2, 0, 0), R, mass=5.0, name="lo")],
                         name="L"), position=(0, 0, R), law=Coulomb(0.8))
    sc.add(CompositeBody([CapsulePart((-H, 0, 0), (H, 0, 0), R, mass=M, name="up")],
                         name="U"), position=(x_u, 0, z_u), velocity=v_u, law=Coulomb(0.8))
    add_body_contact(sc, "U", "L", law=Coulomb(mu), impact="newton:0.0")
    return sc


def _books(res):
    assert res.energy_drift < 1e-12                   # measured <= 7e-16
    assert np.min(np.diff(res.E_diss)) > -1e-12       # friction never does positive work


def test_a_capsule_sliding_along_a_parallel_one_stops_where_the_closed_form_says():
    V, mu = 0.5, 0.2
    sc = _scene(0.0, 3 * R, (V, 0.0, 0.0), mu)
    assert [p.name for p in group_of(sc, PAIR)] == [f"{PAIR}:{s}" for s in
                                                   ("a0", "a1", "b0", "b1", "ab")]
    res = mf.contact.simulate(sc, 0.4)
    assert res.status == "completed"
    a0, a1 = res.bb_pairs.index(f"{PAIR}:a0"), res.bb_pairs.index(f"{PAIR}:a1")
    # U's two ends carry it; the other sub-pairs never close
    assert np.all(np.delete(res.bb_phase, [a0, a1], axis=1) == "open")
    t_stop = V / (mu * G)
    st = [e for e in res.events_of("stick") if e.t > 0]
    assert {e.contact for e in st} == {f"{PAIR}:a0", f"{PAIR}:a1"}
    # event location at rtol 1e-10: 1e-9 s (measured ~1e-16 s)
    assert all(e.t == pytest.approx(t_stop, abs=1e-9) for e in st)
    x_u, _, v_u, w_u = res.body_state("U")
    # 1e-10 m: the integration of a quadratic (exact to round-off; measured ~1e-17)
    assert x_u[-1, 0] == pytest.approx(V * V / (2 * mu * G), abs=1e-10)
    sl = (res.t > 0) & (res.t < t_stop - 1e-6)       # (the sample at the stop: after it)
    assert sl.sum() > 3
    fr = mu * M * G * R / (2 * H)            # the pitch moment of the friction, shared
    # 1e-9 relative: the island's solve (round-off) and the located events
    assert np.allclose(res.bb_tau[sl, a0, 0], M * G / 2 - fr, rtol=1e-9)
    assert np.allclose(res.bb_tau[sl, a1, 0], M * G / 2 + fr, rtol=1e-9)
    for j in (a0, a1):                       # slipping: on the kinetic cone, against +x
        assert np.allclose(res.bb_tau[sl, j, 2] ** 2 + res.bb_tau[sl, j, 1] ** 2,
                           (mu * res.bb_tau[sl, j, 0]) ** 2, rtol=1e-9)
    after = res.t > t_stop + 1e-6
    assert np.allclose(res.bb_tau[after, a0, 0], M * G / 2, rtol=1e-9)
    assert np.allclose(res.bb_tau[after, a1, 0], M * G / 2, rtol=1e-9)
    # no tipping: U's pitch rate is round-off (measured 1.0e-12 rad/s), and it is at rest
    assert np.abs(w_u).max() < 1e-10 and np.abs(v_u[after]).max() < 1e-12
    x_l = res.body_state("L")[0]
    assert np.abs(x_l - x_l[0]).max() < 1e-12      # L sticks on the ground
    # all of U's kinetic energy went to the pair's friction
    assert res.E_diss[-1] == pytest.approx(0.5 * M * V * V, rel=1e-9)
    _books(res)
    # the cost: measured 109 RHS (14,768 for 2 ms as one contact); bound with margin
    assert res.nfev < 1000


@pytest.mark.parametrize("x_u", [0.0, 0.05])
def test_a_capsule_dropped_flat_on_a_parallel_one_rests_on_both_ends(x_u):
    sc = _scene(x_u, 3 * R + 0.01)
    res = mf.contact.simulate(sc, 0.3)
    assert res.status == "completed"
    hits = res.events_of("impact")
    assert {e.contact for e in hits} == {f"{PAIR}:a0", f"{PAIR}:a1"}
    # both land at the free-fall time of 0.01 m (1e-9 s: event location)
    assert all(e.t == pytest.approx(np.sqrt(2 * 0.01 / G), abs=1e-9) for e in hits)
    a0, a1 = res.bb_pairs.index(f"{PAIR}:a0"), res.bb_pairs.index(f"{PAIR}:a1")
    assert res.bb_tau[-1, a0, 0] == pytest.approx(M * G / 2, rel=1e-9)
    assert res.bb_tau[-1, a1, 0] == pytest.approx(M * G / 2, rel=1e-9)
    assert list(res.bb_phase[-1]) == ["stick", "stick", "open", "open", "open"]
    _, _, v_u, w_u = res.body_state("U")
    assert np.abs(v_u[-1]).max() < 1e-12 and np.abs(w_u[-1]).max() < 1e-12
    _books(res)
    assert res.nfev < 1000                   # measured 64-79


def test_a_capsule_overhanging_the_end_pivots_on_it():
    d = 0.03                                 # U's centre beyond L's end (x = 0.2 m), m
    sc = _scene(0.2 + d, 3 * R)
    res = mf.contact.simulate(sc, 0.002)
    assert res.status == "completed"
    b1 = res.bb_pairs.index(f"{PAIR}:b1")    # L's end on U's capsule
    assert [e.contact for e in res.events_of("stick") if "~" in e.contact] == [f"{PAIR}:b1"]
    # U's rear end touches L too (gap 0) but would have to pull: it stays open
    assert np.all(np.delete(res.bb_phase, b1, axis=1) == "open")
    I = sc.bodies[1].inertia[1, 1]
    alpha = M * G * d / (I + M * (d * d + R * R))
    # at t = 0 (1e-9 relative: the island's solve)
    assert res.bb_tau[0, b1, 0] == pytest.approx(M * (G - alpha * d), rel=1e-9)
    assert abs(res.bb_tau[0, b1, 2]) == pytest.approx(M * alpha * R, rel=1e-9)
    assert abs(res.bb_tau[0, b1, 1]) < 1e-12
    # U's spin after a short time: alpha t to first order (the rate changes at O(t), so
    # 1e-4 relative at t <= 1e-3 s)
    _, _, _, w_u = res.body_state("U")
    k = (res.t > 0) & (res.t <= 1e-3)
    assert k.any()
    assert np.allclose(w_u[k, 1] / res.t[k], alpha, rtol=1e-4)
    _books(res)
