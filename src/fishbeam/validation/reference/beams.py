"""Beam reference solutions: the static elastica, Euler-Bernoulli modes, and the cantilever
validation case of the method (section 5.1, Fig. S2A)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_bvp
from scipy.optimize import brentq

from fishbeam.mechanics.forward import CLAMPED, BeamModel, Loads
from fishbeam.mechanics.forward.hermite import HermiteBeam, LoadTerm, SeparableLoads


# beta_k l of a clamped-free Euler-Bernoulli beam: roots of 1 + cos(x) cosh(x) = 0
def clamped_free_beta_l(k: int) -> float:
    """k-th root (k = 1, 2, ...) of ``1 + cos(x) cosh(x) = 0``."""

    def f(x):
        return 1.0 + np.cos(x) * np.cosh(x)

    guess = (k - 0.5) * np.pi
    return brentq(f, guess - 1.0, guess + 1.0, xtol=1e-14)


def clamped_free_frequency(k, length, YI, rho_A) -> float:
    """Angular frequency [rad s-1] of the k-th clamped-free bending mode."""
    bl = clamped_free_beta_l(k)
    return bl**2 * np.sqrt(YI / (rho_A * length**4))


def clamped_free_mode(k, s, length):
    """Mode shape w(s) of the k-th clamped-free mode, normalised to w(l) = 1."""
    b = clamped_free_beta_l(k) / length
    bl = b * length
    sig = (np.cosh(bl) + np.cos(bl)) / (np.sinh(bl) + np.sin(bl))

    def w(x):
        return np.cosh(b * x) - np.cos(b * x) - sig * (np.sinh(b * x) - np.sin(b * x))

    return w(np.asarray(s)) / w(length)


def elastica_cantilever(length, YI, tip_load, distributed_load, n=2001, tol=1e-10):
    """Static inextensible elastica of a clamped-free beam under downward dead loads.

    Solves ``YI theta'' = (P + q (l - s)) cos(theta)``, ``theta(0) = 0``, ``theta'(l) = 0``,
    ``x' = cos(theta)``, ``y' = sin(theta)`` with :func:`scipy.integrate.solve_bvp`.

    Parameters
    ----------
    length : float [m]; YI : float [N m2]
    tip_load, distributed_load : float
        Magnitudes of the downward tip force [N] and load per unit length [N m-1].

    Returns
    -------
    dict with ``s``, ``x``, ``y``, ``theta`` arrays, ``tip`` (x, y), ``tip_angle`` [rad] and
    ``root_moment`` [N m] (counter-clockwise moment the wall exerts, M = -YI theta'(0)).
    """
    P, q, L = float(tip_load), float(distributed_load), float(length)

    def rhs(s, y):
        th, k, x, yy = y
        return np.vstack([k, (P + q * (L - s)) * np.cos(th) / YI, np.cos(th), np.sin(th)])

    def bc(ya, yb):
        return np.array([ya[0], yb[1], ya[2], ya[3]])

    s = np.linspace(0.0, L, 201)
    y0 = np.zeros((4, s.size))
    y0[2] = s
    sol = solve_bvp(rhs, bc, s, y0, tol=tol, max_nodes=200000)
    if not sol.success:
        raise RuntimeError(f"elastica solve failed: {sol.message}")
    ss = np.linspace(0.0, L, n)
    th, k, x, y = sol.sol(ss)
    return {
        "s": ss,
        "x": x,
        "y": y,
        "theta": th,
        "tip": np.array([x[-1], y[-1]]),
        "tip_angle": float(th[-1]),
        "root_moment": float(-YI * k[0]),
    }


@dataclass
class Cantilever:
    """The steel ruler of Belendez et al. (method section 5.1)."""

    length: float = 0.300
    width: float = 30.4e-3
    thickness: float = 0.78e-3
    youngs_modulus: float = 200e9
    density: float = 7850.0
    tip_load: float = 3.92
    distributed_load: float = 1.85
    ramp_time: float = 5.0
    hold_time: float = 5.0

    @property
    def area(self):
        return self.width * self.thickness

    @property
    def second_moment(self):
        return self.width * self.thickness**3 / 12.0

    @property
    def YI(self):
        return self.youngs_modulus * self.second_moment

    def model(self, n: int) -> BeamModel:
        return BeamModel.from_sections(
            self.length, n, self.area, self.second_moment, self.density, self.youngs_modulus, start=CLAMPED
        )

    def hermite_model(self, n_elements: int, **kw) -> HermiteBeam:
        """The ruler in ``n_elements`` Hermite elements (:mod:`fishbeam.mechanics.forward.hermite`)."""
        rho, Y = self.density, self.youngs_modulus
        A, I = self.area, self.second_moment
        return HermiteBeam(self.length, n_elements, rho * A, rho * I, Y * A, Y * I, start=CLAMPED, **kw)

    def ramp(self, t):
        """Smooth load factor: 0 -> 1 over ``ramp_time`` (half cosine), then 1 (scalar or array)."""
        u = np.clip(np.asarray(t, float) / self.ramp_time, 0.0, 1.0)
        r = 0.5 * (1.0 - np.cos(np.pi * u))
        return float(r) if r.ndim == 0 else r

    def separable_loads(self) -> SeparableLoads:
        """The same loads as :meth:`loads` for the Hermite elements: the ramp times the
        distributed load and the tip force."""
        q = self.distributed_load
        return SeparableLoads(
            (
                LoadTerm(
                    self.ramp,
                    force=lambda s: np.stack([np.zeros_like(s), np.full_like(s, -q)], -1),
                    tip_force=(0.0, -self.tip_load),
                ),
            )
        )

    def loads(self, n: int):
        """Load function t -> Loads: gravity-like distributed load and tip force, both -y."""

        def at(t):
            r = self.ramp(t)
            ld = Loads.zeros(n)
            ld.f[:, 1] = -self.distributed_load * r
            ld.point_force[-1, 1] = -self.tip_load * r
            return ld

        return at

    @property
    def duration(self):
        return self.ramp_time + self.hold_time

    def elastica(self, **kw):
        return elastica_cantilever(self.length, self.YI, self.tip_load, self.distributed_load, **kw)
