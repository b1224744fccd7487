"""Hypothesis profile `ci`, chosen when the environment sets CI (as `.ci/run` does): the same
examples in every run, so that a run on a clean clone is reproducible and a red one names a
case anyone can run again. Elsewhere each run draws afresh (hypothesis's default) and keeps
what failed in `.hypothesis/`; to hunt further, run a property test under several seeds
(`pytest tests/test_modes.py -k every_parameter --hypothesis-seed=N`)."""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
