"""Shared pytest configuration: hypothesis profiles.

Profiles (select with ``HYPOTHESIS_PROFILE=<name>``; the default is ``ci``):

- ``ci``: modest ``max_examples`` so the whole suite stays fast on a 2-core runner;
  no deadline (shared CI machines have noisy timings, which would make deadlines flaky).
- ``thorough``: many more examples, for a local hunt for edge cases.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    max_examples=40,
    deadline=None,
    database=None,  # no .hypothesis/ folder left in the checkout
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("thorough", max_examples=1000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
