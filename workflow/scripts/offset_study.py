"""Method Fig. S4: net-force error of the Stokeslet body against surface offset (A) and grid (B)."""

import tempfile
from pathlib import Path

from _common import setup_logging

from fishbeam import plots
from fishbeam.io import write_json
from fishbeam.validation.reference.stokeslet_body import StokesletBody
from fishbeam.validation.offsets import grid_study, offset_study

log = setup_logging(snakemake)
p = snakemake.params
cfg = p.cfg
body = StokesletBody(cells_across=cfg["cells_across"], interior="skin")
dx = body.max_width / body.cells_across
chosen = p.chosen["offset"] * (dx if p.chosen["offset_unit"] == "cells" else 1.0)
offsets = [f * dx for f in cfg["offsets_in_cells"]]
with tempfile.TemporaryDirectory() as tmp:
    summary = offset_study(
        body, offsets, chosen, Path(tmp) / "visit_dump.00000", p.surface, bar_percent=cfg["bar_percent"]
    )
    summary["grid"] = grid_study(
        cfg["grid_cells_across"], chosen, tmp, {"n_segments": 80, "rings_per_segment": 6, "points_per_ring": 96}
    )
summary["chosen_offset_in_cells"] = chosen / dx
ok = [r["offset"] for r in summary["table"] if r["error_percent"] < cfg["bar_percent"]]
summary["smallest_offset_below_bar"] = min(ok) if ok else None
summary["smallest_offset_below_bar_in_cells"] = min(ok) / dx if ok else None
for r in summary["table"]:
    log.info("offset %.3g m: error %.3f %%", r["offset"], r["error_percent"])
write_json(summary, snakemake.output.json)
for r in summary["grid"]:
    log.info("%g cells across the body: error %.3f %%", r["cells_across"], r["error_percent"])
plots.save(plots.offset_figure(summary["table"], chosen, summary["grid"]), snakemake.output.png, snakemake.output.pdf)
