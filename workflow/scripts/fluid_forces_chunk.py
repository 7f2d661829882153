"""Fluid forces from one chunk of a trial's IBAMR dumps."""

import xarray as xr
from _common import setup_logging

from fishbeam.fluidforces import CFDUnits, SurfaceParameters
from fishbeam.io import save_dataset
from fishbeam.morphology import open_morphology
from fishbeam.stages import fluid_chunk, open_kinematics

log = setup_logging(snakemake)
p = snakemake.params
row = p.trial
units = CFDUnits(row["cfd_length_unit"], row["cfd_time_unit"], row["cfd_mass_unit"])
ds = fluid_chunk(snakemake.input.dumps, p.chunk, p.n_chunks, open_kinematics(snakemake.input.kinematics),
                 open_morphology(snakemake.input.morphology), units, row["viscosity"], SurfaceParameters(**p.surface),
                 p.head_fraction, p.plane, p.variables["pressure"], p.variables["velocity"], progress=log.info)
if ds is None:
    log.info("no dumps in this chunk")
    ds = xr.Dataset()
params = {"chunk": p.chunk, "n_chunks": p.n_chunks, **p.surface, **p.variables, "head_fraction": p.head_fraction,
          "plane": p.plane, **row}
save_dataset(ds, snakemake.output[0], "fluid_forces_chunk", params)
