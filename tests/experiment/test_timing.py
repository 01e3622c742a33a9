"""Time-aware camera input: real frames per cycle, phase binning, missing frame rates."""

import json

import numpy as np
import pytest
import tifffile
from hypothesis import given, settings
from hypothesis import strategies as st

from wetgranular.base.errors import InputError
from wetgranular.cli import main
from wetgranular.experiment import mobility_stack, strobe_frames, strobe_period, synthetic_stack
from wetgranular.experiment.strobe import ALREADY_STROBOSCOPIC
from wetgranular.experiment.timing import Timing


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return exc.value.code, out, err


@pytest.mark.parametrize("k", [2, 3, 4])
def test_non_integer_frames_per_cycle_recover_k(k):
    # 1000 fps at 60 Hz: 16.667 frames per cycle
    s = synthetic_stack((48, 48), period=k, cycles=3 * k + 4, frames_per_cycle=1000 / 60, rng=k)
    t = Timing.resolve(fps=1000.0, f=60.0)
    got, conf = strobe_period(strobe_frames(s.frames, timing=t, phase=0.5), max_period=6)
    assert got == k
    assert conf > 0.5
    # the old integer stride (every frame, i.e. no timing) does not see it
    assert strobe_period(strobe_frames(s.frames, 1), max_period=6)[0] != k


@pytest.mark.parametrize(("fpc", "offset"), [(7.3, 0.0), (12.5, 0.37), (4.0, 0.9)])
def test_strobe_indices_are_one_per_cycle_at_the_phase(fpc, offset):
    t = Timing.resolve(frames_per_cycle=fpc, phase_offset=offset)
    idx = t.strobe_indices(400, phase=0.25)
    x = offset + idx / fpc  # drive position of the chosen frames (cycles)
    err = (x - 0.25 + 0.5) % 1.0 - 0.5
    assert np.all(np.abs(err) <= 0.5 / fpc + 1e-12)  # within half a frame of the phase
    assert np.all(np.diff(np.rint(x - 0.25)) == 1)  # consecutive cycles, none skipped


@settings(max_examples=60, deadline=None)
@given(
    fpc=st.floats(1.0, 40.0),
    offset=st.floats(0.0, 0.999),
    phase=st.floats(0.0, 0.999),
    n=st.integers(1, 300),
)
def test_strobe_indices_property(fpc, offset, phase, n):
    t = Timing.resolve(frames_per_cycle=fpc, phase_offset=offset)
    idx = t.strobe_indices(n, phase=phase)
    assert np.all((idx >= 0) & (idx < n))
    assert np.all(np.diff(idx) > 0)
    x = offset + idx / fpc - phase
    assert np.all(np.abs(x - np.rint(x)) <= 0.5 / fpc + 1e-9)


def test_cycle_and_phase_of_frames():
    t = Timing.resolve(fps=1000, f=60, phase_offset=0.5)
    assert t.cycle_of([0, 8, 9, 24, 25]).tolist() == [0, 0, 1, 1, 2]
    assert t.phase_of(0) == pytest.approx(0.5)
    assert t.phase_bin(np.arange(17), 2).tolist()[:9] == [1] * 9


def test_integer_stride_unchanged():
    t = Timing.resolve(frames_per_cycle=5)
    assert t.strobe_indices(23, phase=0.4).tolist() == [2, 7, 12, 17, 22]


def test_missing_frame_rate_errors():
    with pytest.raises(InputError, match="fps=None is not allowed: the stack x does not record"):
        Timing.resolve(f=60.0, source="the stack x")
    with pytest.raises(InputError, match="f=None is not allowed: with --fps 1000"):
        Timing.resolve(fps=1000.0)
    with pytest.raises(InputError, match="recorded at 1000 frames/s"):
        Timing.resolve(recorded_fps=1000.0)
    with pytest.raises(InputError, match="must be put in drive cycles"):
        Timing.resolve(required=True)
    with pytest.raises(InputError, match="disagrees with fps / f"):
        Timing.resolve(fps=1000, f=60, frames_per_cycle=16)
    for bad in (0, -3, float("nan"), "x", True):
        with pytest.raises(InputError, match="frames_per_cycle="):
            Timing.resolve(frames_per_cycle=bad)
    assert Timing.resolve() is None
    assert Timing.resolve(recorded_fps=500, f=50).frames_per_cycle == 10


