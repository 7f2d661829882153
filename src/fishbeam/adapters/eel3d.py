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
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from fishbeam.body.morphology import make_morphology
from fishbeam.fluid.ibamr.reader import VisItDump
from fishbeam.io import InputError, attrs

LENGTH = 1.0
WIDTH_HEAD = 0.04
LENGTH_TILLHEAD = 0.04
MAJOR_AXIS = 0.51
MINOR_AXIS = 0.08


@dataclass(frozen=True)
class EelDefinition:
    """The curvature wave of the example's input file (``ConstraintIBKinematics`` block)."""

    interp_coefs: tuple = (1.29, -22.57, 78.39, -52.83)
    tau_tail: float = 1.52
    time_period: float = 1.0
    initial_angle: float = 0.0

    @classmethod
    def from_input(cls, path) -> "EelDefinition":
        """Read ``interp_coefs``, ``tau_tail``, ``time_period`` and ``initial_angle_horizontal``
        from an IBAMR input file (the first occurrence of each)."""
        if not Path(path).is_file():
            raise InputError(f"{path}: the run's input file does not exist (eel3d-inputs --input names it)")
        text = Path(path).read_text()
        text = re.sub(r"//[^\n]*", "", text)

        def value(key, default=None):
            m = re.search(rf"\b{key}\s*=\s*([^\n]+)", text)
            if not m:
                if default is None:
                    raise InputError(f"{path}: key '{key}' not found (not an eel3d input file?)")
                return default
            return [float(v) for v in m.group(1).split(",")]

        coefs = value("interp_coefs")
        if len(coefs) != 4:
            raise InputError(f"{path}: 'interp_coefs' needs 4 values, has {len(coefs)}")
        return cls(
            tuple(coefs), value("tau_tail")[0], value("time_period")[0], value("initial_angle_horizontal", [0.0])[0]
        )

    def alpha(self, s, t):
        """Backbone angle alpha(s, t) [rad] (the example's closed form)."""
        a0, a1, a2, a3 = self.interp_coefs
        tau, T = self.tau_tail, self.time_period
        s = np.asarray(s, float)
        pt = np.pi * tau
        ph = 2 * np.pi * (t - s * T * tau) / T
        w = 2 * np.pi * t / T
        poly = a0 + s * (a1 + s * (a2 + a3 * s))
        bracket = (
            2 * pt * (a2 - 2 * a0 * pt**2) * np.cos(w)
            + 2 * pt * (-a2 - 3 * a3 * s + 2 * np.pi**2 * poly * tau**2) * np.cos(ph)
            + (3 * a3 - 2 * a1 * pt**2) * np.sin(w)
            + (-3 * a3 + 2 * np.pi**2 * (a1 + 2 * a2 * s + 3 * a3 * s**2) * tau**2) * np.sin(ph)
        )
        return np.tanh(np.pi * t / T) * bracket / (8 * pt**4)

    def backbone(self, s, t, order=8):
        """Body-frame centreline (ns, 2) at arc lengths ``s`` (increasing from 0), time ``t``.

        ``int_0^s (cos alpha, sin alpha) ds`` by Gauss-Legendre quadrature of ``order`` points
        between consecutive stations (alpha is a polynomial times sines: converged to round-off).
        """
        s = np.asarray(s, float)
        x, w = np.polynomial.legendre.leggauss(order)
        a, b = np.concatenate([[0.0], s[:-1]]), s
        nodes = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * x[None]
        al = self.alpha(nodes, t)
        dx = 0.5 * (b - a) * (np.cos(al) @ w)
        dy = 0.5 * (b - a) * (np.sin(al) @ w)
        return np.stack([np.cumsum(dx), np.cumsum(dy)], -1)


def half_width(s):
    """Lateral semi-axis of the section at s [length units]."""
    s = np.asarray(s, float)
    head = np.sqrt(np.maximum(2 * WIDTH_HEAD * s - s**2, 0.0))
    tail = WIDTH_HEAD * (LENGTH - s) / (LENGTH - LENGTH_TILLHEAD)
    return np.maximum(np.where(s <= LENGTH_TILLHEAD, head, tail), 0.0)


def half_height(s):
    """Vertical semi-axis of the section at s [length units]."""
    s = np.asarray(s, float)
    return MINOR_AXIS * np.sqrt(np.maximum(1 - ((s - MAJOR_AXIS) / MAJOR_AXIS) ** 2, 0.0))


