"""Stroboscopic frames and synthetic camera images of a simulated layer.

The layer oscillates at f/k; its height at drive phase 0 of cycle j is ``Re(A e^{2 pi i j/k})``
(:doc:`/guide/patterns`), so frames taken at one fixed drive phase repeat every k cycles.
"""

from __future__ import annotations

import numpy as np

from .container import inside

__all__ = ["strobe_frame", "strobe_frames", "camera_image", "camera_images"]


def strobe_frame(a: np.ndarray, cycle: int, k: int) -> np.ndarray:
    """Layer height at the fixed drive phase of cycle ``cycle``: ``Re(A e^{2 pi i j / k})``.

    Parameters
    ----------
    a : numpy.ndarray
        Complex amplitude A (dimensionless).
    cycle : int
        Drive cycle index j.
    k : int
        Resonance order.

    Returns
    -------
    numpy.ndarray
        Real height field (units of A).

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.render import strobe_frame
    >>> a = np.array([1.0 + 0.0j])
    >>> [float(np.round(strobe_frame(a, c, 2)[0], 6)) for c in range(3)]
    [1.0, -1.0, 1.0]
    """
    return np.real(a * np.exp(2j * np.pi * cycle / k))


def strobe_frames(fields: np.ndarray, cycles: np.ndarray, k: int) -> np.ndarray:
    """Stack of :func:`strobe_frame` for fields (m, ...) at drive cycles ``cycles`` (m,).

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.render import strobe_frames
    >>> a = np.ones((3, 2, 2), complex)
    >>> np.round(strobe_frames(a, np.arange(3), 2)[:, 0, 0], 6).tolist()
    [1.0, -1.0, 1.0]
    """
    cycles = np.asarray(cycles)
    ph = np.exp(2j * np.pi * cycles / k).reshape((-1,) + (1,) * (fields.ndim - 1))
    return np.real(fields * ph)


def camera_image(
    a: np.ndarray,
    cycle: int,
    k: int,
    *,
    box: float,
    radius: float | None,
    kink_width: float = 1.0,
    height_contrast: float = 0.25,
    kink_contrast: float = 0.5,
    noise: float = 0.0,
    rng: np.random.Generator | int | None = None,
) -> np.ndarray:
    """Synthetic top-view camera image of the layer at the fixed phase of cycle ``cycle``.

    Intensity ``I = 0.35 + height_contrast * h / A_bulk + kink_contrast * kink + noise``
    inside the container (0.02 outside), clipped to [0, 1], where ``h`` is the stroboscopic
    height, ``A_bulk`` the median ``|A|`` in the container and ``kink = min(1, kink_width |grad A|
    / A_bulk)`` is large on the kinks, which therefore appear bright as in the original
    photographs (the beads there are looser and scatter more light).

    Parameters
    ----------
    a : numpy.ndarray
        Complex amplitude ``a[iy, ix]``.
    cycle : int
        Drive cycle index j.
    k : int
        Resonance order.
    box : float
        Box side (ell).
    radius : float or None
        Container radius (ell).
    kink_width : float
        Length over which a kink is bright (ell).
    height_contrast, kink_contrast : float
        Weights of the height and kink terms (intensity units).
    noise : float
        Standard deviation of additive Gaussian camera noise (intensity units).
    rng : numpy.random.Generator or int, optional
        Random generator or seed of the noise.

    Returns
    -------
    numpy.ndarray
        float32 image in [0, 1], shape of ``a``.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.render import camera_image
    >>> a = np.ones((32, 32), complex)
    >>> a[:, 16:] = -1
    >>> img = camera_image(a, 0, 2, box=20.0, radius=None, noise=0.0)
    >>> img.shape, bool(img[5, 15] > img[5, 5])
    ((32, 32), True)
    """
    n = a.shape[0]
    dx = box / n
    mask = inside(box, n, radius)
    bulk = float(np.median(np.abs(a[mask]))) or 1.0
    gy, gx = np.gradient(a, dx)
    kink = np.minimum(1.0, kink_width * np.sqrt(np.abs(gx) ** 2 + np.abs(gy) ** 2) / bulk)
    img = 0.35 + height_contrast * strobe_frame(a, cycle, k) / bulk + kink_contrast * kink
    if noise > 0:
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        img = img + noise * gen.standard_normal(img.shape)
    img = np.where(mask, img, 0.02)
    return np.clip(img, 0.0, 1.0).astype(np.float32)


def camera_images(fields: np.ndarray, cycles: np.ndarray, k: int, **kwargs: object) -> np.ndarray:
    """Stack of :func:`camera_image` (cycles, M, N) for fields at drive cycles ``cycles``.

    A single generator is drawn from ``rng`` (keyword) so that the noise differs per frame.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.render import camera_images
    >>> imgs = camera_images(np.ones((2, 16, 16), complex), np.arange(2), 2, box=10.0, radius=None)
    >>> imgs.shape, imgs.dtype
    ((2, 16, 16), dtype('float32'))
    """
    rng = kwargs.pop("rng", None)
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)  # type: ignore[arg-type]
    return np.stack(
        [
            camera_image(f, int(c), k, rng=gen, **kwargs)
            for f, c in zip(fields, cycles, strict=False)
        ]  # type: ignore[arg-type]
    )
