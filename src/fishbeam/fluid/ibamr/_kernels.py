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
def _sparse_row(g0, g1, g2, span, ids, slots, shift):
    """:func:`_dense_row` from the sorted linear ``ids`` of the allocated bricks and their
    ``slots`` (a level too wide for a dense table; called, not inlined: the rare path need not
    grow every kernel's code, whose compilation is paid once per checkout)."""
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
def interpolate(points, grid, bricks, data, node_cells):
    """Trilinear values (n, depth) at ``points`` (n, 3) (the dump's units) on a level of ``grid``
    = (``xlo`` (3,), ``dx`` (3,), ``offset``: 0.5 for cell-centred data, else 0), and whether
    each is usable: its cell lies in one of the level's patches and every corner holds data
    (``node_cells``: the cell is the lower corner's, as for node-centred data). Each point's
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
    out = np.empty((n, depth))
    ok = np.empty(n, np.bool_)
    r = np.empty(8, np.int64)
    for i in range(n):
        y0, y1, y2 = (points[i, 0] - x0) / h0, (points[i, 1] - x1) / h1, (points[i, 2] - x2) / h2
        f0, f1, f2 = np.floor(y0 - offset), np.floor(y1 - offset), np.floor(y2 - offset)
        i0, i1, i2 = np.int64(f0), np.int64(f1), np.int64(f2)
        r0 = _dense_row(i0, i1, i2, span, table, shift) if dense else _sparse_row(i0, i1, i2, span, ids, slots, shift)
        split = (i0 & top) == top or (i1 & top) == top or (i2 & top) == top  # the cell crosses a brick
        if split:
            for c in range(8):
                g0, g1, g2 = i0 + (c >> 2), i1 + ((c >> 1) & 1), i2 + (c & 1)
                r[c] = (
                    _dense_row(g0, g1, g2, span, table, shift)
                    if dense
                    else _sparse_row(g0, g1, g2, span, ids, slots, shift)
                )
        if node_cells:
            good = covered[r0]
        else:
            g0, g1, g2 = np.int64(np.floor(y0)), np.int64(np.floor(y1)), np.int64(np.floor(y2))
            rc = (
                _dense_row(g0, g1, g2, span, table, shift)
                if dense
                else _sparse_row(g0, g1, g2, span, ids, slots, shift)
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


@njit(cache=True)
def fresh_bricks(points, grid, reach, origin, extent, seen, shift):
    """Linear ids (unsorted) of the bricks inside the level's span that the stencil windows
    ``lower - reach .. lower + 1 + reach`` of ``points`` (n, d) reach (``lower`` the lower grid
    point of :func:`grid_coords` on ``grid``, as in :func:`interpolate`) and ``seen`` (the dense
    table's flags) does not mark yet; marks them. A window spans at most two bricks per axis;
    a window in the same bricks as the point before it is passed over."""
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


@njit(cache=True, inline="always")
def _one_sided(rows, r, rp, rm, rp2, rm2, k, h):
    """:func:`fishbeam.fluid.ibamr.bricks.one_sided_gradient` at row ``r`` from the rows one and
    two points ahead and behind (the same formulas in the same order: central, one-sided second
    order forward then backward, first order), column ``k``; the far rows are read only where
    the central difference has no data."""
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
                        else _sparse_row(g0, g1, g2, span, ids, slots, shift)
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
                        grad[corner, k, a] = _one_sided(
                            rows, r, line[3 + c], line[1 + c], line[4 + c], line[c], k, dx[a]
                        )
        fx, fy, fz = frac[0], frac[1], frac[2]
        for c in range(8):  # the corners in blend's order, weighted as there
            c0, c1, c2 = c >> 2, (c >> 1) & 1, c & 1
            w = (fx if c0 else 1.0 - fx) * (fy if c1 else 1.0 - fy) * (fz if c2 else 1.0 - fz)
            for k in range(depth):
                for a in range(3):
                    out[i, k, a] += w * grad[c, k, a]
    return out


@njit(cache=True)
def enclosed_sums(points, weights, velocity, segment, s_index, anchor, normal, rho, n_seg, n_station):
    """Per segment the momentum (n_seg, 3) and the angular momentum about each point's station
    anchor ``anchor[s_index]`` (n_seg,) of ``rho u w`` at quadrature points, and per station the
    sum of ``rho u w x normal`` (n_station, 3), in one pass (see
    :func:`fishbeam.fluid.ibamr.controlvolume.enclosed_momentum`)."""
    P = np.zeros((n_seg, 3))
    L = np.zeros(n_seg)
    Q = np.zeros((n_station, 3))
    n0, n1, n2 = normal[0], normal[1], normal[2]
    for i in range(points.shape[0]):
        m0 = rho * velocity[i, 0] * weights[i]
        m1 = rho * velocity[i, 1] * weights[i]
        m2 = rho * velocity[i, 2] * weights[i]
        q0, q1, q2 = m1 * n2 - m2 * n1, m2 * n0 - m0 * n2, m0 * n1 - m1 * n0
        s, j = segment[i], s_index[i]
        P[s, 0] += m0
        P[s, 1] += m1
        P[s, 2] += m2
        L[s] += (
            (points[i, 0] - anchor[j, 0]) * q0 + (points[i, 1] - anchor[j, 1]) * q1 + (points[i, 2] - anchor[j, 2]) * q2
        )
        Q[j, 0] += q0
        Q[j, 1] += q1
        Q[j, 2] += q2
    return P, L, Q


@njit(cache=True)
def cell_rule(V, C, cells, rule, radial, sign, out):
    """Points and weights of :func:`fishbeam.fluid.ibamr.quadrature._cell_rule` for station cells
    ``cells`` that share one Gauss rule, written into ``out`` = (``points`` (q, 3), ``weights``
    (q,), ``station`` (q,)) in the order (cell, vertex, axial, radial, angular).

    ``rule`` = (``gs``, ``gr``, ``gp``, ``ws``, ``wr``, ``wp``): nodes and weights on [0, 1] along
    sigma, r and psi; ``radial`` = (``r0``, ``r1``) per cell, the radial zone; ``sign`` orients
    the Jacobian. ``station`` numbers each point's axial station, cell by cell (cell ``i`` of
    ``cells``, axial node ``a``: ``i * na + a``). Returns the Jacobians' (min, max)."""
    gs, gr, gp, ws, wr, wp = rule
    r0s, r1s = radial
    points, weights, station = out
    m = V.shape[1]
    na, nr, npsi = gs.size, gr.size, gp.size
    q = 0
    jmin, jmax = np.inf, -np.inf
    for i in range(cells.size):
        k = cells[i]
        r0, r1 = r0s[i], r1s[i]
        b0, b1, b2 = C[k + 1, 0] - C[k, 0], C[k + 1, 1] - C[k, 1], C[k + 1, 2] - C[k, 2]
        for j in range(m):
            jn = (j + 1) % m
            c = (V[k, j, 0] - C[k, 0], V[k, j, 1] - C[k, 1], V[k, j, 2] - C[k, 2])
            d = (
                (V[k + 1, j, 0] - C[k + 1, 0]) - c[0],
                (V[k + 1, j, 1] - C[k + 1, 1]) - c[1],
                (V[k + 1, j, 2] - C[k + 1, 2]) - c[2],
            )
            e = (V[k, jn, 0] - V[k, j, 0], V[k, jn, 1] - V[k, j, 1], V[k, jn, 2] - V[k, j, 2])
            f = (
                (V[k + 1, jn, 0] - V[k + 1, j, 0]) - e[0],
                (V[k + 1, jn, 1] - V[k + 1, j, 1]) - e[1],
                (V[k + 1, jn, 2] - V[k + 1, j, 2]) - e[2],
            )
            for a in range(na):
                sg = gs[a]
                cs0, cs1, cs2 = c[0] + sg * d[0], c[1] + sg * d[1], c[2] + sg * d[2]
                es0, es1, es2 = e[0] + sg * f[0], e[1] + sg * f[1], e[2] + sg * f[2]
                g0, g1, g2 = cs1 * es2 - cs2 * es1, cs2 * es0 - cs0 * es2, cs0 * es1 - cs1 * es0
                beta = b0 * g0 + b1 * g1 + b2 * g2
                delta = d[0] * g0 + d[1] * g1 + d[2] * g2
                phi = f[0] * g0 + f[1] * g1 + f[2] * g2
                a0, a1, a2 = C[k, 0] + sg * b0, C[k, 1] + sg * b1, C[k, 2] + sg * b2
                for ir in range(nr):
                    r = r0 + (r1 - r0) * gr[ir]
                    for ip in range(npsi):
                        psi = gp[ip]
                        J = ((r1 - r0) * r) * (beta + r * (delta + psi * phi)) * sign
                        jmin, jmax = min(jmin, J), max(jmax, J)
                        weights[q] = J * ((ws[a] * wr[ir]) * wp[ip])
                        points[q, 0] = a0 + r * (cs0 + psi * es0)
                        points[q, 1] = a1 + r * (cs1 + psi * es1)
                        points[q, 2] = a2 + r * (cs2 + psi * es2)
                        station[q] = i * na + a
                        q += 1
    return jmin, jmax


