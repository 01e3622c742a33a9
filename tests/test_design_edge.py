"""design warns when its best set lies on the edge of the searched range (issue 23)."""

from __future__ import annotations

import json
import logging
import subprocess
import sys

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.apps import design as dmod
from wetgranular.apps.design import design, range_edges


def test_range_edges_by_hand():
    vary = {"mass": np.array([0.04, 0.12, 0.2]), "container_height": np.array([0.009, 0.011])}
    best = {"mass": 0.2, "container_height": 0.009, "area": 3.0}
    assert range_edges(best, vary) == [
        {"parameter": "mass", "value": 0.2, "side": "upper"},
        {"parameter": "container_height", "value": 0.009, "side": "lower"},
    ]
    assert range_edges({"mass": 0.12, "container_height": 0.01, "area": 3.0}, vary) == []
    # one value searched is no range; no region anywhere is no optimum
    assert range_edges({"mass": 0.1, "area": 1.0}, {"mass": np.array([0.1])}) == []
    assert range_edges({"mass": 0.2, "container_height": 0.009, "area": 0.0}, vary) == []
    assert range_edges({**best, "valid": False}, vary) == []


def _fake_evaluate(peak):
    """An ``_evaluate`` whose area is largest at the mass ``peak`` (no model run)."""

    def evaluate(params_json, values, f, gamma, reach, period, cls):
        area = 1.0 / (1.0 + abs(values["mass"] - peak) * 100)
        return {
            **{k: float(v) for k, v in values.items()},
            "area": area,
            "min_width": 0.1,
            "cells": 1,
            "f_range": [float(f[0]), float(f[-1])],
            "gamma_range": [float(gamma[0]), float(gamma[-1])],
            "valid": True,
            "note": "",
        }

    return evaluate


@pytest.mark.parametrize(("peak", "side"), [(0.2, "upper"), (0.04, "lower"), (0.12, None)])
def test_design_result_field_and_log(monkeypatch, caplog, peak, side):
    monkeypatch.setattr(dmod, "_evaluate", _fake_evaluate(peak))
    with caplog.at_level(logging.WARNING, logger="wetgranular.apps.design"):
        r = design(wg.preset("A"), 4, "mass=40g:200g:5", nf=3, ngamma=3, progress=False)
    warned = [rec for rec in caplog.records if "edge of the searched range" in rec.message]
    assert r.best["mass"] == pytest.approx(peak)
    if side is None:
        assert r.at_edge == []
        assert r.edge_warning is None
        assert warned == []
    else:
        assert r.at_edge == [{"parameter": "mass", "value": pytest.approx(peak), "side": side}]
        assert f"{side} limit" in r.edge_warning
        assert "mass = " in r.edge_warning
        assert "kg" in r.edge_warning
        assert len(warned) == 1
        assert warned[0].levelno == logging.WARNING


def _written_json(result, out, saved):
    import matplotlib.pyplot as plt

    dmod.write_design(result, out)
    plt.close("all")
    # the figures were drawn and handed to save_figure (written by the CLI test of test_design)
    assert [p.name for p in saved[-2:]] == ["score_map.png", "best_diagram.png"]
    return json.loads((out / "design.json").read_text())


def test_design_json_carries_the_warning(monkeypatch, tmp_path):
    """The warning in design.json; the PNG+PDF files are not rendered here (3/4 of the time)."""
    from wetgranular.plotting import figure

    saved = []
    monkeypatch.setattr(figure, "save_figure", lambda fig, path, **kw: saved.append(path))
    monkeypatch.setattr(dmod, "_evaluate", _fake_evaluate(0.2))
    r = design(wg.preset("A"), 4, "mass=40g:200g:3", nf=3, ngamma=3, progress=False)
    meta = _written_json(r, tmp_path, saved)
    assert meta["at_edge"] == [{"parameter": "mass", "value": 0.2, "side": "upper"}]
    assert "upper limit" in meta["edge_warning"]
    monkeypatch.setattr(dmod, "_evaluate", _fake_evaluate(0.12))
    r = design(wg.preset("A"), 4, "mass=40g:200g:3", nf=3, ngamma=3, progress=False)
    meta = _written_json(r, tmp_path, saved)
    assert meta["at_edge"] == []
    assert meta["edge_warning"] is None


@pytest.mark.slow
def test_design_cli_warns_on_stderr_once(tmp_path):
    """Two masses searched: the best is one of them, on an edge; one line on stderr."""
    out = tmp_path / "design"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "wetgranular",
            "design",
            "--period",
            "2",
            "--class",
            "I",
            "--vary",
            "mass=90g:130g:2",
            "--f",
            "40:80:10",
            "--gamma",
            "1:16:0.75",
            "--out",
            str(out),
            "--json",
            "--quiet",
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("WARNING wetgranular.apps.design:")
    assert "edge of the searched range" in lines[0]
    json.loads(res.stdout)  # stdout stays the ranked table
    meta = json.loads((out / "design.json").read_text())
    assert len(meta["at_edge"]) == 1
    assert meta["at_edge"][0]["parameter"] == "mass"
    assert meta["edge_warning"] == lines[0].split(": ", 1)[1]
