"""Reduced-order fluid forces (RFT, EBT) against CFD for the bundled larva."""

import xarray as xr
from _common import setup_logging

from fishbeam import plots
from fishbeam.io import write_json
from fishbeam.body.signals import dominant_period
from fishbeam.validation.comparisons import map_differences

log = setup_logging(snakemake)
i = snakemake.input
data = {}
for label, path in (("CFD", i.cfd), ("RFT", i.rft), ("EBT", i.ebt)):
    with xr.open_dataset(path) as ds:
        data[label] = ds.load()
summary = map_differences(data["CFD"], {"RFT": data["RFT"], "EBT": data["EBT"]})
for model, row in summary.items():
    log.info(
        "%s: bending moment differs by max %.1f %% of the CFD peak",
        model,
        row["bending_moment"]["max_difference_percent_of_reference_peak"],
    )
period = dominant_period(data["CFD"].time.values, data["CFD"].curvature.values)
write_json(summary, snakemake.output.json)
plots.save(
    plots.model_comparison_figure(data, period, float(data["CFD"].s[-1])), snakemake.output.png, snakemake.output.pdf
)
