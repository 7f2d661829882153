"""One function per workflow stage, composing the library modules (the workflow scripts only
read inputs, call one of these and write outputs)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from . import frames as _frames
from . import inverse as _inverse
from . import power as _power
from .fluidforces import CFDUnits, SurfaceParameters, fluid_forces
from .ibamr import list_dumps
from .io import InputError, attrs, open_checked
from .loads import on_kinematics_grid, overlap
from .morphology import on_grid


def open_kinematics(path) -> xr.Dataset:
    """Open and check ``kinematics.nc`` (centreline (time, s, component x,y,z) in m)."""
    kin = open_checked(path, {"centreline": (("time", "s", "component"), "m"),
                              "head_orientation": (("time", "component", "axis"), "1", True),
                              "head_position": (("time", "component"), "m", True)})
    comps = list(kin.component.values)
    if comps != ["x", "y", "z"]:
        raise InputError(f"{path}: 'centreline' needs components x, y, z, has {comps}")
    if kin.sizes["time"] < 3:
        raise InputError(f"{path}: needs at least 3 time samples for accelerations, has {kin.sizes['time']}")
    if abs(float(kin.s[0])) > 1e-12:
        raise InputError(f"{path}: coordinate 's' must start at 0 (the snout), starts at {float(kin.s[0])}")
    return kin


def fictitious(kin, morph, head_fraction=0.1, plane="global", derivative_scheme="central", smoothing=0.0):
    """Head-frame kinematics and fictitious forces (``fictitious_forces.nc``)."""
    return _frames.head_frame(kin, on_grid(morph, kin.s.values), head_fraction, plane, derivative_scheme, smoothing)


def fluid_chunk(dumps_dir, chunk, n_chunks, kin, morph, units: CFDUnits, viscosity, surface: SurfaceParameters,
                head_fraction=0.1, plane="global", pressure="P", velocity="U", progress=None):
    """Fluid forces of chunk ``chunk`` (0-based) of ``n_chunks`` contiguous blocks of the dumps."""
    dumps = list_dumps(dumps_dir)
    mine = np.array_split(np.arange(len(dumps)), n_chunks)[chunk]
    if mine.size == 0:
        return None
    return fluid_forces([dumps[i] for i in mine], kin, morph, units, viscosity, surface, head_fraction, plane,
                        pressure, velocity, progress)


def internal_forces(frame: xr.Dataset, fluid: xr.Dataset, morph, n_control=12, spline_degree=5, fixed_ends=True,
                    solver="linear") -> xr.Dataset:
    """Inverse dynamics at the kinematics times the fluid forces cover (``internal_forces.nc``)."""
    mask = overlap(frame.time.values, fluid.time.values)
    fr = frame.isel(time=np.flatnonzero(mask))
    loads = on_kinematics_grid(fluid, fr.time.values, fr.s.values)
    morph = on_grid(morph, fr.s.values)
    out = _inverse.reconstruct(fr, morph, loads["force"] + fr.force.values, loads["moment"] + fr.moment.values,
                               n_control, spline_degree, fixed_ends, solver)
    out["fluid_force"] = (("time", "s", "component"), loads["force"], attrs("N m-1", "fluid force used (interpolated)", frame="head"))
    out["curvature"] = fr.curvature
    out.attrs["fluid_force_interpolation"] = ("cubic spline in time from the fluid-force times, linear in s from "
                                              "segment centres (end values held); no extrapolation")
    return out


def power(kin, morph, fluid: xr.Dataset, derivative_scheme="central", smoothing=0.0) -> xr.Dataset:
    """``power.nc`` at the kinematics times the fluid forces cover."""
    mask = overlap(kin.time.values, fluid.time.values)
    k = kin.isel(time=np.flatnonzero(mask))
    loads = on_kinematics_grid(fluid, k.time.values, k.s.values)
    return _power.power(k, on_grid(morph, k.s.values), loads["force_world"], derivative_scheme, smoothing)
