"""Hypothesis properties of the contact engine with several contacts (issue 9).

For random stools (1-8 feet, so some topple, lift feet and land them again),
random inclines, coefficients and initial speeds, and for several spheres
dropped onto an incline (impacts, independent islands):

* each closed contact's force lies in its cone (sticking: |tau_t| <= mu_s tau1;
  slipping: |tau_t| = mu_k tau1), and tau1 >= 0 (no contact pulls);
* no open contact penetrates its plane;
* E + E_diss stays constant (impacts' losses counted).

A small example budget (6 each, no shrinking: a run takes ~0.2-8 s).
"""

import math

import numpy as np
from hypothesis import Phase, given, settings, strategies as st

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, Plane, SpherePart
from multifric.contact.scenes import stool

FORCE_TOL = 1e-7    # relative to the body's weight: tau1 events are located to ~1e-12
GAP_TOL = 1e-9      # m: open contacts' gap at event location / integration error


def _check(res, weights):
    sc = res.scene
    assert res.status in ("completed", "painleve", "no consistent mode", "too many events"), \
        res.message
    for k, pair in enumerate(sc.pairs):
        W = weights[pair.body]
        closed = res.closed[:, k]
        tau = res.tau[:, k]
        ft = np.hypot(tau[:, 1], tau[:, 2])
        assert np.all(tau[closed, 0] >= -FORCE_TOL * W), pair.name
        stick = res.phase[:, k] == "stick"
        slip = res.phase[:, k] == "slip"
        law = pair.law
        if math.isfinite(law.mu_s):
            assert np.all(ft[stick] <= law.mu_s * tau[stick, 0] + FORCE_TOL * W), pair.name
        np.testing.assert_allclose(ft[slip], law.mu_k * np.maximum(tau[slip, 0], 0.0),
                                   atol=FORCE_TOL * W)
        assert np.all(res.gap[~closed, k] >= -GAP_TOL), pair.name
    assert res.energy_drift <= 1e-8


@settings(max_examples=6, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(nfeet=st.integers(1, 8), alpha=st.floats(0.0, 35.0), mu=st.floats(0.05, 1.0),
       ratio=st.floats(0.5, 1.0), spin=st.floats(-3.0, 3.0), push=st.floats(0.0, 1.0),
       phi=st.floats(0.0, 90.0))
def test_stool_contacts_stay_admissible(nfeet, alpha, mu, ratio, spin, push, phi):
    p = {k: v.default for k, v in stool.params().items()}
    p.update(nfeet=nfeet, alpha=alpha, mu_s=mu, mu_k=mu * ratio, phi=phi)
    sc = mf.contact.scenes.build("stool", **{k: p[k] for k in
                                             ("nfeet", "alpha", "mu_s", "mu_k", "phi")})
    sc._init[0][7:10] += np.array([0.0, push, 0.3 * push])      # m/s
    sc._init[0][10:13] += np.array([spin, 0.5 * spin, 0.0])     # rad/s
    # a push adds an approach/separation speed at the feet: the first event resolves it
    res = mf.contact.simulate(sc, 0.25)
    _check(res, [b.mass * 9.81 for b in sc.bodies])


@settings(max_examples=6, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(n=st.integers(2, 4), alpha=st.floats(0.0, 40.0), mu=st.floats(0.05, 0.8),
       drop=st.floats(0.0, 0.05), spin=st.floats(-20.0, 20.0), side=st.floats(-1.0, 1.0))
def test_dropped_spheres_contacts_stay_admissible(n, alpha, mu, drop, spin, side):
    sc = ContactScene()
    sc.planes.append(Plane.incline("incline", math.radians(alpha)))
    sc.add_plane("wall", (0.0, -0.5, 0.0), (0.0, 1.0, 0.0))
    nrm = sc.planes[0].normal
    for i in range(n):
        r = 0.05 + 0.02 * i
        b = CompositeBody([SpherePart(r, (0.01 * i, 0, 0), name="ball")], mass=1.0 + i,
                          inertia=(0.4 * (1 + i) * r * r,) * 3, name=f"s{i}")
        pos = np.array([0.0, 0.3 * i, 0.4 * i]) + (r + drop * (i + 1)) * nrm
        sc.add(b, position=pos, resting_on=None if drop else "incline",
               velocity=(0.0, side, 0.2 * side), omega=(0.0, 0.0, spin), law=Coulomb(mu, 0.8 * mu))
    res = mf.contact.simulate(sc, 0.3)
    _check(res, [b.mass * 9.81 for b in sc.bodies])
    if drop > 1e-3 and res.status == "completed":
        assert len(res.events_of("impact")) >= 1
