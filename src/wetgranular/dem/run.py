"""One DEM run (a shaken point or the quasi-static pull-off): generate, run, read, analyse.

A run lives in its own folder: ``dem.py`` (the generated script, self-contained),
``yade.log``, ``trajectory.npz`` (written by the script through a temporary file and a
rename), ``heights.tif`` (patch heights, 10 frames per cycle) and ``summary.json`` (written
last, atomically).  A folder whose ``summary.json`` and script belong to the same set-up and
template is reused as it is: that is how a killed comparison resumes point by point.

Examples
--------
>>> import wetgranular as wg
>>> from wetgranular.dem.run import pulloff_reference
>>> ref = pulloff_reference(wg.preset("A"))
>>> round(ref["n_model"], 2), round(ref["n_sphere_plate"], 2)
(5.63, 11.25)
"""

from __future__ import annotations

import json
import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError
from ..model.params import Params
from .analysis import DemAnalysis, DemTrajectory, analyse
from .config import DemConfig, Drive, build_spec, drive_for, model_drive
from .runner import find_yade, run_script
from .script import generate_script

__all__ = [
    "check_config",
    "check_out",
    "check_point",
    "DemResult",
    "PullOffResult",
    "run_point",
    "default_timeout",
    "pull_off",
    "pulloff_reference",
    "write_height_stack",
    "write_json",
]

log = logging.getLogger(__name__)


def write_run_text(path: Path, text: str) -> None:
    from ..base.io import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


#: Units of the numbers of the DEM's summaries and comparison rows (beyond the package's
#: table, :data:`wetgranular.base.io.JSON_UNITS`): event phases and their spreads in rad.
DEM_UNITS = {
    "phases": "rad",
    "spreads": "rad",
    "n_ref": "1 (contacts)",
    "height_spread": "m",
    "patch_spread": "m",
    "window": "cycle",
    "z0": "m",
    "terms": "1 (q, r, phase rad)",
    "beads": "1",
    "cell_side": "m",
    "h_dem": "m",
    "wall_seconds": "s",
    "n_eff": "1",
    "periods_seen": "1 (orbits)",
    "pull_at_detach_g": "g",
    "contacts_ratio": "1",
    "e_bottom": "1",
    "e_eff_bottom": "1",
    "e_eff_lid": "1",
    "e_bottom_spread": "1",
    "e_bottom_all": "1",
    "e_lid": "1",
    "e_lid_spread": "1",
    "e_lid_all": "1",
    "impacts_bottom": "1",
    "impacts_lid": "1",
    "depart_phase": "rad",
    "model_depart_phase": "rad",
    "model_neff_depart_phase": "rad",
    "delay_neff": "rad",
    "delay_assumed": "rad",
    "spread_depart_d": "d (bead diameter)",
    "spread_impact_d": "d (bead diameter)",
    "patches_depart_d": "d (bead diameter)",
    "patches_impact_d": "d (bead diameter)",
    "height_spread_d": "d (bead diameter)",
    "patch_spread_d": "d (bead diameter)",
    "mean": "as the quantity",
    "sem": "as the quantity",
    "std": "as the quantity",
    "cpu_seconds": "s",
    "settle_cpu": "s",
    "drive_cpu": "s",
    "period_share": "1",
    "dem_periods_seen": "1 (orbits)",
    "dem_period_share": "1",
    "F_b_eff": "N",
    "F_b_model": "N",
    "F_b_sphere_plate": "N",
    "n_model": "1",
    "n_sphere_plate": "1",
    "pull_at_detach": "g",
    "contacts_per_area": "1/m^2",
    "contacts_per_area_model": "1/m^2",
    "bridges_at_peak": "1",
    "ratio_to_model": "1",
    "ratio_to_sphere_plate": "1",
    "contacts_ratio_to_model": "1",
    "gamma_tilde": "1",
    **{f"{w}_{k}_period": "cycle" for w in ("model", "dem", "model_neff", "model_neff_e")
       for k in ("stick", "attractor")},
    **{f"{w}_{k}": "rad" for w in ("model", "dem", "diff") for k in (
        "depart_bottom", "flight_bottom", "impact_bottom", "impact_lid"
    )},
}  # fmt: skip


