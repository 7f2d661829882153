"""One function per workflow stage, composing the library modules (the workflow scripts only
read inputs, call one of these and write outputs)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from . import fluid as _fluid
from . import frames as _frames
from . import inverse as _inverse
from . import power as _power
from .fluidforces import CFDUnits, ControlVolume, SurfaceParameters, finest_cell, ibamr_chunk, trial_dumps
from .io import InputError, attrs
from .kinematics import check_arc_length, open_kinematics
from .loads import on_kinematics_grid, overlap
from .morphology import check_against_body, on_grid, open_morphology
from .reduced import ResistiveCoefficients, reduced_fluid_forces


def open_trial(kinematics_path, morphology_path, arc_length_tolerance=0.05, extent_tolerance=0.02):
    """A trial's kinematics and morphology, each checked on its own and against each other:
    the centreline's length matches its ``s``, and the morphology spans the same body."""
    kin, morph = open_kinematics(kinematics_path), open_morphology(morphology_path)
    check_arc_length(kin, arc_length_tolerance, str(kinematics_path))
    check_against_body(morph, float(kin.s.values[-1]), extent_tolerance, str(morphology_path), str(kinematics_path))
    return kin, morph


def fictitious(kin, morph, head_fraction=0.1, plane="global", derivative_scheme="central", smoothing=0.0):
    """Head-frame kinematics and fictitious forces (``fictitious_forces.nc``)."""
    return _frames.head_frame(kin, on_grid(morph, kin.s.values), head_fraction, plane, derivative_scheme, smoothing)


def fluid_chunk(
    dumps_dir,
    chunk,
    n_chunks,
    kin,
    frame,
    morph,
    units: CFDUnits,
    fluid_density,
    viscosity,
    surface: SurfaceParameters,
    control: ControlVolume,
    pressure="P",
    velocity="U",
    progress=None,
):
    """Per-dump fluid-force terms of chunk ``chunk`` (0-based) of ``n_chunks`` contiguous blocks of the dumps.

    The offset in cells refers to the finest cell of all the trial's dumps, so every chunk builds
    the same surface."""
    mine, every = trial_dumps(dumps_dir, chunk, n_chunks)
    if not mine:
        return xr.Dataset()
    return ibamr_chunk(
        mine,
        kin,
        frame,
        morph,
        units,
        fluid_density,
        viscosity,
        surface,
        control,
        finest_cell(every, units),
        pressure,
        velocity,
        progress,
    )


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
):
    """``fluid_forces.nc`` of a trial from its fluid source (see :mod:`fishbeam.fluid`).

    ``ibamr``: ``chunks`` (datasets from :func:`fluid_chunk`); ``precomputed``: the file
    ``precomputed`` and ``kin``; ``rft``/``ebt``: ``kin``, ``frame``, ``morph``, ``fluid_density``,
    ``viscosity``, ``reduced`` and the derivative scheme.
    """
    if source == "ibamr":
        return _fluid.gather_ibamr(chunks)
    if source == "precomputed":
        return _fluid.precomputed(precomputed, kin)
    if source in ("rft", "ebt"):
        return reduced_fluid_forces(
            kin, frame, morph, source, fluid_density, viscosity, reduced or ResistiveCoefficients(), derivative_scheme
        )
    raise InputError(f"unknown fluid source {source!r}; choose one of {_fluid.SOURCES}")


def internal_forces(
    frame: xr.Dataset, fluid: xr.Dataset, morph, n_control=12, spline_degree=5, fixed_ends=True, solver="linear"
) -> xr.Dataset:
    """Inverse dynamics at the kinematics times the fluid forces cover (``internal_forces.nc``).

    The world-frame fluid forces are interpolated to the kinematics' (time, s) grid and rotated
    into the head frame of ``frame`` (the fictitious-force stage's output): the one rotation."""
    mask = overlap(frame.time.values, fluid.time.values)
    fr = frame.isel(time=np.flatnonzero(mask))
    R = fr.head_orientation.transpose("time", "world", "axis").values
    loads = on_kinematics_grid(fluid, fr.time.values, fr.s.values, R)
    morph = on_grid(morph, fr.s.values)
    out = _inverse.reconstruct(
        fr,
        morph,
        loads["force"] + fr.force.values,
        loads["moment"] + fr.moment.values,
        n_control,
        spline_degree,
        fixed_ends,
        solver,
    )
    out["fluid_force"] = (
        ("time", "s", "component"),
        loads["force"],
        attrs("N m-1", "fluid force used (interpolated, head frame)", frame="head"),
    )
    out["curvature"] = fr.curvature
    out.attrs["fluid_force_interpolation"] = (
        "cubic spline in time from the fluid-force times, linear in s from "
        "segment centres (end values held), then rotated into the head frame "
        "of fictitious_forces.nc; no extrapolation"
    )
    return out


