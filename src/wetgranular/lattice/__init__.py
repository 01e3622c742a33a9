"""A lattice of coupled bouncing columns: patterns from the bouncing physics itself.

Each column of an N x N lattice inside the round container is the single-particle model of
:doc:`/guide/model` (stick, rupture with the bridge law, flight, completely inelastic impacts
on bottom and lid); neighbours are coupled by the cohesive shear force of the liquid bridges
on their shared face (which vanishes beyond a rupture height difference: the kink) and by
an extra mobility after a neighbour's impact.  With the default mechanism ``transport``
(issue 28) each column also carries its own mass, an impact heats it (Haff cooling), mass
diffuses from hot to cold columns (Enskog self-diffusion) and a broken face bond re-forms
only on contact, with sliding friction while stretched.  See :doc:`/guide/lattice`.

A second route, :func:`run_cml`, is the coupled-map form of the same physics: every site is
the single-particle impact map, neighbours are coupled by a diffusion of their impact times
(:doc:`/guide/lattice`, "Coupled-map route").  :mod:`~wetgranular.lattice.readout` renders the
height field of either route as camera stacks for the experiment's ``strobe`` and
``mobility`` (:func:`movie_from_run`, :func:`movie_from_fields`, :func:`read_back`).
"""

from __future__ import annotations

from .cml import CmlRun, run_cml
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
from .readout import LatticeMovie, movie_from_fields, movie_from_run, read_back

__all__ = [
    "CmlRun",
    "INITS",
    "Geometry",
    "LatticeMovie",
    "LatticeParams",
    "LatticeRun",
    "LatticeState",
    "bridge_work",
    "coupling_record",
    "geometry",
    "initial_state",
    "movie_from_fields",
    "movie_from_run",
    "read_back",
    "records",
    "run_cml",
    "run_lattice",
]
