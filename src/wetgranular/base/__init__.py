"""The base wing: errors, units, files, limits, the numba-cache guard and the version.

Everything above imports from here; nothing here imports the package's other wings.
"""

import lazy_loader as lazy

__getattr__, __dir__, __all__ = lazy.attach(
    __name__, submodules=["errors", "io", "limits", "numba_cache", "units", "version"]
)
