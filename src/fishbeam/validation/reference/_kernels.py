"""Compiled inner loop (numba) of the bundled larva's flow: sums of regularised Stokeslets
(:mod:`fishbeam.validation.reference.flows`). Compiled once per machine and cached next to this
file; imported by the function that uses it, so that importing the flows does not load numba."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, fastmath=True)
def stokeslet_sums(pts, c, f, e2):
    """The sums of :func:`fishbeam.validation.reference.flows.regularized_stokeslets` without their constant
    factors, at points ``pts`` (n, 3), blobs ``c`` and strengths ``f`` as coordinate rows (3, K),
    ``e2`` the blob size squared: one square root and one division per pair. ``fastmath``: the
    sums over blobs are vectorised, in another order than written (1.4x faster here; the sums
    differ from the ordered ones by rounding, 1e-15 relative)."""
    n, K = pts.shape[0], c.shape[1]
    p = np.empty(n)
    u = np.empty((n, 3))
    for i in range(n):
        x0, x1, x2 = pts[i, 0], pts[i, 1], pts[i, 2]
        u0 = u1 = u2 = q = 0.0
        for k in range(K):
            d0, d1, d2 = x0 - c[0, k], x1 - c[1, k], x2 - c[2, k]
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            inv_d = 1.0 / np.sqrt(r2 + e2)
            inv_d2 = inv_d * inv_d
            inv_d3 = inv_d2 * inv_d
            g = (d0 * f[0, k] + d1 * f[1, k] + d2 * f[2, k]) * inv_d3
            a = (r2 + 2 * e2) * inv_d3
            u0 += a * f[0, k] + g * d0
            u1 += a * f[1, k] + g * d1
            u2 += a * f[2, k] + g * d2
            q += g * (2 * r2 + 5 * e2) * inv_d2
        p[i] = q
        u[i, 0], u[i, 1], u[i, 2] = u0, u1, u2
    return p, u
