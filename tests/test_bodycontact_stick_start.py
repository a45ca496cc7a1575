"""Closed body pairs: a stick starts at rest, a capsule's seam is an integration boundary.

Three draws that failed the invariants, frozen here (the first two are Hypothesis draws
of tests/properties/test_ellipsoid_pair_properties.py with the parts' uniform-solid
inertias; the third is draw 44 of a ground search like benchmarks/ground_pair_search.py):

1. *Creep after a stick* (ellipsoid on ellipsoid, free flight, superball e_n = 0, mu = 1):
   the pair slips after the impact and sticks at 0.0186 s with 8.7e-7 m/s of slip left
   across its held direction (below ``v_dir``).  Sticking kept it (a_t = 0 holds v_t), and
   the impulse that removed it also changed the pair's normal speed: either way the
   contact force did work on a creep, E_diss fell by 7.8e-10 of T.  ``island._zero_slip``
   now removes it at the stick by the least-energy impulse with the normal speeds held.
2. *A seam stepped over* (capsule on ellipsoid, free flight, frictionless, e_n = 0): the
   closest point on the capsule leaves its end cap for the cylinder at 0.00805 s; the
   RHS jumps there (the bias's branch, test_bodycontact_capsule_seam.py) and DOP853
   stepping over it left 2.1e-9 m/s of normal speed: the gap grew to 2.9e-11 m and E_diss
   fell by 1.2e-10 of T.  The crossing is now an event (``island.seam_events``).
3. *A slip-stop loop* (capsule dropped on a capsule resting on the ground, e_n = 0): a slip
   started at the cone turned back across its direction at 3e-9 m/s; restarted from rest
   with that residual slip, the friction (held along the onset direction below v_dir) was
   tilted by |v_t| / v_dir and the slip stopped again at once: "too many events" at one
   instant.  The restart now starts at rest (the same impulse).  Slow tier (~8 s).
"""

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb
from multifric.contact.bodycontact import add_body_contact, group_of, pair_kin
from multifric.contact.engine import _Model
from multifric.contact.geometry import CapsulePart, EllipsoidPart
from multifric.contact.island import IslandKin
from multifric.contact.system import Tolerances

GAP = 0.004        # m, the gap at the start (as in the property)


def _free_pair(A, B, qa, qb, d, U, wa, wb, spec, mu):
    """A (part, mass) thrown at B along -n from GAP away, free flight (the property's
    ``_start``: Newton on the centre distance along ``d`` until the gap is GAP)."""
    (pa, ma), (pb, mb) = A, B
    size = float(np.max(getattr(pa, "axes", [0.0]))) or float(np.linalg.norm(pa.a)) + pa.radius
    sizeb = float(np.max(getattr(pb, "axes", [0.0]))) or float(np.linalg.norm(pb.a)) + pb.radius

    def scene(dist, va):
        sc = ContactScene(gravity=(0.0, 0.0, 0.0))
        sc.add_plane("far", point=(-10.0, 0.0, 0.0))
        sc.add(CompositeBody([pb], mass=mb, inertia=np.diag(pb.central_inertia()).copy(),
                             name="B"), position=np.zeros(3), orientation=qb, omega=wb,
               law=Coulomb(0.5))
        sc.add(CompositeBody([pa], mass=ma, inertia=np.diag(pa.central_inertia()).copy(),
                             name="A"), position=dist * d, orientation=qa, velocity=va, omega=wa,
               law=Coulomb(0.5))
        add_body_contact(sc, "A", "B", law=Coulomb(mu), impact=spec)
        return sc

    dist = size + sizeb + GAP
    for _ in range(30):
        sc = scene(dist, np.zeros(3))
        gap, n = pair_kin(sc, sc.body_pairs[0], sc.initial_state())[:2]
        if abs(gap - GAP) < 1e-9:
            break
        dist -= (gap - GAP) / max(float(n @ d), 0.2)
    return scene(dist, -U * n)


def _pair_row(sc, y):
    ik = IslandKin(_Model(sc, Tolerances()), (0, 1), y)
    return ik.rows[max(ik.rows)]


def _books(res):
    """Largest fall of E_diss relative to the energy scale, and the E + E_diss drift."""
    scale = float(np.max(np.abs(res.E) + res.E_diss))
    return float(np.min(np.diff(res.E_diss))) / scale, res.energy_drift


def creep_scene():
    """Draw 1 (docstring): an ellipsoid pair that slips, then sticks."""
    return _free_pair((EllipsoidPart([0.03125, 0.0625, 0.0625], name="pa", mass=1.0), 1.0),
                    (EllipsoidPart([0.0625, 0.03125, 0.09375], name="pb", mass=1.0), 1.0),
                    qa=np.array([0.0, 1.0, 0.0, 0.0]),
                    qb=np.array([0.0, 0.35355339, 0.0, 0.93541435]),
                    d=np.array([1.0, 0.0, 0.0]), U=1.0, wa=np.array([0.0, 1.15470054, 0.0]),
                    wb=np.array([1.53960072, 0.0, 0.0]), spec="superball:0.0,1.0", mu=1.0)


