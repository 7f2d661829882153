"""Time derivatives of sampled kinematics.

Schemes (``derivative_scheme`` argument, configurable per workflow run):

- ``central``: second-order finite differences (``numpy.gradient``, second-order one-sided at the
  ends); the default for clean data.
- ``spline``: a cubic smoothing spline per signal (``scipy.interpolate.make_smoothing_spline``
  with penalty ``smoothing``; with 0, a quintic interpolating spline), differentiated
  analytically; for noisy
  measured kinematics.
- ``backward``: backward differences, consistent with a backward-Euler simulation
  (``a_i = (x_i - 2 x_{i-1} + x_{i-2}) / dt^2``); first order, meant for validating
  against data made by :mod:`fishbeam.mechanics.forward`.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import make_interp_spline, make_smoothing_spline

SCHEMES = ("central", "spline", "backward")
DERIVATIVE_SCHEME = "central"  # the default scheme (the config's frames.derivative_scheme)
SMOOTHING = 0.0  # the default smoothing-spline penalty (frames.smoothing)


def time_derivatives(values, t, derivative_scheme=DERIVATIVE_SCHEME, smoothing=SMOOTHING, axis=0):
    """First and second time derivatives of ``values`` sampled at times ``t``.

    Parameters
    ----------
    values : array, time along ``axis``
    t : (nt,) array [s], strictly increasing
    derivative_scheme : {"central", "spline", "backward"}
    smoothing : float
        Spline penalty (``spline`` only), in units of the signal's squared second derivative.

    Returns
    -------
    (d1, d2) : arrays like ``values``, per second and per second squared.
    """
    values = np.moveaxis(np.asarray(values, float), axis, 0)
    t = np.asarray(t, float)
    if t.size < 3:
        raise ValueError("time derivatives need at least 3 samples")
    if derivative_scheme == "central":
        d1 = np.gradient(values, t, axis=0, edge_order=2)
        d2 = np.gradient(d1, t, axis=0, edge_order=2)
        # second differences on the interior are more accurate than the gradient of the gradient
        h = np.diff(t)
        h0, h1 = h[:-1], h[1:]
        shape = (-1,) + (1,) * (values.ndim - 1)
        d2[1:-1] = (
            2
            * (
                values[2:] * h0.reshape(shape)
                - values[1:-1] * (h0 + h1).reshape(shape)
                + values[:-2] * h1.reshape(shape)
            )
            / (h0 * h1 * (h0 + h1)).reshape(shape)
        )
    elif derivative_scheme == "backward":
        dt = np.diff(t)
        shape = (-1,) + (1,) * (values.ndim - 1)
        d1 = np.empty_like(values)
        d1[1:] = np.diff(values, axis=0) / dt.reshape(shape)
        d1[0] = d1[1]
        d2 = np.empty_like(values)
        d2[1:] = np.diff(d1, axis=0) / dt.reshape(shape)
        d2[0] = d2[1] = d2[2] if values.shape[0] > 2 else d2[1]
    elif derivative_scheme == "spline":
        flat = values.reshape(values.shape[0], -1)
        d1 = np.empty_like(flat)
        d2 = np.empty_like(flat)
        for j in range(flat.shape[1]):
            if smoothing > 0:
                spl = make_smoothing_spline(t, flat[:, j], lam=smoothing)
            else:
                spl = make_interp_spline(t, flat[:, j], k=5)
            d1[:, j] = spl.derivative(1)(t)
            d2[:, j] = spl.derivative(2)(t)
        d1, d2 = d1.reshape(values.shape), d2.reshape(values.shape)
    else:
        raise ValueError(f"unknown derivative scheme {derivative_scheme!r}; choose one of {SCHEMES}")
    return np.moveaxis(d1, 0, axis), np.moveaxis(d2, 0, axis)
