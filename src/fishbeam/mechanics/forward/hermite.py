"""A fourth-order discretisation of the same beam: Hermite finite elements (ANCF-cable-like).

The finite-volume model of :mod:`.model` is the method's (second order in space). This module
discretises the same continuum, the Hookean large-deformation beam of S10-S12 and S20-S22 with
backward Euler in time (S23-S24), by Galerkin finite elements:

* the centreline ``r(s) = (x, y)`` is a cubic Hermite polynomial on each of ``n_elements``
  equal elements; every node carries its position and the tangent ``r'`` (4 unknowns: x, y,
  x', y'), so ``r`` and ``theta`` are continuous along the body. This is the kinematics of
  the ANCF cable element (Exudyn's ``ObjectANCFCable2D``) that the peer benchmark runs;
* the balances S10-S12 hold in their weak form: for every virtual displacement ``dr``,

      int rho A r_tt . dr + (-N) d(eps) + (-M) d(theta') + (rho I theta_tt - m) d(theta) ds
          = int f . dr ds + P . dr(l),

  with ``eps`` (S22), ``N`` (S20), ``M = -Y I theta' + M_muscle`` (S21), ``theta`` (S6/S32)
  taken from :mod:`fishbeam.mechanics.beam` (compiled by numba), so the finite volumes and the
  elements share the beam's equations; integrating S10-S12 by parts against ``dr`` gives this
  form, with the free-end conditions N = Q = M = 0 as its natural boundary conditions;
* backward Euler: ``v = (q - q_old) / dt``, ``a = (v - v_old) / dt`` for the nodal unknowns,
  and the same two relations for the section angle at the quadrature points (rotary inertia);
* Newton-Raphson (S33) on the nodal unknowns with the exact tangent, solved by banded
  elimination (bandwidth 7); converged when the update of the unknowns scaled as in S25
  (positions over the element length, slopes as they are) is below ``tol``. The whole time
  loop runs in one compiled kernel (numba).

Axial strain is integrated with 2 Gauss points per element and the bending, inertia and load
terms with 3 (``axial_points``, ``bending_points``): the 2-point rule removes the membrane
locking of the thin beam (it is the "reduced integration" of Exudyn's set-up C). Nodal
positions converge at fourth order (measured on the cantilever: ``fishbeam.validation.beams``).

The boundary condition at s = 0 is the same object as in the finite-volume model
(:class:`.model.Free`, :class:`.model.Clamped`): :meth:`EndCondition.held_dofs` says which of
node 0's unknowns it holds. Loads are sums of products of a time factor and a profile along the
body (:class:`SeparableLoads`): that covers the method's protocols (the cantilever's ramp,
S34-S36) and lets the time loop run without returning to Python.
"""

from __future__ import annotations

import functools
import os
import tempfile
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import xarray as xr
from numba import njit

from fishbeam.io import attrs
from fishbeam.mechanics import beam
from fishbeam.mechanics.forward.model import FREE, EndCondition
from fishbeam.mechanics.forward.newton import ConvergenceError
from fishbeam.mechanics.forward.quadrature import TailIntegral

# the beam's equations, compiled for the kernel (the same functions the finite volumes call)
_axial_strain = njit(cache=True)(beam.axial_strain)
_normal_force = njit(cache=True)(beam.hookean_normal_force)
_bending_moment = njit(cache=True)(beam.hookean_bending_moment)
_section_angle = njit(cache=True)(beam.section_angle)

# LLVM may reorder sums and fuse multiply-adds (the element loops are bound by the latency of
# their accumulations otherwise); NaN and infinity keep their IEEE meaning, so a diverging Newton
# iteration is still seen
FAST = {"nsz", "arcp", "contract", "reassoc"}
KB = 7  # half bandwidth of the nodal system: 4 unknowns per node, neighbours coupled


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


def _profile(v, s):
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
        rA = _profile(self.rho_A, s)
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


# --------------------------------------------------------------------------------------------
# the compiled kernel


@njit(cache=True, fastmath=FAST)
def _band_factor(A, perm):
    """LU factors with partial pivoting of a banded matrix, in place (LAPACK ``gbtf2``'s
    algorithm in row storage): row i holds columns i - KB .. i + 2 KB in A[i, :] (3 KB + 1
    entries; the last KB take the fill-in of the row interchanges), ``perm[k]`` the row
    swapped with k. Pivoting matters: the slope unknowns' inertia is small against their
    stiffness, and the geometric terms can make the iteration matrix indefinite."""
    n = A.shape[0]
    W = A.shape[1]
    for k in range(n):
        p = k
        big = abs(A[k, KB])
        for i in range(k + 1, min(n, k + KB + 1)):
            v = abs(A[i, k - i + KB])
            if v > big:
                big, p = v, i
        perm[k] = p
        if p != k:  # swap rows k and p over the columns k .. k + 2 KB
            for j in range(k, min(n, k + 2 * KB + 1)):
                cp, ck = j - p + KB, j - k + KB
                tmp = A[p, cp] if cp < W else 0.0
                if cp < W:
                    A[p, cp] = A[k, ck]
                A[k, ck] = tmp
        piv = A[k, KB]
        for i in range(k + 1, min(n, k + KB + 1)):
            lik = A[i, k - i + KB] / piv
            A[i, k - i + KB] = lik
            if lik != 0.0:
                for j in range(k + 1, min(n, k + 2 * KB + 1)):
                    A[i, j - i + KB] -= lik * A[k, j - k + KB]


