"""A lattice of coupled bouncing columns: patterns from the bouncing physics itself.

Each column of an N x N lattice inside the round container is the single-particle model of
:doc:`/guide/model` (stick, rupture with the bridge law, flight, completely inelastic impacts
on bottom and lid); neighbours are coupled by the cohesive shear force of the liquid bridges
on their shared face (which vanishes beyond a rupture height difference: the kink) and by
an extra mobility after a neighbour's impact.  See :doc:`/guide/lattice`.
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
