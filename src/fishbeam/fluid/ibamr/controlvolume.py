"""Forces on the body from traction on an offset surface: the moving control volume.

On immersed-boundary output the fluid between the skin and the offset surface ``S`` (the
shell) moves and accelerates with the body, so the traction integrated over ``S`` (S1-S3) is not
the force of the fluid on the body. The momentum balance of the shell gives it (Nangia et al.
2017, J. Comput. Phys. 347, applied here to the body-conforming volume inside ``S`` cut into the
same segments as the faces):

    F_body = F_S - Flux_S + F_annulus - d/dt (P_inside - P_body)

* ``F_S``: traction over ``S`` (:mod:`fishbeam.fluid.ibamr.traction`);
* ``F_annulus``: per segment, the stress and momentum the segment's shell gets from its
  neighbours through the annular faces between the skin and ``S`` at the segment's edges (zero
  over the whole body; the gather, :func:`fishbeam.fluid.ibamr.gather.gather_ibamr`, adds it);
* ``Flux_S = oint rho u ((u - u_S) . n) dA``: momentum carried through ``S``, which moves with
  the body at ``u_S`` (:func:`momentum_flux`);
* ``P_inside = int rho u dV``: the Eulerian momentum of everything inside ``S``, body region
  included (the immersed-boundary interior moves with the body; :func:`enclosed_quadrature`,
  :func:`enclosed_momentum`);
* ``P_body = int rho_b A v ds``: the body's own momentum from kinematics and morphology
  (:func:`body_momentum`).

The in-plane moment per unit length balances the same way, with angular momentum about the
centreline point of each station (the station of a point inside ``S`` is that of the surface
cell it lies in) and the transport term of those moving reference points:

    m_body = m_S - Flux_m - d/dt (L_inside - L_body) - (T_inside - T_body),
    L = int (x - c) x rho u . z dV,   T = int (v_c,perp x rho u) . z dV,

``v_c,perp`` the part of the station's velocity normal to the centreline (moving along the
centreline does not move the station's reference point relative to space), ``L_body = rho I w``
per unit length (``w`` the section's rate of rotation in the plane), ``T_body = rho A v_c,perp
x v_c``.

Per segment, the stresses on the cut planes between neighbouring segments are not known; they
cancel in the sum over the body, so totals are exact and the distribution carries only those
cut-face terms. Time derivatives are taken across dumps (:func:`time_rate`), after the per-dump
integrals of every chunk have been gathered.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import make_interp_spline

from fishbeam.io import InputError

__all__ = [
    "enclosed_quadrature",
    "quadrature_blocks",
    "quadrature_counts",
    "station_cell_sizes",
    "jacobian_ratio",
    "enclosed_momentum",
    "momentum_flux",
    "body_momentum",
    "segment_integrals",
    "surface_velocity",
    "surface_motion",
    "annulus_quadrature",
    "annulus_counts",
    "annulus_velocity",
    "annulus_exchange",
    "section_rotation_rate",
    "time_rate",
]


def _gauss(n):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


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
    gs, ws = _gauss(counts[0])
    gr, wr = _gauss(counts[1])
    gp, wp = _gauss(counts[2])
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
    ``s_segment`` (n,) the segment of each station value, ``segment`` (q,) and ``jacobian_range``
    (min, max) of the block's oriented Jacobians.
    """
    V, C, st, cell_seg = _station_cells(surface)
    n_cells, m = V.shape[0] - 1, V.shape[1]
    zones = _zones(counts, n_cells)
    ends = np.concatenate([zones[:, 1:, 0], np.ones((n_cells, 1))], axis=1)  # each zone's outer fraction
    # orientation of the blend from one centre point per cell (the rings' winding fixes it)
    _, J1, _, _ = _cell_rule(V, C, st, np.arange(n_cells), (1, 1, 1))
    sign = np.sign(np.median(J1[J1 != 0])) if np.any(J1 != 0) else 1.0
    per_cell = m * zones[:, :, 1:].prod(axis=2).sum(axis=1)
    start = 0
    while start < n_cells:
        stop = start + 1
        while stop < n_cells and per_cell[start : stop + 1].sum() <= max_points:
            stop += 1
        pts, wts, sv, si, sseg, seg, jmin, jmax = [], [], [], [], [], [], np.inf, -np.inf
        offset = 0
        cells = np.arange(start, stop)
        for z in range(zones.shape[1]):
            zc = zones[cells, z, 1:].astype(int)
            for c in np.unique(zc[zc.min(axis=1) > 0], axis=0):
                k = cells[np.all(zc == c, axis=1)]
                X, J, W, s_axial = _cell_rule(V, C, st, k, tuple(c), zones[k, z, 0], r1=ends[k, z])
                J = J * sign
                jmin, jmax = min(jmin, float(J.min())), max(jmax, float(J.max()))
                pts.append(X.reshape(-1, 3))
                wts.append((J * W).ravel())
                axial = np.arange(k.size)[:, None, None, None, None] * c[0] + np.arange(c[0])[:, None, None]
                si.append(np.broadcast_to(offset + axial, J.shape).ravel())
                sv.append(s_axial.ravel())
                sseg.append(np.repeat(cell_seg[k], c[0]))
                offset += s_axial.size
                seg.append(np.broadcast_to(cell_seg[k][:, None, None, None, None], J.shape).ravel())
        yield {
            "points": np.concatenate(pts),
            "weights": np.concatenate(wts),
            "s_values": np.concatenate(sv),
            "s_index": np.concatenate(si),
            "s_segment": np.concatenate(sseg),
            "segment": np.concatenate(seg),
            "jacobian_range": (jmin, jmax),
        }
        start = stop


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


