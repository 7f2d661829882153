"""Power to the fluid, kinetic energy and its rate (S17-S19)."""

import numpy as np
import xarray as xr

from fishbeam.body.morphology import make_morphology
from fishbeam.mechanics.power import power_terms as power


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
