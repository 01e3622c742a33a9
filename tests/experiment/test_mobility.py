import numpy as np
import pytest
import tifffile
from hypothesis import given, settings
from hypothesis import strategies as st

from wetgranular.base.errors import InputError
from wetgranular.experiment import (
    mobility_map,
    mobility_map_numpy,
    mobility_map_reference,
    mobility_stack,
)


def test_definition_by_hand():
    a = np.arange(12.0).reshape(3, 4)
    b = np.full((3, 4), 2.0)
    c = mobility_map(a, b, 1)
    assert c.shape == (2, 3)
    assert c.dtype == np.float64
    # C[i,j] = sum_{p,q=0..1} a[i+p, j+q] * 2
    assert c[0, 0] == 2 * (0 + 1 + 4 + 5)
    assert c[1, 2] == 2 * (6 + 7 + 10 + 11)
    np.testing.assert_array_equal(mobility_map(a, b, 0), a * b)
    assert mobility_map(a, b, 2).shape == (1, 2)


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.int16])
@pytest.mark.parametrize("d", [0, 1, 2, 5])
def test_fast_equals_slow_integer_exact(dtype, d, rng):
    hi = np.iinfo(dtype).max
    a = rng.integers(0, hi, size=(23, 31)).astype(dtype)
    b = rng.integers(0, hi, size=(23, 31)).astype(dtype)
    ref = mobility_map_reference(a, b, d)
    np.testing.assert_array_equal(mobility_map(a, b, d), ref)
    np.testing.assert_array_equal(mobility_map_numpy(a, b, d), ref)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("d", [1, 3, 6])
def test_fast_equals_slow_float(dtype, d, rng):
    a = rng.random((40, 27)).astype(dtype)
    b = rng.random((40, 27)).astype(dtype)
    for normalized in (False, True):
        ref = mobility_map_reference(a, b, d, normalized)
        np.testing.assert_allclose(mobility_map(a, b, d, normalized), ref, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(
            mobility_map_numpy(a, b, d, normalized), ref, rtol=1e-8, atol=1e-8
        )


def test_tall_frames_cross_strips(rng):
    # taller than one strip of the kernel (64 rows): the strip restarts must not matter
    a = rng.integers(0, 255, size=(300, 20)).astype(np.uint8)
    b = rng.integers(0, 255, size=(300, 20)).astype(np.uint8)
    np.testing.assert_array_equal(mobility_map(a, b, 4), mobility_map_reference(a, b, 4))
    np.testing.assert_allclose(
        mobility_map(a, b, 4, True), mobility_map_reference(a, b, 4, True), atol=1e-12
    )


@st.composite
def _shape_and_distance(draw):
    """(m, n, d) with d < min(m, n): every example is a valid input (no early return)."""
    m = draw(st.integers(1, 12))
    n = draw(st.integers(1, 12))
    return m, n, draw(st.integers(0, min(m, n) - 1))


@settings(max_examples=150, deadline=None)
@given(shape=_shape_and_distance(), seed=st.integers(0, 2**31 - 1))
def test_property_fast_equals_definition(shape, seed):
    m, n, d = shape
    r = np.random.default_rng(seed)
    a = r.integers(0, 256, size=(m, n)).astype(np.uint8)
    b = r.integers(0, 256, size=(m, n)).astype(np.uint8)
    np.testing.assert_array_equal(mobility_map(a, b, d), mobility_map_reference(a, b, d))


def test_normalized_properties(rng):
    a = rng.random((30, 30))
    c = mobility_map(a, a, 3, normalized=True)
    np.testing.assert_allclose(c, 1.0, atol=1e-9)
    c = mobility_map(a, -a, 3, normalized=True)
    np.testing.assert_allclose(c, -1.0, atol=1e-9)
    flat = np.ones((30, 30))
    assert np.all(mobility_map(flat, a, 3, normalized=True) == 0.0)
    c = mobility_map(a, rng.random((30, 30)), 3, normalized=True)
    assert np.all(np.abs(c) <= 1.0)
    assert abs(c.mean()) < 0.1


def test_mixed_dtypes_and_noncontiguous(rng):
    a = rng.integers(0, 255, size=(20, 40)).astype(np.uint8)
    b = rng.random((20, 40)).astype(np.float32)
    ref = mobility_map_reference(a, b.astype(np.float64), 2)
    np.testing.assert_allclose(mobility_map(a, b, 2), ref, rtol=1e-6)
    at = a.astype(np.float64).T  # non-contiguous view
    np.testing.assert_allclose(mobility_map(at, at, 2), mobility_map_reference(at, at, 2))


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((np.zeros((5, 5)), np.zeros((5, 6)), 1), "mixed shape"),
        ((np.zeros((5, 5)), np.zeros((5, 5)), 5), "bead_px=5 is not allowed: smaller than"),
        ((np.zeros((5, 5)), np.zeros((5, 5)), 2.5), "bead_px=2.5"),
        ((np.zeros((5, 5)), np.zeros((5, 5)), -1), "bead_px=-1"),
        ((np.zeros((2, 5, 5)), np.zeros((2, 5, 5)), 1), "2-D"),
        ((np.zeros((5, 5), dtype=complex), np.zeros((5, 5)), 1), "dtype"),
    ],
)
def test_bad_input(args, match):
    with pytest.raises(InputError, match=match):
        mobility_map(*args)


