import shutil

import imageio.v3 as iio
import numpy as np
import pytest
import tifffile

from wetgranular.base.errors import InputError
from wetgranular.experiment import (
    ArraySource,
    FolderSource,
    GeneratorSource,
    NpySource,
    TiffSource,
    VideoSource,
    open_frames,
)


@pytest.fixture
def frames(rng):
    return rng.integers(0, 255, size=(13, 24, 32)).astype(np.uint8)


def _all(src, block=4):
    return np.concatenate([b for _, b in src.blocks(block)])


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32])
@pytest.mark.parametrize("imagej", [False, True])
def test_tiff_blocks(tmp_path, frames, dtype, imagej):
    data = frames.astype(dtype)
    p = tmp_path / "s.tif"
    if imagej and dtype == np.float32:
        tifffile.imwrite(p, data, imagej=True)
    else:
        tifffile.imwrite(p, data, imagej=imagej)
    with open_frames(p) as src:
        assert isinstance(src, TiffSource)
        assert src.shape == (13, 24, 32)
        assert src.dtype == np.dtype(dtype)
        np.testing.assert_array_equal(_all(src, 5), data)
        np.testing.assert_array_equal(src.frame(7), data[7])
        np.testing.assert_array_equal(src.read(3, 9), data[3:9])


def test_tiff_single_frame_and_rgb(tmp_path, frames):
    p = tmp_path / "one.tif"
    tifffile.imwrite(p, frames[0])
    src = open_frames(p)
    assert len(src) == 1
    assert src.frame_shape == (24, 32)
    rgb = np.stack([frames, frames, frames], axis=-1)
    p = tmp_path / "rgb.tif"
    tifffile.imwrite(p, rgb, photometric="rgb")
    src = open_frames(p)
    assert src.shape == (13, 24, 32)
    np.testing.assert_allclose(src.frame(2), frames[2], atol=1e-3)


def test_npy_and_array(tmp_path, frames):
    p = tmp_path / "s.npy"
    np.save(p, frames)
    src = open_frames(p)
    assert isinstance(src, NpySource)
    np.testing.assert_array_equal(_all(src), frames)
    src = open_frames(frames)
    assert isinstance(src, ArraySource)
    assert open_frames(src) is src


def test_folder_of_png(tmp_path, frames):
    d = tmp_path / "imgs"
    d.mkdir()
    for i, f in enumerate(frames):
        iio.imwrite(d / f"f{i:03d}.png", f)
    (d / "notes.txt").write_text("ignored")
    src = open_frames(d)
    assert isinstance(src, FolderSource)
    assert len(src) == 13
    np.testing.assert_array_equal(_all(src), frames)
    single = open_frames(d / "f004.png")
    np.testing.assert_array_equal(single.frame(0), frames[4])


def test_video(tmp_path, rng):
    pytest.importorskip("imageio_ffmpeg")
    vid = np.repeat(np.linspace(20, 230, 8)[:, None, None], 64 * 64, axis=1).reshape(8, 64, 64)
    p = tmp_path / "v.mp4"
    iio.imwrite(p, vid.astype(np.uint8), plugin="FFMPEG", fps=10)
    src = open_frames(p)
    assert isinstance(src, VideoSource)
    assert src.frame_shape == (64, 64)
    assert len(src) == 8
    got = _all(src, 3)
    np.testing.assert_allclose(got.mean(axis=(1, 2)), vid.mean(axis=(1, 2)), atol=6)
    src.close()


def test_generator_source():
    src = GeneratorSource(lambda i: np.full((4, 5), i, np.uint8), 6, (4, 5))
    assert _all(src, 4)[:, 0, 0].tolist() == [0, 1, 2, 3, 4, 5]
    bad = GeneratorSource(lambda i: np.zeros((4, 5 + (i == 3)), np.uint8), 6, (4, 5))
    with pytest.raises(InputError, match="mixed shape"):
        _all(bad)


def test_truncated_tiff(tmp_path, frames):
    p = tmp_path / "s.tif"
    tifffile.imwrite(p, frames)
    data = p.read_bytes()
    t = tmp_path / "trunc.tif"
    t.write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="truncated") as exc:  # noqa: PT012 - open or read
        _all(open_frames(t))
    assert "\n" not in str(exc.value)


def test_truncated_imagej_and_multipage(tmp_path, frames):
    p = tmp_path / "ij.tif"
    tifffile.imwrite(p, frames, imagej=True)
    t = tmp_path / "t.tif"
    t.write_bytes(p.read_bytes()[:-500])
    with pytest.raises(InputError):
        _all(open_frames(t))
    p = tmp_path / "multi.tif"
    with tifffile.TiffWriter(p) as w:
        for f in frames:
            w.write(f, compression="zlib")
    t.write_bytes(p.read_bytes()[: len(p.read_bytes()) * 2 // 3])
    with pytest.raises(InputError):
        _all(open_frames(t))


def test_garbage_files(tmp_path):
    for name in ("junk.tif", "junk.npy", "junk.mp4"):
        p = tmp_path / name
        p.write_bytes(b"this is not an image at all" * 10)
        with pytest.raises(InputError, match="cannot be read"):
            _all(open_frames(p))
    p = tmp_path / "junk.png"
    p.write_bytes(b"not a png")
    with pytest.raises(InputError, match="cannot be read"):
        open_frames(p)


def test_mixed_shape_tiff(tmp_path, frames):
    p = tmp_path / "mixed.tif"
    with tifffile.TiffWriter(p) as w:
        w.write(frames[0])
        w.write(frames[1, :20, :30])
    with pytest.raises(InputError, match="mixed shape"):
        open_frames(p)


def test_mixed_shape_folder(tmp_path, frames):
    d = tmp_path / "imgs"
    d.mkdir()
    for i in range(5):
        iio.imwrite(d / f"f{i}.png", frames[i] if i != 3 else frames[i, :20])
    src = open_frames(d)
    with pytest.raises(InputError, match="mixed shape: f0.png is .*f3.png"):
        _all(src)


def test_missing_and_unsupported(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        open_frames(tmp_path / "nope.tif")
    (tmp_path / "x.xyz").write_text("x")
    with pytest.raises(InputError, match="not allowed"):
        open_frames(tmp_path / "x.xyz")
    e = tmp_path / "empty"
    e.mkdir()
    with pytest.raises(InputError, match="no image"):
        open_frames(e)
    shutil.rmtree(e)


def test_read_range_checked(frames):
    src = open_frames(frames)
    with pytest.raises(InputError, match="13 frames"):
        src.read(10, 20)
    with pytest.raises(InputError, match="shape"):
        open_frames(np.zeros((3, 4, 5, 6, 7)))
