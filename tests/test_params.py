"""Parameters: preset values of the original study, units, validation."""

import math

import pint
import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError


def test_preset_a_derived_values_model_md_section_2():
    p = wg.preset("A")
    assert p.h == pytest.approx(3.51e-3, rel=2e-3, abs=0)
    assert p.N_c == pytest.approx(3.53e4, rel=2e-3)
    assert p.F_b == pytest.approx(6.24, rel=2e-3)
    assert p.n == pytest.approx(5.63, rel=2e-3)
    assert p.filling_fraction == pytest.approx(0.21, abs=0.005)
    assert p.V_b == pytest.approx(0.016 * math.pi * 0.78e-3**3 / 6 / 3, rel=1e-12, abs=0)
    assert p.a_b == pytest.approx(-(p.n + 1) * 9.81)
    assert p.a_l == pytest.approx((p.n - 1) * 9.81)
    assert p.L == pytest.approx(10.6e-3 - p.h, rel=1e-12, abs=0)


@pytest.mark.parametrize(
    ("name", "h_mm", "phi"),
    [("A", 3.5, 0.21), ("B", 3.0, 0.18), ("C", 3.5, 0.18), ("D", 2.5, 0.18)],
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
    assert a.L == pytest.approx(b.L, rel=1e-12, abs=0) == pytest.approx(c.L, rel=1e-12, abs=0)
    assert wg.preset("A", contact_angle="10 deg").contact_angle == pytest.approx(math.radians(10))


def test_rupture_distance_laws():
    w = wg.preset("A")
    lian = wg.preset("A", rupture_distance="lian")
    assert lian.s_c == pytest.approx(w.V_b ** (1 / 3), rel=1e-12, abs=0)
    assert w.s_c == pytest.approx(
        w.V_b ** (1 / 3) + 0.1 * w.V_b ** (2 / 3) / 0.39e-3, rel=1e-12, abs=0
    )
    assert wg.preset("A", bridge_volume=2e-12).V_b == 2e-12
    assert wg.preset("A", bridges_per_bead=3).V_b == pytest.approx(2 * w.V_b, rel=1e-12, abs=0)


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
    assert q.mass == pytest.approx(0.096)
    assert p.mass == pytest.approx(0.113)


@pytest.mark.parametrize(
    ("kw", "needle"),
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
    assert needle in msg
    assert "\n" not in msg


def test_unknown_preset():
    with pytest.raises(InputError, match="preset"):
        wg.preset("Z")


def test_write_and_load_preset_file(tmp_path):
    from wetgranular.model.presets import write_preset

    p = wg.preset("B", bridge_volume=1.5e-12)
    path = tmp_path / "fitted.toml"
    write_preset(path, p, name="fitted", description="test")
    q = wg.preset(str(path))
    assert q.V_b == pytest.approx(1.5e-12, rel=1e-12, abs=0)
    assert q.n == pytest.approx(p.n)


# --------------------------------------------------------------------------- away from presets
# Every preset has contact angle 0, gravity 9.81 and round bead values: a formula with a wrong
# cos(theta), (1 + theta/2), coefficient or exponent passes them.  These generic values are
# chosen with no special relations between them; expected values are written out from
# model.md section 2 (not taken from the code) and compared relatively with abs=0.
GENERIC = dict(
    mass=0.0937,
    bead_diameter=0.61e-3,
    bead_density=2430.0,
    packing_fraction=0.61,
    packing_fraction_2d=0.79,
    liquid_content=0.021,
    bridges_per_bead=5.3,
    surface_tension=0.065,
    contact_angle=0.41,
    container_radius=0.071,
    container_height=11.3e-3,
    gravity=9.79,
)


def rel(x, tol=1e-12):
    return pytest.approx(x, rel=tol, abs=0)


def test_derived_quantities_at_generic_values_model_md_section_2():
    g = GENERIC
    p = wg.preset("A", **g)
    h = g["mass"] / (math.pi * g["container_radius"] ** 2 * g["bead_density"] * 0.61)
    n_c = 4 * 0.79 * g["container_radius"] ** 2 / g["bead_diameter"] ** 2
    f_b = math.pi * n_c * g["surface_tension"] * g["bead_diameter"] * math.cos(0.41)
    n = f_b / (g["mass"] * g["gravity"])
    v_p = math.pi * g["bead_diameter"] ** 3 / 6
    v_b = 2 * 0.021 * v_p / 5.3
    r = g["bead_diameter"] / 2
    s_c = (1 + 0.41 / 2) * (v_b ** (1 / 3) + 0.1 * v_b ** (2 / 3) / r)
    assert p.h == rel(h)
    assert p.filling_fraction == rel(
        g["mass"] / (math.pi * g["container_radius"] ** 2 * g["bead_density"] * 11.3e-3)
    )
    assert p.N_c == rel(n_c)
    assert p.F_b == rel(f_b)
    assert p.n == rel(n)
    assert p.a_b == rel(-(n + 1) * 9.79)
    assert p.a_l == rel((n - 1) * 9.79)
    assert p.L == rel(11.3e-3 - h)
    assert p.bead_volume == rel(v_p)
    assert p.V_b == rel(v_b)
    assert p.s_c == rel(s_c)
    assert p.gamma_tilde(47.0) == rel(47.0**2 * (11.3e-3 - h) / 9.79)
    lian = wg.preset("A", **g, rupture_distance="lian")
    assert lian.s_c == rel((1 + 0.41 / 2) * v_b ** (1 / 3))
    assert set(p.derived()) == set(p.DERIVED_UNITS)
    for name, value in p.derived().items():
        assert value == rel(getattr(p, name)), name


def test_contact_angle_scales_the_bridge_force_by_its_cosine():
    base = wg.preset("A")
    for theta in (0.2, 0.7, 1.3):
        p = wg.preset("A", contact_angle=theta)
        assert p.F_b == rel(base.F_b * math.cos(theta))
        assert p.n == rel(base.n * math.cos(theta))
        assert p.s_c == rel(base.s_c * (1 + theta / 2))
    assert wg.preset("A", contact_angle=math.pi / 2).F_b == pytest.approx(0.0, abs=1e-15)


def test_explicit_bridge_volume_overrides_the_even_split():
    p = wg.preset("A", bridge_volume=1.7e-12, bridges_per_bead=2.0, liquid_content=0.05)
    assert p.V_b == 1.7e-12
    assert p.to_dict()["bridge_volume"] == 1.7e-12
    assert wg.preset("A").to_dict()["bridge_volume"] is None


@pytest.mark.parametrize(
    "kw",
    [
        {"liquid_content": 1e-9},  # low end excluded (issue 10: 0 divided by zero)
        {"liquid_content": 1.0},  # high end included
        {"packing_fraction": 1.0, "container_height": "20 mm"},
        {"contact_angle": math.pi / 2},
        {"surface_tension": 0.0},
        {"cycle_cap": 2},
        {"recurrence_tol": 0.1},
        {"rupture_rtol": 1e-3},
        {"rupture": "INSTANT"},
        {"cycle_cap": 7.0},
    ],
)
def test_range_ends_that_are_allowed(kw):
    wg.preset("A", **kw)


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"mass": 0}, "mass=0 is not allowed: a number > 0 and <= 1000 (kg)"),
        ({"liquid_content": -0.001}, "a number > 0 and <= 1 (dimensionless)"),
        ({"liquid_content": 1.001}, "a number > 0 and <= 1 (dimensionless)"),
        ({"liquid_content": 0}, "the dry limit is surface_tension=0"),
        ({"packing_fraction": 1.0001}, "a number > 0 and <= 1 (dimensionless)"),
        ({"contact_angle": 1.5708}, "contact_angle=1.5708 is not allowed: a number >= 0"),
        ({"cycle_cap": 1}, "cycle_cap=1 is not allowed: an integer >= 2"),
        ({"cycle_cap": True}, "cycle_cap=True is not allowed: an integer"),
        ({"cycle_cap": float("inf")}, "cycle_cap=inf is not allowed: an integer"),
        ({"recurrence_tol": 0.1001}, "recurrence_tol=0.1001 is not allowed"),
        ({"rupture": 3}, "rupture=3 is not allowed: one of willett, instant"),
        ({"rupture_distance": "x"}, "rupture_distance='x' is not allowed: one of willett, lian"),
    ],
)
def test_range_violations_name_value_and_range(kw, message):
    with pytest.raises(InputError) as info:
        wg.preset("A", **kw)
    assert message in str(info.value)


