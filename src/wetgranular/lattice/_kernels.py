"""Numba kernels of the lattice of coupled bouncing columns (pure functions, no I/O, no units).

Dimensionless units as in :mod:`wetgranular.core`: phase tau = omega t (rad), lengths in
g / omega^2, velocities in g / omega, accelerations in g.  The bottom is at ``zw(tau)`` given
by :func:`wetgranular.core.drive.motion` and the lid at ``zw(tau) + L``.

One physics with the single-particle kernels
--------------------------------------------
The kernels take two records: ``k``, the record of :mod:`wetgranular.core.record` filled by
``wetgranular.model.record.kernel_record`` (the same slots ``K_N``, ``K_L``, ``K_SC``,
``K_KAPPA``, ``K_BRIDGE``, the drive ``K_AMP`` and its terms (q, r, phi) at ``K_TERMS``), and
``c``, the lattice's own coupling constants (slots ``C_*`` below, nothing of core's).  The
wall's bridge force is the registry's law (:func:`wetgranular.core.bridge.force_factor`),
the face bonds use the same Willett phi (:func:`wetgranular.core.bridge.willett_phi`), and
every root search takes the safeguarded Newton step of :mod:`wetgranular.core.newton`.

Integrator (:doc:`/guide/lattice`, "Integrator and its accuracy")
--------------------------------------
Fixed macro steps of length ``h`` (``K_H``); in each step

1. :func:`coupling_pass` computes, for every column, the acceleration ``a_c`` exerted by its
   neighbours (cohesive shear bonds, with damping) from the state at the start of the step,
   and updates the column's mobility from the impacts its neighbours had in the previous step;
2. :func:`advance_column` moves every column independently over the step with ``a_c`` held
   constant.  A constant extra acceleration is the same as an effective gravity
   ``g_eff = 1 - a_c``, so inside the step the column follows the single-particle rules of
   :doc:`/guide/model` exactly, event by event: the release from a wall is located on the
   exact threshold function, free flight is the exact parabola, impacts are the first root
   of the exact gap (a minimum of the gap inside the step is searched as well, so an impact
   that grazes inside one step is found), and the rupture is integrated by classical RK4 on
   sub-steps of ``h / RUPT_SUB`` with the crossing of s_c or 0 located on the cubic Hermite
   interpolant of the sub-step.

Mechanism ``transport`` (``C_MECH = 1``, :doc:`/guide/lattice`) adds per column the
mass ``w`` (its own free height ``L + h (1 - w)`` and cohesion ``n / w``), the granular
temperature of its impacts (Haff cooling, exact per step) and the Enskog self-diffusion of
mass across faces (:func:`coupling_pass`, exactly antisymmetric per face: mass is conserved
to round-off), and face bonds with memory (:func:`bond_state`) and sliding friction
(:func:`memory_force`).

With zero coupling (``a_c = 0``, no mobility, no diffusion) the only approximation is the
RK4 rupture (local error O((h / RUPT_SUB)^5)); the coupling itself is first order in ``h`` (Lie
splitting).  Forces between two columns are computed by one function of their height and
velocity differences and are therefore exactly equal and opposite.
"""

from __future__ import annotations

import math

import numpy as np

from ..core._jit import jit, pjit, prange
from ..core.bridge import force_factor, integrates, willett_phi
from ..core.drive import motion
from ..core.newton import falsi_step, newton_step
from ..core.record import K_L, K_N, K_SC

__all__ = [
    "shear_force",
    "memory_force",
    "bond_state",
    "cool_and_heat",
    "coupling_pass",
    "advance_column",
    "advance_pass",
    "step_pass",
    "run_steps",
    "make_record",
]

TWO_PI = 2.0 * math.pi

# ----------------------------------------------------------------------------- constants
# slots of the coupling record ``c`` (one float64 array built by lattice.model); the
# single-particle constants and the drive are in core's record ``k``
C_H = 0  # macro step (rad)
C_KS = 1  # shear stiffness per face / (m_col omega^2)
C_DC = 2  # shear rupture distance (g/omega^2)
C_D = 3  # bead diameter (g/omega^2)
C_KAPPA_S = 4  # Willett scale of the face bridges (S = kappa_s s)
C_ZETA = 5  # shear damping / omega
C_MOB_GAIN = 6  # mobility per unit impact energy (1 / (g/omega)^2)
C_MOB_DECAY = 7  # exp(-h / (omega tau_m))
C_MOB_MAX = 8  # largest mobility (fraction of wall cohesion removed)
# mass transport and bond memory (mechanism "transport", issue 28; all zero = the old lattice)
C_MECH = 9  # 1: face bonds with memory and sliding friction, per-column mass; 0: the old bonds
C_H0 = 10  # layer thickness h of the uniform layer (g/omega^2): L_i = L + h (1 - w_i)
C_HEAT = 11  # granular temperature per squared impact jump, chi / 3 (dimensionless)
C_HAFF = 12  # Haff cooling constant beta (dT/dt = -beta T^(3/2)) x g/omega^2
C_DIFF = 13  # Enskog self-diffusion D = C_DIFF sqrt(T) (g/omega^2 units), over a^2
C_MU = 14  # sliding friction coefficient of the stretched face bonds
C_VREG = 15  # friction regularisation speed (g/omega)
C_RECONTACT = 16  # height difference at which a broken face bond re-forms (g/omega^2)
C_RMAX = 17  # largest share of a column's mass crossing one face in one step
C_WFULL = 18  # mass of a column whose free height is one bead diameter: 1 + (L - d) / h
C_WBAND = 19  # one bead layer in units of w, d / h: inflow fades over it below C_WFULL
N_COUPLING = 20

