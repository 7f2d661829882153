"""A trial's fluid forces at another surface offset (one job over all dumps), for the uncertainty stage."""

from _common import fluid_chunk_terms, setup_logging, unit_attributes

from fishbeam.io import save_dataset
from fishbeam.stages import fluid_forces

log = setup_logging(snakemake)
p = snakemake.params
ds = fluid_forces("ibamr", chunks=[fluid_chunk_terms(snakemake, 0, 1, p.surface)])
ds.attrs.update(unit_attributes(p))
save_dataset(ds, snakemake.output[0], "fluid_forces", {**p.surface, **p.control, **p.variables, **p.fluid, **p.units})
