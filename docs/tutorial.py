# %% [markdown]
# # From a DeepLabCut file and IBAMR dumps to the bending moment, with the library
#
# The workflow (`snakemake`) runs these steps for every trial of a manifest; here they are one by
# one, in Python, on a larva like the bundled one. The file is a literate script (the `# %%`
# cells open as a notebook in Jupyter with jupytext); run it whole with
#
#     .venv/bin/python docs/tutorial.py OUT_FOLDER
#
# and the test suite does (`tests/docs/test_tutorial.py`). It needs the `trackers` extra for the
# DeepLabCut reader (`pip install -e .[trackers]`).

# %%
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from fishbeam import plots
from fishbeam.adapters.trackers import ImportSettings, import_kinematics
from fishbeam.body.signals import dominant_period
from fishbeam.fluid.ibamr.extraction import ControlVolume, IBAMRCase
from fishbeam.io import save_dataset
from fishbeam.fluid.ibamr.gather import gather_ibamr
from fishbeam.stages.frames import fictitious
from fishbeam.stages.ibamr import fluid_chunk
from fishbeam.stages.inverse import internal_forces
from fishbeam.stages.power import power
from fishbeam.stages.trial import open_trial
from fishbeam.units import CFDUnits
from fishbeam.validation.reference.larva import LarvaTrial

out = Path(sys.argv[1] if len(sys.argv) > 1 else "tutorial-output")
out.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## The recording
#
# A larva 3.8 mm long beating at 50 Hz, swimming in the camera's focal plane, filmed from above
# at 2500 frames per second with 10 um per pixel, half a beat long. fishbeam's reference larva
# stands in for the fish: it gives the tracker's file (ten midline keypoints, snout first, in
# DeepLabCut's CSV layout: scorer, bodyparts and coords header rows, then x, y and likelihood per
# keypoint and frame) and the CFD run of the same motion (IBAMR-format VisIt dumps on three AMR
# levels, in mm, ms and mg, of a flow whose forces are known).

# %%
larva = LarvaTrial(plane_tilt=0.0, cycles=0.5, samples_per_cycle=50, dumps_per_cycle=24, cells_across=6.0)
fps, scale = larva.frequency * larva.samples_per_cycle, 1e-5  # frames per second, m per pixel
t = larva.times()
keypoints = np.linspace(0.0, larva.length, 10)
xy = np.stack([larva.centreline_world(ti, keypoints)[:, :2] for ti in t]) / scale  # pixels, y up
names = ["snout", *[f"k{j}" for j in range(1, 9)], "tail"]
columns = pd.MultiIndex.from_tuples(
    [("DLC_resnet50_larva", k, c) for k in names for c in ("x", "y", "likelihood")],
    names=["scorer", "bodyparts", "coords"],
)
cells = np.concatenate([xy, np.full(xy.shape[:2] + (1,), 0.99)], -1).reshape(len(t), -1)
pd.DataFrame(cells, columns=columns).to_csv(out / "larvaDLC.csv")
larva.write_dumps(out / "viz_larva")

# %% [markdown]
# ## Kinematics and morphology
#
# The tracker's keypoints become the centreline: a cubic spline through each frame's keypoints,
# resampled at equal arc length over one body length for the trial. The morphology gives the
# elliptical sections' width and height and the tissue density along the body. `open_trial`
# checks the two files on their own and against each other, and against what a fish in water can
# be (`fishbeam.body.plausibility`).

# %%
settings = ImportSettings(fps=fps, scale=scale, y_down=False, length=larva.length, keypoints=tuple(names))
save_dataset(import_kinematics(out / "larvaDLC.csv", "dlc", settings), out / "kinematics.nc", "import_kinematics")
save_dataset(larva.morphology(), out / "morphology.nc", "morphology")
kin, morph = open_trial(out / "kinematics.nc", out / "morphology.nc", fluid=(larva.fluid_density, larva.viscosity))
print(f"{kin.sizes['time']} frames, body length {kin.attrs['body_length'] * 1e3:.3f} mm")

# %% [markdown]
# ## The head frame (S13-S15) and the fluid forces (S1-S3)
#
# The fictitious-force stage expresses the body in the frame of its snout and head. The fluid
# stage builds a surface three finest cells outside the skin, samples pressure and velocity
# gradients on it from the dumps (reading only the patches it touches), and groups the traction
# into force and moment per unit length in 40 segments. This flow's interior does not move with
# the body (it is a singularity solution), so the moving control volume, which corrects IBAMR's
# immersed-boundary output, is off: the raw traction is the force here.

# %%
frame = fictitious(kin, morph)
case = IBAMRCase(
    larva.fluid_density,
    larva.viscosity,
    units=CFDUnits(larva.cfd_length_unit, larva.cfd_time_unit, larva.cfd_mass_unit),
    control=ControlVolume(False),
)
chunk = fluid_chunk(out / "viz_larva", 0, None, kin, frame, morph, case=case)
fluid = gather_ibamr([chunk])
print(f"fluid forces at {fluid.sizes['time']} dumps; net force at the first {fluid.total_force.values[0]} N")

# %% [markdown]
# ## Inverse dynamics (S10-S12, S16) and power (S17-S19)
#
# N, Q and M are quintic splines over 12 control points, zero at the free ends, fitted to the
# balances at every kinematics time the fluid forces cover.

# %%
internal = internal_forces(frame, fluid, morph)
pw = power(kin, morph, fluid)
M = internal.bending_moment
where = float(M.s[int(abs(M).max("time").argmax("s"))]) / larva.length
print(f"peak |M| {float(abs(M).max()):.3g} N m at s/l = {where:.2f}")
save_dataset(internal, out / "internal_forces.nc", "internal_forces")

# %% [markdown]
# ## The maps
#
# Curvature, bending moment, power to the fluid and lateral fluid force over s/l and t/T.

# %%
period = dominant_period(frame.time.values, frame.curvature.values) or 1.0 / larva.frequency
plots.save(plots.trial_maps(frame, internal, pw, period, larva.length), out / "maps.png")
print(f"wrote {out / 'maps.png'}")
