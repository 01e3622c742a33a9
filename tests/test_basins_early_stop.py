"""Basins with an early stop (issue 27): the stated rule, its probability, bad options.

The rule (``wetgranular.model.attractors.early_stop``): a cell stops after n starts in a row
that found no new attractor, n the smallest with (1 - p)^n <= 1 - confidence; n independent
starts all miss an attractor whose basin holds a fraction q >= p of the starts with
probability (1 - q)^n <= (1 - p)^n.  The tests hold the kernel to that rule exactly (it stops
where the rule says, and its sets are those of the same starts taken without the stop) and
the rule's probability against repeated random start tables at a cell with a small basin.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import binom

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.model.attractors import basin_confidence, basins_points, early_stop

A_WILLETT = wg.preset("A")


@settings(max_examples=60, deadline=None)
@given(conf=st.floats(0.5, 0.999), p=st.floats(0.01, 0.6))
def test_run_length_is_the_smallest_n_of_the_rule(conf, p):
    n = early_stop(conf, p)
    assert (1.0 - p) ** n <= (1.0 - conf) * (1 + 1e-9)
    assert n == 1 or (1.0 - p) ** (n - 1) > (1.0 - conf) * (1 - 1e-9)


def test_defaults_and_no_stop():
    assert early_stop() == 29  # ceil(ln 0.05 / ln 0.9) = ceil(28.43)
    assert early_stop(1.0, 0.1) is None
    assert basin_confidence(29) == pytest.approx(1 - 0.9**29)
    assert basin_confidence(0) == 0.0


def _keys(raw, i, m=None):
    """Multiset of (state, stick period, period, lid) of cell i's attractors (with counts)."""
    out = {}
    for a in range(int(raw["n_attractors"][i])):
        key = (
            int(raw["state"][i, a]),
            int(raw["stick_period"][i, a]),
            int(raw["attractor_period"][i, a]),
            bool(raw["lid_contact"][i, a]),
        )
        frac = float(raw["basin_fraction"][i, a])
        out.setdefault(key, []).append(frac if m is None else round(frac * m))
    return out


@pytest.fixture(scope="module")
def cells():
    """120 random cells of preset A (willett) and their basins from one random start table."""
    rng = np.random.default_rng(2027)
    f = rng.uniform(20.0, 120.0, 120)
    g = rng.uniform(5.0, 30.0, 120)
    return f, g


@pytest.mark.parametrize(("conf", "p"), [(0.95, 0.1), (0.8, 0.25)])
def test_stop_where_the_rule_says_and_same_sets_as_the_prefix(cells, conf, p):
    """Each cell stops after exactly ``run`` starts without a new attractor (or uses all 64);
    its attractors and counts are those of its first ``used`` starts taken without a stop."""
    f, g = cells
    run = early_stop(conf, p)
    kw = dict(n=64, initial="grid")  # the R2 starts: n of them are the first n of 64
    early = basins_points(A_WILLETT, f, g, confidence=conf, min_fraction=p, **kw)
    full = basins_points(A_WILLETT, f, g, confidence=1.0, **kw)
    used = early["starts_used"]
    since = early["starts_since_new"]
    assert ((since == run) | (used == 64)).all()
    assert (since <= used - 1).all()
    assert (full["starts_used"] == 64).all()
    assert np.allclose(early["confidence"], 1.0 - (1.0 - p) ** since)
    # the prefix: every attractor of the early stop is in the full set, and with
    # used == 64 the sets are equal
    for i in range(f.size):
        ke, kf = _keys(early, i), _keys(full, i)
        assert set(ke) <= set(kf), (f[i], g[i])
        if used[i] == 64:
            assert {k: len(v) for k, v in ke.items()} == {k: len(v) for k, v in kf.items()}
    for u in np.unique(used):
        sel = np.nonzero(used == u)[0][:3]
        pre = basins_points(A_WILLETT, f[sel], g[sel], confidence=1.0, **{**kw, "n": int(u)})
        for j, i in enumerate(sel):
            assert _keys(pre, j, int(u)) == _keys(early, i, int(u))


