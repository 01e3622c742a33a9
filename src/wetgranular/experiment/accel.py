"""Accelerometer traces of the container: drive fit, Gamma, noise level, gas transition.

A trace is time t (s) and acceleration a (m/s^2, or g with ``unit="g"``).  The fit is linear
least squares of a(t) = c + sum_{h=1..H} [A_h cos(2 pi h f t) + B_h sin(2 pi h f t)] at the
drive frequency f (optionally refined by minimising the residual within +-1 %).  Gamma is the
fundamental's amplitude sqrt(A_1^2 + B_1^2) / g; the noise level is the RMS of the residual
after removing the drive and its harmonics, in units of g.  The liquid-to-gas transition is
the jump of the noise level along a sweep (:func:`gas_transition`).
"""

from __future__ import annotations

import csv
import logging
import math
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..base.errors import InputError, bad_value
from ._io import one_line
from .transitions import Transition, detect_jump

__all__ = ["DriveFit", "load_trace", "fit_drive", "gas_transition", "G"]

log = logging.getLogger(__name__)

#: Standard gravity (m/s^2).
G = 9.81


@dataclass(frozen=True)
class DriveFit:
    """Drive fit of one accelerometer trace.

    Attributes
    ----------
    f : float
        Drive frequency used (Hz; refined if requested).
    gamma : float
        Peak acceleration of the fundamental in units of g.
    gamma_err : float
        Standard error of ``gamma``.
    phase : float
        Phase of the fundamental, a ~ sin(2 pi f t + phase) (rad).
    offset : float
        Mean acceleration (g).
    harmonics : list of float
        Amplitudes of harmonics 1..H (g).
    noise : float
        RMS residual after removing drive and harmonics (g).
    cycles : float
        Number of drive cycles in the trace.
    sample_rate : float
        Samples per second (Hz).
    samples : int
        Number of samples.

    Examples
    --------
    >>> import wetgranular.experiment as ex
    >>> fit = ex.fit_drive(*ex.synthetic_accel_trace(60.0, 12.0, rng=0), 60.0)
    >>> round(fit.gamma, 3), round(fit.cycles, 1), fit.samples
    (12.0, 30.0, 10000)
    >>> sorted(fit.to_dict())[:3]
    ['cycles', 'f', 'gamma']
    """

    f: float
    gamma: float
    gamma_err: float
    phase: float
    offset: float
    harmonics: list[float] = field(default_factory=list)
    noise: float = 0.0
    cycles: float = 0.0
    sample_rate: float = 0.0
    samples: int = 0

    def to_dict(self) -> dict:
        """Plain dict for JSON."""
        return asdict(self)


def _check_trace(name: str, t: np.ndarray, a: np.ndarray) -> None:
    if t.ndim != 1 or a.ndim != 1 or t.size != a.size:
        raise InputError(
            f"trace {name!r}: time and acceleration must be two columns of equal length"
        )
    if t.size < 4:
        raise InputError(f"trace {name!r} has {t.size} samples: at least 4 are needed")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
        bad = int(np.flatnonzero(~(np.isfinite(t) & np.isfinite(a)))[0])
        raise InputError(f"trace {name!r}: sample {bad} is not a finite number")
    dtt = np.diff(t)
    if np.any(dtt <= 0):
        bad = int(np.flatnonzero(dtt <= 0)[0]) + 1
        raise InputError(
            f"trace {name!r}: time must increase; sample {bad} has t={t[bad]:g} "
            f"after t={t[bad - 1]:g}"
        )


