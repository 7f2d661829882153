"""The banded linear solve of the Hermite kernel: LU with partial pivoting of the nodal system's
band (half bandwidth ``KB``), compiled by numba so that the time loop never leaves compiled
code. LAPACK's ``dgbsv`` through scipy would leave it once per Newton iteration, and is not as
fast here: ``benchmarks/banded_solve.py`` measures it at 1.3-1.5 times this solve's cost at 20-40
elements, called from the kernel or from Python alike (``docs/benchmarks.md``)."""

from __future__ import annotations

from numba import njit

from fishbeam.mechanics.forward.hermite_model import FAST, KB


@njit(cache=True, fastmath=FAST)
def band_factor(A, perm):
    """LU factors with partial pivoting of a banded matrix, in place (LAPACK ``gbtf2``'s
    algorithm in row storage): row i holds columns i - KB .. i + 2 KB in A[i, :] (3 KB + 1
    entries; the last KB take the fill-in of the row interchanges), ``perm[k]`` the row
    swapped with k. Pivoting matters: the slope unknowns' inertia is small against their
    stiffness, and the geometric terms can make the iteration matrix indefinite."""
    n = A.shape[0]
    W = A.shape[1]
    for k in range(n):
        p = k
        big = abs(A[k, KB])
        for i in range(k + 1, min(n, k + KB + 1)):
            v = abs(A[i, k - i + KB])
            if v > big:
                big, p = v, i
        perm[k] = p
        if p != k:  # swap rows k and p over the columns k .. k + 2 KB
            for j in range(k, min(n, k + 2 * KB + 1)):
                cp, ck = j - p + KB, j - k + KB
                tmp = A[p, cp] if cp < W else 0.0
                if cp < W:
                    A[p, cp] = A[k, ck]
                A[k, ck] = tmp
        piv = A[k, KB]
        for i in range(k + 1, min(n, k + KB + 1)):
            lik = A[i, k - i + KB] / piv
            A[i, k - i + KB] = lik
            if lik != 0.0:
                for j in range(k + 1, min(n, k + 2 * KB + 1)):
                    A[i, j - i + KB] -= lik * A[k, j - k + KB]


@njit(cache=True, fastmath=FAST)
def band_back(A, perm, b, x):
    """Solve with the factors of :func:`band_factor`: x = A^-1 b (b is overwritten)."""
    n = b.size
    for k in range(n):
        p = perm[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
        for i in range(k + 1, min(n, k + KB + 1)):
            b[i] -= A[i, k - i + KB] * b[k]
    for k in range(n - 1, -1, -1):
        acc = b[k]
        for j in range(k + 1, min(n, k + 2 * KB + 1)):
            acc -= A[k, j - k + KB] * x[j]
        x[k] = acc / A[k, KB]
