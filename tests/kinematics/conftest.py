"""Fixtures of the kinematics tests: the known-truth trial of ``sagittal_factory``, its result."""

import pytest
from sagittal_factory import _run, make_trial


@pytest.fixture(scope="module")
def trial():
    return make_trial()


@pytest.fixture(scope="module")
def result(trial):
    return _run(*trial[:3])
