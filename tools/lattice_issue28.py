"""Measurements 1-3 of issue 28 on the lattice with mass transport (docs/lattice.md section 6b).

Each measurement writes ``docs/figures/lattice28_<name>.json`` and ``.png``.  Preset A, the
default lattice (mechanism ``transport``) unless an option says otherwise.  Run each one
through the CPU queue with one numba thread, e.g.::

    NUMBA_NUM_THREADS=1 /work/bin/heavy python tools/lattice_issue28.py nu
    NUMBA_NUM_THREADS=1 /work/bin/heavy python tools/lattice_issue28.py lid
    NUMBA_NUM_THREADS=1 /work/bin/heavy python tools/lattice_issue28.py p2
    NUMBA_NUM_THREADS=1 /work/bin/heavy python tools/lattice_issue28.py p3

``--size`` and ``--cycles`` override the sizes given below (the defaults keep the whole
campaign near one CPU hour on the shared machine); ``--out`` the folder.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

import wetgranular as wg
from wetgranular.lattice import LatticeParams, run_lattice
from wetgranular.lattice.analysis import (
    analyse,
    domain_sizes,
    kink_swing,
    mean_kink_position,
    planted_contrast,
)
from wetgranular.lattice.sweep import gamma_sweep
from wetgranular.plotting.figure import close_figure, new_figure, save_figure

P = wg.preset("A")


def _save(fig, out: Path, name: str, data: dict) -> None:
    out.mkdir(parents=True, exist_ok=True)
    try:
        save_figure(fig, out / f"lattice28_{name}.png")
    finally:
        close_figure(fig)
    (out / f"lattice28_{name}.json").write_text(json.dumps(data, indent=1, default=float))
    print(f"wrote {out / f'lattice28_{name}.png'} and .json")


def planted_kink(size: int, shift: float) -> np.ndarray:
    """Hold times (cycles): 0 for x < 0, ``shift`` for x >= 0 (a straight kink along y)."""
    a = 2.0 / size
    x = (np.arange(size) + 0.5) * a - 1.0
    return np.where(x[None, :] >= 0.0, shift, 0.0) * np.ones((size, 1))


def _variant(a) -> dict:
    """LatticeParams fields of the command line's mechanism variant."""
    kw: dict = {}
    if a.mechanism:
        kw["mechanism"] = a.mechanism
    if a.nu is not None:
        kw["agitated_packing_fraction"] = a.nu
    return kw


def _suffix(a) -> str:
    v = _variant(a)
    return "".join(f"_{k.split('_')[0]}{val}" for k, val in sorted(v.items()))


def _tag(a) -> str:
    v = _variant(a)
    return "(" + ", ".join(f"{k}={val}" for k, val in v.items()) + ")" if v else ""


