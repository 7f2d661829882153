"""Internal forces taken directly from the flow: a second route to N, Q and M on immersed-boundary
output, independent of the fluid-force extraction and of the inverse beam fit.

On immersed-boundary output the body is fluid held to its motion by a force density ``f`` that
the structure applies; the Navier-Stokes equations give it back from the dumps,

    f = rho Du/Dt + grad p - mu lap u,

zero (up to the discretisation) wherever there is only fluid. The part of the body from the snout
to the section at ``s``, with the fluid the immersed boundary's kernel drags along (the region
within ``band`` of the skin, which holds every non-zero ``f``), gains momentum from the fluid
outside and from what the rest of the body transmits across the section; in the immersed-boundary
model that is the force density inside plus the fluid's stress across the section:

    F(s) = int_V(s) f dV + int_A(s) (sigma n - rho u ((u - u_A) . n)) dA,
    C(s) = the same moments about the centreline point c(s), about the plane normal z,

``V(s)`` the region (body and band) before the section, ``A(s)`` the body's own section (inside
the skin: the band's fluid is not part of the body, and what crosses the section there is the
exchange between the shells of the control volume), ``n`` its normal towards the tail and ``u_A``
its own velocity. ``F`` is the
force the rest of the body applies to the part [0, s], so in the conventions of
:mod:`fishbeam.mechanics.beam` (``F = (-N cos theta + Q sin theta, -N sin theta - Q cos theta)``, the couple
transmitted is ``-M``)

    N = -F . t,   Q = -F . (z x t),   M = -C.

What it assumes: the interior moves with the body (checked per dump by
:func:`fishbeam.fluid.ibamr.dumpterms.dump_terms`' interior-velocity misfit) and the finest level holds the
whole region. ``f`` is evaluated at the finest level's grid points in the region: ``grad p`` and
``grad u`` from the sampler's differences at the points themselves, ``lap u`` as the divergence of
``grad u`` differenced one grid spacing either side, ``Du/Dt`` as the rate of ``u`` at the point
that moves with the body (its body coordinates kept: arc length and position in the section)
across the neighbouring dumps (:func:`fishbeam.fluid.ibamr.controlvolume.three_point`), plus
``((u - u_b) . grad) u`` for the part of the fluid that does not move with it. Each grid point
stands for its cell's volume, attributed to a section by the part of the cell in front of it
(linear across the cell's extent along the section's normal).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.interpolate import make_interp_spline
from scipy.spatial import cKDTree

from fishbeam.body.kinematics import FrameInterpolator, KinematicsInterpolator
from fishbeam.body.morphology import on_grid
from fishbeam.fluid.ibamr import controlvolume as cv
from fishbeam.fluid.ibamr.quadrature import gauss_legendre
from fishbeam.fluid.ibamr.reader import VisItDump
from fishbeam.fluid.ibamr.sampler import Sampler
from fishbeam.fluid.ibamr.surface import section_frames
from fishbeam.fluid.ibamr.traction import traction
from fishbeam.io import InputError, attrs


class BodyGeometry:
    """The body's sections at one time: body coordinates (arc length, in-plane position) of world
    points and back, with the sections of :func:`fishbeam.fluid.ibamr.surface.section_frames`."""

    def __init__(self, ki: KinematicsInterpolator, fi: FrameInterpolator, t: float, n_stations=2001):
        self.t = t
        self.length = float(ki.s[-1])
        self.spline = make_interp_spline(ki.s, ki.centreline(t), k=3)
        self.normal = fi.normal(t)
        self.s = np.linspace(0.0, self.length, n_stations)
        self.c, self.tangent, self.lat, self.dorsal = section_frames(
            self.spline, self.normal, self.s, ki.section_axis(t)
        )
        plane = np.cross(self.lat, self.dorsal)
        self.plane = plane * np.where(np.sum(plane * self.tangent, axis=1) < 0, -1.0, 1.0)[:, None]  # towards the tail
        self._tree = cKDTree(self.c)

    def frames(self, s):
        """Centreline points, tangents, lateral and dorsal axes and section normals at ``s`` (n, 3) each."""
        s = np.clip(np.asarray(s, float), 0.0, self.length)
        return tuple(
            np.stack([np.interp(s, self.s, v[:, k]) for k in range(3)], axis=1)
            for v in (self.c, self.tangent, self.lat, self.dorsal, self.plane)
        )

    def locate(self, x):
        """Body coordinates of world points ``x`` (n, 3): arc length of the section plane they lie in
        (unclipped: < 0 before the snout, > length past the tail) and their lateral and dorsal
        coordinates in it [m]."""
        _, k = self._tree.query(x)
        rel = x - self.c[k]
        tangent = self.spline.derivative()(self.s[k])
        # one Newton step onto the section plane through x, from the nearest station
        s = self.s[k] + np.sum(rel * self.plane[k], axis=1) / np.sum(tangent * self.plane[k], axis=1)
        c, _, lat, dorsal, plane = self.frames(s)
        inside = (s >= 0) & (s <= self.length)
        c = np.where(inside[:, None], c, self.c[k])  # past the ends: about the end point
        rel = x - c
        return s, np.sum(rel * lat, axis=1), np.sum(rel * dorsal, axis=1)

    def place(self, s, a, b):
        """World points of body coordinates (inverse of :meth:`locate` inside the body's length)."""
        c, _, lat, dorsal, plane = self.frames(s)
        s = np.asarray(s, float)
        along = np.where(s < 0, s, np.where(s > self.length, s - self.length, 0.0))[:, None]
        return c + a[:, None] * lat + b[:, None] * dorsal + along * plane


def _region_nodes(dump: VisItDump, geometry: BodyGeometry, half_width, half_height, band, units):
    """World positions [m] (n, 3) of the finest level's grid points within ``band`` [m] of the skin,
    each once (node data: patches share their faces)."""
    L = dump.n_levels - 1
    var = dump.variable("U")
    extra = 0 if var.cell_centred else 1
    shift = 0.5 if var.cell_centred else 0.0
    dx = dump.dx[L]
    found = []
    for p in dump.patches_at(L):
        axes = [np.arange(lo, hi + 1 + extra) for lo, hi in zip(p.lower, p.upper)]
        idx = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, dump.dim)
        x = (dump.xlo + (idx + shift) * dx) * units.length
        s, a, b = geometry.locate(x)
        w = np.interp(s, geometry.s, half_width) + band
        h = np.interp(s, geometry.s, half_height) + band
        ends = np.maximum(-s, s - geometry.length).clip(0.0)  # distance beyond an end, along the axis
        keep = ((a / w) ** 2 + (b / h) ** 2 <= 1.0) & (ends <= band)
        found.append(idx[keep])
    idx = np.unique(np.concatenate(found), axis=0) if found else np.empty((0, dump.dim), int)
    if idx.shape[0] == 0:
        raise InputError(
            f"{dump.path}: no grid point of the finest level lies within {band:.3g} m of the body at t = "
            f"{geometry.t:.6g} s (the flow route needs the body on the finest level; wrong units or kinematics?)"
        )
    return (dump.xlo + (idx + shift) * dx) * units.length


