"""Dataset conventions shared by every stage (see docs/data-formats.md).

Opening checks names, dimensions, units and finiteness and raises :class:`InputError`
naming the file, the variable and what is wrong. Saving adds provenance attributes and
writes atomically (a temporary file renamed into place), so a failed stage never leaves a
half-written output behind.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Mapping

import numpy as np
import xarray as xr

from fishbeam import __version__
from fishbeam.errors import InputError, OutputError
from fishbeam.units import same_unit

__all__ = ["InputError", "OutputError"]  # raised by every stage; defined in fishbeam.errors


def _write_failure(path, exc) -> OutputError:
    """An :class:`OutputError` for a failed write of ``path``, saying why in words: netCDF4 reports
    a full disk or a read-only folder as "NetCDF: HDF error"."""
    folder = Path(path).parent
    try:
        free = shutil.disk_usage(folder).free
    except OSError:
        free = None
    code = exc.errno if isinstance(exc, OSError) else None
    if code == errno.ENOSPC:
        why = f"the disk is full ({free if free is not None else 0} bytes free in {folder})"
    elif code in (errno.EROFS, errno.EACCES, errno.EPERM) or not os.access(folder, os.W_OK):
        why = f"the folder {folder} is not writable"
    elif free is not None and free < 1 << 20:  # netCDF4's "HDF error" hides the errno
        why = f"the disk is full ({free} bytes free in {folder})"
    else:
        why = f"{type(exc).__name__}: {exc}"
    return OutputError(f"{path}: cannot be written: {why}; nothing was left behind")


def check_variable(
    ds: xr.Dataset,
    name: str,
    dims: tuple[str, ...] | None,
    *,
    units: str | None,
    source: str,
    optional: bool = False,
    allow_nan: bool = False,
) -> xr.DataArray | None:
    """Return ``ds[name]`` after checking its dimensions, units and values.

    Parameters
    ----------
    ds : xarray.Dataset
    name : str
        Variable name.
    dims : tuple of str or None
        Required dimension names (any order); ``None`` skips the check.
    units : str or None
        Required ``units`` attribute: any spelling of this SI unit (:func:`fishbeam.units.same_unit`);
        a unit of the same kind with another size is refused, not converted (fishbeam's own
        files are SI; only a ``precomputed`` fluid-force file is converted, by its reader).
    source : str
        File name, used in error messages.
    optional : bool
        Return ``None`` instead of raising when the variable is absent.
    allow_nan : bool
        Accept NaN values.
    """
    if name not in ds.variables:
        if optional:
            return None
        raise InputError(f"{source}: variable '{name}' is missing (has: {sorted(ds.variables)})")
    da = ds[name]
    if dims is not None and set(da.dims) != set(dims):
        raise InputError(f"{source}: variable '{name}' has dimensions {da.dims}, expected {tuple(dims)}")
    if units is not None:
        got = da.attrs.get("units")
        if got is None:
            raise InputError(f"{source}: variable '{name}' has no 'units' attribute (expected '{units}')")
        problem = same_unit(str(got), units)
        if problem:
            raise InputError(f"{source}: variable '{name}' has units '{got}', expected '{units}' ({problem})")
    if not allow_nan and np.issubdtype(da.dtype, np.number):
        bad = ~np.isfinite(da.values)
        if bad.any():
            idx = np.argwhere(bad)[0]
            where = ", ".join(f"{d}={i}" for d, i in zip(da.dims, idx))
            raise InputError(f"{source}: variable '{name}' has {int(bad.sum())} NaN/inf values (first at {where})")
    return da


def read_netcdf(path: str | os.PathLike) -> xr.Dataset:
    """A NetCDF file loaded into memory, or an InputError that says what the file is instead
    (missing, empty, not NetCDF/HDF5, truncated)."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: file does not exist")
    if path.is_dir():
        raise InputError(f"{path}: is a folder, not a NetCDF file")
    size = path.stat().st_size
    if size == 0:
        raise InputError(f"{path}: the file is empty (0 bytes)")
    with open(path, "rb") as fh:
        magic = fh.read(8)
    if not (magic.startswith(b"\x89HDF") or magic.startswith(b"CDF")):
        raise InputError(
            f"{path}: is not a NetCDF file (it starts with {magic!r}; NetCDF-4 files start "
            "with the HDF5 signature, classic ones with 'CDF')"
        )
    try:
        with xr.open_dataset(path) as ds:
            return ds.load()
    except Exception as exc:  # netCDF4/h5py raise many types for corrupt files
        raise InputError(f"{path}: cannot be read as NetCDF, truncated or corrupt? ({size} bytes; {exc})") from exc