def lagrangian_sections(dx):
    """The example's Lagrangian point layout on grid spacing ``dx`` (3,).

    Returns ``(s, points)``: the arc length of every section that holds points (n,) and, per
    section, its points' body-frame (y, z) offsets (list of (m_i, 2) arrays), in IBAMR's order
    (middle line first, then right and left pairs).
    """
    dx = np.asarray(dx, float)
    head_ns = int(np.ceil(LENGTH_TILLHEAD / dx[0]))
    tail_ns = int(np.ceil((LENGTH - LENGTH_TILLHEAD) / dx[0]))
    s_out, pts = [], []
    for i in range(head_ns + tail_ns + 1):
        s = i * dx[0]
        width = (
            float(np.sqrt(2 * WIDTH_HEAD * s - s * s))
            if i <= head_ns
            else WIDTH_HEAD * (LENGTH - s) / (LENGTH - LENGTH_TILLHEAD)
        )
        height = MINOR_AXIS * np.sqrt(1 - ((s - MAJOR_AXIS) / MAJOR_AXIS) ** 2)
        n_sec, n_h = int(np.ceil(width / dx[1])), int(np.ceil(height / dx[2]))
        if n_sec == 0 or n_h == 0:  # IBAMR skips sections with no points (nonzero negative counts hold none either)
            continue
        k = np.arange(-n_h, n_h + 1)
        rows = [np.stack([np.zeros(k.size), k * dx[2]], -1)]
        for j in range(1, max(n_sec, 0) + 1):
            y = j * dx[1]
            z = k * dx[2]
            inside = (y / width) ** 2 + (z / height) ** 2 <= 1
            for zz in z[inside]:
                rows.append(np.array([[y, zz], [-y, zz]]))
        s_out.append(s)
        pts.append(np.concatenate(rows))
    return np.array(s_out), pts


def read_table(path, columns):
    """A whitespace-separated numeric table with ``columns`` columns (IBAMR's text outputs)."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: file does not exist")
    try:
        data = np.loadtxt(path, ndmin=2)
    except ValueError as exc:
        raise InputError(f"{path}: not a numeric table ({exc})") from None
    if data.size == 0:
        raise InputError(f"{path}: the table is empty")
    if data.shape[1] != columns:
        raise InputError(f"{path}: expected {columns} columns, found {data.shape[1]}")
    return data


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


def structure_volume(console_log):
    """IBAMR's "VOLUME OF THE STRUCTURE" from a run's console log; a missing log, or one
    without that line, is an error naming the file (the morphology's density scale needs it)."""
    path = Path(console_log)
    if not path.is_file():
        raise InputError(f"{path}: the run's console log does not exist (it gives the structure volume)")
    m = re.search(r"VOLUME OF THE STRUCTURE\s*=\s*([0-9.eE+-]+)", path.read_text(errors="replace"))
    if not m:
        raise InputError(
            f"{path}: no 'VOLUME OF THE STRUCTURE = ...' line (IBAMR's ConstraintIB prints it at start-up; "
            "is this the run's console output, complete?)"
        )
    return float(m.group(1))


def read_vertex(path):
    """An IBAMR ``.vertex`` file: point count, then one ``x y z`` line per point."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: file does not exist")
    lines = path.read_text().split("\n")
    try:
        n = int(lines[0].split()[0])
        pts = np.array([[float(v) for v in ln.split()[:3]] for ln in lines[1 : n + 1]])
    except (ValueError, IndexError) as exc:
        raise InputError(f"{path}: not an IBAMR vertex file ({exc})") from None
    if pts.shape != (n, 3):
        raise InputError(f"{path}: announces {n} points, holds {len(pts)}")
    return pts


def table_names(run_dir, structure=0):
    """The standard file names of an eel3d run folder."""
    run_dir = Path(run_dir)
    base = run_dir / "Eel3d"
    return {
        "com": base / f"Eel3d_COM_coordinates_struct_no_{structure}",
        "rot": base / f"Eel3d_Rot_vel_struct_no_{structure}",
        "trans": base / f"Eel3d_Trans_vel_struct_no_{structure}",
        "force": base / f"Eel3d_Drag_force_struct_no_{structure}",
        "power": base / f"Eel3d_Power_spent_struct_no_{structure}",
    }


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
