"""The one way the DEM writes a file: a temporary name in the target's folder, then a rename.

It is the project's writer of :mod:`wetgranular.patterns.io` (fsync-free rename, usual file
mode, cleanup on failure); kept behind this name so the DEM follows the shared helper when it
moves.
"""

from __future__ import annotations

from ..patterns.io import atomic_path

__all__ = ["atomic_path"]
