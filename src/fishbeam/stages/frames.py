"""The head-frame stage (``fictitious_forces.nc``)."""

from __future__ import annotations

import warnings

import numpy as np

from fishbeam.body import frames as _frames
from fishbeam.body.derivatives import DERIVATIVE_SCHEME, SMOOTHING
from fishbeam.body.signals import MAX_SMOOTHING_FRACTION
from fishbeam.body.morphology import on_grid


def fictitious(
    kin,
    morph,
    head_fraction=_frames.HEAD_FRACTION,
    plane=_frames.PLANE,
    derivative_scheme=DERIVATIVE_SCHEME,
    smoothing=SMOOTHING,
    *,
    max_smoothing_fraction=MAX_SMOOTHING_FRACTION,
    max_out_of_plane_fraction=0.01,
):
    """Head-frame kinematics and fictitious forces (S13-S15, ``fictitious_forces.nc``).

    The method's beam bends in one plane: a centreline farther from it than
    ``max_out_of_plane_fraction`` of the body length is warned about, with the numbers (the
    projection onto the plane then costs accuracy; S16 takes the projected tangent's length)."""
    ds = _frames.head_frame(
        kin,
        on_grid(morph, kin.s.values),
        head_fraction,
        plane,
        derivative_scheme,
        smoothing,
        max_smoothing_fraction=max_smoothing_fraction,
    )
    length = float(kin.s.values[-1] - kin.s.values[0])
    worst = float(np.abs(ds.out_of_plane).max()) / length
    ds.attrs["out_of_plane_fraction_of_length"] = worst
    if worst > max_out_of_plane_fraction:
        i = int(np.abs(ds.out_of_plane).max("s").argmax())
        warnings.warn(
            f"the centreline leaves its deformation plane by up to {100 * worst:.3g} % of the body length (at t = "
            f"{float(ds.time[i]):.6g} s; beyond {100 * max_out_of_plane_fraction:g} %, "
            f"checks.max_out_of_plane_fraction; smallest tangent projection "
            f"{float(ds.tangent_projection.min()):.4g}): the plane model projects the body onto the plane, "
            "and its N, Q, M carry that error",
            stacklevel=2,
        )
    return ds
