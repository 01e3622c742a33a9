"""Every model figure of the original study, plus a report of model against analytic values.

:func:`reproduce` writes into a folder:

* ``diagram_A.png/.pdf`` and ``diagram_A.nc`` — periodicity diagram of set A (willett rupture);
* ``diagram_A_instant.png/.pdf`` — the same with instant rupture (the analytic limit);
* ``boundaries_f.png/.pdf`` — class II period-2 and -3 boundaries of sets A-D against f;
* ``collapse.png/.pdf`` — the same against f and against Gamma~ = f^2 (H-h)/g;
* ``report.md`` — class I Gamma ranges, onsets f_min and Gamma~_c of periodicity 2 and 3 from
  the model next to the analytic estimates of :doc:`/guide/model`, and the numbers the original
  study publishes (:mod:`wetgranular.model.published`) in a column beside the model's with the
  difference, the bridge volume the published class I ranges imply
  (:func:`calibrate_to_paper`) and the onsets that calibrated set predicts.
"""

from __future__ import annotations

import logging
import math
import os
from pathlib import Path

import numpy as np

from ..base.errors import grid_count, to_number
from ..sweep.blocks import DIAGRAM_BYTES_PER_CELL

log = logging.getLogger(__name__)

__all__ = ["DRIFT_FREQUENCIES", "calibrate_to_paper", "paper_targets", "reproduce"]


def _class1_rows(b, k: int, freqs: tuple[float, ...]) -> list[tuple[float, float, float]]:
    regs = b.select(periodicity=k, orbit_class="I", sticking=True)
    if not regs:
        return []
    reg = max(regs, key=lambda r: r.n_cells)
    out = []
    for fv in freqs:
        e = min(reg.edges, key=lambda e: abs(e.f - fv))
        if abs(e.f - fv) < 1e-6:
            out.append((e.f, e.gamma_low, e.gamma_high))
    return out


def _onset(b, k: int) -> tuple[float | None, float | None]:
    regs = [
        r for r in b.select(periodicity=k, orbit_class="II", sticking=True) if r.f_min is not None
    ]
    if not regs:
        return None, None
    reg = max(regs, key=lambda r: r.n_cells)
    return reg.f_min, reg.gamma_tilde_c


def _fmt(x: float | None, spec: str = ".3f") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _pv(v) -> str:
    """A published value with as many decimals as it was published with."""
    decimals = max(0, round(-math.log10(v.resolution)))
    return f"{v.value:.{decimals}f}"


def _diff(model: float | None, paper: float, spec: str = "+.3f") -> str:
    """Model - paper, or ``-`` when the model has no value."""
    if model is None or not math.isfinite(model):
        return "-"
    return format(model - paper, spec)


#: Class I bands compared with the paper: (T, key of the lower edge, key of the upper edge).
_CLASS1_KEYS = ((2, "class1_low/T2", "class1_high/T2"), (3, "class1_low/T3", "class1_high/T3"))
#: Frequencies (Hz) at which the drift of the model's class I bands with f is tabulated.
DRIFT_FREQUENCIES = (40.0, 60.0, 80.0, 100.0, 120.0)


def paper_targets(f: float | None = None, sigma: float | None = None):
    """The published class I ranges as observed edges for the calibration.

    Parameters
    ----------
    f : float, optional
        Frequency (Hz) the ranges are assigned to; default
        :data:`~wetgranular.model.published.CLASS1_FREQUENCY` (the study does not give one).
    sigma : float, optional
        Standard uncertainty of each edge (Gamma); default half the step of the published
        last digit (the values are rounded to 0.1, so +- 0.05).

    Returns
    -------
    ObservedEdges
        Four points: lower and upper edge of the class I bands T = 2 and T = 3.

    Examples
    --------
    >>> obs = paper_targets()
    >>> obs.gamma.tolist(), obs.periodicity.tolist(), obs.sigma.tolist()
    ([8.2, 10.2, 10.8, 12.8], [2, 2, 3, 3], [0.05, 0.05, 0.05, 0.05])
    """
    from ..calibration import ObservedEdges
    from ..model.published import CLASS1_FREQUENCY, published

    f = CLASS1_FREQUENCY if f is None else float(f)
    vals, ks, edges, sig = [], [], [], []
    for T, lo, hi in _CLASS1_KEYS:
        for key, edge in ((lo, "lower"), (hi, "upper")):
            v = published(key)
            vals.append(v.value)
            ks.append(T)
            edges.append(edge)
            sig.append(0.5 * v.resolution if sigma is None else float(sigma))
    return ObservedEdges.from_arrays(
        [f] * len(vals), vals, ks, edges, edge_class="I", sigma=[round(x, 12) for x in sig]
    )


