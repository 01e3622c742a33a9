"""One command-line grammar (issue 24): every command's --help walked and checked.

The shared options mean the same thing everywhere: ``--json`` on every command, ``--quiet``
on every long one, ``--out`` the data written (its help says written, and whether a file or
a folder), ``--figure`` the figure written, every axis a ``start:stop:step`` range, every
number through the unit parser (no bare click FLOAT), one metavar vocabulary.  Each old
name (``wetgranular strobe``, ``dem-compare``, ``diagram --plot``, ...) still runs, hidden
from --help, with exactly one deprecation line on stderr.
"""

from __future__ import annotations

import re

import pytest
import typer
from typer.testing import CliRunner

from wetgranular.cli import app, main
from wetgranular.cli._common import METAVARS, PANELS, parse_phase, parse_phase_range

ROOT = typer.main.get_command(app)

#: Commands that run long enough for a progress bar.
LONG = {
    "diagram", "collapse", "reproduce", "design", "calibrate", "bifurcation",
    "onset-observables", "lattice", "pattern", "dem run", "dem compare", "dem pulloff",
    "dem measure",
    "experiment compare", "experiment mobility", "experiment strobe", "experiment melt",
}  # fmt: skip

#: Old command names and the new ones.
OLD_COMMANDS = {
    "stability": "experiment stability",
    "compare": "experiment compare",
    "mobility": "experiment mobility",
    "strobe": "experiment strobe",
    "accel": "experiment accel",
    "melt": "experiment melt",
    "synth": "experiment synth",
    "dem-compare": "dem compare",
    "dem-pulloff": "dem pulloff",
}

#: A notice of a deprecated name, as printed.
NOTICE = re.compile(r"^`wetgranular [^`]+` is deprecated: use `wetgranular [^`]+`; the old name "
                    r"goes in the next release$")  # fmt: skip


def _walk(cmd, path=()):
    for name, sub in getattr(cmd, "commands", {}).items():
        if hasattr(sub, "commands"):
            yield from _walk(sub, (*path, name))
        else:
            yield " ".join((*path, name)), sub


COMMANDS = dict(_walk(ROOT))
VISIBLE = {name: cmd for name, cmd in COMMANDS.items() if not cmd.hidden}


def _options(cmd):
    return {opt: p for p in cmd.params for opt in getattr(p, "opts", ())}


def test_the_tree_has_the_topic_sub_apps_and_keeps_the_daily_verbs_on_top():
    top = {n for n, c in ROOT.commands.items() if not c.hidden}
    for verb in ("params", "point", "trajectory", "diagram", "boundaries", "bifurcation",
                 "reproduce", "design", "experiment", "dem"):  # fmt: skip
        assert verb in top
    assert set(ROOT.commands["experiment"].commands) == {
        "stability", "compare", "mobility", "strobe", "accel", "melt", "synth"
    }  # fmt: skip
    assert set(ROOT.commands["dem"].commands) == {"run", "compare", "pulloff", "measure"}
    for old in OLD_COMMANDS:
        assert ROOT.commands[old].hidden


@pytest.mark.parametrize("name", sorted(VISIBLE))
def test_every_help_runs_with_h_and_help(name):
    runner = CliRunner()
    for flag in ("--help", "-h"):
        res = runner.invoke(app, [*name.split(), flag])
        assert res.exit_code == 0, res.output
        assert "Usage:" in res.output


def test_top_help_groups_commands_by_topic_and_hides_old_names():
    res = CliRunner().invoke(app, ["-h"])
    assert res.exit_code == 0
    text = res.output
    positions = [text.find(panel + ":") for panel in PANELS]
    assert all(p > 0 for p in positions), text
    assert positions == sorted(positions)
    assert "Commands:" not in text
    for old in OLD_COMMANDS:
        assert not re.search(rf"^\s+{old}\s", text, re.M), old


def test_version():
    from wetgranular import __version__

    res = CliRunner().invoke(app, ["--version"])
    assert res.exit_code == 0
    assert res.output.strip() == f"wetgranular {__version__}"


@pytest.mark.parametrize("name", sorted(VISIBLE))
def test_shared_options_mean_the_same_everywhere(name):
    cmd = VISIBLE[name]
    opts = _options(cmd)
    assert "--json" in opts, f"{name} has no --json"
    if name in LONG:
        assert "--quiet" in opts, f"{name} has no --quiet"
    visible = [p for p in cmd.params if not getattr(p, "hidden", False)]
    for p in visible:
        help_text = (getattr(p, "help", None) or "").lower()
        if "--out" in getattr(p, "opts", ()):
            assert "written" in help_text, f"{name} --out: {help_text}"
            assert "file" in help_text or "folder" in help_text, f"{name} --out: {help_text}"
        if "--figure" in getattr(p, "opts", ()):
            assert "figure" in help_text, f"{name} --figure"
            assert "written" in help_text, f"{name} --figure"
        for flag in ("--plot", "--nf", "--ngamma", "--term", "--average-out"):
            assert flag not in getattr(p, "opts", ()), f"{name} shows the old {flag}"
        if "--out" in getattr(p, "opts", ()) or "--figure" in getattr(p, "opts", ()):
            continue
        if getattr(p, "is_flag", False):
            continue
        if re.search(r"\bfigure\b", help_text) and "written" in help_text:
            raise AssertionError(f"{name} {p.opts}: a figure option that is not --figure")


