import os

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def preset_a():
    import wetgranular as wg

    return wg.preset("A")
