"""Per-trial maps: curvature, bending moment, power, fluid force over s/l and t/T."""

import numpy as np
import xarray as xr
from _common import setup_logging

from fishbeam import plots

log = setup_logging(snakemake)
i = snakemake.input
with xr.open_dataset(i.fictitious) as fr, xr.open_dataset(i.internal) as inv, xr.open_dataset(i.power) as pw, \
        xr.open_dataset(i.fluid) as fl:
    # the beat period from the dominant frequency of the tail's lateral motion
    eta = fr.eta.isel(s=-1).values
    spec = np.abs(np.fft.rfft(eta - eta.mean()))
    freqs = np.fft.rfftfreq(eta.size, float(np.mean(np.diff(fr.time.values))))
    period = 1.0 / freqs[1 + np.argmax(spec[1:])]
    fig = plots.trial_maps(fr.load(), inv.load(), pw.load(), fl.load(), period, float(fr.s[-1]))
plots.save(fig, snakemake.output.png, snakemake.output.pdf)
