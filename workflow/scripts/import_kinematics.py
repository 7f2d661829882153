"""A trial's kinematics.nc from its tracker file (fishbeam.adapters.trackers)."""

from _common import setup_logging

from fishbeam.io import save_dataset
from fishbeam.adapters.trackers import import_kinematics, settings_from_mapping

log = setup_logging(snakemake)
p = snakemake.params
source = snakemake.input.get("settings", "config import_kinematics")
settings = settings_from_mapping(p.settings, str(source))
c = snakemake.config["checks"]  # acceptance checks: not a param, so changing one re-runs nothing
kin = import_kinematics(snakemake.input.tracks, p.format, settings, max_smoothing_fraction=c["max_smoothing_fraction"])
log.info(
    "%d frames, body length %.6g m (raw lengths %s), %d points filled, %d below the likelihood threshold",
    kin.sizes["time"],
    kin.attrs["body_length"],
    kin.attrs["raw_length_relative_range"],
    kin.attrs["points_filled"],
    kin.attrs["points_below_likelihood"],
)
save_dataset(kin, snakemake.output[0], "import_kinematics", {"format": p.format, **p.settings})
