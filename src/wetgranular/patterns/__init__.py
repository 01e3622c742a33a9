"""Patterns: the k:1 resonantly forced complex Ginzburg-Landau medium in a round container.

The periodicity k the layer locks to (:func:`wetgranular.periodicity`) decides the pattern
(:doc:`/guide/patterns`): standing labyrinths of Ising kinks for k = 2, rotating three-armed
spirals for k = 3.  This package solves

    dA/dt = (mu + i nu) A + (1 + i alpha) lap A - (1 + i beta)|A|^2 A + gamma conj(A)^(k-1)

with exponential time differencing (:mod:`.solver`) in a circular container
(:mod:`.container`), analyses domains, kinks and spiral tips (:mod:`.analysis`), renders
stroboscopic frames and synthetic camera images (:mod:`.render`) and writes them
(:mod:`.io`).  See :doc:`/guide/patterns`.

Examples
--------
>>> from wetgranular.patterns import PatternParams, Solver
>>> p = PatternParams.default(2, grid_size=32, box=16.0, radius="none", t_end=1.0)
>>> s = Solver(p)
>>> s.run(1.0)
>>> s.field.shape
(32, 32)
"""

from __future__ import annotations

from .analysis import (
    PatternAnalyzer,
    TipTracker,
    front_length,
    front_mask,
    front_normal_velocity,
    label_domains,
    locked_phase_offset,
    phase_singularities,
    uniform_states,
)
from .link import ModelLink, k_from_model
from .params import DEFAULTS, PatternParams
from .render import camera_image, camera_images, strobe_frame, strobe_frames
from .run import PatternResult, simulate, strobe_figure, write_outputs
from .solver import Solver, initial_condition

__all__ = [
    "DEFAULTS",
    "PatternParams",
    "Solver",
    "initial_condition",
    "simulate",
    "write_outputs",
    "strobe_figure",
    "PatternResult",
    "PatternAnalyzer",
    "TipTracker",
    "uniform_states",
    "locked_phase_offset",
    "label_domains",
    "front_mask",
    "front_length",
    "front_normal_velocity",
    "phase_singularities",
    "strobe_frame",
    "strobe_frames",
    "camera_image",
    "camera_images",
    "ModelLink",
    "k_from_model",
]
