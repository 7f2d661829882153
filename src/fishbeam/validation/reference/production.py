"""IBAMR-format dumps of production size around the bundled larva: the scale tests and benchmarks.

The method's larva runs used a finest cell of 15.1 um on a 3.8 mm larva, about l/250; IBAMR's
load balancer cuts every level into patches of at most 32^3 cells (or smaller, with more ranks).
:func:`write_production_dumps` writes such a hierarchy (4 levels of ratio 2 down to l/250, the
finest box around the body at the dumps' times, every level tiled into patches of at most
``max_patch`` cells per axis, spread over ``n_files`` processor-cluster files) with the variables
IBAMR writes (node U, P, Omega; cell F, Div U), in mm, ms and mg. The first dump is written whole;
the others are copies whose P and U (what fishbeam reads) are rewritten for their own time, so
that the variables nobody reads are not compressed again for every dump. The flow is smooth and
changes with time; its values do not matter for cost (they compress about as well as real flow).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import h5py
import numpy as np

from fishbeam.validation.reference.dumps import tiled_hierarchy, write_visit_dump
from fishbeam.validation.reference.larva import LarvaTrial

MM = 1e-3  # the dumps' length unit [m]; time in ms, mass in mg


def production_fields(t, extra=True):
    """Field functions of :func:`fishbeam.validation.reference.dumps.write_visit_dump` at time ``t`` [ms]."""

    def u(x):
        return 1e-2 * np.stack([1 + t * x[:, 1] * x[:, 2], x[:, 0] - t * x[:, 2], x[:, 0] * x[:, 1] + t], 1)

    def p(x):
        return 1e-4 * (x[:, 0] * x[:, 1] - t * x[:, 2])[:, None]

    def omega(x):
        return 0.3 * u(x)[:, ::-1]

    def div(x):
        return 1e-6 * (x[:, 0] + x[:, 1])[:, None]

    fields = {"U": (u, False), "P": (p, False)}
    if extra:
        fields.update({"Omega": (omega, False), "F": (omega, True), "Div U": (div, True)})
    return fields


def production_hierarchy(larva: LarvaTrial, times, max_patch=32, cells_per_length=250):
    """4 levels of ratio 2 in mm: level 0 over 7 x 3.5 x 3.5 body lengths, the finest (l /
    ``cells_per_length``) around the body at ``times`` [s], the two between grown by 0.3 l and 0.9 l."""
    l = larva.length
    s = np.linspace(0, l, 101)
    pts = np.concatenate([larva.centreline_world(t, s) for t in times])
    pad = 0.6 * max(larva.max_width, larva.max_height) + 0.08 * l
    lo, hi = pts.min(0) - pad, pts.max(0) + pad
    dx0 = 8 * l / cells_per_length
    n0 = np.ceil(np.array([7.0, 3.5, 3.5]) * l / dx0).astype(int)
    xlo = 0.5 * (lo + hi) - n0 * dx0 / 2
    boxes = [(lo - 0.9 * l, hi + 0.9 * l), (lo - 0.3 * l, hi + 0.3 * l), (lo, hi)]
    return tiled_hierarchy(xlo / MM, (xlo + n0 * dx0) / MM, n0, [(a / MM, b / MM) for a, b in boxes], 2, max_patch)


def write_production_dumps(viz_dir, n_dumps=3, max_patch=32, n_files=8, extra=True, first=10):
    """Write ``n_dumps`` dumps (iterations 0, 40, ...) of the bundled larva's dump times from
    ``first`` on into ``viz_dir``; returns (the hierarchy's levels, the dump folders)."""
    larva = LarvaTrial()
    times = larva.dump_times()[first : first + n_dumps]
    x0, levels = production_hierarchy(larva, times, max_patch)
    viz = Path(viz_dir)
    folders = [
        write_visit_dump(
            viz / "visit_dump.00000",
            times[0] / MM,
            0,
            x0,
            levels,
            production_fields(times[0] / MM, extra),
            n_clusters=n_files,
        )
    ]
    for k in range(1, n_dumps):
        folders.append(_rewrite_flow(folders[0], viz / f"visit_dump.{40 * k:05d}", times[k] / MM, 40 * k))
    (viz / "dumps.visit").write_text("".join(f"{f.name}/summary.samrai\n" for f in folders))
    return levels, folders


def _rewrite_flow(src, dst, t, iteration):
    """Copy dump ``src`` to ``dst`` with P and U evaluated at time ``t`` (CFD units)."""
    shutil.copytree(src, dst)
    fields = production_fields(t, extra=False)
    with h5py.File(dst / "summary.samrai", "r+") as f:
        b = f["BASIC_INFO"]
        b["time"][0] = t
        b["time_step_number"][0] = iteration
        xlo, dx = b["XLO"][()], b["dx"][()]
        pmap, pext = f["extents/patch_map"][()], f["extents/patch_extents"][()]
        ranges, handles = {}, {}
        try:
            for m, e in zip(pmap, pext):
                cl = int(m["file_cluster_number"])
                if cl not in handles:
                    handles[cl] = h5py.File(dst / f"processor_cluster.{cl:05d}.samrai", "r+")
                L = int(m["level_number"])
                g = handles[cl][
                    f"processor.{int(m['processor_number']):05d}/level.{L:05d}/patch.{int(m['patch_number']):05d}"
                ]
                axes = [xlo[d] + np.arange(e["lower"][d], e["upper"][d] + 2) * dx[L][d] for d in range(3)]
                x = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3, order="F")
                for name, (fn, _) in fields.items():
                    vals = fn(x)
                    comps = [name] if vals.shape[1] == 1 else [f"{name}.{k:02d}" for k in range(vals.shape[1])]
                    for k, comp in enumerate(comps):
                        g[comp][...] = vals[:, k].astype(">f4")
                        ranges.setdefault(comp, []).append((vals[:, k].min(), vals[:, k].max()))
        finally:
            for h in handles.values():
                h.close()
        for comp, rows in ranges.items():
            table = f[f"extents/{comp}-Extents"][()]
            table["min"], table["max"] = np.array(rows)[:, 0], np.array(rows)[:, 1]
            f[f"extents/{comp}-Extents"][...] = table
    return dst
