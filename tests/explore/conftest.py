import numpy as np
import pytest

import wetgranular as wg

#: Screenshots written by the browser tests in this run (printed in the terminal summary).
ARTEFACTS: list[str] = []


def pytest_terminal_summary(terminalreporter):
    if ARTEFACTS:
        terminalreporter.write_sep("-", "explorer browser test screenshots")
        for p in ARTEFACTS:
            terminalreporter.write_line(p)


@pytest.fixture(scope="session")
def small():
    """Instant-rupture preset A on a small grid crossing class I and class II regions."""
    params = wg.preset("A", rupture="instant")
    f = np.linspace(30.0, 90.0, 7)
    gamma = np.linspace(5.0, 25.0, 11)
    return params, f, gamma


@pytest.fixture(scope="session")
def small_ds(small):
    params, f, gamma = small
    return wg.diagram(params, f, gamma, progress=False)


@pytest.fixture(autouse=True)
def _fresh_cache():
    """Each test computes its own diagrams (the sessions share a cache of full diagrams)."""
    from wetgranular.explore import session

    session._CACHE.clear()
    yield
    session._CACHE.clear()
