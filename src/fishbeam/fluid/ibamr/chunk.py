"""The per-dump rows of a chunk of dumps as one dataset (``results/<trial>/fluid_chunks/offset<offset>/``):
the per-segment terms, the per-dump totals and diagnostics, with their units and meanings."""

from __future__ import annotations


import numpy as np
import xarray as xr

from fishbeam.fluid.dataset import segment_bounds
from fishbeam.fluid.ibamr.case import quadrature_points
from fishbeam.io import InputError, attrs


_SEGMENT_VECTORS = {
    "surface_force": ("N m-1", "traction on the offset surface per unit length (S1-S3)"),
    "momentum_flux": ("N m-1", "momentum flux out through the moving offset surface per unit length"),
    "annulus_force": (
        "N m-1",
        "stress and momentum the shell gets from its neighbours through the annular faces between skin and "
        "offset surface at the segment edges, per unit length (zero over the whole body)",
    ),
    "enclosed_momentum": ("kg s-1", "Eulerian momentum inside the offset surface per unit length"),
    "body_momentum": ("kg s-1", "the body's own momentum per unit length (kinematics, morphology)"),
}
_SEGMENT_SCALARS = {
    "surface_moment": ("N", "in-plane moment of the offset-surface traction per unit length"),
    "flux_moment": ("N", "in-plane moment of the momentum flux per unit length"),
    "annulus_moment": ("N", "in-plane moment of annulus_force about the edges' centreline points, per unit length"),
    "enclosed_angular_momentum": (
        "kg m s-1",
        "in-plane angular momentum inside the surface about the centreline, per unit length",
    ),
    "enclosed_transport": ("N", "transport term of the moving reference points, inside the surface, per unit length"),
    "body_angular_momentum": (
        "kg m s-1",
        "the body's in-plane angular momentum about its centreline (rho I w) per unit length",
    ),
    "body_transport": ("N", "transport term of the moving reference points for the body, per unit length"),
}


def chunk_dataset(rows, surface, offset, finest, control, *, units, counts) -> xr.Dataset:
    if not rows:
        return xr.Dataset()
    t = np.array([r["time"] for r in rows])
    if np.any(np.diff(t) <= 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise InputError(
            f"{rows[i].get('dump', 'a dump')} and {rows[i + 1].get('dump', 'another')} have the same time "
            f"({t[i]:.9g} s): the same dump twice, or dumps of two runs in one folder?"
        )
    ts3, ts = ("time", "s", "component_world"), ("time", "s")
    data = {}
    for name, (unit, long_name) in _SEGMENT_VECTORS.items():
        if name in rows[0]:
            data[name] = (ts3, np.stack([r[name] for r in rows]), attrs(unit, long_name, frame="world"))
    for name, (unit, long_name) in _SEGMENT_SCALARS.items():
        if name in rows[0]:
            data[name] = (ts, np.stack([r[name] for r in rows]), attrs(unit, long_name))
    per_time = {
        "pressure_force": ("N", "net pressure force on the offset surface (S1)"),
        "friction_force": ("N", "net friction force on the offset surface (S2)"),
    }
    for name, (unit, long_name) in per_time.items():
        data[name] = (
            ("time", "component_world"),
            np.stack([r[name] for r in rows]),
            attrs(unit, long_name, frame="world"),
        )
    scalars = {
        "patches_read": ("1", "AMR patches read"),
        "bytes_read": ("1", "bytes of patch data read"),
        "iteration": ("1", "CFD iteration of the dump"),
        "finest_level_sampled": ("1", "finest AMR level a face was sampled on"),
        "coarsest_level_sampled": ("1", "coarsest AMR level a face was sampled on"),
        "surface_volume": ("m3", "volume enclosed by the offset surface"),
        "pressure_reference": ("Pa", "constant subtracted from the dump's pressure (fluid.pressure_reference)"),
        "interior_velocity_misfit": (
            "1",
            "rms of (fluid velocity - body velocity) over rms body velocity on the centreline (inside the body)",
        ),
    }
    for r in rows:
        r["finest_level_sampled"] = int(r["face_level"].max())
        r["coarsest_level_sampled"] = int(r["face_level"].min())
    if control.enabled:
        scalars.update(
            enclosed_volume=("m3", "volume of the enclosed-momentum quadrature"),
            min_jacobian_ratio=("1", "smallest over largest Jacobian of that quadrature (< 0: folded)"),
            impulsive_start=("1", "1: the fluid is at rest while the body moves (the dump before an impulsive start)"),
        )
    for name, (unit, long_name) in scalars.items():
        data[name] = (("time",), np.array([r[name] for r in rows]), attrs(unit, long_name))
    ds = xr.Dataset(
        data,
        coords={
            "time": ("time", t, attrs("s", "time")),
            "s": ("s", rows[0]["s"], {**attrs("m", "arc length of segment centres"), "bounds": "s_bounds"}),
            "s_bounds": (
                ("s", "bounds"),
                segment_bounds(rows[0]["s_edges"]),
                attrs("m", "arc length of segment edges"),
            ),
            "component_world": ["x", "y", "z"],
        },
    )
    ds.attrs.update(
        {
            "surface_offset": offset,
            "surface_offset_in_finest_cells": offset / finest,
            "finest_cell": finest,
            "offset_cell_measure": "largest spacing of the finest level",
            "n_segments": surface.n_segments,
            "rings_per_segment": surface.rings_per_segment,
            "points_per_ring": surface.points_per_ring,
            "control_volume": int(control.enabled),
            "unit_system": units.label,
        }
    )
    if control.enabled:
        ds.attrs.update(
            {
                "body_volume_morphology": rows[0]["body_volume_morphology"],
                "body_volume_used": rows[0]["body_volume_used"],
                "body_volume_source": "cfd_body_volume" if control.body_volume else "morphology",
                "quadrature_points_per_finest_cell": control.points_per_cell,
                "quadrature_points_per_dump": quadrature_points(counts, surface.points_per_ring),
                "quadrature_core_points_per_finest_cell": -1.0
                if control.core_points_per_cell is None
                else control.core_points_per_cell,
                "quadrature_band_cells": control.band_cells,
            }
        )
    return ds
