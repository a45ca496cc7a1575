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

__all__ = ["build", "Builder", "SCENES", "make_law", "ParamSpec", "describe"]


@dataclass(frozen=True)
class ParamSpec:
    default: object
    unit: str
    doc: str


def _common(mu_s, mu_k, eps_v):
    return {
        "g": ParamSpec(9.81, "m/s^2", "gravitational acceleration"),
        "M": ParamSpec(1.0, "kg", "mass"),
        "mu_s": ParamSpec(mu_s, "-", "static friction coefficient"),
        "mu_k": ParamSpec(mu_k, "-", "kinetic friction coefficient"),
        "eps_v": ParamSpec(eps_v, "m/s", "continuous-law speed (eq. 5)"),
        "eps1": ParamSpec(1e-6, "m/s", "classical law: slip -> stick below this speed"),
        "eps2": ParamSpec(2e-6, "m/s", "classical law: transition -> slip above this speed"),
    }


def _angles_speeds(q, u):
    d = {}
    for i, v in enumerate(q, 1):
        d[f"q{i}"] = ParamSpec(v, "deg", f"body-fixed 1-2-3 angle q{i} (eq. 8)")
    for i, v in enumerate(u[:3], 1):
        d[f"u{i}"] = ParamSpec(v, "rad/s", f"angular velocity . b{i} (eq. 16)")
    for i, v in enumerate(u[3:], 4):
        d[f"u{i}"] = ParamSpec(v, "m/s", f"mass-centre velocity . n{i - 3} (eq. 17)"
                               + ("; rolling constraint if None" if v is None else ""))
    return d


RATTLEBACK = {
    **_common(0.8, 0.8, 1e-5),
    "a": ParamSpec(0.02, "m", "semi-diameter along b1"),
    "b": ParamSpec(0.2, "m", "semi-diameter along b2"),
    "c": ParamSpec(0.03, "m", "semi-diameter along b3"),
    "h": ParamSpec(0.01, "m", "mass centre below the ellipsoid centre along b1"),
    "I11": ParamSpec(1.7e-3, "kg m^2", "central moment about b1"),
    "I22": ParamSpec(2.0e-4, "kg m^2", "central moment about b2"),
    "I33": ParamSpec(1.6e-3, "kg m^2", "central moment about b3"),
    "I23": ParamSpec(2.0e-5, "kg m^2", "central product of inertia b2 b3"),
    **_angles_speeds((0.0, 0.5, -0.5), (5.0, 0.0, 0.0, None, None, None)),
}

# Sec. IV.  The printed u6 ("u6 = 1.000 m ... -6.45e-4 m/s") is garbled in
# the source text.  The paper says u4..u6 "correspond to an initial sticking
# condition, v^{Bn} = 0"; eqs (25)-(27) at q = 0 with p = (h + s1) b1 =
# (h - r) b1 = -0.015 b1 m give u4 = u5 = 0 and u6 = -u2 (r - h)
# = -0.087 * 0.015 = -1.305e-3 m/s, which is what is used (derived, not read).
SLEEPING_TOP = {
    **_common(0.01, 0.009, 1e-5),
    "r": ParamSpec(0.01, "m", "radius of the spherical tip (a = b = c)"),
    "h": ParamSpec(-0.005, "m", "mass centre offset along -b1 (negative: above the tip centre)"),
    "I11": ParamSpec(5.0e-6, "kg m^2", "central moment about the symmetry axis b1"),
    "I22": ParamSpec(7.0e-6, "kg m^2", "central transverse moment"),
    "I33": ParamSpec(7.0e-6, "kg m^2", "central transverse moment"),
    "I23": ParamSpec(0.0, "kg m^2", "central product of inertia"),
    **_angles_speeds((0.0, 0.0, 0.0), (43.94, 0.087, 0.0, None, None, None)),
}

SPHERE = {
    **_common(0.33, 0.3, 1e-5),
    "r": ParamSpec(1.0, "m", "radius"),
    "h": ParamSpec(0.0, "m", "mass-centre offset from the centre along -b1"),
    "I11": ParamSpec(0.4, "kg m^2", "central moment"),
    "I22": ParamSpec(0.4, "kg m^2", "central moment"),
    "I33": ParamSpec(0.4, "kg m^2", "central moment"),
    "I23": ParamSpec(0.0, "kg m^2", "central product of inertia"),
    **_angles_speeds((0.0, 0.0, 0.0), (0.0, -7.0, 0.0, 0.0, 5.0, 0.0)),
}


# Issue 11: a torus (rounded-edge disk) in steady circular rolling; the spin
# follows from the steady-motion relation (docs/rolling_disk.md).
ROLLING_DISK = {
    # steady rolling needs |F_t| / tau1 = Omega V / g (docs/rolling_disk.md): about 1
    # at alpha = 40 deg, Omega = 3 rad/s; mu = 1.5 keeps the defaults inside the cone
    **_common(1.5, 1.5, 1e-5),
    "M": ParamSpec(0.1, "kg", "mass"),
    "R": ParamSpec(0.05, "m", "radius of the torus' centre circle (disk radius)"),
    "rho": ParamSpec(0.005, "m", "tube radius (rounded edge; 0: knife edge)"),
    "I11": ParamSpec(1.25e-4, "kg m^2", "central moment about the symmetry axis b1"),
    "I22": ParamSpec(6.25e-5, "kg m^2", "central diametral moment (I33 = I22)"),
    "alpha": ParamSpec(70.0, "deg", "inclination of the disk's plane to the ground (90: upright)"),
    "Omega": ParamSpec(3.0, "rad/s", "precession rate about the vertical"),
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
    return resolve_params(spec.name, spec.params, overrides, allow_none=True)


def resolve_params(scene: str, params: dict, overrides: dict, allow_none: bool = False) -> dict:
    """A scene's parameter values: defaults (``params[k].default``) with ``overrides``.

    One-line :class:`ParameterError` for an unknown name, a value that is not a
    number or not finite.  With ``allow_none``, an override ``None`` is kept
    (a paper scene's "rolling" initial speeds); shared by the paper's scenes and
    those of :mod:`multifric.contact`.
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
        try:
            p[k] = float(v)
        except (TypeError, ValueError):
            raise ParameterError(k, v, "must be a number") from None
        if not math.isfinite(p[k]):
            raise ParameterError(k, p[k], "must be finite (no NaN or infinity)")
    return p


def build(name: str, law: str = None, law_options: dict = None, **overrides) -> Scene:
    """A built-in scene with the paper's parameters, overridden by symbol.

    Parameters
    ----------
    name : str
        ``"rattleback"``, ``"sleeping-top"`` or ``"sphere"``.
    law : str, optional
        Friction law name (``multifric.laws.REGISTRY``); default two-phase.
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
    if spec.body == "ellipsoid":
        body = Ellipsoid(a=p["a"], b=p["b"], c=p["c"], h=p["h"], mass=p["M"], inertia=I)
    else:
        body = Sphere(radius=p["r"], h=p["h"], mass=p["M"], inertia=I)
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
        out["max_Ft_over_tau1"] = res.max_cone_ratio * law.mu_s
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


def describe(name: str) -> str:
    """A table of a scene's parameters, values and units (``multifric list``)."""
    spec = SCENES[name]
    lines = [f"{name}  (sec. {spec.section}: {spec.doc}; t_end {spec.t_end:g} s, "
             f"body {spec.body}, default law {spec.default_law})"]
    for k, v in spec.params.items():
        val = "rolling" if v.default is None else f"{v.default:g}"
        lines.append(f"    {k:<6} = {val:<10} {v.unit:<8} {v.doc}")
    return "\n".join(lines)
