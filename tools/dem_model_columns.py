"""Recompute the model's columns of a finished ``dem compare`` table without rerunning Yade.

The DEM side of a comparison (``table.csv``) does not depend on the model's parameters; this
re-evaluates the model at the table's points with the assumed parameters, with the measured
cohesion ``--n-eff`` and with ``--n-eff`` plus the impact restitution ``--e-eff BOTTOM:LID``,
and prints the agreement counts the way ``dem compare`` does (periods: attractor periods;
class: lid contact or not).

Usage: python tools/dem_model_columns.py DIR/table.csv --preset A --n-eff 2.30 --e-eff 0.25:0.24
"""

from __future__ import annotations

import argparse
import csv

from wetgranular.dem.compare import model_summary, with_cohesion, with_restitution
from wetgranular.model.presets import preset


def main() -> None:
    """Print the recomputed table and the agreement counts."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table")
    ap.add_argument("--preset", default="A")
    ap.add_argument("--n-eff", type=float, required=True)
    ap.add_argument("--e-eff", required=True)
    ap.add_argument("--cycles", type=float, default=40.0)
    a = ap.parse_args()
    eb, _, el = a.e_eff.partition(":")
    base = preset(a.preset)
    sets = {
        "assumed": base,
        "n_eff": with_cohesion(base, a.n_eff),
        "n_eff+e_eff": with_restitution(with_cohesion(base, a.n_eff), float(eb), float(el or eb)),
    }
    rows = list(csv.DictReader(open(a.table, newline="")))
    agree = {k: [0, 0] for k in sets}
    print(
        "| f | Gamma | DEM T | DEM class | "
        + " | ".join(f"T {k} | class {k}" for k in sets)
        + " |"
    )
    print("|---" * (4 + 2 * len(sets)) + "|")
    for r in rows:
        f, g = float(r["f"]), float(r["gamma"])
        dem_t = int(float(r["dem_attractor_period"])) if r["dem_attractor_period"] else None
        dem_c = r["dem_orbit_class"]
        cells = []
        for k, p in sets.items():
            m = model_summary(p, f, g, a.cycles)
            t, c = m["attractor_period"], m["orbit_class"]
            agree[k][0] += t is not None and t == dem_t
            agree[k][1] += c == dem_c
            cells += [str(t if t is not None else ""), str(c)]
        print(f"| {f:g} | {g:.4g} | {dem_t or ''} | {dem_c} | " + " | ".join(cells) + " |")
    for k, (p, c) in agree.items():
        print(f"model with {k}: period agrees at {p}/{len(rows)}, class at {c}/{len(rows)}")


if __name__ == "__main__":
    main()
