"""Closed-form solutions, kept apart from the engine and used by tests."""

from .sphere import SphereSlipToRoll

__all__ = ["SphereSlipToRoll"]
