"""The uncertainty stage (:func:`fishbeam.stages.uncertainty.trial_uncertainty`) calibrated: its
intervals cover the truth at their level on the reference swimmer, through the stages themselves."""

import numpy as np

from fishbeam.fluid.dataset import fluid_forces_dataset
from fishbeam.mechanics import uncertainty as unc
from fishbeam.stages.frames import fictitious
from fishbeam.stages.inverse import internal_forces
from fishbeam.stages.uncertainty import trial_uncertainty
from fishbeam.validation.beams import cycle_mask


def test_intervals_are_calibrated_on_the_reference_swimmer(swimmer):
    """The reference swimmer's centreline with tracking noise of known size (one draw per seed)
    goes through the uncertainty stage itself (:func:`trial_uncertainty`: the head-frame stage,
    its fluid forces as a precomputed file's, the inverse stage); its Monte Carlo interval must
    cover the true N, Q, M at close to its nominal 90 % (measured over 20 seeds, the cycle's times
    and the interior of the body), and its width must match the real scatter of the nominal
    results about the truth."""
    p, ref = swimmer
    keep = cycle_mask(ref)
    keep |= np.roll(keep, 40) | np.roll(keep, -40)  # the cycle and a margin for the derivatives
    ref = ref.isel(time=np.flatnonzero(keep)[::5])  # 200 frames a beat, the bundled larva's rate
    morph = ref[["width", "height", "density", "area", "second_moment"]]
    fluid = fluid_forces_dataset(
        ref.time.values, ref.s.values, ref.force_world.values, ref.moment.values, source="precomputed"
    )
    inside = cycle_mask(ref)[:, None] & (np.arange(ref.sizes["s"]) % 80 != 0)[None, :]
    frames = {"head_fraction": 0.1, "plane": "global", "derivative_scheme": "central", "smoothing": 0.0}
    inverse = {"n_control": 12, "spline_degree": 5, "fixed_ends": True, "solver": "linear"}
    truth = {q: ref[q].values for q in unc.QUANTITIES}
    noise = unc.TrackingNoise(5e-6, keypoints=10, correlation_time=2e-3)  # 0.13 % of l, a tenth of a beat
    hits = {q: [] for q in unc.QUANTITIES}
    sd = {q: [] for q in unc.QUANTITIES}
    err = {q: [] for q in unc.QUANTITIES}
    width = {q: [] for q in unc.QUANTITIES}
    for seed in range(20):
        rng = np.random.default_rng(1000 + seed)
        record = unc.perturbed(ref[["centreline"]], noise.sample(ref.time.values, ref.s.values, rng))
        frame = fictitious(record, morph, **frames)
        nominal = internal_forces(frame, fluid, morph, **inverse)
        settings = {"level": 0.9, "samples": 40, "seed": seed, "noise": noise, "n_control": []}
        out = trial_uncertainty(
            record, morph, fluid, nominal, source="precomputed", frames=frames, inverse=inverse, settings=settings
        )
        for q in unc.QUANTITIES:
            lower, upper = out[f"{q}_tracking_lower"].values, out[f"{q}_tracking_upper"].values
            hits[q].append(unc.coverage(truth[q], lower, upper, inside))
            sd[q].append(out[f"{q}_tracking_sd"].values[inside])
            err[q].append((nominal[q].values - truth[q])[inside])
            width[q].append(np.mean((upper - lower)[inside]) / np.abs(truth[q][inside]).max())
    for q in unc.QUANTITIES:
        rate = float(np.mean(hits[q]))
        scatter = np.sqrt(np.mean(np.square(err[q])))
        stated = np.sqrt(np.mean(np.square(sd[q])))
        print(
            f"{q}: coverage {rate:.3f} (seeds {min(hits[q]):.2f}-{max(hits[q]):.2f}), mean width "
            f"{np.mean(width[q]):.3f} of peak, stated sd / real scatter {stated / scatter:.2f}"
        )
        assert 0.80 <= rate <= 0.98, (q, rate)
        assert 0.75 <= stated / scatter <= 1.3, (q, stated / scatter)
