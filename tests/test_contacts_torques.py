"""Rolling resistance, spin friction and Contensou friction on the contact engine (issue 11).

Closed forms (uniform sphere, radius r, mass M, I = 2/5 M r^2, on a horizontal plane):

* spinning in place about the vertical at omega0, spin couple bound mu_d M g (or
  mu r_c M g, Contensou): omega decreases at mu_d M g / I and stops (sticks) exactly at
  t = omega0 I / (mu_d M g); E_diss = I omega0^2 / 2;
* rolling at v0 with rolling resistance mu_r: friction sticks, v decreases at
  5 mu_r g / (7 r) and the sphere stops at t = 7 r v0 / (5 mu_r g);
* at rest on an incline alpha: held iff tan(alpha) <= mu_r / r, else it rolls down at
  (5/7) g (sin(alpha) - (mu_r / r) cos(alpha)).
"""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, Plane, RollingSpin, SpherePart
from multifric.errors import ParameterError

M, R, G = 1.0, 0.1, 9.81
I = 0.4 * M * R * R


def _sphere(law, v=(0.0, 0.0, 0.0), w=(0.0, 0.0, 0.0), plane=None):
    sc = ContactScene(g=G)
    if plane is None:
        sc.add_plane("ground")
    else:
        sc.planes.append(plane)
    b = CompositeBody([SpherePart(R, name="ball")], mass=M, inertia=(I, I, I), name="s")
    sc.add(b, velocity=v, omega=w, resting_on=sc.planes[0].name, law=law)
    return sc


@pytest.mark.parametrize("law", [RollingSpin(0.5, mu_d=2e-3), RollingSpin(0.5, r_c=4e-3),
                                 RollingSpin(0.7, 0.5, r_c=4e-3)],
                         ids=["mu_d", "contensou", "contensou-mu_s>mu_k"])
def test_spinning_sphere_decelerates_and_sticks_at_closed_form_time(law):
    w0 = 10.0
    mu_d = law.mu_d or law.mu_k * law.r_c          # the spin couple bound / tau1, m
    t_stop = w0 * I / (mu_d * M * G)               # 2.0387 s
    res = mf.contact.simulate(_sphere(law, w=(w0, 0.0, 0.0)), 3.0)
    assert res.status == "completed"
    stops = [e for e in res.events if e.kind in ("spin-stick", "stick") and e.t > 0]
    assert len(stops) == 1
    # event located by DOP853's root finder on a linear function: round-off only
    assert stops[0].t == pytest.approx(t_stop, abs=1e-12)
    w = res.body_state(0)[3][:, 0]
    before = res.t < t_stop - 1e-9
    # linear deceleration at mu_d M g / I (rtol 1e-10 of the integration)
    assert np.max(np.abs(w[before] - (w0 - mu_d * M * G / I * res.t[before]))) <= 1e-9 * w0
    # sticks: no creep after the stop.  The stick's least-energy impulse zeroes the spin to
    # round-off (exactly 0 on one machine, 1.9e-15 rad/s on an AMD EPYC with AVX2 kernels),
    # and sticking holds it there: constant after the event, and 1e-15 w0 at most
    after = w[res.t > stops[0].t]
    assert np.abs(w[res.t > t_stop]).max() <= 1e-15 * w0
    assert np.ptp(after) == 0.0
    # the couple sits at its bound while spinning
    k = 0
    Tn = res.torque[before, k, 0]
    assert np.allclose(Tn, -mu_d * res.tau[before, k, 0], rtol=1e-12)
    assert res.E_diss[-1] == pytest.approx(0.5 * I * w0 * w0, rel=1e-12)
    assert res.energy_drift <= 1e-12


