"""The ``fluid_forces.nc`` contract and the fluid sources side by side.

Every source ends in :func:`fluid_forces_dataset`, the one constructor of the layout that later
stages read (docs/data-formats.md): ``force_world`` (time, s, component_world) [N m-1], the
in-plane ``moment`` (time, s) [N] about the deformation plane's normal, ``total_force`` (time,
component_world) [N], the force of the fluid on the body, and whatever terms the source adds.
All in the world frame: the head-frame rotation happens once, in the inverse stage, with the
frame of ``fictitious_forces.nc``.

Sources (manifest column ``fluid_source``):

``ibamr``        IBAMR VisIt dumps, per chunk (:func:`fishbeam.fluidforces.ibamr_chunk`), gathered
                 by :func:`gather_ibamr` (which takes the control volume's time derivatives)
``precomputed``  a NetCDF file of forces computed elsewhere (:func:`precomputed`)
``rft``, ``ebt`` reduced-order models from the kinematics (:mod:`fishbeam.reduced`)
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from . import controlvolume as cv
from .io import InputError, attrs, check_variable, read_netcdf
from .kinematics import KinematicsInterpolator
from .units import UNITS_ATTRIBUTE, convert

SOURCES = ("ibamr", "precomputed", "rft", "ebt")


def fluid_forces_dataset(
    time, s, force_world, moment, total_force=None, source="", extra=None, time_attrs=None, s_attrs=None, **attributes
) -> xr.Dataset:
    """Build a ``fluid_forces.nc`` dataset.

    Parameters
    ----------
    time : (nt,) [s]; s : (ns,) arc length of the force samples [m]
    force_world : (nt, ns, 3) fluid force per unit length on the body, world frame [N m-1]
    moment : (nt, ns) in-plane fluid moment per unit length, counter-clockwise [N]
    total_force : (nt, 3) net force on the body [N]; default the trapezoidal integral in s
    source : the fluid source, recorded as an attribute
    extra : dict name -> (dims, values, attrs) of further variables
    attributes : further global attributes
    """
    time, s = np.asarray(time, float), np.asarray(s, float)
    F = np.asarray(force_world, float)
    if F.shape != (time.size, s.size, 3):
        raise ValueError(f"force_world has shape {F.shape}, expected {(time.size, s.size, 3)}")
    if total_force is None:
        total_force = np.trapezoid(F, s, axis=1)
    data = {
        "force_world": (
            ("time", "s", "component_world"),
            F,
            attrs("N m-1", "fluid force per unit length on the body", frame="world"),
        ),
        "moment": (
            ("time", "s"),
            np.asarray(moment, float),
            attrs("N", "in-plane fluid moment per unit length, counter-clockwise about the plane normal"),
        ),
        "total_force": (
            ("time", "component_world"),
            np.asarray(total_force, float),
            attrs("N", "net force of the fluid on the body", frame="world"),
        ),
    }
    data.update(extra or {})
    ds = xr.Dataset(
        data,
        coords={
            "time": ("time", time, time_attrs or attrs("s", "time")),
            "s": ("s", s, s_attrs or attrs("m", "arc length")),
            "component_world": ["x", "y", "z"],
        },
    )
    ds.attrs.update({"source": source, **attributes})
    ds.attrs.setdefault(UNITS_ATTRIBUTE, "SI")
    return ds


def precomputed(path, kin: xr.Dataset, coverage_tolerance: float = 0.05) -> xr.Dataset:
    """A ``precomputed`` fluid-force file in the ``fluid_forces.nc`` layout.

    The file holds ``force_world`` (time, s, component x,y,z) [N m-1] and ``moment`` (time, s)
    [N]; units that say how to convert (``mm``, ``ms``, ``mN m-1``, ...) are converted to SI.
    Its times must lie inside the kinematics' (within the data's precision) and its ``s`` inside
    the body, reaching within ``coverage_tolerance`` body lengths of snout and tail (forces are
    never extrapolated: a file covering part of the body is refused, not filled with end values).
    """
    src = str(path)
    ds = read_netcdf(path)
    if "component_world" in ds.dims and "component" not in ds.dims:
        ds = ds.rename({"component_world": "component"})
    for coord, unit in (("time", "s"), ("s", "m")):
        if coord not in ds.coords:
            raise InputError(f"{src}: coordinate '{coord}' is missing")
        ds = ds.assign_coords({coord: convert(ds[coord], unit, src, coord)})
        v = ds[coord].values
        if v.size > 1 and not np.all(np.diff(v) > 0):
            bad = int(np.flatnonzero(np.diff(v) <= 0)[0])
            raise InputError(
                f"{src}: coordinate '{coord}' is not strictly increasing (at index {bad + 1}: "
                f"{v[bad + 1]:.9g} after {v[bad]:.9g})"
            )
    fw = convert(check_variable(ds, "force_world", ("time", "s", "component"), None, src), "N m-1", src, "force_world")
    mom = convert(check_variable(ds, "moment", ("time", "s"), None, src), "N", src, "moment")
    if list(ds.component.values) != ["x", "y", "z"]:
        raise InputError(f"{src}: variable 'force_world' must have components x, y, z, not {list(ds.component.values)}")
    ki = KinematicsInterpolator(kin)
    t = np.array([ki.check(float(ti), src) for ti in ds.time.values])
    length = float(kin.s.values[-1])
    s = ds.s.values
    if s[0] < -1e-9 * length or s[-1] > length * (1 + 1e-9):
        raise InputError(
            f"{src}: coordinate 's' spans {s[0]:.6g} .. {s[-1]:.6g} m, outside the body of the "
            f"kinematics (0 .. {length:.6g} m): are the units right?"
        )
    if s[0] > coverage_tolerance * length or s[-1] < (1 - coverage_tolerance) * length:
        raise InputError(
            f"{src}: coordinate 's' spans {s[0]:.6g} .. {s[-1]:.6g} m, {s[0] / length:.3g} .. "
            f"{s[-1] / length:.3g} of the body (0 .. {length:.6g} m): forces on the rest of the body would be "
            f"the end values (more than checks.fluid_coverage_tolerance = {coverage_tolerance:g} body lengths "
            "short of an end)"
        )
    return fluid_forces_dataset(
        t,
        s,
        fw.transpose("time", "s", "component").values,
        mom.transpose("time", "s").values,
        source=f"precomputed: {src}",
    )


def concat_chunks(chunks) -> xr.Dataset:
    """Per-chunk datasets of :func:`fishbeam.fluidforces.ibamr_chunk` in one, ordered by time."""
    chunks = [c for c in chunks if "time" in c.dims and c.sizes["time"]]
    if not chunks:
        raise InputError("no fluid-force chunk holds any dump")
    ds = xr.concat(chunks, dim="time", combine_attrs="override").sortby("time")
    if np.any(np.diff(ds.time.values) <= 0):
        raise InputError("fluid-force chunks overlap in time (a dump processed twice?)")
    return ds


INTERIOR_MISFIT = 0.5  # interior-velocity misfit beyond which the control volume is said not to apply


def gather_ibamr(chunks, interior_misfit=INTERIOR_MISFIT) -> xr.Dataset:
    """``fluid_forces.nc`` of an ``ibamr`` trial from its chunks.

    With the control volume (the chunks say whether it was on): the force on the body per unit
    length is ``surface_force - momentum_flux + annulus_force - d/dt (enclosed_momentum -
    body_momentum)``, the
    moment likewise (see :mod:`fishbeam.controlvolume`); every term stays in the dataset as its
    own variable, with ``total_force`` the force on the body and ``total_surface_traction`` the
    method's raw offset-surface traction. A dump whose fluid is at rest while the body moves (the
    dump before an impulsive start, as IBAMR's step 0 of a run whose body starts moving at once) is
    left out, and the attribute ``dumps_excluded`` says so: the force there is an impulse, and the
    enclosed momentum jumps just after it, so no time derivative may span it.
    """
    ds = concat_chunks(chunks)
    control = bool(ds.attrs.get("control_volume", 0))
    excluded = []
    if control and "impulsive_start" in ds:  # see the docstring
        start = ds.impulsive_start.values.astype(bool)
        excluded = [f"{v:.9g}" for v in ds.time.values[start]]
        ds = ds.isel(time=~start).drop_vars("impulsive_start")
        if excluded and ds.sizes["time"] < 2:
            raise InputError(
                f"the dump(s) at t = {', '.join(excluded)} hold the fluid at rest while the body moves (an "
                "impulsive start) and are left out; the control volume needs at least 2 other dumps to "
                f"differentiate across, got {ds.sizes['time']}"
            )
    if "interior_velocity_misfit" in ds:
        worst = float(np.nanmax(ds.interior_velocity_misfit.values, initial=0.0))
        if control and worst > interior_misfit:
            warnings.warn(
                f"the fluid inside the body does not move with it (interior-velocity misfit up to {worst:.2f} "
                f"of the body's speed, beyond {interior_misfit}): the moving control volume assumes an "
                "immersed-boundary interior that does, and its correction does not apply to this flow "
                "(set the trial's control_volume to false)",
                stacklevel=2,
            )
    t, s = ds.time.values, ds.s.values
    ds_seg = np.full(s.size, 2 * s[0])  # segments are uniform from s = 0: twice the first centre
    raw = ds.surface_force.values
    extra = {name: ds[name] for name in ds.data_vars}
    total_raw = (raw * ds_seg[None, :, None]).sum(axis=1)
    extra["total_surface_traction"] = xr.DataArray(
        total_raw,
        dims=("time", "component_world"),
        attrs=attrs("N", "net traction on the offset surface (the method's raw force)", frame="world"),
    )
    if control:
        rate, schemes = cv.time_rate(ds.enclosed_momentum.values - ds.body_momentum.values, t)
        arate, _ = cv.time_rate(ds.enclosed_angular_momentum.values - ds.body_angular_momentum.values, t)
        # the annular faces at the segment edges (zero over the body; chunks written before they
        # were computed hold none)
        a_force = ds.annulus_force.values if "annulus_force" in ds else 0.0
        a_moment = ds.annulus_moment.values if "annulus_moment" in ds else 0.0
        force = raw - ds.momentum_flux.values + a_force - rate
        moment = (
            ds.surface_moment.values
            - ds.flux_moment.values
            + a_moment
            - arate
            - (ds.enclosed_transport.values - ds.body_transport.values)
        )
        extra["momentum_rate"] = xr.DataArray(
            rate,
            dims=("time", "s", "component_world"),
            attrs=attrs(
                "N m-1",
                "d/dt (enclosed_momentum - body_momentum): the shell's momentum rate per unit length",
                frame="world",
            ),
        )
        extra["angular_momentum_rate"] = xr.DataArray(
            arate,
            dims=("time", "s"),
            attrs=attrs("N", "d/dt (enclosed_angular_momentum - body_angular_momentum) per unit length"),
        )
        extra["rate_scheme"] = xr.DataArray(
            np.array(schemes, dtype=object),
            dims=("time",),
            attrs={"long_name": "finite-difference formula of the time derivative at each dump"},
        )
        for name, total_of in (("total_momentum_flux", "momentum_flux"), ("total_momentum_rate", "momentum_rate")):
            v = extra[total_of].values
            extra[name] = xr.DataArray(
                (v * ds_seg[None, :, None]).sum(axis=1),
                dims=("time", "component_world"),
                attrs=attrs("N", f"{total_of.replace('_', ' ')} over the whole body", frame="world"),
            )
    else:
        force, moment = raw, ds.surface_moment.values
    total = (force * ds_seg[None, :, None]).sum(axis=1)
    out = fluid_forces_dataset(
        t,
        s,
        force,
        moment,
        total,
        "ibamr",
        extra={k: (v.dims, v.values, v.attrs) for k, v in extra.items()},
        time_attrs=ds.time.attrs,
        s_attrs=ds.s.attrs,
        **ds.attrs,
    )
    out.attrs["surface_offset_in_finest_cells"] = float(ds.attrs["surface_offset_in_finest_cells"])
    if excluded:
        out.attrs["dumps_excluded"] = (
            f"t = {', '.join(excluded)}: the fluid is at rest while the body moves (an impulsive start); "
            "the force there is an impulse, and no time derivative spans it"
        )
    out.attrs["force_definition"] = (
        "surface_force - momentum_flux + annulus_force - momentum_rate (moving control volume)"
        if control
        else "surface_force (the method's offset-surface traction, no control volume)"
    )
    return out
