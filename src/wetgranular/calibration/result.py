"""The outcome of a calibration: fitted value, uncertainty, residuals, report, preset."""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import bad_value
from ..model.params import Params
from .observed import ObservedEdges

__all__ = ["CalibrationResult"]

log = logging.getLogger(__name__)


def _json_float(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass
class CalibrationResult:
    """Outcome of :func:`calibrate`.

    Attributes
    ----------
    parameter : str
        Fitted parameter name (``bridge_volume`` or ``bridges_per_bead``).
    unit : str
        Its unit (``m^3`` or ``1``).
    value : float
        Fitted value (SI).
    uncertainty : float
        Standard uncertainty of ``value`` (SI); inf if the residuals do not depend on it.
    initial_value : float
        Value of the starting parameter set (SI).
    bounds : (float, float)
        Search interval (SI).
    params : Params
        The starting parameter set with the fitted value.
    observed : ObservedEdges
        The observations fitted.
    model_gamma : ndarray
        Model edge of each observed point at the fitted value (NaN: no such edge).
    residuals : ndarray
        ``model_gamma - observed gamma`` (Gamma, not divided by sigma; NaN where the model
        edge is NaN).
    rms : float
        Root mean square of the finite residuals (Gamma).
    n_points : int
        Number of observed points.
    n_used : int
        Points with a finite model edge at the fitted value and its two neighbours used for
        the derivative (they define the uncertainty).
    n_evaluations : int
        Model evaluations (one scan + bisection over all points each).
    at_bound : bool
        The fitted value lies at a bound of the search interval (the fit is not trustworthy;
        widen ``bounds``).
    options : dict
        Options of the fit (grid, tolerances, penalty).

    Examples
    --------
    >>> import wetgranular as wg
    >>> from wetgranular.calibration import ObservedEdges, calibrate, model_edge
    >>> p = wg.preset("A")
    >>> f, k, edge = [60.0, 60.0], [2, 2], ["lower", "upper"]
    >>> gamma = model_edge(p.replace(bridge_volume=1.6 * p.V_b), f, k, edge, [10.0, 12.0])
    >>> result = calibrate(p, ObservedEdges.from_arrays(f, gamma, k, edge), n_scan=7, tol=1e-2)
    >>> result.parameter, result.unit
    ('bridge_volume', 'm^3')
    >>> sorted(result.to_dict())[:4]
    ['at_bound', 'bounds', 'derived', 'initial_value']
    """

    parameter: str
    unit: str
    value: float
    uncertainty: float
    initial_value: float
    bounds: tuple[float, float]
    params: Params
    observed: ObservedEdges
    model_gamma: np.ndarray
    residuals: np.ndarray
    rms: float
    n_points: int
    n_used: int
    n_evaluations: int
    at_bound: bool
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def relative_uncertainty(self) -> float:
        """Uncertainty over value (dimensionless)."""
        return self.uncertainty / self.value if self.value else math.inf

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (non-finite numbers become ``null``)."""
        points = self.observed.to_records()
        for rec, mg, r in zip(points, self.model_gamma, self.residuals, strict=True):
            rec["model_gamma"] = _json_float(mg)
            rec["residual"] = _json_float(r)
        return {
            "parameter": self.parameter,
            "unit": self.unit,
            "value": self.value,
            "uncertainty": _json_float(self.uncertainty),
            "relative_uncertainty": _json_float(self.relative_uncertainty),
            "initial_value": self.initial_value,
            "bounds": [self.bounds[0], self.bounds[1]],
            "rms": _json_float(self.rms),
            "n_points": self.n_points,
            "n_used": self.n_used,
            "n_evaluations": self.n_evaluations,
            "at_bound": self.at_bound,
            "derived": {"V_b": self.params.V_b, "s_c": self.params.s_c},
            "options": dict(self.options),
            "source": self.observed.source or None,
            "points": points,
        }

    def to_json(self, indent: int | None = 2) -> str:
        """:meth:`to_dict` as a JSON string."""
        return json.dumps(self.to_dict(), indent=indent)

    def summary(self) -> str:
        """Human-readable multi-line report (value, uncertainty, residuals)."""
        lines = [
            f"{self.parameter} = {self.value:.6g} +- {self.uncertainty:.3g} {self.unit} "
            f"(initial {self.initial_value:.6g}, ratio {self.value / self.initial_value:.4g})",
            f"V_b = {self.params.V_b:.6g} m^3, s_c = {self.params.s_c:.6g} m",
            f"rms residual = {self.rms:.4g} (Gamma), {self.n_used}/{self.n_points} points used, "
            f"{self.n_evaluations} model evaluations",
        ]
        if self.at_bound:
            lines.append("warning: the fitted value is at a bound of the search interval")
        lines.append(
            f"{'line':>5} {'f_Hz':>8} {'k':>3} {'edge':>5} {'class':>5} {'gamma_obs':>10} "
            f"{'gamma_model':>11} {'residual':>9}"
        )
        o = self.observed
        for i in range(len(o)):
            lines.append(
                f"{o.line[i] or i:>5} {o.f[i]:>8.4g} {o.periodicity[i]:>3} {o.edge[i]:>5} "
                f"{o.orbit_class[i] or '-':>5} {o.gamma[i]:>10.4f} {self.model_gamma[i]:>11.4f} "
                f"{self.residuals[i]:>+9.4f}"
            )
        return "\n".join(lines)

    def write_preset(
        self, path: str | Path, *, name: str | None = None, description: str | None = None
    ) -> Path:
        """Write the fitted parameter set as a preset TOML file (atomically).

        Parameters
        ----------
        path : str or Path
            Destination ``.toml`` file (its folder must exist).
        name : str, optional
            Preset name written in the file (default: the file stem).
        description : str, optional
            Description (default: the fitted value, uncertainty and source).

        Returns
        -------
        Path
            The written file.

        Raises
        ------
        InputError
            If the folder does not exist, the path is a folder, or the file cannot be written.
        """
        from ..model.presets import write_preset

        path = Path(path)
        if description is None:
            src = f" from {Path(self.observed.source).name}" if self.observed.source else ""
            description = (
                f"calibrated{src}: {self.parameter} = {self.value:.6g} +- "
                f"{self.uncertainty:.3g} {self.unit}, rms {self.rms:.3g}"
            )
        if path.is_dir():
            raise bad_value("write_preset", str(path), "a file path, not a folder")
        try:
            write_preset(
                path,
                self.params,
                name=(name or path.stem).replace('"', "'"),
                description=description.replace('"', "'"),
            )
        except OSError as exc:
            raise bad_value(
                "write_preset", str(path), f"a writable file ({exc.strerror})"
            ) from None
        log.info("wrote fitted preset %s", path)
        return path