def json_document(obj: dict, schema: str) -> dict:
    """:func:`wetgranular.base.io.json_document` (schema and units of a summary.json)."""
    from ..base.io import json_document as document

    return document(obj, schema, units=DEM_UNITS)


def write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as JSON atomically, non-finite floats as null, numpy scalars as numbers."""

    def clean(x: Any) -> Any:
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v) for v in x]
        if isinstance(x, np.generic):
            return clean(x.item())
        return x

    write_run_text(path, json.dumps(clean(obj), indent=2, sort_keys=True))


_write_json = write_json


def check_out(out_dir: Any) -> Path:
    """The absolute path of a run's folder, checked but not created.

    Parameters
    ----------
    out_dir : path
        Folder of the run, absolute or relative to the current directory.

    Returns
    -------
    Path
        ``out_dir`` made absolute once, so that nothing downstream (the generated script,
        Yade's working directory, Dask workers) resolves a relative path a second time.

    Raises
    ------
    InputError
        If it exists and is not a folder, or its parent folder does not exist.
    """
    from ..base.io import check_output

    shown = str(out_dir)
    d = Path(os.path.abspath(os.fspath(out_dir)))
    if os.path.lexists(d) and not d.is_symlink() and not d.is_dir():
        raise InputError(f"out={shown!r} is not allowed: it exists and is not a folder")
    if not d.parent.is_dir():
        raise InputError(f"out={shown!r} is not allowed: {str(d.parent)!r} does not exist")
    # a symlink loop, a read-only parent or folder: one line now, not an OSError later
    check_output(out_dir, "out", folder=True)
    for name in ("trajectory.npz", "summary.json", "dem.py"):
        q = d / name
        if os.path.lexists(q) and not q.is_file():
            raise InputError(
                f"out={shown!r} is not allowed: {str(q)!r} is not a regular file (remove it)"
            )
    return d


def prepare_run(out_dir: Any) -> Path:
    """Create the run's folder (:func:`check_out` first); return its absolute path."""
    d = check_out(out_dir)
    d.mkdir(exist_ok=True)
    if not os.access(d, os.W_OK):
        raise InputError(f"out={str(out_dir)!r} is not allowed: the folder is not writable")
    return d


#: Estimated core-seconds of Yade per bead and drive cycle (settling included), for the
#: default time limit of a run.
BEAD_CYCLE_SECONDS = 0.05


def default_timeout(config: DemConfig | None = None) -> float:
    """Seconds before a DEM run is killed unless ``--timeout`` says otherwise.

    Ten minutes plus four times the estimate of the run (``beads x (cycles + 10)`` bead-cycles
    at :data:`BEAD_CYCLE_SECONDS` on ``threads`` threads): about 2.9 h for the default 2000
    beads and 40 cycles.

    Examples
    --------
    >>> from wetgranular.dem import DemConfig
    >>> from wetgranular.dem.run import default_timeout
    >>> round(default_timeout(DemConfig(beads=100, cycles=10, threads=1)))
    1000
    """
    c = config if config is not None else DemConfig()
    work = float(c.beads) * (float(c.cycles) + 10.0) * BEAD_CYCLE_SECONDS
    return 600.0 + 4.0 * work / max(1, int(c.threads))


def check_timeout(timeout: Any) -> float | None:
    """A ``--timeout`` in seconds (> 0, finite), or None for the default."""
    if timeout is None:
        return None
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)):
        raise InputError(f"timeout={timeout!r} is not allowed: a number of seconds > 0")
    if not (math.isfinite(timeout) and timeout > 0):
        raise InputError(f"timeout={timeout!r} is not allowed: a number of seconds > 0")
    return float(timeout)


