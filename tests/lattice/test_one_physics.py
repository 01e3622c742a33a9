"""One physics (issue 24): the lattice runs on core's record, bridge law and Newton step.

* the lattice kernels get the record of ``wetgranular.model.record.kernel_record`` (core's
  slots, drive terms (q, r, phi)), unchanged, and give the results they gave with their own
  layout before (golden values of the old kernels);
* the Willett coefficients are written once in the package, the safeguarded Newton step once
  in the kernels;
* ``wetgranular lattice --drive q:r:phi`` works like every other command.
"""

from __future__ import annotations

import ast
import json
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.cli import main
from wetgranular.core import record as R
from wetgranular.core.drive import acceleration, motion, position, velocity
from wetgranular.lattice import LatticeParams, records, run_lattice
from wetgranular.lattice import _kernels as kn
from wetgranular.model.record import kernel_record

SRC = Path(wg.__file__).resolve().parent
sys.path.append(str(Path(__file__).resolve().parents[1]))  # for _source_trees (no shadowing)
from _source_trees import source, tree  # noqa: E402 - each file parsed once per process


@pytest.mark.parametrize("drive", ["", "1/2:0.2:0.3,2:0.1:1"])
def test_the_lattice_record_is_cores_record(drive):
    p = wg.preset("A", drive=drive)
    k, c = records(p, LatticeParams(size=8), 55.0, 18.0)
    K, ok = kernel_record(p, 55.0, 18.0)
    assert ok[0]
    np.testing.assert_array_equal(k, K[0])
    assert k.shape == (R.NK,)
    assert c.shape == (kn.N_COUPLING,)
    # no second layout: every K_ slot name the lattice kernels know is core's
    own = [n for n in vars(kn) if n.startswith("K_") and getattr(kn, n) != getattr(R, n, None)]
    assert own == []
    if drive:  # the terms in core's order (q, r, phi)
        assert tuple(k[R.K_TERMS : R.K_TERMS + 3]) == (0.5, 0.2, 0.3)


def test_motion_is_cores_drive_bit_for_bit():
    p = wg.preset("A", drive="1/2:0.2:0.3,3:0.05:-1")
    K, _ = kernel_record(p, 60.0, 20.0)
    k = np.ascontiguousarray(K[0])
    h = 1e-5
    for tau in np.linspace(-3.0, 40.0, 37):
        z, v, a, j = motion(tau, k)
        assert (z, v, a) == (position(tau, k), velocity(tau, k), acceleration(tau, k))
        jn = (acceleration(tau + h, k) - acceleration(tau - h, k)) / (2 * h)
        assert j == pytest.approx(jn, rel=1e-6, abs=1e-6)


#: strobe[-1][:6] (m) and the sums of the final z and v of a 6 x 6 lattice (32 columns), kink
#: start, mobility share 0.01, 8 cycles at 50 Hz, Gamma 17.3, computed by the lattice kernels
#: with their own record layout and drive record (r, q, phi), before issue 24.
GOLDEN = {
    "": (
        [
            0.001467862050049007,
            0.0017543856520205736,
            0.00511959521099925,
            0.003109613200649619,
            0.00018401852867100388,
            0.002825081115588546,
        ],
        721.0645449385557,
        -157.6789183976591,
    ),
    "1/2:0.2:0.3": (
        [
            0.004091374576091766,
            0.0034222532995045185,
            0.0035684525500983,
            0.0035647449549287558,
            0.004306954797357321,
            0.004066314548254013,
        ],
        272.64035488556175,
        304.33382088199056,
    ),
}


@pytest.mark.parametrize("drive", list(GOLDEN))
def test_lattice_kernels_on_cores_record_give_the_results_of_before(drive):
    # set A as the golden run had it: before issue 25 "0.78 mm" and "2.50 g/cm^3" converted
    # with a rounding error of one ulp (now exactly 0.00078 m and 2500 kg/m^3)
    old = {"bead_diameter": 0.0007800000000000001, "bead_density": 2499.9999999999995}
    p = wg.preset("A", drive=drive, **old)
    lp = LatticeParams(size=6, mobility_share=0.01, mechanism="columns")  # the old lattice
    run = run_lattice(p, 50.0, 17.3, lp, cycles=8, init="kink", seed=3, k=2)
    strobe, zsum, vsum = GOLDEN[drive]
    assert [float(x) for x in run.strobe[-1][:6]] == strobe
    assert float(np.sum(run.state.z)) == zsum
    assert float(np.sum(run.state.v)) == vsum


def test_lattice_on_the_bottom_starts_at_the_walls_position():
    """A column stuck on the bottom at phase 0 is where the bottom is (Fourier drive too)."""
    p = wg.preset("A", drive="1/2:0.2:0.3")
    run = run_lattice(p, 50.0, 17.3, LatticeParams(size=6), cycles=2, init="uniform")
    assert np.all(run.strobe[0] == 0.0)


