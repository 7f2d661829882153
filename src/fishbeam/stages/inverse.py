"""The inverse-dynamics stage (``internal_forces.nc``)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from fishbeam.body.morphology import on_grid
from fishbeam.fluid.regrid import on_kinematics_grid, overlap, times_used
from fishbeam.io import attrs
from fishbeam.mechanics import inverse as _inverse


def internal_forces(
    frame: xr.Dataset,
    fluid: xr.Dataset,
    morph,
    n_control=12,
    spline_degree=5,
    fixed_ends=True,
    *,
    solver="linear",
    max_fit_condition=1e6,
) -> xr.Dataset:
    """Inverse dynamics at the kinematics times the fluid forces cover (``internal_forces.nc``).

    The world-frame fluid forces are interpolated to the kinematics' (time, s) grid and rotated
    into the head frame of ``frame`` (the fictitious-force stage's output): the one rotation. A
    fit the data cannot support is refused (:func:`fishbeam.mechanics.inverse.check_fit`)."""
    mask = overlap(frame.time.values, fluid.time.values)
    fr = frame.isel(time=np.flatnonzero(mask))
    R = fr.head_orientation.transpose("time", "world", "axis").values
    loads = on_kinematics_grid(fluid, fr.time.values, fr.s.values, R)
    morph = on_grid(morph, fr.s.values)
    out = _inverse.reconstruct(
        fr,
        morph,
        loads["force"] + fr.force.values,
        loads["moment"] + fr.moment.values,
        n_control,
        spline_degree,
        fixed_ends=fixed_ends,
        solver=solver,
        max_condition=max_fit_condition,
    )
    out["fluid_force"] = (
        ("time", "s", "component"),
        loads["force"],
        attrs("N m-1", "fluid force used (interpolated, head frame)", frame="head"),
    )
    out["curvature"] = fr.curvature
    out.attrs["kinematics_times_used"] = times_used(mask, frame.time.values, fluid.time.values)
    out.attrs["fluid_force_interpolation"] = (
        "cubic spline in time from the fluid-force times, linear in s from "
        "segment centres (end values held), then rotated into the head frame "
        "of fictitious_forces.nc; no extrapolation"
    )
    return out
