"""A trial's figures: the maps over s/l and t/T (curvature, bending moment, power, fluid force;
the bending moments about both axes, torsion and pitch), the uncertainty figure (M at a few body
positions with its bands; the band-width map), what the bending moment is made of
(actuation.png) and its waves (waves.png)."""

import xarray as xr
from _common import setup_logging

from fishbeam import plots
from fishbeam.body.signals import dominant_period

log = setup_logging(snakemake)
i, o = snakemake.input, snakemake.output
nondimensional = bool(snakemake.params.units["nondimensional"])
with xr.open_dataset(i.fictitious) as fr, xr.open_dataset(i.internal) as inv, xr.open_dataset(i.power) as pw:
    period = dominant_period(fr.time.values, fr.curvature.values)  # the beat period
    length = float(fr.s[-1])
    plots.save(
        plots.trial_maps(fr.load(), inv.load(), pw.load(), period, length, nondimensional), o.maps_png, o.maps_pdf
    )
    plots.save(plots.spatial_maps(inv, period, length, nondimensional), o.spatial_png, o.spatial_pdf)
with xr.open_dataset(i.uncertainty) as unc:
    unc = unc.load()
period = dominant_period(unc.time.values, unc.bending_moment.values)
fig = plots.uncertainty_figure(unc, period, float(unc.s[-1]), nondimensional)
plots.save(fig, o.uncertainty_png, o.uncertainty_pdf)
with xr.open_dataset(i.contributions) as c, xr.open_dataset(i.muscle) as m, xr.open_dataset(i.waves) as w:
    length = float(c.s[-1])
    period = 1.0 / m.attrs["beat_frequency"]
    plots.save(
        plots.actuation_figure(c.load(), m.load(), period, length, nondimensional), o.actuation_png, o.actuation_pdf
    )
    plots.save(plots.waves_figure(w.load(), length), o.waves_png, o.waves_pdf)
log.info("figures of %s drawn", snakemake.wildcards.trial)
