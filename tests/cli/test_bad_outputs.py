"""Issue 10, classes 1-3: output paths that cannot be written, targets that are not regular
files, and outputs that coincide with each other or with an input.

Every writing command x every bad target, as a table of command lines: each must exit 2 with
one line naming the option, before computing anything, and leave the workspace untouched
(see ``conftest.assert_refused``).
"""

import os
import shutil
import subprocess
import sys

import pytest

# (command line with {X} for the output under test, option name, suffix of that output)
WRITERS = [
    (["trajectory", "--f", "60", "--gamma", "5", "--figure", "{X}"], "figure", ".png"),
    (["trajectory", "--f", "60", "--gamma", "5", "--csv", "{X}"], "csv", ".csv"),
    (["trajectory", "--f", "60", "--gamma", "5", "--events", "{X}"], "events", ".csv"),
    (["diagram", "--f", "60", "--gamma", "5", "--out", "{X}"], "out", ".nc"),
    (["diagram", "--f", "60", "--gamma", "5", "--figure", "{X}"], "figure", ".png"),
    (["collapse", "--f", "60:61:1", "--gamma", "0:2:1", "--figure", "{X}"], "figure", ".png"),
    (["calibrate", "in/edges.csv", "--write-preset", "{X}"], "write_preset", ".toml"),
    (["experiment", "stability", "in/obs.csv", "--figure", "{X}"], "figure", ".png"),
    (["experiment", "compare", "in/obs.csv", "--figure", "{X}"], "figure", ".png"),
    (
        ["experiment", "mobility", "in/stack.npy", "--bead-px", "4", "--figure", "{X}"],
        "figure",
        ".png",
    ),
    (["experiment", "mobility", "in/stack.npy", "--bead-px", "4", "--npy", "{X}"], "npy", ".npy"),
    (["experiment", "mobility", "in/stack.npy", "--bead-px", "4", "--nc", "{X}"], "nc", ".nc"),
    (
        ["experiment", "strobe", "in/stack.npy", "--frames-per-cycle", "2", "--figure", "{X}"],
        "figure",
        ".png",
    ),  # noqa: E501
    (
        ["experiment", "accel", "in/trace0.csv", "in/trace1.csv", "--f", "60", "--figure", "{X}"],
        "figure",
        ".png",
    ),
    (
        [
            "experiment",
            "melt",
            "in/stack.npy",
            "in/stack2.npy",
            "--gamma",
            "1,2",
            "--figure",
            "{X}",
        ],
        "figure",
        ".png",
    ),
    (["bifurcation", "--f", "60", "--gamma", "5:6:1", "--figure", "{X}"], "figure", ".png"),
    (["bifurcation", "--f", "60", "--gamma", "5:6:1", "--csv", "{X}"], "csv", ".csv"),
    (["bifurcation", "--f", "60", "--gamma", "5:6:1", "--nc", "{X}"], "nc", ".nc"),
    (["coexistence", "in/diag.nc", "--figure", "{X}"], "figure", ".png"),
    (["experiment", "synth", "observations", "--out", "{X}"], "out", ".csv"),
    (["experiment", "synth", "stack", "--out", "{X}"], "out", ".npy"),
    (["experiment", "synth", "accel", "--out", "{X}"], "out", ".csv"),
]

# folder outputs: (command line, option)
FOLDERS = [
    (["reproduce", "--out", "{X}", "--f-step", "50", "--gamma-step", "10"], "out"),
    (["pattern", "--k", "2", "--n", "16", "--t-end", "1", "--out", "{X}"], "out"),
    (["experiment", "synth", "accel-sweep", "--out", "{X}"], "out"),
]


def _ids(rows):
    return [" ".join(r[0][:1] + [r[1]]) + f"-{i}" for i, r in enumerate(rows)]


def _fill(argv, x):
    return [a.replace("{X}", x) for a in argv]


