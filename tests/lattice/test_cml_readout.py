"""The lab's tools read lattice movies of both routes (docs/lattice.md, "Read by the lab's tools").

Synthetic lattice movies with a planted period give that period back through
``strobe_period``; a planted period-2 movie gives per-cycle mobility maps that swap every
cycle; runs of both routes go through the adapter, also from their field files.
"""

from __future__ import annotations

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.lattice.readout import (
    LatticeMovie,
    movie_from_fields,
    movie_from_run,
    read_back,
    render,
    swap_correlations,
)

P = wg.preset("A")
N = 24
A = 2 * P.container_radius / N


def _disc(n: int) -> np.ndarray:
    c = np.arange(n) + 0.5 - n / 2
    return np.hypot(c[None, :], c[:, None]) < n / 2


def _domains(n: int, k: int) -> np.ndarray:
    """Phase label per column: k sectors (k >= 3) or two stripes (k = 2)."""
    y, x = np.mgrid[0:n, 0:n] - n / 2 + 0.5
    if k == 2:
        return (np.sin(2 * np.pi * x / (n / 2)) > 0).astype(int)
    return np.floor(np.mod(np.arctan2(y, x), 2 * np.pi) / (2 * np.pi) * k).astype(int) % k


def synthetic_movie(k: int, cycles: int = 14, fpc: int = 10, phase_cycles: int = 6):
    """Period-k lattice movie: a column of phase p flies (parabola) in cycles c = p mod k."""
    lab = _domains(N, k)
    inside = _disc(N)
    hmax = 3e-3
    strobe = np.empty((cycles, N, N))
    for c in range(cycles):
        # at the strobe instant the column's height depends on its phase (k distinct levels)
        strobe[c] = hmax * ((c + lab) % k) / max(k - 1, 1)
    t = np.arange(phase_cycles * fpc) / fpc
    s = t - np.floor(t)
    phase = np.empty((t.size, N, N))
    for i, (tt, ss) in enumerate(zip(t, s, strict=True)):
        flying = (np.floor(tt).astype(int) + lab) % k == 0
        phase[i] = np.where(flying, 4 * hmax * ss * (1 - ss), 0.0)
    strobe[:, ~inside] = np.nan
    phase[:, ~inside] = np.nan
    return LatticeMovie(strobe, phase, fpc, A, P.bead_diameter, P.L, 50.0, "synthetic")


@pytest.mark.parametrize("k", [2, 3, 4])
def test_strobe_recovers_the_planted_period(k):
    res = read_back(synthetic_movie(k))
    assert res["strobe_k"] == k
    assert res["strobe_confidence"] > 0.5


def test_mobility_regions_swap_every_cycle_at_period_two():
    res = read_back(synthetic_movie(2))
    assert res["mobility_maps"].shape[0] == 6
    assert res["mobility_r1"] < -0.8
    assert res["mobility_rk"] > 0.8


def test_period_three_mobility_returns_after_three_cycles():
    res = read_back(synthetic_movie(3))
    assert res["mobility_r1"] < 0
    assert res["mobility_rk"] > 0.8


def test_swap_correlations_of_alternating_maps():
    base = np.random.default_rng(0).standard_normal((5, 5))
    maps = np.array([base * (-1) ** c for c in range(6)])
    r1, r2 = swap_correlations(maps, 2)
    assert r1 == pytest.approx(-1.0)
    assert r2 == pytest.approx(1.0)


def test_render_still_column_is_identical_and_moved_column_is_not():
    h = np.zeros((2, 4, 4))
    h[1, :2] = 5 * P.bead_diameter  # the top half moved by five bead diameters
    img = render(h, scale=P.L, bead_diameter=P.bead_diameter, spacing=A, px=6, noise=0.0)
    assert np.array_equal(img[0, 12:], img[1, 12:])
    a, b = img[0, :12].ravel(), img[1, :12].ravel()
    a, b = a - a.mean(), b - b.mean()
    assert abs(np.dot(a, b) / np.sqrt(np.dot(a, a) * np.dot(b, b))) < 0.5


def test_render_bad_input():
    with pytest.raises(InputError, match="heights"):
        render(np.zeros((4, 4)), scale=1.0, bead_diameter=1.0, spacing=1.0)
    with pytest.raises(InputError, match="px"):
        render(np.zeros((1, 4, 4)), scale=1.0, bead_diameter=1.0, spacing=1.0, px=0)


def test_cml_run_and_its_field_file_read_back_with_period_two(tmp_path):
    from wetgranular.lattice.cml import run_cml
    from wetgranular.lattice.cml_study import write_cml_fields

    run = run_cml(P, 50.0, 17.3, size=16, coupling=0.0, cycles=14, init="kink")
    mv = movie_from_run(run)
    assert read_back(mv)["strobe_k"] == 2
    path = write_cml_fields(run, tmp_path / "fields.nc")
    mf = movie_from_fields(path)
    assert mf.route == "cml"
    assert mf.frames_per_cycle == run.frames_per_cycle
    np.testing.assert_allclose(mf.strobe, mv.strobe, rtol=1e-6, equal_nan=True)
    res = read_back(mf)
    assert res["strobe_k"] == 2
    assert res["mobility_r1"] < 0 < res["mobility_rk"]


def test_lattice_route_run_and_field_file_read_back(tmp_path):
    from wetgranular.lattice import LatticeParams, run_lattice
    from wetgranular.lattice.analysis import analyse
    from wetgranular.lattice.output import write_outputs

    lp = LatticeParams(size=8, shear_stiffness=0.0, shear_damping=0.0, mobility_share=0.0)
    run = run_lattice(P, 50.0, 17.3, lp, cycles=14, init="kink", k=2)
    mv = movie_from_run(run)
    assert mv.route == "lattice"
    assert read_back(mv, px=6)["strobe_k"] == 2
    paths = write_outputs(run, analyse(run, 2), tmp_path / "o")
    mf = movie_from_fields(paths["fields"])
    assert mf.frames_per_cycle == lp.frames_per_cycle
    assert read_back(mf, px=6)["strobe_k"] == 2


def test_fields_file_errors(tmp_path):
    with pytest.raises(InputError, match="fields"):
        movie_from_fields(tmp_path / "none.nc")
    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    with pytest.raises(InputError, match="fields"):
        movie_from_fields(bad)
