"""The compiled Radau IIA integrator (method "Radau5c", multifric.stiff).

The sphere's slip-to-roll time under the two-phase law (events on the collocation
polynomial, located like DOP853c's), and the macro-step protocol.
"""

import numpy as np

import multifric as mf

# The Table 1 continuous-law rows (the stiff case, Radau5c chosen by method "auto",
# macro steps) run once, in tests/test_rattleback.py::test_continuous_law_rows.


def test_sphere_events_agree_with_dop853c():
    sc = lambda: mf.scenes.build("sphere", eps_v=1e-5)  # noqa: E731
    ref = mf.simulate(sc(), 1.0, rtol=1e-9, atol=1e-9, method="DOP853c")
    res = mf.simulate(sc(), 1.0, rtol=1e-9, atol=1e-9, method="Radau5c")
    assert res.status == ref.status == "completed"
    assert res.outputs["slip_duration_error_pct"] < 0.002
    assert [(e.contact, e.from_phase, e.to_phase, e.kind) for e in res.events] == \
        [(e.contact, e.from_phase, e.to_phase, e.kind) for e in ref.events]
    assert np.allclose([e.t for e in res.events], [e.t for e in ref.events], atol=1e-7)


def test_max_step_and_budget():
    sc = mf.scenes.build("rattleback", law="continuous", eps_v=1e-3)
    res = mf.simulate(sc, 0.2, rtol=1e-6, atol=1e-6, method="Radau5c", max_step=1e-3)
    assert res.status == "completed"
    h = np.diff(np.concatenate([d.buf[0][d.i0:d.i1 + 1] for s in res.segments
                                for (_, _, d) in s.pieces]))
    assert h.max() <= 1e-3 * (1 + 1e-12)
    res = mf.simulate(sc, 5.0, rtol=1e-7, atol=1e-7, method="Radau5c", max_steps=50)
    assert res.status == "max steps" and res.steps == 50
