"""Hypothesis: two unequal balls on a frictionless incline, the lower against a wall (issue 10,
persistent body-body contact): the island's static forces against the closed form.

Radii R1 (lower), R2 (upper): the line of centres rises by R2 - R1 over the incline
distance s = 2 sqrt(R1 R2), so with c = s/(R1 + R2) and d = (R2 - R1)/(R1 + R2) the pair
carries N = m2 g sin(a)/c, the incline N2 = m2 g cos(a) - N d under the upper ball and
N1 = m1 g cos(a) + N d under the lower one, the wall (m1 + m2) g sin(a).
"""

import math

import numpy as np
from hypothesis import Phase, given, settings, strategies as st

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Plane, SpherePart, frictionless
from multifric.contact.bodycontact import add_body_contact

G = 9.81


@settings(max_examples=10, phases=[Phase.explicit, Phase.generate])
@given(R1=st.floats(0.03, 0.12), R2=st.floats(0.03, 0.12), m1=st.floats(0.1, 5.0),
       m2=st.floats(0.1, 5.0), a_deg=st.floats(5.0, 60.0))
def test_unequal_balls_against_a_wall_static_forces(R1, R2, m1, m2, a_deg):
    a = math.radians(a_deg)
    n = np.array([math.cos(a), math.sin(a), 0.0])
    down = np.array([-math.sin(a), math.cos(a), 0.0])
    s = 2 * math.sqrt(R1 * R2)
    c, d = s / (R1 + R2), (R2 - R1) / (R1 + R2)
    N = m2 * G * math.sin(a) / c
    N2 = m2 * G * math.cos(a) - N * d
    N1 = m1 * G * math.cos(a) + N * d
    sc = ContactScene()
    sc.default_law = frictionless()
    sc.planes.append(Plane.incline("incline", a))
    sc.add_plane("wall", point=tuple(0.5 * down), normal=tuple(-down))
    c_lo = 0.5 * down - R1 * down + R1 * n
    sc.add(CompositeBody([SpherePart(R1, mass=m1, name="s")], name="lo"), position=c_lo)
    sc.add(CompositeBody([SpherePart(R2, mass=m2, name="s")], name="up"),
           position=c_lo - s * down + (R2 - R1) * n)
    add_body_contact(sc, "lo", "up")
    res = mf.contact.simulate(sc, 0.05)
    assert res.status == "completed"
    W = (m1 + m2) * G
    tau = res.tau[-1]
    # round-off of the island's SVD solve and of the built positions: 1e-9 of the weights
    assert abs(res.bb_tau[-1, 0, 0] - N) <= 1e-9 * W
    assert abs(tau[res.k("lo/s@wall"), 0] - W * math.sin(a)) <= 1e-9 * W
    assert abs(tau[res.k("lo/s@incline"), 0] - N1) <= 1e-9 * W
    assert abs(tau[res.k("up/s@incline"), 0] - N2) <= 1e-9 * W
    assert np.abs(res.y[-1, :26] - res.y[0, :26]).max() <= 1e-12       # at rest
