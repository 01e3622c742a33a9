"""The stale-kernel-cache guard (wetgranular.base.numba_cache): found while landing issue 9, when
a changed record layout in drive.py left grid.classify_grid's cached code stale in every
existing checkout (4 tests failed until the cache was cleared by hand)."""

import os

from wetgranular.base.numba_cache import STAMP, refresh


def _tree(tmp_path):
    core = tmp_path / "core"
    (core / "__pycache__").mkdir(parents=True)
    (core / "bounce.py").write_text("x = 1\n")
    (core / "grid.py").write_text("y = 2\n")
    for name in ("grid.classify_grid-31.py311.nbi", "grid.classify_grid-31.py311.1.nbc"):
        (core / "__pycache__" / name).write_bytes(b"stale")
    (core / "__pycache__" / "bounce.cpython-311.pyc").write_bytes(b"pyc")
    return core


def test_cache_dropped_when_a_kernel_source_changes_and_kept_otherwise(tmp_path):
    core = _tree(tmp_path)
    assert refresh(tmp_path) == 2  # first run: no stamp yet
    assert (core / "__pycache__" / STAMP).is_file()
    assert (core / "__pycache__" / "bounce.cpython-311.pyc").is_file()  # not numba's
    (core / "__pycache__" / "grid.classify_grid-31.py311.nbi").write_bytes(b"fresh")
    assert refresh(tmp_path) == 0  # nothing changed: the cache stays
    assert (core / "__pycache__" / "grid.classify_grid-31.py311.nbi").is_file()
    # another module than the cached function's changes (what numba does not see)
    st = (core / "bounce.py").stat()
    os.utime(core / "bounce.py", ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    assert refresh(tmp_path) == 1
    assert not list((core / "__pycache__").glob("*.nb?"))


def test_a_read_only_or_missing_tree_is_left_alone(tmp_path):
    assert refresh(tmp_path / "nowhere") == 0


def test_the_lattice_kernels_cache_goes_with_cores(tmp_path):
    """lattice/_kernels.py inlines core's drive, bridge law and Newton step (issue 24)."""
    core = _tree(tmp_path)
    lat = tmp_path / "lattice" / "__pycache__"
    lat.mkdir(parents=True)
    for name in ("_kernels.run_steps-560.py311.nbi", "analysis.cpython-311.pyc"):
        (lat / name).write_bytes(b"stale")
    refresh(tmp_path)
    assert not (lat / "_kernels.run_steps-560.py311.nbi").exists()
    assert (lat / "analysis.cpython-311.pyc").exists()
    (lat / "_kernels.run_steps-560.py311.nbi").write_bytes(b"fresh")
    assert refresh(tmp_path) == 0  # core unchanged: kept
    st = (core / "grid.py").stat()
    os.utime(core / "grid.py", ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    assert refresh(tmp_path) >= 1
    assert not (lat / "_kernels.run_steps-560.py311.nbi").exists()
