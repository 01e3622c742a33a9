import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from wetgranular.base.errors import InputError
from wetgranular.experiment import (
    cycle_average,
    lag_differences,
    strobe_frames,
    strobe_period,
    synthetic_stack,
)


@pytest.mark.parametrize("period", [1, 2, 3, 4])
@pytest.mark.parametrize("dtype", ["uint8", "float32"])
def test_recovers_planted_period(period, dtype):
    s = synthetic_stack(
        (64, 64), period=period, cycles=14, frames_per_cycle=4, dtype=dtype, rng=10 + period
    )
    for phase in (0, 3):
        k, conf = strobe_period(s.strobe(phase))
        assert k == period
        assert conf > 0.5


def _cgle_like(k, cycles, rng, noise=0.2, drift=0.0, n=80):
    """Height field at a fixed phase: Re(A exp(2 pi i c / k)) with phase domains (issue 6)."""
    y, x = np.mgrid[0:n, 0:n] / n
    theta = np.arctan2(y - 0.5, x - 0.5)
    r = np.hypot(y - 0.5, x - 0.5)
    out = []
    for c in range(cycles):
        if k == 2:
            phase = np.pi * (np.sin(2 * np.pi * 3 * (x + drift * c)) > 0)
        else:
            phase = (
                2
                * np.pi
                / k
                * np.floor(k * ((theta + 8 * r + drift * c) % (2 * np.pi)) / (2 * np.pi))
            )
        a = np.tanh(5 * np.abs(np.sin(k * (theta + 8 * r) / 2)) + 0.2)  # kinks: |A| dips
        h = a * np.cos(phase + 2 * np.pi * c / k)
        out.append(h + rng.normal(0, noise, size=h.shape))
    return np.array(out)


@pytest.mark.parametrize("k", [2, 3])
def test_phase_locked_height_fields(k, rng):
    frames = _cgle_like(k, 13, rng)
    kk, conf = strobe_period(frames)
    assert kk == k
    assert conf > 0.5
    # slow drift of the pattern (rotating spiral) keeps the period
    kk, conf = strobe_period(_cgle_like(k, 13, rng, drift=0.01))
    assert kk == k


def test_alternating_exact_and_identical():
    x = np.linspace(0, 6 * np.pi, 64)
    p = np.sin(x)[:, None] * np.cos(x)[None, :]
    assert strobe_period(np.array([p * (-1) ** c for c in range(12)])) == (2, 1.0)
    assert strobe_period(np.array([p] * 8), max_period=4) == (1, 1.0)
    # a constant stack has no contrast: no period can be measured (issue 10, class 7)
    with pytest.raises(InputError, match="no contrast"):
        strobe_period(np.zeros((8, 10, 10)), max_period=4)


def test_pure_noise_is_period_one_with_low_confidence(rng):
    k, conf = strobe_period(rng.normal(size=(20, 64, 64)))
    assert k == 1
    assert conf < 0.2


def test_static_pattern_with_noise(rng):
    p = np.sin(np.linspace(0, 8 * np.pi, 96))[:, None] * np.ones(96)
    frames = p + rng.normal(0, 0.3, size=(12, 96, 96))
    k, conf = strobe_period(frames)
    assert k == 1
    assert conf > 0.8


def test_lag_differences_shape():
    s = synthetic_stack((48, 48), period=2, cycles=10, frames_per_cycle=1, rng=0)
    D = lag_differences(s.frames, 4)
    assert D.shape == (4,)
    assert D[1] < D[0]
    assert D[3] < D[2]


def test_cycle_average():
    f = np.arange(5 * 2 * 3, dtype=float).reshape(5, 2, 3)
    avg = cycle_average(f, 3)
    assert avg.shape == (3, 2, 3)
    np.testing.assert_allclose(avg[1], f[1:4].mean(axis=0))
    np.testing.assert_allclose(cycle_average(f, 1), f)
    # averaging the 3 phases of a period-3 domain pattern cancels the domains
    x = np.linspace(0, 1, 30)
    dom = np.floor(3 * x)[None, :] * np.ones((30, 1))
    frames = np.array([np.cos(2 * np.pi * (dom + c) / 3) for c in range(6)])
    np.testing.assert_allclose(cycle_average(frames, 3), 0.0, atol=1e-12)
    with pytest.raises(InputError, match="k=7"):
        cycle_average(f, 7)


