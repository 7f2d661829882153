"""Power of a trial (S17-S19)."""

import xarray as xr
from _common import nondimensional, setup_logging, unit_attributes

from fishbeam.io import save_dataset
from fishbeam.stages.power import power
from fishbeam.stages.trial import TrialChecks, open_trial

log = setup_logging(snakemake)
p = snakemake.params
c = snakemake.config["checks"]  # acceptance checks: not a param, so changing one re-runs nothing
kin, morph = open_trial(
    snakemake.input.kinematics, snakemake.input.morphology, TrialChecks.from_config(c), nondimensional=nondimensional(p)
)
with xr.open_dataset(snakemake.input.fluid) as fl:
    ds = power(
        kin,
        morph,
        fl.load(),
        p.derivative_scheme,
        p.smoothing,
    )
ds.attrs.update(unit_attributes(p))
log.info("mean power to the fluid: %.3g W", float(ds.total_fluid_power.mean()))
log.info("%s", ds.attrs["kinematics_times_used"])
save_dataset(ds, snakemake.output[0], "power", {"derivative_scheme": p.derivative_scheme, "smoothing": p.smoothing})
