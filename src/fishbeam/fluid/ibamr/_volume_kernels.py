"""Compiled loops (numba) of the moving control volume (:mod:`fishbeam.fluid.ibamr.quadrature`,
:mod:`fishbeam.fluid.ibamr.controlvolume`) and of the offset surface
(:mod:`fishbeam.fluid.ibamr.surface`): the enclosed volume's Gauss points and weights, the
momentum sums over them, and each section's offset curve, with the arithmetic of the numpy
versions, operation for operation (the tests compare them). Compiled once per checkout and
cached next to this file (``cache=True``)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def cell_rule(rings, cells, rule, radial, sign, out):
    """Points and weights of :func:`fishbeam.fluid.ibamr.quadrature._cell_rule` for station cells
    ``cells`` that share one Gauss rule, written into ``out`` = (``points`` (q, 3), ``weights``
    (q,), ``station`` (q,)) in the order (cell, vertex, axial, radial, angular).

    ``rings`` = (``V`` (n + 1, m, 3), ``C`` (n + 1, 3)): the station cells' vertex rows and
    centres; ``rule`` = (``gs``, ``gr``, ``gp``, ``ws``, ``wr``, ``wp``): nodes and weights on [0, 1] along
    sigma, r and psi; ``radial`` = (``r0``, ``r1``) per cell, the radial zone; ``sign`` orients
    the Jacobian. ``station`` numbers each point's axial station, cell by cell (cell ``i`` of
    ``cells``, axial node ``a``: ``i * na + a``). Returns the Jacobians' (min, max)."""
    V, C = rings
    gs, gr, gp, ws, wr, wp = rule
    r0s, r1s = radial
    points, weights, station = out
    m = V.shape[1]
    na, nr, npsi = gs.size, gr.size, gp.size
    q = 0
    jmin, jmax = np.inf, -np.inf
    for i in range(cells.size):
        k = cells[i]
        r0, r1 = r0s[i], r1s[i]
        b0, b1, b2 = C[k + 1, 0] - C[k, 0], C[k + 1, 1] - C[k, 1], C[k + 1, 2] - C[k, 2]
        for j in range(m):
            jn = (j + 1) % m
            c = (V[k, j, 0] - C[k, 0], V[k, j, 1] - C[k, 1], V[k, j, 2] - C[k, 2])
            d = (
                (V[k + 1, j, 0] - C[k + 1, 0]) - c[0],
                (V[k + 1, j, 1] - C[k + 1, 1]) - c[1],
                (V[k + 1, j, 2] - C[k + 1, 2]) - c[2],
            )
            e = (V[k, jn, 0] - V[k, j, 0], V[k, jn, 1] - V[k, j, 1], V[k, jn, 2] - V[k, j, 2])
            f = (
                (V[k + 1, jn, 0] - V[k + 1, j, 0]) - e[0],
                (V[k + 1, jn, 1] - V[k + 1, j, 1]) - e[1],
                (V[k + 1, jn, 2] - V[k + 1, j, 2]) - e[2],
            )
            for a in range(na):
                sg = gs[a]
                cs0, cs1, cs2 = c[0] + sg * d[0], c[1] + sg * d[1], c[2] + sg * d[2]
                es0, es1, es2 = e[0] + sg * f[0], e[1] + sg * f[1], e[2] + sg * f[2]
                g0, g1, g2 = cs1 * es2 - cs2 * es1, cs2 * es0 - cs0 * es2, cs0 * es1 - cs1 * es0
                beta = b0 * g0 + b1 * g1 + b2 * g2
                delta = d[0] * g0 + d[1] * g1 + d[2] * g2
                phi = f[0] * g0 + f[1] * g1 + f[2] * g2
                a0, a1, a2 = C[k, 0] + sg * b0, C[k, 1] + sg * b1, C[k, 2] + sg * b2
                for ir in range(nr):
                    r = r0 + (r1 - r0) * gr[ir]
                    for ip in range(npsi):
                        psi = gp[ip]
                        J = ((r1 - r0) * r) * (beta + r * (delta + psi * phi)) * sign
                        jmin, jmax = min(jmin, J), max(jmax, J)
                        weights[q] = J * ((ws[a] * wr[ir]) * wp[ip])
                        points[q, 0] = a0 + r * (cs0 + psi * es0)
                        points[q, 1] = a1 + r * (cs1 + psi * es1)
                        points[q, 2] = a2 + r * (cs2 + psi * es2)
                        station[q] = i * na + a
                        q += 1
    return jmin, jmax


