"""Every --json names its schema and carries the units of its numbers (issue 25).

One helper (:func:`wetgranular.base.io.json_document`, through ``echo_json``) builds every
document: ``"schema": "wetgranular.NAME/VERSION"``, the data, and ``"units"`` listing a unit
for every key under which a number appears; integral counts (``cycles``) are integers.
"""

from __future__ import annotations

import json

import pytest

from wetgranular.base.io import JSON_SCHEMAS, JSON_UNITS, json_document, missing_units
from wetgranular.model.params import PARAM_INFO

from .conftest import run

COMMANDS = [
    ("params", ["params", "--json"]),
    ("point", ["point", "--f", "60", "--gamma", "20", "--json", "--basins", "4"]),
    ("trajectory", ["trajectory", "--f", "60", "--gamma", "20", "--cycles", "2", "--json"]),
    ("boundaries", ["boundaries", "in/diag.nc", "--json", "--min-cells", "1"]),
    (
        "bifurcation",
        ["bifurcation", "--f", "60", "--gamma", "10:12:1", "--impacts", "8", "--json"],
    ),
    ("onset-observables", ["onset-observables", "in/obs.csv", "--json"]),
    ("stability", ["stability", "in/obs.csv", "--json"]),
    (
        "strobe",
        ["strobe", "in/stack.npy", "--frames-per-cycle", "2", "--max-period", "3", "--json"],
    ),
    ("accel", ["accel", "in/trace0.csv", "in/trace1.csv", "--f", "60", "--json"]),
    ("mobility", ["mobility", "in/stack.npy", "--bead-px", "4", "--npy", "m.npy", "--json"]),
    ("melt", ["melt", "in/stack.npy", "in/stack2.npy", "--gamma", "1,2", "--json"]),
    ("calibrate", ["calibrate", "edges1.csv", "--json", "--quiet"]),
    (
        "compare",
        ["compare", "in/obs.csv", "--gamma", "5:30:0.5", "--gamma-tilde", "0.5:3:0.25"]
        + ["--no-refine", "--json", "--quiet"],
    ),
    (
        "design",
        ["design", "--period", "2", "--class", "I", "--vary", "mass=90g:130g:2"]
        + ["--nf", "4", "--ngamma", "6", "--out", "des", "--json", "--quiet"],
    ),
    (
        "lattice",
        ["lattice", "--f", "50", "--gamma", "17.3", "--size", "8", "--cycles", "8"]
        + ["--out", "lat", "--json", "--quiet"],
    ),
    # review defect: diagram --json without --out exited 1 ("unknown JSON schema 'diagram'")
    ("diagram", ["diagram", "--preset", "A", "--f", "60:61:1", "--gamma", "10:11:1", "--json"]),
    (
        "phase-diagram",
        ["diagram", "--f", "60", "--gamma", "10:11:1", "--drive", "2:0.2:PHI"]
        + ["--phase", "0:90:90", "--json"],
    ),
    (
        "pattern",
        ["pattern", "--k", "2", "--grid-size", "16", "--box", "16", "--radius", "4"]
        + ["--t-end", "2", "--saves", "2", "--strobe-cycles", "4", "--out", "pat", "--json"]
        + ["--quiet"],
    ),
]


#: Inputs of the table's own, written into the workspace: two observed edges at one frequency
#: (the workspace's in/edges.csv has two frequencies, which doubles the fit's model scans).
OWN_INPUTS = {"edges1.csv": "f_Hz,gamma,periodicity,edge\n40,8.5,1,upper\n40,10.5,2,upper\n"}


@pytest.mark.parametrize(("schema", "argv"), COMMANDS, ids=[c[0] for c in COMMANDS])
def test_every_json_has_schema_and_units(schema, argv, ws, capsys):
    for name, text in OWN_INPUTS.items():
        (ws / name).write_text(text)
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
    argv = ["diagram", "--f", "40:60:5", "--gamma", "0:24:1", "--out", "b.nc", "--quiet"]
    code, out, err = run(argv, capsys)
    assert code == 0, err
    code, out, err = run(["boundaries", "b.nc", "--json", "--min-cells", "1"], capsys)
    assert code == 0, err
    assert missing_units(json.loads(out)) == []
    regions = json.loads(out)["regions"]
    assert regions
    assert all(r["class"] == r["orbit_class"] for r in regions)
    code, out, err = run(["boundaries", "b.nc", "--csv", "--min-cells", "1"], capsys)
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


def test_dem_documents_have_units_for_every_number():
    """The DEM needs Yade; its keys are checked against the units table without a run."""
    from wetgranular.base.io import json_unit
    from wetgranular.dem.compare import PHASE_KINDS, TABLE_COLUMNS
    from wetgranular.dem.run import DEM_UNITS

    text = {k for k in TABLE_COLUMNS if k.endswith(("_state", "_class", "_confidence"))}
    text |= {"period_agrees", "class_agrees"}
    for key in TABLE_COLUMNS:
        if key not in text:
            assert json_unit(key, DEM_UNITS) is not None, key
    for kind in PHASE_KINDS:
        assert json_unit(f"diff_{kind}", DEM_UNITS) == "rad"
    analysis = ["period", "phases", "spreads", "n_ref", "height_spread", "patch_spread"]
    summary = ["f", "gamma", "z0", "beads", "cycles", "cell_side", "h_dem", "mass"]
    pulloff = ["n_eff", "F_b_eff", "pull_at_detach", "contacts_per_area", "bridges_at_peak"]
    pulloff += ["ratio_to_model", "contacts_ratio_to_model", "F_b_model", "n_model"]
    for key in analysis + summary + pulloff + ["window", "wall_seconds", "steps", "threads"]:
        assert json_unit(key, DEM_UNITS) is not None, key
    doc = json_document({"phases": {"impact_lid": 1.0}, "cycles": 4.0}, "dem", units=DEM_UNITS)
    assert doc["units"]["phases"] == "rad"
    assert doc["cycles"] == 4


