"""The model wing: parameters, presets, the kernel record, one point, attractors, theory.

``params`` and ``presets`` (parameter sets with units), ``record`` (the one function that fills
the kernel's record), ``point`` (one point: periodicity and trajectory), ``attractors``
(basins, continuation, observables, bifurcation), ``theory`` and ``formulae`` (closed forms),
``reference`` (the slow SciPy oracle) and ``published`` (the original study's numbers).
"""

import lazy_loader as lazy

__getattr__, __dir__, __all__ = lazy.attach(
    __name__,
    submodules=[
        "attractors",
        "formulae",
        "params",
        "point",
        "presets",
        "published",
        "record",
        "reference",
        "theory",
    ],
)
