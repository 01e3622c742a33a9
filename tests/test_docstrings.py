"""The Examples sections of the public modules run as doctests (each module has some)."""

import doctest
import importlib

import pytest

MODULES = [
    "wetgranular.params",
    "wetgranular.presets",
    "wetgranular.model",
    "wetgranular.theory",
    "wetgranular.reference",
    "wetgranular.experiment",
    "wetgranular.experiment.mobility",
    "wetgranular.experiment.strobe",
    "wetgranular.experiment.stability",
    "wetgranular.patterns",
    "wetgranular.patterns.params",
    "wetgranular.explore",
    "wetgranular.explore.fields",
    "wetgranular.explore.session",
    "wetgranular.explore.figures",
    "wetgranular.explore.app",
    "wetgranular.explore.server",
]


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.failed == 0
    assert res.attempted > 0
