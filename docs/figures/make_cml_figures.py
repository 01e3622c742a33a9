"""Measurements of docs/lattice.md, "Coupled-map route" and "Read by the lab's tools" (issue 28).

    NUMBA_NUM_THREADS=1 /work/bin/heavy python docs/figures/make_cml_figures.py \
        m1|m2|m3|m4|m5|m5b|scan|all

Writes docs/figures/cml_<m>.json and cml_<m>*.png.  Small lattices (24-48 sites across),
preset A; every number in the docs section comes from these files.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import wetgranular as wg
from wetgranular.lattice import LatticeParams, run_lattice
from wetgranular.lattice.analysis import (
    analyse,
    column_periods,
    mean_kink_position,
    order_parameter,
)
from wetgranular.lattice.cml import run_cml
from wetgranular.lattice.readout import movie_from_run, read_back
from wetgranular.patterns.analysis import front_length, label_domains

HERE = Path(__file__).resolve().parent
P = wg.preset("A")
KEYS = (
    "k",
    "column_period_histogram",
    "locked_fraction",
    "uniform",
    "n_domains",
    "kink_length_per_area_per_m",
    "defects_three_phases",
    "n_tips",
    "rotation_frequency_hz",
    "rotation_frequency_per_cycle",
    "mean_front_speed_m_per_s",
)


def _clean(x):
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def _save(name, obj):
    (HERE / f"cml_{name}.json").write_text(json.dumps(_clean(obj), indent=1))


def _summary(run, k=None):
    s = analyse(run, k)
    return {key: s[key] for key in KEYS}


def _front_series(run, k, every=None):
    """Kink length (lattice spacings) of the domain labels every ``every`` cycles."""
    grid = run.strobe_grid()
    mask = np.isfinite(grid[0])
    every = every or k
    cs, fl = [], []
    for c in range(2 * k - 1, grid.shape[0], every):
        A = order_parameter(grid, c, k)
        fl.append(front_length(label_domains(A, k, mask=mask), 1.0))
        cs.append(c)
    return np.array(cs), np.array(fl), float(np.count_nonzero(mask))


def _kink_track(run):
    """Mean kink position per cycle (spacings), its swing and its drift."""
    x = mean_kink_position(run.strobe_grid())
    ok = np.isfinite(x)
    half = len(x) // 2
    xs = x[half:]
    c = np.arange(len(x))[half:]
    good = np.isfinite(xs)
    swing = float(np.nanmedian(np.abs(np.diff(xs)))) if good.sum() > 2 else float("nan")
    ev = good & (c % 2 == 0)
    drift = float(np.polyfit(c[ev], xs[ev], 1)[0]) if ev.sum() > 3 else float("nan")
    return x, {"rows_with_kink_fraction": float(ok.mean()), "swing_spacings": swing,
               "drift_spacings_per_cycle": drift}  # fmt: skip


def _domain_drift(run):
    """Wall speed of a planted period-2 kink from the growth of one domain (spacings/cycle).

    Domains are the labels of the order parameter (k = 2) at even cycles; the speed is the
    least-squares growth rate of the first domain's area (sites) over the second half of
    the run divided by the kink length (spacings), as the CGLE's ``kink_drift_velocity``
    measures it (positive: the first domain grows).
    """
    grid = run.strobe_grid()
    mask = np.isfinite(grid[0])
    cs, area0, flen = [], [], []
    for c in range(3, grid.shape[0], 2):
        lab = label_domains(order_parameter(grid, c, 2), 2, mask=mask)
        cs.append(c)
        area0.append(float(np.count_nonzero(lab == 0)))
        flen.append(front_length(lab, 1.0))
    cs, area0, flen = np.array(cs), np.array(area0), np.array(flen)
    late = cs >= cs[len(cs) // 2]
    L = float(np.mean(flen[late]))
    slope = float(np.polyfit(cs[late], area0[late], 1)[0])
    return {"domain_drift_spacings_per_cycle": slope / L if L > 0 else float("nan"),
            "kink_length_spacings": L, "area0_sites": area0}  # fmt: skip


def _cml(f, g, **kw):
    t = time.process_time()
    r = run_cml(P, f, g, **kw)
    r.info["cpu_s"] = time.process_time() - t
    return r


def m1():
    """Patterns need the lid: planted kinks across the lid line at 50 and 70 Hz."""
    rows = []
    lines = {50.0: [10, 11, 12, 13, 14, 15, 16, 17.3, 18], 70.0: [14, 16, 17, 19, 20, 21, 22, 24]}
    for f, gammas in lines.items():
        for g in gammas:
            pt = wg.periodicity(P, f, g)
            k = pt.attractor_period or 1
            for eps in (0.03, 0.1):
                r = _cml(f, g, size=24, coupling=eps, cycles=150, init="kink", k=max(k, 2))
                kk = max(k, 2)
                cs, fl, area = _front_series(r, kk)
                rows.append({"f": f, "gamma": g, "eps": eps, "point_period": pt.attractor_period,
                             "point_class": "II" if pt.lid_contact else "I",
                             "kink_start": fl[0], "kink_end": fl[-1],
                             "uniform_end": bool(np.nanmax(np.nanstd(r.strobe_grid()[-kk:],
                                                                   axis=(1, 2))) < 1e-7),
                             "locked_fraction": float(np.mean(column_periods(
                                 r.strobe.astype(float), pmax=12, tol=1e-4) > 0)),
                             "cpu_s": r.info["cpu_s"]})  # fmt: skip
                print(rows[-1], flush=True)
    _save("m1", rows)
    from wetgranular.plotting.figure import close_figure, new_figure, save_figure

    fig, axes = new_figure((7.0, 2.6), 1, 2, layout="constrained")
    for ax, f in zip(axes, lines, strict=True):
        for eps, mk in ((0.03, "o"), (0.1, "s")):
            sel = [x for x in rows if x["f"] == f and x["eps"] == eps]
            g = [x["gamma"] for x in sel]
            ratio = [x["kink_end"] / x["kink_start"] if x["kink_start"] else 0.0 for x in sel]
            ax.plot(g, ratio, mk + "-", ms=4, label=f"eps = {eps}")
            for x, rr in zip(sel, ratio, strict=True):
                if eps == 0.03:
                    ax.annotate(
                        f"{x['point_period']}{x['point_class']}",
                        (x["gamma"], rr),
                        fontsize=5,
                        xytext=(0, 5),
                        textcoords="offset points",
                    )
        lid = [x["gamma"] for x in rows if x["f"] == f and x["point_class"] == "II"]
        ax.axvline(min(lid) - 0.5, color="k", ls="--", lw=0.8)
        ax.set_title(f"{f:g} Hz: kink length after 150 cycles / at start", fontsize=7)
        ax.set_xlabel("Gamma (dashed: lid line)")
    axes[0].set_ylabel("kink length ratio")
    axes[0].legend(fontsize=6)
    save_figure(fig, HERE / "cml_m1_lid.png")
    close_figure(fig)


def m2():
    """Period 2 at 50 Hz / 17.3: coarsening from random phases; the swing of a planted kink."""
    out = {"coarsening": [], "kink": []}
    snaps = {}
    for eps in (0.03, 0.1):
        r = _cml(50.0, 17.3, size=48, coupling=eps, cycles=500, init="phases", k=2)
        cs, fl, area = _front_series(r, 2, every=10)
        half = fl[cs >= 250]
        q = len(half) // 2
        out["coarsening"].append({
            "eps": eps, "cycles": cs, "kink_length_spacings": fl, "area_sites": area,
            "domain_size_spacings_first_quarter": 2 * area / np.mean(half[:q]),
            "domain_size_spacings_last_quarter": 2 * area / np.mean(half[q:]),
            "summary": _summary(r, 2), "cpu_s": r.info["cpu_s"]})  # fmt: skip
        snaps[eps] = r.strobe_grid()[-2:]
        print({k: v for k, v in out["coarsening"][-1].items() if k not in ("cycles",
               "kink_length_spacings")}, flush=True)  # fmt: skip
        rk = _cml(50.0, 17.3, size=24, coupling=eps, cycles=200, init="kink", k=2)
        x, st = _kink_track(rk)
        a = rk.geo.spacing
        st.update(eps=eps, spacing_m=a, swing_bead_diameters=st["swing_spacings"] * a
                  / P.bead_diameter, track=x, summary=_summary(rk, 2))  # fmt: skip
        out["kink"].append(st)
        print({k: v for k, v in st.items() if k != "track"}, flush=True)
    _save("m2", out)
    from wetgranular.plotting.figure import close_figure, new_figure, save_figure

    fig, axes = new_figure((7.0, 2.4), 1, 4, layout="constrained")
    for row in out["coarsening"]:
        axes[0].plot(row["cycles"], np.asarray(row["kink_length_spacings"]) / row["area_sites"],
                     label=f"eps = {row['eps']}")  # fmt: skip
    axes[0].set_xlabel("cycle")
    axes[0].set_ylabel("kink length / area (1/spacing)")
    axes[0].legend(fontsize=6)
    axes[0].set_title("48 x 48, random phases", fontsize=7)
    for ax, eps in zip(axes[1:3], (0.03, 0.1), strict=True):
        ax.imshow(snaps[eps][-1] * 1e3, origin="lower", cmap="gray")
        ax.set_title(f"eps = {eps}: heights, cycle 499", fontsize=7)
        ax.set_xticks([])
        ax.set_yticks([])
    for st in out["kink"]:
        axes[3].plot(np.asarray(st["track"], dtype=float), lw=0.7, label=f"eps = {st['eps']}")
    axes[3].set_xlabel("cycle")
    axes[3].set_ylabel("kink position (spacings)")
    axes[3].set_title("planted kink, 24 x 24", fontsize=7)
    axes[3].legend(fontsize=6)
    save_figure(fig, HERE / "cml_m2_p2.png")
    close_figure(fig)


def m3():
    """Period 3 at 70 Hz: rotation frequency of three-armed patterns across Gamma."""
    rows = []
    gammas = [21.0, 21.8, 22.6, 23.4, 24.2, 25.0]
    for g in gammas:
        pt = wg.periodicity(P, 70.0, g)
        for init in ("spiral", "phases"):
            for eps in (0.03, 0.1, 0.3):
                if init == "phases" and eps != 0.1:
                    continue
                r = _cml(70.0, g, size=32, coupling=eps, cycles=200, init=init, k=3)
                s = _summary(r, 3)
                rows.append(
                    {
                        "gamma": g,
                        "init": init,
                        "eps": eps,
                        "point_period": pt.attractor_period,
                        "point_class": "II" if pt.lid_contact else "I",
                        **s,
                        "cpu_s": r.info["cpu_s"],
                    }
                )
                print(rows[-1], flush=True)
    fit = {}
    for eps in (0.03, 0.1, 0.3):
        sel = [x for x in rows if x["init"] == "spiral" and x["eps"] == eps
               and x["rotation_frequency_hz"] is not None
               and math.isfinite(x["rotation_frequency_hz"])]  # fmt: skip
        if len(sel) >= 3:
            g = np.array([x["gamma"] for x in sel])
            fr = np.array([x["rotation_frequency_hz"] for x in sel])
            coef, cov = np.polyfit(g, fr, 1, cov=True)
            fit[str(eps)] = {"slope_hz_per_gamma": coef[0], "slope_err": math.sqrt(cov[0, 0]),
                             "intercept_hz": coef[1], "intercept_err": math.sqrt(cov[1, 1]),
                             "n": len(sel)}  # fmt: skip
    cgle = {}
    try:  # the CGLE simulator's three-armed spiral at the same k, for sign and size
        from wetgranular.patterns import PatternParams, simulate

        pp = PatternParams.default(3, seed=1).replace(
            grid_size=128, box=54.0, radius=23.0, init="vortex", t_end=200.0
        )
        t = time.process_time()
        res = simulate(pp)
        cgle = {key: res.summary.get(key) for key in (
            "rotation_frequency", "rotation_frequency_per_cycle", "n_tips",
            "rotation_frequencies")}  # fmt: skip
        cgle["cycle_time_tau"] = pp.cycle_time
        cgle["cpu_s"] = time.process_time() - t
        print("cgle", cgle, flush=True)
    except Exception as exc:  # noqa: BLE001
        cgle = {"error": repr(exc)}
    _save("m3", {"rows": rows, "fit": fit, "cgle": cgle})
    print(fit)
    from wetgranular.plotting.figure import close_figure, new_figure, save_figure

    fig, ax = new_figure((3.4, 2.6), layout="constrained")
    for eps, mk in ((0.03, "o"), (0.1, "s"), (0.3, "^")):
        sel = [x for x in rows if x["init"] == "spiral" and x["eps"] == eps]
        ax.plot([x["gamma"] for x in sel],
                [abs(x["rotation_frequency_hz"] or 0.0) + 1e-16 for x in sel], mk + "-", ms=4,
                label=f"three sectors, eps = {eps}")  # fmt: skip
    sel = [x for x in rows if x["init"] == "phases"]
    ax.plot([x["gamma"] for x in sel], [abs(x["rotation_frequency_hz"] or 0.0) + 1e-16
            for x in sel], "x", label="random phases, eps = 0.1")  # fmt: skip
    ax.set_yscale("log")
    ax.set_xlabel("Gamma (70 Hz, class II period 3)")
    ax.set_ylabel("|f_rot| (Hz) + 1e-16")
    ax.legend(fontsize=5)
    save_figure(fig, HERE / "cml_m3_rotation.png")
    close_figure(fig)


def _lattice(f, g, **kw):
    t = time.process_time()
    r = run_lattice(P, f, g, LatticeParams(size=kw.pop("size", 32)), **kw)
    r.info["cpu_s"] = time.process_time() - t
    return r


def m4():
    """The lab's tools on both routes: strobe k and per-cycle mobility maps."""
    from wetgranular.experiment.strobe import lag_differences
    from wetgranular.lattice.readout import render

    rows, show = [], {}
    cases = [
        ("cml", 50.0, 17.3, "phases", 2),
        ("cml", 70.0, 22.0, "spiral", 3),
        ("lattice", 50.0, 17.3, "phases", 2),
        ("lattice", 70.0, 22.0, "spiral", 3),
    ]
    for route, f, g, init, k in cases:
        if route == "cml":
            r = _cml(f, g, size=32, coupling=0.03, cycles=150, init=init, k=k)
        else:
            r = _lattice(f, g, size=32, cycles=100, init=init, k=k)
        mv = movie_from_run(r)
        res = read_back(mv)
        cam = render(mv.strobe[-24:], scale=mv.scale, bead_diameter=mv.bead_diameter,
                     spacing=mv.spacing, px=4, noise=0.01)  # fmt: skip
        D = lag_differences(cam, 6)
        rows.append({"route": route, "f": f, "gamma": g, "init": init, "k_planted": k,
                     "strobe_k": res["strobe_k"], "strobe_confidence": res["strobe_confidence"],
                     "mobility_r1": res.get("mobility_r1"), "mobility_rk": res.get("mobility_rk"),
                     "D": D, "cpu_s": r.info["cpu_s"]})  # fmt: skip
        show[(route, k)] = (res["mobility_maps"], D)
        print(rows[-1], flush=True)
    _save("m4", rows)
    from wetgranular.plotting.figure import close_figure, new_figure, save_figure

    fig, axes = new_figure((7.0, 3.6), 2, 4, layout="constrained")
    for i, route in enumerate(("cml", "lattice")):
        maps, D2 = show[(route, 2)]
        _, D3 = show[(route, 3)]
        for j in range(3):
            ax = axes[i, j]
            ax.imshow(maps[-3 + j], origin="lower", cmap="gray")
            ax.set_title(f"{route}, P2: mobility, cycle {j - 3}", fontsize=6)
            ax.set_xticks([])
            ax.set_yticks([])
        ax = axes[i, 3]
        ax.plot(range(1, len(D2) + 1), D2 / D2.max(), "o-", ms=3, label="50 Hz / 17.3")
        ax.plot(range(1, len(D3) + 1), D3 / D3.max(), "s-", ms=3, label="70 Hz / 22")
        ax.set_xlabel("lag (cycles)")
        ax.set_ylabel("strobe D(lag) / max")
        ax.set_title(f"{route}: strobe lag differences", fontsize=6)
        ax.legend(fontsize=5)
    save_figure(fig, HERE / "cml_m4_readout.png")
    close_figure(fig)


