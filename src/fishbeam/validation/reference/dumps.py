"""A writer of IBAMR-format VisIt dumps (SAMRAI VisItDataWriter layout, multi-level).

Used by the tests and the bundled default trial. It writes what real IBAMR output holds
(compare the real IBAMR output in data/ibamr-eel3d): ``summary.samrai`` with ``BASIC_INFO`` (big-endian
scalars with an int8 ``Type`` attribute; little-endian ``dx`` and ratio tables) and ``extents``
(compound ``patch_map``, ``patch_extents`` and per-component min/max), and
``processor_cluster.CCCCC.samrai`` files of 1-D big-endian float32 patch data, chunked, with
shuffle and deflate.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

TYPE_DOUBLE, TYPE_FLOAT, TYPE_INT, TYPE_STRING = 5, 6, 7, 8


@dataclass
class Level:
    """One level: cell size and patch index boxes (inclusive cell indices of this level)."""

    dx: np.ndarray
    boxes: list  # [(lower, upper)]
    ratio: tuple | None = None


def _be(ds_value, dtype):
    return np.asarray(ds_value, dtype=np.dtype(dtype).newbyteorder(">"))


def _put(group, name, value, dtype, type_code):
    ds = group.create_dataset(name, data=_be(np.atleast_1d(value), dtype))
    ds.attrs.create("Type", np.int8(type_code), dtype=">i1")


def _put_str(group, name, values):
    values = [v.encode() for v in np.atleast_1d(values)]
    n = max(len(v) for v in values) + 1
    ds = group.create_dataset(name, data=np.array(values, dtype=f"S{n}"))
    ds.attrs.create("Type", np.int8(TYPE_STRING), dtype=">i1")


def uniform_hierarchy(xlo, xup, n0, refine_boxes, ratio=4, split=2):
    """Levels for a box domain: level 0 of ``n0`` cells, then one level per box in
    ``refine_boxes`` ((lo, hi) physical corners), each refined by ``ratio`` and split into
    ``split`` patches along x (so that patch boundaries are exercised)."""
    xlo, xup, n0 = np.asarray(xlo, float), np.asarray(xup, float), np.asarray(n0, int)
    dx0 = (xup - xlo) / n0
    levels = [Level(dx0, _split_box(np.zeros_like(n0), n0 - 1, split))]
    dx = dx0
    for lo, hi in refine_boxes:
        dx = dx / ratio
        ilo = np.floor((np.asarray(lo) - xlo) / dx).astype(int)
        ihi = np.ceil((np.asarray(hi) - xlo) / dx).astype(int) - 1
        # align to the coarser grid so that fine patches nest in coarse cells
        ilo = (ilo // ratio) * ratio
        ihi = ((ihi + 1 + ratio - 1) // ratio) * ratio - 1
        levels.append(Level(dx.copy(), _split_box(ilo, ihi, split), (ratio,) * len(dx)))
    return xlo, levels


def tiled_hierarchy(xlo, xup, n0, refine_boxes, ratio=2, max_patch=32):
    """Levels for a box domain tiled the way SAMRAI's load balancer cuts them: level 0 of ``n0``
    cells, then one level per ``(lo, hi)`` physical box of ``refine_boxes``, each ``ratio`` times
    finer than the one before and nested in it, every level cut into patches of at most
    ``max_patch`` cells along each axis (production IBAMR runs: hundreds to thousands of patches)."""
    xlo, xup, n0 = np.asarray(xlo, float), np.asarray(xup, float), np.asarray(n0, int)
    dx = (xup - xlo) / n0
    levels = [Level(dx, _tile_box(np.zeros_like(n0), n0 - 1, max_patch))]
    clo, chi = np.zeros_like(n0), n0 - 1  # the coarser level's box, in its own cells
    for lo, hi in refine_boxes:
        dx = dx / ratio
        ilo = np.floor((np.asarray(lo) - xlo) / dx).astype(int)
        ihi = np.ceil((np.asarray(hi) - xlo) / dx).astype(int) - 1
        ilo = np.maximum((ilo // ratio) * ratio, (clo + 1) * ratio)  # nested, one coarse cell inside
        ihi = np.minimum(((ihi + ratio) // ratio) * ratio - 1, chi * ratio - 1)
        levels.append(Level(dx.copy(), _tile_box(ilo, ihi, max_patch), (ratio,) * len(dx)))
        clo, chi = ilo, ihi
    return xlo, levels


def _tile_box(lo, hi, size):
    """Cut the inclusive cell box ``lo..hi`` into boxes of at most ``size`` cells along each axis."""
    lo, hi = np.asarray(lo), np.asarray(hi)
    cuts = [np.append(np.arange(a, b + 1, size), b + 1) for a, b in zip(lo, hi)]
    boxes = []
    for starts in itertools.product(*[list(zip(c[:-1], c[1:] - 1)) for c in cuts]):
        boxes.append((np.array([a for a, _ in starts]), np.array([b for _, b in starts])))
    return boxes


def _split_box(lo, hi, parts):
    lo, hi = np.asarray(lo), np.asarray(hi)
    n = hi[0] - lo[0] + 1
    cuts = np.linspace(0, n, min(parts, n) + 1).astype(int)
    boxes = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        l, u = lo.copy(), hi.copy()
        l[0], u[0] = lo[0] + a, lo[0] + b - 1
        boxes.append((l, u))
    return boxes


def write_visit_dump(folder, time, iteration, xlo, levels, fields: dict, *, n_clusters=2, double=False):
    """Write one dump folder ``visit_dump.NNNNN``.

    Parameters
    ----------
    folder : path of the dump folder to create
    time : float; iteration : int
    xlo : (dim,) domain lower corner
    levels : list of :class:`Level`
    fields : name -> (function(points (N, dim)) -> values (N, depth), cell_centred: bool)
    n_clusters : number of processor-cluster files (patches assigned round-robin per level)
    double : patch data as 64-bit floats (IBAMR's double-precision output) instead of 32-bit
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    xlo = np.asarray(xlo, float)
    dim = xlo.size
    names = list(fields)
    evaluated = {}
    patch_rows = []
    for L, lev in enumerate(levels):
        for pn, (lo, hi) in enumerate(lev.boxes):
            proc = pn % n_clusters
            patch_rows.append((L, pn, proc, np.asarray(lo), np.asarray(hi)))
    mins = {}
    maxs = {}
    files = {c: h5py.File(folder / f"processor_cluster.{c:05d}.samrai", "w") for c in range(n_clusters)}
    try:
        for L, pn, proc, lo, hi in patch_rows:
            dx = levels[L].dx
            g = files[proc].require_group(f"processor.{proc:05d}/level.{L:05d}/patch.{pn:05d}")
            for name in names:
                fn, cell = fields[name]
                extra = 0 if cell else 1
                shape = tuple(hi - lo + 1 + extra)
                grids = [
                    xlo[d] + (np.arange(lo[d], lo[d] + shape[d]) + (0.5 if cell else 0.0)) * dx[d] for d in range(dim)
                ]
                mesh = np.stack(np.meshgrid(*grids, indexing="ij"), axis=-1).reshape(-1, dim, order="F")
                vals = np.asarray(fn(mesh), float).reshape(mesh.shape[0], -1)
                depth = vals.shape[1]
                comps = [name] if depth == 1 else [f"{name}.{k:02d}" for k in range(depth)]
                evaluated[name] = (depth, cell)
                for k, comp in enumerate(comps):
                    data = vals[:, k].astype(">f8" if double else ">f4")
                    ds = g.create_dataset(
                        comp,
                        data=data,
                        chunks=(min(4096, data.size),),
                        shuffle=True,
                        compression="gzip",
                        compression_opts=4,
                    )
                    ds.attrs.create("Type", np.int8(TYPE_DOUBLE if double else TYPE_FLOAT), dtype=">i1")
                    key = (comp, L, pn)
                    mins[key], maxs[key] = float(data.min()), float(data.max())
    finally:
        for f in files.values():
            f.close()

    with h5py.File(folder / "summary.samrai", "w") as f:
        b = f.create_group("BASIC_INFO")
        nl = len(levels)
        _put(b, "VDR_version_number", 2.0, "f4", TYPE_FLOAT)
        _put(b, "XLO", np.pad(xlo, (0, 3 - dim)), "f8", TYPE_DOUBLE)
        b.create_dataset("dx", data=np.array([np.pad(l.dx, (0, 3 - dim)) for l in levels], dtype="<f8"))
        ratios = [[-1] * 3] + [list(l.ratio) + [1] * (3 - dim) for l in levels[1:]]
        b.create_dataset("ratios_to_coarser_levels", data=np.array(ratios, dtype="<i4"))
        _put_str(b, "grid_type", "CARTESIAN")
        _put(b, "number_dimensions_of_problem", dim, "i4", TYPE_INT)
        _put(b, "number_file_clusters", n_clusters, "i4", TYPE_INT)
        _put(b, "number_processors", n_clusters, "i4", TYPE_INT)
        _put(b, "number_global_patches", len(patch_rows), "i4", TYPE_INT)
        _put(b, "number_levels", nl, "i4", TYPE_INT)
        _put(b, "number_patches_at_level", [len(l.boxes) for l in levels], "i4", TYPE_INT)
        _put(b, "number_visit_variables", len(names), "i4", TYPE_INT)
        _put(b, "scaling", np.ones(len(names)), "f8", TYPE_DOUBLE)
        _put(b, "time", float(time), "f8", TYPE_DOUBLE)
        _put_str(b, "time_of_dump", "written by fishbeam.validation.reference.dumps")
        _put(b, "time_step_number", int(iteration), "i4", TYPE_INT)
        _put(b, "var_cell_centered", [int(evaluated[n][1]) for n in names], "i4", TYPE_INT)
        _put_str(b, "var_names", names)
        _put(b, "var_number_components", [evaluated[n][0] for n in names], "i4", TYPE_INT)
        b.create_dataset("var_number_ghosts", data=np.zeros((len(names), 3), dtype="<i4"))
        e = f.create_group("extents")
        pm = np.array(
            [(r[2], r[2], r[0], r[1]) for r in patch_rows],
            dtype=[
                ("processor_number", "<i4"),
                ("file_cluster_number", "<i4"),
                ("level_number", "<i4"),
                ("patch_number", "<i4"),
            ],
        )
        e.create_dataset("patch_map", data=pm)
        pe = np.zeros(
            len(patch_rows),
            dtype=[("lower", "<i4", (3,)), ("upper", "<i4", (3,)), ("xlo", "<f8", (3,)), ("xup", "<f8", (3,))],
        )
        for i, (L, _pn, _proc, lo, hi) in enumerate(patch_rows):
            dx = levels[L].dx
            pe[i]["lower"][:dim], pe[i]["upper"][:dim] = lo, hi
            pe[i]["xlo"][:dim] = xlo + dx * lo
            pe[i]["xup"][:dim] = xlo + dx * (hi + 1)
        e.create_dataset("patch_extents", data=pe)
        ext_dtype = [
            ("data_is_defined", "i1"),
            ("material_composition_flag", "<i4"),
            ("species_composition_flag", "<i4"),
            ("min", "<f8"),
            ("max", "<f8"),
        ]
        for name in names:
            depth, _ = evaluated[name]
            comps = [name] if depth == 1 else [f"{name}.{k:02d}" for k in range(depth)]
            for comp in comps:
                rows = np.array(
                    [(1, 2, 2, mins[(comp, r[0], r[1])], maxs[(comp, r[0], r[1])]) for r in patch_rows], dtype=ext_dtype
                )
                e.create_dataset(f"{comp}-Extents", data=rows)
    return folder


def write_dumps(viz_dir, times_cfd, iterations, xlo, levels_for, fields_for, *, n_clusters=2, double=False):
    """Write a ``viz_*`` folder of dumps plus its ``dumps.visit`` index.

    ``levels_for(i)`` and ``fields_for(i)`` give the hierarchy and fields of dump ``i``.
    """
    viz_dir = Path(viz_dir)
    viz_dir.mkdir(parents=True, exist_ok=True)
    lines = []
    for i, (t, it) in enumerate(zip(times_cfd, iterations)):
        name = f"visit_dump.{int(it):05d}"
        write_visit_dump(viz_dir / name, t, it, xlo, levels_for(i), fields_for(i), n_clusters=n_clusters, double=double)
        lines.append(f"{name}/summary.samrai")
    (viz_dir / "dumps.visit").write_text("\n".join(lines) + "\n")
    return viz_dir
