"""Heavy balls on light ellipsoids on the ground: two runs that did not end, against invariants.

1. *A light body squeezed between a heavy one and the ground: rest-speed impacts close
   at rest* (the first test, below).
2. *A light spinning ellipsoid's slip stopping on its own* (the last test, draw 64 of the
   same search): after the ball lifts off, a 0.08 kg ellipsoid spinning at 27 rad/s slips
   on the ground, its slip slowing to 1e-7 m/s, below ``v_dir``, where the friction is
   held along the onset direction d; the slip turned by 90 deg at each stop and was
   re-aimed 446 times in 0.5 ms (not done in 40 s).  A single body's slip stop below
   ``v_dir`` now restarts from rest, as an island's does (README "Bounded cost", (5)).

3. *A slipping contact set to stick* (draw 116, the last test): when the ball lifts off
   at 0.0324 s, the ellipsoid's ground contact slips at 1.64 m/s; the island's mode
   search fell back to enumerating the modes and offered it "stick", which holds
   ``a_t = 0`` - it kept slipping at 1.64 m/s as a "sticking" contact, the sticking
   force working on the slip (E_diss fell by 0.0127 J, 6e-4 of the energy scale).  The
   enumeration at the acceleration level now offers stick only to a contact at rest.
4. *LSODA crawling* (draw 58, slow tier, ~12 s): an island's slip onset where LSODA took
   ~3.5e-10 s per RHS call (not done in 40 s); past 6,000 calls the segment is redone
   with BDF (``engine.STIFF_FALLBACK``).

The first:

A ball (4.87 kg) dropped (e_n = 0, frictionless pair) on a light flat ellipsoid (0.24 kg,
semi-axes 99, 52 and 22 mm) lying on the ground (Coulomb 0.24, inelastic): draw 36 of a
ground search like benchmarks/ground_pair_search.py with a heavy ball on a light
ellipsoid (the chatter README's "Not done" listed from a Hypothesis draw that was not
kept).  After a few impacts the ball rests on the ellipsoid's rim while the ellipsoid
turns under it.  Each rest-speed impact's inelastic impulse - the LCP's one solution -
then lifted the *other* contact at 5e-7 to 5e-5 m/s (pressing the rim lifts the far
side), the island's accelerations brought it back within ~1e-6 s, and the two contacts
traded impacts at a steady 2.5-2.7e-6 / 5.3-5.6e-7 m/s: 10,000 events in 1.3 ms of the 50 ms run
("too many events" after 49 s).

``island.rest_collapse`` (the body-pair Zeno guard at the velocity level): after an
impact arriving slower than ``V_REST``, a touching contact it left separating slower
than ``V_REST`` is closed at rest by one least-energy impulse (here -5.8e-6 N s at the
ground, a pull of the contact's effective mass times its 4.9e-5 m/s), logged as a
``rest`` event with that impulse.  That the chatter was an artefact of resolving a
continuous contact by impulses shows in what follows: with both contacts closed, the
acceleration-level mode holds both with positive normal forces for the rest of the run.
"""

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, EllipsoidPart, SpherePart
from multifric.contact import island
from multifric.contact.bodycontact import add_body_contact

MA, MB = 4.865024009712236, 0.24284109139429744       # kg


def _scene():
    sc = ContactScene(gravity=(0.0, 0.0, -9.81))
    sc.add_plane("ground", point=(0, 0, 0), normal=(0, 0, 1))
    ax = np.array([0.09903757211449168, 0.05206810762622444, 0.0224841149862138])
    mu_g = 0.24139474512531311
    B = EllipsoidPart(ax, name="pb", mass=MB)
    sc.add(CompositeBody([B], mass=MB, inertia=np.diag(B.central_inertia()).copy(), name="B"),
           position=(0, 0, 1.0), resting_on="ground", law=Coulomb(mu_g),
           orientation=(0.8293918080915889, -0.18184776587206006, -0.5272937593085862,
                        -0.03165296371786309))
    A = SpherePart(0.05852560983844629, name="pa", mass=MA)
    rb = float(ax.max())
    sc.add(CompositeBody([A], mass=MA, inertia=np.diag(A.central_inertia()).copy(), name="A"),
           position=(-0.2617489746718744 * rb, -0.112016700193037 * rb, 0.21025183679790085),
           orientation=(0.4954407162907195, -0.5870835543811982, 0.18735086364534845,
                        0.6121854708401854),
           velocity=(0, 0, -0.6013015398416064),
           omega=(-1.2828760639975219, -0.06079667256341222, -0.4728967517706104),
           law=Coulomb(mu_g))
    add_body_contact(sc, "A", "B", law=Coulomb(0.0), impact="newton:0.0")
    return sc


