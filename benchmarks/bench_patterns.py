"""Benchmark: the 2:1 forced CGLE on a 256 x 256 periodic box, this solver against py-pde.

The problem: the default k = 2 medium of ``wetgranular pattern --k 2`` (mu = 1, nu = 1.5,
alpha = 2, beta = 0, gamma = 1.6) on a periodic box of side 64 (dx = 0.25), from a smooth
seeded initial condition (random low Fourier modes) to t = 10, when kinks have formed.

Accuracy: relative L2 error at t = 10 against a fine reference (this solver, ETDRK4 on
512 x 512 with dt = 0.02, interpolated spectrally onto the 256 x 256 cell centres).

py-pde: a PDEBase subclass with a numba right-hand side (the fast path py-pde recommends),
second-order finite differences on the same 256 x 256 grid; the explicit Euler (adaptive),
Adams-Bashforth (dt = 1e-3, near its stability limit) and Runge-Kutta (adaptive) solvers
are tried; the fastest is kept and its error is the target accuracy.  This solver
then takes the largest time step (of a list) whose error does not exceed that target.
Wall times are medians of repeated runs in the same process; numba compilation is excluded
for both (our run includes the construction of the ETD coefficients).

Also printed: steps per second at 256 x 256 for each scheme and precision (median).

Run: ``.venv/bin/python benchmarks/bench_patterns.py [--quick]``.  Exits with code 1 and a
message if py-pde is not importable (install the ``bench`` extra).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np
import scipy.fft as sfft

from wetgranular.patterns import PatternParams, Solver

L, N, T = 64.0, 256, 10.0
COEF = dict(mu=1.0, nu=1.5, alpha=2.0, beta=0.0, forcing=1.6)


def initial(n: int, seed: int = 7) -> np.ndarray:
    """Smooth seeded initial field: random Fourier modes |q| <= 6 (2 pi / L), amplitude 0.1."""
    x = (np.arange(n) + 0.5) * L / n
    xx, yy = np.meshgrid(x, x)
    rng = np.random.default_rng(seed)
    a = np.zeros((n, n), complex)
    for kx in range(-6, 7):
        for ky in range(-6, 7):
            if kx * kx + ky * ky <= 36:
                c = rng.standard_normal() + 1j * rng.standard_normal()
                a += 0.02 * c * np.exp(2j * np.pi * (kx * xx + ky * yy) / L)
    return a


def params(n: int, dt: float, scheme: str = "etdrk4", precision: str = "double"):
    return PatternParams(
        k=2,
        **COEF,
        box=L,
        grid_size=n,
        radius=None,
        dt=dt,
        t_end=T,
        scheme=scheme,
        precision=precision,
        workers=1,
    )


_A0: dict[int, np.ndarray] = {}


def ours(n: int, dt: float, scheme: str = "etdrk4", precision: str = "double"):
    """Run this solver to T; the timing includes building the ETD coefficients."""
    if n not in _A0:
        _A0[n] = initial(n)  # outside the timing, as for py-pde
    t0 = time.perf_counter()
    s = Solver(params(n, dt, scheme, precision), _A0[n])
    s.run(T)
    a = s.field
    return a, time.perf_counter() - t0


def to_coarse(a_fine: np.ndarray, n: int) -> np.ndarray:
    """Spectral interpolation of a cell-centred 2n field onto the n cell centres."""
    m = a_fine.shape[0]
    h = L / m
    q = 2 * np.pi * sfft.fftfreq(m, d=h)
    shift = np.exp(1j * q * h / 2)  # coarse centre i sits at fine index 2 i + 1/2
    f = sfft.fft2(a_fine) * shift[None, :] * shift[:, None]
    keep = np.r_[0 : n // 2, m - n // 2 : m]
    g = f[np.ix_(keep, keep)]
    g[n // 2, :] = 0  # drop the unpaired Nyquist mode
    g[:, n // 2] = 0
    return sfft.ifft2(g) * (n * n) / (m * m)


def rel_err(a: np.ndarray, ref: np.ndarray) -> float:
    return float(np.linalg.norm(a - ref) / np.linalg.norm(ref))


def median_time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        out, t = fn()
        times.append(t)
    return statistics.median(times), out


def pypde_runner():
    import pde

    mu, nu, alpha, beta, gamma = (COEF[k] for k in ("mu", "nu", "alpha", "beta", "forcing"))
    c_lin, c_lap, c_nl = complex(mu, nu), complex(1, alpha), complex(1, beta)

    class FCGLE2(pde.PDEBase):
        """dA/dt = (mu + i nu) A + (1 + i alpha) lap A - (1 + i beta)|A|^2 A + gamma A*."""

        def evolution_rate(self, state, t=0):
            lap = state.laplace(bc="periodic")
            a = state.data
            rate = c_lin * a + c_lap * lap.data - c_nl * np.abs(a) ** 2 * a + gamma * np.conj(a)
            return pde.ScalarField(state.grid, data=rate, dtype=complex)

        def make_evolution_rate(self, state, backend):
            # py-pde >= 0.59 API: the backend compiles the returned function with numba
            laplace = state.grid.make_operator("laplace", bc="periodic")

            def rhs(a, t):
                lap = laplace(a)
                out = np.empty_like(a)
                for i in range(a.shape[0]):
                    for j in range(a.shape[1]):
                        z = a[i, j]
                        r2 = z.real * z.real + z.imag * z.imag
                        out[i, j] = (
                            c_lin * z
                            + c_lap * lap[i, j]
                            - c_nl * r2 * z
                            + gamma * (z.real - 1j * z.imag)
                        )
                return out

            return rhs

    grid = pde.CartesianGrid([[0, L], [0, L]], [N, N], periodic=[True, True])
    eq = FCGLE2()

    def make(kind: str, tol: float, dt: float):
        if kind == "runge-kutta":
            solver = pde.RungeKuttaSolver(eq, backend="numba", adaptive=True, tolerance=tol)
        elif kind == "euler":
            solver = pde.EulerSolver(eq, backend="numba", adaptive=True, tolerance=tol)
        else:
            solver = pde.AdamsBashforthSolver(eq, backend="numba")
        state = pde.ScalarField(grid, data=initial(N), dtype=complex)
        stepper = solver.make_stepper(state, dt=dt)
        warm = state.copy()
        stepper(warm, 0.0, 0.01)  # compile

        def run():
            st = pde.ScalarField(grid, data=initial(N), dtype=complex)
            t0 = time.perf_counter()
            stepper(st, 0.0, T)
            return st.data.copy(), time.perf_counter() - t0

        return run

    return make


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    try:
        import pde  # noqa: F401
    except ImportError:
        print(
            "error: py-pde is not importable; install the benchmark extra "
            "(pip install -e '.[bench]' or pip install py-pde) and rerun",
            file=sys.stderr,
        )
        return 1
    reps = 3 if args.quick else 5
    reps_pde = 1 if args.quick else 3
    print(f"2:1 forced CGLE, {N}x{N} periodic box L={L:g}, t_end={T:g}, coefficients {COEF}")
    Solver(params(32, 0.1), initial(32)).run(0.2)  # compile the kernels

    print("reference: ETDRK4 512x512, dt=0.02 ...", flush=True)
    ref_fine, t_ref = ours(512, 0.02)
    ref = to_coarse(ref_fine, N)
    check, _ = ours(N, 0.01)
    print(f"  ({t_ref:.1f} s) spectral 256 vs 512 reference: rel. L2 {rel_err(check, ref):.2e}")

    make = pypde_runner()
    print("py-pde (finite differences, numba rhs) on 256x256:")
    results = []
    for kind, tol, dt in (
        ("euler", 1e-3, 1e-4),
        ("adams-bashforth", 0.0, 1e-3),
        ("runge-kutta", 1e-3, 1e-3),
    ):
        try:
            run = make(kind, tol, dt)
            a, tm = run()
        except Exception as exc:  # a diverging or failing configuration
            print(f"  {kind:16s} tol={tol:g} dt={dt:g}: failed ({type(exc).__name__}: {exc})")
            continue
        err = rel_err(a, ref) if np.all(np.isfinite(a)) else float("inf")
        print(
            f"  {kind:16s} tol={tol:g} dt0={dt:g}: {tm:8.2f} s  rel. L2 error {err:.3e}",
            flush=True,
        )
        if np.isfinite(err):
            results.append((kind, tol, dt, tm, err, run))
    if not results:
        print("error: no py-pde configuration succeeded", file=sys.stderr)
        return 1
    pick = min(results, key=lambda r: r[3])
    times = [pick[3]] + [pick[5]()[1] for _ in range(reps_pde - 1)]
    t_pde = statistics.median(times)
    target = pick[4]
    print(
        f"  -> fastest py-pde: {pick[0]}: median {t_pde:.2f} s of {len(times)}, "
        f"its accuracy (the target) {target:.3e}"
    )

    print("this solver on 256x256 (largest dt with error <= target):")
    summary = []
    for scheme in ("etdrk4", "etd2"):
        for precision in ("double", "single"):
            chosen = None
            for dt in (0.25, 0.2, 0.125, 0.1, 0.05, 0.025, 0.0125):
                try:
                    p = params(N, dt, scheme, precision)
                except ValueError:
                    continue  # beyond the stability limit
                a, _ = ours(N, dt, scheme, precision)
                err = rel_err(a, ref)
                if err <= target:
                    chosen = (dt, err, p.n_steps)
                    break
            if chosen is None:
                print(f"  {scheme} {precision}: no dt in the list reaches the target")
                continue
            dt, err, nst = chosen
            tm, _ = median_time(lambda dt=dt, s=scheme, pr=precision: ours(N, dt, s, pr), reps)
            ratio = t_pde / tm
            print(
                f"  {scheme:6s} {precision:6s} dt={dt:<6g} ({nst:4d} steps): {tm:7.3f} s  "
                f"rel. L2 error {err:.3e}  speed-up vs py-pde {ratio:6.1f}x"
            )
            summary.append((scheme, precision, tm, ratio))

    print("throughput at 256x256 (median of repeats, 200 steps each):")
    for scheme, dt in (("etdrk4", 0.1), ("etd2", 0.05)):
        for precision in ("double", "single"):
            s = Solver(params(N, dt, scheme, precision), initial(N))
            s.step(3)
            rates = []
            for _ in range(reps):
                t0 = time.perf_counter()
                s.step(200)
                rates.append(200 / (time.perf_counter() - t0))
            print(f"  {scheme:6s} {precision:6s}: {statistics.median(rates):7.0f} steps/s")
    if summary:
        best = max(summary, key=lambda r: r[3])
        print(f"best speed-up at equal accuracy: {best[3]:.1f}x ({best[0]}, {best[1]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
