"""Per-dump fluid-force terms of one chunk of a trial's IBAMR dumps."""

from _common import fluid_chunk_terms, setup_logging

from fishbeam.io import save_dataset

log = setup_logging(snakemake)
p = snakemake.params
ds = fluid_chunk_terms(snakemake, p.chunk, p.dumps_per_chunk, p.surface)
if "time" not in ds.dims:
    log.info("no dumps in this chunk")
save_dataset(
    ds, snakemake.output[0], "fluid_forces_chunk", {**p.surface, **p.control, **p.variables, **p.fluid, **p.units}
)
