"""Hypothesis (issue 10, point 4): random frictional body-pair impacts, whole runs.

Body A - a sphere part whose mass centre is off its centre (so the pair's
compliance couples normal and tangential impulse), random mass, principal
inertias (triangle inequality), orientation, spin and approach velocity -
strikes body B.  With a plane, B rests on the ground (its plane contact takes
part in the same impulse problem, with its own friction); without one, both
fly free in zero gravity.  Random e_n (0 included), e_t (newton or superball law for the
pair), pair and plane friction.  Every impact of the run is checked:

* every contact's normal impulse >= 0 and its tangential impulse inside its
  cone ``|P_t| <= mu_s P_n`` (1e-9 relative + 1e-12 of the impulse scale M U:
  the Stronge slide integrates at rtol 1e-13, the mode search stops at 1e-8 m/s);
* no impact gains energy (``energy_lost >= -1e-12`` of the kinetic energy; and, for the
  impulse problem alone with e_n in [0, 1], the kinetic energy recomputed from the
  bodies' speeds);
* E + E_diss constant through the run (``energy_drift <= 1e-9``: event
  location at rtol 1e-10 over a few impacts and contact phases);
* without a plane: momentum of the pair conserved to 1e-12 (round-off of a
  linear impulse +P on A and -P on B).
"""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.bodycontact import add_body_contact
from multifric.contact.world import BODY_STATES
from multifric.rotation import quat_to_C

from prop_helpers import n_sim_examples, unit_quaternions

GAP = 0.004        # m, between A and B at the start
fl = lambda lo, hi: st.floats(lo, hi, allow_nan=False, allow_infinity=False)  # noqa: E731


@st.composite
def principal(draw, m, R):
    """Principal inertias (kg m^2) obeying |I1 - I2| < I3 < I1 + I2, about 0.4 m R^2."""
    i1, i2, f = draw(fl(0.3, 1.0)), draw(fl(0.3, 1.0)), draw(fl(0.1, 0.9))
    i3 = abs(i1 - i2) + f * (i1 + i2 - abs(i1 - i2))
    return np.array([i1, i2, i3]) * 0.4 * m * R * R


@st.composite
def pair_case(draw):
    plane = draw(st.booleans())
    Ra, Rb = draw(fl(0.03, 0.1)), draw(fl(0.03, 0.1))
    ma, mb = draw(fl(0.1, 5.0)), draw(fl(0.1, 5.0))
    Ia, Ib = draw(principal(ma, Ra)), draw(principal(mb, Rb))
    off = np.array([draw(fl(-1, 1)) for _ in range(3)])
    off *= draw(fl(0.0, 0.5)) * Ra / max(float(np.linalg.norm(off)), 1e-9)   # com offset
    qa = draw(unit_quaternions())
    d = np.array([draw(fl(0.3, 1.0)), draw(fl(-1, 1)), draw(fl(-1, 1))])
    d /= np.linalg.norm(d)                                                    # B -> A
    if plane:   # A starts clear of the ground: d_x >= (Ra - Rb + 2 mm) / (Ra + Rb + gap)
        dx = max(d[0], (Ra - Rb + 0.002) / (Ra + Rb + GAP))
        tang = d[1:] * math.sqrt(max(1.0 - dx * dx, 0.0)) / max(float(np.linalg.norm(d[1:])),
                                                                 1e-12)
        d = np.array([dx, *tang]) / math.hypot(dx, *tang)
    U = draw(fl(0.3, 3.0))
    vt = np.array([draw(fl(-1, 1)) for _ in range(3)])
    vt -= d * (d @ vt)
    # |vt| <= U: the centres pass within (Ra + Rb + gap)/sqrt(2) < Ra + Rb, A reaches B
    vt *= draw(fl(0.0, 1.0)) * U / max(float(np.linalg.norm(vt)), 1e-12)
    wa = np.array([draw(fl(-40, 40)) for _ in range(3)])
    # the centre circles the mass centre at |wa|^2 |off|: keep that below U^2 / (4 gap) so
    # it still closes the gap (U t - a t^2/2 reaches GAP)
    a_c = float(wa @ wa) * float(np.linalg.norm(off))
    if a_c > U * U / (4 * GAP):
        wa *= math.sqrt(U * U / (4 * GAP) / a_c)
    wb = np.array([draw(fl(-20, 20)) for _ in range(3)]) * (0.0 if plane else 1.0)
    vb = (np.zeros(3) if plane else np.array([draw(fl(-1, 1)) for _ in range(3)]))
    law = draw(st.sampled_from(["newton", "superball"]))
    # e_n in [0, 1]: e_n = 0 (and a Zeno-guarded slow approach) leaves the pair touching,
    # and the run goes on in persistent contact (stick, slip from rest, lift-off)
    e_n = draw(st.one_of(st.just(0.0), fl(0.0, 1.0)))
    e_t = draw(fl(-1.0, 1.0))
    mu, mu_p = draw(fl(0.0, 1.5)), draw(fl(0.0, 1.0))
    spec = f"newton:{e_n!r}" if law == "newton" else f"superball:{e_n!r},{e_t!r}"
    return dict(plane=plane, Ra=Ra, Rb=Rb, ma=ma, mb=mb, Ia=Ia, Ib=Ib, off=off, qa=qa, d=d,
                U=U, vt=vt, wa=wa, wb=wb, vb=vb, spec=spec, mu=mu, mu_p=mu_p)


