"""Sweep blocks beyond one start: basins, continuation and observables (no I/O here).

Used by :func:`wetgranular.sweep.diagram.diagram` when one of ``basins``, ``continuation`` or
``observables`` is given; the default one-start diagram does not come here.
"""

from __future__ import annotations

import numpy as np

from ..model.params import Params
from .blocks import VARIABLES, compute_points

__all__ = ["extra_variables", "compute_block_orbits", "check_orbit_options"]

_MAIN = ("state", "stick_period", "attractor_period", "lid_contact", "lyapunov")


def check_orbit_options(
    basins: int | None,
    continuation: str | None,
    continuation_axis: str,
    observables,
    max_attractors: int,
    basin_confidence: float | None = None,
    basin_min_fraction: float | None = None,
) -> dict:
    """Validate the options; return them as a JSON-ready dict (part of the sweep signature).

    Examples
    --------
    >>> from wetgranular.base.errors import InputError
    >>> from wetgranular.sweep.orbits import check_orbit_options
    >>> opts = check_orbit_options(None, "up", "gamma", None, 8)
    >>> opts["continuation"], opts["continuation_axis"]
    ('up', 'gamma')
    >>> try:
    ...     check_orbit_options(None, "sideways", "gamma", None, 8)
    ... except InputError as err:
    ...     print(str(err).split(":")[0])
    continuation='sideways' is not allowed
    """
    from ..base.errors import bad_value
    from ..model.attractors import (
        CONFIDENCE,
        MIN_FRACTION,
        check_early_stop,
        check_observables,
        check_starts,
    )

    opts: dict = {}
    if basins is None:
        for name, value in (
            ("basin_confidence", basin_confidence),
            ("basin_min_fraction", basin_min_fraction),
        ):
            if value is not None:
                raise bad_value(name, value, "only with basins")
    if basins is not None:
        opts["basins"] = check_starts(basins)
        conf, frac = check_early_stop(
            CONFIDENCE if basin_confidence is None else basin_confidence,
            MIN_FRACTION if basin_min_fraction is None else basin_min_fraction,
        )
        opts["basin_confidence"] = conf
        opts["basin_min_fraction"] = frac
        if isinstance(max_attractors, bool) or int(max_attractors) != max_attractors:
            raise bad_value("max_attractors", max_attractors, "an integer >= 1")
        if max_attractors < 1:
            raise bad_value("max_attractors", max_attractors, "an integer >= 1")
        opts["max_attractors"] = int(max_attractors)
    if continuation is not None:
        if continuation not in ("up", "down", "both"):
            raise bad_value("continuation", continuation, "one of up, down, both")
        if continuation_axis not in ("gamma", "f"):
            raise bad_value("continuation_axis", continuation_axis, "one of gamma, f")
        opts["continuation"] = continuation
        opts["continuation_axis"] = continuation_axis
    elif continuation_axis != "gamma":
        raise bad_value("continuation_axis", continuation_axis, "only with a continuation")
    if observables:
        names = check_observables("all" if observables is True else observables)
        opts["observables"] = list(names)
    return opts


def extra_variables(opts: dict) -> dict[str, tuple]:
    """Variables added by the options: name -> (dtype, fill, units, long_name, dims).

    Examples
    --------
    >>> from wetgranular.sweep.orbits import check_orbit_options, extra_variables
    >>> sorted(extra_variables(check_orbit_options(8, None, "gamma", None, 4)))
    ['basin_confidence', 'basin_fraction', 'basin_lid_contact', 'basin_period',
     'basin_starts', 'basin_state', 'basin_stick_period', 'n_attractors']
    """
    from ..model.attractors import OBSERVABLE_UNITS

    out: dict[str, tuple] = {}
    if "basins" in opts:
        a = ("f", "gamma", "attractor")
        out["n_attractors"] = ("int16", 0, "1", "distinct attractors found", ("f", "gamma"))
        out["basin_fraction"] = ("float32", np.nan, "1", "fraction of starts reaching it", a)
        out["basin_state"] = ("int8", -1, "1", "orbit state of the attractor (-1: none)", a)
        out["basin_period"] = ("int16", -1, "cycles", "attractor period (-1: none)", a)
        out["basin_stick_period"] = ("int16", -1, "cycles", "stick period (-1: none)", a)
        out["basin_lid_contact"] = ("bool", False, "1", "the attractor touches the lid", a)
        out["basin_starts"] = ("int16", -1, "1", "starts used (early stop)", ("f", "gamma"))
        out["basin_confidence"] = (
            "float32",
            np.nan,
            "1",
            "confidence that no attractor with basin fraction >= basin_min_fraction was missed",
            ("f", "gamma"),
        )
    if opts.get("continuation") == "both":
        for name in _MAIN:
            dtype, fill, units, long_name = VARIABLES[name]
            out[name + "_down"] = (dtype, fill, units, long_name + " (Gamma stepped down)", None)
        out["hysteresis"] = ("bool", False, "1", "up and down sweeps differ", None)
    for name in opts.get("observables", ()):
        units, long_name = OBSERVABLE_UNITS[name]
        out[name] = ("float64", np.nan, units, long_name, None)
    return out