@njit(cache=True, fastmath=FAST)
def _band_back(A, perm, b, x):
    """Solve with the factors of :func:`_band_factor`: x = A^-1 b (b is overwritten)."""
    n = b.size
    for k in range(n):
        p = perm[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
        for i in range(k + 1, min(n, k + KB + 1)):
            b[i] -= A[i, k - i + KB] * b[k]
    for k in range(n - 1, -1, -1):
        acc = b[k]
        for j in range(k + 1, min(n, k + 2 * KB + 1)):
            acc -= A[k, j - k + KB] * x[j]
        x[k] = acc / A[k, KB]


@njit(cache=True)
def _point_angle(theta_old, c, s, xp, yp):
    """Section angle at a point with tangent (x', y'), continuous from its previous value
    ``theta_old`` whose cosine and sine are ``c`` and ``s`` (S6, unwrapped)."""
    return theta_old + _section_angle(c * xp + s * yp, c * yp - s * xp)


@njit(cache=True)
def _slope_at(q, o, dS):
    """(x', y') at a point of the element whose unknowns start at ``q[o]``."""
    xp = 0.0
    yp = 0.0
    for a in range(4):
        xp += dS[a] * q[o + 2 * a]
        yp += dS[a] * q[o + 2 * a + 1]
    return xp, yp


@njit(cache=True)
def _derivatives_at(q, o, dS, d2S):
    """(x', y', x'', y'') at a point of the element whose unknowns start at ``q[o]``, from the
    shape functions' first and second derivatives there (4 each)."""
    xp = 0.0
    yp = 0.0
    xpp = 0.0
    ypp = 0.0
    for a in range(4):
        xp += dS[a] * q[o + 2 * a]
        yp += dS[a] * q[o + 2 * a + 1]
        xpp += d2S[a] * q[o + 2 * a]
        ypp += d2S[a] * q[o + 2 * a + 1]
    return xp, yp, xpp, ypp


@njit(cache=True, fastmath=FAST)
def _assemble(q, step, loads_now, elem, out, jac):
    """Residual R (n_dofs) of one backward-Euler step and, with ``jac``, its tangent J in band
    storage (n_dofs, 3 KB + 1: J[i, j - i + KB] holds column j, the last KB columns stay 0).
    ``out = (R, J)``; ``step = (q_old, v_old, theta_old, omega_old, cos theta_old, sin
    theta_old, dt)``, the angles at the bending points."""
    q0, v0, th0, om0, c0, s0, dt = step
    f_b, m_b, mu_b, tip = loads_now
    h, Sa, wa, Sb, dSb, d2Sb, wb, YA, YI, rI, Me = elem
    R, J = out
    ne = YA.shape[0]
    R[:] = 0.0
    if jac:
        J[:, :] = 0.0
    Re = np.empty(8)
    Ke = np.zeros((8, 8))
    gz = np.empty(4)
    Hz = np.empty((4, 4))
    W = np.empty((4, 8))
    cz = np.empty(4)
    gv = np.zeros(4)
    kz = np.empty(4)
    az = np.empty(4)
    bz = np.empty(4)
    idt2 = 1.0 / (dt * dt)
    for e in range(ne):
        o = 4 * e
        Re[:] = 0.0
        if jac:
            Ke[:, :] = 0.0
        # inertia of the centreline: consistent mass, a = (q - q_old - dt v_old) / dt^2 (S23-S24)
        for a in range(4):
            for b in range(4):
                m = Me[e, a, b]
                for c in range(2):
                    ib = o + 2 * b + c
                    Re[2 * a + c] += m * (q[ib] - q0[ib] - dt * v0[ib]) * idt2
                    if jac:
                        Ke[2 * a + c, 2 * b + c] += m * idt2
        # axial term: -N d(eps) with N = -Y A eps (S20, S22), on z = (x', y')
        for g in range(wa.size):
            xp, yp = _slope_at(q, o, Sa[g])
            nr = np.hypot(xp, yp)
            N = _normal_force(YA[e, g], _axial_strain(xp, yp))
            w = wa[g]
            tx, ty = xp / nr, yp / nr
            for a in range(4):
                Re[2 * a] -= N * w * tx * Sa[g, a]
                Re[2 * a + 1] -= N * w * ty * Sa[g, a]
            if jac:
                k0 = YA[e, g] * w
                k1 = -N * w / nr
                h00 = k0 * tx * tx + k1 * (1.0 - tx * tx)
                h01 = (k0 - k1) * tx * ty
                h11 = k0 * ty * ty + k1 * (1.0 - ty * ty)
                for a in range(4):
                    for b in range(4):
                        sab = Sa[g, a] * Sa[g, b]
                        Ke[2 * a, 2 * b] += h00 * sab
                        Ke[2 * a, 2 * b + 1] += h01 * sab
                        Ke[2 * a + 1, 2 * b] += h01 * sab
                        Ke[2 * a + 1, 2 * b + 1] += h11 * sab
        # bending -M d(theta') (S21), rotary inertia and distributed moment (rho I theta_tt - m)
        # d(theta) (S12), distributed force -f . dr; on z = (x', y', x'', y'')
        for g in range(wb.size):
            xp, yp, xpp, ypp = _derivatives_at(q, o, dSb[g], d2Sb[g])
            w = wb[g]
            G = xp * xp + yp * yp
            iG = 1.0 / G
            iG2 = iG * iG
            cr = xp * ypp - yp * xpp
            M = _bending_moment(YI[e, g], cr * iG) + mu_b[e, g]
            # kappa = c / G with c = x' y'' - y' x'', G = |r'|^2: first derivatives
            cz[0], cz[1], cz[2], cz[3] = ypp, -xpp, -yp, xp
            gv[0], gv[1] = 2.0 * xp, 2.0 * yp
            for i in range(4):
                kz[i] = cz[i] * iG - cr * gv[i] * iG2
            # section angle: backward-Euler theta_tt from the point's history
            th = _point_angle(th0[e, g], c0[e, g], s0[e, g], xp, yp)
            th_tt = (th - th0[e, g] - dt * om0[e, g]) * idt2
            ct = rI[e, g] * th_tt - m_b[e, g]
            t0, t1 = -yp * iG, xp * iG
            # S12 as the method writes it, rho I theta_tt = -dM/ds - Q + m, with Q eliminated
            # through S10-S11 (where it multiplies the stretch 1 + eps): the virtual work
            # -M ((1 + eps) d(theta') + eps' d(theta)) + (1 + eps)(rho I theta_tt - m) d(theta)
            nr = np.sqrt(G)
            st = 1.0 + _axial_strain(xp, yp)
            ep = (xp * xpp + yp * ypp) / nr
            a_ = -M * st
            b_ = -M * ep + st * ct
            for i in range(4):
                gz[i] = w * a_ * kz[i]
            gz[0] += w * b_ * t0
            gz[1] += w * b_ * t1
            for a in range(4):
                for ci in range(2):
                    Re[2 * a + ci] += dSb[g, a] * gz[ci] + d2Sb[g, a] * gz[2 + ci] - w * Sb[g, a] * f_b[e, g, ci]
            if not jac:
                continue
            ri = rI[e, g] * idt2
            ez0, ez1 = xp / nr, yp / nr
            # d(a)/dz and d(b)/dz
            az[0] = YI[e, g] * kz[0] * st - M * ez0
            az[1] = YI[e, g] * kz[1] * st - M * ez1
            az[2] = YI[e, g] * kz[2] * st
            az[3] = YI[e, g] * kz[3] * st
            bz[0] = YI[e, g] * kz[0] * ep - M * (xpp - ep * ez0) / nr + ez0 * ct + st * ri * t0
            bz[1] = YI[e, g] * kz[1] * ep - M * (ypp - ep * ez1) / nr + ez1 * ct + st * ri * t1
            bz[2] = YI[e, g] * kz[2] * ep - M * ez0
            bz[3] = YI[e, g] * kz[3] * ep - M * ez1
            for i in range(4):
                for j in range(4):
                    kzz = -(cz[i] * gv[j] + gv[i] * cz[j]) * iG2 + 2.0 * cr * gv[i] * gv[j] * iG2 * iG
                    Hz[i, j] = w * (kz[i] * az[j] + a_ * kzz)
            Hz[0, 3] += w * a_ * iG  # the constant second derivatives of c and G in kappa_zz
            Hz[3, 0] += w * a_ * iG
            Hz[1, 2] -= w * a_ * iG
            Hz[2, 1] -= w * a_ * iG
            Hz[0, 0] -= 2.0 * w * a_ * cr * iG2
            Hz[1, 1] -= 2.0 * w * a_ * cr * iG2
            a00, a01, a11 = 2.0 * xp * yp * iG2, (yp * yp - xp * xp) * iG2, -2.0 * xp * yp * iG2
            for j in range(4):
                Hz[0, j] += w * t0 * bz[j]
                Hz[1, j] += w * t1 * bz[j]
            Hz[0, 0] += w * b_ * a00
            Hz[0, 1] += w * b_ * a01
            Hz[1, 0] += w * b_ * a01
            Hz[1, 1] += w * b_ * a11
            # back to the element's unknowns: z_r = sum_i Z[r, i] u_i, with Z[ci, 2a+ci] = dS_a,
            # Z[2+ci, 2a+ci] = d2S_a; Ke = Z^T Hz Z, through W = Hz Z
            for r in range(4):
                for a in range(4):
                    W[r, 2 * a] = Hz[r, 0] * dSb[g, a] + Hz[r, 2] * d2Sb[g, a]
                    W[r, 2 * a + 1] = Hz[r, 1] * dSb[g, a] + Hz[r, 3] * d2Sb[g, a]
            for a in range(4):
                for ci in range(2):
                    i = 2 * a + ci
                    d1, d2 = dSb[g, a], d2Sb[g, a]
                    for j in range(8):
                        Ke[i, j] += d1 * W[ci, j] + d2 * W[2 + ci, j]
        for i in range(8):
            R[o + i] += Re[i]
        if jac:
            for i in range(8):
                for j in range(8):
                    J[o + i, j - i + KB] += Ke[i, j]
    n = R.size
    R[n - 4] -= tip[0]
    R[n - 3] -= tip[1]


@njit(cache=True)
def _point_fields(q, elem, XP, YP, K):
    """x', y' and the curvature at the bending points (each (ne, nb)), written into XP, YP, K."""
    h, Sa, wa, Sb, dSb, d2Sb, wb, YA, YI, rI, Me = elem
    ne, nb = YI.shape
    for e in range(ne):
        o = 4 * e
        for g in range(nb):
            xp, yp, xpp, ypp = _derivatives_at(q, o, dSb[g], d2Sb[g])
            XP[e, g], YP[e, g] = xp, yp
            K[e, g] = (xp * ypp - yp * xpp) / (xp * xp + yp * yp)


@njit(cache=True)
def _energies(q, v, omega, elem):
    """(kinetic, elastic) energy [J] (S20-S21; rotary inertia included)."""
    h, Sa, wa, Sb, dSb, d2Sb, wb, YA, YI, rI, Me = elem
    ne, nb = YI.shape
    kin = 0.0
    ela = 0.0
    XP, YP, K = np.empty((ne, nb)), np.empty((ne, nb)), np.empty((ne, nb))
    _point_fields(q, elem, XP, YP, K)
    for e in range(ne):
        o = 4 * e
        for a in range(4):
            for b in range(4):
                for c in range(2):
                    kin += 0.5 * Me[e, a, b] * v[o + 2 * a + c] * v[o + 2 * b + c]
        for g in range(wa.size):
            xp, yp = _slope_at(q, o, Sa[g])
            eps = _axial_strain(xp, yp)
            ela += 0.5 * YA[e, g] * eps * eps * wa[g]
        for g in range(nb):
            ela += 0.5 * YI[e, g] * K[e, g] ** 2 * wb[g]
            kin += 0.5 * rI[e, g] * omega[e, g] ** 2 * wb[g]
    return kin, ela


@njit(cache=True)
def _apply_held(held, R, J, jac):
    """Held unknowns: no update (their row and column of J become the identity's)."""
    n = R.size
    for d in range(n):
        if held[d]:
            R[d] = 0.0
            if jac:
                for c in range(2 * KB + 1):
                    J[d, c] = 0.0
                    j = d + c - KB
                    if 0 <= j < n:
                        J[j, d - j + KB] = 0.0
                J[d, KB] = 1.0


@njit(cache=True)
def _newton(q, step, ld, elem, bc, opts):
    """Newton-Raphson (S33) for one backward-Euler step from the predictor in ``q`` (updated in
    place) with the exact tangent. ``bc = (held, scale)``, ``opts = (tol, max_iter)``.
    Returns (iterations, converged)."""
    held, scale = bc
    tol, max_iter = opts
    n = q.size
    R = np.empty(n)
    J = np.empty((n, 3 * KB + 1))
    perm = np.empty(n, np.int64)
    dq = np.empty(n)
    q_try = np.empty(n)
    dbar = np.empty(n)
    # run-time flags, not the constants True and False: numba would compile the assembly once
    # for each literal (a literal is a type of its own to numba)
    full, residual_only = max_iter > 0, max_iter < 0
    last = np.inf
    for it in range(max_iter):
        _assemble(q, step, ld, elem, (R, J), full)
        _apply_held(held, R, J, full)
        _band_factor(J, perm)
        for d in range(n):
            R[d] = -R[d]
        _band_back(J, perm, R, dq)
        size = _scaled_max(dq, scale)
        if not np.isfinite(size):
            return it + 1, False
        lam = 1.0
        if size > 1e-3:
            # far from the solution (an update of more than a thousandth of an element): damp
            # it until the next Newton correction, with the same factors, shrinks (Deuflhard's
            # natural monotonicity test: |J^-1 R(q + lam dq)| <= (1 - lam/2) |dq|)
            while lam > 1e-3:
                for d in range(n):
                    q_try[d] = q[d] + lam * dq[d]
                _assemble(q_try, step, ld, elem, (R, J), residual_only)
                _apply_held(held, R, J, residual_only)
                for d in range(n):
                    R[d] = -R[d]
                _band_back(J, perm, R, dbar)
                if _scaled_max(dbar, scale) <= (1.0 - 0.5 * lam) * size:
                    break
                lam *= 0.5
        for d in range(n):
            q[d] += lam * dq[d]
        size *= lam
        rate = size / last if np.isfinite(last) and lam == 1.0 else 1.0
        # converged when the update, or the error left after it (estimated from the rate of
        # contraction: rate / (1 - rate) x update), is below tol
        if size <= tol or (rate < 1.0 and rate / (1.0 - rate) * size <= tol):
            return it + 1, True
        last = size
    return max_iter, False


@njit(cache=True)
def _scaled_max(x, scale):
    out = 0.0
    for d in range(x.size):
        y = abs(x[d]) * scale[d]
        if not np.isfinite(y):
            return np.inf
        out = max(out, y)
    return out


@njit(cache=True)
def _loads_at(factors_i, profiles, ld):
    """The loads of one step (``ld = (f, m, muscle, tip)``, overwritten) from its time factors."""
    fq, mq, muq, tipq = profiles
    f_b, m_b, mu_b, tip = ld
    f_b[:, :, :] = 0.0
    m_b[:, :] = 0.0
    mu_b[:, :] = 0.0
    tip[:] = 0.0
    ne, nb = m_b.shape
    for k in range(factors_i.size):
        a = factors_i[k]
        if a != 0.0:
            for e in range(ne):
                for g in range(nb):
                    f_b[e, g, 0] += a * fq[k, e, g, 0]
                    f_b[e, g, 1] += a * fq[k, e, g, 1]
                    m_b[e, g] += a * mq[k, e, g]
                    mu_b[e, g] += a * muq[k, e, g]
            tip[0] += a * tipq[k, 0]
            tip[1] += a * tipq[k, 1]


@njit(cache=True)
def _advance(q, state, step, ld, elem):
    """After a converged step: velocity and acceleration (S23-S24), the angles' history at the
    bending points, and the power of the loads with end-of-step rates (as the finite volumes).
    ``state = (v, a, theta, omega, curvature)`` is updated in place. Returns the power [W]."""
    v, a, th, om, ka = state
    q0, v0, _, _, c0, s0, dt = step
    f_b, m_b, mu_b, tip = ld
    h, Sa, wa, Sb, dSb, d2Sb, wb, YA, YI, rI, Me = elem
    ne, nb = YI.shape
    n = q.size
    for d in range(n):
        v[d] = (q[d] - q0[d]) / dt
        a[d] = (v[d] - v0[d]) / dt
    XP, YP, K2 = np.empty((ne, nb)), np.empty((ne, nb)), np.empty((ne, nb))
    _point_fields(q, elem, XP, YP, K2)
    p = tip[0] * v[n - 4] + tip[1] * v[n - 3]
    for e in range(ne):
        o = 4 * e
        for g in range(nb):
            t_new = _point_angle(th[e, g], c0[e, g], s0[e, g], XP[e, g], YP[e, g])
            om[e, g] = (t_new - th[e, g]) / dt
            th[e, g] = t_new
            c0[e, g], s0[e, g] = np.cos(t_new), np.sin(t_new)
            ux = 0.0
            uy = 0.0
            for a2 in range(4):
                ux += Sb[g, a2] * v[o + 2 * a2]
                uy += Sb[g, a2] * v[o + 2 * a2 + 1]
            p += wb[g] * (f_b[e, g, 0] * ux + f_b[e, g, 1] * uy + m_b[e, g] * om[e, g])
            p += wb[g] * mu_b[e, g] * (K2[e, g] - ka[e, g]) / dt
            ka[e, g] = K2[e, g]
    return p


@njit(cache=True)
def _record(out, k, now):
    """Row k of the records from the current arrays, element by element (a slice assignment
    would make numba compile its shape-mismatch message: string formatting, seconds of it)."""
    oq, ov, oa, oo = out
    q, v, a, om = now
    for d in range(q.size):
        oq[k, d], ov[k, d], oa[k, d] = q[d], v[d], a[d]
    for e in range(om.shape[0]):
        for g in range(om.shape[1]):
            oo[k, e, g] = om[e, g]


@njit(cache=True)
def _run(state, elem, loads, control, bc):
    """Backward-Euler steps, each solved by :func:`_newton` from the old velocity's prediction.
    Returns (records, final state, Newton iterations, status: 0, or the step that did not
    converge)."""
    q, v, a, th, om, ka, work = state
    factors, fq, mq, muq, tipq = loads
    dt, save_every, tol, max_iter, offset, n_total = control
    YI = elem[8]
    n_steps = factors.shape[0]
    ne, nb = YI.shape
    n = q.size
    out_q = np.empty((n_steps + 1, n))
    out_v = np.empty((n_steps + 1, n))
    out_a = np.empty((n_steps + 1, n))
    out_om = np.empty((n_steps + 1, ne, nb))
    out_e = np.empty((n_steps + 1, 3))  # work, kinetic, elastic
    out_step = np.empty(n_steps + 1, np.int64)
    ld = (np.empty((ne, nb, 2)), np.empty((ne, nb)), np.empty((ne, nb)), np.empty(2))
    q, v, a, th, om, ka = q.copy(), v.copy(), a.copy(), th.copy(), om.copy(), ka.copy()
    q0 = np.empty(n)
    v0 = np.empty(n)
    step = (q0, v0, th, om, np.cos(th), np.sin(th), dt)
    iterations = 0
    k_save = 0
    if offset == 0:
        kin, ela = _energies(q, v, om, elem)
        _record((out_q, out_v, out_a, out_om), 0, (q, v, a, om))
        out_e[0, 0], out_e[0, 1], out_e[0, 2], out_step[0] = 0.0, kin, ela, 0
        k_save = 1
    status = 0
    for i in range(n_steps):
        _loads_at(factors[i], (fq, mq, muq, tipq), ld)
        for d in range(n):  # predictor: the old velocity carried over the step
            q0[d], v0[d] = q[d], v[d]
            q[d] += dt * v[d]
        its, ok = _newton(q, step, ld, elem, bc, (tol, max_iter))
        iterations += its
        if not ok:
            status = i + 1
            break
        work += dt * _advance(q, (v, a, th, om, ka), step, ld, elem)
        gi = offset + i + 1
        if gi % save_every == 0 or gi == n_total:
            kin, ela = _energies(q, v, om, elem)
            _record((out_q, out_v, out_a, out_om), k_save, (q, v, a, om))
            out_e[k_save, 0], out_e[k_save, 1], out_e[k_save, 2], out_step[k_save] = work, kin, ela, gi
            k_save += 1
    final = (q, v, a, th, om, ka, work)
    records = (out_q[:k_save], out_v[:k_save], out_a[:k_save], out_om[:k_save], out_e[:k_save], out_step[:k_save])
    return records, final, iterations, status


# --------------------------------------------------------------------------------------------
# the driver

_WARM = False


def _warm_kernel():
    """Compile the kernel, or load it from numba's cache, once per process, holding a lock
    that other processes wait on: numba's compilation takes half a minute here (once per
    checkout; later processes load its cache in under a second), and two workflow jobs that
    start together would otherwise both compile it. One tiny run gives every later call the
    same compiled code (the kernel's types do not depend on the problem's size)."""
    global _WARM
    if _WARM:
        return
    lock = os.path.join(tempfile.gettempdir(), f"fishbeam-hermite-{os.getuid() if hasattr(os, 'getuid') else 0}.lock")
    with open(lock, "a") as fh:
        try:
            import fcntl

            fcntl.flock(fh, fcntl.LOCK_EX)
        except ImportError:  # not POSIX: no lock, at worst a second compilation
            pass
        model = HermiteBeam(1.0, 1, start=FREE)
        loads = SeparableLoads((LoadTerm(np.ones_like, tip_force=(0.0, 1e-3)),))
        _WARM = True
        integrate_hermite(model, loads, 1.0, 1.0)


@functools.lru_cache(maxsize=16)
def _element_data(model: HermiteBeam):
    """The kernel's element tuple: shape functions on both rules, weights [m], section
    properties at the points, mass blocks."""
    h = model.h
    xa, wa = gauss_rule(model.axial_points)
    xb, wb = gauss_rule(model.bending_points)
    _, dSa, _ = shape_functions(xa, h)
    Sb, dSb, d2Sb = shape_functions(xb, h)
    sa, _ = model.points("axial")
    sb, _ = model.points("bending")
    return (
        float(h),
        np.ascontiguousarray(dSa),
        wa * h,
        np.ascontiguousarray(Sb),
        np.ascontiguousarray(dSb),
        np.ascontiguousarray(d2Sb),
        wb * h,
        _profile(model.YA, sa),
        _profile(model.YI, sb),
        _profile(model.rho_I, sb),
        model.mass_blocks(),
    )


@dataclass(kw_only=True)
class HermiteRun:
    """What :func:`integrate_hermite` returns: the saved records and the final state.

    Records over the saved steps: ``step`` (index from the start), nodal unknowns ``q``, their
    velocity ``v`` and acceleration ``a`` (n_saved, n_dofs), angular velocity at the bending
    points ``omega``, ``work`` of the loads since the start, ``kinetic`` and ``elastic`` energy.
    """

    model: HermiteBeam
    loads: SeparableLoads
    t_start: float
    dt: float
    step: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    omega: np.ndarray
    work: np.ndarray
    kinetic: np.ndarray
    elastic: np.ndarray
    final: HermiteState
    newton_iterations: int
    cpu_seconds: float

    @property
    def time(self) -> np.ndarray:
        return self.t_start + self.dt * self.step


def integrate_hermite(
    model: HermiteBeam,
    loads: SeparableLoads,
    t_end: float,
    dt: float,
    initial: HermiteState | None = None,
    save_every: int = 1,
    *,
    t_start: float = 0.0,
    tol: float = 1e-10,
    max_iter: int = 30,
    progress: Callable[[str], None] | None = None,
) -> HermiteRun:
    """Integrate the beam in Hermite elements from ``t_start`` to ``t_end`` (backward Euler).

    Parameters
    ----------
    model : HermiteBeam
    loads : SeparableLoads
    t_end, dt : end time and time step [s]
    initial : HermiteState, optional (default: at rest, straight)
    save_every : store every this many steps (the first and last always)
    tol : Newton's tolerance on the S25-scaled update (and on the error estimated after it)
    max_iter : Newton iterations per step before :class:`ConvergenceError`
    progress : called with a one-line message about every 5 % of the run

    Returns
    -------
    HermiteRun; :func:`hermite_dataset` makes the fields along the body from it.
    """
    import time as _time

    _warm_kernel()
    n_steps = int(round((t_end - t_start) / dt))
    if n_steps < 1:
        raise ValueError(f"t_end - t_start = {t_end - t_start} s is shorter than one step of {dt} s")
    st = initial if initial is not None else HermiteState.at_rest(model)
    elem = _element_data(model)
    sb, _ = model.points("bending")
    f, m, mu, tip = loads.profiles(sb)
    factors = loads.factors(t_start + dt * np.arange(1, n_steps + 1))
    held = model.held()
    scale = np.tile([1.0 / model.h, 1.0 / model.h, 1.0, 1.0], model.n_elements + 1)
    state = (st.q.astype(float), st.v.astype(float), st.a.astype(float), st.theta, st.omega, st.curvature, 0.0)
    chunks = np.unique(np.linspace(0, n_steps, 21 if progress else 2).astype(int))
    parts, iterations = [], 0
    t0 = _time.process_time()
    for a, b in zip(chunks[:-1], chunks[1:]):
        control = (float(dt), int(save_every), float(tol), int(max_iter), int(a), int(n_steps))
        rec, state, its, status = _run(state, elem, (factors[a:b], f, m, mu, tip), control, (held, scale))
        iterations += its
        if status:
            k = a + status
            raise ConvergenceError(
                f"Newton-Raphson did not converge at step {k} (t = {t_start + k * dt:.6g} s) in {max_iter} iterations"
            )
        parts.append(rec)
        if progress is not None:
            its_per_step = iterations / b
            progress(
                f"forward (Hermite): step {b}/{n_steps} t = {t_start + b * dt:.4g} s, "
                f"{its_per_step:.2f} Newton iterations per step"
            )
    cpu = _time.process_time() - t0
    q, v, a, om, energy, step = (np.concatenate([p[k] for p in parts]) for k in range(6))
    work, kin, ela = energy.T
    qf, vf, af, th, omf, ka, _ = state
    final = HermiteState(qf.copy(), vf.copy(), th.copy(), omf.copy(), ka.copy(), af.copy())
    return HermiteRun(
        model=model,
        loads=loads,
        t_start=float(t_start),
        dt=float(dt),
        step=step,
        q=q,
        v=v,
        a=a,
        omega=om,
        work=work,
        kinetic=kin,
        elastic=ela,
        final=final,
        newton_iterations=iterations,
        cpu_seconds=cpu,
    )


def simulate_hermite(model: HermiteBeam, loads: SeparableLoads, t_end: float, dt: float, *, stations=None, **kw):
    """:func:`integrate_hermite` and :func:`hermite_dataset` in one call: (Dataset, final HermiteState)."""
    run = integrate_hermite(model, loads, t_end, dt, **kw)
    return hermite_dataset(run, stations), run.final


def _kinematics(model, B, q, v, a):
    """Position, velocity, acceleration, angle, curvature and theta_tt at the points of basis B."""
    B0, B1, B2, _ = B

    def at(Bk, x):
        # (time, dof) -> (time, point, component) in one matrix product: time and component
        # folded into the columns (a broadcast matmul would make one small product per time)
        x = np.asarray(x, float)
        n_t = x.shape[0]
        cols = x.reshape(n_t, -1, 2).transpose(1, 0, 2).reshape(-1, 2 * n_t)
        return (Bk @ cols).reshape(Bk.shape[0], n_t, 2).transpose(1, 0, 2)

    r1, r2, v1, a1 = at(B1, q), at(B2, q), at(B1, v), at(B1, a)
    xp, yp = r1[..., 0], r1[..., 1]
    G = xp**2 + yp**2
    kappa = (xp * r2[..., 1] - yp * r2[..., 0]) / G
    # theta_t and theta_tt: time derivatives of atan2(y', x') from the nodal velocities and accelerations
    th_t = (xp * v1[..., 1] - yp * v1[..., 0]) / G
    th_tt = (xp * a1[..., 1] - yp * a1[..., 0]) / G - 2 * th_t * (xp * v1[..., 0] + yp * v1[..., 1]) / G
    theta = np.unwrap(beam.section_angle(xp, yp), axis=-1)
    return {"r": at(B0, q), "v": at(B0, v), "a": at(B0, a), "theta": theta, "kappa": kappa, "theta_tt": th_tt, "r1": r1}


def balance_internal_forces(run: HermiteRun, stations, nodes_per_interval: int = 6):
    """N, Q, M (time, station) that balance the run's motion and loads, integrated from the free
    end s = l (F(l) = tip force, M(l) = 0) on ``nodes_per_interval`` Gauss-Lobatto nodes between
    neighbouring stations (:class:`.quadrature.TailIntegral`: exact for the interpolant of degree
    ``nodes_per_interval - 1``, so the quadrature error is far below the elements'):

        F(s) = P + int_s^l (f - rho A r_tt) ds'                (S10-S11)
        N = -(F_x cos theta + F_y sin theta),  Q = F_x sin theta - F_y cos theta
        M(s) = int_s^l (Q + rho I theta_tt - m) ds'            (S12)

    Positions and accelerations of cubic elements converge at fourth order, their second
    derivative (the curvature, and M through S21) only at second and the axial strain of a near
    inextensible beam is the small difference of a length and 1, so these integrals are the
    accurate N, Q and M of the discrete solution. Returns (N, Q, M, M from S21 at the stations).
    """
    model, loads = run.model, run.loads
    s = np.asarray(stations, float)
    edges = np.append(s, model.length) if s[-1] < model.length * (1 - 1e-12) else s
    tail = TailIntegral(edges, nodes_per_interval)
    fine, at = tail.points, tail.at_stations[: s.size]
    k = _kinematics(model, model.basis(fine), run.q, run.v, run.a)
    if run.step.size > 2 and np.all(np.diff(run.step) == 1):
        # every step recorded: theta_tt by backward Euler from the angle's history, as the
        # elements' own rotary inertia and a backward-difference reconstruction take it
        th = np.unwrap(k["theta"], axis=0)
        w = np.diff(th, axis=0) / run.dt
        k["theta_tt"][2:] = np.diff(w, axis=0) / run.dt
    fac = loads.factors(run.time)
    f, m, mu, tip = loads.profiles(fine)
    force = np.einsum("tk,ksc->tsc", fac, f)
    moment = np.einsum("tk,ks->ts", fac, m)
    P = fac @ tip
    rA, rI = _profile(model.rho_A, fine), _profile(model.rho_I, fine)
    F = P[:, None, :] + tail(np.moveaxis(force - rA[:, None] * k["a"], -1, 0)).transpose(1, 2, 0)
    c_, s_ = np.cos(k["theta"]), np.sin(k["theta"])
    N = -(F[..., 0] * c_ + F[..., 1] * s_)
    Q = F[..., 0] * s_ - F[..., 1] * c_
    M = tail(Q + rI * k["theta_tt"] - moment)
    mus = np.einsum("tk,ks->ts", fac, mu)
    M_s21 = beam.hookean_bending_moment(_profile(model.YI, fine), k["kappa"]) + mus
    return N[:, at], Q[:, at], M[:, at], M_s21[:, at]


def hermite_dataset(run: HermiteRun, stations=None) -> xr.Dataset:
    """The fields of a run along the body, over its saved times (the layout of
    :func:`.driver.simulate`'s node fields and energies).

    At the ``stations`` [m] (default: the element nodes): centreline, velocity, acceleration,
    section angle (unwrapped along s from its value in (-pi, pi] at s = 0), curvature, and N, Q,
    M from the balances (:func:`balance_internal_forces`), with M from S21 beside them
    (``bending_moment_constitutive``: their difference is the elements' discretisation error).
    """
    model = run.model
    s = model.nodes if stations is None else np.asarray(stations, float)
    work, kin, ela, times = run.work, run.kinetic, run.elastic, run.time
    k = _kinematics(model, model.basis(s), run.q, run.v, run.a)
    r, vel, acc, theta, kappa = k["r"], k["v"], k["a"], k["theta"], k["kappa"]
    N, Q, M, M_s21 = balance_internal_forces(run, s)
    q = run.q
    comp = ["x", "y"]
    ds = xr.Dataset(
        {
            "centreline": (("time", "s", "component"), r, attrs("m", "centreline position", frame="world")),
            "velocity": (("time", "s", "component"), vel, attrs("m s-1", "centreline velocity", frame="world")),
            "acceleration": (("time", "s", "component"), acc, attrs("m s-2", "centreline acceleration", frame="world")),
            "theta": (("time", "s"), theta, attrs("1", "section angle (S6)")),
            "curvature": (("time", "s"), kappa, attrs("m-1", "dtheta/ds")),
            "normal_force": (("time", "s"), N, attrs("N", "normal force N, positive in compression (balances)")),
            "shear_force": (("time", "s"), Q, attrs("N", "shear force Q (balances)")),
            "bending_moment": (("time", "s"), M, attrs("N m", "total bending moment M (elastic + muscle; balances)")),
            "bending_moment_constitutive": (
                ("time", "s"),
                M_s21,
                attrs("N m", "bending moment from the curvature (S21) plus the muscle part"),
            ),
            "kinetic_energy": (("time",), kin, attrs("J", "kinetic energy of the beam")),
            "elastic_energy": (("time",), ela, attrs("J", "elastic energy of the beam")),
            "external_work": (("time",), work, attrs("J", "work done by external loads and muscle since the start")),
            "dofs": (("time", "dof"), q, attrs("1", "nodal unknowns (x, y [m], x', y' [1]) per node")),
        },
        coords={
            "time": ("time", times, attrs("s", "time")),
            "s": ("s", s, attrs("m", "arc length from s = 0")),
            "component": ("component", comp),
        },
    )
    ds["dissipated_energy"] = (
        ("time",),
        work - (kin - kin[0]) - (ela - ela[0]),
        attrs("J", "numerical dissipation of backward Euler: work - change of kinetic and elastic energy"),
    )
    ds.attrs.update(
        {
            "time_step": run.dt,
            "discretisation": f"hermite cubic, {model.n_elements} elements",
            "boundary_conditions": model.boundary_conditions,
            "newton_iterations": int(run.newton_iterations),
            "axial_points": model.axial_points,
            "bending_points": model.bending_points,
        }
    )
    ds.attrs["cpu_seconds"] = run.cpu_seconds  # informative; not deterministic, kept out of saved files by callers
    return ds
