"""Uncertainty of N, Q, M: the noise model, the intervals, and calibration on the reference swimmer."""

import numpy as np
import pytest
import xarray as xr
from scipy.special import ndtri

from fishbeam.mechanics import uncertainty as unc
from fishbeam.io import InputError


def test_noise_has_the_stated_size_and_time_correlation():
    t = np.arange(6000) * 1e-3
    s = np.linspace(0.0, 1.0, 9)
    rng = np.random.default_rng(3)
    white = unc.TrackingNoise(2.0, keypoints=0, correlation_time=0.0, components=("x", "y")).sample(t, s, rng)
    assert np.all(white[..., 2] == 0.0)  # z is not measured
    assert abs(white[..., :2].std() / 2.0 - 1.0) < 0.02
    lag1 = np.mean(white[1:, :, 0] * white[:-1, :, 0]) / white[..., 0].var()
    assert abs(lag1) < 0.03
    tau = 20e-3  # 20 frames
    red = unc.TrackingNoise(2.0, keypoints=0, correlation_time=tau).sample(t, s, rng)[..., 0]
    assert abs(red.std() / 2.0 - 1.0) < 0.06
    for lag, expect in ((20, np.exp(-0.5)), (40, np.exp(-2.0))):  # exp(-dt^2 / (2 tau^2))
        r = np.mean(red[lag:] * red[:-lag]) / red.var()
        assert abs(r - expect) < 0.06, (lag, r, expect)


def test_keypoint_noise_is_a_smooth_midline_through_independent_keypoint_errors():
    t = np.arange(4000) * 1e-3
    s = np.linspace(0.0, 2.0, 81)  # keypoints at every 10th node
    e = unc.TrackingNoise(0.5, keypoints=9, correlation_time=0.0).sample(t, s, np.random.default_rng(5))[..., 1]
    at_keys = e[:, ::10]
    assert abs(at_keys.std() / 0.5 - 1.0) < 0.02
    c = np.corrcoef(at_keys.T)
    assert np.max(np.abs(c - np.eye(9))) < 0.06  # keypoints independent of each other
    between = e[:, 5::10]  # a cubic spline between keypoints: smaller, correlated with neighbours
    assert between.std() < 0.5 and np.corrcoef(between[:, 3], at_keys[:, 3])[0, 1] > 0.3


def test_bad_noise_settings_are_refused():
    for kw in ({"sd": -1.0}, {"sd": 1.0, "keypoints": 2}, {"sd": 1.0, "correlation_time": -0.1}):
        with pytest.raises(InputError, match="tracking noise"):
            unc.TrackingNoise(**kw)
    with pytest.raises(InputError, match="components"):
        unc.TrackingNoise(1.0, components=("w",))


def test_basic_bootstrap_interval_of_a_linear_gaussian_estimator_covers_at_its_level():
    """y = truth + e, re-noised copies y + e*: the interval covers the truth at the nominal rate."""
    rng = np.random.default_rng(11)
    truth = np.linspace(-3.0, 3.0, 400)
    hits = []
    for _ in range(40):
        y = truth + rng.normal(0.0, 0.7, truth.size)
        samples = y + rng.normal(0.0, 0.7, (300, truth.size))
        b = unc.bootstrap_interval(y, samples, 0.9)
        hits.append(unc.coverage(truth, b["lower"], b["upper"]))
        assert abs(np.mean(b["sd"]) / 0.7 - 1.0) < 0.03
    assert abs(np.mean(hits) - 0.9) < 0.01


def test_choice_interval_and_combination_closed_forms():
    nominal = np.array([1.0])
    r = unc.choice_interval(nominal, [np.array([2.0]), np.array([3.0])], 0.9)
    z = ndtri(0.95)
    assert r["mean"][0] == pytest.approx(2.0) and r["sd"][0] == pytest.approx(1.0)
    assert r["lower"][0] == pytest.approx(1.0 - z) and r["upper"][0] == pytest.approx(1.0 + z)
    a = {"sd": np.array([3.0]), "lower": np.array([-2.0]), "upper": np.array([1.5])}
    b = {"sd": np.array([4.0]), "lower": np.array([0.0]), "upper": np.array([3.0])}
    c = unc.combine(nominal, [a, b])
    assert c["sd"][0] == pytest.approx(5.0)
    assert c["lower"][0] == pytest.approx(1.0 - np.hypot(3.0, 1.0))
    assert c["upper"][0] == pytest.approx(1.0 + np.hypot(0.5, 2.0))


def test_ensemble_is_deterministic_for_a_seed():
    kin = xr.Dataset(
        {"centreline": (("time", "s", "component"), np.zeros((20, 11, 3)))},
        coords={"time": np.arange(20) * 0.01, "s": np.linspace(0, 1, 11), "component": ["x", "y", "z"]},
    )

    def solve(k):
        y = k.centreline.sel(component="y")
        return xr.Dataset({q: (("time", "s"), y.values * (i + 1)) for i, q in enumerate(unc.QUANTITIES)})

    noise = unc.TrackingNoise(0.1, keypoints=5, correlation_time=0.02)
    a = unc.tracking_ensemble(kin, noise, 5, 42, solve)
    b = unc.tracking_ensemble(kin, noise, 5, 42, solve)
    c = unc.tracking_ensemble(kin, noise, 5, 43, solve)
    assert all(np.array_equal(a[q], b[q]) for q in unc.QUANTITIES)
    assert not np.array_equal(a["normal_force"], c["normal_force"])
    with pytest.raises(InputError, match="at least 2"):
        unc.tracking_ensemble(kin, noise, 1, 42, solve)
