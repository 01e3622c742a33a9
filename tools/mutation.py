"""Mutation testing of wetgranular with mutmut (``make mutation``).

Each *target* is a set of modules and the fast tests that are meant to protect them.  For
every target a private copy of ``src/``, ``tests/`` and ``pyproject.toml`` is made under
``<out>/work/<target>/`` (mutmut 2 mutates files in place, so the working tree is never
touched), mutmut runs there with ``PYTHONPATH`` pointing at the copy, and the results are
collected from mutmut's cache into ``<out>/report.md`` and ``<out>/report.json``: killed,
surviving, timed-out and untested mutants per target and per group, the mutation score, and
every surviving mutant as a one-line diff.

Groups:

* ``pure``: the pure-Python modules (params, formulae, theory, regions, calibration, the
  experiment analysis, patterns analysis), target >= 90 % killed;
* ``kernels``: ``core/`` run with ``NUMBA_DISABLE_JIT=1`` (the kernels as plain Python) on a
  reduced test selection, target >= 80 % killed.

Why mutmut 2.5 and not mutmut 3: mutmut 3 skips every decorated function and class (its
trampolines cannot wrap them), which here means every ``@njit`` kernel, every dataclass
(``Params`` and its derived quantities) and every property; mutmut 2 mutates the source
text, decorated or not.

Usage::

    python tools/mutation.py [--group pure|kernels|all] [--only NAME[,NAME]] [--jobs N]
                             [--out out/mutation]

Scores count timeouts as killed.  Text mutations (mutmut's ``string`` and ``fstring`` types,
which wrap a literal in ``XX``) are not generated: they test the wording of messages and
help texts, not behaviour; the contract of the messages (one line naming the parameter, the
value and what is allowed) is asserted by the bad-input tests.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import shlex
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = "src/wetgranular"


@dataclass(frozen=True)
class Target:
    """Modules mutated together and the tests run against each mutant."""

    name: str
    group: str
    paths: tuple[str, ...]
    tests: tuple[str, ...]
    env: dict[str, str] = field(default_factory=dict)
    pytest_args: tuple[str, ...] = ()


NOJIT = {"NUMBA_DISABLE_JIT": "1"}
#: Kernel selections for the kernels as plain Python (NUMBA_DISABLE_JIT=1), ordered so that
#: the fast checks that catch most bugs run first (pytest -x stops at the first failure):
#: every kernel function decorated (core/test_jit_registry, about 1 s),
#: the analytic band edges and limits (test_model), the kernel against the readable
#: reference on random points (test_kernel_vs_reference, about 5 s without JIT) and event by
#: event (core/test_bounce), then the tests of the mutated files' own contracts.  Left out:
#: the import check, the subprocess comparison with the compiled kernels, the three long
#: scans of test_review_defects (about 2 of its 3 minutes without JIT), the sine against
#: Fourier grid (10 s; the Fourier path is compared with the reference on random drives) and
#: the last 300 of the 400 random drives.
ORACLE_TESTS = (
    "tests/core/test_jit_registry.py",
    "tests/test_model.py",
    "tests/test_kernel_vs_reference.py",
    "tests/core/test_bounce.py",
)
CORE_ARGS = (
    # the compiled kernels use error_model="numpy" (a division by zero gives inf, silently);
    # as plain Python the same division warns, which the suite's filterwarnings=error turns
    # into a failure: ignored, as the compiled kernels do
    "-W",
    "ignore:divide by zero encountered:RuntimeWarning",
    "-k",
    "not no_stuck_particle_restarts and not period_one_window_is_period_one "
    "and not period_zero_and_chaotic and not sine_on_a_grid and not (random_drives and points100)",
)
KERNEL_TESTS = {
    "drive": (
        "tests/core/test_windows.py",
        *ORACLE_TESTS,
        "tests/core/test_flight.py",
        "tests/test_drive.py",
    ),
    "flight": (
        *ORACLE_TESTS,
        "tests/core/test_roots.py",
        "tests/core/test_flight.py",
        "tests/test_invariants.py",
        "tests/test_drive.py",
    ),
    "bounce": (
        "tests/core/test_classify_contracts.py",
        *ORACLE_TESTS,
        "tests/core/test_review_defects.py",
        "tests/test_invariants.py",
        "tests/core/test_rupture.py",
    ),
    "rupture": (
        "tests/core/test_rupture_events.py",
        "tests/core/test_bridge.py",
        "tests/core/test_rupture.py",
        *ORACLE_TESTS,
        "tests/core/test_review_defects.py",
    ),
}

TARGETS: tuple[Target, ...] = (
    Target(
        "params",
        "pure",
        (f"{PKG}/model/params.py", f"{PKG}/model/formulae.py"),
        ("tests/test_params.py", "tests/test_formulae.py"),
    ),
    Target("theory", "pure", (f"{PKG}/model/theory.py",), ("tests/test_theory.py",)),
    Target(
        "regions",
        "pure",
        (f"{PKG}/sweep/regions.py",),
        (
            "tests/test_regions_edges.py",
            "tests/test_regions.py",
            "tests/test_regions_contracts.py",
        ),
    ),
    Target(
        "calibration",
        "pure",
        (
            f"{PKG}/calibration/observed.py",
            f"{PKG}/calibration/fit.py",
            f"{PKG}/calibration/result.py",
        ),
        (
            "tests/calibration/test_fit_steps.py",
            "tests/calibration/test_observed.py",
            "tests/calibration/test_calibrate_analytic.py",
        ),
    ),
    Target(
        "experiment",
        "pure",
        (f"{PKG}/experiment/accel.py", f"{PKG}/experiment/strobe.py"),
        (
            "tests/experiment/test_accel.py",
            "tests/experiment/test_strobe.py",
            "tests/experiment/test_accel_strobe_contracts.py",
        ),
    ),
    Target(
        "patterns_analysis",
        "pure",
        (f"{PKG}/patterns/analysis.py",),
        ("tests/patterns/test_analysis_contracts.py", "tests/patterns/test_analysis.py"),
        pytest_args=("-m", "not slow"),
    ),
    Target(
        "core_drive",
        "kernels",
        (f"{PKG}/core/drive.py",),
        KERNEL_TESTS["drive"],
        env=NOJIT,
        pytest_args=CORE_ARGS,
    ),
    Target(
        "core_flight",
        "kernels",
        (f"{PKG}/core/flight.py", f"{PKG}/core/roots.py"),
        KERNEL_TESTS["flight"],
        env=NOJIT,
        pytest_args=CORE_ARGS,
    ),
    Target(
        "core_bounce",
        "kernels",
        (f"{PKG}/core/bounce.py",),
        KERNEL_TESTS["bounce"],
        env=NOJIT,
        pytest_args=CORE_ARGS,
    ),
    Target(
        "core_rupture",
        "kernels",
        (f"{PKG}/core/rupture.py", f"{PKG}/core/bridge.py"),
        KERNEL_TESTS["rupture"],
        env=NOJIT,
        pytest_args=CORE_ARGS,
    ),
)

TARGET_SCORE = {"pure": 0.90, "kernels": 0.80}
#: mutmut's text mutations (a literal wrapped in XX): the wording of messages, not behaviour
DISABLED_TYPES = "string,fstring"
KILLED = {"ok_killed", "bad_timeout", "ok_suspicious"}
SURVIVED = {"bad_survived"}


def _copy_tree(work: Path, fresh: bool) -> None:
    """Fresh copies of src/, tests/ and pyproject.toml; keep mutmut's cache unless fresh.

    mutmut 2 keeps a killed mutant killed when the tests change and retests the others, so a
    second run after new tests only re-runs the survivors.
    """
    if fresh and work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True, exist_ok=True)
    for sub in ("src", "tests"):
        if (work / sub).exists():
            shutil.rmtree(work / sub)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis", "*.nbi", "*.nbc")
    shutil.copytree(ROOT / "src", work / "src", ignore=ignore)
    if (work / "pristine").exists():
        shutil.rmtree(work / "pristine")
    shutil.copytree(ROOT / "src", work / "pristine" / "src", ignore=ignore)
    shutil.copytree(ROOT / "tests", work / "tests", ignore=ignore)
    shutil.copy2(ROOT / "pyproject.toml", work / "pyproject.toml")


def _existing(paths: tuple[str, ...]) -> list[str]:
    return [p for p in paths if (ROOT / p).exists()]


CONFIG_TEMPLATE = """\
# written by tools/mutation.py: mutmut 2's hook, deterministic sampling of the mutants
import hashlib