def test_a_heavy_ball_on_a_light_turning_ellipsoid_rests_instead_of_chattering():
    res = mf.contact.simulate(_scene(), 0.05)
    assert res.status == "completed", res.message
    rest = res.events_of("rest")
    assert [e.contact for e in rest] == ["B/pb@ground"]
    e = rest[0]
    # the closed contact's speed was a rest speed, and the impulse is that speed's worth of
    # the lighter body's momentum at most (measured 4.9e-5 m/s, -5.8e-6 N s)
    assert 1e-8 < e.info["v_sep"] < island.V_REST
    assert abs(e.info["impulse"]) <= MB * e.info["v_sep"]
    # afterwards both contacts carry the ball with positive normal forces to the end
    # (measured >= 0.51 N at the ground, >= 0.54 N at the pair): no contact opens again
    after = res.t > e.t
    k = res.k("B/pb@ground")
    assert np.all(res.phase[after, k] != "open") and np.all(res.bb_phase[after, 0] != "open")
    assert res.tau[after, k, 0].min() > 0.1 and res.bb_tau[after, 0, 0].min() > 0.1
    assert not [x for x in res.events if x.t > e.t and x.kind in ("impact", "lift-off")]
    # the books: the closing impulse's kinetic energy went to E_diss
    assert res.energy_drift < 1e-10                       # measured 3.7e-14
    assert np.min(np.diff(res.E_diss)) >= 0.0
    assert res.nfev < 5000                                # measured 476


def test_without_the_guard_the_contacts_trade_impacts(monkeypatch):
    monkeypatch.setattr(island, "REST_COLLAPSE", False)
    res = mf.contact.simulate(_scene(), 0.05, max_events=300)
    assert res.status == "too many events"
    # (the rocking is under way by 0.03 s; the run reaches its 300 events at 0.03328 s
    # since a body pair striking beside touching contacts takes its one-contact impulse)
    late = [x for x in res.events if x.kind in ("impact", "touch-down") and x.t > 0.03]
    speeds = [x.info["approach_speed"] for x in late if "approach_speed" in x.info]
    # a steady micro-rocking, not a Zeno series that dies out: the last approach speeds
    # stay above 1e-7 m/s (measured 2.55e-6 and 5.29e-7 m/s, cycle after cycle)
    assert len(speeds) > 20 and min(speeds[-20:]) > 1e-7
    assert res.t_final < 0.04


def _ground_scene(A, B, qa, qb, za, off, U, wa, mu, mu_g):
    """A ball (radius, mass) dropped on an ellipsoid (semi-axes, mass) resting on the
    ground (ground_pair_search.scene with e_n = 0)."""
    sc = ContactScene(gravity=(0.0, 0.0, -9.81))
    sc.add_plane("ground", point=(0, 0, 0), normal=(0, 0, 1))
    pb = EllipsoidPart(np.array(B[0]), name="pb", mass=B[1])
    sc.add(CompositeBody([pb], mass=B[1], inertia=np.diag(pb.central_inertia()).copy(),
                         name="B"), position=(0, 0, 1.0), orientation=qb, resting_on="ground",
           law=Coulomb(mu_g))
    pa = SpherePart(A[0], name="pa", mass=A[1])
    rb = float(np.max(B[0]))
    sc.add(CompositeBody([pa], mass=A[1], inertia=np.diag(pa.central_inertia()).copy(),
                         name="A"), position=(off[0] * rb, off[1] * rb, za), orientation=qa,
           velocity=(0, 0, -U), omega=wa, law=Coulomb(mu_g))
    add_body_contact(sc, "A", "B", law=Coulomb(mu), impact="newton:0.0")
    return sc


