"""Quadrature rules of the volume inside the offset surface, for the moving control volume
(:mod:`fishbeam.fluid.ibamr.controlvolume`): the enclosed volume cut into the surface's cells,
refined where the velocity varies on the grid scale (the band next to the surface), and the
annular faces between the skin and the surface at the segments' edges.
"""

from __future__ import annotations

import functools

import numpy as np


@functools.lru_cache(maxsize=None)
def gauss_legendre(n):
    """Gauss-Legendre nodes and weights of ``n`` points on [0, 1] (read-only arrays, computed once
    per ``n``: the quadratures of every dump ask for the same few rules)."""
    x, w = np.polynomial.legendre.leggauss(n)
    nodes, weights = 0.5 * (x + 1.0), 0.5 * w
    nodes.flags.writeable = weights.flags.writeable = False
    return nodes, weights


def _station_cells(surface):
    """The volume inside ``surface`` as station cells: vertex rows ``V`` (n_cells + 1, m, 3) from end
    point to end point, their centres ``C``, arc lengths ``st`` and each cell's segment."""
    rings = surface.rings
    if rings is None:
        raise ValueError("the surface carries no station rings (built by fishbeam.fluid.ibamr.surface.body_surface)")
    m = rings.shape[1]
    end0, end1 = surface.end_points
    V = np.concatenate([np.repeat(end0[None, None], m, axis=1), rings, np.repeat(end1[None, None], m, axis=1)])
    C = np.concatenate([end0[None], surface.ring_centres, end1[None]])
    st = np.concatenate([[surface.ring_s[0]], surface.ring_s, [surface.ring_s[-1]]])
    n_seg = surface.segment_edges.size - 1
    cell_seg = np.concatenate([[0], surface.ring_segment, [n_seg - 1]])
    return V, C, st, cell_seg


def station_cell_sizes(surface):
    """Extents of every station cell of the enclosed volume [m].

    (n_cells, 4): the longest vertex-to-vertex step between the cell's two rings (axial), the
    longest and the shortest centre-to-vertex distance (radial), and the longest edge along either
    ring (angular). With :func:`quadrature_counts` they set a rule per cell that resolves the grid
    where the volume is thick and spends few points where it is thin (a tapering tail, the caps)."""
    V, C, _, _ = _station_cells(surface)
    axial = np.linalg.norm(V[1:] - V[:-1], axis=2).max(axis=1)
    rad = np.linalg.norm(V - C[:, None], axis=2)
    edge = np.linalg.norm(np.roll(V, -1, axis=1) - V, axis=2).max(axis=1)
    r_max = np.maximum(rad[1:].max(axis=1), rad[:-1].max(axis=1))
    r_min = np.minimum(rad[1:].min(axis=1), rad[:-1].min(axis=1))
    return np.stack([axial, r_max, r_min, np.maximum(edge[1:], edge[:-1])], axis=1)


def quadrature_counts(sizes, points_per_cell, finest, band=0.0, core_points_per_cell=None):
    """Gauss points of every station cell for ``points_per_cell`` points per finest grid cell
    ``finest`` [m] along each direction (at least two, so that the blend's geometry, of degree 3
    in each direction with a linear field, is integrated exactly: volume, centroid, the momentum of
    a uniform or linear flow; a cell whose size is within 5 % of a whole number of grid cells gets
    that many times ``points_per_cell``, not one more).

    With ``band`` [m] the radial direction is split in two: the outer band, ``band`` deep inside
    the surface along the shortest radius (the offset plus the reach of the immersed boundary's
    kernel inside the skin: where the velocity varies on the grid scale), at ``points_per_cell``;
    and the core inside it, the body's interior, which moves with the body and is smooth on the
    body's own scale, at ``core_points_per_cell``.

    Returns
    -------
    (n_cells, 2, 4) : per cell and zone (core, band): the radial fraction where the zone starts
    and its axial, radial and angular counts (a core of zero depth has counts 0).
    """
    sizes = np.asarray(sizes, float)
    axial, r_max, r_min, edge = sizes.T

    def n(size, ppc):
        x = ppc * size / finest
        return np.maximum(2, np.ceil(x - 0.05 * ppc)).astype(int)

    safe = np.where(r_min > 0, r_min, 1.0)
    split = np.where((r_min > 0) & (band > 0), np.clip(1.0 - band / safe, 0.0, 1.0), 0.0)
    core_ppc = points_per_cell if core_points_per_cell is None else core_points_per_cell
    out = np.zeros((sizes.shape[0], 2, 4))
    out[:, 1, 0] = split
    out[:, 1, 1] = n(axial, points_per_cell)
    out[:, 1, 2] = n((1 - split) * r_max, points_per_cell)
    out[:, 1, 3] = n(edge, points_per_cell)
    core = split > 0
    out[core, 0, 1] = n(axial[core], core_ppc)
    out[core, 0, 2] = n(split[core] * r_max[core], core_ppc)
    out[core, 0, 3] = n(split[core] * edge[core], core_ppc)
    return out


