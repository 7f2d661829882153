"""One backward-Euler step solved by Newton-Raphson (S33): Jacobians and the step policy."""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.linalg.lapack as lapack

from fishbeam.mechanics.forward import residual as res_
from fishbeam.mechanics.forward.model import BeamModel, Loads, State
from fishbeam.mechanics.forward.residual import ETA, TH, XI, Layout


class ConvergenceError(RuntimeError):
    """Newton-Raphson did not converge; the message says at which step and residual."""


def accept_update(residual, xs, dx, res, tol, backtrack):
    """``(x, F, res, step)`` of the first acceptable Newton update along ``dx``, or None.

    Acceptable: finite and the residual grows less than tenfold (or meets ``tol``). With
    ``backtrack`` (a fresh Jacobian) the step is halved until acceptable. ``residual(x)`` gives
    the scaled residual vector; ``res`` is the max norm of the current one."""
    lam = 1.0
    while True:
        x_try = xs + lam * dx
        F_try = residual(x_try)
        res_try = np.max(np.abs(F_try))
        if np.isfinite(res_try) and (res_try < 10.0 * res or res_try <= tol):
            return x_try, F_try, res_try, lam * np.max(np.abs(dx))
        lam *= 0.5
        if not backtrack or lam < 1e-4:
            return None


def not_converged(step_index, t, iterations, res):
    return ConvergenceError(
        f"Newton-Raphson did not converge at step {step_index} (t = {t:.6g} s) after "
        f"{iterations} iterations: max scaled residual {res:.3e}"
    )


def stalled(step_index, t, iterations, res):
    return ConvergenceError(
        f"Newton-Raphson stalled at step {step_index} (t = {t:.6g} s) after {iterations} "
        f"iterations: max scaled residual {res:.3e}"
    )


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
        Convergence: ``max |scaled residual| <= tol``, or the Newton update below
        ``tol * (1 + max |scaled unknowns|)``.
    max_iter : int

    Notes
    -----
    Step policy (``"fast"``): full Newton steps with a factorisation kept across iterations and
    time steps; an update that diverges (non-finite, or a residual ten times larger) is refused,
    which refreshes a stale factorisation or, with a fresh one, backtracks; a slow contraction
    (an update more than 0.2 of the previous one) refreshes it for the next iteration.
    """

    def __init__(self, model: BeamModel, dt: float, jacobian="fast", fd_step=1e-7, tol=1e-10, max_iter=30):
        if jacobian not in ("fast", "method"):
            raise ValueError(f"jacobian must be 'fast' or 'method', not {jacobian!r}")
        if model.n < 3:
            raise ValueError("the beam needs at least 3 nodes")
        self.model, self.dt, self.jacobian = model, float(dt), jacobian
        self.fd_step, self.tol, self.max_iter = fd_step, tol, max_iter
        self.layout = Layout(model.n)
        self._lu = None
        self.stats = {"residual_evaluations": 0, "jacobians": 0, "iterations": 0, "steps": 0}
        self.var_scale, self.res_scale = res_.scales(model, self.dt, self.layout)

    # -- the scaled system -----------------------------------------------------------------
    def pack(self, st: State) -> np.ndarray:
        return res_.pack(self.layout, st) / self.var_scale

    def unpack(self, xs: np.ndarray, omega=None) -> State:
        return res_.unpack(self.layout, xs * self.var_scale, omega if omega is not None else np.zeros(self.model.n - 1))

    def residual(self, xs: np.ndarray, old: State, loads: Loads) -> np.ndarray:
        """Scaled residual vector F(phi*) of one backward-Euler step (S26-S32)."""
        self.stats["residual_evaluations"] += 1
        r, clamp = res_.residual(self.model, self.dt, self.layout, xs * self.var_scale, old, loads)
        out = r / self.res_scale
        for index, value in clamp or ():  # the clamp replaces the force balance of node 0
            out[index] = value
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

    def _newton_direction(self, xs, old, loads, F):
        """The Newton update and whether its Jacobian was made at ``xs`` (fresh)."""
        if self.jacobian == "method":
            J = self.jacobian_method(xs, old, loads, F)
            return scipy.linalg.solve(J, -F, check_finite=False), True
        fresh = self._lu is None
        if fresh:
            self._lu = self.jacobian_fast(xs, old, loads, F)
        return self._lu.solve(-F), fresh

    def _accept(self, xs, dx, old, loads, res, backtrack):
        """See :func:`accept_update`."""
        return accept_update(lambda x: self.residual(x, old, loads), xs, dx, res, self.tol, backtrack)

    def _predict(self, old: State) -> np.ndarray:
        """Starting point: velocity, acceleration and forces kept; the shape moved on."""
        x = self.pack(old) * self.var_scale
        L = self.layout
        x[L.node[XI]] += self.dt * old.v[:, 0]
        x[L.node[ETA]] += self.dt * old.v[:, 1]
        x[L.seg[TH]] += self.dt * old.omega
        return x / self.var_scale

    # -- one step --------------------------------------------------------------------------
    def step(self, old: State, loads: Loads, t: float, step_index: int = -1) -> State:
        """Advance ``old`` by one time step to time ``t`` under ``loads``."""
        xs = self._predict(old)
        F = self.residual(xs, old, loads)
        res = np.max(np.abs(F))
        converged = res <= self.tol
        it, prev_step = 0, None
        while not converged:
            if it == self.max_iter:
                raise not_converged(step_index, t, self.max_iter, res)
            it += 1
            dx, fresh = self._newton_direction(xs, old, loads, F)
            update = self._accept(xs, dx, old, loads, res, backtrack=fresh)
            self.stats["iterations"] += 1
            if update is None:
                if fresh:
                    raise stalled(step_index, t, it, res)
                self._lu, prev_step = None, None  # stale factorisation: refresh, retry from the same point
                continue
            xs, F, res, step_norm = update
            if self.jacobian == "fast" and prev_step is not None and step_norm > 0.2 * prev_step:
                self._lu = None  # slow contraction: refresh the factorisation next iteration
            prev_step = step_norm
            scale = 1.0 + np.max(np.abs(xs))
            converged = res <= self.tol or (step_norm <= self.tol * scale and res <= 1e3 * self.tol * scale)
        self.stats["steps"] += 1
        new = self.unpack(xs)
        new.omega = res_.wrap(new.theta - old.theta) / self.dt
        return new
