"""The Examples sections of the public modules run as doctests (each module has some)."""

import doctest
import importlib
import inspect

import pytest

MODULES = [
    "wetgranular.sweep.orbits",
    "wetgranular.experiment.accel",
    "wetgranular.calibration.fit",
    "wetgranular.calibration.observed",
    "wetgranular.calibration.result",
    "wetgranular.model.params",
    "wetgranular.model.presets",
    "wetgranular.model.published",
    "wetgranular.apps.reproduce",
    "wetgranular.model.point",
    "wetgranular.sweep.regions",
    "wetgranular.sweep.diagram",
    "wetgranular.sweep.blocks",
    "wetgranular.sweep.store",
    "wetgranular.sweep.distributed",
    "wetgranular.model.theory",
    "wetgranular.model.reference",
    "wetgranular.experiment",
    "wetgranular.experiment.mobility",
    "wetgranular.experiment.strobe",
    "wetgranular.experiment.stability",
    "wetgranular.experiment.timing",
    "wetgranular.experiment.cameras",
    "wetgranular.patterns",
    "wetgranular.patterns.params",
    "wetgranular.patterns.analysis",
    "wetgranular.patterns.container",
    "wetgranular.patterns.io",
    "wetgranular.patterns.link",
    "wetgranular.patterns.render",
    "wetgranular.patterns.run",
    "wetgranular.patterns.solver",
    "wetgranular.explore",
    "wetgranular.explore.fields",
    "wetgranular.explore.session",
    "wetgranular.explore.figures",
    "wetgranular.explore.app",
    "wetgranular.explore.server",
    "wetgranular.dem",
    "wetgranular.dem.config",
    "wetgranular.dem.analysis",
    "wetgranular.dem.script",
    "wetgranular.dem.runner",
    "wetgranular.dem.run",
    "wetgranular.dem.compare",
]


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.failed == 0
    assert res.attempted > 0


#: Modules in which every public function and class (every one in ``__all__``, also those
#: imported from elsewhere) has an Examples section; the doctests above run them.
FULLY_COVERED = [
    "wetgranular.sweep.orbits",
    "wetgranular.experiment.accel",
    "wetgranular.calibration",
    "wetgranular.calibration.fit",
    "wetgranular.calibration.observed",
    "wetgranular.calibration.result",
    "wetgranular.model.point",
    "wetgranular.sweep.regions",
    "wetgranular.sweep.diagram",
    "wetgranular.sweep.blocks",
    "wetgranular.sweep.store",
    "wetgranular.sweep.distributed",
    "wetgranular.patterns.analysis",
    "wetgranular.patterns.container",
    "wetgranular.patterns.io",
    "wetgranular.patterns.link",
    "wetgranular.patterns.render",
    "wetgranular.patterns.run",
    "wetgranular.patterns.solver",
    "wetgranular.patterns.params",
    "wetgranular.patterns",
]


@pytest.mark.parametrize("name", FULLY_COVERED)
def test_every_public_function_and_class_has_examples(name):
    mod = importlib.import_module(name)
    public = [getattr(mod, n) for n in mod.__all__]
    objects = [o for o in public if inspect.isfunction(o) or inspect.isclass(o)]
    assert objects
    missing = [o.__name__ for o in objects if "Examples\n---" not in (inspect.getdoc(o) or "")]
    assert not missing, f"{name}: no Examples section in {missing}"