def _cell_rule(V, C, st, k, counts, r0=0.0, *, r1=1.0):
    """Points, Jacobians and arc lengths of cells ``k`` that share ``counts``, over the radial zone
    ``r0 .. r1`` (per cell: arrays of k's size, or numbers).

    With ``a = c_k``, ``b = c_k+1 - c_k``, ``c = V_k,j - c_k``, ``d = (V_k+1,j - c_k+1) - c``,
    ``e = V_k,j+1 - V_k,j`` and ``f`` its change from ring k to k + 1, the blend is

        X = a + sigma b + r (c + sigma d) + r psi (e + sigma f),

    so that ``X_r x X_psi = r (c + sigma d) x (e + sigma f)`` and the Jacobian is
    ``r (r1 - r0) (b + r (d + psi f)) . g(sigma)``, ``g`` that cross product: one cross product per
    axial station and vertex, not per point.

    Returns X (k, m, na, nr, np, 3), J (same without the last axis), the Gauss weights W
    (na, nr, np) and s_axial (k, na), the arc length of each axial station.
    """
    gs, ws = gauss_legendre(counts[0])
    gr, wr = gauss_legendre(counts[1])
    gp, wp = gauss_legendre(counts[2])
    r0 = np.broadcast_to(np.asarray(r0, float), k.shape)
    r1 = np.broadcast_to(np.asarray(r1, float), k.shape)
    Vk, Vk1 = V[k], V[k + 1]  # (K, m, 3)
    Ck, Ck1 = C[k][:, None, :], C[k + 1][:, None, :]
    c = Vk - Ck
    d = (Vk1 - Ck1) - c
    e = np.roll(Vk, -1, axis=1) - Vk
    f = (np.roll(Vk1, -1, axis=1) - Vk1) - e
    sg = gs[None, None, :, None]  # (1, 1, na, 1)
    cs = c[:, :, None] + sg * d[:, :, None]  # (K, m, na, 3)
    es = e[:, :, None] + sg * f[:, :, None]
    g = np.cross(cs, es)
    beta = np.einsum("kni,kmai->kma", (Ck1 - Ck), g)  # b . g
    delta = np.einsum("kmai,kmai->kma", d[:, :, None], g)
    phi = np.einsum("kmai,kmai->kma", f[:, :, None], g)
    r = r0[:, None] + (r1 - r0)[:, None] * gr[None]  # (K, nr)
    rr = r[:, None, None, :, None]
    J = (
        (r1 - r0)[:, None, None, None, None]
        * rr
        * (beta[..., None, None] + rr * (delta[..., None, None] + gp * phi[..., None, None]))
    )
    W = ws[:, None, None] * wr[None, :, None] * wp[None, None, :]
    a_s = Ck[:, :, None] + sg * (Ck1 - Ck)[:, :, None]  # (K, 1, na, 3)
    X = a_s[:, :, :, None, None] + rr[..., None] * (cs[:, :, :, None, None] + gp[:, None] * es[:, :, :, None, None])
    s_axial = (1 - gs)[None, :] * st[k][:, None] + gs[None, :] * st[k + 1][:, None]  # (k, na)
    return X, J, W, s_axial