def test_a_light_spinning_ellipsoid_stops_slipping_from_rest():
    sc = _ground_scene(
        (0.03047131642606439, 2.3754959829120295),
        ([0.03938615785641153, 0.050245136552849304, 0.0874164931834228], 0.07591835415133615),
        (0.17387422056698207, 0.2579130496328269, 0.6439730843641939, -0.6989615732397498),
        (0.2847681296175579, -0.4424246535164044, -0.7056393923624039, 0.47459518145618007),
        0.14114522873497487, (-0.17065217102540986, 0.16816460597984761), 1.3008393313372775,
        (5.504325716023579, -3.794949291140937, -1.158318933461714),
        0.3710345666831421, 0.21407690775645782)
    res = mf.contact.simulate(sc, 0.05)
    assert res.status == "completed", res.message
    k = res.k("B/pb@ground")
    # it ends sticking, and at rest there: true sticking, not a creep (the stop restarts
    # from rest; 1e-9 m/s: the integration's drift over the last ~1 ms)
    assert res.phase[-1, k] == "stick"
    assert res.events_of("stick", "B/pb@ground")[-1].t > 0.045
    assert np.asarray(res.slip_speed)[-1, k] < 1e-9
    assert res.energy_drift < 1e-10                       # measured 2.4e-12
    scale = float(np.max(np.abs(res.E) + res.E_diss))
    assert np.min(np.diff(res.E_diss)) >= -1e-10 * scale  # measured -5.3e-13 J
    assert res.nfev < 20_000                              # measured 3,440 (4,230 before
    #           engine._fd_jacobian and engine.STIFF_CRAWL, 3,215 before system.slip_axis)


def test_a_contact_slipping_with_speed_never_sticks():
    sc = _ground_scene(
        (0.05333547473050708, 4.009959190801286),
        ([0.09880366846067713, 0.04131470844154934, 0.0718952078354961], 0.2954998347150932),
        (0.0030329316802023706, -0.9846569401885957, -0.05068410632321813, 0.1669509893054612),
        (-0.07975214319179494, -0.8704042026997201, -0.4496870692923402, -0.18389578377506666),
        0.18319588862875835, (0.19834774304631497, -0.3209432034791655), 2.6449475942229292,
        (-3.3536164313960763, -4.215913056608584, -4.410388351237161),
        0.0, 0.33367825669690754)
    res = mf.contact.simulate(sc, 0.05)
    assert res.status == "completed", res.message
    k = res.k("B/pb@ground")
    stick = res.phase[:, k] == "stick"
    # every sticking sample at rest (before the fix: 1.64 m/s over 5 ms); 1e-8 m/s is
    # Tolerances.v, the speed below which a slip counts as zero
    assert np.all(np.asarray(res.slip_speed)[stick, k] <= 1e-8)
    scale = float(np.max(np.abs(res.E) + res.E_diss))
    assert np.min(np.diff(res.E_diss)) >= -1e-10 * scale  # measured -9.4e-12 J (-0.0127 J)
    assert res.energy_drift < 1e-10


@pytest.mark.slow
def test_an_island_slip_onset_where_lsoda_crawls_ends():
    sc = _ground_scene(
        (0.02422720401062075, 3.7625693928588),
        ([0.03170674214405946, 0.026781454738638927, 0.05779403303600429], 0.27159217133340186),
        (-0.10877527408304542, -0.24412845228769897, 0.31546537952360226, -0.9105222857535124),
        (0.6158502719457658, -0.7676305033479052, -0.05994270972008553, -0.1669692319727841),
        0.08541421188079906, (-0.14819166667761785, -0.430648465712675), 1.3558181951922725,
        (-0.6337671277665936, 0.23688273783138408, -1.0589901257053231),
        0.4444685557732648, 0.6812133916810802)
    res = mf.contact.simulate(sc, 0.05)
    assert res.status == "completed", res.message
    assert res.nfev < 40_000                              # measured 4,575 (12,764, 6,000 in
    #              LSODA, before the stiff Jacobian and STIFF_CRAWL of 2026-12-17)
    scale = float(np.max(np.abs(res.E) + res.E_diss))
    assert np.min(np.diff(res.E_diss)) >= -1e-10 * scale
    assert res.energy_drift < 1e-9