# modes
STUCK = 0
RUPTURE = 1
FLY = 2

RUPT_SUB = 4  # RK4 sub-steps of the rupture per macro step
MAX_EVENTS = 12  # events handled inside one macro step before giving up on the step
ROOT_TOL = 1e-13  # absolute phase tolerance of the root finder (rad)

# functions whose root the integrator needs (selected by code)
F_RELEASE_BOTTOM = 0
F_RELEASE_LID = 1
F_GAP_BOTTOM = 2
F_GAP_LID = 3


# ----------------------------------------------------------------------------- coupling
@jit
def shear_force(dz, dv, c):
    """Acceleration of a column from one neighbour at height difference ``dz`` (g units).

    ``dz = z_neighbour - z_column``, ``dv = v_neighbour - v_column``.  The face bridges
    join beads whose centres are a diameter d apart sideways and ``dz`` apart vertically:
    the bridge is stretched to the gap ``s = sqrt(d^2 + dz^2) - d`` and pulls along the line
    of centres with the Willett force, whose vertical part is
    ``k_s d phi(s) dz / sqrt(d^2 + dz^2)`` (``k_s`` the small-``dz`` stiffness per column
    mass).  Beyond the shear rupture distance ``d_c`` (where ``s = s_c``) the bridges are
    broken and the force is zero (the kink).  While bonded, a viscous term ``zeta dv`` damps
    the relative motion.  Odd in (dz, dv): the force on the neighbour is exactly opposite.
    ``c`` is the coupling record; phi is core's Willett law with the face scale ``C_KAPPA_S``.
    """
    adz = abs(dz)
    if adz >= c[C_DC]:
        return 0.0
    d = c[C_D]
    r = math.sqrt(d * d + dz * dz)
    s = r - d
    return c[C_KS] * d * willett_phi(s, c[C_KAPPA_S]) * dz / r + c[C_ZETA] * dv


@jit
def memory_force(dz, dv, hf, c):
    """Force per unit reference column mass of one bonded face with sliding friction.

    The face bond of mechanism ``transport`` (:doc:`/guide/lattice`): the Willett pull
    of :func:`shear_force` (its stiffness scaled by ``hf``, the face's height over the
    uniform layer's, since the face carries ``eta_2D a h_face / d^2`` bridges), the viscous
    damping, and the Coulomb friction of the grains sliding past each other while the bond
    is stretched: ``mu`` times the bridges' horizontal pull ``k_s d phi(s) d / r``, against
    the relative velocity, regularised linearly below ``C_VREG`` (an explicit step cannot
    resolve the stick of Coulomb friction).  Odd in (dz, dv).  Only called for a bonded
    face (the bond memory decides, :func:`bond_state`).
    """
    d = c[C_D]
    r = math.sqrt(d * d + dz * dz)
    s = r - d
    pull = c[C_KS] * hf * d * willett_phi(s, c[C_KAPPA_S])
    x = dv / c[C_VREG] if c[C_VREG] > 0.0 else 0.0
    if x > 1.0:
        x = 1.0
    elif x < -1.0:
        x = -1.0
    return pull * dz / r + c[C_ZETA] * hf * dv + c[C_MU] * pull * (d / r) * x


@jit
def bond_state(bonded, dz, dz_prev, c):
    """Face bond with memory: 1 bonded, 0 broken, after a step with height difference ``dz``.

    A bonded face breaks when ``|dz| >= d_c`` (the bridges' gap reaches s_c); a broken face
    re-forms only when the two sides come back into contact: ``|dz| <= C_RECONTACT`` (the
    gap is down to the roughness scale) or ``dz`` changed sign since the last step (the
    heights crossed inside the step).  Symmetric in the two sides (``|dz|`` and the sign
    product), so both columns of a face keep the same state.
    """
    adz = abs(dz)
    if bonded:
        return 0 if adz >= c[C_DC] else 1
    if adz <= c[C_RECONTACT] or dz * dz_prev < 0.0:
        return 1 if adz < c[C_DC] else 0
    return 0


