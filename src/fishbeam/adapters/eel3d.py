"""Kinematics and morphology of IBAMR's ConstraintIB eel3d example, from its own definitions.

IBAMR's eel (``examples/ConstraintIB/eel3d/IBEELKinematics3d.cpp`` and ``eelgenerator3d.cpp``)
is defined in closed form, and a run writes its rigid motion to text tables. This module
rebuilds the body's centreline and sections from them, so that a real IBAMR run can go through
fishbeam's stages (``fishbeam eel3d-inputs``). Everything is in the run's own (nondimensional)
units: length 1, rho = 1.

Body (length 1): half-width ``sqrt(2 W s - s^2)`` over the head (s <= 0.04, W = 0.04), then
``W (1 - s) / 0.96``; vertical semi-axis ``0.08 sqrt(1 - ((s - 0.51) / 0.51)^2)``; elliptical
sections filled with Lagrangian points on the finest grid spacing (sections at s = i dx, points at
y = j dy, z = k dz inside the ellipse, both sides).

Backbone: the angle ``alpha(s, t)`` of the example's closed form (a travelling wave with the cubic
amplitude envelope ``interp_coefs``, ``tau_tail``, period ``time_period``, switched on by
``tanh(pi t / T)``); the body-frame centreline is ``int_0^s (cos alpha, sin alpha) ds``.

Placement: ConstraintIB moves the shape so that the centre of mass of its Lagrangian points is at
the tracked centre of mass (``*_COM_coordinates_*``), rotated about it by the accumulated angle
``int (Omega_rigid - Omega_def) dt`` (``*_Rot_vel_*``: time, rigid angular velocity (3),
deformational angular velocity (3)). The file starts after the first step; the t = 0 term of the
sum is taken as minus the first row's deformational rate times the first step (the rigid rate is 0
at rest), an approximation of 6.5e-4 rad at most.

Sections are slices along the body-frame y axis (not perpendicular to the backbone), which
fishbeam's surface, built perpendicular to the centreline, approximates.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from fishbeam.adapters.eel3d_definition import (
    LENGTH,
    LENGTH_TILLHEAD,
    MAJOR_AXIS,
    MINOR_AXIS,
    WIDTH_HEAD,
    EelDefinition,
    half_height,
    half_width,
    lagrangian_sections,
)
from fishbeam.adapters.eel3d_files import read_table, read_vertex, structure_volume, table_names
from fishbeam.body.morphology import make_morphology
from fishbeam.fluid.ibamr.reader import VisItDump
from fishbeam.io import InputError, attrs

__all__ = [
    "LENGTH",
    "LENGTH_TILLHEAD",
    "MAJOR_AXIS",
    "MINOR_AXIS",
    "WIDTH_HEAD",
    "EelDefinition",
    "EelRun",
    "eel_inputs",
    "half_height",
    "half_width",
    "lagrangian_sections",
    "read_table",
    "read_vertex",
    "structure_volume",
    "table_names",
]


@dataclass
class EelRun:
    """One eel3d run: its definition, finest grid spacing and rigid-motion tables."""

    definition: EelDefinition
    dx: np.ndarray  # finest grid spacing (3,), where the Lagrangian points live
    com: np.ndarray  # (n, 4): t, x, y, z
    rot: np.ndarray  # (n, 7): t, Omega_rigid (3), Omega_def (3)
    trans: np.ndarray  # (n, 7): t, U_rigid (3), U_def (3)
    initial_com: np.ndarray  # (3,), the centre of the initial points (t = 0)

    @classmethod
    def from_files(cls, input_file, vertex_file, com_file, rot_file, trans_file, dx):
        definition = EelDefinition.from_input(input_file)
        vertex = read_vertex(vertex_file)
        rot, trans = read_table(rot_file, 7), read_table(trans_file, 7)
        if len(rot) != len(trans):  # IBAMR writes both at every time step
            raise InputError(
                f"{rot_file} has {len(rot)} rows (to t = {rot[-1, 0]:.6g}), {trans_file} has {len(trans)} "
                f"(to t = {trans[-1, 0]:.6g}); IBAMR writes both at every time step: is one of them cut short?"
            )
        bad = np.flatnonzero(~np.isclose(rot[:, 0], trans[:, 0], rtol=0, atol=1e-9))
        if bad.size:
            raise InputError(
                f"{rot_file} and {trans_file}: the times differ from row {bad[0] + 1} on "
                f"(t = {rot[bad[0], 0]:.6g} and {trans[bad[0], 0]:.6g}): tables of different runs?"
            )
        return cls(definition, np.asarray(dx, float), read_table(com_file, 4), rot, trans, vertex.mean(axis=0))

    @functools.cached_property
    def sections(self):
        """:func:`lagrangian_sections` on this run's grid (computed once: every time step uses it)."""
        return lagrangian_sections(self.dx)

    def times(self):
        """t = 0 and every time of the rotational-velocity table (one per step)."""
        return np.concatenate([[0.0], self.rot[:, 0]])

    def centres(self):
        """Centre of mass (nt, 3) at :meth:`times`: the initial points' centre moved by the
        trapezoidal integral of the rigid translational velocity table.

        The COM table itself has 6 significant digits (1e-5 in x here), too coarse to
        differentiate into a velocity; the integral agrees with it to that precision
        (:meth:`com_table_misfit`)."""
        t = self.times()
        if not np.allclose(self.trans[:, 0], self.rot[:, 0], rtol=0, atol=1e-9):
            raise InputError("the translational- and rotational-velocity tables have different times")
        vel = np.vstack([np.zeros(3), self.trans[:, 1:4]])
        steps = 0.5 * np.diff(t)[:, None] * (vel[1:] + vel[:-1])
        return self.initial_com + np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])

    def com_table_misfit(self):
        """Largest difference between :meth:`centres` and the COM table at its times."""
        t, c = self.times(), self.centres()
        idx = [int(np.argmin(np.abs(t - v))) for v in self.com[:, 0]]
        return float(np.abs(c[idx] - self.com[:, 1:]).max())

    def angles(self):
        """Accumulated rotation angle about z at :meth:`times` [rad]."""
        t = self.rot[:, 0]
        rate = self.rot[:, 3] - self.rot[:, 6]
        dt = np.diff(np.concatenate([[0.0], t]))
        first = -self.rot[0, 6] * dt[0]  # the t = 0 term (rigid rate 0 at rest)
        steps = np.concatenate([[first], rate[:-1] * dt[1:]])
        return self.definition.initial_angle + np.concatenate([[0.0], np.cumsum(steps)])

    def centreline(self, s, t, angle, com):
        """World centreline (ns, 3) at time t: the backbone with its Lagrangian points' centre of
        mass moved to ``com`` and rotated by ``angle`` about it."""
        sec_s, sec_pts = self.sections
        counts = np.array([len(p) for p in sec_pts], float)
        bb_sec = self.definition.backbone(sec_s, t)
        centre = (counts[:, None] * bb_sec).sum(0) / counts.sum()  # y offsets cancel in pairs
        bb = self.definition.backbone(s, t) - centre
        c, sn = np.cos(angle), np.sin(angle)
        xy = np.stack([c * bb[:, 0] - sn * bb[:, 1], sn * bb[:, 0] + c * bb[:, 1]], -1)
        return np.column_stack([xy + com[:2], np.full(s.size, com[2])])

    def lagrangian_points(self, t, angle, com):
        """Every Lagrangian point (N, 3) at time t, placed as IBAMR places them."""
        sec_s, sec_pts = self.sections
        bb = self.definition.backbone(sec_s, t)
        body = np.concatenate(
            [np.column_stack([np.full(len(p), bb[i, 0]), bb[i, 1] + p[:, 0], p[:, 1]]) for i, p in enumerate(sec_pts)]
        )
        body -= body.mean(axis=0)
        c, sn = np.cos(angle), np.sin(angle)
        x = c * body[:, 0] - sn * body[:, 1]
        y = sn * body[:, 0] + c * body[:, 1]
        return np.column_stack([x, y, body[:, 2]]) + com

    def stations(self):
        """Arc lengths of IBAMR's sections, 0, dx, 2 dx, ... up to the tail tip (where the section
        holds no points): fishbeam's s grid for this body, so that sums over IBAMR's points and
        fishbeam's integrals in s agree."""
        n = int(round(LENGTH / self.dx[0]))
        return np.arange(n + 1) * self.dx[0]

    def kinematics(self) -> xr.Dataset:
        """``kinematics.nc`` at t = 0 and every tabulated time (nondimensional units)."""
        s = self.stations()
        t = self.times()
        theta = self.angles()
        coms = self.centres()
        cl = np.stack([self.centreline(s, ti, th, c) for ti, th, c in zip(t, theta, coms)])
        axis = np.stack([-np.sin(theta), np.cos(theta), np.zeros_like(theta)], -1)
        return xr.Dataset(
            {
                "centreline": (
                    ("time", "s", "component"),
                    cl,
                    attrs("m", "body centreline (nondimensional length)", frame="world"),
                ),
                "section_axis": (
                    ("time", "component"),
                    axis,
                    attrs("1", "direction the sections are sliced along (IBAMR's body-frame y axis)", frame="world"),
                ),
            },
            coords={
                "time": ("time", t, attrs("s", "time (nondimensional)")),
                "s": ("s", s, attrs("m", "arc length from the snout (nondimensional)")),
                "component": ["x", "y", "z"],
            },
            attrs={
                "unit_system": "nondimensional (IBAMR eel3d: length 1, rho 1)",
                "source": "IBAMR ConstraintIB eel3d: closed-form backbone placed by the run's rigid-motion tables",
                "rotation_angle_t0_term": float(-self.rot[0, 6] * self.rot[0, 0]),
            },
        )

    def morphology(self, structure_volume=None, density=1.0) -> xr.Dataset:
        """``morphology.nc`` of the eel: nominal elliptical sections (full width and height) for
        the surface, and the section area and second moment of IBAMR's own Lagrangian points
        (``count x volume element / dx``, ``sum y^2 x volume element / dx``), so that the body's
        mass distribution is the one IBAMR moves. ``structure_volume`` is IBAMR's "VOLUME OF THE
        STRUCTURE" (its volume element is that over the number of points); default: the number of
        points times the finest cell's volume."""
        s = self.stations()
        sec_s, sec_pts = self.sections
        n_points = sum(len(p) for p in sec_pts)
        volume = structure_volume if structure_volume else n_points * float(np.prod(self.dx))
        element = volume / n_points
        area = np.zeros(s.size)
        second = np.zeros(s.size)
        idx = np.rint(sec_s / self.dx[0]).astype(int)
        for i, p in zip(idx, sec_pts):
            area[i] = len(p) * element / self.dx[0]
            second[i] = np.sum(p[:, 0] ** 2) * element / self.dx[0]
        ds = make_morphology(s, 2 * half_width(s), 2 * half_height(s), density)
        ds["area"] = ("s", area, attrs("m2", "section area of IBAMR's Lagrangian points (count x element / dx)"))
        ds["second_moment"] = ("s", second, attrs("m4", "second moment of IBAMR's points about the dorso-ventral axis"))
        ds.attrs.update(
            {
                "unit_system": "nondimensional (IBAMR eel3d: length 1, rho 1)",
                "source": "IBAMR ConstraintIB eel3d section shape and Lagrangian point layout",
                "structure_volume": volume,
                "lagrangian_points": n_points,
            }
        )
        return ds


