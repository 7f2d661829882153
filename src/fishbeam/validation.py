"""Validation studies of the method's sections 5 and 6, as datasets and JSON-ready summaries.

Each function runs one study and returns ``(dataset, summary)``; the workflow writes them.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .amr import Sampler
from .eel3d import read_table
from .fluidforces import ControlVolume, SurfaceParameters, finest_cell, fluid_forces, ibamr_chunk
from .units import CFDUnits
from .forward import simulate
from .frames import head_frame, world_to_head
from .ibamr import VisItDump
from .inverse import reconstruct
from .io import attrs
from .kinematics import KinematicsInterpolator
from .reference.beams import Cantilever
from .reference.stokeslet_body import StokesletBody
from .reference.swimmer import SwimmerParameters, reference_dataset, simulate_swimmer


def cantilever_study(cantilever: Cantilever, n_default=41, refinement=(11, 21, 41, 81), dt=0.05, progress=None):
    """Method Fig. S2A: ramp-and-hold cantilever against the static elastica, with refinement.

    Backward Euler's own numerical dissipation settles the beam after the ramp (no damping is
    added). Returns the default-grid simulation and a summary with ``tip``, ``elastica_tip``,
    ``error_fraction_of_length`` and ``refinement``.
    """
    el = cantilever.elastica()
    runs = {}
    for n in sorted(set(refinement) | {n_default}):
        runs[n] = simulate(
            cantilever.model(n),
            cantilever.loads(n),
            cantilever.duration,
            dt,
            save_every=max(1, int(round(0.1 / dt))),
            progress=progress,
        )

    def err(ds):
        return float(np.hypot(*(ds.centreline.values[-1, -1] - el["tip"])) / cantilever.length)

    refine = [
        {"n": n, "error_fraction_of_length": err(runs[n]), "cpu_seconds": runs[n].attrs["cpu_seconds"]}
        for n in sorted(runs)
    ]
    errs = np.array([r["error_fraction_of_length"] for r in refine])
    ns = np.array([r["n"] for r in refine])
    order = np.polyfit(np.log(ns - 1), np.log(errs), 1)[0] if len(ns) > 1 else float("nan")
    sim = runs[n_default]
    tip = sim.centreline.values[-1, -1]
    summary = {
        "tip": tip.tolist(),
        "elastica_tip": el["tip"].tolist(),
        "elastica_tip_angle_deg": float(np.degrees(el["tip_angle"])),
        "tip_angle_deg": float(np.degrees(sim.theta.values[-1, -1])),
        "root_moment": float(sim.bending_moment.values[-1, 0]),
        "elastica_root_moment": el["root_moment"],
        "error_fraction_of_length": err(sim),
        "bar_fraction_of_length": 0.002,
        "n": n_default,
        "time_step": dt,
        "refinement": refine,
        "observed_order": float(-order),
        "settling": "backward-Euler numerical dissipation, no added damping",
    }
    sim = sim.copy()
    sim["elastica"] = (("s_elastica", "component"), np.stack([el["x"], el["y"]], -1), attrs("m", "static elastica"))
    sim = sim.assign_coords(s_elastica=("s_elastica", el["s"], attrs("m", "elastica arc length")))
    sim.attrs.pop("cpu_seconds", None)
    return sim, summary


def cycle_mask(ds: xr.Dataset):
    """Boolean mask of the times inside the selected cycle."""
    eps = 1e-9 / ds.attrs.get("frequency", 1.0)
    t = ds.time.values
    return (t >= ds.attrs["cycle_start"] - eps) & (t <= ds.attrs["cycle_end"] + eps)


def max_error_percent(ref, rec, mask):
    """The method's error measure: max |ref - rec| over the cycle and body, % of max |ref|."""
    a, b = np.asarray(ref)[mask], np.asarray(rec)[mask]
    return float(100 * np.max(np.abs(a - b)) / np.max(np.abs(a)))