@jit
def _bond(i, q, z, v, nb, w, bond, c):
    j = nb[i, q]
    if j < 0:
        return 0.0
    if c[C_MECH] == 0.0:
        return shear_force(z[j] - z[i], v[j] - v[i], c)
    if bond[i, q] == 0:
        return 0.0
    hf = w[i] if w[i] < w[j] else w[j]
    return memory_force(z[j] - z[i], v[j] - v[i], hf, c)


@jit
def _column_force(i, z, v, nb, w, bond, c):
    """Sum of the four bond forces of column ``i`` as (-x + +x) + (-y + +y), over its mass.

    The same floating-point result for a rotated or mirrored lattice (pair sums commute).
    The forces are per reference column mass; the column's own mass is ``w_i`` of it.
    """
    fx = _bond(i, 0, z, v, nb, w, bond, c) + _bond(i, 1, z, v, nb, w, bond, c)
    fy = _bond(i, 2, z, v, nb, w, bond, c) + _bond(i, 3, z, v, nb, w, bond, c)
    return (fx + fy) / w[i]


@jit
def _room(wr, c):
    """Share of an inflow a column of mass ``wr`` accepts: 1, fading to 0 at one bead of space.

    The receiving column's free height ``L + h (1 - w)`` cannot fall below a bead diameter:
    over the last bead layer before that (``C_WFULL - C_WBAND < w < C_WFULL``) the inflow
    fades linearly to zero.
    """
    x = (c[C_WFULL] - wr) / c[C_WBAND]
    if x >= 1.0:
        return 1.0
    return x if x > 0.0 else 0.0


@jit
def _face_flux(i, j, w, rate, c):
    """Mass (in reference column masses) leaving column i through the face to j in a step.

    ``rate[i] w[i] - rate[j] w[j]`` with ``rate = int D dt / a^2`` of the step: the grains of
    each side random-walk across the face with their own self-diffusion coefficient
    (Fokker-Planck form ``dw/dt = laplacian(D w) / a^2``), so mass goes from the hotter to
    the colder side and from the thicker to the thinner one; times the receiver's room
    (:func:`_room`).  Exactly antisymmetric in (i, j); zero at the side wall.
    """
    if j < 0:
        return 0.0
    flow = rate[i] * w[i] - rate[j] * w[j]
    if flow > 0.0:
        return flow * _room(w[j], c)
    if flow < 0.0:
        return flow * _room(w[i], c)
    return flow


@jit
def _face_energy(i, j, imp):
    """Energy per unit mass of the relative velocity jump across a face, (dv_j - dv_i)^2 / 2.

    An absent neighbour (side wall) is a mirror image of the column: no relative jump.
    """
    if j < 0:
        return 0.0
    d = imp[j] - imp[i]
    return 0.5 * d * d


@pjit
def coupling_pass(z, v, nb, imp, mob, acc, c, w, rate, dw, bond, dzp):
    """Coupling accelerations ``acc``, mobilities ``mob``, bonds and mass flows (in place).

    Parameters
    ----------
    z, v : float64 arrays (m,)
        Heights and velocities at the start of the step.
    nb : int64 array (m, 4)
        Neighbour indices, -1 where the neighbour is absent (container wall).
    imp : float64 array (m,)
        Velocity jump (g/omega) of each column's impacts in the previous step (0 if none).
    mob : float64 array (m,)
        Mobility, updated: ``mob <- min(mob_max, mob decay + gain * sum_q E_q)`` with
        ``E_q = (dv_q - dv_i)^2 / 2`` the energy of the relative velocity jump across face q
        (:func:`_face_energy`): the impact of a neighbour agitates the beads of the shared
        face, while a layer that lands as a whole (the single-particle model) gains none.
    acc : float64 array (m,)
        Output accelerations (g).
    c : float64 array
        Coupling record (slots ``C_*``).
    w : float64 array (m,)
        Mass of each column over the uniform layer's column mass (mechanism ``transport``;
        all 1 otherwise).
    rate : float64 array (m,)
        ``int D dt / a^2`` of each column over the coming step (granular self-diffusion).
    dw : float64 array (m,)
        Output: mass change of each column over the step (:func:`_face_flux`), applied by
        :func:`advance_pass`.
    bond, dzp : int64 and float64 arrays (m, 4)
        Face bond states (1 bonded) and the height differences of the previous step per
        face (-x, +x, -y, +y), updated here (:func:`bond_state`; mechanism ``transport``).
    """
    m = z.shape[0]
    gain = c[C_MOB_GAIN]
    decay = c[C_MOB_DECAY]
    mmax = c[C_MOB_MAX]
    mech = c[C_MECH] != 0.0
    for i in prange(m):
        acc[i], dw[i] = _couple_one(i, z, v, nb, imp, mob, c, w, rate, bond, dzp, mech, gain,
                                    decay, mmax)  # fmt: skip