def _zones(counts, n_cells):
    """Per-cell zones (n_cells, z, 4) [start fraction, axial, radial, angular] from the accepted forms."""
    c = np.asarray(counts, float)
    if c.ndim == 3:
        return c
    c = np.broadcast_to(c, (n_cells, 3))
    return np.concatenate([np.zeros((n_cells, 1, 1)), c[:, None, :]], axis=2)


def quadrature_blocks(surface, counts, max_points=1 << 19):
    """The quadrature of :func:`enclosed_quadrature` in blocks of whole station cells of about
    ``max_points`` points, so that memory stays bounded whatever the volume's size.

    ``counts`` : Gauss points per cell (axial, radial, angular): one triple for all, (n_cells, 3),
    or zones from :func:`quadrature_counts`.

    Yields dicts with ``points`` (q, 3) [m], ``weights`` (q,) [m3], ``s_values`` (n,) and
    ``s_index`` (q,) (each point's station arc length is ``s_values[s_index]``) [m],
    ``s_segment`` (n,) the segment of each station value, ``segment`` (q,), ``jacobian_range``
    (min, max) of the block's oriented Jacobians and ``cell_bounds`` (lo, hi), each (cells, 3)
    [m]: a box around each of the block's cells (every point is a convex combination of its
    cell's ring vertices and centres, so the boxes hold the block's points).
    """
    V, C, st, cell_seg = _station_cells(surface)
    n_cells, m = V.shape[0] - 1, V.shape[1]
    zones = _zones(counts, n_cells)
    ends = np.concatenate([zones[:, 1:, 0], np.ones((n_cells, 1))], axis=1)  # each zone's outer fraction
    # orientation of the blend from one centre point per cell (the rings' winding fixes it)
    _, J1, _, _ = _cell_rule(V, C, st, np.arange(n_cells), (1, 1, 1))
    sign = np.sign(np.median(J1[J1 != 0])) if np.any(J1 != 0) else 1.0
    per_cell = m * zones[:, :, 1:].prod(axis=2).sum(axis=1)
    from fishbeam.fluid.ibamr import _volume_kernels  # numba: loaded with the first control volume

    V, C = np.ascontiguousarray(V, float), np.ascontiguousarray(C, float)
    start = 0
    while start < n_cells:
        stop = start + 1
        while stop < n_cells and per_cell[start : stop + 1].sum() <= max_points:
            stop += 1
        cells = np.arange(start, stop)
        n_points = int(per_cell[start:stop].sum())
        points, weights, station = np.empty((n_points, 3)), np.empty(n_points), np.empty(n_points, np.int64)
        sv, sseg, jmin, jmax = [], [], np.inf, -np.inf
        q = offset = 0
        for z in range(zones.shape[1]):
            zc = zones[cells, z, 1:].astype(int)
            for c in np.unique(zc[zc.min(axis=1) > 0], axis=0):
                k = cells[np.all(zc == c, axis=1)]
                n = k.size * m * int(np.prod(c))
                lo, hi = _volume_kernels.cell_rule(
                    (V, C), k, _gauss_rule(tuple(c)), (zones[k, z, 0], ends[k, z]), float(sign),
                    (points[q : q + n], weights[q : q + n], station[q : q + n]),
                )  # fmt: skip
                station[q : q + n] += offset
                jmin, jmax = min(jmin, lo), max(jmax, hi)
                gs = gauss_legendre(int(c[0]))[0]  # the axial stations' arc lengths
                sv.append(((1 - gs)[None, :] * st[k][:, None] + gs[None, :] * st[k + 1][:, None]).ravel())
                sseg.append(np.repeat(cell_seg[k], c[0]))
                offset += k.size * c[0]
                q += n
        s_segment = np.concatenate(sseg)
        corners = np.concatenate(
            [V[start:stop], V[start + 1 : stop + 1], C[start:stop, None], C[start + 1 : stop + 1, None]], 1
        )
        yield {
            "points": points,
            "weights": weights,
            "s_values": np.concatenate(sv),
            "s_index": station,
            "s_segment": s_segment,
            "segment": s_segment[station],
            "jacobian_range": (jmin, jmax),
            "cell_bounds": _padded_boxes(corners),
        }
        start = stop


