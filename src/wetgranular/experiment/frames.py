"""The frame-source interface shared by every image reader (files, folders, cameras).

:class:`FrameSource` is what the readers (:mod:`.images` for TIFF stacks, image folders,
videos and arrays; :mod:`.cameras` for the high-speed cameras' raw files) return and what the
analyses read: ``len(source)`` frames of shape ``source.frame_shape``, ``read(start, stop)``
for a block, ``blocks(size)`` for the whole stack in bounded memory.  It sits below both
readers, so that neither imports the other.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import numpy as np

from ..base.errors import InputError

__all__ = ["FrameSource", "to_gray"]

_LUMA = np.array([0.299, 0.587, 0.114])


def to_gray(frames: np.ndarray, ndim_frame: int = 2) -> np.ndarray:
    """Convert RGB(A) frames (last axis 3 or 4) to grey luminance (float32); others pass."""
    if frames.ndim == ndim_frame + 1 and frames.shape[-1] in (3, 4):
        return (frames[..., :3].astype(np.float32) @ _LUMA.astype(np.float32)).astype(np.float32)
    return frames


class FrameSource:
    """A stack of equally shaped 2-D frames, read lazily.

    Attributes
    ----------
    name : str
        File or folder name used in messages.
    n_frames : int
        Number of frames.
    frame_shape : tuple of int
        (M, N) in pixels.
    dtype : numpy.dtype
        Dtype of the frames returned by :meth:`read`.
    fps : float or None
        Frame rate recorded in the file (frames/s), None if the format has none.
    """

    name: str = "<frames>"
    n_frames: int = 0
    frame_shape: tuple[int, int] = (0, 0)
    dtype: np.dtype = np.dtype(np.float64)
    fps: float | None = None

    def __len__(self) -> int:
        return self.n_frames

    @property
    def shape(self) -> tuple[int, int, int]:
        """(frames, M, N)."""
        return (self.n_frames, *self.frame_shape)

    def _read(self, start: int, stop: int) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def read(self, start: int, stop: int) -> np.ndarray:
        """Frames ``start:stop`` as an array of shape (stop - start, M, N).

        Raises
        ------
        InputError
            If the range is outside the stack or the data cannot be read.
        """
        start, stop = int(start), int(stop)
        if not 0 <= start <= stop <= self.n_frames:
            raise InputError(
                f"frames {start}:{stop} are not allowed: the stack {self.name!r} "
                f"has {self.n_frames} frames"
            )
        out = self._read(start, stop)
        if np.iscomplexobj(out):
            raise InputError(
                f"stack={self.name!r} is not allowed: complex-valued frames ({out.dtype}); "
                "give intensities (real numbers)"
            )
        if out.dtype.kind == "f" and not np.isfinite(out).all():
            bad = int(np.argmax(~np.isfinite(out).reshape(out.shape[0], -1).all(axis=1)))
            raise InputError(
                f"stack={self.name!r} is not allowed: frame {start + bad} holds NaN or inf"
            )
        if out.shape[1:] != self.frame_shape:
            raise InputError(
                f"{self.name!r}: frames of mixed shape: {out.shape[1:]} in "
                f"frames {start}:{stop}, expected {self.frame_shape}"
            )
        return out

    def frame(self, i: int) -> np.ndarray:
        """Frame ``i`` (M, N)."""
        return self.read(i, i + 1)[0]

    def blocks(
        self, size: int = 64, start: int = 0, stop: int | None = None
    ) -> Iterator[tuple[int, np.ndarray]]:
        """Iterate ``(first_index, block)`` over frames ``start:stop`` in blocks of ``size``."""
        stop = self.n_frames if stop is None else min(int(stop), self.n_frames)
        size = max(1, int(size))
        for a in range(int(start), stop, size):
            b = min(a + size, stop)
            yield a, self.read(a, b)

    def close(self) -> None:
        """Release the underlying file."""

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.close()

    def __enter__(self) -> FrameSource:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        rate = "" if self.fps is None else f", fps={self.fps:g}"
        return (
            f"{type(self).__name__}({self.name!r}, frames={self.n_frames}, "
            f"shape={self.frame_shape}, dtype={self.dtype}{rate})"
        )
