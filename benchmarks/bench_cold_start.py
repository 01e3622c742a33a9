"""Cold start of the main commands: the first call after an install, with no compiled kernels.

Each command runs in a fresh process against a copy of the package whose numba cache is
empty (the package is copied without its ``__pycache__`` folders into a temporary folder and
put first on ``PYTHONPATH``), then once more against the cache the first run left (warm).
Prints wall seconds and CPU seconds (user + system of the child, all threads) per command;
on a loaded machine the CPU seconds are the figure to compare.

Run: ``python benchmarks/bench_cold_start.py [NAME ...]`` (names from the table below,
default all); ``--src DIR`` measures another checkout's ``src`` folder.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src"

#: name -> command line (``{tmp}`` is a scratch folder; ``diagram`` is the one of ``make run``,
#: ``boundaries`` reads the diagram written by ``diagram``).
COMMANDS: dict[str, list[str]] = {
    "point": ["point", "--preset", "A", "--f", "60", "--gamma", "20"],
    "point --basins 64": [
        "point",
        "--preset",
        "A",
        "--f",
        "60",
        "--gamma",
        "20",
        "--basins",
        "64",
    ],  # fmt: skip
    "trajectory": [
        "trajectory",
        "--preset",
        "A",
        "--f",
        "60",
        "--gamma",
        "20",
        "--cycles",
        "8",
        "--figure",
        "{tmp}/trajectory_A.png",
    ],  # fmt: skip
    "diagram": [
        "diagram",
        "--preset",
        "A",
        "--f",
        "20:120:0.5",
        "--gamma",
        "0:30:0.05",
        "--out",
        "{tmp}/diagram_A.nc",
        "--quiet",
    ],  # fmt: skip
    "boundaries": ["boundaries", "{tmp}/diagram_A.nc"],
    "bifurcation": [
        "bifurcation",
        "--preset",
        "A",
        "--f",
        "60",
        "--gamma",
        "10:20:1",
        "--figure",
        "{tmp}/bif.png",
    ],  # fmt: skip
}


def _copy_package(src: Path, dest: Path) -> Path:
    """Copy ``src/wetgranular`` to ``dest`` without any cache; return the new ``src``."""
    target = dest / "src"
    shutil.copytree(
        src / "wetgranular",
        target / "wetgranular",
        ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", "*.pyc"),
    )
    return target


def run_once(argv: list[str], src: Path) -> tuple[float, float, int, str]:
    """Wall time, CPU time (s), exit code and the last stderr line of one command."""
    env = dict(os.environ, PYTHONPATH=str(src))
    env.pop("WETGRANULAR_KERNELS", None)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    res = subprocess.run(
        [sys.executable, "-m", "wetgranular", *argv], env=env, capture_output=True, text=True
    )
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    err = res.stderr.strip().splitlines()
    return wall, cpu, res.returncode, (err[0] if err else "")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="commands to measure (default: all)")
    ap.add_argument("--src", type=Path, default=SRC, help="the src folder to copy")
    args = ap.parse_args(argv)
    names = args.names or list(COMMANDS)
    print(f"bench_cold_start: {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    print(f"{'command':<20} {'cold s':>8} {'cold CPU s':>11} {'warm s':>8} {'warm CPU s':>11}")
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp) / "out"
        scratch.mkdir()
        for name in names:
            if name == "boundaries" and not (scratch / "diagram_A.nc").exists():
                cmd = [a.format(tmp=scratch) for a in COMMANDS["diagram"]]
                run_once(cmd, _copy_package(args.src, Path(tmp) / "prep"))
            cmd = [a.format(tmp=scratch) for a in COMMANDS[name]]
            fresh = Path(tmp) / name.replace(" ", "_")
            src = _copy_package(args.src, fresh)
            cold = run_once(cmd, src)
            warm = run_once(cmd, src)
            note = "" if cold[2] == 0 else f"  exit {cold[2]}: {cold[3]}"
            first = f"  [{cold[3]}]" if cold[2] == 0 and cold[3] else ""
            print(
                f"{name:<20} {cold[0]:8.1f} {cold[1]:11.1f} {warm[0]:8.1f} {warm[1]:11.1f}"
                f"{note}{first}",
                flush=True,
            )
            shutil.rmtree(fresh, ignore_errors=True)


if __name__ == "__main__":
    main()
