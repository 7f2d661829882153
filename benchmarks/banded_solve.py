"""The Hermite kernel's banded solve: its own compiled LU against LAPACK's ``dgbsv`` (scipy).

The Hermite elements' time loop runs in one compiled kernel (numba) and solves one banded system
per Newton iteration: 4 unknowns per node, half bandwidth ``KB`` = 7, 84 unknowns at the reference
swimmer's 20 elements, 164 at 40. The same random band matrices (the nodal system's shape,
pivoting needed) are solved three ways, 2000 solves each, minimum of 5 repeats:

1. ``band_factor`` + ``band_back`` called from compiled code, as the kernel calls them;
2. LAPACK ``dgbsv`` called from compiled code through ``numba.objmode`` (the kernel would have to
   leave compiled code once per Newton iteration: this is what using LAPACK there costs);
3. LAPACK ``dgbsv`` from a Python loop (LAPACK's best case outside a compiled kernel).

The answers agree to round-off (printed). Last line: ``ratio <LAPACK from the kernel over the
kernel's own solve, at 20 elements>`` (above 1: the kernel's own is faster).
Run: .venv/bin/python benchmarks/banded_solve.py
"""

from __future__ import annotations

import time

import numba
import numpy as np
from _record import recorded
from scipy.linalg import lapack

from fishbeam.mechanics.forward.hermite_band import band_back, band_factor
from fishbeam.mechanics.forward.hermite_model import KB

SOLVES, REPEATS = 2000, 5


def band_matrices(n, count, seed=0):
    """``count`` random matrices of half bandwidth KB in the kernel's row storage (n, 3 KB + 1), a
    weak diagonal so that partial pivoting swaps rows, and the same in LAPACK's (2 KB + KB + 1, n)."""
    rng = np.random.default_rng(seed)
    rows = np.zeros((count, n, 3 * KB + 1))
    lap = np.zeros((count, 3 * KB + 1, n))
    for c in range(count):
        for i in range(n):
            for j in range(max(0, i - KB), min(n, i + KB + 1)):
                v = rng.normal() + (0.5 if i == j else 0.0)
                rows[c, i, j - i + KB] = v
                lap[c, 2 * KB + i - j, j] = v  # LAPACK gb storage with kl rows of fill on top
    return rows, lap


@numba.njit(cache=True)
def own_solves(rows, b):
    x = np.empty(b.shape[1])
    perm = np.empty(b.shape[1], np.int64)
    out = np.empty_like(b)
    for c in range(rows.shape[0]):
        A = rows[c].copy()
        r = b[c].copy()
        band_factor(A, perm)
        band_back(A, perm, r, x)
        out[c] = x
    return out


def _dgbsv(ab, r):
    return lapack.dgbsv(KB, KB, ab, r)[2]


@numba.njit
def lapack_from_kernel(lap, b):
    out = np.empty_like(b)
    for c in range(lap.shape[0]):
        ab = lap[c].copy()
        r = b[c].copy()
        with numba.objmode(x="float64[:]"):
            x = _dgbsv(ab, r)
        out[c] = x
    return out


def lapack_from_python(lap, b):
    out = np.empty_like(b)
    for c in range(lap.shape[0]):
        out[c] = lapack.dgbsv(KB, KB, lap[c], b[c])[2]
    return out


def best(fn, *args):
    fn(*args[:1], *args[1:])  # compile / warm up
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        out = fn(*args)
        times.append(time.perf_counter() - t0)
    return min(times), out


def main():
    ratios = {}
    for elements in (20, 40):
        n = 4 * (elements + 1)
        rows, lap = band_matrices(n, SOLVES)
        b = np.random.default_rng(1).normal(size=(SOLVES, n))
        t_own, x_own = best(own_solves, rows, b)
        t_kernel, x_kernel = best(lapack_from_kernel, lap, b)
        t_py, x_py = best(lapack_from_python, lap, b)
        dense = np.array([np.linalg.solve(_dense(rows[c], n), b[c]) for c in range(10)])
        err = max(np.abs(x_own[:10] - dense).max(), np.abs(x_kernel[:10] - dense).max()) / np.abs(dense).max()
        print(
            f"{elements} elements ({n} unknowns): per solve own {1e6 * t_own / SOLVES:.1f} us, "
            f"LAPACK from the kernel {1e6 * t_kernel / SOLVES:.1f} us, "
            f"LAPACK from Python {1e6 * t_py / SOLVES:.1f} us; "
            f"largest difference from a dense solve {err:.1e} of the solution's peak"
        )
        assert np.allclose(x_own, x_py, rtol=1e-9, atol=1e-9 * np.abs(x_py).max())
        ratios[elements] = t_kernel / t_own
    print(f"LAPACK from the kernel over the kernel's own solve: {ratios[20]:.2f} (20 elements), {ratios[40]:.2f} (40)")
    print(f"ratio {ratios[20]:.2f}")


def _dense(row_storage, n):
    A = np.zeros((n, n))
    for i in range(n):
        for j in range(max(0, i - KB), min(n, i + KB + 1)):
            A[i, j] = row_storage[i, j - i + KB]
    return A


if __name__ == "__main__":
    with recorded(__file__):
        main()
