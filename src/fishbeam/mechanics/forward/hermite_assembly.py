"""The Hermite elements' residual and tangent (the weak form of S10-S12 with S20-S22 from
:mod:`fishbeam.mechanics.beam`, compiled by numba), and the fields and energies at the points."""

from __future__ import annotations

import numpy as np
from numba import njit

from fishbeam.mechanics import beam
from fishbeam.mechanics.forward.hermite_model import FAST, KB

# the beam's equations, compiled for the kernel (the same functions the finite volumes call)
_axial_strain = njit(cache=True)(beam.axial_strain)
_normal_force = njit(cache=True)(beam.hookean_normal_force)
_bending_moment = njit(cache=True)(beam.hookean_bending_moment)
_section_angle = njit(cache=True)(beam.section_angle)


@njit(cache=True)
def point_angle(theta_old, c, s, xp, yp):
    """Section angle at a point with tangent (x', y'), continuous from its previous value
    ``theta_old`` whose cosine and sine are ``c`` and ``s`` (S6, unwrapped)."""
    return theta_old + _section_angle(c * xp + s * yp, c * yp - s * xp)


@njit(cache=True)
def slope_at(q, o, dS):
    """(x', y') at a point of the element whose unknowns start at ``q[o]``."""
    xp = 0.0
    yp = 0.0
    for a in range(4):
        xp += dS[a] * q[o + 2 * a]
        yp += dS[a] * q[o + 2 * a + 1]
    return xp, yp


@njit(cache=True)
def derivatives_at(q, o, dS, d2S):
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
def assemble(q, step, loads_now, elem, out, jac):
    """Residual R (n_dofs) of one backward-Euler step and, with ``jac``, its tangent J in band
    storage (n_dofs, 3 KB + 1: J[i, j - i + KB] holds column j, the last KB columns stay 0).
    ``out = (R, J)``; ``step = (q_old, v_old, theta_old, omega_old, cos theta_old, sin
    theta_old, dt)``, the angles at the bending points."""
    q0, v0, th0, om0, c0, s0, dt = step
    f_b, m_b, mu_b, tip = loads_now
    dSa, wa, Sb, dSb, d2Sb = elem.dS_axial, elem.w_axial, elem.S_bending, elem.dS_bending, elem.d2S_bending
    wb, YA, YI, rI, Me = elem.w_bending, elem.YA, elem.YI, elem.rho_I, elem.mass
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
            xp, yp = slope_at(q, o, dSa[g])
            nr = np.hypot(xp, yp)
            N = _normal_force(YA[e, g], _axial_strain(xp, yp))
            w = wa[g]
            tx, ty = xp / nr, yp / nr
            for a in range(4):
                Re[2 * a] -= N * w * tx * dSa[g, a]
                Re[2 * a + 1] -= N * w * ty * dSa[g, a]
            if jac:
                k0 = YA[e, g] * w
                k1 = -N * w / nr
                h00 = k0 * tx * tx + k1 * (1.0 - tx * tx)
                h01 = (k0 - k1) * tx * ty
                h11 = k0 * ty * ty + k1 * (1.0 - ty * ty)
                for a in range(4):
                    for b in range(4):
                        sab = dSa[g, a] * dSa[g, b]
                        Ke[2 * a, 2 * b] += h00 * sab
                        Ke[2 * a, 2 * b + 1] += h01 * sab
                        Ke[2 * a + 1, 2 * b] += h01 * sab
                        Ke[2 * a + 1, 2 * b + 1] += h11 * sab
        # bending -M d(theta') (S21), rotary inertia and distributed moment (rho I theta_tt - m)
        # d(theta) (S12), distributed force -f . dr; on z = (x', y', x'', y'')
        for g in range(wb.size):
            xp, yp, xpp, ypp = derivatives_at(q, o, dSb[g], d2Sb[g])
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
            th = point_angle(th0[e, g], c0[e, g], s0[e, g], xp, yp)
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
def point_fields(q, elem, XP, YP, K):
    """x', y' and the curvature at the bending points (each (ne, nb)), written into XP, YP, K."""
    dSb, d2Sb, YI = elem.dS_bending, elem.d2S_bending, elem.YI
    ne, nb = YI.shape
    for e in range(ne):
        o = 4 * e
        for g in range(nb):
            xp, yp, xpp, ypp = derivatives_at(q, o, dSb[g], d2Sb[g])
            XP[e, g], YP[e, g] = xp, yp
            K[e, g] = (xp * ypp - yp * xpp) / (xp * xp + yp * yp)


@njit(cache=True)
def energies(q, v, omega, elem):
    """(kinetic, elastic) energy [J] (S20-S21; rotary inertia included)."""
    dSa, wa, wb, YA, YI, rI, Me = elem.dS_axial, elem.w_axial, elem.w_bending, elem.YA, elem.YI, elem.rho_I, elem.mass
    ne, nb = YI.shape
    kin = 0.0
    ela = 0.0
    XP, YP, K = np.empty((ne, nb)), np.empty((ne, nb)), np.empty((ne, nb))
    point_fields(q, elem, XP, YP, K)
    for e in range(ne):
        o = 4 * e
        for a in range(4):
            for b in range(4):
                for c in range(2):
                    kin += 0.5 * Me[e, a, b] * v[o + 2 * a + c] * v[o + 2 * b + c]
        for g in range(wa.size):
            xp, yp = slope_at(q, o, dSa[g])
            eps = _axial_strain(xp, yp)
            ela += 0.5 * YA[e, g] * eps * eps * wa[g]
        for g in range(nb):
            ela += 0.5 * YI[e, g] * K[e, g] ** 2 * wb[g]
            kin += 0.5 * rI[e, g] * omega[e, g] ** 2 * wb[g]
    return kin, ela
