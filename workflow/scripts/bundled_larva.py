"""Write the bundled larva trial: kinematics, morphology, true fluid forces and IBAMR dumps."""

import shutil

from _common import setup_logging

from fishbeam.io import save_dataset
from fishbeam.validation.reference.larva import LarvaTrial

log = setup_logging(snakemake)
cfg = snakemake.params.cfg
trial = LarvaTrial(**cfg)
out = snakemake.output
save_dataset(trial.kinematics(), out.kinematics, "bundled_larva", cfg)
save_dataset(trial.morphology(), out.morphology, "bundled_larva", cfg)
save_dataset(trial.true_fluid_forces(), out.truth, "bundled_larva", cfg)
tmp = out.dumps + ".part"
shutil.rmtree(tmp, ignore_errors=True)
trial.write_dumps(tmp, progress=log.info)
shutil.move(tmp, out.dumps)
