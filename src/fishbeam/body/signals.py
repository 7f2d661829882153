"""Small signal utilities for figures, summaries and the checks of a smoothing."""

import warnings

import numpy as np

MAX_SMOOTHING_FRACTION = 0.1  # smoothing time scale over the beat warned beyond (checks.max_smoothing_fraction)


def dominant_period(times, signal):
    """Period [s] of the strongest frequency of a uniformly sampled signal (time first; extra axes
    are summed in the power spectrum), from the zero-padded spectrum so that records of a
    non-integer number of cycles are measured too; None when the record holds less than about
    one cycle (the spectrum then peaks below the lowest frequency the record resolves)."""
    x = np.asarray(signal, float)
    x = x.reshape(x.shape[0], -1)
    x = x - x.mean(axis=0)
    n = x.shape[0]
    dt = float(np.mean(np.diff(times)))
    window = n * dt
    spec = np.sum(np.abs(np.fft.rfft(x, n=16 * n, axis=0)) ** 2, axis=1)
    freqs = np.fft.rfftfreq(16 * n, dt)
    if n < 4 or not np.any(spec[1:] > 0):
        return None
    f = freqs[1 + int(np.argmax(spec[1:]))]
    return float(1.0 / f) if f >= 0.9 / window else None


def swing(signal) -> float:
    """Peak-to-peak range of a signal (time first; the largest over its other axes)."""
    x = np.asarray(signal, float)
    return float(np.max(np.ptp(x.reshape(x.shape[0], -1), axis=0)))


def _detrended(times, signal):
    """The signal less its least-squares straight line in time (a smoothing may keep a record's
    trend, shorter than a beat, while it removes the undulation about it)."""
    x = np.asarray(signal, float).reshape(np.size(times), -1)
    t = np.asarray(times, float)
    A = np.stack([np.ones_like(t), t - t.mean()], -1)
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return x - A @ coef


def smoothing_damping_bound(fraction) -> float:
    """The swing ratio a Gaussian smoothing of ``fraction`` of a period leaves of a sinusoid,
    ``exp(-(2 pi fraction)^2 / 2)``: 0.82 for a tenth of a period."""
    return float(np.exp(-0.5 * (2 * np.pi * fraction) ** 2))


def warn_smoothing(times, raw, smoothed, max_fraction, what):
    """Warn when a smoothing damps a signal's swing about its straight-line trend (``raw`` against
    ``smoothed``, time first) as much as a Gaussian smoothing longer than ``max_fraction`` of a
    beat damps a sinusoid, with the beat period where the record shows one. Works on records of
    any length: the swing lost is measured, not inferred from a period (a record shorter than a
    beat has none). Returns the ratio of the swings."""
    before, after = swing(_detrended(times, raw)), swing(_detrended(times, smoothed))
    ratio = after / before if before > 0 else 1.0
    bound = smoothing_damping_bound(max_fraction)
    if ratio < bound:
        period = dominant_period(times, raw) if np.size(times) >= 4 else None
        beat = f"; the beat period of the record is {period:.4g} s" if period is not None else ""
        warnings.warn(
            f"{what} damps the tail's swing to {100 * ratio:.3g} % of its range ({before:.4g} -> {after:.4g}), "
            f"as a smoothing longer than {max_fraction:g} of a beat does (checks.max_smoothing_fraction){beat}: "
            "it removes the undulation itself, and the moments with it",
            stacklevel=3,
        )
    return ratio
