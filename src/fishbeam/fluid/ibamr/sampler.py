"""Sampling a patch-based AMR hierarchy at arbitrary points.

For each point the finest level is used whose patches cover the point's cell and hold the 2^d
grid values around it (nodes for node-centred data, cell centres for cell-centred data), so
interpolation and differences are correct across patch boundaries. Values are multilinear
(trilinear in 3-D) interpolations; gradients are second-order finite differences at the
surrounding grid points (central, or second-order one-sided where the level's data end),
interpolated in the same way.

A point that no level covers is an error naming the point.

How it scales (production dumps hold thousands of patches, the enclosed-volume quadrature
millions of points): on each level the stencils' grid points are looked up in *bricks*, cubes of
``BRICK ** d`` grid points, allocated only where some stencil reaches and some patch holds data.
The patches a brick needs are found from the patch boxes alone (a summed-area table of the
needed bricks, one box query per patch), so neither memory nor time ever grows with points x
patches; each needed patch is read once per dump (the sampler caches it) and copied into the
bricks it overlaps; points are processed in blocks of ``BLOCK``, each point's interpolation in
one compiled loop (:mod:`fishbeam.fluid.ibamr._kernels`). Gradients are differenced at the stencils' own grid
points only, never over a whole level.

:class:`WholeFieldSampler` is the method's own algorithm (read every patch, form the gradient
fields on whole levels, then interpolate): the baseline of the benchmarks and an independent
check of :class:`Sampler` in the tests.
"""

from __future__ import annotations

import itertools

import numpy as np

from fishbeam.fluid.ibamr.bricks import Bricks, Level, corner_weights, one_sided_gradient
from fishbeam.fluid.ibamr.reader import VisItDump
from fishbeam.io import InputError

BLOCK = 1 << 17  # points processed at once


def _blend(frac, corner_values):
    """:func:`fishbeam.fluid.ibamr._kernels.blend` (numba loaded on first use)."""
    from fishbeam.fluid.ibamr import _kernels

    return _kernels.blend(frac, corner_values)


class Sampler:
    """Samples one variable of a :class:`VisItDump` (coordinates in the dump's units).

    Each patch is read at most once per sampler (cached), so sampling the same dump at several
    point sets (faces, then the enclosed volume) reads nothing twice.
    """

    def __init__(self, dump: VisItDump, variable: str):
        self.dump = dump
        self.var = dump.variable(variable)
        self.offset = 0.5 if self.var.cell_centred else 0.0
        self.extra = 0 if self.var.cell_centred else 1
        self._cache = {}
        self._levels = {}
        self._bricks = {}

    def _read(self, patch):
        """The patch's data (``data_shape + (depth,)``, float64), read once per sampler."""
        if patch.index not in self._cache:
            self._cache[patch.index] = self.dump.read(patch, self.var.name)
        return self._cache[patch.index]

    def _read_stored(self, patch):
        """The patch's data as stored (:meth:`fishbeam.fluid.ibamr.reader.VisItDump.read_stored`),
        read once per sampler: what the bricks copy from."""
        key = ("stored", patch.index)
        if key not in self._cache:
            self._cache[key] = self.dump.read_stored(patch, self.var.name)
        return self._cache[key]

    def _level(self, L):
        if L not in self._levels:
            patches = self.dump.patches_at(L)
            self._levels[L] = Level(patches, self.extra) if patches else None
        return self._levels[L]

    def sample(self, points, gradient=False, bounds=None):
        """Values (P, depth) and, with ``gradient``, gradients (P, depth, dim) at ``points`` (P, dim).

        Also returns the level each point was sampled on (P,). ``bounds`` = (``lo``, ``hi``)
        (b, dim): boxes that hold every point, if the caller knows them (the enclosed volume's
        cells): the bricks are then found from the boxes, not point by point
        (:meth:`fishbeam.fluid.ibamr.bricks.Bricks.ensure`); the answers are the same.
        """
        pts = np.ascontiguousarray(np.atleast_2d(np.asarray(points, float)))
        dim = self.dump.dim
        if pts.shape[1] != dim:
            raise ValueError(f"points have {pts.shape[1]} coordinates, the dump is {dim}-D")
        P = pts.shape[0]
        depth = self.var.depth
        # every point is either sampled on some level or named in the error below
        values = np.empty((P, depth))
        grads = np.empty((P, depth, dim)) if gradient else None
        level_of = np.full(P, -1)
        todo = np.arange(P)
        reach = 2 if gradient else 0  # a gradient at a corner uses up to 2 neighbours each way
        for L in range(self.dump.n_levels - 1, -1, -1):
            if todo.size == 0:
                break
            level = self._level(L)
            if level is None:
                continue
            # the level's grid: its origin, spacing and the data's offset in grid spacings
            grid = (np.asarray(self.dump.xlo, float), np.asarray(self.dump.dx[L], float), float(self.offset))
            # blocks of the points still to do (slices while that is all of them: no copies)
            whole = todo.size == P
            blocks = [slice(a, min(a + BLOCK, P)) if whole else todo[a : a + BLOCK] for a in range(0, todo.size, BLOCK)]
            block_points = [pts[b] for b in blocks]
            if L not in self._bricks:
                self._bricks[L] = Bricks(self, level)
            bricks = self._bricks[L]
            bricks.ensure(block_points, grid, reach, bounds=bounds if whole else None)  # boxes: all points
            if bricks.n == 0:
                continue
            done = np.zeros(P, bool)
            for b, x in zip(blocks, block_points):
                # a block of all the points is written in place; a row whose point this level
                # cannot give is given by a coarser level later (or named in the error below)
                in_place = isinstance(b, slice)
                v, ok = bricks.interpolate(x, grid, bool(self.extra), out=values[b] if in_place else None)
                if not ok.all():  # NaN wherever a corner has no data
                    if not ok.any():
                        continue
                    b = np.arange(P)[b][ok] if in_place else b[ok]
                    x = x[ok]
                    v = v if in_place else v[ok]
                if not in_place:
                    values[b] = v
                if gradient:
                    grads[b] = bricks.interpolated_gradient(x, grid)
                level_of[b] = L
                done[b] = True
            todo = todo[~done[todo]]
        if todo.size:
            p = pts[todo[0]]
            raise InputError(
                f"{self.dump.path}: {todo.size} sample point(s) lie outside every patch of the hierarchy "
                f"(variable '{self.var.name}'); the first is at {np.array2string(p, precision=6)} "
                f"(dump units); the domain starts at {self.dump.xlo.tolist()}"
            )
        return values, grads, level_of


