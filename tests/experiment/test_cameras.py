"""Camera readers on small files written in their formats by the tests (issue 14 section 2)."""

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import tifffile

from wetgranular.base.errors import InputError
from wetgranular.experiment import open_frames, strobe_frames, strobe_period, synthetic_stack
from wetgranular.experiment.cameras import MrawSource, PimsSource, unpack12
from wetgranular.experiment.timing import Timing

sys.path.insert(0, str(Path(__file__).parent))
from camera_files import pack12, write_cihx, write_cine  # noqa: E402


def frames(n=6, h=10, w=12, top=255, dtype=np.uint8, seed=0):
    return np.random.default_rng(seed).integers(0, top + 1, size=(n, h, w)).astype(dtype)


@pytest.mark.parametrize(("bits", "dtype", "top"), [(8, np.uint8, 255), (16, np.uint16, 4095)])
def test_mraw_written_by_pymraw_reads_back_lazily(tmp_path, bits, dtype, top):
    import pyMRAW

    fr = frames(top=top, dtype=dtype)
    _mraw, cih = pyMRAW.save_mraw(
        fr, str(tmp_path / "rec.cih"), bit_depth=bits, info_dict={"Record Rate(fps)": 1000}
    )
    for name in ("rec.cih", "rec.mraw"):
        src = open_frames(tmp_path / name)
        assert isinstance(src, MrawSource)
        assert src.fps == 1000.0
        assert len(src) == 6
        assert src.frame_shape == (10, 12)
        assert isinstance(src._raw, np.memmap)  # nothing read into memory up front
        np.testing.assert_array_equal(src.read(2, 5), fr[2:5])
        src.close()


def test_mraw_12bit_cihx_matches_pymraw_full_read(tmp_path):
    import pyMRAW

    fr = frames(n=4, h=6, w=8, top=4095, dtype=np.uint16, seed=3)
    (tmp_path / "r12.mraw").write_bytes(pack12(fr))
    write_cihx(tmp_path / "r12.cihx", 4, 6, 8, 12, 1000)
    src = open_frames(tmp_path / "r12.cihx")
    assert src.fps == 1000.0
    assert src.dtype == np.uint16
    np.testing.assert_array_equal(src.read(1, 3), fr[1:3])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref, cih = pyMRAW.load_video(str(tmp_path / "r12.cihx"))
    np.testing.assert_array_equal(src.read(0, 4), np.asarray(ref))
    assert cih["Record Rate(fps)"] == 1000.0


def test_unpack12_known_bytes():
    assert unpack12(np.array([0x12, 0x34, 0x56, 0xFF, 0xF0, 0x00], np.uint8)).tolist() == [
        0x123,
        0x456,
        0xFFF,
        0x000,
    ]


def test_mraw_errors(tmp_path):
    fr = frames(n=4, h=6, w=8)
    (tmp_path / "t.mraw").write_bytes(fr.tobytes()[:-10])
    write_cihx(tmp_path / "t.cihx", 4, 6, 8, 8, 500)
    with pytest.raises(InputError, match="truncated"):
        open_frames(tmp_path / "t.mraw")
    (tmp_path / "alone.mraw").write_bytes(fr.tobytes())
    with pytest.raises(InputError, match="header"):
        open_frames(tmp_path / "alone.mraw")
    (tmp_path / "bad.cihx").write_text("<cih><nothing/></cih>")
    (tmp_path / "bad.mraw").write_bytes(b"")
    with pytest.raises(InputError, match="Photron header"):
        open_frames(tmp_path / "bad.cihx")
    write_cihx(tmp_path / "c.cihx", 4, 6, 8, 24, 500)
    (tmp_path / "c.mraw").write_bytes(b"\0" * 10000)
    with pytest.raises(InputError, match="Color Bit 24"):
        open_frames(tmp_path / "c.cihx")


@pytest.mark.parametrize(("dtype", "top"), [(np.uint8, 255), (np.uint16, 4095)])
def test_cine_reader(tmp_path, dtype, top):
    fr = frames(top=top, dtype=dtype)
    src = open_frames(write_cine(tmp_path / "a.cine", fr, 2000))
    assert isinstance(src, PimsSource)
    assert src.fps == 2000.0
    assert len(src) == 6
    assert src.frame_shape == (10, 12)
    np.testing.assert_array_equal(src.read(0, 6), fr)
    src.close()


def test_corrupt_cine_is_one_line(tmp_path):
    (tmp_path / "x.cine").write_bytes(b"CI" + b"\0" * 20)
    with pytest.raises(InputError, match="cannot be read"):
        open_frames(tmp_path / "x.cine")


def test_image_pattern_through_pims(tmp_path):
    import imageio.v3 as iio

    fr = frames(n=3)
    for i in range(3):
        iio.imwrite(tmp_path / f"img_{i:02d}.png", fr[i])
    src = open_frames(str(tmp_path / "img_*.png"))
    assert isinstance(src, PimsSource)
    assert len(src) == 3
    assert src.fps is None
    np.testing.assert_array_equal(src.read(0, 3), fr)
    with pytest.raises(InputError, match="matches no file"):
        open_frames(str(tmp_path / "none_*.png"))


def test_imagej_tiff_frame_interval_gives_fps(tmp_path):
    fr = frames()
    tifffile.imwrite(tmp_path / "s.tif", fr, imagej=True, metadata={"finterval": 0.001})
    src = open_frames(tmp_path / "s.tif")
    assert src.fps == pytest.approx(1000.0)
    tifffile.imwrite(tmp_path / "plain.tif", fr)
    assert open_frames(tmp_path / "plain.tif").fps is None


def test_1000fps_recording_at_60hz_through_cine_gives_k3(tmp_path):
    # a high-speed recording as it leaves the camera: the frame rate comes from the file
    s = synthetic_stack((48, 48), period=3, cycles=10, frames_per_cycle=1000 / 60, rng=4)
    src = open_frames(write_cine(tmp_path / "rec.cine", s.frames, 1000))
    t = Timing.resolve(f=60.0, recorded_fps=src.fps)
    assert t.frames_per_cycle == pytest.approx(16.6667, rel=1e-4)
    k, conf = strobe_period(strobe_frames(src, timing=t, phase=0.5), 4)
    assert k == 3
    assert conf > 0.5