def test_rolling_resistance_decelerates_a_rolling_sphere_and_stops_it():
    mu_r, v0 = 1e-3, 1.0
    t_stop = 7 * R * v0 / (5 * mu_r * G)           # 14.27 s
    res = mf.contact.simulate(_sphere(RollingSpin(0.5, mu_r=mu_r), v=(0, v0, 0),
                                      w=(0, 0, v0 / R)), 16.0)
    assert res.status == "completed"
    kinds = [(e.kind, e.t) for e in res.events]
    assert kinds[:2] == [("stick", 0.0), ("roll-slip", 0.0)]   # rolls without slipping
    assert kinds[2][0] == "roll-stick" and kinds[2][1] == pytest.approx(t_stop, abs=1e-10)
    v = res.body_state(0)[2][:, 1]
    before = res.t < t_stop
    a = 5 * mu_r * G / (7 * R)
    assert np.max(np.abs(v[before] - (v0 - a * res.t[before]))) <= 1e-9
    assert np.max(np.abs(v[res.t > t_stop])) <= 1e-14   # at rest after the stop
    # friction stays inside its cone (it sticks) and equals M dv/dt = -M a
    tt = res.tau[before, 0]
    assert np.allclose(np.hypot(tt[:, 1], tt[:, 2]), M * a, rtol=1e-9)
    assert np.all(res.phase[:, 0] == "stick")
    assert res.E_diss[-1] == pytest.approx(0.7 * M * v0 * v0, rel=1e-12)
    assert res.energy_drift <= 1e-12


@pytest.mark.parametrize("d_alpha", [-0.01, 0.01, 2.0])
def test_rolling_resistance_holds_a_sphere_on_an_incline_below_its_angle(d_alpha):
    mu_r = 2e-3
    alpha_c = math.degrees(math.atan(mu_r / R))   # 1.1458 deg
    a = math.radians(alpha_c + d_alpha)
    res = mf.contact.simulate(_sphere(RollingSpin(0.5, mu_r=mu_r),
                                      plane=Plane.incline("incline", a)), 1.0)
    assert res.status == "completed"
    down = np.array([-math.sin(a), math.cos(a), 0.0])
    v = float(res.body_state(0)[2][-1] @ down)
    acc = max(0.0, 5 / 7 * G * (math.sin(a) - mu_r / R * math.cos(a)))
    kind = [e.kind for e in res.events if e.kind.startswith("roll-")]
    assert kind == (["roll-stick"] if d_alpha < 0 else ["roll-slip"])
    assert v == pytest.approx(acc * 1.0, rel=1e-9, abs=1e-15)
    assert res.energy_drift <= 1e-12


@pytest.mark.parametrize("law", [Coulomb(0.5), RollingSpin(0.5)], ids=["coulomb", "off"])
def test_with_rolling_and_spin_friction_off_a_rolling_spinning_sphere_keeps_its_energy(law):
    v0 = 1.0
    res = mf.contact.simulate(_sphere(law, v=(0, v0, 0), w=(3.0, 0, v0 / R)), 2.0)
    assert res.status == "completed"
    assert abs(res.E_diss[-1]) <= 1e-15 * res.E[0]   # sticking friction does no work (round-off)
    assert res.energy_drift <= 1e-12              # rolling and spinning: no loss at all
    assert np.all(res.torque == 0.0)


@pytest.mark.parametrize("kw, name", [(dict(mu_r=-1e-3), "mu_r"), (dict(mu_d=float("nan")), "mu_d"),
                                      (dict(mu_d=1e-3, r_c=1e-3), "r_c")])
def test_rolling_spin_bad_input_is_one_line(kw, name):
    with pytest.raises(ParameterError) as ei:
        RollingSpin(0.5, **kw)
    assert name in str(ei.value) and "\n" not in str(ei.value)


@pytest.mark.parametrize("v0", [1e-6, 1e-4])
def test_a_slow_slip_starts_slipping_and_stops_at_the_closed_form_time(v0):
    # a ball started sliding at v0 (no spin) on the floor: slip, then roll at 5/7 v0 from
    # t = 2 v0 / (7 mu g).  A slip of 1e-6 m/s is far above the stick test's Tolerances.v
    # (1e-8 m/s) and must start as a slip (a mutation audit: a 1e3 x looser stick test at
    # the start went unnoticed; it would start this ball sticking, rolling at v0)
    from multifric.contact import Coulomb
    mu = 0.3
    res = mf.contact.simulate(_sphere(Coulomb(mu, mu), v=(0.0, v0, 0.0)), 1e-3)
    assert res.status == "completed"
    kinds = [(e.kind, e.t) for e in res.events]
    assert kinds[0] == ("slip", 0.0)
    t_cf = 2 * v0 / (7 * mu * G)
    st = [t for k, t in kinds if k == "stick"]
    # measured 2e-11 (v0 = 1e-6, the slip held along its direction below v_dir) and 5e-16
    assert len(st) == 1 and st[0] == pytest.approx(t_cf, rel=1e-9)
    v = res.body_state(0)[2][-1]
    assert v[1] == pytest.approx(5 / 7 * v0, rel=1e-12)