def calibrate_to_paper(
    params=None,
    *,
    f: float | None = None,
    sigma: float | None = None,
    bounds: tuple[float, float] | None = None,
    gamma_range: tuple[float, float] = (4.0, 20.0),
    n_scan: int = 17,
):
    """Bridge volume V_b that the published class I ranges imply, with its uncertainty.

    Fits V_b (:func:`wetgranular.calibration.calibrate`) so that the model's class I edges
    of periodicity 2 and 3 at ``f`` match the published ranges (:func:`paper_targets`).

    Parameters
    ----------
    params : Params, optional
        Starting set (Willett rupture); default preset
        :data:`~wetgranular.model.published.CLASS1_SET` (A).
    f : float, optional
        Frequency of the comparison (Hz); default
        :data:`~wetgranular.model.published.CLASS1_FREQUENCY`.
    sigma : float, optional
        Uncertainty of each published edge (Gamma); default +- 0.05, half the rounding step.
    bounds : (float, float), optional
        Search interval of V_b (m^3); default [x0 / 2000, 2 x0] around the starting V_b x0
        (the published ranges lie between the model's default bands and the instant limit;
        the V_b they imply is below the x0 / 20 of :func:`~wetgranular.calibration.calibrate`).
    gamma_range : (float, float)
        Gamma interval scanned for the model edges (dimensionless).
    n_scan : int
        Coarse scan points of the fit.

    Returns
    -------
    CalibrationResult
        The fit; ``uncertainty`` is the larger of the one scaled by the residual variance
        (the misfit between the bands) and the one with ``sigma`` taken as absolute (the
        rounding), so it covers both.

    Examples
    --------
    >>> r = calibrate_to_paper()  # doctest: +SKIP
    >>> f"{r.value:.3g} +- {r.uncertainty:.2g} m^3"  # doctest: +SKIP
    '1.18e-14 +- 2.6e-15 m^3'
    """
    from dataclasses import replace

    from ..calibration import calibrate
    from ..model.presets import preset
    from ..model.published import CLASS1_SET

    p = preset(CLASS1_SET) if params is None else params
    obs = paper_targets(f, sigma)
    x0 = p.V_b
    res = calibrate(
        p,
        obs,
        bounds=(x0 / 2000.0, 2.0 * x0) if bounds is None else bounds,
        gamma_range=gamma_range,
        n_scan=n_scan,
    )
    w = res.residuals / obs.sigma
    w = w[np.isfinite(w)]
    if w.size >= 2 and math.isfinite(res.uncertainty):
        s = math.sqrt(float(np.sum(w**2)) / (w.size - 1))
        if 0 < s < 1:  # the misfit is below the rounding: the rounding decides
            res = replace(res, uncertainty=res.uncertainty / s)
    res = replace(res, options={**res.options, "uncertainty": "max(scaled, absolute sigma)"})
    log.info("reproduce: V_b implied by the paper = %.4g +- %.2g m^3", res.value, res.uncertainty)
    return res


