import os

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

# --------------------------------------------------------------------------- approx guard
#: Quantities below this magnitude must be compared with an explicit ``abs``.
APPROX_TINY = 1e-6
_REAL_APPROX = pytest.approx


def _smallest_nonzero(expected) -> float | None:
    """Smallest non-zero finite magnitude in ``expected`` (None if it is not numeric)."""
    if isinstance(expected, dict):
        expected = list(expected.values())
    try:
        values = np.abs(np.asarray(expected, dtype=float)).ravel()
    except (TypeError, ValueError):
        return None
    values = values[np.isfinite(values) & (values > 0)]
    return float(values.min()) if values.size else None


def guarded_approx(expected, rel=None, abs=None, nan_ok=False):  # noqa: A002 - pytest's name
    """``pytest.approx`` that refuses quantities below 1e-6 without an explicit ``abs``.

    ``pytest.approx`` keeps its default ``abs=1e-12`` even when ``rel`` is given, so on a
    bridge volume of order 1e-12 m^3 a comparison with ``rel=1e-12`` passes for values 25 %
    or 80 % off.  Give ``abs=0`` for a purely relative comparison (or compare in scaled
    units); this guard, installed for the whole suite, turns the silent pass into a failure.
    """
    if abs is None:
        small = _smallest_nonzero(expected)
        if small is not None and small < APPROX_TINY:
            raise AssertionError(
                f"pytest.approx on a quantity of magnitude {small:.3g} < {APPROX_TINY:g} "
                "without abs=: the default abs=1e-12 hides relative errors there; pass "
                "abs=0 (relative only) or an absolute tolerance, or compare in scaled units"
            )
    return _REAL_APPROX(expected, rel=rel, abs=abs, nan_ok=nan_ok)


guarded_approx.__wrapped__ = _REAL_APPROX
pytest.approx = guarded_approx


@pytest.fixture
def preset_a():
    import wetgranular as wg

    return wg.preset("A")


# --------------------------------------------------------------------- system packages
#: What the tests that need a system package (not on PyPI) skip with: the Debian package.
YADE_HINT = "needs Debian's yade: apt-get install -y yade (nothing on PyPI provides it)"
CHROMIUM_HINT = (
    "needs headless Chromium and its WebDriver: apt-get install -y chromium chromium-driver "
    "(Debian), and selenium (in wetgranular[test])"
)


def have_yade() -> bool:
    """Whether Debian's yade is installed (what the DEM runs need)."""
    from wetgranular.dem import YadeMissing, find_yade

    try:
        find_yade()
    except YadeMissing:
        return False
    return True


def have_chromium() -> bool:
    """Whether headless Chromium, its WebDriver and selenium are there (the browser tests)."""
    import importlib.util
    import shutil

    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    return bool(browser and driver) and importlib.util.find_spec("selenium") is not None


#: Set by the xdist controller while the kernel warm-up runs: a file that exists until it ends.
WARMUP_ENV = "WETGRANULAR_TEST_WARMUP_PENDING"


def _warm_kernels() -> None:
    """Compile the main kernels once into the numba cache (``tests/_warm_kernels.py``).

    Started by the xdist controller before its workers, in two halves side by side (one per
    core); it does not wait: the workers start and collect meanwhile (5-10 s) and wait for
    the warm-up to end before their first test (:func:`_wait_for_warm_kernels`).
    """
    import subprocess
    import sys
    import tempfile
    import threading
    from pathlib import Path

    script = Path(__file__).with_name("_warm_kernels.py")
    fd, marker = tempfile.mkstemp(prefix="wetgranular-warmup-")
    os.close(fd)
    os.environ[WARMUP_ENV] = marker  # the workers inherit it
    try:
        procs = [subprocess.Popen([sys.executable, str(script), str(g)]) for g in (0, 1)]
    except OSError as exc:  # the tests compile what they need
        print(f"kernel warm-up skipped: {exc}", file=sys.stderr)
        procs = []

    def wait() -> None:
        for p in procs:
            try:
                p.wait(timeout=900)
            except subprocess.TimeoutExpired:
                p.kill()
                print("kernel warm-up stopped after 900 s", file=sys.stderr)
        Path(marker).unlink(missing_ok=True)

    threading.Thread(target=wait, name="kernel-warm-up", daemon=True).start()


def _wait_for_warm_kernels() -> None:
    """In an xdist worker: wait until the controller's kernel warm-up has ended (<= 900 s)."""
    import time
    from pathlib import Path

    marker = os.environ.get(WARMUP_ENV)
    if not marker:
        return
    deadline = time.monotonic() + 900
    while Path(marker).exists() and time.monotonic() < deadline:
        time.sleep(0.05)


_NEEDS = {
    "needs_yade": (have_yade, YADE_HINT),
    "needs_chromium": (have_chromium, CHROMIUM_HINT),
}


