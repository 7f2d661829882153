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

from fishbeam.fluid.ibamr.quadrature import (
    annulus_counts,
    annulus_quadrature,
    enclosed_quadrature,
    jacobian_ratio,
    quadrature_blocks,
    quadrature_counts,
    station_cell_sizes,
)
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
    from fishbeam.fluid.ibamr import _volume_kernels  # numba: loaded with the first control volume

    station_centre, station_velocity, station_tangent = stations
    # the station functions at the few distinct stations, not per point
    sv, si, s_seg = quad["s_values"], quad["s_index"], quad["s_segment"]
    normal = np.asarray(normal, float)
    # per point m = rho u w and (x - c) . (m x n), about the station's point (no cancellation far
    # from 0); per station the sum of m x n, for the transport term
    points = (
        np.ascontiguousarray(quad["points"], float),
        np.ascontiguousarray(quad["weights"], float),
        np.ascontiguousarray(quad["segment"], np.int64),
        np.ascontiguousarray(si, np.int64),
    )
    anchor = np.ascontiguousarray(station_centre(sv), float)
    sizes = (int(n_seg), int(sv.size))
    P, L, q_station = _volume_kernels.enclosed_sums(
        points, np.ascontiguousarray(velocity, float), anchor, normal, float(rho), sizes
    )
    vc = station_velocity(sv)
    tan = station_tangent(sv)
    vperp = vc - np.sum(vc * tan, axis=1, keepdims=True) * tan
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
