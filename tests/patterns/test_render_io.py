import numpy as np
import pytest
import tifffile

from wetgranular.base.errors import InputError
from wetgranular.experiment import strobe_period
from wetgranular.patterns import (
    PatternParams,
    camera_images,
    simulate,
    strobe_frames,
    write_outputs,
)
from wetgranular.patterns.io import read_fields, write_fields, write_movie


def small(k, **kw):
    base = dict(grid_size=64, box=40.0, radius=16.0, t_end=30.0)
    base.update(kw)
    return PatternParams.default(k, **base)


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_strobe_frames_repeat_every_k_cycles(k):
    rng = np.random.default_rng(k)
    a = rng.standard_normal((8, 8)) + 1j * rng.standard_normal((8, 8))
    fields = np.repeat(a[None], 2 * k + 1, axis=0)
    h = strobe_frames(fields, np.arange(2 * k + 1), k)
    np.testing.assert_allclose(h[k], h[0], atol=1e-12)
    np.testing.assert_allclose(h[0], a.real)
    if k > 1:
        assert np.max(np.abs(h[1] - h[0])) > 0.1


@pytest.fixture(scope="module")
def runs():
    return {k: simulate(small(k, t_end=40.0), n_strobe=12) for k in (2, 3)}


@pytest.mark.parametrize("k", [2, 3])
def test_camera_images_have_strobe_period_k(runs, k):
    r = runs[k]
    assert r.camera.shape == (12, 64, 64)
    assert r.camera.dtype == np.float32
    assert 0 <= r.camera.min()
    assert r.camera.max() <= 1
    found, confidence = strobe_period(r.camera, max_period=6)
    assert found == k
    assert r.summary["strobe_period_detected"] == k
    # noise-free images give the same answer
    clean = camera_images(
        r.strobe_fields, r.strobe_cycles, k, box=r.params.box, radius=r.params.radius
    )
    assert strobe_period(clean, max_period=6)[0] == k


def test_kinks_are_bright(runs):
    r = runs[2]
    img = camera_images(
        r.strobe_fields[:1], r.strobe_cycles[:1], 2, box=r.params.box, radius=r.params.radius
    )[0]
    a = r.strobe_fields[0]
    inner = np.hypot(*np.meshgrid(*r.coords)) < 12
    kink = inner & (np.abs(a) < 0.3 * np.median(np.abs(a[inner])))
    bulk = inner & (np.abs(a) > 0.9 * np.median(np.abs(a[inner])))
    assert kink.any()
    assert img[kink].mean() > img[bulk].mean() + 0.15


@pytest.mark.parametrize(("movie", "fields"), [("gif", "nc"), ("mp4", "zarr")])
def test_write_outputs(tmp_path, runs, movie, fields):
    r = runs[3]
    paths = write_outputs(r, tmp_path / "out", movie=movie, fields=fields)
    for key in ("png", "strobe_tiff", "camera_tiff", "movie", "fields", "tips", "summary"):
        assert (tmp_path / "out").joinpath(paths[key].split("/")[-1]).exists(), key
    stack = tifffile.imread(paths["camera_tiff"])
    assert stack.shape == (12, 64, 64)
    assert stack.dtype == np.uint16
    assert strobe_period(stack, max_period=6)[0] == 3
    times, a, attrs = read_fields(paths["fields"])
    assert a.shape == (len(r.times), 64, 64)
    np.testing.assert_allclose(a[-1], r.fields[-1], atol=1e-6)
    assert attrs["k"] == 3
    assert "wetgranular_version" in attrs
    assert not [p for p in (tmp_path / "out").iterdir() if p.name.startswith(".")]


def test_fields_roundtrip_attrs(tmp_path):
    a = (np.arange(8.0).reshape(2, 2, 2) + 1j).astype(np.complex64)
    x = np.array([0.0, 1.0])
    write_fields(tmp_path / "f.nc", np.array([0.0, 1.0]), a, x, x, {"k": 2, "radius": None})
    t, b, attrs = read_fields(tmp_path / "f.nc")
    np.testing.assert_array_equal(a, b)
    assert attrs["radius"] == "none"


def test_bad_output_names(tmp_path):
    with pytest.raises(InputError, match=r"^fields="):
        write_fields(
            tmp_path / "f.txt", np.zeros(1), np.zeros((1, 2, 2)), np.zeros(2), np.zeros(2), {}
        )
    with pytest.raises(InputError, match=r"^movie="):
        write_movie(tmp_path / "m.avi", np.zeros((2, 4, 4), np.uint8))


def test_outputs_have_the_usual_file_mode(tmp_path):
    import os

    from wetgranular.patterns.io import write_json

    write_json(tmp_path / "s.json", {"a": float("nan")})
    mode = os.stat(tmp_path / "s.json").st_mode & 0o777
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask
    assert (tmp_path / "s.json").read_text().strip() == '{\n  "a": null\n}'
