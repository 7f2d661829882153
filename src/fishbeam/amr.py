"""Sampling a patch-based AMR hierarchy at arbitrary points.

For each point the finest level is used whose data cover the point's interpolation cell (the
2^d grid values around it: nodes for node-centred data, cell centres for cell-centred data).
On that level the values around the point are gathered from every patch that holds them, so
interpolation and differences are correct across patch boundaries; only the patches some
point's stencil touches are read. Values are multilinear (trilinear in 3-D) interpolations;
gradients are second-order finite differences at the surrounding grid points (central, or
second-order one-sided where the level's data end), interpolated in the same way.

A point that no level covers is an error naming the point.
"""

from __future__ import annotations

import itertools

import numpy as np

from .ibamr import VisItDump
from .io import InputError


class Sampler:
    """Samples one variable of a :class:`VisItDump` (coordinates in the dump's units)."""

    def __init__(self, dump: VisItDump, variable: str, read_all: bool = False):
        """``read_all`` is the whole-field algorithm, the baseline of benchmarks/fluid_forces.py:
        load every patch and form gradient fields on all loaded data, then interpolate (same
        results; the default reads only the patches the points need and differentiates only
        around them)."""
        self.read_all = read_all
        self.dump = dump
        self.var = dump.variable(variable)
        self.offset = 0.5 if self.var.cell_centred else 0.0
        self.extra = 0 if self.var.cell_centred else 1
        self._cache = {}

    def _read(self, patch):
        if patch.index not in self._cache:
            self._cache[patch.index] = self.dump.read(patch, self.var.name)
        return self._cache[patch.index]

    def _level_array(self, level, patches):
        """Dense array (with a NaN border of 3) over the union of the patches' data boxes.

        The border keeps every stencil index (corner -2 ... corner + 3) inside the array, so no
        negative index can wrap around."""
        lows = np.array([p.lower for p in patches])
        highs = np.array([np.array(p.upper) + self.extra for p in patches])
        lo, hi = lows.min(axis=0) - 3, highs.max(axis=0) + 3
        arr = np.full(tuple(hi - lo + 1) + (self.var.depth,), np.nan)
        for p in patches:
            data = self._read(p)
            start = np.array(p.lower) - lo
            sl = tuple(slice(a, a + n) for a, n in zip(start, data.shape[:-1]))
            arr[sl] = data
        return arr, lo

    def sample(self, points, gradient=False):
        """Values (P, depth) and, with ``gradient``, gradients (P, depth, dim) at ``points`` (P, dim).

        Also returns the level each point was sampled on (P,).
        """
        pts = np.atleast_2d(np.asarray(points, float))
        dim = self.dump.dim
        if pts.shape[1] != dim:
            raise ValueError(f"points have {pts.shape[1]} coordinates, the dump is {dim}-D")
        P = pts.shape[0]
        depth = self.var.depth
        values = np.full((P, depth), np.nan)
        grads = np.full((P, depth, dim), np.nan) if gradient else None
        level_of = np.full(P, -1)
        todo = np.arange(P)
        if self.read_all:  # whole-field loading: every patch of every level, up front
            for p in self.dump.patches:
                self._read(p)
        corners = np.array(list(itertools.product((0, 1), repeat=dim)))  # (2^d, d)
        for L in range(self.dump.n_levels - 1, -1, -1):
            if todo.size == 0:
                break
            patches = self.dump.patches_at(L)
            if not patches:
                continue
            dx = self.dump.dx[L]
            x = pts[todo]
            xi = (x - self.dump.xlo) / dx - self.offset
            i0 = np.floor(xi).astype(int)
            frac = xi - i0
            # candidate: inside some patch's cell box on this level
            plo = np.array([p.lower for p in patches])
            phi = np.array([p.upper for p in patches]) + 1
            cell = np.floor((x - self.dump.xlo) / dx).astype(int)
            inside = np.all((cell[:, None, :] >= plo[None]) & (cell[:, None, :] < phi[None]), axis=2)
            cand = inside.any(axis=1)
            if not cand.any() and not self.read_all:
                continue
            reach = 1 if gradient else 0
            wlo, whi = i0[cand] - reach, i0[cand] + 1 + reach
            dlo = plo
            dhi = np.array([p.upper for p in patches]) + self.extra
            hit = np.all((wlo[:, None, :] <= dhi[None]) & (whi[:, None, :] >= dlo[None]), axis=2).any(axis=0)
            needed = patches if self.read_all else [p for p, h in zip(patches, hit) if h]
            arr, alo = self._level_array(L, needed)
            ci = np.flatnonzero(cand)
            loc = i0[ci] - alo  # index of the lower interpolation corner in arr
            shape = np.array(arr.shape[:-1])
            ok = np.all((loc >= 2) & (loc + 3 < shape), axis=1)
            corner_idx = loc[:, None, :] + corners[None]  # (n, 2^d, d)
            cv = np.full(corner_idx.shape[:2] + (depth,), np.nan)
            cv[ok] = arr[tuple(corner_idx[ok][..., d] for d in range(dim))]
            ok &= np.all(np.isfinite(cv), axis=(1, 2))
            if not ok.any():
                continue
            w = np.prod(
                np.where(corners[None] == 1, frac[ci][:, None, :], 1 - frac[ci][:, None, :]), axis=2
            )  # (n, 2^d)
            sel = ci[ok]
            values[todo[sel]] = np.einsum("nc,ncv->nv", w[ok], cv[ok])
            if gradient:
                # differences only over the box the stencils span (+2 for one-sided differences);
                # every corner lies >= 2 inside it, so its values equal those of the whole array
                ci_ok = corner_idx[ok]
                blo = ci_ok.min(axis=(0, 1)) - 2
                bhi = ci_ok.max(axis=(0, 1)) + 3
                if self.read_all:  # the whole-field algorithm: gradient fields on all loaded data
                    blo, bhi = np.zeros(dim, int), np.array(arr.shape[:-1])
                garr = self.grid_gradient(arr[tuple(slice(a, b) for a, b in zip(blo, bhi))], dx)
                cg = garr[tuple(ci_ok[..., d] - blo[d] for d in range(dim))]  # (n, 2^d, depth, dim)
                grads[todo[sel]] = np.einsum("nc,ncvd->nvd", w[ok], cg)
            level_of[todo[sel]] = L
            todo = np.delete(todo, sel)
        if todo.size:
            p = pts[todo[0]]
            raise InputError(
                f"{self.dump.path}: {todo.size} sample point(s) lie outside every patch of the hierarchy "
                f"(variable '{self.var.name}'); the first is at {np.array2string(p, precision=6)} "
                f"(dump units); the domain starts at {self.dump.xlo.tolist()}"
            )
        return values, grads, level_of

    @staticmethod
    def grid_gradient(arr, dx):
        """Second-order differences of a NaN-bordered level array (..., depth) -> (..., depth, dim).

        Central where both neighbours exist, second-order one-sided where the level's data end,
        first order where only one neighbour exists; NaN where none does.
        """
        dim = arr.ndim - 1
        out = np.full(arr.shape + (dim,), np.nan)
        for a in range(dim):

            def sh(k):  # arr shifted by k along axis a, NaN outside
                res = np.full_like(arr, np.nan)
                src = [slice(None)] * arr.ndim
                dst = [slice(None)] * arr.ndim
                if k > 0:
                    src[a], dst[a] = slice(k, None), slice(None, -k)
                else:
                    src[a], dst[a] = slice(None, k), slice(-k, None)
                res[tuple(dst)] = arr[tuple(src)]
                return res

            vp, vm, vp2, vm2 = sh(1), sh(-1), sh(2), sh(-2)
            g = (vp - vm) / (2 * dx[a])
            for alt in (
                (-3 * arr + 4 * vp - vp2) / (2 * dx[a]),
                (3 * arr - 4 * vm + vm2) / (2 * dx[a]),
                (vp - arr) / dx[a],
                (arr - vm) / dx[a],
            ):
                g = np.where(np.isfinite(g), g, alt)
            out[..., a] = g
        return out
