"""Drop numba's on-disk kernel cache when any kernel source changed (run on import).

numba keys the cache of a compiled function on the source file of that function only.  The
kernels inline each other across modules (``core.grid.classify_grid`` contains the whole
event loop of ``core.bounce``, the flight and the rupture), so after a change to one kernel
module (a ``git pull``, an edit) the functions of the *other* modules would load their stale
compiled code, silently, with the old record layout.  This module keeps a stamp of every
kernel source (name, size, modification time) beside the cache and removes the cached
``*.nbi``/``*.nbc`` files of ``core/`` when the stamp differs; numba then recompiles once.
Failures (a read-only installation, a concurrent process) are ignored: numba's own cache
handling is unchanged in that case.
"""

from __future__ import annotations

import logging
from pathlib import Path

log = logging.getLogger(__name__)

#: Folders whose kernels inline each other (their caches are dropped together).
KERNEL_DIRS = ("core",)
#: Kernel modules outside those folders that inline core's kernels (the lattice runs on core's
#: drive, bridge law and Newton step): their cache files go with core's.
DEPENDENT_KERNELS = ("lattice/_kernels",)
STAMP = "wetgranular-kernel-sources.stamp"


def sources_stamp(dirs: list[Path]) -> str:
    """One line per kernel source: relative name, size (bytes), modification time (ns)."""
    lines = []
    for d in dirs:
        for p in sorted(d.glob("*.py")):
            st = p.stat()
            lines.append(f"{d.name}/{p.name} {st.st_size} {st.st_mtime_ns}")
    return "\n".join(lines) + "\n"


def refresh(package_dir: Path) -> int:
    """Remove the stale numba cache files of the kernel folders of ``package_dir``.

    Returns the number of cache files removed (0 when the stamp matched or nothing could be
    done).
    """
    dirs = [package_dir / d for d in KERNEL_DIRS]
    try:
        stamp = sources_stamp(dirs)
        cache = dirs[0] / "__pycache__"
        path = cache / STAMP
        if path.is_file() and path.read_text() == stamp:
            return 0
        removed = 0
        for d in dirs:
            pc = d / "__pycache__"
            if pc.is_dir():
                for f in list(pc.glob("*.nbi")) + list(pc.glob("*.nbc")):
                    f.unlink(missing_ok=True)
                    removed += 1
        for dep in DEPENDENT_KERNELS:
            folder, name = dep.rsplit("/", 1)
            pc = package_dir / folder / "__pycache__"
            if pc.is_dir():
                for f in list(pc.glob(f"{name}.*.nbi")) + list(pc.glob(f"{name}.*.nbc")):
                    f.unlink(missing_ok=True)
                    removed += 1
        cache.mkdir(exist_ok=True)
        tmp = cache / f"{STAMP}.{id(stamp)}.tmp"
        tmp.write_text(stamp)
        tmp.replace(path)
        if removed:
            log.info("kernel sources changed: removed %d stale numba cache files", removed)
        return removed
    except OSError:  # read-only install, concurrent cleanup: leave numba's cache as it is
        return 0
