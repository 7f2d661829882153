"""The fluid-force stage (spec section 1): from IBAMR dumps and the body's kinematics to the force
and in-plane moment per unit length along the body, in the world and the head frame.

For each dump: the kinematics are interpolated to the dump's time (never extrapolated), the
offset body surface is built (:mod:`fishbeam.surface`), pressure and velocity gradients are
sampled at the face centres on the AMR hierarchy (:mod:`fishbeam.amr`), converted to SI with the
trial's CFD units, turned into traction (S1-S3, :mod:`fishbeam.traction`) and grouped into body
segments.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.interpolate import make_interp_spline

from .amr import Sampler
from .frames import derive_orientation
from .ibamr import VisItDump
from .io import InputError, attrs
from .morphology import on_grid
from .surface import body_surface
from .traction import segment_loads, traction


@dataclass(frozen=True)
class CFDUnits:
    """SI size of one CFD unit of length [m], time [s] and mass [kg] (1, 1, 1 for SI)."""

    length: float = 1.0
    time: float = 1.0
    mass: float = 1.0

    def __post_init__(self):
        for name in ("length", "time", "mass"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"CFD unit '{name}' must be a positive number, got {v!r}")

    @property
    def pressure(self):
        return self.mass / (self.length * self.time**2)

    @property
    def velocity_gradient(self):
        return 1.0 / self.time


@dataclass(frozen=True)
class SurfaceParameters:
    offset: float = 2e-5
    n_segments: int = 40
    rings_per_segment: int = 6
    points_per_ring: int = 48


class KinematicsInterpolator:
    """Centreline and head orientation at any time inside the kinematics' time range."""

    def __init__(self, kin: xr.Dataset, head_fraction=0.1, plane="global"):
        self.t = kin.time.values
        self.s = kin.s.values
        P = kin.centreline.transpose("time", "s", "component").sel(component=["x", "y", "z"]).values
        origin = (kin.head_position.transpose("time", "component").sel(component=["x", "y", "z"]).values
                  if "head_position" in kin else P[:, 0])
        self.R = (kin.head_orientation.transpose("time", "component", "axis").values
                  if "head_orientation" in kin else derive_orientation(P, self.s, origin, head_fraction, plane))
        self._spl = make_interp_spline(self.t, P, k=3 if self.t.size > 3 else 1, axis=0)

    def check(self, t, source):
        lo, hi = self.t[0], self.t[-1]
        tol = 1e-9 * max(abs(hi - lo), 1e-30)
        if t < lo - tol or t > hi + tol:
            raise InputError(f"{source}: time {t:.6g} s lies outside the kinematics ({lo:.6g} .. {hi:.6g} s); "
                             "fishbeam does not extrapolate")

    def centreline(self, t):
        return self._spl(t)

    def orientation(self, t):
        """Head axes (columns) at t: linear interpolation, re-orthonormalised (polar factor)."""
        i = int(np.clip(np.searchsorted(self.t, t) - 1, 0, self.t.size - 2))
        w = (t - self.t[i]) / (self.t[i + 1] - self.t[i])
        M = (1 - w) * self.R[i] + w * self.R[i + 1]
        u, _, vt = np.linalg.svd(M)
        return u @ vt


def loads_from_dump(dump: VisItDump, surface, units: CFDUnits, viscosity, pressure="P", velocity="U", read_all=False):
    """Traction-based loads of one dump on one surface (SI in and out).

    Returns a dict with segment ``force`` (n_seg, 3), ``moment`` (n_seg,), ``total_force``,
    ``pressure_force``, ``friction_force`` (3,) and ``face_level``, the level each face was
    sampled on.
    """
    if dump.dim != 3:
        raise InputError(f"{dump.path}: a {dump.dim}-D dump; fluid forces on a body surface need 3-D flow fields")
    mesh = surface.mesh
    centres = mesh.triangles_center / units.length
    p, _, lp = Sampler(dump, pressure, read_all).sample(centres, gradient=False)
    _, gu, lu = Sampler(dump, velocity, read_all).sample(centres, gradient=True)
    p = p[:, 0] * units.pressure
    grad = gu * units.velocity_gradient
    t_p, t_f = traction(p, grad, mesh.face_normals, viscosity)
    area = mesh.area_faces[:, None]
    f_p, f_f = t_p * area, t_f * area
    force, moment = segment_loads(surface, f_p + f_f)
    return {"force": force, "moment": moment, "total_force": (f_p + f_f).sum(0), "pressure_force": f_p.sum(0),
            "friction_force": f_f.sum(0), "face_level": np.minimum(lp, lu)}


