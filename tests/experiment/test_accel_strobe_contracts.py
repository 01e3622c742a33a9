"""Contracts of the accelerometer fit and the stroboscopic periodicity, pinned exactly.

Issue 11 (mutation testing): these tests close the gaps that surviving mutants of
``experiment/accel.py`` and ``experiment/strobe.py`` showed.  Every expected value is derived
here from the synthetic input, never taken from the code under test:

* accelerometer traces are sampled on a whole number of drive cycles, so the discrete sine and
  cosine columns of the drive, its harmonics and a "residual" tone at a bin that is not a
  harmonic are exactly orthogonal: the fit returns the planted amplitudes, and the residual is
  the planted tone, so the noise level (sqrt(RSS / (n - p)), the unbiased estimate for a
  linear fit with p = 2 H + 1 parameters) and the Gamma error sigma sqrt(2 / n) are known in
  closed form;
* stroboscopic stacks are built from mean-zero, mutually orthogonal patterns (checkerboards,
  stripes) plus Gaussian noise, for which D(p) and the confidence have closed forms in the
  signal-to-noise ratio (see the derivation above ``test_period_two_confidence_for_a_given_snr``
  in test_strobe.py).
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from wetgranular.base.errors import InputError
from wetgranular.experiment import (
    cycle_average,
    fit_drive,
    gas_transition,
    lag_differences,
    load_trace,
    strobe_frames,
    strobe_period,
)
from wetgranular.experiment.accel import G
from wetgranular.experiment.images import ArraySource
from wetgranular.experiment.strobe import auto_block, coarse_grain, strobe_indices
from wetgranular.experiment.timing import Timing

# ------------------------------------------------------------------------- accelerometer


def _tone(n: int, m: int, amp: float, phase: float = 0.0) -> np.ndarray:
    """amp cos(2 pi m i / n + phase) at samples i = 0..n-1 (bin m of an n-point DFT)."""
    i = np.arange(n)
    return amp * np.cos(2 * np.pi * m * i / n + phase)


def _trace(n: int, rate: float, t0: float = 0.0) -> np.ndarray:
    return t0 + np.arange(n) / rate


@pytest.mark.parametrize("H", [1, 3, 5])
@pytest.mark.parametrize("t0", [0.0, 12.345])
def test_noise_is_the_unbiased_rms_residual_and_gamma_err_follows(H, t0):
    """64 samples over 4 cycles; residual tone at bin 6 (not a multiple of the drive bin 4).

    The fit removes the offset, the fundamental and the harmonics exactly and leaves the tone,
    so RSS = n b^2 / 2 and noise = sqrt(RSS / (n - 2 H - 1)) / g.
    """
    n, rate, f = 64, 64.0, 4.0
    t = _trace(n, rate, t0)
    gamma, phase, offset, b = 2.5, 0.9, 0.3, 0.4 * G
    a = G * (offset + gamma * np.sin(2 * np.pi * f * t + phase))
    for h in range(2, H + 1):  # harmonics 2..H, amplitude 0.1 h g
        a = a + 0.1 * h * G * np.cos(2 * np.pi * h * f * t)
    a = a + _tone(n, 6, b)
    fit = fit_drive(t, a, f, harmonics=H)
    noise = b / G * math.sqrt(n / 2 / (n - (2 * H + 1)))
    assert fit.noise == pytest.approx(noise, rel=1e-9)
    assert fit.gamma_err == pytest.approx(noise * math.sqrt(2.0 / n), rel=1e-9)
    assert fit.gamma == pytest.approx(gamma, rel=1e-9)
    assert abs(np.angle(np.exp(1j * (fit.phase - phase)))) < 1e-9
    assert fit.offset == pytest.approx(offset, rel=1e-9)
    assert fit.harmonics == pytest.approx([gamma] + [0.1 * h for h in range(2, H + 1)], rel=1e-9)
    assert fit.cycles == pytest.approx(4.0, rel=1e-12)
    assert fit.sample_rate == pytest.approx(rate, rel=1e-12)
    assert fit.samples == n


def test_harmonics_one_fits_the_fundamental_only():
    """A second harmonic is left in the residual by ``harmonics=1`` and removed by 2."""
    n, rate, f = 256, 256.0, 8.0
    t = _trace(n, rate, 3.0)
    second = 0.5
    a = G * (3.0 * np.sin(2 * np.pi * f * t + 0.7) + second * np.cos(2 * np.pi * 2 * f * t))
    one = fit_drive(t, a, f, harmonics=1)
    assert one.harmonics == pytest.approx([3.0], rel=1e-9)
    assert one.noise == pytest.approx(second * math.sqrt(n / 2 / (n - 3)), rel=1e-9)
    two = fit_drive(t, a, f, harmonics=2)
    assert two.harmonics == pytest.approx([3.0, second], rel=1e-9)
    assert two.noise < 1e-9


def test_default_is_five_harmonics_in_fit_and_sweep():
    """Harmonics 2..6 planted: the default fit keeps 1..5 and leaves the 6th as noise."""
    n, rate, f = 256, 256.0, 8.0
    t = _trace(n, rate)
    amps = [2.0, 0.2, 0.15, 0.1, 0.05, 0.3]
    a = sum(G * A * np.sin(2 * np.pi * (h + 1) * f * t) for h, A in enumerate(amps))
    fit = fit_drive(t, a, f)
    assert fit.harmonics == pytest.approx(amps[:5], rel=1e-9)
    assert fit.noise == pytest.approx(amps[5] * math.sqrt(n / 2 / (n - 11)), rel=1e-9)
    fits, _ = gas_transition([(t, a), (t, 1.5 * a)], f)
    assert [len(x.harmonics) for x in fits] == [5, 5]
    assert fits[1].noise == pytest.approx(1.5 * fit.noise, rel=1e-9)


def test_fewest_samples_four_with_one_degree_of_freedom():
    """4 samples, 1 cycle, H = 1: 3 parameters, dof 1; the Nyquist tone (-1)^i is residual."""
    t = np.arange(4.0)  # 1 sample/s, f = 0.25 Hz: 1 cycle
    b = 0.1 * G
    a = G * (0.2 + 2.0 * np.sin(2 * np.pi * 0.25 * t + 0.3)) + b * (-1.0) ** np.arange(4)
    fit = fit_drive(t, a, 0.25, min_cycles=1.0)
    assert len(fit.harmonics) == 1  # the 2nd harmonic would sit at Nyquist
    assert fit.gamma == pytest.approx(2.0, rel=1e-9)
    assert fit.phase == pytest.approx(0.3, abs=1e-9)
    assert fit.offset == pytest.approx(0.2, rel=1e-9)
    assert fit.noise == pytest.approx(math.sqrt(4 * b**2 / 1) / G, rel=1e-9)


def test_gamma_err_is_the_scatter_of_gamma_over_noise_realisations():
    """Monte Carlo: the std of the fitted Gamma over 400 noisy traces is gamma_err (10 %)."""
    rng = np.random.default_rng(11)
    n, rate, f, sigma = 200, 1000.0, 50.0, 0.5
    t = _trace(n, rate, 0.37)
    clean = 5.0 * G * np.sin(2 * np.pi * f * t + 1.1)
    fits = [fit_drive(t, clean + rng.normal(0, sigma * G, n), f) for _ in range(400)]
    scatter = np.std([x.gamma for x in fits], ddof=1)
    predicted = sigma * math.sqrt(2.0 / n)
    assert np.mean([x.gamma_err for x in fits]) == pytest.approx(predicted, rel=0.02)
    assert scatter == pytest.approx(predicted, rel=0.1)


def test_default_min_cycles_is_three_inclusive():
    """384 samples at 128 samples/s cover exactly 3 s: f = 1 Hz is 3.0 cycles, accepted."""
    t = _trace(384, 128.0)
    a = G * np.sin(2 * np.pi * t)
    assert fit_drive(t, a, 1.0).cycles == 3.0
    msg = "trace 'acc' is too short for f=0.99 Hz: 3 s cover 2.97 cycles, at least 3 are needed"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        fit_drive(t, a, 0.99, name="acc")


def test_duration_of_a_trace_that_does_not_start_at_zero():
    t = _trace(384, 128.0, t0=1000.0)
    fit = fit_drive(t, G * np.sin(2 * np.pi * t), 1.0)
    assert fit.cycles == pytest.approx(3.0, rel=1e-12)
    with pytest.raises(InputError, match="too short for f=0.5 Hz"):
        fit_drive(t, G * np.sin(np.pi * t), 0.5)


def test_a_slow_drive_below_one_hertz():
    t = _trace(1000, 100.0, 2.0)  # 10 s
    fit = fit_drive(t, 1.7 * G * np.sin(2 * np.pi * 0.5 * t - 1.0), 0.5)
    assert fit.gamma == pytest.approx(1.7, rel=1e-9)
    assert fit.phase == pytest.approx(-1.0, abs=1e-9)


@pytest.mark.parametrize("f", [0.0, -1.0, math.nan, math.inf, "60", None])
def test_bad_frequency_is_one_line_naming_f(f):
    t = _trace(400, 1000.0)
    with pytest.raises(InputError) as err:
        fit_drive(t, np.sin(t), f)
    text = str(err.value)
    assert text == f"f={f!r} is not allowed: a frequency > 0 (Hz)"


@pytest.mark.parametrize("h", [2.5, True, 0, -1])
def test_bad_harmonics_is_one_line_naming_harmonics(h):
    t = _trace(400, 1000.0)
    with pytest.raises(InputError) as err:
        fit_drive(t, np.sin(t), 60.0, harmonics=h)
    assert str(err.value) == f"harmonics={h!r} is not allowed: a whole number >= 1"


def test_drive_at_the_nyquist_frequency_is_too_slow():
    t = _trace(256, 128.0)  # Nyquist 64 Hz
    msg = "trace 'acc' is sampled too slowly for f=64 Hz: 128 samples/s, more than 128 are needed"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        fit_drive(t, np.sin(t), 64.0, name="acc")
    assert fit_drive(t, G * np.sin(2 * np.pi * 63.0 * t), 63.0).gamma == pytest.approx(
        1.0, rel=1e-9
    )


def test_harmonic_exactly_at_nyquist_is_dropped():
    """f = Nyquist / 4: harmonics 1..3 lie below Nyquist, the 4th on it (a zero sine column)."""
    t = _trace(512, 128.0)
    w = 2 * np.pi * 16.0 * t
    a = G * (2.0 * np.sin(w) + 0.3 * np.cos(2 * w) + 0.1 * np.sin(3 * w))
    fit = fit_drive(t, a, 16.0, harmonics=10)
    assert fit.harmonics == pytest.approx([2.0, 0.3, 0.1], rel=1e-9)


def test_trace_shape_and_length_checks():
    t = _trace(10, 100.0)
    with pytest.raises(InputError, match="two columns of equal length"):
        fit_drive(t.reshape(2, 5), np.sin(t), 1.0)
    with pytest.raises(InputError, match="two columns of equal length"):
        fit_drive(t, np.sin(t).reshape(2, 5), 1.0)
    with pytest.raises(InputError, match=r"^trace 'acc' has 3 samples: at least 4 are needed$"):
        fit_drive(t[:3], t[:3], 1.0, name="acc")


@pytest.mark.parametrize(("where", "bad"), [("a", 5), ("t", 7)])
def test_first_non_finite_sample_is_named(where, bad):
    t = _trace(20, 100.0)
    a = np.sin(t)
    arr = a if where == "a" else t
    arr[bad] = np.nan
    arr[bad + 4] = np.inf
    msg = f"trace 'acc': sample {bad} is not a finite number"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        fit_drive(t, a, 1.0, name="acc")


def test_first_non_increasing_time_is_named():
    t = np.array([0.0, 0.1, 0.2, 0.15, 0.4, 0.5, 0.5, 0.7])
    msg = "trace 'acc': time must increase; sample 3 has t=0.15 after t=0.2"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        fit_drive(t, np.sin(t), 1.0, name="acc")


def test_drive_fit_is_a_frozen_record():
    t = _trace(400, 1000.0)
    fit = fit_drive(t, G * np.sin(2 * np.pi * 50 * t), 50.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fit.gamma = 2.0  # type: ignore[misc]


def _sweep(gammas, levels, n=64, rate=64.0, f=4.0):
    """Traces with a deterministic residual tone (bin 6) of amplitude ``level`` g each."""
    t = _trace(n, rate, 0.5)
    return [
        (t, G * g * np.sin(2 * np.pi * f * t) + _tone(n, 6, lv * G))
        for g, lv in zip(gammas, levels, strict=True)
    ]


def test_gas_transition_ratio_two_is_significant_and_uncertainty_includes_gamma_errors():
    """Noise level doubles between Gamma 1.2 and 1.3: ratio 2 >= the default 1.5.

    Each noise level is level sqrt(n / 2 / (n - 11)) and each Gamma error is that times
    sqrt(2 / n); the uncertainty is sqrt((step / 2)^2 + (e_below^2 + e_above^2) / 4).
    """
    gammas = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5]
    levels = [2.0, 2.0, 2.0, 4.0, 4.0, 4.0]
    n = 64
    fits, tr = gas_transition(_sweep(gammas, levels), 4.0)
    assert [x.gamma for x in fits] == pytest.approx(gammas, rel=1e-9)
    assert tr.gamma == pytest.approx(1.25, rel=1e-9)
    assert tr.ratio == pytest.approx(2.0, rel=1e-9)
    assert tr.significant
    err = [lv * math.sqrt(n / 2 / (n - 11)) * math.sqrt(2 / n) for lv in (2.0, 4.0)]
    expected = math.sqrt(0.05**2 + 0.25 * (err[0] ** 2 + err[1] ** 2))
    assert tr.uncertainty == pytest.approx(expected, rel=1e-6)
    assert not gas_transition(_sweep(gammas, levels), 4.0, min_ratio=2.5)[1].significant


def test_gas_transition_names_must_match_the_traces():
    traces = _sweep([1.0, 1.1, 1.2, 1.3], [1.0, 1.0, 3.0, 3.0])
    with pytest.raises(InputError, match="one name per trace"):
        gas_transition(traces, 4.0, names=["a", "b", "c"])
    fits, _ = gas_transition(traces, 4.0, names=["a", "b", "c", "d"])
    assert len(fits) == 4


# ------------------------------------------------------------------------- trace files


def test_load_four_rows_is_the_minimum(tmp_path):
    p = tmp_path / "four.csv"
    p.write_text("0,1\n0.1,2\n0.2,3\n0.3,4\n")
    t, a = load_trace(p)
    np.testing.assert_array_equal(t, [0.0, 0.1, 0.2, 0.3])
    np.testing.assert_array_equal(a, [1.0, 2.0, 3.0, 4.0])
    p.write_text("0,1\n0.1,2\n0.2,3\n")
    with pytest.raises(InputError, match="has 3 samples: at least 4 are needed"):
        load_trace(p)


def test_load_skips_blank_and_whitespace_rows(tmp_path):
    p = tmp_path / "ws.csv"
    p.write_text("time,acc\n0,1\n   \n0.1,2\n , \n0.2,3\n\n0.3,4\n  # note\n")
    t, a = load_trace(p)
    np.testing.assert_array_equal(t, [0.0, 0.1, 0.2, 0.3])
    np.testing.assert_array_equal(a, [1.0, 2.0, 3.0, 4.0])


def test_load_allows_one_header_line_only(tmp_path):
    p = tmp_path / "two_headers.csv"
    p.write_text("time,acc\ns,m/s^2\n0,1\n0.1,2\n0.2,3\n0.3,4\n")
    msg = f"{p} line 2: 's', 'm/s^2' are not numbers"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        load_trace(p)
    q = tmp_path / "late.csv"
    q.write_text("t,a\n0,1\n0.1,x\n")
    with pytest.raises(InputError, match=re.escape("line 3: '0.1', 'x' are not numbers")):
        load_trace(q)


@pytest.mark.parametrize(
    "arr", [np.array([1.0, 2.0]), np.array([["a", "b"], ["c", "d"]]), np.zeros((2, 2, 2))]
)
def test_load_npy_of_wrong_shape_or_type(tmp_path, arr):
    p = tmp_path / "bad.npy"
    np.save(p, arr)
    with pytest.raises(InputError, match=r"an array of shape \(n, 2\) or \(2, n\)"):
        load_trace(p)


# ------------------------------------------------------------------------- stroboscopic


def _checker(n: int, s: float, m: int | None = None, cell: int = 4) -> np.ndarray:
    """Mean-zero checkerboard of cells ``cell`` x ``cell``, variance s^2, shape (n, m)."""
    y, x = np.mgrid[0:n, 0 : (n if m is None else m)]
    return s * np.where((x // cell + y // cell) % 2, 1.0, -1.0)


def _stripes(n: int, s: float, width: int = 8) -> np.ndarray:
    """Mean-zero vertical stripes, orthogonal to :func:`_checker` (variance s^2)."""
    x = np.arange(n)
    return s * np.where((x // width) % 2, 1.0, -1.0)[None, :] * np.ones((n, 1))


def _cyclic(k: int, count: int, shape=(32, 32), seed: int = 5) -> np.ndarray:
    """``count`` frames repeating k distinct random patterns cyclically."""
    r = np.random.default_rng(seed)
    pats = r.normal(size=(k, *shape))
    return pats[np.arange(count) % k]


def test_coarse_grain_block_means_and_cropping():
    f = np.arange(24, dtype=float).reshape(1, 4, 6)
    np.testing.assert_array_equal(
        coarse_grain(f, 2), [[[3.5, 5.5, 7.5], [15.5, 17.5, 19.5]]]
    )  # e.g. (0 + 1 + 6 + 7) / 4
    g = np.arange(35, dtype=np.uint8).reshape(1, 5, 7)
    out = coarse_grain(g, 2)  # last row and column cropped
    assert out.shape == (1, 2, 3)
    assert out[0, 1, 2] == (18 + 19 + 25 + 26) / 4
    one = coarse_grain(g, 1)
    assert one.dtype == np.float64
    np.testing.assert_array_equal(one, g)


@pytest.mark.parametrize(
    ("shape", "block"),
    [((10, 10), 1), ((64, 64), 1), ((95, 400), 1), ((96, 96), 2), ((400, 200), 4)],
)
def test_auto_block_is_min_side_over_48_at_least_1(shape, block):
    assert auto_block(shape) == block


def test_default_block_of_non_square_frames_uses_the_short_side(rng):
    """40 x 200 px frames: min side 40 < 48, so the default block is 1 (no coarse-graining)."""
    sigma = 0.5
    p = _checker(40, sigma, m=200)  # SNR 1
    frames = p + rng.normal(0, sigma, (12, 40, 200))
    np.testing.assert_array_equal(lag_differences(frames), lag_differences(frames, block=1))
    k, conf = strobe_period(frames)
    assert k == 1
    assert conf == pytest.approx(0.5, abs=0.03)  # SNR / (SNR + 1) at block 1
    assert (k, conf) == strobe_period(frames, block=1)


def test_lag_differences_default_lags_and_exact_values_under_flicker(rng):
    """Period-2 frames +-P (variance s^2) with a random brightness per frame (flicker).

    After each frame's mean is removed, D(odd) = 4 s^2 and D(even) = 0 exactly.
    """
    s = 1.5
    p = _checker(32, s)
    frames = np.array([p * (-1) ** c for c in range(10)]) + rng.uniform(0, 50, (10, 1, 1))
    D = lag_differences(frames)
    assert D.shape == (6,)
    np.testing.assert_allclose(D, [4 * s**2, 0, 4 * s**2, 0, 4 * s**2, 0], atol=1e-9)
    assert strobe_period(frames) == (2, 1.0)


def test_fewest_frames_max_period_plus_one_finds_the_longest_period():
    """7 frames of a 6-cycle with the default max_period 6: D(6) = 0 from one pair."""
    frames = _cyclic(6, 7)
    assert strobe_period(frames) == (6, 1.0)
    assert strobe_period(ArraySource(frames)) == (6, 1.0)  # a FrameSource is read whole


def test_too_few_frames_message():
    msg = "5 stroboscopic frames are too few for max_period=6: at least 7 (better 12) are needed"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        strobe_period(_cyclic(2, 5, shape=(16, 16)))


def test_max_period_one_reports_the_reproducible_fraction(rng):
    sigma = 0.5
    p = _checker(128, sigma)  # SNR 1: confidence 1 / 2
    frames = p + rng.normal(0, sigma, (12, 128, 128))
    k, conf = strobe_period(frames, max_period=1, block=1)
    assert k == 1
    assert conf == pytest.approx(0.5, abs=0.02)
    assert strobe_period(frames[:2], max_period=1, block=1)[0] == 1


def test_period_is_not_limited_by_the_frame_height():
    """Frames 3 px tall, period 4: the lags tried depend on the cycles, not on the pixels."""
    frames = _cyclic(4, 12, shape=(3, 64))
    assert strobe_period(frames, block=1) == (4, 1.0)


def test_brightness_offset_does_not_change_the_period_one_confidence(rng):
    sigma = 0.5
    p = _checker(128, sigma * math.sqrt(3.0)) + 100.0  # SNR 3 on a grey level of 100
    frames = p + rng.normal(0, sigma, (12, 128, 128))
    k, conf = strobe_period(frames, block=1)
    assert k == 1
    assert conf == pytest.approx(0.75, abs=0.02)


def test_period_one_confidence_uses_the_lag_one_difference(rng):
    """Static S (var s^2) + weak alternating Q (var e^2, orthogonal to S) + noise (sigma^2).

    D(1) = 4 e^2 + 2 sigma^2, var = s^2 + e^2 + sigma^2, so the reproducible fraction is
    (s^2 - e^2) / (s^2 + e^2 + sigma^2) = 1/3 for s = sigma, e = sigma / 2; the period-2 gap
    2 e^2 / (2 e^2 + sigma^2) = 1/3 is below min_contrast = 0.5, so k = 1.
    """
    sigma = 0.5
    S, Q = _checker(128, sigma), _stripes(128, sigma / 2)
    frames = np.array([S + Q * (-1) ** c for c in range(12)])
    frames = frames + rng.normal(0, sigma, frames.shape)
    k, conf = strobe_period(frames, block=1, min_contrast=0.5)
    assert k == 1
    assert conf == pytest.approx(1 / 3, abs=0.03)
    k, conf = strobe_period(frames, block=1, min_contrast=0.2)
    assert k == 2
    assert conf == pytest.approx(1 / 3, abs=0.03)


@pytest.mark.parametrize("scale", [1e-6, 1e-3, 1e4])
def test_period_and_confidence_do_not_depend_on_the_intensity_unit(rng, scale):
    """Height fields in metres or intensities in counts: the same (k, confidence)."""
    sigma = 0.5
    p = _checker(64, sigma)  # SNR 1: gap 2 / 3
    frames = np.array([p * (-1) ** c for c in range(12)]) + rng.normal(0, sigma, (12, 64, 64))
    k, conf = strobe_period(frames, block=1)
    assert k == 2
    assert conf == pytest.approx(2 / 3, abs=0.03)
    k2, conf2 = strobe_period(frames * scale, block=1)
    assert k2 == k
    assert conf2 == pytest.approx(conf, rel=1e-9)
    assert strobe_period(np.array([p] * 8) * scale, max_period=4) == (1, 1.0)


def test_block_may_be_as_large_as_the_frame():
    """32 x 16 px frames, block 16: two blocks (top, bottom) alternating in sign."""
    half = np.ones((16, 16))
    p = np.concatenate([half, -half])
    frames = np.array([p * (-1) ** c for c in range(12)])
    assert strobe_period(frames, block=16) == (2, 1.0)
    coarse = strobe_frames(frames, block=16)
    np.testing.assert_array_equal(coarse[:, :, 0], [[1, -1], [-1, 1]] * 6)
    msg = "block=17 is not allowed: at most the frame size 16 px"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        strobe_period(frames, block=17)
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        strobe_frames(frames, block=17)


def test_block_is_checked_against_the_short_side():
    frames = _cyclic(2, 8, shape=(8, 20))
    msg = "block=10 is not allowed: at most the frame size 8 px"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        strobe_period(frames, max_period=3, block=10)


def test_min_contrast_domain_is_zero_inclusive_to_one_exclusive():
    p = _checker(32, 1.0)
    frames = np.array([p * (-1) ** c for c in range(12)])
    assert strobe_period(frames, min_contrast=0.0) == (2, 1.0)
    assert strobe_period(frames, min_contrast=0.99) == (2, 1.0)
    for bad in (1.0, 1.5, -0.1):
        msg = f"min_contrast={bad!r} is not allowed: a number in [0, 1)"
        with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
            strobe_period(frames, min_contrast=bad)


def test_constant_frames_at_any_grey_level_have_no_contrast():
    """Regression (found by issue 11's mutation work): at a grey level of 0.1 the rounding of
    the frame means left a coarse-grained variance of about 1e-33, so the no-contrast check
    (variance exactly 0) passed and a constant stack was reported as period 1."""
    with pytest.raises(InputError, match="no contrast"):
        strobe_period(np.full((8, 10, 10), 0.1), max_period=4)


def test_cycle_average_over_all_frames():
    f = np.arange(5 * 2 * 3, dtype=float).reshape(5, 2, 3)
    avg = cycle_average(f, 5)
    assert avg.shape == (1, 2, 3)
    np.testing.assert_allclose(avg[0], (f[0] + f[1] + f[2] + f[3] + f[4]) / 5)
    msg = "k=6 is not allowed: at most the number of frames (5)"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        cycle_average(f, 6)


def test_strobe_defaults_take_every_frame():
    frames = _cyclic(3, 9, shape=(4, 4))
    assert strobe_indices(9) == list(range(9))
    np.testing.assert_array_equal(strobe_frames(frames), frames)
    np.testing.assert_array_equal(strobe_frames(frames, 3, max_cycles=1), frames[:1])


def test_phase_index_message_names_the_allowed_range():
    msg = "phase_index=6 is not allowed: 0 .. 5 (frames per cycle - 1)"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        strobe_indices(60, 6, 6)
    msg = "phase_index=17 is not allowed: 0 .. 16 (frames per cycle - 1)"
    with pytest.raises(InputError, match=f"^{re.escape(msg)}$"):
        strobe_indices(200, timing=Timing.resolve(fps=1000.0, f=60.0), phase_index=17)


def test_non_integer_frames_per_cycle_takes_the_nearest_frame():
    """1000 fps at 60 Hz: frame c 50/3 + 5 of cycle c, rounded (fractions 0, 2/3, 1/3)."""
    timing = Timing.resolve(fps=1000.0, f=60.0)
    expected = [round(c * 50 / 3 + 5) for c in range(12)]  # c = 12 would be frame 205
    assert expected[:3] == [5, 22, 38]
    assert strobe_indices(200, timing=timing, phase_index=5) == expected
    assert strobe_indices(200, 1000 / 60, 5) == expected


def test_integer_frames_per_cycle_with_a_phase_offset():
    """4 frames per cycle, frame 0 at phase 0.5: phase 0 falls on frames 2, 6, 10, ..."""
    timing = Timing.resolve(frames_per_cycle=4, phase_offset=0.5)
    assert strobe_indices(20, timing=timing) == [2, 6, 10, 14, 18]
    assert strobe_indices(20, timing=timing, phase=0.25) == [3, 7, 11, 15, 19]
    frames = np.arange(20.0)[:, None, None] * np.ones((1, 2, 2))
    got = strobe_frames(frames, timing=timing, phase=0.25)
    np.testing.assert_array_equal(got[:, 0, 0], [3, 7, 11, 15, 19])


@pytest.mark.parametrize("level", [0.0, 0.1, 1.0 / 3.0, 0.7, 1e-7, 255.0, 4095.0, -0.3])
@pytest.mark.parametrize("shape", [(5, 8, 8), (9, 12, 7)])
def test_constant_stack_has_no_contrast_at_every_level_and_shape(level, shape):
    """The class of the regression above: a constant stack is refused whatever its grey level
    and size (the check must not depend on how the level rounds)."""
    with pytest.raises(InputError, match="no contrast"):
        strobe_period(np.full(shape, level), max_period=shape[0] - 1)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"harmonics": None}, "harmonics"),
        ({"harmonics": "x"}, "harmonics"),
        ({"harmonics": float("nan")}, "harmonics"),
        ({"harmonics": 2.5}, "harmonics"),
        ({"min_cycles": float("nan")}, "min_cycles"),
        ({"min_cycles": -1.0}, "min_cycles"),
        ({"min_cycles": 0}, "min_cycles"),
        ({"min_cycles": "3"}, "min_cycles"),
    ],
)
def test_fit_drive_bad_options_are_one_input_error_line(kwargs, name):
    """Found by issue 11's contract tests: these raised TypeError/ValueError or were accepted."""
    from wetgranular.experiment.accel import fit_drive

    t = np.arange(1000) / 1000.0
    a = 9.81 * 12.0 * np.sin(2 * np.pi * 60.0 * t)
    with pytest.raises(InputError) as exc:
        fit_drive(t, a, 60.0, **kwargs)
    msg = str(exc.value)
    assert msg.startswith(f"{name}=")
    assert "\n" not in msg