def _segment_sum(values, segment, n_seg):
    values = np.asarray(values, float)
    flat = values.reshape(values.shape[0], -1)
    out = np.stack([np.bincount(segment, weights=flat[:, k], minlength=n_seg) for k in range(flat.shape[1])], axis=1)
    return out.reshape((n_seg,) + values.shape[1:])


def enclosed_momentum(quad, velocity, *, rho, stations, normal, n_seg):
    """Eulerian momentum inside the surface, per segment.

    Parameters
    ----------
    quad : from :func:`enclosed_quadrature`, or one block of :func:`quadrature_blocks` (its
        ``s_values``, ``s_index`` and ``s_segment`` give every point's station)
    velocity : (Q, 3) fluid velocity at the quadrature points [m s-1]
    rho : fluid density [kg m-3]
    stations : (centre, velocity, tangent), callables s -> (n, 3): the centreline point, its
        velocity and the unit tangent at arc length s
    normal : (3,) deformation-plane normal
    n_seg : number of segments

    Returns
    -------
    (P, L, T) : momentum (n_seg, 3) [kg m s-1], angular momentum about the stations' centreline
    points (n_seg,) [kg m2 s-1] and the transport term of those moving points (n_seg,) [N m],
    see the module docstring.
    """
    station_centre, station_velocity, station_tangent = stations
    mom = rho * velocity * quad["weights"][:, None]
    seg = quad["segment"]
    # the station functions at the few distinct stations, not per point
    sv, si, s_seg = quad["s_values"], quad["s_index"], quad["s_segment"]
    # (a x mom) . n = a . (mom x n): one cross product per point
    q = np.cross(mom, normal)
    arm = quad["points"] - station_centre(sv)[si]  # about the station's point (no cancellation far from 0)
    vc = station_velocity(sv)
    tan = station_tangent(sv)
    vperp = vc - np.sum(vc * tan, axis=1, keepdims=True) * tan
    q_station = np.stack([np.bincount(si, weights=q[:, k], minlength=sv.size) for k in range(3)], axis=1)
    P = _segment_sum(mom, seg, n_seg)
    L = np.bincount(seg, weights=np.einsum("ij,ij->i", arm, q), minlength=n_seg)
    T = np.bincount(s_seg, weights=np.einsum("ij,ij->i", vperp, q_station), minlength=n_seg)
    return P, L, T


def momentum_flux(surface, velocity, surface_velocity_, rho):
    """Momentum carried out through the moving surface, per segment.

    ``oint rho u ((u - u_S) . n) dA`` over each segment's faces (n_seg, 3) [N], and its moment
    about the faces' centreline points along the plane normal (n_seg,) [N m].
    """
    mesh = surface.mesh
    rel = np.sum((velocity - surface_velocity_) * mesh.face_normals, axis=1)
    flux = rho * velocity * (rel * mesh.area_faces)[:, None]
    n_seg = surface.segment_edges.size - 1
    arm = mesh.triangles_center - surface.centreline(surface.face_s)
    return (
        _segment_sum(flux, surface.face_segment, n_seg),
        _segment_sum(np.cross(arm, flux) @ surface.normal, surface.face_segment, n_seg),
    )


