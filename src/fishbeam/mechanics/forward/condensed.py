"""One backward-Euler step reduced to positions and normal forces: the same equations, fewer unknowns.

Of the 10 unknowns per node of :mod:`.residual`, the displacements (xi, eta) and the normal
force N are kept; every other unknown follows explicitly from the equations of the step:

* velocity and acceleration from backward Euler (S24, S23);
* the section angle from the tangent (S6 / S32), continued from the previous step's angle;
* the bending moment from the curvature and the muscle (S21 / S31), with the end conditions;
* the shear force from the segment moment balance (S12 / S29).

What remains is the force balance S10-S11 at the nodes (a clamped node's positions are fixed at
zero and its balance dropped) and the axial relation S20, S22 (S30) on the segments: 3 unknowns
per node instead of 10. N stays an unknown because the axial stiffness is large: with N
eliminated, a Newton step that rotates a segment stretches it to second order and the residual
jumps by the axial stiffness (measured: no convergence on the cantilever); as an unknown (a
mixed formulation, as in the full system) it converges in a few iterations. The Jacobian has
node-bandwidth 2 (the force balance at node j reaches the positions of j - 2 ... j + 2 through
the shear force), is built by finite differences over groups of columns that reach no common
residual (a greedy colouring of the exact pattern: 13 groups, whatever the node count) and
factorised by banded LU.
The fields are computed by the functions of :mod:`fishbeam.mechanics.beam`, as in :mod:`.residual`, so the
reduced and the full system have the same solution (tested to the Newton tolerance).
"""

from __future__ import annotations

import numpy as np

from fishbeam.mechanics import beam
from fishbeam.mechanics.forward.model import BeamModel, Loads, State
from fishbeam.mechanics.forward.newton import BandedJacobian, accept_update, not_converged, stalled
from fishbeam.mechanics.forward.residual import wrap


