import numpy as np
import pytest
from hypothesis import settings

# Property tests draw the same examples on every run (reproducible by construction) and
# write no example database into the tree.
settings.register_profile("polarsmc", derandomize=True, database=None, deadline=None,
                          max_examples=100)
settings.load_profile("polarsmc")

from polarsmc import Disturbance, simulate, scenarios


@pytest.fixture(scope="session")
def six():
    """The six scenarios of Table II with the package defaults (seed 0), 30 s each."""
    return simulate(scenarios(), seed=0, record_interval=0.01)


@pytest.fixture(scope="session")
def six_exact():
    from polarsmc import Options

    return simulate(scenarios(), seed=0, options=Options(derivative="exact"), record_interval=0.01)


@pytest.fixture
def rng():
    return np.random.default_rng(20040401)


NO_DIST = Disturbance(kind="none")
