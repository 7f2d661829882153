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
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from fishbeam.body.frames import orientation_dataset
from fishbeam.body.plausibility import motion_descriptors
from fishbeam.body.kinematics import FrameInterpolator, KinematicsInterpolator
from fishbeam.body.morphology import on_grid
from fishbeam.fluid.dataset import segment_bounds
from fishbeam.fluid.ibamr.gather import gather_ibamr
from fishbeam.fluid.ibamr import controlvolume as cv
from fishbeam.fluid.ibamr.reader import VisItDump, list_dumps
from fishbeam.fluid.ibamr.sampler import Sampler, WholeFieldSampler
from fishbeam.fluid.ibamr.surface import body_surface
from fishbeam.fluid.ibamr.traction import segment_loads, traction
from fishbeam.io import InputError, attrs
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
    n_segments: int = 40
    rings_per_segment: int = 6
    points_per_ring: int = 48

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
    p, _, lp = _sample(p_sampler, centres, False, "the offset surface's face centres")
    u_sampler = sampler(dump, velocity)
    u_f, gu, lu = _sample(u_sampler, centres, True, "the offset surface's face centres")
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
    ds = np.diff(surf.segment_edges)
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
        n_seg = ds.size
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
        p_a, _, _ = _sample(p_sampler, x_a, False, what)
        u_a, gu_a, _ = _sample(u_sampler, x_a, True, what)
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
            n_seg=ds.size,
        )
        vel = ki.velocity(t)
        x_c = ki.centreline(t)
        station = _station_functions(ki.s, x_c, vel)
        P_in, L_in, T_in = np.zeros((n_seg, 3)), np.zeros(n_seg), np.zeros(n_seg)
        ranges, volume, at_rest = [], 0.0, not np.any(u_f)
        # the enclosed volume block by block: one block of points and velocities in memory at a time
        for quad in cv.quadrature_blocks(surf, counts):
            what = f"the enclosed-volume quadrature ({quad['points'].shape[0]} points of a block)"
            u_q, _, _ = _sample(u_sampler, quad["points"] / units.length, False, what)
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
            momentum_flux=flux / ds[:, None],
            flux_moment=flux_m / ds,
            annulus_force=a_force / ds[:, None],
            annulus_moment=a_moment / ds,
            enclosed_momentum=P_in / ds[:, None],
            enclosed_angular_momentum=L_in / ds,
            enclosed_transport=T_in / ds,
            body_momentum=P_b / ds[:, None],
            body_angular_momentum=L_b / ds,
            body_transport=T_b / ds,
            enclosed_volume=volume,
            min_jacobian_ratio=cv.jacobian_ratio(ranges),
            body_volume_morphology=volume_morph,
            body_volume_used=control.body_volume or volume_morph,
            impulsive_start=int(at_rest and moving),
        )
    return out


# kinematics time shifts probed by the interior-velocity misfit, in time_offset_reference units
PROBE_STEPS = np.arange(-3, 4) * 0.01


def time_offset_reference(kin: xr.Dataset):
    """(time [s], what it is): the scale a time offset between kinematics and dumps is measured
    in, the tail-beat period where the record holds a beat, else the time scale of the tail's
    motion (:func:`fishbeam.body.plausibility.motion_descriptors`), else the record's duration."""
    d = motion_descriptors(kin)
    if d["beat_frequency"] is not None:
        return 1.0 / d["beat_frequency"], "the tail-beat period"
    if d["motion_period"] is not None:
        return d["motion_period"], "the time scale of the tail's motion, 2 pi rms(v) / rms(a) (no whole beat recorded)"
    return float(kin.time.values[-1] - kin.time.values[0]), "the kinematics' duration"


def interior_velocity_misfit(sampler, ki: KinematicsInterpolator, t, units: CFDUnits) -> float:
    """How far the fluid inside the body is from moving with it: the rms of ``u - v`` over the rms
    of ``v`` on the centreline (``v`` its velocity from the kinematics; three stations kept clear of
    each end, where the body is thinner than the grid). The moving control volume and the flow
    route assume an immersed-boundary interior that moves with the body (misfit well below 1);
    a flow whose interior does not (a singularity solution, a body-fitted solver's empty interior)
    gives about 1 or more. NaN for a body at rest."""
    x = ki.centreline(t)[3:-3]
    v = ki.velocity(t)[3:-3]
    u, _, _ = _sample(sampler, x / units.length, False, "the centreline (interior-velocity check)")
    scale = np.sqrt(np.mean(np.sum(v**2, axis=1)))
    if not scale > 0:
        return float("nan")
    return float(np.sqrt(np.mean(np.sum((u * units.velocity - v) ** 2, axis=1))) / scale)


def _sample(sampler, points, gradient, what):
    """``sampler.sample`` with a memory error that names the dump, the variable and the point set."""
    try:
        return sampler.sample(points, gradient=gradient)
    except MemoryError as exc:
        raise MemoryError(
            f"{sampler.dump.path}: out of memory sampling '{sampler.var.name}' at {what}; "
            f"{len(sampler.dump.patches)} patches in the dump, {len(sampler.dump.patches_read)} read so far "
            "(raise the job's mem_mb, or lower fluid.control_volume.points_per_cell)"
        ) from exc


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
    ds = _chunk_dataset(rows, surface, offset, finest, control, units=units, counts=counts)
    if rows:
        ds = ds.assign_coords(probe_shift=("probe", shifts, attrs("s", "time shift of the kinematics probed")))
        ds["interior_velocity_misfit_shifted"] = (
            ("time", "probe"),
            np.stack([r["interior_velocity_misfit_shifted"] for r in rows]),
            attrs("1", "interior_velocity_misfit with the kinematics shifted by probe_shift (NaN: outside them)"),
        )
        ds.attrs["time_offset_reference"] = period
        ds.attrs["time_offset_reference_source"] = period_source
        ds.attrs["pressure_reference"] = (
            f"{pressure_reference.value:.9g} (dump units)"
            if pressure_reference.kind == "value"
            else pressure_reference.kind
        )
    return ds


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


def _chunk_dataset(rows, surface, offset, finest, control, *, units, counts) -> xr.Dataset:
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


def trial_dumps(dumps_dir, chunk=0, dumps_per_chunk=None):
    """The dump folders of chunk ``chunk`` (0-based) of contiguous blocks of ``dumps_per_chunk``
    (``None``: one block of all), and all of them."""
    dumps = list_dumps(dumps_dir)
    if dumps_per_chunk is None:
        return (dumps if chunk == 0 else []), dumps
    return dumps[chunk * dumps_per_chunk : (chunk + 1) * dumps_per_chunk], dumps


def fluid_forces(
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
