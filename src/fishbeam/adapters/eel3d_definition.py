"""IBAMR's eel3d example as its source defines it (``IBEELKinematics3d.cpp``,
``eelgenerator3d.cpp``): the body's size and sections, the Lagrangian points' layout on the grid,
and the backbone's curvature wave read from the run's input file. :mod:`fishbeam.adapters.eel3d`
places it as the run moved it."""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fishbeam.io import InputError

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
        x, w = _gauss_legendre(order)
        a, b = np.concatenate([[0.0], s[:-1]]), s
        nodes = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * x[None]
        al = self.alpha(nodes, t)
        dx = 0.5 * (b - a) * (np.cos(al) @ w)
        dy = 0.5 * (b - a) * (np.sin(al) @ w)
        return np.stack([np.cumsum(dx), np.cumsum(dy)], -1)


@functools.lru_cache(maxsize=None)
def _gauss_legendre(order):
    """Gauss-Legendre nodes and weights on [-1, 1] (read-only; computed once per order: the
    backbone is evaluated at every time the fluid stage asks for)."""
    x, w = np.polynomial.legendre.leggauss(order)
    x.flags.writeable = w.flags.writeable = False
    return x, w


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
