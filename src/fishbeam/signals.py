"""Small signal utilities for figures and summaries."""

import numpy as np


def dominant_period(times, signal):
    """Period [s] of the strongest non-zero frequency of a uniformly sampled signal (time first;
    extra axes are averaged in the power spectrum)."""
    x = np.asarray(signal, float)
    x = x.reshape(x.shape[0], -1)
    x = x - x.mean(axis=0)
    spec = np.sum(np.abs(np.fft.rfft(x, axis=0)) ** 2, axis=1)
    freqs = np.fft.rfftfreq(x.shape[0], float(np.mean(np.diff(times))))
    if freqs.size < 2 or not np.any(spec[1:] > 0):
        return float(times[-1] - times[0])
    return float(1.0 / freqs[1 + np.argmax(spec[1:])])
