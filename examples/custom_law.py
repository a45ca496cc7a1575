"""A friction law written outside the package, at compiled speed: Stribeck friction.

Run:  python examples/custom_law.py [t_end]

``F_t = -mu(|v|) tau1 v / (|v| + eps_v)`` with the Stribeck curve
``mu(|v|) = mu_k + (mu_s - mu_k) exp(-(|v|/v_s)^2)``: the friction
coefficient falls from mu_s at rest to mu_k in sliding.  The law states its
slip rows as a formula (``slip_formula``); multifric compiles it once per
machine and the compiled solvers call it (``multifric.plugin``).  The scene:
the paper's sphere (sec. V) thrown spinning backwards, slipping until it rolls.
"""

import math
import sys

import numpy as np

import multifric as mf
from multifric.errors import ParameterError, check_nonnegative, check_positive
from multifric.laws import FrictionLaw, Phase


class Stribeck(FrictionLaw):
    """Regularised Coulomb friction with a Stribeck curve (always "slip").

    Parameters
    ----------
    mu_s, mu_k : float
        Friction coefficient at rest and in fast sliding, mu_s >= mu_k >= 0.
    v_s : float
        Stribeck speed, m/s, > 0.
    eps_v : float
        Regularising speed of eq. (5), m/s, > 0.
    """

    name = "stribeck"
    phases = ("slip",)

    def __init__(self, mu_s, mu_k, v_s, eps_v):
        super().__init__(check_nonnegative("mu_s", mu_s), check_nonnegative("mu_k", mu_k))
        self.v_s = check_positive("v_s", v_s)
        self.eps_v = check_positive("eps_v", eps_v)

    @staticmethod
    def slip_formula(c, v2, v3):
        """``(mu w2, mu w3)``: ``F_t = -tau1 (z2, z3)`` (eqs 50-54 with mu(|v|))."""
        mu_s, mu_k, v_s, eps = c[0], c[1], c[2], c[3]
        speed = math.sqrt(v2 * v2 + v3 * v3)
        x = speed / v_s
        mu = mu_k + (mu_s - mu_k) * math.exp(-x * x)
        d = mu / (speed + eps)
        return v2 * d, v3 * d

    def _c(self):
        return (self.mu_s, self.mu_k, self.v_s, self.eps_v)

    def initial_phase(self, view):
        return Phase("slip")

    def numeric_rows(self, phase):
        return ("formula", self._c())  # compiled: the kernel calls slip_formula

    def rows(self, phase, kin):
        # the same formula evaluated in Python (used only if numeric_rows is None)
        z2, z3 = self.slip_formula(self._c(), kin.v_c[1], kin.v_c[2])
        return np.zeros((2, 6)), np.array([[z2, 1.0, 0.0], [z3, 0.0, 1.0]]), np.zeros(2)

    def cone_mu(self, phase):
        return self.mu_s  # |F_t| <= mu(|v|) tau1 <= mu_s tau1

    def params(self):
        return {**super().params(), "v_s": self.v_s, "eps_v": self.eps_v}


def main(t_end=1.0):
    law = Stribeck(mu_s=0.4, mu_k=0.3, v_s=0.5, eps_v=1e-3)
    ball = mf.bodies.Sphere(radius=1.0, mass=1.0)
    scene = mf.Scene(g=9.81, name="stribeck-sphere")
    scene.add(ball, law=law, omega=(0.0, -7.0, 0.0), velocity=(0.0, 5.0, 0.0))
    print(scene)
    res = mf.simulate(scene, t_end=t_end, rtol=1e-9, atol=1e-9)
    print(res)
    from multifric.plugin import COMPILED
    info = COMPILED[Stribeck]
    print(f"formula: {'loaded from cache' if info.cached else 'compiled'} in "
          f"{info.compile_s:.3f} s ({info.path})")
    print(f"slip speed: {res.v_slip[0, 0]:.6f} -> {res.v_slip[-1, 0]:.3e} m/s")
    print(f"energy + dissipated: {res.energy[0]:.9f} -> {res.energy[-1] + res.E_diss[-1]:.9f} J")
    return res


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 1.0)
