"""Compiled inner loops (numba) of the AMR sampler: multilinear interpolation point by point
(:mod:`fishbeam.fluid.ibamr.sampler`).

The enclosed-volume quadrature samples the velocity at about a million points per dump; in numpy
each point costs a dozen passes over arrays of its 2^d corners (brick lookup, gather, weights,
sum), here one loop does it with the corners in registers. Both samplers combine corner values
with :func:`blend`, in the same order of operations, so :class:`fishbeam.fluid.ibamr.sampler.Sampler` and
:class:`fishbeam.fluid.ibamr.sampler.WholeFieldSampler` agree bit for bit (tested).

Compiled once per machine and cached next to this file (``cache=True``); imported by the
functions that use it, so that a module importing :mod:`fishbeam.fluid.ibamr.sampler` does not load numba.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def blend(frac, corner_values):
    """Multilinear interpolation (n, depth) of corner values (n, 2^d, depth) at ``frac`` (n, d),
    corners in the order of ``itertools.product((0, 1), repeat=d)`` (NaN wherever a corner is NaN)."""
    n, dim = frac.shape
    nc, depth = corner_values.shape[1], corner_values.shape[2]
    out = np.zeros((n, depth))
    for i in range(n):
        for c in range(nc):
            w = 1.0  # the corner's weight: 1 - f or f per axis, first axis first
            for a in range(dim):
                f = frac[i, a]
                w = w * (f if (c >> (dim - 1 - a)) & 1 else 1.0 - f)
            for k in range(depth):
                out[i, k] += w * corner_values[i, c, k]
    return out


@njit(cache=True, inline="always")
def _lookup(g0, g1, g2, bricks):
    """Row of 3-D grid point (g0, g1, g2) in the bricks' data (see :func:`interpolate`)."""
    origin, extent, table, ids, slots, shift = bricks
    top = (1 << shift) - 1
    b0, b1, b2 = (g0 >> shift) - origin[0], (g1 >> shift) - origin[1], (g2 >> shift) - origin[2]
    local = ((((g0 & top) << shift) + (g1 & top)) << shift) + (g2 & top)
    if b0 < 0 or b1 < 0 or b2 < 0 or b0 >= extent[0] or b1 >= extent[1] or b2 >= extent[2]:
        return local
    lin = (b0 * extent[1] + b1) * extent[2] + b2
    slot = 0
    if table.size:
        slot = table[lin]
    else:
        lo, hi = 0, ids.size
        while lo < hi:
            mid = (lo + hi) >> 1
            if ids[mid] < lin:
                lo = mid + 1
            else:
                hi = mid
        if lo < ids.size and ids[lo] == lin:
            slot = slots[lo]
    return (np.int64(slot) << (3 * shift)) + local


