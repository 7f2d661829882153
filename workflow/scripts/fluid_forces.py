"""A trial's fluid_forces.nc from its source: IBAMR chunks gathered, a precomputed file, or a reduced-order model."""

import xarray as xr
from _common import fluid_properties, nondimensional, setup_logging, unit_attributes

from fishbeam.io import save_dataset
from fishbeam.fluid.ibamr.gather import gather_ibamr
from fishbeam.fluid.precomputed import precomputed
from fishbeam.fluid.reduced_order import ResistiveCoefficients, reduced_fluid_forces
from fishbeam.stages.trial import TrialChecks, open_kinematics_checked, open_trial

log = setup_logging(snakemake)
p, i = snakemake.params, snakemake.input


def load(path):
    with xr.open_dataset(path) as ds:
        return ds.load()


c = snakemake.config["checks"]  # acceptance checks: not a param, so changing one re-runs nothing
checks = TrialChecks.from_config(c)
if p.source == "ibamr":
    ds = gather_ibamr(
        [load(f) for f in i.chunks],
        max_interior_misfit=c["max_interior_misfit"],
        max_time_offset_fraction=c["max_time_offset_fraction"],
    )
elif p.source == "precomputed":
    kin = open_kinematics_checked(i.kinematics, checks, nondimensional=nondimensional(p))
    ds = precomputed(i.precomputed, kin, c["fluid_coverage_tolerance"])
else:  # rft, ebt: the fluid's properties enter these forces
    kin, morph = open_trial(
        i.kinematics, i.morphology, checks, nondimensional=nondimensional(p), fluid=fluid_properties(p)
    )
    r = p.reduced
    ds = reduced_fluid_forces(
        kin,
        load(i.frame),
        morph,
        p.source,
        fluid_density=p.fluid["fluid_density"],
        viscosity=p.fluid["viscosity"],
        coefficients=ResistiveCoefficients(
            r["resistive_model"], r["wavelength"], r["normal_drag"], r["tangential_drag"]
        ),
        derivative_scheme=p.derivative_scheme,
    )
ds.attrs.update(unit_attributes(p))
log.info("fluid forces at %d times", ds.sizes["time"])
params = {"source": p.source, **p.units}
if p.source in ("rft", "ebt"):
    params.update(p.reduced, derivative_scheme=p.derivative_scheme, **p.fluid)
save_dataset(ds, snakemake.output[0], "fluid_forces", params)
