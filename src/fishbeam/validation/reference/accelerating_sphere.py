"""A sphere translating with prescribed acceleration in potential flow, with an
immersed-boundary-like interior: the exact check of the moving control volume
(:mod:`fishbeam.fluid.ibamr.controlvolume`).

The field (centre ``X(t)``, velocity ``U(t) e_x``, body radius ``a``):

* outside ``a_e = a + shell``: the potential flow of a sphere of radius ``a_e``,
  ``phi = -U a_e^3 x' / (2 r^3)`` (``x' = x - X``), and the unsteady Bernoulli pressure
  ``p = rho (dU/dt a_e^3 x' / (2 r^3) + U u_x - |u|^2 / 2)`` (at rest far away, p = 0 there);
* for ``a < r < a_e`` (the shell that an immersed-boundary kernel drags along): the velocity
  blends smoothly from the body's ``U e_x`` (at r = a) to the potential flow (at r = a_e) with the
  radial weight ``w(r) = cos^2(pi/2 (r - a) / shell)``; for ``r < a`` it is ``U e_x``. The
  pressure is the Bernoulli expression continued inside (only the surface samples it).

The agent that moves the body acts on everything inside ``a_e``, so the force of the fluid on the
body (radius ``a``, density ``rho``) is its momentum rate minus the agent's force. The momentum
balance of a sphere of radius ``b >= a_e`` gives the agent's force: the enclosed momentum is
``rho V_eff U`` (the dipole field has zero mean over every sphere, so only the blended shell adds,
``V_eff = V_a + 4 pi int_a^a_e w r^2 dr``), the traction is the added-mass force
``-rho V_ae/2 dU/dt`` and no momentum crosses the sphere. Hence

    F_body = -rho (V_eff - V_a) dU/dt - rho V_ae / 2 dU/dt,

while the raw traction on any surface outside ``a_e`` is ``-rho V_ae / 2 dU/dt``: it misses by
``rho (V_eff - V_a) dU/dt``, the momentum rate of the fluid that moves with the body.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.integrate import quad

from fishbeam.body.morphology import make_morphology
from fishbeam.io import attrs
from fishbeam.validation.reference.dumps import uniform_hierarchy, write_dumps


@dataclass
class AcceleratingSphere:
    """Body, motion and grid of the check (consistent units, for example nondimensional)."""

    radius: float = 1.0
    cells_per_radius: float = 10.0  # finest cells per body radius
    shell_cells: float = 1.0  # thickness of the co-moving shell in finest cells
    U0: float = 0.05  # velocity at t = 0
    A: float = 1.0  # U(t) = U0 + A t + B t^2
    B: float = -2.0
    rho: float = 1.0
    mu: float = 1e-6
    n_s: int = 201

    @property
    def cell(self):
        return self.radius / self.cells_per_radius

    @property
    def outer(self):
        """a_e, the radius the flow sees."""
        return self.radius + self.shell_cells * self.cell

    def velocity(self, t):
        return self.U0 + self.A * t + self.B * t**2

    def acceleration(self, t):
        return self.A + 2 * self.B * t

    def centre(self, t):
        return np.array([self.U0 * t + self.A * t**2 / 2 + self.B * t**3 / 3, 0.0, 0.0])

    def weight(self, r):
        a, h = self.radius, self.outer - self.radius
        x = np.clip((r - a) / h, 0.0, 1.0) if h > 0 else (r > a).astype(float)
        return np.cos(0.5 * np.pi * x) ** 2

    def effective_volume(self):
        """V_eff: the volume whose momentum moves rigidly with the body."""
        shell, _ = quad(lambda r: self.weight(r) * r**2, self.radius, self.outer, epsabs=1e-14, epsrel=1e-13)
        return 4 / 3 * np.pi * self.radius**3 + 4 * np.pi * shell

    def exact_force(self, t):
        """The force of the fluid on the body (x component; y = z = 0)."""
        Va, Ve = 4 / 3 * np.pi * self.radius**3, 4 / 3 * np.pi * self.outer**3
        return -self.rho * ((self.effective_volume() - Va) + 0.5 * Ve) * self.acceleration(t)

    def exact_traction(self, t):
        """The traction on any closed surface outside a_e (x component): the added-mass force."""
        return -self.rho * 0.5 * (4 / 3 * np.pi * self.outer**3) * self.acceleration(t)

    def field(self, x, t):
        """Pressure (N,) and velocity (N, 3) at points (N, 3) at time t."""
        xr_ = np.asarray(x, float) - self.centre(t)
        r = np.linalg.norm(xr_, axis=1)
        U, dU, R = self.velocity(t), self.acceleration(t), self.outer
        rs = np.maximum(r, 0.3 * self.radius)  # the singular centre is deep inside the body
        ux = xr_[:, 0]
        pot = 0.5 * U * R**3 * (3 * ux[:, None] * xr_ / rs[:, None] ** 5 - np.eye(3)[0][None] / rs[:, None] ** 3)
        w = self.weight(r)[:, None]
        u = w * np.array([U, 0.0, 0.0])[None] + (1 - w) * pot
        pot_sq = np.sum(pot**2, axis=1)
        p = self.rho * (dU * R**3 * ux / (2 * rs**3) + U * pot[:, 0] - 0.5 * pot_sq)
        return p, u

    def stations(self):
        return np.linspace(0.0, 2 * self.radius, self.n_s)

    def kinematics(self, times) -> xr.Dataset:
        s = self.stations()
        cl = np.stack([np.stack([self.centre(t)[0] - self.radius + s, 0 * s, 0 * s], -1) for t in times])
        return xr.Dataset(
            {"centreline": (("time", "s", "component"), cl, attrs("m", "centreline"))},
            coords={
                "time": ("time", np.asarray(times, float), attrs("s", "time")),
                "s": ("s", s, attrs("m", "arc length")),
                "component": ["x", "y", "z"],
            },
        )

    def frame(self, times) -> xr.Dataset:
        R = np.broadcast_to(np.eye(3), (len(times), 3, 3)).copy()
        return xr.Dataset(
            {"head_orientation": (("time", "world", "axis"), R, attrs("1", "head axes"))},
            coords={"time": np.asarray(times, float), "world": ["x", "y", "z"], "axis": ["x", "y", "z"]},
        )

    def morphology(self) -> xr.Dataset:
        s = self.stations()
        d = 2 * np.sqrt(np.maximum(s * (2 * self.radius - s), 0.0))
        return make_morphology(s, d, d, self.rho)

    def write_dumps(self, viz_dir, times):
        """IBAMR-format dumps at ``times``: two levels, the finest around the whole path."""
        a, h = self.radius, self.cell
        x0, x1 = self.centre(min(times))[0], self.centre(max(times))[0]
        pad = a + 8 * h
        lo, hi = np.array([x0 - pad, -pad, -pad]), np.array([x1 + pad, pad, pad])
        ratio = 4
        dx0 = h * ratio
        centre = 0.5 * (lo + hi)
        half = 0.5 * (hi - lo) + 6 * dx0
        n0 = np.ceil(2 * half / dx0).astype(int)
        xlo = centre - n0 * dx0 / 2
        xlo_, levels = uniform_hierarchy(xlo, xlo + n0 * dx0, n0, [(lo, hi)], ratio=ratio, split=2)

        def fields_for(i):
            t = times[i]
            return {"P": (lambda x: self.field(x, t)[0][:, None], False), "U": (lambda x: self.field(x, t)[1], False)}

        return write_dumps(
            viz_dir, np.asarray(times, float), np.arange(len(times)) * 10, xlo_, lambda i: levels, fields_for
        )
