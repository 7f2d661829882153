"""A trial's fluid_forces.nc from its fluid source (fishbeam.stages.fluid.fluid_forces chooses)."""

import xarray as xr
from _common import fluid_properties, nondimensional, setup_logging, unit_attributes

from fishbeam.io import save_dataset
from fishbeam.fluid.reduced_order import ResistiveCoefficients
from fishbeam.stages.fluid import fluid_forces
from fishbeam.stages.trial import TrialChecks, open_kinematics_checked, open_trial

log = setup_logging(snakemake)
p, i = snakemake.params, snakemake.input


def load(path):
    with xr.open_dataset(path) as ds:
        return ds.load()


c = snakemake.config["checks"]  # acceptance checks: not a param, so changing one re-runs nothing
kin = morph = None
if "morphology" in i.keys():
    uses_fluid = p.source in ("rft", "ebt")  # the fluid's properties enter these forces
    kin, morph = open_trial(
        i.kinematics,
        i.morphology,
        TrialChecks.from_config(c),
        nondimensional=nondimensional(p),
        fluid=fluid_properties(p) if uses_fluid else None,
    )
elif "kinematics" in i.keys():
    kin = open_kinematics_checked(i.kinematics, TrialChecks.from_config(c), nondimensional=nondimensional(p))
r = p.reduced
ds = fluid_forces(
    p.source,
    chunks=[load(c) for c in i.chunks] if "chunks" in i.keys() else None,
    precomputed=i.get("precomputed"),
    kin=kin,
    frame=load(i.frame) if "frame" in i.keys() else None,
    morph=morph,
    fluid_density=p.fluid["fluid_density"],
    viscosity=p.fluid["viscosity"],
    reduced=ResistiveCoefficients(r["resistive_model"], r["wavelength"], r["normal_drag"], r["tangential_drag"])
    if r
    else None,
    derivative_scheme=p.derivative_scheme,
    coverage_tolerance=c["fluid_coverage_tolerance"],
    max_interior_misfit=c["max_interior_misfit"],
    max_time_offset_fraction=c["max_time_offset_fraction"],
)
ds.attrs.update(unit_attributes(p))
log.info("fluid forces at %d times", ds.sizes["time"])
params = {"source": p.source, **p.units}
if p.source in ("rft", "ebt"):
    params.update(p.reduced, derivative_scheme=p.derivative_scheme, **p.fluid)
save_dataset(ds, snakemake.output[0], "fluid_forces", params)
