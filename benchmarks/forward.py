"""Forward-simulator benchmark: fishbeam against the method's own algorithm and against the peers.

1. The method's algorithm in the same run: 20 backward-Euler steps of the driven free-free beam
   (the reference swimmer, S34-S36) at n = 50, 100, 200 with the method's Jacobian (every
   variable perturbed, dense solve), the full system's banded Jacobian (``fast``) and the reduced
   system (``reduced``, the default: Newton on positions and normal forces); wall seconds per
   step and the ratios.
2. The cantilever protocol (method section 5.1: ramp 5 s, hold 5 s), all tools in one process,
   interleaved, minimum of ``REPEATS`` runs, wall seconds of the solve: fishbeam's finite volumes
   (reduced and fast, backward Euler, dt 0.05 s; ``simulate``, output dataset included) over node
   counts; fishbeam's fourth-order Hermite elements (``integrate_hermite``: the solve alone, as
   for the peers; its output dataset, about 5 ms, is not counted) over element counts, with
   their observed order; Exudyn's ANCF cable in three set-ups
   (A: its default generalised-alpha, spectral radius 0.9, dt 0.01 s; B: spectral radius 0 at
   fishbeam's step count, dt 0.05 s; C: B with reduced integration) over element counts;
   PyElastica (50 elements, dt 5e-7 s) on 0.01 s of the protocol, its cost extrapolated to the
   10 s and labelled so (its tip is not at equilibrium then: no accuracy is claimed for it).
   Tip error in % of the length against the static elastica; the cost at matched accuracy
   (log-log interpolation between the two grids that bracket 0.01 % and 0.001 % of the length);
   fishbeam's cost per step from 81 to 321 nodes.
3. The reference swimmer in Hermite elements: its run time, and the centreline and bending moment
   at 10, 15 and 20 elements against 40, with the observed orders.

Second-to-last line: ``ratio to Exudyn's best <its best set-up's cost over fishbeam's best at
0.001 % of the length>``; last line: ``speedup <Exudyn B's cost over fishbeam's best at 0.001 %
of the length>`` (above 1: fishbeam is faster); without Exudyn installed (``pip install -e
.[peers]``), the benchmark says so, measures fishbeam alone and ends with its ratio against the
method's algorithm at n = 100.
Run: .venv/bin/python benchmarks/forward.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from fishbeam.mechanics.forward import simulate
from fishbeam.mechanics.forward.hermite import integrate_hermite
from fishbeam.validation.reference.beams import Cantilever
from fishbeam.validation.beams import hermite_convergence
from fishbeam.validation.reference.swimmer import SwimmerParameters, reference_dataset, simulate_swimmer

sys.path.insert(0, str(Path(__file__).parent))
import peers  # noqa: E402
from _record import recorded  # noqa: E402  (benchmarks/_record.py: the docs' benchmark page)

REPEATS = 5
TARGETS = (1e-4, 1e-5)  # tip error as a fraction of the length: 0.01 % and 0.001 %
FISHBEAM_NODES = (21, 41, 81, 121, 161, 241, 321)
HERMITE_ELEMENTS = (2, 3, 4, 5, 6, 8, 12)
HERMITE = "fishbeam Hermite (4th order, backward Euler, dt 0.05 s)"
EXUDYN_ELEMENTS = (4, 8, 16, 32, 64)
EXUDYN_SETUPS = {
    "Exudyn A (default: rho_inf 0.9, dt 0.01 s)": dict(dt=0.01, spectral_radius=0.9),
    "Exudyn B (rho_inf 0, dt 0.05 s)": dict(dt=0.05, spectral_radius=0.0),
    "Exudyn C (B + reduced integration)": dict(dt=0.05, spectral_radius=0.0, reduced_integration=2),
}


def per_step(n, jacobian, steps=20):
    p = SwimmerParameters(n_nodes=n)
    dt = 1.0 / p.frequency / 200
    t0 = time.perf_counter()
    ds = simulate(p.model(), p.loads(), steps * dt, dt, jacobian=jacobian, save_every=steps)
    return (time.perf_counter() - t0) / steps, ds


def method_comparison():
    print("1. driven free-free beam, 20 backward-Euler steps, wall seconds per step (method: the paper's Jacobian)")
    print(f"{'n':>5} {'method':>10} {'fast':>10} {'reduced':>10} {'method/reduced':>15} {'max |diff| / max |M|':>22}")
    ratios = {}
    for n in (50, 100, 200):
        tm, dm = per_step(n, "method")
        tf, _ = per_step(n, "fast")
        tr, dr = per_step(n, "reduced")
        diff = float(np.abs(dm.bending_moment - dr.bending_moment).max() / np.abs(dm.bending_moment).max())
        ratios[n] = tm / tr
        print(f"{n:5d} {tm:10.4f} {tf:10.5f} {tr:10.5f} {tm / tr:15.1f} {diff:22.2e}")
    return ratios


def tip_error(c, tip, elastica_tip):
    return float(np.hypot(*(np.asarray(tip) - elastica_tip)) / c.length)


def matched_cost(rows, target):
    """Log-log interpolated cost at error ``target`` from (error, cost) rows ordered by grid;
    None when no two consecutive grids bracket it."""
    for (e0, c0), (e1, c1) in zip(rows, rows[1:]):
        if e0 >= target >= e1 and e0 > e1 > 0:
            f = (np.log(e0) - np.log(target)) / (np.log(e0) - np.log(e1))
            return float(np.exp(np.log(c0) + f * (np.log(c1) - np.log(c0))))
    return None


def cantilever_comparison(have):
    c = Cantilever()
    el = c.elastica()["tip"]
    runs = {}  # (tool, grid) -> list of (error, wall)

    def fishbeam(n, jacobian):
        t0 = time.perf_counter()
        ds = simulate(c.model(n), c.loads(n), c.duration, 0.05, save_every=10**6, jacobian=jacobian)
        return tip_error(c, ds.centreline.values[-1, -1], el), time.perf_counter() - t0, ds.attrs

    def hermite(ne):
        model, loads = c.hermite_model(ne), c.separable_loads()
        t0 = time.perf_counter()
        run = integrate_hermite(model, loads, c.duration, 0.05, save_every=10**6)
        wall = time.perf_counter() - t0
        return tip_error(c, run.q[-1, -4:-2], el), wall

    hermite(4)  # compiles the kernel (or loads it from numba's cache) outside the timing
    steps = int(round(c.duration / 0.05))
    per_step_cost = {}
    for _ in range(REPEATS):  # interleaved: every tool and grid once per round
        for ne in HERMITE_ELEMENTS:
            runs.setdefault((HERMITE, ne), []).append(hermite(ne))
        for n in FISHBEAM_NODES:
            for jac in ("reduced", "fast"):
                if jac == "fast" and n > 161:
                    continue  # the full system's Jacobian refreshes blow up there (measured: 5.9 s at 321)
                e, w, _ = fishbeam(n, jac)
                runs.setdefault((f"fishbeam {jac} (backward Euler, dt 0.05 s)", n), []).append((e, w))
        if have["exudyn"]:
            for name, kw in EXUDYN_SETUPS.items():
                for ne in EXUDYN_ELEMENTS:
                    tip, w = peers.exudyn_cantilever(c, ne, **kw)
                    runs.setdefault((name, ne), []).append((tip_error(c, tip, el), w))
    for n in FISHBEAM_NODES:
        per_step_cost[n] = min(w for _, w in runs[("fishbeam reduced (backward Euler, dt 0.05 s)", n)]) / steps

    print(f"\n2. cantilever protocol (ramp 5 s, hold 5 s), min of {REPEATS} interleaved runs, wall seconds")
    print(f"   {'tool, set-up':48s} {'grid':>5} {'tip error % l':>14} {'wall s':>9}")
    table = {}
    for (tool, grid), vals in runs.items():
        err = vals[0][0]
        wall = min(w for _, w in vals)
        table.setdefault(tool, []).append((grid, err, wall))
        print(f"   {tool:48s} {grid:5d} {100 * err:14.6f} {wall:9.3f}")
    if have["pyelastica"]:
        t_part = 0.01
        _, w = peers.pyelastica_cantilever(c, t_end=t_part)
        print(
            f"   {'PyElastica (50 elements, dt 5e-7 s)':48s} {50:5d} {'not run to end':>14} "
            f"{w * c.duration / t_part:9.1f}  EXTRAPOLATED from {t_part} s of the protocol ({w:.2f} s measured)"
        )
    else:
        print("   PyElastica is not installed (pip install -e .[peers]): not measured")

    print("\n   cost at matched accuracy (log-log interpolation), wall seconds")
    matched = {}
    for tool, rows in table.items():
        rows.sort()
        pts = [(e, w) for _, e, w in rows]
        matched[tool] = {t: matched_cost(pts, t) for t in TARGETS}
        cells = "  ".join(f"{100 * t:g} % l: " + (f"{v:.3f}" if v else "  n/a") for t, v in matched[tool].items())
        print(f"   {tool:48s} {cells}")
    rows = sorted(table[HERMITE])
    errs, grids = np.array([e for _, e, _ in rows]), np.array([g for g, _, _ in rows], float)
    use = errs > 10 * errs.min()  # above the floor: the inextensible elastica vs the extensible beam
    order = -np.polyfit(np.log(grids[use]), np.log(errs[use]), 1)[0]
    print(f"\n   {HERMITE}: observed order {order:.2f} (tip error vs elements, {int(use.sum())} grids)")
    growth = per_step_cost[321] / per_step_cost[81]
    print(
        f"\n   fishbeam (reduced) cost per step: {1e3 * per_step_cost[81]:.2f} ms at 81 nodes, "
        f"{1e3 * per_step_cost[321]:.2f} ms at 321: x{growth:.2f} for x{320 / 80:.0f} segments "
        f"(exponent {np.log(growth) / np.log(320 / 80):.2f})"
    )
    return matched


def swimmer_convergence():
    """The Hermite elements' observed order on the reference swimmer, against twice its elements."""
    p = SwimmerParameters()
    t0 = time.perf_counter()
    ref = reference_dataset(p, simulate_swimmer(p))
    wall = time.perf_counter() - t0
    c = hermite_convergence(p, ref)
    print(
        f"\n3. reference swimmer in Hermite elements ({p.n_elements}: {wall:.2f} s for the spin-up and the kept cycle)"
    )
    print(f"   against {c['reference_n_elements']} elements, max over the kept cycle:")
    for ne, ce, me in zip(
        c["n_elements"], c["centreline_error_fraction_of_length"], c["bending_moment_error_percent_of_peak"]
    ):
        print(f"   {ne:4d} elements: centreline {ce:.3e} of l, bending moment {me:.4f} % of peak")
    print(
        f"   observed order: centreline {c['observed_order_centreline']:.2f}, "
        f"bending moment {c['observed_order_bending_moment']:.2f}"
    )


