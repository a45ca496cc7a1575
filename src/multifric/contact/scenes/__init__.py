"""Built-in contact scenes (issues 9 and 10), one file each, parameters by symbol.

``build(name, **overrides)`` returns a :class:`~multifric.contact.ContactScene`
whose ``outputs(res)`` compares the run with the scene's closed form.
Angles are in degrees, like the paper scenes' q1..q3 (except tippe-top's theta0, in rad).

Each parameter's admitted values are its :class:`~multifric.scenes.Rule` (``Param.rule``,
shown by ``multifric list``); a scene module's ``check(p, given)``, if any, holds the
rules that join parameters (``given``: the names the user set).  Both run before
anything is built, and raise a one-line ParameterError naming the parameter as given.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...errors import ParameterError
from ...scenes import Rule
from . import hopping_sphere, incline_sphere, ladder, stool, tippe_top
from . import billiards, bouncing_ball, newtons_cradle, superball  # issue 10: impacts

__all__ = ["SCENES", "build", "describe", "Param", "check_mu", "check_unused"]


@dataclass(frozen=True)
class Param:
    default: float
    unit: str
    doc: str
    #: the values it admits (checked by ``build``); None: any finite number
    rule: Rule = None


SCENES = {m.NAME: m for m in (incline_sphere, stool, ladder, hopping_sphere, tippe_top)}
SCENES.update({m.NAME: m for m in (bouncing_ball, superball, billiards,
                                       newtons_cradle)})  # issue 10: impact scenes
from . import eulers_disk  # noqa: E402  issue 11: rolling resistance, the torus part
SCENES[eulers_disk.NAME] = eulers_disk


def check_mu(p, given, mu_s="mu_s", mu_k="mu_k") -> None:
    """``mu_k <= mu_s``, naming the one the user set (both: mu_k)."""
    from ...scenes import blame
    if p[mu_k] > p[mu_s]:
        if blame(given, mu_k, mu_s) == mu_k:
            raise ParameterError(mu_k, p[mu_k], f"must be <= {mu_s} = {p[mu_s]:g}")
        raise ParameterError(mu_s, p[mu_s], f"must be >= {mu_k} = {p[mu_k]:g}")


def check_unused(p, given, names, flag, value, why) -> None:
    """A parameter the user set that the scene would ignore (``p[flag] == value``)."""
    if p[flag] == value:
        for k in names:
            if k in given:
                raise ParameterError(k, p[k], f"is not used with {flag}={value:g} ({why})")


def build(name: str, **overrides):
    """A built-in contact scene with its defaults overridden by symbol (one-line errors)."""
    if name not in SCENES:
        raise ParameterError("scene", name, f"must be one of {', '.join(SCENES)}")
    mod = SCENES[name]
    from ...scenes import resolve_params
    p = resolve_params(name, mod.params(), overrides)     # and each parameter's Rule
    check = getattr(mod, "check", None)
    if check is not None:                                 # the rules joining parameters
        check(p, frozenset(overrides))
    sc = mod.build(p)
    sc.params = p
    sc.outputs = mod.outputs
    sc.t_end = mod.T_END
    return sc


def describe(name: str) -> str:
    from ...scenes import param_lines
    mod = SCENES[name]
    lines = [f"{name}  (contact engine, multifric.contact: {mod.DOC}; t_end {mod.T_END:g} s)"]
    lines += param_lines(mod.params())
    return "\n".join(lines)
