"""Hypothesis: random frictional impacts of ellipsoid, capsule and sphere parts in free flight.

The pair kinds added after issue 10 (ellipsoid-ellipsoid, ellipsoid-capsule; see
``contact/bodycontact.py``'s ``_CORES``), with sphere-ellipsoid beside them.  Body A,
a random ellipsoid, capsule or sphere part with random mass, principal inertias,
orientation and spin, is thrown at body B, another such part (at least one of the two
an ellipsoid), both free in zero gravity.  Random e_n (0 included: the pair may stay
touching, then stick, slip or separate), e_t and friction.  Checked for the whole run:

* every impact: normal impulse >= 0 and the tangential one inside the cone
  ``|P_t| <= mu_s P_n`` (1e-9 relative + 1e-12 of the impulse scale M U, as for the
  sphere pairs in test_pair_impact_properties.py), and no kinetic energy gained;
* E + E_diss constant (``energy_drift <= 1e-9``, the sphere pairs' bound) and E_diss
  never falling;
* linear momentum of the pair conserved to 1e-12 (an impulse +P on A and -P on B;
  persistent contact forces likewise); angular momentum about the origin to 1e-9 of
  its scale (the contact engine integrates the rotations at rtol 1e-10).

The parts have their own uniform-solid inertias (``central_inertia``).  With those, two
defects showed, both fixed: a closed ellipsoid-capsule pair's gap drifting across the
capsule's cylinder-to-cap seam (test_bodycontact_capsule_seam.py), and a pair that
sticks after slipping keeping the residual slip velocity the slip left across its held
direction, the sticking force doing work on it (island._zero_slip): E_diss fell by up to
2.2e-10 of T.

Not here: the same throw onto B resting on the ground.  Tried outside the suite, it found
a heavy ball (4.2 kg) resting (e_n = 0) on a light ellipsoid (0.1 kg) on the ground
chattering into "too many events" (1,433 impacts): README "Not done".
"""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.bodycontact import add_body_contact, pair_kin
from multifric.contact.geometry import CapsulePart, EllipsoidPart
from multifric.contact.world import BODY_STATES
from multifric.rotation import quat_to_C

from prop_helpers import n_sim_examples, unit_quaternions

GAP = 0.004        # m, the target gap between A and B at the start
fl = lambda lo, hi: st.floats(lo, hi, allow_nan=False, allow_infinity=False)  # noqa: E731


#: (kind of A, kind of B): every ordered pair with an ellipsoid
KINDS = [("ellipsoid", "ellipsoid"), ("ellipsoid", "capsule"), ("capsule", "ellipsoid"),
         ("ellipsoid", "sphere"), ("sphere", "ellipsoid")]


@st.composite
def part(draw, name, kind):
    """(kind, part, bounding radius m, mass kg, principal inertias kg m^2)."""
    m = draw(fl(0.1, 5.0))
    if kind == "ellipsoid":
        ax = np.array([draw(fl(0.02, 0.1)) for _ in range(3)])
        p, size = EllipsoidPart(ax, name=name, mass=m), float(ax.max())
    elif kind == "sphere":
        size = draw(fl(0.02, 0.08))
        p = SpherePart(size, name=name, mass=m)
    else:
        r, half = draw(fl(0.02, 0.08)), draw(fl(0.01, 0.1))
        p, size = CapsulePart((-half, 0, 0), (half, 0, 0), r, name=name, mass=m), half + r
    # the parts' own uniform-solid inertias (principal: each part's axes are the body's)
    return kind, p, size, m, np.diag(p.central_inertia()).copy()


@st.composite
def pair_case(draw):
    ka, kb = draw(st.sampled_from(KINDS))
    A, B = draw(part("pa", ka)), draw(part("pb", kb))
    qa, qb = draw(unit_quaternions()), draw(unit_quaternions())
    d = np.array([draw(fl(-1, 1)) for _ in range(3)])
    d /= max(float(np.linalg.norm(d)), 1e-9)
    if float(np.linalg.norm(d)) < 0.5:
        d = np.array([1.0, 0.0, 0.0])
    U = draw(fl(0.3, 3.0))
    # spins with rim speeds below U/4 each: the gap still closes at >= U/2 along the
    # normal, within ~2 GAP/U, turning the parts by a few degrees at most
    wa = np.array([draw(fl(-1, 1)) for _ in range(3)]) * 0.25 * U / (math.sqrt(3) * A[2])
    wb = np.array([draw(fl(-1, 1)) for _ in range(3)]) * 0.25 * U / (math.sqrt(3) * B[2])
    e_n = draw(st.one_of(st.just(0.0), fl(0.0, 1.0)))
    law = draw(st.sampled_from(["newton", "superball"]))
    e_t = draw(fl(-1.0, 1.0))
    spec = f"newton:{e_n!r}" if law == "newton" else f"superball:{e_n!r},{e_t!r}"
    return dict(A=A, B=B, qa=qa, qb=qb, d=d, U=U, wa=wa, wb=wb, spec=spec,
                mu=draw(fl(0.0, 1.5)))


