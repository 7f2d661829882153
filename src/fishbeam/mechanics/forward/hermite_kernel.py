"""The Hermite elements' time loop in one compiled kernel: backward Euler (S23-S24), Newton with
the exact tangent and natural-monotonicity damping, the banded solve, the loads at each step."""

from __future__ import annotations

import numpy as np
from numba import njit

from fishbeam.mechanics.forward.hermite_assembly import assemble, energies, point_angle, point_fields
from fishbeam.mechanics.forward.hermite_band import band_back, band_factor
from fishbeam.mechanics.forward.hermite_model import KB


@njit(cache=True)
def apply_held(held, R, J, jac):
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
def newton_iterate(q, step, ld, elem, bc, opts):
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
        assemble(q, step, ld, elem, (R, J), full)
        apply_held(held, R, J, full)
        band_factor(J, perm)
        for d in range(n):
            R[d] = -R[d]
        band_back(J, perm, R, dq)
        size = scaled_max(dq, scale)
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
                assemble(q_try, step, ld, elem, (R, J), residual_only)
                apply_held(held, R, J, residual_only)
                for d in range(n):
                    R[d] = -R[d]
                band_back(J, perm, R, dbar)
                if scaled_max(dbar, scale) <= (1.0 - 0.5 * lam) * size:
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
def scaled_max(x, scale):
    out = 0.0
    for d in range(x.size):
        y = abs(x[d]) * scale[d]
        if not np.isfinite(y):
            return np.inf
        out = max(out, y)
    return out


@njit(cache=True)
def loads_at(factors_i, profiles, ld):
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
def advance(q, state, step, ld, elem):
    """After a converged step: velocity and acceleration (S23-S24), the angles' history at the
    bending points, and the power of the loads with end-of-step rates (as the finite volumes).
    ``state = (v, a, theta, omega, curvature)`` is updated in place. Returns the power [W]."""
    v, a, th, om, ka = state
    q0, v0, _, _, c0, s0, dt = step
    f_b, m_b, mu_b, tip = ld
    Sb, wb, YI = elem.S_bending, elem.w_bending, elem.YI
    ne, nb = YI.shape
    n = q.size
    for d in range(n):
        v[d] = (q[d] - q0[d]) / dt
        a[d] = (v[d] - v0[d]) / dt
    XP, YP, K2 = np.empty((ne, nb)), np.empty((ne, nb)), np.empty((ne, nb))
    point_fields(q, elem, XP, YP, K2)
    p = tip[0] * v[n - 4] + tip[1] * v[n - 3]
    for e in range(ne):
        o = 4 * e
        for g in range(nb):
            t_new = point_angle(th[e, g], c0[e, g], s0[e, g], XP[e, g], YP[e, g])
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
def record(out, k, now):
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
def time_loop(state, elem, loads, control, bc):
    """Backward-Euler steps, each solved by :func:`newton_iterate` from the old velocity's prediction.
    Returns (records, final state, Newton iterations, status: 0, or the step that did not
    converge)."""
    q, v, a, th, om, ka, work = state
    factors, fq, mq, muq, tipq = loads
    dt, save_every, tol, max_iter, offset, n_total = control
    YI = elem.YI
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
        kin, ela = energies(q, v, om, elem)
        record((out_q, out_v, out_a, out_om), 0, (q, v, a, om))
        out_e[0, 0], out_e[0, 1], out_e[0, 2], out_step[0] = 0.0, kin, ela, 0
        k_save = 1
    status = 0
    for i in range(n_steps):
        loads_at(factors[i], (fq, mq, muq, tipq), ld)
        for d in range(n):  # predictor: the old velocity carried over the step
            q0[d], v0[d] = q[d], v[d]
            q[d] += dt * v[d]
        its, ok = newton_iterate(q, step, ld, elem, bc, (tol, max_iter))
        iterations += its
        if not ok:
            status = i + 1
            break
        work += dt * advance(q, (v, a, th, om, ka), step, ld, elem)
        gi = offset + i + 1
        if gi % save_every == 0 or gi == n_total:
            kin, ela = energies(q, v, om, elem)
            record((out_q, out_v, out_a, out_om), k_save, (q, v, a, om))
            out_e[k_save, 0], out_e[k_save, 1], out_e[k_save, 2], out_step[k_save] = work, kin, ela, gi
            k_save += 1
    final = (q, v, a, th, om, ka, work)
    records = (out_q[:k_save], out_v[:k_save], out_a[:k_save], out_om[:k_save], out_e[:k_save], out_step[:k_save])
    return records, final, iterations, status
