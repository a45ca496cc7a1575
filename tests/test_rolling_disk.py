"""rolling-disk: steady circular rolling of a torus obeys relation (RD) of docs/rolling_disk.md."""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.errors import ParameterError
from multifric.scenes import rolling_disk_spin, rolling_disk_state


@pytest.mark.parametrize("alpha, Omega", [(70.0, 3.0), (40.0, 3.0)])
def test_steady_rolling_satisfies_the_relation(alpha, Omega):
    sc = mf.scenes.build("rolling-disk", alpha=alpha, Omega=Omega)
    res = mf.simulate(sc, t_end=10.0, rtol=1e-12, atol=1e-12)
    assert res.status == "completed" and res.t_final == 10.0
    out = res.outputs
    # the spin from (RD) keeps alpha, Omega and the spin constant: measured <= 2e-11,
    # asserted 1e-8 (the figure); integration error at rtol 1e-12 is ~1e-11
    assert out["alpha_max_rel_dev"] < 1e-8
    assert out["Omega_max_rel_dev"] < 1e-8
    assert out["spin_max_rel_dev"] < 1e-8
    # rolling does no work: energy constant (measured <= 4e-12)
    assert out["energy_max_rel_drift"] < 1e-9
    # not the small-angle regime: the disk really precesses with cos(alpha) far from 1
    a, Om, we = rolling_disk_state(res)
    assert abs(a[0] - math.radians(alpha)) < 1e-12 and abs(we[0]) > 10.0


def test_spin_off_the_relation_is_not_steady():
    # control: 1e-4 off (RD) the inclination wobbles by far more than 1e-8
    sc = mf.scenes.build("rolling-disk", alpha=70.0, Omega=3.0)
    pl = sc.placements[0]
    sc2 = mf.Scene(g=sc.g)
    w = np.array(pl.omega, float)
    w[0] *= 1.0 + 1e-4
    sc2.add(pl.body, law=pl.law, quaternion=pl.quaternion, omega=w)
    sc2.params = dict(sc.params)
    res = mf.simulate(sc2, t_end=2.0, rtol=1e-12, atol=1e-12)
    a, _, _ = rolling_disk_state(res)
    assert np.max(np.abs(a - math.radians(70.0))) / math.radians(70.0) > 1e-6


def test_relation_limits():
    # knife-edge coin spinning in place (V = 0 <=> omega_e = 0): Omega^2 sin(a) = 4 g / R
    R, M, g = 0.05, 0.1, 9.81
    Id, Ia = M * R**2 / 4, M * R**2 / 2
    for a in (0.3, 1.0):
        Om = math.sqrt(4 * g / (R * math.sin(a)))
        assert abs(rolling_disk_spin(a, Om, R, 0.0, M, Ia, Id, g)) < 1e-12 * Om
    # upright (alpha = 90 deg): no gravity moment, no precession term: spin free -> 0
    assert abs(rolling_disk_spin(math.pi / 2, 3.0, R, 0.005, M, Ia, Id, g)) < 1e-12


def test_flat_disk_refused():
    with pytest.raises(ParameterError) as ei:
        mf.scenes.build("rolling-disk", alpha=0.0)
    assert "alpha" in str(ei.value) and "\n" not in str(ei.value)


def test_disk_falling_flat_stops_with_a_clear_status():
    # a non-spinning coin released at 23 deg slides (continuous law) and falls flat: the
    # contact degenerates (a whole circle touches); the run stops and says so
    I = np.diag([1.25e-4, 6.25e-5, 6.25e-5])
    sc = mf.Scene()
    sc.add(mf.bodies.Torus(R=0.05, rho=0.005, mass=0.1, inertia=I),
           law=mf.laws.Continuous(mu_k=0.3, eps_v=1e-3),
           quaternion=(math.cos(0.2), 0.0, 0.0, math.sin(0.2)))
    res = mf.simulate(sc, t_end=2.0)
    assert res.status == "nan" and 0.1 < res.t_final < 2.0
    assert "lying flat" in res.message and "degenerate contact" in res.message
    a, _, _ = rolling_disk_state(res)
    assert np.degrees(a[-1]) < 1.0  # it did get (nearly) flat
