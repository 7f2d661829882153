"""Forward-simulator benchmark (issue: foundation and forward beam simulator).

1. The same 20 time steps of a driven free-free beam at n = 50, 100, 200 with the method's
   Jacobian (every variable perturbed, dense solve) and the fast one (column-grouped finite
   differences, banded LU reused while Newton converges well): CPU time per step, the ratio and
   how each grows with n.
2. The cantilever protocol (10 s, ramp and hold): fishbeam's CPU time to reach a tip error of
   0.05 % of the length or better, beside the peers' figures quoted from the project's design notes (printed
   as such: the peers are not run by this script).

Last line: ``speedup <fast over method's Jacobian at n = 100>``.
Run: .venv/bin/python benchmarks/forward.py
"""

from __future__ import annotations

import time

import numpy as np

from fishbeam.forward import simulate
from fishbeam.reference.beams import Cantilever
from fishbeam.reference.swimmer import SwimmerParameters


def driven(n):
    """The reference swimmer's beam and loads (S34-S36) at n nodes."""
    p = SwimmerParameters(n_nodes=n)
    return p.model(), p.loads()


def per_step(n, jacobian, steps=20):
    model, loads = driven(n)
    dt = 1.0 / 50 / 200
    t0 = time.process_time()
    ds = simulate(model, loads, steps * dt, dt, jacobian=jacobian, save_every=steps)
    return (time.process_time() - t0) / steps, ds


def fishbeam_cantilever(target=5e-4):
    c = Cantilever()
    el = c.elastica()["tip"]
    for n in (11, 16, 21, 26, 31, 41):
        t0 = time.process_time()
        ds = simulate(c.model(n), c.loads(n), c.duration, 0.05, save_every=10**6)
        cpu = time.process_time() - t0
        err = np.hypot(*(ds.centreline.values[-1, -1] - el)) / c.length
        if err <= target:
            return {"tool": "fishbeam (FV beam, backward Euler, dt 0.05 s)", "grid": n, "error": err, "cpu": cpu}
    return None


def main():
    print("1. driven free-free beam, 20 backward-Euler steps, CPU seconds per step")
    print(f"{'n':>5} {'method':>10} {'fast':>10} {'ratio':>8} {'max |diff| / max |M|':>22}")
    rows = {}
    for n in (50, 100, 200):
        tm, dm = per_step(n, "method")
        tf, df = per_step(n, "fast")
        diff = float(
            np.abs(dm.bending_moment.values - df.bending_moment.values).max() / np.abs(dm.bending_moment.values).max()
        )
        rows[n] = (tm, tf)
        print(f"{n:5d} {tm:10.4f} {tf:10.5f} {tm / tf:8.1f} {diff:22.2e}")
    ns = np.array(sorted(rows))
    for k, name in ((0, "method"), (1, "fast")):
        slope = np.polyfit(np.log(ns), np.log([rows[n][k] for n in ns]), 1)[0]
        print(f"   cost per step grows as n^{slope:.2f} from n = 50 to 200 ({name} Jacobian)")
    # at these sizes the fast path is dominated by per-call overhead; larger n show its growth
    big = {n: per_step(n, "fast")[0] for n in (200, 400, 800, 1600)}
    print("   fast Jacobian alone: " + ", ".join(f"n = {n}: {t:.5f} s" for n, t in big.items()))
    slope = np.polyfit(np.log(list(big)), np.log(list(big.values())), 1)[0]
    print(f"   cost per step grows as n^{slope:.2f} from n = 200 to 1600 (fast Jacobian)")

    print("\n2. cantilever protocol (ramp 5 s, hold 5 s): CPU seconds to a tip error <= 0.05 % of l")
    r = fishbeam_cantilever()
    print(f"   {r['tool']:55s} grid {r['grid']:3d}  error {100 * r['error']:.4f} %  cpu {r['cpu']:.3f} s  (measured)")
    # Peers are not run here: an Exudyn ANCF set-up written for this benchmark did not finish
    # (see the project notes); the figures below are quoted from the project's design notes, NOT measured now.
    print("   Exudyn 1.13.6 ANCF cable, 16 elements: error 0.009 %, 0.23 s     (peers.md, not measured in this run)")
    print("   PyElastica 1.0, 50 elements, shifted clamp: error 0.012 %, ~660 s (peers.md, not measured in this run)")
    print(f"speedup {rows[100][0] / rows[100][1]:.1f}")


if __name__ == "__main__":
    main()
