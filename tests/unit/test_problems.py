"""A refused value names its parameter, the value and what is allowed, as fields a caller can read (not only as
text): the parameter table's checks, a scenario's ParameterError and the FMU host's logged error."""

import pickle

import pytest

from railrough.components.config.parameters import ParameterError
from railrough.components.config.scenario import load_parameters
from railrough.errors import Problem


def test_a_value_out_of_range_is_a_problem_with_its_parameter_value_and_range():
    with pytest.raises(ParameterError) as err:
        load_parameters(overrides={"pad.stiffness_N_m": -1.0, "contact.model": "hertz3d", "cell.bays": 2.5})
    by_key = {p.parameter: p for p in err.value.problems if isinstance(p, Problem)}
    pad = by_key["pad.stiffness_N_m"]
    assert pad.value == -1.0 and pad.allowed == "[1e6, 1e11]" and "outside the allowed range [1e6, 1e11]" in pad
    model = by_key["contact.model"]
    assert model.value == "hertz3d" and "steady2d" in model.allowed and "fastsim" in model.allowed
    bays = by_key["cell.bays"]
    assert bays.value == 2.5 and bays.allowed == "[1, 200]" and "expected an integer" in bays


def test_a_problem_is_still_its_text_and_survives_a_pickle():
    p = Problem("x = 3: outside the allowed range [0, 1]", "x", 3, "[0, 1]")
    assert p == "x = 3: outside the allowed range [0, 1]" and p.startswith("x = 3") and f"{p}" == str(p)
    back = pickle.loads(pickle.dumps(p))  # a problem raised in a dask worker reaches the client whole
    assert (back, back.parameter, back.value, back.allowed) == (p, "x", 3, "[0, 1]")