def reconstruct_reference(
    ref: xr.Dataset, scheme="backward", head_fraction=0.1, n_control=12, degree=5, solver="linear"
):
    """Reconstruct N, Q, M of a reference swimmer from its kinematics and external loads only,
    through the head frame and its fictitious forces."""
    kin = ref[["centreline"]]
    morph = ref[["width", "height", "density", "area", "second_moment"]]
    frame = head_frame(kin, morph, head_fraction=head_fraction, scheme=scheme)
    fluid = world_to_head(frame, ref.force_world.values)[..., :2]
    moment = ref.moment.values  # the muscle is internal: the reconstruction never sees it
    rec = reconstruct(
        frame,
        morph,
        fluid + frame.force.values,
        moment + frame.moment.values,
        n_control=n_control,
        degree=degree,
        solver=solver,
    )
    return frame, rec


def swimmer_study(p: SwimmerParameters, scheme="backward", head_fraction=0.1, n_control=12, degree=5, progress=None):
    """Method section 5.2: simulate the swimmer, reconstruct it, measure the errors.

    Also reports: the central-difference reconstruction at this and half the time step (its
    first-order convergence shows that its gap is the backward-Euler lag of the reference data),
    the literal reading of S36 as a distributed moment, and the energy budget over the cycle.
    """
    sim = simulate_swimmer(p, progress=progress)
    ref = reference_dataset(p, sim)
    _, rec = reconstruct_reference(ref, scheme, head_fraction, n_control, degree)
    mask = cycle_mask(ref)
    names = ("normal_force", "shear_force", "bending_moment")
    bars = {"normal_force": 2.0, "shear_force": 2.0, "bending_moment": 0.3}
    method = {"normal_force": 7.0, "shear_force": 9.7, "bending_moment": 0.9}
    summary = {
        q: {
            "max_error_percent_of_peak": max_error_percent(ref[q], rec[q], mask),
            "peak": float(np.abs(ref[q].values[mask]).max()),
            "bar_percent": bars[q],
            "method_percent": method[q],
        }
        for q in names
    }
    summary["derivative_scheme"] = scheme

    # central differences converge to the same answer at first order in dt
    central = {}
    for spc in (p.steps_per_cycle, 2 * p.steps_per_cycle):
        pp = SwimmerParameters(**{**p.__dict__, "steps_per_cycle": spc})
        r2 = ref if spc == p.steps_per_cycle else reference_dataset(pp, simulate_swimmer(pp))
        _, rc = reconstruct_reference(r2, "central", head_fraction, n_control, degree)
        m2 = cycle_mask(r2)
        central[str(spc)] = {q: max_error_percent(r2[q], rc[q], m2) for q in names}
    summary["central_differences_by_steps_per_cycle"] = central

    # literal S36: a distributed muscle moment with a net torque
    pl = SwimmerParameters(**{**p.__dict__, "muscle": "distributed", "muscle_amplitude": p.muscle_amplitude / p.length})
    ref_l = reference_dataset(pl, simulate_swimmer(pl))
    _, rec_l = reconstruct_reference(ref_l, scheme, head_fraction, n_control, degree)
    ml = cycle_mask(ref_l)
    summary["literal_S36"] = {
        "muscle_amplitude": pl.muscle_amplitude,
        **{q: {"max_error_percent_of_peak": max_error_percent(ref_l[q], rec_l[q], ml)} for q in names},
        "note": "S36 read as a distributed moment per unit length has net torque A_m l sin(2 pi f t); "
        "M*(l) = -int m_muscle ds != 0 contradicts the free-end condition the reconstruction imposes",
    }

    # energy budget over the selected cycle (forward simulation, discrete energies)
    i0, i1 = np.flatnonzero(mask)[[0, -1]]

    def d(v):
        return float(ref[v].values[i1] - ref[v].values[i0])

    summary["energy_budget"] = {
        "external_work": d("external_work"),
        "kinetic_energy_change": d("kinetic_energy"),
        "elastic_energy_change": d("elastic_energy"),
        "numerical_dissipation": d("dissipated_energy"),
        "dissipation_fraction_of_work_input": d("dissipated_energy") / max(abs(d("external_work")), 1e-300),
        "note": (
            "work of the S34-S35 forces and the muscle moment = change of kinetic + elastic energy + backward-Euler "
            "dissipation; the dissipation is the remainder, reported to show its size (positive: the scheme dissipates)"
        ),
    }
    c = ref.centreline.values
    summary["tail_amplitude_over_length"] = float(np.ptp(c[mask, -1, 1]) / 2 / p.length)
    summary["parameters"] = {k: v for k, v in p.__dict__.items()}

    out = rec.rename({q: f"reconstructed_{q}" for q in names})
    for q in names:
        out[f"reference_{q}"] = ref[q]
    for v in ("elastic_moment", "muscle_moment"):
        out[v] = ref[v]
    out.attrs.update({k: ref.attrs[k] for k in ("cycle_start", "cycle_end")})
    return ref, out, summary