def test_normalized_needs_window():
    with pytest.raises(InputError, match="no variance"):
        mobility_map(np.zeros((5, 5)), np.zeros((5, 5)), 0, normalized=True)


def _manual_pairs(frames, d, dt=1, normalized=False):
    return [
        mobility_map(frames[t], frames[t + dt], d, normalized) for t in range(frames.shape[0] - dt)
    ]


@pytest.mark.parametrize("block", [2, 7, 64])
@pytest.mark.parametrize("workers", [1, 2])
def test_stack_mean_equals_manual(stack2, block, workers):
    fr = stack2.frames[:23]
    manual = np.mean(_manual_pairs(fr, 4), axis=0)
    got = mobility_stack(fr, 4, block=block, workers=workers)
    np.testing.assert_allclose(got, manual, rtol=1e-12)


def test_stack_per_cycle_dt_and_range(stack2):
    fr = stack2.frames
    got = mobility_stack(
        fr, 3, dt=2, frames_per_cycle=10, per_cycle=True, start=5, stop=47, block=9, workers=2
    )
    pairs = [(t, mobility_map(fr[t], fr[t + 2], 3)) for t in range(5, 45)]
    assert got.shape == (4, 61, 61)
    for c in range(4):
        want = np.mean([m for t, m in pairs if (t - 5) // 10 == c], axis=0)
        np.testing.assert_allclose(got[c], want, rtol=1e-12)


def test_stack_from_tiff_equals_array(stack2, tmp_path):
    p = tmp_path / "s.tif"
    tifffile.imwrite(p, stack2.frames[:30])
    a = mobility_stack(p, 4, normalized=True, block=8)
    b = mobility_stack(stack2.frames[:30], 4, normalized=True)
    np.testing.assert_allclose(a, b, rtol=1e-12)


def test_stack_progress_and_out(stack2):
    calls = []
    out = np.empty((60, 60))
    res = mobility_stack(
        stack2.frames[:20],
        4,
        out=out,
        block=5,
        progress=lambda done, total: calls.append((done, total)),
    )
    assert res is out
    assert calls[-1] == (19, 19)


def test_stack_bad_input(stack2):
    fr = stack2.frames[:10]
    with pytest.raises(InputError, match="frames_per_cycle"):
        mobility_stack(fr, 4, per_cycle=True)
    with pytest.raises(InputError, match="dt=0"):
        mobility_stack(fr, 4, dt=0)
    with pytest.raises(InputError, match="not enough"):
        mobility_stack(fr, 4, dt=10)
    with pytest.raises(InputError, match="bead_px=64"):
        mobility_stack(fr, 64)
    with pytest.raises(InputError, match="start:stop"):
        mobility_stack(fr, 4, start=5, stop=50)


def _accuracy(maps, stack, c):
    mask, inner = stack.map_mask(c)
    m = maps[c]
    thr = 0.5 * (m[mask].mean() + m[~mask].mean())
    hit = (m < thr) == mask
    return m, mask, hit.mean(), hit[inner].mean()


def test_recovers_planted_mobile_regions_period2(stack2):
    d = stack2.bead_px
    maps = mobility_stack(stack2.frames, d, frames_per_cycle=10, per_cycle=True, normalized=True)
    for c in range(maps.shape[0]):
        m, mask, acc, acc_inner = _accuracy(maps, stack2, c)
        assert m[mask].mean() < 0.4 < m[~mask].mean()
        assert acc > 0.75
        assert acc_inner > 0.95
    # the black and white regions swap every cycle
    z = maps - maps.mean(axis=(1, 2), keepdims=True)
    assert np.corrcoef(z[0].ravel(), z[1].ravel())[0, 1] < -0.5
    assert np.corrcoef(z[0].ravel(), z[2].ravel())[0, 1] > 0.5
    # raw C: the mobile (brighter, fluidised) regions are brighter
    raw = mobility_stack(stack2.frames[:10], d)
    mask, inner = stack2.map_mask(0)
    assert raw[mask & inner].mean() > raw[~mask & inner].mean()


def test_recovers_rotating_regions_period3(stack3):
    d = stack3.bead_px
    maps = mobility_stack(stack3.frames, d, frames_per_cycle=6, per_cycle=True, normalized=True)
    for c in range(6):
        _, _, acc, acc_inner = _accuracy(maps, stack3, c)
        assert acc > 0.85
        assert acc_inner > 0.95
