import contextlib
import io
import json
import os
import shutil

import imageio.v3 as iio
import numpy as np
import pytest
import tifffile

from wetgranular.cli import main


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return exc.value.code, out, err


def n_colours(img):
    """Distinct RGB colours of an 8-bit image (one integer per pixel: fast, unlike rows)."""
    assert img.dtype == np.uint8, img.dtype
    rgb = img[..., :3].astype(np.uint32).reshape(-1, 3)
    return np.unique((rgb[:, 0] << 16) | (rgb[:, 1] << 8) | rgb[:, 2]).size


def no_leftovers(folder, final):
    names = os.listdir(folder)
    assert final not in names
    assert not [n for n in names if n.startswith(f".{final}.")], names


def _cli_ok(argv):
    """Run the CLI in-process outside a test (no capsys): exit code 0 or the stderr shown."""
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        with pytest.raises(SystemExit) as exc:
            main([str(a) for a in argv])
    assert exc.value.code == 0, err.getvalue()


@pytest.fixture(scope="module")
def _synth_inputs(tmp_path_factory):
    """The synthetic inputs, written once by the CLI; every test gets its own copy."""
    tmp_path = tmp_path_factory.mktemp("synth")
    _cli_ok(["experiment", "synth", "observations", "--out", tmp_path / "obs.csv"])
    _cli_ok(
        [
            "experiment",
            "synth",
            "stack",
            "--out",
            tmp_path / "s2.tif",
            "--period",
            "2",
            "--size",
            "64",
            "--cycles",
            "8",
            "--frames-per-cycle",
            "5",
        ]
    )
    _cli_ok(
        [
            "experiment",
            "synth",
            "stack",
            "--out",
            tmp_path / "s3.tif",
            "--period",
            "3",
            "--size",
            "64",
            "--cycles",
            "12",
            "--frames-per-cycle",
            "4",
            "--dtype",
            "uint16",
        ]
    )
    return tmp_path


@pytest.fixture
def synth_dir(_synth_inputs, tmp_path):
    for name in ("obs.csv", "s2.tif", "s3.tif"):
        shutil.copy2(_synth_inputs / name, tmp_path / name)
    assert sorted(os.listdir(tmp_path)) == sorted(os.listdir(_synth_inputs))
    return tmp_path


def test_stability_command(synth_dir, capsys):
    code, out, err = run(
        ["experiment", "stability", synth_dir / "obs.csv", "--figure", synth_dir / "st.png"],
        capsys,
    )
    assert code == 0, err
    assert "spirals" in out
    assert "hysteresis" in out
    assert (synth_dir / "st.png").stat().st_size > 1000
    code, out, _ = run(["experiment", "stability", synth_dir / "obs.csv", "--json"], capsys)
    d = json.loads(out)
    assert {b["state"] for b in d["boundaries"]} >= {"standing_waves", "spirals"}


def test_mobility_command_outputs(synth_dir, capsys):
    s = synth_dir / "s2.tif"
    code, out, err = run(
        [
            "experiment",
            "mobility",
            s,
            "--bead-px",
            "4",
            "--frames-per-cycle",
            "5",
            "--figure",
            synth_dir / "m.png",
            "--npy",
            synth_dir / "m.npy",
            "--nc",
            synth_dir / "m.nc",
            "--json",
        ],
        capsys,
    )
    assert code == 0, err
    summary = json.loads(out)
    assert summary["map_shape"] == [60, 60]
    m = np.load(synth_dir / "m.npy")
    assert m.shape == (60, 60)
    import xarray as xr

    with xr.open_dataset(synth_dir / "m.nc", engine="h5netcdf") as ds:
        np.testing.assert_allclose(ds["mobility"].values, m)
        assert ds["mobility"].attrs["units"] == "intensity^2"
        assert ds.attrs["bead_px"] == 4
    code, out, err = run(
        [
            "experiment",
            "mobility",
            s,
            "--bead-px",
            "4",
            "--frames-per-cycle",
            "5",
            "--per-cycle",
            "--normalized",
            "--progress",
            "--npy",
            synth_dir / "pc.npy",
            "--figure",
            synth_dir / "pc.png",
            "--nc",
            synth_dir / "pc.nc",
        ],
        capsys,
    )
    assert code == 0, err
    pc = np.load(synth_dir / "pc.npy")
    assert pc.shape == (8, 60, 60)
    assert np.all(np.abs(pc) <= 1)
    assert oct((synth_dir / "pc.npy").stat().st_mode & 0o777) != oct(0o600)