def fluid_forces(dump_paths, kin: xr.Dataset, morph: xr.Dataset, units: CFDUnits, viscosity: float,
                 surface: SurfaceParameters = SurfaceParameters(), head_fraction=0.1, plane="global",
                 pressure="P", velocity="U", progress=None, read_all=False) -> xr.Dataset:
    """``fluid_forces.nc`` for a list of dump folders (see docs/data-formats.md).

    ``read_all`` reads every patch instead of only those the surface needs (for benchmarks)."""
    if not (np.isfinite(viscosity) and viscosity > 0):
        raise InputError(f"viscosity must be a positive number of Pa s, got {viscosity!r}")
    ki = KinematicsInterpolator(kin, head_fraction, plane)
    morph = on_grid(morph, ki.s)
    width, height = morph.width.values, morph.height.values
    rows = []
    for k, path in enumerate(dump_paths):
        with VisItDump.open(path) as dump:
            t = dump.time * units.time
            ki.check(t, f"{dump.path / 'summary.samrai'}")
            R = ki.orientation(t)
            surf = body_surface(ki.centreline(t), ki.s, width, height, R[:, 2], surface.n_segments,
                                surface.rings_per_segment, surface.points_per_ring, surface.offset)
            finest = float(np.min(dump.dx[-1])) * units.length
            if k == 0 and surface.offset < 1.5 * finest:
                msg = (f"{dump.path}: surface offset {surface.offset:.3g} m is {surface.offset / finest:.2f} finest cells; "
                       "on immersed-boundary data the sampling stencils then reach into the body (use >= 1.5 cells, "
                       "see results/validation/offset.json)")
                warnings.warn(msg, stacklevel=2)
                if progress:
                    progress("WARNING: " + msg)
            out = loads_from_dump(dump, surf, units, viscosity, pressure, velocity, read_all)
            out.update(offset_cells=surface.offset / finest, time=t, R=R, iteration=dump.iteration, patches_read=len(dump.patches_read),
                       patches_total=len(dump.patches), bytes_read=dump.bytes_read, s=surf.segment_centres,
                       finest_level=int(out["face_level"].max()), coarsest_level=int(out["face_level"].min()))
            rows.append(out)
        if progress:
            progress(f"fluid forces: dump {k + 1}/{len(dump_paths)} (t = {t:.6g} s): read "
                     f"{rows[-1]['patches_read']}/{rows[-1]['patches_total']} patches")
    order = np.argsort([r["time"] for r in rows])
    rows = [rows[i] for i in order]
    return _dataset(rows, surface)


def _dataset(rows, surface) -> xr.Dataset:
    t = np.array([r["time"] for r in rows])
    if np.any(np.diff(t) <= 0):
        raise InputError("two dumps have the same time")
    Fw = np.stack([r["force"] for r in rows])
    R = np.stack([r["R"] for r in rows])
    Fh = np.einsum("tji,tsj->tsi", R, Fw)
    ts3 = ("time", "s", "component_world")
    ds = xr.Dataset(
        {
            "force": (("time", "s", "component"), Fh[..., :2], attrs("N m-1", "fluid force per unit length", frame="head")),
            "force_world": (ts3, Fw, attrs("N m-1", "fluid force per unit length", frame="world")),
            "moment": (("time", "s"), np.stack([r["moment"] for r in rows]),
                       attrs("N", "in-plane fluid moment per unit length about the centreline, counter-clockwise")),
            "total_force": (("time", "component_world"), np.stack([r["total_force"] for r in rows]), attrs("N", "net fluid force", frame="world")),
            "pressure_force": (("time", "component_world"), np.stack([r["pressure_force"] for r in rows]), attrs("N", "net pressure force (S1)", frame="world")),
            "friction_force": (("time", "component_world"), np.stack([r["friction_force"] for r in rows]), attrs("N", "net friction force (S2)", frame="world")),
            "head_orientation": (("time", "world", "axis"), R, attrs("1", "head axes (columns) in world coordinates")),
            "patches_read": (("time",), np.array([r["patches_read"] for r in rows]), attrs("1", "AMR patches read")),
            "bytes_read": (("time",), np.array([r["bytes_read"] for r in rows]), attrs("1", "bytes of patch data read")),
            "iteration": (("time",), np.array([r["iteration"] for r in rows]), attrs("1", "CFD iteration of the dump")),
        },
        coords={"time": ("time", t, attrs("s", "time")), "s": ("s", rows[0]["s"], attrs("m", "arc length of segment centres")),
                "component": ["x", "y"], "component_world": ["x", "y", "z"], "world": ["x", "y", "z"], "axis": ["x", "y", "z"]},
    )
    ds.attrs.update({"surface_offset": surface.offset, "surface_offset_in_finest_cells": float(min(r["offset_cells"] for r in rows)),
                     "n_segments": surface.n_segments,
                     "rings_per_segment": surface.rings_per_segment, "points_per_ring": surface.points_per_ring})
    return ds
