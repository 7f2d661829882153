"""Per-dump fluid-force terms of one chunk of a trial's IBAMR dumps at every offset it needs (one read per dump)."""

import logging

import xarray as xr
from _common import cfd_units, fluid_properties, nondimensional, setup_logging

from fishbeam.fluid.ibamr.extraction import ControlVolume, GridChecks, IBAMRCase, PressureReference, SurfaceParameters
from fishbeam.io import save_dataset
from fishbeam.stages.ibamr import fluid_chunks
from fishbeam.stages.trial import TrialChecks, open_trial

log = setup_logging(snakemake)
i, p = snakemake.input, snakemake.params
c = snakemake.config["checks"]  # acceptance checks: not a param, so changing one re-runs nothing
kin, morph = open_trial(
    i.kinematics, i.morphology, TrialChecks.from_config(c), nondimensional=nondimensional(p), fluid=fluid_properties(p)
)
with xr.open_dataset(i.frame) as fr:
    frame = fr.load()
chunks = fluid_chunks(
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
    offsets=p.offsets,
    progress=logging.getLogger("fishbeam").info,
)
for path, offset in zip(snakemake.output, p.offsets):  # one file per offset, in the rule's order
    ds = chunks[offset]
    if "time" not in ds.dims:
        log.info("no dumps in this chunk")
    params = {**p.surface, "offset": offset, **p.control, **p.variables, **p.fluid, **p.units}
    save_dataset(ds, path, "fluid_forces_chunk", params)
