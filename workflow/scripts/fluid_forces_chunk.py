"""Per-dump fluid-force terms of one chunk of a trial's IBAMR dumps."""

import logging

import xarray as xr
from _common import cfd_units, setup_logging

from fishbeam.fluid.ibamr.extraction import ControlVolume, GridChecks, PressureReference, SurfaceParameters
from fishbeam.io import save_dataset
from fishbeam.stages.ibamr import fluid_chunk
from fishbeam.stages.trial import TrialChecks, open_trial

log = setup_logging(snakemake)
i, p = snakemake.input, snakemake.params
c = snakemake.config["checks"]  # acceptance checks: not a param, so changing one re-runs nothing
kin, morph = open_trial(i.kinematics, i.morphology, TrialChecks.from_config(c))
with xr.open_dataset(i.frame) as fr:
    frame = fr.load()
ds = fluid_chunk(
    p.dumps,
    p.chunk,
    p.dumps_per_chunk,
    kin,
    frame,
    morph,
    units=cfd_units(p),
    fluid_density=p.fluid["fluid_density"],
    viscosity=p.fluid["viscosity"],
    surface=SurfaceParameters(**p.surface),
    control=ControlVolume(**p.control),
    pressure=p.variables["pressure"],
    velocity=p.variables["velocity"],
    progress=logging.getLogger("fishbeam").info,
    pressure_reference=PressureReference.from_config(p.pressure_reference),
    checks=GridChecks.from_config(c),
)
if "time" not in ds.dims:
    log.info("no dumps in this chunk")
save_dataset(
    ds, snakemake.output[0], "fluid_forces_chunk", {**p.surface, **p.control, **p.variables, **p.fluid, **p.units}
)