def test_mobility_per_cycle_with_real_frames_per_cycle():
    s = synthetic_stack((64, 64), period=2, cycles=6, frames_per_cycle=12.5, rng=1)
    maps = mobility_stack(s.frames, 4, per_cycle=True, timing=s.timing, normalized=True)
    assert maps.shape[0] == 6
    for c in range(6):
        mob, _ = s.map_mask(c)
        # mobile regions decorrelate between frames: low correlation where planted
        assert maps[c][mob].mean() < 0.4 < maps[c][~mob].mean()
    bins = mobility_stack(s.frames, 4, phase_bins=5, timing=s.timing)
    assert bins.shape == (5, 60, 60)
    with pytest.raises(InputError, match="frames_per_cycle"):
        mobility_stack(s.frames, 4, phase_bins=3)


def test_cli_strobe_1000fps_at_60hz(tmp_path, capsys):
    # a 1000 fps recording with its frame rate in the file (ImageJ TIFF)
    code, _, err = run(
        [
            "synth",
            "stack",
            "--out",
            tmp_path / "rec.tif",
            "--period",
            "3",
            "--fps",
            "1000",
            "--f",
            "60",
            "--cycles",
            "12",
            "--size",
            "48",
        ],
        capsys,
    )
    assert code == 0, err
    code, out, err = run(["strobe", tmp_path / "rec.tif", "--json"], capsys)
    assert code == 2
    assert "recorded at 1000 frames/s" in err
    assert "--f" in err
    code, out, err = run(
        ["strobe", tmp_path / "rec.tif", "--f", "60Hz", "--phase", "0.5", "--json"], capsys
    )
    assert code == 0, err
    d = json.loads(out)
    assert d["period"] == 3
    assert d["timing"]["frames_per_cycle"] == pytest.approx(16.6667, rel=1e-4)
    # the same frames without a frame rate in the file: --f alone is an error
    with tifffile.TiffFile(tmp_path / "rec.tif") as tf:
        arr = tf.asarray()
    tifffile.imwrite(tmp_path / "plain.tif", arr)
    code, out, err = run(["strobe", tmp_path / "plain.tif", "--f", "60"], capsys)
    assert code == 2
    assert "fps=None is not allowed" in err
    code, out, err = run(
        ["strobe", tmp_path / "plain.tif", "--fps", "1000", "--f", "60", "--phase", "0.5"],
        capsys,
    )
    assert code == 0
    assert "period k = 3" in out


def test_cli_photron_recording(tmp_path, capsys):
    code, _, err = run(
        [
            "synth",
            "stack",
            "--out",
            tmp_path / "rec.cih",
            "--period",
            "2",
            "--fps",
            "1000",
            "--f",
            "60",
            "--cycles",
            "10",
            "--size",
            "48",
        ],
        capsys,
    )
    assert code == 0, err
    assert (tmp_path / "rec.mraw").exists()
    code, out, err = run(
        ["strobe", tmp_path / "rec.mraw", "--f", "60", "--phase", "0.5", "--json"], capsys
    )
    assert code == 0, err
    assert json.loads(out)["period"] == 2
    code, out, err = run(
        [
            "mobility",
            tmp_path / "rec.cih",
            "--bead-px",
            "4",
            "--f",
            "60",
            "--per-cycle",
            "--out",
            tmp_path / "m.png",
            "--px-size",
            "0.05mm",
            "--json",
        ],
        capsys,
    )
    assert code == 0, err
    d = json.loads(out)
    assert d["map_shape"][0] == 10
    assert d["px_size_m"] == pytest.approx(5e-5)
    assert (tmp_path / "m.png").exists()
    assert (tmp_path / "m.pdf").exists()


def test_cli_mobility_per_cycle_needs_timing(tmp_path, capsys):
    s = synthetic_stack((32, 32), period=2, cycles=3, frames_per_cycle=4, rng=0)
    np.save(tmp_path / "s.npy", s.frames)
    code, out, err = run(
        [
            "mobility",
            tmp_path / "s.npy",
            "--bead-px",
            "3",
            "--per-cycle",
            "--npy",
            tmp_path / "m.npy",
        ],
        capsys,
    )
    assert code == 2
    assert "must be put in drive cycles" in err
    assert not (tmp_path / "m.npy").exists()


