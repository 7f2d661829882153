"""An IBAMR trial's case: its fluid (density, viscosity, CFD units), the offset surface, the
moving control volume, the pressure reference and the checks of the grid against the body, as
frozen dataclasses whose defaults are config/config.yaml's (one object through the extraction:
stages, chunks, dumps, studies)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import xarray as xr

from fishbeam.fluid.ibamr import controlvolume as cv
from fishbeam.fluid.ibamr.reader import VisItDump
from fishbeam.fluid.ibamr.surface import N_SEGMENTS, POINTS_PER_RING, RINGS_PER_SEGMENT, body_surface
from fishbeam.io import InputError
from fishbeam.units import CFDUnits


OFFSET_UNITS = ("cells", "m")


@dataclass(frozen=True)
class SurfaceParameters:
    """The offset surface: its offset from the skin and its mesh resolution.

    ``offset`` is in metres (``offset_unit="m"``) or in finest grid cells of the trial's own
    dumps (``offset_unit="cells"``, the largest spacing of the finest level, so that an offset of
    one cell clears one cell in every direction).
    """

    offset: float = 3.0
    offset_unit: str = "cells"
    n_segments: int = N_SEGMENTS
    rings_per_segment: int = RINGS_PER_SEGMENT
    points_per_ring: int = POINTS_PER_RING

    def __post_init__(self):
        if self.offset_unit not in OFFSET_UNITS:
            raise InputError(f"surface offset unit must be one of {OFFSET_UNITS}, not {self.offset_unit!r}")
        if not (np.isfinite(self.offset) and self.offset >= 0):
            raise InputError(f"surface offset must be a non-negative number, got {self.offset!r}")

    def offset_m(self, finest_cell):
        """The offset in metres on a grid whose finest cell is ``finest_cell`` [m]."""
        return self.offset * finest_cell if self.offset_unit == "cells" else self.offset


@dataclass(frozen=True)
class GridChecks:
    """What a trial's CFD grid must resolve of the body before its forces are believed (the
    config's ``checks:``); a body the grid cannot have seen (a unit mistake, a wrong dump folder)
    is refused with the numbers instead of giving forces many times too large.

    Attributes
    ----------
    min_body_cells : body length in finest cells, at least
    min_width_cells : largest section width in finest cells, at least
    finest_level_fraction : share of the offset surface's faces that must sample the finest level
    max_offset_cells : largest offset the project's offset studies cover (eel3d: 2-4 cells, the
        Stokeslet body: 0-3); a larger one is warned about
    """

    min_body_cells: float = 20.0
    min_width_cells: float = 2.0
    finest_level_fraction: float = 1.0
    max_offset_cells: float = 4.0

    @classmethod
    def from_config(cls, checks: dict) -> "GridChecks":
        """From the config's ``checks:`` mapping (keys of other checks are ignored)."""
        return cls(**{k: float(checks[k]) for k in cls.__dataclass_fields__ if k in checks})

    def body(self, length, max_width, finest, offset, source, *, control_volume=True):
        """Refuse a body the finest level does not resolve; warn past the studied offsets (what
        that costs depends on whether the ``control_volume`` is on)."""
        cells = length / finest
        # a body exactly the minimum long is not refused by the rounding of length / finest
        if cells < self.min_body_cells * (1 - 1e-9) or max_width / finest < self.min_width_cells * (1 - 1e-9):
            raise InputError(
                f"{source}: the body is {length:.4g} m long and at most {max_width:.4g} m wide, "
                f"{cells:.3g} x {max_width / finest:.3g} finest cells of {finest:.4g} m (at least "
                f"{self.min_body_cells:g} x {self.min_width_cells:g} needed, checks.min_body_cells, "
                "checks.min_width_cells): the CFD grid cannot have resolved this body; are the trial's "
                "cfd_length_unit and its dumps right?"
            )
        if offset / finest > self.max_offset_cells * (1 + 1e-9):
            cost = (
                "the control volume then holds fluid that does not move with the body"
                if control_volume
                else "the traction is then taken farther from the skin than they show to be accurate"
            )
            warnings.warn(
                f"{source}: surface offset {offset / finest:.3g} finest cells is beyond the "
                f"{self.max_offset_cells:g} cells the offset studies cover (checks.max_offset_cells); {cost}",
                stacklevel=3,
            )

    def levels(self, face_level, finest_level, source):
        """Refuse a surface that lies partly outside the finest level's boxes."""
        share = float(np.mean(face_level >= finest_level))
        if share < self.finest_level_fraction:
            raise InputError(
                f"{source}: {100 * (1 - share):.3g} % of the offset surface's faces lie outside the finest "
                f"level's boxes (sampled on level {int(face_level.min())} of 0-{finest_level}; at most "
                f"{100 * (1 - self.finest_level_fraction):.3g} % allowed, checks.finest_level_fraction): "
                "the body is not where the grid was refined (wrong units, wrong dumps or too large an offset)"
            )


