"""The IBAMR extraction stage: per-dump fluid-force terms of one chunk of a trial's dumps."""

from __future__ import annotations

import xarray as xr

from fishbeam.fluid.ibamr.extraction import IBAMRCase, dumps_of_chunk, finest_cell, ibamr_chunks


def fluid_chunk(dumps_dir, chunk, dumps_per_chunk, kin, frame, morph, *, case: IBAMRCase, progress=None):
    """Per-dump fluid-force terms of chunk ``chunk`` (0-based) of a trial's dumps in blocks of
    ``dumps_per_chunk`` (``None``: all of them, one chunk), for the trial's ``case`` (fluid, CFD
    units, surface, control volume, pressure reference, variables, grid checks).

    The offset in cells refers to the finest cell of all the trial's dumps, so every chunk
    builds the same surface."""
    offset = case.surface.offset
    args = (dumps_dir, chunk, dumps_per_chunk, kin, frame, morph)
    return fluid_chunks(*args, case=case, offsets=[offset], progress=progress)[offset]


def fluid_chunks(dumps_dir, chunk, dumps_per_chunk, kin, frame, morph, *, case: IBAMRCase, offsets, progress=None):
    """:func:`fluid_chunk` at every surface offset of ``offsets`` (in ``case.surface.offset_unit``)
    in one pass over the chunk's dumps: ``{offset: chunk dataset}``."""
    mine, every = dumps_of_chunk(dumps_dir, chunk, dumps_per_chunk)
    if not mine:
        return {o: xr.Dataset() for o in offsets}
    return ibamr_chunks(
        mine, kin, frame, morph, case, offsets=offsets, finest=finest_cell(every, case.units), progress=progress
    )
