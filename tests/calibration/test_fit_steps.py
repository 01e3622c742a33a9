"""The four steps of the calibration fit, each on a function whose answer is known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wetgranular.calibration.fit import brent, scan, smooth, uncertainty


def test_scan_is_even_in_t_and_includes_both_bounds():
    calls = []

    def sse(t):
        calls.append(t)
        return 3.0 * t

    t, s = scan(sse, -1.0, 2.0, 7)
    assert t.tolist() == pytest.approx([-1.0, -0.5, 0.0, 0.5, 1.0, 1.5, 2.0], abs=1e-15)
    assert s.tolist() == pytest.approx([3.0 * x for x in t], abs=1e-15)
    assert calls == pytest.approx(t.tolist(), abs=0)


def test_brent_refines_to_tol_inside_the_neighbouring_intervals():
    t0 = 0.3127

    def sse(t):
        return (t - t0) ** 2 + 1.0

    ts, ss = scan(sse, -2.0, 2.0, 9)
    for tol in (1e-3, 1e-6):
        assert abs(brent(sse, ts, ss, tol) - t0) < tol


def test_brent_searches_only_next_to_the_best_scan_point():
    # two basins; the scan puts the best point in the right one, Brent must stay there
    def sse(t):
        return min((t + 1.5) ** 2 + 0.5, 2.0 * (t - 1.2) ** 2)

    ts, ss = scan(sse, -2.0, 2.0, 9)
    assert abs(brent(sse, ts, ss, 1e-7) - 1.2) < 1e-6


def test_brent_keeps_the_scan_point_when_brent_is_worse():
    # a needle at the scan point t = 0.5: Brent cannot find it, the scan point wins
    def sse(t):
        return 0.0 if t == 0.5 else 1.0 + (t - 0.2) ** 2

    ts, ss = scan(sse, 0.0, 1.0, 3)
    assert brent(sse, ts, ss, 1e-6) == 0.5


def _parabola(t0, *, c=100.0, base=1.0):
    return lambda t: c * (t - t0) ** 2 + base


def test_smooth_moves_to_the_vertex_of_the_stencil_parabola():
    n_points = 4
    sse = _parabola(0.013)
    t_fit, ts, stencil = smooth(
        sse, lambda t: np.full(n_points, t), 0.0, 0.02, -1.0, 1.0, n_points
    )
    assert t_fit == pytest.approx(0.013, abs=1e-12)
    assert ts.tolist() == pytest.approx([-0.04, -0.02, 0.0, 0.02, 0.04], abs=1e-15)
    assert stencil.shape == (5, n_points)
    assert stencil[:, 0].tolist() == pytest.approx(ts.tolist(), abs=0)


def test_smooth_keeps_brent_when_the_vertex_is_outside_the_stencil():
    # vertex at 0.05 > 2 diff_step = 0.04 (just outside); at 0.035 (inside) it moves
    edges = lambda t: np.zeros(3)  # noqa: E731
    assert smooth(_parabola(0.05), edges, 0.0, 0.02, -1.0, 1.0, 3)[0] == 0.0
    assert smooth(_parabola(0.035), edges, 0.0, 0.02, -1.0, 1.0, 3)[0] == pytest.approx(0.035)


def test_smooth_keeps_brent_for_a_downward_parabola():
    sse = lambda t: 5.0 - 100.0 * (t - 0.01) ** 2  # noqa: E731
    assert smooth(sse, lambda t: np.zeros(2), 0.0, 0.02, -1.0, 1.0, 2)[0] == 0.0


def test_smooth_keeps_brent_when_an_edge_appears_on_the_stencil():
    def edges(t):
        return np.array([1.0, np.nan if t > 0.03 else 2.0])

    assert smooth(_parabola(0.01), edges, 0.0, 0.02, -1.0, 1.0, 2)[0] == 0.0


def test_smooth_accepts_a_worse_vertex_only_within_the_residual_variance():
    # S rough: a dip of depth d at t_best. The vertex of the parabola is at 0.01 where
    # S = 1 + 100 * 0 = base; S(t_best) = base + 100 * 0.01^2 - d.  Accepted iff
    # S(vertex) <= S(t_best) * (1 + 1 / (N - 1)).
    n = 3  # 1 / (N - 1) = 0.5

    def rough(depth):
        smooth_part = _parabola(0.01, base=1.0)
        return lambda t: smooth_part(t) - (depth if t == 0.0 else 0.0)

    # S(t_best) = 1.01 - 0.3 = 0.71; limit 1.065 >= S(vertex) ~ 1.0 + parabola fit error
    assert smooth(rough(0.3), lambda t: np.zeros(n), 0.0, 0.02, -1.0, 1.0, n)[0] != 0.0
    # S(t_best) = 1.01 - 0.4 = 0.61; limit 0.915 < S(vertex) ~ 1.0
    assert smooth(rough(0.4), lambda t: np.zeros(n), 0.0, 0.02, -1.0, 1.0, n)[0] == 0.0


def test_smooth_clips_the_stencil_to_the_bounds():
    t_fit, ts, _ = smooth(_parabola(-0.5), lambda t: np.zeros(2), -0.49, 0.02, -0.5, 1.0, 2)
    assert ts.min() == -0.5
    assert ts.size == 4
    assert t_fit >= -0.5


# --------------------------------------------------------------------------- uncertainty
TS = np.array([-0.04, -0.02, 0.0, 0.02, 0.04])


def _linear(slopes, offsets):
    return TS[:, None] * np.asarray(slopes)[None, :] + np.asarray(offsets)[None, :]


def test_uncertainty_equals_the_linearised_formula():
    slopes = np.array([2.0, -1.0, 0.5, 3.0])
    sigma = np.array([0.1, 0.2, 0.1, 0.4])
    stencil = _linear(slopes, [10.0, 11.0, 12.0, 13.0])
    e0 = stencil[2]
    gamma = e0 - np.array([0.05, -0.1, 0.02, 0.3])
    r = (e0 - gamma) / sigma
    jac = slopes / sigma
    expected = math.sqrt(np.sum(r**2) / (4 - 1) / np.sum(jac**2))
    s_t, use = uncertainty(TS, stencil, e0, gamma, sigma)
    assert s_t == pytest.approx(expected, rel=1e-12)
    assert use.all()
    s_abs, _ = uncertainty(TS, stencil, e0, gamma, sigma, absolute_sigma=True)
    assert s_abs == pytest.approx(1.0 / math.sqrt(np.sum(jac**2)), rel=1e-12)


def test_uncertainty_scales_with_the_residuals_and_inversely_with_the_slope():
    stencil = _linear([2.0, 2.0, 2.0], [5.0, 5.0, 5.0])
    e0 = stencil[2]
    base, _ = uncertainty(TS, stencil, e0, e0 + [0.1, -0.1, 0.1], np.ones(3))
    twice_r, _ = uncertainty(TS, stencil, e0, e0 + [0.2, -0.2, 0.2], np.ones(3))
    steeper, _ = uncertainty(TS, 2 * stencil, 2 * e0, 2 * e0 + [0.1, -0.1, 0.1], np.ones(3))
    assert twice_r == pytest.approx(2 * base, rel=1e-12)
    assert steeper == pytest.approx(base / 2, rel=1e-12)


def test_uncertainty_slope_is_robust_to_one_jump_on_the_stencil():
    stencil = _linear([1.0, 1.0], [5.0, 6.0])
    clean, _ = uncertainty(TS, stencil, stencil[2], stencil[2] + [0.1, -0.1], np.ones(2))
    jumped = stencil.copy()
    jumped[4, 0] += 3.0  # an edge flickers to another run at one stencil point
    rough, _ = uncertainty(TS, jumped, stencil[2], stencil[2] + [0.1, -0.1], np.ones(2))
    # Theil-Sen: 6 of the 10 pairwise slopes are untouched, the median stays 1
    assert rough == pytest.approx(clean, rel=1e-12)


def test_uncertainty_leaves_out_points_without_an_edge():
    stencil = _linear([1.0, 2.0, 4.0], [5.0, 6.0, 7.0])
    stencil[1, 2] = np.nan
    e0 = stencil[2].copy()
    e0[1] = np.nan
    s_t, use = uncertainty(TS, stencil, e0, np.array([5.1, 6.0, 7.2]), np.ones(3))
    assert use.tolist() == [True, False, False]
    assert s_t == math.inf  # one usable point: no residual variance


def test_uncertainty_is_infinite_without_sensitivity():
    flat = np.full((5, 3), 4.0)
    s_t, use = uncertainty(TS, flat, flat[2], np.array([4.1, 3.9, 4.0]), np.ones(3))
    assert s_t == math.inf
    assert use.all()


def test_a_point_without_model_edge_counts_ten_sigmas_by_default():
    """docs/calibration.md: a NaN model edge counts as w_i = nan_penalty, default 10 (also
    where the parameter value itself is invalid: every edge NaN, no model run)."""
    import wetgranular as wg
    from wetgranular.calibration import ObservedEdges
    from wetgranular.calibration.fit import Objective

    obs = ObservedEdges.from_arrays([60.0, 70.0], [9.8, 11.0], 2, "lower", sigma=[0.05, 0.2])
    objective = Objective(wg.preset("A"), "bridge_volume", obs)
    t_invalid = math.log(1.0)  # 1 m^3: above the allowed 1e-3 m^3
    assert objective.weighted(t_invalid).tolist() == [10.0, 10.0]
    assert objective.sse(t_invalid) == 200.0
    custom = Objective(wg.preset("A"), "bridge_volume", obs, nan_penalty=3.0)
    assert custom.sse(t_invalid) == 18.0


@pytest.mark.parametrize("t0", [0.1, 0.9])
def test_brent_at_either_end_of_the_scan_searches_its_one_interval(t0):
    """Best scan point at an end of the scan: Brent searches the one interval next to it."""

    def sse(t):
        return (t - t0) ** 2

    ts, ss = scan(sse, 0.0, 1.0, 5)
    assert int(np.argmin(ss)) in (0, ts.size - 1)
    assert abs(brent(sse, ts, ss, 1e-8) - t0) < 1e-7


@pytest.mark.parametrize("c", [0.5, 100.0])
def test_smooth_vertex_away_from_zero_and_for_a_flat_parabola(c):
    """The vertex is found at t_best != 0 and for a parabola of small curvature (c = 0.5)."""
    t_fit, ts, _ = smooth(_parabola(2.33, c=c), lambda t: np.zeros(3), 2.3, 0.02, 0.0, 5.0, 3)
    assert ts.tolist() == pytest.approx([2.26, 2.28, 2.3, 2.32, 2.34], rel=1e-14, abs=0)
    assert t_fit == pytest.approx(2.33, rel=1e-9, abs=0)


def test_smooth_fits_the_three_point_stencil_at_a_bound():
    """t_best at the lower bound: the stencil is t, t + d, t + 2 d, still fitted."""
    t_fit, ts, _ = smooth(_parabola(-0.49), lambda t: np.zeros(2), -0.5, 0.02, -0.5, 1.0, 2)
    assert ts.tolist() == pytest.approx([-0.5, -0.48, -0.46], abs=1e-15)
    assert t_fit == pytest.approx(-0.49, abs=1e-12)


def test_smooth_with_one_point_accepts_up_to_twice_s_best():
    """N = 1: the allowance S(t_best) / max(N - 1, 1) is S(t_best) itself."""

    def rough(t):
        return _parabola(0.01, base=1.0)(t) - (0.45 if t == 0.0 else 0.0)

    # S(t_best) = 1.01 - 0.45 = 0.56: 2 x 0.56 = 1.12 >= S(vertex) ~ 1.0 > 1.5 x 0.56
    assert smooth(rough, lambda t: np.zeros(1), 0.0, 0.02, -1.0, 1.0, 1)[0] != 0.0


def test_uncertainty_from_a_two_point_stencil_and_none_from_one_point():
    """Two stencil points give one slope per point (the linearised formula); a single point
    (degenerate bounds) gives no slope: infinite uncertainty."""
    ts = np.array([0.0, 0.02])
    slopes = np.array([2.0, -1.0, 0.5])
    stencil = ts[:, None] * slopes[None, :] + np.array([10.0, 11.0, 12.0])[None, :]
    e0 = stencil[0]
    gamma = e0 - np.array([0.05, -0.1, 0.02])
    expected = math.sqrt(np.sum((e0 - gamma) ** 2) / 2 / np.sum(slopes**2))
    s_t, use = uncertainty(ts, stencil, e0, gamma, np.ones(3))
    assert s_t == pytest.approx(expected, rel=1e-12)
    assert use.all()
    s_one, _ = uncertainty(ts[:1], stencil[:1], e0, gamma, np.ones(3))
    assert s_one == math.inf


def test_uncertainty_with_one_or_two_usable_points():
    """One usable point: only with absolute sigma (1 / |J|); two: s^2 = sum r^2 / 1."""
    stencil = _linear([2.0, 4.0, 1.0], [5.0, 6.0, 7.0])
    stencil[:, 2] = np.nan  # point 2 never has an edge
    e0 = stencil[2].copy()
    gamma = e0 - np.array([0.1, -0.2, 0.0])
    sigma = np.array([0.5, 1.0, 1.0])
    s_two, use = uncertainty(TS, stencil, e0, gamma, sigma)
    assert use.tolist() == [True, True, False]
    jac = np.array([2.0 / 0.5, 4.0 / 1.0])
    r = np.array([0.1 / 0.5, -0.2 / 1.0])
    assert s_two == pytest.approx(math.sqrt(np.sum(r**2) / 1 / np.sum(jac**2)), rel=1e-12)
    one = stencil.copy()
    one[:, 1] = np.nan
    s_one, _ = uncertainty(TS, one, one[2], gamma, sigma)
    assert s_one == math.inf
    s_abs, _ = uncertainty(TS, one, one[2], gamma, sigma, absolute_sigma=True)
    assert s_abs == pytest.approx(0.5 / 2.0, rel=1e-12)