def _permissions(path):
    """Give a new file the permissions the umask allows (temporary files are created 0600)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


def atomic_path(path):
    """A temporary path beside ``path`` for writing it atomically (see :func:`replace`); an
    :class:`OutputError` where ``path`` is a folder or its folder cannot be written."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{path}: is a folder; give the file to write")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".part" + path.suffix, dir=path.parent)
    except OSError as exc:
        raise _write_failure(path, exc) from None
    os.close(fd)
    return tmp


def replace(tmp, path):
    """Move a finished temporary file into place with the umask's permissions."""
    _permissions(tmp)
    os.replace(tmp, path)


def open_checked(path: str | os.PathLike, spec: Mapping[str, tuple]) -> xr.Dataset:
    """Open a NetCDF file and check variables against ``spec``.

    ``spec`` maps a variable name to ``(dims, units)`` or ``(dims, units, optional)``.
    The file is loaded into memory and closed.
    """
    ds = read_netcdf(path)
    path = Path(path)
    for name, entry in spec.items():
        dims, units, *rest = entry
        check_variable(ds, name, dims, units=units, source=str(path), optional=bool(rest and rest[0]))
    for coord in ("time", "s"):
        if coord in ds.coords:
            check_variable(ds, coord, None, units="s" if coord == "time" else "m", source=str(path))
            values = ds[coord].values
            if values.size > 1 and not np.all(np.diff(values) > 0):
                raise InputError(f"{path}: coordinate '{coord}' is not strictly increasing")
    return ds


def attrs(units: str, long_name: str, **extra) -> dict:
    """Attribute dictionary for a variable: units, long_name and extras (e.g. frame)."""
    out = {"units": units, "long_name": long_name}
    out.update(extra)
    return out


def _jsonable(value):
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    return value


def provenance(stage: str, params: Mapping | None = None) -> dict:
    """Provenance attributes: package version, stage and its parameters (as JSON)."""
    return {
        "fishbeam_version": __version__,
        "fishbeam_stage": stage,
        "fishbeam_parameters": json.dumps(_jsonable(dict(params or {})), sort_keys=True),
        "Conventions": "CF-1.8",
    }


def save_dataset(ds: xr.Dataset, path: str | os.PathLike, stage: str, params: Mapping | None = None) -> Path:
    """Write ``ds`` to NetCDF-4 atomically, with provenance attributes.

    The output is deterministic (no timestamps): re-running a stage on the same input gives a
    byte-identical file (the tests compare runs byte for byte). Snakemake itself still re-runs the
    jobs that use a re-made file: it compares modification times, not contents.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ds = ds.copy()
    ds.attrs.update(provenance(stage, params))
    encoding = {
        name: {"zlib": True, "complevel": 4}
        for name, var in ds.data_vars.items()
        if np.issubdtype(var.dtype, np.number)
    }
    tmp = atomic_path(path)
    try:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
        replace(tmp, path)
    except (OSError, RuntimeError) as exc:  # netCDF4 raises RuntimeError("NetCDF: HDF error") on a full disk
        if os.path.exists(tmp):
            os.remove(tmp)
        raise _write_failure(path, exc) from exc
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path


def write_json(data: Mapping, path: str | os.PathLike) -> Path:
    """Write a JSON summary atomically (sorted keys, deterministic)."""
    path = Path(path)
    tmp = atomic_path(path)
    try:
        Path(tmp).write_text(json.dumps(_jsonable(dict(data)), indent=2, sort_keys=True) + "\n")
        replace(tmp, path)
    except OSError as exc:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise _write_failure(path, exc) from exc
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path


def stage_parameters(ds: xr.Dataset) -> dict:
    """The parameters a fishbeam output was made with (from its provenance)."""
    return json.loads(ds.attrs.get("fishbeam_parameters", "{}"))
