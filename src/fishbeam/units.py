"""Unit strings: parsing, checking and converting to SI.

The one unit vocabulary of fishbeam. The policy at each boundary where data enter:

- fishbeam's own files (kinematics, morphology, every intermediate): SI. Any spelling of the SI
  unit is accepted (``m``, ``metres``; ``N/m``, ``N m-1``); a unit of the same kind but another size
  (``mm``) is refused naming the factor (:func:`same_unit`, used by :func:`fishbeam.io.check_variable`),
  so that a file is never silently rescaled on its way through the stages;
- a ``precomputed`` fluid-force file, written by another program: converted to SI when read
  (:func:`convert`: ``mm``, ``ms``, ``mN m-1``, ``g cm-3``);
- IBAMR dumps: in the run's own units, converted by the trial's ``cfd_*_unit`` (:class:`CFDUnits`);
- tracker files: pixels and frames, converted by the recording's ``scale`` and ``fps``.

A unit of another dimension, or one that cannot be parsed, is an error naming the file and the variable.

Grammar: factors separated by spaces, ``*`` or ``.``, each a unit symbol with an optional SI
prefix and an optional integer exponent (``m-1``, ``m^-1``, ``m2``, ``s**2``); one ``/`` puts
what follows in the denominator.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import xarray as xr

from fishbeam.errors import InputError

UNITS_ATTRIBUTE = "unit_system"

# symbol -> (SI factor, exponents of (m, kg, s))
_BASE = {
    "m": (1.0, (1, 0, 0)),
    "metre": (1.0, (1, 0, 0)),
    "meter": (1.0, (1, 0, 0)),
    "metres": (1.0, (1, 0, 0)),
    "meters": (1.0, (1, 0, 0)),
    "g": (1e-3, (0, 1, 0)),
    "s": (1.0, (0, 0, 1)),
    "sec": (1.0, (0, 0, 1)),
    "second": (1.0, (0, 0, 1)),
    "seconds": (1.0, (0, 0, 1)),
    "N": (1.0, (1, 1, -2)),
    "Pa": (1.0, (-1, 1, -2)),
    "J": (1.0, (2, 1, -2)),
    "W": (1.0, (2, 1, -3)),
    "rad": (1.0, (0, 0, 0)),
    "radian": (1.0, (0, 0, 0)),
    "Nm": (1.0, (2, 1, -2)),  # newton metre (a nanometre is "nm")
    "1": (1.0, (0, 0, 0)),
    "Hz": (1.0, (0, 0, -1)),
}
_PREFIX = {"p": 1e-12, "n": 1e-9, "u": 1e-6, "µ": 1e-6, "μ": 1e-6, "m": 1e-3, "c": 1e-2, "d": 1e-1, "k": 1e3, "M": 1e6}
_FACTOR = re.compile(r"^([A-Za-zµμ]+|1)\^?(-?\d+)?$")


def parse(unit: str):
    """``(factor, dims)``: the SI size of one ``unit`` and its exponents of (m, kg, s)."""
    text = str(unit).strip()
    if text in ("", "-", "dimensionless"):
        return 1.0, (0, 0, 0)
    num, _, den = text.replace("**", "^").partition("/")
    factor, dims = 1.0, np.zeros(3, int)
    for part, sign in ((num, 1), (den, -1)):
        for tok in re.split(r"[\s*.]+", part.strip()) if part.strip() else []:
            mt = _FACTOR.match(tok)
            if not mt:
                raise ValueError(f"cannot parse unit factor '{tok}' in '{unit}'")
            sym, exp = mt.group(1), int(mt.group(2) or 1)
            if sym in _BASE:
                f, d = _BASE[sym]
            elif sym == "kg":
                f, d = 1.0, (0, 1, 0)
            elif len(sym) > 1 and sym[0] in _PREFIX and sym[1:] in _BASE:
                f, d = _BASE[sym[1:]]
                f = f * _PREFIX[sym[0]]
            else:
                raise ValueError(f"unknown unit '{sym}' in '{unit}'")
            factor *= f ** (sign * exp)
            dims += sign * exp * np.array(d)
    return factor, tuple(int(v) for v in dims)


def si_factor(unit: str, target: str) -> float:
    """Factor that turns values in ``unit`` into ``target``; ValueError if the dimensions differ."""
    f, d = parse(unit)
    g, e = parse(target)
    if d != e:
        raise ValueError(f"'{unit}' is not a unit of the same kind as '{target}'")
    return f / g


def same_unit(unit: str, target: str) -> str:
    """Empty if ``unit`` is a spelling of ``target``; otherwise what is wrong, in words (a unit of
    the same kind with another size names the factor; another kind, or a unit that cannot be
    parsed, says so)."""
    try:
        k = si_factor(unit, target)
    except ValueError as exc:  # another kind of unit, or one that cannot be parsed
        return str(exc)
    if abs(k - 1.0) > 1e-12:
        return f"1 {unit} is {k:g} {target}: fishbeam's own files are SI; write the file in '{target}'"
    return ""


def convert(da: xr.DataArray, target: str, source: str, name: str) -> xr.DataArray:
    """``da`` in ``target`` units (values scaled, ``units`` attribute set), or an InputError."""
    got = da.attrs.get("units")
    if got is None:
        raise InputError(
            f"{source}: variable '{name}' has no 'units' attribute (expected '{target}' or a unit of the same kind)"
        )
    try:
        k = si_factor(got, target)
    except ValueError as exc:
        raise InputError(f"{source}: variable '{name}' has units '{got}', expected '{target}' ({exc})") from None
    out = da * k if k != 1.0 else da.copy()
    out.attrs = dict(da.attrs, units=target)
    if k != 1.0:
        out.attrs["converted_from"] = str(got)
    return out


@dataclass(frozen=True)
class CFDUnits:
    """SI size of one CFD unit of length [m], time [s] and mass [kg] (1, 1, 1 for SI).

    ``nondimensional`` says the CFD run has no physical units at all (for example IBAMR's eel3d
    example, rho = 1 and L = 1): the numbers pass through unchanged and every output says so.
    """

    length: float = 1.0
    time: float = 1.0
    mass: float = 1.0
    nondimensional: bool = False

    def __post_init__(self):
        for name in ("length", "time", "mass"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"CFD unit '{name}' must be a positive number, got {v!r}")
        if self.nondimensional and (self.length, self.time, self.mass) != (1.0, 1.0, 1.0):
            raise InputError("a nondimensional CFD run needs CFD units 1, 1, 1 (there is nothing to convert)")

    @property
    def pressure(self):
        return self.mass / (self.length * self.time**2)

    @property
    def velocity(self):
        return self.length / self.time

    @property
    def velocity_gradient(self):
        return 1.0 / self.time

    @property
    def label(self):
        return "nondimensional (CFD units; unit strings give the dimension)" if self.nondimensional else "SI"