def best_of(matched, prefix, target):
    """(cost, set-up) of the cheapest set-up whose name starts with ``prefix`` at ``target``."""
    return min(((v[target], k) for k, v in matched.items() if k.startswith(prefix) and v[target]), default=(None, None))


def main():
    have = peers.available()
    ratios = method_comparison()
    matched = cantilever_comparison(have)
    swimmer_convergence()
    print(f"\nfishbeam reduced against the method's Jacobian at n = 100: {ratios[100]:.1f}x faster per step")
    if not have["exudyn"]:
        print("Exudyn is not installed (pip install -e .[peers]): fishbeam measured alone")
        print(f"speedup {ratios[100]:.1f}")
        return
    for target in TARGETS:
        fb, fb_name = best_of(matched, "fishbeam", target)
        ex, ex_name = best_of(matched, "Exudyn", target)
        b = matched["Exudyn B (rho_inf 0, dt 0.05 s)"][target]
        print(
            f"at {100 * target:g} % l: fishbeam's best ({fb_name}) {fb:.4f} s; Exudyn B / it = {b / fb:.2f}; "
            f"Exudyn's best ({ex_name}) / it = {ex / fb:.2f}"
        )
    fb, _ = best_of(matched, "fishbeam", TARGETS[1])
    ex, _ = best_of(matched, "Exudyn", TARGETS[1])
    print(f"ratio to Exudyn's best {ex / fb:.2f}")
    print(f"speedup {matched['Exudyn B (rho_inf 0, dt 0.05 s)'][TARGETS[1]] / fb:.2f}")


if __name__ == "__main__":
    with recorded(__file__):
        main()