def offset_study(body, offsets, chosen, folder, surface_kw=None):
    """Method Fig. S4A on the Stokeslet body: net-force error against surface offset.

    ``body.interior = "rest"`` gives the field the non-physical interior of an immersed-boundary
    solution (fluid at rest inside the skin), so that surfaces whose sampling stencils reach
    into the body are penalised as in the method.
    """

    dump = body.write_dump(folder)
    kin, morph = body.kinematics([-1e-3, 1e-3]), body.morphology()
    exact = body.net_force()
    table = []
    for off in sorted(set(list(offsets) + [chosen])):
        sp = SurfaceParameters(offset=off, offset_unit="m", **(surface_kw or {}))
        with warnings.catch_warnings():  # the study sweeps offsets below 1.5 cells on purpose
            warnings.simplefilter("ignore", UserWarning)
            ff = fluid_forces([dump], kin, morph, CFDUnits(), body.viscosity, sp)
        F = ff.total_force.values[0]
        table.append(
            {
                "offset": off,
                "error_percent": float(100 * np.linalg.norm(F - exact) / np.linalg.norm(exact)),
                "force": F.tolist(),
            }
        )
    fine_dx = float(body.max_width / body.cells_across)
    summary = {
        "exact_force": exact.tolist(),
        "table": table,
        "chosen_offset": chosen,
        "finest_cell": fine_dx,
        "interior": body.interior,
        "chosen_error_percent": next(r["error_percent"] for r in table if r["offset"] == chosen),
    }
    return summary


def map_differences(reference, others, names=("fluid_force", "bending_moment")):
    """Max and rms difference of each dataset in ``others`` from ``reference`` over their common
    times, as a percentage of the reference's peak, for each variable in ``names`` (the lateral,
    y, component of vectors)."""
    out = {}
    for label, ds in others.items():
        common = np.intersect1d(reference.time.values, ds.time.values)
        a, b = reference.sel(time=common), ds.sel(time=common)
        row = {}
        for q in names:
            va = a[q].sel(component="y").values if "component" in a[q].dims else a[q].values
            vb = b[q].sel(component="y").values if "component" in b[q].dims else b[q].values
            peak = float(np.abs(va).max())
            row[q] = {
                "max_difference_percent_of_reference_peak": float(100 * np.abs(va - vb).max() / peak),
                "rms_difference_percent_of_reference_peak": float(100 * np.sqrt(np.mean((va - vb) ** 2)) / peak),
                "reference_peak": peak,
            }
        out[label] = row
    return out


def grid_study(cells_across, offset, folder, surface_kw=None):
    """Method Fig. S4B analogue: net-force error of the Stokeslet body (smooth interior) against
    the finest cell size, at a fixed surface offset and a fine surface mesh."""
    from pathlib import Path

    table = []
    for c in cells_across:
        body = StokesletBody(cells_across=c)
        dump = body.write_dump(Path(folder) / f"cells{c}" / "visit_dump.00000")
        with warnings.catch_warnings():  # coarse grids of the study put the offset under 1.5 cells
            warnings.simplefilter("ignore", UserWarning)
            ff = fluid_forces(
                [dump],
                body.kinematics([-1e-3, 1e-3]),
                body.morphology(),
                CFDUnits(),
                body.viscosity,
                SurfaceParameters(offset=offset, offset_unit="m", **(surface_kw or {})),
            )
        exact = body.net_force()
        err = np.linalg.norm(ff.total_force.values[0] - exact) / np.linalg.norm(exact)
        table.append({"cells_across": c, "finest_cell": body.max_width / c, "error_percent": float(100 * err)})
    return table