@njit(cache=True)
def enclosed_sums(quad, velocity, anchor, normal, rho, sizes):
    """Per segment the momentum (n_seg, 3) and the angular momentum about each point's station
    anchor ``anchor[s_index]`` (n_seg,) of ``rho u w`` at quadrature points, and per station the
    sum of ``rho u w x normal`` (n_station, 3), in one pass (see
    :func:`fishbeam.fluid.ibamr.controlvolume.enclosed_momentum`). ``quad`` = (``points``,
    ``weights``, ``segment``, ``s_index``), ``sizes`` = (``n_seg``, ``n_station``)."""
    points, weights, segment, s_index = quad
    n_seg, n_station = sizes
    P = np.zeros((n_seg, 3))
    L = np.zeros(n_seg)
    Q = np.zeros((n_station, 3))
    n0, n1, n2 = normal[0], normal[1], normal[2]
    for i in range(points.shape[0]):
        m0 = rho * velocity[i, 0] * weights[i]
        m1 = rho * velocity[i, 1] * weights[i]
        m2 = rho * velocity[i, 2] * weights[i]
        q0, q1, q2 = m1 * n2 - m2 * n1, m2 * n0 - m0 * n2, m0 * n1 - m1 * n0
        s, j = segment[i], s_index[i]
        P[s, 0] += m0
        P[s, 1] += m1
        P[s, 2] += m2
        L[s] += (
            (points[i, 0] - anchor[j, 0]) * q0 + (points[i, 1] - anchor[j, 1]) * q1 + (points[i, 2] - anchor[j, 2]) * q2
        )
        Q[j, 0] += q0
        Q[j, 1] += q1
        Q[j, 2] += q2
    return P, L, Q


@njit(cache=True)
def offset_samples(frames, rates, semi, sr, angles, offset):
    """The skin samples of :func:`fishbeam.fluid.ibamr.surface._offset_rings`, station by station:
    uniform in the ellipse angle, then uniform in the direction of the section's normal, each with
    its surface normal and its point at ``offset`` [m] along it.

    ``frames`` = (``c``, ``L``, ``D``, ``N``) (n, 3): centreline points, in-plane axes and the
    section planes' normals; ``rates`` = (``dc``, ``dL``, ``dD``, ``dN``) their derivatives in s;
    ``semi`` = (``w``, ``h``) (n,) semi-axes; ``sr`` (n,) arc lengths [m]; ``angles`` =
    (``ang`` (K,), ``psi_e`` (n, K)): the sampling angles and the normal's direction at the
    first kind of sample (numpy's arctan2, which differs from the C library's in the last bit).
    Returns ``values`` (n, 2K, 12): skin point, unit surface normal, in-plane normal and offset
    point, and the offset points' components along ``D`` and ``L`` about ``c`` (n, 2K) each,
    whose angle orders the curve.
    """
    c, L, D, N = frames
    dc, dL, dD, dN = rates
    w, h = semi
    ang, psi_e = angles
    n_st, K = sr.size, ang.size
    S = 2 * K
    values = np.empty((n_st, S, 12))
    along_d = np.empty((n_st, S))
    along_l = np.empty((n_st, S))
    cos_a, sin_a = np.empty(K), np.empty(K)  # the same at every station
    for k in range(K):
        cos_a[k], sin_a[k] = np.cos(ang[k]), np.sin(ang[k])
    for i in range(n_st):
        W, H = w[i], h[i]
        lo, hi = max(i - 1, 0), min(i + 1, n_st - 1)
        ds = sr[hi] - sr[lo]
        for j in range(S):
            k = j % K
            ca, sa = cos_a[k], sin_a[k]
            if j < K:
                a, b = W * ca, H * sa
                cs, sn = np.cos(psi_e[i, k]), np.sin(psi_e[i, k])
            else:  # the normal's direction is the angle itself
                p = np.sqrt((W * ca) ** 2 + (H * sa) ** 2)
                a = W**2 * ca / p if p > 0 else 0.0
                b = H**2 * sa / p if p > 0 else 0.0
                cs, sn = ca, sa
            # the rate of the section's support in the direction psi along the body (the taper)
            dp = (np.sqrt((w[hi] * cs) ** 2 + (h[hi] * sn) ** 2) - np.sqrt((w[lo] * cs) ** 2 + (h[lo] * sn) ** 2)) / ds
            n2 = (cs * L[i, 0] + sn * D[i, 0], cs * L[i, 1] + sn * D[i, 1], cs * L[i, 2] + sn * D[i, 2])
            r = (a * L[i, 0] + b * D[i, 0], a * L[i, 1] + b * D[i, 1], a * L[i, 2] + b * D[i, 2])
            numer = (
                (n2[0] * dc[i, 0] + n2[1] * dc[i, 1] + n2[2] * dc[i, 2])
                - cs * (r[0] * dL[i, 0] + r[1] * dL[i, 1] + r[2] * dL[i, 2])
                - sn * (r[0] * dD[i, 0] + r[1] * dD[i, 1] + r[2] * dD[i, 2])
                + dp
            )
            denom = (dc[i, 0] * N[i, 0] + dc[i, 1] * N[i, 1] + dc[i, 2] * N[i, 2]) - (
                r[0] * dN[i, 0] + r[1] * dN[i, 1] + r[2] * dN[i, 2]
            )
            tau = numer / denom
            nv = (n2[0] - tau * N[i, 0], n2[1] - tau * N[i, 1], n2[2] - tau * N[i, 2])
            norm = np.sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2])
            for q in range(3):
                unit = nv[q] / norm if norm > 0 else 0.0
                skin = c[i, q] + r[q]
                values[i, j, q] = skin
                values[i, j, 3 + q] = unit
                values[i, j, 6 + q] = n2[q]
                values[i, j, 9 + q] = skin + offset * unit
            rel = (values[i, j, 9] - c[i, 0], values[i, j, 10] - c[i, 1], values[i, j, 11] - c[i, 2])
            along_d[i, j] = rel[0] * D[i, 0] + rel[1] * D[i, 1] + rel[2] * D[i, 2]
            along_l[i, j] = rel[0] * L[i, 0] + rel[1] * L[i, 1] + rel[2] * L[i, 2]
    return values, along_d, along_l


