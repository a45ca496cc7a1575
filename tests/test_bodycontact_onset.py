"""Persistent body-pair contact right after an inelastic frictional impact (issue 10).

After an e_n = 0 impact with friction the pair touches with zero relative contact
velocity.  A spinning body whose mass centre is off its sphere's centre turns its
contact point: with the pair open the gap accelerates shut, and with it sticking the
normal force pulls (``tau1 < 0``).  The consistent Coulomb mode is a slip from rest
whose direction is that of the relative tangential acceleration (or another mode the
active-set search does not reach directly).  The search used to cycle (stick -> open ->
stick, or a fixed-point slip direction wandering off) and stop the run with "no
consistent mode".  Three scenes the whole-run Hypothesis property found with e_n = 0
(tests/properties/test_pair_impact_properties.py, its ``_scene``): two balls in free
flight (zero gravity), and a ball striking a ball resting on a frictional floor.

Checks (Coulomb's conditions and invariants, recomputed from the recorded states, not
the engine's bookkeeping):

* the run completes; every pair sample has ``tau1 >= 0``; sticking inside the cone;
  slipping with ``|F_t| = mu tau1`` and ``F_t`` opposite to the relative slip velocity of
  the contact points (from the bodies' speeds and the contact geometry);
* free flight: linear momentum and angular momentum about the origin conserved (no
  external force or torque), E + E_diss constant.
"""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.bodycontact import add_body_contact, bb_kin
from multifric.contact.geometry import tangent_basis
from multifric.rotation import quat_to_C

GAP = 0.004   # m, between the balls at the start

