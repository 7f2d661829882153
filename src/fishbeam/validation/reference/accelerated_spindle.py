"""A straight spindle carried by a uniformly accelerating flow: closed forms for the per-segment
fluid force (with the section-change term that moves force along the body) and for the internal
forces an immersed-boundary body transmits, the exact checks of the closed segment balances
(:mod:`fishbeam.fluid.ibamr.controlvolume`), the pressure reference and the flow route
(:mod:`fishbeam.fluid.ibamr.flowroute`)."""

from __future__ import annotations

import numpy as np
import xarray as xr
from scipy.integrate import quad

from fishbeam.body.morphology import make_morphology
from fishbeam.io import attrs
from fishbeam.validation.reference.dumps import uniform_hierarchy, write_dumps


class AcceleratedSpindle:
    """A straight spindle (elliptical sections, w != h) carried by a uniformly accelerating flow,
    ``u = U0 + a t`` everywhere (its interior moving with it, as an immersed boundary's does),
    ``p = p0 - rho a . x``, with ``a`` along the body as well as across it.

    The force of the fluid on the slice of body between s and s + ds is the lateral skin's
    traction only: by the divergence theorem over the slice, with ``P(s) = int p dA`` over the
    section (``p`` linear: ``p(c(s)) A(s)``),

        f(s) = rho A a + P'(s) e_x,   F_i = rho a V_i + (P(s_i+1) - P(s_i)) e_x

    per segment: the section-change term ``p A'`` carries force along the body from segment to
    segment, depending on the pressure's level; over the whole body it is zero."""

    rho, p0 = 1.0, 3.0
    a = np.array([0.8, -0.5, 0.0])
    U0 = np.array([0.1, 0.05, 0.0])
    length, cell = 1.0, 1.0 / 64

    def __init__(self):
        self.s = np.linspace(0.0, self.length, 201)
        shape = np.sqrt(np.clip(self.s * (self.length - self.s), 0, None)) * (1 + 0.6 * self.s)
        self.width, self.height = 0.22 * shape, 0.15 * shape

    def centre(self, t):
        return self.U0 * t + 0.5 * self.a * t**2

    def kinematics(self, times):
        s = self.s
        cl = np.stack([np.stack([s, 0 * s, 0 * s], -1) + self.centre(t) for t in times])
        return xr.Dataset(
            {"centreline": (("time", "s", "component"), cl, attrs("m", "centreline"))},
            coords={"time": ("time", times, {"units": "s"}), "s": ("s", s, {"units": "m"}), "component": list("xyz")},
        )

    def morphology(self) -> xr.Dataset:
        return make_morphology(self.s, self.width, self.height, self.rho)

    def segment_forces(self, edges, t, p_ref=0.0):
        """Exact force of the fluid on each segment [N] with pressure constant ``p_ref`` taken off."""

        def area(q):
            return np.pi / 4 * np.interp(q, self.s, self.width) * np.interp(q, self.s, self.height)

        def P(q):
            x = np.array([q, 0.0, 0.0]) + self.centre(t)
            return (self.p0 - p_ref - self.rho * self.a @ x) * area(q)

        V = np.array([quad(area, a, b, limit=200)[0] for a, b in zip(edges[:-1], edges[1:])])
        F = self.rho * V[:, None] * self.a[None]
        F[:, 0] += np.diff([P(q) for q in edges])
        return F

    def internal_forces(self, stations, t, p_ref=0.0):
        """Exact N, Q, M at ``stations``: the body is carried by the flow, so nothing but the
        pressure across each section is transmitted, ``F = -p(c) A e_x`` (N = p(c) A, Q = 0), with
        the couple of its variation across the section, ``C = rho (a . e_y) I_y (e_y x e_x)``
        (``I_y = pi (w/2)^3 (h/2) / 4``), so M = -C . e_z."""
        s = np.asarray(stations, float)
        w, h = np.interp(s, self.s, self.width) / 2, np.interp(s, self.s, self.height) / 2
        x = np.stack([s, 0 * s, 0 * s], 1) + self.centre(t)
        N = (self.p0 - p_ref - self.rho * x @ self.a) * np.pi * w * h
        C_z = self.rho * self.a[1] * np.pi * w**3 * h / 4 * (-1.0)  # e_y x e_x = -e_z
        return N, 0 * s, -C_z

    def write(self, folder, times, p_shift=0.0):
        """IBAMR-format dumps (double precision) at ``times``: two levels, the finest around the body."""
        xlo, levels = uniform_hierarchy(
            [-0.75, -0.5, -0.5], [1.75, 0.5, 0.5], [40, 16, 16], [([-0.12, -0.2, -0.15], [1.12, 0.2, 0.15])], ratio=4
        )

        def fields(i):
            t = times[i]
            U = self.U0 + self.a * t
            return {
                "P": (lambda x: (self.p0 + p_shift - self.rho * x @ self.a)[:, None], False),
                "U": (lambda x: np.broadcast_to(U, x.shape).copy(), False),
            }

        write_dumps(folder, times, np.arange(len(times)) * 10, xlo, lambda i: levels, fields, double=True)