def surface_motion(build, t, dt, faces=None):
    """Velocities of a surface that moves with the body [m s-1]: of every face centre (F, 3), of
    every ring vertex (n_rings, m, 3) and of every ring centre (n_rings, 3).

    ``build(t)`` returns the surface at time ``t`` (same topology at every time; its mesh is not
    needed: the vertices are its rings and end points, as :func:`fishbeam.fluid.ibamr.surface.body_surface`
    lays them out) and ``faces`` (F, 3) the mesh's faces (default: ``build(t)``'s). The velocities
    are central differences over ``t +- dt``, which follow the mesh's own motion (translation,
    rotation and deformation of the sections) to O(dt^2); a face centre's is the mean of its
    vertices' (the centre is their mean).
    """
    if faces is None:
        faces = build(t).mesh.faces
    ahead, behind = build(t + dt), build(t - dt)

    def rate(a, b):
        return (a - b) / (2 * dt)

    vertex = rate(*(np.concatenate([x.rings.reshape(-1, 3), x.end_points]) for x in (ahead, behind)))
    return vertex[faces].mean(axis=1), rate(ahead.rings, behind.rings), rate(ahead.ring_centres, behind.ring_centres)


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
    gp, wp = _gauss(n_angular)
    gr, wr = _gauss(n_radial)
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


def annulus_velocity(quad, ring_velocity, centre_velocity):
    """Velocity of the annular faces' points as the surface moves (:func:`surface_motion`) [m s-1]."""
    ring, j, psi, r = quad["ring"], quad["vertex"], quad["psi"][:, None], quad["r"][:, None]
    m = ring_velocity.shape[1]
    v_psi = (1 - psi) * ring_velocity[ring, j] + psi * ring_velocity[ring, (j + 1) % m]
    v_c = centre_velocity[ring]
    return v_c + r * (v_psi - v_c)


def annulus_exchange(quad, traction_area, velocity, face_velocity, *, rho, centres, normal, n_seg):
    """Force and in-plane moment each segment's shell gets through its two annular faces [N], [N m].

    ``traction_area`` (q, 3): ``sigma . dA`` at the faces' points (pressure and viscous stress times
    the area vectors of :func:`annulus_quadrature`, which point along +s) [N]; ``velocity`` and
    ``face_velocity`` (q, 3) [m s-1]. Through each face the segment before it gets the stress
    ``int sigma . dA`` minus the momentum it loses, ``int rho u ((u - u_face) . dA)``; the segment
    after it gets the opposite, so the sum over the body is zero. Moments are about each edge's
    centreline point ``centres`` (n_seg + 1, 3), in the plane of normal ``normal``.

    Returns (n_seg, 3) forces and (n_seg,) moments.
    """
    rel = np.sum((velocity - face_velocity) * quad["area"], axis=1)
    per_point = traction_area - rho * velocity * rel[:, None]
    edge = quad["edge"]
    arm = quad["points"] - centres[edge]
    A = _segment_sum(per_point, edge, n_seg + 1)  # through every edge (none at the two ends)
    M = _segment_sum(np.cross(arm, per_point) @ normal, edge, n_seg + 1)
    return A[1:] - A[:-1], M[1:] - M[:-1]


def surface_velocity(build, t, dt):
    """Velocity of every face centre of a surface that moves with the body [m s-1]: the first of
    :func:`surface_motion`'s velocities."""
    return surface_motion(build, t, dt)[0]


