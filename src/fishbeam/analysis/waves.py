"""Waves along the body: the tail-beat frequency, wavelength, wave speed, phase and the
travelling index of a field u(t, s) (curvature, bending moment, muscle moment).

Every descriptor is read from the field's first harmonic at the beat frequency ``f``: the
least-squares fit ``u(t, s) ~ c(s) + Re[Z(s) exp(2 pi i f t)]`` over the record. The frequency is
the one whose first harmonic explains most of the variance of the tail beat, the lateral
displacement of the tail tip in the head frame (a grid over the frequencies a record of
duration ``T`` resolves, from ``1 / T`` to a quarter of the sampling rate, refined by a bounded
scalar search). For a record of a periodic motion this is exact whatever its length in beats,
where a periodogram's peak is only as fine as ``1 / T`` and the analytic signal of a Hilbert
transform is biased at the ends of a record of a beat or two (the bundled larva has 1.2).

- phase ``phi(s) = arg Z(s)``: a wave ``cos(2 pi f t - k s)`` has ``Z = exp(-i k s)``; the
  wavenumber is ``k = -dphi/ds``, taken as the slope of the unwrapped phase fitted by least
  squares with weights ``|Z|^2`` (trapezoidal in s); wavelength ``2 pi / k``, wave speed
  ``c = 2 pi f / k`` (positive: from head to tail).
- travelling index (Feeny 2008, "A complex orthogonal decomposition for wave motion
  analysis", J. Sound Vib. 310: 77-90): the reciprocal of the condition number of the matrix
  whose columns are the real and imaginary parts of the complex mode, here ``Z(s)`` weighted by
  the trapezoidal rule in s: 1 for a pure travelling wave over whole wavelengths, 0 for a
  standing wave. For a field of one frequency, ``Z`` is exactly the first complex orthogonal
  mode (the analytic signal is ``Z exp(i w t)``, its covariance ``Z Z^H`` of rank one).
  A mixture ``a cos(w t - k s) + b cos(w t + k s)`` over whole wavelengths has the index
  ``|a - b| / |a + b|`` (for a, b >= 0; in general the smaller of the two over the larger).
- phase lag of a field behind another along the body: ``arg(Z_a conj(Z_b)) / (2 pi)`` in cycles,
  in (-0.5, 0.5]; positive when ``a`` leads ``b``.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

from fishbeam.errors import InputError

GRID_PER_RESOLUTION = 20  # frequency grid points per 1 / T


def _design(t, f):
    w = 2 * np.pi * np.asarray(f, float)[..., None] * t
    return np.stack([np.ones_like(w), np.cos(w), np.sin(w)], axis=-1)  # (..., nt, 3)


def _explained(t, u, f):
    """Sum of squares of ``u`` (nt, ns) about its mean explained by the first harmonic at ``f`` (nf,).

    The least-squares fit's normal equations ``G c = b`` with the design ``[1, cos w t, sin w t]``
    formed from the cosines and sines themselves (``G``'s six sums, ``b``'s three), not from the
    stacked design: the frequency search evaluates a few thousand frequencies per record."""
    w = 2 * np.pi * np.asarray(f, float)[:, None] * (t - t.mean())  # (nf, nt)
    C, S = np.cos(w), np.sin(w)
    G = np.empty((w.shape[0], 3, 3))
    G[:, 0, 0] = t.size
    G[:, 0, 1] = G[:, 1, 0] = C.sum(1)
    G[:, 0, 2] = G[:, 2, 0] = S.sum(1)
    G[:, 1, 1] = np.einsum("ft,ft->f", C, C)
    G[:, 1, 2] = G[:, 2, 1] = np.einsum("ft,ft->f", C, S)
    G[:, 2, 2] = np.einsum("ft,ft->f", S, S)
    b = np.stack([np.broadcast_to(u.sum(0), (w.shape[0], u.shape[1])), C @ u, S @ u], axis=1)  # (nf, 3, ns)
    coef = np.linalg.solve(G, b)
    return np.sum(coef * b, axis=(-2, -1)) - u.shape[0] * np.sum(u.mean(0) ** 2)


def beat_frequency(t, u, name="field") -> float:
    """The frequency [Hz] whose first harmonic explains most of the variance of ``u`` (time, s).

    Refused (naming ``name``) when the record holds less than a beat's worth of samples or the
    field does not vary."""
    t, u = np.asarray(t, float), np.asarray(u, float).reshape(len(t), -1)
    if t.size < 8:
        raise InputError(f"wave analysis of {name}: {t.size} times; at least 8 are needed")
    duration = t[-1] - t[0]
    dt = float(np.median(np.diff(t)))
    lo, hi = 1.0 / duration, 0.25 / dt
    if not np.all(np.isfinite(u)):
        raise InputError(f"wave analysis of {name}: the field has NaN or infinite values")
    if np.ptp(u) == 0 or hi <= lo:
        raise InputError(f"wave analysis of {name}: the field does not vary, or the record is too short")
    grid = np.arange(lo, hi, 1.0 / (GRID_PER_RESOLUTION * duration))
    scores = np.concatenate([_explained(t, u, grid[i : i + 256]) for i in range(0, grid.size, 256)])
    k = int(np.argmax(scores))
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    if a == b:
        return float(grid[k])
    res = minimize_scalar(
        lambda f: -_explained(t, u, np.array([f]))[0],
        bounds=(a, b),
        method="bounded",
        options={"xatol": 1e-12 * grid[k]},
    )
    return float(res.x)


def harmonic(t, u, frequency):
    """First harmonic of ``u`` (time, s) at ``frequency`` [Hz]: (mean c (s), complex amplitude
    Z (s) with ``u ~ c + Re[Z exp(2 pi i f (t - t0))]``, t0 the first time, and the fraction of
    the variance it explains)."""
    t, u = np.asarray(t, float), np.asarray(u, float)
    X = _design(t - t[0], frequency)
    coef, *_ = np.linalg.lstsq(X, u, rcond=None)
    fit = X @ coef
    var = np.sum((u - u.mean(0)) ** 2)
    explained = 1.0 - np.sum((u - fit) ** 2) / var if var > 0 else 0.0
    return coef[0], coef[1] - 1j * coef[2], float(explained)


def _trapezoid_weights(s):
    w = np.zeros_like(s, dtype=float)
    d = np.diff(s)
    w[:-1] += 0.5 * d
    w[1:] += 0.5 * d
    return w


def travelling_index(Z, s) -> float:
    """Feeny's travelling index of the complex mode ``Z`` (s): 1 / cond([Re Z, Im Z]) in the
    trapezoidal inner product over s; 1 travelling, 0 standing."""
    sw = np.sqrt(_trapezoid_weights(np.asarray(s, float)))
    sv = np.linalg.svd(np.stack([Z.real * sw, Z.imag * sw], axis=1), compute_uv=False)
    return float(sv[1] / sv[0]) if sv[0] > 0 else 0.0


def wavenumber(Z, s) -> float:
    """``k = -dphi/ds`` [rad m-1]: the slope of the unwrapped phase of ``Z``, least squares with
    weights ``|Z|^2`` (trapezoidal in s)."""
    s = np.asarray(s, float)
    phi = np.unwrap(np.angle(Z))
    w = _trapezoid_weights(s) * np.abs(Z) ** 2
    sm = np.sum(w * s) / np.sum(w)
    return float(-np.sum(w * (s - sm) * phi) / np.sum(w * (s - sm) ** 2))


def phase_lag(Za, Zb):
    """Phase of ``Za`` ahead of ``Zb`` [cycles] in (-0.5, 0.5], elementwise."""
    lag = np.angle(Za * np.conj(Zb)) / (2 * np.pi)
    return np.where(lag <= -0.5, lag + 1.0, lag)


def describe(t, s, u, frequency) -> dict:
    """The wave descriptors of ``u`` (time, s) at ``frequency`` [Hz]: ``amplitude`` (s) and
    ``phase`` (s) [rad] of the first harmonic, ``harmonic_fraction`` (of the variance it
    explains), ``wavenumber`` [rad m-1], ``wavelength`` [m], ``wave_speed`` [m s-1] and
    ``travelling_index`` [1]."""
    _, Z, explained = harmonic(t, u, frequency)
    k = wavenumber(Z, s)
    return {
        "Z": Z,
        "amplitude": np.abs(Z),
        "phase": np.angle(Z),
        "harmonic_fraction": explained,
        "wavenumber": k,
        "wavelength": 2 * np.pi / abs(k) if k != 0 else np.inf,
        "wave_speed": 2 * np.pi * frequency / k if k != 0 else np.inf,
        "travelling_index": travelling_index(Z, s),
    }


SCALARS = ("harmonic_fraction", "wavelength", "wave_speed", "travelling_index")


def wave_summary(t, s, fields: dict, beat, reference="curvature") -> tuple:
    """Scalar wave descriptors of several fields of one trial, at its tail-beat frequency.

    Parameters
    ----------
    t, s : times [s] and arc lengths [m]
    fields : {name: (time, s) array}; every other field's phase lag is measured against
        ``fields[reference]``
    beat : (time,) the tail beat (the tail tip's lateral displacement in the head frame [m]),
        whose frequency is the trial's (:func:`beat_frequency`)

    Returns
    -------
    {"frequency": f [Hz], "<field>_<descriptor>": value for the descriptors of :data:`SCALARS`,
    and "<field>_mean_phase_lead": the amplitude-weighted circular mean of its lead over the
    reference [cycles]}, and {field: :func:`describe`'s full result}.
    """
    f = beat_frequency(t, np.asarray(beat)[:, None], "the tail beat")
    full = {n: describe(t, s, u, f) for n, u in fields.items()}
    out = {"frequency": f}
    w = _trapezoid_weights(np.asarray(s, float))
    zr = full[reference]["Z"]
    for n, d in full.items():
        out.update({f"{n}_{k}": float(d[k]) for k in SCALARS})
        if n != reference:
            # the circular mean of the lag, weighted by both amplitudes
            out[f"{n}_mean_phase_lead"] = float(np.angle(np.sum(w * d["Z"] * np.conj(zr))) / (2 * np.pi))
    return out, full