def test_trajectory_csv_writes_the_events_beside_it(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    argv = ["trajectory", "--f", "60", "--gamma", "20", "--cycles", "4", "--csv", "traj.csv"]
    code, out, err = run(argv, capsys)
    assert code == 0, err
    events = (tmp_path / "traj_events.csv").read_text().splitlines()
    assert events[0] == "kind,time_s,phase_rad,velocity_m_s,position_m"
    assert len(events) > 2
    assert "wrote traj_events.csv" in out
    assert (tmp_path / "traj.csv").read_text().startswith("t_s,periods,z_m,bottom_m,lid_m")
    code, out, err = run([*argv[:-1], "t2.csv", "--events", "ev.csv"], capsys)
    assert code == 0, err
    assert (tmp_path / "ev.csv").exists()
    assert not (tmp_path / "t2_events.csv").exists()


#: Commands with --json that the table above does not run, and why (each is still covered by
#: the schema check below).  A new command with --json must join the table or this list.
NOT_RUN = {
    "explore": "serves until stopped",
    "reproduce": "minutes of computation (every figure of the study)",
    "coexistence": "needs a diagram computed with --basins (test_coexistence_json)",
    "synth": "the synthetic-data writer, run by tests/experiment",
    "collapse": "a figure of several presets' boundaries (a tiny grid has none to plot)",
    "dem": "needs Yade",
    "dem run": "needs Yade",
    "dem compare": "needs Yade",
    "dem pulloff": "needs Yade",
    "dem measure": "needs a DEM output folder",
    "dem-compare": "needs Yade",
    "dem-pulloff": "needs Yade",
}


def _json_commands():
    """Every command path of the CLI that takes --json (hidden aliases included)."""
    import typer

    from wetgranular.cli._common import app

    root = typer.main.get_command(app)
    ctx_cls = type(typer.Context(root))  # typer's own click (vendored): duck-typed groups
    found = []

    def walk(group, path, ctx):
        for name in group.list_commands(ctx):
            sub = group.get_command(ctx, name)
            if sub is None:
                continue
            if hasattr(sub, "list_commands"):
                walk(sub, [*path, name], ctx_cls(sub, info_name=name, parent=ctx))
                continue
            opts = {o for prm in sub.params for o in getattr(prm, "opts", ())}
            if "--json" in opts:
                found.append(" ".join([*path, name]))

    walk(root, [], ctx_cls(root, info_name="wetgranular"))
    return found


def test_every_command_with_json_is_run_or_listed():
    """The class of the diagram defect: a --json nobody ran.  Walks the CLI's commands."""
    ran = {argv[0] for _, argv in COMMANDS}
    cmds = _json_commands()
    assert {"diagram", "point", "params", "experiment strobe"} <= set(cmds)  # sub-apps too
    known = ran | set(NOT_RUN)  # a sub-app command by its path or its alias's name
    missing = [c for c in cmds if c not in known and c.split()[-1] not in known]
    assert missing == []


def _schema_names():
    """(file, line, name) of every literal schema passed to the JSON writers in the source."""
    import ast
    from pathlib import Path

    import wetgranular

    writers = {"echo_json": 1, "json_document": 1, "_report": 2}
    out = []
    for path in Path(wetgranular.__file__).parent.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.Call):
                continue
            fn = node.func
            name = fn.id if isinstance(fn, ast.Name) else getattr(fn, "attr", None)
            i = writers.get(name)
            if i is None:
                continue
            arg = node.args[i] if len(node.args) > i else None
            for kw in node.keywords:
                if kw.arg == "schema":
                    arg = kw.value
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                out.append((path.name, node.lineno, arg.value))
    return out


def test_every_schema_named_in_the_source_is_registered():
    """Every literal schema name given to echo_json / json_document / _report is known."""
    names = _schema_names()
    assert {"diagram", "point", "synth"} <= {n for _, _, n in names}  # the walk sees them
    assert [x for x in names if x[2] not in JSON_SCHEMAS] == []


def test_coexistence_json(ws, capsys):
    argv = ["diagram", "--f", "60", "--gamma", "10:11:1", "--basins", "2", "--out", "b.nc"]
    code, _, err = run([*argv, "--quiet"], capsys)
    assert code == 0, err
    code, out, err = run(["coexistence", "b.nc", "--out", "co.png", "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["schema"] == f"wetgranular.coexistence/{JSON_SCHEMAS['coexistence']}"
    assert missing_units(doc) == []
