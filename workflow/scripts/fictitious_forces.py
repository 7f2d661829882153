"""Head frame and fictitious forces of a trial."""

from _common import setup_logging, unit_attributes

from fishbeam.io import save_dataset
from fishbeam.morphology import open_morphology
from fishbeam.stages import fictitious, open_kinematics

log = setup_logging(snakemake)
f = snakemake.params.frames
ds = fictitious(
    open_kinematics(snakemake.input.kinematics),
    open_morphology(snakemake.input.morphology),
    f["head_fraction"],
    f["plane"],
    f["derivative_scheme"],
    f["smoothing"],
)
ds.attrs.update(unit_attributes(snakemake.params))
log.info("max distance from the deformation plane: %.3g m", float(abs(ds.out_of_plane).max()))
save_dataset(ds, snakemake.output[0], "fictitious_forces", f)
