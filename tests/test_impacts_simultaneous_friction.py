"""A known limitation (xfail, strict): friction during the restitution of a simultaneous
impact of one body at several contacts (``newton:E`` with E > 0).

Found by an adversarial review: a ball driven into a corner (ground and wall, both struck
at the same instant, mu = 0.3, e_n = 1) leaves at exactly (1, 1, 0) m/s with no spin and
E_diss = 6e-16 J, the frictionless answer: the simultaneous branch of
``impacts/_body.py`` scales the compression's impulses by (1 + e_n) (Poisson), and at the
end of compression both normal speeds are 0 and nothing slips, so no friction acts; but
the ground's restitution impulse and the wall's then make each contact slide along the
other's normal while both still press.  With the wall 1e-9 m further (two impacts in a
row, each by Stronge's law) the ball leaves at (0.918, 0.714) m/s, spinning at 9.18
rad/s, 0.1545 J lost: the answer jumps with a 1e-9 m change of the geometry.  A fix needs
the restitution phase solved with its own friction (a velocity-level mode search with the
restitution's normal impulses), not done.
"""

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart


def _corner(off):
    sc = ContactScene(gravity=(0, 0, 0))
    sc.add_plane("ground", (0, 0, 0), (1, 0, 0))
    sc.add_plane("wall", (0, -1 - off, 0), (0, 1, 0))
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="b")], name="ball"),
           position=(0.2, -0.8, 0), velocity=(-1, -1, 0), law=Coulomb(0.3))
    res = mf.contact.simulate(sc, 0.3, impact_law="newton:1")
    assert res.status == "completed"
    return res


@pytest.mark.xfail(strict=True, reason="friction in a simultaneous impact's restitution "
                   "phase is not solved (impacts/_body.py scales the compression impulses)")
def test_a_simultaneous_corner_impact_has_friction_in_its_restitution():
    sim, seq = _corner(0.0), _corner(1e-9)
    # the sequential answer (two one-contact Stronge impacts 1e-9 m apart) has friction
    assert seq.E_diss[-1] > 0.1
    # the simultaneous one should be close to it, not frictionless
    assert sim.E_diss[-1] > 0.05
    np.testing.assert_allclose(sim.body_state(0)[2][-1], seq.body_state(0)[2][-1], atol=0.1)
