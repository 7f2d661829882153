"""Differences between maps of two trials' results (the bundled larva against its known forces,
against RFT and EBT)."""

from __future__ import annotations


import numpy as np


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
