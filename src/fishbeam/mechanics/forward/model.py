"""The discrete beam: nodes, section properties, boundary conditions, loads and state."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from fishbeam.mechanics import beam


class EndCondition:
    """The boundary condition at s = 0 (the tail end s = l is free in every model here).

    Each condition supplies what differs between a free and a held end: the curvature at the
    end node, the moment relation there, whether the node's force balance is replaced, and how
    segment fields extend to the end node.
    """

    name = ""

    def end_curvature(self, theta0, ds):
        """dtheta/ds at the end node from the first segment angle."""
        raise NotImplementedError

    def end_moment(self, constitutive0):
        """Bending moment at the end node, given the constitutive (S21) value there."""
        raise NotImplementedError

    def moment_residual(self, M0, constitutive0):
        """Residual of the moment relation at the end node."""
        return M0 - self.end_moment(constitutive0)

    def clamp_rows(self, xi0, eta0, ds):
        """Residuals that replace the end node's force balance, or None to keep it."""
        return None

    def node_values(self):
        """(theta, normal force, shear force) at the end node, None where extrapolated."""
        raise NotImplementedError

    def held_dofs(self):
        """Which of node 0's unknowns in Hermite elements (:mod:`.hermite`: 0 x, 1 y, 2 x', 3 y')
        the condition holds at their reference values (straight along +x)."""
        raise NotImplementedError


class Free(EndCondition):
    """A free end: N = Q = M = 0."""

    name = "free"

    def end_curvature(self, theta0, ds):
        return 0.0

    def end_moment(self, constitutive0):
        return 0.0

    def node_values(self):
        return None, 0.0, 0.0

    def held_dofs(self):
        return ()


class Clamped(EndCondition):
    """A clamped end: xi = eta = theta = 0, the clamp angle imposed by a mirrored ghost segment
    so that theta(0) = 0 holds at the wall itself."""

    name = "clamped"

    def end_curvature(self, theta0, ds):
        return 2.0 * theta0 / ds

    def end_moment(self, constitutive0):
        return constitutive0

    def clamp_rows(self, xi0, eta0, ds):
        return xi0 / ds, eta0 / ds

    def node_values(self):
        return 0.0, None, None

    def held_dofs(self):
        return (0, 1, 3)  # position, and theta = 0 (y' = 0); x' (the stretch) stays free


FREE, CLAMPED = Free(), Clamped()


@dataclass(frozen=True)
class BeamModel:
    """Discrete beam: nodes, section properties and the boundary condition at s = 0.

    Attributes
    ----------
    s : (n,) node arc lengths [m], uniform spacing, s[0] = 0
    rho_A, rho_I : (n,) mass [kg m-1] and rotary inertia [kg m] per unit length
    YA, YI : (n,) axial [N] and bending [N m2] stiffness
    start : EndCondition at s = 0 (FREE or CLAMPED); s = l is free
    """

    s: np.ndarray
    rho_A: np.ndarray
    rho_I: np.ndarray
    YA: np.ndarray
    YI: np.ndarray
    start: EndCondition = field(default=FREE)

    @property
    def clamped(self) -> bool:
        return isinstance(self.start, Clamped)

    @property
    def boundary_conditions(self) -> str:
        return f"{self.start.name}-free"

    @property
    def n(self) -> int:
        return self.s.size

    @property
    def ds(self) -> float:
        return float(self.s[1] - self.s[0])

    @property
    def node_length(self) -> np.ndarray:
        """Length of each node's control volume [m] (half a segment at the ends)."""
        w = np.full(self.n, self.ds)
        w[0] = w[-1] = 0.5 * self.ds
        return w

    @staticmethod
    def midpoint(a):
        a = np.asarray(a)
        return 0.5 * (a[1:] + a[:-1])

    @classmethod
    def from_sections(cls, length, n, area, second_moment, density, youngs_modulus, *, start: EndCondition = FREE):
        """Beam from section properties given as scalars or callables of s [m]."""
        s = np.linspace(0.0, float(length), int(n))

        def ev(v):
            return np.asarray(v(s) if callable(v) else np.broadcast_to(v, s.shape), float).copy()

        A, I, rho, Y = ev(area), ev(second_moment), ev(density), ev(youngs_modulus)
        return cls(s=s, rho_A=rho * A, rho_I=rho * I, YA=Y * A, YI=Y * I, start=start)

    def curvature(self, theta):
        """dtheta/ds at the nodes (0 at the free tail; the start condition at s = 0)."""
        kappa = np.zeros(self.n)
        kappa[1:-1] = np.diff(theta) / self.ds
        kappa[0] = self.start.end_curvature(theta[0], self.ds)
        return kappa

    def elastic_moment(self, theta):
        """Hookean bending moment at the nodes (S21), with the end conditions."""
        M = beam.hookean_bending_moment(self.YI, self.curvature(theta))
        M[-1] = 0.0
        M[0] = self.start.end_moment(M[0])
        return M


@dataclass
class Loads:
    """External loads at one instant, in the inertial frame of the simulation.

    f : (n, 2) distributed force per unit length at the nodes [N m-1]
    m : (n - 1,) distributed moment per unit length on the segments [N]
    muscle_moment : (n,) muscle contribution to the internal bending moment at the nodes [N m]
    point_force : (n, 2) concentrated forces at the nodes [N]
    """

    f: np.ndarray
    m: np.ndarray
    muscle_moment: np.ndarray
    point_force: np.ndarray

    @classmethod
    def zeros(cls, n):
        return cls(np.zeros((n, 2)), np.zeros(n - 1), np.zeros(n), np.zeros((n, 2)))


LoadFunction = Callable[[float], Loads]


@dataclass
class State:
    """Beam state at one time: node and segment fields (physical units)."""

    xi: np.ndarray
    eta: np.ndarray
    v: np.ndarray  # (n, 2)
    a: np.ndarray  # (n, 2)
    M: np.ndarray  # (n,)
    theta: np.ndarray  # (n-1,)
    N: np.ndarray  # (n-1,)
    Q: np.ndarray  # (n-1,)
    omega: np.ndarray  # (n-1,) angular velocity of the segments (history for theta_tt)

    @classmethod
    def at_rest(cls, n):
        z = np.zeros
        return cls(z(n), z(n), z((n, 2)), z((n, 2)), z(n), z(n - 1), z(n - 1), z(n - 1), z(n - 1))

    @classmethod
    def from_shape(cls, model: BeamModel, xi, eta):
        """A state at rest in the displaced shape (xi, eta); forces and angles consistent."""
        st = cls.at_rest(model.n)
        st.xi, st.eta = np.asarray(xi, float).copy(), np.asarray(eta, float).copy()
        dx = (model.ds + np.diff(st.xi)) / model.ds
        dy = np.diff(st.eta) / model.ds
        st.theta = beam.section_angle(dx, dy)
        st.N = beam.hookean_normal_force(model.midpoint(model.YA), beam.axial_strain(dx, dy))
        st.M = model.elastic_moment(st.theta)
        st.Q = -np.diff(st.M) / model.ds
        return st