def _padded_boxes(corners):
    """Boxes ``(lo, hi)`` around each row of ``corners`` (cells, k, 3), widened by 1e-9 of their
    size (the points are convex combinations of the corners in exact arithmetic; the margin
    covers the rounding of computed ones)."""
    lo, hi = corners.min(axis=1), corners.max(axis=1)
    pad = 1e-9 * (hi - lo).max(axis=1, keepdims=True)
    return lo - pad, hi + pad


def _gauss_rule(counts):
    """Nodes and weights ``(gs, gr, gp, ws, wr, wp)`` of the rule of ``counts`` (axial, radial,
    angular) for :func:`fishbeam.fluid.ibamr._volume_kernels.cell_rule`."""
    (gs, ws), (gr, wr), (gp, wp) = (gauss_legendre(int(n)) for n in counts)
    return gs, gr, gp, ws, wr, wp


def enclosed_quadrature(surface, n_axial=2, n_radial=4, n_angular=2, counts=None):
    """Quadrature of the volume inside an offset body surface, station by station.

    Between consecutive stations ``k`` and ``k + 1`` (cap rings included; the flat end faces
    close it) the enclosed volume is the blend

        X(sigma, r, psi) = (1 - sigma) P_k(r, psi) + sigma P_k+1(r, psi),
        P_k(r, psi) = c_k + r (V_k(psi) - c_k),

    ``c_k`` the point the station's ring is star-shaped about (its centreline point), ``V_k(psi)`` the
    surface's vertex ring, linear between vertices. Its outer boundary (r = 1) is the mesh's own
    quadrilaterals, so the volume is the mesh's up to their non-planarity. Gauss-Legendre rules
    of ``n_axial``, ``n_radial`` and ``n_angular`` points per cell in (sigma, r, psi), or per cell
    ``counts`` ((n_cells, 3), or the zones of :func:`quadrature_counts`); the Jacobian is exact for
    the blend.
    Large volumes: iterate over :func:`quadrature_blocks` instead, which holds one block at a time.

    Returns
    -------
    dict with ``points`` (Q, 3) [m], ``weights`` (Q,) [m3], ``s_values`` and ``s_index`` (the
    station arc length of each point is ``s_values[s_index]`` [m], end values for the caps),
    ``s_segment``, ``segment`` (Q,) and ``min_jacobian_ratio``, the smallest over the largest Jacobian (negative
    where the blend folds over itself: an offset larger than the centreline's radius of curvature).
    """
    counts = (n_axial, n_radial, n_angular) if counts is None else counts
    (b,) = quadrature_blocks(surface, counts, max_points=np.inf)
    b["min_jacobian_ratio"] = jacobian_ratio([b["jacobian_range"]])
    return b


def jacobian_ratio(ranges):
    """Smallest over largest oriented Jacobian, from the (min, max) of a quadrature's blocks
    (< 0: folded)."""
    jmin = min(r[0] for r in ranges)
    jmax = max(r[1] for r in ranges)
    return jmin / jmax if jmax > 0 else 0.0