@njit(cache=True)
def offset_samples(frames, rates, semi, sr, angles, offset):
    """The skin samples of :func:`fishbeam.fluid.ibamr.surface._offset_rings`, station by station:
    uniform in the ellipse angle, then uniform in the direction of the section's normal, each with
    its surface normal and its point at ``offset`` [m] along it.

    ``frames`` = (``c``, ``L``, ``D``, ``N``) (n, 3): centreline points, in-plane axes and the
    section planes' normals; ``rates`` = (``dc``, ``dL``, ``dD``, ``dN``) their derivatives in s;
    ``semi`` = (``w``, ``h``) (n,) semi-axes; ``sr`` (n,) arc lengths [m]; ``angles`` =
    (``ang`` (K,), ``psi_e`` (n, K)): the sampling angles and the normal's direction at the
    first kind of sample (numpy's arctan2, which differs from the C library's in the last bit).
    Returns ``values`` (n, 2K, 12): skin point, unit surface normal, in-plane normal and offset
    point, and the offset points' components along ``D`` and ``L`` about ``c`` (n, 2K) each,
    whose angle orders the curve.
    """
    c, L, D, N = frames
    dc, dL, dD, dN = rates
    w, h = semi
    ang, psi_e = angles
    n_st, K = sr.size, ang.size
    S = 2 * K
    values = np.empty((n_st, S, 12))
    along_d = np.empty((n_st, S))
    along_l = np.empty((n_st, S))
    for i in range(n_st):
        W, H = w[i], h[i]
        lo, hi = max(i - 1, 0), min(i + 1, n_st - 1)
        ds = sr[hi] - sr[lo]
        for j in range(S):
            k = j % K
            ca, sa = np.cos(ang[k]), np.sin(ang[k])
            if j < K:
                psi, a, b = psi_e[i, k], W * ca, H * sa
            else:
                p = np.sqrt((W * ca) ** 2 + (H * sa) ** 2)
                psi = ang[k]
                a = W**2 * ca / p if p > 0 else 0.0
                b = H**2 * sa / p if p > 0 else 0.0
            cs, sn = np.cos(psi), np.sin(psi)
            # the rate of the section's support in the direction psi along the body (the taper)
            dp = (np.sqrt((w[hi] * cs) ** 2 + (h[hi] * sn) ** 2) - np.sqrt((w[lo] * cs) ** 2 + (h[lo] * sn) ** 2)) / ds
            n2 = (cs * L[i, 0] + sn * D[i, 0], cs * L[i, 1] + sn * D[i, 1], cs * L[i, 2] + sn * D[i, 2])
            r = (a * L[i, 0] + b * D[i, 0], a * L[i, 1] + b * D[i, 1], a * L[i, 2] + b * D[i, 2])
            numer = (
                (n2[0] * dc[i, 0] + n2[1] * dc[i, 1] + n2[2] * dc[i, 2])
                - cs * (r[0] * dL[i, 0] + r[1] * dL[i, 1] + r[2] * dL[i, 2])
                - sn * (r[0] * dD[i, 0] + r[1] * dD[i, 1] + r[2] * dD[i, 2])
                + dp
            )
            denom = (dc[i, 0] * N[i, 0] + dc[i, 1] * N[i, 1] + dc[i, 2] * N[i, 2]) - (
                r[0] * dN[i, 0] + r[1] * dN[i, 1] + r[2] * dN[i, 2]
            )
            tau = numer / denom
            nv = (n2[0] - tau * N[i, 0], n2[1] - tau * N[i, 1], n2[2] - tau * N[i, 2])
            norm = np.sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2])
            for q in range(3):
                unit = nv[q] / norm if norm > 0 else 0.0
                skin = c[i, q] + r[q]
                values[i, j, q] = skin
                values[i, j, 3 + q] = unit
                values[i, j, 6 + q] = n2[q]
                values[i, j, 9 + q] = skin + offset * unit
            rel = (values[i, j, 9] - c[i, 0], values[i, j, 10] - c[i, 1], values[i, j, 11] - c[i, 2])
            along_d[i, j] = rel[0] * D[i, 0] + rel[1] * D[i, 1] + rel[2] * D[i, 2]
            along_l[i, j] = rel[0] * L[i, 0] + rel[1] * L[i, 1] + rel[2] * L[i, 2]
    return values, along_d, along_l


