"""The integrals of one IBAMR dump, in named steps: the dump's time and the surface checked, the
offset surface built, the method's traction on it (S1-S3), whether the fluid inside follows the
body, and with the moving control volume its flux, annulus, enclosed and body terms
(:mod:`fishbeam.fluid.ibamr.controlvolume`). SI, world frame; nothing differentiated in time.
:mod:`fishbeam.fluid.ibamr.extraction` calls it once per dump."""

from __future__ import annotations

import numpy as np
import xarray as xr

from fishbeam.body.kinematics import FrameInterpolator, KinematicsInterpolator
from fishbeam.fluid.ibamr import controlvolume as cv
from fishbeam.fluid.ibamr.case import IBAMRCase, bend_overlap
from fishbeam.fluid.ibamr.interior import interior_velocity_misfit, sample_named
from fishbeam.fluid.ibamr.reader import VisItDump
from fishbeam.fluid.ibamr.sampler import Sampler, WholeFieldSampler
from fishbeam.fluid.ibamr.surface import body_surface
from fishbeam.fluid.ibamr.traction import segment_loads, traction
from fishbeam.io import InputError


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
    The steps: the dump's time and the surface checked, the surface built, the traction on it
    (S1-S3), the interior's misfit, and with the control volume its terms
    (:func:`control_volume_terms`). :func:`dump_terms_at` does the same at several offsets.
    """
    (row,) = dump_terms_at(
        dump,
        ki,
        frame,
        morph,
        case,
        surfaces=[(offset, counts)],
        read_all=read_all,
        annulus_points_per_cell=annulus_points_per_cell,
        probe_shifts=probe_shifts,
    )
    return row


def dump_terms_at(
    dump: VisItDump,
    ki: KinematicsInterpolator,
    frame: FrameInterpolator,
    morph: xr.Dataset,
    case: IBAMRCase,
    *,
    surfaces,
    read_all=False,
    annulus_points_per_cell: float = 1.0,
    probe_shifts=(0.0,),
) -> list[dict]:
    """:func:`dump_terms` at every ``(offset [m], counts)`` of ``surfaces``, in one pass over the
    dump: each patch is read once (the samplers cache what they read), and what does not depend
    on the offset (the dump's time, the pressure's constant, the interior's misfit) is done once.
    One dict per surface, each what :func:`dump_terms` gives at that offset."""
    source, t = _checked_time(dump, ki, frame, case.units)
    for offset, _ in surfaces:
        _check_bend(source, t, ki, morph.width.values, offset)
    sampler = WholeFieldSampler if read_all else Sampler
    samplers = (sampler(dump, case.pressure), sampler(dump, case.velocity))
    misfits = interior_misfits(samplers[1], ki, t, case.units, probe_shifts)
    p0 = case.pressure_reference.constant(dump, case.pressure)  # dump units, one per dump
    rows = []
    for offset, counts in surfaces:
        build = _surface_builder(ki, frame, morph, case.surface, offset)
        surf = build(t)
        traction_rows, fluid = surface_traction(dump, surf, samplers, case, source, p0)
        out = {"time": t, **traction_rows, **misfits}
        if case.control.enabled:
            quadrature = {"counts": counts, "annulus_points_per_cell": annulus_points_per_cell}
            out.update(
                control_volume_terms(
                    dump, t, ki, morph, case, surface=(surf, build), samplers=samplers, fluid=fluid, **quadrature
                )
            )
        rows.append(out)
    return rows


def _checked_time(dump: VisItDump, ki: KinematicsInterpolator, frame: FrameInterpolator, units):
    """``(source, t)``: the dump's summary file and its time [s], inside the kinematics' and the
    head frame's times (else an InputError)."""
    if dump.dim != 3:
        raise InputError(f"{dump.path}: a {dump.dim}-D dump; fluid forces on a body surface need 3-D flow fields")
    source = f"{dump.path / 'summary.samrai'}"
    t = ki.check(dump.time * units.time, source)
    if t < frame.t[0] - frame.tolerance or t > frame.t[-1] + frame.tolerance:
        raise InputError(
            f"{source}: time {t:.9g} s lies outside the head frame's times ({frame.t[0]:.9g} .. {frame.t[-1]:.9g} s)"
        )
    return source, t


def _check_bend(source, t, ki: KinematicsInterpolator, width, offset):
    """Refuse an offset at which neighbouring sections' surfaces overlap on the inside of a bend."""
    overlap = bend_overlap(ki.centreline(t), ki.s, width, offset)
    if overlap >= 1.0:
        raise InputError(
            f"{source}: at t = {t:.6g} s the body bends so sharply that the offset surface of neighbouring "
            f"sections overlaps (curvature x (half width + offset) = {overlap:.3g} >= 1, offset {offset:.4g} m): "
            "use a smaller fluid.offset"
        )


def _surface_builder(ki: KinematicsInterpolator, frame: FrameInterpolator, morph, surface, offset):
    """``build(t, with_mesh=True)``: the offset surface at time ``t``, ``offset`` [m] from the skin."""
    width, height = morph.width.values, morph.height.values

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

    return build


def surface_traction(dump: VisItDump, surf, samplers, case: IBAMRCase, source, p0):
    """The method's traction on the offset surface (S1-S3) grouped into force and moment per
    segment, with what the dump gave for it; ``p0`` is the constant taken off the dump's pressure
    (dump units, :meth:`~fishbeam.fluid.ibamr.case.PressureReference.constant`). Returns ``(out,
    fluid)``: the per-dump rows, and the fluid at the faces (``velocity`` [m s-1], ``p0``)."""
    units = case.units
    p_sampler, u_sampler = samplers
    mesh = surf.mesh
    centres = mesh.triangles_center / units.length
    p, _, lp = sample_named(p_sampler, centres, False, "the offset surface's face centres")
    u_f, gu, lu = sample_named(u_sampler, centres, True, "the offset surface's face centres")
    case.checks.levels(np.minimum(lp, lu), dump.n_levels - 1, source)
    p = (p[:, 0] - p0) * units.pressure
    t_p, t_f = traction(p, gu * units.velocity_gradient, mesh.face_normals, case.viscosity)
    area = mesh.area_faces[:, None]
    f_p, f_f = t_p * area, t_f * area
    force, moment = segment_loads(surf, f_p + f_f)
    out = {
        "iteration": dump.iteration,
        "s": surf.segment_centres,
        "s_edges": surf.segment_edges,
        "surface_force": force,
        "surface_moment": moment,
        "pressure_force": f_p.sum(0),
        "friction_force": f_f.sum(0),
        "face_level": np.minimum(lp, lu),
        "surface_volume": surf.volume,
        "pressure_reference": p0 * units.pressure,
    }
    return out, {"velocity": u_f * units.velocity, "p0": p0}


def interior_misfits(u_sampler, ki: KinematicsInterpolator, t, units, probe_shifts):
    """The interior-velocity misfit at ``t`` and with the kinematics shifted by each of
    ``probe_shifts`` [s]: where the interior follows the body, the shifted misfits' minimum says
    whether kinematics and dumps are in step (:func:`fishbeam.fluid.ibamr.gather.time_offset`)."""
    misfit = interior_velocity_misfit(u_sampler, ki, t, units)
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
    return {"interior_velocity_misfit": misfit, "interior_velocity_misfit_shifted": shifted}


def control_volume_terms(
    dump, t, ki, morph, case: IBAMRCase, *, surface, samplers, fluid, counts, annulus_points_per_cell
) -> dict:
    """The moving control volume's per-dump terms per unit length at time ``t`` [s]
    (:mod:`fishbeam.fluid.ibamr.controlvolume`): the momentum flux through the moving surface, the
    annulus exchange at the segment edges, the momentum enclosed by the surface and the body's own.
    ``surface`` is the offset surface at ``t`` and its builder, ``samplers`` the pressure's and
    the velocity's, ``fluid`` what :func:`surface_traction` sampled."""
    units, rho = case.units, case.fluid_density
    surf, build = surface
    seg_len = np.diff(surf.segment_edges)
    dt = 1e-3 * float(np.min(np.diff(ki.t)))
    u_S, ring_velocity, centre_velocity = cv.surface_motion(
        lambda tt: build(tt, with_mesh=False), t, dt, surf.mesh.faces
    )
    u_f = fluid["velocity"]
    flux, flux_m = cv.momentum_flux(surf, u_f, u_S, rho)
    motion = (ring_velocity, centre_velocity)
    a_force, a_moment = _annulus(
        dump, surf, samplers, case, p0=fluid["p0"], motion=motion, points_per_cell=annulus_points_per_cell
    )
    vel, x_c = ki.velocity(t), ki.centreline(t)
    enclosed = _enclosed(surf, samplers[1], units, rho, _station_functions(ki.s, x_c, vel), counts)
    volume_morph = float(np.trapezoid(morph.area.values, ki.s))
    body_volume = case.control.body_volume
    scale = body_volume / volume_morph if body_volume else 1.0
    rho_A = (morph.density * morph.area).values
    rho_I = (morph.density * morph.second_moment).values
    P_b, L_b, T_b = cv.body_momentum(
        x_c, vel, ki.s, scale * rho_A, scale * rho_I, surf.normal, edges=surf.segment_edges
    )
    # the fluid at rest while the body moves: the dump before an impulsive start (IBAMR's
    # step 0); the momentum jumps just after it, so no time derivative may span it
    moving = float(np.linalg.norm(vel, axis=1).max()) > 1e-6 * ki.speed_scale
    at_rest = not np.any(u_f) and enclosed["at_rest"]
    P_in, L_in, T_in = enclosed["momentum"]
    return dict(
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
        enclosed_volume=enclosed["volume"],
        min_jacobian_ratio=cv.jacobian_ratio(enclosed["jacobian_ranges"]),
        body_volume_morphology=volume_morph,
        body_volume_used=body_volume or volume_morph,
        impulsive_start=int(at_rest and moving),
    )


def _annulus(dump, surf, samplers, case: IBAMRCase, *, p0, motion, points_per_cell):
    """What each segment's shell gets from its neighbours through the annular faces between skin
    and surface at the segment edges (closed segment balances): ``(force, moment)`` per segment."""
    units = case.units
    p_sampler, u_sampler = samplers
    finest_here = float(np.max(dump.dx[-1])) * units.length
    ann = cv.annulus_quadrature(surf, *cv.annulus_counts(surf, points_per_cell, finest_here))
    what = "the annular faces at the segment edges"
    x_a = ann["points"] / units.length
    p_a, _, _ = sample_named(p_sampler, x_a, False, what)
    u_a, gu_a, _ = sample_named(u_sampler, x_a, True, what)
    u_a = u_a * units.velocity
    area = np.linalg.norm(ann["area"], axis=1)
    unit_n = ann["area"] / np.where(area > 0, area, 1.0)[:, None]
    ta_p, ta_f = traction((p_a[:, 0] - p0) * units.pressure, gu_a * units.velocity_gradient, unit_n, case.viscosity)
    return cv.annulus_exchange(
        ann,
        (ta_p + ta_f) * area[:, None],
        u_a,
        cv.annulus_velocity(ann, *motion),
        rho=case.fluid_density,
        centres=surf.ring_centres[surf.edge_rings],
        normal=surf.normal,
        n_seg=surf.segment_edges.size - 1,
    )


def _enclosed(surf, u_sampler, units, rho, stations, counts):
    """The momentum enclosed by the offset surface per segment, block by block (one block of
    points and velocities in memory at a time): ``momentum`` (P, L, T), ``volume`` [m3], the
    quadrature's ``jacobian_ranges`` and whether the fluid there is ``at_rest``."""
    n_seg = surf.segment_edges.size - 1
    P_in, L_in, T_in = np.zeros((n_seg, 3)), np.zeros(n_seg), np.zeros(n_seg)
    ranges, volume, at_rest = [], 0.0, True
    for quad in cv.quadrature_blocks(surf, counts):
        what = f"the enclosed-volume quadrature ({quad['points'].shape[0]} points of a block)"
        bounds = tuple(b / units.length for b in quad["cell_bounds"])
        u_q, _, _ = sample_named(u_sampler, quad["points"] / units.length, False, what, bounds=bounds)
        at_rest = at_rest and not np.any(u_q)
        P, L, T = cv.enclosed_momentum(
            quad, u_q * units.velocity, rho=rho, stations=stations, normal=surf.normal, n_seg=n_seg
        )
        P_in += P
        L_in += L
        T_in += T
        volume += float(quad["weights"].sum())
        ranges.append(quad["jacobian_range"])
    return {"momentum": (P_in, L_in, T_in), "volume": volume, "jacobian_ranges": ranges, "at_rest": at_rest}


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
