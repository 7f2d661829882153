"""The fluid inside the body: whether it moves with the body (the moving control volume and the
flow route assume an immersed-boundary interior that does), and whether the kinematics and the
dumps are in step (the misfit probed with the kinematics shifted in time, see
:func:`fishbeam.fluid.ibamr.gather.time_offset`)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from fishbeam.body.kinematics import KinematicsInterpolator
from fishbeam.body.plausibility import motion_descriptors
from fishbeam.units import CFDUnits


# kinematics time shifts probed by the interior-velocity misfit, in time_offset_reference units
PROBE_STEPS = np.arange(-3, 4) * 0.01


def time_offset_reference(kin: xr.Dataset):
    """(time [s], what it is): the scale a time offset between kinematics and dumps is measured
    in, the tail-beat period where the record holds a beat, else the time scale of the tail's
    motion (:func:`fishbeam.body.plausibility.motion_descriptors`), else the record's duration."""
    d = motion_descriptors(kin)
    if d["beat_frequency"] is not None:
        return 1.0 / d["beat_frequency"], "the tail-beat period"
    if d["motion_period"] is not None:
        return d["motion_period"], "the time scale of the tail's motion, 2 pi rms(v) / rms(a) (no whole beat recorded)"
    return float(kin.time.values[-1] - kin.time.values[0]), "the kinematics' duration"


def interior_velocity_misfit(sampler, ki: KinematicsInterpolator, t, units: CFDUnits) -> float:
    """How far the fluid inside the body is from moving with it: the rms of ``u - v`` over the rms
    of ``v`` on the centreline (``v`` its velocity from the kinematics; three stations kept clear of
    each end, where the body is thinner than the grid). The moving control volume and the flow
    route assume an immersed-boundary interior that moves with the body (misfit well below 1);
    a flow whose interior does not (a singularity solution, a body-fitted solver's empty interior)
    gives about 1 or more. NaN for a body at rest."""
    x = ki.centreline(t)[3:-3]
    v = ki.velocity(t)[3:-3]
    u, _, _ = sample_named(sampler, x / units.length, False, "the centreline (interior-velocity check)")
    scale = np.sqrt(np.mean(np.sum(v**2, axis=1)))
    if not scale > 0:
        return float("nan")
    return float(np.sqrt(np.mean(np.sum((u * units.velocity - v) ** 2, axis=1))) / scale)


def sample_named(sampler, points, gradient, what, bounds=None):
    """``sampler.sample`` with a memory error that names the dump, the variable and the point set."""
    try:
        return sampler.sample(points, gradient=gradient, bounds=bounds)
    except MemoryError as exc:
        raise MemoryError(
            f"{sampler.dump.path}: out of memory sampling '{sampler.var.name}' at {what}; "
            f"{len(sampler.dump.patches)} patches in the dump, {len(sampler.dump.patches_read)} read so far "
            "(raise the job's mem_mb, or lower fluid.control_volume.points_per_cell)"
        ) from exc
