"""A user's own convex part for the contact engine (``multifric.contact.ConvexPart``):
the example's rounded ellipsoid against the built-in parts it reduces to, its books, its
recording, and the interface's checks."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import multifric as mf
from multifric.contact import CompositeBody, ConvexPart, EllipsoidPart, SpherePart
from multifric.errors import ParameterError

EX = Path(__file__).resolve().parents[1] / "examples" / "custom_part.py"
spec = importlib.util.spec_from_file_location("custom_part", EX)
cp = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cp)


def test_rho_zero_is_the_engines_ellipsoid():
    axes = np.array([0.06, 0.04, 0.03])
    r1 = mf.contact.simulate(cp.scene(cp.RoundedEllipsoid(axes, 0.0, name="e"),
                                      inertia_axes=axes), 1.0)
    r2 = mf.contact.simulate(cp.scene(EllipsoidPart(axes, name="e"), inertia_axes=axes), 1.0)
    assert r1.status == r2.status == "completed"
    # the same support formula as the engine's ellipsoid branch: equal to round-off
    assert np.max(np.abs(r1.y[-1] - r2.y[-1])) <= 1e-12 and r1.nfev == r2.nfev
    assert [e.kind for e in r1.events] == [e.kind for e in r2.events]


def test_equal_axes_is_the_engines_sphere():
    """Equal axes r0 swollen by rho: a sphere of r0 + rho, whose contact point the engine
    takes in closed form (c - r n, not a support function): an independent path."""
    ax = np.full(3, 0.05)
    r1 = mf.contact.simulate(cp.scene(cp.RoundedEllipsoid([0.03] * 3, 0.02, name="s"),
                                      inertia_axes=ax), 1.0)
    r2 = mf.contact.simulate(cp.scene(SpherePart(0.05, name="s"), inertia_axes=ax), 1.0)
    assert r1.status == r2.status == "completed"
    # 1e-9: both integrate at rtol 1e-10 with slightly different step sequences (the
    # support path's D carries round-off the closed form does not); measured 2.2e-12
    assert np.max(np.abs(r1.y[-1] - r2.y[-1])) <= 1e-9
    assert abs(r1.t_final - r2.t_final) == 0.0


def test_the_custom_part_keeps_its_books_and_records(tmp_path):
    axes, rho = np.array([0.06, 0.04, 0.03]), 0.01
    res = mf.contact.simulate(cp.scene(cp.RoundedEllipsoid(axes, rho), inertia_axes=axes + rho),
                              2.0, record=tmp_path / "p.rrd")
    assert res.status == "completed"
    assert res.energy_drift <= 1e-9                         # measured 7.3e-12
    # E_diss is integrated with the state: a fall within 1e-10 of the energy scale is the
    # integration's own error at rtol 1e-10 (the ground search's DIP flag; measured
    # -3.8e-12 J of |E| ~ 0.3 J while sticking, 1e-11 relative)
    assert np.min(np.diff(res.E_diss)) >= -1e-10 * np.max(np.abs(res.E))
    closed = res.closed[:, 0]
    assert np.all(res.tau[closed, 0, 0] >= -1e-9)           # no pull
    # the contact point lies on the rounded surface: rho from the inner ellipsoid
    from multifric.rotation import quat_to_C
    for i in np.flatnonzero(closed)[::25]:
        y = res.y[i]
        C = quat_to_C(y[3:7])
        n_b = C.T @ np.array([1.0, 0.0, 0.0])
        p, _ = cp.RoundedEllipsoid(axes, rho).support_local(n_b)
        q = p + rho * n_b                                   # back onto the ellipsoid
        assert abs(np.sum((q / axes) ** 2) - 1.0) <= 1e-12
        assert abs((y[:3] + C @ p)[0]) <= 1e-9               # and on the floor (gap 0)
    assert (tmp_path / "p.rrd").stat().st_size > 0


class _Bad(ConvexPart):
    extent = 0.1

    def support_local(self, n):
        return np.zeros(2), np.eye(3)


class _NoExtent(ConvexPart):
    def support_local(self, n):
        return -0.1 * n, -0.1 * np.eye(3)


def test_the_interface_is_checked_when_the_part_is_made():
    with pytest.raises(ParameterError, match=r"support_local.*\(p \(3,\), D \(3, 3\)\)"):
        _Bad(name="bad")
    with pytest.raises(ParameterError, match="extent"):
        _NoExtent(name="x")
    ok = _NoExtent.__new__(_NoExtent)
    ok.extent = 0.1
    ok.__init__(name="ok", mass=1.0)
    with pytest.raises(ParameterError, match="central_inertia"):
        CompositeBody([ok], name="b")                       # inertia from parts: not given
    body = CompositeBody([ok], mass=1.0, inertia=(4e-3, 4e-3, 4e-3), name="b")
    sc = mf.contact.ContactScene()
    sc.add_plane("ground")
    sc.add(body, position=(0.1, 0, 0))
    sc.add(CompositeBody([SpherePart(0.1, mass=1.0, name="s")], name="c"), position=(0.1, 1, 0))
    from multifric.contact import add_body_contact
    with pytest.raises(ParameterError, match="sphere, capsule or ellipsoid part"):
        add_body_contact(sc, "b", "c")


def test_the_example_runs_and_prints_its_checks(capsys):
    assert cp.main([]) == 0
    out = capsys.readouterr().out
    assert "custom-part-rounded: completed at t = 2 s" in out
    assert "rho = 0 vs EllipsoidPart: final states differ by 0.0e+00" in out
    d = float(out.split("equal axes vs SpherePart: final states differ by ")[1].split(" ")[0])
    assert d <= 1e-9