def test_strobe_command(synth_dir, capsys):
    code, out, err = run(
        [
            "experiment",
            "strobe",
            synth_dir / "s3.tif",
            "--frames-per-cycle",
            "4",
            "--phase-index",
            "1",
            "--json",
            "--figure",
            synth_dir / "avg.png",
        ],
        capsys,
    )
    assert code == 0, err
    d = json.loads(out)
    assert d["period"] == 3
    assert d["confidence"] > 0.5
    assert d["cycles"] == 12
    avg = iio.imread(synth_dir / "avg.png")  # the cycle average: a picture, not a flat image
    assert min(avg.shape[:2]) > 32
    # the range of its byte values (np.ptp of a float copy of the 300-dpi image took 0.5 s)
    assert int(avg.max()) - int(avg.min()) > 50
    code, out, _ = run(
        ["experiment", "strobe", synth_dir / "s2.tif", "--frames-per-cycle", "5"], capsys
    )
    assert code == 0
    assert "period k = 2" in out


def test_strobe_on_folder_and_npy(synth_dir, capsys):
    fr = tifffile.imread(synth_dir / "s3.tif")[::4]
    d = synth_dir / "frames"
    d.mkdir()
    for i, f in enumerate(fr):
        iio.imwrite(d / f"{i:03d}.png", f)
    code, out, err = run(["experiment", "strobe", d, "--frames-per-cycle", "1", "--json"], capsys)
    assert code == 0, err
    assert json.loads(out)["period"] == 3
    np.save(synth_dir / "st.npy", fr)
    argv = [
        "experiment",
        "strobe",
        synth_dir / "st.npy",
        "--frames-per-cycle",
        "1",
        "--json",
        "--max-period",
    ]
    code, out, err = run(argv + ["4"], capsys)
    assert code == 0
    assert json.loads(out)["period"] == 3


def test_accel_commands(tmp_path, capsys):
    code, _, err = run(
        [
            "experiment",
            "synth",
            "accel",
            "--out",
            tmp_path / "tr.csv",
            "--f",
            "60",
            "--gamma",
            "11",
        ],
        capsys,
    )
    assert code == 0, err
    code, out, err = run(
        ["experiment", "accel", tmp_path / "tr.csv", "--f", "60Hz", "--json"], capsys
    )
    assert code == 0, err
    d = json.loads(out)
    assert d["gamma"] == pytest.approx(11, abs=0.01)
    code, _, err = run(
        [
            "experiment",
            "synth",
            "accel-sweep",
            "--out",
            tmp_path / "sw",
            "--f",
            "60",
            "--gamma",
            "10:20:0.5",
            "--gamma-gas",
            "14.3",
            "--duration",  # 12 cycles per trace (default 30): the same transition, 2.5x less I/O
            "0.2",
        ],
        capsys,
    )
    assert code == 0, err
    files = sorted((tmp_path / "sw").glob("trace_*.csv"))
    assert len(files) == 21
    code, out, err = run(
        ["experiment", "accel", *files, "--f", "60", "--json", "--figure", tmp_path / "noise.png"],
        capsys,
    )
    assert code == 0, err
    tr = json.loads(out)["gas_transition"]
    assert abs(tr["gamma"] - 14.3) <= tr["uncertainty"]
    fig = iio.imread(tmp_path / "noise.png")  # the noise-against-Gamma figure shows data
    assert fig.ndim == 3
    assert min(fig.shape[:2]) > 100
    assert n_colours(fig) >= 8
    code, out, err = run(["experiment", "accel", tmp_path / "sw", "--f", "60"], capsys)
    assert code == 0, err
    assert "liquid-to-gas transition at Gamma = 14.25" in out


