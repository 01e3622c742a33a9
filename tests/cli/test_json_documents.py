"""Every --json names its schema and carries the units of its numbers (issue 25).

One helper (:func:`wetgranular._io.json_document`, through ``echo_json``) builds every
document: ``"schema": "wetgranular.NAME/VERSION"``, the data, and ``"units"`` listing a unit
for every key under which a number appears; integral counts (``cycles``) are integers.
"""

from __future__ import annotations

import json

import pytest

from wetgranular._io import JSON_SCHEMAS, JSON_UNITS, json_document, missing_units
from wetgranular.params import PARAM_INFO

from .conftest import run

COMMANDS = [
    ("params", ["params", "--json"]),
    ("point", ["point", "--f", "60", "--gamma", "20", "--json", "--basins", "4"]),
    ("boundaries", ["boundaries", "in/diag.nc", "--json", "--min-cells", "1"]),
    (
        "bifurcation",
        ["bifurcation", "--f", "60", "--gamma", "10:12:1", "--impacts", "8", "--json"],
    ),
    ("onset-observables", ["onset-observables", "in/obs.csv", "--json"]),
    ("stability", ["stability", "in/obs.csv", "--json"]),
    ("strobe", ["strobe", "in/stack.npy", "--frames-per-cycle", "2", "--json"]),
    ("accel", ["accel", "in/trace0.csv", "in/trace1.csv", "--f", "60", "--json"]),
    ("mobility", ["mobility", "in/stack.npy", "--bead-px", "4", "--json"]),
    ("melt", ["melt", "in/stack.npy", "in/stack2.npy", "--gamma", "1,2", "--json"]),
]


@pytest.mark.parametrize(("schema", "argv"), COMMANDS, ids=[c[0] for c in COMMANDS])
def test_every_json_has_schema_and_units(schema, argv, ws, capsys):
    code, out, err = run(argv, capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["schema"] == f"wetgranular.{schema}/{JSON_SCHEMAS[schema]}"
    assert missing_units(doc) == []
    assert all(isinstance(u, str) and u for u in doc["units"].values())


def test_point_json_integral_cycles_and_units(ws, capsys):
    code, out, err = run(["point", "--f", "60", "--gamma", "20", "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["cycles"] == 4
    assert isinstance(doc["cycles"], int)  # "cycles": 4, not 4.0
    assert doc["units"]["lid_impact_phase"] == "rad"
    assert doc["units"]["f"] == "Hz"
    assert doc["units"]["lyapunov"] == "1/cycle"  # null here, its unit still given


def test_boundaries_json_keeps_the_old_class_key_for_one_release(ws, capsys):
    code, out, err = run(["boundaries", "in/diag.nc", "--json", "--min-cells", "1"], capsys)
    assert code == 0, err
    regions = json.loads(out)["regions"]
    assert regions
    assert all(r["class"] == r["orbit_class"] for r in regions)
    code, out, err = run(["boundaries", "in/diag.nc", "--csv", "--min-cells", "1"], capsys)
    header = out.splitlines()[0].split(",")
    assert header[2] == "orbit_class"
    assert header[-1] == "class"


def test_json_document_helper():
    doc = json_document([{"f": 60.0, "gamma": 2.0, "x_mm": 1.0}], "boundaries", key="regions")
    assert list(doc) == ["schema", "regions", "units"]
    assert doc["units"] == {"f": "Hz", "gamma": "1", "x_mm": "mm"}
    assert missing_units({"units": {}, "a": [1, 2]}) == ["a"]
    with pytest.raises(ValueError, match="schema"):
        json_document({}, "no-such-thing")


def test_parameter_units_match_their_metadata():
    for name, info in PARAM_INFO.items():
        if name in JSON_UNITS:
            assert JSON_UNITS[name] == (info.get("unit") or "1") or (
                name == "cycle_cap" and JSON_UNITS[name] == "cycle"
            ), name