SAMPLE = {sample!r}


def init():
    # called by mutmut before its run; mutmut.cache is imported here, not at the top: this
    # file is imported while mutmut itself is being imported
    import mutmut.cache as _cache

    # mutmut 2.5.1's get_cached_mutation_statuses looks lines up by their text only, so
    # every line with the same text as an earlier one (a lone ")", "@property") takes the
    # cached status of the first: on a second run a survivor there is never retested.  The
    # same function, lines looked up by text and number.
    @_cache.init_db
    @_cache.db_session
    def _statuses(filename, mutations, hash_of_tests):
        sourcefile = _cache.SourceFile.get(filename=filename)
        assert sourcefile
        result = {{}}
        for mid in mutations:
            line = _cache.Line.get(
                sourcefile=sourcefile, line=mid.line, line_number=mid.line_number
            )
            assert line
            mutant = _cache.Mutant.get(line=line, index=mid.index)
            if mutant is None:
                new = dict(status=_cache.UNTESTED)
                mutant = _cache.get_or_create(
                    _cache.Mutant, line=line, index=mid.index, defaults=new
                )
            if mutant.status == _cache.OK_KILLED:
                result[mid] = mutant.status
            elif mutant.tested_against_hash != hash_of_tests or _cache.NO_TESTS_FOUND in (
                mutant.tested_against_hash,
                hash_of_tests,
            ):
                result[mid] = _cache.UNTESTED
            else:
                result[mid] = mutant.status
        return result

    _cache.get_cached_mutation_statuses = _statuses