def _core(K, ok, starts, run):
    """Per cell: {(state, stick period, period, lid): count} from the kernel itself."""
    from wetgranular.core.orbits import basins_grid

    na, _, cnt, st, sp, ap, lc, *_ = basins_grid(K, ok, starts, run, None)
    return [
        {
            (int(st[i, a]), int(sp[i, a]), int(ap[i, a]), bool(lc[i, a])): int(cnt[i, a])
            for a in range(int(na[i]))
        }
        for i in range(na.size)
    ]


def _flights(n, seed):
    """n independent random flight starts (the start table without its two rest starts)."""
    from wetgranular.model.attractors import start_table

    return start_table(n + 2, initial="random", rng=seed)[2:]


@pytest.fixture(scope="module")
def coexistence():
    """Cells of preset A (willett) with two attractors reached by random flights, and the
    smaller basin's fraction q among 4000 flights.  (The rest starts 0 and 1 reach both
    attractors at every such cell of the presets, so misses need flight-only tables.)"""
    from wetgranular.model.record import kernel_record

    ff, gg = np.meshgrid([50.0, 60.0], np.arange(15.0, 27.0, 0.25), indexing="ij")
    K, ok = kernel_record(A_WILLETT, ff.ravel(), gg.ravel())
    sets = _core(K, ok, _flights(400, 5), -1)
    two = [i for i, d in enumerate(sets) if len(d) == 2 and min(d.values()) >= 0.15 * 400]
    assert len(two) >= 4, "the strip has cells with two sizeable basins"
    K, ok = K[two], ok[two]
    sets = _core(K, ok, _flights(4000, 6), -1)
    q = np.array([min(d.values()) / 4000.0 if len(d) == 2 else np.nan for d in sets])
    return K, ok, sets, q


def test_missed_attractors_within_the_stated_probability(coexistence):
    """Early stop against every start of the same random table, over coexistence cells and
    40 tables: attractors with a basin >= p (in the full table) are missed in no more
    cell-tables than the rule's (1 - p)^n allows (binomial tail 1e-4), and the early sets
    are subsets of the full ones (the same starts, fewer of them)."""
    K, ok, _, _ = coexistence
    conf, p = 0.9, 0.3
    run = early_stop(conf, p)
    trials = 0
    missed = 0
    for seed in range(40):
        starts = _flights(64, 100 + seed)
        full = _core(K, ok, starts, -1)
        early = _core(K, ok, starts, run)
        for e, a in zip(early, full, strict=True):
            trials += 1
            assert set(e) <= set(a)
            missed += any(c >= p * 64 and k not in e for k, c in a.items())
    assert missed <= binom.ppf(1 - 1e-4, trials, (1.0 - p) ** run)


def test_miss_rate_of_a_small_basin_is_the_rule_s(coexistence):
    """At a cell with two attractors, basins q and 1 - q, independent starts and the early
    stop after ``run`` starts without a new one miss the smaller exactly when the first
    run + 1 starts all reach the larger: probability (1 - q)^(run + 1) <= (1 - q)^run, the
    rule's bound.  Held two-sided against 2000 random tables (binomial tails 1e-4, q within
    three standard errors of its 4000-start estimate): a stop one start earlier (or two
    later) than the rule lands outside."""
    K, ok, sets, q = coexistence
    j = int(np.nanargmin(q))
    minor = min(sets[j], key=sets[j].get)
    run = early_stop(0.7, 0.3)
    trials = 2000
    missed = sum(
        minor not in _core(K[j : j + 1], ok[j : j + 1], _flights(64, 2000 + s), run)[0]
        for s in range(trials)
    )
    se = math.sqrt(q[j] * (1 - q[j]) / 4000.0)
    hi = (1.0 - max(q[j] - 3 * se, 0.0)) ** (run + 1)
    lo = (1.0 - min(q[j] + 3 * se, 1.0)) ** (run + 1)
    assert binom.ppf(1e-4, trials, lo) <= missed <= binom.ppf(1 - 1e-4, trials, hi)


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"confidence": 0.0}, "confidence"),
        ({"confidence": 1.5}, "confidence"),
        ({"confidence": math.nan}, "confidence"),
        ({"confidence": "high"}, "confidence"),
        ({"confidence": True}, "confidence"),
        ({"min_fraction": 0.0}, "min_fraction"),
        ({"min_fraction": 1.0}, "min_fraction"),
        ({"min_fraction": -0.1}, "min_fraction"),
        ({"n": 0}, "n"),
        ({"n": 2.5}, "n"),
    ],
)
def test_bad_options_refused(kw, name):
    with pytest.raises(InputError, match=f"^{name}="):
        wg.basins(A_WILLETT, 60.0, 20.0, **kw)


