import os

import pytest
from hypothesis import settings

import gearsim

settings.register_profile("ci", max_examples=25, deadline=None)
settings.register_profile("dev", max_examples=100, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(scope="session")
def paper_pair() -> gearsim.GearPair:
    return gearsim.GearPair.paper()