def test_melt_command(tmp_path, capsys):
    code, _, err = run(
        [
            "experiment",
            "synth",
            "melt",
            "--out",
            tmp_path / "mt",
            "--gamma",
            "4:9:0.25",
            "--gamma-melt",
            "7.1",
            "--size",
            "48",
        ],
        capsys,
    )
    assert code == 0, err
    code, out, err = run(
        [
            "experiment",
            "melt",
            tmp_path / "mt" / "manifest.csv",
            "--json",
            "--figure",
            tmp_path / "melt.png",
        ],
        capsys,
    )
    assert code == 0, err
    tr = json.loads(out)["melting_transition"]
    assert abs(tr["gamma"] - 7.1) <= tr["uncertainty"]
    stacks = sorted((tmp_path / "mt").glob("stack_*.tif"))
    code, out, err = run(["experiment", "melt", *stacks, "--gamma", "4:9:0.25"], capsys)
    assert code == 0, err
    assert "solid-to-liquid transition at Gamma = 7.125" in out


# ------------------------------------------------------------------------------ bad input
def assert_one_line_error(code, err):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    assert "Traceback" not in err


def test_bad_truncated_tiff(synth_dir, capsys):
    data = (synth_dir / "s2.tif").read_bytes()
    (synth_dir / "t.tif").write_bytes(data[: len(data) // 3])
    for argv in (
        [
            "experiment",
            "mobility",
            synth_dir / "t.tif",
            "--bead-px",
            "4",
            "--figure",
            synth_dir / "m.png",
            "--npy",
            synth_dir / "m.npy",
        ],
        [
            "experiment",
            "strobe",
            synth_dir / "t.tif",
            "--frames-per-cycle",
            "5",
            "--figure",
            synth_dir / "a.png",
        ],
    ):
        code, _, err = run(argv, capsys)
        assert_one_line_error(code, err)
        assert "truncated" in err
        for f in ("m.png", "m.npy", "a.png"):
            no_leftovers(synth_dir, f)


def test_bad_unreadable_files(tmp_path, capsys):
    (tmp_path / "junk.tif").write_bytes(b"nope" * 100)
    (tmp_path / "junk.mp4").write_bytes(b"nope" * 100)
    for name in ("junk.tif", "junk.mp4"):
        code, _, err = run(
            [
                "experiment",
                "mobility",
                tmp_path / name,
                "--bead-px",
                "3",
                "--figure",
                tmp_path / "m.png",
            ],
            capsys,
        )
        assert_one_line_error(code, err)
        no_leftovers(tmp_path, "m.png")
    code, _, err = run(["experiment", "strobe", tmp_path / "missing.tif"], capsys)
    assert_one_line_error(code, err)


def test_bad_mixed_shapes_late_in_the_stack(tmp_path, capsys, rng):
    d = tmp_path / "imgs"
    d.mkdir()
    for i in range(12):
        shape = (32, 32) if i != 9 else (32, 30)
        iio.imwrite(d / f"{i:03d}.png", rng.integers(0, 255, shape).astype(np.uint8))
    code, _, err = run(
        [
            "experiment",
            "mobility",
            d,
            "--bead-px",
            "3",
            "--figure",
            tmp_path / "m.png",
            "--npy",
            tmp_path / "m.npy",
            "--per-cycle",
            "--frames-per-cycle",
            "2",
        ],
        capsys,
    )
    assert_one_line_error(code, err)
    assert "mixed shape" in err
    no_leftovers(tmp_path, "m.png")
    no_leftovers(tmp_path, "m.npy")
    p = tmp_path / "mixed.tif"
    with tifffile.TiffWriter(p) as w:
        w.write(np.zeros((16, 16), np.uint8))
        w.write(np.zeros((16, 12), np.uint8))
    code, _, err = run(["experiment", "strobe", p, "--frames-per-cycle", "1"], capsys)
    assert_one_line_error(code, err)
    assert "mixed shape" in err


def test_bad_bead_larger_than_frame(synth_dir, capsys):
    code, _, err = run(
        [
            "experiment",
            "mobility",
            synth_dir / "s2.tif",
            "--bead-px",
            "80",
            "--figure",
            synth_dir / "m.png",
        ],
        capsys,
    )
    assert_one_line_error(code, err)
    assert "bead_px=80" in err
    assert "smaller than the frame (64 x 64 px)" in err
    no_leftovers(synth_dir, "m.png")


def test_bad_trace_too_short(tmp_path, capsys):
    t = np.arange(100) / 20000.0
    p = tmp_path / "short.csv"
    p.write_text("t,a\n" + "\n".join(f"{x},{np.sin(x)}" for x in t))
    code, _, err = run(["experiment", "accel", p, "--f", "60", "--json"], capsys)
    assert_one_line_error(code, err)
    assert "too short for f=60 Hz" in err
    code, _, err = run(
        ["experiment", "accel", p, p, "--f", "60", "--figure", tmp_path / "n.png"], capsys
    )
    assert_one_line_error(code, err)
    no_leftovers(tmp_path, "n.png")
    code, _, err = run(["experiment", "accel", p, "--f", "-3"], capsys)
    assert_one_line_error(code, err)


def test_bad_observations(tmp_path, capsys, caplog):
    p = tmp_path / "o.csv"
    p.write_text("run,direction,f_Hz,gamma,states\n1,down,40,5,gas\n1,down,40,4,gas;gas\n")
    code, _, err = run(["experiment", "stability", p, "--figure", tmp_path / "st.png"], capsys)
    assert_one_line_error(code, err)
    assert "line 3" in err
    assert "repeated" in err
    no_leftovers(tmp_path, "st.png")
    # a state outside the vocabulary is a user state: drawn, with one warning
    p.write_text("run,direction,f_Hz,gamma,states\n1,down,40,5,gas\n1,down,40,4,plasma\n")
    code, out, err = run(["experiment", "stability", p, "--figure", tmp_path / "st.png"], capsys)
    assert code == 0
    assert "plasma" in out
    assert sum("user states" in r.getMessage() for r in caplog.records) == 1


def test_bad_output_names(synth_dir, capsys):
    code, _, err = run(
        [
            "experiment",
            "stability",
            synth_dir / "obs.csv",
            "--figure",
            synth_dir / "nodir" / "st.png",
        ],
        capsys,
    )
    assert_one_line_error(code, err)
    code, _, err = run(
        ["experiment", "stability", synth_dir / "obs.csv", "--figure", synth_dir / "st.xyz"],
        capsys,
    )
    assert_one_line_error(code, err)
    code, _, err = run(["experiment", "mobility", synth_dir / "s2.tif", "--bead-px", "4"], capsys)
    assert_one_line_error(code, err)
    code, _, err = run(["experiment", "synth", "nonsense", "--out", synth_dir / "x.csv"], capsys)
    assert_one_line_error(code, err)
    (synth_dir / "full").mkdir()
    (synth_dir / "full" / "x").write_text("x")
    code, _, err = run(["experiment", "synth", "melt", "--out", synth_dir / "full"], capsys)
    assert_one_line_error(code, err)


def test_bad_melt_arguments(tmp_path, capsys):
    code, _, err = run(
        [
            "experiment",
            "synth",
            "melt",
            "--out",
            tmp_path / "mt",
            "--gamma",
            "4:5:0.5",
            "--size",
            "32",
        ],
        capsys,
    )
    assert code == 0, err
    stacks = sorted((tmp_path / "mt").glob("stack_*.tif"))
    code, _, err = run(["experiment", "melt", *stacks, "--gamma", "1,2"], capsys)
    assert_one_line_error(code, err)
    code, _, err = run(["experiment", "melt", *stacks], capsys)
    assert_one_line_error(code, err)