def _section_rule(n_radial=8, n_angular=48):
    """Polar Gauss rule on the unit disc: (r, phi) points and weights (r dr dphi)."""
    gr, wr = gauss_legendre(n_radial)
    phi = np.arange(n_angular) * 2 * np.pi / n_angular
    r, ph = np.meshgrid(gr, phi, indexing="ij")
    w = (wr[:, None] * r) * (2 * np.pi / n_angular)
    return r.ravel(), ph.ravel(), w.ravel()


def flow_internal_forces(
    dump_paths,
    kin: xr.Dataset,
    frame: xr.Dataset,
    morph: xr.Dataset,
    *,
    case,
    stations,
    band_cells: float = 2.5,
    progress=None,
) -> xr.Dataset:
    """N, Q and M (time, s) at ``stations`` [m] from the immersed boundary's force density, at every
    dump but those whose fluid is at rest while the body moves (an impulsive start); see the module.

    ``case``: the trial's :class:`fishbeam.fluid.ibamr.extraction.IBAMRCase` (its fluid, CFD
    units, pressure reference and variable names; the surface and control volume are not used).

    ``band_cells``: how far outside the skin the region reaches [finest cells]: the immersed
    boundary's kernel spreads the body's force about two cells beyond its outermost points. On
    IBAMR's eel3d run the whole body's balance (F and C at the tail, which IBAMR's own constraint
    force puts at zero to 1e-14) closes best at 2.5 cells (see docs/method.md). The case's
    ``pressure_reference`` is subtracted as in the fluid-force stage, so that both routes carry
    the same pressure level. Also returned: the
    net force density over the whole region (``net_body_force``, the structure's total force on
    the fluid) and the region's size.
    """
    units, reference, pressure, velocity = case.units, case.pressure_reference, case.pressure, case.velocity
    ki, fi = KinematicsInterpolator(kin), FrameInterpolator(frame)
    morph = on_grid(morph, ki.s)
    stations = np.asarray(stations, float)
    dumps = [VisItDump.open(p) for p in dump_paths]
    try:
        times = np.array([ki.check(d.time * units.time, str(d.path)) for d in dumps])
        order = np.argsort(times)
        dumps, times = [dumps[i] for i in order], times[order]
        samplers = [(Sampler(d, pressure), Sampler(d, velocity)) for d in dumps]
        p0 = [reference.constant(d, pressure) for d in dumps]
        geoms = [BodyGeometry(ki, fi, t) for t in times]
        hw = [np.interp(g.s, ki.s, morph.width.values / 2) for g in geoms]
        hh = [np.interp(g.s, ki.s, morph.height.values / 2) for g in geoms]
        # the dump before an impulsive start holds the fluid at rest: no derivative may span it
        moving = float(np.linalg.norm(ki.velocity(times[0]), axis=1).max()) > 1e-6 * ki.speed_scale
        at_rest = [
            moving and k == 0 and not np.any(np.abs(s_u.sample(geoms[k].c[::50] / units.length)[0]) > 0)
            for k, (_, s_u) in enumerate(samplers)
        ]
        use = [k for k in range(len(dumps)) if not at_rest[k]]
        if len(use) < 3:
            raise InputError(
                f"the flow route differentiates the velocity across dumps: it needs 3 dumps (impulsive start "
                f"left out), got {len(use)}"
            )
        rho, mu = case.fluid_density, case.viscosity
        ctx = _Run(dumps, times, samplers, geoms, hw, hh, p0, use, units, rho, mu, stations, band_cells)
        rows = []
        for j, k in enumerate(use):
            rows.append(_one_dump(ctx, j))
            if progress:
                progress(f"flow route: dump {j + 1}/{len(use)} (t = {times[k]:.6g} s), {rows[-1]['nodes']} grid points")
    finally:
        for d in dumps:
            d.close()
    t = np.array([r["time"] for r in rows])
    ts = ("time", "s")
    return xr.Dataset(
        {
            "normal_force": (ts, np.stack([r["N"] for r in rows]), attrs("N", "normal force N from the flow")),
            "shear_force": (ts, np.stack([r["Q"] for r in rows]), attrs("N", "shear force Q from the flow")),
            "bending_moment": (ts, np.stack([r["M"] for r in rows]), attrs("N m", "bending moment M from the flow")),
            "transmitted_force": (
                ("time", "s", "component_world"),
                np.stack([r["F"] for r in rows]),
                attrs("N", "force on the part [0, s] from the rest of the body", frame="world"),
            ),
            "net_body_force": (
                ("time", "component_world"),
                np.stack([r["net"] for r in rows]),
                attrs("N", "force density integrated over the whole region (the structure's net force on the fluid)"),
            ),
            "region_points": (("time",), np.array([r["nodes"] for r in rows]), attrs("1", "finest grid points used")),
            "rate_scheme": (("time",), np.array([r["scheme"] for r in rows], dtype=object), {}),
        },
        coords={
            "time": ("time", t, attrs("s", "time")),
            "s": ("s", stations, attrs("m", "arc length of the sections")),
            "component_world": ["x", "y", "z"],
        },
        attrs={
            "route": (
                "immersed-boundary force density f = rho Du/Dt + grad p - mu lap u (fishbeam.fluid.ibamr.flowroute)"
            ),
            "band_cells": band_cells,
            "pressure_reference": reference.kind,
        },
    )


