"""A trial's fluid forces at another surface offset (one job over all dumps), for the uncertainty stage."""

import xarray as xr
from _common import cfd_units, setup_logging, unit_attributes

from fishbeam.fluidforces import ControlVolume, SurfaceParameters
from fishbeam.io import save_dataset
from fishbeam.stages import fluid_chunk, fluid_forces, open_trial

log = setup_logging(snakemake)
p = snakemake.params
c = p.checks
kin, morph = open_trial(
    snakemake.input.kinematics, snakemake.input.morphology, c["arc_length_tolerance"], c["morphology_extent_tolerance"]
)
with xr.open_dataset(snakemake.input.frame) as fr:
    frame = fr.load()
chunk = fluid_chunk(
    p.dumps,
    0,
    1,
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
ds = fluid_forces("ibamr", chunks=[chunk])
ds.attrs.update(unit_attributes(p))
save_dataset(ds, snakemake.output[0], "fluid_forces", {**p.surface, **p.control, **p.variables, **p.fluid, **p.units})
