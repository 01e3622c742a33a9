"""One way to write a file: output checks before computing, atomic writes, swaps, leftovers.

Every output of the package (datasets, figures, CSV/JSON/TOML, TIFF, movies, folders) goes
through this module:

* :func:`check_outputs` runs **before** any computation and refuses, with one
  :class:`~wetgranular.base.errors.InputError` line naming the option, every target that cannot be
  written: a missing or unwritable parent folder, a directory where a file is expected, a
  device / FIFO / socket, a name longer than the file system allows, a wrong suffix, two
  outputs on one path, or an output on an input (resolved paths are compared).
* :func:`atomic_path` yields a temporary path in the target's folder; when the block ends
  without error the data are flushed to disk (``fsync``), the file gets the usual mode
  (``0666 & ~umask``, so 0644 normally) and is renamed onto the final name; on any error,
  ``KeyboardInterrupt`` or ``SIGTERM`` the temporary file is removed.  A directory output
  (a zarr store) is *swapped*: the old store is renamed aside, the new one renamed in, then
  the old one deleted, so that at every instant the final name holds one complete store.
* :func:`recover` (called by every writer before it starts) finishes or rolls back a swap
  that a killed process left half done, and removes the temporary files of killed writers.
* :func:`locked_outputs` / :func:`lock_output`: inside a run (every CLI command is one) each
  checked output is locked for the life of the run, with ``NAME.lock`` beside it naming the
  holder; a second writer is refused in one line, a killed run's lock is taken over.
* :func:`all_or_nothing`: the outputs of one command appear together or not at all.

Policies (:doc:`/guide/io`):

* **Symlinks** are followed: an output whose path is a symlink to a regular file (or a
  dangling link whose target folder exists) is written to the link's target; the link stays.
* **Existing directories** are replaced only by a directory output (zarr store), and only if
  they are a zarr store themselves; any other directory is refused.
* Temporary names are ``.NAME.wgtmp-PID-XXXX.SUFFIX`` beside the target: the process id lets a
  later run tell the leftovers of a dead process from the files of a running one.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import logging
import os
import re
import shutil
import signal
import stat
import tempfile
import threading
from collections.abc import Iterable, Iterator
from pathlib import Path

from .errors import InputError

log = logging.getLogger(__name__)

__all__ = [
    "atomic_path",
    "all_or_nothing",
    "signals_held",
    "after_commit",
    "make_folder",
    "locked_outputs",
    "lock_output",
    "lock_file",
    "set_command",
    "note_resumable",
    "drop_note",
    "resumable_note",
    "commit",
    "temp_path",
    "write_text",
    "write_bytes",
    "check_output",
    "check_outputs",
    "check_input",
    "check_space",
    "device_name",
    "is_no_space",
    "no_space_error",
    "no_space_message",
    "output_folder",
    "reserve_file",
    "recover",
    "umask",
    "install_sigterm_handler",
    "sigint_remembered",
    "check_interrupted",
    "Terminated",
    "json_document",
    "missing_units",
    "progress_bar",
    "inner_progress",
    "consolidate_zarr",
    "write_zarr",
    "PROGRESS_LOGGER",
]

_TMP_TAG = "wgtmp"
_OLD_TAG = "wgold"


# ------------------------------------------------------------------------------ small helpers
def umask() -> int:
    """The process umask, read without changing it where the OS allows (Linux /proc)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)  # pragma: no cover - non-Linux fallback
    os.umask(mask)
    return mask


def _folder(p: Path) -> Path:
    return p.parent if str(p.parent) else Path(".")


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):  # pragma: no cover
        return 255


def _stem(final: Path) -> str:
    """Name part of temporary files: the final name, hashed if it is long."""
    name = final.name
    if len(name.encode()) <= 120:
        return name
    digest = hashlib.sha1(name.encode()).hexdigest()[:12]
    return name.encode()[:60].decode(errors="ignore") + "~" + digest


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - someone else's live process
        return True
    return True


