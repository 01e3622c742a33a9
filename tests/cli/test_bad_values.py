"""Issue 10, classes 4-8: sizes that cannot be allocated, numbers beyond the physics, options
that their help refuses, files that are not what they claim, and messages.

Each row is a command line and the parameter its one-line error must name; every row must
exit 2 with one line, no traceback, and leave the workspace byte-identical with no new file
(``conftest.assert_refused``).
"""

import numpy as np
import pytest

# ---------------------------------------------------------------- class 4: sizes
SIZES = [
    (["diagram", "--f", "20:120:1e-9", "--gamma", "0:30:0.05"], "f/gamma"),
    (["diagram", "--f", "20:120:1e-9", "--gamma", "0:30:0.05", "--force"], "f/gamma"),
    (["diagram", "--f", "20:120:0.01", "--gamma", "0:30:0.0001", "--out", "d.nc"], "f/gamma"),
    (["reproduce", "--f-step", "1e-7", "--out", "rep"], "f_step"),
    (["experiment", "synth", "stack", "--size", "1000000000", "--out", "s.npy"], "size"),
    (
        ["experiment", "synth", "stack", "--size", "60000", "--cycles", "1000", "--out", "s.npy"],
        "size",
    ),
    (["experiment", "synth", "accel", "--duration", "1e9", "--out", "a.csv"], "duration"),
    (["experiment", "synth", "accel", "--duration", "1e5", "--out", "a.csv"], "duration"),
    (["pattern", "--k", "2", "--grid-size", "1000000", "--out", "p"], "grid_size"),
    (["collapse", "--f", "20:120:1e-9", "--figure", "c.png"], "f"),
    (["experiment", "compare", "in/obs.csv", "--gamma", "5:40:1e-12"], "gamma"),
]


@pytest.mark.parametrize(
    ("argv", "name"), SIZES, ids=[f"{r[0][0]}-{i}" for i, r in enumerate(SIZES)]
)
def test_class4_sizes_refused_with_an_estimate_before_allocating(refused, argv, name):
    line = refused(argv, name)
    assert any(w in line for w in ("memory", "values", "cap", "allowed")), line


def test_class4_estimate_is_in_the_message(refused):
    line = refused(
        ["experiment", "synth", "stack", "--size", "60000", "--cycles", "1000", "--out", "s.npy"],
        "size",
    )
    assert "needs about" in line
    assert "iB" in line


def test_class4_force_lifts_the_soft_cap_not_the_hard_cap(monkeypatch):
    from wetgranular.base import limits as _limits
    from wetgranular.base.errors import InputError

    monkeypatch.setattr(_limits, "available_memory", lambda: 1e9)
    with pytest.raises(InputError, match="above the cap"):
        _limits.check_memory("x", 5e8, soft=1e8)
    assert _limits.check_memory("x", 5e8, soft=1e8, force=True) == 5e8
    with pytest.raises(InputError, match="memory available"):
        _limits.check_memory("x", 9e8, soft=1e8, force=True)


# ---------------------------------------------------------------- class 5: physics ranges
PHYSICS = [
    (["point", "--f", "60", "--gamma", "1e300"], "gamma"),
    (["point", "--f", "60", "--gamma", "1e36"], "gamma"),
    (["point", "--f", "60", "--gamma", "1001"], "gamma"),
    (["point", "--f", "1e300", "--gamma", "5"], "f"),
    (["point", "--f", "1e5", "--gamma", "5"], "f"),
    (["point", "--f", "1e-300", "--gamma", "5"], "f"),
    (["point", "--f", "60", "--gamma", "5", "--liquid-content", "0"], "liquid_content"),
    (["point", "--f", "60", "--gamma", "5", "--mass", "1e300"], "mass"),
    (["point", "--f", "60", "--gamma", "5", "--bead-diameter", "1e300"], "bead_diameter"),
    (["point", "--f", "60", "--gamma", "5", "--surface-tension", "1e300"], "surface_tension"),
    (["point", "--f", "60", "--gamma", "5", "--gravity", "inf"], "gravity"),
    (["point", "--f", "60", "--gamma", "5", "--cycle-cap", "1e12"], "cycle_cap"),
    (["point", "--f", "60", "--gamma", "5", "--bridge-volume", "1"], "bridge_volume"),
    (["trajectory", "--f", "60", "--gamma", "1e300"], "gamma"),
    (["diagram", "--f", "60", "--gamma", "0:2000:500"], "gamma"),
    (["diagram", "--f", "1e5", "--gamma", "5"], "f"),
    (["pattern", "--f", "1e300", "--gamma", "5"], "f"),
]