# (on a floor?, Ra, Rb, ma, mb, Ia, Ib, mass-centre offset of A (body frame), qa,
#  d (B -> A), U, vt, wa (body), wb (body), vb, impact spec, mu pair, mu floor)
CASES = {
    "free-flight-offset-com": (
        False, 0.08848570785961235, 0.03313715910953697, 0.18725315224188083, 3.38536981048714,
        (0.00019548531252528, 0.0004812152737566, 0.00043605939423914),
        (0.00049565033008965, 0.00122011472985107, 0.00110562261635572),
        (0.0, 6.4206924322973528e-03, 0.0),
        (0.1697666139074874, -0.0997683499590657, -0.9604796858200317, 0.1967342020999008),
        (0.30830860861374676, 0.23668394586528177, -0.9213720809880751), 0.3,
        (0.077065337240265, 0.1853909335514518, 0.07341112887311002),
        (-0.828424640068917, 22.84035648060184, -0.99999),
        (-7.600587599386513, -13.542093478260444, 6.785662359235602),
        (-1.3709007479385149e-01, 0.0, -4.0574138292406026e-01),
        "superball:0.0,0.9015877987522201", 1.377491181169722, 0.04453819553627115),
    "floor-slip-direction": (
        True, 0.05646308590320612, 0.050643837043792314, 0.3333333333333333, 0.7396185171938026,
        (0.00036865215752347, 0.00042507734262838, 0.00025995084108202),
        (0.00065806651901943, 0.00075878890566286, 0.00046402805901422),
        (0.0, 0.0, 0.0),
        (0.40466830672968, 0.8658500356063664, 0.2885398727345141, -0.05737612056716723),
        (0.36293367630820667, -0.8818761673248464, -0.30095443526528937), 0.9999999999999999,
        (0.40792289800488146, -0.06540656790163094, 0.6835900267122577),
        (12.652721038021227, 10.880137350701695, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
        "newton:0.0", 0.8513755062137098, 1.0),
    "floor-heavy-on-light": (
        True, 0.08665353840251241, 0.0831841368801492, 2.737181920740346, 0.1,
        (0.00692363864627736, 0.00411060987444625, 0.00428300803145706),
        (0.00023309832745784, 0.00013839201256991, 0.0001441961459323),
        (0.0, 0.0, 0.0),
        (0.7131180474905774, 0.6551055380710789, -0.2366170460596503, -0.07944657227240348),
        (0.7292055202179646, 0.6754457383282174, -0.10969213216040995), 0.3,
        (0.00513221064914576, -0.00539831803487492, 0.00087668480489795),
        (14.251030757940917, 0.5, -39.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
        "superball:0.0,1.5441419420010648e-23", 1.27621136339223, 0.7488054376392143),
}


def _scene(plane, Ra, Rb, ma, mb, Ia, Ib, off, qa, d, U, vt, wa, wb, vb, spec, mu, mu_p):
    """The property's scene: A's sphere reaches B at -U d + vt (B's frame), A spinning."""
    off, qa, d, vt, wa, vb = map(lambda a: np.asarray(a, float), (off, qa, d, vt, wa, vb))
    qa = qa / np.linalg.norm(qa)
    d = d / np.linalg.norm(d)
    if not plane:
        sc = ContactScene(gravity=(0.0, 0.0, 0.0))
        sc.add_plane("far", point=(-10.0, 0.0, 0.0))      # never touched
        xb = np.zeros(3)
    else:
        sc = ContactScene()
        sc.add_plane("ground")
        xb = np.array([Rb, 0.0, 0.0])
    sc.add(CompositeBody([SpherePart(Rb, name="s")], mass=mb, inertia=np.array(Ib), name="B"),
           position=xb, velocity=vb, omega=wb, law=Coulomb(mu_p))
    C = quat_to_C(qa)
    ctr = xb + (Ra + Rb + GAP) * d
    va = vb - U * d + vt + np.cross(C @ wa, C @ off)
    sc.add(CompositeBody([SpherePart(Ra, name="s")], mass=ma, inertia=np.array(Ia), com=off,
                         name="A"),
           position=ctr + C @ off, orientation=qa, velocity=va, omega=wa, law=Coulomb(mu_p))
    add_body_contact(sc, "A", "B", law=Coulomb(mu), impact=spec)
    return sc


def _momenta(res, sc):
    """Linear momentum (N, 3) and angular momentum about the origin (N, 3) of both bodies."""
    Pm, Lm = 0.0, 0.0
    for b in sc.bodies:
        x, q, v, wB = res.body_state(b.name)
        Pm = Pm + b.mass * v
        C = np.array([quat_to_C(qi) for qi in q])
        Iw = np.einsum("nij,jk,nlk->nil", C, b.inertia, C)
        w = np.einsum("nij,nj->ni", C, wB)
        Lm = Lm + b.mass * np.cross(x, v) + np.einsum("nij,nj->ni", Iw, w)
    return Pm, Lm


@pytest.mark.parametrize("name", sorted(CASES))
def test_pair_closes_after_an_inelastic_frictional_impact_in_a_consistent_mode(name):
    c = CASES[name]
    sc = _scene(*c)
    mu = c[16]
    res = mf.contact.simulate(sc, GAP / c[10] + 0.01)
    assert res.status == "completed", res.message
    pair = sc.body_pairs[0]
    imp = res.events_of("impact", pair.name)
    assert imp and imp[0].info["impulse"][0] > 0
    t_imp = imp[0].t
    # the pair closes at the impact (the inelastic impact leaves it touching) and slips
    assert any(e.t == t_imp and e.kind == "slip" for e in res.events_of("slip", pair.name))
    tau, phase = res.bb_tau[:, 0], res.bb_phase[:, 0]
    scale = max(c[3], c[4]) * 10.0          # N: the forces here are 0.05-1 N
    n_slip = 0
    for i in np.nonzero(phase != "open")[0]:
        t = tau[i]
        assert t[0] >= -1e-9 * scale        # tau1 >= 0 (the search's tol.force)
        if phase[i] == "stick":
            assert math.hypot(t[1], t[2]) <= mu * t[0] + 1e-9 * scale
            continue
        # slipping: |F_t| = mu tau1 opposite to the contact points' relative slip velocity
        y = res.y[i]
        gap, n, ra, rb = bb_kin(sc, pair, y)
        assert abs(gap) <= 1e-9             # closed: the gap stays at 0 (integration tol)
        vel = []
        for b, r in ((pair.a, ra), (pair.b, rb)):
            _, q, v, wB = (a[i] for a in res.body_state(b))
            vel.append(v + np.cross(quat_to_C(q) @ wB, r))
        vc = vel[0] - vel[1]
        vt = vc - n * (n @ vc)
        t1, t2 = tangent_basis(n)
        Ft = t[1] * t1 + t[2] * t2
        # 1e-9 relative (measured 8e-16): the held slip direction is projected on the
        # tangent plane of the turning normal (before, |F_t| fell short by 1e-6)
        assert abs(np.linalg.norm(Ft) - mu * t[0]) <= 1e-9 * mu * t[0] + 1e-12 * scale
        sp = float(np.linalg.norm(vt))
        if sp > 1e-4:
            cosang = -(Ft @ vt) / (np.linalg.norm(Ft) * sp)
            # the engine's friction direction (system.slip_axis) is within (v_dir/|v_t|)^2
            # rad of v_t (v_dir = 1e-6 m/s; v_dir/|v_t| before 2026-12-17, the bound kept);
            # a wrong onset direction turns F_t away from -v_t by O(1) (measured 7e-7 at most)
            assert 1.0 - cosang <= 0.5 * (1e-6 / sp) ** 2 + 1e-9, (i, cosang, sp)
            n_slip += 1
    assert n_slip >= 3                      # the slip was really sampled
    assert res.energy_drift <= 1e-9
    if c[0]:
        return
    Pm, Lm = _momenta(res, sc)
    # free flight: no external force or torque; round-off of the impulses and the
    # integration (rtol 1e-10) of the closed pair's internal forces
    Ps = max(c[3], c[4]) * (c[10] + 1.0)
    assert np.max(np.abs(Pm - Pm[0])) <= 1e-12 * Ps
    Ls = Ps * (c[1] + c[2] + GAP)
    assert np.max(np.abs(Lm - Lm[0])) <= 1e-9 * Ls


def test_slow_rebound_retouches_once_and_closes():
    # an almost frictionless pair (mu 5e-324), e_n = 0.0286: A on top of B (B on the
    # floor) rebounds at ~3e-4 m/s after its second impact; gravity brings it back 84 us
    # later.  The touch event used to re-fire at the rebound instant (its root search
    # landed on the segment start, gap 0 to round-off): "too many events".
    e_n = 0.02857946112305943
    c = (True, 0.0375, 0.05300058101651994, 0.4, 4.785516286727131,
         (7.490890610897879e-05, 9.006617230827044e-05, 1.310828134915193e-04),
         (0.00179019767226488, 0.00215243100441894, 0.0031326601838913),
         (0.0, 4.338855971228667e-04, 4.338855971228667e-04),
         (-0.7280453422163494, 0.6483267430702717, -0.1931743487469803, 0.11093279444399118),
         (0.8650687450782608, 0.0, -0.5016533327794435), 0.3,
         (-0.01504153312723151, 0.07570479319371463, -0.02593815158036255),
         (-31.859419785529575, -5.9604644775390625e-08, -32.206826063383161), (0.0, 0.0, 0.0),
         (0.0, 0.0, 0.0), f"newton:{e_n!r}", 5e-324, 1.62149002646157e-78)
    sc = _scene(*c)
    res = mf.contact.simulate(sc, GAP / c[10] + 0.01)
    assert res.status == "completed", res.message
    imps = res.events_of("impact", sc.body_pairs[0].name)
    assert len(imps) == 3
    v = [e.info["approach_speed"] for e in imps]
    # the third approach is the second rebound e_n v2 (a parabola of 84 us: the gap's
    # acceleration turns with A's 45 rad/s spin by ~4e-3 rad; measured 1.7e-4 relative)
    assert v[2] == pytest.approx(e_n * v[1], rel=1e-3)
    # below V_REST = 1e-3 m/s: inelastic, and the pair closes
    assert v[2] < 1e-3
    assert any(e.kind == "touch-down" and e.t == imps[2].t
               for e in res.events_of("touch-down", sc.body_pairs[0].name))
    assert res.energy_drift <= 1e-9
