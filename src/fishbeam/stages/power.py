"""The power stage (``power.nc``)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from fishbeam.body.derivatives import DERIVATIVE_SCHEME, SMOOTHING
from fishbeam.body.morphology import on_grid
from fishbeam.fluid.regrid import on_kinematics_grid, overlap, times_used
from fishbeam.mechanics import power as _power


def power(kin, morph, fluid: xr.Dataset, derivative_scheme=DERIVATIVE_SCHEME, smoothing=SMOOTHING) -> xr.Dataset:
    """``power.nc`` (S17-S19) at the kinematics times the fluid forces cover."""
    mask = overlap(kin.time.values, fluid.time.values)
    k = kin.isel(time=np.flatnonzero(mask))
    loads = on_kinematics_grid(fluid, k.time.values, k.s.values)
    out = _power.power_terms(k, on_grid(morph, k.s.values), loads["force_world"], derivative_scheme, smoothing)
    out.attrs["kinematics_times_used"] = times_used(mask, kin.time.values, fluid.time.values)
    return out
