import os

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

# --------------------------------------------------------------------------- approx guard
#: Quantities below this magnitude must be compared with an explicit ``abs``.
APPROX_TINY = 1e-6
_REAL_APPROX = pytest.approx


def _smallest_nonzero(expected) -> float | None:
    """Smallest non-zero finite magnitude in ``expected`` (None if it is not numeric)."""
    if isinstance(expected, dict):
        expected = list(expected.values())
    try:
        values = np.abs(np.asarray(expected, dtype=float)).ravel()
    except (TypeError, ValueError):
        return None
    values = values[np.isfinite(values) & (values > 0)]
    return float(values.min()) if values.size else None


def guarded_approx(expected, rel=None, abs=None, nan_ok=False):  # noqa: A002 - pytest's name
    """``pytest.approx`` that refuses quantities below 1e-6 without an explicit ``abs``.

    ``pytest.approx`` keeps its default ``abs=1e-12`` even when ``rel`` is given, so on a
    bridge volume of order 1e-12 m^3 a comparison with ``rel=1e-12`` passes for values 25 %
    or 80 % off.  Give ``abs=0`` for a purely relative comparison (or compare in scaled
    units); this guard, installed for the whole suite, turns the silent pass into a failure.
    """
    if abs is None:
        small = _smallest_nonzero(expected)
        if small is not None and small < APPROX_TINY:
            raise AssertionError(
                f"pytest.approx on a quantity of magnitude {small:.3g} < {APPROX_TINY:g} "
                "without abs=: the default abs=1e-12 hides relative errors there; pass "
                "abs=0 (relative only) or an absolute tolerance, or compare in scaled units"
            )
    return _REAL_APPROX(expected, rel=rel, abs=abs, nan_ok=nan_ok)


guarded_approx.__wrapped__ = _REAL_APPROX
pytest.approx = guarded_approx


@pytest.fixture
def preset_a():
    import wetgranular as wg

    return wg.preset("A")
