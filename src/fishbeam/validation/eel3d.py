"""IBAMR's eel3d run against IBAMR's own force and power, and the inverse against N, Q, M taken
straight from its flow (section 6 of the method, on real immersed-boundary output)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from fishbeam.adapters.eel3d_files import read_table
from fishbeam.body.kinematics import KinematicsInterpolator
from fishbeam.fluid.dataset import segment_edges, segment_lengths
from fishbeam.fluid.ibamr.extraction import IBAMRCase, finest_cell, extract_fluid_forces, ibamr_chunk
from fishbeam.fluid.ibamr.reader import VisItDump
from fishbeam.fluid.ibamr.sampler import Sampler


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


def _at_offset(case: IBAMRCase, cells) -> IBAMRCase:
    """The case with its surface ``cells`` finest cells from the skin."""
    return replace(case, surface=replace(case.surface, offset=float(cells), offset_unit="cells"))


def eel3d_forces(dump_paths, kin, frame, morph, *, case: IBAMRCase, offsets, progress=None):
    """``fluid_forces.nc`` of IBAMR's eel at each of ``offsets`` (finest cells; the rest of the
    extraction as ``case``): for the offsets the trial's own stages did not extract."""
    return {
        float(cells): extract_fluid_forces(
            dump_paths, kin, morph, _at_offset(case, cells), frame=frame, progress=progress
        )
        for cells in offsets
    }


def ibamr_eel3d_study(
    dump_paths,
    kin,
    frame,
    morph,
    *,
    case: IBAMRCase,
    drag_table,
    forces,
    window=(0.04, 0.2),
):
    """Net fluid force on IBAMR's eel against IBAMR's own momentum-balance force.

    ``forces``: offset (finest cells) -> the trial's ``fluid_forces.nc`` at that offset (the
    trial's own and the offset stage's: nothing is extracted twice). For every offset: the raw
    offset-surface traction (the method's S1-S3) and the control-volume force on the body, at
    every dump, against IBAMR's "inertia force" (x, y), the rate of the free body's momentum;
    errors as ``|F - F_IBAMR| / max |F_IBAMR|`` over ``window``. Then the enclosed-momentum
    quadrature's convergence on one dump at the largest offset (half, once and twice the
    configured points per cell; the rest of the extraction as ``case``).
    """
    finest = finest_cell(dump_paths, case.units)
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
    ppc0 = case.control.points_per_cell
    for ppc in (0.5 * ppc0, ppc0, 2 * ppc0):
        rule = replace(_at_offset(case, offsets[-1]), control=replace(case.control, points_per_cell=ppc))
        ch = ibamr_chunk([probe], kin, frame, morph, rule, finest=finest)
        P = (ch.enclosed_momentum.values[0] * segment_lengths(ch)[:, None]).sum(0)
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
    *,
    internal_raw,
    case: IBAMRCase,
    window=(0.04, 0.2),
    bins=10,
    band_cells=2.5,
    progress=None,
):
    """N, Q and M on IBAMR's eel from the inverse against the flow route (:mod:`fishbeam.fluid.ibamr.flowroute`).

    ``internal`` is the trial's ``internal_forces.nc`` (the inverse on the corrected fluid forces
    ``fluid``), ``internal_raw`` the inverse on the raw offset-surface traction. At every dump in
    ``window``: the differences along s as fractions of that dump's peak ``|N|``, ``|Q|``, ``|M|`` from the
    flow (largest and rms), the flow route's closure at the tail (F and C there are the
    structure's net force and moment on the fluid, zero in IBAMR's own constraint-force output),
    and the fluid force per ``1 / bins`` of the length implied by the flow (the body's momentum
    rate minus the change of the transmitted force) against fishbeam's, corrected and raw.
    """
    from fishbeam.fluid.ibamr.flowroute import flow_internal_forces

    length = float(internal.s.values[-1])
    edges = np.linspace(0.0, length, bins + 1)
    stations = np.union1d(internal.s.values, edges)
    flow = flow_internal_forces(
        dump_paths,
        kin,
        frame,
        morph,
        case=case,
        stations=stations,
        band_cells=band_cells,
        progress=progress,
    )
    t = flow.time.values
    keep = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    flow = flow.isel(time=np.flatnonzero(keep))
    ki = KinematicsInterpolator(kin)
    rho_A = np.interp(stations, morph.s.values, (morph.density * morph.area).values)
    seg_edges = segment_edges(fluid)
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
