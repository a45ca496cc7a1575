"""The paper's three scenes, every parameter overridable by the paper's symbol.

``build(name, law="two-phase", **overrides)`` returns a :class:`Scene`.
Symbols: g, M, a, b, c (or r for sphere-surfaced bodies), h, I11, I22, I33,
I23, mu_s, mu_k, eps_v, q1, q2, q3 (degrees), u1, u2, u3 (rad/s), u4, u5, u6
(m/s).  Where the paper starts the body rolling (rattleback, top) u4..u6 are
computed from the rolling constraints unless given.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass

import numpy as np

from .benchmarks.sphere import SphereSlipToRoll
from .bodies import Ellipsoid, Sphere, Torus
from .errors import ParameterError
from .laws import REGISTRY as LAWS
from .scene import Scene

__all__ = ["build", "Builder", "SCENES", "make_law", "ParamSpec", "describe", "Rule",
           "check_rules", "blame", "param_lines"]


@dataclass(frozen=True)
class Rule:
    """The values a scene parameter admits (checked before anything is built).

    ``lo <= v <= hi`` (``lo_open`` / ``hi_open``: strict), an integer if
    ``integer``, or one of ``choices``.  ``meaning`` is added to the error (what
    the choices select).  ``defer_nonpositive``: a value <= 0 is left to the body or
    law it is passed to, whose message names the parameter in its own words.

    The bounds are physical magnitudes, far inside what keeps a run's arithmetic
    finite (energies ~ M v^2 overflow near 1e150 in SI units): see the groups below.
    """

    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False
    choices: tuple = ()
    meaning: str = ""
    defer_nonpositive: bool = False

    def allowed(self, name: str, unit: str = "-") -> str:
        """The rule as text, e.g. ``0 < g <= 10000 m/s^2`` or ``0 or 1``."""
        u = "" if unit in ("-", "") else f" {unit}"
        if self.choices:
            return " or ".join(f"{c:g}" for c in self.choices)
        lo = "" if self.lo == -math.inf else f"{self.lo:g} {'<' if self.lo_open else '<='} "
        hi = "" if self.hi == math.inf else f" {'<' if self.hi_open else '<='} {self.hi:g}"
        return ("integer " if self.integer else "") + f"{lo}{name}{hi}{u}"

    def check(self, name: str, value, unit: str = "-") -> None:
        """Raise :class:`ParameterError` naming ``name`` unless ``value`` obeys the rule."""
        v = value
        u = "" if unit in ("-", "") else f" {unit}"
        if self.choices:
            if v not in self.choices:
                raise ParameterError(name, v, f"must be {self.allowed(name)}"
                                     + (f" ({self.meaning})" if self.meaning else ""))
            return
        lo = f"{'(' if self.lo_open else '['}{self.lo:g}"
        hi = f"{self.hi:g}{')' if self.hi_open else ']'}"
        kind = " an integer" if self.integer else ""
        allowed = (f" (allowed: {name}{kind} in {lo}, {hi}{u}"
                   + (f"; {self.meaning})" if self.meaning else ")"))
        if self.integer and v != math.floor(v):
            raise ParameterError(name, v, "must be a whole number" + allowed)
        if self.defer_nonpositive and v <= 0:
            return
        if v <= self.lo if self.lo_open else v < self.lo:
            raise ParameterError(name, v, f"must be {'>' if self.lo_open else '>='} "
                                 f"{self.lo:g}{u}" + allowed)
        if v >= self.hi if self.hi_open else v > self.hi:
            raise ParameterError(name, v, f"must be {'<' if self.hi_open else '<='} "
                                 f"{self.hi:g}{u}" + allowed)


# ---- the admissible magnitudes (SI units), shared by every built-in scene ----------
#: a length (radius, semi-diameter, rail length, gap): the contact engine's part sizes
LENGTH = Rule(1e-6, 1e3)
#: a mass: up to a thousand tonnes
MASS = Rule(0.0, 1e6, lo_open=True)
#: a central moment of inertia: up to (1e6 kg) (1e3 m)^2
MOMENT = Rule(0.0, 1e12, lo_open=True)
#: a central product of inertia (positive definiteness is checked with the matrix)
PRODUCT = Rule(-1e12, 1e12)
#: gravitational acceleration: up to about 1000 Earth gravities (the body presses on its plane)
GRAVITY = Rule(0.0, 1e4, lo_open=True)
#: a friction coefficient: 100 already grips like infinite friction
FRICTION = Rule(0.0, 100.0)
#: a speed, m/s: 10 km/s, beyond any rigid body in contact
SPEED = Rule(-1e4, 1e4)
#: a speed scale of a friction law, m/s
SPEED_SCALE = Rule(0.0, 1e4, lo_open=True)
#: an angular velocity, rad/s: an ultracentrifuge rotor spins at ~1e4 rad/s
SPIN = Rule(-1e5, 1e5)
#: an angle, deg: one turn either way
ANGLE = Rule(-360.0, 360.0)
#: a restitution coefficient
RESTITUTION = Rule(0.0, 1.0)
#: a 0/1 switch
FLAG = Rule(choices=(0.0, 1.0))
#: the paper scenes' friction coefficients and law speeds: their sign is the law's rule,
#: in its words under the same name (tests pin "eps_v=-0.001: must be > 0"); the upper
#: bounds are checked here
_LAW_FRICTION = Rule(FRICTION.lo, FRICTION.hi, defer_nonpositive=True)
_LAW_SPEED = Rule(SPEED_SCALE.lo, SPEED_SCALE.hi, lo_open=True, defer_nonpositive=True)


@dataclass(frozen=True)
class ParamSpec:
    default: object
    unit: str
    doc: str
    #: the values it admits (:class:`Rule`; checked by :func:`resolve_params`); None: any
    #: finite number
    rule: Rule = None


def check_rules(params: dict, p: dict) -> None:
    """Check each resolved value ``p[k]`` against ``params[k].rule`` (None values skipped:
    a paper scene's "rolling" initial speeds)."""
    for k, spec in params.items():
        rule = getattr(spec, "rule", None)
        if rule is not None and p.get(k) is not None:
            rule.check(k, p[k], spec.unit)


def blame(given, dependent: str, reference: str) -> str:
    """The parameter a rule joining two parameters names: ``dependent`` (e.g. ``h`` of
    ``|h| < r``) unless only ``reference`` was given by the user."""
    return reference if reference in given and dependent not in given else dependent


def _common(mu_s, mu_k, eps_v):
    return {
        "g": ParamSpec(9.81, "m/s^2", "gravitational acceleration", GRAVITY),
        "M": ParamSpec(1.0, "kg", "mass", MASS),
        "mu_s": ParamSpec(mu_s, "-", "static friction coefficient", _LAW_FRICTION),
        "mu_k": ParamSpec(mu_k, "-", "kinetic friction coefficient, <= mu_s", _LAW_FRICTION),
        "eps_v": ParamSpec(eps_v, "m/s", "continuous-law speed (eq. 5)", _LAW_SPEED),
        "eps1": ParamSpec(1e-6, "m/s", "classical law: slip -> stick below this speed",
                          _LAW_SPEED),
        "eps2": ParamSpec(2e-6, "m/s", "classical law: transition -> slip above this speed "
                          "(> eps1)", _LAW_SPEED),
    }


def _angles_speeds(q, u):
    d = {}
    for i, v in enumerate(q, 1):
        d[f"q{i}"] = ParamSpec(v, "deg", f"body-fixed 1-2-3 angle q{i} (eq. 8)", ANGLE)
    for i, v in enumerate(u[:3], 1):
        d[f"u{i}"] = ParamSpec(v, "rad/s", f"angular velocity . b{i} (eq. 16)", SPIN)
    for i, v in enumerate(u[3:], 4):
        d[f"u{i}"] = ParamSpec(v, "m/s", f"mass-centre velocity . n{i - 3} (eq. 17)"
                               + ("; rolling constraint if None" if v is None else ""), SPEED)
    return d


RATTLEBACK = {
    **_common(0.8, 0.8, 1e-5),
    "a": ParamSpec(0.02, "m", "semi-diameter along b1", LENGTH),
    "b": ParamSpec(0.2, "m", "semi-diameter along b2", LENGTH),
    "c": ParamSpec(0.03, "m", "semi-diameter along b3", LENGTH),
    "h": ParamSpec(0.01, "m", "mass centre below the ellipsoid centre along b1 [|h| < a]"),
    "I11": ParamSpec(1.7e-3, "kg m^2", "central moment about b1", MOMENT),
    "I22": ParamSpec(2.0e-4, "kg m^2", "central moment about b2", MOMENT),
    "I33": ParamSpec(1.6e-3, "kg m^2", "central moment about b3", MOMENT),
    "I23": ParamSpec(2.0e-5, "kg m^2", "central product of inertia b2 b3 (the matrix: positive "
                     "definite)", PRODUCT),
    **_angles_speeds((0.0, 0.5, -0.5), (5.0, 0.0, 0.0, None, None, None)),
}

# Sec. IV.  The printed u6 ("u6 = 1.000 m ... -6.45e-4 m/s") is garbled in
# the source text.  The paper says u4..u6 "correspond to an initial sticking
# condition, v^{Bn} = 0"; eqs (25)-(27) at q = 0 with p = (h + s1) b1 =
# (h - r) b1 = -0.015 b1 m give u4 = u5 = 0 and u6 = -u2 (r - h)
# = -0.087 * 0.015 = -1.305e-3 m/s, which is what is used (derived, not read).
SLEEPING_TOP = {
    **_common(0.01, 0.009, 1e-5),
    "r": ParamSpec(0.01, "m", "radius of the spherical tip (a = b = c)", LENGTH),
    "h": ParamSpec(-0.005, "m", "mass centre offset along -b1 (negative: above the tip centre) "
                   "[|h| < r]"),
    "I11": ParamSpec(5.0e-6, "kg m^2", "central moment about the symmetry axis b1", MOMENT),
    "I22": ParamSpec(7.0e-6, "kg m^2", "central transverse moment", MOMENT),
    "I33": ParamSpec(7.0e-6, "kg m^2", "central transverse moment", MOMENT),
    "I23": ParamSpec(0.0, "kg m^2", "central product of inertia", PRODUCT),
    **_angles_speeds((0.0, 0.0, 0.0), (43.94, 0.087, 0.0, None, None, None)),
}

SPHERE = {
    **_common(0.33, 0.3, 1e-5),
    "r": ParamSpec(1.0, "m", "radius", LENGTH),
    "h": ParamSpec(0.0, "m", "mass-centre offset from the centre along -b1 [|h| < r]"),
    "I11": ParamSpec(0.4, "kg m^2", "central moment", MOMENT),
    "I22": ParamSpec(0.4, "kg m^2", "central moment", MOMENT),
    "I33": ParamSpec(0.4, "kg m^2", "central moment", MOMENT),
    "I23": ParamSpec(0.0, "kg m^2", "central product of inertia", PRODUCT),
    **_angles_speeds((0.0, 0.0, 0.0), (0.0, -7.0, 0.0, 0.0, 5.0, 0.0)),
}


# Issue 11 (not a scene of the paper): a torus (rounded-edge disk) in steady circular
# rolling; the spin follows from the steady-motion relation (docs/rolling_disk.md).
ROLLING_DISK = {
    # steady rolling needs |F_t| / tau1 = Omega V / g (docs/rolling_disk.md): about 1
    # at alpha = 40 deg, Omega = 3 rad/s; mu = 1.5 keeps the defaults inside the cone
    **_common(1.5, 1.5, 1e-5),
    "M": ParamSpec(0.1, "kg", "mass", MASS),
    "R": ParamSpec(0.05, "m", "radius of the torus' centre circle (disk radius)", LENGTH),
    "rho": ParamSpec(0.005, "m", "tube radius (rounded edge; 0: knife edge) [0 <= rho < R]"),
    "I11": ParamSpec(1.25e-4, "kg m^2", "central moment about the symmetry axis b1 "
                     "[I11 <= 2 I22]", MOMENT),
    "I22": ParamSpec(6.25e-5, "kg m^2", "central diametral moment (I33 = I22)", MOMENT),
    "alpha": ParamSpec(70.0, "deg", "inclination of the disk's plane to the ground (90: upright)",
                       Rule(0.0, 90.0, lo_open=True,
                            meaning="0: lying flat, a degenerate contact")),
    "Omega": ParamSpec(3.0, "rad/s", "precession rate about the vertical, nonzero", SPIN),
}


def rolling_disk_spin(alpha, Omega, R, rho, M, I11, I22, g):
    """Spin ``omega_e = omega . b1`` (rad/s) of steady circular rolling of a torus.

    The steady-motion relation (docs/rolling_disk.md, eq. RD)::

        Omega sin(a) (I11 w - I22 Omega cos(a)) + M g R cos(a) + M B Omega V = 0,
        B = R sin(a) + rho,   V = R w + rho sin(a) (w - Omega cos(a)),

    is linear in the spin ``w``; returns its root.  ``alpha`` (rad) is the
    inclination of the disk's plane to the ground, ``Omega`` (rad/s) the
    precession rate about the vertical.
    """
    sa, ca = math.sin(alpha), math.cos(alpha)
    B = R * sa + rho
    num = Omega**2 * ca * sa * (I22 + M * B * rho) - M * g * R * ca
    den = Omega * (I11 * sa + M * B * (R + rho * sa))
    if den == 0.0:
        raise ParameterError("Omega", Omega, "must be nonzero for steady circular rolling")
    return num / den


def rolling_disk_state(res, i=0):
    """``alpha`` (rad), ``Omega`` and ``omega_e`` (rad/s) of body ``i`` at every sample."""
    y = res.y
    o = 12 * i
    w, x, yy, z = (y[:, o + k] for k in range(4))
    nn = np.sqrt(w * w + x * x + yy * yy + z * z)
    w, x, yy, z = w / nn, x / nn, yy / nn, z / nn
    n = np.stack([1 - 2 * (yy * yy + z * z), 2 * (x * yy - w * z), 2 * (x * z + w * yy)], 1)
    om = y[:, o + 4:o + 7]
    ca = n[:, 0]
    alpha = np.arctan2(np.hypot(n[:, 1], n[:, 2]), ca)
    we = om[:, 0]
    Omega = (np.sum(om * n, axis=1) - we * ca) / (1.0 - ca * ca)
    return alpha, Omega, we


def _rolling_disk(p, lawobj) -> Scene:
    alpha = math.radians(p["alpha"])
    if not 0.0 < p["alpha"] <= 90.0:
        raise ParameterError("alpha", p["alpha"], "must lie in (0, 90] deg (0: lying flat, "
                             "a degenerate contact)")
    I = np.diag([p["I11"], p["I22"], p["I22"]])
    body = Torus(R=p["R"], rho=p["rho"], mass=p["M"], inertia=I)
    we = rolling_disk_spin(alpha, p["Omega"], p["R"], p["rho"], p["M"], p["I11"], p["I22"],
                           p["g"])
    psi_dot = we - p["Omega"] * math.cos(alpha)
    ca, sa = math.cos(alpha), math.sin(alpha)
    # b1 = cos(alpha) n1 + sin(alpha) n2: a rotation by alpha about n3
    quat = (math.cos(alpha / 2), 0.0, 0.0, math.sin(alpha / 2))
    omega = (p["Omega"] * ca + psi_dot, -p["Omega"] * sa, 0.0)  # Omega n1 + psi_dot b1
    sc = Scene(g=p["g"], name="rolling-disk")
    sc.params = dict(p, omega_e=we)
    sc.add(body, law=lawobj, quaternion=quat, omega=omega, name="rolling-disk")
    return sc


@dataclass(frozen=True)
class SceneSpec:
    name: str
    section: str
    params: dict
    t_end: float
    body: str
    doc: str
    default_law: str = "two-phase"


SCENES = {
    "rattleback": SceneSpec("rattleback", "III.C", RATTLEBACK, 5.0, "ellipsoid",
                            "rattleback spin reversal (Table 1, Figs 6-7)"),
    "sleeping-top": SceneSpec("sleeping-top", "IV", SLEEPING_TOP, 2.0, "sphere",
                              "sleeping top turning over (Table 2, Fig. 9)"),
    "sphere": SceneSpec("sphere", "V", SPHERE, 1.0, "sphere",
                        "uniform sphere, slip to roll, closed form (Table 3, Fig. 11)"),
    "rolling-disk": SceneSpec("rolling-disk", "issue 11", ROLLING_DISK, 10.0, "torus",
                              "torus in steady circular rolling (docs/rolling_disk.md)",
                              default_law="rolling"),
}


def make_law(name: str, **params):
    """Build the law ``name`` from whichever of ``params`` its constructor takes."""
    if name not in LAWS:
        raise ParameterError("law", name, f"must be one of {sorted(LAWS)}")
    cls = LAWS[name]
    sig = inspect.signature(cls.__init__)
    kw = {k: v for k, v in params.items() if k in sig.parameters and v is not None}
    return cls(**kw)


def _resolve(spec: SceneSpec, overrides: dict) -> dict:
    p = resolve_params(spec.name, spec.params, overrides, allow_none=True)
    _check_joint(spec, p, overrides)
    return p


def _check_joint(spec: SceneSpec, p: dict, given) -> None:
    """The rules of a paper scene that join parameters, each naming the parameter the user
    set (:func:`blame`); the single-parameter ones are :func:`check_rules`'."""
    # the laws' rule, the same words, naming what was set (a sign: the law's own words)
    if p["mu_k"] > p["mu_s"] and min(p["mu_k"], p["mu_s"]) >= 0.0:
        if blame(given, "mu_k", "mu_s") == "mu_k":
            raise ParameterError("mu_k", p["mu_k"], f"must be <= mu_s={p['mu_s']:g} "
                                 "(mu_s >= mu_k >= 0)")
        raise ParameterError("mu_s", p["mu_s"], f"must be >= mu_k={p['mu_k']:g} "
                             "(mu_s >= mu_k >= 0)")
    if spec.body == "torus":
        if not 0.0 <= p["rho"] < p["R"]:
            nm = "rho" if p["rho"] < 0 else blame(given, "rho", "R")
            raise ParameterError(nm, p[nm], f"must satisfy 0 <= rho < R (rho={p['rho']:g}, "
                                 f"R={p['R']:g} m; R <= rho is no ring torus)")
        if p["I11"] > 2.0 * p["I22"]:   # the triangle inequality I11 <= I22 + I33, I33 = I22
            nm = blame(given, "I11", "I22")
            raise ParameterError(nm, p[nm], f"must satisfy I11 <= 2 I22 (I11={p['I11']:g}, "
                                 f"I22={p['I22']:g} kg m^2: the principal moments' triangle "
                                 "inequality, I33 = I22)")
        if p["Omega"] == 0.0:
            raise ParameterError("Omega", p["Omega"], "must be nonzero for steady circular "
                                 "rolling")
        return
    ref = "a" if spec.body == "ellipsoid" else "r"
    if p[ref] > 0 and not abs(p["h"]) < p[ref]:
        nm = blame(given, "h", ref)
        raise ParameterError(nm, p[nm], f"must satisfy |h| < {ref} (h={p['h']:g}, "
                             f"{ref}={p[ref]:g} m: the mass centre lies inside the body)")


def resolve_params(scene: str, params: dict, overrides: dict, allow_none: bool = False) -> dict:
    """A scene's parameter values: defaults (``params[k].default``) with ``overrides``.

    One-line :class:`ParameterError` for an unknown name, a value that is not a
    number or not finite, or one outside its parameter's :class:`Rule`.  With
    ``allow_none``, an override ``None`` is kept (a paper scene's "rolling" initial
    speeds); shared by the paper's scenes and those of :mod:`multifric.contact`.
    """
    unknown = sorted(set(overrides) - set(params))
    if unknown:
        raise ParameterError(
            unknown[0], overrides[unknown[0]],
            f"is not a parameter of scene {scene!r}; valid names: {', '.join(params)}")
    p = {k: v.default for k, v in params.items()}
    for k, v in overrides.items():
        if v is None and allow_none:
            p[k] = None
            continue
        if isinstance(v, (str, bytes, bool, np.bool_)):     # float("2") and float(True) pass
            raise ParameterError(k, v, f"must be a number, not {type(v).__name__}")
        try:
            p[k] = float(v)
        except (TypeError, ValueError):
            raise ParameterError(k, v, "must be a number") from None
        if not math.isfinite(p[k]):
            raise ParameterError(k, p[k], "must be finite (no NaN or infinity)")
    check_rules(params, p)
    return p


def build(name: str, law: str = None, law_options: dict = None, **overrides):
    """A built-in scene with the paper's parameters, overridden by symbol.

    Parameters
    ----------
    name : str
        A paper scene (:data:`SCENES`: ``"rattleback"``, ``"sleeping-top"``, ``"sphere"``,
        ``"rolling-disk"``, ...) or a contact engine scene
        (``multifric.contact.scenes.SCENES``: ``"stool"``, ``"tippe-top"``, ...; those
        take no ``law``).  ``multifric list`` lists them all with their parameters.
    law : str, optional
        Friction law name (``multifric.laws.REGISTRY``); default the scene's own
        (two-phase for the paper's).

    Returns
    -------
    Scene, or multifric.contact.ContactScene for a contact engine scene.
    law_options : dict, optional
        Further constructor arguments of the law, e.g.
        ``{"switch_at": "steps", "switch_step": 0.01}`` for the classical law.
    **overrides
        Paper symbols, e.g. ``eps_v=1e-7, u2=0.043``.

    Examples
    --------
    >>> sc = build("rattleback", law="rolling")
    >>> [round(v, 7) for v in sc.placements[0].velocity]
    [0.0007415, -0.0019559, 0.0869277]
    """
    if name not in SCENES:
        from .contact import scenes as _contact   # issue 9: the general contact engine
        if name in _contact.SCENES and law is None and not law_options:
            return _contact.build(name, **overrides)
        raise ParameterError("scene", name,
                             f"must be one of {', '.join(list(SCENES) + list(_contact.SCENES))}"
                             + (" (contact scenes take no law)" if name in _contact.SCENES else ""))
    spec = SCENES[name]
    p = _resolve(spec, overrides)
    return _assemble(spec, p, *_parts(spec, p, law, law_options))


def _parts(spec, p, law, law_options):
    """(law object, body or None) of a paper scene with the resolved parameters ``p``."""
    law_name = law or spec.default_law
    if law_options and law_name in LAWS:
        accepted = inspect.signature(LAWS[law_name].__init__).parameters
        for k, v in law_options.items():
            if k not in accepted:
                raise ParameterError(k, v, f"is not an option of the {law_name} law")
    lawobj = make_law(law_name, mu_s=p["mu_s"], mu_k=p["mu_k"], eps_v=p["eps_v"],
                      eps1=p["eps1"], eps2=p["eps2"], **(law_options or {}))
    if spec.body == "torus":
        return lawobj, None
    I = np.array([[p["I11"], 0.0, 0.0], [0.0, p["I22"], p["I23"]], [0.0, p["I23"], p["I33"]]])
    try:
        if spec.body == "ellipsoid":
            body = Ellipsoid(a=p["a"], b=p["b"], c=p["c"], h=p["h"], mass=p["M"], inertia=I)
        else:
            body = Sphere(radius=p["r"], h=p["h"], mass=p["M"], inertia=I)
    except ParameterError as e:
        if e.name != "inertia":
            raise
        # a rule of the whole matrix: say which parameters make it
        raise ParameterError("inertia", e.value, f"{e.rule} (the matrix of I11={p['I11']:g}, "
                             f"I22={p['I22']:g}, I33={p['I33']:g}, I23={p['I23']:g})") from None
    return lawobj, body


#: a paper scene's parameters that set only the initial state (:meth:`Scene.add`)
STATE_PARAMS = ("q1", "q2", "q3", "u1", "u2", "u3", "u4", "u5", "u6")


def _assemble(spec, p, lawobj, body) -> Scene:
    """The Scene of ``build`` from its resolved parameters, law and body."""
    name = spec.name
    if spec.body == "torus":
        sc = _rolling_disk(p, lawobj)
        sc.outputs = _OUTPUTS[name]
        return sc
    sc = Scene(g=p["g"], name=name)
    sc.params = {k: v for k, v in p.items()}
    sc.add(body, law=lawobj, q123_deg=(p["q1"], p["q2"], p["q3"]),
           omega=(p["u1"], p["u2"], p["u3"]), velocity=(p["u4"], p["u5"], p["u6"]), name=name)
    sc.outputs = _OUTPUTS[name]
    return sc


class Builder:
    """Many scenes of one built-in kind: ``Builder(name, law, law_options)(**overrides)``
    is ``build(name, law, law_options, **overrides)``.

    The body and law objects are made once for each set of the parameters that
    are not initial-state ones (:data:`STATE_PARAMS`: q1..q3, u1..u6) and shared
    by the scenes that differ only in their initial state (bodies and laws hold
    no state of a run), so a batch of runs over initial conditions does not
    rebuild them (:func:`multifric.simulate_many`, the sweep's workers).  The
    scenes are equal to ``build``'s: the same ``Scene.add`` with the same values.

    Examples
    --------
    >>> make = Builder("sphere")
    >>> a, b = make(u5=2.0), make(u5=3.0)
    >>> a.placements[0].body is b.placements[0].body, b.placements[0].velocity[1]
    (True, 3.0)
    """

    #: entries kept (a sweep over physical parameters makes one per run)
    MAX_CACHED = 64

    def __init__(self, name: str, law: str = None, law_options: dict = None):
        self.name, self.law = name, law
        self.law_options = dict(law_options) if law_options else None
        self._spec = SCENES.get(name)
        self._cache = {}

    def __call__(self, **overrides) -> Scene:
        spec = self._spec
        if spec is None:   # a contact scene (or a bad name): build says which
            return build(self.name, law=self.law, law_options=self.law_options, **overrides)
        p = _resolve(spec, overrides)
        state = STATE_PARAMS if spec.body != "torus" else ()
        key = tuple((k, p[k]) for k in p if k not in state)
        parts = self._cache.get(key)
        if parts is None:
            parts = _parts(spec, p, self.law, self.law_options)
            if len(self._cache) >= self.MAX_CACHED:
                self._cache.clear()
            self._cache[key] = parts
        return _assemble(spec, p, *parts)


# ---- scene outputs ---------------------------------------------------------
def _q1dot(res, t):
    """Spin rate q1-dot (eq. 18), rad/s, of body 0 at time t."""
    y = res.sol(t)
    # q2, q3 of rotation.euler123_from_C(rotation.quat_to_C(y[0:4])): only the first
    # row of C is needed (same operations, in plain floats: this runs 60 times a run)
    w, x, yy, z = (float(v) for v in y[0:4])
    n = 1.0 / math.sqrt(w * w + x * x + yy * yy + z * z)
    w *= n
    x *= n
    yy *= n
    z *= n
    c00, c01, c02 = 1 - 2 * (yy * yy + z * z), 2 * (x * yy - w * z), 2 * (x * z + w * yy)
    q2 = math.asin(min(1.0, max(-1.0, c02)))
    q3 = math.atan2(-c01, c00)
    u1, u2 = y[4], y[5]
    return (u1 * math.cos(q3) - u2 * math.sin(q3)) / math.cos(q2)


def _gradient(f, x):
    """``np.gradient(f, x)`` for 1-D float arrays of one length >= 2 (edge_order 1):
    numpy's operations in numpy's order (the same floats), without its generic
    set-up, which costs more than the arithmetic for a run's 1,001 samples (issue 13)."""
    dx = x[1:] - x[:-1]                 # np.diff
    out = np.empty_like(f)
    if (dx == dx[0]).all():             # numpy's reduction to a scalar spacing
        h = dx[0]
        out[1:-1] = (f[2:] - f[:-2]) / (2. * h)
        out[0] = (f[1] - f[0]) / h
        out[-1] = (f[-1] - f[-2]) / h
        return out
    dx1, dx2 = dx[0:-1], dx[1:]
    a = -(dx2) / (dx1 * (dx1 + dx2))
    b = (dx2 - dx1) / (dx1 * dx2)
    c = dx1 / (dx2 * (dx1 + dx2))
    out[1:-1] = a * f[:-2] + b * f[1:-1] + c * f[2:]
    out[0] = (f[1] - f[0]) / dx[0]
    out[-1] = (f[-1] - f[-2]) / dx[-1]
    return out


def _rattleback_outputs(res) -> dict:
    q1 = res.q1_deg
    out = {"q1_final_deg": float(q1[-1]), "q1_max_deg": float(q1.max()),
           "t_q1_max": float(res.t[int(q1.argmax())])}
    # first time q1-dot changes sign: sample, then bisect on the dense output
    qd = _gradient(res.q1_deg, res.t)
    s = np.sign(qd)
    idx = (s[1:] * s[:-1] < 0).nonzero()[0]
    if idx.size:
        a, b = res.t[max(idx[0] - 1, 0)], res.t[min(idx[0] + 2, res.t.size - 1)]
        from ._batch import spin_reversal_on
        tr = spin_reversal_on(res, float(a), float(b))   # the same bisection, compiled
        if tr is None:   # [a, b] not in one compiled dense piece: in Python
            fa = _q1dot(res, a)
            for _ in range(60):
                m = 0.5 * (a + b)
                fm = _q1dot(res, m)
                if fm * fa > 0:
                    a, fa = m, fm
                else:
                    b = m
            tr = 0.5 * (a + b)
        out["spin_reversal_t"] = tr
    else:
        out["spin_reversal_t"] = None
    law = res.system.laws[0]
    if math.isfinite(law.mu_s):
        # measured while sticking: None for a run that never stuck (the continuous law
        # has no stick phase; it read 0.0, as if no friction acted)
        stuck = any(getattr(ph, "name", None) == "stick" for seg in res.segments
                    for ph in seg.phases)
        out["max_Ft_over_tau1"] = res.max_cone_ratio * law.mu_s if stuck else None
    return out


def _top_outputs(res) -> dict:
    return {"delta_final_deg": float(res.delta_deg[-1, 0]),
            "delta_max_deg": float(np.max(res.delta_deg[:, 0])),
            "n_switches": sum(1 for e in res.events if e.from_phase != e.to_phase)}


def sphere_closed_form(scene_or_params) -> SphereSlipToRoll:
    """The closed form of sec. V for a sphere scene's parameters."""
    p = scene_or_params.params if isinstance(scene_or_params, Scene) else scene_or_params
    from .kinematics import C_from_q123_deg
    C = C_from_q123_deg((p["q1"], p["q2"], p["q3"]))
    w_n = C @ np.array([p["u1"], p["u2"], p["u3"]])
    return SphereSlipToRoll(g=p["g"], mu_k=p["mu_k"], radius=p["r"], mass=p["M"],
                            inertia=p["I22"], v0=(p["u5"], p["u6"]), omega0=tuple(w_n))


def _sphere_outputs(res) -> dict:
    cf = sphere_closed_form(res.scene_params)
    t_stick = next((e.t for e in res.events if e.to_phase == "stick"), None)
    out = {"slip_duration": t_stick, "slip_duration_exact": cf.slip_duration}
    if t_stick is not None:
        out["slip_duration_error_pct"] = 100.0 * abs(t_stick - cf.slip_duration) / cf.slip_duration
    d = res.x_contact[:, 0, :] - cf.contact_path(res.t)
    # np.linalg.norm(d, axis=1)'s arithmetic for two columns: sqrt(d2^2 + d3^2)
    dev = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])
    out["path_max_deviation_m"] = float(dev.max())
    return out


