"""The body surface: a closed triangulated mesh from the centreline and elliptical sections,
offset outward from the skin (spec section 1, section 6.1).

Rings of ``points_per_ring`` vertices are placed at stations along the body; each ring is the
section ellipse (full width ``w`` in the deformation plane, height ``h`` along the plane normal)
in the plane perpendicular to the centreline tangent. The skin is moved outward by ``offset``
along the normals of the body's side (the open tube of rings, area-weighted vertex normals).

The ends are closed by rolling that offset around the end sections' rims: cap rings at
``rim + offset (cos b n_rim + sin b t_end)``, the angle ``b`` running from the rim normal's own
tilt up to the end tangent ``t_end`` (outward), then a flat face. This is the set of points at
distance ``offset`` from the end of the body, whether the end is a point (a section that vanishes),
a line (a tail that keeps its height) or a disc (a blunt snout): no part of the surface comes
closer to the skin than the offset. Without an offset the ends are flat fans.

Every face knows the body segment it belongs to (cap faces belong to the end segments) and its
arc-length position; the stations, their vertex rings and centres describe the enclosed volume
station by station (:mod:`fishbeam.controlvolume` integrates over it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.interpolate import make_interp_spline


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

    @property
    def segment_centres(self):
        return 0.5 * (self.segment_edges[1:] + self.segment_edges[:-1])


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def _cap(rim, rim_normal, centre, t_end, radial, offset, n_cap):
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


def body_surface(
    centreline,
    s,
    width,
    height,
    normal,
    n_segments=40,
    rings_per_segment=3,
    points_per_ring=24,
    offset=0.0,
    cap_rings=6,
    section_axis=None,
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
    """
    s = np.asarray(s, float)
    length = s[-1]
    spl = make_interp_spline(s, np.asarray(centreline, float), k=3)
    dspl = spl.derivative()
    normal = np.asarray(normal, float) / np.linalg.norm(normal)
    n_body = n_segments * rings_per_segment + 1
    sr = np.linspace(0.0, length, n_body)
    c = spl(sr)
    t = _unit(dspl(sr))
    d = _unit(normal[None] - (t @ normal)[:, None] * t)  # dorsal axis perpendicular to the tangent
    lat = np.cross(d, t)  # lateral axis: in the plane, perpendicular to the tangent
    if section_axis is not None:
        ax = np.asarray(section_axis, float)
        ax = _unit(ax - (ax @ normal) * normal)
        lat = np.where((lat @ ax)[:, None] < 0, -ax, ax)[:, :] * np.ones_like(lat)
        d = np.broadcast_to(normal, lat.shape).copy()
    w = np.interp(sr, s, width) / 2
    h = np.interp(sr, s, height) / 2
    m = points_per_ring
    phi = np.linspace(0, 2 * np.pi, m, endpoint=False)
    radial = np.cos(phi)[None, :, None] * lat[:, None, :] + np.sin(phi)[None, :, None] * d[:, None, :]
    skin = (
        c[:, None, :]
        + w[:, None, None] * np.cos(phi)[None, :, None] * lat[:, None, :]
        + h[:, None, None] * np.sin(phi)[None, :, None] * d[:, None, :]
    )
    j = np.arange(m)
    jn = (j + 1) % m
    seg_body = np.minimum(np.arange(n_body - 1) // rings_per_segment, n_segments - 1)

    def tube_faces(n_rings):
        rows = []
        for r in range(n_rings - 1):
            a, b = r * m + j, r * m + jn
            a2, b2 = (r + 1) * m + j, (r + 1) * m + jn
            rows += [np.stack([a, a2, b], 1), np.stack([b, a2, b2], 1)]
        return np.concatenate(rows)

    if offset:
        side = trimesh.Trimesh(skin.reshape(-1, 3), tube_faces(n_body), process=False)
        vn = np.array(side.vertex_normals).reshape(n_body, m, 3)
        outward = np.sum(vn * radial, axis=-1, keepdims=True)
        vn = np.where(np.sum(outward) < 0, -vn, vn)  # the tube's orientation follows its winding
        degenerate = np.linalg.norm(vn, axis=-1, keepdims=True) < 0.5
        vn = np.where(degenerate, radial, vn)
        body = skin + offset * vn
        cap0, cen0 = _cap(skin[0], vn[0], c[0], -t[0], radial[0], offset, cap_rings)
        cap1, cen1 = _cap(skin[-1], vn[-1], c[-1], t[-1], radial[-1], offset, cap_rings)
        rings = np.concatenate([cap0[::-1], body, cap1])
        centres = np.concatenate([cen0[::-1], c, cen1])
        ring_s = np.concatenate([np.zeros(cap_rings), sr, np.full(cap_rings, length)])
        ring_segment = np.concatenate([np.zeros(cap_rings, int), seg_body, np.full(cap_rings, n_segments - 1)])
    else:
        rings, centres, ring_s, ring_segment = skin, c, sr, seg_body
    n_rings = rings.shape[0]
    ends = np.stack([centres[0], centres[-1]])
    verts = np.concatenate([rings.reshape(-1, 3), ends])
    e0, e1 = n_rings * m, n_rings * m + 1
    last = (n_rings - 1) * m
    faces = np.concatenate(
        [tube_faces(n_rings), np.stack([np.full(m, e0), j, jn], 1), np.stack([np.full(m, e1), last + jn, last + j], 1)]
    )
    seg = np.concatenate([np.repeat(ring_segment, 2 * m), np.zeros(m, int), np.full(m, n_segments - 1)])
    mesh = trimesh.Trimesh(verts, faces, process=False)
    if mesh.volume < 0:
        mesh = trimesh.Trimesh(verts, faces[:, ::-1], process=False)
    v_s = np.concatenate([np.repeat(ring_s, m), [0.0, length]])
    face_s = v_s[mesh.faces].mean(axis=1)
    edges = np.linspace(0.0, length, n_segments + 1)
    return BodySurface(mesh, seg, face_s, edges, spl, normal, rings, centres, ring_s, ring_segment, ends)
