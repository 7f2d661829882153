"""Fluid forces from IBAMR dumps (spec section 1), per dump and per chunk of dumps.

For each dump: the kinematics are evaluated at the dump's time (never extrapolated beyond the
data's precision), the offset body surface is built (:mod:`fishbeam.fluid.ibamr.surface`) with the
deformation-plane normal of the head frame the fictitious-force stage wrote, pressure and
velocity gradients are sampled at the face centres on the AMR hierarchy (:mod:`fishbeam.fluid.ibamr.sampler`),
converted to SI with the trial's CFD units, turned into traction (S1-S3,
:mod:`fishbeam.fluid.ibamr.traction`) and grouped into body segments. With the control volume on
(:mod:`fishbeam.fluid.ibamr.controlvolume`), the same dump also gives the momentum flux through the moving
surface, the Eulerian momentum inside it and the body's own momentum; their time derivative is
taken across dumps when the chunks are gathered (:func:`fishbeam.fluid.ibamr.gather.gather_ibamr`), so the
answer does not depend on how the dumps were split into chunks.

Everything here is in the world frame; the head-frame rotation happens once, downstream.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from fishbeam.body.frames import orientation_dataset
from fishbeam.body.kinematics import FrameInterpolator, KinematicsInterpolator
from fishbeam.body.morphology import on_grid
from fishbeam.fluid.ibamr.gather import gather_ibamr
from fishbeam.fluid.ibamr import controlvolume as cv
from fishbeam.fluid.ibamr.reader import VisItDump, list_dumps
from fishbeam.fluid.ibamr.sampler import Sampler, WholeFieldSampler
from fishbeam.fluid.ibamr.surface import body_surface
from fishbeam.fluid.ibamr.traction import segment_loads, traction
from fishbeam.fluid.ibamr.case import (
    OFFSET_UNITS,
    ControlVolume,
    GridChecks,
    IBAMRCase,
    PressureReference,
    SurfaceParameters,
    bend_overlap,
    quadrature_points,
)
from fishbeam.fluid.ibamr.chunk import chunk_dataset
from fishbeam.fluid.ibamr.interior import PROBE_STEPS, sample_named, interior_velocity_misfit, time_offset_reference
from fishbeam.io import InputError, attrs
from fishbeam.units import CFDUnits


__all__ = [
    "OFFSET_UNITS",
    "ControlVolume",
    "GridChecks",
    "IBAMRCase",
    "PressureReference",
    "SurfaceParameters",
    "bend_overlap",
    "quadrature_points",
    "finest_cell",
    "dump_terms",
    "time_offset_reference",
    "interior_velocity_misfit",
    "ibamr_chunk",
    "dumps_of_chunk",
    "extract_fluid_forces",
]


def finest_cell(dump_paths, units: CFDUnits) -> float:
    """Largest spacing of the finest level over all dumps [m] (one value for the whole trial, so
    that every dump, in whatever chunk, gets the same surface)."""
    cells = []
    for path in dump_paths:
        with VisItDump.open(path) as dump:
            cells.append(float(np.max(dump.dx[-1])))
    return max(cells) * units.length


def dump_terms(
    dump: VisItDump,
    ki: KinematicsInterpolator,
    frame: FrameInterpolator,
    morph: xr.Dataset,
    case: IBAMRCase,
    *,
    offset: float,
    counts=(1, 1, 1),
    read_all=False,
    annulus_points_per_cell: float = 1.0,
    probe_shifts=(0.0,),
) -> dict:
    """Every per-dump integral of one dump (SI, world frame; nothing differentiated in time), at
    the surface ``offset`` [m] of ``case`` with the control volume's quadrature ``counts``.

    Returns a dict of per-segment loads (``surface_force`` (n_seg, 3) [N m-1],
    ``surface_moment`` (n_seg,) [N]), totals and, with the control volume, the per-unit-length
    ``momentum_flux``, ``flux_moment``, ``enclosed_momentum``, ``enclosed_angular_momentum``,
    ``enclosed_transport``, ``body_momentum``, ``body_angular_momentum``, ``body_transport``.
    """
    units, fluid_density, viscosity = case.units, case.fluid_density, case.viscosity
    surface, control, checks = case.surface, case.control, case.checks
    pressure, velocity, pressure_reference = case.pressure, case.velocity, case.pressure_reference
    if dump.dim != 3:
        raise InputError(f"{dump.path}: a {dump.dim}-D dump; fluid forces on a body surface need 3-D flow fields")
    source = f"{dump.path / 'summary.samrai'}"
    t = ki.check(dump.time * units.time, source)
    if t < frame.t[0] - frame.tolerance or t > frame.t[-1] + frame.tolerance:
        raise InputError(
            f"{source}: time {t:.9g} s lies outside the head frame's times ({frame.t[0]:.9g} .. {frame.t[-1]:.9g} s)"
        )
    width, height = morph.width.values, morph.height.values
    overlap = bend_overlap(ki.centreline(t), ki.s, width, offset)
    if overlap >= 1.0:
        raise InputError(
            f"{source}: at t = {t:.6g} s the body bends so sharply that the offset surface of neighbouring "
            f"sections overlaps (curvature x (half width + offset) = {overlap:.3g} >= 1, offset {offset:.4g} m): "
            "use a smaller fluid.offset"
        )

    def build(tt, with_mesh=True):
        return body_surface(
            ki.centreline(tt),
            ki.s,
            width,
            height,
            frame.normal(tt),
            surface.n_segments,
            rings_per_segment=surface.rings_per_segment,
            points_per_ring=surface.points_per_ring,
            offset=offset,
            section_axis=ki.section_axis(tt),
            with_mesh=with_mesh,
        )

    surf = build(t)
    mesh = surf.mesh
    centres = mesh.triangles_center / units.length
    sampler = WholeFieldSampler if read_all else Sampler
    p_sampler = sampler(dump, pressure)
    p0 = pressure_reference.constant(dump, pressure)
    p, _, lp = sample_named(p_sampler, centres, False, "the offset surface's face centres")
    u_sampler = sampler(dump, velocity)
    u_f, gu, lu = sample_named(u_sampler, centres, True, "the offset surface's face centres")
    checks.levels(np.minimum(lp, lu), dump.n_levels - 1, source)
    p = (p[:, 0] - p0) * units.pressure
    misfit = interior_velocity_misfit(u_sampler, ki, t, units)
    # the same misfit with the kinematics shifted in time: where the interior follows the body, its
    # minimum says whether kinematics and dumps are in step (fishbeam.fluid.ibamr.gather)
    shifted = np.array(
        [
            misfit
            if tau == 0
            else interior_velocity_misfit(u_sampler, ki, t + tau, units)
            if ki.t[0] <= t + tau <= ki.t[-1]
            else np.nan
            for tau in probe_shifts
        ]
    )
    t_p, t_f = traction(p, gu * units.velocity_gradient, mesh.face_normals, viscosity)
    area = mesh.area_faces[:, None]
    f_p, f_f = t_p * area, t_f * area
    force, moment = segment_loads(surf, f_p + f_f)
    seg_len = np.diff(surf.segment_edges)
    out = {
        "time": t,
        "iteration": dump.iteration,
        "s": surf.segment_centres,
        "s_edges": surf.segment_edges,
        "surface_force": force,
        "surface_moment": moment,
        "pressure_force": f_p.sum(0),
        "friction_force": f_f.sum(0),
        "face_level": np.minimum(lp, lu),
        "surface_volume": float(mesh.volume),
        "pressure_reference": p0 * units.pressure,
        "interior_velocity_misfit": misfit,
        "interior_velocity_misfit_shifted": shifted,
    }
    if control.enabled:
        n_seg = seg_len.size
        normal = surf.normal
        dt = 1e-3 * float(np.min(np.diff(ki.t)))
        u_S, ring_velocity, centre_velocity = cv.surface_motion(
            lambda tt: build(tt, with_mesh=False), t, dt, mesh.faces
        )
        u_f = u_f * units.velocity
        flux, flux_m = cv.momentum_flux(surf, u_f, u_S, fluid_density)
        # the annular faces between skin and surface at the segment edges (closed segment balances)
        finest_here = float(np.max(dump.dx[-1])) * units.length
        ann = cv.annulus_quadrature(surf, *cv.annulus_counts(surf, annulus_points_per_cell, finest_here))
        what = "the annular faces at the segment edges"
        x_a = ann["points"] / units.length
        p_a, _, _ = sample_named(p_sampler, x_a, False, what)
        u_a, gu_a, _ = sample_named(u_sampler, x_a, True, what)
        u_a = u_a * units.velocity
        area = np.linalg.norm(ann["area"], axis=1)
        unit_n = ann["area"] / np.where(area > 0, area, 1.0)[:, None]
        ta_p, ta_f = traction((p_a[:, 0] - p0) * units.pressure, gu_a * units.velocity_gradient, unit_n, viscosity)
        edge_centres = surf.ring_centres[surf.edge_rings]
        a_force, a_moment = cv.annulus_exchange(
            ann,
            (ta_p + ta_f) * area[:, None],
            u_a,
            cv.annulus_velocity(ann, ring_velocity, centre_velocity),
            rho=fluid_density,
            centres=edge_centres,
            normal=surf.normal,
            n_seg=seg_len.size,
        )
        vel = ki.velocity(t)
        x_c = ki.centreline(t)
        station = _station_functions(ki.s, x_c, vel)
        P_in, L_in, T_in = np.zeros((n_seg, 3)), np.zeros(n_seg), np.zeros(n_seg)
        ranges, volume, at_rest = [], 0.0, not np.any(u_f)
        # the enclosed volume block by block: one block of points and velocities in memory at a time
        for quad in cv.quadrature_blocks(surf, counts):
            what = f"the enclosed-volume quadrature ({quad['points'].shape[0]} points of a block)"
            u_q, _, _ = sample_named(u_sampler, quad["points"] / units.length, False, what)
            at_rest = at_rest and not np.any(u_q)
            P, L, T = cv.enclosed_momentum(
                quad, u_q * units.velocity, rho=fluid_density, stations=station, normal=normal, n_seg=n_seg
            )
            P_in += P
            L_in += L
            T_in += T
            volume += float(quad["weights"].sum())
            ranges.append(quad["jacobian_range"])
        rho_A = (morph.density * morph.area).values
        rho_I = (morph.density * morph.second_moment).values
        volume_morph = float(np.trapezoid(morph.area.values, ki.s))
        scale = control.body_volume / volume_morph if control.body_volume else 1.0
        P_b, L_b, T_b = cv.body_momentum(x_c, vel, ki.s, scale * rho_A, scale * rho_I, normal, edges=surf.segment_edges)
        # the fluid at rest while the body moves: the dump before an impulsive start (IBAMR's
        # step 0); the momentum jumps just after it, so no time derivative may span it
        moving = float(np.linalg.norm(vel, axis=1).max()) > 1e-6 * ki.speed_scale
        out.update(
            momentum_flux=flux / seg_len[:, None],
            flux_moment=flux_m / seg_len,
            annulus_force=a_force / seg_len[:, None],
            annulus_moment=a_moment / seg_len,
            enclosed_momentum=P_in / seg_len[:, None],
            enclosed_angular_momentum=L_in / seg_len,
            enclosed_transport=T_in / seg_len,
            body_momentum=P_b / seg_len[:, None],
            body_angular_momentum=L_b / seg_len,
            body_transport=T_b / seg_len,
            enclosed_volume=volume,
            min_jacobian_ratio=cv.jacobian_ratio(ranges),
            body_volume_morphology=volume_morph,
            body_volume_used=control.body_volume or volume_morph,
            impulsive_start=int(at_rest and moving),
        )
    return out


def _station_functions(s, centreline, velocity):
    """Centreline point, velocity and unit tangent at any arc length (cubic splines in s)."""
    from scipy.interpolate import make_interp_spline

    k = 3 if s.size > 3 else 1
    cs = make_interp_spline(s, centreline, k=k, axis=0)
    vs = make_interp_spline(s, velocity, k=k, axis=0)
    ts = cs.derivative()

    def tangent(q):
        d = ts(np.clip(q, s[0], s[-1]))
        return d / np.linalg.norm(d, axis=1, keepdims=True)

    return (lambda q: cs(np.clip(q, s[0], s[-1]))), (lambda q: vs(np.clip(q, s[0], s[-1]))), tangent


def ibamr_chunk(
    dump_paths,
    kin: xr.Dataset,
    frame: xr.Dataset,
    morph: xr.Dataset,
    case: IBAMRCase,
    *,
    finest: float | None = None,
    progress=None,
    read_all=False,
) -> xr.Dataset:
    """Per-dump fluid-force terms of a list of dump folders, ordered by time.

    Parameters
    ----------
    dump_paths : dump folders (``visit_dump.NNNNN``)
    kin, frame, morph : the trial's kinematics, the fictitious-force stage's output (for its
        head frame; any dataset with ``head_orientation`` (time, world, axis) works) and morphology
    case : the fluid (density, viscosity, CFD units), the offset surface, the control volume, the
        pressure reference, the dumps' variables and the grid checks
    finest : the finest cell of the trial [m] (default: of these dumps), for offsets in cells
    read_all : read every patch (the whole-field baseline of benchmarks/fluid_forces.py)
    """
    units, surface, control, checks = case.units, case.surface, case.control, case.checks
    pressure_reference = case.pressure_reference
    ki = KinematicsInterpolator(kin)
    fi = FrameInterpolator(frame)
    morph = on_grid(morph, ki.s)
    finest = finest if finest is not None else finest_cell(dump_paths, units)
    offset = surface.offset_m(finest)
    if offset < 1.5 * finest:
        msg = (
            f"surface offset {offset:.3g} m is {offset / finest:.2f} finest cells; on immersed-boundary data the "
            "sampling stencils then reach into the body (use >= 1.5 cells, see results/validation/offset.json)"
        )
        warnings.warn(msg, stacklevel=2)
        if progress:
            progress("WARNING: " + msg)
    where = str(Path(dump_paths[0]).parent) if len(dump_paths) else "fluid forces"
    checks.body(float(ki.s[-1]), float(morph.width.max()), finest, offset, where, control_volume=control.enabled)
    counts = control.counts(morph, surface, offset, finest)
    period, period_source = time_offset_reference(kin)
    shifts = PROBE_STEPS * period
    rows = []
    for k, path in enumerate(dump_paths):
        with VisItDump.open(path) as dump:
            row = dump_terms(
                dump, ki, fi, morph, case, offset=offset, counts=counts, read_all=read_all, probe_shifts=shifts
            )
            row.update(patches_read=len(dump.patches_read), patches_total=len(dump.patches), bytes_read=dump.bytes_read)
            row["dump"] = str(path)
        rows.append(row)
        if progress:
            progress(
                f"fluid forces: dump {k + 1}/{len(dump_paths)} (t = {row['time']:.6g} s): read "
                f"{row['patches_read']}/{row['patches_total']} patches"
            )
    rows.sort(key=lambda r: r["time"])
    chunk = chunk_dataset(rows, surface, offset, finest, control, units=units, counts=counts)
    if rows:
        chunk = chunk.assign_coords(probe_shift=("probe", shifts, attrs("s", "time shift of the kinematics probed")))
        chunk["interior_velocity_misfit_shifted"] = (
            ("time", "probe"),
            np.stack([r["interior_velocity_misfit_shifted"] for r in rows]),
            attrs("1", "interior_velocity_misfit with the kinematics shifted by probe_shift (NaN: outside them)"),
        )
        chunk.attrs["time_offset_reference"] = period
        chunk.attrs["time_offset_reference_source"] = period_source
        chunk.attrs["pressure_reference"] = (
            f"{pressure_reference.value:.9g} (dump units)"
            if pressure_reference.kind == "value"
            else pressure_reference.kind
        )
    return chunk


def dumps_of_chunk(dumps_dir, chunk=0, dumps_per_chunk=None):
    """The dump folders of chunk ``chunk`` (0-based) of contiguous blocks of ``dumps_per_chunk``
    (``None``: one block of all), and all of them."""
    dumps = list_dumps(dumps_dir)
    if dumps_per_chunk is None:
        return (dumps if chunk == 0 else []), dumps
    return dumps[chunk * dumps_per_chunk : (chunk + 1) * dumps_per_chunk], dumps


def extract_fluid_forces(
    dump_paths,
    kin: xr.Dataset,
    morph: xr.Dataset,
    case: IBAMRCase,
    *,
    frame: xr.Dataset | None = None,
    progress=None,
    read_all=False,
) -> xr.Dataset:
    """``fluid_forces.nc`` of a list of dumps in one call (chunk and gather).

    Without ``frame`` the head frame comes from :func:`fishbeam.body.frames.orientation_dataset` with
    its defaults. The control volume needs the time derivatives across dumps: for a single dump
    of a steady flow, give ``case`` a ``ControlVolume(enabled=False)``.
    """

    frame = frame if frame is not None else orientation_dataset(kin)
    chunk = ibamr_chunk(dump_paths, kin, frame, morph, case, progress=progress, read_all=read_all)
    return gather_ibamr([chunk])
