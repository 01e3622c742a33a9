"""Readers for high-speed camera recordings: Photron MRAW, Phantom CINE and anything PIMS opens.

Each reader is a :class:`~wetgranular.experiment.frames.FrameSource` (lazy block reads,
bounded memory) that also reports the frame rate recorded by the camera in ``fps``
(frames/s), which :class:`~wetgranular.experiment.timing.Timing` uses when ``--fps`` is not
given.

- :class:`MrawSource`: Photron ``.mraw`` raw data with its ``.cihx`` (XML) or ``.cih`` (text)
  header, through `pyMRAW <https://github.com/ladisk/pyMRAW>`_ for the header and the 8/16-bit
  data (a memory map).  pyMRAW unpacks 12-bit packed data only by reading the whole file into
  memory, so 12-bit frames are unpacked here block by block from a memory map instead
  (two pixels in three bytes, big-nibble first, as pyMRAW does).
- :class:`PimsSource`: any reader of `PIMS <https://soft-matter.github.io/pims>`_, the
  frame-sequence library of trackpy: Phantom ``.cine`` (``pims.Cine``, frame rate from the
  setup block), image sequences given as a glob pattern (``"run3/img_*.png"``), Norpix
  ``.seq`` and SPE files.  PIMS reads frames on demand.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import warnings
from pathlib import Path

import numpy as np

from ..base.errors import InputError
from ._io import one_line
from .frames import FrameSource, to_gray
from .timing import MAX_FPS

__all__ = ["MrawSource", "PimsSource", "MRAW_SUFFIXES", "PIMS_SUFFIXES"]

log = logging.getLogger(__name__)

MRAW_SUFFIXES = (".mraw", ".cihx", ".cih")
PIMS_SUFFIXES = (".cine", ".seq", ".spe")


def _header_of(path: Path) -> tuple[Path, Path]:
    """(header, raw data) of a Photron recording given by any of its files."""
    suffix = path.suffix.lower()
    if suffix in (".cihx", ".cih"):
        raw = path.with_suffix(".mraw")
        if not raw.exists():
            raw = path.with_suffix(".MRAW")
        return path, raw
    for ext in (".cihx", ".cih", ".CIHX", ".CIH"):
        head = path.with_suffix(ext)
        if head.exists():
            return head, path
    raise InputError(
        f"stack={str(path)!r} is not allowed: the Photron header (.cihx or .cih with the same "
        "name) is missing beside the .mraw file"
    )


def unpack12(raw: np.ndarray) -> np.ndarray:
    """Unpack 12-bit packed pixels (3 bytes -> 2 pixels, high nibble first) to uint16.

    Parameters
    ----------
    raw : numpy.ndarray of uint8
        Packed bytes, a multiple of 3.

    Returns
    -------
    numpy.ndarray of uint16
        ``2 * len(raw) // 3`` pixel values in 0..4095.

    Examples
    --------
    >>> import numpy as np
    >>> unpack12(np.array([0xAB, 0xCD, 0xEF], dtype=np.uint8)).tolist() == [0xABC, 0xDEF]
    True
    """
    b = raw.reshape(-1, 3).astype(np.uint16)
    out = np.empty((b.shape[0], 2), dtype=np.uint16)
    out[:, 0] = (b[:, 0] << 4) | (b[:, 1] >> 4)
    out[:, 1] = ((b[:, 1] & 0x0F) << 8) | b[:, 2]
    return out.reshape(-1)


class MrawSource(FrameSource):
    """Frames of a Photron recording (``.mraw`` with ``.cihx``/``.cih``), read lazily.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.mraw``, ``.cihx`` or ``.cih`` file (the other one is found by name).

    Attributes
    ----------
    fps : float
        Record rate from the header (frames/s).
    header : dict
        The header fields as pyMRAW reads them.
    """

    def __init__(self, path: str | os.PathLike):
        import pyMRAW

        path = Path(path)
        self.name = str(path)
        head, raw = _header_of(path)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cih = pyMRAW.get_cih(str(head))
        except Exception as exc:  # xml errors, missing keys, bad numbers
            raise InputError(
                f"stack={str(head)!r} cannot be read as a Photron header: {one_line(exc)}"
            ) from None
        self.header = cih
        try:
            n = int(cih["Total Frame"])
            h, w = int(cih["Image Height"]), int(cih["Image Width"])
            bits = int(cih["Color Bit"])
            fmt = str(cih["File Format"]).lower()
            fps = float(cih["Record Rate(fps)"])
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(
                f"stack={str(head)!r}: the Photron header lacks a field or has a bad value: "
                f"{one_line(exc)}"
            ) from None
        for field, value in (("Total Frame", n), ("Image Width", w), ("Image Height", h)):
            if value < 1:  # checked before the frames are put in shape (not bead_px's fault)
                raise InputError(
                    f"stack={str(head)!r}: {field} {value} is not allowed: a whole number >= 1"
                )
        if not (math.isfinite(fps) and 0 <= fps <= MAX_FPS):
            raise InputError(
                f"stack={str(head)!r}: Record Rate(fps) {fps:g} is not allowed: a frame rate "
                f"0..{MAX_FPS:g} frames/s (0: not recorded)"
            )
        if bits == 12 and (h * w) % 2:
            raise InputError(
                f"stack={str(head)!r}: a 12-bit recording of {w} x {h} pixels is not allowed: "
                "packed 12-bit frames hold an even number of pixels"
            )
        if fmt != "mraw":
            raise InputError(
                f"stack={str(head)!r}: File Format {cih['File Format']!r} is not allowed: "
                "MRaw (export TIFF recordings as a TIFF stack instead)"
            )
        if bits not in (8, 12, 16):
            raise InputError(
                f"stack={str(head)!r}: Color Bit {bits} is not allowed: 8, 12 or 16 "
                "(colour recordings are not supported)"
            )
        if not raw.exists():
            raise InputError(f"stack={str(raw)!r} is not allowed: no such file (the .mraw data)")
        from ..base.io import check_input

        check_input(raw, "stack")  # a folder or a FIFO named .mraw: one line
        need = n * h * w * bits // 8
        size = raw.stat().st_size
        if size < need:
            raise InputError(
                f"stack={str(raw)!r} is truncated: {size} bytes, {n} frames of {w} x {h} "
                f"at {bits} bit need {need}"
            )
        self.fps = fps if fps > 0 else None
        self.n_frames, self.frame_shape, self._bits = n, (h, w), bits
        if bits == 12:
            self._raw = np.memmap(raw, dtype=np.uint8, mode="r", shape=(need,))
            self.dtype = np.dtype(np.uint16)
        else:
            self._raw = pyMRAW.load_images(str(raw), h, w, n, bit=bits, roll_axis=False)
            self.dtype = self._raw.dtype
        self.name = str(raw)

    def _read(self, start: int, stop: int) -> np.ndarray:
        if self._bits != 12:
            return np.array(self._raw[start:stop])
        per = self.frame_shape[0] * self.frame_shape[1] * 3 // 2
        block = unpack12(np.asarray(self._raw[start * per : stop * per]))
        return block.reshape(stop - start, *self.frame_shape)

    def close(self) -> None:
        """Release the memory map."""
        self._raw = None


def check_cine_header(path: str | os.PathLike) -> None:
    """Refuse a Phantom ``.cine`` whose header claims more images than the file can hold.

    PIMS trusts the header's ``image_count``: a corrupt or truncated file claiming 2e9 images
    either fails deep inside the reader or reads whatever bytes follow the offset table as
    image offsets.  The header (44 bytes) and bitmap info (40 bytes) are read with PIMS' own
    field tables and the claim is checked against the file size before PIMS opens the file.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.cine`` file.

    Raises
    ------
    InputError
        If the header is short, or ``image_count`` x (8-byte offset + 8-byte annotation +
        ``bi_image_size`` bytes of pixels) exceeds the file size.
    """
    import struct

    from pims import cine

    name = str(path)
    size = os.path.getsize(path)

    def fields(table, data):
        out, off = {}, 0
        for key, fmt in table:
            st = struct.Struct("<" + fmt)
            if off + st.size > len(data):
                return None
            out[key] = st.unpack_from(data, off)[0]
            off += st.size
        return out

    with open(path, "rb") as fh:
        head = fields(cine.HEADER_FIELDS, fh.read(44))
        if head is None or head.get("type") != b"CI":
            return  # not a CINE header: PIMS gives its own one-line refusal
        fh.seek(int(head["off_image_header"]))
        bitmap = fields(cine.BITMAP_INFO_FIELDS, fh.read(40))
    n = int(head["image_count"])
    per = int(bitmap["bi_image_size"]) if bitmap else 0
    if per <= 0 and bitmap:
        per = (
            int(bitmap["bi_width"])
            * abs(int(bitmap["bi_height"]))
            * max(1, int(bitmap["bi_bit_count"]) // 8)
        )
    need = int(head["off_image_offsets"]) + n * (8 + 8 + max(per, 0))
    if n <= 0 or need > size:
        most = max(0, (size - int(head["off_image_offsets"])) // (16 + max(per, 1)))
        raise InputError(
            f"stack={name!r} is not allowed: its header claims image_count={n} but the file "
            f"({size} bytes) holds at most {most} images of {per} bytes; the recording is "
            "truncated or corrupt"
        )


class PimsSource(FrameSource):
    """Frames of any stack PIMS opens (``pims.open``), e.g. Phantom ``.cine`` or a glob.

    Parameters
    ----------
    path : str or os.PathLike
        A file PIMS knows or a glob pattern of image files.

    Attributes
    ----------
    fps : float or None
        Frame rate recorded in the file (``frame_rate`` of the reader), if any.
    """

    def __init__(self, path: str | os.PathLike):
        import pims

        self.name = str(path)
        if Path(path).suffix.lower() == ".cine":
            check_cine_header(path)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                self._reader = pims.open(str(path))
                first = np.asarray(self._reader[0])
        except InputError:
            raise
        except Exception as exc:  # pims raises many types for unknown or corrupt files
            raise InputError(
                f"stack={self.name!r} cannot be read (PIMS): {one_line(exc)}"
            ) from None
        g = to_gray(first)
        if g.ndim != 2:
            raise InputError(f"stack={self.name!r}: frames of shape {first.shape} are not 2-D")
        self.n_frames = len(self._reader)
        self.frame_shape = (int(g.shape[0]), int(g.shape[1]))
        self.dtype = g.dtype
        rate = getattr(self._reader, "frame_rate", None)
        try:
            rate = float(rate) if rate is not None else None
        except (TypeError, ValueError):
            rate = None
        self.fps = rate if rate and rate > 0 else None

    def _read(self, start: int, stop: int) -> np.ndarray:
        out = np.empty((stop - start, *self.frame_shape), dtype=self.dtype)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                for k, i in enumerate(range(start, stop)):
                    out[k] = to_gray(np.asarray(self._reader[i]))
        except Exception as exc:
            raise InputError(
                f"stack={self.name!r}: frames {start}:{stop} cannot be read: {one_line(exc)}"
            ) from None
        return out

    def close(self) -> None:
        """Close the PIMS reader."""
        r = getattr(self, "_reader", None)
        if r is not None:
            with contextlib.suppress(Exception):
                r.close()
            self._reader = None