def segment_integrals(values, s, edges):
    """Exact integrals over each segment of the piecewise-linear interpolant of ``values``.

    Parameters
    ----------
    values : (ns, ...) samples at arc lengths ``s`` (ns,)
    edges : (n_seg + 1,) segment edges inside [s[0], s[-1]]

    Returns
    -------
    (n_seg, ...) integrals [values' unit x m].
    """
    s = np.asarray(s, float)
    grid = np.union1d(s, edges)
    flat = np.asarray(values, float).reshape(s.size, -1)
    on_grid = np.stack([np.interp(grid, s, flat[:, k]) for k in range(flat.shape[1])], axis=1)
    cum = np.concatenate(
        [np.zeros((1, flat.shape[1])), np.cumsum(0.5 * (on_grid[1:] + on_grid[:-1]) * np.diff(grid)[:, None], axis=0)]
    )
    at_edges = np.stack([np.interp(edges, grid, cum[:, k]) for k in range(flat.shape[1])], axis=1)
    return np.diff(at_edges, axis=0).reshape((len(edges) - 1,) + np.shape(values)[1:])


def section_rotation_rate(centreline, velocity, s, normal):
    """In-plane rate of rotation of the sections (ns,) [s-1]: ``(t x dv/ds) . z / |dx/ds|``."""
    k = 3 if s.size > 3 else 1
    dx = make_interp_spline(s, centreline, k=k, axis=0).derivative()(s)
    dv = make_interp_spline(s, velocity, k=k, axis=0).derivative()(s)
    stretch = np.linalg.norm(dx, axis=1)
    tan = dx / stretch[:, None]
    return (np.cross(tan, dv) @ normal) / stretch


def body_momentum(centreline, velocity, s, rho_A, rho_I, normal, *, edges):
    """The body's own momentum per segment from kinematics and morphology.

    Returns ``(P, L, T)`` like :func:`enclosed_momentum`: ``int rho A v ds`` (n_seg, 3),
    ``int rho I w ds`` (n_seg,) and ``int rho A (v_perp x v) . z ds`` (n_seg,).
    """
    k = 3 if s.size > 3 else 1
    dx = make_interp_spline(s, centreline, k=k, axis=0).derivative()(s)
    tan = dx / np.linalg.norm(dx, axis=1, keepdims=True)
    vperp = velocity - np.sum(velocity * tan, axis=1, keepdims=True) * tan
    omega = section_rotation_rate(centreline, velocity, s, normal)
    P = segment_integrals(rho_A[:, None] * velocity, s, edges)
    L = segment_integrals(rho_I * omega, s, edges)
    T = segment_integrals(rho_A * (np.cross(vperp, velocity) @ normal), s, edges)
    return P, L, T


def three_point(t, i):
    """Weights of the second-order derivative at ``t[i]`` from three neighbouring times: central
    inside, one-sided at the ends (``len(t) >= 3``). Returns (i0, weights (3,)) for ``t[i0 : i0 + 3]``."""
    t = np.asarray(t, float)
    i0 = min(max(i - 1, 0), t.size - 3)
    x = t[i0 : i0 + 3]
    c = np.empty(3)
    for a in range(3):
        others = [b for b in range(3) if b != a]
        c[a] = sum(np.prod([t[i] - x[o] for o in others if o != q]) for q in others) / np.prod(
            [x[a] - x[o] for o in others]
        )
    return i0, c


def time_rate(values, t):
    """Time derivative of per-dump values across dumps, second order where neighbours allow.

    Interior dumps: the three-point central formula on the (possibly uneven) dump times; the
    first and last dump: the three-point one-sided formula (second order); with only two dumps,
    the two-point difference (first order).

    Parameters
    ----------
    values : (nt, ...) ; t : (nt,) strictly increasing times [s]

    Returns
    -------
    (rate (nt, ...), schemes (nt,) list of str naming the formula used at each time)
    """
    v = np.asarray(values, float)
    t = np.asarray(t, float)
    nt = t.size
    if nt < 2:
        raise InputError(
            "the control-volume correction differentiates the enclosed momentum across dumps: "
            f"it needs at least 2 dumps, got {nt}"
        )
    if np.any(np.diff(t) <= 0):
        raise InputError("dump times must be strictly increasing")
    if nt == 2:
        d = (v[1] - v[0]) / (t[1] - t[0])
        return np.stack([d, d]), ["forward2", "backward2"]

    # numpy's second-order gradient on uneven steps is exactly these three-point formulas
    schemes = ["forward3"] + ["central3"] * (nt - 2) + ["backward3"]
    return np.gradient(v, t, axis=0, edge_order=2), schemes
