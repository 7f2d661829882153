"""Head frame (S13-S15), inverse dynamics (section 3) and power (S17-S19)."""

import numpy as np
import pytest
import xarray as xr

from fishbeam.body.derivatives import time_derivatives
from fishbeam.body.frames import head_frame, world_to_head
from fishbeam.mechanics import inverse
from fishbeam.mechanics.inverse import reconstruct
from fishbeam.body.morphology import make_morphology
from fishbeam.mechanics.power import power
from fishbeam.mechanics.splines import ControlSpline
from fishbeam.validation.beams import cycle_mask, max_error_percent, reconstruct_reference


def _rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_reconstruction_of_reference_swimmer_within_bars(swimmer):
    p, ref = swimmer
    frame, rec = reconstruct_reference(ref, scheme="backward")
    mask = cycle_mask(ref)
    assert max_error_percent(ref.normal_force, rec.normal_force, mask) < 2.0
    assert max_error_percent(ref.shear_force, rec.shear_force, mask) < 2.0
    assert max_error_percent(ref.bending_moment, rec.bending_moment, mask) < 0.3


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


def test_lm_and_linear_solvers_agree(swimmer):
    p, ref = swimmer
    sub = ref.isel(time=slice(100, 130))
    kin, morph = sub[["centreline"]], sub[["width", "height", "density", "area", "second_moment"]]
    fr = head_frame(kin, morph, scheme="backward")
    f = world_to_head(fr, sub.force_world.values)[..., :2] + fr.force.values
    a = reconstruct(fr, morph, f, fr.moment.values, solver="linear")
    b = reconstruct(fr, morph, f, fr.moment.values, solver="lm")
    # the batched normal equations are the least-squares minimum: an independent QR solve of
    # every time step's system gives the same control values to rounding
    system = inverse._System(
        inverse.body_state(fr, morph, f, fr.moment.values), fr.s.values, ControlSpline(float(fr.s[-1]), 12, 5, True)
    )
    A, y = system.matrices()
    # the normal equations summed from the coefficient fields equal those of the matrix itself
    AtA, Aty = system.normal_equations()
    At = np.swapaxes(A, 1, 2)
    assert np.abs(AtA - At @ A).max() < 1e-13 * np.abs(At @ A).max()
    assert np.abs(Aty - (At @ y[..., None])[..., 0]).max() < 1e-13 * np.abs(Aty).max()
    qr = np.stack([np.linalg.lstsq(A[i], y[i], rcond=None)[0] for i in range(A.shape[0])])
    c_linear, c_lm = inverse.solve_linear(system), inverse.solve_lm(system)
    assert np.abs(c_linear - qr).max() < 1e-12 * np.abs(qr).max()

    # LM reaches the same minimum of the same residuals (evaluated by the residual functions, not A)
    def cost(c):
        return np.sum(system.evaluate(c) ** 2, axis=-1)

    np.testing.assert_allclose(cost(c_lm), cost(qr), rtol=1e-12)
    # its control values only to the accuracy of MINPACK's forward-difference Jacobian (steps of
    # sqrt(eps) |x|: about sqrt(eps) = 1.5e-8 of the largest value; 7.5e-9 measured here)
    for q in ("normal_force", "shear_force", "bending_moment"):
        atol = 2 * np.sqrt(np.finfo(float).eps) * np.abs(a[q].values).max()
        np.testing.assert_allclose(b[q].values, a[q].values, atol=atol)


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


def test_spline_basis_interpolates_and_fixes_ends():
    sp = ControlSpline(2.0, 12, 5, True)
    B = sp.basis(sp.s_control)
    np.testing.assert_allclose(B, np.eye(12)[:, 1:-1], atol=1e-12)
    # quintic spline reproduces a quintic polynomial vanishing at both ends exactly
    s = np.linspace(0, 2, 57)

    def f(x):
        return x * (2 - x) * (x - 0.7) * (x + 1.3) * (x - 1.9)

    c = f(sp.s_control[1:-1])
    np.testing.assert_allclose(sp.basis(s) @ c, f(s), atol=1e-12)


