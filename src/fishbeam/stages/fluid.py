"""The fluid-force stage (``fluid_forces.nc``) from a trial's source: IBAMR chunks gathered,
a precomputed file, or a reduced-order model. Reading IBAMR dumps is :mod:`fishbeam.stages.ibamr`'s job."""

from __future__ import annotations

from fishbeam.fluid.dataset import SOURCES
from fishbeam.fluid.ibamr.gather import gather_ibamr
from fishbeam.fluid.precomputed import precomputed as read_precomputed
from fishbeam.fluid.reduced_order import ResistiveCoefficients, reduced_fluid_forces
from fishbeam.io import InputError


def fluid_forces(
    source,
    *,
    chunks=None,
    precomputed=None,
    kin=None,
    frame=None,
    morph=None,
    fluid_density=None,
    viscosity=None,
    reduced: ResistiveCoefficients | None = None,
    derivative_scheme="central",
    coverage_tolerance=0.05,
    max_interior_misfit=0.5,
    max_time_offset_fraction=0.02,
):
    """``fluid_forces.nc`` of a trial from its fluid source (see :mod:`fishbeam.fluid.dataset`).

    ``ibamr``: ``chunks`` (datasets from :func:`fishbeam.stages.ibamr.fluid_chunk`), refused with
    the control volume on where the fluid inside the body does not follow it (``max_interior_misfit``),
    and where kinematics and dumps are out of step by more than ``max_time_offset_fraction`` of a
    beat (:func:`fishbeam.fluid.ibamr.gather.time_offset`);
    ``precomputed``: the file ``precomputed``, ``kin`` and ``coverage_tolerance`` (body lengths);
    ``rft``/``ebt``: ``kin``, ``frame``, ``morph``, ``fluid_density`` [kg m-3], ``viscosity``
    [Pa s], ``reduced`` and the derivative scheme.
    """
    if source == "ibamr":
        return gather_ibamr(chunks, max_interior_misfit, max_time_offset_fraction)
    if source == "precomputed":
        return read_precomputed(precomputed, kin, coverage_tolerance)
    if source in ("rft", "ebt"):
        return reduced_fluid_forces(
            kin,
            frame,
            morph,
            source,
            fluid_density=fluid_density,
            viscosity=viscosity,
            coefficients=reduced or ResistiveCoefficients(),
            scheme=derivative_scheme,
        )
    raise InputError(f"unknown fluid source {source!r}; choose one of {SOURCES}")
