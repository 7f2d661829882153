"""Method Fig. S5 for the bundled larva: internal forces from the CFD (IBAMR-format) forces against
those from the known (true) fluid forces."""

import xarray as xr
from _common import setup_logging

from fishbeam import plots
from fishbeam.io import write_json
from fishbeam.body.signals import dominant_period
from fishbeam.validation.comparisons import map_differences

log = setup_logging(snakemake)
i = snakemake.input
with xr.open_dataset(i.cfd) as a, xr.open_dataset(i.truth) as b:
    cfd, truth = a.load(), b.load()
names = ("normal_force", "shear_force", "bending_moment")
summary = map_differences(truth, {"cfd": cfd}, names)["cfd"]
summary["note"] = (
    "reference: reconstruction from minus the Stokeslet line density (the truth); compared: from the "
    "forces extracted from the IBAMR-format dumps of the same regularised-Stokeslet flow. A Stokeslet's "
    "traction spreads over a few body radii (docs/method.md), so the two differ by that spreading, "
    "not only by extraction error."
)
for q in names:
    log.info(
        "%s: max difference %.2f %% of the truth's peak", q, summary[q]["max_difference_percent_of_reference_peak"]
    )
write_json(summary, snakemake.output.json)
common = cfd.time.values[cfd.time.isin(truth.time).values]
fig = plots.comparison_figure(
    cfd.bending_moment.sel(time=common),
    truth.bending_moment.sel(time=common),
    "from extracted CFD forces",
    "from true forces",
    dominant_period(truth.time.values, truth.curvature.values),
    float(cfd.s[-1]),
    title="Bundled larva (Fig. S5)",
)
plots.save(fig, snakemake.output.png, snakemake.output.pdf)
