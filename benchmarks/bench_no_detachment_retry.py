"""Cost of the no_detachment retry from the other bottom window starts (Fourier drives).

On f 20:120:2 Hz x Gamma 0:30:0.2 (51 x 151 cells, one numba thread) every cell is
classified from rest at phase 0 twice in one jitted loop, in the same run: with
``core.bounce.classify_own_c`` (the start's own attractor: the classifier before the retry)
and with ``classify_from_c`` (the point's label: a ``no_detachment`` from rest on a drive
with several bottom windows per period is tried again from each window start the held cycle
did not try).  Prints the CPU medians, their ratio, and the cells whose label changed.

Run: ``python benchmarks/bench_no_detachment_retry.py [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import collections
import time

import numba
import numpy as np

import wetgranular as wg
from wetgranular.core.bounce import STATE_CODES, STUCK, classify_from_c, classify_own_c
from wetgranular.core.drive import head_row
from wetgranular.model.point import kernel_args

DRIVES = ("3:0.5:49deg", "3:0.330:174.8deg,1/2:0.220:4.4deg")


@numba.njit
def _run(K, ok, retry):
    state = np.full(K.shape[0], -1, dtype=np.int64)
    period = np.full(K.shape[0], -1, dtype=np.int64)
    for i in range(K.shape[0]):
        if not ok[i]:
            continue
        if retry:
            r = classify_from_c(head_row(K, i), K[i], np.int64(STUCK), np.int64(0), 0.0, 0.0, 0.0)
        else:
            r = classify_own_c(head_row(K, i), K[i], np.int64(STUCK), np.int64(0), 0.0, 0.0, 0.0)
        state[i] = r[0]
        period[i] = r[2]
    return state, period


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    f = np.arange(20.0, 120.0 + 1e-9, 2.0)
    g = np.arange(0.0, 30.0 + 1e-9, 0.2)
    F, G = np.meshgrid(f, g, indexing="ij")
    for drive in DRIVES:
        for preset in ("A", "B"):
            p = wg.preset(preset, drive=drive)
            K, ok = kernel_args(p, F.ravel(), G.ravel())
            _run(K[:2], ok[:2], False)
            _run(K[:2], ok[:2], True)
            ts = {False: [], True: []}
            out = {}
            for _ in range(args.repeat):
                for retry in (False, True):
                    t0 = time.process_time()
                    out[retry] = _run(K, ok, retry)
                    ts[retry].append(time.process_time() - t0)
            t0, t1 = np.median(ts[False]), np.median(ts[True])
            (s0, p0), (s1, p1) = out[False], out[True]
            ch = (s0 != s1) | (p0 != p1)
            kinds = collections.Counter(
                (STATE_CODES[a], STATE_CODES[b], int(q)) for a, b, q in zip(s0[ch], s1[ch], p1[ch])
            )
            print(
                f"preset {preset} drive {drive}: CPU own start {t0:.3f} s, with retry {t1:.3f} s, "
                f"ratio {t1 / t0:.3f}; changed {int(ch.sum())} of "
                f"{int((s0 == 0).sum())} no_detachment cells: {dict(kinds)}"
            )


if __name__ == "__main__":
    main()
