"""The unknowns of one backward-Euler step, their S25 scaling and the residuals (S23-S32).

The physics comes from :mod:`fishbeam.mechanics.beam` (the same functions the inverse solver uses); this
module only arranges it on the staggered grid.
"""

from __future__ import annotations

import numpy as np

from fishbeam.mechanics import beam
from fishbeam.mechanics.forward.model import BeamModel, Loads, State

N_PER_NODE = 10
# local index of each variable within a node block
XI, ETA, VXI, VETA, AXI, AETA, M_, TH, N_, Q_ = range(10)


def wrap(angle):
    """Angle into (-pi, pi]."""
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


class Layout:
    """Index map of the unknown vector (node blocks of 10, the last node of 7), the column groups
    of the fast Jacobian and its sparsity pattern."""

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
        groups = [np.flatnonzero((block % 3 == b) & (local == k)) for b in range(3) for k in range(10)]
        self.groups = [g for g in groups if g.size]
        # sparsity pattern: row block within one of column block
        rows, cols = [], []
        for g in self.groups:
            for c in g:
                r = np.flatnonzero(np.abs(block - block[c]) <= 1)
                rows.append(r)
                cols.append(np.full(r.size, c))
        self.pattern_rows = np.concatenate(rows)
        self.pattern_cols = np.concatenate(cols)
        group_of = np.empty(self.size, dtype=int)  # which group perturbs each pattern entry
        for gi, g in enumerate(self.groups):
            group_of[g] = gi
        self.pattern_group = group_of[self.pattern_cols]
        self.bandwidth = int(np.max(np.abs(self.pattern_rows - self.pattern_cols)))


def scales(model: BeamModel, dt: float, layout: Layout):
    """Variable and residual scales of S25 (so that the scaled system's coefficients are ~1)."""
    ds = model.ds
    rA, rI = float(model.rho_A.max()), float(model.rho_I.max())
    force = rA * ds**2 / dt**2  # N* = dt^2 / (rho A ds^2) N
    moment = rI * ds / dt**2  # M* = dt^2 / (rho I ds) M
    var = np.empty(layout.size)
    res = np.empty(layout.size)
    node = {
        XI: (ds, ds),
        ETA: (ds, ds),  # S24 -> S26
        VXI: (ds / dt, ds / dt),
        VETA: (ds / dt, ds / dt),  # S23
        AXI: (ds / dt**2, rA * ds / dt**2),
        AETA: (ds / dt**2, rA * ds / dt**2),  # S27, S28
        M_: (moment, moment),  # S31
    }
    seg = {
        TH: (1.0, 1.0),  # S32
        N_: (force, force),  # S30
        Q_: (force, rI / dt**2),  # Q scaled as N; moment balance S29
    }
    for k, (vs, rs) in node.items():
        var[layout.node[k]], res[layout.node[k]] = vs, rs
    for k, (vs, rs) in seg.items():
        var[layout.seg[k]], res[layout.seg[k]] = vs, rs
    return var, res


def pack(layout: Layout, st: State) -> np.ndarray:
    """The unknown vector (physical units) of a state."""
    x = np.empty(layout.size)
    x[layout.node[XI]], x[layout.node[ETA]] = st.xi, st.eta
    x[layout.node[VXI]], x[layout.node[VETA]] = st.v[:, 0], st.v[:, 1]
    x[layout.node[AXI]], x[layout.node[AETA]] = st.a[:, 0], st.a[:, 1]
    x[layout.node[M_]] = st.M
    x[layout.seg[TH]], x[layout.seg[N_]], x[layout.seg[Q_]] = st.theta, st.N, st.Q
    return x


def unpack(layout: Layout, x: np.ndarray, omega) -> State:
    """The state of an unknown vector (physical units)."""
    v = np.stack([x[layout.node[VXI]], x[layout.node[VETA]]], axis=-1)
    a = np.stack([x[layout.node[AXI]], x[layout.node[AETA]]], axis=-1)
    return State(
        x[layout.node[XI]],
        x[layout.node[ETA]],
        v,
        a,
        x[layout.node[M_]],
        x[layout.seg[TH]],
        x[layout.seg[N_]],
        x[layout.seg[Q_]],
        omega,
    )


def residual(model: BeamModel, dt: float, layout: Layout, x: np.ndarray, old: State, loads: Loads) -> np.ndarray:
    """Residuals (physical units) of one backward-Euler step at unknowns ``x``, before scaling;
    the end condition's own rows (a clamp) come back separately as ``(index, value)`` pairs."""
    ds = model.ds
    L = layout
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
    Fext = np.zeros((model.n + 1, 2))
    Fext[1:-1] = F
    w = model.node_length
    dF = (Fext[1:] - Fext[:-1]) / w[:, None]
    acc = np.stack([ax, ay], axis=-1)
    fb = beam.force_balance_residual(model.rho_A, acc, dF, loads.f + loads.point_force / w[:, None])
    r[L.node[AXI]], r[L.node[AETA]] = fb[:, 0], fb[:, 1]

    # S21 with the muscle part of the internal moment; free tail, the start condition at s = 0
    constitutive = beam.hookean_bending_moment(model.YI, model.curvature(th)) + loads.muscle_moment
    rm = M - constitutive
    rm[-1] = M[-1]
    rm[0] = model.start.moment_residual(M[0], constitutive[0])
    r[L.node[M_]] = rm

    # S6 / S32 and S20, S22 / S30 on the segments
    dx = (ds + np.diff(xi)) / ds
    dy = np.diff(eta) / ds
    r[L.seg[TH]] = wrap(th - beam.section_angle(dx, dy))
    r[L.seg[N_]] = N - beam.hookean_normal_force(model.midpoint(model.YA), beam.axial_strain(dx, dy))

    # S12 on the segments, theta_tt by backward Euler through the segment angular velocity
    theta_tt = (wrap(th - old.theta) / dt - old.omega) / dt
    r[L.seg[Q_]] = beam.moment_balance_residual(model.midpoint(model.rho_I), theta_tt, np.diff(M) / ds, Q, loads.m)
    clamp = model.start.clamp_rows(xi[0], eta[0], ds)
    return r, (None if clamp is None else ((L.node[AXI][0], clamp[0]), (L.node[AETA][0], clamp[1])))
