"""Integrals along the body from the free end, on Gauss-Lobatto nodes between given stations.

The balances of :func:`.hermite.balance_internal_forces` integrate smooth fields (the element
polynomials and the load and section profiles) from s = l towards the head, twice in a row (the
force, then the moment of the shear force). On ``n`` Lobatto nodes per interval between the
stations the integral from every node to the interval's end is that of the degree ``n - 1``
interpolant, exact for polynomials of that degree (on a smooth integrand with 6 nodes the
error falls at order 7 with the interval, tested), where the trapezoid rule needs a grid many
times finer for the same accuracy.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import legendre


@functools.lru_cache(maxsize=8)
def _reference(n: int):
    """Lobatto nodes on [-1, 1] and the matrix W with ``W @ g`` = int_{x_j}^{1} of the
    interpolant of ``g`` at every node x_j."""
    if n < 2:
        raise ValueError(f"a Lobatto rule needs at least 2 nodes, not {n}")
    inner = legendre.Legendre.basis(n - 1).deriv().roots() if n > 2 else np.empty(0)
    x = np.concatenate([[-1.0], np.sort(inner.real), [1.0]])
    V = legendre.legvander(x, n - 1)  # V[j, m] = P_m(x_j)
    anti = np.stack([legendre.legval(x, legendre.legint(np.eye(n)[m])) for m in range(n)], axis=1)
    # the interpolant of g is sum_m c_m P_m with c = V^-1 g; integrate each P_m from x_j to 1
    # (the last row, from 1 to 1, is exactly zero)
    return x, (anti[-1] - anti) @ np.linalg.inv(V)


@dataclass(frozen=True)
class TailIntegral:
    """Integrals from the free end on Lobatto nodes between ``stations`` (increasing, [m]).

    ``points`` are the nodes (each station among them, at ``at_stations``); ``__call__`` takes
    values at the points (last axis) and returns int_s^{s_end} at every point, with
    ``s_end = stations[-1]``.
    """

    stations: np.ndarray
    n_nodes: int = 6

    def __post_init__(self):
        s = np.asarray(self.stations, float)
        if s.ndim != 1 or s.size < 2 or np.any(np.diff(s) <= 0):
            raise ValueError("stations must be at least two increasing positions")
        object.__setattr__(self, "stations", s)

    @functools.cached_property
    def _layout(self):
        x, W = _reference(self.n_nodes)
        n, m = self.n_nodes, self.stations.size - 1
        half = 0.5 * np.diff(self.stations)
        points = np.append((self.stations[:-1, None] + half[:, None] * (x[None, :-1] + 1.0)).ravel(), self.stations[-1])
        # interval i holds points i (n - 1) ... i (n - 1) + n - 1 (its ends shared with its neighbours)
        block = np.arange(m)[:, None] * (n - 1) + np.arange(n)[None, :]
        return points, block, half, W

    @property
    def points(self) -> np.ndarray:
        return self._layout[0]

    @property
    def at_stations(self) -> np.ndarray:
        return np.arange(self.stations.size) * (self.n_nodes - 1)

    def __call__(self, values):
        points, block, half, W = self._layout
        g = np.asarray(values, float)
        if g.shape[-1] != points.size:
            raise ValueError(f"values have {g.shape[-1]} points along s, the rule {points.size}")
        local = (g[..., block] @ W.T) * half[:, None]  # (..., interval, node): to the interval's end
        beyond = np.zeros(local.shape[:-1])  # the intervals after each one, whole
        beyond[..., :-1] = np.cumsum(local[..., :0:-1, 0], axis=-1)[..., ::-1]
        out = np.empty(g.shape)
        out[..., :-1] = (local[..., :-1] + beyond[..., None]).reshape(*g.shape[:-1], -1)
        out[..., -1] = 0.0
        return out