# ---------------------------------------------------------------------------- variants
def cmd_nu(a) -> None:
    """Planted period-2 kink at 50 Hz / 17.3: swing and drift against the agitated nu."""
    nus = [0.5, 0.3, 0.2, 0.15, 0.13, 0.12, 0.11, 0.1, 0.05]
    size, cycles = a.size or 48, a.cycles or 120
    rows = []
    runs = {}
    for nu in nus:
        lp = LatticeParams(size=size, agitated_packing_fraction=nu)
        r = run_lattice(P, 50.0, 17.3, lp, cycles=cycles, init="kink", k=2)
        x = mean_kink_position(r.strobe_grid())
        sw = kink_swing(x[cycles // 2 :])
        sp = lp.spacing(P)
        rows.append(
            {
                "nu": nu,
                "swing_m": sw["swing"] * sp,
                "swing_bead_diameters": sw["swing"] * sp / P.bead_diameter,
                "drift_m_per_cycle": sw["drift"] * sp,
                "drift_error_m_per_cycle": sw["drift_error"] * sp,
                "mass_min": float(r.state.w.min()),
                "mass_max": float(r.state.w.max()),
                "mass_sum_error": float(r.state.w.sum() - r.state.w.size),
                "cpu_s": r.wall_time,
            }
        )
        runs[nu] = x * sp * 1e3
        print(rows[-1], flush=True)
    fig, ax = new_figure((7.0, 2.8), 1, 2, layout="constrained")
    for nu in nus:
        ax[0].plot(runs[nu] - np.nanmean(runs[nu][:4]), lw=0.8, label=f"nu={nu:g}")
    ax[0].set_xlabel("cycle")
    ax[0].set_ylabel("kink position - start (mm)")
    ax[0].legend(fontsize=6)
    ax[1].semilogy(nus, [max(r["swing_bead_diameters"], 1e-4) for r in rows], "o-")
    ax[1].axhline(1.0, color="k", lw=0.6, ls=":")
    ax[1].set_xlabel("agitated volume fraction nu")
    ax[1].set_ylabel("kink swing (bead diameters)")
    fig.suptitle(f"planted kink, 50 Hz, Gamma 17.3, {size}x{size}, {cycles} cycles", fontsize=8)
    _save(fig, Path(a.out), "nu", {"size": size, "cycles": cycles, "rows": rows})


# ---------------------------------------------------------------------------- 1: the lid
def cmd_lid(a) -> None:
    """Planted kinks across the lid line at 50 and 70 Hz: decay (class I), persist (II)."""
    lines = {50.0: [10.0, 11.5, 13.0, 14.0, 15.0, 16.0, 17.3, 18.5],
             70.0: [14.0, 16.0, 18.0, 19.0, 20.0, 21.0, 22.0, 24.0]}  # fmt: skip
    size, cycles = a.size or 48, a.cycles or 150
    rows = []
    curves = {}
    for f, gs in lines.items():
        for g in gs:
            pt = wg.periodicity(P, f, g)
            per = pt.attractor_period or 1
            shift = 1.0 if per >= 2 else 0.5
            lp = LatticeParams(size=size, **_variant(a))
            r = run_lattice(P, f, g, lp, cycles=cycles, init=planted_kink(size, shift), k=per)
            con = planted_contrast(r, max(per, 2))
            st = np.asarray(r.strobe[-max(per, 2) :], dtype=float)
            spread = float(np.max(np.std(st, axis=1))) / P.L
            # the same point from random phases of the period-p orbit
            rp = run_lattice(P, f, g, lp, cycles=cycles, init="phases", k=max(per, 2), seed=1)
            sp_ = np.asarray(rp.strobe[-max(per, 2) :], dtype=float)
            spread_p = float(np.max(np.std(sp_, axis=1))) / P.L
            ds_p = float(domain_sizes(rp, max(per, 2), [cycles - 1])[0])
            rows.append(
                {
                    "f_hz": f,
                    "gamma": g,
                    "model_period": pt.attractor_period,
                    "model_class": pt.orbit_class,
                    "plant_shift_cycles": shift,
                    "contrast_start": float(con[max(per, 2) + 1]),
                    "contrast_end": float(con[-1]),
                    "spread_end_over_L": spread,
                    "mass_range_end": float(np.ptp(r.state.w)),
                    "phases_spread_end_over_L": spread_p,
                    "phases_domain_size_end_m": ds_p,
                    "cpu_s": r.wall_time + rp.wall_time,
                }
            )
            curves[(f, g)] = con
            print(rows[-1], flush=True)
    fig, ax = new_figure((7.0, 2.9), 1, 2, layout="constrained")
    for j, f in enumerate(lines):
        rr = [r for r in rows if r["f_hz"] == f]
        g = [r["gamma"] for r in rr]
        ax[j].semilogy(
            g, [max(r["spread_end_over_L"], 1e-9) for r in rr], "o-", label="planted kink"
        )
        ax[j].semilogy(g, [max(r["phases_spread_end_over_L"], 1e-9) for r in rr], "s--",
                       label="random phases")  # fmt: skip
        for r in rr:
            ax[j].annotate(f"{r['model_period']}{r['model_class']}", (r["gamma"],
                           max(r["spread_end_over_L"], 1e-9)), fontsize=6,
                           textcoords="offset points", xytext=(2, 4))  # fmt: skip
        lid = min(r["gamma"] for r in rr if r["model_class"] == "II")
        ax[j].axvline(lid - 0.5, color="k", lw=0.6, ls=":")
        ax[j].set_xlabel("\u0393")
        ax[j].set_ylabel("height spread after the run / (H - h)")
        ax[j].set_title(f"{f:g} Hz, {cycles} cycles (dotted: lid line)", fontsize=7)
        ax[j].legend(fontsize=6)
    fig.suptitle(f"planted kinks across the lid line, {size}x{size} {_tag(a)}", fontsize=8)
    _save(fig, Path(a.out), "lid" + _suffix(a), {"size": size, "cycles": cycles, "rows": rows,
                                                 "variant": _variant(a)})  # fmt: skip


# ---------------------------------------------------------------------------- 2: period 2
def cmd_p2(a) -> None:
    """Random phases at 50 Hz / 17.3: domain size over time; a planted kink's swing."""
    size, cycles = a.size or 64, a.cycles or 500
    lp = LatticeParams(size=size, **_variant(a))
    t0 = time.process_time()
    r = run_lattice(P, 50.0, 17.3, lp, cycles=cycles, init="phases", k=2, seed=1)
    cyc = np.arange(9, cycles, 10)
    ds = domain_sizes(r, 2, cyc)
    s = analyse(r, 2)
    late = cyc >= cycles // 2
    fin = np.isfinite(ds) & late
    if fin.sum() >= 3:
        (slope, icpt), cov = np.polyfit(np.log(cyc[fin]), np.log(ds[fin]), 1, cov=True)
        growth = {"exponent": float(slope), "exponent_error": float(math.sqrt(cov[0, 0]))}
    else:
        growth = {"exponent": float("nan"), "exponent_error": float("nan")}
    rk = run_lattice(P, 50.0, 17.3, lp, cycles=cycles, init="kink", k=2)
    x = mean_kink_position(rk.strobe_grid())
    sw = kink_swing(x[cycles // 2 :])
    sp = lp.spacing(P)
    data = {
        "size": size,
        "cycles": cycles,
        "spacing_m": sp,
        "domain_size_m": {int(c): float(d) for c, d in zip(cyc, ds, strict=True)},
        "late_growth": growth,
        "late_mean_domain_size_m": float(np.mean(ds[fin])) if fin.any() else float("inf"),
        "late_rel_std_domain_size": float(np.std(ds[fin]) / np.mean(ds[fin]))
        if fin.any()
        else float("nan"),
        "n_domains_end": s["n_domains"],
        "column_period_histogram": s["column_period_histogram"],
        "kink_swing_m": sw["swing"] * sp,
        "kink_swing_bead_diameters": sw["swing"] * sp / P.bead_diameter,
        "kink_drift_m_per_cycle": sw["drift"] * sp,
        "kink_drift_error_m_per_cycle": sw["drift_error"] * sp,
        "kink_mean_step_m": sw["mean_step"] * sp,
        "mass_range_end": float(np.ptp(r.state.w)),
        "cpu_s": time.process_time() - t0,
    }
    print({k: v for k, v in data.items() if k != "domain_size_m"}, flush=True)
    fig, ax = new_figure((7.0, 2.5), 1, 4, layout="constrained")
    g = r.strobe_grid()
    R = P.container_radius * 100
    ext = (-R, R, -R, R)
    for j, c in enumerate((cycles - 2, cycles - 1)):
        ax[j].imshow(g[c] * 1e3, origin="lower", extent=ext, cmap="gray")
        ax[j].set_title(f"cycle {c}: height (mm)", fontsize=7)
    ax[2].loglog(cyc, np.where(np.isfinite(ds), ds, np.nan) * 1e3, ".-")
    ax[2].axvline(cycles // 2, color="k", lw=0.5, ls=":")
    ax[2].set_xlabel("cycle")
    ax[2].set_ylabel("domain size (mm)")
    ax[2].set_title(f"late exponent {growth['exponent']:.2f}", fontsize=7)
    xx = (x - np.nanmean(x)) * sp / P.bead_diameter
    ax[3].plot(np.arange(x.size), xx, lw=0.6)
    ax[3].set_xlabel("cycle")
    ax[3].set_ylabel("planted kink position (d)")
    ax[3].set_title(f"swing {data['kink_swing_bead_diameters']:.2f} d", fontsize=7)
    fig.suptitle(
        f"50 Hz, Gamma 17.3, {size}x{size}, random phases / planted kink {_tag(a)}", fontsize=8
    )
    _save(fig, Path(a.out), "p2" + _suffix(a), data)


# ---------------------------------------------------------------------------- 3: period 3
def _fit(g: np.ndarray, y: np.ndarray) -> dict:
    ok = np.isfinite(y)
    if ok.sum() < 3:
        return {"n": int(ok.sum())}
    (slope, icpt), cov = np.polyfit(g[ok], y[ok], 1, cov=True)
    return {
        "slope_hz": float(slope),
        "slope_error_hz": float(math.sqrt(cov[0, 0])),
        "intercept_hz": float(icpt),
        "intercept_error_hz": float(math.sqrt(cov[1, 1])),
        "n": int(ok.sum()),
    }


def cmd_p3(a) -> None:
    """Rotation frequency against Gamma at 70 Hz (three-sector start and random phases)."""
    gs = np.array([21.0, 21.75, 22.5, 23.25, 24.0, 24.75, 25.5])  # all period 3, class II
    size, cycles = a.size or 48, a.cycles or 300
    lp = LatticeParams(size=size, **_variant(a))
    data = {"size": size, "cycles": cycles, "gammas": gs.tolist(), "variant": _variant(a)}
    fig, ax = new_figure((7.0, 2.9), 1, 2, layout="constrained")
    for init in ("spiral", "phases"):
        rows = gamma_sweep(P, 70.0, gs, lp, cycles=cycles, init=init, k=3, seed=1)
        rot = np.array([r["rotation_frequency_hz"] for r in rows], dtype=float)
        data[init] = {
            "rows": [
                {k: v for k, v in r.items() if k != "rotation_frequencies_per_cycle"} for r in rows
            ],  # fmt: skip
            "fit": _fit(gs, rot),
        }
        print(init, [(r["gamma"], r["model_period"], r["model_class"], r["n_tips"],
                      r["rotation_frequency_hz"], r["locked_fraction"]) for r in rows],
              data[init]["fit"], flush=True)  # fmt: skip
        ax[0].plot(gs, rot, "o-", label=init)
        ax[1].plot(gs, [r["n_tips"] for r in rows], "s-", label=init)
    ax[0].axhline(0.0, color="k", lw=0.5)
    ax[0].set_xlabel("\u0393")
    ax[0].set_ylabel("rotation frequency (Hz, + ccw)")
    ax[0].legend(fontsize=6)
    ax[1].set_xlabel("\u0393")
    ax[1].set_ylabel("phase singularities (tips)")
    fig.suptitle(f"70 Hz, {size}x{size}, {cycles} cycles, tip tracker {_tag(a)}", fontsize=8)
    _save(fig, Path(a.out), "p3" + _suffix(a), data)


def main() -> None:
    """Parse the command line and run one measurement."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("nu", "lid", "p2", "p3"))
    ap.add_argument("--size", type=int, default=None)
    ap.add_argument("--cycles", type=int, default=None)
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--mechanism", default=None, help="transport (default) or columns")
    ap.add_argument("--nu", type=float, default=None, help="agitated packing fraction")
    a = ap.parse_args()
    t = time.process_time()
    {"nu": cmd_nu, "lid": cmd_lid, "p2": cmd_p2, "p3": cmd_p3}[a.what](a)
    print(f"{a.what}: {time.process_time() - t:.1f} s CPU")


if __name__ == "__main__":
    main()
