"""Shared test set-up: the hypothesis profiles and the ``slow`` marker.

Profiles, chosen by the environment variable ``VIBROCONTACT_HYPOTHESIS_PROFILE``:

* ``default`` (when unset): today's budgets. 150 examples for a property test that does not set
  its own ``max_examples`` (tests that set one keep it), derandomised (the examples are a fixed
  function of the test, so CI runs are reproducible), no example database.
* ``slow``: 1000 examples for those tests, no deadline, also derandomised and without database.

The ``slow`` marker names the tests worth running with the larger budget (they also run, with
the default budget, in the ordinary suite)::

    VIBROCONTACT_HYPOTHESIS_PROFILE=slow .venv/bin/python -m pytest -m slow tests
"""
from __future__ import annotations

import os

import pytest
from hypothesis import settings

PROFILE_VARIABLE = "VIBROCONTACT_HYPOTHESIS_PROFILE"
PROFILES = {
    "default": dict(max_examples=150, derandomize=True, database=None),
    "slow": dict(max_examples=1000, deadline=None, derandomize=True, database=None),
}
for _name, _values in PROFILES.items():
    settings.register_profile(_name, **_values)

PROFILE = os.environ.get(PROFILE_VARIABLE, "default") or "default"
if PROFILE not in PROFILES:
    raise pytest.UsageError(f"{PROFILE_VARIABLE}={PROFILE!r}: use one of {', '.join(PROFILES)}")
settings.load_profile(PROFILE)


def pytest_configure(config):
    if any(line.split(":")[0].strip() == "slow" for line in config.getini("markers")):
        return  # registered in pyproject.toml already
    config.addinivalue_line(
        "markers", "slow: a property test worth a larger example budget; run these with "
                   f"{PROFILE_VARIABLE}=slow pytest -m slow")


def pytest_report_header(config):
    return f"hypothesis profile: {PROFILE} ({PROFILE_VARIABLE}), " \
           f"max_examples={settings.default.max_examples}"
