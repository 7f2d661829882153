"""Inverse dynamics (section 3, S10-S12, S16): the reference swimmer reconstructed, the solvers, the spline basis."""

import numpy as np

from fishbeam.body.frames import head_frame, world_to_head
from fishbeam.mechanics import inverse
from fishbeam.mechanics.inverse import reconstruct
from fishbeam.mechanics.splines import ControlSpline
from fishbeam.validation.beams import cycle_mask, max_error_percent, reconstruct_reference


def test_reconstruction_of_reference_swimmer_within_bars(swimmer):
    p, ref = swimmer
    frame, rec = reconstruct_reference(ref, derivative_scheme="backward")
    mask = cycle_mask(ref)
    assert max_error_percent(ref.normal_force, rec.normal_force, mask) < 2.0
    assert max_error_percent(ref.shear_force, rec.shear_force, mask) < 2.0
    assert max_error_percent(ref.bending_moment, rec.bending_moment, mask) < 0.3


def test_lm_and_linear_solvers_agree(swimmer):
    p, ref = swimmer
    sub = ref.isel(time=slice(100, 130))
    kin, morph = sub[["centreline"]], sub[["width", "height", "density", "area", "second_moment"]]
    fr = head_frame(kin, morph, derivative_scheme="backward")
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
