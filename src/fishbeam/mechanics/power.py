"""Power delivered to the fluid and kinetic energy (spec section 3.2, S17-S19).

All quantities in the inertial (world) frame, per unit length along the body and integrated over
the body (trapezoidal rule in s).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from fishbeam.body.derivatives import DERIVATIVE_SCHEME, SMOOTHING, time_derivatives
from fishbeam.io import attrs


def power_terms(
    kin: xr.Dataset, morph: xr.Dataset, fluid_force_world, derivative_scheme=DERIVATIVE_SCHEME, smoothing=SMOOTHING
) -> xr.Dataset:
    """Fluid power, kinetic energy and kinetic power (``power.nc``).

    Parameters
    ----------
    kin : Dataset with ``centreline`` (time, s, component[x,y,z]) [m], world frame
    morph : morphology on the same s grid
    fluid_force_world : (time, s, 3) fluid force per unit length on the body [N m-1], world frame
    derivative_scheme, smoothing : time-derivative scheme for the centreline velocity and dE/dt

    Returns
    -------
    Dataset with ``fluid_power`` (S17), ``kinetic_energy`` (S18), ``kinetic_power`` (S19) over
    (time, s) and their body totals ``total_fluid_power``, ``total_kinetic_power``,
    ``total_kinetic_energy`` over time.
    """
    t, s = kin.time.values, kin.s.values
    x = kin.centreline.transpose("time", "s", "component").sel(component=["x", "y", "z"]).values
    v, _ = time_derivatives(x, t, derivative_scheme, smoothing)
    rho_A = (morph.density * morph.area).values
    p_fluid = -np.sum(np.asarray(fluid_force_world) * v, axis=-1)  # S17
    e_kin = 0.5 * rho_A[None, :] * np.sum(v**2, axis=-1)  # S18
    p_kin, _ = time_derivatives(e_kin, t, derivative_scheme, smoothing)  # S19

    def integ(a):
        return np.trapezoid(a, s, axis=-1)

    return xr.Dataset(
        {
            "fluid_power": (
                ("time", "s"),
                p_fluid,
                attrs("W m-1", "power the fish delivers to the fluid per unit length (S17)"),
            ),
            "kinetic_energy": (("time", "s"), e_kin, attrs("J m-1", "kinetic energy per unit length (S18)")),
            "kinetic_power": (("time", "s"), p_kin, attrs("W m-1", "rate of kinetic energy per unit length (S19)")),
            "total_fluid_power": (
                ("time",),
                integ(p_fluid),
                attrs("W", "power delivered to the fluid by the whole body"),
            ),
            "total_kinetic_power": (("time",), integ(p_kin), attrs("W", "rate of kinetic energy of the whole body")),
            "total_kinetic_energy": (("time",), integ(e_kin), attrs("J", "kinetic energy of the whole body")),
            "velocity": (("time", "s", "component_world"), v, attrs("m s-1", "centreline velocity", frame="world")),
        },
        coords={"time": kin.time, "s": kin.s, "component_world": ["x", "y", "z"]},
        attrs={"derivative_scheme": derivative_scheme},
    )
