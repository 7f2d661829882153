"""Flow fields with exact fluid forces, as functions of position (any consistent units).

Each returns pressure ``p`` (N,) and velocity ``u`` (N, 3) at points (N, 3).
"""

from __future__ import annotations

import numpy as np


def uniform(points, p0=1.0):
    """Uniform pressure, fluid at rest: zero net force on any closed surface."""
    n = len(points)
    return np.full(n, p0), np.zeros((n, 3))


def hydrostatic(points, rho=1000.0, g=9.81, p0=0.0):
    """Hydrostatic pressure ``p = p0 - rho g z``: force ``rho g V`` upward (buoyancy)."""
    return p0 - rho * g * points[:, 2], np.zeros((len(points), 3))


def stokes_sphere(points, centre, radius, velocity, mu):
    """Stokes flow around a sphere translating at ``velocity`` through fluid at rest.

    The fluid force on the sphere (and on any closed surface around it in the fluid) is
    ``-6 pi mu a U``; on the sphere itself one third of it is pressure, two thirds friction.
    """
    x = np.asarray(points, float) - centre
    U = np.asarray(velocity, float)
    a = radius
    r = np.maximum(np.linalg.norm(x, axis=1), 1e-6 * a)  # the centre node is inside the body anyway
    Ux = x @ U
    u = 0.75 * a * (U[None] / r[:, None] + Ux[:, None] * x / r[:, None] ** 3) + 0.25 * a**3 * (
        U[None] / r[:, None] ** 3 - 3 * Ux[:, None] * x / r[:, None] ** 5
    )
    p = 1.5 * mu * a * Ux / r**3
    return p, u


def regularized_stokeslets(points, centres, strengths, eps, mu):
    """Regularised Stokeslets (Cortez, Fauci & Medovikov 2005, blob 15 eps^4 / 8 pi (r^2+eps^2)^(7/2)).

    Point forces ``strengths`` (K, 3) applied to the fluid at ``centres`` (K, 3). For a closed
    surface enclosing all blobs, the fluid force on the enclosed body is ``-sum(strengths)``
    up to the blob force outside the surface (tiny for eps << distance). With ``x_k = x - c_k``,
    ``d^2 = |x_k|^2 + eps^2``::

        u = sum_k [(|x_k|^2 + 2 eps^2) f_k + (x_k . f_k) x_k] / (8 pi mu d^3),
        p = sum_k (x_k . f_k) (2 |x_k|^2 + 5 eps^2) / (8 pi d^5),

    summed point by point in a compiled loop (every point meets every blob: the bundled larva's
    dumps are 174 such sums).
    """
    pts = np.ascontiguousarray(points, float)
    c = np.asarray(centres, float)
    f = np.asarray(strengths, float)
    # blobs as coordinate rows (3, K): the inner loop over blobs reads contiguous memory
    cT, fT = (np.ascontiguousarray(a.reshape(-1, 3).T) for a in (c, f))
    from fishbeam.validation.reference._kernels import stokeslet_sums  # numba: loaded on first use

    p, u = stokeslet_sums(pts.reshape(-1, 3), cT, fT, float(eps) ** 2)
    return p / (8 * np.pi), u / (8 * np.pi * mu)
