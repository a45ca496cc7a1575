"""Test configuration: debug checks on, Hypothesis profiles.

``MULTIFRIC_DEBUG=1`` makes every simulation check, at each output sample,
that the state has no NaN, events are in time order and friction lies in
the cone of its phase.  ``MULTIFRIC_HYPOTHESIS=thorough`` selects a larger,
randomized Hypothesis profile than the (derandomized) CI default.
"""

import os

os.environ.setdefault("MULTIFRIC_DEBUG", "1")

from hypothesis import HealthCheck, settings  # noqa: E402

# "ci" is derandomized: the same examples on every run, so CI is reproducible;
# "thorough" explores new random examples each time.
settings.register_profile("ci", max_examples=25, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("thorough", max_examples=300, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("MULTIFRIC_HYPOTHESIS", "ci"))
