import numpy as np
import pytest

from fishbeam.reference.swimmer import SwimmerParameters, reference_dataset, simulate_swimmer


@pytest.fixture(scope="session")
def swimmer():
    """A reference swimmer (1000 steps per cycle) and its parameters, shared by tests."""
    p = SwimmerParameters(steps_per_cycle=1000)
    ref = reference_dataset(p, simulate_swimmer(p))
    ref.attrs["frequency"] = p.frequency
    return p, ref
