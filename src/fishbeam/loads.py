"""External loads between stages: the ``precomputed`` fluid source, and fluid forces carried from
their own (time, s) grid to the kinematics' grid.

Time: cubic-spline interpolation (linear with fewer than 4 samples), never extrapolation: the
kinematics times outside the forces' time range are dropped, and grids that do not overlap are
an error. Arc length: linear interpolation from segment centres to the kinematics' points, with
the end segments' values held out to the snout and tail tip.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from scipy.interpolate import make_interp_spline

from .fluidforces import KinematicsInterpolator
from .io import InputError, attrs, check_variable


def overlap(times, window_times, source="fluid forces"):
    """Boolean mask of ``times`` inside the range of ``window_times`` (with round-off slack)."""
    lo, hi = float(window_times[0]), float(window_times[-1])
    tol = 1e-9 * max(hi - lo, 1e-30)
    mask = (times >= lo - tol) & (times <= hi + tol)
    if mask.sum() < 3:
        raise InputError(f"{source} cover {lo:.6g} .. {hi:.6g} s and the kinematics "
                         f"{times[0]:.6g} .. {times[-1]:.6g} s: the time grids do not overlap "
                         "(at least 3 common samples needed)")
    return mask


def _interp_time(values, t_src, t_dst):
    k = 3 if t_src.size >= 4 else 1
    return make_interp_spline(t_src, values, k=k, axis=0)(np.clip(t_dst, t_src[0], t_src[-1]))


def _interp_s(values, s_src, s_dst):
    """Linear interpolation along axis 1 (s) with the end values held (weights computed once)."""
    x = np.clip(s_dst, s_src[0], s_src[-1])
    i = np.clip(np.searchsorted(s_src, x) - 1, 0, s_src.size - 2)
    w = (x - s_src[i]) / (s_src[i + 1] - s_src[i])
    shape = (1, -1) + (1,) * (values.ndim - 2)
    return values[:, i] * (1 - w.reshape(shape)) + values[:, i + 1] * w.reshape(shape)


def on_kinematics_grid(fluid: xr.Dataset, times, s):
    """Fluid ``force`` (head), ``force_world`` and ``moment`` on (times, s) -> dict of arrays."""
    t_src, s_src = fluid.time.values, fluid.s.values
    out = {}
    for name in ("force", "force_world", "moment"):
        v = fluid[name].transpose("time", "s", ...).values
        out[name] = _interp_s(_interp_time(v, t_src, times), s_src, s)
    return out


def from_precomputed(path, kin: xr.Dataset, head_fraction=0.1, plane="global") -> xr.Dataset:
    """Read a ``precomputed`` fluid-force file and bring it to the ``fluid_forces.nc`` layout.

    The file holds ``force_world`` (time, s, component x,y,z) [N m-1] and ``moment`` (time, s)
    [N]; its times need not match the kinematics' but must lie inside them (the head frame at
    its times comes from the kinematics).
    """
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    src = str(path)
    fw = check_variable(ds, "force_world", ("time", "s", "component"), "N m-1", src)
    mom = check_variable(ds, "moment", ("time", "s"), "N", src)
    if list(ds.component.values) != ["x", "y", "z"]:
        raise InputError(f"{src}: 'force_world' must have components x, y, z, not {list(ds.component.values)}")
    ki = KinematicsInterpolator(kin, head_fraction, plane)
    t = ds.time.values
    for ti in (t[0], t[-1]):
        ki.check(float(ti), src)
    R = np.stack([ki.orientation(float(ti)) for ti in t])
    Fw = fw.transpose("time", "s", "component").values
    Fh = np.einsum("tji,tsj->tsi", R, Fw)
    return xr.Dataset(
        {
            "force": (("time", "s", "component"), Fh[..., :2], attrs("N m-1", "fluid force per unit length", frame="head")),
            "force_world": (("time", "s", "component_world"), Fw, attrs("N m-1", "fluid force per unit length", frame="world")),
            "moment": (("time", "s"), mom.transpose("time", "s").values, attrs("N", "in-plane fluid moment per unit length")),
            "total_force": (("time", "component_world"), np.trapezoid(Fw, ds.s.values, axis=1), attrs("N", "net fluid force", frame="world")),
            "head_orientation": (("time", "world", "axis"), R, attrs("1", "head axes (columns) in world coordinates")),
        },
        coords={"time": ds.time, "s": ds.s, "component": ["x", "y"], "component_world": ["x", "y", "z"],
                "world": ["x", "y", "z"], "axis": ["x", "y", "z"]},
        attrs={"source": f"precomputed: {src}"},
    )


def concat_chunks(chunks) -> xr.Dataset:
    """Gather per-chunk fluid-force datasets into one, ordered by time."""
    ds = xr.concat([c for c in chunks if c.sizes["time"]], dim="time").sortby("time")
    if np.any(np.diff(ds.time.values) <= 0):
        raise InputError("fluid-force chunks overlap in time (a dump processed twice?)")
    ds.attrs = dict(chunks[0].attrs)
    return ds
