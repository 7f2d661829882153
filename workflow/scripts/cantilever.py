"""Cantilever validation (method Fig. S2A): simulate, compare with the elastica, plot."""

from _common import setup_logging

from fishbeam import plots
from fishbeam.io import save_dataset, write_json
from fishbeam.validation.reference.beams import Cantilever
from fishbeam.validation.beams import cantilever_study

log = setup_logging(snakemake)
cfg = snakemake.params.cfg
sim, summary = cantilever_study(
    Cantilever(),
    n_default=cfg["n"],
    refinement=cfg["refinement"],
    dt=cfg["time_step"],
    bar=cfg["bar_fraction_of_length"],
    hermite_refinement=cfg["hermite_refinement"],
    progress=log.info,
)
log.info("tip error %.3e of the length", summary["error_fraction_of_length"])
save_dataset(sim, snakemake.output.nc, "cantilever", cfg)
write_json(summary, snakemake.output.json)
plots.save(plots.cantilever_figure(sim, summary), snakemake.output.png, snakemake.output.pdf)