def test_a_pair_that_sticks_after_slipping_does_not_creep():
    sc = creep_scene()
    res = mf.contact.simulate(sc, 3 * GAP + 0.01)
    assert res.status == "completed", res.message
    kinds = [e.kind for e in res.events if e.contact == sc.body_pairs[0].name]
    assert kinds[-2:] == ["slip", "stick"], kinds
    row = _pair_row(sc, res.y[-1])
    # true sticking: 2.2e-14 m/s of slip and 2.6e-14 m/s of normal speed at the end
    # (8.7e-7 m/s slip on 7c69d31, benchmarks/closed_pair_books.py; 8.6e-8 m/s normal speed
    # with an impulse holding only the slip); 1e-12: round-off of speeds ~0.3 m/s
    assert float(np.linalg.norm(row.vt)) <= 1e-12
    assert abs(float(row.n @ row.vc)) <= 1e-12
    dip, drift = _books(res)
    # E_diss never falls: -2.8e-16 of T (-7.8e-10 before); the property's bound is 1e-10
    assert dip >= -1e-12 and drift <= 1e-11


def seam_scene():
    """Draw 2 (docstring): a capsule sliding on an ellipsoid over its seam."""
    r = 0.0625
    return _free_pair((CapsulePart((-r, 0, 0), (r, 0, 0), r, name="pa", mass=0.125), 0.125),
                    (EllipsoidPart([0.09375, 0.03125, 0.0625], name="pb", mass=0.25), 0.25),
                    qa=np.array([0.0, 0.99215674, 0.0, 0.125]),
                    qb=np.array([0.88192126, -0.47139674, 0.0, 0.0]),
                    d=np.array([0.0, 0.0, 1.0]), U=1.0, wa=np.zeros(3),
                    wb=np.array([1.53960072, 0.0, 0.0]), spec="newton:0.0", mu=0.0)


def test_a_capsule_pair_crossing_its_seam_keeps_its_normal_speed():
    sc = seam_scene()
    res = mf.contact.simulate(sc, 3 * GAP + 0.01)
    assert res.status == "completed", res.message
    row = _pair_row(sc, res.y[-1])
    # still closed and sliding at the end.  Normal speed: 2.1e-9 m/s from the seam on
    # before; now round-off of the bias's differences on the cylinder's branch, within
    # +-8.3e-11 m/s over the run (1.1e-11 at the end), the gap within +-3e-12 m; with the
    # branch held over the segment up to the seam event (island.seam_locks: no jump for
    # DOP853 to step over) 4.5e-12 m/s at the stored samples, 663 -> 108 RHS
    assert float(np.linalg.norm(row.vt)) > 0.1
    assert abs(float(row.n @ row.vc)) <= 2e-10 and abs(row.gap) <= 1e-11
    dip, drift = _books(res)
    assert dip >= -1e-11 and drift <= 1e-11      # -2.6e-13 (-5.7e-13 unheld, -1.16e-10 before)


def ground_loop_scene():
    """Draw 3 (docstring): a capsule dropped on a capsule resting on the ground."""
    pb = CapsulePart((-0.02467407439639589, 0, 0), (0.02467407439639589, 0, 0),
                     0.07143762041340629, name="pb", mass=0.8953539114492775)
    pa = CapsulePart((-0.09722655533299798, 0, 0), (0.09722655533299798, 0, 0),
                     0.04434624366926787, name="pa", mass=1.364754066386588)
    ground = Coulomb(0.6835101225213223)
    off = np.array([0.26738516830774994, -0.2117677336428634]) * 0.09611169480980218

    def scene(za):
        sc = ContactScene(gravity=(0.0, 0.0, -9.81))
        sc.add_plane("ground", point=(0, 0, 0), normal=(0, 0, 1))
        sc.add(CompositeBody([pb], mass=pb.mass, inertia=np.diag(pb.central_inertia()).copy(),
                             name="B"), position=(0, 0, 1.0), resting_on="ground", law=ground,
               orientation=(-0.4368991860047299, -0.23944299632706015, 0.2913662356510659,
                            -0.8166344772913102))
        sc.add(CompositeBody([pa], mass=pa.mass, inertia=np.diag(pa.central_inertia()).copy(),
                             name="A"), position=(off[0], off[1], za), law=ground,
               orientation=(0.2219424172256361, 0.3020398865480216, 0.6973850887273664,
                            0.6108743802049837), velocity=(0, 0, -2.878327642984948),
               omega=(-0.519995615008002, 2.5802915267314432, 2.5046208207554312))
        # one contact, as when the draw was found: split into features (the default now)
        # the pair takes another path, which does not loop even without the fix
        add_body_contact(sc, "A", "B", law=Coulomb(0.4149376703314663), impact="newton:0.0",
                         split=False)
        return sc

    za = 2.0 * (0.14157279900226585 + 0.09611169480980218) + 0.05
    for _ in range(30):                 # A 4 mm above B (secant steps on its height)
        sc = scene(za)
        gap = pair_kin(sc, sc.body_pairs[0], sc.initial_state())[0]
        if abs(gap - GAP) < 1e-9:
            break
        za -= gap - GAP
    return sc


@pytest.mark.slow
def test_a_slip_restarted_from_rest_on_the_ground_does_not_loop():
    sc = ground_loop_scene()
    res = mf.contact.simulate(sc, 0.05)
    # "too many events" at t = 0.0172434 s before (a slip-stop loop at one instant)
    assert res.status == "completed", res.message
    names = {p.name for p in group_of(sc, sc.body_pairs[0])}   # a split capsule pair
    assert any(e.kind == "slip" and e.contact in names for e in res.events)
    dip, drift = _books(res)
    assert dip >= -1e-12 and drift <= 1e-10      # measured -5.6e-14 and 1.6e-11
    assert res.nfev < 20_000                      # 7,193 measured (7,345 before seam_locks,
    # 5,379 before STIFF_CRAWL: LSODA from the restart does not get on, 3,000 calls, and the
    # segment is redone DOP853 first)