@jit
def _couple_one(i, z, v, nb, imp, mob, c, w, rate, bond, dzp, mech, gain, decay, mmax):
    """Column i's part of :func:`coupling_pass`: (acceleration, mass change); mob, bond rows.

    Reads the neighbours' ``z, v, w, rate, imp``; writes only row/entry i of ``mob``,
    ``bond`` and ``dzp``.
    """
    dwi = 0.0
    if mech:
        for q in range(4):
            j = nb[i, q]
            if j >= 0:
                dz = z[j] - z[i]
                bond[i, q] = bond_state(bond[i, q], dz, dzp[i, q], c)
                dzp[i, q] = dz
        dwi = -(
            (_face_flux(i, nb[i, 0], w, rate, c) + _face_flux(i, nb[i, 1], w, rate, c))
            + (_face_flux(i, nb[i, 2], w, rate, c) + _face_flux(i, nb[i, 3], w, rate, c))
        )
    a = _column_force(i, z, v, nb, w, bond, c)
    if gain > 0.0:
        e = (_face_energy(i, nb[i, 0], imp) + _face_energy(i, nb[i, 1], imp)) + (
            _face_energy(i, nb[i, 2], imp) + _face_energy(i, nb[i, 3], imp)
        )
        x = mob[i] * decay + gain * e
        mob[i] = x if x < mmax else mmax
    return a, dwi


# ----------------------------------------------------------------------------- one column
@jit
def _fval(kind, t, p0, p1, p2, p3, k, L):
    """Function ``kind`` and its derivative at phase t.

    Release functions (>= 0: the wall lets go), p0 = n_eff, p1 = g_eff:
    bottom ``-a_w - n - g_eff``, lid ``a_w + g_eff - n``; the derivative is taken by a
    central difference of the drive acceleration (the drive is smooth).
    Gaps (<= 0: contact), flight launched at p0 = t0 from p1 = z0 with p2 = v0, p3 = g_eff:
    bottom ``z - zw``, lid ``zw + L - z``.
    """
    zw, vw, a, da = motion(t, k)
    if kind == F_RELEASE_BOTTOM:
        return -a - p0 - p1, -da
    if kind == F_RELEASE_LID:
        return a + p1 - p0, da
    dt = t - p0
    zp = p1 + p2 * dt - 0.5 * p3 * dt * dt
    vp = p2 - p3 * dt
    if kind == F_GAP_BOTTOM:
        return zp - zw, vp - vw
    return zw + L - zp, vw - vp


@jit
def _release_known(kind, w, neff, geff):
    """Release function and its rate from a precomputed drive state ``w = (z, v, a, j)``."""
    if kind == F_RELEASE_BOTTOM:
        return -w[2] - neff - geff, -w[3]
    return w[2] + geff - neff, w[3]


@jit
def _gap_known(kind, w, t, t0, z0, v0, geff, L):
    """Gap and gap rate of a flight at ``t`` from a precomputed drive state ``w``."""
    dt = t - t0
    zp = z0 + v0 * dt - 0.5 * geff * dt * dt
    vp = v0 - geff * dt
    if kind == F_GAP_BOTTOM:
        return zp - w[0], vp - w[1]
    return w[0] + L - zp, w[1] - vp


@jit
def _root(kind, a, b, fa, fb, p0, p1, p2, p3, k, L):
    """Root of ``kind`` in [a, b], fa and fb of opposite sign (Newton, bisection safeguard)."""
    lo, hi = a, b
    x = a + (b - a) * fa / (fa - fb)
    for _ in range(60):
        fx, dfx = _fval(kind, x, p0, p1, p2, p3, k, L)
        if fx == 0.0:
            return x
        xn, lo, hi = newton_step(x, fx, dfx, lo, hi, fa)
        if abs(xn - x) <= ROOT_TOL or hi - lo <= ROOT_TOL:
            return xn
        x = xn
    return x


@jit
def _deriv_root(kind, a, b, da, db, p0, p1, p2, p3, k, L):
    """Extremum of ``kind`` in (a, b) where its derivative changes sign (secant-bisection)."""
    lo, hi, dlo, dhi = a, b, da, db
    x = lo + (hi - lo) * dlo / (dlo - dhi)
    for _ in range(60):
        _, dx = _fval(kind, x, p0, p1, p2, p3, k, L)
        if dx == 0.0:
            return x
        xn, lo, hi, dlo, dhi = falsi_step(x, dx, lo, hi, dlo, dhi)
        if abs(xn - x) <= ROOT_TOL or hi - lo <= ROOT_TOL:
            return xn
        x = xn
    return x


@jit
def first_nonneg(kind, a, b, fa, da, fb, db, p0, p1, p2, p3, k, L):
    """First phase in [a, b] where function ``kind`` is >= 0, or +inf.

    Checks the end of the interval and, when the derivative changes sign from + to -, the
    interior maximum, so a short positive excursion inside [a, b] is found too (the drive
    and the flight parabola have at most one such extremum in a step of a fraction of a
    cycle).  ``fa, da, fb, db`` are the function and its derivative at the ends.
    """
    if fa >= 0.0:
        return a
    if fb >= 0.0:
        return _root(kind, a, b, fa, fb, p0, p1, p2, p3, k, L)
    if da > 0.0 and db < 0.0:
        m = _deriv_root(kind, a, b, da, db, p0, p1, p2, p3, k, L)
        fm, _ = _fval(kind, m, p0, p1, p2, p3, k, L)
        if fm >= 0.0:
            return _root(kind, a, m, fa, fm, p0, p1, p2, p3, k, L)
    return math.inf


