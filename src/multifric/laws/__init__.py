"""Friction laws: the abstract :class:`FrictionLaw` and its implementations.

To add a law, write one file with a :class:`FrictionLaw` subclass and add it
to :data:`REGISTRY` (the CLI's ``--law`` names).
"""

from .base import EventSpec, FrictionLaw, Phase
from .classical import ClassicalKaneLevinson
from .continuous import Continuous
from .coulomb_two_phase import CoulombTwoPhase
from .rolling import Rolling
from .two_phase import TwoPhase

#: CLI name -> FrictionLaw subclass
REGISTRY = {"rolling": Rolling, "continuous": Continuous, "two-phase": TwoPhase,
            "classical": ClassicalKaneLevinson, "coulomb-two-phase": CoulombTwoPhase}

__all__ = ["FrictionLaw", "Phase", "EventSpec", "Rolling", "Continuous", "TwoPhase", "ClassicalKaneLevinson",
           "CoulombTwoPhase", "REGISTRY"]