def eel_inputs(input_file, vertex_file, com_file, rot_file, trans_file, dump, *, console_log=None):
    """``(kinematics, morphology, info)`` of an eel3d run from its files.

    ``dump`` is any of the run's VisIt dump folders (or its ``summary.samrai``): its finest grid
    spacing is where IBAMR placed the Lagrangian points. ``console_log`` gives IBAMR's structure
    volume (else points x finest cell volume).
    """
    with VisItDump.open(Path(dump).parent if Path(dump).name == "summary.samrai" else dump) as d:
        dx = d.dx[-1]
    run = EelRun.from_files(input_file, vertex_file, com_file, rot_file, trans_file, dx)
    volume = structure_volume(console_log) if console_log else None
    vertex = read_vertex(vertex_file)
    initial = run.lagrangian_points(0.0, run.definition.initial_angle, run.initial_com)
    if initial.shape != vertex.shape:
        raise InputError(
            f"{vertex_file}: holds {len(vertex)} points; the eel definition on grid {dx.tolist()} "
            f"gives {len(initial)} (wrong dump or a changed generator?)"
        )
    info = {
        "finest_spacing": dx.tolist(),
        "structure_volume": volume,
        "com_table_misfit": run.com_table_misfit(),
        "vertex_misfit": float(np.abs(initial - vertex).max()),
        **run.definition.__dict__,
    }
    return run.kinematics(), run.morphology(volume), info
