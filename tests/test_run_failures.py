"""Failures during a run end cleanly with a partial Result and a status (issue 5, item 3)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import multifric as mf
from multifric.bodies import Ellipsoid, Sphere
from multifric.laws import Continuous, Rolling
from multifric.laws.base import Phase
from multifric.scenes import build
from multifric.system import UnifiedSystem


def _hopping_sphere(omega0, law=None):
    """Sphere r = 0.1 m, mass centre e = 0.05 m above its centre, started with the mass
    centre at the top (q3 = 0) spinning about the horizontal b3 = n3 axis."""
    sc = mf.Scene()
    body = Sphere(radius=0.1, h=-0.05, mass=1.0, inertia=np.eye(3) * 2e-3)
    sc.add(body, law or Rolling(), q123_deg=(0, 0, 180.0), omega=(0, 0, omega0))
    return sc


def test_contact_lost_status_and_time():
    res = mf.simulate(_hopping_sphere(45.0), 1.0)
    assert res.status == "contact lost"
    ev = [e for e in res.events if e.kind == "contact_lost"]
    assert len(ev) == 1
    # the run ends at the event (not integrated through it): last sample within 1e-9 s
    assert abs(res.t_final - ev[0].t) <= 1e-9
    assert 0.0 < ev[0].t < 1.0
    assert f"{ev[0].t:.6g}"[:6] in res.message
    # tau1 -> 0 there: |tau1| below 1e-6 of M g at the located time
    _, _, tau = res.system.evaluate(res.sol(ev[0].t), [Phase("stick")])
    assert abs(tau[0]) <= 1e-6 * 9.81


def test_max_steps_guard():
    res = mf.simulate(build("sphere"), 1.0, max_steps=10)
    assert res.status == "max steps"
    assert res.steps == 10
    assert 0.0 < res.t_final < 1.0
    assert np.all(np.isfinite(res.y))
    assert "max_steps=10" in res.message


def _patch_rhs_after(monkeypatch, n, action):
    """Make the integrator's right-hand side apply ``action`` after n calls (patches the
    fast ``rhs_function`` where the system has one, else ``rhs``)."""
    count = [0]
    if hasattr(UnifiedSystem, "rhs_function"):
        orig_f = UnifiedSystem.rhs_function

        def rhs_function(self, phases):
            f = orig_f(self, phases)

            def g(t, y):
                count[0] += 1
                d = f(t, y)
                return action(d) if count[0] > n else d
            return g
        monkeypatch.setattr(UnifiedSystem, "rhs_function", rhs_function)
    else:  # pragma: no cover - older system
        orig = UnifiedSystem.rhs

        def rhs(self, t, y, phases):
            count[0] += 1
            d = orig(self, t, y, phases)
            return action(d) if count[0] > n else d
        monkeypatch.setattr(UnifiedSystem, "rhs", rhs)
    return count


def test_keyboard_interrupt_returns_partial_result(monkeypatch, tmp_path):
    def boom(_):
        raise KeyboardInterrupt
    _patch_rhs_after(monkeypatch, 100, boom)
    # method="DOP853": scipy's solver calls the patched Python right-hand side
    res = mf.simulate(build("sphere"), 1.0, method="DOP853")
    assert res.status == "interrupted"
    assert 0.0 < res.t_final < 1.0
    assert res.t.size >= 2 and np.all(np.isfinite(res.y))
    assert res.energy_drift < 1e-8          # the partial trajectory is a good one
    # an output file written from it is complete JSON
    path = tmp_path / "out.json"
    res.to_json(path)
    assert json.loads(path.read_text())["status"] == "interrupted"


def test_interrupt_during_write_leaves_no_file(tmp_path, monkeypatch):
    from multifric import io
    path = tmp_path / "out.json"

    class Boom:
        def __init__(self, *a, **k):
            pass

        def __enter__(self):
            return self

        def __exit__(self, *a):
            return False

        def write(self, s):
            raise KeyboardInterrupt
    monkeypatch.setattr("builtins.open", Boom)
    with pytest.raises(KeyboardInterrupt):
        io.atomic_write_text(path, "x" * 100)
    monkeypatch.undo()
    assert not path.exists()
    assert list(tmp_path.iterdir()) == []  # no partial temp file left


def test_keyboard_interrupt_from_a_law_event_function():
    class Interrupting(Rolling):
        def __init__(self):
            super().__init__()
            self.calls = 0

        def events(self, phase):
            def fn(view):
                self.calls += 1
                if self.calls > 50:
                    raise KeyboardInterrupt
                return 1.0
            return (mf.laws.EventSpec("never", fn, -1),)

    sc = build("rattleback", law="rolling")
    pl = sc.placements[0]
    sc.placements[0] = type(pl)(pl.body, Interrupting(), pl.quaternion, pl.omega, pl.velocity,
                                pl.position, pl.velocity_given, pl.name)
    res = mf.simulate(sc, 5.0)
    assert res.status == "interrupted"
    assert 0.0 < res.t_final < 5.0


def test_nan_in_state_ends_with_status_nan(monkeypatch):
    _patch_rhs_after(monkeypatch, 100, lambda d: d * np.nan)
    res = mf.simulate(build("sphere"), 1.0, method="DOP853")
    assert res.status == "nan"
    assert 0.0 < res.t_final < 1.0
    assert np.all(np.isfinite(res.y))   # the partial result holds the good part only


def test_nan_from_geometry_ends_with_status_nan(monkeypatch):
    count = [0]

    def cp(self, n, ndot):  # a Python-only body (no compiled descriptor): s = -r n
        count[0] += 1
        s, sd = -self.radius * np.asarray(n), -self.radius * np.asarray(ndot)
        return (s * np.nan, sd) if count[0] > 400 else (s, sd)
    monkeypatch.setattr(Sphere, "contact_point", cp)
    monkeypatch.setattr(Sphere, "numeric", lambda self: None)  # force the Python path
    res = mf.simulate(build("sphere"), 1.0, method="DOP853")
    assert res.status == "nan"
    assert 0.0 < res.t_final < 1.0


# ---- Painleve: a slipping rod with large friction ----------------------------------
def _rod(mu, q3_deg, v):
    sc = mf.Scene()
    rod = Ellipsoid(a=0.005, b=0.5, c=0.005, mass=1.0)
    sc.add(rod, Continuous(mu_k=mu, eps_v=1e-3), q123_deg=(0, 0, q3_deg), velocity=(None, v, 0))
    return sc


def _normal_gain(sc):
    """J_n W^-1 J^T (e_n - mu w): the normal acceleration per unit tau1 with slip friction.
    Painleve: <= 0 means no (or no unique) non-negative tau1."""
    sysm = UnifiedSystem(sc)
    y = sc.initial_state()
    kin = sysm.kinematics(y)[0]
    law = sc.placements[0].law
    v = kin.v_c
    sp = math.hypot(v[1], v[2])
    w = np.array([1.0, -law.mu_k * v[1] / (sp + law.eps_v), -law.mu_k * v[2] / (sp + law.eps_v)])
    return float(kin.J[0] @ sysm.W_inv @ kin.J.T @ w)


def test_painleve_configuration_exists():
    # mu = 0.5: consistent; mu = 1.5 at 60 deg sliding 'forward': the normal gain is negative
    assert _normal_gain(_rod(0.5, 60, 1.0)) > 0
    assert _normal_gain(_rod(1.5, 60, 1.0)) < 0


def test_painleve_start_reports_singular_system():
    res = mf.simulate(_rod(1.5, 60, 1.0), 0.2, method="DOP853", check=False)
    assert res.status == "singular system"
    assert res.t_final == 0.0
    assert "slip" in res.message


def test_start_with_negative_normal_force_reports_contact_lost_at_zero():
    sc = mf.Scene()
    sc.add(Sphere(radius=0.1, h=0.05, mass=1.0, inertia=np.eye(3) * 2e-3), Rolling(),
           q123_deg=(0, 90, 0), omega=(0, 0, 40.0))
    res = mf.simulate(sc, 0.5, check=False)
    assert res.tau[0, 0, 0] < 0      # the start really has tau1 < 0 (-19.5 N)
    assert res.status == "contact lost"
    assert res.t_final == 0.0


def test_lopsided_inertia_nan_names_the_inertia():
    """I11 = 1e-18 beside 0.4 kg m^2 (in range, the triangle inequality holds in double
    precision) makes eq. 28 singular to working precision: the run ends "nan" at once and
    its message says why, naming the body and its principal moments."""
    res = mf.simulate(build("sphere", I11=1e-18), 1.0)
    assert res.status == "nan"
    assert "body 0: principal moments 1e-18 to 0.4 kg m^2" in res.message
    assert "ill-conditioned" in res.message
    # the default sphere gives no such note when a run fails for another reason
    from multifric.plugin import inertia_notes
    assert inertia_notes([p.body for p in build("sphere").placements]) == ""


def test_stiff_lopsided_sphere_explicit_hint_and_radau_balance():
    """I11 = 1e-9: the continuous law's slope mu N / eps_v over an axis of 1e-9 kg m^2 is
    stiff (explicit steps of ~1e-8 s).  DOP853c stops at max_steps and its message points
    to Radau5c; Radau5c finishes with friction's work balancing the energy and the
    sticking force inside the cone."""
    sc = build("sphere", I11=1e-9)
    res = mf.simulate(sc, 1.0, max_steps=2000)
    assert res.status == "max steps"
    assert "method='Radau5c'" in res.message and "mean step" in res.message
    res = mf.simulate(sc, 1.0, method="Radau5c", rtol=1e-10, atol=1e-10)
    assert res.status == "completed" and res.t_final == 1.0
    total = res.energy + res.E_diss
    # 1e-8 of the initial 32 J: the run's own drift is 1e-11 relative at rtol 1e-10;
    # 1e-8 leaves room for the stiff solver's error control across 4 events
    assert np.max(np.abs(total - total[0])) <= 1e-8 * abs(total[0])
    assert np.all(np.diff(res.E_diss) >= -1e-12)   # friction never does positive work
    assert any(e.kind == "stick" for e in res.events)
    # 1e-6: the located events bracket the cone boundary to event_tol
    assert res.max_cone_ratio <= 1.0 + 1e-6
