"""Head frame and fictitious forces (S13-S15)."""

import numpy as np
import xarray as xr

from fishbeam.body.derivatives import time_derivatives
from fishbeam.body.frames import head_frame
from fishbeam.body.morphology import make_morphology
from fishbeam.validation.beams import reconstruct_reference


def _rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_frame_invariance_under_rotation_and_uniform_motion(swimmer):
    p, ref = swimmer
    frame0, rec0 = reconstruct_reference(ref)
    R = _rotation([0.3, -0.5, 1.0], 0.8)  # keeps the plane normal pointing up
    assert (R @ [0, 0, 1])[2] > 0
    U = np.array([0.01, -0.02, 0.005])  # m/s
    t = ref.time.values
    moved = ref.copy()
    moved["centreline"] = (
        ref.centreline.dims,
        ref.centreline.values @ R.T + U * t[:, None, None],
        ref.centreline.attrs,
    )
    moved["force_world"] = (ref.force_world.dims, ref.force_world.values @ R.T, ref.force_world.attrs)
    frame1, rec1 = reconstruct_reference(moved)
    for q in ("normal_force", "shear_force", "bending_moment"):
        scale = np.abs(rec0[q].values).max()
        np.testing.assert_allclose(rec1[q].values, rec0[q].values, atol=1e-7 * scale)
    np.testing.assert_allclose(frame1.force.values, frame0.force.values, atol=1e-7 * np.abs(frame0.force.values).max())


def test_fictitious_acceleration_completes_the_world_acceleration():
    # rotating, accelerating frame with analytic motion: R^T x_hat_tt = a_rel - a_add (S14)
    t = np.linspace(0, 0.05, 801)
    s = np.linspace(0, 4e-3, 41)
    phi = 3.0 * t**2 + 2.0 * t  # heading angle
    origin = np.stack([0.02 * t + 0.5 * 4.0 * t**2, 0.01 * np.sin(40 * t), 0 * t], -1)
    body = np.stack(
        [
            s[None, :] + 0 * t[:, None],
            2e-4 * np.sin(2 * np.pi * (s[None, :] / 4e-3 - 50 * t[:, None])) * (s / 4e-3) ** 2,
            0 * t[:, None] + 0 * s,
        ],
        -1,
    )
    c, sn = np.cos(phi), np.sin(phi)
    Rz = np.zeros((t.size, 3, 3))
    Rz[:, 0, 0] = c
    Rz[:, 0, 1] = -sn
    Rz[:, 1, 0] = sn
    Rz[:, 1, 1] = c
    Rz[:, 2, 2] = 1
    world = origin[:, None, :] + np.einsum("tij,tsj->tsi", Rz, body)
    kin = xr.Dataset(
        {"centreline": (("time", "s", "component"), world), "head_orientation": (("time", "component", "axis"), Rz)},
        coords={"time": t, "s": s, "component": ["x", "y", "z"], "axis": ["x", "y", "z"]},
    )
    morph = make_morphology(s, np.full(s.size, 4e-4), np.full(s.size, 5e-4), 1000.0)
    fr = head_frame(kin, morph)
    _, a_world = time_derivatives(world, t)
    lhs = np.einsum("tji,tsj->tsi", Rz, a_world)[..., :2]
    rhs = fr.acceleration.values - fr.fictitious_acceleration.values
    inner = slice(5, -5)
    np.testing.assert_allclose(rhs[inner], lhs[inner], atol=2e-3 * np.abs(lhs).max())
    assert np.allclose(fr.angular_velocity.values[inner, 2], 6.0 * t[inner] + 2.0, rtol=1e-6)


def test_per_frame_plane_equals_global_for_planar_motion(swimmer):
    p, ref = swimmer
    R = _rotation([0.2, 1.0, 0.4], 0.5)
    kin = ref[["centreline"]].copy()
    kin["centreline"] = (ref.centreline.dims, ref.centreline.values @ R.T)
    morph = ref[["width", "height", "density", "area", "second_moment"]]
    a = head_frame(kin, morph, plane="global")
    b = head_frame(kin, morph, plane="per_frame")
    np.testing.assert_allclose(b.head_orientation.values, a.head_orientation.values, atol=1e-9)
    np.testing.assert_allclose(
        a.head_orientation.values[:, :, 2], np.broadcast_to(R[:, 2], (ref.sizes["time"], 3)), atol=1e-9
    )
