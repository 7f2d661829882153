"""The Hermite-element beam (:mod:`fishbeam.mechanics.forward.hermite`): its elements, shape
functions and quadrature, its loads as sums of a time factor times a profile, and its state."""

from __future__ import annotations

import functools
from collections import namedtuple
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from fishbeam.mechanics.forward.model import FREE, EndCondition

# LLVM may reorder sums and fuse multiply-adds (the element loops are bound by the latency of
# their accumulations otherwise); NaN and infinity keep their IEEE meaning, so a diverging Newton
# iteration is still seen
FAST = {"nsz", "arcp", "contract", "reassoc"}
KB = 7  # half bandwidth of the nodal system: 4 unknowns per node, neighbours coupled

# What the compiled kernel knows of the elements (a namedtuple: numba reads its fields by name).
# Points of the axial rule ("_axial") and of the bending rule ("_bending"), per element:
Elements = namedtuple(
    "Elements",
    [
        "h",  # element length [m]
        "dS_axial",  # dS/ds of the shape functions at the axial points (n_axial, 4) [1, m-1 for slopes]
        "w_axial",  # axial quadrature weights [m]
        "S_bending",  # the shape functions at the bending points (n_bending, 4)
        "dS_bending",  # dS/ds there
        "d2S_bending",  # d2S/ds2 there
        "w_bending",  # bending quadrature weights [m]
        "YA",  # axial stiffness E A at the axial points (n_elements, n_axial) [N]
        "YI",  # bending stiffness E I at the bending points (n_elements, n_bending) [N m2]
        "rho_I",  # rotary inertia rho I at the bending points [kg m]
        "mass",  # consistent mass blocks int rho A S_a S_b ds (n_elements, 4, 4) [kg]
    ],
)


def shape_functions(xi, h):
    """Cubic Hermite shape functions on an element of length ``h`` at ``xi`` in [0, 1].

    Returns (S, dS/ds, d2S/ds2), each (len(xi), 4), for the unknowns (r_0, r'_0, r_1, r'_1)."""
    xi = np.asarray(xi, float)[:, None]
    S = np.hstack([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3, h * (xi**3 - xi**2)])
    dS = np.hstack([(6 * xi**2 - 6 * xi) / h, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / h, 3 * xi**2 - 2 * xi])
    d2S = np.hstack([(12 * xi - 6) / h**2, (6 * xi - 4) / h, (6 - 12 * xi) / h**2, (6 * xi - 2) / h])
    return S, dS, d2S


@functools.lru_cache(maxsize=16)
def gauss_rule(n):
    """Gauss-Legendre points and weights on [0, 1] (read-only arrays, cached)."""
    x, w = np.polynomial.legendre.leggauss(int(n))
    x, w = 0.5 * (x + 1.0), 0.5 * w
    x.flags.writeable = w.flags.writeable = False
    return x, w


def profile_values(v, s):
    return np.asarray(v(s) if callable(v) else np.broadcast_to(v, np.shape(s)), float).copy()


