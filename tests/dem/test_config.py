import math

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.dem.config import (
    DEM_INFO,
    DemConfig,
    build_spec,
    cell_side,
    drive_for,
    harmonic_engines,
    model_drive,
)

P = wg.preset("A")


def test_cell_holds_the_presets_mass_per_area():
    # N beads of mean volume V_p (1 + p^2) on side^2 have the container's mass per area
    side = cell_side(P, 2000, 0.1)
    m_bead = P.bead_density * P.bead_volume * (1 + 0.1**2)
    assert 2000 * m_bead / side**2 == pytest.approx(P.mass / (math.pi * P.container_radius**2))


def test_sine_drive_amplitude_and_start():
    d = drive_for(60.0, 17.0)
    w = 2 * math.pi * 60.0
    assert d.z0 == pytest.approx(17.0 * 9.81 / w**2, rel=1e-6)
    assert d.start_phase() == pytest.approx(math.pi / 2, abs=1e-3)
    assert d.period_cycles() == 1


def test_fourier_drive_peak_acceleration_is_gamma():
    d = drive_for(50.0, 12.0, [(0.3, 0.5, 1.0)])
    phi = np.linspace(0, 4 * math.pi, 40001)
    assert np.max(np.abs(d.acc(phi))) / 9.81 == pytest.approx(12.0, rel=1e-6)
    assert d.period_cycles() == 2
    # the start is a top of the drive: velocity zero
    assert abs(d.vel(d.start_phase())) < 1e-3 * d.z0 * 2 * math.pi * 50


@pytest.mark.parametrize("q", [0.5, 1.0, 2.0, 1.5])
def test_harmonic_engines_integrate_to_the_drive(q):
    # Yade: v = -A w sin(w t + fi) at the start of a step, x += v dt; the engine phases put
    # the wall on z(phi) to second order in dt (the script subtracts w t0 for a late start).
    f, dt, phi_s = 60.0, 2e-5, 0.7
    terms = [(1e-3, 1.0, 0.0), (2e-4, q, 0.4)]
    eng = harmonic_engines(terms, f, phi_s, dt)
    n = int(2.0 / f / dt)
    t = np.arange(n) * dt
    v = sum(-a * 2 * math.pi * fq * np.sin(2 * math.pi * fq * t + fi) for a, fq, fi in eng)
    x = np.concatenate([[0.0], np.cumsum(v * dt)])
    tt = np.arange(n + 1) * dt
    z = sum(a * np.sin(qq * (phi_s + 2 * math.pi * f * tt) + p) for a, qq, p in terms)
    z = z - z[0]
    assert np.max(np.abs(x - z)) < 1e-3 * 1e-3  # < 1e-3 of the amplitude


def test_spec_time_step_and_sampling():
    cfg = DemConfig(beads=200, cycles=5)
    spec = build_spec(P, cfg, mode="shake", out="o.npz", yade_libdir="/y", drive=drive_for(60, 17))
    assert spec["dt"] <= cfg.contact_time / cfg.steps_per_contact
    assert spec["dt"] * spec["steps_per_cycle"] == pytest.approx(1 / 60.0, rel=1e-12)
    assert spec["steps_per_cycle"] == cfg.samples_per_cycle * spec["sample_every"]
    assert spec["Vb"] == P.V_b
    assert spec["sigma"] == P.surface_tension
    assert spec["capillar_type"] == "Willett_analytic"
    assert spec["H"] == P.container_height
    assert spec["pull_gap"] == P.s_c


def test_spec_pulloff_reaches_the_cap():
    cfg = DemConfig(beads=100)
    spec = build_spec(P, cfg, mode="pulloff", out="o.npz", yade_libdir="/y")
    ramp_end = -9.81 + spec["pull_jerk"] * spec["pull_max_steps"] * spec["dt"]
    assert ramp_end >= spec["pull_gmax"]


@pytest.mark.parametrize(
    "kw",
    [
        {"beads": 3},
        {"beads": 10.5},
        {"cycles": 0},
        {"threads": 0},
        {"friction": -1},
        {"restitution": 1.5},
        {"contact_time": 0},
        {"polydispersity": float("nan")},
        {"settle_max": -0.1},
        {"settle_steps_per_contact": 3},
        {"seed": "x"},
    ],
)
def test_bad_config(kw):
    with pytest.raises(InputError) as e:
        DemConfig(**kw)
    assert "\n" not in str(e.value)
    assert list(kw)[-1] in str(e.value)


def test_bad_spec_inputs():
    with pytest.raises(InputError):
        build_spec(P, DemConfig(), mode="stir", out="o", yade_libdir="/y")
    with pytest.raises(InputError):
        build_spec(P, DemConfig(), mode="shake", out="o", yade_libdir="/y")
    with pytest.raises(InputError):  # a cell narrower than 3 bead diameters
        build_spec(P, DemConfig(beads=20), mode="pulloff", out="o", yade_libdir="/y")
    with pytest.raises(InputError):
        drive_for(60, 0.0)
    with pytest.raises(InputError):
        drive_for(60, 10, [(0.1, -1, 0)])
    with pytest.raises(InputError):
        drive_for(60, 10, [(0.1, math.pi, 0)])


def test_every_parameter_is_documented():
    for name, info in DEM_INFO.items():
        assert info["description"], name
        assert "unit" in info


def test_model_drive_is_the_models_drive():
    # the DEM walls move as the model's container: same z(phi) and same Gamma (peak |z''|/g)
    from wetgranular.model.record import peak_factor

    p = wg.preset("A", drive="1/2:0.2:0.5")
    d = model_drive(p, 50.0, 12.0)
    w = 2 * math.pi * 50.0
    assert d.terms == ((0.2, 0.5, 0.5),)
    assert d.z0 == pytest.approx(12.0 * 9.81 / (w**2 * peak_factor(p)), rel=1e-4)
    sine = model_drive(P, 50.0, 12.0)
    assert sine.terms == ()
    assert sine.z0 == pytest.approx(12.0 * 9.81 / w**2, rel=1e-9)