@jit
def _neg_gap_first(kind, a, b, ga, da, gb, db, t0, z0, v0, geff, k, L):
    """First contact (gap <= 0) of a flight in [a, b], or +inf.

    A flight launched from this very wall at ``a = t0`` (instant rupture: zero gap and zero
    gap rate) first rises; a contact inside the step then needs the gap to come back down,
    which is searched after its maximum.  ``ga, da, gb, db``: gap and rate at the ends.
    """
    if ga <= 0.0:
        if a > t0:
            return a
        if gb > 0.0:
            return math.inf
        a2 = a + 1e-7 * (b - a)
        g2, d2 = _fval(kind, a2, t0, z0, v0, geff, k, L)
        if d2 <= 0.0 or g2 <= 0.0:
            return a2
        m = _deriv_root(kind, a2, b, d2, db, t0, z0, v0, geff, k, L) if db < 0.0 else b
        gm, _ = _fval(kind, m, t0, z0, v0, geff, k, L)
        if gm <= 0.0:
            return m
        return _root(kind, m, b, gm, gb, t0, z0, v0, geff, k, L)
    if gb <= 0.0:
        return _root(kind, a, b, ga, gb, t0, z0, v0, geff, k, L)
    if da < 0.0 and db > 0.0:
        m = _deriv_root(kind, a, b, da, db, t0, z0, v0, geff, k, L)
        gm, _ = _fval(kind, m, t0, z0, v0, geff, k, L)
        if gm <= 0.0:
            return _root(kind, a, m, ga, gm, t0, z0, v0, geff, k, L)
    return math.inf


@jit
def _rupt_acc(t, s, sig, neff, geff, k):
    """Gap acceleration during rupture: sig (-a_w - g_eff) - n_eff phi(s), phi of ``K_BRIDGE``."""
    _, _, a, _ = motion(t, k)
    return sig * (-a - geff) - neff * force_factor(s, k)


@jit
def _hermite_root(h, s0, u0, s1, u1, target):
    """Root x in (0, h] of the cubic Hermite interpolant of s minus target, and ds/dt there."""
    lo, hi = 0.0, h
    f0 = s0 - target
    x = h * f0 / (f0 - (s1 - target)) if f0 != s1 - target else 0.5 * h
    val = 0.0
    der = u0
    for _ in range(50):
        t = x / h
        t2 = t * t
        t3 = t2 * t
        h00 = 2 * t3 - 3 * t2 + 1
        h10 = t3 - 2 * t2 + t
        h01 = -2 * t3 + 3 * t2
        h11 = t3 - t2
        val = h00 * s0 + h10 * h * u0 + h01 * s1 + h11 * h * u1 - target
        der = (
            (6 * t2 - 6 * t) * s0 / h
            + (3 * t2 - 4 * t + 1) * u0
            + (-6 * t2 + 6 * t) * s1 / h
            + (3 * t2 - 2 * t) * u1
        )
        xn, lo, hi = newton_step(x, val, der, lo, hi, f0)
        if abs(xn - x) <= 1e-15 + 1e-14 * h:
            x = xn
            break
        x = xn
    return x, der