def reproduce(
    out: str | os.PathLike,
    *,
    f_step: float = 0.5,
    gamma_step: float = 0.05,
    presets: tuple[str, ...] = ("A", "B", "C", "D"),
    progress: bool | None = None,
    formats: tuple[str, ...] = ("png", "pdf"),
) -> dict[str, Path]:
    """Write the model figures and ``report.md`` into the folder ``out``.

    Parameters
    ----------
    out : path
        Output folder (created if missing; its parent must exist).
    f_step, gamma_step : float
        Grid steps (Hz, dimensionless) over f 20-120 Hz and Gamma 0-30.
    presets : tuple of str
        Parameter sets of the collapse figure.
    progress : bool, optional
        Progress bars.
    formats : tuple of str
        Figure formats.

    Returns
    -------
    dict
        Name -> written path.

    Raises
    ------
    InputError
        Grid steps whose diagrams do not fit in the free memory, or an ``out`` that is not
        a writable folder.
    """
    from ..base.io import check_output, output_folder, write_text
    from ..base.limits import check_memory

    f_step = to_number("f_step", f_step, low=1e-3, high=100.0, unit="Hz")
    gamma_step = to_number("gamma_step", gamma_step, low=1e-4, high=30.0)
    nf = grid_count("f_step", 20.0, 120.0, f_step, shown=f_step)
    ng = grid_count("gamma_step", 0.0, 30.0, gamma_step, shown=gamma_step)
    check_memory("f_step/gamma_step", 2 * nf * ng * DIAGRAM_BYTES_PER_CELL, what="each diagram")
    check_output(out, "out", folder=True)
    with output_folder(out) as outdir:
        return _reproduce(outdir, f_step, gamma_step, presets, progress, formats, write_text)


