"""Compiled loops (numba) that fill the AMR sampler's bricks (:mod:`fishbeam.fluid.ibamr.bricks`):
which bricks the points' stencils reach, and the copy of a patch's stored values into them.
Compiled once per checkout and cached next to this file (``cache=True``)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def fresh_bricks(points, grid, reach, level, seen):
    """Linear ids (unsorted) of the bricks inside the level's span that the stencil windows
    ``lower - reach .. lower + 1 + reach`` of ``points`` (n, d) reach (``lower`` the lower grid
    point of :func:`fishbeam.fluid.ibamr._kernels.grid_coords` on ``grid``, as in
    :func:`fishbeam.fluid.ibamr._kernels.interpolate`) and ``seen`` (the dense
    table's flags) does not mark yet; marks them. A window spans at most two bricks per axis;
    a window in the same bricks as the point before it is passed over. ``level`` = (``origin``,
    ``extent``, ``shift``): the level's first brick, its span in bricks and log2 of the brick edge."""
    origin, extent, shift = level
    xlo, dx, offset = grid
    n, dim = points.shape
    found = np.empty(64, np.int64)
    count = 0
    b_lo = np.empty(dim, np.int64)
    b_hi = np.empty(dim, np.int64)
    last = np.empty(2 * dim, np.int64)  # the previous point's window, in bricks (none yet)
    for a in range(2 * dim):
        last[a] = -(1 << 62)
    for i in range(n):
        same = True
        for a in range(dim):
            lower = np.int64(np.floor((points[i, a] - xlo[a]) / dx[a] - offset))
            lo, hi = ((lower - reach) >> shift) - origin[a], ((lower + 1 + reach) >> shift) - origin[a]
            if lo != last[2 * a] or hi != last[2 * a + 1]:
                same = False
            last[2 * a], last[2 * a + 1] = lo, hi
            b_lo[a], b_hi[a] = lo, hi
        if same:
            continue
        touches = True
        for a in range(dim):
            if b_hi[a] < 0 or b_lo[a] >= extent[a]:
                touches = False
            b_lo[a] = min(max(b_lo[a], 0), extent[a] - 1)
            b_hi[a] = min(max(b_hi[a], 0), extent[a] - 1)
        if not touches:
            continue
        for c in range(1 << dim):
            lin = 0
            skip = False
            for a in range(dim):
                hi = (c >> (dim - 1 - a)) & 1
                if hi and b_hi[a] == b_lo[a]:
                    skip = True  # the same brick as a corner already visited
                lin = lin * extent[a] + (b_hi[a] if hi else b_lo[a])
            if skip or seen[lin]:
                continue
            seen[lin] = True
            if count == found.size:
                grown = np.empty(2 * found.size, np.int64)
                for q in range(count):
                    grown[q] = found[q]
                found = grown
            found[count] = lin
            count += 1
    return found[:count]


@njit(cache=True)
def copy_patch(comps, shape, box, targets, data, cells):
    """Copy a patch's stored data into the bricks it overlaps, converting to float64: ``comps``
    (depth, n) each component's values in the file's order (Fortran order of the data's
    ``shape`` (3)); ``targets`` (t, 4) rows of (brick's slot, its first grid point (3)); ``box``
    (3, 3): the patch's first grid point, its last data point and its last cell, per axis.
    ``data`` (slots, B, B, B, depth) and ``cells`` (slots, B, B, B) (whether a grid point's cell
    is the patch's) are written where the patch reaches."""
    B = data.shape[1]
    depth = data.shape[4]
    nx, nxy = shape[0], shape[0] * shape[1]
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    ch = np.empty(3, np.int64)
    for t in range(targets.shape[0]):
        k = targets[t, 0]
        for a in range(3):
            b0 = targets[t, 1 + a]
            lo[a] = max(b0, box[0, a])
            hi[a] = min(b0 + B - 1, box[1, a])
            ch[a] = min(b0 + B - 1, box[2, a])
        for z in range(lo[2], hi[2] + 1):  # the stored order: x fastest
            for y in range(lo[1], hi[1] + 1):
                row = nx * (y - box[0, 1]) + nxy * (z - box[0, 2]) - box[0, 0]
                by, bz = y - targets[t, 2], z - targets[t, 3]
                for x in range(lo[0], hi[0] + 1):
                    bx = x - targets[t, 1]
                    for d in range(depth):
                        data[k, bx, by, bz, d] = comps[d, row + x]
                    if x <= ch[0] and y <= ch[1] and z <= ch[2]:
                        cells[k, bx, by, bz] = True
