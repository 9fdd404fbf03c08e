"""Shared test configuration: hypothesis profiles.

Two profiles, both without deadlines (solver runs take seconds, and their
time is measured in benchmarks/, never asserted):

- ``ci`` (default): few examples, derandomized, so that the whole suite
  stays fast and a CI run is reproducible;
- ``thorough``: many random examples (and hypothesis' example database, so
  that a failure is replayed first on the next run).

Select one with ``pytest --hypothesis-profile=thorough`` or with the
environment variable ``FLUTTERBENCH_HYPOTHESIS=thorough`` (the option wins).
"""
import os

import pytest
from hypothesis import HealthCheck, settings

PROFILE_ENV = "FLUTTERBENCH_HYPOTHESIS"

settings.register_profile(
    "ci", max_examples=4, deadline=None, derandomize=True, database=None, print_blob=True,
    suppress_health_check=[HealthCheck.too_slow])
settings.register_profile(
    "thorough", max_examples=60, deadline=None, print_blob=True,
    suppress_health_check=[HealthCheck.too_slow])

_profile = os.environ.get(PROFILE_ENV, "ci")
if _profile not in ("ci", "thorough"):
    raise pytest.UsageError(f"{PROFILE_ENV} must be 'ci' or 'thorough', got {_profile!r}")
settings.load_profile(_profile)


#: A straight deck in the TOML case-file format (no [damping] table): 240 m,
#: simply supported, 24 elements, B = 30 m.
DECK_TOML = """
name = "toml-deck"
[deck]
span = 240.0
elements = 24
supports = "simply-supported"
width = 30.0
[deck.section]
EI_vertical = 1.5e12
EI_lateral = 2.0e13
GJ = 3.0e11
mass = 1.6e4
mass_moment = 2.4e6
[aero]
air_density = 1.225
"""


@pytest.fixture
def deck_file(tmp_path):
    """``deck_file(damping=None)`` writes :data:`DECK_TOML`, with a
    ``[damping] ratio`` table if ``damping`` is given, and returns its path."""
    def write(damping=None):
        path = tmp_path / "deck.toml"
        path.write_text(DECK_TOML + (f"[damping]\nratio = {damping}\n" if damping else ""))
        return path
    return write
