"""The uncertainty stage (``uncertainty.nc``): the three sources of
:mod:`fishbeam.mechanics.uncertainty` through the trial's own stages (head frame, fluid forces
for reduced-order trials, inverse), so that what the bands measure is what the workflow does."""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from fishbeam.fluid.reduced_order import ResistiveCoefficients, reduced_fluid_forces
from fishbeam.io import InputError
from fishbeam.mechanics.uncertainty import (
    QUANTITIES,
    quantities,
    bootstrap_interval,
    choice_interval,
    tracking_ensemble,
    uncertainty_dataset,
)
from fishbeam.stages.frames import fictitious
from fishbeam.stages.inverse import internal_forces


def trial_uncertainty(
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
    """``uncertainty.nc`` of a trial: the three sources through the trial's own stages.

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
    fluid_params = fluid_params or {}

    def solve(k, n_control=inverse["n_control"], fl=None):
        with warnings.catch_warnings():  # the trial's own stages warn about its inputs, once, in their jobs
            warnings.simplefilter("ignore")
            return _solve(k, n_control, fl)

    def _solve(k, n_control, fl):
        fr = fictitious(
            k, morph, frames["head_fraction"], frames["plane"], frames["derivative_scheme"], frames["smoothing"]
        )
        if fl is None:
            fl = (
                reduced_fluid_forces(
                    k,
                    fr,
                    morph,
                    source,
                    coefficients=reduced or ResistiveCoefficients(),
                    derivative_scheme=frames["derivative_scheme"],
                    **fluid_params,
                )
                if source in ("rft", "ebt")
                else fluid
            )
        return internal_forces(
            fr, fl, morph, n_control, inverse["spline_degree"], inverse["fixed_ends"], solver=inverse["solver"]
        )

    base = solve(kin)
    x = quantities(nominal)
    for q, v in quantities(base).items():
        if v.shape != x[q].shape or not np.allclose(v, x[q], rtol=1e-9, atol=1e-12 * max(np.abs(v).max(), 1e-300)):
            raise InputError(
                f"internal_forces.nc: '{q}' differs from what its inputs (kinematics, morphology, fluid forces, "
                "inverse settings) give now; re-run the internal_forces stage"
            )
    level = float(settings["level"])
    sources = {}
    noise = settings.get("noise")
    if noise is not None and settings["samples"]:
        ens = tracking_ensemble(kin, noise, int(settings["samples"]), int(settings["seed"]), solve, progress)
        sources["tracking"] = {q: bootstrap_interval(x[q], ens[q], level) for q in QUANTITIES}
    if offset_fluids:
        alts = [quantities(solve(kin, fl=f)) for f in offset_fluids.values()]
        sources["offset"] = {q: choice_interval(x[q], [a[q] for a in alts], level) for q in QUANTITIES}
    others = [n for n in settings.get("n_control", []) if n != inverse["n_control"]]
    if others:
        alts = [quantities(solve(kin, n_control=n)) for n in others]
        sources["basis"] = {q: choice_interval(x[q], [a[q] for a in alts], level) for q in QUANTITIES}
    described = {
        "level": level,
        "samples": settings.get("samples"),
        "seed": settings.get("seed"),
        "noise": noise,
        "offsets": ", ".join(map(str, offset_fluids or {})),
        "n_control": ", ".join(map(str, [inverse["n_control"], *others])),
    }
    return uncertainty_dataset(nominal, sources, level, described)
