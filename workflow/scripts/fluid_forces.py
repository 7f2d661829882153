"""A trial's fluid_forces.nc: gather the IBAMR chunks, or convert a precomputed file."""

import xarray as xr
from _common import setup_logging

from fishbeam.io import save_dataset
from fishbeam.loads import concat_chunks, from_precomputed
from fishbeam.stages import open_kinematics

log = setup_logging(snakemake)
p = snakemake.params
if p.source == "ibamr":
    chunks = []
    for path in snakemake.input.chunks:
        with xr.open_dataset(path) as ds:
            chunks.append(ds.load())
    chunks = [c for c in chunks if "time" in c.dims]
    ds = concat_chunks(chunks)
    for key in ("fishbeam_stage", "fishbeam_parameters", "fishbeam_version", "Conventions"):
        ds.attrs.pop(key, None)
elif p.source == "precomputed":
    ds = from_precomputed(snakemake.input.precomputed, open_kinematics(snakemake.input.kinematics), p.head_fraction, p.plane)
else:
    raise ValueError(f"fluid source '{p.source}' is not available")
log.info("fluid forces at %d times", ds.sizes["time"])
save_dataset(ds, snakemake.output[0], "fluid_forces", {"source": p.source, "head_fraction": p.head_fraction, "plane": p.plane})
