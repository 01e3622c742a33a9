"""The record of kernel constants: one float64 array with named slots, passed to every kernel.

Every kernel function takes the record ``k`` of one point (a 1-D float64 array of length
:data:`NK`) instead of a dozen loose scalars; a sweep passes a 2-D array with one record per
row.  All values are dimensionless (phase tau = omega t with omega = 2 pi f of the
fundamental, lengths in g / omega^2, velocities in g / omega).  The layout is defined here
once; the one function that fills it from a parameter set is
``wetgranular.model.record.kernel_record`` (outside ``core``, so that nothing here imports
the layers above).  Integer-valued slots (codes, counts) are stored as floats.

Slots filled from the parameters
--------------------------------
K_GAMMA   peak container acceleration over a drive period, Gamma = ``max |z''| / g``
K_N       cohesion number n = F_b / (m g)
K_L       free height of travel (lid above bottom) L omega^2 / g
K_SC      rupture distance s_c omega^2 / g
K_KAPPA   Willett scale: S = kappa s, kappa = (g / omega^2) sqrt(r / V_b) / 2
K_RTOL    relative tolerance of the rupture integration
K_RECTOL  phase tolerance of orbit recurrence (rad)
K_CAP     cycle cap (cycles of the fundamental)
K_BRIDGE  bridge-force law code (see :mod:`wetgranular.core.bridge`)
K_DRIVE   drive code (see :mod:`wetgranular.core.drive`)
K_PERIOD  drive period (rad of the fundamental): 2 pi for a sine
K_AMP     amplitude of the fundamental term z0 omega^2 / g (= Gamma for a pure sine)
K_NTERMS  number of extra Fourier terms (<= MAX_TERMS)
K_TERMS   MAX_TERMS triples (q_j, r_j, phi_j) of the extra terms
K_REST_B  coefficient of restitution at the bottom, 0 <= e < 1 (0: completely inelastic,
          the original model; see :mod:`~wetgranular.core.impact`)
K_REST_L  the same at the lid

Slots derived for the sine drive by :func:`wetgranular.core.drive.prepare` (once per point)
-------------------------------------------------------------------------------------------
K_SWIN_B, K_SLEN_B  start and length (rad) of the bottom's release window
K_SWIN_L, K_SLEN_L  the same for the lid
K_SINFL             phase in [0, pi/2] where z'' = -1 (asin(1/Gamma)), -1 if Gamma <= 1

They are scalar slots (indices below ``N_HEAD``), so the event loop finds them in the tuple of
:func:`wetgranular.core.drive.head` and computes no arcsine per event.

Slots derived by :func:`wetgranular.core.drive.prepare` (once per point)
-------------------------------------------------------------------------
K_NWIN_B, K_WIN_B   number and (start, length) pairs of the bottom's release windows
K_NWIN_L, K_WIN_L   the same for the lid
K_NBREAK, K_BREAK   phases in [0, period) where the flight gap changes convexity
"""

from __future__ import annotations

__all__ = [
    "NK",
    "MAX_TERMS",
    "MAX_WINDOWS",
    "MAX_BREAKS",
    "K_GAMMA",
    "K_N",
    "K_L",
    "K_SC",
    "K_KAPPA",
    "K_RTOL",
    "K_RECTOL",
    "K_CAP",
    "K_BRIDGE",
    "K_DRIVE",
    "K_PERIOD",
    "K_AMP",
    "K_NTERMS",
    "K_TERMS",
    "K_SWIN_B",
    "K_SLEN_B",
    "K_SWIN_L",
    "K_SLEN_L",
    "K_SINFL",
    "K_REST_B",
    "K_REST_L",
    "N_HEAD",
    "K_NWIN_B",
    "K_WIN_B",
    "K_NWIN_L",
    "K_WIN_L",
    "K_NBREAK",
    "K_BREAK",
]

MAX_TERMS = 6
MAX_WINDOWS = 12
MAX_BREAKS = 48

K_GAMMA = 0
K_N = 1
K_L = 2
K_SC = 3
K_KAPPA = 4
K_RTOL = 5
K_RECTOL = 6
K_CAP = 7
K_BRIDGE = 8
K_DRIVE = 9
K_PERIOD = 10
K_AMP = 11
K_NTERMS = 12
K_SWIN_B = 13
K_SLEN_B = 14
K_SWIN_L = 15
K_SLEN_L = 16
K_SINFL = 17
K_REST_B = 18
K_REST_L = 19
#: Number of scalar slots (copied into the tuple of ``drive.head``).
N_HEAD = 20
K_TERMS = N_HEAD
K_NWIN_B = K_TERMS + 3 * MAX_TERMS
K_WIN_B = K_NWIN_B + 1
K_NWIN_L = K_WIN_B + 2 * MAX_WINDOWS
K_WIN_L = K_NWIN_L + 1
K_NBREAK = K_WIN_L + 2 * MAX_WINDOWS
K_BREAK = K_NBREAK + 1
NK = K_BREAK + MAX_BREAKS
