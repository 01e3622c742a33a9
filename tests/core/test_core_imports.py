"""core/ is numba kernels only: no I/O, units, plotting or upper package layers."""

import ast
from pathlib import Path

import wetgranular.core

FORBIDDEN = {
    "xarray",
    "matplotlib",
    "pint",
    "typer",
    "tqdm",
    "zarr",
    "h5netcdf",
    "dask",
    "distributed",
    "tifffile",
    "imageio",
    "scipy",
    "os",
    "pathlib",
    "io",
    "logging",
}


def test_core_imports_only_numpy_numba_math():
    root = Path(wetgranular.core.__file__).parent
    for path in root.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level and node.level > 1:
                    raise AssertionError(f"{path.name} imports from the package above core")
                names = [node.module or ""] if node.level == 0 else []
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                if path.name == "_jit.py" and top == "os":
                    continue  # reads NUMBA_DISABLE_JIT only
                assert top not in FORBIDDEN, f"{path.name} imports {name}"
                assert top != "wetgranular", f"{path.name} imports {name}"
