"""A lattice of coupled bouncing columns: patterns from the bouncing physics itself.

Each column of an N x N lattice inside the round container is the single-particle model of
model.md section 3 (stick, rupture with the bridge law, flight, completely inelastic impacts
on bottom and lid); neighbours are coupled by the cohesive shear force of the liquid bridges
on their shared face (which vanishes beyond a rupture height difference: the kink) and by
an extra mobility after a neighbour's impact.  With the default mechanism ``transport``
(issue 28) each column also carries its own mass, an impact heats it (Haff cooling), mass
diffuses from hot to cold columns (Enskog self-diffusion) and a broken face bond re-forms
only on contact, with sliding friction while stretched.  See docs/lattice.md.
"""

from __future__ import annotations

from .model import (
    INITS,
    Geometry,
    LatticeRun,
    LatticeState,
    coupling_record,
    geometry,
    initial_state,
    records,
    run_lattice,
)
from .params import LatticeParams, bridge_work

__all__ = [
    "INITS",
    "Geometry",
    "LatticeParams",
    "LatticeRun",
    "LatticeState",
    "bridge_work",
    "coupling_record",
    "geometry",
    "initial_state",
    "records",
    "run_lattice",
]