def ibamr_force_table(path):
    """IBAMR's ``*_Drag_force_struct_no_*`` table: t, inertia force (3), constraint force (3)."""

    return read_table(path, 7)


def interior_velocity_check(dump_paths, kin, shift=3.0):
    """How well the kinematics move with IBAMR's body: the fluid velocity sampled on the
    centreline (inside the immersed body) against the centreline velocity, at every dump after
    the first; and the same with the points shifted sideways by ``shift`` finest cells (a
    control that must fit worse)."""

    ki = KinematicsInterpolator(kin)
    rows = []
    for path in dump_paths:
        with VisItDump.open(path) as d:
            if d.time <= ki.t[0]:
                continue
            t = ki.check(d.time, str(path))
            x, v = ki.centreline(t)[3:-3], ki.velocity(t)[3:-3]
            row = {"time": t}
            for label, dx in (("on_body", 0.0), ("shifted", shift * float(np.max(d.dx[-1])))):
                u, _, _ = Sampler(d, "U").sample(x + np.array([0.0, dx, 0.0]))
                a, b = v[:, :2].ravel(), u[:, :2].ravel()
                row[label] = {
                    "correlation": float(np.corrcoef(a, b)[0, 1]),
                    "slope": float(a @ b / (a @ a)),
                    "rms_misfit": float(np.sqrt(np.mean((a - b) ** 2))),
                }
            rows.append(row)
    return rows


def eel3d_forces(
    dump_paths, kin, frame, morph, fluid_density, viscosity, offsets, surface_kw, control_kw, progress=None
):
    """``fluid_forces.nc`` of IBAMR's eel at each of ``offsets`` (finest cells): for the offsets the
    trial's own stages did not extract."""
    return {
        float(cells): fluid_forces(
            dump_paths,
            kin,
            morph,
            CFDUnits(nondimensional=True),
            viscosity,
            SurfaceParameters(cells, "cells", **surface_kw),
            frame,
            fluid_density,
            ControlVolume(**control_kw),
            progress=progress,
        )
        for cells in offsets
    }


