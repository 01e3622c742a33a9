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


#: The line said once on stderr (through the ``wetgranular.progress`` logger, which the CLI
#: shows unless ``--quiet``) before the first kernel compiles on a cold cache.
COMPILE_NOTE = (
    "compiling the kernels, once per install: about 20-60 s (20 s for a diagram or a "
    "trajectory, a minute for point --basins or bifurcation); later runs load them in 1 s"
)
PROGRESS_LOGGER = "wetgranular.progress"  # the same as wetgranular.base.io.PROGRESS_LOGGER


def is_cold(package_dir: Path, removed: int = 0) -> bool:
    """Whether the kernels of ``core/`` will compile: no cache file of theirs yet.

    True when :func:`refresh` just removed stale cache files (``removed``) or no ``*.nbi``
    index of ``core/`` exists where numba keeps it (beside the sources, or under
    ``NUMBA_CACHE_DIR``); False when the cache folder cannot be written (numba then caches
    elsewhere and every run would say it).
    """
    import os

    if removed:
        return True
    core = package_dir / KERNEL_DIRS[0]
    custom = os.environ.get("NUMBA_CACHE_DIR")
    try:
        if custom:
            return not any(Path(custom).rglob("bounce.*.nbi"))
        cache = core / "__pycache__"
        if not os.access(cache if cache.is_dir() else core, os.W_OK):
            return False
        return not any(cache.glob("*.nbi"))
    except OSError:
        return False


class _SayBeforeCompiling:
    """Import hook: say :data:`COMPILE_NOTE` at the first kernel compile.

    Armed once ``wetgranular.core._jit`` is imported (on a cold cache); nothing is said when
    the kernels run interpreted or nothing compiles (a command refused before it computes).
    """

    name = "wetgranular.core._jit"

    def find_spec(self, fullname, path, target=None):  # noqa: ARG002 - importlib's API
        if fullname != self.name:
            return None
        import importlib.util
        import sys

        if self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        run = spec.loader.exec_module

        def exec_module(module):
            run(module)
            if not (getattr(module, "INTERPRETED", False) or module.JIT_DISABLED):
                _say_at_first_compile()

        spec.loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


def _say_at_first_compile() -> None:
    """Log :data:`COMPILE_NOTE` when numba starts its first compile in this process.

    numba's ``numba:compile`` event starts only on a cache miss, so a run that loads every
    kernel from the cache, or a command refused before it computes, says nothing.
    """
    from numba.core import event

    class _Note(event.Listener):
        said = False

        def on_start(self, event):  # noqa: ARG002 - numba's API
            if not self.said:
                self.said = True
                logging.getLogger(PROGRESS_LOGGER).info(COMPILE_NOTE)

        def on_end(self, event):
            pass

    event.register("numba:compile", _Note())


def say_before_compiling() -> None:
    """Arrange for :data:`COMPILE_NOTE` before the kernels compile (once per process)."""
    import sys

    if "wetgranular.core._jit" in sys.modules:
        return
    if not any(isinstance(f, _SayBeforeCompiling) for f in sys.meta_path):
        sys.meta_path.insert(0, _SayBeforeCompiling())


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