@jit
def advance_column(mode, wall, z, v, t0, t1, hold, acc, neff, k, c, w0, w1, L):
    """Advance one column from ``t0`` to ``t1`` with the coupling acceleration ``acc``.

    Parameters
    ----------
    mode, wall : int
        STUCK/RUPTURE/FLY and the wall (0 bottom, 1 lid) it is stuck to or rupturing from.
    z, v : float
        Lab height and velocity at ``t0`` (g/omega^2, g/omega).
    t0, t1 : float
        Step (rad).
    hold : float
        The column may not leave the bottom before this phase (planted initial phases).
    acc : float
        Coupling acceleration (g), constant over the step.
    neff : float
        Cohesion number with the mobility applied, n (1 - mobility).
    k, c : float64 arrays
        Core's record of kernel constants (:mod:`wetgranular.core.record`) and the coupling
        record (slots ``C_*``).
    w0, w1 : float64 arrays (4,)
        :func:`wetgranular.core.drive.motion` at ``t0`` and ``t1`` (the same for all columns:
        computed once).
    L : float
        The column's free height H - h_i (g/omega^2; core's ``K_L`` for the uniform layer).

    Returns
    -------
    mode, wall, z, v, dv_imp, code
        New state at ``t1``, the velocity jump summed over the impacts of the step
        (g/omega) and a code of what happened: bit 0 a bottom impact, bit 1 a lid
        impact, bit 2 a bottom departure (bridges broke), bit 3 the event cap was hit.
    """
    sc = k[K_SC]
    instant = not integrates(k) or neff <= 0.0
    geff = 1.0 - acc
    t = t0
    e_imp = 0.0
    code = 0
    # flight launch data (valid in FLY)
    tl, zl, vl = t0, z, v
    # rupture state (valid in RUPTURE): gap s and its rate u
    s = 0.0
    u = 0.0
    if mode == RUPTURE:
        if wall == 0:
            s, u = z - w0[0], v - w0[1]
        else:
            s, u = w0[0] + L - z, w0[1] - v
    nev = 0
    while t < t1:
        nev += 1
        if nev > MAX_EVENTS:
            code |= 8
            break
        if mode == STUCK:
            a = t
            if wall == 0 and hold > a:
                a = hold
            tr = math.inf
            if a < t1:
                kind = F_RELEASE_BOTTOM if wall == 0 else F_RELEASE_LID
                if a == t0:
                    fa, da = _release_known(kind, w0, neff, geff)
                else:
                    fa, da = _fval(kind, a, neff, geff, 0.0, 0.0, k, L)
                fb, db = _release_known(kind, w1, neff, geff)
                tr = first_nonneg(kind, a, t1, fa, da, fb, db, neff, geff, 0.0, 0.0, k, L)
            if tr > t1:
                t = t1
                break
            t = tr
            mode = RUPTURE
            s = 0.0
            u = 0.0
            if instant:
                zw, vw, _, _ = motion(t, k)
                if wall == 1:
                    zw += L
                mode = FLY
                tl, zl, vl = t, zw, vw
                if wall == 0:
                    code |= 4
            continue
        if mode == RUPTURE:
            sig = 1.0 if wall == 0 else -1.0
            hs = c[C_H] / RUPT_SUB
            done = False
            while t < t1 and not done:
                hh = min(hs, t1 - t)
                if hh <= 0.0:
                    break
                # classical RK4 for s'' = f(t, s)
                k1s = u
                k1u = _rupt_acc(t, s, sig, neff, geff, k)
                k2s = u + 0.5 * hh * k1u
                k2u = _rupt_acc(t + 0.5 * hh, s + 0.5 * hh * k1s, sig, neff, geff, k)
                k3s = u + 0.5 * hh * k2u
                k3u = _rupt_acc(t + 0.5 * hh, s + 0.5 * hh * k2s, sig, neff, geff, k)
                k4s = u + hh * k3u
                k4u = _rupt_acc(t + hh, s + hh * k3s, sig, neff, geff, k)
                sn = s + hh * (k1s + 2 * k2s + 2 * k3s + k4s) / 6.0
                un = u + hh * (k1u + 2 * k2u + 2 * k3u + k4u) / 6.0
                if sn >= sc:
                    x, ux = _hermite_root(hh, s, u, sn, un, sc)
                    t = t + x
                    zw, vw, _, _ = motion(t, k)
                    if wall == 0:
                        tl, zl, vl = t, zw + sc, vw + ux
                        code |= 4
                    else:
                        tl, zl, vl = t, zw + L - sc, vw - ux
                    mode = FLY
                    done = True
                elif sn <= 0.0:
                    x, ux = _hermite_root(hh, s, u, sn, un, 0.0) if s > 0.0 else (0.0, 0.0)
                    t = t + max(x, 1e-12)
                    mode = STUCK
                    done = True
                else:
                    s, u = sn, un
                    t = t + hh
            continue
        # FLY: first contact with the bottom or the lid in [t, t1]
        if t == t0:
            ga, da = _gap_known(F_GAP_BOTTOM, w0, t, tl, zl, vl, geff, L)
            la, lda = _gap_known(F_GAP_LID, w0, t, tl, zl, vl, geff, L)
        else:
            ga, da = _fval(F_GAP_BOTTOM, t, tl, zl, vl, geff, k, L)
            la, lda = _fval(F_GAP_LID, t, tl, zl, vl, geff, k, L)
        gb, db = _gap_known(F_GAP_BOTTOM, w1, t1, tl, zl, vl, geff, L)
        lb, ldb = _gap_known(F_GAP_LID, w1, t1, tl, zl, vl, geff, L)
        tb = _neg_gap_first(F_GAP_BOTTOM, t, t1, ga, da, gb, db, tl, zl, vl, geff, k, L)
        tlid = _neg_gap_first(F_GAP_LID, t, t1, la, lda, lb, ldb, tl, zl, vl, geff, k, L)
        ti = min(tb, tlid)
        if ti > t1:
            t = t1
            break
        w = 0 if tb <= tlid else 1
        dtf = ti - tl
        vp = vl - geff * dtf
        zw, vw, _, _ = motion(ti, k)
        e_imp += vw - vp  # velocity jump of the impact
        code |= 1 if w == 0 else 2
        t = ti
        wall = w
        # completely inelastic: the column takes the wall's velocity; rupture at once if
        # inside the release window, else stick
        kind = F_RELEASE_BOTTOM if w == 0 else F_RELEASE_LID
        f, _ = _fval(kind, t, neff, geff, 0.0, 0.0, k, L)
        if f >= 0.0 and not (w == 0 and hold > t):
            mode = RUPTURE
            s = 0.0
            u = 0.0
            if instant:
                if w == 1:
                    zw += L
                mode = FLY
                tl, zl, vl = t, zw, vw
                if w == 0:
                    code |= 4
        else:
            mode = STUCK
    # state at t1
    if t < t1:
        t = t1  # event cap hit: the rest of the step is lost (counted in the code)
    zw, vw = w1[0], w1[1]
    if mode == STUCK:
        if wall == 0:
            return mode, wall, zw, vw, e_imp, code
        return mode, wall, zw + L, vw, e_imp, code
    if mode == RUPTURE:
        if wall == 0:
            return mode, wall, zw + s, vw + u, e_imp, code
        return mode, wall, zw + L - s, vw - u, e_imp, code
    dtf = t1 - tl
    return mode, wall, zl + vl * dtf - 0.5 * geff * dtf * dtf, vl - geff * dtf, e_imp, code


