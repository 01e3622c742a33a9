"""The Examples sections of the model-side modules run as doctests."""

import doctest
import importlib

import pytest

MODULES = [
    "wetgranular.params",
    "wetgranular.presets",
    "wetgranular.model",
    "wetgranular.theory",
    "wetgranular.reference",
]


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.failed == 0
