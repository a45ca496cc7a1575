"""A friction law written outside the package runs at compiled speed (examples/custom_law.py)."""

import importlib.util
import math
from pathlib import Path

import numpy as np
from scipy.integrate import quad

import multifric as mf
from multifric import _kernel as K
from multifric.laws import Phase
from multifric.system import UnifiedSystem

EX = Path(__file__).resolve().parents[1] / "examples"
_spec = importlib.util.spec_from_file_location("custom_law", EX / "custom_law.py")
cl = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cl)


def _sphere(law, t_end, **kw):
    sc = mf.Scene()
    sc.add(mf.bodies.Sphere(radius=1.0, mass=1.0), law=law, omega=(0.0, -7.0, 0.0),
           velocity=(0.0, 5.0, 0.0))
    return sc, mf.simulate(sc, t_end=t_end, rtol=1e-10, atol=1e-10, **kw)


def test_stribeck_runs_compiled_no_python_rows(monkeypatch):
    calls = []
    orig = cl.Stribeck.rows
    monkeypatch.setattr(cl.Stribeck, "rows", lambda *a: calls.append(1) or orig(*a))
    law = cl.Stribeck(mu_s=0.4, mu_k=0.3, v_s=0.5, eps_v=1e-3)
    sc, res = _sphere(law, 0.5)
    lp, py = UnifiedSystem(sc).law_rows_array((Phase("slip"),))
    assert lp[0, 0] == K.ROWS_FORMULA and py == ()
    assert res.status == "completed" and res.nfev > 200
    # the kernel called the compiled slip_formula: Python rows ran only for the
    # Painleve check at each segment start (integrator._painleve), not per RHS
    assert len(calls) <= len(res.segments) < res.nfev / 100


def test_stribeck_with_flat_curve_is_the_continuous_law():
    # mu_s = mu_k: mu(|v|) is constant and the law is eq. (5) with v0 = 0
    _, a = _sphere(mf.laws.Continuous(mu_k=0.3, eps_v=1e-3), 1.0)
    _, b = _sphere(cl.Stribeck(mu_s=0.3, mu_k=0.3, v_s=0.5, eps_v=1e-3), 1.0)
    assert a.status == b.status == "completed"
    # same arithmetic up to operation order: round-off, amplified by the stiff tail
    np.testing.assert_allclose(b.y[-1], a.y[-1], rtol=0, atol=1e-9)


def test_stribeck_slip_time_matches_quadrature():
    # a uniform sphere's contact slip keeps its direction and obeys
    # d|v|/dt = -(1 + M r^2 / I) g mu(|v|) |v| / (|v| + eps_v)  (= 7/2 ...):
    # the time to slow from v0 to v1 is a 1-D integral, computed here by quad
    mu_s, mu_k, v_s, eps, g = 0.4, 0.3, 0.5, 1e-3, 9.81
    law = cl.Stribeck(mu_s=mu_s, mu_k=mu_k, v_s=v_s, eps_v=eps)
    t_eval = np.linspace(0.0, 1.0, 50001)
    _, res = _sphere(law, 1.0, t_eval=t_eval)
    v = res.v_slip[:, 0]
    v0 = v[0]
    assert abs(v0 - math.hypot(5.0, 7.0)) < 1e-12

    def mu(x):
        return mu_k + (mu_s - mu_k) * math.exp(-(x / v_s) ** 2)

    for v1 in (2.0, 0.3, 0.1):  # the last two inside the Stribeck dip
        t_exact = quad(lambda x: (x + eps) / (3.5 * g * mu(x) * x), v1, v0,
                       epsabs=1e-14, epsrel=1e-13, points=(v_s,))[0]
        j = int(np.nonzero(v < v1)[0][0])
        # linear interpolation between samples 2e-5 s apart, |v''| small: error << 1e-9 s
        t_sim = res.t[j - 1] + (v[j - 1] - v1) / (v[j - 1] - v[j]) * (res.t[j] - res.t[j - 1])
        assert abs(t_sim - t_exact) < 1e-7 * t_exact, (v1, t_sim, t_exact)