@jit
def cool_and_heat(temp, jump, c):
    """Granular temperature after a macro step and the step's ``int D dt / a^2``.

    Haff's law ``dT/dt = -beta T^(3/2)`` (inelastic collisions inside the column) is solved
    exactly over the step, ``sqrt T(h) = sqrt T / (1 + beta h sqrt T / 2)``, and so is the
    integral of the Enskog self-diffusion ``D = C_DIFF sqrt T`` over it,
    ``(2 C_DIFF / beta) ln(1 + beta h sqrt T / 2)``; then the impacts of the step add
    ``chi jump^2 / 3`` (their kinetic energy per unit mass ``jump^2 / 2``, shared over three
    velocity components).  Returns (T at the end of the step, the next step's rate, capped
    at ``C_RMAX``).  ``temp`` and ``jump`` in (g/omega)^2 and g/omega.
    """
    beta = c[C_HAFF]
    h = c[C_H]
    st = math.sqrt(temp) if temp > 0.0 else 0.0
    x = 0.5 * beta * h * st
    st1 = st / (1.0 + x)
    t_new = st1 * st1 + c[C_HEAT] * jump * jump
    s2 = math.sqrt(t_new)
    x2 = 0.5 * beta * h * s2
    r = 2.0 * c[C_DIFF] / beta * math.log1p(x2) if beta > 0.0 else c[C_DIFF] * h * s2
    if r > c[C_RMAX]:
        r = c[C_RMAX]
    return t_new, r


@pjit
def advance_pass(mode, wall, z, v, t0, hold, acc, mob, imp, codes, k, c, w, dw, temp, rate):
    """Advance every column over [t0, t0 + h] (in place); ``imp`` gets the impact jumps.

    With mechanism ``transport`` the mass change ``dw`` of :func:`coupling_pass` is applied
    first (the column's free height ``L + h (1 - w)`` and cohesion ``n (1 - mob) / w``: the
    same wall bridges hold a heavier column; a column on or peeling off the lid keeps its
    gap to the lid, its height ``z`` moves by ``-h dw``), and after the step the granular
    temperature and the next diffusion rate follow from :func:`cool_and_heat`.
    """
    m = z.shape[0]
    t1 = t0 + c[C_H]
    w0 = np.empty(4)
    w1 = np.empty(4)
    w0[0], w0[1], w0[2], w0[3] = motion(t0, k)
    w1[0], w1[1], w1[2], w1[3] = motion(t1, k)
    for i in prange(m):
        z[i], v[i], w[i], imp[i], rate[i] = _advance_one(
            i, mode, wall, z[i], v[i], w[i], dw[i], rate[i], t0, t1, hold, acc[i], mob, codes,
            temp, k, c, w0, w1,
        )  # fmt: skip


@jit
def _advance_one(i, mode, wall, zi, vi, wi, dwi, ri, t0, t1, hold, acc_i, mob, codes, temp, k,
                 c, w0, w1):  # fmt: skip
    """Column i's part of :func:`advance_pass`: returns its new (z, v, w, impact jump, rate).

    Writes only entry i of ``mode, wall, codes, temp``.
    """
    neff = k[K_N] * (1.0 - mob[i])
    L = k[K_L]
    mech = c[C_MECH] != 0.0
    if mech:
        h0 = c[C_H0]
        wi = wi + dwi
        neff = neff / wi
        L = L + h0 * (1.0 - wi)
        if wall[i] == 1 and mode[i] != FLY:
            # a layer held by (or peeling off) the lid keeps its gap to the lid: the
            # grains it gained or lost move its lower surface
            zi = zi - h0 * dwi
    md, wl, zn, vn, e, code = advance_column(
        mode[i], wall[i], zi, vi, t0, t1, hold[i], acc_i, neff, k, c, w0, w1, L
    )
    mode[i] = md
    wall[i] = wl
    codes[i] |= code
    if mech:
        temp[i], ri = cool_and_heat(temp[i], e, c)
    return zn, vn, wi, e, ri


