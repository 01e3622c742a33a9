"""Parameters: preset values of the original study, units, validation."""

import math

import pint
import pytest

import wetgranular as wg
from wetgranular.errors import InputError


def test_preset_a_derived_values_model_md_section_2():
    p = wg.preset("A")
    assert p.h == pytest.approx(3.51e-3, rel=2e-3)
    assert p.N_c == pytest.approx(3.53e4, rel=2e-3)
    assert p.F_b == pytest.approx(6.24, rel=2e-3)
    assert p.n == pytest.approx(5.63, rel=2e-3)
    assert p.filling_fraction == pytest.approx(0.21, abs=0.005)
    assert p.V_b == pytest.approx(0.016 * math.pi * 0.78e-3**3 / 6 / 3)
    assert p.a_b == pytest.approx(-(p.n + 1) * 9.81)
    assert p.a_l == pytest.approx((p.n - 1) * 9.81)
    assert p.L == pytest.approx(10.6e-3 - p.h)


@pytest.mark.parametrize(
    "name,h_mm,phi", [("A", 3.5, 0.21), ("B", 3.0, 0.18), ("C", 3.5, 0.18), ("D", 2.5, 0.18)]
)
def test_presets_table_model_md_section_1(name, h_mm, phi):
    p = wg.preset(name)
    assert p.h * 1e3 == pytest.approx(h_mm, abs=0.06)
    assert p.filling_fraction == pytest.approx(phi, abs=0.006)


def test_units_strings_quantities_and_si_floats_agree():
    ureg = pint.UnitRegistry()
    a = wg.preset("A", mass="113 g", container_height="10.6mm")
    b = wg.preset("A", mass=0.113, container_height=0.0106)
    c = wg.preset("A", mass=113 * ureg.gram, container_height=1.06 * ureg.cm)
    assert a.n == pytest.approx(b.n) == pytest.approx(c.n)
    assert a.L == pytest.approx(b.L) == pytest.approx(c.L)
    assert wg.preset("A", contact_angle="10 deg").contact_angle == pytest.approx(math.radians(10))


def test_rupture_distance_laws():
    w = wg.preset("A")
    lian = wg.preset("A", rupture_distance="lian")
    assert lian.s_c == pytest.approx(w.V_b ** (1 / 3))
    assert w.s_c == pytest.approx(w.V_b ** (1 / 3) + 0.1 * w.V_b ** (2 / 3) / 0.39e-3)
    assert wg.preset("A", bridge_volume=2e-12).V_b == 2e-12
    assert wg.preset("A", bridges_per_bead=3).V_b == pytest.approx(2 * w.V_b)


def test_dry_limit_allowed():
    assert wg.preset("A", surface_tension=0).n == 0.0


def test_gamma_tilde():
    p = wg.preset("A")
    assert p.gamma_tilde(60.0) == pytest.approx(60**2 * p.L / 9.81)


def test_frozen_and_replace():
    p = wg.preset("A")
    with pytest.raises(AttributeError):
        p.layer.mass = 1.0
    q = p.replace(mass="96 g")
    assert q.mass == pytest.approx(0.096) and p.mass == pytest.approx(0.113)


@pytest.mark.parametrize(
    "kw,needle",
    [
        ({"container_height": "3 mm"}, "container_height"),
        ({"mass": 0}, "mass"),
        ({"mass": -1}, "mass"),
        ({"bead_diameter": "-1 mm"}, "bead_diameter"),
        ({"container_radius": 0}, "container_radius"),
        ({"mass": float("nan")}, "mass"),
        ({"mass": float("inf")}, "mass"),
        ({"mass": "10 mm"}, "mass"),
        ({"container_height": "1 kg"}, "container_height"),
        ({"rupture": "sudden"}, "rupture"),
        ({"rupture_distance": "x"}, "rupture_distance"),
        ({"packing_fraction": 1.5}, "packing_fraction"),
        ({"surface_tension": -0.1}, "surface_tension"),
        ({"cycle_cap": 0}, "cycle_cap"),
        ({"cycle_cap": 2.5}, "cycle_cap"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_parameters_raise_one_line_naming_the_parameter(kw, needle):
    with pytest.raises(InputError) as info:
        wg.preset("A", **kw)
    msg = str(info.value)
    assert needle in msg and "\n" not in msg


def test_unknown_preset():
    with pytest.raises(InputError, match="preset"):
        wg.preset("Z")


def test_write_and_load_preset_file(tmp_path):
    from wetgranular.presets import write_preset

    p = wg.preset("B", bridge_volume=1.5e-12)
    path = tmp_path / "fitted.toml"
    write_preset(path, p, name="fitted", description="test")
    q = wg.preset(str(path))
    assert q.V_b == pytest.approx(1.5e-12)
    assert q.n == pytest.approx(p.n)