@pytest.mark.parametrize(
    ("argv", "name"), PHYSICS, ids=[f"{r[0][0]}-{i}" for i, r in enumerate(PHYSICS)]
)
def test_class5_numbers_beyond_the_physics(refused, argv, name):
    refused(argv, name)


def test_class5_range_edges_are_accepted(cli):
    code, out, err = cli(["point", "--f", "60", "--gamma", "1000"])
    assert code == 0, err
    code, out, err = cli(["point", "--f", "1e4", "--gamma", "0"])
    assert code == 0, err


def test_class5_help_shows_the_same_ranges(cli):
    code, out, _ = cli(["point", "--help"])
    text = " ".join(out.split())
    assert "a number >= 0 and <= 1000" in text  # --gamma
    assert "a number > 0 and <= 1 (dimensionless); the dry limit is surface_tension=0" in text


# ---------------------------------------------------------------- class 6: options vs help
OPTIONS = [
    (
        [
            "experiment",
            "accel",
            "in/trace0.csv",
            "in/trace1.csv",
            "--f",
            "60",
            "--min-ratio",
            "nan",
        ],
        "min_ratio",
    ),
    (
        [
            "experiment",
            "accel",
            "in/trace0.csv",
            "in/trace1.csv",
            "--f",
            "60",
            "--min-ratio",
            "-1",
        ],
        "min_ratio",
    ),
    (["experiment", "accel", "in/trace0.csv", "--f", "60", "--harmonics", "-1"], "harmonics"),
    (
        [
            "experiment",
            "melt",
            "in/stack.npy",
            "in/stack2.npy",
            "--gamma",
            "1,2",
            "--min-ratio",
            "nan",
        ],
        "min_ratio",
    ),
    (
        [
            "experiment",
            "melt",
            "in/stack.npy",
            "in/stack2.npy",
            "--gamma",
            "1,2",
            "--min-ratio",
            "0.5",
        ],
        "min_ratio",
    ),
    (["experiment", "melt", "in/stack.npy", "in/stack2.npy", "--gamma", "1,1"], "gamma"),
    (["experiment", "melt", "in/stack.npy", "in/stack2.npy", "--gamma", "1,,2"], "gamma"),
    (["experiment", "melt", "in/stack.npy", "in/stack2.npy", "--gamma", "1,nan"], "gamma"),
    (["experiment", "synth", "melt", "--gamma-melt", "nan", "--out", "m"], "gamma_melt"),
    (["experiment", "synth", "accel-sweep", "--gamma-gas", "inf", "--out", "m"], "gamma_gas"),
    (["experiment", "synth", "stack", "--bead-px", "0", "--out", "s.npy"], "bead_px"),
    (["experiment", "synth", "stack", "--seed", "-1", "--out", "s.npy"], "seed"),
    (["experiment", "synth", "accel", "--duration", "0", "--out", "a.csv"], "duration"),
    (["pattern", "--k", "2", "--camera-noise", "2"], "camera_noise"),
    (["pattern", "--k", "2", "--camera-noise", "nan"], "camera_noise"),
    (["collapse", "--presets", "A,,B"], "presets"),
    (["collapse", "--presets", "A,A"], "presets"),
    (["experiment", "mobility", "in/stack.npy", "--bead-px", "0", "--npy", "m.npy"], "bead_px"),
    (
        [
            "experiment",
            "mobility",
            "in/stack.npy",
            "--bead-px",
            "4",
            "--dt",
            "0",
            "--npy",
            "m.npy",
        ],
        "dt",
    ),
    (
        [
            "experiment",
            "mobility",
            "in/stack.npy",
            "--bead-px",
            "4",
            "--start",
            "-1",
            "--npy",
            "m.npy",
        ],
        "start",
    ),
    (["experiment", "strobe", "in/stack.npy", "--max-period", "0"], "max_period"),
    (["experiment", "strobe", "in/stack.npy", "--phase-index", "-1"], "phase_index"),
    (["diagram", "--f", "60", "--gamma", "5", "--connect-timeout", "nan"], "connect_timeout"),
    (["reproduce", "--gamma-step", "nan", "--out", "rep"], "gamma_step"),
    (["reproduce", "--f-step", "-1", "--out", "rep"], "f_step"),
]


@pytest.mark.parametrize(
    ("argv", "name"), OPTIONS, ids=[f"{r[0][0]}-{i}" for i, r in enumerate(OPTIONS)]
)
def test_class6_options_accepted_only_as_their_help_says(refused, argv, name):
    refused(argv, name)