# ---------------------------------------------------------------- class 1: output paths
BAD_FILE_TARGETS = {
    "missing-folder": "nofolder/x{s}",
    "is-a-directory": "dir{s}",
    "name-too-long": "a" * 300 + "{s}",
    "parent-is-a-file": "keep.txt/x{s}",
    "empty": "",
}


@pytest.mark.parametrize("target", list(BAD_FILE_TARGETS))
@pytest.mark.parametrize(("argv", "name", "sfx"), WRITERS, ids=_ids(WRITERS))
def test_class1_unwritable_output_refused_before_computing(refused, argv, name, sfx, target):
    x = BAD_FILE_TARGETS[target].format(s=sfx)
    if target == "is-a-directory" and sfx == ".zarr":
        pytest.skip("a zarr output is a directory")
    refused(_fill(argv, x), name)


@pytest.mark.parametrize("target", ["nofolder/sub", "keep.txt", "a" * 300])
@pytest.mark.parametrize(("argv", "name"), FOLDERS, ids=_ids(FOLDERS))
def test_class1_unwritable_output_folder_refused(refused, argv, name, target):
    refused(_fill(argv, target), name)


def test_class1_zarr_over_a_plain_directory_is_refused(refused):
    refused(["diagram", "--f", "60", "--gamma", "5", "--out", "dir.zarr"], "out")


RO_CASES = WRITERS[:6] + WRITERS[9:10]


SETPRIV = shutil.which("setpriv")


@pytest.mark.skipif(os.geteuid() == 0 and SETPRIV is None, reason="root without setpriv")
@pytest.mark.parametrize(("argv", "name", "sfx"), RO_CASES, ids=_ids(RO_CASES))
def test_class1_read_only_folder(ws, argv, name, sfx):
    """A read-only output folder; root ignores permissions, so it runs without capabilities."""
    ro = ws / "ro"
    ro.mkdir()
    os.chmod(ro, 0o555)
    prefix = [SETPRIV, "--inh-caps=-all", "--bounding-set=-all"] if os.geteuid() == 0 else []
    cmd = [*prefix, sys.executable, "-m", "wetgranular", *_fill(argv, f"ro/x{sfx}")]
    res = subprocess.run(cmd, cwd=ws, capture_output=True, text=True, timeout=300)
    lines = [x for x in res.stderr.splitlines() if x.strip()]
    assert res.returncode == 2, res.stderr
    assert len(lines) == 1, res.stderr
    assert f"{name}=" in lines[0], res.stderr
    assert "not writable" in lines[0], res.stderr
    assert os.listdir(ro) == []


# ---------------------------------------------------------------- class 2: not regular files
@pytest.mark.parametrize("kind", ["fifo", "dev", "sock"])
@pytest.mark.parametrize(("argv", "name", "sfx"), WRITERS, ids=_ids(WRITERS))
def test_class2_special_file_targets_are_refused(refused, ws, argv, name, sfx, kind):
    x = f"{kind}{sfx}"
    if not os.path.lexists(ws / x):
        pytest.skip(f"no {kind} on this system")
    line = refused(_fill(argv, x), name)
    assert "regular file" in line


def test_class2_dev_full_itself_is_refused(refused):
    """The original report: trajectory --csv /dev/full exited 0 (as root it replaced it)."""
    refused(["trajectory", "--f", "60", "--gamma", "5", "--csv", "/dev/full"], "csv")
    assert os.path.exists("/dev/full")
    assert not os.path.isfile("/dev/full")


def test_class2_symlink_is_followed_to_its_regular_file(ws, cli):
    """Policy (docs/io.md): an output symlink is followed, the link itself stays a link."""
    (ws / "real.csv").write_text("old\n")
    os.symlink("real.csv", ws / "link.csv")
    code, _, err = cli(["trajectory", "--f", "60", "--gamma", "5", "--csv", "link.csv"])
    assert code == 0, err
    assert os.path.islink(ws / "link.csv")
    assert (ws / "real.csv").read_text().startswith("t_s,")
    assert not [n for n in os.listdir(ws) if "wgtmp" in n]


