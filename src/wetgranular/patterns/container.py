"""The circular container inside the periodic computational box.

Wall condition (penalisation).  The box is periodic; the container is the disc ``r < radius``
centred in the box.  A smooth indicator ``chi(r) = (1 + tanh((r - radius) / wall_width)) / 2``
(0 inside, 1 outside) switches the medium off outside the wall::

    dA/dt = (1 + i alpha) lap A + (1 - chi) [(mu + i nu) A - (1 + i beta)|A|^2 A
            + gamma conj(A)^(k-1)] - chi c A

so beyond the wall the amplitude relaxes to zero at the rate ``c = wall_damping``.  For
``c >> 1`` this is the homogeneous Dirichlet condition A = 0 at the wall with a boundary layer
of width ``~ 1 / sqrt(c)`` (the layer at the side wall cannot oscillate freely: friction with
the wall damps it).  The tanh mask keeps the coefficients smooth, so the spectral accuracy of
the solver is kept.
"""

from __future__ import annotations

import numpy as np

__all__ = ["coordinates", "wall_mask", "inside"]


def coordinates(box: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Cell-centre coordinates of the grid, origin at the box centre.

    Parameters
    ----------
    box : float
        Box side L (ell).
    n : int
        Grid points per side.

    Returns
    -------
    x, y : numpy.ndarray
        1-D coordinate arrays (ell), ``x[i] = (i + 1/2) L / n - L / 2``.

    Examples
    --------
    >>> from wetgranular.patterns.container import coordinates
    >>> x, y = coordinates(4.0, 4)
    >>> x.tolist(), y.tolist()
    ([-1.5, -0.5, 0.5, 1.5], [-1.5, -0.5, 0.5, 1.5])
    """
    x = (np.arange(n) + 0.5) * (box / n) - box / 2
    return x, x.copy()


def wall_mask(box: float, n: int, radius: float | None, wall_width: float) -> np.ndarray:
    """Return the indicator chi of the outside of the container (0 inside, 1 outside).

    Parameters
    ----------
    box : float
        Box side (ell).
    n : int
        Grid points per side.
    radius : float or None
        Container radius (ell); ``None`` gives zeros (no container).
    wall_width : float
        Width of the tanh step (ell).

    Returns
    -------
    numpy.ndarray
        Float array in [0, 1], indexed ``[iy, ix]``.

    Examples
    --------
    >>> from wetgranular.patterns.container import wall_mask
    >>> chi = wall_mask(20.0, 32, 6.0, 1.0)
    >>> float(chi[16, 16]), float(chi[0, 0])
    (1.4870496716390402e-05, 0.9999997950270825)
    """
    if radius is None:
        return np.zeros((n, n))
    x, y = coordinates(box, n)
    r = np.hypot(x[None, :], y[:, None])
    return 0.5 * (1.0 + np.tanh((r - radius) / wall_width))


def inside(box: float, n: int, radius: float | None, margin: float = 0.0) -> np.ndarray:
    """Boolean mask of the grid points deeper than ``margin`` inside the container.

    Parameters
    ----------
    box : float
        Box side (ell).
    n : int
        Grid points per side.
    radius : float or None
        Container radius (ell); ``None`` marks the whole box as inside.
    margin : float
        Distance from the wall to leave out (ell).

    Returns
    -------
    numpy.ndarray
        Boolean array (n, n), indexed ``[iy, ix]``.

    Examples
    --------
    >>> from wetgranular.patterns.container import inside
    >>> m = inside(20.0, 32, 6.0)
    >>> bool(m[16, 16]), bool(m[0, 0]), int(m.sum())
    (True, False, 284)
    """
    if radius is None:
        return np.ones((n, n), dtype=bool)
    x, y = coordinates(box, n)
    return np.hypot(x[None, :], y[:, None]) < radius - margin