@njit(cache=True)
def resample_curves(values, order, m):
    """Each station's closed curve of ``values`` (n, S, 12) taken in ``order`` (n, S), resampled
    to ``m`` points equally spaced in the arc length of its offset points (columns 9-11), the
    first on the first sample; searched in the stations' arc lengths laid end to end, as the
    numpy version did (the same sums, so the same rounding). Returns (n, m, 12)."""
    n_st, S = order.shape
    curve = np.empty((n_st, S + 1, 12))
    arc = np.empty((n_st, S + 1))
    for i in range(n_st):
        for j in range(S + 1):  # the last closes the curve
            src = order[i, j % S]
            for q in range(12):
                curve[i, j, q] = values[i, src, q]
        arc[i, 0] = 0.0
        for j in range(S):
            d0 = curve[i, j + 1, 9] - curve[i, j, 9]
            d1 = curve[i, j + 1, 10] - curve[i, j, 10]
            d2 = curve[i, j + 1, 11] - curve[i, j, 11]
            arc[i, j + 1] = arc[i, j] + np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    out = np.empty((n_st, m, 12))
    longest = 0.0
    for i in range(n_st):
        longest = max(longest, arc[i, S])
    spacing = 2 * longest + 1.0
    shifted = np.empty(S + 1)
    for i in range(n_st):
        shift = i * spacing
        for j in range(S + 1):
            shifted[j] = arc[i, j] + shift
        above = 0  # the shifted arc lengths up to the target: a sorted search to the right, by a
        # pointer that only moves on (the targets grow; numba's searchsorted costs seconds to compile)
        for j in range(m):
            target = j / m * arc[i, S]
            while above <= S and shifted[above] <= target + shift:
                above += 1
            k = min(max(above - 1, 0), S - 1)
            a0, a1 = arc[i, k], arc[i, k + 1]
            frac = (target - a0) / (a1 - a0) if a1 > a0 else 0.0
            for q in range(12):
                out[i, j, q] = curve[i, k, q] + frac * (curve[i, k + 1, q] - curve[i, k, q])
    return out


