"""Trial kinematics: opening ``kinematics.nc`` and evaluating the body's motion between samples.

Every stage that needs the centreline at a time that is not a kinematics sample (the fluid
stage at dump times, the reduced-order sources) goes through :class:`KinematicsInterpolator`:
a cubic spline in time of the world centreline, evaluated and differentiated inside the sampled
range only. The head frame itself is derived once, by the fictitious-force stage
(:mod:`fishbeam.body.frames`); :class:`FrameInterpolator` carries that frame to other times.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import xarray as xr
from scipy.interpolate import make_interp_spline

from fishbeam.io import InputError, check_variable, open_checked

__all__ = ["open_kinematics", "check_arc_length", "KinematicsInterpolator", "FrameInterpolator", "time_precision"]


def open_kinematics(path) -> xr.Dataset:
    """Open and check ``kinematics.nc`` (centreline (time, s, component x,y,z) in m).

    The world-vector dimension may be called ``component`` (as documented for inputs) or
    ``component_world``; it is returned as ``component``.
    """
    kin = open_checked(path, {})
    if "component_world" in kin.dims and "component" not in kin.dims:
        kin = kin.rename({"component_world": "component"})
    return _check_kinematics(kin, path)


def _check_kinematics(kin, path):
    src = str(path)
    check_variable(kin, "centreline", ("time", "s", "component"), units="m", source=src)
    check_variable(kin, "head_orientation", ("time", "component", "axis"), units="1", source=src, optional=True)
    check_variable(kin, "head_position", ("time", "component"), units="m", source=src, optional=True)
    comps = list(kin.component.values)
    if comps != ["x", "y", "z"]:
        raise InputError(f"{src}: variable 'centreline' needs components x, y, z, has {comps}")
    if kin.sizes["time"] < 3:
        raise InputError(f"{src}: needs at least 3 time samples for accelerations, has {kin.sizes['time']}")
    if abs(float(kin.s[0])) > 1e-12:
        raise InputError(f"{src}: coordinate 's' must start at 0 (the snout), starts at {float(kin.s[0])}")
    return kin


def check_arc_length(kin: xr.Dataset, tolerance: float, source: str):
    """The centreline's own length must match its ``s`` coordinate within ``tolerance``
    (relative, in every frame): a centreline in other units than ``s``, or points that are not
    spread along the body, are refused."""
    P = kin.centreline.transpose("time", "s", "component").values
    length = np.sum(np.linalg.norm(np.diff(P, axis=1), axis=-1), axis=1)
    nominal = float(kin.s.values[-1] - kin.s.values[0])
    ratio = length / nominal
    worst = int(np.argmax(np.abs(ratio - 1)))
    if abs(ratio[worst] - 1) > tolerance:
        raise InputError(
            f"{source}: variable 'centreline' is {length[worst]:.6g} m long at time "
            f"{float(kin.time.values[worst]):.6g} s but coordinate 's' spans {nominal:.6g} m "
            f"({ratio[worst]:.4g} x, tolerance {100 * tolerance:g} %): are the units of the two the same?"
        )


def check_time_steps(kin: xr.Dataset, tolerance: float, source: str, jump_tolerance: float = 0.25) -> str:
    """A record without holes or repeated frames: every time step within ``tolerance``
    (relative) of the median step (evenly spaced), or, where the steps vary, varying smoothly:
    each step within ``jump_tolerance`` of the median of its four neighbours. A CFD run whose time
    step is limited by its CFL number samples the body at such steps, and the time derivatives are
    exact for them (:mod:`fishbeam.body.derivatives`: second order on uneven steps); a frame
    missing with its time doubles one step against its neighbours and is refused, naming the
    times. Returns how the steps were found (``open_kinematics_checked`` keeps it as the
    kinematics' attribute ``time_steps``)."""
    t = kin.time.values
    if t.size < 3:
        return "evenly spaced"
    dt = np.diff(t)
    step = float(np.median(dt))
    spread = np.abs(dt / step - 1.0)
    if np.all(spread <= tolerance):
        return "evenly spaced"
    n = dt.size
    local = np.array([np.median(np.delete(dt[max(0, i - 2) : i + 3], min(i, 2))) for i in range(n)]) if n > 1 else dt
    jump = np.abs(dt / local - 1.0)
    bad = np.flatnonzero(jump > jump_tolerance)
    if bad.size:
        i = int(bad[0])
        raise InputError(
            f"{source}: coordinate 'time' has a hole or a repeated frame: {t[i]:.6g} s is followed by {t[i + 1]:.6g} "
            f"s, a step of {dt[i]:.4g} s against {local[i]:.4g} s of its neighbours ({bad.size} such step(s); "
            f"steps may vary smoothly, by at most {100 * jump_tolerance:g} % from one to the next, "
            "checks.time_step_jump_tolerance)"
        )
    return (
        f"uneven, varying smoothly: steps {dt.min():.4g} .. {dt.max():.4g} s ({100 * spread.max():.3g} % from the "
        "median; the time derivatives are second order on uneven steps)"
    )


def time_precision(times) -> float:
    """Half a unit in the last significant digit with which ``times`` are written [s].

    Times read from text tables (IBAMR writes 6 significant digits) round-trip at fewer digits
    than a double holds; a time that differs from a sample by less than this is the same
    instant as far as the data can tell. Exact doubles give about 1e-17 relative.
    """
    t = np.asarray(times, float)
    big = float(np.max(np.abs(t))) or 1.0
    for digits in range(1, 18):
        if all(float(f"{v:.{digits}g}") == v for v in t):
            return 0.5 * 10.0 ** (math.floor(math.log10(big)) - digits + 1)
    return 0.5 * np.spacing(big)


class KinematicsInterpolator:
    """World centreline and its velocity at any time inside the kinematics' time range.

    Parameters
    ----------
    kin : Dataset from :func:`open_kinematics`.
    """

    def __init__(self, kin: xr.Dataset):
        self.t = np.asarray(kin.time.values, float)
        self.s = np.asarray(kin.s.values, float)
        P = kin.centreline.transpose("time", "s", "component").sel(component=["x", "y", "z"]).values
        self._spl = make_interp_spline(self.t, P, k=3 if self.t.size > 3 else 1, axis=0)
        self._dspl = self._spl.derivative()
        self._axis = None
        if "section_axis" in kin:
            A = kin.section_axis.transpose("time", "component").sel(component=["x", "y", "z"]).values
            self._axis = make_interp_spline(self.t, A, k=1, axis=0)
        self.tolerance = max(time_precision(self.t), 1e-9 * (self.t[-1] - self.t[0]))

    def check(self, t, source) -> float:
        """``t`` clipped into the sampled range; an error when it lies further out than the
        data's precision (fishbeam never extrapolates)."""
        lo, hi = self.t[0], self.t[-1]
        if t < lo - self.tolerance or t > hi + self.tolerance:
            raise InputError(
                f"{source}: time {t:.9g} s lies outside the kinematics ({lo:.9g} .. {hi:.9g} s, "
                f"precision {self.tolerance:.2g} s); fishbeam does not extrapolate"
            )
        return float(np.clip(t, lo, hi))

    def centreline(self, t):
        """(ns, 3) world centreline at time ``t`` [m]."""
        return self._spl(t)

    def section_axis(self, t):
        """World direction the sections are sliced along at time ``t`` (None: perpendicular to the
        centreline)."""
        if self._axis is None:
            return None
        a = self._axis(t)
        return a / np.linalg.norm(a)

    def velocity(self, t):
        """(ns, 3) world centreline velocity at time ``t`` [m s-1]."""
        return self._dspl(t)

    @functools.cached_property
    def speed_scale(self) -> float:
        """Largest centreline speed over the sampled times [m s-1]."""
        return float(np.linalg.norm(self._dspl(self.t), axis=-1).max())


class FrameInterpolator:
    """The head frame written by the fictitious-force stage, at any time inside its range.

    Rotation matrices are interpolated linearly between samples and re-orthonormalised (polar
    factor), so the plane normal at a dump time is the frame's own, not a re-derivation.
    """

    def __init__(self, frame: xr.Dataset):
        self.t = np.asarray(frame.time.values, float)
        self.R = frame.head_orientation.transpose("time", "world", "axis").values
        self.tolerance = max(time_precision(self.t), 1e-9 * (self.t[-1] - self.t[0]))

    def orientation(self, t):
        """Head axes (columns, world coordinates) at time ``t``."""
        t = float(np.clip(t, self.t[0], self.t[-1]))
        i = int(np.clip(np.searchsorted(self.t, t) - 1, 0, self.t.size - 2))
        w = (t - self.t[i]) / (self.t[i + 1] - self.t[i])
        M = (1 - w) * self.R[i] + w * self.R[i + 1]
        u, _, vt = np.linalg.svd(M)
        return u @ vt

    def normal(self, t):
        """Deformation-plane normal (the head frame's z axis) at time ``t``."""
        return self.orientation(t)[:, 2]
