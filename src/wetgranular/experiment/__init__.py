"""Experiment analysis: observations, camera images, accelerometer traces.

Observations to stability diagrams, camera images to mobility maps and periodicity,
transitions from images and the accelerometer, model against experiment.

Examples
--------
>>> import numpy as np
>>> from wetgranular.experiment import mobility_map, strobe_period, synthetic_stack
>>> s = synthetic_stack(period=3, cycles=12, rng=0)
>>> strobe_period(s.strobe(0))[0]
3
>>> mobility_map(s.frames[0], s.frames[1], s.bead_px).shape
(92, 92)
"""

from __future__ import annotations

from .accel import DriveFit, fit_drive, gas_transition, load_trace
from .compare import Comparison, ModelBoundary, compare, model_class2_boundaries, plot_compare
from .frames import FrameSource
from .images import (
    ArraySource,
    FolderSource,
    GeneratorSource,
    NpySource,
    TiffSource,
    VideoSource,
    open_frames,
)
from .mobility import mobility_map, mobility_map_numpy, mobility_map_reference, mobility_stack
from .observations import (
    DIRECTIONS,
    STATES,
    Observations,
    Sweep,
    load_observations,
    parse_observations,
    write_observations,
)
from .stability import Boundary, StabilityDiagram, plot_stability, stability_diagram
from .strobe import cycle_average, lag_differences, strobe_frames, strobe_period
from .synthetic import (
    PLANTED_BOUNDARIES,
    SyntheticStack,
    planted_range,
    synthetic_accel_sweep,
    synthetic_accel_trace,
    synthetic_melting,
    synthetic_observations,
    synthetic_stack,
)
from .transitions import Transition, detect_jump, melting_indicator, melting_transition

__all__ = [
    "STATES",
    "DIRECTIONS",
    "Sweep",
    "Observations",
    "load_observations",
    "parse_observations",
    "write_observations",
    "Boundary",
    "StabilityDiagram",
    "stability_diagram",
    "plot_stability",
    "FrameSource",
    "ArraySource",
    "NpySource",
    "TiffSource",
    "FolderSource",
    "VideoSource",
    "GeneratorSource",
    "open_frames",
    "mobility_map",
    "mobility_map_reference",
    "mobility_map_numpy",
    "mobility_stack",
    "strobe_period",
    "lag_differences",
    "cycle_average",
    "strobe_frames",
    "Transition",
    "detect_jump",
    "melting_indicator",
    "melting_transition",
    "DriveFit",
    "load_trace",
    "fit_drive",
    "gas_transition",
    "Comparison",
    "ModelBoundary",
    "compare",
    "model_class2_boundaries",
    "plot_compare",
    "PLANTED_BOUNDARIES",
    "planted_range",
    "synthetic_observations",
    "SyntheticStack",
    "synthetic_stack",
    "synthetic_melting",
    "synthetic_accel_trace",
    "synthetic_accel_sweep",
]
