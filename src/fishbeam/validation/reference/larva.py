"""The bundled larva-like trial: kinematics, morphology and IBAMR-format dumps with known forces.

Kinematics (method section 6): a travelling curvature wave ``kappa(s, t) = A(s) sin(2 pi (f t -
s / lambda))`` with an amplitude envelope growing towards the tail, on a body of 3.8 mm
swimming at 50 Hz; the head moves forward at a steady speed and yaws with the beat. The
centreline is integrated from the curvature (arc length preserved) and placed in a tilted
3-D plane, so that the head frame is exercised in 3-D.

Fluid: regularised Stokeslets along the instantaneous centreline with a line density (force
applied to the fluid per unit length) that opposes the lateral motion of the body, written as
IBAMR dumps. The fluid force on the body is then known: its net value is exactly minus the sum
of the Stokeslets, and its distribution is close to minus the line density, which is written
as a ``precomputed`` fluid-force file (the 'truth').
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from fishbeam.body.morphology import larva_morphology
from fishbeam.io import attrs
from fishbeam.validation.reference import flows
from fishbeam.validation.reference.dumps import uniform_hierarchy, write_dumps


def _rotation_about(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


@dataclass
class LarvaTrial:
    length: float = 3.8e-3  # m
    frequency: float = 50.0  # Hz
    wavelength: float = 0.9  # body lengths
    curvature_head: float = 1.0  # kappa l at the snout
    curvature_tail: float = 10.0  # kappa l at the tail
    speed: float = 10.0  # body lengths per second
    yaw: float = 0.08  # rad, head yaw amplitude
    plane_tilt: float = 0.3  # rad, tilt of the swimming plane about the world x axis
    n_s: int = 81
    samples_per_cycle: int = 200
    cycles: float = 1.2
    dumps_per_cycle: int = 24
    force_density: float = 4e-3  # N m-1, peak line density magnitude
    viscosity: float = 0.8301e-3  # Pa s
    fluid_density: float = 1000.0  # kg m-3
    density: float = 1000.0  # kg m-3, tissue
    max_width: float = 4.5e-4  # m
    max_height: float = 5.5e-4  # m
    cells_across: float = 10.0
    n_stokeslets: int = 120
    eps: float = 2e-5  # m
    cfd_length_unit: float = 1e-3  # the dumps are written in mm, ms, mg (as cgs-like CFD units)
    cfd_time_unit: float = 1e-3
    cfd_mass_unit: float = 1e-6

    @property
    def period(self):
        return 1.0 / self.frequency

    def times(self):
        n = int(round(self.cycles * self.samples_per_cycle)) + 1
        return np.arange(n) * self.period / self.samples_per_cycle

    def dump_times(self):
        t = self.times()
        n = int(np.floor((t[-1] - t[0]) / self.period * self.dumps_per_cycle))
        return t[0] + np.arange(n + 1) * self.period / self.dumps_per_cycle

    @property
    def plane(self):
        return _rotation_about([1, 0, 0], self.plane_tilt)

    def shape(self, t, s):
        """Planar centreline (n_s, 2) in the swimming plane at time t, snout at the head position."""
        u = s / self.length
        amp = (self.curvature_head + (self.curvature_tail - self.curvature_head) * u) / self.length
        kappa = amp * np.sin(2 * np.pi * (self.frequency * t - u / self.wavelength))
        theta = np.concatenate([[0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(s))])
        theta += self.yaw * np.sin(2 * np.pi * self.frequency * t) - theta.mean()
        # the body swims towards -x: snout ahead, the tail trailing behind in +x direction
        x = np.concatenate([[0], np.cumsum(0.5 * (np.cos(theta[1:]) + np.cos(theta[:-1])) * np.diff(s))])
        y = np.concatenate([[0], np.cumsum(0.5 * (np.sin(theta[1:]) + np.sin(theta[:-1])) * np.diff(s))])
        head = np.array([-self.speed * self.length * t, 0.0])
        return np.stack([x, y], -1) + head

    def centreline_world(self, t, s):
        c2 = self.shape(t, s)
        c3 = np.concatenate([c2, np.zeros((c2.shape[0], 1))], -1)
        return c3 @ self.plane.T

    def kinematics(self) -> xr.Dataset:
        s = np.linspace(0, self.length, self.n_s)
        t = self.times()
        c = np.stack([self.centreline_world(ti, s) for ti in t])
        return xr.Dataset(
            {"centreline": (("time", "s", "component"), c, attrs("m", "body neutral line", frame="world"))},
            coords={
                "time": ("time", t, attrs("s", "time")),
                "s": ("s", s, attrs("m", "arc length from the snout")),
                "component": ["x", "y", "z"],
            },
            attrs={"description": "fishbeam bundled larva trial: travelling curvature wave"},
        )

    def morphology(self) -> xr.Dataset:
        return larva_morphology(self.length, self.n_s, self.max_width, self.max_height, self.density)

    def line_density(self, t, s):
        """Force per unit length applied TO the fluid (N, 3) at arc lengths s, world frame:
        proportional to the local lateral velocity of the body (a resistive push on the water)."""
        dt = self.period * 1e-3
        v = (self.centreline_world(t + dt, s) - self.centreline_world(t - dt, s)) / (2 * dt)
        c = self.centreline_world(t, s)
        tang = np.gradient(c, s, axis=0)
        tang /= np.linalg.norm(tang, axis=1, keepdims=True)
        v_lat = v - np.sum(v * tang, 1, keepdims=True) * tang
        scale = self.force_density / (2 * np.pi * self.frequency * 0.1 * self.length)
        env = np.sin(np.pi * np.clip(s / self.length, 0, 1)) ** 2  # zero at snout and tail tip
        return scale * env[:, None] * v_lat

    def stokeslets(self, t):
        edges = np.linspace(0, self.length, self.n_stokeslets + 1)
        sm = 0.5 * (edges[1:] + edges[:-1])
        return self.centreline_world(t, sm), self.line_density(t, sm) * np.diff(edges)[:, None]

    def true_fluid_forces(self) -> xr.Dataset:
        """The 'truth': minus the line density, at the kinematics times (precomputed-file layout)."""
        s = np.linspace(0, self.length, self.n_s)
        t = self.times()
        f = -np.stack([self.line_density(ti, s) for ti in t])
        return xr.Dataset(
            {
                "force_world": (
                    ("time", "s", "component"),
                    f,
                    attrs("N m-1", "fluid force per unit length on the body", frame="world"),
                ),
                "moment": (("time", "s"), np.zeros(f.shape[:2]), attrs("N", "in-plane fluid moment per unit length")),
            },
            coords={
                "time": ("time", t, attrs("s", "time")),
                "s": ("s", s, attrs("m", "arc length")),
                "component": ["x", "y", "z"],
            },
        )

    def hierarchy(self):
        """A fixed 3-level hierarchy covering the whole swimming path (regridding is not needed)."""
        s = np.linspace(0, self.length, 101)
        pts = np.concatenate([self.centreline_world(ti, s) for ti in self.dump_times()])
        pad = 0.6 * max(self.max_width, self.max_height) + 3e-4
        lo, hi = pts.min(0) - pad, pts.max(0) + pad
        fine = self.max_width / self.cells_across
        ratio = 4
        dx0 = fine * ratio**2
        mid_lo, mid_hi = lo - 2 * dx0, hi + 2 * dx0
        centre = 0.5 * (mid_lo + mid_hi)
        half = (mid_hi - mid_lo) / 2 + 4 * dx0 * ratio
        n0 = np.ceil(2 * half / dx0).astype(int)
        xlo = centre - n0 * dx0 / 2
        return uniform_hierarchy(xlo, xlo + n0 * dx0, n0, [(mid_lo, mid_hi), (lo, hi)], ratio=ratio, split=2)

    def write_dumps(self, viz_dir, progress=None):
        """IBAMR-format VisIt dumps (in the trial's CFD units) at :meth:`dump_times`."""
        xlo, levels = self.hierarchy()
        L, T, Mu = self.cfd_length_unit, self.cfd_time_unit, self.cfd_mass_unit
        p_unit, v_unit = Mu / (L * T**2), L / T
        for lev in levels:
            lev.dx = lev.dx / L
        times = self.dump_times()

        def fields_for(i):
            pos, f = self.stokeslets(times[i])
            cache = {}

            def both(x):
                key = x.tobytes()
                if key not in cache:
                    cache.clear()
                    cache[key] = flows.regularized_stokeslets(x * L, pos, f, self.eps, self.viscosity)
                return cache[key]

            if progress:
                progress(f"bundled larva: writing dump {i + 1}/{times.size}")
            return {"P": (lambda x: both(x)[0][:, None] / p_unit, False), "U": (lambda x: both(x)[1] / v_unit, False)}

        iterations = np.arange(times.size) * 100
        return write_dumps(viz_dir, times / T, iterations, xlo / L, lambda i: levels, fields_for)