def power(kin, morph, fluid: xr.Dataset, derivative_scheme="central", smoothing=0.0) -> xr.Dataset:
    """``power.nc`` at the kinematics times the fluid forces cover."""
    mask = overlap(kin.time.values, fluid.time.values)
    k = kin.isel(time=np.flatnonzero(mask))
    loads = on_kinematics_grid(fluid, k.time.values, k.s.values)
    return _power.power(k, on_grid(morph, k.s.values), loads["force_world"], derivative_scheme, smoothing)


def uncertainty(
    kin,
    morph,
    fluid: xr.Dataset,
    nominal: xr.Dataset,
    *,
    source: str,
    frames: dict,
    inverse: dict,
    settings: dict,
    fluid_params: dict | None = None,
    reduced: ResistiveCoefficients | None = None,
    offset_fluids: dict | None = None,
    progress=None,
) -> xr.Dataset:
    """``uncertainty.nc`` of a trial (see :mod:`fishbeam.uncertainty`).

    Parameters
    ----------
    kin, morph, fluid, nominal : the trial's kinematics, morphology, ``fluid_forces.nc`` and
        ``internal_forces.nc`` (the nominal result, checked against its inputs)
    source : the trial's fluid source; ``rft``/``ebt`` forces are recomputed for every noisy copy
        (they depend on the kinematics), CFD forces are the same for every copy
    frames, inverse : the trial's ``frames`` and ``inverse`` settings (head_fraction, plane,
        derivative_scheme, smoothing; n_control, spline_degree, fixed_ends, solver)
    settings : ``level``, ``samples``, ``seed``, ``noise`` (a :class:`TrackingNoise` or None),
        ``n_control`` (alternative control-point counts)
    offset_fluids : {offset label: fluid_forces dataset at that offset} (IBAMR trials)
    """
    from . import uncertainty as unc

    fluid_params = fluid_params or {}

    def solve(k, n_control=inverse["n_control"], fl=None):
        fr = fictitious(
            k, morph, frames["head_fraction"], frames["plane"], frames["derivative_scheme"], frames["smoothing"]
        )
        if fl is None:
            fl = (
                fluid_forces(
                    source,
                    kin=k,
                    frame=fr,
                    morph=morph,
                    reduced=reduced,
                    derivative_scheme=frames["derivative_scheme"],
                    **fluid_params,
                )
                if source in ("rft", "ebt")
                else fluid
            )
        return internal_forces(
            fr, fl, morph, n_control, inverse["spline_degree"], inverse["fixed_ends"], inverse["solver"]
        )

    base = solve(kin)
    x = unc._quantities(nominal)
    for q, v in unc._quantities(base).items():
        if v.shape != x[q].shape or not np.allclose(v, x[q], rtol=1e-9, atol=1e-12 * max(np.abs(v).max(), 1e-300)):
            raise InputError(
                f"internal_forces.nc: '{q}' differs from what its inputs (kinematics, morphology, fluid forces, "
                "inverse settings) give now; re-run the internal_forces stage"
            )
    level = float(settings["level"])
    sources = {}
    noise = settings.get("noise")
    if noise is not None and settings["samples"]:
        ens = unc.tracking_ensemble(kin, noise, int(settings["samples"]), int(settings["seed"]), solve, progress)
        sources["tracking"] = {q: unc.bootstrap_interval(x[q], ens[q], level) for q in unc.QUANTITIES}
    if offset_fluids:
        alts = [unc._quantities(solve(kin, fl=f)) for f in offset_fluids.values()]
        sources["offset"] = {q: unc.choice_interval(x[q], [a[q] for a in alts], level) for q in unc.QUANTITIES}
    others = [n for n in settings.get("n_control", []) if n != inverse["n_control"]]
    if others:
        alts = [unc._quantities(solve(kin, n_control=n)) for n in others]
        sources["basis"] = {q: unc.choice_interval(x[q], [a[q] for a in alts], level) for q in unc.QUANTITIES}
    described = {
        "level": level,
        "samples": settings.get("samples"),
        "seed": settings.get("seed"),
        "noise": noise,
        "offsets": ", ".join(map(str, offset_fluids or {})),
        "n_control": ", ".join(map(str, [inverse["n_control"], *others])),
    }
    return unc.uncertainty_dataset(nominal, sources, level, described)
