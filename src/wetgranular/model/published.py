"""The numbers the original study publishes, in one table (the paper side by side, issue 23).

``wetgranular reproduce`` puts these values in a column beside the model's in ``report.md``,
with the difference model - paper.  Every value lives here once, with its unit, the step of
its last published digit and a note on where it comes from; nothing else in the package
repeats them.

Source: L. Butzhammer, S. Voelkel, I. Rehberg and K. Huang, "Pattern formation in wet
granular matter under vertical vibrations", Phys. Rev. E 92, 012202 (2015), arXiv:1505.04079
(the ``references`` entry of ``CITATION.cff``).  The values are the ones the project's
specification and issue 23 quote from it; the notes say which part of the study each
belongs to as far as those quotes tell.

The class I Gamma ranges are quoted without the frequency they were read at.  The model's
bands move with f under Willett rupture, so a frequency must be chosen to compare them:
:data:`CLASS1_FREQUENCY` (60 Hz, one of the frequencies the report already tabulates and the
lowest of them at which the model's period-3 band of set A lies wholly below the lid line).
This is a choice of this package, not a statement of the study.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "CLASS1_FREQUENCY",
    "CLASS1_SET",
    "PAPER",
    "PUBLISHED",
    "PublishedValue",
    "published",
]

#: The study, as cited in ``CITATION.cff``.
PAPER = "Butzhammer, Voelkel, Rehberg, Huang, Phys. Rev. E 92, 012202 (2015), arXiv:1505.04079"

#: Frequency (Hz) at which the published class I ranges are compared and the bridge volume is
#: calibrated.  The study's values come without one (a choice of this package, see above).
CLASS1_FREQUENCY = 60.0

#: Parameter set the published class I ranges, lid-line values and onsets are compared with.
CLASS1_SET = "A"


@dataclass(frozen=True)
class PublishedValue:
    """One number published by the original study.

    Attributes
    ----------
    key : str
        Identifier, e.g. ``"h/A"`` or ``"class1_low/T2"``.
    quantity : str
        What the number is (a short phrase).
    value : float
        The published value, in ``unit``.
    unit : str
        Unit of ``value`` (``"mm"``, ``"1"`` for a dimensionless number).
    resolution : float
        Step of the last published digit (same unit): the value is rounded to it, so the
        rounding alone leaves an uncertainty of +- resolution / 2.
    source : str
        Where in the study the value comes from and how it was obtained there.

    Examples
    --------
    >>> v = published("h/A")
    >>> v.value, v.unit, v.resolution
    (3.5, 'mm', 0.1)
    """

    key: str
    quantity: str
    value: float
    unit: str
    resolution: float
    source: str


_SETS = "table of the sample parameter sets (model.md section 1)"
_CLASS1 = (
    "numerical periodicity diagram of the single-particle model (Willett bridges), set A: "
    "Gamma range of the class I region of periodicity T; quoted without the frequency it "
    "was read at (compared at CLASS1_FREQUENCY)"
)
_ONSET = (
    "numerical onset of the class II region of periodicity k = T - 1 against the scaling "
    "variable Gamma~ = f^2 (H - h) / g, where the sets collapse"
)


def _table() -> tuple[PublishedValue, ...]:
    rows: list[PublishedValue] = []
    for s, h, phi in (("A", 3.5, 0.21), ("B", 3.0, 0.18), ("C", 3.5, 0.18), ("D", 2.5, 0.18)):
        rows.append(
            PublishedValue(
                f"h/{s}",
                f"layer thickness h of set {s}",
                h,
                "mm",
                0.1,
                f"{_SETS}; derived there from m, R, rho_g and random close packing",
            )
        )
        rows.append(
            PublishedValue(
                f"filling_fraction/{s}",
                f"filling fraction Phi of set {s}",
                phi,
                "1",
                0.01,
                f"{_SETS}; Phi = m / (pi R^2 rho_g H)",
            )
        )
    for T, g in ((2, 9.1), (3, 11.5)):
        rows.append(
            PublishedValue(
                f"gamma_lid_fc/T{T}",
                f"Gamma of the lid line at the critical frequency f_c of T = {T}",
                g,
                "1",
                0.1,
                "lid-line formula Gamma = sqrt(8 pi^2 f^2 (H - h) / g + (n + 1)^2) at "
                f"f_c = T sqrt(g / (8 (H - h))), i.e. sqrt(pi^2 T^2 + (n + 1)^2), set A, T = {T}",
            )
        )
    for T, lo, hi in ((2, 8.2, 10.2), (3, 10.8, 12.8)):
        rows.append(
            PublishedValue(
                f"class1_low/T{T}",
                f"lower Gamma of the class I band T = {T}",
                lo,
                "1",
                0.1,
                _CLASS1,
            )
        )
        rows.append(
            PublishedValue(
                f"class1_high/T{T}",
                f"upper Gamma of the class I band T = {T}",
                hi,
                "1",
                0.1,
                _CLASS1,
            )
        )
    for k, gc in ((2, 1.0), (3, 1.8)):
        rows.append(
            PublishedValue(
                f"gamma_tilde_c/k{k}",
                f"onset Gamma~_c of the class II region k = {k} (T = {k + 1})",
                gc,
                "1",
                0.1,
                _ONSET,
            )
        )
    for T, gc in ((3, 1.1), (4, 2.0)):
        rows.append(
            PublishedValue(
                f"gamma_tilde_c_analytic/T{T}",
                f"analytic onset Gamma~_c = T^2 / 8 for T = {T}",
                gc,
                "1",
                0.1,
                f"analytic estimate of the study, f_c = T sqrt(g / (8 (H - h))), "
                f"T^2 / 8 = {T * T / 8:g} printed to one decimal",
            )
        )
    return tuple(rows)


#: Every published value, keyed by :attr:`PublishedValue.key`.
PUBLISHED: dict[str, PublishedValue] = {v.key: v for v in _table()}


def published(key: str) -> PublishedValue:
    """The published value with this key.

    Parameters
    ----------
    key : str
        A key of :data:`PUBLISHED`, e.g. ``"class1_low/T2"``.

    Returns
    -------
    PublishedValue

    Raises
    ------
    KeyError
        For an unknown key (the message lists the known ones).

    Examples
    --------
    >>> published("class1_high/T3").value
    12.8
    >>> published("gamma_tilde_c/k2").unit
    '1'
    """
    try:
        return PUBLISHED[key]
    except KeyError:
        raise KeyError(f"{key!r}: not a published value; one of {', '.join(PUBLISHED)}") from None
