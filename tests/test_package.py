"""The package namespace: lazy names are listed by dir() and work as attributes."""

from __future__ import annotations

import subprocess
import sys

import pytest

import wetgranular as wg

LAZY = ("periodicity", "diagram", "boundaries", "trajectory", "calibration", "experiment")


def test_dir_lists_the_lazy_names():
    names = dir(wg)
    for name in LAZY + ("patterns", "PointResult", "Trajectory", "InputError", "preset"):
        assert name in names, name
    assert names == sorted(names)


def test_lazy_names_are_attributes():
    assert wg.calibration.calibrate.__module__ == "wetgranular.calibration.fit"
    assert wg.calibration.model_edge is wg.calibration.fit.model_edge
    assert callable(wg.periodicity)
    assert callable(wg.trajectory)
    assert wg.boundaries.__module__ == "wetgranular.sweep.regions"
    assert wg.diagram.__module__ == "wetgranular.sweep.diagram"
    assert wg.patterns.PatternParams.__name__ == "PatternParams"
    assert hasattr(wg.experiment, "__path__")


def test_unknown_attribute_raises_attribute_error():
    with pytest.raises(AttributeError, match="no_such_name"):
        wg.no_such_name  # noqa: B018


def test_import_stays_lazy():
    code = (
        "import sys, wetgranular as wg; dir(wg); "
        "print(any(m.startswith('wetgranular.' + n) for m in sys.modules "
        "for n in ('calibration', 'experiment', 'patterns', 'model.point', 'sweep')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