def test_container_must_exceed_layer_and_rupture_distance():
    h = wg.preset("A").h
    with pytest.raises(InputError, match=r"container_height=.*layer thickness h = "):
        wg.preset("A", container_height=h)
    wg.preset("A", container_height=h * 1.5, rupture="instant")
    s_c = wg.preset("A").s_c
    with pytest.raises(InputError, match="rupture distance"):
        wg.preset("A", container_height=h + s_c)
    wg.preset("A", container_height=h + 1.01 * s_c)
    wg.preset("A", container_height=h + 0.5 * s_c, rupture="instant")  # no bridge force
    wg.preset("A", container_height=h + 0.5 * s_c, surface_tension=0.0)  # dry


def test_defaults_are_the_values_of_model_md():
    """Every default is the spec's value (model.md sections 1-3), written out here."""
    from wetgranular.model.params import Container, Layer, Liquid, ModelOptions, Params

    layer = Layer(mass=0.113)
    assert (layer.bead_diameter, layer.bead_density) == (0.78e-3, 2500.0)
    assert (layer.packing_fraction, layer.packing_fraction_2d) == (0.64, 0.84)
    assert (layer.liquid_content, layer.bridges_per_bead, layer.bridge_volume) == (
        0.016,
        6.0,
        None,
    )
    liquid = Liquid()
    assert (liquid.surface_tension, liquid.contact_angle) == (0.072, 0.0)
    assert Container(container_height=0.0106).container_radius == 0.08
    opts = ModelOptions()
    assert (opts.rupture, opts.rupture_distance, opts.gravity) == ("willett", "willett", 9.81)
    assert (opts.cycle_cap, opts.rupture_rtol, opts.recurrence_tol) == (400, 1e-8, 1e-7)
    # the liquid and the options default when a parameter set is built from its parts
    p = Params(layer=layer, container=Container(container_height=0.0106))
    assert p.liquid == liquid
    assert p.options == opts
    assert p.n == pytest.approx(wg.preset("A").n, rel=1e-12)


