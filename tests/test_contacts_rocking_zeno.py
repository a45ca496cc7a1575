"""The single-body Zeno guard (``engine._rest_collapse_body``): a two-point rocking sequence
of one body on its plane contacts ends with both contacts closed at rest.

The case: Leine & Glocker's tippe top with Contensou friction (``tippe-top --set
r_c=5e-4``) lies on its side after inverting, ball and peg on the ground, both slipping.
Each inelastic impact of the ball lifted the peg faster than the ball arrived, the peg's
impact lifted the ball, and the approach speeds fell by only ~0.84 per cycle: without the
guard the run ends ``too many events`` at 3.332 s (10,000 events, 95,382 RHS, ~2-3 min,
with the Contensou impulses of IMPACT_CONTENSOU; 3.338 s and 135,090 RHS without them; the
slow test below runs it).
"""

import math
import pickle

import numpy as np
import pytest

from multifric.contact import engine as E
from multifric.contact import island as isl
from multifric.contact.scenes import build

T_END = 3.4     # s: past the rest event at 3.3214 s (the peg touches at 1.432 s)


@pytest.fixture(scope="module")
def tippe():
    sc = build("tippe-top", r_c=5e-4)
    return E.simulate(sc, T_END, rtol=1e-8, atol=1e-8)


def test_rocking_ends_at_rest_on_two_contacts(tippe):
    r = tippe
    assert r.status == "completed" and r.t_final == T_END
    rest = r.events_of("rest")
    assert len(rest) == 1
    ev = rest[0]
    assert ev.contact == "top/peg@ground"
    # it closes the peg that the ball's impact at the same instant lifted, slower than V_REST
    hits = [e for e in r.events if e.t == ev.t and e.kind in ("impact", "touch-down")]
    assert [e.contact for e in hits] == ["top/ball@ground"]
    assert hits[0].info["approach_speed"] < isl.V_REST
    assert 0.0 < ev.info["v_sep"] < isl.V_REST
    # the impulse may pull, by at most the peg's effective mass (the body's mass 6 g, with
    # the ball's row held: up to a few times that) times its speed
    assert abs(ev.info["impulse"]) <= 3 * 6e-3 * ev.info["v_sep"]
    # the ball's 6th impact after inverting (its 5th is 4.3 ms before)
    assert abs(ev.t - 3.3212614) < 1e-4
    # after it: no more impacts, both contacts closed to the end, pressing, in their cones
    assert not [e for e in r.events if e.t > ev.t and e.kind in ("impact", "touch-down")]
    after = r.t > ev.t + 1e-9
    kb, kp = r.k("top/ball@ground"), r.k("top/peg@ground")
    assert after.sum() > 10
    assert r.closed[after][:, [kb, kp]].all()
    tau = r.tau[after][:, [kb, kp]]
    assert (tau[..., 0] > 0).all()
    ft = np.hypot(tau[..., 1], tau[..., 2])
    # Contensou: (F_t, T_n / r_c) lies in the ball mu tau1, so |F_t| <= mu tau1 (1e-9 N
    # round-off of the force solve)
    assert (ft <= 0.3 * tau[..., 0] + 1e-9).all()
    # no gap opens or closes: within the engine's gap tolerance (1e-9 m)
    assert np.abs(r.gap[after][:, [kb, kp]]).max() < 1e-9
    # E + E_diss constant (the guard's energy went to E_diss): the run's drift
    assert r.energy_drift < 1e-8


def test_guard_takes_kinetic_energy_never_gives_it(tippe):
    # across the instant of the ball's impact and the peg's collapse (both at ev.t): E_diss
    # rises, E falls by the same amount (round-off of E ~ 1e-3 J), and the run's E_diss never
    # falls anywhere
    r = tippe
    ev = r.events_of("rest")[0]
    at = np.nonzero(r.t == ev.t)[0]
    assert at.size >= 2                               # the state before and after the instant
    i0, i1 = at[0], at[-1]
    E0, E1 = E.energy(r.scene, r.y[i0]), E.energy(r.scene, r.y[i1])
    d0, d1 = r.E_diss[i0], r.E_diss[i1]
    assert d1 > d0
    assert abs((E1 + d1) - (E0 + d0)) <= 1e-12
    assert np.min(np.diff(r.E_diss)) >= -1e-15


@pytest.mark.slow
def test_guard_against_the_resolved_rocking_sequence():
    """The guard's state against the rocking sequence resolved event by event (guard off)
    just before that run's event budget ends (10,000 events at 3.33203 s, ~5e-8 m/s
    approach speeds: its Zeno limit to that speed): the sequence's remaining ~11 ms of
    micro-impacts are replaced by one collapse at 3.3213 s."""
    sc = build("tippe-top", r_c=5e-4)
    t1 = 3.332
    on = E.simulate(sc, t1, rtol=1e-8, atol=1e-8)
    try:
        E.REST_COLLAPSE_BODY = False
        off = E.simulate(build("tippe-top", r_c=5e-4), t1, rtol=1e-8, atol=1e-8)
    finally:
        E.REST_COLLAPSE_BODY = True
    assert on.status == "completed" and off.status == "completed"
    assert len(off.events) > 9000 and len(on.events) < 60
    assert off.nfev > 3 * on.nfev                 # measured 70,527 vs 19,057 RHS
    ya, yb = on.y[-1], off.y[-1]
    # positions (m) and quaternion, velocities (m/s, rad/s)
    dpos = np.abs(ya[0:3] - yb[0:3]).max()
    dq = np.abs(ya[3:7] - yb[3:7]).max()
    dv = np.abs(ya[7:10] - yb[7:10]).max()
    dw = np.abs(ya[10:13] - yb[10:13]).max()
    print(f"guard vs resolved sequence at {t1} s: pos {dpos:.3g} m, q {dq:.3g}, v {dv:.3g} m/s, "
          f"w {dw:.3g} rad/s; RHS {on.nfev} vs {off.nfev}, events {len(on.events)} vs "
          f"{len(off.events)}")
    # measured 2.1e-6 m, 1.6e-4, 9.7e-5 m/s, 0.031 rad/s (of 76) (without the Contensou
    # impulses, at 3.33805 s: 1.8e-6 m, 2.2e-4, 2.7e-4 m/s, 0.019 rad/s, E_diss 1.2e-6 J of
    # 9e-3): the guard is off the sequence's limit by O(V_REST) = 1e-3 m/s in what it zeroes
    assert dpos < 1e-5 and dq < 1e-3 and dv < 1e-3 and dw < 0.1
    assert abs(on.E_diss[-1] - off.E_diss[-1]) < 1e-5
