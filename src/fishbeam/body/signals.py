"""Small signal utilities for figures and summaries."""

import numpy as np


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
