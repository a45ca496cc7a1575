"""Test configuration: debug checks on, Hypothesis profiles.

``MULTIFRIC_DEBUG=1`` makes every simulation check, at each output sample,
that the state has no NaN, events are in time order and friction lies in
the cone of its phase.  ``MULTIFRIC_HYPOTHESIS=thorough`` selects a larger,
randomized Hypothesis profile than the (derandomized) CI default.
"""

import os

os.environ.setdefault("MULTIFRIC_DEBUG", "1")

from hypothesis import HealthCheck, settings  # noqa: E402

# Hypothesis (6.131 and later) mixes the literal constants of "local" modules --
# here multifric's own source, installed editable -- into the values it draws,
# so the derandomized CI examples would change with every edit of any multifric
# module and with which modules a test run happens to have imported (the same
# property drew different examples alone and in the full suite).  Keep them
# fixed: no local constants.  Guarded: a private hook that may move.
try:
    from hypothesis.internal.conjecture import providers as _hyp_providers
    if hasattr(_hyp_providers, "_get_local_constants"):
        _hyp_providers._get_local_constants = lambda: _hyp_providers._local_constants
except ImportError:  # pragma: no cover - older Hypothesis: no constant mining
    pass

# "ci" is derandomized: the same examples on every run, so CI is reproducible;
# "thorough" explores new random examples each time.
settings.register_profile("ci", max_examples=25, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("thorough", max_examples=300, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("MULTIFRIC_HYPOTHESIS", "ci"))