def pre_mutation(context):
    key = "%s:%d:%d:%s" % (
        context.filename,
        context.mutation_id.line_number,
        context.mutation_id.index,
        context.current_source_line.strip(),
    )
    u = int(hashlib.sha256(key.encode()).hexdigest()[:12], 16) / 16.0**12
    if u >= SAMPLE:
        context.skip = True
"""


def run_target(t: Target, out: Path, python: str, mutmut: str, fresh: bool, sample: float) -> dict:
    """Run mutmut on one target in its own copy; return its counts and survivors."""
    work = out / "work" / t.name
    _copy_tree(work, fresh)
    (work / "mutmut_config.py").write_text(CONFIG_TEMPLATE.format(sample=sample))
    (work / ".mutation-durations.json").unlink(missing_ok=True)  # the baseline run rewrites it
    tests = _existing(t.tests)
    sock = Path(tempfile.gettempdir()) / f"wg-mutation-{os.getpid()}-{t.name}.sock"
    env = dict(os.environ, PYTHONPATH=str(work / "src"), PYTHONDONTWRITEBYTECODE="1", **t.env)
    env.pop("PYTEST_ADDOPTS", None)
    server = subprocess.Popen(
        [python, str(ROOT / "tools" / "mutation_runner.py"), "serve", str(sock)],
        cwd=work,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    runner = " ".join(
        shlex.quote(x)
        for x in [python, str(ROOT / "tools" / "mutation_runner.py"), "run", str(sock), "--"]
        + ["-x", "-q", "-p", "no:cacheprovider", "--assert=plain", *t.pytest_args]
        + tests
    )
    cmd = [
        mutmut,
        "run",
        "--paths-to-mutate",
        ",".join(t.paths),
        "--runner",
        runner,
        "--tests-dir",
        "tests",
        "--simple-output",
        "--no-progress",
        "--test-time-base",
        "30",
        "--disable-mutation-types",
        DISABLED_TYPES,
    ]
    start = time.monotonic()
    print(f"[{t.name}] mutmut on {', '.join(t.paths)} against {' '.join(tests)}", flush=True)
    try:
        with (out / f"{t.name}.log").open("w") as log:
            rc = subprocess.call(cmd, cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT)
    finally:
        server.kill()
        server.wait()
        sock.unlink(missing_ok=True)
    elapsed = time.monotonic() - start
    result = collect(t, work, sample)
    result.update(returncode=rc, seconds=round(elapsed, 1), tests=tests, sample=sample)
    print(
        f"[{t.name}] {result['killed']}/{result['tested']} killed, "
        f"{result['survived']} surviving, {result['skipped']} not sampled, "
        f"{elapsed / 60:.1f} min",
        flush=True,
    )
    return result


def sampled(filename: str, line_number: int, index: int, line: str, sample: float) -> bool:
    """Whether a mutant is in the deterministic sample (the test of mutmut_config.py)."""
    key = f"{filename}:{line_number}:{index}:{line.strip()}"
    return int(hashlib.sha256(key.encode()).hexdigest()[:12], 16) / 16.0**12 < sample


def collect(t: Target, work: Path, sample: float = 1.0) -> dict:
    """Counts and surviving mutants of one target from mutmut's cache.

    Only the mutants of the sample count (a mutant tested in an earlier run with a larger
    sample is "not sampled" here), so the report describes exactly one sample.
    """
    db = work / ".mutmut-cache"
    counts = {"killed": 0, "survived": 0, "timeout": 0, "skipped": 0, "untested": 0}
    survivors: list[dict] = []
    if not db.exists():
        return dict(counts, tested=0, score=None, survivors=survivors, error="no mutmut cache")
    con = sqlite3.connect(db)
    rows = con.execute(
        'select m.id, m.status, l.line_number, l.line, s.filename, m."index" from Mutant m '
        "join Line l on m.line = l.id join SourceFile s on l.sourcefile = s.id order by m.id"
    ).fetchall()
    con.close()
    for mid, status, lineno, line, filename, index in rows:
        if sample < 1.0 and not sampled(filename, lineno, index, line, sample):
            counts["skipped"] += 1
        elif status in KILLED:
            counts["killed"] += 1
            counts["timeout"] += status == "bad_timeout"
        elif status in SURVIVED:
            counts["survived"] += 1
            survivors.append(
                {
                    "id": mid,
                    "file": filename,
                    "line": lineno + 1,
                    "source": line.strip(),
                    "mutant": _mutant_line(work, filename, lineno, line, index),
                }
            )
        elif status == "skipped":
            counts["skipped"] += 1
        else:
            counts["untested"] += 1
    stopped = work / ".mutation-timeouts"  # runs stopped by the runner's own time limit
    if stopped.exists():
        counts["timeout"] += len(stopped.read_text().splitlines())
    tested = counts["killed"] + counts["survived"]
    score = counts["killed"] / tested if tested else None
    return dict(counts, tested=tested, score=score, survivors=survivors)


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k / n (for a sampled mutation score)."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (c - h, c + h)


def _mutant_line(work: Path, filename: str, lineno: int, line: str, index: int) -> str:
    """The added line(s) of one mutant, made from the pristine copy of its file.

    Not with ``mutmut show``: that re-reads the file in the work folder, which during a run
    is the mutated one, and rewrites mutmut's line table from it (the cache then loses lines
    and the run stops with "Attribute Mutant.line is required").
    """
    import difflib
    from types import SimpleNamespace

    from mutmut import Context, RelativeMutationID, mutate, mutations_by_type

    # the mutation types of the run: the index of a mutant counts only those
    types = set(mutations_by_type) - set(DISABLED_TYPES.split(","))
    config = SimpleNamespace(mutation_types_to_apply=types, covered_lines_by_filename=None)
    try:
        source = (work / "pristine" / filename).read_text()
        ctx = Context(
            source=source,
            mutation_id=RelativeMutationID(line=line, index=index, line_number=lineno),
            filename=filename,
            config=config,
        )
        mutated, count = mutate(ctx)
    except Exception:  # noqa: BLE001 - a report line, never a reason to stop the report
        return "?"
    if not count:
        return "?"
    diff = difflib.unified_diff(source.split("\n"), mutated.split("\n"), lineterm="", n=0)
    plus = [x[1:].strip() for x in diff if x.startswith("+") and not x.startswith("+++")]
    return " | ".join(plus) if plus else "(line removed)"


SURVIVOR_NOTES = ROOT / "tools" / "mutation_survivors.toml"


def _harmless_notes() -> list[dict]:
    """The recorded reasons for surviving mutants (``[[survivor]]`` tables)."""
    import tomllib

    if not SURVIVOR_NOTES.exists():
        return []
    return tomllib.loads(SURVIVOR_NOTES.read_text()).get("survivor", [])


def _note_for(notes: list[dict], s: dict) -> tuple[str, str]:
    """Return (kind, reason) of a survivor, ``("open", "")`` without a note.

    The first note whose file matches and whose ``source`` (and ``mutant``, if given) are
    substrings of the survivor's lines.
    """
    for n in notes:
        if n["file"] != s["file"] or n["source"] not in s["source"]:
            continue
        if n.get("mutant") and n["mutant"] not in s["mutant"]:
            continue
        return n.get("kind", "harmless"), n["reason"]
    return "open", ""


def write_report(results: list[dict], out: Path) -> str:
    """Markdown report (also returned) and JSON next to it."""
    lines = ["# Mutation testing report", ""]
    samples = sorted({r.get("sample", 1.0) for r in results})
    if samples != [1.0]:
        lines += [
            f"Sampled run: a deterministic fraction {', '.join(f'{x:g}' for x in samples)} of "
            "the mutants was tested (mutmut_config.pre_mutation); scores carry a 95 % Wilson "
            "interval.",
            "",
        ]
    for group in ("pure", "kernels"):
        rs = [r for r in results if r["group"] == group]
        if not rs:
            continue
        k = sum(r["killed"] for r in rs)
        n = sum(r["tested"] for r in rs)
        score = k / n if n else math.nan
        lo, hi = wilson(k, n)
        lines.append(
            f"## {group}: {k}/{n} killed = {100 * score:.1f} % (95 % interval "
            f"{100 * lo:.0f}-{100 * hi:.0f} %; target {100 * TARGET_SCORE[group]:.0f} %)"
        )
        total = sum(r["tested"] + r["skipped"] + r["untested"] for r in rs)
        fracs = sorted({r.get("sample", 1.0) for r in rs})
        lines += [
            "",
            f"{n} of the group's {total} mutants tested (sample fraction "
            f"{', '.join(f'{x:g}' for x in fracs)}).",
        ]
        lines += [
            "",
            "| target | killed | survived | timeout (killed) | not sampled | untested | score |"
            " minutes |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in rs:
            sc = "-" if r["score"] is None else f"{100 * r['score']:.1f} %"
            lines.append(
                f"| {r['name']} | {r['killed']} | {r['survived']} | {r['timeout']} | "
                f"{r['skipped']} | {r['untested']} | {sc} | {r['seconds'] / 60:.1f} |"
            )
        lines.append("")
    notes = _harmless_notes()
    lines += [
        "## Surviving mutants",
        "",
        "Each with its reason from `tools/mutation_survivors.toml` where one is recorded",
        "(equivalent: no input can tell the mutant from the original; harmless: a tolerance",
        "or default whose exact value no contract fixes), else marked open.",
        "",
    ]
    counts = {"equivalent": 0, "harmless": 0, "open": 0}
    for r in results:
        for s in r["survivors"]:
            kind, reason = _note_for(notes, s)
            counts[kind] += 1
            lines.append(
                f"- `{s['file']}:{s['line']}` ({r['name']}, id {s['id']}): "
                f"`{s['source']}` -> `{s['mutant']}` - **{kind}**"
                + (f": {reason}" if reason else "")
            )
    lines += [
        "",
        f"Survivors: {counts['equivalent']} equivalent, {counts['harmless']} harmless, "
        f"{counts['open']} open.",
    ]
    text = "\n".join(lines) + "\n"
    (out / "report.md").write_text(text)
    (out / "report.json").write_text(json.dumps(results, indent=1))
    return text


def main(argv: list[str] | None = None) -> int:
    """Command line: run the selected targets and write the report."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--group", choices=("pure", "kernels", "all"), default="all")
    ap.add_argument("--only", default="", help="comma-separated target names")
    ap.add_argument("--jobs", type=int, default=2, help="targets run in parallel")
    ap.add_argument("--out", default="out/mutation")
    ap.add_argument(
        "--sample",
        type=float,
        default=1.0,
        help="fraction of the mutants tested (deterministic by mutant), default all",
    )
    ap.add_argument(
        "--sample-kernels",
        type=float,
        default=None,
        help="fraction for the kernels group (default: --sample)",
    )
    ap.add_argument(
        "--report-only",
        action="store_true",
        help="write the report from the results so far (also of a run still going)",
    )
    ap.add_argument(
        "--fresh", action="store_true", help="forget earlier results (else survivors are retested)"
    )
    args = ap.parse_args(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    mutmut = shutil.which("mutmut", path=str(Path(sys.executable).parent)) or "mutmut"
    only = {x for x in args.only.split(",") if x}
    todo = [
        t for t in TARGETS if (args.group in ("all", t.group)) and (not only or t.name in only)
    ]
    if not todo:
        print("no target selected", file=sys.stderr)
        return 2

    def frac(t: Target) -> float:
        if t.group == "kernels" and args.sample_kernels is not None:
            return args.sample_kernels
        return args.sample

    if args.report_only:
        results = []
        for t in todo:
            work = out / "work" / t.name
            if (work / ".mutmut-cache").exists():
                r = collect(t, work, frac(t))
                r.update(name=t.name, group=t.group, paths=list(t.paths), seconds=0.0)
                r.update(sample=frac(t), tests=_existing(t.tests))
                results.append(r)
        print(write_report(results, out))
        return 0
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = [
            pool.submit(run_target, t, out, sys.executable, mutmut, args.fresh, frac(t))
            for t in todo
        ]
        results = []
        for t, fut in zip(todo, futures, strict=True):
            r = fut.result()
            r.update(name=t.name, group=t.group, paths=list(t.paths))
            results.append(r)
    old = out / "report.json"
    if (only or args.group != "all") and old.exists():  # keep the other targets' results
        done = {r["name"] for r in results}
        results = [r for r in json.loads(old.read_text()) if r["name"] not in done] + results
        order = [t.name for t in TARGETS]
        results.sort(key=lambda r: order.index(r["name"]) if r["name"] in order else 99)
    print(write_report(results, out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
