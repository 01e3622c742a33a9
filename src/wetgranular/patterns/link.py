"""Link to the bouncing model: the k:1 medium a drive point (f, Gamma) locks to.

The attractor periodicity of the single-particle model (:doc:`/guide/model`) is taken as k.
No pattern forms when the layer never detaches (solid-like layer), when the point is chaotic
or unresolved (no locked periodicity), or when k > 4 (no k:1 medium is implemented beyond
the 4:1 one; higher resonances are weak and not observed in the experiments).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any

from ..base.errors import bad_value

__all__ = ["ModelLink", "k_from_model", "MAX_K", "drive_bias", "bias_from_term"]

log = logging.getLogger(__name__)

MAX_K = 4


@dataclass(frozen=True)
class ModelLink:
    """Outcome of asking the bouncing model for the locked periodicity.

    Attributes
    ----------
    k : int or None
        Resonance order to simulate; None when no pattern forms.
    state : str
        Model state (``no_detachment``, ``sticking``, ``periodic``, ``chaotic``).
    reason : str
        One sentence explaining the choice (why k, or why no pattern).
    f : float
        Drive frequency (Hz).
    gamma : float
        Dimensionless peak acceleration Gamma.
    point : Any
        The model's result object.

    Examples
    --------
    >>> import wetgranular as wg
    >>> from wetgranular.patterns import k_from_model
    >>> link = k_from_model(wg.preset("A"), 60.0, 3.0)
    >>> link.k, link.state
    (None, 'no_detachment')
    >>> link.as_dict()["pattern"]
    False
    """

    k: int | None
    state: str
    reason: str
    f: float
    gamma: float
    point: Any = None

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly summary of the link."""
        pt = self.point
        return {
            "k": self.k,
            "pattern": self.k is not None,
            "state": self.state,
            "reason": self.reason,
            "f": self.f,
            "gamma": self.gamma,
            "stick_period": getattr(pt, "stick_period", None),
            "attractor_period": getattr(pt, "attractor_period", None),
            "lid_contact": getattr(pt, "lid_contact", None),
            "lyapunov": getattr(pt, "lyapunov", None),
        }


def k_from_model(params: Any, f: float, gamma: float) -> ModelLink:
    """Attractor periodicity of the bouncing model at (f, Gamma) as the k of the medium.

    Parameters
    ----------
    params : wetgranular.Params
        Parameters of the layer, liquid and container.
    f : float
        Drive frequency (Hz), > 0.
    gamma : float
        Peak acceleration Gamma (dimensionless), > 0.

    Returns
    -------
    ModelLink
        ``k`` in 1..4 or None with the reason.

    Raises
    ------
    InputError
        A bad ``f`` or ``gamma`` (not a number > 0).

    Examples
    --------
    >>> import wetgranular as wg
    >>> from wetgranular.patterns import k_from_model
    >>> k_from_model(wg.preset("A"), 60.0, 12.0).k
    4
    >>> k_from_model(wg.preset("A"), 60.0, 24.0).k
    2
    """
    for name, v in (("f", f), ("gamma", gamma)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise bad_value(name, v, "a number > 0")
    from ..model.point import periodicity  # lazy: the model is a separate capability

    pt = periodicity(params, f, gamma)
    state = str(pt.state)
    k = getattr(pt, "attractor_period", None)
    where = f"f={f:g} Hz, Gamma={gamma:g}"
    if state == "no_detachment":
        return ModelLink(
            None,
            state,
            f"no pattern at {where}: the layer never leaves the "
            "bottom (Gamma <= n + 1), it stays a solid-like layer",
            f,
            gamma,
            pt,
        )
    if state in ("chaotic", "unresolved") or k is None:
        return ModelLink(
            None,
            state,
            f"no pattern at {where}: the bouncing is chaotic or "
            "unresolved, so no periodicity k locks the medium",
            f,
            gamma,
            pt,
        )
    k = int(k)
    if k > MAX_K:
        return ModelLink(
            None,
            state,
            f"no pattern at {where}: the attractor period is {k}; "
            f"no k:1 medium is implemented for k > {MAX_K}",
            f,
            gamma,
            pt,
        )
    if k < 1:
        return ModelLink(None, state, f"no pattern at {where}: attractor period {k}", f, gamma, pt)
    return ModelLink(
        k,
        state,
        f"{where}: the layer locks to period {k} ({state}), so the "
        f"{k}:1 forced medium is simulated",
        f,
        gamma,
        pt,
    )


def bias_from_term(r: float, phi: float, coupling: float = 1.0) -> tuple[float, float]:
    """(bias, bias_phase) of the CGLE for one drive term at f/k of ratio ``r`` and phase ``phi``.

    The layer's height at the subharmonic frequency is Re(A exp(i w t / k)); the drive term
    r sin(w t / k + phi) = Re(r exp(i (phi - pi/2)) exp(i w t / k)) is resonant with it and
    enters the amplitude equation as the constant h = coupling r exp(i (phi - pi/2)).  The
    coupling (1/tau per unit r) is a parameter of the phenomenological medium, 1 by default.

    Examples
    --------
    >>> b, ph = bias_from_term(0.05, 0.0)
    >>> round(b, 3), round(ph, 4)
    (0.05, -1.5708)
    """
    if not (math.isfinite(r) and r >= 0):
        raise bad_value("drive", r, "an amplitude ratio r >= 0")
    if not (math.isfinite(coupling) and coupling >= 0):
        raise bad_value("drive_coupling", coupling, "a number >= 0")
    h = coupling * r * complex(math.cos(phi - math.pi / 2), math.sin(phi - math.pi / 2))
    return abs(h), (math.atan2(h.imag, h.real) if h != 0 else 0.0)


def drive_bias(params: Any, k: int, coupling: float = 1.0) -> tuple[float, float]:
    """(bias, bias_phase) from the drive terms of ``params`` at f/k (summed); (0, 0) if none.

    Parameters
    ----------
    params : Params
        Model parameters (their ``drive_terms``).
    k : int
        Resonance order of the medium.
    coupling : float
        Strength of the direct resonant forcing per unit amplitude ratio (1/tau).

    Examples
    --------
    >>> import wetgranular as wg
    >>> b, ph = drive_bias(wg.preset("A", drive="1/2:0.05:90deg"), 2)
    >>> round(b, 3), round(ph, 3)
    (0.05, 0.0)
    """
    from fractions import Fraction

    h = 0j
    for q, r, phi in params.drive_terms:
        if k >= 2 and q == Fraction(1, k) and r > 0:
            b, bp = bias_from_term(r, phi, coupling)
            h += b * complex(math.cos(bp), math.sin(bp))
    return abs(h), (math.atan2(h.imag, h.real) if h != 0 else 0.0)
