"""The ``ibamr`` fluid source's last step: its chunks gathered into ``fluid_forces.nc``, with the
control volume's time derivatives taken across dumps."""

from __future__ import annotations


import numpy as np
import xarray as xr

from fishbeam.fluid.dataset import fluid_forces_dataset, segment_lengths
from fishbeam.fluid.ibamr import controlvolume as cv
from fishbeam.io import InputError, attrs


def concat_chunks(chunks) -> xr.Dataset:
    """Per-chunk datasets of :func:`fishbeam.fluid.ibamr.extraction.ibamr_chunk` in one, ordered by time."""
    chunks = [c for c in chunks if "time" in c.dims and c.sizes["time"]]
    if not chunks:
        raise InputError("no fluid-force chunk holds any dump")
    ds = xr.concat(chunks, dim="time", combine_attrs="override").sortby("time")
    if np.any(np.diff(ds.time.values) <= 0):
        raise InputError("fluid-force chunks overlap in time (a dump processed twice?)")
    return ds


MAX_INTERIOR_MISFIT = 0.5  # interior-velocity misfit beyond which the control volume is said not to apply
MAX_TIME_OFFSET_FRACTION = 0.02  # kinematics and dumps out of step by more (of a beat): refused


def time_offset(ds: xr.Dataset, max_interior_misfit=MAX_INTERIOR_MISFIT):
    """(offset [s] or None, how it was found): the shift of the kinematics in time at which the
    fluid inside the body moves with the body best, from the misfit probed at shifts around each
    dump's time (a parabola through the mean squared misfit of the dumps whose interior follows the
    body; an offset at the edge of the probed range is a lower bound). None where no dump's
    interior follows the body (a flow that does not move with the body inside it tells nothing)."""
    if "interior_velocity_misfit_shifted" not in ds:
        return None, "not probed"
    m = ds.interior_velocity_misfit_shifted.transpose("time", "probe").values
    tau = ds.probe_shift.values
    with np.errstate(invalid="ignore"):
        follows = np.nanmin(np.where(np.isfinite(m), m, np.inf), axis=1) < max_interior_misfit
    m = m[follows]
    if m.shape[0] == 0:
        return None, "not measurable: the fluid inside the body does not follow it"
    inside = np.all(np.isfinite(m), axis=1)  # dumps whose every probe lies inside the kinematics
    if inside.any():
        m = m[inside]
    ok = np.all(np.isfinite(m), axis=0)
    if ok.sum() < 3:
        return None, "not measurable: too few probed shifts inside the kinematics"
    mean = np.mean(m[:, ok] ** 2, axis=0)
    t = tau[ok]
    best = int(np.argmin(mean))
    if best in (0, t.size - 1):
        return float(t[best]), f"at least {abs(t[best]):.3g} s (the edge of the probed shifts)"
    a, b, _ = np.polyfit(t, mean, 2)
    vertex = -b / (2 * a) if a > 0 else float(t[best])
    return float(np.clip(vertex, t[0], t[-1])), f"from {m.shape[0]} dump(s) whose interior follows the body"


def gather_ibamr(
    chunks, max_interior_misfit=MAX_INTERIOR_MISFIT, max_time_offset_fraction=MAX_TIME_OFFSET_FRACTION
) -> xr.Dataset:
    """``fluid_forces.nc`` of an ``ibamr`` trial from its chunks.

    With the control volume (the chunks say whether it was on): the force on the body per unit
    length is ``surface_force - momentum_flux + annulus_force - d/dt (enclosed_momentum -
    body_momentum)``, the
    moment likewise (see :mod:`fishbeam.fluid.ibamr.controlvolume`); every term stays in the dataset as its
    own variable, with ``total_force`` the force on the body and ``total_surface_traction`` the
    method's raw offset-surface traction. A dump whose fluid is at rest while the body moves (the
    dump before an impulsive start, as IBAMR's step 0 of a run whose body starts moving at once) is
    left out, and the attribute ``dumps_excluded`` says so: the force there is an impulse, and the
    enclosed momentum jumps just after it, so no time derivative may span it.
    """
    ds = concat_chunks(chunks)
    control = bool(ds.attrs.get("control_volume", 0))
    offset, how = time_offset(ds)  # measured where the interior follows the body, whatever is accepted
    ds.attrs["kinematics_time_offset"] = f"{offset:.6g} s ({how})" if offset is not None else how
    reference = float(ds.attrs.get("time_offset_reference", np.nan))
    if offset is not None and abs(offset) > max_time_offset_fraction * reference:
        raise InputError(
            f"the kinematics and the dumps are out of step: the fluid inside the body moves with the body best "
            f"with the kinematics shifted by {offset:.4g} s ({how}), {abs(offset) / reference:.3g} of "
            f"{ds.attrs.get('time_offset_reference_source', 'the reference time')} ({reference:.4g} s; at most "
            f"{max_time_offset_fraction:g}, checks.max_time_offset_fraction): are the kinematics' times the "
            "dumps' (the same origin and units)?"
        )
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
        if control and worst > max_interior_misfit:
            raise InputError(
                f"the fluid inside the body does not move with it (interior-velocity misfit up to {worst:.2f} "
                f"of the body's speed, beyond {max_interior_misfit:g}, checks.max_interior_misfit): the moving control "
                "volume assumes an immersed-boundary interior that does, and its correction does not apply to "
                "this flow. Set the trial's control_volume column to false (the method's raw traction), or raise "
                "checks.max_interior_misfit if this is deliberate"
            )
    t, s = ds.time.values, ds.s.values
    ds_seg = segment_lengths(ds)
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
        s_bounds=ds.s_bounds.values,
        **ds.attrs,
    )
    out.attrs["surface_offset_in_finest_cells"] = float(ds.attrs["surface_offset_in_finest_cells"])
    if "probe_shift" in ds.coords:
        out = out.assign_coords(probe_shift=ds.probe_shift)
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
