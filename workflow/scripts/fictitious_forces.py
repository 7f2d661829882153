"""Head frame and fictitious forces of a trial."""

from _common import nondimensional, setup_logging, unit_attributes

from fishbeam.io import save_dataset
from fishbeam.stages.frames import fictitious
from fishbeam.stages.trial import TrialChecks, open_trial

log = setup_logging(snakemake)
f = snakemake.params.frames
c = snakemake.config["checks"]  # acceptance checks: not a param, so changing one re-runs nothing
kin, morph = open_trial(
    snakemake.input.kinematics,
    snakemake.input.morphology,
    TrialChecks.from_config(c),
    nondimensional=nondimensional(snakemake.params),
)
ds = fictitious(
    kin,
    morph,
    f["head_fraction"],
    f["plane"],
    f["derivative_scheme"],
    f["smoothing"],
    max_smoothing_fraction=c["max_smoothing_fraction"],
    max_out_of_plane_fraction=c["max_out_of_plane_fraction"],
)
ds.attrs.update(unit_attributes(snakemake.params))
log.info("max distance from the deformation plane: %.3g m", float(abs(ds.out_of_plane).max()))
save_dataset(ds, snakemake.output[0], "fictitious_forces", f)
