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
from dataclasses import replace
from pathlib import Path

import numpy as np
import xarray as xr

from fishbeam.body.frames import orientation_dataset
from fishbeam.body.kinematics import FrameInterpolator, KinematicsInterpolator
from fishbeam.body.morphology import on_grid
from fishbeam.fluid.ibamr.gather import gather_ibamr
from fishbeam.fluid.ibamr.reader import VisItDump, list_dumps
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
from fishbeam.fluid.ibamr.dumpterms import dump_terms, dump_terms_at
from fishbeam.fluid.ibamr.interior import PROBE_STEPS, interior_velocity_misfit, time_offset_reference
from fishbeam.io import attrs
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
    "ibamr_chunks",
    "dump_terms_at",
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
    """Per-dump fluid-force terms of a list of dump folders, ordered by time
    (:func:`ibamr_chunks` does the same at several offsets in one pass over the dumps).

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
    offset = case.surface.offset
    return ibamr_chunks(
        dump_paths, kin, frame, morph, case, offsets=[offset], finest=finest, progress=progress, read_all=read_all
    )[offset]


def ibamr_chunks(
    dump_paths,
    kin: xr.Dataset,
    frame: xr.Dataset,
    morph: xr.Dataset,
    case: IBAMRCase,
    *,
    offsets,
    finest: float | None = None,
    progress=None,
    read_all=False,
) -> dict:
    """:func:`ibamr_chunk` at every surface offset of ``offsets`` (in ``case.surface.offset_unit``),
    reading each dump once: ``{offset: chunk dataset}``, each what :func:`ibamr_chunk` gives with
    that offset in ``case.surface``. ``patches_read`` and ``bytes_read`` are the pass's (all offsets)."""
    units, control, checks = case.units, case.control, case.checks
    ki = KinematicsInterpolator(kin)
    fi = FrameInterpolator(frame)
    morph = on_grid(morph, ki.s)
    finest = finest if finest is not None else finest_cell(dump_paths, units)
    where = str(Path(dump_paths[0]).parent) if len(dump_paths) else "fluid forces"
    surfaces = {}
    for o in offsets:
        surface = replace(case.surface, offset=float(o))
        offset = surface.offset_m(finest)
        if offset < 1.5 * finest:
            msg = (
                f"surface offset {offset:.3g} m is {offset / finest:.2f} finest cells; on immersed-boundary data the "
                "sampling stencils then reach into the body (use >= 1.5 cells, see results/validation/offset.json)"
            )
            warnings.warn(msg, stacklevel=2)
            if progress:
                progress("WARNING: " + msg)
        checks.body(float(ki.s[-1]), float(morph.width.max()), finest, offset, where, control_volume=control.enabled)
        surfaces[o] = (surface, offset, control.counts(morph, surface, offset, finest))
    period, period_source = time_offset_reference(kin)
    shifts = PROBE_STEPS * period
    rows = {o: [] for o in offsets}
    for k, path in enumerate(dump_paths):
        with VisItDump.open(path) as dump:
            per_offset = dump_terms_at(
                dump,
                ki,
                fi,
                morph,
                case,
                surfaces=[(offset, counts) for _, offset, counts in surfaces.values()],
                read_all=read_all,
                probe_shifts=shifts,
            )
            read = {"patches_read": len(dump.patches_read), "patches_total": len(dump.patches)}
            for o, row in zip(offsets, per_offset):
                row.update(read, bytes_read=dump.bytes_read, dump=str(path))
                rows[o].append(row)
        if progress:
            progress(
                f"fluid forces: dump {k + 1}/{len(dump_paths)} (t = {per_offset[0]['time']:.6g} s, "
                f"{len(offsets)} offset(s)): read {read['patches_read']}/{read['patches_total']} patches"
            )
    return {o: _chunk(rows[o], surfaces[o], finest, case, (shifts, period, period_source)) for o in offsets}


def _chunk(rows, setup, finest, case: IBAMRCase, probes):
    """The chunk dataset of one offset's per-dump rows, ordered by time (``setup``: the offset's
    surface parameters, offset [m] and quadrature counts; ``probes``: the probed time shifts)."""
    surface, offset, counts = setup
    shifts, period, period_source = probes
    rows = sorted(rows, key=lambda r: r["time"])
    chunk = chunk_dataset(rows, surface, offset, finest, case.control, units=case.units, counts=counts)
    if rows:
        chunk = chunk.assign_coords(probe_shift=("probe", shifts, attrs("s", "time shift of the kinematics probed")))
        chunk["interior_velocity_misfit_shifted"] = (
            ("time", "probe"),
            np.stack([r["interior_velocity_misfit_shifted"] for r in rows]),
            attrs("1", "interior_velocity_misfit with the kinematics shifted by probe_shift (NaN: outside them)"),
        )
        chunk.attrs["time_offset_reference"] = period
        chunk.attrs["time_offset_reference_source"] = period_source
        reference = case.pressure_reference
        chunk.attrs["pressure_reference"] = (
            f"{reference.value:.9g} (dump units)" if reference.kind == "value" else reference.kind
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
