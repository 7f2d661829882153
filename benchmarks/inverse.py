"""Inverse-dynamics benchmark: the method's Levenberg-Marquardt per time step against the batched
linear least-squares solver, on the same reconstruction of the reference swimmer (200 time steps).

Prints the largest difference between the two results and, last, ``speedup <ratio>``.
Run: .venv/bin/python benchmarks/inverse.py
"""

import time

import numpy as np

from fishbeam.body.frames import head_frame, world_to_head
from fishbeam.mechanics.inverse import reconstruct
from fishbeam.validation.reference.swimmer import SwimmerParameters, reference_dataset, simulate_swimmer
from _record import recorded  # noqa: E402  (benchmarks/_record.py: the docs' benchmark page)


def main():
    p = SwimmerParameters(steps_per_cycle=1000)
    ref = reference_dataset(p, simulate_swimmer(p)).isel(time=slice(0, 200))
    morph = ref[["width", "height", "density", "area", "second_moment"]]
    frame = head_frame(ref[["centreline"]], morph, derivative_scheme="backward")
    force = world_to_head(frame, ref.force_world.values)[..., :2] + frame.force.values
    timings, results = {}, {}
    for solver in ("lm", "linear"):
        t0 = time.process_time()
        results[solver] = reconstruct(frame, morph, force, frame.moment.values, solver=solver)
        timings[solver] = time.process_time() - t0
        print(f"{solver:7s} {timings[solver]:8.3f} s CPU for {ref.sizes['time']} time steps, {ref.sizes['s']} points")
    for q in ("normal_force", "shear_force", "bending_moment"):
        a, b = results["lm"][q].values, results["linear"][q].values
        print(f"max |lm - linear| / max |lm| for {q}: {np.abs(a - b).max() / np.abs(a).max():.2e}")
    print(f"speedup {timings['lm'] / timings['linear']:.1f}")


if __name__ == "__main__":
    with recorded(__file__):
        main()
