"""Every model figure of the original study, plus a report of model against analytic values.

:func:`reproduce` writes into a folder:

* ``diagram_A.png/.pdf`` and ``diagram_A.nc`` — periodicity diagram of set A (willett rupture);
* ``diagram_A_instant.png`` — the same with instant rupture (the analytic limit);
* ``boundaries_f.png/.pdf`` — class II period-2 and -3 boundaries of sets A-D against f;
* ``collapse.png/.pdf`` — the same against f and against Gamma~ = f^2 (H-h)/g;
* ``report.md`` — class I Gamma ranges, onsets f_min and Gamma~_c of periodicity 2 and 3 from
  the model next to the analytic estimates of model.md section 5.
"""

from __future__ import annotations

import logging
import math
import os
from pathlib import Path

import numpy as np

from .errors import grid_count, to_number
from .sweep.blocks import DIAGRAM_BYTES_PER_CELL

log = logging.getLogger(__name__)

__all__ = ["reproduce"]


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
    """
    from ._io import check_output, output_folder, write_text
    from ._limits import check_memory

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

    from .plotting.diagram import plot_boundaries, plot_collapse, plot_diagram
    from .plotting.style import save_figure
    from .presets import preset
    from .regions import boundaries
    from .sweep import diagram, write_dataset
    from .theory import class1_band_edge, critical_frequency, critical_gamma_tilde

    f = 20.0 + f_step * np.arange(int(round(100.0 / f_step)) + 1)
    g = gamma_step * np.arange(int(round(30.0 / gamma_step)) + 1)
    written: dict[str, Path] = {}
    results = {}
    for name in presets:
        p = preset(name)
        ds = diagram(p, f, g, progress=progress)
        b = boundaries(ds, params=p)
        results[name] = b
        if name == "A":
            written["diagram_A.nc"] = write_dataset(ds, outdir / "diagram_A.nc")
            art = plot_diagram(ds, boundaries=b)
            art["ax"].set_title("set A (m = 113 g, H = 10.6 mm), willett rupture")
            for fmt in formats:
                written[f"diagram_A.{fmt}"] = save_figure(art["fig"], outdir / f"diagram_A.{fmt}")
            plt.close(art["fig"])
    pa = preset("A", rupture="instant")
    dsi = diagram(pa, f, g, progress=progress)
    bi = boundaries(dsi, params=pa)
    art = plot_diagram(dsi, boundaries=bi)
    art["ax"].set_title("set A, instant rupture (analytic limit)")
    written["diagram_A_instant.png"] = save_figure(art["fig"], outdir / "diagram_A_instant.png")
    plt.close(art["fig"])
    art = plot_boundaries(results, against="f")
    art["ax"].set_title("class II boundaries, sets " + ", ".join(presets))
    for fmt in formats:
        written[f"boundaries_f.{fmt}"] = save_figure(art["fig"], outdir / f"boundaries_f.{fmt}")
    plt.close(art["fig"])
    art = plot_collapse(results)
    for fmt in formats:
        written[f"collapse.{fmt}"] = save_figure(art["fig"], outdir / f"collapse.{fmt}")
    plt.close(art["fig"])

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
    lines += ["", "Figures: " + ", ".join(sorted(k for k in written if not k.endswith(".nc"))), ""]
    write_text(outdir / "report.md", "\n".join(lines))
    written["report.md"] = outdir / "report.md"
    return written