def check_point(
    params: Params, f: float, gamma: float, *, config: DemConfig | None = None, terms: Any = ()
) -> Drive:
    """Check one shaken point and its set-up without running anything (Yade not needed).

    Parameters
    ----------
    params : Params
    f : float
        Drive frequency (Hz).
    gamma : float
        Peak acceleration (in g).
    config : DemConfig, optional
    terms : sequence of (r, q, phi)
        Extra drive terms (default: the model's drive of ``params``).

    Returns
    -------
    Drive

    Raises
    ------
    InputError
        With the one-line message naming the bad value (``f``, ``gamma``, ``term``, ``beads``,
        ``patches``).
    """
    config = config or DemConfig()
    drive = drive_for(f, gamma, terms) if terms else model_drive(params, f, gamma)
    build_spec(params, config, mode="shake", out="x", yade_libdir="x", drive=drive)
    return drive


def check_config(params: Params, config: DemConfig) -> None:
    """Check the set-up of ``config`` for ``params`` that does not depend on the drive.

    Raises
    ------
    InputError
        When the patch of ``config.beads`` is too small or ``config.patches`` too many.
    """
    build_spec(params, config, mode="pulloff", out="x", yade_libdir="x")


def _execute(
    install, spec_of, folder: Path, threads: int, timeout: float | None
) -> tuple[dict, float]:
    """Run the script of ``spec_of(libdir)`` in ``folder`` unless the same run is done."""
    traj = folder / "trajectory.npz"
    spec = spec_of(install.libdir, str(traj.resolve()))
    script = folder / "dem.py"
    summary = folder / "summary.json"
    if summary.is_file() and traj.is_file() and script.is_file():
        try:  # the same set-up and the same template: the run is reproduced exactly
            same = script.read_text(encoding="utf-8") == generate_script(spec)
        except OSError:
            same = False
        if same:
            log.info("reusing the finished run in %s", folder)
            old = json.loads(summary.read_text(encoding="utf-8"))
            return spec, float(old.get("wall_seconds", 0.0))
    summary.unlink(missing_ok=True)
    write_run_text(script, generate_script(spec))
    wall = run_script(
        install, script, threads=threads, log_path=folder / "yade.log", timeout=timeout
    )
    return spec, wall


