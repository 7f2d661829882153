"""Compiled inner loops (numba) of the AMR sampler (:mod:`fishbeam.fluid.ibamr.sampler`):
multilinear interpolation point by point, and of the grid gradients at the cells' corners.

The enclosed-volume quadrature samples the velocity at about a million points per dump; in numpy
each point costs a dozen passes over arrays of its 2^d corners (brick lookup, gather, weights,
sum), here one loop does it with the corners in registers, each point's cell found from its
coordinates on the fly. Both samplers combine corner values in the order of :func:`blend`, so
:class:`fishbeam.fluid.ibamr.sampler.Sampler` and
:class:`fishbeam.fluid.ibamr.sampler.WholeFieldSampler` agree bit for bit, gradients included
(tested).

Compiled once per checkout and cached next to this file (``cache=True``); imported by the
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
def _dense_row(g0, g1, g2, span, table, shift):
    """Row of 3-D grid point (g0, g1, g2) in the bricks' data, from the dense brick-to-slot
    ``table`` over the level's ``span`` = (first brick (3), extent in bricks (3)); the all-NaN
    brick's rows (slot 0) outside it (see :func:`interpolate`)."""
    top = (1 << shift) - 1
    b0, b1, b2 = (g0 >> shift) - span[0], (g1 >> shift) - span[1], (g2 >> shift) - span[2]
    local = ((((g0 & top) << shift) + (g1 & top)) << shift) + (g2 & top)
    if b0 < 0 or b1 < 0 or b2 < 0 or b0 >= span[3] or b1 >= span[4] or b2 >= span[5]:
        return local
    return (np.int64(table[(b0 * span[4] + b1) * span[5] + b2]) << (3 * shift)) + local


@njit(cache=True)
def _sparse_row(g0, g1, g2, span, index):
    """:func:`_dense_row` from the sorted linear ``ids`` of the allocated bricks and their
    ``slots`` (``index`` = (``ids``, ``slots``, ``shift``): a level too wide for a dense table;
    called, not inlined: the rare path need not grow every kernel's code, whose compilation is
    paid once per checkout)."""
    ids, slots, shift = index
    top = (1 << shift) - 1
    b0, b1, b2 = (g0 >> shift) - span[0], (g1 >> shift) - span[1], (g2 >> shift) - span[2]
    local = ((((g0 & top) << shift) + (g1 & top)) << shift) + (g2 & top)
    if b0 < 0 or b1 < 0 or b2 < 0 or b0 >= span[3] or b1 >= span[4] or b2 >= span[5]:
        return local
    lin = (b0 * span[4] + b1) * span[5] + b2
    lo, hi = 0, ids.size
    while lo < hi:
        mid = (lo + hi) >> 1
        if ids[mid] < lin:
            lo = mid + 1
        else:
            hi = mid
    slot = slots[lo] if lo < ids.size and ids[lo] == lin else 0
    return (np.int64(slot) << (3 * shift)) + local