def test_strobe_frames_selection(stack3):
    fr = strobe_frames(stack3.frames, 6, 2)
    np.testing.assert_array_equal(fr, stack3.frames[2::6])
    assert strobe_frames(stack3.frames, 6, 2, max_cycles=4).shape[0] == 4
    with pytest.raises(InputError, match="phase_index=6"):
        strobe_frames(stack3.frames, 6, 6)
    with pytest.raises(InputError, match="frames_per_cycle=0"):
        strobe_frames(stack3.frames, 0, 0)


@pytest.mark.parametrize(
    ("frames", "kw", "match"),
    [
        (np.zeros((5, 8, 8)), {"max_period": 6}, "too few"),
        (np.zeros((8, 8)), {}, "shape"),
        (np.zeros((8, 8, 8)), {"max_period": 0}, "max_period=0"),
        (np.zeros((8, 8, 8)), {"max_period": 2.5}, "max_period=2.5"),
        (np.zeros((8, 8, 8)), {"max_period": 3, "block": 9}, "block=9"),
        (np.zeros((8, 8, 8)), {"max_period": 3, "min_contrast": 2}, "min_contrast"),
    ],
)
def test_bad_input(frames, kw, match):
    with pytest.raises(InputError, match=match):
        strobe_period(frames, **kw)


def test_nan_frames():
    f = np.random.default_rng(0).normal(size=(8, 8, 8))
    f[3, 2, 2] = np.nan
    with pytest.raises(InputError, match="NaN"):
        strobe_period(f, 3)