def test_every_group_is_frozen_and_keyword_only():
    import dataclasses

    from wetgranular.model.params import Container, Layer, Liquid, ModelOptions

    p = wg.preset("A")
    for group, name in (
        (p.layer, "mass"),
        (p.liquid, "surface_tension"),
        (p.container, "container_height"),
        (p.options, "gravity"),
        (p, "layer"),
    ):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(group, name, 1.0)
    for cls, arg in ((Layer, 0.113), (Liquid, 0.072), (Container, 0.08), (ModelOptions, "x")):
        with pytest.raises(TypeError):
            cls(arg)


# --- the documented ranges (docs/io.md, "Parameter ranges") at both ends ---------------------

#: (parameter, low, low end included, high) as written in docs/io.md; every high end is
#: included, SI units.
DOCUMENTED_RANGES = [
    ("mass", 0.0, False, 1000.0),
    ("bead_diameter", 0.0, False, 0.1),
    ("bead_density", 0.0, False, 1e5),
    ("liquid_content", 0.0, False, 1.0),
    ("bridges_per_bead", 0.0, False, 100.0),
    ("bridge_volume", 0.0, False, 1e-3),
    ("surface_tension", 0.0, True, 10.0),
    ("contact_angle", 0.0, True, math.pi / 2),
    ("container_radius", 0.0, False, 10.0),
    ("container_height", 0.0, False, 1e4),
    ("gravity", 0.0, False, 1000.0),
    ("rupture_rtol", 0.0, False, 1e-3),
]


@pytest.mark.parametrize(("name", "low", "low_in", "high"), DOCUMENTED_RANGES)
def test_documented_upper_end_is_the_last_allowed_value(name, low, low_in, high):
    """A hair above the documented upper end is refused, naming the parameter and range."""
    with pytest.raises(InputError) as info:
        wg.preset("A", **{name: high * (1 + 1e-6)})
    msg = str(info.value)
    assert msg.startswith(f"{name}=")
    assert f"<= {high:g}" in msg


@pytest.mark.parametrize(("name", "low", "low_in", "high"), DOCUMENTED_RANGES)
def test_documented_lower_end_open_or_closed(name, low, low_in, high):
    if low_in:
        assert getattr(wg.preset("A", **{name: low}), name) == low
    else:
        with pytest.raises(InputError, match=rf"^{name}=0.0 is not allowed: a number > 0 "):
            wg.preset("A", **{name: low})


def test_small_gravity_and_huge_container_are_allowed():
    """Ends of the documented ranges away from the presets: g = 0.5 m/s^2, H = 1e4 m."""
    p = wg.preset("A", gravity=0.5, container_height=1e4)
    assert p.gravity == 0.5
    assert p.n == pytest.approx(wg.preset("A").n * 9.81 / 0.5, rel=1e-12)


def test_cycle_cap_ends():
    assert wg.preset("A", cycle_cap=1_000_000).cycle_cap == 1_000_000
    with pytest.raises(InputError) as info:
        wg.preset("A", cycle_cap=1_000_001)
    assert str(info.value).startswith(
        "cycle_cap=1000001 is not allowed: an integer >= 2 and <= 1000000"
    )


def test_range_help_texts_state_the_documented_ranges():
    """The help texts of the CLI options say what the validation allows (docs/io.md)."""
    from wetgranular.model.params import range_help

    assert range_help("f") == "a number >= 0.001 and <= 10000 (Hz)"
    assert range_help("gamma") == "a number >= 0 and <= 1000 (dimensionless)"
    assert range_help("mass") == "a number > 0 and <= 1000 (kg)"
    assert range_help("surface_tension").startswith("a number >= 0 and <= 10 (N/m)")
    assert range_help("cycle_cap") == "an integer >= 2 and <= 1000000"
    assert range_help("rupture") == "one of willett, instant"


