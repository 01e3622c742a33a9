"""Pseudo-spectral exponential time differencing solver of the k:1 forced CGLE.

Choice of stepper.  The linear part ``L = (mu + i nu) - (1 + i alpha)|q|^2`` is diagonal in
Fourier space and stiff (``|L| dt`` reaches ``~ (pi/dx)^2 dt``, hundreds at the default grid),
so it is integrated exactly by exponential time differencing; the nonlinear and forcing terms
(and the wall penalisation) are explicit:

* ``"etdrk4"`` (default): the fourth-order ETD Runge-Kutta scheme of Cox & Matthews (2002) in
  the stable form of Kassam & Trefethen (2005), phi functions by contour integrals (32 points
  on a unit circle) where ``|L dt| < 1/2`` and closed forms elsewhere (accurate to 1e-13).
  Global error O(dt^4) in time, spectral in space; 4 nonlinear evaluations (8 FFTs) per step.
* ``"etd2"``: the second-order multistep ETD2 of Cox & Matthews, first step ETD1.  Global error
  O(dt^2); 1 nonlinear evaluation (2 FFTs) per step.

No dealiasing is applied: the fields are smooth on the grid (fronts span several points).
Stability is limited only by the explicit terms: ``dt * rate <= 2.5`` (etdrk4) or ``1.0``
(etd2), ``rate`` being :attr:`PatternParams.explicit_rate`; larger steps are refused.

FFTs use :mod:`scipy.fft` with ``workers`` threads; element-wise work runs in numba kernels
(:mod:`wetgranular.patterns._kernels`, serial: faster than threads at these sizes).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable

import numpy as np
import scipy.fft as sfft

from ..base.errors import InputError
from . import _kernels as K
from .container import coordinates, wall_mask
from .params import PatternParams

__all__ = [
    "Solver",
    "wavenumbers",
    "linear_symbol",
    "nonlinear_numpy",
    "initial_condition",
    "phi_functions",
]

log = logging.getLogger(__name__)


def wavenumbers(box: float, n: int, dims: int = 2) -> np.ndarray:
    """Squared wavenumber ``|q|^2`` on the FFT grid, shape ``(n,) * dims`` (1/ell^2).

    Examples
    --------
    >>> from wetgranular.patterns.solver import wavenumbers
    >>> q2 = wavenumbers(6.283185307179586, 4, dims=1)
    >>> q2.round(6).tolist()
    [0.0, 1.0, 4.0, 1.0]
    """
    q = 2 * np.pi * sfft.fftfreq(n, d=box / n)
    if dims == 1:
        return q**2
    return q[None, :] ** 2 + q[:, None] ** 2


def linear_symbol(p: PatternParams, dims: int = 2) -> np.ndarray:
    """Fourier symbol ``(mu + i nu) - (1 + i alpha)|q|^2`` of the linear part (1/tau).

    Examples
    --------
    >>> from wetgranular.patterns import PatternParams
    >>> from wetgranular.patterns.solver import linear_symbol
    >>> p = PatternParams.default(2, grid_size=8, box=8.0, radius="none")
    >>> complex(linear_symbol(p)[0, 0]) == complex(p.mu, p.nu)
    True
    """
    return complex(p.mu, p.nu) - complex(1.0, p.alpha) * wavenumbers(p.box, p.grid_size, dims)


def _phi_direct(z: np.ndarray, which: str) -> list[np.ndarray]:
    ez = np.exp(z)
    if which == "etdrk4":
        return [
            (np.exp(z / 2) - 1) / z,
            (-4 - z + ez * (4 - 3 * z + z**2)) / z**3,
            (2 + z + ez * (-2 + z)) / z**3,
            (-4 - 3 * z - z**2 + ez * (4 - z)) / z**3,
        ]
    return [(ez - 1) / z, (ez - 1 - z) / z**2]


def phi_functions(z: np.ndarray, which: str, m: int = 32) -> tuple[np.ndarray, ...]:
    """ETD coefficient functions of ``z = L dt`` (Kassam & Trefethen).

    Where ``|z| < 1/2`` the closed forms suffer from cancellation, so they are evaluated as
    the mean over ``m`` points of a unit circle around z (contour integral, exponentially
    accurate); elsewhere the closed forms are used directly.

    Parameters
    ----------
    z : numpy.ndarray
        Complex array ``L dt`` (dimensionless).
    which : str
        ``"etdrk4"``: returns ``(Q, f1, f2, f3)`` divided by dt (i.e. the K-T coefficients
        over dt); ``"etd2"``: returns ``(phi1, phi2)`` with ``phi1 = (e^z - 1)/z``,
        ``phi2 = (e^z - 1 - z)/z^2``.
    m : int
        Contour points on the unit circle around each small z.

    Returns
    -------
    tuple of numpy.ndarray
        Arrays of the shape of ``z`` (complex128).

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.solver import phi_functions
    >>> coefficients = phi_functions(np.array([-1e-3, -1.0]), "etdrk4")
    >>> len(coefficients), coefficients[0].dtype
    (4, dtype('complex128'))
    """
    flat = np.asarray(z, dtype=complex).ravel()
    uniq, inverse = np.unique(flat, return_inverse=True)
    small = np.abs(uniq) < 0.5  # contour points then stay >= 0.5 from the origin
    big = ~small
    nfun = 4 if which == "etdrk4" else 2
    outs = [np.empty(uniq.size, dtype=complex) for _ in range(nfun)]
    with np.errstate(divide="ignore", invalid="ignore"):
        if big.any():
            for o, v in zip(outs, _phi_direct(uniq[big], which), strict=True):
                o[big] = v
        if small.any():
            r = np.exp(2j * np.pi * (np.arange(m) + 0.5) / m)
            lr = uniq[small, None] + r[None, :]
            for o, v in zip(outs, _phi_direct(lr, which), strict=True):
                o[small] = v.mean(axis=1)
    return tuple(o[inverse].reshape(np.shape(z)) for o in outs)


def nonlinear_numpy(a: np.ndarray, p: PatternParams, chi: np.ndarray | float = 0.0) -> np.ndarray:
    """Readable NumPy twin of the nonlinear kernel (for tests).

    Parameters
    ----------
    a : numpy.ndarray
        Complex field A in real space.
    p : PatternParams
        Coefficients.
    chi : numpy.ndarray or float
        Outside indicator of the container (0 inside, 1 outside).

    Returns
    -------
    numpy.ndarray
        ``(1 - chi)(-(1 + i beta)|A|^2 A + gamma conj(A)^(k-1) + h) - chi (mu + i nu + c) A``
        with h = bias exp(i bias_phase) (1/tau).

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns import PatternParams
    >>> from wetgranular.patterns.solver import nonlinear_numpy
    >>> p = PatternParams.default(2, grid_size=8, box=8.0, radius="none")
    >>> a = np.full((8, 8), 1.0 + 0j)
    >>> complex(nonlinear_numpy(a, p)[0, 0]) == -(1 + 1j * p.beta) + p.forcing
    True
    """
    forcing = p.forcing * np.conj(a) ** (p.k - 1)
    h = p.bias * np.exp(1j * p.bias_phase)
    reaction = -(1 + 1j * p.beta) * np.abs(a) ** 2 * a + forcing + h
    return (1 - chi) * reaction - chi * (p.mu + 1j * p.nu + p.wall_damping) * a


def initial_condition(p: PatternParams, dims: int = 2) -> np.ndarray:
    """Seeded initial condition named by ``p.init`` (complex128, real space).

    ``"random"``: independent complex Gaussian noise of rms amplitude ``p.noise`` per point.
    ``"vortex"``: ``tanh(r / 2) e^{i theta}`` times the amplitude bound, one phase singularity
    of winding +1 at the box centre, plus the same noise.

    Examples
    --------
    >>> from wetgranular.patterns import PatternParams
    >>> from wetgranular.patterns.solver import initial_condition
    >>> a = initial_condition(PatternParams.default(3, grid_size=32, box=16.0, radius=4.0))
    >>> a.shape, a.dtype
    ((32, 32), dtype('complex128'))
    """
    rng = np.random.default_rng(p.seed)
    shape = (p.grid_size,) * dims
    noise = p.noise / np.sqrt(2) * (rng.standard_normal(shape) + 1j * rng.standard_normal(shape))
    if p.init == "random":
        return noise
    if dims != 2:
        raise InputError(f"init={p.init!r} is not allowed: a vortex needs a 2-D grid")
    x, y = coordinates(p.box, p.grid_size)
    xx, yy = np.meshgrid(x, y)
    amp = p.amplitude * np.tanh(np.hypot(xx, yy) / 2.0)
    return amp * np.exp(1j * np.arctan2(yy, xx)) + noise


class Solver:
    """Time stepper of the k:1 forced CGLE on a periodic box with an optional round container.

    Parameters
    ----------
    params : PatternParams
        Validated parameters.
    a0 : numpy.ndarray, optional
        Initial field in real space, shape ``(n,) * dims``; default
        :func:`initial_condition`.
    dims : int
        1 or 2 (1-D runs are periodic lines, used for fronts; the container needs 2-D).

    Attributes
    ----------
    t : float
        Current time (tau).
    steps : int
        Steps taken.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns import PatternParams
    >>> from wetgranular.patterns.solver import Solver
    >>> p = PatternParams.default(2, grid_size=32, box=16.0, radius="none", t_end=5.0, seed=1)
    >>> s = Solver(p, a0=np.full((32, 32), 0.1 + 0j))
    >>> s.run(30.0)
    >>> bool(np.ptp(np.abs(s.field)) < 1e-6)
    True
    """

    def __init__(self, params: PatternParams, a0: np.ndarray | None = None, dims: int = 2):
        p = params
        if dims not in (1, 2):
            raise InputError(f"dims={dims!r} is not allowed: 1 or 2")
        self.params = p
        self.dims = dims
        self.shape = (p.grid_size,) * dims
        self.ctype = np.complex128 if p.precision == "double" else np.complex64
        rtype = np.float64 if p.precision == "double" else np.float32
        w = p.workers
        if w is None:
            # measured: threading only pays from 512^2 on
            w = (os.cpu_count() or 1) if p.grid_size >= 512 else 1
        self.workers = w
        if a0 is None:
            a0 = initial_condition(p, dims)
        a0 = np.asarray(a0)
        if a0.shape != self.shape:
            raise InputError(f"a0 shape={a0.shape} is not allowed: expected {self.shape}")
        if not np.all(np.isfinite(a0)):
            raise InputError("a0 is not allowed: it contains NaN or inf")
        if p.radius is not None and dims == 2:
            chi = wall_mask(p.box, p.grid_size, p.radius, p.wall_width)
        else:
            chi = np.zeros(self.shape)
        self.chi = chi
        self._w = np.ascontiguousarray((1 - chi).ravel(), dtype=rtype)
        self._cw = np.ascontiguousarray(
            (chi * complex(p.mu + p.wall_damping, p.nu)).ravel(), dtype=self.ctype
        )
        lin = linear_symbol(p, dims)
        h = p.dt
        z = lin * h

        def c(x: np.ndarray) -> np.ndarray:
            return np.ascontiguousarray(np.asarray(x).ravel(), dtype=self.ctype)

        if p.scheme == "etdrk4":
            q, f1, f2, f3 = phi_functions(z, "etdrk4")
            self._e, self._e2 = c(np.exp(z)), c(np.exp(z / 2))
            self._q, self._f1, self._f2, self._f3 = c(h * q), c(h * f1), c(h * f2), c(h * f3)
        else:
            ph1, ph2 = phi_functions(z, "etd2")
            self._e = c(np.exp(z))
            self._g1, self._g2 = c(h * ph1), c(h * ph2)
            self._nprev: np.ndarray | None = None
        self._v = c(self._fft(np.asarray(a0, dtype=self.ctype)))
        self._buf = np.empty(self._v.size, dtype=self.ctype)
        self._stage = [np.empty(self._v.size, dtype=self.ctype) for _ in range(3)]
        self.t = 0.0
        self.steps = 0
        self._beta = float(p.beta)
        self._gamma = float(p.forcing)
        h = p.bias * np.exp(1j * p.bias_phase)
        self._hr, self._hi = float(h.real), float(h.imag)

    # ----------------------------------------------------------------- FFT helpers
    def _fft(self, x: np.ndarray, overwrite: bool = False) -> np.ndarray:
        return sfft.fftn(x, workers=self.workers, overwrite_x=overwrite)

    def _ifft(self, x: np.ndarray, overwrite: bool = False) -> np.ndarray:
        return sfft.ifftn(x, workers=self.workers, overwrite_x=overwrite)

    def _nhat(self, vhat: np.ndarray, overwrite: bool = False) -> np.ndarray:
        """Fourier transform of the nonlinear term at the state ``vhat`` (flat)."""
        u = self._ifft(vhat.reshape(self.shape), overwrite=overwrite).ravel()
        K.nonlinear(
            u,
            self._buf,
            self._w,
            self._cw,
            self._beta,
            self._gamma,
            self.params.k,
            self._hr,
            self._hi,
        )
        return np.ascontiguousarray(self._fft(self._buf.reshape(self.shape)).ravel())

    # ----------------------------------------------------------------- stepping
    def step(self, nsteps: int = 1) -> None:
        """Advance by ``nsteps`` time steps of ``params.dt``."""
        if self.params.scheme == "etdrk4":
            a, b, cc = self._stage
            for _ in range(nsteps):
                v = self._v
                nv = self._nhat(v)
                K.stage(a, self._e2, v, self._q, nv)
                na = self._nhat(a)
                K.stage(b, self._e2, v, self._q, na)
                nb = self._nhat(b, overwrite=False)
                K.stage_c(cc, self._e2, a, self._q, nb, nv)
                nc = self._nhat(cc)
                K.etdrk4_final(v, self._e, self._f1, self._f2, self._f3, nv, na, nb, nc)
        else:
            for _ in range(nsteps):
                nv = self._nhat(self._v)
                if self._nprev is None:
                    self._nprev = nv.copy()
                K.etd2_update(self._v, self._e, self._g1, self._g2, nv, self._nprev)
        self.steps += nsteps
        self.t = self.steps * self.params.dt

    def run(
        self,
        t_end: float,
        *,
        every: int = 0,
        callback: Callable[[Solver], None] | None = None,
        check: bool = True,
    ) -> None:
        """Step until ``t >= t_end``, calling ``callback(self)`` every ``every`` steps.

        Parameters
        ----------
        t_end : float
            Final time (tau).
        every : int
            Steps between callbacks (0: no callbacks).
        callback : callable, optional
            Called with the solver after each chunk of ``every`` steps.
        check : bool
            Raise :class:`~wetgranular.base.errors.InputError` if the field stops being finite.
        """
        target = int(round(t_end / self.params.dt))
        chunk = every if every > 0 else max(1, target - self.steps)
        while self.steps < target:
            self.step(min(chunk, target - self.steps))
            if check and not np.isfinite(self._v[: min(64, self._v.size)]).all():
                raise InputError(
                    f"dt={self.params.dt!r} is not allowed: the solution diverged at "
                    f"t={self.t:g}; use a smaller time step"
                )
            if callback is not None and every > 0:
                callback(self)

    # ----------------------------------------------------------------- state
    @property
    def field(self) -> np.ndarray:
        """The current field A in real space (complex, shape ``(n,) * dims``)."""
        return self._ifft(self._v.reshape(self.shape))

    @field.setter
    def field(self, a: np.ndarray) -> None:
        a = np.asarray(a, dtype=self.ctype)
        if a.shape != self.shape:
            raise InputError(f"field shape={a.shape} is not allowed: expected {self.shape}")
        self._v = np.ascontiguousarray(self._fft(a).ravel())
        if self.params.scheme == "etd2":
            self._nprev = None
