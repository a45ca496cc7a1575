"""The assembler is generic over bodies and contacts (block structure)."""

import numpy as np

import multifric as mf
from multifric.system import BODY_STATES, UnifiedSystem


# the sleeping top with the small perturbation u2 = 0.022 rad/s: it wobbles
# without tumbling, so step-size differences between the coupled and the solo
# integrations are not amplified chaotically (the u2 = 0.087 top tumbles and
# magnifies 1e-13 local differences to 1e-8 by t = 0.6 s)
SOLO = (("sphere", {}), ("sleeping-top", {"u2": 0.022}))


def two_body_scene():
    sc = mf.Scene(g=9.81, name="pair")
    ball = mf.scenes.build("sphere").placements[0]
    top = mf.scenes.build("sleeping-top", u2=0.022).placements[0]
    for pl in (ball, top):
        sc.add(pl.body, pl.law, quaternion=pl.quaternion, omega=pl.omega,
               velocity=tuple(pl.velocity), position=(5.0 * len(sc.placements), 0.0))
    return sc


def test_block_rhs_equals_solo_rhs():
    sc = two_body_scene()
    sysm = UnifiedSystem(sc)
    y = sc.initial_state()
    st = mf.laws.Phase("stick")
    sl = mf.laws.Phase("slip")
    both = sysm.rhs(0.0, y, (sl, st))
    for i, ((name, ov), ph) in enumerate(zip(SOLO, (sl, st))):
        solo = mf.scenes.build(name, **ov)
        s1 = UnifiedSystem(solo)
        y1 = solo.initial_state()
        d1 = s1.rhs(0.0, y1, (ph,))
        np.testing.assert_allclose(both[BODY_STATES * i:BODY_STATES * (i + 1)][:10],
                                   d1[:10], rtol=1e-13, atol=1e-15)


def test_two_independent_bodies_reproduce_their_solo_trajectories():
    tol = 1e-13
    t = np.linspace(0.0, 1.0, 101)
    pair = mf.simulate(two_body_scene(), 1.0, rtol=tol, atol=tol, t_eval=t)
    assert pair.status == "completed"
    for i, (name, ov) in enumerate(SOLO):
        solo = mf.simulate(mf.scenes.build(name, **ov), 1.0, rtol=tol, atol=tol, t_eval=t)
        a = pair.y[:, BODY_STATES * i:BODY_STATES * i + 10]
        b = solo.y[:, :10]
        assert np.max(np.abs(a - b)) < 1e-10
        ev_pair = [(round(e.t, 9), e.kind) for e in pair.events if e.contact == i]
        ev_solo = [(round(e.t, 9), e.kind) for e in solo.events]
        assert ev_pair == ev_solo
    assert [e.kind for e in pair.events] == ["stick"]  # the sphere's slip-to-roll
