"""The head-frame stage (``fictitious_forces.nc``)."""

from __future__ import annotations

from fishbeam.body import frames as _frames
from fishbeam.body.morphology import on_grid


def fictitious(
    kin,
    morph,
    head_fraction=0.1,
    plane="global",
    derivative_scheme="central",
    smoothing=0.0,
    *,
    max_smoothing_fraction=0.1,
):
    """Head-frame kinematics and fictitious forces (S13-S15, ``fictitious_forces.nc``)."""
    return _frames.head_frame(
        kin,
        on_grid(morph, kin.s.values),
        head_fraction,
        plane,
        derivative_scheme,
        smoothing,
        max_smoothing_fraction=max_smoothing_fraction,
    )
