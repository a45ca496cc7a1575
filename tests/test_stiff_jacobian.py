"""The stiff segments' finite-difference Jacobian (contact.engine._fd_jacobian).

Compared with the exact Jacobian of functions whose derivative is known; the step rule's
point is a state at rest (components 0): the step must stay far above the RHS's
round-off there (scipy's own ``num_jac`` steps ``sqrt(eps) atol``, ~1.5e-20 at atol 1e-12).
"""

import numpy as np

from multifric.contact.engine import JAC_SCALE, _fd_jacobian


def test_the_jacobian_of_a_linear_field_is_its_matrix_at_rest_and_in_motion():
    rng = np.random.default_rng(3)
    A = rng.standard_normal((6, 6)) * np.array([1.0, 1e3, 1e6, 1.0, 1.0, 1e-3])
    fun = lambda t, y: A @ y      # noqa: E731
    for y in (np.zeros(6), rng.standard_normal(6), 1e3 * rng.standard_normal(6)):
        J = _fd_jacobian(fun)(0.0, y)
        # forward differences of a linear map: round-off only, ~eps |A y| / h per entry
        assert np.allclose(J, A, rtol=1e-6, atol=1e-6 * np.abs(A).max())


def test_the_step_at_rest_outweighs_round_off_noise_in_the_rhs():
    """A stiff linear decay (2e6 /s, as a slow slip's direction) plus RHS noise of 1e-14:
    the Jacobian's entry is 2e6 to 1e-3 at y = 0, where a step of 1.5e-20 gives noise."""
    rng = np.random.default_rng(0)
    lam = 2.0e6
    fun = lambda t, y: -lam * y + 1e-14 * rng.standard_normal(y.size)   # noqa: E731
    J = _fd_jacobian(fun)(0.0, np.zeros(3))
    # noise / step = 1e-14 * sqrt(2) / (1.5e-8 * JAC_SCALE) ~ 1e-2 per entry
    assert JAC_SCALE == 1e-4
    assert np.allclose(J, -lam * np.eye(3), atol=0.1)


def test_a_column_with_no_solution_ahead_is_taken_backward():
    def fun(t, y):      # no solution for y[1] > 1 (an island's singular state ahead)
        if y[1] > 1.0:
            return np.full(2, np.nan)
        return np.array([y[0] * y[1], 3.0 * y[1] ** 2])
    J = _fd_jacobian(fun)(0.0, np.array([2.0, 1.0]))
    assert np.all(np.isfinite(J))
    assert np.allclose(J, [[1.0, 2.0], [0.0, 6.0]], rtol=1e-6)


def test_the_rule_is_scipys_num_jac_but_for_the_floor_of_its_steps():
    """The same Jacobian as scipy's own (the private ``num_jac`` its BDF and Radau call),
    given JAC_SCALE as its threshold, where the steps stay above the floor."""
    from scipy.integrate._ivp.common import num_jac
    rng = np.random.default_rng(7)
    A = rng.standard_normal((5, 5))

    def fun(t, y):      # smooth, nonlinear, one component at rest
        return A @ np.sin(y) + np.array([0.0, 1.0, y[0] ** 3, 1e-9, 2.0]) * t

    def fun_vec(t, Y):
        return np.column_stack([fun(t, Y[:, i]) for i in range(Y.shape[1])])
    jac = _fd_jacobian(fun, atol=1e-12)
    fac = None
    for k, y in enumerate((np.array([0.0, 0.3, -2.0, 1e-7, 5.0]),
                           np.array([1e-30, 0.31, -2.1, 0.0, 5.2]))):
        J = jac(0.1 * k, y)
        J_ref, fac = num_jac(fun_vec, 0.1 * k, y, fun(0.1 * k, y), JAC_SCALE, fac)
        assert np.array_equal(J, J_ref)


def test_the_adapted_steps_keep_the_floor_at_a_body_at_rest():
    """Repeated calls at a state at rest (rows ~0, a stiff decay, RHS noise ~1e-14): every
    difference is "large" against a row at ~0, so scipy's rule shrinks the step tenfold per
    call down to round-off; here it stops at sqrt(eps) JAC_SCALE and the entries stay."""
    from scipy.integrate._ivp.common import num_jac
    lam = 2.0e6
    rng = np.random.default_rng(1)
    fun = lambda t, y: -lam * y + 1e-14 * rng.standard_normal(y.size)   # noqa: E731
    y = np.zeros(3)
    jac = _fd_jacobian(fun, atol=1e-12)
    fac = None
    for _ in range(8):
        J = jac(0.0, y)
        # noise / step = 1e-14 * sqrt(2) / 1.5e-12 ~ 1e-2 per entry (measured <= 0.02)
        assert np.allclose(J, -lam * np.eye(3), atol=0.1)
        J_ref, fac = num_jac(lambda t, Y: np.column_stack([fun(t, c) for c in Y.T]), 0.0, y,
                             fun(0.0, y), JAC_SCALE, fac)
    # scipy's, the same threshold: its steps shrank to ~1e-19, the noise ~1e5 per entry
    assert np.abs(J_ref + lam * np.eye(3)).max() > 1e3


def test_events_of_an_implicit_segment_see_the_steps_own_states_at_its_ends():
    """engine._at_step_ends: at a step's two ends the event reads the logged step states
    (what solve_ivp's sign test saw), elsewhere the dense output it is given.  LSODA's
    interpolant missed a step's end by round-off, and an event at ~4.5e-16 there changed
    sign between the two (ground draw 226: brentq's "f(a) and f(b) must have different
    signs")."""
    from multifric.contact.engine import _StepLog, _at_step_ends
    log = _StepLog()
    ev = _at_step_ends(lambda t, y: float(y[0]), log)
    ev_log = [ev(0.0, np.array([1e-17])), log(0.0, np.array([1e-17]))]
    ev_log += [ev(0.1, np.array([-1e-12])), log(0.1, np.array([-1e-12]))]
    assert ev_log == [1e-17, 1.0, -1e-12, 1.0]
    # the root search's ends on an interpolant off by round-off: the step's own values
    assert ev(0.0, np.array([-4.5e-16])) == 1e-17
    assert ev(0.1, np.array([-1.2e-12])) == -1e-12
    assert ev(0.05, np.array([3.0])) == 3.0            # inside the step: as given
    assert ev.terminal is False and ev.direction == 0.0
