import math

import numpy as np
import pytest

from wetgranular.base.errors import InputError
from wetgranular.experiment import (
    fit_drive,
    gas_transition,
    load_trace,
    synthetic_accel_sweep,
    synthetic_accel_trace,
)
from wetgranular.experiment.accel import G


def test_fit_recovers_gamma_phase_noise_harmonics():
    t, a = synthetic_accel_trace(60.0, 12.3, noise=0.05, harmonics=(0.03, 0.01), phase=0.4, rng=1)
    fit = fit_drive(t, a, 60.0)
    assert fit.gamma == pytest.approx(12.3, abs=5 * fit.gamma_err + 1e-3)
    assert fit.phase == pytest.approx(0.4, abs=1e-3)
    assert fit.noise == pytest.approx(0.05, rel=0.05)
    assert fit.harmonics[1] == pytest.approx(0.03 * 12.3, rel=0.02)
    assert fit.harmonics[2] == pytest.approx(0.01 * 12.3, rel=0.05)
    assert fit.cycles == pytest.approx(30.0)
    assert fit.sample_rate == pytest.approx(20000.0)


@pytest.mark.parametrize("t0", [0.0137, 1.25, 407.3])
@pytest.mark.parametrize("phase", [-2.9, -0.7, 0.4, 3.0])
def test_phase_is_absolute_for_traces_that_do_not_start_at_zero(t0, phase):
    """a = Gamma g sin(2 pi f t + phase) in absolute time, whatever the trace's start."""
    f, gamma = 47.0, 6.5
    t = t0 + np.arange(4000) / 8000.0
    a = gamma * G * np.sin(2 * np.pi * f * t + phase)
    fit = fit_drive(t, a, f, harmonics=1)
    wrapped = np.angle(np.exp(1j * (fit.phase - phase)))
    assert abs(wrapped) < 1e-6
    assert -np.pi <= fit.phase < np.pi
    assert fit.gamma == pytest.approx(gamma, rel=1e-9)
    assert fit.offset == pytest.approx(0.0, abs=1e-9)
    # cosine drive: phase pi/2
    fit = fit_drive(t, G * np.cos(2 * np.pi * f * t), f, harmonics=1)
    assert abs(np.angle(np.exp(1j * (fit.phase - np.pi / 2)))) < 1e-6


def test_offset_and_harmonic_amplitudes_in_units_of_g():
    t = np.arange(6000) / 12000.0
    w = 2 * np.pi * 50.0 * t
    a = G * (0.2 + 4.0 * np.sin(w) + 0.3 * np.cos(2 * w) + 0.1 * np.sin(3 * w + 1.0))
    fit = fit_drive(t, a, 50.0, harmonics=3)
    assert fit.offset == pytest.approx(0.2, rel=1e-9)
    assert fit.harmonics == pytest.approx([4.0, 0.3, 0.1], rel=1e-9)
    assert fit.noise == pytest.approx(0.0, abs=1e-9)
    assert fit.samples == 6000
    assert fit.cycles == pytest.approx(25.0, rel=1e-12)


def test_refine_frequency():
    t, a = synthetic_accel_trace(60.3, 8.0, noise=0.02, rng=2)
    rough = fit_drive(t, a, 60.0)
    fine = fit_drive(t, a, 60.0, refine=True)
    assert fine.f == pytest.approx(60.3, abs=1e-3)
    assert fine.noise < rough.noise
    assert fine.gamma == pytest.approx(8.0, abs=0.01)


def test_harmonics_limited_by_nyquist():
    t = np.arange(400) / 500.0  # 500 samples/s, f = 60: harmonics up to 4 below Nyquist
    a = 3 * G * np.sin(2 * np.pi * 60 * t)
    fit = fit_drive(t, a, 60.0, harmonics=10)
    assert len(fit.harmonics) == 4
    assert fit.gamma == pytest.approx(3.0, rel=1e-9)


def test_too_short_and_too_slow():
    t, a = synthetic_accel_trace(60.0, 5.0, duration=0.02)
    with pytest.raises(InputError, match="too short for f=60 Hz"):
        fit_drive(t, a, 60.0)
    t = np.arange(100) / 100.0
    with pytest.raises(InputError, match="sampled too slowly"):
        fit_drive(t, np.sin(t), 60.0)
    with pytest.raises(InputError, match="f=-1"):
        fit_drive(t, np.sin(t), -1.0)


def test_recovers_planted_gas_transition():
    gammas = np.arange(10.0, 20.01, 0.5)
    for gg, seed in ((15.2, 0), (12.1, 1), (18.7, 2)):
        traces = synthetic_accel_sweep(60.0, gammas, gg, rng=seed)
        fits, tr = gas_transition(traces, 60.0)
        assert abs(tr.gamma - gg) <= tr.uncertainty
        assert tr.significant
        assert tr.ratio > 4
        np.testing.assert_allclose([f.gamma for f in fits], gammas, atol=0.01)


