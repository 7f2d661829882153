"""One function per workflow stage, composing the library modules (the workflow scripts only
read inputs, call one of these and write outputs)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from . import fluid as _fluid
from . import frames as _frames
from . import inverse as _inverse
from . import power as _power
from .fluidforces import (
    CFDUnits,
    ControlVolume,
    PressureReference,
    SurfaceParameters,
    finest_cell,
    ibamr_chunk,
    trial_dumps,
)
from .io import InputError, attrs
from .kinematics import check_arc_length, open_kinematics
from .loads import on_kinematics_grid, overlap
from .morphology import check_against_body, on_grid, open_morphology
from .reduced import ResistiveCoefficients, reduced_fluid_forces


def open_trial(kinematics_path, morphology_path, arc_length_tolerance=0.05, extent_tolerance=0.02):
    """A trial's kinematics and morphology, each checked on its own and against each other:
    the centreline's length matches its ``s``, and the morphology spans the same body."""
    kin, morph = open_kinematics(kinematics_path), open_morphology(morphology_path)
    check_arc_length(kin, arc_length_tolerance, str(kinematics_path))
    check_against_body(morph, float(kin.s.values[-1]), extent_tolerance, str(morphology_path), str(kinematics_path))
    return kin, morph


def fictitious(kin, morph, head_fraction=0.1, plane="global", derivative_scheme="central", smoothing=0.0):
    """Head-frame kinematics and fictitious forces (``fictitious_forces.nc``)."""
    return _frames.head_frame(kin, on_grid(morph, kin.s.values), head_fraction, plane, derivative_scheme, smoothing)


def fluid_chunk(
    dumps_dir,
    chunk,
    dumps_per_chunk,
    kin,
    frame,
    morph,
    units: CFDUnits,
    fluid_density,
    viscosity,
    surface: SurfaceParameters,
    control: ControlVolume,
    pressure="P",
    velocity="U",
    progress=None,
    *,
    pressure_reference: PressureReference = PressureReference(),
):
    """Per-dump fluid-force terms of chunk ``chunk`` (0-based) of a trial's dumps in blocks of
    ``dumps_per_chunk`` (``None``: all of them, one chunk).

    The offset in cells refers to the finest cell of all the trial's dumps, so every chunk builds
    the same surface."""
    mine, every = trial_dumps(dumps_dir, chunk, dumps_per_chunk)
    if not mine:
        return xr.Dataset()
    return ibamr_chunk(
        mine,
        kin,
        frame,
        morph,
        units,
        fluid_density,
        viscosity,
        surface,
        control,
        finest_cell(every, units),
        pressure,
        velocity,
        progress,
        pressure_reference=pressure_reference,
    )


def fluid_forces(
    source,
    *,
    chunks=None,
    precomputed=None,
    kin=None,
    frame=None,
    morph=None,
    fluid_density=None,
    viscosity=None,
    reduced: ResistiveCoefficients | None = None,
    derivative_scheme="central",
):
    """``fluid_forces.nc`` of a trial from its fluid source (see :mod:`fishbeam.fluid`).

    ``ibamr``: ``chunks`` (datasets from :func:`fluid_chunk`); ``precomputed``: the file
    ``precomputed`` and ``kin``; ``rft``/``ebt``: ``kin``, ``frame``, ``morph``, ``fluid_density``,
    ``viscosity``, ``reduced`` and the derivative scheme.
    """
    if source == "ibamr":
        return _fluid.gather_ibamr(chunks)
    if source == "precomputed":
        return _fluid.precomputed(precomputed, kin)
    if source in ("rft", "ebt"):
        return reduced_fluid_forces(
            kin, frame, morph, source, fluid_density, viscosity, reduced or ResistiveCoefficients(), derivative_scheme
        )
    raise InputError(f"unknown fluid source {source!r}; choose one of {_fluid.SOURCES}")


def internal_forces(
    frame: xr.Dataset, fluid: xr.Dataset, morph, n_control=12, spline_degree=5, fixed_ends=True, solver="linear"
) -> xr.Dataset:
    """Inverse dynamics at the kinematics times the fluid forces cover (``internal_forces.nc``).

    The world-frame fluid forces are interpolated to the kinematics' (time, s) grid and rotated
    into the head frame of ``frame`` (the fictitious-force stage's output): the one rotation."""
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
        fixed_ends,
        solver,
    )
    out["fluid_force"] = (
        ("time", "s", "component"),
        loads["force"],
        attrs("N m-1", "fluid force used (interpolated, head frame)", frame="head"),
    )
    out["curvature"] = fr.curvature
    out.attrs["fluid_force_interpolation"] = (
        "cubic spline in time from the fluid-force times, linear in s from "
        "segment centres (end values held), then rotated into the head frame "
        "of fictitious_forces.nc; no extrapolation"
    )
    return out


def power(kin, morph, fluid: xr.Dataset, derivative_scheme="central", smoothing=0.0) -> xr.Dataset:
    """``power.nc`` at the kinematics times the fluid forces cover."""
    mask = overlap(kin.time.values, fluid.time.values)
    k = kin.isel(time=np.flatnonzero(mask))
    loads = on_kinematics_grid(fluid, k.time.values, k.s.values)
    return _power.power(k, on_grid(morph, k.s.values), loads["force_world"], derivative_scheme, smoothing)
