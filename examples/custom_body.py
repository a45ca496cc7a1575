"""A body written outside the package, at compiled speed: the superellipsoid.

Run:  python examples/custom_body.py [t_end]

The surface is ``(|s2/b|^p + |s3/c|^p)^(q/p) + |s1/a|^q = 1`` (p, q >= 2;
p = q = 2 is the ellipsoid of eq. 6, larger exponents give box-like smooth
bodies).  The class states its contact point as a formula (its support
function's gradient, below); multifric compiles it once per machine and the
compiled solvers call it like the built-in bodies' formulas
(``multifric.plugin``).  The scene: a rounded-cylinder top (p = 2, q = 4,
axis b1) released tilted and spinning on a rough plane (rolling law), whose
energy must stay constant.
"""

import math
import sys

import numpy as np

import multifric as mf
from multifric.bodies import Body
from multifric.errors import ParameterError, check_finite, check_positive


def _spow(u, e):
    """sign(u) |u|^e."""
    return math.copysign(abs(u) ** e, u)


def _dspow(u, e, du):
    """d/dt sign(u) |u|^e = e |u|^(e-1) du (0 if du = 0, also at u = 0)."""
    if du == 0.0:
        return 0.0
    return e * abs(u) ** (e - 1.0) * du


class Superellipsoid(Body):
    """Body bounded by ``(|s2/b|^p + |s3/c|^p)^(q/p) + |s1/a|^q = 1``.

    Parameters
    ----------
    a, b, c : float
        Semi-diameters along b1, b2, b3, m, > 0.
    p : float
        Exponent of the cross-sections normal to b1, >= 2.
    q : float
        Exponent along b1, >= 2.
    h : float
        Offset of the mass centre from the centre S0 along -b1, m (|h| < a).
    mass : float
        M, kg.
    inertia : array_like, shape (3, 3)
        Central inertia, kg m^2 (default for p = q = 2 only: the uniform
        solid ellipsoid's).

    Notes
    -----
    The support function is the dual norm,
    ``H(m) = (rho^Q + |a m1|^Q)^(1/Q)``, ``rho = (|b m2|^P + |c m3|^P)^(1/P)``,
    ``P = p/(p-1)``, ``Q = q/(q-1)``; the point with outward normal ``-n`` is
    ``s = grad H(-n) = -grad H(n)`` and ``sdot = -Hess H(n) ndot``.  With
    exponents > 2 the surface has points of zero curvature (on the axes),
    where ``sdot`` is unbounded: a motion must not roll across them.
    """

    kind = "superellipsoid"
    formula_helpers = (_spow, _dspow)

    def __init__(self, a, b, c, p=2.0, q=2.0, h=0.0, mass=1.0, inertia=None):
        self.a, self.b, self.c = (check_positive(k, v) for k, v in (("a", a), ("b", b), ("c", c)))
        for name, e in (("p", p), ("q", q)):
            e = float(check_finite(name, e))
            if not e >= 2.0:
                raise ParameterError(name, e, "must be >= 2 (smaller exponents give edges "
                                     "or a non-convex surface)")
        self.p, self.q = float(p), float(q)
        self.h = float(check_finite("h", h))
        if not abs(self.h) < self.a:
            raise ParameterError("h", self.h, f"must satisfy |h| < a={self.a:g} m")
        if inertia is None:
            if self.p != 2.0 or self.q != 2.0:
                raise ParameterError("inertia", None, "must be given unless p = q = 2")
            m = check_positive("mass", mass)
            inertia = np.diag([m * (self.b**2 + self.c**2) / 5, m * (self.a**2 + self.c**2) / 5,
                               m * (self.a**2 + self.b**2) / 5])
        super().__init__(mass, inertia, (-self.h, 0.0, 0.0))

    def shape_params(self):
        return (self.a, self.b, self.c, self.p / (self.p - 1.0), self.q / (self.q - 1.0))

    @staticmethod
    def contact_formula(g, n, ndot):
        a, b, c, P, Q = g[0], g[1], g[2], g[3], g[4]
        u1, u2, u3 = a * n[0], b * n[1], c * n[2]
        v1, v2, v3 = a * ndot[0], b * ndot[1], c * ndot[2]
        w1, w2, w3 = _spow(u1, Q - 1.0), _spow(u2, P - 1.0), _spow(u3, P - 1.0)
        rho = (abs(u2) ** P + abs(u3) ** P) ** (1.0 / P)
        S = w2 * v2 + w3 * v3                    # rho^(P-1) drho/dt
        t = rho ** (Q - P)
        dt = 0.0 if Q == P else (Q - P) * rho ** (Q - 2.0 * P) * S
        B = rho ** Q + abs(u1) ** Q              # H^Q
        dB = Q * (t * S + w1 * v1)
        k = B ** ((1.0 - Q) / Q)                 # H^(1-Q)
        dk = (1.0 - Q) / Q * k * dB / B
        g1 = a * w1 * k
        g2 = b * w2 * t * k
        g3 = c * w3 * t * k
        dg1 = a * (_dspow(u1, Q - 1.0, v1) * k + w1 * dk)
        dg2 = b * (_dspow(u2, P - 1.0, v2) * t * k + w2 * (dt * k + t * dk))
        dg3 = c * (_dspow(u3, P - 1.0, v3) * t * k + w3 * (dt * k + t * dk))
        return (-g1, -g2, -g3), (-dg1, -dg2, -dg3)

    def shape(self):
        # drawn as the ellipsoid through the same extreme points
        return {"kind": "superellipsoid", "half_sizes": (self.a, self.b, self.c),
                "center": (self.h, 0.0, 0.0)}

    def params(self):
        return {"a": self.a, "b": self.b, "c": self.c, "p": self.p, "q": self.q, "h": self.h,
                **super().params()}

    def __repr__(self):
        return (f"Superellipsoid(a={self.a:g}, b={self.b:g}, c={self.c:g}, p={self.p:g}, "
                f"q={self.q:g}, h={self.h:g}, mass={self.mass:g})")


def top(p=2.0, q=4.0):
    """A rounded-cylinder top, axis b1: radius 3 cm, half height 2 cm, 0.1 kg."""
    m, r, hh = 0.1, 0.03, 0.02
    I = np.diag([m * r**2 / 2, m * (3 * r**2 + 4 * hh**2) / 12, m * (3 * r**2 + 4 * hh**2) / 12])
    return Superellipsoid(a=hh, b=r, c=r, p=p, q=q, mass=m, inertia=I)


def main(t_end=2.0):
    body = top()
    scene = mf.Scene(g=9.81, name="superellipsoid-top")
    scene.add(body, law=mf.laws.Rolling(), q123_deg=(0.0, 20.0, 0.0), omega=(30.0, 0.0, 2.0))
    print(scene)
    res = mf.simulate(scene, t_end=t_end, rtol=1e-10, atol=1e-10)
    print(res)
    from multifric.plugin import COMPILED
    info = COMPILED[Superellipsoid]
    print(f"formula: {'loaded from cache' if info.cached else 'compiled'} in "
          f"{info.compile_s:.3f} s ({info.path})")
    e = res.energy
    print(f"energy: {e[0]:.12f} -> {e[-1]:.12f} J, relative drift "
          f"{np.max(np.abs(e - e[0])) / abs(e[0]):.2e}")
    return res


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 2.0)
