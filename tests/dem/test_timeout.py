"""Issue 26, class 5: a Yade run that never ends.

Every DEM run has a per-point time limit (default from the bead count and the cycles,
``--timeout`` to change it); a run past it is killed with its process group and reported in
one line.  The engine is the fake Yade of ``tests/conftest.py``, made to hang.
"""

import os
import time

import pytest

from wetgranular.cli import main
from wetgranular.cli._common import modern_argv


def _run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(modern_argv(argv))
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


@pytest.fixture
def hanging_yade(fake_yade, tmp_path, monkeypatch):
    """The fake Yade, sleeping ten minutes once it recorded its call; cwd = tmp_path."""
    text = fake_yade.python.read_text()
    marker = "try:\n    text = open(sys.argv[1]"
    assert marker in text  # after it recorded its call
    fake_yade.python.write_text(text.replace(marker, "import time\ntime.sleep(600)\n" + marker, 1))
    monkeypatch.chdir(tmp_path)
    return fake_yade


def _sleepers(script_dir):
    """Processes still running a script of ``script_dir`` (read from /proc)."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as fh:
                cmd = fh.read().decode(errors="replace")
        except OSError:
            continue
        if str(script_dir) in cmd:
            found.append(int(pid))
    return found


DEM = ["dem", "--f", "60", "--gamma", "10", "--beads", "80", "--cycles", "2"]

# 0.5 s limits: the fake interpreter records its call in ~0.05 s (stdlib imports only), then
# sleeps; the test waits the limit out, so it is kept short (10x the time to the record)
ROWS = [
    ([*DEM, "--out", "run", "--timeout", "0.5"], "run", "0.5 s limit"),
    (["dem-pulloff", "--beads", "80", "--out", "pull", "--timeout", "0.5"], "pull", "0.5 s limit"),
]


@pytest.mark.timeout(120)
@pytest.mark.parametrize(("argv", "folder", "said"), ROWS, ids=["dem", "dem-pulloff"])
def test_class5_run_past_its_limit_is_killed_in_one_line(
    hanging_yade, tmp_path, capsys, argv, folder, said
):
    t0 = time.monotonic()
    code, _out, err = _run(argv, capsys)
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 1, err
    assert len(lines) == 1, err
    assert lines[0].startswith("error: yade run "), err
    assert said in lines[0]
    assert "--timeout" in lines[0]
    assert "Traceback" not in err
    assert time.monotonic() - t0 < 60
    assert hanging_yade.calls()  # it was started ...
    assert not _sleepers(tmp_path / folder)  # ... and nothing of it runs any more


@pytest.mark.timeout(120)
def test_class5_dem_compare_limits_every_point(hanging_yade, tmp_path, capsys):
    (tmp_path / "points.csv").write_text("f,gamma\n60,10\n")
    argv = ["dem-compare", "--points", "points.csv", "--beads", "80", "--cycles", "2"]
    code, _out, err = _run([*argv, "--out", "cmp", "--timeout", "0.6"], capsys)
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 1, err
    assert len(lines) == 1, err
    assert "0.6 s limit" in lines[0]
    assert hanging_yade.calls()  # the point's run was started (and killed at its limit)
    assert not _sleepers(tmp_path / "cmp")


@pytest.mark.timeout(120)
def test_class5_default_limit_from_beads_and_cycles(hanging_yade, tmp_path, capsys, monkeypatch):
    from wetgranular.dem import DemConfig, run

    seen = []

    def short(config=None):
        seen.append((config.beads, config.cycles))
        return 0.5

    monkeypatch.setattr(run, "default_timeout", short)
    code, _out, err = _run([*DEM, "--out", "run"], capsys)
    assert code == 1, err
    assert "0.5 s limit" in err
    assert seen == [(80, 2.0)]
    assert run.BEAD_CYCLE_SECONDS > 0
    small, big = DemConfig(beads=100, cycles=10), DemConfig(beads=4000, cycles=100)
    monkeypatch.undo()
    assert run.default_timeout(small) < run.default_timeout(big)
    assert run.default_timeout() == pytest.approx(600 + 4 * 2000 * 50 * 0.05 / 2)


@pytest.mark.parametrize("bad", ["0", "-1", "nan", "inf", "x"])
def test_class5_bad_timeout_is_refused_before_yade(fake_yade, tmp_path, capsys, monkeypatch, bad):
    monkeypatch.chdir(tmp_path)
    code, _out, err = _run([*DEM, "--out", "run", "--timeout", bad], capsys)
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert "timeout" in lines[0]
    assert not fake_yade.calls()
    assert not (tmp_path / "run").exists()