@dataclass
class DemResult:
    """A shaken DEM run and what it says.

    Attributes
    ----------
    trajectory : DemTrajectory
    analysis : DemAnalysis
    drive : Drive
    config : DemConfig
    folder : Path
    wall_seconds : float
        Wall time of the Yade run (0 when reused).
    """

    trajectory: DemTrajectory
    analysis: DemAnalysis
    drive: Drive
    config: DemConfig
    folder: Path
    wall_seconds: float

    def __repr__(self) -> str:
        return f"DemResult(folder={str(self.folder)!r}, {self.wall_seconds:.3g} s)"

    wall_seconds: float

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (also written to ``summary.json``)."""
        m = self.trajectory.meta
        return {
            "f": self.drive.f,
            "gamma": self.drive.gamma,
            "z0": self.drive.z0,
            "terms": [list(t) for t in self.drive.terms],
            "beads": int(m["beads"]),
            "cycles": self.config.cycles,
            "cell_side": m["cell_side"],
            "h_dem": m["h"],
            "mass": m["mass"],
            "wall_seconds": self.wall_seconds,
            "cpu_seconds": m.get("cpu_seconds"),
            "steps": m.get("steps"),
            "threads": self.config.threads,
            **self.analysis.to_dict(),
        }


def run_point(
    params: Params,
    f: float,
    gamma: float,
    out_dir: Any,
    *,
    config: DemConfig | None = None,
    terms: Any = (),
    timeout: float | None = None,
) -> DemResult:
    """Run the DEM of the layer at one (f, Gamma) point and analyse it.

    Parameters
    ----------
    params : Params
        Physics of the layer (preset).
    f : float
        Drive frequency (Hz).
    gamma : float
        Peak acceleration (in g) of the drive.
    out_dir : path
        Folder of the run (created; a finished identical run in it is reused).
    config : DemConfig, optional
        Numerical and contact parameters (default :class:`DemConfig`).
    terms : sequence of (r, q, phi)
        Extra drive terms (see :class:`~wetgranular.dem.config.Drive`); default: the model's
        drive, ``params.drive_terms`` ((q, r, phi) per term) when the parameter set has one.
    timeout : float, optional
        Seconds before the Yade run is killed (default :func:`default_timeout`).

    Returns
    -------
    DemResult

    Raises
    ------
    InputError
        If a value is not allowed (checked before Yade is looked for).
    YadeMissing
        If Yade is not installed.
    """
    config = config or DemConfig()
    drive = check_point(params, f, gamma, config=config, terms=terms)
    check_out(out_dir)
    timeout = check_timeout(timeout)
    if timeout is None:
        timeout = default_timeout(config)
    install = find_yade()  # every input is checked before Yade is looked for
    folder = prepare_run(out_dir)

    def spec_of(libdir: str, out: str) -> dict:
        return build_spec(params, config, mode="shake", out=out, yade_libdir=libdir, drive=drive)

    _, wall = _execute(install, spec_of, folder, config.threads, timeout)
    tr = DemTrajectory.load(folder / "trajectory.npz")
    res = DemResult(tr, analyse(tr), drive, config, folder, wall)
    write_height_stack(tr, folder / "heights.tif", config.samples_per_cycle)
    _write_json(folder / "summary.json", json_document(res.summary(), "dem"))
    return res


def write_height_stack(tr: DemTrajectory, path: Path, samples_per_cycle: int) -> Path:
    """The lateral patches' heights above the bottom as a TIFF stack, 10 frames per cycle.

    Frame k is the centre-of-mass height (m, float32) of each patch minus the bottom's
    position, at samples k x samples_per_cycle / 10: the input of ``wetgranular strobe
    --frames-per-cycle 10`` and ``wetgranular mobility``.  One pixel is one patch (about
    three bead diameters), so the image is coarse: a domain pattern needs a wide patch.
    """
    import tifffile

    from ..base.io import atomic_path

    step = max(1, samples_per_cycle // 10)
    frames = (tr.patch_com - tr.bottom[:, None, None])[::step].astype(np.float32)
    with atomic_path(path) as tmp:
        tifffile.imwrite(tmp, np.nan_to_num(frames), photometric="minisblack")
    return path


def pulloff_reference(params: Params) -> dict[str, float]:
    """Cohesion the model assumes, and the sphere-plate value.

    Returns
    -------
    dict
        ``F_b_model`` = pi N_c sigma d cos(theta) (N, N_c bridges of 2 pi r sigma cos theta,
        the sphere-sphere value), ``F_b_sphere_plate`` = twice that (a sphere on a plate
        holds 4 pi r sigma cos theta), their cohesion numbers ``n_model``,
        ``n_sphere_plate``, and ``contacts_per_area_model`` = N_c / (pi R^2) (1/m^2).
    """
    fb = params.F_b
    mg = params.mass * params.gravity
    return {
        "F_b_model": fb,
        "F_b_sphere_plate": 2.0 * fb,
        "n_model": fb / mg,
        "n_sphere_plate": 2.0 * fb / mg,
        "contacts_per_area_model": params.N_c / (math.pi * params.container_radius**2),
    }


@dataclass
class PullOffResult:
    """The quasi-static pull-off: the DEM's effective cohesion.

    Attributes
    ----------
    n_eff : float
        Largest tensile force of the bottom on the layer over its weight in the patch, i.e.
        the effective cohesion number (the layer leaves when a <= -(n_eff + 1) g).
    F_b_eff : float
        n_eff m g for the whole container of the preset (N).
    pull_at_detach : float or None
        Effective pull (in g, upward) when the layer came free of the bottom (force below
        0.2 m g after the peak); larger than n_eff when the bridges give gradually.
    contacts_per_area : float
        Bead-bottom contacts per area of the settled layer at rest (1/m^2).
    bridges_at_peak : float
        Bead-bottom bridges when the tensile force peaked.
    reference : dict
        :func:`pulloff_reference` of the preset.
    trajectory : DemTrajectory
    gravity : ndarray
        Effective vertical gravity during the ramp (m/s^2).
    folder : Path
    wall_seconds : float
    """

    n_eff: float
    F_b_eff: float
    pull_at_detach: float | None
    contacts_per_area: float
    bridges_at_peak: float
    reference: dict
    trajectory: DemTrajectory
    gravity: np.ndarray
    folder: Path
    wall_seconds: float

    def __repr__(self) -> str:
        return f"PullOffResult(n_eff={self.n_eff:.4g}, folder={str(self.folder)!r})"

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (also written to ``summary.json``)."""
        ref = self.reference
        return {
            "n_eff": self.n_eff,
            "F_b_eff": self.F_b_eff,
            "pull_at_detach": self.pull_at_detach,
            "contacts_per_area": self.contacts_per_area,
            "bridges_at_peak": self.bridges_at_peak,
            "ratio_to_model": self.n_eff / ref["n_model"],
            "ratio_to_sphere_plate": self.n_eff / ref["n_sphere_plate"],
            "contacts_ratio_to_model": self.contacts_per_area / ref["contacts_per_area_model"],
            "beads": int(self.trajectory.meta["beads"]),
            "h_dem": self.trajectory.meta["h"],
            "wall_seconds": self.wall_seconds,
            "cpu_seconds": self.trajectory.meta.get("cpu_seconds"),
            **ref,
        }


