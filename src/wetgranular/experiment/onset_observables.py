"""Observed pattern onsets placed on the model's orbit observables (issue 13, section 4).

For every observed onset (lowest Gamma at which standing waves or spirals are seen, per
frequency and sweep direction, from :func:`~wetgranular.experiment.stability.stability_diagram`)
the model is run the way that sweep was run: Gamma stepped in the observation's direction
(``up``: from 0, ``down``: from ``gamma_max``) along the observed frequency with each cell
starting from the final state of the previous one, and the observables of the attractor it
reaches at the onset Gamma are reported (lid impact velocity, dissipated energy, ...), so a
user can test whether pattern onset follows an energy threshold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.errors import bad_value
from .observations import Observations
from .stability import stability_diagram

__all__ = ["OnsetObservables", "onset_observables", "load_params"]

#: Periodicity locked by each pattern state (as in :mod:`.compare`).
_PATTERNS = ("standing_waves", "spirals")


def load_params(name):
    """A :class:`~wetgranular.model.params.Params` as given, or the preset of that name."""
    from ..model.params import Params
    from ..model.presets import preset

    if isinstance(name, Params):
        return name
    return preset(str(name))


@dataclass(frozen=True)
class OnsetObservables:
    """The model's observables at one observed onset.

    Attributes
    ----------
    preset : str
        Parameter set of the experiment.
    state : str
        ``standing_waves`` or ``spirals``.
    direction : str
        Sweep direction of the observation (and of the model's continuation).
    f, gamma : float
        Frequency (Hz) and observed onset Gamma.
    model_state : str
        State of the model's attractor there; ``model_period`` its period (None if none).
    observables : dict
        :data:`wetgranular.model.attractors.OBSERVABLES` in SI (None where not defined).
    """

    preset: str
    state: str
    direction: str
    f: float
    gamma: float
    model_state: str
    model_period: int | None
    observables: dict

    def to_dict(self) -> dict:
        """JSON-ready dictionary."""
        return {
            "preset": self.preset,
            "state": self.state,
            "direction": self.direction,
            "f": self.f,
            "gamma": self.gamma,
            "model_state": self.model_state,
            "model_period": self.model_period,
            **self.observables,
        }


def _path(gamma: float, direction: str, step: float, gamma_max: float) -> np.ndarray:
    if direction == "up":
        return np.append(np.arange(0.0, gamma - 1e-9, step), gamma)
    top = max(gamma_max, gamma)
    return np.append(gamma, np.arange(gamma + step, top + 1e-9, step))


#: Bytes per value of a model continuation: its kernel record and the results kept per cell.
VALUE_BYTES = 1400


def _path_size(gamma: float, direction: str, step: float, gamma_max: float) -> float:
    """Number of values :func:`_path` returns, without building it."""
    if direction == "up":
        return math.ceil(max(gamma - 1e-9, 0.0) / step) + 1.0
    return math.floor((max(gamma_max, gamma) + 1e-9 - gamma) / step) + 1.0


def onset_observables(
    obs: Observations,
    *,
    experiment_preset: str = "A",
    step: float = 0.05,
    gamma_max: float = 40.0,
    force: bool = False,
) -> list[OnsetObservables]:
    """The model's observables at every observed pattern onset (see the module docstring).

    Parameters
    ----------
    obs : Observations
        Observation table (``direction`` column: up or down).
    experiment_preset : str
        Parameter set for rows without a ``preset`` value.
    step : float
        Gamma step of the model's continuation (> 0).
    gamma_max : float
        Start of the downward continuations.
    force : bool
        Run a continuation estimated to take more than an hour
        (:func:`wetgranular.base.limits.check_time`).

    Returns
    -------
    list of OnsetObservables

    Raises
    ------
    InputError
        For a step <= 0, or one so small that the continuations would not fit in memory or
        take more than an hour (checked before any allocation).
    """
    from ..base.limits import check_budget, orbit_seconds
    from ..core import STATE_CODES
    from ..model.attractors import OBSERVABLES, continuation_points, observables_points

    if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
        raise bad_value("step", step, "a Gamma step > 0")
    plan = []
    longest, total, cap = 0.0, 0.0, 400
    for exp_preset in obs.presets:
        label = exp_preset or experiment_preset
        p = load_params(label)
        diag = stability_diagram(obs.select(preset=exp_preset))
        plan.append((label, p, diag))
        cap = max(cap, p.cycle_cap)
        for state in _PATTERNS:
            for direction in ("up", "down"):
                for b in diag.get(state, "lower", direction):
                    n = _path_size(float(b.gamma), direction, step, gamma_max)
                    longest, total = max(longest, n), total + n
    check_budget(
        "step",
        value=step,
        what=f"the continuations of {total:.3g} Gamma values",
        nbytes=longest * VALUE_BYTES,
        seconds=orbit_seconds(total, cycle_cap=cap, workers=1),  # each one is serial
        force=force,
        hint="use a larger step",
    )
    out = []
    for label, p, diag in plan:
        for state in _PATTERNS:
            for direction in ("up", "down"):
                for b in diag.get(state, "lower", direction):
                    g = _path(float(b.gamma), direction, step, gamma_max)
                    c = continuation_points(p, np.array([b.f]), g, direction=direction)
                    i = 0 if direction == "down" else g.size - 1
                    s = int(c["state"][0, i])
                    per = int(c["attractor_period"][0, i])
                    o = observables_points(
                        p, b.f, g[i], state=[s], period=[per], end=c["end"][0, i][None, :]
                    )
                    vals = {}
                    for name in OBSERVABLES:
                        x = float(o[name][0])
                        vals[name] = x if math.isfinite(x) else None
                    out.append(
                        OnsetObservables(
                            preset=str(label),
                            state=state,
                            direction=direction,
                            f=float(b.f),
                            gamma=float(b.gamma),
                            model_state=STATE_CODES[s],
                            model_period=None if per < 0 else per,
                            observables=vals,
                        )
                    )
    return out