@pytest.mark.parametrize("name", sorted(VISIBLE))
def test_one_metavar_style_and_units_in_every_number(name):
    for p in VISIBLE[name].params:
        if getattr(p, "is_flag", False) or p.name == "help":
            continue
        assert p.metavar in METAVARS, f"{name} {p.name}: metavar {p.metavar!r}"
        kind = type(p.type).__name__
        # a number goes through wetgranular.base.units (click's FLOAT refuses 0.2ms)
        assert kind not in ("FloatParamType", "FloatRange"), f"{name} {p.name} is a bare FLOAT"
        if p.metavar == "RANGE":
            assert "start:stop:step" in (p.help or ""), f"{name} {p.name}"


@pytest.mark.parametrize("name", sorted(VISIBLE))
def test_no_axis_is_a_count(name):
    opts = [o for p in VISIBLE[name].params if not getattr(p, "hidden", False) for o in p.opts]
    for flag in opts:
        assert not re.fullmatch(r"--n(f|gamma|phase)", flag), f"{name} {flag}"


def _run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def _notices(err):
    return [line for line in err.splitlines() if "deprecated" in line]


@pytest.mark.parametrize("old", sorted(OLD_COMMANDS))
def test_each_old_command_runs_with_exactly_one_notice(old, capsys):
    code, _, err = _run([old, "--help"], capsys)
    assert code == 0
    notes = _notices(err)
    assert len(notes) == 1, err
    assert NOTICE.match(notes[0]), err
    assert f"`wetgranular {old}`" in notes[0]
    assert f"`wetgranular {OLD_COMMANDS[old]}`" in notes[0]


def test_old_commands_do_the_same_work(tmp_path, capsys):
    code, out_new, err = _run(
        ["experiment", "synth", "stack", "--out", tmp_path / "a.npy"], capsys
    )
    assert code == 0
    assert not _notices(err)
    code, out_old, err = _run(["synth", "stack", "--out", tmp_path / "b.npy"], capsys)
    assert code == 0
    assert len(_notices(err)) == 1
    assert (tmp_path / "a.npy").read_bytes() == (tmp_path / "b.npy").read_bytes()
    assert out_old == out_new.replace("a.npy", "b.npy")


def test_old_dem_command_is_dem_run_with_one_notice(tmp_path, capsys):
    code, _, err = _run(["dem", "--f", "60", "--gamma", "17", "--out", "nowhere/o"], capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 2
    assert NOTICE.match(lines[0])
    assert lines[1].startswith("error: out=")
    assert "use `wetgranular dem run`" in lines[0]


@pytest.mark.parametrize(
    ("argv", "old", "new"),
    [
        (["diagram", "--f", "60", "--gamma", "0:2:1", "--plot", "d.png"], "--plot", "--figure"),
        (["trajectory", "--f", "60", "--gamma", "2", "--out", "t.png"], "--out", "--figure"),
        (["coexistence", "diag.nc", "--out", "c.png"], "--out", "--figure"),
        (
            [
                "design",
                "--period",
                "1",
                "--vary",
                "mass=40g:60g:2",
                "--nf",
                "3",
                "--ngamma",
                "3",
                "--out",
                "nowhere/d",
            ],
            "--nf",
            "--f START:STOP:STEP",
        ),  # fmt: skip
    ],
)
def test_old_options_still_work_with_one_notice_each(argv, old, new, tmp_path, capsys,
                                                     monkeypatch):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    if "diag.nc" in argv:
        import wetgranular as wg
        from wetgranular.sweep.diagram import diagram

        diagram(wg.preset("A"), [60.0], [0.0, 2.0], basins=2, out="diag.nc", progress=False)
    code, _, err = _run(argv, capsys)
    notes = _notices(err)
    assert any(f"{old}` is deprecated" in n and f"{new}`" in n for n in notes), err
    assert len([n for n in notes if f" {old}`" in n]) == 1
    if argv[0] != "design":
        assert code == 0, err
        written = argv[argv.index(old) + 1]
        assert (tmp_path / written).exists()


def test_units_in_numbers_and_one_phase_unit(tmp_path, capsys):
    # --contact-time 0.2ms is parsed (the DEM itself is not needed to see that)
    code, _, err = _run(
        ["dem", "run", "--f", "60", "--gamma", "17", "--contact-time", "0.2ms",
         "--out", "nowhere/o"], capsys)  # fmt: skip
    assert code == 2
    assert "contact" not in err
    assert "error: out=" in err
    assert parse_phase("phase", "0.25") == 0.25
    assert parse_phase("phase", "90deg") == pytest.approx(0.25)
    assert parse_phase("phase", "90deg", to="deg") == 90.0
    # diagram --phase: bare numbers stay degrees for a release, with one notice
    assert list(parse_phase_range("phase", "0:360:90deg", to="deg")) == [0, 90, 180, 270, 360]
    assert capsys.readouterr().err == ""
    assert list(parse_phase_range("phase", "0:360:90", bare="deg", to="deg")) == [
        0, 90, 180, 270, 360
    ]  # fmt: skip
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert list(parse_phase_range("phase", "0:1:0.25cycle", to="deg")) == [0, 90, 180, 270, 360]
