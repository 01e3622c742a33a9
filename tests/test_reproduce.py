"""report.md of ``reproduce`` carries the paper's numbers beside the model's (issue 23).

One coarse ``reproduce`` run (f step 20 Hz, Gamma step 0.5) is shared by the tests; its
calibration of V_b to the published class I ranges and its diagrams are the expensive part.
The figures are drawn but not rendered to files here (rendering was a third of the run):
``save_figure`` is recorded instead, and the written figures are checked by
``tests/cli/test_cli_model_sweep.py::test_diagram_boundaries_collapse_reproduce``.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.apps.reproduce import DRIFT_FREQUENCIES, paper_targets, reproduce
from wetgranular.calibration import model_edge
from wetgranular.model.published import CLASS1_FREQUENCY, PUBLISHED, published

pytestmark = pytest.mark.slow


PROGRESS: list[str] = []
SAVED: list[str] = []  # the figures reproduce() asked save_figure for


def _record_figure(fig, path, **kw):
    SAVED.append(str(path))
    return [str(path)]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    import logging

    from wetgranular.base.io import PROGRESS_LOGGER

    class Keep(logging.Handler):
        def emit(self, record):
            PROGRESS.append(record.getMessage())

    lg = logging.getLogger(PROGRESS_LOGGER)
    handler, level = Keep(), lg.level
    lg.addHandler(handler)
    lg.setLevel(logging.INFO)
    out = tmp_path_factory.mktemp("rep")
    from wetgranular.plotting import figure

    try:  # progress=True off a terminal: one line per step (issue 25)
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(figure, "save_figure", _record_figure)
            written = reproduce(out, f_step=20.0, gamma_step=0.5, progress=True, formats=("png",))
    finally:
        lg.removeHandler(handler)
        lg.setLevel(level)
    return written["report.md"].read_text()


def test_reproduce_says_one_line_per_step(report):
    steps = [m for m in PROGRESS if m.startswith("reproduce: ")]
    assert len(steps) == 4 + 3, PROGRESS  # sets A-D, instant rupture, calibration, its diagram
    assert steps[-1].startswith(f"reproduce: {len(steps)}/{len(steps)} diagrams (100 %)")
    assert not [m for m in PROGRESS if m.startswith("diagram: ")]  # no lines of its own
    assert len(SAVED) >= 4  # and the figures were drawn and handed on to be saved
    assert all(s.endswith(".png") for s in SAVED)


def _section(text: str, title: str) -> str:
    start = text.index(title)
    nxt = re.search(r"\n#{2,3} ", text[start + len(title) :])
    return text[start : start + len(title) + (nxt.start() if nxt else len(text))]


def _table(text: str) -> list[dict[str, str]]:
    """The first markdown table of ``text`` as rows keyed by the header."""
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("|"))
    rows = []
    for ln in lines[start:]:
        if not ln.startswith("|"):
            break
        rows.append(ln)
    head = []
    for c in (c.strip() for c in rows[0].strip("|").split("|")):
        n = sum(1 for h in head if h.split("#")[0] == c)
        head.append(c if n == 0 else f"{c}#{n + 1}")  # repeated headers: diff, diff#2, ...
    out = []
    for ln in rows[2:]:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        out.append(dict(zip(head, cells, strict=True)))
    return out


def _num(s: str) -> float:
    return float(s.replace(" (lid)", ""))


def test_sets_table_paper_column_and_difference(report):
    rows = _table(_section(report, "### Sets A-D"))
    assert [r["set"] for r in rows] == ["A", "B", "C", "D"]
    for r in rows:
        p = wg.preset(r["set"])
        h, phi = published(f"h/{r['set']}"), published(f"filling_fraction/{r['set']}")
        assert _num(r["h paper (mm)"]) == h.value
        assert _num(r["Phi paper"]) == phi.value
        assert _num(r["h model (mm)"]) == pytest.approx(p.h * 1e3, abs=5e-4)
        assert _num(r["diff (mm)"]) == pytest.approx(p.h * 1e3 - h.value, abs=5e-4)
        assert _num(r["diff"]) == pytest.approx(p.filling_fraction - phi.value, abs=5e-5)


def test_lid_line_table(report):
    rows = _table(_section(report, "### Lid line at the critical frequency"))
    assert [int(r["T"]) for r in rows] == [2, 3]
    for r in rows:
        v = published(f"gamma_lid_fc/T{r['T']}")
        assert _num(r["Gamma paper"]) == v.value
        assert _num(r["diff"]) == pytest.approx(_num(r["Gamma model"]) - v.value, abs=1e-3)
        assert abs(_num(r["diff"])) <= v.resolution / 2  # the paper's formula, rounded


def test_class1_table_paper_column_and_differences(report):
    sec = _section(report, "### Class I bands")
    assert f"f = {CLASS1_FREQUENCY:g} Hz" in sec  # the frequency is stated
    rows = _table(sec)
    assert [(int(r["T"]), r["edge"]) for r in rows] == [
        (2, "lower"),
        (2, "upper"),
        (3, "lower"),
        (3, "upper"),
    ]
    for r in rows:
        key = ("class1_low/T" if r["edge"] == "lower" else "class1_high/T") + r["T"]
        paper = published(key).value
        assert _num(r["paper"]) == paper
        # three model columns, each followed by its difference
        cols = list(r)
        for c in ("model willett", "model willett, calibrated V_b", "model instant"):
            d = r[cols[cols.index(c) + 1]]
            assert _num(d) == pytest.approx(_num(r[c]) - paper, abs=1.5e-3)
        # the default Willett band sits above the paper, the instant limit below it
        assert _num(r["model willett"]) > paper + 0.5
        assert _num(r["model instant"]) < paper


def test_offset_and_drift_are_the_computed_numbers(report):
    """The sentence quoting the offsets is the min/max of the tables, not hard-coded."""
    sec = _section(report, "### Class I bands")
    at_ref = [_num(r["diff"]) for r in _table(sec)]
    m = re.search(
        r"differ from the published ranges by ([+-][\d.]+) to ([+-][\d.]+) \(model - paper\) "
        rf"at {CLASS1_FREQUENCY:g} Hz and by ([+-][\d.]+) to ([+-][\d.]+)",
        sec,
    )
    assert m, sec
    assert float(m.group(1)) == pytest.approx(min(at_ref), abs=6e-3)
    assert float(m.group(2)) == pytest.approx(max(at_ref), abs=6e-3)
    drift = _table(sec[sec.index("| T | f (Hz) |") :])
    assert sorted({float(r["f (Hz)"]) for r in drift}) == list(DRIFT_FREQUENCIES)
    allv = []
    for r in drift:
        if r["model willett"] == "-":  # no band at this frequency on the coarse grid
            continue
        lo, hi = (_num(x) for x in r["diff lower / upper"].split(" / "))
        allv += [lo] if "(lid)" in r["model willett"] else [lo, hi]
    assert float(m.group(3)) == pytest.approx(min(allv), abs=6e-3)
    assert float(m.group(4)) == pytest.approx(max(allv), abs=6e-3)
    # Willett bands drift upward with f
    low2 = [
        _num(r["model willett"].split(" - ")[0])
        for r in drift
        if r["T"] == "2" and r["model willett"] != "-"
    ]
    assert len(low2) >= 3
    assert all(np.diff(low2) > 0)


def _calibrated(report):
    sec = _section(report, "### The bridge volume the published class I ranges imply")
    m = re.search(r"\*\*V_b = ([\d.e+-]+) \+- ([\d.e+-]+) m\^3\*\*", sec)
    assert m, sec
    return sec, float(m.group(1)), float(m.group(2))


def test_calibrated_bridge_volume_reproduces_the_published_ranges(report):
    """An independent model_edge call at the reported V_b gives the reported residuals, and
    each published edge is met within 2 sigma (sigma = 0.05, half the rounding step)."""
    sec, vb, u = _calibrated(report)
    assert "sigma = 0.05" in sec
    assert "at a bound" not in sec
    p = wg.preset("A")
    assert 0 < u < 0.5 * vb  # a real uncertainty, not a degenerate fit
    assert vb < 0.05 * p.V_b  # the published bands need far smaller bridges than the default
    obs = paper_targets()
    q = p.replace(bridge_volume=vb)
    edges = model_edge(
        q, obs.f, obs.periodicity, obs.edge, obs.gamma, edge_class="I", gamma_range=(4.0, 20.0)
    )
    rows = _table(sec)
    assert len(rows) == 4
    for r, e, g, sig in zip(rows, edges, obs.gamma, obs.sigma, strict=True):
        assert _num(r["paper"]) == g
        # the report rounds V_b to 4 digits: the edge moves by ~0.2 per unit of ln V_b
        assert _num(r["model at the fit"]) == pytest.approx(e, abs=2e-3)
        assert abs(e - g) <= 2 * sig
    # the stated uncertainty covers at least the rounding of the published edges alone:
    # u / V_b >= sigma / sqrt(sum J^2), J = d edge / d ln V_b (here by a finite difference)
    up = model_edge(
        p.replace(bridge_volume=vb + u),
        obs.f,
        obs.periodicity,
        obs.edge,
        obs.gamma,
        edge_class="I",
        gamma_range=(4.0, 20.0),
    )
    jac = (up - edges) / math.log1p(u / vb)
    assert np.all(jac > 0)  # every edge rises with V_b
    assert u / vb >= 0.8 * float(obs.sigma[0]) / math.sqrt(float(np.sum(jac**2)))


def test_onsets_table_has_paper_and_calibrated_rows(report):
    sec = _section(report, "### Onsets Gamma~_c of the class II regions")
    rows = _table(sec)
    names = [r["set"] for r in rows]
    assert "A, calibrated V_b" in names
    cal = {int(r["k"]): r["Gamma~_c model"] for r in rows if r["set"] == "A, calibrated V_b"}
    m = re.search(r"predicts Gamma~_c = (\S+) \(k = 2\) and (\S+) \(k = 3\)", sec)
    assert m, sec
    assert (m.group(1), m.group(2)) == (cal[2], cal[3])
    for r in rows:
        k = int(r["k"])
        pv = published(f"gamma_tilde_c/k{k}")
        pav = published(f"gamma_tilde_c_analytic/T{k + 1}")
        assert _num(r["Gamma~_c paper"]) == pv.value
        assert _num(r["T^2/8 paper"]) == pav.value
        assert _num(r["T^2/8"]) == pytest.approx((k + 1) ** 2 / 8, abs=5e-4)
        if r["Gamma~_c model"] != "-":
            assert _num(r["diff"]) == pytest.approx(
                _num(r["Gamma~_c model"]) - pv.value, abs=1.5e-3
            )


def test_every_published_value_appears_in_the_report(report):
    sec = report[report.index("## The paper side by side") :]
    for v in PUBLISHED.values():
        decimals = max(0, round(-math.log10(v.resolution)))
        assert f"| {v.value:.{decimals}f} |" in sec, v.key