def _code_constants(value: float) -> list[str]:
    """Files (relative to the package) and lines where a numeric literal ``value`` is written."""
    hits = []
    for path in sorted(SRC.rglob("*.py")):
        for node in ast.walk(tree(path)):
            if (
                isinstance(node, ast.Constant)
                and type(node.value) is float
                and node.value == value
            ):
                hits.append(f"{path.relative_to(SRC)}:{node.lineno}")
    return hits


def test_the_willett_coefficients_are_written_once():
    """2.1 (the linear coefficient of the Willett law) appears in code exactly once."""
    hits = _code_constants(2.1)
    assert len(hits) == 1, hits
    assert hits[0].startswith("core/laws.py:"), hits
    laws = (SRC / "core" / "laws.py").read_text()
    assert "WILLETT_LINEAR = 2.1" in laws
    assert "WILLETT_QUADRATIC = 10.0" in laws
    # no kernel or formula spells the law out: its expression lives in willett_denominator
    pattern = re.compile(r"(2\.1|WILLETT_LINEAR)\s*\*\s*S\b")
    where = [str(p.relative_to(SRC)) for p in SRC.rglob("*.py") if pattern.search(_code_only(p))]
    assert where == ["core/laws.py"]


def _code_only(path: Path) -> str:
    """The source of ``path`` without its docstrings and comments."""
    text = source(path)
    doc_lines: set[int] = set()
    for node in ast.walk(tree(path)):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr):
            v = body[0].value
            if isinstance(v, ast.Constant) and isinstance(v.value, str):
                doc_lines.update(range(v.lineno, v.end_lineno + 1))
    return "\n".join(
        line.split("#")[0] for i, line in enumerate(text.splitlines(), 1) if i not in doc_lines
    )


def test_the_safeguarded_newton_step_is_written_once():
    """The bracket safeguard ``not (lo < x < hi)`` appears only in core/newton.py."""
    pattern = re.compile(r"not\s*\(\s*\w+\s*<\s*\w+\s*<\s*\w+\s*\)")
    files = sorted((SRC / "core").glob("*.py")) + [SRC / "lattice" / "_kernels.py"]
    where = [str(p.relative_to(SRC)) for p in files if pattern.search(_code_only(p))]
    assert where == ["core/newton.py"]


def test_the_one_step_is_a_safeguarded_newton_step():
    from wetgranular.core.newton import falsi_step, newton_step

    f = lambda x: x * x - 2.0  # noqa: E731
    lo, hi, x = 0.0, 2.0, 2.0
    for _ in range(60):
        fx = f(x)
        if fx == 0.0:
            break
        xn, lo, hi = newton_step(x, fx, 2.0 * x, lo, hi, f(0.0))
        assert lo < xn < hi
        if abs(xn - x) < 1e-15:
            break
        x = xn
    assert x == pytest.approx(math.sqrt(2.0), rel=1e-15)
    # a zero derivative or an iterate outside the bracket: the midpoint
    assert newton_step(1.0, 1.0, 0.0, 0.0, 4.0, -1.0) == (0.5, 0.0, 1.0)
    assert newton_step(1.0, -1.0, 1e-3, 0.0, 4.0, -1.0) == (2.5, 1.0, 4.0)
    # the secant twin keeps both end values
    assert falsi_step(1.0, -1.0, 0.0, 2.0, -2.0, 2.0) == (1.0 + 1.0 / 3.0, 1.0, 2.0, -1.0, 2.0)


def _run_cli(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def _lattice_argv(out, *extra):
    return [
        "lattice", "--f", "50", "--gamma", "17.3", "--size", "8", "--cycles", "6",
        "--init", "kink", "--movie", "gif", "--out", str(out), "--json", "--quiet", *extra,
    ]  # fmt: skip


def test_lattice_cli_takes_the_drive_like_every_command(tmp_path, capsys):
    code, out, err = _run_cli(_lattice_argv(tmp_path / "d", "--drive", "1/2:0.2:0"), capsys)
    assert code == 0, err
    s = json.loads(out)
    # the single-particle point of the summary ran with the same drive as `point --drive`
    code, pout, err = _run_cli(
        ["point", "--f", "50", "--gamma", "17.3", "--drive", "1/2:0.2:0", "--json"], capsys
    )
    assert code == 0, err
    p = json.loads(pout)
    assert s["model_point"]["attractor_period"] == p["attractor_period"]
    assert p["attractor_period"] % 2 == 0  # the drive period is two cycles
    # and the lattice itself moved with it: other heights than under the pure sine
    code, out0, err = _run_cli(_lattice_argv(tmp_path / "s"), capsys)
    assert code == 0, err
    strobe = [(tmp_path / d / "strobe.tif").read_bytes() for d in ("d", "s")]
    assert strobe[0] != strobe[1]


@pytest.mark.parametrize("drive", ["1/7:0.2:0", "2:0.2", "1/2:0.2:PHI"])
def test_lattice_cli_bad_drive_is_one_line_exit_2(tmp_path, capsys, drive):
    code, out, err = _run_cli(_lattice_argv(tmp_path / "o", "--drive", drive), capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "drive=" in lines[0], err
    assert not (tmp_path / "o" / "summary.json").exists()
