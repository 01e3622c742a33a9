"""Kinks pushed by the drive: the front drift of a biased k = 2 medium (issue 12, section 2).

A drive term at f/k adds the direct resonant forcing h = bias exp(i bias_phase) to the k:1
forced CGLE (:mod:`~wetgranular.patterns.params`).  For k = 2 it acts as a field on the Ising-like
walls between the
two phase-locked states: the favoured domain grows and the wall drifts towards the disfavoured
phase.  :func:`kink_drift_velocity` measures that drift in one dimension: a periodic line
holds one domain of each locked state (two walls); the favoured domain's length grows at
twice the wall speed.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..base.errors import bad_value
from .analysis import uniform_states
from .params import PatternParams
from .solver import Solver

__all__ = ["kink_drift_velocity", "drift_curve"]


def kink_drift_velocity(
    p: PatternParams,
    *,
    box: float = 160.0,
    grid_size: int = 512,
    t_end: float = 60.0,
    settle: float = 10.0,
) -> float:
    """Drift speed of the walls between the two locked states of a k = 2 medium (ell/tau).

    Positive when the domain of the first locked state (the one with the smaller phase in
    [0, 2 pi), from :func:`~wetgranular.patterns.analysis.uniform_states` at zero bias) grows.

    Parameters
    ----------
    p : PatternParams
        Coefficients with k = 2 (``bias``, ``bias_phase`` give the field).
    box, grid_size : float, int
        Length of the periodic line (ell) and its grid points.
    t_end : float
        Duration (tau); the speed is the least-squares slope after ``settle``.
    settle : float
        Time (tau) the walls take to form before the measurement.

    Returns
    -------
    float
        Wall speed (ell/tau): half the growth rate of the favoured domain's length.

    Examples
    --------
    >>> from wetgranular.patterns import PatternParams
    >>> p = PatternParams.default(2, radius="none")
    >>> abs(kink_drift_velocity(p, t_end=20.0)) < 1e-6  # no field: the walls stand still
    True
    """
    if p.k != 2:
        raise bad_value("k", p.k, "2 (the drift of Ising-like walls between two locked states)")
    if not (settle < t_end):
        raise bad_value("settle", settle, f"a time < t_end = {t_end:g}")
    q = dataclasses.replace(
        p, box=float(box), grid_size=int(grid_size), radius=None, t_end=float(t_end)
    )
    states = uniform_states(dataclasses.replace(q, bias=0.0))
    if states.size != 2:
        raise bad_value("forcing", p.forcing, "a k = 2 medium with two locked states")
    s0, s1 = states
    x = np.arange(q.grid_size) * q.box / q.grid_size
    L = q.box
    w = 0.5 * (np.tanh((x - L / 4) / 2.0) - np.tanh((x - 3 * L / 4) / 2.0))
    a0 = s1 + (s0 - s1) * w
    solver = Solver(q, a0=a0.astype(complex), dims=1)
    ts, lengths = [], []
    dt_obs = max(q.dt, 0.5)
    t = 0.0
    while t < t_end - 1e-9:
        t += dt_obs
        solver.run(t)
        if t >= settle:
            a = solver.field
            nearer0 = np.abs(a - s0) < np.abs(a - s1)
            ts.append(t)
            lengths.append(nearer0.sum() * q.box / q.grid_size)
    ts_a = np.asarray(ts)
    la = np.asarray(lengths)
    if np.ptp(la) == 0.0:
        return 0.0
    slope = float(np.polyfit(ts_a, la, 1)[0])
    return 0.5 * slope


def drift_curve(
    p: PatternParams, r: np.ndarray, *, phase: float = 0.0, coupling: float = 1.0, **kw
) -> np.ndarray:
    """Wall drift speed (ell/tau) against the amplitude ratio r of a drive term at f/2.

    The field is h = coupling r exp(i (phase - pi/2)), see
    :func:`~wetgranular.patterns.link.bias_from_term`.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns import PatternParams
    >>> v = drift_curve(PatternParams.default(2, radius="none"), [0.0, 0.05], phase=np.pi / 2,
    ...                 t_end=30.0)
    >>> v[0] == 0.0 and v[1] > 0.0
    True
    """
    from .link import bias_from_term

    out = []
    for rv in np.atleast_1d(r):
        b, bp = bias_from_term(float(rv), phase, coupling)
        out.append(kink_drift_velocity(dataclasses.replace(p, bias=b, bias_phase=bp), **kw))
    return np.asarray(out)


def drift_figure(path, p: PatternParams | None = None, r: np.ndarray | None = None):
    """Figure of the wall drift speed against r for phi and phi + pi (the data is returned).

    Parameters
    ----------
    path : path
        Output image (.png/.pdf/.svg).
    p : PatternParams, optional
        The k = 2 medium (default: the per-k defaults of :data:`~.params.DEFAULTS`, no wall).
    r : array, optional
        Amplitude ratios of the f/2 term (default 0 .. 0.1).

    Returns
    -------
    dict
        ``r``, ``v_phi0`` (phase 90 deg) and ``v_phi_pi`` (270 deg), speeds in ell/tau.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as d:
    ...     out = drift_figure(pathlib.Path(d) / "v.png", r=[0.0, 0.05])
    >>> out["v_phi0"][1] == -out["v_phi_pi"][1]
    True
    """
    import matplotlib.pyplot as plt

    from ..plotting.figure import save_figure
    from ..plotting.style import use_style

    p = p or PatternParams.default(2, radius="none")
    r = np.linspace(0.0, 0.1, 6) if r is None else np.asarray(r, dtype=float)
    v0 = drift_curve(p, r, phase=np.pi / 2)
    v1 = drift_curve(p, r, phase=3 * np.pi / 2)
    use_style()
    fig, ax = plt.subplots(figsize=(3.4, 2.6), constrained_layout=True)
    ax.plot(r, v0, "o-", label=r"$\phi = 90^\circ$")
    ax.plot(r, v1, "s--", label=r"$\phi = 270^\circ$")
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel("amplitude ratio r of the f/2 drive term")
    ax.set_ylabel(r"wall drift speed ($\ell/\tau$)")
    ax.set_title("k = 2: kinks pushed by a subharmonic drive", fontsize=8)
    ax.legend(fontsize=7)
    save_figure(fig, path)
    plt.close(fig)
    return {"r": r, "v_phi0": v0, "v_phi_pi": v1}
