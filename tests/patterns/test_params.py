import pytest

from wetgranular.base.errors import InputError
from wetgranular.patterns import DEFAULTS, PatternParams
from wetgranular.patterns.params import amplitude_bound


def test_defaults_per_k_validate():
    for k in DEFAULTS:
        p = PatternParams.default(k)
        assert p.k == k
        assert p.dt <= p.dt_max
        assert p.radius + 3 * p.wall_width < p.box / 2


def test_length_unit_maps_the_container_onto_8_cm():
    p = PatternParams.default(3)
    assert p.radius * p.length_unit == pytest.approx(0.08)


def test_amplitude_bound_real_2to1():
    # mu R - R^3 + gamma R = 0  ->  R^2 = mu + gamma
    assert amplitude_bound(1.0, 0.5, 2) == pytest.approx(1.5**0.5)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(box=-10.0), "box"),
        (dict(grid_size=-64), "grid_size"),
        (dict(grid_size=63), "grid_size"),
        (dict(radius=-3.0), "radius"),
        (dict(t_end=-1.0), "t_end"),
        (dict(dt=0.0), "dt"),
        (dict(wall_width=0.0), "wall_width"),
        (dict(noise=-0.1), "noise"),
        (dict(scheme="rk4"), "scheme"),
        (dict(precision="half"), "precision"),
        (dict(init="spiral"), "init"),
        (dict(mu=float("nan")), "mu"),
    ],
)
def test_bad_values_name_the_parameter(kwargs, name):
    with pytest.raises(InputError) as exc:
        PatternParams.default(2, **kwargs)
    msg = str(exc.value)
    assert msg.startswith(f"{name}=")
    assert "\n" not in msg


@pytest.mark.parametrize("k", [0, 5, -1, 2.5, True])
def test_k_outside_1_to_4(k):
    with pytest.raises(InputError, match=r"^k=.*1\.\.4"):
        PatternParams.default(k)
    with pytest.raises(InputError, match=r"^k="):
        PatternParams(k=k)


def test_container_larger_than_box():
    with pytest.raises(InputError, match=r"^radius=60 .*inside the box"):
        PatternParams.default(3, radius=60.0)


def test_unstable_time_step_refused():
    p = PatternParams.default(3)
    with pytest.raises(InputError, match=r"^dt=.*stability limit"):
        PatternParams.default(3, dt=1.01 * p.dt_max)
    with pytest.raises(InputError, match=r"^dt="):
        PatternParams.default(3, dt=0.6, scheme="etd2")


def test_strong_4to1_forcing_refused():
    with pytest.raises(InputError, match=r"^forcing=.*k = 4"):
        PatternParams.default(4, forcing=1.2)
