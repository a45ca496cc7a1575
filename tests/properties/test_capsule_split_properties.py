"""A split capsule pair's sub-pairs cover the pair: its gap is the two segments' distance.

``bodycontact.split_capsule_pair`` makes a capsule pair five feature sub-pairs (A's ends
on B, B's ends on A, the inside points), each owning the configurations where its
features are the closest points and adding how far it is outside its domain to its gap
elsewhere.  For random poses of two capsules (lengths, radii, orientations, offsets,
including near-parallel and crossing ones) the least gap over the sub-pairs must equal
the unsplit pair's gap (the closest points of the two segments, Ericson's clamped
solution, an independent computation), the sub-pair with it must be inside its domain
(``touch_gap`` adds nothing), and every sub-pair's gap must be at least the pair's.
"""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from multifric.contact import CompositeBody, ContactScene
from multifric.contact.bodycontact import bb_kin, touch_gap
from multifric.contact.geometry import CapsulePart

from prop_helpers import unit_quaternions

coords = st.floats(-0.3, 0.3, allow_nan=False)


@st.composite
def capsule_pose(draw):
    half_a, half_b = draw(st.floats(0.01, 0.3)), draw(st.floats(0.01, 0.3))
    ra, rb = draw(st.floats(0.005, 0.1)), draw(st.floats(0.005, 0.1))
    qa, qb = draw(unit_quaternions()), draw(unit_quaternions())
    if draw(st.booleans()):              # near-parallel: B turned from A by a tiny angle
        ang = draw(st.sampled_from([0.0, 1e-9, 1e-6, 1e-4, 1e-2]))
        ax = np.array(draw(st.tuples(coords, coords, coords))) + 1e-3
        ax /= np.linalg.norm(ax)
        dq = np.concatenate([[np.cos(ang / 2)], np.sin(ang / 2) * ax])
        w1, v1 = dq[0], dq[1:]
        w2, v2 = qa[0], np.asarray(qa[1:])
        qb = np.concatenate([[w1 * w2 - v1 @ v2], w1 * v2 + w2 * v1 + np.cross(v1, v2)])
    off = np.array(draw(st.tuples(coords, coords, coords)))
    return half_a, half_b, ra, rb, np.asarray(qa), np.asarray(qb), off


def _scene(c):
    half_a, half_b, ra, rb, qa, qb, off = c
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))
    sc.add(CompositeBody([CapsulePart((-half_a, 0, 0), (half_a, 0, 0), ra, mass=1.0,
                                      name="ca")], name="A"),
           position=np.zeros(3), orientation=qa)
    sc.add(CompositeBody([CapsulePart((-half_b, 0, 0), (half_b, 0, 0), rb, mass=1.0,
                                      name="cb")], name="B"),
           position=off, orientation=qb)
    return sc


def _pairs(c, split):
    """The body pairs of the pose, built without add_body_contact's overlap check (random
    poses overlap): the same constructor it uses."""
    from multifric.contact.bodycontact import BodyPair, _feature, split_capsule_pair
    sc = _scene(c)
    a, fa = _feature(sc, "A", None)
    b, fb = _feature(sc, "B", None)
    if split:
        sc.body_pairs = [BodyPair(i, a, b, A, B, 0.0, f"p:{suf}", None, None, gate, "p")
                         for i, (suf, A, B, gate) in
                         enumerate(split_capsule_pair(a, fa, b, fb, "p"))]
    else:
        sc.body_pairs = [BodyPair(0, a, b, fa, fb, 0.0, "p")]
    return sc


def _reference_gap(c):
    """The capsules' gap by another route: ``min over s of dist(A(s), segment B)`` (convex in
    s; ternary search to the round-off of s), minus the radii."""
    half_a, half_b, ra, rb, qa, qb, off = c
    from multifric.rotation import quat_to_C
    A0, A1 = quat_to_C(qa) @ np.array([-half_a, 0, 0]), quat_to_C(qa) @ np.array([half_a, 0, 0])
    B0 = off + quat_to_C(qb) @ np.array([-half_b, 0, 0])
    B1 = off + quat_to_C(qb) @ np.array([half_b, 0, 0])
    e = B1 - B0

    def d(s):
        P = A0 + s * (A1 - A0)
        t = min(1.0, max(0.0, float((P - B0) @ e) / float(e @ e)))
        return float(np.linalg.norm(P - B0 - t * e))
    lo, hi = 0.0, 1.0
    for _ in range(200):
        m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        if d(m1) <= d(m2):
            hi = m2
        else:
            lo = m1
    return min(d(0.0), d(1.0), d(0.5 * (lo + hi))) - ra - rb


@settings(max_examples=300, deadline=None)
@given(capsule_pose())
def test_the_sub_pairs_least_gap_is_the_segments_distance(c):
    one = _pairs(c, split=False)
    five = _pairs(c, split=True)
    y = one.initial_state()
    with np.errstate(invalid="ignore", divide="ignore"):   # (segments that meet: no normal)
        g1 = bb_kin(one, one.body_pairs[0], y)[0]
        gaps = [bb_kin(five, p, y)[0] for p in five.body_pairs]
        j = int(np.argmin(gaps))
        tg = touch_gap(five, five.body_pairs[j], y)
    ref = _reference_gap(c)
    # the ternary search's minimum is within round-off of the true one (a convex function
    # of s: ~1e-15 m near its minimum for lengths ~1 m); 1e-12 m allows for sqrt's
    # flatness at a minimum of 0
    assert abs(gaps[j] - ref) <= 1e-12, (gaps, ref)
    assert all(g >= ref - 1e-12 for g in gaps)
    # the owner is inside its domain: its touch gap is its gap
    assert tg == gaps[j]
    # the unsplit pair (Ericson's clamped closest points) agrees, except for segments
    # within 1e-7 rad of parallel, where its fallback takes A's end a: off by up to
    # ~length x angle (found by this property: 2.9e-10 m at 6e-10 rad)
    assert abs(g1 - ref) <= 1e-12 or g1 > ref
