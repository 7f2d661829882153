"""Time derivatives of the kinematics and the beat period of a signal."""

import numpy as np
import pytest

from fishbeam.body.derivatives import time_derivatives
from fishbeam.body.signals import dominant_period


def test_derivative_schemes_against_analytic_derivatives():
    t = np.linspace(0, 0.02, 201)
    w = 2 * np.pi * 50
    x = np.sin(w * t)[:, None] * np.array([1.0, 2.0])
    d1x, d2x = w * np.cos(w * t)[:, None] * [1.0, 2.0], -(w**2) * x
    inner = slice(3, -3)
    for scheme, tol in (("central", 2e-3), ("spline", 1e-5)):
        d1, d2 = time_derivatives(x, t, scheme)
        assert np.abs(d1 - d1x)[inner].max() < tol * w * 2
        assert np.abs(d2 - d2x)[inner].max() < 10 * tol * w**2 * 2
    # a smoothing spline lowers the error of noisy data's second derivative
    noisy = x + 1e-4 * np.random.default_rng(0).standard_normal(x.shape)
    e_raw = np.abs(time_derivatives(noisy, t, "central")[1] - d2x)[inner].max()
    e_smooth = np.abs(time_derivatives(noisy, t, "spline", smoothing=1e-12)[1] - d2x)[inner].max()
    assert e_smooth < 0.2 * e_raw


def test_dominant_period_of_a_beat_and_of_a_partial_cycle():

    t = np.linspace(0, 1.0, 201)[:-1]
    beat = np.sin(2 * np.pi * 5 * t)[:, None] * np.ones((1, 3))
    assert dominant_period(t, beat) == pytest.approx(0.2)
    # a fifth of a cycle: no period can be told (IBAMR's eel run covers 0.2 of its beat)
    short = np.linspace(0, 0.2, 41)
    assert dominant_period(short, np.sin(2 * np.pi * short)) is None
