"""Time of every camera frame relative to the drive: frame rate, frequency, phase.

A high-speed camera records at ``fps`` frames per second while the container is driven at
``f`` Hz, so a cycle lasts ``frames_per_cycle = fps / f`` frames, any positive real (1000 fps
at 60 Hz is 16.667 frames per cycle).  Frame ``i`` is taken at the drive position (in cycles
since the start of the recording)

    x_i = phase_offset + i / frames_per_cycle,

i.e. in cycle ``floor(x_i)`` at the phase ``x_i - floor(x_i)`` (a fraction of a cycle in
[0, 1); multiply by 2 pi for radians).  ``phase_offset`` is the drive phase of frame 0, from a
trigger signal or chosen so that phase 0 is a convenient point of the cycle.

:class:`Timing` is built once from the command-line style options (:meth:`Timing.resolve`),
which also decides what happens when the frame rate is missing: a stack whose frame rate is
needed and neither given nor recorded in the file is an error, never a silent guess.

Examples
--------
>>> from wetgranular.experiment.timing import Timing
>>> t = Timing.resolve(fps=1000.0, f=60.0)
>>> round(t.frames_per_cycle, 3)
16.667
>>> t.strobe_indices(60, phase=0.0).tolist()
[0, 17, 33, 50]
>>> t.cycle_of(range(0, 40, 10)).tolist()
[0, 0, 1, 1]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError, bad_value

__all__ = ["Timing"]


#: Highest camera frame rate accepted (frames/s); the fastest cameras record about 1e7.
MAX_FPS = 1e9


def _positive(name: str, value, unit: str) -> float:
    if isinstance(value, bool):
        raise bad_value(name, value, f"a number > 0 ({unit})")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise bad_value(name, value, f"a number > 0 ({unit})") from None
    if not (math.isfinite(x) and x > 0):
        raise bad_value(name, value, f"a number > 0 ({unit})")
    return x


@dataclass(frozen=True)
class Timing:
    """How the frames of a stack sit in the drive cycles.

    Attributes
    ----------
    frames_per_cycle : float
        Frames per drive cycle, fps / f (any positive real).
    phase_offset : float
        Drive phase of frame 0 (cycles, in [0, 1)).
    fps : float or None
        Frame rate (frames/s), when known.
    f : float or None
        Drive frequency (Hz), when known.
    stroboscopic : bool
        True for a stroboscopic stack: one frame per cycle, all at the same phase
        (:meth:`strobed`, or ``frames_per_cycle`` 1 in
        :func:`~wetgranular.experiment.strobe.strobe_timing`).
    """

    frames_per_cycle: float
    phase_offset: float = 0.0
    fps: float | None = None
    f: float | None = None
    stroboscopic: bool = False

    @classmethod
    def resolve(
        cls,
        *,
        fps=None,
        f=None,
        frames_per_cycle=None,
        phase_offset=0.0,
        recorded_fps=None,
        source: str = "the stack",
        required: bool = False,
    ) -> Timing | None:
        """Build the timing from the options a user gives, or explain what is missing.

        Parameters
        ----------
        fps : float, optional
            Frame rate (frames/s); default the one recorded in the file (``recorded_fps``).
        f : float, optional
            Drive frequency (Hz).
        frames_per_cycle : float, optional
            Frames per cycle given directly (any positive real); with ``fps`` and ``f`` it
            must agree with fps / f to 1e-6.
        phase_offset : float
            Drive phase of frame 0 (cycles; reduced modulo 1).
        recorded_fps : float, optional
            Frame rate stored in the file (Photron .cihx/.cih, Phantom .cine, ImageJ TIFF).
        source : str
            Name of the stack for messages.
        required : bool
            The analysis cannot run without knowing the cycles (e.g. per-cycle maps).

        Returns
        -------
        Timing or None
            None when nothing was given, the file records no frame rate and ``required`` is
            False (the caller then treats the stack as stroboscopic or cycle-free).

        Raises
        ------
        InputError
            A frequency without any frame rate, a frame rate without a frequency, a file
            recorded at a known frame rate with no frequency given (the frames cannot be put
            in cycles: a silent one-frame-per-cycle would report k = 1), inconsistent values,
            or nothing at all when ``required``.
        """
        off = 0.0 if phase_offset is None else float(phase_offset)
        if not math.isfinite(off):
            raise bad_value("phase_offset", phase_offset, "a finite number of cycles")
        off %= 1.0
        if fps is not None:
            fps = _positive("fps", fps, "frames/s")
            if fps > MAX_FPS:  # 1e300 frames/s puts every frame in the same instant
                raise bad_value("fps", fps, f"a frame rate > 0 and <= {MAX_FPS:g} frames/s")
        if f is not None:
            f = _positive("f", f, "Hz")
        if frames_per_cycle is not None:
            fpc = _positive("frames_per_cycle", frames_per_cycle, "frames")
            rate = fps if fps is not None else recorded_fps
            if f is not None and rate is not None and abs(rate / f - fpc) > 1e-6 * fpc:
                raise InputError(
                    f"frames_per_cycle={frames_per_cycle!r} is not allowed: it disagrees with "
                    f"fps / f = {rate:g} / {f:g} = {rate / f:.6g}; give one or the other"
                )
            return cls(fpc, off, rate, f if f is not None else (rate / fpc if rate else None))
        rate = fps if fps is not None else recorded_fps
        if f is not None:
            if rate is None:
                raise InputError(
                    f"fps=None is not allowed: {source} does not record its frame rate and "
                    "the drive frequency alone does not place the frames in cycles; give "
                    "--fps (frames/s) or --frames-per-cycle"
                )
            return cls(rate / f, off, rate, f)
        if fps is not None:
            raise InputError(
                f"f=None is not allowed: with --fps {fps:g} give the drive frequency --f (Hz) "
                "so that the frames can be binned by drive phase"
            )
        if recorded_fps is not None:
            raise InputError(
                f"f=None is not allowed: {source} was recorded at {recorded_fps:g} frames/s; "
                "give the drive frequency --f (Hz) so that the frames can be binned by drive "
                "phase (or --frames-per-cycle 1 if every frame is at the same phase)"
            )
        if required:
            raise InputError(
                f"fps=None is not allowed: the frames of {source} must be put in drive cycles; "
                "give --fps and --f, or --frames-per-cycle"
            )
        return None

    @classmethod
    def strobed(cls) -> Timing:
        """Timing of a stroboscopic stack: one frame per cycle, all at the same phase."""
        return cls(1.0, 0.0, None, None, True)

    @property
    def integer(self) -> bool:
        """True when a cycle holds a whole number of frames (to 1e-9)."""
        return abs(self.frames_per_cycle - round(self.frames_per_cycle)) < 1e-9

    def position(self, frames) -> np.ndarray:
        """Drive position x_i = phase_offset + i / frames_per_cycle (cycles) of frames ``i``."""
        i = np.asarray(frames)
        return self.phase_offset + i.astype(np.float64) / self.frames_per_cycle

    def cycle_of(self, frames) -> np.ndarray:
        """Drive cycle index of frames ``i`` (int64; within 1e-9 of a start: the new one)."""
        return np.floor(self.position(frames) + 1e-9).astype(np.int64)

    def phase_of(self, frames) -> np.ndarray:
        """Drive phase of frames ``i`` (cycles, in [0, 1))."""
        x = self.position(frames)
        return np.clip(x - self.cycle_of(frames), 0.0, np.nextafter(1.0, 0.0))

    def phase_bin(self, frames, n_bins: int) -> np.ndarray:
        """Phase bin 0..n_bins-1 of frames ``i`` (equal bins of 1/n_bins cycle)."""
        if isinstance(n_bins, bool) or int(n_bins) != n_bins or n_bins < 1:
            raise bad_value("phase_bins", n_bins, "a whole number >= 1")
        b = np.floor(self.phase_of(frames) * n_bins + 1e-9).astype(np.int64)
        return np.minimum(b, int(n_bins) - 1)

    def strobe_indices(self, n_frames: int, phase: float = 0.0, start: int = 0) -> np.ndarray:
        """One frame per complete cycle: the frame nearest to drive phase ``phase``.

        Parameters
        ----------
        n_frames : int
            Frames in the stack.
        phase : float
            Target phase (cycles, in [0, 1)).
        start : int
            First frame to use.

        Returns
        -------
        numpy.ndarray of int64
            Increasing frame indices, one per cycle whose frame nearest to the target phase
            lies in ``start .. n_frames - 1``; the timing error is at most half a frame.
        """
        if not (math.isfinite(phase) and 0.0 <= phase < 1.0):
            raise bad_value("phase", phase, "a fraction of a cycle in [0, 1)")
        fpc = self.frames_per_cycle
        # frame of cycle c at the target phase: i = (c + phase - phase_offset) * fpc
        c0 = math.ceil((start - 0.5) / fpc + self.phase_offset - phase - 1e-9)
        c1 = math.floor((n_frames - 0.5) / fpc + self.phase_offset - phase - 1e-9)
        cycles = np.arange(c0, c1 + 1)
        idx = np.rint((cycles + phase - self.phase_offset) * fpc).astype(np.int64)
        idx = idx[(idx >= start) & (idx < n_frames)]
        return np.unique(idx)

    def to_dict(self) -> dict:
        """JSON-ready form with units in the key names."""
        return {
            "frames_per_cycle": self.frames_per_cycle,
            "phase_offset_cycles": self.phase_offset,
            "fps_frames_per_s": self.fps,
            "f_Hz": self.f,
            "stroboscopic": self.stroboscopic,
        }