@njit(cache=True)
def interpolate(lower, frac, cell, bricks, data, node_cells):
    """Trilinear values (n, depth) at points whose interpolation cells start at grid points
    ``lower`` (n, 3), at fractions ``frac`` (n, 3), and whether each is usable: its cell ``cell``
    (n, 3) lies in one of the level's patches and every corner holds data (``node_cells``: the
    cell is ``lower``'s, as for node-centred data).

    ``bricks`` = (``origin``, ``extent``, ``table``, ``ids``, ``slots``, ``shift``): the level's
    first brick and its span in bricks, a dense brick-to-slot table (empty: look up in the sorted
    ``ids`` and their ``slots``), and log2 of the brick edge; ``data`` = (``rows``, ``covered``):
    the bricks' data (rows, depth), a grid point's row being its brick's slot times BRICK^3 plus
    its place in the brick (slot 0: the all-NaN brick, where no brick holds it), and whether a
    row's cell lies in a patch (rows,). Where a cell's corners all lie in one brick (most
    cells) they are fixed strides from its lower corner's row; the others are looked up one by
    one. Written out for three dimensions (a loop over a run-time number of axes is several
    times slower); the weights and their sum are those of :func:`blend`, bit for bit.
    """
    shift = bricks[5]
    rows, covered = data
    n = frac.shape[0]
    depth = rows.shape[1]
    top = (1 << shift) - 1
    sx, sy = 1 << (2 * shift), 1 << shift  # row strides of the axes within a brick
    out = np.empty((n, depth))
    ok = np.empty(n, np.bool_)
    r = np.empty(8, np.int64)
    for i in range(n):
        i0, i1, i2 = lower[i, 0], lower[i, 1], lower[i, 2]
        r0 = _lookup(i0, i1, i2, bricks)
        split = (i0 & top) == top or (i1 & top) == top or (i2 & top) == top  # the cell crosses a brick
        if split:
            for c in range(8):
                r[c] = _lookup(i0 + (c >> 2), i1 + ((c >> 1) & 1), i2 + (c & 1), bricks)
        if node_cells:
            good = covered[r0]
        else:
            good = covered[_lookup(cell[i, 0], cell[i, 1], cell[i, 2], bricks)]
        fx, fy, fz = frac[i, 0], frac[i, 1], frac[i, 2]
        gx, gy, gz = 1.0 - fx, 1.0 - fy, 1.0 - fz
        w0, w1, w2, w3 = gx * gy * gz, gx * gy * fz, gx * fy * gz, gx * fy * fz
        w4, w5, w6, w7 = fx * gy * gz, fx * gy * fz, fx * fy * gz, fx * fy * fz
        if split:
            for k in range(depth):
                acc = 0.0
                acc += w0 * rows[r[0], k]
                acc += w1 * rows[r[1], k]
                acc += w2 * rows[r[2], k]
                acc += w3 * rows[r[3], k]
                acc += w4 * rows[r[4], k]
                acc += w5 * rows[r[5], k]
                acc += w6 * rows[r[6], k]
                acc += w7 * rows[r[7], k]
                out[i, k] = acc
                good = good and np.isfinite(acc)
        else:
            for k in range(depth):
                acc = 0.0
                acc += w0 * rows[r0, k]
                acc += w1 * rows[r0 + 1, k]
                acc += w2 * rows[r0 + sy, k]
                acc += w3 * rows[r0 + sy + 1, k]
                acc += w4 * rows[r0 + sx, k]
                acc += w5 * rows[r0 + sx + 1, k]
                acc += w6 * rows[r0 + sx + sy, k]
                acc += w7 * rows[r0 + sx + sy + 1, k]
                out[i, k] = acc
                good = good and np.isfinite(acc)
        ok[i] = good
    return out, ok


@njit(cache=True)
def interpolate_nd(lower, frac, cell, bricks, data, node_cells):
    """:func:`interpolate` in any number of dimensions (slower: every corner looked up)."""
    origin, extent, table, ids, slots, shift = bricks
    rows, covered = data
    n, dim = frac.shape
    depth = rows.shape[1]
    nc = 1 << dim
    top = (1 << shift) - 1
    out = np.empty((n, depth))
    ok = np.empty(n, np.bool_)
    r = np.empty(nc + 1, np.int64)
    for i in range(n):
        for q in range(nc + 1):  # the corners, then the point's cell
            lin, local, inside = 0, 0, True
            for a in range(dim):
                g = cell[i, a] if q == nc else lower[i, a] + ((q >> (dim - 1 - a)) & 1)
                b = (g >> shift) - origin[a]
                inside = inside and 0 <= b < extent[a]
                lin = lin * extent[a] + b
                local = (local << shift) + (g & top)
            slot = 0
            if inside:
                if table.size:
                    slot = table[lin]
                else:
                    lo = np.searchsorted(ids, lin)
                    if lo < ids.size and ids[lo] == lin:
                        slot = slots[lo]
            r[q] = (np.int64(slot) << (shift * dim)) + local
        good = covered[r[0] if node_cells else r[nc]]
        for k in range(depth):
            acc = 0.0
            for c in range(nc):
                w = 1.0
                for a in range(dim):
                    f = frac[i, a]
                    w = w * (f if (c >> (dim - 1 - a)) & 1 else 1.0 - f)
                acc += w * rows[r[c], k]
            out[i, k] = acc
            good = good and np.isfinite(acc)
        ok[i] = good
    return out, ok
