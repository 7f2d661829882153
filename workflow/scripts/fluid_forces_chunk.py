"""Per-dump fluid-force terms of one chunk of a trial's IBAMR dumps."""

import logging

import xarray as xr
from _common import cfd_units, fluid_properties, nondimensional, setup_logging

from fishbeam.fluid.ibamr.extraction import ControlVolume, GridChecks, IBAMRCase, PressureReference, SurfaceParameters
from fishbeam.io import save_dataset
from fishbeam.stages.ibamr import fluid_chunk
from fishbeam.stages.trial import TrialChecks, open_trial

log = setup_logging(snakemake)
i, p = snakemake.input, snakemake.params
c = snakemake.config["checks"]  # acceptance checks: not a param, so changing one re-runs nothing
kin, morph = open_trial(
    i.kinematics, i.morphology, TrialChecks.from_config(c), nondimensional=nondimensional(p), fluid=fluid_properties(p)
)
with xr.open_dataset(i.frame) as fr:
    frame = fr.load()
ds = fluid_chunk(
    p.dumps,
    p.chunk,
    p.dumps_per_chunk,
    kin,
    frame,
    morph,
    case=IBAMRCase(
        p.fluid["fluid_density"],
        p.fluid["viscosity"],
        units=cfd_units(p),
        surface=SurfaceParameters(**p.surface),
        control=ControlVolume(**p.control),
        pressure_reference=PressureReference.from_config(p.pressure_reference),
        pressure=p.variables["pressure"],
        velocity=p.variables["velocity"],
        checks=GridChecks.from_config(c),
    ),
    progress=logging.getLogger("fishbeam").info,
)
if "time" not in ds.dims:
    log.info("no dumps in this chunk")
save_dataset(
    ds, snakemake.output[0], "fluid_forces_chunk", {**p.surface, **p.control, **p.variables, **p.fluid, **p.units}
)