def m5():
    """Period 4 where design says it lives (80 Hz / 23), and kink drift with an f/2 term."""
    out = {"p4": [], "drift": [], "cgle": []}
    grids = {}
    for route in ("cml", "lattice"):
        for init in ("phases", "spiral"):
            if route == "cml":
                r = _cml(80.0, 23.0, size=32, coupling=0.1, cycles=240, init=init, k=4)
            else:
                r = _lattice(80.0, 23.0, size=32, cycles=120, init=init, k=4)
            s = _summary(r, 4)
            out["p4"].append({"route": route, "init": init, **s, "cpu_s": r.info["cpu_s"]})
            grid = r.strobe_grid()
            A = order_parameter(grid, grid.shape[0] - 1, 4)
            lab = label_domains(A, 4, mask=np.isfinite(grid[-1])).astype(float)
            lab[lab < 0] = np.nan
            grids[(route, init)] = lab
            print(out["p4"][-1], flush=True)
    for r_amp in (0.0, 0.02, 0.05, 0.1):
        for phi in (0.0, math.pi):
            if r_amp == 0.0 and phi != 0.0:
                continue
            p = P.replace(drive=f"1/2:{r_amp}:{phi}rad") if r_amp > 0 else P
            for route in ("cml", "lattice"):
                t = time.process_time()
                if route == "cml":
                    run = run_cml(p, 50.0, 17.3, size=24, coupling=0.1, cycles=160,
                                  init="kink", k=2)  # fmt: skip
                else:
                    run = run_lattice(p, 50.0, 17.3, LatticeParams(size=24), cycles=100,
                                      init="kink", k=2)  # fmt: skip
                x, st = _kink_track(run)
                st.update(_domain_drift(run))
                st.update(
                    route=route,
                    r=r_amp,
                    phi=phi,
                    track=x,
                    cpu_s=time.process_time() - t,
                    spacing_m=run.geo.spacing,
                )
                out["drift"].append(st)
                print({k: v for k, v in st.items() if k not in ("track", "area0_sites")},
                      flush=True)  # fmt: skip
    from wetgranular.patterns import PatternParams
    from wetgranular.patterns.drift import drift_curve

    rr = np.array([0.0, 0.02, 0.05, 0.1])
    pp = PatternParams.default(2, radius="none")
    for phi in (0.0, math.pi):
        v = drift_curve(pp, rr, phase=phi, t_end=40.0)
        out["cgle"].append({"phi": phi, "r": rr, "drift_ell_per_tau": v})
        print(out["cgle"][-1], flush=True)
    _save("m5", out)
    from wetgranular.plotting.figure import close_figure, new_figure, save_figure

    fig, axes = new_figure((7.0, 2.5), 1, 5, layout="constrained")
    for ax, key in zip(axes[:4], grids, strict=True):
        ax.imshow(grids[key], origin="lower", cmap="viridis", vmin=0, vmax=3)
        ax.set_title(f"{key[0]}, {key[1]}: 4 phases", fontsize=6)
        ax.set_xticks([])
        ax.set_yticks([])
    ax = axes[4]
    for route, mk in (("cml", "o"), ("lattice", "s")):
        for phi, ls in ((0.0, "-"), (math.pi, "--")):
            sel = [
                x
                for x in out["drift"]
                if x["route"] == route and (x["phi"] == phi or x["r"] == 0.0)
            ]
            ax.plot([x["r"] for x in sel], [x["domain_drift_spacings_per_cycle"] for x in sel],
                    mk + ls, ms=3, label=f"{route}, phi={phi:.2g}")  # fmt: skip
    ax2 = ax.twinx()
    for row, ls in zip(out["cgle"], ("-", "--"), strict=True):
        ax2.plot(row["r"], row["drift_ell_per_tau"], "k" + ls, lw=0.8)
    ax2.set_ylabel("CGLE drift (ell/tau, black)", fontsize=6)
    ax.set_xlabel("r of the f/2 term")
    ax.set_ylabel("kink drift (spacings/cycle)")
    ax.legend(fontsize=4)
    save_figure(fig, HERE / "cml_m5_p4_drift.png")
    close_figure(fig)


