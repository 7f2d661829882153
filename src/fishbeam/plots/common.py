"""What every figure shares: saving (PNG and PDF, atomically) and the map of a quantity over
body position and time."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fishbeam.io import atomic_path, replace  # noqa: E402


def save(fig, path_png, path_pdf=None):
    """Save a figure as PNG (and PDF: same stem if not given), each written to a temporary file
    and moved into place (a reader never sees a half-written figure), then close it.

    The figure functions lay themselves out (``tight_layout``); no ``bbox_inches="tight"`` here,
    which draws every figure once more to measure it (15-25 % of each save, measured)."""
    path_png = Path(path_png)
    path_pdf = Path(path_pdf) if path_pdf else path_png.with_suffix(".pdf")
    try:
        for path, kw in ((path_png, {"dpi": 150}), (path_pdf, {"metadata": {"CreationDate": None}})):
            tmp = atomic_path(path)
            try:
                fig.savefig(tmp, format=path.suffix[1:], **kw)
                replace(tmp, path)
            except BaseException:
                Path(tmp).unlink(missing_ok=True)
                raise
    finally:
        plt.close(fig)


def _uniform(a):
    a = np.asarray(a, float)
    if a.size < 2:
        return False
    d = np.diff(a)
    return bool(np.all(d > 0) and np.allclose(d, d[0], rtol=1e-6, atol=0.0))


def _map(ax, t, s, values, title, unit, *, period, length, cmap="RdBu_r", symmetric=True, vmax=None):
    v = np.asarray(values)
    vmax = vmax if vmax is not None else (np.nanmax(np.abs(v)) or 1.0)
    kw = dict(vmin=-vmax, vmax=vmax) if symmetric else {}
    tt = np.asarray(t) - t[0]
    x, y = np.asarray(s) / length, tt / period if period else tt
    if _uniform(x) and _uniform(y):
        # a regular grid is an image: drawn at once, where 10^5 quads of pcolormesh take seconds
        # per draw (and a figure is drawn four times: tight bounding box and image, PNG and PDF)
        dx, dy = (x[-1] - x[0]) / (x.size - 1) / 2, (y[-1] - y[0]) / (y.size - 1) / 2
        extent = (x[0] - dx, x[-1] + dx, y[0] - dy, y[-1] + dy)
        im = ax.imshow(v, origin="lower", aspect="auto", extent=extent, interpolation="nearest", cmap=cmap, **kw)
    else:
        # rasterized: a map of 10^5 cells as vector quads makes a 10 MB PDF and takes minutes to write
        im = ax.pcolormesh(x, y, v, shading="auto", cmap=cmap, rasterized=True, **kw)
    ax.set_title(title)
    ax.set_xlabel("s / l")
    ax.set_ylabel("t / T" if period else "t - t0 (less than one beat recorded)")
    plt.colorbar(im, ax=ax, label=unit)
    return im