def _rolling_disk_outputs(res) -> dict:
    p = res.scene_params
    alpha, Omega, we = rolling_disk_state(res)
    a0 = math.radians(p["alpha"])
    e = res.energy
    return {"alpha_max_rel_dev": float(np.max(np.abs(alpha - a0)) / a0),
            "Omega_max_rel_dev": float(np.max(np.abs(Omega - p["Omega"])) / abs(p["Omega"])),
            "spin_max_rel_dev": float(np.max(np.abs(we - p["omega_e"])) / abs(p["omega_e"])),
            "energy_max_rel_drift": float(np.max(np.abs(e - e[0])) / abs(e[0])),
            "omega_e": p["omega_e"]}


_OUTPUTS = {"rattleback": _rattleback_outputs, "sleeping-top": _top_outputs,
            "sphere": _sphere_outputs, "rolling-disk": _rolling_disk_outputs}


def param_lines(params: dict) -> list:
    """``multifric list``'s rows of a scene's parameters: name, default, unit, description
    and the admitted values (:class:`Rule`), in columns as wide as the widest entry
    (at least 6 and 10 characters, the width every scene used to have)."""
    vals = {k: "rolling" if v.default is None else f"{v.default:g}" for k, v in params.items()}
    wk = max([6] + [len(k) for k in params])
    wv = max([10] + [len(x) for x in vals.values()])
    wu = max([8] + [len(v.unit) for v in params.values()])
    lines = []
    for k, v in params.items():
        rule = getattr(v, "rule", None)
        doc = v.doc if rule is None else f"{v.doc} [{rule.allowed(k)}]"
        lines.append(f"    {k:<{wk}} = {vals[k]:<{wv}} {v.unit:<{wu}} {doc}")
    return lines


def describe(name: str) -> str:
    """A table of a scene's parameters, values and units (``multifric list``)."""
    spec = SCENES[name]
    where = (f"{spec.section}, not in the paper" if spec.section.startswith("issue")
             else f"sec. {spec.section}")
    lines = [f"{name}  ({where}: {spec.doc}; t_end {spec.t_end:g} s, "
             f"body {spec.body}, default law {spec.default_law})"]
    lines += param_lines(spec.params)
    return "\n".join(lines)
