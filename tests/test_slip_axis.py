"""The held slip direction of the contact engine (system.slip_axis): e at a stop, and
Coulomb's -v_t/|v_t| to (v_dir/|v_t|)^2 rad once the slip is fast."""

import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from multifric.contact.system import Tolerances, slip_axis

V_DIR = Tolerances().v_dir          # 1e-6 m/s

unit = st.tuples(*[st.floats(-1, 1)] * 3).map(np.array).filter(
    lambda v: np.linalg.norm(v) > 0.1).map(lambda v: v / np.linalg.norm(v))


def _angle(a, b):
    """Angle between the lines of a and b (rad), well conditioned near 0 (not acos)."""
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), abs(float(a @ b)))


@given(e=unit)
def test_a_stopped_slip_keeps_its_reference_direction(e):
    m = slip_axis(np.zeros(3), e, V_DIR)
    np.testing.assert_allclose(m / np.linalg.norm(m), e, rtol=0, atol=1e-15)


@given(e=unit, d=unit, speed=st.floats(1e-6, 10.0))
def test_a_fast_slip_is_opposed_along_its_own_velocity(e, d, speed):
    # angle(m, v_t) = atan(b sin / (|v_t| + b cos)) <= b / |v_t| <= (v_dir/|v_t|)^2 with
    # b = v_dir^2 / (|v_t| + v_dir); the former weight b = v_dir gave v_dir/|v_t|
    vt = speed * d
    m = slip_axis(vt, e, V_DIR)
    # along sign(v_t . e) v_t: the -v_t branch too (slip_axis's friction axis flips with
    # the slip's side of its reference, the held friction's sign)
    assert np.sign(float(m @ vt)) == (1.0 if float(vt @ e) >= 0.0 else -1.0)
    bound = (V_DIR / speed) ** 2
    assert _angle(m, vt) <= bound * (1 + 1e-9) + 1e-15


def test_the_bias_is_second_order_where_the_former_was_first():
    # a slip at 1e-4 m/s perpendicular to its reference: 1e-4 rad (v_dir/|v_t|)^2 instead
    # of 1e-2 rad (v_dir/|v_t|)
    e, vt = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1e-4])
    a = _angle(slip_axis(vt, e, V_DIR), vt)
    assert a == pytest.approx(V_DIR ** 2 / (1e-4 * (1e-4 + V_DIR)), rel=1e-6)