def test_result_reports_starts_and_confidence():
    """A cell with one attractor stops after 1 + 29 starts at confidence 1 - 0.9^29, and
    with every start (confidence 1) reports 1 - 0.9^63."""
    r = wg.basins(A_WILLETT, 60.0, 10.0, n=64)
    assert r.n_attractors == 1
    d = r.to_dict()
    assert d["n_starts"] == 64
    assert d["starts_used"] == 30
    assert d["confidence"] == pytest.approx(1 - 0.9**29)
    assert d["min_basin_fraction"] == 0.1
    assert r.attractors[0].basin_fraction == 1.0
    assert "confidence" in repr(r)
    r = wg.basins(A_WILLETT, 60.0, 10.0, n=64, confidence=1.0)
    assert r.starts_used == 64
    assert r.confidence == pytest.approx(1 - 0.9**63)


@pytest.mark.parametrize(
    ("args", "name"),
    [
        (["point", "--f", "60", "--gamma", "20", "--basins", "8", "--basin-confidence", "2"],
         "basin_confidence"),
        (["point", "--f", "60", "--gamma", "20", "--basins", "8", "--basin-min-fraction", "1"],
         "basin_min_fraction"),
        (["point", "--f", "60", "--gamma", "20", "--basin-confidence", "0.9"],
         "basin_confidence"),
        (["diagram", "--f", "60:61:1", "--gamma", "5:6:1", "--basin-min-fraction", "0.2"],
         "basin_min_fraction"),
        (["diagram", "--f", "60:61:1", "--gamma", "5:6:1", "--basins", "4",
          "--basin-confidence", "nan"], "basin_confidence"),
    ],
)  # fmt: skip
def test_cli_bad_options_one_line(args, name, capsys):
    from wetgranular.cli import main

    with pytest.raises(SystemExit) as info:
        main(args)
    err = capsys.readouterr().err
    assert info.value.code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert name in lines[0], err


def test_cli_point_and_diagram_report_the_stop(tmp_path, capsys):
    import json

    from wetgranular.cli import main
    from wetgranular.sweep.diagram import read_dataset

    with pytest.raises(SystemExit) as info:
        main(["point", "--f", "60", "--gamma", "10", "--basins", "64", "--json",
              "--basin-confidence", "0.9", "--basin-min-fraction", "0.2"])  # fmt: skip
    assert info.value.code == 0
    d = json.loads(capsys.readouterr().out)["basins"]
    assert d["starts_used"] <= 64
    assert d["min_basin_fraction"] == 0.2
    nc = tmp_path / "b.nc"
    with pytest.raises(SystemExit) as info:
        main(["diagram", "--f", "58:62:2", "--gamma", "8:20:2", "--basins", "64",
              "--out", str(nc), "--quiet"])  # fmt: skip
    assert info.value.code == 0
    ds = read_dataset(nc)
    used = ds["basin_starts"].values
    conf = ds["basin_confidence"].values
    one = ds["n_attractors"].values == 1
    assert ((used >= 30) & (used <= 64)).all()
    assert np.allclose(conf[one & (used == 30)], 1 - 0.9**29, rtol=1e-6)