@njit(cache=True)
def interpolate(points, grid, bricks, data, node_cells, out):
    """Trilinear values at ``points`` (n, 3) (the dump's units) on a level of ``grid`` = (``xlo``
    (3,), ``dx`` (3,), ``offset``: 0.5 for cell-centred data, else 0), written into ``out`` (n,
    depth; the caller's array, so that a block's values land where they are kept); returns
    whether each is usable: its cell lies in one of the level's patches and every corner holds
    data (``node_cells``: the cell is the lower corner's, as for node-centred data). Each point's
    interpolation cell is :func:`grid_coords`'s, computed on the fly.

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
    origin, extent, table, ids, slots, shift = bricks
    span = (origin[0], origin[1], origin[2], extent[0], extent[1], extent[2])
    dense = table.size > 0  # the row lookups are written out at each use: a helper taking
    # every lookup array would cost a third of the loop's time
    rows, covered = data
    xlo, dx, offset = grid
    x0, x1, x2, h0, h1, h2 = xlo[0], xlo[1], xlo[2], dx[0], dx[1], dx[2]
    n = points.shape[0]
    depth = rows.shape[1]
    top = (1 << shift) - 1
    sx, sy = 1 << (2 * shift), 1 << shift  # row strides of the axes within a brick
    ok = np.empty(n, np.bool_)
    r = np.empty(8, np.int64)
    for i in range(n):
        y0, y1, y2 = (points[i, 0] - x0) / h0, (points[i, 1] - x1) / h1, (points[i, 2] - x2) / h2
        f0, f1, f2 = np.floor(y0 - offset), np.floor(y1 - offset), np.floor(y2 - offset)
        i0, i1, i2 = np.int64(f0), np.int64(f1), np.int64(f2)
        r0 = _dense_row(i0, i1, i2, span, table, shift) if dense else _sparse_row(i0, i1, i2, span, (ids, slots, shift))
        split = (i0 & top) == top or (i1 & top) == top or (i2 & top) == top  # the cell crosses a brick
        if split:
            for c in range(8):
                g0, g1, g2 = i0 + (c >> 2), i1 + ((c >> 1) & 1), i2 + (c & 1)
                r[c] = (
                    _dense_row(g0, g1, g2, span, table, shift)
                    if dense
                    else _sparse_row(g0, g1, g2, span, (ids, slots, shift))
                )
        if node_cells:
            good = covered[r0]
        else:
            g0, g1, g2 = np.int64(np.floor(y0)), np.int64(np.floor(y1)), np.int64(np.floor(y2))
            rc = (
                _dense_row(g0, g1, g2, span, table, shift)
                if dense
                else _sparse_row(g0, g1, g2, span, (ids, slots, shift))
            )
            good = covered[rc]
        fx, fy, fz = (y0 - offset) - f0, (y1 - offset) - f1, (y2 - offset) - f2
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
    return ok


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


@njit(cache=True)
def grid_coords(points, xlo, dx, offset, node_cells):
    """Each point's interpolation cell on a level of spacing ``dx``: its lower grid point (n, d),
    the fractions (n, d) and the point's own cell (n, d) (for node data the lower grid point), in
    one pass; ``offset`` is 0.5 for cell-centred data, else 0. The operations are the sampler's
    ``floor((x - xlo) / dx - offset)``, bit for bit."""
    n, dim = points.shape
    lower = np.empty((n, dim), np.int64)
    frac = np.empty((n, dim))
    cell = np.empty((n, dim), np.int64)
    for i in range(n):
        for a in range(dim):
            y = (points[i, a] - xlo[a]) / dx[a]
            xi = y - offset
            f = np.floor(xi)
            lower[i, a] = np.int64(f)
            frac[i, a] = xi - f
            cell[i, a] = np.int64(f) if node_cells else np.int64(np.floor(y))
    return lower, frac, cell


@njit(cache=True, inline="always")
def _one_sided(rows, k, r, near, h):
    """:func:`fishbeam.fluid.ibamr.bricks.one_sided_gradient` at row ``r``, column ``k``, from the
    rows ``near`` = (one ahead, one behind, two ahead, two behind), spacing ``h`` (the same
    formulas in the same order: central, one-sided second order forward then backward, first
    order); the far rows are read only where the central difference has no data."""
    rp, rm, rp2, rm2 = near
    vp, vm = rows[rp, k], rows[rm, k]
    g = (vp - vm) / (2 * h)
    if np.isfinite(g):
        return g
    v = rows[r, k]
    g = (-3 * v + 4 * vp - rows[rp2, k]) / (2 * h)
    if np.isfinite(g):
        return g
    g = (3 * v - 4 * vm + rows[rm2, k]) / (2 * h)
    if np.isfinite(g):
        return g
    g = (vp - v) / h
    if np.isfinite(g):
        return g
    return (v - vm) / h


@njit(cache=True)
def interpolate_gradient(points, grid, bricks, rows):
    """Trilinear interpolation (n, depth, 3) of the grid gradients at the 8 corners of the
    interpolation cell of each of ``points`` (n, 3) on ``grid`` (as in :func:`interpolate`): at
    each corner the second-order differences of :func:`_one_sided` from the neighbours one and
    two points away along each axis, weighted as in :func:`blend`. Along each axis the corners
    lie on 4 lines of the stencil, 6 grid points each (``lower - 2 .. lower + 3``), which reach
    at most two bricks: their rows are fixed strides from the first rows of those bricks (looked
    up as in :func:`interpolate`)."""
    origin, extent, table, ids, slots, shift = bricks
    span = (origin[0], origin[1], origin[2], extent[0], extent[1], extent[2])
    dense = table.size > 0
    top = (1 << shift) - 1
    stride = (np.int64(1) << (2 * shift), np.int64(1) << shift, np.int64(1))
    xlo, dx, offset = grid
    n = points.shape[0]
    depth = rows.shape[1]
    out = np.zeros((n, depth, 3))
    base = np.empty((2, 2, 2), np.int64)  # first row of each brick the stencil reaches
    sel = np.empty((3, 6), np.int64)  # per axis and stencil position: which brick, ...
    loc = np.empty((3, 6), np.int64)  # ... and the row offset in it
    line = np.empty(6, np.int64)
    grad = np.empty((8, depth, 3))  # the differences at the corners
    lower = np.empty(3, np.int64)
    frac = np.empty(3)
    for i in range(n):
        for a in range(3):
            y = (points[i, a] - xlo[a]) / dx[a]
            f = np.floor(y - offset)
            lower[a], frac[a] = np.int64(f), (y - offset) - f
        b0, b1, b2 = (lower[0] - 2) >> shift, (lower[1] - 2) >> shift, (lower[2] - 2) >> shift
        for a in range(3):
            first = (lower[a] - 2) >> shift
            for t in range(6):
                g = lower[a] - 2 + t
                sel[a, t], loc[a, t] = (g >> shift) - first, (g & top) * stride[a]
        for p in range(2):
            for q in range(2):
                for u in range(2):
                    g0, g1, g2 = (b0 + p) << shift, (b1 + q) << shift, (b2 + u) << shift
                    base[p, q, u] = (
                        _dense_row(g0, g1, g2, span, table, shift)
                        if dense
                        else _sparse_row(g0, g1, g2, span, (ids, slots, shift))
                    )
        for a in range(3):  # the axis differenced
            for e in range(4):  # the line: the corner's place along the other two axes
                u, v = e >> 1, e & 1
                for t in range(6):
                    if a == 0:
                        s0, s1, s2, lc = (
                            sel[0, t],
                            sel[1, 2 + u],
                            sel[2, 2 + v],
                            loc[0, t] + loc[1, 2 + u] + loc[2, 2 + v],
                        )
                    elif a == 1:
                        s0, s1, s2, lc = (
                            sel[0, 2 + u],
                            sel[1, t],
                            sel[2, 2 + v],
                            loc[0, 2 + u] + loc[1, t] + loc[2, 2 + v],
                        )
                    else:
                        s0, s1, s2, lc = (
                            sel[0, 2 + u],
                            sel[1, 2 + v],
                            sel[2, t],
                            loc[0, 2 + u] + loc[1, 2 + v] + loc[2, t],
                        )
                    line[t] = base[s0, s1, s2] + lc
                for c in range(2):  # the corner along the axis differenced: stencil position 2 + c
                    bits = (c, u, v) if a == 0 else ((u, c, v) if a == 1 else (u, v, c))
                    corner = (bits[0] << 2) | (bits[1] << 1) | bits[2]
                    r = line[2 + c]
                    for k in range(depth):
                        near = (line[3 + c], line[1 + c], line[4 + c], line[c])
                        grad[corner, k, a] = _one_sided(rows, k, r, near, dx[a])
        fx, fy, fz = frac[0], frac[1], frac[2]
        for c in range(8):  # the corners in blend's order, weighted as there
            c0, c1, c2 = c >> 2, (c >> 1) & 1, c & 1
            w = (fx if c0 else 1.0 - fx) * (fy if c1 else 1.0 - fy) * (fz if c2 else 1.0 - fz)
            for k in range(depth):
                for a in range(3):
                    out[i, k, a] += w * grad[c, k, a]
    return out