def test_cli_mobility_netcdf_in_mm_with_radius_px(tmp_path, capsys):
    import xarray as xr

    s = synthetic_stack((40, 40), period=2, cycles=3, frames_per_cycle=5.5, rng=0)
    np.save(tmp_path / "s.npy", s.frames)
    code, out, err = run(
        [
            "mobility",
            tmp_path / "s.npy",
            "--bead-px",
            "4",
            "--fps",
            "330",
            "--f",
            "60",
            "--phase-bins",
            "4",
            "--radius-px",
            "800",
            "--nc",
            tmp_path / "m.nc",
            "--json",
        ],
        capsys,
    )
    assert code == 0, err
    with xr.open_dataset(tmp_path / "m.nc", engine="h5netcdf") as ds:
        assert ds["x"].attrs["units"] == "mm"
        assert ds.sizes["phase_bin"] == 4
        # pixel size R / 800 = 0.1 mm; first window centre at d/2 = 2 px
        assert float(ds["x"][0]) == pytest.approx(0.2)
        assert ds.attrs["px_size_m"] == pytest.approx(1e-4)
    d = json.loads(out)
    assert d["timing"]["frames_per_cycle"] == pytest.approx(5.5)


def test_mean_mobility_map_of_a_recording_needs_no_frequency(tmp_path, capsys):
    s = synthetic_stack((32, 32), period=2, cycles=2, frames_per_cycle=5, rng=0)
    tifffile.imwrite(tmp_path / "r.tif", s.frames, imagej=True, metadata={"finterval": 0.001})
    code, out, err = run(
        ["mobility", tmp_path / "r.tif", "--bead-px", "3", "--npy", tmp_path / "m.npy"], capsys
    )
    assert code == 0, err
    code, out, err = run(
        [
            "mobility",
            tmp_path / "r.tif",
            "--bead-px",
            "3",
            "--per-cycle",
            "--npy",
            tmp_path / "c.npy",
        ],
        capsys,
    )
    assert code == 2
    assert "recorded at 1000 frames/s" in err


def _plain_tif(tmp_path):
    """A period-3 stack of 5 frames per cycle in a TIFF without a frame interval."""
    s = synthetic_stack((48, 48), period=3, cycles=12, frames_per_cycle=5, rng=3)
    tifffile.imwrite(tmp_path / "rec.tif", s.frames)
    with tifffile.TiffFile(tmp_path / "rec.tif") as tf:
        assert not (tf.imagej_metadata or {}).get("finterval")
    return tmp_path / "rec.tif"


@pytest.mark.parametrize("json_out", [False, True])
def test_strobe_without_timing_is_an_error_not_period_1(tmp_path, capsys, json_out):
    """No frame interval in the file, no --fps, no --frames-per-cycle: one line naming the
    three ways to give the timing, exit 2 (issue 25: it printed "period k = 1", exit 0)."""
    rec = _plain_tif(tmp_path)
    code, out, err = run(["strobe", rec] + (["--json"] if json_out else []), capsys)
    assert code == 2
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("error: frames_per_cycle=None is not allowed")
    for way in ("--fps", "--f", "--frames-per-cycle", "frame interval", "rec.tif"):
        assert way in lines[0], way
    assert "Traceback" not in err


def test_strobe_frames_per_cycle_1_says_the_stack_is_already_stroboscopic(tmp_path, capsys):
    """--frames-per-cycle 1: one info line on stderr (text and JSON) and the JSON says so."""
    rec = _plain_tif(tmp_path)
    with tifffile.TiffFile(rec) as tf:
        tifffile.imwrite(tmp_path / "strobed.tif", tf.asarray()[::5])  # one frame per cycle
    argv = ["strobe", tmp_path / "strobed.tif", "--frames-per-cycle", "1", "--max-period", "4"]
    code, out, err = run(argv, capsys)
    assert code == 0, err
    assert "period k = 3" in out
    assert err.splitlines() == [f"info: {ALREADY_STROBOSCOPIC}"]
    assert "already stroboscopic" in err
    code, out, err = run(argv + ["--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["period"] == 3
    assert d["stroboscopic"] is True
    assert d["timing"]["stroboscopic"] is True
    assert "already stroboscopic" in d["note"]
    assert err.splitlines() == [f"info: {ALREADY_STROBOSCOPIC}"]
    # 5 frames per cycle is not stroboscopic: no note
    code, out, err = run(["strobe", rec, "--frames-per-cycle", "5", "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["period"] == 3
    assert d["stroboscopic"] is False
    assert "note" not in d
    assert err == ""