@dataclass
class _Run:
    """What every dump of one flow-route run shares (dumps in time order, their samplers and body
    geometries, the dumps used, units and constants)."""

    dumps: list
    times: np.ndarray
    samplers: list
    geoms: list
    hw: list
    hh: list
    p0: list
    use: list
    units: object
    rho: float
    mu: float
    stations: np.ndarray
    band_cells: float


def _one_dump(ctx: _Run, j):
    """N, Q, M and the rest of one row for the ``j``-th dump used."""
    use, k = ctx.use, ctx.use[j]
    dumps, times, samplers, geoms, hw, hh = ctx.dumps, ctx.times, ctx.samplers, ctx.geoms, ctx.hw, ctx.hh
    units, rho, mu, stations, band_cells = ctx.units, ctx.rho, ctx.mu, ctx.stations, ctx.band_cells
    dump, geom = dumps[k], geoms[k]
    finest = float(np.max(dump.dx[-1])) * units.length
    band = band_cells * finest
    x = _region_nodes(dump, geom, hw[k], hh[k], band, units)
    s_p, a_p, b_p = geom.locate(x)
    s_p_clip = np.clip(s_p, 0.0, geom.length)
    x_cfd = x / units.length
    sp, su = samplers[k]
    _, gp, _ = sp.sample(x_cfd, gradient=True)
    u, gu, lev = su.sample(x_cfd, gradient=True)
    if np.any(lev != dump.n_levels - 1):
        raise InputError(
            f"{dump.path}: {int(np.sum(lev != dump.n_levels - 1))} grid points of the body's region lie outside "
            "the finest level (the flow route needs the whole body on it)"
        )
    h = dump.dx[-1]
    lap = np.zeros_like(u)
    for a in range(dump.dim):  # lap u = div grad u, central over one grid spacing
        step = np.zeros(dump.dim)
        step[a] = h[a]
        _, g_plus, _ = su.sample(x_cfd + step, gradient=True)
        _, g_minus, _ = su.sample(x_cfd - step, gradient=True)
        lap += (g_plus[:, :, a] - g_minus[:, :, a]) / (2 * h[a])
    # the rate of u at the points that move with the body, across the neighbouring dumps
    i0, w = cv.three_point(times[use], j)
    du = np.zeros_like(u)
    xb = np.zeros_like(x)
    for c, kk in zip(w, use[i0 : i0 + 3]):
        xk = x if kk == k else geoms[kk].place(s_p, a_p, b_p)
        uk = u if kk == k else samplers[kk][1].sample(xk / units.length)[0]
        du += c * uk
        xb += c * xk
    scheme = "central3" if 0 < j < len(use) - 1 else ("forward3" if j == 0 else "backward3")
    u_si = u * units.velocity
    G = gu * units.velocity_gradient
    conv = np.einsum("nij,nj->ni", G, u_si - xb)  # ((u - u_b) . grad) u
    f = rho * (du * units.velocity + conv) + gp[:, 0, :] * units.pressure / units.length
    f -= mu * lap * units.velocity_gradient / units.length
    dV = float(np.prod(h)) * units.length**3
    fdV = f * dV
    # cumulative from the snout, and the stress across each section
    c_st, t_st, lat_st, dor_st, n_st = geom.frames(stations)
    z = geom.normal
    # each grid point stands for its cell: the part of the cell in front of the section counts (the
    # cell's extent along the section's normal, linear across it), not a step as points cross it
    _, _, _, _, n_p = geom.frames(s_p_clip)
    width = np.abs(n_p) @ (h * units.length)
    xf = np.cross(x, fdV)
    F, Mv = np.zeros((stations.size, 3)), np.zeros((stations.size, 3))
    for i, s_i in enumerate(stations):
        # (past the tail everything is in front of the last section: the whole body's balance)
        part = np.clip((s_i - s_p) / width + 0.5, 0.0, 1.0) if s_i < geom.length else np.ones_like(s_p)
        F[i], Mv[i] = part @ fdV, part @ xf
    # moments about c(s): sum (x - c) x f = sum x x f - c x sum f
    Mv -= np.cross(c_st, F)
    r, phi, wq = _section_rule()
    for i, s in enumerate(stations):
        # the body's own section: the band's fluid is not part of the body (its stress across the
        # section is the annular faces' exchange of the control volume)
        W = np.interp(s, geom.s, hw[k])
        H = np.interp(s, geom.s, hh[k])
        a_q, b_q = W * r * np.cos(phi), H * r * np.sin(phi)
        pts = c_st[i] + a_q[:, None] * lat_st[i] + b_q[:, None] * dor_st[i]
        pq, _, _ = sp.sample(pts / units.length)
        uq, gq, _ = su.sample(pts / units.length, gradient=True)
        normal = np.broadcast_to(n_st[i], pts.shape)
        tp, tf = traction((pq[:, 0] - ctx.p0[k]) * units.pressure, gq * units.velocity_gradient, normal, mu)
        # the section's own velocity, from the same body coordinates at the neighbouring dumps
        v_sec = np.zeros_like(pts)
        for c, kk in zip(w, use[i0 : i0 + 3]):
            v_sec += c * (pts if kk == k else geoms[kk].place(np.full(len(pts), s), a_q, b_q))
        uq = uq * units.velocity
        flux = rho * uq * np.sum((uq - v_sec) * normal, axis=1)[:, None]
        dA = wq * W * H
        stress = (tp + tf - flux) * dA[:, None]
        F[i] += stress.sum(0)
        Mv[i] += np.cross(pts - c_st[i], stress).sum(0)
    left = np.cross(z, t_st)
    N = -np.sum(F * t_st, axis=1)
    Q = -np.sum(F * left, axis=1)
    M = -(Mv @ z)
    return {
        "time": times[k],
        "N": N,
        "Q": Q,
        "M": M,
        "F": F,
        "net": fdV.sum(0),
        "nodes": len(x),
        "scheme": scheme,
    }