def bend_overlap(centreline, s, width, offset):
    """Largest ``kappa (w/2 + offset)`` along the body: at 1 the offset surface of neighbouring
    sections crosses itself on the inside of the bend (curvature ``kappa`` of the centreline
    (n, 3) [m] over ``s`` [m], section width ``width`` (n,) [m], offset [m])."""
    tangent = np.gradient(centreline, s, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    kappa = np.linalg.norm(np.gradient(tangent, s, axis=0), axis=1)
    return float(np.max(kappa * (0.5 * np.asarray(width) + offset)))


@dataclass(frozen=True)
class PressureReference:
    """The constant subtracted from the dump's pressure before the traction.

    Incompressible solvers fix their pressure's constant arbitrarily (IBAMR's projection leaves it
    free), and through the change of section area along the body that constant moves force from
    segment to segment along the body axis (N and the power per unit length change; the totals, Q
    and M do not). ``kind``:

    * ``"far_field"``: the median of the pressure at the coarsest grid points nearest a lattice of
      ``FAR_FIELD_POINTS`` per side on the six faces of the coarsest level's box,
      ``FAR_FIELD_INSET`` coarsest cells inside it (:meth:`far_field_values`);
    * ``"value"``: ``value`` in the dump's pressure unit;
    * ``"none"``: the dump's pressure as it is.

    The constant used is recorded per dump (``pressure_reference``, Pa).
    """

    kind: str = "far_field"
    value: float = 0.0

    KINDS = ("far_field", "value", "none")
    FAR_FIELD_POINTS = 3
    FAR_FIELD_INSET = 2.0

    @classmethod
    def from_config(cls, value) -> "PressureReference":
        """From the config's ``fluid.pressure_reference``: ``far_field``, ``none`` or a number."""
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise InputError(f"fluid.pressure_reference: far_field, none or a number, not {value!r}")
        return cls(value) if isinstance(value, str) else cls("value", float(value))

    def __post_init__(self):
        if self.kind not in self.KINDS:
            raise InputError(f"pressure reference must be one of {self.KINDS}, not {self.kind!r}")
        if not np.isfinite(self.value):
            raise InputError(f"pressure reference value must be a finite number, got {self.value!r}")

    def far_field_values(self, dump: VisItDump, variable: str) -> np.ndarray:
        """The pressure (dump units) at the coarsest-level grid points nearest a lattice of
        ``FAR_FIELD_POINTS`` per side on the six faces of that level's box, ``FAR_FIELD_INSET``
        coarsest cells inside it; only the stored chunks holding those values are read."""
        coarse = dump.patches_at(0)
        var = dump.variable(variable)
        lo = np.min([p.lower for p in coarse], axis=0) + self.FAR_FIELD_INSET
        hi = np.max([p.upper for p in coarse], axis=0) + (0 if var.cell_centred else 1) - self.FAR_FIELD_INSET
        u = np.linspace(0.0, 1.0, self.FAR_FIELD_POINTS)
        faces = []
        for a in range(dump.dim):
            others = [k for k in range(dump.dim) if k != a]
            grid = np.stack(np.meshgrid(*([u] * len(others)), indexing="ij"), -1).reshape(-1, len(others))
            for side in (lo[a], hi[a]):
                pts = np.empty((grid.shape[0], dump.dim))
                pts[:, a] = side
                pts[:, others] = lo[others] + grid * (hi - lo)[others]
                faces.append(pts)
        index = np.unique(np.rint(np.concatenate(faces)).astype(int), axis=0)  # faces share edges
        values, found = [], np.zeros(len(index), bool)
        extra = 0 if var.cell_centred else 1
        for p in coarse:  # the coarsest level need not fill its box: each point from a patch that holds it
            inside = ~found & np.all((index >= np.array(p.lower)) & (index <= np.array(p.upper) + extra), axis=1)
            if inside.any():
                values.append(dump.read_values(p, variable, index[inside])[:, 0])
                found |= inside
        if not values:
            raise InputError(f"{dump.path}: no far-field point of the pressure reference lies in a coarsest patch")
        return np.concatenate(values)

    def constant(self, dump: VisItDump, variable: str) -> float:
        """The constant for ``dump`` in the dump's pressure unit (``variable``: the pressure's name)."""
        if self.kind == "none":
            return 0.0
        if self.kind == "value":
            return float(self.value)
        return float(np.median(self.far_field_values(dump, variable)))


@dataclass(frozen=True)
class ControlVolume:
    """The moving control volume (:mod:`fishbeam.fluid.ibamr.controlvolume`).

    Attributes
    ----------
    enabled : correct the offset-surface traction to the force on the body
    points_per_cell : quadrature points of the enclosed volume per finest grid cell, along each of
        the three directions, in the band next to the surface where the velocity varies on the grid
        scale (the sampled field is piecewise trilinear on the grid, so the rule must resolve the
        cells there)
    core_points_per_cell : the same inside that band, in the body's interior, which moves with the
        body and is smooth on the body's scale (``None``: ``points_per_cell`` everywhere)
    band_cells : how far the band reaches inside the skin [finest cells]: the immersed boundary's
        kernel spreads the skin over about two cells either side
    body_volume : the CFD body's volume [m3] where it differs from the morphology's (IBAMR
        prints it as "VOLUME OF THE STRUCTURE"); the body's momentum is scaled to it
    """

    enabled: bool = True
    points_per_cell: float = 1.5
    body_volume: float | None = None
    core_points_per_cell: float = 0.25
    band_cells: float = 2.0

    def counts(self, morph: xr.Dataset, surface: SurfaceParameters, offset: float, finest: float):
        """Gauss points per station cell and radial zone for this body and grid: (n_cells, 2, 4), see
        :func:`fishbeam.fluid.ibamr.controlvolume.quadrature_counts`.

        From the cells of the trial's own surface laid straight (morphology, surface resolution,
        offset), not of any one dump's, so every dump, in whatever chunk, is integrated with the same
        rule; each cell gets the points its own size needs
        (:func:`fishbeam.fluid.ibamr.controlvolume.quadrature_counts`).
        """
        s = morph.s.values
        straight = body_surface(
            np.stack([s, 0 * s, 0 * s], 1),
            s,
            morph.width.values,
            morph.height.values,
            np.array([0.0, 0.0, 1.0]),
            surface.n_segments,
            rings_per_segment=surface.rings_per_segment,
            points_per_ring=surface.points_per_ring,
            offset=offset,
        )
        band = offset + self.band_cells * finest if self.core_points_per_cell is not None else 0.0
        return cv.quadrature_counts(
            cv.station_cell_sizes(straight), self.points_per_cell, finest, band, self.core_points_per_cell
        )


@dataclass(frozen=True)
class IBAMRCase:
    """An IBAMR trial's fluid and how its forces are taken from the dumps: one object through the
    extraction (stages, chunks, dumps, studies), defaults those of config/config.yaml.

    fluid_density : [kg m-3] and viscosity : [Pa s], SI
    units : what one CFD unit of the dumps is (length, time, mass)
    surface : the offset surface; control : the moving control volume (the force on the body)
    pressure_reference : the constant taken off the dumps' pressure
    pressure, velocity : the dumps' variable names
    checks : the acceptance checks of the grid against the body
    """

    fluid_density: float
    viscosity: float
    units: CFDUnits = CFDUnits()
    surface: SurfaceParameters = SurfaceParameters()
    control: ControlVolume = ControlVolume()
    pressure_reference: PressureReference = PressureReference()
    pressure: str = "P"
    velocity: str = "U"
    checks: GridChecks = GridChecks()

    def __post_init__(self):
        for name in ("fluid_density", "viscosity"):
            val = getattr(self, name)
            if not (isinstance(val, (int, float)) and np.isfinite(val) and val > 0):
                raise InputError(f"{name} must be a positive number (SI), got {val!r}")


def quadrature_points(counts, points_per_ring):
    """Points of the enclosed-volume rule ``counts`` (:meth:`ControlVolume.counts`) per dump."""
    return int(points_per_ring * np.prod(np.asarray(counts)[..., 1:], axis=-1).sum())