def _remove(p: Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink()


def _fsync_path(p: Path) -> None:
    """Flush a file, or every file of a folder tree and the folders, to disk."""
    if p.is_dir():
        for root, _dirs, files in os.walk(p):
            for name in files:
                _fsync_file(Path(root) / name)
            _fsync_dir(Path(root))
    else:
        _fsync_file(p)


def _fsync_file(p: Path) -> None:
    fd = os.open(p, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(p: Path) -> None:
    try:
        fd = os.open(p, os.O_RDONLY)
    except OSError:  # pragma: no cover
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover - some file systems refuse fsync on folders
        pass
    finally:
        os.close(fd)


def _chmod_tree(p: Path) -> None:
    mask = umask()
    if p.is_dir():
        os.chmod(p, 0o777 & ~mask)
        for root, dirs, files in os.walk(p):
            for d in dirs:
                os.chmod(Path(root) / d, 0o777 & ~mask)
            for name in files:
                os.chmod(Path(root) / name, 0o666 & ~mask)
    else:
        os.chmod(p, 0o666 & ~mask)


def _is_zarr_store(p: Path) -> bool:
    return any((p / n).exists() for n in (".zgroup", ".zarray", "zarr.json", ".zattrs"))


def target(path: str | os.PathLike) -> Path:
    """The path that is really written for ``path``: a symlink is followed (see policy)."""
    p = Path(os.fspath(path))
    if p.is_symlink():
        return Path(os.path.realpath(p))
    return p


# ------------------------------------------------------------------------------ checks
def check_output(
    path: str | os.PathLike,
    name: str = "out",
    *,
    suffixes: Iterable[str] | None = None,
    directory: bool = False,
    folder: bool = False,
    lock: bool = True,
    space: bool = True,
) -> Path:
    """Check that ``path`` can be written as an output; return the path to write.

    Parameters
    ----------
    path : str or os.PathLike
        The output as the user gave it.
    name : str
        Option name for the message (``out``, ``csv``, ...).
    suffixes : iterable of str, optional
        Allowed suffixes (lower case, with the dot).
    directory : bool
        The output is a directory written as a whole (a zarr store); an existing zarr store is
        replaced, any other existing directory is refused.
    folder : bool
        The output is a folder that files are written into (created if missing; an existing
        folder is kept and its files are replaced one by one).
    lock : bool
        Inside :func:`locked_outputs` (every CLI command runs in one), also take the output's
        lock (:func:`lock_output`) until the block ends.
    space : bool
        Also check that its file system has room for :data:`DEFAULT_OUTPUT_BYTES` (or the
        estimate given to :func:`check_space`).

    Returns
    -------
    pathlib.Path
        The path to write (a symlink resolved to its target).

    Raises
    ------
    InputError
        One line naming ``name``, the value and what is wrong, or that another run is
        writing the output.
    """
    text = os.fspath(path)
    shown = str(text)

    def bad(why: str) -> InputError:
        return InputError(f"{name}={shown!r} is not allowed: {why}")

    if not str(text).strip():
        raise bad("an empty path")
    if "\x00" in str(text):
        raise bad("a path with a NUL character")
    p = Path(text)
    if suffixes is not None:
        allowed = tuple(s.lower() for s in suffixes)
        if p.suffix.lower() not in allowed:
            raise bad("use a name ending in " + " or ".join(allowed))
    try:
        if len(p.name.encode()) > 255 or not all(len(x.encode()) <= 255 for x in p.parts):
            raise bad("a file name is longer than the file system allows (255 bytes)")
        if p.is_symlink():
            real = Path(os.path.realpath(p))
            if real.is_symlink():  # a loop
                raise bad("a symlink loop")
            p = real
        parent = _folder(p)
        limit = _name_max(parent) if parent.is_dir() else 255
        if len(p.name.encode()) > limit:
            raise bad(f"the file name is longer than the file system allows ({limit} bytes)")
        if len(os.fsencode(os.path.abspath(p))) >= 4096:
            raise bad("the path is longer than the system allows (4096 bytes)")
        if not parent.exists():
            raise bad(f"the folder {str(parent)!r} does not exist")
        if not parent.is_dir():
            raise bad(f"{str(parent)!r} is not a folder")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise bad(f"the folder {str(parent)!r} is not writable")
        if os.path.lexists(p):
            st = os.stat(p)
            if stat.S_ISDIR(st.st_mode):
                if folder:
                    if not os.access(p, os.W_OK | os.X_OK):
                        raise bad("the folder is not writable")
                elif not directory:
                    raise bad("it is a directory (give a file name)")
                elif not _is_zarr_store(p):
                    raise bad("it is a directory that is not a zarr store (not replaced)")
            elif not stat.S_ISREG(st.st_mode):
                kind = (
                    "a FIFO"
                    if stat.S_ISFIFO(st.st_mode)
                    else "a socket"
                    if stat.S_ISSOCK(st.st_mode)
                    else "a device"
                )
                raise bad(f"it is {kind}, not a regular file (outputs never replace one)")
            elif directory or folder:
                raise bad("it is a file (give a folder name)")
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:
            raise bad("the name is longer than the file system allows") from None
        raise bad(os.strerror(exc.errno or 0) or type(exc).__name__) from None
    if space:
        check_space([(name, p, expected_size(p), shown)])
    if lock:
        lock_output(p, name, shown=shown, folder=folder)
    return p


def _key(p: Path) -> str:
    return os.path.normcase(os.path.realpath(p))


def check_outputs(
    outputs: dict[str, str | os.PathLike | None] | Iterable[tuple],
    *,
    inputs: dict[str, str | os.PathLike | None] | None = None,
) -> dict[str, Path]:
    """Check several outputs at once, and that none coincides with another or with an input.

    Parameters
    ----------
    outputs : dict or iterable of tuples
        ``{name: path}`` or ``(name, path, suffixes)`` / ``(name, path, suffixes, kind)``
        tuples, ``kind`` one of ``"file"`` (default), ``"directory"`` (zarr store) or
        ``"folder"`` (a folder of files).  ``None`` paths are skipped.
    inputs : dict, optional
        ``{name: path}`` of the files the command reads.

    Returns
    -------
    dict
        Name -> checked path (symlinks resolved).

    Raises
    ------
    InputError
        For the first output that cannot be written or coincides with another path.
    """
    items: list[tuple] = (
        [(k, v, None) for k, v in outputs.items()] if isinstance(outputs, dict) else list(outputs)
    )
    checked: dict[str, Path] = {}
    kinds: dict[str, str] = {}
    shown: dict[str, str] = {}
    for item in items:
        name, path = item[0], item[1]
        suffixes = item[2] if len(item) > 2 else None
        kind = item[3] if len(item) > 3 else "file"
        if path is None:
            continue
        checked[name] = check_output(
            path,
            name,
            suffixes=suffixes,
            directory=kind == "directory",
            folder=kind == "folder",
            lock=False,
        )
        kinds[name] = kind
        shown[name] = os.fspath(path)
    seen: dict[str, str] = {}
    for name, p in checked.items():
        k = _key(p)
        if k in seen:
            raise InputError(
                f"{name}={str(p)!r} is not allowed: it is the same path as --{seen[k]}"
            )
        seen[k] = name.replace("_", "-")
    for iname, ipath in (inputs or {}).items():
        if ipath is None:
            continue
        ik = _key(Path(ipath))
        for name, p in checked.items():
            k = _key(p)
            inside = kinds[name] != "file" and ik.startswith(k.rstrip(os.sep) + os.sep)
            if ik == k or inside:
                raise InputError(
                    f"{name}={str(p)!r} is not allowed: it would overwrite the input "
                    f"{iname}={str(ipath)!r}"
                )
    for name, p in checked.items():  # every check passed: now the locks (inside a run)
        lock_output(p, name, shown=shown[name], folder=kinds[name] == "folder")
    return checked


def check_input(path: str | os.PathLike, name: str = "file", *, folder: bool = False) -> Path:
    """Check that ``path`` is an existing regular file (or folder) that can be read.

    A FIFO, socket or device is refused before anything opens it (opening a FIFO blocks).
    """
    p = Path(os.fspath(path))
    shown = str(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise InputError(
            f"{name}={shown!r} is not allowed: it does not exist (no such file)"
        ) from None
    except OSError as exc:
        raise InputError(
            f"{name}={shown!r} is not allowed: {os.strerror(exc.errno or 0)}"
        ) from None
    if stat.S_ISDIR(st.st_mode):
        if not folder:
            raise InputError(f"{name}={shown!r} is not allowed: it is a directory")
    elif not stat.S_ISREG(st.st_mode):
        raise InputError(f"{name}={shown!r} is not allowed: not a regular file")
    if not os.access(p, os.R_OK):
        raise InputError(f"{name}={shown!r} is not allowed: it cannot be read")
    return p


# ------------------------------------------------------------------------------ disk space
#: Size assumed for an output whose command gives no estimate (a figure, a small table).
DEFAULT_OUTPUT_BYTES = 1 << 20

#: Errors of a file system that is full (or a quota that is).
_NO_SPACE = {errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC)}

_sizes: dict[str, tuple[float, str, str]] = {}


def forget_sizes() -> None:
    """Forget the size estimates of :func:`check_space` (a new command starts)."""
    _sizes.clear()


def expected_size(path: str | os.PathLike) -> float:
    """The size estimate of an output given to :func:`check_space` (else the default)."""
    got = _sizes.get(_key(Path(os.fspath(path))))
    return got[0] if got is not None else float(DEFAULT_OUTPUT_BYTES)


def _mount_of(folder: Path) -> Path:
    p = Path(os.path.realpath(folder))
    while not os.path.ismount(p) and p.parent != p:
        p = p.parent
    return p


def device_name(path: str | os.PathLike) -> str:
    """``'/dev/sda1 (/work)'``: the device and mount point holding ``path`` (for messages)."""
    folder = Path(os.fspath(path))
    while not folder.is_dir() and folder.parent != folder:
        folder = folder.parent
    mount = _mount_of(folder)
    source = None
    try:
        with open("/proc/self/mounts", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                parts = line.split()
                if len(parts) > 1 and parts[1].replace("\\040", " ") == str(mount):
                    source = parts[0]  # the last mount on a point is the visible one
    except OSError:  # pragma: no cover - not Linux
        pass
    return f"{source} ({mount})" if source else str(mount)


def _mb(n: float) -> str:
    return f"{n / 1e6:.3g} MB" if n >= 1e5 else f"{n / 1e6:.2f} MB"


def no_space_message(path: str | os.PathLike, name: str, shown: str | None = None) -> str:
    """``no space left on DEVICE for NAME='PATH' (N MB needed)``."""
    shown = shown if shown is not None else os.fspath(path)
    need = expected_size(path)
    return f"no space left on {device_name(path)} for {name}={shown!r} ({_mb(need)} needed)"


def check_space(outputs: Iterable[tuple], *, margin: float = 1.05) -> None:
    """Refuse outputs whose file system has not room for their estimated sizes.

    Parameters
    ----------
    outputs : iterable of tuples
        ``(name, path, nbytes)`` or ``(name, path, nbytes, shown)``: the option, the output
        (a file, or a folder the files go into) and its estimated size in bytes.  ``None``
        paths are skipped.  The estimate is remembered for the message of a write that
        still runs out of space (:func:`no_space_message`).
    margin : float
        Factor on the estimates (metadata, the temporary copy's rounding).

    Raises
    ------
    InputError
        ``NAME='PATH' is not allowed: no space left on DEVICE for it (N MB needed, M MB
        free)``, for the first file system that is too small for the outputs on it.
    """
    per_fs: dict[int, list] = {}
    for item in outputs:
        name, path, nbytes = item[0], item[1], float(item[2])
        if path is None:
            continue
        shown = item[3] if len(item) > 3 else os.fspath(path)
        p = Path(os.fspath(path))
        _sizes[_key(p)] = (nbytes, name, shown)
        folder = p if p.is_dir() else _folder(p)
        try:
            dev = os.stat(folder).st_dev
        except OSError:
            continue  # check_output reports a missing folder
        per_fs.setdefault(dev, []).append((name, p, nbytes, shown, folder))
    for items in per_fs.values():
        need = margin * sum(x[2] for x in items)
        # what the outputs replace is freed only after they are written: not counted
        try:
            free = float(shutil.disk_usage(items[0][4]).free)
        except OSError:  # pragma: no cover
            continue
        if need > free:
            name, p, nbytes, shown, _f = max(items, key=lambda x: x[2])
            raise InputError(
                f"{name}={shown!r} is not allowed: no space left on {device_name(p)} for it "
                f"({_mb(need)} needed, {_mb(free)} free)"
            )


def reserve_file(path: str | os.PathLike) -> None:
    """Reserve the blocks of a file of its full size (before writing it through a map).

    A memory map onto a sparse file that the disk cannot hold dies of SIGBUS at the first
    page the file system cannot place; with the blocks reserved (``posix_fallocate``) a full
    disk is an ``OSError(ENOSPC)`` here instead, before any data is written.
    """
    fd = os.open(os.fspath(path), os.O_RDWR)
    try:
        size = os.fstat(fd).st_size
        if size and hasattr(os, "posix_fallocate"):
            try:
                os.posix_fallocate(fd, 0, size)
            except OSError as exc:
                if exc.errno in _NO_SPACE:
                    raise OSError(exc.errno, os.strerror(exc.errno), os.fspath(path)) from None
                if exc.errno not in (errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL):
                    raise
                log.debug("cannot reserve %s (%s): written through the map", path, exc)
    finally:
        os.close(fd)


def disk_full(path: str | os.PathLike) -> bool:
    """Whether the file system of ``path`` has less room than the output's estimate."""
    p = Path(os.fspath(path))
    folder = p if p.is_dir() else _folder(p)
    while not folder.is_dir() and folder.parent != folder:
        folder = folder.parent
    try:
        return float(shutil.disk_usage(folder).free) < min(expected_size(p), 1 << 20)
    except OSError:  # pragma: no cover
        return False


def is_no_space(exc: BaseException, path: str | os.PathLike | None = None) -> bool:
    """Whether ``exc`` (or what caused it) is a full file system.

    ``ENOSPC`` / ``EDQUOT`` anywhere in the chain; or an error without an errno from a
    library writer (HDF5, TIFF, imageio say only "OSError" or "Can't write data") while the
    file system of ``path`` (or of the outputs checked so far) is full now.
    """
    seen = 0
    e: BaseException | None = exc
    while e is not None and seen < 8:
        if isinstance(e, OSError) and e.errno in _NO_SPACE:
            return True
        e = e.__cause__ or e.__context__
        seen += 1
    if not isinstance(exc, (OSError, RuntimeError)) or getattr(exc, "errno", None):
        return False
    paths = [path] if path is not None else [Path(k) for k in _sizes]
    return any(disk_full(q) for q in paths)


def no_space_error(exc: BaseException) -> InputError:
    """The one-line error of a write that ran out of space (final name, estimate)."""
    fname = None
    e: BaseException | None = exc
    while e is not None and fname is None:
        fname = getattr(e, "filename", None)
        e = e.__cause__ or e.__context__
    key = None
    if fname:
        p = Path(os.fspath(fname))
        final = _TMP_NAME_RE.sub("", p.name)
        key = _key(p.parent / final.lstrip(".")) if final != p.name else _key(p)
    if key is None or key not in _sizes:
        full = [k for k in _sizes if disk_full(k)]
        key = full[0] if full else next(iter(_sizes), None)
    if key is None:
        where = fname or "the outputs"
        return InputError(f"no space left on {device_name(where)} for {where}")
    _n, name, shown = _sizes[key]
    return InputError(no_space_message(key, name, shown))


_TMP_NAME_RE = re.compile(r"\.(?:wgtmp|wgold)-\d+-.*$")


# ------------------------------------------------------------------------------ locks
#: Suffix of the lock file beside every output while a run writes it.
LOCK_SUFFIX = ".lock"

_lock_guard = threading.RLock()
_held: dict[str, _Held] = {}
_local = threading.local()
_command: list[str] = []


class _Held:
    """One output this process holds the lock of (counted: nested scopes share it)."""

    __slots__ = ("lock", "file", "ident", "folder", "count")

    def __init__(self, lock, file: Path, ident: tuple[int, int], folder: bool):
        self.lock = lock
        self.file = file
        self.ident = ident
        self.folder = folder
        self.count = 1


class _Replaced(Exception):
    """The lock file was removed or replaced between opening and locking it: try again."""


def _scopes() -> list[list[str]]:
    stack = getattr(_local, "scopes", None)
    if stack is None:
        stack = _local.scopes = []
    return stack


def set_command(argv: Iterable[str]) -> None:
    """Record the command line that the lock files name (the CLI calls it at start-up)."""
    _command[:] = ["wetgranular", *(str(a) for a in argv)]


def lock_file(final: str | os.PathLike) -> Path:
    """The lock file of the output ``final``: ``NAME.lock`` beside it (a long name hashed)."""
    p = Path(os.fspath(final))
    return _folder(p) / (_stem(p) + LOCK_SUFFIX)


def _holder_text() -> bytes:
    import datetime
    import json
    import socket
    import sys

    cmd = " ".join(_command or ["python", *sys.argv])
    if len(cmd) > 300:
        cmd = cmd[:297] + "..."
    since = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    info = {"pid": os.getpid(), "host": socket.gethostname(), "command": cmd, "since": since}
    return (json.dumps(info) + "\n").encode()


def _read_holder(path: Path) -> dict | None:
    import json

    try:
        with open(path, "rb") as fh:
            info = json.loads(fh.read(4096).decode("utf-8", errors="replace"))
    except (OSError, ValueError):
        return None
    return info if isinstance(info, dict) else None


def _read_holder_soon(path: Path, wait: float = 0.5) -> dict | None:
    """The holder's details, re-read for up to ``wait`` s while the file holds none.

    A holder writes them just after it takes the flock (``on_acquired`` truncates, then
    writes): a writer refused in between read an empty file and named "another process".
    """
    import time

    deadline = time.monotonic() + wait
    while (info := _read_holder(path)) is None and time.monotonic() < deadline:
        time.sleep(0.01)
    return info


def _pid_of(info: dict | None) -> int | None:
    pid = (info or {}).get("pid")
    return pid if isinstance(pid, int) and not isinstance(pid, bool) and pid > 0 else None


def _dead_here(info: dict | None) -> bool:
    """Whether the lock's holder was a process of this host that no longer runs."""
    import socket

    pid = _pid_of(info)
    return pid is not None and info.get("host") == socket.gethostname() and not _pid_alive(pid)


def _covered(key: str) -> bool:
    """Whether ``key`` lies inside an output folder this process holds the lock of."""
    return any(h.folder and key.startswith(k.rstrip(os.sep) + os.sep) for k, h in _held.items())


def lock_output(
    path: str | os.PathLike, name: str = "out", *, shown: str | None = None, folder: bool = False
) -> Path | None:
    """Take the lock of an output for the rest of the innermost :func:`locked_outputs` block.

    The lock is an ``flock`` on ``NAME.lock`` beside the output (the ``filelock`` package),
    so the kernel frees it when its holder dies however it dies.  The file holds the holder's
    pid, host, command line and start time, for the message a second writer gets.  A lock
    file left by a killed run (not locked, or locked only by an orphaned child of a holder
    that no longer runs on this host) is taken over.  Outside a :func:`locked_outputs` block,
    and for a file inside an output folder this process already holds, nothing is locked.

    Parameters
    ----------
    path : str or os.PathLike
        The output (already checked by :func:`check_output`).
    name : str
        Option name for the message.
    shown : str, optional
        The path as the user wrote it (default ``path``).
    folder : bool
        The output is a folder that files are written into (files inside it need no lock
        of their own).

    Returns
    -------
    pathlib.Path or None
        The lock file, or None if nothing was locked.

    Raises
    ------
    InputError
        ``NAME='PATH' is not allowed: it is being written by pid N (COMMAND) since TIME; wait
        or remove LOCK``.
    """
    stack = _scopes()
    if not stack:
        return None
    p = Path(os.fspath(path))
    key = _key(p)
    with _lock_guard:
        held = _held.get(key)
        if held is not None:
            held.count += 1
            stack[-1].append(key)
            return held.file
        if _covered(key):
            return None
        lf = lock_file(p)
        held = _acquire(lf, p, name, shown if shown is not None else os.fspath(path), folder)
        if held is None:
            return None
        _held[key] = held
        stack[-1].append(key)
        return lf


_NO_FLOCK = {errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOLCK}


def _acquire(lf: Path, p: Path, name: str, shown: str, folder: bool) -> _Held | None:
    import filelock

    ident: list[tuple[int, int]] = []
    stale: list[dict] = []

    def on_acquired(fd: int) -> None:
        st, fst = os.stat(lf), os.fstat(fd)
        if (st.st_dev, st.st_ino) != (fst.st_dev, fst.st_ino):
            raise _Replaced  # a releasing holder removed it: lock the new one
        old = os.pread(fd, 4096, 0)
        if old.strip():
            import json

            with contextlib.suppress(ValueError):
                stale.append(json.loads(old.decode("utf-8", errors="replace")))
        data = _holder_text()
        os.ftruncate(fd, 0)
        os.pwrite(fd, data, 0)
        ident.append((fst.st_dev, fst.st_ino))

    def bad(why: str) -> InputError:
        return InputError(f"{name}={shown!r} is not allowed: {why}")

    broken = False
    for _attempt in range(8):
        ident.clear()
        stale.clear()
        lock = filelock.FileLock(
            lf, timeout=0, blocking=False, thread_local=False, on_acquired=on_acquired
        )
        try:
            lock.acquire()
        except _Replaced:
            continue
        except filelock.Timeout:
            info = _read_holder_soon(lf)
            if not broken and _dead_here(info):
                # its holder is gone but a child it forked still holds the flock: break it
                log.info("removing the lock %s of pid %s, which no longer runs", lf, info["pid"])
                with contextlib.suppress(OSError):
                    lf.unlink()
                broken = True
                continue
            pid = _pid_of(info)
            who = (
                f"pid {pid} ({info.get('command', '?')}) since {info.get('since', '?')}"
                if pid is not None
                else "another process"
            )
            host = (info or {}).get("host")
            import socket

            if host and host != socket.gethostname():
                who = who.replace(f"pid {pid}", f"pid {pid} on {host}", 1)
            raise bad(f"it is being written by {who}; wait or remove {str(lf)!r}") from None
        except OSError as exc:
            if exc.errno in _NO_FLOCK:  # a file system without flock: write unlocked
                log.info("cannot lock %s (%s): written without a lock", lf, exc.strerror)
                with contextlib.suppress(OSError):
                    if lf.stat().st_size == 0:
                        lf.unlink()
                return None
            raise bad(
                f"its lock file {str(lf)!r} cannot be created ({os.strerror(exc.errno or 0)})"
            ) from None
        if stale:
            pid = _pid_of(stale[0])
            log.info("cleared the stale lock %s of a killed run (pid %s)", lf, pid)
        return _Held(lock, lf, ident[0], folder)
    raise bad(f"its lock file {str(lf)!r} keeps being replaced by another process")


def _unlock(key: str) -> None:
    with _lock_guard:
        held = _held.get(key)
        if held is None:
            return
        held.count -= 1
        if held.count > 0:
            return
        del _held[key]
        try:
            st = os.stat(held.file)
            if (st.st_dev, st.st_ino) == held.ident:
                os.unlink(held.file)  # removed while still locked: no one can lock it after
        except OSError:
            pass
        finally:
            with contextlib.suppress(Exception):
                held.lock.release()


@contextlib.contextmanager
def locked_outputs() -> Iterator[None]:
    """A block in which every output that is checked stays locked until the block ends.

    Every CLI command runs in one (so a second run writing the same output is refused in
    one line, see :func:`lock_output`), and so do :func:`wetgranular.diagram` and
    :func:`wetgranular.apps.design` for their store or folder, and :func:`atomic_path` for its
    file.  Blocks nest; a lock is released and its lock file removed when the block that
    took it ends, however it ends.  Usable as a decorator.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from wetgranular.base.io import check_output, locked_outputs
    >>> out = Path(tempfile.mkdtemp()) / "a.csv"
    >>> with locked_outputs():
    ...     _ = check_output(out)
    ...     print(sorted(p.name for p in out.parent.iterdir()))
    ['a.csv.lock']
    >>> sorted(p.name for p in out.parent.iterdir())
    []
    """
    stack = _scopes()
    stack.append([])
    try:
        yield
    finally:
        for key in reversed(stack.pop()):
            _unlock(key)


def held_locks() -> list[Path]:
    """Lock files this process holds now (for tests and diagnostics)."""
    with _lock_guard:
        return [h.file for h in _held.values()]


# ------------------------------------------------------------------------------ all or nothing
class _Group:
    __slots__ = ("pending", "after", "folders")

    def __init__(self) -> None:
        self.pending: list[tuple[Path, Path, bool]] = []
        self.after: list = []
        self.folders: list[Path] = []


def _group() -> _Group | None:
    return getattr(_local, "group", None)


@contextlib.contextmanager
def all_or_nothing() -> Iterator[None]:
    """A block whose outputs appear together: every rename waits until the block ends.

    Inside it, :func:`atomic_path` and :func:`commit` leave the complete temporary files in
    place; when the block ends without error they are all renamed onto their final names
    (SIGINT and SIGTERM held off for those few renames), and if it fails or is interrupted
    they are all removed, with the folders :func:`make_folder` created.  Commands with
    several outputs (a dataset and its CSV and figure) run in one, so that an interrupted
    run leaves none of them.  A nested block joins the outer one.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from wetgranular.base.io import all_or_nothing, write_text
    >>> folder = Path(tempfile.mkdtemp())
    >>> try:
    ...     with all_or_nothing():
    ...         _ = write_text(folder / "a.csv", "one")
    ...         raise KeyboardInterrupt
    ... except KeyboardInterrupt:
    ...     pass
    >>> list(folder.iterdir())
    []
    """
    if _group() is not None:
        yield
        return
    g = _local.group = _Group()
    try:
        with _sigterm_raises():
            try:
                yield
            except BaseException:
                for tmp, _final, discard in g.pending:
                    if discard:
                        _remove(tmp)
                for d in reversed(g.folders):
                    with contextlib.suppress(OSError):
                        d.rmdir()  # only if empty
                raise
            _local.group = None
            check_interrupted()
            with signals_held():  # the renames and their clean-up, then a held Ctrl-C
                for tmp, final, _discard in g.pending:
                    _commit_now(tmp, final)
                for fn in g.after:
                    fn()
    finally:
        _local.group = None


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back for the block (delivered when it ends).

    Blocking them in the main thread (``pthread_sigmask``) is not enough once the process
    has other threads (numba's workers, a progress bar's monitor): the kernel then hands the
    signal to one of those, and Python runs its handler in the main thread all the same, in
    the middle of the block.  So the block also replaces both Python handlers by one that
    notes the signal; when it ends the handlers are restored and a noted signal is raised
    again (``signal.raise_signal``), reaching the handler that was there before.
    """
    sigs = (signal.SIGINT, signal.SIGTERM)
    main = threading.current_thread() is threading.main_thread()
    if not main or not hasattr(signal, "pthread_sigmask"):  # pragma: no cover
        yield
        return
    noted: list[int] = []

    def note(signum, frame):  # noqa: ARG001
        noted.append(signum)

    prev = {s: signal.signal(s, note) for s in sigs}
    old = signal.pthread_sigmask(signal.SIG_BLOCK, set(sigs))
    try:
        yield
    finally:
        for s, handler in prev.items():
            signal.signal(s, handler if handler is not None else signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
        for s in dict.fromkeys(noted):
            signal.raise_signal(s)


def after_commit(fn) -> None:
    """Call ``fn()`` once the outputs are in place: now, or when :func:`all_or_nothing` ends."""
    g = _group()
    if g is None:
        fn()
    else:
        g.after.append(fn)


def make_folder(path: str | os.PathLike) -> Path:
    """Create an output folder (and missing parents); a failed group removes it if empty.

    Inside :func:`all_or_nothing`, the folders created here are removed again (when empty)
    if the block fails or is interrupted.
    """
    p = Path(os.fspath(path))
    missing = []
    q = p
    while not q.exists():
        missing.append(q)
        if q.parent == q:
            break
        q = q.parent
    p.mkdir(parents=True, exist_ok=True)
    g = _group()
    if g is not None:
        g.folders.extend(reversed(missing))
    return p


# ------------------------------------------------------------------------------ resume notes
_notes: list = []


def note_resumable(fn) -> object:
    """Register ``fn() -> str | None``: what an interrupted run keeps, for its one line.

    The CLI prints ``interrupted: <the latest note>`` on Ctrl-C (or plain ``interrupted``
    when every note returns None).  Returns a handle for :func:`drop_note`.
    """
    _notes.append(fn)
    return fn


def drop_note(handle: object) -> None:
    """Forget a note of :func:`note_resumable` (its run finished)."""
    with contextlib.suppress(ValueError):
        _notes.remove(handle)


def resumable_note() -> str | None:
    """What the latest interrupted run keeps for a resume, or None."""
    for fn in reversed(_notes):
        with contextlib.suppress(Exception):
            text = fn()
            if text:
                return str(text)
    return None


# ------------------------------------------------------------------------------ signals
_sig_lock = threading.Lock()
_sig_depth = 0
_sig_prev: object = None


class Terminated(SystemExit):
    """Raised in the main thread when SIGTERM arrives inside an atomic write."""


def _on_sigterm(signum, frame):  # noqa: ARG001
    raise Terminated(128 + signal.SIGTERM)


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """Turn SIGTERM into an exception for the duration, so temporary files are removed."""
    global _sig_depth, _sig_prev
    main = threading.current_thread() is threading.main_thread()
    installed = False
    if main:
        with _sig_lock:
            if _sig_depth == 0:
                prev = signal.getsignal(signal.SIGTERM)
                if prev in (signal.SIG_DFL, None):
                    _sig_prev = prev
                    signal.signal(signal.SIGTERM, _on_sigterm)
                    installed = True
                else:
                    _sig_prev = None
            else:
                installed = (
                    _sig_prev is not None or signal.getsignal(signal.SIGTERM) is _on_sigterm
                )
            _sig_depth += 1
    try:
        yield
    finally:
        if main:
            with _sig_lock:
                _sig_depth -= 1
                if _sig_depth == 0 and installed and _sig_prev is not None:
                    signal.signal(signal.SIGTERM, _sig_prev)


# ------------------------------------------------------------------------------ leftovers
_TMP_RE = re.compile(rf"\.{_TMP_TAG}-(\d+)-")
_OLD_RE = re.compile(rf"\.{_OLD_TAG}-(\d+)-")


def recover(final: str | os.PathLike) -> list[Path]:
    """Repair what a killed writer of ``final`` left behind; return the paths removed.

    * An interrupted swap (``.NAME.wgold-PID-...`` of a dead process): if ``final`` is
      missing, the old store is renamed back (the new one never arrived); otherwise the new
      store is in place and the old one is deleted.
    * Temporary files and folders ``.NAME.wgtmp-PID-...`` of dead processes are removed.
    * The lock file ``NAME.lock`` of a killed writer (a dead process of this host) is removed.
    """
    p = target(final)
    parent = _folder(p)
    if not parent.is_dir():
        return []
    stem = "." + _stem(p) + "."
    removed: list[Path] = []
    lf = lock_file(p)
    if lf.is_file() and _dead_here(_read_holder(lf)):
        with contextlib.suppress(OSError):
            lf.unlink()
            removed.append(lf)
    try:
        entries = [e for e in os.listdir(parent) if e.startswith(stem)]
    except OSError:
        return []
    for entry in sorted(entries):
        rest = entry[len(stem) - 1 :]
        m_old = _OLD_RE.match(rest)
        m_tmp = _TMP_RE.match(rest)
        m = m_old or m_tmp
        if m is None or _pid_alive(int(m.group(1))):
            continue
        e = parent / entry
        if m_old is not None and not os.path.lexists(p):
            os.replace(e, p)  # the swap died before the new store arrived: roll back
            continue
        _remove(e)
        removed.append(e)
    return removed


def temp_path(final: str | os.PathLike, *, directory: bool = False) -> Path:
    """Create a temporary file (or empty folder) beside ``final`` named for :func:`recover`.

    The caller writes it and hands it to :func:`commit`, or removes it on failure; prefer
    :func:`atomic_path`, which does both.
    """
    p = target(final)
    return _tmp_name(p, _folder(p), _TMP_TAG, directory)


def _tmp_name(final: Path, folder: Path, tag: str, directory: bool) -> Path:
    prefix = f".{_stem(final)}.{tag}-{os.getpid()}-"
    if directory:
        tmp = Path(tempfile.mkdtemp(prefix=prefix, suffix=final.suffix, dir=folder))
        return tmp
    fd, name = tempfile.mkstemp(prefix=prefix, suffix=final.suffix, dir=folder)
    os.close(fd)
    return Path(name)


# ------------------------------------------------------------------------------ writing
@contextlib.contextmanager
def atomic_path(
    final: str | os.PathLike, *, directory: bool = False, name: str = "out"
) -> Iterator[Path]:
    """Yield a temporary path beside ``final``; on success it replaces ``final`` atomically.

    Parameters
    ----------
    final : str or os.PathLike
        Output path (checked with :func:`check_output`; a symlink is followed).
    directory : bool
        The output is a directory (zarr store).  The yielded path does not exist yet; the
        writer creates it.  An existing store is swapped out (see the module docstring).
    name : str
        Option name used in error messages.

    Yields
    ------
    pathlib.Path
        Temporary path with the same suffix as ``final`` (writers that infer the format from
        the name behave the same).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from wetgranular.base.io import atomic_path
    >>> final = Path(tempfile.mkdtemp()) / "out.txt"
    >>> with atomic_path(final) as tmp:
    ...     _ = tmp.write_text("done")
    ...     print(final.exists())
    False
    >>> final.read_text(), oct(final.stat().st_mode & 0o777) != "0o600"
    ('done', True)
    """
    with locked_outputs():
        p = check_output(final, name, directory=directory, space=False)
        folder = _folder(p)
        recover(p)
        with _sigterm_raises():
            tmp = _tmp_name(p, folder, _TMP_TAG, directory)
            if directory:
                os.rmdir(tmp)  # the writer creates the store itself
            try:
                yield tmp
                if not os.path.lexists(tmp):
                    raise FileNotFoundError(
                        errno.ENOENT, "the writer produced no output", str(tmp)
                    )
                commit(tmp, p)
            except BaseException as exc:
                _remove(tmp)
                if is_no_space(exc, p):  # named as the command's option checked it
                    _n, opt, shown = _sizes.get(_key(p), (0.0, name, str(final)))
                    raise InputError(no_space_message(p, opt, shown)) from None
                raise


def commit(tmp: str | os.PathLike, final: str | os.PathLike, *, keep: bool = False) -> Path:
    """Move the complete file or store ``tmp`` (same file system) onto ``final``.

    Sets the usual mode, flushes to disk, then renames (a file) or swaps (a directory over an
    existing store: old aside, new in, old deleted).  Inside :func:`all_or_nothing` the move
    waits for the end of the block; if the block fails, ``tmp`` is removed, unless ``keep``
    (a sweep's checkpoint store, kept for a resume).
    """
    check_interrupted()  # a Ctrl-C that a library swallowed: no output appears
    g = _group()
    if g is not None:
        g.pending.append((Path(tmp), target(final), not keep))
        return target(final)
    return _commit_now(tmp, final)


def _commit_now(tmp: str | os.PathLike, final: str | os.PathLike) -> Path:
    tmp, p = Path(tmp), target(final)
    folder = _folder(p)
    _chmod_tree(tmp)
    _fsync_path(tmp)
    if tmp.is_dir() and os.path.lexists(p):
        _swap(tmp, p, folder)
    else:
        os.replace(tmp, p)
    _fsync_dir(folder)
    return p


def _exchange(a: Path, b: Path) -> bool:
    """Exchange two paths atomically (Linux ``renameat2``); False where unsupported."""
    global _RENAMEAT2
    if _RENAMEAT2 is False:
        return False
    try:
        if _RENAMEAT2 is None:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            _RENAMEAT2 = libc.renameat2
            _RENAMEAT2.argtypes = [
                ctypes.c_int,
                ctypes.c_char_p,
                ctypes.c_int,
                ctypes.c_char_p,
                ctypes.c_uint,
            ]
        at_fdcwd, rename_exchange = -100, 2
        rc = _RENAMEAT2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange)
    except (AttributeError, OSError):
        _RENAMEAT2 = False
        return False
    if rc != 0:
        import ctypes

        err = ctypes.get_errno()
        if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
            return False
        raise OSError(err, os.strerror(err), str(b))
    return True


_RENAMEAT2: object = None


def _swap(new: Path, final: Path, folder: Path) -> None:
    """Replace the directory ``final`` by ``new`` so that ``final`` always holds one store.

    Where the kernel can exchange two names atomically (Linux ``renameat2``), the stores
    trade places in one step and the old one (now under the temporary name) is deleted.
    Elsewhere: the old store is renamed aside, the new one renamed in, then the old one
    deleted; a kill between the two renames leaves ``final`` absent for an instant, and the
    next run's :func:`recover` renames the old store back.
    """
    if _exchange(new, final):
        # ``new`` (a temporary name) now holds the old store; a kill while deleting it leaves
        # a temporary that recover() removes
        _fsync_dir(folder)
        shutil.rmtree(new, ignore_errors=True)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{_stem(final)}.{_OLD_TAG}-{os.getpid()}-", dir=folder))
    os.rmdir(old)
    os.replace(final, old)  # 1. old aside (final briefly absent: recover() rolls back)
    try:
        os.replace(new, final)  # 2. the new one in
    except BaseException:
        if not os.path.lexists(final):
            os.replace(old, final)
        raise
    _fsync_dir(folder)
    shutil.rmtree(old, ignore_errors=True)  # 3. the old one gone (recover() finishes it)


def write_text(final: str | os.PathLike, text: str, *, name: str = "out") -> Path:
    """Write ``text`` (UTF-8, newlines as given) atomically to ``final``; return the path."""
    with atomic_path(final, name=name) as tmp, open(tmp, "w", encoding="utf-8", newline="") as fh:
        fh.write(text)
    return Path(final)


def write_bytes(final: str | os.PathLike, data: bytes, *, name: str = "out") -> Path:
    """Write ``data`` atomically to ``final``; return the path."""
    with atomic_path(final, name=name) as tmp:
        tmp.write_bytes(data)
    return Path(final)


@contextlib.contextmanager
def output_folder(path: str | os.PathLike, *, name: str = "out") -> Iterator[Path]:
    """Create the output folder ``path`` if missing; remove it again if the block fails empty.

    Files inside are written with :func:`atomic_path`.  If the folder did not exist and the
    block raises, the folder is removed when nothing was written into it.  The folder is
    locked (:func:`lock_output`) for the block.
    """
    with locked_outputs():
        p = check_output(path, name, folder=True, space=False)
        with _sigterm_raises():
            created = not p.exists()
            if created:
                p.mkdir()
                os.chmod(p, 0o777 & ~umask())
            try:
                yield p
            except BaseException:
                if created:
                    with contextlib.suppress(OSError):
                        p.rmdir()  # only if empty
                raise


def install_sigterm_handler() -> None:
    """Make SIGTERM raise :class:`Terminated` in the main thread for the whole process.

    The CLI calls it at start-up, so that every ``finally`` block (temporary files, partial
    stores, progress bars) runs when the command is terminated.
    """
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _on_sigterm)


# ------------------------------------------------------------------------------ Ctrl-C
_interrupt_seen = threading.Event()


def _on_sigint(signum, frame):  # noqa: ARG001
    _interrupt_seen.set()
    if _inside_numba(frame):
        _ask_again()  # raised at the first Python line outside numba
        return
    raise KeyboardInterrupt


def _numba_dirs() -> tuple[str, ...]:
    import sys

    dirs = []
    for name in ("numba", "llvmlite"):
        mod = sys.modules.get(name)
        if mod is not None and getattr(mod, "__file__", None):
            dirs.append(os.path.dirname(mod.__file__) + os.sep)
    return tuple(dirs)


def _inside_numba(frame) -> bool:
    """Whether the main thread is inside numba: its Python code, or its compiler lock held.

    A ``KeyboardInterrupt`` raised there can crash the process.  Measured on ``bifurcation``
    (SIGINT sent at a chosen delay, 6 to 20 runs each): when the kernel returns, numba boxes its
    result and runs a line of its own Python (``numba.core.serialize``) for each array's
    dtype; an interrupt raised there left a NULL in the returned tuple and the interpreter
    crashed unpacking it (SIGSEGV, 13 of 20 interrupts sent then); one raised while numba
    loaded a kernel from its cache crashed in ``codegen.set_env`` (1 in 15 at that moment).
    The compiler lock also covers wetgranular's own Python that numba calls while it
    compiles (typing and overloads).
    """
    import sys

    dirs = _numba_dirs()
    if not dirs:
        return False
    if frame is not None and frame.f_code.co_filename.startswith(dirs):
        return True
    lock = sys.modules.get("numba.core.compiler_lock")
    return lock is not None and bool(lock.global_compiler_lock.is_locked())


_again: dict[str, threading.Timer] = {}


def _ask_again(delay: float = 0.02) -> None:
    """Send SIGINT to this process again in ``delay`` s (s): the held Ctrl-C's next chance."""
    old = _again.get("timer")
    if old is not None and old.is_alive():
        return
    t = threading.Timer(delay, os.kill, (os.getpid(), signal.SIGINT))
    t.daemon = True
    _again["timer"] = t
    t.start()


def _stop_asking() -> None:
    """Cancel a pending :func:`_ask_again` (a signal it already sent is handled first)."""
    t = _again.pop("timer", None)
    if t is not None:
        t.cancel()
        t.join()


@contextlib.contextmanager
def sigint_remembered() -> Iterator[None]:
    """For the block, remember every Ctrl-C, also one that a library swallows.

    A ``KeyboardInterrupt`` raised inside a ctypes callback (llvmlite, while numba compiles a
    kernel) is printed as "Exception ignored" and dropped, and ``except Exception`` around a
    kernel swallows the ``SystemError`` that carries it: the command then ran on and wrote its
    outputs.  Inside this block (the CLI runs every command in one) SIGINT is also recorded,
    and :func:`check_interrupted` (called before any output is moved into place and after
    every sweep block) raises it again.  Where SIGINT is ignored (a background job) it stays
    ignored.  Such a swallowed interrupt is not reported as "Exception ignored" either.

    A Ctrl-C that arrives while the main thread is inside numba (compiling or loading a
    kernel, boxing a kernel's result) is held and raised at the first Python line outside
    it (the signal is sent again every 20 ms until then): raised inside, it could crash the
    process (SIGSEGV; see :func:`_inside_numba`).  On a cold cache a Ctrl-C during a compile
    thus waits for that kernel's compile to end.
    """
    import sys

    main = threading.current_thread() is threading.main_thread()
    prev = signal.getsignal(signal.SIGINT) if main else None
    installed = main and prev is signal.default_int_handler
    _interrupt_seen.clear()
    hook = sys.unraisablehook

    def unraisable(info) -> None:
        if isinstance(info.exc_value, KeyboardInterrupt):
            _interrupt_seen.set()  # no "Exception ignored" traceback: the CLI says it once
            return
        hook(info)

    if installed:
        signal.signal(signal.SIGINT, _on_sigint)
    sys.unraisablehook = unraisable
    try:
        yield
    finally:
        try:
            _stop_asking()  # no re-send after the block (a held Ctrl-C is also in _interrupt_seen)
        finally:
            sys.unraisablehook = hook
            if installed:
                signal.signal(signal.SIGINT, prev)
            _interrupt_seen.clear()


def check_interrupted() -> None:
    """Raise ``KeyboardInterrupt`` if Ctrl-C arrived (see :func:`sigint_remembered`)."""
    if _interrupt_seen.is_set():
        raise KeyboardInterrupt


# ---------------------------------------------------------------------------- JSON documents
#: Layout version of every JSON document (``"schema": "wetgranular.NAME/VERSION"``).  A
#: renamed or removed key or a changed unit is a breaking change: bump the version, list it
#: in CHANGELOG.md and keep the old key beside the new one for one release.
JSON_SCHEMAS: dict[str, int] = {
    "params": 2,
    "point": 2,
    "trajectory": 2,
    "bifurcation": 2,
    "onset-observables": 2,
    "boundaries": 2,
    "calibrate": 2,
    "design": 2,
    "stability": 2,
    "compare": 2,
    "mobility": 2,
    "strobe": 2,
    "accel": 2,
    "melt": 2,
    "lattice": 2,
    "pattern": 2,
    "pattern-link": 2,
    "dem": 2,
    "dem-compare": 2,
    "dem-pulloff": 2,
    "dem-measure": 1,
    # registered late (the commands printed a traceback: "unknown JSON schema")
    "diagram": 1,
    "phase-diagram": 1,
    "collapse": 1,
    "reproduce": 1,
    "coexistence": 1,
    "explore": 1,
    "synth": 1,
}

#: Units of the numbers of the JSON documents, by key name wherever the key appears ("1":
#: dimensionless; counts and indices are "1" too).  Keys whose name ends in a unit
#: (``_hz``, ``_m``, ``_s``, ``_rad`` ... see :data:`JSON_SUFFIX_UNITS`) need no entry.
JSON_UNITS: dict[str, str] = {
    # counts of cells per state (diagram, phase-diagram: "states")
    "no_detachment": "1",
    "sticking": "1",
    "periodic": "1",
    "chaotic": "1",
    "unresolved": "1",
    "hysteresis_cells": "1",
    "restitution": "1",
    "restitution_lid": "1",
    "mass_relative_error": "1",
    "f": "Hz",
    "f_min": "Hz",
    "frequency": "Hz",
    "gamma": "1",
    "gamma_low": "1",
    "gamma_high": "1",
    "gamma_tilde": "1",
    "gamma_tilde_c": "1",
    "gamma_fundamental": "1",
    "gamma_obs": "1",
    "gamma_model": "1",
    "n": "1",
    "cycles": "cycle",
    "stick_period": "cycle",
    "attractor_period": "cycle",
    "periodicity": "cycle",
    "period": "cycle",
    "lyapunov": "1/cycle",
    "mass": "kg",
    "bead_diameter": "m",
    "bead_density": "kg/m^3",
    "packing_fraction": "1",
    "packing_fraction_2d": "1",
    "liquid_content": "1",
    "bridges_per_bead": "1",
    "bridge_volume": "m^3",
    "surface_tension": "N/m",
    "contact_angle": "rad",
    "container_radius": "m",
    "container_height": "m",
    "gravity": "m/s^2",
    "cycle_cap": "cycle",
    "rupture_rtol": "1",
    "recurrence_tol": "rad",
    "h": "m",
    "filling_fraction": "1",
    "N_c": "1",
    "F_b": "N",
    "a_b": "m/s^2",
    "a_l": "m/s^2",
    "L": "m",
    "V_b": "m^3",
    "s_c": "m",
    "bottom_impact_velocity": "m/s",
    "lid_impact_velocity": "m/s",
    "dissipated_energy": "J/kg",
    "flight_fraction": "1",
    "stuck_bottom_fraction": "1",
    "stuck_lid_fraction": "1",
    "lid_impact_phase": "rad",
    "basin_fraction": "1",
    "n_cells": "1",
    "n_starts": "1",
    "starts_used": "1",
    "n_attractors": "1",
    "k": "cycle",
    "uncertainty": "1",
    "value": "1",
    "delta": "1",
    "up": "1",
    "down": "1",
    "level": "sigma",
    "rms": "1",
    "residual": "1",
    "residuals": "1",
    "seed": "1",
    "threads": "1",
    "index": "1",
    "line": "1",
    "step": "1",
    "spread": "1",
    "n_runs": "1",
    "lid_line": "1",
    "gamma_below": "1",
    "gamma_above": "1",
    "ratio": "1",
    "impacts": "1",
    "period_before": "cycle",
    "period_after": "cycle",
    "model_period": "cycle",
    "dem_period": "cycle",
    "model_neff_period": "cycle",
    "sigma": "1",
    "confidence": "1",
    "phase_index": "1",
    "frames": "1",
    "map_shape": "px",
    "onset_err": "1",
    "end_err": "1",
    "gamma_min": "1",
    "gamma_max": "1",
    "cells": "1",
    "rank": "1",
    "columns": "1",
    "defects_three_phases": "1",
    "event_cap_hits": "1",
    "us_per_column_cycle": "us/(column cycle)",
    "column_period_histogram": "1 (columns)",
    "front_length": "ell",
    "mean_front_speed": "ell/tau",
    "steps": "1",
    "steps_per_second": "1/s",
}

#: Units implied by the end of a key's name (the longest matching suffix wins).
JSON_SUFFIX_UNITS: dict[str, str] = {
    "_hz": "Hz",
    "_Hz": "Hz",
    "_m": "m",
    "_mm": "mm",
    "_m2": "m^2",
    "_m3": "m^3",
    "_s": "s",
    "_ms": "ms",
    "_rad": "rad",
    "_deg": "deg",
    "_kg": "kg",
    "_per_m": "1/m",
    "_m_per_s": "m/s",
    "_m_s": "m/s",
    "_per_cycle": "1/cycle",
    "_m_per_cycle": "m/cycle",
    "_columns_per_cycle": "column/cycle",
    "_cycles": "cycle",
    "_j_per_kg": "J/kg",
    "_fraction": "1",
    "_ratio": "1",
    "_d": "bead diameter",
    "_px": "px",
    "_sigma": "sigma",
    "_tau": "tau",
    "_per_tau": "1/tau",
    "_ell": "ell",
}

#: Keys counting whole things: an integral float under such a key is written as an integer.
JSON_INTEGER_KEYS = frozenset({"cycles", "cycle_cap", "n_starts", "n_cells", "periods"})


def _is_number(x: object) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def json_unit(key: str, units: dict[str, str] | None = None) -> str | None:
    """The unit of the number(s) under ``key``: ``units``, :data:`JSON_UNITS`, its suffix."""
    if units and key in units:
        return units[key]
    if key in JSON_UNITS:
        return JSON_UNITS[key]
    if key.endswith("]") and " [" in key:  # a table column named with its unit: "area [Hz]"
        return key[key.rindex(" [") + 2 : -1]
    if key.startswith("n_") or key.startswith("number_"):
        return "1"
    best = None
    for suffix, unit in JSON_SUFFIX_UNITS.items():
        if key.endswith(suffix) and (best is None or len(suffix) > len(best[0])):
            best = (suffix, unit)
    return best[1] if best else None


def _numeric_keys(
    obj: object, found: set[str], key: str | None = None, nulls: set[str] | None = None
) -> None:
    if isinstance(obj, dict):
        counted = bool(obj) and key is not None and all(str(k).isdigit() for k in obj)
        for k, v in obj.items():  # a histogram {"2": 30, ...}: its numbers are the parent's
            if k != "units":
                _numeric_keys(v, found, key if counted else str(k), nulls)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            _numeric_keys(v, found, key, nulls)
    elif key is not None and (_is_number(obj) or (obj is None and nulls is not None)):
        (found if obj is not None else nulls).add(key)  # type: ignore[union-attr]


def _integers(obj: object, key: str | None = None) -> object:
    if isinstance(obj, dict):
        return {k: _integers(v, str(k)) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_integers(v, key) for v in obj]
    if key in JSON_INTEGER_KEYS and isinstance(obj, float) and obj.is_integer():
        return int(obj)
    return obj


def missing_units(doc: dict) -> list[str]:
    """Keys of numbers in ``doc`` that its ``units`` table does not cover (should be none)."""
    found: set[str] = set()
    _numeric_keys(doc, found)
    table = doc.get("units", {}) if isinstance(doc, dict) else {}
    return sorted(k for k in found if k not in table)


def json_document(
    obj: dict | list, schema: str, *, units: dict[str, str] | None = None, key: str = "items"
) -> dict:
    """A JSON document: ``schema`` (name and version), the data, and ``units`` of its numbers.

    Parameters
    ----------
    obj : dict or list
        The data; a list is put under ``key``.
    schema : str
        A name of :data:`JSON_SCHEMAS`; the document gets ``"schema": "wetgranular.NAME/V"``.
    units : dict, optional
        Units by key name beyond :data:`JSON_UNITS` (and an ``obj["units"]`` table, merged).

    Returns
    -------
    dict
        ``{"schema": ..., **obj, "units": {key: unit}}``: every key under which a number
        appears (at any depth) is in ``units`` (keys of unknown unit are logged; a null
        under a key of known unit gets it too); integral floats of counting keys
        (``cycles``) are integers.

    Examples
    --------
    >>> d = json_document({"f": 60.0, "cycles": 4.0, "stick_period_ms": 2}, "point")
    >>> d["schema"], d["cycles"], d["units"]
    ('wetgranular.point/2', 4, {'cycles': 'cycle', 'f': 'Hz', 'stick_period_ms': 'ms'})
    """
    if schema not in JSON_SCHEMAS:
        raise ValueError(f"unknown JSON schema {schema!r}")
    body = {key: obj} if isinstance(obj, list) else dict(obj)
    given = dict(body.pop("units", None) or {}) if isinstance(body.get("units"), dict) else {}
    given = {k: (v[0] if isinstance(v, (tuple, list)) else v) for k, v in given.items()}
    given.update(units or {})
    found: set[str] = set()
    nulls: set[str] = set()  # a number that is missing here (null): its unit when known
    _numeric_keys(body, found, None, nulls)
    table = {}
    for k in sorted(found | nulls):
        unit = json_unit(k, given)
        if unit is not None:
            table[k] = unit
        elif k in found:
            log.debug("JSON %s: no unit known for %r", schema, k)
    for k, v in given.items():
        table.setdefault(k, v)
    doc = {"schema": f"wetgranular.{schema}/{JSON_SCHEMAS[schema]}"}
    doc.update(_integers(body))  # type: ignore[arg-type]
    doc["units"] = dict(sorted(table.items()))
    return doc


# ------------------------------------------------------------------------------- progress
#: The logger of the progress lines and of the compile note (the CLI shows it on stderr
#: unless ``--quiet``; a library user sees it by configuring logging at INFO).
PROGRESS_LOGGER = "wetgranular.progress"


def _in_notebook() -> bool:
    """Whether this process is a Jupyter kernel (a module that only imported ipykernel is not)."""
    import sys

    if "ipykernel" not in sys.modules:
        return False
    shell = getattr(sys.modules.get("IPython"), "get_ipython", lambda: None)()
    return type(shell).__name__ == "ZMQInteractiveShell"


class _Lines:
    """Progress as log lines: one per step (up to 10 steps), else one per 10 %."""

    def __init__(self, total: int, desc: str, unit: str, initial: int = 0):
        import time

        self.total = max(0, int(total))
        self.desc = desc
        self.unit = unit
        self.n = int(initial)
        self.t0 = time.perf_counter()
        self.shown = self._mark(self.n)
        self.log = logging.getLogger(PROGRESS_LOGGER)

    def _mark(self, n: int) -> int:
        if self.total <= 10:
            return n
        return (10 * n) // max(1, self.total)

    def update(self, n: int = 1) -> None:
        import time

        check_interrupted()  # as :class:`_Checked`: a swallowed Ctrl-C stops the loop here
        self.n += int(n)
        mark = self._mark(self.n)
        if mark > self.shown:
            self.shown = mark
            pct = 100.0 * self.n / self.total if self.total else 100.0
            self.log.info(
                "%s: %d/%d %s (%.0f %%), %.1f s",
                self.desc,
                self.n,
                self.total,
                self.unit if self.unit.endswith("s") else self.unit + "s",
                pct,
                time.perf_counter() - self.t0,
            )

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def progress_bar(
    total: int,
    enabled: bool | None = None,
    desc: str = "",
    unit: str = "step",
    *,
    initial: int = 0,
    unit_scale: bool = False,
    delay: float = 1.0,
):
    """The one progress mechanism of the package (``diagram``, ``design``, ``reproduce``...).

    Parameters
    ----------
    total : int
        Steps to do (cells, sets, points, figures...).
    enabled : bool, optional
        ``True`` (what the CLI passes without ``--quiet``): a tqdm bar on a terminal or in a
        notebook, else one log line per step (up to 10 steps) or per 10 % on the
        ``wetgranular.progress`` logger, which the CLI shows on stderr.  ``None`` (the
        library default): a bar only when stdout and stderr are terminals, else nothing.
        ``False``: nothing.
    desc, unit : str
        Label and unit of the steps.
    initial : int
        Steps already done (a resumed run).
    unit_scale : bool
        tqdm's ``unit_scale`` (k, M for large counts).
    delay : float
        Seconds before a bar appears (s).

    Returns
    -------
    object
        With ``update(n)``, ``close()`` and use as a context manager.  Inside the CLI's
        :func:`sigint_remembered` block, ``update`` first raises a Ctrl-C that a library
        swallowed (:func:`check_interrupted`): every loop that moves a bar stops there.
    """
    import sys

    terminal = sys.stderr.isatty()
    if enabled is None:
        enabled = terminal and sys.stdout.isatty()
    if enabled and not (terminal or _in_notebook()):
        return _Lines(total, desc, unit, initial)
    # tqdm.auto only when a bar is shown: in a notebook without ipywidgets its import warns
    if enabled:
        from tqdm.auto import tqdm
    else:
        from tqdm import tqdm
    return _Checked(
        tqdm(
            total=total,
            initial=initial,
            unit=unit,
            unit_scale=unit_scale,
            desc=desc,
            delay=delay,
            disable=not enabled,
            leave=False,
        )
    )


class _Checked:
    """A tqdm bar whose ``update`` first raises a swallowed Ctrl-C (:func:`check_interrupted`).

    Every long loop of the package moves its bar once per chunk of work, so a Ctrl-C that a
    library swallowed (llvmlite's ctypes callbacks while numba loads or compiles a kernel)
    stops the loop at its next chunk instead of when it ends; the bar itself is unchanged
    (every other attribute is the bar's).
    """

    def __init__(self, bar):
        self._bar = bar

    def update(self, n: float = 1):
        check_interrupted()
        return self._bar.update(n)

    def __getattr__(self, name: str):
        return getattr(self._bar, name)

    def __enter__(self):
        self._bar.__enter__()
        return self

    def __exit__(self, *exc):
        return self._bar.__exit__(*exc)


def inner_progress(enabled: bool | None) -> bool | None:
    """``progress`` for the calls inside a step of an outer :func:`progress_bar`.

    They show their own bar on a terminal (None) but no lines of their own: the outer
    bar says one line per step.  ``False`` stays silent.
    """
    return None if enabled is None or enabled else False


def consolidate_zarr(path: str | os.PathLike) -> None:
    """Write the consolidated metadata of the zarr store ``path``.

    ``xr.open_zarr`` then opens it without a warning; zarr 3's note that consolidated
    metadata is not part of format 3 is silenced.
    """
    import warnings

    import zarr

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Consolidated metadata")
        zarr.consolidate_metadata(str(path))


def write_zarr(ds, path: str | os.PathLike) -> None:
    """``ds.to_zarr(path)`` with consolidated metadata (see :func:`consolidate_zarr`)."""
    ds.to_zarr(path, mode="w", consolidated=False)
    consolidate_zarr(path)