@njit(cache=True)
def resample_curves(values, order, m):
    """Each station's closed curve of ``values`` (n, S, 12) taken in ``order`` (n, S), resampled
    to ``m`` points equally spaced in the arc length of its offset points (columns 9-11), the
    first on the first sample; searched in the stations' arc lengths laid end to end, as the
    numpy version did (the same sums, so the same rounding). Returns (n, m, 12)."""
    n_st, S = order.shape
    curve = np.empty((n_st, S + 1, 12))
    arc = np.empty((n_st, S + 1))
    for i in range(n_st):
        for j in range(S + 1):  # the last closes the curve
            src = order[i, j % S]
            for q in range(12):
                curve[i, j, q] = values[i, src, q]
        arc[i, 0] = 0.0
        for j in range(S):
            d0 = curve[i, j + 1, 9] - curve[i, j, 9]
            d1 = curve[i, j + 1, 10] - curve[i, j, 10]
            d2 = curve[i, j + 1, 11] - curve[i, j, 11]
            arc[i, j + 1] = arc[i, j] + np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    out = np.empty((n_st, m, 12))
    longest = 0.0
    for i in range(n_st):
        longest = max(longest, arc[i, S])
    spacing = 2 * longest + 1.0
    shifted = np.empty(S + 1)
    for i in range(n_st):
        shift = i * spacing
        for j in range(S + 1):
            shifted[j] = arc[i, j] + shift
        above = 0  # the shifted arc lengths up to the target: a sorted search to the right, by a
        # pointer that only moves on (the targets grow; numba's searchsorted costs seconds to compile)
        for j in range(m):
            target = j / m * arc[i, S]
            while above <= S and shifted[above] <= target + shift:
                above += 1
            k = min(max(above - 1, 0), S - 1)
            a0, a1 = arc[i, k], arc[i, k + 1]
            frac = (target - a0) / (a1 - a0) if a1 > a0 else 0.0
            for q in range(12):
                out[i, j, q] = curve[i, k, q] + frac * (curve[i, k + 1, q] - curve[i, k, q])
    return out
