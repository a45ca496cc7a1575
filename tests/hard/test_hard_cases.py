"""Hard cases (issue 5, item 4), each asserting numbers against stated tolerances."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar

import multifric as mf
from multifric.bodies import Ellipsoid, Sphere
from multifric.laws import Rolling, TwoPhase
from multifric.laws.base import Phase
from multifric.scenes import build, sphere_closed_form

EPS = [1e-5, 1e-6, 1e-7, 1e-8, 1e-9]


def _rotated_scene(sc, psi):
    """The one-body scene ``sc`` with its initial state rotated by psi about the vertical n1."""
    pl = sc.placements[0]
    c, s = math.cos(psi), math.sin(psi)
    R = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    qR = np.array([math.cos(psi / 2), math.sin(psi / 2), 0.0, 0.0])
    aw, ax, ay, az = qR
    bw, bx, by, bz = pl.quaternion
    q = [aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
         aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw]
    out = mf.Scene(g=sc.g, name=sc.name)
    out.add(pl.body, pl.law, quaternion=q, omega=pl.omega, velocity=tuple(R @ pl.velocity),
            position=tuple(R[1:, 1:] @ pl.position))
    return out


# ---- eps_v down to 1e-9 ---------------------------------------------------------------
def test_eps_v_to_1e9_sphere_converges_to_closed_form():
    out, nfev = [], []
    for e in EPS:
        r = mf.simulate(build("sphere", eps_v=e), 1.0)
        assert r.status == "completed"
        out.append(r.outputs["slip_duration"])
        nfev.append(r.nfev)
    exact = sphere_closed_form(build("sphere").params).slip_duration
    err = [abs(o - exact) for o in out]
    # the slip-to-roll instant approaches the closed form ~linearly in eps_v
    # (err ~ eps_v / |dv/dt|; observed 1.2e-5, 1.5e-6, 1.7e-7, 3.2e-8, 3.6e-8 s): each
    # decade at least 5x closer down to 1e-7, then at the solver's floor: within 1e-7 s.
    for a, b in zip(err[:2], err[1:3]):
        assert b <= a / 5
    assert err[2] <= 3e-7
    assert max(err[3:]) <= 1e-7
    # cost does not explode: nfev(1e-9) within 2x of nfev(1e-5)
    assert nfev[-1] <= 2 * nfev[0]


def test_eps_v_to_1e9_sleeping_top_converges():
    out, nfev = [], []
    for e in EPS:
        r = mf.simulate(build("sleeping-top", eps_v=e), 2.0)
        assert r.status == "completed"
        out.append(r.outputs["delta_final_deg"])
        nfev.append(r.nfev)
    d = np.abs(np.diff(out))   # observed 0.21, 0.035, 0.0051, 0.00067 deg
    # successive eps_v change the output less and less: each change <= 1/3 of the previous
    assert np.all(d[1:] <= d[:-1] / 3)
    assert d[-1] <= 2e-3        # deg: converged to ~1e-3 deg
    assert nfev[-1] <= 2 * nfev[0]


# ---- mu_s just above / below the value needed to stick -------------------------------------
def _rattleback_peak_ratio(t_end=5.0):
    """max_t |F_t| / tau1 of the rolling rattleback, maximised on the dense output."""
    ref = mf.simulate(build("rattleback", law="rolling"), t_end, output_rate=1000.0)
    sysm = ref.system
    r = np.hypot(ref.tau[:, 0, 1], ref.tau[:, 0, 2]) / ref.tau[:, 0, 0]
    j = int(np.argmax(r))

    def neg(t):
        _, _, tau = sysm.evaluate(ref.sol(t), [Phase("stick")])
        return -math.hypot(tau[1], tau[2]) / tau[0]
    m = minimize_scalar(neg, bounds=(ref.t[max(j - 1, 0)], ref.t[min(j + 1, ref.t.size - 1)]),
                        method="bounded", options={"xatol": 1e-10})
    return -m.fun, m.x


@pytest.fixture(scope="module")
def peak():
    return _rattleback_peak_ratio()


def test_mu_just_above_stick_threshold_never_breaks_away(peak):
    r_star, t_star = peak
    assert 0.75 < r_star < 0.77           # the paper's rattleback: ~0.762 needed
    mu = r_star * (1 + 1e-3)
    res = mf.simulate(build("rattleback", mu_s=mu, mu_k=mu), 5.0)
    assert res.status == "completed"
    assert res.events == []               # no switch at all
    assert np.all(res.phase[:, 0] == "stick")
    assert res.max_cone_ratio <= 1.0


def test_mu_just_below_stick_threshold_breaks_away_without_chatter(peak):
    r_star, t_star = peak
    mu = r_star * (1 - 1e-3)
    res = mf.simulate(build("rattleback", mu_s=mu, mu_k=0.9 * mu), 5.0, check=False)
    assert res.status == "completed"
    kinds = [e.kind for e in res.events]
    assert kinds[0] == "breakaway"
    # the breakaway is before the peak of the required friction, within 0.05 s of it
    assert 0.0 < t_star - res.events[0].t < 0.05
    # bounded switching: a handful of phase changes in 5 s (observed 3), no chatter
    assert len(res.events) <= 10


def test_restick_outside_cone():
    I = np.array([[0.02615, 0, 0], [0, 0.02507, -0.00524], [0, -0.00524, 0.03196]])
    body = Ellipsoid(a=0.03, b=0.223957, c=0.241576, h=-0.0112938, mass=3.89501, inertia=I)
    q = np.array([0, 0.20757003, 0.26873775, 0.94058211])
    w = (0.0, 0.0, -7.16902687)
    mu = 0.43683251533755274 * (1 - 1e-3)   # just below this state's peak ratio 0.436833
    sc = mf.Scene()
    sc.add(body, TwoPhase(mu, 0.9 * mu, 1e-5), quaternion=q, omega=w)
    res = mf.simulate(sc, 0.1, rtol=1e-10, atol=1e-12, check=False)
    st = res.phase[:, 0] == "stick"
    ratio = np.hypot(res.tau[st, 0, 1], res.tau[st, 0, 2]) / res.tau[st, 0, 0]
    assert ratio.max() <= mu * (1 + 1e-6)    # observed 0.9947 mu
    assert res.max_cone_ratio <= 1 + 1e-6    # refined peak between samples, same
    # bounded chatter (issue 15): the Fig. 4 law alternates breakaway <-> stick at
    # t = 0.05244 s (the required force grazes mu_s tau1); before the bound it logged 48
    # events, 35 at that instant.  Now at most CHATTER_MAX switches within CHATTER_WINDOW
    # s, then the contact dwells slipping; this run: 7 switches + 1 refused re-stick at
    # 0.05244 s, a re-stick 20 us later -- 9 events.
    from multifric.integrator import CHATTER_MAX, CHATTER_WINDOW
    sw = np.array([e.t for e in res.events if e.from_phase != e.to_phase])
    per_window = np.searchsorted(sw, sw + CHATTER_WINDOW) - np.arange(sw.size)
    assert per_window.max() <= CHATTER_MAX
    assert res.n_events <= 2 * CHATTER_MAX     # one chatter cluster plus its resolution
    assert len(res.chatter_dwells) == 1


# ---- sleeping top through q2 = +-90 deg ------------------------------------------------
def test_sleeping_top_at_q2_90_no_blowup_and_frame_independent():
    sc = build("sleeping-top", q2=90.0)   # starts exactly at the 1-2-3 singularity
    r1 = mf.simulate(sc, 2.0)
    r2 = mf.simulate(_rotated_scene(sc, math.radians(37.0)), 2.0)
    for r in (r1, r2):
        assert r.status == "completed"
        assert np.all(np.isfinite(r.y)) and np.all(np.isfinite(r.q123_deg))
        assert r.energy_drift < 1e-7      # E + E_diss constant (observed 2e-9)
    assert abs(r1.q2_deg[0] - 90.0) <= 1e-6
    # same motion in the rotated frame: scalar outputs within 1e-6 relative / 1e-5 deg
    assert [e.kind for e in r1.events] == [e.kind for e in r2.events]
    assert np.max(np.abs(r1.delta_deg - r2.delta_deg)) <= 1e-5
    E = abs(r1.energy[0])
    assert np.max(np.abs(r1.energy - r2.energy)) <= 1e-6 * E
    assert np.max(np.abs(r1.E_diss - r2.E_diss)) <= 1e-6 * E
    assert np.max(np.abs(r1.u[:, 0, :3] - r2.u[:, 0, :3])) <= 1e-6 * 44.0


# ---- long horizon ---------------------------------------------------------------------
def _long_rattleback(t_end):
    res = mf.simulate(build("rattleback", law="rolling"), t_end, rtol=1e-12, atol=1e-12)
    assert res.status == "completed"
    assert res.energy_drift < 1e-6                       # issue: relative drift < 1e-6
    qn = np.linalg.norm(res.y[:, 0:4], axis=1)
    assert np.max(np.abs(qn - 1.0)) <= 1e-12             # raw state, not re-normalised
    return res


def test_rattleback_rolling_long_horizon_short_variant():
    _long_rattleback(15.0)


@pytest.mark.slow
def test_rattleback_rolling_60s():
    _long_rattleback(60.0)


@pytest.mark.xfail(strict=True, reason="core: at the default rtol = atol = 1e-9 the raw "
                   "quaternion norm drifts ~1e-10 from 1 (gain-stabilised, not projected)")
def test_quaternion_norm_at_default_tolerances():
    res = mf.simulate(build("rattleback", law="rolling"), 15.0)
    assert np.max(np.abs(np.linalg.norm(res.y[:, 0:4], axis=1) - 1.0)) <= 1e-12


# ---- mirror symmetry ------------------------------------------------------------------
def test_rattleback_mirror_symmetry():
    # Reflect body and ground across their 1-2 planes (b3 -> -b3, n3 -> -n3): I23 -> -I23,
    # the 1-2-3 angles map (q1, q2, q3) -> (-q1, -q2, q3), the angular velocity (axial)
    # (u1, u2, u3) -> (-u1, -u2, u3).
    a = mf.simulate(build("rattleback", law="rolling"), 5.0)
    b = mf.simulate(build("rattleback", law="rolling", I23=-2e-5, q1=0.0, q2=-0.5, q3=-0.5,
                          u1=-5.0), 5.0)
    assert a.status == b.status == "completed"
    # rtol 1e-9 runs of mirrored (not bitwise identical) problems: 1e-6 deg
    assert np.max(np.abs(b.q1_deg + a.q1_deg)) <= 1e-6
    assert np.max(np.abs(b.q2_deg + a.q2_deg)) <= 1e-6
    assert np.max(np.abs(b.q3_deg - a.q3_deg)) <= 1e-6
    assert np.max(np.abs(b.u[:, 0, :2] + a.u[:, 0, :2])) <= 1e-7
    assert abs(a.outputs["spin_reversal_t"] - b.outputs["spin_reversal_t"]) <= 1e-6


# ---- sphere spinning about the vertical --------------------------------------------------
def test_sphere_spinning_about_vertical_stays_put():
    sc = mf.Scene()
    sc.add(Sphere(radius=1.0, mass=1.0), Rolling(), omega=(20.0, 0.0, 0.0))  # b1 = n1 up
    res = mf.simulate(sc, 5.0)
    assert res.status == "completed"
    assert np.max(np.abs(res.x_cm[:, 0])) <= 1e-12            # m
    assert np.max(np.abs(res.u[:, 0, 3:])) <= 1e-12           # m/s
    assert np.max(np.abs(res.u[:, 0, 0] - 20.0)) <= 1e-10     # spin kept (rad/s)
    assert np.max(np.abs(res.tau[:, 0, 0] - 9.81)) <= 1e-9    # N: tau1 = M g
    assert np.max(np.hypot(res.tau[:, 0, 1], res.tau[:, 0, 2])) <= 1e-9


# ---- off-centre sphere that hops ------------------------------------------------------
R_, E_, M_, I_, G_ = 0.1, 0.05, 1.0, 2e-3, 9.81


def _hop_hand_calculation(omega0):
    """Planar eccentric wheel rolling without slip, theta = angle of the mass centre from
    the top (theta = pi: at the bottom).  Energy gives theta-dot(theta); Lagrange gives
    theta-ddot; N = M (g + y''), y = r + e cos(theta).  Lift-off at N = 0; its time is
    the quadrature of d(theta) / theta-dot."""
    Ic = lambda th: I_ + M_ * (R_**2 + E_**2 + 2 * R_ * E_ * math.cos(th))  # noqa: E731
    En = 0.5 * Ic(math.pi) * omega0**2 + M_ * G_ * E_ * math.cos(math.pi)
    wd = lambda th: math.sqrt(2 * (En - M_ * G_ * E_ * math.cos(th)) / Ic(th))  # noqa: E731

    def N(th):
        w = wd(th)
        acc = (M_ * G_ * E_ * math.sin(th) + M_ * R_ * E_ * math.sin(th) * w * w) / Ic(th)
        return M_ * (G_ - E_ * (math.sin(th) * acc + math.cos(th) * w * w))
    # the mass centre rises from the bottom (pi) towards the top (2 pi)
    ths = np.linspace(math.pi, 2 * math.pi, 2001)
    vals = [N(t) for t in ths]
    k = next(i for i, v in enumerate(vals) if v < 0)
    th_lift = brentq(N, ths[k - 1], ths[k], xtol=1e-14)
    t_lift = quad(lambda th: 1.0 / wd(th), math.pi, th_lift, epsabs=1e-13, epsrel=1e-13)[0]
    return t_lift, th_lift


def test_off_centre_sphere_hops_when_hand_calculation_says():
    omega0 = 45.0
    t_hand, th_lift = _hop_hand_calculation(omega0)
    sc = mf.Scene()
    sc.add(Sphere(radius=R_, h=-E_, mass=M_, inertia=np.eye(3) * I_), Rolling(),
           q123_deg=(0.0, 0.0, 180.0), omega=(0.0, 0.0, omega0))
    res = mf.simulate(sc, 1.0)
    assert res.status == "contact lost"
    ev = res.events[-1]
    assert ev.kind == "contact_lost"
    # located to event_tol 1e-12 s on an rtol 1e-9 trajectory: 1e-7 s covers both
    assert abs(ev.t - t_hand) <= 1e-7
    assert abs(res.t_final - ev.t) <= 1e-9    # and the run ends there
    # orientation at lift-off agrees with the hand calculation (1e-5 rad)
    q3 = math.radians(res.q3_deg[-1]) % (2 * math.pi)
    assert abs(q3 - th_lift) <= 1e-5


def test_off_centre_sphere_below_hop_speed_keeps_contact():
    # omega0 = 30 rad/s: the hand calculation's N stays > 0 over a full turn
    sc = mf.Scene()
    sc.add(Sphere(radius=R_, h=-E_, mass=M_, inertia=np.eye(3) * I_), Rolling(),
           q123_deg=(0.0, 0.0, 180.0), omega=(0.0, 0.0, 30.0))
    res = mf.simulate(sc, 0.5)
    assert res.status == "completed"
    assert res.tau[:, 0, 0].min() > 0.0
    assert res.energy_drift < 1e-8
