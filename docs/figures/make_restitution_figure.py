"""docs/figures/restitution_period1.png: the kernel's period-1 region against Holmes (1982).

For each restitution e and Gamma of a grid, the dry ball on the table (n = 0, no lid) is
started at the analytic period-1 orbit (impact phase shifted by 1e-3 rad; at cos = 1 below the
saddle-node) and classified by the kernel; cells where it settles on a non-sticking period-1
orbit are marked, and the two bounds of tests/core/test_impact.py are drawn over them:
Gamma_sn = pi (1 - e) / (1 + e) and Gamma_pd = sqrt(Gamma_sn^2 + (2 (1 + e^2) / (1 + e)^2)^2).
Also written: docs/figures/restitution_trajectory.png, two trajectories with rebounds (a dry
layer that chatters to rest and locks; preset A with e = 0.5).

Run: ``python docs/figures/make_restitution_figure.py`` (about a minute on one core).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import wetgranular as wg  # noqa: E402
from wetgranular.core import bounce as B  # noqa: E402
from wetgranular.model.record import sine_record  # noqa: E402

HERE = Path(__file__).parent


def bounds(e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Gamma_sn, Gamma_pd) of the period-1 orbit at restitution e."""
    lo = math.pi * (1 - e) / (1 + e)
    return lo, np.hypot(lo, 2 * (1 + e * e) / (1 + e) ** 2)


def main() -> None:
    """Write the two figures and print the agreement of the kernel with the bounds."""
    es = np.linspace(0.0, 0.9, 46)
    gs = np.linspace(1.02, 4.2, 160)
    ok = np.zeros((es.size, gs.size), dtype=bool)
    for i, e in enumerate(es):
        lo = math.pi * (1 - e) / (1 + e)
        for j, g in enumerate(gs):
            k = sine_record(g, L=1e9, bridge=1, restitution=e, cap=600)
            tau = math.acos(min(1.0, lo / g)) + 1e-3
            v = math.pi
            mode = B.REBOUND if e > 0 else B.AFTER_IMPACT
            if e == 0:
                v = g * math.cos(tau)
            r = B.classify_from(k, np.int64(mode), np.int64(0), tau, g * math.sin(tau), v)
            ok[i, j] = r[0] == B.PERIODIC and r[2] == 1
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    E, G = np.meshgrid(es, gs, indexing="ij")
    ax.scatter(E[ok], G[ok], s=4, c="tab:blue", label="kernel: stable period-1 orbit")
    ef = np.linspace(0, 0.9, 200)
    lo, hi = bounds(ef)
    ax.plot(ef, lo, "k-", lw=1.2, label=r"$\Gamma_{sn}=\pi(1-e)/(1+e)$")
    ax.plot(
        ef, hi, "k--", lw=1.2, label=r"$\Gamma_{pd}=\sqrt{\Gamma_{sn}^2+(2(1+e^2)/(1+e)^2)^2}$"
    )
    ax.set_xlabel("coefficient of restitution e")
    ax.set_ylabel(r"$\Gamma$")
    ax.set_title("Dry ball, no lid: period-1 orbits (Holmes 1982)", fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(HERE / "restitution_period1.png", dpi=150)
    inside = (G > bounds(E)[0] * 1.01) & (G < bounds(E)[1] * 0.99)
    outside = (G < bounds(E)[0] * 0.99) | (G > bounds(E)[1] * 1.01)
    print(
        f"cells strictly inside the bounds marked period-1: {ok[inside].mean():.3f}; "
        f"outside marked: {ok[outside].mean():.4f} ({ok[outside].sum()} of {outside.sum()})"
    )


def trajectories() -> None:
    """Two trajectories with rebounds: a dry layer that chatters and locks, and preset A."""
    cases = [
        (wg.preset("A", surface_tension=0.0, container_height=100.0, restitution=0.3),
         50.0, 1.2, 3, "dry (n = 0), no lid, e = 0.3, f = 50 Hz, Gamma = 1.2"),
        (wg.preset("A", restitution=0.5), 90.0, 12.0, 10,
         "preset A, e = 0.5, f = 90 Hz, Gamma = 12 (sticking, period 9)"),
    ]  # fmt: skip
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.6))
    for ax, (p, f, g, cyc, title) in zip(axes, cases, strict=True):
        tr = wg.trajectory(p, f, g, cycles=cyc)
        ax.plot(tr.periods, tr.bottom * 1e3, "k-", lw=0.8)
        if p.L < 1.0:
            ax.plot(tr.periods, tr.lid * 1e3, "k-", lw=0.8)
        ax.plot(tr.periods, tr.z * 1e3, "tab:red", lw=1.0)
        for ev in tr.events:
            if ev.kind.startswith("impact"):
                ax.plot(ev.time * f, ev.position * 1e3, "o", ms=3, color="tab:blue")
            elif ev.kind.startswith("chatter"):
                ax.plot(ev.time * f, ev.position * 1e3, "s", ms=5, color="tab:green")
        ax.set_ylabel("z (mm)")
        ax.set_title(title + ": impacts (dots), chatter end (square)", fontsize=9)
    axes[-1].set_xlabel("t f (periods)")
    fig.tight_layout()
    fig.savefig(HERE / "restitution_trajectory.png", dpi=150)


if __name__ == "__main__":
    import sys

    if "--trajectories-only" not in sys.argv:
        main()
    trajectories()
