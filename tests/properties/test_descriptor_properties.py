"""Compiled descriptors vs Python: the same rows, solves and event values.

Every law can describe its rows (``FrictionLaw.numeric_rows``) and event
functions (``EventSpec.numeric``) to the compiled kernel, and every body its
contact point (``Body.numeric``).  Without a descriptor the engine calls the
Python ``rows``, event ``fn`` and ``contact_point`` instead (``_law_row``
returns None -> ``ROWS_GIVEN``; ``event_descriptor`` returns None; the body
gets ``BODY_GIVEN``).  At random states and phases, for each of Rolling,
Continuous, TwoPhase and ClassicalKaneLevinson, both paths must give the same
contact rows of eq. (28), the same solve and state derivative, and the same
event values, to round-off (1e-12 of each quantity's scale: the two paths
evaluate the same formulas in a different order, ~1e-16 relative, times the
solve's conditioning, cond(A) <= ~1e4 for these bodies).  The built-in bodies'
``contact_point`` runs the compiled formula itself, so a body's Python twin here
is an independent numpy transcription of eqs (12)-(15).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from multifric import _kernel as _K
from multifric.fastsolve import _event_values, event_descriptor
from multifric.laws import ClassicalKaneLevinson, Continuous, Rolling, TwoPhase
from multifric.laws.base import EventSpec, Phase
from multifric.system import ContactView, UnifiedSystem

from prop_helpers import bodies, fl, friction, omegas, one_body_scene, state, unit_quaternions


def python_only(obj):
    """A copy of a law or body with its compiled descriptors removed.

    A law keeps its ``rows`` and event ``fn`` and loses ``numeric_rows`` and
    ``EventSpec.numeric``; a body keeps ``contact_point`` and loses ``numeric``.
    """
    cls = type(obj)
    if hasattr(obj, "numeric_rows"):
        def numeric_rows(self, phase):
            return None

        def events(self, phase):
            return tuple(EventSpec(e.name, e.fn, e.direction, None, e.condition)
                         for e in cls.events(self, phase))
        ns = {"numeric_rows": numeric_rows, "events": events}
    else:
        # The built-in bodies' contact_point runs the compiled formula itself
        # (Body._compiled_contact_point), so the twin gets its own numpy transcription
        # of eqs (12)-(15): s = -D n / sqrt(n.D.n), D = diag(a^2, b^2, c^2) (r^2 1 for
        # the sphere: s = -r n), and its time derivative.
        semi = ((obj.a, obj.b, obj.c) if hasattr(obj, "a") else (obj.radius,) * 3)
        D = np.diag(np.square(semi))

        def numeric(self):
            return None

        def contact_point(self, n, ndot):
            Dn, Dnd = D @ n, D @ ndot
            m = float(n @ Dn)
            s = -Dn / math.sqrt(m)
            sdot = -Dnd / math.sqrt(m) + Dn * float(n @ Dnd) / m**1.5
            return s, sdot
        ns = {"numeric": numeric, "contact_point": contact_point}
    twin = copy.copy(obj)
    twin.__class__ = type("PythonOnly" + cls.__name__, (cls,), ns)
    return twin


# every phase of every law: (law, phase name)
COMBOS = [("rolling", "stick"), ("continuous", "slip")] + \
    [(law, ph) for law in ("two-phase", "classical") for ph in ("stick", "transition", "slip")]


@st.composite
def law_and_phase(draw, name, ph):
    mu_s, mu_k, eps_v = draw(friction())
    if name == "rolling":
        law = draw(st.sampled_from([Rolling(), Rolling(mu_s, mu_k)]))   # without / with events
    elif name == "continuous":
        law = Continuous(mu_k, eps_v)
    elif name == "two-phase":
        law = TwoPhase(mu_s, mu_k, eps_v)
    else:
        law = ClassicalKaneLevinson(mu_s, mu_k, eps_v, eps_v * (1.0 + draw(fl(0.1, 10.0))))
    if ph == "transition":
        ang = draw(fl(0.0, 2 * math.pi))
        return law, Phase(ph, (0.0, math.cos(ang), math.sin(ang)))
    return law, Phase(ph)


def _compiled_event_values(sysm, y, phases, specs):
    """The compiled integrator's event values (fastsolve._event_values) at y."""
    ev = np.array([event_descriptor(0, sp) for sp in specs], dtype=float).reshape(-1, 5)
    lp, py = sysm.law_rows_array(phases)
    assert py == ()                                     # the compiled rows are used
    kin, x = sysm.evaluate_raw(np.asarray(y, float), phases)
    vals = np.empty(len(specs))
    ok = _event_values(np.asarray(y, float), sysm._bp, lp, kin, x, sysm.g, sysm.form, ev, vals,
                       np.empty((9, 9)), np.empty(9))
    assert ok
    return vals