def pull_off(
    params: Params,
    out_dir: Any,
    *,
    config: DemConfig | None = None,
    timeout: float | None = None,
) -> PullOffResult:
    """Measure the DEM's effective cohesion by a quasi-static pull-off.

    The walls stay still and the effective gravity in the container's frame, -g - a(t),
    grows slowly from -g (at rest) upwards at ``config.pull_ramp`` seconds per g: the same as
    accelerating the bottom downwards slowly.  The tensile force on the bottom follows the
    pull, m (g_eff), until the bridges give; its largest value is n_eff m g.

    Parameters
    ----------
    params : Params
    out_dir : path
        Folder of the run (reused when finished with the same set-up).
    config : DemConfig, optional
    timeout : float, optional
        Seconds before the Yade run is killed (default :func:`default_timeout`).

    Returns
    -------
    PullOffResult

    Raises
    ------
    InputError
        A bad configuration, timeout or output folder (one line naming it).
    YadeMissing
        Yade is not installed (the message names the Debian package).
    """
    config = config or DemConfig()
    check_config(params, config)
    check_out(out_dir)
    timeout = check_timeout(timeout)
    if timeout is None:
        timeout = default_timeout(config)
    install = find_yade()  # every input is checked before Yade is looked for
    folder = prepare_run(out_dir)

    def spec_of(libdir: str, out: str) -> dict:
        return build_spec(params, config, mode="pulloff", out=out, yade_libdir=libdir)

    _, wall = _execute(install, spec_of, folder, config.threads, timeout)
    tr = DemTrajectory.load(folder / "trajectory.npz")
    with np.load(folder / "trajectory.npz") as d:
        grav = np.asarray(d["gravity"], dtype=float)
    m = tr.meta
    mg = m["mass"] * m["gravity"]
    tensile = -tr.force_bottom
    i_peak = int(np.argmax(tensile))
    n_eff = float(tensile[i_peak] / mg)
    # detached: the first sample after the peak at which the layer is free of the bottom
    # (|force| < 0.2 m g, the analysis' threshold)
    after = np.nonzero(np.abs(tr.force_bottom[i_peak:]) < 0.2 * mg)[0]
    pull = float(grav[i_peak + after[0]] / m["gravity"]) if after.size else None
    area = m["cell_side"] ** 2
    res = PullOffResult(
        n_eff=n_eff,
        F_b_eff=n_eff * params.mass * params.gravity,
        pull_at_detach=pull,
        contacts_per_area=float(tr.contacts_bottom[0]) / area,
        bridges_at_peak=float(tr.bridges_bottom[i_peak]),
        reference=pulloff_reference(params),
        trajectory=tr,
        gravity=grav,
        folder=folder,
        wall_seconds=wall,
    )
    _write_json(folder / "summary.json", json_document(res.summary(), "dem-pulloff"))
    return res
