"""Image stacks read lazily in blocks: TIFF stacks, image folders, videos, NumPy arrays.

Every source exposes the same small interface (:class:`FrameSource`): ``len(source)`` frames
of shape ``source.frame_shape``, ``source.read(start, stop)`` for a block and
``source.blocks(size)`` to iterate the whole stack with bounded memory.  Frames keep their
stored dtype (8/16-bit integers or floats); colour frames become grey (luminance).  Every read
problem (unreadable or truncated file, frames of mixed shape) raises
:class:`~wetgranular.base.errors.InputError` with one line naming the file.
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from ..base.errors import InputError
from ._io import one_line
from .frames import FrameSource, to_gray

__all__ = [
    "FrameSource",
    "ArraySource",
    "NpySource",
    "TiffSource",
    "FolderSource",
    "VideoSource",
    "GeneratorSource",
    "open_frames",
    "opened",
    "IMAGE_SUFFIXES",
    "VIDEO_SUFFIXES",
]

log = logging.getLogger(__name__)

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".gif")
VIDEO_SUFFIXES = (".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v", ".mpg", ".mpeg", ".wmv")


@contextlib.contextmanager
def _quiet(name: str = "tifffile") -> Iterator[None]:
    """Silence a third-party logger (its complaints become our one-line InputError)."""
    lg = logging.getLogger(name)
    old = lg.level
    lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        lg.setLevel(old)


class ArraySource(FrameSource):
    """Frames from an in-memory (or memory-mapped) array of shape (T, M, N) or (T, M, N, 3)."""

    def __init__(self, array: np.ndarray, name: str = "<array>"):
        arr = np.asarray(array) if not isinstance(array, np.ndarray) else array
        if arr.ndim == 2:
            arr = arr[None]
        if not (arr.ndim == 3 or (arr.ndim == 4 and arr.shape[-1] in (3, 4))):
            raise InputError(
                f"frames with shape {arr.shape} are not allowed: an array of "
                "shape (frames, M, N) or (frames, M, N, 3)"
            )
        if arr.dtype.kind not in "uifb":
            raise InputError(f"frames of dtype {arr.dtype} are not allowed: integer or float")
        self._arr = arr
        self.name = name
        self.n_frames = int(arr.shape[0])
        self.frame_shape = (int(arr.shape[1]), int(arr.shape[2]))
        rgb = arr.ndim == 4
        self.dtype = (
            np.dtype(np.float32)
            if rgb
            else (np.dtype(np.uint8) if arr.dtype == bool else arr.dtype)
        )

    def _read(self, start: int, stop: int) -> np.ndarray:
        block = np.array(self._arr[start:stop])
        if block.dtype == bool:
            block = block.astype(np.uint8)
        return to_gray(block, 3)


class NpySource(ArraySource):
    """Frames from a ``.npy`` file, memory-mapped and copied block by block."""

    def __init__(self, path: str | os.PathLike):
        try:
            arr = np.load(path, mmap_mode="r", allow_pickle=False)
        except (OSError, ValueError, EOFError) as exc:
            raise InputError(
                f"stack={str(path)!r} cannot be read as .npy"
                f" (truncated or corrupt?): {one_line(exc)}"
            ) from None
        super().__init__(arr, name=str(path))


class GeneratorSource(FrameSource):
    """Frames produced on the fly by ``make(i) -> (M, N) array`` (no storage at all).

    Parameters
    ----------
    make : callable
        ``make(i)`` returns frame ``i``.
    n_frames : int
        Number of frames.
    frame_shape : tuple of int
        (M, N).
    dtype : numpy dtype
        Dtype of the frames.
    """

    def __init__(
        self,
        make: Callable[[int], np.ndarray],
        n_frames: int,
        frame_shape: tuple[int, int],
        dtype=np.uint8,
        name: str = "<generator>",
    ):
        self._make = make
        self.n_frames = int(n_frames)
        self.frame_shape = (int(frame_shape[0]), int(frame_shape[1]))
        self.dtype = np.dtype(dtype)
        self.name = name

    def _read(self, start: int, stop: int) -> np.ndarray:
        out = np.empty((stop - start, *self.frame_shape), dtype=self.dtype)
        for k, i in enumerate(range(start, stop)):
            fr = np.asarray(self._make(i))
            if fr.shape != self.frame_shape:
                raise InputError(
                    f"{self.name!r}: frames of mixed shape: frame {i} is "
                    f"{fr.shape}, expected {self.frame_shape}"
                )
            out[k] = fr
        return out


class TiffSource(FrameSource):
    """Frames of a (multi-page, ImageJ or OME) TIFF stack, read page block by page block."""

    def __init__(self, path: str | os.PathLike):
        import tifffile

        self.name = str(path)
        self._planar = False
        size = os.path.getsize(path)
        try:
            with _quiet():
                self._tif = tifffile.TiffFile(path)
                series = self._tif.series
                if not series:
                    raise ValueError("no image data")
                self._pages = None
                if len(series) == 1:
                    s = series[0]
                    shape, dtype = tuple(s.shape), s.dtype
                    rgb = len(shape) >= 3 and shape[-1] in (3, 4) and s.axes[-1] == "S"
                    planar = len(shape) >= 3 and shape[-3] in (3, 4) and s.axes[-3:] == "SYX"
                    self._planar = planar
                    core = 3 if (rgb or planar) else 2
                    if len(shape) < 2:
                        raise ValueError(f"series of shape {shape}")
                    fs = shape[-2:] if planar else shape[-core : len(shape) - core + 2]
                    self.frame_shape = (int(fs[0]), int(fs[1]))
                    self.n_frames = (
                        int(np.prod(shape[:-core], dtype=np.int64)) if len(shape) > core else 1
                    )
                    self._rgb = rgb or planar
                    end = s.dataoffset + s.nbytes if s.dataoffset else None
                    if end is not None and end > size:
                        raise ValueError(f"file is truncated: {size} bytes, the data needs {end}")
                    if s.dataoffset is None:
                        self._check_pages(self._tif.pages, size)
                else:
                    pages = list(self._tif.pages)
                    shapes = {tuple(p.shape) for p in pages}
                    if len(shapes) > 1:
                        first = tuple(pages[0].shape)
                        other = next(
                            (i, tuple(p.shape))
                            for i, p in enumerate(pages)
                            if tuple(p.shape) != first
                        )
                        raise InputError(
                            f"stack={self.name!r}: frames of mixed shape: frame 0 "
                            f"is {first}, frame {other[0]} is {other[1]}"
                        )
                    self._check_pages(pages, size)
                    self._pages = pages
                    self._planar = False
                    shape = tuple(pages[0].shape)
                    self._rgb = len(shape) == 3 and shape[-1] in (3, 4)
                    self.frame_shape = (int(shape[0]), int(shape[1]))
                    self.n_frames = len(pages)
                    dtype = pages[0].dtype
        except InputError:
            self.close()
            raise
        except Exception as exc:  # tifffile raises many types for corrupt files
            self.close()
            raise InputError(
                f"stack={self.name!r} cannot be read as TIFF"
                f" (truncated or corrupt?): {one_line(exc)}"
            ) from None
        self.dtype = np.dtype(np.float32) if self._rgb else np.dtype(dtype)
        meta = getattr(self._tif, "imagej_metadata", None) or {}
        try:
            interval = float(meta.get("finterval", 0) or 0)
        except (TypeError, ValueError):
            interval = 0.0
        self.fps = 1.0 / interval if interval > 0 else None

    @staticmethod
    def _check_pages(pages, size: int) -> None:
        for i, p in enumerate(pages):
            offs = getattr(p, "dataoffsets", ()) or ()
            cnts = getattr(p, "databytecounts", ()) or ()
            for o, c in zip(offs, cnts, strict=False):
                if o + c > size:
                    raise ValueError(f"page {i} is truncated ({size} bytes, data needs {o + c})")

    def _read(self, start: int, stop: int) -> np.ndarray:
        try:
            with _quiet():
                if self._pages is not None:
                    block = np.stack([self._pages[i].asarray() for i in range(start, stop)])
                elif self.n_frames == 1:
                    block = self._tif.asarray(series=0)[None]
                else:
                    block = self._tif.asarray(key=slice(start, stop), series=0)
        except Exception as exc:
            raise InputError(
                f"stack={self.name!r}: frames {start}:{stop} cannot be read "
                f"(truncated or corrupt file?): {one_line(exc)}"
            ) from None
        block = block.reshape((stop - start, *block.shape[-(3 if self._rgb else 2) :]))
        if self._planar:
            block = np.moveaxis(block, 1, -1)
        return to_gray(block, 3)

    def close(self) -> None:
        """Close the TIFF file."""
        tif = getattr(self, "_tif", None)
        if tif is not None:
            tif.close()
            self._tif = None


def _imread(path: Path) -> np.ndarray:
    import imageio.v3 as iio

    try:
        return np.asarray(iio.imread(path))
    except Exception as exc:
        raise InputError(
            f"image {str(path)!r} cannot be read (truncated or corrupt?): {one_line(exc)}"
        ) from None


class FolderSource(FrameSource):
    """Frames from a folder of image files, one frame per file, in sorted name order."""

    def __init__(self, path: str | os.PathLike, files: list[Path] | None = None):
        folder = Path(path)
        self.name = str(folder)
        if files is None:
            files = sorted(
                p
                for p in folder.iterdir()
                if p.is_file()
                and p.suffix.lower() in IMAGE_SUFFIXES
                and not p.name.startswith(".")
            )
        if not files:
            raise InputError(
                f"stack={self.name!r} is not allowed: the folder holds no image "
                "files (" + ", ".join(IMAGE_SUFFIXES) + ")"
            )
        self._files = files
        first = to_gray(_imread(files[0]), 2)
        if first.ndim != 2:
            raise InputError(
                f"image {str(files[0])!r} has shape {first.shape}: one 2-D frame "
                "per file is expected"
            )
        self.frame_shape = (int(first.shape[0]), int(first.shape[1]))
        self.dtype = first.dtype
        self.n_frames = len(files)

    def _read(self, start: int, stop: int) -> np.ndarray:
        out = np.empty((stop - start, *self.frame_shape), dtype=self.dtype)
        for k, i in enumerate(range(start, stop)):
            fr = to_gray(_imread(self._files[i]), 2)
            if fr.shape != self.frame_shape:
                raise InputError(
                    f"stack={self.name!r}: frames of mixed shape: "
                    f"{self._files[0].name} is {self.frame_shape}, "
                    f"{self._files[i].name} is {fr.shape}"
                )
            out[k] = fr
        return out


class VideoSource(FrameSource):
    """Frames of a video file (ffmpeg through imageio), converted to grey."""

    def __init__(self, path: str | os.PathLike):
        import imageio.v2 as iio2

        self.name = str(path)
        try:
            self._reader = iio2.get_reader(path, format="FFMPEG")
            self.n_frames = int(self._reader.count_frames())
            first = self._reader.get_data(0)
        except Exception as exc:
            self.close()
            raise InputError(
                f"stack={self.name!r} cannot be read as video"
                f" (truncated or corrupt?): {one_line(exc)}"
            ) from None
        if self.n_frames < 1:
            self.close()
            raise InputError(f"stack={self.name!r} is not allowed: the video has no frames")
        g = to_gray(np.asarray(first))
        self.frame_shape = (int(g.shape[0]), int(g.shape[1]))
        self.dtype = g.dtype
        self._next = 1

    def _read(self, start: int, stop: int) -> np.ndarray:
        out = np.empty((stop - start, *self.frame_shape), dtype=self.dtype)
        try:
            for k, i in enumerate(range(start, stop)):
                if i == self._next:
                    fr = self._reader.get_next_data()
                else:
                    fr = self._reader.get_data(i)
                self._next = i + 1
                out[k] = to_gray(np.asarray(fr))
        except InputError:
            raise
        except Exception as exc:
            raise InputError(
                f"stack={self.name!r}: frame {i} cannot be read (truncated or "
                f"corrupt video?): {one_line(exc)}"
            ) from None
        return out

    def close(self) -> None:
        """Close the video reader."""
        r = getattr(self, "_reader", None)
        if r is not None:
            with contextlib.suppress(Exception):
                r.close()
            self._reader = None


@contextlib.contextmanager
def opened(source) -> Iterator[FrameSource]:
    """Open ``source`` like :func:`open_frames`; close it afterwards if this opened it."""
    src = open_frames(source)
    try:
        yield src
    finally:
        if src is not source:
            src.close()


def open_frames(source: str | os.PathLike | np.ndarray | FrameSource) -> FrameSource:
    """Open a stack of frames for lazy block reading.

    Parameters
    ----------
    source : path, array or FrameSource
        ``.tif``/``.tiff`` stack (ImageJ ``finterval`` gives the frame rate), ``.npy`` array
        (frames, M, N), a folder of images, a glob pattern of images (``"run/img_*.png"``,
        through PIMS), a video file (``.mp4``, ``.avi``, ...), a Photron recording
        (``.mraw`` + ``.cihx``/``.cih``), a Phantom ``.cine`` (PIMS), Norpix ``.seq`` or SPE
        (PIMS), a single image, an in-memory array, or an existing source (returned as is).

    Returns
    -------
    FrameSource
        The lazily read stack.

    Raises
    ------
    InputError
        Missing, unreadable, truncated or unsupported files; frames of mixed shape.
    """
    if isinstance(source, FrameSource):
        return source
    if isinstance(source, np.ndarray):
        return ArraySource(source)
    from ..base.io import check_input

    path = Path(source)
    if any(c in path.name for c in "*?[") and not path.exists():
        from .cameras import PimsSource

        if not sorted(path.parent.glob(path.name)):
            raise InputError(f"stack={str(path)!r} is not allowed: the pattern matches no file")
        return PimsSource(path)
    if not path.exists():
        raise InputError(f"stack={str(path)!r} is not allowed: no such file or folder")
    check_input(path, "stack", folder=True)
    if path.is_dir():
        return FolderSource(path)
    suffix = path.suffix.lower()
    from .cameras import MRAW_SUFFIXES, PIMS_SUFFIXES, MrawSource, PimsSource

    if suffix in MRAW_SUFFIXES:
        return MrawSource(path)
    if suffix in PIMS_SUFFIXES:
        return PimsSource(path)
    if suffix in (".tif", ".tiff"):
        return TiffSource(path)
    if suffix == ".npy":
        return NpySource(path)
    if suffix in VIDEO_SUFFIXES:
        return VideoSource(path)
    if suffix in IMAGE_SUFFIXES:
        return FolderSource(path.parent, files=[path])
    raise InputError(
        f"stack={str(path)!r} is not allowed: a TIFF stack, .npy array, image folder or "
        "pattern, Photron .mraw/.cihx/.cih, Phantom .cine, or a video ("
        + ", ".join(VIDEO_SUFFIXES)
        + ")"
    )
