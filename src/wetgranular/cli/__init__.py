"""Command-line interface (typer).

Each capability registers its commands from its own module:
``model_cmds`` (params, point, trajectory), ``sweep_cmds`` (diagram, boundaries, collapse,
calibrate, reproduce), ``experiment_cmds`` (stability, compare, mobility, strobe, accel, melt,
synth), ``pattern_cmds`` (pattern) and ``explore_cmds`` (explore).  Bad input is reported
as one line on stderr with exit code 2 (see :func:`wetgranular.cli._common.main`).
"""

from __future__ import annotations

from . import (  # noqa: F401
    design_cmds,
    experiment_cmds,
    explore_cmds,
    model_cmds,
    pattern_cmds,
    sweep_cmds,
)
from ._common import app, main, run

# isort: split
from . import bifurcation_cmds  # noqa: F401,E402

# isort: split
from . import lattice_cmds  # noqa: F401,E402

# isort: split
from . import dem_cmds  # noqa: F401,E402

__all__ = ["app", "main", "run"]
