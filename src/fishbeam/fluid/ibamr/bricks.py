"""One AMR level's data in bricks: cubes of ``BRICK ** d`` grid points, allocated only where some
sampling stencil reaches and some patch holds data (see :mod:`fishbeam.fluid.ibamr.sampler`,
which uses them). The patches a brick needs are found from the patch boxes alone, so neither
memory nor time grows with points x patches."""

from __future__ import annotations

import itertools

import numpy as np

SHIFT = 4
BRICK = 1 << SHIFT  # grid points along each axis of a brick (>= the 6-point window of a gradient stencil)
DENSE_TABLE = 1 << 24  # bricks a level may span for a dense lookup table (else sorted searches)
RESERVE = 64 << 20  # bytes of bricks' data set aside at the first allocation (address space only)


class Level:
    """The patch boxes of one level as arrays (inclusive indices of that level)."""

    def __init__(self, patches, extra):
        self.patches = patches
        self.lo = np.array([p.lower for p in patches], int)  # cell boxes
        self.hi = np.array([p.upper for p in patches], int)
        self.data_hi = self.hi + extra  # node-centred data reach one point further


class Bricks:
    """One level's data at the grid points some stencil has reached, in bricks.

    Bricks are added as sample calls need them (:meth:`ensure`) and kept for the sampler's life,
    so sampling the same region again (the enclosed volume block after block) copies nothing
    twice. ``interpolate`` gives multilinear values and whether the level can give them (the
    point's cell in one of its patches, every corner holding data), ``gradient`` differences at
    grid points.
    """

    def __init__(self, sampler, level: Level):
        self.sampler, self.level = sampler, level
        self.dim, self.depth = level.lo.shape[1], sampler.var.depth
        B = BRICK
        self.origin = level.lo.min(axis=0) // B
        self.extent = level.data_hi.max(axis=0) // B - self.origin + 1  # bricks the level's boxes span
        # a brick's slot (0: the all-NaN brick) and whether it was looked at already (allocated or
        # empty): a dense table where the level spans few enough bricks (64 MB at the most), else
        # sorted linear ids searched
        self.span = int(np.prod(self.extent.astype(float)))  # bricks in the level's span (float: no overflow)
        dense = self.span <= DENSE_TABLE
        self.table = np.zeros(self.span, np.int32) if dense else None
        self.seen = np.zeros(self.span, bool) if dense else None
        self.ids = np.empty(0, np.int64)  # sparse: sorted ids of the allocated bricks ...
        self.slots = np.empty(0, np.int64)  # ... and their slots
        self.checked = np.empty(0, np.int64)  # sparse: sorted ids looked at
        # slots 0 .. n of room for more (slot 0: the all-NaN brick); grown by doubling (see _reserve)
        self._data = np.full((1,) + (B,) * self.dim + (self.depth,), np.nan)
        self._cells = np.zeros((1,) + (B,) * self.dim, bool)
        self.n = 0

    @property
    def data(self):
        """The bricks' data (n + 1, B, ..., depth), slot 0 the all-NaN brick."""
        return self._data[: self.n + 1]

    @property
    def cells(self):
        """Whether each grid point's cell lies in a patch (n + 1, B, ...)."""
        return self._cells[: self.n + 1]

    def _reserve(self, slots):
        """Room for ``slots`` bricks (doubling, so that adding bricks call after call copies the
        data a bounded number of times). The room past the allocated bricks is left as the system
        gives it (no pages touched, so none resident until used): :meth:`_allocate` clears each
        brick it takes to NaN and outside every patch."""
        have = self._data.shape[0]
        if slots <= have:
            return
        size = max(slots, 2 * have)
        if have == 1:  # the first time, room for RESERVE bytes of bricks (the level's span at the
            # most): pages are only resident once bricks are written, and an h1 dump needs no
            # second growth (growing from one brick and filling the room, with the values' copy
            # now saved, cost about 10 ms of an h1 dump's 0.6 s at three offsets)
            size = max(size, min(self.span + 1, RESERVE // self._data[0].nbytes))
        used = self.n + 1  # the all-NaN brick and the allocated ones
        data = np.empty((size,) + self._data.shape[1:])
        cells = np.zeros((size,) + self._cells.shape[1:], bool)
        data[:used], cells[:used] = self._data[:used], self._cells[:used]
        self._data, self._cells = data, cells

    def _lin(self, b):
        """Linear ids of brick coordinates ``b`` (..., d), relative to the level's first brick."""
        lin = b[..., 0].astype(np.int64)
        for a in range(1, self.dim):
            lin *= int(self.extent[a])
            lin += b[..., a]
        return lin

    def _inside(self, b):
        """Whether brick coordinates ``b`` (..., d) lie in the level's span (None: all of them)."""
        flat = b.reshape(-1, self.dim)
        if all(flat[:, a].min(initial=0) >= 0 and flat[:, a].max(initial=0) < self.extent[a] for a in range(self.dim)):
            return None
        return _all_axes((b >= 0) & (b < self.extent))

    def ensure(self, blocks, grid, reach, bounds=None):
        """Allocate and fill the bricks that the stencil windows ``lower - reach .. lower + 1 +
        reach`` of the points of every block of ``blocks`` (n, d) reach, ``lower`` each point's
        lower grid point on ``grid`` = (``xlo``, ``dx``, ``offset``) (a window spans at most two
        bricks per axis, so the bricks of its 2^d extreme corners are all of them).

        ``bounds`` = (``lo``, ``hi``) (b, d): boxes that hold every point (optional). The bricks
        are then those the boxes' windows reach, found from the boxes instead of point by point
        (the enclosed volume's cells: a few bricks more than its points reach, filled as any
        other, so no point's answer changes). A level indexed by sorted ids (too wide for the
        dense table) still searches point by point."""
        if bounds is not None and self.seen is not None:  # the dense table
            ids = self._box_bricks(bounds, grid, reach)
            new = np.unique(ids[~self.seen[ids]])
            self.seen[new] = True
            if new.size:
                self._allocate(new)
            return
        if self.seen is not None:  # the dense table: one compiled pass over the windows
            from fishbeam.fluid.ibamr import _brick_kernels

            span = (self.origin.astype(np.int64), self.extent.astype(np.int64), SHIFT)
            found = [_brick_kernels.fresh_bricks(pts, grid, reach, span, self.seen) for pts in blocks]
            new = np.unique(np.concatenate(found)) if found else np.empty(0, np.int64)
        else:
            lowers = [grid_coords(pts, grid, True)[0] for pts in blocks]
            new = self._fresh([(lo - reach, lo + 1 + reach) for lo in lowers])
        if new.size:
            self._allocate(new)

    def _box_bricks(self, bounds, grid, reach):
        """Linear ids of the bricks of the level's span that the windows of boxes ``bounds``
        reach (a coordinate's lower grid point, :func:`grid_coords` as the points' own, does not
        decrease with it: a box's windows hold those of every point inside it)."""
        lo, hi = (grid_coords(np.ascontiguousarray(x, float), grid, True)[0] for x in bounds)
        b_lo = ((lo - reach) >> SHIFT) - self.origin
        b_hi = ((hi + 1 + reach) >> SHIFT) - self.origin
        keep = _all_axes((b_hi >= 0) & (b_lo < self.extent))  # boxes that touch the level
        b_lo = np.clip(b_lo[keep], 0, self.extent - 1)
        b_hi = np.clip(b_hi[keep], 0, self.extent - 1)
        if b_lo.size == 0:
            return np.empty(0, np.int64)
        steps = np.stack(np.meshgrid(*(np.arange(n) for n in (b_hi - b_lo).max(axis=0) + 1), indexing="ij"), -1)
        candidates = b_lo[:, None, :] + steps.reshape(-1, self.dim)[None]  # every box's bricks, and a few more
        return self._lin(candidates[_all_axes(candidates <= b_hi[:, None, :])])

    def _fresh(self, windows):
        """Linear ids of the bricks the windows ``[(lo, hi), ...]`` reach that were not looked at
        yet, marked as looked at (numpy, on the sorted ids: the path of a level too wide for a
        dense table)."""
        found = []
        for lo, hi in windows:
            b_lo = (lo >> SHIFT) - self.origin
            b_hi = (hi >> SHIFT) - self.origin
            if self._inside(b_lo) is not None or self._inside(b_hi) is not None:
                keep = _all_axes((b_hi >= 0) & (b_lo < self.extent))  # windows that touch the level
                b_lo = np.clip(b_lo[keep], 0, self.extent - 1)
                b_hi = np.clip(b_hi[keep], 0, self.extent - 1)
            lin = self._lin(b_lo)
            cross = np.flatnonzero(_any_axes(b_hi != b_lo))
            if lin.size:  # neighbouring points share bricks: runs first, then the sort
                found.append(np.unique(lin[np.r_[True, lin[1:] != lin[:-1]]]))
            for pick in itertools.product((0, 1), repeat=self.dim):  # every corner brick of a window
                if any(pick) and cross.size:  # that spans two bricks along some axis
                    found.append(np.unique(self._lin(np.where(np.array(pick, bool), b_hi[cross], b_lo[cross]))))
        if not found:
            return np.empty(0, np.int64)
        new = np.setdiff1d(np.unique(np.concatenate(found)), self.checked, assume_unique=True)
        self.checked = np.union1d(self.checked, new)
        return new

    def _allocate(self, new):
        """Allocate the bricks of linear ids ``new`` that some patch overlaps and copy the patches'
        data into them."""
        B, dim, level = BRICK, self.dim, self.level
        coords = np.stack(np.unravel_index(new, tuple(self.extent)), axis=1)
        glo, ghi = coords.min(axis=0), coords.max(axis=0)
        shape = ghi - glo + 1
        need = np.zeros(tuple(shape), bool)
        need[tuple((coords - glo).T)] = True
        # patches that overlap a needed brick: one box count per patch on the summed-area table
        plo = np.maximum(level.lo // B - self.origin - glo, 0)
        phi = np.minimum(level.data_hi // B - self.origin - glo, shape - 1)
        overlaps = np.all(plo <= phi, axis=1)
        sat = np.pad(need.astype(np.int64), [(1, 0)] * dim)
        for a in range(dim):
            sat = np.cumsum(sat, axis=a)
        count = np.zeros(len(level.patches), np.int64)
        for pick in itertools.product((0, 1), repeat=dim):
            idx = np.where(np.array(pick, bool), phi + 1, plo)  # corners of the box in sat coordinates
            count += (-1) ** (dim - sum(pick)) * sat[tuple(np.clip(idx, 0, np.array(sat.shape) - 1).T)]
        used = np.flatnonzero(overlaps & (count > 0))
        cover = np.zeros_like(need)
        for i in used:
            cover[tuple(slice(a, b + 1) for a, b in zip(plo[i], phi[i]))] = True
        alloc = need & cover
        n_new = int(alloc.sum())
        if n_new == 0:
            return
        slot = np.zeros(tuple(shape), np.int64)
        slot[alloc] = self.n + 1 + np.arange(n_new)
        self._reserve(self.n + 1 + n_new)
        data, cells = self._data, self._cells
        taken = slice(self.n + 1, self.n + 1 + n_new)
        data[taken], cells[taken] = np.nan, False  # where no patch reaches, the new bricks hold no data
        for i in used:
            lo, dhi, chi = level.lo[i], level.data_hi[i], level.hi[i]
            window = tuple(slice(a, b + 1) for a, b in zip(plo[i], phi[i]))
            rel = np.argwhere(alloc[window]) + plo[i]  # the patch's new bricks
            k = slot[tuple(rel.T)]
            b0 = (rel + glo + self.origin) * B  # their first grid points
            if dim == 3:  # from the stored values, converted as they are copied
                from fishbeam.fluid.ibamr import _brick_kernels

                comps = self.sampler._read_stored(level.patches[i])
                targets = np.ascontiguousarray(np.column_stack([k, b0]), np.int64)
                box = np.stack([lo, dhi, chi]).astype(np.int64)
                _brick_kernels.copy_patch(comps, (dhi - lo + 1).astype(np.int64), box, targets, data, cells)
                continue
            arr = self.sampler._read(level.patches[i])
            for kk, start in zip(k, b0):
                s0, s1 = np.maximum(start, lo), np.minimum(start + B - 1, dhi)
                if np.any(s1 < s0):
                    continue
                data[(kk,) + tuple(slice(a - o, b - o + 1) for a, b, o in zip(s0, s1, start))] = arr[
                    tuple(slice(a - p, b - p + 1) for a, b, p in zip(s0, s1, lo))
                ]
                c1 = np.minimum(start + B - 1, chi)
                if np.all(c1 >= s0):
                    cells[(kk,) + tuple(slice(a - o, b - o + 1) for a, b, o in zip(s0, c1, start))] = True
        ids = self._lin(np.argwhere(alloc) + glo)  # row-major, as slot numbers were given
        if self.table is not None:
            self.table[ids] = self.n + 1 + np.arange(n_new)
        else:
            all_ids = np.concatenate([self.ids, ids])
            order = np.argsort(all_ids)
            self.ids = all_ids[order]
            self.slots = np.concatenate([self.slots, self.n + 1 + np.arange(n_new)])[order]
        self.n += n_new

    def _flat(self, idx):
        """Row of ``idx`` (..., d) in ``rows`` (the all-NaN brick's rows where no brick holds it)."""
        B = BRICK
        b = (idx >> SHIFT) - self.origin  # floor division by the brick size, negative indices included
        inside = self._inside(b)
        if inside is not None:
            b = np.where(inside[..., None], b, 0)
        lin = self._lin(b)
        if self.table is not None:
            flat = self.table[lin].astype(np.int64)
        else:
            pos = np.minimum(np.searchsorted(self.ids, lin), max(self.ids.size - 1, 0))
            flat = np.where(self.ids[pos] == lin, self.slots[pos], 0) if self.ids.size else 0 * lin
        if inside is not None:
            flat[~inside] = 0
        for a in range(self.dim):
            flat *= B
            flat += idx[..., a] & (B - 1)
        return flat

    @property
    def rows(self):
        return self.data.reshape(-1, self.depth)

    def _lookup_table(self):
        """The bricks' lookup for the compiled kernels (see :func:`fishbeam.fluid.ibamr._kernels.interpolate`)."""
        dense = self.table is not None
        return (
            self.origin.astype(np.int64),
            self.extent.astype(np.int64),
            self.table if dense else np.empty(0, np.int32),
            self.ids,
            self.slots,
            SHIFT,
        )

    def interpolate(self, points, grid, node_cells, out=None):
        """Values (n, depth) at ``points`` (n, d) on ``grid`` = (``xlo``, ``dx``, ``offset``), and
        whether each is usable: its cell lies in one of the level's patches and all 2^d corners
        hold data (:func:`fishbeam.fluid.ibamr._kernels.interpolate`). ``out``: an (n, depth)
        float64 array to write the values into (every row written, usable or not)."""
        from fishbeam.fluid.ibamr import _kernels  # numba: loaded with the first sample, not with the module

        data = (self.rows, self.cells.reshape(-1))
        if self.dim == 3:
            out = np.empty((points.shape[0], self.depth)) if out is None else out
            return out, _kernels.interpolate(points, grid, self._lookup_table(), data, node_cells, out)
        lower, frac, cell = grid_coords(points, grid, node_cells)
        values, ok = _kernels.interpolate_nd(lower, frac, cell, self._lookup_table(), data, node_cells)
        if out is None:
            return values, ok
        out[...] = values
        return out, ok

    def interpolated_gradient(self, points, grid):
        """Multilinear interpolation (n, depth, d) of the grid gradients (:func:`one_sided_gradient`)
        at the 2^d corners of the interpolation cell of each of ``points`` (n, d) on ``grid``; in
        3-D one compiled loop (:func:`fishbeam.fluid.ibamr._kernels.interpolate_gradient`), else
        from :meth:`gradient`."""
        if self.dim != 3:
            lower, frac, _ = grid_coords(points, grid, True)
            corners = np.array(list(itertools.product((0, 1), repeat=self.dim)))
            nodes = lower[:, None, :] + corners[None]
            return np.einsum("nc,ncvd->nvd", corner_weights(frac), self.gradient(nodes, grid[1]))
        from fishbeam.fluid.ibamr import _kernels

        return _kernels.interpolate_gradient(points, grid, self._lookup_table(), self.rows)

    def gradient(self, idx, dx):
        """Differences (..., depth, dim) at grid points ``idx`` (..., d) that hold data, from their
        neighbours (:func:`one_sided_gradient`); a neighbour in the same brick is one stride away."""
        B = BRICK
        shape = idx.shape[:-1]
        flat, first, back = np.unique(self._flat(idx).ravel(), return_index=True, return_inverse=True)
        idx = idx.reshape(-1, self.dim)[first]  # each grid point once (neighbouring stencils share them)
        rows = self.rows
        v = rows[flat]
        loc = idx & (B - 1)
        out = np.empty(idx.shape[:-1] + (self.depth, self.dim))
        for a in range(self.dim):
            stride = B ** (self.dim - 1 - a)
            near = {}
            for step in (1, -1, 2, -2):
                f = flat + step * stride
                away = (loc[..., a] + step < 0) | (loc[..., a] + step >= B)
                if away.any():
                    shifted = idx[away].copy()
                    shifted[:, a] += step
                    f[away] = self._flat(shifted)
                near[step] = rows[f]
            out[..., a] = one_sided_gradient(v, near[1], near[-1], near[2], near[-2], dx[a])
        return out[back].reshape(shape + out.shape[1:])


def _all_axes(mask):
    """``mask.all(axis=-1)`` for a short last axis, column by column (numpy's reduction over a
    short inner axis is several times slower than a few elementwise passes)."""
    out = mask[..., 0].copy()
    for k in range(1, mask.shape[-1]):
        out &= mask[..., k]
    return out


def _any_axes(mask):
    """``mask.any(axis=-1)`` for a short last axis, column by column."""
    out = mask[..., 0].copy()
    for k in range(1, mask.shape[-1]):
        out |= mask[..., k]
    return out


def corner_weights(frac):
    """Multilinear weights (n, 2^d) of the corners of each point's cell, in the order of
    ``itertools.product((0, 1), repeat=d)`` (the first axis slowest), from the fractional
    positions ``frac`` (n, d): the product of ``1 - f`` or ``f`` over the axes, first axis first."""
    cols = [1 - frac[:, 0], frac[:, 0]]
    for a in range(1, frac.shape[1]):
        lo, hi = 1 - frac[:, a], frac[:, a]
        cols = [c * f for c in cols for f in (lo, hi)]
    return np.stack(cols, axis=1)


def grid_coords(points, grid, node_cells):
    """``(lower, frac, cell)`` of ``points`` (n, d) on ``grid`` = (``xlo``, ``dx``, ``offset``):
    :func:`fishbeam.fluid.ibamr._kernels.grid_coords`."""
    from fishbeam.fluid.ibamr import _kernels

    xlo, dx, offset = grid
    return _kernels.grid_coords(points, xlo, dx, offset, node_cells)


def one_sided_gradient(v, vp, vm, vp2, vm2, h):
    """Second-order differences from a point's values and its neighbours along one axis.

    Central where both neighbours exist, second-order one-sided where the level's data end, first
    order where only one neighbour exists; NaN where none does (the rule of
    :meth:`WholeFieldSampler.grid_gradient`)."""
    g = (vp - vm) / (2 * h)
    for alt in ((-3 * v + 4 * vp - vp2) / (2 * h), (3 * v - 4 * vm + vm2) / (2 * h), (vp - v) / h, (v - vm) / h):
        g = np.where(np.isfinite(g), g, alt)
    return g