def annulus_quadrature(surface, n_angular=2, n_radial=3):
    """Gauss points of the annular faces between the skin and the offset surface at the interior
    segment edges: the faces through which a segment's shell of fluid meets its neighbours'.

    Each face is the part outside the skin of the ruled surface the enclosed-volume quadrature
    cuts its segments with: ``X(r, psi) = c + r (V(psi) - c)``, ``c`` the edge's centreline point
    and ``V(psi)`` its ring of surface vertices, linear between vertices (the cells' ``sigma = 0``
    face, :func:`_cell_rule`). The skin is met where the ray's components in the section's plane
    reach the skin ellipse: ``r_skin = 1 / sqrt((a / w)^2 + (b / h)^2)``; ``r`` runs from there to 1
    (``n_radial`` Gauss points), ``psi`` over each vertex interval (``n_angular``).

    Returns
    -------
    dict with ``points`` (q, 3) [m], ``area`` (q, 3) area vectors [m2] pointing along +s (from
    the segment before the edge into the one after it), ``edge`` (q,) the edge's index (1 ..
    n_seg - 1), ``ring``, ``vertex`` (q,) and ``psi``, ``r`` (q,) to place each point on the
    moving surface (:func:`annulus_velocity`).
    """
    n_seg = surface.segment_edges.size - 1
    edges = np.arange(1, n_seg)
    rings = surface.edge_rings[edges]
    V, c = surface.rings[rings], surface.ring_centres[rings]  # (E, m, 3), (E, 3)
    axes, semi = surface.edge_axes[edges], surface.edge_semi_axes[edges]
    e = np.roll(V, -1, axis=1) - V  # (E, m, 3)
    gp, wp = gauss_legendre(n_angular)
    gr, wr = gauss_legendre(n_radial)
    Vp = V[:, :, None] + gp[None, None, :, None] * e[:, :, None]  # (E, m, na, 3)
    rel = Vp - c[:, None, None]
    r_skin = _skin_fraction(rel, axes, semi)  # (E, m, na)
    r = r_skin[..., None] + (1 - r_skin)[..., None] * gr  # (E, m, na, nr)
    X = c[:, None, None, None] + r[..., None] * rel[:, :, :, None]
    # dX/dr x dX/dpsi = (V(psi) - c) x r e, over the unit square of (r, psi)
    g = np.cross(rel, e[:, :, None])  # (E, m, na, 3)
    tangent = np.cross(axes[:, 0], axes[:, 1])  # the section plane's normal, turned to point along +s
    ahead = surface.ring_centres[rings + 1] - c
    tangent *= np.where(np.einsum("ei,ei->e", tangent, ahead) < 0, -1.0, 1.0)[:, None]
    sign = np.sign(np.einsum("ejpi,ei->e", g, tangent))  # the rings' winding
    weight = ((1 - r_skin)[..., None] * r) * (wp[:, None] * wr[None, :])  # (E, m, na, nr)
    area = (sign[:, None, None, None, None] * weight[..., None]) * g[:, :, :, None]
    shape = X.shape[:-1]
    idx = np.indices(shape)
    return {
        "points": X.reshape(-1, 3),
        "area": area.reshape(-1, 3),
        "edge": edges[idx[0]].ravel(),
        "ring": rings[idx[0]].ravel(),
        "vertex": idx[1].ravel(),
        "psi": np.broadcast_to(gp[None, None, :, None], shape).ravel(),
        "r": r.ravel(),
    }


def _skin_fraction(rel, axes, semi):
    """Where rays ``c + r rel`` (E, ..., 3) from each edge's centreline point meet the skin ellipse
    of semi-axes ``semi`` (E, 2) along ``axes`` (E, 2, 3), from their in-plane components (0 where
    the section has no extent in the ray's direction)."""
    extra = (None,) * (rel.ndim - 2)
    a = np.einsum("e...i,ei->e...", rel, axes[:, 0])
    b = np.einsum("e...i,ei->e...", rel, axes[:, 1])
    w, h = semi[(slice(None), 0) + extra], semi[(slice(None), 1) + extra]
    w, h = np.broadcast_to(w, a.shape), np.broadcast_to(h, b.shape)
    qa = np.divide(a, w, out=np.full_like(a, np.inf), where=w > 0)
    qb = np.divide(b, h, out=np.full_like(b, np.inf), where=h > 0)
    q = np.sqrt(qa**2 + qb**2)
    return np.clip(np.divide(1.0, q, out=np.zeros_like(q), where=q > 0), 0.0, 1.0)


def annulus_counts(surface, points_per_cell, finest):
    """Gauss points (angular per vertex interval, radial) of :func:`annulus_quadrature` for
    ``points_per_cell`` per finest grid cell ``finest`` [m] along each direction (at least 2
    each), from the longest vertex interval and the deepest annulus of the interior edges."""
    edges = surface.edge_rings[1:-1]
    if edges.size == 0:
        return 2, 2
    V, c = surface.rings[edges], surface.ring_centres[edges]
    rel = V - c[:, None]
    skin = _skin_fraction(rel, surface.edge_axes[1:-1], surface.edge_semi_axes[1:-1])
    depth = (1 - skin) * np.linalg.norm(rel, axis=2)
    interval = np.linalg.norm(np.roll(V, -1, axis=1) - V, axis=2)

    def n(size):
        return int(max(2, np.ceil(points_per_cell * size / finest - 0.05 * points_per_cell)))

    return n(interval.max()), n(depth.max())
