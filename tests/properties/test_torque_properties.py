"""Properties of the rolling-resistance / spin / Contensou law (issue 11): random spheres.

A sphere on a plane with random mu_r, mu_d or r_c, random translational and angular
velocity: every couple stays within its bound (mu_r tau1, mu_d tau1, mu tau1 r_c),
friction does no positive work (E_diss never decreases) and E + E_diss is constant.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, RollingSpin, SpherePart

fl = st.floats
vec3 = st.tuples(fl(-2, 2), fl(-2, 2), fl(-2, 2)).map(np.array)


@settings(max_examples=8, deadline=None)
@given(mu_r=fl(0.0, 5e-3), spin=fl(0.0, 5e-3), contensou=st.booleans(), mu=fl(0.1, 0.8),
       v=vec3, w=st.tuples(fl(-20, 20), fl(-20, 20), fl(-20, 20)).map(np.array))
def test_couples_bounded_and_energy_balanced(mu_r, spin, contensou, mu, v, w):
    r, M = 0.05, 1.0
    I = 0.4 * M * r * r
    law = RollingSpin(mu, mu, mu_r=mu_r, **({"r_c": spin} if contensou else {"mu_d": spin}))
    sc = ContactScene()
    sc.add_plane("ground")
    sc.add(CompositeBody([SpherePart(r, name="ball")], mass=M, inertia=(I, I, I), name="s"),
           velocity=(0.0, v[1], v[2]), omega=w, resting_on="ground", law=law)
    res = mf.contact.simulate(sc, 0.5, rtol=1e-9, atol=1e-11)
    assert res.status == "completed"
    t1 = res.tau[:, 0, 0]
    T = res.torque[:, 0]
    n = np.array([1.0, 0.0, 0.0])
    Tn = T @ n
    Tr = np.linalg.norm(T - np.outer(Tn, n), axis=1)
    tol = 1e-9 * M * 9.81 * max(r, 1e-3)          # N m: solve round-off
    assert np.all(Tr <= mu_r * t1 + tol)
    bound_n = (mu * spin) if contensou else spin
    assert np.all(np.abs(Tn) <= bound_n * t1 + tol)
    # Contensou: (F_t, T_n / r_c) in the ball mu tau1
    if contensou and spin > 0:
        g = np.hypot(np.hypot(res.tau[:, 0, 1], res.tau[:, 0, 2]), Tn / spin)
        assert np.all(g <= mu * t1 * (1 + 1e-9) + 1e-9)
    assert np.all(np.diff(res.E_diss) >= -1e-12 * res.E[0])   # dissipates, never feeds
    assert res.energy_drift <= 1e-8                          # rtol 1e-9 over 0.5 s