@pytest.mark.parametrize("law_name, phase_name", COMBOS)
@settings(max_examples=max(10, settings.default.max_examples // 2))
@given(data=st.data())
def test_python_rows_and_events_equal_compiled_descriptors(law_name, phase_name, data):
    body = data.draw(bodies())
    q = data.draw(unit_quaternions())
    w = data.draw(omegas(body))
    law, phase = data.draw(law_and_phase(law_name, phase_name))
    # slip speed from 1e-9 to 1 of the speed scale: through eps_v, where the continuous
    # factor (v + eps_v v0)/(|v| + eps_v) turns, and down to ~0 (rows of v/|v|)
    vS = float(np.linalg.norm(w)) * body.support_extent() + 0.1
    ang = data.draw(fl(0.0, 2 * math.pi))
    mag = 10.0 ** data.draw(fl(-9.0, 0.0)) * vS
    py_body = data.draw(st.booleans())
    event("Python body" if py_body else "compiled body")
    event(f"{len(law.events(phase))} event functions")
    event(f"slip {'<' if mag < getattr(law, 'eps_v', getattr(law, 'eps1', 0.0)) else '>='} eps")

    sc_c = one_body_scene(body, law, q, w, velocity=(None, 0.0, 0.0))
    sysm_c, y = state(sc_c)
    vc0 = sysm_c.kinematics(y)[0].v_c
    y[8] += mag * math.cos(ang) - vc0[1]     # u5, u6 (ground frame): the drawn slip
    y[9] += mag * math.sin(ang) - vc0[2]
    sysm_p = UnifiedSystem(one_body_scene(body, python_only(law), q, w))
    phases = [phase]
    # the Python path is the one taken for the law's rows
    assert sysm_p.law_rows_array(phases)[1] == (0,)

    # (1) the contact rows of eq. (28) from the same kinematics: descriptor vs Python rows
    kc = sysm_c.kinematics(y)[0]
    assert abs(math.hypot(*kc.v_c[1:]) - mag) <= 1e-12 * vS       # the drawn slip
    A_c, b_c = sysm_c.assemble(y, [kc], phases)
    A_p, b_p = sysm_p.assemble(y, [kc], phases)
    assert np.abs(A_c - A_p).max() <= 1e-12 * np.abs(A_c).max()
    assert np.abs(b_c - b_p).max() <= 1e-12 * (np.abs(b_c).max() + 1.0)

    # (2) the solve and the state derivative: compiled _K.evaluate / _K.rhs vs
    #     kin_all + Python rows + solve_all; relative to each block's scale
    kp, ud_c, tau_c = sysm_c.evaluate(y, phases)
    kp, ud_p, tau_p = sysm_p.evaluate(y, phases)
    kp = kp[0]
    F = np.abs(tau_c).max() + body.mass * 9.81
    acc = np.abs(ud_c).max() + 9.81
    assert np.abs(tau_c - tau_p).max() <= 1e-12 * F
    assert np.abs(ud_c - ud_p).max() <= 1e-12 * acc
    dy_c = sysm_c.rhs(0.0, y, phases)
    dy_scale = np.abs(dy_c).max() + 1.0
    assert np.abs(dy_c - sysm_p.rhs(0.0, y, phases)).max() <= 1e-12 * dy_scale

    # (2b) a body without a descriptor: its Python contact_point (an independent numpy
    #      transcription of eqs 12-15) gives the compiled kinematics; the state
    #      derivative then differs by that round-off (~1e-16 vS) times the slip rows'
    #      sensitivity 1/(|v| + eps) (w = (v + eps v0)/(|v| + eps); eps = 0 for v/|v|)
    if py_body:
        sysm_b = UnifiedSystem(one_body_scene(python_only(body), law, q, w))
        assert sysm_b._bp[0, 0] == _K.BODY_GIVEN and sysm_c._bp[0, 0] != _K.BODY_GIVEN
        kb = sysm_b.kinematics(y)[0]
        L = body.support_extent()
        for name, scale in (("s", L), ("sdot", vS), ("p", L), ("v_c", vS), ("J", L + 1.0),
                            ("bias", vS**2 / L + 1.0)):
            d = np.abs(np.asarray(getattr(kc, name)) - np.asarray(getattr(kb, name))).max()
            assert d <= 1e-12 * scale, name
        if phase.sticking or (law.name == "classical" and phase.name == "transition"):
            eps = math.inf                      # stick rows, or the fixed w = v0
        else:
            eps = 0.0 if law.name == "classical" else law.eps_v
        amp = 1.0 + vS / (mag + eps)
        assert np.abs(dy_c - sysm_b.rhs(0.0, y, phases)).max() <= 1e-12 * dy_scale * amp

    # (3) event values: the law's Python fn on the Python-path view (stick_tau by the
    #     Python solve, raw=None) vs the compiled integrator's _event_values
    specs = law.events(phase)
    py_specs = python_only(law).events(phase)
    assert all(event_descriptor(0, sp) is None for sp in py_specs)
    if not specs:
        return
    assert all(sp.numeric is not None for sp in specs)
    vals = _compiled_event_values(sysm_c, y, phases, specs)
    view = ContactView(sysm_p, data.draw(fl(0.0, 5.0)), y, phases, 0, [kp], tau_p)
    scale = F + vS
    for sp, psp, v in zip(specs, py_specs, vals):
        assert (sp.name, sp.direction) == (psp.name, psp.direction)
        assert abs(psp.fn(view) - v) <= 1e-12 * scale, (sp.name, psp.fn(view), v)