def test_frequency_and_gamma_ends_of_the_documented_ranges():
    from wetgranular.model.point import check_point

    assert check_point(1e-3, 0.0) == (1e-3, 0.0)
    assert check_point(0.5, 0.5) == (0.5, 0.5)
    assert check_point(1e4, 1e3) == (1e4, 1e3)
    for f, g, name in ((1e4 * (1 + 1e-9), 1.0, "f"), (60.0, 1e3 * (1 + 1e-9), "gamma")):
        with pytest.raises(InputError, match=rf"^{name}="):
            check_point(f, g)
    with pytest.raises(InputError, match=r"^f="):
        check_point(0.999e-3, 1.0)


# --- drive terms (params.parse_drive) --------------------------------------------------------


def test_parse_drive_values():
    from fractions import Fraction

    from wetgranular.model.params import parse_drive

    assert parse_drive("  ") == ()
    assert parse_drive(None) == ()
    terms = parse_drive(" 1/6:0:90deg , 2:10:0.25 ")
    assert terms == ((Fraction(1, 6), 0.0, pytest.approx(math.pi / 2, rel=1e-15)), (2, 10.0, 0.25))
    assert parse_drive([(0.5, 0.2, 0.0)]) == ((Fraction(1, 2), 0.2, 0.0),)
    six = ",".join(["2:0.1:0"] * 6)
    assert len(parse_drive(six)) == 6  # MAX_DRIVE_TERMS terms are allowed


@pytest.mark.parametrize(
    "bad",
    [
        "2:0.3",
        "2::0",
        "2:0.3:0:1",
        "0:0.2:0",
        "1/7:0.2:0",
        "2:10.5:0",
        "2:-1e-9:0",
        ",".join(["2:0.1:0"] * 7),
        [(2, 0.3)],
        [(2, 0.3, 0.0, 1.0)],
        [(1 / 7, 0.3, 0.0)],
    ],
)
def test_parse_drive_refuses(bad):
    from wetgranular.model.params import parse_drive

    with pytest.raises(InputError, match=r"^drive="):
        parse_drive(bad)


def test_none_is_refused_where_a_value_is_required():
    """Only bridge_volume is optional (None: the even split); None elsewhere is bad input."""
    for name in ("mass", "bead_diameter", "surface_tension", "gravity", "container_height"):
        with pytest.raises(InputError, match=rf"^{name}=None is not allowed"):
            wg.preset("A", **{name: None})


def test_area_packing_fraction_is_a_fraction():
    assert wg.preset("A", packing_fraction_2d=1.0).packing_fraction_2d == 1.0
    with pytest.raises(InputError, match=r"^packing_fraction_2d=1.01 is not allowed"):
        wg.preset("A", packing_fraction_2d=1.01)


def test_drive_is_validated_and_canonical_in_a_parameter_set():
    assert wg.preset("A", drive=" 1/2:0.25:0 ").drive == "1/2:0.25:0.0"
    assert wg.preset("A").drive == ""
    with pytest.raises(InputError, match=r"^drive="):
        wg.preset("A", drive="1/7:0.2:0")


def test_drive_period_and_pure_sine_count_only_terms_with_amplitude():
    """Drive period: lcm of the denominators of the terms with r > 0; a drive whose extra
    terms all have r = 0 is the pure sine."""
    zero = wg.preset("A", drive="1/3:0:0,2:0:1")
    assert zero.is_sine
    assert zero.drive_period == 1
    assert not wg.preset("A", drive="2:1:0").is_sine
    assert wg.preset("A", drive="1/2:1:0").drive_period == 2
    assert wg.preset("A", drive="1/3:0:0,3/2:0.2:0,1/4:0.5:0").drive_period == 4
    assert wg.preset("A", drive="2/3:0.1:0,1/2:0.1:0").drive_period == 6


def test_willett_rupture_distance_must_fit_in_the_gap_for_weak_cohesion():
    """n = 0.5 (0 < n < 1): the bridge still holds, so s_c >= L is refused (model.md)."""
    weak = wg.preset("A", surface_tension=0.072 * 0.5 / wg.preset("A").n)
    assert weak.n == pytest.approx(0.5, rel=1e-9)
    with pytest.raises(InputError, match="rupture distance"):
        wg.preset(
            "A", surface_tension=weak.surface_tension, container_height=weak.h + 0.9 * weak.s_c
        )
    wg.preset("A", surface_tension=weak.surface_tension, container_height=weak.h + 1.1 * weak.s_c)
