"""Body morphology: cross-section area, second moment of area and density along the body.

The cross-section is an ellipse of full lateral width ``w`` and full dorso-ventral height
``h``. Bending happens in the deformation plane, i.e. about the dorso-ventral axis, so the
lateral semi-axis ``w/2`` is the lever arm:

    A = pi w h / 4,        I = pi w^3 h / 64.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from fishbeam.io import InputError, attrs, check_variable, open_checked


def ellipse_area(width, height):
    """Area of an elliptical section [m2] from full width and height [m]."""
    return np.pi * np.asarray(width) * np.asarray(height) / 4.0


def ellipse_second_moment(width, height):
    """Second moment of area [m4] of an ellipse about its dorso-ventral (height) axis."""
    return np.pi * np.asarray(width) ** 3 * np.asarray(height) / 64.0


def make_morphology(s, width, height, density) -> xr.Dataset:
    """Build a ``morphology.nc`` dataset.

    Parameters
    ----------
    s : array (n,)
        Arc length from the snout [m].
    width, height : array (n,)
        Full lateral width and dorso-ventral height of the elliptical section [m].
    density : float or array (n,)
        Tissue density [kg m-3].
    """
    s = np.asarray(s, float)
    density = np.broadcast_to(np.asarray(density, float), s.shape)
    ds = xr.Dataset(
        {
            "width": ("s", np.asarray(width, float), attrs("m", "full lateral width of the section")),
            "height": ("s", np.asarray(height, float), attrs("m", "full dorso-ventral height of the section")),
            "density": ("s", density.copy(), attrs("kg m-3", "tissue density")),
        },
        coords={"s": ("s", s, attrs("m", "arc length from the snout"))},
    )
    return with_section_properties(ds)


def with_section_properties(ds: xr.Dataset) -> xr.Dataset:
    """Add ``area`` and ``second_moment`` from the ellipse where the dataset lacks them."""
    ds = ds.copy()
    if "area" not in ds:
        ds["area"] = ("s", ellipse_area(ds.width.values, ds.height.values), attrs("m2", "cross-section area"))
    if "second_moment" not in ds:
        ds["second_moment"] = (
            "s",
            ellipse_second_moment(ds.width.values, ds.height.values),
            attrs("m4", "second moment of area about the dorso-ventral axis"),
        )
    return ds


def open_morphology(path) -> xr.Dataset:
    """Open and check a ``morphology.nc`` file; fill in ellipse section properties."""
    ds = open_checked(
        path,
        {
            "width": (("s",), "m"),
            "height": (("s",), "m"),
            "area": (("s",), "m2", True),
            "second_moment": (("s",), "m4", True),
        },
    )
    density = check_variable(ds, "density", None, units="kg m-3", source=str(path))
    if density.ndim == 0:
        ds["density"] = ("s", np.full(ds.sizes["s"], float(density)), density.attrs)
    for name in ("width", "height", "density"):
        if np.any(ds[name].values < 0):
            raise InputError(f"{path}: variable '{name}' has negative values")
    for name in ("width", "height") + (("area",) if "area" in ds else ()):
        inner = ds[name].values[1:-1]
        if inner.size and np.any(inner <= 0):
            i = int(np.flatnonzero(inner <= 0)[0]) + 1
            raise InputError(
                f"{path}: variable '{name}' is {float(ds[name].values[i]):.3g} at s = "
                f"{float(ds.s.values[i]):.6g} m: a section may vanish only at the snout or the tail tip"
            )
    if np.any(ds["density"].values <= 0):
        raise InputError(f"{path}: variable 'density' must be positive")
    if ds.s.values[0] < 0:
        raise InputError(f"{path}: coordinate 's' starts below 0 (s is arc length from the snout)")
    return with_section_properties(ds)


def check_against_body(morph: xr.Dataset, length: float, tolerance: float, source: str, body_source: str):
    """The morphology must describe the body the kinematics move: its ``s`` must span the body's
    length ``length`` [m] within ``tolerance`` (relative), else an InputError naming both files."""
    lo, hi = float(morph.s.values[0]), float(morph.s.values[-1])
    if abs(lo) > tolerance * length or abs(hi - length) > tolerance * length:
        raise InputError(
            f"{source}: coordinate 's' spans {lo:.6g} .. {hi:.6g} m but the body of {body_source} is "
            f"{length:.6g} m long (tolerance {100 * tolerance:g} %): the files describe different bodies, "
            "or one of them is in other units"
        )


def on_grid(morph: xr.Dataset, s) -> xr.Dataset:
    """Morphology linearly interpolated to arc lengths ``s`` [m] (no extrapolation)."""
    s = np.asarray(s, float)
    lo, hi = float(morph.s[0]), float(morph.s[-1])
    tol = 1e-9 * max(hi, 1e-12)
    if s.min() < lo - tol or s.max() > hi + tol:
        raise InputError(
            f"morphology covers s in [{lo:.6g}, {hi:.6g}] m but values are needed on [{s.min():.6g}, {s.max():.6g}] m"
        )
    s_clip = np.clip(s, lo, hi)
    grid = morph.s.values
    if grid.shape == s.shape and np.array_equal(grid, s):
        return morph.copy()
    # linear weights once for every variable (what xarray's interp does, without its per-call cost:
    # the uncertainty stage calls this for every Monte Carlo sample)
    i = np.clip(np.searchsorted(grid, s_clip, side="right") - 1, 0, grid.size - 2)
    w = (s_clip - grid[i]) / (grid[i + 1] - grid[i])
    out = {}
    for name, da in morph.data_vars.items():
        if "s" not in da.dims:
            out[name] = da
            continue
        v = np.moveaxis(da.values, da.dims.index("s"), -1)
        new = v[..., i] + (v[..., i + 1] - v[..., i]) * w
        dims = tuple(d for d in da.dims if d != "s") + ("s",)
        out[name] = xr.DataArray(new, dims=dims, attrs=da.attrs).transpose(*da.dims)
    coords = {k: c for k, c in morph.coords.items() if "s" not in c.dims}
    return xr.Dataset(out, coords={**coords, "s": ("s", s, morph.s.attrs)}, attrs=morph.attrs)


def larva_profile(u, tip_fraction=0.1, widest=0.2, snout_fraction=0.5):
    """Fish-like section profile g(u), u = s/l, with maximum 1 at ``u = widest``.

    Two parabolas joined with zero slope at ``widest`` (C1, no kink): from ``snout_fraction``
    at the snout up to 1, then down to ``tip_fraction`` at the tail tip. A beam needs non-zero
    mass and stiffness at its free ends; the surface mesh closes snout and tail with an apex.
    """
    u = np.asarray(u, float)
    head = snout_fraction + (1.0 - snout_fraction) * (1.0 - ((widest - u) / widest) ** 2)
    tail = tip_fraction + (1.0 - tip_fraction) * (1.0 - ((u - widest) / (1.0 - widest)) ** 2)
    return np.where(u < widest, head, tail)


def larva_morphology(
    length=3.8e-3, n=101, max_width=0.45e-3, max_height=0.55e-3, density=1000.0, tip_fraction=0.1, *, widest=0.2
) -> xr.Dataset:
    """A zebrafish-larva-like body of ``n`` stations: smooth profile :func:`larva_profile` for
    width and height, uniform density."""
    s = np.linspace(0.0, length, n)
    g = larva_profile(s / length, tip_fraction, widest)
    return make_morphology(s, max_width * g, max_height * g, density)
