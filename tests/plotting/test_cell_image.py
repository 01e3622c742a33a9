"""``plotting.figure.cell_image``: the diagrams' cells drawn as 8-bit colours, same pixels.

The oracle is matplotlib itself given the float colours (the way the three diagram figures
drew them before): the PNG must be identical pixel for pixel and the PDF byte for byte.
"""

from __future__ import annotations

import numpy as np
import pytest

from wetgranular.plotting.figure import cell_image, new_figure, save_figure


def _draw(tmp_path, name, rgb, x, y, ours: bool):
    fig, ax = new_figure((2.0, 1.6), pyplot=False)
    if ours:
        im = cell_image(ax, rgb, x, y)
    else:
        dx = (x[1] - x[0]) / 2 if x.size > 1 else 0.5
        dy = (y[1] - y[0]) / 2 if y.size > 1 else 0.5
        im = ax.imshow(
            np.transpose(rgb, (1, 0, 2)),
            origin="lower",
            aspect="auto",
            interpolation="nearest",
            extent=(x[0] - dx, x[-1] + dx, y[0] - dy, y[-1] + dy),
        )
    ax.set_xlim(*im.get_extent()[:2])
    ax.set_ylim(*im.get_extent()[2:])
    return save_figure(fig, tmp_path / f"{name}.png")


@pytest.mark.parametrize(
    ("nx", "ny", "channels", "nan"),
    [(11, 61, 3, False), (7, 5, 4, False), (1, 1, 3, False), (6, 9, 3, True), (5, 4, 4, True)],
    ids=["diagram", "rgba", "one-cell", "nan-rgb", "nan-rgba"],
)
def test_cell_image_draws_what_matplotlib_draws_from_floats(
    tmp_path, monkeypatch, nx, ny, channels, nan
):
    import imageio.v3 as iio

    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")  # the PDFs' dates
    rng = np.random.default_rng(nx * ny)
    rgb = rng.random((nx, ny, channels))
    if channels == 4:
        rgb[..., 3] = 1.0  # the diagrams' colours are opaque
    if nan:
        rgb[nx // 2, ny // 2, 1] = np.nan  # transparent, as matplotlib makes it
    x = 20.0 + 10.0 * np.arange(nx)
    y = 0.5 * np.arange(ny)
    ours = _draw(tmp_path, "ours", rgb, x, y, ours=True)
    mpl = _draw(tmp_path, "mpl", rgb, x, y, ours=False)
    a, b = iio.imread(ours[0]), iio.imread(mpl[0])
    assert a.shape == b.shape
    assert np.array_equal(a, b)
    if nan:  # the NaN cell is transparent: the axes' background shows through
        fig, ax = new_figure((2.0, 1.6), pyplot=False)
        cells = cell_image(ax, rgb, x, y).get_array()
        assert cells[ny // 2, nx // 2, 3] == 0
        assert (np.delete(cells.reshape(-1, 4), ny // 2 * nx + nx // 2, axis=0)[:, 3] == 255).all()
    with open(ours[1], "rb") as fa, open(mpl[1], "rb") as fb:
        assert fa.read() == fb.read()
