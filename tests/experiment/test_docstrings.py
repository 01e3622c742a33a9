import doctest
import importlib

import pytest

MODULES = [
    "wetgranular.experiment",
    "wetgranular.experiment.mobility",
    "wetgranular.experiment.strobe",
    "wetgranular.experiment.stability",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.failed == 0
    assert res.attempted > 0
