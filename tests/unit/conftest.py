"""Fixtures of the unit tests: the track of the paper's Table 1."""

import pytest


@pytest.fixture(scope="module")
def model():
    """The track model of the default parameter set (Table 1)."""
    from railrough.components.config.scenario import load_parameters
    from railrough.components.track.model import TrackModel

    return TrackModel.from_parameters(load_parameters())