def _reproduce(outdir, f_step, gamma_step, presets, progress, formats, write_text):
    import matplotlib.pyplot as plt

    from ..base.io import inner_progress, progress_bar
    from ..model.presets import preset
    from ..model.theory import class1_band_edge, critical_frequency, critical_gamma_tilde
    from ..plotting.diagram import plot_boundaries, plot_collapse, plot_diagram
    from ..plotting.figure import save_figure
    from ..sweep.diagram import diagram, write_dataset
    from ..sweep.regions import boundaries

    f = 20.0 + f_step * np.arange(int(round(100.0 / f_step)) + 1)
    g = gamma_step * np.arange(int(round(30.0 / gamma_step)) + 1)
    written: dict[str, Path] = {}
    results = {}

    def save_all(fig, stem: str, fmts=formats) -> None:
        """Every format asked for (a PNG brings its PDF twin), then close the figure."""
        for fmt in fmts:
            if fmt == "pdf" and "png" in fmts:
                continue  # written as the PNG's twin
            for name in save_figure(fig, outdir / f"{stem}.{fmt}", pdf="pdf" in fmts):
                written[Path(name).name] = Path(name)
        plt.close(fig)

    # steps: one diagram per preset, the instant-rupture diagram, the calibration, its diagram
    bar = progress_bar(len(presets) + 3, progress, "reproduce", "diagram")
    progress = inner_progress(progress)
    for name in presets:
        p = preset(name)
        ds = diagram(p, f, g, progress=progress)
        b = boundaries(ds, params=p)
        results[name] = b
        if name == "A":
            written["diagram_A.nc"] = write_dataset(ds, outdir / "diagram_A.nc")
            art = plot_diagram(
                ds, boundaries=b, title="set A (m = 113 g, H = 10.6 mm), willett rupture"
            )
            save_all(art["fig"], "diagram_A")
        bar.update(1)
    pa = preset("A", rupture="instant")
    dsi = diagram(pa, f, g, progress=progress)
    bar.update(1)
    bi = boundaries(dsi, params=pa)
    art = plot_diagram(dsi, boundaries=bi, title="set A, instant rupture (analytic limit)")
    save_all(art["fig"], "diagram_A_instant")
    art = plot_boundaries(
        results, against="f", title="class II boundaries, sets " + ", ".join(presets)
    )
    save_all(art["fig"], "boundaries_f")
    art = plot_collapse(results)
    save_all(art["fig"], "collapse")
    # the bridge volume the published class I ranges imply, and the diagram it gives
    from ..model.published import CLASS1_SET

    log.info("reproduce: calibrating V_b of set %s to the published class I ranges", CLASS1_SET)
    cal = calibrate_to_paper(preset(CLASS1_SET))
    bar.update(1)
    dsc = diagram(cal.params, f, g, progress=progress)
    bc = boundaries(dsc, params=cal.params)
    bar.update(1)
    bar.close()

    # ------------------------------------------------------------------ report
    pA = preset("A")
    n = pA.n
    lines = [
        "# Model against analytic estimates (model.md section 5)",
        "",
        f"Grid: f = 20..120 Hz step {f_step:g}, Gamma = 0..30 step {gamma_step:g}; edges "
        "refined by bisection to 1e-3 in Gamma. Set A: n = "
        f"{n:.4f}, H - h = {pA.L * 1e3:.4f} mm.",
        "",
        "## Class I bands of set A (Gamma range of the sticking region of periodicity T)",
        "",
        "| T | f (Hz) | model willett | model instant | analytic [Gamma_(T-1), Gamma_T] |",
        "|---|---|---|---|---|",
    ]
    for k in (2, 3):
        lo_a = float(class1_band_edge(k - 1, n))
        hi_a = float(class1_band_edge(k, n))
        rows_w = {r[0]: r for r in _class1_rows(results["A"], k, (20.0, 30.0, 40.0, 60.0))}
        rows_i = {r[0]: r for r in _class1_rows(bi, k, (20.0, 30.0, 40.0, 60.0))}
        for fv in sorted(set(rows_w) | set(rows_i)):
            w = rows_w.get(fv)
            i = rows_i.get(fv)
            ws = "-" if w is None else f"{w[1]:.3f} - {w[2]:.3f}"
            is_ = "-" if i is None else f"{i[1]:.3f} - {i[2]:.3f}"
            lines.append(f"| {k} | {fv:g} | {ws} | {is_} | {lo_a:.3f} - {hi_a:.3f} |")
    lines += [
        "",
        "The analytic upper edge is exact for instant rupture without a lid; the lower part of "
        "each band holds short non-sticking hops (chaotic strips), and the lid cuts the "
        "bands at low Gamma~. With the willett law the bridges delay the departure and the "
        "bands move with f.",
        "",
        "## Onsets of the class II regions",
        "",
        "f_min: lowest frequency at which the class II sticking region of periodicity k "
        "covers at least 0.5 in Gamma; analytic: f_c = T sqrt(g / (8 (H-h))) with T = k + 1, "
        "Gamma~_c = T^2/8.",
        "",
        "| set | k | f_min model (Hz) | f_c analytic (Hz) | Gamma~_c model | Gamma~_c analytic |",
        "|---|---|---|---|---|---|",
    ]
    for name, b in list(results.items()) + [("A (instant)", bi)]:
        pp = b.params
        for k in (2, 3):
            fm, gc = _onset(b, k)
            fca = float(critical_frequency(k + 1, pp.L, pp.gravity))
            gca = float(critical_gamma_tilde(k + 1))
            lines.append(
                f"| {name} | {k} | {_fmt(fm, '.1f')} | {fca:.1f} | {_fmt(gc)} | {gca:.3f} |"
            )
    lines += _paper_lines(results, bi, bc, cal, f_step, gamma_step)
    lines += ["", "Figures: " + ", ".join(sorted(k for k in written if not k.endswith(".nc"))), ""]
    write_text(outdir / "report.md", "\n".join(lines))
    written["report.md"] = outdir / "report.md"
    return written


def _lid_at(b, fv: float) -> float:
    """The model's lid line of ``b`` at the frequency ``fv`` (inf where it has none)."""
    ok = np.isfinite(b.lid_gamma_model)
    if not ok.any():
        return math.inf
    return float(np.interp(fv, b.lid_f[ok], b.lid_gamma_model[ok]))


