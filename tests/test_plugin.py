"""Bodies that plug in at compiled speed (multifric.plugin, issue 11).

The Superellipsoid of examples/custom_body.py is a body written outside the
package: it must run through the compiled path (no Python call per RHS), give
the ellipsoid's numbers when its exponents are 2, and be compiled once per
machine.  The built-in bodies come in the same way.
"""

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import multifric as mf
from multifric import _kernel as K
from multifric import plugin
from multifric.errors import ParameterError
from multifric.system import UnifiedSystem

EX = Path(__file__).resolve().parents[1] / "examples"
I_RB = [[1.7e-3, 0, 0], [0, 2e-4, 2e-5], [0, 2e-5, 1.6e-3]]


def _load(name):
    spec = importlib.util.spec_from_file_location(name[:-3], EX / name)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


cb = _load("custom_body.py")


def _rattleback(body, t_end, law=None):
    sc = mf.Scene()
    sc.add(body, law=law or mf.laws.Rolling(), q123_deg=(0.0, 0.5, -0.5), omega=(5.0, 0.0, 0.0))
    return mf.simulate(sc, t_end=t_end, rtol=1e-10, atol=1e-10)


def test_builtin_bodies_use_the_plugin_route():
    # one way in: the built-in bodies' bp rows carry a compiled formula's address
    for body in (mf.bodies.Ellipsoid(0.02, 0.2, 0.03, 0.01, 1.0, I_RB), mf.bodies.Sphere(0.1),
                 mf.bodies.Torus(R=0.05, rho=0.01)):
        sc = mf.Scene()
        sc.add(body, law=mf.laws.Rolling(), q123_deg=(0.0, 0.0, 30.0))
        sysm = UnifiedSystem(sc)
        assert sysm._bp[0, 0] == K.BODY_COMPILED and not sysm._py_bodies
        assert sysm._bp[0, K.BP_ADDR] == plugin.compiled_formula(type(body)).address


def test_superellipsoid_exponent_2_is_the_ellipsoid():
    rng = np.random.default_rng(3)
    e = mf.bodies.Ellipsoid(0.02, 0.2, 0.03, 0.01, 1.0, I_RB)
    s = cb.Superellipsoid(0.02, 0.2, 0.03, 2.0, 2.0, 0.01, 1.0, I_RB)
    for _ in range(50):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        nd = np.cross(n, rng.normal(size=3))
        for x, y in zip(e.contact_point(n, nd), s.contact_point(n, nd)):
            # same formula through pow() instead of sqrt(): a few ulps of the largest entry
            np.testing.assert_allclose(y, x, rtol=0, atol=1e-14 * np.abs(x).max())
    # the rattleback's motion: the same to round-off amplified over 1 s
    ra, rs = _rattleback(e, 1.0), _rattleback(s, 1.0)
    assert ra.status == rs.status == "completed"
    np.testing.assert_allclose(rs.q123_deg[-1], ra.q123_deg[-1], rtol=0, atol=1e-8)  # deg
    np.testing.assert_allclose(rs.y[-1], ra.y[-1], rtol=0, atol=1e-10)


def test_custom_body_runs_compiled_no_python_call_per_rhs(monkeypatch):
    calls = []
    orig = cb.Superellipsoid.contact_point

    def counting(self, n, ndot):
        calls.append(1)
        return orig(self, n, ndot)

    monkeypatch.setattr(cb.Superellipsoid, "contact_point", counting)
    body = cb.top(p=2.0, q=4.0)
    sc = mf.Scene()
    sc.add(body, law=mf.laws.Rolling(), q123_deg=(0.0, 20.0, 0.0), omega=(30.0, 0.0, 2.0))
    assert not UnifiedSystem(sc)._py_bodies  # the kernel calls the compiled formula
    res = mf.simulate(sc, t_end=0.5, rtol=1e-10, atol=1e-10)
    assert res.status == "completed" and res.nfev > 1000
    assert calls == []  # not one Python contact_point call in > 1000 RHS evaluations
    info = plugin.COMPILED[cb.Superellipsoid]
    assert info.path.startswith(plugin.cache_dir()) and os.path.exists(info.path)
    # rolling without slip conserves energy (rtol 1e-10 over 0.5 s)
    e = res.energy
    assert np.max(np.abs(e - e[0])) < 1e-8 * abs(e[0])


def test_the_counter_sees_a_python_body(monkeypatch):
    # the same body with its formula withheld falls back to Python calls: the
    # counting test above would see them
    class PySuper(cb.Superellipsoid):
        contact_formula = None

        def contact_point(self, n, ndot):
            calls.append(1)
            return body.contact_point(n, ndot)

    calls = []
    body = cb.top(p=2.0, q=4.0)
    pyb = PySuper(a=body.a, b=body.b, c=body.c, p=2.0, q=4.0, mass=body.mass,
                  inertia=body.inertia)
    sc = mf.Scene()
    sc.add(pyb, law=mf.laws.Rolling(), q123_deg=(0.0, 20.0, 0.0), omega=(30.0, 0.0, 2.0))
    assert UnifiedSystem(sc)._py_bodies == [0]
    res = mf.simulate(sc, t_end=0.01, rtol=1e-8, atol=1e-8)
    assert res.status == "completed" and len(calls) >= res.nfev


