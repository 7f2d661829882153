"""Forward simulation of the Hookean large-deformation beam (spec section 4).

Discretisation (finite volumes on a staggered grid, second order in space):

* ``n`` nodes at ``s_j = j ds`` carry the centreline displacement (xi, eta), its velocity and
  acceleration and the bending moment ``M``;
* the ``n - 1`` segments between them carry the section angle ``theta`` (S6 / S32), the normal
  force ``N`` (S20, S22 / S30) and the shear force ``Q``;
* the force balance S10-S11 holds on each node's control volume (half a segment at the ends)
  with the internal force ``F(N, Q, theta)`` as the flux between volumes; the moment balance
  S12 on each segment; ``M = -Y I dtheta/ds + M_muscle`` (S21 / S31) at the nodes.

Per node 10 unknowns (the last node has no segment: 10 n - 3 in all) and as many residuals:
4 backward-Euler relations (S23, S24), 3 balances, 3 constitutive/kinematic relations. The
system is scaled as in S25-S32 and solved by Newton-Raphson (S33) each time step. Boundary
conditions: free ends ``N = Q = M = 0``; a clamped end ``xi = eta = theta = 0`` (the clamp
angle imposed by a mirrored ghost segment so that ``theta(0) = 0`` holds at the wall itself).

Two Jacobians: ``"method"`` perturbs every variable in turn (one-sided finite differences,
``n_var`` residual evaluations) and solves densely, as the method did; ``"fast"`` perturbs
groups of columns that share no residual row (30 evaluations whatever ``n``), stores the
banded result, factorises it (banded LU, LAPACK gbtrf) once and reuses the factorisation while Newton converges
well. Both build exactly the same finite differences.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.linalg
import scipy.linalg.lapack as lapack
import xarray as xr

from . import beam
from .io import attrs

N_PER_NODE = 10
# local index of each variable within a node block
XI, ETA, VXI, VETA, AXI, AETA, M_, TH, N_, Q_ = range(10)


class ConvergenceError(RuntimeError):
    """Newton-Raphson did not converge; the message says at which step and residual."""


@dataclass(frozen=True)
class BeamModel:
    """Discrete beam: nodes, section properties and boundary conditions.

    Attributes
    ----------
    s : (n,) node arc lengths [m], uniform spacing, s[0] = 0
    rho_A, rho_I : (n,) mass [kg m-1] and rotary inertia [kg m] per unit length
    YA, YI : (n,) axial [N] and bending [N m2] stiffness
    clamped : bool, True for clamped at s = 0 and free at s = l; False for free-free
    """

    s: np.ndarray
    rho_A: np.ndarray
    rho_I: np.ndarray
    YA: np.ndarray
    YI: np.ndarray
    clamped: bool = False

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
    def from_sections(cls, length, n, area, second_moment, density, youngs_modulus, clamped=False):
        """Beam from section properties given as scalars or callables of s [m]."""
        s = np.linspace(0.0, float(length), int(n))

        def ev(v):
            return np.asarray(v(s) if callable(v) else np.broadcast_to(v, s.shape), float).copy()

        A, I, rho, Y = ev(area), ev(second_moment), ev(density), ev(youngs_modulus)
        return cls(s=s, rho_A=rho * A, rho_I=rho * I, YA=Y * A, YI=Y * I, clamped=clamped)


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
        st.M = _elastic_moment(model, st.theta)
        st.Q = -np.diff(st.M) / model.ds
        return st


def _wrap(angle):
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def _curvature(model: BeamModel, theta):
    """dtheta/ds at the nodes; 0 at free ends, mirrored ghost segment at a clamp."""
    kappa = np.zeros(model.n)
    kappa[1:-1] = np.diff(theta) / model.ds
    if model.clamped:
        kappa[0] = 2.0 * theta[0] / model.ds
    return kappa


def _elastic_moment(model, theta):
    M = beam.hookean_bending_moment(model.YI, _curvature(model, theta))
    M[-1] = 0.0
    if not model.clamped:
        M[0] = 0.0
    return M


class _Layout:
    """Index map of the unknown vector (node blocks of 10, the last node of 7)."""

    def __init__(self, n):
        self.n = n
        self.size = N_PER_NODE * n - 3
        base = N_PER_NODE * np.arange(n)
        self.node = {k: base + k for k in range(7)}
        self.seg = {k: base[:-1] + k for k in range(7, 10)}
        block = np.empty(self.size, dtype=int)
        local = np.empty(self.size, dtype=int)
        for k in range(7):
            block[self.node[k]] = np.arange(n)
            local[self.node[k]] = k
        for k in range(7, 10):
            block[self.seg[k]] = np.arange(n - 1)
            local[self.seg[k]] = k
        self.block, self.local = block, local
        # column groups: columns whose blocks differ by 3 or more share no residual row
        self.groups = [np.flatnonzero((block % 3 == b) & (local == k)) for b in range(3) for k in range(10)]
        self.groups = [g for g in self.groups if g.size]
        # sparsity pattern: row block within one of column block
        rows, cols = [], []
        for g in self.groups:
            for c in g:
                r = np.flatnonzero(np.abs(block - block[c]) <= 1)
                rows.append(r)
                cols.append(np.full(r.size, c))
        self.pattern_rows = np.concatenate(rows)
        self.pattern_cols = np.concatenate(cols)
        # which group perturbs each pattern entry
        group_of = np.empty(self.size, dtype=int)
        for gi, g in enumerate(self.groups):
            group_of[g] = gi
        self.pattern_group = group_of[self.pattern_cols]
        self.bandwidth = int(np.max(np.abs(self.pattern_rows - self.pattern_cols)))


class BandedJacobian:
    """A banded matrix in LAPACK ``gbtrf`` storage, factorised by LU with partial pivoting."""

    def __init__(self, rows, cols, vals, size, bandwidth):
        kl = ku = bandwidth
        self.kl, self.ku, self.size = kl, ku, size
        self.rows, self.cols, self.vals = rows, cols, vals
        ab = np.zeros((2 * kl + ku + 1, size))
        ab[kl + ku + rows - cols, cols] = vals
        lu, piv, info = lapack.dgbtrf(ab, kl, ku)
        if info > 0:
            raise np.linalg.LinAlgError(f"singular Jacobian: zero pivot in column {info - 1}")
        self._lu, self._piv = lu, piv

    def solve(self, rhs):
        x, info = lapack.dgbtrs(self._lu, self.kl, self.ku, rhs, self._piv)
        return x

    def toarray(self):
        out = np.zeros((self.size, self.size))
        out[self.rows, self.cols] = self.vals
        return out


class Stepper:
    """One backward-Euler step of the scaled beam system, solved by Newton-Raphson.

    Parameters
    ----------
    model : BeamModel
    dt : float
        Time step [s].
    jacobian : {"fast", "method"}
    fd_step : float
        Finite-difference perturbation of the scaled variables.
    tol : float
        Convergence: max |scaled residual| <= tol, or the Newton update below
        ``tol * (1 + max |scaled unknowns|)``.
    max_iter : int
    """

    def __init__(self, model: BeamModel, dt: float, jacobian="fast", fd_step=1e-7, tol=1e-10, max_iter=30):
        if jacobian not in ("fast", "method"):
            raise ValueError(f"jacobian must be 'fast' or 'method', not {jacobian!r}")
        if model.n < 3:
            raise ValueError("the beam needs at least 3 nodes")
        self.model, self.dt, self.jacobian = model, float(dt), jacobian
        self.fd_step, self.tol, self.max_iter = fd_step, tol, max_iter
        self.layout = _Layout(model.n)
        self._lu = None
        self.stats = {"residual_evaluations": 0, "jacobians": 0, "iterations": 0, "steps": 0}
        self._set_scales()

    # -- scaling (S25) ---------------------------------------------------------------------
    def _set_scales(self):
        m, dt, L = self.model, self.dt, self.layout
        ds = m.ds
        rA, rI = float(m.rho_A.max()), float(m.rho_I.max())
        force = rA * ds**2 / dt**2  # N* = dt^2 / (rho A ds^2) N
        moment = rI * ds / dt**2  # M* = dt^2 / (rho I ds) M
        var = np.empty(L.size)
        res = np.empty(L.size)
        for k, (vs, rs) in {
            XI: (ds, ds),
            ETA: (ds, ds),  # S24 -> S26
            VXI: (ds / dt, ds / dt),
            VETA: (ds / dt, ds / dt),  # S23
            AXI: (ds / dt**2, rA * ds / dt**2),
            AETA: (ds / dt**2, rA * ds / dt**2),  # S27, S28
            M_: (moment, moment),  # S31
        }.items():
            var[L.node[k]], res[L.node[k]] = vs, rs
        for k, (vs, rs) in {
            TH: (1.0, 1.0),  # S32
            N_: (force, force),  # S30
            Q_: (force, rI / dt**2),  # Q scaled as N; moment balance S29
        }.items():
            var[L.seg[k]], res[L.seg[k]] = vs, rs
        self.var_scale, self.res_scale = var, res

    # -- packing ---------------------------------------------------------------------------
    def pack(self, st: State) -> np.ndarray:
        L = self.layout
        x = np.empty(L.size)
        x[L.node[XI]], x[L.node[ETA]] = st.xi, st.eta
        x[L.node[VXI]], x[L.node[VETA]] = st.v[:, 0], st.v[:, 1]
        x[L.node[AXI]], x[L.node[AETA]] = st.a[:, 0], st.a[:, 1]
        x[L.node[M_]] = st.M
        x[L.seg[TH]], x[L.seg[N_]], x[L.seg[Q_]] = st.theta, st.N, st.Q
        return x / self.var_scale

    def unpack(self, xs: np.ndarray, omega=None) -> State:
        L = self.layout
        x = xs * self.var_scale
        v = np.stack([x[L.node[VXI]], x[L.node[VETA]]], axis=-1)
        a = np.stack([x[L.node[AXI]], x[L.node[AETA]]], axis=-1)
        return State(
            x[L.node[XI]],
            x[L.node[ETA]],
            v,
            a,
            x[L.node[M_]],
            x[L.seg[TH]],
            x[L.seg[N_]],
            x[L.seg[Q_]],
            omega if omega is not None else np.zeros(self.model.n - 1),
        )

    # -- residuals -------------------------------------------------------------------------
    def residual(self, xs: np.ndarray, old: State, loads: Loads) -> np.ndarray:
        """Scaled residual vector F(phi*) of one backward-Euler step (S26-S32)."""
        self.stats["residual_evaluations"] += 1
        m, dt, L = self.model, self.dt, self.layout
        ds = m.ds
        x = xs * self.var_scale
        xi, eta = x[L.node[XI]], x[L.node[ETA]]
        vx, vy = x[L.node[VXI]], x[L.node[VETA]]
        ax, ay = x[L.node[AXI]], x[L.node[AETA]]
        M = x[L.node[M_]]
        th, N, Q = x[L.seg[TH]], x[L.seg[N_]], x[L.seg[Q_]]

        r = np.empty(L.size)
        # S24, S23: backward Euler
        r[L.node[XI]] = xi - old.xi - dt * vx
        r[L.node[ETA]] = eta - old.eta - dt * vy
        r[L.node[VXI]] = vx - old.v[:, 0] - dt * ax
        r[L.node[VETA]] = vy - old.v[:, 1] - dt * ay

        # S10-S11 on node control volumes, internal force as the flux
        F = beam.internal_force(N, Q, th)
        Fext = np.zeros((m.n + 1, 2))
        Fext[1:-1] = F
        w = m.node_length
        dF = (Fext[1:] - Fext[:-1]) / w[:, None]
        acc = np.stack([ax, ay], axis=-1)
        fb = beam.force_balance_residual(m.rho_A, acc, dF, loads.f + loads.point_force / w[:, None])
        r[L.node[AXI]], r[L.node[AETA]] = fb[:, 0], fb[:, 1]

        # S21 with the muscle part of the internal moment
        kappa = _curvature(m, th)
        rm = M - (beam.hookean_bending_moment(m.YI, kappa) + loads.muscle_moment)
        rm[-1] = M[-1]
        if not m.clamped:
            rm[0] = M[0]
        r[L.node[M_]] = rm

        # S6 / S32 and S20, S22 / S30 on the segments
        dx = (ds + np.diff(xi)) / ds
        dy = np.diff(eta) / ds
        r[L.seg[TH]] = _wrap(th - beam.section_angle(dx, dy))
        r[L.seg[N_]] = N - beam.hookean_normal_force(m.midpoint(m.YA), beam.axial_strain(dx, dy))

        # S12 on the segments, theta_tt by backward Euler through the segment angular velocity
        theta_tt = (_wrap(th - old.theta) / dt - old.omega) / dt
        r[L.seg[Q_]] = beam.moment_balance_residual(m.midpoint(m.rho_I), theta_tt, np.diff(M) / ds, Q, loads.m)

        out = r / self.res_scale
        if m.clamped:  # the clamp replaces the force balance of node 0
            out[L.node[AXI][0]] = xi[0] / ds
            out[L.node[AETA][0]] = eta[0] / ds
        return out

    # -- Jacobians -------------------------------------------------------------------------
    def jacobian_method(self, xs, old, loads, F0=None):
        """Dense one-sided finite-difference Jacobian, every variable perturbed (the method's)."""
        F0 = self.residual(xs, old, loads) if F0 is None else F0
        J = np.empty((xs.size, xs.size))
        h = self.fd_step
        for c in range(xs.size):
            xp = xs.copy()
            xp[c] += h
            J[:, c] = (self.residual(xp, old, loads) - F0) / h
        self.stats["jacobians"] += 1
        return J

    def jacobian_fast(self, xs, old, loads, F0=None) -> BandedJacobian:
        """Banded finite-difference Jacobian by column grouping, LU-factorised."""
        L = self.layout
        F0 = self.residual(xs, old, loads) if F0 is None else F0
        h = self.fd_step
        diffs = np.empty((len(L.groups), xs.size))
        for gi, g in enumerate(L.groups):
            xp = xs.copy()
            xp[g] += h
            diffs[gi] = (self.residual(xp, old, loads) - F0) / h
        vals = diffs[L.pattern_group, L.pattern_rows]
        self.stats["jacobians"] += 1
        return BandedJacobian(L.pattern_rows, L.pattern_cols, vals, xs.size, L.bandwidth)

    # -- one step --------------------------------------------------------------------------
    def step(self, old: State, loads: Loads, t: float, step_index: int = -1) -> State:
        """Advance ``old`` by one time step to time ``t`` under ``loads``."""
        xs = self.pack(old)
        # predictor: keep velocity, acceleration and forces; move the shape on
        xs_phys = xs * self.var_scale
        L = self.layout
        xs_phys[L.node[XI]] += self.dt * old.v[:, 0]
        xs_phys[L.node[ETA]] += self.dt * old.v[:, 1]
        xs_phys[L.seg[TH]] += self.dt * old.omega
        xs = xs_phys / self.var_scale

        F = self.residual(xs, old, loads)
        res = np.max(np.abs(F))
        prev_step = None
        fresh = False
        converged = res <= self.tol
        it = 0
        while not converged and it < self.max_iter:
            it += 1
            if self.jacobian == "method":
                J = self.jacobian_method(xs, old, loads, F)
                dx = scipy.linalg.solve(J, -F, check_finite=False)
                fresh = True
            else:
                if self._lu is None:
                    self._lu = self.jacobian_fast(xs, old, loads, F)
                    fresh = True
                dx = self._lu.solve(-F)
            # full Newton steps; only a diverging update (non-finite, or growing the residual tenfold)
            # is refused: a stale factorisation is then refreshed, a fresh one backtracks
            lam = 1.0
            while True:
                x_try = xs + lam * dx
                F_try = self.residual(x_try, old, loads)
                res_try = np.max(np.abs(F_try))
                ok = np.isfinite(res_try) and (res_try < 10.0 * res or res_try <= self.tol)
                if ok:
                    break
                if not fresh:
                    break
                lam *= 0.5
                if lam < 1e-4:
                    break
            self.stats["iterations"] += 1
            if not ok:
                if not fresh:  # stale factorisation: refresh and try again from the same point
                    self._lu = None
                    prev_step = None
                    continue
                raise ConvergenceError(
                    f"Newton-Raphson stalled at step {step_index} (t = {t:.6g} s) after {it} iterations: "
                    f"max scaled residual {res:.3e}"
                )
            step_norm = lam * np.max(np.abs(dx))
            xs, F, res = x_try, F_try, res_try
            if self.jacobian == "fast" and prev_step is not None and step_norm > 0.2 * prev_step:
                self._lu = None  # slow contraction: refresh the factorisation next iteration
            fresh = False if self.jacobian == "fast" else True
            prev_step = step_norm
            scale = 1.0 + np.max(np.abs(xs))
            converged = res <= self.tol or (step_norm <= self.tol * scale and res <= 1e3 * self.tol * scale)
        if not converged:
            raise ConvergenceError(
                f"Newton-Raphson did not converge at step {step_index} (t = {t:.6g} s) after "
                f"{self.max_iter} iterations: max scaled residual {res:.3e}"
            )
        self.stats["steps"] += 1
        new = self.unpack(xs)
        new.omega = _wrap(new.theta - old.theta) / self.dt
        return new


def node_fields(model: BeamModel, st: State) -> dict:
    """Segment quantities carried to the nodes (free ends: N = Q = 0; theta extrapolated)."""
    n = model.n

    def to_nodes(a, end0, end1):
        out = np.empty(n)
        out[1:-1] = 0.5 * (a[1:] + a[:-1])
        out[0] = end0 if end0 is not None else 1.5 * a[0] - 0.5 * a[1]
        out[-1] = end1 if end1 is not None else 1.5 * a[-1] - 0.5 * a[-2]
        return out

    free0 = None if model.clamped else 0.0
    theta = to_nodes(st.theta, 0.0 if model.clamped else None, None)
    return {
        "theta": theta,
        "normal_force": to_nodes(st.N, free0, 0.0),
        "shear_force": to_nodes(st.Q, free0, 0.0),
        "bending_moment": st.M.copy(),
        "curvature": _curvature(model, st.theta),
    }


def energies(model: BeamModel, st: State) -> dict:
    """Kinetic and elastic energy [J] of a discrete state."""
    w = model.node_length
    ds = model.ds
    kinetic = 0.5 * np.sum(model.rho_A * w * np.sum(st.v**2, axis=-1)) + 0.5 * np.sum(
        model.midpoint(model.rho_I) * ds * st.omega**2
    )
    dx = (ds + np.diff(st.xi)) / ds
    dy = np.diff(st.eta) / ds
    elastic = beam.elastic_energy(
        model.midpoint(model.YA), beam.axial_strain(dx, dy), ds, model.YI, _curvature(model, st.theta), w
    )
    return {"kinetic": float(kinetic), "elastic": float(elastic)}


def simulate(
    model: BeamModel,
    loads: LoadFunction,
    t_end: float,
    dt: float,
    initial: State | None = None,
    save_every: int = 1,
    jacobian: str = "fast",
    t_start: float = 0.0,
    tol: float = 1e-10,
    progress: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """Integrate the beam from ``t_start`` to ``t_end`` with backward Euler (S23-S24).

    Parameters
    ----------
    model : BeamModel
    loads : callable t -> Loads
    t_end, dt : float
        End time and time step [s].
    initial : State, optional
        Initial state (default: at rest, undeformed).
    save_every : int
        Store every this many steps (the first and last are always stored).
    jacobian : {"fast", "method"}
    progress : callable, optional
        Called with a one-line progress message about every 5 % of the run.

    Returns
    -------
    xarray.Dataset
        Node fields over (time, s), the energy budget over time, and the run statistics.
    """
    stepper = Stepper(model, dt, jacobian=jacobian, tol=tol)
    state = initial if initial is not None else State.at_rest(model.n)
    n_steps = int(round((t_end - t_start) / dt))
    if n_steps < 1:
        raise ValueError(f"t_end - t_start = {t_end - t_start} s is shorter than one step of {dt} s")
    records = []
    work = 0.0
    e0 = energies(model, state)
    kappa_prev = _curvature(model, state.theta)
    w = model.node_length
    t0 = _time.process_time()

    def record(t, st, work_done):
        fields = node_fields(model, st)
        en = energies(model, st)
        records.append((t, st, fields, en, work_done))

    record(t_start, state, 0.0)
    last_report = -1
    for i in range(1, n_steps + 1):
        t = t_start + i * dt
        ld = loads(t)
        new = stepper.step(state, ld, t, i)
        # work of the external loads over the step, with the implicit (end-of-step) velocities
        kappa = _curvature(model, new.theta)
        power = (
            np.sum(np.sum((ld.f * w[:, None] + ld.point_force) * new.v, axis=-1))
            + np.sum(ld.m * new.omega * model.ds)
            + np.sum(ld.muscle_moment * (kappa - kappa_prev) / dt * w)
        )
        work += power * dt
        kappa_prev = kappa
        state = new
        if i % save_every == 0 or i == n_steps:
            record(t, state, work)
        if progress is not None and (20 * i) // n_steps != last_report:
            last_report = (20 * i) // n_steps
            progress(
                f"forward: step {i}/{n_steps} t = {t:.4g} s ({100 * i // n_steps} %), "
                f"{stepper.stats['iterations'] / i:.2f} Newton iterations per step"
            )
    cpu = _time.process_time() - t0
    return _to_dataset(model, records, e0, stepper, dt, cpu, jacobian)


def _to_dataset(model, records, e0, stepper, dt, cpu, jacobian) -> xr.Dataset:
    times = np.array([r[0] for r in records])
    states = [r[1] for r in records]
    fields = [r[2] for r in records]
    s = model.s
    centre = np.stack([np.stack([s + st.xi, st.eta], axis=-1) for st in states])
    vel = np.stack([st.v for st in states])
    acc = np.stack([st.a for st in states])
    comp = ["x", "y"]

    def stack(key):
        return np.stack([f[key] for f in fields])

    kinetic = np.array([r[3]["kinetic"] for r in records])
    elastic = np.array([r[3]["elastic"] for r in records])
    work = np.array([r[4] for r in records])
    ds_ = xr.Dataset(
        {
            "centreline": (("time", "s", "component"), centre, attrs("m", "centreline position", frame="world")),
            "velocity": (("time", "s", "component"), vel, attrs("m s-1", "centreline velocity", frame="world")),
            "acceleration": (("time", "s", "component"), acc, attrs("m s-2", "centreline acceleration", frame="world")),
            "theta": (("time", "s"), stack("theta"), attrs("1", "section angle (S6)")),
            "curvature": (("time", "s"), stack("curvature"), attrs("m-1", "dtheta/ds")),
            "normal_force": (
                ("time", "s"),
                stack("normal_force"),
                attrs("N", "normal force N, positive in compression"),
            ),
            "shear_force": (("time", "s"), stack("shear_force"), attrs("N", "shear force Q")),
            "bending_moment": (
                ("time", "s"),
                stack("bending_moment"),
                attrs("N m", "total bending moment M (elastic + muscle)"),
            ),
            "kinetic_energy": (("time",), kinetic, attrs("J", "kinetic energy of the beam")),
            "elastic_energy": (("time",), elastic, attrs("J", "elastic energy of the beam")),
            "external_work": (("time",), work, attrs("J", "work done by external loads and muscle since the start")),
            "theta_segment": (
                ("time", "s_segment"),
                np.stack([st.theta for st in states]),
                attrs("1", "segment angle"),
            ),
            "normal_force_segment": (
                ("time", "s_segment"),
                np.stack([st.N for st in states]),
                attrs("N", "segment normal force"),
            ),
            "shear_force_segment": (
                ("time", "s_segment"),
                np.stack([st.Q for st in states]),
                attrs("N", "segment shear force"),
            ),
            "angular_velocity_segment": (
                ("time", "s_segment"),
                np.stack([st.omega for st in states]),
                attrs("s-1", "segment angular velocity"),
            ),
        },
        coords={
            "time": ("time", times, attrs("s", "time")),
            "s": ("s", s, attrs("m", "arc length from s = 0")),
            "s_segment": ("s_segment", model.midpoint(s), attrs("m", "arc length of segment centres")),
            "component": ("component", comp),
        },
    )
    ds_["dissipated_energy"] = (
        ("time",),
        work - (kinetic - e0["kinetic"]) - (elastic - e0["elastic"]),
        attrs("J", "numerical dissipation of backward Euler: work - change of kinetic and elastic energy"),
    )
    ds_.attrs.update(
        {
            "time_step": dt,
            "jacobian": jacobian,
            "boundary_conditions": "clamped-free" if model.clamped else "free-free",
            "newton_iterations": int(stepper.stats["iterations"]),
            "residual_evaluations": int(stepper.stats["residual_evaluations"]),
            "jacobian_evaluations": int(stepper.stats["jacobians"]),
        }
    )
    ds_.attrs["cpu_seconds"] = float(cpu)  # informative; not deterministic, kept out of saved files by callers
    return ds_


def final_state(ds: xr.Dataset, model: BeamModel) -> State:
    """The State at the last time of a :func:`simulate` result, to continue a run from it."""
    last = ds.isel(time=-1)
    c = last.centreline.values
    return State(
        xi=c[:, 0] - model.s,
        eta=c[:, 1].copy(),
        v=last.velocity.values.copy(),
        a=last.acceleration.values.copy(),
        M=last.bending_moment.values.copy(),
        theta=last.theta_segment.values.copy(),
        N=last.normal_force_segment.values.copy(),
        Q=last.shear_force_segment.values.copy(),
        omega=last.angular_velocity_segment.values.copy(),
    )