def load_trace(path: str | os.PathLike, *, unit: str = "m/s^2") -> tuple[np.ndarray, np.ndarray]:
    """Read an accelerometer trace from CSV or NPY.

    CSV: two columns, time (s) and acceleration, with or without a header line (``#`` lines
    are comments; extra columns are ignored).  NPY: an array of shape (n, 2) or (2, n).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    unit : {"m/s^2", "g"}
        Unit of the acceleration column.

    Returns
    -------
    t : numpy.ndarray
        Time (s).
    a : numpy.ndarray
        Acceleration (m/s^2).

    Raises
    ------
    InputError
        Missing or unreadable file, non-numeric values (naming the line), non-increasing
        time, fewer than 4 samples.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> import wetgranular.experiment as ex
    >>> path = Path(tempfile.mkdtemp()) / "trace.csv"
    >>> t, a = ex.synthetic_accel_trace(60.0, 2.0, rng=0)
    >>> np.savetxt(path, np.column_stack([t, a]), delimiter=",")
    >>> t, a = ex.load_trace(path)
    >>> t.shape, round(ex.fit_drive(t, a, 60.0).gamma, 2)
    ((10000,), 2.0)
    """
    if unit not in ("m/s^2", "g"):
        raise bad_value("unit", unit, "m/s^2 or g")
    from ..base.io import check_input

    p = Path(path)
    if not os.path.lexists(p):
        raise InputError(f"trace={str(p)!r} is not allowed: no such file")
    check_input(p, "trace")
    if p.suffix.lower() == ".npy":
        try:
            arr = np.load(p, allow_pickle=False)
        except (OSError, ValueError, EOFError) as exc:
            raise InputError(f"trace={str(p)!r} cannot be read as .npy: {one_line(exc)}") from None
        arr = np.asarray(arr, dtype=float) if arr.dtype.kind in "uif" else None
        if arr is None or arr.ndim != 2 or 2 not in arr.shape:
            raise InputError(
                f"trace={str(p)!r}: an array of shape (n, 2) or (2, n) of time "
                "and acceleration is expected"
            )
        if arr.shape[1] != 2:
            arr = arr.T
        t, a = arr[:, 0].copy(), arr[:, 1].copy()
    else:
        try:
            text = p.read_text(encoding="utf-8-sig")
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(f"trace={str(p)!r} cannot be read: {one_line(exc)}") from None
        ts, as_ = [], []
        first = True
        for lineno, row in enumerate(csv.reader(text.splitlines()), start=1):
            if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
                continue
            if len(row) < 2:
                raise InputError(f"{p} line {lineno}: expected two columns, time and acceleration")
            try:
                tv, av = float(row[0]), float(row[1])
            except ValueError:
                if first:  # header line
                    first = False
                    continue
                raise InputError(
                    f"{p} line {lineno}: {row[0]!r}, {row[1]!r} are not numbers"
                ) from None
            first = False
            ts.append(tv)
            as_.append(av)
        t, a = np.array(ts), np.array(as_)
    _check_trace(str(p), t, a)
    if unit == "g":
        a = a * G
    return t, a


def _design(t: np.ndarray, f: float, H: int) -> np.ndarray:
    w = 2 * np.pi * f * t
    cols = [np.ones_like(t)]
    for h in range(1, H + 1):
        cols += [np.cos(h * w), np.sin(h * w)]
    return np.stack(cols, axis=1)


def _lstsq(t, a, f, H):
    X = _design(t, f, H)
    coef, *_ = np.linalg.lstsq(X, a, rcond=None)
    resid = a - X @ coef
    return coef, resid