def _scene(c):
    gap = GAP
    if c["plane"]:
        sc = ContactScene()
        sc.add_plane("ground")
        xb = np.array([c["Rb"], 0.0, 0.0])
    else:
        sc = ContactScene(gravity=(0.0, 0.0, 0.0))
        sc.add_plane("far", point=(-10.0, 0.0, 0.0))
        xb = np.zeros(3)
    lawp = Coulomb(c["mu_p"])
    sc.add(CompositeBody([SpherePart(c["Rb"], name="s")], mass=c["mb"], inertia=c["Ib"],
                         name="B"), position=xb, velocity=c["vb"], omega=c["wb"], law=lawp)
    # A: the sphere part at the design origin, the mass centre at ``off``
    ctr = xb + (c["Ra"] + c["Rb"] + gap) * c["d"]
    C = quat_to_C(c["qa"])
    # the sphere's centre moves at vb - U d + vt: the mass centre at that + omega x (C off)
    va = c["vb"] - c["U"] * c["d"] + c["vt"] + np.cross(C @ c["wa"], C @ c["off"])
    sc.add(CompositeBody([SpherePart(c["Ra"], name="s")], mass=c["ma"], inertia=c["Ia"],
                         com=c["off"], name="A"),
           position=ctr + C @ c["off"], orientation=c["qa"], velocity=va, omega=c["wa"],
           law=lawp)
    add_body_contact(sc, "A", "B", law=Coulomb(c["mu"]), impact=c["spec"])
    return sc


@settings(max_examples=n_sim_examples(), deadline=None)
@given(pair_case())
def test_random_frictional_pair_impacts_keep_the_cone_and_the_books(c):
    sc = _scene(c)
    mu = {p.name: p.law.mu_s for p in sc.pairs}
    mu[sc.body_pairs[0].name] = sc.body_pairs[0].law.mu_s
    res = mf.contact.simulate(sc, GAP / c["U"] + 0.01)
    if res.status == "painleve":
        # a pair left slipping whose A_nn = n . J W^-1 J^T (n - mu_k e) reaches 0 (light,
        # eccentric A, large mu): the Painleve paradox, no acceleration-level solution; a
        # frictionless pair cannot get there (A_nn = n . J W^-1 J^T n > 0)
        name = res.message.partition("at contact ")[2].partition(":")[0]
        laws = {p.name: p.law for p in sc.pairs} | {sc.body_pairs[0].name: sc.body_pairs[0].law}
        assert name in laws and laws[name].mu_k > 0 and "A_nn" in res.message, res.message
    else:
        assert res.status == "completed", res.message
    imps = res.events_of("impact")
    assert imps, "A must reach B"
    mom0 = c["ma"] * sc.initial_state()[BODY_STATES + 7:BODY_STATES + 10] + c["mb"] * c["vb"]
    scale_P = max(c["ma"], c["mb"]) * (c["U"] + float(np.linalg.norm(c["vt"])) + 1.0)
    T_scale = float(np.max(res.E + res.E_diss)) if c["plane"] else 0.0
    T_scale = max(T_scale, 0.5 * c["ma"] * c["U"] ** 2)
    for ev in imps:
        allp = ev.info.get("impulses", {ev.contact: ev.info["impulse"]})
        for name, P in allp.items():
            assert P[0] >= -1e-12 * scale_P, (name, P)
            assert math.hypot(P[1], P[2]) <= mu[name] * P[0] * (1 + 1e-9) + 1e-12 * scale_P, \
                (name, P, mu[name])
        assert ev.info["energy_lost"] >= -1e-12 * T_scale
    assert res.energy_drift <= 1e-9
    # losses only accumulate (1e-10: a closed pair's power -F . v_c includes tau1 times the
    # integration's ~1e-11 m/s residual normal speed)
    assert np.all(np.diff(res.E_diss) >= -1e-10 * T_scale)
    if not c["plane"]:
        mom = c["ma"] * res.body_state("A")[2][-1] + c["mb"] * res.body_state("B")[2][-1]
        assert np.max(np.abs(mom - mom0)) <= 1e-12 * max(float(np.abs(mom0).max()), scale_P)


