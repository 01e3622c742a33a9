"""Lattice patterns: a planted period-2 kink swings without drift; CLI outputs and bad input."""

import json

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.cli import main
from wetgranular.lattice import LatticeParams, run_lattice
from wetgranular.lattice.analysis import analyse, column_periods, mean_kink_position


@pytest.fixture(scope="module")
def pa():
    return wg.preset("A")


def _kink_track(run):
    x = mean_kink_position(run.strobe_grid())
    return x[np.isfinite(x)]


def test_planted_kink_swings_with_zero_mean_drift(pa):
    """Preset A, 50 Hz, Gamma 17.3 (period 2): a straight kink between the two phases."""
    run = run_lattice(
        pa, 50.0, 17.3, LatticeParams(size=24, mobility_share=0.0, mechanism="columns"),
        cycles=40, init="kink",
    )  # fmt: skip
    assert np.all(column_periods(run.strobe, tol=1e-6) == 2)
    x = _kink_track(run)[10:]
    step = np.diff(x)
    # back and forth every cycle ...
    assert np.all(step[:-1] * step[1:] < 0)
    assert np.min(np.abs(step)) > 1e-3
    # ... with no net drift (columns per cycle) and the kink where it was planted
    slope = np.polyfit(np.arange(x.size), x, 1)[0]
    assert abs(slope) < 1e-4
    assert abs(np.mean(x) - 11.5) < 0.1


def test_planted_kink_with_mobility_stays_bounded(pa):
    lp = LatticeParams(size=24, mechanism="columns")
    run = run_lattice(pa, 50.0, 17.3, lp, cycles=40, init="kink")
    x = _kink_track(run)[10:]
    slope = np.polyfit(np.arange(x.size), x, 1)[0]
    assert abs(slope) < 0.02
    assert np.all(np.abs(x - 11.5) < 2.0)


def test_random_phases_form_domains_separated_by_kinks(pa):
    run = run_lattice(pa, 50.0, 17.3, LatticeParams(size=24), cycles=30, init="phases", seed=2)
    s = analyse(run, 2, period_tol=1e-4)
    assert s["k"] == 2
    assert s["n_domains"] >= 2
    assert s["kink_length_per_area_per_m"] > 0


# ------------------------------------------------------------------ CLI
def run_cli(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_cli_period2_outputs_strobe_and_mobility(tmp_path, capsys):
    o = tmp_path / "o"
    code, out, err = run_cli(
        [
            "lattice",
            "--preset",
            "A",
            "--f",
            "50",
            "--gamma",
            "17.3",
            "--size",
            "16",
            "--cycles",
            "16",
            "--init",
            "kink",
            "--out",
            str(o),
            "--json",
            "--quiet",
        ],
        capsys,
    )
    assert code == 0, err
    s = json.loads(out)
    for key in (
        "k",
        "n_domains",
        "kink_length_per_area_per_m",
        "defects_three_phases",
        "rotation_frequency_hz",
        "mean_front_speed_m_per_s",
    ):
        assert key in s
    assert s["k"] == 2
    assert s["model_point"]["attractor_period"] == 2
    for name in (
        "strobe.png",
        "strobe.tif",
        "camera.tif",
        "camera_phases.tif",
        "movie.gif",
        "fields.nc",
        "tips.csv",
        "summary.json",
    ):
        assert (o / name).exists(), name
    camera = str(o / "camera.tif")  # one image per cycle
    code, out, err = run_cli(
        ["experiment", "strobe", camera, "--frames-per-cycle", "1", "--json"], capsys
    )
    assert code == 0, err
    assert json.loads(out)["period"] == 2
    code, out, err = run_cli(
        [
            "experiment",
            "mobility",
            str(o / "camera_phases.tif"),
            "--bead-px",
            "1",
            "--frames-per-cycle",
            "10",
            "--per-cycle",
            "--npy",
            str(tmp_path / "mob.npy"),
            "--json",
        ],
        capsys,
    )
    assert code == 0, err
    maps = np.load(tmp_path / "mob.npy")
    assert maps.ndim == 3
    assert maps.shape[0] >= 2


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--size", "2"], "size='2'"),
        (["--size", "abc"], "size='abc'"),
        (["--gamma", "x"], "gamma='x'"),
        (["--f", "-5"], "f="),
        (["--cycles", "0"], "cycles='0'"),
        (["--steps-per-cycle", "61"], "steps_per_cycle=61"),
        (["--mobility-share", "2"], "mobility_share='2'"),
        (["--shear-stiffness", "-1"], "shear_stiffness='-1'"),
        (["--init", "bogus"], "init='bogus'"),
        (["--movie", "avi"], "movie='avi'"),
        (["--mechanism", "magic"], "mechanism='magic'"),
        (["--restitution", "1"], "restitution='1'"),
        (["--agitated-packing-fraction", "0.7"], "agitated_packing_fraction='0.7'"),
        (["--diffusion-scale", "-1"], "diffusion_scale='-1'"),
        (["--bond-friction", "x"], "bond_friction='x'"),
    ],
)
def test_cli_bad_input_one_line_exit_2(tmp_path, capsys, extra, needle):
    argv = [
        "lattice",
        "--f",
        "50",
        "--gamma",
        "17.3",
        "--size",
        "8",
        "--cycles",
        "2",
        "--out",
        str(tmp_path / "o"),
        "--quiet",
    ]
    for i in range(0, len(extra), 2):
        if extra[i] in argv:
            argv[argv.index(extra[i]) + 1] = extra[i + 1]
        else:
            argv += extra[i : i + 2]
    code, out, err = run_cli(argv, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert needle in lines[0], err
    assert not (tmp_path / "o" / "summary.json").exists()


def test_cli_out_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    code, _, err = run_cli(
        ["lattice", "--f", "50", "--gamma", "17.3", "--size", "8", "--out", str(f)], capsys
    )
    assert code == 2
    assert "out=" in err
    assert len(err.strip().splitlines()) == 1