@pytest.mark.parametrize(
    ("command", "flag", "words"),
    [
        ("experiment accel", "--min-ratio", "a finite number >= 1"),
        ("experiment melt", "--min-ratio", "a finite number >= 1"),
        ("pattern", "--camera-noise", "a finite number >= 0 and <= 1"),
        ("experiment synth", "--gamma-melt", "a finite number >= 0 and <= 1000"),
        ("experiment strobe", "--max-period", "an integer >= 1 and <= 1000"),
    ],
)
def test_class6_help_text_and_validation_come_from_one_range(cli, command, flag, words):
    code, out, _ = cli([*command.split(), "--help"])
    text = " ".join(out.split())
    i = text.index(flag)
    assert words in text[i : i + 200]


# ---------------------------------------------------------------- class 7: files that lie
def _files(ws):
    import tifffile
    import xarray as xr

    from wetgranular.sweep.diagram import read_dataset

    (ws / "bin.toml").write_bytes(b'[parameters]\nmass = "113 g"\n\xff\xfe\n')
    (ws / "badunit.toml").write_text('[parameters]\nmass = "113 gg"\ncontainer_height = "1 cm"\n')
    (ws / "neg.toml").write_text('[parameters]\nmass = -3\ncontainer_height = "10.6 mm"\n')
    ds = read_dataset(ws / "in" / "diag.nc")
    ds.drop_vars("attractor_period").to_netcdf(ws / "noattr.nc", engine="h5netcdf")
    tifffile.imwrite(ws / "complex.tif", (np.ones((6, 32, 32)) + 1j).astype(np.complex64))
    np.save(ws / "nan.npy", np.full((6, 32, 32), np.nan))
    np.save(ws / "const.npy", np.full((14, 32, 32), 7.0))
    (ws / "binary.csv").write_bytes(b"\xff\xfe\x00garbage")
    xr.Dataset({"x": ("a", [1.0])}).to_netcdf(ws / "foreign.nc", engine="h5netcdf")


FILES = [
    (["point", "--f", "60", "--gamma", "5", "--preset", "bin.toml"], "preset", "UTF-8"),
    (["point", "--f", "60", "--gamma", "5", "--preset", "badunit.toml"], "mass", "kg"),
    (["point", "--f", "60", "--gamma", "5", "--preset", "neg.toml"], "mass", "> 0"),
    (["boundaries", "noattr.nc"], "file", "attractor_period"),
    (["boundaries", "foreign.nc"], "file", "wetgranular"),
    (
        ["experiment", "mobility", "complex.tif", "--bead-px", "4", "--npy", "m.npy"],
        "stack",
        "complex",
    ),
    (["experiment", "mobility", "nan.npy", "--bead-px", "4", "--npy", "m.npy"], "stack", "NaN"),
    (
        ["experiment", "strobe", "nan.npy", "--frames-per-cycle", "1", "--max-period", "3"],
        "stack",
        "NaN",
    ),
    (
        ["experiment", "strobe", "const.npy", "--frames-per-cycle", "1", "--max-period", "3"],
        "stack",
        "contrast",
    ),
    (["experiment", "stability", "binary.csv"], "observations", ""),
    (["calibrate", "binary.csv"], "binary.csv", ""),  # file-located message: "FILE: ..."
    (["experiment", "accel", "binary.csv", "--f", "60"], "trace", ""),
    (["experiment", "melt", "binary.csv"], "manifest", ""),
]


@pytest.mark.parametrize(
    ("argv", "name", "needle"), FILES, ids=[f"{r[0][0]}-{i}" for i, r in enumerate(FILES)]
)
def test_class7_files_that_are_not_what_they_claim(refused, ws, argv, name, needle):
    _files(ws)
    line = refused(argv, name)
    assert needle in line


# ---------------------------------------------------------------- class 8: messages
MESSAGES = [
    (["reproduce", "--gamma-step", "inf", "--out", "rep"], "gamma_step"),
    (["reproduce", "--f-step", "inf", "--out", "rep"], "f_step"),
    (["diagram", "--f", "60", "--gamma", "0:inf:1"], "gamma"),
    (["diagram", "--f", "60:70:nan", "--gamma", "5"], "f"),
    (["trajectory", "--f", "60", "--gamma", "5", "--cycles", "inf"], "cycles"),
    (["boundaries", "in/diag.nc", "--tol", "nan"], "tol"),
    (["boundaries", "in/diag.nc", "--min-width", "-1"], "min_width"),
]


@pytest.mark.parametrize(
    ("argv", "name"), MESSAGES, ids=[f"{r[0][0]}-{i}" for i, r in enumerate(MESSAGES)]
)
def test_class8_one_line_the_right_name_nothing_left(refused, recwarn, argv, name):
    line = refused(argv, name)
    assert line.startswith(f"error: {name}=")
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]
