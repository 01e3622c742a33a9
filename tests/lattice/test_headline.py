"""The lattice's one-line summary headlines what the lattice measured (issue 25)."""

import math

from wetgranular.cli.lattice_cmds import headline

BASE = {
    "k": 2,
    "k_source": "lattice",
    "locked_fraction": 0.83,
    "n_domains": 6,
    "kink_length_per_area_per_m": 4.5123456,
    "defects_three_phases": 0,
    "rotation_frequency_hz": float("nan"),
    "mean_front_speed_m_per_s": 0.0012345678,
}


def test_headline_leads_with_the_lattice_k_and_locked_fraction():
    line = headline(BASE, 2)
    assert line.startswith("lattice k=2 (83% of columns locked; point: 2)")
    assert "kink length 4.512 1/m" in line
    assert "front speed 1.235 mm/s" in line
    assert "rotation none" in line
    assert "nan" not in line.lower()


def test_headline_when_nothing_locked_says_so_and_never_prints_nan():
    s = dict(BASE, k_source="default", locked_fraction=0.0, n_domains=1)
    s["kink_length_per_area_per_m"] = math.nan
    s["mean_front_speed_m_per_s"] = math.nan
    line = headline(s, None)
    assert "0% of columns locked, none locked: the point's k; point: none" in line
    assert "kink length none" in line
    assert "front speed none" in line
    assert "nan" not in line.lower()
    assert "--k" in headline(dict(BASE, k_source="given"), 2)