def test_power_of_rigid_translation():
    # S17-S19: uniform translation at U against a drag force -D U: power D U^2 per length, constant energy
    t = np.linspace(0, 1e-2, 51)
    s = np.linspace(0, 4e-3, 21)
    U = np.array([0.03, 0.0, 0.0])
    x = np.stack([s[None, :] + U[0] * t[:, None], 0 * t[:, None] + 0 * s, 0 * t[:, None] + 0 * s], -1)
    kin = xr.Dataset(
        {"centreline": (("time", "s", "component"), x)}, coords={"time": t, "s": s, "component": ["x", "y", "z"]}
    )
    morph = make_morphology(s, np.full(s.size, 4e-4), np.full(s.size, 5e-4), 1000.0)
    D = 0.2
    f = np.broadcast_to(-D * U, x.shape)
    pw = power(kin, morph, f)
    np.testing.assert_allclose(pw.fluid_power.values, D * U[0] ** 2, rtol=1e-10)
    rho_A = 1000 * np.pi * 4e-4 * 5e-4 / 4
    np.testing.assert_allclose(pw.kinetic_energy.values, 0.5 * rho_A * U[0] ** 2, rtol=1e-10)
    np.testing.assert_allclose(pw.total_kinetic_power.values, 0.0, atol=1e-15)
    np.testing.assert_allclose(pw.total_fluid_power.values, D * U[0] ** 2 * 4e-3, rtol=1e-10)


def test_kinetic_power_is_rate_of_kinetic_energy(swimmer):
    p, ref = swimmer
    morph = ref[["width", "height", "density", "area", "second_moment"]]
    pw = power(ref[["centreline"]], morph, ref.force_world.values)
    e = pw.total_kinetic_energy.values
    t = pw.time.values
    integrated = np.concatenate(
        [[0], np.cumsum(0.5 * (pw.total_kinetic_power.values[1:] + pw.total_kinetic_power.values[:-1]) * np.diff(t))]
    )
    np.testing.assert_allclose(integrated, e - e[0], atol=2e-3 * np.ptp(e))


def test_derivative_schemes_against_analytic_derivatives():
    t = np.linspace(0, 0.02, 201)
    w = 2 * np.pi * 50
    x = np.sin(w * t)[:, None] * np.array([1.0, 2.0])
    d1x, d2x = w * np.cos(w * t)[:, None] * [1.0, 2.0], -(w**2) * x
    inner = slice(3, -3)
    for scheme, tol in (("central", 2e-3), ("spline", 1e-5)):
        d1, d2 = time_derivatives(x, t, scheme)
        assert np.abs(d1 - d1x)[inner].max() < tol * w * 2
        assert np.abs(d2 - d2x)[inner].max() < 10 * tol * w**2 * 2
    # a smoothing spline lowers the error of noisy data's second derivative
    noisy = x + 1e-4 * np.random.default_rng(0).standard_normal(x.shape)
    e_raw = np.abs(time_derivatives(noisy, t, "central")[1] - d2x)[inner].max()
    e_smooth = np.abs(time_derivatives(noisy, t, "spline", smoothing=1e-12)[1] - d2x)[inner].max()
    assert e_smooth < 0.2 * e_raw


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


def test_dominant_period_of_a_beat_and_of_a_partial_cycle():
    from fishbeam.body.signals import dominant_period

    t = np.linspace(0, 1.0, 201)[:-1]
    beat = np.sin(2 * np.pi * 5 * t)[:, None] * np.ones((1, 3))
    assert dominant_period(t, beat) == pytest.approx(0.2)
    # a fifth of a cycle: no period can be told (IBAMR's eel run covers 0.2 of its beat)
    short = np.linspace(0, 0.2, 41)
    assert dominant_period(short, np.sin(2 * np.pi * short)) is None