class CondensedStepper:
    """Newton-Raphson on the node positions and normal forces of one backward-Euler step (same interface as
    :class:`fishbeam.mechanics.forward.Stepper`).

    Unknowns ``xi, eta`` per node (a clamped node 0 excluded) scaled by ``ds`` and ``N`` per
    segment scaled as in S25, interleaved node by node; residuals the force balances scaled by
    ``max(rho A) ds / dt^2`` and the axial relation by the S25 force scale. Step policy: the
    factorisation is kept across iterations and steps; an update that diverges is refused and
    the factorisation refreshed (with a fresh one, the step is halved); a contraction slower
    than ``refresh_ratio`` refreshes it for the next iteration (a Jacobian costs one residual per column group, 13).
    """

    def __init__(self, model: BeamModel, dt: float, fd_step=1e-7, tol=1e-10, max_iter=30, refresh_ratio=0.5):
        if model.n < 3:
            raise ValueError("the beam needs at least 3 nodes")
        self.model, self.dt = model, float(dt)
        self.fd_step, self.tol, self.max_iter, self.refresh_ratio = fd_step, tol, max_iter, refresh_ratio
        self.jacobian = "reduced"
        n = model.n
        self.first = 1 if model.clamped else 0
        # unknowns interleaved per node: xi, eta (nodes first .. n-1), N (segments 0 .. n-2)
        node_of, kind_of = [], []
        for j in range(n):
            if j >= self.first:
                node_of += [j, j]
                kind_of += [0, 1]
            if j < n - 1:
                node_of.append(j)
                kind_of.append(2)
        node_of, kind_of = np.array(node_of), np.array(kind_of)
        self.size = node_of.size
        self.i_xi, self.i_eta, self.i_N = (np.flatnonzero(kind_of == k) for k in range(3))
        self.i_pos = np.stack([self.i_xi, self.i_eta], axis=-1)  # (nodes, 2)
        ds, rA = model.ds, float(model.rho_A.max())
        self.x_scale = ds
        self.force_scale = rA * ds**2 / self.dt**2  # S25: N* = dt^2 / (rho A ds^2) N
        self.r_scale = rA * ds / self.dt**2  # force balance per unit length
        self.var_scale = np.where(kind_of == 2, self.force_scale, self.x_scale)
        self.res_scale = np.where(kind_of == 2, self.force_scale, self.r_scale)
        # residual rows in the same order: force balance x, y at the nodes, axial relation on the
        # segments. What each unknown reaches: a position at node j the force balances of nodes
        # j - 2 ... j + 2 (through the shear force) and the axial relations of segments j - 1, j;
        # the normal force of segment j the balances of nodes j, j + 1 and its own relation.
        balance = kind_of < 2
        footprint = []
        for c in range(self.size):
            j = node_of[c]
            if kind_of[c] < 2:
                reach = (balance & (np.abs(node_of - j) <= 2)) | (~balance & ((node_of == j - 1) | (node_of == j)))
            else:
                reach = (balance & ((node_of == j) | (node_of == j + 1))) | (~balance & (node_of == j))
            footprint.append(np.flatnonzero(reach))
        # column groups that share no row (greedy colouring): one residual evaluation per group
        covered, groups = [], []
        for c, rows in enumerate(footprint):
            for gi, cov in enumerate(covered):
                if not cov[rows].any():
                    cov[rows] = True
                    groups[gi].append(c)
                    break
            else:
                cov = np.zeros(self.size, bool)
                cov[rows] = True
                covered.append(cov)
                groups.append([c])
        self.groups = [np.array(g) for g in groups]
        group_of = np.empty(self.size, int)
        for gi, g in enumerate(self.groups):
            group_of[g] = gi
        self.pattern_rows = np.concatenate(footprint)
        self.pattern_cols = np.concatenate([np.full(r.size, c) for c, r in enumerate(footprint)])
        self.pattern_group = group_of[self.pattern_cols]
        self.bandwidth = int(np.max(np.abs(self.pattern_rows - self.pattern_cols)))
        self._pos_flat = self.i_pos.ravel()
        self._n_floor = 1e3 * np.finfo(float).eps * float(model.YA.max()) / self.force_scale
        self._w = model.node_length
        self._rho_I_seg = model.midpoint(model.rho_I)
        self._YA_seg = model.midpoint(model.YA)
        self._inv_w = 1.0 / self._w[:, None]
        self._inv_dt2, self._inv_ds = 1.0 / self.dt**2, 1.0 / model.ds
        self._rho_I_dt2 = self._rho_I_seg / self.dt**2
        self._inv_res_scale = 1.0 / self.res_scale
        self._pos = np.zeros((n, 2))
        self._flux = np.zeros((n + 1, 2))  # internal force at the volume faces (zero at the free ends)
        self._ctx_for, self._ctx = None, None
        self._lu = None
        self._last, self._history = None, []
        self.stats = {"residual_evaluations": 0, "jacobians": 0, "iterations": 0, "steps": 0}

    # -- the reduced system ----------------------------------------------------------------
    def _context(self, old: State, loads: Loads):
        """What the residual needs of the step's start and loads, computed once per step."""
        if self._ctx_for is None or self._ctx_for[0] is not old or self._ctx_for[1] is not loads:
            base = np.stack([old.xi, old.eta], axis=-1) + self.dt * old.v  # x + dt v_old
            f_ext = loads.f + loads.point_force / self._w[:, None]
            self._ctx = (base, old.theta, self.dt * old.omega, f_ext, loads.muscle_moment, loads.m)
            self._ctx_for = (old, loads)
        return self._ctx

    def fields(self, pos, N, old: State, loads: Loads) -> dict:
        """Every field of the step given the node displacements ``pos`` (n, 2) and the normal
        forces ``N`` (n - 1,) [SI]."""
        m = self.model
        base, th_old, th_step, f_ext, muscle, m_seg = self._context(old, loads)
        a = (pos - base) * self._inv_dt2  # S24 and S23: v = (x - x_old) / dt, a = (v - v_old) / dt
        d = (pos[1:] - pos[:-1]) * self._inv_ds
        dx, dy = d[:, 0] + 1.0, d[:, 1]
        turn = wrap(beam.section_angle(dx, dy) - th_old)  # S6, continued from the last step
        theta = th_old + turn
        M = beam.hookean_bending_moment(m.YI, m.curvature(theta)) + muscle  # S21
        M[0] = m.start.end_moment(M[0])
        M[-1] = 0.0
        # S12, rho I theta_tt + dM/ds + Q = m, with theta_tt = (turn / dt - omega_old) / dt
        Q = m_seg - self._rho_I_dt2 * (turn - th_step) - (M[1:] - M[:-1]) * self._inv_ds
        axial = N - beam.hookean_normal_force(self._YA_seg, beam.axial_strain(dx, dy))  # S20, S22
        return {"a": a, "theta": theta, "M": M, "Q": Q, "axial": axial, "f_ext": f_ext}

    def _unknowns(self, xs):
        x = xs * self.var_scale
        pos = self._pos  # a clamped node 0 stays at zero
        pos[self.first :] = x[self.i_pos]
        return pos, x[self.i_N]

    def residual(self, xs, old: State, loads: Loads) -> np.ndarray:
        """Scaled residuals: force balances (S10-S11) and the axial relation (S20, S22)."""
        self.stats["residual_evaluations"] += 1
        pos, N = self._unknowns(xs)
        f = self.fields(pos, N, old, loads)
        flux = self._flux
        flux[1:-1] = beam.internal_force(N, f["Q"], f["theta"])
        dF = (flux[1:] - flux[:-1]) * self._inv_w
        rb = beam.force_balance_residual(self.model.rho_A, f["a"], dF, f["f_ext"])
        out = np.empty(self.size)
        out[self.i_pos] = rb[self.first :]
        out[self.i_N] = f["axial"]
        out *= self._inv_res_scale
        return out

    def jacobian_fast(self, xs, old, loads, F0=None) -> BandedJacobian:
        """Banded finite-difference Jacobian of the reduced system (one residual per column group), LU-factorised."""
        F0 = self.residual(xs, old, loads) if F0 is None else F0
        h = self.fd_step
        diffs = np.empty((len(self.groups), xs.size))
        for gi, g in enumerate(self.groups):
            xp = xs.copy()
            xp[g] += h
            diffs[gi] = (self.residual(xp, old, loads) - F0) / h
        self.stats["jacobians"] += 1
        vals = diffs[self.pattern_group, self.pattern_rows]
        return BandedJacobian(self.pattern_rows, self.pattern_cols, vals, xs.size, self.bandwidth)

    # -- one step --------------------------------------------------------------------------
    def _thresholds(self, xs):
        """Per-unknown convergence thresholds at ``xs``: ``tol`` relative to the largest scaled
        position for the positions; for the normal forces ``tol`` relative to the largest, or N's
        own round-off ``1e3 eps max(Y A)`` (the axial stiffness puts the residual's round-off
        floor far above ``tol``), whichever is larger."""
        out = np.empty(self.size)
        out[self._pos_flat] = self.tol * (1.0 + np.abs(xs[self._pos_flat]).max())
        if self.i_N.size:
            out[self.i_N] = max(self.tol * (1.0 + np.abs(xs[self.i_N]).max()), self._n_floor)
        return out

    def _update_converged(self, err, thresholds):
        """Converged when every estimated error ``err`` is below its threshold."""
        return bool(np.all(np.abs(err) <= thresholds))

    def pack(self, st: State) -> np.ndarray:
        x = np.empty(self.size)
        x[self.i_xi], x[self.i_eta], x[self.i_N] = st.xi[self.first :], st.eta[self.first :], st.N
        return x / self.var_scale

    def _predict(self, old: State) -> np.ndarray:
        """Quadratic extrapolation of this run's last three solutions (fewer: the motion of
        ``old`` continued, ``x + dt v + dt^2 a``, forces kept)."""
        h = self._history if old is self._last else []
        if len(h) == 3:
            return 3.0 * h[-1] - 3.0 * h[-2] + h[-3]
        guess = State(
            old.xi + self.dt * old.v[:, 0] + self.dt**2 * old.a[:, 0],
            old.eta + self.dt * old.v[:, 1] + self.dt**2 * old.a[:, 1],
            old.v,
            old.a,
            old.M,
            old.theta,
            old.N,
            old.Q,
            old.omega,
        )
        return self.pack(guess)

    def step(self, old: State, loads: Loads, t: float, step_index: int = -1) -> State:
        """Advance ``old`` by one time step to time ``t`` under ``loads``."""
        if old is not self._last:
            self._history = []
        xs = self._predict(old)
        thresholds = self._thresholds(xs)  # the step's scale: a relative tolerance need not follow each iterate
        F = self.residual(xs, old, loads)
        res = np.max(np.abs(F))
        converged = res <= self.tol
        it, prev = 0, None
        while not converged:
            if it == self.max_iter:
                raise not_converged(step_index, t, self.max_iter, res)
            it += 1
            fresh = self._lu is None
            if fresh:
                self._lu = self.jacobian_fast(xs, old, loads, F)
            dx = self._lu.solve(-F)
            self.stats["iterations"] += 1
            update = accept_update(lambda x: self.residual(x, old, loads), xs, dx, res, self.tol, backtrack=fresh)
            if update is None:
                if fresh:
                    raise stalled(step_index, t, it, res)
                self._lu, prev = None, None
                continue
            previous = xs
            xs, F, res, step_norm = update
            # the distance to the solution of a contracting iteration is at most
            # rate / (1 - rate) times the last update (Hairer and Wanner's stopping rule)
            rate = step_norm / prev if prev else None
            factor = rate / (1.0 - rate) if rate is not None and rate < 0.9 else 1.0
            converged = res <= self.tol or self._update_converged(factor * (xs - previous), thresholds)
            if not converged and prev is not None and step_norm > self.refresh_ratio * prev:
                self._lu = None  # slow contraction: a fresh Jacobian for the next iteration
            prev = step_norm
        self.stats["steps"] += 1
        pos, N = self._unknowns(xs)
        f = self.fields(pos, N, old, loads)
        xi, eta = pos[:, 0].copy(), pos[:, 1].copy()  # out of the reused buffer
        v = np.stack([(xi - old.xi) / self.dt, (eta - old.eta) / self.dt], axis=-1)
        new = State(xi, eta, v, f["a"], f["M"], f["theta"], N, f["Q"], wrap(f["theta"] - old.theta) / self.dt)
        self._history = (self._history + [xs])[-3:]
        self._last = new
        return new