def pytest_configure(config):
    if hasattr(config, "workerinput") is False and config.getoption("numprocesses", None):
        _warm_kernels()  # the xdist controller, before its workers start
    config.addinivalue_line("markers", f"needs_yade: skipped without yade ({YADE_HINT})")
    config.addinivalue_line(
        "markers", f"needs_chromium: skipped without Chromium ({CHROMIUM_HINT})"
    )


def pytest_collection_finish(session):
    if hasattr(session.config, "workerinput"):
        _wait_for_warm_kernels()  # collected meanwhile; the first test starts on warm kernels


def pytest_collection_modifyitems(config, items):
    # the slow tests first (stable): xdist hands them out while many short ones remain to
    # balance the two workers, instead of one of them at the end.  A module with a slow
    # test goes first whole: split in two places of the order, its module-scoped fixtures
    # were built twice (a 5 s calibration in tests/calibration/test_calibrate.py)
    slow = {item.nodeid.split("::")[0] for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.nodeid.split("::")[0] not in slow)
    present: dict[str, bool] = {}
    for item in items:
        for name, (probe, hint) in _NEEDS.items():
            if item.get_closest_marker(name) is None:
                continue
            if name not in present:
                present[name] = probe()
            if not present[name]:
                item.add_marker(pytest.mark.skip(reason=hint))


# ------------------------------------------------------------------------- a fake Yade
_FAKE_PYTHON = r'''#!{executable}
"""Stands in for Yade's interpreter: records argv and cwd, then plays the DEM run.

Like python it opens argv[1] relative to its working directory (and fails as python does
when that path is not there); it then copies a prepared trajectory to the script's
SPEC["out"].  Standard library only: run_script removes PYTHONPATH.
"""
import ast, json, os, shutil, sys

with open({calls!r}, "a", encoding="utf-8") as fh:
    fh.write(json.dumps({{"argv": sys.argv, "cwd": os.getcwd(), "omp": [
        os.environ.get("OMP_NUM_THREADS"), os.environ.get("OMP_WAIT_POLICY")]}}) + "\n")
try:
    text = open(sys.argv[1], encoding="utf-8").read()
except OSError as exc:
    sys.stderr.write("python: can't open file %r: %s\n" % (os.path.abspath(sys.argv[1]), exc))
    sys.exit(2)
mark = "SPEC = json.loads("
line = next(x for x in text.splitlines() if x.startswith(mark))
spec = json.loads(ast.literal_eval(line[len(mark):-1]))
shutil.copyfile({trajectory!r}, spec["out"])
print("fake yade wrote", spec["out"])
'''


class FakeYade:
    """A fake Yade install (launcher, interpreter, library folder); see :func:`fake_yade`."""

    def __init__(self, root, f=60.0, gamma=10.0):
        import dataclasses
        import json
        import stat
        import sys

        from wetgranular.dem.analysis import synthetic

        root.mkdir()
        self.calls_path = root / "calls.jsonl"
        tr = synthetic(f=f, period=2, cycles=12, lid=False)
        tr.meta.update(gamma=gamma, beads=80, H=6e-3, steps=1000)
        arrays = {k.name: getattr(tr, k.name) for k in dataclasses.fields(tr) if k.name != "meta"}
        arrays["gravity"] = -9.81 - 9.81 * np.linspace(0.0, 6.0, tr.t.size)  # dem-pulloff
        self.trajectory = root / "trajectory.npz"
        np.savez(self.trajectory, meta_json=np.array(json.dumps(tr.meta)), **arrays)
        lib = root / "lib"
        (lib / "yade").mkdir(parents=True)
        (lib / "yade" / "__init__.py").write_text("")
        self.python = root / "python"
        self.python.write_text(
            _FAKE_PYTHON.format(
                executable=sys.executable,
                calls=str(self.calls_path),
                trajectory=str(self.trajectory),
            )
        )
        self.launcher = root / "yade"
        self.launcher.write_text(f"#!{self.python}\nimport sys\nsys.path.insert(1,'{lib}')\n")
        for p in (self.python, self.launcher):
            p.chmod(p.stat().st_mode | stat.S_IXUSR)

    def calls(self) -> list[dict]:
        """argv and cwd of every run of the fake interpreter, in order."""
        import json

        if not self.calls_path.is_file():
            return []
        return [json.loads(x) for x in self.calls_path.read_text().splitlines()]


@pytest.fixture
def fake_yade(tmp_path, monkeypatch):
    """A fake Yade that ``find_yade`` accepts (``$WETGRANULAR_YADE``), for runs without Yade.

    Its interpreter records the argv and working directory it is started with, opens the
    script as python would, and writes a synthetic period-2 trajectory (f = 60 Hz,
    Gamma = 10, 80 beads) where the script says; ``fake_yade.calls()`` lists the runs.
    """
    fake = FakeYade(tmp_path / "fake-yade")
    monkeypatch.setenv("WETGRANULAR_YADE", str(fake.launcher))
    return fake
