"""eulers-disk and the contact engine's TorusPart (issue 11); see docs/eulers_disk.md."""

import math

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, TorusPart
from multifric.contact import scenes as cs
from multifric.contact.geometry import _torus_support
from multifric.contact.scenes import eulers_disk as ed
from multifric.errors import ParameterError
from multifric.scenes import rolling_disk_spin


def test_in_place_state_satisfies_the_general_steady_motion_relation():
    p = cs.build("eulers-disk").params
    for a_deg in (10.0, 20.0, 60.0):
        a = math.radians(a_deg)
        Omega, we = ed.in_place(p, a)
        # rolling_disk_spin solves the general relation (RD) for the spin at this Omega
        we2 = rolling_disk_spin(a, Omega, p["R"], p["rho"], p["M"], p["I11"], p["I22"], p["g"])
        assert we == pytest.approx(we2, rel=1e-12)


def test_torus_support_map_lies_on_the_surface_and_its_derivative_matches_fd():
    f = TorusPart(0.05, 0.01, axis=(0.3, 0.4, 0.8)).features()[0]
    a = f.R[:, 0]
    rng = np.random.default_rng(1)
    for _ in range(20):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        p, D = _torus_support(f, n)
        # on the surface: distance from the centre circle = rho
        z = float(p @ a)
        rr = math.hypot(*(p - z * a)[:2], (p - z * a)[2])
        assert math.hypot(rr - 0.05, z) == pytest.approx(0.01, abs=1e-14)
        # lowest point: no surface point further along -n (sampled densely)
        th, ph = np.meshgrid(np.linspace(0, 2 * np.pi, 181), np.linspace(0, 2 * np.pi, 181))
        e1, e2 = f.R[:, 1], f.R[:, 2]
        pts = ((0.05 + 0.01 * np.cos(ph))[..., None] * (np.cos(th)[..., None] * e1
               + np.sin(th)[..., None] * e2) + (0.01 * np.sin(ph))[..., None] * a)
        assert float(p @ n) <= float(np.min(pts @ n)) + 1e-12
        h = 1e-6
        Dfd = np.column_stack([(_torus_support(f, n + h * e)[0] - _torus_support(f, n - h * e)[0])
                               / (2 * h) for e in np.eye(3)])
        assert np.allclose(D, Dfd, atol=1e-8)      # central difference, error ~h^2 / |Pn|^3


def test_torus_bad_input_is_one_line():
    for R, rho in ((0.01, 0.01), (0.01, 0.02), (0.01, -1e-3)):
        with pytest.raises(ParameterError) as ei:
            TorusPart(R, rho)
        assert "rho" in str(ei.value) and "\n" not in str(ei.value)
    with pytest.raises(ParameterError):
        cs.build("eulers-disk", alpha0=0.2, alpha_stop=0.5)


def test_without_dissipation_spinning_in_place_stays_steady_on_the_contact_engine():
    sc = cs.build("eulers-disk", mu_r=0.0, alpha0=30.0)
    res = mf.contact.simulate(sc, 0.5, rtol=1e-10, atol=1e-12)
    assert res.status == "completed"
    al, Om = ed.state(res)
    Omega0, _ = ed.in_place(sc.params, math.radians(30.0))
    # steady: alpha and Omega constant (integration error at rtol 1e-10 over ~4 turns;
    # measured 2.4e-12 rad, 7e-12 relative, centre speed 1.5e-11 m/s)
    assert np.max(np.abs(al - math.radians(30.0))) <= 1e-10
    assert np.max(np.abs(Om / Omega0 - 1.0)) <= 1e-10
    assert res.energy_drift <= 1e-11
    assert np.max(np.abs(res.body_state(0)[2])) <= 1e-10     # the centre stays at rest


def test_rolling_resistance_settles_the_disk_faster_and_faster():
    # a short piece at mu_r = 1e-3: alpha falls, Omega rises, E + E_diss constant
    sc = cs.build("eulers-disk")
    res = mf.contact.simulate(sc, 0.6, rtol=1e-8, atol=1e-10)
    assert res.status == "completed"
    al, Om = ed.state(res)
    assert al[-1] < al[0] and Om[-1] > Om[0]
    # E = const + (3/2) M g R alpha, so alpha follows c (t0 - t)^2: compare the slope of
    # sqrt(alpha) with the closed form -sqrt(c): small-alpha and adiabatic corrections at
    # 20-10 deg (measured -0.2665 vs -0.2875, 7 % off)
    p = sc.params
    slope = np.polyfit(res.t, np.sqrt(al), 1)[0]
    assert slope == pytest.approx(-math.sqrt(ed.predicted_c(p)), rel=0.12)
    assert res.energy_drift <= 5e-8                          # rtol 1e-8: measured 8.8e-9
    assert np.all(res.phase[:, 0] == "stick")               # friction sticks throughout


def test_eulers_disk_fitted_exponent_and_flat_stop():
    sc = cs.build("eulers-disk")
    res = mf.contact.simulate(sc, sc.t_end, rtol=1e-8, atol=1e-10)
    assert res.status == "flat" and "degenerate" in res.message
    out = sc.outputs(res)
    assert out["alpha_final_deg"] == pytest.approx(1.0, abs=1e-6)   # the located stop
    al, Om = ed.state(res)
    assert Om[-1] > 3 * Om[0]                                # precession rises as alpha falls
    # closed form alpha = c (t0 - t)^2 for small alpha; fitted over 2-8 deg (measured
    # n = 1.917, c 16 % above): the O(alpha) and non-adiabatic corrections (11 % change of
    # alpha per turn at mu_r = 1e-3) and the centre's drift into circular rolling
    assert out["fit_range_deg"] == (2.0, 8.0)
    assert out["n_fit"] == pytest.approx(2.0, abs=0.15)
    assert out["c_fit"] == pytest.approx(out["c_predicted"], rel=0.25)
    assert res.energy_drift <= 2e-7                          # rtol 1e-8: measured 6.2e-8


def test_eulers_disk_records(tmp_path):
    """``multifric run eulers-disk --rrd`` (its torus part raised AttributeError when drawn)."""
    import subprocess
    import sys
    out = tmp_path / "disk.rrd"
    p = subprocess.run([sys.executable, "-m", "multifric.cli", "run", "eulers-disk",
                        "--t-end", "0.2", "--rrd", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert out.stat().st_size > 10_000 and f"wrote {out}" in p.stdout
