"""The files an IBAMR eel3d run writes beside its dumps, read as IBAMR writes them: the
rigid-motion tables (``Eel3d/*_struct_no_N``), the ``.vertex`` file of the initial Lagrangian
points and the console log's structure volume."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from fishbeam.io import InputError


def read_table(path, columns):
    """A whitespace-separated numeric table with ``columns`` columns (IBAMR's text outputs)."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: file does not exist")
    try:
        data = np.loadtxt(path, ndmin=2)
    except ValueError as exc:
        raise InputError(f"{path}: not a numeric table ({exc})") from None
    if data.size == 0:
        raise InputError(f"{path}: the table is empty")
    if data.shape[1] != columns:
        raise InputError(f"{path}: expected {columns} columns, found {data.shape[1]}")
    return data


def structure_volume(console_log):
    """IBAMR's "VOLUME OF THE STRUCTURE" from a run's console log; a missing log, or one
    without that line, is an error naming the file (the morphology's density scale needs it)."""
    path = Path(console_log)
    if not path.is_file():
        raise InputError(f"{path}: the run's console log does not exist (it gives the structure volume)")
    m = re.search(r"VOLUME OF THE STRUCTURE\s*=\s*([0-9.eE+-]+)", path.read_text(errors="replace"))
    if not m:
        raise InputError(
            f"{path}: no 'VOLUME OF THE STRUCTURE = ...' line (IBAMR's ConstraintIB prints it at start-up; "
            "is this the run's console output, complete?)"
        )
    return float(m.group(1))


def read_vertex(path):
    """An IBAMR ``.vertex`` file: point count, then one ``x y z`` line per point."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: file does not exist")
    lines = path.read_text().split("\n")
    try:
        n = int(lines[0].split()[0])
        pts = np.array([[float(v) for v in ln.split()[:3]] for ln in lines[1 : n + 1]])
    except (ValueError, IndexError) as exc:
        raise InputError(f"{path}: not an IBAMR vertex file ({exc})") from None
    if pts.shape != (n, 3):
        raise InputError(f"{path}: announces {n} points, holds {len(pts)}")
    return pts


def table_names(run_dir, structure=0):
    """The standard file names of an eel3d run folder."""
    run_dir = Path(run_dir)
    base = run_dir / "Eel3d"
    return {
        "com": base / f"Eel3d_COM_coordinates_struct_no_{structure}",
        "rot": base / f"Eel3d_Rot_vel_struct_no_{structure}",
        "trans": base / f"Eel3d_Trans_vel_struct_no_{structure}",
        "force": base / f"Eel3d_Drag_force_struct_no_{structure}",
        "power": base / f"Eel3d_Power_spent_struct_no_{structure}",
    }
