"""A trial's fluid_forces.nc: gather the IBAMR chunks, or convert a precomputed file."""

import xarray as xr
from _common import setup_logging

from fishbeam.io import save_dataset
from fishbeam.loads import concat_chunks, from_precomputed
from fishbeam.morphology import open_morphology
from fishbeam.reduced import ResistiveCoefficients, reduced_fluid_forces
from fishbeam.stages import open_kinematics

log = setup_logging(snakemake)
p = snakemake.params
if p.source == "ibamr":
    chunks = []
    for path in snakemake.input.chunks:
        with xr.open_dataset(path) as ds:
            chunks.append(ds.load())
    chunks = [c for c in chunks if "time" in c.dims]
    ds = concat_chunks(chunks)  # save_dataset replaces the chunks' provenance with this stage's
elif p.source == "precomputed":
    ds = from_precomputed(snakemake.input.precomputed, open_kinematics(snakemake.input.kinematics), p.head_fraction, p.plane)
else:  # rft, ebt: reduced-order models from the kinematics alone
    r = p.reduced
    coeffs = ResistiveCoefficients(r["resistive_model"], r["wavelength"], r["normal_drag"], r["tangential_drag"])
    ds = reduced_fluid_forces(open_kinematics(snakemake.input.kinematics), open_morphology(snakemake.input.morphology),
                              p.source, p.fluid["fluid_density"], p.fluid["viscosity"], coeffs, p.head_fraction, p.plane,
                              p.derivative_scheme)
log.info("fluid forces at %d times", ds.sizes["time"])
params = {"source": p.source, "head_fraction": p.head_fraction, "plane": p.plane}
if p.source in ("rft", "ebt"):
    params.update(p.reduced, derivative_scheme=p.derivative_scheme, **p.fluid)
save_dataset(ds, snakemake.output[0], "fluid_forces", params)