@pjit
def step_pass(mode, wall, z, v, w, rate, imp, z2, v2, w2, rate2, imp2, t0, hold, mob, codes,
              temp, nb, bond, dzp, k, c):  # fmt: skip
    """One macro step of every column in one parallel region (double-buffered).

    The same per-column arithmetic as :func:`coupling_pass` followed by
    :func:`advance_pass` (bit for bit), but each column reads its neighbours' heights,
    velocities, masses, rates and impact jumps from the arrays of the step's start
    (``z, v, w, rate, imp``) and writes its own into ``z2, v2, w2, rate2, imp2``: one
    barrier per step instead of two.
    """
    m = z.shape[0]
    t1 = t0 + c[C_H]
    gain = c[C_MOB_GAIN]
    decay = c[C_MOB_DECAY]
    mmax = c[C_MOB_MAX]
    mech = c[C_MECH] != 0.0
    w0 = np.empty(4)
    w1 = np.empty(4)
    w0[0], w0[1], w0[2], w0[3] = motion(t0, k)
    w1[0], w1[1], w1[2], w1[3] = motion(t1, k)
    for i in prange(m):
        a, dwi = _couple_one(i, z, v, nb, imp, mob, c, w, rate, bond, dzp, mech, gain, decay,
                             mmax)  # fmt: skip
        z2[i], v2[i], w2[i], imp2[i], rate2[i] = _advance_one(
            i, mode, wall, z[i], v[i], w[i], dwi, rate[i], t0, t1, hold, a, mob, codes, temp,
            k, c, w0, w1,
        )  # fmt: skip


# ----------------------------------------------------------------------------- run loop
@jit
def make_record(n_frames, m):
    """Float32 frame buffer (n_frames, m) for recorded heights."""
    return np.zeros((n_frames, m), dtype=np.float32)


@jit
def run_steps(
    mode,
    wall,
    z,
    v,
    mob,
    imp,
    hold,
    nb,
    k,
    c,
    w,
    temp,
    rate,
    bond,
    dzp,
    massrec,
    step0,
    nsteps,
    steps_per_cycle,
    strobe_offset,
    strobe,
    strobe0,
    phase_every,
    phases,
    phases0,
    mobrec,
    codes,
):
    """Run ``nsteps`` macro steps from step index ``step0``, recording frames.

    At every step whose index ``i`` satisfies ``i % steps_per_cycle == strobe_offset`` the
    heights relative to the bottom are written to ``strobe[i // steps_per_cycle - strobe0]``
    (when inside the buffer); every ``phase_every`` steps the heights go to
    ``phases[i // phase_every - phases0]`` and the mobilities to ``mobrec`` (same index).
    ``codes`` collects the event bits of :func:`advance_column` per column (OR over steps).
    ``w, temp, rate, bond, dzp`` are the transport state (:func:`coupling_pass`,
    :func:`advance_pass`); ``massrec`` (same shape as ``strobe``) gets ``w`` at the strobe.
    """
    h = c[C_H]
    m = z.shape[0]
    ns = strobe.shape[0]
    npf = phases.shape[0]
    # double buffers: (za, ...) hold the state at the start of a step, (zb, ...) get its end
    za, va, wa, ra, ia = z, v, w, rate, imp
    zb, vb, wb, rb, ib = np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    for kk in range(nsteps):
        ks = step0 + kk
        t0 = ks * h
        if ks % steps_per_cycle == strobe_offset:
            j = ks // steps_per_cycle - strobe0
            if 0 <= j < ns:
                zw, _, _, _ = motion(t0, k)
                for i in range(m):
                    strobe[j, i] = za[i] - zw
                    massrec[j, i] = wa[i]
        if phase_every > 0 and ks % phase_every == 0:
            j = ks // phase_every - phases0
            if 0 <= j < npf:
                zw, _, _, _ = motion(t0, k)
                for i in range(m):
                    phases[j, i] = za[i] - zw
                    mobrec[j, i] = mob[i]
        step_pass(mode, wall, za, va, wa, ra, ia, zb, vb, wb, rb, ib, t0, hold, mob, codes,
                  temp, nb, bond, dzp, k, c)  # fmt: skip
        za, zb = zb, za
        va, vb = vb, va
        wa, wb = wb, wa
        ra, rb = rb, ra
        ia, ib = ib, ia
    if nsteps % 2 == 1:  # the end state is in the scratch buffers: back into the caller's
        z[:] = za
        v[:] = va
        w[:] = wa
        rate[:] = ra
        imp[:] = ia
    return step0 + nsteps
