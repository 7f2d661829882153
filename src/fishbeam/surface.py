"""The body surface: a closed triangulated mesh from the centreline and elliptical sections,
offset outward from the skin (spec section 1, section 6.1).

Rings of ``points_per_ring`` vertices are placed at stations along the body; each ring is the
section ellipse (full width ``w`` in the deformation plane, height ``h`` along the plane normal)
in the plane perpendicular to the centreline tangent. Snout and tail are closed with an apex
vertex on the centreline. The skin is then moved outward by ``offset`` along its (area-weighted)
vertex normals. Every face knows the body segment it belongs to and its arc-length position.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.interpolate import make_interp_spline


@dataclass
class BodySurface:
    """Offset surface mesh with its face-to-segment map.

    mesh : trimesh.Trimesh (closed, outward normals)
    face_segment : (F,) segment index of every face
    face_s : (F,) arc length of every face (mean of its vertices') [m]
    segment_edges : (n_seg + 1,) arc-length edges of the segments [m]
    centreline : callable s -> (n, 3) centreline position [m]
    normal : (3,) deformation-plane normal
    """

    mesh: trimesh.Trimesh
    face_segment: np.ndarray
    face_s: np.ndarray
    segment_edges: np.ndarray
    centreline: object
    normal: np.ndarray

    @property
    def segment_centres(self):
        return 0.5 * (self.segment_edges[1:] + self.segment_edges[:-1])


def body_surface(centreline, s, width, height, normal, n_segments=40, rings_per_segment=3,
                 points_per_ring=24, offset=0.0) -> BodySurface:
    """Build the offset body surface.

    Parameters
    ----------
    centreline : (ns, 3) world positions [m] at arc lengths ``s`` (ns,) [m]
    width, height : (ns,) full section width (in the deformation plane) and height [m]
    normal : (3,) unit normal of the deformation plane (dorsal direction)
    n_segments, rings_per_segment, points_per_ring : mesh resolution
    offset : outward offset of the surface from the skin [m]
    """
    s = np.asarray(s, float)
    length = s[-1]
    spl = make_interp_spline(s, np.asarray(centreline, float), k=3)
    dspl = spl.derivative()
    normal = np.asarray(normal, float) / np.linalg.norm(normal)
    n_rings = n_segments * rings_per_segment + 1
    sr = np.linspace(0.0, length, n_rings)
    c = spl(sr)
    t = dspl(sr)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    d = normal[None] - (t @ normal)[:, None] * t  # dorsal axis perpendicular to the tangent
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    lat = np.cross(d, t)  # lateral axis: in the plane, perpendicular to the tangent
    w = np.interp(sr, s, width) / 2
    h = np.interp(sr, s, height) / 2
    phi = np.linspace(0, 2 * np.pi, points_per_ring, endpoint=False)
    ring = (c[:, None, :] + w[:, None, None] * np.cos(phi)[None, :, None] * lat[:, None, :]
            + h[:, None, None] * np.sin(phi)[None, :, None] * d[:, None, :])
    m = points_per_ring
    verts = np.concatenate([ring.reshape(-1, 3), c[:1], c[-1:]])
    v_s = np.concatenate([np.repeat(sr, m), [0.0, length]])
    apex0, apex1 = n_rings * m, n_rings * m + 1
    faces, seg = [], []
    j = np.arange(m)
    jn = (j + 1) % m
    for r in range(n_rings - 1):
        a, b = r * m + j, r * m + jn
        a2, b2 = (r + 1) * m + j, (r + 1) * m + jn
        faces.append(np.stack([a, a2, b], 1))
        faces.append(np.stack([b, a2, b2], 1))
        seg.append(np.full(2 * m, r // rings_per_segment))
    faces.append(np.stack([np.full(m, apex0), j, jn], 1))
    seg.append(np.zeros(m, int))
    last = (n_rings - 1) * m
    faces.append(np.stack([np.full(m, apex1), last + jn, last + j], 1))
    seg.append(np.full(m, n_segments - 1))
    faces = np.concatenate(faces)
    seg = np.concatenate(seg)
    skin = trimesh.Trimesh(verts, faces, process=False)
    if skin.volume < 0:
        faces = faces[:, ::-1]
        skin = trimesh.Trimesh(verts, faces, process=False)
    if offset:
        verts = verts + offset * skin.vertex_normals
    mesh = trimesh.Trimesh(verts, faces, process=False)
    face_s = v_s[faces].mean(axis=1)
    edges = np.linspace(0.0, length, n_segments + 1)
    return BodySurface(mesh, seg, face_s, edges, spl, normal)
