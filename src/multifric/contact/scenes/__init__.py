"""Built-in contact scenes (issues 9 and 10), one file each, parameters by symbol.

``build(name, **overrides)`` returns a :class:`~multifric.contact.ContactScene`
whose ``outputs(res)`` compares the run with the scene's closed form.
Angles are in degrees, like the paper scenes' q1..q3.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...errors import ParameterError
from . import hopping_sphere, incline_sphere, ladder, stool, tippe_top
from . import billiards, bouncing_ball, newtons_cradle, superball  # issue 10: impacts

__all__ = ["SCENES", "build", "describe", "Param"]


@dataclass(frozen=True)
class Param:
    default: float
    unit: str
    doc: str


SCENES = {m.NAME: m for m in (incline_sphere, stool, ladder, hopping_sphere, tippe_top)}
SCENES.update({m.NAME: m for m in (bouncing_ball, superball, billiards,
                                       newtons_cradle)})  # issue 10: impact scenes
from . import eulers_disk  # noqa: E402  issue 11: rolling resistance, the torus part
SCENES[eulers_disk.NAME] = eulers_disk


def build(name: str, **overrides):
    """A built-in contact scene with its defaults overridden by symbol (one-line errors)."""
    if name not in SCENES:
        raise ParameterError("scene", name, f"must be one of {', '.join(SCENES)}")
    mod = SCENES[name]
    from ...scenes import resolve_params
    p = resolve_params(name, mod.params(), overrides)
    sc = mod.build(p)
    sc.params = p
    sc.outputs = mod.outputs
    sc.t_end = mod.T_END
    return sc


def describe(name: str) -> str:
    mod = SCENES[name]
    lines = [f"{name}  (contact engine, multifric.contact: {mod.DOC}; t_end {mod.T_END:g} s)"]
    for k, v in mod.params().items():
        lines.append(f"    {k:<6} = {v.default:<10g} {v.unit:<8} {v.doc}")
    return "\n".join(lines)