def _band(b, T: int, fv: float, gamma_step: float) -> tuple[float, float, bool] | None:
    """Class I band (low, high, cut by the lid) of periodicity T of ``b`` at ``fv``."""
    rows = _class1_rows(b, T, (fv,))
    if not rows:
        return None
    _, lo, hi = rows[0]
    return lo, hi, hi >= _lid_at(b, fv) - 2.0 * gamma_step


def _paper_lines(results, bi, bc, cal, f_step: float, gamma_step: float) -> list[str]:
    """The section of report.md with the published values beside the model's."""
    from ..model.presets import preset
    from ..model.published import CLASS1_FREQUENCY, CLASS1_SET, PAPER, published
    from ..model.theory import critical_frequency, critical_gamma_tilde, lid_gamma

    fref = CLASS1_FREQUENCY
    ref = results.get(CLASS1_SET)
    pa = preset(CLASS1_SET)
    lines = [
        "",
        "## The paper side by side",
        "",
        f"Published values: {PAPER}, as collected in `wetgranular.model.published` (one table: "
        "value, unit, rounding step, source). diff = model - paper. The paper rounds h to "
        "0.1 mm, Phi to 0.01 and Gamma, Gamma~ to 0.1: a difference below half that step is "
        "rounding.",
        "",
        "### Sets A-D: layer thickness and filling fraction",
        "",
        "| set | h model (mm) | h paper (mm) | diff (mm) | Phi model | Phi paper | diff |",
        "|---|---|---|---|---|---|---|",
    ]
    for name in ("A", "B", "C", "D"):
        p = preset(name)
        h, phi = published(f"h/{name}"), published(f"filling_fraction/{name}")
        hm = p.h * 1e3
        lines.append(
            f"| {name} | {hm:.3f} | {_pv(h)} | {hm - h.value:+.3f} | "
            f"{p.filling_fraction:.4f} | {_pv(phi)} | {p.filling_fraction - phi.value:+.4f} |"
        )
    lines += [
        "",
        f"### Lid line at the critical frequency (set {CLASS1_SET})",
        "",
        "Gamma_lid(f_c) = sqrt(8 pi^2 f_c^2 (H-h)/g + (n+1)^2) at f_c = T sqrt(g / (8 (H-h))), "
        f"i.e. sqrt(pi^2 T^2 + (n+1)^2), with the package's n = {pa.n:.4f}.",
        "",
        "| T | f_c (Hz) | Gamma model | Gamma paper | diff |",
        "|---|---|---|---|---|",
    ]
    for T in (2, 3):
        v = published(f"gamma_lid_fc/T{T}")
        fc = float(critical_frequency(T, pa.L, pa.gravity))
        gm = float(lid_gamma(fc, pa.L, pa.n, pa.gravity))
        lines.append(f"| {T} | {fc:.2f} | {gm:.3f} | {_pv(v)} | {gm - v.value:+.3f} |")

    # class I bands at the reference frequency
    lines += [
        "",
        f"### Class I bands (set {CLASS1_SET})",
        "",
        "The study quotes its numerical class I ranges without the frequency they were read "
        f"at. They are compared here at f = {fref:g} Hz (`wetgranular.model.published."
        "CLASS1_FREQUENCY`, a choice of this package: a frequency the table above already "
        "uses, and one at which both bands lie below the lid line). Model: the sticking "
        "class I region of the diagram, edges refined to 1e-3.",
        "",
        "| T | edge | paper | model willett | diff | model willett, calibrated V_b | diff "
        "| model instant | diff |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for T, klo, khi in _CLASS1_KEYS:
        bands = [_band(b, T, fref, gamma_step) if b is not None else None for b in (ref, bc, bi)]
        for j, (key, edge) in enumerate(((klo, "lower"), (khi, "upper"))):
            pub = published(key)
            v = pub.value
            cells = []
            for band in bands:
                m = None if band is None else band[j]
                cells += [_fmt(m), _diff(m, v)]
            lines.append(f"| {T} | {edge} | {_pv(pub)} | " + " | ".join(cells) + " |")

    # drift with f: default and calibrated bridge volume
    diffs = {"default": [], "calibrated": []}
    drift_rows = []
    for T, klo, khi in _CLASS1_KEYS:
        plo, phi_ = published(klo).value, published(khi).value
        for fv in DRIFT_FREQUENCIES:
            cells = []
            for tag, b in (("default", ref), ("calibrated", bc)):
                band = None if b is None else _band(b, T, fv, gamma_step)
                if band is None:
                    cells += ["-", "-"]
                    continue
                lo, hi, cut = band
                mark = " (lid)" if cut else ""
                cells += [f"{lo:.3f} - {hi:.3f}{mark}", f"{lo - plo:+.3f} / {hi - phi_:+.3f}"]
                diffs[tag].append((T, fv, lo - plo, None if cut else hi - phi_))
            drift_rows.append(f"| {T} | {fv:g} | " + " | ".join(cells) + " |")

    def span(tag: str, at: float | None = None) -> str:
        d = [
            x
            for _, fv, lo, hi in diffs[tag]
            for x in (lo, hi)
            if x is not None and (at is None or fv == at)
        ]
        return f"{min(d):+.2f} to {max(d):+.2f}" if d else "-"

    def drift(tag: str, T: int) -> str:
        d = [(fv, lo) for t, fv, lo, _ in diffs[tag] if t == T]
        if len(d) < 2:
            return f"T = {T}: -"
        (f0, l0), (f1, l1) = d[0], d[-1]
        plo = published(f"class1_low/T{T}").value
        return (
            f"T = {T}: lower edge {plo + l0:.3f} at {f0:g} Hz, {plo + l1:.3f} at {f1:g} Hz "
            f"({l1 - l0:+.3f})"
        )

    fr = f"{DRIFT_FREQUENCIES[0]:g}-{DRIFT_FREQUENCIES[-1]:g} Hz"
    lines += [
        "",
        f"With the default bridge volume (V_b = {pa.V_b:.4g} m^3 = 2 W V_p / N_b) the "
        f"model's class I bands differ from the published ranges by {span('default', fref)} "
        f"(model - paper) at {fref:g} Hz and by {span('default')} over f = {fr}: they drift "
        f"with f under Willett rupture ({drift('default', 2)}; {drift('default', 3)}), while "
        "with instant rupture they are independent of f and lie below the published ranges.",
        "",
        "Edges marked (lid) end at the model's lid line: their upper edge is cut by the lid "
        "and not counted in the differences quoted.",
        "",
        "| T | f (Hz) | model willett | diff lower / upper | model willett, calibrated V_b "
        "| diff lower / upper |",
        "|---|---|---|---|---|---|",
        *drift_rows,
        "",
        f"With the calibrated V_b (below) the differences are {span('calibrated', fref)} at "
        f"{fref:g} Hz and {span('calibrated')} over f = {fr} ({drift('calibrated', 2)}; "
        f"{drift('calibrated', 3)}): the drift remains, so the V_b the published ranges imply "
        "depends on the frequency they are assigned to.",
    ]

    # the calibration
    o = cal.observed
    sigma = float(o.sigma[0])
    lines += [
        "",
        "### The bridge volume the published class I ranges imply",
        "",
        "`apps.reproduce.calibrate_to_paper`: `wetgranular.calibration.calibrate` fits "
        f"V_b of set {CLASS1_SET} so that the model's class I edges of periodicity 2 and 3 at "
        f"{float(o.f[0]):g} Hz (attractor periodicity and no lid contact, the calibration's "
        "model edge) match the four published edges. Each published edge has the "
        f"uncertainty sigma = {sigma:g}, half the step of its last digit (the values are "
        "rounded to 0.1; the Gamma step of the study's own grid is not known here). The "
        "quoted uncertainty is the larger of the calibration's standard uncertainty scaled by "
        "the residual variance (the misfit between the two bands) and the one with sigma "
        "taken as absolute (the rounding alone).",
        "",
        f"**V_b = {cal.value:.4g} +- {cal.uncertainty:.2g} m^3** "
        f"({cal.value / pa.V_b:.4g} x the default {pa.V_b:.4g} m^3; rupture distance "
        f"s_c = {cal.params.s_c * 1e6:.2f} um against {pa.s_c * 1e6:.2f} um), rms residual "
        f"{cal.rms:.3f}, {cal.n_evaluations} model evaluations"
        + ("; **the fit is at a bound of the search interval**" if cal.at_bound else "")
        + ".",
        "",
        "| T | edge | paper | model at the fit | residual | residual / sigma |",
        "|---|---|---|---|---|---|",
    ]
    for i in range(len(o)):
        r = float(cal.residuals[i])
        lines.append(
            f"| {int(o.periodicity[i])} | {o.edge[i]} | {float(o.gamma[i]):.1f} | "
            f"{_fmt(float(cal.model_gamma[i]))} | {_fmt(r, '+.3f')} | {_fmt(r / sigma, '+.2f')} |"
        )

    # onsets
    lines += [
        "",
        "### Onsets Gamma~_c of the class II regions",
        "",
        "The study's numerical onsets hold for every set (they collapse against Gamma~); the "
        "calibrated row is set A with the calibrated V_b. The model's Gamma~_c = f_min^2 (H-h)/g "
        "moves in steps of the frequency grid; the column step is the change of Gamma~ from "
        "f_min to f_min + f_step, the resolution of the model's value. Analytic: T^2/8 of "
        "model.md section 5 against the study's T^2/8 printed to one decimal.",
        "",
        "| set | k | T | Gamma~_c model | step | Gamma~_c paper | diff | T^2/8 | T^2/8 paper "
        "| diff |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    rows = [(n, b) for n, b in results.items()]
    rows.insert(1 if CLASS1_SET in results else 0, (f"{CLASS1_SET}, calibrated V_b", bc))
    rows.append((f"{CLASS1_SET} (instant)", bi))
    for name, b in rows:
        for k in (2, 3):
            fm, gc = _onset(b, k)
            pp = b.params
            step = None if fm is None else ((fm + f_step) ** 2 - fm**2) * pp.L / pp.gravity
            pv = published(f"gamma_tilde_c/k{k}")
            ga = float(critical_gamma_tilde(k + 1))
            pav = published(f"gamma_tilde_c_analytic/T{k + 1}")
            lines.append(
                f"| {name} | {k} | {k + 1} | {_fmt(gc)} | {_fmt(step)} | {_pv(pv)} | "
                f"{_diff(gc, pv.value)} | "
                f"{ga:.3f} | {_pv(pav)} | {ga - pav.value:+.3f} |"
            )
    pred = [_onset(bc, k) for k in (2, 3)]
    dflt = [_onset(ref, k) if ref is not None else (None, None) for k in (2, 3)]
    moved = [
        None if a[0] is None or b[0] is None else abs(a[0] - b[0])
        for a, b in zip(pred, dflt, strict=True)
    ]
    how = (
        "the calibration moves them by less than one frequency step"
        if all(m is not None and m < 0.5 * f_step for m in moved)
        else "f_min moves by "
        + " and ".join(f"{_fmt(m, 'g')} Hz" if m is not None else "-" for m in moved)
    )
    lines += [
        "",
        f"The calibrated set (V_b = {cal.value:.4g} m^3) predicts Gamma~_c = {_fmt(pred[0][1])} "
        f"(k = 2) and {_fmt(pred[1][1])} (k = 3), against {_fmt(dflt[0][1])} and "
        f"{_fmt(dflt[1][1])} with the default V_b and {_pv(published('gamma_tilde_c/k2'))} and "
        f"{_pv(published('gamma_tilde_c/k3'))} published: {how}.",
    ]
    return lines
