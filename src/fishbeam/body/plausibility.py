"""Plausibility of a trial's inputs: bodies, materials and motions a swimming fish can have.

The unit checks of :mod:`fishbeam.io` catch a file that says the wrong unit; these catch a file
whose numbers cannot be right for a fish in water although every unit attribute is (width and
height in mm labelled m, an area in mm2 labelled m2, a body density of 1 kg m-3, a viscosity a
thousand times water's, times in ms labelled s). Each check raises an :class:`InputError` with
the trial's numbers, the accepted range and the config key (``checks:``) that accepts a
deliberate exception.

Nondimensional CFD runs (IBAMR's eel3d: length 1, rho 1) have no physical scale: there only the
ratios are checked (section sizes against the length, the body's density against the fluid's).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import xarray as xr

from fishbeam.body.frames import plane_normal
from fishbeam.body.morphology import ellipse_area, ellipse_second_moment
from fishbeam.body.signals import dominant_period
from fishbeam.io import InputError

__all__ = [
    "Plausibility",
    "check_morphology",
    "check_materials",
    "motion_descriptors",
    "check_motion",
    "check_tracking_noise",
]


@dataclass(frozen=True)
class Plausibility:
    """What a fish in water can be (the config's ``checks:``; ranges are ``(low, high)``).

    Attributes
    ----------
    section_fraction_range : largest section width and height over the body length
    section_ellipse_factor : a given ``area`` or ``second_moment`` (integrated along the body)
        within this factor of the ellipse of the section's width and height
    body_density_range : tissue density [kg m-3]
    fluid_density_range : fluid density [kg m-3] (water: 998-1025)
    viscosity_range : dynamic viscosity [Pa s] (water from 0 to 80 C: 1.8e-3 to 3.5e-4)
    density_ratio_range : body density over fluid density (every trial, nondimensional ones too)
    beat_frequency_range : tail-beat frequency of the kinematics [Hz]
    max_speed_lengths : fastest centreline point [body lengths per second]
    max_tracking_noise_fraction : tracking noise sd over the tail's lateral amplitude
    """

    section_fraction_range: tuple = (0.005, 0.5)
    section_ellipse_factor: float = 2.0
    body_density_range: tuple = (500.0, 2000.0)
    fluid_density_range: tuple = (900.0, 1100.0)
    viscosity_range: tuple = (2.5e-4, 2.0e-3)
    density_ratio_range: tuple = (0.5, 2.0)
    beat_frequency_range: tuple = (0.2, 150.0)
    max_speed_lengths: float = 500.0
    max_tracking_noise_fraction: float = 0.25

    @classmethod
    def from_config(cls, checks: dict) -> "Plausibility":
        """From the config's ``checks:`` mapping (keys of other checks are ignored)."""
        out = {}
        for f in fields(cls):
            if f.name in checks:
                v = checks[f.name]
                out[f.name] = tuple(float(x) for x in v) if isinstance(v, (list, tuple)) else float(v)
        return cls(**out)


def _outside(value, bounds):
    lo, hi = bounds
    return not (lo <= value <= hi)


def check_morphology(morph: xr.Dataset, length: float, limits: Plausibility, source: str):
    """The sections' size against the body's ``length`` [m], and a given area or second moment
    against the ellipse of the width and height (both integrated along the body, so that a
    vanishing tip section does not decide)."""
    for name in ("width", "height"):
        fraction = float(morph[name].max()) / length
        if _outside(fraction, limits.section_fraction_range):
            lo, hi = limits.section_fraction_range
            raise InputError(
                f"{source}: variable '{name}' is at most {float(morph[name].max()):.4g} m on a body "
                f"{length:.4g} m long ({fraction:.3g} of its length; a fish's is {lo:g}-{hi:g}, "
                "checks.section_fraction_range): is it in other units than its 'units' attribute says?"
            )
    s = morph.s.values
    w, h = morph.width.values, morph.height.values
    for name, ellipse, unit in (
        ("area", ellipse_area(w, h), "m2"),
        ("second_moment", ellipse_second_moment(w, h), "m4"),
    ):
        if name not in morph:
            continue
        given = float(np.trapezoid(morph[name].values, s))
        expected = float(np.trapezoid(ellipse, s))
        ratio = given / expected if expected > 0 else np.inf
        f = limits.section_ellipse_factor
        if not (1.0 / f <= ratio <= f):
            raise InputError(
                f"{source}: variable '{name}' integrates to {given:.4g} {unit} m along the body, {ratio:.3g} times "
                f"the ellipse of its width and height ({expected:.4g}; accepted within a factor {f:g}, "
                f"checks.section_ellipse_factor): is '{name}' in other units than its 'units' attribute says, "
                "or are width and height?"
            )


def check_materials(body_density, fluid_density, viscosity, limits: Plausibility, *, nondimensional, source):
    """Body and fluid densities [kg m-3] and the viscosity [Pa s] against water's and a fish's
    (``fluid_density`` or ``viscosity`` None: not used by the trial). Nondimensional runs: the
    density ratio only."""
    rho_b = float(np.median(np.asarray(body_density, float)))
    if not nondimensional:
        if _outside(rho_b, limits.body_density_range):
            lo, hi = limits.body_density_range
            raise InputError(
                f"{source}: the body's density is {rho_b:.4g} kg m-3; a fish's tissue is {lo:g}-{hi:g} "
                "(checks.body_density_range): is the morphology's 'density' in other units?"
            )
        if fluid_density is not None and _outside(float(fluid_density), limits.fluid_density_range):
            lo, hi = limits.fluid_density_range
            raise InputError(
                f"{source}: fluid_density is {float(fluid_density):.4g} kg m-3; water's is {lo:g}-{hi:g} "
                "(checks.fluid_density_range): is it in other units, or a nondimensional run (column "
                "'nondimensional')?"
            )
        if viscosity is not None and _outside(float(viscosity), limits.viscosity_range):
            lo, hi = limits.viscosity_range
            raise InputError(
                f"{source}: viscosity is {float(viscosity):.4g} Pa s; water's dynamic viscosity is "
                f"{lo:g}-{hi:g} Pa s (0-80 C; checks.viscosity_range): is it in mPa s, or kinematic (m2 s-1)?"
            )
    if fluid_density is not None:
        ratio = rho_b / float(fluid_density)
        if _outside(ratio, limits.density_ratio_range):
            lo, hi = limits.density_ratio_range
            raise InputError(
                f"{source}: the body's density ({rho_b:.4g}) is {ratio:.3g} times the fluid's "
                f"({float(fluid_density):.4g}); "
                f"a swimming fish's is {lo:g}-{hi:g} times (checks.density_ratio_range): are both in the same units?"
            )


def _tail_signal(kin: xr.Dataset):
    """The tail's signed lateral offset from the head's axis over time [m] (in the body's mean
    plane): the signal whose period is the tail beat."""
    P = kin.centreline.transpose("time", "s", "component").sel(component=["x", "y", "z"]).values
    s = kin.s.values
    rel = P - P[:, :1, :]
    normal, _ = plane_normal(rel)
    j = max(1, int(np.searchsorted(s, 0.1 * s[-1])))
    head = rel[:, j, :]
    head /= np.maximum(np.linalg.norm(head, axis=-1, keepdims=True), 1e-300)
    lateral = np.cross(normal, head)
    return np.sum(rel[:, -1, :] * lateral, axis=-1)


def motion_descriptors(kin: xr.Dataset) -> dict:
    """The motion a plausibility check judges: ``beat_frequency`` [Hz] of the tail's lateral
    offset from the head's axis (None: the record holds less than about one beat),
    ``motion_period`` [s], the time scale of that offset on records of any length,
    ``2 pi rms(d/dt) / rms(d2/dt2)`` (a sinusoid's period; meant for smooth, computed motion: it
    follows the noise of tracked data), ``tail_amplitude`` (half its range) [m] and ``max_speed``
    of any centreline point [m s-1]."""
    t = kin.time.values
    tail = _tail_signal(kin)
    period = dominant_period(t, tail) if t.size >= 4 else None
    P = kin.centreline.transpose("time", "s", "component").values
    v = np.gradient(P, t, axis=0)
    tv = np.gradient(tail, t)
    ta = np.gradient(tv, t)
    rms_a = float(np.sqrt(np.mean(ta**2)))
    return {
        "beat_frequency": None if period is None else 1.0 / period,
        "motion_period": 2 * np.pi * float(np.sqrt(np.mean(tv**2))) / rms_a if rms_a > 0 else None,
        "tail_amplitude": 0.5 * float(np.ptp(tail)),
        "max_speed": float(np.linalg.norm(v, axis=-1).max()),
    }


def check_motion(kin: xr.Dataset, limits: Plausibility, *, nondimensional, source) -> dict:
    """The tail-beat frequency and the fastest point of the body against what a swimming fish can
    do (SI trials; a nondimensional run has no physical time). Returns :func:`motion_descriptors`."""
    d = motion_descriptors(kin)
    if nondimensional:
        return d
    length = float(kin.s.values[-1] - kin.s.values[0])
    f = d["beat_frequency"]
    if f is not None and _outside(f, limits.beat_frequency_range):
        lo, hi = limits.beat_frequency_range
        raise InputError(
            f"{source}: the tail beats at {f:.4g} Hz; a swimming fish's tail beats at {lo:g}-{hi:g} Hz "
            "(checks.beat_frequency_range): is coordinate 'time' in other units than its 'units' attribute "
            "says (ms labelled s?)"
        )
    speed = d["max_speed"] / length
    if speed > limits.max_speed_lengths:
        raise InputError(
            f"{source}: a point of the centreline moves at {d['max_speed']:.4g} m s-1, {speed:.4g} body lengths "
            f"per second (at most {limits.max_speed_lengths:g}, checks.max_speed_lengths): are 'time' and "
            "'centreline' in the units their attributes say?"
        )
    return d


def check_tracking_noise(sd, kin: xr.Dataset, limits: Plausibility, source: str):
    """Tracking noise ``sd`` [m] against the body's own motion (the tail's lateral amplitude): a
    noise as large as the motion leaves nothing to reconstruct."""
    amplitude = motion_descriptors(kin)["tail_amplitude"]
    if sd > limits.max_tracking_noise_fraction * amplitude:
        raise InputError(
            f"{source}: tracking noise sd {sd:.4g} m is {sd / amplitude:.3g} times the tail's lateral amplitude "
            f"({amplitude:.4g} m; at most {limits.max_tracking_noise_fraction:g}, "
            "checks.max_tracking_noise_fraction): is the manifest's tracking_sd in m?"
        )