class WholeFieldSampler(Sampler):
    """The method's own algorithm: read every patch of the dump, assemble each level into one array,
    form the gradient fields on all of it, then interpolate.

    Same answers as :class:`Sampler` (tested) at a cost that grows with the dump, not with the
    points: the baseline of ``benchmarks/fluid_forces.py`` and ``benchmarks/fluid_scale.py``.
    """

    def _level_array(self, patches):
        lows = np.array([p.lower for p in patches])
        highs = np.array([np.array(p.upper) + self.extra for p in patches])
        lo, hi = lows.min(axis=0) - 3, highs.max(axis=0) + 3
        arr = np.full(tuple(hi - lo + 1) + (self.var.depth,), np.nan)
        cells = np.zeros(tuple(hi - lo + 1), bool)
        for p in patches:
            data = self._read(p)
            start = np.array(p.lower) - lo
            arr[tuple(slice(a, a + n) for a, n in zip(start, data.shape[:-1]))] = data
            stop = np.array(p.upper) - lo + 1
            cells[tuple(slice(a, b) for a, b in zip(start, stop))] = True
        return arr, cells, lo

    def sample(self, points, gradient=False, bounds=None):
        """:meth:`Sampler.sample` the method's way (``bounds`` unused: every patch is read)."""
        for p in self.dump.patches:  # whole-field loading: every patch of every level, up front
            self._read(p)
        pts = np.atleast_2d(np.asarray(points, float))
        dim = self.dump.dim
        P, depth = pts.shape[0], self.var.depth
        # every point is either sampled on some level or named in the error below
        values = np.empty((P, depth))
        grads = np.empty((P, depth, dim)) if gradient else None
        level_of = np.full(P, -1)
        todo = np.arange(P)
        corners = np.array(list(itertools.product((0, 1), repeat=dim)))
        for L in range(self.dump.n_levels - 1, -1, -1):
            patches = self.dump.patches_at(L)
            if not patches or todo.size == 0:
                continue
            dx = self.dump.dx[L]
            arr, cells, alo = self._level_array(patches)
            garr = self.grid_gradient(arr, dx) if gradient else None
            x = pts[todo]
            xi = (x - self.dump.xlo) / dx - self.offset
            i0 = np.floor(xi).astype(int)
            frac = xi - i0
            loc = i0 - alo
            cell = np.floor((x - self.dump.xlo) / dx).astype(int) - alo
            shape = np.array(arr.shape[:-1])
            ok = np.all((loc >= 0) & (loc + 1 < shape), axis=1) & np.all((cell >= 0) & (cell < shape), axis=1)
            ok[ok] = cells[tuple(cell[ok].T)]
            idx = loc[:, None, :] + corners[None]
            cv = np.full(idx.shape[:2] + (depth,), np.nan)
            cv[ok] = arr[tuple(idx[ok][..., d] for d in range(dim))]
            ok &= np.all(np.isfinite(cv), axis=(1, 2))
            values[todo[ok]] = _blend(frac[ok], cv[ok])
            if gradient:
                cg = garr[tuple(idx[ok][..., d] for d in range(dim))]
                grads[todo[ok]] = np.einsum("nc,ncvd->nvd", corner_weights(frac[ok]), cg)
            level_of[todo[ok]] = L
            todo = todo[~ok]
        if todo.size:
            raise InputError(f"{self.dump.path}: {todo.size} sample point(s) lie outside every patch of the hierarchy")
        return values, grads, level_of

    @staticmethod
    def grid_gradient(arr, dx):
        """Second-order differences of a NaN-bordered level array (..., depth) -> (..., depth, dim)."""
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

            out[..., a] = one_sided_gradient(arr, sh(1), sh(-1), sh(2), sh(-2), dx[a])
        return out
