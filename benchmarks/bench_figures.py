"""Writing a diagram figure (PNG at 300 dpi plus its PDF): 8-bit cells against float cells.

The diagrams draw one colour per cell with :func:`wetgranular.plotting.figure.cell_image`,
which makes the colours 8-bit once per cell; given the float colours (the figures before)
matplotlib converts every pixel of the resampled image at every draw.  Both are timed in the
same run on the same figure (preset A, f 20:120:0.5 x Gamma 0:30:0.05, the README's main
job, computed first), in CPU time; prints the medians and their ratio.

Run: ``python benchmarks/bench_figures.py [--repeat 7]``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

import wetgranular as wg
from wetgranular.plotting.diagram import plot_diagram
from wetgranular.plotting.figure import close_figure, save_figure


def _cpu(fn) -> float:
    t = time.process_time()
    fn()
    return time.process_time() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    ds = wg.diagram(wg.preset("A"), np.arange(20.0, 120.25, 0.5), np.arange(0.0, 30.025, 0.05))
    art = plot_diagram(ds)
    fig, image = art["fig"], art["image"]
    bytes_cells = image.get_array()
    float_cells = bytes_cells.astype(float) / 255.0  # the same colours, as floats
    times: dict[str, list[float]] = {"8-bit cells": [], "float cells": []}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "d.png"
        for _ in range(args.repeat):  # interleaved: the machine's noise hits both alike
            image.set_data(bytes_cells)
            times["8-bit cells"].append(_cpu(lambda: save_figure(fig, out)))
            image.set_data(float_cells)
            times["float cells"].append(_cpu(lambda: save_figure(fig, out)))
    close_figure(fig)
    med = {k: statistics.median(v) for k, v in times.items()}
    for k, v in med.items():
        print(f"{k:12s} PNG + PDF: {v:.3f} s CPU (median of {args.repeat})")
    print(f"ratio float / 8-bit: {med['float cells'] / med['8-bit cells']:.2f}")


if __name__ == "__main__":
    main()
