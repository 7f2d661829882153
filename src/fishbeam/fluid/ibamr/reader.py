"""Reading IBAMR's VisIt dumps (SAMRAI ``VisItDataWriter`` format), lazily.

A dump folder ``visit_dump.NNNNN/`` holds ``summary.samrai`` (hierarchy metadata, HDF5) and
``processor_cluster.CCCCC.samrai`` files (patch data). Every layout fact is read from the
files' own metadata: dimension, levels, patch boxes, the processor and cluster file of each
patch, variables with their centring and depth. Patch data are opened only when asked for, and
the reader counts the patches and bytes it has read.

Facts from real IBAMR output (data/ibamr-eel3d, written by IBAMR itself) that this reader relies on:
patch datasets live at ``processor.PPPPP/level.LLLLL/patch.NNNNN/<name>`` with ``NNNNN`` the
``patch_number`` column of ``/extents/patch_map`` (numbered per level, across processors);
depth-1 variables are named as such, deeper ones ``name.00``, ``name.01``, ...; data are 1-D
float32 (either byte order; h5py converts), x fastest; names may hold spaces (``Div U``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from fishbeam.fluid.ibamr.hdf5_chunks import read_into
from fishbeam.io import InputError


@dataclass(frozen=True)
class Patch:
    """One patch of the hierarchy (index boxes are inclusive cell indices of its level)."""

    index: int  # row in patch_map
    level: int
    number: int  # patch number within its level
    processor: int
    cluster: int
    lower: tuple
    upper: tuple
    xlo: tuple
    xup: tuple


@dataclass(frozen=True)
class Variable:
    name: str
    depth: int
    cell_centred: bool

    @property
    def components(self):
        return [self.name] if self.depth == 1 else [f"{self.name}.{k:02d}" for k in range(self.depth)]


def _patches(pmap, pext, dim):
    """The summary's patches from its ``patch_map`` and ``patch_extents`` tables, built from
    whole columns (a production dump lists hundreds to thousands of patches; record by record,
    field by field, this took about 5 ms a dump on h1's 602 patches)."""
    columns = [pmap[k].tolist() for k in ("level_number", "patch_number", "processor_number", "file_cluster_number")]
    boxes = [[tuple(r) for r in pext[k][:, :dim].tolist()] for k in ("lower", "upper", "xlo", "xup")]
    return [Patch(i, *row) for i, row in enumerate(zip(*columns, *boxes))]


def _scalar(ds):
    v = ds[()]
    return v[0] if np.ndim(v) else v


def _str(v):
    return v.decode() if isinstance(v, bytes) else str(v)


@dataclass
class VisItDump:
    """Metadata of one VisIt dump and lazy access to its patch data.

    Use :meth:`open`. Attributes are in the CFD's own units.
    """

    path: Path
    time: float
    iteration: int
    dim: int
    n_levels: int
    dx: np.ndarray  # (levels, dim)
    xlo: np.ndarray  # (dim,)
    ratios: np.ndarray  # (levels, dim); level 0 holds -1
    variables: dict
    patches: list
    extents: dict = field(default_factory=dict)  # component -> (min, max) from the summary
    patches_read: set = field(default_factory=set)
    bytes_read: int = 0
    _files: dict = field(default_factory=dict, repr=False)

    # -- opening ---------------------------------------------------------------------------
    @classmethod
    def open(cls, folder) -> "VisItDump":
        """Read ``summary.samrai`` of a dump folder (or the summary file itself)."""
        folder = Path(folder)
        summary = folder if folder.name == "summary.samrai" else folder / "summary.samrai"
        folder = summary.parent
        if not summary.exists():
            raise InputError(f"{summary}: missing (not an IBAMR VisIt dump folder)")
        try:
            with h5py.File(summary, "r") as f:
                b = f["BASIC_INFO"]
                dim = int(_scalar(b["number_dimensions_of_problem"]))
                n_levels = int(_scalar(b["number_levels"]))
                dx = np.asarray(b["dx"][()], float).reshape(n_levels, -1)[:, :dim]
                xlo = np.asarray(b["XLO"][()], float)[:dim]
                ratios = np.asarray(b["ratios_to_coarser_levels"][()]).reshape(n_levels, -1)[:, :dim]
                names = [_str(n) for n in b["var_names"][()]]
                depth = np.asarray(b["var_number_components"][()]).ravel()
                cell = np.asarray(
                    b["var_cell_centred"][()] if "var_cell_centred" in b else b["var_cell_centered"][()]
                ).ravel()
                variables = {n: Variable(n, int(d), bool(c)) for n, d, c in zip(names, depth, cell)}
                patches = _patches(f["extents/patch_map"][()], f["extents/patch_extents"][()], dim)
                extents = {}
                for var in variables.values():
                    for comp in var.components:
                        key = f"extents/{comp}-Extents"
                        if key in f:
                            rows = f[key][()]
                            extents[comp] = (float(np.min(rows["min"])), float(np.max(rows["max"])))
                time = float(_scalar(b["time"]))
                iteration = int(_scalar(b["time_step_number"]))
        except InputError:
            raise
        except (OSError, KeyError, ValueError) as exc:
            raise InputError(f"{summary}: not a readable SAMRAI summary ({exc})") from exc
        return cls(folder, time, iteration, dim, n_levels, dx, xlo, ratios, variables, patches, extents)

    # -- patch data ------------------------------------------------------------------------
    def patches_at(self, level):
        return [p for p in self.patches if p.level == level]

    def data_shape(self, patch: Patch, variable: str):
        extra = 0 if self.variables[variable].cell_centred else 1
        return tuple(u - l + 1 + extra for l, u in zip(patch.lower, patch.upper))

    def variable(self, name) -> Variable:
        if name not in self.variables:
            raise InputError(
                f"{self.path / 'summary.samrai'}: variable '{name}' is not in the dump "
                f"(has: {', '.join(self.variables)})"
            )
        return self.variables[name]

    def _file(self, cluster):
        if cluster not in self._files:
            path = self.path / f"processor_cluster.{cluster:05d}.samrai"
            if not path.exists():
                raise InputError(f"{path}: missing (the summary lists patches in it)")
            try:
                self._files[cluster] = h5py.File(path, "r")
            except OSError as exc:
                raise InputError(f"{path}: cannot be opened as HDF5 (truncated or corrupt?): {exc}") from exc
        return self._files[cluster]

    def read(self, patch: Patch, variable: str) -> np.ndarray:
        """Patch data of a variable, shape ``data_shape + (depth,)``, float64."""
        shape = self.data_shape(patch, variable)
        comps = self.read_stored(patch, variable)
        out = np.empty(shape + (comps.shape[0],))
        for k, flat in enumerate(comps):
            out[..., k] = flat.reshape(shape, order="F")
        return out

    def read_stored(self, patch: Patch, variable: str) -> np.ndarray:
        """Patch data of a variable as the file stores it: (depth, n) in the file's precision, each
        component's values in the file's order (Fortran order of ``data_shape``), checked (the
        count the summary's box needs, every value finite)."""
        var = self.variable(variable)
        f = self._file(patch.cluster)
        group = f"processor.{patch.processor:05d}/level.{patch.level:05d}/patch.{patch.number:05d}"
        n = int(np.prod(self.data_shape(patch, variable)))
        out = None
        first = f"{group}/{var.components[0]}"
        try:  # h5py's low-level calls (a patch's few values do not pay for high-level objects)
            patch_group = h5py.h5g.open(f.id, group.encode())
        except KeyError as exc:
            raise InputError(f"{f.filename}: dataset '{first}' is missing (no group '{group}')") from exc
        except OSError as exc:
            raise InputError(f"{f.filename}: dataset '{first}' cannot be read (truncated file?): {exc}") from exc
        for k, comp in enumerate(var.components):
            key = f"{group}/{comp}"
            try:
                dataset = h5py.h5d.open(patch_group, comp.encode())
                size = int(np.prod(dataset.shape))
                if size != n:
                    raise InputError(
                        f"{f.filename}: dataset '{key}' has {size} values, the summary's patch box needs {n}"
                    )
                if out is None:  # in native byte order (HDF5 swaps as it reads): what compiled loops take
                    out = np.empty((len(var.components), n), dataset.dtype.newbyteorder("="))
                read_into(dataset, out[k])
            except KeyError as exc:
                raise InputError(f"{f.filename}: dataset '{key}' is missing") from exc
            except OSError as exc:
                raise InputError(f"{f.filename}: dataset '{key}' cannot be read (truncated file?): {exc}") from exc
            _check_finite(out[k], f.filename, key, variable)
            self.bytes_read += out[k].nbytes
        self.patches_read.add(patch.index)
        return out

    def read_values(self, patch: Patch, variable: str, index) -> np.ndarray:
        """Values (n, depth) of a variable at grid indices ``index`` (n, dim) of one patch (the
        level's indices, inside the patch's data box): only the stored chunks that hold them are
        read and decompressed, not the patch."""
        var = self.variable(variable)
        shape = np.array(self.data_shape(patch, variable))
        local = np.asarray(index, int) - np.array(patch.lower)
        if np.any(local < 0) or np.any(local >= shape):
            raise ValueError(f"grid indices outside patch {patch.index}'s data box")
        flat = np.ravel_multi_index(tuple(local.T), tuple(shape), order="F")
        order = np.argsort(flat)
        unique, back = np.unique(flat[order], return_inverse=True)
        f = self._file(patch.cluster)
        group = f"processor.{patch.processor:05d}/level.{patch.level:05d}/patch.{patch.number:05d}"
        out = np.empty((flat.size, var.depth))
        for k, comp in enumerate(var.components):
            key = f"{group}/{comp}"
            try:  # HDF5 selects the elements (h5py's low-level calls; it inflates the chunks holding them)
                dataset = h5py.h5d.open(f.id, key.encode())
                space = dataset.get_space()
                space.select_elements(unique[:, None].astype(np.uint64))
                vals = np.empty(unique.size, dataset.dtype.newbyteorder("="))
                dataset.read(h5py.h5s.create_simple((unique.size,)), space, vals)
            except KeyError as exc:
                raise InputError(f"{f.filename}: dataset '{key}' is missing") from exc
            except OSError as exc:
                raise InputError(f"{f.filename}: dataset '{key}' cannot be read (truncated file?): {exc}") from exc
            _check_finite(vals, f.filename, key, variable)
            out[order, k] = vals[back]
            self.bytes_read += vals.nbytes
        return out

    def check_files(self):
        """Open every processor-cluster file the summary lists (an InputError names the first
        that is missing or cannot be read)."""
        for cluster in sorted({p.cluster for p in self.patches}):
            self._file(cluster)

    def close(self):
        for f in self._files.values():
            f.close()
        self._files.clear()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- description -----------------------------------------------------------------------
    def describe(self) -> dict:
        """What the dump holds, for ``fishbeam inspect-dump``."""
        levels = []
        for L in range(self.n_levels):
            ps = self.patches_at(L)
            levels.append(
                {
                    "level": L,
                    "patches": len(ps),
                    "dx": self.dx[L].tolist(),
                    "ratio_to_coarser": None if L == 0 else self.ratios[L].tolist(),
                    "box_lower": np.min([p.xlo for p in ps], axis=0).tolist() if ps else None,
                    "box_upper": np.max([p.xup for p in ps], axis=0).tolist() if ps else None,
                    "cells": int(sum(np.prod(np.array(p.upper) - np.array(p.lower) + 1) for p in ps)),
                }
            )
        level0 = self.patches_at(0)
        return {
            "path": str(self.path),
            "time": self.time,
            "iteration": self.iteration,
            "dimension": self.dim,
            "levels": levels,
            "domain_lower": self.xlo.tolist(),
            "domain_upper": np.max([p.xup for p in level0], axis=0).tolist() if level0 else None,
            "processor_cluster_files": sorted({p.cluster for p in self.patches}),
            "variables": [
                {
                    "name": v.name,
                    "depth": v.depth,
                    "centring": "cell" if v.cell_centred else "node",
                    "min": [self.extents.get(c, (None, None))[0] for c in v.components],
                    "max": [self.extents.get(c, (None, None))[1] for c in v.components],
                }
                for v in self.variables.values()
            ],
        }


def _check_finite(values, filename, key, variable):
    """NaN or inf in a dump's data is the CFD run's (diverged, or a damaged file), not a place the
    sampler may pass over: an InputError naming the file, the dataset and the variable."""
    finite = np.isfinite(values)
    if not finite.all():
        raise InputError(
            f"{filename}: dataset '{key}' (variable '{variable}') holds {finite.size - int(finite.sum())} NaN/inf "
            f"value(s) of {finite.size}: did the CFD run diverge, or is the dump damaged?"
        )


def list_dumps(path) -> list[Path]:
    """Dump folders under a ``viz_*`` folder (or the folder itself if it is one), by iteration.

    The ``visit_dump.*`` folders are listed rather than ``dumps.visit``, which IBAMR rewrites on
    restart.
    """
    path = Path(path)
    if (path / "summary.samrai").exists():
        return [path]
    if not path.is_dir():
        raise InputError(f"{path}: no such dump folder")
    found = [p for p in path.iterdir() if p.is_dir() and re.fullmatch(r"visit_dump\.\d+", p.name)]
    if not found:
        raise InputError(f"{path}: holds no visit_dump.NNNNN folders")
    return sorted(found, key=lambda p: int(p.name.split(".")[1]))
