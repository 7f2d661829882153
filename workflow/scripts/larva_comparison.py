"""Method Fig. S5 for the bundled larva: bending moment from the CFD (IBAMR-format) forces against
the one from the known (true) fluid forces."""

import numpy as np
import xarray as xr
from _common import setup_logging

from fishbeam import plots
from fishbeam.io import write_json

log = setup_logging(snakemake)
i = snakemake.input
with xr.open_dataset(i.cfd) as a, xr.open_dataset(i.truth) as b, xr.open_dataset(i.cfd_fluid) as fa, \
        xr.open_dataset(i.truth_fluid) as fb:
    a, b = a.load(), b.load()
    common = np.intersect1d(a.time.values, b.time.values)
    a, b = a.sel(time=common), b.sel(time=common)
    summary = {}
    for q in ("normal_force", "shear_force", "bending_moment"):
        peak = float(np.abs(b[q]).max())
        summary[q] = {"max_difference_percent_of_truth_peak": float(100 * np.abs(a[q] - b[q]).max() / peak),
                      "rms_difference_percent_of_truth_peak": float(100 * np.sqrt(np.mean((a[q] - b[q]) ** 2)) / peak),
                      "truth_peak": peak}
    net_a = fa.total_force.load()
    summary["times"] = int(common.size)
    summary["note"] = ("cfd: forces extracted from the IBAMR-format dumps of a regularised-Stokeslet flow; truth: "
                       "minus the Stokeslet line density. The per-segment traction of a Stokeslet spreads over a few "
                       "body radii (validation.md), so the two differ by that spreading, not by extraction error.")
    period = float(common[-1] - common[0]) / 1.2
    fig = plots.comparison_figure(a.bending_moment, b.bending_moment, "from extracted CFD forces",
                                  "from true forces", period, float(a.s[-1]), "Bundled larva (Fig. S5)")
for q in ("normal_force", "shear_force", "bending_moment"):
    log.info("%s: max difference %.2f %% of the truth's peak", q, summary[q]["max_difference_percent_of_truth_peak"])
write_json(summary, snakemake.output.json)
plots.save(fig, snakemake.output.png, snakemake.output.pdf)