def _cast(d: dict, names=_MAIN, suffix: str = "") -> dict:
    return {n + suffix: d[n].astype(VARIABLES[n][0], copy=False) for n in names}


def compute_block_orbits(
    params: Params, f: np.ndarray, gamma: np.ndarray, opts: dict, *, threads: int | None = None
) -> dict[str, np.ndarray]:
    """One block (rows ``f`` x all ``gamma``) with the options of :func:`check_orbit_options`.

    Returns one array per entry of :data:`~wetgranular.sweep.blocks.VARIABLES` and of
    :func:`extra_variables`.  With a continuation, the main variables are the ``up`` sweep
    (``down`` alone: the down sweep); observables are averaged over the attractor of the main
    variables.

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> from wetgranular.sweep.orbits import check_orbit_options, compute_block_orbits
    >>> opts = check_orbit_options(None, "up", "gamma", None, 8)
    >>> out = compute_block_orbits(wg.preset("A"), np.array([60.0]), np.array([10.0, 20.0]), opts)
    >>> out["stick_period"].tolist()
    [[2, 4]]
    """
    import numba

    from ..model.attractors import OBSERVABLES, basins_points, continuation_sweeps

    f = np.asarray(f, dtype=float)
    gamma = np.asarray(gamma, dtype=float)
    shape = (f.size, gamma.size)
    old = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    out: dict[str, np.ndarray] = {}
    try:
        cont = opts.get("continuation")
        axis = opts.get("continuation_axis", "gamma")
        observe = "observables" in opts
        obs = None
        if cont is not None:
            # both directions in one compiled loop; observables accumulated inside the
            # classifier along the main sweep
            dirs = ("up", "down") if cont == "both" else (cont,)
            res = continuation_sweeps(
                params, f, gamma, directions=dirs, axis=axis, observables=observe
            )
            main = res[0]
            out.update(_cast(main))
            obs = main.get("observables")
            if cont == "both":
                down = res[1]
                out.update(_cast(down, suffix="_down"))
                h = np.zeros(shape, dtype=bool)
                for n in ("state", "stick_period", "attractor_period", "lid_contact"):
                    h |= main[n] != down[n]
                out["hysteresis"] = h
        elif observe:
            # each cell from rest, identical to the default sweep; the observables from the
            # same simulation (the classifier's event loop)
            ff, gg = np.meshgrid(f, gamma, indexing="ij")
            # a fixed shuffle balances the threads (as compute_block)
            perm = np.random.default_rng(12345).permutation(ff.size)
            res = compute_points(params, ff.ravel()[perm], gg.ravel()[perm], observables=True)
            for name, a in res.items():
                full = np.empty_like(a)
                full[perm] = a
                res[name] = full.reshape(shape)
            obs = {name: res.pop(name) for name in OBSERVABLES}
            out.update(res)
        else:
            ff, gg = np.meshgrid(f, gamma, indexing="ij")
            res = compute_points(params, ff.ravel(), gg.ravel())
            out.update({k: v.reshape(shape) for k, v in res.items()})
        if observe:
            for name in opts["observables"]:
                out[name] = obs[name]
        if "basins" in opts:
            ff, gg = np.meshgrid(f, gamma, indexing="ij")
            perm = np.random.default_rng(12345).permutation(ff.size)
            raw = basins_points(
                params,
                ff.ravel()[perm],
                gg.ravel()[perm],
                n=opts["basins"],
                confidence=opts.get("basin_confidence", 1.0),
                min_fraction=opts.get("basin_min_fraction", 0.1),
            )
            A = opts["max_attractors"]
            inv = np.empty_like(perm)
            inv[perm] = np.arange(perm.size)

            def cell(a: np.ndarray) -> np.ndarray:
                return a[inv]

            n_attr = cell(raw["n_attractors"])
            out["n_attractors"] = n_attr.reshape(shape).astype("int16")
            out["basin_starts"] = cell(raw["starts_used"]).reshape(shape).astype("int16")
            out["basin_confidence"] = cell(raw["confidence"]).reshape(shape).astype("float32")
            have = np.arange(A)[None, :] < n_attr[:, None]
            specs = (
                ("basin_fraction", "basin_fraction", "float32", np.nan),
                ("basin_state", "state", "int8", -1),
                ("basin_period", "attractor_period", "int16", -1),
                ("basin_stick_period", "stick_period", "int16", -1),
                ("basin_lid_contact", "lid_contact", "bool", False),
            )
            for var, key, dtype, fill in specs:
                a = cell(raw[key])[:, :A]
                if a.shape[1] < A:  # pragma: no cover - MAX_ATTRACTORS >= A is checked
                    a = np.pad(a, ((0, 0), (0, A - a.shape[1])))
                a = np.where(have, a, fill).astype(dtype)
                out[var] = a.reshape(shape + (A,))
    finally:
        numba.set_num_threads(old)
    return out
