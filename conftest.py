"""Shared by every test the suite collects, the doctests of the package included: each test's
figures are closed after it, so the docstring examples that draw (dozens of them) never pile
up past matplotlib's 20-open-figures warning, which the suite turns into an error."""

import sys

import pytest


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")
