"""A trial's uncertainty figure: M at a few body positions with its bands; the band-width map."""

import xarray as xr
from _common import setup_logging

from fishbeam import plots
from fishbeam.body.signals import dominant_period

log = setup_logging(snakemake)
with xr.open_dataset(snakemake.input.uncertainty) as unc:
    unc = unc.load()
period = dominant_period(unc.time.values, unc.bending_moment.values)
fig = plots.uncertainty_figure(unc, period, float(unc.s[-1]), bool(snakemake.params.units["nondimensional"]))
plots.save(fig, snakemake.output.png, snakemake.output.pdf)