@st.composite
def impulse_case(draw):
    c = draw(pair_case())
    c["e_n0"] = draw(fl(0.0, 1.0))          # any e_n here, inelastic included
    name = c["spec"].partition(":")[0]
    et = c["spec"].split(",")[1] if name == "superball" else None
    c["spec"] = f"newton:{c['e_n0']!r}" if et is None else f"superball:{c['e_n0']!r},{et}"
    return c


@settings(max_examples=4 * n_sim_examples(), deadline=None)
@given(impulse_case())
def test_random_island_impulses_never_gain_energy_and_stay_in_the_cones(c):
    # the impulse problem alone (impacts.pairs.island_impact) at the touching instant, e_n in
    # [0, 1]: kinetic energy recomputed from the bodies' speeds (not the law's bookkeeping)
    from multifric.contact.engine import _Model
    from multifric.contact.impacts.pairs import island_impact
    from multifric.contact.island import IslandKin
    from multifric.contact.system import Tolerances
    sc = _scene(c)
    y = sc.initial_state().astype(float)
    y[BODY_STATES:BODY_STATES + 3] -= GAP * c["d"]               # A touching B
    model = _Model(sc, Tolerances())
    nc = len(sc.pairs)
    keys = {nc} | ({0} if c["plane"] else set())                 # the pair (+ B's floor)
    ik = IslandKin(model, (0, 1), y, keys)
    assert abs(ik.rows[nc].gap) <= 1e-12
    laws = {k: (sc.body_pairs[0].impact if k == nc else mf.contact.impacts.make("inelastic"))
            for k in ik.rows}
    up, P, info = island_impact(model, ik, laws, 0.0)

    def T(u):
        return sum(0.5 * ik.bk[b].M * float(u[6 * i:6 * i + 3] @ u[6 * i:6 * i + 3])
                   + 0.5 * float(u[6 * i + 3:6 * i + 6] @ ik.bk[b].Iw @ u[6 * i + 3:6 * i + 6])
                   for b, i in ik.col.items())
    T0 = T(ik.u)
    assert T(up) <= T0 * (1 + 1e-12) + 1e-15                     # never gains (round-off)
    sP = max(c["ma"], c["mb"]) * (c["U"] + 1.0)
    for k, Pk in P.items():
        r = ik.rows[k]
        assert Pk[0] >= -1e-12 * sP
        assert math.hypot(Pk[1], Pk[2]) <= r.law.mu_s * Pk[0] * (1 + 1e-9) + 1e-12 * sP
        # nothing left approaching: the solver's passes stop once no contact approaches
        # faster than tol.v = 1e-8 m/s; 1e-7 is 10x that as margin for the round-off of
        # the recomputed r.n . (J u+) on random masses and offsets
        assert float(r.n @ (r.J @ up)) >= -1e-7
    # the speeds are those of the impulses: u+ = u- + W^-1 sum J^T B P
    du = sum((ik.Winv @ ik.rows[k].J.T @ ik.rows[k].B @ P[k] for k in P), np.zeros_like(ik.u))
    assert np.allclose(up, ik.u + du, rtol=0, atol=1e-12 * (np.abs(ik.u).max() + 1.0))
    if not c["plane"]:
        mom = c["ma"] * up[6:9] + c["mb"] * up[:3]               # body 0 is B, 1 is A
        mom0 = c["ma"] * ik.u[6:9] + c["mb"] * ik.u[:3]
        assert np.max(np.abs(mom - mom0)) <= 1e-12 * sP
