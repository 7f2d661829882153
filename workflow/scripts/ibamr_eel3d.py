"""Validation on IBAMR's own eel3d run: net force against IBAMR's momentum balance, raw and
corrected, at several offsets; the kinematics against the fluid inside the body; power."""

import os

import xarray as xr
from _common import setup_logging

from fishbeam import plots
from fishbeam.fluid.ibamr.extraction import CFDUnits, ControlVolume, IBAMRCase, SurfaceParameters
from fishbeam.fluid.ibamr.reader import list_dumps
from fishbeam.fluid.dataset import segment_lengths
from fishbeam.io import write_json
from fishbeam.body.kinematics import open_kinematics
from fishbeam.body.morphology import open_morphology
from fishbeam.validation.eel3d import eel3d_forces, ibamr_eel3d_study, ibamr_force_table, interior_velocity_check

log = setup_logging(snakemake)
i, p = snakemake.input, snakemake.params
kin, morph = open_kinematics(i.kinematics), open_morphology(i.morphology)
with xr.open_dataset(i.frame) as fr, xr.open_dataset(i.fluid) as fl, xr.open_dataset(i.power) as pw:
    frame, trial_fluid, trial_power = fr.load(), fl.load(), pw.load()
dumps = list_dumps(p.dumps)
drag = ibamr_force_table(i.drag)
cfg = p.cfg
forces = {}  # what the trial's own stages extracted, then the other offsets compared
for cells, path in zip(p.reused, i.offsets):
    with xr.open_dataset(path) as ds:
        forces[float(cells)] = ds.load()
missing = [float(c) for c in cfg["offsets"] if float(c) not in forces]
case = IBAMRCase(  # the eel's fluid in IBAMR's nondimensional units; the offsets are the study's
    p.fluid["fluid_density"],
    p.fluid["viscosity"],
    units=CFDUnits(nondimensional=True),
    surface=SurfaceParameters(**p.surface),
    control=ControlVolume(**p.control),
)
forces.update(eel3d_forces(dumps, kin, frame, morph, case=case, offsets=missing, progress=log.info))
summary = ibamr_eel3d_study(
    dumps, kin, frame, morph, case=case, drag_table=drag, forces=forces, window=tuple(cfg["window"])
)
for row in summary["offsets"]:
    log.info(
        "offset %.2f cells: corrected max error %.3f of max |F_IBAMR|; raw %.2f-%.2f x |F_IBAMR|",
        row["offset_cells"],
        row["max_corrected_error_over_peak"],
        min(row["raw_over_ibamr_magnitude"]),
        max(row["raw_over_ibamr_magnitude"]),
    )
bars = {float(k): v for k, v in cfg["bars"].items()}
summary["bars"] = {str(k): v for k, v in bars.items()}
summary["passed"] = {
    str(r["offset_cells"]): r["max_corrected_error_over_peak"] <= bars[r["offset_cells"]]
    for r in summary["offsets"]
    if r["offset_cells"] in bars
}
summary["trial_offset_cells"] = trial_fluid.attrs.get("surface_offset_in_finest_cells")
summary["interior_velocity"] = interior_velocity_check(dumps, kin)
# body momentum from the kinematics against IBAMR's own (structure volume x rigid velocity)
pb = (trial_fluid.body_momentum.values * segment_lengths(trial_fluid)[None, :, None]).sum(axis=1)
summary["body_momentum"] = {"times": trial_fluid.time.values.tolist(), "kinematics": pb[:, :2].tolist()}
size = os.path.getsize(i.ibamr_power)
summary["ibamr_power_file"] = (
    {
        "bytes": 0,
        "note": "IBAMR wrote an empty power file in this run (no power output was enabled), so there is "
        "nothing to compare fishbeam's power with",
    }
    if size == 0
    else {"bytes": size, "note": "compare its component sum with total_kinetic_power"}
)
summary["fishbeam_power"] = {
    "times": trial_power.time.values.tolist(),
    "total_kinetic_power": trial_power.total_kinetic_power.values.tolist(),
    "total_fluid_power": trial_power.total_fluid_power.values.tolist(),
}
write_json(summary, snakemake.output.json)
plots.save(plots.ibamr_force_figure(summary), snakemake.output.png, snakemake.output.pdf)
