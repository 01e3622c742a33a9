import numpy as np
import pytest

from wetgranular.experiment import synthetic_observations, synthetic_stack, write_observations


@pytest.fixture(scope="session")
def stack2():
    return synthetic_stack((64, 64), period=2, cycles=8, frames_per_cycle=10, rng=2)


@pytest.fixture(scope="session")
def stack3():
    return synthetic_stack((64, 64), period=3, cycles=12, frames_per_cycle=6, rng=3)


@pytest.fixture
def obs_csv(tmp_path):
    p = tmp_path / "obs.csv"
    write_observations(synthetic_observations(rng=1), p)
    return p


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