def fit_drive(
    t,
    a,
    f: float,
    *,
    harmonics: int = 5,
    refine: bool = False,
    min_cycles: float = 3.0,
    name: str = "<trace>",
) -> DriveFit:
    """Fit the drive and its harmonics to an accelerometer trace.

    Parameters
    ----------
    t : array_like
        Time (s), strictly increasing.
    a : array_like
        Acceleration (m/s^2).
    f : float
        Drive frequency (Hz).
    harmonics : int, default 5
        Number of harmonics fitted (1 = the fundamental only); those above the Nyquist
        frequency are dropped.
    refine : bool, default False
        Refine f within +-1 % by minimising the residual.
    min_cycles : float, default 3
        The trace must cover at least this many drive cycles.
    name : str
        Trace name for messages.

    Returns
    -------
    DriveFit
        Gamma, phase, harmonic amplitudes and noise level (units of g).

    Raises
    ------
    InputError
        Bad frequency, a trace too short for the frequency or sampled too slowly.

    Examples
    --------
    >>> import wetgranular.experiment as ex
    >>> t, a = ex.synthetic_accel_trace(60.0, 12.0, noise=0.05, rng=0)
    >>> fit = ex.fit_drive(t, a, 60.0)
    >>> round(fit.gamma, 2), round(fit.noise, 2)
    (12.0, 0.05)
    """
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    _check_trace(name, t, a)
    if not (isinstance(f, (int, float)) and math.isfinite(f) and f > 0):
        raise bad_value("f", f, "a frequency > 0 (Hz)")
    if (
        isinstance(harmonics, bool)
        or not isinstance(harmonics, (int, float, np.integer, np.floating))
        or not math.isfinite(harmonics)
        or int(harmonics) != harmonics
        or harmonics < 1
    ):
        raise bad_value("harmonics", harmonics, "a whole number >= 1")
    if (
        isinstance(min_cycles, bool)
        or not isinstance(min_cycles, (int, float, np.integer, np.floating))
        or not (math.isfinite(min_cycles) and min_cycles > 0)
    ):
        raise bad_value("min_cycles", min_cycles, "a number of drive cycles > 0")
    duration = float(t[-1] - t[0]) * t.size / (t.size - 1)
    cycles = duration * f
    if cycles < min_cycles:
        raise InputError(
            f"trace {name!r} is too short for f={f:g} Hz: {duration:.4g} s cover "
            f"{cycles:.3g} cycles, at least {min_cycles:g} are needed"
        )
    rate = (t.size - 1) / float(t[-1] - t[0])
    nyq = rate / 2
    if f >= nyq:
        raise InputError(
            f"trace {name!r} is sampled too slowly for f={f:g} Hz: "
            f"{rate:.4g} samples/s, more than {2 * f:g} are needed"
        )
    H = int(min(harmonics, math.floor((nyq * (1 - 1e-9)) / f)))
    t0 = t - t[0]
    if refine:
        from scipy.optimize import minimize_scalar

        res = minimize_scalar(
            lambda ff: float(np.sum(_lstsq(t0, a, ff, H)[1] ** 2)),
            bounds=(0.99 * f, 1.01 * f),
            method="bounded",
            options={"xatol": f * 1e-7},
        )
        f = float(res.x)
    coef, resid = _lstsq(t0, a, f, H)
    # phase relative to t[0]; express as a ~ sin(w t + phase) in absolute time
    A1, B1 = coef[1], coef[2]
    amp = math.hypot(A1, B1)
    phase = math.atan2(A1, B1) - 2 * np.pi * f * t[0]
    phase = (phase + np.pi) % (2 * np.pi) - np.pi
    dof = max(t.size - (2 * H + 1), 1)
    sigma = math.sqrt(float(np.sum(resid**2)) / dof)
    amps = [math.hypot(coef[2 * h - 1], coef[2 * h]) / G for h in range(1, H + 1)]
    return DriveFit(
        f=float(f),
        gamma=amp / G,
        gamma_err=sigma * math.sqrt(2.0 / t.size) / G,
        phase=float(phase),
        offset=float(coef[0]) / G,
        harmonics=amps,
        noise=sigma / G,
        cycles=float(cycles),
        sample_rate=float(rate),
        samples=int(t.size),
    )


def gas_transition(
    traces,
    f: float,
    *,
    harmonics: int = 5,
    refine: bool = False,
    min_ratio: float = 1.5,
    names=None,
) -> tuple[list[DriveFit], Transition]:
    """Fit every trace of a sweep and find the liquid-to-gas jump of the noise level.

    Parameters
    ----------
    traces : sequence of (t, a)
        One trace per Gamma step (s, m/s^2).
    f : float
        Drive frequency (Hz).
    harmonics, refine
        See :func:`fit_drive`.
    min_ratio : float
        See :func:`~wetgranular.experiment.detect_jump`.
    names : sequence of str, optional
        Trace names for messages.

    Returns
    -------
    fits : list of DriveFit
        One per trace (input order).
    transition : Transition
        Gamma of the noise jump; its uncertainty includes the Gamma fit errors.

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular.experiment as ex
    >>> gammas = np.arange(10.0, 20.5, 1.0)
    >>> fits, gas = ex.gas_transition(ex.synthetic_accel_sweep(60.0, gammas, 15.2), 60.0)
    >>> [round(f.gamma) for f in fits][:3], round(gas.gamma, 1)
    ([10, 11, 12], 15.5)
    """
    names = names or [f"trace {i}" for i in range(len(traces))]
    if len(names) != len(traces):
        raise bad_value("names", f"{len(names)} names", f"one name per trace ({len(traces)})")
    fits = [
        fit_drive(t, a, f, harmonics=harmonics, refine=refine, name=n)
        for (t, a), n in zip(traces, names, strict=True)
    ]
    g = np.array([x.gamma for x in fits])
    noise = np.array([max(x.noise, 1e-300) for x in fits])
    err = np.array([x.gamma_err for x in fits])
    return fits, detect_jump(g, noise, gamma_err=err, min_ratio=min_ratio)
