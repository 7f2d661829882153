"""Method Fig. S4: net-force error of the Stokeslet body against surface offset (A) and grid (B)."""

import tempfile
from pathlib import Path

from _common import setup_logging

from fishbeam import plots
from fishbeam.io import write_json
from fishbeam.reference.stokeslet_body import StokesletBody
from fishbeam.validation import grid_study, offset_study

log = setup_logging(snakemake)
p = snakemake.params
body = StokesletBody(cells_across=10, interior="skin")
dx = body.max_width / body.cells_across
offsets = [f * dx for f in (0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0)]
with tempfile.TemporaryDirectory() as tmp:
    summary = offset_study(body, offsets, p.chosen, Path(tmp) / "visit_dump.00000", p.surface)
    summary["grid"] = grid_study((4, 8, 16), p.chosen, tmp, {"n_segments": 80, "rings_per_segment": 6, "points_per_ring": 96})
ok = [r["offset"] for r in summary["table"] if r["error_percent"] < 1.0]
summary["smallest_offset_below_1_percent"] = min(ok) if ok else None
summary["smallest_offset_below_1_percent_in_cells"] = min(ok) / dx if ok else None
for r in summary["table"]:
    log.info("offset %.3g m: error %.3f %%", r["offset"], r["error_percent"])
write_json(summary, snakemake.output.json)
for r in summary["grid"]:
    log.info("%g cells across the body: error %.3f %%", r["cells_across"], r["error_percent"])
plots.save(plots.offset_figure(summary["table"], p.chosen, summary["grid"]), snakemake.output.png, snakemake.output.pdf)
