"""Applications built on the model and the sweeps: experiment design and the study's figures."""

import lazy_loader as lazy

__getattr__, __dir__, __all__ = lazy.attach(__name__, submodules=["design", "reproduce"])