def test_streamed_coarse_frames_give_the_same_answer(stack3):
    from wetgranular.experiment.strobe import auto_block

    full = strobe_frames(stack3.frames, 6, 1)
    blk = auto_block(full.shape[1:])
    coarse = strobe_frames(stack3.frames, 6, 1, block=blk)
    assert coarse.shape == (12, 64 // blk, 64 // blk)
    assert strobe_period(coarse, block=1) == strobe_period(full)
    with pytest.raises(InputError, match="block=100"):
        strobe_frames(stack3.frames, 6, 1, block=100)


@settings(max_examples=25, deadline=None)
@given(
    k=st.integers(1, 5),
    extra=st.integers(0, 4),
    seed=st.integers(0, 2**31 - 1),
    noise=st.floats(0.0, 0.2),
)
def test_property_planted_period_of_random_patterns(k, extra, seed, noise):
    """Any k random patterns repeated cyclically (plus weak noise) have period k."""
    r = np.random.default_rng(seed)
    pats = r.normal(size=(k, 40, 40))
    pats = np.array([ndimage.uniform_filter(p, 5) for p in pats])
    pats /= pats.std()
    n = 2 * 6 + extra
    frames = pats[np.arange(n) % k] + noise * r.normal(size=(n, 40, 40))
    got, conf = strobe_period(frames, 6)
    assert got == k
    assert 0.0 <= conf <= 1.0


# --------------------------------------------------------------------------- confidence value
# The confidence has a defined value for a given signal-to-noise ratio SNR = s^2 / sigma^2
# (pattern variance over noise variance per coarse-grained pixel).  With block = 1:
# period 2, frames P (-1)^c + noise: D(odd) = 4 s^2 + 2 sigma^2, D(even) = 2 sigma^2, so the
# gap is 1 - D(even) / D(odd) = 2 SNR / (2 SNR + 1); period 1, frames P + noise: the
# reproducible fraction 1 - D(1) / (2 var) = SNR / (SNR + 1).
def _checker(n, s):
    y, x = np.mgrid[0:n, 0:n]
    return s * np.where((x // 4 + y // 4) % 2, 1.0, -1.0)  # mean 0, variance s^2


@pytest.mark.parametrize("snr", [0.25, 1.0, 4.0])
def test_period_two_confidence_for_a_given_snr(snr, rng):
    sigma = 0.5
    p = _checker(128, sigma * np.sqrt(snr))
    frames = np.array([p * (-1) ** c for c in range(12)]) + rng.normal(0, sigma, (12, 128, 128))
    k, conf = strobe_period(frames, block=1)
    assert k == 2
    assert conf == pytest.approx(2 * snr / (2 * snr + 1), abs=0.02)


@pytest.mark.parametrize("snr", [0.5, 1.0, 3.0])
def test_period_one_confidence_is_the_reproducible_fraction(snr, rng):
    sigma = 0.5
    p = _checker(128, sigma * np.sqrt(snr))
    frames = p + rng.normal(0, sigma, (12, 128, 128))
    k, conf = strobe_period(frames, block=1)
    assert k == 1
    assert conf == pytest.approx(snr / (snr + 1), abs=0.02)


def test_coarse_graining_divides_the_noise_variance_by_the_block_area(rng):
    sigma, snr_pixel = 1.0, 0.1  # hopeless per pixel, SNR 1.6 after 4 x 4 block means
    p = _checker(192, sigma * np.sqrt(snr_pixel))  # constant on 4 x 4 blocks
    frames = np.array([p * (-1) ** c for c in range(12)]) + rng.normal(0, sigma, (12, 192, 192))
    k, conf = strobe_period(frames, block=4)
    snr = snr_pixel * 16
    assert k == 2
    assert conf == pytest.approx(2 * snr / (2 * snr + 1), abs=0.02)
    # the default block for 192 px frames is 192 // 48 = 4: the same answer
    assert strobe_period(frames) == (k, conf)


def test_min_contrast_decides_between_a_weak_period_and_period_one(rng):
    sigma = 0.5
    p = _checker(128, sigma * np.sqrt(0.1))  # gap 2 SNR / (2 SNR + 1) = 1/6
    frames = np.array([p * (-1) ** c for c in range(12)]) + rng.normal(0, sigma, (12, 128, 128))
    assert strobe_period(frames, block=1, min_contrast=0.1)[0] == 2
    k, conf = strobe_period(frames, block=1, min_contrast=0.3)
    assert k == 1
    assert conf < 0.1


def test_coarse_grain_is_the_block_mean():
    from wetgranular.experiment.strobe import coarse_grain

    f = np.arange(2 * 4 * 5, dtype=float).reshape(2, 4, 5)
    g = coarse_grain(f, 2)
    assert g.shape == (2, 2, 2)  # the fifth column does not fill a block
    assert g[0].tolist() == [[3.0, 5.0], [13.0, 15.0]]
    assert g[1].tolist() == (g[0] + 20.0).tolist()
    np.testing.assert_array_equal(coarse_grain(f, 1), f)


def test_lag_differences_defaults_and_mean_removal(rng):
    """Default: 6 lags and a block of min(M, N) // 48 pixels (at least 1); each frame's own
    mean is removed, so a brightness flicker from cycle to cycle changes nothing."""
    frames = rng.normal(size=(9, 96, 480))
    D = lag_differences(frames)
    assert D.shape == (6,)
    np.testing.assert_allclose(D, lag_differences(frames, 6, block=2), rtol=1e-13, atol=0)
    flicker = frames + rng.normal(size=9)[:, None, None] * 5.0
    np.testing.assert_allclose(lag_differences(flicker), D, rtol=1e-10, atol=0)
    small = frames[:, :40, :40]
    np.testing.assert_allclose(
        lag_differences(small), lag_differences(small, 6, block=1), rtol=1e-13, atol=0
    )


def test_frame_counts_and_a_frame_source(rng):
    """max_period + 1 frames are enough (max_period = 1 allowed); fewer are refused with
    the counts; a FrameSource is read whole (the same answer as its array)."""
    from wetgranular.experiment.images import ArraySource

    x = np.linspace(0, 6 * np.pi, 32)
    pattern = np.sin(x)[:, None] * np.cos(x)[None, :]
    frames = np.array([pattern * (-1) ** c for c in range(7)])
    assert strobe_period(frames, 6) == (2, 1.0)
    assert strobe_period(frames, 1)[0] == 1
    with pytest.raises(InputError) as info:
        strobe_period(frames[:6], 6)
    assert str(info.value) == (
        "6 stroboscopic frames are too few for max_period=6: at least 7 (better 12) are needed"
    )
    odd = frames.copy()
    odd[0] = rng.normal(size=pattern.shape)  # only the first frame breaks the period
    assert strobe_period(ArraySource(odd), 6) == strobe_period(odd, 6)
    assert strobe_period(ArraySource(odd), 6) != strobe_period(odd[1:], 5)


def test_period_one_confidence_ignores_the_grey_level(rng):
    """The confidence uses the frames' variance about their own mean: a grey offset of 100
    changes nothing (snr 1: confidence 1/2)."""
    sigma = 0.5
    p = _checker(128, sigma)
    frames = p + rng.normal(0, sigma, (12, 128, 128))
    k, conf = strobe_period(frames + 100.0, block=1)
    assert k == 1
    assert conf == pytest.approx(0.5, abs=0.02)


def test_longest_period_from_the_fewest_frames_and_narrow_frames(rng):
    """Seven frames suffice for period 6; frames 4 px high still allow period 4 (the lags
    are counted in frames, not pixels); the automatic block of 96 x 480 px frames is 2."""
    six = rng.normal(size=(6, 16, 16))
    assert strobe_period(six[np.arange(7) % 6], 6)[0] == 6
    four = rng.normal(size=(4, 4, 64))
    assert strobe_period(four[np.arange(12) % 4], 6)[0] == 4
    wide = rng.normal(size=(3, 96, 480))[np.arange(9) % 3] + rng.normal(0, 0.5, (9, 96, 480))
    assert strobe_period(wide) == strobe_period(wide, block=2)
    assert strobe_period(wide) != strobe_period(wide, block=10)


@pytest.mark.parametrize(
    ("shape", "kw", "ok"),
    [
        ((8, 8, 16), {"block": 8}, True),  # the frame size itself
        ((8, 8, 16), {"block": 9}, False),  # larger than the shorter side
        ((8, 8, 8), {"min_contrast": 0.0}, True),
        ((8, 8, 8), {"min_contrast": 1.0}, False),
        ((8, 8, 8), {"min_contrast": 1.5}, False),
    ],
)
def test_option_ranges(rng, shape, kw, ok):
    frames = rng.normal(size=shape)
    if ok:
        strobe_period(frames, 3, **kw)
    else:
        with pytest.raises(InputError, match=rf"^{next(iter(kw))}="):
            strobe_period(frames, 3, **kw)


def test_pattern_finer_than_the_block_is_period_one_not_an_error():
    """A pixel checkerboard flipping sign every cycle vanishes in 2 x 2 block means: the
    coarse-grained frames are identical (period 1, confidence 1), not "constant frames"."""
    board = np.indices((16, 16)).sum(axis=0) % 2 * 2.0 - 1.0
    frames = np.array([board * (-1) ** c for c in range(8)])
    assert strobe_period(frames, 3, block=2) == (1, 1.0)
    assert strobe_period(frames, 3, block=1) == (2, 1.0)


def test_period_one_confidence_is_one_minus_lag_one_over_twice_the_variance(rng):
    """A slowly drifting pattern (D grows with the lag, so period 1): confidence
    1 - D(1) / (2 var), var the frames' variance about their own means."""
    base, q = rng.normal(size=(2, 32, 32))
    frames = np.array([base + 0.1 * c * q for c in range(10)])
    k, conf = strobe_period(frames, 4, block=1)
    assert k == 1
    d1 = np.mean(
        [
            np.mean(((a - a.mean()) - (b - b.mean())) ** 2)
            for a, b in zip(frames[1:], frames[:-1], strict=True)
        ]
    )
    var = np.mean([np.mean((a - a.mean()) ** 2) for a in frames])
    assert conf == pytest.approx(1.0 - d1 / (2.0 * var), rel=1e-9)


def test_cycle_average_of_all_frames_and_index_defaults():
    from wetgranular.experiment.strobe import strobe_indices

    f = np.arange(5 * 2 * 2, dtype=float).reshape(5, 2, 2)
    whole = cycle_average(f, 5)
    assert whole.shape == (1, 2, 2)
    np.testing.assert_allclose(whole[0], f.mean(axis=0), rtol=1e-15, atol=0)
    with pytest.raises(
        InputError, match=r"^k=6 is not allowed: at most the number of frames \(5\)"
    ):
        cycle_average(f, 6)
    assert strobe_indices(4) == [0, 1, 2, 3]  # one frame per cycle, phase index 0
    assert strobe_indices(7, 3, 2) == [2, 5]
    with pytest.raises(InputError, match=r"^phase_index=3 is not allowed: 0 \.\. 2 "):
        strobe_indices(7, 3, 3)


def test_strobe_indices_for_a_fractional_number_of_frames_per_cycle():
    """2.6 frames per cycle: the frame nearest to 2.6 c + 1 (phase index 1) or to
    2.6 (c + 0.25) (phase 0.25) for every complete cycle c of 12 frames."""
    from wetgranular.experiment.strobe import strobe_indices

    assert strobe_indices(12, 2.6, 1) == [1, 4, 6, 9, 11]
    assert strobe_indices(12, 2.6, phase=0.25) == [1, 3, 6, 8, 11]
    assert strobe_indices(12, 3, 1) == [1, 4, 7, 10]


def test_strobe_frames_defaults_cycles_and_block(rng):
    f = rng.normal(size=(9, 8, 12))
    np.testing.assert_array_equal(strobe_frames(f), f)  # one frame per cycle, phase 0
    assert strobe_frames(f, max_cycles=1).shape == (1, 8, 12)
    whole = strobe_frames(f, block=8)  # the frame size itself
    assert whole.shape == (9, 1, 1)
    np.testing.assert_allclose(whole[:, 0, 0], f[:, :, :8].mean(axis=(1, 2)), rtol=1e-12)
    with pytest.raises(InputError, match=r"^block=9 is not allowed: at most the frame size 8 px"):
        strobe_frames(f, block=9)


def test_strobe_period_defaults_and_messages(rng):
    x = np.linspace(0, 6 * np.pi, 32)
    pattern = np.sin(x)[:, None] * np.cos(x)[None, :]
    assert strobe_period(np.array([pattern * (-1) ** c for c in range(7)])) == (2, 1.0)
    with pytest.raises(InputError, match=r"^block=9 is not allowed: at most the frame size 8 px"):
        strobe_period(rng.normal(size=(8, 8, 16)), 3, block=9)
    noise = rng.normal(size=(8, 96, 480))  # period 1: the confidence uses the variance
    assert strobe_period(noise, 3) == strobe_period(noise, 3, block=2)


def test_strobe_timing_without_any_is_an_error_naming_the_three_ways():
    """strobe_timing never falls back to one frame per cycle (issue 25: k = 1 from a stack
    without timing); the message names --fps with --f, --frames-per-cycle and a file."""
    from wetgranular.experiment.strobe import TIMING_WAYS, strobe_timing

    with pytest.raises(InputError) as e:
        strobe_timing("the stack 'rec.tif'")
    msg = str(e.value)
    assert "\n" not in msg
    assert msg.startswith("frames_per_cycle=None is not allowed: the stack 'rec.tif'")
    assert msg.endswith(TIMING_WAYS)
    for way in ("--fps R with --f F", "--frames-per-cycle N", "frame interval", ".cine"):
        assert way in msg
    # a recorded frame rate without --f stays the error of Timing.resolve
    with pytest.raises(InputError, match="recorded at 1000 frames/s"):
        strobe_timing(recorded_fps=1000.0)


@pytest.mark.parametrize(
    ("kw", "strobed"),
    [
        ({"frames_per_cycle": 1}, True),
        ({"fps": 60.0, "f": 60.0}, True),
        ({"recorded_fps": 120.0, "f": 120.0}, True),
        ({"frames_per_cycle": 5}, False),
        ({"fps": 1000.0, "f": 60.0}, False),
    ],
)
def test_strobe_timing_marks_one_frame_per_cycle_stroboscopic(kw, strobed):
    from wetgranular.experiment.strobe import strobe_timing

    assert strobe_timing(**kw).stroboscopic is strobed
