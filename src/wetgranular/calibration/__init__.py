"""Calibration of a model parameter against observed periodicity boundaries.

The liquid bridge volume V_b is not known from experiment.  Given observed boundary points
of the periodicity regions (a CSV, see :func:`read_observed_edges` and :doc:`/guide/calibration`),
:func:`calibrate` fits one model parameter (``bridge_volume`` by default, or
``bridges_per_bead``) by least squares over the model-computed edges of
:func:`~wetgranular.calibration.fit.model_edge`, and reports the fitted value with a standard
uncertainty and the residuals.

The package has three parts: :mod:`.observed` (the observations, their one validator and the
CSV reader), :mod:`.fit` (objective, scan, Brent, smoothing, uncertainty and
:func:`calibrate`) and :mod:`.result` (:class:`CalibrationResult`).

Definitions chosen here (documented in :doc:`/guide/calibration`):

* The **model edge** of an observed point (f, Gamma_obs, k, lower/upper [, class]) is found
  on a 1-D Gamma grid at f: the maximal runs of consecutive cells whose attractor periodicity
  is k (and, when the class is given, whose lid contact matches it) are located, the run whose
  lower (upper) grid boundary is closest to Gamma_obs is chosen, and its boundary is refined by
  bisection on the model.  No such run, or a chosen run that reaches the end of the Gamma
  range, gives NaN.
* **Residual** = model edge - observed Gamma, divided by the point's ``sigma`` (1 when the
  column is absent).  A NaN model edge counts as a residual of ``nan_penalty`` sigmas.
* The fit is done in log space of the parameter: a coarse scan over the bounds, a bounded
  Brent minimisation of the sum of squares around the best scan point, then a parabola over a
  five-point stencil that smooths the small-scale roughness of the sum of squares.
* The **standard uncertainty** is sqrt(s^2 / sum(J^2)) in log space (J: derivative of the
  weighted residuals, per point the median of the pairwise slopes over the stencil;
  s^2 = sum(r^2) / (N - 1), the residual variance), propagated to the parameter as
  value * sigma_log.
"""

from __future__ import annotations

from .fit import CALIBRATION_PARAMETERS, calibrate, model_edge
from .observed import OPTIONAL_COLUMNS, REQUIRED_COLUMNS, ObservedEdges, read_observed_edges
from .result import CalibrationResult

__all__ = [
    "CALIBRATION_PARAMETERS",
    "REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "ObservedEdges",
    "CalibrationResult",
    "read_observed_edges",
    "model_edge",
    "calibrate",
]