def _scene(c, dist, va):
    sc = ContactScene(gravity=(0.0, 0.0, 0.0))
    sc.add_plane("far", point=(-10.0, 0.0, 0.0))
    law = Coulomb(0.5)
    (_, pb, _, mb, ib), (_, pa, _, ma, ia) = c["B"], c["A"]
    sc.add(CompositeBody([pb], mass=mb, inertia=ib, name="B"), position=np.zeros(3),
           orientation=c["qb"], omega=c["wb"], law=law)
    sc.add(CompositeBody([pa], mass=ma, inertia=ia, name="A"), position=dist * c["d"],
           orientation=c["qa"], velocity=va, omega=c["wa"], law=law)
    add_body_contact(sc, "A", "B", law=Coulomb(c["mu"]), impact=c["spec"])
    return sc


def _start(c):
    """The scene with A's centre moved along d until the gap is GAP (Newton on the
    distance: d gap / d dist = n . d), and A's centre moving at U along -n (the pair's
    normal there) so that the gap closes."""
    dist = c["A"][2] + c["B"][2] + GAP
    for _ in range(30):
        sc = _scene(c, dist, np.zeros(3))
        gap, n = pair_kin(sc, sc.body_pairs[0], sc.initial_state())[:2]
        if abs(gap - GAP) < 1e-9:
            break
        dist -= (gap - GAP) / max(float(n @ c["d"]), 0.2)
    return _scene(c, dist, -c["U"] * n)


def _momenta(sc, y):
    """Linear momentum (3,) and angular momentum about the origin (3,) of both bodies."""
    P, L = np.zeros(3), np.zeros(3)
    for i, b in enumerate(sc.bodies):
        o = BODY_STATES * i
        x, q, w, v = y[o:o + 3], y[o + 3:o + 7], y[o + 10:o + 13], y[o + 7:o + 10]
        C = quat_to_C(q)
        P += b.mass * v
        L += b.mass * np.cross(x, v) + C @ (b.inertia @ w)
    return P, L


@settings(max_examples=n_sim_examples(), deadline=None)
@given(pair_case())
def test_random_ellipsoid_pair_impacts_keep_the_cone_and_the_books(c):
    sc = _start(c)
    pair = sc.body_pairs[0]
    res = mf.contact.simulate(sc, 3 * GAP / c["U"] + 0.01)
    if res.status == "painleve":        # see test_pair_impact_properties.py
        assert pair.law.mu_k > 0 and "A_nn" in res.message, res.message
    else:
        assert res.status == "completed", res.message
    imps = res.events_of("impact")
    assert imps, "A must reach B"
    scale_P = max(c["A"][3], c["B"][3]) * (c["U"] + 1.0)
    T_scale = float(np.max(res.E + res.E_diss))
    for ev in imps:
        for name, P in ev.info.get("impulses", {ev.contact: ev.info["impulse"]}).items():
            assert P[0] >= -1e-12 * scale_P, (name, P)
            assert math.hypot(P[1], P[2]) <= pair.law.mu_s * P[0] * (1 + 1e-9) + 1e-12 * scale_P, \
                (name, P)
        assert ev.info["energy_lost"] >= -1e-12 * T_scale
    assert res.energy_drift <= 1e-9
    assert np.all(np.diff(res.E_diss) >= -1e-10 * T_scale)
    P0, L0 = _momenta(sc, sc.initial_state())
    P1, L1 = _momenta(sc, res.y[-1])
    assert np.max(np.abs(P1 - P0)) <= 1e-12 * max(float(np.abs(P0).max()), scale_P)
    L_scale = max(float(np.abs(L0).max()), scale_P * (c["A"][2] + c["B"][2]))
    assert np.max(np.abs(L1 - L0)) <= 1e-9 * L_scale