def test_example_custom_body_runs():
    p = subprocess.run([sys.executable, str(EX / "custom_body.py"), "0.5"], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    drift = float(p.stdout.split("relative drift ")[1].split()[0])
    assert drift < 1e-8  # rolling: energy constant to the tolerance (rtol 1e-10)


def test_formula_compiled_once_then_loaded_from_cache(tmp_path):
    env = dict(os.environ, MULTIFRIC_CACHE_DIR=str(tmp_path))
    env.pop("NUMBA_CACHE_DIR", None)  # numba caches next to the generated file
    code = ("import importlib.util, sys; from multifric import plugin; "
            f"s = importlib.util.spec_from_file_location('cb', {str(EX / 'custom_body.py')!r}); "
            "m = importlib.util.module_from_spec(s); s.loader.exec_module(m); "
            "i = plugin.compiled_formula(m.Superellipsoid); print(i.cached, i.compile_s)")
    outs = [subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                           timeout=300) for _ in range(2)]
    assert [o.returncode for o in outs] == [0, 0], outs[0].stderr + outs[1].stderr
    (c1, t1), (c2, t2) = (o.stdout.split() for o in outs)
    assert (c1, c2) == ("False", "True")
    assert "compiled the contact formula of Superellipsoid" in outs[0].stderr  # reported
    assert "compiled the contact formula" not in outs[1].stderr
    assert len(list(tmp_path.glob("formulas/body_*.py"))) == 1


@pytest.mark.parametrize("kw, rule", [({"p": 1.5}, ">= 2"), ({"q": 1.0}, ">= 2"),
                                     ({"p": float("nan")}, "finite")])
def test_superellipsoid_rejects_exponents_below_2(kw, rule):
    with pytest.raises(ParameterError) as ei:
        cb.Superellipsoid(0.02, 0.2, 0.03, **kw)
    msg = str(ei.value)
    name = next(iter(kw))
    assert "\n" not in msg and msg.startswith(f"{name}=") and rule in msg


@pytest.mark.parametrize("R, rho", [(0.05, 0.05), (0.05, 0.06), (0.05, -0.01)])
def test_torus_rejects_rho_not_below_R(R, rho):
    with pytest.raises(ParameterError) as ei:
        mf.bodies.Torus(R=R, rho=rho)
    assert "\n" not in str(ei.value) and "rho" in str(ei.value)


def test_torus_lying_flat_is_refused():
    sc = mf.Scene()
    with pytest.raises(ParameterError) as ei:
        sc.add(mf.bodies.Torus(R=0.05, rho=0.01), law=mf.laws.Rolling())  # axis b1 vertical
    assert "flat" in str(ei.value) and "\n" not in str(ei.value)
    # and the compiled formula says NaN there, so a run that reaches it stops
    s, sd = mf.bodies.Torus(R=0.05, rho=0.01).contact_point(np.array([1.0, 0, 0]), np.zeros(3))
    assert np.all(np.isnan(s)) and np.all(np.isnan(sd))


class _Dent(mf.bodies.Body):
    """A concave spherical cap (s = +r n): the inside of a bowl, not convex anywhere."""

    def __init__(self, r=0.05):
        self.r = r
        super().__init__(1.0, np.eye(3) * 1e-3, (0.0, 0.0, 0.0))

    @staticmethod
    def contact_formula(g, n, ndot):
        r = g[0]
        return (r * n[0], r * n[1], r * n[2]), (r * ndot[0], r * ndot[1], r * ndot[2])

    def shape_params(self):
        return (self.r,)

    def shape(self):
        return {"kind": "sphere", "half_sizes": (self.r,) * 3, "center": (0.0, 0.0, 0.0)}


def test_non_convex_formula_surface_is_a_one_line_error_at_scene_add():
    sc = mf.Scene()
    with pytest.raises(ParameterError) as ei:
        sc.add(_Dent(), law=mf.laws.Rolling())
    msg = str(ei.value)
    assert "\n" not in msg and "not convex" in msg and "_Dent" in msg
    # the convex built-ins and the example superellipsoid (exponents 2-8) pass the check
    for body in (mf.bodies.Sphere(0.05), mf.bodies.Torus(R=0.05, rho=0.01),
                 cb.Superellipsoid(0.02, 0.2, 0.03, p=4.0, q=3.0, inertia=np.eye(3) * 1e-3)):
        body.check_convex(np.array([0.8, 0.36, 0.48]))
