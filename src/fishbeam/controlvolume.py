"""Forces on the body from traction on an offset surface: the moving control volume.

On immersed-boundary output the fluid between the skin and the offset surface ``S`` (the
shell) moves and accelerates with the body, so the traction integrated over ``S`` (S1-S3) is not
the force of the fluid on the body. The momentum balance of the shell gives it (Nangia et al.
2017, J. Comput. Phys. 347, applied here to the body-conforming volume inside ``S`` cut into the
same segments as the faces):

    F_body = F_S - Flux_S - d/dt (P_inside - P_body)

* ``F_S``: traction over ``S`` (:mod:`fishbeam.traction`);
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

from .io import InputError

__all__ = [
    "enclosed_quadrature",
    "enclosed_momentum",
    "momentum_flux",
    "body_momentum",
    "segment_integrals",
    "surface_velocity",
    "section_rotation_rate",
    "time_rate",
]


def _gauss(n):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def enclosed_quadrature(surface, n_axial=2, n_radial=4, n_angular=2):
    """Quadrature of the volume inside an offset body surface, station by station.

    Between consecutive stations ``k`` and ``k + 1`` (cap rings included; the flat end faces
    close it) the enclosed volume is the blend

        X(sigma, r, psi) = (1 - sigma) P_k(r, psi) + sigma P_k+1(r, psi),
        P_k(r, psi) = c_k + r (V_k(psi) - c_k),

    ``c_k`` the point the station's ring is star-shaped about (its centreline point), ``V_k(psi)`` the
    surface's vertex ring, linear between vertices. Its outer boundary (r = 1) is the mesh's own
    quadrilaterals, so the volume is the mesh's up to their non-planarity. Gauss-Legendre rules
    of ``n_axial``, ``n_radial`` and ``n_angular`` points per cell in (sigma, r, psi); the
    Jacobian is exact for the blend.

    Returns
    -------
    dict with ``points`` (Q, 3) [m], ``weights`` (Q,) [m3], ``s`` (Q,) the station arc length of
    each point [m] (end values for the caps), ``segment`` (Q,) and ``min_jacobian_ratio``, the
    smallest over the largest Jacobian (negative where the blend folds over itself: an offset
    larger than the centreline's radius of curvature).
    """
    rings = surface.rings
    if rings is None:
        raise ValueError("the surface carries no station rings (built by fishbeam.surface.body_surface)")
    n_rings, m, _ = rings.shape
    end0, end1 = surface.end_points
    V = np.concatenate([np.repeat(end0[None, None], m, axis=1), rings, np.repeat(end1[None, None], m, axis=1)])
    C = np.concatenate([end0[None], surface.ring_centres, end1[None]])
    st = np.concatenate([[surface.ring_s[0]], surface.ring_s, [surface.ring_s[-1]]])
    n_seg = surface.segment_edges.size - 1
    cell_seg = np.concatenate([[0], surface.ring_segment, [n_seg - 1]])
    gs, ws = _gauss(n_axial)
    gr, wr = _gauss(n_radial)
    gp, wp = _gauss(n_angular)
    S, R, Pp = np.meshgrid(gs, gr, gp, indexing="ij")
    W = (ws[:, None, None] * wr[None, :, None] * wp[None, None, :]).ravel()
    S, R, Pp = S.ravel(), R.ravel(), Pp.ravel()  # (g,)
    k = np.arange(V.shape[0] - 1)
    j = np.arange(m)
    jn = (j + 1) % m
    # (cells k, j, g, 3)
    Vk = V[k][:, j, None, :] * (1 - Pp)[None, None, :, None] + V[k][:, jn, None, :] * Pp[None, None, :, None]
    Vk1 = V[k + 1][:, j, None, :] * (1 - Pp)[None, None, :, None] + V[k + 1][:, jn, None, :] * Pp[None, None, :, None]
    Ck, Ck1 = C[k][:, None, None, :], C[k + 1][:, None, None, :]
    r = R[None, None, :, None]
    sg = S[None, None, :, None]
    Pk = Ck + r * (Vk - Ck)
    Pk1 = Ck1 + r * (Vk1 - Ck1)
    X = (1 - sg) * Pk + sg * Pk1
    X_s = Pk1 - Pk
    X_r = (1 - sg) * (Vk - Ck) + sg * (Vk1 - Ck1)
    dVk = (V[k][:, jn] - V[k][:, j])[:, :, None, :]
    dVk1 = (V[k + 1][:, jn] - V[k + 1][:, j])[:, :, None, :]
    X_p = r * ((1 - sg) * dVk + sg * dVk1)
    J = np.einsum("...i,...i->...", X_s, np.cross(X_r, X_p))
    sign = np.sign(np.median(J))
    J = J * sign
    jmax = float(J.max())
    s_pt = (1 - S)[None, :] * st[k][:, None] + S[None, :] * st[k + 1][:, None]  # (k, g)
    s_pt = np.broadcast_to(s_pt[:, None, :], J.shape)
    seg = np.broadcast_to(cell_seg[:, None, None], J.shape)
    return {
        "points": X.reshape(-1, 3),
        "weights": (J * W[None, None, :]).ravel(),
        "s": np.ascontiguousarray(s_pt).ravel(),
        "segment": np.ascontiguousarray(seg).ravel(),
        "min_jacobian_ratio": float(J.min()) / jmax if jmax > 0 else 0.0,
    }


def _segment_sum(values, segment, n_seg):
    out = np.zeros((n_seg,) + values.shape[1:])
    np.add.at(out, segment, values)
    return out


def enclosed_momentum(quad, velocity, rho, station_centre, station_velocity, station_tangent, normal, n_seg):
    """Eulerian momentum inside the surface, per segment.

    Parameters
    ----------
    quad : from :func:`enclosed_quadrature`
    velocity : (Q, 3) fluid velocity at the quadrature points [m s-1]
    rho : fluid density [kg m-3]
    station_centre, station_velocity, station_tangent : callables s -> (n, 3): centreline point,
        its velocity and the unit tangent at arc length s
    normal : (3,) deformation-plane normal
    n_seg : number of segments

    Returns
    -------
    (P, L, T) : momentum (n_seg, 3) [kg m s-1], angular momentum about the stations' centreline
    points (n_seg,) [kg m2 s-1] and the transport term of those moving points (n_seg,) [N m],
    see the module docstring.
    """
    w = quad["weights"]
    mom = rho * velocity * w[:, None]
    s = quad["s"]
    arm = quad["points"] - station_centre(s)
    vc = station_velocity(s)
    tan = station_tangent(s)
    vperp = vc - np.sum(vc * tan, axis=1, keepdims=True) * tan
    P = _segment_sum(mom, quad["segment"], n_seg)
    L = _segment_sum(np.cross(arm, mom) @ normal, quad["segment"], n_seg)
    T = _segment_sum(np.cross(vperp, mom) @ normal, quad["segment"], n_seg)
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


def surface_velocity(build, t, dt):
    """Velocity of every face centre of a surface that moves with the body [m s-1].

    ``build(t)`` returns the surface at time ``t`` (same topology at every time); the velocity
    is the central difference over ``t +- dt`` of its face centres, which follows the mesh's
    own motion (translation, rotation and deformation of the sections) to O(dt^2).
    """
    ahead = build(t + dt).mesh.triangles_center
    behind = build(t - dt).mesh.triangles_center
    return (ahead - behind) / (2 * dt)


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


def body_momentum(centreline, velocity, s, rho_A, rho_I, normal, edges):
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

    def three(i0, at):
        """Derivative at t[at] of the parabola through dumps i0, i0 + 1, i0 + 2."""
        x = t[i0 : i0 + 3]
        c = np.empty(3)
        for a in range(3):
            others = [b for b in range(3) if b != a]
            c[a] = sum(np.prod([t[at] - x[o] for o in others if o != q]) for q in others) / np.prod(
                [x[a] - x[o] for o in others]
            )
        return np.tensordot(c, v[i0 : i0 + 3], axes=1)

    out = np.empty_like(v)
    schemes = []
    for i in range(nt):
        i0 = min(max(i - 1, 0), nt - 3)
        out[i] = three(i0, i)
        schemes.append("forward3" if i == 0 else "backward3" if i == nt - 1 else "central3")
    return out, schemes
