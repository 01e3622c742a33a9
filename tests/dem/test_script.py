import ast
import os
import stat

import pytest

import wetgranular as wg
from wetgranular.dem.config import DemConfig, build_spec, drive_for
from wetgranular.dem.runner import MISSING, YadeMissing, find_yade, parse_launcher
from wetgranular.dem.script import generate_script, spec_of_script

P = wg.preset("A")


def _spec(**kw):
    return build_spec(
        P,
        DemConfig(**kw),
        mode="shake",
        out="/tmp/x.npz",
        yade_libdir="/usr/lib/y/py",
        drive=drive_for(60, 17, [(0.1, 0.5, 0.3)]),
    )


def test_script_is_valid_python_and_carries_its_spec():
    spec = _spec(beads=300, seed=7)
    text = generate_script(spec)
    tree = ast.parse(text)
    assert spec_of_script(text) == spec
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    for needed in (
        "ViscElCapMat",
        "HarmonicMotionEngine",
        "Law2_ScGeom_ViscElCapPhys_Basic",
        "InsertionSortCollider",
        "NewtonIntegrator",
    ):
        assert needed in names


def test_script_sets_up_the_documented_physics():
    text = generate_script(_spec())
    assert 'CapillarType=S["capillar_type"]' in text
    assert "allowBiggerThanPeriod=True" in text
    assert "O.periodic = True" in text
    # no Yade launcher, no remote servers: library mode opens no socket
    assert "runServers" not in text
    assert "yade.remote" not in text
    assert "socket" not in text


def test_script_is_deterministic():
    assert generate_script(_spec(seed=3)) == generate_script(_spec(seed=3))
    assert generate_script(_spec(seed=3)) != generate_script(_spec(seed=4))


def test_spec_of_foreign_text():
    with pytest.raises(ValueError, match="no SPEC line"):
        spec_of_script("print('hello')\n")


def test_parse_launcher():
    text = "#!/usr/bin/python3.11\nimport sys\nsys.path.insert(1,'/usr/lib/x/yade-double/py')\n"
    assert parse_launcher(text) == ("/usr/bin/python3.11", "/usr/lib/x/yade-double/py")
    with pytest.raises(YadeMissing):
        parse_launcher("echo hi\n")
    with pytest.raises(YadeMissing):
        parse_launcher("#!/bin/sh\necho hi\n")


def test_missing_yade_is_one_line(monkeypatch):
    monkeypatch.setenv("WETGRANULAR_YADE", "no-such-yade-here")
    with pytest.raises(YadeMissing) as e:
        find_yade()
    assert str(e.value) == MISSING


def test_broken_launcher(tmp_path, monkeypatch):
    fake = tmp_path / "yade"
    fake.write_text("#!/bin/sh\necho not yade\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("PATH", str(tmp_path) + os.pathsep + os.environ["PATH"])
    monkeypatch.delenv("WETGRANULAR_YADE", raising=False)
    with pytest.raises(YadeMissing) as e:
        find_yade()
    assert "\n" not in str(e.value)


def test_run_script_resolves_a_relative_script_once(fake_yade, tmp_path, monkeypatch):
    """run_script starts the interpreter in the script's folder with the script's absolute
    path (issue 25: ``d1/dem.py`` run in ``d1`` opened ``d1/d1/dem.py``)."""
    from wetgranular.dem.runner import run_script

    monkeypatch.chdir(tmp_path)
    (tmp_path / "d1").mkdir()
    out = tmp_path / "d1" / "trajectory.npz"
    (tmp_path / "d1" / "dem.py").write_text(generate_script({"mode": "shake", "out": str(out)}))
    run_script(find_yade(), "d1/dem.py", log_path="d1/yade.log")
    (call,) = fake_yade.calls()
    assert call["argv"][1] == str(tmp_path / "d1" / "dem.py")
    assert call["cwd"] == str(tmp_path / "d1")
    assert out.is_file()
    assert "fake yade wrote" in (tmp_path / "d1" / "yade.log").read_text()


def test_run_script_sets_threads_and_a_passive_wait_policy(fake_yade, tmp_path, monkeypatch):
    """Spinning OpenMP threads made 2-thread runs 11-13x slower on a shared machine
    (benchmarks/bench_dem.py): idle threads sleep unless the caller says otherwise."""
    from wetgranular.dem.runner import run_script

    out = tmp_path / "trajectory.npz"
    script = tmp_path / "dem.py"
    script.write_text(generate_script({"mode": "shake", "out": str(out)}))
    monkeypatch.delenv("OMP_WAIT_POLICY", raising=False)
    run_script(find_yade(), script, threads=2)
    monkeypatch.setenv("OMP_WAIT_POLICY", "ACTIVE")
    run_script(find_yade(), script, threads=1)
    first, second = fake_yade.calls()
    assert first["omp"] == ["2", "PASSIVE"]
    assert second["omp"] == ["1", "ACTIVE"]
