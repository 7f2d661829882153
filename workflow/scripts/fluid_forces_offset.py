"""A trial's fluid forces at another surface offset, gathered from its chunks, for the uncertainty stage."""

from _common import setup_logging, unit_attributes

from fishbeam.io import read_netcdf, save_dataset
from fishbeam.fluid.ibamr.gather import gather_ibamr

log = setup_logging(snakemake)
p = snakemake.params


c = snakemake.config["checks"]  # acceptance checks: not a param, so changing one re-runs nothing
ds = gather_ibamr(
    [read_netcdf(f) for f in snakemake.input.chunks],
    max_interior_misfit=c["max_interior_misfit"],
    max_time_offset_fraction=c["max_time_offset_fraction"],
)
ds.attrs.update(unit_attributes(p))
log.info("fluid forces at offset %s at %d times", p.surface["offset"], ds.sizes["time"])
save_dataset(ds, snakemake.output[0], "fluid_forces", {**p.surface, **p.control, **p.variables, **p.fluid, **p.units})
