"""The body surface: a closed triangulated mesh from the centreline and elliptical sections,
offset outward from the skin (spec section 1, section 6.1).

Rings of ``points_per_ring`` vertices are placed at stations along the body. Without an offset
each ring is the section ellipse (full width ``w`` in the deformation plane, height ``h`` along
the plane normal) in the plane perpendicular to the centreline tangent (or sliced along a given
axis), uniform in the ellipse angle. With an offset each ring is the section's offset curve: the
skin points, sampled both uniformly in the ellipse angle and uniformly in the direction of the
section's normal, moved by ``offset`` along the body's surface normal and resampled at equal arc
length (:func:`_offset_rings`), so that the surface stays at the offset where sections are thin
(a tail that tapers to an edge) or vanish (a snout).

The ends are closed by rolling that offset around the end sections' rims: cap rings at
``rim + offset (cos b n_rim + sin b t_end)``, the angle ``b`` running from the rim normal's own
tilt up to the end tangent ``t_end`` (outward), then a flat face. This is the set of points at
distance ``offset`` from the end of the body, whether the end is a point (a section that vanishes),
a line (a tail that keeps its height) or a disc (a blunt snout): no part of the surface comes
closer to the skin than the offset. Without an offset the ends are flat fans.

Every face knows the body segment it belongs to (cap faces belong to the end segments) and its
arc-length position; the stations, their vertex rings and centres describe the enclosed volume
station by station (:mod:`fishbeam.fluid.ibamr.controlvolume` integrates over it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.interpolate import make_interp_spline

# the default mesh of the offset surface (the config's fluid.n_segments, rings_per_segment, points_per_ring)
N_SEGMENTS = 40
RINGS_PER_SEGMENT = 6
POINTS_PER_RING = 48


@dataclass
class BodySurface:
    """Offset surface mesh with its face-to-segment map and its station structure.

    mesh : trimesh.Trimesh (closed, outward normals)
    face_segment : (F,) segment index of every face
    face_s : (F,) arc length of every face (mean of its vertices', clipped to the body) [m]
    segment_edges : (n_seg + 1,) arc-length edges of the segments [m]
    centreline : callable s -> (n, 3) centreline position [m]
    normal : (3,) deformation-plane normal
    rings : (n_rings, points_per_ring, 3) vertex rings from snout to tail (cap rings included) [m]
    ring_centres : (n_rings, 3) the point each ring is star-shaped about [m]
    ring_s : (n_rings,) arc length of each ring (cap rings: 0 or the length) [m]
    ring_segment : (n_rings - 1,) segment of the volume between consecutive rings
    end_points : (2, 3) centres of the flat end faces that close the surface [m]
    edge_rings : (n_seg + 1,) the ring at each segment edge (its centre is the edge's centreline point)
    edge_axes : (n_seg + 1, 2, 3) the section's in-plane axes there (lateral, dorsal)
    edge_semi_axes : (n_seg + 1, 2) the skin section's semi-axes along them [m]
    volume : the volume the mesh encloses [m3] (the mesh's own, :func:`_signed_volume`)
    """

    mesh: trimesh.Trimesh
    face_segment: np.ndarray
    face_s: np.ndarray
    segment_edges: np.ndarray
    centreline: object
    normal: np.ndarray
    rings: np.ndarray = None
    ring_centres: np.ndarray = None
    ring_s: np.ndarray = None
    ring_segment: np.ndarray = None
    end_points: np.ndarray = None
    edge_rings: np.ndarray = None
    edge_axes: np.ndarray = None
    edge_semi_axes: np.ndarray = None
    volume: float = None

    @property
    def segment_centres(self):
        return 0.5 * (self.segment_edges[1:] + self.segment_edges[:-1])


def _signed_volume(verts, faces):
    """Volume enclosed by a closed triangle mesh [m3], positive when its faces wind outward: the
    divergence theorem, ``sum v0 . (v1 x v2) / 6`` over the faces (trimesh's mass properties do
    the same sum with the inertia besides, several times the cost)."""
    v0, v1, v2 = (verts[faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->", v0, np.cross(v1, v2))) / 6.0


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


OVERSAMPLING = 2  # samples of each section's offset curve per output vertex, before resampling


def _offset_rings(c, dc, L, D, w, h, *, sr, offset, m):
    """Vertex rings of the surface at ``offset`` outside the skin, with the skin points and normals
    they come from.

    Each station's section is the ellipse ``c + a L + b D``, ``(a/w)^2 + (b/h)^2 = 1``. Its points
    are sampled twice over, uniformly in the ellipse angle and uniformly in the direction ``psi``
    of the section's own normal (``n2 = cos psi L + sin psi D``, whose skin point is
    ``(w^2 cos psi, h^2 sin psi) / p``, ``p`` the support function): the first resolves long flat
    sides, the second the rounded rims of thin sections, down to a section that is a line or a point.
    Each skin point moves by ``offset`` along the body's surface normal, from the gradient of the
    implicit surface ``g(x; s(x)) = 0`` of the family of section planes:

        n  ~  n2 - tau N,   tau = (n2 . c' - cos psi r . L' - sin psi r . D' + dp/ds) / (c' . N - r . N'),

    ``N = L x D`` the section planes' normal, ``r`` the skin point about ``c``, primes d/ds and
    ``dp/ds`` the rate at which the section's support in the direction ``psi`` grows along the body
    (the taper). The offset curve of each section, ordered by its angle about ``c``, is then
    resampled to ``m`` vertices equally spaced in arc length, starting on the ``+L`` side. Unlike
    vertex normals of the skin mesh, this stays at the offset where a section is thin (a tail that
    tapers to an edge) or vanishes (a snout).

    Returns
    -------
    skin, normals, inplane, rings : (n_stations, m, 3) skin points [m], unit surface normals,
    unit in-plane normals and offset vertices [m]
    """
    from fishbeam.fluid.ibamr import _volume_kernels  # numba: loaded with the first offset surface

    K = OVERSAMPLING * m
    ang = np.linspace(0, 2 * np.pi, K, endpoint=False)
    W, H = w[:, None], h[:, None]
    psi_e = np.where((W > 0) | (H > 0), np.arctan2(W * np.sin(ang), H * np.cos(ang)), ang)
    N = np.cross(L, D)
    N = np.where((np.sum(N * dc, axis=1) < 0)[:, None], -N, N)
    dL, dD, dN = (np.gradient(v, sr, axis=0) for v in (L, D, N))
    frames, rates = (tuple(np.ascontiguousarray(v, float) for v in group) for group in ((c, L, D, N), (dc, dL, dD, dN)))
    semi = (np.ascontiguousarray(w, float), np.ascontiguousarray(h, float))
    values, along_d, along_l = _volume_kernels.offset_samples(
        frames, rates, semi, np.asarray(sr, float), (ang, psi_e), offset
    )
    theta = np.arctan2(along_d, along_l)
    theta = np.where(theta < -1e-9, theta + 2 * np.pi, theta)  # the +L point (round-off either side) first
    order = np.argsort(theta, axis=1, kind="stable")
    out = _volume_kernels.resample_curves(values, order, int(m))
    skin_o, normal_o, inplane_o, ring_o = out[..., 0:3], out[..., 3:6], out[..., 6:9], out[..., 9:12]
    return skin_o, _unit(normal_o), _unit(inplane_o), ring_o


def _cap(rim, rim_normal, centre, t_end, radial, offset, *, n_cap):
    """Cap rings rolled around an end rim: (n_cap, m, 3) vertices and (n_cap, 3) centres."""
    n_perp = rim_normal - (rim_normal @ t_end)[:, None] * t_end
    n_perp = np.where(np.linalg.norm(n_perp, axis=1, keepdims=True) > 1e-9, _unit(n_perp), radial)
    b0 = np.arcsin(np.clip(rim_normal @ t_end, -1.0, 1.0))
    frac = np.arange(1, n_cap + 1) / n_cap
    beta = b0[None, :] + frac[:, None] * (0.5 * np.pi - b0[None, :])  # (n_cap, m)
    dirs = np.cos(beta)[..., None] * n_perp[None] + np.sin(beta)[..., None] * t_end[None, None]
    verts = rim[None] + offset * dirs
    centres = centre[None] + offset * np.sin(frac * 0.5 * np.pi)[:, None] * t_end[None]
    return verts, centres


def section_frames(centreline, normal, s, section_axis=None):
    """The body's sections at arc lengths ``s``: centreline points, unit tangents and the sections'
    in-plane axes (lateral, dorsal), each (n, 3).

    ``centreline`` is a spline of the centreline in s (``scipy.interpolate.BSpline``, world frame
    [m]) and ``normal`` the deformation plane's unit normal. A section is perpendicular to the
    centreline (its dorsal axis the plane normal made perpendicular to the tangent), or, with
    ``section_axis``, sliced along that world direction (its in-plane part; IBAMR's eel).
    """
    c = centreline(s)
    t = _unit(centreline.derivative()(s))
    d = _unit(normal[None] - (t @ normal)[:, None] * t)  # dorsal axis perpendicular to the tangent
    lat = np.cross(d, t)  # lateral axis: in the plane, perpendicular to the tangent
    if section_axis is not None:
        ax = np.asarray(section_axis, float)
        ax = _unit(ax - (ax @ normal) * normal)
        lat = np.where((lat @ ax)[:, None] < 0, -ax, ax)[:, :] * np.ones_like(lat)
        d = np.broadcast_to(normal, lat.shape).copy()
    return c, t, lat, d


def body_surface(
    centreline,
    s,
    width,
    height,
    normal,
    n_segments=N_SEGMENTS,
    *,
    rings_per_segment=RINGS_PER_SEGMENT,
    points_per_ring=POINTS_PER_RING,
    offset=0.0,
    cap_rings=6,
    section_axis=None,
    with_mesh=True,
) -> BodySurface:
    """Build the offset body surface.

    Parameters
    ----------
    centreline : (ns, 3) world positions [m] at arc lengths ``s`` (ns,) [m]
    width, height : (ns,) full section width (in the deformation plane) and height [m]
    normal : (3,) unit normal of the deformation plane (dorsal direction)
    n_segments, rings_per_segment, points_per_ring : mesh resolution
    offset : outward offset of the surface from the skin [m]
    cap_rings : rings of each rolled end cap (with an offset)
    section_axis : (3,) world direction along which the body's sections are sliced, for bodies
        whose sections are not perpendicular to the centreline (IBAMR's eel: slices along its
        body frame's y axis); default perpendicular to the centreline
    with_mesh : build the mesh and its face maps; without (``mesh``, ``face_segment`` and ``face_s``
        None) only the rings, centres and end points: what the surface's motion needs
    """
    s = np.asarray(s, float)
    length = s[-1]
    spl = make_interp_spline(s, np.asarray(centreline, float), k=3)
    dspl = spl.derivative()
    normal = np.asarray(normal, float) / np.linalg.norm(normal)
    n_body = n_segments * rings_per_segment + 1
    sr = np.linspace(0.0, length, n_body)
    c, t, lat, d = section_frames(spl, normal, sr, section_axis)
    w = np.interp(sr, s, width) / 2
    h = np.interp(sr, s, height) / 2
    m = points_per_ring
    j = np.arange(m)
    jn = (j + 1) % m
    seg_body = np.minimum(np.arange(n_body - 1) // rings_per_segment, n_segments - 1)

    def tube_faces(n_rings):
        # per pair of rings r, r + 1: the triangles (a, a2, b), then (b, a2, b2) of every vertex j
        a = np.arange(n_rings - 1)[:, None] * m + j  # (rings - 1, m)
        b = a - j + jn
        pair = np.stack([np.stack([a, a + m, b], -1), np.stack([b, a + m, b + m], -1)], axis=1)
        return pair.reshape(-1, 3)

    if offset:
        skin_o, normal_o, inplane_o, body = _offset_rings(c, dspl(sr), lat, d, w, h, sr=sr, offset=offset, m=m)
        cap0, cen0 = _cap(skin_o[0], normal_o[0], c[0], -t[0], inplane_o[0], offset, n_cap=cap_rings)
        cap1, cen1 = _cap(skin_o[-1], normal_o[-1], c[-1], t[-1], inplane_o[-1], offset, n_cap=cap_rings)
        rings = np.concatenate([cap0[::-1], body, cap1])
        centres = np.concatenate([cen0[::-1], c, cen1])
        ring_s = np.concatenate([np.zeros(cap_rings), sr, np.full(cap_rings, length)])
        ring_segment = np.concatenate([np.zeros(cap_rings, int), seg_body, np.full(cap_rings, n_segments - 1)])
    else:  # the skin itself: rings uniform in the ellipse angle
        phi = np.linspace(0, 2 * np.pi, m, endpoint=False)
        rings = (
            c[:, None, :]
            + w[:, None, None] * np.cos(phi)[None, :, None] * lat[:, None, :]
            + h[:, None, None] * np.sin(phi)[None, :, None] * d[:, None, :]
        )
        centres, ring_s, ring_segment = c, sr, seg_body
    n_rings = rings.shape[0]
    ends = np.stack([centres[0], centres[-1]])
    edges = np.linspace(0.0, length, n_segments + 1)
    at_edges = np.arange(n_segments + 1) * rings_per_segment  # body stations on the segment edges
    stations = dict(
        rings=rings,
        ring_centres=centres,
        ring_s=ring_s,
        ring_segment=ring_segment,
        end_points=ends,
        edge_rings=at_edges + (cap_rings if offset else 0),
        edge_axes=np.stack([lat[at_edges], d[at_edges]], axis=1),
        edge_semi_axes=np.stack([w[at_edges], h[at_edges]], axis=1),
    )
    if not with_mesh:
        return BodySurface(None, None, None, edges, spl, normal, **stations)
    verts = np.concatenate([rings.reshape(-1, 3), ends])
    e0, e1 = n_rings * m, n_rings * m + 1
    last = (n_rings - 1) * m
    faces = np.concatenate(
        [tube_faces(n_rings), np.stack([np.full(m, e0), j, jn], 1), np.stack([np.full(m, e1), last + jn, last + j], 1)]
    )
    seg = np.concatenate([np.repeat(ring_segment, 2 * m), np.zeros(m, int), np.full(m, n_segments - 1)])
    volume = _signed_volume(verts, faces)
    if volume < 0:  # wound inward: turn every face
        faces, volume = faces[:, ::-1], -volume
    mesh = trimesh.Trimesh(verts, faces, process=False)
    v_s = np.concatenate([np.repeat(ring_s, m), [0.0, length]])
    face_s = v_s[mesh.faces].mean(axis=1)
    return BodySurface(mesh, seg, face_s, edges, spl, normal, **stations, volume=volume)