def ibamr_eel3d_study(
    dump_paths,
    kin,
    frame,
    morph,
    fluid_density,
    viscosity,
    drag_table,
    forces,
    surface_kw,
    control_kw,
    window=(0.04, 0.2),
    progress=None,
):
    """Net fluid force on IBAMR's eel against IBAMR's own momentum-balance force.

    ``forces``: offset (finest cells) -> the trial's ``fluid_forces.nc`` at that offset (the
    trial's own and the offset stage's: nothing is extracted twice). For every offset: the raw
    offset-surface traction (the method's S1-S3) and the control-volume force on the body, at
    every dump, against IBAMR's "inertia force" (x, y), the rate of the free body's momentum;
    errors as |F - F_IBAMR| / max |F_IBAMR| over ``window``. Then the enclosed-momentum
    quadrature's convergence on one dump at the largest offset (half, once and twice the
    configured points per cell).
    """

    units = CFDUnits(nondimensional=True)
    finest = finest_cell(dump_paths, units)
    table = np.asarray(drag_table)
    out = {"offsets": [], "window": list(window), "finest_cell": finest}
    offsets = sorted(forces)
    for cells in offsets:
        ff = forces[cells]
        got = float(ff.attrs["surface_offset_in_finest_cells"])
        if abs(got - cells) > 1e-9:
            raise ValueError(f"the fluid forces given for {cells} cells were extracted at {got} cells")
        t = ff.time.values
        idx = [int(np.argmin(np.abs(table[:, 0] - ti))) for ti in t]
        ref = table[idx, 1:3]
        inside = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
        peak = float(np.abs(ref[inside]).max())
        F, R = ff.total_force.values[:, :2], ff.total_surface_traction.values[:, :2]
        err = np.linalg.norm(F - ref, axis=1) / peak
        raw = np.linalg.norm(R - ref, axis=1) / peak
        out["offsets"].append(
            {
                "offset_cells": float(cells),
                "offset": float(cells * finest),
                "times": t[inside].tolist(),
                "ibamr_force": ref[inside].tolist(),
                "corrected_force": F[inside].tolist(),
                "raw_traction": R[inside].tolist(),
                "momentum_flux": ff.total_momentum_flux.values[inside, :2].tolist(),
                "momentum_rate": ff.total_momentum_rate.values[inside, :2].tolist(),
                "corrected_error_over_peak": err[inside].tolist(),
                "raw_error_over_peak": raw[inside].tolist(),
                "max_corrected_error_over_peak": float(err[inside].max()),
                "raw_over_ibamr_magnitude": (
                    np.linalg.norm(R, axis=1)[inside] / np.linalg.norm(ref, axis=1)[inside]
                ).tolist(),
                "rate_scheme": [str(v) for v in ff.rate_scheme.values[inside]],
                "body_volume_used": ff.attrs.get("body_volume_used"),
                "enclosed_volume": float(ff.enclosed_volume.values.mean()),
            }
        )
    # the enclosed-momentum quadrature converges: one dump at the last offset, coarser and finer rules
    probe = dump_paths[len(dump_paths) // 2 + 1 if len(dump_paths) > 2 else -1]
    rows = []
    for ppc in (0.5 * control_kw["points_per_cell"], control_kw["points_per_cell"], 2 * control_kw["points_per_cell"]):
        ch = ibamr_chunk(
            [probe],
            kin,
            frame,
            morph,
            units,
            fluid_density,
            viscosity,
            SurfaceParameters(offsets[-1], "cells", **surface_kw),
            ControlVolume(**{**control_kw, "points_per_cell": ppc}),
            finest,
        )
        P = ch.enclosed_momentum.values[0].sum(0) * 2 * float(ch.s.values[0])
        rows.append({"points_per_cell": ppc, "enclosed_momentum": P.tolist()})
    ref = np.array(rows[-1]["enclosed_momentum"])
    for r in rows:
        r["difference_from_finest_over_its_size"] = float(
            np.linalg.norm(np.array(r["enclosed_momentum"]) - ref) / np.linalg.norm(ref)
        )
    out["quadrature_convergence"] = {
        "time": float(ch.time.values[0]),
        "offset_cells": float(offsets[-1]),
        "rules": rows,
    }
    return out


def ibamr_eel3d_internal_study(
    dump_paths,
    kin,
    frame,
    morph,
    fluid,
    internal,
    internal_raw,
    fluid_density,
    viscosity,
    units,
    window=(0.04, 0.2),
    bins=10,
    band_cells=2.5,
    pressure_reference=None,
    progress=None,
):
    """N, Q and M on IBAMR's eel from the inverse against the flow route (:mod:`fishbeam.flowroute`).

    ``internal`` is the trial's ``internal_forces.nc`` (the inverse on the corrected fluid forces
    ``fluid``), ``internal_raw`` the inverse on the raw offset-surface traction. At every dump in
    ``window``: the differences along s as fractions of that dump's peak |N|, |Q|, |M| from the
    flow (largest and rms), the flow route's closure at the tail (F and C there are the
    structure's net force and moment on the fluid, zero in IBAMR's own constraint-force output),
    and the fluid force per ``1 / bins`` of the length implied by the flow (the body's momentum
    rate minus the change of the transmitted force) against fishbeam's, corrected and raw.
    """
    from .flowroute import flow_internal_forces

    length = float(internal.s.values[-1])
    edges = np.linspace(0.0, length, bins + 1)
    stations = np.union1d(internal.s.values, edges)
    flow = flow_internal_forces(
        dump_paths,
        kin,
        frame,
        morph,
        units,
        fluid_density,
        viscosity,
        stations,
        band_cells=band_cells,
        pressure_reference=pressure_reference,
        progress=progress,
    )
    t = flow.time.values
    keep = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    flow = flow.isel(time=np.flatnonzero(keep))
    ki = KinematicsInterpolator(kin)
    rho_A = np.interp(stations, morph.s.values, (morph.density * morph.area).values)
    seg_edges = np.linspace(0.0, length, fluid.sizes["s"] + 1)
    rows = []
    names = {"normal_force": "N", "shear_force": "Q", "bending_moment": "M"}
    for k, tk in enumerate(flow.time.values):
        row = {"time": float(tk)}
        for route, ds in (("inverse", internal), ("inverse_raw_traction", internal_raw)):
            at = ds.interp(time=tk).interp(s=stations)
            for var, short in names.items():
                ref = flow[var].values[k]
                peak = float(np.abs(ref).max())
                d = at[var].values - ref
                row[f"{route}_{short}_max_over_peak"] = float(np.abs(d).max() / peak)
                row[f"{route}_{short}_rms_over_peak"] = float(np.sqrt(np.mean(d**2)) / peak)
        for var, short in names.items():
            v = flow[var].values[k]
            row[f"flow_{short}_peak"] = float(np.abs(v).max())
            row[f"flow_{short}_at_tail_over_peak"] = float(abs(v[-1]) / np.abs(v).max())
        # fluid force per bin: implied by the flow, and fishbeam's (world x, y)
        eps = 1e-4 * float(np.min(np.diff(ki.t)))
        acc = (ki.velocity(tk + eps) - ki.velocity(tk - eps)) / (2 * eps)
        acc = np.stack([np.interp(stations, ki.s, acc[:, c]) for c in range(3)], 1)
        F = flow.transmitted_force.values[k]
        implied, corrected, raw = [], [], []
        for a, b in zip(edges[:-1], edges[1:]):
            inside = (stations >= a - 1e-12) & (stations <= b + 1e-12)
            inertia = np.trapezoid(rho_A[inside, None] * acc[inside], stations[inside], axis=0)
            ia, ib = int(np.argmin(np.abs(stations - a))), int(np.argmin(np.abs(stations - b)))
            implied.append((inertia - (F[ib] - F[ia]))[:2])
            segs = (seg_edges[:-1] >= a - 1e-12) & (seg_edges[1:] <= b + 1e-12)
            width = np.diff(seg_edges)[segs, None]
            ff = fluid.interp(time=tk)
            corrected.append((ff.force_world.values[segs] * width).sum(0)[:2])
            raw.append((ff.surface_force.values[segs] * width).sum(0)[:2])
        implied, corrected, raw = np.array(implied), np.array(corrected), np.array(raw)
        peak = float(np.abs(implied).max())
        row["bin_force_implied"] = implied.tolist()
        row["bin_force_corrected"] = corrected.tolist()
        row["bin_force_raw"] = raw.tolist()
        row["bin_corrected_max_over_peak"] = float(np.abs(corrected - implied).max() / peak)
        row["bin_raw_max_over_peak"] = float(np.abs(raw - implied).max() / peak)
        rows.append(row)
    summary = {"window": list(window), "band_cells": band_cells, "bins": bins, "dumps": rows}
    for key in rows[0]:
        if key.endswith("_over_peak"):
            summary[f"largest_{key}"] = max(r[key] for r in rows)
    profiles = {
        "s": stations.tolist(),
        "times": flow.time.values.tolist(),
        "flow": {short: flow[var].values.tolist() for var, short in names.items()},
        "inverse": {
            short: internal[var].interp(time=flow.time.values).interp(s=stations).values.tolist()
            for var, short in names.items()
        },
        "inverse_raw_traction": {
            short: internal_raw[var].interp(time=flow.time.values).interp(s=stations).values.tolist()
            for var, short in names.items()
        },
        "bin_edges": edges.tolist(),
    }
    summary["profiles"] = profiles
    summary["net_body_force"] = flow.net_body_force.values.tolist()
    summary["region_points"] = flow.region_points.values.tolist()
    return flow, summary
