import json
import subprocess
import sys

import pytest

from wetgranular.cli import main

SMALL = [
    "--grid-size",
    "48",
    "--box",
    "30",
    "--radius",
    "11",
    "--t-end",
    "20",
    "--quiet",
    "--saves",
    "5",
    "--strobe-cycles",
    "8",
]


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_pattern_k3_json(tmp_path, capsys):
    code, out, err = run(
        ["pattern", "--k", "3", "--seed", "1", "--out", str(tmp_path / "o"), "--json"] + SMALL,
        capsys,
    )
    assert code == 0, err
    s = json.loads(out)
    for key in ("k", "n_tips", "rotation_frequency", "mean_front_speed"):
        assert key in s
    assert s["k"] == 3
    assert s["n_tips"] == 1
    for name in (
        "strobe.png",
        "strobe.tif",
        "camera.tif",
        "movie.gif",
        "fields.nc",
        "tips.csv",
        "summary.json",
    ):
        assert (tmp_path / "o" / name).exists(), name
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["k"] == 3
    # the experiment tools read the camera stack (one image per cycle) and find period 3
    camera = str(tmp_path / "o" / "camera.tif")
    code, out, err = run(
        ["experiment", "strobe", camera, "--frames-per-cycle", "1", "--json", "--max-period", "4"],
        capsys,
    )
    assert code == 0, err
    assert json.loads(out)["period"] == 3


def test_pattern_k2_text_mp4_zarr(tmp_path, capsys):
    code, out, err = run(
        ["pattern", "--k", "2", "--out", str(tmp_path / "o"), "--movie", "mp4", "--fields", "zarr"]
        + SMALL,
        capsys,
    )
    assert code == 0, err
    assert out.startswith("k=2:")
    assert (tmp_path / "o" / "movie.mp4").exists()
    assert (tmp_path / "o" / "fields.zarr").is_dir()


@pytest.mark.parametrize(
    ("argv", "name"),
    [
        (["--k", "5"], "k"),
        (["--k", "0"], "k"),
        (["--k", "2", "--grid-size", "-64"], "grid_size"),
        (["--k", "2", "--box", "-5"], "box"),
        (["--k", "2", "--radius", "-1"], "radius"),
        (["--k", "2", "--radius", "70"], "radius"),
        (["--k", "2", "--dt", "5"], "dt"),
        (["--k", "2", "--t-end", "-1"], "t_end"),
        (["--k", "2", "--scheme", "euler"], "scheme"),
        (["--k", "2", "--movie", "avi"], "movie"),
        (["--k", "2", "--f", "70"], "k"),
        (["--f", "70"], "gamma"),
        ([], "k"),
    ],
)
def test_bad_input_one_line_exit_2(tmp_path, capsys, argv, name):
    code, out, err = run(["pattern", "--out", str(tmp_path / "o")] + argv, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"error: {name}="), err


def test_subprocess_exit_code(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "wetgranular", "pattern", "--k", "7"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert p.returncode == 2
    assert p.stderr.strip().startswith("error: k=")


def test_user_given_initial_condition(tmp_path, capsys):
    import numpy as np

    a0 = np.zeros((48, 48), complex)
    a0[:, 24:] = 1.0  # two flat kinks on the box
    np.save(tmp_path / "a0.npy", a0)
    code, out, err = run(
        [
            "pattern",
            "--k",
            "2",
            "--init",
            str(tmp_path / "a0.npy"),
            "--out",
            str(tmp_path / "o"),
            "--json",
        ]
        + SMALL[2:],
        capsys,
    )
    assert code == 0, err
    assert json.loads(out)["n_tips"] == 0
    code, out, err = run(
        ["pattern", "--k", "2", "--init", str(tmp_path / "missing.npy")] + SMALL[2:], capsys
    )
    assert code == 2
    assert err.startswith("error: init=")