@dataclass(frozen=True)
class HermiteBeam:
    """The beam in Hermite elements: section properties, elements and the condition at s = 0.

    Attributes
    ----------
    length : [m]
    n_elements : number of equal elements
    rho_A, rho_I, YA, YI : section properties, scalars or callables of s [m] (kg m-1, kg m,
        N, N m2)
    start : EndCondition at s = 0 (``FREE`` or ``CLAMPED`` of :mod:`.model`); s = l is free
    axial_points, bending_points : Gauss points per element of the axial term and of the
        bending, inertia and load terms
    """

    length: float
    n_elements: int
    rho_A: float | Callable = 1.0
    rho_I: float | Callable = 0.0
    YA: float | Callable = 1.0
    YI: float | Callable = 1.0
    start: EndCondition = field(default=FREE)
    axial_points: int = 2
    bending_points: int = 3

    def __post_init__(self):
        if self.n_elements < 1:
            raise ValueError(f"a Hermite beam needs at least one element, got {self.n_elements}")

    @property
    def h(self) -> float:
        return float(self.length) / self.n_elements

    @property
    def n_dofs(self) -> int:
        return 4 * (self.n_elements + 1)

    @property
    def nodes(self) -> np.ndarray:
        return np.linspace(0.0, float(self.length), self.n_elements + 1)

    @property
    def boundary_conditions(self) -> str:
        return f"{self.start.name}-free"

    def points(self, rule: str = "bending"):
        """(s (n_elements, n_points) [m], weights (n_points,) [m]) of a quadrature rule."""
        xi, w = gauss_rule(self.axial_points if rule == "axial" else self.bending_points)
        return (np.arange(self.n_elements)[:, None] + xi[None, :]) * self.h, w * self.h

    def reference_dofs(self) -> np.ndarray:
        """Unknowns of the straight, unstressed beam along +x: (x, y, x', y') per node."""
        q = np.zeros((self.n_elements + 1, 4))
        q[:, 0], q[:, 2] = self.nodes, 1.0
        return q.ravel()

    def held(self) -> np.ndarray:
        """Mask of the unknowns the start condition holds at their reference values."""
        m = np.zeros(self.n_dofs, bool)
        m[list(self.start.held_dofs())] = True
        return m

    def mass_blocks(self) -> np.ndarray:
        """Consistent mass int rho A S_a S_b ds per element, (n_elements, 4, 4) [kg] (4-point
        Gauss: exact for a quadratic rho A)."""
        xi, w = gauss_rule(4)
        S, _, _ = shape_functions(xi, self.h)
        s = (np.arange(self.n_elements)[:, None] + xi[None, :]) * self.h
        rA = profile_values(self.rho_A, s)
        return np.einsum("eg,g,ga,gb->eab", rA, w * self.h, S, S)

    def basis(self, s):
        """Matrices (B0, B1, B2, B3), each (len(s), 2 (n_elements + 1)): the k-th derivative of
        r at ``s`` is ``Bk @ q.reshape(..., -1, 2)`` (rows of q: each node's value, then slope)."""
        s = np.asarray(s, float)
        e = np.minimum((s / self.h).astype(int), self.n_elements - 1)
        xi = s / self.h - e
        S, dS, d2S = shape_functions(xi, self.h)
        h = self.h
        d3S = np.broadcast_to([12.0 / h**3, 6.0 / h**2, -12.0 / h**3, 6.0 / h**2], S.shape)
        rows = np.repeat(np.arange(s.size), 4)
        cols = (2 * e[:, None] + np.arange(4)).ravel()
        out = []
        for V in (S, dS, d2S, d3S):
            B = np.zeros((s.size, 2 * (self.n_elements + 1)))
            B[rows, cols] = np.asarray(V).ravel()
            out.append(B)
        return tuple(out)


@dataclass(frozen=True)
class LoadTerm:
    """One term of a separable load: ``factor(t)`` times profiles along the body.

    factor : callable of an array of times [s] -> array of the same shape [1]
    force : callable s -> (len(s), 2) distributed force [N m-1] (world frame), or None
    moment : callable s -> (len(s),) distributed external moment [N], or None
    muscle_moment : callable s -> (len(s),) muscle part of the bending moment [N m], or None
    tip_force : (2,) concentrated force at s = l [N], or None
    """

    factor: Callable
    force: Callable | None = None
    moment: Callable | None = None
    muscle_moment: Callable | None = None
    tip_force: tuple | None = None


@dataclass(frozen=True)
class SeparableLoads:
    """External loads as a sum of :class:`LoadTerm` (time factor x profile)."""

    terms: tuple

    def factors(self, t) -> np.ndarray:
        t = np.asarray(t, float)
        return np.stack([np.broadcast_to(np.asarray(term.factor(t), float), t.shape) for term in self.terms], -1)

    def profiles(self, s):
        """Profiles at the points ``s`` (any shape): force ``(K, *s, 2)``, moment and muscle moment
        ``(K, *s)``, tip force ``(K, 2)``."""
        s = np.asarray(s, float)
        K = len(self.terms)
        f, m, mu, tip = np.zeros((K, *s.shape, 2)), np.zeros((K, *s.shape)), np.zeros((K, *s.shape)), np.zeros((K, 2))
        for k, term in enumerate(self.terms):
            if term.force is not None:
                f[k] = np.asarray(term.force(s.ravel()), float).reshape(*s.shape, 2)
            if term.moment is not None:
                m[k] = np.asarray(term.moment(s.ravel()), float).reshape(s.shape)
            if term.muscle_moment is not None:
                mu[k] = np.asarray(term.muscle_moment(s.ravel()), float).reshape(s.shape)
            if term.tip_force is not None:
                tip[k] = term.tip_force
        return f, m, mu, tip


@dataclass
class HermiteState:
    """Unknowns (n_dofs,), their velocity and acceleration (the last step's: a run continued
    from this state records it with its first row, whose balances need it), and the section
    angle's backward-Euler history at the bending quadrature points (n_elements,
    bending_points): angle and angular velocity."""

    q: np.ndarray
    v: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    curvature: np.ndarray
    a: np.ndarray

    @classmethod
    def at_rest(cls, model: HermiteBeam):
        shape = (model.n_elements, model.bending_points)
        z = np.zeros(shape)
        return cls(model.reference_dofs(), np.zeros(model.n_dofs), z, z.copy(), z.copy(), np.zeros(model.n_dofs))
