"""kinematics.nc and morphology.nc of IBAMR's eel3d run, from its definitions and rigid-motion files."""

from _common import setup_logging

from fishbeam.adapters.eel3d import eel_inputs
from fishbeam.io import save_dataset

log = setup_logging(snakemake)
i = snakemake.input
kin, morph, info = eel_inputs(i.input_file, i.vertex, i.com, i.rot, i.trans, i.dump, console_log=i.console)
log.info(
    "eel3d: %d times, %d stations; structure volume %.6g; COM table misfit %.2g",
    kin.sizes["time"],
    kin.sizes["s"],
    morph.attrs["structure_volume"],
    info["com_table_misfit"],
)
save_dataset(kin, snakemake.output.kinematics, "eel3d_inputs", info)
save_dataset(morph, snakemake.output.morphology, "eel3d_inputs", info)
