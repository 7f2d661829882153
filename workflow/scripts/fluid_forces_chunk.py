"""Per-dump fluid-force terms of one chunk of a trial's IBAMR dumps."""

import xarray as xr
from _common import cfd_units, setup_logging

from fishbeam.fluidforces import ControlVolume, SurfaceParameters
from fishbeam.io import save_dataset
from fishbeam.stages import fluid_chunk, open_trial

log = setup_logging(snakemake)
p = snakemake.params
c = p.checks
kin, morph = open_trial(
    snakemake.input.kinematics, snakemake.input.morphology, c["arc_length_tolerance"], c["morphology_extent_tolerance"]
)
with xr.open_dataset(snakemake.input.frame) as fr:
    frame = fr.load()
ds = fluid_chunk(
    p.dumps,
    p.chunk,
    p.n_chunks,
    kin,
    frame,
    morph,
    cfd_units(p),
    p.fluid["fluid_density"],
    p.fluid["viscosity"],
    SurfaceParameters(**p.surface),
    ControlVolume(**p.control),
    p.variables["pressure"],
    p.variables["velocity"],
    progress=log.info,
)
if "time" not in ds.dims:
    log.info("no dumps in this chunk")
save_dataset(
    ds, snakemake.output[0], "fluid_forces_chunk", {**p.surface, **p.control, **p.variables, **p.fluid, **p.units}
)