def test_load_csv_npy_units(tmp_path):
    t, a = synthetic_accel_trace(50.0, 4.0, duration=0.2, rng=3)
    p = tmp_path / "tr.csv"
    p.write_text(
        "# accelerometer\ntime_s,acc\n"
        + "\n".join(f"{x:.9g},{y:.9g}" for x, y in zip(t, a, strict=True))
    )
    t2, a2 = load_trace(p)
    np.testing.assert_allclose(a2, a, rtol=1e-8)
    q = tmp_path / "tr_g.csv"
    q.write_text("\n".join(f"{x:.9g},{y / G:.9g},extra" for x, y in zip(t, a, strict=True)))
    np.testing.assert_allclose(load_trace(q, unit="g")[1], a, rtol=1e-7)
    n = tmp_path / "tr.npy"
    np.save(n, np.stack([t, a]))
    np.testing.assert_allclose(load_trace(n)[0], t)
    np.save(n, np.column_stack([t, a]))
    np.testing.assert_allclose(load_trace(n)[1], a)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("t,a\n0,1\n0.1,x\n", "line 3"),
        ("0,1\n0.1,2\n0.1,3\n0.2,4\n0.3,5\n", "time must increase"),
        ("0,1\n0.1,2\n", "2 samples"),
        ("0\n1\n", "two columns"),
    ],
)
def test_load_errors(tmp_path, text, match):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(InputError, match=match):
        load_trace(p)


