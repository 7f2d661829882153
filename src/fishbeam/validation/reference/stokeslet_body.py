"""A fish-shaped body holding regularised Stokeslets along its curved centreline: a flow field
whose net fluid force on the closed body surface is known exactly (minus the sum of the
Stokeslet strengths), written as IBAMR-format dumps on a multi-level hierarchy."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from fishbeam.body.morphology import larva_morphology
from fishbeam.io import attrs
from fishbeam.validation.reference import flows
from fishbeam.validation.reference.dumps import uniform_hierarchy, write_visit_dump


@dataclass
class StokesletBody:
    """Body, Stokeslet line and grid of the exact fluid-force check (SI units).

    ``line_density(s)`` (force per unit length applied to the fluid) is a Gaussian of width
    ``sigma`` centred at ``centre * l``, with lateral and axial amplitudes.
    """

    length: float = 3.8e-3
    max_width: float = 4.5e-4
    max_height: float = 5.5e-4
    curvature_amplitude: float = 0.3  # lateral amplitude of the centreline, fraction of l
    viscosity: float = 0.8301e-3  # Pa s (method section 6)
    lateral_density: float = 1e-3  # N m-1 peak, applied to the fluid
    axial_density: float = 3e-4
    centre: float = 0.4
    sigma: float = 0.12  # fraction of l (a peak about 1 mm wide)
    n_stokeslets: int = 160
    eps: float = 2e-5  # m, blob size
    cells_across: float = 10.0  # finest cells across the maximum width
    margin: float = 3e-4  # m, fine-level margin around the body
    domain_lengths: float = 1.5  # domain size in body lengths (at least)
    patches_per_level: int = 2  # patches each level is split into along x
    wake_lengths: float = 0.0  # fine levels also cover a wake this many body lengths behind the tail
    interior: str = "flow"  # "flow": the analytic field inside the body too; "skin": inside the
    # skin, the value at the skin point on the same section ray (continuous, gradient kinked at the
    # skin), like the non-physical interior of an immersed-boundary solution

    def morphology(self, n=101) -> xr.Dataset:
        return larva_morphology(self.length, n, self.max_width, self.max_height)

    def centreline(self, s, phase=0.0):
        """Planar curved centreline (z = 0), arc length approximately s."""
        u = s / self.length
        y = self.curvature_amplitude * self.length * 0.25 * u**2 * np.sin(2 * np.pi * (u - phase))
        x = s.copy()
        # re-parametrise by arc length so that s is the arc length of the curve
        d = np.hypot(np.diff(x), np.diff(y))
        arc = np.concatenate([[0], np.cumsum(d)])
        return np.stack(
            [
                np.interp(s, arc * s[-1] / arc[-1], x * s[-1] / arc[-1]),
                np.interp(s, arc * s[-1] / arc[-1], y * s[-1] / arc[-1]),
                0 * s,
            ],
            -1,
        )

    def line_density(self, s):
        g = np.exp(-0.5 * ((s / self.length - self.centre) / self.sigma) ** 2)
        return np.stack([self.axial_density * g, self.lateral_density * g, 0 * g], -1)

    def stokeslets(self, phase=0.0):
        """Stokeslet positions (K, 3) and strengths (K, 3): midpoint rule of the line density."""
        edges = np.linspace(0, self.length, self.n_stokeslets + 1)
        sm = 0.5 * (edges[1:] + edges[:-1])
        s_fine = np.linspace(0, self.length, 2001)
        c = self.centreline(s_fine, phase)
        pos = np.stack([np.interp(sm, s_fine, c[:, k]) for k in range(3)], -1)
        return pos, self.line_density(sm) * np.diff(edges)[:, None]

    def kinematics(self, times, phase_speed=0.0, n=101) -> xr.Dataset:
        s = np.linspace(0, self.length, n)
        c = np.stack([self.centreline(s, phase_speed * t) for t in times])
        return xr.Dataset(
            {"centreline": (("time", "s", "component"), c, attrs("m", "centreline", frame="world"))},
            coords={
                "time": ("time", np.asarray(times, float), attrs("s", "time")),
                "s": ("s", s, attrs("m", "arc length")),
                "component": ["x", "y", "z"],
            },
        )

    def hierarchy(self, phase=0.0):
        s = np.linspace(0, self.length, 201)
        c = self.centreline(s, phase)
        lo = c.min(0) - [0, 0, self.max_height / 2] - self.margin
        hi = c.max(0) + [0, 0, self.max_height / 2] + self.margin
        lo[1] -= self.max_width / 2
        hi[1] += self.max_width / 2
        fine = self.max_width / self.cells_across
        ratio = 4
        # domain: a few body lengths; level 0 coarse enough that two refinements reach `fine`
        dx0 = fine * ratio**2
        hi[0] += self.wake_lengths * self.length  # refined wake, as IBAMR's vorticity tagging makes
        mid_lo, mid_hi = lo - 2 * dx0, hi + 2 * dx0
        mid_hi[0] += self.wake_lengths * self.length
        centre = 0.5 * (mid_lo + mid_hi)
        half = np.maximum((mid_hi - mid_lo) / 2 + 4 * dx0 * ratio, self.domain_lengths * self.length / 2)
        n0 = np.ceil(2 * half / dx0).astype(int)
        xlo = centre - n0 * dx0 / 2
        return uniform_hierarchy(
            xlo, xlo + n0 * dx0, n0, [(mid_lo, mid_hi), (lo, hi)], ratio=ratio, split=self.patches_per_level
        )

    def write_dump(self, folder, time=0.0, iteration=0, phase=0.0, units_length=1.0, units_time=1.0, *, units_mass=1.0):
        """One dump in CFD units (SI sizes ``units_*`` of one CFD unit)."""
        pos, f = self.stokeslets(phase)
        xlo, levels = self.hierarchy(phase)
        p_unit = units_mass / (units_length * units_time**2)
        v_unit = units_length / units_time

        def field(x_cfd):
            x = x_cfd * units_length
            if self.interior == "skin":
                inside, skin_point = self.inside(x, phase)
                x = x.copy()
                x[inside] = skin_point[inside]
            elif self.interior != "flow":
                raise ValueError(f"interior must be 'flow' or 'skin', not {self.interior!r}")
            return flows.regularized_stokeslets(x, pos, f, self.eps, self.viscosity)

        cache = {}

        def P(x):
            key = x.tobytes()
            if key not in cache:
                cache.clear()
                cache[key] = field(x)
            return cache[key][0][:, None] / p_unit

        def U(x):
            key = x.tobytes()
            if key not in cache:
                cache.clear()
                cache[key] = field(x)
            return cache[key][1] / v_unit

        for lev in levels:
            lev.dx = lev.dx / units_length
        return write_visit_dump(
            folder, time / units_time, iteration, xlo / units_length, levels, {"P": (P, False), "U": (U, False)}
        )

    def inside(self, x, phase=0.0):
        """Which points (N, 3) lie inside the skin (elliptical sections about the centreline), and
        for each the skin point on the ray from the centreline through it, in its section."""
        from scipy.spatial import cKDTree

        s = np.linspace(0, self.length, 2001)
        c = self.centreline(s, phase)
        t = np.gradient(c, s, axis=0)
        t /= np.linalg.norm(t, axis=1, keepdims=True)
        lat = np.cross([0.0, 0.0, 1.0], t)
        m = self.morphology(401)
        w = np.interp(s, m.s.values, m.width.values) / 2
        h = np.interp(s, m.s.values, m.height.values) / 2
        _, j = cKDTree(c).query(x)
        r = x - c[j]
        inside_s = (j > 0) & (j < s.size - 1)
        a, b = np.sum(r * lat[j], 1), r[:, 2]
        q = (a / w[j]) ** 2 + (b / h[j]) ** 2
        inside = inside_s & (q < 1.0)
        scale = 1.0 / np.sqrt(np.maximum(q, 1e-300))
        skin = c[j] + (a * scale)[:, None] * lat[j] + (b * scale)[:, None] * np.array([0.0, 0.0, 1.0])
        return inside, skin

    def net_force(self, phase=0.0):
        """Exact net fluid force on the body: minus the sum of the Stokeslet strengths [N]."""
        return -self.stokeslets(phase)[1].sum(0)