def m5b():
    """Kink drift at a bias small enough that both period-2 phases of a column survive."""
    rows = []
    for r_amp in (0.0, 0.001, 0.003):
        for phi in (0.0, math.pi):
            if r_amp == 0.0 and phi != 0.0:
                continue
            p = P.replace(drive=f"1/2:{r_amp}:{phi}rad") if r_amp > 0 else P
            for route in ("cml", "lattice"):
                if route == "cml":
                    run = run_cml(p, 50.0, 17.3, size=24, coupling=0.03, cycles=160,
                                  init="kink", k=2)  # fmt: skip
                else:
                    run = run_lattice(p, 50.0, 17.3, LatticeParams(size=24), cycles=100,
                                      init="kink", k=2)  # fmt: skip
                d = _domain_drift(run)
                a0 = d.pop("area0_sites")
                rows.append(dict(route=route, r=r_amp, phi=phi, **d, area0_first=a0[0],
                                 area0_last=a0[-1]))  # fmt: skip
                print(rows[-1], flush=True)
    (HERE / "cml_m5_small_bias.json").write_text(json.dumps(_clean(rows), indent=1))


def scan():
    """Coupling scan at small size: 32 x 32, 200 cycles (section 9, 'coupling strength')."""
    rows = []
    for f, g, init, k in ((50.0, 17.3, "phases", 2), (70.0, 22.0, "spiral", 3),
                          (70.0, 22.0, "phases", 3)):  # fmt: skip
        for eps in (0.0, 0.01, 0.03, 0.1, 0.3, 1.0):
            r = _cml(f, g, size=32, coupling=eps, cycles=200, init=init, k=k)
            cs, fl, _area = _front_series(r, k, every=25)
            rows.append({"f": f, "gamma": g, "init": init, "eps": eps, **_summary(r, k),
                         "kink_length_spacings": fl, "cycles": cs})  # fmt: skip
            print(rows[-1], flush=True)
    _save("scan", rows)


if __name__ == "__main__":
    which = sys.argv[1:] or ["all"]
    for name in ("m1", "m2", "m3", "m4", "m5", "m5b", "scan"):
        if name in which or "all" in which:
            t0 = time.process_time()
            try:
                globals()[name]()
            except Exception:  # noqa: BLE001 - report and go on with the next measurement
                import traceback

                traceback.print_exc()
            print(f"{name}: {time.process_time() - t0:.1f} s CPU", flush=True)
