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
