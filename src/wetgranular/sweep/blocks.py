"""Grid cells in blocks: what one chunk of a sweep computes (no I/O here)."""

from __future__ import annotations

import numpy as np

from ..model.params import Params

__all__ = [
    "DIAGRAM_BYTES_PER_CELL",
    "VARIABLES",
    "compute_block",
    "compute_points",
    "block_slices",
]

#: Output variables of a sweep: name -> (dtype, fill, units, long_name)
VARIABLES: dict[str, tuple[str, object, str, str]] = {
    "state": ("int8", 0, "1", "orbit state"),
    "stick_period": (
        "int16",
        -1,
        "cycles",
        "stick periodicity (periods between departures from the bottom; -1: none)",
    ),
    "attractor_period": ("int16", -1, "cycles", "period of the asymptotic orbit (-1: none)"),
    "lid_contact": ("bool", False, "1", "orbit touches the lid (class II)"),
    "lyapunov": (
        "float64",
        np.nan,
        "1/cycle",
        "finite-time Lyapunov exponent of the impact map (NaN: superstable or none)",
    ),
}


#: Bytes held per grid cell by a sweep: the result arrays, the dataset built from them and
#: the region analysis of the same size (three copies of the variables above).
DIAGRAM_BYTES_PER_CELL = 3 * sum(np.dtype(v[0]).itemsize for v in VARIABLES.values())


def block_slices(nf: int, rows: int) -> list[tuple[int, int]]:
    """Row ranges [i0, i1) of the frequency axis, ``rows`` frequencies per block.

    Examples
    --------
    >>> from wetgranular.sweep.blocks import block_slices
    >>> block_slices(10, 4)
    [(0, 4), (4, 8), (8, 10)]
    """
    return [(i, min(i + rows, nf)) for i in range(0, nf, rows)]


def compute_block(
    params: Params, f: np.ndarray, gamma: np.ndarray, *, threads: int | None = None
) -> dict[str, np.ndarray]:
    """Classify every (f, Gamma) cell of a block.

    Parameters
    ----------
    params : Params
        Parameter set.
    f : ndarray
        Frequencies of the block (Hz), shape (m,).
    gamma : ndarray
        Gamma values, shape (k,).
    threads : int, optional
        Numba threads for this call (default: numba's current setting).

    Returns
    -------
    dict of ndarray
        One (m, k) array per entry of :data:`VARIABLES`.

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> from wetgranular.sweep.blocks import compute_block
    >>> out = compute_block(wg.preset("A"), np.array([40.0, 60.0]), np.array([10.0, 20.0, 30.0]))
    >>> out["stick_period"].shape
    (2, 3)
    >>> out["stick_period"].tolist()
    [[2, 1, 1], [2, 4, -1]]
    """
    import numba

    f = np.asarray(f, dtype=float)
    gamma = np.asarray(gamma, dtype=float)
    ff, gg = np.meshgrid(f, gamma, indexing="ij")
    # a fixed shuffle balances the threads (chaotic cells cluster in strips)
    perm = np.random.default_rng(12345).permutation(ff.size)
    old = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    try:
        out = compute_points(params, ff.ravel()[perm], gg.ravel()[perm])
    finally:
        numba.set_num_threads(old)
    result = {}
    for name, arr in out.items():
        full = np.empty_like(arr)
        full[perm] = arr
        result[name] = full.reshape(ff.shape)
    return result


def compute_points(
    params: Params, f: np.ndarray, gamma: np.ndarray, *, observables: bool = False
) -> dict[str, np.ndarray]:
    """Classify scattered points (flat arrays of equal length), in parallel.

    With ``observables`` the result also holds every observable
    (:data:`wetgranular.model.attractors.OBSERVABLES`, SI), accumulated inside the
    classifier while it finds each orbit (:func:`wetgranular.core.grid.classify_grid_obs`);
    the classification is the same.

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> from wetgranular.sweep.blocks import compute_points
    >>> out = compute_points(wg.preset("A"), np.array([60.0, 60.0]), np.array([3.0, 20.0]))
    >>> out["state"].tolist(), out["stick_period"].tolist()
    ([0, 1], [-1, 4])
    >>> sorted(out)
    ['attractor_period', 'lid_contact', 'lyapunov', 'state', 'stick_period']
    """
    from ..core import classify_grid, classify_grid_sine
    from ..core.laws import DRIVE_SINE
    from ..core.record import K_DRIVE
    from ..model.record import kernel_record

    # a sine needs only the records' scalar slots (160 instead of 1096 bytes per cell), and
    # compiles only the sine branch of the kernels (the first diagram after an install)
    K, ok = kernel_record(params, f, gamma, head_only=True)
    if observables:
        from ..core.grid import classify_grid_obs
        from ..model.attractors import bounces, observables_points, observables_si

        if bounces(params):  # the in-loop sums assume completely inelastic impacts
            res = compute_points(params, f, gamma)
            res.update(observables_points(params, f, gamma))
            return res

        *out, raw = classify_grid_obs(K, ok)
        res = {n: arr.astype(VARIABLES[n][0], copy=False) for n, arr in zip(VARIABLES, out)}
        res.update(observables_si(raw, f, params.gravity))
        return res
    sine = bool(np.all(K[:, K_DRIVE] == DRIVE_SINE))
    out = (classify_grid_sine if sine else classify_grid)(K, ok)
    return {name: arr.astype(VARIABLES[name][0], copy=False) for name, arr in zip(VARIABLES, out)}