def test_class2_symlink_to_a_fifo_is_refused(refused, ws):
    os.symlink("fifo.csv", ws / "tofifo.csv")
    refused(["trajectory", "--f", "60", "--gamma", "5", "--csv", "tofifo.csv"], "csv")


@pytest.mark.timeout(60)
def test_class2_fifo_as_input_does_not_block(refused):
    """A FIFO given as an input is refused before anything opens it (it would block)."""
    refused(["experiment", "stability", "fifo.csv"], "observations")
    refused(["boundaries", "fifo.nc"], "file")
    refused(["experiment", "mobility", "fifo.npy", "--bead-px", "4", "--npy", "m.npy"], "stack")


# ---------------------------------------------------------------- class 3: one path twice
COINCIDE = [
    (["trajectory", "--f", "60", "--gamma", "5", "--csv", "x.csv", "--events", "x.csv"], "events"),
    (
        ["trajectory", "--f", "60", "--gamma", "5", "--csv", "x.csv", "--events", "./x.csv"],
        "events",
    ),  # noqa: E501
    (["experiment", "mobility", "in/stack.npy", "--bead-px", "4", "--npy", "in/stack.npy"], "npy"),
    (
        [
            "experiment",
            "mobility",
            "in/stack.npy",
            "--bead-px",
            "4",
            "--nc",
            "m.nc",
            "--npy",
            "in/../in/stack.npy",
        ],
        "npy",
    ),  # noqa: E501
    (
        [
            "experiment",
            "mobility",
            "in/stack.npy",
            "--bead-px",
            "4",
            "--figure",
            "m.png",
            "--nc",
            "m.png",
        ],
        "nc",
    ),
    (["calibrate", "in/edges.csv", "--write-preset", "in/edges.csv"], "write_preset"),
    (
        ["calibrate", "in/edges.csv", "--preset", "in/p.toml", "--write-preset", "in/p.toml"],
        "write_preset",
    ),  # noqa: E501
    (["experiment", "stability", "in/obs.csv", "--figure", "in/obs.csv"], "figure"),
    (["experiment", "compare", "in/obs.csv", "--figure", "in/obs.csv"], "figure"),
    (["experiment", "strobe", "in/stack.npy", "--figure", "in/stack.npy"], "figure"),
    (
        [
            "experiment",
            "accel",
            "in/trace0.csv",
            "in/trace1.csv",
            "--f",
            "60",
            "--figure",
            "in/trace0.csv",
        ],
        "figure",
    ),
    (
        [
            "experiment",
            "melt",
            "in/stack.npy",
            "in/stack2.npy",
            "--gamma",
            "1,2",
            "--figure",
            "in/stack2.npy",
        ],
        "figure",
    ),  # noqa: E501
    (["diagram", "--f", "60", "--gamma", "5", "--out", "d.nc", "--figure", "d.nc"], "figure"),
    (
        ["diagram", "--preset", "in/p.toml", "--f", "60", "--gamma", "5", "--out", "in/p.toml"],
        "out",
    ),  # noqa: E501
    (["pattern", "--k", "2", "--n", "16", "--init", "in/init.npy", "--out", "in"], "out"),
    (["coexistence", "in/diag.nc", "--figure", "in/diag.nc"], "figure"),
]


@pytest.mark.parametrize(
    ("argv", "name"), COINCIDE, ids=[f"{r[0][0]}-{i}" for i, r in enumerate(COINCIDE)]
)  # noqa: E501
def test_class3_outputs_coinciding_with_each_other_or_an_input(refused, ws, argv, name):
    if "in/p.toml" in argv:
        import wetgranular as wg
        from wetgranular.model.presets import write_preset

        write_preset(ws / "in" / "p.toml", wg.preset("A"), name="p", description="test")
    refused(argv, name)


def test_class3_symlinked_output_onto_the_input_is_refused(refused, ws):
    os.symlink("in/stack.npy", ws / "alias.npy")
    refused(
        ["experiment", "mobility", "in/stack.npy", "--bead-px", "4", "--npy", "alias.npy"], "npy"
    )
