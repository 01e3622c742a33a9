"""Interactive explorer of the periodicity diagram in the browser (Panel on Bokeh).

``wetgranular explore`` serves it; :func:`explore` returns it for a notebook or
``panel serve``.  Click a cell to see its orbit, change a parameter to see the diagram change
(a coarse pass first, then the requested grid in the background), load a states CSV to draw
the observed onsets, export the same files as the CLI.

* :mod:`.session` - state and computations of one page (no web code, unit-tested),
* :mod:`.fields` - the parameter fields, parsed like the CLI options,
* :mod:`.figures` - the Bokeh figures and their data,
* :mod:`.app` - the Panel page,
* :mod:`.server` - the local server behind the CLI command.

The package itself is callable: ``wetgranular.explore(ds)`` is :func:`explore`.

Examples
--------
>>> import wetgranular as wg
>>> page = wg.explore(preset="A", f="40:60:10", gamma="5:15:5", rupture="instant")
>>> page.session.wait(timeout=120)
True
>>> type(page).__name__
'Explorer'
"""

from __future__ import annotations

import sys
import types
from typing import Any

__all__ = ["explore", "make_session"]


def make_session(
    ds: Any = None,
    *,
    preset: str | None = None,
    f: Any = None,
    gamma: Any = None,
    workers: int | None = None,
    source: str | None = None,
    basins: int | None = None,
    observables: Any = None,
    **overrides: Any,
):
    """Build the :class:`~wetgranular.explore.session.Session` of a page.

    Parameters
    ----------
    ds : xarray.Dataset or path, optional
        A diagram to start from (``.nc``/``.zarr`` path or dataset); its parameters and grid
        are the defaults.
    preset : str, optional
        Preset name or TOML file (default ``"A"``, or the dataset's parameters).
    f, gamma : str or array_like, optional
        Requested grid: ``start:stop:step`` text (as the CLI's ``--f``/``--gamma``) or an
        array; default the dataset's grid, else the CLI's 20:120:0.5 Hz x 0:30:0.05.
    workers : int, optional
        Cores of the sweeps.
    source : str, optional
        Name of the dataset shown in the title.
    basins : int, optional
        Recompute with this many starts per cell (as ``diagram --basins``): the hover shows
        the number of attractors.  Default: as the dataset was computed.
    observables : True, str or list of str, optional
        Recompute with these observables (as ``diagram --observables``; True or ``"all"``:
        every one), shown in the hover.  Default: as the dataset was computed.
    **overrides
        Parameter values (``mass="90 g"``), as CLI options.

    Returns
    -------
    Session
        With the dataset shown, or a recomputation started when there is none or the
        parameters or grid differ from it.
    """
    import numpy as np

    from ..base.units import parse_range
    from ..model.presets import preset as load_preset
    from ..sweep.diagram import read_dataset
    from ..sweep.orbits import check_orbit_options
    from ..sweep.regions import params_from_dataset
    from .session import Session, orbit_options

    if ds is not None and not hasattr(ds, "attrs"):
        source = source or str(ds)
        ds = read_dataset(ds)
    clean = {k: v for k, v in overrides.items() if v is not None}
    if ds is not None:
        base = load_preset(preset) if preset is not None else params_from_dataset(ds)
        params = base.replace(**clean) if clean else base
    else:
        params = load_preset(preset or "A", **clean)

    def axis(value, name, unit, default):
        if value is None:
            return default
        if isinstance(value, str):
            return parse_range(name, value, unit)
        return np.asarray(value, dtype=float)

    if ds is not None:
        f0, g0 = ds["f"].values, ds["gamma"].values
    else:
        f0, g0 = parse_range("f", "20:120:0.5", "Hz"), parse_range("gamma", "0:30:0.05")
    fa, ga = axis(f, "f", "Hz", f0), axis(gamma, "gamma", "", g0)
    opts = orbit_options(ds) if ds is not None else {}
    if basins is not None or observables:
        checked = check_orbit_options(
            basins if basins is not None else opts.get("basins"),
            opts.get("continuation"),
            opts.get("continuation_axis", "gamma"),
            observables if observables else opts.get("observables"),
            opts.get("max_attractors", 4),
        )
        opts = {k: checked[k] for k in checked}
    session = Session(params, fa, ga, ds=ds, workers=workers, source=source, options=opts)
    same = (
        ds is not None
        and orbit_options(ds) == opts
        and params_from_dataset(ds).to_dict() == params.to_dict()
        and np.array_equal(fa, f0)
        and np.array_equal(ga, g0)
    )
    if not same:
        session.recompute()
    return session


def explore(ds: Any = None, **kwargs: Any):
    """The explorer page of a diagram, servable (``.servable()``) or shown in a notebook.

    Parameters
    ----------
    ds : xarray.Dataset or path, optional
        Diagram to start from.
    **kwargs
        ``preset``, ``f``, ``gamma``, ``workers``, ``title`` and parameter overrides, as in
        :func:`make_session`.

    Returns
    -------
    wetgranular.explore.app.Explorer
        The page; ``.layout`` is the Panel object (``pn.panel(page)`` works too).
    """
    from .app import Explorer

    title = kwargs.pop("title", None)
    session = make_session(ds, **kwargs)
    return Explorer(session, title=title)


class _CallableModule(types.ModuleType):
    """The package, callable as :func:`explore` (``wetgranular.explore(ds)``)."""

    def __call__(self, ds: Any = None, **kwargs: Any):
        return explore(ds, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