@njit(cache=True)
def copy_patch(arr, box, targets, data, cells):
    """Copy a patch's data ``arr`` (nx, ny, nz, depth) into the bricks it overlaps: ``targets``
    (t, 4) rows of (brick's slot, its first grid point (3)); ``box`` (3, 3): the patch's first
    grid point, its last data point and its last cell, per axis. ``data`` (slots, B, B, B,
    depth) and ``cells`` (slots, B, B, B) (whether a grid point's cell is the patch's) are
    written where the patch reaches."""
    B = data.shape[1]
    depth = data.shape[4]
    for t in range(targets.shape[0]):
        k = targets[t, 0]
        lo = np.empty(3, np.int64)
        hi = np.empty(3, np.int64)
        ch = np.empty(3, np.int64)
        for a in range(3):
            b0 = targets[t, 1 + a]
            lo[a] = max(b0, box[0, a])
            hi[a] = min(b0 + B - 1, box[1, a])
            ch[a] = min(b0 + B - 1, box[2, a])
        for x in range(lo[0], hi[0] + 1):
            for y in range(lo[1], hi[1] + 1):
                for z in range(lo[2], hi[2] + 1):
                    px, py, pz = x - box[0, 0], y - box[0, 1], z - box[0, 2]
                    bx, by, bz = x - targets[t, 1], y - targets[t, 2], z - targets[t, 3]
                    for d in range(depth):
                        data[k, bx, by, bz, d] = arr[px, py, pz, d]
                    if x <= ch[0] and y <= ch[1] and z <= ch[2]:
                        cells[k, bx, by, bz] = True
