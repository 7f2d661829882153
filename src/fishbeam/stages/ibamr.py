"""The IBAMR extraction stage: per-dump fluid-force terms of one chunk of a trial's dumps."""

from __future__ import annotations

import xarray as xr

from fishbeam.fluid.ibamr.extraction import (
    ControlVolume,
    GridChecks,
    PressureReference,
    SurfaceParameters,
    finest_cell,
    ibamr_chunk,
    trial_dumps,
)
from fishbeam.units import CFDUnits


def fluid_chunk(
    dumps_dir,
    chunk,
    dumps_per_chunk,
    kin,
    frame,
    morph,
    *,
    units: CFDUnits,
    fluid_density,
    viscosity,
    surface: SurfaceParameters,
    control: ControlVolume,
    pressure="P",
    velocity="U",
    progress=None,
    pressure_reference: PressureReference = PressureReference(),
    checks: GridChecks = GridChecks(),
):
    """Per-dump fluid-force terms of chunk ``chunk`` (0-based) of a trial's dumps in blocks of
    ``dumps_per_chunk`` (``None``: all of them, one chunk).

    ``fluid_density`` [kg m-3] and ``viscosity`` [Pa s] are SI; ``units`` says what one CFD unit
    is. The offset in cells refers to the finest cell of all the trial's dumps, so every chunk
    builds the same surface."""
    mine, every = trial_dumps(dumps_dir, chunk, dumps_per_chunk)
    if not mine:
        return xr.Dataset()
    return ibamr_chunk(
        mine,
        kin,
        frame,
        morph,
        units=units,
        fluid_density=fluid_density,
        viscosity=viscosity,
        surface=surface,
        control=control,
        finest=finest_cell(every, units),
        pressure=pressure,
        velocity=velocity,
        progress=progress,
        pressure_reference=pressure_reference,
        checks=checks,
    )