def test_load_missing_and_bad_npy(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_trace(tmp_path / "none.csv")
    p = tmp_path / "x.npy"
    np.save(p, np.zeros((3, 3)))
    with pytest.raises(InputError, match="shape"):
        load_trace(p)
    p.write_bytes(b"garbage")
    with pytest.raises(InputError, match="cannot be read"):
        load_trace(p)
    with pytest.raises(InputError, match="unit="):
        load_trace(p, unit="furlongs")


def test_trace_checks_name_the_problem():
    """Four samples are the fewest accepted (three are refused), both arrays must be 1-D of
    one length, and a NaN in either column is refused naming the sample."""
    t4 = np.array([0.0, 0.1, 0.2, 0.3])
    with pytest.raises(InputError, match="sampled too slowly"):  # a trace, too slow for a fit
        fit_drive(t4, np.ones(4), 60.0)
    with pytest.raises(InputError, match="has 3 samples: at least 4 are needed"):
        fit_drive(t4[:3], np.ones(3), 60.0)
    with pytest.raises(InputError, match="two columns of equal length"):
        fit_drive(t4[:, None], np.ones(4), 60.0)
    with pytest.raises(InputError, match="two columns of equal length"):
        fit_drive(t4, np.ones((4, 1)), 60.0)
    a = np.ones(4)
    a[2] = np.nan
    with pytest.raises(InputError, match="sample 2 is not a finite number"):
        fit_drive(t4, a, 60.0)
    t = t4.copy()
    t[1] = np.inf
    with pytest.raises(InputError, match="sample 1 is not a finite number"):
        fit_drive(t, np.ones(4), 60.0)
    t = np.array([0.0, 0.5, 1.0, 1.0, 2.0])
    with pytest.raises(InputError, match="time must increase; sample 3 has t=1 after t=1$"):
        fit_drive(t, np.ones(5), 60.0)


def test_load_skips_blank_lines_and_refuses_arrays_that_are_not_a_trace(tmp_path):
    p = tmp_path / "trace.csv"
    p.write_text("# t, a\n0,1\n   \n,\n0.1,2\n0.2,3\n0.3,4\n")
    t, a = load_trace(p, unit="g")
    assert t.tolist() == [0.0, 0.1, 0.2, 0.3]
    assert a.tolist() == pytest.approx([G, 2 * G, 3 * G, 4 * G], rel=1e-15)
    for bad in (np.array([["a", "b"]] * 4), np.array([1.0, 2.0])):
        n = tmp_path / "bad.npy"
        np.save(n, bad)
        with pytest.raises(InputError, match=r"an array of shape \(n, 2\) or \(2, n\)"):
            load_trace(n)


def test_noise_is_what_the_fitted_harmonics_leave():
    """harmonics=H fits harmonics 1..H (default 5): a planted harmonic H + 1 of 0.5 g is
    left in the residual, RMS 0.5 / sqrt(2) g; with one more harmonic it is removed."""
    f = 50.0
    t = np.arange(20000) / 10000.0  # 2 s at 10 kHz: 100 whole cycles
    w = 2 * np.pi * f * t
    a = G * (4.0 * np.sin(w) + 0.5 * np.sin(3 * w + 0.3))
    fit2 = fit_drive(t, a, f, harmonics=2)
    assert len(fit2.harmonics) == 2
    assert fit2.noise == pytest.approx(0.5 / np.sqrt(2), rel=1e-3)
    assert fit_drive(t, a, f, harmonics=3).noise < 1e-9
    a6 = G * (4.0 * np.sin(w) + 0.5 * np.sin(6 * w))
    default = fit_drive(t, a6, f)
    assert len(default.harmonics) == 5
    assert default.noise == pytest.approx(0.5 / np.sqrt(2), rel=1e-3)


def test_second_header_line_is_an_error_naming_both_values(tmp_path):
    p = tmp_path / "two_headers.csv"
    p.write_text("t,a\nunits,g\n0,1\n0.1,2\n0.2,3\n0.3,4\n")
    with pytest.raises(InputError, match=r"line 2: 'units', 'g' are not numbers"):
        load_trace(p)
    p.write_text("t,a\n0,1\n0.1,x\n0.2,3\n0.3,4\n")
    with pytest.raises(InputError, match=r"line 3: '0.1', 'x' are not numbers"):
        load_trace(p)


def test_fit_options_are_checked_and_cycles_count_from_the_first_sample():
    f = 60.0
    t = 5.0 + np.arange(350) / 6000.0  # starts at 5 s: 350 samples at 6 kHz, 3.5 cycles
    a = G * 2.0 * np.sin(2 * np.pi * f * t)
    fit = fit_drive(t, a, f)  # 3.5 cycles: above the default minimum of 3
    assert fit.cycles == pytest.approx(3.5, rel=1e-12)
    assert fit.gamma == pytest.approx(2.0, rel=1e-9)
    with pytest.raises(InputError, match="at least 3 are needed"):
        fit_drive(t[:170], a[:170], f)  # 2.83 cycles
    slow_t = np.arange(400) / 100.0  # 0.5 Hz for 4 s at 100 samples/s: 2 cycles
    slow = fit_drive(slow_t, G * np.sin(np.pi * slow_t), 0.5, min_cycles=1.5)
    assert slow.gamma == pytest.approx(1.0, rel=1e-9)
    for bad in (0.0, math.nan, math.inf, "60"):
        with pytest.raises(InputError, match="^f="):
            fit_drive(t, a, bad)
    for bad in (True, 2.5, 0):
        with pytest.raises(InputError, match="^harmonics="):
            fit_drive(t, a, f, harmonics=bad)


def test_nyquist_limits_exactly():
    """Sampling at exactly 2 f is too slow; a harmonic exactly at Nyquist is not fitted."""
    t = np.arange(120) / 120.0
    with pytest.raises(InputError, match=r"120 samples/s, more than 120 are needed$"):
        fit_drive(t, np.sin(2 * np.pi * 60.0 * t), 60.0)
    t = np.arange(600) / 600.0  # Nyquist 300 Hz = 5 x 60 Hz
    fit = fit_drive(t, G * np.sin(2 * np.pi * 60.0 * t), 60.0, harmonics=8)
    assert len(fit.harmonics) == 4


def test_noise_is_the_unbiased_residual_standard_deviation():
    """Residual e orthogonal to the fitted columns (1, sin, cos of harmonics 1..H): the fit
    leaves exactly e, so noise = sqrt(|e|^2 / (n - 2H - 1)) and gamma_err = noise sqrt(2/n)."""
    f, n, H = 10.0, 40, 2
    t = np.arange(n) / 100.0  # 4 cycles at 100 samples/s
    w = 2 * np.pi * f * t
    cols = [np.ones(n)] + [g(h * w) for h in range(1, H + 1) for g in (np.sin, np.cos)]
    X = np.column_stack(cols)
    e = np.random.default_rng(7).normal(0.0, 0.3 * G, n)
    e -= X @ np.linalg.lstsq(X, e, rcond=None)[0]
    fit = fit_drive(t, G * 3.0 * np.sin(w) + e, f, harmonics=H)
    noise = math.sqrt(float(e @ e) / (n - 2 * H - 1)) / G
    assert fit.noise == pytest.approx(noise, rel=1e-9)
    assert fit.gamma_err == pytest.approx(noise * math.sqrt(2.0 / n), rel=1e-9)
    assert fit.gamma == pytest.approx(3.0, rel=1e-9)


def test_gas_transition_defaults_are_those_of_fit_drive_and_detect_jump():
    """harmonics 5 (fit_drive) and min_ratio 1.5 (detect_jump): a noise jump of ratio 2
    is significant."""
    f = 60.0
    t = np.arange(6000) / 6000.0
    w = 2 * np.pi * f * t
    rng = np.random.default_rng(3)
    traces = []
    for i, gam in enumerate(np.arange(10.0, 18.0)):
        level = 0.02 if i < 4 else 0.04
        traces.append((t, G * (gam * np.sin(w) + rng.normal(0.0, level, t.size))))
    fits, tr = gas_transition(traces, f)
    assert {len(x.harmonics) for x in fits} == {5}
    assert tr.ratio == pytest.approx(2.0, rel=0.1)
    assert tr.significant
    assert 13.0 < tr.gamma < 14.0
    # its uncertainty includes the Gamma fit errors of the traces (detect_jump's gamma_err)
    from wetgranular.experiment import detect_jump

    g = np.array([x.gamma for x in fits])
    noise = np.array([x.noise for x in fits])
    err = np.array([x.gamma_err for x in fits])
    want = detect_jump(g, noise, gamma_err=err)
    assert tr.uncertainty == pytest.approx(want.uncertainty, rel=1e-12)
    assert tr.uncertainty > detect_jump(g, noise).uncertainty
