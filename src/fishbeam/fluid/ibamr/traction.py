"""Traction on surface faces (S1-S3) and its grouping into force and in-plane moment per unit
length along the body."""

from __future__ import annotations

import numpy as np


def traction(pressure, velocity_gradient, normals, viscosity):
    """Pressure and friction traction on faces [Pa].

    Parameters
    ----------
    pressure : (F,) [Pa]
    velocity_gradient : (F, 3, 3) with ``[f, i, j] = du_i / dx_j`` [s-1]
    normals : (F, 3) outward unit normals
    viscosity : dynamic viscosity mu [Pa s]

    Returns
    -------
    (t_pressure, t_friction) : (F, 3) each; ``-p n`` (S1) and ``tau n`` with
    ``tau = mu (grad u + grad u^T)`` for a Newtonian fluid (S2, S3).
    """
    n = np.asarray(normals, float)
    t_p = -np.asarray(pressure, float)[:, None] * n  # S1
    G = np.asarray(velocity_gradient, float)
    tau = viscosity * (G + np.swapaxes(G, 1, 2))  # S3
    t_f = np.einsum("fij,fj->fi", tau, n)  # S2
    return t_p, t_f


def segment_loads(surface, face_force):
    """Force per unit length (n_seg, 3) [N m-1] and in-plane moment per unit length (n_seg,) [N].

    Faces are grouped by the body segment they were built in; the moment of each face's force
    is taken about the centreline point at the face's own arc length, its component along the
    plane normal (counter-clockwise positive). Both are divided by the segment's undeformed
    length, the ``ds`` of the beam equations.
    """
    nseg = surface.segment_edges.size - 1
    seg_len = np.diff(surface.segment_edges)
    F = np.zeros((nseg, 3))
    np.add.at(F, surface.face_segment, face_force)
    arm = surface.mesh.triangles_center - surface.centreline(surface.face_s)
    mz = np.cross(arm, face_force) @ surface.normal
    M = np.zeros(nseg)
    np.add.at(M, surface.face_segment, mz)
    return F / seg_len[:, None], M / seg_len
